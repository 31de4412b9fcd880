# SPDX-License-Identifier: GPL-2.0-or-later
# The size effect: the claims against the number of grains N
# (log axis), each point the mean over the seeds with a +- s.d. error bar,
# from size-effect.tsv of `report.py --size-effect` (one row per size;
# columns QUANTITY_mean, QUANTITY_sd, QUANTITY_n).  Panels: (a) the
# undeformed anisotropy log10(k_yy/k_xx); (b) its seed s.d. against the
# 0.1 target of the recommended size; (c) F7, the largest pre-peak k_yy
# reduction at K/K0 = 1.0 and 0.6; (d) F8, the k_yy reduction at the peak
# with the load along and across the flow; (e) the share of the flow in
# the top 1 % of conduits; (f) F1 and F2 (onsets / peak, slope ratio).
# Points of one panel are spread a little along N so their bars do not
# overlap.  Usage: gnuplot -c size-effect.gp OUT SIZE_EFFECT.tsv
d = ARG0; i = strlen(d); while (i > 0 && d[i:i] ne "/") { i = i - 1 }
here = i > 0 ? d[1:i] : ""
load here."funcs.gp"
fig_w = 10.0; fig_h = 6.4
out = ARG1
t = ARG2
if (ARGC != 2) { print "size-effect.gp: usage: OUT SIZE_EFFECT.tsv"; exit status 2 }
load here."common.gp"
if (!need(t)) { print sprintf("size-effect.gp: missing table %s", t); exit status 1 }
# the sizes run, for the x range
stats t using (column("grains")) nooutput
# a factor above 10 between the ends, so at least one decade is labelled
xlo = STATS_min / 3.2; xhi = STATS_max * 3.2
sh(j) = 1.06 ** j
# the finite values of column K (a panel whose columns hold none gets a
# fixed range and a note: gnuplot cannot autoscale on no points)
nvalid(k) = system(sprintf("awk -F'\t' -v c='%s' 'NR==1{for(i=1;i<=NF;i++)if($i==c)j=i;next} j && $j ~ /^-?[0-9]/{n++} END{print n+0}' '%s'", k, t)) + 0
guard(n) = n > 0 ? 1 : 0
m(k) = column(k."_mean")
s(k) = column(k."_sd")
set logscale x
set xrange [xlo:xhi]
set format x "10^{%T}"
set grid lc "#dddddd"
# keys below each panel: inside they hid points
set key below horizontal noopaque nobox font font_small
set multiplot layout 2, 3 title "the claims against the specimen size, mean ± s.d. over the seeds"
set xlabel "grains N"
set title "(a) undeformed anisotropy"
if (!guard(nvalid("log10_aniso_mean"))) { set yrange [-1:1]; set label 1 "no data" at graph 0.5, 0.5 center }
set ylabel "log_{10}(k_{yy} / k_{xx})"
set xzeroaxis lt -1 lw 0.5
plot t using "grains":(m("log10_aniso")):(s("log10_aniso")) with yerrorbars lc 1 pt 7 ps 0.8 notitle, \
     t using "grains":(m("log10_aniso")) with lines lc 1 notitle
unset label 1; set autoscale y
set title "(b) seed s.d. of the anisotropy"
set logscale y
set ylabel "s.d. of log_{10}(k_{yy} / k_{xx})"
# a zero s.d. (one seed) cannot be drawn on the log axis: left out
plot t using "grains":(s("log10_aniso") > 0 ? s("log10_aniso") : NaN) with linespoints lc 1 pt 7 ps 0.8 notitle, \
     0.1 with lines lc "#888888" dt 2 title "target 0.1"
unset logscale y
set autoscale y
unset label 1
set title "(c) F7: softer bonds"
if (!guard(nvalid("f7_red_1_mean") + nvalid("f7_red_06_mean"))) { set yrange [0:1]; set label 1 "no data" at graph 0.5, 0.5 center }
set ylabel "largest pre-peak 1 - k_{yy}/k_0"
plot t using ($1*sh(-1)):(m("f7_red_1")):(s("f7_red_1")) with yerrorbars lc 1 pt 7 ps 0.8 title "K/K_0 = 1.0", \
     t using ($1*sh(-1)):(m("f7_red_1")) with lines lc 1 notitle, \
     t using ($1*sh(1)):(m("f7_red_06")):(s("f7_red_06")) with yerrorbars lc 2 pt 5 ps 0.8 title "K/K_0 = 0.6", \
     t using ($1*sh(1)):(m("f7_red_06")) with lines lc 2 dt 2 notitle
unset label 1; set autoscale y
set title "(d) F8: uniaxial load and flow"
if (!guard(nvalid("f8_along_mean") + nvalid("f8_across_mean"))) { set yrange [0:1]; set label 1 "no data" at graph 0.5, 0.5 center }
set ylabel "1 - k_{yy}/k_0 at the peak"
plot t using ($1*sh(-1)):(m("f8_along")):(s("f8_along")) with yerrorbars lc 1 pt 7 ps 0.8 title "along the flow", \
     t using ($1*sh(-1)):(m("f8_along")) with lines lc 1 notitle, \
     t using ($1*sh(1)):(m("f8_across")):(s("f8_across")) with yerrorbars lc 2 pt 5 ps 0.8 title "across the flow", \
     t using ($1*sh(1)):(m("f8_across")) with lines lc 2 dt 2 notitle
unset xzeroaxis
unset label 1
set title "(e) flow in the top 1 % of conduits"
set ylabel "share of the flow (undeformed)"
set yrange [0:*]
if (!guard(nvalid("top1_y_mean") + nvalid("top1_x_mean"))) { set yrange [0:1]; set label 1 "no data" at graph 0.5, 0.5 center }
plot t using ($1*sh(-1)):(m("top1_y")):(s("top1_y")) with yerrorbars lc 1 pt 7 ps 0.8 title "y (bottom to top)", \
     t using ($1*sh(-1)):(m("top1_y")) with lines lc 1 notitle, \
     t using ($1*sh(1)):(m("top1_x")):(s("top1_x")) with yerrorbars lc 2 pt 5 ps 0.8 title "x (left to right)", \
     t using ($1*sh(1)):(m("top1_x")) with lines lc 2 dt 2 notitle
unset label 1; set autoscale y
set title "(f) F1, F2 (biaxial)"
if (!guard(nvalid("f1_crack_mean") + nvalid("f1_nonlinear_mean") + nvalid("f2_mean"))) { set yrange [0:1]; set label 1 "no data" at graph 0.5, 0.5 center }
set ylabel "fraction of the peak; slope ratio"
plot t using ($1*sh(-1)):(m("f1_crack")):(s("f1_crack")) with yerrorbars lc 1 pt 7 ps 0.8 title "F1 first crack", \
     t using ($1*sh(-1)):(m("f1_crack")) with lines lc 1 notitle, \
     t using ($1):(m("f1_nonlinear")):(s("f1_nonlinear")) with yerrorbars lc 2 pt 5 ps 0.8 title "F1 nonlinearity", \
     t using ($1):(m("f1_nonlinear")) with lines lc 2 dt 2 notitle, \
     t using ($1*sh(1)):(m("f2")):(s("f2")) with yerrorbars lc 3 pt 9 ps 0.8 title "F2 slope ratio", \
     t using ($1*sh(1)):(m("f2")) with lines lc 3 dt 3 notitle
unset multiplot
