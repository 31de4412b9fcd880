#!/bin/bash
# SPDX-License-Identifier: GPL-2.0-or-later
# make calibrate ROCK=name: calibrate the micro-parameters to a rock file
# (fixtures/rocks/ROCK.rock), then draw the calibrated curves against the
# targets.  Usage: calibrate.sh BIN ROCKFILE OUTDIR SEEDS GRAINS [MODEL]
#   MODEL (make calibrate MODEL=flat-joint): calibrate --model MODEL, the
#     material model of every specimen (empty: the rock file's model line)
#   CAL_OPTS (environment; make calibrate CAL_OPTS=...): further calibrate
#     options, split at blanks (--max-evals 5 --joint-elements 8)
#   OUTDIR/material.txt  the material file (assemble --material reads it)
#   OUTDIR/summary.tsv   calibrate's key<TAB>value summary
#   OUTDIR/achieved.tsv, seeds.tsv, curves.tsv, search.tsv, k-pressure.tsv  its tables
#   OUTDIR/k-pressure.png  the predicted k (k/k0 and mD) against hydrostatic
#     pressure of the calibrated material, with a k_hydrostatic@P target
#   OUTDIR/calibration-targets.tsv  the rows of achieved.tsv with a target (the z panel)
#   OUTDIR/calibration.png (+ .pdf)  stress-strain curves (MPa) of every seed
#     with the UCS and tensile targets and their uncertainty, and the achieved
#     against the target of every property (z = (achieved - target) / uncertainty)
#   OUTDIR/envelope.png  the confined peaks (sigma3, sigma1) of every seed, the
#     envelope of their means and the measured friction line sigma1 = UCS + q sigma3
#     (q = (1 + sin phi)/(1 - sin phi) of the friction_angle target); only
#     when the rock file has a friction_angle or cohesion target
#   OUTDIR/REPORT.md  the report (calibrate-report.sh): measured, achieved,
#     seed sd, z and flag per target, the parameters, the unidentified ones
# Files are written under temporary names and renamed when complete.
set -euo pipefail
BIN=$1 ROCK=$2 OUT=$3 SEEDS=$4 GRAINS=$5 MODEL=${6:-}
GNUPLOT=${GNUPLOT:-gnuplot}
mkdir -p "$OUT"
model=() mtitle="" opts=()
[ -n "$MODEL" ] && model=(--model "$MODEL") mtitle=", model $MODEL"
read -r -a opts <<< "${CAL_OPTS:-}"
"$BIN/calibrate" --seeds "$SEEDS" --grains "$GRAINS" --out "$OUT" "${model[@]}" "${opts[@]}" \
    --material "$OUT/material.txt.part" "$ROCK" > "$OUT/summary.tsv.part" 2> "$OUT/warnings.txt" ||
    { cat "$OUT/warnings.txt" >&2; rm -f "$OUT/summary.tsv.part" "$OUT/material.txt.part"; exit 1; }
cat "$OUT/warnings.txt" >&2  # the range flags (calibrate: ROCK:LINE: ... outside the range)
mv -f "$OUT/summary.tsv.part" "$OUT/summary.tsv"
# the targets as gnuplot variables (NaN when the rock file has none)
tv() { awk -F"\t" -v p="$1" -v c="$2" '$1==p{v=$c; if(v=="nan") v="NaN"; print v; f=1} END{if(!f) print "NaN"}' "$OUT/achieved.tsv"; }
ucs=$(tv ucs 4) ucs_sd=$(tv ucs 5) ten=$(tv tensile 4) ten_sd=$(tv tensile 5)
# the properties with a target (the z panel; calibration-targets.tsv beside the figure)
awk -F'\t' 'NR > 1 && $4 != "nan"' "$OUT/achieved.tsv" > "$OUT/calibration-targets.tsv"
# a target line and its key entry only for the targets the rock file has
targets=""
[ "$ucs" != NaN ] && targets+=", ucs with lines lw 2 lc rgb '#1f77b4' title 'UCS target'"
[ "$ten" != NaN ] && targets+=", -ten with lines lw 2 lc rgb '#d62728' title 'tensile target'"

# the curves in MPa only when a target fixes the strength scale; else in
# model units, so the figure prints no impossible stress
scol=7 ylab='axial stress (MPa)'
if awk -F'\t' '$1=="ucs" && $13 ~ /^not identified/ {f=1} END{exit !f}' "$OUT/achieved.tsv"; then
    scol=4 ylab='axial stress (model units: the strength scale is not identified)'
fi
# the strain in per cent (a tick reads 0.2 %, not 0.002 or 2e-03)
xlab='axial strain (%)'
if awk -F'\t' '$1=="e50" && $13 ~ /^not identified/ {f=1} END{exit !f}' "$OUT/achieved.tsv"; then
    xlab='axial strain (%; of the held Table-2 stiffness: the stiffness scale is not identified)'
fi
tmp="$OUT/calibration.tmp.png"; tmpv="$OUT/calibration.tmp.pdf"
for term in "pngcairo size 1200,500" "pdfcairo size 12in,5in"; do
    t=$tmp; [[ $term == pdf* ]] && t=$tmpv
    cat > "$OUT/calibration.gp" <<GP
set terminal $term; set output '$t'
set multiplot layout 1,2 title 'calibrate: $(basename "$ROCK" .rock)$mtitle, seeds $SEEDS, $GRAINS grains' noenhanced
set tmargin 4  # the panel titles below the figure's, not under it
set datafile separator '\t'; set key top left
set xlabel '$xlab'; set ylabel '$ylab'
set title 'compression (+) and tension (-), every seed'
ucs=$ucs; ucs_sd=$ucs_sd; ten=$ten; ten_sd=$ten_sd
set style fill transparent solid 0.2 noborder
set format x '%g'
plot '$OUT/curves.tsv' using (strcol(2) eq 'unconfined' ? 100*\$5 : NaN):$scol every ::1 with points pt 7 ps 0.3 lc rgb '#1f77b4' title 'unconfined: events', \
     '' using (strcol(2) eq 'tension' ? 100*\$5 : NaN):(-\$$scol) every ::1 with points pt 7 ps 0.3 lc rgb '#d62728' title 'tension: events'$targets
set format x '% h'
set title 'achieved against target, in uncertainties'
set xlabel ''; set ylabel 'z = (achieved - target) / uncertainty'
set style data histogram; set boxwidth 0.5; set style fill solid 0.6
set xtics rotate by 0; set yrange [*<-2.5:2.5<*]; set key top right  # at least z in -2.5..2.5
set xtics noenhanced
# a z beyond +-2 (no match within the rock file's uncertainty) in red, with
# its value on the bar; the band |z| <= 2 dashed
zbad(z) = abs(z) > 2
plot '$OUT/calibration-targets.tsv' using 0:(zbad(\$8) ? NaN : \$8):xtic(1) with boxes lc rgb '#2ca02c' title '|z| <= 2', \
     '' using 0:(zbad(\$8) ? \$8 : NaN) with boxes lc rgb '#d62728' title 'beyond 2', \
     '' using 0:(zbad(\$8) ? \$8 / 2 : NaN):(sprintf('z = %.1f', \$8)) with labels tc rgb 'black' notitle, \
     0 with lines lc rgb 'black' notitle, 2 with lines dt 2 lc rgb '#888888' notitle, -2 with lines dt 2 lc rgb '#888888' notitle
unset multiplot
GP
    "$GNUPLOT" "$OUT/calibration.gp" 2>"$OUT/gnuplot.log" || { cat "$OUT/gnuplot.log" >&2; rm -f "$tmp" "$tmpv"; exit 1; }
done
[ -s "$tmp" ] && [ -s "$tmpv" ] || { echo "calibrate.sh: gnuplot wrote no figure" >&2; exit 1; }
# the predicted k against hydrostatic pressure (k-pressure.tsv), with the
# rock's k_hydrostatic@P target when it has one (for the paper's Figs. 1-3)
kp=$(awk -F"\t" '$1=="k_hydrostatic"{print $4; exit}' "$OUT/achieved.tsv")
kpsd=$(awk -F"\t" '$1=="k_hydrostatic"{print $5; exit}' "$OUT/achieved.tsv")
pat=$(awk '$1=="target" && $2 ~ /^k_hydrostatic@/ {sub(/^k_hydrostatic@/, "", $2); print $2; exit}' "$ROCK")
ktarget=""  # the target and its key entry only when the rock file has one
[ -n "$kp" ] && [ "$kp" != nan ] && [ -n "$pat" ] &&
    ktarget=", '+' using ($pat):($kp):(lo($kp, $kpsd)):($kp+$kpsd) every ::0::0 with yerrorbars pt 5 ps 1.5 lc rgb '#d62728' title 'k_hydrostatic target' noenhanced"

ktmp="$OUT/k-pressure.tmp.png"
kxlab='hydrostatic pressure (MPa)'
[ "$scol" = 4 ] && kxlab='hydrostatic pressure (MPa of the held Table-2 scales: not identified)'
cat > "$OUT/k-pressure.gp" <<GP
set terminal pngcairo size 1200,500; set output '$ktmp'
set multiplot layout 1,2 title 'calibrate: $(basename "$ROCK" .rock), predicted k against hydrostatic pressure (geometric mean of seeds $SEEDS, $GRAINS grains)'
set tmargin 4
set datafile separator '\t'; set key top right
set xlabel '$kxlab'; set ylabel 'k_{yy} / k_0'
set title 'relative permeability'
plot '$OUT/k-pressure.tsv' every ::1 using 2:5 with linespoints pt 7 lc rgb '#1f77b4' title 'predicted'
# k on a log axis, the spread k +- sd drawn down to k^2 / (k + sd) where k - sd
# would be <= 0 (the same factor as the upper bar: no bar below zero, none clipped)
set ylabel 'k_{yy} (mD)'; set title 'permeability (seed spread)'; set logscale y
lo(k, s) = k - s > 0 ? k - s : k * k / (k + s)
plot '$OUT/k-pressure.tsv' every ::1 using 2:3:(lo(\$3, \$4)):(\$3+\$4) with yerrorlines pt 7 lc rgb '#1f77b4' title 'predicted'$ktarget
unset multiplot
GP
"$GNUPLOT" "$OUT/k-pressure.gp" 2>"$OUT/gnuplot.log" || { cat "$OUT/gnuplot.log" >&2; rm -f "$ktmp" "$tmp" "$tmpv"; exit 1; }
[ -s "$ktmp" ] || { echo "calibrate.sh: gnuplot wrote no k-pressure figure" >&2; exit 1; }
# the k_ratio_hydrostatic targets over the predicted k/k0 (left panel)
awk -F'\t' '$1 ~ /^k_ratio_hydrostatic@/ {p=$1; sub(/^k_ratio_hydrostatic@/, "", p); print p "\t" $4 "\t" $5 "\t" $6 "\t" $7}' \
    "$OUT/achieved.tsv" > "$OUT/k-ratio-targets.tsv"
if [ -s "$OUT/k-ratio-targets.tsv" ]; then
    sed -i "s|^plot '$OUT/k-pressure.tsv' every ::1 using 2:5 with linespoints pt 7 lc rgb '#1f77b4' title 'predicted'\$|&, '$OUT/k-ratio-targets.tsv' using 1:2:3 with yerrorbars pt 5 ps 1.5 lc rgb '#d62728' title 'measured k/k0 (target)', '' using 1:4:5 with yerrorbars pt 7 ps 1.2 lc rgb '#2ca02c' title 'achieved at the target pressure'|" "$OUT/k-pressure.gp"
    "$GNUPLOT" "$OUT/k-pressure.gp" 2>"$OUT/gnuplot.log" || { cat "$OUT/gnuplot.log" >&2; rm -f "$ktmp" "$tmp" "$tmpv"; exit 1; }
fi
mv -f "$ktmp" "$OUT/k-pressure.png"
# the envelope: confined peaks of every seed, the fit of the means, the measured line
if [ "$(awk -F'\t' '$1=="friction_angle" || $1=="cohesion"' "$OUT/achieved.tsv" | wc -l)" -gt 0 ] &&
   [ "$(wc -l < "$OUT/confined.tsv")" -gt 1 ]; then
    q=$(awk -F'\t' '$1=="q_of_mean_peaks"{print $2}' "$OUT/summary.tsv")
    c0=$(awk -F'\t' '$1=="c0_of_mean_peaks_MPa"{print $2}' "$OUT/summary.tsv")
    phi=$(tv friction_angle 4); phisd=$(tv friction_angle 5)
    meas=""
    [ "$phi" != NaN ] && [ "$ucs" != NaN ] &&
        meas=", qm(phi)*x + ucs with lines lw 2 lc rgb '#d62728' title sprintf('measured: UCS %g MPa, phi %g deg', ucs, phi), qm(phi-phisd)*x + ucs with lines dt 2 lc rgb '#d62728' title sprintf('phi %g +- %g deg', phi, phisd), qm(phi+phisd)*x + ucs with lines dt 2 lc rgb '#d62728' notitle"
    etmp="$OUT/envelope.tmp.png"
    cat > "$OUT/envelope.gp" <<GP
set terminal pngcairo size 800,600; set output '$etmp'
set datafile separator '\t'; set key top left
set title 'calibrate: $(basename "$ROCK" .rock), confined peaks (seeds $SEEDS, $GRAINS grains)' noenhanced
set xlabel 'sigma_3 at the peak (MPa)'; set ylabel 'sigma_1 at the peak (MPa)'
ucs=$ucs; phi=$phi; phisd=$phisd
qm(p) = (1 + sin(p*pi/180)) / (1 - sin(p*pi/180))
set xrange [0:*]; set yrange [0:*]
plot '$OUT/confined.tsv' every ::1 using 7:8 with points pt 7 lc rgb '#1f77b4' title 'peaks of every seed', \
     $q*x + $c0 with lines lw 2 lc rgb '#1f77b4' title sprintf('envelope of the means: q = %.3g, phi = %.3g deg', $q, $q > 0 ? asin(($q-1)/($q+1))*180/pi : -90)$meas
GP
    "$GNUPLOT" "$OUT/envelope.gp" 2>"$OUT/gnuplot.log" || { cat "$OUT/gnuplot.log" >&2; rm -f "$etmp" "$tmp" "$tmpv"; exit 1; }
    [ -s "$etmp" ] || { echo "calibrate.sh: gnuplot wrote no envelope figure" >&2; exit 1; }
    mv -f "$etmp" "$OUT/envelope.png"
fi
bash "$(dirname "$0")/calibrate-report.sh" "$ROCK" "$OUT" "$SEEDS" "$GRAINS" "$OUT/material.txt.part" \
    > "$OUT/REPORT.md.part"
mv -f "$OUT/REPORT.md.part" "$OUT/REPORT.md"
mv -f "$tmpv" "$OUT/calibration.pdf"
mv -f "$OUT/material.txt.part" "$OUT/material.txt"
mv -f "$tmp" "$OUT/calibration.png"  # last: make's target
