# SPDX-License-Identifier: GPL-2.0-or-later
# Fig. 12: rose diagrams of (a) all interface planes and (b) the
# stress-induced microcrack planes, 0-180 degrees (90 = parallel to the
# axial load), as fractions per bin with +- sqrt(n)/N error bars.
# Usage: gnuplot -c fig12.gp OUT ROSE_TSV
d = ARG0; i = strlen(d); while (i > 0 && d[i:i] ne "/") { i = i - 1 }
here = i > 0 ? d[1:i] : ""
load here."funcs.gp"
fig_w = 6.5; fig_h = 3.6
out = ARG1
load here."common.gp"
set multiplot layout 1,2 margins 0.04, 0.96, 0.04, 0.86 spacing 0.08, 0
rose_file = ARG2
rose_col = "interfaces"; rose_title = "(a) all interfaces"; rose_color = c_grains
load here."rose_panel.gp"
rose_col = "cracks"; rose_title = "(b) microcracks"; rose_color = c_tensile
load here."rose_panel.gp"
unset multiplot
