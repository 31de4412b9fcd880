# SPDX-License-Identifier: GPL-2.0-or-later
# Fig. 15: permeability reduction 1 - k/k0 (flow direction) against the
# load normalized by the peak, up to the peak, for loading parallel
# (axial) and perpendicular (lateral) to the flow; each case a mean table
# of `figures.sh mean load_rel ... PREPEAK=1` (+- s.d. band over seeds).
# Usage: gnuplot -c fig15.gp OUT LABEL MEAN [LABEL MEAN ...]
d = ARG0; i = strlen(d); while (i > 0 && d[i:i] ne "/") { i = i - 1 }
here = i > 0 ? d[1:i] : ""
load here."funcs.gp"
fig_w = 6.5; fig_h = 4.2
out = ARG1
ncase = (ARGC - 1) / 2
if (ncase < 1 || ARGC % 2 != 1) { print "fig15.gp: usage: OUT LABEL MEAN [LABEL MEAN ...]"; exit status 2 }
load here."common.gp"
set xlabel "load / peak load"
set ylabel "permeability reduction 1 - k_{yy}/k_0 (%)"
set title "permeability reduction against normalized load"
set xrange [0:1]
set key top left opaque box
set grid lc "#dddddd"
plot for [j=1:ncase] ARGV[2*j+1] using 1:(100*(1-$5-$6)):(100*(1-$5+$6)) with filledcurves lc j fs transparent solid 0.25 noborder notitle, \
     for [j=1:ncase] ARGV[2*j+1] using 1:(100*(1-$5)) with linespoints lc j lw 2 pt 7 ps 0.6 dt j title ARGV[2*j]
