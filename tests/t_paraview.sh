# SPDX-License-Identifier: GPL-2.0-or-later
# pipelines/paraview.py: the ParaView time series read back with meshio.
# 1. fixtures/cracks_small.dem (hand-made): counts, radii, displacements,
#    bond states and modes per frame (frame semantics), conduit geometry;
#    text and binary input giving the same files; clear errors; kn, ks
#    taken from bond_states as they are, each bad kn, ks case refused.
# 2. pack | cement | assemble | load-step --frame-bonds stiffness | flow
#    --pressures: kn, ks = the stream's (tolerance 0); bond dn, ds,
#    fn = kn dn, fs = ks ds of intact bonds computed here independently;
#    a tensile-failed bond before and after its event; force balance on
#    every grain at every frame (the stream's stiffness of every state);
#    pore pressures = the stream's; flow conservation at the pores.
#    Without --frame-bonds stiffness: no kn, ks, fn, fs, one note.
# 3. a synthetic grid specimen with frames and a grain fracture
#    (fixtures/flow_grid.awk): conservation at every solved pore 1e-8.
. "$TESTS/lib.sh"
PV="$ROOT/pipelines/paraview.py"
# ~45 runs of the converter and of python checks: each in a process forked
# from one python with numpy, meshio and xml.sax imported (lib.sh, py);
# make paraview below starts its own
py_serve numpy meshio xml.sax.saxutils
# the fixture's conduit 1 is moved onto a grain-grain bond (4), the
# header gets flow's conduit factors; the section bond_states holds the
# states load-step writes at these frames (events 1..e-1 applied; its own
# are checked in t_frame_states): the converter takes them as they are
sed -e 's/^units mm$/units mm\nflow_radius_factor 1\nflow_length_factor 1/' \
    -e 's/^1\t5\t1\t-1\t/1\t4\t1\t-1\t/' -e '/^end_stream$/d' "$FIXTURES/cracks_small.dem" > small.dem
{
    printf 'section bond_states 28\nframe\tbond\tstate\ni\ti\ti\n'
    f=0
    for states in "0 0 0 0 0 0 0" "1 0 0 0 0 0 0" "1 1 0 0 2 0 0" "1 1 3 0 3 3 1"; do
        k=0; for st in $states; do printf '%d\t%d\t%d\n' $f $k $st; k=$((k + 1)); done
        f=$((f + 1))
    done
    echo end_stream
} >> small.dem
py "$PV" --out pv small.dem
check "converter exits 0" test $? -eq 0
py "$PV" --out pv small.dem 2> note.err
check "no kn, ks columns: one note on stderr naming load-step --frame-bonds stiffness" \
    test "$(grep -c 'no kn, ks columns in bond_states (load-step --frame-bonds stiffness writes them)' note.err) $(wc -l < note.err)" = "1 1"
check "three .pvd collections and 4 frames x 3 .vtu files" test "$(ls pv/*.pvd | wc -l) $(ls pv/*.vtu | wc -l)" = "3 12"
py - <<'PY'
import re, meshio, numpy as np
def check(ok, what):
    print(("ok - " if ok else "not ok - ") + what)
for part in ("grains", "bonds", "pores"):
    pvd = open("pv/specimen_%s.pvd" % part).read()
    steps = re.findall(r'timestep="([^"]+)"[^>]*file="([^"]+)"', pvd)
    check([float(t) for t, _ in steps] == [0, 1, 2, 3] and steps[2][1] == "specimen_%s_0002.vtu" % part,
          "%s.pvd: time steps 0..3 (one file per frame)" % part)
g = meshio.read("pv/specimen_grains_0002.vtu")
check(g.points.shape == (4, 3) and len(g.cells_dict["vertex"]) == 4, "grains: 4 points, 4 vertex cells")
check(np.allclose(g.point_data["radius"], 0.9, rtol=0, atol=1e-15), "grains: radius 0.9 mm")
want = np.array([[-0.002, 0, 0], [0.002, 0, 0], [-0.002, -0.004, 0], [0.002, -0.004, 0]])
check(np.allclose(g.point_data["displacement"], want, rtol=0, atol=1e-15), "grains: displacement of frame 2 as in the stream")
check(np.allclose(g.point_data["rotation"], 0.0002, rtol=0, atol=1e-15), "grains: rotation of frame 2")
g3 = meshio.read("pv/specimen_grains_0003.vtu")
check(list(g3.point_data["broken"]) == [1, 0, 0, 0], "grains: grain 0 broken at frame 3 (event 6; fractured at event 4)")
check(list(g.point_data["broken"]) == [0, 0, 0, 0], "grains: nothing broken at frame 2 (event 4 not yet applied)")
b1 = meshio.read("pv/specimen_bonds_0001.vtu")
b2 = meshio.read("pv/specimen_bonds_0002.vtu")
b3 = meshio.read("pv/specimen_bonds_0003.vtu")
check(len(b3.cells_dict["line"]) == 7 and b3.points.shape[0] == 6, "bonds: 7 lines, 4 grain + 2 wall points")
check(list(b1.cell_data["state"][0]) == [1, 0, 0, 0, 0, 0, 0], "bonds at frame 1 (event 2): bond 0 tensile")
check(list(b2.cell_data["state"][0]) == [1, 1, 0, 0, 2, 0, 0] and list(b2.cell_data["mode"][0]) == [1, 1, 0, 0, 2, 0, 0],
      "bonds at frame 2 (event 4): states and modes tensile, tensile, shear (bond 4)")
check(list(b3.cell_data["state"][0]) == [1, 1, 3, 0, 3, 3, 1],
      "bonds at frame 3 (event 6): grain 0's fracture breaks its intact and shear-failed bonds, not the tensile one")
check(list(b3.cell_data["mode"][0]) == [1, 1, 3, 0, 3, 3, 1], "bonds at frame 3: mode of the latest failure")
check(list(b3.cell_data["failed_event"][0]) == [1, 2, 4, 0, 3, 4, 5], "bonds: first failing events")
check(np.allclose(b3.cell_data["width"][0], [0.4, 0.4, 0.4, 0.4, 0.3, 0.35, 0.35], rtol=0, atol=1e-15), "bonds: widths")
# bond 0 (grains 0, 1 along x) at frame 2: dn = 0.004, ds = -(1 * 0.0002 + 1 * 0.0002)
check(abs(b2.cell_data["dn"][0][0] - 0.004) < 1e-15 and abs(b2.cell_data["ds"][0][0] + 0.0004) < 1e-15,
      "bonds: dn, ds of bond 0 at frame 2 (0.004, -0.0004)")
check(not {"kn", "ks", "fn", "fs"} & set(b2.cell_data), "bonds: no kn, ks columns in bond_states, no kn, ks, fn, fs")
top = b3.cells_dict["line"][6][1]
check(abs(b3.points[top][1] - 4) < 1e-15 and abs(b3.point_data["displacement"][top][1] + 0.014) < 1e-15, "bonds: top wall point on y = 4 moves with u_top of frame 3")
check(abs(b3.cell_data["dn"][0][6] - (-0.014 + 0.006)) < 1e-15, "bonds: wall bond dn = u_top - uy of frame 3")
p = meshio.read("pv/specimen_pores_0002.vtu")
check(len(p.cells_dict["line"]) == 3 and p.points.shape[0] == 4, "pores: 3 conduits, 2 pores + 2 reservoir points")
# conduits across bonds 0, 4, 1 at frame 2: L + dn = 0.2 + 0.004, 0.9 + dn(0-3), 0.2 + 0.004; l = W
d = np.array([1.0, 1.0]) / np.sqrt(2)
dn4 = (np.array([0.002, -0.004]) - np.array([-0.002, 0])) @ d
r = np.array([0.204, 0.9 + dn4, 0.204])
check(np.allclose(p.cell_data["radius"][0], r, rtol=1e-14, atol=0), "conduits: radius c_r (L + dn) of frame 2")
check(np.allclose(p.cell_data["conductance"][0], np.pi * r**4 / (8 * np.array([0.4, 0.3, 0.4])), rtol=1e-14, atol=0), "conduits: conductance pi r^4 / (8 l) (Eq. 4)")
check(list(p.cell_data["boundary"][0]) == [0, 1, 1], "conduits: two boundary conduits")
# pore 1 is crossed by conduits of bonds 0 and 4: grains 0, 1, 3
check(np.allclose(p.point_data["displacement"][1], [(-0.002 + 0.002 + 0.002) / 3, -0.004 / 3, 0], rtol=0, atol=1e-15),
      "pores: displacement = mean of the grains of its conduits' bonds")
check("p_y" not in p.point_data, "pores: no pressures section, no pressures")
PY
# the deformed geometry (flow wrote flow_geometry updated): the conduit
# opens by |d0 + D| - |d0| along the deformed line of centres, as flow
# computed it; bond 4's grains move across it (D.d0 = 0), so the rules differ
sed 's/^units mm$/units mm\nflow_geometry updated/' small.dem > small_upd.dem
py "$PV" --out pvu small_upd.dem 2>/dev/null
py - <<'PY'
import meshio, numpy as np
def check(ok, what):
    print(("ok - " if ok else "not ok - ") + what)
p = meshio.read("pvu/specimen_pores_0002.vtu")
dn4 = np.hypot(2 + 0.004, 2 - 0.004) - np.sqrt(8)  # grains 0 (1, 1) and 3 (3, 3)
r = np.array([0.204, 0.9 + dn4, 0.204])
check(np.allclose(p.cell_data["radius"][0], r, rtol=1e-14, atol=0) and dn4 > 5e-6,
      "flow_geometry updated: conduit radius c_r (L + |d0 + D| - |d0|) of frame 2 (bond 4 opens by %.3g)" % dn4)
q = meshio.read("pv/specimen_pores_0002.vtu")
check(abs(q.cell_data["radius"][0][1] - 0.9) < 1e-15, "without the key: bond 4 moved across itself keeps L = 0.9")
PY
"$BIN/dem-cat" --format binary small.dem > small.bin
py_in small.bin "$PV" --out pvb --name specimen
same=1; for f in pv/*; do cmp -s "$f" "pvb/${f#pv/}" || same=0; done
check "binary input from stdin gives the same files as text" test "$same" = 1
# no frames: one time step
awk '/^section frames/{skip=1} /^section permeability/{skip=1} /^section pores/{skip=0} /^section bond_states/{skip=1} /^end_stream/{skip=0} !skip' small.dem | sed '/^section displacements/,/^section pores/{/^section pores/!d}' > noframes.dem
py "$PV" --out pvn noframes.dem
check "no frames: one time step" test "$(grep -c DataSet pvn/specimen_grains.pvd)" = 1
check "no frames: no bond_states section given" sh -c "! grep -q '^section bond_states' noframes.dem"
# the states are load-step's, never replayed from the events: frames
# without them, or with a state that is not one of bond.h's, are refused
awk '/^section bond_states/{skip=1} /^end_stream/{skip=0} !skip' small.dem > nostates.dem
expect_fail 1 "nostates.dem: missing section 'bond_states'" py "$PV" --out x nostates.dem
sed 's/^3\t6\t1$/3\t6\t9/' small.dem > badstate.dem
expect_fail 1 "badstate.dem:$(grep -n "$(printf '^3\t6\t9$')" badstate.dem | cut -d: -f1): unknown bond state 9 (0..5)" py "$PV" --out x badstate.dem
# kn, ks columns (load-step --frame-bonds stiffness) are exported as they
# are; each bad case is refused at its row, as lib/records.c does
awk -F'\t' -v OFS='\t' '/^section bond_states/{on=1; print; next} on==1{print $0, "kn", "ks"; on=2; next}
    on==2{print $0, "f", "f"; on=3; next} on==3 && NF==3{print $0, 1000 * $1 + $2 + 0.5, 0.25 * $2; next} {print}' small.dem > smallk.dem
py "$PV" --out pvk smallk.dem 2> note.err
check "kn, ks columns: converter exits 0, no note" test $? -eq 0 -a ! -s note.err
py - <<'PY'
import meshio, numpy as np
def check(ok, what):
    print(("ok - " if ok else "not ok - ") + what)
b = meshio.read("pvk/specimen_bonds_0002.vtu")
k = np.arange(7)
kn, ks, dn, ds = (b.cell_data[c][0] for c in ("kn", "ks", "dn", "ds"))
check(np.array_equal(kn, 2000 + k + 0.5) and np.array_equal(ks, 0.25 * k), "kn, ks of frame 2: the stream's bond_states columns (exact)")
check(np.array_equal(b.cell_data["fn"][0], kn * dn) and np.array_equal(b.cell_data["fs"][0], ks * ds), "fn = kn dn, fs = ks ds (exact)")
PY
row3_6=$(grep -n "$(printf '^3\t6\t1\t')" smallk.dem | cut -d: -f1)
sed "$(printf 's/^3\t6\t1\t3006.5\t/3\t6\t1\t-3006.5\t/')" smallk.dem > kneg.dem
expect_fail 1 "kneg.dem:$row3_6: bond 6 in frame 3: stiffness kn = -3006.5 (finite and >= 0 expected)" py "$PV" --out x kneg.dem
sed "$(printf 's/^3\t6\t1\t3006.5\t1.5$/3\t6\t1\t3006.5\tnan/')" smallk.dem > knan.dem
expect_fail 1 "knan.dem:$row3_6: bond 6 in frame 3: stiffness ks = nan (finite and >= 0 expected)" py "$PV" --out x knan.dem
sed -e "$(printf '/^3\t6\t1\t3006.5\t1.5$/d')" -e 's/^section bond_states 28$/section bond_states 27/' smallk.dem > krows.dem
expect_fail 1 "krows.dem:$(grep -n "$(printf '^0\t0\t0\t')" krows.dem | cut -d: -f1): section 'bond_states' has 27 rows, not one per frame and bond (4 x 7)" py "$PV" --out x krows.dem
awk -F'\t' -v OFS='\t' '/^section bond_states/{on=1; print; next} on==1{print $1, $2, $3, $4; on=2; next}
    on==2{print $1, $2, $3, $4; on=3; next} on==3 && NF==5{print $1, $2, $3, $4; next} {print}' smallk.dem > knoks.dem
expect_fail 1 "knoks.dem: section 'bond_states' has no column 'ks'" py "$PV" --out x knoks.dem
# binary: the row's byte offset (dem_where's "file: byte N")
"$BIN/dem-cat" --format binary kneg.dem > kneg.bin 2>/dev/null
expect_fail 1 "kneg.bin: byte" py "$PV" --out x kneg.bin
# the records' one rule (lib/records.c), each case refused with its message
sed 's/^2\t4\t9\t0.0025\t/5\t4\t9\t0.0025\t/' small.dem > fr-order.dem
expect_fail 1 "row 2: frame 5 out of order: frames are numbered 0..n-1" py "$PV" --out x fr-order.dem
sed 's/^0\t0\t0\t0\t0\t0\t0\t0$/0\t1\t0\t0\t0\t0\t0\t0/' small.dem > fr-zero.dem
expect_fail 1 "frame 0 (the undeformed state) has event 1, not 0" py "$PV" --out x fr-zero.dem
sed 's/^2\t4\t9\t0.0025\t/2\t1\t9\t0.0025\t/' small.dem > fr-decr.dem
expect_fail 1 "frame events must not decrease: 1 after 2" py "$PV" --out x fr-decr.dem
sed 's/^3\t6\t5\t0.0035\t/3\t7\t5\t0.0035\t/' small.dem > fr-noev.dem
expect_fail 1 "frame 3 names event 7, which is not in the events section" py "$PV" --out x fr-noev.dem
awk '/^section displacements/{skip=1} /^section permeability/{skip=0} !skip' small.dem > nodisp.dem
expect_fail 1 "nodisp.dem: missing section 'displacements'" py "$PV" --out x nodisp.dem
sed 's/^2\t3\t0.002\t-0.004\t0.0002$/2\t2\t0.002\t-0.004\t0.0002/' small.dem > disp-twice.dem
expect_fail 1 "second displacement of grain 2 in frame 2" py "$PV" --out x disp-twice.dem
sed -e '/^2\t3\t0.002\t-0.004\t0.0002$/d' -e 's/^section displacements 16$/section displacements 15/' small.dem > disp-short.dem
expect_fail 1 "frame 2 has displacements for 3 of 4 grains" py "$PV" --out x disp-short.dem
sed 's/^3\t10\t10\t2.5\t/2\t10\t10\t2.5\t/' small.dem > ev-order.dem
expect_fail 1 "ev-order.dem: event numbers must increase: 2 after 2" py "$PV" --out x ev-order.dem
printf 'DEMSTREAN 1 text\n' > bad.dem
expect_fail 1 "bad.dem:1: not a DEM stream" py "$PV" --out x bad.dem
expect_fail 1 "nosuch.dem: cannot open" py "$PV" --out x nosuch.dem
sed 's/^section grains 4/section grains 5/' small.dem > short.dem
expect_fail 1 "short.dem:" py "$PV" --out x short.dem
expect_fail 2 "unknown option '--frames'" py "$PV" --frames 3 small.dem
grep -v '^flow_radius_factor' small.dem > nokey.dem
expect_fail 1 "header has no key 'flow_radius_factor'" py "$PV" --out x nokey.dem

# 2. A loaded specimen.
"$BIN/pack" --width 5 --height 10 --seed 2 | "$BIN/cement" | "$BIN/assemble" |
    "$BIN/load-step" --events 40 --frame-bonds stiffness | "$BIN/flow" --pressures >run.dem 2>/dev/null
check "pack | cement | assemble | load-step --frame-bonds stiffness | flow --pressures" grep -q '^section pressures ' run.dem
py "$PV" --out pvr run.dem
check "converter on the loaded specimen exits 0" test $? -eq 0
"$BIN/dem-cat" --format binary run.dem > run.bin; py_in run.bin "$PV" --out pvrb
same=1; for f in pvr/*; do cmp -s "$f" "pvrb/${f#pvr/}" || same=0; done
check "loaded specimen: binary input gives the same files" test "$same" = 1
cat >checkrun.py <<'PY'
import math, os, sys, meshio, numpy as np
sys.path.insert(0, os.environ["TESTS"])
from text_stream import read, check  # text streams, independent of the converter's reader
path, out, tol_cons = sys.argv[1], sys.argv[2], float(sys.argv[3])
want_states = set(int(v) for v in (sys.argv[4] if len(sys.argv) > 4 else "1,2").split(","))
head, s = read(path)
G, B, F = s["grains"], s["bonds"], s["frames"]
ng, nb, nf = len(G["id"]), len(B["id"]), len(F["frame"])
npore, nc = len(s["pores"]["id"]), len(s["conduits"]["id"])
nbound = sum(1 for v in s["conduits"]["pore_b"] if v < 0)
u = {}
for f, g, x, y, r in zip(*(s["displacements"][c] for c in ("frame", "grain", "ux", "uy", "rot"))):
    u[f, g] = (x, y, r)
def disp(f, g):
    return u.get((f, g), (0.0, 0.0, 0.0))
b = [meshio.read("%s/specimen_bonds_%04d.vtu" % (out, f)) for f in range(nf)]
p = [meshio.read("%s/specimen_pores_%04d.vtu" % (out, f)) for f in range(nf)]
gm = meshio.read("%s/specimen_grains_%04d.vtu" % (out, nf - 1))
check(gm.points.shape[0] == ng and len(b[0].cells_dict["line"]) == nb and b[0].points.shape[0] == ng + sum(1 for v in B["b"] if v < 0)
      and p[0].points.shape[0] == npore + nbound and len(p[0].cells_dict["line"]) == nc,
      "counts: %d grains, %d bond lines, %d pores + %d reservoir points, %d conduits" % (ng, nb, npore, nbound, nc))
sp = s.get("springs")
BS = s["bond_states"]
if "kn" in BS:  # --frame-bonds stiffness (a hand-made stream may carry the states alone)
    same = all(np.array_equal(b[f].cell_data[c][0], np.array(BS[c][f * nb:(f + 1) * nb])) for f in range(nf) for c in ("kn", "ks"))
    check(same, "kn, ks of every bond at every frame: the stream's bond_states columns (tolerance 0)")
if "kn" in BS:
    same = all(np.array_equal(b[f].cell_data["fn"][0], b[f].cell_data["kn"][0] * b[f].cell_data["dn"][0]) and
               np.array_equal(b[f].cell_data["fs"][0], b[f].cell_data["ks"][0] * b[f].cell_data["ds"][0]) for f in range(nf))
    check(same, "fn = kn dn, fs = ks ds at every frame (exact)")
if sp:
    # intact grain-grain bonds: dn, ds (lib/mech.c geometry) and fn = kn dn, fs = ks ds
    worst, n, exact = 0.0, 0, 0
    for f in (nf // 2, nf - 1):
        st = b[f].cell_data["state"][0]
        for k in range(nb):
            i, j = B["a"][k], B["b"][k]
            if j < 0 or st[k] != 0 or not sp["active"][k]:
                continue
            # np.hypot is the C library's hypot, as in lib/mech.c (math.hypot
            # may differ in the last bit)
            dx, dy = G["x"][j] - G["x"][i], G["y"][j] - G["y"][i]; d = float(np.hypot(dx, dy))
            nx, ny = dx / d, dy / d
            ua, ub = disp(f, i), disp(f, j)
            la = G["r"][i] + (d - G["r"][i] - G["r"][j]) / 2
            dn = (ub[0] - ua[0]) * nx + (ub[1] - ua[1]) * ny
            ds = -(ub[0] - ua[0]) * ny + (ub[1] - ua[1]) * nx - (la * ua[2] + (d - la) * ub[2])
            fn, fs = sp["kn"][k] * dn, sp["ks"][k] * ds
            exact += b[f].cell_data["fn"][0][k] == fn and b[f].cell_data["dn"][0][k] == dn
            for got, want in ((b[f].cell_data["fn"][0][k], fn), (b[f].cell_data["fs"][0][k], fs)):
                worst = max(worst, abs(got - want) / max(abs(want), 1e-300))
            n += 1
    check(n > 0 and exact == n, "intact bonds at frames %d, %d: dn and fn = kn dn exactly as computed here (%d of %d bonds)" % (nf // 2, nf - 1, exact, n))
    check(n > 0 and worst <= 1e-12, "intact bonds: fn, fs = ks ds (with rotations) as computed here within 1e-12 (worst %.2g)" % worst)
    # the first tensile failure of a grain-grain bond
    ev = s["events"]
    hit = [(e, el) for e, el, m in zip(ev["event"], ev["element"], ev["mode"]) if m == 1 and B["b"][el] >= 0]
    if 1 not in want_states:
        pass  # the frictional model: a tensile failure makes a contact (state 5)
    elif hit:
        e, k = hit[0]
        fe = F["event"].index(e); fa = fe + 1
        if fa < nf:
            res = float(head["material_residual"])
            dn = b[fa].cell_data["dn"][0][k]
            check(b[fe].cell_data["state"][0][k] == 0 and b[fe].cell_data["mode"][0][k] == 0,
                  "bond %d at the frame of its own event %d: still intact (frame semantics)" % (k, e))
            check(b[fa].cell_data["state"][0][k] == 1 and b[fa].cell_data["mode"][0][k] == 1 and b[fa].cell_data["failed_event"][0][k] == e,
                  "bond %d at the next frame: state 1, mode 1 (tensile), failed_event %d" % (k, e))
            check(abs(b[fa].cell_data["kn"][0][k] - res * sp["kn"][k]) <= 1e-15 * sp["kn"][k] and
                  abs(b[fa].cell_data["fn"][0][k] - res * sp["kn"][k] * dn) <= 1e-14 * abs(res * sp["kn"][k] * dn),
                  "bond %d after tension failure: kn = residual kn0, fn = residual kn0 dn" % k)
    else:
        check(False, "the run has a tensile failure of a grain-grain bond")
    # force balance on every grain at every frame: the springs' forces with
    # the stiffness of every state (tensile, shear, grain-broken) cancel
    worst, nmodes = 0.0, set()
    for f in range(1, nf):
        fn, fs = b[f].cell_data["fn"][0], b[f].cell_data["fs"][0]
        nmodes |= set(int(v) for v in b[f].cell_data["state"][0])
        Fx, Fy, S = np.zeros(ng), np.zeros(ng), np.zeros(ng)
        for k in range(nb):
            i, j = B["a"][k], B["b"][k]
            if j >= 0:
                dx, dy = G["x"][j] - G["x"][i], G["y"][j] - G["y"][i]; d = math.hypot(dx, dy)
                nx, ny = dx / d, dy / d
                fx, fy = fn[k] * nx - fs[k] * ny, fn[k] * ny + fs[k] * nx
                Fx[i] += fx; Fy[i] += fy; Fx[j] -= fx; Fy[j] -= fy
                S[i] += abs(fx) + abs(fy); S[j] += abs(fx) + abs(fy)
            else:
                nx, ny = {-1: (0, -1), -2: (0, 1), -3: (-1, 0), -4: (1, 0)}[j]
                Fx[i] += fn[k] * nx; Fy[i] += fn[k] * ny; S[i] += abs(fn[k])
        m = S > 0
        worst = max(worst, float(((np.abs(Fx) + np.abs(Fy))[m] / S[m]).max()))
    check(worst <= 1e-10 and want_states.issubset(nmodes), "force balance on every grain at every frame, states %s: worst %.2g <= 1e-10" % (sorted(nmodes), worst))
if "pressures" not in s:
    sys.exit(0)
# pressures: the stream's, on the pore points and conduit ends
P = s["pressures"]
same = True
for f in range(nf):
    for col in ("p_y", "p_x"):
        same &= list(p[f].point_data[col][:npore]) == P[col][f * npore:(f + 1) * npore]
check(same, "pores: p_y, p_x of every frame = the pressures section")
# conduit flow conservation at every solved (coalesced) pore of every frame
worst, nchk = 0.0, 0
for f in range(nf):
    lines = p[f].cells_dict["line"]
    co = p[f].point_data["coalesced"]
    for d, col in (("y", "p_y"), ("x", "p_x")):
        q = p[f].cell_data["flow_" + d][0]
        pa, pb = p[f].cell_data["p_a_" + d][0], p[f].cell_data["p_b_" + d][0]
        pres = p[f].point_data[col]
        check_end = np.where(co[lines[:, 1]] >= 0, co[lines[:, 1]], -1)
        net = np.zeros(npore); tot = np.zeros(npore)
        for c in range(nc):
            A, Bn = co[lines[c, 0]], check_end[c]
            if Bn == A:
                continue
            net[A] += q[c]; tot[A] += abs(q[c])
            if Bn >= 0:
                net[Bn] -= q[c]; tot[Bn] += abs(q[c])
        Q = sum(q[c] for c in range(nc) if pb[c] == 0 and check_end[c] < 0)
        for v in range(npore):
            if co[v] == v and pres[v] >= 0 and tot[v] > 0:
                worst = max(worst, abs(net[v]) / (tot[v] if tol_cons < 1e-7 else Q)); nchk += 1
what = "relative to the flows through the pore" if tol_cons < 1e-7 else "relative to the network flow Q (this specimen's conductances span too many decades for a local 1e-8, docs/MODEL-flow.md)"
check(nchk > 0 and worst <= tol_cons, "conduit flows g (p_a - p_b) balance at %d solved pores: worst %.2g <= %g, %s" % (nchk, worst, tol_cons, what))
PY
# checkrun.py's checks, and a not-ok line when it stops before its end (a
# traceback would otherwise leave the checks after it unrun and unseen)
checkrun() {
    py checkrun.py "$@"
    local rc=$?
    [ "$rc" -eq 0 ] || echo "not ok - checkrun.py $*: exited $rc before its last check"
}
checkrun run.dem pvr 1e-6
# the same run without --frame-bonds stiffness: everything but kn, ks, fn, fs
"$BIN/pack" --width 5 --height 10 --seed 2 | "$BIN/cement" | "$BIN/assemble" |
    "$BIN/load-step" --events 40 | "$BIN/flow" --pressures >run0.dem 2>/dev/null
py "$PV" --out pvr0 run0.dem 2> note0.err
check "without --frame-bonds stiffness: converter exits 0 with one note" test $? -eq 0 -a "$(wc -l < note0.err)" = 1
py - <<'PY'
import meshio, numpy as np
def check(ok, what):
    print(("ok - " if ok else "not ok - ") + what)
a, b = meshio.read("pvr/specimen_bonds_0040.vtu"), meshio.read("pvr0/specimen_bonds_0040.vtu")
check(set(a.cell_data) - set(b.cell_data) == {"kn", "ks", "fn", "fs"} and
      all(np.array_equal(a.cell_data[c][0], b.cell_data[c][0]) for c in b.cell_data),
      "without --frame-bonds stiffness: the same bond data but kn, ks, fn, fs (not guessed)")
PY

# The options beyond the paper's rules: --contact (a broken bond in
# compression has Kn = contact stiffness x Kn0) and --shear-softening 2
# (state 4 at the second shear failure, as tensile); no pressures section.
"$BIN/pack" --width 5 --height 10 --seed 2 | "$BIN/cement" |
    "$BIN/assemble" --contact --contact-stiffness 0.5 --shear-softening 2 |
    "$BIN/load-step" --events 40 --frame-bonds stiffness | "$BIN/flow" >opt.dem 2>/dev/null
py "$PV" --out pvo opt.dem
check "--contact --shear-softening 2: converter exits 0" test $? -eq 0
checkrun opt.dem pvo 1e-6
py - <<'PY'
import meshio, numpy as np
def check(ok, what):
    print(("ok - " if ok else "not ok - ") + what)
b0, b = meshio.read("pvo/specimen_bonds_0000.vtu"), meshio.read("pvo/specimen_bonds_0040.vtu")
kn0, ks0 = b0.cell_data["kn"][0], b0.cell_data["ks"][0]
st, kn, ks, dn, act = (b.cell_data[c][0] for c in ("state", "kn", "ks", "dn", "active"))
gone = np.isin(st, (1, 3, 4)) & (act == 1)
c, o = gone & (dn < 0), gone & (dn > 0)
check(c.sum() > 0 and np.all(kn[c] == 0.5 * kn0[c]) and o.sum() > 0 and np.all(kn[o] == 1e-3 * kn0[o]),
      "--contact: %d broken bonds in compression with kn = 0.5 kn0, %d in tension with the residual 1e-3 kn0" % (c.sum(), o.sum()))
s4 = st == 4
check(s4.sum() > 0 and np.all(b.cell_data["shear_failures"][0][s4] == 2) and np.allclose(ks[s4], 1e-3 * ks0[s4], rtol=1e-15, atol=0),
      "--shear-softening 2: %d bonds shear-broken (state 4) at the 2nd shear failure, ks = residual ks0" % s4.sum())
check("p_y" not in meshio.read("pvo/specimen_pores_0040.vtu").point_data, "no pressures section: pores without pressures")
PY
# the frictional model: contacts (state 5) with the slip loop's secant ks;
# their mode is their latest failure; kn, ks the stream's, force balance
"$BIN/pack" --width 5 --height 10 --seed 2 | "$BIN/cement" | "$BIN/assemble" --model frictional |
    "$BIN/load-step" --events 60 --frame-bonds stiffness | "$BIN/flow" >fric.dem 2>/dev/null
py "$PV" --out pvf fric.dem
check "--model frictional: converter exits 0" test $? -eq 0
checkrun fric.dem pvf 1e-6 2,5
py - <<'PY'
import meshio, numpy as np
def check(ok, what):
    print(("ok - " if ok else "not ok - ") + what)
b = meshio.read("pvf/specimen_bonds_0060.vtu")
st, mode = b.cell_data["state"][0], b.cell_data["mode"][0]
c = st == 5
check(c.sum() > 0 and np.all(np.isin(mode[c], (1, 2, 3))), "--model frictional: %d contacts, each with the mode of its latest failure" % c.sum())
PY
# non-proportional loading (--loading confined): its contact events (mode
# 5, a side-dependent bond crossing dn = 0) are no failures (refused on main)
"$BIN/pack" --width 5 --height 10 --seed 2 | "$BIN/cement" | "$BIN/assemble" --loading confined --confinement 5 |
    "$BIN/load-step" --until-post-peak 0.5 --frame-bonds stiffness | "$BIN/flow" >conf.dem 2>/dev/null
check "--loading confined: the run has a contact event (mode 5)" sh -c "'$BIN/dem-cat' --section events conf.dem | awk -F'\t' 'NR>1 && \$9==5{f=1} END{exit !f}'"
py "$PV" --out pvc conf.dem
check "--loading confined: converter exits 0" test $? -eq 0
checkrun conf.dem pvc 1e-6

# 3. A well-conditioned grid with frames, a grain fracture and closure.
awk -v nx=8 -v ny=10 -v seed=3 -f "$FIXTURES/flow_grid.awk" >grid.dem
n=$(awk '/^section grains /{print $3}' grid.dem)
nb=$(awk '/^section bonds /{print $3}' grid.dem)
# bond_states as load-step writes them: frame 2 (event 2) after grain 35's
# fracture, its bonds broken (3)
awk -v n="$n" -v nb="$nb" -F'\t' '
    /^section grains /{g=1; k=0; print; next}
    g && ++k>2 && NF==4 {X[$1]=$2; Y[$1]=$3} g && k==n+2 {g=0}
    /^section bonds /{bs=1; kb=0; print; next}
    bs && ++kb>2 && NF==6 {A[$1]=$2; B[$1]=$3} bs && kb==nb+2 {bs=0}
    /^end_stream$/{
        print "section events 2"
        print "event\tload_factor\taxial_stress\tlateral_stress\taxial_strain\tlateral_strain\tvolumetric_strain\telement\tmode\tx\ty\tangle"
        print "i\tf\tf\tf\tf\tf\tf\ti\ti\tf\tf\tf"
        print "1\t1\t1\t0\t0\t0\t0\t35\t3\t" X[35] "\t" Y[35] "\t90"
        # event 2 (a tensile failure, not yet applied at frame 2) is the event frame 2 names
        print "2\t1\t1\t0\t0\t0\t0\t0\t1\t" X[0] "\t" Y[0] "\t0"
        print "section frames 3"
        print "frame\tevent\tload_factor\taxial_strain\tu_bottom\tu_top\tu_left\tu_right"
        print "i\ti\tf\tf\tf\tf\tf\tf"
        print "0\t0\t0\t0\t0\t0\t0\t0"
        print "1\t1\t1\t0.01\t0\t-0.05\t0\t0"
        print "2\t2\t1\t0.01\t0\t-0.05\t0\t0"
        print "section displacements " 3 * n
        print "frame\tgrain\tux\tuy\trot"
        print "i\ti\tf\tf\tf"
        for (f = 0; f < 3; f++) for (i = 0; i < n; i++)
            printf "%d\t%d\t%.17g\t%.17g\t0\n", f, i, (f ? 0.002 * X[i] : 0), (f ? -0.01 * Y[i] : 0)
        print "section bond_states " 3 * nb
        print "frame\tbond\tstate"
        print "i\ti\ti"
        for (f = 0; f < 3; f++) for (i = 0; i < nb; i++)
            printf "%d\t%d\t%d\n", f, i, (f == 2 && (A[i] == 35 || B[i] == 35)) ? 3 : 0
    }
    {print}' grid.dem | "$BIN/flow" --pressures --radius-factor 1.2 --length-factor 0.8 >gridp.dem 2>/dev/null
py "$PV" --out pvg gridp.dem
check "grid specimen: converter exits 0" test $? -eq 0
checkrun gridp.dem pvg 1e-8
py - <<'PY'
import meshio, numpy as np
def check(ok, what):
    print(("ok - " if ok else "not ok - ") + what)
p1, p2 = meshio.read("pvg/specimen_pores_0001.vtu"), meshio.read("pvg/specimen_pores_0002.vtu")
co1, co2 = p1.point_data["coalesced"], p2.point_data["coalesced"]
res = p2.point_data["reservoir"] == 0
merged = [v for v in range(int(res.sum())) if co2[v] != v]
check(np.all(co1[res] == np.arange(int(res.sum()))) and len(merged) > 0,
      "grid: the fracture of grain 35 (event 1) coalesces %d pores from frame 2 on, none at frame 1" % len(merged))
check(all(p2.point_data["p_y"][v] == p2.point_data["p_y"][co2[v]] for v in merged), "grid: coalesced pores share one pressure")
PY

# 4. `make paraview CASE=<scene> SEEDS=...` (issue 18, item 16): the series
# of each seed's run under results/<scene>/seed-<S>/paraview/, running the
# pipeline up to it first (200 grains, one seed): paraview.dem, the scene's
# load-step run with --frame-bonds stiffness, flowed; kn, ks its own.
R=$PWD/res
M=(make -s --no-print-directory -C "$ROOT" BIN="$BIN" BUILD="$BUILD" RESULTS="$R" SEEDS=1 PACK_OPTS="--grains 200")
"${M[@]}" paraview CASE=biaxial > mpv.out 2> mpv.err
check "make paraview CASE=biaxial SEEDS=1: exit 0" test $? -eq 0
P=$R/biaxial/seed-1/paraview
check "make paraview: three .pvd collections in results/biaxial/seed-1/paraview/" test "$(ls "$P"/*.pvd 2>/dev/null | wc -l)" = 3
nev=$("$BIN/dem-cat" --section frames "$R/biaxial/seed-1/paraview.dem" | awk 'END{print NR-1}')
"$BIN/dem-cat" --section bond_states "$R/biaxial/seed-1/paraview.dem" > mpv-bs.tsv
check "make paraview: paraview.dem's bond_states has kn, ks (load-step --frame-bonds stiffness)" \
    test "$(head -1 mpv-bs.tsv)" = "$(printf 'frame\tbond\tstate\tkn\tks')"
check "make paraview: paraview.dem has permeability (flowed)" sh -c "'$BIN/dem-cat' --section permeability '$R/biaxial/seed-1/paraview.dem' | head -1 | grep -q kyy"
"${M[@]}" -n paraview CASE=biaxial > mpv2.out 2>&1
check "make paraview: a second run converts nothing" sh -c "! grep -q paraview.py mpv2.out"
py - "$P" "$nev" <<'PY'
import os, re, sys, meshio
def check(ok, what):
    print(("ok - " if ok else "not ok - ") + what)
d, nev = sys.argv[1], int(sys.argv[2])
files = {}
for part in ("grains", "bonds", "pores"):
    pvd = open(os.path.join(d, "specimen_%s.pvd" % part)).read()
    files[part] = re.findall(r'file="([^"]+)"', pvd)
n = len(files["grains"])
check(n > 1 and all(len(f) == n for f in files.values()), "make paraview: %d time steps in each collection" % n)
check(n == nev, "make paraview: one time step per frame of paraview.dem: %d = %d" % (n, nev))
check(all(os.path.exists(os.path.join(d, f)) for fs in files.values() for f in fs), "make paraview: every .vtu of the collections exists")
g = meshio.read(os.path.join(d, files["grains"][-1]))
check(g.points.shape[0] == 200, "make paraview: the last grains file holds the 200 grains")
import numpy as np
rows = [l.split("\t") for l in open("mpv-bs.tsv").read().split("\n")[1:] if l]
nb = len(meshio.read(os.path.join(d, files["bonds"][0])).cells_dict["line"])
last = meshio.read(os.path.join(d, files["bonds"][-1]))
want = np.array([float(r[3]) for r in rows[(n - 1) * nb:n * nb]])
check(np.array_equal(last.cell_data["kn"][0], want), "make paraview: the last frame's kn = paraview.dem's (%d bonds, exact)" % nb)
PY
[ $? -eq 0 ] || notok "make paraview: the series reads back with meshio"
check "make paraview: no temporary folder left" test ! -e "$P.tmp"
expect_fail 2 "CASE='nosuch' is not a scene" "${M[@]}" paraview CASE=nosuch
