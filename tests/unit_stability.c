/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The initial-stress stiffness (lib/stability.c) against finite
 * differences of the exact kinematics it is the second derivative of, and
 * the assembled K_sigma and its inertia on a small built system.  Each
 * block says how its expected numbers are computed. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "mech.h"
#include "stability.h"
#include "unit.h"
#include "util.h"

static bond_material mat;

static void add_bond(bond_set *b, size_t k, int64_t a, int64_t c, double w, double l, double gap)
{
    b->a[k] = a, b->b[k] = c, b->width[k] = w, b->length[k] = l, b->gap[k] = gap;
}

/* Three grains of unequal radii (A 0.5, C 0.4, B 0.6) bonded in a
 * triangle, on the platens: oblique bonds whose lever arms la != lb. */
static int build_triangle(mech_system *m, grain_set *g, bond_set *b)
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
    char err[512];
    int st = mech_build(m, g, b, &mat, &o, err, sizeof err);
    if (st)
        printf("# mech_build: %s\n", err);
    return st;
}

/* The exact kinematics of a grain bond for the local displacements v (ux,
 * uy, theta of a, then of b), written afresh from the positions: the
 * material points of the contact point Pa = xa + la R(theta_a) n0 and
 * Pb = xb - lb R(theta_b) n0 (the same point at v = 0), their separation
 * Delta = Pb - Pa in the frame of the current branch line n = d/|d|:
 * dn = n.Delta, ds = t.Delta; and the centre stretch |d| - D. */
typedef struct {
    double xa, ya, xb, yb, la, lb, n0x, n0y;
} bond_geom;

static void exact(const bond_geom *q, const double v[6], double *dn, double *ds, double *stretch)
{
    double ax = q->xa + v[0], ay = q->ya + v[1], bx = q->xb + v[3], by = q->yb + v[4];
    double dx = bx - ax, dy = by - ay, L = hypot(dx, dy), nx = dx / L, ny = dy / L;
    double ca = cos(v[2]), sa = sin(v[2]), cb = cos(v[5]), sb = sin(v[5]);
    double pax = ax + q->la * (ca * q->n0x - sa * q->n0y), pay = ay + q->la * (sa * q->n0x + ca * q->n0y);
    double pbx = bx - q->lb * (cb * q->n0x - sb * q->n0y), pby = by - q->lb * (sb * q->n0x + cb * q->n0y);
    double Dx = pbx - pax, Dy = pby - pay;
    *dn = nx * Dx + ny * Dy;
    *ds = -ny * Dx + nx * Dy;
    *stretch = L - hypot(q->xb - q->xa, q->yb - q->ya);
}

/* N dn + S ds (full) or N (|d| - D) + S ds (branch): the work of the
 * forces held fixed, whose Hessian is K_sigma. */
static double work(const bond_geom *q, const double v[6], double N, double S, int full)
{
    double dn, ds, st;
    exact(q, v, &dn, &ds, &st);
    return N * (full ? dn : st) + S * ds;
}

/* 1. Every grain bond of the triangle: K_sigma (full and branch) equals
 * the central second difference of the work, h = 1e-4 (error O(h^2)
 * ~1e-8 of the entries; rounding ~1e-12); tolerance 1e-6 x the largest
 * entry.  The linear parts also check: the first difference of dn and ds
 * equals mech.c's bn, bs (tolerance 1e-7). */
static void ksigma_vs_finite_differences(void)
{
    grain_set g;
    bond_set b;
    mech_system m;
    if (build_triangle(&m, &g, &b) != 0) {
        CHECK(0, "triangle: build");
        return;
    }
    const double N = -1.3, S = 0.7, h = 1e-4;
    for (size_t k = 0; k < 3; k++) {
        int64_t a = m.ba[k], c = m.bb[k];
        bond_geom q = {.xa = m.gx[a], .ya = m.gy[a], .xb = m.gx[c], .yb = m.gy[c]};
        double D = hypot(q.xb - q.xa, q.yb - q.ya);
        q.n0x = (q.xb - q.xa) / D, q.n0y = (q.yb - q.ya) / D;
        q.la = m.gr[a] + 0.5 * (D - m.gr[a] - m.gr[c]); /* mech.c: la = ra + gap/2 */
        q.lb = D - q.la;
        double worst_lin = 0;
        for (int p = 0; p < 6; p++) {
            double vp[6] = {0}, vm[6] = {0}, dnp, dsp, dnm, dsm, st;
            vp[p] = h, vm[p] = -h;
            exact(&q, vp, &dnp, &dsp, &st);
            exact(&q, vm, &dnm, &dsm, &st);
            worst_lin = fmax(worst_lin, fabs((dnp - dnm) / (2 * h) - m.bn[6 * k + p]));
            worst_lin = fmax(worst_lin, fabs((dsp - dsm) / (2 * h) - m.bs[6 * k + p]));
        }
        CHECK(worst_lin < 1e-7, "bond %zu: dn, ds linear parts = mech.c's bn, bs (%.2g)", k,
              worst_lin);
        for (int full = 0; full < 2; full++) {
            double ks[36], big = 0, worst = 0;
            stability_spring_ksigma(&m, k, N, S,
                                    full ? STABILITY_TERMS_FULL : STABILITY_TERMS_BRANCH, ks);
            for (int p = 0; p < 36; p++)
                big = fmax(big, fabs(ks[p]));
            for (int p = 0; p < 6; p++)
                for (int r = 0; r < 6; r++) {
                    double v[4][6] = {{0}};
                    v[0][p] += h, v[0][r] += h;
                    v[1][p] += h, v[1][r] -= h;
                    v[2][p] -= h, v[2][r] += h;
                    v[3][p] -= h, v[3][r] -= h;
                    double fd = (work(&q, v[0], N, S, full) - work(&q, v[1], N, S, full) -
                                 work(&q, v[2], N, S, full) + work(&q, v[3], N, S, full)) /
                                (4 * h * h);
                    worst = fmax(worst, fabs(fd - ks[6 * p + r]));
                }
            CHECK(big > 0 && worst <= 1e-6 * big,
                  "bond %zu (la %.3f, lb %.3f): K_sigma %s = Hessian of the work by finite "
                  "differences (worst %.2g of %.3g)",
                  k, q.la, q.lb, full ? "full" : "branch", worst, big);
        }
        /* transverse: only (N/D) e_t e_t' */
        double kt[36];
        stability_spring_ksigma(&m, k, N, S, STABILITY_TERMS_TRANSVERSE, kt);
        double tx = -q.n0y, ty = q.n0x, et[6] = {-tx, -ty, 0, tx, ty, 0}, w = 0;
        for (int p = 0; p < 6; p++)
            for (int r = 0; r < 6; r++)
                w = fmax(w, fabs(kt[6 * p + r] - N / D * et[p] * et[r]));
        CHECK(w < 1e-14, "bond %zu: transverse K_sigma = (N/D) t t' (%.2g)", k, w);
    }
    /* 2. Platen springs: zero (the stretch is exactly linear) */
    double kw[36], z = 0;
    for (size_t k = 3; k < 8; k++) {
        stability_spring_ksigma(&m, k, N, S, STABILITY_TERMS_FULL, kw);
        for (int p = 0; p < 36; p++)
            z = fmax(z, fabs(kw[p]));
    }
    CHECK(z == 0, "platen springs: K_sigma = 0");

    /* 3. The assembled K_sigma of the unit load's forces: x' K_sigma x equals
     * the sum over the springs of their local forms (tolerance 1e-12
     * relative), and K + mu K_sigma has no negative pivot at mu = 0 and
     * one or more beyond the multiplier. */
    stability_system s;
    char err[512];
    CHECK(stability_init(&s, &m, STABILITY_TERMS_FULL, err, sizeof err) == 0, "stability_init");
    double *u = xcalloc(m.ndof, sizeof *u), resid;
    CHECK(mech_solve(&m, u, &resid, err, sizeof err) == 0, "triangle: solve");
    stability_assemble(&s, &m, u);
    double *x = xcalloc(m.ndof, sizeof *x), form = 0, local = 0;
    for (size_t j = 0; j < m.ndof; j++)
        x[j] = sin(1.0 + 3.7 * (double)j);
    const int64_t *Sp = mech_K_colptr(&m), *Si = mech_K_rows(&m); /* K_sigma: K's pattern */
    const double *Sx = s.ksig;
    for (size_t j = 0; j < m.ndof; j++)
        for (int64_t p = Sp[j]; p < Sp[j + 1]; p++)
            form += Sx[p] * x[Si[p]] * x[j] * (Si[p] == (int64_t)j ? 1 : 2);
    for (size_t k = 0; k < m.nbond; k++) {
        double dn, ds, ks[36];
        mech_spring_disp(&m, k, u, &dn, &ds);
        stability_spring_ksigma(&m, k, m.kn[k] * dn, m.ks[k] * ds, STABILITY_TERMS_FULL, ks);
        const int64_t *d = m.sdof + 6 * k;
        for (int p = 0; p < 6; p++)
            for (int r = 0; r < 6; r++)
                if (d[p] >= 0 && d[r] >= 0)
                    local += x[d[p]] * ks[6 * p + r] * x[d[r]];
    }
    CHECK_REL(form, local, 1e-12, "assembled x'K_sigma x = sum of the springs' forms");
    CHECK(stability_negative_pivots(&s, &m, 0, err, sizeof err) == 0,
          "K itself: no negative pivot");
    double mu;
    CHECK(stability_multiplier(&s, &m, u, 1, 1, &mu, err, sizeof err) == 0 && isfinite(mu) &&
              mu > 0,
          "triangle: a finite multiplier (%g)", mu);
    if (isfinite(mu) && mu > 0) {
        CHECK(stability_negative_pivots(&s, &m, mu * (1 - 1e-6), err, sizeof err) == 0,
              "no negative pivot just below the multiplier");
        CHECK(stability_negative_pivots(&s, &m, mu * (1 + 1e-6), err, sizeof err) >= 1,
              "a negative pivot just above it");
        double mu2;
        CHECK(stability_multiplier(&s, &m, u, 0.5 * mu, 0, &mu2, err, sizeof err) == 0 &&
                  isinf(mu2),
              "ceiling below the multiplier, no search beyond: INFINITY");
        CHECK(stability_multiplier(&s, &m, u, 10 * mu, 0, &mu2, err, sizeof err) == 0,
              "ceiling above it: found by bisection");
        CHECK_REL(mu2, mu, 1e-9, "the same multiplier from either side");
        CHECK(stability_posdef(&s, &m, mu * (1 - 1e-6), err, sizeof err) == 1 &&
                  stability_posdef(&s, &m, mu * (1 + 1e-6), err, sizeof err) == 0,
              "LL': positive definite just below the multiplier, not just above");
    }
    stability_free(&s, &m);

    /* 4. The two tests of positive definiteness (STABILITY_TEST_CHOLESKY, the
     * default, and the inertia count of LDL') give the same multiplier, to
     * 1e-6 relative (the bracket's width), for the three K_sigma of the
     * unit load (full, branch, transverse terms), a scaled load (x 3: mu /
     * 3) and a damaged state (bond 2, B-C, at 1e-3 of its stiffness), each
     * from the ceiling 10 x mu (bisection) and from a warm mode (LL': the
     * mode by LOBPCG with K's factor, one factorization to certify it). */
    for (int state = 0; state < 5; state++) {
        int terms = state < 3 ? state : STABILITY_TERMS_FULL;
        double *v = xcalloc(m.ndof, sizeof *v), got[2][2] = {{0}};
        if (state == 4) {
            m.kn[2] *= 1e-3, m.ks[2] *= 1e-3;
            mech_factor_invalidate(&m);
            CHECK(mech_refactor(&m, err, sizeof err) == 0, "damaged state: refactor");
        }
        CHECK(mech_solve(&m, v, &resid, err, sizeof err) == 0, "state %d: solve", state);
        for (size_t j = 0; state == 3 && j < m.ndof; j++)
            v[j] *= 3;
        for (int test = 0; test < 2; test++) {
            stability_system t;
            CHECK(stability_init(&t, &m, terms, err, sizeof err) == 0, "stability_init");
            t.test = test ? STABILITY_TEST_INERTIA : STABILITY_TEST_CHOLESKY;
            double m0 = 0;
            CHECK(stability_multiplier(&t, &m, v, 1, 1, &m0, err, sizeof err) == 0 &&
                      isfinite(m0),
                  "state %d, test %d: a multiplier (%g)", state, test, m0);
            long f0 = t.factorizations;
            CHECK(stability_multiplier(&t, &m, v, 10 * m0, 0, &got[test][0], err, sizeof err) == 0,
                  "state %d, test %d: warm", state, test);
            if (test == 0) /* the mode by LOBPCG with K's factor, one factorization certifies */
                CHECK(t.factorizations - f0 == 1 && t.fast_certified == 1,
                      "state %d: warm, LL': one factorization (%ld), certified (%ld)", state,
                      t.factorizations - f0, t.fast_certified);
            t.have_mode = 0;
            CHECK(stability_multiplier(&t, &m, v, 10 * m0, 0, &got[test][1], err, sizeof err) == 0,
                  "state %d, test %d: cold", state, test);
            stability_free(&t, &m);
        }
        for (int w = 0; w < 2; w++) {
            char what[96];
            snprintf(what, sizeof what, "state %d (%s): LL' and inertia give the same multiplier",
                     state, w ? "cold" : "warm");
            CHECK_REL(got[0][w], got[1][w], 1e-6, what);
        }
        if (state == 3)
            CHECK_REL(got[0][0], mu / 3, 1e-6, "the load x 3: mu / 3");
        free(v);
    }
    free(u), free(x);
    mech_free(&m);
    grain_set_free(&g);
    bond_set_free(&b);
}

int main(void)
{
    bond_material_defaults(&mat);
    ksigma_vs_finite_differences();
    UNIT_DONE();
}
