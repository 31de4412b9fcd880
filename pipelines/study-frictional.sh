#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-2.0-or-later
# The frictional model against the paper's rules on the biaxial 4:1 case
# (Table 2; the pack / cement / assemble arguments of `make paper`'s
# biaxial scene, pipelines/experiments.mk), per seed, with the acceptance
# points (docs/MODEL-frictional.md, "The frictional model"):
#   soft   the load falls below 0.5 x peak before 2 x the strain at the
#          peak, and no later event exceeds 0.8 x peak up to 5 x that
#          strain (or the end: collapse, or the post-peak stop); the fall
#          is any event with that property (a saw-tooth's lone low event
#          followed by a return near the peak is not one)
#   ovl    max_overlap_ratio < 0.05
#   F9     the volumetric strain falls from its maximum by > 5 % of it
#   F3     k_yy/k0 at the last event >= k_yy/k0 at the peak + 0.1 (flow)
#   F4     at least half of the cracks after the peak
#   F6     >= 60 % of the post-peak cracks in a strip 6 mean grain
#          diameters wide at 15-45 deg to the load axis (crack-stats)
#
# usage: pipelines/study-frictional.sh OUT SEEDS GRAINS CONFIG...
#   SEEDS "1 2 3", GRAINS "" (the default 10 x 20 mm box) or N;
#   CONFIG name=assemble-options@load-step-options, e.g.
#     paper=@ paper-stab=@--stability-every 1
#     frictional-stab=--model frictional@--stability-every 1
#     frictional=--model frictional@--stability-every 0   (load-step turns the
#     check on for a frictional stream unless --stability-every is given)
# Writes OUT/<grains>/<config>/seed-S/{assembled,loaded,flowed}.dem, stats
# and crack-stats tables, and OUT/<grains>/<config>.tsv (one row per seed)
# and OUT/table.md (per seed, mean, sd).  Runs under nice, one run at a time
# (the machine has two cores).  Env: BIN (default bin), STOP (load-step stop
# options), PYTHON.
set -euo pipefail
out=$1 seeds=$2 grains=$3
shift 3
BIN=${BIN:-bin}
PYTHON=${PYTHON:-/usr/bin/python3}
STOP=${STOP:---until-post-peak 0.2 --post-peak-window 200 --until-strain 0.05 --events 20000}
TABLE2="--E 200 --G 400 --Ct 10 --Cs 20 --Cg 80"
gdir=${grains:-default}
mkdir -p "$out/$gdir"

for s in $seeds; do
    sd="$out/$gdir/specimen-$s"
    mkdir -p "$sd"
    [ -s "$sd/cemented.dem" ] || "$BIN/pack" --seed "$s" ${grains:+--grains "$grains"} --format binary |
        nice "$BIN/cement" >"$sd/cemented.dem"
done

for cfg in "$@"; do
    name=${cfg%%=*} rest=${cfg#*=}
    aopt=${rest%%@*} lopt=${rest#*@}
    for s in $seeds; do
        d="$out/$gdir/$name/seed-$s"
        mkdir -p "$d"
        [ -s "$d/summary.tsv" ] && continue
        # shellcheck disable=SC2086
        nice "$BIN/assemble" --loading biaxial --ratio 4 $TABLE2 $aopt "$out/$gdir/specimen-$s/cemented.dem" \
            >"$d/assembled.dem"
        t0=$(date +%s.%N)
        rc=0
        # shellcheck disable=SC2086
        /usr/bin/time -f "%U %S" -o "$d/cpu.txt" nice "$BIN/load-step" $STOP --frames-every 0 $lopt \
            --stats "$d/assembled.dem" >"$d/loaded.dem" 2>"$d/load-step.stats" || rc=$?
        t1=$(date +%s.%N)
        [ "$rc" -eq 0 ] || [ "$rc" -eq 3 ] || { echo "$d: load-step exit $rc" >&2; continue; }
        echo "exit_code	$rc" >>"$d/load-step.stats"
        echo "wall_seconds	$(awk -v a="$t0" -v b="$t1" 'BEGIN{print b-a}')" >>"$d/load-step.stats"
        echo "cpu_seconds	$(awk 'END{print $1+$2}' "$d/cpu.txt")" >>"$d/load-step.stats"
        nice "$BIN/flow" "$d/loaded.dem" >"$d/flowed.dem" 2>"$d/flow.stats"
        # the band: 6 mean grain diameters wide
        dmean=$("$BIN/dem-cat" --section grains "$d/flowed.dem" |
            awk -F'\t' 'NR>1 && $4!=""{s+=2*$4; n++} END{printf "%.9g", s/n}')
        bw=$(awk -v d="$dmean" 'BEGIN{printf "%.9g", 6*d}')
        "$BIN/crack-stats" --out "$d" --band-width "$bw" "$d/flowed.dem" 2>/dev/null
        echo "$name seed $s: exit $rc, $(awk -F'\t' '$1=="events"{print $2}' "$d/load-step.stats") events" >&2
    done
done

"$PYTHON" - "$out/$gdir" "$@" <<'EOF'
import sys, os, math, glob
import numpy as np
base = sys.argv[1]
cfgs = [c.split("=", 1)[0] for c in sys.argv[2:]]

def tsv(path):
    with open(path) as f:
        rows = [l.rstrip("\n").split("\t") for l in f if l.strip()]
    h = rows[0]
    return {k: [r[i] for r in rows[1:]] for i, k in enumerate(h)}

def kv(path):
    d = {}
    if os.path.exists(path):
        for l in open(path):
            p = l.rstrip("\n").split("\t")
            if len(p) >= 2:
                d[p[0]] = p[1]
    return d

def num(x):
    try:
        return float(x)
    except ValueError:
        return math.nan

def seed_row(d):
    c = tsv(os.path.join(d, "curve.tsv"))
    st = kv(os.path.join(d, "load-step.stats"))
    sm = kv(os.path.join(d, "summary.tsv"))
    lf = np.array([num(v) for v in c["load_factor"]])
    ea = np.array([num(v) for v in c["axial_strain"]])
    vol = np.array([num(v) for v in c["volumetric_strain"]])
    kyy = np.array([num(v) for v in c["kyy_rel"]])
    mode = c["mode"]
    ip = int(np.nanargmax(lf)); peak = lf[ip]; ep = ea[ip]
    n = len(lf)
    # softening
    # an event after the peak below 0.5 x peak at a strain below 2 x that at
    # the peak after which no event up to 5 x that strain exceeds 0.8 x peak
    # (the first such fall: a saw-tooth's single low event followed by a
    # return near the peak does not count)
    fell = stays = False
    for j in range(ip + 1, n):
        if lf[j] < 0.5 * peak and ea[j] < 2 * ep:
            fell = True
            if all(lf[i] <= 0.8 * peak for i in range(j + 1, n) if ea[i] <= 5 * ep):
                stays = True
                break
    stop = st.get("stop", "?")
    reach = (np.nanmax(ea[ip:]) / ep) if ep > 0 else math.nan
    ended = stop in ("collapse", "post-peak") or reach >= 5
    soft = bool(fell and stays and ended)
    ovl = num(st.get("max_overlap_ratio", "nan"))
    i = int(np.nanargmax(vol))
    f9 = (vol[i] - vol[-1]) / vol[i] if vol[i] > 0 else math.nan
    f3 = kyy[-1] - kyy[ip]
    cracks = [k for k, m in enumerate(mode) if m in ("tensile", "shear", "grain")]
    f4 = sum(1 for k in cracks if k > ip) / len(cracks) if cracks else math.nan
    ang = num(sm.get("band_angle", "nan")); frac = num(sm.get("band_fraction", "nan"))
    f6 = 15 <= ang <= 45 and frac >= 0.6
    return dict(events=n - 1, peak=peak, eps_peak=ep, reach=reach, stop=stop, soft=soft,
                min_post=(np.nanmin(lf[ip:]) / peak), ovl=ovl, f9=f9, f3=f3, f4=f4,
                band_angle=ang, band_frac=frac, f6=f6,
                secs=num(st.get("wall_seconds", "nan")), cpu=num(st.get("cpu_seconds", "nan")),
                exit=st.get("exit_code", "?"),
                stab=int(num(st.get("stability_events", "0")) if st.get("stability_events") else 0))

tests = [("soft", lambda r: r["soft"]), ("ovl<0.05", lambda r: r["ovl"] < 0.05),
         ("F9>0.05", lambda r: r["f9"] > 0.05), ("F3>=0.1", lambda r: r["f3"] >= 0.1),
         ("F4>=0.5", lambda r: r["f4"] >= 0.5), ("F6", lambda r: r["f6"])]
cols = ["events", "stab", "peak", "eps_peak", "reach", "stop", "min_post", "ovl", "f9", "f3", "f4",
        "band_angle", "band_frac", "secs", "cpu"]
md = []
for cfg in cfgs:
    rows = []
    for d in sorted(glob.glob(os.path.join(base, cfg, "seed-*")),
                    key=lambda p: int(p.rsplit("-", 1)[1])):
        if os.path.exists(os.path.join(d, "curve.tsv")):
            rows.append((d.rsplit("-", 1)[1], seed_row(d)))
    with open(os.path.join(base, cfg + ".tsv"), "w") as f:
        f.write("seed\t" + "\t".join(cols + [t for t, _ in tests]) + "\n")
        for s, r in rows:
            f.write(s + "\t" + "\t".join(str(r[c]) for c in cols) + "\t" +
                    "\t".join("yes" if fn(r) else "no" for _, fn in tests) + "\n")
    md.append(f"\n### {cfg} ({os.path.basename(base)}), {len(rows)} seeds\n")
    md.append("| seed | events | peak | strain at peak | post-peak reach (x strain at peak) | stop | "
              "lowest post-peak load / peak | max overlap | F9 fall | F3 k rise | F4 post-peak "
              "cracks | F6 band angle / fraction | points met |")
    md.append("|" + " --- |" * 13)
    for s, r in rows:
        met = [t for t, fn in tests if fn(r)]
        md.append(f"| {s} | {r['events']} | {r['peak']:.1f} | {r['eps_peak']:.4f} | {r['reach']:.2f} | "
                  f"{r['stop']} | {r['min_post']:.2f} | {r['ovl']:.3g} | {r['f9']:.3f} | {r['f3']:.3f} | "
                  f"{r['f4']:.2f} | {r['band_angle']:.0f} / {r['band_frac']:.2f} | "
                  f"{len(met)}: {' '.join(met)} |")
    def ms(key):
        v = np.array([r[key] for _, r in rows], dtype=float)
        v = v[np.isfinite(v)]
        return f"{v.mean():.3g} ± {v.std(ddof=1) if v.size > 1 else 0:.2g}" if v.size else "n/a"
    md.append(f"| mean ± sd | {ms('events')} | {ms('peak')} | {ms('eps_peak')} | {ms('reach')} | | "
              f"{ms('min_post')} | {ms('ovl')} | {ms('f9')} | {ms('f3')} | {ms('f4')} | "
              f"{ms('band_angle')} / {ms('band_frac')} | |")
    md.append("| seeds meeting | " + ", ".join(f"{t}: {sum(1 for _, r in rows if fn(r))}/{len(rows)}"
                                           for t, fn in tests) + " |" + " |" * 12)
    md.append(f"\nwall seconds per run: {ms('secs')}; cpu seconds (user + sys) per run: {ms('cpu')}")
with open(os.path.join(base, "table.md"), "w") as f:
    f.write("\n".join(md) + "\n")
print("\n".join(md))
EOF
