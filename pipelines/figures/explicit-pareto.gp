# SPDX-License-Identifier: GPL-2.0-or-later
# Pareto figure of pipelines/study-explicit.sh: for the explicit mode at each
# rate (and settled after each failure, --explicit-settle), the event-driven loop at its defaults and the frozen loop, the
# median over the seeds of the relative error against the reference (the
# event-driven loop on the updated geometry at --max-increment 1e-5) of the
# first failure's stress and of the peak stress, with bars to the largest,
# against the mean user CPU time of a run; the reference's own time is the
# dashed line.  Errors of zero are drawn at 1e-7.
# Usage: gnuplot -c explicit-pareto.gp OUT.png summary.tsv
d = ARG0; i = strlen(d); while (i > 0 && d[i:i] ne "/") { i = i - 1 }
here = i > 0 ? d[1:i] : ""
fig_w = 10; fig_h = 5.5
out = ARG1
if (ARGC < 2) { print "explicit-pareto.gp: usage: OUT summary.tsv"; exit status 2 }
load here."common.gp"
tab = ARG2
if (!need(tab)) { print sprintf("explicit-pareto.gp: %s missing or empty", tab); exit status 1 }
lo(e) = e > 1e-7 ? e : 1e-7
is(m) = strcol(1) eq m
refcpu = real(system(sprintf("awk -F'\t' '$1==\"ref\"{print $4}' '%s'", tab)))
set logscale xy
set format y "10^{%L}"
set xlabel "user CPU of a run (s), to past the peak"
set ylabel "relative error against the reference"
set title "explicit steps against the event-driven loop (median of the seeds, bar to the largest)"
set key outside bottom center horizontal
set grid lc "#dddddd"
set yrange [5e-8:3]
set arrow 1 from refcpu, graph 0 to refcpu, graph 1 nohead dt 2 lc rgb "#555555"
set label 1 "reference" at refcpu, graph 0.95 right offset -0.5,0 font font_small
plot tab using ($4):(is("explicit") ? lo($5) : NaN):(lo($5)):(lo($6)) with yerrorlines pt 7 ps 1.4 lc rgb c_tensile title "explicit: first failure", \
     tab using ($4):(is("explicit") ? lo($7) : NaN):(lo($7)):(lo($8)) with yerrorlines pt 5 ps 1.4 lc rgb c_shear title "explicit: peak", \
     tab using ($4):(is("explicit") ? lo($5) : NaN):(strcol(2)) with labels left offset 0.6,-0.7 font font_small tc rgb c_tensile notitle, \
     tab using ($4):(is("settle") ? lo($5) : NaN):(lo($5)):(lo($6)) with yerrorlines pt 9 ps 1.4 lc rgb "#ff7f0e" title "settled (--explicit-settle): first failure", \
     tab using ($4):(is("settle") ? lo($7) : NaN):(lo($7)):(lo($8)) with yerrorlines pt 11 ps 1.4 lc rgb "#8c564b" title "settled: peak", \
     tab using ($4):(is("settle") ? lo($7) : NaN):(strcol(2)) with labels left offset 0.6,0.7 font font_small tc rgb "#8c564b" notitle, \
     tab using ($4):(is("event") ? lo($5) : NaN):(lo($5)):(lo($6)) with yerrorbars pt 6 ps 1.8 lc rgb "#2ca02c" title "event-driven, defaults: first failure", \
     tab using ($4):(is("event") ? lo($7) : NaN):(lo($7)):(lo($8)) with yerrorbars pt 4 ps 1.8 lc rgb "#2ca02c" title "... peak", \
     tab using ($4):(is("frozen") ? lo($5) : NaN):(lo($5)):(lo($6)) with yerrorbars pt 8 ps 1.8 lc rgb "#9467bd" title "frozen: first failure", \
     tab using ($4):(is("frozen") ? lo($7) : NaN):(lo($7)):(lo($8)) with yerrorbars pt 10 ps 1.8 lc rgb "#9467bd" title "... peak"
