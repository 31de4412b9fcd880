/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The mechanical system (mech.h): the bonds as springs (geometry and
 * stiffness, Eq. 2, section 4.3.1), the dofs, K = TM^T KM TM (Eq. 5) and
 * its values afresh, mech_build's steps in order, the spring displacements
 * and the checks of a solution (residual, equilibrium of every grain, pin
 * forces, grain motion).  The pruning is in lib/mech_prune.c, the load
 * patterns in lib/mech_load.c, the factor in lib/mech_factor.c, the solves
 * in lib/mech_solve.c, the stream in lib/mech_io.c and the deformed
 * geometry in lib/mech_deformed.c (lib/mech_internal.h joins them). */
#include "mech.h"

#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>


#include "mech_internal.h"
#include "util.h"
#include "laws.h"

int mech_fail(char *err, size_t errlen, int status, const char *fmt, ...)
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

int64_t mech_sparse_pos(const mech_csc *K, int64_t i, int64_t j)
{
    const int64_t *Kp = K->p, *Ki = K->i;
    int64_t lo = Kp[j], hi = Kp[j + 1] - 1;
    while (lo <= hi) {
        int64_t mid = lo + (hi - lo) / 2;
        if (Ki[mid] == i)
            return mid;
        if (Ki[mid] < i)
            lo = mid + 1;
        else
            hi = mid - 1;
    }
    return -1;
}

size_t mech_K_nnz(const mech_system *m) { return (size_t)m->K.p[m->ndof]; }

const int64_t *mech_K_colptr(const mech_system *m) { return m->K.p; }

const int64_t *mech_K_rows(const mech_system *m) { return m->K.i; }

const double *mech_K_values(const mech_system *m) { return m->K.x; }

/* K += dkn bn^T bn + dks bs^T bs for spring s (values only). */
void mech_add_spring_values(mech_system *m, size_t s, double dkn, double dks)
{
    double *Kx = m->K.x;
    const int64_t *d = m->sdof + 6 * s;
    const double *bn = m->bn + 6 * s, *bs = m->bs + 6 * s;
    for (int p = 0; p < 6; p++) {
        if (d[p] < 0)
            continue;
        for (int q = 0; q < 6; q++) {
            if (d[q] < 0 || d[p] > d[q])
                continue;
            int64_t k = mech_sparse_pos(&m->K, d[p], d[q]);
            Kx[k] += dkn * bn[p] * bn[q] + dks * bs[p] * bs[q];
        }
    }
}

/* The rotational spring of a grain-grain bond (--bending): br = -1 on
 * theta_a (local dof 2), +1 on theta_b (local dof 5). */
const double mech_bend_br[6] = {0, 0, -1, 0, 0, 1};

/* K += dkr br^T br for spring s (values only; --bending). */
void mech_add_bending_values(mech_system *m, size_t s, double dkr)
{
    double *Kx = m->K.x;
    const int64_t *d = m->sdof + 6 * s;
    if (dkr == 0 || d[2] < 0 || d[5] < 0)
        return;
    Kx[mech_sparse_pos(&m->K, d[2], d[2])] += dkr;
    Kx[mech_sparse_pos(&m->K, d[5], d[5])] += dkr;
    Kx[mech_sparse_pos(&m->K, d[2] < d[5] ? d[2] : d[5], d[2] < d[5] ? d[5] : d[2])] -= dkr;
}

double mech_spring_rot(const mech_system *m, size_t k, const double *u)
{
    const int64_t *d = m->sdof + 6 * k;
    if (m->wall[k] || d[2] < 0 || d[5] < 0)
        return 0;
    return u[d[5]] - u[d[2]];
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
            return mech_fail(err, errlen, EXIT_DATA, "bond %zu: grains %lld and %lld coincide", k,
                             (long long)a, (long long)c);
        double nx = dx / dist, ny = dy / dist, tx = -ny, ty = nx;
        double la = law_lever_arm(ra, m->gr[c], dist), lb = dist - la;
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
        if (b->offset && b->offset[k] != 0) { /* a flat joint's element (lib/laws/joint.h) */
            double s = b->offset[k];
            bn[2] = s, bn[5] = -s; /* the normal displacement of the point c + s t */
            m->cx[k] += s * tx;
            m->cy[k] += s * ty;
        }
    } else {
        double nx = 0, ny = 0, gap = 0;
        int64_t pd = -1;
        switch (c) {
        case WALL_BOTTOM: ny = -1, gap = ya - ra, pd = -1; break;
        case WALL_TOP: ny = 1, gap = m->box_height - ya - ra, pd = m->dof_top; break;
        case WALL_LEFT: nx = -1, gap = xa - ra, pd = -1; break;
        case WALL_RIGHT: nx = 1, gap = m->box_width - xa - ra, pd = m->dof_right; break;
        default:
            return mech_fail(err, errlen, EXIT_DATA, "bond %zu: unknown wall code %lld", k,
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

/* K's values summed afresh from the current springs and pins.  The values
 * maintained by mech_add_spring_values carry the rounding of every change: a
 * bond degraded to 1e-12 of its stiffness leaves a difference of two
 * numbers 1e12 times larger, wrong in its leading digits. */
void mech_reassemble(mech_system *m)
{
    memset(m->K.x, 0, (size_t)m->K.p[m->ndof] * sizeof(double));
    for (size_t k = 0; k < m->nbond; k++)
        if (m->active[k])
            mech_add_spring_values(m, k, m->kn[k], m->ks[k]),
                mech_add_bending_values(m, k, m->kr[k]);
    for (size_t p = 0; p < m->npin; p++)
        m->K.x[mech_sparse_pos(&m->K, m->pin_dof[p], m->pin_dof[p])] += m->pin_k[p];
}

const char *mech_options_check(const mech_options *o)
{
    if (!(o->ratio > 0) || !isfinite(o->ratio))
        return "the load ratio must be positive (loading_ratio)";
    if (!(o->mechanism_tol >= 0 && o->mechanism_tol < 1))
        return "the mechanism tolerance must be in [0, 1) (mechanism_tol)";
    if (!(o->confinement >= 0 && o->confinement < 1e300))
        return "the confinement must be >= 0 and finite (loading_confinement)";
    if (o->sides != SIDES_PLATEN && o->sides != SIDES_MEMBRANE)
        return "the sides must be " SIDES_CHOICES " (loading_sides)";
    if (!boundary_platen_friction_ok(o->platen_friction))
        return "the platen friction must be in [0, " BOUNDARY_PLATEN_FRICTION_MAX_STR "] (loading_platen_friction)";
    return NULL;
}

/* mech_build's steps, in order. */

/* Copy the material and options, allocate the per-grain and per-spring
 * arrays and start CHOLMOD. */
static int build_start(mech_system *m, const grain_set *g, const bond_set *b,
                       const bond_material *mat, const mech_options *o, char *err, size_t errlen)
{
    const char *bad = bond_material_check(mat);
    if (!bad)
        bad = mech_options_check(o);
    if (bad)
        return mech_fail(err, errlen, EXIT_USAGE, "%s", bad);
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
    m->joint = NULL;
    m->offset = NULL;
    if (b->joint) {
        m->joint = xcalloc(nb1, sizeof *m->joint);
        memcpy(m->joint, b->joint, b->n * sizeof *m->joint);
        m->offset = xcalloc(nb1, sizeof *m->offset);
        memcpy(m->offset, b->offset, b->n * sizeof *m->offset);
    }
    m->dof_top = m->dof_right = -1;
    m->factor = mech_factor_new();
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
    mech_prune(m, o->mechanism_tol);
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
            return mech_fail(err, errlen, EXIT_COLLAPSE,
                             "no load-bearing path: no load-bearing grain is bonded to the "
                             "%s platen",
                             ntop ? "bottom" : "top");
        m->dof_top = (int64_t)nd++;
    }
    if (right_free) {
        if (!nright || !nleft)
            return mech_fail(err, errlen, EXIT_COLLAPSE,
                             "no load-bearing path: no load-bearing grain is bonded to the "
                             "%s platen",
                             nright ? "left" : "right");
        m->dof_right = (int64_t)nd++;
    }
    m->ndof = nd;
    return 0;
}

/* The rotational springs (--bending) added to K's values (the pattern of
 * a grain-grain spring already holds both rotation dofs). */
static int add_bending_K(mech_system *m)
{
    for (size_t k = 0; k < m->nbond; k++)
        if (m->active[k] && m->kr[k] != 0)
            mech_add_bending_values(m, k, m->kr[k]);
    return 0;
}

/* The pins known from an earlier build, added to K's diagonal. */
static int add_known_pins(mech_system *m, const mech_options *o, char *err, size_t errlen)
{
    size_t nd = m->ndof;
    for (size_t p = 0; p < o->npin; p++) {
        if (o->pin_dof[p] < 0 || (size_t)o->pin_dof[p] >= nd)
            return mech_fail(err, errlen, EXIT_DATA,
                             "pin %zu: dof %lld is not one of the %zu dofs: the stream changed "
                             "after assemble (rerun assemble)",
                             p, (long long)o->pin_dof[p], nd);
        m->pin_dof = xrealloc(m->pin_dof, (m->npin + 1) * sizeof *m->pin_dof);
        m->pin_k = xrealloc(m->pin_k, (m->npin + 1) * sizeof *m->pin_k);
        m->pin_dof[m->npin] = o->pin_dof[p];
        m->pin_k[m->npin] = o->pin_k[p];
        m->npin++;
        m->K.x[mech_sparse_pos(&m->K, o->pin_dof[p], o->pin_dof[p])] += o->pin_k[p];
    }
    return 0;
}

/* mech_build's steps; on a failure m holds what was built so far. */
static dem_status build(mech_system *m, const grain_set *g, const bond_set *b,
                        const bond_material *mat, const mech_options *o, char *err,
                        size_t errlen)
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
    mech_unit_load(m, o);
    if (m->sides == SIDES_MEMBRANE) {
        if ((st = mech_membrane_update(m, g->x, g->y, g->box_height, err, errlen)))
            return st;
    } else if (o->loading == LOADING_UNIAXIAL_AXIAL) {
        mech_lateral_gauge(m, g, b);
    }
    if ((st = mech_assemble_K(m, err, errlen)) || (st = add_bending_K(m)) ||
        (st = add_known_pins(m, o, err, errlen)) ||
        (st = mech_analyze_K(m, err, errlen)) || (st = mech_first_factor(m, err, errlen)))
        return st;
    return 0;
}

dem_status mech_build(mech_system *m, const grain_set *g, const bond_set *b,
                      const bond_material *mat, const mech_options *o, char *err, size_t errlen)
{
    dem_status st = build(m, g, b, mat, o, err, errlen);
    if (st != DEM_OK) /* nothing is left to the caller of a failed build */
        mech_free(m);
    return st;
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
    stat_fint(f, "nnz_K", (long long)m->K.p[m->ndof]);
    stat_fdouble(f, "rcond", m->rcond);
    /* assemble's key names nesdis "other" (it predates load-step's) */
    const char *ordering = mech_ordering_name(m);
    stat_fstr(f, "ordering", strcmp(ordering, "nesdis") ? ordering : "other");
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
    mech_factor_release(m);
    free(m->u0), free(m->pend_k), free(m->pend_dkn), free(m->pend_dks);
    free(m->pend_dkr), free(m->kr0), free(m->kr), free(m->joint), free(m->offset);
    free(m->gstatus), free(m->gdof), free(m->fractured);
    free(m->ba), free(m->bb), free(m->active), free(m->wall), free(m->width);
    free(m->kn0), free(m->ks0), free(m->kn), free(m->ks), free(m->state);
    free(m->tension_side), free(m->shear_failures), free(m->nx), free(m->ny);
    free(m->cx), free(m->cy);
    free(m->sdof), free(m->bn), free(m->bs), free(m->F), free(m->Fc), free(m->u0c);
    boundary_membrane_free(&m->membrane);
    free(m->gauge_left), free(m->gauge_right), free(m->pin_dof), free(m->pin_k);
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

/* r = F - K u with K applied spring by spring (Eq. 5 from kn, ks and the
 * pins), not from the maintained values of K, so the residual measures the
 * model's equilibrium, drift of K's values included.  With abs, r is
 * |B'| |KM| |B| |u| + |F| instead (the rounding scale). */
void mech_spring_residual_rhs(const mech_system *m, const double *F, const double *u, double *r,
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

double mech_norm2(const double *r, size_t n)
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
    mech_spring_residual_rhs(m, rhs, u, r, 0);
    double s = mech_norm2(r, n);
    free(r);
    return rhsnorm > 0 ? s / rhsnorm : s;
}

double mech_residual(mech_system *m, const double *u)
{
    return mech_residual_rhs(m, m->F, m->Fnorm, u);
}

double mech_residual_floor_rhs(const mech_system *m, const double *rhs, double rhsnorm,
                               const double *u)
{
    size_t n = m->ndof;
    double *a = xmalloc_array(n, sizeof *a);
    mech_spring_residual_rhs(m, rhs, u, a, 1);
    double s = mech_norm2(a, n);
    free(a);
    return 2.220446049250313e-16 * s / (rhsnorm > 0 ? rhsnorm : 1);
}

double mech_residual_floor(const mech_system *m, const double *u)
{
    return mech_residual_floor_rhs(m, m->F, m->Fnorm, u);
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
        if (d < 0 || m->gstatus[g] != GRAIN_LOADBEARING) /* the skeleton's grains (the
                                                            * updated loop's free ones aside) */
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
