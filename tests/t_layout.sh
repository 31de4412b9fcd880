# SPDX-License-Identifier: GPL-2.0-or-later
# The layout of lib/ (README.md, Layout): no module depends on one that
# depends back on it (modules are lib/NAME.c + lib/NAME.h; a dependency is an
# #include "OTHER.h" in either file); the bond law's vocabulary (failure modes,
# wall codes) is defined in bond.h only; load-step --stats has each key once.
. "$TESTS/lib.sh"
awk 'FNR == 1 { m = FILENAME; sub(/.*\//, "", m); sub(/\.[ch]$/, "", m) }
     /^#include "[a-z_]+\.h"/ { d = $2; gsub(/"|\.h/, "", d); if (d != m) print m, d }' \
    "$ROOT"/lib/*.[ch] | sort -u > deps.txt
check "lib/: module dependencies found ($(wc -l < deps.txt))" test -s deps.txt
# transitive closure, then a pair a->b with b->a is a cycle
awk '{ e[$1 SUBSEP $2] = 1; n[$1]; n[$2] }
     END { changed = 1
           while (changed) { changed = 0
               for (p in e) { split(p, ab, SUBSEP)
                   for (q in n) if ((ab[2] SUBSEP q) in e && !((ab[1] SUBSEP q) in e)) { e[ab[1] SUBSEP q] = 1; changed = 1 } } }
           for (p in e) { split(p, ab, SUBSEP); if (ab[1] < ab[2] && ((ab[2] SUBSEP ab[1]) in e)) print ab[1], ab[2] } }' deps.txt > cycles.txt
check "lib/: no module depends on one that depends back on it ($(tr '\n' ';' < cycles.txt))" test ! -s cycles.txt
check "failure modes and wall codes are defined in bond.h only" \
    test "$(grep -lE 'enum \{ *(MODE|CRACK)_TENSILE|enum \{ *WALL_BOTTOM' "$ROOT"/lib/*.h | xargs -n1 basename | tr '\n' ' ')" = "bond.h "
"$BIN/pack" --grains 60 --seed 2 | "$BIN/cement" | "$BIN/assemble" | "$BIN/load-step" --events 3 --stats > /dev/null 2> ls.stats
check "load-step --stats: each key once ($(cut -f1 ls.stats | sort | uniq -d | tr '\n' ' '))" \
    test -z "$(cut -f1 ls.stats | sort | uniq -d)"
