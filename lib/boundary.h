/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Laboratory boundaries (assemble --sides, --platen-friction;
 * docs/MODEL-boundaries.md): the grains a flexible lateral membrane
 * touches and the length of membrane each one carries.  The membrane is
 * a uniform pressure p on the boundary grains; grain i of a side takes
 * the horizontal force p t_i, its tributary length t_i the part of the
 * side's height [ylo, yhi] nearer to it than to the side's other grains
 * (in y), so the side's resultant is p (yhi - ylo) exactly: the pressure
 * times the deformed length of the side. */
#ifndef DEM_BOUNDARY_H
#define DEM_BOUNDARY_H

#include <stddef.h>
#include <stdint.h>

/* assemble --sides, in the header value order (loading_sides). */
enum { SIDES_PLATEN = 0, SIDES_MEMBRANE = 1 };
#define SIDES_CHOICES "platen|membrane"
const char *boundary_sides_name(int sides);
int boundary_sides_index(const char *name); /* -1 if unknown */

/* Rays per smallest radius of the membrane search (boundary_membrane). */
#define BOUNDARY_RAYS_PER_RADIUS 4

/* The grains of one side (right: +x, else -x) a membrane touches: the
 * grain that reaches farthest out along each horizontal ray, the rays
 * BOUNDARY_RAYS_PER_RADIUS per smallest radius apart over [ylo, yhi],
 * among the grains with use[i] nonzero (NULL: all).  Their indices go to
 * grain[] sorted by y (then index), their tributary lengths to trib[]
 * (both at least n long); returns how many.  0 when no grain is hit or
 * yhi <= ylo. */
size_t boundary_membrane(const double *x, const double *y, const double *r,
                         const unsigned char *use, size_t n, double ylo, double yhi, int right,
                         int64_t *grain, double *trib);


#endif
