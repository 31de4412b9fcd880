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
check "two runs, k 1 and 0.8: mean 0.9, s.d. sqrt(0.02)" test "$(awk -F'\t' 'NR>1{printf "%s/%.6f ", $5, $6}' mab.tsv)" = "0.9/0.141421 0.9/0.141421 "
check "two runs: crack counts per bin, mean of both" test "$(awk -F'\t' 'NR>1{printf "%s/%s/%s ", $5, $7, $11}' cab.tsv)" = "0/0/0 1/1/2 "
bash "$FIG" mean load_rel 2 1 mpp.tsv cpp.tsv a.tsv
check "PREPEAK=1 stops at the peak (load_rel 1)" test "$(awk -F'\t' 'NR>1{n+=$2} END{print n}' mpp.tsv) $(awk -F'\t' 'NR>1{s+=$11} END{print s}' cpp.tsv)" = "2 1"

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
