/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The event-driven loading of section 4.3.3, steps 3-6: solve under the
 * unit load, bring the shear-failed bonds to a consistent tension /
 * compression status, find the element with the smallest load factor to
 * failure (bond envelope of Fig. 6 or grain fracture, Eq. 3), record that
 * critical state as an event (and a frame of displacements at the chosen
 * cadence), degrade the element, and repeat until a stop rule holds. */
#ifndef DEM_EVENTS_H
#define DEM_EVENTS_H

#include "mech.h"
#include "stream.h"

/* Relative tolerance under which two load factors are a tie; ties go to
 * the lowest element kind (bond before grain), then the lowest id. */
#define EVENT_TIE_REL 1e-12
/* Equilibrium tolerance of --check (mech_equilibrium). */
#define EVENT_CHECK_EQUILIBRIUM 1e-9
/* A pin force above this (relative to |F|_inf) means the load is carried
 * by a rigid mode: no load path. */
#define EVENT_PIN_FORCE_TOL 1e-6

typedef struct {
    long max_events;          /* 0: no limit */
    double until_post_peak;   /* 0: off; else stop after the peak once lambda <= F peak */
    long refactor_every;      /* refactor after this many factor updates */
    double residual_tol;      /* refactor when |K u - F| / |F| exceeds it */
    int exact;                /* refactor at every event (no updates) */
    long frames_every;        /* frame cadence in events (0: peak and last only) */
    int check;                /* verify equilibrium and residual at every event */
    int status_cap;           /* iterations of the shear-failed status loop */
    int progress;             /* progress lines on stderr */
} event_options;

void event_options_defaults(event_options *o);

typedef struct {
    long events, peak_event, tensile, shear, grain;
    double peak_load_factor, axial_strain_at_peak, first_failure_load_fraction;
    double max_residual, max_imbalance, max_pin_force;
    long status_iterations, status_unresolved, residual_refactors, frames;
    double t_search;
    char stop_reason[64];
} event_stats;

/* Run the event loop on a built system and add the events, frames and
 * displacements sections to out.  Returns 0 (stopped by a rule), or
 * EXIT_COLLAPSE / EXIT_SINGULAR / EXIT_DATA with a message; the sections
 * hold every event up to that point in all cases. */
int events_run(mech_system *m, const event_options *o, dem_stream *out, event_stats *st,
               char *msg, size_t msglen);

/* Crack-plane angle in degrees in [0, 180) of the direction (dx, dy). */
double event_angle(double dx, double dy);

#endif
