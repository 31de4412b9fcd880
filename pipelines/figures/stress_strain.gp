# SPDX-License-Identifier: GPL-2.0-or-later
# Stress paths (make confined, lab-path) and the laboratory's test (make
# biaxial-lab): axial stress against axial strain of each run's events
# (crack-stats curve.tsv; the saw-tooth of the sequentially linear model),
# one line per run; with "volumetric", the volumetric strain against the
# axial strain beside it (compaction positive: where it turns down, the
# specimen dilates).
# Usage: gnuplot -c stress_strain.gp OUT TITLE "LABEL ..." "CURVE ..." [volumetric]
# (space-separated lists: gnuplot -c passes at most 9 arguments)
d = ARG0; i = strlen(d); while (i > 0 && d[i:i] ne "/") { i = i - 1 }
here = i > 0 ? d[1:i] : ""
load here."funcs.gp"
fig_w = 6.5; fig_h = 4.2
out = ARG1
if (ARGC != 4 && !(ARGC == 5 && ARG5 eq "volumetric")) {
    print "stress_strain.gp: usage: OUT TITLE \"LABEL ...\" \"CURVE ...\" [volumetric]"; exit status 2
}
vol = ARGC == 5
if (vol) { fig_w = 11.0 }
labels = ARG3; curves = ARG4
ncase = words(curves)
if (ncase < 1 || words(labels) != ncase) { print "stress_strain.gp: as many labels as curves"; exit status 2 }
load here."common.gp"
set xlabel "axial strain ε_a (%)"
set ylabel "axial stress σ_1"
set key bottom right opaque box font font_small
set grid lc "#dddddd"
set colorsequence default
if (vol) {
    set multiplot layout 1, 2 title ARG2
    set title "(a) stress-strain"
} else {
    set title ARG2
}
plot for [j=1:ncase] word(curves, j) using ($6*100):4 with lines lc j lw 1.5 title word(labels, j)
if (vol) {
    set title "(b) volumetric strain: a fall is dilatancy"
    set ylabel "volumetric strain ε_v (%, compaction > 0)"
    set key top left
    plot for [j=1:ncase] word(curves, j) using (100*column("axial_strain")):(100*column("volumetric_strain")) \
             with lines lc j lw 1.5 title word(labels, j), \
         0 with lines lc "black" lw 0.8 notitle
    unset multiplot
}
