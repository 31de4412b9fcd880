/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The options beyond the paper's rules (lib/laws/bond.c, docs/MODEL-frictional.md)
 * against hand-computed values: --contact (a broken bond is a frictionless
 * compression-only contact), --shear-softening N (a shear-failed bond is
 * checked again and broken at its N-th shear failure), and the status
 * iteration of lib/engine/events.c on a two-grain column whose broken bonds close
 * under the load. */
#include <math.h>
#include <string.h>

#include "bond.h"
#include "events.h"
#include "mech.h"
#include "unit.h"

static void law(void)
{
    bond_material m;
    bond_material_defaults(&m);
    double kn, ks;
    CHECK(m.contact == 0 && m.contact_stiffness == 1 && m.shear_softening == 0,
          "defaults: no contact, contact stiffness 1, no shear softening");
    /* the paper's rules: a broken bond is at residual on both sides */
    bond_stiffness_n(&m, BOND_TENSILE, 0, 0, 1000, 2000, &kn, &ks);
    CHECK(kn == 1 && ks == 2, "paper: tensile-failed bond in compression at 1e-3 (%g, %g)", kn,
          ks);
    CHECK(!bond_side_dependent(&m, BOND_TENSILE) && !bond_side_dependent(&m, BOND_BROKEN),
          "paper: broken bonds do not depend on the side");
    CHECK(bond_side_dependent(&m, BOND_SHEAR), "paper: shear-failed bonds depend on the side");
    CHECK(!bond_side_dependent(&m, BOND_INTACT), "intact bonds do not depend on the side");
    CHECK(bond_checked(&m, BOND_INTACT) && !bond_checked(&m, BOND_SHEAR),
          "paper: a shear-failed bond is not checked again");
    CHECK(bond_bears_compression(&m, BOND_SHEAR) && !bond_bears_compression(&m, BOND_TENSILE) &&
              !bond_bears_compression(&m, BOND_BROKEN),
          "paper: only intact and shear-failed bonds bear compression");
    /* bond_stiffness is bond_stiffness_n with one shear failure, bit for bit */
    double kn1, ks1;
    bond_stiffness(&m, BOND_SHEAR, 0, 1000, 2000, &kn, &ks);
    bond_stiffness_n(&m, BOND_SHEAR, 0, 1, 1000, 2000, &kn1, &ks1);
    CHECK(kn == kn1 && ks == ks1 && kn == 1000, "shear-failed, compression: Kn0, Ks x 0.3 (%g)",
          ks);
    CHECK_REL(ks, 600.0, 1e-15, "shear-failed Ks = (1 - 0.7) 2000");

    /* --contact, contact stiffness 1: Kn0 in compression, residual in tension */
    m.contact = 1;
    CHECK(bond_material_check(&m) == NULL, "contact is valid");
    int st[3] = {BOND_TENSILE, BOND_BROKEN, BOND_SHEAR_BROKEN};
    for (int i = 0; i < 3; i++) {
        bond_stiffness_n(&m, st[i], 0, 3, 1000, 2000, &kn, &ks);
        CHECK(kn == 1000 && ks == 2, "contact, state %d closing: Kn0 = 1000, Ks residual 2 (%g, %g)",
              st[i], kn, ks);
        bond_stiffness_n(&m, st[i], 1, 3, 1000, 2000, &kn, &ks);
        CHECK(kn == 1 && ks == 2, "contact, state %d opening: residual 1, 2 (%g, %g)", st[i], kn,
              ks);
        CHECK(bond_side_dependent(&m, st[i]) && bond_bears_compression(&m, st[i]),
              "contact: state %d depends on the side and bears compression", st[i]);
        CHECK(!bond_checked(&m, st[i]), "contact: state %d is not checked for failure", st[i]);
    }
    /* wall bond (Ks0 = 0) */
    bond_stiffness_n(&m, BOND_TENSILE, 0, 0, 500, 0, &kn, &ks);
    CHECK(kn == 500 && ks == 0, "contact: broken platen bond closing: Kn0, no shear (%g, %g)", kn,
          ks);
    m.contact_stiffness = 0.25;
    bond_stiffness_n(&m, BOND_BROKEN, 0, 0, 1000, 2000, &kn, &ks);
    CHECK_REL(kn, 250.0, 1e-15, "contact stiffness 0.25: Kn = 0.25 Kn0");
    /* contact does not change intact or shear-failed bonds */
    bond_stiffness_n(&m, BOND_SHEAR, 1, 1, 1000, 2000, &kn, &ks);
    CHECK(kn == 1 && fabs(ks - 600) < 1e-12, "contact: shear-failed bond opening as the "
          "paper's (%g, %g)", kn, ks);
    m.contact = 2;
    CHECK(bond_material_check(&m) != NULL, "contact 2 is rejected");
    m.contact = 1;
    m.contact_stiffness = 0;
    CHECK(bond_material_check(&m) != NULL, "contact stiffness 0 is rejected");
    m.contact_stiffness = 1;

    /* --shear-softening 3: Ks0 0.3^n, checked again, broken at the 3rd */
    m.contact = 0;
    m.shear_softening = 3;
    CHECK(bond_checked(&m, BOND_SHEAR) && !bond_checked(&m, BOND_SHEAR_BROKEN),
          "softening: shear-failed checked again, shear-broken not");
    bond_stiffness_n(&m, BOND_SHEAR, 0, 2, 1000, 2000, &kn, &ks);
    CHECK_REL(ks, 2000 * 0.3 * 0.3, 1e-15, "softening: Ks after 2 shear failures = 180");
    CHECK(kn == 1000, "softening: Kn0 in compression");
    int n = 0, s = BOND_INTACT;
    s = bond_after_failure(&m, s, MODE_SHEAR, &n);
    CHECK(s == BOND_SHEAR && n == 1, "softening: 1st shear failure -> shear-failed, n 1");
    s = bond_after_failure(&m, s, MODE_SHEAR, &n);
    CHECK(s == BOND_SHEAR && n == 2, "softening: 2nd -> shear-failed, n 2");
    s = bond_after_failure(&m, s, MODE_SHEAR, &n);
    CHECK(s == BOND_SHEAR_BROKEN && n == 3, "softening: 3rd -> broken, n 3");
    bond_stiffness_n(&m, s, 0, n, 1000, 2000, &kn, &ks);
    CHECK(kn == 1 && ks == 2, "softening: broken at residual without contact (%g, %g)", kn, ks);
    n = 1;
    CHECK(bond_after_failure(&m, BOND_SHEAR, MODE_TENSILE, &n) == BOND_TENSILE,
          "softening: tensile failure of a shear-failed bond breaks it");
    m.shear_softening = 1;
    n = 0;
    CHECK(bond_after_failure(&m, BOND_INTACT, MODE_SHEAR, &n) == BOND_SHEAR_BROKEN,
          "softening 1: the first shear failure breaks the bond");
    m.shear_softening = 0;
    n = 0;
    s = bond_after_failure(&m, BOND_INTACT, MODE_SHEAR, &n);
    CHECK(s == BOND_SHEAR && n == 1, "paper: shear failure -> shear-failed (never broken)");
    CHECK(bond_after_failure(&m, BOND_INTACT, MODE_TENSILE, &n) == BOND_TENSILE,
          "paper: tensile failure -> tensile-failed");
    m.shear_softening = -1;
    CHECK(bond_material_check(&m) != NULL, "shear softening -1 is rejected");
}

/* Two grains in a column (uniaxial-axial): bottom wall - A - B - top wall,
 * springs in series k1, k2, k3, all in compression (f_n = -1) under the unit
 * load.  Break the middle bond (and then the top platen bond) in tension by
 * hand: with the paper's rules it compresses at residual stiffness, so
 *   u_top = -(1/k1 + 1/(1e-3 k2) + 1/k3);
 * with --contact the status iteration finds it closing and gives it Kn0
 * back: u_top = -(1/k1 + 1/k2 + 1/k3), with one re-solve.  The first event
 * is the fracture of grain A (Eq. 3: lambda = Cg pi r_A, force 1), whose
 * frame holds lambda u_top. */
static double column_top(int contact, int broken_top, event_stats *st, double *lambda)
{
    grain_set g;
    grain_set_alloc(&g, 2);
    g.box_width = 2, g.box_height = 4.1;
    g.x[0] = 1, g.y[0] = 0.95, g.r[0] = 0.9;
    g.x[1] = 1, g.y[1] = 3.0, g.r[1] = 1.0;
    bond_set b;
    bond_set_alloc(&b, 3);
    double w[3] = {0.2, 0.3, 0.4}, l[3] = {0.05, 0.15, 0.1};
    int64_t ba[3] = {0, 0, 1}, bb[3] = {WALL_BOTTOM, 1, WALL_TOP};
    for (int k = 0; k < 3; k++)
        b.a[k] = ba[k], b.b[k] = bb[k], b.width[k] = w[k], b.length[k] = l[k], b.gap[k] = l[k];
    bond_material mat;
    bond_material_defaults(&mat);
    mat.contact = contact;
    mech_options o = {.loading = LOADING_UNIAXIAL_AXIAL, .ratio = 4, .ordering = ORDERING_AMD};
    mech_system m;
    char err[512];
    double top = NAN;
    *lambda = NAN;
    if (mech_build(&m, &g, &b, &mat, &o, err, sizeof err) != 0) {
        printf("# mech_build: %s\n", err);
        goto out;
    }
    for (int k = 1; k <= (broken_top ? 2 : 1); k++) {
        double kn, ks;
        m.state[k] = BOND_TENSILE;
        m.tension_side[k] = 1;
        bond_stiffness_n(&m.mat, BOND_TENSILE, 1, 0, m.kn0[k], m.ks0[k], &kn, &ks);
        if (mech_set_spring(&m, k, kn, ks, 1, err, sizeof err) != 0)
            printf("# mech_set_spring: %s\n", err);
    }
    event_options eo;
    event_options_defaults(&eo);
    eo.max_events = 1;
    eo.check = 1;
    dem_stream out;
    dem_stream_init(&out);
    char msg[512] = "";
    int rc = events_run(&m, &eo, &out, st, msg, sizeof msg);
    if (rc)
        printf("# events_run: %s\n", msg);
    dem_section *fr = dem_find(&out, "frames"), *ev = dem_find(&out, "events");
    if (!rc && fr && fr->nrow == 2 && ev && ev->nrow == 1) {
        top = DEM_F(fr, 1, 5) / DEM_F(fr, 1, 2); /* u_top / lambda: the unit solution */
        *lambda = DEM_F(ev, 0, 1);
    }
    if (contact)
        CHECK(m.tension_side[1] == 0, "column: the broken middle bond is on the closing side");
    dem_stream_free(&out);
    mech_free(&m);
out:
    bond_set_free(&b);
    grain_set_free(&g);
    return top;
}

static void column(void)
{
    double k1 = 200 * 0.2 / 0.05, k2 = 200 * 0.3 / 0.15, k3 = 200 * 0.4 / 0.1, lam;
    event_stats st;
    double paper = column_top(0, 0, &st, &lam);
    CHECK_REL(paper, -(1 / k1 + 1 / (1e-3 * k2) + 1 / k3), 1e-9,
              "column, paper: broken bond compresses at residual stiffness");
    CHECK(st.status_iterations == 0, "column, paper: no status change (%ld)",
          st.status_iterations);
    CHECK_REL(lam, 80 * 3.14159265358979323846 * 0.9, 1e-12, "column, paper: Eq. 3 of grain A");
    double contact = column_top(1, 0, &st, &lam);
    CHECK_REL(contact, -(1 / k1 + 1 / k2 + 1 / k3), 1e-9,
              "column, contact: the broken bond closes with Kn0");
    CHECK(st.status_iterations == 1, "column, contact: one re-solve (%ld)", st.status_iterations);
    CHECK(st.max_imbalance < 1e-12, "column, contact: equilibrium (%g)", st.max_imbalance);
    CHECK_REL(lam, 80 * 3.14159265358979323846 * 0.9, 1e-12,
              "column, contact: Eq. 3 of grain A, its force still 1");
    /* a broken platen bond becomes a contact as well */
    double paper2 = column_top(0, 1, &st, &lam);
    CHECK_REL(paper2, -(1 / k1 + 1 / (1e-3 * k2) + 1 / (1e-3 * k3)), 1e-9,
              "column, paper: broken platen bond at residual");
    double contact2 = column_top(1, 1, &st, &lam);
    CHECK_REL(contact2, -(1 / k1 + 1 / k2 + 1 / k3), 1e-9,
              "column, contact: broken platen bond closes with Kn0");
}

int main(void)
{
    law();
    column();
    UNIT_DONE();
}
