#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-2.0-or-later
# The flat-joint model against the paper's model and --bending: the standard
# laboratory tests of `calibrate --predict --confined` (UCS, the direct
# tension test with glued caps, the confined tests at sigma1 / sigma3 = 20,
# 10, 6 held: four confinements with the unconfined one; the frozen
# geometry's proportional path, the only one the flat-joint and frictional
# models run there) for one material per configuration, on the same seeds
# (docs/MODEL-flat-joint.md, "Measured").  Per configuration: the means and
# seed sd of UCS and tensile strength, UCS / T of the means and its per-seed
# mean and sd, the envelope of the mean peaks (q, phi) and the seeds with a
# fitted q <= 1.
#
# usage: pipelines/study-flat-joint.sh OUT SEEDS GRAINS CONFIG...
#   SEEDS "11-14" (calibrate --seeds), GRAINS 650 (calibrate's default size);
#   CONFIG name=material-lines, the lines separated by '@', added to Table 2's
#   E 200 G 400 Ct 10 Cs 20 Cg 80 (a line with one of those keys replaces it), e.g.
#     paper=  bending1=bending 1  frictional=model frictional
#     fj4=model flat-joint@joint_elements 4
# Writes OUT/<config>/{material.txt,summary.txt,stderr,tables} and
# OUT/table.md.  Runs under nice, two configurations at a time.  Env: BIN.
set -eu
[ $# -ge 4 ] || { echo "usage: $0 OUT SEEDS GRAINS CONFIG..." >&2; exit 2; }
out=$1 seeds=$2 grains=$3; shift 3
BIN=${BIN:-bin}
bin=$(cd "$BIN" && pwd)
mkdir -p "$out"
run() { # name lines
    local d=$out/$1
    mkdir -p "$d"
    # Table 2's factors, a config line with the same key replacing one
    { printf 'demrock-material 1\n'
      printf '%s\n' "$2" | tr '@' '\n' | awk 'NF' >"$d/lines"
      for kv in "E 200" "G 400" "Ct 10" "Cs 20" "Cg 80"; do
          grep -q "^${kv%% *} " "$d/lines" || echo "$kv"
      done
      cat "$d/lines"; } >"$d/material.txt"
    nice "$bin/calibrate" --predict "$d/material.txt" --confined --confined-path proportional \
        --seeds "$seeds" --grains "$grains" --out "$d/tables" >"$d/summary.txt" 2>"$d/stderr" ||
        echo "$1: calibrate exit $?" >&2
}
n=0
for c in "$@"; do
    run "${c%%=*}" "${c#*=}" &
    n=$((n + 1))
    [ $((n % 2)) -eq 0 ] && wait
done
wait
{
    echo "| config | UCS (sd) | T (sd) | UCS/T of means | UCS/T per seed (sd) | q, phi of mean peaks | seeds q <= 1 |"
    echo "|---|---|---|---|---|---|---|"
    for c in "$@"; do
        name=${c%%=*} d=$out/${c%%=*}
        v() { awk -F'\t' -v k="$1" '$1==k{print $2}' "$d/summary.txt"; }
        ratio=$(awk -F'\t' 'NR==1{for(i=1;i<=NF;i++)c[$i]=i; next}
            {r=$c["ucs"]/$c["tensile"]; s+=r; ss+=r*r; n++; if ($c["q"]!="nan" && $c["q"]<=1) low++}
            END{m=s/n; sd=n>1?sqrt((ss-n*m*m)/(n-1)):0; printf "%.2f (%.2f)\t%d of %d", m, sd, low, n}' \
            "$d/tables/seeds.tsv")
        printf '| %s | %.4g (%.3g) | %.4g (%.3g) | %.2f | %s | %.2f, %.1f deg | %s |\n' "$name" \
            "$(v ucs_MPa)" "$(v ucs_seed_sd)" "$(v tensile_MPa)" "$(v tensile_seed_sd)" \
            "$(awk -v a="$(v ucs_MPa)" -v b="$(v tensile_MPa)" 'BEGIN{print a/b}')" \
            "${ratio%%	*}" "$(v q_of_mean_peaks)" "$(v friction_angle_of_mean_peaks_deg)" \
            "${ratio##*	}"
    done
} >"$out/table.md"
cat "$out/table.md"
