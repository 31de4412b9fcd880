#!/bin/bash
# SPDX-License-Identifier: GPL-2.0-or-later
# Run every test: build/tests/unit_* binaries and tests/t_*.sh scripts, each
# in a fresh temporary folder with LC_ALL=C.  A test prints "ok - ..." and
# "not ok - ..." lines; a test that exits non-zero without a "not ok" line
# counts as one failure.  Folders of failed tests are kept and named.
# Usage: tests/run.sh [PATTERN]   (only tests whose name contains PATTERN)
set -uo pipefail
export LC_ALL=C
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD=${BUILD:-$ROOT/build}
export ROOT BUILD BIN="${BIN:-$ROOT/bin}" FIXTURES="$ROOT/fixtures" TESTS="$ROOT/tests"
export PYTHON=${PYTHON:-/usr/bin/python3} GNUPLOT=${GNUPLOT:-gnuplot}
pat=${1:-}
pass=0; fail=0; failed_tests=()
run_one() {
    local name=$1; shift
    local dir; dir=$(mktemp -d "${TMPDIR:-/tmp}/dem-test.XXXXXX")
    local out="$dir/test.out" t0 t1
    t0=$(date +%s.%N)
    (cd "$dir" && "$@") >"$out" 2>"$dir/test.err"
    local rc=$?
    t1=$(date +%s.%N)
    local ok nok
    ok=$(grep -c '^ok ' "$out"); nok=$(grep -c '^not ok' "$out")
    if [ "$rc" -ne 0 ] && [ "$nok" -eq 0 ]; then nok=1; echo "not ok - $name exited $rc" >>"$out"; fi
    pass=$((pass + ok)); fail=$((fail + nok))
    printf '%-28s %4d ok %3d failed  %6.2fs\n' "$name" "$ok" "$nok" "$(echo "$t1 - $t0" | bc)"
    if [ "$nok" -ne 0 ]; then
        grep '^not ok' "$out" | sed 's/^/    /'
        tail -5 "$dir/test.err" | sed 's/^/    stderr: /'
        echo "    kept: $dir"
        failed_tests+=("$name")
    else
        rm -rf "$dir"
    fi
}
for u in "$BUILD"/tests/unit_*; do
    [ -x "$u" ] || continue
    n=$(basename "$u"); [[ -n "$pat" && "$n" != *"$pat"* ]] && continue
    run_one "$n" ${DEM_WRAP:-} "$u"
done
for t in "$ROOT"/tests/t_*.sh; do
    [ -f "$t" ] || continue
    n=$(basename "$t" .sh); [[ -n "$pat" && "$n" != *"$pat"* ]] && continue
    run_one "$n" bash "$t"
done
echo
[ ${#failed_tests[@]} -gt 0 ] && echo "failed: ${failed_tests[*]}"
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
