/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The tools as library modules (GMT's model): the body
 * of every tool (after its option parsing: reading the input stream, the
 * checks, the work, writing the output and the stats) is one call here,
 * with a request struct its main() fills from the option table.  A module
 * that transforms a stream (cement, assemble, load-step, flow) runs either
 * on the tool's input and output (a module_io: the file or stdin, stdout,
 * --format, --stats and the history line) or on a stream in memory (io
 * NULL: the caller's stream is transformed in place, nothing is printed,
 * nothing written), so that another module (calibrate) runs the same code,
 * with the same checks, as the pipeline `pack | cement | assemble |
 * load-step | flow` a user types. */
#ifndef DEM_MODULES_H
#define DEM_MODULES_H

#include <stddef.h>
#include <stdio.h>

#include "assembly.h"
#include "bond.h"
#include "cement.h"
#include "cracks.h"
#include "event_options.h"
#include "events.h"
#include "mech.h"
#include "pack.h"
#include "permeability.h"
#include "stream.h"
#include "util.h" /* dem_status */

/* A module's outside: the command line (its history line), the input,
 * the output encoding (TOOL_FORMAT_*) and --stats (the stats stream of
 * util.h).  Writing stdout fails the process as tool_write does (exit 1;
 * a reader that has gone is not an error). */
typedef struct {
    const char *input; /* path; NULL or "-": stdin */
    int format;        /* TOOL_FORMAT_* */
    int stats;         /* --stats: the summary on the stats stream */
    int argc;
    char **argv;
} module_io;

/* A copy of src into dst (initialized here): header lines in order,
 * sections with their rows; the source name is kept. */
void module_stream_copy(dem_stream *dst, const dem_stream *src);

/* ---- pack: a packing (or an import) as the grains section ---- */
typedef struct {
    pack_params p;
    const char *from;  /* --from TSV (NULL: a random packing) */
    double overlap_tol, max_memory;
} pack_request;
void pack_request_defaults(pack_request *rq);
/* The checks, the packing and its grains into out (initialized by the
 * caller; units mm, seed), its stats to stats (NULL: none).  DEM_OK or a
 * status with the message. */
dem_status pack_module_stream(const pack_request *rq, dem_stream *out, FILE *stats, char *err,
                              size_t errlen);
/* The tool: the same, written to stdout. */
dem_status pack_module(const pack_request *rq, const module_io *io, char *err, size_t errlen);

/* ---- cement: the bonds of a packing ---- */
/* io NULL: on mem.  DEM_OK or a status with the message. */
dem_status cement_module(const cement_params *p, const module_io *io, dem_stream *mem,
                         char *err, size_t errlen);

/* ---- assemble: material, loading, springs, skeleton, pins ---- */
typedef struct {
    bond_material mat;      /* the options (before bond_material_finish) */
    mech_options mo;
    assembly_given given;   /* what the command line said beyond the values */
    const char *mm_path, *rhs_path; /* --matrix-market, --rhs */
    /* Not an option of the tool: the platen bonds of the stream this many
     * times wider (its bonds section rewritten, header key
     * platen_bond_scale): calibrate's direct tension, whose end caps are
     * glued stronger than the rock (CAL_GLUE_FACTOR).  1: as cemented. */
    double platen_bond_scale;
} assemble_request;
void assemble_request_defaults(assemble_request *rq);
/* The rules of the options (bond_material_finish), the stream's grains and
 * bonds, the material file's cement ratio, the build, the Matrix Market
 * files and the model keys and sections; io NULL: on mem.  t_build (may be
 * NULL): seconds of the build. */
dem_status assemble_module(const assemble_request *rq, const module_io *io, dem_stream *mem,
                           double *t_build, char *err, size_t errlen);

/* ---- load-step: the event-driven loading ---- */
typedef struct {
    event_options eo;           /* parsed and completed (frames-at, solve mode, progress) */
    int ordering;               /* ORDERING_* */
    const char *path_file;      /* --path (NULL: the stream's loading) */
    const char *confinement;    /* --confinement as given (NULL: the stream's) */
    event_run_choices given;    /* stability_given, updated_given (confinement: the module's) */
    /* Not an option of the tool: the unit load reversed (calibrate's
     * direct tension is the uniaxial case pulled instead of pushed). */
    int reverse_load;
} load_step_request;
void load_step_request_defaults(load_step_request *rq);
/* What a run did, for a caller in memory. */
typedef struct {
    event_stats es;
    int ran;                    /* the event loop ran (its status is the module's) */
    double t_build, t_events;   /* seconds of the build and of the loop */
} load_step_result;
/* The path file, the stream's specimen, material, loading and pins, the
 * rules of event_options_check, the build and its check against the
 * stream, the event loop and its header keys; with io, the warnings on
 * stderr, the stream on stdout (also after a collapse or a singular
 * system: every event so far) and the stats.  io NULL: on mem, silent.
 * DEM_OK, or a status with the message (DEM_ECOLLAPSE, DEM_ESINGULAR:
 * the events up to then are in the stream). */
dem_status load_step_module(const load_step_request *rq, const module_io *io, dem_stream *mem,
                            load_step_result *res, char *err, size_t errlen);

/* ---- flow: the pore network and the permeability of every frame ---- */
typedef struct {
    permeability_options o;
    int pressures;          /* --pressures */
    /* given on the command line: the material's keys do not override them */
    int radius_given, length_given, layer_given;
} flow_request;
void flow_request_defaults(flow_request *rq);
/* io NULL: on mem, the warnings not printed (they are in *ps, may be NULL). */
dem_status flow_module(const flow_request *rq, const module_io *io, dem_stream *mem,
                       permeability_stats *ps, double *t_flow, char *err, size_t errlen);

/* ---- crack-stats: the microcrack tables ---- */
typedef struct {
    crack_options co;
    const char *out, *specimen_at; /* --out DIR, --specimen-at */
    int pass;                      /* --pass: the stream to stdout */
} crack_stats_request;
dem_status crack_stats_module(const crack_stats_request *rq, const module_io *io, char *err,
                              size_t errlen);

/* ---- dem-cat: check, convert, extract ---- */
typedef struct {
    const char *section, *key, *units_path; /* --section, --header, --units */
    int physical;                           /* --physical */
} dem_cat_request;
dem_status dem_cat_module(const dem_cat_request *rq, const module_io *io, char *err,
                          size_t errlen);

#endif
