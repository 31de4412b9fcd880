/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The mechanical system on the deformed geometry (mech.h; load-step
 * --geometry updated, docs/MODEL-mechanics.md "Large displacements"): the
 * tangent solve, and springs added to the system (a new pattern of K, a
 * new analysis and factorization).  The geometry is passed in: the updated
 * geometry writes the springs' normals, contact points and lever arms of
 * its current centres into bn, bs (lib/engine/updated_springs.c); the
 * system keeps the packed centres it was built on. */
#include "mech.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "mech_internal.h"
#include "util.h"
#include "joint.h"
#include "laws.h"

/* Grain-grain springs: the normal, contact point and lever arms from the
 * centres x, y (the caller's deformed positions); wall springs: the
 * contact point (a platen's normal does not turn). */
static void spring_geometry_current(mech_system *m, const double *x, const double *y)
{
    for (size_t k = 0; k < m->nbond; k++) {
        int64_t a = m->ba[k], c = m->bb[k];
        double xa = x[a], ya = y[a], ra = m->gr[a];
        double *bn = m->bn + 6 * k, *bs = m->bs + 6 * k;
        if (c >= 0) {
            double dx = x[c] - xa, dy = y[c] - ya, dist = hypot(dx, dy);
            if (!(dist > 0))
                continue; /* coincident centres: keep the last normal */
            double nx = dx / dist, ny = dy / dist, tx = -ny, ty = nx;
            double la = law_lever_arm(ra, m->gr[c], dist), lb = dist - la;
            m->nx[k] = nx, m->ny[k] = ny;
            m->cx[k] = xa + la * nx, m->cy[k] = ya + la * ny;
            bn[0] = -nx, bn[1] = -ny, bn[2] = 0, bn[3] = nx, bn[4] = ny, bn[5] = 0;
            bs[0] = -tx, bs[1] = -ty, bs[2] = -la, bs[3] = tx, bs[4] = ty, bs[5] = -lb;
            if (m->offset && m->offset[k] != 0) /* a flat joint's element (joint.h) */
                joint_element_grads(m->offset[k], tx, ty, bn, &m->cx[k], &m->cy[k]);
        } else {
            m->cx[k] = xa + ra * m->nx[k];
            m->cy[k] = ya + ra * m->ny[k];
        }
    }
}

/* Solve K x = rhs with the current factor (refactoring first only when
 * stale): the tangent solve of the incremental loop.  DEM_OK or a status. */
dem_status mech_solve_rhs(mech_system *m, const double *rhs, double *x, char *err, size_t errlen)
{
    if (m->stale) {
        int st = mech_refactor(m, err, errlen);
        if (st)
            return st;
    }
    double t0 = dem_seconds();
    int solved = mech_factor_solve_rhs(m, rhs, x);
    if (solved == -1)
        return mech_fail(err, errlen, EXIT_DATA, "out of memory (%zu dofs)", m->ndof);
    if (solved)
        return mech_fail(err, errlen, EXIT_SINGULAR, "CHOLMOD solve failed (status %d)",
                         mech_factor_status(m));
    int bad = 0;
    for (size_t j = 0; j < m->ndof; j++)
        bad |= !isfinite(x[j]);
    m->t_solve += dem_seconds() - t0;
    if (bad)
        return mech_fail(err, errlen, EXIT_SINGULAR,
                         "the solution is not finite: the stiffness matrix is singular");
    return 0;
}

/* Spring k between grain g and the platen of wall code c (WALL_*): the
 * platen's normal (it does not turn), dofs and gradients as the stream's
 * platen springs have them (mech.c, spring_geometry): dn = (u_platen -
 * u_grain).n, and under --platen-friction the shear spring ds = -u.t - r
 * theta (the contact at the grain's surface); wall[k] set. */
static void add_wall_spring(mech_system *m, size_t k, int64_t g, int64_t c)
{
    int64_t *d = m->sdof + 6 * k;
    double *bn = m->bn + 6 * k, *bs = m->bs + 6 * k;
    double nx = c == WALL_LEFT ? -1 : c == WALL_RIGHT ? 1 : 0;
    double ny = c == WALL_BOTTOM ? -1 : c == WALL_TOP ? 1 : 0;
    for (int p = 0; p < 6; p++)
        d[p] = -1, bn[p] = bs[p] = 0;
    m->wall[k] = 1;
    m->nx[k] = nx, m->ny[k] = ny;
    d[0] = m->gdof[g], d[1] = m->gdof[g] + 1;
    d[2] = c == WALL_TOP ? m->dof_top : c == WALL_RIGHT ? m->dof_right : -1;
    bn[0] = -nx, bn[1] = -ny;
    bn[2] = (c == WALL_BOTTOM || c == WALL_TOP) ? ny : nx;
    if (m->platen_friction > 0) {
        d[3] = m->gdof[g] + 2;
        bs[0] = ny, bs[1] = -nx, bs[3] = -m->gr[g]; /* -t with t = (-ny, nx) */
    }
}

/* Append n springs between grains a[i] and b[i] (both load-bearing; b[i]
 * < 0: grain a[i] and that platen) with
 * stiffness kn0[i], ks0[i], width w[i], in state `state`, current
 * stiffness 0 (open); their geometry from the current centres.  K gets the
 * new pattern, a new analysis and a factorization.  DEM_OK or a status. */
dem_status mech_add_springs(mech_system *m, const double *x, const double *y, size_t n,
                            const int64_t *a, const int64_t *b,
                            const double *kn0, const double *ks0, const double *w, int state,
                            char *err, size_t errlen)
{
    if (!n)
        return 0;
    size_t nb = m->nbond + n;
#define GROW(p, per) (p) = xrealloc((p), (per) * nb * sizeof *(p))
    GROW(m->ba, 1), GROW(m->bb, 1), GROW(m->active, 1), GROW(m->wall, 1), GROW(m->width, 1);
    GROW(m->kn0, 1), GROW(m->ks0, 1), GROW(m->kn, 1), GROW(m->ks, 1), GROW(m->state, 1);
    GROW(m->tension_side, 1), GROW(m->shear_failures, 1), GROW(m->nx, 1), GROW(m->ny, 1);
    GROW(m->cx, 1), GROW(m->cy, 1), GROW(m->sdof, 6), GROW(m->bn, 6), GROW(m->bs, 6);
    GROW(m->kr0, 1), GROW(m->kr, 1);
    if (m->offset) /* the flat joint's offsets and joints: a contact has neither */
        GROW(m->offset, 1), GROW(m->joint, 1);
#undef GROW
    for (size_t i = 0; i < n; i++) {
        size_t k = m->nbond + i;
        m->ba[k] = a[i], m->bb[k] = b[i];
        m->active[k] = 1, m->wall[k] = 0, m->width[k] = w[i];
        m->kn0[k] = kn0[i], m->ks0[k] = ks0[i], m->kn[k] = m->ks[k] = 0;
        m->state[k] = state, m->tension_side[k] = 1, m->shear_failures[k] = 0;
        m->kr0[k] = m->kr[k] = 0;
        if (m->offset) /* no joint: degrade_count_joint's scan stops at it */
            m->offset[k] = 0, m->joint[k] = -1;
        int64_t *d = m->sdof + 6 * k;
        if (b[i] < 0) { /* a grain meets a platen (wall code b[i]) */
            add_wall_spring(m, k, a[i], b[i]);
            continue;
        }
        for (int p = 0; p < 3; p++)
            d[p] = m->gdof[a[i]] + p, d[3 + p] = m->gdof[b[i]] + p;
        m->nx[k] = 1, m->ny[k] = 0;
    }
    m->nbond = nb;
    /* the new springs' geometry; K's values come with the new pattern below
     * (reassembling into the old pattern would miss the new springs' entries) */
    spring_geometry_current(m, x, y);
    mech_factor_drop(m);
    int st;
    if ((st = mech_assemble_K(m, err, errlen)))
        return st;
    if ((st = mech_analyze_K(m, err, errlen)))
        return st;
    mech_inverse_perm(m);
    m->have_u0 = m->have_u0c = 0;
    m->npend = 0;
    return mech_refactor(m, err, errlen);
}

dem_status mech_all_grain_dofs(mech_system *m, double reg, size_t *nfree, char *err,
                               size_t errlen)
{
    size_t n = 0, nd0 = m->ndof;
    for (size_t g = 0; g < m->ngrain; g++)
        n += m->gdof[g] < 0;
    *nfree = n;
    size_t nd = nd0 + 3 * n, next = nd0, np = m->npin + 3 * m->ngrain;
    m->pin_dof = xrealloc(m->pin_dof, (np ? np : 1) * sizeof *m->pin_dof);
    m->pin_k = xrealloc(m->pin_k, (np ? np : 1) * sizeof *m->pin_k);
    for (size_t g = 0; g < m->ngrain; g++) {
        int free_grain = m->gdof[g] < 0;
        if (free_grain)
            m->gdof[g] = (int64_t)next, next += 3;
        for (int c = 0; c < 3; c++, m->npin++) {
            m->pin_dof[m->npin] = m->gdof[g] + c;
            m->pin_k[m->npin] = !free_grain ? 0 : c == 2 ? reg * m->gr[g] * m->gr[g] : reg;
        }
    }
    if (!n) /* zero pins: K and its factor as they were */
        return 0;
    m->F = xrealloc(m->F, (nd ? nd : 1) * sizeof *m->F);
    memset(m->F + nd0, 0, (nd - nd0) * sizeof *m->F);
    if (m->Fc) {
        m->Fc = xrealloc(m->Fc, (nd ? nd : 1) * sizeof *m->Fc);
        memset(m->Fc + nd0, 0, (nd - nd0) * sizeof *m->Fc);
    }
    free(m->u0), free(m->u0c);
    m->u0 = m->u0c = NULL;
    m->have_u0 = m->have_u0c = 0;
    m->npend = 0;
    m->ndof = nd;
    mech_factor_release(m);
    m->factor = mech_factor_new();
    int st;
    if ((st = mech_assemble_K(m, err, errlen)))
        return st;
    mech_reassemble(m); /* the springs' values and the pins */
    if ((st = mech_analyze_K(m, err, errlen)))
        return st;
    return mech_first_factor(m, err, errlen);
}
