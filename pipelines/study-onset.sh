#!/bin/bash
# SPDX-License-Identifier: GPL-2.0-or-later
# What sets the onset of damage: the onset measures, peak,
# modulus, coordination and the bond-length (gap) distribution of default
# 645-grain specimens (10 x 20 mm, density 0.64, biaxial 4:1) under each
# packing method, minimum gap, l_min and stiffness length, 8 seeds each
# (relax-0.49: the relaxed packing at the density RSA jams at, to separate
# the method from the density).
# Measured, not tuned: every variant changes one thing against the default.
# Writes one row per variant and seed (TSV) to stdout; the means and
# standard deviations are in docs/MODEL-pack-cement.md.
#
# usage: pipelines/study-onset.sh [SEEDS] > onset-study.tsv
#        (SEEDS: how many, default 8; BIN: the tools, default ./bin;
#         STUDY_KEEP=DIR keeps the per-run files there; STUDY_ONLY=NAME runs
#         only the variants whose name matches this extended regex)
set -euo pipefail
nseed=${1:-8}
BIN=${BIN:-$(cd "$(dirname "$0")/.." && pwd)/bin}
work=${STUDY_KEEP:-$(mktemp -d "${TMPDIR:-/tmp}/study-onset.XXXXXX")}
mkdir -p "$work"
[ -n "${STUDY_KEEP:-}" ] || trap 'rm -rf "$work"' EXIT

# name | pack options | cement options | assemble options
variants=(
    "default|||"
    "rsa|--method rsa --accept-jamming||"
    "relax-0.49|--density 0.49||"
    "min-gap-0.01|--min-gap 0.01||"
    "min-gap-0.05|--min-gap 0.05||"
    "l-min-0.05||--l-min 0.05|"
    "centre|||--stiffness-length centre"
    "rsa-centre|--method rsa --accept-jamming||--stiffness-length centre"
    "min-gap-0.05-centre|--min-gap 0.05||--stiffness-length centre"
)

printf 'variant\tseed\tgrains\tdensity\tbonds\tcoordination\tfloored_fraction\tgap_p10\tgap_median\tgap_p90\tgap_over_d_median\t'
printf 'peak_load_factor\tpeak_axial_stress\tmodulus\tevents\tonset_first_crack\tonset_initiation\tonset_nonlinear\tonset_damage\tstatus\n'
for v in "${variants[@]}"; do
    IFS='|' read -r name popt copt aopt <<<"$v"
    if [ -n "${STUDY_ONLY:-}" ] && ! [[ $name =~ ^(${STUDY_ONLY})$ ]]; then continue; fi
    for seed in $(seq 1 "$nseed"); do
        d="$work/$name-$seed"
        mkdir -p "$d"
        # shellcheck disable=SC2086 # the option strings split on purpose
        "$BIN/pack" --seed "$seed" $popt --stats 2>"$d/pack.stats" |
            "$BIN/cement" $copt --stats 2>"$d/cement.stats" >"$d/cemented.dem"
        # shellcheck disable=SC2086
        if ! { "$BIN/assemble" $aopt "$d/cemented.dem" 2>"$d/assemble.err" |
            "$BIN/load-step" --until-post-peak 0.5 2>"$d/load-step.err" |
            "$BIN/crack-stats" --out "$d/o" --onset-fraction 0.01 --stats 2>"$d/crack.stats"; }; then
            # a specimen that carries no load is a result too: a row of
            # empty numbers, the message in the status column
            why=$(cat "$d/assemble.err" "$d/load-step.err" | grep -v warning | head -1 | tr '\t' ' ')
            printf '%s\t%s%s\t%s\n' "$name" "$seed" "$(printf '\t%.0s' $(seq 17))" "failed: $why"
            continue
        fi
        st() { awk -F'\t' -v k="$1" '$1==k{print $2; exit}' "$2"; }
        # gap distribution of the grain-grain bonds (mm), and gap over the
        # mean diameter of the pair
        awk -F'\t' '
            /^section grains /{s=1; next} /^section bonds /{s=2; next} /^section /{s=0}
            s==1 && $1 ~ /^[0-9]+$/ {r[$1]=$4}
            s==2 && $1 ~ /^[0-9]+$/ && $3 >= 0 {print $6 "\t" $6/(r[$2]+r[$3])}' \
            "$d/cemented.dem" >"$d/gaps.tsv"
        q() { # q COLUMN FRACTION: the FRACTION quantile of a gaps.tsv column
            cut -f "$1" "$d/gaps.tsv" | sort -g |
                awk -v f="$2" '{v[NR]=$1} END{printf "%.6g", v[int(f*(NR-1))+1]}'
        }
        gaps="$(q 1 0.1)	$(q 1 0.5)	$(q 1 0.9)	$(q 2 0.5)"
        # modulus: axial stress over axial strain at the first event (the
        # elastic response under the 4:1 biaxial load; nothing failed before)
        mod=$(awk -F'\t' 'NR==3{print ($6 > 0 ? $4/$6 : "")}' "$d/o/curve.tsv")
        pk=$(awk -F'\t' 'NR>1 && $2+0 > m {m=$2+0; s=$4} END{print s}' "$d/o/curve.tsv")
        bonds=$(st bonds "$d/cement.stats")
        floored=$(st floored "$d/cement.stats")
        printf '%s\t%s\t%s\t%.5f\t%s\t%.4f\t%.4f\t%s\t%.6g\t%.6g\t%s\t%s\t%s\t%s\t%s\t%s\tok\n' \
            "$name" "$seed" "$(st grains "$d/pack.stats")" "$(st areal_density "$d/pack.stats")" \
            "$bonds" "$(st coordination "$d/cement.stats")" \
            "$(awk -v a="$floored" -v b="$bonds" 'BEGIN{print a/b}')" "$gaps" \
            "$(st peak_load_factor "$d/crack.stats")" "$pk" "$mod" "$(st cracks "$d/crack.stats")" \
            "$(st onset_first_crack "$d/crack.stats")" "$(st onset_initiation "$d/crack.stats")" \
            "$(st onset_nonlinear "$d/crack.stats")" "$(st onset_damage "$d/crack.stats")"
    done
done
