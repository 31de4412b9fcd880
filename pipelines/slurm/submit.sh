#!/bin/bash
# SPDX-License-Identifier: GPL-2.0-or-later
# Write and submit the Slurm jobs of one experiment case (called by
# pipelines/slurm.mk for `make CASE RUNNER=slurm`): a job array with one
# task per specimen, each running `make TARGET` (the rule a local run
# would run), and an aggregate job, --dependency=afterok on the array(s),
# running `make AGGREGATE RUNNER=local`.  The job scripts are written to
# DIR (array.sh, aggregate.sh, and submit.sh that submits both again);
# each submitted task is recorded in DIR/jobs.tsv for status.sh.  Targets
# already up to date (make -q) are not submitted.
set -euo pipefail
. "$(dirname "$0")/lib.sh"

usage() {
    cat >&2 <<'EOF'
usage: submit.sh --case NAME --dir DIR --repo REPO --targets FILE --vars FILE
                 --aggregate TARGET --seeds SEEDS [--make MAKE]
                 [--partition P] [--time T] [--mem M] [--throttle N]
                 [--account A] [--extra 'SBATCH ARGS'] [--aggregate-time T]
                 [--tools 'BIN...']
                 [--skip-done yes|no] [--with-aggregate yes|no] [--submit yes|no]
EOF
    exit 2
}

case_name= dir= repo= targets_file= vars_file= aggregate= seeds= mk=make
partition= time_limit=04:00:00 mem=2G throttle=50 account= extra= agg_time=
tools= skip_done=yes with_aggregate=yes do_submit=yes
while [ $# -gt 0 ]; do
    [ $# -ge 2 ] || usage
    case $1 in
        --case) case_name=$2 ;;
        --dir) dir=$2 ;;
        --repo) repo=$2 ;;
        --targets) targets_file=$2 ;;
        --vars) vars_file=$2 ;;
        --aggregate) aggregate=$2 ;;
        --seeds) seeds=$2 ;;
        --make) mk=$2 ;;
        --partition) partition=$2 ;;
        --time) time_limit=$2 ;;
        --mem) mem=$2 ;;
        --throttle) throttle=$2 ;;
        --account) account=$2 ;;
        --extra) extra=$2 ;;
        --aggregate-time) agg_time=$2 ;;
        --tools) tools=$2 ;;
        --skip-done) skip_done=$2 ;;
        --with-aggregate) with_aggregate=$2 ;;
        --submit) do_submit=$2 ;;
        *) usage ;;
    esac
    shift 2
done
for v in case_name dir repo targets_file vars_file aggregate seeds; do
    [ -n "${!v}" ] || { echo "submit.sh: --${v%_*} is required" >&2; usage; }
done
[ -n "$agg_time" ] || agg_time=$time_limit
if [ -n "$throttle" ] && ! [[ $throttle =~ ^[0-9]+$ ]]; then
    slurm_die "SLURM_THROTTLE=$throttle: not a number of tasks"
fi
for yn in "$skip_done" "$with_aggregate" "$do_submit"; do
    [[ $yn == yes || $yn == no ]] || slurm_die "'$yn': use yes or no"
done
if [ "$do_submit" = yes ]; then
    command -v sbatch >/dev/null || slurm_die "sbatch not found: run on a Slurm login node, or SLURM_SUBMIT=no to write the job scripts only"
fi

slurm_read_lines "$targets_file" targets
slurm_read_lines "$vars_file" vars
vars+=("SEEDS=$seeds" RUNNER=local)
[ ${#targets[@]} -gt 0 ] || slurm_die "case $case_name has no per-seed targets"
mkdir -p "$dir/logs"
dir=$(cd "$dir" && pwd)
log_dir=$dir/logs

# The make command line of every job: make's variables as a bash array.
# SLURM_TASK=yes: the tools are plain files in the jobs (pipelines/slurm.mk).
vars+=(SLURM_TASK=yes)
make_setup() {
    local w line="vars=("
    for w in "${vars[@]}"; do line+="$(slurm_quote "$w") "; done
    echo "${line% })"
}
make_line="$(slurm_quote "$mk") -C $(slurm_quote "$repo") --no-print-directory \"\${vars[@]}\""

# Which tasks still have work to do.
declare -A is_done=()
if [ "$skip_done" = yes ]; then
    while IFS= read -r t; do is_done[$t]=1; done < <(slurm_done_targets "$repo" "$mk" vars targets)
fi
# Tasks of an earlier submission still queued or running are not submitted
# twice (two makes on one specimen folder would clash): the new aggregate
# waits for them instead, and runs after any earlier aggregate still queued.
declare -A queued=() latest=()
wait_ok=() wait_any=()
if [ "$do_submit" = yes ] && [ -e "$dir/jobs.tsv" ]; then
    while read -r jid st; do queued[$jid]=$st; done < <(squeue -h -r -o '%i %T' 2>/dev/null || true)
    while IFS=$'\t' read -r id idx t _; do
        if [ "$idx" = aggregate ]; then
            [ -n "${queued[$id]:-}" ] && wait_any+=("$id")
        else
            latest[$t]=${id}_$idx
        fi
    done <"$dir/jobs.tsv"
fi
todo=() n_queued=0
for i in "${!targets[@]}"; do
    t=${targets[i]}
    [ -n "${is_done[$t]:-}" ] && continue
    if [ -n "${latest[$t]:-}" ] && [ -n "${queued[${latest[$t]}]:-}" ]; then
        n_queued=$((n_queued + 1))
        wait_ok+=("${latest[$t]}")
        continue
    fi
    todo+=("$i")
done
if [ ${#wait_ok[@]} -gt 0 ]; then
    mapfile -t wait_ok < <(printf '%s\n' "${wait_ok[@]}" | sort -u)
fi
agg_stale=yes
if [ ${#todo[@]} -eq 0 ] && [ "$n_queued" -eq 0 ]; then
    if (slurm_clean_make_env; $mk -q -C "$repo" --no-print-directory "${vars[@]}" "$aggregate") >/dev/null 2>&1; then
        agg_stale=no
    fi
fi

# Slurm caps array indices at MaxArraySize - 1: larger cases become
# several arrays (array-1.sh, array-2.sh, ...) that the aggregate waits for.
max_index=1000
if [ "$do_submit" = yes ] && m=$(scontrol show config 2>/dev/null | awk '$1 == "MaxArraySize" { print $3 }') \
        && [[ $m =~ ^[0-9]+$ ]] && [ "$m" -gt 1 ]; then
    max_index=$((m - 1))
fi
nchunks=$(( (${#targets[@]} + max_index - 1) / max_index ))

# "1-5,7,9-12" from a sorted list of indices.
ranges() {
    local out= start= prev= i
    for i in "$@"; do
        if [ -n "$prev" ] && [ "$i" -eq $((prev + 1)) ]; then prev=$i; continue; fi
        [ -n "$start" ] && out+="$( [ "$start" = "$prev" ] && echo "$start" || echo "$start-$prev"),"
        start=$i prev=$i
    done
    [ -n "$start" ] && out+="$( [ "$start" = "$prev" ] && echo "$start" || echo "$start-$prev")"
    echo "$out"
}

sbatch_lines() {  # sbatch_lines TIME: the options every job shares
    echo "#SBATCH --time=$1"
    echo "#SBATCH --mem=$mem"
    echo "#SBATCH --ntasks=1"
    echo "#SBATCH --cpus-per-task=1"
    [ -n "$partition" ] && echo "#SBATCH --partition=$partition"
    [ -n "$account" ] && echo "#SBATCH --account=$account"
    echo "#SBATCH --chdir=$repo"
    local w
    read -r -a ex <<<"$extra"
    for w in "${ex[@]}"; do echo "#SBATCH $w"; done
}

tool_check() {  # a task must not build a tool: they are built before submission
    [ -n "$tools" ] || return 0
    cat <<EOF
for tool in $tools; do
    [ -x "\$tool" ] || { echo "\$tool is missing: build the tools (make) before submitting" >&2; exit 1; }
done
EOF
}

rm -f "$dir"/array.sh "$dir"/array-*.sh
scripts=()
declare -A chunk_todo=()
for i in "${todo[@]}"; do
    c=$((i / max_index + 1))
    chunk_todo[$c]+="$((i % max_index + 1)) "
done
for ((c = 1; c <= nchunks; c++)); do
    script=$dir/array.sh
    [ "$nchunks" -gt 1 ] && script=$dir/array-$c.sh
    first=$(( (c - 1) * max_index ))
    last=$(( c * max_index < ${#targets[@]} ? c * max_index : ${#targets[@]} ))
    read -r -a idx <<<"${chunk_todo[$c]:-}"
    spec=$(ranges "${idx[@]}")
    [ -n "$spec" ] || spec="1-$((last - first))"   # all done: resubmitting reruns nothing
    [ -n "$throttle" ] && spec+="%$throttle"
    {
        echo "#!/bin/bash"
        echo "# Generated by pipelines/slurm/submit.sh: case $case_name, SEEDS=$seeds."
        echo "# One array task per specimen: task I runs the make rule of targets[I],"
        echo "# the same rule a local run runs; a target already up to date exits at once."
        echo "# Resubmit: sbatch $script   (or $dir/submit.sh for this and the aggregate)"
        echo "#SBATCH --job-name=dem-$case_name"
        echo "#SBATCH --array=$spec"
        echo "#SBATCH --output=$log_dir/%A_%a.log"
        sbatch_lines "$time_limit"
        echo "set -uo pipefail"
        echo "# The submitting make's flags (jobserver, RUNNER=slurm) must not reach this make."
        echo "unset MAKEFLAGS MFLAGS MAKELEVEL MAKEOVERRIDES GNUMAKEFLAGS MAKE_TERMOUT MAKE_TERMERR"
        tool_check
        make_setup
        echo "targets=("
        for ((i = first; i < last; i++)); do
            slurm_quote_to q "${targets[i]}"
            echo "    [$((i - first + 1))]=$q"
        done
        echo ")"
        echo 'target=${targets[$SLURM_ARRAY_TASK_ID]:?no target for array task $SLURM_ARRAY_TASK_ID}'
        echo 'echo "target: $target"'
        echo "$make_line \"\$target\""
        echo 'rc=$?'
        echo 'echo "exit: $rc"'
        echo 'exit $rc'
    } >"$script"
    chmod +x "$script"
    [ -n "${chunk_todo[$c]:-}" ] && scripts+=("$script")
done

agg_script=$dir/aggregate.sh
{
    echo "#!/bin/bash"
    echo "# Generated by pipelines/slurm/submit.sh: case $case_name, SEEDS=$seeds."
    echo "# The ensemble tables, figures and report, once every specimen is done"
    echo "# (submitted with --dependency=afterok on the array jobs)."
    echo "#SBATCH --job-name=dem-$case_name-aggregate"
    echo "#SBATCH --output=$log_dir/aggregate-%j.log"
    sbatch_lines "$agg_time"
    echo "set -uo pipefail"
    echo "unset MAKEFLAGS MFLAGS MAKELEVEL MAKEOVERRIDES GNUMAKEFLAGS MAKE_TERMOUT MAKE_TERMERR"
    tool_check
    make_setup
    echo "target=$(slurm_quote "$aggregate")"
    echo 'echo "target: $target"'
    echo "$make_line \"\$target\""
    echo 'rc=$?'
    echo 'echo "exit: $rc"'
    echo 'exit $rc'
} >"$agg_script"
chmod +x "$agg_script"

# submit.sh: both steps again, by hand (make CASE RUNNER=slurm does the same
# and also leaves out the tasks that are done).
{
    echo "#!/bin/bash"
    echo "# Generated by pipelines/slurm/submit.sh: submit case $case_name again."
    echo "set -euo pipefail"
    echo "ids="
    echo "for s in$(printf ' %s' "${scripts[@]}"); do"
    echo '    id=$(sbatch --parsable "$s"); id=${id%%;*}; echo "array $id: $s"; ids+=":$id"'
    echo "done"
    echo "dep=; [ -n \"\$ids\" ] && dep=\"--dependency=afterok\$ids --kill-on-invalid-dep=yes\""
    echo "id=\$(sbatch --parsable \$dep $agg_script); echo \"aggregate \${id%%;*}: $agg_script\""
} >"$dir/submit.sh"
chmod +x "$dir/submit.sh"

ndone=$(( ${#targets[@]} - ${#todo[@]} - n_queued ))
echo "$case_name: ${#targets[@]} specimen tasks, $ndone up to date, ${#todo[@]} to run; job scripts in $dir"
[ "$n_queued" -gt 0 ] && echo "$case_name: $n_queued tasks still queued or running from an earlier submission (not submitted again)"
if [ ${#todo[@]} -eq 0 ] && [ "$agg_stale" = no ]; then
    echo "$case_name: everything is up to date, nothing submitted"
    exit 0
fi
if [ "$do_submit" = no ]; then
    echo "$case_name: SLURM_SUBMIT=no, nothing submitted (submit with $dir/submit.sh)"
    exit 0
fi

# Submit: the arrays, then the aggregate after them.
ids=()
for s in "${scripts[@]}"; do
    id=$(sbatch --parsable "$s") || slurm_die "sbatch $s failed"
    id=${id%%;*}
    ids+=("$id")
    echo "$case_name: submitted array job $id ($s)"
    # Record which target each task of this job runs, for status.sh.
    c=1
    [[ $s =~ array-([0-9]+)\.sh$ ]] && c=${BASH_REMATCH[1]}
    read -r -a idx <<<"${chunk_todo[$c]}"
    for i in "${idx[@]}"; do
        printf '%s\t%s\t%s\t%s\n' "$id" "$i" "${targets[$(( (c - 1) * max_index + i - 1 ))]}" "$log_dir/${id}_$i.log"
    done >>"$dir/jobs.tsv"
done
if [ "$with_aggregate" = yes ]; then
    dep=() after=("${ids[@]}" "${wait_ok[@]}")
    spec=
    [ ${#after[@]} -gt 0 ] && spec="afterok$(printf ':%s' "${after[@]}")"
    [ ${#wait_any[@]} -gt 0 ] && spec+="${spec:+,}afterany$(printf ':%s' "${wait_any[@]}")"
    [ -n "$spec" ] && dep=("--dependency=$spec" --kill-on-invalid-dep=yes)
    id=$(sbatch --parsable "${dep[@]}" "$agg_script") || slurm_die "sbatch $agg_script failed"
    id=${id%%;*}
    printf '%s\taggregate\t%s\t%s\n' "$id" "$aggregate" "$log_dir/aggregate-$id.log" >>"$dir/jobs.tsv"
    echo "$case_name: submitted aggregate job $id${spec:+ ($spec)} ($agg_script)"
fi
echo "$case_name: follow with: make slurm-status CASE=$case_name SEEDS='$seeds'"
