# SPDX-License-Identifier: GPL-2.0-or-later
# load-step: a specimen turned by +90 degrees with its loads turned gives
# the same events (issue 3, check 5, as a true rotation; t_load_step.sh has
# the mirror about x = y), and the documented tie rule on a hand-made
# symmetric specimen whose two grains reach fracture at the same load.
. "$TESTS/lib.sh"
events() { awk '/^section /{f=($2=="events"); h=0; next} f&&h<2{h++; next} /^end_stream/{f=0} f' "$1"; }

# 1. Rotation by +90 degrees about the origin, then a shift by H along x:
# (x, y) -> (H - y, x), box W x H -> H x W.  The walls go round:
# bottom -> right -> top -> left -> bottom.  The tool always holds the
# bottom and left platens and loads the top and right ones, and no proper
# rotation maps the held corner (bottom, left) onto itself (only a mirror
# does: t_load_step.sh).  Under this rotation the held bottom becomes the
# loaded right platen and the loaded top becomes the held left one.  With
# rigid frictionless platens loaded by equal and opposite forces, which one
# of a pair is held changes the solution only by a rigid translation along
# the pair's normal, which strains no bond: the events, load factors and
# strains are the same.  The original's axial pair (force lambda) is the
# rotated lateral pair, its lateral pair (force lambda H/(r W)) the rotated
# axial pair; with ratio r' = 1/r the rotated axial force is
# lambda' = lambda H/(r W) and its lateral force lambda' W/(r' H) = lambda.
# So: same elements and modes, lambda' = lambda H/(r W), axial stress' =
# lateral stress, lateral' = axial, axial strain' = lateral strain (the
# rotated bottom/top platens move as the original left/right ones),
# crack position (x', y') = (H - y, x), crack angle' = angle + 90 (mod 180).
"$BIN/pack" --width 5 --height 10 --seed 2 | "$BIN/cement" >sp.dem
awk 'BEGIN{FS=OFS="\t"; OFMT=CONVFMT="%.17g"}
/^box_width /{print "box_height " substr($0, 11); next}
/^box_height /{h=substr($0, 12) + 0; print "box_width " substr($0, 12); next}
/^section /{split($0, w, " "); sec=w[2]; row=-2; print; next}
/^end_stream/{sec=""; print; next}
sec!="" && row==-2 {for(i=1;i<=NF;i++) col[$i]=i; row=-1; print; next}
sec!="" && row==-1 {row=0; print; next}
sec=="grains" {x=$col["x"]; $col["x"]=h-$col["y"]; $col["y"]=x+0; print; next}
sec=="bonds" {b=$col["b"]+0; if(b==-1)b=-4; else if(b==-4)b=-2; else if(b==-2)b=-3; else if(b==-3)b=-1; $col["b"]=b; print; next}
{print}' sp.dem >rot.dem
check "rotated specimen: same grains and bonds" test "$(grep -c . rot.dem)" -eq "$(grep -c . sp.dem)"
"$BIN/assemble" sp.dem | "$BIN/load-step" --events 150 --frames-every 0 >o.dem
"$BIN/assemble" --ratio 0.25 rot.dem | "$BIN/load-step" --events 150 --frames-every 0 >r.dem
events o.dem >o.tsv; events r.dem >r.tsv
check "rotation: 150 events each" test "$(wc -l <o.tsv)" -eq 150 -a "$(wc -l <r.tsv)" -eq 150
check "rotation: same elements and modes" test "$(cut -f1,8,9 o.tsv | md5sum)" = "$(cut -f1,8,9 r.tsv | md5sum)"
# columns: 1 event 2 load_factor 3 axial_stress 4 lateral_stress 5 axial_strain
# 6 lateral_strain 7 volumetric 8 element 9 mode 10 x 11 y 12 angle; +12 for r.tsv
worst() { paste o.tsv r.tsv | awk -F'\t' "{$1; d=(a-b)/b; if(d<0)d=-d; if(d>w)w=d} END{printf \"%.3g\", w}"; }
w=$(worst 'a=$14; b=$2*10/(4*5)')
check "rotation: lambda' = lambda H/(rW) ($w <= 1e-10)" awk -v w="$w" 'BEGIN{exit !(w <= 1e-10)}'
w=$(worst 'a=$15; b=$4'); w2=$(worst 'a=$16; b=$3')
check "rotation: axial stress' = lateral, lateral' = axial ($w, $w2 <= 1e-10)" awk -v w="$w" -v v="$w2" 'BEGIN{exit !(w <= 1e-10 && v <= 1e-10)}'
w=$(worst 'a=$17; b=$6'); w2=$(worst 'a=$18; b=$5')
check "rotation: axial strain' = lateral, lateral' = axial ($w, $w2 <= 1e-9)" awk -v w="$w" -v v="$w2" 'BEGIN{exit !(w <= 1e-9 && v <= 1e-9)}'
w=$(paste o.tsv r.tsv | awk -F'\t' '{d=$22-(10-$11); if(d<0)d=-d; e=$23-$10; if(e<0)e=-e; if(d>w)w=d; if(e>w)w=e} END{printf "%.3g", w}')
check "rotation: crack position (x', y') = (H - y, x) ($w mm <= 1e-12)" awk -v w="$w" 'BEGIN{exit !(w <= 1e-12)}'
w=$(paste o.tsv r.tsv | awk -F'\t' '{a=$12+90; if(a>=180)a-=180; d=a-$24; if(d<0)d=-d; if(d>90)d=180-d; if(d>w)w=d} END{printf "%.3g", w}')
check "rotation: angle' = angle + 90 mod 180 ($w degrees <= 1e-9)" awk -v w="$w" 'BEGIN{exit !(w <= 1e-9)}'

# 2. Tie rule (docs/MODEL-mechanics.md: load factors within 1e-12 relative
# go to the lowest element kind, bond before grain, then the lowest id).
# Two equal grains r = 1 side by side in a 4 x 2 box, each bonded to the
# bottom and the top platen (W = 1), bonded to each other, uniaxial-axial:
# by symmetry each column carries P/2, the wall bonds are in compression
# (they fail only in tension), the middle bond carries nothing, so the only
# finite load factors are the two grains' fracture (Eq. 3):
# lambda = Cg pi r / (1/2) = 2 x 80 pi = 502.654824574367, a tie.
tie() { # $1 $2: x of grains 0 and 1
    printf 'DEMSTREAM 1 text\nbox_width 4\nbox_height 2\nunits mm\nl_min 0.01\nend_header\n'
    printf 'section grains 2\nid\tx\ty\tr\ni\tf\tf\tf\n0\t%s\t1\t1\n1\t%s\t1\t1\n' "$1" "$2"
    printf 'section bonds 5\nid\ta\tb\twidth\tlength\tgap\ni\ti\ti\tf\tf\tf\n'
    printf '0\t0\t-1\t1\t0.01\t0\n1\t0\t-2\t1\t0.01\t0\n2\t1\t-1\t1\t0.01\t0\n3\t1\t-2\t1\t0.01\t0\n4\t0\t1\t1\t0.01\t0\n'
    printf 'end_stream\n'
}
tie 1 3 >tie.dem
tie 3 1 >tie_swapped.dem
# The two grains are a statically determinate group (6 springs on 6 dofs),
# which the default linkage rule prunes: the rule before is asked for.
"$BIN/assemble" --mechanism-tol 0 --loading uniaxial-axial tie.dem >tie.a.dem
"$BIN/assemble" --mechanism-tol 0 --loading uniaxial-axial tie_swapped.dem >tie_s.a.dem
for run in 1 2 3; do "$BIN/load-step" --frames-every 0 tie.a.dem >tie.$run.dem 2>/dev/null; done
"$BIN/load-step" --frames-every 0 tie_s.a.dem >tie_s.dem 2>/dev/null
events tie.1.dem >t.tsv; events tie_s.dem >ts.tsv
check "tie: lambda 1 = 2 Cg pi r (1e-12)" close_rel "$(awk -F'\t' 'NR==1{print $2}' t.tsv)" 502.65482457436690 1e-12
check "tie: event 1 is grain 0 (mode 3) at x = 1" test "$(awk -F'\t' 'NR==1{print $8, $9, $10}' t.tsv)" = "0 3 1"
check "tie: with the grains' places swapped, event 1 is still grain 0, now at x = 3" test "$(awk -F'\t' 'NR==1{print $8, $9, $10}' ts.tsv)" = "0 3 3"
check "tie: event 2 is grain 1" test "$(awk -F'\t' 'NR==2{print $8, $9}' t.tsv)" = "1 3"
check "tie: every run the same bytes" sh -c 'cmp -s tie.1.dem tie.2.dem && cmp -s tie.1.dem tie.3.dem'
