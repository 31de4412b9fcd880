#!/bin/bash
# SPDX-License-Identifier: GPL-2.0-or-later
# Run every test: build/tests/unit_* binaries and tests/t_*.sh scripts, each
# in a fresh temporary folder with LC_ALL=C.  A test prints "ok - ..." and
# "not ok - ..." lines; a test that exits non-zero without a "not ok" line
# counts as one failure, and so does one that runs longer than the timeout
# (killed).  Folders of failed tests are kept and named.
# Usage: tests/run.sh [-j JOBS] [-t SECONDS] [PATTERN]
#   PATTERN     only tests whose name contains it
#   -j JOBS     run this many tests at once (default 1, or $TEST_JOBS)
#   -t SECONDS  per-test timeout (default 600, or $TEST_TIMEOUT; 0: none)
set -uo pipefail
export LC_ALL=C
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD=${BUILD:-$ROOT/build}
export ROOT BUILD BIN="${BIN:-$ROOT/bin}" FIXTURES="$ROOT/fixtures" TESTS="$ROOT/tests"
export PYTHON=${PYTHON:-/usr/bin/python3} GNUPLOT=${GNUPLOT:-gnuplot}
jobs=${TEST_JOBS:-1} limit=${TEST_TIMEOUT:-600}
usage() { echo "usage: $0 [-j JOBS] [-t SECONDS] [PATTERN]" >&2; exit 2; }
while getopts j:t: o; do
    case $o in
    j) jobs=$OPTARG ;;
    t) limit=$OPTARG ;;
    *) usage ;;
    esac
done
shift $((OPTIND - 1))
[ $# -le 1 ] || usage
[[ $jobs =~ ^[1-9][0-9]*$ ]] || { echo "$0: -j $jobs: not a number of jobs" >&2; exit 2; }
[[ $limit =~ ^[0-9]+$ ]] || { echo "$0: -t $limit: not a number of seconds" >&2; exit 2; }
pat=${1:-}
res=$(mktemp -d "${TMPDIR:-/tmp}/dem-run.XXXXXX")
trap 'rm -rf "$res"' EXIT

# One test into its folder; its report (the summary lines) into $res/N.report
# and its counts ("ok failed") into $res/N.counts.
run_one() {
    local idx=$1 name=$2; shift 2
    local dir; dir=$(mktemp -d "${TMPDIR:-/tmp}/dem-test.XXXXXX")
    local out="$dir/test.out" t0 t1 rc
    t0=$(date +%s.%N)
    if [ "$limit" -gt 0 ]; then
        (cd "$dir" && exec timeout -k 10 "$limit" "$@") >"$out" 2>"$dir/test.err"
    else
        (cd "$dir" && exec "$@") >"$out" 2>"$dir/test.err"
    fi
    rc=$?
    t1=$(date +%s.%N)
    local ok nok
    ok=$(grep -c '^ok ' "$out"); nok=$(grep -c '^not ok' "$out")
    if [ "$limit" -gt 0 ] && { [ "$rc" -eq 124 ] || [ "$rc" -eq 137 ]; }; then
        nok=$((nok + 1)); echo "not ok - $name timed out after $limit s (exit $rc)" >>"$out"
    elif [ "$rc" -ne 0 ] && [ "$nok" -eq 0 ]; then
        nok=1; echo "not ok - $name exited $rc" >>"$out"
    fi
    {
        printf '%-28s %4d ok %3d failed  %6.2fs\n' "$name" "$ok" "$nok" "$(echo "$t1 - $t0" | bc)"
        if [ "$nok" -ne 0 ]; then
            grep '^not ok' "$out" | sed 's/^/    /'
            tail -5 "$dir/test.err" | sed 's/^/    stderr: /'
            echo "    kept: $dir"
        fi
    } >"$res/$idx.report"
    [ "$nok" -eq 0 ] && rm -rf "$dir"
    echo "$ok $nok $name" >"$res/$idx.counts"
}

names=() paths=()
for u in "$BUILD"/tests/unit_*; do
    [ -x "$u" ] || continue
    n=$(basename "$u"); [[ -n "$pat" && "$n" != *"$pat"* ]] && continue
    names+=("$n"); paths+=("$u")
done
for t in "$ROOT"/tests/t_*.sh; do
    [ -f "$t" ] || continue
    n=$(basename "$t" .sh); [[ -n "$pat" && "$n" != *"$pat"* ]] && continue
    names+=("$n"); paths+=("$t")
done

# The command of test i: a unit binary (under $DEM_WRAP) or a script.
command_of() {
    local p=${paths[$1]}
    # shellcheck disable=SC2206 # DEM_WRAP is a command line (valgrind and its options)
    case $p in *.sh) cmd=(bash "$p") ;; *) cmd=(${DEM_WRAP:-} "$p") ;; esac
}

# Serial: each report as its test ends.  Parallel: at most $jobs running,
# each report printed as its test ends (in the order they end).
running=0
for i in "${!names[@]}"; do
    command_of "$i"
    if [ "$jobs" -eq 1 ]; then
        run_one "$i" "${names[$i]}" "${cmd[@]}"
        cat "$res/$i.report"; mv "$res/$i.report" "$res/$i.report.shown"
        continue
    fi
    while [ "$running" -ge "$jobs" ]; do
        wait -n; running=$((running - 1))
        for r in "$res"/*.report; do [ -e "$r" ] && { cat "$r"; mv "$r" "$r.shown"; }; done
    done
    run_one "$i" "${names[$i]}" "${cmd[@]}" &
    running=$((running + 1))
done
wait
for r in "$res"/*.report; do [ -e "$r" ] && { cat "$r"; mv "$r" "$r.shown"; }; done

pass=0 fail=0 failed_tests=()
for i in "${!names[@]}"; do
    [ -f "$res/$i.counts" ] || { fail=$((fail + 1)); failed_tests+=("${names[$i]}"); continue; }
    read -r ok nok _ <"$res/$i.counts"
    pass=$((pass + ok)) fail=$((fail + nok))
    [ "$nok" -eq 0 ] || failed_tests+=("${names[$i]}")
done
echo
[ ${#failed_tests[@]} -gt 0 ] && echo "failed: ${failed_tests[*]}"
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
