# SPDX-License-Identifier: GPL-2.0-or-later
# Fig. 16: rose diagrams of the microcrack planes of two runs, e.g. (a)
# axial and (b) lateral (radial) loading, 0-180 degrees (90 = axial).
# Usage: gnuplot -c fig16.gp OUT ROSE_A LABEL_A ROSE_B LABEL_B
d = ARG0; i = strlen(d); while (i > 0 && d[i:i] ne "/") { i = i - 1 }
here = i > 0 ? d[1:i] : ""
load here."funcs.gp"
fig_w = 6.5; fig_h = 3.6
out = ARG1
if (ARGC < 5) { print "fig16.gp: usage: OUT ROSE_A LABEL_A ROSE_B LABEL_B"; exit status 2 }
load here."common.gp"
set multiplot layout 1,2 margins 0.04, 0.96, 0.04, 0.86 spacing 0.08, 0
rose_col = "cracks"
rose_file = ARG2; rose_title = "(a) ".ARG3; rose_color = c_tensile
load here."rose_panel.gp"
rose_file = ARG4; rose_title = "(b) ".ARG5; rose_color = c_shear
load here."rose_panel.gp"
unset multiplot
