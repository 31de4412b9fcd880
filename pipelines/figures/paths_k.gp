# SPDX-License-Identifier: GPL-2.0-or-later
# Stress paths (make hydrostatic, confined, lab-path): permeability k/k0
# along (yy, solid) and across (xx, dashed) the load against a stress or
# strain of the loading envelope; each case a mean table of `figures.sh
# mean` (several seeds: mean with a +- s.d. band of k_yy).
# Usage: gnuplot -c paths_k.gp OUT XLABEL TITLE "LABEL ..." "MEAN ..."
# (labels and tables as space-separated lists: gnuplot -c passes at most 9
# arguments).  k on a log axis (a post-peak rise can be tenfold).
d = ARG0; i = strlen(d); while (i > 0 && d[i:i] ne "/") { i = i - 1 }
here = i > 0 ? d[1:i] : ""
load here."funcs.gp"
fig_w = 6.5; fig_h = 4.2
out = ARG1
if (ARGC != 5) { print "paths_k.gp: usage: OUT XLABEL TITLE \"LABEL ...\" \"MEAN ...\""; exit status 2 }
labels = ARG4; tables = ARG5
ncase = words(tables)
if (ncase < 1 || words(labels) != ncase) { print "paths_k.gp: as many labels as tables"; exit status 2 }
load here."common.gp"
set xlabel ARG2
set ylabel "permeability k / k_0"
set title ARG3
# the key below the axes: inside it hid whole curves (the weak preset of
# hydrostatic/k-stress)
set key below horizontal font font_small
set logscale y
lo(m, sd) = m - sd > 0.02 ? m - sd : 0.02
set grid lc "#dddddd"
set colorsequence default
plot for [j=1:ncase] word(tables, j) using 1:(lo($5, $6)):($5+$6) with filledcurves lc j fs transparent solid 0.25 noborder notitle, \
     for [j=1:ncase] word(tables, j) using 1:5 with lines lc j lw 2 title word(labels, j)." k_{yy}", \
     for [j=1:ncase] word(tables, j) using 1:7 with lines lc j lw 1 dt 2 title word(labels, j)." k_{xx}"
