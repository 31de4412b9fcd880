# SPDX-License-Identifier: GPL-2.0-or-later
# Fig. 7: the specimen (grains as circles, cement bonds as lines between
# grain centres or to the platens) with the biaxial load arrows.
# Usage: gnuplot -c fig07.gp OUT STATS_DIR [NAME]   (NAME: a specimen_index
# entry of crack-stats --specimen-at, default 0 = undeformed)
d = ARG0; i = strlen(d); while (i > 0 && d[i:i] ne "/") { i = i - 1 }
here = i > 0 ? d[1:i] : ""
load here."funcs.gp"
dir = ARG2
name = ARGC >= 3 ? ARG3 : "0"
W = real(summary_value(dir, "box_width")); H = real(summary_value(dir, "box_height"))
fig_h = 6.5; fig_w = fig_h * (W + 0.4 * W) / (H + 0.35 * H) + 0.6
out = ARG1
load here."common.gp"
gfile = dir."/".specimen_field(dir, name, 7)
grains_n = int(specimen_field(dir, name, 2))
set size ratio -1
set xrange [-0.22*W:1.22*W]
set yrange [-0.17*H:1.17*H]
set xlabel "x (mm)"
set ylabel "y (mm)"
set title sprintf("specimen %.3g mm × %.3g mm\nbiaxial load, arrows at 4 : 1", W, H)
set key off
set object 1 rect from 0,0 to W,H fs empty border lc "black" lw 1 behind
# load arrows: axial on the platens (top, bottom), lateral on the sides, lengths 4 : 1
do for [k=1:5] {
    xa = W * (k - 0.5) / 5
    set arrow from xa, 1.15*H to xa, 1.01*H lc "black" lw 1.5 head filled size screen 0.015,20
    set arrow from xa, -0.15*H to xa, -0.01*H lc "black" lw 1.5 head filled size screen 0.015,20
}
do for [k=1:5] {
    ya = H * (k - 0.5) / 5
    set arrow from -0.035*H, ya to -0.005*H, ya lc "black" lw 1.5 head filled size screen 0.01,20
    set arrow from W + 0.035*H, ya to W + 0.005*H, ya lc "black" lw 1.5 head filled size screen 0.01,20
}
plot gfile using 2:3:4 with circles fc rgb c_grains fs solid 0.7 border lc "#606060" notitle, \
     dir."/bonds.tsv" using 5:6:7:8 with vectors nohead lc "#303030" lw 0.6 notitle
