/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The functions the pieces of the mechanical system (module mech) share
 * and nobody else calls: lib/mech.c (the system: springs, K, checks),
 * lib/mech_prune.c (rattlers and mechanisms), lib/mech_load.c (the load
 * patterns and the membrane's forces), lib/mech_factor.c (CHOLMOD:
 * analysis, factorization, pins, rank updates, rcond), lib/mech_solve.c
 * (the solves: full, correction, pair, refinement), lib/mech_io.c (the
 * stream) and lib/mech_deformed.c (the deformed geometry). */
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
/* K = TM^T KM TM (Eq. 5) from the springs' kn, ks, bn, bs: m->K, its
 * pattern holding every spring's entries (zero or not). */
int mech_assemble_K(mech_system *m, char *err, size_t errlen);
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

/* ---- lib/mech_factor.c ---- */
/* The CHOLMOD analysis of K (m->L symbolic, the ordering's statistics). */
int mech_analyze_K(mech_system *m, char *err, size_t errlen);
/* The first numeric factorization, the pins of the rigid modes, rcond,
 * the inverse permutation and the solve's right-hand side. */
int mech_first_factor(mech_system *m, char *err, size_t errlen);
/* m->pinv from the factor's permutation. */
void mech_inverse_perm(mech_system *m);

#endif
