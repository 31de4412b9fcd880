/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The event loops' shared record keeping (internal to lib/events.c and
 * lib/large.c): the state of a loop, the critical state of an event, the
 * frames, what a run has recorded, and the steps both loops take the same
 * way (record an event, its frames and stop rules, degrade an element,
 * write the sections). */
#ifndef DEM_EVENTS_LOOP_H
#define DEM_EVENTS_LOOP_H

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
    mech_system *m;
    const event_options *o;
    event_stats *st;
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
    char *msg;
    size_t msglen;
} loop_ctx;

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
