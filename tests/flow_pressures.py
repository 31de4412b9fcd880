# SPDX-License-Identifier: GPL-2.0-or-later
"""The checks of flow --pressures from the written numbers alone (tests/t_flow.sh,
tests/t_flow_updated.sh): usage flow_pressures.py STREAM TAG [closed|holes].
One row per frame and pore; 0 <= p <= 1 (or -1: left out); flow
conservation at every solved pore with the conductances recomputed here
from the frame's displacements and the header's c_r, c_l (Eq. 4;
coalesced pores of a broken grain as one node; on a stream flow marked
flow_geometry updated, the opening along the deformed line of centres,
docs/MODEL-flow.md); the outflow from the pressures = k of the
permeability section; no open conduit between a solved and a left-out
pore; inlet-side pores near 1 and outlet-side near 0."""
import math, os, sys
sys.path.insert(0, os.environ["TESTS"])
from text_stream import read, check  # the tests' own reader of a text stream
path, tag = sys.argv[1], sys.argv[2]
head, s = read(path)
cr, cl = float(head["flow_radius_factor"]), float(head["flow_length_factor"])
t = float(head["flow_layer_thickness"])
updated = head.get("flow_geometry") == "updated"
# "real": a packed specimen, pressures checked up to their rounding, and
# no inlet/outlet-side heuristics (a grid's)
rounding = len(sys.argv) > 3 and sys.argv[3] == "real"
EPS = 2.0 ** -52
W0, H0 = float(head["box_width"]), float(head["box_height"])
G, B, C, P, K = s["grains"], s["bonds"], s["conduits"], s["pressures"], s["permeability"]
npore, ng = len(s["pores"]["id"]), len(G["id"])
nf = len(K["frame"])
check(len(P["frame"]) == nf * npore and P["frame"] == [f for f in range(nf) for _ in range(npore)]
      and P["pore"] == list(range(npore)) * nf, "%s: pressures: one row per frame and pore, in order" % tag)
fr = s.get("frames")
ev = s.get("events")
disp = s.get("displacements")
u = [[(0.0, 0.0)] * ng for _ in range(nf)]
if disp:
    for f, g, x, y in zip(disp["frame"], disp["grain"], disp["ux"], disp["uy"]):
        u[f][g] = (x, y)
inlet_pos = {"p_y": -1, "p_x": -3}
outlet_pos = {"p_y": -2, "p_x": -4}
worst, nchecked, rng_ok, minus1, worst_q, cut_ok = 0.0, 0, True, 0, 0.0, True
near = {"p_y": [], "p_x": []}
for f in range(nf):
    # conductances of the frame (Eq. 4), recomputed: r = c_r (L + dn), l = c_l W
    g = []
    for c in range(len(C["id"])):
        k = C["bond"][c]; a, b = B["a"][k], B["b"][k]
        dx, dy = G["x"][b] - G["x"][a], G["y"][b] - G["y"][a]; d = math.hypot(dx, dy)
        Dx, Dy = u[f][b][0] - u[f][a][0], u[f][b][1] - u[f][a][1]
        if updated:  # |d0 + D| - |d0|: along the deformed line of centres
            dn = math.hypot(dx + Dx, dy + Dy) - d
        else:        # (u_b - u_a).n, n the packed direction
            dn = (Dx * dx + Dy * dy) / d
        r = cr * (B["length"][k] + dn)
        g.append(math.pi * r ** 4 / (8 * cl * B["width"][k]) if r > 0 else 0.0)
    # pores coalesced by the grain fractures of events before this frame's
    event = fr["event"][f] if fr else 0
    broken = {el for e, el, m in zip(ev["event"], ev["element"], ev["mode"]) if m == 3 and e < event} if ev else set()
    parent = list(range(npore))
    def find(x):
        while parent[x] != x:
            x = parent[x]
        return x
    for c in range(len(C["id"])):
        k = C["bond"][c]
        if C["pore_b"][c] >= 0 and (B["a"][k] in broken or B["b"][k] in broken):
            parent[find(C["pore_a"][c])] = find(C["pore_b"][c])
    for col in ("p_y", "p_x"):
        p = P[col][f * npore:(f + 1) * npore]
        if all(v == -1 for v in p):
            continue
        rng_ok &= all(v == -1 or 0 <= v <= 1 for v in p)
        minus1 += sum(1 for v in p if v == -1)
        net, tot, rb = {}, {}, {}
        qout = 0.0
        for c in range(len(C["id"])):
            a, b = C["pore_a"][c], C["pore_b"][c]
            if b >= 0:
                if (p[a] == -1) != (p[b] == -1) and g[c] > 0:
                    cut_ok = False
                if p[a] == -1 or p[b] == -1 or find(a) == find(b):
                    continue
                q = g[c] * (p[a] - p[b])
                for v, sg in ((find(a), 1), (find(b), -1)):
                    net[v] = net.get(v, 0.0) + sg * q; tot[v] = tot.get(v, 0.0) + abs(q)
                    rb[v] = rb.get(v, 0.0) + g[c] * EPS * (abs(p[a]) + abs(p[b]))
            elif p[a] != -1 and b in (inlet_pos[col], outlet_pos[col]):
                pb = 1.0 if b == inlet_pos[col] else 0.0
                q = g[c] * (p[a] - pb)
                v = find(a)
                net[v] = net.get(v, 0.0) + q; tot[v] = tot.get(v, 0.0) + abs(q)
                rb[v] = rb.get(v, 0.0) + g[c] * EPS * abs(p[a])
                near[col].append((p[a], b == inlet_pos[col]))
                if b == outlet_pos[col]:
                    qout += q
        for v in net:
            if tot[v] > 0:
                # rounding: the written pressure is p + plo rounded to a
                # double, whose error g eps |p| across a wide conduit can
                # exceed the pore's through-flow on a real specimen
                # (conductances over 8-9 decades; docs/MODEL-flow.md)
                allow = 4 * rb[v] if rounding else 0.0
                worst = max(worst, max(abs(net[v]) - allow, 0.0) / tot[v]); nchecked += 1
        W = W0 + (fr["u_right"][f] - fr["u_left"][f] if fr else 0)
        H = H0 + (fr["u_top"][f] - fr["u_bottom"][f] if fr else 0)
        # cross-section (docs/MODEL-flow.md): the undeformed span of the centres
        # of the grains with a grain-grain bond, changed by the platens' displacements
        # as the box is; or the box
        SX, SY = W, H
        if head.get("flow_darcy_section", "box") == "span":
            net_g = {e for k in range(len(B["id"])) if B["b"][k] >= 0 for e in (B["a"][k], B["b"][k])}
            xs = [G["x"][i] for i in net_g]; ys = [G["y"][i] for i in net_g]
            SX, SY = max(xs) - min(xs) + (W - W0), max(ys) - min(ys) + (H - H0)
        kk = qout * (H / (SX * t) if col == "p_y" else W / (SY * t))
        kw = K["kyy" if col == "p_y" else "kxx"][f]
        worst_q = max(worst_q, abs(kk - kw) / kw)
check(rng_ok, "%s: pressures in [0, 1] or -1" % tag)
check(nchecked > 0 and worst <= 1e-8, "%s: flow conservation at %d solved pores, worst %.2g <= 1e-8 (relative to the flows through the pore%s)" % (tag, nchecked, worst, ", beyond the pressures' rounding" if rounding else ""))
check(worst_q <= 1e-8, "%s: k from the outflow of the written pressures = the permeability section (worst %.2g <= 1e-8)" % (tag, worst_q))
check(cut_ok, "%s: no open conduit joins a solved pore and a left-out pore" % tag)
for col in ("p_y", "p_x"):
    pin = [v for v, i in near[col] if i]; pout = [v for v, i in near[col] if not i]
    if pin and not rounding:
        check(min(pin) > 0.5 and sum(pin) / len(pin) > 0.9 and max(pout) < 0.5 and sum(pout) / len(pout) < 0.1,
              "%s: %s: inlet-adjacent pores near 1 (mean %.3f, min %.3f), outlet-adjacent near 0 (mean %.3f, max %.3f)"
              % (tag, col, sum(pin) / len(pin), min(pin), sum(pout) / len(pout), max(pout)))
if len(sys.argv) > 3:
    want = sys.argv[3]
    if want == "closed":
        last = P["p_y"][(nf - 1) * npore:] + P["p_x"][(nf - 1) * npore:]
        check(K["kyy"][nf - 1] == 0 and all(v == -1 for v in last), "%s: closed frame (k = 0): every pressure -1" % tag)
    if want == "holes":
        check(minus1 > 0 and all(v == -1 for v in P["p_x"]), "%s: %d pores left out get -1; --direction y: p_x all -1" % (tag, minus1))
