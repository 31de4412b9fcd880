#!/usr/bin/python3
# SPDX-License-Identifier: GPL-2.0-or-later
"""The share of the flow carried by the widest-flowing conduits of the
undeformed specimen: reads a `flow --pressures` stream (text or
binary; frame 0) and writes key TAB value lines to OUT (atomically):
grains, pores, conduits, kyy, kxx (from the permeability section) and, per
direction d in y, x, top1_d and top10_d, the shares of the largest 1 % and
10 % of the conduit flows.  Used by `make size-effect`
(pipelines/experiments.mk) for results/size-effect/n<N>/biaxial/seed-<S>/top-flow.tsv.

usage: top_flow.py STREAM OUT     (STREAM '-' for standard input)
Run with Debian's /usr/bin/python3 (numpy).
"""
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import paraview  # noqa: E402  (read_stream, need)


def top_flow(stream, out):
    """Share of the flow carried by the top 1 % (and 10 %) of conduits in
    the undeformed specimen of a `flow --pressures` stream (frame 0), per
    direction.  q = g (p_a - p_b), g = pi r^4 / (8 l) (docs/MODEL-flow.md);
    a boundary conduit's far end is its reservoir (inlet 1, outlet 0; the
    closed walls of that direction carry nothing); a pore left out of the
    solve (-1) carries nothing.  Share = sum of the largest ceil(f x
    conduits) |q| over the sum of |q| of all conduits.  The k from the
    inflow is checked against the permeability section (1e-8)."""
    src = "<stdin>" if stream == "-" else stream
    try:
        data = sys.stdin.buffer.read() if stream == "-" else open(stream, "rb").read()
        hdr, sec = paraview.read_stream(data, src)
        c = paraview.need(sec, "conduits", ("pore_a", "pore_b", "radius", "length"), src)
        pr = paraview.need(sec, "pressures", ("frame", "pore", "p_y", "p_x"), src)
        pm = paraview.need(sec, "permeability", ("frame", "kyy", "kxx"), src)
        gr = paraview.need(sec, "grains", ("id", "x", "y"), src)
        bd = paraview.need(sec, "bonds", ("a", "b"), src)
    except (paraview.StreamError, OSError) as e:
        sys.stderr.write(f"top_flow.py: {e}\n")
        sys.exit(1)
    npore = len(sec["pores"]["id"]) if "pores" in sec else 0
    f0 = pr["frame"] == 0
    g = math.pi * c["radius"] ** 4 / (8.0 * c["length"])
    a, b = c["pore_a"], c["pore_b"]
    W, H = float(hdr["box_width"]), float(hdr["box_height"])
    t = float(hdr["flow_layer_thickness"])
    # Darcy's cross-section (docs/MODEL-flow.md): the span of the centres of
    # the grains with a grain-grain bond (undeformed: frame 0), or the box
    SX, SY = W, H
    if hdr.get("flow_darcy_section", "box") == "span":
        gg = bd["b"] >= 0
        ids = np.unique(np.concatenate([bd["a"][gg], bd["b"][gg]])).astype(int)
        SX = float(np.ptp(gr["x"][ids])) if len(ids) else W
        SY = float(np.ptp(gr["y"][ids])) if len(ids) else H
    res = {"grains": len(gr["id"]), "pores": npore, "conduits": len(g)}
    for d, col, inlet, outlet, kcol, kfac in (("y", "p_y", -1, -2, "kyy", H / (SX * t)),
                                             ("x", "p_x", -3, -4, "kxx", W / (SY * t))):
        p = np.full(npore, -1.0)
        p[pr["pore"][f0]] = pr[col][f0]
        pa = p[a]
        pb = np.where(b >= 0, p[np.maximum(b, 0)], np.nan)
        pb = np.where(b == inlet, 1.0, np.where(b == outlet, 0.0, pb))
        live = (pa >= 0) & np.isfinite(pb) & (pb >= 0)
        q = np.where(live, g * (pa - np.where(np.isfinite(pb), pb, 0.0)), 0.0)
        qin = float(-q[(b == inlet) & live].sum())
        k_stream = float(pm[kcol][pm["frame"] == 0][0])
        k = qin * kfac
        if abs(k - k_stream) > 1e-8 * abs(k_stream) + 1e-300:
            sys.stderr.write(f"top_flow.py: {src}: k_{d}{d} from the pressures {k:.10g} is not the "
                             f"permeability section's {k_stream:.10g}\n")
            sys.exit(1)
        aq = np.sort(np.abs(q))[::-1]
        tot = float(aq.sum())
        res[f"k{d}{d}"] = k_stream
        for f, name in ((0.01, "top1"), (0.1, "top10")):
            m = max(1, int(math.ceil(f * len(aq))))
            res[f"{name}_{d}"] = float(aq[:m].sum()) / tot if tot > 0 else math.nan
    tmp = out + ".tmp"
    with open(tmp, "w") as fh:
        for k_, v in res.items():
            fh.write(f"{k_}\t{v:.10g}\n" if isinstance(v, float) else f"{k_}\t{v}\n")
    os.replace(tmp, out)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.stderr.write(__doc__)
        sys.exit(2)
    top_flow(sys.argv[1], sys.argv[2])
