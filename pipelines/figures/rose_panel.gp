# SPDX-License-Identifier: GPL-2.0-or-later
# One rose diagram (loaded by fig12.gp / fig16.gp): wedges of the fraction
# of planes per orientation bin, mirrored (a plane at a is also at a+180),
# with +- sqrt(n)/N error bars.  Set before loading: rose_file (rose.tsv),
# rose_col (cracks or interfaces), rose_title.
vals = system(sprintf("awk -F'\t' 'NR==1{for(i=1;i<=NF;i++)h[$i]=i; next} {printf \"%%s %%s %%s %%s \", $2, $3, $h[\"%s_frac\"], $h[\"%s_frac_err\"]}' '%s'", rose_col, rose_col, rose_file))
ntot = system(sprintf("awk -F'\t' 'NR==1{for(i=1;i<=NF;i++)h[$i]=i; next} {s+=$h[\"%s\"]} END{print s+0}' '%s'", rose_col, rose_file))
nb = words(vals) / 4
rmax = 0
do for [k=1:nb] { v = real(word(vals, 4*k-1)) + real(word(vals, 4*k)); if (v > rmax) { rmax = v } }
if (rmax <= 0) { rmax = 1 }
# a round reference radius
step = 10**floor(log10(rmax)); ref = step * floor(rmax / step); if (ref <= 0) { ref = step }
R = 1.15 * rmax
unset object; unset arrow; unset label
set size ratio -1
set xrange [-R:R]; set yrange [-R:R]
unset xtics; unset ytics; unset border; unset xlabel; unset ylabel
set key off
set title sprintf("%s (n = %s)", rose_title, ntot)
obj = 1
do for [half=0:1] {
    do for [k=1:nb] {
        a0 = (real(word(vals, 4*k-3)) + 180*half) * pi / 180
        a1 = (real(word(vals, 4*k-2)) + 180*half) * pi / 180
        r = real(word(vals, 4*k-1))
        if (r > 0) {
            set object obj polygon from 0,0 to r*cos(a0),r*sin(a0) to r*cos(a0+(a1-a0)/4),r*sin(a0+(a1-a0)/4) to r*cos(a0+(a1-a0)/2),r*sin(a0+(a1-a0)/2) to r*cos(a0+3*(a1-a0)/4),r*sin(a0+3*(a1-a0)/4) to r*cos(a1),r*sin(a1) to 0,0 fc rgb rose_color fs solid 0.6 border lc "black" lw 0.5 front
            obj = obj + 1
        }
    }
}
set object obj circle at 0,0 size ref fs empty border lc "#888888" dt 2 lw 0.8 back
set object obj+1 circle at 0,0 size ref/2 fs empty border lc "#bbbbbb" dt 2 lw 0.8 back
set label 1 sprintf("%g %%", 100*ref) at ref*cos(pi/8), ref*sin(pi/8) left offset 0.3,0 tc "#555555" font font_small
set arrow 1 from -R,0 to R,0 nohead lc "#bbbbbb" lw 0.5 back
set arrow 2 from 0,-R to 0,R nohead lc "#bbbbbb" lw 0.5 back
set label 2 "90° (axial)" at 0, R center offset 0,0.6 font font_small
set label 3 "0°" at R, 0 left offset 0.3,0 font font_small
plot '+' using (NaN):(NaN) notitle, \
     rose_file using ((column(rose_col."_frac")-column(rose_col."_frac_err"))*cos(pi*$4/180)):((column(rose_col."_frac")-column(rose_col."_frac_err"))*sin(pi*$4/180)):(2*column(rose_col."_frac_err")*cos(pi*$4/180)):(2*column(rose_col."_frac_err")*sin(pi*$4/180)) with vectors nohead lc "black" lw 1 notitle, \
     rose_file using (-(column(rose_col."_frac")-column(rose_col."_frac_err"))*cos(pi*$4/180)):(-(column(rose_col."_frac")-column(rose_col."_frac_err"))*sin(pi*$4/180)):(-2*column(rose_col."_frac_err")*cos(pi*$4/180)):(-2*column(rose_col."_frac_err")*sin(pi*$4/180)) with vectors nohead lc "black" lw 1 notitle
