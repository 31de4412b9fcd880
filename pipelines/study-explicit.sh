#!/bin/bash
# SPDX-License-Identifier: GPL-2.0-or-later
# The explicit mode's trade (load-step --solver explicit; docs/MODEL-large.md,
# "The explicit mode"; docs/PERFORMANCE.md, "The explicit mode's trade"):
# per seed, the reference (the event-driven loop on the same, updated,
# geometry under displacement control at --max-increment 1e-5, where its
# failures are placed to ~1e-5 of the load), the event-driven loop at its
# defaults, the frozen loop (the paper's, on the packed geometry), and the
# explicit mode at each rate; every run to the peak and past it
# (--until-post-peak 0.8, at most 3 % strain).  Per run: its user CPU
# time and the relative errors against the reference of the first failure's
# axial stress and of the peak axial stress (the largest at a failure), and
# whether the first failure is the reference's element.
# Usage: study-explicit.sh OUT_DIR SEEDS [RATES]   (SEEDS: "21 22 ..." or 21-28;
#   RATES: the --explicit-rate values, default "1e-5 3e-6 1e-6 3e-7 1e-7 3e-8")
#        study-explicit.sh --post-peak OUT_DIR SEEDS RATE
#   the other use, past the peak: the explicit mode alone at RATE in issue 33's
#   setting (the frictional model, confined at S = 3, to 3 % strain; with
#   ASSEMBLE_OPTS, e.g. the laboratory's "--sides membrane --platen-friction 0.5"),
#   per seed its exit, the strain reached, the fall below 0.7 x the peak and the
#   stay at or below 0.85 x it from 2 x to 3 x the peak strain, its user CPU
#   (OUT_DIR/postpeak.tsv).
# Environment: BIN (the tools, default ./bin), GRAINS (pack --grains, 0: the
# default box), ASSEMBLE_OPTS (more assemble options, e.g. "--model frictional"),
# DAMPING (--explicit-damping of the explicit runs, default its default), SETTLE
# and SETTLE_RATES (the settled runs: --explicit-settle SETTLE at each of
# SETTLE_RATES; defaults 1e-4 and "1e-6 3e-7 1e-7"; SETTLE_RATES="" for none),
# GNUPLOT (default gnuplot).
# Writes OUT_DIR/seed-S/{a.dem,RUN.dem,RUN.stats,RUN.cpu}, OUT_DIR/runs.tsv (one
# row per run), OUT_DIR/summary.tsv (per method and rate: mean CPU, median and
# largest errors over the seeds) and OUT_DIR/explicit-pareto.png.
set -uo pipefail
usage="usage: study-explicit.sh OUT_DIR SEEDS [RATES]"
post_peak=0
[ "${1:-}" = --post-peak ] && { post_peak=1; shift; }
out=${1:?$usage}
seeds=${2:?$usage}
rates=${3:-1e-5 3e-6 1e-6 3e-7 1e-7 3e-8}
here=$(cd "$(dirname "$0")" && pwd)
bin=${BIN:-$here/../bin}
case $seeds in *-*) seeds=$(seq "${seeds%-*}" "${seeds#*-}") ;; esac
mkdir -p "$out"

# past the peak: one explicit run per seed to 3 % strain, judged from its events
if [ $post_peak = 1 ]; then
    rate=${3:?$usage}
    printf 'seed\trc\tcpu_s\tevents\tpeak_stress\tpeak_strain\tlast_strain\tmin_after_peak\tmax_2_3\treach\tfall\tresid\n' >"$out/postpeak.tsv"
    for s in $seeds; do
        d="$out/seed-$s"
        mkdir -p "$d"
        [ -s "$d/a.dem" ] || "$bin/pack" --seed "$s" --grains "${GRAINS:-0}" | "$bin/cement" |
            "$bin/assemble" --model frictional --loading confined --confinement 3 \
                ${ASSEMBLE_OPTS:-} >"$d/a.dem" || exit 1
        /usr/bin/time -f %U -o "$d/pp.time" "$bin/load-step" --geometry updated \
            --control displacement --solver explicit --explicit-rate "$rate" --until-strain 0.03 \
            --frames-every 0 --stats="$d/pp.stats" "$d/a.dem" >"$d/pp.dem" 2>"$d/pp.err"
        rc=$?
        s0=$(awk -F'\t' '$1=="axial_stage_strain"{print $2}' "$d/pp.stats")
        "$bin/dem-cat" --section events "$d/pp.dem" | awk -F'\t' -v s="$s" -v rc="$rc" \
            -v c="$(tail -1 "$d/pp.time")" -v s0="${s0:-0}" '
            NR > 1 { n++; sa[n] = $3; ea[n] = $5 - s0; if ($3 > pk) { pk = $3; ip = n } }
            END { ep = ea[ip]; mn = 1e300; mx = 0
                  for (i = ip + 1; i <= n; i++) {
                      if (sa[i] < mn) mn = sa[i]
                      if (ea[i] >= 2 * ep && ea[i] <= 3 * ep && sa[i] > mx) mx = sa[i] }
                  printf "%s\t%s\t%s\t%d\t%.6g\t%.6g\t%.6g\t%.4f\t%.4f\t%d\t%d\t%d\n", s, rc, c,
                      n, pk, ep, ea[n], mn / pk, mx / pk, (rc == 0 && ea[n] >= 3 * ep),
                      (mn < 0.7 * pk), (mx <= 0.85 * pk) }' >>"$out/postpeak.tsv"
    done
    cat "$out/postpeak.tsv"
    exit 0
fi
stop=(--until-post-peak 0.8 --until-strain 0.03 --frames-every 0)
upd=(--geometry updated --control displacement)

# one run: NAME then load-step's options; its user CPU in NAME.cpu
run() {
    local d=$1 name=$2
    shift 2
    [ -s "$d/$name.cpu" ] && return
    /usr/bin/time -f %U -o "$d/$name.time" "$bin/load-step" "$@" --stats="$d/$name.stats" \
        "$d/a.dem" >"$d/$name.dem" 2>"$d/$name.err"
    echo "$? $(tail -1 "$d/$name.time")" >"$d/$name.cpu"
}

# the first failure's stress and element, the peak stress and its strain
summary_of() {
    "$bin/dem-cat" --section events "$1" 2>/dev/null | awk -F'\t' '
        NR > 1 && $9 >= 1 && $9 <= 3 {
            if (!n++) { f = $3; fe = $8 }
            if ($3 > p) { p = $3; ps = $5 } }
        END { printf "%.17g\t%d\t%.17g\t%.17g\t%d\n", f, fe, p, ps, n }'
}

for s in $seeds; do
    d="$out/seed-$s"
    mkdir -p "$d"
    [ -s "$d/a.dem" ] || "$bin/pack" --seed "$s" --grains "${GRAINS:-0}" | "$bin/cement" |
        "$bin/assemble" ${ASSEMBLE_OPTS:-} >"$d/a.dem" || exit 1
    run "$d" ref "${upd[@]}" --max-increment 1e-5 "${stop[@]}"
    run "$d" event "${upd[@]}" "${stop[@]}"
    run "$d" frozen "${stop[@]}"
    for r in ${SETTLE_RATES-1e-6 3e-7 1e-7}; do
        run "$d" "settle-$r" "${upd[@]}" --solver explicit --explicit-rate "$r" \
            --explicit-settle "${SETTLE:-1e-4}" "${stop[@]}" ${DAMPING:+--explicit-damping "$DAMPING"}
    done
    for r in $rates; do
        run "$d" "explicit-$r" "${upd[@]}" --solver explicit --explicit-rate "$r" "${stop[@]}" \
            ${DAMPING:+--explicit-damping "$DAMPING"}
    done
done

{
    printf 'seed\tmethod\trate\trc\tcpu_s\tfailures\tfirst_stress\tpeak_stress\tpeak_strain\terr_first\terr_peak\tsame_first\tbound_first\n'
    for s in $seeds; do
        d="$out/seed-$s"
        IFS=$'\t' read -r f0 e0 p0 ps0 n0 < <(summary_of "$d/ref.dem")
        # the prediction of tests/t_explicit.sh: rate x n_h / (the first failure's strain),
        # n_h = H / (2 mean radius) the steps of a wave across the height
        nh=$("$bin/dem-cat" --section grains "$d/a.dem" | awk -F'\t' -v H="$("$bin/dem-cat" \
            --header box_height "$d/a.dem")" 'NR > 1 { s += $4; n++ } END { printf "%.9g", H * n / (2 * s) }')
        ef0=$("$bin/dem-cat" --section events "$d/ref.dem" | awk -F'\t' 'NR > 1 && $9 >= 1 && $9 <= 3 { print $5; exit }')
        for name in ref event frozen $(for r in $rates; do echo "explicit-$r"; done) \
            $(for r in ${SETTLE_RATES-1e-6 3e-7 1e-7}; do echo "settle-$r"; done); do
            read -r rc cpu <"$d/$name.cpu"
            IFS=$'\t' read -r f e p ps n < <(summary_of "$d/$name.dem")
            method=${name%%-*} rate=-
            [ "$method" = explicit ] || [ "$method" = settle ] && rate=${name#*-}
            awk -v s="$s" -v m="$method" -v r="$rate" -v rc="$rc" -v c="$cpu" -v n="$n" \
                -v f="$f" -v p="$p" -v ps="$ps" -v f0="$f0" -v p0="$p0" -v e="$e" -v e0="$e0" \
                -v nh="$nh" -v ef0="$ef0" '
                function rel(a, b) { d = (a - b) / b; return d < 0 ? -d : d }
                BEGIN { printf "%s\t%s\t%s\t%s\t%s\t%d\t%.9g\t%.9g\t%.6g\t%.3e\t%.3e\t%d\t%s\n",
                        s, m, r, rc, c, n, f, p, ps, rel(f, f0), rel(p, p0), e == e0,
                        r == "-" ? "-" : sprintf("%.3e", r * nh / ef0) }'
        done
    done
} >"$out/runs.tsv"

# per method and rate: mean CPU, median and largest of each error, first
# failures on the reference's element
/usr/bin/python3 - "$out/runs.tsv" "$out/summary.tsv" <<'EOF'
import sys, statistics as S
rows = [l.rstrip('\n').split('\t') for l in open(sys.argv[1])]
head, rows = rows[0], rows[1:]
col = {k: i for i, k in enumerate(head)}
groups = {}
for r in rows:
    groups.setdefault((r[col['method']], r[col['rate']]), []).append(r)
order = lambda k: ({'ref': 0, 'event': 1, 'frozen': 2, 'explicit': 3}.get(k[0], 4), -float(k[1]) if k[1] != '-' else 0)
with open(sys.argv[2], 'w') as f:
    f.write('method\trate\tseeds\tcpu_mean\terr_first_median\terr_first_max\terr_peak_median\terr_peak_max\tsame_first\twithin_bound\n')
    for k in sorted(groups, key=order):
        g = groups[k]
        ef = [float(r[col['err_first']]) for r in g]
        ep = [float(r[col['err_peak']]) for r in g]
        cpu = [float(r[col['cpu_s']]) for r in g]
        same = sum(int(r[col['same_first']]) for r in g)
        bound = '-' if k[1] == '-' else '%d/%d' % (sum(float(r[col['err_first']]) <= float(r[col['bound_first']])
                                                       for r in g), len(g))
        f.write('%s\t%s\t%d\t%.3f\t%.3e\t%.3e\t%.3e\t%.3e\t%d/%d\t%s\n' % (k[0], k[1], len(g), S.mean(cpu),
                S.median(ef), max(ef), S.median(ep), max(ep), same, len(g), bound))
EOF
"${GNUPLOT:-gnuplot}" -c "$here/figures/explicit-pareto.gp" "$out/explicit-pareto.png" "$out/summary.tsv"
cat "$out/summary.tsv"
