# SPDX-License-Identifier: GPL-2.0-or-later
# Fig. 8: the pore-space network: pores at their centroids (size ~ area),
# conduits as lines coloured by their conductance r^4/l (Eq. 4), boundary
# conduits drawn to the reservoir wall, grains faint behind.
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
set cblabel "conduit conductance log_{10}(r^4/l) (mm^3)"
set palette defined (0 "#fde725", 0.5 "#21918c", 1 "#440154")
set key off
plot gfile using 2:3:4 with circles fc "#e8e8e8" fs solid 1 noborder notitle, \
     dir."/conduits.tsv" using 6:7:8:9:(log10($12)) every ::0 with vectors nohead lw 1.2 lc palette notitle, \
     dir."/pores.tsv" using 2:3:(0.4 + 4*sqrt($4)) with points pt 7 ps variable lc "black" notitle
