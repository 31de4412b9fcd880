/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The mechanical system of section 4.3.3: degrees of freedom of the grains
 * and platens, the spring matrix K = TM^T KM TM (Eq. 5) kept both as values
 * and as a CHOLMOD factor, the unit load pattern of each loading case, and
 * the operations the event loop needs: change one bond's springs (a rank-1
 * or rank-2 update/downdate of the factor), solve, residual, equilibrium
 * check, refactorization.  Pruning of rattlers and mechanisms and the
 * harmless pins of unloaded rigid modes are done here (docs/MODEL-mechanics.md). */
#ifndef DEM_MECH_H
#define DEM_MECH_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "bond.h"
#include "boundary.h"
#include "factor.h"
#include "model.h"
#include "ordering.h"
#include "util.h" /* dem_status */

/* Loading cases (assemble --loading); the index is the header value order. */
enum { LOADING_BIAXIAL = 0, LOADING_UNIAXIAL_AXIAL = 1, LOADING_UNIAXIAL_LATERAL = 2,
       /* both platens loaded alike (proportional, the biaxial case at ratio 1) */
       LOADING_HYDROSTATIC = 3,
       /* the conventional triaxial test: the confining stress held on both
        * platens (applied at once), the axial force raised (non-proportional:
        * docs/MODEL-mechanics.md, Non-proportional loading) */
       LOADING_CONFINED = 4 };
#define MECH_LOADING_CHOICES "biaxial|uniaxial-axial|uniaxial-lateral|hydrostatic|confined"
/* Both platens free (biaxial, hydrostatic, confined): a stress path file
 * (load-step --path) can drive them. */
int mech_loading_both_platens(int loading);
const char *mech_loading_name(int loading);
int mech_loading_index(const char *name); /* -1 if unknown */

/* Status of a grain in the skeleton (the skeleton.status column). */
enum { GRAIN_LOADBEARING = 0, GRAIN_RATTLER = 1, GRAIN_MECHANISM = 2 };

/* Pin detection: a pivot D_j <= MECH_PIVOT_TOL * K_jj of the first LDL'
 * factorization marks a rigid mode of the intact skeleton.  Rounding can
 * lift the pivot of a true rigid mode above that (1.6e-10 K_jj was seen
 * with METIS at 10^5 grains), so a pivot up to MECH_PIVOT_SUSPECT * K_jj is
 * tested on K itself: z = P' L^-T e_j is the mode that pivot belongs to
 * (z'Kz = D_j exactly), and z'Kz computed from K's entries, against
 * z'|K|z, is rounding-level (< MECH_MODE_TOL) for a rigid mode and >= 3e-9
 * for the softest real modes measured. */
#define MECH_PIVOT_TOL 1e-10
#define MECH_PIVOT_SUSPECT 1e-6
#define MECH_MODE_TOL 1e-12
#define MECH_SUSPECTS_MAX 256 /* suspects tested per round (one solve each) */

typedef struct {
    /* ---- specimen ---- */
    size_t ngrain, nbond;
    double box_width, box_height;
    const double *gx, *gy, *gr; /* grain centres and radii (borrowed from the grain_set) */
    int *gstatus;               /* GRAIN_* */
    int64_t *gdof;              /* first dof (ux; uy = +1, rot = +2) or -1 */
    int *fractured;             /* grain fractured (Eq. 3) */
    size_t nrattler, nmechanism;
    size_t nmechanism_conditioning; /* of those, pruned for a weak support (mechanism_tol) */
    size_t nmechanism_linkage;      /* ... as part of a linkage (mechanism_tol > 0) */
    double mechanism_tol;

    /* ---- springs, one per bond ---- */
    int64_t *ba, *bb;   /* grain, grain or wall code */
    int *active;        /* in the system (0: dropped by the loading case or pruned) */
    int *wall;          /* platen bond: normal spring only */
    double *width;      /* W (mm) */
    double *kn0, *ks0;  /* initial stiffness (Eq. 2) */
    double *kn, *ks;    /* current stiffness */
    int *state;         /* BOND_* */
    int *tension_side;  /* side-dependent bonds (bond_side_dependent): opening (1) or closing (0) */
    int *shear_failures; /* shear failures of each bond so far (bond_stiffness_n) */
    double *nx, *ny;    /* unit normal, grain a -> grain b (or -> wall) */
    double *cx, *cy;    /* contact point (mm) */
    int64_t *sdof;      /* 6 local dofs per spring (-1: none) */
    double *bn, *bs;    /* 6 coefficients per spring: dn = bn . u, ds = bs . u */
    /* assemble --bending: the rotational spring of a grain-grain bond, on
     * dtheta = theta_b - theta_a (br = -1, +1 on the two rotation dofs);
     * K += kr br br'.  kr0 = kr = 0 when the option is off. */
    double *kr0, *kr;
    /* assemble --model flat-joint: the cement bond (joint) of each spring,
     * an element of it (bond_set.joint, copied; NULL for the other models).
     * An element's normal spring acts at its offset s along t:
     * dn = (ub - ua).n + s (theta_a - theta_b).  offset: that s of each
     * spring (0: a platen bond, or a spring added in the run), so the
     * updated geometry rebuilds the elements on the deformed geometry. */
    int64_t *joint;
    double *offset;

    /* ---- loading ---- */
    int loading;
    double ratio;       /* axial over lateral stress (biaxial) */
    int64_t dof_top, dof_right; /* platen dofs (-1: held or absent) */
    size_t ndof;
    double *F;          /* unit load pattern (non-proportional loading: the ramped part) */
    double Fnorm;       /* |F|_2 */
    /* ---- non-proportional loading (mech_set_affine_load): F_c + lambda F;
     * Fc NULL for proportional loading ---- */
    double confinement;  /* confined: the held stress on both platens */
    double *Fc;          /* the held (constant) part */
    double Fcnorm;       /* |Fc|_2 */
    double held_axial, held_lateral; /* the stresses of Fc (compression positive) */
    double ramp_axial, ramp_lateral; /* F: axial force ramp_axial (lambda = axial force
                                      * for ramp_axial 1), lateral stress ramp_lateral / W
                                      * per unit lambda, as the biaxial case */
    double *u0c;         /* the last solution of Fc (the correction solve's reference) */
    int have_u0c;
    int have_lateral_gauge; /* uniaxial-axial, membrane: grains used for the lateral strain */
    int64_t *gauge_left, *gauge_right; /* grain lists, -1 terminated */
    /* ---- laboratory boundaries (assemble --sides, --platen-friction;
     * docs/MODEL-boundaries.md) ---- */
    int sides;               /* SIDES_PLATEN or SIDES_MEMBRANE (boundary.h) */
    double platen_friction;  /* mu of the platen contacts (0: frictionless, no lift-off) */
    boundary_membrane_state membrane; /* its grains and tributary lengths (lib/boundary.c) */
    double mem_ramp, mem_held; /* membrane pressure per unit lambda, and held */

    /* ---- pins of unloaded rigid modes ---- */
    size_t npin;
    int64_t *pin_dof;
    double *pin_k;

    /* ---- linear algebra ---- */
    bond_material mat;
    int ordering;
    mech_factor *factor; /* K's simplicial LDL' factor (updatable), its solver and buffers */
    /* K: upper triangle, values maintained, as plain compressed columns
     * whose arrays the factor object owns (lib/mech_factor.c: the sparse
     * solver's matrix wraps them; nothing else sees it) */
    mech_csc K;
    int stale;          /* factor does not match K (refactor before the next solve) */
    long updates, refactorizations, updown_calls;
    double rcond;       /* cholmod_rcond of the current factor (updated or fresh) */
    double rcond_fresh; /* ... of the last numeric factorization */
    double rcond_min;   /* smallest rcond seen */
    long rcond_at_updown; /* updown_calls when rcond was last computed */
    long refinements;   /* iterative refinement steps (mech_refine) */
    /* ---- the correction solve (mech_solve): after a few spring changes
     * b b' since the last solution u0, u = u0 + K^-1 (F - K u0) where the
     * residual F - K u0 = -sum dk b (b'u0) is nonzero only at the changed
     * springs' dofs: a sparse forward solve and a dense back solve ---- */
    double correction_tol; /* 0: off; else accept a correction whose residual is <= this */
    double *u0;            /* the last solution (ndof) */
    int have_u0;           /* u0 solves the K before the pending changes (no refactor since) */
    size_t npend, pend_cap;
    size_t *pend_k;        /* the pending spring changes: bond, dkn, dks */
    double *pend_dkn, *pend_dks;
    double *pend_dkr;      /* ... and dkr (--bending) */
    long corrections, correction_fallbacks;
#define MECH_CORRECTION_MAX 64 /* more pending changes than this: a full solve */
    double t_update, t_solve, t_factor; /* seconds spent */
    double t_analyze, t_first_factor;   /* cholmod_analyze, the first numeric factorization */
    int pin_rounds;                     /* refactorizations of the rigid-mode detection */
    int pin_suspects, pin_suspects_rigid; /* pivots tested on K (MECH_PIVOT_SUSPECT), found rigid */
    double analyze_lnz, analyze_flops;  /* nnz(L) and flops of the chosen ordering */
    int analyze_ordering;               /* CHOLMOD_AMD, CHOLMOD_METIS, ... (the chosen one) */
} mech_system;

typedef struct {
    int loading;
    double ratio;
    double confinement; /* LOADING_CONFINED: the held stress (stream units) */
    int sides;              /* SIDES_PLATEN (rigid, frictionless side platens) or SIDES_MEMBRANE */
    double platen_friction; /* Coulomb friction of the platen contacts (0: frictionless) */
    int ordering;
    /* A grain whose support's geometric conditioning (smallest over largest
     * eigenvalue of its springs' unit-stiffness matrix) is below this is a
     * mechanism and pruned (0: only the fewer-than-two-bonds rule, as
     * before; assemble --mechanism-tol). */
    double mechanism_tol;
    /* Pins known from an earlier build (assemble's pins section): added to
     * K before the first factorization, so the rigid-mode detection has
     * nothing left to find and needs no refactorization (it still looks). */
    size_t npin;
    const int64_t *pin_dof;
    const double *pin_k;
} mech_options;
/* assemble's defaults, stated once (defined in lib/assembly.c): biaxial,
 * ratio 4, no confinement, ordering auto, the mechanism tolerance of
 * docs/MODEL-mechanics.md, no pins. */
void mech_options_defaults(mech_options *o);
/* The one check of the options' ranges (load ratio, mechanism tolerance,
 * confinement, sides, platen friction), of assemble's options and of a
 * stream's header alike: NULL, or what is wrong, with its header key in
 * parentheses. */
const char *mech_options_check(const mech_options *o);

/* Build the system for a specimen: prune, number dofs, springs (Eq. 2),
 * K (Eq. 5), unit load, analysis, first factorization and pins.  The
 * grain_set must outlive the system.  Returns DEM_OK, or DEM_EDATA,
 * DEM_ECOLLAPSE, DEM_ESINGULAR (util.h) with a message in err, or
 * DEM_EUSAGE for a material, ratio, tolerance or ordering that is not
 * allowed. */
dem_status mech_build(mech_system *m, const grain_set *g, const bond_set *b,
                      const bond_material *mat, const mech_options *o, char *err, size_t errlen);
void mech_free(mech_system *m);
/* The --stats lines of assemble (key<TAB>value) to f: the built system's
 * sizes, pruning, pins, factor and timings, without dropped_sections and
 * seconds (the tool's). */
void mech_print_build_stats(FILE *f, const mech_system *m);
/* The fill-reducing ordering the analysis chose: "amd", "metis",
 * "nesdis" or "other" (load-step's --stats key ordering). */
const char *mech_ordering_name(const mech_system *m);
/* 1 if pivot j (in the factor's order) of the current LDL' factor belongs
 * to a rigid mode: z = P' L^-T e_j has z'Kz < MECH_MODE_TOL z'|K|z with
 * z'Kz evaluated from K's entries.  Used by the pin detection. */
int mech_pivot_is_rigid(mech_system *m, size_t j);

/* Position of entry (i, j), i <= j, in an upper-triangular sparse matrix
 * with sorted row indices (K, or a matrix with K's pattern); -1 if absent. */
int64_t mech_sparse_pos(const mech_csc *K, int64_t i, int64_t j);
/* K's entries as plain arrays (compressed columns, upper triangle, rows
 * sorted in each column): the ndof + 1 column starts, the row indices and
 * the values of its mech_K_nnz(m) entries, in place (valid until K's
 * pattern changes: mech_add_springs).  A matrix with K's pattern keeps its
 * values in that order (mech_sparse_pos(&m->K, i, j) is an entry's place). */
size_t mech_K_nnz(const mech_system *m);
const int64_t *mech_K_colptr(const mech_system *m);
const int64_t *mech_K_rows(const mech_system *m);
const double *mech_K_values(const mech_system *m);

/* Normal and shear displacement of a spring for the displacement vector u. */
void mech_spring_disp(const mech_system *m, size_t bond, const double *u, double *dn, double *ds);

/* 1 when bond_load_factor_affine(mat, s0, t0, s1, t1, wall, lo) is surely
 * above c > lo (the bond stays inside Fig. 6's envelope on [lo, c]; a
 * cheap test that lets the non-proportional search skip the exact factor
 * of a bond that cannot be the next event); 0 when it may not be. */
int mech_envelope_clear(const bond_material *mat, double s0, double t0, double s1, double t1,
                        int wall, double lo, double c);

/* The same for two displacement vectors at once (u: dn, ds; uc: dnc, dsc). */
void mech_spring_disp_pair(const mech_system *m, size_t bond, const double *u, const double *uc,
                           double *dn, double *ds, double *dnc, double *dsc);

/* Set a spring's stiffness (current values kn, ks).  K's values follow;
 * the factor is updated (rank <= 2, cholmod_updown) when update is true,
 * else marked stale.  Returns DEM_OK or a status with a message. */
dem_status mech_set_spring(mech_system *m, size_t bond, double kn, double ks, int update, char *err,
                           size_t errlen);

/* mech_set_spring with the rotational stiffness kr of the bond too
 * (--bending; rank <= 3).  mech_set_spring keeps the current kr. */
dem_status mech_set_spring_kr(mech_system *m, size_t bond, double kn, double ks, double kr,
                              int update, char *err, size_t errlen);

/* mech_set_spring for n springs at once (kr kept): K's values follow,
 * and with update the factor takes all the increases in one
 * cholmod_updown call and all the decreases in a second (the slip loop's
 * pass), else it is marked stale.  m->updates counts each spring.
 * DEM_OK or a status with a message. */
dem_status mech_set_springs(mech_system *m, size_t n, const size_t *bond, const double *kn,
                            const double *ks, int update, char *err, size_t errlen);

/* Relative rotation theta_b - theta_a of a grain-grain bond's grains (0 for
 * a wall bond or a dropped spring); its moment is m->kr[bond] times this. */
double mech_spring_rot(const mech_system *m, size_t bond, const double *u);

/* Numeric refactorization with the kept analysis.  DEM_OK or DEM_ESINGULAR. */
dem_status mech_refactor(mech_system *m, char *err, size_t errlen);

/* The factor out of date with K: mech_factor_invalidate marks it so (the
 * next mech_solve refactors; load-step --exact does this at every event),
 * mech_factor_stale says whether a refactorization is pending. */
void mech_factor_invalidate(mech_system *m);
int mech_factor_stale(const mech_system *m);
/* The column of the zero pivot of the last factorization that failed
 * (CHOLMOD's minor; the order of the factor when none) and, in *order,
 * the order of the factor. */
long mech_factor_minor(const mech_system *m, size_t *order);

/* Solve K u = F (refactoring first if stale).  u has ndof entries.  On
 * success returns 0 and the relative residual |K u - F| / |F| in *resid. */
dem_status mech_solve(mech_system *m, double *u, double *resid, char *err, size_t errlen);

/* The membrane (m->sides SIDES_MEMBRANE) on the centres x, y with the top
 * platen at yhi: its grains, tributary lengths and the lateral strain
 * gauge found again (boundary_membrane), and the membrane's forces in F
 * and Fc made again from m->mem_ramp, m->mem_held (the next solve is a
 * full one).  No-op for platen sides.  DEM_OK, or DEM_ECOLLAPSE when a
 * side touches no load-bearing grain. */
dem_status mech_membrane_update(mech_system *m, const double *x, const double *y, double yhi,
                                char *err, size_t errlen);
/* The membrane's grains (both sides) and its right side's resultant over
 * its pressure (-sum of F's or Fc's membrane entries there, over the
 * pressure: the side's length).  0, 0 without a membrane. */
void mech_membrane_stats(const mech_system *m, long *grains, double *length);

/* Non-proportional loading: set the held part to the stresses (sa, sl)
 * (compression positive: forces sa W on the top platen, sl H on the right
 * one) and the ramped part F to an axial force da and a lateral force
 * dl H / W (the stress dl / W per unit lambda).  Both platens must be free
 * (mech_loading_both_platens).  The next solve is a full one.  DEM_OK, or
 * DEM_EUSAGE with a message. */
dem_status mech_set_affine_load(mech_system *m, double sa, double sl, double da, double dl,
                                char *err, size_t errlen);

/* Solve K u = F and K uc = Fc on one factorization (refactoring first if
 * stale; the correction solve for both after spring changes, else a
 * two-column solve).  The relative residuals in *resid and *residc. */
dem_status mech_solve_pair(mech_system *m, double *u, double *uc, double *resid, double *residc,
                           char *err, size_t errlen);

/* mech_residual, mech_residual_floor, mech_equilibrium, mech_pin_force
 * and mech_refine for the right-hand side rhs (F or Fc) of norm rhsnorm;
 * which: 0 for F, 1 for Fc (whose reference solution the refinement
 * updates). */
double mech_residual_rhs(mech_system *m, const double *rhs, double rhsnorm, const double *u);
double mech_residual_floor_rhs(const mech_system *m, const double *rhs, double rhsnorm,
                               const double *u);
double mech_equilibrium_rhs(const mech_system *m, const double *rhs, const double *u);
double mech_pin_force_rhs(const mech_system *m, const double *rhs, const double *u);
dem_status mech_refine_rhs(mech_system *m, int which, double *u, double *resid, double tol,
                           int max_steps, char *err, size_t errlen);

/* Iterative refinement (the paper's solver, IMSL LSAQS, is Cholesky with
 * iterative refinement, section 4.3.3): u += K^-1 (F - K u) with the
 * current factor, at most max_steps times, until the relative residual is
 * <= tol or stops decreasing.  u holds the best iterate, *resid its
 * residual.  0 or EXIT_SINGULAR. */
dem_status mech_refine(mech_system *m, double *u, double *resid, double tol, int max_steps,
                       char *err, size_t errlen);

/* The rounding floor of the relative residual: eps | |K| |u| + |F| |_2 / |F|_2.
 * A residual near it cannot be computed, nor reduced, in double precision. */
double mech_residual_floor(const mech_system *m, const double *u);

/* cholmod_rcond of the current factor (O(n): min/max of the LDL' pivots),
 * recomputed only when the factor changed since the last call; also kept
 * in m->rcond and m->rcond_min. */
double mech_current_rcond(mech_system *m);

/* |K u - F|_2 / |F|_2 with K applied spring by spring (the model's K, not
 * the maintained values, whose rounding drift it therefore detects). */
double mech_residual(mech_system *m, const double *u);

/* Equilibrium of every grain and platen, recomputed from the spring forces
 * (not from K): the largest out-of-balance force or moment (moments divided
 * by the grain radius) over max(|F|_inf, largest spring force).  Pin
 * reactions are forces like the springs' (mech_pin_force judges whether a
 * pin carries load: EVENT_PIN_FORCE_TOL). */
double mech_equilibrium(const mech_system *m, const double *u);

/* Largest pin force over |F|_inf (zero in exact arithmetic). */
double mech_pin_force(const mech_system *m, const double *u);

/* How far the grains move against the platens in the state scale x u (u a
 * solution, scale the load factor): the largest displacement |(ux, uy)| of
 * a load-bearing grain over the largest platen displacement (a ratio, so
 * free of the scale), and the largest |rotation| in radians.  A grain far
 * above the platens' displacement, or turned by more than a small angle,
 * is on a soft mode that the small-displacement model cannot describe
 * (the bounds below; load-step warns above them). */
typedef struct {
    double disp_ratio;  /* largest |(ux, uy)| over the largest platen displacement */
    double turn_ratio;  /* largest r |theta| (the grain surface's travel) over the same */
    double rotation;    /* largest |theta| (rad) */
    int64_t disp_grain, turn_grain, rot_grain; /* the grains (-1: none) */
} mech_motion;
/* Bound of disp_ratio and turn_ratio: a grain of the intact skeleton that
 * travels more than twice as far as the platens that load it (in the
 * measured specimens 0.999-1.6 without a soft mode, 5-6 with one) */
#define MECH_MOTION_WARN 2.0
void mech_grain_motion(const mech_system *m, const double *u, double scale, mech_motion *mo);

/* Header keys of the material and loading (written by assemble):
 * material_e material_g material_ct material_cs material_cg
 * material_stiffness_scale material_residual material_shear_reduction
 * material_friction_slope loading loading_ratio, and, only when an option
 * beyond the paper's rules is on, material_contact material_contact_stiffness
 * (with --contact) and material_shear_softening (N > 0); absent keys are the
 * paper's rules, so a default stream is unchanged. */
void mech_params_to_stream(dem_stream *s, const bond_material *mat, const mech_options *o);
/* The pins section of a stream (assemble's) into o->npin, o->pin_dof,
 * o->pin_k (malloc'ed; the caller frees them); absent: none.  DEM_OK, or
 * DEM_EDATA with a message naming the row for a bad dof or stiffness. */
dem_status mech_pins_from_stream(const dem_stream *s, mech_options *o, char *err,
                                 size_t errlen);
/* Read them back (o->ordering is left alone); DEM_OK, or DEM_EDATA with a
 * message. */
dem_status mech_params_from_stream(const dem_stream *s, bond_material *mat, mech_options *o,
                                   char *err, size_t errlen);
/* Sections springs (bond:i active:i kn:f ks:f), skeleton (grain:i dof:i
 * status:i), pins (dof:i stiffness:f) and header keys dof_count, dof_top,
 * dof_right. */
void mech_system_to_stream(dem_stream *s, const mech_system *m);
/* Verify that the springs and skeleton sections of an assembled stream
 * match the system rebuilt from it (a stream edited after assemble is
 * rejected).  DEM_OK, or DEM_EDATA with a message. */
dem_status mech_check_stream(const dem_stream *s, const mech_system *m, char *err,
                             size_t errlen);

/* Write K (coordinate real symmetric, lower triangle, 1-based) and the unit
 * load (array real).  0 or -1 (errno). */
int mech_write_matrix_market(mech_system *m, FILE *fk, FILE *frhs);


/* ---- the deformed geometry (load-step --geometry updated, lib/engine/updated*.c) ---- */
/* K's values afresh from the springs' kn, ks, kr, bn, bs and the pins
 * (the factor is not touched). */
void mech_reassemble(mech_system *m);
/* Solve K x = rhs with the current factor (refactored first only when
 * stale).  DEM_OK, or DEM_ESINGULAR / DEM_ECOLLAPSE with a message. */
dem_status mech_solve_rhs(mech_system *m, const double *rhs, double *x, char *err, size_t errlen);
/* mech_refactor of K + extra (values in K's pattern, K->x's order; e.g.
 * the initial-stress stiffness): the factor is of the tangent, K keeps
 * the springs' values. */
dem_status mech_refactor_extra(mech_system *m, const double *extra, char *err, size_t errlen);
/* Negative pivots of the current LDL' factor (0 for a positive definite
 * matrix; the inertia of an indefinite one). */
size_t mech_factor_negative_pivots(const mech_system *m);
/* Append n springs (grains a[i], b[i], both with dofs; b[i] < 0: a
 * platen's wall code, a grain meeting that platen) of initial
 * stiffness kn0, ks0 and width w, in `state`, with current stiffness 0,
 * their normals and lever arms from the centres x, y (the caller's
 * deformed positions); K gets the new pattern, a new analysis and a fresh
 * factorization. */
dem_status mech_add_springs(mech_system *m, const double *x, const double *y, size_t n,
                            const int64_t *a, const int64_t *b,
                            const double *kn0, const double *ks0, const double *w, int state,
                            char *err, size_t errlen);
/* Every grain a body (load-step --geometry updated): the grains without
 * dofs (rattlers and mechanisms, mech_prune) get dofs of their own after
 * the platens' (*nfree: how many grains), F and Fc grow with zeros, and
 * every grain gets three pins appended after the stream's, in grain order
 * (ux, uy, rot): stiffness reg (times r^2 on the rotation) on a free
 * grain's, 0 on the others (the regularisation of a tangent where a grain
 * touches nothing, set by the caller when a grain comes free; the caller
 * keeps it out of its residual).  With free grains, a new solver object,
 * pattern, analysis and factorization.  DEM_OK or a status. */
dem_status mech_all_grain_dofs(mech_system *m, double reg, size_t *nfree, char *err,
                               size_t errlen);

#endif
