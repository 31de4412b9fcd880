/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Stability of the damaged skeleton (docs/MODEL-stability.md, "Stability of
 * the damaged skeleton"): the initial-stress (geometric) stiffness K_sigma
 * of the springs under the unit load's forces, a CHOLMOD matrix with K's
 * pattern, and the stability multiplier of the current damage state: the
 * smallest mu > 0 at which K + mu K_sigma is singular (the load factor at
 * which that state buckles), found by tests of positive definiteness: an
 * LL' factorization of its own (K's pattern and fill-reducing
 * permutation), which stops at the first non-positive pivot, or, the
 * reference, inertia counts of LDL' factorizations that reuse K's symbolic
 * analysis (STABILITY_TEST_INERTIA). */
#ifndef DEM_STABILITY_H
#define DEM_STABILITY_H

#include <stddef.h>
#include <stdint.h>


#include "factor.h"
#include "mech.h"
#include "util.h"

/* Which second-order terms K_sigma keeps (load-step --stability-terms):
 * FULL: the spring between the two material points at the contact point,
 *       measured in the frame of the branch line (normal force: branch
 *       rotation and rolling of each grain about the branch; shear force:
 *       branch rotation), the consistent extension of mech.c's kinematics;
 * BRANCH: the normal force's branch-rotation term and the shear term (a
 *       contact whose force line passes through the centres);
 * TRANSVERSE: only (N/D) t t' on the relative translation (the first
 *       prototype). */
enum { STABILITY_TERMS_FULL = 0, STABILITY_TERMS_BRANCH = 1, STABILITY_TERMS_TRANSVERSE = 2 };
#define STABILITY_TERMS_CHOICES "full|branch|transverse"

/* How a check decides "K + mu K_sigma positive definite" (load-step
 * --stability-test): CHOLESKY, an LL' factorization that stops
 * at the first non-positive pivot (the inverse iterations then solve with
 * it); INERTIA, no negative pivot of a simplicial LDL' factorization (a
 * copy of K's factor refactored: the reference, slower).  In exact
 * arithmetic the two decide alike at every mu. */
enum { STABILITY_TEST_CHOLESKY = 0, STABILITY_TEST_INERTIA = 1 };
#define STABILITY_TEST_CHOICES "cholesky|inertia"

/* The multiplier is bracketed to this relative width: [lo, hi] with no
 * negative pivot at lo and hi a Rayleigh quotient or a point with one
 * (hi is reported). */
#define STABILITY_REL_TOL 1e-6
/* The first bracket (a guess hi (1 - this) below an upper bound hi, or
 * bisection to this width) before the inverse iterations. */
#define STABILITY_BRACKET_TOL 2e-2
/* Inverse iterations for the buckling mode (with the factor at lo). */
#define STABILITY_MODE_ITERATIONS 4
/* LOBPCG for the mode with K's factor (stability_multiplier's first try):
 * at most this many iterations, stopped when theta = 1/mu changes by less
 * than STABILITY_LOBPCG_TOL relative. */
#define STABILITY_LOBPCG_ITERATIONS 20
#define STABILITY_LOBPCG_TOL 1e-9
/* Without a sign change up to this times the ceiling, the multiplier is
 * reported as INFINITY (stability_multiplier with a search beyond). */
#define STABILITY_SEARCH_MAX 1e6

/* The 6 x 6 initial-stress stiffness of spring k (local dofs of
 * m->sdof: ux, uy, theta of grain a, then of grain b) for normal force fn
 * (tension positive) and shear force fs, row-major in out.  Zero for a
 * platen (wall) spring: its force stays normal to the flat, frictionless
 * platen and through the grain's centre, so its stretch is exactly linear. */
void stability_spring_ksigma(const mech_system *m, size_t k, double fn, double fs, int terms,
                             double out[36]);

typedef struct {
    int terms;            /* STABILITY_TERMS_* */
    int test;             /* STABILITY_TEST_*: how the multiplier's factorizations decide */
    double *ksig;         /* K_sigma's values, K's pattern (mech_K_colptr, mech_K_rows) */
    double *A;            /* K + mu K_sigma's values (K's pattern; NULL before stability_init) */
    /* LDL' of K + mu K_sigma on a copy of K's factor, refactored
     * (stability_negative_pivots; made at its first call) */
    mech_factor *ldl;
    /* LL' of K + mu K_sigma (stability_posdef; its own analysis with K's
     * permutation, made at its first call) */
    mech_factor *llt;
    double *mode;         /* the last buckling mode (ndof), unit inf-norm */
    int64_t mode_grain;   /* load-bearing grain of the mode's largest |(ux, uy)| (-1: none) */
    int have_mode;        /* mode holds a buckling mode (the warm start of the next check) */
    double factored_mu;   /* the mu of the multiplier's factorization (L or LL, by test) */
    long factorizations;  /* numeric factorizations so far */
    long fast_checks;     /* multipliers tried by LOBPCG with K's factor (STABILITY_TEST_CHOLESKY) */
    long fast_certified;  /* ... and certified by its one factorization */
    double seconds;       /* spent in stability_multiplier */
} stability_system;

/* Set up for the system m (after mech_build), deciding with
 * STABILITY_TEST_CHOLESKY (set s->test after this for the reference).
 * DEM_OK, or DEM_EDATA (out of memory) or DEM_EUSAGE (bad terms) with a
 * message. */
dem_status stability_init(stability_system *s, mech_system *m, int terms, char *err,
                          size_t errlen);
void stability_free(stability_system *s, mech_system *m);

/* K_sigma of the spring forces of the displacements u (the unit load's) into s->ksig. */
void stability_assemble(stability_system *s, const mech_system *m, const double *u);

/* Number of negative pivots of the LDL' factorization of K + mu K_sigma
 * (by Sylvester's law of inertia, the number of its negative eigenvalues;
 * with K positive definite, the number of buckling multipliers in (0, mu)).
 * A zero pivot counts as one.  -1 if CHOLMOD failed (message in err). */
long stability_negative_pivots(stability_system *s, mech_system *m, double mu, char *err,
                               size_t errlen);

/* Is K + mu K_sigma positive definite?  Its LL' factorization into s->llt
 * (simplicial; analysed at the first call: K's pattern, the permutation of
 * K's factor; its solver's own settings restored), which stops at the first
 * non-positive (or NaN) pivot.  1 positive definite (s->llt then factors
 * it), 0 not, -1 if CHOLMOD failed (message in err). */
int stability_posdef(stability_system *s, mech_system *m, double mu, char *err, size_t errlen);

/* An upper bound of the multiplier of the state u without a factorization:
 * the Rayleigh quotient of the last buckling mode under K_sigma(u)
 * (assembled into s->ksig; INFINITY before the first mode). */
double stability_mode_bound(stability_system *s, mech_system *m, const double *u);

/* The stability multiplier of the state u (the unit load's solution; K_sigma
 * is assembled from it): the smallest mu > 0 with K + mu K_sigma singular.
 * An upper bound first: the Rayleigh quotient of the last mode when below
 * ceiling (instability without a factorization), else one factorization
 * at ceiling: positive definite there means stable up to it, and *mu =
 * INFINITY unless beyond (then the ceiling is doubled until a sign change
 * or STABILITY_SEARCH_MAX x ceiling).  Then a lower end within
 * STABILITY_BRACKET_TOL (one guess, else bisection), inverse iterations
 * with the factor there (s->mode, s->mode_grain; warm-started from the last
 * mode), whose Rayleigh quotient is the new upper end, and a factorization
 * certifying the lower end to STABILITY_REL_TOL (bisection if it does
 * not).  Each factorization is a test of positive definiteness, by s->test
 * (stability_posdef, or no negative pivot of stability_negative_pivots).
 * DEM_OK or a status with a message. */
dem_status stability_multiplier(stability_system *s, mech_system *m, const double *u,
                                double ceiling, int beyond, double *mu, char *err,
                                size_t errlen);

/* The element the buckling mode brings to failure first (load-step
 * --stability-next mode): along the state u(alpha) = mu u + alpha mode (u
 * the unit load's solution, the mode s->mode, either sign) the forces of
 * every spring are affine in alpha; the element whose envelope is reached
 * at the smallest |alpha| (bond_load_factor <= 1 of its own stresses, for
 * the bonds bond_checked; grain_load_factor <= 1 of its largest
 * compressive force, Eq. 3, for the grains not fractured whose lam_g is
 * finite, gstart/ginc their active bonds).  The safe set of Fig. 6 is
 * convex (friction slope <= Cs/Ct), so each direction crosses it once:
 * doubling, then bisection.  1 with *kind (0 bond, 1 grain), *id and the
 * failure's *mode set, 0 when the mode brings no element to failure. */
int stability_mode_failure(const stability_system *s, const mech_system *m, const double *u,
                           double mu, const size_t *gstart, const size_t *ginc,
                           const double *lam_g, int *kind, size_t *id, int *mode);

#endif
