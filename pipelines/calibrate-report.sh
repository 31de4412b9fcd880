#!/bin/bash
# SPDX-License-Identifier: GPL-2.0-or-later
# REPORT.md of a calibration (make calibrate; pipelines/calibrate.sh): the
# rock file's targets with the measured value, its uncertainty, the achieved
# ensemble mean, its seed sd, z and the flag (range, not identified) of
# achieved.tsv; the parameters of material.txt; the identified and the
# unidentified ones; the range warnings; the figures.  Everything is read
# from the run's tables: the report states no number of its own.
# usage: calibrate-report.sh ROCKFILE OUTDIR SEEDS GRAINS [MATERIAL] > REPORT.md
set -euo pipefail
export LC_ALL=C
ROCK=$1 OUT=$2 SEEDS=$3 GRAINS=$4 MAT=${5:-$2/material.txt}
S=$OUT/summary.tsv A=$OUT/achieved.tsv
sv() { awk -F'\t' -v k="$1" '$1==k{print $2; exit}' "$S"; }
name=$(sv rock)
echo "# Calibration of $name"
echo
used=$(sv seeds_used); [ -n "$used" ] || used=$(sv seeds)
left=""
[ -n "$(sv seeds_left_out)" ] && left=" ($(sv seeds_left_out) left out, the results over the other $(sv seeds_used): $(awk -F'\t' '$1=="left_out"{printf "%s%s", n++ ? "; " : "", $2}' "$S"))"
echo "Rock file \`$ROCK\`; $(sv seeds) specimens (seeds $SEEDS)$left of $GRAINS grains; model $(sv model)$( [ -n "$(sv confined_path)" ] && echo ", confined tests on the $(sv confined_path) path"); $(sv evaluations) evaluations of the search, $(sv specimen_runs) specimen runs, $(printf '%.1f' "$(sv seconds)") s."
echo "Misfit $(printf '%.4g' "$(sv misfit)") over $(sv targets) targets (sum of z^2)."
echo
echo "## Targets: measured against achieved"
echo
echo "z = (achieved - measured) / uncertainty; the achieved value is the mean over the seeds, the seed sd their sample standard deviation. |z| <= 2 is a match within the rock file's uncertainty."
echo
echo "| property | unit | measured | uncertainty | achieved | seed sd | z | flag | source |"
echo "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"
awk -F'\t' 'NR>1 && $4!="nan" {
    z=$8+0; m=(z<=2 && z>=-2) ? "" : " (beyond 2)"
    printf "| %s | %s | %.4g | %.4g | %.4g | %.4g | %.3g%s | %s | %s |\n", $1, $2, $4, $5, $6, $7, $8, m, $13, $9 }' "$A"
echo
# what the model cannot reproduce, in a sentence: every target beyond 2
# uncertainties, with the direction; the friction angle with its envelope
notrep=$(awk -F'\t' 'NR>1 && $4!="nan" && ($8+0 > 2 || $8+0 < -2) {
    printf "%s%s (achieved %.4g %s against %.4g +- %.4g, z = %.3g: too %s)", n++ ? "; " : "", $1, $6, $2, $4, $5, $8, ($8+0 > 0) ? "high" : "low" }' "$A")
if [ -n "$notrep" ]; then
    why=""
    if echo "$notrep" | grep -q '^friction_angle \|; friction_angle ' && [ -n "$(sv q_of_mean_peaks)" ]; then
        why=" The friction angle is out of reach: the seeds' mean confined peak rises only $(printf '%.3g' "$(sv q_of_mean_peaks)") times the confining stress (the envelope's angle $(printf '%.3g' "$(sv friction_angle_of_mean_peaks_deg)") deg); seeds with an angle: $(sv friction_angle_seeds) of $used (negative: $(sv friction_angle_seeds_negative)), without: $(sv friction_angle_seeds_none) (Confined tests, below)."
    fi
    echo "What the model cannot reproduce here (|z| > 2): $notrep.$why"
else
    echo "Every target is reproduced within 2 uncertainties (|z| <= 2)."
fi
echo
echo "## Properties without a target"
echo
echo "| property | unit | predicted | seed sd | flag |"
echo "| --- | --- | --- | --- | --- |"
awk -F'\t' 'NR>1 && $4=="nan" {
    if ($6=="nan") printf "| %s | %s | (no number) | | %s |\n", $1, $2, $13
    else printf "| %s | %s | %.4g | %.4g | %s |\n", $1, $2, $6, $7, $13 }' "$A"
echo
echo "A property \"not identified\" depends on a parameter no target fixes; the table names the parameter and the target that would fix it, and gives no number for it, except the modulus (e50): it is the value the held stiffness scale gives, flagged, so that a rock without a modulus target still shows the modulus of its material. A range is that of the rock file's \`range\` line, else the sandstone range of Fjaer et al. (2008), Table A.1."
if [ -s "$OUT/warnings.txt" ]; then
    echo
    echo "Warnings of the run:"
    echo
    sed 's/^/    /' "$OUT/warnings.txt"
fi
if [ -n "$(sv q_of_mean_peaks)" ]; then
    echo
    echo "## Confined tests"
    echo
    echo "Envelope of the seeds' mean peaks: sigma1 = $(printf '%.4g' "$(sv c0_of_mean_peaks_MPa)") MPa + $(printf '%.4g' "$(sv q_of_mean_peaks)") sigma3 ($(sv confined_path) path; per seed in confined.tsv). Its angle: $(printf '%.3g' "$(sv friction_angle_of_mean_peaks_deg)") deg. A seed has a friction angle asin((q-1)/(q+1)) where its q > 0 (docs/MODEL-units.md): $(sv friction_angle_seeds) of the $used seeds, $(sv friction_angle_seeds_negative) of them negative (q < 1: the strength falls with confinement); the achieved friction angle of the targets table is their mean, which leaves out the $(sv friction_angle_seeds_none) seeds with q <= 0 (no angle at all): it is an upper estimate, the envelope's angle the ensemble's."
fi
echo
echo "## Parameters"
echo
echo "| parameter | value |"
echo "| --- | --- |"
grep -v '^#' "$MAT" | awk 'NF==2 && $1!="demrock-material" {printf "| %s | %s |\n", $1, $2}'
echo
echo "Identified by the targets: $(sv identified)."
echo
echo "Not identified (held at the rock file's or Table 2's values): $(sv unidentifiable)."
missing=$(awk -F'\t' '$1=="missing"{print "- " $2}' "$S")
if [ -n "$missing" ]; then
    echo
    echo "Values the sources lack (the rock file's \`missing\` lines):"
    echo
    echo "$missing"
fi
echo
echo "## Figures"
echo
echo "- [calibration.png](calibration.png): stress-strain curves of every seed over the measured UCS and tensile strength (strain in %), and z of every target (red, with its value, beyond 2)."
[ -e "$OUT/envelope.png" ] && echo "- [envelope.png](envelope.png): the confined peaks and their envelope over the measured friction line."
echo "- [k-pressure.png](k-pressure.png): the predicted k against hydrostatic pressure$( [ -s "$OUT/k-ratio-targets.tsv" ] && echo ", over the measured k/k0 points")."
exit 0
