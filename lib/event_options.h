/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The rules between the options of a loading run and the model it runs on
 * (load-step's and calibrate's runs), in one place: the frictional model's
 * stability check on by default, the --stability-* options only with the
 * check on, the frictional model and the check under proportional loading
 * only, the explicit mode's options with it only and it on the updated
 * geometry to a strain, a path on a stream with both platens free and starting from its
 * confinement, and a confinement given in model or physical units. */
#ifndef DEM_EVENT_OPTIONS_H
#define DEM_EVENT_OPTIONS_H

#include <stddef.h>

#include "bond.h"
#include "events.h"
#include "mech.h"
#include "stress_path.h"
#include "stream.h"
#include "units.h"
#include "util.h" /* dem_status */

/* The largest confining stress accepted (model stress units): the held
 * forces confinement x box width stay far from overflow. */
#define EVENT_CONFINEMENT_MAX 1e12

/* What the caller was given beyond event_options. */
typedef struct {
    int stability_given; /* --stability-every given (else: the material's default) */
    double confinement;  /* --confinement in model units (< 0: not given, the stream's) */
    int updated_given;   /* --control, --geometry-tol or --max-increment given */
    int steps_given;     /* --geometry-tol or --max-increment given (the event loop's steps) */
    int explicit_given;  /* --explicit-rate, --explicit-damping or --explicit-settle given */
} event_run_choices;

/* Check o against the material and loading (mo: mech_params_from_stream's,
 * with its confinement replaced by c->confinement when given) and
 * complete o: the frictional model's stability check
 * (EVENT_STABILITY_RECOMMENDED) unless c->stability_given.  DEM_OK, or
 * DEM_EUSAGE with the message in err. */
dem_status event_options_check(event_options *o, const bond_material *mat, mech_options *mo,
                               const event_run_choices *c, char *err, size_t errlen);

/* A confining stress: a number in the stream's stress units, or a number
 * followed by "MPa" (needs units: u, from the stream's units_* keys, NULL
 * if it has none), into *model (model units; within
 * 0..EVENT_CONFINEMENT_MAX).  DEM_OK or DEM_EUSAGE with the message. */
dem_status event_confinement_parse(const char *text, const dem_units *u, double *model,
                                   char *err, size_t errlen);

/* The header keys that say what ran: load_path (the stages of a path run,
 * "hold:A:L;kind:until:target;...", whole however many stages; removed
 * for a run without one) and loading_confinement (mo's, when
 * confinement_given replaced the stream's). */
void event_run_header(dem_stream *s, const stress_path *path, const mech_options *mo,
                      int confinement_given);

#endif
