# SPDX-License-Identifier: GPL-2.0-or-later
# flow on the deformed geometry (docs/MODEL-flow.md, "Conduits"): on a
# stream whose last load-step ran with --geometry updated, a conduit opens
# by the change of the centre distance along the deformed line of centres,
# |d0 + u_b - u_a| - |d0|, not by (u_b - u_a).n of the packed direction.
# A hand-made ladder (2 x NY grains, a rung bond per row, a column bond
# per row pair) whose right column is sheared upward: the rungs turn, so the
# two rules differ; k_yy (the rungs in series) and k_xx (each pore's two
# column conduits in series, pores in parallel) are computed here in awk
# from the deformed geometry.  Then a small load-step --geometry updated
# run: the header key, inflow = outflow, and flow conservation at every
# pore with the conductances recomputed from the deformed positions
# (tests/flow_pressures.py).
. "$TESTS/lib.sh"

NY=6
# ladder HISTORY: grains at x = 0.5, 1.5 and y = 0.5 .. NY - 0.5 (spacing
# 1, radius 0.45: gap 0.1), bonds width 0.3, length 0.1; frame 1 moves the
# right column's grain of row i up by s_i = 0.1 + 0.05 i.
ladder() {
    awk -v ny=$NY -v hist="$1" 'BEGIN {
        printf "DEMSTREAM 1 text\nbox_width 2\nbox_height %d\nunits mm\n", ny
        if (hist != "") print "history " hist
        print "end_header"
        printf "section grains %d\nid\tx\ty\tr\ni\tf\tf\tf\n", 2 * ny
        for (i = 0; i < ny; i++) for (c = 0; c < 2; c++) printf "%d\t%.17g\t%.17g\t0.45\n", 2 * i + c, 0.5 + c, 0.5 + i
        nb = 0
        for (i = 0; i < ny; i++) { A[nb] = 2 * i; B[nb++] = 2 * i + 1 }                       # rungs
        for (i = 0; i + 1 < ny; i++) for (c = 0; c < 2; c++) { A[nb] = 2 * i + c; B[nb++] = 2 * i + 2 + c }
        printf "section bonds %d\nid\ta\tb\twidth\tlength\tgap\ni\ti\ti\tf\tf\tf\n", nb
        for (k = 0; k < nb; k++) printf "%d\t%d\t%d\t0.3\t0.1\t0.1\n", k, A[k], B[k]
        print "section frames 2"
        print "frame\tevent\tload_factor\taxial_strain\tu_bottom\tu_top\tu_left\tu_right"
        print "i\ti\tf\tf\tf\tf\tf\tf"
        print "0\t0\t0\t0\t0\t0\t0\t0"
        print "1\t0\t1\t0\t0\t0\t0\t0"
        printf "section displacements %d\nframe\tgrain\tux\tuy\trot\ni\ti\tf\tf\tf\n", 4 * ny
        for (f = 0; f < 2; f++) for (g = 0; g < 2 * ny; g++)
            printf "%d\t%d\t0\t%.17g\t0\n", f, g, (f == 1 && g % 2 == 1) ? 0.1 + 0.05 * int(g / 2) : 0
        print "end_stream"
    }'
}
ladder "load-step 0.1.0 --geometry updated --control displacement" >upd.dem
ladder "load-step 0.1.0 --until-post-peak 0.5" >frz.dem
"$BIN/flow" --layer-thickness 1 --stats upd.dem >updf.dem 2>upd.stats
check "updated ladder: flow runs" test $? -eq 0
"$BIN/flow" --layer-thickness 1 --stats frz.dem >frzf.dem 2>frz.stats
check "frozen ladder: flow runs" test $? -eq 0
check "updated: header flow_geometry updated" test "$(header_value flow_geometry updf.dem)" = updated
check "frozen: no flow_geometry key" bash -c "! grep -q '^flow_geometry' frzf.dem"
check "updated: pores and conduits as the ladder has them ($NY - 1 pores, $((3 * NY - 2)) conduits)" \
    test "$(stat_of pores upd.stats) $(stat_of conduits upd.stats)" = "$((NY - 1)) $((3 * NY - 2))"

# The prediction.  Conductance g = pi r^4 / (8 l), l = 0.3.  k_yy: the NY
# rungs in series (bottom wall, pores 0..NY-2, top wall), r_i = 0.1 +
# sqrt(1 + s_i^2) - 1; k_yy = Q H / (span_x t) with H = NY, span_x = 1,
# t = 1.  k_xx: pore p's left conduit (left column, unmoved, r = 0.1) and
# right conduit (right column, stretched by s_{p+1} - s_p = 0.05 along
# itself: r = 0.15) in series, the NY - 1 pores in parallel (every pore at
# the same pressure, so no flow along the rungs); k_xx = Q W / (span_y t),
# W = 2, span_y = NY - 1.
predict() {
    awk -v ny=$NY -v frame="$1" 'BEGIN {
        pi = 3.14159265358979323846; l = 0.3
        for (i = 0; i < ny; i++) { s = frame ? 0.1 + 0.05 * i : 0; r = 0.1 + sqrt(1 + s * s) - 1
                                   R += 8 * l / (pi * r ^ 4) }
        kyy = (1 / R) * ny / 1
        gl = pi * 0.1 ^ 4 / (8 * l); gr = pi * (0.1 + (frame ? 0.05 : 0)) ^ 4 / (8 * l)
        kxx = (ny - 1) * (gl * gr / (gl + gr)) * 2 / (ny - 1)
        printf "%.17g %.17g\n", kyy, kxx }'
}
perm() { "$BIN/dem-cat" --section permeability "$2" | awk -F'\t' -v f="$1" -v c="$3" \
    'NR==1{for(i=1;i<=NF;i++)if($i==c)k=i;next} $1==f{print $k}'; }
read -r kyy0 kxx0 < <(predict 0)
read -r kyy1 kxx1 < <(predict 1)
check "frame 0: k_yy = the rungs in series ($(perm 0 updf.dem kyy) vs $kyy0, 1e-12)" \
    close_rel "$(perm 0 updf.dem kyy)" "$kyy0" 1e-12
check "frame 0: k_xx = the column conduits ($(perm 0 updf.dem kxx) vs $kxx0, 1e-12)" \
    close_rel "$(perm 0 updf.dem kxx)" "$kxx0" 1e-12
check "updated, frame 1: k_yy of the turned rungs opened by sqrt(1 + s^2) - 1 ($(perm 1 updf.dem kyy) vs $kyy1, 1e-12)" \
    close_rel "$(perm 1 updf.dem kyy)" "$kyy1" 1e-12
check "updated, frame 1: k_xx ($(perm 1 updf.dem kxx) vs $kxx1, 1e-12)" \
    close_rel "$(perm 1 updf.dem kxx)" "$kxx1" 1e-12
check "the rungs' opening matters: predicted k_yy rises by more than 50 % ($kyy1 / $kyy0)" \
    awk -v a="$kyy1" -v b="$kyy0" 'BEGIN{exit !(a > 1.5 * b)}'
check "frozen, frame 1: the rungs moved across their packed direction keep L (k_yy/k0 = 1)" \
    test "$(perm 1 frzf.dem kyy_rel)" = 1
check "frozen, frame 1: k_xx as the updated one (the column bonds move along themselves)" \
    close_rel "$(perm 1 frzf.dem kxx)" "$kxx1" 1e-12
check "flow balance of every frame <= 1e-12" \
    awk -F'\t' 'NR>1 && !($6 <= 1e-12){bad=1} END{exit bad}' <("$BIN/dem-cat" --section permeability updf.dem)
check "only the frames' k changed: conduits section identical to the frozen run's" \
    cmp -s <("$BIN/dem-cat" --section conduits updf.dem) <("$BIN/dem-cat" --section conduits frzf.dem)
"$BIN/flow" --layer-thickness 1 frzf.dem >refrz.dem 2>/dev/null
check "flow on a frozen stream removes a stale flow_geometry (none here, none written)" \
    bash -c "! grep -q '^flow_geometry' refrz.dem"
awk '/^history load-step/{print "history load-step 0.1.0 --until-strain 0.01"; next} {print}' updf.dem >relaunched.dem
"$BIN/flow" --layer-thickness 1 relaunched.dem >relf.dem 2>/dev/null
check "a later frozen load-step in the history: the key is dropped, k_yy/k0 = 1" \
    test "$(grep -c '^flow_geometry' relf.dem) $(perm 1 relf.dem kyy_rel)" = "0 1"

# A small run on the updated geometry: 120 grains, the laboratory's
# boundaries, displacement control to 0.6 % strain.
if "$BIN/pack" --seed 1 --grains 120 | "$BIN/cement" >cem.dem &&
    "$BIN/assemble" --loading confined --confinement 3 --E 200 --G 400 --Ct 10 --Cs 20 --Cg 80 \
        --model frictional --sides membrane --platen-friction 0.5 cem.dem >asm.dem; then
    "$BIN/load-step" --geometry updated --control displacement --until-strain 0.006 \
        --until-post-peak 0.5 asm.dem >run.dem 2>run.err
    rc=$?
    check "load-step --geometry updated ran (exit $rc: 0, 3 or 5, events kept)" test $rc -eq 0 -o $rc -eq 3 -o $rc -eq 5
    "$BIN/flow" --pressures --stats run.dem 2>run.stats | "$BIN/dem-cat" --format text >runf.dem
    check "updated run: header flow_geometry updated" test "$(header_value flow_geometry runf.dem)" = updated
    nf=$(stat_of frames run.stats)
    check "updated run: $nf frames, flow balance <= $BALANCE_LIMIT ($(stat_of flow_balance run.stats))" \
        awk -v n="$nf" -v b="$(stat_of flow_balance run.stats)" -v t=$BALANCE_LIMIT 'BEGIN{exit !(n >= 3 && b <= t)}'
    "$PYTHON" "$TESTS/flow_pressures.py" runf.dem updated-run real
    # the same pressures against the small-displacement rule's conductances
    # (the key removed, so the checker recomputes (u_b - u_a).n): flow is
    # not conserved, so the check above tells the two rules apart
    grep -v '^flow_geometry ' runf.dem >lin.dem
    "$PYTHON" "$TESTS/flow_pressures.py" lin.dem small-rule real >lin.out
    check "the small-displacement rule's conductances do not conserve flow on these pressures ($(grep -o 'worst [^ ]*' lin.out | head -1))" \
        grep -q '^not ok - small-rule: flow conservation' lin.out
    # the run's last frame: the largest difference of the two rules' openings,
    # from the positions (awk on dem-cat's tables)
    last=$((nf - 1))
    diff=$(awk -F'\t' -v f=$last 'FILENAME==ARGV[1] && FNR>1 {x[$1]=$2; y[$1]=$3; next}
        FILENAME==ARGV[2] && FNR>1 && $1==f {ux[$2]=$3; uy[$2]=$4; next}
        FILENAME==ARGV[3] && FNR>1 && $3>=0 { a=$2; b=$3; dx=x[b]-x[a]; dy=y[b]-y[a]; d=sqrt(dx*dx+dy*dy)
            Dx=ux[b]-ux[a]; Dy=uy[b]-uy[a]; e=sqrt((dx+Dx)^2+(dy+Dy)^2)-d-(Dx*dx+Dy*dy)/d
            if (e<0) e=-e; if (e>m) m=e }
        END{printf "%.3g\n", m}' <("$BIN/dem-cat" --section grains runf.dem) \
        <("$BIN/dem-cat" --section displacements runf.dem) <("$BIN/dem-cat" --section bonds runf.dem))
    check "updated run: the rules differ by up to $diff mm at the last frame (> 1e-6)" \
        awk -v d="$diff" 'BEGIN{exit !(d > 1e-6)}'
else
    notok "pack | cement | assemble for the updated run"
fi
