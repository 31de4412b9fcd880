#!/bin/bash
# SPDX-License-Identifier: GPL-2.0-or-later
# Benchmark of `calibrate` (docs/MODEL-calibration.md): the Berea
# calibration (fixtures/rocks/berea.rock: UCS, tensile strength and the
# friction angle, whose confined tests make it the slow one) on 8 seeds of
# 650 grains, as `make calibrate ROCK=berea` runs it.  Prints the wall and
# cpu time, the evaluations, the specimen runs, the time split (building the
# systems, the event loops) and the z of every target; the tables go to
# results/bench/calibrate-berea/.
# usage: pipelines/bench-calibrate.sh   (SEEDS, GRAINS to change the ensemble, OUT the folder)
set -euo pipefail
export LC_ALL=C
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BIN=$ROOT/bin
SEEDS=${SEEDS:-1-8} GRAINS=${GRAINS:-650}
[ -x "$BIN/calibrate" ] || { echo "bench-calibrate: $BIN/calibrate missing: run make" >&2; exit 1; }
OUT=${OUT:-$ROOT/results/bench/calibrate-berea}
mkdir -p "$OUT"
t0=$(date +%s.%N)
/usr/bin/time -f '%U %S' -o "$OUT/cpu.txt" "$BIN/calibrate" --seeds "$SEEDS" --grains "$GRAINS" \
    --out "$OUT" "$ROOT/fixtures/rocks/berea.rock" > "$OUT/summary.tsv" 2> "$OUT/warnings.txt"
t1=$(date +%s.%N)
sv() { awk -F'\t' -v k="$1" '$1==k{print $2; exit}' "$OUT/summary.tsv"; }
printf 'calibrate berea: seeds %s, %s grains: wall %.1f s, cpu %.1f s; %s evaluations, %s specimen runs (build %.1f s, events %.1f s)\n' \
    "$SEEDS" "$GRAINS" "$(awk -v a="$t0" -v b="$t1" 'BEGIN{print b - a}')" "$(awk '{print $1 + $2}' "$OUT/cpu.txt")" \
    "$(sv evaluations)" "$(sv specimen_runs)" "$(sv seconds_build)" "$(sv seconds_events)"
awk -F'\t' 'NR>1 && $4!="nan" {printf "  %-16s target %-8.4g achieved %-8.4g seed sd %-8.4g z %+.2f\n", $1, $4, $6, $7, $8}' "$OUT/achieved.tsv"
