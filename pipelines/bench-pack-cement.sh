#!/bin/bash
# SPDX-License-Identifier: GPL-2.0-or-later
# Benchmark of the first two stages: pack --grains N | cement, for 100 000
# and 1 000 000 grains, through a pipe in both encodings.  Prints wall time
# of the pipeline, time and peak RSS of each tool (/usr/bin/time -v), and
# checks the targets: 100k < 30 s; 1M < 5 min and < 2 GB (the two peaks
# added, as both run at once).  Usage: pipelines/bench-pack-cement.sh
# [N ...] (default 100000 1000000).  Run after `make`.
set -euo pipefail
export LC_ALL=C
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BIN=$ROOT/bin
TIMEBIN=/usr/bin/time
[ -x "$TIMEBIN" ] || { echo "bench-pack-cement: needs $TIMEBIN (Debian package 'time')" >&2; exit 1; }
for t in pack cement; do
    [ -x "$BIN/$t" ] || { echo "bench-pack-cement: $BIN/$t missing: run make" >&2; exit 1; }
done
work=$(mktemp -d "${TMPDIR:-/tmp}/bench-pack-cement.XXXXXX")
trap 'rm -rf "$work"' EXIT
sizes=("$@")
[ ${#sizes[@]} -gt 0 ] || sizes=(100000 1000000)

field() { awk -F': ' -v k="$1" '$1 ~ k {print $2; exit}' "$2"; }
secs() { # "h:mm:ss" or "m:ss.ss" -> seconds
    awk -v t="$1" 'BEGIN{n=split(t,a,":"); s=0; for(i=1;i<=n;i++) s=s*60+a[i]; printf "%.2f", s}'; }
stat() { awk -F'\t' -v k="$1" '$1==k{print $2; exit}' "$2"; }

status=0
printf '%-8s %-6s %8s %8s %9s %8s %9s %9s %8s %7s\n' grains format wall_s pack_s pack_MB \
    cement_s cement_MB bonds coord steps
for n in "${sizes[@]}"; do
    for fmt in binary text; do
        t0=$(date +%s.%N)
        "$TIMEBIN" -v -o "$work/pack.time" "$BIN/pack" --grains "$n" --seed 1 --stats \
            --format "$fmt" 2>"$work/pack.err" |
            "$TIMEBIN" -v -o "$work/cement.time" "$BIN/cement" --stats >"$work/out.dem" \
                2>"$work/cement.err"
        t1=$(date +%s.%N)
        wall=$(echo "$t1 - $t0" | bc)
        ps=$(secs "$(field 'Elapsed' "$work/pack.time")")
        cs=$(secs "$(field 'Elapsed' "$work/cement.time")")
        pm=$(( $(field 'Maximum resident' "$work/pack.time") / 1024 ))
        cm=$(( $(field 'Maximum resident' "$work/cement.time") / 1024 ))
        printf '%-8s %-6s %8.2f %8s %9s %8s %9s %9s %8.4f %7s\n' "$n" "$fmt" "$wall" "$ps" "$pm" \
            "$cs" "$cm" "$(stat bonds "$work/cement.err")" "$(stat coordination "$work/cement.err")" \
            "$(stat relax_steps "$work/pack.err")"
        limit_s=300
        [ "$n" -le 100000 ] && limit_s=30
        if awk -v w="$wall" -v l="$limit_s" 'BEGIN{exit !(w > l)}'; then
            echo "bench-pack-cement: $n grains ($fmt) took ${wall} s > ${limit_s} s" >&2
            status=1
        fi
        if [ $((pm + cm)) -gt 2048 ]; then
            echo "bench-pack-cement: $n grains ($fmt) peak $((pm + cm)) MB > 2048 MB" >&2
            status=1
        fi
    done
done
exit $status
