# SPDX-License-Identifier: GPL-2.0-or-later
# Fig. 9: (a) axial load / peak load and permeability k/k0 (both directions)
# against axial strain, (b) microcracks per axial-strain interval by mode.
# Usage: gnuplot -c fig09.gp OUT MEAN_CURVE MEAN_COUNTS CURVE [CURVE ...]
# MEAN_* are the tables of `figures.sh mean`; each CURVE a crack-stats
# curve.tsv (one run: drawn as is; several: thin lines under the mean with
# a band of +- one standard deviation over the runs).
d = ARG0; i = strlen(d); while (i > 0 && d[i:i] ne "/") { i = i - 1 }
here = i > 0 ? d[1:i] : ""
load here."funcs.gp"
fig_w = 6.5; fig_h = 6.5
out = ARG1
load here."common.gp"
mean = ARG2; counts = ARG3
nrun = ARGC - 3
if (nrun < 1) { print "fig09.gp: usage: OUT MEAN_CURVE MEAN_COUNTS CURVE..."; exit status 2 }
stats counts using 2 nooutput
xmax = STATS_max * 100
bin = STATS_max / STATS_records * 100
set xrange [0:xmax]
set multiplot layout 2,1 margins 0.12, 0.86, 0.09, 0.95 spacing 0, 0.09
# (a) load and k/k0
set title "(a) load and permeability against axial strain"
unset xlabel
set ylabel "axial load / peak load"
set y2label "permeability k / k_0" offset -1,0
set yrange [0:1.15]
set ytics 0.2 nomirror
set y2tics
set key top left Left reverse opaque box width 1 samplen 2
set grid xtics ytics lc "#dddddd"
if (nrun == 1) {
    plot ARG4 using ($6*100):3 with lines lc "black" lw 1.5 title "load / peak", \
         ARG4 using ($6*100):9 axes x1y2 with lines lc rgb c_shear lw 1.5 title "k_{yy}/k_0 (along the load)", \
         ARG4 using ($6*100):10 axes x1y2 with lines lc rgb c_tensile lw 1.5 dt 2 title "k_{xx}/k_0 (across)"
} else {
    plot mean using ($1*100):($3-$4):($3+$4) with filledcurves fc "black" notitle, \
         for [j=4:ARGC] ARGV[j] using ($6*100):3 with lines lc "#999999" lw 0.5 notitle, \
         mean using ($1*100):3 with lines lc "black" lw 2 title sprintf("load / peak (mean of %d ± s.d.)", nrun), \
         mean using ($1*100):($5-$6):($5+$6) axes x1y2 with filledcurves fc rgb c_shear notitle, \
         mean using ($1*100):5 axes x1y2 with lines lc rgb c_shear lw 2 title "k_{yy}/k_0 (along the load)", \
         mean using ($1*100):($7-$8):($7+$8) axes x1y2 with filledcurves fc rgb c_tensile notitle, \
         mean using ($1*100):7 axes x1y2 with lines lc rgb c_tensile lw 2 dt 2 title "k_{xx}/k_0 (across)"
}
# (b) microcracks per strain interval, stacked by mode
unset y2label; unset y2tics; set ytics mirror autofreq
set title "(b) microcracks per strain interval"
set xlabel "axial strain ε_a (%)"
set ylabel sprintf("microcracks per Δε_a = %.2g %%", bin)
set yrange [0:*]
set key top left Left reverse opaque box width 1 samplen 2
set style fill solid 0.8 border lc "black"
set boxwidth 0.9 relative
plot counts using ($3*100):($5+$7+$9) with boxes fc rgb c_tensile title "tensile", \
     counts using ($3*100):($7+$9) with boxes fc rgb c_shear title "shear", \
     counts using ($3*100):9 with boxes fc rgb c_grain title "grain", \
     counts using ($3*100):11:12 with yerrorbars lc "black" pt 0 title (nrun > 1 ? sprintf("total ± s.d. (%d runs)", nrun) : "")
unset multiplot
