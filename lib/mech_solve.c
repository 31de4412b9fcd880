/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The solves of K u = F (mech.h, section 4.3.3): a full solve with the
 * factor; the correction solve after a few spring changes since the last
 * solution (a sparse forward solve on the elimination tree of the changed
 * rows, a dense back solve); both right-hand sides of a non-proportional
 * load on one factor; iterative refinement (the paper's IMSL LSAQS is
 * Cholesky with iterative refinement). */
#include "mech.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "mech_internal.h"
#include "util.h"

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

/* u = u0 + K^-1 r, r = F - K u0 = -sum over the pending changes of
 * b (dk b'u0) (normal and shear parts), nonzero only at their dofs.  In
 * the factor's order: P r is sparse, L y = P r visits only the elimination
 * tree above its rows, then D L' z = y (dense) and u = u0 + P' z
 * (mech_factor_correct).  0 when accepted (finite, residual <=
 * correction_tol), else 1: the caller solves in full. */
static int correction_solve_rhs(mech_system *m, const double *F, double Fnorm, const double *u0,
                                double *u, double *resid)
{
    size_t n = m->ndof;
    double t0 = dem_seconds();
    int bad = mech_factor_correct(m, u0, u);
    m->t_solve += dem_seconds() - t0;
    if (bad)
        return 1;
    for (size_t j = 0; j < n; j++)
        if (!isfinite(u[j]))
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
    const double *x = mech_factor_solve_F(m);
    if (!x)
        return mech_fail(err, errlen, EXIT_SINGULAR, "CHOLMOD solve failed (status %d)",
                         mech_factor_status(m));
    for (size_t j = 0; j < m->ndof; j++) {
        if (!isfinite(x[j]))
            return mech_fail(err, errlen, EXIT_SINGULAR,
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
    double s = mech_norm2(r, n), sc = mech_norm2(rc, n);
    free(r);
    *res = m->Fnorm > 0 ? s / m->Fnorm : s;
    *resc = m->Fcnorm > 0 ? sc / m->Fcnorm : sc;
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
    int bad;
    if (nvec == 1) {
        double dn, ds, dnc, dsc;
        mech_spring_disp_pair(m, m->pend_k[q1], m->u0, m->u0c, &dn, &ds, &dnc, &dsc);
        double a = shear1 ? ds : dn, ac = shear1 ? dsc : dnc;
        int by_c = a == 0; /* b'u0 = 0: u does not change, u_c does */
        double f = by_c ? 1 : ac / a; /* u gets z (or nothing), u_c gets f z */
        bad = mech_factor_correct_one(m, by_c, f, u, uc);
    } else {
        bad = mech_factor_correct_pair(m, u, uc);
    }
    if (bad) {
        m->t_solve += dem_seconds() - t0;
        return 1;
    }
    int finite = 1;
    for (size_t j = 0; j < n; j++)
        finite &= isfinite(u[j]) && isfinite(uc[j]);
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
    int oom;
    const double *x = mech_factor_solve_pair(m, &oom);
    if (oom)
        return mech_fail(err, errlen, EXIT_DATA, "out of memory in the two-load solve");
    if (!x)
        return mech_fail(err, errlen, EXIT_SINGULAR, "CHOLMOD solve failed (status %d)",
                         mech_factor_status(m));
    for (size_t j = 0; j < n; j++) {
        if (!isfinite(x[j]) || !isfinite(x[n + j]))
            return mech_fail(err, errlen, EXIT_SINGULAR,
                             "the solution is not finite: the stiffness matrix is singular");
        u[j] = x[j];
        uc[j] = x[n + j];
    }
    m->t_solve += dem_seconds() - t0;
    residual_pair(m, u, uc, resid, residc);
    remember_pair(m, u, uc);
    return 0;
}

dem_status mech_refine(mech_system *m, double *u, double *resid, double tol, int max_steps,
                       char *err, size_t errlen)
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
    for (int step = 0; step < max_steps && best_res > tol; step++) {
        double t0 = dem_seconds();
        mech_spring_residual_rhs(m, F, u, r, 0); /* r = F - K u */
        int oom;
        const double *d = mech_factor_solve_refine(m, r, &oom);
        if (oom) {
            st = mech_fail(err, errlen, EXIT_DATA, "out of memory in iterative refinement");
            break;
        }
        if (!d) {
            st = mech_fail(err, errlen, EXIT_SINGULAR, "CHOLMOD solve failed (status %d)",
                           mech_factor_status(m));
            break;
        }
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
            st = mech_fail(err, errlen, EXIT_SINGULAR,
                           "the solution is not finite: the stiffness matrix is singular");
    free(r);
    free(best);
    return st;
}
