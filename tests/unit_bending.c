/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Bond rotational resistance (assemble --bending F; lib/laws/bond.c, lib/mech.c,
 * the search of lib/engine/events.c; docs/MODEL-bending.md "Bond rotational
 * resistance") against hand cases:
 * - the law: Kr0 = F Kn0 W^2 / 12, residual after a failure, the
 *   parallel-bond tensile load factor Ct / (f_n / W + 6 |M| / W^2);
 * - three grains bonded in a triangle on the platens (the triangle of
 *   unit_stability.c): K with bending minus K without is sum Kr br br'
 *   exactly, so an imposed relative rotation dtheta of a bond's grains gives
 *   the moments -+ Kr dtheta on them (to 1e-10); the solved state is in
 *   equilibrium with the moments; the first event's load factor is the
 *   smaller of the envelope and the bending criterion computed by hand from
 *   the unit solution, and a bond that reaches the bending criterion first
 *   fails in tension; its Kr then drops to residual Kr0. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bond.h"
#include "events.h"
#include "mech.h"
#include "unit.h"
#include "util.h"

static bond_material mat;

static void law(void)
{
    bond_material m;
    bond_material_defaults(&m);
    CHECK(m.bending == 0 && bond_bending_kr0(&m, 5, 0.3) == 0, "default: no bending spring");
    m.bending = 2;
    CHECK(bond_material_check(&m) == NULL, "bending 2 is valid");
    CHECK_REL(bond_bending_kr0(&m, 5, 0.3), 2 * 5 * 0.09 / 12, 1e-15, "Kr0 = F Kn0 W^2 / 12");
    CHECK(bond_bending_stiffness(&m, BOND_INTACT, 3) == 3, "intact: Kr0");
    CHECK_REL(bond_bending_stiffness(&m, BOND_TENSILE, 3), 3e-3, 1e-15, "tensile: residual Kr0");
    CHECK_REL(bond_bending_stiffness(&m, BOND_SHEAR, 3), 3e-3, 1e-15, "shear: residual Kr0");
    /* pure bending of a bond of width W: sigma_b1 = 6 M1 / W^2, failure at
     * the analytic moment lambda M1 = Ct W^2 / 6 */
    double W = 0.3, M1 = 0.01;
    double lam = bond_bending_load_factor(&m, 6 * M1 / (W * W), 0);
    CHECK_REL(lam * M1, m.Ct * W * W / 6, 1e-14, "pure bending fails at M = Ct W^2 / 6");
    CHECK(bond_bending_load_factor(&m, -1, 0) == INFINITY, "no tensile stress: never");
    m.bending = -1;
    CHECK(bond_material_check(&m) != NULL, "bending -1 is rejected");
    m.bending = NAN;
    CHECK(bond_material_check(&m) != NULL, "bending NaN is rejected");
}

static void add_bond(bond_set *b, size_t k, int64_t a, int64_t c, double w, double l, double gap)
{
    b->a[k] = a, b->b[k] = c, b->width[k] = w, b->length[k] = l, b->gap[k] = gap;
}

static int build_triangle(mech_system *m, grain_set *g, bond_set *b, double bending)
{
    grain_set_alloc(g, 3);
    g->box_width = 2.0, g->box_height = 2.25;
    g->x[0] = 0.6, g->y[0] = 0.55, g->r[0] = 0.5;  /* A */
    g->x[1] = 1.05, g->y[1] = 1.6, g->r[1] = 0.6;  /* B */
    g->x[2] = 1.55, g->y[2] = 0.45, g->r[2] = 0.4; /* C */
    bond_set_alloc(b, 8);
    add_bond(b, 0, 0, 1, 0.4, 0.042, 0.042);
    add_bond(b, 1, 0, 2, 0.3, 0.055, 0.055);
    add_bond(b, 2, 1, 2, 0.35, 0.254, 0.254);
    add_bond(b, 3, 0, WALL_BOTTOM, 0.3, 0.05, 0.05);
    add_bond(b, 4, 0, WALL_LEFT, 0.3, 0.1, 0.1);
    add_bond(b, 5, 2, WALL_BOTTOM, 0.3, 0.05, 0.05);
    add_bond(b, 6, 2, WALL_RIGHT, 0.3, 0.05, 0.05);
    add_bond(b, 7, 1, WALL_TOP, 0.3, 0.05, 0.05);
    mech_options o = {.loading = LOADING_BIAXIAL, .ratio = 4, .ordering = ORDERING_AMD};
    bond_material mm = mat;
    mm.bending = bending;
    char err[512];
    int st = mech_build(m, g, b, &mm, &o, err, sizeof err);
    if (st)
        printf("# mech_build: %s\n", err);
    return st;
}

/* y = K x from the maintained values of K (upper triangle). */
static void kmul(mech_system *m, const double *x, double *y)
{
    const int64_t *Kp = mech_K_colptr(m), *Ki = mech_K_rows(m);
    const double *Kx = mech_K_values(m);
    memset(y, 0, m->ndof * sizeof *y);
    for (size_t j = 0; j < m->ndof; j++)
        for (int64_t p = Kp[j]; p < Kp[j + 1]; p++) {
            size_t i = (size_t)Ki[p];
            y[i] += Kx[p] * x[j];
            if (i != j)
                y[j] += Kx[p] * x[i];
        }
}

/* The first event of system m1 (u its unit solution) by hand: min over
 * bonds of the envelope and the bending criterion, and over grains of
 * Eq. 3, against events_run's; returns 1 if the bending criterion
 * governed. */
static int first_event(mech_system *mp, grain_set *gp, double *u, int want_bending)
{
    double best = INFINITY;
    size_t bk = 0;
    int bmode = 0, bent = 0;
    double fmax[3] = {0, 0, 0};
    for (size_t k = 0; k < mp->nbond; k++) {
        if (!mp->active[k])
            continue;
        double dn, ds;
        mech_spring_disp(mp, k, u, &dn, &ds);
        double fn = mp->kn[k] * dn, fs = mp->ks[k] * ds, W = mp->width[k];
        if (fn < 0)
            for (int e = 0; e < 2; e++) {
                int64_t gg = e ? mp->bb[k] : mp->ba[k];
                if (gg >= 0 && -fn > fmax[gg])
                    fmax[gg] = -fn;
            }
        double env = bond_load_factor(&mp->mat, fn / W, fabs(fs) / W, mp->wall[k]);
        double M = mp->kr[k] * mech_spring_rot(mp, k, u);
        double bend = bond_bending_load_factor(&mp->mat, fn / W + 6 * fabs(M) / (W * W), 0);
        double lam = fmin(env, bend);
        if (lam < best)
            best = lam, bk = k,
            bent = bend <= env,
            bmode = bend <= env ? MODE_TENSILE
                                : bond_failure_mode(&mp->mat, fn / W, fabs(fs) / W, mp->wall[k]);
    }
    for (size_t gg = 0; gg < 3; gg++)
        CHECK(grain_load_factor(&mp->mat, gp->r[gg], fmax[gg]) > best,
              "triangle: a bond fails before any grain");
    event_options o;
    event_options_defaults(&o);
    o.max_events = 2; /* the loop degrades only before another event */
    o.check = 1;
    dem_stream out;
    dem_stream_init(&out);
    event_stats st;
    char msg[512] = "";
    int s = events_run(mp, &o, &out, &st, msg, sizeof msg);
    if (msg[0])
        printf("# events_run: %s\n", msg);
    CHECK(s == 0, "bending: two events");
    dem_section *ev = dem_find(&out, "events");
    CHECK(ev && ev->nrow == 2, "bending: events section");
    if (ev && ev->nrow == 2) {
        CHECK_REL(DEM_F(ev, 0, 1), best, 1e-10, "first event: the hand load factor");
        CHECK(DEM_I(ev, 0, 7) == (long long)bk && DEM_I(ev, 0, 8) == bmode,
              "first event: the hand element and mode");
        CHECK_REL(mp->kr[bk], mp->mat.residual * mp->kr0[bk], 1e-15,
                  "the failed bond's Kr is at residual");
    }
    if (want_bending)
        CHECK(bent && bmode == MODE_TENSILE, "F %g: the bending criterion governs, a tensile failure",
              mp->mat.bending);
    dem_stream_free(&out);
    return bent;
}

static void triangle_moments(void)
{
    mech_system m0, m1;
    grain_set g0, g1;
    bond_set b0, b1;
    if (build_triangle(&m0, &g0, &b0, 0) || build_triangle(&m1, &g1, &b1, 1)) {
        CHECK(0, "triangle: builds");
        return;
    }
    CHECK(m0.ndof == m1.ndof, "triangle: the same dofs with and without bending");
    CHECK(m0.kr0[0] == 0 && m0.kr[0] == 0, "bending 0: no Kr");
    for (size_t k = 0; k < 3; k++)
        CHECK_REL(m1.kr0[k], m1.kn0[k] * b1.width[k] * b1.width[k] / 12, 1e-15,
                  "grain bond: Kr0 = Kn0 W^2 / 12");
    CHECK(m1.kr0[3] == 0 && m1.kr0[7] == 0, "wall bonds: no Kr");
    size_t n = m1.ndof;
    double *u = calloc(n, sizeof *u), *y0 = calloc(n, sizeof *y0), *y1 = calloc(n, sizeof *y1);
    /* an imposed relative rotation of bond 0 (A-B): theta_B = dtheta, all else 0 */
    double dth = 1e-3;
    int64_t ra = m1.gdof[0] + 2, rb = m1.gdof[1] + 2, rc = m1.gdof[2] + 2;
    u[rb] = dth;
    CHECK_REL(mech_spring_rot(&m1, 0, u), dth, 1e-15, "bond A-B: dtheta = theta_B - theta_A");
    kmul(&m0, u, y0);
    kmul(&m1, u, y1);
    /* the bending springs' generalised forces: grain A gets -M_AB, grain C
     * -M_BC, grain B +M_AB + M_BC, with M = Kr dtheta */
    double Mab = m1.kr[0] * dth, Mbc = m1.kr[2] * dth;
    CHECK_REL(-(y1[ra] - y0[ra]), Mab, 1e-10, "moment on A = Kr_AB dtheta");
    CHECK_REL(-(y1[rc] - y0[rc]), Mbc, 1e-10, "moment on C = Kr_BC dtheta");
    CHECK_REL(y1[rb] - y0[rb], Mab + Mbc, 1e-10, "moment on B = (Kr_AB + Kr_BC) dtheta");
    double worst = 0;
    for (size_t j = 0; j < n; j++)
        if ((int64_t)j != ra && (int64_t)j != rb && (int64_t)j != rc)
            worst = fmax(worst, fabs(y1[j] - y0[j]));
    CHECK(worst == 0, "bending acts on the rotations only");

    /* the solved state: equilibrium with the moments */
    double resid;
    char err[512];
    CHECK(mech_solve(&m1, u, &resid, err, sizeof err) == 0 && resid < 1e-12, "bending: solve");
    CHECK(mech_equilibrium(&m1, u) < 1e-12, "bending: equilibrium of forces and moments");
    CHECK(mech_residual(&m1, u) < 1e-12, "bending: residual spring by spring");

    first_event(&m1, &g1, u, 0);
    free(u), free(y0), free(y1);
    mech_free(&m0), mech_free(&m1);
    grain_set_free(&g0), grain_set_free(&g1);
    bond_set_free(&b0), bond_set_free(&b1);
}

/* A bond that fails by bending: with a large F the rotational springs
 * carry the moments of the lever arms; the analytic moment is reached
 * first somewhere, and that bond fails in tension. */
#define BENDING_BIG 1e4
static void bending_failure(void)
{
    mech_system m;
    grain_set g;
    bond_set b;
    if (build_triangle(&m, &g, &b, BENDING_BIG)) {
        CHECK(0, "triangle: builds");
        return;
    }
    double *u = calloc(m.ndof, sizeof *u), resid;
    char err[512];
    CHECK(mech_solve(&m, u, &resid, err, sizeof err) == 0 && resid < 1e-12, "F big: solve");
    CHECK(mech_equilibrium(&m, u) < 1e-12, "F big: equilibrium");
    first_event(&m, &g, u, 1);
    free(u);
    mech_free(&m);
    grain_set_free(&g);
    bond_set_free(&b);
}

int main(void)
{
    bond_material_defaults(&mat);
    law();
    triangle_moments();
    bending_failure();
    UNIT_DONE();
}
