/* SPDX-License-Identifier: GPL-2.0-or-later */
/* A damped dynamics that carries a state to rest at an equilibrium: the
 * minimiser of the updated geometry's restoration across an instability
 * (lib/engine/updated_restore.c; docs/MODEL-large.md, "Instabilities
 * crossed by motion"), generic so that it is tested on small systems
 * (tests/unit_dynamics.c).  The caller gives the force of a state (the
 * unbalanced force, minus the gradient of the energy where there is one),
 * a mass per dof and a convergence measure of the state; two schemes run
 * on them:
 *   FIRE 2.0 (Bitzek et al., Phys. Rev. Lett. 97:170201, 2006; Guenole et
 *     al., Comput. Mater. Sci. 175:109584, 2020, Algorithm 2: semi-implicit
 *     Euler, the half-step correction after an uphill step, the initial
 *     delay), in the mass-weighted metric (the velocity is mixed with
 *     M^-1 f, the mixing's norms are those of sqrt(M) v and M^-1/2 f, so
 *     that rotations and translations of different masses mix alike);
 *   Cundall's local damping (PFC's and YADE's): a damping force
 *     -c |f_j| sign(v_j) on each dof, unit time step.
 * Either ends when the measure is below a tolerance and the kinetic energy
 * is spent (at most the tolerance times the largest it had in the motion),
 * and otherwise only when it provably does not converge: a non-finite
 * state, FIRE's own sign of a stuck descent (n_neg_max uphill steps in a
 * row), or a measure whose best has not fallen by 1 % in `stall` steps. */
#ifndef DEM_DYNAMICS_H
#define DEM_DYNAMICS_H

#include <stddef.h>

enum { DYN_FIRE = 0, DYN_DAMPING = 1 };

/* Why a motion ended. */
enum {
    DYN_CONVERGED = 0, /* measure <= tol and kinetic energy spent */
    DYN_STALLED,       /* the best measure did not fall by 1 % in `stall` steps */
    DYN_STUCK,         /* FIRE: n_neg_max uphill steps in a row */
    DYN_NONFINITE,     /* a force or the state became non-finite */
    DYN_CALLBACK,      /* the force callback asked to stop (its code in dyn_result.code) */
    DYN_CAPPED         /* max_steps reached (0: no such cap) */
};
const char *dyn_reason_name(int reason);

typedef struct {
    size_t n;     /* dofs */
    double *x;    /* the state, moved in place */
    double *mass; /* per dof; <= 0: the dof is held (not moved).  The force
                   * callback may change it (a new contact raises a mass) */
    /* f = the force at x; 0, or a code that stops the motion */
    int (*force)(void *ctx, const double *x, double *f);
    /* the convergence measure of x with its force f (>= 0) */
    double (*measure)(void *ctx, const double *x, const double *f);
    void *ctx;
} dyn_problem;

typedef struct {
    int scheme;         /* DYN_FIRE or DYN_DAMPING */
    double tol;         /* the measure's tolerance (also the kinetic energy's, relative) */
    double dt;          /* the (initial) time step: 1 with masses that bound the stiffness */
    double damping;     /* DYN_DAMPING: Cundall's coefficient (0.7) */
    /* FIRE 2.0 (Guenole et al. 2020, Table 1) */
    double dt_max, dt_min; /* times dt */
    int n_delay, n_neg_max;
    double f_inc, f_dec, alpha0, f_alpha;
    long stall;         /* steps without a 1 % lower best measure that end the motion (0: never) */
    long max_steps;     /* 0: none */
} dyn_params;

/* The published defaults: FIRE 2.0's Table 1 (dt_max 10 dt, dt_min 0.02
 * dt, N_delay 20, N_neg,max 2000, f_inc 1.1, f_dec 0.5, alpha_start 0.25,
 * f_alpha 0.99), damping 0.7, dt 1, tol 1e-5, stall 0, no cap. */
void dyn_defaults(dyn_params *q, int scheme);

typedef struct {
    int reason;        /* DYN_* */
    int code;          /* DYN_CALLBACK: the callback's code */
    long steps;        /* time steps taken */
    long evals;        /* force evaluations */
    double measure;    /* at the end */
    double ke_max;     /* the largest kinetic energy of the motion */
} dyn_result;

/* Move p->x to rest.  On return p->x is the last state, whose force the
 * last call of p->force computed.  Returns r->reason. */
int dyn_run(const dyn_problem *p, const dyn_params *q, dyn_result *r);

#endif
