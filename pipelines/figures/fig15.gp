# SPDX-License-Identifier: GPL-2.0-or-later
# Fig. 15: the change of permeability k_yy/k0 - 1 (flow direction, %;
# negative: a reduction, positive: a rise) against the load normalized by
# the peak, from the events before the peak only, for loading parallel
# (axial) and perpendicular (lateral) to the flow; each case a mean table
# of `figures.sh mean load_rel ... PREPEAK=1` (+- s.d. band over seeds),
# its LABEL naming the number of seeds (figures.sh adds it).
# Usage: gnuplot -c fig15.gp OUT LABEL MEAN [LABEL MEAN ...]
d = ARG0; i = strlen(d); while (i > 0 && d[i:i] ne "/") { i = i - 1 }
here = i > 0 ? d[1:i] : ""
load here."funcs.gp"
fig_w = 6.5; fig_h = 4.6
out = ARG1
ncase = (ARGC - 1) / 2
if (ncase < 1 || ARGC % 2 != 1) { print "fig15.gp: usage: OUT LABEL MEAN [LABEL MEAN ...]"; exit status 2 }
load here."common.gp"
set xlabel "load / peak load"
set ylabel "permeability change k_{yy}/k_0 - 1 (%)\n< 0: reduction, > 0: rise"
set title "permeability change up to the peak (pre-peak events only),\nmean ± s.d. over the seeds"
set xrange [0:1]
set key below horizontal noopaque nobox
set grid lc "#dddddd"
set xzeroaxis lt -1 lw 0.5
plot for [j=1:ncase] ARGV[2*j+1] using 1:(100*($5-$6-1)):(100*($5+$6-1)) with filledcurves lc j fs transparent solid 0.25 noborder notitle, \
     for [j=1:ncase] ARGV[2*j+1] using 1:(100*($5-1)) with linespoints lc j lw 2 pt 7 ps 0.6 dt j title ARGV[2*j]
