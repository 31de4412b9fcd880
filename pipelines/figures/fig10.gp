# SPDX-License-Identifier: GPL-2.0-or-later
# Fig. 10: microcracks (coloured by mode) at several load levels, e.g. 75 %
# of the peak before it (point A), at the peak (B) and after it (C).
# Usage: gnuplot -c fig10.gp OUT STATS_DIR GEOMETRY NAME [NAME ...]  (names
# of crack-stats --specimen-at entries, e.g. pre:0.75 peak last).  GEOMETRY
# "packed": the grains and cracks of the specimen tables at their packed
# positions (a frozen run, whose displacements are small); "deformed:PREFIX":
# at their deformed ones, from PREFIX_<j>_grains.tsv and PREFIX_<j>_cracks.tsv
# of panel j (figures.sh's deformed_tables: packed + the frame's displacement).
d = ARG0; i = strlen(d); while (i > 0 && d[i:i] ne "/") { i = i - 1 }
here = i > 0 ? d[1:i] : ""
load here."funcs.gp"
dir = ARG2
geom = ARG3
npanel = ARGC - 3
if (npanel < 1 || (geom ne "packed" && geom[1:9] ne "deformed:")) {
    print "fig10.gp: usage: OUT STATS_DIR packed|deformed:PREFIX NAME..."; exit status 2
}
deformed = geom ne "packed"
prefix = deformed ? geom[10:] : ""
W = real(summary_value(dir, "box_width")); H = real(summary_value(dir, "box_height"))
fig_w = 6.5; fig_h = fig_w / npanel * H / W * 0.85 + 1.4
out = ARG1
load here."common.gp"
set multiplot layout 1, npanel margins 0.10, 0.98, 0.21, 0.88 spacing 0.04, 0
set size ratio -1
set xrange [0:W]; set yrange [0:H]
set xlabel "x (mm)"
set key off
letters = "abcdefgh"
# the mode colours, as a legend line under the panels
set label 101 "microcracks:" at screen 0.30, 0.03 right
set label 102 "━ tensile" at screen 0.32, 0.03 left tc rgb c_tensile
set label 103 "━ shear" at screen 0.50, 0.03 left tc rgb c_shear
set label 104 "━ grain fracture" at screen 0.66, 0.03 left tc rgb c_grain
set label 105 (deformed ? "grains at their deformed positions: packed + the frame's displacement (updated geometry)" \
                        : "grains at their packed positions") at screen 0.5, 0.08 center font font_small
do for [j=4:ARGC] {
    name = ARGV[j]
    gfile = deformed ? sprintf("%s_%d_grains.tsv", prefix, j-3) : dir."/".specimen_field(dir, name, 7)
    cfile = deformed ? sprintf("%s_%d_cracks.tsv", prefix, j-3) : dir."/".specimen_field(dir, name, 8)
    ev = int(specimen_field(dir, name, 2)); pk = int(summary_value(dir, "peak_event"))
    set title sprintf("(%s) %.0f %% of peak\n%s, event %d", letters[j-3:j-3], 100*real(specimen_field(dir, name, 4)), ev < pk ? "pre-peak" : (ev == pk ? "peak" : "post-peak"), ev)
    if (j == 4) { set ylabel "y (mm)"; set format y "%g" } else { unset ylabel; set format y "" }
    plot gfile using 2:3:4 with circles fc rgb c_grains fs solid 0.5 noborder notitle, \
         cfile using 9:10:11:12:(mode_rgb($2)) with vectors nohead lw 1.6 lc rgb variable notitle
}
unset multiplot
