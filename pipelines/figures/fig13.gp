# SPDX-License-Identifier: GPL-2.0-or-later
# Fig. 13: permeability k/k0 (along the load) against axial strain for
# several bond stiffness ratios K/K0; each case a mean table of
# `figures.sh mean` (several seeds: mean with a +- s.d. band).
# Usage: gnuplot -c fig13.gp OUT LABEL MEAN [LABEL MEAN ...]
d = ARG0; i = strlen(d); while (i > 0 && d[i:i] ne "/") { i = i - 1 }
here = i > 0 ? d[1:i] : ""
load here."funcs.gp"
fig_w = 6.5; fig_h = 4.2
out = ARG1
ncase = (ARGC - 1) / 2
if (ncase < 1 || ARGC % 2 != 1) { print "fig13.gp: usage: OUT LABEL MEAN [LABEL MEAN ...]"; exit status 2 }
load here."common.gp"
set xlabel "axial strain ε_a (%)"
set ylabel "permeability k_{yy} / k_0"
set title "permeability against strain for several bond stiffness ratios"
set key bottom left opaque box
set grid lc "#dddddd"
set colorsequence default
plot for [j=1:ncase] ARGV[2*j+1] using ($1*100):($5-$6):($5+$6) with filledcurves lc j fs transparent solid 0.25 noborder notitle, \
     for [j=1:ncase] ARGV[2*j+1] using ($1*100):5 with lines lc j lw 2 dt j title ARGV[2*j]
