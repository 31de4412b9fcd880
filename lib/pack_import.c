/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The import of a packing from a TSV file of "x y radius" lines (pack.h,
 * pack --from): the number rule of the streams for every field, each grain
 * inside the box, and pairs closer than r_i + r_j + min_gap either shrunk
 * to touch (within --overlap-tol of the smaller radius) or refused with
 * both lines named.  Part of the packing module.  Reasons:
 * docs/MODEL-pack-cement.md. */
#include "pack.h"

#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cells.h"
#include "stream.h" /* dem_parse_double, the number rule; DEM_MAX_ROWS */
#include "util.h"

/* The reader's box tolerance (model.c) applied to imported packings too;
 * their overlaps have their own tolerance (--overlap-tol, pack.h). */
#define BOX_TOL_MM 1e-9

/* Pairs of an imported packing closer than r_i + r_j + gap: the largest
 * shortfall ratio, the first pair (smallest j, then i) beyond the
 * tolerance, and the shrink each grain needs for the pairs within it. */
typedef struct {
    const double *r;
    double gap, tol, max_ratio;
    double *shrink;    /* per grain, mm */
    size_t bad_i, bad_j; /* SIZE_MAX: none */
} import_ctx;

static int import_pair(size_t i, size_t j, double d2, void *vctx)
{
    import_ctx *c = vctx;
    double s = c->r[i] + c->r[j] + c->gap;
    if (d2 >= s * s)
        return 0;
    double shortfall = s - sqrt(d2);
    double rmin = c->r[i] < c->r[j] ? c->r[i] : c->r[j];
    double ratio = shortfall / rmin;
    if (ratio > c->max_ratio)
        c->max_ratio = ratio;
    if (ratio > c->tol) {
        if (c->bad_j == SIZE_MAX || j < c->bad_j || (j == c->bad_j && i < c->bad_i)) {
            c->bad_i = i;
            c->bad_j = j;
        }
        return 0;
    }
    double w = c->r[i] + c->r[j];
    double si = shortfall * c->r[i] / w, sj = shortfall * c->r[j] / w;
    if (si > c->shrink[i])
        c->shrink[i] = si;
    if (sj > c->shrink[j])
        c->shrink[j] = sj;
    return 0;
}

dem_status pack_read_tsv(const char *path, double width, double height, double min_gap,
                         grain_set *g, char *err, size_t errlen)
{
    return pack_read_tsv_tol(path, width, height, min_gap, PACK_OVERLAP_TOL, g, NULL, err,
                             errlen);
}

/* The fields of one line of an imported packing (comment already cut):
 * *nv numbers into v (at most 3), or DEM_EDATA with "path:line: ...". */
static dem_status tsv_fields(char *line, const char *path, long lineno, double v[3], int *nv,
                             char *err, size_t errlen)
{
    char *p = line, *end;
    *nv = 0;
    for (;;) {
        while (*p == ' ' || *p == '\t' || *p == '\r' || *p == '\n')
            p++;
        if (!*p)
            return DEM_OK;
        if (*nv == 3)
            return dem_fail(err, errlen, DEM_EDATA,
                            "%s:%ld: more than 3 fields (expected x y radius in mm)", path,
                            lineno);
        end = p;
        while (*end && *end != ' ' && *end != '\t' && *end != '\r' && *end != '\n')
            end++;
        /* the number rule of the streams (dem_parse_double, docs/FORMAT.md) */
        int why = dem_parse_double(p, (size_t)(end - p), &v[*nv]);
        if (why)
            return dem_fail(err, errlen, DEM_EDATA,
                            "%s:%ld: field %d '%.*s' is not a finite number (%s)", path, lineno,
                            *nv + 1, (int)(end - p > 40 ? 40 : end - p), p, dem_number_why(why));
        (*nv)++;
        p = end;
    }
}

/* An imported grain (x, y, radius in v): a positive radius, inside the
 * box to BOX_TOL_MM.  DEM_OK, or DEM_EDATA with "path:line: ...". */
static dem_status import_grain_check(const double v[3], double width, double height,
                                     const char *path, long lineno, char *err, size_t errlen)
{
    if (!(v[2] > 0))
        return dem_fail(err, errlen, DEM_EDATA, "%s:%ld: radius %.17g <= 0", path, lineno, v[2]);
    if (v[0] - v[2] < -BOX_TOL_MM || v[0] + v[2] > width + BOX_TOL_MM ||
        v[1] - v[2] < -BOX_TOL_MM || v[1] + v[2] > height + BOX_TOL_MM)
        return dem_fail(err, errlen, DEM_EDATA,
                        "%s:%ld: grain outside the box [0,%.17g] x [0,%.17g] (x %.17g, y %.17g, "
                        "r %.17g; set the box with --width/--height)",
                        path, lineno, width, height, v[0], v[1], v[2]);
    return DEM_OK;
}

/* The message of the first pair of imported grains closer than the gap
 * beyond --overlap-tol (ic->bad_i, ic->bad_j). */
static void import_refusal(const import_ctx *ic, const double *x, const double *y,
                           const long *line_of, const char *path, double min_gap,
                           double overlap_tol, char *err, size_t errlen)
{
    const double *r = ic->r;
    size_t i = ic->bad_i, j = ic->bad_j;
    double d = hypot(x[j] - x[i], y[j] - y[i]);
    double ratio = (r[i] + r[j] + min_gap - d) / (r[i] < r[j] ? r[i] : r[j]);
    if (min_gap > 0)
        snprintf(err, errlen,
                 "%s:%ld: grains on lines %ld and %ld are closer than --min-gap %g: gap %.17g"
                 " mm (short by %.3g of the smaller radius, above --overlap-tol %g: a larger"
                 " --overlap-tol accepts it and shrinks the two grains)",
                 path, line_of[j], line_of[i], line_of[j], min_gap, d - r[i] - r[j], ratio,
                 overlap_tol);
    else
        snprintf(err, errlen,
                 "%s:%ld: grains on lines %ld and %ld overlap: centre distance %.17g < r + r ="
                 " %.17g mm (overlap %.3g of the smaller radius, above --overlap-tol %g: a "
                 "larger --overlap-tol accepts it and shrinks the two grains to touch)",
                 path, line_of[j], line_of[i], line_of[j], d, r[i] + r[j], ratio, overlap_tol);
}

dem_status pack_read_tsv_tol(const char *path, double width, double height, double min_gap,
                             double overlap_tol, grain_set *g, pack_import_report *rep,
                             char *err, size_t errlen)
{
    memset(g, 0, sizeof *g);
    if (rep)
        memset(rep, 0, sizeof *rep);
    if (!(width > 0) || !(height > 0)) {
        snprintf(err, errlen, "box %g x %g mm must have positive sides", width, height);
        return DEM_EDATA;
    }
    FILE *f = strcmp(path, "-") == 0 ? stdin : fopen(path, "r");
    if (!f) {
        snprintf(err, errlen, "%s: cannot open: %s", path, strerror(errno));
        return DEM_EDATA;
    }
    size_t n = 0, cap = 1024;
    double *x = xmalloc(cap * sizeof *x), *y = xmalloc(cap * sizeof *y),
           *r = xmalloc(cap * sizeof *r);
    long *line_of = xmalloc(cap * sizeof *line_of);
    char *line = NULL;
    size_t lcap = 0;
    long lineno = 0;
    dem_status rc = DEM_EDATA;
    while (getline(&line, &lcap, f) >= 0) {
        lineno++;
        char *hash = strchr(line, '#');
        if (hash)
            *hash = '\0';
        double v[3];
        int nv;
        if (tsv_fields(line, path, lineno, v, &nv, err, errlen) != DEM_OK)
            goto done;
        if (nv == 0)
            continue;
        if (nv != 3) {
            snprintf(err, errlen, "%s:%ld: %d fields, expected 3 (x y radius in mm)", path,
                     lineno, nv);
            goto done;
        }
        if (import_grain_check(v, width, height, path, lineno, err, errlen) != DEM_OK)
            goto done;
        if (n == cap) {
            cap *= 2;
            x = xrealloc(x, cap * sizeof *x);
            y = xrealloc(y, cap * sizeof *y);
            r = xrealloc(r, cap * sizeof *r);
            line_of = xrealloc(line_of, cap * sizeof *line_of);
        }
        if (n >= (size_t)DEM_MAX_ROWS) {
            snprintf(err, errlen, "%s:%ld: more than %lld grains", path, lineno, DEM_MAX_ROWS);
            goto done;
        }
        x[n] = v[0];
        y[n] = v[1];
        r[n] = v[2];
        line_of[n] = lineno;
        n++;
    }
    if (ferror(f)) {
        snprintf(err, errlen, "%s: read error: %s", path, strerror(errno));
        goto done;
    }
    if (n == 0) {
        snprintf(err, errlen, "%s: no grains (expected lines of x y radius in mm)", path);
        goto done;
    }
    double rmax = 0;
    for (size_t k = 0; k < n; k++)
        if (r[k] > rmax)
            rmax = r[k];
    import_ctx ic = {.r = r, .gap = min_gap, .tol = overlap_tol, .bad_i = SIZE_MAX,
                     .bad_j = SIZE_MAX};
    ic.shrink = xcalloc(n, sizeof *ic.shrink);
    {
        double cutoff = 2 * rmax + min_gap;
        cell_grid c;
        cells_build(&c, n, x, y, cutoff);
        cells_for_each_pair(&c, cutoff, import_pair, &ic);
        cells_free(&c);
    }
    if (ic.bad_j != SIZE_MAX) {
        import_refusal(&ic, x, y, line_of, path, min_gap, overlap_tol, err, errlen);
        free(ic.shrink);
        goto done;
    }
    size_t shrunk = 0;
    for (size_t k = 0; k < n; k++)
        if (ic.shrink[k] > 0) {
            r[k] -= ic.shrink[k];
            shrunk++;
        }
    free(ic.shrink);
    if (rep) {
        rep->max_overlap_ratio = ic.max_ratio;
        rep->shrunk = shrunk;
    }
    grain_set_alloc(g, n);
    memcpy(g->x, x, n * sizeof *x);
    memcpy(g->y, y, n * sizeof *y);
    memcpy(g->r, r, n * sizeof *r);
    g->box_width = width;
    g->box_height = height;
    rc = DEM_OK;
done:
    free(line);
    free(x);
    free(y);
    free(r);
    free(line_of);
    if (f != stdin)
        fclose(f);
    return rc;
}

