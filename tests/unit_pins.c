/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The rigid-mode test of the pin detection (lib/mech_factor.c,
 * mech_pivot_is_rigid) on fixtures/cement_small.dem (39 grains): a pivot of
 * the LDL' factor is a rigid mode when z = P' L^-T e_j, its mode, has
 * z'Kz at rounding level against z'|K|z, evaluated from K itself.
 * (1) Uniaxial-axial loading leaves the sideways translation free: with the
 * pins taken out of K, the smallest pivot (relative to K_jj) is that mode
 * and the test says rigid.  (2) Biaxial loading holds the specimen: its
 * smallest pivot, the softest real mode, is not rigid, and neither is any
 * pivot of the pinned uniaxial system; a grain whose bonds but one are made
 * 1e-9 as stiff turns against them with a pivot of about 1e-9 K_jj, a
 * suspect of the detection, and the test says not rigid.  (3) The pins found by AMD and by
 * METIS orderings are as many (the detection does not depend on where
 * rounding puts the pivot). */
#include <math.h>
#include <stdio.h>
#include <stdint.h>
#include <stdlib.h>

#include "factor.h"
#include "mech.h"
#include "model.h"
#include "stream.h"
#include "unit.h"
#include "util.h"

static grain_set g;
static bond_set b;
static bond_material mat;

static int build(mech_system *m, int loading, int ordering)
{
    mech_options o = {.loading = loading, .ratio = 4, .ordering = ordering};
    char err[512];
    int st = mech_build(m, &g, &b, &mat, &o, err, sizeof err);
    if (st)
        printf("# mech_build: %s\n", err);
    return st;
}

static double kjj(const mech_system *m, int64_t dof)
{
    const int64_t *Kp = mech_K_colptr(m), *Ki = mech_K_rows(m);
    const double *Kx = mech_K_values(m);
    for (int64_t p = Kp[dof]; p < Kp[dof + 1]; p++)
        if (Ki[p] == dof)
            return Kx[p];
    return 0;
}

/* The pivot with the smallest D_j / K_jj; its ratio in *ratio. */
static size_t smallest_pivot(const mech_system *m, double *ratio)
{
    const int64_t *Perm = mech_factor_perm(m->factor);
    size_t best = 0;
    double br = INFINITY;
    for (size_t j = 0; j < m->ndof; j++) {
        double r = mech_factor_pivot(m->factor, j) / kjj(m, Perm[j]);
        if (r < br)
            br = r, best = j;
    }
    *ratio = br;
    return best;
}

int main(void)
{
    const char *fx = getenv("FIXTURES");
    char path[4096], err[512];
    snprintf(path, sizeof path, "%s/cement_small.dem", fx ? fx : "fixtures");
    dem_stream s;
    dem_stream_init(&s);
    if (dem_read_path(&s, path, err, sizeof err) || grains_from_stream(&s, &g, 1, err, sizeof err) ||
        bonds_from_stream(&s, &g, &b, err, sizeof err)) {
        printf("# %s\n", err);
        CHECK(0, "read %s", path);
        UNIT_DONE();
    }
    bond_material_defaults(&mat);

    /* (1) uniaxial: the free sideways translation */
    mech_system m;
    CHECK(build(&m, LOADING_UNIAXIAL_AXIAL, ORDERING_AMD) == 0, "uniaxial: build");
    CHECK(m.npin >= 1, "uniaxial: the sideways translation is pinned (%zu pins)", m.npin);
    size_t nrigid = 0;
    for (size_t j = 0; j < m.ndof; j++)
        nrigid += (size_t)mech_pivot_is_rigid(&m, j);
    CHECK(nrigid == 0, "pinned uniaxial system: no pivot is rigid (%zu of %zu)", nrigid, m.ndof);
    size_t npin = m.npin;
    m.npin = 0; /* K and its factor without the pins */
    int st = mech_refactor(&m, err, sizeof err);
    size_t order;
    if ((size_t)mech_factor_minor(&m, &order) < m.ndof) {
        /* an exactly zero pivot stops LDL': then that pivot is the mode */
        printf("# unpinned factor stopped at an exactly zero pivot (%s)\n", err);
        CHECK(st != 0, "unpinned: a zero pivot is reported");
    } else {
        double ratio;
        size_t j = smallest_pivot(&m, &ratio);
        printf("# unpinned uniaxial: smallest pivot D/K_jj = %.3g\n", ratio);
        CHECK(ratio < MECH_PIVOT_SUSPECT, "unpinned: a tiny pivot (%.3g)", ratio);
        CHECK(mech_pivot_is_rigid(&m, j), "unpinned: the tiny pivot is a rigid mode");
    }
    m.npin = npin;
    mech_free(&m);

    /* (2) biaxial: held on all sides, the softest mode is real */
    CHECK(build(&m, LOADING_BIAXIAL, ORDERING_AMD) == 0, "biaxial: build");
    double ratio;
    size_t j = smallest_pivot(&m, &ratio);
    printf("# biaxial: smallest pivot D/K_jj = %.3g, %zu pins\n", ratio, m.npin);
    CHECK(!mech_pivot_is_rigid(&m, j), "biaxial: the softest mode (%.3g) is not rigid", ratio);
    size_t pins_amd = m.npin;
    /* a soft real mode: the bonds of one grain (3 or more to other grains)
     * but its stiffest grain-grain bond made 1e-9 as stiff (platen bonds
     * are frictionless, normal springs only); the grain turns about that bond's contact against the soft
     * ones, a pivot of about 1e-9 K_jj: a suspect, and not rigid */
    size_t gi = SIZE_MAX, nb = 0;
    for (size_t gg = 0; gg < g.n && gi == SIZE_MAX; gg++) {
        size_t c = 0;
        for (size_t k = 0; k < m.nbond; k++)
            c += m.active[k] && b.b[k] >= 0 && (b.a[k] == (int64_t)gg || b.b[k] == (int64_t)gg);
        if (c >= 3)
            gi = gg, nb = c;
    }
    CHECK(gi != SIZE_MAX, "a grain with 3 or more bonds to grains (%zu)", nb);
    size_t keep = SIZE_MAX;
    for (size_t k = 0; k < m.nbond; k++)
        if (m.active[k] && b.b[k] >= 0 && (b.a[k] == (int64_t)gi || b.b[k] == (int64_t)gi) &&
            (keep == SIZE_MAX || m.kn0[k] > m.kn0[keep]))
            keep = k;
    for (size_t k = 0; k < m.nbond; k++)
        if (k != keep && m.active[k] && (b.a[k] == (int64_t)gi || b.b[k] == (int64_t)gi))
            mech_set_spring(&m, k, 1e-9 * m.kn0[k], 1e-9 * m.ks0[k], 0, err, sizeof err);
    CHECK(mech_refactor(&m, err, sizeof err) == 0, "soft grain: refactor");
    j = smallest_pivot(&m, &ratio);
    printf("# soft grain %zu: smallest pivot D/K_jj = %.3g\n", gi, ratio);
    CHECK(ratio > MECH_PIVOT_TOL && ratio < MECH_PIVOT_SUSPECT,
          "soft grain: a suspect pivot (%.3g, between %g and %g)", ratio, MECH_PIVOT_TOL,
          MECH_PIVOT_SUSPECT);
    CHECK(!mech_pivot_is_rigid(&m, j), "soft grain: the suspect (%.3g) is not rigid", ratio);
    mech_free(&m);

    /* (3) the same pins with METIS */
    CHECK(build(&m, LOADING_BIAXIAL, ORDERING_METIS) == 0, "biaxial, metis: build");
    CHECK(m.npin == pins_amd, "biaxial: %zu pins with METIS, %zu with AMD", m.npin, pins_amd);
    mech_free(&m);
    CHECK(build(&m, LOADING_UNIAXIAL_AXIAL, ORDERING_METIS) == 0, "uniaxial, metis: build");
    CHECK(m.npin == npin, "uniaxial: %zu pins with METIS, %zu with AMD", m.npin, npin);
    mech_free(&m);

    bond_set_free(&b);
    grain_set_free(&g);
    dem_stream_free(&s);
    UNIT_DONE();
}
