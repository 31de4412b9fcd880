/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The functions the pieces of the mechanical system (module mech) share
 * and nobody else calls: lib/mech.c (the system: springs, K, checks),
 * lib/mech_prune.c (rattlers and mechanisms), lib/mech_load.c (the load
 * patterns and the membrane's forces), lib/mech_factor.c (everything that
 * touches the solver: K's triplets, analysis, factorization, pins, rank
 * updates, rcond, the solves' CHOLMOD side), lib/mech_springs.c (spring
 * changes: K's values, the pending list, the rank updates), lib/mech_solve.c
 * (the solves' logic: full, correction, pair, refinement), lib/mech_io.c
 * (the stream) and lib/mech_deformed.c (the deformed geometry). */
#ifndef DEM_MECH_INTERNAL_H
#define DEM_MECH_INTERNAL_H

#include "mech.h"

/* Write the message to err and return status (the pieces' error path). */
int mech_fail(char *err, size_t errlen, int status, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));

/* ---- lib/mech.c ---- */
/* The rotational spring of a grain-grain bond (--bending): br = -1 on
 * theta_a (local dof 2), +1 on theta_b (local dof 5). */
extern const double mech_bend_br[6];
/* K += dkn bn^T bn + dks bs^T bs for spring s (K's values only). */
void mech_add_spring_values(mech_system *m, size_t s, double dkn, double dks);
/* K += dkr br^T br for spring s (K's values only; --bending). */
void mech_add_bending_values(mech_system *m, size_t s, double dkr);
/* r = F - K u with K applied spring by spring (abs: the rounding scale
 * |B'| |KM| |B| |u| + |F| instead). */
void mech_spring_residual_rhs(const mech_system *m, const double *F, const double *u, double *r,
                              int abs);
double mech_norm2(const double *r, size_t n);

/* ---- lib/mech_prune.c ---- */
/* Mark rattlers and mechanisms (m->gstatus) and drop their bonds (m->active). */
void mech_prune(mech_system *m, double mechanism_tol);

/* ---- lib/mech_load.c ---- */
/* The unit load pattern of the loading case into m->F (and m->Fc). */
void mech_unit_load(mech_system *m, const mech_options *o);
/* The lateral strain gauge of the uniaxial-axial case with platens. */
void mech_lateral_gauge(mech_system *m, const grain_set *g, const bond_set *b);

/* ---- lib/mech_factor.c: the one file that sees struct mech_factor ---- */
/* K = TM^T KM TM (Eq. 5) from the springs' kn, ks, bn, bs: m->K (CHOLMOD,
 * upper triangle), its pattern holding every spring's entries (zero or
 * not), allocated with m->factor's solver. */
int mech_assemble_K(mech_system *m, char *err, size_t errlen);
/* The analysis of K (the factor's symbolic part, the ordering's statistics). */
int mech_analyze_K(mech_system *m, char *err, size_t errlen);
/* The first numeric factorization, the pins of the rigid modes, rcond,
 * the inverse permutation and the solve's right-hand side buffer. */
int mech_first_factor(mech_system *m, char *err, size_t errlen);
/* The factor's inverse permutation from its permutation (after an analysis). */
void mech_inverse_perm(mech_system *m);
/* K and the factor freed (m->K, m->factor NULL). */
void mech_factor_release(mech_system *m);
/* K freed and the factor's numeric and symbolic parts with it, the solver
 * kept (before a new pattern: mech_add_springs). */
void mech_factor_drop(mech_system *m);
/* One cholmod_updown of spring k: update (1) or downdate (0) of the ncol
 * columns sqrt(scale2[c]) vec[c] on its 6 local dofs; and one for the
 * springs bond[0..n) whose dkn or dks has the sign of the update, a column
 * sqrt(|dk|) b each.  0, or EXIT_SINGULAR / EXIT_DATA with a message. */
int mech_updown(mech_system *m, size_t k, int update, const double *scale2,
                const double *const *vec, int ncol, char *err, size_t errlen);
int mech_updown_many(mech_system *m, int update, size_t n, const size_t *bond,
                     const double *dkn, const double *dks, char *err, size_t errlen);
/* CHOLMOD's status of the last call (for the messages). */
int mech_factor_status(const mech_system *m);
/* K^-1 F (mech_factor_solve_F), K^-1 [F Fc] (n then n entries; *oom: out
 * of memory) and K^-1 r (the refinement's step) in the factor's buffers,
 * valid until the next solve of the kind; NULL when the solve failed. */
const double *mech_factor_solve_F(mech_system *m);
const double *mech_factor_solve_pair(mech_system *m, int *oom);
const double *mech_factor_solve_refine(mech_system *m, const double *r, int *oom);
/* x = K^-1 rhs in buffers of its own: 0, -1 out of memory, -2 the solve failed. */
int mech_factor_solve_rhs(mech_system *m, const double *rhs, double *x);
/* The correction solves after the pending spring changes (m->pend_*):
 * u = u0 + K^-1 r, r = -sum b (dk b'u0), by a sparse forward solve on the
 * elimination tree of the changed rows and a dense back solve.  _correct:
 * one right-hand side; _correct_one: both, when r and r_c are multiples
 * of one spring vector (u = m->u0 + z, or m->u0 alone with by_c; uc =
 * m->u0c + scale z, z solved from u0c's residual with by_c); _correct_pair:
 * both, u from m->u0 and uc from m->u0c, in one two-column back solve.
 * 0, or 1 when a solve failed (the caller solves in full). */
int mech_factor_correct(mech_system *m, const double *u0, double *u);
int mech_factor_correct_one(mech_system *m, int by_c, double scale, double *u, double *uc);
int mech_factor_correct_pair(mech_system *m, double *u, double *uc);

#endif
