/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The bond law (lib/laws/bond.c) against values computed by hand: Eq. 2
 * stiffness, the Fig. 6 envelope along a load ray, failure classes, Eq. 3
 * grain fracture, and the degradation rules of section 4.3.1. */
#include <math.h>

#include "bond.h"
#include "unit.h"

int main(void)
{
    bond_material m;
    bond_material_defaults(&m);
    CHECK(m.E == 200 && m.G == 400 && m.Ct == 10 && m.Cs == 20 && m.Cg == 80,
          "Table 2 defaults");
    CHECK(bond_material_check(&m) == NULL, "defaults are valid");

    /* Eq. 2: Kn = E W / L = 200 * 0.1 / 0.02 = 1000, Ks = 400 * 0.1 / 0.02 = 2000 */
    CHECK_REL(bond_kn(&m, 0.1, 0.02), 1000.0, 1e-12, "Kn = E W / L");
    CHECK_REL(bond_ks(&m, 0.1, 0.02), 2000.0, 1e-12, "Ks = G W / L");
    m.stiffness_scale = 0.6; /* K/K0 of Fig. 13 scales stiffness only */
    CHECK_REL(bond_kn(&m, 0.1, 0.02), 600.0, 1e-12, "Kn x K/K0");
    CHECK_REL(bond_ks(&m, 0.1, 0.02), 1200.0, 1e-12, "Ks x K/K0");
    m.stiffness_scale = 1;
    /* the stiffness length: the bond's length (the gap, default) or the
     * centre distance, finite for touching grains (gap 0, length l_min) */
    CHECK(m.stiffness_length == BOND_LENGTH_GAP, "default stiffness length is the gap");
    CHECK(bond_stiffness_length(&m, 0.005, 0.5) == 0.005, "gap: L = the bond's length");
    m.stiffness_length = BOND_LENGTH_CENTRE;
    CHECK(bond_stiffness_length(&m, 0.005, 0.5) == 0.5, "centre: L = the centre distance");
    CHECK_REL(bond_kn(&m, 0.4, bond_stiffness_length(&m, 0.005, 0.5)), 160.0, 1e-12,
              "centre, touching pair: Kn = E W / d = 200 * 0.4 / 0.5");
    CHECK(bond_material_check(&m) == NULL, "centre is valid");
    m.stiffness_length = 2;
    CHECK(bond_material_check(&m) != NULL, "stiffness length 2 is refused");
    m.stiffness_length = BOND_LENGTH_GAP;

    /* Tension side: lambda (a/Ct + b/Cs) = 1.  a = 2, b = 4: 1/(0.2 + 0.2) = 2.5 */
    CHECK_REL(bond_load_factor(&m, 2, 4, 0), 2.5, 1e-12, "tension-shear ray");
    CHECK(bond_failure_mode(&m, 2, 4, 0) == MODE_TENSILE, "sigma/Ct = tau/Cs is tensile");
    /* a = 1, b = 4: 1/(0.1 + 0.2) = 10/3, shear since 0.1 < 0.2 */
    CHECK_REL(bond_load_factor(&m, 1, 4, 0), 10.0 / 3.0, 1e-12, "shear-dominated ray");
    CHECK(bond_failure_mode(&m, 1, 4, 0) == MODE_SHEAR, "sigma/Ct < tau/Cs is shear");
    CHECK_REL(bond_load_factor(&m, 1, -4, 0), 10.0 / 3.0, 1e-12, "sign of tau is irrelevant");
    /* pure tension: Ct / a */
    CHECK_REL(bond_load_factor(&m, 4, 0, 0), 2.5, 1e-12, "pure tension reaches Ct");
    CHECK(bond_failure_mode(&m, 4, 0, 0) == MODE_TENSILE, "pure tension is tensile");
    /* pure shear: Cs / b */
    CHECK_REL(bond_load_factor(&m, 0, 5, 0), 4.0, 1e-12, "pure shear reaches Cs");
    CHECK(bond_failure_mode(&m, 0, 5, 0) == MODE_SHEAR, "pure shear is shear");
    /* compression, mu = 0: flat cap tau = Cs: 20 / 5 = 4 */
    CHECK_REL(bond_load_factor(&m, -3, 5, 0), 4.0, 1e-12, "compressive cap, mu 0");
    CHECK(bond_failure_mode(&m, -3, 5, 0) == MODE_SHEAR, "compressive failure is shear");
    CHECK(isinf(bond_load_factor(&m, -3, 0, 0)), "pure compression never fails (mu 0)");
    /* mu = 0.5: lambda 5 = 20 + 0.5 lambda 3 -> lambda = 20 / 3.5 */
    m.friction_slope = 0.5;
    CHECK_REL(bond_load_factor(&m, -3, 5, 0), 20.0 / 3.5, 1e-12, "compressive branch, mu 0.5");
    CHECK(isinf(bond_load_factor(&m, -3, 1, 0)), "ray below the rising branch never fails");
    m.friction_slope = 0;
    /* walls: normal spring only, tension Ct / a */
    CHECK_REL(bond_load_factor(&m, 2, 7, 1), 5.0, 1e-12, "wall bond fails in tension at Ct");
    CHECK(isinf(bond_load_factor(&m, -2, 7, 1)), "wall bond in compression never fails");
    CHECK(bond_failure_mode(&m, 2, 7, 1) == MODE_TENSILE, "wall failure is tensile");

    /* Eq. 3: lambda fmax / (pi r) = Cg: 80 pi 0.25 / 2 = 10 pi */
    CHECK_REL(grain_load_factor(&m, 0.25, 2), 10 * 3.14159265358979323846, 1e-12,
              "grain fracture (Eq. 3)");
    CHECK(isinf(grain_load_factor(&m, 0.25, 0)), "no compression, no grain fracture");

    /* degradation, section 4.3.1 */
    double kn, ks;
    bond_stiffness(&m, BOND_INTACT, 0, 1000, 2000, &kn, &ks);
    CHECK(kn == 1000 && ks == 2000, "intact keeps its stiffness");
    bond_stiffness(&m, BOND_TENSILE, 0, 1000, 2000, &kn, &ks);
    CHECK_REL(kn, 1.0, 1e-12, "tensile: Kn to 0.001");
    CHECK_REL(ks, 2.0, 1e-12, "tensile: Ks to 0.001");
    bond_stiffness(&m, BOND_BROKEN, 0, 1000, 2000, &kn, &ks);
    CHECK_REL(kn, 1.0, 1e-12, "grain-broken as tensile (Kn)");
    CHECK_REL(ks, 2.0, 1e-12, "grain-broken as tensile (Ks)");
    bond_stiffness(&m, BOND_SHEAR, 0, 1000, 2000, &kn, &ks);
    CHECK_REL(kn, 1000.0, 1e-12, "shear, compression side: Kn kept");
    CHECK_REL(ks, 600.0, 1e-12, "shear: Ks reduced by 70%");
    bond_stiffness(&m, BOND_SHEAR, 1, 1000, 2000, &kn, &ks);
    CHECK_REL(kn, 1.0, 1e-12, "shear, tension side: Kn at residual");
    m.shear_reduction = 0.5;
    bond_stiffness(&m, BOND_SHEAR, 1, 1000, 2000, &kn, &ks);
    CHECK_REL(ks, 1000.0, 1e-12, "shear reduction 50%");

    /* invalid parameters are named */
    bond_material bad = m;
    bad.residual = 0;
    CHECK(bond_material_check(&bad) != NULL, "residual 0 rejected (K would be singular)");
    bad = m;
    bad.Ct = -1;
    CHECK(bond_material_check(&bad) != NULL, "negative strength rejected");
    UNIT_DONE();
}
