# SPDX-License-Identifier: GPL-2.0-or-later
# pipelines/bench-stability.sh (issue 28 item 7): the stability interval's
# effect on the frictional peak per size, its table, and its points in the
# trade figure (bench-pareto.gp); load-step --help says where the interval is
# safe.  On 300-grain specimens, two seeds, N = 10, stopped at the first fall.
. "$TESTS/lib.sh"
printf 'setting\tmean_seconds\tover_exact\tpeak_err\tstrain_err\tk_err\tcrack_diff\tidentical_runs\truns\nexact\t1\t1\t0\t0\t0\t0\t2\t2\n' >accuracy.tsv
STAB_SIZES=300 STAB_SEEDS="1 2" STAB_INTERVALS=10 STAB_STOP="--until-post-peak 0.5" OUT=$PWD \
    bash "$ROOT/pipelines/bench-stability.sh" >b.out 2>b.err
check "bench-stability.sh: exit 0" test $? -eq 0
check "stability-runs.tsv: a reference (N = 1) and an N = 10 run per seed, 4 rows" \
    test "$(awk -F'\t' 'NR>1{n[$3]++} END{print n[1] "-" n[10]}' stability-runs.tsv)" = 2-2
# the change of the peak is (peak at N - peak at 1) / peak at 1 of the same seed
check "stability-runs.tsv: peak_change is that of the N = 1 run of the seed (1e-5)" \
    awk -F'\t' 'NR>1 && $3==1{p[$2]=$5} NR>1 && $3==10{d=($5-p[$2])/p[$2]-$7; if(d<0)d=-d; if(d>1e-5*(1+($7<0?-$7:$7))) bad=1; n++} END{exit bad || n!=2}' stability-runs.tsv
check "stability.tsv: one row for size 300, N = 10, 2 seeds, largest change >= mean change >= 0" \
    awk -F'\t' 'NR==2{ok=($1==300 && $2==10 && $3==2 && $4>=$5 && $5>=0)} END{exit !(ok && NR==2)}' stability.tsv
check "the trade figure is redrawn with the stability points (a PNG)" \
    "$PYTHON" "$TESTS/png_pixel.py" accuracy-pareto.png
check "load-step --help says where --stability-every is safe" \
    sh -c '"$0" --help | grep -q "safe at N = 1 only (docs/MODEL-stability.md)"' "$BIN/load-step"
