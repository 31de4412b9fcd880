#!/bin/bash
# SPDX-License-Identifier: GPL-2.0-or-later
# Draw the paper's figures (Figs. 7-13, 15, 16) from crack-stats tables with
# the gnuplot scripts in pipelines/figures/, as OUT.png and OUT.pdf (or
# OUT.svg when gnuplot has no pdfcairo), and average several seeds' tables
# into mean / standard-deviation tables for the ensemble figures.
#
#   figures.sh all STATS_DIR OUT_DIR          Figs. 7-12 of one run (crack-stats
#                                             --out STATS_DIR --specimen-at 0,pre:0.75,peak,last)
#   figures.sh fig09 OUT DIR [DIR ...]        load, k/k0, crack counts; several DIRs:
#                                             mean and spread over seeds
#   figures.sh fig11 OUT STATS_DIR            Fig. 11 alone (the last specimen table)
#   figures.sh fig13 OUT LABEL=DIR[,DIR...] ...   k/k0 against axial strain per case
#   figures.sh fig15 OUT LABEL=DIR[,DIR...] ...   k reduction against load / peak (pre-peak)
#   figures.sh fig12 OUT DIR [DIR ...]           crack and interface roses, seeds pooled
#   figures.sh fig16 OUT LABEL=DIR[,DIR...] LABEL=DIR[,DIR...]
#                                             crack roses of two cases, seeds pooled
#   figures.sh size-effect OUT SIZE_EFFECT.tsv   the claims against the specimen size
#                                             (report.py --size-effect's table)
#   figures.sh paths-k OUT XCOL XLABEL TITLE LABEL=DIR[,DIR...] ...
#                                             stress paths: k/k0 against XCOL of the envelope
#   figures.sh stress-strain OUT TITLE LABEL=DIR|TABLE ...   axial stress against strain
#                                             (DIR/curve.tsv, or TABLE.tsv of the same columns),
#                                             and the volumetric strain beside it when the
#                                             tables have it (OUT_dilatancy.tsv)
#   figures.sh envelope OUT TABLE SIGMA_C Q PHI COHESION   peak stress against confinement
#   figures.sh ratio OUT TABLE                   k reduction and k at peak against the ratio
#   figures.sh mean XCOL NBIN PREPEAK OUT_CURVE OUT_COUNTS CURVE.tsv ...
#                                             the averaging step alone
# Environment: GNUPLOT (default gnuplot), FIG_VECTOR (pdf or svg; default pdf
# when available).
#
# Every file (figure or table) is written under a temporary name in its
# folder and renamed onto its final name only when complete, the vector
# file before the PNG: an interrupted run (Ctrl-C, SIGTERM) leaves no
# truncated or empty figure behind, and a PNG implies its vector file
# (make's targets are the PNGs).  gnuplot runs as a child the traps wait
# for and stop, so none is left running.
# Beside each figure: the tables it plots (OUT_*.tsv) and, for Figs. 8, 9
# and 11, OUT_layout.tsv (the PNG's plot box in pixels and its axis ranges)
# for the tests' pixel checks.
set -euo pipefail
# Ctrl-C sends SIGINT to the whole process group: a command substitution's
# child caught by it between its fork and the reset of its traps runs this
# script's trap itself, and the script's own SIGINT can be lost (bash 5.2:
# the figures were then all drawn, or bash reported a parse error in the
# trap).  So the work runs in a worker of its own session, which no
# terminal signal reaches, and this process only waits for it: on SIGINT,
# SIGTERM or SIGHUP it stops the worker with SIGTERM (whose trap below
# stops gnuplot and removes the temporaries), waits for it, and dies of
# the signal it got.
if [ -z "${DEM_FIGURES_WORKER:-}" ]; then
    # (a child of a shell without job control is no group leader: setsid
    # makes it a session's leader and execs, without a fork of its own)
    DEM_FIGURES_WORKER=1 setsid -w bash "$0" "$@" &
    worker=$!
    for sig in INT TERM HUP; do
        # (set -e: the worker's status would end this trap at the wait)
        trap "kill -TERM $worker 2>/dev/null || true; wait $worker 2>/dev/null || true
              trap - $sig EXIT; kill -$sig \$\$" $sig
    done
    rc=0
    wait "$worker" || rc=$?
    exit "$rc"
fi
HERE=$(cd "$(dirname "$0")" && pwd)
G="$HERE/figures"
GNUPLOT=${GNUPLOT:-gnuplot}
me=figures.sh
die() { echo "$me: $*" >&2; exit 1; }
usage() { echo "usage:" >&2; sed -n '/^#   figures.sh/,/^# Environment/p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }

# --- atomic outputs
tmps=()
child=
# tmp_of FINAL: T = a temporary name beside FINAL with FINAL's extension
# (gnuplot chooses its terminal from it), removed on exit unless renamed
tmp_of() {
    local d=${1%/*} b=${1##*/}
    [ "$d" = "$1" ] && d=.
    T="$d/.${b%.*}.tmp$$.${b##*.}"
    tmps+=("$T")
}
cleanup() {
    if [ -n "$child" ]; then kill -TERM "$child" 2>/dev/null || true; wait "$child" 2>/dev/null || true; child=; fi
    [ ${#tmps[@]} -eq 0 ] || rm -f "${tmps[@]}"
}
on_signal() { # stop gnuplot, remove the temporaries, die of the same signal
    trap - "$1" EXIT
    cleanup
    kill -"$1" $$
}
trap cleanup EXIT
for sig in INT TERM HUP; do trap "on_signal $sig" $sig; done
# gp ARGS...: gnuplot as a background child in a session of its own: a
# signal reaches the trap at once (bash waits for a foreground child
# first), the trap stops gnuplot with SIGTERM, and the terminal's SIGINT
# does not reach gnuplot, whose own Ctrl-C handler, entered in the middle
# of a cairo page, aborts on an assertion or deadlocks.
gp() {
    local rc=0
    setsid -w "$GNUPLOT" "$@" < /dev/null &
    child=$!
    wait "$child" || rc=$?
    child=
    return $rc
}

vector_ext() {
    if [ -n "${FIG_VECTOR:-}" ]; then echo "$FIG_VECTOR"; return; fi
    if "$GNUPLOT" -e 'print GPVAL_TERMINALS' 2>&1 | grep -qw pdfcairo; then echo pdf; else echo svg; fi
}
VECTOR=$(vector_ext)

# plot SCRIPT OUT ARGS...: OUT.png and OUT.<vector> (and OUT_layout.tsv
# when the script writes one)
plot() {
    local script=$1 out=$2; shift 2
    local ext=$VECTOR tp tv tl
    tmp_of "$out.png"; tp=$T
    tmp_of "$out.$ext"; tv=$T
    tmp_of "${out}_layout.tsv"; tl=$T
    gp -e "layout='$tl'" -c "$G/$script" "$tp" "$@" || die "gnuplot $script failed for $out.png"
    [ -s "$tp" ] || die "gnuplot $script wrote no $out.png"
    gp -c "$G/$script" "$tv" "$@" || die "gnuplot $script failed for $out.$ext"
    [ -s "$tv" ] || die "gnuplot $script wrote no $out.$ext"
    # cairo stamps PDFs with the time (Debian 12's ignores SOURCE_DATE_EPOCH):
    # blank it with the same number of bytes, so the xref table stays valid
    # and the same tables give the same file.
    if [ "$ext" = pdf ]; then
        perl -pi -e 's{/CreationDate \(D:([0-9]+)Z\)}{"/CreationDate (D:" . ("0" x length($1)) . "Z)"}ge' "$tv"
    fi
    if [ -s "$tl" ]; then mv -f "$tl" "${out}_layout.tsv"; fi
    mv -f "$tv" "$out.$ext"
    mv -f "$tp" "$out.png"
}

need() { for f in "$@"; do [ -s "$f" ] || die "missing table $f (run crack-stats --out first)"; done; }

# Averaging over seeds.  Each curve.tsv (one row per event, the critical
# state of the event) is reduced to its loading envelope, the rows that set
# a new largest XCOL (a snap-back, where XCOL falls after an event, is not a
# state the envelope passes through), and its values are interpolated
# linearly along the envelope at the grid points 0, w, 2w, .. XMAX (NBIN
# intervals, XMAX the largest value over all runs).  A run counts at a grid
# point up to the end of its envelope; the curve table holds, per point,
# the number of runs n averaged and their mean and sample standard
# deviation, and stops where fewer than half of the runs remain.  Crack
# counts per bin (NBIN bins on the same range) and mode are counted from
# all rows (Fig. 9b).  PREPEAK=1 keeps only the rows up to each run's
# first load_rel = 1 (the peak).
mean_tables() {
    local xcol=$1 nbin=$2 prepeak=$3 out_curve=$4 out_counts=$5; shift 5
    [ $# -ge 1 ] || die "mean: no curve tables"
    need "$@"
    local tc tn
    tmp_of "$out_curve"; tc=$T
    tmp_of "$out_counts"; tn=$T
    awk -F'\t' -v OFS='\t' -v xcol="$xcol" -v nbin="$nbin" -v prepeak="$prepeak" \
        -v out_curve="$tc" -v out_counts="$tn" '
    FNR == 1 {
        run++; done = 0; ne[run] = 0
        for (i = 1; i <= NF; i++) h[$i] = i
        if (!(xcol in h)) { print "figures.sh: " FILENAME ": no column " xcol > "/dev/stderr"; exit 1 }
        next
    }
    done { next }
    {
        n[run]++; k = n[run]
        x[run, k] = $h[xcol] + 0
        m[run, k] = $h["mode"]
        if (x[run, k] > xmax) xmax = x[run, k]
        if (ne[run] == 0 || x[run, k] > ex[run, ne[run]]) {   # a new largest x: on the envelope
            e = ++ne[run]; ex[run, e] = x[run, k]
            ev[run, e, 1] = $h["load_rel"]; ev[run, e, 2] = $h["kyy_rel"]; ev[run, e, 3] = $h["kxx_rel"]
        }
        if (prepeak && $h["load_rel"] + 0 >= 1) done = 1
    }
    END {
        if (!(xmax > 0)) { print "figures.sh: the largest " xcol " is not > 0" > "/dev/stderr"; exit 1 }
        w = xmax / nbin
        print "x", "n", "load_rel", "load_rel_sd", "kyy_rel", "kyy_rel_sd", "kxx_rel", "kxx_rel_sd" > out_curve
        print "x_lo", "x_hi", "x", "n", "tensile", "tensile_sd", "shear", "shear_sd", "grain", "grain_sd", "total", "total_sd" > out_counts
        for (r = 1; r <= run; r++) {
            p[r] = 1
            for (k = 1; k <= n[r]; k++) {
                b = int(x[r, k] / w); if (b >= nbin) b = nbin - 1; if (b < 0) b = 0
                if (m[r, k] != "none") cnt[r, b, m[r, k]]++
            }
        }
        for (g = 0; g <= nbin; g++) {
            xg = g < nbin ? g * w : xmax; nr = 0
            for (j = 1; j <= 3; j++) { sum[j] = 0; sq[j] = 0; nn[j] = 0 }
            for (r = 1; r <= run; r++) {
                if (ne[r] == 0 || xg > ex[r, ne[r]]) continue   # beyond the end of this run
                nr++
                while (p[r] < ne[r] && ex[r, p[r] + 1] < xg) p[r]++
                i0 = p[r]; i1 = p[r] < ne[r] ? p[r] + 1 : p[r]
                t = (i1 > i0 && ex[r, i1] > ex[r, i0]) ? (xg - ex[r, i0]) / (ex[r, i1] - ex[r, i0]) : 0
                if (t < 0) t = 0
                for (j = 1; j <= 3; j++) {
                    if (ev[r, i0, j] == "" || ev[r, i1, j] == "") continue
                    val = ev[r, i0, j] + t * (ev[r, i1, j] - ev[r, i0, j])
                    sum[j] += val; sq[j] += val^2; nn[j]++
                }
            }
            if (2 * nr < run) break        # fewer than half of the runs reach this point
            line = sprintf("%.9g", xg) OFS nr
            for (j = 1; j <= 3; j++) {
                if (nn[j] == 0) { line = line OFS "" OFS ""; continue }
                mu = sum[j] / nn[j]; var = nn[j] > 1 ? (sq[j] - nn[j] * mu^2) / (nn[j] - 1) : 0
                line = line OFS sprintf("%.9g", mu) OFS sprintf("%.9g", var > 0 ? sqrt(var) : 0)
            }
            print line > out_curve
        }
        split("tensile shear grain", modes, " ")
        for (b = 0; b < nbin; b++) {
            cl = sprintf("%.9g\t%.9g\t%.9g\t%d", b * w, (b + 1) * w, (b + 0.5) * w, run)
            for (t = 1; t <= 4; t++) {
                cs = 0; cq = 0
                for (r = 1; r <= run; r++) {
                    val = t < 4 ? cnt[r, b, modes[t]] + 0 : cnt[r, b, "tensile"] + cnt[r, b, "shear"] + cnt[r, b, "grain"]
                    cs += val; cq += val^2
                }
                mu = cs / run; var = run > 1 ? (cq - run * mu^2) / (run - 1) : 0
                cl = cl OFS sprintf("%.9g", mu) OFS sprintf("%.9g", var > 0 ? sqrt(var) : 0)
            }
            print cl > out_counts
        }
    }' "$@"
    mv -f "$tc" "$out_curve"
    mv -f "$tn" "$out_counts"
}

# states_table CURVE OUT_STATES OUT_ENVELOPE: the critical states of one run
# (Fig. 9a): every event's axial strain, load / peak and k/k0, with the
# flags envelope (the event sets a new largest strain: the loading
# envelope; the others are snap-backs of the saw-tooth) and peak (the
# first load_rel = 1), and the axial stress (empty when the curve has no
# such column); OUT_ENVELOPE holds the envelope rows alone.
states_table() {
    local curve=$1 out=$2 env=$3 ts te
    need "$curve"
    tmp_of "$out"; ts=$T
    tmp_of "$env"; te=$T
    awk -F'\t' -v OFS='\t' -v out="$ts" -v env="$te" '
    FNR == 1 { for (i = 1; i <= NF; i++) h[$i] = i
               head = "event" OFS "axial_strain" OFS "load_rel" OFS "kyy_rel" OFS "kxx_rel" OFS "envelope" OFS "peak" OFS "axial_stress"
               print head > out; print head > env; next }
    {   e = (NR == 2 || $h["axial_strain"] + 0 > top); if (e) top = $h["axial_strain"] + 0
        pk = !seen && $h["load_rel"] + 0 >= 1; if (pk) seen = 1
        line = $h["event"] OFS $h["axial_strain"] OFS $h["load_rel"] OFS $h["kyy_rel"] OFS $h["kxx_rel"] OFS e OFS pk
        print line OFS ("axial_stress" in h ? $h["axial_stress"] : "") > out
        if (e) print line OFS ("axial_stress" in h ? $h["axial_stress"] : "") > env }' "$curve"
    mv -f "$ts" "$out"
    mv -f "$te" "$env"
}

# panel_table CURVE STATES OUT: what Fig. 9a of one run plots, as key / value
# rows.  confinement: the lateral stress when every event holds the same one
# (> 0: a test at constant confinement, the laboratory's), else empty;
# ordinate: axial_stress there (the stress in the stream's units, with the
# confinement named), else load_rel (load / peak); sawtooth: yes when the
# strain fell after an event (a snap-back of the saw-tooth), no when it
# never fell (displacement control; drops of the stress at a fixed strain
# are no snap-back): then the run in event order is the curve, and no
# saw-tooth line or envelope is drawn beside it.
panel_table() {
    local t
    need "$1" "$2"
    tmp_of "$3"; t=$T
    awk -F'\t' -v OFS='\t' -v states="$2" '
    FILENAME != states && FNR == 1 { for (i = 1; i <= NF; i++) h[$i] = i; next }
    FILENAME != states && $h["event"] + 0 > 0 {
        if (!("lateral_stress" in h)) { varies = 1; next }
        l = $h["lateral_stress"] + 0
        if (!n++) l0 = l
        else if ((l - l0) ^ 2 > 1e-18 * l0 ^ 2) varies = 1 }
    FILENAME == states && FNR > 1 { e = $2 + 0; if (FNR > 2 && e < top) snap = 1; if (FNR == 2 || e > top) top = e }
    END {
        conf = (!varies && n > 0 && l0 > 0) ? l0 : ""
        print "key", "value"
        print "confinement", conf
        print "ordinate", conf != "" ? "axial_stress" : "load_rel"
        print "sawtooth", snap ? "yes" : "no"
    }' "$1" "$2" > "$t"
    mv -f "$t" "$3"
}

# band_table SUMMARY OUT: the shear band crack-stats found (Fig. 11) and
# whether it is one by the F6 test of pipelines/report.py (band_class band,
# at F6_LO..F6_HI degrees to the load axis): key / value rows band_angle,
# band_cracks, localization, class (crack-stats' band_class; "" in tables
# from before it), inclined (yes / no / none) and title, the figure's
# title, which names the class when the densest strip is not a band: a
# split, a partial band, one whose kinematics are undetermined, or not
# significant.  Tables without band_class: the angle test alone.
F6_LO=15 F6_HI=75
band_table() {
    local t
    need "$1"
    tmp_of "$2"; t=$T
    awk -F'\t' -v OFS='\t' -v lo=$F6_LO -v hi=$F6_HI '
    { v[$1] = $2; if ($1 == "band_class") has_class = 1 }
    END {
        a = v["band_angle"]; n = v["band_cracks"] + 0; loc = v["localization"]; c = v["band_class"]
        strip = sprintf("the densest strip\n(%d post-peak cracks, %.1f° to the load)", n, a)
        if (a == "" || a == "n/a") {
            inc = "none"; title = "no shear band found"
        } else if (has_class && c == "split") {
            inc = "no"; title = "no shear band: " strip " is an axial split:\nits sides open more than they slide"
        } else if (has_class && c == "partial") {
            inc = "no"; title = "no shear band: " strip " is a partial band:\nit does not cross the specimen"
        } else if (has_class && c == "undetermined") {
            inc = "no"; title = "band or split? " strip ":\nno frames with displacements to tell"
        } else if (has_class && c != "band") {
            inc = "none"; title = "no shear band: " strip " is not\nsignificant (band class " c ")"
        } else if (a + 0 >= lo && a + 0 <= hi) {
            inc = "yes"
            title = sprintf("shear band at %.1f° to the maximum load,\nlocalization %.2f (%d post-peak cracks)", a, loc, n)
        } else {
            inc = "no"
            title = sprintf("no inclined shear band: the densest strip\n(%d post-peak cracks) lies at %.1f° to the load,\noutside the F6 test'"'"'s %d-%d°", n, a, lo, hi)
        }
        print "key", "value"
        print "band_angle", a; print "band_cracks", n; print "localization", loc
        print "f6_range", lo "-" hi; print "class", c; print "inclined", inc
        gsub(/\n/, "\\n", title); print "title", title
    }' "$1" > "$t"
    mv -f "$t" "$2"
}

# geometry_of STATS_DIR: "deformed" when the run was on the updated
# geometry (load-step writes the stat geometry_updates only with
# --geometry updated: docs/MODEL-large.md, Records), else "packed".
geometry_of() {
    if [ -f "$1/load-step.stats" ] && awk -F'\t' '$1=="geometry_updates"{f=1} END{exit !f}' "$1/load-step.stats"; then
        echo deformed
    else
        echo packed
    fi
}

# deformed_tables STATS_DIR NAME OUT_PREFIX: the grains and cracks of the
# specimen table NAME at their deformed positions, OUT_PREFIX_grains.tsv
# (id x y r, x = packed x + ux of the frame) and OUT_PREFIX_cracks.tsv (the
# cracks table's columns, x, y, x0, y0 moved by the mean displacement of
# the bond's two grains, or of the grain of a grain fracture): Fig. 10 of
# a run on the updated geometry, whose displacements are large.
deformed_tables() {
    local dir=$1 name=$2 out=$3 gf cf tg tc
    gf=$dir/$(awk -F'\t' -v t="$name" '$1==t{print $7; exit}' "$dir/specimen_index.tsv")
    cf=$dir/$(awk -F'\t' -v t="$name" '$1==t{print $8; exit}' "$dir/specimen_index.tsv")
    need "$gf" "$cf" "$dir/bonds.tsv"
    tmp_of "${out}_grains.tsv"; tg=$T
    tmp_of "${out}_cracks.tsv"; tc=$T
    awk -F'\t' -v OFS='\t' -v CONVFMT=%.12g -v OFMT=%.12g -v og="$tg" -v oc="$tc" '
    FNR == 1 { f++; delete h; for (i = 1; i <= NF; i++) h[$i] = i
               if (f == 1) print "id", "x", "y", "r" > og
               if (f == 3) print > oc
               next }
    f == 1 { id = $h["id"]; ux[id] = $h["ux"]; uy[id] = $h["uy"]
             print id, $h["x"] + $h["ux"], $h["y"] + $h["uy"], $h["r"] > og; next }
    f == 2 { ba[$h["id"]] = $h["a"]; bb[$h["id"]] = $h["b"]; next }
    f == 3 { e = $h["element"]
             if ($h["mode"] == 3) { dx = ux[e]; dy = uy[e] }
             else if (bb[e] >= 0) { dx = (ux[ba[e]] + ux[bb[e]]) / 2; dy = (uy[ba[e]] + uy[bb[e]]) / 2 }
             else { dx = ux[ba[e]]; dy = uy[ba[e]] }
             $h["x"] += dx; $h["y"] += dy; $h["x0"] += dx; $h["y0"] += dy
             print > oc }' "$gf" "$dir/bonds.tsv" "$cf"
    mv -f "$tg" "${out}_grains.tsv"
    mv -f "$tc" "${out}_cracks.tsv"
}

# fig10 OUT STATS_DIR NAME...: Fig. 10, the grains at their deformed
# positions on a run of the updated geometry (tables OUT_<j>_grains.tsv,
# OUT_<j>_cracks.tsv per panel j), at their packed ones otherwise
fig10() {
    local out=$1 dir=$2 j=0 name; shift 2
    if [ "$(geometry_of "$dir")" = deformed ]; then
        for name in "$@"; do j=$((j + 1)); deformed_tables "$dir" "$name" "${out}_$j"; done
        plot fig10.gp "$out" "$dir" "deformed:$out" "$@"
    else
        plot fig10.gp "$out" "$dir" packed "$@"
    fi
}

# dilatancy_table OUT "LABEL ..." CURVE...: per curve (crack-stats
# curve.tsv, compaction positive) the largest volumetric strain, the axial
# strain where it is reached (the reversal of the volumetric strain) and the
# last one; dilatancy = largest - last, > 0 when the specimen expanded
# after the reversal (the volumetric panel of the stress-strain figure).
dilatancy_table() {
    local final=$1 labels=$2 t; shift 2
    tmp_of "$final"; t=$T
    awk -F'\t' -v OFS='\t' -v labels="$labels" '
    BEGIN { split(labels, lab, " "); print "label", "largest_volumetric_strain", "axial_strain_at_largest", "last_volumetric_strain", "last_axial_strain", "dilatancy" }
    FNR == 1 { if (k) out(); k++; for (i = 1; i <= NF; i++) h[$i] = i; n = 0; next }
    { v = $h["volumetric_strain"] + 0; a = $h["axial_strain"] + 0
      if (!n++ || v > vmax) { vmax = v; amax = a }
      vlast = v; alast = a }
    function out() { printf "%s\t%.9g\t%.9g\t%.9g\t%.9g\t%.9g\n", lab[k], vmax, amax, vlast, alast, vmax - vlast }
    END { if (k) out() }' "$@" > "$t"
    mv -f "$t" "$final"
}

# pool_roses OUT ROSE.tsv...: the orientation histograms of several seeds
# pooled into one (counts summed per bin; fractions and their sqrt(n)/N
# errors recomputed from the pooled counts), same columns as rose.tsv.
pool_roses() {
    local final=$1 out; shift
    need "$@"
    tmp_of "$final"; out=$T
    awk -F'\t' -v OFS='\t' -v out="$out" '
    FNR == 1 { for (i = 1; i <= NF; i++) h[$i] = i; if (NR == 1) header = $0; next }
    {   b = $h["bin"]; lo[b] = $h["angle_lo"]; hi[b] = $h["angle_hi"]; mid[b] = $h["angle_mid"]
        if (b + 1 > nb) nb = b + 1
        split("cracks tensile shear grain prepeak postpeak interfaces", cols, " ")
        for (k in cols) sum[b, cols[k]] += $h[cols[k]]
        ncr += $h["cracks"]; nif += $h["interfaces"] }
    END {
        print header > out
        for (b = 0; b < nb; b++) {
            c = sum[b, "cracks"]; f = sum[b, "interfaces"]
            print b, lo[b], hi[b], mid[b], c, sqrt(c), ncr ? c / ncr : 0, ncr ? sqrt(c) / ncr : 0,
                  sum[b, "tensile"], sum[b, "shear"], sum[b, "grain"], sum[b, "prepeak"],
                  sum[b, "postpeak"], f, sqrt(f), nif ? f / nif : 0, nif ? sqrt(f) / nif : 0 > out
        }
    }' "$@"
    mv -f "$out" "$final"
}
# roses_of LABEL=DIR[,DIR...] OUT_TSV: the pooled rose of the dirs
roses_of() { local IFS=, dirs=() d; for d in $1; do dirs+=("$d/rose.tsv"); done; pool_roses "$2" "${dirs[@]}"; }

# label=dir1,dir2 -> the curve tables of the dirs
curves_of() { local IFS=,; for d in $1; do printf '%s/curve.tsv\n' "$d"; done; }

# fig11 OUT STATS_DIR: Fig. 11 with the title of band_table
fig11() {
    band_table "$2/summary.tsv" "${1}_band.tsv"
    local title
    title=$(awk -F'\t' '$1=="title"{print $2}' "${1}_band.tsv"); title=${title//\\n/$'\n'}
    plot fig11.gp "$1" "$2" last "$title"
}

cmd=${1:-}; [ -n "$cmd" ] || usage; shift
case $cmd in
all)
    [ $# -eq 2 ] || usage
    S=$1 O=$2; mkdir -p "$O"
    need "$S/summary.tsv" "$S/curve.tsv" "$S/bonds.tsv" "$S/specimen_index.tsv" "$S/rose.tsv"
    for tok in 0 pre:0.75 peak last; do
        awk -F'\t' -v t="$tok" '$1==t{f=1} END{exit !f}' "$S/specimen_index.tsv" ||
            die "$S/specimen_index.tsv has no '$tok' (run crack-stats --specimen-at 0,pre:0.75,peak,last)"
    done
    plot fig07.gp "$O/fig07" "$S" 0
    plot fig08.gp "$O/fig08" "$S"
    mean_tables axial_strain 50 0 "$O/fig09_curve.tsv" "$O/fig09_counts.tsv" "$S/curve.tsv"
    states_table "$S/curve.tsv" "$O/fig09_states.tsv" "$O/fig09_envelope.tsv"
    panel_table "$S/curve.tsv" "$O/fig09_states.tsv" "$O/fig09_panel.tsv"
    plot fig09.gp "$O/fig09" "$O/fig09_counts.tsv" run "$O/fig09_states.tsv" "$O/fig09_envelope.tsv" "$O/fig09_panel.tsv"
    fig10 "$O/fig10" "$S" pre:0.75 peak last
    fig11 "$O/fig11" "$S"
    plot fig12.gp "$O/fig12" "$S/rose.tsv"
    ;;
fig11)
    [ $# -eq 2 ] || usage
    need "$2/summary.tsv" "$2/specimen_index.tsv" "$2/density.tsv" "$2/band.tsv"
    fig11 "$1" "$2"
    ;;
fig09)
    [ $# -ge 2 ] || usage
    out=$1; shift
    curves=(); for d in "$@"; do curves+=("$d/curve.tsv"); done
    mean_tables axial_strain 50 0 "${out}_curve.tsv" "${out}_counts.tsv" "${curves[@]}"
    if [ ${#curves[@]} -eq 1 ]; then
        states_table "${curves[0]}" "${out}_states.tsv" "${out}_envelope.tsv"
        panel_table "${curves[0]}" "${out}_states.tsv" "${out}_panel.tsv"
        plot fig09.gp "$out" "${out}_counts.tsv" run "${out}_states.tsv" "${out}_envelope.tsv" "${out}_panel.tsv"
    else
        plot fig09.gp "$out" "${out}_counts.tsv" mean "${out}_curve.tsv" "${curves[@]}"
    fi
    ;;
fig13 | fig15)
    [ $# -ge 2 ] || usage
    out=$1; shift
    args=(); i=0
    for spec in "$@"; do
        [[ $spec == *=* ]] || die "$cmd: '$spec' is not LABEL=DIR[,DIR...]"
        label=${spec%=*} dirs=${spec##*=}; i=$((i + 1))
        mapfile -t cs < <(curves_of "$dirs")
        if [ "$cmd" = fig13 ]; then
            mean_tables axial_strain 40 0 "${out}_$i.tsv" "${out}_${i}_counts.tsv" "${cs[@]}"
        else
            mean_tables load_rel 20 1 "${out}_$i.tsv" "${out}_${i}_counts.tsv" "${cs[@]}"
        fi
        if [ "$cmd" = fig15 ]; then label="$label (${#cs[@]} seed$([ ${#cs[@]} -eq 1 ] || echo s))"; fi
        args+=("$label" "${out}_$i.tsv")
    done
    plot "$cmd.gp" "$out" "${args[@]}"
    ;;
fig12)
    [ $# -ge 2 ] || usage
    out=$1; shift
    roses=(); for d in "$@"; do roses+=("$d/rose.tsv"); done
    pool_roses "${out}_rose.tsv" "${roses[@]}"
    plot fig12.gp "$out" "${out}_rose.tsv"
    ;;
fig16)
    [ $# -eq 3 ] || usage
    out=$1 a=$2 b=$3
    [[ $a == *=* && $b == *=* ]] || die "fig16: give LABEL=DIR[,DIR...] LABEL=DIR[,DIR...]"
    roses_of "${a#*=}" "${out}_a.tsv"
    roses_of "${b#*=}" "${out}_b.tsv"
    plot fig16.gp "$out" "${out}_a.tsv" "${a%%=*}" "${out}_b.tsv" "${b%%=*}"
    ;;
size-effect)
    [ $# -eq 2 ] || usage
    need "$2"
    plot size-effect.gp "$1" "$2"
    ;;
paths-k)
    [ $# -ge 5 ] || usage
    out=$1 xcol=$2 xlabel=$3 title=$4; shift 4
    labels= tables= i=0
    for spec in "$@"; do
        [[ $spec == *=* ]] || die "$cmd: '$spec' is not LABEL=DIR[,DIR...]"
        label=${spec%=*} dirs=${spec##*=}; i=$((i + 1))
        mapfile -t cs < <(curves_of "$dirs")
        mean_tables "$xcol" 40 0 "${out}_$i.tsv" "${out}_${i}_counts.tsv" "${cs[@]}"
        [[ $label != *" "* && $out != *" "* ]] || die "$cmd: no spaces in labels or paths ('$label')"
        labels+="${labels:+ }$label"; tables+="${tables:+ }${out}_$i.tsv"
    done
    plot paths_k.gp "$out" "$xlabel" "$title" "$labels" "$tables"
    ;;
stress-strain)
    [ $# -ge 3 ] || usage
    out=$1 title=$2; shift 2
    labels= curves=
    for spec in "$@"; do
        [[ $spec == *=* ]] || die "$cmd: '$spec' is not LABEL=DIR"
        label=${spec%=*} dir=${spec##*=}
        t=$dir/curve.tsv; [ -d "$dir" ] || t=$dir.tsv   # a run folder, or a table of the same columns
        need "$t"
        [[ $label != *" "* && $t != *" "* ]] || die "$cmd: no spaces in labels or paths ('$label')"
        labels+="${labels:+ }$label"; curves+="${curves:+ }$t"
    done
    # the volumetric strain beside it, when every curve has one (crack-stats
    # curve.tsv does; the lab path's path-curve.tsv does not)
    vol=volumetric
    for t in $curves; do head -1 "$t" | tr '\t' '\n' | grep -qx volumetric_strain || vol=; done
    [ -z "$vol" ] || dilatancy_table "${out}_dilatancy.tsv" "$labels" $curves
    plot stress_strain.gp "$out" "$title" "$labels" "$curves" $vol
    ;;
envelope)
    [ $# -eq 6 ] || usage
    need "$2"
    plot envelope.gp "$@"
    ;;
ratio)
    [ $# -eq 2 ] || usage
    need "$2"
    plot ratio.gp "$@"
    ;;
mean)
    [ $# -ge 6 ] || usage
    mean_tables "$@"
    ;;
*) usage ;;
esac
