/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The factor of the mechanical system's K (issue 32 item 4): an opaque
 * object that holds the sparse solver's state, the simplicial LDL' factor
 * (CHOLMOD) with its workspace and solve buffers, so that nothing outside
 * lib/mech_factor.c sees them.  The mechanical system (mech.h) keeps one
 * in m->factor; its factorization, rank updates and solves are mech.h's
 * functions.  A twin factors matrices of K's pattern on K's analysis (the
 * stability check's K + mu K_sigma). */
#ifndef DEM_FACTOR_H
#define DEM_FACTOR_H

#include <stddef.h>
#include <stdint.h>

typedef struct mech_factor mech_factor;
struct cholmod_sparse_struct; /* cholmod_sparse, <cholmod.h> */

/* A factor object with the solver started (CHOLMOD quiet: errors come back
 * as statuses, never printed) and no factor yet.  Never NULL (xmalloc). */
mech_factor *mech_factor_new(void);
/* Free the factor, its buffers and the solver's workspace (NULL: nothing;
 * a twin: its factor only).  The twins of a factor are freed before it. */
void mech_factor_free(mech_factor *f);

/* The order of the factor (0 before the analysis), its fill-reducing
 * permutation (row j of the factor is dof perm[j]; NULL before the
 * analysis) and pivot D_j of the LDL' factor. */
size_t mech_factor_order(const mech_factor *f);
const int64_t *mech_factor_perm(const mech_factor *f);
double mech_factor_pivot(const mech_factor *f, size_t j);

/* x = A^-1 b with the factor (n = its order; buffers of the call's own).
 * 0, or -1 when the solve failed (or ran out of memory). */
int mech_factor_solve(mech_factor *f, const double *b, double *x);

/* ---- a second factor of matrices with K's pattern (lib/stability.c:
 * K + mu K_sigma), on f's analysis ---- */
/* A twin of f, no factor yet, sharing f's solver (free it before f).
 * ll 0: LDL', its first factorization on a copy of f's factor as it is
 * then (its analysis); ll 1: LL', its first factorization after an
 * analysis of the pattern with f's permutation given (simplicial: with
 * this machine's reference BLAS the supernodal LL' took 1.7 x as long on
 * the 10 000-grain K, docs/PERFORMANCE.md; postordered; f's solver's
 * settings restored, so f stays simplicial LDL'). */
mech_factor *mech_factor_twin(mech_factor *f, int ll);
/* Factor the matrix of K's pattern (the CHOLMOD matrix m->K) with the
 * values x (K's order of entries) into the twin t; an LL' factorization
 * stops at the first non-positive pivot.  0; -1 out of memory (the copy of
 * f's factor); -2 the analysis failed; -3 the factorization failed
 * (mech_factor_last_status). */
int mech_factor_twin_factorize(mech_factor *t, const struct cholmod_sparse_struct *K,
                               const double *x);
/* CHOLMOD's status of the last call on f's solver. */
int mech_factor_last_status(const mech_factor *f);
/* Of the last factorization: the pivots D_j <= 0 (or NaN) of an LDL'
 * factor before the first zero pivot, plus 1 when there is one (LDL'
 * stopped: singular); for an LL' factor, whether it completed (1: the
 * matrix is positive definite, 0: a non-positive pivot stopped it). */
long mech_factor_nonpositive_pivots(const mech_factor *f);
int mech_factor_completed(const mech_factor *f);

/* The LU factor of a square sparse matrix that is not symmetric (the
 * updated geometry's consistent tangent; UMFPACK behind it, lib/mech_lu.c):
 * its symbolic analysis is kept while the object lives, so a new pattern
 * wants a new object.  The matrix (compressed columns n, Ap, Ai, Ax) is
 * borrowed until the next factorization.  0, or -1 when it is singular or
 * the library fails. */
typedef struct mech_lu mech_lu;
mech_lu *mech_lu_new(void);
void mech_lu_free(mech_lu *f);
int mech_lu_factor(mech_lu *f, int64_t n, const int64_t *Ap, const int64_t *Ai, const double *Ax);
int mech_lu_solve(const mech_lu *f, const double *b, double *x);
/* x = A^-1 b without iterative refinement, the matrix not read (the factor
 * as the preconditioner of another matrix; it may outlive its arrays and
 * its pattern).  0, or -1 (no factor, or the library fails). */
int mech_lu_psolve(const mech_lu *f, const double *b, double *x);
/* 1 when f holds a numeric factor. */
int mech_lu_has_factor(const mech_lu *f);

#endif
