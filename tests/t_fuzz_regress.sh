# SPDX-License-Identifier: GPL-2.0-or-later
# The fuzz harnesses (tests/fuzz_*.c) as plain replay programs
# ($BUILD/tests/fuzz_NAME, built by `make unit`) on their seed corpora
# (fixtures/fuzz-NAME/) and on every input a fuzzer found crashing
# (fixtures/regress-NAME/, kept after the fix): each input must be rejected
# with a message naming it, or pass the harness's invariants.  Under
# `make check-asan` these run with ASan and UBSan, under check-valgrind in
# memcheck.
. "$TESTS/lib.sh"
n=0
for prog in "$BUILD"/tests/fuzz_*; do
    [ -x "$prog" ] || continue
    name=${prog##*/fuzz_}
    for dir in "$FIXTURES/fuzz-$name" "$FIXTURES/regress-$name"; do
        [ -d "$dir" ] || continue
        count=$(ls "$dir" | wc -l)
        ${DEM_WRAP:-} "$prog" "$dir" > replay.out 2> replay.err; rc=$?
        if [ "$rc" -eq 0 ] && grep -q "^$count inputs replayed" replay.out; then
            ok "fuzz_$name: $count inputs of ${dir##*/} replayed"
        else
            notok "fuzz_$name on ${dir##*/}: exit $rc, $(tail -c 400 replay.err)"
        fi
        n=$((n + 1))
    done
done
# Truncated at every byte: every prefix of every seed stream through each
# stream harness, and the reader must reject each with a line or byte
# offset (under valgrind, DEM_WRAP, this quadratic sweep is left out).
if [ -z "${DEM_WRAP:-}" ]; then
    for name in stream model mech flow cracks; do
        prog="$BUILD/tests/fuzz_$name"; [ -x "$prog" ] || { notok "no $prog"; continue; }
        "$prog" --prefixes "$FIXTURES/fuzz-$name" > replay.out 2> replay.err; rc=$?
        bytes=$(cat "$FIXTURES/fuzz-$name"/* | wc -c)
        if [ "$rc" -eq 0 ]; then
            ok "fuzz_$name: every prefix of fuzz-$name ($bytes bytes in all) rejected with a line or byte offset"
        else
            notok "fuzz_$name --prefixes: exit $rc, $(head -c 400 replay.err)"
        fi
    done
fi
# at least the seven harnesses, each with its corpus
check "every harness has a seed corpus that was replayed ($n folders)" test "$n" -ge 7
for d in "$FIXTURES"/regress-*; do
    [ -d "$d" ] || continue
    check "${d##*/} belongs to a harness" test -x "$BUILD/tests/fuzz_${d##*/regress-}"
done
