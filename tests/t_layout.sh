# SPDX-License-Identifier: GPL-2.0-or-later
# The layout of lib/ and tools/ (README.md, Layout; issue 32 item 6).
#  - Modules: a module is lib/NAME.c with lib/NAME.h, found recursively
#    (NAME is the path under lib/ without the extension, so lib/laws/bond.c
#    is the module laws/bond).  A .c without a header of its own is a piece
#    of the module of its longest NAME_ prefix that has one (cracks_band.c
#    belongs to cracks), and NAME_internal.h is that module's private
#    header.
#  - No cycle between modules: module A depends on B when a file of A
#    #includes a file of B, or when A's objects use a symbol that B's
#    objects define (nm on $BUILD/lib/NAME.o: calls, not only includes).
#    Every cycle is printed with its members and the edges that make it.
#  - No file in lib/ over 1000 lines; no function in lib/ or tools/ over
#    120 lines (from its '{' at column 0 to its '}' at column 0).
#  - The bond law's vocabulary (failure modes, wall codes) is defined in
#    bond.h only; load-step --stats has each key once.
# The checks first run on a small made-up tree (a cycle by calls alone,
# across subfolders, a piece of a module, a function of 121 lines, a file
# of 1001 lines) that they must find, then on lib/ and tools/, one line per
# offender.  The module graph is kept in deps.txt.
. "$TESTS/lib.sh"
MAX_FILE_LINES=1000
MAX_FUNCTION_LINES=120

# The sources under LIB (recursively), relative to it, with their module:
# "file module" lines.
modules_of() {
    (cd "$1" && find . -type f -name '*.[ch]' | sed 's|^\./||' | LC_ALL=C sort) |
        awk '{ f[NR] = $0; p = $0; sub(/\.[ch]$/, "", p); base[NR] = p; hdr[NR] = $0 ~ /\.h$/
               if (hdr[NR]) H[p] = 1 }
             END { for (i = 1; i <= NR; i++) { p = base[i]; m = p
                     if (hdr[i]) sub(/_internal$/, "", m)
                     else if (!(p in H)) { q = p
                         while (match(q, /_[^_\/]*$/)) { q = substr(q, 1, RSTART - 1)
                                                        if (q in H) { m = q; break } } }
                     print f[i], m } }'
}

# The #include "..." edges between modules: "from to include FILE" lines.
# A name is looked up beside the including file first, then under LIB
# (the compiler's -Ilib); "a/../b" is resolved.
include_edges() {
    local lib=$1 mods
    mods=$(cd "$(dirname "$2")" && pwd)/$(basename "$2")
    (cd "$lib" && awk '
        function norm(p,   n, i, k, out, s) { n = split(p, s, "/"); k = 0
            for (i = 1; i <= n; i++) { if (s[i] == "." || s[i] == "") continue
                if (s[i] == "..") { if (k > 0) k--; continue } out[++k] = s[i] }
            p = ""; for (i = 1; i <= k; i++) p = p (i > 1 ? "/" : "") out[i]; return p }
        NR == FNR { mod[$1] = $2; next }
        FNR == 1 { dir = FILENAME; if (!sub(/\/[^\/]*$/, "", dir)) dir = "" }
        /^[ \t]*#[ \t]*include[ \t]*"/ { s = $0; sub(/^[^"]*"/, "", s); sub(/".*/, "", s)
            t = norm(dir == "" ? s : dir "/" s); if (!(t in mod)) t = norm(s)
            if ((t in mod) && mod[t] != mod[FILENAME]) print mod[FILENAME], mod[t], "include", t }' \
        "$mods" $(cut -d' ' -f1 "$mods"))
}

# The symbol edges between modules: "from to use SYMBOL" lines, from nm on
# the objects under OBJ (OBJ/NAME.o for LIB/NAME.c).  A source without an
# up-to-date object is reported on stderr and makes this fail.
call_edges() {
    local lib=$1 obj=$2 mods=$3 f m o bad=0 objs=()
    while read -r f m; do
        case $f in *.c) ;; *) continue ;; esac
        o=$obj/${f%.c}.o
        if [ ! -f "$o" ]; then echo "no object $o for lib/$f (build first: make)" >&2; bad=1; continue; fi
        if [ "$o" -ot "$lib/$f" ]; then echo "object $o is older than lib/$f (run make)" >&2; bad=1; continue; fi
        objs+=("$o"); echo "$o: $m"
    done < "$mods" > objmods.txt
    # one nm over all the objects (-A: each line begins with its object's name)
    : > syms.txt
    [ ${#objs[@]} -eq 0 ] || nm -P -A "${objs[@]}" | awk 'NR == FNR { mod[$1] = $2; next }
        $3 ~ /^[BCDGRSTVW]$/ { print "D", mod[$1], $2 } $3 ~ /^[Uw]$/ { print "U", mod[$1], $2 }' objmods.txt - > syms.txt
    awk '$1 == "D" { def[$3] = $2; next } { use[++n] = $2 SUBSEP $3 }
         END { for (i = 1; i <= n; i++) { split(use[i], a, SUBSEP)
                   if ((a[2] in def) && def[a[2]] != a[1]) print a[1], def[a[2]], "use", a[2] } }' syms.txt
    return $bad
}

# The cycles of the module graph (edges "from to kind what"): one line per
# strongly connected component of more than one module, its members, then
# each edge between them with what makes it.
cycles_of() {
    LC_ALL=C sort -u "$1" | awk '
        { k = $1 SUBSEP $2; e[k] = 1; n[$1]; n[$2]
          if ($3 == "include") { if (k in inc) inc[k] = inc[k] ", " $4; else inc[k] = $4 }
          else { nuse[k]++; if (k in use) use[k] = use[k] " " $4; else use[k] = $4 } }
        END {
            for (a in n) r[a, a] = 1
            for (k in e) r[k] = 1
            for (c in n) for (a in n) if ((a, c) in r) for (b in n) if ((c, b) in r) r[a, b] = 1
            m = 0; for (a in n) names[++m] = a
            for (i = 2; i <= m; i++) { t = names[i]; for (j = i - 1; j >= 1 && names[j] > t; j--) names[j + 1] = names[j]; names[j + 1] = t }
            for (i = 1; i <= m; i++) { a = names[i]; if (a in done) continue
                mem = a; cnt = 1; done[a] = 1
                for (j = i + 1; j <= m; j++) { b = names[j]
                    if (!(b in done) && ((a, b) in r) && ((b, a) in r)) { mem = mem " " b; cnt++; done[b] = 1; in_c[b] = a } }
                if (cnt < 2) continue
                in_c[a] = a; line = "cycle of " cnt " modules: " mem ":"
                for (p = 1; p <= m; p++) for (q = 1; q <= m; q++) {
                    x = names[p]; y = names[q]
                    if (x != y && in_c[x] == a && in_c[y] == a && ((x, y) in e)) {
                        k = x SUBSEP y; w = (k in inc) ? "includes " inc[k] : ""
                        if (k in use) w = w (w != "" ? "; " : "") "uses " nuse[k] ": " use[k]
                        line = line " " x " -> " y " (" w ");" } }
                print line } }'
}

# Files over the limit: "FILE: N lines" (FILE as given).
long_files() {
    local f
    for f in "$@"; do awk -v f="$f" -v max=$MAX_FILE_LINES 'END { if (NR > max) print f ": " NR " lines" }' "$f"; done
}

# Functions over the limit: "FILE:LINE: NAME: N lines", N counted from the
# line of the '{' at column 0 to the line of the '}' at column 0.
long_functions() {
    awk -v max=$MAX_FUNCTION_LINES '
        FNR == 1 { decl = ""; open = 0 }
        open && /^}/ { if (FNR - start > max) print FILENAME ":" start ": " name ": " FNR - start " lines"
                       open = 0; decl = ""; next }
        open { next }
        /^\{/ { open = 1; start = FNR; s = decl; sub(/\(.*/, "", s); k = split(s, w, /[^A-Za-z0-9_]+/)
                name = "(unnamed)"; for (i = k; i >= 1; i--) if (w[i] != "") { name = w[i]; break }
                next }
        /^[ \t]*$/ || /^#/ || /;[ \t]*$/ || /^}/ || /\*\/[ \t]*$/ { decl = ""; next }
        { decl = decl " " $0 }' "$@"
}

# ---- the checks on a made-up tree, which they must find ------------------
mkdir -p fake/lib/a fake/lib/b fake/lib/c fake/build/lib/a fake/build/lib/b fake/build/lib/c
printf 'int x_helper(void);\nint x_main(void);\n' > fake/lib/a/x.h
printf '#include "x.h"\n#include "../b/y.h"\nint x_helper(void) { return 1; }\nint x_main(void) { return y_main(); }\n' > fake/lib/a/x.c
printf 'int y_main(void);\n' > fake/lib/b/y.h
printf 'int y_part(void);\n' > fake/lib/b/y_internal.h
# y uses x by a call only (its own declaration, no #include of x.h)
printf '#include "y.h"\n#include "y_internal.h"\nint x_helper(void);\nint y_main(void) { return x_helper() + y_part(); }\n' > fake/lib/b/y.c
printf '#include "y_internal.h"\nint y_part(void) { return 2; }\n' > fake/lib/b/y_part.c
printf '#include "b/y.h"\nint z(void);\nint z(void)\n{\n' > fake/lib/c/z.c
for i in $(seq 118); do echo "    (void)0;"; done >> fake/lib/c/z.c
printf '    return y_main();\n}\n' >> fake/lib/c/z.c   # 120 lines: allowed
printf 'int z_long(void);\nint z_long(void)\n{\n' >> fake/lib/c/z.c
for i in $(seq 119); do echo "    (void)0;"; done >> fake/lib/c/z.c
printf '    return 0;\n}\n' >> fake/lib/c/z.c          # 121 lines: too long
printf 'int z(void);\n' > fake/lib/c/z.h
for i in $(seq 1001); do echo "/* line $i */"; done > fake/lib/c/big.h
fake_ok=1
for f in a/x b/y b/y_part c/z; do
    cc -std=c11 -I fake/lib -c -o fake/build/lib/$f.o fake/lib/$f.c || fake_ok=0
done
check "made-up tree: compiled" test $fake_ok = 1
modules_of fake/lib > fake.mods
check "made-up tree: modules by folder, a piece and a private header ($(tr '\n' ';' < fake.mods))" \
    test "$(cut -d' ' -f2 fake.mods | tr '\n' ' ')" = "a/x a/x b/y b/y b/y b/y c/big c/z c/z "
include_edges fake/lib fake.mods > fake.edges
call_edges fake/lib fake/build/lib fake.mods >> fake.edges
check "made-up tree: y -> x by the call alone, z -> y by include and call ($(LC_ALL=C sort -u fake.edges | tr '\n' ';'))" \
    test "$(LC_ALL=C sort -u fake.edges | tr '\n' ';')" = "a/x b/y include b/y.h;a/x b/y use y_main;b/y a/x use x_helper;c/z b/y include b/y.h;c/z b/y use y_main;"
cycles_of fake.edges > fake.cycles
check "made-up tree: the cycle by calls is found ($(cat fake.cycles))" \
    test "$(cat fake.cycles)" = "cycle of 2 modules: a/x b/y: a/x -> b/y (includes b/y.h; uses 1: y_main); b/y -> a/x (uses 1: x_helper);"
check "made-up tree: a file of 1001 lines is found" \
    test "$(cd fake && long_files $(find lib -name '*.[ch]' | LC_ALL=C sort))" = "lib/c/big.h: 1001 lines"
check "made-up tree: a function of 121 lines is found, one of 120 is not" \
    test "$(cd fake && long_functions lib/c/z.c)" = "lib/c/z.c:127: z_long: 121 lines"

# ---- lib/ and tools/ --------------------------------------------------------
modules_of "$ROOT/lib" > modules.txt
check "lib/: $(wc -l < modules.txt) files in $(cut -d' ' -f2 modules.txt | sort -u | wc -l) modules" \
    test "$(wc -l < modules.txt)" -gt 20
include_edges "$ROOT/lib" modules.txt > edges.txt
call_edges "$ROOT/lib" "$BUILD/lib" modules.txt >> edges.txt 2> objects.err
check "lib/: every source has an up-to-date object in $BUILD/lib ($(tr '\n' ';' < objects.err))" \
    test ! -s objects.err
LC_ALL=C sort -u edges.txt > deps.txt
check "lib/: module dependencies found ($(awk '$3 == "include"' deps.txt | cut -d' ' -f1,2 | sort -u | wc -l) by #include, $(awk '$3 == "use"' deps.txt | cut -d' ' -f1,2 | sort -u | wc -l) by symbol)" \
    test "$(awk '$3 == "use"' deps.txt | wc -l)" -gt 0 -a "$(awk '$3 == "include"' deps.txt | wc -l)" -gt 0
cycles_of deps.txt > cycles.txt
while read -r line; do notok "lib/: no cycle between modules: $line"; done < cycles.txt
[ -s cycles.txt ] || ok "lib/: no cycle between modules (by #include or by symbol)"

(cd "$ROOT" && long_files $(find lib -type f -name '*.[ch]' | LC_ALL=C sort)) > long_files.txt
while read -r line; do notok "lib/: no file over $MAX_FILE_LINES lines: $line"; done < long_files.txt
[ -s long_files.txt ] || ok "lib/: no file over $MAX_FILE_LINES lines"
(cd "$ROOT" && long_functions $(find lib tools -type f -name '*.[ch]' | LC_ALL=C sort)) > long_functions.txt
while read -r line; do notok "lib/, tools/: no function over $MAX_FUNCTION_LINES lines: $line"; done < long_functions.txt
[ -s long_functions.txt ] || ok "lib/, tools/: no function over $MAX_FUNCTION_LINES lines"
check "lib/, tools/: functions found ($(cd "$ROOT" && grep -c '^{' $(find lib tools -type f -name '*.c') | awk -F: '{ s += $2 } END { print s }'))" \
    test "$(cd "$ROOT" && cat $(find lib tools -type f -name '*.c') | grep -c '^{')" -gt 100

check "failure modes and wall codes are defined in bond.h only" \
    test "$(grep -lE 'enum \{ *(MODE|CRACK)_TENSILE|enum \{ *WALL_BOTTOM' $(find "$ROOT/lib" -type f -name '*.h') | xargs -n1 basename | tr '\n' ' ')" = "bond.h "
# (60 grains of seed 2 have no load-bearing path: assemble failed and the
# check saw one error line; 80 grains load)
"$BIN/pack" --grains 80 --seed 2 | "$BIN/cement" | "$BIN/assemble" | "$BIN/load-step" --events 3 --stats > /dev/null 2> ls.stats
check "load-step --stats: the pipeline ran ($(grep -c . ls.stats) keys)" test "$(grep -c . ls.stats)" -gt 20
check "load-step --stats: each key once ($(cut -f1 ls.stats | sort | uniq -d | tr '\n' ' '))" \
    test -z "$(cut -f1 ls.stats | sort | uniq -d)"
