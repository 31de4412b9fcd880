#!/bin/bash
# SPDX-License-Identifier: GPL-2.0-or-later
# Benchmark of the frictional model's cost: the
# mean event of load-step on one specimen (seed 1, frames off, binary)
# under the paper's rules and under --model frictional, the stability check
# off, every 10 events and every event, and the frictional model's slip
# loops (combined, the default; secant; reference) with the check off.
# Wall times on a shared machine scatter by 1.5-4 x; the cpu columns (the
# process's user + sys, less that of a one-event run) are the ones to compare.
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

# cpu seconds (user + sys) of a load-step run; its --stats in $T/s.txt
cpu_run() {
    /usr/bin/time -f '%U %S' -o "$T/t.txt" "$BIN/load-step" --stats --frames-every 0 \
        --format binary "$@" >/dev/null 2>"$T/s.txt" || true
    awk '{printf "%.3f", $1 + $2}' "$T/t.txt"
}
declare -A cpu1 paper_ms paper_cpu
for model in paper frictional; do # the build and one event: subtracted from every run
    cpu1[$model]=$(cpu_run --events 1 --stability-every 0 "$T/$model.dem")
done

echo "# the frictional model against the paper's rules, $GRAINS grains, seed 1 (frames off, binary)"
echo "# event_ms = (load-step seconds - seconds_build) / events (wall, as load-step times it);"
echo "# cpu_ms = (cpu of the run - cpu of --events 1) / (events - 1); passes = slip passes per"
echo "# event; check_ms = the stability check's seconds per event; ratios against the paper's"
echo "# rules at the same stability interval"
printf '%-11s %-10s %-9s %7s %9s %10s %8s %8s %10s %8s %8s\n' model slip-loop stability events \
    build_s event_ms cpu_ms passes check_ms ratio cpu_ratio
run() { # model slip-loop stability-every events
    local model=$1 loop=$2 every=$3 ev=$4 extra=()
    [ "$model" = frictional ] && extra=(--slip-loop "$loop")
    local cpu n ms cms passes chk ratio=- cratio=-
    cpu=$(cpu_run --events "$ev" --stability-every "$every" "${extra[@]}" "$T/$model.dem")
    n=$(stat_of events "$T/s.txt")
    ms=$(awk -F'\t' '{s[$1]=$2} END{printf "%.1f", 1000*(s["seconds"] - s["seconds_build"])/s["events"]}' "$T/s.txt")
    cms=$(awk -v c="$cpu" -v c1="${cpu1[$model]}" -v n="$n" 'BEGIN{printf "%.1f", 1000*(c - c1)/(n - 1)}')
    passes=$(awk -F'\t' '{s[$1]=$2} END{printf "%.2f", s["slip_iterations"]/s["events"]}' "$T/s.txt")
    chk=$(awk -F'\t' '{s[$1]=$2} END{printf "%.1f", 1000*s["seconds_stability"]/s["events"]}' "$T/s.txt")
    if [ "$model" = paper ]; then
        paper_ms[$every]=$ms paper_cpu[$every]=$cms
    else
        ratio=$(awk -v a="$ms" -v b="${paper_ms[$every]}" 'BEGIN{printf "%.2f", a/b}')
        cratio=$(awk -v a="$cms" -v b="${paper_cpu[$every]}" 'BEGIN{printf "%.2f", a/b}')
    fi
    printf '%-11s %-10s %-9s %7s %9.1f %10s %8s %8s %10s %8s %8s\n' "$model" "${extra[1]:--}" \
        "$every" "$n" "$(stat_of seconds_build "$T/s.txt")" "$ms" "$cms" "$passes" "$chk" \
        "$ratio" "$cratio"
}
for every in 0 10; do
    run paper - "$every" "$EVENTS"
    run frictional combined "$every" "$EVENTS"
done
run frictional secant 0 "$EVENTS"
run frictional reference 0 "$EVENTS"
run paper - 1 "$EVENTS1"
run frictional combined 1 "$EVENTS1"
