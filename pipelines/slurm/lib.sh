# SPDX-License-Identifier: GPL-2.0-or-later
# Helpers shared by pipelines/slurm/submit.sh and status.sh (sourced): the
# make variables a run was given, shell quoting for the generated job
# scripts, and make's own up-to-date check on a list of targets.

slurm_die() { echo "${0##*/}: $*" >&2; exit 1; }

# Quote one word for a shell script, readably: plain words stay bare.
# slurm_quote WORD prints it; slurm_quote_to VAR WORD sets VAR (no fork).
slurm_quote_to() {
    if [[ $2 =~ ^[A-Za-z0-9_./:=,%+@-]+$ ]]; then
        printf -v "$1" '%s' "$2"
    else
        printf -v "$1" "'%s'" "${2//\'/\'\\\'\'}"
    fi
}
slurm_quote() {
    local q
    slurm_quote_to q "$1"
    printf '%s' "$q"
}

# slurm_read_lines FILE ARRAY: one array element per line of FILE.
slurm_read_lines() {
    local -n _out=$2
    _out=()
    [ -e "$1" ] || slurm_die "$1: no such file"
    mapfile -t _out <"$1"
    local i
    for i in "${!_out[@]}"; do
        _out[i]=${_out[i]#"${_out[i]%%[![:space:]]*}"}   # make's foreach leaves a space
        [ -n "${_out[i]}" ] || unset '_out[i]'
    done
    _out=("${_out[@]}")
}

# The submitting make's MAKEFLAGS (jobserver, RUNNER=slurm, ...) must not
# reach the makes we run for the up-to-date check.
slurm_clean_make_env() {
    unset MAKEFLAGS MFLAGS MAKELEVEL MAKEOVERRIDES GNUMAKEFLAGS MAKE_TERMOUT MAKE_TERMERR
}

# slurm_done_targets REPO MAKE VARS_ARRAY TARGETS_ARRAY: print the targets
# that are up to date by `make -q SLURM_TASK=yes` (a missing file is not;
# nothing is built).  SLURM_TASK=yes (pipelines/slurm.mk) makes the built
# tools plain files, as in the jobs; without it the phony `deps` under the
# tools would make every target look out of date.  One make per existing
# target, nproc at a time.
slurm_done_targets() {
    local repo=$1 mk=$2
    local -n _vars=$3 _targets=$4
    local jobs running=0 t tmp
    jobs=$(nproc 2>/dev/null || echo 2)
    tmp=$(mktemp)
    for t in "${_targets[@]}"; do
        case $t in /*) [ -e "$t" ] || continue ;; *) [ -e "$repo/$t" ] || continue ;; esac
        (
            slurm_clean_make_env
            if $mk -q -C "$repo" --no-print-directory SLURM_TASK=yes "${_vars[@]}" "$t" >/dev/null 2>&1; then
                echo "$t" >>"$tmp"
            fi
        ) &
        running=$((running + 1))
        if [ "$running" -ge "$jobs" ]; then wait -n || true; running=$((running - 1)); fi
    done
    wait
    cat "$tmp"
    rm -f "$tmp"
}

# The seed a per-seed target belongs to: .../seed-<S>/... -> S.
slurm_seed_of() {
    local t=$1
    if [[ $t =~ /seed-([0-9]+)/ ]]; then echo "${BASH_REMATCH[1]}"; else echo "?"; fi
}

# The scene folder of a per-seed target, relative to the results folder:
# results/stiffness-sweep/k0.8/seed-3/curve.tsv -> stiffness-sweep/k0.8.
slurm_scene_of() {
    local t=${1%/seed-*}
    echo "${t#"$2"/}"
}
