/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Permeability of every frame of a stream (paper section 4.3.2): the
 * `flow` tool's driver.  It reads the frames, displacements and grain
 * fractures load-step wrote, builds the pore network of the cemented
 * specimen (pore.h), and for each frame coalesces the pores around the
 * grains fractured so far, deforms the conduits and solves the network
 * (flow.h) bottom to top and left to right.  See docs/MODEL-flow.md. */
#ifndef DEM_PERMEABILITY_H
#define DEM_PERMEABILITY_H

#include <stddef.h>
#include <stdio.h>

#include "flow.h"
#include "stream.h"

enum { FLOW_BOTH = 2 }; /* with FLOW_DIR_Y, FLOW_DIR_X as --direction values */
/* The cross-section of Darcy's law (--darcy-section): the span of the
 * network's grain centres across the flow (the default), or the box (the
 * rule before; a lattice of n columns carries n - 1 channels across a box
 * that holds n spacings, so k along the longer side came out low by
 * (n - 1)/n: docs/MODEL-flow.md, Permeability). */
enum { FLOW_SECTION_SPAN = 0, FLOW_SECTION_BOX = 1 };
#define FLOW_SECTION_CHOICES "span|box"

typedef struct {
    int direction;          /* FLOW_DIR_Y, FLOW_DIR_X or FLOW_BOTH */
    int method;             /* FLOW_DIRECT or FLOW_PCG */
    int ordering;           /* ORDERING_* (--ordering) */
    double pcg_tol;
    double balance_tol;     /* fail above this (exit 4) */
    double balance_warn;    /* report solves above this */
    double radius_factor;   /* c_r in r_p = c_r (L + dn) */
    double length_factor;   /* c_l in l_p = c_l W */
    double layer_thickness; /* mm; <= 0: the mean grain diameter */
    int darcy_section;      /* FLOW_SECTION_SPAN or FLOW_SECTION_BOX */
    const char *matrix_market; /* NULL or the path for the frame-0 y system */
} permeability_options;

/* Defaults: both directions, direct solves, auto ordering, pcg_tol 1e-10,
 * balance_tol FLOW_BALANCE_TOL, balance_warn FLOW_BALANCE_WARN, c_r = c_l = 1,
 * layer thickness 0 (the mean grain diameter), no Matrix Market file. */
void permeability_options_defaults(permeability_options *o);

typedef struct {
    size_t pores, conduits, frames, islands;
    double kyy, kxx;             /* frame 0 */
    double kyy_final, kxx_final; /* last frame */
    double flow_balance;         /* worst over all solves */
    size_t balance_warnings;     /* solves above balance_warn */
    size_t worst_balance_frame;
    long analyses, factorizations, iterations;
    double seconds_network;      /* building the pore network */
    double seconds_solve;        /* all frames */
    double layer_thickness;
    /* What the tool reports as warnings (permeability_warning): */
    size_t collapsed_frames;       /* frames whose deformed box is not positive: no row */
    size_t collapsed_first;        /* the first of them, its box and its row in the input */
    double collapsed_width, collapsed_height;
    char collapsed_where[256];
    size_t disconnected[2];        /* solves without an inlet-outlet path (k = 0), per direction */
    size_t disconnected_first[2];  /* the first frame of each */
    int zero_k0[2];                /* k of frame 0 is 0: relative k written as 0 */
} permeability_stats;

/* Do the frames of s come from the deformed geometry?  1 when the last
 * load-step of the stream's history ran with --geometry updated (its
 * frames hold large total displacements from the packed positions,
 * docs/MODEL-large.md), 0 otherwise (the frozen loop, or no load-step).
 * Their conduits open along the deformed line of centres
 * (pore_conduit_geometry_updated), and flow writes the header key
 * flow_geometry updated. */
int permeability_geometry_updated(const dem_stream *s);

/* Compute the pore network and permeabilities of stream s (in place: adds
 * the pores, conduits and permeability sections and the flow_* header
 * keys, leaves everything else untouched).  Returns DEM_OK; DEM_EDATA with
 * a message for bad input; DEM_ESINGULAR for a numerical failure.  Nothing
 * is printed: what went wrong in single frames is counted in st
 * (permeability_warning words it). */
dem_status permeability_stream(dem_stream *s, const permeability_options *o,
                               permeability_stats *st, char *err, size_t errlen);

/* The same; pressures != 0 adds the section pressures (frame:i pore:i
 * p_y:f p_x:f): for every frame and pore, the pore pressure of the y solve
 * (bottom 1, top 0) and of the x solve (left 1, right 0), -1 for a pore
 * left out of the solve (not connected to both reservoirs) or a direction
 * not computed.  Without it, a pressures section of the input (of an
 * earlier run) is removed. */
dem_status permeability_stream_pressures(dem_stream *s, const permeability_options *o,
                                         int pressures, permeability_stats *st, char *err,
                                         size_t errlen);

/* The k-th warning of a run (0, 1, ...) into buf: a collapsed frame, solves
 * without an inlet-outlet path, solves that missed the balance target, a
 * zero k at frame 0.  1, or 0 when there are fewer than k + 1. */
int permeability_warning(const permeability_stats *st, const permeability_options *o, size_t k,
                         char *buf, size_t len);

/* The --stats lines of flow (key<TAB>value) to f, without "seconds". */
void permeability_print_stats(FILE *f, const permeability_stats *st);

#endif
