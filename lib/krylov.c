/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Right-preconditioned GMRES (krylov.h; Saad, "Iterative methods for
 * sparse linear systems", 2nd ed., Alg. 9.5 and its flexible variant
 * 9.6): Arnoldi by modified Gram-Schmidt, the least-squares problem by
 * Givens rotations.  With the preconditioner the factor of a nearby
 * matrix, A M^-1 = I + (A - M) M^-1 is the identity plus a perturbation of
 * low rank (springs that changed) or small norm (a turned geometry), and
 * GMRES ends in a few iterations. */
#include "krylov.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "util.h"

void krylov_ws_free(krylov_ws *ws)
{
    free(ws->V), free(ws->Z), free(ws->H), free(ws->cs), free(ws->sn), free(ws->g), free(ws->y);
    free(ws->w);
    memset(ws, 0, sizeof *ws);
}

static void ws_reserve(krylov_ws *ws, size_t n, int maxit)
{
    if (ws->V && ws->n == n && ws->maxit >= maxit)
        return;
    krylov_ws_free(ws);
    size_t k = (size_t)maxit;
    ws->n = n, ws->maxit = maxit;
    ws->V = xmalloc((k + 1) * (n ? n : 1) * sizeof *ws->V);
    ws->Z = xmalloc(k * (n ? n : 1) * sizeof *ws->Z);
    ws->H = xcalloc((k + 1) * k, sizeof *ws->H);
    ws->cs = xcalloc(k, sizeof *ws->cs), ws->sn = xcalloc(k, sizeof *ws->sn);
    ws->g = xcalloc(k + 1, sizeof *ws->g), ws->y = xcalloc(k, sizeof *ws->y);
    ws->w = xmalloc((n ? n : 1) * sizeof *ws->w);
}

static double dot(const double *a, const double *b, size_t n)
{
    double s = 0;
    for (size_t i = 0; i < n; i++)
        s += a[i] * b[i];
    return s;
}

/* x = Z y over the first k columns; *relres the true residual of x. */
static int finish(size_t n, krylov_apply A, void *ctx, const double *b, double *x, int k,
                  krylov_ws *ws, double bnorm, double *relres)
{
    for (int i = k - 1; i >= 0; i--) { /* back substitution on the rotated H */
        double s = ws->g[i];
        for (int j = i + 1; j < k; j++)
            s -= ws->H[(size_t)j * (ws->maxit + 1) + i] * ws->y[j];
        ws->y[i] = s / ws->H[(size_t)i * (ws->maxit + 1) + i];
    }
    memset(x, 0, n * sizeof *x);
    for (int j = 0; j < k; j++) {
        const double *z = ws->Z + (size_t)j * n;
        for (size_t i = 0; i < n; i++)
            x[i] += ws->y[j] * z[i];
    }
    A(ctx, x, ws->w);
    double r = 0;
    for (size_t i = 0; i < n; i++)
        r += (b[i] - ws->w[i]) * (b[i] - ws->w[i]);
    *relres = sqrt(r) / bnorm;
    return isfinite(*relres) ? 0 : -2;
}

int krylov_gmres(size_t n, krylov_apply A, krylov_precond M, void *ctx, const double *b, double *x,
                 double tol, int maxit, krylov_ws *ws, double *relres)
{
    double bnorm = sqrt(dot(b, b, n));
    *relres = 0;
    if (!(bnorm > 0)) {
        memset(x, 0, n * sizeof *x);
        return isfinite(bnorm) ? 0 : -2;
    }
    ws_reserve(ws, n, maxit);
    size_t ld = (size_t)ws->maxit + 1; /* H is column-major, ld rows */
    for (size_t i = 0; i < n; i++)
        ws->V[i] = b[i] / bnorm;
    memset(ws->g, 0, ld * sizeof *ws->g);
    ws->g[0] = bnorm;
    int k = 0;
    for (; k < maxit; k++) {
        double *v = ws->V + (size_t)k * n, *z = ws->Z + (size_t)k * n, *h = ws->H + (size_t)k * ld;
        double *vn = ws->V + (size_t)(k + 1) * n;
        if (M(ctx, v, z))
            return -2;
        A(ctx, z, vn);
        for (int j = 0; j <= k; j++) { /* modified Gram-Schmidt */
            const double *vj = ws->V + (size_t)j * n;
            h[j] = dot(vn, vj, n);
            for (size_t i = 0; i < n; i++)
                vn[i] -= h[j] * vj[i];
        }
        h[k + 1] = sqrt(dot(vn, vn, n));
        if (!isfinite(h[k + 1]))
            return -2;
        if (h[k + 1] > 0)
            for (size_t i = 0; i < n; i++)
                vn[i] /= h[k + 1];
        for (int j = 0; j < k; j++) { /* the earlier rotations on the new column */
            double t = ws->cs[j] * h[j] + ws->sn[j] * h[j + 1];
            h[j + 1] = -ws->sn[j] * h[j] + ws->cs[j] * h[j + 1];
            h[j] = t;
        }
        double d = hypot(h[k], h[k + 1]);
        if (!(d > 0))
            return -2; /* A M^-1 singular on this space */
        ws->cs[k] = h[k] / d, ws->sn[k] = h[k + 1] / d;
        h[k] = d, h[k + 1] = 0;
        ws->g[k + 1] = -ws->sn[k] * ws->g[k];
        ws->g[k] = ws->cs[k] * ws->g[k];
        if (fabs(ws->g[k + 1]) <= tol * bnorm) { /* the estimate says converged */
            k++;
            if (finish(n, A, ctx, b, x, k, ws, bnorm, relres))
                return -2;
            /* the estimate can run ahead of the true residual by rounding */
            return *relres <= 10 * tol ? k : -1;
        }
    }
    if (finish(n, A, ctx, b, x, k, ws, bnorm, relres))
        return -2;
    return *relres <= tol ? k : -1;
}
