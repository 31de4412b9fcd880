/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Stress paths of the laboratory (load-step --path FILE): a list of stages,
 * each holding the stress it starts from and ramping one direction until a
 * target stress or a number of failures, so loading, partial unloading and
 * re-loading at another confinement run in one stream.  The file format is
 * docs/FORMAT.md "Path files"; the mechanics docs/MODEL-mechanics.md
 * "Non-proportional loading". */
#ifndef DEM_STRESS_PATH_H
#define DEM_STRESS_PATH_H

#include <stddef.h>

#include "util.h" /* dem_status */

/* Stage kinds: the ramped direction (the other stress is held). */
enum { STAGE_HYDROSTATIC = 0, STAGE_AXIAL, STAGE_LATERAL, STAGE_UNLOAD_AXIAL,
       STAGE_UNLOAD_LATERAL };
#define PATH_STAGE_KINDS "hydrostatic|axial|lateral|unload-axial|unload-lateral"
/* How a stage ends: its measure (mean stress for hydrostatic, else the
 * ramped stress) reaching the target, a count of failures (cracks: tensile,
 * shear, grain) in the stage, or only the run's stop rules (last stage). */
enum { UNTIL_NONE = 0, UNTIL_STRESS = 1, UNTIL_FAILURES = 2 };

typedef struct {
    int kind, until;
    double target;   /* a stress (UNTIL_STRESS) or a count (UNTIL_FAILURES) */
    double da, dl;   /* the ramp: axial force da and lateral stress dl / W per unit
                      * load factor (mech_set_affine_load) */
    long line;       /* line in the file */
} path_stage;

typedef struct {
    char source[512]; /* the file name, for file:line messages */
    size_t n;
    path_stage *stage;
    /* the stresses held when the first stage starts: 0, or a first row
     * "hold AXIAL LATERAL" (applied at once: what fails under them fails
     * in the cascade at lambda 0 of the first stage) */
    double start_axial, start_lateral;
} stress_path;

/* Parse the text of a path file (source names it in messages).  DEM_OK,
 * or DEM_EDATA with "source:line: ..." in err. */
dem_status path_parse(stress_path *p, const char *text, const char *source, char *err,
                      size_t errlen);
/* Read and parse a path file.  DEM_OK or DEM_EDATA with a message. */
dem_status path_read(stress_path *p, const char *file, char *err, size_t errlen);
void path_free(stress_path *p);

/* The stage's measure at the stresses (sa, sl): the mean for hydrostatic,
 * else the ramped stress; and its rate per unit load factor for a box of
 * width W (negative for unloading). */
double path_measure(const path_stage *s, double sa, double sl);
double path_rate(const path_stage *s, double W);
const char *path_kind_name(int kind);

#endif
