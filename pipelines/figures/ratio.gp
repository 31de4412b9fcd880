# SPDX-License-Identifier: GPL-2.0-or-later
# make ratio-sweep: the largest pre-peak reduction 1 - k_yy/k0 and k_yy/k0 at
# the peak against the stress ratio (axial over lateral; ensemble mean +-
# s.d. over the seeds; claim F12).
# Usage: gnuplot -c ratio.gp OUT TABLE
d = ARG0; i = strlen(d); while (i > 0 && d[i:i] ne "/") { i = i - 1 }
here = i > 0 ? d[1:i] : ""
load here."funcs.gp"
fig_w = 6.5; fig_h = 4.2
out = ARG1
if (ARGC != 2) { print "ratio.gp: usage: OUT TABLE"; exit status 2 }
load here."common.gp"
set logscale x 2
set xrange [0.8:10]
set xlabel "stress ratio σ_{axial} / σ_{lateral}"
set ylabel "k_{yy} / k_0"
set title "permeability against the deviatoric ratio (F12)"
set key below horizontal  # inside it hid points
set grid lc "#dddddd"
plot ARG2 using 1:(1-$2):3 with yerrorlines pt 7 lw 2 lc rgb "#1f77b4" title "smallest pre-peak k_{yy}/k_0", \
     ARG2 using 1:4:5 with yerrorlines pt 5 lw 2 lc rgb "#d62728" title "k_{yy}/k_0 at the peak"
