# SPDX-License-Identifier: GPL-2.0-or-later
# The figure scripts (pipelines/figures.sh, pipelines/figures/*.gp) on
# crack-stats tables of fixture streams: every figure writes a non-empty
# PNG and vector file; the seed-averaging step gives known means and
# spreads; missing inputs give clear errors.
. "$TESTS/lib.sh"
CS="$BIN/crack-stats"
FIG="$ROOT/pipelines/figures.sh"
at=0,pre:0.75,peak,last
cp "$FIXTURES/cracks_biaxial.dem" s1.dem
for seed in 2 3; do awk -v seed=$seed -f "$FIXTURES/cracks_biaxial_gen.awk" > s$seed.dem; done
for k in 1 2 3; do "$CS" --out r$k --specimen-at $at s$k.dem; done
check "crack-stats tables for three seeds" test -s r1/curve.tsv -a -s r2/curve.tsv -a -s r3/curve.tsv
vec=pdf; "${GNUPLOT:-gnuplot}" -e 'print GPVAL_TERMINALS' 2>&1 | grep -qw pdfcairo || vec=svg
is_image() { # is_image BASE: BASE.png is a PNG, BASE.$vec a PDF / SVG, both non-empty
    [ -s "$1.png" ] && [ -s "$1.$vec" ] && [ "$(head -c 8 "$1.png" | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a ] &&
        { [ $vec = svg ] && grep -q '<svg' "$1.svg" || head -c 5 "$1.pdf" | grep -q '%PDF-'; }
}
bash "$FIG" all r1 figs 2>err.txt
check "figures.sh all: exit 0, no messages" test $? -eq 0 -a ! -s err.txt
for f in 07 08 09 10 11 12; do check "fig$f: PNG and $vec written" is_image figs/fig$f; done
bash "$FIG" fig09 e09 r1 r2 r3
check "fig09 over three seeds" is_image e09
bash "$FIG" fig13 e13 "K/K0 = 1=r1,r2" "K/K0 = 0.6=r3"
check "fig13 with two cases (one of two seeds)" is_image e13
bash "$FIG" fig15 e15 "axial=r1,r2,r3" "lateral=r2"
check "fig15 with two cases" is_image e15
bash "$FIG" fig16 e16 axial=r1 lateral=r2
check "fig16 with two runs" is_image e16

# the averaging step: one run with 20 bins reproduces crack-stats' counts
bash "$FIG" mean axial_strain 20 0 m1.tsv c1.tsv r1/curve.tsv
check "mean counts of one run = crack-stats counts.tsv (range / 20 bins)" test \
    "$(awk -F'\t' 'NR>1{printf "%d/%d/%d ", $5, $7, $9}' c1.tsv)" = "$(awk -F'\t' 'NR>1{printf "%d/%d/%d ", $5, $6, $7}' r1/counts.tsv)"
check "one run: spread 0" test "$(awk -F'\t' 'NR>1{s+=$4+$6+$8} END{print s}' m1.tsv)" = 0
bash "$FIG" mean axial_strain 20 0 m11.tsv c11.tsv r1/curve.tsv r1/curve.tsv
check "the same run twice: same mean, spread 0" test "$(cut -f1,3,5,7 m11.tsv | md5sum)" = "$(cut -f1,3,5,7 m1.tsv | md5sum)" -a "$(awk -F'\t' 'NR>1{s+=$4+$6+$8} END{print s}' m11.tsv)" = 0
# two made-up runs: kyy_rel 1 and 0.8 everywhere -> mean 0.9, s.d. 0.1414
printf 'event\taxial_strain\tload_rel\tkyy_rel\tkxx_rel\tmode\n0\t0\t0\t1\t1\tnone\n1\t0.001\t1\t1\t1\ttensile\n2\t0.002\t0.5\t1\t1\tshear\n' > a.tsv
sed 's/\t1\t1\t\(none\|tensile\|shear\)$/\t0.8\t1\t\1/' a.tsv > b.tsv
bash "$FIG" mean axial_strain 2 0 mab.tsv cab.tsv a.tsv b.tsv
check "two runs, k 1 and 0.8: mean 0.9, s.d. sqrt(0.02) at the grid points 0, 0.001, 0.002" test "$(awk -F'\t' 'NR>1{printf "%s/%.6f ", $5, $6}' mab.tsv)" = "0.9/0.141421 0.9/0.141421 0.9/0.141421 "
check "two runs: crack counts per bin, mean of both" test "$(awk -F'\t' 'NR>1{printf "%s/%s/%s ", $5, $7, $11}' cab.tsv)" = "0/0/0 1/1/2 "
bash "$FIG" mean load_rel 2 1 mpp.tsv cpp.tsv a.tsv
check "PREPEAK=1 stops at the peak (load_rel 1: grid 0, 0.5, 1 of one run; one crack)" test "$(awk -F'\t' 'NR>1{n+=$2} END{print n}' mpp.tsv) $(awk -F'\t' 'NR>1{s+=$11} END{print s}' cpp.tsv)" = "3 1"

# errors
"$CS" --out r0 s1.dem
expect_fail 1 "has no '0'" bash "$FIG" all r0 figs0
expect_fail 1 "missing table nosuch/curve.tsv" bash "$FIG" fig09 x nosuch
expect_fail 1 "is not LABEL=DIR" bash "$FIG" fig13 x r1
expect_fail 2 "usage" bash "$FIG" frobnicate

# Seeds pooled for the ensemble roses (figures.sh fig12 / fig16): counts add
# per bin, fractions and sqrt(n)/N errors come from the pooled counts.
mkdir -p ra rb
printf 'bin\tangle_lo\tangle_hi\tangle_mid\tcracks\tcracks_err\tcracks_frac\tcracks_frac_err\ttensile\tshear\tgrain\tprepeak\tpostpeak\tinterfaces\tinterfaces_err\tinterfaces_frac\tinterfaces_frac_err\n0\t0\t90\t45\t1\t1\t0.25\t0.25\t1\t0\t0\t1\t0\t10\t3.1\t0.5\t0.15\n1\t90\t180\t135\t3\t1.7\t0.75\t0.43\t2\t1\t0\t2\t1\t10\t3.1\t0.5\t0.15\n' > ra/rose.tsv
printf 'bin\tangle_lo\tangle_hi\tangle_mid\tcracks\tcracks_err\tcracks_frac\tcracks_frac_err\ttensile\tshear\tgrain\tprepeak\tpostpeak\tinterfaces\tinterfaces_err\tinterfaces_frac\tinterfaces_frac_err\n0\t0\t90\t45\t3\t1.7\t0.75\t0.43\t3\t0\t0\t3\t0\t30\t5.5\t0.6\t0.11\n1\t90\t180\t135\t1\t1\t0.25\t0.25\t0\t1\t0\t0\t1\t20\t4.5\t0.4\t0.09\n' > rb/rose.tsv
bash "$ROOT/pipelines/figures.sh" fig12 pooled ra rb 2> pool.err
check "fig12 over two seeds writes a PNG" sh -c "head -c 8 pooled.png | grep -q PNG"
check "pooled rose: counts add (4 and 4 cracks, 40 and 30 interfaces)" \
    awk -F'\t' 'NR==2{ok=($5==4 && $14==40)} NR==3{ok=ok && ($5==4 && $14==30 && $10==2)} END{exit !ok}' pooled_rose.tsv
check "pooled rose: fractions and errors from the pooled counts (0.5, sqrt(4)/8; 40/70)" \
    awk -F'\t' 'NR==2{d=($7-0.5)^2+($8-0.25)^2+($16-40/70)^2; exit !(d<1e-10)}' pooled_rose.tsv

# ---- issue 18, item 12: the ensemble mean (fig09-ensemble, Figs. 13, 15)
# interpolates each run along its loading envelope on the grid, counts the
# runs per point, and stops where fewer than half remain.  Three made-up
# runs: A with a snap-back (strain 0.001 -> 0.0008) and reaching 0.002,
# B and C ending at 0.001; 4 intervals on 0..0.002.
hdr='event\taxial_strain\tload_rel\tkyy_rel\tkxx_rel\tmode'
printf "$hdr"'\n0\t0\t0\t1\t1\tnone\n1\t0.001\t0.8\t0.9\t0.9\ttensile\n2\t0.0008\t0.5\t0.9\t0.9\tshear\n3\t0.002\t1\t0.8\t0.8\ttensile\n' > ra.tsv
printf "$hdr"'\n0\t0\t0\t1\t1\tnone\n1\t0.001\t0.6\t0.9\t0.9\ttensile\n' > rb.tsv
printf "$hdr"'\n0\t0\t0\t1\t1\tnone\n1\t0.001\t1\t0.9\t0.9\ttensile\n' > rc.tsv
bash "$FIG" mean axial_strain 4 0 m3.tsv c3.tsv ra.tsv rb.tsv rc.tsv
check "ensemble mean: load rises linearly from 0 to the first crack (x = 0.0005: mean of 0.4, 0.3, 0.5; not 0 carried from event 0)" \
    awk -F'\t' '$1==0.0005{ok=($2==3 && ($3-0.4)^2<1e-18 && ($5-0.95)^2<1e-18)} END{exit !ok}' m3.tsv
check "ensemble mean: n = runs averaged (3 at 0, 0.0005, 0.001)" test "$(awk -F'\t' 'NR>1{printf "%s:%s ", $1, $2}' m3.tsv)" = "0:3 0.0005:3 0.001:3 "
check "ensemble mean: stops where fewer than half of the runs remain (1 of 3 beyond 0.001)" test "$(awk 'END{print NR}' m3.tsv)" = 4
bash "$FIG" mean axial_strain 4 0 m2.tsv c2.tsv ra.tsv rb.tsv
check "ensemble mean: 1 of 2 runs is half, kept; A interpolated along its envelope past the snap-back (0.0015: 0.9, not 0.79)" \
    awk -F'\t' '$1==0.0015{ok=($2==1 && ($3-0.9)^2<1e-18 && $4==0)} END{exit !ok}' m2.tsv
check "ensemble mean of the three fixture runs: load > 0 at every strain > 0, and every point averages at least half of the runs" \
    awk -F'\t' 'NR>1 && $1>0 && !($3>0) {bad=1} NR>1 && 2*$2<3 {bad=1} END{exit bad || NR<10}' e09_curve.tsv

# ---- issue 18, item 11: Fig. 9 of one run draws its critical states as
# points, the loading envelope through the states that set a new largest
# strain, and the saw-tooth (event order) faint; the legend hides no data.
check "fig09_states.tsv: one state per event of curve.tsv, in event order" test \
    "$(awk -F'\t' 'NR>1{printf "%s ", $1}' figs/fig09_states.tsv)" = "$(awk -F'\t' 'NR>1{printf "%s ", $1}' r1/curve.tsv)"
# a run with snap-backs: strain falls at events 3 and 5; the peak (event 4)
# at small strain, top left of the panel
mkdir -p sb
printf 'event\tload_factor\tload_rel\taxial_strain\tkyy_rel\tkxx_rel\tmode\n0\t0\t0\t0\t1\t1\tnone\n1\t5\t0.5\t0.0004\t0.99\t0.98\ttensile\n2\t8\t0.8\t0.0006\t0.97\t0.96\ttensile\n3\t7\t0.7\t0.0005\t0.97\t0.95\tshear\n4\t10\t1\t0.0007\t0.96\t0.94\ttensile\n5\t4\t0.4\t0.0003\t0.99\t0.93\tshear\n6\t6\t0.6\t0.004\t0.9\t0.9\ttensile\n' > sb/curve.tsv
bash "$FIG" fig09 sb9 sb 2> sb9.err
check "fig09 of one run with snap-backs: exit 0, PNG and $vec" is_image sb9
check "states: envelope flags the events that set a new largest strain (0 1 2 4 6), peak the first load_rel 1 (event 4)" test \
    "$(awk -F'\t' 'NR>1 && $6==1{printf "%s ", $1} NR>1 && $7==1{p=p $1} END{print "peak " p}' sb9_states.tsv)" = "0 1 2 4 6 peak 4"
check "envelope table: strain strictly increasing, the flagged states" awk -F'\t' \
    'NR>1{if (NR>2 && !($2>x)) bad=1; x=$2; s=s $1 " "} END{exit bad || s!="0 1 2 4 6 "}' sb9_envelope.tsv
# rendered check: the peak marker (orange) is drawn where the layout puts
# the peak (axes in pixels from gnuplot), i.e. not under the legend
peak_visible() { # peak_visible BASE: orange pixels within 6 px of the peak's place in BASE.png
    local L=$1_layout.tsv pts
    [ -s "$L" ] || return 1
    pts=$(awk -F'\t' -v OFS=' ' 'FNR==1{next} FILENAME==ARGV[1]{W=$1;H=$2;x0=$3;x1=$4;y0=$5;y1=$6;a=$7;b=$8;c=$9;d=$10;next}
          $7==1{px=x0+($2*100-a)/(b-a)*(x1-x0); py=H-(y0+($3-c)/(d-c)*(y1-y0))
                for(i=-6;i<=6;i+=2) for(j=-6;j<=6;j+=2) printf "%d %d ", px+i, py+j}' "$L" "$1_states.tsv")
    [ -n "$pts" ] || return 1
    # shellcheck disable=SC2086
    "$PYTHON" "$TESTS/png_pixel.py" "$1.png" $pts | awk '($1-255)^2+($2-127)^2+($3-14)^2 < 40^2 {n++} END{exit !(n >= 3)}'
}
check "fig09 (one run): the peak marker is visible at the peak (legend above the panel)" peak_visible sb9
check "fig09 of the fixture run: the peak marker is visible" peak_visible figs/fig09

# ---- issue 18, item 13: the colour bars of Figs. 8 and 11 are opaque, in
# the colours of the map (rendered-pixel check at 45 % of the bar, palettes
# as in fig08.gp / fig11.gp; at 25 % opacity they were washed out).
cbar_colour() { # cbar_colour BASE R G B: the bar's pixel at 45 % of its height is R G B within 8
    local L=$1_layout.tsv xy
    [ -s "$L" ] || return 1
    xy=$(awk -F'\t' 'NR==2{printf "%d %d", $3+1.07*($4-$3), $2-($5+0.45*($6-$5))}' "$L")
    "$PYTHON" "$TESTS/png_pixel.py" "$1.png" $xy | awk -v r=$2 -v g=$3 -v b=$4 \
        '{d=($1-r)^2; if(($2-g)^2>d)d=($2-g)^2; if(($3-b)^2>d)d=($3-b)^2; exit !(d <= 64)}'
}
# fig08: 0 #fde725, 0.5 #21918c -> 0.45: 253+0.9*(33-253), ...; fig11: 0.3 #fdd49e, 0.7 #fc8d59 -> t = 0.375
check "fig08: colour bar at 45 % is the palette's (55, 154, 130), opaque" cbar_colour figs/fig08 55 154 130
check "fig11: colour bar at 45 % is the palette's (253, 185, 132), opaque" cbar_colour figs/fig11 253 185 132

# ---- issue 18, item 15: Fig. 11's title says when the band fails the F6
# test of REPORT.md (band angle to the load in 15-75 deg); Fig. 15 says
# what it plots (the signed change k/k0 - 1), the seeds and pre-peak.
check "figures.sh's F6 range is report.py's (15-75; report.py adds the band's kinematics)" sh -c \
    "grep -q '^F6_LO=15 F6_HI=75' '$FIG' && grep -q '^F6_LO, F6_HI = 15, 75' '$ROOT/pipelines/report.py'"
bash "$FIG" fig11 fb_same r1
for a in 76.39 45; do
    rm -rf b$a; cp -r r1 b$a
    awk -F'\t' -v OFS='\t' -v a=$a '$1=="band_angle"{$2=a} $1=="band_cracks"{$2=6} {print}' r1/summary.tsv > b$a/summary.tsv
    mkdir -p fb$a; FIG_VECTOR=svg bash "$FIG" fig11 fb$a/fig11 b$a 2> fb$a.err
done
check "figures.sh fig11 alone: the figure of figures.sh all" cmp figs/fig11.png fb_same.png
check "band at 76.4 deg: fig11_band.tsv says not inclined" awk -F'\t' '$1=="inclined"{ok=($2=="no")} END{exit !ok}' fb76.39/fig11_band.tsv
check "band at 76.4 deg: the rendered title says no inclined band, at 76.4 deg, 6 cracks, the F6 range" sh -c \
    "grep -q 'no inclined shear band' fb76.39/fig11.svg && grep -q '(6 post-peak cracks) lies at 76.4' fb76.39/fig11.svg && grep -q '15-75' fb76.39/fig11.svg"
check "band at 45 deg: inclined, the title names the band" sh -c \
    "awk -F'\t' '\$1==\"inclined\"{ok=(\$2==\"yes\")} END{exit !ok}' fb45/fig11_band.tsv && grep -q 'shear band at 45.0' fb45/fig11.svg && ! grep -q 'no inclined' fb45/fig11.svg"
FIG_VECTOR=svg bash "$FIG" fig15 s15 "axial=r1,r2,r3" "lateral=r2"
check "fig15: the rendered key names the seeds per case (3 seeds, 1 seed)" sh -c "grep -q 'axial (3 seeds)' s15.svg && grep -q 'lateral (1 seed)' s15.svg"
check "fig15: the rendered labels say pre-peak and a signed change (< 0: reduction), not a reduction axis" sh -c \
    "grep -q 'pre-peak' s15.svg && grep -q 'permeability change' s15.svg && grep -q '0: reduction' s15.svg && ! grep -q 'permeability reduction' s15.svg"

# ---- issue 18, item 5: Ctrl-C (SIGINT to the process group, as a
# terminal sends it) or SIGTERM in the middle of `figures.sh all` leaves
# no truncated or empty figure, no temporary and no gnuplot behind.
complete_figures() { # every figure in DIR is whole: PNG to its IEND, PDF to %%EOF, SVG to </svg>
    local f
    local png=("$1"/*.png)
    [ ! -e "${png[0]}" ] || "$PYTHON" "$TESTS/png_pixel.py" --whole "${png[@]}" || return 1
    for f in "$1"/*.pdf; do [ -e "$f" ] || continue; head -c 5 "$f" | grep -q '%PDF-' && tail -c 8 "$f" | grep -q '%%EOF' || return 1; done
    for f in "$1"/*.svg; do [ -e "$f" ] || continue; tail -c 10 "$f" | grep -q '</svg>' || return 1; done
}
no_gnuplot_in() { ! pgrep -f "gnuplot .*$1/" > /dev/null; }
set -m   # each background job in a process group of its own, SIGINT not ignored
for how in INT:fig08 INT:fig09 TERM:fig10; do
    sig=${how%:*} at=${how#*:} o=$PWD/int-$sig-$at
    rm -rf "$o"; mkdir -p "$o"
    bash "$FIG" all r1 "$o" 2> "$o.err" &
    pid=$!
    # mid-way: once Fig. 8, 9 or 10 is written (the figures up to 12 follow)
    for i in $(seq 1000); do [ -e "$o/$at.png" ] && break; sleep 0.01; done
    if [ "$sig" = INT ]; then kill -INT -- -"$pid"; else kill -TERM "$pid"; fi
    wait "$pid"; rc=$?
    # the killed gnuplots and their temporaries go after figures.sh itself
    for i in $(seq 250); do no_gnuplot_in "$o" && [ -z "$(ls -A "$o" | grep '\.tmp' || true)" ] && break; sleep 0.02; done
    check "SIG$sig after $at: figures.sh dies of the signal (exit $((128 + $(kill -l $sig))))" test "$rc" -eq $((128 + $(kill -l $sig)))
    check "SIG$sig after $at: every figure left is complete" complete_figures "$o"
    check "SIG$sig after $at: no temporary left" test -z "$(ls -A "$o" | grep '\.tmp' || true)"
    check "SIG$sig after $at: no gnuplot left running" no_gnuplot_in "$o"
done 2> /dev/null
set +m
bash "$FIG" all r1 "$o" 2> /dev/null
check "after the interruption, figures.sh all completes the folder" sh -c "ls '$o'/fig1[0-2].png > /dev/null && for f in 07 08 09 10 11 12; do test -s '$o'/fig\$f.png || exit 1; done"
check "after the interruption: every figure complete" complete_figures "$o"
# the keys of the stress-path and size-effect figures sit below the axes, where they hide no
# curve or point (issue 28 item 17: inside, the whole weak curve of hydrostatic/k-stress and
# points of ratio.png and size-effect.png were under them)
for g in paths_k ratio size-effect; do
    check "$g.gp: every key below the axes" sh -c \
        "grep -q '^set key below' '$ROOT/pipelines/figures/$g.gp' && ! grep -E '^set key (top|bottom|center|left|right|inside)' '$ROOT/pipelines/figures/$g.gp'"
done

# ---- issue 35 item 6: figures that show the test ----
# (a) Fig. 11's title follows crack-stats' band_class: a split, a partial
# band, an undetermined one or a strip that is not significant is not
# called a shear band, whatever its angle
for c in split partial undetermined none band; do
    rm -rf bc$c; cp -r r1 bc$c
    awk -F'\t' -v OFS='\t' -v c=$c '$1=="band_angle"{$2=29.2} $1=="band_class"{$2=c} {print}' r1/summary.tsv > bc$c/summary.tsv
    FIG_VECTOR=svg bash "$FIG" fig11 bc$c/fig11 bc$c 2> bc$c.err
done
check "band_class split at 29.2 deg: class split, not inclined, the title says an axial split and no shear band" sh -c \
    "awk -F'\t' '\$1==\"class\"{c=\$2} \$1==\"inclined\"{i=\$2} END{exit !(c==\"split\" && i==\"no\")}' bcsplit/fig11_band.tsv &&
     grep -q 'is an axial split' bcsplit/fig11.svg && grep -q 'no shear band' bcsplit/fig11.svg && ! grep -q 'shear band at' bcsplit/fig11.svg"
check "band_class partial: 'is a partial band', not inclined" sh -c \
    "grep -q 'is a partial band' bcpartial/fig11.svg && awk -F'\t' '\$1==\"inclined\"{exit !(\$2==\"no\")}' bcpartial/fig11_band.tsv"
check "band_class undetermined: 'band or split?', no frames to tell" sh -c \
    "grep -q 'band or split?' bcundetermined/fig11.svg && grep -q 'no frames with displacements' bcundetermined/fig11.svg"
check "band_class none with an angle: not significant, no band (inclined none)" sh -c \
    "grep -q 'significant (band class none)' bcnone/fig11.svg && awk -F'\t' '\$1==\"inclined\"{exit !(\$2==\"none\")}' bcnone/fig11_band.tsv"
check "band_class band at 29.2 deg: the shear band at 29.2 deg" sh -c \
    "grep -q 'shear band at 29.2' bcband/fig11.svg && awk -F'\t' '\$1==\"inclined\"{exit !(\$2==\"yes\")}' bcband/fig11_band.tsv"

# (b) Fig. 10 of a run on the updated geometry (load-step.stats has
# geometry_updates) draws the grains at packed + displacement, the cracks
# moved with their bond's grains; a frozen run's at the packed positions
rm -rf up; cp -r r1 up; printf 'events\t300\ngeometry_updates\t12\n' > up/load-step.stats
FIG_VECTOR=svg bash "$FIG" all up figup 2> figup.err
check "updated run: figures.sh all exit 0, no messages" test $? -eq 0 -a ! -s figup.err
gpk=$(awk -F'\t' '$1=="peak"{print $7}' r1/specimen_index.tsv); cpk=$(awk -F'\t' '$1=="peak"{print $8}' r1/specimen_index.tsv)
check "updated run: fig10 panel (b) (peak) grains at x + ux, y + uy of crack-stats' $gpk (1e-8 mm), radius kept" \
    awk -F'\t' 'FNR==1{next} FILENAME==ARGV[1]{x[$1]=$2+$5; y[$1]=$3+$6; r[$1]=$4; n++; next}
        { m++; d=($2-x[$1])^2+($3-y[$1])^2; if (d > 1e-16 || $4 != r[$1]) bad=1 } END{exit bad || m != n || n < 10}' r1/$gpk figup/fig10_2_grains.tsv
check "updated run: the grains moved (the largest displacement at the peak > 0.01 mm)" \
    awk -F'\t' 'NR>1{d=$5*$5+$6*$6; if (d>m) m=d} END{exit !(m > 1e-4)}' r1/$gpk
check "updated run: each crack moved by the mean displacement of its bond's grains (or its fractured grain's)" \
    awk -F'\t' 'FNR==1{f++; next} f==1{ux[$1]=$5; uy[$1]=$6; next} f==2{a[$1]=$2; b[$1]=$3; next}
        f==3{x0[FNR]=$9; y0[FNR]=$10; e[FNR]=$4; mo[FNR]=$2; next}
        { k=FNR; if (mo[k]==3) {dx=ux[e[k]]; dy=uy[e[k]]} else if (b[e[k]]>=0) {dx=(ux[a[e[k]]]+ux[b[e[k]]])/2; dy=(uy[a[e[k]]]+uy[b[e[k]]])/2} else {dx=ux[a[e[k]]]; dy=uy[a[e[k]]]}
          n++; if (($9-x0[k]-dx)^2+($10-y0[k]-dy)^2 > 1e-16) bad=1 } END{exit bad || n < 10}' \
        r1/$gpk r1/bonds.tsv r1/$cpk figup/fig10_2_cracks.tsv
check "updated run: fig10 says the grains are at their deformed positions" grep -q 'grains at their deformed positions' figup/fig10.svg
FIG_VECTOR=svg bash "$FIG" all r1 figpk 2> /dev/null
check "frozen run (no geometry_updates): no deformed tables, fig10 says packed positions" sh -c \
    "! ls figpk/fig10_*_grains.tsv > /dev/null 2>&1 && grep -q 'grains at their packed positions' figpk/fig10.svg"

# (c) the volumetric strain beside the stress-strain curve: a made-up run
# compacting to 0.3 % at 0.2 % axial strain, then dilating to 0.1 %
mkdir -p vs
printf 'event\tload_factor\tload_rel\taxial_stress\tlateral_stress\taxial_strain\tlateral_strain\tvolumetric_strain\n0\t0\t0\t0\t0\t0\t0\t0\n1\t5\t0.5\t5\t3\t0.001\t0.0005\t0.0015\n2\t10\t1\t10\t3\t0.002\t0.001\t0.003\n3\t8\t0.8\t8\t3\t0.003\t-0.001\t0.002\n4\t6\t0.6\t6\t3\t0.004\t-0.003\t0.001\n' > vs/curve.tsv
FIG_VECTOR=svg bash "$FIG" stress-strain vsf "dilatant run" run=vs 2> vs.err
check "stress-strain with a volumetric strain: exit 0, the panel (b) drawn" sh -c \
    "test $? -eq 0 && grep -q 'volumetric strain' vsf.svg && grep -q 'a fall is dilatancy' vsf.svg"
check "dilatancy table: largest 0.003 at 0.002 axial strain, last 0.001, dilatancy 0.002" \
    test "$(awk -F'\t' 'NR==2{print $1, $2, $3, $4, $6}' vsf_dilatancy.tsv)" = "run 0.003 0.002 0.001 0.002"
cut -f1-6 vs/curve.tsv > nov.tsv
FIG_VECTOR=svg bash "$FIG" stress-strain novf "no volumetric column" run=nov 2> /dev/null
check "a table without volumetric_strain: one panel, no dilatancy table" sh -c \
    "test -s novf.svg && ! test -e novf_dilatancy.tsv && ! grep -q 'a fall is dilatancy' novf.svg"

# (d) Fig. 9 of a test at constant confinement (the laboratory's): the axial
# stress with the confinement named; no saw-tooth legend when the run never
# snapped back (displacement control); the paper's load / peak otherwise
awk -F'\t' -v OFS='\t' 'NR==1{print $0, "kyy_rel", "kxx_rel", "mode"; next} {print $0, 1, 1, (NR > 2 ? "shear" : "none")}' vs/curve.tsv > vs/c.tsv && mv vs/c.tsv vs/curve.tsv
FIG_VECTOR=svg bash "$FIG" fig09 vs9 vs 2> vs9.err
check "fig09 at constant confinement: panel table confinement 3, ordinate axial_stress, no saw-tooth" \
    test "$(awk -F'\t' 'NR>1{printf "%s=%s ", $1, $2}' vs9_panel.tsv)" = "confinement=3 ordinate=axial_stress sawtooth=no "
check "fig09 at constant confinement: the rendered axis names σ_3 = 3 held, no 'saw-tooth (event order)' legend" sh -c \
    "grep -q 'confinement' vs9.svg && grep -q '= 3 held' vs9.svg && ! grep -q 'saw-tooth' vs9.svg && ! grep -q 'axial load / peak load' vs9.svg"
check "fig09 states carry the axial stress (peak 10 at event 2)" \
    awk -F'\t' '$7==1{ok=($1==2 && $8==10)} END{exit !ok}' vs9_states.tsv
# a stress drop at a fixed strain (an instability under displacement control) is no snap-back
mkdir -p vd; cp vs/curve.tsv vd/; printf '5\t5\t0.5\t5\t3\t0.004\t-0.003\t0.001\t1\t1\tshear\n' >> vd/curve.tsv
FIG_VECTOR=svg bash "$FIG" fig09 vd9 vd 2> /dev/null
check "fig09, a stress drop at a fixed strain: no saw-tooth, the run drawn event by event" sh -c \
    "awk -F'\t' '\$1==\"sawtooth\"{exit !(\$2==\"no\")}' vd9_panel.tsv && grep -q 'the run, event by event' vd9.svg && ! grep -q 'saw-tooth' vd9.svg"
FIG_VECTOR=svg bash "$FIG" fig09 sb9s sb 2> /dev/null
check "fig09 of a run with snap-backs and no lateral stress: load / peak, the saw-tooth legend" sh -c \
    "awk -F'\t' '\$1==\"sawtooth\"{s=\$2} \$1==\"ordinate\"{o=\$2} END{exit !(s==\"yes\" && o==\"load_rel\")}' sb9s_panel.tsv &&
     grep -q 'saw-tooth (event order)' sb9s.svg && grep -q 'axial load / peak load' sb9s.svg"
