/* SPDX-License-Identifier: GPL-2.0-or-later */
/* A Krylov solver for the systems of the updated geometry's restoration
 * (issue 33 item 3): GMRES on A x = b, right-preconditioned by an earlier
 * factor M of a nearby matrix (the last LU of the consistent tangent), so
 * that the factor is kept across Newton iterations and events and rebuilt
 * only when the iteration count says it is too far from A.  The operator
 * and the preconditioner are the caller's callbacks. */
#ifndef DEM_KRYLOV_H
#define DEM_KRYLOV_H

#include <stddef.h>

/* y = A x */
typedef void (*krylov_apply)(void *ctx, const double *x, double *y);
/* y = M^-1 x; 0, or nonzero when the solve failed */
typedef int (*krylov_precond)(void *ctx, const double *x, double *y);

/* The workspace of krylov_gmres for order n and at most maxit iterations
 * (grown on demand; zero-initialized before the first use). */
typedef struct {
    size_t n;
    int maxit;
    double *V, *Z, *H, *cs, *sn, *g, *y, *w;
} krylov_ws;

void krylov_ws_free(krylov_ws *ws);

/* GMRES(maxit) without restart from x = 0, right-preconditioned (the
 * preconditioned vectors kept, as flexible GMRES does, so that x needs no
 * further solve): stops when |b - A x| <= tol |b| (the Arnoldi estimate,
 * then checked on the true residual).  The iterations it took (0 when b is
 * 0), -1 when maxit iterations did not reach tol (x then holds the best
 * iterate), -2 when the preconditioner failed or a value was not finite.
 * *relres: the true relative residual of x.  Deterministic: the same
 * inputs give the same bits. */
int krylov_gmres(size_t n, krylov_apply A, krylov_precond M, void *ctx, const double *b, double *x,
                 double tol, int maxit, krylov_ws *ws, double *relres);

#endif
