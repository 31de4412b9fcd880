/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The state of one run of the event engine and the strategy tables it is
 * driven through (internal to the engine: lib/engine/events.c, the driver; the
 * controls of lib/engine/control.c; the geometries of lib/frozen*.c and
 * lib/updated*.c).  Below all of them: the critical state of an event, the
 * frames, what a run has recorded, and the steps every strategy takes the
 * same way (record an event with its frames and stop rules, write the
 * sections), in lib/engine/run.c.
 *
 * The driver (events_run) is one loop: at the head of an event the
 * geometry restores equilibrium (equilibrium), gives the next step from
 * the rates of the next failure (next: a failure or a batch of them, a
 * contact crossing, the end of a stage or an increment of the control),
 * the critical state of each element of the step (element), and degrades
 * and settles after each (degrade); the control gives the load at a
 * control value (stresses), the stop rule, and the stages. */
#ifndef DEM_RUN_H
#define DEM_RUN_H

#include "event_types.h"
#include "mech.h"
#include "stream.h"

typedef struct {
    long event;
    double lambda, axial_strain, ub, ut, ul, ur;
    double *u; /* unit-load displacements (ndof), NULL for frame 0 */
    int *state; /* bond states (BOND_*) at the frame, stored after u in u's block */
    double *kn, *ks; /* --frame-bonds stiffness: every bond's stiffness at the frame, in u's
                      * block after u; NULL without */
    int total;  /* u is the displacement itself (non-proportional loading), not per unit load */
} frame;



typedef struct {
    double lambda, sigma_axial, sigma_lateral, eps_axial, eps_lateral;
    double ub, ut, ul, ur;
    long element;
    int mode, kind; /* kind 0 bond, 1 grain, 2 loss of stability */
    double x, y, angle;
    int total; /* recorded with the total displacement (non-proportional loading) */
} event_rec;

/* --frames-at.  Pre-peak fractions F: the frame of the first event whose
 * load factor reaches F x the final peak.  That event is always a record
 * of the running maximum, so the records are kept (with their
 * displacements) while their load factor is >= min(F) x the running peak;
 * the choice is made at the end.  Post-peak fractions G: the first event
 * after the running peak at or below G x that peak; a new peak discards
 * them. */
typedef struct {
    const event_options *o;
    double fmin;
    frame *rec;              /* records of the running maximum, in event order */
    size_t nrec, reccap;
    frame post[EVENT_FRAMES_AT_MAX];
    int have_post[EVENT_FRAMES_AT_MAX];
} frames_at;

/* What the loop has recorded: the events, the frames, and the states at
 * the peak and at the last event (for their frames). */
typedef struct {
    event_rec *ev;
    size_t nev, cap;
    frame *fr;
    size_t nfr, frcap;
    event_rec peak_rec, last_rec;
    double *upeak, *ulast;
    int *speak, *slast;
    double *kpeak, *klast; /* --frame-bonds stiffness: kn then ks of every bond; else NULL */
    long below_peak; /* consecutive events after the peak at or below F x peak */
    frames_at fa;
    double t_last_progress, t_start;
} run_record;

typedef struct geometry_ops geometry_ops;
typedef struct control_ops control_ops;

/* One run of the engine: the system, the options, the stats, the record,
 * the strategies and their states, and the scratch the frozen geometry's
 * shared steps use. */
typedef struct loop_ctx {
    mech_system *m;
    const event_options *o;
    event_stats *st;
    run_record *rr;
    const control_ops *ctl;
    const geometry_ops *geo;
    void *cs;                  /* the control's state */
    void *gs;                  /* the geometry's state */
    void *ss;                  /* the explicit strategy's own (lib/engine/explicit.c; it runs
                                * on the updated geometry's state, gs) */
    size_t *gstart, *ginc; /* grain -> active bond incidence */
    double *u, *lam_b, *lam_g;
    double *gap0; /* initial surface gap of each grain-grain bond (overlap stat) */
    size_t *chg;  /* the frictional slip loop: bonds changed in a pass */
    double *chg_kn, *chg_ks;
    int *chg_side;
    size_t *cand;     /* ... its candidates: the side-dependent bonds at the event */
    double *slip_x, *slip_d; /* ... per bond, its secant and T(secant) - secant at the */
    int *slip_pass;          /* ... last pass that changed it (-1: none; secant loop) */
    long updates_at_refactor;
    double compliance0; /* F'u of the first solve */
    double resid_limit; /* residual accepted for the last solve */
    /* the stages of the control (held + ramp, path): the load factor where
     * the stage ends (INFINITY: none), a new stage's first restart, the
     * failures of the stage and the load factor of the last one */
    double lam_end;
    int new_stage;
    long stage_failures;
    double lam_done;
    /* the axial strain where the axial stage began (after a held
     * confinement; --until-strain counts from it, as a laboratory does) */
    double strain0;
    int held_stage;     /* the held confinement is settling: --until-strain waits */
    char *msg;
    size_t msglen;
} loop_ctx;

/* A candidate element of a step: its load factor, kind (0 bond, 1 grain,
 * 2 a side-dependent bond's crossing of dn = 0) and index. */
typedef struct {
    double lambda;
    int kind;
    size_t id;
} candidate;

/* What the geometry's next() found: failures (a batch of candidates, each
 * recorded, degraded and settled), a crossing (one candidate; the trace
 * goes on from it without a new equilibrium), the end of a stage or of an
 * increment of the control (no event), or nothing that can fail. */
enum { STEP_NONE = 0, STEP_FAILURES, STEP_CROSSING, STEP_STAGE_END, STEP_INCREMENT };
typedef struct {
    int what;
    candidate *batch;
    size_t n;
    double cap;    /* the stability limit of this damage state (INFINITY: none) */
    int pick_mode; /* --stability-next mode: the failure mode the buckling mode gives */
} engine_step;

/* The controls (lib/engine/control.c): what the load is at a control value. */
enum {
    CONTROL_PROPORTIONAL = 1, /* F lambda, u = lambda u1 */
    CONTROL_HELD_RAMP = 2,    /* F_c + lambda F: a held confinement and a ramp */
    CONTROL_PATH = 4,         /* the stages of a stress path (--path) */
    CONTROL_DISPLACEMENT = 8  /* the top platen's compression (--control displacement) */
};
struct control_ops {
    const char *name;
    int kind;          /* CONTROL_* */
    int two_rhs;       /* the load has a held part (u_c + lambda u_v) */
    /* the first stage: held stresses, ramp, its end (x->lam_end); 0 or a status */
    int (*begin)(loop_ctx *x);
    /* the stresses of event r at load factor lambda (frozen geometry) */
    void (*stresses)(loop_ctx *x, double lambda, event_rec *r);
    /* after event e: 1 stop (x->st->stop set), 2 the event limit, 0 go on */
    int (*stop_rule)(loop_ctx *x, long e, const event_rec *r);
    /* after a step: the end of a stage (a path's next one); *stop 1 at the last */
    int (*advance)(loop_ctx *x, const engine_step *s, int *stop);
    void (*finish)(loop_ctx *x, dem_stream *out);
    void (*free)(loop_ctx *x);
};

/* What a run asks of its geometry beyond the control (a geometry declares
 * those it runs; events_check_run refuses the others). */
enum {
    FEATURE_STABILITY = 1,      /* the stability check (--stability-every) */
    FEATURE_BENDING = 2,        /* bending springs (assemble --bending) */
    FEATURE_FRICTIONAL = 4,     /* the frictional model (assemble --model frictional) */
    FEATURE_PLATEN_FRICTION = 8, /* rough platens (assemble --platen-friction) */
    FEATURE_FLAT_JOINT = 16     /* the flat-joint model (assemble --model flat-joint) */
};

/* The geometries (lib/engine/frozen.c, lib/engine/updated.c, and the
 * explicit steps on the updated one, lib/engine/explicit.c): equilibrium,
 * the rates of the next failure, degrade-and-settle.  `controls` declares
 * the controls it runs (CONTROL_* bits), `features` what else (FEATURE_*),
 * of which `proportional_only` under the proportional control only;
 * `why_not` says in a phrase why it runs no more (a refusal's message). */
struct geometry_ops {
    const char *name;
    int controls, features, proportional_only;
    const char *why_not;
    int (*init)(loop_ctx *x, int *stop);
    int (*equilibrium)(loop_ctx *x);
    int (*next)(loop_ctx *x, engine_step *s, int *stop);
    void (*element)(loop_ctx *x, const candidate *c, const engine_step *s, event_rec *r);
    int (*degrade)(loop_ctx *x, const engine_step *s, const event_rec *r, int *stop);
    int (*after)(loop_ctx *x, const engine_step *s);
    /* the platens' displacements and strains of the state at load factor
     * lambda into r (a stage's end) */
    void (*state_at)(loop_ctx *x, double lambda, event_rec *r);
    /* around loop_record_event: the state an event is recorded with */
    void (*before_record)(loop_ctx *x, event_rec *r);
    void (*after_record)(loop_ctx *x, const event_rec *r);
    /* at the end, before the events are written: the stop of the status */
    void (*end)(loop_ctx *x, int status);
    /* ... after them: the sections and stats of its own */
    void (*finish)(loop_ctx *x, dem_stream *out);
    void (*free)(loop_ctx *x);
};

extern const geometry_ops frozen_geometry, updated_geometry;
/* load-step --solver explicit (lib/engine/explicit.c): the updated
 * geometry's springs by explicit damped steps at a platen rate */
extern const geometry_ops explicit_geometry;
extern const control_ops proportional_control, held_ramp_control, path_control,
    displacement_control;

/* The name of a stop (EVENT_STOP_*), as --stats writes it. */
const char *event_stop_name(int stop);
/* Crack-plane angle in degrees in [0, 180) of the direction (dx, dy). */
double event_angle(double dx, double dy);

/* The message of a status (x->msg); returns status. */
int loop_say(loop_ctx *x, int status, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
/* The status and message of a run that SIGINT or SIGTERM interrupted
 * (dem_interrupted): the events and frames so far are written. */
int loop_interrupted(loop_ctx *x);
/* Record event r through the geometry's hooks: the event, its frames, the
 * progress report; the control's stop rule's verdict. */
int loop_record(loop_ctx *x, event_rec *r);
/* The largest overlap of two grains at load factor lambda (frozen). */
void loop_overlap_stat(loop_ctx *x, double lambda);
void loop_grain_motion(const mech_system *m, const double *u, double lambda, long event,
                       event_stats *st);

/* Step 1 of the set-up: the active bonds of every grain (x->gstart, x->ginc). */
void loop_incidence(loop_ctx *x);
void loop_record_init(run_record *rr, const mech_system *m, const event_options *o);
void loop_record_free(run_record *rr);
/* Record event r (x->u: its displacement per unit load, or the total one
 * with r->total): counts, peak and last states, frames; its number. */
long loop_record_event(loop_ctx *x, run_record *rr, const event_rec *r);
void loop_progress(loop_ctx *x, run_record *rr, long e, const event_rec *r);
/* The stop rules after event e: 1 stop (x->st->stop set), 2 the event
 * limit, 0 go on. */
int loop_stop_rule(loop_ctx *x, run_record *rr, long e, const event_rec *r);
/* Step 5: degrade the failed element of r (the paper's rules or the
 * frictional model); the side of a side-dependent bond from x->u. */
int loop_degrade(loop_ctx *x, const event_rec *r);
/* Platen (or gauge) displacements and strains of lambda x u into r. */
void loop_kinematics(const mech_system *m, const double *u, double lambda, event_rec *r);
/* The load factor of the first failure (bond_mode_is_crack) over the
 * peak's (0: none). */
double loop_first_failure_fraction(const run_record *rr, const event_stats *st);
void loop_final_frames(loop_ctx *x, run_record *rr);
void loop_write_output(loop_ctx *x, dem_stream *out, const event_rec *ev, size_t nev, frame *fr,
                       size_t nfr);

#endif
