/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The initial-stress stiffness of the springs and the stability multiplier
 * of a damage state (stability.h; the derivation is in
 * docs/MODEL-stability.md). */
#include "stability.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_eigen.h>

#include "factor.h"

void stability_spring_ksigma(const mech_system *m, size_t k, double fn, double fs, int terms,
                             double out[36])
{
    memset(out, 0, 36 * sizeof *out);
    if (m->wall[k] || m->bb[k] < 0)
        return; /* a platen spring: exactly linear (stability.h) */
    int64_t a = m->ba[k], b = m->bb[k];
    double nx = m->nx[k], ny = m->ny[k], tx = -ny, ty = nx;
    double D = hypot(m->gx[b] - m->gx[a], m->gy[b] - m->gy[a]);
    double la = (m->cx[k] - m->gx[a]) * nx + (m->cy[k] - m->gy[a]) * ny, lb = D - la;
    /* w_t = e_t . u (relative translation across the branch), w_n = e_n . u */
    const double et[6] = {-tx, -ty, 0, tx, ty, 0}, en[6] = {-nx, -ny, 0, nx, ny, 0};
    for (int p = 0; p < 6; p++)
        for (int q = 0; q < 6; q++) {
            double v = fn / D * et[p] * et[q]; /* N d2(w_t^2 / 2D) */
            if (terms != STABILITY_TERMS_TRANSVERSE)
                v -= fs / D * (en[p] * et[q] + et[p] * en[q]); /* S d2(-w_t w_n / D) */
            out[6 * p + q] = v;
        }
    if (terms == STABILITY_TERMS_FULL) {
        /* N d2 sum_i l_i (theta_i - psi)^2 / 2, psi = w_t / D the branch's rotation */
        double ga[6], gb[6];
        for (int p = 0; p < 6; p++)
            ga[p] = gb[p] = -et[p] / D;
        ga[2] += 1;
        gb[5] += 1;
        for (int p = 0; p < 6; p++)
            for (int q = 0; q < 6; q++)
                out[6 * p + q] += fn * (la * ga[p] * ga[q] + lb * gb[p] * gb[q]);
    }
}

dem_status stability_init(stability_system *s, mech_system *m, int terms, char *err,
                          size_t errlen)
{
    memset(s, 0, sizeof *s);
    s->mode_grain = -1;
    s->test = STABILITY_TEST_CHOLESKY;
    if (terms < STABILITY_TERMS_FULL || terms > STABILITY_TERMS_TRANSVERSE)
        return dem_fail(err, errlen, DEM_EUSAGE, "unknown stability terms %d", terms);
    s->terms = terms;
    size_t nz = mech_K_nnz(m);
    s->ksig = xmalloc_array(nz ? nz : 1, sizeof *s->ksig);
    s->A = xmalloc_array(nz ? nz : 1, sizeof *s->A);
    memcpy(s->ksig, mech_K_values(m), nz * sizeof *s->ksig);
    memcpy(s->A, mech_K_values(m), nz * sizeof *s->A);
    s->mode = xcalloc(m->ndof ? m->ndof : 1, sizeof *s->mode);
    return DEM_OK;
}

void stability_free(stability_system *s, mech_system *m)
{
    (void)m;
    mech_factor_free(s->ldl);
    mech_factor_free(s->llt);
    free(s->ksig), free(s->A), free(s->mode);
    s->ldl = s->llt = NULL;
    s->ksig = s->A = s->mode = NULL;
}

void stability_assemble(stability_system *s, const mech_system *m, const double *u)
{
    double *Sx = s->ksig, ks[36];
    memset(Sx, 0, mech_K_nnz(m) * sizeof *Sx);
    for (size_t k = 0; k < m->nbond; k++) {
        if (!m->active[k] || m->bb[k] < 0)
            continue;
        double dn, ds;
        mech_spring_disp(m, k, u, &dn, &ds);
        stability_spring_ksigma(m, k, m->kn[k] * dn, m->ks[k] * ds, s->terms, ks);
        const int64_t *d = m->sdof + 6 * k;
        for (int p = 0; p < 6; p++) {
            if (d[p] < 0)
                continue;
            for (int q = 0; q < 6; q++)
                if (d[q] >= 0 && d[p] <= d[q])
                    Sx[mech_sparse_pos(&m->K, d[p], d[q])] += ks[6 * p + q];
        }
    }
}

/* A = K + mu K_sigma */
static void form_A(stability_system *s, const mech_system *m, double mu)
{
    size_t nz = mech_K_nnz(m);
    const double *Kx = mech_K_values(m), *Sx = s->ksig;
    double *Ax = s->A;
    for (size_t i = 0; i < nz; i++)
        Ax[i] = Kx[i] + mu * Sx[i];
}

long stability_negative_pivots(stability_system *s, mech_system *m, double mu, char *err,
                               size_t errlen)
{
    if (!s->ldl)
        s->ldl = mech_factor_twin(m->factor, 0);
    form_A(s, m, mu);
    int st = mech_factor_twin_factorize(s->ldl, s->A);
    if (st == -1) {
        dem_fail(err, errlen, DEM_EDATA, "out of memory in the stability check");
        return -1;
    }
    s->factorizations++;
    if (st) {
        dem_fail(err, errlen, DEM_ESINGULAR,
                 "CHOLMOD factorization failed in the stability check (status %d)",
                 mech_factor_last_status(s->ldl));
        return -1;
    }
    /* a zero pivot stops LDL': singular at mu, counted as one */
    return mech_factor_nonpositive_pivots(s->ldl);
}

int stability_posdef(stability_system *s, mech_system *m, double mu, char *err, size_t errlen)
{
    /* its own analysis at the first call: K's pattern, the permutation of
     * K's factor (mech_factor_twin) */
    if (!s->llt)
        s->llt = mech_factor_twin(m->factor, 1);
    form_A(s, m, mu);
    int st = mech_factor_twin_factorize(s->llt, s->A);
    if (st == -2) {
        mech_factor_free(s->llt);
        s->llt = NULL;
        dem_fail(err, errlen, DEM_EDATA,
                 "CHOLMOD analysis failed in the stability check (status %d)",
                 mech_factor_last_status(m->factor));
        return -1;
    }
    s->factorizations++;
    if (st) {
        dem_fail(err, errlen, DEM_ESINGULAR,
                 "CHOLMOD factorization failed in the stability check (status %d)",
                 mech_factor_last_status(s->llt));
        return -1;
    }
    return mech_factor_completed(s->llt);
}

/* y = A x for a symmetric A of K's pattern (upper triangle) and values Ax. */
static void sym_mult(const mech_system *m, const double *Ax, const double *x, double *y)
{
    const int64_t *Ap = mech_K_colptr(m), *Ai = mech_K_rows(m);
    size_t n = m->ndof;
    memset(y, 0, n * sizeof *y);
    for (size_t j = 0; j < n; j++)
        for (int64_t p = Ap[j]; p < Ap[j + 1]; p++) {
            size_t i = (size_t)Ai[p];
            y[i] += Ax[p] * x[j];
            if (i != j)
                y[j] += Ax[p] * x[i];
        }
}

/* The Rayleigh quotient phi'K phi / (-phi'K_sigma phi) of the pencil: an
 * upper bound of the smallest positive multiplier for any phi with
 * -phi'K_sigma phi > 0 (INFINITY otherwise).  b: scratch (ndof). */
static double rayleigh(const stability_system *s, const mech_system *m, const double *phi,
                       double *b)
{
    size_t n = m->ndof;
    double num = 0, den = 0;
    sym_mult(m, mech_K_values(m), phi, b);
    for (size_t j = 0; j < n; j++)
        num += phi[j] * b[j];
    sym_mult(m, s->ksig, phi, b);
    for (size_t j = 0; j < n; j++)
        den -= phi[j] * b[j];
    return den > 0 && num > 0 ? num / den : INFINITY;
}

/* s->mode is a buckling mode: its load-bearing grain of largest |(ux, uy)| */
static void set_mode_grain(stability_system *s, const mech_system *m)
{
    const double *phi = s->mode;
    double best = -1;
    s->have_mode = 1;
    s->mode_grain = -1;
    for (size_t g = 0; g < m->ngrain; g++) {
        if (m->gdof[g] < 0)
            continue;
        double a = hypot(phi[m->gdof[g]], phi[m->gdof[g] + 1]);
        if (a > best)
            best = a, s->mode_grain = (int64_t)g;
    }
}

static double dot(const double *a, const double *b, size_t n)
{
    double t = 0;
    for (size_t j = 0; j < n; j++)
        t += a[j] * b[j];
    return t;
}

/* LOBPCG's basis [x, w, p] (x K-normalized in V[0]): w (q 1) and, with np,
 * p (q 2) K-orthonormalized against the vectors before them, a vector
 * dependent on the basis to rounding dropped.  Returns the basis size. */
static int lobpcg_basis(double **V, double **KV, double **BV, int np, double theta, size_t n)
{
    int nb = 1;
    for (int q = 1; q < 2 + np; q++) { /* w (q 1), then p (q 2) */
        /* dependent on the basis, to rounding: w below 1e-13 theta (the
         * residual's scale), p cancelled to 1e-8 of its K-norm */
        double floor2 = q == 1 ? 1e-26 * theta * theta : 1e-16 * dot(V[q], KV[q], n);
        for (int i = 0; i < q; i++) {
            if (i >= nb)
                break;
            double c = dot(V[i], KV[q], n);
            for (size_t j = 0; j < n; j++)
                V[q][j] -= c * V[i][j], KV[q][j] -= c * KV[i][j], BV[q][j] -= c * BV[i][j];
        }
        double nk2 = dot(V[q], KV[q], n);
        if (!(nk2 > floor2) || !isfinite(nk2))
            continue;
        double nk = sqrt(nk2);
        if (q != nb) { /* close the gap left by a vanished vector */
            double *t;
            t = V[nb], V[nb] = V[q], V[q] = t;
            t = KV[nb], KV[nb] = KV[q], KV[q] = t;
            t = BV[nb], BV[nb] = BV[q], BV[q] = t;
        }
        for (size_t j = 0; j < n; j++)
            V[nb][j] /= nk, KV[nb][j] /= nk, BV[nb][j] /= nk;
        nb++;
    }
    return nb;
}

/* The buckling mode of the current state from the last one, without a
 * factorization of K + mu K_sigma: LOBPCG (one vector; Knyazev 2001) for
 * the largest theta of (-K_sigma) x = theta K x, preconditioned with K's
 * own factor (current), until theta changes by less than
 * STABILITY_LOBPCG_TOL relative or STABILITY_LOBPCG_ITERATIONS.  The
 * result in s->mode (the sign of the last mode, unit inf-norm; s->mode_grain)
 * and its Rayleigh quotient phi'K phi / (-phi'K_sigma phi), recomputed
 * afresh, in *rq: an upper bound of the multiplier whatever the
 * convergence (INFINITY if none).  0, or DEM_ESINGULAR / DEM_EDATA. */
static dem_status lobpcg_mode(stability_system *s, mech_system *m, double *rq, char *err,
                       size_t errlen)
{
    size_t n = m->ndof;
    gsl_eigen_symmv_workspace *ws = gsl_eigen_symmv_alloc(3);
    if (!ws)
        return dem_fail(err, errlen, DEM_EDATA, "out of memory in the stability check");
    /* the basis [x, w, p] and its images under K and B = -K_sigma */
    double *buf = xcalloc(9 * n, sizeof *buf), *r = xcalloc(n ? n : 1, sizeof *r);
    double *V[3] = {buf, buf + n, buf + 2 * n}, *KV[3] = {buf + 3 * n, buf + 4 * n, buf + 5 * n},
           *BV[3] = {buf + 6 * n, buf + 7 * n, buf + 8 * n};
    double *x0 = xcalloc(n, sizeof *x0), *tmp = xcalloc(n, sizeof *tmp);
    memcpy(x0, s->mode, n * sizeof *x0);
    memcpy(V[0], s->mode, n * sizeof *V[0]);
    dem_status st = DEM_OK;
    int np = 0; /* np: p is in the basis */
    double theta = 0;
    /* images of basis vector i, K-normalized; 0 if it vanished */
    for (int it = 0; it <= STABILITY_LOBPCG_ITERATIONS && !st; it++) {
        if (it == 0) {
            sym_mult(m, mech_K_values(m), V[0], KV[0]);
            sym_mult(m, s->ksig, V[0], BV[0]);
            double nk = sqrt(dot(V[0], KV[0], n));
            if (!(nk > 0) || !isfinite(nk))
                break; /* no start: *rq INFINITY below */
            for (size_t j = 0; j < n; j++)
                V[0][j] /= nk, KV[0][j] /= nk, BV[0][j] = -BV[0][j] / nk;
            theta = dot(V[0], BV[0], n);
        }
        /* w = K^-1 (B x - theta K x), K-orthonormalized against x and p */
        for (size_t j = 0; j < n; j++)
            r[j] = BV[0][j] - theta * KV[0][j];
        if (mech_factor_solve(m->factor, r, V[1])) {
            st = dem_fail(err, errlen, DEM_ESINGULAR, "CHOLMOD solve failed in the stability check");
            break;
        }
        sym_mult(m, mech_K_values(m), V[1], KV[1]);
        sym_mult(m, s->ksig, V[1], BV[1]);
        for (size_t j = 0; j < n; j++)
            BV[1][j] = -BV[1][j];
        int nb = lobpcg_basis(V, KV, BV, np, theta, n);
        if (nb == 1)
            break; /* x is an eigenvector to rounding */
        /* Rayleigh-Ritz: the largest eigenpair of H = V'BV (V'KV = I) */
        double H[9], ev[3];
        for (int i = 0; i < nb; i++)
            for (int k = 0; k <= i; k++)
                H[nb * i + k] = H[nb * k + i] = dot(V[i], BV[k], n);
        gsl_matrix_view hv = gsl_matrix_view_array(H, (size_t)nb, (size_t)nb);
        gsl_vector_view evv = gsl_vector_view_array(ev, (size_t)nb);
        double Y[9];
        gsl_matrix_view yv = gsl_matrix_view_array(Y, (size_t)nb, (size_t)nb);
        gsl_eigen_symmv(&hv.matrix, &evv.vector, &yv.matrix, ws);
        int top = 0;
        for (int i = 1; i < nb; i++)
            if (ev[i] > ev[top])
                top = i;
        double c[3] = {0, 0, 0};
        for (int i = 0; i < nb; i++)
            c[i] = Y[nb * i + top];
        /* x = V c; p = the part of x outside the old x */
        for (int img = 0; img < 3; img++) {
            double **S = img == 0 ? V : img == 1 ? KV : BV;
            for (size_t j = 0; j < n; j++) {
                double pj = 0;
                for (int i = 1; i < nb; i++)
                    pj += c[i] * S[i][j];
                tmp[j] = pj;
                S[0][j] = c[0] * S[0][j] + pj;
            }
            memcpy(S[2], tmp, n * sizeof *tmp);
        }
        np = 1;
        double prev = theta;
        theta = ev[top];
        if (it > 0 && fabs(theta - prev) <= STABILITY_LOBPCG_TOL * fabs(theta))
            break;
    }
    *rq = INFINITY;
    if (!st) {
        double big = 0, sg = dot(V[0], x0, n) < 0 ? -1 : 1;
        for (size_t j = 0; j < n; j++)
            big = fmax(big, fabs(V[0][j]));
        if (big > 0) {
            for (size_t j = 0; j < n; j++)
                s->mode[j] = sg * V[0][j] / big;
            *rq = rayleigh(s, m, s->mode, tmp);
            set_mode_grain(s, m);
        }
    }
    free(buf), free(x0), free(tmp), free(r);
    gsl_eigen_symmv_free(ws);
    return st;
}

/* The buckling mode by inverse iteration with the factor of K + mu K_sigma
 * (current in s->llt or s->ldl, by s->test; started from the last mode
 * when there is one), and its Rayleigh quotient. */
static dem_status inverse_iteration(stability_system *s, mech_system *m, double *rq, char *err,
                             size_t errlen)
{
    size_t n = m->ndof;
    double *phi = s->mode, *b = xcalloc(n ? n : 1, sizeof *b), *x = xcalloc(n ? n : 1, sizeof *x);
    if (!s->have_mode)
        for (size_t j = 0; j < n; j++)
            phi[j] = 1 + 0.1 * (double)(j % 7);
    for (int it = 0; it < STABILITY_MODE_ITERATIONS; it++) {
        sym_mult(m, s->ksig, phi, b);
        for (size_t j = 0; j < n; j++)
            b[j] = -b[j];
        if (mech_factor_solve(s->test == STABILITY_TEST_INERTIA ? s->ldl : s->llt, b, x)) {
            free(b), free(x);
            return dem_fail(err, errlen, DEM_ESINGULAR, "CHOLMOD solve failed in the stability check");
        }
        double big = 0;
        for (size_t j = 0; j < n; j++)
            big = fmax(big, fabs(x[j]));
        for (size_t j = 0; j < n; j++)
            phi[j] = big > 0 ? x[j] / big : 0;
    }
    *rq = rayleigh(s, m, phi, b);
    free(b), free(x);
    set_mode_grain(s, m);
    return DEM_OK;
}

/* 0 if K + mu K_sigma is positive definite (no negative pivot), > 0 if
 * not, -1 on failure; by s->test, remembering where the factor is */
static long inertia(stability_system *s, mech_system *m, double mu, char *err, size_t errlen)
{
    long neg;
    if (s->test == STABILITY_TEST_INERTIA)
        neg = stability_negative_pivots(s, m, mu, err, errlen);
    else {
        int pd = stability_posdef(s, m, mu, err, errlen);
        neg = pd < 0 ? -1 : !pd;
    }
    s->factored_mu = mu;
    return neg;
}

/* Bisection of [*lo, *hi] (no negative pivot at lo, some at hi) until
 * hi - lo <= tol hi.  0, or DEM_ESINGULAR. */
static dem_status bisect(stability_system *s, mech_system *m, double *lo, double *hi, double tol,
                  char *err, size_t errlen)
{
    for (int it = 0; it < 200 && *hi - *lo > tol * *hi * (1 + 1e-9); it++) {
        double mid = 0.5 * (*lo + *hi);
        long neg = inertia(s, m, mid, err, errlen);
        if (neg < 0)
            return DEM_ESINGULAR;
        if (neg > 0)
            *hi = mid;
        else
            *lo = mid;
    }
    if (!(*lo > 0))
        return dem_fail(err, errlen, DEM_ESINGULAR,
                    "the stability check found K + mu K_sigma singular for every mu > 0 "
                    "(K itself is not positive definite)");
    return DEM_OK;
}

double stability_mode_bound(stability_system *s, mech_system *m, const double *u)
{
    if (!s->have_mode)
        return INFINITY;
    double t0 = dem_seconds();
    stability_assemble(s, m, u);
    double *b = xcalloc(m->ndof ? m->ndof : 1, sizeof *b);
    double rq = rayleigh(s, m, s->mode, b);
    free(b);
    s->seconds += dem_seconds() - t0;
    return rq;
}

dem_status stability_multiplier(stability_system *s, mech_system *m, const double *u,
                                double ceiling, int beyond, double *mu, char *err,
                                size_t errlen)
{
    double t0 = dem_seconds();
    dem_status st = DEM_OK;
    long neg;
    *mu = INFINITY;
    stability_assemble(s, m, u);
    double lo = 0, hi = INFINITY;
    if (s->have_mode) { /* warm start: the last mode's Rayleigh quotient bounds mu from above */
        double *b = xcalloc(m->ndof ? m->ndof : 1, sizeof *b);
        double rq = rayleigh(s, m, s->mode, b);
        free(b);
        if (rq < ceiling)
            hi = rq;
    }
    if (!isfinite(hi)) {
        if ((neg = inertia(s, m, ceiling, err, errlen)) < 0)
            st = DEM_ESINGULAR;
        else if (neg > 0)
            hi = ceiling;
        else
            for (double c = 2 * ceiling; beyond && c <= STABILITY_SEARCH_MAX * ceiling; c *= 2) {
                if ((neg = inertia(s, m, c, err, errlen)) < 0) {
                    st = DEM_ESINGULAR;
                    break;
                }
                if (neg > 0) {
                    lo = c / 2, hi = c;
                    break;
                }
            }
    }
    int certified = 0;
    if (!st && isfinite(hi) && s->test == STABILITY_TEST_CHOLESKY && s->have_mode &&
        !mech_factor_stale(m)) {
        /* the mode from the last one by LOBPCG with K's factor (no new
         * factorization), its Rayleigh quotient the upper end, and one
         * factorization certifying the lower end at hi (1 - STABILITY_REL_TOL);
         * if that one is not positive definite, the steps below from there */
        double rq = INFINITY;
        st = lobpcg_mode(s, m, &rq, err, errlen);
        if (!st && rq < hi && rq > lo)
            hi = rq;
        double g2 = hi * (1 - STABILITY_REL_TOL);
        if (!st && g2 <= lo)
            certified = 1;
        else if (!st) {
            if ((neg = inertia(s, m, g2, err, errlen)) < 0)
                st = DEM_ESINGULAR;
            else if (neg == 0)
                lo = g2, certified = 1;
            else
                hi = g2;
        }
        s->fast_checks++;
        s->fast_certified += certified;
    }
    if (!st && isfinite(hi) && certified)
        *mu = hi;
    else if (!st && isfinite(hi)) {
        /* a lower end near hi, else bisection to STABILITY_BRACKET_TOL */
        double guess = hi * (1 - STABILITY_BRACKET_TOL);
        if (guess > lo) {
            if ((neg = inertia(s, m, guess, err, errlen)) < 0)
                st = DEM_ESINGULAR;
            else if (neg == 0)
                lo = guess;
            else
                hi = guess;
        }
        if (!st)
            st = bisect(s, m, &lo, &hi, STABILITY_BRACKET_TOL, err, errlen);
        /* the mode from the factor at lo, its Rayleigh quotient an upper bound */
        double rq = INFINITY;
        if (!st && s->factored_mu != lo && (neg = inertia(s, m, lo, err, errlen)) != 0)
            st = neg < 0 ? DEM_ESINGULAR
                         : dem_fail(err, errlen, DEM_ESINGULAR,
                                "the stability check: inertia not reproducible at mu %.17g", lo);
        if (!st)
            st = inverse_iteration(s, m, &rq, err, errlen);
        if (!st && rq < hi && rq > lo)
            hi = rq;
        /* certify the lower end: no negative pivot at hi (1 - STABILITY_REL_TOL) */
        if (!st && hi - lo > STABILITY_REL_TOL * hi) {
            double g2 = hi * (1 - STABILITY_REL_TOL);
            if ((neg = inertia(s, m, g2, err, errlen)) < 0)
                st = DEM_ESINGULAR;
            else if (neg == 0)
                lo = g2;
            else {
                hi = g2;
                st = bisect(s, m, &lo, &hi, STABILITY_REL_TOL, err, errlen);
            }
        }
        if (!st)
            *mu = hi;
    }
    s->seconds += dem_seconds() - t0;
    return st;
}

/* Does element (kind 0 bond, 1 grain) fail at u(alpha) = mu u1 + alpha phi?
 * f0, fp: (fn, fs) of every spring under mu u1 and under phi. */
static int fails_at(const mech_system *m, const size_t *gstart, const size_t *ginc, int kind,
                    size_t id, const double *f0, const double *fp, double alpha)
{
    if (kind == 0) {
        double W = m->width[id];
        return bond_load_factor(&m->mat, (f0[2 * id] + alpha * fp[2 * id]) / W,
                                fabs(f0[2 * id + 1] + alpha * fp[2 * id + 1]) / W,
                                m->wall[id]) <= 1;
    }
    double fmax = 0;
    for (size_t e = gstart[id]; e < gstart[id + 1]; e++) {
        size_t k = ginc[e];
        double f = -(f0[2 * k] + alpha * fp[2 * k]);
        if (bond_bears_compression(&m->mat, m->state[k]) && f > fmax)
            fmax = f;
    }
    return grain_load_factor(&m->mat, m->gr[id], fmax) <= 1;
}

int stability_mode_failure(const stability_system *s, const mech_system *m, const double *u,
                           double mu, const size_t *gstart, const size_t *ginc,
                           const double *lam_g, int *kind, size_t *id, int *mode)
{
    size_t nb = m->nbond, nb1 = nb ? nb : 1;
    double *f0 = xcalloc(2 * nb1, sizeof *f0), *fp = xcalloc(2 * nb1, sizeof *fp);
    double fscale = 0, f0max = 0;
    for (size_t k = 0; k < nb; k++) {
        if (!m->active[k])
            continue;
        double dn, ds;
        mech_spring_disp(m, k, u, &dn, &ds);
        f0[2 * k] = mu * m->kn[k] * dn, f0[2 * k + 1] = mu * m->ks[k] * ds;
        mech_spring_disp(m, k, s->mode, &dn, &ds);
        fp[2 * k] = m->kn[k] * dn, fp[2 * k + 1] = m->ks[k] * ds;
        fscale = fmax(fscale, fmax(fabs(fp[2 * k]), fabs(fp[2 * k + 1])));
        f0max = fmax(f0max, fmax(fabs(f0[2 * k]), fabs(f0[2 * k + 1])));
    }
    double best = INFINITY, a0 = fscale > 0 ? 1e-6 * f0max / fscale : 0;
    int found = 0;
    for (int kd = 0; kd < 2 && a0 > 0; kd++) {
        size_t cnt = kd ? m->ngrain : nb;
        for (size_t e = 0; e < cnt; e++) {
            if (kd == 0 && (!m->active[e] || !bond_checked(&m->mat, m->state[e])))
                continue;
            if (kd == 1 && (m->gdof[e] < 0 || m->fractured[e] || !isfinite(lam_g[e])))
                continue;
            for (int sign = -1; sign <= 1; sign += 2) {
                /* the crossing lies beyond the best so far: skip */
                if (isfinite(best) && !fails_at(m, gstart, ginc, kd, e, f0, fp, sign * best))
                    continue;
                double lo = 0, hi = a0;
                int it = 0;
                while (it <= 80 && !fails_at(m, gstart, ginc, kd, e, f0, fp, sign * hi))
                    lo = hi, hi *= 2, it++;
                if (it > 80)
                    continue; /* the mode never brings it to failure */
                for (int b = 0; b < 60; b++) {
                    double mid = 0.5 * (lo + hi);
                    if (fails_at(m, gstart, ginc, kd, e, f0, fp, sign * mid))
                        hi = mid;
                    else
                        lo = mid;
                }
                if (hi < best) {
                    best = hi, found = 1, *kind = kd, *id = e;
                    double W = kd ? 1 : m->width[e];
                    *mode = kd ? MODE_GRAIN
                               : bond_failure_mode(&m->mat, (f0[2 * e] + sign * hi * fp[2 * e]) / W,
                                                   fabs(f0[2 * e + 1] + sign * hi * fp[2 * e + 1]) / W,
                                                   m->wall[e]);
                }
            }
        }
    }
    free(f0), free(fp);
    return found;
}
