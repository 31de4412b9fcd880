/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The types of the event loops (events.h, the engine: lib/engine/events.c, lib/engine/run.h): the options of a
 * run, its stats, the stop reasons and their constants; events.h declares
 * the loops themselves. */
#ifndef DEM_EVENT_TYPES_H
#define DEM_EVENT_TYPES_H

#include "mech.h"
#include "stress_path.h"
#include "solver.h"
#include "stream.h"

/* Relative tolerance under which two load factors are a tie; ties go to
 * the lowest element kind (bond before grain), then the lowest id. */
#define EVENT_TIE_REL 1e-12
/* Equilibrium tolerance of --check (mech_equilibrium). */
#define EVENT_CHECK_EQUILIBRIUM 1e-9
/* A pin force above this (relative to |F|_inf) means the load is carried
 * by a rigid mode: no load-bearing path. */
#define EVENT_PIN_FORCE_TOL 1e-6
/* Most entries of a --frames-at list (each kind). */
#define EVENT_FRAMES_AT_MAX 64
/* A residual within this factor of the rounding floor (mech_residual_floor)
 * is accepted even when above --residual-tol. */
#define EVENT_FLOOR_FACTOR 100

/* The frictional model's slip statuses (docs/MODEL-frictional.md, "The
 * frictional model"): a closed contact's secant tangential stiffness is
 * min(stick, mu |fn| / |ds|), changed when it moves by more than
 * EVENT_SLIP_TOL of itself; the law's violations are measured in units of
 * |fn|, floored at EVENT_SLIP_FREF times the largest contact normal force.
 * More than EVENT_SLIP_REFACTOR_MIN + ndof / EVENT_SLIP_REFACTOR_DOFS
 * changes in one pass: a refactorization instead of low-rank updates. */
#define EVENT_SLIP_TOL 1e-8
/* A contact is reported off its law (stat slip_unsettled) beyond this. */
#define EVENT_SLIP_LAW_TOL 1e-3
/* Passes of an event in which a secant may rise as well as fall (then it
 * only falls, so the loop ends). */
#ifndef EVENT_SLIP_RAISE_PASSES
#define EVENT_SLIP_RAISE_PASSES 10
#endif
/* After the loop: when the closed contacts held at the floor of their
 * secant while still above mu |fn| store more than this fraction of the
 * load's work F'u, the load is carried by the floor stiffness of sliding
 * contacts: a frictional mechanism (exit 3). */
#define EVENT_SLIP_FLOOR_WORK 0.5
#define EVENT_SLIP_FREF 1e-3
/* The slip loop (load-step --slip-loop): combined (the default: the
 * plain fixed-point passes, the candidates listed once per event, one
 * combined factor update per pass), secant (combined, and a secant
 * method on each contact's secant in the raising passes), or reference
 * (the loop as first built, one factor update per spring; the test
 * reference). */
enum { EVENT_SLIP_LOOP_COMBINED = 0, EVENT_SLIP_LOOP_SECANT = 1, EVENT_SLIP_LOOP_REFERENCE = 2 };
#define EVENT_SLIP_LOOP_CHOICES "combined|secant|reference"
/* Fast loop: extrapolate a secant whose last two plain steps shrink by a
 * ratio |q| below QMAX and whose step is above MIN of itself (far above the
 * rounding of update against --exact), and not in the last PLAIN_PASSES
 * raising passes, which stay plain steps towards the same fixed point. */
#ifndef EVENT_SLIP_ACCEL_QMAX
#define EVENT_SLIP_ACCEL_QMAX 0.9
#endif
#ifndef EVENT_SLIP_ACCEL_MIN
#define EVENT_SLIP_ACCEL_MIN 1e-10
#endif
#ifndef EVENT_SLIP_PLAIN_PASSES
#define EVENT_SLIP_PLAIN_PASSES 2
#endif
#define EVENT_SLIP_REFACTOR_MIN 64
#define EVENT_SLIP_REFACTOR_DOFS 50

/* A progress report of the loop: a line redrawn in place (a terminal), a
 * line of a log, or the end of the redrawn line. */
enum { EVENT_PROGRESS_REDRAW = 1, EVENT_PROGRESS_LINE = 2, EVENT_PROGRESS_END = 3 };
typedef void event_progress_fn(void *arg, const char *line, int kind);

typedef struct {
    long max_events;          /* 0: no limit */
    double until_post_peak;   /* 0: off; else stop after the peak once lambda <= F peak */
    long post_peak_window;    /* ... for this many consecutive events after the peak (1: the
                               * first fall below; docs/MODEL-frictional.md) */
    double until_strain;      /* 0: off; else stop after the first event with axial strain >= it */
    long refactor_every;      /* refactor after this many factor updates */
    double residual_tol;      /* refactor when |K u - F| / |F| exceeds it */
    int exact;                /* refactor at every event (no updates) */
    long frames_every;        /* frame cadence in events (0: peak and last only) */
    int check;                /* verify equilibrium and residual at every event */
    int status_cap;           /* iterations of the shear-failed status loop */
    int progress;             /* progress on stderr: 0 none, 1 a line redrawn on a terminal
                               * every 0.5 s, 2 a line every progress_seconds (logs) */
    double progress_seconds;
    event_progress_fn *progress_fn; /* where progress reports go (NULL: nowhere) */
    void *progress_arg;
    double batch_tol;         /* fail every element with lambda <= (1 + tol) lambda_min in one step (0: one) */
    double rcond_min;         /* stop (EXIT_SINGULAR) when a fresh factor's rcond is below */
    double rcond_drop;        /* refactor when the updated factor's rcond < this x the fresh one */
    int refine_steps;         /* iterative refinement steps after a fresh factorization */
    int full_solve;           /* 1: a full solve every event (no correction solve) */
    double max_compliance;    /* collapse when F'u exceeds this x the first solve's
                               * (0: min(0.1 / residual, 1e6); 1e300: off) */
    /* --frames-at: a frame at the first event reaching F x the (final) peak
     * before it, and at the first event after the peak at or below G x peak */
    int nframes_pre, nframes_post;
    double frames_pre[EVENT_FRAMES_AT_MAX], frames_post[EVENT_FRAMES_AT_MAX];
    /* --path: the stages of a stress path (NULL: the loading of the stream;
     * docs/MODEL-mechanics.md, Non-proportional loading) */
    const stress_path *path;
    /* Stability of the damaged skeleton (stability.h, docs/MODEL-stability.md):
     * check every this many events (an inertia count, one factorization or
     * more), and at the events between whenever the last buckling mode's
     * Rayleigh quotient (no factorization) falls below the next failure
     * (0: off, the paper's rules; a material model beyond them turns it on
     * by setting this, e.g. to EVENT_STABILITY_RECOMMENDED) */
    long stability_every;
    int stability_terms;      /* STABILITY_TERMS_* */
    int stability_multiplier; /* 1: the multiplier at every check, also beyond the next
                               * failure (measurement; stats stability_*_mu) */
    int stability_next;       /* EVENT_STABILITY_NEXT_*: the damage after a loss of stability */
    /* --frame-bonds stiffness: the bond_states section gains each bond's kn,
     * ks at every frame (records.h; 0: the states only, the default) */
    int frame_stiffness;
    int slip_loop;            /* EVENT_SLIP_LOOP_*: the frictional model's slip loop */
    int stability_test;       /* STABILITY_TEST_*: how a check decides positive definiteness */
    /* Large displacements (lib/engine/updated.c; docs/MODEL-mechanics.md, "Large
     * displacements"): the geometry the loop solves on (frozen: the
     * packed one, the paper's and the default; updated: the deformed one,
     * an incremental loop), the control (force: the load factor;
     * displacement: the top platen's compression, never decreasing), the
     * normals' turn since the last factorization that makes a fresh one
     * (radians; 0: at every geometry update) and the largest axial strain
     * increment between geometry updates (0: none). */
    int geometry;             /* EVENT_GEOMETRY_* */
    int control;              /* EVENT_CONTROL_* */
    double geometry_tol;
    double max_increment;
    solver_params solver;     /* the restoration of equilibrium (--solver-*; solver.h) */
    /* The strategy of the run (load-step --solver): the event-driven loop
     * (the default), or explicit damped steps at a platen rate on the
     * updated geometry's springs (lib/engine/explicit.c; docs/MODEL-large.md,
     * "The explicit mode"): the axial strain per step and Cundall's local
     * damping. */
    int solver_mode;          /* EVENT_SOLVER_* */
    double explicit_rate, explicit_damping;
    double explicit_settle;   /* after a failure, hold the platen until |R| / |F_ext| <= it
                               * (0: off, the loading goes on) */
} event_options;
enum { EVENT_SOLVER_EVENT = 0, EVENT_SOLVER_EXPLICIT = 1 };
#define EVENT_SOLVER_CHOICES "event|explicit"
/* The defaults of --explicit-rate and --explicit-damping (docs/PERFORMANCE.md,
 * "The explicit mode's trade"). */
#define EVENT_EXPLICIT_RATE_DEFAULT 1e-6
#define EVENT_EXPLICIT_DAMPING_DEFAULT 0.7
enum { EVENT_GEOMETRY_FROZEN = 0, EVENT_GEOMETRY_UPDATED = 1 };
#define EVENT_GEOMETRY_CHOICES "frozen|updated"
enum { EVENT_CONTROL_FORCE = 0, EVENT_CONTROL_DISPLACEMENT = 1 };
#define EVENT_CONTROL_CHOICES "force|displacement"
/* The defaults of --geometry-tol and --max-increment (docs/PERFORMANCE.md). */
#define EVENT_GEOMETRY_TOL_DEFAULT 0.01
#define EVENT_MAX_INCREMENT_DEFAULT 1e-3
/* --frame-bonds: what the bond_states section holds per frame and bond
 * (the index is event_options.frame_stiffness). */
#define EVENT_FRAME_BONDS_CHOICES "state|stiffness"

/* The damage after a loss of stability (load-step --stability-next): the
 * element nearest failure under the unit load, or the element the buckling
 * mode brings to failure first; both recorded at the stability load. */
enum { EVENT_STABILITY_NEXT_NEAREST = 0, EVENT_STABILITY_NEXT_MODE = 1 };
#define EVENT_STABILITY_NEXT_CHOICES "nearest|mode"
/* The recommended --stability-every (docs/PERFORMANCE.md). */
#define EVENT_STABILITY_RECOMMENDED 1

/* Why the event loop stopped (the --stats key "stop": event_stop_name). */
enum {
    EVENT_STOP_RUNNING = 0,   /* not stopped (never reported) */
    EVENT_STOP_EVENTS,        /* --events reached */
    EVENT_STOP_COLLAPSE,      /* no load-bearing path, pin force, compliance, zero pivot (exit 3) */
    EVENT_STOP_NO_FAILURE,    /* no element can fail under the load pattern */
    EVENT_STOP_POST_PEAK,     /* --until-post-peak */
    EVENT_STOP_STRAIN,        /* --until-strain */
    EVENT_STOP_ERROR,         /* another failure (status not 0 or 3) */
    EVENT_STOP_PATH_END,      /* the last stage of a stress path reached its target */
    EVENT_STOP_UNRESTORED,    /* the solver did not restore equilibrium (exit 5) */
    EVENT_STOP_INTERRUPTED    /* SIGINT or SIGTERM (exit 128 + the signal) */
};
typedef struct {
    long events, peak_event, tensile, shear, grain;
    double peak_load_factor, axial_strain_at_peak, first_failure_load_fraction;
    double max_residual, max_imbalance, max_pin_force;
    long status_iterations, status_unresolved, residual_refactors, frames;
    long rcond_refactors;       /* refactorizations because the rcond dropped */
    long batches;               /* solves that failed elements (= events without --batch-tol) */
    double max_update_residual; /* largest residual of a solve with an updated factor (drift) */
    double max_compliance_ratio; /* largest F'u over that of the first solve */
    long floor_accepts;          /* solves accepted at the rounding floor */
    long bearing_path_searches;  /* load-bearing path searches (the last path found was cut) */
    double t_search;
    /* grain motion (mech_grain_motion), each entry the largest of its kind */
    mech_motion motion_first;   /* at the first event: the intact skeleton */
    mech_motion motion_to_peak; /* over the events up to the peak */
    mech_motion motion_max;     /* over the run */
    int stop;                    /* why the loop stopped (EVENT_STOP_*) */
    /* non-proportional loading (confined, --path) */
    int affine;                  /* the run was non-proportional */
    long contact;                /* MODE_CONTACT events (not cracks) */
    long stages;                 /* stages of the path completed */
    long cascade;                /* failures under the held part alone (at lambda 0) */
    /* the frictional model's slip loop (0 for the paper's model) */
    long slip_iterations;        /* re-solves of the slip / side loop */
    long slip_changes;           /* contact and tooth stiffness changes in it */
    long slip_refactors;         /* passes that refactored instead of updating */
    long slip_extrapolations;    /* secants set by the fast loop's extrapolation */
    long slip_capped;            /* events whose loop reached --status-cap */
    long slip_unsettled;         /* events whose loop ended with a contact off its law */
    double max_slip_violation;   /* largest ||fs|/|fn| - mu| off the law at an event (settled state) */
    long contacts;               /* contacts (BOND_CONTACT) at the end */
    long bending_failures;       /* --bending: failures reached by the bending criterion first */
    long partial_failures;       /* flat-joint: element failures that leave their joint partly
                                  * bonded (crack-stats: partial cracks) */
    long joint_failures;         /* flat-joint: element failures that break a joint's last
                                  * bonded element */
    /* largest overlap of two grains, -(gap0 + lambda dn) / min(r_a, r_b), at an event */
    double max_overlap_ratio;
    /* --stability-every: checks, stability events, factorizations, the
     * smallest and the last multiplier computed (INFINITY: none below the
     * next failure), and the seconds spent */
    long stability_checks, stability_events, stability_factorizations;
    long stability_mode_triggers; /* checks between the every-N ones, by the last mode's bound */
    double stability_min_mu, stability_last_mu, t_stability;
    /* --geometry updated (lib/engine/updated.c) */
    int updated;                 /* the run was on the deformed geometry */
    long geometry_updates;       /* states whose geometry the springs were put on */
    long geometry_refactors;     /* fresh factorizations for a turned geometry */
    long tangent_indefinite;     /* ... where K + K_sigma was not positive definite */
    long equilibrium_iterations; /* tangent solves restoring equilibrium */
    long unsettled;              /* restorations ended at their best state (a status cycle) */
    long relaxations, relaxation_steps; /* dynamic relaxations and their steps */
    double t_relax;              /* ... their seconds */
    long relax_stalled;          /* ... that ended without converging (lib/solver/dynamics.h) */
    double max_unbalanced_ratio; /* largest mean unbalanced-force ratio at a restoration's end */
    long compare_steps;          /* --solver-compare: the other scheme's steps on the same motions */
    double t_compare;            /* ... its seconds */
    long compare_stalled;        /* ... its motions that did not converge */
    long free_grains;            /* grains given dofs of their own (rattlers, mechanisms) */
    long regularised;            /* grains that came free in the run (their tangent regularised) */
    long slow_accepted;          /* restorations ended at rest within --solver-unbalanced where
                                  * Newton converged only linearly */
    long stick_restores;         /* restorations that stalled and went on with sticking tangents */
    double max_equilibrium_residual; /* largest |R| / |F_ext| accepted */
    long contacts_formed;        /* grain pairs not bonded that came into contact */
    long instability_events;     /* MODE_INSTABILITY events */
    double instability_max_grain_share; /* largest share of them one grain moved most in */
    double energy_released;      /* by the instability events */
    long cascade_events;         /* failures at a fixed control after a redistribution */
    long increments;             /* control increments without a failure (--max-increment) */
    double last_axial_strain;    /* of the last event, from the axial stage's start */
    int last_held;               /* the last event was in the held confinement's stage */
    double until_strain;         /* --until-strain of the run (0: none) */
    double axial_stage_strain;   /* the axial strain where the axial stage began */
    /* the consistent tangent's solves (--solver-lu-reuse) */
    long lu_factorizations;      /* numeric LU factorizations */
    long krylov_solves;          /* solves by GMRES with an earlier LU as preconditioner */
    long krylov_iterations;      /* ... their iterations */
    long krylov_fallbacks;       /* ... that did not converge: a fresh LU then */
    double t_lu_factor;          /* seconds in the LU factorizations */
    long restore_reasons[SOLVER_NREASONS]; /* restorations by the reason they ended */
    int restore_last;            /* ... the last one's */
    /* laboratory boundaries (assemble --sides, --platen-friction) */
    int platen_friction;         /* the run had platen friction */
    long platen_contacts;        /* closed platen contacts at the last state */
    long platen_sliding;         /* ... of them sliding (|fs| = mu |fn|) */
    double max_platen_friction_ratio; /* largest |fs| / (mu |fn|) of a closed platen contact */
    /* --solver explicit (lib/engine/explicit.c) */
    int explicit_run;            /* the run was by explicit steps */
    long explicit_steps;         /* steps taken */
    long explicit_scans;         /* contact scans (a grain moved half the margin) */
    long explicit_settle_steps;  /* steps at a held platen (--explicit-settle) */
    double explicit_unbalanced_first; /* |R| / |F_ext| at the first failure's step */
    double explicit_unbalanced_peak;  /* ... at the peak's */
} event_stats;

#endif
