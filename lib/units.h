/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The one declared mapping from the model's dimensionless values to
 * physical units (docs/MODEL-units.md): the stress unit (one unit of the
 * stiffness factors and stresses, in GPa), the length unit (one model mm
 * in physical mm), the fluid viscosity (mPa s; k does not depend on it) and
 * the layer thickness the 2-D network stands for.  Conversions are done
 * in long double (64-bit significand), so that dimensionless -> physical ->
 * dimensionless returns the same double exactly (a physical value printed
 * with UNITS_DIGITS significant digits keeps that property). */
#ifndef DEM_UNITS_H
#define DEM_UNITS_H

#include <stddef.h>
#include <stdio.h>

#include "stream.h"
#include "util.h" /* dem_status */

/* Significant digits of a physical value in a table (long double). */
#define UNITS_DIGITS 21
/* 1 millidarcy in m^2 (1 darcy = 9.869233e-13 m^2). */
#define UNITS_MILLIDARCY_M2 9.869233e-16L

typedef struct {
    double stiffness_unit_gpa; /* one model stress / stiffness unit, GPa */
    double length_unit_mm;     /* one model millimetre, physical mm */
    double viscosity_mpa_s;    /* fluid viscosity (flow rates only), mPa s */
    double layer_thickness_mm; /* the layer of the 2-D network, model mm (<= 0: mean diameter) */
} dem_units;

/* 1 GPa, 1 mm, 1 mPa s (water), layer 0 (flow's default: the mean grain diameter). */
void units_defaults(dem_units *u);
/* Read a units file (`key value` lines, '#' comments; keys
 * stiffness_unit_gpa length_unit_mm viscosity_mpa_s layer_thickness_mm).
 * Unknown or repeated keys, bad or non-positive numbers: DEM_EDATA with
 * "path:line: what". */
dem_status units_read(const char *path, dem_units *u, char *err, size_t errlen);
/* One `key value` line of a units file or a material file: 1 if key is a
 * units key (value checked: DEM_EDATA in *st with the message), else 0. */
int units_parse_key(dem_units *u, const char *key, const char *value, const char *where,
                    dem_status *st, char *err, size_t errlen);
/* The header keys units_stiffness_gpa, units_length_mm, units_viscosity_mpa_s,
 * units_layer_thickness_mm (written only with --units: a default stream
 * has none); read back: 1 if present (u filled), 0 absent, -1 bad. */
void units_to_stream(dem_stream *s, const dem_units *u);
int units_from_stream(const dem_stream *s, dem_units *u, char *err, size_t errlen);
/* Remove those keys (a new material at assemble: the old one's units go). */
void units_unset_stream(dem_stream *s);

/* One section as a plain TSV table to f (dem-cat --section): a names
 * line, then the rows (integers as %lld, doubles round-trip exact); with
 * u (NULL: none), a column NAME_MPa, NAME_mD or NAME_mm after the others
 * for each stress, permeability and length column (--physical).  0, or -1
 * when a write failed (errno set). */
int units_write_section_tsv(FILE *f, const dem_section *sec, const dem_units *u);

/* Stress (and stiffness) in model units <-> MPa. */
long double units_stress_to_mpa(const dem_units *u, double x);
double units_stress_from_mpa(const dem_units *u, long double mpa);
/* Modulus in model units <-> GPa. */
long double units_modulus_to_gpa(const dem_units *u, double x);
double units_modulus_from_gpa(const dem_units *u, long double gpa);
/* Permeability in model mm^2 <-> m^2 and millidarcy. */
long double units_perm_to_m2(const dem_units *u, double k);
long double units_perm_to_md(const dem_units *u, double k);
double units_perm_from_md(const dem_units *u, long double md);
/* Length in model mm <-> physical mm. */
long double units_length_to_mm(const dem_units *u, double x);
double units_length_from_mm(const dem_units *u, long double mm);

/* The physical unit of a stream column by its name (dem-cat --physical):
 * stresses (axial_stress, lateral_stress) in MPa, permeabilities (kyy, kxx)
 * in mD, lengths (x, y, r, width, length, gap, radius, ux, uy, u_bottom,
 * u_top, u_left, u_right) in mm; UNITS_NONE for the others (strains, ids,
 * relative k, angles are the same in both). */
enum { UNITS_NONE = 0, UNITS_STRESS, UNITS_PERM, UNITS_LENGTH };
int units_column_kind(const char *name);
const char *units_kind_suffix(int kind); /* "MPa", "mD", "mm" */
long double units_convert(const dem_units *u, int kind, double x);
/* A modulus in GPa (calibrate's e50_GPa): a kind for units_fmt only. */
#define UNITS_MODULUS 4
/* x (model units) as its physical value of this kind in buf: the fewest
 * significant digits (up to UNITS_DIGITS) that convert back to x exactly,
 * so 1 MPa prints as 1, not 1.00000000000000002082, and the round trip
 * stays exact. */
void units_fmt(char *buf, size_t len, const dem_units *u, int kind, double x);

#endif
