# SPDX-License-Identifier: GPL-2.0-or-later
# Fig. 11: localization of the microcracks into a shear band after the
# peak: the crack-density map, the cracks (post-peak ones dark), and the
# band crack-stats found (its direction and angle to the maximum load).
# Usage: gnuplot -c fig11.gp OUT STATS_DIR [NAME [TITLE]]  (default: last)
d = ARG0; i = strlen(d); while (i > 0 && d[i:i] ne "/") { i = i - 1 }
here = i > 0 ? d[1:i] : ""
load here."funcs.gp"
dir = ARG2
name = ARGC >= 3 ? ARG3 : "last"
W = real(summary_value(dir, "box_width")); H = real(summary_value(dir, "box_height"))
fig_h = 6.5; fig_w = fig_h * W / H * 1.05 + 1.8
out = ARG1
load here."common.gp"
cfile = dir."/".specimen_field(dir, name, 8)
ba = summary_value(dir, "band_angle"); loc = summary_value(dir, "localization")
set size ratio -1
set xrange [0:W]; set yrange [0:H]
set xlabel "x (mm)"; set ylabel "y (mm)"
# the title (ARG4, from figures.sh's band_table) says whether the band
# passes REPORT.md's F6 test; without it, the band as crack-stats found it
if (ARGC >= 4) { set title ARG4 noenhanced } else {
    set title (ba ne "" ? sprintf("shear band at %.1f° to the maximum load,\nlocalization %.2f", real(ba), real(loc)) : "no shear band found")
}
set cblabel "crack density (cracks / mm^2)"
set palette defined (0 "white", 0.3 "#fdd49e", 0.7 "#fc8d59", 1 "#b30000")
set cbrange [0:*]
# the colour box beside the map, opaque (common.gp's fill style) so that
# its colours are the map's; placed in graph coordinates, so the layout
# file locates it for the tests
set colorbox user origin graph 1.04, graph 0 size graph 0.06, graph 1
set key off
set label 101 "━ pre-peak crack" at screen 0.04, 0.025 left tc "#888888" font font_small
set label 102 "━ post-peak crack" at screen 0.37, 0.025 left tc "black" font font_small
set label 103 "╍ densest strip" at screen 0.72, 0.025 left tc rgb c_shear font font_small
set bmargin 5
plot dir."/density.tsv" using 7:8:($4-$3)/2:($6-$5)/2:11 with boxxyerror fs solid 1 noborder fc palette notitle, \
     cfile using 9:10:11:12 with vectors nohead lw 1 lc "#888888" notitle, \
     cfile using 9:10:11:($13 > 0 ? $12 : NaN) with vectors nohead lw 1.6 lc "black" notitle, \
     dir."/band.tsv" using 2:3:4:5 with vectors nohead lw 2.5 dt 2 lc rgb c_shear notitle
if (exists("layout")) {
    set print layout
    print "width_px\theight_px\tterm_xmin\tterm_xmax\tterm_ymin\tterm_ymax\tx_min\tx_max\ty_min\ty_max\tcb_min\tcb_max"
    print sprintf("%d\t%d\t%.6g\t%.6g\t%.6g\t%.6g\t%.9g\t%.9g\t%.9g\t%.9g\t%.9g\t%.9g", fig_w*200, fig_h*200, \
        GPVAL_TERM_XMIN, GPVAL_TERM_XMAX, GPVAL_TERM_YMIN, GPVAL_TERM_YMAX, GPVAL_X_MIN, GPVAL_X_MAX, GPVAL_Y_MIN, GPVAL_Y_MAX, \
        GPVAL_CB_MIN, GPVAL_CB_MAX)
    unset print
}
