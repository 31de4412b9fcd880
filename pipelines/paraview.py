#!/usr/bin/python3
# SPDX-License-Identifier: GPL-2.0-or-later
"""Convert a DEM stream (text or binary encoding, docs/FORMAT.md) into a
time series ParaView opens directly: three .pvd collections of .vtu files,
one time step per frame of the stream:

  NAME_grains.pvd  grains as points (vertex cells): radius, displacement
                   (vector, mm), rotation (rad), broken (grain fractured)
  NAME_bonds.pvd   bonds as lines between grain centres (or to the platen):
                   width, length, gap, state (0 intact, 1 tensile, 2 shear,
                   3 broken by a grain fracture), failed_event; point data
                   displacement so "Warp By Vector" deforms the lines
  NAME_pores.pvd   pores (points: area) and conduits (lines between pore
                   centroids, or to the reservoir wall): radius, length,
                   conductance r^4/l (Eq. 4); the pore network is written
                   once and shown at every time step

The state at the frame of event e is the one of that frame's solution: the
failures of events 1..e-1 applied, e not yet (docs/FORMAT.md).  A stream
without frames gives one time step (the undeformed specimen).

usage: /usr/bin/python3 paraview.py [--out DIR] [--name NAME] [FILE]
       (FILE or standard input; DIR default '.', NAME default 'specimen')
Run with Debian's /usr/bin/python3 (numpy and meshio).
"""
import os
import struct
import sys
import xml.sax.saxutils

import numpy as np

PROG = "paraview.py"
WALL_BOTTOM, WALL_TOP, WALL_LEFT, WALL_RIGHT = -1, -2, -3, -4


class StreamError(Exception):
    pass


def fail(msg, status=1):
    sys.stderr.write("%s: %s\n" % (PROG, msg))
    sys.exit(status)


def read_stream(data, source):
    """Return (header dict, {section: {column: numpy array}}) of a stream."""
    pos = 0
    line_no = 0

    def next_line():
        nonlocal pos, line_no
        end = data.find(b"\n", pos)
        if end < 0:
            raise StreamError("%s:%d: truncated stream (no end_stream line)" % (source, line_no + 1))
        line = data[pos:end].decode("utf-8", "replace")
        pos = end + 1
        line_no += 1
        return line

    if not data:
        raise StreamError("%s:0: empty input" % source)
    magic = next_line().split()
    if len(magic) != 3 or magic[0] != "DEMSTREAM":
        raise StreamError("%s:1: not a DEM stream" % source)
    if magic[1] != "1":
        raise StreamError("%s:1: unsupported format version %s" % (source, magic[1]))
    if magic[2] not in ("text", "binary"):
        raise StreamError("%s:1: unknown encoding '%s'" % (source, magic[2]))
    binary = magic[2] == "binary"
    header = {}
    while True:
        line = next_line()
        if line == "end_header":
            break
        key, _, value = line.partition(" ")
        if key != "history":
            header[key] = value
    sections = {}
    while True:
        line = next_line()
        if line == "end_stream":
            break
        f = line.split(" ")
        if f[0] != "section" or len(f) != (5 if binary else 3):
            raise StreamError("%s:%d: expected 'section NAME ROWS' or end_stream" % (source, line_no))
        name, rows = f[1], int(f[2])
        cols = next_line().split("\t")
        types = next_line().split("\t")
        if len(types) != len(cols):
            raise StreamError("%s:%d: %d types for %d columns" % (source, line_no, len(types), len(cols)))
        if binary:
            nbytes = int(f[4])
            if nbytes != rows * len(cols) * 8:
                raise StreamError("%s: section %s: %d bytes for %d x %d cells" % (source, name, nbytes, rows, len(cols)))
            if pos + nbytes > len(data):
                raise StreamError("%s: section %s: got %d of %d bytes" % (source, name, len(data) - pos, nbytes))
            raw = data[pos:pos + nbytes]
            pos += nbytes
            if data[pos:pos + 1] != b"\n":  # the data block ends with a newline
                raise StreamError("%s: byte %d: section '%s' data not followed by a newline" % (source, pos, name))
            pos += 1
            table = {}
            ints = np.frombuffer(raw, dtype="<i8").reshape(rows, len(cols)) if rows else None
            flts = np.frombuffer(raw, dtype="<f8").reshape(rows, len(cols)) if rows else None
            for c, (cname, t) in enumerate(zip(cols, types)):
                if rows == 0:
                    table[cname] = np.zeros(0, dtype=np.int64 if t == "i" else float)
                else:
                    table[cname] = (ints if t == "i" else flts)[:, c].copy()
        else:
            cells = []
            for r in range(rows):
                fields = next_line().split("\t")
                if len(fields) != len(cols):
                    raise StreamError("%s:%d: section '%s': %d fields where %d columns are declared"
                                      % (source, line_no, name, len(fields), len(cols)))
                cells.append(fields)
            table = {}
            for c, (cname, t) in enumerate(zip(cols, types)):
                try:
                    vals = [row[c] for row in cells]
                    table[cname] = np.array([int(v) for v in vals], dtype=np.int64) if t == "i" \
                        else np.array([float(v) for v in vals], dtype=float)
                except ValueError as e:
                    raise StreamError("%s: section '%s', column '%s': %s" % (source, name, cname, e))
        sections[name] = table
    return header, sections


def need(sections, name, cols, source):
    if name not in sections:
        raise StreamError("%s: missing section '%s'" % (source, name))
    for c in cols:
        if c not in sections[name]:
            raise StreamError("%s: section '%s' has no column '%s'" % (source, name, c))
    return sections[name]


def bond_states(bonds, grains_n, events, upto_event):
    """State and failing event of each bond after the events < upto_event."""
    nb = len(bonds["id"])
    state = np.zeros(nb, dtype=np.int64)
    failed = np.zeros(nb, dtype=np.int64)
    grain_event = np.zeros(grains_n, dtype=np.int64)
    if events is not None:
        for ev, el, mode in zip(events["event"], events["element"], events["mode"]):
            if ev >= upto_event:
                break
            if mode == 3:
                if grain_event[el] == 0:
                    grain_event[el] = ev
            elif failed[el] == 0 or state[el] == 2:
                if failed[el] == 0:
                    failed[el] = ev
                state[el] = mode
    a, b = bonds["a"], bonds["b"]
    for k in range(nb):
        ge = [grain_event[a[k]]] + ([grain_event[b[k]]] if b[k] >= 0 else [])
        ge = [g for g in ge if g > 0]
        if ge and (failed[k] == 0 or min(ge) < failed[k]):
            failed[k] = min(ge)
            state[k] = 3
    return state, failed


def write_pvd(path, entries):
    with open(path, "w") as f:
        f.write('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">\n  <Collection>\n')
        for t, fname in entries:
            f.write('    <DataSet timestep="%s" part="0" file=%s/>\n'
                    % (repr(float(t)), xml.sax.saxutils.quoteattr(fname)))
        f.write("  </Collection>\n</VTKFile>\n")


def convert(data, source, outdir, name):
    import meshio

    header, sec = read_stream(data, source)
    try:
        W = float(header["box_width"])
        H = float(header["box_height"])
    except (KeyError, ValueError):
        raise StreamError("%s: header needs box_width and box_height" % source)
    grains = need(sec, "grains", ["id", "x", "y", "r"], source)
    bonds = need(sec, "bonds", ["id", "a", "b", "width", "length", "gap"], source)
    ng, nb = len(grains["id"]), len(bonds["id"])
    if nb and (bonds["a"].min() < 0 or bonds["a"].max() >= ng or bonds["b"].max() >= ng or bonds["b"].min() < -4):
        raise StreamError("%s: bonds name grains outside 0..%d or unknown walls" % (source, ng - 1))
    events = sec.get("events")
    if events is not None:
        need(sec, "events", ["event", "element", "mode"], source)
    frames = sec.get("frames")
    if frames is None:
        frames = {"frame": np.zeros(1, dtype=np.int64), "event": np.zeros(1, dtype=np.int64)}
    nf = len(frames["frame"])
    disp = sec.get("displacements")
    frame_row = {int(f): k for k, f in enumerate(frames["frame"])}
    ux = np.zeros((nf, ng))
    uy = np.zeros((nf, ng))
    rot = np.zeros((nf, ng))
    if disp is not None:
        need(sec, "displacements", ["frame", "grain", "ux", "uy", "rot"], source)
        for f, g, a, b, c in zip(disp["frame"], disp["grain"], disp["ux"], disp["uy"], disp["rot"]):
            if int(f) not in frame_row or not 0 <= g < ng:
                raise StreamError("%s: displacement of frame %d grain %d: no such frame or grain" % (source, f, g))
            k = frame_row[int(f)]
            ux[k, g], uy[k, g], rot[k, g] = a, b, c
    platen = {w: np.zeros(nf) for w in (WALL_BOTTOM, WALL_TOP, WALL_LEFT, WALL_RIGHT)}
    for w, col in ((WALL_BOTTOM, "u_bottom"), (WALL_TOP, "u_top"), (WALL_LEFT, "u_left"), (WALL_RIGHT, "u_right")):
        if col in frames:
            platen[w] = frames[col]
    os.makedirs(outdir, exist_ok=True)

    # bond geometry: grain centres, then one point per wall bond on its wall
    gx, gy = grains["x"], grains["y"]
    wall_bonds = [k for k in range(nb) if bonds["b"][k] < 0]
    pts = np.zeros((ng + len(wall_bonds), 3))
    pts[:ng, 0], pts[:ng, 1] = gx, gy
    lines = np.zeros((nb, 2), dtype=np.int64)
    lines[:, 0] = bonds["a"]
    wall_of_point = []
    for j, k in enumerate(wall_bonds):
        a, w = bonds["a"][k], bonds["b"][k]
        x, y = gx[a], gy[a]
        if w == WALL_BOTTOM:
            y = 0.0
        elif w == WALL_TOP:
            y = H
        elif w == WALL_LEFT:
            x = 0.0
        else:
            x = W
        pts[ng + j] = (x, y, 0)
        wall_of_point.append(w)
    grain_bonds = bonds["b"] >= 0
    lines[grain_bonds, 1] = bonds["b"][grain_bonds]
    for j, k in enumerate(wall_bonds):
        lines[k, 1] = ng + j

    grain_pts = np.zeros((ng, 3))
    grain_pts[:, 0], grain_pts[:, 1] = gx, gy
    entries = {"grains": [], "bonds": [], "pores": []}
    pores_file = None
    if "pores" in sec and "conduits" in sec:
        pores = need(sec, "pores", ["id", "x", "y", "area"], source)
        cond = need(sec, "conduits", ["id", "bond", "pore_a", "pore_b", "radius", "length"], source)
        npore, nc = len(pores["id"]), len(cond["id"])
        boundary = [k for k in range(nc) if cond["pore_b"][k] < 0]
        ppts = np.zeros((npore + len(boundary), 3))
        ppts[:npore, 0], ppts[:npore, 1] = pores["x"], pores["y"]
        plines = np.zeros((nc, 2), dtype=np.int64)
        plines[:, 0] = cond["pore_a"]
        inner = cond["pore_b"] >= 0
        plines[inner, 1] = cond["pore_b"][inner]
        if nc and (cond["pore_a"].max() >= npore or cond["pore_b"].max() >= npore or cond["pore_b"].min() < -4):
            raise StreamError("%s: conduits name pores outside 0..%d or unknown walls" % (source, npore - 1))
        for j, k in enumerate(boundary):
            a, w = cond["pore_a"][k], cond["pore_b"][k]
            x, y = pores["x"][a], pores["y"][a]
            if w == WALL_BOTTOM:
                y = 0.0
            elif w == WALL_TOP:
                y = H
            elif w == WALL_LEFT:
                x = 0.0
            else:
                x = W
            ppts[npore + j] = (x, y, 0)
            plines[k, 1] = npore + j
        area = np.concatenate([pores["area"], np.zeros(len(boundary))])
        is_reservoir = np.concatenate([np.zeros(npore, dtype=np.int64), np.ones(len(boundary), dtype=np.int64)])
        r, l = cond["radius"], cond["length"]
        mesh = meshio.Mesh(ppts, [("line", plines)],
                           point_data={"area": area, "reservoir": is_reservoir},
                           cell_data={"radius": [r], "length": [l],
                                      "conductance": [r ** 4 / l],  # Eq. 4
                                      "bond": [cond["bond"]],
                                      "boundary": [(cond["pore_b"] < 0).astype(np.int64)]})
        pores_file = "%s_pores.vtu" % name
        meshio.write(os.path.join(outdir, pores_file), mesh, file_format="vtu")

    for k in range(nf):
        t = int(frames["frame"][k])
        upto = int(frames["event"][k])
        broken = np.zeros(ng, dtype=np.int64)
        if events is not None:
            for ev, el, mode in zip(events["event"], events["element"], events["mode"]):
                if ev >= upto:
                    break
                if mode == 3:
                    broken[el] = 1
        du = np.zeros((ng, 3))
        du[:, 0], du[:, 1] = ux[k], uy[k]
        gmesh = meshio.Mesh(grain_pts, [("vertex", np.arange(ng, dtype=np.int64).reshape(-1, 1))],
                            point_data={"radius": grains["r"], "displacement": du,
                                        "rotation": rot[k], "broken": broken,
                                        "id": grains["id"]})
        gname = "%s_grains_%04d.vtu" % (name, t)
        meshio.write(os.path.join(outdir, gname), gmesh, file_format="vtu")
        state, failed = bond_states(bonds, ng, events, upto)
        bdu = np.zeros((len(pts), 3))
        bdu[:ng] = du
        for j, w in enumerate(wall_of_point):
            if w in (WALL_BOTTOM, WALL_TOP):
                bdu[ng + j, 1] = platen[w][k]
            else:
                bdu[ng + j, 0] = platen[w][k]
        bmesh = meshio.Mesh(pts, [("line", lines)], point_data={"displacement": bdu},
                            cell_data={"width": [bonds["width"]], "length": [bonds["length"]],
                                       "gap": [bonds["gap"]], "state": [state],
                                       "failed_event": [failed], "id": [bonds["id"]]})
        bname = "%s_bonds_%04d.vtu" % (name, t)
        meshio.write(os.path.join(outdir, bname), bmesh, file_format="vtu")
        entries["grains"].append((t, gname))
        entries["bonds"].append((t, bname))
        if pores_file:
            entries["pores"].append((t, pores_file))
    for part in ("grains", "bonds", "pores"):
        if entries[part]:
            write_pvd(os.path.join(outdir, "%s_%s.pvd" % (name, part)), entries[part])
    return nf


def main(argv):
    outdir, name, path = ".", "specimen", None
    i = 1
    while i < len(argv):
        a = argv[i]
        if a in ("-h", "--help"):
            sys.stdout.write(__doc__)
            return 0
        if a in ("--out", "--name"):
            if i + 1 >= len(argv):
                fail("option %s needs a value" % a, 2)
            if a == "--out":
                outdir = argv[i + 1]
            else:
                name = argv[i + 1]
            i += 2
            continue
        if a.startswith("--"):
            fail("unknown option '%s' (try --help)" % a, 2)
        if path is not None:
            fail("unexpected argument '%s' (try --help)" % a, 2)
        path = a
        i += 1
    try:
        if path is None or path == "-":
            data, source = sys.stdin.buffer.read(), "stdin"
        else:
            with open(path, "rb") as f:
                data = f.read()
            source = path
    except OSError as e:
        fail("%s: cannot open: %s" % (path, e.strerror))
    try:
        convert(data, source, outdir, name)
    except StreamError as e:
        fail(str(e))
    except (ValueError, IndexError, struct.error) as e:
        fail("%s: %s" % (source, e))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
