/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Typed, checked views of the "grains" and "bonds" sections (model.h).
 * Every rejection names the offending row as "file:line" (dem_where), so a
 * user can find it; the overlap check uses a cell list and stays O(N). */
#include "model.h"

#include <inttypes.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cells.h"
#include "joint.h"
#include "util.h"

/* Grains may touch the box walls within this tolerance (mm). */
#define BOX_TOL_MM 1e-9
/* Overlap tolerance, relative to r_a + r_b (model.h). */
#define OVERLAP_REL_TOL 1e-12

void grain_set_alloc(grain_set *g, size_t n)
{
    size_t m = n ? n : 1;
    g->n = n;
    g->x = xcalloc(m, sizeof *g->x);
    g->y = xcalloc(m, sizeof *g->y);
    g->r = xcalloc(m, sizeof *g->r);
}

void grain_set_free(grain_set *g)
{
    free(g->x);
    free(g->y);
    free(g->r);
    memset(g, 0, sizeof *g);
}

void bond_set_alloc(bond_set *b, size_t n)
{
    size_t m = n ? n : 1;
    b->n = n;
    b->a = xcalloc(m, sizeof *b->a);
    b->b = xcalloc(m, sizeof *b->b);
    b->width = xcalloc(m, sizeof *b->width);
    b->length = xcalloc(m, sizeof *b->length);
    b->gap = xcalloc(m, sizeof *b->gap);
    b->joint = NULL;
    b->offset = NULL;
}

void bond_set_free(bond_set *b)
{
    free(b->a);
    free(b->b);
    free(b->width);
    free(b->length);
    free(b->gap);
    free(b->joint);
    free(b->offset);
    memset(b, 0, sizeof *b);
}


/* ids must be 0..n-1 in row order. */
static int check_id(const dem_section *sec, size_t row, int64_t id, const char *what, char *err,
                    size_t errlen)
{
    if (id == (int64_t)row)
        return 0;
    if (id >= 0 && id < (int64_t)row) {
        char first[512];
        dem_where(sec, (size_t)id, first, sizeof first);
        return dem_row_error(err, errlen, sec, row, "duplicate id %" PRId64 " in %s (first at %s)", id,
                        what, first);
    }
    return dem_row_error(err, errlen, sec, row,
                    "ids out of order in %s: expected %zu, got %" PRId64 " (ids are 0..n-1 in order)",
                    what, row, id);
}

dem_status grains_check_box_extent(const grain_set *g, const char *source,
                                   const char *width_name, const char *height_name, char *err,
                                   size_t errlen)
{
    if (g->n == 0)
        return DEM_OK;
    double lo[2] = {g->x[0] - g->r[0], g->y[0] - g->r[0]};
    double hi[2] = {g->x[0] + g->r[0], g->y[0] + g->r[0]};
    for (size_t k = 1; k < g->n; k++) {
        const double c[2] = {g->x[k], g->y[k]};
        for (int d = 0; d < 2; d++) {
            lo[d] = fmin(lo[d], c[d] - g->r[k]);
            hi[d] = fmax(hi[d], c[d] + g->r[k]);
        }
    }
    const double side[2] = {g->box_width, g->box_height};
    const char *name[2] = {width_name, height_name}, *axis[2] = {"x", "y"};
    for (int d = 0; d < 2; d++) {
        double extent = hi[d] - lo[d];
        if (side[d] > MODEL_BOX_EXTENT_MAX * extent) {
            snprintf(err, errlen, "%s: %s %.9g is inconsistent with the grains: more than %g x "
                     "their extent in %s (%g to %g mm: %g mm; docs/FORMAT.md)",
                     source, name[d], side[d], MODEL_BOX_EXTENT_MAX, axis[d], lo[d], hi[d],
                     extent);
            return DEM_EDATA;
        }
    }
    return DEM_OK;
}

dem_status grains_from_stream(const dem_stream *s, grain_set *g, int check_overlap, char *err,
                              size_t errlen)
{
    memset(g, 0, sizeof *g);
    double bw, bh;
    if (dem_get_double(s, "box_width", &bw, err, errlen) != 0 ||
        dem_get_double(s, "box_height", &bh, err, errlen) != 0)
        return DEM_EDATA;
    if (!(bw > 0) || !(bh > 0)) {
        snprintf(err, errlen, "%s: box_width %g and box_height %g must be > 0 (mm)",
                 s->source ? s->source : "stream",
                 bw, bh);
        return DEM_EDATA;
    }
    dem_section *sec = dem_require(s, "grains", err, errlen);
    if (!sec)
        return DEM_EDATA;
    int cid = dem_need_col(sec, "id", 'i', err, errlen);
    int cx = cid < 0 ? -1 : dem_need_col(sec, "x", 'f', err, errlen);
    int cy = cx < 0 ? -1 : dem_need_col(sec, "y", 'f', err, errlen);
    int cr = cy < 0 ? -1 : dem_need_col(sec, "r", 'f', err, errlen);
    if (cr < 0)
        return DEM_EDATA;
    grain_set_alloc(g, sec->nrow);
    g->box_width = bw;
    g->box_height = bh;
    for (size_t k = 0; k < sec->nrow; k++) {
        int64_t id = DEM_I(sec, k, cid);
        double x = DEM_F(sec, k, cx), y = DEM_F(sec, k, cy), r = DEM_F(sec, k, cr);
        if (check_id(sec, k, id, "grains", err, errlen) != 0)
            goto fail;
        if (!(r > 0)) {
            dem_row_error(err, errlen, sec, k, "grain %zu: radius %.17g <= 0", k, r);
            goto fail;
        }
        if (!isfinite(x) || !isfinite(y) || !isfinite(r)) {
            dem_row_error(err, errlen, sec, k, "grain %zu: non-finite centre or radius", k);
            goto fail;
        }
        if (x - r < -BOX_TOL_MM || x + r > bw + BOX_TOL_MM || y - r < -BOX_TOL_MM ||
            y + r > bh + BOX_TOL_MM) {
            dem_row_error(err, errlen, sec, k,
                     "grain %zu outside the box [0,%.17g] x [0,%.17g] (x %.17g, y %.17g, r %.17g)",
                     k, bw, bh, x, y, r);
            goto fail;
        }
        g->x[k] = x;
        g->y[k] = y;
        g->r[k] = r;
    }
    if (grains_check_box_extent(g, s->source ? s->source : "stream", "header key 'box_width'",
                                "header key 'box_height'", err, errlen) != DEM_OK)
        goto fail;
    if (check_overlap) {
        size_t i, j;
        if (cells_first_overlap(g->n, g->x, g->y, g->r, 0.0, OVERLAP_REL_TOL, &i, &j)) {
            double d = hypot(g->x[j] - g->x[i], g->y[j] - g->y[i]);
            char first[512];
            dem_where(sec, i, first, sizeof first);
            dem_row_error(err, errlen, sec, j,
                     "grains %zu and %zu overlap: centre distance %.17g < r_%zu + r_%zu = %.17g mm"
                     " (grain %zu at %s)",
                     i, j, d, i, j, g->r[i] + g->r[j], i, first);
            goto fail;
        }
    }
    return DEM_OK;
fail:
    grain_set_free(g);
    return DEM_EDATA;
}

void grains_to_stream(dem_stream *s, const grain_set *g)
{
    dem_set_double(s, "box_width", g->box_width);
    dem_set_double(s, "box_height", g->box_height);
    dem_section *sec = dem_new_section(s, "grains", "id:i x:f y:f r:f", g->n);
    for (size_t k = 0; k < g->n; k++) {
        DEM_I(sec, k, 0) = (int64_t)k;
        DEM_F(sec, k, 1) = g->x[k];
        DEM_F(sec, k, 2) = g->y[k];
        DEM_F(sec, k, 3) = g->r[k];
    }
}

typedef struct {
    int64_t a, b;
    size_t row;
} bond_key;

static int bond_key_cmp(const void *pa, const void *pb)
{
    const bond_key *p = pa, *q = pb;
    if (p->a != q->a)
        return p->a < q->a ? -1 : 1;
    if (p->b != q->b)
        return p->b < q->b ? -1 : 1;
    return p->row < q->row ? -1 : p->row > q->row;
}

/* Range of W and L (issue 18, item 9): what cement can make.  The layer
 * radius is R = r (1 + 2 ratio), and a lens or wall chord is at most 2R of
 * the smaller layer; L = max(gap, l_min) with a gap below the layers' reach
 * 2 ratio (r_a + r_b).  Without the cement_ratio / l_min keys (a stream
 * made by hand): cement's own limits, ratio 100, l_min 1e-12 mm. */
typedef struct {
    double ratio, l_min;
    double platen_scale; /* header platen_bond_scale: glued end caps (1: as cemented) */
} bond_limits;

/* Step: the limits from the header. */
static dem_status read_bond_limits(const dem_stream *s, bond_limits *lim, char *err,
                                   size_t errlen)
{
    lim->ratio = 100;
    lim->l_min = 1e-12;
    if (dem_get(s, "cement_ratio") &&
        dem_get_double(s, "cement_ratio", &lim->ratio, err, errlen) != DEM_OK)
        return DEM_EDATA;
    if (dem_get(s, "l_min") && dem_get_double(s, "l_min", &lim->l_min, err, errlen) != DEM_OK)
        return DEM_EDATA;
    if (!(lim->ratio > 0) || !(lim->l_min > 0)) {
        snprintf(err, errlen, "%s: header cement_ratio %g / l_min %g must be > 0",
                 s->source ? s->source : "stream", lim->ratio, lim->l_min);
        return DEM_EDATA;
    }
    lim->platen_scale = 1;
    if (dem_get(s, MODEL_PLATEN_BOND_SCALE) &&
        dem_get_double(s, MODEL_PLATEN_BOND_SCALE, &lim->platen_scale, err, errlen) != DEM_OK)
        return DEM_EDATA;
    if (!(lim->platen_scale >= 1 && lim->platen_scale <= MODEL_PLATEN_BOND_SCALE_MAX)) {
        snprintf(err, errlen, "%s: header %s %g is not in [1, %g]",
                 s->source ? s->source : "stream", MODEL_PLATEN_BOND_SCALE, lim->platen_scale,
                 MODEL_PLATEN_BOND_SCALE_MAX);
        return DEM_EDATA;
    }
    return DEM_OK;
}

/* Step: one row k of the bonds section: its id, its ends (a grain a, and
 * a grain b > a or a wall code), a finite width and length within what
 * the cement layers of its grains can make. */
static dem_status check_bond_row(const dem_section *sec, size_t k, const int *col,
                                 const grain_set *g, const bond_limits *lim, char *err,
                                 size_t errlen)
{
    const double rtol = 1e-9; /* rounding of W, L and the radii in text */
    const int64_t n = (int64_t)g->n;
    double ratio = lim->ratio, l_min = lim->l_min;
    int64_t id = DEM_I(sec, k, col[0]), a = DEM_I(sec, k, col[1]), bb = DEM_I(sec, k, col[2]);
    double w = DEM_F(sec, k, col[3]), len = DEM_F(sec, k, col[4]), gap = DEM_F(sec, k, col[5]);
    if (check_id(sec, k, id, "bonds", err, errlen) != 0)
        return DEM_EDATA;
    if (a < 0 || a >= n)
        return dem_row_error(err, errlen, sec, k,
                             "bond %zu names missing grain a = %" PRId64
                             " (grains are 0..%" PRId64 ")", k, a, n - 1);
    if (bb == a)
        return dem_row_error(err, errlen, sec, k,
                             "bond to itself: bond %zu joins grain %" PRId64 " to itself", k, a);
    if (bb >= n)
        return dem_row_error(err, errlen, sec, k,
                             "bond %zu names missing grain b = %" PRId64
                             " (grains are 0..%" PRId64 ")", k, bb, n - 1);
    if (bb < WALL_RIGHT)
        return dem_row_error(err, errlen, sec, k,
                             "bond %zu: b = %" PRId64
                             " is neither a grain nor a wall code (-1..-4)", k, bb);
    if (bb >= 0 && bb < a)
        return dem_row_error(err, errlen, sec, k,
                             "bond %zu: b = %" PRId64 " < a = %" PRId64
                             " (grain pairs have b > a)", k, bb, a);
    if (!(w > 0))
        return dem_row_error(err, errlen, sec, k, "bond %zu: width %.17g <= 0", k, w);
    if (!(len > 0))
        return dem_row_error(err, errlen, sec, k, "bond %zu: length %.17g <= 0", k, len);
    if (!isfinite(w) || !isfinite(len) || !isfinite(gap))
        return dem_row_error(err, errlen, sec, k, "bond %zu: non-finite width, length or gap",
                             k);
    double rmin = bb >= 0 && g->r[bb] < g->r[a] ? g->r[bb] : g->r[a];
    double rsum = g->r[a] + (bb >= 0 ? g->r[bb] : 0);
    double wmax = 2 * rmin * (1 + 2 * ratio), lmax = 2 * ratio * rsum;
    if (bb < 0) /* a platen bond of glued end caps (platen_bond_scale) */
        wmax *= lim->platen_scale;
    if (lmax < l_min)
        lmax = l_min;
    if (w > wmax * (1 + rtol))
        return dem_row_error(err, errlen, sec, k,
                             "bond %zu: width %g is wider than the cement layers allow (2 R = "
                             "%g mm for radius %g, cement_ratio %g)", k, w, wmax, rmin, ratio);
    if (len < l_min * (1 - rtol))
        return dem_row_error(err, errlen, sec, k, "bond %zu: length %g is below l_min %g mm", k,
                             len, l_min);
    if (len > lmax * (1 + rtol))
        return dem_row_error(err, errlen, sec, k,
                             "bond %zu: length %g is longer than the cement layers reach (%g mm "
                             "for cement_ratio %g)", k, len, lmax, ratio);
    return DEM_OK;
}

/* Step: no two bonds join the same pair: sort (a, b, row) and report the
 * earliest second row. */
static dem_status check_bond_pairs(const dem_section *sec, const bond_set *b, char *err,
                                   size_t errlen)
{
    if (b->n < 2)
        return DEM_OK;
    bond_key *key = xmalloc_array(b->n, sizeof *key);
    for (size_t k = 0; k < b->n; k++)
        key[k] = (bond_key){b->a[k], b->b[k], k};
    qsort(key, b->n, sizeof *key, bond_key_cmp);
    size_t dup = SIZE_MAX, first = 0;
    for (size_t k = 1; k < b->n; k++)
        if (key[k].a == key[k - 1].a && key[k].b == key[k - 1].b && key[k].row < dup &&
            !(b->joint && b->joint[key[k].row] == b->joint[key[k - 1].row])) {
            dup = key[k].row;
            first = key[k - 1].row;
        }
    free(key);
    if (dup == SIZE_MAX)
        return DEM_OK;
    char where[512];
    dem_where(sec, first, where, sizeof where);
    return dem_row_error(err, errlen, sec, dup,
                         "duplicate bond %zu between %" PRId64 " and %" PRId64
                         " (same pair as bond %zu at %s)",
                         dup, b->a[dup], b->b[dup], first, where);
}

/* Step: the flat-joint model's columns joint and offset, both or neither;
 * joints 0, 1, ... in row order, the rows of one joint consecutive and
 * joining the same ends, every offset finite. */
static dem_status read_joint_columns(const dem_section *sec, bond_set *b, char *err,
                                     size_t errlen)
{
    int cj = dem_col(sec, "joint"), co = dem_col(sec, "offset");
    if (cj < 0 && co < 0)
        return DEM_OK;
    if ((cj = dem_need_col(sec, "joint", 'i', err, errlen)) < 0 ||
        (co = dem_need_col(sec, "offset", 'f', err, errlen)) < 0)
        return DEM_EDATA;
    size_t m = b->n ? b->n : 1;
    b->joint = xcalloc(m, sizeof *b->joint);
    b->offset = xcalloc(m, sizeof *b->offset);
    int64_t next = 0;
    size_t first = 0;
    for (size_t k = 0; k < b->n; k++) {
        int64_t j = DEM_I(sec, k, cj);
        double o = DEM_F(sec, k, co);
        if (k > 0 && j == b->joint[k - 1]) {
            if (b->a[k] != b->a[first] || b->b[k] != b->b[first])
                return dem_row_error(err, errlen, sec, k,
                                     "bond %zu: an element of joint %" PRId64
                                     " joins other ends than its first element", k, j);
        } else if (j != next) {
            return dem_row_error(err, errlen, sec, k,
                                 "bond %zu: joint %" PRId64 " out of order (expected %" PRId64
                                 ": the elements of a joint are consecutive, joints 0..n-1)",
                                 k, j, next);
        } else {
            next++, first = k;
        }
        if (!isfinite(o))
            return dem_row_error(err, errlen, sec, k, "bond %zu: non-finite offset", k);
        b->joint[k] = j;
        b->offset[k] = o;
    }
    return DEM_OK;
}

dem_status bonds_from_stream(const dem_stream *s, const grain_set *g, bond_set *b, char *err,
                             size_t errlen)
{
    memset(b, 0, sizeof *b);
    dem_section *sec = dem_require(s, "bonds", err, errlen);
    if (!sec)
        return DEM_EDATA;
    int col[6];
    static const char *const name[6] = {"id", "a", "b", "width", "length", "gap"};
    static const char type[6] = {'i', 'i', 'i', 'f', 'f', 'f'};
    for (int c = 0; c < 6; c++)
        if ((col[c] = dem_need_col(sec, name[c], type[c], err, errlen)) < 0)
            return DEM_EDATA;
    bond_limits lim;
    if (read_bond_limits(s, &lim, err, errlen) != DEM_OK)
        return DEM_EDATA;
    bond_set_alloc(b, sec->nrow);
    for (size_t k = 0; k < sec->nrow; k++) {
        if (check_bond_row(sec, k, col, g, &lim, err, errlen) != DEM_OK) {
            bond_set_free(b);
            return DEM_EDATA;
        }
        b->a[k] = DEM_I(sec, k, col[1]);
        b->b[k] = DEM_I(sec, k, col[2]);
        b->width[k] = DEM_F(sec, k, col[3]);
        b->length[k] = DEM_F(sec, k, col[4]);
        b->gap[k] = DEM_F(sec, k, col[5]);
    }
    if (read_joint_columns(sec, b, err, errlen) != DEM_OK ||
        check_bond_pairs(sec, b, err, errlen) != DEM_OK) {
        bond_set_free(b);
        return DEM_EDATA;
    }
    return DEM_OK;
}

void bonds_to_stream(dem_stream *s, const bond_set *b)
{
    dem_section *sec = dem_new_section(s, "bonds",
                                       b->joint ? "id:i a:i b:i width:f length:f gap:f joint:i "
                                                  "offset:f"
                                                : "id:i a:i b:i width:f length:f gap:f",
                                       b->n);
    for (size_t k = 0; k < b->n; k++) {
        DEM_I(sec, k, 0) = (int64_t)k;
        DEM_I(sec, k, 1) = b->a[k];
        DEM_I(sec, k, 2) = b->b[k];
        DEM_F(sec, k, 3) = b->width[k];
        DEM_F(sec, k, 4) = b->length[k];
        DEM_F(sec, k, 5) = b->gap[k];
        if (b->joint) {
            DEM_I(sec, k, 6) = b->joint[k];
            DEM_F(sec, k, 7) = b->offset[k];
        }
    }
}

/* one row of out from row k of b (a, b, length, gap), width w */
static void copy_row(const bond_set *b, size_t k, bond_set *out, size_t r, double w)
{
    out->a[r] = b->a[k];
    out->b[r] = b->b[k];
    out->width[r] = w;
    out->length[r] = b->length[k];
    out->gap[r] = b->gap[k];
}

void bonds_split_joints(const bond_set *b, int n, bond_set *out)
{
    size_t rows = 0;
    for (size_t k = 0; k < b->n; k++)
        rows += b->b[k] >= 0 ? (size_t)n : 1;
    bond_set_alloc(out, rows);
    out->joint = xcalloc(rows ? rows : 1, sizeof *out->joint);
    out->offset = xcalloc(rows ? rows : 1, sizeof *out->offset);
    size_t r = 0;
    for (size_t k = 0; k < b->n; k++) {
        int ne = b->b[k] >= 0 ? n : 1;
        for (int i = 0; i < ne; i++, r++) {
            copy_row(b, k, out, r, b->width[k] / ne);
            out->joint[r] = (int64_t)k;
            out->offset[r] = ne > 1 ? joint_element_offset(b->width[k], ne, i) : 0;
        }
    }
}

size_t bonds_joint_count(const bond_set *b)
{
    if (!b->joint)
        return b->n;
    return b->n ? (size_t)b->joint[b->n - 1] + 1 : 0;
}

void bonds_join_elements(const bond_set *b, bond_set *out)
{
    bond_set_alloc(out, bonds_joint_count(b));
    for (size_t k = 0, e; k < b->n; k = e) {
        for (e = k + 1; b->joint && e < b->n && b->joint[e] == b->joint[k]; e++)
            ;
        /* n equal elements of width W / n: n times one of them, which is
         * W exactly for n a power of 2 (a sum of them is not) */
        copy_row(b, k, out, b->joint ? (size_t)b->joint[k] : k, (double)(e - k) * b->width[k]);
    }
}
