# SPDX-License-Identifier: GPL-2.0-or-later
# Issue 15 item 6: the box bias of Darcy's law.  An equal-disc square
# lattice (r 0.25 mm, spacing 0.55 mm, pack --from) is isotropic, so
# k_yy = k_xx in every box.  With the box side as the cross-section (the
# rule before, flow --darcy-section box) a lattice of n columns carries
# n - 1 channels across a box of about n spacings: k_yy/k_xx came out
# 0.9849 in 20 x 40 and 1.0154 in 40 x 20.  The default cross-section is
# the span of the network's grain centres across the flow, and a boundary
# conduit goes to the nearest side of that span (not of the box).
. "$TESTS/lib.sh"
lattice() { # W H: centres 0.275 + 0.55 i inside the box
    awk -v W="$1" -v H="$2" 'BEGIN{s=0.55; for(i=0;;i++){x=0.275+i*s; if(x+0.25>W) break;
        for(j=0;;j++){y=0.275+j*s; if(y+0.25>H) break; printf "%.17g %.17g 0.25\n", x, y}}}'
}
for box in "20 20" "20 40" "40 20"; do
    set -- $box
    lattice "$1" "$2" >lat.tsv
    "$BIN/pack" --from lat.tsv --width "$1" --height "$2" | "$BIN/cement" >lat.dem
    "$BIN/flow" --stats lat.dem >/dev/null 2>span.txt
    "$BIN/flow" --darcy-section box --stats lat.dem >/dev/null 2>box.txt
    a=$(stat_of anisotropy span.txt)
    check "lattice $1 x $2: k_yy = k_xx to 1e-10 with the span section ($a)" close_rel "$a" 1 1e-10
    ab=$(stat_of anisotropy box.txt)
    case "$1x$2" in
    20x20) want=1 ;;
    20x40) want=0.98487602 ;;
    40x20) want=1.01535622 ;;
    esac
    check "lattice $1 x $2: the box section keeps the rule before ($ab)" close_rel "$ab" "$want" 1e-7
done
# The corner: the top row stands 0.425 mm back from the top wall, so the
# top row's first bond (0.55 mm from the left wall, 0.675 mm below the top)
# is nearest to the left wall of the box; with the span it is a top conduit:
# 35 inlet and 35 outlet conduits for the 35 channels, 71 left and 71 right.
lattice 20 40 >lat.tsv
"$BIN/pack" --from lat.tsv --width 20 --height 40 | "$BIN/cement" >lat.dem
walls() { "$BIN/flow" "$@" lat.dem | "$BIN/dem-cat" --section conduits |
    awk -F'\t' 'NR>1 && $4<0 {c[$4]++} END{printf "%d %d %d %d", c[-1], c[-2], c[-3], c[-4]}'; }
w=$(walls)
check "lattice 20 x 40, span: boundary conduits bottom top left right = 35 35 71 71 ($w)" test "$w" = "35 35 71 71"
w=$(walls --darcy-section box)
check "lattice 20 x 40, box (the rule before): 35 34 72 71 ($w)" test "$w" = "35 34 72 71"
check "header key flow_darcy_section span" test "$("$BIN/flow" lat.dem | "$BIN/dem-cat" --header flow_darcy_section)" = span
check "header key flow_darcy_section box" test "$("$BIN/flow" --darcy-section box lat.dem | "$BIN/dem-cat" --header flow_darcy_section)" = box
expect_fail 2 "darcy-section" "$BIN/flow" --darcy-section area lat.dem
