#!/bin/bash
# SPDX-License-Identifier: GPL-2.0-or-later
# Benchmark of the frictional model's cost (issue 14, "Performance"): the
# mean event of load-step on one specimen (seed 1, frames off, binary)
# under the paper's rules and under --model frictional, the stability check
# off, every 10 events and every event, and the frictional model's slip
# loops (combined, the default; secant; reference) with the check off.
# Usage: pipelines/bench-frictional.sh [GRAINS [EVENTS [EVENTS_EVERY_1]]]
# (default 100000 150 30: every event's check is one LDL' factorization, so
# that row runs fewer events).  Prints a table on stdout; results in
# docs/PERFORMANCE.md ("The frictional model's cost").
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BIN=$ROOT/bin
GRAINS=${1:-100000}
EVENTS=${2:-150}
EVENTS1=${3:-30}
T=$(mktemp -d "${TMPDIR:-/tmp}/bench-frictional.XXXXXX")
trap 'rm -rf "$T"' EXIT
stat_of() { awk -F'\t' -v k="$1" '$1==k{print $2; exit}' "$2"; }

"$BIN/pack" --grains "$GRAINS" --seed 1 --format binary | "$BIN/cement" >"$T/c.dem"
"$BIN/assemble" --format binary "$T/c.dem" >"$T/paper.dem"
"$BIN/assemble" --format binary --model frictional "$T/c.dem" >"$T/frictional.dem"

echo "# the frictional model against the paper's rules, $GRAINS grains, seed 1 (frames off, binary)"
echo "# event ms = (load-step seconds - seconds_build) / events; passes = slip passes per event"
printf '%-11s %-10s %-9s %7s %9s %10s %8s %10s %8s\n' model slip-loop stability events build_s \
    event_ms passes check_ms ratio
declare -A paper_ms
run() { # model slip-loop stability-every events
    local model=$1 loop=$2 every=$3 ev=$4 extra=()
    [ "$model" = frictional ] && extra=(--slip-loop "$loop")
    "$BIN/load-step" --stats --events "$ev" --frames-every 0 --format binary \
        --stability-every "$every" "${extra[@]}" "$T/$model.dem" >/dev/null 2>"$T/s.txt" || true
    local n ms passes chk ratio=-
    n=$(stat_of events "$T/s.txt")
    ms=$(awk -F'\t' '{s[$1]=$2} END{printf "%.1f", 1000*(s["seconds"] - s["seconds_build"])/s["events"]}' "$T/s.txt")
    passes=$(awk -F'\t' '{s[$1]=$2} END{printf "%.2f", s["slip_iterations"]/s["events"]}' "$T/s.txt")
    chk=$(awk -F'\t' '{s[$1]=$2} END{printf "%.1f", 1000*s["seconds_stability"]/s["events"]}' "$T/s.txt")
    if [ "$model" = paper ]; then
        paper_ms[$every]=$ms
    else
        ratio=$(awk -v a="$ms" -v b="${paper_ms[$every]}" 'BEGIN{printf "%.2f", a/b}')
    fi
    printf '%-11s %-10s %-9s %7s %9.1f %10s %8s %10s %8s\n' "$model" "${extra[1]:--}" "$every" "$n" \
        "$(stat_of seconds_build "$T/s.txt")" "$ms" "$passes" "$chk" "$ratio"
}
for every in 0 10; do
    run paper - "$every" "$EVENTS"
    run frictional combined "$every" "$EVENTS"
done
run frictional secant 0 "$EVENTS"
run frictional reference 0 "$EVENTS"
run paper - 1 "$EVENTS1"
run frictional combined 1 "$EVENTS1"
