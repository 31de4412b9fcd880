# SPDX-License-Identifier: GPL-2.0-or-later
# Shared settings of the figure scripts: the terminal chosen from the
# output file's extension (.png: pngcairo, or png without cairo; .pdf:
# pdfcairo; .svg: svg), sized for a page-width figure (fig_w x fig_h
# inches, set by the caller before loading), tab-separated tables with a
# column-name first line, and the colours of the failure modes.
if (!exists("fig_w")) fig_w = 6.5
if (!exists("fig_h")) fig_h = 4.0
if (!exists("out")) { print "common.gp: set out before loading"; exit status 2 }
n_out = strlen(out)
ext = n_out > 4 ? out[n_out-3:n_out] : ""
if (ext eq ".png") {
    if (strstrt(GPVAL_TERMINALS, "pngcairo") > 0) {
        set terminal pngcairo enhanced size fig_w*200, fig_h*200 font "DejaVu Sans,22" linewidth 2.5
        font_small = ",17"
    } else {
        set terminal png enhanced size fig_w*200, fig_h*200 font "DejaVu Sans,22" linewidth 3
        font_small = ",17"
    }
} else {
    if (ext eq ".pdf") {
        set terminal pdfcairo enhanced size fig_w, fig_h font "DejaVu Sans,9" linewidth 1.2
        font_small = ",7"
    } else {
        if (ext eq ".svg") {
            set terminal svg enhanced size fig_w*100, fig_h*100 font "DejaVu Sans,11" linewidth 1.2
            font_small = ",9"
        } else {
            print sprintf("figure: output '%s' must end in .png, .pdf or .svg", out)
            exit status 2
        }
    }
}
set output out
set datafile separator "\t"
set datafile columnheaders
set datafile missing ""

# failure modes (Figs. 7, 10, 11): tensile, shear, grain
c_tensile = "#d62728"
c_shear = "#1f77b4"
c_grain = "#2ca02c"
c_grains = "#b0b0b0"
# mode word -> colour index for "lc variable"
mode_rgb(m) = m == 1 ? 0xd62728 : m == 2 ? 0x1f77b4 : 0x2ca02c
# opaque fills by default: the colour box of a map (Figs. 8, 11) is drawn with
# the current fill style, so a transparent default fades it against the map;
# the +- s.d. bands ask for transparency themselves
set style fill solid 1 noborder
# fail with a clear message when an input table is missing
need(f) = system(sprintf("test -s '%s' && echo 1 || echo 0", f)) + 0
