/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Assembly and maintenance of the mechanical system (mech.h): pruning of
 * rattlers and mechanisms, dof numbering, spring geometry and stiffness
 * (Eq. 2), K = TM^T KM TM (Eq. 5), the unit load of each loading case,
 * the CHOLMOD analysis / LDL' factor with pins on unloaded rigid modes, and
 * low-rank update/downdate of the factor when a bond is degraded. */
#include "mech.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "util.h"

static const char *const loading_names[] = {"biaxial", "uniaxial-axial", "uniaxial-lateral",
                                            "hydrostatic", "confined"};

const char *mech_loading_name(int loading)
{
    return loading >= 0 && loading < 5 ? loading_names[loading] : "?";
}

int mech_loading_both_platens(int loading)
{
    return loading == LOADING_BIAXIAL || loading == LOADING_HYDROSTATIC ||
           loading == LOADING_CONFINED;
}

int mech_loading_index(const char *name)
{
    for (int k = 0; k < 5; k++)
        if (name && strcmp(name, loading_names[k]) == 0)
            return k;
    return -1;
}

static int fail(char *err, size_t errlen, int status, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
static int fail(char *err, size_t errlen, int status, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, errlen, fmt, ap);
    va_end(ap);
    return status;
}

/* Is a platen bond to this wall part of the system for the loading case
 * and sides?  (A membrane replaces the side platens.) */
static int wall_active(int loading, int sides, int64_t wall)
{
    if (loading == LOADING_UNIAXIAL_AXIAL || sides == SIDES_MEMBRANE)
        return wall == WALL_BOTTOM || wall == WALL_TOP;
    return 1;
}

int64_t mech_sparse_pos(const cholmod_sparse *K, int64_t i, int64_t j)
{
    const SuiteSparse_long *Kp = K->p, *Ki = K->i;
    SuiteSparse_long lo = Kp[j], hi = Kp[j + 1] - 1;
    while (lo <= hi) {
        SuiteSparse_long mid = lo + (hi - lo) / 2;
        if (Ki[mid] == i)
            return mid;
        if (Ki[mid] < i)
            lo = mid + 1;
        else
            hi = mid - 1;
    }
    return -1;
}

/* K += dkn bn^T bn + dks bs^T bs for spring s (values only). */
static void add_spring_values(mech_system *m, size_t s, double dkn, double dks)
{
    double *Kx = m->K->x;
    const int64_t *d = m->sdof + 6 * s;
    const double *bn = m->bn + 6 * s, *bs = m->bs + 6 * s;
    for (int p = 0; p < 6; p++) {
        if (d[p] < 0)
            continue;
        for (int q = 0; q < 6; q++) {
            if (d[q] < 0 || d[p] > d[q])
                continue;
            int64_t k = mech_sparse_pos(m->K, d[p], d[q]);
            Kx[k] += dkn * bn[p] * bn[q] + dks * bs[p] * bs[q];
        }
    }
}

/* The rotational spring of a grain-grain bond (--bending): br = -1 on
 * theta_a (local dof 2), +1 on theta_b (local dof 5). */
static const double bend_br[6] = {0, 0, -1, 0, 0, 1};

/* K += dkr br^T br for spring s (values only; --bending). */
static void add_bending_values(mech_system *m, size_t s, double dkr)
{
    double *Kx = m->K->x;
    const int64_t *d = m->sdof + 6 * s;
    if (dkr == 0 || d[2] < 0 || d[5] < 0)
        return;
    Kx[mech_sparse_pos(m->K, d[2], d[2])] += dkr;
    Kx[mech_sparse_pos(m->K, d[5], d[5])] += dkr;
    Kx[mech_sparse_pos(m->K, d[2] < d[5] ? d[2] : d[5], d[2] < d[5] ? d[5] : d[2])] -= dkr;
}

double mech_spring_rot(const mech_system *m, size_t k, const double *u)
{
    const int64_t *d = m->sdof + 6 * k;
    if (m->wall[k] || d[2] < 0 || d[5] < 0)
        return 0;
    return u[d[5]] - u[d[2]];
}

static double kdiag(const mech_system *m, int64_t j)
{
    return ((const double *)m->K->x)[mech_sparse_pos(m->K, j, j)];
}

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
static void prune(mech_system *m, double mechanism_tol)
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

/* Spring geometry (section 4.3.1, Fig. 5): unit normal n from a to b,
 * t = (-ny, nx); lever arms la = ra + gap/2, lb = rb + gap/2 with the
 * geometric gap d - ra - rb, so la + lb = d;
 *   dn = (ub - ua).n                         (opening positive)
 *   ds = (ub - ua).t - (la theta_a + lb theta_b)
 * which is zero for a rigid motion of the pair.  Wall bond: n from the
 * grain to the wall, dn = (u_platen - u_grain).n, no shear spring. */
static int spring_geometry(mech_system *m, size_t k, const bond_set *b, char *err, size_t errlen)
{
    int64_t a = m->ba[k], c = m->bb[k];
    int64_t *d = m->sdof + 6 * k;
    double *bn = m->bn + 6 * k, *bs = m->bs + 6 * k;
    for (int p = 0; p < 6; p++) {
        d[p] = -1;
        bn[p] = bs[p] = 0;
    }
    double xa = m->gx[a], ya = m->gy[a], ra = m->gr[a];
    if (c >= 0) {
        double dx = m->gx[c] - xa, dy = m->gy[c] - ya, dist = hypot(dx, dy);
        if (!(dist > 0))
            return fail(err, errlen, EXIT_DATA, "bond %zu: grains %lld and %lld coincide", k,
                        (long long)a, (long long)c);
        double nx = dx / dist, ny = dy / dist, tx = -ny, ty = nx;
        double la = ra + 0.5 * (dist - ra - m->gr[c]), lb = dist - la;
        double L = bond_stiffness_length(&m->mat, b->length[k], dist); /* Eq. 2 */
        m->kn0[k] = bond_kn(&m->mat, b->width[k], L);
        m->ks0[k] = bond_ks(&m->mat, b->width[k], L);
        m->nx[k] = nx;
        m->ny[k] = ny;
        m->cx[k] = xa + la * nx;
        m->cy[k] = ya + la * ny;
        if (m->active[k]) {
            for (int p = 0; p < 3; p++) {
                d[p] = m->gdof[a] + p;
                d[3 + p] = m->gdof[c] + p;
            }
        }
        bn[0] = -nx, bn[1] = -ny, bn[2] = 0, bn[3] = nx, bn[4] = ny, bn[5] = 0;
        bs[0] = -tx, bs[1] = -ty, bs[2] = -la, bs[3] = tx, bs[4] = ty, bs[5] = -lb;
    } else {
        double nx = 0, ny = 0, gap = 0;
        int64_t pd = -1;
        switch (c) {
        case WALL_BOTTOM: ny = -1, gap = ya - ra, pd = -1; break;
        case WALL_TOP: ny = 1, gap = m->box_height - ya - ra, pd = m->dof_top; break;
        case WALL_LEFT: nx = -1, gap = xa - ra, pd = -1; break;
        case WALL_RIGHT: nx = 1, gap = m->box_width - xa - ra, pd = m->dof_right; break;
        default:
            return fail(err, errlen, EXIT_DATA, "bond %zu: unknown wall code %lld", k,
                        (long long)c);
        }
        /* centre length of a wall bond: centre to wall, r + gap */
        m->kn0[k] = bond_kn(&m->mat, b->width[k],
                            bond_stiffness_length(&m->mat, b->length[k], ra + gap));
        m->ks0[k] = 0;
        m->nx[k] = nx;
        m->ny[k] = ny;
        m->cx[k] = xa + (ra + 0.5 * gap) * nx;
        m->cy[k] = ya + (ra + 0.5 * gap) * ny;
        if (m->active[k]) {
            d[0] = m->gdof[a];
            d[1] = m->gdof[a] + 1;
            d[2] = pd;
        }
        bn[0] = -nx, bn[1] = -ny;
        bn[2] = (c == WALL_BOTTOM || c == WALL_TOP) ? ny : nx;
        if (m->platen_friction > 0) {
            /* assemble --platen-friction: the platen contact's shear spring,
             * ds = -u.t - la theta (the platen moves along n only; zero for
             * rolling without slip), Ks = G W / L (Eq. 2) */
            double tx = -ny, ty = nx;
            m->ks0[k] = bond_ks(&m->mat, b->width[k],
                                bond_stiffness_length(&m->mat, b->length[k], ra + gap));
            if (m->active[k])
                d[3] = m->gdof[a] + 2;
            bs[0] = -tx, bs[1] = -ty, bs[3] = -(ra + 0.5 * gap);
        }
    }
    m->kn[k] = m->kn0[k];
    m->ks[k] = m->ks0[k];
    m->kr0[k] = c >= 0 ? bond_bending_kr0(&m->mat, m->kn0[k], b->width[k]) : 0;
    m->kr[k] = m->kr0[k];
    return 0;
}

static void set_ordering(mech_system *m)
{
    cholmod_common *c = &m->c;
    c->supernodal = CHOLMOD_SIMPLICIAL; /* cholmod_updown needs simplicial LDL' */
    c->final_ll = 0;
    c->final_super = 0;
    ordering_apply(c, m->ordering, m->ndof);
}

static int factor_status(mech_system *m, char *err, size_t errlen)
{
    if (m->c.status < 0)
        return fail(err, errlen, EXIT_SINGULAR, "CHOLMOD factorization failed (status %d)",
                    m->c.status);
    /* a zero (or NaN) pivot of LDL': the specimen can carry no load (issue 3: exit 3) */
    if (m->c.status == CHOLMOD_NOT_POSDEF || (size_t)m->L->minor < m->L->n)
        return fail(err, errlen, EXIT_COLLAPSE,
                    "the specimen can no longer carry load: K not positive definite "
                    "(CHOLMOD minor %ld of %zu: a zero pivot)",
                    (long)m->L->minor, m->L->n);
    return 0;
}

/* K's values summed afresh from the current springs and pins.  The values
 * maintained by add_spring_values carry the rounding of every change: a
 * bond degraded to 1e-12 of its stiffness leaves a difference of two
 * numbers 1e12 times larger, wrong in its leading digits. */
static void reassemble_values(mech_system *m)
{
    memset(m->K->x, 0, ((const SuiteSparse_long *)m->K->p)[m->ndof] * sizeof(double));
    for (size_t k = 0; k < m->nbond; k++)
        if (m->active[k])
            add_spring_values(m, k, m->kn[k], m->ks[k]), add_bending_values(m, k, m->kr[k]);
    for (size_t p = 0; p < m->npin; p++)
        ((double *)m->K->x)[mech_sparse_pos(m->K, m->pin_dof[p], m->pin_dof[p])] += m->pin_k[p];
}

void mech_factor_invalidate(mech_system *m) { m->stale = 1; }

int mech_factor_stale(const mech_system *m) { return m->stale; }

long mech_factor_minor(const mech_system *m, size_t *order)
{
    *order = m->L->n;
    return (long)m->L->minor;
}

static dem_status refactor_values(mech_system *m, const double *extra, char *err, size_t errlen);

dem_status mech_refactor(mech_system *m, char *err, size_t errlen)
{
    return refactor_values(m, NULL, err, errlen);
}

dem_status mech_refactor_extra(mech_system *m, const double *extra, char *err, size_t errlen)
{
    return refactor_values(m, extra, err, errlen);
}

/* The numeric factorization of K's values afresh, plus extra (K's pattern,
 * NULL: none) while factoring; K keeps the springs' values. */
static dem_status refactor_values(mech_system *m, const double *extra, char *err, size_t errlen)
{
    double t0 = dem_seconds();
    reassemble_values(m);
    size_t nnz = (size_t)((const SuiteSparse_long *)m->K->p)[m->ndof];
    double *Kx = m->K->x, *keep = NULL;
    if (extra) {
        keep = xmalloc((nnz ? nnz : 1) * sizeof *keep);
        memcpy(keep, Kx, nnz * sizeof *keep);
        for (size_t i = 0; i < nnz; i++)
            Kx[i] += extra[i];
    }
    int ok = cholmod_l_factorize(m->K, m->L, &m->c);
    if (keep) {
        memcpy(Kx, keep, nnz * sizeof *keep);
        free(keep);
    }
    if (!ok && m->c.status < 0)
        return fail(err, errlen, EXIT_SINGULAR, "CHOLMOD factorization failed (status %d)",
                    m->c.status);
    int st = factor_status(m, err, errlen);
    m->refactorizations++;
    m->stale = 0;
    m->have_u0 = 0; /* a fresh factor: the next solve is a full one */
    m->have_u0c = 0;
    m->npend = 0;
    m->rcond = m->rcond_fresh = cholmod_l_rcond(m->L, &m->c);
    m->rcond_at_updown = m->updown_calls;
    if (m->rcond < m->rcond_min)
        m->rcond_min = m->rcond;
    m->t_factor += dem_seconds() - t0;
    if (st)
        return st;
    if (!(m->rcond > 0) || !isfinite(m->rcond))
        return fail(err, errlen, EXIT_SINGULAR, "stiffness matrix is singular (rcond %g)",
                    m->rcond);
    return 0;
}

/* Is pivot j of the current LDL' factor a rigid mode (MECH_MODE_TOL)?
 * z = P' L^-T e_j satisfies z'Kz = D_j in exact arithmetic; evaluated from
 * K's entries it is free of the factor's rounding. */
int mech_pivot_is_rigid(mech_system *m, size_t j)
{
    cholmod_dense *E = cholmod_l_zeros(m->ndof, 1, CHOLMOD_REAL, &m->c);
    if (!E)
        return 0;
    ((double *)E->x)[j] = 1;
    cholmod_dense *Zp = cholmod_l_solve(CHOLMOD_Lt, m->L, E, &m->c);
    cholmod_dense *Z = Zp ? cholmod_l_solve(CHOLMOD_Pt, m->L, Zp, &m->c) : NULL;
    int rigid = 0;
    if (Z) {
        const SuiteSparse_long *Kp = m->K->p, *Ki = m->K->i;
        const double *Kx = m->K->x, *z = Z->x;
        double q = 0, qa = 0;
        for (size_t col = 0; col < m->ndof; col++)
            for (SuiteSparse_long p = Kp[col]; p < Kp[col + 1]; p++) {
                size_t i = (size_t)Ki[p];
                double v = Kx[p] * z[i] * z[col] * (i == col ? 1 : 2);
                q += v, qa += fabs(v);
            }
        rigid = qa > 0 && isfinite(q) && fabs(q) < MECH_MODE_TOL * qa;
    }
    cholmod_l_free_dense(&E, &m->c);
    cholmod_l_free_dense(&Zp, &m->c);
    cholmod_l_free_dense(&Z, &m->c);
    return rigid;
}

/* Pivots D_j of the simplicial LDL' factor that are tiny against the
 * diagonal of K mark rigid modes of the skeleton (mechanisms, floating
 * clusters, the free x-translation of the uniaxial case).  Pin each such
 * dof with a spring of its own diagonal size.  A pin on an unloaded rigid
 * mode carries exactly zero force (z^T F = 0); a loaded one would carry
 * the load, which mech_pin_force detects. */
static int pin_rigid_modes(mech_system *m, char *err, size_t errlen)
{
    double dscale = 0;
    size_t npos = 0;
    for (size_t j = 0; j < m->ndof; j++) {
        double kd = kdiag(m, (int64_t)j);
        if (kd > 0)
            dscale += kd, npos++;
    }
    dscale = npos ? dscale / (double)npos : 1;
    for (int round = 0; round < 8; round++) {
        const SuiteSparse_long *Lp = m->L->p, *Perm = m->L->Perm;
        const double *Lx = m->L->x;
        /* an exactly zero pivot stops LDL' at L->minor: pin it, look no further */
        size_t upto = (size_t)m->L->minor < m->ndof ? (size_t)m->L->minor + 1 : m->ndof;
        size_t added = 0, tested = 0;
        for (size_t j = 0; j < upto; j++) {
            int64_t dof = Perm[j];
            double kd = kdiag(m, dof), dj = Lx[Lp[j]];
            if (j + 1 < upto || upto == m->ndof) {
                double scale = kd > 0 ? kd : dscale;
                if (dj > MECH_PIVOT_SUSPECT * scale)
                    continue;
                if (dj > MECH_PIVOT_TOL * scale) {
                    if (tested++ >= MECH_SUSPECTS_MAX)
                        continue;
                    m->pin_suspects++;
                    if (!mech_pivot_is_rigid(m, j))
                        continue;
                    m->pin_suspects_rigid++;
                }
            }
            double kp = kd > 0 ? kd : dscale;
            m->pin_dof = xrealloc(m->pin_dof, (m->npin + 1) * sizeof *m->pin_dof);
            m->pin_k = xrealloc(m->pin_k, (m->npin + 1) * sizeof *m->pin_k);
            m->pin_dof[m->npin] = dof;
            m->pin_k[m->npin] = kp;
            m->npin++;
            added++;
        }
        if (!added)
            return factor_status(m, err, errlen);
        for (size_t p = m->npin - added; p < m->npin; p++)
            ((double *)m->K->x)[mech_sparse_pos(m->K, m->pin_dof[p], m->pin_dof[p])] += m->pin_k[p];
        double t0 = dem_seconds();
        cholmod_l_factorize(m->K, m->L, &m->c);
        m->t_factor += dem_seconds() - t0;
        m->pin_rounds++;
        if (m->c.status < 0)
            return fail(err, errlen, EXIT_SINGULAR, "CHOLMOD factorization failed (status %d)",
                        m->c.status);
    }
    return fail(err, errlen, EXIT_SINGULAR, "could not restrain the rigid modes of the skeleton");
}

static void inverse_perm(mech_system *m)
{
    const SuiteSparse_long *Perm = m->L->Perm;
    for (size_t j = 0; j < m->ndof; j++)
        m->pinv[Perm[j]] = (int64_t)j;
}

/* mech_build's steps, in order. */

/* Copy the material and options, allocate the per-grain and per-spring
 * arrays and start CHOLMOD. */
static int build_start(mech_system *m, const grain_set *g, const bond_set *b,
                       const bond_material *mat, const mech_options *o, char *err, size_t errlen)
{
    const char *bad = bond_material_check(mat);
    if (bad)
        return fail(err, errlen, EXIT_USAGE, "%s", bad);
    if (!(o->ratio > 0) || !isfinite(o->ratio))
        return fail(err, errlen, EXIT_USAGE, "the load ratio must be positive");
    if (!(o->mechanism_tol >= 0 && o->mechanism_tol < 1))
        return fail(err, errlen, EXIT_USAGE, "the mechanism tolerance must be in [0, 1)");
    if (!(o->confinement >= 0 && o->confinement < 1e300))
        return fail(err, errlen, EXIT_USAGE, "the confinement must be >= 0 and finite");
    if (o->sides != SIDES_PLATEN && o->sides != SIDES_MEMBRANE)
        return fail(err, errlen, EXIT_USAGE, "unknown sides %d", o->sides);
    if (!(o->platen_friction >= 0 && o->platen_friction <= 10))
        return fail(err, errlen, EXIT_USAGE, "the platen friction must be in [0, 10]");
    m->mat = *mat;
    m->sides = o->sides;
    m->platen_friction = o->platen_friction;
    m->confinement = o->loading == LOADING_CONFINED ? o->confinement : 0;
    m->loading = o->loading;
    m->ratio = o->ratio;
    m->ordering = o->ordering;
    m->ngrain = g->n;
    m->nbond = b->n;
    m->box_width = g->box_width;
    m->box_height = g->box_height;
    m->gx = g->x, m->gy = g->y, m->gr = g->r;
    size_t ng1 = g->n ? g->n : 1, nb1 = b->n ? b->n : 1;
    m->gstatus = xcalloc(ng1, sizeof *m->gstatus);
    m->gdof = xcalloc(ng1, sizeof *m->gdof);
    m->fractured = xcalloc(ng1, sizeof *m->fractured);
    m->ba = xcalloc(nb1, sizeof *m->ba);
    m->bb = xcalloc(nb1, sizeof *m->bb);
    m->active = xcalloc(nb1, sizeof *m->active);
    m->wall = xcalloc(nb1, sizeof *m->wall);
    m->width = xcalloc(nb1, sizeof *m->width);
    m->kn0 = xcalloc(nb1, sizeof(double));
    m->ks0 = xcalloc(nb1, sizeof(double));
    m->kn = xcalloc(nb1, sizeof(double));
    m->ks = xcalloc(nb1, sizeof(double));
    m->state = xcalloc(nb1, sizeof *m->state);
    m->tension_side = xcalloc(nb1, sizeof *m->tension_side);
    m->shear_failures = xcalloc(nb1, sizeof *m->shear_failures);
    m->nx = xcalloc(nb1, sizeof(double));
    m->ny = xcalloc(nb1, sizeof(double));
    m->cx = xcalloc(nb1, sizeof(double));
    m->cy = xcalloc(nb1, sizeof(double));
    m->sdof = xcalloc(6 * nb1, sizeof *m->sdof);
    m->bn = xcalloc(6 * nb1, sizeof(double));
    m->bs = xcalloc(6 * nb1, sizeof(double));
    m->kr0 = xcalloc(nb1, sizeof(double));
    m->kr = xcalloc(nb1, sizeof(double));
    m->dof_top = m->dof_right = -1;
    cholmod_l_start(&m->c);
    m->c.print = 0;
    m->c.error_handler = NULL;
    return 0;
}

/* The bonds as springs, those of the loading case active, then pruning. */
static void build_springs_and_prune(mech_system *m, const bond_set *b, const mech_options *o)
{
    for (size_t k = 0; k < b->n; k++) {
        m->ba[k] = b->a[k];
        m->bb[k] = b->b[k];
        m->wall[k] = b->b[k] < 0;
        m->width[k] = b->width[k];
        m->active[k] = b->b[k] >= 0 || wall_active(o->loading, o->sides, b->b[k]);
    }
    m->mechanism_tol = o->mechanism_tol;
    prune(m, o->mechanism_tol);
}

/* dofs: kept grains in id order (ux, uy, rot), then the free platens, each
 * with a load-bearing path (bonds to it and to the opposite platen). */
static int number_dofs(mech_system *m, const grain_set *g, const bond_set *b, const mech_options *o,
                       char *err, size_t errlen)
{
    size_t nd = 0;
    for (size_t k = 0; k < g->n; k++) {
        m->gdof[k] = m->gstatus[k] == GRAIN_LOADBEARING ? (int64_t)nd : -1;
        if (m->gdof[k] >= 0)
            nd += 3;
    }
    int top_free = o->loading != LOADING_UNIAXIAL_LATERAL;
    int right_free = o->loading != LOADING_UNIAXIAL_AXIAL && o->sides == SIDES_PLATEN;
    size_t ntop = 0, nright = 0, nbottom = 0, nleft = 0;
    for (size_t k = 0; k < b->n; k++) {
        if (!m->active[k] || b->b[k] >= 0)
            continue;
        ntop += b->b[k] == WALL_TOP;
        nright += b->b[k] == WALL_RIGHT;
        nbottom += b->b[k] == WALL_BOTTOM;
        nleft += b->b[k] == WALL_LEFT;
    }
    if (top_free) {
        if (!ntop || !nbottom)
            return fail(err, errlen, EXIT_COLLAPSE,
                        "no load-bearing path: no load-bearing grain is bonded to the %s platen",
                        ntop ? "bottom" : "top");
        m->dof_top = (int64_t)nd++;
    }
    if (right_free) {
        if (!nright || !nleft)
            return fail(err, errlen, EXIT_COLLAPSE,
                        "no load-bearing path: no load-bearing grain is bonded to the %s platen",
                        nright ? "left" : "right");
        m->dof_right = (int64_t)nd++;
    }
    m->ndof = nd;
    return 0;
}

/* ---- the membrane (assemble --sides membrane; docs/MODEL-boundaries.md) ---- */

/* F (and Fc) without the membrane's forces: zero them at its grains' ux. */
static void membrane_clear(mech_system *m)
{
    for (int s = 0; s < 2; s++)
        for (size_t q = 0; q < m->nmem[s]; q++) {
            int64_t d = m->gdof[m->mem_grain[s][q]];
            m->F[d] = 0;
            if (m->Fc)
                m->Fc[d] = 0;
        }
}

/* The membrane's forces into F and Fc: the pressure times each grain's
 * tributary length, inward (+x on the left side, -x on the right), then
 * the norms and the solve buffer. */
static void membrane_forces(mech_system *m)
{
    size_t nd = m->ndof;
    for (int s = 0; s < 2; s++) {
        double sign = s ? -1 : 1;
        for (size_t q = 0; q < m->nmem[s]; q++) {
            int64_t d = m->gdof[m->mem_grain[s][q]];
            if (m->mem_ramp != 0)
                m->F[d] = sign * m->mem_ramp * m->mem_trib[s][q];
            if (m->Fc && m->mem_held != 0)
                m->Fc[d] = sign * m->mem_held * m->mem_trib[s][q];
        }
    }
    double f2 = 0, c2 = 0;
    for (size_t j = 0; j < nd; j++)
        f2 += m->F[j] * m->F[j], c2 += m->Fc ? m->Fc[j] * m->Fc[j] : 0;
    m->Fnorm = sqrt(f2);
    m->Fcnorm = sqrt(c2);
    if (m->B)
        memcpy(m->B->x, m->F, nd * sizeof(double));
    m->have_u0 = m->have_u0c = 0;
    m->npend = 0;
}

dem_status mech_membrane_update(mech_system *m, const double *x, const double *y, double yhi,
                                char *err, size_t errlen)
{
    if (m->sides != SIDES_MEMBRANE)
        return DEM_OK;
    size_t ng = m->ngrain, ng1 = ng ? ng : 1;
    unsigned char *use = xcalloc(ng1, 1);
    for (size_t g = 0; g < ng; g++)
        use[g] = m->gdof[g] >= 0;
    membrane_clear(m);
    for (int s = 0; s < 2; s++) {
        if (!m->mem_grain[s]) {
            m->mem_grain[s] = xcalloc(ng1, sizeof *m->mem_grain[s]);
            m->mem_trib[s] = xcalloc(ng1, sizeof *m->mem_trib[s]);
        }
        m->nmem[s] = boundary_membrane(x, y, m->gr, use, ng, 0, yhi, s, m->mem_grain[s],
                                       m->mem_trib[s]);
    }
    free(use);
    if (!m->nmem[0] || !m->nmem[1])
        return fail(err, errlen, EXIT_COLLAPSE, "the membrane touches no load-bearing grain on "
                    "the %s side", m->nmem[0] ? "right" : "left");
    if (!m->gauge_left) {
        m->gauge_left = xcalloc(ng1 + 1, sizeof *m->gauge_left);
        m->gauge_right = xcalloc(ng1 + 1, sizeof *m->gauge_right);
    }
    m->have_lateral_gauge = 1;
    memcpy(m->gauge_left, m->mem_grain[0], m->nmem[0] * sizeof *m->gauge_left);
    memcpy(m->gauge_right, m->mem_grain[1], m->nmem[1] * sizeof *m->gauge_right);
    m->gauge_left[m->nmem[0]] = m->gauge_right[m->nmem[1]] = -1;
    membrane_forces(m);
    return DEM_OK;
}

void mech_membrane_stats(const mech_system *m, long *grains, double *length)
{
    *grains = 0, *length = 0;
    if (m->sides != SIDES_MEMBRANE)
        return;
    *grains = (long)(m->nmem[0] + m->nmem[1]);
    const double *f = m->mem_ramp != 0 ? m->F : m->Fc;
    double p = m->mem_ramp != 0 ? m->mem_ramp : m->mem_held;
    if (!f || p == 0)
        return;
    double sum = 0;
    for (size_t q = 0; q < m->nmem[1]; q++)
        sum -= f[m->gdof[m->mem_grain[1][q]]];
    *length = sum / p;
}

/* The unit load with a membrane: the axial force on the top platen as
 * with platens, the lateral stress as the membrane's pressure (biaxial:
 * 1 / (ratio W) per unit lambda; hydrostatic 1 / W; uniaxial-lateral:
 * 1 / H, the load factor the lateral force; uniaxial-axial: none, the
 * membrane the lateral gauge; confined: the confinement held on both). */
static void membrane_unit_load(mech_system *m, const mech_options *o)
{
    double W = m->box_width, H = m->box_height;
    m->mem_ramp = m->mem_held = 0;
    if (m->dof_top >= 0)
        m->F[m->dof_top] = -1;
    if (o->loading == LOADING_BIAXIAL)
        m->mem_ramp = 1 / (m->ratio * W);
    else if (o->loading == LOADING_HYDROSTATIC)
        m->mem_ramp = 1 / W;
    else if (o->loading == LOADING_UNIAXIAL_LATERAL)
        m->mem_ramp = 1 / H;
    if (o->loading == LOADING_CONFINED) {
        m->Fc = xcalloc(m->ndof ? m->ndof : 1, sizeof *m->Fc);
        m->Fc[m->dof_top] = o->confinement != 0 ? -o->confinement * W : 0;
        m->held_axial = m->held_lateral = m->mem_held = o->confinement;
        m->ramp_axial = 1, m->ramp_lateral = 0;
    }
}

/* Unit load pattern (load factor = axial force P, or the lateral force
 * for uniaxial-lateral).  Biaxial: lateral force P H / (ratio W), so
 * axial stress P / W over lateral stress is the ratio. */
static void unit_load(mech_system *m, const mech_options *o)
{
    size_t nd = m->ndof;
    m->F = xcalloc(nd, sizeof *m->F);
    if (m->sides == SIDES_MEMBRANE) {
        membrane_unit_load(m, o);
        return;
    }
    if (o->loading == LOADING_BIAXIAL) {
        m->F[m->dof_top] = -1;
        m->F[m->dof_right] = -m->box_height / (m->ratio * m->box_width);
    } else if (o->loading == LOADING_HYDROSTATIC) { /* the biaxial case at ratio 1 */
        m->F[m->dof_top] = -1;
        m->F[m->dof_right] = -m->box_height / m->box_width;
    } else if (o->loading == LOADING_CONFINED) {
        /* ramped: the axial force; held: the confinement on both platens */
        char err[64];
        m->F[m->dof_top] = -1;
        m->Fc = xcalloc(nd, sizeof *m->Fc);
        mech_set_affine_load(m, o->confinement, o->confinement, 1, 0, err, sizeof err);
    } else if (o->loading == LOADING_UNIAXIAL_AXIAL) {
        m->F[m->dof_top] = -1;
    } else {
        m->F[m->dof_right] = -1;
    }
    double f2 = 0;
    for (size_t j = 0; j < nd; j++)
        f2 += m->F[j] * m->F[j];
    m->Fnorm = sqrt(f2);
}

/* Lateral strain gauge of the uniaxial-axial case: the grains bonded to
 * the (inactive) side walls, else the extreme load-bearing grains. */
static void lateral_gauge(mech_system *m, const grain_set *g, const bond_set *b)
{
    size_t ng1 = g->n ? g->n : 1;
    m->have_lateral_gauge = 1;
    m->gauge_left = xcalloc(ng1 + 1, sizeof *m->gauge_left);
    m->gauge_right = xcalloc(ng1 + 1, sizeof *m->gauge_right);
    size_t nl = 0, nr = 0;
    for (size_t k = 0; k < b->n; k++) {
        int64_t a = b->a[k];
        if (m->gdof[a] < 0)
            continue;
        if (b->b[k] == WALL_LEFT)
            m->gauge_left[nl++] = a;
        else if (b->b[k] == WALL_RIGHT)
            m->gauge_right[nr++] = a;
    }
    int64_t gl = -1, gr = -1;
    for (size_t k = 0; k < g->n; k++) {
        if (m->gdof[k] < 0)
            continue;
        if (gl < 0 || g->x[k] - g->r[k] < g->x[gl] - g->r[gl])
            gl = (int64_t)k;
        if (gr < 0 || g->x[k] + g->r[k] > g->x[gr] + g->r[gr])
            gr = (int64_t)k;
    }
    if (!nl)
        m->gauge_left[nl++] = gl;
    if (!nr)
        m->gauge_right[nr++] = gr;
    m->gauge_left[nl] = m->gauge_right[nr] = -1;
}

/* K = TM^T KM TM (Eq. 5) as triplets; every structural entry is kept,
 * even where it is zero now, so degraded bonds keep their place in the
 * pattern and the analysis stays valid. */
static int assemble_K(mech_system *m, char *err, size_t errlen)
{
    size_t nd = m->ndof;
    size_t nt = nd;
    for (size_t k = 0; k < m->nbond; k++)
        nt += 21;
    cholmod_triplet *T = cholmod_l_allocate_triplet(nd, nd, nt, 1, CHOLMOD_REAL, &m->c);
    if (!T)
        return fail(err, errlen, EXIT_DATA, "out of memory assembling K (%zu dofs)", nd);
    SuiteSparse_long *Ti = T->i, *Tj = T->j;
    double *Tx = T->x;
    size_t t = 0;
    for (size_t j = 0; j < nd; j++)
        Ti[t] = Tj[t] = (SuiteSparse_long)j, Tx[t++] = 0;
    for (size_t k = 0; k < m->nbond; k++) {
        const int64_t *d = m->sdof + 6 * k;
        const double *bn = m->bn + 6 * k, *bs = m->bs + 6 * k;
        for (int p = 0; p < 6; p++) {
            if (d[p] < 0)
                continue;
            for (int q = 0; q < 6; q++) {
                if (d[q] < 0 || d[p] > d[q])
                    continue;
                Ti[t] = d[p], Tj[t] = d[q];
                Tx[t++] = m->kn[k] * bn[p] * bn[q] + m->ks[k] * bs[p] * bs[q];
            }
        }
    }
    T->nnz = t;
    m->K = cholmod_l_triplet_to_sparse(T, t, &m->c);
    cholmod_l_free_triplet(&T, &m->c);
    if (!m->K)
        return fail(err, errlen, EXIT_DATA, "out of memory assembling K (%zu dofs)", nd);
    return 0;
}

/* The rotational springs (--bending) added to K's values (the pattern of
 * a grain-grain spring already holds both rotation dofs). */
static int add_bending_K(mech_system *m)
{
    for (size_t k = 0; k < m->nbond; k++)
        if (m->active[k] && m->kr[k] != 0)
            add_bending_values(m, k, m->kr[k]);
    return 0;
}

/* The pins known from an earlier build, added to K's diagonal. */
static int add_known_pins(mech_system *m, const mech_options *o, char *err, size_t errlen)
{
    size_t nd = m->ndof;
    for (size_t p = 0; p < o->npin; p++) {
        if (o->pin_dof[p] < 0 || (size_t)o->pin_dof[p] >= nd)
            return fail(err, errlen, EXIT_DATA,
                        "pin %zu: dof %lld is not one of the %zu dofs: the stream changed after "
                        "assemble (rerun assemble)",
                        p, (long long)o->pin_dof[p], nd);
        m->pin_dof = xrealloc(m->pin_dof, (m->npin + 1) * sizeof *m->pin_dof);
        m->pin_k = xrealloc(m->pin_k, (m->npin + 1) * sizeof *m->pin_k);
        m->pin_dof[m->npin] = o->pin_dof[p];
        m->pin_k[m->npin] = o->pin_k[p];
        m->npin++;
        ((double *)m->K->x)[mech_sparse_pos(m->K, o->pin_dof[p], o->pin_dof[p])] += o->pin_k[p];
    }
    return 0;
}

/* The CHOLMOD analysis (fill-reducing ordering, symbolic factor). */
static int analyze_K(mech_system *m, char *err, size_t errlen)
{
    set_ordering(m);
    double t0 = dem_seconds();
    m->L = cholmod_l_analyze(m->K, &m->c);
    if (!m->L)
        return fail(err, errlen, m->c.status == CHOLMOD_NOT_INSTALLED ? EXIT_USAGE : EXIT_DATA,
                    "CHOLMOD analysis failed (status %d%s)", m->c.status,
                    m->c.status == CHOLMOD_NOT_INSTALLED ? ": ordering not installed" : "");
    m->t_analyze = dem_seconds() - t0;
    m->t_factor += m->t_analyze;
    m->analyze_lnz = m->c.lnz;
    m->analyze_flops = m->c.fl;
    m->analyze_ordering = m->L->ordering;
    return 0;
}

/* The first factorization (LDL' even if some rigid mode makes a pivot ~0),
 * the pins of the unloaded rigid modes, the factor's rcond, the solve's
 * right-hand side. */
static int first_factor(mech_system *m, char *err, size_t errlen)
{
    size_t nd = m->ndof;
    m->pinv = xcalloc(nd ? nd : 1, sizeof *m->pinv);
    double t0 = dem_seconds();
    cholmod_l_factorize(m->K, m->L, &m->c);
    m->t_first_factor = dem_seconds() - t0;
    m->t_factor += m->t_first_factor;
    if (m->c.status < 0)
        return fail(err, errlen, EXIT_SINGULAR, "CHOLMOD factorization failed (status %d)",
                    m->c.status);
    int st = pin_rigid_modes(m, err, errlen);
    if (st)
        return st;
    m->rcond = m->rcond_fresh = m->rcond_min = cholmod_l_rcond(m->L, &m->c);
    m->rcond_at_updown = m->updown_calls;
    m->refactorizations = 0;
    inverse_perm(m);
    m->B = cholmod_l_zeros(nd, 1, CHOLMOD_REAL, &m->c);
    memcpy(m->B->x, m->F, nd * sizeof(double));
    return 0;
}

dem_status mech_build(mech_system *m, const grain_set *g, const bond_set *b, const bond_material *mat,
                      const mech_options *o, char *err, size_t errlen)
{
    memset(m, 0, sizeof *m);
    int st = build_start(m, g, b, mat, o, err, errlen);
    if (st)
        return st;
    build_springs_and_prune(m, b, o);
    if ((st = number_dofs(m, g, b, o, err, errlen)))
        return st;
    for (size_t k = 0; k < b->n; k++)
        if ((st = spring_geometry(m, k, b, err, errlen)))
            return st;
    unit_load(m, o);
    if (m->sides == SIDES_MEMBRANE) {
        if ((st = mech_membrane_update(m, g->x, g->y, g->box_height, err, errlen)))
            return st;
    } else if (o->loading == LOADING_UNIAXIAL_AXIAL) {
        lateral_gauge(m, g, b);
    }
    if ((st = assemble_K(m, err, errlen)) || (st = add_bending_K(m)) ||
        (st = add_known_pins(m, o, err, errlen)) ||
        (st = analyze_K(m, err, errlen)) || (st = first_factor(m, err, errlen)))
        return st;
    return 0;
}

void mech_print_build_stats(FILE *f, const mech_system *m)
{
    size_t active = 0;
    for (size_t k = 0; k < m->nbond; k++)
        active += (size_t)m->active[k];
    stat_fint(f, "grains", (long long)m->ngrain);
    stat_fint(f, "bonds", (long long)m->nbond);
    stat_fint(f, "active_bonds", (long long)active);
    stat_fint(f, "dofs", (long long)m->ndof);
    stat_fint(f, "rattlers", (long long)m->nrattler);
    stat_fint(f, "mechanisms", (long long)m->nmechanism);
    stat_fint(f, "mechanisms_conditioning", (long long)m->nmechanism_conditioning);
    stat_fint(f, "mechanisms_linkage", (long long)m->nmechanism_linkage);
    stat_fint(f, "pins", (long long)m->npin);
    stat_fint(f, "nnz_K", (long long)((const SuiteSparse_long *)m->K->p)[m->ndof]);
    stat_fdouble(f, "rcond", m->rcond);
    stat_fstr(f, "ordering", m->analyze_ordering == CHOLMOD_METIS ? "metis"
                             : m->analyze_ordering == CHOLMOD_AMD ? "amd" : "other");
    stat_fdouble(f, "factor_nnz", m->analyze_lnz);
    stat_fdouble(f, "factor_flops", m->analyze_flops);
    stat_fdouble(f, "seconds_analyze", m->t_analyze);
    stat_fdouble(f, "seconds_first_factor", m->t_first_factor);
    stat_fint(f, "pin_rounds", m->pin_rounds);
    stat_fint(f, "pin_suspects", m->pin_suspects);
    stat_fint(f, "pin_suspects_rigid", m->pin_suspects_rigid);
    stat_fdouble(f, "seconds_factor", m->t_factor);
}

void mech_free(mech_system *m)
{
    if (m->K)
        cholmod_l_free_sparse(&m->K, &m->c);
    if (m->L)
        cholmod_l_free_factor(&m->L, &m->c);
    if (m->X)
        cholmod_l_free_dense(&m->X, &m->c);
    if (m->B)
        cholmod_l_free_dense(&m->B, &m->c);
    if (m->Y)
        cholmod_l_free_dense(&m->Y, &m->c);
    if (m->E)
        cholmod_l_free_dense(&m->E, &m->c);
    cholmod_dense **cd[] = {&m->Rc, &m->Zc, &m->Xc, &m->Yc, &m->Ec, &m->Y2, &m->E2,
                            &m->B2, &m->X2, &m->Y2s, &m->E2s, &m->Z2c, &m->X2c, &m->Y2c,
                            &m->E2c, &m->Zc2};
    for (size_t i = 0; i < sizeof cd / sizeof *cd; i++)
        if (*cd[i])
            cholmod_l_free_dense(cd[i], &m->c);
    if (m->Bset)
        cholmod_l_free_sparse(&m->Bset, &m->c);
    if (m->Xset)
        cholmod_l_free_sparse(&m->Xset, &m->c);
    cholmod_l_finish(&m->c);
    free(m->u0), free(m->pend_k), free(m->pend_dkn), free(m->pend_dks), free(m->cmark);
    free(m->pend_dkr), free(m->kr0), free(m->kr);
    free(m->gstatus), free(m->gdof), free(m->fractured);
    free(m->ba), free(m->bb), free(m->active), free(m->wall), free(m->width);
    free(m->kn0), free(m->ks0), free(m->kn), free(m->ks), free(m->state);
    free(m->tension_side), free(m->shear_failures), free(m->nx), free(m->ny);
    free(m->cx), free(m->cy);
    free(m->sdof), free(m->bn), free(m->bs), free(m->F), free(m->Fc), free(m->u0c);
    free(m->mem_grain[0]), free(m->mem_grain[1]), free(m->mem_trib[0]), free(m->mem_trib[1]);
    free(m->gauge_left), free(m->gauge_right), free(m->pin_dof), free(m->pin_k), free(m->pinv);
    memset(m, 0, sizeof *m);
}

void mech_spring_disp(const mech_system *m, size_t k, const double *u, double *dn, double *ds)
{
    const int64_t *d = m->sdof + 6 * k;
    const double *bn = m->bn + 6 * k, *bs = m->bs + 6 * k;
    double n = 0, s = 0;
    for (int p = 0; p < 6; p++) {
        if (d[p] < 0)
            continue;
        n += bn[p] * u[d[p]];
        s += bs[p] * u[d[p]];
    }
    *dn = n;
    *ds = s;
}

/* Is bond_load_factor_affine(s0, t0, s1, t1, wall, lo) surely above
 * lambda = c?  The distance past the envelope of Fig. 6, g = |tau| -
 * h(sigma) (h = Cs (1 - sigma/Ct) for sigma > 0, Cs + mu (-sigma) below;
 * a wall bond: sigma - Ct), is convex in lambda on each side of sigma = 0
 * (|tau| convex, h linear), so it stays below 0 on [lo, c] when it does
 * at lo, at c and at the crossing of sigma = 0 between them.  Those are
 * checked with a margin of 1e-9 of the terms' size against rounding. */
int mech_envelope_clear(const bond_material *mat, double s0, double t0, double s1, double t1,
                        int wall, double lo, double c)
{
    if (!(c > lo) || !(c < INFINITY))
        return 0;
    double at[3] = {lo, c, 0};
    int n = 2;
    if (s1 != 0 && -s0 / s1 > lo && -s0 / s1 < c)
        at[n++] = -s0 / s1;
    double fs = mat->friction_slope, tol = 1e-9 * (mat->Cs + mat->Ct);
    for (int i = 0; i < n; i++) {
        double sg = s0 + at[i] * s1, ta = fabs(t0 + at[i] * t1), g;
        if (wall)
            g = sg - mat->Ct;
        else
            g = ta - (sg > 0 ? mat->Cs - mat->Cs * sg / mat->Ct : mat->Cs - fs * sg);
        if (!(g < -tol * (1 + fabs(sg) + ta)))
            return 0;
    }
    return 1;
}

void mech_spring_disp_pair(const mech_system *m, size_t k, const double *u, const double *uc,
                           double *dn, double *ds, double *dnc, double *dsc)
{
    const int64_t *d = m->sdof + 6 * k;
    const double *bn = m->bn + 6 * k, *bs = m->bs + 6 * k;
    double n = 0, s = 0, nc = 0, sc = 0;
    for (int p = 0; p < 6; p++) {
        if (d[p] < 0)
            continue;
        n += bn[p] * u[d[p]];
        s += bs[p] * u[d[p]];
        nc += bn[p] * uc[d[p]];
        sc += bs[p] * uc[d[p]];
    }
    *dn = n, *ds = s, *dnc = nc, *dsc = sc;
}

/* One cholmod_updown call: L L' +/- C C' with the columns of C given as
 * scale^2 times the coefficient vectors (rows permuted into the factor's
 * order with the inverse of L->Perm, as cholmod_submatrix(C, L->Perm)
 * would; each column sorted). */

/* Apply the update (update 1) or downdate (0) of the columns C to K's
 * factor, and free C.  0, or EXIT_SINGULAR with a message. */
static int updown_apply(mech_system *m, int update, cholmod_sparse *C, char *err, size_t errlen)
{
    int ok = cholmod_l_updown(update, C, m->L, &m->c);
    cholmod_l_free_sparse(&C, &m->c);
    m->updown_calls++;
    if (!ok || m->c.status < 0)
        return fail(err, errlen, EXIT_SINGULAR, "CHOLMOD update/downdate failed (status %d)",
                    m->c.status);
    return 0;
}

/* Append the column sc vec of a spring's 6 local dofs d (rows in the
 * factor's order, sorted) to C's arrays from entry nz, the column starting
 * at start; the new nz. */
static SuiteSparse_long column_append(const mech_system *m, const int64_t *d, double sc,
                                      const double *vec, SuiteSparse_long start,
                                      SuiteSparse_long nz, SuiteSparse_long *Ci, double *Cx)
{
    for (int p = 0; p < 6; p++) {
        if (d[p] < 0)
            continue;
        SuiteSparse_long r = m->pinv[d[p]];
        SuiteSparse_long q = nz++;
        while (q > start && Ci[q - 1] > r) { /* insertion sort */
            Ci[q] = Ci[q - 1];
            Cx[q] = Cx[q - 1];
            q--;
        }
        Ci[q] = r;
        Cx[q] = sc * vec[p];
    }
    return nz;
}

static int updown(mech_system *m, size_t k, int update, const double *scale2,
                  const double *const *vec, int ncol, char *err, size_t errlen)
{
    const int64_t *d = m->sdof + 6 * k;
    cholmod_sparse *C = cholmod_l_allocate_sparse(m->ndof, (size_t)ncol, 6 * (size_t)ncol, 1, 1,
                                                  0, CHOLMOD_REAL, &m->c);
    if (!C)
        return fail(err, errlen, EXIT_DATA, "out of memory in the factor update");
    SuiteSparse_long *Cp = C->p, *Ci = C->i;
    double *Cx = C->x;
    SuiteSparse_long nz = 0;
    for (int col = 0; col < ncol; col++) {
        Cp[col] = nz;
        double sc = sqrt(scale2[col]);
        nz = column_append(m, d, sc, vec[col], Cp[col], nz, Ci, Cx);
    }
    Cp[ncol] = nz;
    return updown_apply(m, update, C, err, errlen);
}

dem_status mech_set_spring(mech_system *m, size_t k, double kn, double ks, int update, char *err,
                           size_t errlen)
{
    return mech_set_spring_kr(m, k, kn, ks, m->kr[k], update, err, errlen);
}

/* Record a stiffness change of spring k as pending (the correction solve's
 * low-rank term), when the system keeps a base solution u0. */
static void pend_push(mech_system *m, size_t k, double dkn, double dks, double dkr)
{
    if (!m->have_u0)
        return;
    if (m->npend == m->pend_cap) {
        m->pend_cap = m->pend_cap ? 2 * m->pend_cap : 16;
        m->pend_k = xrealloc(m->pend_k, m->pend_cap * sizeof *m->pend_k);
        m->pend_dkn = xrealloc(m->pend_dkn, m->pend_cap * sizeof *m->pend_dkn);
        m->pend_dks = xrealloc(m->pend_dks, m->pend_cap * sizeof *m->pend_dks);
        m->pend_dkr = xrealloc(m->pend_dkr, m->pend_cap * sizeof *m->pend_dkr);
    }
    m->pend_k[m->npend] = k, m->pend_dkn[m->npend] = dkn, m->pend_dks[m->npend] = dks;
    m->pend_dkr[m->npend] = dkr;
    m->npend++;
}

dem_status mech_set_spring_kr(mech_system *m, size_t k, double kn, double ks, double kr,
                              int update, char *err, size_t errlen)
{
    double dkn = kn - m->kn[k], dks = ks - m->ks[k], dkr = kr - m->kr[k];
    m->kn[k] = kn;
    m->ks[k] = ks;
    m->kr[k] = kr;
    if (!m->active[k] || (dkn == 0 && dks == 0 && dkr == 0))
        return 0;
    double t0 = dem_seconds();
    pend_push(m, k, dkn, dks, dkr);
    add_spring_values(m, k, dkn, dks);
    add_bending_values(m, k, dkr);
    if (!update || m->stale) {
        m->stale = 1;
        m->t_update += dem_seconds() - t0;
        return 0;
    }
    /* K_new = K + dkn bn bn' + dks bs bs': decreases as one downdate,
     * increases as one update */
    double s2[3];
    const double *v[3];
    int nc = 0, st = 0;
    if (dkn < 0)
        s2[nc] = -dkn, v[nc++] = m->bn + 6 * k;
    if (dks < 0)
        s2[nc] = -dks, v[nc++] = m->bs + 6 * k;
    if (dkr < 0)
        s2[nc] = -dkr, v[nc++] = bend_br;
    if (nc)
        st = updown(m, k, 0, s2, v, nc, err, errlen);
    nc = 0;
    if (!st && dkn > 0)
        s2[nc] = dkn, v[nc++] = m->bn + 6 * k;
    if (!st && dks > 0)
        s2[nc] = dks, v[nc++] = m->bs + 6 * k;
    if (!st && dkr > 0)
        s2[nc] = dkr, v[nc++] = bend_br;
    if (!st && nc)
        st = updown(m, k, 1, s2, v, nc, err, errlen);
    m->updates++;
    m->t_update += dem_seconds() - t0;
    return st;
}

/* One cholmod_updown call for many springs: L L' + C C' (update) or
 * L L' - C C' with a column sqrt(|dk|) b for each entry of the list whose
 * change dk has that sign (rows in the factor's order, each column sorted,
 * as updown does for one spring).  CHOLMOD takes the columns up to 8 at a
 * time along the union of their paths: one traversal for a pass of the
 * slip loop instead of one per spring. */
static int updown_many(mech_system *m, int update, size_t n, const size_t *bond,
                       const double *dkn, const double *dks, char *err, size_t errlen)
{
    size_t ncol = 0;
    for (size_t i = 0; i < n; i++)
        ncol += (update ? dkn[i] > 0 : dkn[i] < 0) + (update ? dks[i] > 0 : dks[i] < 0);
    if (!ncol)
        return 0;
    cholmod_sparse *C = cholmod_l_allocate_sparse(m->ndof, ncol, 6 * ncol, 1, 1, 0, CHOLMOD_REAL,
                                                  &m->c);
    if (!C)
        return fail(err, errlen, EXIT_DATA, "out of memory in the factor update");
    SuiteSparse_long *Cp = C->p, *Ci = C->i;
    double *Cx = C->x;
    SuiteSparse_long nz = 0;
    size_t col = 0;
    for (size_t i = 0; i < n; i++) {
        const int64_t *d = m->sdof + 6 * bond[i];
        for (int w = 0; w < 2; w++) {
            double dk = w ? dks[i] : dkn[i];
            if (!(update ? dk > 0 : dk < 0))
                continue;
            const double *vec = (w ? m->bs : m->bn) + 6 * bond[i];
            double sc = sqrt(fabs(dk));
            Cp[col] = nz;
            nz = column_append(m, d, sc, vec, Cp[col], nz, Ci, Cx);
            col++;
        }
    }
    Cp[ncol] = nz;
    return updown_apply(m, update, C, err, errlen);
}

dem_status mech_set_springs(mech_system *m, size_t n, const size_t *bond, const double *kn,
                            const double *ks, int update, char *err, size_t errlen)
{
    double t0 = dem_seconds();
    double *dkn = xmalloc_array(n ? n : 1, sizeof *dkn), *dks = xmalloc_array(n ? n : 1, sizeof *dks);
    size_t *kept = xmalloc_array(n ? n : 1, sizeof *kept), nk = 0;
    for (size_t i = 0; i < n; i++) {
        size_t k = bond[i];
        double a = kn[i] - m->kn[k], b = ks[i] - m->ks[k];
        m->kn[k] = kn[i];
        m->ks[k] = ks[i];
        if (!m->active[k] || (a == 0 && b == 0))
            continue;
        pend_push(m, k, a, b, 0);
        add_spring_values(m, k, a, b);
        kept[nk] = k, dkn[nk] = a, dks[nk] = b, nk++;
    }
    int st = 0;
    if (nk && (!update || m->stale)) {
        m->stale = 1;
    } else if (nk) {
        /* increases first: K plus them is positive definite whenever the
         * old K is, so only the last call can meet the new K's pivots */
        st = updown_many(m, 1, nk, kept, dkn, dks, err, errlen);
        if (!st)
            st = updown_many(m, 0, nk, kept, dkn, dks, err, errlen);
        m->updates += (long)nk;
    }
    free(dkn), free(dks), free(kept);
    m->t_update += dem_seconds() - t0;
    return st;
}

/* r = F - K u with K applied spring by spring (Eq. 5 from kn, ks and the
 * pins), not from the maintained values of K, so the residual measures the
 * model's equilibrium, drift of K's values included.  With abs, r is
 * |B'| |KM| |B| |u| + |F| instead (the rounding scale). */
static void spring_residual_rhs(const mech_system *m, const double *F, const double *u, double *r,
                                int abs)
{
    size_t n = m->ndof;
    for (size_t j = 0; j < n; j++)
        r[j] = abs ? fabs(F[j]) : F[j];
    for (size_t k = 0; k < m->nbond; k++) {
        if (!m->active[k])
            continue;
        const int64_t *d = m->sdof + 6 * k;
        const double *bn = m->bn + 6 * k, *bs = m->bs + 6 * k;
        double dn = 0, ds = 0;
        for (int p = 0; p < 6; p++) {
            if (d[p] < 0)
                continue;
            dn += (abs ? fabs(bn[p] * u[d[p]]) : bn[p] * u[d[p]]);
            ds += (abs ? fabs(bs[p] * u[d[p]]) : bs[p] * u[d[p]]);
        }
        double fn = m->kn[k] * dn, fs = m->ks[k] * ds;
        for (int p = 0; p < 6; p++) {
            if (d[p] < 0)
                continue;
            if (abs)
                r[d[p]] += fabs(bn[p]) * fn + fabs(bs[p]) * fs;
            else
                r[d[p]] -= bn[p] * fn + bs[p] * fs;
        }
        if (m->kr[k] != 0 && d[2] >= 0 && d[5] >= 0) { /* --bending: the moment */
            double mo = abs ? m->kr[k] * (fabs(u[d[2]]) + fabs(u[d[5]]))
                            : m->kr[k] * (u[d[5]] - u[d[2]]);
            r[d[2]] += mo;
            r[d[5]] += abs ? mo : -mo;
        }
    }
    for (size_t p = 0; p < m->npin; p++) {
        double f = m->pin_k[p] * u[m->pin_dof[p]];
        if (abs)
            r[m->pin_dof[p]] += fabs(f);
        else
            r[m->pin_dof[p]] -= f;
    }
}

static double norm2(const double *r, size_t n)
{
    double s = 0;
    for (size_t j = 0; j < n; j++)
        s += r[j] * r[j];
    return sqrt(s);
}

double mech_residual_rhs(mech_system *m, const double *rhs, double rhsnorm, const double *u)
{
    size_t n = m->ndof;
    double *r = xmalloc_array(n, sizeof *r);
    spring_residual_rhs(m, rhs, u, r, 0);
    double s = norm2(r, n);
    free(r);
    return rhsnorm > 0 ? s / rhsnorm : s;
}

double mech_residual(mech_system *m, const double *u)
{
    return mech_residual_rhs(m, m->F, m->Fnorm, u);
}

static void remember_solution(mech_system *m, const double *u)
{
    if (m->correction_tol <= 0)
        return;
    if (!m->u0)
        m->u0 = xmalloc_array(m->ndof, sizeof *m->u0);
    memcpy(m->u0, u, m->ndof * sizeof *u);
    m->have_u0 = 1;
    m->npend = 0;
}

static int correction_forward(mech_system *m, const double *u0, double *zcol);

/* u = u0 + K^-1 r, r = F - K u0 = -sum over the pending changes of
 * b (dk b'u0) (normal and shear parts), nonzero only at their dofs.  In
 * the factor's order: P r is sparse, L y = P r visits only the elimination
 * tree above its rows (cholmod_solve2 with Bset), then D L' z = y (dense)
 * and u = u0 + P' z.  0 when accepted (finite, residual <= correction_tol),
 * else 1: the caller solves in full. */
static int correction_solve_rhs(mech_system *m, const double *F, double Fnorm, const double *u0,
                                double *u, double *resid)
{
    size_t n = m->ndof;
    double t0 = dem_seconds();
    cholmod_common *c = &m->c;
    /* y = L^-1 P r on the elimination tree of the changed rows, into Zc */
    if (correction_forward(m, u0, NULL)) {
        m->t_solve += dem_seconds() - t0;
        return 1;
    }
    double *Z = m->Zc->x;
    const SuiteSparse_long *Xi = m->Xset->i, *Xp = m->Xset->p;
    int ok = cholmod_l_solve2(CHOLMOD_DLt, m->L, m->Zc, NULL, &m->X, NULL, &m->Yc, &m->Ec, c);
    for (SuiteSparse_long a = Xp[0]; a < Xp[1]; a++)
        Z[Xi[a]] = 0;
    if (!ok) {
        m->t_solve += dem_seconds() - t0;
        return 1;
    }
    const double *z = m->X->x;
    const SuiteSparse_long *Perm = m->L->Perm;
    int finite = 1;
    for (size_t i = 0; i < n; i++) {
        size_t j = (size_t)Perm[i];
        u[j] = u0[j] + z[i];
        finite &= isfinite(u[j]) != 0;
    }
    m->t_solve += dem_seconds() - t0;
    if (!finite)
        return 1;
    *resid = mech_residual_rhs(m, F, Fnorm, u);
    if (!(*resid <= m->correction_tol))
        return 1;
    m->corrections++;
    return 0;
}

static int correction_solve(mech_system *m, double *u, double *resid)
{
    return correction_solve_rhs(m, m->F, m->Fnorm, m->u0, u, resid);
}

dem_status mech_solve(mech_system *m, double *u, double *resid, char *err, size_t errlen)
{
    if (m->stale) {
        int st = mech_refactor(m, err, errlen);
        if (st)
            return st;
    }
    if (m->correction_tol > 0 && m->have_u0 && m->npend > 0 && m->npend <= MECH_CORRECTION_MAX) {
        int st = correction_solve(m, u, resid);
        if (st == 0) {
            remember_solution(m, u);
            return 0;
        }
        m->correction_fallbacks++;
    }
    double t0 = dem_seconds();
    if (!cholmod_l_solve2(CHOLMOD_A, m->L, m->B, NULL, &m->X, NULL, &m->Y, &m->E, &m->c))
        return fail(err, errlen, EXIT_SINGULAR, "CHOLMOD solve failed (status %d)", m->c.status);
    const double *x = m->X->x;
    for (size_t j = 0; j < m->ndof; j++) {
        if (!isfinite(x[j]))
            return fail(err, errlen, EXIT_SINGULAR,
                        "the solution is not finite: the stiffness matrix is singular");
        u[j] = x[j];
    }
    m->t_solve += dem_seconds() - t0;
    *resid = mech_residual(m, u);
    remember_solution(m, u);
    return 0;
}

static dem_status refine_rhs(mech_system *m, int which, double *u, double *resid, double tol,
                             int max_steps, char *err, size_t errlen);

dem_status mech_set_affine_load(mech_system *m, double sa, double sl, double da, double dl,
                                char *err, size_t errlen)
{
    if (m->dof_top < 0 || (m->dof_right < 0 && m->sides == SIDES_PLATEN) ||
        (m->sides == SIDES_MEMBRANE && !mech_loading_both_platens(m->loading)))
        return fail(err, errlen, EXIT_USAGE,
                    "a non-proportional load needs both platens free (loading biaxial, "
                    "hydrostatic or confined, not %s)", mech_loading_name(m->loading));
    if (!isfinite(sa) || !isfinite(sl) || !isfinite(da) || !isfinite(dl) || (da == 0 && dl == 0))
        return fail(err, errlen, EXIT_USAGE, "bad non-proportional load (%g, %g) + lambda (%g, %g)",
                    sa, sl, da, dl);
    size_t nd = m->ndof;
    if (!m->Fc)
        m->Fc = xcalloc(nd ? nd : 1, sizeof *m->Fc);
    double W = m->box_width, H = m->box_height;
    memset(m->F, 0, nd * sizeof *m->F);
    memset(m->Fc, 0, nd * sizeof *m->Fc);
    if (m->sides == SIDES_MEMBRANE) { /* the lateral stresses as the membrane's pressure */
        m->F[m->dof_top] = da != 0 ? -da : 0;
        m->Fc[m->dof_top] = sa != 0 ? -sa * W : 0;
        m->mem_ramp = dl / W, m->mem_held = sl;
        m->held_axial = sa, m->held_lateral = sl, m->ramp_axial = da, m->ramp_lateral = dl;
        membrane_forces(m);
        return 0;
    }
    /* (no negative zeros: a zero entry stays +0) */
    m->F[m->dof_top] = da != 0 ? -da : 0;
    m->F[m->dof_right] = dl != 0 ? -dl * H / W : 0;
    m->Fc[m->dof_top] = sa != 0 ? -sa * W : 0;
    m->Fc[m->dof_right] = sl != 0 ? -sl * H : 0;
    m->held_axial = sa, m->held_lateral = sl, m->ramp_axial = da, m->ramp_lateral = dl;
    double f2 = 0, c2 = 0;
    for (size_t j = 0; j < nd; j++)
        f2 += m->F[j] * m->F[j], c2 += m->Fc[j] * m->Fc[j];
    m->Fnorm = sqrt(f2);
    m->Fcnorm = sqrt(c2);
    if (m->B)
        memcpy(m->B->x, m->F, nd * sizeof(double));
    m->have_u0 = m->have_u0c = 0; /* new right-hand sides: full solves next */
    m->npend = 0;
    return 0;
}

/* mech_residual_rhs of (F, u) and (Fc, uc) in one sweep over the springs. */
static void residual_pair(mech_system *m, const double *u, const double *uc, double *res,
                          double *resc)
{
    size_t n = m->ndof;
    double *r = xmalloc_array(2 * (n ? n : 1), sizeof *r), *rc = r + (n ? n : 1);
    memcpy(r, m->F, n * sizeof *r);
    memcpy(rc, m->Fc, n * sizeof *rc);
    for (size_t k = 0; k < m->nbond; k++) {
        if (!m->active[k])
            continue;
        const int64_t *d = m->sdof + 6 * k;
        const double *bn = m->bn + 6 * k, *bs = m->bs + 6 * k;
        double dn, ds, dnc, dsc;
        mech_spring_disp_pair(m, k, u, uc, &dn, &ds, &dnc, &dsc);
        double fn = m->kn[k] * dn, fs = m->ks[k] * ds, fnc = m->kn[k] * dnc, fsc = m->ks[k] * dsc;
        for (int p = 0; p < 6; p++) {
            if (d[p] < 0)
                continue;
            r[d[p]] -= bn[p] * fn + bs[p] * fs;
            rc[d[p]] -= bn[p] * fnc + bs[p] * fsc;
        }
    }
    for (size_t p = 0; p < m->npin; p++) {
        r[m->pin_dof[p]] -= m->pin_k[p] * u[m->pin_dof[p]];
        rc[m->pin_dof[p]] -= m->pin_k[p] * uc[m->pin_dof[p]];
    }
    double s = norm2(r, n), sc = norm2(rc, n);
    free(r);
    *res = m->Fnorm > 0 ? s / m->Fnorm : s;
    *resc = m->Fcnorm > 0 ? sc / m->Fcnorm : sc;
}

/* The forward half of the correction solve (correction_solve_rhs) for the
 * reference solution u0: y = L^-1 P r on the elimination tree above the
 * changed springs' rows, written into the dense column zcol (zero
 * elsewhere).  0, or 1: the caller solves in full. */
static int correction_forward(mech_system *m, const double *u0, double *zcol)
{
    size_t n = m->ndof;
    cholmod_common *c = &m->c;
    if (!m->Rc) {
        m->Rc = cholmod_l_zeros(n, 1, CHOLMOD_REAL, c);
        m->Zc = cholmod_l_zeros(n, 1, CHOLMOD_REAL, c);
        m->cmark = xcalloc(n ? n : 1, 1);
        if (!m->Rc || !m->Zc)
            return 1;
    }
    if (!zcol) /* the single right-hand side's buffer */
        zcol = m->Zc->x;
    size_t cap = 6 * m->npend;
    if (!m->Bset || m->Bset->nzmax < cap) {
        if (m->Bset)
            cholmod_l_free_sparse(&m->Bset, c);
        m->Bset =
            cholmod_l_allocate_sparse(n, 1, cap < 64 ? 64 : 2 * cap, 1, 1, 0, CHOLMOD_PATTERN, c);
        if (!m->Bset)
            return 1;
    }
    double *R = m->Rc->x;
    SuiteSparse_long *Bi = m->Bset->i, *Bp = m->Bset->p;
    size_t nz = 0;
    for (size_t q = 0; q < m->npend; q++) {
        size_t k = m->pend_k[q];
        const int64_t *d = m->sdof + 6 * k;
        const double *bn = m->bn + 6 * k, *bs = m->bs + 6 * k;
        double dn, ds;
        mech_spring_disp(m, k, u0, &dn, &ds);
        double fn = m->pend_dkn[q] * dn, fs = m->pend_dks[q] * ds;
        double mr = m->pend_dkr && m->pend_dkr[q] != 0 /* --bending */
                        ? m->pend_dkr[q] * mech_spring_rot(m, k, u0)
                        : 0;
        for (int p = 0; p < 6; p++) {
            if (d[p] < 0)
                continue;
            SuiteSparse_long i = m->pinv[d[p]];
            R[i] -= bn[p] * fn + bs[p] * fs + bend_br[p] * mr;
            if (!m->cmark[i])
                m->cmark[i] = 1, Bi[nz++] = i;
        }
    }
    for (size_t a = 1; a < nz; a++) {
        SuiteSparse_long v = Bi[a];
        size_t b = a;
        for (; b > 0 && Bi[b - 1] > v; b--)
            Bi[b] = Bi[b - 1];
        Bi[b] = v;
    }
    Bp[0] = 0, Bp[1] = (SuiteSparse_long)nz;
    int ok = cholmod_l_solve2(CHOLMOD_L, m->L, m->Rc, m->Bset, &m->Xc, &m->Xset, &m->Y2, &m->E2, c);
    for (size_t a = 0; a < nz; a++)
        R[Bi[a]] = 0, m->cmark[Bi[a]] = 0;
    if (!ok)
        return 1;
    const double *Xv = m->Xc->x;
    const SuiteSparse_long *Xi = m->Xset->i, *Xp = m->Xset->p;
    for (SuiteSparse_long a = Xp[0]; a < Xp[1]; a++)
        zcol[Xi[a]] = Xv[Xi[a]];
    return 0;
}

/* The end of a corrected pair solve: accept (0) when both are finite and
 * their residuals within the correction tolerance, else 1 (the caller
 * solves with the factor). */
static int pair_accept(mech_system *m, double t0, int finite, const double *u, const double *uc,
                       double *resid, double *residc)
{
    m->t_solve += dem_seconds() - t0;
    if (!finite)
        return 1;
    residual_pair(m, u, uc, resid, residc);
    if (!(*resid <= m->correction_tol) || !(*residc <= m->correction_tol))
        return 1;
    m->corrections++;
    return 0;
}

/* The correction solve of both right-hand sides: two sparse forward
 * solves, then one two-column dense back solve D L' z = y (L is read once
 * for both).  0 when both are accepted, else 1. */
static int correction_solve_pair(mech_system *m, double *u, double *uc, double *resid,
                                 double *residc)
{
    size_t n = m->ndof;
    double t0 = dem_seconds();
    cholmod_common *c = &m->c;
    /* One changed spring vector b (a contact flip, a shear failure in
     * compression: dkn or dks of one bond): both residuals are multiples
     * of b, r = alpha b and r_c = beta b, so one correction solve serves
     * both (delta u_c = beta / alpha delta u). */
    int nvec = 0;
    size_t q1 = 0;
    int shear1 = 0;
    for (size_t q = 0; q < m->npend; q++) {
        int nv = (m->pend_dkn[q] != 0) + (m->pend_dks[q] != 0) +
                 (m->pend_dkr && m->pend_dkr[q] != 0); /* --bending: a third vector */
        if (nv && !nvec)
            q1 = q, shear1 = m->pend_dkn[q] == 0;
        nvec += nv;
    }
    if (nvec == 1) {
        double dn, ds, dnc, dsc;
        mech_spring_disp_pair(m, m->pend_k[q1], m->u0, m->u0c, &dn, &ds, &dnc, &dsc);
        double a = shear1 ? ds : dn, ac = shear1 ? dsc : dnc;
        int by_c = a == 0; /* b'u0 = 0: u does not change, u_c does */
        if (!m->Zc2) {
            m->Zc2 = cholmod_l_zeros(n, 1, CHOLMOD_REAL, c);
            if (!m->Zc2)
                return 1;
        }
        double *Z = m->Zc2->x;
        int bad = correction_forward(m, by_c ? m->u0c : m->u0, Z);
        int ok = !bad &&
                 cholmod_l_solve2(CHOLMOD_DLt, m->L, m->Zc2, NULL, &m->X2c, NULL, &m->Y2c, &m->E2c, c);
        memset(Z, 0, n * sizeof *Z);
        if (!ok) {
            m->t_solve += dem_seconds() - t0;
            return 1;
        }
        const double *z = m->X2c->x;
        const SuiteSparse_long *Perm = m->L->Perm;
        double f = by_c ? 1 : ac / a; /* u gets z (or nothing), u_c gets f z */
        int finite = 1;
        for (size_t i = 0; i < n; i++) {
            size_t j = (size_t)Perm[i];
            u[j] = m->u0[j] + (by_c ? 0 : z[i]);
            uc[j] = m->u0c[j] + f * z[i];
            finite &= isfinite(u[j]) && isfinite(uc[j]);
        }
        return pair_accept(m, t0, finite, u, uc, resid, residc);
    }
    if (!m->Z2c) {
        m->Z2c = cholmod_l_zeros(n, 2, CHOLMOD_REAL, c);
        if (!m->Z2c)
            return 1;
    }
    double *Z = m->Z2c->x;
    int bad = correction_forward(m, m->u0, Z) || correction_forward(m, m->u0c, Z + n);
    int ok = !bad &&
             cholmod_l_solve2(CHOLMOD_DLt, m->L, m->Z2c, NULL, &m->X2c, NULL, &m->Y2c, &m->E2c, c);
    memset(Z, 0, 2 * n * sizeof *Z);
    if (!ok) {
        m->t_solve += dem_seconds() - t0;
        return 1;
    }
    const double *z = m->X2c->x;
    const SuiteSparse_long *Perm = m->L->Perm;
    int finite = 1;
    for (size_t i = 0; i < n; i++) {
        size_t j = (size_t)Perm[i];
        u[j] = m->u0[j] + z[i];
        uc[j] = m->u0c[j] + z[n + i];
        finite &= isfinite(u[j]) && isfinite(uc[j]);
    }
    return pair_accept(m, t0, finite, u, uc, resid, residc);
}

static void remember_pair(mech_system *m, const double *u, const double *uc)
{
    if (m->correction_tol <= 0)
        return;
    if (!m->u0)
        m->u0 = xmalloc_array(m->ndof, sizeof *m->u0);
    if (!m->u0c)
        m->u0c = xmalloc_array(m->ndof, sizeof *m->u0c);
    memcpy(m->u0, u, m->ndof * sizeof *u);
    memcpy(m->u0c, uc, m->ndof * sizeof *uc);
    m->have_u0 = m->have_u0c = 1;
    m->npend = 0;
}

dem_status mech_solve_pair(mech_system *m, double *u, double *uc, double *resid, double *residc,
                           char *err, size_t errlen)
{
    size_t n = m->ndof;
    if (m->stale) {
        int st = mech_refactor(m, err, errlen);
        if (st)
            return st;
    }
    if (m->correction_tol > 0 && m->have_u0 && m->have_u0c && m->npend > 0 &&
        m->npend <= MECH_CORRECTION_MAX) {
        if (correction_solve_pair(m, u, uc, resid, residc) == 0) {
            remember_pair(m, u, uc);
            return 0;
        }
        m->correction_fallbacks++;
    }
    double t0 = dem_seconds();
    if (!m->B2) {
        m->B2 = cholmod_l_zeros(n, 2, CHOLMOD_REAL, &m->c);
        if (!m->B2)
            return fail(err, errlen, EXIT_DATA, "out of memory in the two-load solve");
    }
    memcpy(m->B2->x, m->F, n * sizeof(double));
    memcpy((double *)m->B2->x + n, m->Fc, n * sizeof(double));
    if (!cholmod_l_solve2(CHOLMOD_A, m->L, m->B2, NULL, &m->X2, NULL, &m->Y2s, &m->E2s, &m->c))
        return fail(err, errlen, EXIT_SINGULAR, "CHOLMOD solve failed (status %d)", m->c.status);
    const double *x = m->X2->x;
    for (size_t j = 0; j < n; j++) {
        if (!isfinite(x[j]) || !isfinite(x[n + j]))
            return fail(err, errlen, EXIT_SINGULAR,
                        "the solution is not finite: the stiffness matrix is singular");
        u[j] = x[j];
        uc[j] = x[n + j];
    }
    m->t_solve += dem_seconds() - t0;
    residual_pair(m, u, uc, resid, residc);
    remember_pair(m, u, uc);
    return 0;
}

dem_status mech_refine(mech_system *m, double *u, double *resid, double tol, int max_steps, char *err,
                       size_t errlen)
{
    return refine_rhs(m, 0, u, resid, tol, max_steps, err, errlen);
}

dem_status mech_refine_rhs(mech_system *m, int which, double *u, double *resid, double tol,
                           int max_steps, char *err, size_t errlen)
{
    return refine_rhs(m, which, u, resid, tol, max_steps, err, errlen);
}

static dem_status refine_rhs(mech_system *m, int which, double *u, double *resid, double tol,
                             int max_steps, char *err, size_t errlen)
{
    const double *F = which ? m->Fc : m->F;
    double Fnorm = which ? m->Fcnorm : m->Fnorm;
    size_t n = m->ndof;
    if (m->stale || !n)
        return 0;
    double *r = xmalloc(n * sizeof *r), *best = xmalloc(n * sizeof *best);
    memcpy(best, u, n * sizeof *best);
    double best_res = *resid;
    int st = 0;
    cholmod_dense *D = NULL, *Y = NULL, *E = NULL, *R = NULL;
    for (int step = 0; step < max_steps && best_res > tol; step++) {
        double t0 = dem_seconds();
        spring_residual_rhs(m, F, u, r, 0); /* r = F - K u */
        if (!R)
            R = cholmod_l_zeros(n, 1, CHOLMOD_REAL, &m->c);
        if (!R) {
            st = fail(err, errlen, EXIT_DATA, "out of memory in iterative refinement");
            break;
        }
        memcpy(R->x, r, n * sizeof *r);
        if (!cholmod_l_solve2(CHOLMOD_A, m->L, R, NULL, &D, NULL, &Y, &E, &m->c)) {
            st = fail(err, errlen, EXIT_SINGULAR, "CHOLMOD solve failed (status %d)",
                      m->c.status);
            break;
        }
        const double *d = D->x;
        for (size_t j = 0; j < n; j++)
            u[j] += d[j];
        m->refinements++;
        m->t_solve += dem_seconds() - t0;
        double res = mech_residual_rhs(m, F, Fnorm, u);
        if (!(res < best_res)) /* no progress: eps * cond(K) >= 1 */
            break;
        best_res = res;
        memcpy(best, u, n * sizeof *best);
    }
    memcpy(u, best, n * sizeof *best);
    *resid = best_res;
    if (!which && m->have_u0)
        remember_solution(m, u);
    else if (which && m->have_u0c)
        memcpy(m->u0c, u, n * sizeof *u);
    for (size_t j = 0; j < n && !st; j++)
        if (!isfinite(u[j]))
            st = fail(err, errlen, EXIT_SINGULAR,
                      "the solution is not finite: the stiffness matrix is singular");
    cholmod_l_free_dense(&D, &m->c);
    cholmod_l_free_dense(&Y, &m->c);
    cholmod_l_free_dense(&E, &m->c);
    cholmod_l_free_dense(&R, &m->c);
    free(r);
    free(best);
    return st;
}

double mech_residual_floor_rhs(const mech_system *m, const double *rhs, double rhsnorm,
                               const double *u)
{
    size_t n = m->ndof;
    double *a = xmalloc_array(n, sizeof *a);
    spring_residual_rhs(m, rhs, u, a, 1);
    double s = norm2(a, n);
    free(a);
    return 2.220446049250313e-16 * s / (rhsnorm > 0 ? rhsnorm : 1);
}

double mech_residual_floor(const mech_system *m, const double *u)
{
    return mech_residual_floor_rhs(m, m->F, m->Fnorm, u);
}

double mech_current_rcond(mech_system *m)
{
    if (!m->stale && m->updown_calls != m->rcond_at_updown) {
        m->rcond = cholmod_l_rcond(m->L, &m->c);
        m->rcond_at_updown = m->updown_calls;
        if (m->rcond < m->rcond_min)
            m->rcond_min = m->rcond;
    }
    return m->rcond;
}

double mech_equilibrium(const mech_system *m, const double *u)
{
    return mech_equilibrium_rhs(m, m->F, u);
}

double mech_equilibrium_rhs(const mech_system *m, const double *F, const double *u)
{
    size_t n = m->ndof;
    double *R = xcalloc(n ? n : 1, sizeof *R);
    double fscale = 0;
    for (size_t j = 0; j < n; j++)
        fscale = fmax(fscale, fabs(F[j]));
    for (size_t k = 0; k < m->nbond; k++) {
        if (!m->active[k])
            continue;
        double dn, ds;
        mech_spring_disp(m, k, u, &dn, &ds);
        double fn = m->kn[k] * dn, fs = m->ks[k] * ds;
        fscale = fmax(fscale, fmax(fabs(fn), fabs(fs)));
        const int64_t *d = m->sdof + 6 * k;
        const double *bn = m->bn + 6 * k, *bs = m->bs + 6 * k;
        for (int p = 0; p < 6; p++)
            if (d[p] >= 0)
                R[d[p]] += bn[p] * fn + bs[p] * fs;
        if (m->kr[k] != 0 && d[2] >= 0 && d[5] >= 0) { /* --bending: the moment on each grain */
            double mo = m->kr[k] * mech_spring_rot(m, k, u);
            R[d[2]] -= mo, R[d[5]] += mo;
            fscale = fmax(fscale, fabs(mo) / fmin(m->gr[m->ba[k]], m->gr[m->bb[k]]));
        }
    }
    /* the pins' reactions balance too: a pin carrying load is judged by
     * mech_pin_force against its own tolerance, not here */
    for (size_t p = 0; p < m->npin; p++)
        R[m->pin_dof[p]] += m->pin_k[p] * u[m->pin_dof[p]];
    double worst = 0;
    for (size_t j = 0; j < n; j++)
        R[j] -= F[j];
    for (size_t g = 0; g < m->ngrain; g++) {
        if (m->gdof[g] < 0)
            continue;
        int64_t d = m->gdof[g];
        worst = fmax(worst, fmax(fabs(R[d]), fabs(R[d + 1])));
        worst = fmax(worst, fabs(R[d + 2]) / m->gr[g]);
    }
    if (m->dof_top >= 0)
        worst = fmax(worst, fabs(R[m->dof_top]));
    if (m->dof_right >= 0)
        worst = fmax(worst, fabs(R[m->dof_right]));
    free(R);
    return fscale > 0 ? worst / fscale : worst;
}

double mech_pin_force(const mech_system *m, const double *u)
{
    return mech_pin_force_rhs(m, m->F, u);
}

double mech_pin_force_rhs(const mech_system *m, const double *F, const double *u)
{
    double fsc = 0, worst = 0;
    for (size_t j = 0; j < m->ndof; j++)
        fsc = fmax(fsc, fabs(F[j]));
    for (size_t p = 0; p < m->npin; p++)
        worst = fmax(worst, fabs(m->pin_k[p] * u[m->pin_dof[p]]));
    return fsc > 0 ? worst / fsc : worst;
}

void mech_grain_motion(const mech_system *m, const double *u, double scale, mech_motion *mo)
{
    mo->disp_ratio = mo->turn_ratio = mo->rotation = 0;
    mo->disp_grain = mo->turn_grain = mo->rot_grain = -1;
    double platen = 0, dmax = 0, tmax = 0;
    if (m->dof_top >= 0)
        platen = fabs(u[m->dof_top]);
    if (m->dof_right >= 0)
        platen = fmax(platen, fabs(u[m->dof_right]));
    for (size_t g = 0; g < m->ngrain; g++) {
        int64_t d = m->gdof[g];
        if (d < 0)
            continue;
        double disp = hypot(u[d], u[d + 1]), rot = fabs(scale * u[d + 2]);
        if (disp > dmax) {
            dmax = disp;
            mo->disp_grain = (int64_t)g;
        }
        if (rot > mo->rotation) {
            mo->rotation = rot;
            mo->rot_grain = (int64_t)g;
        }
        if (m->gr[g] * fabs(u[d + 2]) > tmax) {
            tmax = m->gr[g] * fabs(u[d + 2]);
            mo->turn_grain = (int64_t)g;
        }
    }
    mo->disp_ratio = platen > 0 ? dmax / platen : 0;
    mo->turn_ratio = platen > 0 ? tmax / platen : 0;
}

int mech_write_matrix_market(mech_system *m, FILE *fk, FILE *frhs)
{
    const SuiteSparse_long *Kp = m->K->p, *Ki = m->K->i;
    const double *Kx = m->K->x;
    size_t n = m->ndof;
    char buf[32];
    fprintf(fk, "%%%%MatrixMarket matrix coordinate real symmetric\n");
    fprintf(fk, "%% K = TM^T KM TM (Eq. 5) of the intact specimen, pins included\n");
    fprintf(fk, "%zu %zu %ld\n", n, n, (long)Kp[n]);
    for (size_t j = 0; j < n; j++) {
        for (SuiteSparse_long p = Kp[j]; p < Kp[j + 1]; p++) {
            dem_fmt_double(buf, Kx[p]);
            /* upper entry (i, j) written as the lower entry (j, i) */
            fprintf(fk, "%zu %ld %s\n", j + 1, (long)Ki[p] + 1, buf);
        }
    }
    fprintf(frhs, "%%%%MatrixMarket matrix array real general\n");
    fprintf(frhs, "%% unit load pattern F\n%zu 1\n", n);
    for (size_t j = 0; j < n; j++) {
        dem_fmt_double(buf, m->F[j]);
        fprintf(frhs, "%s\n", buf);
    }
    if (ferror(fk) || ferror(frhs)) {
        if (!errno)
            errno = EIO;
        return -1;
    }
    return 0;
}

static const char *const param_keys[] = {"material_e",
                                   "material_g",
                                   "material_ct",
                                   "material_cs",
                                   "material_cg",
                                   "material_stiffness_scale",
                                   "material_residual",
                                   "material_shear_reduction",
                                   "material_friction_slope",
                                   "loading_ratio"};

static double *param_slot(bond_material *mat, mech_options *o, int k)
{
    double *slots[] = {&mat->E,         &mat->G,
                       &mat->Ct,        &mat->Cs,
                       &mat->Cg,        &mat->stiffness_scale,
                       &mat->residual,  &mat->shear_reduction,
                       &mat->friction_slope, &o->ratio};
    return slots[k];
}

/* The material model's keys (assemble --model): material_model,
 * material_friction and material_shear_teeth, written only for the
 * frictional model (absent: the paper's rules). */
static void mech_model_params_to_stream(dem_stream *s, const bond_material *mat)
{
    if (mat->model == BOND_MODEL_FRICTIONAL) {
        dem_set(s, "material_model", "frictional");
        dem_set_double(s, "material_friction", mat->friction);
        dem_set_int(s, "material_shear_teeth", mat->shear_teeth);
    } else {
        dem_unset(s, "material_model");
        dem_unset(s, "material_friction");
        dem_unset(s, "material_shear_teeth");
    }
}

static dem_status mech_model_params_from_stream(const dem_stream *s, bond_material *mat,
                                                char *err, size_t errlen)
{
    bond_material def;
    bond_material_defaults(&def);
    mat->model = def.model;
    mat->friction = def.friction;
    mat->shear_teeth = def.shear_teeth;
    const char *name = dem_get(s, "material_model");
    if (!name)
        return DEM_OK;
    if (strcmp(name, "paper") == 0)
        mat->model = BOND_MODEL_PAPER;
    else if (strcmp(name, "frictional") == 0)
        mat->model = BOND_MODEL_FRICTIONAL;
    else {
        snprintf(err, errlen, "%s: header key material_model is '%s', not one of %s", s->source,
                 name, BOND_MODEL_CHOICES);
        return DEM_EDATA;
    }
    if (dem_get(s, "material_friction") &&
        dem_get_double(s, "material_friction", &mat->friction, err, errlen) != 0)
        return DEM_EDATA;
    if (dem_get(s, "material_shear_teeth")) {
        long long v;
        if (dem_get_int(s, "material_shear_teeth", &v, err, errlen) != 0)
            return DEM_EDATA;
        if (v < 1 || v > 1000) {
            snprintf(err, errlen, "%s: header key material_shear_teeth is %lld, not in [1, 1000]",
                     s->source, v);
            return DEM_EDATA;
        }
        mat->shear_teeth = (int)v;
    }
    return DEM_OK;
}

void mech_params_to_stream(dem_stream *s, const bond_material *mat, const mech_options *o)
{
    bond_material mm = *mat;
    mech_options oo = *o;
    for (int k = 0; k < 10; k++)
        dem_set_double(s, param_keys[k], *param_slot(&mm, &oo, k));
    dem_set(s, "loading", mech_loading_name(o->loading));
    if (o->loading == LOADING_CONFINED)
        dem_set_double(s, "loading_confinement", o->confinement);
    else
        dem_unset(s, "loading_confinement");
    /* options beyond the paper's rules: written only when on */
    /* (and removed when off: a stream assembled again without them) */
    mech_model_params_to_stream(s, mat);
    if (mat->contact) {
        dem_set_int(s, "material_contact", 1);
        dem_set_double(s, "material_contact_stiffness", mat->contact_stiffness);
    } else if (mat->model == BOND_MODEL_FRICTIONAL) {
        dem_unset(s, "material_contact");
        dem_set_double(s, "material_contact_stiffness", mat->contact_stiffness);
    } else {
        dem_unset(s, "material_contact");
        dem_unset(s, "material_contact_stiffness");
    }
    if (mat->shear_softening > 0)
        dem_set_int(s, "material_shear_softening", mat->shear_softening);
    else
        dem_unset(s, "material_shear_softening");
    if (mat->stiffness_length == BOND_LENGTH_CENTRE)
        dem_set(s, "material_stiffness_length", "centre");
    else
        dem_unset(s, "material_stiffness_length");
    if (mat->bending > 0) /* --bending (docs/MODEL-bending.md) */
        dem_set_double(s, "material_bending", mat->bending);
    else
        dem_unset(s, "material_bending");
    /* written when on (absent: the fewer-than-two-bonds rule alone, as in
     * streams assembled before it existed) */
    if (o->mechanism_tol > 0)
        dem_set_double(s, "mechanism_tol", o->mechanism_tol);
    else
        dem_unset(s, "mechanism_tol");
    /* laboratory boundaries: written when not the paper's rigid, frictionless platens */
    if (o->sides == SIDES_MEMBRANE)
        dem_set(s, "loading_sides", boundary_sides_name(o->sides));
    else
        dem_unset(s, "loading_sides");
    if (o->platen_friction > 0)
        dem_set_double(s, "loading_platen_friction", o->platen_friction);
    else
        dem_unset(s, "loading_platen_friction");
}

/* The laboratory boundaries' header keys (absent: rigid, frictionless platens). */
static dem_status boundary_from_stream(const dem_stream *s, mech_options *o, char *err,
                                       size_t errlen)
{
    o->sides = SIDES_PLATEN;
    o->platen_friction = 0;
    const char *sd = dem_get(s, "loading_sides");
    if (sd && (o->sides = boundary_sides_index(sd)) < 0) {
        snprintf(err, errlen, "%s: header key loading_sides is '%s', not one of %s", s->source,
                 sd, SIDES_CHOICES);
        return DEM_EDATA;
    }
    if (dem_get(s, "loading_platen_friction")) {
        if (dem_get_double(s, "loading_platen_friction", &o->platen_friction, err, errlen) != 0)
            return DEM_EDATA;
        if (!(o->platen_friction >= 0 && o->platen_friction <= 10)) {
            snprintf(err, errlen, "%s: header key loading_platen_friction is %g, not in [0, 10]",
                     s->source, o->platen_friction);
            return DEM_EDATA;
        }
    }
    return DEM_OK;
}

dem_status mech_params_from_stream(const dem_stream *s, bond_material *mat, mech_options *o,
                                   char *err, size_t errlen)
{
    dem_status bad_status;
    for (int k = 0; k < 10; k++) {
        if (!dem_get(s, param_keys[k])) {
            snprintf(err, errlen, "%s: missing header key %s (run assemble first)", s->source,
                     param_keys[k]);
            return DEM_EDATA;
        }
        if (dem_get_double(s, param_keys[k], param_slot(mat, o, k), err, errlen) != 0)
            return DEM_EDATA;
    }
    /* optional keys (absent: the paper's rules) */
    bond_material def;
    bond_material_defaults(&def);
    mat->contact = def.contact;
    mat->contact_stiffness = def.contact_stiffness;
    mat->shear_softening = def.shear_softening;
    const char *const opt_int[2] = {"material_contact", "material_shear_softening"};
    int *opt_dst[2] = {&mat->contact, &mat->shear_softening};
    for (int k = 0; k < 2; k++) {
        long long v;
        if (!dem_get(s, opt_int[k]))
            continue;
        if (dem_get_int(s, opt_int[k], &v, err, errlen) != 0)
            return DEM_EDATA;
        if (v < 0 || v > 1000) {
            snprintf(err, errlen, "%s: header key %s is %lld, not in [0, 1000]", s->source,
                     opt_int[k], v);
            return DEM_EDATA;
        }
        *opt_dst[k] = (int)v;
    }
    if (dem_get(s, "material_contact_stiffness") &&
        dem_get_double(s, "material_contact_stiffness", &mat->contact_stiffness, err, errlen) !=
            0)
        return DEM_EDATA;
    if (mech_model_params_from_stream(s, mat, err, errlen) != 0)
        return DEM_EDATA;
    mat->stiffness_length = def.stiffness_length;
    const char *sl = dem_get(s, "material_stiffness_length");
    if (sl) {
        if (strcmp(sl, "gap") == 0)
            mat->stiffness_length = BOND_LENGTH_GAP;
        else if (strcmp(sl, "centre") == 0)
            mat->stiffness_length = BOND_LENGTH_CENTRE;
        else {
            snprintf(err, errlen, "%s: header key material_stiffness_length is '%s', not one of "
                     "%s", s->source, sl, BOND_LENGTH_CHOICES);
            return DEM_EDATA;
        }
    }
    mat->bending = def.bending;
    if (dem_get(s, "material_bending") &&
        dem_get_double(s, "material_bending", &mat->bending, err, errlen) != 0)
        return -1;
    o->mechanism_tol = 0;
    if (dem_get(s, "mechanism_tol")) {
        if (dem_get_double(s, "mechanism_tol", &o->mechanism_tol, err, errlen) != 0)
            return DEM_EDATA;
        if (!(o->mechanism_tol >= 0 && o->mechanism_tol < 1)) {
            snprintf(err, errlen, "%s: header key mechanism_tol is %g, not in [0, 1)", s->source,
                     o->mechanism_tol);
            return DEM_EDATA;
        }
    }
    const char *ld = dem_get(s, "loading");
    o->loading = mech_loading_index(ld);
    if (o->loading < 0) {
        snprintf(err, errlen, "%s: header key loading is '%s', not one of %s", s->source,
                 ld ? ld : "(missing)", MECH_LOADING_CHOICES);
        return DEM_EDATA;
    }
    o->confinement = 0;
    if (o->loading == LOADING_CONFINED) {
        if (!dem_get(s, "loading_confinement")) {
            snprintf(err, errlen, "%s: missing header key loading_confinement (loading confined)",
                     s->source);
            return DEM_EDATA;
        }
        if (dem_get_double(s, "loading_confinement", &o->confinement, err, errlen) != 0)
            return DEM_EDATA;
        if (!(o->confinement >= 0 && o->confinement < 1e300)) {
            snprintf(err, errlen, "%s: header key loading_confinement is %g, not >= 0",
                     s->source, o->confinement);
            return DEM_EDATA;
        }
    }
    if ((bad_status = boundary_from_stream(s, o, err, errlen)) != DEM_OK)
        return bad_status;
    const char *bad = bond_material_check(mat);
    if (bad || !(o->ratio > 0)) {
        snprintf(err, errlen, "%s: bad material header: %s", s->source,
                 bad ? bad : "loading_ratio must be positive");
        return DEM_EDATA;
    }
    return DEM_OK;
}

dem_status mech_pins_from_stream(const dem_stream *s, mech_options *o, char *err,
                                 size_t errlen)
{
    o->npin = 0;
    o->pin_dof = NULL;
    o->pin_k = NULL;
    dem_section *pn = dem_find(s, "pins");
    if (!pn)
        return DEM_OK;
    int cd = dem_need_col(pn, "dof", 'i', err, errlen);
    int ck = cd < 0 ? -1 : dem_need_col(pn, "stiffness", 'f', err, errlen);
    if (ck < 0)
        return DEM_EDATA;
    int64_t *dof = xmalloc_array(pn->nrow, sizeof *dof);
    double *k = xmalloc_array(pn->nrow, sizeof *k);
    for (size_t r = 0; r < pn->nrow; r++) {
        dof[r] = DEM_I(pn, r, cd);
        k[r] = DEM_F(pn, r, ck);
        if (dof[r] < 0 || !(k[r] > 0) || !isfinite(k[r])) {
            free(dof);
            free(k);
            return dem_row_error(err, errlen, pn, r,
                                 "pin: dof %lld must be >= 0 and stiffness %g finite and > 0",
                                 (long long)DEM_I(pn, r, cd), DEM_F(pn, r, ck));
        }
    }
    o->npin = pn->nrow;
    o->pin_dof = dof;
    o->pin_k = k;
    return DEM_OK;
}

void mech_system_to_stream(dem_stream *s, const mech_system *m)
{
    dem_set_int(s, "dof_count", (long long)m->ndof);
    dem_set_int(s, "dof_top", (long long)m->dof_top);
    dem_set_int(s, "dof_right", (long long)m->dof_right);
    dem_section *sp = dem_new_section(s, "springs", "bond:i active:i kn:f ks:f", m->nbond);
    for (size_t k = 0; k < m->nbond; k++) {
        DEM_I(sp, k, 0) = (int64_t)k;
        DEM_I(sp, k, 1) = m->active[k];
        DEM_F(sp, k, 2) = m->kn0[k];
        DEM_F(sp, k, 3) = m->ks0[k];
    }
    dem_section *sk = dem_new_section(s, "skeleton", "grain:i dof:i status:i", m->ngrain);
    for (size_t g = 0; g < m->ngrain; g++) {
        DEM_I(sk, g, 0) = (int64_t)g;
        DEM_I(sk, g, 1) = m->gdof[g];
        DEM_I(sk, g, 2) = m->gstatus[g];
    }
    dem_section *pn = dem_new_section(s, "pins", "dof:i stiffness:f", m->npin);
    for (size_t p = 0; p < m->npin; p++) {
        DEM_I(pn, p, 0) = m->pin_dof[p];
        DEM_F(pn, p, 1) = m->pin_k[p];
    }
}

dem_status mech_check_stream(const dem_stream *s, const mech_system *m, char *err,
                             size_t errlen)
{
    dem_section *sp = dem_require(s, "springs", err, errlen);
    dem_section *sk = sp ? dem_require(s, "skeleton", err, errlen) : NULL;
    if (!sk)
        return DEM_EDATA;
    int ca = dem_need_col(sp, "active", 'i', err, errlen);
    int cn = ca < 0 ? -1 : dem_need_col(sp, "kn", 'f', err, errlen);
    int cs = cn < 0 ? -1 : dem_need_col(sp, "ks", 'f', err, errlen);
    int cd = cs < 0 ? -1 : dem_need_col(sk, "dof", 'i', err, errlen);
    if (cd < 0)
        return DEM_EDATA;
    char where[512];
    if (sp->nrow != m->nbond || sk->nrow != m->ngrain) {
        const dem_section *bad = sp->nrow != m->nbond ? sp : sk;
        if (bad->nrow > 0)
            dem_where(bad, 0, where, sizeof where);
        else
            snprintf(where, sizeof where, "%s", s->source);
        snprintf(err, errlen,
                 "%s: springs/skeleton have %zu/%zu rows for %zu bonds and %zu grains: the "
                 "stream changed after assemble (rerun assemble)",
                 where, sp->nrow, sk->nrow, m->nbond, m->ngrain);
        return DEM_EDATA;
    }
    for (size_t k = 0; k < m->nbond; k++) {
        if (DEM_I(sp, k, ca) != m->active[k] || DEM_F(sp, k, cn) != m->kn0[k] ||
            DEM_F(sp, k, cs) != m->ks0[k]) {
            dem_where(sp, k, where, sizeof where);
            snprintf(err, errlen,
                     "%s: spring of bond %zu does not match the bonds and material header: the "
                     "stream changed after assemble (rerun assemble)",
                     where, k);
            return DEM_EDATA;
        }
    }
    for (size_t g = 0; g < m->ngrain; g++) {
        if (DEM_I(sk, g, cd) != m->gdof[g]) {
            dem_where(sk, g, where, sizeof where);
            snprintf(err, errlen,
                     "%s: dof of grain %zu does not match the rebuilt skeleton: the stream "
                     "changed after assemble (rerun assemble)",
                     where, g);
            return DEM_EDATA;
        }
    }
    return DEM_OK;
}

/* ==== The deformed geometry (load-step --geometry updated; lib/large.c,
 * docs/MODEL-mechanics.md "Large displacements") ==== */

/* Grain-grain springs: the normal, contact point and lever arms from the
 * current centres m->gx, m->gy (the caller's arrays); wall springs: the
 * contact point (a platen's normal does not turn).  Then K's values afresh;
 * the factor is left as it is (the caller decides when to refactor). */
/* mech_update_geometry's normals, contact points, bn and bs, without K's values. */
static void spring_geometry_current(mech_system *m)
{
    for (size_t k = 0; k < m->nbond; k++) {
        int64_t a = m->ba[k], c = m->bb[k];
        double xa = m->gx[a], ya = m->gy[a], ra = m->gr[a];
        double *bn = m->bn + 6 * k, *bs = m->bs + 6 * k;
        if (c >= 0) {
            double dx = m->gx[c] - xa, dy = m->gy[c] - ya, dist = hypot(dx, dy);
            if (!(dist > 0))
                continue; /* coincident centres: keep the last normal */
            double nx = dx / dist, ny = dy / dist, tx = -ny, ty = nx;
            double la = ra + 0.5 * (dist - ra - m->gr[c]), lb = dist - la;
            m->nx[k] = nx, m->ny[k] = ny;
            m->cx[k] = xa + la * nx, m->cy[k] = ya + la * ny;
            bn[0] = -nx, bn[1] = -ny, bn[2] = 0, bn[3] = nx, bn[4] = ny, bn[5] = 0;
            bs[0] = -tx, bs[1] = -ty, bs[2] = -la, bs[3] = tx, bs[4] = ty, bs[5] = -lb;
        } else {
            m->cx[k] = xa + ra * m->nx[k];
            m->cy[k] = ya + ra * m->ny[k];
        }
    }
}

void mech_update_geometry(mech_system *m)
{
    spring_geometry_current(m);
    reassemble_values(m);
}

void mech_reassemble(mech_system *m) { reassemble_values(m); }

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
    cholmod_dense *B = cholmod_l_zeros(m->ndof, 1, CHOLMOD_REAL, &m->c);
    if (!B)
        return fail(err, errlen, EXIT_DATA, "out of memory (%zu dofs)", m->ndof);
    memcpy(B->x, rhs, m->ndof * sizeof(double));
    cholmod_dense *X = cholmod_l_solve(CHOLMOD_A, m->L, B, &m->c);
    cholmod_l_free_dense(&B, &m->c);
    if (!X)
        return fail(err, errlen, EXIT_SINGULAR, "CHOLMOD solve failed (status %d)", m->c.status);
    const double *xv = X->x;
    int bad = 0;
    for (size_t j = 0; j < m->ndof; j++)
        bad |= !isfinite(x[j] = xv[j]);
    cholmod_l_free_dense(&X, &m->c);
    m->t_solve += dem_seconds() - t0;
    if (bad)
        return fail(err, errlen, EXIT_SINGULAR,
                    "the solution is not finite: the stiffness matrix is singular");
    return 0;
}

/* Append n springs between grains a[i] and b[i] (both load-bearing) with
 * stiffness kn0[i], ks0[i], width w[i], in state `state`, current
 * stiffness 0 (open); their geometry from the current centres.  K gets the
 * new pattern, a new analysis and a factorization.  DEM_OK or a status. */
dem_status mech_add_springs(mech_system *m, size_t n, const int64_t *a, const int64_t *b,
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
#undef GROW
    for (size_t i = 0; i < n; i++) {
        size_t k = m->nbond + i;
        m->ba[k] = a[i], m->bb[k] = b[i];
        m->active[k] = 1, m->wall[k] = 0, m->width[k] = w[i];
        m->kn0[k] = kn0[i], m->ks0[k] = ks0[i], m->kn[k] = m->ks[k] = 0;
        m->state[k] = state, m->tension_side[k] = 1, m->shear_failures[k] = 0;
        m->kr0[k] = m->kr[k] = 0;
        int64_t *d = m->sdof + 6 * k;
        for (int p = 0; p < 3; p++)
            d[p] = m->gdof[a[i]] + p, d[3 + p] = m->gdof[b[i]] + p;
        m->nx[k] = 1, m->ny[k] = 0;
    }
    m->nbond = nb;
    /* the new springs' geometry; K's values come with the new pattern below
     * (reassembling into the old pattern would miss the new springs' entries) */
    spring_geometry_current(m);
    cholmod_l_free_sparse(&m->K, &m->c);
    cholmod_l_free_factor(&m->L, &m->c);
    int st;
    if ((st = assemble_K(m, err, errlen)))
        return st;
    if ((st = analyze_K(m, err, errlen)))
        return st;
    inverse_perm(m);
    m->have_u0 = m->have_u0c = 0;
    m->npend = 0;
    return mech_refactor(m, err, errlen);
}

/* Negative pivots D_jj of the current simplicial LDL' factor (its
 * inertia: K + K_sigma is positive definite only with none). */
size_t mech_factor_negative_pivots(const mech_system *m)
{
    const cholmod_factor *L = m->L;
    if (!L || L->is_super || L->is_ll)
        return 0;
    const SuiteSparse_long *Lp = L->p;
    const double *Lx = L->x;
    size_t neg = 0;
    for (size_t j = 0; j < L->n; j++)
        neg += Lx[Lp[j]] < 0;
    return neg;
}
