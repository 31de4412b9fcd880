/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Cell list over points in the plane (see cells.h): counting sort of the
 * points into square cells, then pair and neighbour queries over the 3 x 3
 * block of cells around each point. */
#include "cells.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "util.h"

void cells_build(cell_grid *c, size_t n, const double *x, const double *y, double cutoff)
{
    memset(c, 0, sizeof *c);
    c->n = n;
    c->x = x;
    c->y = y;
    double xmin = 0, xmax = 0, ymin = 0, ymax = 0;
    for (size_t i = 0; i < n; i++) {
        if (i == 0 || x[i] < xmin)
            xmin = x[i];
        if (i == 0 || x[i] > xmax)
            xmax = x[i];
        if (i == 0 || y[i] < ymin)
            ymin = y[i];
        if (i == 0 || y[i] > ymax)
            ymax = y[i];
    }
    double h = cutoff > 0 ? cutoff : 1.0;
    double wx = xmax - xmin, wy = ymax - ymin;
    /* Keep the grid O(n): enlarge the cells while there would be more than
     * 4n + 64 of them (a sparse set of points in a big box). */
    double maxcells = 4.0 * (double)n + 64.0;
    while ((floor(wx / h) + 1.0) * (floor(wy / h) + 1.0) > maxcells)
        h *= 1.5;
    c->h = h;
    c->x0 = xmin;
    c->y0 = ymin;
    c->nx = (size_t)floor(wx / h) + 1;
    c->ny = (size_t)floor(wy / h) + 1;
    size_t nc = c->nx * c->ny;
    c->start = xcalloc(nc + 1, sizeof *c->start);
    c->item = xmalloc_array(n, sizeof *c->item);
    size_t *cell_of = xmalloc_array(n, sizeof *cell_of);
    for (size_t i = 0; i < n; i++) {
        size_t ix, iy;
        cells_locate(c, x[i], y[i], &ix, &iy);
        cell_of[i] = iy * c->nx + ix;
        c->start[cell_of[i] + 1]++;
    }
    for (size_t k = 0; k < nc; k++)
        c->start[k + 1] += c->start[k];
    size_t *fill = xmalloc_array(nc, sizeof *fill);
    memcpy(fill, c->start, nc * sizeof *fill);
    for (size_t i = 0; i < n; i++) /* stable: items in a cell keep index order */
        c->item[fill[cell_of[i]]++] = i;
    free(fill);
    free(cell_of);
}

void cells_free(cell_grid *c)
{
    free(c->start);
    free(c->item);
    memset(c, 0, sizeof *c);
}

void cells_locate(const cell_grid *c, double x, double y, size_t *ix, size_t *iy)
{
    double fx = floor((x - c->x0) / c->h), fy = floor((y - c->y0) / c->h);
    if (!(fx >= 0)) /* also catches NaN */
        fx = 0;
    if (!(fy >= 0))
        fy = 0;
    *ix = fx >= (double)c->nx ? c->nx - 1 : (size_t)fx;
    *iy = fy >= (double)c->ny ? c->ny - 1 : (size_t)fy;
}

int cells_for_each_pair(const cell_grid *c, double cutoff, cells_pair_fn fn, void *ctx)
{
    const double cut2 = cutoff * cutoff;
    /* Half stencil: each unordered pair of cells is visited once. */
    static const int off[4][2] = {{1, 0}, {-1, 1}, {0, 1}, {1, 1}};
    for (size_t iy = 0; iy < c->ny; iy++) {
        for (size_t ix = 0; ix < c->nx; ix++) {
            size_t cc = iy * c->nx + ix;
            size_t s0 = c->start[cc], s1 = c->start[cc + 1];
            for (size_t p = s0; p < s1; p++) {
                size_t i = c->item[p];
                double xi = c->x[i], yi = c->y[i];
                for (size_t q = p + 1; q < s1; q++) {
                    size_t j = c->item[q];
                    double dx = c->x[j] - xi, dy = c->y[j] - yi, d2 = dx * dx + dy * dy;
                    if (d2 <= cut2) {
                        int rc = fn(i < j ? i : j, i < j ? j : i, d2, ctx);
                        if (rc)
                            return rc;
                    }
                }
                for (int k = 0; k < 4; k++) {
                    long jx = (long)ix + off[k][0], jy = (long)iy + off[k][1];
                    if (jx < 0 || jy < 0 || jx >= (long)c->nx || jy >= (long)c->ny)
                        continue;
                    size_t nc = (size_t)jy * c->nx + (size_t)jx;
                    for (size_t q = c->start[nc]; q < c->start[nc + 1]; q++) {
                        size_t j = c->item[q];
                        double dx = c->x[j] - xi, dy = c->y[j] - yi, d2 = dx * dx + dy * dy;
                        if (d2 <= cut2) {
                            int rc = fn(i < j ? i : j, i < j ? j : i, d2, ctx);
                            if (rc)
                                return rc;
                        }
                    }
                }
            }
        }
    }
    return 0;
}

int cells_for_each_near(const cell_grid *c, double px, double py, double cutoff,
                        cells_near_fn fn, void *ctx)
{
    if (c->n == 0)
        return 0;
    const double cut2 = cutoff * cutoff;
    size_t ix, iy;
    cells_locate(c, px, py, &ix, &iy);
    size_t x0 = ix > 0 ? ix - 1 : 0, x1 = ix + 1 < c->nx ? ix + 1 : ix;
    size_t y0 = iy > 0 ? iy - 1 : 0, y1 = iy + 1 < c->ny ? iy + 1 : iy;
    for (size_t jy = y0; jy <= y1; jy++)
        for (size_t jx = x0; jx <= x1; jx++) {
            size_t nc = jy * c->nx + jx;
            for (size_t q = c->start[nc]; q < c->start[nc + 1]; q++) {
                size_t j = c->item[q];
                double dx = c->x[j] - px, dy = c->y[j] - py, d2 = dx * dx + dy * dy;
                if (d2 <= cut2) {
                    int rc = fn(j, d2, ctx);
                    if (rc)
                        return rc;
                }
            }
        }
    return 0;
}

typedef struct {
    const double *r;
    double gap, keep; /* keep = 1 - rel_tol */
    size_t j, best;   /* query point, best i < j so far (SIZE_MAX: none) */
    double xj, yj;
} overlap_ctx;

static int overlap_near(size_t i, double d2, void *vctx)
{
    overlap_ctx *o = vctx;
    if (i >= o->j || i >= o->best)
        return 0;
    double s = (o->r[i] + o->r[o->j] + o->gap) * o->keep;
    if (s > 0 && d2 < s * s)
        o->best = i;
    return 0;
}

int cells_first_overlap(size_t n, const double *x, const double *y, const double *r,
                        double gap, double rel_tol, size_t *pi, size_t *pj)
{
    if (n < 2)
        return 0;
    double rmax = 0;
    for (size_t i = 0; i < n; i++)
        if (r[i] > rmax)
            rmax = r[i];
    double cutoff = 2 * rmax + (gap > 0 ? gap : 0);
    cell_grid c;
    cells_build(&c, n, x, y, cutoff);
    overlap_ctx o = {.r = r, .gap = gap, .keep = 1 - rel_tol};
    int found = 0;
    for (size_t j = 1; j < n && !found; j++) {
        o.j = j;
        o.best = SIZE_MAX;
        cells_for_each_near(&c, x[j], y[j], cutoff, overlap_near, &o);
        if (o.best != SIZE_MAX) {
            *pi = o.best;
            *pj = j;
            found = 1;
        }
    }
    cells_free(&c);
    return found;
}
