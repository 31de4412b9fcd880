/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The consistent tangent of the updated loop's restoration (lib/engine/updated_restore.c,
 * docs/MODEL-large.md "Equilibrium on the deformed geometry"), on the
 * frictional blocks of unit_frictional.c: grain B between two blocks
 * through two Coulomb contacts with vertical tangents, on an intact bond to
 * B0.  The blocks are pressed against B and B is dragged down, so that both
 * contacts slide (|fs| = mu |fn|):
 * - the LU tangent (K + K_sigma + the sliding coupling -sign(fs) mu kn
 *   bs bn', the contacts on the limit with ks = 0) matches central
 *   differences of the residual to 1e-6 (h = 1e-7 r_min), where the
 *   symmetric tangent of the CHOLMOD factor misses by more than 1e-3;
 * - large_restore() from that state converges to the tolerance 1e-10 on the LU
 *   tangent with no sticking tangents and no dynamic relaxation.
 * The file includes lib/engine/updated.c to reach its static functions (large_init,
 * large_free). */
#include "updated.c"

#include "events.h"

#include "unit.h"

#define R0 0.5
static const double cx[5] = {0.52, 1.54, 2.56, 3.58, 4.60}, cy[2] = {0.52, 1.54};
#define BOX_W 5.12
#define BOX_H 2.06
enum { NG = 10, NB = 23, K_LB = 19, K_RB = 20, G_LEFT = 3, G_B = 4, G_RIGHT = 7 };
/* grains: L block 0-3, B 4, R block 5-8, B0 9 */
static const int gcol[NG] = {0, 1, 0, 1, 2, 3, 4, 3, 4, 2};
static const int grow[NG] = {0, 0, 1, 1, 1, 0, 0, 1, 1, 0};
static const int64_t bonds_a[NB] = {0, 2, 0, 1, 0, 0, 1, 0, 2, 5, 7, 5,
                                    6, 6, 5, 6, 6, 8, 4, 3, 4, 9, 9};
static const int64_t bonds_b[NB] = {1, 3, 2, 3, 3, WALL_BOTTOM, WALL_BOTTOM, WALL_LEFT,
                                    WALL_LEFT, 6, 8, 7, 8, 7, WALL_BOTTOM, WALL_BOTTOM,
                                    WALL_RIGHT, WALL_RIGHT, WALL_TOP, 4, 7, WALL_BOTTOM, 4};

typedef struct {
    grain_set g;
    bond_set b;
    mech_system m;
    event_options o;
    event_stats st;
    large_ctx L;
    loop_ctx x;
    char msg[512];
} blocks;

/* The tangent of lu_assemble against central differences of the residual
 * at L->U, L->lambda along a pseudo-random direction v (entries in [-1, 1],
 * the driven platen's 0 under displacement control), step s = h r_min:
 * |A v - (R(U - s v) - R(U + s v)) / 2s| / |A v|.  The state's eval is
 * redone at the end.  For tests/unit_large.c. */
static double lu_fd_error(large_ctx *L, double h, int consistent)
{
    size_t nd = L->nd;
    double *v = xcalloc(nd, sizeof *v), *Rp = xcalloc(nd, sizeof *Rp), *Up = xcalloc(nd, sizeof *Up);
    double *Av = xcalloc(nd, sizeof *Av);
    uint64_t x = 88172645463325252ull;
    for (size_t j = 0; j < nd; j++) {
        x ^= x << 13, x ^= x >> 7, x ^= x << 17;
        v[j] = ((double)(x >> 11) / 9007199254740992.0 - 0.5) * 2;
    }
    if (L->o->control == EVENT_CONTROL_DISPLACEMENT && L->m->dof_top >= 0)
        v[L->m->dof_top] = 0;
    large_eval(L, L->U, L->lambda);
    large_lu_pattern(L);
    large_lu_assemble(L, consistent);
    const lu_tangent *T = &L->lu;
    for (int64_t j = 0; j < T->n; j++)
        for (int64_t p = T->Ap[j]; p < T->Ap[j + 1]; p++)
            Av[T->Ai[p]] += T->Ax[p] * v[j];
    double step = h * L->rmin;
    for (size_t j = 0; j < nd; j++)
        Up[j] = L->U[j] + step * v[j];
    large_eval(L, Up, L->lambda);
    memcpy(Rp, L->R, nd * sizeof *Rp);
    for (size_t j = 0; j < nd; j++)
        Up[j] = L->U[j] - step * v[j];
    large_eval(L, Up, L->lambda);
    double e = 0, a = 0;
    for (size_t j = 0; j < nd; j++) {
        double fd = (L->R[j] - Rp[j]) / (2 * step);
        e += (fd - Av[j]) * (fd - Av[j]), a += Av[j] * Av[j];
    }
    large_eval(L, L->U, L->lambda);
    free(v), free(Rp), free(Up), free(Av);
    return sqrt(e / a);
}

/* The specimen, the two contacts in BOND_CONTACT, the updated loop's
 * context (large_init); 0 on success. */
static int build(blocks *s)
{
    memset(s, 0, sizeof *s);
    grain_set_alloc(&s->g, NG);
    s->g.box_width = BOX_W, s->g.box_height = BOX_H;
    for (size_t i = 0; i < NG; i++)
        s->g.x[i] = cx[gcol[i]], s->g.y[i] = cy[grow[i]], s->g.r[i] = R0;
    bond_set_alloc(&s->b, NB);
    for (size_t k = 0; k < NB; k++) {
        s->b.a[k] = bonds_a[k], s->b.b[k] = bonds_b[k];
        s->b.width[k] = 0.3, s->b.length[k] = 0.02, s->b.gap[k] = 0.02;
    }
    bond_material mat;
    bond_material_defaults(&mat);
    mat.model = BOND_MODEL_FRICTIONAL;
    mat.friction = 0.5;
    mat.friction_slope = 0.5;
    mech_options mo = {.loading = LOADING_BIAXIAL, .ratio = 4, .ordering = ORDERING_AMD};
    if (mech_build(&s->m, &s->g, &s->b, &mat, &mo, s->msg, sizeof s->msg) != 0) {
        printf("# mech_build: %s\n", s->msg);
        return -1;
    }
    for (int i = 0; i < 2; i++) {
        size_t k = i ? K_RB : K_LB;
        double kn, ks, fl;
        s->m.state[k] = BOND_CONTACT;
        s->m.tension_side[k] = 0;
        bond_contact_stiffness(&s->m.mat, 0, 0, s->m.kn0[k], s->m.ks0[k], &kn, &ks, &fl);
        if (mech_set_spring(&s->m, k, kn, ks, 0, s->msg, sizeof s->msg) != 0)
            return -1;
    }
    event_options_defaults(&s->o);
    s->L = (large_ctx){.m = &s->m, .o = &s->o, .st = &s->st};
    s->x = (loop_ctx){.m = &s->m, .o = &s->o, .st = &s->st, .msg = s->msg,
                      .msglen = sizeof s->msg};
    s->L.x = &s->x;
    s->m.correction_tol = 0;
    return large_init(&s->L);
}

static void done(blocks *s)
{
    s->m.gx = s->L.gx0, s->m.gy = s->L.gy0;
    large_free(&s->L);
    mech_free(&s->m);
    bond_set_free(&s->b);
    grain_set_free(&s->g);
}

/* The blocks pressed against B by dx, B dragged down by dy (mm). */
static void press_and_drag(blocks *s, double dx, double dy)
{
    large_ctx *L = &s->L;
    const int64_t *gd = s->m.gdof;
    L->U[gd[G_LEFT]] += dx;
    L->U[gd[G_RIGHT]] -= dx;
    L->U[gd[G_B] + 1] -= dy;
    L->lambda = 1;
}

int main(void)
{
    blocks s;
    int ok = build(&s) == 0;
    CHECK(ok, "blocks: built (%s)", ok ? "" : s.msg);
    if (!ok)
        UNIT_DONE();
    large_ctx *L = &s.L;
    CHECK(s.m.gdof[G_LEFT] >= 0 && s.m.gdof[G_B] >= 0 && s.m.gdof[G_RIGHT] >= 0,
          "blocks: B and the blocks' inner grains have dofs");
    press_and_drag(&s, 1e-3, 1e-2);
    large_eval(L, L->U, L->lambda);
    CHECK(large_sliding_contacts(L) == 2 && L->fn[K_LB] < 0 && L->fn[K_RB] < 0,
          "both contacts slide under compression (%zu sliding; fn %.4g, %.4g)",
          large_sliding_contacts(L), L->fn[K_LB], L->fn[K_RB]);
    CHECK_REL(fabs(L->fs[K_LB]), 0.5 * fabs(L->fn[K_LB]), 1e-15,
              "a sliding contact carries mu |fn|");
    double e_lu = lu_fd_error(L, 1e-7, 1), e_sym = lu_fd_error(L, 1e-7, 0);
    CHECK(e_lu < 1e-6, "the consistent tangent matches central differences (%.3g < 1e-6)", e_lu);
    CHECK(e_sym > 1e-3,
          "the symmetric tangent (no mu kn coupling, floored ks) does not (%.3g > 1e-3)", e_sym);
    /* Newton on it: from the dragged state to equilibrium under the load */
    restore_info ri;
    long relax0 = s.st.relaxations, stick0 = s.st.stick_restores;
    int st = large_restore(L, &ri);
    double res = large_eval(L, L->U, L->lambda);
    CHECK(st == 0 && res <= 1e-10, "restore converges to 1e-10 (exit %d, |R|/|F| %.3g, %d "
          "iterations)", st, res, ri.iterations);
    CHECK(s.st.relaxations == relax0 && s.st.stick_restores == stick0 && s.st.unsettled == 0,
          "... on the consistent tangent: no sticking tangents, no dynamic relaxation");
    CHECK(ri.iterations <= 12, "... in %d iterations (<= 12)", ri.iterations);
    done(&s);
    UNIT_DONE();
}
