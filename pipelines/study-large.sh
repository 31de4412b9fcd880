#!/bin/bash
# SPDX-License-Identifier: GPL-2.0-or-later
# The acceptance check of the large-displacement loop (docs/MODEL-large.md):
# the frictional model at constant confinement S,
# --geometry updated --control displacement --until-strain 0.03, one run
# per seed, and per seed the verdicts judged from the exported events and
# stats:
#   reach  the run exits 0 and reaches 3 x the axial strain of the peak
#          stress, the strain never stepping back;
#   fall   the axial stress falls below 0.7 x peak after the peak;
#   resid  it stays at or below 0.85 x peak from 2 x to 3 x the peak strain;
#   ovl    no two touching grains overlap by 0.05 of the smaller radius or
#          more (max_overlap_ratio, over every event);
#   share  no grain takes more than 10 % of the instability events;
#   dil    the volumetric strain falls from its maximum by more than 5 % of it.
# Usage: study-large.sh OUT_DIR SEEDS [GRAINS] [S]   (SEEDS: "201 202 ..." or 201-208)
# Environment: BIN (the tools, default ./bin), JOBS (runs at once, 2), TIMEOUT (seconds per run,
# 0: none; a run killed by it has rc 124), ASSEMBLE_OPTS (more assemble options, e.g. the
# laboratory boundaries "--sides membrane --platen-friction 0.5"; docs/MODEL-boundaries.md).
# Writes OUT_DIR/seed-S/{a.dem,r.dem,ls.stats,ls.err,rc} and OUT_DIR/large.tsv.
set -uo pipefail
out=${1:?usage: study-large.sh OUT_DIR SEEDS [GRAINS] [S]}
seeds=${2:?usage: study-large.sh OUT_DIR SEEDS [GRAINS] [S]}
grains=${3:-0}
conf=${4:-3}
bin=${BIN:-$(cd "$(dirname "$0")/.." && pwd)/bin}
jobs=${JOBS:-2}
case $seeds in *-*) seeds=$(seq "${seeds%-*}" "${seeds#*-}") ;; esac
mkdir -p "$out"
run_one() {
    local s=$1 d="$out/seed-$1"
    mkdir -p "$d"
    local pk=()
    [ "$grains" -gt 0 ] && pk=(--grains "$grains")
    "$bin/pack" --seed "$s" "${pk[@]}" | "$bin/cement" |
        "$bin/assemble" --model frictional --loading confined --confinement "$conf" \
            ${ASSEMBLE_OPTS:-} >"$d/a.dem" || return
    timeout "${TIMEOUT:-0}" "$bin/load-step" --geometry updated --control displacement --until-strain 0.03 \
        --frames-every 50 --stats="$d/ls.stats" "$d/a.dem" >"$d/r.dem" 2>"$d/ls.err"
    echo $? >"$d/rc"
}
export -f run_one
export out grains conf bin TIMEOUT ASSEMBLE_OPTS
for s in $seeds; do [ -s "$out/seed-$s/rc" ] || echo "$s"; done | xargs -r -P "$jobs" -I{} bash -c 'run_one {}'
{
    printf 'seed\trc\tevents\tpeak_stress\tpeak_strain\tlast_strain\tstrain_ratio\tmin_after_peak\tmax_2_3\tmax_overlap\tinstab\tmax_share\tdilatancy\twall_s\treach\tfall\tresid\tovl\tshare\tdil\n'
    for s in $seeds; do
        d="$out/seed-$s"
        [ -s "$d/rc" ] || continue
        stat() { awk -F'\t' -v k="$1" '$1==k{print $2; exit}' "$d/ls.stats"; }
        "$bin/dem-cat" --section events "$d/r.dem" 2>/dev/null |
            awk -F'\t' -v s="$s" -v rc="$(cat "$d/rc")" -v ov="$(stat max_overlap_ratio)" \
                -v ni="$(stat instability_events)" -v sh="$(stat instability_max_grain_share)" \
                -v cpu="$(stat seconds)" '
            NR == 1 { next }
            { n++; sa[n] = $3; ea[n] = $5; ev[n] = $7; if ($3 > pk) { pk = $3; ip = n } }
            END {
                ep = ea[ip]; back = 0; mn = 1e300; mx23 = 0; vmax = -1e300; vlast = 0
                for (i = 1; i <= n; i++) {
                    if (i > 1 && ea[i] < ea[i - 1]) back = 1
                    if (i > ip && sa[i] < mn) mn = sa[i]
                    if (ea[i] >= 2 * ep && ea[i] <= 3 * ep && sa[i] > mx23) mx23 = sa[i]
                    if (ev[i] > vmax) vmax = ev[i]
                    vlast = ev[i]
                }
                last = ea[n]; ratio = ep > 0 ? last / ep : 0
                dil = vmax > 0 ? (vmax - vlast) / vmax : 0
                reach = rc == 0 && ratio >= 3 && !back
                fall = mn < 0.7 * pk
                resid = ratio >= 3 && mx23 <= 0.85 * pk
                printf "%s\t%s\t%d\t%.6g\t%.6g\t%.6g\t%.3f\t%.6g\t%.6g\t%.4g\t%d\t%.3f\t%.4f\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n",
                    s, rc, n, pk, ep, last, ratio, mn / pk, mx23 / pk, ov, ni, sh, dil, cpu,
                    reach ? "holds" : "fails", fall ? "holds" : "fails", resid ? "holds" : "fails",
                    (ov < 0.05 ? "holds" : "fails"), (sh <= 0.1 ? "holds" : "fails"),
                    (dil > 0.05 ? "holds" : "fails")
            }'
    done
} >"$out/large.tsv"
column -t -s $'\t' "$out/large.tsv"
