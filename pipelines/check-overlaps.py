# SPDX-License-Identifier: GPL-2.0-or-later
"""Overlaps of every pair of grains at every frame of a load-step run,
computed afresh from the frames' positions, independently of the run's own
max_overlap_ratio: the packed centres and radii from the
assembled stream's grains section, the total displacement of each frame
from the run's displacements section (both read through dem-cat), and for
every pair (i, j) the overlap (r_i + r_j - |x_i - x_j|) / min(r_i, r_j);
and every grain's penetration into the bottom and top platens (their
positions u_bottom, box_height + u_top from the frame), (r - gap) / r.

Usage: check-overlaps.py DEM_CAT ASSEMBLED.dem RUN.dem [TOL]
Prints one line per frame (frame, event, axial strain, largest overlap, its
pair, largest platen penetration, its grain) and a last line `max_overlap R
pair I J frame F platen P grain G frame H`; exits 1 when R or P >= TOL
(default 0.05), 2 on bad usage or data."""
import subprocess
import sys

import numpy as np


def section(dem_cat, path, name):
    out = subprocess.run([dem_cat, "--section", name, path], check=True,
                         capture_output=True, text=True).stdout.splitlines()
    head = out[0].split("\t")
    rows = [line.split("\t") for line in out[1:] if line]
    return head, rows


def worst_pair(x, y, r):
    """The largest overlap over every pair, and the pair (row blocks)."""
    n = len(r)
    best, bi, bj = -np.inf, -1, -1
    for a in range(0, n, 256):
        dx = x[a:a + 256, None] - x[None, :]
        dy = y[a:a + 256, None] - y[None, :]
        d = np.hypot(dx, dy)
        ov = (r[a:a + 256, None] + r[None, :] - d) / np.minimum(r[a:a + 256, None], r[None, :])
        rows = np.arange(a, min(a + 256, n))
        ov[np.arange(len(rows))[:, None] >= (np.arange(n)[None, :] - a)] = -np.inf  # j > i only
        k = np.unravel_index(np.argmax(ov), ov.shape)
        if ov[k] > best:
            best, bi, bj = ov[k], rows[k[0]], k[1]
    return best, bi, bj


def main(argv):
    if len(argv) not in (4, 5):
        sys.stderr.write(__doc__)
        return 2
    dem_cat, assembled, run = argv[1:4]
    tol = float(argv[4]) if len(argv) == 5 else 0.05
    gh, grows = section(dem_cat, assembled, "grains")
    gi = {k: gh.index(k) for k in ("id", "x", "y", "r")}
    ids = np.array([int(g[gi["id"]]) for g in grows])
    x0 = np.array([float(g[gi["x"]]) for g in grows])
    y0 = np.array([float(g[gi["y"]]) for g in grows])
    r = np.array([float(g[gi["r"]]) for g in grows])
    if not np.array_equal(ids, np.arange(len(ids))):
        sys.stderr.write("check-overlaps: grain ids are not 0..n-1\n")
        return 2
    H = float(subprocess.run([dem_cat, "--header", "box_height", assembled], check=True,
                             capture_output=True, text=True).stdout.strip())
    fh, frows = section(dem_cat, run, "frames")
    dh, drows = section(dem_cat, run, "displacements")
    fcol = {k: fh.index(k) for k in ("frame", "event", "axial_strain", "u_bottom", "u_top")}
    dcol = {k: dh.index(k) for k in ("frame", "grain", "ux", "uy")}
    disp = np.array([[float(d[dcol[k]]) for k in ("frame", "grain", "ux", "uy")] for d in drows])
    n = len(r)
    overall = (-np.inf, -1, -1, -1)
    platen = (-np.inf, -1, -1)
    for f in frows:
        fr = int(f[fcol["frame"]])
        sel = disp[disp[:, 0] == fr]
        if len(sel) != n:
            sys.stderr.write("check-overlaps: frame %d has %d of %d grains\n" % (fr, len(sel), n))
            return 2
        g = sel[:, 1].astype(int)
        ux = np.zeros(n)
        uy = np.zeros(n)
        ux[g], uy[g] = sel[:, 2], sel[:, 3]
        ov, i, j = worst_pair(x0 + ux, y0 + uy, r)
        y = y0 + uy
        pen = np.maximum((r - (y - float(f[fcol["u_bottom"]]))) / r,
                         (y + r - (H + float(f[fcol["u_top"]]))) / r)
        pg = int(np.argmax(pen))
        print("frame\t%d\tevent\t%s\tstrain\t%s\tmax_overlap\t%.6g\tpair\t%d\t%d\tplaten\t%.6g\tgrain\t%d"
              % (fr, f[fcol["event"]], f[fcol["axial_strain"]], ov, i, j, pen[pg], pg))
        if ov > overall[0]:
            overall = (ov, i, j, fr)
        if pen[pg] > platen[0]:
            platen = (pen[pg], pg, fr)
    print("max_overlap\t%.6g\tpair\t%d\t%d\tframe\t%d\tplaten\t%.6g\tgrain\t%d\tframe\t%d"
          % (overall + platen))
    return 1 if overall[0] >= tol or platen[0] >= tol else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
