/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Laboratory boundaries (lib/boundary.c, the membrane and platen parts of
 * lib/mech_load.c and lib/mech.c; docs/MODEL-boundaries.md).
 * (1) The membrane's grains on hand-placed discs: a 3 x 3 grid of unit
 * discs, a small disc that sticks out of the right side between two of
 * them (on the membrane) and one hidden in a recess (not); the tributary
 * lengths split the side at the midpoints and sum to its length; the
 * membrane's state on them (both sides found, a pressure's forces inward
 * at the grains' dofs, the right side's length back, cleared, freed).
 * (2) On fixtures/cement_small.dem, biaxial 4:1 with a membrane: the
 * right side's force is -H / (4 W) per unit axial force (the pressure
 * times the side's length) to 1e-12, the left side's the opposite, the
 * top platen's -1; confined at S = 3: Fc's right side -3 H.
 * (3) The same membrane put on a deformed specimen (the centres stretched
 * sideways by 2 %, shortened by 3 %, the top platen at 0.97 H): its
 * resultant is the pressure times the deformed length 0.97 H to 1e-10.
 * (4) The platen contact's Coulomb law: sticking below mu |fn|, sliding at
 * exactly mu |fn| above it, no friction when open.  (5) Lift-off: an intact
 * platen bond is Kn0 both ways; failed, it is a contact, closed at the
 * contact stiffness, open at the residual and without friction. */
#include <math.h>
#include <stdio.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "boundary.h"
#include "springs.h"
#include "mech.h"
#include "model.h"
#include "stream.h"
#include "unit.h"
#include "util.h"

static void hand_discs(void)
{
    /* grid (1,3,5) x (1,3,5), r = 1, box height 6; disc 9 at (5.5, 2)
     * r 0.3 reaches 5.8 > 5 + sqrt(1 - 0.7^2) = 5.71 on rays near y = 2;
     * disc 10 at (4.2, 4) r 0.3 is inside the recess between (5,3), (5,5) */
    double x[11], y[11], r[11];
    size_t n = 0;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            x[n] = 1 + 2 * j, y[n] = 1 + 2 * i, r[n++] = 1;
    x[n] = 5.5, y[n] = 2, r[n++] = 0.3;
    x[n] = 4.2, y[n] = 4, r[n++] = 0.3;
    int64_t gr[11], gl[11];
    double tr[11], tl[11];
    size_t nr = boundary_membrane(x, y, r, NULL, n, 0, 6, 1, gr, tr);
    size_t nl = boundary_membrane(x, y, r, NULL, n, 0, 6, 0, gl, tl);
    CHECK(nr == 4 && gr[0] == 2 && gr[1] == 9 && gr[2] == 5 && gr[3] == 8,
          "right side: grains 2, 9, 5, 8 by y (%zu: %lld %lld %lld %lld)", nr, (long long)gr[0],
          (long long)gr[1], (long long)gr[2], (long long)gr[3]);
    CHECK(nl == 3 && gl[0] == 0 && gl[1] == 3 && gl[2] == 6, "left side: grains 0, 3, 6 (%zu)",
          nl);
    if (nr == 4) {
        /* midpoints 1.5, 2.5, 4: tributaries 1.5, 1, 1.5, 2 */
        CHECK_REL(tr[0], 1.5, 1e-15, "right tributary of grain 2");
        CHECK_REL(tr[1], 1.0, 1e-15, "right tributary of the small disc");
        CHECK_REL(tr[2], 1.5, 1e-15, "right tributary of grain 5");
        CHECK_REL(tr[3], 2.0, 1e-15, "right tributary of grain 8");
    }
    double sl = 0;
    for (size_t q = 0; q < nl; q++)
        sl += tl[q];
    CHECK_REL(sl, 6, 1e-15, "left tributaries sum to the side's length");
    unsigned char use[11] = {1, 1, 0, 1, 1, 1, 1, 1, 1, 1, 1}; /* grain 2 not load-bearing */
    nr = boundary_membrane(x, y, r, use, n, 0, 6, 1, gr, tr);
    CHECK(nr >= 1 && gr[0] != 2, "a grain left out is not on the membrane (first %lld)",
          (long long)gr[0]);
    CHECK(boundary_membrane(x, y, r, NULL, n, 6, 6, 1, gr, tr) == 0, "an empty side: none");
    CHECK(boundary_sides_index("membrane") == SIDES_MEMBRANE &&
              boundary_sides_index("platen") == SIDES_PLATEN && boundary_sides_index("x") < 0 &&
              boundary_sides_index(NULL) < 0,
          "sides names");
}

/* The membrane's state on the hand-placed discs of hand_discs: both sides
 * found, the pressure's forces inward at the grains' dofs, the right
 * side's length back from its forces, and cleared again. */
static void membrane_state(void)
{
    double x[11], y[11], r[11];
    size_t n = 0;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            x[n] = 1 + 2 * j, y[n] = 1 + 2 * i, r[n++] = 1;
    x[n] = 5.5, y[n] = 2, r[n++] = 0.3;
    x[n] = 4.2, y[n] = 4, r[n++] = 0.3;
    int64_t dof[11];
    for (size_t i = 0; i < n; i++)
        dof[i] = 3 * (int64_t)i + 1; /* not the grain's own index */
    double f[34] = {0};
    boundary_membrane_state mb;
    memset(&mb, 0, sizeof mb);
    CHECK(boundary_membrane_find(&mb, x, y, r, NULL, n, 6) == -1 && mb.n[0] == 3 && mb.n[1] == 4,
          "state: 3 grains left, 4 right (%zu, %zu)", mb.n[0], mb.n[1]);
    CHECK(boundary_membrane_grains(&mb) == 7, "state: 7 grains");
    boundary_membrane_load(&mb, dof, 2, f);
    CHECK(f[dof[0]] == 2 * mb.trib[0][0] && f[dof[2]] == -2 * 1.5 && f[dof[9]] == -2 * 1.0,
          "pressure 2: +2 t on the left, -2 t on the right (%g %g %g)", f[dof[0]], f[dof[2]],
          f[dof[9]]);
    double sum = 0;
    for (size_t j = 0; j < 34; j++)
        sum += f[j];
    CHECK(fabs(sum) < 1e-14, "the two sides balance (%g)", sum);
    CHECK_REL(boundary_membrane_length(&mb, dof, f, 2), 6, 1e-15, "the right side's length 6");
    CHECK(boundary_membrane_length(&mb, dof, f, 0) == 0 &&
              boundary_membrane_length(&mb, dof, NULL, 2) == 0,
          "no pressure, no forces: length 0");
    boundary_membrane_load(&mb, dof, 0, f);
    CHECK(f[dof[2]] == -3, "pressure 0 leaves the forces alone");
    boundary_membrane_clear(&mb, dof, f);
    boundary_membrane_clear(&mb, dof, NULL);
    int nonzero = 0;
    for (size_t j = 0; j < 34; j++)
        nonzero += f[j] != 0;
    CHECK(nonzero == 0, "cleared: no force left (%d)", nonzero);
    CHECK(boundary_membrane_find(&mb, x, y, r, NULL, n, 0) == 0 && mb.n[0] == 0,
          "no height: the left side (0) touches nothing");
    boundary_membrane_free(&mb);
    CHECK(mb.n[0] == 0 && mb.n[1] == 0 && !mb.grain[0] && !mb.trib[1] && mb.cap == 0,
          "freed: empty");
}

/* The membrane's force on side s (0 left, 1 right) in f. */
static double side_force(const mech_system *m, const double *f, int s)
{
    double sum = 0;
    for (size_t q = 0; q < m->membrane.n[s]; q++)
        sum += f[m->gdof[m->membrane.grain[s][q]]];
    return sum;
}

static void specimen(const grain_set *g, const bond_set *b)
{
    bond_material mat;
    bond_material_defaults(&mat);
    mech_options o;
    mech_options_defaults(&o);
    o.sides = SIDES_MEMBRANE;
    char err[512];
    mech_system m;
    int st = mech_build(&m, g, b, &mat, &o, err, sizeof err);
    CHECK(st == 0, "biaxial with a membrane: build (%s)", st ? err : "ok");
    if (st)
        return;
    double W = g->box_width, H = g->box_height;
    CHECK(m.dof_right < 0 && m.dof_top >= 0, "no right platen, the top platen free");
    CHECK(m.membrane.n[0] > 0 && m.membrane.n[1] > 0, "membrane grains: %zu left, %zu right",
          m.membrane.n[0], m.membrane.n[1]);
    CHECK_REL(side_force(&m, m.F, 1), -H / (4 * W), 1e-12, "right side: -p H per unit load");
    CHECK_REL(side_force(&m, m.F, 0), H / (4 * W), 1e-12, "left side: +p H");
    CHECK(m.F[m.dof_top] == -1, "top platen: the axial force");
    CHECK(m.have_lateral_gauge && m.gauge_right[0] == m.membrane.grain[1][0],
          "the lateral gauge is the membrane");
    /* the deformed specimen */
    size_t n = g->n;
    double *x = xcalloc(n, sizeof *x), *y = xcalloc(n, sizeof *y);
    for (size_t i = 0; i < n; i++)
        x[i] = W / 2 + 1.02 * (g->x[i] - W / 2), y[i] = 0.97 * g->y[i];
    st = mech_membrane_update(&m, x, y, 0.97 * H, err, sizeof err);
    CHECK(st == 0, "membrane on the deformed centres");
    CHECK_REL(side_force(&m, m.F, 1), -0.97 * H / (4 * W), 1e-10,
              "deformed: right side -p times the deformed length");
    long ng;
    double len;
    mech_membrane_stats(&m, &ng, &len);
    CHECK_REL(len, 0.97 * H, 1e-10, "stat: the resultant's length");
    CHECK(ng == (long)(m.membrane.n[0] + m.membrane.n[1]), "stat: membrane grains %ld", ng);
    free(x), free(y);
    mech_free(&m);
    o.loading = LOADING_CONFINED, o.confinement = 3;
    st = mech_build(&m, g, b, &mat, &o, err, sizeof err);
    CHECK(st == 0, "confined with a membrane: build (%s)", st ? err : "ok");
    if (!st) {
        CHECK_REL(side_force(&m, m.Fc, 1), -3 * H, 1e-12, "confined: Fc right side -S H");
        CHECK_REL(m.Fc[m.dof_top], -3 * W, 1e-15, "confined: Fc top -S W");
        CHECK(side_force(&m, m.F, 1) == 0, "confined: no ramped lateral force");
        mech_free(&m);
    }
}

static void platen_law(void)
{
    double fn, fs, kt;
    /* kn 100, dn -0.1: fn -10, mu 0.5: limit 5 */
    int sl = law_platen_force(0.5, 100, 40, 0.04, -0.1, 0.1, 0, 0, &fn, &fs, &kt);
    CHECK(!sl && fs == 4 && kt == 40, "sticking: fs = ks ds = 4 below 5");
    sl = law_platen_force(0.5, 100, 40, 0.04, -0.1, 0.3, 0, 0, &fn, &fs, &kt);
    CHECK(sl && fs == 5 && kt == 0.04, "sliding: fs = mu |fn| = 5 exactly, the floor tangent");
    sl = law_platen_force(0.5, 100, 40, 0.04, -0.1, -0.3, 0, 0, &fn, &fs, &kt);
    CHECK(sl && fs == -5, "sliding back: -5");
    sl = law_platen_force(0.5, 100, 40, 0.04, -0.1, 0.21, 4.5, 0.2, &fn, &fs, &kt);
    CHECK(!sl && fabs(fs - 4.5 - 40 * 0.01) < 1e-12 && fs < 5,
          "from an accepted state: fs_c + ks (ds - ds_c)");
    sl = law_platen_force(0.5, 100, 40, 0.04, 0.1, 0.01, 0, 0, &fn, &fs, &kt);
    CHECK(sl && fs == 0 && fn == 10, "open: no friction");
}

static void lift_off(void)
{
    CHECK(law_platen_kn(1, 0.01, 50, 1, 1e-3) == 50 && law_platen_kn(1, -0.01, 50, 1, 1e-3) == 50,
          "intact platen bond: Kn0 in tension and compression");
    CHECK(law_platen_kn(0, -0.01, 50, 2, 1e-3) == 100, "failed, closed: contact stiffness x Kn0");
    CHECK(law_platen_kn(0, 0.01, 50, 2, 1e-3) == 50 * 1e-3, "failed, open: lifted off (residual)");
    double fn, fs, kt;
    /* a lifted-off contact carries no friction: open, fn > 0 */
    int sl = law_platen_force(0.5, law_platen_kn(0, 0.02, 50, 1, 1e-3), 100, 0.1, 0.02, 0.3,
                                   2, 0.1, &fn, &fs, &kt);
    CHECK(sl && fs == 0 && fn > 0 && fn < 1e-2, "lifted off: no shear force, the residual's tension");
}

int main(void)
{
    hand_discs();
    membrane_state();
    const char *fx = getenv("FIXTURES");
    char path[4096], err[512];
    snprintf(path, sizeof path, "%s/cement_small.dem", fx ? fx : "fixtures");
    dem_stream s;
    dem_stream_init(&s);
    grain_set g;
    bond_set b;
    if (dem_read_path(&s, path, err, sizeof err) || grains_from_stream(&s, &g, 1, err, sizeof err) ||
        bonds_from_stream(&s, &g, &b, err, sizeof err)) {
        printf("# %s\n", err);
        CHECK(0, "read %s", path);
        UNIT_DONE();
    }
    specimen(&g, &b);
    bond_set_free(&b);
    grain_set_free(&g);
    dem_stream_free(&s);
    platen_law();
    lift_off();
    UNIT_DONE();
}
