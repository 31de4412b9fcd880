#!/bin/bash
# SPDX-License-Identifier: GPL-2.0-or-later
# make size-effect (issue 15, items 5 and 7) on tiny sizes: the table has
# one row per size with finite means, non-negative sds and n = the seeds
# run; the per-seed table, REPORT.md (its recommended size follows the
# table) and the figure exist; a second make runs nothing; top_flow.py
# against an exact lattice, against flow's own k, and on bad input; bad
# SIZES and GRAINS are usage errors.
. "$TESTS/lib.sh"
R=$PWD/results
M=(make -s --no-print-directory -C "$ROOT" BIN="$BIN" BUILD="$BUILD" RESULTS="$R" SEEDS=1-2 SIZES="100 200" SIZES_UNDEFORMED="300 200")
"${M[@]}" size-effect > make.out 2> make.err
check "make size-effect SIZES='100 200' SIZES_UNDEFORMED='300 200' SEEDS=1-2 succeeds" test $? -eq 0
SE=$R/size-effect
T=$SE/size-effect.tsv
check "size-effect.tsv, seeds.tsv, REPORT.md exist" test -s "$T" -a -s "$SE/seeds.tsv" -a -s "$SE/REPORT.md"
check "size-effect.tsv: one row per size, 100, 200, then 300 (undeformed only)" \
    sh -c "test \"\$(awk -F'\t' 'NR>1{printf \"%s \", \$1}' '$T')\" = '100 200 300 '"
check "size-effect.tsv: 2 seeds per size, 100 and 200 grains packed" \
    awk -F'\t' 'NR==1{for(i=1;i<=NF;i++)h[$i]=i; next}
        { if ($h["seeds"] != 2 || $h["grains_actual"] != $h["grains"]) bad=1 } END { exit bad || NR != 4 }' "$T"
# every quantity the runs always give: mean finite, sd finite and >= 0, n = 2
ALWAYS="log10_kyy log10_kxx log10_aniso top1_y top1_x top10_y peak_stress modulus f1_crack f1_nonlinear
        f5_ratio f5_angle f7_red_1 f7_red_06 f7_ratio f8_along f8_across f8_margin seconds"
check "size-effect.tsv: every column of each quantity present" \
    awk -F'\t' -v q="$ALWAYS f2" 'NR==1{for(i=1;i<=NF;i++)h[$i]=1; n=split(q,a," ");
        for(j=1;j<=n;j++) if(!((a[j]"_mean") in h && (a[j]"_sd") in h && (a[j]"_n") in h)) exit 1; exit 0}' "$T"
check "size-effect.tsv: means finite, sds finite and >= 0, n = 2 (19 quantities x 2 sizes)" \
    awk -F'\t' -v q="$ALWAYS" '
    function fin(x) { return x ~ /^-?[0-9.]+([eE][-+]?[0-9]+)?$/ }
    NR==1 { for (i = 1; i <= NF; i++) h[$i] = i; nq = split(q, a, " "); next }
    $1 != 300 { for (j = 1; j <= nq; j++) { m = $h[a[j] "_mean"]; s = $h[a[j] "_sd"]; n = $h[a[j] "_n"]
        if (!fin(m) || !fin(s) || s + 0 < 0 || n != 2) { print a[j], m, s, n > "/dev/stderr"; bad = 1 }; c++ } }
    END { exit bad || c != 38 }' "$T"
check "size-effect.tsv: 300 grains (undeformed only): anisotropy and flow shares of 2 seeds, no loaded quantity" \
    awk -F'\t' 'NR==1{for(i=1;i<=NF;i++)h[$i]=i; next} $1==300 { c++
        if ($h["log10_aniso_n"] != 2 || $h["top1_y_n"] != 2 || !($h["log10_aniso_sd"] >= 0)) bad=1
        if ($h["peak_stress_n"] != 0 || $h["f7_ratio_n"] != 0 || $h["f8_margin_n"] != 0 || $h["seconds_n"] != 0) bad=1 }
        END { exit bad || c != 1 }' "$T"
check "size-effect.tsv: the flow shares lie in (0, 1], top 10 % >= top 1 %" \
    awk -F'\t' 'NR==1{for(i=1;i<=NF;i++)h[$i]=i; next}
        { y=$h["top1_y_mean"]; x=$h["top1_x_mean"]; t=$h["top10_y_mean"]
          if (!(y>0 && y<=1 && x>0 && x<=1 && t>=y && t<=1)) bad=1 } END{exit bad}' "$T"
# the size table's sd of log10 anisotropy is the sample sd of seeds.tsv's values
check "size-effect.tsv: log10 anisotropy mean and sd are those of seeds.tsv (1e-9)" \
    awk -F'\t' 'FNR==1{for(i=1;i<=NF;i++)h[FILENAME,$i]=i; next}
        FILENAME==ARGV[1]{ g=$h[ARGV[1],"grains"]; v=$h[ARGV[1],"log10_aniso"]; n[g]++; s[g]+=v; q[g]+=v*v; next }
        { g=$1; mu=s[g]/n[g]; sd=sqrt((q[g]-n[g]*mu*mu)/(n[g]-1)); c++
          if (n[g]!=2 || (mu-$h[FILENAME,"log10_aniso_mean"])^2 > 1e-18 || (sd-$h[FILENAME,"log10_aniso_sd"])^2 > 1e-18) bad=1 }
        END{exit bad || c != 3}' "$SE/seeds.tsv" "$T"
# the recommended size line follows the table
want=$(awk -F'\t' 'NR==1{for(i=1;i<=NF;i++)h[$i]=i; next}
    $h["log10_aniso_n"]>=2 && $h["log10_aniso_sd"]<0.1 && (best=="" || $1<best) {best=$1}
    END{print best==""?"none":best}' "$T")
if [ "$want" = none ]; then
    check "REPORT.md: no size reaches sd < 0.1, and it says so, naming 200 grains" \
        grep -q '^\*\*No size run reaches the target\*\*.* at the largest size run, 300 grains' "$SE/REPORT.md"
else
    check "REPORT.md: the recommended size is $want grains" grep -q "^\*\*Recommended specimen size: $want grains\*\*" "$SE/REPORT.md"
fi
check "REPORT.md: a table column per size and a scatter verdict per claim and size" sh -c \
    "grep -q '^| quantity | 100 grains | 200 grains | 300 grains |' '$SE/REPORT.md' &&
     test \$(grep -c '^| F[0-9].*\(scatter > effect\|effect > scatter\).*\(scatter > effect\|effect > scatter\)' '$SE/REPORT.md') -ge 7"
check "the figure: size-effect.png (a PNG) and its vector file" sh -c \
    "head -c 8 '$SE/size-effect.png' | grep -q PNG && { test -s '$SE/size-effect.pdf' || test -s '$SE/size-effect.svg'; }"
check "no stream of the runs is kept (load-step | flow | crack-stats is one pipe), the tables are" \
    sh -c "test \$(ls '$SE'/n100/*/seed-1/curve.tsv | wc -l) = 4 && ! ls '$SE'/n100/*/seed-1/loaded.dem '$SE'/n100/*/seed-1/flowed.dem 2>/dev/null | grep -q ."
# the size run's k is the frame-0 k of the biaxial run; top-flow's k is flow's on the same specimen
check "top-flow.tsv k_yy, k_xx = the biaxial run's frame 0 (1e-9)" sh -c "
    for s in 1 2; do for n in 100 200; do
      tf='$SE'/n\$n/specimens/seed-\$s/top-flow.tsv fs='$SE'/n\$n/biaxial/seed-\$s/flow.stats
      for k in kyy kxx; do awk -F'\t' -v k=\$k 'FNR==1{f++} \$1==k{v[f]=\$2} END{d=v[1]-v[2]; exit !(v[2]>0 && d*d <= 1e-18*v[2]*v[2])}' \$tf \$fs || exit 1; done
    done; done"
# one seed (issue 28 item 13): no scatter to compare with the target, so n/a, not "sd 0.000"
cp -r "$SE" se1
"$PYTHON" "$ROOT/pipelines/report.py" --size-effect se1 100,200 1 300,200 2> se1.err
check "one seed: the seed sd of log10(k_yy/k_xx) is n/a at every size, never 0.000" sh -c \
    "grep -q '^Seed sd of log10(k_yy/k_xx) of the undeformed specimen: 100 grains n/a (fewer than 2 seeds), 200 grains n/a (fewer than 2 seeds), 300 grains n/a (fewer than 2 seeds)' se1/REPORT.md &&
     grep -q 'is n/a (fewer than 2 seeds) at the largest size run' se1/REPORT.md && ! grep -q '0\.000' se1/REPORT.md"
# a second make runs nothing
"${M[@]}" -n size-effect > again.out 2> again.err
check "a second make size-effect runs no tool" sh -c "test $? -eq 0 && ! grep -qE '/(pack|cement|assemble|load-step|flow|crack-stats) |report.py|figures.sh|top_flow.py' again.out"

# top_flow.py on a uniform square lattice (11 x 21 grains, every bond the same
# width and length): the y flow runs in the 21 x 10 conduits across the
# horizontal bonds, each Q/10, nothing across the vertical ones, so the top
# 1 % (ceil(4.30) = 5 of 430 conduits) carry 5/210 of the summed |q| and the
# top 10 % 43/210; x: 5/220 and 43/220
awk -v nx=11 -v ny=21 -v jitter=0 -v pd=0 -f "$FIXTURES/flow_grid.awk" \
    | awk -F'\t' -v OFS='\t' '/^section /{b = ($0 ~ /^section bonds /)} b && /^[0-9]/{$4 = 0.15; $5 = 0.1} {print}' > grid.dem
"$BIN/flow" --pressures grid.dem | "$PYTHON" "$ROOT/pipelines/top_flow.py" - grid.tf
check "top_flow.py on the lattice: exit 0" test $? -eq 0
for kv in conduits:430 top1_y:$(echo "5/210" | bc -l) top10_y:$(echo "43/210" | bc -l) \
          top1_x:$(echo "5/220" | bc -l) top10_x:$(echo "43/220" | bc -l); do
    k=${kv%%:*} v=${kv#*:}
    check "top_flow.py on the lattice: $k = $v (1e-9)" close_rel "$(stat_of "$k" grid.tf)" "$v" 1e-9
done
"$BIN/flow" grid.dem > nopress.dem
expect_fail 1 "nopress.dem: missing section 'pressures'" "$PYTHON" "$ROOT/pipelines/top_flow.py" nopress.dem nopress.tf
check "top_flow.py on a stream without pressures leaves no OUT and no temporary" sh -c "! ls nopress.tf* 2>/dev/null | grep -q ."
head -c 2000 nopress.dem > cut.dem
expect_fail 1 "truncated" "$PYTHON" "$ROOT/pipelines/top_flow.py" cut.dem cut.tf
expect_fail 2 "usage" "$PYTHON" "$ROOT/pipelines/top_flow.py" grid.dem
# bad knobs
expect_fail 2 "SIZES='100 abc': give numbers of grains" make -s --no-print-directory -C "$ROOT" BIN="$BIN" RESULTS="$R" SIZES="100 abc" size-effect
expect_fail 2 "SIZES_UNDEFORMED='1e5': give numbers of grains" make -s --no-print-directory -C "$ROOT" BIN="$BIN" RESULTS="$R" SIZES_UNDEFORMED=1e5 size-effect
expect_fail 2 "SIZES is empty" make -s --no-print-directory -C "$ROOT" BIN="$BIN" RESULTS="$R" SIZES=" " size-effect
expect_fail 2 "GRAINS='12x' is not a number of grains" make -s --no-print-directory -C "$ROOT" BIN="$BIN" RESULTS="$R" GRAINS=12x biaxial
# make help names the target and the knobs
make -s --no-print-directory -C "$ROOT" help > help.txt 2>&1
check "make help lists size-effect, SIZES and GRAINS" sh -c \
    "grep -qE '^  make size-effect( |\$)' help.txt && grep -q 'SIZES' help.txt && grep -q 'GRAINS' help.txt"
