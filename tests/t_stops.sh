# SPDX-License-Identifier: GPL-2.0-or-later
# How a run ends short of its stop rule, and the strain it counts:
# - a solver that fails is not a specimen that collapses: exit 5, stop
#   equilibrium-not-restored, the events so far written as a valid stream,
#   stats stopped_at_axial_strain and until_strain; make's kept.sh says
#   "stopped at E % of U %: equilibrium not restored" and writes
#   stopped.txt (exit 3 stays "collapsed", any other status fails the step);
# - SIGTERM or SIGINT: the events and frames so far written as a valid
#   stream, "interrupted by signal N ... at axial strain S" on stderr, exit
#   128 + N, stop interrupted;
# - a long run's progress line (--progress S) gives strain, stresses,
#   events, elapsed seconds and an estimate of the rest;
# - --until-strain counts from the start of the axial stage (after the held
#   confinement): the run stops at the first event whose strain from there
#   reaches it, not counting the confinement's own strain.
. "$TESTS/lib.sh"
stat_of() { awk -F'\t' -v k="$1" '$1 == k { print $2 }' "$2"; }

"$BIN/pack" --grains 120 --seed 1 | "$BIN/cement" |
    "$BIN/assemble" --loading confined --confinement 3 --model frictional >a.dem

# 1. a solver that fails: exit 5, the stream kept
"$BIN/load-step" --geometry updated --control displacement --until-strain 0.01 \
    --solver-max-iter 2 --solver-relax-rounds 1 --solver-relax-stall 2 --solver-accept 0 \
    --stats=f.stats a.dem >f.dem 2>f.err
rc=$?
check "a failed restoration exits 5 (got $rc)" test "$rc" -eq 5
check "... says the solver failed and the run stopped short" grep -q 'equilibrium not restored.*the solver failed, the run stopped short' f.err
check "... stop equilibrium-not-restored" test "$(stat_of stop f.stats)" = equilibrium-not-restored
check "... stats say where it stopped and where it was to go" \
    test -n "$(stat_of stopped_at_axial_strain f.stats)" -a "$(stat_of until_strain f.stats)" = 0.01
check "... and the stage it stopped in (stopped_in_stage)" \
    sh -c "stage=\$(awk -F'\t' '\$1 == \"stopped_in_stage\" { print \$2 }' f.stats); [ \"\$stage\" = axial ] || [ \"\$stage\" = confining ]"
check "... the stream is valid and complete" "$BIN/dem-cat" f.dem
check "... with its events section" "$BIN/dem-cat" --section events f.dem

# 2. make's reading of the status (pipelines/kept.sh)
mkdir -p seed
printf 'stop\tequilibrium-not-restored\nstopped_at_axial_strain\t0.0112\nuntil_strain\t0.03\n' >seed/s.stats
bash "$ROOT/pipelines/kept.sh" 5 seed/loaded.dem seed/s.stats 2>k5.err
check "kept.sh 5: the step goes on" test $? -eq 0
check "kept.sh 5: 'stopped at 1.12 % of 3 %: equilibrium not restored'" \
    grep -q 'seed/loaded.dem: stopped at 1.12 % of 3 %: equilibrium not restored (exit 5), events kept' k5.err
check "kept.sh 5: stopped.txt for REPORT.md" \
    test "$(cat seed/stopped.txt)" = "stopped at 1.12 % of 3 %: equilibrium not restored"
printf 'stop\tequilibrium-not-restored\nstopped_at_axial_strain\t0\nstopped_in_stage\tconfining\nuntil_strain\t0.004\n' >seed/h.stats
bash "$ROOT/pipelines/kept.sh" 5 seed/loaded.dem seed/h.stats 2>k5h.err
check "kept.sh 5 in the held confinement's stage: 'stopped in the confining stage', not 'at 0 %'" \
    grep -q 'seed/loaded.dem: stopped in the confining stage, before the axial stage (to 0.4 %): equilibrium not restored (exit 5), events kept' k5h.err
bash "$ROOT/pipelines/kept.sh" 3 seed/loaded.dem 2>k3.err
check "kept.sh 3: collapse, the step goes on" test $? -eq 0 -a "$(cat k3.err)" = "seed/loaded.dem: specimen collapsed (exit 3), events kept"
bash "$ROOT/pipelines/kept.sh" 1 seed/loaded.dem 2>k1.err
check "kept.sh 1: the step fails with 1" test $? -eq 1

# 3. interrupted runs keep what they computed
"$BIN/pack" --grains 600 --seed 1 | "$BIN/cement" |
    "$BIN/assemble" --loading confined --confinement 3 --model frictional >big.dem
for sig in TERM INT; do
    timeout --preserve-status -s $sig 2 "$BIN/load-step" --geometry updated --control displacement \
        --until-strain 0.05 --stats=i.stats big.dem >i.dem 2>i.err
    rc=$? want=$((128 + $(kill -l $sig)))
    check "SIG$sig: exit $want (got $rc)" test "$rc" -eq "$want"
    check "SIG$sig: says it was interrupted, and at which strain" grep -q "interrupted by signal $(kill -l $sig) after [0-9]* events, at axial strain" i.err
    check "SIG$sig: the stream is valid" "$BIN/dem-cat" i.dem
    check "SIG$sig: stop interrupted" test "$(stat_of stop i.stats)" = interrupted
    n=$(grep -c . <("$BIN/dem-cat" --section events i.dem))
    check "SIG$sig: the events so far are in it ($((n - 1)) = stats $(stat_of events i.stats))" test $((n - 1)) -eq "$(stat_of events i.stats)"
done

# the same request delivered twice at once (timeout(1) signals the command
# and its process group) is one request: the events are still written
"$BIN/load-step" --geometry updated --control displacement --until-strain 0.05 big.dem >d.dem 2>d.err &
pid=$!
sleep 1.5
kill -TERM $pid; kill -TERM $pid
wait $pid
rc=$?
check "SIGTERM twice at once: exit 143 (got $rc)" test "$rc" -eq 143
check "SIGTERM twice at once: the stream is valid" "$BIN/dem-cat" d.dem
check "SIGTERM twice at once: one message" test "$(grep -c 'interrupted by signal 15' d.err)" -eq 1

# 4. --until-strain from the start of the axial stage
"$BIN/load-step" --geometry updated --control displacement --until-strain 0.002 --stats=u.stats a.dem >u.dem
s0=$(stat_of axial_stage_strain u.stats)
check "the held confinement strains the specimen before the axial stage ($s0 > 0)" \
    awk -v s="$s0" 'BEGIN { exit !(s > 0) }'
"$BIN/dem-cat" --section events u.dem | awk 'NR > 1 { print $5 }' >eps.txt
check "stop strain" test "$(stat_of stop u.stats)" = strain
check "the last event's strain from the axial stage's start reaches 0.002" \
    awk -v s="$s0" 'END { exit !($1 - s >= 0.002) }' eps.txt
check "... and the one before does not (the first to reach it)" \
    awk -v s="$s0" '{ p = q; q = $1 } END { exit !(NR < 2 || p - s < 0.002) }' eps.txt

# 5. the progress line of a long run (--progress S, stderr not a terminal):
# strain, stress, events, elapsed and an estimate of the rest
"$BIN/load-step" --geometry updated --control displacement --until-strain 0.003 --progress 0.05 \
    big.dem 2>p.err >/dev/null
line=$(grep 'progress: event' p.err | tail -1)
check "a progress line: event, strain, stresses, elapsed seconds and the rest ($line)" \
    sh -c "echo '$line' | grep -qE '^load-step: progress: event [0-9]+ .* axial strain [-0-9.e]+ seconds [0-9.]+ axial stress [-0-9.e]+ lateral stress [-0-9.e]+ remaining ([0-9]+ s|unknown)$'"
