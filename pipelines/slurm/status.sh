#!/bin/bash
# SPDX-License-Identifier: GPL-2.0-or-later
# State of one case's Slurm tasks, by seed (make slurm-status CASE=...):
# a task is done when make -q says its target is up to date; otherwise its
# latest submission (DIR/jobs.tsv, written by submit.sh) is asked of
# squeue, then sacct (when the cluster keeps accounting), then scontrol
# (recent jobs), and last its log (exit line, Slurm's time-limit message).
# Prints one line per task not done, a summary, and the command that
# reruns them.  Exit 0 when no task failed, 1 when some did.
set -euo pipefail
. "$(dirname "$0")/lib.sh"

case_name= dir= repo= mk=make results=results seeds= targets_file= vars_file= aggregate=
while [ $# -gt 0 ]; do
    [ $# -ge 2 ] || { echo "usage: status.sh --case C --dir D --repo R --targets F --vars F --seeds S [--results R] [--aggregate T] [--make M]" >&2; exit 2; }
    case $1 in
        --case) case_name=$2 ;; --dir) dir=$2 ;; --repo) repo=$2 ;; --make) mk=$2 ;;
        --results) results=$2 ;; --seeds) seeds=$2 ;; --targets) targets_file=$2 ;;
        --vars) vars_file=$2 ;; --aggregate) aggregate=$2 ;;
        *) echo "status.sh: unknown option $1" >&2; exit 2 ;;
    esac
    shift 2
done
slurm_read_lines "$targets_file" targets
slurm_read_lines "$vars_file" vars
vars+=("SEEDS=$seeds")
jobs_tsv=$dir/jobs.tsv

declare -A is_done=()
while IFS= read -r t; do is_done[$t]=1; done < <(slurm_done_targets "$repo" "$mk" vars targets)

# The latest submission of each target: job id, task index, log.
declare -A sub_job=() sub_idx=() sub_log=()
agg_job= agg_log=
if [ -e "$jobs_tsv" ]; then
    while IFS=$'\t' read -r id idx t log; do
        if [ "$idx" = aggregate ]; then
            [ "$t" = "$aggregate" ] && { agg_job=$id; agg_log=$log; }
            continue
        fi
        if [ -z "${sub_job[$t]:-}" ] || [ "$id" -ge "${sub_job[$t]}" ]; then
            sub_job[$t]=$id sub_idx[$t]=$idx sub_log[$t]=$log
        fi
    done <"$jobs_tsv"
fi

# Jobs submitted by hand (DIR/submit.sh, sbatch array.sh) are not in
# jobs.tsv: their logs name their target on the first line.
for log in "$dir"/logs/*_*.log; do
    [ -e "$log" ] || continue
    f=${log##*/}; f=${f%.log}
    [[ $f =~ ^([0-9]+)_([0-9]+)$ ]] || continue
    id=${BASH_REMATCH[1]} idx=${BASH_REMATCH[2]}
    read -r first <"$log" || continue
    t=${first#target: }
    [ "$t" != "$first" ] || continue
    if [ -z "${sub_job[$t]:-}" ] || [ "$id" -gt "${sub_job[$t]}" ]; then
        sub_job[$t]=$id sub_idx[$t]=$idx sub_log[$t]=$log
    fi
done

have_squeue=no have_sacct=no
command -v squeue >/dev/null && squeue -h -o %i >/dev/null 2>&1 && have_squeue=yes
command -v sacct >/dev/null && sacct -n -X -j 1 -o JobID >/dev/null 2>&1 && have_sacct=yes

# Pending and running tasks, expanded: "123_4 PENDING".
declare -A queued=()
if [ "$have_squeue" = yes ]; then
    while read -r jid st; do queued[$jid]=$st; done < <(squeue -h -r -o '%i %T' 2>/dev/null || true)
fi

# state_of JOBID_INDEX LOG -> "STATE detail"
state_of() {
    local jid=$1 log=$2 st= rc=
    if [ -n "${queued[$jid]:-}" ]; then echo "${queued[$jid]}"; return; fi
    if [ "$have_sacct" = yes ]; then
        st=$(sacct -n -X -P -j "$jid" -o State,ExitCode 2>/dev/null | tail -1 || true)
        [ -n "$st" ] && { echo "${st%%|*} exit ${st#*|}"; return; }
    fi
    st=$(scontrol -o show job "$jid" 2>/dev/null | grep -o 'JobState=[A-Z_]*' | head -1 || true)
    st=${st#JobState=}
    if [ -n "$st" ] && [ "$st" != COMPLETED ]; then
        rc=$(scontrol -o show job "$jid" 2>/dev/null | grep -o ' ExitCode=[0-9:]*' | head -1 || true)
        echo "$st${rc:+ exit ${rc# ExitCode=}}"; return
    fi
    if [ -e "$log" ]; then
        if grep -q 'DUE TO TIME LIMIT' "$log"; then echo TIMEOUT; return; fi
        if grep -q 'CANCELLED' "$log"; then echo CANCELLED; return; fi
        if grep -qi 'out of memory\|oom-kill' "$log"; then echo OUT_OF_MEMORY; return; fi
        rc=$(sed -n 's/^exit: //p' "$log" | tail -1)
        if [ -z "$rc" ]; then echo "FAILED (killed: no exit line)"; return; fi
        if [ "$rc" != 0 ]; then echo "FAILED exit $rc"; return; fi
        echo "STALE (task ended well, target out of date since)"; return
    fi
    [ -n "$st" ] && { echo "$st, target out of date since"; return; }
    echo "UNKNOWN (no log, job no longer known to Slurm)"
}

n_done=0 n_failed=0 n_queued=0 n_unsub=0
failed_seeds=() lines=()
for t in "${targets[@]}"; do
    if [ -n "${is_done[$t]:-}" ]; then n_done=$((n_done + 1)); continue; fi
    seed=$(slurm_seed_of "$t")
    scene=$(slurm_scene_of "$t" "$results")
    if [ -z "${sub_job[$t]:-}" ]; then
        n_unsub=$((n_unsub + 1))
        lines+=("$(printf '%-6s %-28s %-34s %s' "$seed" "$scene" "not submitted" "-")")
        failed_seeds+=("$seed")
        continue
    fi
    jid=${sub_job[$t]}_${sub_idx[$t]}
    st=$(state_of "$jid" "${sub_log[$t]}")
    case $st in
        PENDING*|RUNNING*|CONFIGURING*|COMPLETING*|REQUEUED*|RESIZING*|SUSPENDED*)
            n_queued=$((n_queued + 1)) ;;
        *) n_failed=$((n_failed + 1)); failed_seeds+=("$seed") ;;
    esac
    log=${sub_log[$t]}
    [ -e "$log" ] || log="(no log yet)"
    lines+=("$(printf '%-6s %-28s %-34s %s' "$seed" "$scene" "$jid $st" "$log")")
done

if [ ${#lines[@]} -gt 0 ]; then
    printf '%-6s %-28s %-34s %s\n' seed scene "job state" log
    printf '%s\n' "${lines[@]}"
fi
echo "$case_name: ${#targets[@]} tasks: $n_done done, $n_failed failed, $n_queued pending or running, $n_unsub not submitted"
if [ -n "$aggregate" ]; then
    # (only with every task done: make -q alone would not see a deleted
    # specimen under .SECONDARY)
    if [ "$n_done" -eq ${#targets[@]} ] && (slurm_clean_make_env; $mk -q -C "$repo" --no-print-directory SLURM_TASK=yes "${vars[@]}" RUNNER=local "$aggregate") >/dev/null 2>&1; then
        echo "$case_name: aggregate $aggregate is up to date"
    elif [ -n "$agg_job" ]; then
        echo "$case_name: aggregate $aggregate: job $agg_job $(state_of "$agg_job" "$agg_log")"
    else
        echo "$case_name: aggregate $aggregate: not made, not submitted"
    fi
fi
if [ ${#failed_seeds[@]} -gt 0 ]; then
    rerun=$(printf '%s\n' "${failed_seeds[@]}" | sort -n -u | tr '\n' ' ')
    rerun=${rerun% }
    extra=
    for v in "${vars[@]}"; do [[ $v == SEEDS=* ]] || extra+=" $(slurm_quote "$v")"; done
    echo "$case_name: seeds not done: $rerun"
    echo "run them, then the aggregate: make $case_name RUNNER=slurm SEEDS='$seeds'$extra"
    echo "run them alone:               make $case_name RUNNER=slurm SEEDS='$rerun' SLURM_AGGREGATE=no$extra"
fi
[ "$n_failed" -eq 0 ]
