/* SPDX-License-Identifier: GPL-2.0-or-later */
/* A cell list (uniform spatial hash) over points in the plane, so that all
 * pairs closer than a cutoff are found in O(N) instead of O(N^2).  Points
 * are binned into square cells at least as wide as the cutoff (counting
 * sort, stable in point index); a pair can then only be in the same or in
 * adjacent cells.  Enumeration order depends only on the input, never on
 * addresses or timing, so results built on it are deterministic. */
#ifndef DEM_CELLS_H
#define DEM_CELLS_H

#include <stddef.h>

typedef struct {
    double x0, y0;  /* lower-left corner of the grid */
    double h;       /* cell width (>= the cutoff it was built for) */
    size_t nx, ny;  /* cells per row, rows */
    size_t n;       /* points */
    size_t *start;  /* nx*ny + 1: items of cell c are item[start[c] .. start[c+1]) */
    size_t *item;   /* n point indices, sorted by cell, then by index */
    const double *x, *y; /* the points (not owned) */
} cell_grid;

/* Bin n points (x[i], y[i]) into cells of width >= cutoff (> 0).  The
 * cell width is enlarged when the bounding box would need more than about
 * 4n + 64 cells, so memory stays O(n) for sparse point sets.  The arrays
 * x and y must stay alive while the grid is used. */
void cells_build(cell_grid *c, size_t n, const double *x, const double *y, double cutoff);
void cells_free(cell_grid *c);

/* Cell coordinates of a point (clamped to the grid). */
void cells_locate(const cell_grid *c, double x, double y, size_t *ix, size_t *iy);

/* Call fn(i, j, d2, ctx) once for every unordered pair of points with
 * squared distance d2 <= cutoff^2 (cutoff <= the width the grid was built
 * for), with i < j.  Stops early and returns fn's value when fn returns
 * non-zero; returns 0 otherwise. */
typedef int (*cells_pair_fn)(size_t i, size_t j, double d2, void *ctx);
int cells_for_each_pair(const cell_grid *c, double cutoff, cells_pair_fn fn, void *ctx);

/* Call fn(j, d2, ctx) for every point j within cutoff of (px, py). */
typedef int (*cells_near_fn)(size_t j, double d2, void *ctx);
int cells_for_each_near(const cell_grid *c, double px, double py, double cutoff,
                        cells_near_fn fn, void *ctx);

/* First overlapping pair of discs (centres x, y, radii r, gap g added to
 * the contact distance): the pair (i, j), i < j, with the smallest j and
 * then the smallest i such that d < (r_i + r_j + gap) * (1 - rel_tol).
 * Returns 1 and sets *pi, *pj, or 0 when no pair overlaps. */
int cells_first_overlap(size_t n, const double *x, const double *y, const double *r,
                        double gap, double rel_tol, size_t *pi, size_t *pj);

#endif
