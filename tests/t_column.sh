# SPDX-License-Identifier: GPL-2.0-or-later
# A column of discs: its buckling load and its post-buckling branch (issue 33,
# Tests; docs/MODEL-large.md, "Tested: a column of discs").  N = 15, then
# N = 10, equal discs (r = 0.5 mm) touching centre to centre on x = 2.5
# between the platens (box 5 x N), bonded by cement --ratio 0.01 (only
# neighbours bond, and the end discs to the platens), assembled as the flat
# joint (--joint-elements 4: the rotational stiffness of an intact interface
# C = sum kn_i s_i^2 = Kn W^2 / 12 (1 - 1/n^2), read here from the stream),
# strengths 1e6 (nothing fails), --platen-friction 1, and driven by
# `load-step --geometry updated --control displacement` past its buckling.
# The imperfection: disc N // 2 (the middle one for N = 15) is offset
# laterally by e = 0.001 mm (e / L = 6.7e-5 at N = 15).  (`assemble
# --bending` is not used: the updated geometry refuses a stream with it,
# exit 2.)
#
# What the platens impose (lib/mech.c spring_geometry, lib/engine/updated_springs.c
# wall_dn, lib/laws/springs.c law_platen_force): a platen bond is one spring
# (no moment: a flat joint's platen bond is one element at offset 0); its
# normal spring acts on the centre's height (dn = the gap's change), and
# with --platen-friction its shear spring, ds = -u.t - (r + gap/2) theta, on
# the slip of the disc's point at the platen (the platen moves along its
# normal only; the Coulomb limit 1 x |fn| is never reached: the ends' lateral
# force is 0 for the perfect column).  So an end disc rolls on its platen
# without slip, its centre at a fixed height: ends held laterally with no
# rotational restraint, which roll (without platen friction nothing holds
# the ends laterally: the column sways at zero load).  Between discs ds =
# c0 turn - r (theta_a + theta_b): with stiff Kn, Ks the centres stay 2r
# apart and the line of centres turns by the mean of the two discs'
# rotations (discs rolling on each other); the flat joint's energy is
# 1/2 Kn dn^2 + 1/2 C (theta_b - theta_a)^2 (sum kn_i s_i = 0).
#
# The reference, derived for exactly these kinematics (rigid limit Kn, Ks ->
# infinity): potential 1/2 C sum (theta_{i+1} - theta_i)^2 - P sum 2r (1 -
# cos psi_i), psi_i = (theta_i + theta_{i+1}) / 2, lateral closure sum
# theta_i = 0.  Linearised, the interior equations are Hencky's bar-chain's
# (Hencky 1920; C. M. Wang, H. Zhang, R. Gao, W. Duan, N. Challamel, "Hencky
# bar-chain model for buckling and vibration of beams with elastic end
# restraints", Int. J. Struct. Stab. Dyn. 15(7):1540007, 2015, whose pinned
# chain of n links of length a has P_cr = (4 C / a) sin^2(pi / (2 n))) with
# C + P r / 2 in place of C (the rolling), and the rolling ends make the
# mode theta_j = sin(k (j - (N+1)/2)) with k = pi / (N - 1):
#     P_cr = (4 C / a) tan^2(pi / (2 (N - 1))),   a = 2r
# (0.6443 at N = 15, 1.578 at N = 10; Hencky's pinned chain of N links of
# length a would say 0.5545 and 1.242).  The test checks the closed form
# against the eigenvalue of the same linearised system (numpy).  The
# compliance left out: the shear springs' (Engesser's correction, P_cr /
# (1 + P_cr / (Ks a)), Ks a = 8040) and the normal springs' (P / (Kn a),
# Kn a = 4020): together 2.4e-4 of P_cr at N = 15, 5.9e-4 at N = 10.
#
# Checks, per column:
# (1) the bifurcation: Southwell's plot (w / P against w, w the lateral
#     displacement of disc N // 2, in 0.01-0.1 mm = 10-100 e, where the
#     post-buckling stiffening, beta (w / L)^2 <= 6e-5, and the
#     imperfection's higher modes are small) gives P_cr within 0.5 %; the
#     axial force at the first state with w >= L / 100 is within 0.5 % of
#     P_cr (the point imperfection's sine component is about 2 e / N, so
#     there 1 - P / P_cr = 2 e / (N w), 1e-3 to 2e-3);
# (2) the post-buckling branch to 10 % axial strain (w = 0.21 L): at every
#     recorded state the axial force (axial_stress x W) equals the exact
#     nonlinear equilibrium of the imperfect rigid chain at the same w
#     (Newton on the potential above, with the stream's packed positions)
#     to 1e-3 of P_cr (above the compliance left out); the force never
#     falls (a stable branch), stays within 6 % of P_cr, and w grows past
#     0.2 L.  The reference's own post-buckling law, P / P_cr = 1 + beta
#     (w / L)^2 at small w, has beta = 1.139 (N = 15) and 1.118 (N = 10)
#     and tends to the elastica's pi^2 / 8 as N grows (checked to 1e-3 by
#     extrapolating N = 61, 121);
# (3) equilibrium at every recorded state: every restoration to |R| / |F|
#     <= 1e-10 (--residual-tol), none unsettled, no dynamics; no element
#     failed;
# (4) the rerun gives the same bytes.
# They fail when C is off: the N = 15 runs of a stream assembled with
# --joint-elements 8 (C 5 % higher) against this reference give Southwell
# +5.0 %, the branch 5.3e-2 off, the force 1.11 P_cr (docs/MODEL-large.md).
# Recording: the loop records states only at events, and an unbroken elastic
# column has none (the default run past the bifurcation goes on to the next
# instability, at 54 % strain for N = 15); `--solver-plain-iter 1` makes every
# restoration of more than one iteration an instability event, i.e. a state
# at every step of --max-increment.  It only classifies: the default's two
# events at N = 15 (at 0.01 % strain) are the same bytes (checked).
. "$TESTS/lib.sh"

cat >col.py <<'EOF'
# col.py DEMCAT MODEL FINE LONG: the reference and the comparison, key value lines
import math, subprocess, sys
import numpy as np
dc, model, fine, longr = sys.argv[1:5]
def rows(p, s):
    out = subprocess.run([dc, "--section", s, p], capture_output=True, text=True, check=True)
    ls = [l.split("\t") for l in out.stdout.splitlines() if l]
    return ls[0], ls[1:]
def header(p, k):
    out = subprocess.run([dc, p], capture_output=True, text=True, check=True).stdout
    for l in out.splitlines():
        if l.startswith(k + " "):
            return l.split()[1]
        if l == "end_header":
            break
    raise SystemExit("col.py: no header key " + k)
W = float(header(model, "box_width"))
_, g = rows(model, "grains")
gx = np.array([float(x[1]) for x in g]); gy = np.array([float(x[2]) for x in g])
N = len(g); r = float(g[0][3]); mid = N // 2; a = 2 * r; Lc = gy[-1] - gy[0] + 2 * r
# C of each joint from the stream: sum over its elements of kn_i s_i^2
bh, b = rows(model, "bonds"); _, s = rows(model, "springs")
ci = {k: i for i, k in enumerate(bh)}
kn = {int(x[0]): float(x[2]) for x in s}
C = {}
for x in b:
    if int(x[ci["b"]]) >= 0:
        j = (int(x[ci["a"]]), int(x[ci["b"]]))
        C[j] = C.get(j, 0) + kn[int(x[0])] * float(x[ci["offset"]]) ** 2
Cs = np.array([C[(i, i + 1)] for i in range(N - 1)])
Cb = float(np.median(Cs))
n_el = int(header(model, "material_joint_elements"))
w0 = float(b[0][ci["width"]]) * n_el; kn0 = kn[int(b[0][0])] * n_el
print("C", Cb, "C_formula", kn0 * w0 ** 2 / 12 * (1 - 1 / n_el ** 2))
def eig(Cj):
    L = np.zeros((N, N)); Q = np.zeros((N, N))
    for i in range(N - 1):
        e = np.zeros(N); e[i] = 1; e[i + 1] = -1; L += Cj[i] * np.outer(e, e)
        e = np.zeros(N); e[i] = 1; e[i + 1] = 1; Q += 0.5 * r * np.outer(e, e)
    B = np.linalg.svd(np.ones((1, N)))[2][1:].T
    # L is definite on sum theta = 0 (Q is not for even N: alternating theta)
    return 1 / float(np.max(np.linalg.eigvals(np.linalg.solve(B.T @ L @ B, B.T @ Q @ B)).real))
pcr_closed = 4 * Cb / a * math.tan(math.pi / (2 * (N - 1))) ** 2
print("pcr_closed", pcr_closed, "pcr_eig_equal", eig(np.full(N - 1, Cb)))
pcr = eig(Cs)  # the stream's joints (the two at the offset disc differ by 1e-5)
print("pcr", pcr, "hencky_pinned_N_links", 4 * Cb / a * math.sin(math.pi / (2 * N)) ** 2)
# the imperfect rigid chain's exact equilibrium at middle deflection w:
# unknowns theta (N), P, mu (lateral closure); gradient of the potential
d0x = np.diff(gx); d0y = np.diff(gy); c0 = np.hypot(d0x, d0y); psi0 = np.arctan2(-d0x, d0y)
def F(z, w):
    th, P, mu = z[:N], z[N], z[N + 1]
    tau = 0.5 * (th[:-1] + th[1:])
    ux = -r * th[0] + np.concatenate([[0], np.cumsum(c0 * (np.sin(psi0) - np.sin(psi0 + tau)))])
    dU = np.zeros(N); dh = np.zeros(N); dg = np.zeros(N)
    M = Cs * (th[1:] - th[:-1]); dU[:-1] -= M; dU[1:] += M
    sh = -c0 * np.sin(psi0 + tau); dh[:-1] += 0.5 * sh; dh[1:] += 0.5 * sh
    cx = -c0 * np.cos(psi0 + tau); dg[:-1] += 0.5 * cx; dg[1:] += 0.5 * cx
    dg[0] -= r; dg[-1] -= r
    return np.concatenate([dU + P * dh + mu * dg, [ux[-1] - r * th[-1], ux[mid] - w]])
def solve(z, w):
    for it in range(60):
        f = F(z, w)
        if np.linalg.norm(f) < 1e-13 * max(1, abs(z[N])):
            return z
        J = np.empty((N + 2, N + 2)); h = 1e-7
        for k in range(N + 2):
            dz = np.zeros(N + 2); dz[k] = h
            J[:, k] = (F(z + dz, w) - F(z - dz, w)) / (2 * h)
        z = z - np.linalg.solve(J, f)
    raise SystemExit("col.py: the reference's Newton did not converge at w = %g" % w)
def states(run):
    eh, ev = rows(run, "events")
    P = {int(x[0]): float(x[eh.index("axial_stress")]) * W for x in ev}
    eps = {int(x[0]): float(x[eh.index("axial_strain")]) for x in ev}
    _, fr = rows(run, "frames"); fe = {int(x[0]): int(x[1]) for x in fr}
    _, dsp = rows(run, "displacements")
    w = {fe[int(x[0])]: float(x[2]) for x in dsp if int(x[1]) == mid}
    return [(eps[k], P[k], w[k]) for k in sorted(k for k in w if k in P)]
fs, ls = states(fine), states(longr)
dev = 0
for st in (fs, ls):
    z = np.zeros(N + 2)
    for eps, P, w in st:
        z = solve(z, w)
        dev = max(dev, abs(P - z[N]) / pcr)
print("branch_dev", dev)
sw = np.array([(w, w / P) for eps, P, w in fs if 0.01 <= w <= 0.1])
slope = np.polyfit(sw[:, 0], sw[:, 1], 1)[0]
print("southwell", 1 / slope, "points", len(sw))
print("knee", next(P for eps, P, w in fs if w >= Lc / 100) / pcr)
rise = min(ls[i + 1][1] - ls[i][1] for i in range(len(ls) - 1))
print("min_rise", rise, "max_force_ratio", max(P for e, P, w in ls) / pcr,
      "last_w_over_L", ls[-1][2] / Lc, "last_force_ratio", ls[-1][1] / pcr)
# the perfect chain's post-buckling coefficient beta, P / P_cr = 1 + beta (w / L)^2
# at w = L / 200 (w at disc n // 2), for this N and for n = 61, 121: with an
# error O(1/n), 2 beta(121) - beta(61) is the continuum limit, the elastica's
def perfect_beta(n, f=0.005):
    global N, mid, c0, psi0, Cs
    N, mid = n, n // 2
    c0, psi0, Cs = np.full(n - 1, 2 * r), np.zeros(n - 1), np.full(n - 1, Cb)
    pc = 4 * Cb / a * math.tan(math.pi / (2 * (n - 1))) ** 2
    z = np.zeros(n + 2); z[n] = pc
    z[:n] = 1e-3 * np.sin(math.pi / (n - 1) * (np.arange(n) - (n - 1) / 2))
    z = solve(z, f * 2 * r * n)
    return (z[n] / pc - 1) / f ** 2
b61, b121 = perfect_beta(61), perfect_beta(121)
print("beta", perfect_beta(len(g)), "beta61", b61, "beta121", b121, "beta_limit", 2 * b121 - b61,
      "elastica", math.pi ** 2 / 8)
EOF
# column N: build the column of N discs in cN/, run it, check (1)-(4)
column() {
    local N=$1 H=$1 d=c$1
    mkdir -p "$d" && cd "$d" || return
    "$PYTHON" -c '
import sys
N = int(sys.argv[1])
for i in range(N):
    print("%.17g %.17g 0.5" % (2.5 + (0.001 if i == N // 2 else 0), 0.5 + i))' "$N" >g.tsv
    "$BIN/pack" --from g.tsv --width 5 --height "$H" | "$BIN/cement" --ratio 0.01 |
        "$BIN/assemble" --loading uniaxial-axial --model flat-joint --joint-elements 4 \
            --platen-friction 1 --Ct 1e6 --Cs 1e6 --Cg 1e6 --mechanism-tol 0 >a.dem
    check "N=$N: $N grains, $((N - 1)) joints of 4 elements and 2 platen bonds, no pins, no rattler" \
        test "$(section_count a.dem bonds)" = $((4 * (N - 1) + 2)) -a "$(section_count a.dem pins)" = 0 \
            -a "$(section_rows skeleton a.dem | awk '$3 != 0' | wc -l)" = 0
    run --until-strain 0.002 --max-increment 1e-5 --stats=f.stats >f.dem 2>f.err
    local rcf=$?
    run --until-strain 0.1 --max-increment 2e-4 --stats=l.stats >l.dem 2>l.err
    local rcl=$?
    check "N=$N: both runs reach their strain (exit $rcf $rcl, stop $(stat_of stop f.stats) $(stat_of stop l.stats))" \
        test "$rcf" = 0 -a "$rcl" = 0 -a "$(stat_of stop f.stats)" = strain -a "$(stat_of stop l.stats)" = strain
    "$PYTHON" ../col.py "$BIN/dem-cat" a.dem f.dem l.dem >col.out
    check "N=$N: the reference and the comparison ran (exit $?)" test -s col.out
    local pcr; pcr=$(val pcr)
    check "N=$N: C from the stream is Kn W^2 / 12 (1 - 1/n^2) ($(val C) vs $(val C_formula))" \
        close_rel "$(val C)" "$(val C_formula)" 1e-12
    check "N=$N: the closed form (4 C / a) tan^2(pi / (2 (N - 1))) is the linearised chain's eigenvalue ($(val pcr_closed) vs $(val pcr_eig_equal))" \
        close_rel "$(val pcr_closed)" "$(val pcr_eig_equal)" 1e-9
    check "N=$N: (1) Southwell's P_cr ($(val southwell), $(val points) states) within 0.5 % of the chain's ($pcr; Hencky's pinned chain of N links: $(val hencky_pinned_N_links))" \
        close_rel "$(val southwell)" "$pcr" 5e-3
    check "N=$N: (1) the deflection grows past L/100 at P = $(val knee) P_cr (within 0.5 %)" \
        close_rel "$(val knee)" 1 5e-3
    check "N=$N: (2) every state on the exact branch of the imperfect chain, to 1e-3 of P_cr ($(val branch_dev))" \
        awk -v d="$(val branch_dev)" 'BEGIN { exit !(d <= 1e-3) }'
    check "N=$N: the reference's perfect chain tends to the elastica, P / P_cr = 1 + (pi^2 / 8) (w / L)^2 (beta $(val beta), 61 discs $(val beta61), 121 $(val beta121), extrapolated $(val beta_limit) vs $(val elastica), 1e-3)" \
        close_rel "$(val beta_limit)" "$(val elastica)" 1e-3
    check "N=$N: (2) a stable branch: the force never falls (smallest rise $(val min_rise))" \
        awk -v d="$(val min_rise)" 'BEGIN { exit !(d >= 0) }'
    check "N=$N: (2) the force stays within 6 % of P_cr ($(val max_force_ratio)) while w grows to $(val last_w_over_L) L (> 0.2)" \
        awk -v m="$(val max_force_ratio)" -v w="$(val last_w_over_L)" 'BEGIN { exit !(m >= 1 && m <= 1.06 && w > 0.2) }'
    local s
    for s in f l; do
        check "N=$N: (3) $s: every restoration to |R| / |F| <= 1e-10 ($(stat_of max_equilibrium_residual $s.stats)), none unsettled, no dynamics" \
            awk -v r="$(stat_of max_equilibrium_residual $s.stats)" -v u="$(stat_of unsettled $s.stats)" \
                -v x="$(stat_of relaxations $s.stats)" 'BEGIN { exit !(r <= 1e-10 && u == 0 && x == 0) }'
        check "N=$N: (3) $s: no element failed" \
            test "$(stat_of tensile $s.stats)$(stat_of shear $s.stats)$(stat_of grain $s.stats)$(stat_of partial_failures $s.stats)" = 0000
        check "N=$N: $s: the reference's boundaries hold: no contact formed, both ends on their platens and never sliding, their lateral force 0 to the compliance left out (friction ratio $(stat_of max_platen_friction_ratio $s.stats) <= 1e-3)" \
            awk -v c="$(stat_of contacts_formed $s.stats)" -v p="$(stat_of platen_contacts $s.stats)" \
                -v l="$(stat_of platen_sliding $s.stats)" -v q="$(stat_of max_platen_friction_ratio $s.stats)" \
                'BEGIN { exit !(c == 0 && p == 2 && l == 0 && q != "" && q <= 1e-3) }'
    done
    # the default classification (N = 15: its first two events are
    # restorations of the bifurcation, at 0.01 % strain; N = 10 has its
    # first at 53 %): the same strains, the same bytes
    if [ "$N" = 15 ]; then
        "$BIN/load-step" --geometry updated --control displacement --max-increment 1e-5 --events 2 \
            a.dem >d.dem 2>/dev/null
        section_rows events d.dem | cut -f2-7 >d.ev
        section_rows events f.dem | awk -F'\t' -v s="$(section_rows events d.dem | cut -f5 | tr '\n' ' ')" \
            'BEGIN { n = split(s, v, " "); for (i = 1; i <= n; i++) want[v[i]] = 1 } ($5 in want)' |
            cut -f2-7 >f.ev
        check "N=$N: --solver-plain-iter 1 only records: the default run's $(wc -l <d.ev) events are the same bytes" \
            sh -c 'test -s d.ev && cmp -s d.ev f.ev'
    fi
    cp l.stats l1.stats
    run --until-strain 0.1 --max-increment 2e-4 --stats=l.stats >l2.dem 2>/dev/null
    check "N=$N: (4) the rerun gives the same bytes" cmp -s l.dem l2.dem
    cd ..
}
val() { awk -v k="$1" '{ for (i = 1; i < NF; i++) if ($i == k) { print $(i + 1); exit } }' col.out; }
run() { "$BIN/load-step" --geometry updated --control displacement --solver-plain-iter 1 \
    --frames-every 1 "$@" a.dem; }
column 15
column 10
