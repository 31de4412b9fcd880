# SPDX-License-Identifier: GPL-2.0-or-later
# pipelines/paraview.py: the ParaView time series of fixtures/cracks_small.dem
# read back with meshio (counts, radii, displacements, bond states per
# frame, conductances), text and binary input giving the same files, and
# clear errors on bad input.
. "$TESTS/lib.sh"
PV="$ROOT/pipelines/paraview.py"
cp "$FIXTURES/cracks_small.dem" small.dem
"$PYTHON" "$PV" --out pv small.dem
check "converter exits 0" test $? -eq 0
check "three .pvd collections and 4 frames x 2 + 1 .vtu files" test "$(ls pv/*.pvd | wc -l) $(ls pv/*.vtu | wc -l)" = "3 9"
"$PYTHON" - <<'PY'
import re, meshio, numpy as np
def check(ok, what):
    print(("ok - " if ok else "not ok - ") + what)
pvd = open("pv/specimen_grains.pvd").read()
steps = re.findall(r'timestep="([^"]+)"[^>]*file="([^"]+)"', pvd)
check([float(t) for t, _ in steps] == [0, 1, 2, 3], "grains.pvd: time steps 0..3 (one per frame)")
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
b3 = meshio.read("pv/specimen_bonds_0003.vtu")
check(len(b3.cells_dict["line"]) == 7 and b3.points.shape[0] == 6, "bonds: 7 lines, 4 grain + 2 wall points")
check(list(b1.cell_data["state"][0]) == [1, 0, 0, 0, 0, 0, 0], "bonds at frame 1 (event 2): bond 0 tensile")
check(list(b3.cell_data["state"][0]) == [1, 1, 3, 0, 2, 3, 1], "bonds at frame 3 (event 6): tensile, tensile, grain, intact, shear, grain, tensile")
check(list(b3.cell_data["failed_event"][0]) == [1, 2, 4, 0, 3, 4, 5], "bonds: failing events")
check(np.allclose(b3.cell_data["width"][0], [0.4, 0.4, 0.4, 0.4, 0.3, 0.35, 0.35], rtol=0, atol=1e-15), "bonds: widths")
top = b3.cells_dict["line"][6][1]
check(abs(b3.points[top][1] - 4) < 1e-15 and abs(b3.point_data["displacement"][top][1] + 0.014) < 1e-15, "bonds: top wall point on y = 4 moves with u_top of frame 3")
p = meshio.read("pv/specimen_pores.vtu")
check(len(p.cells_dict["line"]) == 3 and p.points.shape[0] == 4, "pores: 3 conduits, 2 pores + 2 reservoir points")
check(np.allclose(p.cell_data["conductance"][0], np.array([0.05, 0.04, 0.05])**4 / np.array([0.4, 0.35, 0.4]), rtol=1e-14, atol=0), "conduits: conductance r^4/l (Eq. 4)")
check(list(p.cell_data["boundary"][0]) == [0, 1, 1], "conduits: two boundary conduits")
PY
"$BIN/dem-cat" --format binary small.dem > small.bin
"$PYTHON" "$PV" --out pvb --name specimen < small.bin
same=1; for f in pv/*; do cmp -s "$f" "pvb/${f#pv/}" || same=0; done
check "binary input from stdin gives the same files as text" test "$same" = 1
# no frames: one time step
awk '/^section frames/{skip=1} /^section permeability/{skip=1} /^section pores/{skip=0} !skip' small.dem | sed '/^section displacements/,/^section pores/{/^section pores/!d}' > noframes.dem
"$PYTHON" "$PV" --out pvn noframes.dem
check "no frames: one time step" test "$(grep -c DataSet pvn/specimen_grains.pvd)" = 1
printf 'DEMSTREAN 1 text\n' > bad.dem
expect_fail 1 "bad.dem:1: not a DEM stream" "$PYTHON" "$PV" --out x bad.dem
expect_fail 1 "nosuch.dem: cannot open" "$PYTHON" "$PV" --out x nosuch.dem
sed 's/^section grains 4/section grains 5/' small.dem > short.dem
expect_fail 1 "short.dem:" "$PYTHON" "$PV" --out x short.dem
expect_fail 2 "unknown option '--frames'" "$PYTHON" "$PV" --frames 3 small.dem
