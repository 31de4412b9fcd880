#!/bin/bash
# SPDX-License-Identifier: GPL-2.0-or-later
# Scaling benchmark (docs/PERFORMANCE.md): pack, cement, assemble,
# load-step and flow per frame from 1 000 to 1 000 000 grains (binary
# streams, --frames-every 0): wall time and peak memory of each tool
# (/usr/bin/time -v), the per-event breakdown of load-step --stats
# (update, solve, factor, search, other), the --exact cost per event and the
# ratio exact / update at each size, and the growth exponents fitted by
# least squares on log(time) against log(grains).
#
# load-step runs the paper's curve (--until-post-peak 0.5) up to PEAK_MAX
# grains (default 100000); the time to the peak is the loop time times
# peak_event / events (the cost per event is nearly constant).  Above
# PEAK_MAX the events to the peak times the per-event cost are too long for
# one sitting, so it runs LIMIT_EVENTS events (default 100) and the time to
# the peak is extrapolated: events to the peak from a power law fitted
# through the measured sizes, times the measured cost per event; the
# to_peak column says which (at 10^6 grains the fit underestimated the events
# to the peak 8.5-fold, 368 against 3 114 measured: docs/PERFORMANCE.md;
# PEAK_MAX=1000000 measures it, about 50 minutes).  --exact runs EXACT_EVENTS events (default 3,
# at least 2): its first event solves with the build's factor, every later
# one refactors, so the cost of an exact event is the loop time less one
# update-mode event, over events - 1.
# usage: pipelines/bench-scaling.sh [MAX_GRAINS]   (default 1000000)
# Writes results/bench/scaling.tsv and results/bench/scaling-fit.tsv.
set -euo pipefail
export LC_ALL=C
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BIN=$ROOT/bin
MAX=${1:-1000000}
PEAK_MAX=${PEAK_MAX:-100000}
LIMIT_EVENTS=${LIMIT_EVENTS:-100}
EXACT_EVENTS=${EXACT_EVENTS:-3}
OUT=${OUT:-$ROOT/results/bench}
TIMEBIN=/usr/bin/time
[ -x "$TIMEBIN" ] || { echo "bench-scaling: needs $TIMEBIN (Debian package 'time')" >&2; exit 1; }
for t in pack cement assemble load-step flow; do
    [ -x "$BIN/$t" ] || { echo "bench-scaling: $BIN/$t missing: run make" >&2; exit 1; }
done
mkdir -p "$OUT"
work=$(mktemp -d "${TMPDIR:-/tmp}/bench-scaling.XXXXXX")
trap 'rm -rf "$work"' EXIT
stat_of() { awk -F'\t' -v k="$1" '$1==k{print $2; exit}' "$2"; }
field() { awk -F': ' -v k="$1" '$1 ~ k {print $2; exit}' "$2"; }
secs() { awk -v t="$1" 'BEGIN{n=split(t,a,":"); s=0; for(i=1;i<=n;i++) s=s*60+a[i]; printf "%.3f", s}'; }
# timed NAME CMD...: run with /usr/bin/time -v; sets T_<NAME> (s) and M_<NAME> (MB)
timed() {
    local name=$1; shift
    "$TIMEBIN" -v -o "$work/$name.time" "$@"
    printf -v "T_$name" '%s' "$(secs "$(field 'Elapsed' "$work/$name.time")")"
    printf -v "M_$name" '%s' "$(( $(field 'Maximum resident' "$work/$name.time") / 1024 ))"
}

tsv=$OUT/scaling.tsv
printf 'grains\tdofs\tpack_s\tpack_MB\tcement_s\tcement_MB\tassemble_s\tassemble_MB\tloadstep_build_s\tloadstep_MB\tevents\tto_peak\tpeak_event\tloadstep_to_peak_s\tupdate_ms\tsolve_ms\tfactor_ms\tsearch_ms\tother_ms\tevent_ms\texact_event_ms\texact_over_update\tflow_frames\tflow_s_per_frame\tflow_MB\n' >"$tsv"
for n in 1000 10000 100000 1000000; do
    [ "$n" -le "$MAX" ] || continue
    timed pack "$BIN/pack" --grains "$n" --seed 1 --format binary >"$work/p.dem"
    timed cement "$BIN/cement" "$work/p.dem" >"$work/c.dem"
    timed assemble "$BIN/assemble" "$work/c.dem" >"$work/a.dem"
    if [ "$n" -le "$PEAK_MAX" ]; then
        timed load "$BIN/load-step" --frames-every 0 --until-post-peak 0.5 --stats "$work/a.dem" \
            >"$work/l.dem" 2>"$work/l.st" || true
        to_peak=measured
    else
        timed load "$BIN/load-step" --frames-every 0 --events "$LIMIT_EVENTS" --stats "$work/a.dem" \
            >"$work/l.dem" 2>"$work/l.st" || true
        to_peak=extrapolated
    fi
    ne=$EXACT_EVENTS
    [ "$ne" -ge 2 ] || ne=2
    "$BIN/load-step" --frames-every 0 --exact --events "$ne" --stats "$work/a.dem" >/dev/null 2>"$work/x.st" || true
    timed flow "$BIN/flow" --stats "$work/l.dem" >/dev/null 2>"$work/f.st"
    awk -F'\t' -v n="$n" -v tp="$to_peak" -v pa="${PEAK_A:-0}" -v pb="${PEAK_B:-1}" \
        -v tpk="$T_pack" -v mpk="$M_pack" -v tce="$T_cement" -v mce="$M_cement" \
        -v tas="$T_assemble" -v mas="$M_assemble" -v mlo="$M_load" -v mfl="$M_flow" \
        -v xf="$work/x.st" -v ff="$work/f.st" '
        FILENAME==xf {x[$1]=$2; next}
        FILENAME==ff {f[$1]=$2; next}
        {s[$1]=$2}
        END{
            ev = s["events"]; loop = s["seconds"] - s["seconds_build"]
            up = 1000*s["seconds_update"]/ev; so = 1000*s["seconds_solve"]/ev
            se = 1000*s["seconds_search"]/ev; e = 1000*loop/ev
            fa = 1000*s["seconds_factor_loop"]/ev   # refactorizations in the loop
            other = e - up - so - se - fa
            exact = (1000*(x["seconds"] - x["seconds_build"]) - e)/(x["events"] - 1)
            if (tp == "measured") { pe = s["peak_event"]; tpeak = loop*pe/ev }
            else { pe = int(pa*exp(pb*log(n)) + 0.5); tpeak = pe*e/1000 }
            printf "%d\t%d\t%s\t%s\t%s\t%s\t%s\t%s\t%.3f\t%s\t%d\t%s\t%d\t%.2f\t%.3f\t%.3f\t%.3f\t%.3f\t%.3f\t%.3f\t%.1f\t%.1f\t%d\t%.4f\t%s\n",
                n, s["dofs"], tpk, mpk, tce, mce, tas, mas, s["seconds_build"], mlo, ev, tp, pe, tpeak,
                up, so, fa, se, other, e, exact, exact/e, f["frames"], f["seconds_solve"]/f["frames"], mfl
        }' "$work/x.st" "$work/f.st" "$work/l.st" >>"$tsv"
    # events to the peak against grains: a power law a n^b fitted (least
    # squares on logs) through the sizes measured so far, for the larger ones
    if [ "$to_peak" = measured ]; then
        printf '%s\t%s\n' "$n" "$(stat_of peak_event "$work/l.st")" >>"$work/peaks"
        read -r PEAK_A PEAK_B < <(awk -F'\t' '{x=log($1); y=log($2); k++; sx+=x; sy+=y; sxx+=x*x; sxy+=x*y}
            END{ if (k < 2) { printf "%.6g 1\n", exp(sy - sx); exit }
                 b=(k*sxy-sx*sy)/(k*sxx-sx*sx); a=exp((sy-b*sx)/k); printf "%.6g %.6g\n", a, b }' "$work/peaks")
    fi
    tail -n 1 "$tsv"
done
column -t -s"$(printf '\t')" "$tsv"

# growth exponents: least squares slope of log(time) on log(grains)
fit=$OUT/scaling-fit.tsv
awk -F'\t' 'NR==1{for(i=1;i<=NF;i++) h[i]=$i; next}
    {for(i=3;i<=NF;i++) if ($i+0 > 0) {x=log($1); y=log($i); n[i]++; sx[i]+=x; sy[i]+=y; sxx[i]+=x*x; sxy[i]+=x*y}}
    END{print "quantity\texponent\tpoints"
        for(i=3;i<=NF;i++) if (n[i] >= 2 && h[i] != "to_peak") {
            d = n[i]*sxx[i]-sx[i]*sx[i]; if (d <= 0) continue
            printf "%s\t%.2f\t%d\n", h[i], (n[i]*sxy[i]-sx[i]*sy[i])/d, n[i] }}' "$tsv" >"$fit"
echo
column -t -s"$(printf '\t')" "$fit"
