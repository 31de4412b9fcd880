# SPDX-License-Identifier: GPL-2.0-or-later
# assemble: header keys and sections, K checked by an outside solver
# (numpy's dense solve of the --matrix-market output against load-step's
# first frame), bad input and usage errors.
. "$TESTS/lib.sh"
"$BIN/pack" --width 4 --height 8 --seed 5 | "$BIN/cement" >spec.dem
check "small specimen made" test -s spec.dem
"$BIN/assemble" --stats --matrix-market K.mtx spec.dem >asm.dem 2>stats.txt
check "assemble exits 0" test -s asm.dem
for k in material_e material_g material_ct material_cs material_cg material_stiffness_scale \
    material_residual material_shear_reduction material_friction_slope loading loading_ratio \
    dof_count dof_top dof_right; do
    check "header key $k" grep -q "^$k " asm.dem
done
check "default loading biaxial" grep -qx "loading biaxial" asm.dem
check "Table 2 E" grep -qx "material_e 200" asm.dem
nb=$(awk '/^section bonds /{print $3}' asm.dem)
ng=$(awk '/^section grains /{print $3}' asm.dem)
check "springs: one row per bond" grep -qx "section springs $nb" asm.dem
check "skeleton: one row per grain" grep -qx "section skeleton $ng" asm.dem
check "K.mtx and K.mtx.rhs written" test -s K.mtx -a -s K.mtx.rhs
dofs=$(stat_of dofs stats.txt)
check "stats dofs = dof_count" grep -qx "dof_count $dofs" asm.dem
"$BIN/load-step" --events 1 asm.dem >ls.dem
check "load-step on the assembled stream" test -s ls.dem
# Outside solve: K u = F densely, lambda_1 u against frame 1 of load-step.
if "$PYTHON" -c 'import numpy' 2>/dev/null; then
    "$PYTHON" - K.mtx K.mtx.rhs ls.dem >py.out <<'PYEOF'
import sys
import numpy as np
def mm(path):
    lines = [l for l in open(path) if not l.startswith('%')]
    head = lines[0].split()
    if len(head) == 3:
        n = int(head[0]); K = np.zeros((n, n))
        for l in lines[1:]:
            i, j, v = l.split(); i = int(i) - 1; j = int(j) - 1
            K[i, j] += float(v)
            if i != j: K[j, i] += float(v)
        return K
    return np.array([float(l) for l in lines[1:]])
def section(path, name):
    rows, cols, mode = [], None, 0
    for line in open(path):
        if line.startswith('section '):
            mode = 1 if line.split()[1] == name else 0; continue
        if mode == 1: cols = line.rstrip('\n').split('\t'); mode = 2; continue
        if mode == 2: mode = 3; continue
        if mode == 3:
            if line.startswith('section') or line.startswith('end_stream'): break
            rows.append(dict(zip(cols, line.rstrip('\n').split('\t'))))
    return rows
K = mm(sys.argv[1]); F = mm(sys.argv[2])
u = np.linalg.solve(K, F)
sym = np.abs(K - K.T).max()
res = np.linalg.norm(K @ u - F) / np.linalg.norm(F)
skel = {int(r['grain']): int(r['dof']) for r in section(sys.argv[3], 'skeleton')}
lam = float(section(sys.argv[3], 'frames')[1]['load_factor'])
worst, scale = 0.0, 0.0
for r in section(sys.argv[3], 'displacements'):
    if r['frame'] != '1': continue
    d = skel[int(r['grain'])]
    for c, name in enumerate(('ux', 'uy')):
        want = lam * u[d + c] if d >= 0 else 0.0
        worst = max(worst, abs(float(r[name]) - want)); scale = max(scale, abs(want))
print(sym, res, worst / scale, np.linalg.eigvalsh(K).min() > 0)
PYEOF
    read -r sym res rel spd <py.out
    check "outside: K symmetric" close_rel "$sym" 0 0
    check "outside: dense residual small ($res)" awk -v r="$res" 'BEGIN{exit !(r < 1e-9)}'
    check "outside: K positive definite" test "$spd" = True
    check "outside: displacements agree with load-step ($rel, tol 1e-8)" \
        awk -v r="$rel" 'BEGIN{exit !(r < 1e-8)}'
else
    notok "numpy missing: cannot run the outside solve"
fi
# uniaxial-axial drops the side platens: no dof_right
"$BIN/assemble" --loading uniaxial-axial spec.dem >ua.dem
check "uniaxial-axial: right platen absent" grep -qx "dof_right -1" ua.dem
"$BIN/assemble" --loading uniaxial-lateral spec.dem >ul.dem
check "uniaxial-lateral: top platen held" grep -qx "dof_top -1" ul.dem
# determinism
cp K.mtx K1.mtx
"$BIN/assemble" --stats --matrix-market K.mtx spec.dem >asm2.dem 2>/dev/null
check "same input, same bytes" cmp -s asm.dem asm2.dem
check "same matrix, same bytes" cmp -s K.mtx K1.mtx
# bad input and usage
printf 'garbage\n' >bad.dem
expect_fail 1 "assemble:" "$BIN/assemble" bad.dem
"$BIN/pack" --width 4 --height 8 --seed 5 >nobonds.dem
expect_fail 1 "bonds" "$BIN/assemble" nobonds.dem
expect_fail 2 "--loading" "$BIN/assemble" --loading sideways spec.dem
expect_fail 2 "--ordering" "$BIN/assemble" --ordering nd spec.dem
# the rigid-mode detection does not depend on the ordering
for o in amd metis; do "$BIN/assemble" --ordering $o --stats spec.dem >/dev/null 2>ord_$o.st; done
check "--ordering metis: as many pins as amd ($(stat_of pins ord_metis.st) / $(stat_of pins ord_amd.st))" \
    test "$(stat_of pins ord_metis.st)" = "$(stat_of pins ord_amd.st)"
check "--stats: ordering, pin_rounds, pin_suspects reported" \
    sh -c "grep -q '^ordering	metis' ord_metis.st && grep -q '^pin_rounds	' ord_metis.st && grep -q '^pin_suspects	' ord_metis.st"
expect_fail 2 "--shear-reduction" "$BIN/assemble" --shear-reduction 0.95 spec.dem
expect_fail 2 "--residual" "$BIN/assemble" --residual 0 spec.dem
expect_fail 2 "unknown option" "$BIN/assemble" --bogus spec.dem
expect_fail 2 "--rhs needs" "$BIN/assemble" --rhs x spec.dem
expect_fail 1 "cannot write" "$BIN/assemble" --matrix-market /nonexistent/dir/K.mtx spec.dem
# no load-bearing path ("no load-bearing path"): cement too thin to reach the platens
"$BIN/pack" --width 4 --height 8 --seed 5 --min-gap 0.05 | "$BIN/cement" --ratio 0.001 >thin.dem
expect_fail 3 "no load-bearing path" "$BIN/assemble" thin.dem
