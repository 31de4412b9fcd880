#!/bin/bash
# SPDX-License-Identifier: GPL-2.0-or-later
# The stability interval's effect on the frictional peak (docs/PERFORMANCE.md
# "Stability check: cost against interval"): per
# specimen size and seed, the biaxial frictional scene (assemble --model
# frictional, Table 2, ratio 4; the stop rule of make biaxial-frictional)
# run with the check at every event (--stability-every 1, the reference)
# and every N events; the relative change of the peak load factor and the
# cpu time over the reference's.  A size "paper" is pack's default box
# (10 x 20 mm, about 650 grains), the others pack --grains N.
# Usage: pipelines/bench-stability.sh   (env: STAB_SIZES="paper 2600 10000",
# STAB_SEEDS="1 2 3 4 5 6 7 8", STAB_INTERVALS="10 50", OUT=results/bench,
# STAB_STOP: the stop rule, default make biaxial-frictional's; at 2 600
# grains and more a run to it costs minutes at N = 1: "--until-post-peak
# 0.5" stops at the first fall, which is enough for the peak)
# Writes OUT/stability-runs.tsv (every run), OUT/stability.tsv (per size and
# interval) and, when bench-accuracy.sh's OUT/accuracy.tsv is there, redraws
# the trade figure OUT/accuracy-pareto.png with these points in it.
set -euo pipefail
export LC_ALL=C
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BIN=$ROOT/bin
SIZES=${STAB_SIZES:-paper 2600 10000}
SEEDS=${STAB_SEEDS:-1 2 3 4 5 6 7 8}
INTERVALS=${STAB_INTERVALS:-10 50}
STOP=${STAB_STOP:---until-post-peak 0.5 --post-peak-window 25 --until-strain 0.05}
OUT=${OUT:-$ROOT/results/bench}
mkdir -p "$OUT"
work=$(mktemp -d "${TMPDIR:-/tmp}/bench-stability.XXXXXX")
trap 'rm -rf "$work"' EXIT
stat_of() { awk -F'\t' -v k="$1" '$1==k{print $2; exit}' "$2"; }
# the cpu seconds (user + sys) and the stats of one run
run() { # SPEC EVERY -> "cpu peak events"
    # shellcheck disable=SC2086
    /usr/bin/time -f '%U %S' -o "$work/t" "$BIN/load-step" $STOP --frames-every 0 --format binary \
        --stability-every "$2" --stats "$1" >/dev/null 2>"$work/s" || true
    printf '%s\t%s\t%s\n' "$(awk '{printf "%.3f", $1 + $2}' "$work/t")" \
        "$(stat_of peak_load_factor "$work/s")" "$(stat_of events "$work/s")"
}
runs=$OUT/stability-runs.tsv
printf 'size\tseed\tinterval\tcpu_seconds\tpeak_load_factor\tevents\tpeak_change\tcpu_over_every_1\n' >"$runs"
for n in $SIZES; do
    for seed in $SEEDS; do
        grains=(); [ "$n" = paper ] || grains=(--grains "$n")
        "$BIN/pack" --seed "$seed" "${grains[@]}" --format binary | "$BIN/cement" |
            "$BIN/assemble" --model frictional --ratio 4 --format binary >"$work/a.dem"
        IFS=$'\t' read -r c1 p1 e1 < <(run "$work/a.dem" 1)
        printf '%s\t%s\t1\t%s\t%s\t%s\t0\t1\n' "$n" "$seed" "$c1" "$p1" "$e1" | tee -a "$runs"
        for N in $INTERVALS; do
            IFS=$'\t' read -r c p e < <(run "$work/a.dem" "$N")
            awk -v n="$n" -v s="$seed" -v N="$N" -v c="$c" -v p="$p" -v e="$e" -v c1="$c1" -v p1="$p1" \
                'BEGIN{printf "%s\t%s\t%s\t%s\t%s\t%s\t%.6g\t%.4g\n", n, s, N, c, p, e, (p - p1) / p1, c / c1}' |
                tee -a "$runs"
        done
    done
done
# per size and interval: seeds, the peak's largest and mean |change|, the
# seeds it moves by more than 1 %, the mean cpu ratio
agg=$OUT/stability.tsv
awk -F'\t' 'NR==1 || $3==1 {next}
    { k=$1 "\t" $3; if(!(k in n)) o[++no]=k; n[k]++; a=$7<0?-$7:$7; s[k]+=a; if(a>mx[k])mx[k]=a
      moved[k]+=a>0.01; c[k]+=$8 }
    END{ print "size\tinterval\tseeds\tpeak_change_max\tpeak_change_mean\tseeds_moved_1pct\tcpu_over_every_1"
         for(i=1;i<=no;i++){k=o[i]; printf "%s\t%d\t%.3g\t%.3g\t%d\t%.3g\n", k, n[k], mx[k], s[k]/n[k], moved[k], c[k]/n[k]} }' \
    "$runs" >"$agg"
column -t -s"$(printf '\t')" "$agg"
if command -v gnuplot >/dev/null && [ -s "$OUT/accuracy.tsv" ]; then
    gnuplot -c "$ROOT/pipelines/figures/bench-pareto.gp" "$OUT/accuracy-pareto.png" "$OUT/accuracy.tsv" "$agg"
    echo "figure: $OUT/accuracy-pareto.png (with the stability intervals)"
fi
