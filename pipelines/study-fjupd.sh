#!/bin/bash
# SPDX-License-Identifier: GPL-2.0-or-later
# The flat joint on the updated geometry and the rolling limit of the
# contacts that form (docs/MODEL-flat-joint.md; the report
# docs/studies/2026-12-25-fjupd.md): per configuration and seed, pack |
# cement | assemble --loading confined --confinement S (and the
# configuration's options), then load-step --geometry updated --control
# displacement --until-strain STRAIN, and per run: the exit code, the
# events, the peak axial stress and its strain (the events section's
# sigma_axial, eps_axial), the user CPU of load-step, the contacts formed,
# the partial and joint failures against crack-stats' partial and joint
# cracks, and for a configuration with --rolling-friction whether its
# events are those of the same configuration without it (same_events).
# Usage: study-fjupd.sh OUT_DIR SEEDS [GRAINS] [S] [STRAIN] NAME=ASSEMBLE_OPTS...
#   (SEEDS "5201 5202 ..." or 5201-5208; GRAINS 0: pack's default box;
#   NAME=opts with @ for spaces, e.g. "fj4=--model@flat-joint@--joint-elements@4";
#   a NAME ending in -rMU is compared with the NAME without it)
# Environment: BIN (the tools, default ./bin), JOBS (runs at once, 2), TIMEOUT (seconds a run, 0 none).
# Writes OUT_DIR/NAME-SEED/{a.dem,r.dem,ls.stats,cs.stats,ls.err,rc,cpu} and OUT_DIR/fjupd.tsv.
set -uo pipefail
usage="usage: study-fjupd.sh OUT_DIR SEEDS [GRAINS] [S] [STRAIN] NAME=OPTS..."
out=${1:?$usage}
seeds=${2:?$usage}
grains=${3:-0}
conf=${4:-3}
strain=${5:-0.01}
shift 5 || { echo "$usage" >&2; exit 2; }
[ $# -gt 0 ] || { echo "$usage" >&2; exit 2; }
bin=${BIN:-$(cd "$(dirname "$0")/.." && pwd)/bin}
jobs=${JOBS:-2}
case $seeds in *-*) seeds=$(seq "${seeds%-*}" "${seeds#*-}") ;; esac
mkdir -p "$out"
run_one() { # NAME OPTS SEED
    local name=$1 opts=${2//@/ } s=$3 d="$out/$1-$3" pk=()
    mkdir -p "$d"
    [ "$grains" -gt 0 ] && pk=(--grains "$grains")
    # shellcheck disable=SC2086
    "$bin/pack" --seed "$s" "${pk[@]}" | "$bin/cement" |
        "$bin/assemble" --loading confined --confinement "$conf" $opts >"$d/a.dem" || return
    timeout "${TIMEOUT:-0}" /usr/bin/time -f '%U' -o "$d/cpu" "$bin/load-step" --geometry updated \
        --control displacement --until-strain "$strain" --frames-every 0 --stats="$d/ls.stats" \
        "$d/a.dem" >"$d/r.dem" 2>"$d/ls.err"
    echo $? >"$d/rc"
    "$bin/crack-stats" --band-trials 0 --stats="$d/cs.stats" "$d/r.dem" >/dev/null 2>&1
}
export -f run_one
export out grains conf strain bin TIMEOUT
for c in "$@"; do for s in $seeds; do
    [ -s "$out/${c%%=*}-$s/rc" ] || printf '%s %s %s\n' "${c%%=*}" "${c#*=}" "$s"
done; done | xargs -r -P "$jobs" -L 1 bash -c 'run_one "$0" "$1" "$2"'
{
    printf 'config\tseed\trc\tevents\tpeak_stress\tpeak_strain\tcpu_s\tcontacts_formed\tpartial_failures\tpartial_cracks\tjoint_failures\tjoint_cracks\tsame_events\n'
    for c in "$@"; do for s in $seeds; do
        name=${c%%=*} d="$out/${c%%=*}-$s"
        [ -s "$d/rc" ] || continue
        st() { awk -F'\t' -v k="$1" '$1==k{v=$2} END{print v == "" ? "-" : v}' "$2"; }
        same=-
        base=$(printf '%s' "$name" | sed 's/-r[0-9.]*$//')
        if [ "$base" != "$name" ] && [ -s "$out/$base-$s/r.dem" ]; then
            if cmp -s <("$bin/dem-cat" --section events "$d/r.dem" 2>/dev/null) \
                <("$bin/dem-cat" --section events "$out/$base-$s/r.dem" 2>/dev/null); then same=yes; else same=no; fi
        fi
        pk=$("$bin/dem-cat" --section events "$d/r.dem" 2>/dev/null |
            awk -F'\t' 'NR > 1 && $3 > p { p = $3; e = $5 } END { printf "%.6g\t%.6g", p, e }')
        printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$name" "$s" "$(cat "$d/rc")" \
            "$(st events "$d/ls.stats")" "$pk" "$(tail -1 "$d/cpu" 2>/dev/null || echo -)" \
            "$(st contacts_formed "$d/ls.stats")" "$(st partial_failures "$d/ls.stats")" \
            "$(st partial_cracks "$d/cs.stats")" "$(st joint_failures "$d/ls.stats")" \
            "$(st joint_cracks "$d/cs.stats")" "$same"
    done; done
} >"$out/fjupd.tsv"
cat "$out/fjupd.tsv"
