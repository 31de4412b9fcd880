/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The records load-step writes and the later tools read (docs/FORMAT.md):
 * events (one row per failure), frames (the critical states kept), the
 * grain displacements of every frame and the bond states of every frame.
 * Each has one column layout, one typed writer and one typed reader with
 * one set of checks, used by load-step (lib/engine/events.c), flow
 * (lib/permeability.c) and crack-stats (lib/cracks.c); the bond law's
 * vocabulary (modes, states) is bond.h's.  Readers return DEM_OK, or
 * DEM_EDATA with "file:line: what" in err (util.h's status). */
#ifndef DEM_RECORDS_H
#define DEM_RECORDS_H

#include <stddef.h>
#include <stdint.h>

#include "bond.h"
#include "stream.h"
#include "util.h" /* dem_status */

/* ---- events: one row per failure, numbered 1, 2, ... ---- */

typedef struct {
    int64_t event;   /* 1, 2, ... strictly increasing */
    double load_factor, axial_stress, lateral_stress;
    double axial_strain, lateral_strain, volumetric_strain;
    int64_t element; /* the bond (MODE_TENSILE, MODE_SHEAR) or grain (MODE_GRAIN) */
    int mode;        /* MODE_* */
    double x, y;     /* where, mm */
    double angle;    /* crack plane, degrees in [0, 180) */
} event_record;

typedef struct {
    size_t n;
    event_record *row;
    const dem_section *sec; /* for row messages (dem_row_error) */
} event_records;

dem_section *records_new_events(dem_stream *out, size_t n);
void records_put_event(dem_section *sec, size_t row, const event_record *r);

/* Checks: event numbers from 1, strictly increasing; a known mode; the
 * element a grain (< ngrain) for MODE_GRAIN, else a bond (< nbond); angle in
 * [0, 180); load factor >= 0.  required: a missing section is an error,
 * else it reads as no events. */
dem_status records_read_events(const dem_stream *s, size_t ngrain, size_t nbond, int required,
                               event_records *ev, char *err, size_t errlen);
void event_records_free(event_records *ev);

/* The grain fractures (MODE_GRAIN) in event order: their number, and in
 * *event and *grain (allocated, free both) the event and the grain. */
size_t records_grain_fractures(const event_records *ev, int64_t **event, int64_t **grain);

/* The event that first broke each bond and how, from the events alone:
 * its own first failure, or the fracture of one of its grains if that came
 * first (MODE_GRAIN); a bond that failed in shear and later in tension
 * keeps the first event and reports the later mode.  0 / 0 for a bond
 * never broken.  first_event and mode hold b->n entries. */
void records_bond_failures(const event_records *ev, const int64_t *bond_a, const int64_t *bond_b,
                           size_t nbond, size_t ngrain, int64_t *first_event, int *mode);

/* ---- frames: the critical states kept, numbered 0..n-1 ---- */

typedef struct {
    int64_t event;   /* its event (0: frame 0, the undeformed state) */
    double load_factor, axial_strain;
    double u_bottom, u_top, u_left, u_right; /* platen displacements, mm */
} frame_record;

typedef struct {
    size_t n; /* 0: no frames section */
    frame_record *row;
    const dem_section *sec;
} frame_records;

dem_section *records_new_frames(dem_stream *out, size_t n);
void records_put_frame(dem_section *sec, size_t row, const frame_record *r);

/* Checks: at least frame 0; frames numbered 0..n-1 in order; frame 0 has
 * event 0; frame events do not decrease; with ev (NULL: not checked), every
 * frame's event other than 0 is a row of ev.  No section: n = 0. */
dem_status records_read_frames(const dem_stream *s, const event_records *ev, frame_records *fr,
                               char *err, size_t errlen);
void frame_records_free(frame_records *fr);

/* ---- displacements: per frame, the displacement of every grain ---- */

typedef struct {
    size_t nframe, ngrain;
    const dem_section *sec; /* NULL: no displacements section */
    int c_grain, c_ux, c_uy, c_rot;
    int64_t *start; /* rows of frame f: rows[start[f] .. start[f+1]) (nframe + 1) */
    int64_t *rows;
} displacement_records;

dem_section *records_new_displacements(dem_stream *out, size_t n);
void records_put_displacement(dem_section *sec, size_t row, int64_t frame, int64_t grain,
                              double ux, double uy, double rot);

/* Checks: the section goes with a frames section; rows name a frame of fr
 * and a grain < ngrain; each grain at most once per frame; every frame but
 * frame 0 (which may leave its zeros out) has every grain.  required: a
 * frames section without displacements is an error. */
dem_status records_read_displacements(const dem_stream *s, const frame_records *fr,
                                      size_t ngrain, int required, displacement_records *d,
                                      char *err, size_t errlen);
/* The displacements given for frame f into ux, uy and rot (NULL: not
 * wanted), indexed by grain; grains not given are left as they are.
 * Returns the number of rows of frame f. */
size_t records_frame_displacements(const displacement_records *d, size_t f, double *ux,
                                   double *uy, double *rot);
void displacement_records_free(displacement_records *d);

/* ---- bond_states: per frame, the state (BOND_*) of every bond ---- */

typedef struct {
    size_t nframe, nbond;
    unsigned char *state; /* nframe x nbond, frame-major; NULL: no section */
    /* load-step --frame-bonds stiffness: the normal and shear stiffness
     * (N/mm) of every bond in every frame as the frame's solve has it in K
     * (0: a bond not in the system), nframe x nbond as state; NULL: the
     * section has no kn, ks columns */
    double *kn, *ks;
} bond_state_records;

dem_section *records_new_bond_states(dem_stream *out, size_t n);
void records_put_bond_state(dem_section *sec, size_t row, int64_t frame, int64_t bond, int state);
/* The section with the columns kn, ks as well (load-step --frame-bonds
 * stiffness); its rows are put with records_put_bond_state, then
 * records_put_bond_stiffness. */
dem_section *records_new_bond_stiffness(dem_stream *out, size_t n);
void records_put_bond_stiffness(dem_section *sec, size_t row, double kn, double ks);

/* Checks: rows name a frame of fr and a bond < nbond, a known state
 * (BOND_INTACT..BOND_CONTACT), each (frame, bond) once, every bond in
 * every frame; a kn or ks column: both, of type f, every value finite and
 * >= 0.  No section: state NULL. */
dem_status records_read_bond_states(const dem_stream *s, const frame_records *fr, size_t nbond,
                                    bond_state_records *bs, char *err, size_t errlen);
void bond_state_records_free(bond_state_records *bs);

/* Column indices for "name:t name:t ..." of sec (at most 16 columns);
 * DEM_OK, or DEM_EDATA with the message of the first one missing. */
dem_status records_need_cols(const dem_section *sec, const char *spec, int *col, char *err,
                             size_t errlen);

#endif
