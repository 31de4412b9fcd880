/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Material files (docs/FORMAT.md, "Material files"): the micro-parameters
 * `calibrate` found, read by `assemble --material FILE`.  A text file of
 * `key value` lines, '#' comments, first line `demrock-material 1`.  The
 * bond factors E G Ct Cs Cg are required; cement_ratio (checked against
 * the stream's), radius_factor and length_factor (flow's c_r, c_l), the
 * material model (`model paper|frictional|flat-joint`, which calibrate writes; a file
 * without it, older ones, says nothing of the model) and the units keys
 * (units.h) are optional.  Values are dimensionless model
 * values printed with %.17g, so a file written and read back is exact. */
#ifndef DEM_MATERIAL_H
#define DEM_MATERIAL_H

#include <stddef.h>
#include <stdio.h>

#include "bond.h"
#include "stream.h"
#include "units.h"
#include "util.h" /* dem_status */

#define MATERIAL_MAGIC "demrock-material"

typedef struct {
    double E, G, Ct, Cs, Cg;  /* bond factors (Eq. 2, Fig. 6, Eq. 3) */
    double cement_ratio;      /* 0: not given */
    long cement_ratio_line;   /* its line in the file (for messages) */
    double radius_factor, length_factor; /* flow's c_r, c_l (1: flow's defaults) */
    int model;                /* BOND_MODEL_* of a `model` line; -1: none */
    long model_line;          /* its line in the file (for messages) */
    /* the model's own parameters, optional (0: not given, assemble's
     * defaults): `joint_elements N` (model flat-joint only) and `bending F`
     * (not with flat-joint); docs/MODEL-flat-joint.md, MODEL-bending.md */
    int joint_elements;
    double bending;
    long joint_elements_line, bending_line;
    int have_units;
    dem_units units;
} material_params;

void material_defaults(material_params *p); /* Table 2, no cement ratio, c_r = c_l = 1 */
/* DEM_OK, or DEM_EDATA with "path:line: what" (unknown or repeated key, a
 * missing required key, a value not finite and positive, a bad first line). */
dem_status material_read(const char *path, material_params *p, char *err, size_t errlen);
/* Write the file (every key, `model` when p->model >= 0; comment lines in
 * `comment`, each prefixed "# ", may be NULL).  0, or -1 on a write error. */
int material_write(FILE *f, const material_params *p, const char *comment);
/* E G Ct Cs Cg into a bond_material (stiffness scale 1: E, G are already
 * scaled), and joint_elements, bending when the file gives them. */
void material_apply(const material_params *p, bond_material *mat);
/* The material's keys of a stream beyond the bond factors, in one place
 * (assemble writes them, flow and dem-cat --physical read them): flow's
 * c_r, c_l (material_radius_factor, material_length_factor, written when
 * not 1) of p and the units (units_*, units.h) of u; NULL: none.  The keys
 * of an earlier material go first, so a second assemble never keeps them. */
void material_to_stream(dem_stream *s, const material_params *p, const dem_units *u);
/* Flow's c_r, c_l and layer thickness (model mm) from those keys, each
 * into its pointer where the stream has it (a NULL pointer: not wanted,
 * e.g. given as an option); 0, or -1 with the message. */
int material_flow_from_stream(const dem_stream *s, double *radius_factor, double *length_factor,
                              double *layer_thickness, char *err, size_t errlen);
/* Units u for the permeability of s (dem-cat --physical): -1 with the
 * message when u's layer thickness (> 0) is not the one flow computed k
 * with (flow_layer_thickness), else 0. */
int material_check_layer(const dem_stream *s, const dem_units *u, char *err, size_t errlen);

#endif
