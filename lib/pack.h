/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Random packings of discs in a box [0,W] x [0,H] without overlaps
 * (paper section 4.3.3), and import of packings made elsewhere.  The
 * radii are drawn first so that their total area gives the target areal
 * density, the discs are placed at random, and the overlaps are relaxed
 * away by minimising a soft overlap energy (FIRE) over a cell-list
 * neighbour list, so the cost is O(N).  docs/MODEL-pack-cement.md. */
#ifndef DEM_PACK_H
#define DEM_PACK_H

#include <stddef.h>
#include <stdio.h>

#include "model.h"
#include "util.h" /* dem_status */

typedef enum { PACK_UNIFORM = 0, PACK_LOGNORMAL = 1 } pack_distribution;
#define PACK_DISTRIBUTION_CHOICES "uniform|lognormal"

/* How the drawn grains are placed.  RELAX: at random, overlaps allowed,
 * then relaxed apart (FIRE), so that many grains end up touching.  RSA:
 * random sequential addition, the paper's wording (section 4.3.3: placed at
 * random "until a specified areal density is achieved ... need not be
 * touching, but are not allowed to overlap"): each grain in the order drawn
 * is put at uniformly random positions until one is free (no grain closer
 * than r_i + r_j + min_gap, inside the box); after PACK_RSA_ATTEMPTS (or
 * rsa_attempts) consecutive failed positions the packing is jammed and
 * placement stops.  RSA of discs jams near an areal density of 0.55 (0.547
 * for equal discs), below the paper's 0.64. */
typedef enum { PACK_RELAX = 0, PACK_RSA = 1 } pack_method;
#define PACK_METHOD_CHOICES "relax|rsa"
#define PACK_RSA_ATTEMPTS 100000

/* A progress report of the relaxation ("relaxing: step ..."), through the
 * caller's function: the library does not print. */
typedef void pack_progress_fn(void *arg, const char *line);

typedef struct {
    double width, height;   /* box, mm (with grains > 0: the aspect ratio only) */
    double dmin, dmax;      /* diameter range, mm */
    int distribution;       /* pack_distribution */
    double sigma_ln;        /* lognormal: standard deviation of ln d */
    double density;         /* target areal density (grain area / box area) */
    double min_gap;         /* smallest surface gap between grains, mm */
    long grains;            /* > 0: this many grains, box scaled to fit */
    long seed;              /* GSL mt19937 seed (>= 1) */
    long max_iter;          /* relaxation step limit */
    int progress;           /* progress reports (to progress_fn) */
    double progress_seconds; /* seconds between progress reports (0: 1 s) */
    pack_progress_fn *progress_fn; /* where progress reports go (NULL: nowhere) */
    void *progress_arg;
    int method;             /* pack_method (0: relax, the default) */
    long rsa_attempts;      /* RSA: consecutive failed positions that mean jammed (0: default) */
    int accept_jamming;     /* RSA: keep the jammed packing below the target density */
} pack_params;

/* pack's defaults, stated once in lib/pack.c (tools/pack.c and calibrate
 * take them): the paper's box, diameter range and areal density (section
 * 4.3.3), uniform diameters, no gap, seed 1, relax placement, no progress. */
void pack_params_defaults(pack_params *p);

/* The rules between pack's options (from: --from FILE, NULL for none):
 * dmax >= dmin, --from fixes the grains (no --grains, no --method rsa),
 * --accept-jamming and --rsa-attempts only with --method rsa.  DEM_OK, or
 * DEM_EUSAGE with the message. */
dem_status pack_params_check(const pack_params *p, const char *from, char *err, size_t errlen);

/* Refuse a request before anything is allocated: more grains than
 * PACK_MAX_GRAINS (DEM_EUSAGE), or more memory than max_memory_gb (0: half
 * the physical memory; DEM_EDATA).  *grains and *limit (bytes) get what
 * the request needs and the limit applied. */
dem_status pack_memory_check(const pack_params *p, double max_memory_gb, double *grains,
                             double *limit, char *err, size_t errlen);

/* Largest packing pack makes (--grains, and the count a box holds). */
#define PACK_MAX_GRAINS 100000000LL

/* Peak memory of pack_generate, measured with /usr/bin/time (maximum
 * resident set): 14 MB at 10^5 grains, 49 MB at 4 10^5, 222 MB at 2 10^6,
 * i.e. 111-119 bytes per grain (coordinates, FIRE velocities and forces,
 * the neighbour pairs and the cell list during the relaxation); counted
 * as 128 bytes per grain plus 8 MB. */
#define PACK_BYTES_PER_GRAIN 128.0
#define PACK_BYTES_BASE 8e6

/* The number of grains the parameters ask for: p->grains, or the expected
 * count of a filled box (target area over the mean grain area of the
 * diameter distribution), before anything is drawn. */
double pack_expected_grains(const pack_params *p);

/* Memory pack_generate needs for n grains, bytes. */
double pack_memory_needed(double n);

typedef struct {
    double areal_density;   /* sum of pi r^2 / (W H) */
    double min_gap;         /* smallest grain-grain surface gap achieved, mm */
    long long iterations;   /* relaxation steps */
    /* RSA only */
    int jammed;             /* placement stopped at jamming (then placed < drawn) */
    size_t drawn, placed;   /* grains drawn for the target density, grains placed */
    long long attempts;     /* positions tried in all */
} pack_report;

/* Draw the radii for params (see docs for the density rule).  On return
 * g->n, g->r, g->box_width, g->box_height are set.  Returns DEM_OK, or
 * DEM_EDATA with a message. */
dem_status pack_draw_radii(const pack_params *p, grain_set *g, char *err, size_t errlen);

/* Make a packing: radii, random placement, relaxation (or random sequential
 * addition with p->method PACK_RSA).  Returns DEM_OK, or DEM_EDATA with a
 * message when the parameters cannot be met (e.g. a density above jamming,
 * where the overlaps do not relax away within max_iter steps, or where RSA
 * jams: the message names the density reached; with accept_jamming the
 * jammed packing is returned instead, rep->jammed set). */
dem_status pack_generate(const pack_params *p, grain_set *g, pack_report *rep, char *err,
                         size_t errlen);

/* Default of --overlap-tol: overlaps of imported packings up to this
 * fraction of the smaller radius are rounding (another code's export). */
#define PACK_OVERLAP_TOL 1e-9

typedef struct {
    double max_overlap_ratio; /* largest (r_i + r_j + min_gap - d) / min(r_i, r_j), 0 if none */
    size_t shrunk;            /* grains whose radius was reduced to remove such overlaps */
} pack_import_report;

/* Read a TSV of "x y radius" (mm), one grain per line, '#' comments and
 * blank lines allowed, into a box of the given size, checked: numbers,
 * three fields, radius > 0, inside the box, no pair closer than min_gap
 * (no overlaps when 0) by more than overlap_tol times the smaller radius.
 * Overlaps within the tolerance are removed by shrinking both radii (in
 * proportion to the radii; each by at most overlap_tol of itself), so the
 * grains section passes the readers' 1e-12 check.  rep may be NULL.
 * Returns DEM_OK, or DEM_EDATA with "path:line: what" in err. */
dem_status pack_read_tsv_tol(const char *path, double width, double height, double min_gap,
                             double overlap_tol, grain_set *g, pack_import_report *rep,
                             char *err, size_t errlen);
/* The same with the default tolerance PACK_OVERLAP_TOL and no report. */
dem_status pack_read_tsv(const char *path, double width, double height, double min_gap,
                         grain_set *g, char *err, size_t errlen);

/* The --stats lines of pack (key<TAB>value) to f, without seconds (the
 * tool's): of a made packing (method, its report rep and the grains g):
 * the method's figures (rsa: density_reached, rsa_jammed, rsa_drawn,
 * rsa_placed, rsa_attempts; relax: relax_steps), then grains,
 * areal_density, box_width, box_height, min_gap (the report's). */
void pack_print_stats(FILE *f, int method, const pack_report *rep, const grain_set *g);
/* ... of an imported packing: max_overlap_ratio, shrunk_grains, then the
 * same grain figures, min_gap measured on g. */
void pack_print_import_stats(FILE *f, const pack_import_report *rep, const grain_set *g);

/* Sum of grain areas over the box area. */
double pack_areal_density(const grain_set *g);

/* Smallest surface gap d - r_i - r_j over all pairs (cell list), mm;
 * INFINITY with fewer than two grains. */
double pack_min_gap(const grain_set *g);

#endif
