# SPDX-License-Identifier: GPL-2.0-or-later
# Fig. 8: the pore-space network: pores at their centroids (size ~ area),
# conduits as lines coloured by their conductance g = pi r^4 / (8 mu l)
# (Eq. 4, Hagen-Poiseuille with mu = 1, the conductance the flow solves
# with: conduits.tsv), boundary conduits drawn to the reservoir wall,
# grains faint behind.
# Usage: gnuplot -c fig08.gp OUT STATS_DIR
d = ARG0; i = strlen(d); while (i > 0 && d[i:i] ne "/") { i = i - 1 }
here = i > 0 ? d[1:i] : ""
load here."funcs.gp"
dir = ARG2
W = real(summary_value(dir, "box_width")); H = real(summary_value(dir, "box_height"))
fig_h = 6.5; fig_w = fig_h * W / H * 1.05 + 1.6
out = ARG1
load here."common.gp"
gfile = dir."/".specimen_field(dir, "0", 7)
set size ratio -1
set xrange [0:W]; set yrange [0:H]
set xlabel "x (mm)"; set ylabel "y (mm)"
set title "pore-space network"
set cblabel "conduit conductance log_{10} g, g = π r^4 / (8 μ l) (mm^3, μ = 1)"
# the colour box beside the map, opaque (common.gp's fill style) so that
# its colours are the map's; placed in graph coordinates, so the layout
# file locates it for the tests
set colorbox user origin graph 1.04, graph 0 size graph 0.06, graph 1
set palette defined (0 "#fde725", 0.5 "#21918c", 1 "#440154")
set key off
plot gfile using 2:3:4 with circles fc "#e8e8e8" fs solid 1 noborder notitle, \
     dir."/conduits.tsv" using 6:7:8:9:(log10($12)) every ::0 with vectors nohead lw 1.2 lc palette notitle, \
     dir."/pores.tsv" using 2:3:(0.4 + 4*sqrt($4)) with points pt 7 ps variable lc "black" notitle
if (exists("layout")) {
    set print layout
    print "width_px\theight_px\tterm_xmin\tterm_xmax\tterm_ymin\tterm_ymax\tx_min\tx_max\ty_min\ty_max\tcb_min\tcb_max"
    print sprintf("%d\t%d\t%.6g\t%.6g\t%.6g\t%.6g\t%.9g\t%.9g\t%.9g\t%.9g\t%.9g\t%.9g", fig_w*200, fig_h*200, \
        GPVAL_TERM_XMIN, GPVAL_TERM_XMAX, GPVAL_TERM_YMIN, GPVAL_TERM_YMAX, GPVAL_X_MIN, GPVAL_X_MAX, GPVAL_Y_MIN, GPVAL_Y_MAX, \
        GPVAL_CB_MIN, GPVAL_CB_MAX)
    unset print
}
