#!/bin/bash
# SPDX-License-Identifier: GPL-2.0-or-later
# Speed against accuracy (docs/PERFORMANCE.md): every knob that
# trades accuracy for time, measured against the exact reference
# (load-step --exact: a refactorization at every event, a frame at every
# event) on the same specimens, several seeds.  For each setting and seed:
# wall time of `load-step | flow --direction y`, and the error against the
# reference in the peak load factor (relative), the axial strain at the
# peak (relative), the k/k0 curve (largest absolute difference of k_yy/k0:
# the setting's curve, linear in the event number between its frames, at
# every event of the reference, up to the last event both have), the crack
# counts by mode (sum of |difference|), and whether the event sequence
# (element and mode of every event) is identical.  Then the specimen-size
# study: the spread over seeds of the peak stress, the strain at the peak
# and the final k/k0 for several grain counts.
# usage: pipelines/bench-accuracy.sh   (env: SEEDS="1 2 3", GRAINS=1100,
# SIZES="300 650 1100 2500", SIZE_SEEDS="1 2 3 4 5")
# Writes results/bench/accuracy-runs.tsv (every run), accuracy.tsv (per
# setting: mean time, worst errors), accuracy-size.tsv, and the Pareto
# figure results/bench/accuracy-pareto.png (pipelines/figures/bench-pareto.gp).
set -euo pipefail
export LC_ALL=C
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BIN=$ROOT/bin
PY=/usr/bin/python3
SEEDS=${SEEDS:-1 2 3}
GRAINS=${GRAINS:-1100}
SIZES=${SIZES:-300 650 1100 2500}
SIZE_SEEDS=${SIZE_SEEDS:-1 2 3 4 5}
OUT=${OUT:-$ROOT/results/bench}
for t in pack cement assemble load-step flow dem-cat; do
    [ -x "$BIN/$t" ] || { echo "bench-accuracy: $BIN/$t missing: run make" >&2; exit 1; }
done
mkdir -p "$OUT"
work=$(mktemp -d "${TMPDIR:-/tmp}/bench-accuracy.XXXXXX")
trap 'rm -rf "$work"' EXIT
stat_of() { awk -F'\t' -v k="$1" '$1==k{print $2; exit}' "$2"; }
now() { date +%s.%N; }

# name|load-step options (all runs: --until-post-peak 0.5, binary)
settings=(
    "exact|--exact"
    "update (default)|"
    "update, full solves|--solve full"
    "refactor-every 10|--refactor-every 10"
    "refactor-every 1e9|--refactor-every 2000000000"
    "refactor-every 1e9, tol 1e-6|--refactor-every 2000000000 --residual-tol 1e-6"
    "residual-tol 1e-8|--residual-tol 1e-8"
    "residual-tol 1e-6|--residual-tol 1e-6"
    "batch-tol 1e-3|--batch-tol 1e-3"
    "batch-tol 1e-2|--batch-tol 1e-2"
    "batch-tol 5e-2|--batch-tol 0.05"
    "batch-tol 0.2|--batch-tol 0.2"
    "frames-every 5|--frames-every 5"
    "frames-every 20|--frames-every 20"
    "frames-every 0|--frames-every 0"
    "frames-at 9 loads|--frames-every 0 --frames-at 0.25,0.5,0.6,0.7,0.8,0.9,0.95,post:0.9,post:0.7"
    "batch-tol 1e-2, frames-every 5|--batch-tol 1e-2 --frames-every 5"
)

# run SPEC PREFIX ARGS...: load-step | flow, tables PREFIX.{ev,fr,k}, time PREFIX.t
run() {
    local spec=$1 p=$2; shift 2
    local t0 t1
    t0=$(now)
    # shellcheck disable=SC2068
    "$BIN/load-step" --until-post-peak 0.5 --format binary --stats $@ "$spec" 2>"$p.ls" |
        "$BIN/flow" --direction y --stats 2>"$p.fl" >"$p.dem" || true
    t1=$(now)
    echo "$t1 - $t0" | bc >"$p.t"
    "$BIN/dem-cat" --section events "$p.dem" >"$p.ev"
    "$BIN/dem-cat" --section frames "$p.dem" >"$p.fr"
    "$BIN/dem-cat" --section permeability "$p.dem" >"$p.k"
}

compare() { # REF SETTING -> time peak_err strain_err k_err dcracks identical
    "$PY" - "$1" "$2" <<'EOF'
import sys
def table(path):
    rows = [l.rstrip("\n").split("\t") for l in open(path)]
    h = rows[0]
    return [dict(zip(h, r)) for r in rows[1:]]
def load(p):
    ev = table(p + ".ev"); fr = table(p + ".fr"); k = table(p + ".k")
    kf = {int(r["frame"]): float(r["kyy_rel"]) for r in k}
    curve = sorted((int(r["event"]), kf[int(r["frame"])]) for r in fr)
    return ev, curve, float(open(p + ".t").read())
rev, rcur, rt = load(sys.argv[1])
sev, scur, st = load(sys.argv[2])
def peak(ev):
    i = max(range(len(ev)), key=lambda j: float(ev[j]["load_factor"]))
    return float(ev[i]["load_factor"]), float(ev[i]["axial_strain"])
rp, rs = peak(rev); sp, ss = peak(sev)
def interp(c, e):
    for (e0, k0), (e1, k1) in zip(c, c[1:]):
        if e0 <= e <= e1:
            return k0 if e1 == e0 else k0 + (k1 - k0) * (e - e0) / (e1 - e0)
    return c[-1][1]
ident = [(r["element"], r["mode"]) for r in rev] == [(r["element"], r["mode"]) for r in sev]
if ident:
    # same events: the setting's k/k0, linear in the event number between
    # its frames, at every reference event (what a coarser cadence loses)
    last = min(rcur[-1][0], scur[-1][0])
    kerr = max(abs(interp(scur, e) - k) for e, k in rcur if e <= last)
    kby = "event"
else:
    # other events: the reference k/k0 at the setting's frame strains, on
    # the branch (before / after the peak) the frame is on; each branch is
    # a function of the running maximum (before) or minimum (after) of the
    # axial strain
    def branches(ev, cur):
        pe = max(range(len(ev)), key=lambda j: float(ev[j]["load_factor"])) + 1
        eps = {0: 0.0}
        eps.update({int(r["event"]): float(r["axial_strain"]) for r in ev})
        pre, post, run = [], [], None
        for e, k in cur:
            x = eps[e]
            if e <= pe:
                run = x if run is None else max(run, x); pre.append((run, k))
            else:
                run = x if not post else min(post[-1][0], x); post.append((run, k))
        return pe, eps, pre, post
    def at(br, x, rising):
        if not br:
            return None
        prev = br[0]
        for p in br:
            if (p[0] >= x) if rising else (p[0] <= x):
                if p[0] == prev[0]:
                    return p[1]
                return prev[1] + (p[1] - prev[1]) * (x - prev[0]) / (p[0] - prev[0])
            prev = p
        return br[-1][1]
    rpe, reps, rpre, rpost = branches(rev, rcur)
    spe, seps, _, _ = branches(sev, scur)
    kerr = 0.0
    for e, k in scur:
        v = at(rpre, seps[e], True) if e <= spe else at(rpost, seps[e], False)
        if v is not None:
            kerr = max(kerr, abs(v - k))
    kby = "strain"
def modes(ev):
    c = [0, 0, 0]
    for r in ev: c[int(r["mode"]) - 1] += 1
    return c
dc = sum(abs(a - b) for a, b in zip(modes(rev), modes(sev)))
print("%.4f\t%.3e\t%.3e\t%.3e\t%s\t%d\t%s" % (st, abs(sp - rp) / rp, abs(ss - rs) / rs, kerr,
                                              kby, dc, "yes" if ident else "no"))
EOF
}

runs=$OUT/accuracy-runs.tsv
printf 'setting\tseed\tseconds\tpeak_err\tstrain_err\tk_err\tk_by\tcrack_diff\tidentical\tevents\trefactorizations\tmax_residual\n' >"$runs"
for seed in $SEEDS; do
    "$BIN/pack" --grains "$GRAINS" --seed "$seed" --format binary | "$BIN/cement" | "$BIN/assemble" >"$work/a$seed.dem"
    run "$work/a$seed.dem" "$work/ref$seed" --exact
    i=0
    for s in "${settings[@]}"; do
        name=${s%%|*}; args=${s#*|}
        # shellcheck disable=SC2086
        run "$work/a$seed.dem" "$work/s$seed-$i" $args
        printf '%s\t%s\t%s\t%s\t%s\t%s\n' "$name" "$seed" "$(compare "$work/ref$seed" "$work/s$seed-$i")" \
            "$(stat_of events "$work/s$seed-$i.ls")" "$(stat_of refactorizations "$work/s$seed-$i.ls")" \
            "$(stat_of max_residual "$work/s$seed-$i.ls")" | tee -a "$runs"
        i=$((i + 1))
    done
done

# per setting: mean time, time over exact, worst errors, runs identical
agg=$OUT/accuracy.tsv
awk -F'\t' 'NR==1{next}
    { n[$1]++; t[$1]+=$3; if(!($1 in o)) o[$1]=++no
      if($4>pe[$1])pe[$1]=$4; if($5>se[$1])se[$1]=$5; if($6>ke[$1])ke[$1]=$6
      if($8>cd[$1])cd[$1]=$8; id[$1]+=($9=="yes") }
    END{ te = t["exact"]/n["exact"]
         print "setting\tmean_seconds\tover_exact\tpeak_err\tstrain_err\tk_err\tcrack_diff\tidentical_runs\truns"
         for (s in o) ord[o[s]] = s
         for (i=1; i<=no; i++) { s = ord[i]
             printf "%s\t%.3f\t%.3f\t%.2e\t%.2e\t%.2e\t%d\t%d\t%d\n", s, t[s]/n[s], t[s]/n[s]/te, pe[s], se[s], ke[s], cd[s], id[s], n[s] } }' \
    "$runs" >"$agg"
column -t -s"$(printf '\t')" "$agg"

# batch failure where solves cost: GRAINS_LARGE grains, frames off,
# load-step alone, against --exact and the update mode on the same specimen
large=$OUT/accuracy-batch-large.tsv
GRAINS_LARGE=${GRAINS_LARGE:-10000}
"$BIN/pack" --grains "$GRAINS_LARGE" --seed 1 --format binary | "$BIN/cement" | "$BIN/assemble" >"$work/L.dem"
printf 'setting\tgrains\tseconds\tevents\tbatches\tpeak_err\tstrain_err\tcrack_diff\n' >"$large"
"$BIN/load-step" --until-post-peak 0.5 --frames-every 0 --exact --stats "$work/L.dem" 2>"$work/Lx.ls" >/dev/null || true
for s in "exact|--exact" "update (default)|" "batch-tol 1e-3|--batch-tol 1e-3" "batch-tol 1e-2|--batch-tol 1e-2" "batch-tol 5e-2|--batch-tol 0.05"; do
    name=${s%%|*}; args=${s#*|}
    # shellcheck disable=SC2086
    "$BIN/load-step" --until-post-peak 0.5 --frames-every 0 --stats $args "$work/L.dem" 2>"$work/Ls.ls" >/dev/null || true
    awk -F'\t' -v name="$name" -v n="$GRAINS_LARGE" -v xf="$work/Lx.ls" '
        FILENAME==xf {x[$1]=$2; next} {s[$1]=$2}
        END{ d = s["tensile"]-x["tensile"]; if(d<0)d=-d; c=d; d=s["shear"]-x["shear"]; if(d<0)d=-d; c+=d
             d = s["grain"]-x["grain"]; if(d<0)d=-d; c+=d
             pe = (s["peak_load_factor"]-x["peak_load_factor"])/x["peak_load_factor"]; if(pe<0)pe=-pe
             se = (s["axial_strain_at_peak"]-x["axial_strain_at_peak"])/x["axial_strain_at_peak"]; if(se<0)se=-se
             printf "%s\t%d\t%.2f\t%d\t%d\t%.2e\t%.2e\t%d\n", name, n, s["seconds"], s["events"], s["batches"], pe, se, c }' \
        "$work/Lx.ls" "$work/Ls.ls" >>"$large"
done
column -t -s"$(printf '\t')" "$large"

# specimen size: spread over seeds of the curve statistics
size=$OUT/accuracy-size.tsv
printf 'grains\tseeds\tmean_seconds\tpeak_stress_mean\tpeak_stress_sd\tstrain_peak_mean\tstrain_peak_sd\tk_final_mean\tk_final_sd\tfirst_failure_mean\tfirst_failure_sd\n' >"$size"
for n in $SIZES; do
    : >"$work/size.txt"
    for seed in $SIZE_SEEDS; do
        t0=$(now)
        "$BIN/pack" --grains "$n" --seed "$seed" --format binary | "$BIN/cement" | "$BIN/assemble" |
            "$BIN/load-step" --until-post-peak 0.5 --frames-every 0 --stats 2>"$work/sz.ls" |
            "$BIN/flow" --direction y --stats 2>"$work/sz.fl" >"$work/sz.dem" || true
        t1=$(now)
        w=$("$BIN/dem-cat" --header box_width "$work/sz.dem")
        printf '%s\t%s\t%s\t%s\t%s\n' "$(echo "$t1 - $t0" | bc)" \
            "$(awk -v l="$(stat_of peak_load_factor "$work/sz.ls")" -v w="$w" 'BEGIN{printf "%.6g", l/w}')" \
            "$(stat_of axial_strain_at_peak "$work/sz.ls")" \
            "$(awk -v a="$(stat_of kyy_final "$work/sz.fl")" -v b="$(stat_of kyy "$work/sz.fl")" 'BEGIN{printf "%.6g", a/b}')" \
            "$(stat_of first_failure_load_fraction "$work/sz.ls")" >>"$work/size.txt"
    done
    awk -F'\t' -v n="$n" '{c++; for(i=1;i<=5;i++){s[i]+=$i; q[i]+=$i*$i}}
        END{printf "%d\t%d", n, c
            for(i=1;i<=5;i++){m=s[i]/c; v=q[i]/c-m*m; if(v<0)v=0; sd=sqrt(v*c/(c>1?c-1:1))
                if(i==1) printf "\t%.3f", m; else printf "\t%.5g\t%.2g", m, sd}
            printf "\n"}' "$work/size.txt" >>"$size"
done
column -t -s"$(printf '\t')" "$size"

if command -v gnuplot >/dev/null; then
    # with bench-stability.sh's table when it is there (the stability interval's trade)
    gnuplot -c "$ROOT/pipelines/figures/bench-pareto.gp" "$OUT/accuracy-pareto.png" "$agg" \
        $([ -s "$OUT/stability.tsv" ] && echo "$OUT/stability.tsv")
    echo "figure: $OUT/accuracy-pareto.png"
fi
