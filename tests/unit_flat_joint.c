/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The flat-joint model (assemble --model flat-joint; lib/laws/joint.c, the
 * element rows of lib/model.c, the offset kinematics of lib/mech.c, the
 * frozen loop; docs/MODEL-flat-joint.md) against hand cases, on one
 * interface: grains A1, A2 side by side on the bottom platen, bonded to
 * each other, and B on A1 through the interface under test (a hairline
 * bond to the top platen closes the load path and carries nothing
 * measurable):
 * - the elements: offsets at the centres of n equal parts, width W / n,
 *   split and joined again to the same bonds;
 * - objectivity: a rigid rotation of the assembly loads no element;
 * - the intact interface's rotational stiffness is sum kn s_i^2 =
 *   Kn W^2 / 12 (1 - 1 / n^2), from K itself;
 * - the cement gone (every element a Coulomb contact), under a normal
 *   force f_n and a growing rotation: the moment is linear until the
 *   outermost element lifts off, at fn sum s^2 / (n s_max) (fn W / 6 as
 *   n grows), then reaches fn s_max, the outermost element's lever arm
 *   (fn W / 2 as n grows);
 * - intact, under a force P and a moment M on B: the first event is the
 *   edge element in tension at the load factor the envelope gives,
 *   Ct w / (-P / n + M s_max / sum s^2), a partial failure of its joint. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bond.h"
#include "events.h"
#include "joint.h"
#include "mech.h"
#include "model.h"
#include "springs.h"
#include "unit.h"
#include "util.h"

static const double W_TEST = 0.4; /* the width of the interface under test */

static void add_bond(bond_set *b, size_t k, int64_t a, int64_t c, double w, double l)
{
    b->a[k] = a, b->b[k] = c, b->width[k] = w, b->length[k] = l, b->gap[k] = l;
}

/* The three-grain specimen with its interfaces split into n elements; the
 * rows of the interface under test A1-B in [*lo, *hi). */
static int build(mech_system *m, grain_set *g, bond_set *el, const bond_material *mat, int n,
                 size_t *lo, size_t *hi)
{
    grain_set_alloc(g, 3);
    g->box_width = 2.0, g->box_height = 2.0;
    g->x[0] = 0.5, g->y[0] = 0.5, g->r[0] = 0.45;  /* A1 */
    g->x[1] = 1.42, g->y[1] = 0.5, g->r[1] = 0.45; /* A2 */
    g->x[2] = 0.5, g->y[2] = 1.42, g->r[2] = 0.45; /* B, above A1 */
    bond_set b;
    bond_set_alloc(&b, 7);
    add_bond(&b, 0, 0, 1, 0.4, 0.02);
    add_bond(&b, 1, 0, 2, W_TEST, 0.02); /* the interface under test */
    add_bond(&b, 2, 0, WALL_BOTTOM, 0.3, 0.05);
    add_bond(&b, 3, 1, WALL_BOTTOM, 0.3, 0.05);
    add_bond(&b, 4, 0, WALL_LEFT, 0.3, 0.05);
    add_bond(&b, 5, 1, WALL_RIGHT, 0.3, 0.08);
    add_bond(&b, 6, 2, WALL_TOP, 1e-9, 0.13); /* hairline: closes the load path */
    bonds_split_joints(&b, n, el);
    bond_set_free(&b);
    *lo = *hi = 0;
    for (size_t k = 0; k < el->n; k++)
        if (el->joint[k] == 1)
            *hi = k + 1;
    *lo = *hi - (size_t)n;
    mech_options o = {.loading = LOADING_BIAXIAL, .ratio = 4, .ordering = ORDERING_AMD,
                      .mechanism_tol = 0};
    char err[512];
    int st = mech_build(m, g, el, mat, &o, err, sizeof err);
    if (st)
        printf("# mech_build: %s\n", err);
    return st;
}

static void material(bond_material *mat, int n)
{
    bond_material_defaults(mat);
    mat->model = BOND_MODEL_FLAT_JOINT;
    mat->joint_elements = n;
    mat->friction_slope = BOND_FRICTIONAL_SLOPE_DEFAULT;
}

static void elements(void)
{
    CHECK_REL(joint_element_offset(0.4, 4, 0), -0.15, 1e-15, "n 4: the first element at -3W/8");
    CHECK_REL(joint_element_offset(0.4, 4, 3), 0.15, 1e-15, "n 4: the last at +3W/8");
    CHECK(joint_element_offset(0.4, 3, 1) == 0, "n 3: the middle element at 0");
    CHECK_REL(joint_rot_stiffness(1e-3, 1, 1000), 1.0 / 12, 1e-5, "n large: Kn W^2 / 12");
    CHECK_REL(joint_liftoff_moment(1, 1, 1000), 1.0 / 6, 2e-3, "n large: lift-off at fn W / 6");
    CHECK_REL(joint_moment_limit(1, 1, 1000), 0.5, 2e-3, "n large: the limit fn W / 2");
    bond_set b, el, back;
    bond_set_alloc(&b, 2);
    add_bond(&b, 0, 0, 1, 0.3, 0.02);
    add_bond(&b, 1, 1, WALL_TOP, 0.25, 0.03);
    bonds_split_joints(&b, 4, &el);
    CHECK(el.n == 5 && el.joint[3] == 0 && el.joint[4] == 1, "split: 4 elements and a platen bond");
    CHECK(el.width[2] == 0.3 / 4 && el.width[4] == 0.25 && el.offset[4] == 0,
          "split: widths W / n, the platen bond whole at offset 0");
    bonds_join_elements(&el, &back);
    CHECK(back.n == 2 && back.joint == NULL && back.width[0] == 0.3 && back.width[1] == 0.25 &&
              back.a[1] == 1 && back.b[1] == WALL_TOP && back.length[0] == 0.02,
          "join: the bonds again (n a power of 2: the widths exactly)");
    CHECK(bonds_joint_count(&el) == 2 && bonds_joint_count(&b) == 2, "joint count");
    bond_set_free(&b), bond_set_free(&el), bond_set_free(&back);
    bond_material mat;
    material(&mat, 1);
    CHECK(bond_material_check(&mat) != NULL, "1 element is rejected");
    material(&mat, 4);
    CHECK(bond_material_check(&mat) == NULL, "4 elements are valid");
    mat.bending = 1;
    CHECK(bond_material_check(&mat) != NULL, "flat-joint with --bending is rejected");
    bond_material_defaults(&mat);
    mat.joint_elements = 4;
    CHECK(bond_material_check(&mat) != NULL, "joint elements without the model are rejected");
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

/* u of a rigid rotation theta about (x0, y0) of every grain (platens fixed) */
static void rigid_rotation(const mech_system *m, double theta, double *u)
{
    memset(u, 0, m->ndof * sizeof *u);
    for (size_t g = 0; g < m->ngrain; g++) {
        int64_t d = m->gdof[g];
        if (d < 0)
            continue;
        double rx = m->gx[g] - 0.9, ry = m->gy[g] - 0.8;
        u[d] = -theta * ry, u[d + 1] = theta * rx, u[d + 2] = theta;
    }
}

static void objectivity(int n)
{
    printf("# objectivity, n %d\n", n);
    bond_material mat;
    material(&mat, n);
    mech_system m;
    grain_set g;
    bond_set el;
    size_t lo, hi;
    if (build(&m, &g, &el, &mat, n, &lo, &hi)) {
        CHECK(0, "objectivity: builds");
        return;
    }
    double *u = calloc(m.ndof, sizeof *u), worst = 0;
    rigid_rotation(&m, 1e-3, u);
    for (size_t k = 0; k < m.nbond; k++) {
        if (m.wall[k] || !m.active[k])
            continue;
        double dn, ds;
        mech_spring_disp(&m, k, u, &dn, &ds);
        worst = fmax(worst, fmax(fabs(dn), fabs(ds)));
    }
    CHECK(worst < 1e-15, "n %d: a rigid rotation of 1e-3 loads no grain-grain element (%.3g)", n,
          worst);
    /* the intact interface's rotational stiffness from K: B turned by
     * theta about the interface's contact point (no shear), its moment
     * (K u on B's rotation) over theta */
    memset(u, 0, m.ndof * sizeof *u);
    double th = 1e-4, lb = m.gy[2] - m.cy[lo];
    int64_t d = m.gdof[2];
    u[d] = -th * lb, u[d + 2] = th; /* theta z x (x_B - c), c below B */
    double *y = calloc(m.ndof, sizeof *y);
    kmul(&m, u, y);
    double ds_max = 0;
    for (size_t k = lo; k < hi; k++) {
        double dn, ds;
        mech_spring_disp(&m, k, u, &dn, &ds);
        ds_max = fmax(ds_max, fabs(ds));
        CHECK_REL(dn, -m.bn[6 * k + 2] * th, 1e-12, "element: dn = -s theta");
    }
    CHECK(ds_max < 1e-15, "a turn about the contact point shears no element (%.3g)", ds_max);
    CHECK_REL(y[d + 2] / th, joint_rot_stiffness(m.kn0[lo], W_TEST, n), 1e-12,
              "the moment over the turn is sum kn s^2 = Kn W^2 / 12 (1 - 1 / n^2)");
    free(y);
    free(u);
    mech_free(&m);
    bond_set_free(&el);
    grain_set_free(&g);
}

/* The cement gone: every element of the interface under test a Coulomb
 * contact; B pressed on A1 by fn and turned by theta about the contact
 * point.  The approach that makes the elements' forces sum to -fn, by
 * bisection; returns the moment |sum f_i s_i|. */
static double contact_moment(const mech_system *m, size_t lo, size_t hi, double fn, double th)
{
    law_params lp = {.mat = &m->mat};
    double a = -10, b = 10; /* dn0: the centre's normal displacement */
    double M = 0;
    for (int it = 0; it < 200; it++) {
        double dn0 = 0.5 * (a + b), sum = 0;
        M = 0;
        for (size_t k = lo; k < hi; k++) {
            double s = m->bn[6 * k + 2];
            law_input in = {.dn = dn0 - s * th, .kn0 = m->kn0[k], .ks0 = m->ks0[k],
                            .kn = m->kn[k], .ks = m->ks[k], .state = BOND_CONTACT};
            law_output out;
            law_of_state(&m->mat, BOND_CONTACT)->force(&lp, &in, &out);
            sum += out.fn;
            M += out.fn * s;
        }
        if (sum < -fn)
            a = dn0; /* pressed too hard */
        else
            b = dn0;
    }
    return fabs(M);
}

static void liftoff(int n)
{
    printf("# lift-off, n %d\n", n);
    bond_material mat;
    material(&mat, n);
    mat.residual = 1e-12; /* an open element carries nothing measurable */
    mech_system m;
    grain_set g;
    bond_set el;
    size_t lo, hi;
    if (build(&m, &g, &el, &mat, n, &lo, &hi)) {
        CHECK(0, "lift-off: builds");
        return;
    }
    CHECK(law_of_state(&mat, BOND_CONTACT) == &law_grain_contact,
          "a broken element's law is the grain contact's");
    double fn = 0.3, kn = m.kn0[lo], smax = fabs(m.bn[6 * lo + 2]);
    double kr = joint_rot_stiffness(kn, W_TEST, n), th_lift = fn / (n * kn * smax);
    CHECK_REL(contact_moment(&m, lo, hi, fn, 0.5 * th_lift), kr * 0.5 * th_lift, 1e-9,
              "linear before the lift-off: M = Kr theta");
    double Ml = contact_moment(&m, lo, hi, fn, th_lift);
    CHECK_REL(Ml, joint_liftoff_moment(fn, W_TEST, n), 1e-9,
              "the outermost element lifts off at fn sum s^2 / (n s_max)");
    double M2 = contact_moment(&m, lo, hi, fn, 2 * th_lift);
    if (n == 2) /* one element left in compression at once: the limit */
        CHECK_REL(M2, Ml, 1e-6, "n 2: the lift-off moment is the limit");
    else
        CHECK(M2 > Ml * (1 + 1e-6) && M2 < 2 * Ml * (1 - 1e-6),
              "n %d: past the lift-off the moment grows, less than linearly (%.6g, %.6g)", n, M2,
              Ml);
    /* one element left in compression from theta = n^2 / 2 theta_lift on */
    CHECK_REL(contact_moment(&m, lo, hi, fn, (double)n * n * th_lift),
              joint_moment_limit(fn, W_TEST, n), 1e-6, "the moment reaches fn times the outermost element's lever arm");
    if (n >= 32) {
        CHECK_REL(Ml, fn * W_TEST / 6, 2.0 / n, "n large: lift-off near fn W / 6");
        CHECK_REL(joint_moment_limit(fn, W_TEST, n), fn * W_TEST / 2, 2.0 / n,
                  "n large: the limit near fn W / 2");
    }
    mech_free(&m);
    bond_set_free(&el);
    grain_set_free(&g);
}

/* Intact, a force P down and a moment M on B: the joint carries them
 * alone, f_i = -P / n - M s_i / sum s^2; the edge element in tension
 * fails first, at lambda = Ct w / f_edge (Fig. 6 on the tension axis),
 * and its failure is a partial failure of the joint. */
static void first_failure(int n)
{
    bond_material mat;
    material(&mat, n);
    mech_system m;
    grain_set g;
    bond_set el;
    size_t lo, hi;
    if (build(&m, &g, &el, &mat, n, &lo, &hi)) {
        CHECK(0, "first failure: builds");
        return;
    }
    double P = 0.1, Mb = 0.05;
    int64_t d = m.gdof[2];
    memset(m.F, 0, m.ndof * sizeof *m.F);
    m.F[d + 1] = -P, m.F[d + 2] = Mb;
    m.Fnorm = hypot(P, Mb);
    m.have_u0 = 0;
    double s2 = 0, smax = 0, w = m.width[lo];
    for (size_t k = lo; k < hi; k++) {
        double s = m.bn[6 * k + 2];
        s2 += s * s, smax = fmax(smax, fabs(s));
    }
    double f_edge = -P / n + Mb * smax / s2, lam = mat.Ct * w / f_edge;
    event_options o;
    event_options_defaults(&o);
    o.max_events = 2; /* the loop degrades only before another event */
    o.check = 1;
    dem_stream out;
    dem_stream_init(&out);
    event_stats st;
    char msg[512] = "";
    int s = events_run(&m, &o, &out, &st, msg, sizeof msg);
    if (msg[0])
        printf("# events_run: %s\n", msg);
    /* n 2: one element left, the joint is a hinge: the next state
     * collapses (the compliance rule), after the first event's degradation */
    CHECK(n == 2 ? s == EXIT_COLLAPSE : s == 0, "n %d: two events (n 2: a collapse after one)",
          n);
    dem_section *ev = dem_find(&out, "events");
    CHECK(ev && ev->nrow == (n == 2 ? 1u : 2u), "n %d: events section", n);
    if (ev && ev->nrow >= 1) {
        CHECK_REL(DEM_F(ev, 0, 1), lam, 1e-6, "n: the first event at Ct w / f_edge");
        CHECK(DEM_I(ev, 0, 7) == (long long)lo && DEM_I(ev, 0, 8) == MODE_TENSILE,
              "n %d: the edge element in tension (element %lld, mode %lld)", n,
              (long long)DEM_I(ev, 0, 7), (long long)DEM_I(ev, 0, 8));
        CHECK(m.state[lo] == BOND_CONTACT, "the failed element is a Coulomb contact");
        CHECK(st.partial_failures >= 1 &&
                  st.partial_failures + st.joint_failures == (long)ev->nrow,
              "n %d: the first failure is a partial failure of its joint, every event counted "
              "(%ld partial, %ld joint)", n, st.partial_failures, st.joint_failures);
    }
    dem_stream_free(&out);
    mech_free(&m);
    bond_set_free(&el);
    grain_set_free(&g);
}

int main(void)
{
    elements();
    int ns[3] = {2, 4, 64};
    for (int i = 0; i < 3; i++) {
        objectivity(ns[i]);
        liftoff(ns[i]);
    }
    first_failure(4);
    first_failure(2);
    UNIT_DONE();
}
