/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The springs of the updated geometry (updated.h): each spring's
 * deformation, force and tangent on the deformed geometry (objective and
 * total from the packed positions), the platen contacts, the tangent
 * K + K_sigma in the factor, the consistent tangent of sliding contacts
 * (LU, factor.h), and the contacts between grains that meet (cell list). */
#include "updated.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cells.h"
#include "joint.h"
#include "laws.h"
#include "springs.h"
#include "util.h"

int large_fail_at(large_ctx *L, int status, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
int large_fail_at(large_ctx *L, int status, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(L->x->msg, L->x->msglen, fmt, ap);
    va_end(ap);
    return status;
}

double large_norm2(const double *v, size_t n)
{
    double s = 0;
    for (size_t j = 0; j < n; j++)
        s += v[j] * v[j];
    return sqrt(s);
}

/* ---- positions and spring deformation ---- */

static void grain_pos(const large_ctx *L, const double *U, size_t g, double *x, double *y,
                      double *th)
{
    int64_t d = L->m->gdof[g];
    *x = L->gx0[g] + (d >= 0 ? U[d] : 0);
    *y = L->gy0[g] + (d >= 0 ? U[d + 1] : 0);
    *th = d >= 0 ? U[d + 2] : 0;
}

/* Relative centre displacement D = u_b - u_a of a grain pair. */
static void pair_rel(const large_ctx *L, const double *U, size_t k, double *Dx, double *Dy)
{
    const mech_system *m = L->m;
    int64_t da = m->gdof[m->ba[k]], db = m->gdof[m->bb[k]];
    *Dx = (db >= 0 ? U[db] : 0) - (da >= 0 ? U[da] : 0);
    *Dy = (db >= 0 ? U[db + 1] : 0) - (da >= 0 ? U[da + 1] : 0);
}

/* dn of a wall spring: the change of the grain-platen gap. */
static double wall_dn(const large_ctx *L, const double *U, size_t k)
{
    const mech_system *m = L->m;
    int64_t d = m->gdof[m->ba[k]];
    double ux = d >= 0 ? U[d] : 0, uy = d >= 0 ? U[d + 1] : 0;
    double ut = m->dof_top >= 0 ? U[m->dof_top] : 0, ur = m->dof_right >= 0 ? U[m->dof_right] : 0;
    switch (m->bb[k]) {
    case WALL_BOTTOM: return uy;
    case WALL_TOP: return ut - uy;
    case WALL_LEFT: return ux;
    default: return ur - ux;
    }
}

/* The law of spring k (springs.h): a platen contact of the stream under
 * assemble --platen-friction, a grain contact (one that formed in the run,
 * with a grain or a platen, or a broken bond of the frictional model), else
 * the cement bond. */
static const spring_law *law_of(const large_ctx *L, size_t k)
{
    const mech_system *m = L->m;
    if (m->wall[k] && m->platen_friction > 0 && k < L->nb0)
        return &law_platen_contact;
    return k >= L->nb0 ? &law_grain_contact : law_of_state(&m->mat, m->state[k]);
}

/* The tangent and forces of spring k at dn, ds (trial state), by its law. */
static void apply_law(large_ctx *L, size_t k)
{
    const mech_system *m = L->m;
    law_input in = {.dn = L->dn[k], .ds = L->ds[k], .fs_c = L->fs_c[k], .ds_c = L->ds_c[k],
                    .kn = m->kn[k], .ks = m->ks[k], .kn0 = m->kn0[k], .ks0 = m->ks0[k],
                    .state = m->state[k], .tension_side = m->tension_side[k],
                    .shear_failures = m->shear_failures[k], .formed = k >= L->nb0,
                    .stick = L->stick};
    if (!in.formed)
        in.crushes = m->fractured[m->ba[k]] + (m->bb[k] >= 0 ? m->fractured[m->bb[k]] : 0);
    law_output out;
    /* the entry's force law; the two most springs have, inline (this is
     * the residual's hot path), any other through its table */
    const spring_law *law = law_of(L, k);
    if (law == &law_cement_bond)
        law_bond_force(&L->law, &in, &out);
    else if (law == &law_grain_contact)
        law_contact_force(&L->law, &in, &out);
    else
        law->force(&L->law, &in, &out);
    L->fn[k] = out.fn, L->fs[k] = out.fs;
    L->kn_t[k] = out.kn, L->ks_t[k] = out.ks;
    L->ks_e[k] = out.ks_e;
    L->coulomb[k] = (unsigned char)out.coulomb;
    L->slide[k] = (signed char)out.slide;
}

static void fext(large_ctx *L, double lambda, double *f)
{
    const mech_system *m = L->m;
    for (size_t j = 0; j < L->nd; j++)
        f[j] = lambda * m->F[j] + (m->Fc ? m->Fc[j] : 0);
}

/* The trial state U, lambda: centres, every spring's deformation, forces
 * and wanted tangent, the residual R = F_ext - f_int, the elastic energy
 * and the residual's rounding floor.  Returns |R| / |F_ext|. */
double large_eval(large_ctx *L, const double *U, double lambda)
{
    mech_system *m = L->m;
    for (size_t g = 0; g < L->ng; g++) {
        double th;
        grain_pos(L, U, g, &L->xc[g], &L->yc[g], &th);
    }
    L->ytop = L->H + (m->dof_top >= 0 ? U[m->dof_top] : 0);
    fext(L, lambda, L->Fext);
    double *R = L->R, mag = 0, energy = 0;
    memcpy(R, L->Fext, L->nd * sizeof *R);
    for (size_t k = 0; k < L->nb; k++) {
        if (!m->active[k])
            continue;
        int64_t a = m->ba[k], b = m->bb[k];
        const int64_t *d = m->sdof + 6 * k;
        double bn[6] = {0}, bs[6] = {0};
        if (b >= 0) {
            double Dx, Dy;
            pair_rel(L, U, k, &Dx, &Dy);
            double dx = L->d0x[k] + Dx, dy = L->d0y[k] + Dy, dist = sqrt(dx * dx + dy * dy);
            double c0 = L->c0[k];
            /* |d| - |d0| without cancellation, then against the rest length */
            double ddist = (2 * (L->d0x[k] * Dx + L->d0y[k] * Dy) + Dx * Dx + Dy * Dy) /
                           (dist + c0);
            L->dn[k] = ddist + (c0 - L->len0[k]);
            double nx = dx / dist, ny = dy / dist, tx = -ny, ty = nx;
            double ra = m->gr[a], rb = m->gr[b];
            double la0 = law_lever_arm(ra, rb, c0), lb0 = c0 - la0, sc = c0 / dist;
            double turn = atan2(L->d0x[k] * Dy - L->d0y[k] * Dx,
                                c0 * c0 + L->d0x[k] * Dx + L->d0y[k] * Dy);
            double tha = m->gdof[a] >= 0 ? U[m->gdof[a] + 2] : 0;
            double thb = m->gdof[b] >= 0 ? U[m->gdof[b] + 2] : 0;
            /* the slip at the contact: the turn of the line of centres
             * against the grains' own rotations, on the packed lever arms
             * (0 for a rigid motion and for rolling without slip; its
             * gradient is bs below, exactly) */
            L->ds[k] = c0 * turn - la0 * tha - lb0 * thb;
            bn[0] = -nx, bn[1] = -ny, bn[3] = nx, bn[4] = ny;
            bs[0] = -tx * sc, bs[1] = -ty * sc, bs[2] = -la0, bs[3] = tx * sc, bs[4] = ty * sc,
            bs[5] = -lb0;
            L->gnx[k] = nx, L->gny[k] = ny, L->gdist[k] = dist;
            L->gcx[k] = L->xc[a] + law_lever_arm(ra, rb, dist) * nx;
            L->gcy[k] = L->yc[a] + law_lever_arm(ra, rb, dist) * ny;
            if (m->offset && m->offset[k] != 0) { /* a flat joint's element (joint.h) */
                joint_element_opening(m->offset[k], tha, thb, &L->dn[k]);
                joint_element_grads(m->offset[k], tx, ty, bn, &L->gcx[k], &L->gcy[k]);
            }
        } else {
            L->dn[k] = wall_dn(L, U, k);
            if (k >= L->nb0) /* a platen contact formed in the run: from its packed gap */
                L->dn[k] += L->c0[k];
            L->ds[k] = 0;
            double nx = m->nx[k], ny = m->ny[k];
            bn[0] = -nx, bn[1] = -ny;
            bn[2] = (b == WALL_BOTTOM || b == WALL_TOP) ? ny : nx;
            if (m->platen_friction > 0) /* the platen's shear spring: ds = bs . U, exact on
                                         * a straight platen (mech.c, spring_geometry) */
                for (int p = 0; p < 6; p++)
                    if ((bs[p] = m->bs[6 * k + p]) != 0 && d[p] >= 0)
                        L->ds[k] += bs[p] * U[d[p]];
            L->gnx[k] = nx, L->gny[k] = ny, L->gdist[k] = 0;
            L->gcx[k] = L->xc[a] + m->gr[a] * nx, L->gcy[k] = L->yc[a] + m->gr[a] * ny;
        }
        apply_law(L, k);
        double fn = L->fn[k], fs = L->fs[k];
        for (int p = 0; p < 6; p++)
            if (d[p] >= 0)
                R[d[p]] -= fn * bn[p] + fs * bs[p];
        if (k >= L->nb0 && b >= 0 && L->law.rolling_friction > 0) /* --rolling-friction: */
            energy += large_rolling_moment(L, k, U, R); /* grains that meet, not a platen */
        else if (m->kr[k] != 0 && d[2] >= 0 && d[5] >= 0) { /* --bending: M = kr dtheta */
            double M = m->kr[k] * (U[d[5]] - U[d[2]]);
            R[d[2]] += M, R[d[5]] -= M;
            energy += 0.5 * M * (U[d[5]] - U[d[2]]);
        }
        mag += fabs(fn) + fabs(fs);
        energy += 0.5 * fn * L->dn[k];
        if (L->coulomb[k] || (b < 0 && m->platen_friction > 0))
            energy += L->ks_e[k] > 0 ? 0.5 * fs * fs / L->ks_e[k] : 0;
        else
            energy += 0.5 * fs * L->ds[k];
    }
    for (size_t p = 0; p < L->npin0; p++) { /* the stream's pins (not the regularisation) */
        R[m->pin_dof[p]] -= m->pin_k[p] * U[m->pin_dof[p]];
        energy += 0.5 * m->pin_k[p] * U[m->pin_dof[p]] * U[m->pin_dof[p]];
    }
    double fnorm = large_norm2(L->Fext, L->nd);
    if (!(fnorm > 0))
        fnorm = m->Fnorm > 0 ? m->Fnorm * fmax(fabs(lambda), 1e-300) : 1;
    L->energy = energy;
    L->floor = 1e3 * 2.220446049250313e-16 * (mag + large_norm2(L->Fext, L->nd)) / fnorm;
    return large_norm2(R, L->nd) / fnorm;
}

/* Put the wanted tangents into K (low-rank factor updates, or a fresh
 * factorization when many change).  stiffen: within a restoration, a
 * spring whose tangent changed --solver-flips times already only rises (a
 * bilinear contact or a stick-slip switch whose tangent flips at every
 * iteration makes modified Newton cycle between two states; with the
 * stiffer of the two it converges, as the initial-stiffness method does;
 * the other springs keep their exact tangent, and the pinned ones get it
 * back at every fresh tangent, so that a contact pinned stiff does not
 * slow the iteration down to the ratio of its two stiffnesses). */
int large_apply_tangent(large_ctx *L, int stiffen)
{
    mech_system *m = L->m;
    size_t n = 0;
    size_t *idx = (size_t *)L->x->chg;
    for (size_t k = 0; k < L->nb; k++) {
        if (!m->active[k])
            continue;
        double kn = L->kn_t[k], ks = L->ks_t[k];
        if (stiffen && L->flips[k] >= L->o->solver.flips)
            kn = fmax(kn, m->kn[k]), ks = fmax(ks, m->ks[k]);
        if (k >= L->nb0 && m->bb[k] >= 0 && L->law.rolling_friction > 0 &&
            L->kr_t[k] != m->kr[k]) {
            int st = large_rolling_tangent(L, k, kn, ks, stiffen);
            if (st)
                return st;
            continue;
        }
        if (kn != m->kn[k] || ks != m->ks[k]) {
            if (stiffen && L->flips[k] < 255)
                L->flips[k]++;
            idx[n] = k;
            L->x->chg_kn[n] = kn;
            L->x->chg_ks[n] = ks;
            n++;
        }
        if (!L->coulomb[k] && bond_side_dependent(&m->mat, m->state[k]))
            m->tension_side[k] = L->dn[k] > 0 ? 1 : L->dn[k] < 0 ? 0 : m->tension_side[k];
    }
    if (!n)
        return 0;
    L->uv_ok = 0;
    int upd = n <= EVENT_SLIP_REFACTOR_MIN + L->nd / EVENT_SLIP_REFACTOR_DOFS && !L->o->exact;
    return large_regularise(
        L, mech_set_springs(m, n, idx, L->x->chg_kn, L->x->chg_ks, upd, L->x->msg, L->x->msglen));
}

/* The springs of K on the geometry of the last eval: normals, contact
 * points and bn, bs (the gradients of dn and ds there), then K's values
 * afresh (the factor is left as it is). */
void large_put_geometry(large_ctx *L)
{
    mech_system *m = L->m;
    for (size_t k = 0; k < L->nb; k++) {
        int64_t a = m->ba[k], b = m->bb[k];
        m->nx[k] = L->gnx[k], m->ny[k] = L->gny[k];
        m->cx[k] = L->gcx[k], m->cy[k] = L->gcy[k];
        if (b < 0)
            continue;
        double *bn = m->bn + 6 * k, *bs = m->bs + 6 * k;
        double nx = L->gnx[k], ny = L->gny[k], tx = -ny, ty = nx, c0 = L->c0[k];
        double sc = L->gdist[k] > 0 ? c0 / L->gdist[k] : 1;
        double la0 = law_lever_arm(m->gr[a], m->gr[b], c0), lb0 = c0 - la0;
        bn[0] = -nx, bn[1] = -ny, bn[2] = 0, bn[3] = nx, bn[4] = ny, bn[5] = 0;
        bs[0] = -tx * sc, bs[1] = -ty * sc, bs[2] = -la0, bs[3] = tx * sc, bs[4] = ty * sc,
        bs[5] = -lb0;
        if (m->offset && m->offset[k] != 0) /* a flat joint's element (its point: eval's) */
            joint_element_grads(m->offset[k], tx, ty, bn, NULL, NULL);
    }
    mech_reassemble(m);
}

/* The 6 x 6 initial-stress block of grain-grain spring k on its local
 * dofs, from the forces of the last eval: the second derivatives of
 * dn = |d| - |d0| and ds = c0 turn(d) on the relative translation D,
 * fn (I - n n') / |d| and -fs c0 (t n' + n t') / |d|^2, on [u_a; u_b] as
 * [H -H; -H H].  0 when the spring has none. */
static int ksigma_block(const large_ctx *L, size_t k, double ks[36])
{
    const mech_system *m = L->m;
    if (!m->active[k] || m->bb[k] < 0 || (L->fn[k] == 0 && L->fs[k] == 0))
        return 0;
    double nx = L->gnx[k], ny = L->gny[k], tx = -ny, ty = nx, dist = L->gdist[k];
    double a = L->fn[k] / dist, c = -L->fs[k] * L->c0[k] / (dist * dist);
    double H[2][2] = {{a * tx * tx + c * 2 * tx * nx, a * tx * ty + c * (tx * ny + nx * ty)},
                      {a * ty * tx + c * (ty * nx + ny * tx), a * ty * ty + c * 2 * ty * ny}};
    memset(ks, 0, 36 * sizeof *ks);
    const int pos[2][2] = {{0, 1}, {3, 4}};
    for (int i = 0; i < 2; i++)
        for (int j = 0; j < 2; j++)
            for (int p = 0; p < 2; p++)
                for (int q = 0; q < 2; q++)
                    ks[6 * pos[i][p] + pos[j][q]] = (i == j ? 1 : -1) * H[p][q];
    return 1;
}

/* The initial-stress stiffness K_sigma of the forces of the last eval
 * in K's pattern: with K's springs on bn, bs it is the Hessian of the
 * springs' energy, Newton's tangent (Coulomb contacts: their secant). */
static void ksigma_values(large_ctx *L, double *x)
{
    mech_system *m = L->m;
    size_t nnz = mech_K_nnz(m);
    memset(x, 0, nnz * sizeof *x);
    double ks[36];
    for (size_t k = 0; k < L->nb; k++) {
        if (!ksigma_block(L, k, ks))
            continue;
        const int64_t *d = m->sdof + 6 * k;
        for (int p = 0; p < 6; p++)
            for (int q = 0; q < 6; q++)
                if (d[p] >= 0 && d[q] >= 0 && d[p] <= d[q])
                    x[mech_sparse_pos(&m->K, d[p], d[q])] += ks[6 * p + q];
    }
}

/* ---- the consistent tangent of sliding contacts (LU: factor.h) ----
 * A sliding Coulomb contact carries fs = sign(fs) mu |fn| = -sign(fs) mu
 * kn dn: its shear force follows its normal motion, d fs = -sign(fs) mu kn
 * d dn, and d f_int holds bs (-sign(fs) mu kn) bn' beside the springs'
 * kn bn bn' + ks bs bs' and K_sigma.  That term has no symmetric
 * counterpart (friction is not associated), so this tangent is factored
 * by LU: the exact Jacobian of R on the piecewise smooth return mapping
 * (a semi-smooth Newton on the contact statuses of the trial state). */

/* The gradients bn, bs of spring k's dn, ds at the last eval (eval's). */
static void spring_grads(const large_ctx *L, size_t k, double bn[6], double bs[6])
{
    const mech_system *m = L->m;
    int64_t a = m->ba[k], b = m->bb[k];
    memset(bn, 0, 6 * sizeof *bn);
    memset(bs, 0, 6 * sizeof *bs);
    double nx = L->gnx[k], ny = L->gny[k];
    if (b < 0) {
        bn[0] = -nx, bn[1] = -ny;
        bn[2] = (b == WALL_BOTTOM || b == WALL_TOP) ? ny : nx;
        if (m->platen_friction > 0) /* the platen's shear spring (spring_geometry) */
            memcpy(bs, m->bs + 6 * k, 6 * sizeof *bs);
        return;
    }
    double tx = -ny, ty = nx, c0 = L->c0[k], sc = c0 / L->gdist[k];
    double la0 = law_lever_arm(m->gr[a], m->gr[b], c0), lb0 = c0 - la0;
    bn[0] = -nx, bn[1] = -ny, bn[3] = nx, bn[4] = ny;
    bs[0] = -tx * sc, bs[1] = -ty * sc, bs[2] = -la0, bs[3] = tx * sc, bs[4] = ty * sc,
    bs[5] = -lb0;
    if (m->offset && m->offset[k] != 0) /* a flat joint's element */
        joint_element_grads(m->offset[k], tx, ty, bn, NULL, NULL);
}

void large_lu_drop(lu_tangent *T)
{
    mech_lu_free(T->lu);
    mech_lu_free(T->pre);
    krylov_ws_free(&T->ws);
    free(T->Ap), free(T->Ai), free(T->Ax), free(T->uf), free(T->r0), free(T->x0), free(T->pos);
    memset(T, 0, sizeof *T);
}

/* The full pattern of K (both triangles, rows sorted in each column),
 * rebuilt when K's pattern changed (contacts added). */
void large_lu_pattern(large_ctx *L)
{
    lu_tangent *T = &L->lu;
    const int64_t *K = mech_K_colptr(L->m), *Kp = K, *Ki = mech_K_rows(L->m);
    int64_t n = (int64_t)L->m->ndof, nz = Kp[n];
    if (T->Ap && T->K == K && T->nnz_K == (size_t)nz && T->n == n)
        return;
    /* a new pattern wants a new analysis; the last numeric factor stays,
     * the preconditioner of the new pattern's tangent (the same dofs) */
    mech_lu *pre = mech_lu_has_factor(T->lu) ? T->lu : T->pre;
    int64_t pre_n = mech_lu_has_factor(T->lu) ? T->n : T->pre_n;
    if (pre == T->lu)
        T->lu = NULL;
    else
        T->pre = NULL;
    krylov_ws ws = T->ws; /* kept: the same order */
    int want_fresh = T->want_fresh;
    memset(&T->ws, 0, sizeof T->ws);
    large_lu_drop(T);
    T->ws = ws, T->want_fresh = want_fresh;
    if (pre_n == n)
        T->pre = pre, T->pre_n = pre_n;
    else
        mech_lu_free(pre);
    T->n = n, T->K = K, T->nnz_K = (size_t)nz;
    T->Ap = xcalloc((size_t)n + 1, sizeof *T->Ap);
    int64_t *next = xcalloc((size_t)n + 1, sizeof *next);
    for (int64_t j = 0; j < n; j++)
        for (int64_t p = Kp[j]; p < Kp[j + 1]; p++)
            T->Ap[j + 1]++, T->Ap[Ki[p] + 1] += Ki[p] != j;
    for (int64_t j = 0; j < n; j++)
        T->Ap[j + 1] += T->Ap[j];
    size_t nfull = (size_t)T->Ap[n];
    T->Ai = xcalloc(nfull ? nfull : 1, sizeof *T->Ai);
    T->Ax = xcalloc(nfull ? nfull : 1, sizeof *T->Ax);
    T->uf = xcalloc(n ? (size_t)n : 1, sizeof *T->uf);
    memcpy(next, T->Ap, (size_t)n * sizeof *next);
    for (int64_t j = 0; j < n; j++) /* the upper part: rows <= j */
        for (int64_t p = Kp[j]; p < Kp[j + 1]; p++)
            T->Ai[next[j]++] = Ki[p];
    for (int64_t j = 0; j < n; j++) /* the lower part: rows > i, ascending */
        for (int64_t p = Kp[j]; p < Kp[j + 1]; p++)
            if (Ki[p] != j)
                T->Ai[next[Ki[p]]++] = j;
    free(next);
}

/* Position of (row i, column j) in the full pattern; -1 if absent. */
static int64_t lu_pos(const lu_tangent *T, int64_t i, int64_t j)
{
    int64_t lo = T->Ap[j], hi = T->Ap[j + 1] - 1;
    while (lo <= hi) {
        int64_t mid = lo + (hi - lo) / 2;
        if (T->Ai[mid] == i)
            return mid;
        if (T->Ai[mid] < i)
            lo = mid + 1;
        else
            hi = mid - 1;
    }
    return -1;
}

/* A = d f_int / dU at the last eval (the wanted tangents kn_t, ks_t, the
 * sliding coupling, K_sigma, bending, pins) into L->lu.Ax; consistent 0:
 * the symmetric tangent instead (each contact on the limit with its
 * floored secant ks_t and no coupling, as the CHOLMOD factor has it). */
void large_lu_assemble(large_ctx *L, int consistent)
{
    const mech_system *m = L->m;
    lu_tangent *T = &L->lu;
    memset(T->Ax, 0, (size_t)T->Ap[T->n] * sizeof *T->Ax);
    if (T->npos != L->nb) { /* each spring's 36 places in the pattern, found once */
        T->pos = xrealloc(T->pos, (L->nb ? L->nb : 1) * 36 * sizeof *T->pos);
        for (size_t k = T->npos; k < L->nb; k++) {
            const int64_t *d = m->sdof + 6 * k;
            for (int p = 0; p < 36; p++)
                T->pos[36 * k + p] = d[p / 6] >= 0 && d[p % 6] >= 0 ? lu_pos(T, d[p / 6], d[p % 6]) : -1;
        }
        T->npos = L->nb;
    }
    double bn[6], bs[6], kg[36];
    for (size_t k = 0; k < L->nb; k++) {
        if (!m->active[k])
            continue;
        const int64_t *d = m->sdof + 6 * k;
        spring_grads(L, k, bn, bs);
        double kn = L->kn_t[k], ks = L->ks_t[k], kr = m->kr[k], c = 0;
        if (consistent && L->slide[k] && !L->stick) /* on the limit: fs follows fn, not ds */
            ks = 0, c = L->slide[k] == 2 ? 0 : -L->slide[k] * m->mat.friction * kn;
        int geo = ksigma_block(L, k, kg);
        for (int p = 0; p < 6; p++) {
            if (d[p] < 0)
                continue;
            for (int q = 0; q < 6; q++) {
                if (d[q] < 0)
                    continue;
                double v = kn * bn[p] * bn[q] + ks * bs[p] * bs[q] + c * bs[p] * bn[q];
                if (geo)
                    v += kg[6 * p + q];
                if (kr != 0 && (p == 2 || p == 5) && (q == 2 || q == 5))
                    v += p == q ? kr : -kr;
                int64_t at = v != 0 ? T->pos[36 * k + 6 * p + q] : -1;
                if (at >= 0) /* every spring's block is in K's pattern */
                    T->Ax[at] += v;
            }
        }
    }
    for (size_t p = 0; p < m->npin; p++)
        T->Ax[lu_pos(T, m->pin_dof[p], m->pin_dof[p])] += m->pin_k[p];
}

/* A fresh LU factor of the assembled tangent (the older one goes). */
static int lu_fresh(large_ctx *L)
{
    lu_tangent *T = &L->lu;
    double t0 = dem_seconds();
    if (!T->lu)
        T->lu = mech_lu_new();
    int s = mech_lu_factor(T->lu, T->n, T->Ap, T->Ai, T->Ax);
    double dt = dem_seconds() - t0;
    L->m->t_factor += dt;
    L->st->t_lu_factor += dt;
    L->st->lu_factorizations++;
    mech_lu_free(T->pre);
    T->pre = NULL, T->pre_n = 0;
    T->krylov = 0, T->want_fresh = 0;
    return s;
}

/* The consistent tangent of the last eval, assembled, and its factor:
 * with --solver-lu-reuse 0 a fresh LU (then the solves are direct); else
 * the last LU is kept as GMRES's preconditioner (large_lu_solve), and a
 * fresh one is made only when there is none or the last solve said so
 * (more than --solver-krylov-refactor iterations).  0, or -1 when a
 * fresh factor is singular (or the LU fails). */
int large_lu_factor(large_ctx *L)
{
    lu_tangent *T = &L->lu;
    large_lu_pattern(L);
    large_lu_assemble(L, 1);
    const solver_params *sp = &L->o->solver;
    if (sp->lu_reuse && !T->want_fresh && (mech_lu_has_factor(T->lu) || T->pre)) {
        T->krylov = 1;
        return 0;
    }
    return lu_fresh(L);
}

/* GMRES's operator: y = A x, A the assembled tangent (compressed columns). */
static void lu_apply(void *ctx, const double *x, double *y)
{
    const lu_tangent *T = ctx;
    memset(y, 0, (size_t)T->n * sizeof *y);
    for (int64_t j = 0; j < T->n; j++)
        for (int64_t p = T->Ap[j]; p < T->Ap[j + 1]; p++)
            y[T->Ai[p]] += T->Ax[p] * x[j];
}

/* ... and its preconditioner: the last LU factor. */
static int lu_precond(void *ctx, const double *x, double *y)
{
    const lu_tangent *T = ctx;
    return mech_lu_psolve(mech_lu_has_factor(T->lu) ? T->lu : T->pre, x, y);
}

/* x = A^-1 b with the LU factor, or by GMRES preconditioned with the last
 * one (a solve that does not converge in --solver-krylov-max iterations
 * makes a fresh factor and solves with it); -1 when not finite or the
 * fresh factor is singular. */
int large_lu_solve(large_ctx *L, const double *b, double *x)
{
    lu_tangent *T = &L->lu;
    const solver_params *sp = &L->o->solver;
    double t0 = dem_seconds();
    int s = 0;
    if (T->krylov) {
        /* A^-1 F of the last iteration starts its solve: the tangent moved
         * little, and GMRES corrects from r = F - A uf (the tolerance
         * still relative to |F|) */
        int guess = x == T->uf && T->uf_valid;
        const double *rhs = b;
        size_t n = (size_t)T->n;
        if (guess) {
            T->r0 = T->r0 ? T->r0 : xmalloc(n * sizeof *T->r0);
            T->x0 = T->x0 ? T->x0 : xmalloc(n * sizeof *T->x0);
            lu_apply(T, x, T->r0);
            for (size_t j = 0; j < n; j++)
                T->r0[j] = b[j] - T->r0[j], T->x0[j] = x[j];
            rhs = T->r0;
        }
        double bn = large_norm2(b, n), rn = large_norm2(rhs, n), relres;
        double tol = guess && rn > 0 ? fmin(0.5, sp->krylov_tol * bn / rn) : sp->krylov_tol;
        int it = krylov_gmres(n, lu_apply, lu_precond, T, rhs, x, tol, sp->krylov_max, &T->ws,
                              &relres);
        if (guess)
            for (size_t j = 0; j < n; j++)
                x[j] += T->x0[j];
        L->st->krylov_solves++;
        L->st->krylov_iterations += it > 0 ? it : sp->krylov_max;
        if (it > sp->krylov_refactor)
            T->want_fresh = 1; /* the factor is too far from the tangent: a new one next */
        if (it < 0) {          /* not converged: a fresh factor now, a direct solve */
            L->st->krylov_fallbacks++;
            L->m->t_solve += dem_seconds() - t0;
            if (lu_fresh(L))
                return -1;
            t0 = dem_seconds();
            s = mech_lu_solve(T->lu, b, x);
        }
    } else
        s = mech_lu_solve(T->lu, b, x);
    L->m->t_solve += dem_seconds() - t0;
    if (x == T->uf)
        T->uf_valid = 0;
    if (s)
        return -1;
    for (int64_t j = 0; j < T->n; j++)
        if (!isfinite(x[j]))
            return -1;
    if (x == T->uf)
        T->uf_valid = 1;
    return 0;
}


/* Sliding contacts at the last eval (frictional model only). */
size_t large_sliding_contacts(const large_ctx *L)
{
    size_t n = 0;
    for (size_t k = 0; k < L->nb; k++)
        n += L->m->active[k] && (L->slide[k] == 1 || L->slide[k] == -1);
    return n;
}

/* A fresh tangent on the current geometry (normals, lever arms): the
 * factor of K + K_sigma (Newton's tangent), or of K alone where that is
 * not positive definite (a buckling mode: the restoration's limited steps
 * follow it). */
int large_refresh_tangent(large_ctx *L)
{
    mech_system *m = L->m;
    if (L->o->solver.tangent_reuse && L->sym_factored && !L->sym_want_fresh &&
        !mech_factor_stale(m) && !mech_factor_negative_pivots(m)) {
        /* what a fresh tangent would factor, K on this geometry plus
         * K_sigma of these forces, becomes GMRES's operator (the springs'
         * later changes reach it through K, as they reach the factor by
         * rank updates); the factor stays, its preconditioner */
        large_put_geometry(L);
        for (size_t k = 0; k < L->nb; k++)
            L->nxf[k] = m->nx[k], L->nyf[k] = m->ny[k];
        L->uv_ok = 0;
        size_t nnz = mech_K_nnz(m);
        L->ksig = xrealloc(L->ksig, (nnz ? nnz : 1) * sizeof *L->ksig);
        if (L->no_ksig)
            memset(L->ksig, 0, nnz * sizeof *L->ksig);
        else
            ksigma_values(L, L->ksig);
        L->sym_krylov = 1;
        return 0;
    }
    L->sym_krylov = 0, L->sym_want_fresh = 0;
    large_put_geometry(L);
    for (size_t k = 0; k < L->nb; k++)
        L->nxf[k] = m->nx[k], L->nyf[k] = m->ny[k];
    L->uv_ok = 0;
    L->st->geometry_refactors++;
    size_t nnz = mech_K_nnz(m);
    L->ksig = xrealloc(L->ksig, (nnz ? nnz : 1) * sizeof *L->ksig);
    ksigma_values(L, L->ksig);
    int st = L->no_ksig ? EXIT_COLLAPSE : mech_refactor_extra(m, L->ksig, L->x->msg, L->x->msglen);
    if (st == EXIT_COLLAPSE || st == EXIT_SINGULAR || (!st && mech_factor_negative_pivots(m))) {
        L->st->tangent_indefinite += !L->no_ksig;
        st = large_regularise(L, mech_refactor(m, L->x->msg, L->x->msglen));
    }
    L->sym_factored = !st;
    return st;
}

/* The symmetric preconditioner: the Cholesky factor's solve. */
static int sym_precond(void *ctx, const double *x, double *y)
{
    large_ctx *L = ctx;
    return mech_solve_rhs(L->m, x, y, L->x->msg, L->x->msglen);
}

/* ... and the operator: y = (K + K_sigma) x, both in K's upper triangle. */
static void sym_apply(void *ctx, const double *x, double *y)
{
    const large_ctx *L = ctx;
    const int64_t *Kp = mech_K_colptr(L->m), *Ki = mech_K_rows(L->m);
    const double *Kx = mech_K_values(L->m), *Sx = L->ksig;
    memset(y, 0, L->nd * sizeof *y);
    for (size_t j = 0; j < L->nd; j++)
        for (int64_t p = Kp[j]; p < Kp[j + 1]; p++) {
            size_t i = (size_t)Ki[p];
            double v = Kx[p] + Sx[p];
            y[i] += v * x[j];
            if (i != j)
                y[j] += v * x[i];
        }
}

/* x = T^-1 b, T the symmetric tangent: with the factor when it is T's
 * (direct), else by GMRES on T (K + K_sigma of the last skipped refresh,
 * sym_apply) preconditioned by the factor; a solve that does not
 * converge in --solver-krylov-max iterations makes the fresh tangent and
 * solves with it, one that takes more than --solver-krylov-refactor asks
 * for a fresh one at the next refresh. */
int large_sym_solve(large_ctx *L, const double *b, double *x)
{
    mech_system *m = L->m;
    const solver_params *sp = &L->o->solver;
    if (L->sym_krylov && !mech_factor_stale(m)) {
        double t0 = dem_seconds(), relres;
        int it = krylov_gmres(L->nd, sym_apply, sym_precond, L, b, x, sp->krylov_tol,
                              sp->krylov_max, &L->lu.ws, &relres);
        m->t_solve += dem_seconds() - t0;
        L->st->krylov_solves++;
        L->st->krylov_iterations += it > 0 ? it : sp->krylov_max;
        if (it > sp->krylov_refactor)
            L->sym_want_fresh = 1;
        int ok = it >= 0;
        for (size_t j = 0; ok && j < L->nd; j++)
            ok = isfinite(x[j]);
        if (ok)
            return 0;
        L->st->krylov_fallbacks++;
        L->sym_want_fresh = 1;
        int st = large_refresh_tangent(L);
        if (st)
            return st;
    }
    return mech_solve_rhs(m, b, x, L->x->msg, L->x->msglen);
}

/* Largest turn (radians) of a spring normal since the last factorization. */
double large_turn_since_factor(const large_ctx *L)
{
    const mech_system *m = L->m;
    double worst = 0;
    for (size_t k = 0; k < L->nb; k++) {
        if (!m->active[k] || m->bb[k] < 0)
            continue;
        double c = m->nx[k] * L->nxf[k] + m->ny[k] * L->nyf[k];
        double s = m->nx[k] * L->nyf[k] - m->ny[k] * L->nxf[k];
        double t = fabs(atan2(s, c));
        if (t > worst)
            worst = t;
    }
    return worst;
}

/* The factor after low-rank changes: K_sigma of the forces before a
 * spring softened may leave it indefinite; then a fresh tangent. */
int large_tangent_check(large_ctx *L)
{
    if (!mech_factor_negative_pivots(L->m))
        return 0;
    return large_refresh_tangent(L);
}

int large_unit_solve(large_ctx *L)
{
    if (L->uv_ok)
        return 0;
    int st = large_tangent_check(L), by_krylov = L->sym_krylov;
    if (!st)
        st = large_sym_solve(L, L->m->F, L->uv);
    if (!st && by_krylov && L->sym_krylov) {
        /* K + K_sigma of this state may be indefinite along the load,
         * where a fresh tangent is K alone: F'u_v <= 0 (or a platen that
         * does not move) then asks for the fresh one */
        double fu = 0;
        for (size_t j = 0; j < L->nd; j++)
            fu += L->m->F[j] * L->uv[j];
        if (!(fu > 0) || (L->o->control == EVENT_CONTROL_DISPLACEMENT &&
                          !(-L->uv[L->m->dof_top] > 0))) {
            L->sym_want_fresh = 1;
            if (!(st = large_refresh_tangent(L)))
                st = large_sym_solve(L, L->m->F, L->uv);
        }
    }
    if (st)
        return st;
    L->uv_ok = 1;
    if (L->o->control == EVENT_CONTROL_DISPLACEMENT && !(-L->uv[L->m->dof_top] > 0))
        return large_fail_at(L, EXIT_COLLAPSE,
                       "the top platen does not move under its load (compliance %g): no axial "
                       "load-bearing path",
                       -L->uv[L->m->dof_top]);
    return 0;
}

/* The Coulomb contacts' state of the accepted U becomes their reference. */
void large_accept_contacts(large_ctx *L)
{
    for (size_t k = 0; k < L->nb; k++)
        L->ds_c[k] = L->ds[k], L->fs_c[k] = L->fs[k];
    if (L->law.rolling_friction > 0) /* assemble --rolling-friction */
        for (size_t k = L->nb0; k < L->nb; k++)
            L->rot_c[k] = L->rot[k], L->mr_c[k] = L->mr[k];
}

/* ---- contacts between grains that meet ---- */

static int key_cmp(const void *a, const void *b)
{
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return (x > y) - (x < y);
}

static uint64_t pair_key(const large_ctx *L, int64_t a, int64_t b)
{
    return a < b ? (uint64_t)a * L->ng + (uint64_t)b : (uint64_t)b * L->ng + (uint64_t)a;
}

void large_index_pairs(large_ctx *L)
{
    const mech_system *m = L->m;
    free(L->pairs);
    L->pairs = xcalloc(L->nb + 1, sizeof *L->pairs);
    L->npairs = 0;
    for (size_t k = L->nb0; k < L->nb; k++) /* the contacts formed (a bond is no contact) */
        if (m->bb[k] >= 0)
            L->pairs[L->npairs++] = pair_key(L, m->ba[k], m->bb[k]);
    qsort(L->pairs, L->npairs, sizeof *L->pairs, key_cmp);
}

typedef struct {
    large_ctx *L;
    double margin;
    int64_t *a, *b;
    size_t n, cap;
} scan_ctx;

static int scan_pair(size_t i, size_t j, double d2, void *vc)
{
    scan_ctx *c = vc;
    large_ctx *L = c->L;
    const mech_system *m = L->m;
    if (m->gdof[i] < 0 || m->gdof[j] < 0)
        return 0;
    double ri = m->gr[i], rj = m->gr[j];
    if (sqrt(d2) > ri + rj + c->margin * fmin(ri, rj))
        return 0;
    uint64_t key = pair_key(L, (int64_t)i, (int64_t)j);
    if (bsearch(&key, L->pairs, L->npairs, sizeof key, key_cmp))
        return 0;
    if (c->n == c->cap) {
        c->cap = 2 * c->cap + 64;
        c->a = xrealloc(c->a, c->cap * sizeof *c->a);
        c->b = xrealloc(c->b, c->cap * sizeof *c->b);
    }
    c->a[c->n] = (int64_t)i, c->b[c->n] = (int64_t)j;
    c->n++;
    return 0;
}

void large_grow_arrays(large_ctx *L, size_t old, size_t nb)
{
    /* the new springs' entries start at zero: a contact's flip count (and
     * every state its first restoration reads before it writes) must not
     * be what the heap held (valgrind: the flips of the contacts found
     * within a restoration were read uninitialised by
     * large_apply_tangent: its stiffening rule followed the heap) */
#define G(p)                                                                                   \
    ((p) = xrealloc((p), (nb ? nb : 1) * sizeof *(p)),                                         \
     nb > old ? (void)memset((p) + old, 0, (nb - old) * sizeof *(p)) : (void)0)
    G(L->d0x), G(L->d0y), G(L->c0), G(L->len0), G(L->dn), G(L->ds), G(L->fn), G(L->fs), G(L->ds_c);
    G(L->fs_c), G(L->kn_t), G(L->ks_t), G(L->ks_e), G(L->nxf), G(L->nyf), G(L->coulomb), G(L->flips);
    G(L->slide);
    G(L->gnx), G(L->gny), G(L->gdist), G(L->gcx), G(L->gcy);
    G(L->rot), G(L->rot_c), G(L->mr), G(L->mr_c), G(L->kr_t);
    G(L->x->chg), G(L->x->chg_kn), G(L->x->chg_ks);
#undef G
}

/* The gap of grain g to the platen of wall code c at the last eval. */
static double platen_gap(const large_ctx *L, size_t g, int64_t c)
{
    const mech_system *m = L->m;
    double r = m->gr[g], ur = m->dof_right >= 0 ? L->U[m->dof_right] : 0;
    switch (c) {
    case WALL_BOTTOM: return L->yc[g] - r;
    case WALL_TOP: return L->ytop - L->yc[g] - r;
    case WALL_LEFT: return L->xc[g] - r;
    default: return L->W + ur - L->xc[g] - r;
    }
}

/* Every grain a body, at the platens too: a grain closer than `margin`
 * times its radius to a platen of the specimen (one that the stream's
 * springs have: a membrane side has none) that nothing holding in
 * compression links it to yet becomes a candidate contact with it (c->a
 * the grain, c->b the wall code), so that a free grain the skeleton pushes
 * does not pass through, nor a bonded one pressed through its soft bond
 * (an intact platen bond's gap is 1e-7-1e-4 mm: a contact beside it would
 * close at once and make the bond's stiffness a kink; measured: 122 s of
 * CPU to 1.2 % strain on seed 4101 with such contacts, 56 s without). */
static void scan_platens(scan_ctx *c)
{
    const large_ctx *L = c->L;
    const mech_system *m = L->m;
    unsigned walls = 0, *linked = xcalloc(L->ng ? L->ng : 1, sizeof *linked);
    for (size_t k = 0; k < L->nb; k++)
        if (m->bb[k] < 0) {
            /* a contact formed, or a spring of the stream that holds in
             * compression (intact, shear-failed: Kn in compression; a
             * frictional contact); a soft one (a failed bond's residual
             * springs) leaves its grain to meet the platen by a contact */
            int st = m->state[k];
            if (k >= L->nb0 || (m->active[k] && (st == BOND_INTACT || st == BOND_SHEAR ||
                                                 st == BOND_CONTACT)))
                linked[m->ba[k]] |= 1u << (-1 - m->bb[k]);
            if (k < L->nb0 && m->active[k])
                walls |= 1u << (-1 - m->bb[k]);
        }
    for (size_t g = 0; g < L->ng; g++) {
        if (m->gdof[g] < 0)
            continue;
        for (int64_t w = WALL_BOTTOM; w >= WALL_RIGHT; w--) {
            unsigned bit = 1u << (-1 - w);
            if (!(walls & bit) || (linked[g] & bit) ||
                platen_gap(L, g, w) > c->margin * m->gr[g])
                continue;
            if (c->n == c->cap) {
                c->cap = 2 * c->cap + 64;
                c->a = xrealloc(c->a, c->cap * sizeof *c->a);
                c->b = xrealloc(c->b, c->cap * sizeof *c->b);
            }
            c->a[c->n] = (int64_t)g, c->b[c->n] = w;
            c->n++;
        }
    }
    free(linked);
}

/* Candidate contacts: the pairs of load-bearing grains closer than
 * `margin` times the smaller radius that no spring links yet become
 * contact springs (open: no stiffness until they touch), and the grains
 * as close to a platen (scan_platens).  Their rest length is ra + rb (a
 * platen's: the gap 0, counted from the packed gap).  *added: how many. */
int large_scan_contacts(large_ctx *L, double margin, size_t *added)
{
    mech_system *m = L->m;
    double rmax = 0;
    for (size_t g = 0; g < L->ng; g++)
        rmax = fmax(rmax, m->gr[g]);
    cell_grid cg;
    double cut = 2 * rmax * (1 + margin);
    cells_build(&cg, L->ng, L->xc, L->yc, cut);
    scan_ctx c = {.L = L, .margin = margin};
    cells_for_each_pair(&cg, cut, scan_pair, &c);
    cells_free(&cg);
    scan_platens(&c);
    *added = c.n;
    if (!c.n)
        return 0;
    double *kn0 = xcalloc(c.n, sizeof *kn0), *ks0 = xcalloc(c.n, sizeof *ks0);
    double *w = xcalloc(c.n, sizeof *w);
    for (size_t i = 0; i < c.n; i++) {
        kn0[i] = L->kn_contact, ks0[i] = L->ks_contact;
        w[i] = c.b[i] >= 0 ? fmin(m->gr[c.a[i]], m->gr[c.b[i]]) : m->gr[c.a[i]];
    }
    size_t nb_old = L->nb;
    int st = large_regularise(L, mech_add_springs(m, L->xc, L->yc, c.n, c.a, c.b, kn0, ks0, w,
                                                  BOND_CONTACT, L->x->msg, L->x->msglen));
    free(kn0), free(ks0), free(w);
    /* K's pattern grew (and its factor is K's own now): K_sigma's values
     * of the last skipped refresh (--solver-tangent-reuse) are in the old
     * pattern, so GMRES on them would read past their end; the factor
     * solves directly until the next refresh */
    L->sym_krylov = 0;
    if (!st) {
        L->nb = m->nbond;
        large_grow_arrays(L, nb_old, L->nb);
        for (size_t k = nb_old; k < L->nb; k++) {
            int64_t a = m->ba[k], b = m->bb[k];
            if (b < 0) { /* a platen: dn = the packed gap + its change (large_eval) */
                L->d0x[k] = L->d0y[k] = L->len0[k] = 0;
                L->c0[k] = -wall_dn(L, L->U, k) + platen_gap(L, (size_t)a, b);
            } else {
                L->d0x[k] = L->gx0[b] - L->gx0[a], L->d0y[k] = L->gy0[b] - L->gy0[a];
                L->c0[k] = sqrt(L->d0x[k] * L->d0x[k] + L->d0y[k] * L->d0y[k]);
                L->len0[k] = m->gr[a] + m->gr[b];
            }
            L->ds_c[k] = L->fs_c[k] = 0;
            L->rot[k] = L->rot_c[k] = L->mr[k] = L->mr_c[k] = L->kr_t[k] = 0;
            L->nxf[k] = m->nx[k], L->nyf[k] = m->ny[k];
        }
        /* the contact's ds (and its relative rotation) counts from the
         * state where it was found */
        large_eval(L, L->U, L->lambda);
        for (size_t k = nb_old; k < L->nb; k++)
            L->ds_c[k] = L->ds[k], L->rot_c[k] = L->rot[k];
        large_index_pairs(L);
        L->uv_ok = 0;
    }
    free(c.a), free(c.b);
    return st;
}
