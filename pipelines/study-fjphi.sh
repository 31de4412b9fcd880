#!/bin/bash
# SPDX-License-Identifier: GPL-2.0-or-later
# The strength ratio and the friction angle on the updated geometry past the
# peak (the report docs/studies/2026-12-25-fjphi.md): per
# configuration, seed and confinement S, pack | cement | assemble (S = 0:
# --loading uniaxial-axial, the side platens dropped, as calibrate's UCS
# test; S > 0: --loading confined --confinement S) with the configuration's
# options, then load-step --geometry updated --control displacement
# --until-strain STRAIN --until-post-peak FRAC --post-peak-window WIN: the run
# ends once FRAC x the peak has held for WIN failures (the peak clearly
# passed), or over an axial strain SPAN (a watcher of load-step's progress
# lines sends SIGTERM: load-step writes the events so far, exit 143), or at
# STRAIN.  Per run (runs.tsv): the exit code, the stop rule,
# the events, the first peak (below: its axial stress and strain, the strain
# where it had clearly passed), the run's largest axial stress and its strain
# (the events section's axial_strain, the held stage included), the last
# event's deviator over the peak's, a verdict (peak: the first peak clearly
# passed; softened: no clear pass by STRAIN, but below 0.95 x the peak's
# deviator at the end; no-peak: still at 0.95 or more, hardening; timeout:
# TIMEOUT reached, the events so far), the failures (modes 1-3) to the
# point where the peak had passed (or the end) and the share of them within
# 0.15 of the box height of the top or bottom platen (an end failure), and
# the user CPU of load-step.  Then
# envelope.tsv: per configuration and seed, the least-squares line sigma1 =
# UCS_fit + q sigma3 over the confinements' first peaks, and the same over the
# seeds' mean peaks (seed "mean"), phi = asin((q-1)/(q+1)); the tensile strength
# of each seed by calibrate --predict (below; TENSION=1) and summary.tsv, the
# table per configuration (pipelines/study-fjphi-summary.py).
# Usage: study-fjphi.sh OUT_DIR SEEDS GRAINS "S1 S2 ..." NAME=ASSEMBLE_OPTS...
#   (SEEDS "5401 5402 ..." or 5401-5408; GRAINS 0: pack's default box;
#   NAME=opts with @ for spaces, e.g. "fj2=--model@flat-joint@--joint-elements@2")
# Environment: BIN (the tools, default ./bin), JOBS (runs at once, default 1),
# TIMEOUT (wall seconds a run, 0 none), STRAIN (0.03), FRAC (0.8), WIN (20),
# SPAN (0.002: the strain over which the deviator stays below FRAC x its peak).
# TENSION (1: the tension tests, 0: none).  Writes OUT_DIR/NAME-SEED-S/{r.dem,
# ls.stats,ls.err,rc,cpu}, OUT_DIR/NAME-tension/ (material.txt, summary.txt,
# tables/), OUT_DIR/runs.tsv, envelope.tsv and summary.tsv.  Runs already done
# are kept (their rc file).
set -uo pipefail
usage="usage: study-fjphi.sh OUT_DIR SEEDS GRAINS \"S...\" NAME=OPTS..."
out=${1:?$usage}
seeds=${2:?$usage}
grains=${3:?$usage}
confs=${4:?$usage}
shift 4
[ $# -gt 0 ] || { echo "$usage" >&2; exit 2; }
bin=${BIN:-$(cd "$(dirname "$0")/.." && pwd)/bin}
jobs=${JOBS:-1}
strain=${STRAIN:-0.03} frac=${FRAC:-0.8} win=${WIN:-20} span=${SPAN:-0.002}
case $seeds in *-*) seeds=$(seq "${seeds%-*}" "${seeds#*-}") ;; esac
mkdir -p "$out"
run_one() { # NAME OPTS SEED S
    local name=$1 opts=${2//@/ } s=$3 c=$4 d="$out/$1-$3-$4" pk=() ld
    mkdir -p "$d"
    [ "$grains" -gt 0 ] && pk=(--grains "$grains")
    if [ "$c" = 0 ]; then ld=(--loading uniaxial-axial); else ld=(--loading confined --confinement "$c"); fi
    # shellcheck disable=SC2086
    "$bin/pack" --seed "$s" "${pk[@]}" | "$bin/cement" |
        "$bin/assemble" "${ld[@]}" $opts >"$d/a.dem" || { echo "assemble $?" >"$d/rc"; return; }
    /usr/bin/time -f '%U' -o "$d/cpu" timeout "${TIMEOUT:-0}" "$bin/load-step" --geometry updated \
        --control displacement --until-strain "$strain" --until-post-peak "$frac" \
        --post-peak-window "$win" --frames-every 0 --progress 0.05 --stats="$d/ls.stats" \
        "$d/a.dem" >"$d/r.dem" 2>"$d/ls.err" &
    local tp=$! lp=
    # The collapse by instabilities (few failures, load-step's window not
    # reached): the progress lines' load factor (the ramp's: the deviator)
    # at or below FRAC x its peak over an axial strain SPAN stops the run
    # (SIGTERM: load-step writes every event so far, exit 143).
    while [ -z "$lp" ] && kill -0 "$tp" 2>/dev/null; do
        sleep 0.2; lp=$(pgrep -P "$(pgrep -P "$tp" | head -1)" 2>/dev/null | head -1)
    done
    [ -n "$lp" ] && tail -n +1 -f --pid="$tp" "$d/ls.err" 2>/dev/null |
        awk -v f="$frac" -v span="$span" -v lp="$lp" -v RS='[\r\n]' '
            / progress: event / { for (i = 1; i < NF; i++) { if ($i == "factor") l = $(i + 1)
                                      if ($i == "peak") p = $(i + 1); if ($i == "strain") e = $(i + 1) }
                if (p > 0 && l <= f * p) { if (b0 == "") b0 = e
                                           if (e - b0 >= span) { system("kill -TERM " lp " 2>/dev/null"); exit } }
                else b0 = "" }'
    wait "$tp"
    echo $? >"$d/rc"
    rm -f "$d/a.dem"
}
export -f run_one
export out grains strain frac win span bin TIMEOUT
for cf in "$@"; do for s in $seeds; do for c in $confs; do
    [ -s "$out/${cf%%=*}-$s-$c/rc" ] || printf '%s %s %s %s\n' "${cf%%=*}" "${cf#*=}" "$s" "$c"
done; done; done | xargs -r -P "$jobs" -L 1 bash -c 'run_one "$0" "$1" "$2" "$3"'
{
    printf 'config\tseed\tS\trc\tstop\tevents\tpeak_stress\tpeak_strain\tpassed_at_strain\trun_max_stress\trun_max_strain\tlast_over_peak\tlast_strain\tverdict\tfailures_to_pass\tend_share\tcpu_s\n'
    for cf in "$@"; do for s in $seeds; do for c in $confs; do
        name=${cf%%=*} d="$out/${cf%%=*}-$s-$c"
        [ -s "$d/rc" ] || continue
        rc=$(cat "$d/rc")
        stop=$(awk -F'\t' '$1=="stop"{v=$2} END{print v == "" ? "-" : v}' "$d/ls.stats" 2>/dev/null)
        # the events section: axial_stress col 3, axial_strain col 5, mode col 9
        # (1-3 failures).  The first peak: the running maximum of the deviator
        # sigma_axial - S until it has stayed at or below FRAC x that maximum
        # for WIN failures (load-step's rule) or over an axial strain SPAN
        # (a collapse by instabilities, mode 6, has few failures); then the
        # peak has clearly passed.  A run that never passes it: its maximum.
        H=$("$bin/dem-cat" --header box_height "$d/r.dem" 2>/dev/null || echo 0)
        pk=$("$bin/dem-cat" --section events "$d/r.dem" 2>/dev/null |
            awk -F'\t' -v H="$H" -v S="$c" -v f="$frac" -v w="$win" -v span="$span" -v rc="$rc" '
                NR == 1 { next }
                { n++; sig = $3; eps = $5; dv = sig - S; crack = $9 >= 1 && $9 <= 3
                  if (sig > rm) { rm = sig; rme = eps }
                  if (!passed && crack) { nf++; ends += $11 < 0.15 * H || $11 > 0.85 * H }
                  if (!passed) {
                      if (dv > m) { m = dv; ps = sig; pe = eps; below = 0; b0 = -1 }
                      else if (m > 0 && dv <= f * m) {
                          if (b0 < 0) b0 = eps
                          below += crack
                          if (below >= w || eps - b0 >= span) { passed = 1; pat = sprintf("%.6g", eps) }
                      } else { below = 0; b0 = -1 } }
                  l = sig; le = eps }
                END { if (!n) { print "-\t-\t-\t-\t-\t-\t-\tnone\t-\t-\t-"; exit }
                      to = rc == 124 || rc == 137 || rc == 143
                      v = passed ? "peak" : to ? "timeout" : l - S >= 0.95 * m ? "no-peak" : "softened"
                      if (!passed) { ps = rm; pe = rme; pat = "-" }
                      printf "%.6g\t%.6g\t%s\t%.6g\t%.6g\t%.4f\t%.6g\t%s\t%d\t%.3f\t%d", ps, pe,
                             pat, rm, rme, (l - S) / m, le, v, nf, nf ? ends / nf : 0, n }')
        ev=${pk##*	} pk=${pk%	*}
        printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$name" "$s" "$c" "$rc" "$stop" "$ev" "$pk" \
            "$(tail -1 "$d/cpu" 2>/dev/null || echo -)"
    done; done; done
} >"$out/runs.tsv"
# The envelopes: per config and seed over its confinements with a peak
# stress, and over the seeds' mean peaks per confinement.
/usr/bin/python3 - "$out/runs.tsv" >"$out/envelope.tsv" <<'EOF'
import sys, math, collections
rows = [l.rstrip('\n').split('\t') for l in open(sys.argv[1])]
h = rows[0]; rows = [dict(zip(h, r)) for r in rows[1:]]
def fit(pts):
    if len(set(x for x, _ in pts)) < 2:
        return float('nan'), float('nan')
    n = len(pts); mx = sum(x for x, _ in pts) / n; my = sum(y for _, y in pts) / n
    q = sum((x - mx) * (y - my) for x, y in pts) / sum((x - mx) ** 2 for x, _ in pts)
    return my - q * mx, q
def phi(q):
    return math.degrees(math.asin((q - 1) / (q + 1))) if q > 0 else float('nan')
print('config\tseed\tconfinements\tucs_fit\tq\tphi_deg\tucs_S0\tpeaks')
per = collections.OrderedDict()
for r in rows:
    if r['peak_stress'] == '-':
        continue
    per.setdefault(r['config'], collections.OrderedDict()).setdefault(r['seed'], []).append(
        (float(r['S']), float(r['peak_stress'])))
for cfg, seeds in per.items():
    bys = collections.defaultdict(list)
    for s, pts in seeds.items():
        a, q = fit(pts)
        u0 = [y for x, y in pts if x == 0]
        print('%s\t%s\t%d\t%.6g\t%.6g\t%.4g\t%s\t%s' % (cfg, s, len(pts), a, q, phi(q),
              '%.6g' % u0[0] if u0 else '-', ','.join('%g:%.4g' % p for p in pts)))
        for x, y in pts:
            bys[x].append(y)
    # the mean peaks over the confinements every seed of the config has
    full = [x for x in sorted(bys) if len(bys[x]) == len(seeds)]
    mp = [(x, sum(bys[x]) / len(bys[x])) for x in full]
    a, q = fit(mp)
    print('%s\tmean\t%d\t%.6g\t%.6g\t%.4g\t%s\t%s' % (cfg, len(mp), a, q, phi(q),
          '%.6g' % mp[0][1] if mp and mp[0][0] == 0 else '-', ','.join('%g:%.4g' % p for p in mp)))
EOF
# The tensile strength: the suite's own direct tension test with glued caps,
# calibrate --predict's (the frozen geometry: its peak is at a strain of
# 1e-4 or less), with a material file of Table 2's factors and the
# configuration's options that have a material key (--model, --joint-elements,
# --friction, --bending, --E --G --Ct --Cs --Cg); a configuration with any
# other option gets no T.  Same seeds, same specimens (calibrate --grains N
# is pack --grains N; 0 pack's box).
if [ "${TENSION:-1}" = 1 ]; then
    for cf in "$@"; do
        name=${cf%%=*} d="$out/${cf%%=*}-tension"
        [ -s "$d/summary.txt" ] && continue
        mkdir -p "$d"
        mat=$(printf '%s' "${cf#*=}" | tr '@' '\n' | awk 'NF' | awk '
            /^--/ { k = substr($0, 3); gsub(/-/, "_", k); next }
            { v[k] = $0; order[++n] = k }
            END { ok["model"]; ok["joint_elements"]; ok["friction"]; ok["bending"]
                  split("E G Ct Cs Cg", t, " "); def["E"] = 200; def["G"] = 400
                  def["Ct"] = 10; def["Cs"] = 20; def["Cg"] = 80
                  for (i = 1; i <= 5; i++) ok[t[i]]
                  for (i = 1; i <= n; i++) if (!(order[i] in ok)) { print "BAD " order[i]; exit }
                  print "demrock-material 1"
                  for (i = 1; i <= 5; i++) print t[i], (t[i] in v) ? v[t[i]] : def[t[i]]
                  for (i = 1; i <= n; i++) if (!(order[i] in def)) print order[i], v[order[i]] }')
        case $mat in BAD*) echo "$name: no material key for ${mat#BAD }: no tension test" >&2; continue ;; esac
        printf '%s\n' "$mat" >"$d/material.txt"
        # shellcheck disable=SC2086
        "$bin/calibrate" --predict "$d/material.txt" --seeds "$(printf '%s\n' $seeds | paste -sd,)" \
            --grains "$grains" --out "$d/tables" >"$d/summary.txt" 2>"$d/stderr" ||
            echo "$name: calibrate exit $?" >&2
    done
fi
# summary.tsv: per configuration the UCS (the updated geometry's peak at S =
# 0), T, the ratios, the envelopes, the seeds with q > 1 and the verdicts.
/usr/bin/python3 "$(dirname "$0")/study-fjphi-summary.py" "$out" "$seeds" "$@" >"$out/summary.tsv"
cat "$out/runs.tsv" "$out/envelope.tsv" "$out/summary.tsv"
