# SPDX-License-Identifier: GPL-2.0-or-later
# The test runner itself (tests/run.sh): a test that outlives the per-test
# timeout is killed and counted failed, -j runs tests at once, and the
# counts add up over parallel runs.  A copy of run.sh runs in a small tree
# of its own (tests/t_*.sh and build/tests/unit_*).
. "$TESTS/lib.sh"
mkdir -p tree/tests tree/build/tests
cp "$TESTS/run.sh" tree/tests/run.sh
printf 'echo "ok - fast"\n' > tree/tests/t_fast.sh
printf 'sleep 30; echo "ok - slow"\n' > tree/tests/t_slow.sh
for k in 1 2 3; do
    printf '#!/bin/sh\nsleep 0.4\necho "ok - nap %s"\n' "$k" > tree/build/tests/unit_nap$k
    chmod +x tree/build/tests/unit_nap$k
done
runner() { env -u TEST_JOBS -u TEST_TIMEOUT BUILD="$PWD/tree/build" TMPDIR="$PWD" bash tree/tests/run.sh "$@"; }

t0=$(date +%s)
runner -t 1 > to.out 2>&1; rc=$?
t1=$(date +%s)
check "a test past -t 1 fails the run (exit $rc)" test "$rc" -eq 1
check "... named as timed out" grep -q 'not ok - t_slow timed out after 1 s' to.out
check "... killed, not waited for ($((t1 - t0)) s)" test $((t1 - t0)) -lt 10
check "... the other tests still count (4 passed, 1 failed)" grep -q '^4 passed, 1 failed$' to.out
check "... each test reported once" test "$(grep -c ' ok .* failed ' to.out)" -eq 5

t0=$(date +%s.%N)
runner -j 3 unit_nap > j.out 2>&1; rc=$?
t1=$(date +%s.%N)
check "-j 3: three 0.4 s tests pass (exit $rc)" test "$rc" -eq 0
check "-j 3: all counted (3 passed, 0 failed)" grep -q '^3 passed, 0 failed$' j.out
check "-j 3: each reported once" test "$(grep -c '^unit_nap' j.out)" -eq 3
# at once: against the same three run one after another, measured alike (a
# loaded machine slows both; three 0.4 s naps overlap by 0.8 s, so the -j 3
# run must save at least half of that)
t2=$(date +%s.%N)
runner -j 1 unit_nap > j1.out 2>&1
t3=$(date +%s.%N)
check "-j 3: at once, at least 0.4 s faster than -j 1 ($(echo "$t1 - $t0" | bc) s against $(echo "$t3 - $t2" | bc) s)" \
    sh -c "echo '($t3 - $t2) - ($t1 - $t0) >= 0.4' | bc | grep -q 1"
expect_fail 2 "not a number of jobs" runner -j 0
