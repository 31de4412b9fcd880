/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The factor of the mechanical system's K (issue 32 item 4): an opaque
 * object that holds the sparse solver's state, the simplicial LDL' factor
 * (CHOLMOD) with its workspace and solve buffers, so that nothing outside
 * lib/mech_factor.c sees them.  The mechanical system (mech.h) keeps one
 * in m->factor; its factorization, rank updates and solves are mech.h's
 * functions.  The accessors at the end hand CHOLMOD's own objects to the
 * code that factors a matrix of its own with K's analysis (lib/stability.c:
 * K + mu K_sigma) and to the tests; they are the boundary still to close. */
#ifndef DEM_FACTOR_H
#define DEM_FACTOR_H

#include <stddef.h>
#include <stdint.h>

typedef struct mech_factor mech_factor;

/* A factor object with the solver started (CHOLMOD quiet: errors come back
 * as statuses, never printed) and no factor yet.  Never NULL (xmalloc). */
mech_factor *mech_factor_new(void);
/* Free the factor, its buffers and the solver's workspace (NULL: nothing).
 * Matrices allocated with mech_factor_common must be freed before. */
void mech_factor_free(mech_factor *f);

/* The order of the factor (0 before the analysis), its fill-reducing
 * permutation (row j of the factor is dof perm[j]; NULL before the
 * analysis) and pivot D_j of the LDL' factor. */
size_t mech_factor_order(const mech_factor *f);
const int64_t *mech_factor_perm(const mech_factor *f);
double mech_factor_pivot(const mech_factor *f, size_t j);

/* CHOLMOD's objects: the common (parameters, statistics, workspace) for
 * matrices and factors of the caller's own, and the factor (to copy, or
 * to analyse another matrix with its permutation).  Not to be freed. */
struct cholmod_common_struct *mech_factor_common(mech_factor *f);
struct cholmod_factor_struct *mech_factor_cholmod(mech_factor *f);

#endif
