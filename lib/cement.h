/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Cementation (paper section 4.3.1, Fig. 5; section 4.3.3): a cement and
 * overgrowth layer of thickness ratio x diameter around every grain, a bond
 * wherever two layers overlap (width W = width of the overlap lens, length
 * L = surface gap, floored at l_min so Kn = E W / L stays finite), bonds to
 * the box walls where a layer reaches a wall, and removal of crossing bonds
 * so the bond graph is planar.  Formulas and rules:
 * docs/MODEL-pack-cement.md. */
#ifndef DEM_CEMENT_H
#define DEM_CEMENT_H

#include <stddef.h>
#include <stdio.h>

#include "model.h"

typedef struct {
    double ratio; /* layer thickness / grain diameter */
    double l_min; /* floor of L, mm; <= 0: 0.01 x mean grain diameter */
} cement_params;

/* cement's defaults, stated once in lib/cement.c (tools/cement.c and
 * calibrate take them): the ratio of the paper's medium cementation
 * (docs/MODEL-pack-cement.md), and l_min 0 (0.01 x the mean grain
 * diameter). */
void cement_params_defaults(cement_params *p);

typedef struct {
    size_t bonds;             /* all bonds written */
    size_t grain_bonds;       /* grain-grain */
    size_t wall_bonds;        /* grain-wall */
    size_t rattlers;          /* grains without any bond */
    size_t crossings_removed; /* bonds dropped to make the graph planar */
    double coordination;      /* 2 grain_bonds / grains */
    double stiffness_contrast; /* max(W/L) / min(W/L) over all bonds (0: no bonds) */
    double l_min;             /* the floor used, mm */
    size_t floored;           /* bonds with gap < l_min (L = l_min) */
} cement_report;

/* Width of the overlap of two layer circles of radii Ra, Rb whose centres
 * are d apart, measured across the line of centres: the common chord
 * 2 sqrt((Ra+Rb-d)(d-Ra+Rb)(d+Ra-Rb)(Ra+Rb+d)) / (2d) while the chord is the
 * widest part of the lens (d^2 >= |Ra^2 - Rb^2|), else the diameter of the
 * smaller layer (its widest chord lies inside the larger layer, including
 * the case of one layer containing the other).  0 when d >= Ra + Rb. */
double cement_lens_width(double Ra, double Rb, double d);

/* Chord cut from a layer circle of radius R by a wall at distance h from
 * its centre: 2 sqrt(R^2 - h^2) (0 when h >= R). */
double cement_wall_width(double R, double h);

/* Do the closed segments p1-p2 and q1-q2 intersect (touching counts)? */
int segments_cross(double p1x, double p1y, double p2x, double p2y, double q1x, double q1y,
                   double q2x, double q2y);

/* Segment drawn for bond k: centre to centre, or centre to the foot of the
 * perpendicular on the wall. */
void cement_bond_segment(const grain_set *g, const bond_set *b, size_t k, double seg[4]);

/* Do bonds i and j cross?  Bonds meeting at a common grain only when they
 * run along each other (collinear and overlapping). */
int cement_bonds_cross(const grain_set *g, const bond_set *b, size_t i, size_t j);

/* Build the bonds of grains g.  DEM_OK, or DEM_EDATA with a message. */
dem_status cement_build(const grain_set *g, const cement_params *p, bond_set *out,
                        cement_report *rep, char *err, size_t errlen);

/* Recompute the report figures (coordination, rattlers, contrast) of a
 * bond set. */
void cement_summary(const grain_set *g, const bond_set *b, cement_report *rep);

/* The --stats lines of cement (key<TAB>value) to f: the report's figures,
 * without dropped_sections and seconds (the tool's). */
void cement_print_stats(FILE *f, const cement_report *rep);

#endif
