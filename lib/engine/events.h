/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The event-driven loading of section 4.3.3, steps 3-6: solve under the
 * unit load, bring the shear-failed bonds to a consistent tension /
 * compression status, find the element with the smallest load factor to
 * failure (bond envelope of Fig. 6 or grain fracture, Eq. 3), record that
 * critical state as an event (and a frame of displacements at the chosen
 * cadence), degrade the element, and repeat until a stop rule holds. */
#ifndef DEM_EVENTS_H
#define DEM_EVENTS_H

#include "event_types.h"
#include "run.h" /* event_stop_name, event_angle */
#include "mech.h"
#include "stress_path.h"
#include "stream.h"

void event_options_defaults(event_options *o);

/* Parse a --frames-at list "F,F,...,post:G,..." (0 < F <= 1, 0 < G < 1)
 * into o.  DEM_OK, or DEM_EUSAGE with a message. */
dem_status event_parse_frames_at(event_options *o, const char *list, char *err,
                                 size_t errlen);

/* Run the event loop on a built system (the geometry o->geometry, the
 * control from o->control, o->path and the stream's held part) and add the
 * events, frames and displacements sections to out.  Returns 0 (stopped by a rule), or
 * EXIT_COLLAPSE / EXIT_SINGULAR / EXIT_DATA with a message; the sections
 * hold every event up to that point in all cases. */
dem_status events_run(mech_system *m, const event_options *o, dem_stream *out, event_stats *st,
                      char *msg, size_t msglen);

/* What a run asks (the control from o and a held confinement, the
 * FEATURE_* bits of run.h) against what the strategies declare they run:
 * DEM_OK, or DEM_EUSAGE with a message naming the option. */
dem_status events_check_run(const event_options *o, int confined, int features, char *err,
                            size_t errlen);

/* The --stats lines of load-step (key<TAB>value) to f, without "seconds":
 * the loop's stats, the system's counters and timings (m), max_imbalance
 * only with check (--check); seconds_build and seconds_factor_loop are the
 * tool's timings of the build and of the factorizations in the loop. */
void events_print_stats(FILE *f, const event_stats *es, const mech_system *m, int check,
                        double seconds_build, double seconds_factor_loop);


#endif
