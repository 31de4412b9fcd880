#!/usr/bin/python3
# SPDX-License-Identifier: GPL-2.0-or-later
"""Ensemble tables and results/REPORT.md from the per-seed tables.

Reads results/<case>/seed-*/curve.tsv and the *.stats files written by the
tools, writes results/<case>/ensemble.tsv (mean and spread of the curves on a
common grid) and results/<case>/summary.tsv (per-seed numbers), and puts every
claim of the paper (F1-F10) beside the measured number, from the ensemble.
Nothing here is typed by hand: rerun it and the report follows the tables.

usage: report.py RESULTS_DIR            (writes RESULTS_DIR/REPORT.md)
       report.py --ensemble CASE_DIR    (only the ensemble tables of one case)
"""
import glob
import math
import os
import sys

import numpy as np


def read_tsv(path):
    with open(path) as f:
        lines = [l.rstrip("\n") for l in f if l.strip() and not l.startswith("#")]
    if not lines:
        return {}
    names = lines[0].split("\t")
    cols = {n: [] for n in names}
    for l in lines[1:]:
        for n, v in zip(names, l.split("\t")):
            cols[n].append(v)
    out = {}
    for n, v in cols.items():
        try:
            out[n] = np.array([float(x) if x not in ("", "nan", "-") else np.nan for x in v])
        except ValueError:
            out[n] = np.array(v)
    return out


def read_stats(path):
    d = {}
    if not os.path.exists(path):
        return d
    with open(path) as f:
        for l in f:
            p = l.rstrip("\n").split("\t")
            if len(p) == 2:
                try:
                    d[p[0]] = float(p[1])
                except ValueError:
                    d[p[0]] = p[1]
    return d


def seeds_of(case_dir):
    return sorted(glob.glob(os.path.join(case_dir, "seed-*")),
                  key=lambda p: int(p.rsplit("-", 1)[1]) if p.rsplit("-", 1)[1].isdigit() else 0)


class Seed:
    """One specimen's curve and statistics."""

    def __init__(self, d):
        self.dir = d
        self.name = os.path.basename(d)
        self.curve = read_tsv(os.path.join(d, "curve.tsv"))
        self.stats = {}
        for s in glob.glob(os.path.join(d, "*.stats")):
            self.stats.update(read_stats(s))
        c = self.curve
        self.n = len(c.get("event", []))
        if self.n:
            lf = c["load_factor"]
            self.ipeak = int(np.argmax(lf))
            self.peak = float(lf[self.ipeak])

    def col(self, name):
        return self.curve.get(name, np.full(self.n, np.nan))


def mean_sd(vals):
    v = np.array([x for x in vals if isinstance(x, (int, float, np.floating, np.integer))
                  and np.isfinite(x)], dtype=float)  # stats may hold "n/a" text
    if v.size == 0:
        return (math.nan, math.nan, 0)
    return (float(v.mean()), float(v.std(ddof=1)) if v.size > 1 else 0.0, int(v.size))


def fmt(ms, digits=2, pct=False):
    m, s, n = ms
    if n == 0 or not np.isfinite(m):
        return "n/a"
    k = 100.0 if pct else 1.0
    unit = " %" if pct else ""
    if n == 1:
        return f"{m * k:.{digits}f}{unit} (1 seed)"
    return f"{m * k:.{digits}f} ± {s * k:.{digits}f}{unit} ({n} seeds)"


def load_seeds(case_dir):
    seeds = [Seed(d) for d in seeds_of(case_dir)]
    return [s for s in seeds if s.n > 1]


def ensemble(case_dir):
    """Mean and spread of load_rel and k/k0 on a grid of axial strain over
    the strain at peak (0 .. largest common post-peak reach), written to
    ensemble.tsv and summary.tsv of the case."""
    seeds = load_seeds(case_dir)
    if not seeds:
        return seeds
    grids = []
    for s in seeds:
        # strain along the loading axis: axial, or lateral for uniaxial-lateral
        # loading (its top platen is held, so the axial strain stays 0)
        e = s.col("axial_strain")
        lat = s.col("lateral_strain")
        if abs(lat[s.ipeak]) > abs(e[s.ipeak]):
            e = lat
        epk = e[s.ipeak] if e[s.ipeak] > 0 else np.nan
        grids.append(e / epk)
    if all(not np.isfinite(g).any() for g in grids):
        return seeds
    # seeds whose strain at peak is not positive have no grid (all NaN)
    top = min(float(np.nanmax(g)) for g in grids if np.isfinite(g).any())
    x = np.linspace(0.0, top, 101)
    rows = {"strain_rel": x}
    for name in ("load_rel", "kyy_rel", "kxx_rel", "volumetric_strain"):
        ys = []
        for s, g in zip(seeds, grids):
            y = s.col(name)
            ok = np.isfinite(g) & np.isfinite(y)
            if ok.sum() < 2:
                continue
            # the curve is a sequence of critical states: interpolate along
            # event order after making strain monotone (post-peak snap-back
            # shows as a non-increasing strain; keep the running maximum)
            gm = np.maximum.accumulate(g[ok])
            ys.append(np.interp(x, gm, y[ok]))
        if ys:
            ys = np.array(ys)
            rows[name + "_mean"] = ys.mean(axis=0)
            rows[name + "_sd"] = ys.std(axis=0, ddof=1) if len(ys) > 1 else np.zeros_like(x)
    with open(os.path.join(case_dir, "ensemble.tsv"), "w") as f:
        names = list(rows)
        f.write("\t".join(names) + "\n")
        for i in range(len(x)):
            f.write("\t".join(f"{rows[n][i]:.10g}" for n in names) + "\n")
    with open(os.path.join(case_dir, "summary.tsv"), "w") as f:
        keys = ["peak_load_factor", "axial_strain_at_peak", "events", "onset_first_crack",
                "onset_nonlinear", "onset_initiation", "onset_damage", "crack_anisotropy", "interface_anisotropy",
                "dominant_crack_angle", "band_angle", "localization", "coordination"]
        f.write("seed\t" + "\t".join(keys) + "\n")
        for s in seeds:
            f.write(s.name + "\t" + "\t".join(str(s.stats.get(k, "")) for k in keys) + "\n")
    return seeds


def k_at_peak(s, col="kyy_rel"):
    return float(s.col(col)[s.ipeak])


def min_pre_peak(s, col="kyy_rel"):
    k = s.col(col)[: s.ipeak + 1]
    return float(np.nanmin(k)) if k.size else math.nan


def flattening(s, col="kyy_rel"):
    """Slope of k/k0 against load below the onset of damage over the slope
    between onset and peak (< 1: the reduction flattens)."""
    on = s.stats.get("onset_nonlinear", math.nan)
    if not np.isfinite(on):
        return math.nan
    lr = s.col("load_rel")[: s.ipeak + 1]
    k = s.col(col)[: s.ipeak + 1]
    pre = lr <= on
    post = lr > on
    if pre.sum() < 2 or post.sum() < 2:
        return math.nan
    a = np.polyfit(lr[pre], k[pre], 1)[0]
    b = np.polyfit(lr[post], k[post], 1)[0]
    return b / a if a != 0 else math.nan


def post_peak_fraction(s):
    return float((s.n - 1 - s.ipeak) / max(s.n, 1))


def crack_rate_near_peak(s):
    """Cracks per unit axial strain within 10 % of the peak strain, over the
    mean rate up to 90 % of the peak strain."""
    e = s.col("axial_strain")
    epk = e[s.ipeak]
    if not (epk > 0):
        return math.nan
    near = np.abs(e - epk) <= 0.1 * epk
    early = e <= 0.9 * epk
    r_near = near.sum() / (0.2 * epk)
    r_early = early.sum() / (0.9 * epk)
    return r_near / r_early if r_early > 0 else math.nan


def k_rise(s, col="kyy_rel"):
    return float(s.col(col)[-1] - min_pre_peak(s, col))


def dilatancy(s):
    v = s.col("volumetric_strain")
    if v.size < 3:
        return math.nan
    i = int(np.nanargmax(v))
    return float(v[i] - v[-1]) / float(v[i]) if v[i] > 0 else math.nan


def loading_dilatancy(s):
    """Relative fall of the volumetric strain from its maximum along the
    loading envelope (events that set a new largest axial strain), so an
    elastic unloading of the saw-tooth is not counted as dilatancy."""
    e, v = s.col("axial_strain"), s.col("volumetric_strain")
    idx, top = [], -np.inf
    for i in range(len(e)):
        if np.isfinite(e[i]) and e[i] > top:
            top = e[i]
            idx.append(i)
    if len(idx) < 3:
        return math.nan
    ve = v[idx]
    j = int(np.nanargmax(ve))
    return float(ve[j] - ve[-1]) / float(ve[j]) if ve[j] > 0 else math.nan


def k_max_post_peak(s, col="kyy_rel"):
    k = s.col(col)[s.ipeak:]
    return float(np.nanmax(k)) if k.size else math.nan


def holds(seeds, fn, test):
    """'holds in k of n seeds' (bold when in fewer than half)."""
    vals = [(fn(s), s) for s in seeds]
    vals = [(v, s) for v, s in vals if isinstance(v, (int, float, np.floating)) and np.isfinite(v)]
    if not vals:
        return "n/a"
    k = sum(1 for v, s in vals if test(v, s))
    text = f"holds in {k} of {len(vals)}"
    return text if 2 * k >= len(vals) else f"**{text}**"


def options_table(results, w):
    """The claims the paper's rules as written do not give, beside the
    option beyond them (docs/MODEL-options.md): the same biaxial specimens
    with the paper's rules stopped at the first fall below the post-peak
    fraction (biaxial), the paper's rules run on (biaxial-long) and broken
    bonds as compression-only contacts (biaxial-contact), both with the
    same longer stopping rule."""
    cols = [("paper's rules, first fall", case(results, "biaxial")),
            ("paper's rules, run on", case(results, "biaxial-long")),
            ("--contact, run on", case(results, "biaxial-contact"))]
    if not cols[2][1]:
        return
    w("")
    w("## The paper's rules against `--contact` (docs/MODEL-options.md)\n")
    w("The same specimens (seeds) under three settings: the paper's rules stopped at the first "
      "event below the post-peak fraction of the peak (the table above), the paper's rules run "
      "on past the peak, and broken bonds as frictionless compression-only contacts "
      "(`assemble --contact`, not the paper's rule); the last two stop when the load stays "
      "below that fraction for a window of events or at an axial strain limit "
      "(`load-step --post-peak-window`, `--until-strain`). Each cell: ensemble mean ± sd, then "
      "in how many seeds the claim holds by the stated test.\n")
    w("| claim | paper | test | " + " | ".join(c[0] for c in cols) + " |")
    w("| --- | --- | --- | " + " | ".join("---" for _ in cols) + " |")
    rows = [
        ("peak load factor", "—", "—", lambda s: s.peak, 1, None),
        ("events (cracks) in the run", "—", "—", lambda s: s.n - 1, 0, None),
        ("F1 first crack / peak", "~60 % (60-80 %)", "in 0.6-0.8",
         lambda s: s.stats.get("onset_first_crack"), 2, lambda m, s: 0.6 <= m <= 0.8),
        ("F1 departure from linearity / peak", "~60 % (60-80 %)", "in 0.6-0.8",
         lambda s: s.stats.get("onset_nonlinear"), 2, lambda m, s: 0.6 <= m <= 0.8),
        ("F1 crack initiation (1 % of the bonds cracked) / peak", "~60 % (60-80 %)", "in 0.6-0.8",
         lambda s: s.stats.get("onset_initiation"), 2, lambda m, s: 0.6 <= m <= 0.8),
        ("F3 k/k0 at peak", "—", "—", k_at_peak, 3, None),
        ("F3 largest k/k0 from the peak on", "sharp rise", "> 1.1 x k/k0 at peak and > 1",
         k_max_post_peak, 3, None),
        ("F4 fraction of events after the peak", "most", ">= 0.5", post_peak_fraction, 2,
         lambda m, s: m >= 0.5),
        ("F6 band angle to the load axis (deg)", "inclined", "in 15-75",
         lambda s: s.stats.get("band_angle"), 0, lambda m, s: 15 <= m <= 75),
        ("F9 fall of volumetric strain along the loading envelope", "reverses", "> 0.05",
         loading_dilatancy, 3, lambda m, s: m > 0.05),
        ("axial strain at the last event", "—", "—", lambda s: float(s.col("axial_strain")[-1]),
         4, None),
    ]
    for name, paper, test, fn, digits, ok in rows:
        cells = []
        for _, seeds in cols:
            ms = mean_sd([fn(s) for s in seeds]) if seeds else (math.nan, math.nan, 0)
            cell = fmt(ms, digits)
            if name.startswith("F3 largest"):
                ok = lambda m, s: m > 1 and m > 1.1 * k_at_peak(s)
            if ok:
                cell += " — " + holds(seeds, fn, ok)
            cells.append(cell)
        w(f"| {name} | {paper} | {test} | " + " | ".join(cells) + " |")
    w("")
    w("Bold: the claim holds in fewer than half of the seeds, so this setting does not give it. Figures: `biaxial-contact/fig09*`, "
      "`biaxial-long/fig09-ensemble*`; per-seed numbers: `<case>/summary.tsv`.")


def case(results, name):
    d = os.path.join(results, name)
    # read only: the ensemble tables are make targets of their own
    return load_seeds(d) if os.path.isdir(d) else []


def verdict(seeds, fn, test):
    """Per-seed verdict of a stated test: 'holds in k of n seeds' (bold
    below half) — the same rule as the options table."""
    return holds(seeds, fn, lambda v, s: test(v)) if seeds else "n/a"


def report(results):
    out = []
    w = out.append
    bi = case(results, "biaxial")
    w("# Results against the paper's claims\n")
    w("Generated by `pipelines/report.py` from the tables in `results/`; every number is an "
      "ensemble mean ± standard deviation over the seeds run (per-seed values in "
      "`results/<case>/summary.tsv`). Each claim has a stated test, applied to every seed; "
      "the verdict says in how many seeds it holds (bold: fewer than half, so the model as "
      "run does not give the claim). Rerun `make paper` to refresh. A case that was not run "
      "is marked 'not run (n/a)'. The model is the paper's rules as written "
      "(interpretations: `docs/MODEL.md`); the options beyond them are compared in the second "
      "table.\n")
    w("| claim | paper | measured | test | verdict | figure |")
    w("| --- | --- | --- | --- | --- | --- |")

    def row(claim, paper, measured, test, seeds, fn, ok, fig):
        w(f"| {claim} | {paper} | {measured} | {test} | {verdict(seeds, fn, ok)} | {fig} |")

    if bi:
        fc = lambda s: s.stats.get("onset_first_crack")
        fn_ = lambda s: s.stats.get("onset_nonlinear")
        row("F1 onset of microcracking", "~60 % of peak (60-80 %)",
            fmt(mean_sd([fc(s) for s in bi]), pct=True, digits=0), "first crack at 55-80 % of peak",
            bi, fc, lambda v: 0.55 <= v <= 0.80, "biaxial/fig09")
        row("F1 departure from linearity", "~60 % of peak (60-80 %)",
            fmt(mean_sd([fn_(s) for s in bi]), pct=True, digits=0), "at 55-80 % of peak",
            bi, fn_, lambda v: 0.55 <= v <= 0.80, "biaxial/fig09")
        # onset measures beside the first crack (docs/MODEL-cracks.md); rock tests put
        # crack initiation at 42-54 % and crack damage near 70-80 % of the peak
        # (Nicksiar & Martin 2013); the study of what sets them: docs/MODEL-pack-cement.md
        fi = lambda s: s.stats.get("onset_initiation")
        fd = lambda s: s.stats.get("onset_damage")
        frac = mean_sd([s.stats.get("onset_fraction") for s in bi])[0]
        frac_txt = f"{frac * 100:g} %" if np.isfinite(frac) else "a fraction"
        row(f"F1 crack initiation ({frac_txt} of the bonds cracked, `--onset-fraction`)",
            "~60 % of peak (60-80 %); rock: 42-54 %",
            fmt(mean_sd([fi(s) for s in bi]), pct=True, digits=0), "at 55-80 % of peak",
            bi, fi, lambda v: 0.55 <= v <= 0.80, "biaxial/fig09")
        row("F1 crack damage (largest volumetric compaction up to the peak)",
            "— (rock: 70-80 %)",
            fmt(mean_sd([fd(s) for s in bi]), pct=True, digits=0), "below 95 % of peak",
            bi, fd, lambda v: v < 0.95, "biaxial/fig09")
        row("F2 k reduction flattens near the onset", "flattens near 60 %",
            fmt(mean_sd([flattening(s) for s in bi])),
            "slope of k_yy/k0 against load after the onset over the slope before < 1",
            bi, flattening, lambda v: v < 1, "biaxial/fig09")
        row("F3 k rises sharply near and after the peak", "sharp rise",
            f"k/k0 at peak {fmt(mean_sd([k_at_peak(s) for s in bi]), 3)}; rise from the pre-peak "
            f"minimum to the last event {fmt(mean_sd([k_rise(s) for s in bi]), 3)}",
            "rise >= 0.1 k0", bi, k_rise, lambda v: v >= 0.1, "biaxial/fig09")
        row("F4 most microcracking in the post-peak branch", "most post-peak",
            fmt(mean_sd([post_peak_fraction(s) for s in bi]), 0, True)
            + f" of events after the peak; crack rate within ±10 % of the peak strain over the "
            f"early rate {fmt(mean_sd([crack_rate_near_peak(s) for s in bi]))}",
            "fraction after the peak >= 50 %", bi, post_peak_fraction, lambda v: v >= 0.5,
            "biaxial/fig09")
        aniso = lambda s: (s.stats.get("crack_anisotropy") / s.stats.get("interface_anisotropy")
                           if isinstance(s.stats.get("crack_anisotropy"), float)
                           and isinstance(s.stats.get("interface_anisotropy"), float) else math.nan)
        row("F5 cracks anisotropic, interfaces isotropic", "anisotropic vs isotropic",
            f"fabric eigenvalue ratio: cracks {fmt(mean_sd([s.stats.get('crack_anisotropy') for s in bi]))}, "
            f"interfaces {fmt(mean_sd([s.stats.get('interface_anisotropy') for s in bi]))}",
            "crack ratio > 1.5 x interface ratio", bi, aniso, lambda v: v > 1.5, "biaxial/fig12")
        dom = lambda s: s.stats.get("dominant_crack_angle")
        row("F5 cracks mostly parallel to the maximum load", "parallel (90°)",
            fmt(mean_sd([dom(s) for s in bi]), 0) + " deg", "dominant crack angle in 60-120 deg",
            bi, dom, lambda v: 60 <= v <= 120, "biaxial/fig12")
        band = lambda s: s.stats.get("band_angle")
        # the same test titles Fig. 11 (figures.sh band_table, F6_LO / F6_HI)
        row("F6 cracks coalesce into an inclined shear band", "inclined band",
            f"band angle {fmt(mean_sd([band(s) for s in bi]), 0)} deg; localization "
            f"{fmt(mean_sd([s.stats.get('localization') for s in bi]))}",
            "band angle to the load axis in 15-75 deg", bi, band, lambda v: 15 <= v <= 75,
            "biaxial/fig11")
        row("F9 dilatant yield", "volumetric strain reverses",
            fmt(mean_sd([loading_dilatancy(s) for s in bi]), 3),
            "fall of the volumetric strain from its maximum along the loading envelope > 0.05",
            bi, loading_dilatancy, lambda v: v > 0.05, "biaxial/fig09")
    else:
        w("| F1-F6, F9 | | not run (n/a) | | | |")
    sw = {k: case(results, f"stiffness-sweep/k{k}") for k in ("1.0", "0.8", "0.6")}
    if sw["1.0"] and sw["0.6"]:
        r1 = mean_sd([1 - min_pre_peak(s) for s in sw["1.0"]])
        r6 = mean_sd([1 - min_pre_peak(s) for s in sw["0.6"]])
        ratio = r6[0] / r1[0] if r1[0] > 0 else math.nan
        ok = "holds (ensemble)" if 1.5 <= ratio <= 2.5 else "**does not hold (ensemble)**"
        w(f"| F7 40 % softer bonds nearly double the k reduction | ~2x | largest pre-peak "
          f"reduction 1 - k_yy/k0: K/K0 = 1.0 {fmt(r1, 3)}, 0.6 {fmt(r6, 3)}; ratio {ratio:.2f} "
          f"| ratio of the ensemble means in 1.5-2.5 | {ok} | stiffness-sweep/fig13 |")
    else:
        w("| F7 | ~2x | not run (n/a) | | | |")
    par, per = case(results, "uniaxial-parallel"), case(results, "uniaxial-perpendicular")
    if par and per:
        rpar = mean_sd([1 - k_at_peak(s) for s in par])
        rper = mean_sd([1 - k_at_peak(s) for s in per])
        if rpar[0] > 0:
            rtxt = f"ratio {rper[0] / rpar[0]:.2f}"
        else:
            rtxt = (f"no ratio: load along the flow raised k_yy by {-100 * rpar[0]:.1f} %, "
                    f"load across it lowered k_yy by {100 * rper[0]:.1f} %")
        good = rper[0] > 0 and rper[0] > 4 * max(rpar[0], 0.0)
        ok = "holds (ensemble)" if good else "**does not hold (ensemble)**"
        w(f"| F8 load across the flow reduces k > 4x more than load along it | > 4x | reduction "
          f"1 - k_yy/k0 at the peak: along {fmt(rpar, 4)}, across {fmt(rper, 4)}; {rtxt} | "
          f"across > 0 and > 4 x max(along, 0) | {ok} | uniaxial/fig15 |")
    else:
        w("| F8 | > 4x | not run (n/a) | | | |")
    cem = {k: case(results, f"cementation/{k}") for k in ("strong", "medium", "weak")}
    if all(cem.values()):
        red = {k: mean_sd([1 - min_pre_peak(s) for s in v]) for k, v in cem.items()}
        good = red["weak"][0] > red["medium"][0] > red["strong"][0]
        ok = "holds (ensemble)" if good else "**does not hold (ensemble)**"
        w(f"| F10 weaker cementation, larger k reduction | weak > strong | largest pre-peak "
          f"reduction 1 - k_yy/k0: strong {fmt(red['strong'], 3)}, medium {fmt(red['medium'], 3)}, "
          f"weak {fmt(red['weak'], 3)} | weak > medium > strong | {ok} | cementation/fig14 |")
    else:
        w("| F10 | weak > strong | not run (n/a) | | | |")
    options_table(results, w)
    w("")
    w("Per-case, per-seed numbers: `results/<case>/summary.tsv`; ensemble curves: "
      "`results/<case>/ensemble.tsv`.")
    with open(os.path.join(results, "REPORT.md"), "w") as f:
        f.write("\n".join(out) + "\n")


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "--ensemble":
        ensemble(sys.argv[2])
    elif len(sys.argv) == 2:
        report(sys.argv[1])
    else:
        sys.stderr.write(__doc__)
        sys.exit(2)
