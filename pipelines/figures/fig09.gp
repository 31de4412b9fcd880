# SPDX-License-Identifier: GPL-2.0-or-later
# Fig. 9: (a) axial load / peak load and permeability k/k0 (both directions)
# against axial strain, (b) microcracks per axial-strain interval by mode.
# Usage: gnuplot -c fig09.gp OUT COUNTS run STATES ENVELOPE [PANEL]
#        gnuplot -c fig09.gp OUT COUNTS mean MEAN CURVE [CURVE ...]
# COUNTS and MEAN are tables of `figures.sh mean`.  One run (`run`): the
# critical states of its events (STATES, ENVELOPE of `figures.sh`'s
# states_table) as points, the loading envelope through those that set a
# new largest strain as lines, and the saw-tooth in event order (its
# snap-backs included) faint behind.  PANEL (figures.sh's panel_table): at
# a constant confinement the ordinate is the axial stress in the stream's
# units with the confinement named, and a run with no snap-back (under
# displacement control) has no saw-tooth line or legend.  Several (`mean`): each CURVE (a
# crack-stats curve.tsv) faint, the mean over the runs with a +- one
# standard deviation band, and the number of runs averaged marked where it
# changes (the mean table stops where fewer than half remain).
# The legend sits above the panel, outside the data.  With `layout`
# defined (gnuplot -e "layout='FILE'"), panel (a)'s plot box in pixels and
# its axis ranges are written to FILE (the tests' pixel checks).
d = ARG0; i = strlen(d); while (i > 0 && d[i:i] ne "/") { i = i - 1 }
here = i > 0 ? d[1:i] : ""
load here."funcs.gp"
fig_w = 6.5; fig_h = 7.0
out = ARG1
load here."common.gp"
counts = ARG2; kind = ARG3
if (ARGC < 5 || (kind ne "run" && kind ne "mean") || (kind eq "run" && ARGC != 5 && ARGC != 6)) {
    print "fig09.gp: usage: OUT COUNTS run STATES ENVELOPE [PANEL] | OUT COUNTS mean MEAN CURVE..."; exit status 2
}
# the panel's keys (run mode with PANEL), else the paper's load / peak with the saw-tooth
panel = (kind eq "run" && ARGC == 6) ? ARGV[6] : ""
pv(k) = panel eq "" ? "" : system(sprintf("awk -F'\t' -v k='%s' '$1==k{print $2; exit}' '%s'", k, panel))
stress = pv("ordinate") eq "axial_stress"
conf = pv("confinement")
sawtooth = panel eq "" || pv("sawtooth") eq "yes"
nrun = kind eq "run" ? 1 : ARGC - 4
stats counts using 2 nooutput
xmax = STATS_max * 100
bin = STATS_max / STATS_records * 100
c_peak = "#ff7f0e"
set xrange [0:xmax*1.03]
set multiplot layout 2,1 margins 0.12, 0.86, 0.08, 0.89 spacing 0, 0.08
# (a) load and k/k0; the key above the panel, where it hides no data
unset title
set label 1 "(a)" at graph 0, graph 1.03 left
unset xlabel
set y2label "permeability k / k_0" offset -1,0
if (stress) {
    set ylabel sprintf("axial stress σ_1 (the stream's stress units),\nconfinement σ_3 = %s held", conf)
    set yrange [0:*]; set ytics autofreq nomirror
} else {
    set ylabel "axial load / peak load"
    set yrange [0:1.1]; set ytics 0.2 nomirror
}
set y2tics
set key at screen 0.5, screen 0.995 center top horizontal maxcols 3 Left reverse noopaque nobox samplen 2 spacing 1.1 width -2 font font_small
set grid xtics ytics lc "#dddddd"
if (kind eq "run") {
    states = ARGV[4]; env = ARGV[5]
    ycol = stress ? "axial_stress" : "load_rel"
    # without a snap-back (displacement control: the strain never falls) the
    # run in event order is the curve, its stress drops at a fixed strain
    # included; with snap-backs, the envelope through the new largest strains
    main = sawtooth ? env : states
    # the saw-tooth in event order, faint: only where it differs from the envelope
    plot states using (sawtooth ? 100*column("axial_strain") : NaN):ycol with lines lc "#c8c8c8" lw 0.6 title (sawtooth ? "saw-tooth (event order)" : ""), \
         states using (sawtooth ? 100*column("axial_strain") : NaN):"kyy_rel" axes x1y2 with lines lc "#bcd3e8" lw 0.6 notitle, \
         states using (sawtooth ? 100*column("axial_strain") : NaN):"kxx_rel" axes x1y2 with lines lc "#efc0c0" lw 0.6 notitle, \
         main using (100*column("axial_strain")):ycol with lines lc "black" lw 1.2 title (sawtooth ? "loading envelope" : "the run, event by event (no snap-back)"), \
         states using (100*column("axial_strain")):ycol with points pt 7 ps 0.45 lc "black" title (stress ? "critical states: σ_1" : "critical states: load / peak"), \
         main using (100*column("axial_strain")):"kyy_rel" axes x1y2 with lines lc rgb c_shear lw 1.2 notitle, \
         states using (100*column("axial_strain")):"kyy_rel" axes x1y2 with points pt 7 ps 0.35 lc rgb c_shear title "k_{yy}/k_0 (along the load)", \
         main using (100*column("axial_strain")):"kxx_rel" axes x1y2 with lines lc rgb c_tensile lw 1.2 dt 2 notitle, \
         states using (100*column("axial_strain")):"kxx_rel" axes x1y2 with points pt 5 ps 0.35 lc rgb c_tensile title "k_{xx}/k_0 (across)", \
         states using (100*column("axial_strain")):(column("peak") > 0 ? column(ycol) : NaN) with points pt 13 ps 1.6 lc rgb c_peak title "peak"
} else {
    mean = ARGV[4]
    # the points where the number of runs averaged changes (and the first)
    prev_n = -1
    nchanged(n) = (changed = (n != prev_n), prev_n = n, changed)
    plot for [j=5:ARGC] ARGV[j] using (100*column("axial_strain")):"load_rel" with lines lc "#b0b0b0" lw 0.4 notitle, \
         mean using ($1*100):($3-$4):($3+$4) with filledcurves fc "black" fs transparent solid 0.25 noborder notitle, \
         mean using ($1*100):3 with lines lc "black" lw 2 title sprintf("load / peak: mean ± s.d. of the %d runs, where ≥ half reach", nrun), \
         mean using ($1*100):($5-$6):($5+$6) axes x1y2 with filledcurves fc rgb c_shear fs transparent solid 0.25 noborder notitle, \
         mean using ($1*100):5 axes x1y2 with lines lc rgb c_shear lw 2 title "k_{yy}/k_0 (along the load)", \
         mean using ($1*100):($7-$8):($7+$8) axes x1y2 with filledcurves fc rgb c_tensile fs transparent solid 0.25 noborder notitle, \
         mean using ($1*100):7 axes x1y2 with lines lc rgb c_tensile lw 2 dt 2 title "k_{xx}/k_0 (across)", \
         mean using ($1*100):(nchanged($2) ? 0.03 : NaN):(sprintf("%d runs", $2)) with labels left offset 0.3,0 point pt 2 ps 0.8 lc "#555555" tc "#555555" font font_small title "runs averaged from here on"
}
if (exists("layout")) {
    set print layout
    print "width_px\theight_px\tterm_xmin\tterm_xmax\tterm_ymin\tterm_ymax\tx_min\tx_max\ty_min\ty_max"
    print sprintf("%d\t%d\t%.6g\t%.6g\t%.6g\t%.6g\t%.9g\t%.9g\t%.9g\t%.9g", fig_w*200, fig_h*200, \
        GPVAL_TERM_XMIN, GPVAL_TERM_XMAX, GPVAL_TERM_YMIN, GPVAL_TERM_YMAX, GPVAL_X_MIN, GPVAL_X_MAX, GPVAL_Y_MIN, GPVAL_Y_MAX)
    unset print
}
unset label 1
# (b) microcracks per strain interval, stacked by mode
unset y2label; unset y2tics; set ytics mirror autofreq
set label 2 "(b)" at graph 0, graph 1.03 left
set xlabel "axial strain ε_a (%)"
set ylabel sprintf("microcracks per Δε_a = %.2g %%", bin)
set yrange [0:*]
set key inside top left Left reverse opaque box width 1 samplen 2 vertical maxcols 1 font ""
set style fill solid 0.8 border lc "black"
set boxwidth 0.9 relative
plot counts using ($3*100):($5+$7+$9) with boxes fc rgb c_tensile title "tensile", \
     counts using ($3*100):($7+$9) with boxes fc rgb c_shear title "shear", \
     counts using ($3*100):9 with boxes fc rgb c_grain title "grain", \
     counts using ($3*100):11:12 with yerrorbars lc "black" pt 0 title (nrun > 1 ? sprintf("total ± s.d. (%d runs)", nrun) : "")
unset multiplot
