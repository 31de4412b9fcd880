/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The fill-reducing ordering of a CHOLMOD factorization, one choice for
 * every solver of the suite (the stiffness matrix of lib/mech.h and the
 * flow network of lib/flow.h; the --ordering options of assemble,
 * load-step and flow).  AUTO is AMD below ORDERING_AUTO_METIS_ROWS
 * unknowns and METIS from there: at 3 x 10^5 dofs METIS factorizes 2.4x
 * faster than AMD with the same solve cost, at 3 x 10^4 the two are equal
 * (docs/PERFORMANCE.md, CHOLMOD ordering; docs/MODEL-flow.md, Performance). */
#ifndef DEM_ORDERING_H
#define DEM_ORDERING_H

#include <stddef.h>

struct cholmod_common_struct; /* cholmod_common, <cholmod.h> */

enum { ORDERING_AMD = 0, ORDERING_METIS = 1, ORDERING_DEFAULT = 2, ORDERING_AUTO = 3 };
#define ORDERING_CHOICES "amd|metis|default|auto"
#define ORDERING_AUTO_METIS_ROWS 200000

/* Set the ordering of c for the analysis of an n x n matrix: AMD or METIS
 * (postordered), or CHOLMOD's own default strategy (nmethods 0). */
void ordering_apply(struct cholmod_common_struct *c, int ordering, size_t n);

#endif
