#!/bin/bash
# SPDX-License-Identifier: GPL-2.0-or-later
# The shear band of study-large.sh runs (docs/MODEL-boundaries.md):
# for every seed folder of every DIR (one configuration each), the permeability
# of its frames (flow) and its crack statistics (crack-stats: the band's angle,
# width, fraction, slip ratio, significance and class), then one row per seed
# with the issue's verdicts:
#   band   band_class is "band", the band at 15-45 deg to the load axis, at most
#          6 grain diameters wide, with at least 60 % of the post-peak cracks;
#   slip   band_slip_ratio > 2;
#   F3     k_yy rises by at least 0.1 k0 from its pre-peak minimum to the last event.
# Usage: study-band.sh OUT_TSV DIR [DIR ...]   (a DIR's name is its configuration's label)
# Environment: BIN (the tools, default ./bin), JOBS (seeds at once, 2).
set -uo pipefail
out=${1:?usage: study-band.sh OUT_TSV DIR [DIR ...]}
shift
[ $# -gt 0 ] || { echo "usage: study-band.sh OUT_TSV DIR [DIR ...]" >&2; exit 2; }
bin=${BIN:-$(cd "$(dirname "$0")/.." && pwd)/bin}
jobs=${JOBS:-2}
one() {
    local d=$1
    [ -s "$d/r.dem" ] && [ -s "$d/rc" ] || return 0 # a finished run only
    [ -s "$d/band.stats" ] && return 0
    "$bin/flow" "$d/r.dem" >"$d/f.dem" 2>"$d/flow.err" &&
        "$bin/crack-stats" --out "$d/cs" --stats "$d/f.dem" 2>"$d/band.part" &&
        mv "$d/band.part" "$d/band.stats"
    rm -f "$d/f.dem"
}
export -f one
export bin
for dir; do ls -d "$dir"/seed-* 2>/dev/null; done | xargs -r -P "$jobs" -I{} bash -c 'one {}'
{
    printf 'config\tseed\trc\tstrain_ratio\tband_angle\tband_width_d\tband_fraction\tband_slip_ratio\tband_p_value\tband_crosses\tband_class\tkyy_rise\tkxx_rise\tkyy_last\tkxx_last\tband\tslip\tF3\n'
    for dir; do
        label=$(basename "$dir")
        for d in "$dir"/seed-*; do
            [ -s "$d/band.stats" ] || continue
            st() { awk -F'\t' -v k="$1" '$1==k{print $2; exit}' "$d/band.stats"; }
            # the mean grain diameter: the side strips start 3 diameters out (docs/MODEL-cracks.md)
            diam=$(awk -v f="$(st band_side_from)" 'BEGIN { print f / 3 }')
            awk -F'\t' -v cfg="$label" -v seed="${d##*seed-}" -v rc="$(cat "$d/rc" 2>/dev/null)" \
                -v ang="$(st band_angle)" -v w="$(st band_width)" -v fr="$(st band_fraction)" \
                -v sr="$(st band_slip_ratio)" -v p="$(st band_p_value)" -v cr="$(st band_crosses)" \
                -v cls="$(st band_class)" -v dm="${diam:-0.5}" '
                NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
                { n++; s[n] = $c["axial_stress"]; e[n] = $c["axial_strain"]
                  ky[n] = $c["kyy_rel"]; kx[n] = $c["kxx_rel"]; if (s[n] > pk) { pk = s[n]; ip = n } }
                END {
                    my = 1e300; mx = 1e300
                    for (i = 1; i <= ip; i++) { if (ky[i] < my) my = ky[i]; if (kx[i] < mx) mx = kx[i] }
                    ry = ky[n] - my; rx = kx[n] - mx; ratio = e[ip] > 0 ? e[n] / e[ip] : 0
                    wd = w / dm
                    band = cls == "band" && ang >= 15 && ang <= 45 && wd <= 6 && fr >= 0.6
                    printf "%s\t%s\t%s\t%.3f\t%.2f\t%.2f\t%.3f\t%.3g\t%.3g\t%s\t%s\t%.4f\t%.4f\t%.4f\t%.4f\t%s\t%s\t%s\n",
                        cfg, seed, rc, ratio, ang, wd, fr, sr, p, cr, cls, ry, rx, ky[n], kx[n],
                        band ? "holds" : "fails", (sr > 2 ? "holds" : "fails"), (ry >= 0.1 ? "holds" : "fails")
                }' "$d/cs/curve.tsv"
        done
    done
} >"$out"
column -t -s $'\t' "$out"
