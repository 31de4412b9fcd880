/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The pruning of the skeleton before the dofs are numbered (mech.h;
 * docs/MODEL-mechanics.md, Pruning): rattlers (no active bond) and,
 * recursively, mechanisms (fewer than two bonds, a support whose
 * geometric conditioning is below mechanism_tol, a statically determinate
 * linkage), so that K has no rigid mode a grain's own bonds cannot hold. */
#include "mech.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "mech_internal.h"
#include "util.h"

/* Smallest over largest eigenvalue of a symmetric 3 x 3 matrix (a00 a01 a02
 * a11 a12 a22), by the trigonometric closed form (O. K. Smith, Comm. ACM 4,
 * 168, 1961); 1 for a multiple of the identity, 0 for a zero matrix. */
static double sym3_condition(const double a[6])
{
    double p1 = a[1] * a[1] + a[2] * a[2] + a[4] * a[4];
    double q = (a[0] + a[3] + a[5]) / 3;
    double d0 = a[0] - q, d1 = a[3] - q, d2 = a[5] - q;
    double p = sqrt((d0 * d0 + d1 * d1 + d2 * d2 + 2 * p1) / 6);
    if (!(q > 0))
        return 0;
    if (p <= 1e-15 * q)
        return 1;
    double b0 = d0 / p, b1 = a[1] / p, b2 = a[2] / p, b3 = d1 / p, b4 = a[4] / p, b5 = d2 / p;
    double detb = b0 * (b3 * b5 - b4 * b4) - b1 * (b1 * b5 - b4 * b2) + b2 * (b1 * b4 - b3 * b2);
    double r = fmax(-1, fmin(1, detb / 2));
    double phi = acos(r) / 3;
    double emax = q + 2 * p * cos(phi), emin = q + 2 * p * cos(phi + 2.0943951023931957);
    return emax > 0 ? fmax(0, emin) / emax : 0;
}

/* The geometric conditioning of a grain's support: smallest over largest
 * eigenvalue of sum v v' over its active springs with unit stiffness, v the
 * spring's coefficients on the grain's (ux, uy, r theta): (n, 0) for a
 * normal spring (a wall bond has only this one), (t, -l/r) for a shear
 * spring of lever arm l.  It depends on directions only, not on E, G, W or
 * L.  0 when the springs leave a motion of the grain free (one bond), near
 * 0 when they nearly do: a grain on a platen held by one bond nearly along
 * the platen's normal (a ratio of 1e-2 is that bond within about 19 deg of
 * the normal) moves and spins on the small transverse stiffness of the
 * misalignment (docs/MODEL-mechanics.md, Pruning). */
static double support_condition(const mech_system *m, size_t g, const size_t *inc, size_t ninc)
{
    double a[6] = {0, 0, 0, 0, 0, 0};
    for (size_t e = 0; e < ninc; e++) {
        size_t k = inc[e];
        if (!m->active[k])
            continue;
        int64_t o = m->ba[k] == (int64_t)g ? m->bb[k] : m->ba[k];
        double v[2][3];
        int nv = 1;
        if (o >= 0) {
            double dx = m->gx[o] - m->gx[g], dy = m->gy[o] - m->gy[g], d = hypot(dx, dy);
            if (!(d > 0))
                continue; /* coincident grains are an error later (spring_geometry) */
            double nx = dx / d, ny = dy / d;
            double l = m->gr[g] + 0.5 * (d - m->gr[g] - m->gr[o]);
            v[0][0] = nx, v[0][1] = ny, v[0][2] = 0;
            v[1][0] = -ny, v[1][1] = nx, v[1][2] = -l / m->gr[g];
            nv = 2;
        } else {
            v[0][0] = o == WALL_LEFT ? -1 : o == WALL_RIGHT ? 1 : 0;
            v[0][1] = o == WALL_BOTTOM ? -1 : o == WALL_TOP ? 1 : 0;
            v[0][2] = 0;
        }
        for (int i = 0; i < nv; i++) {
            a[0] += v[i][0] * v[i][0], a[1] += v[i][0] * v[i][1], a[2] += v[i][0] * v[i][2];
            a[3] += v[i][1] * v[i][1], a[4] += v[i][1] * v[i][2], a[5] += v[i][2] * v[i][2];
        }
    }
    return sym3_condition(a);
}

/* The state of the pruning: incidence lists of the active bonds, each
 * grain's active bonds (deg) and springs (2 per grain bond, 1 per wall
 * bond), and the stack of grains marked but not yet removed. */
typedef struct {
    mech_system *m;
    double tol;
    int *deg, *nspring;
    size_t *start, *inc, *stack, top;
} prune_state;

static int weak_support(const prune_state *p, size_t g)
{
    return p->tol > 0 &&
           support_condition(p->m, g, p->inc + p->start[g], p->start[g + 1] - p->start[g]) <
               p->tol;
}

/* Remove the marked grains with their bonds; a neighbour left with fewer
 * than two bonds, or a weak support, is marked in turn. */
static void prune_drain(prune_state *p)
{
    mech_system *m = p->m;
    while (p->top > 0) {
        size_t g = p->stack[--p->top];
        m->nmechanism++;
        for (size_t e = p->start[g]; e < p->start[g + 1]; e++) {
            size_t k = p->inc[e];
            if (!m->active[k])
                continue;
            m->active[k] = 0;
            int64_t o = m->ba[k] == (int64_t)g ? m->bb[k] : m->ba[k];
            if (o < 0)
                continue;
            p->deg[o]--;
            p->nspring[o] -= 2;
            if (m->gstatus[o] != GRAIN_LOADBEARING)
                continue;
            if (p->deg[o] < 2 || weak_support(p, (size_t)o)) {
                m->nmechanism_conditioning += p->deg[o] >= 2;
                m->gstatus[o] = GRAIN_MECHANISM;
                p->stack[p->top++] = (size_t)o;
            }
        }
        p->deg[g] = 0;
        p->nspring[g] = 0;
    }
}

/* Linkages: a connected group of k minimally supported grains (at most
 * four springs each: two grain bonds, or one bond and walls) held by c
 * springs in all (each bond touching the group once: 2 for a grain bond,
 * 1 for a wall bond) has c - 3k redundant constraints.  At c - 3k <= 0 it
 * is statically determinate or a mechanism: a single grain on a platen
 * with one bond (3 springs), two two-bond grains in series (6 springs on
 * 6 dofs, whose counter-rotation is restrained by the geometry alone), a
 * longer chain (a rigid mode, pinned otherwise).  Those groups are marked.
 * Returns the number of grains marked. */
static size_t prune_linkages(prune_state *p, int *seen, size_t *group)
{
    mech_system *m = p->m;
    size_t marked = 0;
    memset(seen, 0, m->ngrain * sizeof *seen);
    for (size_t g0 = 0; g0 < m->ngrain; g0++) {
        if (seen[g0] || m->gstatus[g0] != GRAIN_LOADBEARING || p->nspring[g0] > 4)
            continue;
        size_t k = 0, head = 0;
        long springs = 0;
        group[k++] = g0;
        seen[g0] = 1;
        while (head < k) {
            size_t g = group[head++];
            for (size_t e = p->start[g]; e < p->start[g + 1]; e++) {
                size_t b = p->inc[e];
                if (!m->active[b])
                    continue;
                int64_t o = m->ba[b] == (int64_t)g ? m->bb[b] : m->ba[b];
                if (o < 0) {
                    springs += 1;
                    continue;
                }
                int inside = m->gstatus[o] == GRAIN_LOADBEARING && p->nspring[o] <= 4;
                springs += inside ? 1 : 2; /* an inner bond is met from both ends */
                if (inside && !seen[o]) {
                    seen[o] = 1;
                    group[k++] = (size_t)o;
                }
            }
        }
        if (springs - 3 * (long)k > 0)
            continue;
        for (size_t i = 0; i < k; i++) {
            m->gstatus[group[i]] = GRAIN_MECHANISM;
            p->stack[p->top++] = group[i];
        }
        m->nmechanism_linkage += k;
        marked += k;
    }
    return marked;
}

/* Prune rattlers (no active bond) and, recursively, mechanisms: fewer than
 * two active bonds (such a grain's bonds can carry no force), and, with
 * mechanism_tol > 0, a support whose geometric conditioning
 * (support_condition) is below it and the linkages of prune_linkages. */
void mech_prune(mech_system *m, double mechanism_tol)
{
    size_t ng = m->ngrain, nb = m->nbond, ng1 = ng ? ng : 1;
    prune_state p = {.m = m, .tol = mechanism_tol};
    p.deg = xcalloc(ng1, sizeof *p.deg);
    p.nspring = xcalloc(ng1, sizeof *p.nspring);
    p.start = xcalloc(ng + 1, sizeof *p.start);
    for (size_t k = 0; k < nb; k++) {
        if (!m->active[k])
            continue;
        p.deg[m->ba[k]]++;
        p.nspring[m->ba[k]] += m->bb[k] >= 0 ? 2 : 1;
        p.start[m->ba[k] + 1]++;
        if (m->bb[k] >= 0) {
            p.deg[m->bb[k]]++;
            p.nspring[m->bb[k]] += 2;
            p.start[m->bb[k] + 1]++;
        }
    }
    for (size_t g = 0; g < ng; g++)
        p.start[g + 1] += p.start[g];
    size_t *fill = xcalloc(ng1, sizeof *fill);
    p.inc = xcalloc(p.start[ng] ? p.start[ng] : 1, sizeof *p.inc);
    for (size_t k = 0; k < nb; k++) {
        if (!m->active[k])
            continue;
        p.inc[p.start[m->ba[k]] + fill[m->ba[k]]++] = k;
        if (m->bb[k] >= 0)
            p.inc[p.start[m->bb[k]] + fill[m->bb[k]]++] = k;
    }
    p.stack = xcalloc(ng1, sizeof *p.stack);
    for (size_t g = 0; g < ng; g++) {
        if (p.deg[g] == 0) {
            m->gstatus[g] = GRAIN_RATTLER;
            m->nrattler++;
        } else if (p.deg[g] < 2 || weak_support(&p, g)) {
            m->nmechanism_conditioning += p.deg[g] >= 2;
            m->gstatus[g] = GRAIN_MECHANISM;
            p.stack[p.top++] = g;
        }
    }
    prune_drain(&p);
    if (mechanism_tol > 0) {
        int *seen = xcalloc(ng1, sizeof *seen);
        size_t *group = xcalloc(ng1, sizeof *group);
        while (prune_linkages(&p, seen, group) > 0)
            prune_drain(&p);
        free(seen);
        free(group);
    }
    free(p.deg);
    free(p.nspring);
    free(p.start);
    free(fill);
    free(p.inc);
    free(p.stack);
}
