# SPDX-License-Identifier: GPL-2.0-or-later
# Pareto figure of pipelines/bench-accuracy.sh: for every setting, its
# error against the exact reference (worst over the seeds: peak load
# factor, relative; k/k0 curve, absolute) against its mean wall time over
# that of the exact run.  Errors of zero are drawn at 1e-16.
# With STABILITY.tsv (pipelines/bench-stability.sh), also the stability
# interval under the frictional model, per size: its largest change of the
# peak against the check at every event, at its cpu time over that run's
# (the interval's trade, labelled SIZE:N).
# Usage: gnuplot -c bench-pareto.gp OUT.png accuracy.tsv [STABILITY.tsv]
d = ARG0; i = strlen(d); while (i > 0 && d[i:i] ne "/") { i = i - 1 }
here = i > 0 ? d[1:i] : ""
fig_w = 10; fig_h = 5.5
out = ARG1
if (ARGC < 2) { print "bench-pareto.gp: usage: OUT accuracy.tsv"; exit status 2 }
load here."common.gp"
tab = ARG2
if (!need(tab)) { print sprintf("bench-pareto.gp: %s missing or empty", tab); exit status 1 }
lo(e) = e > 1e-16 ? e : 1e-16
set logscale xy
set format y "10^{%L}"
set xlabel "wall time / exact reference (load-step + flow)"
set ylabel "error against --exact (worst of the seeds)"
set title "speed against accuracy (paper-size specimens)"
set key outside bottom center horizontal
set grid lc "#dddddd"
set yrange [5e-17:2]
set xrange [*:1.6]
# settings numbered in table order next to their points, named on the right
names = system(sprintf("awk -F'\t' 'NR>1{print NR-1, $1}' '%s'", tab))
set rmargin at screen 0.62
set label 1 names at screen 0.64, screen 0.88 left font font_small
stab = ARGC >= 3 ? ARG3 : ""
have_stab = stab ne "" && need(stab)
if (have_stab) set xrange [*:2]; if (have_stab) set yrange [5e-17:5]
# the stability points when their table is given (a plot element of its own)
extra = !have_stab ? "" : sprintf(", '%s' using 7:(lo($4)) with points pt 9 ps 1.6 lc rgb '#9467bd' title 'frictional peak, --stability-every N (cpu over N = 1)', '%s' using 7:(lo($4)):(sprintf('%%s:%%d', strcol(1), $2)) with labels left offset 0.6,0 font font_small tc rgb '#9467bd' notitle", stab, stab)
eval "plot tab using 3:(lo($4)) with points pt 7 ps 1.6 lc rgb c_tensile title 'peak load (relative)', ".\
     "tab using 3:(lo($6)) with points pt 5 ps 1.6 lc rgb c_shear title 'k/k_0 curve (absolute)', ".\
     "tab using 3:(lo($6)):(sprintf('%d', $0+1)) with labels left offset 0.6,0.6 font font_small notitle, ".\
     "tab using 3:(lo($4)):(sprintf('%d', $0+1)) with labels left offset 0.6,-0.6 font font_small tc rgb c_tensile notitle".extra
