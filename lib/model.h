/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Typed views of the specimen sections of a stream (grains, bonds) with
 * the physical checks every reader applies: radius > 0, grains inside the
 * box, no overlaps (where forbidden), ids 0..n-1 in order, bonds naming
 * existing grains or walls, no bond to itself, W > 0, L > 0.
 * Units: millimetres for lengths (docs/FORMAT.md). */
#ifndef DEM_MODEL_H
#define DEM_MODEL_H

#include <stddef.h>
#include <stdint.h>

#include "bond.h" /* the wall codes of bonds.b (WALL_*) */
#include "stream.h"
#include "util.h" /* dem_status */

typedef struct {
    size_t n;
    double *x, *y, *r; /* centre and radius, mm */
    double box_width, box_height; /* mm; the box is [0,W] x [0,H] */
} grain_set;

typedef struct {
    size_t n;
    int64_t *a, *b;     /* grain ids; b < 0 is a wall code */
    double *width;      /* W: chord of the cement-layer overlap lens, mm */
    double *length;     /* L: max(gap, l_min), the length used in Kn = E W / L, mm */
    double *gap;        /* surface gap between the grains (or grain and wall), mm */
    /* The flat-joint model's elements (lib/laws/joint.h; NULL otherwise,
     * and the bonds section has no such columns): each row is one element
     * of the cement bond joint[k] (rows of a joint consecutive, joints
     * 0..n-1 in order), centred at offset[k] mm along the bond's tangent
     * t = (-ny, nx) from its contact point. */
    int64_t *joint;
    double *offset;
} bond_set;

void grain_set_alloc(grain_set *g, size_t n);
void grain_set_free(grain_set *g);
void bond_set_alloc(bond_set *b, size_t n);
void bond_set_free(bond_set *b);

/* Read "grains" and the box size from the header.  check_overlap: reject
 * overlapping grains (tolerance 1e-12 relative to the radii).  Returns
 * DEM_OK, or DEM_EDATA with "file:line: what" in err. */
dem_status grains_from_stream(const dem_stream *s, grain_set *g, int check_overlap, char *err,
                              size_t errlen);
/* A box may be at most this many times the grains' extent (from the lowest
 * x - r to the highest x + r, and likewise in y) on each side: a packing
 * fills its box (pack: about 1), the hand-made streams of the tests have up
 * to 7.1; beyond 10 over 90 % of a side is empty, the platens sit far from
 * every grain and the box only scales the loads and the stresses
 * (1 / box_width) into nonsense.  docs/FORMAT.md, Box and grains. */
#define MODEL_BOX_EXTENT_MAX 10.0
/* The box of g against its grains (MODEL_BOX_EXTENT_MAX), for every reader
 * of the grains section (grains_from_stream); width_name and height_name
 * name the keys that set the box in the message ("source: header key
 * 'box_width' ..." with "header key 'box_width'").
 * No grains: nothing to compare, DEM_OK.  Else DEM_EDATA and err. */
dem_status grains_check_box_extent(const grain_set *g, const char *source,
                                   const char *width_name, const char *height_name, char *err,
                                   size_t errlen);
/* Write box_width/box_height header keys and the "grains" section. */
void grains_to_stream(dem_stream *s, const grain_set *g);

/* The header key of a stream whose platen bonds are this many times wider
 * than cement makes them (glued end caps: calibrate's direct tension,
 * assemble_request.platen_bond_scale); the width check of a platen bond
 * allows that much more.  Absent: 1. */
#define MODEL_PLATEN_BOND_SCALE "platen_bond_scale"
#define MODEL_PLATEN_BOND_SCALE_MAX 1024.0
/* Read "bonds", checked against g (the same status and messages). */
dem_status bonds_from_stream(const dem_stream *s, const grain_set *g, bond_set *b, char *err,
                             size_t errlen);
void bonds_to_stream(dem_stream *s, const bond_set *b);

/* The flat-joint model (lib/laws/joint.h): split every grain-grain bond of
 * b into n elements of width W / n at joint_element_offset (a platen bond
 * stays one element at offset 0: the platens carry no moment) into out,
 * with joint and offset.  b must have no elements (b->joint NULL). */
void bonds_split_joints(const bond_set *b, int n, bond_set *out);
/* The cement bonds of an element set (b->joint set): one row per joint,
 * its width n times its first element's (W exactly for n a power of 2),
 * no joint columns.  b without elements: a copy. */
void bonds_join_elements(const bond_set *b, bond_set *out);
/* The number of joints of b (b->n without elements). */
size_t bonds_joint_count(const bond_set *b);

#endif
