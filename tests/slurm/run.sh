#!/bin/bash
# SPDX-License-Identifier: GPL-2.0-or-later
# make test-slurm: the experiment pipeline on a real (single-node) Slurm
# cluster started here, against the same seeds run locally with make -j2.
# Installs slurm-wlm and munge if missing (root), starts munged, slurmctld
# and slurmd under a temporary folder (pipelines/slurm/cluster.sh), runs a
# small biaxial ensemble as a job array plus a dependent aggregate job,
# compares every per-seed .dem/.tsv file, the ensemble tables and the PNG
# figures byte for byte with the local run, then checks the failure report
# and the rerun of one seed, a resubmission while jobs are queued, and that
# no task rebuilt a tool.  Every daemon it started is stopped on exit.
# Prints ok / not ok lines and "N passed, N failed".
#
# Environment: SLURM_TEST_SEEDS (default 1-3), SLURM_TEST_PACK_OPTS
# (default "--grains 200"), SLURM_TEST_KEEP=1 keeps the temporary folder,
# SLURM_TEST_STAGE=FILE (e.g. loaded.dem) runs the chain only up to that
# per-seed file instead of the whole case (the aggregate is then only seed
# 1's file again): for when a later stage does not work yet.
set -uo pipefail
export LC_ALL=C
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
SEEDS=${SLURM_TEST_SEEDS:-1-3}
PACK_OPTS=${SLURM_TEST_PACK_OPTS:---grains 200}
CASE=biaxial
MAKE=${MAKE:-make}
unset MAKEFLAGS MFLAGS MAKELEVEL MAKEOVERRIDES GNUMAKEFLAGS MAKE_TERMOUT MAKE_TERMERR

pass=0 fail=0
ok() { echo "ok - $*"; pass=$((pass + 1)); }
notok() { echo "not ok - $*"; fail=$((fail + 1)); }
check() { local what=$1; shift; if "$@"; then ok "$what"; else notok "$what"; fi; }
has() { grep -Eq -- "$2" <<<"$1"; }   # has TEXT REGEX
finish() {
    echo "$pass passed, $fail failed"
    [ "$fail" -eq 0 ]
    exit
}
t_start=$(date +%s)

tmp=$(mktemp -d "${TMPDIR:-/tmp}/dem-test-slurm.XXXXXX")
cluster=$tmp/cluster
res=$tmp/results          # the one results path both runs use (provenance lines name it)
cleanup() {
    bash "$ROOT/pipelines/slurm/cluster.sh" stop "$cluster" >/dev/null 2>&1 || true
    if [ "$fail" -eq 0 ] && [ -z "${SLURM_TEST_KEEP:-}" ]; then rm -rf "$tmp"; else echo "# kept: $tmp"; fi
}
trap cleanup EXIT
trap 'exit 1' INT TERM

# --- the cluster
if ! DEB_PACKAGES="slurm-wlm munge" bash "$ROOT/pipelines/ensure-deps.sh"; then
    notok "slurm-wlm and munge installed"; finish
fi
ok "slurm-wlm and munge installed"
# MaxArraySize=3 (array indices 1-2): the 3 specimens need two arrays, so
# the split of a case larger than the cluster's limit is tested too.
if ! MAX_ARRAY_SIZE=3 bash "$ROOT/pipelines/slurm/cluster.sh" start "$cluster" >"$tmp/cluster-start.log" 2>&1; then
    cat "$tmp/cluster-start.log" >&2
    notok "single-node cluster started (munged, slurmctld, slurmd)"; finish
fi
export SLURM_CONF=$cluster/slurm.conf
ok "single-node cluster started (munged, slurmctld, slurmd)"

# wait_idle SECONDS: until the cluster has no job pending or running.
wait_idle() {
    local i
    for ((i = 0; i < $1 * 2; i++)); do
        [ -z "$(squeue -h -o %i 2>/dev/null)" ] && return 0
        sleep 0.5
    done
    return 1
}
# job_state ID: COMPLETED, FAILED, CANCELLED, ...
job_state() {
    scontrol -o show job "$1" 2>/dev/null | grep -o 'JobState=[A-Z_]*' | sort -u | sed 's/JobState=//' | tr '\n' ' ' | sed 's/ $//'
}

# --- the same ensemble, locally with make -j2 (moved aside afterwards so the
# Slurm run writes to the same path).
vars=(RESULTS="$res" SEEDS="$SEEDS" PACK_OPTS="$PACK_OPTS")
STAGE=${SLURM_TEST_STAGE:-}
if [ -n "$STAGE" ]; then
    stage_files=$(for s in $(bash "$ROOT/pipelines/seeds.sh" "$SEEDS"); do echo "$res/$CASE/seed-$s/$STAGE"; done)
    first=$(echo "$stage_files" | head -1)
    vars+=("CASE_SEEDS_$CASE=$(echo $stage_files)" "CASE_DONE_$CASE=$first")
    echo "# SLURM_TEST_STAGE=$STAGE: the chain up to seed-*/$STAGE only, not the whole case"
    local_targets=($stage_files)
else
    local_targets=("$CASE")
fi
$MAKE -s -C "$ROOT" all >/dev/null || { notok "tools build"; finish; }
tools_before=$(cd "$ROOT" && stat -c '%n %Y' bin/*)
BIN_RE=bin/
t0=$(date +%s)
if ! $MAKE -C "$ROOT" -j2 RUNNER=local "${vars[@]}" "${local_targets[@]}" >"$tmp/local.log" 2>&1; then
    tail -20 "$tmp/local.log" >&2
    notok "local run: make -j2 $CASE SEEDS=$SEEDS"; finish
fi
t_local=$(( $(date +%s) - t0 ))
ok "local run: make -j2 $CASE SEEDS=$SEEDS (${t_local}s)"
mv "$res" "$tmp/local"

# --- the Slurm run
t0=$(date +%s)
sub_out=$($MAKE -C "$ROOT" "$CASE" RUNNER=slurm "${vars[@]}" SLURM_MEM=400M SLURM_TIME=00:20:00 SLURM_THROTTLE=2 2>&1)
rc=$?
echo "$sub_out" | sed 's/^/# /'
array_ids=$(echo "$sub_out" | sed -n 's/.*submitted array job \([0-9]*\).*/\1/p' | tr '\n' ' ')
agg_id=$(echo "$sub_out" | sed -n 's/.*submitted aggregate job \([0-9]*\).*/\1/p' | head -1)
check "make $CASE RUNNER=slurm submits job arrays and an aggregate job" \
    test "$rc" -eq 0 -a -n "$array_ids" -a -n "$agg_id"
nseeds=$(bash "$ROOT/pipelines/seeds.sh" "$SEEDS" | wc -w)
narrays=$(( (nseeds + 1) / 2 ))
check "split into $narrays arrays of at most 2 tasks (MaxArraySize=3)" test "$(wc -w <<<"$array_ids")" -eq "$narrays"
jobdir=$res/slurm/$CASE
arrays=("$jobdir"/array*.sh)
check "readable job scripts written (array-*.sh, aggregate.sh, submit.sh)" \
    test "${#arrays[@]}" -eq "$narrays" -a -x "${arrays[0]}" -a -x "$jobdir/aggregate.sh" -a -x "$jobdir/submit.sh"
check "the array scripts have one task per specimen ($nseeds)" \
    test "$(cat "${arrays[@]}" | grep -c '^    \[[0-9]*\]=')" -eq "$nseeds"
if ! wait_idle 600; then notok "jobs finished within 10 minutes"; squeue >&2; finish; fi
t_slurm=$(( $(date +%s) - t0 ))
st_array=$(for a in $array_ids; do job_state "$a"; echo; done | tr ' ' '\n' | sort -u | tr '\n' ' ' | sed 's/^ *//; s/ *$//')
st_agg=$(job_state "$agg_id")
check "every array task completed (state: $st_array)" test "$st_array" = COMPLETED
check "aggregate job completed after them (state: $st_agg, ${t_slurm}s)" test "$st_agg" = COMPLETED
# The aggregate started only once every task had ended (afterok).
epoch() { date -d "$1" +%s 2>/dev/null || echo 0; }
last_end=0
while read -r e; do e=$(epoch "$e"); [ "$e" -gt "$last_end" ] && last_end=$e; done \
    < <(for a in $array_ids; do scontrol -o show job "$a"; done | grep -o 'EndTime=[^ ]*' | sed 's/EndTime=//')
agg_start=$(epoch "$(scontrol -o show job "$agg_id" | grep -o 'StartTime=[^ ]*' | sed 's/StartTime=//')")
check "aggregate started after the last array task ended (afterok)" \
    test "$last_end" -gt 0 -a "$agg_start" -ge "$last_end"
nlogs=0 goodlogs=0
for f in "$jobdir"/logs/*.log; do
    [ -e "$f" ] || continue
    nlogs=$((nlogs + 1)); grep -q '^exit: 0$' "$f" && goodlogs=$((goodlogs + 1))
done
check "one log per job, each ending with exit: 0 ($goodlogs of $nlogs)" \
    test "$nlogs" -eq $((nseeds + 1)) -a "$goodlogs" -eq "$nlogs"
status_to() { (cd "$ROOT" && $MAKE -s slurm-status CASE=$CASE "${vars[@]}") >"$1" 2>&1; }
status_to "$tmp/status1.log"
check "status: every task done" grep -q ": $nseeds tasks: $nseeds done, 0 failed" "$tmp/status1.log"

# --- byte for byte against the local run
compare() {  # compare DIR_A DIR_B: same list of .dem/.tsv files, same bytes
    local a=$1 b=$2 la lb f n=0 bad=0
    la=$(cd "$a" && find . -path ./slurm -prune -o -type f \( -name '*.dem' -o -name '*.tsv' \) -print | sort)
    lb=$(cd "$b" && find . -path ./slurm -prune -o -type f \( -name '*.dem' -o -name '*.tsv' \) -print | sort)
    if [ "$la" != "$lb" ]; then
        echo "# files only in one run:"; diff <(echo "$la") <(echo "$lb") | sed 's/^/#   /'
        return 1
    fi
    for f in $la; do
        n=$((n + 1))
        cmp -s "$a/$f" "$b/$f" || { echo "# differs: $f"; bad=1; }
    done
    echo "# compared $n files"
    [ "$n" -gt 0 ] && [ "$bad" -eq 0 ]
}
check "Slurm results identical to the local run (every per-seed .dem/.tsv and the ensemble tables)" \
    compare "$tmp/local" "$res"
if [ -z "$STAGE" ]; then
    check "the ensemble tables exist (ensemble.tsv, summary.tsv)" \
        test -s "$res/$CASE/ensemble.tsv" -a -s "$res/$CASE/summary.tsv"
fi
# Figures: the PNGs must be identical too; the PDFs are not compared (the
# cairo PDF terminal writes the time into /CreationDate).
pngs=$(cd "$tmp/local" && find . -path ./slurm -prune -o -type f \( -name '*.png' -o -name '*.svg' \) -print | sort)
if [ -n "$pngs" ]; then
    bad=0
    for f in $pngs; do cmp -s "$tmp/local/$f" "$res/$f" || { echo "# differs: $f"; bad=1; }; done
    check "figures identical ($(echo "$pngs" | wc -l) PNG files; PDFs not compared)" test "$bad" -eq 0
fi

# --- done tasks are never rerun
before=$(cd "$res" && find . -path ./slurm -prune -o -type f -printf '%p %T@\n' | sort)
again=$($MAKE -C "$ROOT" "$CASE" RUNNER=slurm "${vars[@]}" 2>&1)
check "resubmitting a finished case submits nothing" has "$again" 'everything is up to date, nothing submitted'
again=$($MAKE -C "$ROOT" "$CASE" RUNNER=slurm "${vars[@]}" SLURM_SKIP_DONE=no SLURM_MEM=400M 2>&1)
ids=$(sed -n 's/.*submitted array job \([0-9]*\).*/\1/p' <<<"$again" | tr '\n' ' ')
wait_idle 300 || true
after=$(cd "$res" && find . -path ./slurm -prune -o -type f -printf '%p %T@\n' | sort)
up=$(for id in $ids; do cat "$jobdir/logs/${id}"_*.log; done 2>/dev/null | grep -c 'is up to date')
check "SLURM_SKIP_DONE=no: every task runs, finds its target up to date ($up of $nseeds)" \
    test -n "$ids" -a "$up" -eq "$nseeds"
check "... and changes no file" test "$before" = "$after"

# --- a failed task is reported by seed and rerun alone
fseed=$(bash "$ROOT/pipelines/seeds.sh" "$SEEDS" | awk '{ print $2 ? $2 : $1 }')
rm -rf "$res/$CASE/seed-$fseed"
# (the failure: pack is given an option it does not know)
out=$($MAKE -C "$ROOT" "$CASE" RUNNER=slurm "${vars[@]}" PACK_OPTS="$PACK_OPTS --no-such-option" SLURM_MEM=400M 2>&1)
echo "$out" | sed 's/^/# /'
check "only the missing specimen is submitted" \
    has "$out" "$nseeds specimen tasks, $((nseeds - 1)) up to date, 1 to run"
fagg=$(sed -n 's/.*submitted aggregate job \([0-9]*\).*/\1/p' <<<"$out" | head -1)
wait_idle 300 || true
st=$(job_state "${fagg:-none}")
check "the aggregate job is cancelled when a task fails (state: $st)" test "$st" = CANCELLED
status_to "$tmp/status2.log"
status_rc=$?
sed 's/^/# /' "$tmp/status2.log"
check "status exits non-zero when a task failed" test "$status_rc" -ne 0
check "status names the failed seed ($fseed) and its log" \
    grep -Eq "^$fseed +$CASE +[0-9]+_[0-9]+ FAILED.*\.log$" "$tmp/status2.log"
check "status counts the others done" grep -q ": $nseeds tasks: $((nseeds - 1)) done, 1 failed" "$tmp/status2.log"
if [ -z "$STAGE" ]; then
    check "status reports the aggregate cancelled" grep -Eq "aggregate .*: job ${fagg:-none} CANCELLED" "$tmp/status2.log"
fi
check "status suggests rerunning seed $fseed alone" \
    grep -q "SEEDS='$fseed' SLURM_AGGREGATE=no" "$tmp/status2.log"
rerun=$(sed -n 's/^run them, then the aggregate: //p' "$tmp/status2.log")
if [ -n "$rerun" ]; then
    # The suggested command, as a user would paste it (with the test's memory limit).
    out=$(cd "$ROOT" && eval "$rerun SLURM_MEM=400M" 2>&1)
    echo "$out" | sed 's/^/# /'
    check "the rerun submits the failed specimen only" \
        has "$out" "$nseeds specimen tasks, $((nseeds - 1)) up to date, 1 to run"
    wait_idle 300 || true
    status_to "$tmp/status3.log"
    check "after the rerun every task is done" grep -q ": $nseeds tasks: $nseeds done, 0 failed" "$tmp/status3.log"
    check "after the rerun the aggregate is up to date" grep -q "aggregate .* is up to date" "$tmp/status3.log"
    check "after the rerun the results are still identical to the local run" \
        compare "$tmp/local" "$res"
else
    notok "status printed a rerun command"
fi

# --- a second submission while the first is still queued submits no task twice
rm -rf "$res/$CASE/seed-$fseed"
out1=$($MAKE -C "$ROOT" "$CASE" RUNNER=slurm "${vars[@]}" SLURM_MEM=400M SLURM_EXTRA=--hold 2>&1)
held=$(sed -n 's/.*submitted \(array\|aggregate\) job \([0-9]*\).*/\2/p' <<<"$out1" | tr '\n' ' ')
out2=$($MAKE -C "$ROOT" "$CASE" RUNNER=slurm "${vars[@]}" SLURM_MEM=400M 2>&1)
echo "$out2" | sed 's/^/# /'
check "a specimen still queued is not submitted again" \
    has "$out2" "0 to run.*|1 tasks still queued or running from an earlier submission"
check "... and the new aggregate waits for it and for the queued aggregate" \
    has "$out2" "submitted aggregate job [0-9]+ \(afterok:([0-9]+_[0-9]+:?)+,afterany:[0-9]+\)"
scontrol release $held >/dev/null 2>&1
wait_idle 300 || true
status_to "$tmp/status4.log"
check "after releasing the held jobs every task is done" grep -q ": $nseeds tasks: $nseeds done, 0 failed" "$tmp/status4.log"
check "... and the results are still identical to the local run" compare "$tmp/local" "$res"

tools_after=$(cd "$ROOT" && stat -c '%n %Y' bin/*)
check "no job rebuilt a tool (bin/* unchanged)" test "$tools_before" = "$tools_after"
check "no job log shows a compiler run" bash -c "! grep -l -- ' -o $BIN_RE' '$res'/slurm/$CASE/logs/*.log"

# --- stop the cluster; nothing we started is left running
pids=$(cat "$cluster"/*.pid 2>/dev/null)
bash "$ROOT/pipelines/slurm/cluster.sh" stop "$cluster" >/dev/null 2>&1
alive=
for p in $pids; do kill -0 "$p" 2>/dev/null && alive+=" $p"; done
check "every daemon stopped (munged, slurmctld, slurmd)" test -z "$alive" -a -n "$pids"
echo "# timings: local ${t_local}s, slurm ${t_slurm}s, test $(( $(date +%s) - t_start ))s"
finish
