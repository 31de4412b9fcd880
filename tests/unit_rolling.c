/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The rolling limit of the contacts that form in the run (assemble
 * --rolling-friction; springs.h's law_rolling_moment, its hook in
 * lib/engine/updated_springs.c; docs/MODEL-flat-joint.md, "The rolling
 * limit"), on a pair of grains that meet: A1 bonded to A2 on the bottom
 * platen, B1 bonded to B2 under the top platen, B1 resting on A1 with no
 * bond between them (the updated loop's scan makes it a contact).  B1 and
 * B2 are pressed down on A1 (f_n), then B1 turns by a growing angle
 * theta, each state accepted before the next (the law is incremental):
 * - the moment on the contact is k_r theta (k_r = k_s rbar^2) up to
 *   mu_r rbar |f_n|, then stays there (rolling), its sign with theta's;
 * - turning back, it unloads elastically from the limit (k_r again);
 * - the tangent that K gets is k_r while the contact is closed, 0 when
 *   it has lifted off (and then no moment);
 * - with --rolling-friction 0 (the default) no rolling spring in K, and
 *   the residual differs from the one with it by exactly the moment.
 * The file includes lib/engine/updated.c to reach its static functions
 * (large_init, large_free), as tests/unit_large.c. */
#include "updated.c"

#include "events.h"

#include "unit.h"

enum { NG = 4, NB = 9, A1 = 0, A2 = 1, B1 = 2, B2 = 3 };
#define R0 0.45

typedef struct {
    grain_set g;
    bond_set b;
    mech_system m;
    event_options o;
    event_stats st;
    large_ctx L;
    loop_ctx x;
    char msg[512];
} pair_case;

static void add_bond(bond_set *b, size_t k, int64_t a, int64_t c, double w, double l)
{
    b->a[k] = a, b->b[k] = c, b->width[k] = w, b->length[k] = l, b->gap[k] = l;
}

static int build(pair_case *s, double mu_r)
{
    memset(s, 0, sizeof *s);
    grain_set_alloc(&s->g, NG);
    s->g.box_width = 1.9, s->g.box_height = 1.9;
    const double x[NG] = {0.5, 1.4, 0.5, 1.4}, y[NG] = {0.5, 0.5, 1.4, 1.4};
    for (size_t i = 0; i < NG; i++)
        s->g.x[i] = x[i], s->g.y[i] = y[i], s->g.r[i] = R0;
    bond_set_alloc(&s->b, NB);
    add_bond(&s->b, 0, A1, A2, 0.4, 0.02);
    add_bond(&s->b, 1, A1, WALL_BOTTOM, 0.3, 0.05);
    add_bond(&s->b, 2, A2, WALL_BOTTOM, 0.3, 0.05);
    add_bond(&s->b, 3, A1, WALL_LEFT, 0.3, 0.05);
    add_bond(&s->b, 4, A2, WALL_RIGHT, 0.3, 0.05);
    add_bond(&s->b, 5, B1, B2, 0.4, 0.02);
    add_bond(&s->b, 6, B1, WALL_TOP, 0.3, 0.05);
    add_bond(&s->b, 7, B2, WALL_TOP, 0.3, 0.05);
    add_bond(&s->b, 8, B2, WALL_RIGHT, 0.3, 0.05);
    bond_material mat;
    bond_material_defaults(&mat);
    mat.model = BOND_MODEL_FRICTIONAL;
    mat.friction_slope = 0.5;
    mat.rolling_friction = mu_r;
    mech_options mo = {.loading = LOADING_BIAXIAL, .ratio = 4, .ordering = ORDERING_AMD,
                       .mechanism_tol = 0};
    if (mech_build(&s->m, &s->g, &s->b, &mat, &mo, s->msg, sizeof s->msg) != 0)
        return -1;
    event_options_defaults(&s->o);
    s->o.geometry = EVENT_GEOMETRY_UPDATED;
    s->L = (large_ctx){.m = &s->m, .o = &s->o, .st = &s->st};
    s->x = (loop_ctx){.m = &s->m, .o = &s->o, .st = &s->st, .msg = s->msg,
                      .msglen = sizeof s->msg};
    s->L.x = &s->x;
    s->m.correction_tol = 0;
    return large_init(&s->L);
}

static void done(pair_case *s)
{
    s->m.gx = s->L.gx0, s->m.gy = s->L.gy0;
    large_free(&s->L);
    mech_free(&s->m);
    bond_set_free(&s->b);
    grain_set_free(&s->g);
}

/* The contact A1-B1 (a spring past the stream's); nb when none. */
static size_t contact_of(const large_ctx *L)
{
    for (size_t k = L->nb0; k < L->nb; k++)
        if ((L->m->ba[k] == A1 && L->m->bb[k] == B1) || (L->m->ba[k] == B1 && L->m->bb[k] == A1))
            return k;
    return L->nb;
}

/* B1 and B2 pressed down by dy, B1 turned by theta; evaluated and accepted. */
static void state(pair_case *s, double dy, double theta)
{
    large_ctx *L = &s->L;
    const int64_t *gd = s->m.gdof;
    memset(L->U, 0, L->nd * sizeof *L->U);
    L->U[gd[B1] + 1] = L->U[gd[B2] + 1] = -dy;
    L->U[gd[B1] + 2] = theta;
    large_eval(L, L->U, 0);
    large_accept_contacts(L);
}

/* The residual on A1's and B1's rotations at the end of the turn, without
 * (0) and with (1) the rolling friction, and the moment then. */
static double r_a[2], r_b[2], m_end;

static void rolling(double mu_r)
{
    printf("# rolling friction %g\n", mu_r);
    pair_case s;
    int ok = build(&s, mu_r) == 0;
    CHECK(ok, "the pair: built (%s)", ok ? "" : s.msg);
    if (!ok)
        return;
    large_ctx *L = &s.L;
    size_t k = contact_of(L);
    CHECK(k < L->nb && s.m.gdof[A1] >= 0 && s.m.gdof[B1] >= 0,
          "A1 and B1 meet: a contact spring of the run, both grains with dofs");
    if (k == L->nb) {
        done(&s);
        return;
    }
    double dy = 1e-4;
    state(&s, dy, 0);
    double fn = L->fn[k];
    CHECK(fn < 0, "pressed: the contact in compression (fn %.4g)", fn);
    double rbar = R0 * R0 / (2 * R0), kr = L->ks_contact * rbar * rbar;
    /* (rolling friction 0: the turns of 0.5, for the comparison of the residuals) */
    double lim = mu_r * rbar * -fn, th_lim = (mu_r > 0 ? mu_r : 0.5) * rbar * -fn / kr;
    int n = 40, linear = 1, capped = 1, tangent = 1, same_fn = 1;
    double worst_lin = 0, worst_cap = 0;
    for (int i = 1; i <= n; i++) {
        double th = 3 * th_lim * i / n;
        state(&s, dy, th);
        double M = L->mr[k], want = fmin(kr * th, lim);
        if (mu_r == 0)
            want = 0;
        if (kr * th < lim * (1 - 1e-9))
            worst_lin = fmax(worst_lin, fabs(M - want) / lim), linear &= fabs(M - want) <= 1e-9 * lim;
        else
            worst_cap = fmax(worst_cap, fabs(M - lim) / lim), capped &= fabs(M - lim) <= 1e-9 * lim;
        tangent &= L->kr_t[k] == (mu_r > 0 ? kr : L->kr_t[k]);
        same_fn &= fabs(L->fn[k] - fn) <= 1e-9 * fabs(fn);
    }
    CHECK(same_fn, "the turn leaves f_n");
    /* the residual on the two rotations at the end of the turn, for the
     * comparison with rolling friction 0 (main) */
    double th_end = 3 * th_lim;
    state(&s, dy, th_end);
    r_a[mu_r > 0] = L->R[s.m.gdof[A1] + 2], r_b[mu_r > 0] = L->R[s.m.gdof[B1] + 2];
    m_end = mu_r > 0 ? L->mr[k] : m_end;
    if (mu_r == 0) {
        int st = large_apply_tangent(L, 0);
        CHECK(st == 0 && s.m.kr[k] == 0, "rolling friction 0: K has no rolling spring");
        done(&s);
        return;
    }
    CHECK(linear, "the moment grows as k_r theta, k_r = k_s rbar^2, below the limit (worst %.3g)",
          worst_lin);
    CHECK(capped, "... and stays at mu_r rbar |f_n| = %.6g past it (worst %.3g)", lim, worst_cap);
    CHECK(tangent, "the rolling spring's tangent is k_r while closed");
    /* the residual carries the moment: with the other springs' share taken
     * out (the same state at rolling friction 0 is not at hand), the
     * moment's sign on the two rotations */
    CHECK(L->mr[k] > 0 && fabs(L->mr[k] - lim) <= 1e-9 * lim,
          "a positive turn of B1: a positive moment at the limit");
    /* back by theta_lim / 2 from the limit: elastic unloading, k_r again */
    state(&s, dy, th_end - 0.5 * th_lim);
    CHECK_REL(L->mr[k], lim - kr * 0.5 * th_lim, 1e-9, "turning back unloads it elastically");
    /* the other way past the limit: -mu_r rbar |f_n| */
    state(&s, dy, th_end - 4 * th_lim);
    CHECK_REL(L->mr[k], -lim, 1e-9, "turned the other way: the limit with the other sign");
    /* K gets k_r as the spring's rotational stiffness */
    int st = large_apply_tangent(L, 0);
    CHECK(st == 0 && s.m.kr[k] == kr, "K's rotational stiffness of the contact is k_r (%g, %g)",
          s.m.kr[k], kr);
    /* lifted off: no moment, no tangent */
    state(&s, -1e-3, th_end);
    CHECK(L->fn[k] == 0 && L->mr[k] == 0 && L->kr_t[k] == 0,
          "lifted off: no normal force, no moment, no tangent");
    done(&s);
}

int main(void)
{
    rolling(0.5);
    rolling(0);
    /* the residual R = F_ext - f_int: the contact's moment M acts on B1
     * (f_int + M) and on A1 (f_int - M); nothing else changes */
    CHECK_REL(r_b[0] - r_b[1], m_end, 1e-9, "the residual carries -M on B1's rotation");
    CHECK_REL(r_a[1] - r_a[0], m_end, 1e-9, "... and +M on A1's");
    rolling(0.1);
    UNIT_DONE();
}
