#!/usr/bin/python3
# SPDX-License-Identifier: GPL-2.0-or-later
"""Convert a DEM stream (text or binary encoding, docs/FORMAT.md) into a
time series ParaView opens directly: three .pvd collections of .vtu files,
one time step per frame of the stream.  Every file has its points at the
reference positions and a point-data vector `displacement` (mm) of the
frame: "Warp By Vector" shows the deformed specimen (scale it up to see
strains of 1e-3).

  NAME_grains.pvd  grains as points (vertex cells): radius, displacement,
                   rotation (rad), broken (grain fractured), id
  NAME_bonds.pvd   bonds as lines between grain centres (or to the platen):
                   width, length, gap, id; state (load-step's bond_states:
                   0 intact, 1 tensile, 2 shear, 3 broken by a grain
                   fracture, 4 shear-broken with --shear-softening,
                   5 contact of --model frictional), mode of the failure
                   that brought it there (0 none, 1 tensile, 2 shear,
                   3 grain; a contact: its latest failure), failed_event,
                   shear_failures; dn, ds (normal and shear displacement,
                   mm); with a springs section, active; and with the kn, ks
                   columns of bond_states (load-step --frame-bonds
                   stiffness) the stiffness kn, ks of the frame's solve
                   (N/mm, as the stream has them) and the forces fn = kn dn,
                   fs = ks ds (N).  Without those columns the bonds are
                   exported without kn, ks, fn, fs, and a note on stderr
                   says so: the converter does not apply the bond law
                   itself.  A flat-joint stream (assemble --model
                   flat-joint) has one line per element, with its joint
                   and offset, and dn at the element's offset
                   (dn + s (rot_a - rot_b), lib/mech.c).
  NAME_pores.pvd   pores (points: area, pressures p_y, p_x, coalesced) and conduits
                   (lines between pore centroids, or to the reservoir
                   wall): per frame radius r = c_r (L + dn), length
                   l = c_l W, conductance pi r^4 / (8 l) (Eq. 4; dn along
                   the deformed line of centres when flow wrote
                   flow_geometry updated, as flow computed it) and, with
                   a pressures section (flow --pressures), the pressure at
                   both ends and the flow rate a -> b in each direction.
                   A pore moves with the mean displacement of the grains
                   of the bonds its conduits cross.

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


class Section(dict):
    """A section's columns (name -> numpy array), their types ('i', 'f')
    and where its rows are, for messages (as dem_where in lib/stream.c):
    'file:line' of a text row, 'file: byte N' of a binary one."""

    def __init__(self, source, name, types, first_line=0, data_offset=-1):
        super().__init__()
        self.source, self.name, self.types = source, name, types
        self.first_line, self.data_offset = first_line, data_offset

    def where(self, row):
        if self.first_line > 0:
            return "%s:%d" % (self.source, self.first_line + row)
        if self.data_offset >= 0:
            return "%s: byte %d" % (self.source, self.data_offset + row * len(self.types) * 8)
        return "%s: section %s row %d" % (self.source, self.name, row)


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
            table = Section(source, name, dict(zip(cols, types)), data_offset=pos)
            pos += nbytes
            if data[pos:pos + 1] != b"\n":  # the data block ends with a newline
                raise StreamError("%s: byte %d: section '%s' data not followed by a newline" % (source, pos, name))
            pos += 1
            ints = np.frombuffer(raw, dtype="<i8").reshape(rows, len(cols)) if rows else None
            flts = np.frombuffer(raw, dtype="<f8").reshape(rows, len(cols)) if rows else None
            for c, (cname, t) in enumerate(zip(cols, types)):
                if rows == 0:
                    table[cname] = np.zeros(0, dtype=np.int64 if t == "i" else float)
                else:
                    table[cname] = (ints if t == "i" else flts)[:, c].copy()
        else:
            cells = []
            table = Section(source, name, dict(zip(cols, types)), first_line=line_no + 1 if rows else 0)
            for r in range(rows):
                fields = next_line().split("\t")
                if len(fields) != len(cols):
                    raise StreamError("%s:%d: section '%s': %d fields where %d columns are declared"
                                      % (source, line_no, name, len(fields), len(cols)))
                cells.append(fields)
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


# Bond states and failure modes: the values of lib/laws/bond.h.
BOND_INTACT, BOND_TENSILE, BOND_SHEAR, BOND_BROKEN, BOND_SHEAR_BROKEN = 0, 1, 2, 3, 4
BOND_CONTACT = 5  # the frictional model (assemble --model frictional)
MODE_TENSILE, MODE_SHEAR, MODE_GRAIN = 1, 2, 3
MODE_STABILITY, MODE_CONTACT = 4, 5  # events that are not cracks
MODE_NAME = {MODE_TENSILE: "tensile", MODE_SHEAR: "shear", MODE_CONTACT: "contact"}


# The failure that brought a bond to each state (lib/laws/bond.h; docs/FORMAT.md,
# bond_states); a contact (BOND_CONTACT) may come from any: its latest
# failure (EventCounts.upto).
STATE_MODE = np.array([0, MODE_TENSILE, MODE_SHEAR, MODE_GRAIN, MODE_SHEAR, 0], dtype=np.int64)


class EventCounts:
    """What the events alone say about the time before a frame's event (no
    bond law: the states come from load-step's bond_states): the first event
    that broke each bond (its own first failure, or the fracture of one of
    its grains if that came first, as records_bond_failures in
    lib/records.c), the number of its shear failures and the grains
    fractured."""

    def __init__(self, bonds, ng, events, source):
        a, b = bonds["a"], bonds["b"]
        self.nb, self.ng = len(a), ng
        if events is not None and len(events["event"]):
            ev, el, mode = (np.asarray(events[c], dtype=np.int64) for c in ("event", "element", "mode"))
        else:
            ev = el = mode = np.zeros(0, dtype=np.int64)
        for r, (e, x, m) in enumerate(zip(ev, el, mode)):
            # the numbering rule of lib/records.c (records_read_events)
            if e < 1:
                raise StreamError("%s: event number %d (events count from 1)" % (source, e))
            if r > 0 and e <= ev[r - 1]:
                raise StreamError("%s: event numbers must increase: %d after %d" % (source, e, ev[r - 1]))
            if not MODE_TENSILE <= m <= MODE_CONTACT:
                raise StreamError("%s: event %d: unknown failure mode %d (1 tensile, 2 shear, 3 grain, "
                                  "4 stability, 5 contact)" % (source, e, m))
            if m == MODE_STABILITY and not -1 <= x < ng:
                raise StreamError("%s: event %d: stability event at grain %d, but grains are -1..%d" % (source, e, x, ng - 1))
            if m == MODE_GRAIN and not 0 <= x < ng:
                raise StreamError("%s: event %d: grain fracture of grain %d, but grains are 0..%d" % (source, e, x, ng - 1))
            if m in MODE_NAME and not 0 <= x < self.nb:
                raise StreamError("%s: event %d: %s failure of bond %d, but bonds are 0..%d" % (source, e, MODE_NAME[m], x, self.nb - 1))
        # stability and contact events are not failures (records_bond_failures)
        crack = np.isin(mode, (MODE_TENSILE, MODE_SHEAR, MODE_GRAIN))
        ev, el, mode = ev[crack], el[crack], mode[crack]
        self.ev, self.el, self.mode = ev, el, mode
        never = np.iinfo(np.int64).max
        grain = mode == MODE_GRAIN
        first_grain = np.full(ng, never, dtype=np.int64)
        np.minimum.at(first_grain, el[grain], ev[grain])
        first = np.full(self.nb, never, dtype=np.int64)
        np.minimum.at(first, el[~grain], ev[~grain])
        first = np.minimum(first, first_grain[a])
        first = np.where(b >= 0, np.minimum(first, first_grain[np.where(b >= 0, b, 0)]), first)
        self.first = first

    def upto(self, event, a, b):
        """failed_event, shear failures, fractured grains and the mode of
        each bond's latest failure (its own or a fracture of one of its
        grains a, b) from the events with a number below `event`."""
        before = self.ev < event
        failed = np.where(self.first < event, self.first, 0)
        shear = before & (self.mode == MODE_SHEAR)
        nshear = np.bincount(self.el[shear], minlength=self.nb).astype(np.int64)
        grain = before & (self.mode == MODE_GRAIN)
        broken = np.zeros(self.ng, dtype=np.int64)
        broken[self.el[grain]] = 1
        # events increase, so a later assignment is a later event
        latest_ev = np.zeros(self.nb, dtype=np.int64)
        latest_mode = np.zeros(self.nb, dtype=np.int64)
        own = before & np.isin(self.mode, (MODE_TENSILE, MODE_SHEAR))
        latest_ev[self.el[own]] = self.ev[own]
        latest_mode[self.el[own]] = self.mode[own]
        grain_ev = np.zeros(self.ng, dtype=np.int64)
        grain_ev[self.el[grain]] = self.ev[grain]
        g_ev = np.maximum(grain_ev[a], np.where(b >= 0, grain_ev[np.where(b >= 0, b, 0)], 0))
        latest_mode = np.where(g_ev > latest_ev, MODE_GRAIN, latest_mode)
        return failed, nshear, broken, latest_mode


def check_frames(frames, events, source):
    """The one rule of load-step's frames (lib/records.c, records_read_frames):
    numbered 0..n-1 in order, frame 0 the undeformed state (event 0), events
    not decreasing, each event other than 0 a row of the events section."""
    fid, fev = frames["frame"], frames["event"]
    if not len(fid):
        raise StreamError("%s: section 'frames' has no rows (frame 0, the undeformed state, is required)" % source)
    known = set(int(e) for e in events["event"]) if events is not None else set()
    for k in range(len(fid)):
        if fid[k] != k:
            raise StreamError("%s: section 'frames' row %d: frame %d out of order: frames are numbered 0..n-1 in order (expected %d)" % (source, k, fid[k], k))
        if k == 0 and fev[0] != 0:
            raise StreamError("%s: section 'frames' row 0: frame 0 (the undeformed state) has event %d, not 0" % (source, fev[0]))
        if k > 0 and fev[k] < fev[k - 1]:
            raise StreamError("%s: section 'frames' row %d: frame events must not decrease: %d after %d" % (source, k, fev[k], fev[k - 1]))
        if fev[k] != 0 and int(fev[k]) not in known:
            raise StreamError("%s: section 'frames' row %d: frame %d names event %d, which is not in the events section" % (source, k, k, fev[k]))


def check_displacements(disp, nf, ng, source):
    """The one rule of the displacements (lib/records.c): a row names a
    frame and a grain; each grain at most once per frame; every frame but
    frame 0 (which may leave its zeros out) has every grain."""
    df, dg = np.asarray(disp["frame"], dtype=np.int64), np.asarray(disp["grain"], dtype=np.int64)
    bad = (df < 0) | (df >= nf) | (dg < 0) | (dg >= ng)
    if bad.any():
        r = int(np.argmax(bad))
        raise StreamError("%s: displacement of frame %d grain %d: no such frame or grain" % (source, df[r], dg[r]))
    pair = df * ng + dg
    uniq, first, count = np.unique(pair, return_index=True, return_counts=True)
    if (count > 1).any():
        p = int(uniq[np.argmax(count > 1)])
        raise StreamError("%s: second displacement of grain %d in frame %d" % (source, p % ng, p // ng))
    per = np.bincount(df, minlength=nf)
    for f in range(nf):
        if f == 0 and per[0] == 0:
            continue
        if per[f] != ng:
            raise StreamError("%s: frame %d has displacements for %d of %d grains" % (source, f, per[f], ng))


def read_bond_states(sec, nf, nb, source):
    """load-step's bond_states section with the one rule of lib/records.c
    (records_read_bond_states), as (state, kn, ks), each an (nframe, nbond)
    array; kn, ks None when the section has no such columns.  A stream
    without frames: one frame, every bond intact, no stiffness."""
    if "frames" not in sec:
        return np.zeros((1, nb), dtype=np.int64), None, None
    bs = need(sec, "bond_states", ["frame", "bond", "state"], source)
    f, k, s = (np.asarray(bs[c], dtype=np.int64) for c in ("frame", "bond", "state"))
    bad_f = (f < 0) | (f >= nf)
    bad_k = ~bad_f & ((k < 0) | (k >= nb))
    bad_s = ~bad_f & ~bad_k & ((s < BOND_INTACT) | (s > BOND_CONTACT))
    ok = ~(bad_f | bad_k | bad_s)
    cell = np.where(ok, f * nb + k, -1 - np.arange(len(f)))  # bad rows: unique cells
    order = np.argsort(cell, kind="stable")
    dup = np.zeros(len(f), dtype=bool)
    dup[order[1:]] = cell[order[1:]] == cell[order[:-1]]
    bad = ~ok | dup
    if bad.any():
        r = int(np.argmax(bad))
        if bad_f[r]:
            what = "bond state of frame %d, but the frames are 0..%d" % (f[r], nf - 1)
        elif bad_k[r]:
            what = "bond state of bond %d, but bonds are 0..%d" % (k[r], max(nb - 1, 0))
        elif bad_s[r]:
            what = "unknown bond state %d (0..%d)" % (s[r], BOND_CONTACT)
        else:
            what = "second state of bond %d in frame %d" % (k[r], f[r])
        raise StreamError("%s: %s" % (bs.where(r), what))
    if len(f) != nf * nb:
        raise StreamError("%s: section 'bond_states' has %d rows, not one per frame and bond (%d x %d)"
                          % (bs.where(0), len(f), nf, nb))
    state = np.zeros((nf, nb), dtype=np.int64)
    state[f, k] = s
    if "kn" not in bs and "ks" not in bs:
        return state, None, None
    stiff = []
    for c in ("kn", "ks"):
        if c not in bs:
            raise StreamError("%s: section 'bond_states' has no column '%s'" % (source, c))
        if bs.types[c] != "f":
            raise StreamError("%s: section 'bond_states', column '%s' has type %s (expected f)"
                              % (source, c, bs.types[c]))
        stiff.append(np.asarray(bs[c], dtype=float))
    bad = ~(np.isfinite(stiff[0]) & (stiff[0] >= 0)) | ~(np.isfinite(stiff[1]) & (stiff[1] >= 0))
    if bad.any():
        r = int(np.argmax(bad))
        c = 0 if not (np.isfinite(stiff[0][r]) and stiff[0][r] >= 0) else 1
        raise StreamError("%s: bond %d in frame %d: stiffness %s = %s (finite and >= 0 expected)"
                          % (bs.where(r), k[r], f[r], ("kn", "ks")[c], "%g" % stiff[c][r]))
    kn, ks = np.zeros((nf, nb)), np.zeros((nf, nb))
    kn[f, k], ks[f, k] = stiff
    return state, kn, ks


def header_float(header, key, source):
    if key not in header:
        raise StreamError("%s: header has no key '%s'" % (source, key))
    try:
        return float(header[key])
    except ValueError:
        raise StreamError("%s: header key %s: '%s' is not a number" % (source, key, header[key]))


def write_pvd(path, entries):
    with open(path, "w") as f:
        f.write('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">\n  <Collection>\n')
        for t, fname in entries:
            f.write('    <DataSet timestep="%s" part="0" file=%s/>\n'
                    % (repr(float(t)), xml.sax.saxutils.quoteattr(fname)))
        f.write("  </Collection>\n</VTKFile>\n")


def wall_point(x, y, w, W, H):
    if w == WALL_BOTTOM:
        return x, 0.0
    if w == WALL_TOP:
        return x, H
    if w == WALL_LEFT:
        return 0.0, y
    return W, y


def convert(data, source, outdir, name):
    import meshio

    header, sec = read_stream(data, source)
    W = header_float(header, "box_width", source)
    H = header_float(header, "box_height", source)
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
    else:
        need(sec, "frames", ["frame", "event"], source)
        check_frames(frames, events, source)
    nf = len(frames["frame"])
    disp = sec.get("displacements")
    frame_row = {int(f): k for k, f in enumerate(frames["frame"])}
    ux = np.zeros((nf, ng))
    uy = np.zeros((nf, ng))
    rot = np.zeros((nf, ng))
    if "frames" in sec:
        need(sec, "displacements", ["frame", "grain", "ux", "uy", "rot"], source)
        check_displacements(disp, nf, ng, source)
        for f, g, a, b, c in zip(disp["frame"], disp["grain"], disp["ux"], disp["uy"], disp["rot"]):
            k = frame_row[int(f)]
            ux[k, g], uy[k, g], rot[k, g] = a, b, c
    platen = {w: np.zeros(nf) for w in (WALL_BOTTOM, WALL_TOP, WALL_LEFT, WALL_RIGHT)}
    for w, col in ((WALL_BOTTOM, "u_bottom"), (WALL_TOP, "u_top"), (WALL_LEFT, "u_left"), (WALL_RIGHT, "u_right")):
        if col in frames:
            platen[w] = frames[col]

    # which bonds are in the system (assemble's springs section)
    springs = sec.get("springs")
    if springs is not None:
        need(sec, "springs", ["bond", "active"], source)
        if len(springs["bond"]) != nb or np.any(springs["bond"] != np.arange(nb)):
            raise StreamError("%s: section 'springs' does not have one row per bond in order" % source)
    history = EventCounts(bonds, ng, events, source)
    # the states and stiffness are load-step's (never the bond law applied here)
    states, stiff_n, stiff_s = read_bond_states(sec, nf, nb, source)
    if stiff_n is None:
        sys.stderr.write("%s: %s: no kn, ks columns in bond_states (load-step --frame-bonds "
                         "stiffness writes them): bonds exported without kn, ks, fn, fs\n" % (PROG, source))

    # Spring geometry as in lib/mech.c (spring_geometry): n from a to b
    # (undeformed centres), t = (-ny, nx), lever arms la = ra + gap/2,
    # lb = d - la with the geometric gap d - ra - rb; a wall bond's n points
    # from the grain to the wall, and it has no shear spring.
    gx, gy, gr = grains["x"], grains["y"], grains["r"]
    ba, bb = bonds["a"], bonds["b"]
    gb = bb >= 0
    bbg = np.where(gb, bb, 0)
    dx, dy = gx[bbg] - gx[ba], gy[bbg] - gy[ba]
    dist = np.hypot(dx, dy)
    if np.any(gb & ~(dist > 0)):
        raise StreamError("%s: a bond joins coincident grain centres" % source)
    dist = np.where(gb, dist, 1.0)
    nx, ny = np.where(gb, dx / dist, 0.0), np.where(gb, dy / dist, 0.0)
    nx = np.where(bb == WALL_LEFT, -1.0, np.where(bb == WALL_RIGHT, 1.0, nx))
    ny = np.where(bb == WALL_BOTTOM, -1.0, np.where(bb == WALL_TOP, 1.0, ny))
    la = gr[ba] + 0.5 * (dist - gr[ba] - gr[bbg])
    lb = dist - la

    # the flat-joint model's elements: each a row with its joint and its
    # offset s along t; the conduits of flow cross the joints (their first rows)
    joint = bonds.get("joint")
    offset = bonds["offset"] if joint is not None else np.zeros(nb)
    if joint is not None:
        first = np.flatnonzero(np.r_[True, joint[1:] != joint[:-1]]) if nb else np.zeros(0, dtype=np.int64)
        count = np.diff(np.r_[first, nb])

    def spring_disp(k, at_offset=True):
        """dn, ds of every bond at frame row k (lib/mech.c); at_offset False:
        dn at the contact point (a flat joint's centre, flow's opening)."""
        dux, duy = ux[k, bbg] - ux[k, ba], uy[k, bbg] - uy[k, ba]
        dn = dux * nx + duy * ny
        if at_offset and joint is not None:  # (else untouched: -0.0 stays -0.0)
            dn = dn + np.where(gb, offset * (rot[k, ba] - rot[k, bbg]), 0.0)
        ds = dux * (-ny) + duy * nx - (la * rot[k, ba] + lb * rot[k, bbg])
        # wall bonds: dn = (u_platen - u_grain).n
        for w, comp in ((WALL_BOTTOM, 1), (WALL_TOP, 1), (WALL_LEFT, 0), (WALL_RIGHT, 0)):
            on = bb == w
            ug = (uy if comp else ux)[k, ba[on]]
            dn[on] = (platen[w][k] - ug) * (ny[on] if comp else nx[on])
        ds[~gb] = 0.0
        return dn, ds

    # bond geometry: grain centres, then one point per wall bond on its wall
    wall_bonds = [k for k in range(nb) if bb[k] < 0]
    pts = np.zeros((ng + len(wall_bonds), 3))
    pts[:ng, 0], pts[:ng, 1] = gx, gy
    lines = np.zeros((nb, 2), dtype=np.int64)
    lines[:, 0] = ba
    wall_of_point = []
    for j, k in enumerate(wall_bonds):
        pts[ng + j, :2] = wall_point(gx[ba[k]], gy[ba[k]], bb[k], W, H)
        wall_of_point.append(bb[k])
        lines[k, 1] = ng + j
    lines[gb, 1] = bb[gb]

    # The pore network, per frame (flow's sections and header keys).
    pn = None
    if "pores" in sec and "conduits" in sec:
        pores = need(sec, "pores", ["id", "x", "y", "area"], source)
        cond = need(sec, "conduits", ["id", "bond", "pore_a", "pore_b"], source)
        npore, nc = len(pores["id"]), len(cond["id"])
        ca, cb, cbond = cond["pore_a"], cond["pore_b"], cond["bond"]
        cwidth = 1.0
        if joint is not None:  # flow's conduits cross joints: their first elements
            if nc and (cbond.min() < 0 or cbond.max() >= len(first)):
                raise StreamError("%s: conduits cross joints outside 0..%d" % (source, len(first) - 1))
            cwidth = count[cbond]
            cbond = first[cbond]
        if nc and (ca.min() < 0 or ca.max() >= npore or cb.max() >= npore or cb.min() < -4):
            raise StreamError("%s: conduits name pores outside 0..%d or unknown walls" % (source, npore - 1))
        if nc and (cbond.min() < 0 or cbond.max() >= nb or np.any(bb[cbond] < 0)):
            raise StreamError("%s: conduits cross bonds that are not grain-grain bonds" % source)
        c_r = header_float(header, "flow_radius_factor", source)
        c_l = header_float(header, "flow_length_factor", source)
        boundary = [k for k in range(nc) if cb[k] < 0]
        ppts = np.zeros((npore + len(boundary), 3))
        ppts[:npore, 0], ppts[:npore, 1] = pores["x"], pores["y"]
        plines = np.zeros((nc, 2), dtype=np.int64)
        plines[:, 0] = ca
        inner = cb >= 0
        plines[inner, 1] = cb[inner]
        for j, k in enumerate(boundary):
            ppts[npore + j, :2] = wall_point(pores["x"][ca[k]], pores["y"][ca[k]], cb[k], W, H)
            plines[k, 1] = npore + j
        # grains around each pore: the ends of the bonds its conduits cross
        around = [set() for _ in range(npore)]
        for k in range(nc):
            for p in (ca[k],) + ((cb[k],) if cb[k] >= 0 else ()):
                around[p].update((int(ba[cbond[k]]), int(bb[cbond[k]])))
        around = [np.array(sorted(s_), dtype=np.int64) for s_ in around]
        press = None
        if "pressures" in sec:
            pr = need(sec, "pressures", ["frame", "pore", "p_y", "p_x"], source)
            press = {"p_y": -np.ones((nf, npore)), "p_x": -np.ones((nf, npore))}
            for f, p, py, px in zip(pr["frame"], pr["pore"], pr["p_y"], pr["p_x"]):
                if int(f) not in frame_row or not 0 <= p < npore:
                    raise StreamError("%s: pressure of frame %d pore %d: no such frame or pore" % (source, f, p))
                press["p_y"][frame_row[int(f)], p] = py
                press["p_x"][frame_row[int(f)], p] = px
        pn = dict(npore=npore, nc=nc, ca=ca, cb=cb, cbond=cbond, cwidth=cwidth, cname=cond["bond"], c_r=c_r, c_l=c_l, pts=ppts,
                  updated=header.get("flow_geometry") == "updated",
                  lines=plines, around=around, boundary=boundary, press=press, area=pores["area"])

    os.makedirs(outdir, exist_ok=True)
    entries = {"grains": [], "bonds": [], "pores": []}
    grain_pts = np.zeros((ng, 3))
    grain_pts[:, 0], grain_pts[:, 1] = gx, gy
    for k in range(nf):
        t = int(frames["frame"][k])
        state = states[k]  # as load-step had it
        failed, nshear, broken, latest = history.upto(int(frames["event"][k]), ba, bb)
        du = np.zeros((ng, 3))
        du[:, 0], du[:, 1] = ux[k], uy[k]
        gmesh = meshio.Mesh(grain_pts, [("vertex", np.arange(ng, dtype=np.int64).reshape(-1, 1))],
                            point_data={"radius": gr, "displacement": du,
                                        "rotation": rot[k], "broken": broken,
                                        "id": grains["id"]})
        gname = "%s_grains_%04d.vtu" % (name, t)
        meshio.write(os.path.join(outdir, gname), gmesh, file_format="vtu")

        dn, ds = spring_disp(k)
        bdu = np.zeros((len(pts), 3))
        bdu[:ng] = du
        for j, w in enumerate(wall_of_point):
            if w in (WALL_BOTTOM, WALL_TOP):
                bdu[ng + j, 1] = platen[w][k]
            else:
                bdu[ng + j, 0] = platen[w][k]
        cdata = {"width": [bonds["width"]], "length": [bonds["length"]], "gap": [bonds["gap"]],
                 "id": [bonds["id"]], "state": [state.copy()],
                 "mode": [np.where(state == BOND_CONTACT, latest, STATE_MODE[state])],
                 "failed_event": [failed], "shear_failures": [nshear],
                 "dn": [dn], "ds": [ds]}
        if springs is not None:
            cdata["active"] = [(springs["active"] != 0).astype(np.int64)]
        if joint is not None:
            cdata["joint"] = [joint]
            cdata["offset"] = [offset]
        if stiff_n is not None:
            kn, ks = stiff_n[k], stiff_s[k]
            cdata.update({"kn": [kn.copy()], "ks": [ks.copy()], "fn": [kn * dn], "fs": [ks * ds]})
        bmesh = meshio.Mesh(pts, [("line", lines)], point_data={"displacement": bdu}, cell_data=cdata)
        bname = "%s_bonds_%04d.vtu" % (name, t)
        meshio.write(os.path.join(outdir, bname), bmesh, file_format="vtu")
        entries["grains"].append((t, gname))
        entries["bonds"].append((t, bname))

        if pn is None:
            continue
        npore, nc, ca, cb = pn["npore"], pn["nc"], pn["ca"], pn["cb"]
        cbond = pn["cbond"]
        # conduits on the deformed bonds (docs/MODEL-flow.md, Eq. 4); on the
        # deformed geometry (flow_geometry updated) the opening is the change
        # of the centre distance along the deformed line of centres, as flow
        # computed it
        dnc = spring_disp(k, at_offset=False)[0][cbond] if joint is not None else dn[cbond]
        if pn["updated"]:
            ca_, cb_ = ba[cbond], bbg[cbond]
            dnc = np.hypot(dx[cbond] + ux[k, cb_] - ux[k, ca_], dy[cbond] + uy[k, cb_] - uy[k, ca_]) - dist[cbond]
        r = pn["c_r"] * (bonds["length"][cbond] + dnc)
        r = np.where(r > 0, r, 0.0)
        ln = pn["c_l"] * bonds["width"][cbond] * pn["cwidth"]
        g = np.pi * r ** 4 / (8 * ln)
        pdu = np.zeros((len(pn["pts"]), 3))
        for p in range(npore):
            if len(pn["around"][p]):
                pdu[p, 0] = ux[k, pn["around"][p]].mean()
                pdu[p, 1] = uy[k, pn["around"][p]].mean()
        for j, c in enumerate(pn["boundary"]):
            w = cb[c]
            pdu[npore + j, :2] = pdu[ca[c], :2]
            pdu[npore + j, 1 if w in (WALL_BOTTOM, WALL_TOP) else 0] = platen[w][k]
        # pores coalesced around the fractured grains (docs/MODEL-flow.md):
        # one node of the frame's solve, named by its smallest pore id
        parent = list(range(npore))

        def find(x):
            while parent[x] != x:
                parent[x] = parent[parent[x]]
                x = parent[x]
            return x
        for c in range(nc):
            kb = cbond[c]
            if cb[c] >= 0 and (broken[ba[kb]] or broken[bb[kb]]):
                x, y = find(ca[c]), find(cb[c])
                if x != y:
                    parent[max(x, y)] = min(x, y)
        coalesced = np.array([find(p) for p in range(npore)] + [-1] * len(pn["boundary"]), dtype=np.int64)
        pdata = {"area": np.concatenate([pn["area"], np.zeros(len(pn["boundary"]))]),
                 "coalesced": coalesced,
                 "reservoir": np.concatenate([np.zeros(npore, dtype=np.int64), np.ones(len(pn["boundary"]), dtype=np.int64)]),
                 "displacement": pdu}
        ccdata = {"radius": [r], "length": [ln], "conductance": [g], "bond": [pn["cname"]],
                  "boundary": [(cb < 0).astype(np.int64)]}
        if pn["press"] is not None:
            for col, inlet, outlet in (("p_y", WALL_BOTTOM, WALL_TOP), ("p_x", WALL_LEFT, WALL_RIGHT)):
                pp = pn["press"][col][k]
                # reservoir points: inlet 1, outlet 0, closed walls -1
                rp = np.array([1.0 if cb[c] == inlet else 0.0 if cb[c] == outlet else -1.0 for c in pn["boundary"]])
                pdata[col] = np.concatenate([pp, rp])
                pa = pp[ca]
                pb = pdata[col][pn["lines"][:, 1]]
                q = np.where((pa >= 0) & (pb >= 0), g * (pa - pb), 0.0)
                d = col[2:]
                ccdata["p_a_" + d] = [pa]
                ccdata["p_b_" + d] = [pb]
                ccdata["flow_" + d] = [q]
        pmesh = meshio.Mesh(pn["pts"], [("line", pn["lines"])], point_data=pdata, cell_data=ccdata)
        pname = "%s_pores_%04d.vtu" % (name, t)
        meshio.write(os.path.join(outdir, pname), pmesh, file_format="vtu")
        entries["pores"].append((t, pname))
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
