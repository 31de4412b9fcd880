# SPDX-License-Identifier: GPL-2.0-or-later
# flow: the tool on synthetic specimens (fixtures/flow_grid.awk): output
# sections and header keys, pass-through, determinism, a specimen turned
# by 90 degrees, the --matrix-market system solved outside (numpy),
# frames (rigid motion, axial compression, grain fracture, closure),
# the PCG mode against the direct solve, and bad input (each its own check).
. "$TESTS/lib.sh"

grid() { awk -v nx="$1" -v ny="$2" -v seed="${3:-1}" -v pd="${4:-0.5}" -v drop="${5:-0}" \
    -f "$FIXTURES/flow_grid.awk"; }
# col SECTION COLUMN ROW FILE: one value of a section (rows from 0)
col() { "$BIN/dem-cat" --section "$1" "$4" |
    awk -F'\t' -v c="$2" -v r="$3" 'NR==1{for(i=1;i<=NF;i++)if($i==c)k=i;next} NR-2==r{print $k}'; }

grid 12 20 7 >spec.dem
"$BIN/flow" --stats spec.dem >out.dem 2>stats.txt
check "flow runs on a 12 x 20 specimen" test $? -eq 0
for sec in pores conduits permeability; do
    check "output has section $sec" grep -q "^section $sec " out.dem
done
check "header flow_direction both" grep -q '^flow_direction both$' out.dem
check "header flow_units mm^2" grep -q '^flow_units mm^2$' out.dem
check "header flow_layer_thickness = stats layer_thickness" \
    test "$("$BIN/dem-cat" --header flow_layer_thickness out.dem)" = "$(stat_of layer_thickness stats.txt)"
check "grains passed through unchanged" cmp -s <("$BIN/dem-cat" --section grains spec.dem) \
    <("$BIN/dem-cat" --section grains out.dem)
check "bonds passed through unchanged" cmp -s <("$BIN/dem-cat" --section bonds spec.dem) \
    <("$BIN/dem-cat" --section bonds out.dem)
kyy=$(stat_of kyy stats.txt); kxx=$(stat_of kxx stats.txt)
check "k_yy > 0 and k_xx > 0 ($kyy, $kxx)" awk -v a="$kyy" -v b="$kxx" 'BEGIN{exit !(a>0 && b>0)}'
check "stats anisotropy = kyy/kxx" close_rel "$(stat_of anisotropy stats.txt)" \
    "$(awk -v a="$kyy" -v b="$kxx" 'BEGIN{printf "%.17g", a/b}')" 1e-15
check "flow_balance <= 1e-10 ($(stat_of flow_balance stats.txt))" \
    awk -v b="$(stat_of flow_balance stats.txt)" 'BEGIN{exit !(b<=1e-10)}'
check "permeability row = stats kyy" close_rel "$(col permeability kyy 0 out.dem)" "$kyy" 0
check "relative k of frame 0 is 1" test "$(col permeability kyy_rel 0 out.dem)" = 1
check "pores in stats = pores section rows" \
    test "$(stat_of pores stats.txt)" -eq "$(awk '/^section pores /{print $3}' out.dem)"
"$BIN/flow" --stats spec.dem >out2.dem 2>/dev/null
check "same input, same bytes" cmp -s out.dem out2.dem
"$BIN/flow" out.dem >again.dem
check "flow on its own output replaces its sections" test \
    "$(grep -c '^section permeability ' again.dem)" -eq 1
check "... with the same permeability" cmp -s <("$BIN/dem-cat" --section permeability out.dem) \
    <("$BIN/dem-cat" --section permeability again.dem)
"$BIN/flow" --format binary spec.dem | "$BIN/dem-cat" --format text >bin.dem
check "binary output carries the same permeability" cmp -s \
    <("$BIN/dem-cat" --section permeability out.dem) <("$BIN/dem-cat" --section permeability bin.dem)
"$BIN/flow" --direction y spec.dem >y.dem
check "--direction y: kxx written as 0" test "$(col permeability kxx 0 y.dem)" = 0
check "--direction y: same k_yy" test "$(col permeability kyy 0 y.dem)" = "$(col permeability kyy 0 out.dem)"
check "--direction y: header flow_direction y" grep -q '^flow_direction y$' y.dem

# Turned by 90 degrees counter-clockwise: (x, y) -> (H - y, x), box W x H
# -> H x W, walls bottom -> right, top -> left, left -> bottom, right -> top.
awk -F'\t' -v OFS='\t' '
    /^box_width /{W=$0; sub(/^box_width /,"",W)} /^box_height /{H=$0; sub(/^box_height /,"",H)}
    /^end_header$/{print "box_width " H; print "box_height " W; print; next}
    /^box_width |^box_height /{next}
    /^section /{sec=$0; sub(/^section /,"",sec); sub(/ .*/,"",sec); n=0; print; next}
    sec=="grains" && ++n>2 && NF==4 {printf "%s\t%.17g\t%.17g\t%s\n", $1, H-$3, $2, $4; next}
    sec=="bonds" && ++n>2 && NF==6 {m["-1"]=-4; m["-2"]=-3; m["-3"]=-1; m["-4"]=-2;
        if ($3<0) $3=m[$3]; print; next}
    {print}' spec.dem >turned.dem
"$BIN/flow" --stats turned.dem >/dev/null 2>tstats.txt
check "turned: runs" test -s tstats.txt
check "turned 90 degrees: k_yy = old k_xx (1e-12)" close_rel "$(stat_of kyy tstats.txt)" "$kxx" 1e-12
check "turned 90 degrees: k_xx = old k_yy (1e-12)" close_rel "$(stat_of kxx tstats.txt)" "$kyy" 1e-12

# --matrix-market: the frame-0 y system, solved here by numpy (dense LU,
# independent of CHOLMOD): k = (b_out' p) k_factor with A p = b_in.
"$BIN/flow" --matrix-market sys.mtx spec.dem >/dev/null
check "matrix market files written" test -s sys.mtx -a -s sys.mtx.rhs
kmm=$("$PYTHON" - <<'EOF'
import numpy as np
kf = None
rows = []
with open("sys.mtx") as f:
    head = None
    for line in f:
        if line.startswith("%"):
            if "k_factor =" in line:
                kf = float(line.split("k_factor =")[1])
            continue
        if head is None:
            head = [int(v) for v in line.split()]
            continue
        rows.append(line.split())
n = head[0]
A = np.zeros((n, n))
for i, j, v in rows:
    i, j, v = int(i) - 1, int(j) - 1, float(v)
    A[i, j] = v
    A[j, i] = v
with open("sys.mtx.rhs") as f:
    vals = [l for l in f if not l.startswith("%")]
m = [int(v) for v in vals[0].split()]
assert m == [n, 2], m
cols = np.array([float(v) for v in vals[1:]]).reshape(2, n)  # column-major
b_in, b_out = cols[0], cols[1]
p = np.linalg.solve(A, b_in)
print("%.17g" % ((b_out @ p) * kf))
EOF
)
check "matrix market solved by numpy gives k_yy ($kmm vs $kyy, 1e-10)" close_rel "$kmm" "$kyy" 1e-10

# Frames: 0 undeformed, 1 rigid translation, 2 axial (y) compression,
# 3 the same after a grain fracture (event 1, mode 3, of a central grain),
# 4 isotropic compression that closes every conduit.
n=$(awk '/^section grains /{print $3}' spec.dem)
frames() {
    awk -v n="$n" -v G="$1" -v withev="${2:-1}" -F'\t' '
    /^section grains /{g=1; k=0; print; next}
    g && ++k>2 && NF==4 {X[$1]=$2; Y[$1]=$3} g && k==n+2 {g=0}
    /^end_stream$/{
        if (withev) {
            print "section events 1"
            print "event\tload_factor\taxial_stress\tlateral_stress\taxial_strain\tlateral_strain\tvolumetric_strain\telement\tmode\tx\ty\tangle"
            print "i\tf\tf\tf\tf\tf\tf\ti\ti\tf\tf\tf"
            print "1\t1\t1\t0\t0\t0\t0\t" G "\t3\t" X[G] "\t" Y[G] "\t90"
        }
        print "section frames 5"
        print "frame\tevent\tload_factor\taxial_strain\tu_bottom\tu_top\tu_left\tu_right"
        print "i\ti\tf\tf\tf\tf\tf\tf"
        print "0\t0\t0\t0\t0\t0\t0\t0"
        print "1\t1\t0.5\t0\t0.01\t0.01\t0.02\t0.02"
        print "2\t1\t1\t0.01\t0\t-0.1\t0\t0"
        print "3\t2\t1\t0.01\t0\t-0.1\t0\t0"
        print "4\t3\t1\t0.6\t0\t-1\t0\t-1"
        print "section displacements " 5 * n
        print "frame\tgrain\tux\tuy\trot"
        print "i\ti\tf\tf\tf"
        for (f = 0; f < 5; f++) for (i = 0; i < n; i++) {
            ux = 0; uy = 0
            if (f == 1) { ux = 0.02; uy = 0.01 }
            if (f == 2 || f == 3) uy = -0.01 * Y[i]
            if (f == 4) { ux = -0.6 * X[i]; uy = -0.6 * Y[i] }
            printf "%d\t%d\t%.17g\t%.17g\t0\n", f, i, ux, uy
        }
    }
    {print}' spec.dem
}
frames 125 >frames.dem
"$BIN/flow" --stats frames.dem >fout.dem 2>fstats.txt
check "frames: runs" test "$(stat_of frames fstats.txt)" = 5
check "rigid translation: k_yy_rel = 1 (1e-12)" close_rel "$(col permeability kyy_rel 1 fout.dem)" 1 1e-12
check "rigid translation: k_xx_rel = 1 (1e-12)" close_rel "$(col permeability kxx_rel 1 fout.dem)" 1 1e-12
ry=$(col permeability kyy_rel 2 fout.dem); rx=$(col permeability kxx_rel 2 fout.dem)
check "axial compression closes the conduits across flow in x most: kxx_rel $rx < kyy_rel $ry < 1" \
    awk -v x="$rx" -v y="$ry" 'BEGIN{exit !(x < y && y < 1)}'
ry3=$(col permeability kyy_rel 3 fout.dem)
check "grain fracture coalesces pores: k_yy rises ($ry -> $ry3)" \
    awk -v a="$ry" -v b="$ry3" 'BEGIN{exit !(b > a)}'
check "grain fracture: a new analysis per direction (4 in all)" test "$(stat_of analyses fstats.txt)" = 4
check "all conduits closed: k_yy = 0" test "$(col permeability kyy 4 fout.dem)" = 0
check "all conduits closed: k_xx_rel = 0" test "$(col permeability kxx_rel 4 fout.dem)" = 0
check "all conduits closed: message on stderr" grep -q 'no open path' fstats.txt
check "no NaN anywhere" bash -c "! grep -qi nan fout.dem"
"$BIN/flow" --solver pcg --stats frames.dem >pout.dem 2>pstats.txt
worst=$(paste <("$BIN/dem-cat" --section permeability fout.dem) <("$BIN/dem-cat" --section permeability pout.dem) |
    awk -F'\t' 'NR>1{for(c=2;c<=3;c++){d=$c-$(c+6); if(d<0)d=-d; if($c>0 && d/$c>w) w=d/$c}} END{printf "%.3g", w+0}')
check "pcg (tol 1e-10) vs direct: worst relative difference in k $worst <= 1e-8" \
    awk -v w="$worst" 'BEGIN{exit !(w <= 1e-8)}'
check "pcg factored less often ($(stat_of factorizations pstats.txt) vs $(stat_of factorizations fstats.txt))" \
    test "$(stat_of factorizations pstats.txt)" -lt "$(stat_of factorizations fstats.txt)"
frames 125 0 >noev.dem
"$BIN/flow" --stats noev.dem >/dev/null 2>nstats.txt
check "without the fracture event: one analysis per direction" test "$(stat_of analyses nstats.txt)" = 2

# Bad input: exit 1, a message naming the problem, nothing on stdout.
expect_fail 1 "missing section 'bonds'" "$BIN/flow" <(awk '/^section bonds /{s=1} /^end_stream$/{s=0} !s' spec.dem)
expect_fail 1 "missing section 'grains'" "$BIN/flow" <(awk '/^section grains /{s=1} /^section bonds /{s=0} !s' spec.dem)
expect_fail 1 "missing section 'displacements'" "$BIN/flow" <(awk '/^section displacements /{s=1} /^end_stream$/{s=0} !s' frames.dem)
expect_fail 1 "'displacements' without a 'frames' section" "$BIN/flow" \
    <(awk '/^section frames /{s=1} /^section displacements /{s=0} !s' frames.dem)
expect_fail 1 "displacement of grain 9999, but grains are" "$BIN/flow" \
    <(awk -F'\t' -v OFS='\t' '/^section displacements /{d=1} d && $1=="2" && $2=="3"{$2=9999} {print}' frames.dem)
expect_fail 1 "displacement of frame 7" "$BIN/flow" \
    <(awk -F'\t' -v OFS='\t' '/^section displacements /{d=1} d && $1=="2" && $2=="3"{$1=7} {print}' frames.dem)
expect_fail 1 "frame 2 has no displacements" "$BIN/flow" \
    <(awk -F'\t' -v n="$n" '/^section displacements /{sub(/ [0-9]+$/, " " 4*n); print; d=1; next} d && $1=="2"{next} {print}' frames.dem)
expect_fail 1 "second displacement of grain 4 in frame 1" "$BIN/flow" \
    <(awk -F'\t' -v OFS='\t' '/^section displacements /{d=1} d && $1=="1" && $2=="5"{$2=4} {print}' frames.dem)
expect_fail 1 "frames are numbered 0..n-1" "$BIN/flow" \
    <(awk -F'\t' -v OFS='\t' '/^section frames /{f=1} /^section displacements /{f=0} f && $1=="3"{$1=9} {print}' frames.dem)
expect_fail 1 "grain fracture of grain 100000, but grains are" "$BIN/flow" \
    <(awk -F'\t' -v OFS='\t' '/^section events /{e=1} /^section frames /{e=0} e && $9=="3"{$8=100000} {print}' frames.dem)
cross() { printf 'DEMSTREAM 1 text\nbox_width 2\nbox_height 2\nend_header\n'
    printf 'section grains 4\nid\tx\ty\tr\ni\tf\tf\tf\n0\t0.5\t0.5\t0.2\n1\t1.5\t0.5\t0.2\n2\t1.5\t1.5\t0.2\n3\t0.5\t1.5\t0.2\n'
    printf 'section bonds %d\nid\ta\tb\twidth\tlength\tgap\ni\ti\ti\tf\tf\tf\n' "$1"
    printf '0\t0\t1\t0.1\t0.6\t0.6\n1\t1\t2\t0.1\t0.6\t0.6\n2\t2\t3\t0.1\t0.6\t0.6\n3\t0\t3\t0.1\t0.6\t0.6\n4\t0\t2\t0.1\t1\t1\n5\t1\t3\t0.1\t1\t1\n' | head -n "$1"
    printf 'end_stream\n'; }
cross 4 >square.dem
"$BIN/flow" --stats square.dem >/dev/null 2>sqstats.txt
check "4 grains in a square, 4 bonds: 1 pore, 4 conduits" \
    test "$(stat_of pores sqstats.txt)/$(stat_of conduits sqstats.txt)" = 1/4
expect_fail 1 "bonds cross" "$BIN/flow" <(cross 6)
expect_fail 1 "no grains" "$BIN/flow" \
    <(printf 'DEMSTREAM 1 text\nbox_width 1\nbox_height 1\nend_header\nsection grains 0\nid\tx\ty\tr\ni\tf\tf\tf\nsection bonds 0\nid\ta\tb\twidth\tlength\tgap\ni\ti\ti\tf\tf\tf\nend_stream\n')
expect_fail 2 "direction" "$BIN/flow" --direction z spec.dem
expect_fail 2 "pcg-tol" "$BIN/flow" --pcg-tol -1 spec.dem
expect_fail 2 "--ordering" "$BIN/flow" --ordering nd spec.dem
grid 30 30 5 0.5 0.3 >holes.dem
# the fill-reducing ordering changes the rounding only: k to 1e-12, balance 1e-10
for o in amd metis default; do
    "$BIN/flow" --ordering $o --stats holes.dem >/dev/null 2>ord_$o.st
done
for o in metis default; do
    check "--ordering $o: k_yy, k_xx as with amd (1e-12)" \
        sh -c "$(declare -f close_rel); close_rel $(stat_of kyy ord_$o.st) $(stat_of kyy ord_amd.st) 1e-12 && close_rel $(stat_of kxx ord_$o.st) $(stat_of kxx ord_amd.st) 1e-12"
    check "--ordering $o: balanced ($(stat_of flow_balance ord_$o.st))" \
        awk -v b="$(stat_of flow_balance ord_$o.st)" 'BEGIN{exit !(b<=1e-10)}'
done

# One triangular pore whose conduits reach only the bottom and left walls:
# no inlet-outlet path in either direction.
printf 'DEMSTREAM 1 text\nbox_width 2\nbox_height 10\nend_header\nsection grains 3\nid\tx\ty\tr\ni\tf\tf\tf\n0\t0.5\t0.5\t0.2\n1\t1.5\t0.5\t0.2\n2\t0.5\t1.5\t0.2\nsection bonds 3\nid\ta\tb\twidth\tlength\tgap\ni\ti\ti\tf\tf\tf\n0\t0\t1\t0.1\t0.6\t0.6\n1\t0\t2\t0.1\t0.6\t0.6\n2\t1\t2\t0.1\t0.6\t0.6\nend_stream\n' >tri.dem
"$BIN/flow" --stats tri.dem >tri.out 2>tri.err
check "no inlet-outlet path: exit 0" test $? -eq 0
check "no inlet-outlet path: k_yy = 0 and k_xx = 0" test "$(col permeability kyy 0 tri.out)/$(col permeability kxx 0 tri.out)" = 0/0
check "no inlet-outlet path: message on stderr" grep -q 'no open path from bottom to top' tri.err
check "no inlet-outlet path: anisotropy 0, no NaN" test "$(stat_of anisotropy tri.err)" = 0
expect_fail 1 "no system to write" "$BIN/flow" --matrix-market tri.mtx tri.dem

# A specimen with dangling bonds, bridges and several clusters (grid bonds
# dropped at random): solved, finite, balanced.
grid 30 30 5 0.5 0.3 >holes.dem
"$BIN/flow" --stats holes.dem >/dev/null 2>hstats.txt
check "specimen with dropped bonds: balance <= 1e-10, k finite" \
    awk -v b="$(stat_of flow_balance hstats.txt)" -v k="$(stat_of kyy hstats.txt)" 'BEGIN{exit !(b<=1e-10 && k>=0)}'

# A packed and cemented specimen, when those tools are built.
if [ -x "$BIN/pack" ] && [ -x "$BIN/cement" ]; then
    if "$BIN/pack" --seed 3 >packed.dem 2>/dev/null && "$BIN/cement" packed.dem >cemented.dem 2>/dev/null; then
        "$BIN/flow" --stats cemented.dem >/dev/null 2>cstats.txt
        check "pack | cement | flow: k_yy > 0, balance <= $BALANCE_LIMIT" \
            awk -v b="$(stat_of flow_balance cstats.txt)" -v k="$(stat_of kyy cstats.txt)" -v t="$BALANCE_LIMIT" 'BEGIN{exit !(b<=t && k>0)}'
    else
        echo "# pack/cement failed; cemented-specimen check not run"
    fi
    # A damaged specimen of the weak-cementation preset run past its peak
    # (200 grains, seed 1): its conductances span more decades than double
    # resolves in the reservoir flows; with b - A x residuals and p in
    # double its worst balance was 2.1e-7 in 31 of 292 solves.  Refinement
    # on the flux residual with p + plo meets 1e-10 on every solve, direct
    # and PCG, and the two agree on k.
    if [ -x "$BIN/assemble" ] && [ -x "$BIN/load-step" ] &&
        "$BIN/pack" --seed 1 --grains 200 | "$BIN/cement" --ratio 0.20 |
        "$BIN/assemble" --E 100 --G 200 --Ct 5 --Cs 10 --Cg 80 |
            "$BIN/load-step" --until-post-peak 0.5 --format binary >weak.dem 2>/dev/null; then
        "$BIN/flow" --stats weak.dem >weakd.dem 2>weakd.st
        "$BIN/flow" --stats --solver pcg weak.dem >weakp.dem 2>weakp.st
        check "damaged weak specimen: > 100 frames" test "$(stat_of frames weakd.st)" -gt 100
        for m in d p; do
            check "damaged weak specimen ($m): every solve balanced to $BALANCE_LIMIT ($(stat_of flow_balance weak$m.st))" \
                awk -v b="$(stat_of flow_balance weak$m.st)" -v t="$BALANCE_LIMIT" 'BEGIN{exit !(b<=t)}'
            check "damaged weak specimen ($m): no balance warning" test "$(stat_of balance_warnings weak$m.st)" = 0
        done
        check "damaged weak specimen: PCG k_yy of the last frame = direct (1e-8)" \
            close_rel "$(stat_of kyy_final weakp.st)" "$(stat_of kyy_final weakd.st)" 1e-8
    else
        echo "# weak-specimen pipeline failed; check not run"
    fi
fi

# --pressures: the pore pressures of every frame's solves.  Checked from the
# written numbers alone: 0 <= p <= 1 (or -1: left out), inlet-side pores
# near 1 and outlet-side near 0, flow conservation at every solved pore
# with conductances recomputed here from the frame's displacements and the
# header's c_r, c_l (coalesced pores of a broken grain as one node), the
# outflow from the pressures = k of the permeability section, no open
# conduit between a solved and a left-out pore.
"$BIN/flow" --pressures --radius-factor 1.3 --length-factor 0.7 frames.dem >pres.dem 2>/dev/null
check "--pressures: runs" test -s pres.dem
"$BIN/flow" --radius-factor 1.3 --length-factor 0.7 frames.dem >nopres.dem 2>/dev/null
check "--pressures adds only the pressures section (and its history argument)" cmp -s \
    <(awk '/^section pressures /{s=1} /^end_stream$/{s=0} !s && !/^history flow /' pres.dem) \
    <(grep -v '^history flow ' nopres.dem)
check "without --pressures: no pressures section" bash -c "! grep -q '^section pressures ' nopres.dem"
"$BIN/flow" pres.dem >rerun.dem 2>/dev/null
check "flow without --pressures drops a stale pressures section" bash -c "! grep -q '^section pressures ' rerun.dem"
"$BIN/flow" --pressures --format binary --radius-factor 1.3 --length-factor 0.7 frames.dem 2>/dev/null |
    "$BIN/dem-cat" --section pressures >presbin.tsv
check "--pressures, binary output: the same pressures" cmp -s presbin.tsv <("$BIN/dem-cat" --section pressures pres.dem)
"$BIN/flow" --pressures --direction y holes.dem >hpres.dem 2>/dev/null
"$PYTHON" "$TESTS/flow_pressures.py" pres.dem frames closed
"$PYTHON" "$TESTS/flow_pressures.py" hpres.dem holes holes
