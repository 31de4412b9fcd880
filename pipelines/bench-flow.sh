#!/bin/bash
# SPDX-License-Identifier: GPL-2.0-or-later
# Benchmark of `flow` (docs/MODEL-flow.md, Performance): synthetic
# specimens (fixtures/flow_grid.awk) of about 1e3, 1e4, 1e5 and 1e6 pores,
# each with frame 0 and FRAMES deformed frames (axial compression growing
# frame by frame).  For each size: the pore-network build, one permeability
# evaluation (both directions) of the undeformed specimen, and the cost per
# deformed frame with the direct solver and with PCG, plus the worst
# relative difference of PCG's k from the direct one.  Best of REPEAT runs.
# usage: pipelines/bench-flow.sh [MAX_PORES]   (default 1000000)
set -euo pipefail
export LC_ALL=C
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BIN=$ROOT/bin
MAX=${1:-1000000}
FRAMES=${FRAMES:-4}
REPEAT=${REPEAT:-3}
ORDERING=${ORDERING:-auto}   # flow --ordering
for t in flow dem-cat; do
    [ -x "$BIN/$t" ] || { echo "bench-flow: $BIN/$t missing: run make" >&2; exit 1; }
done
work=$(mktemp -d "${TMPDIR:-/tmp}/bench-flow.XXXXXX")
trap 'rm -rf "$work"' EXIT
stat_of() { awk -F'\t' -v k="$1" '$1==k{print $2; exit}' "$2"; }
best() { # best (smallest) of REPEAT runs of: flow ARGS, for stat KEY
    local key=$1; shift
    local b=""
    for ((r = 0; r < REPEAT; r++)); do
        "$BIN/flow" --ordering "$ORDERING" --stats "$@" >/dev/null 2>"$work/st"
        local v; v=$(stat_of "$key" "$work/st")
        b=$(awk -v a="$b" -v v="$v" 'BEGIN{print (a=="" || v<a) ? v : a}')
    done
    echo "$b"
}
# Append FRAMES deformed frames: uy = -e y, ux = 0.3 e x, e = 0.002 f.
add_frames() {
    awk -v F="$FRAMES" -F'\t' '
    /^box_height /{H=$0; sub(/^box_height /,"",H)} /^box_width /{W=$0; sub(/^box_width /,"",W)}
    /^section grains /{split($0, w, " "); n=w[3]; g=1; k=0; print; next}
    g && ++k>2 {X[k-3]=$2; Y[k-3]=$3; if (k==n+2) g=0}
    /^end_stream$/{
        print "section frames " F+1
        print "frame\tevent\tload_factor\taxial_strain\tu_bottom\tu_top\tu_left\tu_right"
        print "i\ti\tf\tf\tf\tf\tf\tf"
        for (f = 0; f <= F; f++) { e = 0.002 * f
            printf "%d\t%d\t%.17g\t%.17g\t0\t%.17g\t0\t%.17g\n", f, f, f, e, -e * H, 0.3 * e * W }
        print "section displacements " (F+1) * n
        print "frame\tgrain\tux\tuy\trot"
        print "i\ti\tf\tf\tf"
        for (f = 0; f <= F; f++) { e = 0.002 * f
            for (i = 0; i < n; i++) printf "%d\t%d\t%.9g\t%.9g\t0\n", f, i, 0.3 * e * X[i], -e * Y[i] }
    }
    {print}'
}
printf '%-9s %-9s %-9s %-9s %-10s %-10s %-10s %-9s\n' pores conduits build_s eval_s \
    direct_s/fr pcg_s/fr pcg_iter/fr pcg_err
for N in 27 83 259 817; do
    pores_est=$(( 3 * (N - 1) * (N - 1) / 2 ))
    [ "$pores_est" -le "$MAX" ] || continue
    awk -v nx=$N -v ny=$N -v seed=11 -f "$ROOT/fixtures/flow_grid.awk" | "$BIN/dem-cat" --format binary >"$work/spec.dem"
    awk -v nx=$N -v ny=$N -v seed=11 -f "$ROOT/fixtures/flow_grid.awk" | add_frames |
        "$BIN/dem-cat" --format binary >"$work/frames.dem"
    build=$(best seconds_network "$work/spec.dem")
    eval_s=$(best seconds_solve "$work/spec.dem")
    "$BIN/flow" --stats "$work/spec.dem" >/dev/null 2>"$work/st0"
    pores=$(stat_of pores "$work/st0"); conduits=$(stat_of conduits "$work/st0")
    d=$(best seconds_solve "$work/frames.dem")
    p=$(best seconds_solve --solver pcg "$work/frames.dem")
    "$BIN/flow" --ordering "$ORDERING" "$work/frames.dem" | "$BIN/dem-cat" --section permeability >"$work/kd"
    "$BIN/flow" --ordering "$ORDERING" --stats --solver pcg "$work/frames.dem" 2>"$work/stp" | "$BIN/dem-cat" --section permeability >"$work/kp"
    it=$(stat_of pcg_iterations "$work/stp")
    err=$(paste "$work/kd" "$work/kp" | awk -F'\t' 'NR>1{for(c=2;c<=3;c++){d=$c-$(c+6); if(d<0)d=-d; if(d/$c>w)w=d/$c}} END{printf "%.2g", w+0}')
    # The frame-0 solve includes the symbolic analyses; the frames after
    # it are what one more load step costs.
    awk -v p="$pores" -v c="$conduits" -v b="$build" -v e="$eval_s" -v d="$d" -v q="$p" -v it="$it" \
        -v F="$FRAMES" -v err="$err" 'BEGIN{
        printf "%-9d %-9d %-9.4g %-9.4g %-10.4g %-10.4g %-10.1f %-9s\n", p, c, b, e,
            (d - e) / F, (q - e) / F, it / (2 * F), err }'
done
