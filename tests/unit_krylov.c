/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The preconditioned GMRES of lib/krylov.c (issue 33 item 3), on a
 * tridiagonal matrix that is not symmetric (the consistent tangent's
 * kind): with the exact inverse as preconditioner it ends in one
 * iteration; with the inverse of a perturbed matrix (an older factor) in a
 * few, to the tolerance asked on the true residual; an iteration cap too
 * small returns -1; b = 0 gives x = 0 in 0 iterations; reruns are
 * bit-identical; a failing preconditioner returns -2. */
#include <math.h>
#include <string.h>

#include "krylov.h"

#include "unit.h"

#define N 60

typedef struct {
    double lo[N], di[N], up[N];    /* A: sub-, main and super-diagonal */
    double plo[N], pdi[N], pup[N]; /* M, the preconditioner's matrix */
    int fail;
} tri;

static void tri_mul(const double *lo, const double *di, const double *up, const double *x,
                    double *y)
{
    for (int i = 0; i < N; i++)
        y[i] = di[i] * x[i] + (i > 0 ? lo[i] * x[i - 1] : 0) + (i + 1 < N ? up[i] * x[i + 1] : 0);
}

static void apply(void *ctx, const double *x, double *y)
{
    const tri *t = ctx;
    tri_mul(t->lo, t->di, t->up, x, y);
}

/* y = M^-1 x by the Thomas algorithm (M diagonally dominant) */
static int precond(void *ctx, const double *x, double *y)
{
    const tri *t = ctx;
    if (t->fail)
        return 1;
    double c[N], d[N];
    c[0] = t->pup[0] / t->pdi[0], d[0] = x[0] / t->pdi[0];
    for (int i = 1; i < N; i++) {
        double den = t->pdi[i] - t->plo[i] * c[i - 1];
        c[i] = t->pup[i] / den;
        d[i] = (x[i] - t->plo[i] * d[i - 1]) / den;
    }
    y[N - 1] = d[N - 1];
    for (int i = N - 2; i >= 0; i--)
        y[i] = d[i] - c[i] * y[i + 1];
    return 0;
}

static double true_res(const tri *t, const double *b, const double *x)
{
    double y[N], r = 0, bn = 0;
    tri_mul(t->lo, t->di, t->up, x, y);
    for (int i = 0; i < N; i++)
        r += (b[i] - y[i]) * (b[i] - y[i]), bn += b[i] * b[i];
    return sqrt(r / bn);
}

int main(void)
{
    tri t;
    double b[N], x[N], x2[N], relres;
    for (int i = 0; i < N; i++) {
        t.di[i] = 4 + 0.1 * (i % 7);
        t.lo[i] = -1 - 0.3 * (i % 3); /* not symmetric: lo != up */
        t.up[i] = -0.5;
        b[i] = sin(0.3 * i) + 0.1;
    }
    memcpy(t.plo, t.lo, sizeof t.lo), memcpy(t.pdi, t.di, sizeof t.di);
    memcpy(t.pup, t.up, sizeof t.up);
    t.fail = 0;
    krylov_ws ws = {0};

    int it = krylov_gmres(N, apply, precond, &t, b, x, 1e-12, 30, &ws, &relres);
    CHECK(it == 1, "the exact inverse as preconditioner: one iteration (%d)", it);
    CHECK(true_res(&t, b, x) <= 1e-12, "... |b - A x| / |b| = %.3g <= 1e-12", true_res(&t, b, x));

    /* an older factor: three entries of the diagonal and the coupling moved
     * (springs that changed), and every entry a little (a turned geometry) */
    for (int i = 0; i < N; i++)
        t.pdi[i] = t.di[i] * (1 + 1e-3 * cos(i)), t.plo[i] = t.lo[i] * (1 - 2e-3);
    t.pdi[10] *= 1.5, t.pdi[31] *= 0.7, t.pup[47] = 0;
    it = krylov_gmres(N, apply, precond, &t, b, x, 1e-12, 30, &ws, &relres);
    CHECK(it > 1 && it <= 12, "an older factor as preconditioner: a few iterations (%d)", it);
    CHECK(true_res(&t, b, x) <= 1e-11, "... to the tolerance on the true residual (%.3g)",
          true_res(&t, b, x));
    CHECK(fabs(relres - true_res(&t, b, x)) <= 1e-14, "... and relres says so (%.3g)", relres);
    int it2 = krylov_gmres(N, apply, precond, &t, b, x2, 1e-12, 30, &ws, &relres);
    CHECK(it2 == it && memcmp(x, x2, sizeof x) == 0, "a rerun is bit-identical");

    it = krylov_gmres(N, apply, precond, &t, b, x, 1e-12, 2, &ws, &relres);
    CHECK(it == -1 && relres > 1e-12, "two iterations at most: not converged, -1 (relres %.3g)",
          relres);

    double z[N] = {0};
    it = krylov_gmres(N, apply, precond, &t, z, x, 1e-12, 30, &ws, &relres);
    int zero = 1;
    for (int i = 0; i < N; i++)
        zero &= x[i] == 0;
    CHECK(it == 0 && zero, "b = 0: x = 0 in 0 iterations");

    t.fail = 1;
    it = krylov_gmres(N, apply, precond, &t, b, x, 1e-12, 30, &ws, &relres);
    CHECK(it == -2, "a failing preconditioner: -2 (%d)", it);
    krylov_ws_free(&ws);
    return unit_failures != 0;
}
