#!/usr/bin/python3
# SPDX-License-Identifier: GPL-2.0-or-later
"""Ensemble tables and results/REPORT.md from the per-seed tables.

Reads results/<case>/seed-*/curve.tsv and the *.stats files written by the
tools, writes results/<case>/ensemble.tsv (mean and spread of the curves on a
common grid) and results/<case>/summary.tsv (per-seed numbers), and puts every
claim of the paper (F1-F10) beside the measured number, from the ensemble.
Nothing here is typed by hand: rerun it and the report follows the tables.

usage: report.py [--earlier CASE[,CASE...]] RESULTS_DIR
                                        (writes RESULTS_DIR/REPORT.md; the cases named
                                         were not remade by this run, e.g. biaxial-lab under
                                         make paper LAB=no: their column says the date of
                                         their run)
       report.py --ensemble CASE_DIR    (only the ensemble tables of one case)
       report.py --paths DIR CASE SEEDS CONFINEMENTS RATIOS
                                        (stress paths: the tables of CASE in
                                         DIR/CASE/ and DIR/REPORT.md with F11, F12 and F10
                                         at equal stress, from every case run so far)
       report.py --size-effect DIR SIZES SEEDS [UNDEFORMED]
                                        (DIR/size-effect.tsv, seeds.tsv, REPORT.md from
                                         DIR/n<N>/<scene>/seed-<S>/; SIZES, SEEDS and the
                                         sizes run undeformed only comma-separated, '-' none)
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
                "dominant_crack_angle", "band_angle", "localization", "coordination",
                "band_slip_ratio", "band_p_value", "band_class"]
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


# F6 by the band's kinematics (docs/MODEL-cracks.md "The band's
# kinematics"): crack-stats' band_class is "band" (the densest strip of the
# post-peak cracks is significant against uniform cracks, crosses the
# specimen, lies at >= 15 deg to the load axis, and its two sides slide
# more than they open: band_slip_ratio >= 1), and the band angle is at most
# F6_HI.  F6_LO / F6_HI are figures.sh's (Fig. 11's title tests the angle).
F6_LO, F6_HI = 15, 75


def f6_angle(s):
    """The band angle of a seed whose crack-stats wrote band_class (nan
    otherwise: tables from before the band's kinematics are not judged)."""
    return s.stats.get("band_angle") if "band_class" in s.stats else math.nan


def f6_band(v, s):
    """F6 holds in seed s (v its f6_angle): a band by its kinematics, in
    F6_LO..F6_HI degrees to the load axis."""
    return s.stats.get("band_class") == "band" and F6_LO <= v <= F6_HI


def f6_classes(seeds):
    """'band 2, split 5, none 1' over the seeds that have a class."""
    n = {}
    for s in seeds:
        c = s.stats.get("band_class")
        if isinstance(c, str):
            n[c] = n.get(c, 0) + 1
    return ", ".join(f"{c} {k}" for c, k in sorted(n.items())) or "n/a"


def holds(seeds, fn, test):
    """'holds in k of n seeds' (bold when in fewer than half)."""
    vals = [(fn(s), s) for s in seeds]
    vals = [(v, s) for v, s in vals if isinstance(v, (int, float, np.floating)) and np.isfinite(v)]
    if not vals:
        return "n/a"
    k = sum(1 for v, s in vals if test(v, s))
    text = f"holds in {k} of {len(vals)}"
    return text if 2 * k >= len(vals) else f"**{text}**"


def options_table(results, w, earlier=()):
    """The claims the paper's rules as written do not give, beside the
    option beyond them (docs/MODEL-frictional.md): the same biaxial specimens
    with the paper's rules stopped at the first fall below the post-peak
    fraction (biaxial), the paper's rules run on (biaxial-long) and broken
    bonds as compression-only contacts (biaxial-contact), both with the
    same longer stopping rule."""
    cols = [("paper's rules, first fall" + stopped_note(results, "biaxial"), case(results, "biaxial")),
            ("paper's rules, run on" + stopped_note(results, "biaxial-long"),
             case(results, "biaxial-long")),
            ("--contact, run on" + stopped_note(results, "biaxial-contact"),
             case(results, "biaxial-contact"))]
    if not cols[2][1]:
        return
    fric = case(results, "biaxial-frictional")
    if fric:
        cols.append(("--model frictional, run on" + stopped_note(results, "biaxial-frictional"),
                     fric))
    lab = case(results, "biaxial-lab")
    if lab:  # the laboratory's test (docs/MODEL-boundaries.md)
        cols.append(("laboratory test (frictional, confined, membrane, rough platens, updated "
                     "geometry)" + earlier_note(results, "biaxial-lab", earlier) +
                     stopped_note(results, "biaxial-lab"), lab))
    w("")
    w("## The paper's rules against `--contact` and the frictional model (docs/MODEL-frictional.md)\n")
    w(f"The same specimens (seeds) under {NUMBER_WORDS.get(len(cols), len(cols))} settings, one "
      "column each: the paper's rules stopped at the first "
      "event below the post-peak fraction of the peak (the table above), the paper's rules run "
      "on past the peak, broken bonds as frictionless compression-only contacts "
      "(`assemble --contact`, not the paper's rule) and the frictional model (`assemble --model "
      "frictional`: Coulomb contacts, shear teeth, crushed grains that crush again, the stability "
      "check on; not the paper's rules; when `make biaxial-frictional` has run) and, when `make "
      "biaxial-lab` has run, the laboratory's "
      "test (the frictional model at constant confinement with a membrane and rough platens on "
      "the deformed geometry under displacement control, docs/MODEL-boundaries.md); the others "
      "but the first stop when the load stays "
      "below that fraction for a window of events or at an axial strain limit "
      "(`load-step --post-peak-window`, `--until-strain`) or when the specimen collapses. Each "
      "cell: ensemble mean ± sd, then in how many seeds the claim holds by the stated test.\n")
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
        ("F6 band angle to the load axis (deg); a band by its kinematics", "inclined band",
         "band_class band, angle in 15-75", f6_angle, 0, f6_band),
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
                v = holds(seeds, fn, ok)
                # no seed has the quantity (e.g. no departure from linearity
                # found): say so rather than "n/a — n/a"
                if v == "n/a":
                    v = ("not run" if not seeds else "not measured in the seed" if len(seeds) == 1
                         else f"not measured in any of the {len(seeds)} seeds")
                cell += " — " + v
            cells.append(cell)
        w(f"| {name} | {paper} | {test} | " + " | ".join(cells) + " |")
    w("")
    w("Bold: the claim holds in fewer than half of the seeds, so this setting does not give it. Figures: `biaxial-contact/fig09*`, "
      "`biaxial-long/fig09-ensemble*`" + (", `biaxial-frictional/fig09*`, `biaxial-frictional/fig11*`" if fric else "") +
      (", `biaxial-lab/fig09*`, `biaxial-lab/fig11*`" if lab else "") +
      "; per-seed numbers: `<case>/summary.tsv`.")


def run_date(paths):
    """'YYYY-MM-DD HH:MM UTC' of the newest of the files (the run that made
    them), or '' when there is none."""
    t = [os.path.getmtime(p) for p in paths if os.path.exists(p)]
    if not t:
        return ""
    import datetime
    return datetime.datetime.fromtimestamp(max(t), datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")


def case_date(results, name):
    """The date of the run of a case: its newest seed curve.tsv."""
    return run_date(glob.glob(os.path.join(results, name, "seed-*", "curve.tsv")))


def earlier_note(results, name, earlier):
    """' (an earlier run: DATE, not remade by this make)' for a case of the
    report that this run did not make (report.py --earlier), else ''."""
    if name not in earlier:
        return ""
    d = case_date(results, name)
    return f" (an earlier run, {d}: not remade by this make)" if d else " (an earlier run: not remade by this make)"


def stopped_note(results, name):
    """' (seed 1 stopped at 1.12 % of 3 %: equilibrium not restored; ...)'
    for the seeds of a case whose load-step stopped short of its stop rule
    (pipelines/kept.sh writes seed-N/stopped.txt), else ''."""
    notes = []
    def seed_of(path):
        s = os.path.basename(os.path.dirname(path))[len("seed-"):]
        return int(s) if s.isdigit() else 0
    for f in sorted(glob.glob(os.path.join(results, name, "seed-*", "stopped.txt")), key=seed_of):
        with open(f) as fh:
            what = fh.read().strip()
        notes.append(f"{os.path.basename(os.path.dirname(f)).replace('-', ' ')} {what}")
    return " (" + "; ".join(notes) + ": its numbers are of the run so far)" if notes else ""


NUMBER_WORDS = {2: "two", 3: "three", 4: "four", 5: "five", 6: "six"}


def case(results, name):
    d = os.path.join(results, name)
    # read only: the ensemble tables are make targets of their own
    return load_seeds(d) if os.path.isdir(d) else []


def verdict(seeds, fn, test):
    """Per-seed verdict of a stated test: 'holds in k of n seeds' (bold
    below half) — the same rule as the options table."""
    return holds(seeds, fn, lambda v, s: test(v)) if seeds else "n/a"


def report(results, earlier=()):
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
    w("Seed scatter against the effect, at the size run (" + size_run_text(bi) + "): each "
      "claim's test is an interval for a per-seed quantity; the margin is the signed distance of "
      "the mean from its nearest bound (> 0: the mean passes). **scatter > effect** when the "
      "seed sd is at least |margin| (one specimen of this size can fall on either side, so a "
      "single run does not decide the claim); 'mean resolved' when |margin| > 2 sd / sqrt(n). "
      "F7, F8 and F10 pair the seeds of their cases (the same specimens). How the scatter "
      "changes with the size: the size-effect section below (`make size-effect`).\n")
    w("| claim | paper | measured | test | verdict | seed scatter against the effect | figure |")
    w("| --- | --- | --- | --- | --- | --- | --- |")

    def row(claim, paper, measured, test, seeds, fn, ok, fig, lo, hi):
        sc = scatter_cell(mean_sd([fn(s) for s in seeds]), lo, hi)
        w(f"| {claim} | {paper} | {measured} | {test} | {verdict(seeds, fn, ok)} | {sc} | {fig} |")

    if bi:
        fc = lambda s: s.stats.get("onset_first_crack")
        fn_ = lambda s: s.stats.get("onset_nonlinear")
        row("F1 onset of microcracking", "~60 % of peak (60-80 %)",
            fmt(mean_sd([fc(s) for s in bi]), pct=True, digits=0), "first crack at 55-80 % of peak",
            bi, fc, lambda v: 0.55 <= v <= 0.80, "biaxial/fig09", 0.55, 0.80)
        row("F1 departure from linearity", "~60 % of peak (60-80 %)",
            fmt(mean_sd([fn_(s) for s in bi]), pct=True, digits=0), "at 55-80 % of peak",
            bi, fn_, lambda v: 0.55 <= v <= 0.80, "biaxial/fig09", 0.55, 0.80)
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
            bi, fi, lambda v: 0.55 <= v <= 0.80, "biaxial/fig09", 0.55, 0.80)
        row("F1 crack damage (largest volumetric compaction up to the peak)",
            "— (rock: 70-80 %)",
            fmt(mean_sd([fd(s) for s in bi]), pct=True, digits=0), "below 95 % of peak",
            bi, fd, lambda v: v < 0.95, "biaxial/fig09", -math.inf, 0.95)
        row("F2 k reduction flattens near the onset", "flattens near 60 %",
            fmt(mean_sd([flattening(s) for s in bi])),
            "slope of k_yy/k0 against load after the onset over the slope before < 1",
            bi, flattening, lambda v: v < 1, "biaxial/fig09", -math.inf, 1.0)
        row("F3 k rises sharply near and after the peak", "sharp rise",
            f"k/k0 at peak {fmt(mean_sd([k_at_peak(s) for s in bi]), 3)}; rise from the pre-peak "
            f"minimum to the last event {fmt(mean_sd([k_rise(s) for s in bi]), 3)}",
            "rise >= 0.1 k0", bi, k_rise, lambda v: v >= 0.1, "biaxial/fig09", 0.1, math.inf)
        row("F4 most microcracking in the post-peak branch", "most post-peak",
            fmt(mean_sd([post_peak_fraction(s) for s in bi]), 0, True)
            + f" of events after the peak; crack rate within ±10 % of the peak strain over the "
            f"early rate {fmt(mean_sd([crack_rate_near_peak(s) for s in bi]))}",
            "fraction after the peak >= 50 %", bi, post_peak_fraction, lambda v: v >= 0.5,
            "biaxial/fig09", 0.5, math.inf)
        aniso = lambda s: (s.stats.get("crack_anisotropy") / s.stats.get("interface_anisotropy")
                           if isinstance(s.stats.get("crack_anisotropy"), float)
                           and isinstance(s.stats.get("interface_anisotropy"), float) else math.nan)
        row("F5 cracks anisotropic, interfaces isotropic", "anisotropic vs isotropic",
            f"fabric eigenvalue ratio: cracks {fmt(mean_sd([s.stats.get('crack_anisotropy') for s in bi]))}, "
            f"interfaces {fmt(mean_sd([s.stats.get('interface_anisotropy') for s in bi]))}",
            "crack ratio > 1.5 x interface ratio", bi, aniso, lambda v: v > 1.5, "biaxial/fig12", 1.5, math.inf)
        dom = lambda s: s.stats.get("dominant_crack_angle")
        row("F5 cracks mostly parallel to the maximum load", "parallel (90°)",
            fmt(mean_sd([dom(s) for s in bi]), 0) + " deg", "dominant crack angle in 60-120 deg",
            bi, dom, lambda v: 60 <= v <= 120, "biaxial/fig12", 60, 120)
        # the kinematic criterion (f6_band); Fig. 11's title tests the angle only
        # (figures.sh band_table, F6_LO / F6_HI)
        ratio = lambda s: s.stats.get("band_slip_ratio") if "band_class" in s.stats else math.nan
        sc = scatter_cell(mean_sd([ratio(s) for s in bi]), 1, math.inf)
        w(f"| F6 cracks coalesce into an inclined shear band | inclined band | band angle "
          f"{fmt(mean_sd([f6_angle(s) for s in bi]), 0)} deg; slip / opening across it "
          f"{fmt(mean_sd([ratio(s) for s in bi]))}; classes: {f6_classes(bi)}; localization "
          f"{fmt(mean_sd([s.stats.get('localization') for s in bi]))} | crack-stats' band_class "
          f"'band' (significant at p <= 0.01 against uniform cracks, crossing the specimen, at "
          f">= 15 deg to the load axis, slip / opening >= 1) and band angle in {F6_LO}-{F6_HI} deg "
          f"| {holds(bi, f6_angle, f6_band)} | slip / opening: {sc} | biaxial/fig11 |")
        row("F9 dilatant yield", "volumetric strain reverses",
            fmt(mean_sd([loading_dilatancy(s) for s in bi]), 3),
            "fall of the volumetric strain from its maximum along the loading envelope > 0.05",
            bi, loading_dilatancy, lambda v: v > 0.05, "biaxial/fig09", 0.05, math.inf)
    else:
        w("| F1-F6, F9 | | not run (n/a) | | | | |")
    sw = {k: case(results, f"stiffness-sweep/k{k}") for k in ("1.0", "0.8", "0.6")}
    if sw["1.0"] and sw["0.6"]:
        r1 = mean_sd([1 - min_pre_peak(s) for s in sw["1.0"]])
        r6 = mean_sd([1 - min_pre_peak(s) for s in sw["0.6"]])
        ratio = r6[0] / r1[0] if r1[0] > 0 else math.nan
        ok = "holds (ensemble)" if 1.5 <= ratio <= 2.5 else "**does not hold (ensemble)**"
        sc = scatter_cell(mean_sd(paired(sw["0.6"], sw["1.0"], lambda a, b: safe_ratio(
            1 - min_pre_peak(a), 1 - min_pre_peak(b)))), 1.5, 2.5)
        w(f"| F7 40 % softer bonds nearly double the k reduction | ~2x | largest pre-peak "
          f"reduction 1 - k_yy/k0: K/K0 = 1.0 {fmt(r1, 3)}, 0.6 {fmt(r6, 3)}; ratio {ratio:.2f} "
          f"| ratio of the ensemble means in 1.5-2.5 | {ok} | per-seed ratio: {sc} | stiffness-sweep/fig13 |")
    else:
        w("| F7 | ~2x | not run (n/a) | | | | |")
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
        sc = scatter_cell(mean_sd(paired(per, par, lambda a, b: (1 - k_at_peak(a))
                                         - 4 * max(1 - k_at_peak(b), 0.0))), 0.0, math.inf)
        w(f"| F8 load across the flow reduces k > 4x more than load along it | > 4x | reduction "
          f"1 - k_yy/k0 at the peak: along {fmt(rpar, 4)}, across {fmt(rper, 4)}; {rtxt} | "
          f"across > 0 and > 4 x max(along, 0) | {ok} | per seed, across - 4 max(along, 0): {sc} "
          f"| uniaxial/fig15 |")
    else:
        w("| F8 | > 4x | not run (n/a) | | | | |")
    cem = {k: case(results, f"cementation/{k}") for k in ("strong", "medium", "weak")}
    if all(cem.values()):
        red = {k: mean_sd([1 - min_pre_peak(s) for s in v]) for k, v in cem.items()}
        good = red["weak"][0] > red["medium"][0] > red["strong"][0]
        ok = "holds (ensemble)" if good else "**does not hold (ensemble)**"
        rd = lambda s: 1 - min_pre_peak(s)
        med = {s.name: s for s in cem["medium"]}
        x10 = paired(cem["weak"], cem["strong"], lambda a, b: min(
            rd(a) - rd(med[a.name]), rd(med[a.name]) - rd(b)) if a.name in med else math.nan)
        sc = scatter_cell(mean_sd(x10), 0.0, math.inf)
        w(f"| F10 weaker cementation, larger k reduction | weak > strong | largest pre-peak "
          f"reduction 1 - k_yy/k0: strong {fmt(red['strong'], 3)}, medium {fmt(red['medium'], 3)}, "
          f"weak {fmt(red['weak'], 3)} | weak > medium > strong | {ok} | per seed, "
          f"min(weak - medium, medium - strong): {sc} | cementation/fig14 |")
    else:
        w("| F10 | weak > strong | not run (n/a) | | | | |")
    # the stress paths and the size effect are not made by make paper: their
    # rows come from the run of the date given, or are "not run (n/a)"
    sp = os.path.join(results, "stress-paths")
    sp_curves = glob.glob(os.path.join(sp, "*", "*", "seed-*", "curve.tsv")) + glob.glob(
        os.path.join(sp, "*", "*", "*", "seed-*", "curve.tsv")) + glob.glob(
        os.path.join(sp, "lab-path", "seed-*", "curve.tsv"))
    w("")
    w("Stress paths (`make hydrostatic confined ratio-sweep lab-path`, details in "
      "`results/stress-paths/REPORT.md`; " + (f"from their run of {run_date(sp_curves)}, not remade "
      "by make paper" if sp_curves else "not run") + "):\n")
    sp_seeds = sorted({int(p.rsplit("-", 1)[1]) for p in glob.glob(os.path.join(sp, "*", "*", "seed-*"))
                       + glob.glob(os.path.join(sp, "lab-path", "seed-*"))
                       if p.rsplit("-", 1)[1].isdigit()})
    paths_claims(sp, sp_seeds, w)
    se = size_effect_from(results)
    w("")
    if se is not None:
        out.extend(size_effect_section(se, level=2, date=run_date(
            [os.path.join(results, "size-effect", "size-effect.tsv")])))
    else:
        w("## The claims against the specimen size (`make size-effect`)\n")
        w("not run (n/a): `make size-effect` writes `size-effect/size-effect.tsv`, and this "
          "section follows it.")
    options_table(results, w, earlier)
    w("")
    w("Per-case, per-seed numbers: `results/<case>/summary.tsv`; ensemble curves: "
      "`results/<case>/ensemble.tsv`.")
    with open(os.path.join(results, "REPORT.md"), "w") as f:
        f.write("\n".join(out) + "\n")


# --- seed scatter against the effect ---------------------
# A claim's test is an interval [lo, hi] for a per-seed quantity X (either
# bound may be infinite).  The margin is the signed distance of the
# ensemble mean of X from the nearest bound (> 0: the mean passes the test).
# The seed scatter exceeds the effect when the sample standard deviation of
# X over the seeds is at least |margin|: a single specimen of that size can
# fall on either side of the test, so one run does not decide the claim.
# The mean is resolved by the n seeds when |margin| > 2 sd / sqrt(n).
def margin(mean, lo, hi):
    if not np.isfinite(mean):
        return math.nan
    return float(min(mean - lo, hi - mean))


def scatter_of(ms, lo, hi):
    """(margin, scatter exceeds the effect, mean resolved) of mean_sd ms."""
    m, sd, n = ms
    mg = margin(m, lo, hi)
    if n < 2 or not np.isfinite(mg):
        return (mg, None, None)
    return (mg, bool(sd >= abs(mg)), bool(abs(mg) > 2 * sd / math.sqrt(n)))


def g3(x):
    return f"{x:.3g}" if np.isfinite(x) else "n/a"


def scatter_cell(ms, lo, hi):
    mg, exceeds, resolved = scatter_of(ms, lo, hi)
    if exceeds is None:
        return "n/a (fewer than 2 seeds)"
    word = "**scatter > effect**" if exceeds else "effect > scatter"
    res = "mean resolved" if resolved else "mean not resolved"
    return f"{word} (sd {g3(ms[1])}, margin {g3(mg)}; {res})"


def paired(a, b, fn):
    """fn(seed of a, seed of b) for the seeds (by name) in both cases."""
    bb = {s.name: s for s in b}
    return [fn(s, bb[s.name]) for s in a if s.name in bb]


def safe_ratio(x, y):
    return x / y if np.isfinite(x) and np.isfinite(y) and y != 0 else math.nan


# --- the size effect ---------------------------------------------------------
SIZE_SCENES = ("biaxial", "biaxial-k0.6", "uniaxial-parallel", "uniaxial-perpendicular")
# per-seed quantities: (key, label, digits)
SIZE_METRICS = [
    ("log10_kyy", "log10 k_yy (mm²), undeformed", 2),
    ("log10_kxx", "log10 k_xx (mm²), undeformed", 2),
    ("log10_aniso", "log10(k_yy/k_xx), undeformed", 2),
    ("top1_y", "share of the y flow in the top 1 % of conduits", 3),
    ("top1_x", "share of the x flow in the top 1 % of conduits", 3),
    ("top10_y", "share of the y flow in the top 10 % of conduits", 3),
    ("peak_stress", "peak axial stress (biaxial)", 2),
    ("modulus", "modulus: axial stress / axial strain at the first event (biaxial)", 0),
    ("f1_crack", "F1 first crack / peak", 2),
    ("f1_nonlinear", "F1 departure from linearity / peak", 2),
    ("f2", "F2 slope of k_yy/k0 on load after the onset / before", 2),
    ("f5_ratio", "F5 crack / interface fabric eigenvalue ratio", 2),
    ("f5_angle", "F5 dominant crack angle (deg)", 0),
    ("f7_red_1", "F7 largest pre-peak reduction 1 - k_yy/k0, K/K0 = 1.0", 3),
    ("f7_red_06", "F7 largest pre-peak reduction 1 - k_yy/k0, K/K0 = 0.6", 3),
    ("f7_ratio", "F7 per-seed ratio of the reductions, 0.6 over 1.0", 2),
    ("f8_along", "F8 reduction 1 - k_yy/k0 at the peak, load along the flow", 3),
    ("f8_across", "F8 reduction 1 - k_yy/k0 at the peak, load across the flow", 3),
    ("f8_margin", "F8 across - 4 max(along, 0), per seed", 3),
    ("seconds", "wall time of the tools per specimen, four scenes (s; assemble to crack-stats)", 1),
]
# the claims of the size table: (key, claim, test text, lo, hi); the same
# tests as the main table of REPORT.md
INF = math.inf
SIZE_CLAIMS = [
    ("f1_crack", "F1 first crack / peak", "in 0.55-0.80", 0.55, 0.80),
    ("f1_nonlinear", "F1 departure from linearity / peak", "in 0.55-0.80", 0.55, 0.80),
    ("f2", "F2 k reduction flattens", "slope ratio < 1", -INF, 1.0),
    ("f5_ratio", "F5 cracks anisotropic, interfaces isotropic", "ratio > 1.5", 1.5, INF),
    ("f5_angle", "F5 cracks parallel to the load", "angle in 60-120", 60.0, 120.0),
    ("f7_ratio", "F7 softer bonds nearly double the k reduction", "ratio in 1.5-2.5", 1.5, 2.5),
    ("f8_margin", "F8 load across the flow reduces k > 4x more", "across - 4 max(along, 0) > 0",
     0.0, INF),
]
ANISO_SD_TARGET = 0.1


def modulus(s):
    e, sg = s.col("axial_strain"), s.col("axial_stress")
    return float(sg[1] / e[1]) if s.n > 1 and e[1] > 0 else math.nan


def peak_stress(s):
    return float(s.col("axial_stress")[s.ipeak])


def seconds_of(d):
    t = 0.0
    for f in ("cement", "assemble", "load-step", "flow", "crack-stats"):
        v = read_stats(os.path.join(d, f + ".stats")).get("seconds")
        t += v if isinstance(v, float) else 0.0
    return t


def size_effect_seed(base, n, seed):
    """Every per-seed quantity of one size and seed (NaN where missing)."""
    sc = {}
    for c in SIZE_SCENES:
        d = os.path.join(base, f"n{n}", c, f"seed-{seed}")
        s = Seed(d) if os.path.isdir(d) else None
        sc[c] = s if s is not None and s.n > 1 else None
    r = {k: math.nan for k, _, _ in SIZE_METRICS}
    tf = read_stats(os.path.join(base, f"n{n}", "specimens", f"seed-{seed}", "top-flow.tsv"))
    r["grains"] = tf.get("grains", math.nan)
    for k in ("top1_y", "top1_x", "top10_y"):
        r[k] = tf.get(k, math.nan)
    num = lambda v: v if isinstance(v, float) else math.nan
    # the undeformed specimen's k (= frame 0 of every scene's run)
    kyy, kxx = num(tf.get("kyy")), num(tf.get("kxx"))
    r["log10_kyy"] = math.log10(kyy) if kyy > 0 else math.nan
    r["log10_kxx"] = math.log10(kxx) if kxx > 0 else math.nan
    r["log10_aniso"] = r["log10_kyy"] - r["log10_kxx"]
    bi = sc["biaxial"]
    if bi:
        r["peak_stress"] = peak_stress(bi)
        r["modulus"] = modulus(bi)
        r["f1_crack"] = num(bi.stats.get("onset_first_crack"))
        r["f1_nonlinear"] = num(bi.stats.get("onset_nonlinear"))
        r["f2"] = flattening(bi)
        r["f5_ratio"] = safe_ratio(num(bi.stats.get("crack_anisotropy")),
                                   num(bi.stats.get("interface_anisotropy")))
        r["f5_angle"] = num(bi.stats.get("dominant_crack_angle"))
        r["f7_red_1"] = 1 - min_pre_peak(bi)
    if sc["biaxial-k0.6"]:
        r["f7_red_06"] = 1 - min_pre_peak(sc["biaxial-k0.6"])
    r["f7_ratio"] = safe_ratio(r["f7_red_06"], r["f7_red_1"])
    if sc["uniaxial-parallel"]:
        r["f8_along"] = 1 - k_at_peak(sc["uniaxial-parallel"])
    if sc["uniaxial-perpendicular"]:
        r["f8_across"] = 1 - k_at_peak(sc["uniaxial-perpendicular"])
    r["f8_margin"] = r["f8_across"] - 4 * max(r["f8_along"], 0.0)
    if all(sc.values()):
        r["seconds"] = sum(seconds_of(s.dir) for s in sc.values())
    return r


def write_table(path, names, rows):
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write("\t".join(names) + "\n")
        for row in rows:
            f.write("\t".join(v if isinstance(v, str) else f"{v:.10g}" for v in row) + "\n")
    os.replace(tmp, path)


def size_effect(base, sizes, seeds, undeformed=()):
    """size-effect.tsv (one row per size: mean, sd and n of every quantity,
    the ensemble ratios of F7 and F8), seeds.tsv (every seed) and
    REPORT.md of the size-effect runs in base; sizes in undeformed have
    only the undeformed specimen (the loaded quantities are NaN, n 0)."""
    keys = [k for k, _, _ in SIZE_METRICS]
    seed_rows, rows = [], []
    for n in sorted(set(sizes) | set(undeformed)):
        per = [size_effect_seed(base, n, s) for s in seeds]
        for s, r in zip(seeds, per):
            seed_rows.append([str(n), str(s), r["grains"]] + [r[k] for k in keys])
        row = [str(n), mean_sd([r["grains"] for r in per])[0]]
        row.append(float(sum(1 for r in per if np.isfinite(r["log10_aniso"]))))
        for k in keys:
            row.extend(mean_sd([r[k] for r in per]))
        m1, m6 = mean_sd([r["f7_red_1"] for r in per])[0], mean_sd([r["f7_red_06"] for r in per])[0]
        row.append(safe_ratio(m6, m1))
        ma, mc = mean_sd([r["f8_along"] for r in per])[0], mean_sd([r["f8_across"] for r in per])[0]
        row.append(safe_ratio(mc, ma))
        rows.append(row)
    names = ["grains", "grains_actual", "seeds"]
    for k in keys:
        names += [k + "_mean", k + "_sd", k + "_n"]
    names += ["f7_ensemble_ratio", "f8_ensemble_ratio"]
    write_table(os.path.join(base, "seeds.tsv"), ["grains", "seed", "grains_actual"] + keys, seed_rows)
    text = size_effect_section(names_rows_to_table(names, rows), level=1)
    tmp = os.path.join(base, "REPORT.md.tmp")
    with open(tmp, "w") as f:
        f.write("\n".join(text) + "\n")
    os.replace(tmp, os.path.join(base, "REPORT.md"))
    # the make target last
    write_table(os.path.join(base, "size-effect.tsv"), names, rows)


def names_rows_to_table(names, rows):
    return {n: np.array([float(r[i]) for r in rows]) for i, n in enumerate(names)}


def aniso_sd_text(t, i):
    """The seed sd of log10(k_yy/k_xx) at size i: n/a from fewer than 2 seeds
    (one seed has no scatter to compare with the target)."""
    if t["log10_aniso_n"][i] < 2:
        return "n/a (fewer than 2 seeds)"
    return f"{t['log10_aniso_sd'][i]:.3f}"


def recommended_size(t):
    """The smallest size whose seed sd of log10(k_yy/k_xx) is below the
    target (with at least 2 seeds), or None; and the text line."""
    ok = [i for i in range(len(t["grains"]))
          if t["log10_aniso_n"][i] >= 2 and t["log10_aniso_sd"][i] < ANISO_SD_TARGET]
    if ok:
        i = min(ok, key=lambda j: t["grains"][j])
        return int(t["grains"][i]), (
            f"**Recommended specimen size: {int(t['grains'][i])} grains** (`GRAINS={int(t['grains'][i])}`), "
            f"the smallest size run whose seed standard deviation of log10(k_yy/k_xx) of the undeformed "
            f"specimen is below {ANISO_SD_TARGET} ({t['log10_aniso_sd'][i]:.3f} over "
            f"{int(t['log10_aniso_n'][i])} seeds).")
    j = int(np.argmax(t["grains"]))
    return None, (f"**No size run reaches the target**: the seed standard deviation of "
                  f"log10(k_yy/k_xx) is {aniso_sd_text(t, j)} at the largest size run, "
                  f"{int(t['grains'][j])} grains (target below {ANISO_SD_TARGET}); run larger "
                  f"`SIZES`.")


def ms_of(t, k, i):
    return (float(t[k + "_mean"][i]), float(t[k + "_sd"][i]), int(t[k + "_n"][i]))


def size_effect_section(t, level=2, date=""):
    h = "#" * level
    out = []
    w = out.append
    sizes = [int(x) for x in t["grains"]]
    w(f"{h} The claims against the specimen size (`make size-effect`)\n")
    if date:
        w(f"From the run of {date} (`make size-effect`; make paper does not remake it).\n")
    w("The same specimens (seeds) at each size: `pack --grains N` in a box of the paper's aspect "
      "1:2, biaxial (Table 2; F1, F2, F5, F7 at K/K0 = 1.0) and biaxial with K/K0 = 0.6 (F7), "
      "uniaxial-parallel and uniaxial-perpendicular (Table 3; F8); at the sizes of "
      "`SIZES_UNDEFORMED` only the undeformed specimen (n/a: not run). The undeformed "
      "permeabilities and flow shares come from the undeformed specimen solved with "
      "`flow --pressures` (its k is frame 0 of every run): the conduit flow q = g (p_a - p_b), "
      "g = pi r^4 / (8 l), and the share is the sum of the largest 1 % of |q| over the sum of all "
      "|q| (a uniform network in which half the conduits carry the flow equally gives 0.02). "
      "Each cell: mean ± sample sd over the seeds (n). Tables: `size-effect/size-effect.tsv`, "
      "per seed `size-effect/seeds.tsv`; figure `size-effect/size-effect.png`.\n")
    w("| quantity | " + " | ".join(f"{n} grains" for n in sizes) + " |")
    w("| --- | " + " | ".join("---:" for _ in sizes) + " |")
    w("| grains packed (mean) | " + " | ".join(f"{x:.0f}" for x in t["grains_actual"]) + " |")
    w("| seeds | " + " | ".join(f"{int(x)}" for x in t["seeds"]) + " |")
    for k, lbl, dg in SIZE_METRICS:
        cells = []
        for i in range(len(sizes)):
            m, sd, nn = ms_of(t, k, i)
            cells.append("n/a" if nn == 0 else (f"{m:.{dg}f}" if nn == 1 else f"{m:.{dg}f} ± {sd:.{dg}f}"))
        w(f"| {lbl} | " + " | ".join(cells) + " |")
    w("")
    w("Ensemble ratios (as in the main table): F7 ratio of the mean reductions "
      + ", ".join(f"{n}: {g3(t['f7_ensemble_ratio'][i])}" for i, n in enumerate(sizes))
      + "; F8 across over along "
      + ", ".join(f"{n}: {g3(t['f8_ensemble_ratio'][i])}" for i, n in enumerate(sizes)) + ".\n")
    w(f"{h}# Seed scatter against the effect, per size\n")
    w("For each claim's test (an interval for a per-seed quantity, the tests of the main table), "
      "the margin is the signed distance of the mean over the seeds from the nearest bound of the "
      "interval (> 0: the mean passes). **scatter > effect** when the seed sd is at least |margin|: "
      "one specimen of that size can fall on either side of the test, so a single run does not "
      "decide the claim. 'mean resolved' when |margin| > 2 sd / sqrt(n): the n seeds decide it.\n")
    w("| claim | test | " + " | ".join(f"{n} grains" for n in sizes) + " |")
    w("| --- | --- | " + " | ".join("---" for _ in sizes) + " |")
    for k, claim, test, lo, hi in SIZE_CLAIMS:
        cells = []
        for i in range(len(sizes)):
            ms = ms_of(t, k, i)
            cells.append("n/a" if ms[2] == 0 else f"{g3(ms[0])} ± {g3(ms[1])}: " + scatter_cell(ms, lo, hi))
        w(f"| {claim} | {test} | " + " | ".join(cells) + " |")
    w("")
    w("Seed sd of log10(k_yy/k_xx) of the undeformed specimen: "
      + ", ".join(f"{n} grains {aniso_sd_text(t, i)}" for i, n in enumerate(sizes)) + ".\n")
    w(recommended_size(t)[1])
    return out


def grains_of(s):
    """Grains of a run: the rows of its undeformed specimen table
    (crack-stats --specimen-at 0), or NaN."""
    idx = read_tsv(os.path.join(s.dir, "specimen_index.tsv"))
    if not idx or "grains_file" not in idx:
        return math.nan
    for name, gf in zip(idx["name"], idx["grains_file"]):
        if str(name) in ("0", "0.0"):
            p = os.path.join(s.dir, str(gf))
            if os.path.exists(p):
                with open(p) as f:
                    return float(sum(1 for l in f if l.strip() and not l.startswith("#")) - 1)
    return math.nan


def size_run_text(seeds):
    if not seeds:
        return "not run"
    g = mean_sd([grains_of(s) for s in seeds])
    gtxt = f"{g[0]:.0f} grains" if g[2] else "size unknown"
    return f"{gtxt}, {len(seeds)} seed{'s' if len(seeds) != 1 else ''}"


def size_effect_from(results):
    p = os.path.join(results, "size-effect", "size-effect.tsv")
    if not os.path.exists(p):
        return None
    return read_tsv(p)


# --- stress paths -------------------------------------------------
PRESETS = ("strong", "medium", "weak")
EQUAL_LEVELS = (0.25, 0.5, 0.75)


def envelope_idx(x):
    """Rows that set a new largest x (the loading envelope; row 0 included)."""
    idx, top = [], -np.inf
    for i, v in enumerate(x):
        if np.isfinite(v) and v > top:
            top = v
            idx.append(i)
    return idx


def first_crushing(s):
    """Index of the first grain crushing (Eq. 3), or None."""
    m = s.curve.get("mode", np.array([]))
    return next((i for i, v in enumerate(m) if v == "grain"), None)


def crushed_first(s):
    """A grain crushed at or before the peak."""
    g = first_crushing(s)
    return g is not None and g <= s.ipeak


def crushing_end(s):
    """Index of the first grain crushing, or of the peak if earlier."""
    g = first_crushing(s)
    return min(g, s.ipeak) if g is not None else s.ipeak


def mean_stress(s):
    return 0.5 * (s.col("axial_stress") + s.col("lateral_stress"))


def hydro_curve(s):
    """(mean stress, k_yy/k0) along the envelope up to crushing."""
    end = crushing_end(s)
    sm, k = mean_stress(s)[: end + 1], s.col("kyy_rel")[: end + 1]
    idx = envelope_idx(sm)
    return sm[idx], k[idx]


def k_rise_along(k):
    """Largest rise of k above its running minimum."""
    lo, rise = np.inf, 0.0
    for v in k:
        if np.isfinite(v):
            lo = min(lo, v)
            rise = max(rise, v - lo)
    return rise


def seeds_in(base, scene, seeds):
    out = []
    for n in seeds:
        d = os.path.join(base, scene, f"seed-{n}")
        if os.path.exists(os.path.join(d, "curve.tsv")):
            sd = Seed(d)
            if sd.n > 1:
                out.append(sd)
    return out


def verdict_list(pairs):
    """'holds in k of n (seed-1 yes, ...)' from [(name, bool or None)]."""
    v = [(n, b) for n, b in pairs if b is not None]
    if not v:
        return "n/a"
    k = sum(1 for _, b in v if b)
    per = ", ".join(f"{n.replace('seed-', 's')} {'yes' if b else 'no'}" for n, b in v)
    text = f"holds in {k} of {len(v)} ({per})"
    return text if 2 * k >= len(v) else f"**{text}**"


def mc_fit(conf, peak):
    """sigma_1 = sigma_c + q sigma_3 (least squares); phi, c of Mohr-Coulomb."""
    c, p = np.array(conf, float), np.array(peak, float)
    ok = np.isfinite(c) & np.isfinite(p)
    if ok.sum() < 2:
        return (math.nan,) * 4
    q, sc = np.polyfit(c[ok], p[ok], 1)
    if not (q > 1):
        return (sc, q, math.nan, math.nan)
    phi = math.asin((q - 1) / (q + 1))
    return (sc, q, math.degrees(phi), sc / (2 * math.sqrt(q)))


def paths_tables(base, case_name, seeds, confs, ratios):
    """The per-case tables (summary.tsv, and envelope.tsv / fit.tsv,
    ratio.tsv, equal-stress.tsv) of the stress paths."""
    d = os.path.join(base, case_name)
    os.makedirs(d, exist_ok=True)
    if case_name == "hydrostatic":
        rows = []
        for p in PRESETS:
            for s in seeds_in(base, f"hydrostatic/{p}", seeds):
                sm, k = hydro_curve(s)
                rows.append([p, s.name, g3(float(sm[-1])), g3(float(k[-1])), g3(k_rise_along(k)),
                             str(int(s.stats.get("grain", 0)))])
        write_table(os.path.join(d, "paths.tsv"),
                    ["preset", "seed", "crushing_mean_stress", "kyy_rel_at_crushing",
                     "largest_k_rise", "grain_events"], rows)
        eq = []
        for name, ks in equal_stress(base, seeds):
            eq.append([name] + [g3(v) for v in ks])
        write_table(os.path.join(d, "equal-stress.tsv"),
                    ["seed"] + [f"{p}_{l:g}" for l in EQUAL_LEVELS for p in PRESETS], eq)
    elif case_name == "confined":
        rows, env, per_seed = [], [], {}
        for c in confs:
            pk = []
            for s in seeds_in(base, f"confined/s{c}", seeds):
                v = float(s.col("axial_stress")[s.ipeak])
                pk.append(v)
                per_seed.setdefault(s.name, []).append((float(c), v))
                rows.append([c, s.name, g3(v), g3(k_at_peak(s)), g3(1 - min_pre_peak(s)),
                             str(int(s.stats.get("cascade", 0)))])
            m = mean_sd(pk)
            env.append([c, f"{m[0]:.9g}", f"{m[1]:.9g}", str(m[2])])
        write_table(os.path.join(d, "paths.tsv"),
                    ["confinement", "seed", "peak_axial_stress", "kyy_rel_at_peak",
                     "largest_pre_peak_reduction", "cascade_events"], rows)
        write_table(os.path.join(d, "envelope.tsv"),
                    ["confinement", "peak_mean", "peak_sd", "seeds"], env)
        fits = [["fit"] + [f"{v:.9g}" for v in mc_fit([float(e[0]) for e in env],
                                                       [float(e[1]) for e in env])]]
        for name, pts in sorted(per_seed.items()):
            fits.append([name] + [f"{v:.9g}" for v in mc_fit([p[0] for p in pts],
                                                              [p[1] for p in pts])])
        write_table(os.path.join(d, "fit.tsv"), ["which", "sigma_c", "q", "phi_deg", "cohesion"],
                    fits)
    elif case_name == "ratio-sweep":
        rows, tab = [], []
        for r in ratios:
            red, kp = [], []
            for s in seeds_in(base, f"ratio-sweep/r{r}", seeds):
                red.append(1 - min_pre_peak(s))
                kp.append(k_at_peak(s))
                rows.append([r, s.name, g3(red[-1]), g3(kp[-1])])
            a, b = mean_sd(red), mean_sd(kp)
            tab.append([r, f"{a[0]:.9g}", f"{a[1]:.9g}", f"{b[0]:.9g}", f"{b[1]:.9g}", str(a[2])])
        write_table(os.path.join(d, "paths.tsv"),
                    ["ratio", "seed", "largest_pre_peak_reduction", "kyy_rel_at_peak"], rows)
        write_table(os.path.join(d, "ratio.tsv"),
                    ["ratio", "reduction_mean", "reduction_sd", "kpeak_mean", "kpeak_sd",
                     "seeds"], tab)
    elif case_name == "lab-path":
        rows = []
        for s in seeds_in(base, "lab-path", seeds):
            path_curve(s)
            rows.append([s.name, g3(float(np.nanmax(s.col("axial_stress")))),
                         g3(float(np.nanmin(s.col("kyy_rel")))), g3(float(s.col("kyy_rel")[-1])),
                         g3(float(np.nanmin(s.col("kxx_rel")))),
                         str(int(s.stats.get("stages", 0))), str(int(s.stats.get("contact", 0)))])
        write_table(os.path.join(d, "paths.tsv"),
                    ["seed", "largest_axial_stress", "smallest_kyy_rel", "last_kyy_rel",
                     "smallest_kxx_rel", "stages_completed", "contact_events"], rows)


def path_curve(s):
    """seed/path-curve.tsv: the events (critical states) and the stage ends
    (stages.tsv: the states reached between events, the unloading and
    reloading) in order, in curve.tsv's columns 1-6."""
    st = os.path.join(s.dir, "stages.tsv")
    ends = read_tsv(st) if os.path.exists(st) else {}
    c = s.curve
    rows = [(float(c["event"][i]), 0, [c[k][i] for k in ("event", "load_factor", "load_rel",
            "axial_stress", "lateral_stress", "axial_strain")]) for i in range(s.n)]
    for j in range(len(ends.get("stage", []))):
        rows.append((float(ends["event"][j]), 1, [ends["event"][j], math.nan, math.nan,
                     ends["axial_stress"][j], ends["lateral_stress"][j], ends["axial_strain"][j]]))
    rows.sort(key=lambda r: (r[0], r[1]))
    write_table(os.path.join(s.dir, "path-curve.tsv"),
                ["event", "load_factor", "load_rel", "axial_stress", "lateral_stress",
                 "axial_strain"], [[f"{v:.9g}" for v in r[2]] for r in rows])


def equal_stress(base, seeds):
    """Per seed: k_yy/k0 of each preset at EQUAL_LEVELS x the smallest of the
    presets' crushing mean stresses (hydrostatic loading)."""
    by = {p: {s.name: s for s in seeds_in(base, f"hydrostatic/{p}", seeds)} for p in PRESETS}
    out = []
    for name in sorted(set.intersection(*[set(v) for v in by.values()]) if all(by.values()) else []):
        curves = {p: hydro_curve(by[p][name]) for p in PRESETS}
        top = min(float(c[0][-1]) for c in curves.values())
        ks = []
        for lv in EQUAL_LEVELS:
            for p in PRESETS:
                sm, k = curves[p]
                ks.append(float(np.interp(lv * top, sm, k)))
        out.append((name, ks))
    return out


def f11_row(base, seeds, w, label="F11 near-hydrostatic loading: k decreases monotonically with "
            "pressure", fig="stress-paths/hydrostatic/k-stress"):
    """The row of F11 (hydrostatic/medium under base); False when not run."""
    hy = seeds_in(base, "hydrostatic/medium", seeds)
    if hy:
        curves = [(s.name, hydro_curve(s)) for s in hy]
        kc = mean_sd([float(c[1][-1]) for _, c in curves])
        # the seed sd is the tolerance: from fewer than 2 seeds there is none (n/a)
        tol = kc[1] if kc[2] > 1 else None
        rises = mean_sd([k_rise_along(c[1]) for _, c in curves])
        # what the end of the envelope is: a grain crushing, or the peak where none came first
        crushed = sum(1 for s in hy if crushed_first(s))
        end = ("crushing" if crushed == len(hy) else "the peak (no grain crushed)" if crushed == 0
               else f"crushing or the peak (crushing in {crushed} of {len(hy)} seeds)")
        w(f"| {label} | "
          f"\"for near-hydrostatic loading permeability continues to decrease\" | k_yy/k0 at "
          f"{end} (mean stress {fmt(mean_sd([float(c[0][-1]) for _, c in curves]))}) "
          f"{fmt(kc, 3)}; largest rise above the running minimum {fmt(rises, 4)} | k_yy/k0 "
          f"non-increasing in mean stress along the envelope up to the first grain crushing "
          f"(or the peak): largest rise <= the seed sd of k_yy/k0 at that end "
          f"({'n/a: fewer than 2 seeds' if tol is None else f'{tol:.3g}'}) | "
          f"{verdict_list([(n, None if tol is None else k_rise_along(c[1]) <= tol) for n, c in curves])} | "
          f"{fig} |")
        return True
    return False


def f12_row(base, seeds, w, label="F12 at increasing deviatoric stress the reduction is counteracted",
            fig="stress-paths/ratio-sweep/ratio"):
    """The row of F12 (ratio-sweep/r1, r8 under base); False when not run."""
    rs = {r: {s.name: s for s in seeds_in(base, f"ratio-sweep/r{r}", seeds)} for r in ("1", "8")}
    if rs["1"] and rs["8"]:
        names = sorted(set(rs["1"]) & set(rs["8"]))
        red = {r: mean_sd([1 - min_pre_peak(rs[r][n]) for n in names]) for r in rs}
        kp = {r: mean_sd([k_at_peak(rs[r][n]) for n in names]) for r in rs}
        ok = [(n, (1 - min_pre_peak(rs["8"][n])) < (1 - min_pre_peak(rs["1"][n])) and
               k_at_peak(rs["8"][n]) > k_at_peak(rs["1"][n])) for n in names]
        w(f"| {label} | \"compression-"
          f"induced permeability reduction is counteracted by enlargement of additional flow "
          f"channels\" | largest pre-peak reduction 1 - k_yy/k0: ratio 1 {fmt(red['1'], 3)}, "
          f"ratio 8 {fmt(red['8'], 3)}; k_yy/k0 at the peak: ratio 1 {fmt(kp['1'], 3)}, ratio 8 "
          f"{fmt(kp['8'], 3)} (ratios 2, 4: {fig.split('stress-paths/', 1)[-1]}.tsv) | reduction at ratio 8 < at "
          f"ratio 1 and k_yy/k0 at the peak at ratio 8 > at ratio 1 | {verdict_list(ok)} | "
          f"{fig} |")
        return True
    return False


FRICTIONAL_REFUSED = ("The frictional model (`assemble --model frictional`, rows \"frictional model\"; "
                      "same specimens, seeds and stop rule, results/stress-paths/frictional/) runs "
                      "the proportional paths only: load-step refuses it under non-proportional loading "
                      "(`--loading confined`, `--path`: exit 2; assemble accepts the stream), so the "
                      "confined and lab-path scenes have no frictional variant.")


def paths_claims(base, seeds, w):
    """The rows of F11, F12 and F10 at equal stress (one table)."""
    w("| claim | paper | measured | test | verdict (per seed) | figure |")
    w("| --- | --- | --- | --- | --- | --- |")
    if not f11_row(base, seeds, w):
        w("| F11 | k decreases with pressure | not run (n/a) | | | |")
    fr = os.path.join(base, "frictional")
    fric = os.path.isdir(fr)
    if fric:
        f11_row(fr, seeds, w, "F11, frictional model", "stress-paths/frictional/hydrostatic/k-stress")
    if not f12_row(base, seeds, w):
        w("| F12 | reduction counteracted | not run (n/a) | | | |")
    if fric:
        f12_row(fr, seeds, w, "F12, frictional model", "stress-paths/frictional/ratio-sweep/ratio")
    eq = equal_stress(base, seeds)
    if eq:
        np_ = len(PRESETS)
        mid = EQUAL_LEVELS.index(0.5)
        red = {p: mean_sd([1 - ks[mid * np_ + j] for _, ks in eq]) for j, p in enumerate(PRESETS)}
        ok = []
        for name, ks in eq:
            good = True
            for li in range(len(EQUAL_LEVELS)):
                st, me, we = ks[li * np_: li * np_ + np_]
                good &= we < me < st
            ok.append((name, good))
        w(f"| F10 at equal stress: weaker cementation, larger k reduction | weak > strong (Fig. 14, "
          f"against confining stress) | hydrostatic loading, 1 - k_yy/k0 at half the smallest "
          f"crushing mean stress of the three presets: strong {fmt(red['strong'], 4)}, medium "
          f"{fmt(red['medium'], 4)}, weak {fmt(red['weak'], 4)} | k_yy/k0 weak < medium < strong "
          f"at 0.25, 0.5 and 0.75 of that stress | {verdict_list(ok)} | "
          f"stress-paths/hydrostatic/k-stress |")
    else:
        w("| F10 at equal stress | weak > strong | not run (n/a) | | | |")
    if fric:
        w("\n" + FRICTIONAL_REFUSED)


def paths_report(base, case_name, seeds, confs, ratios):
    paths_tables(base, case_name, seeds, confs, ratios)
    out = []
    w = out.append
    w("# Stress paths of the laboratory\n")
    w("Generated by `pipelines/report.py --paths` from `results/stress-paths/` (`make hydrostatic "
      "confined ratio-sweep lab-path`); the cases not run are marked n/a. Mechanics: "
      "`docs/MODEL-mechanics.md`, \"Non-proportional loading\". Each claim's test is applied to "
      "every seed; the verdict lists them (bold: fewer than half).\n")
    paths_claims(base, seeds, w)
    fit = os.path.join(base, "confined", "fit.tsv")
    if os.path.exists(fit):
        t = read_tsv(fit)
        env = read_tsv(os.path.join(base, "confined", "envelope.tsv"))
        w("\n## Failure envelope (make confined)\n")
        w("| confining stress | peak axial stress |")
        w("| --- | --- |")
        for c, m, sd, n in zip(env["confinement"], env["peak_mean"], env["peak_sd"], env["seeds"]):
            w(f"| {c:g} | {fmt((m, sd, int(n)))} |")
        names = list(t["which"])
        i = names.index("fit")
        w(f"\nMohr-Coulomb fit to the means, sigma_1 = sigma_c + q sigma_3: sigma_c "
          f"{g3(t['sigma_c'][i])}, q {g3(t['q'][i])}, friction angle {g3(t['phi_deg'][i])} deg, "
          f"cohesion {g3(t['cohesion'][i])}; per seed: " + "; ".join(
              f"{n}: phi {g3(t['phi_deg'][j])} deg, c {g3(t['cohesion'][j])}"
              for j, n in enumerate(names) if n != "fit") + ".")
    lab = os.path.join(base, "lab-path", "paths.tsv")
    if os.path.exists(lab):
        t = read_tsv(lab)
        w("\n## Multi-stage path (make lab-path)\n")
        w("| seed | largest axial stress | smallest k_yy/k0 | last k_yy/k0 | smallest k_xx/k0 | "
          "stages completed | contact events |")
        w("| --- | --- | --- | --- | --- | --- | --- |")
        for j in range(len(t["seed"])):
            w("| " + " | ".join(str(t[k][j]) for k in t) + " |")
    with open(os.path.join(base, "REPORT.md"), "w") as f:
        f.write("\n".join(out) + "\n")


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "--ensemble":
        ensemble(sys.argv[2])
    elif len(sys.argv) in (5, 6) and sys.argv[1] == "--size-effect":
        try:
            sizes = [int(x) for x in sys.argv[3].split(",")]
            seeds = [int(x) for x in sys.argv[4].split(",")]
            u = sys.argv[5] if len(sys.argv) == 6 else "-"
            undeformed = [] if u == "-" else [int(x) for x in u.split(",")]
        except ValueError:
            sys.stderr.write(__doc__)
            sys.exit(2)
        size_effect(sys.argv[2], sizes, seeds, undeformed)
    elif len(sys.argv) == 7 and sys.argv[1] == "--paths":
        paths_report(sys.argv[2], sys.argv[3], [int(x) for x in sys.argv[4].split(",")],
                     sys.argv[5].split(","), sys.argv[6].split(","))
    elif len(sys.argv) == 2 and not sys.argv[1].startswith("-"):
        report(sys.argv[1])
    elif len(sys.argv) == 4 and sys.argv[1] == "--earlier" and not sys.argv[3].startswith("-"):
        report(sys.argv[3], [c for c in sys.argv[2].split(",") if c])
    else:
        sys.stderr.write(__doc__)
        sys.exit(2)
