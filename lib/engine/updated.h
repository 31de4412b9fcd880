/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The updated geometry of the event engine: the incremental loop on the deformed geometry
 * (load-step --geometry updated; docs/MODEL-mechanics.md, "Large
 * displacements").
 *
 * State carried from event to event: the total displacement U of every
 * grain (ux, uy, theta) and platen from the packed positions, the load
 * factor lambda of the ramped load F (F_ext = F_c + lambda F), and every
 * spring's status (and, for a Coulomb contact, its tangential force).
 *
 * Spring deformation, total and objective, from the current positions:
 *   grain-grain:  dn = |d| - |d0|,  d = d0 + (u_b - u_a)  (computed as
 *                 (2 d0.D + D.D) / (|d| + |d0|), free of cancellation);
 *                 ds = (l_a + l_b) dalpha - l_a theta_a - l_b theta_b,
 *                 dalpha the turn of the line of centres, l_a, l_b the
 *                 lever arms (Eq. 2's springs at the contact point): 0 for
 *                 any rigid motion, bs . u to first order;
 *   wall:         dn = the change of the grain-platen gap.
 * Forces fn = kn dn, fs = ks ds (the secant springs of the paper's rules);
 * a Coulomb contact (frictional model, and grains that meet) carries
 * fs_trial = fs_0 + ks (ds - ds_0) returned to |fs| <= mu |fn|.  The
 * internal force is sum fn bn + fs bs with bn, bs of the current geometry
 * (the forces act along the current normal and tangent at the current
 * contact point).  Equilibrium, R = F_ext - f_int(U) = 0, is restored by
 * Newton on K + K_sigma (CHOLMOD, updated with low rank as springs change,
 * refreshed when a step is slow or the normals turned by --geometry-tol)
 * and, while Coulomb contacts slide, on the consistent tangent that holds
 * their mu kn coupling (not symmetric: an LU, afresh every step; factor.h);
 * each step a descent step limited to --solver-step-fraction of the smallest
 * radius (docs/MODEL-large.md, "Equilibrium on the deformed geometry").
 *
 * An event: from an equilibrium, the unit solve u_v = K^-1 F gives every
 * element's stress rate; bond_load_factor_affine / grain_load_factor_affine
 * (the two-right-hand-side machinery: current state plus t times the rate)
 * give the increment t of the control to its envelope.  The smallest t is
 * taken (force control: t = dlambda; displacement control: t = the top
 * platen's compression increment, dlambda = t / (-u_v[top])), the state
 * moves there, equilibrium is restored on the deformed geometry, the
 * element fails and is degraded; every element then beyond its envelope at
 * the same control fails too (a cascade), and an equilibrium that needs
 * the limited steps or more than --solver-plain-iter iterations is an
 * instability event (MODE_INSTABILITY): the state moved at the same
 * control to the next stable equilibrium.
 *
 * Internal to lib/updated*.c:
 *   lib/engine/updated_springs.c  the springs on the deformed geometry (forces,
 *                          tangent, K_sigma, the consistent tangent's LU),
 *                          the contacts that form;
 *   lib/engine/updated_restore.c  the restoration of equilibrium at a fixed
 *                          control (Newton, the consistent tangent, dynamic
 *                          relaxation);
 *   lib/engine/updated.c          the strategy table: steps of the control, the
 *                          elements' rates and failures, instabilities. */
#ifndef DEM_UPDATED_H
#define DEM_UPDATED_H

#include "factor.h"
#include "krylov.h"

#include "run.h"
#include "solver.h"
#include "springs.h"


/* The knobs of the restoration: solver.h (o->solver). */

/* The consistent tangent of the restoration with sliding contacts:
 * d f_int / dU including the coupling of a sliding contact's shear force
 * to its normal motion (not symmetric), in the full (both triangles)
 * pattern of K, factored by the LU of factor.h (UMFPACK behind it). */
typedef struct {
    int64_t n, *Ap, *Ai;
    double *Ax;
    const int64_t *K;            /* the K whose pattern this is (mech_K_colptr) */
    size_t nnz_K;
    mech_lu *lu;                 /* its LU factor (factor.h), NULL before the first */
    double *uf;                  /* A^-1 F (displacement control) */
    /* --solver-lu-reuse: the last LU (of this pattern or, after contacts
     * changed it, pre of the last one) preconditions GMRES on A */
    mech_lu *pre;
    int64_t pre_n;               /* pre's order */
    int krylov;                  /* this iteration solves by GMRES (no fresh factor) */
    int want_fresh;              /* the last solve took too many iterations */
    int uf_valid;                /* uf solves an earlier tangent: the next one's start */
    double *r0, *x0;             /* ... its residual and start (GMRES's scratch) */
    int64_t *pos;                /* each spring's 6 x 6 block's places in Ax (-1: none) */
    size_t npos;                 /* ... for springs 0 .. npos - 1 */
    krylov_ws ws;
} lu_tangent;

typedef struct {
    loop_ctx *x;
    mech_system *m;
    const event_options *o;
    event_stats *st;
    size_t nd, ng, nb0, nb;      /* dofs, grains, springs of the stream, all springs */
    const double *gx0, *gy0;     /* packed centres */
    double *xc, *yc;             /* current centres (the spring model keeps the packed ones) */
    double *U, *Ut, *R, *du, *uv, *Fext, *Ubest, *Urest;
    double *Ulook;            /* the state at the last look for contacts (large_look_for_contacts) */
    int64_t *dof_grain;          /* the grain of each dof (-1: a platen's) */
    double reg;                  /* the tangent's regularisation of a free grain (mech_all_grain_dofs) */
    size_t npin0;                /* the stream's pins (m->pin_*: then the free grains' tangent
                                  * regularisation, in K only, not in the residual) */
    double lambda, lambda_t;     /* load factor: accepted, trial */
    double H, W, rmin;
    double ytop;                 /* the top platen's position at the last eval */
    /* per spring (nb) */
    double *d0x, *d0y, *c0;      /* grain-grain: packed centre vector and its length */
    double *len0;                /* rest length: |d0| (contacts: ra + rb) */
    double *dn, *ds, *fn, *fs;   /* at the trial state */
    double *ds_c, *fs_c;         /* contacts: ds and fs at the last accepted state */
    double *kn_t, *ks_t;         /* the tangent each spring should have at the trial state */
    double *ks_e;                /* Coulomb contacts: the sticking stiffness (elastic energy) */
    double *nxf, *nyf;           /* normal at the last factorization */
    unsigned char *coulomb;      /* the spring is a Coulomb contact now */
    unsigned char *flips;        /* tangent changes of the spring in this restoration */
    signed char *slide;          /* Coulomb contacts on the limit: sliding under
                                  * compression (mu > 0), the sign of fs; 2 open or
                                  * frictionless (fs = 0); 0 sticking, or not a contact */
    lu_tangent lu;               /* the consistent tangent (sliding contacts) */
    int lu_on;                   /* this restoration: Newton on lu now */
    int lu_tries, lu_off_it;     /* ... turns on so far, the iteration it last went off */
    int lu_best_it;              /* ... the iteration its residual last halved */
    double lu_best;              /* ... that residual */
    double kn_contact, ks_contact; /* a new contact's stiffness */
    law_params law;              /* the spring laws' parameters (springs.h) */
    int uv_ok;                   /* uv solves the current factor */
    /* --solver-tangent-reuse: a fresh tangent's K + K_sigma (K and ksig)
     * solved by GMRES, the Cholesky factor its preconditioner, in place of
     * its factorization */
    int sym_krylov;              /* the factor is a preconditioner now */
    int sym_factored;            /* a fresh tangent was factored in this run */
    int sym_want_fresh;          /* the last such solve took too many iterations */
    double energy;               /* elastic energy of the trial state */
    double floor;                /* rounding floor of |R| at the trial state */
    /* the pairs linked by a spring, sorted keys a * ng + b (a < b) */
    uint64_t *pairs;
    size_t npairs;
    double *lam_b, *lam_g;
    double *ksig;                /* K_sigma's values (refresh_tangent) */
    int no_ksig;                 /* this restoration: the material tangent only */
    int stick;                   /* this restoration: sliding contacts on their elastic
                                  * tangent (after a stall) */
    double *gnx, *gny, *gdist, *gcx, *gcy; /* per spring at the last eval: normal, centre
                                            * distance, contact point */
    /* assemble --rolling-friction, the contacts that formed (k >= nb0):
     * the relative rotation theta_b - theta_a and the rolling moment at
     * the trial state and at the last accepted one, the rolling spring's
     * wanted tangent (springs.h, law_rolling_moment) */
    double *rot, *rot_c, *mr, *mr_c, *kr_t;
} large_ctx;

typedef struct {
    int iterations, limited;   /* iterations; steps limited in length */
    double work;               /* work of the external loads over the restoration */
} restore_info;

void large_accept_contacts(large_ctx *L);
int large_apply_tangent(large_ctx *L, int stiffen);
double large_eval(large_ctx *L, const double *U, double lambda);
void large_grow_arrays(large_ctx *L, size_t old, size_t nb);
void large_index_pairs(large_ctx *L);
int large_look_for_contacts(large_ctx *L);
/* The largest grain translation since the last look for contacts. */
double large_moved_since_look(const large_ctx *L, const double *U);
void large_lu_drop(lu_tangent *T);
void large_lu_pattern(large_ctx *L);
void large_lu_assemble(large_ctx *L, int consistent);
int large_lu_factor(large_ctx *L);
int large_lu_solve(large_ctx *L, const double *b, double *x);
int large_sym_solve(large_ctx *L, const double *b, double *x);
void large_masses(const large_ctx *L, double floor, double *mass);
/* mass[d] += spring k's share of its dofs' Gershgorin row sums with the
 * stiffness kn, ks (and its bending spring's 2 |kr|): the one row-sum rule
 * of large_masses and the restoration's motion masses. */
void large_mass_add(const mech_system *m, size_t k, double kn, double ks, double *mass);
double large_norm2(const double *v, size_t n);
double large_unbalanced_ratio(const large_ctx *L);
void large_put_geometry(large_ctx *L);
int large_refresh_tangent(large_ctx *L);
int large_regularise(large_ctx *L, int st);
int large_scan_contacts(large_ctx *L, double margin, size_t *added);
size_t large_sliding_contacts(const large_ctx *L);
int large_tangent_check(large_ctx *L);
double large_turn_since_factor(const large_ctx *L);
int large_unit_solve(large_ctx *L);
int large_restore(large_ctx *L, restore_info *ri);
/* assemble --rolling-friction (lib/engine/updated_rolling.c): contact k's
 * rolling moment at U onto R (returns its elastic energy), and its
 * tangents kn, ks and its rolling spring's into K (a status). */
double large_rolling_moment(large_ctx *L, size_t k, const double *U, double *R);
int large_rolling_tangent(large_ctx *L, size_t k, double kn, double ks, int stiffen);
/* The most overloaded element at the state of the last eval (its
 * proportional factor below 1 - --solver-beyond): *kind 0 bond, 1 grain,
 * *id; 0 when none.  fmax, fbond: per grain scratch (lib/engine/updated.c;
 * the explicit steps' check, lib/engine/explicit.c). */
int large_beyond(large_ctx *L, double *fmax, int64_t *fbond, int *kind, size_t *id);
int large_fail_at(large_ctx *L, int status, const char *fmt, ...) __attribute__((format(printf, 3, 4)));

#endif
