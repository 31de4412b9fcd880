/* SPDX-License-Identifier: GPL-2.0-or-later */
/* What assemble decides before it builds K: the defaults of the mechanics
 * options (mech.h, mech_options_defaults), the rules between its options
 * (which model takes which option, the frictional model's own default of
 * the friction slope), the material and units files merged into the bond
 * material, the check of a material file's cement ratio against the
 * stream's, and the Matrix Market export.  docs/MODEL.md. */
#ifndef DEM_ASSEMBLY_H
#define DEM_ASSEMBLY_H

#include "bond.h"
#include "material.h"
#include "mech.h"
#include "stream.h"
#include "units.h"
#include "util.h" /* dem_status */

/* What the command line said besides the values (lib/opt.h, opt_given). */
typedef struct {
    const char *material_path, *units_path; /* --material, --units (NULL: none) */
    int friction, shear_teeth, friction_slope; /* --friction, --shear-teeth, --friction-slope */
    int ratio;                                 /* --ratio given */
    int model;  /* --model given (else a material file's model line decides) */
    int joint_elements; /* --joint-elements given */
    const char *confinement; /* --confinement as given (model units or "5MPa"; NULL: 0) */
} assembly_given;

/* The files read by bond_material_finish. */
typedef struct {
    material_params mp; /* --material (valid when given->material_path) */
    dem_units units;    /* the units keys of --units, else of --material */
    int have_units;
} assembly_files;

/* The material file's E G Ct Cs Cg and model into mat and the units
 * (DEM_EDATA with "file:line: ..." from the readers; DEM_EUSAGE for
 * --material with explicit bond factors, or a --model other than the
 * file's model line), then the model's rules on mat and mo (DEM_EUSAGE with
 * the message: an option of the other model, --confinement without
 * --loading confined), the frictional model's friction slope, then
 * --confinement into mo (in MPa with units: event_confinement_parse) and
 * --ratio for biaxial loading only. */
dem_status bond_material_finish(bond_material *mat, mech_options *mo,
                                const assembly_given *given, assembly_files *files, char *err,
                                size_t errlen);

/* A material file's cement_ratio (when it has one) against the stream's
 * header key cement_ratio: DEM_OK, or DEM_EDATA with "file:line: ...". */
dem_status assembly_check_cement_ratio(const assembly_files *files, const char *material_path,
                                       const dem_stream *s, char *err, size_t errlen);

/* The initial K to mm_path and the unit load to rhs_path (NULL: mm_path
 * + ".rhs").  DEM_OK, or DEM_EDATA naming the file that failed. */
dem_status assembly_write_matrix_market(mech_system *m, const char *mm_path,
                                        const char *rhs_path, char *err, size_t errlen);

#endif
