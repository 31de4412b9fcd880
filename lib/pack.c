/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Random disc packings (pack.h): the parameters and their checks, the
 * memory estimate, radii drawn to the target areal density, then one of
 * the two placements (pack_place.c: random placement relaxed by FIRE, or
 * random sequential addition), an independent overlap check and the
 * spatial order of the grains; the --stats keys.  The import of a packing
 * from a TSV file is pack_import.c.  Method and reasons:
 * docs/MODEL-pack-cement.md. */
#include "pack.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include "cells.h"
#include "pack_internal.h"
#include "util.h"

static double draw_diameter(gsl_rng *rng, const pack_params *p)
{
    if (p->distribution == PACK_LOGNORMAL) {
        /* ln d ~ N(ln sqrt(dmin dmax), sigma_ln), truncated to [dmin, dmax]
         * by rejection; the median is inside, so acceptance is >= 8% even
         * for sigma_ln = 2 and a 0.4-0.6 range. */
        double zeta = 0.5 * (log(p->dmin) + log(p->dmax));
        for (;;) {
            double d = gsl_ran_lognormal(rng, zeta, p->sigma_ln);
            if (d >= p->dmin && d <= p->dmax)
                return d;
        }
    }
    return p->dmin + (p->dmax - p->dmin) * gsl_rng_uniform(rng);
}

/* Mean of d^2 over the diameter distribution: uniform in [dmin, dmax], or
 * the lognormal truncated to it (Simpson's rule in ln d, 2000 steps). */
static double mean_d2(const pack_params *p)
{
    if (p->distribution != PACK_LOGNORMAL || !(p->dmax > p->dmin))
        return (p->dmin * p->dmin + p->dmin * p->dmax + p->dmax * p->dmax) / 3;
    const int m = 2000;
    double a = log(p->dmin), b = log(p->dmax), zeta = 0.5 * (a + b), h = (b - a) / m;
    double num = 0, den = 0;
    for (int k = 0; k <= m; k++) {
        double u = a + k * h, z = (u - zeta) / p->sigma_ln, w = exp(-0.5 * z * z);
        double c = (k == 0 || k == m) ? 1 : (k % 2 ? 4 : 2);
        num += c * w * exp(2 * u);
        den += c * w;
    }
    return num / den;
}

double pack_expected_grains(const pack_params *p)
{
    if (p->grains > 0)
        return (double)p->grains;
    return p->density * p->width * p->height / (0.25 * M_PI * mean_d2(p));
}

double pack_memory_needed(double n) { return PACK_BYTES_BASE + PACK_BYTES_PER_GRAIN * n; }

void pack_params_defaults(pack_params *p)
{
    *p = (pack_params){.width = 10, .height = 20, .dmin = 0.4, .dmax = 0.6,
                       .distribution = PACK_UNIFORM, .sigma_ln = 0.2, .density = 0.64,
                       .min_gap = 0, .grains = 0, .seed = 1, .max_iter = 100000,
                       .method = PACK_RELAX, .rsa_attempts = PACK_RSA_ATTEMPTS};
}

dem_status pack_params_check(const pack_params *p, const char *from, char *err, size_t errlen)
{
    if (p->dmax < p->dmin)
        return dem_fail(err, errlen, DEM_EUSAGE, "--dmax %g is smaller than --dmin %g", p->dmax,
                        p->dmin);
    if (from && p->grains > 0)
        return dem_fail(err, errlen, DEM_EUSAGE,
                        "--from and --grains cannot be combined (the file fixes the grains)");
    if (from && p->method == PACK_RSA)
        return dem_fail(err, errlen, DEM_EUSAGE, "--from and --method rsa cannot be combined "
                                                 "(the file fixes the grains)");
    if (p->method != PACK_RSA && p->accept_jamming)
        return dem_fail(err, errlen, DEM_EUSAGE, "--accept-jamming needs --method rsa");
    if (p->method != PACK_RSA && p->rsa_attempts != PACK_RSA_ATTEMPTS)
        return dem_fail(err, errlen, DEM_EUSAGE, "--rsa-attempts needs --method rsa");
    return DEM_OK;
}

dem_status pack_memory_check(const pack_params *p, double max_memory_gb, double *grains,
                             double *limit, char *err, size_t errlen)
{
    double n = pack_expected_grains(p), need = pack_memory_needed(n);
    double phys = dem_physical_memory();
    *grains = n;
    *limit = max_memory_gb > 0 ? max_memory_gb * 1e9 : 0.5 * phys;
    if (n > (double)PACK_MAX_GRAINS)
        return dem_fail(err, errlen, DEM_EUSAGE,
                        "a %g x %g mm box at density %g holds about %.3g grains, more than the "
                        "maximum %lld (the limit of --grains); it would need about %.3g GB of "
                        "memory",
                        p->width, p->height, p->density, n, PACK_MAX_GRAINS, need / 1e9);
    if (*limit > 0 && need > *limit) {
        char what[96];
        if (p->grains > 0)
            snprintf(what, sizeof what, "--grains %ld needs", p->grains);
        else
            snprintf(what, sizeof what, "a %g x %g mm box of about %.3g grains needs", p->width,
                     p->height, n);
        return dem_fail(err, errlen, DEM_EDATA,
                        "%s about %.3g GB of memory, more than the limit of %.3g GB "
                        "(--max-memory%s; this machine has %.3g GB)",
                        what, need / 1e9, *limit / 1e9,
                        max_memory_gb > 0 ? "" : ", default half the physical memory",
                        phys / 1e9);
    }
    return DEM_OK;
}

static dem_status draw_radii(const pack_params *p, gsl_rng *rng, grain_set *g, char *err,
                             size_t errlen)
{
    memset(g, 0, sizeof *g);
    if (!(p->dmin > 0) || !(p->dmax >= p->dmin)) {
        snprintf(err, errlen, "need 0 < dmin <= dmax (got %g, %g)", p->dmin, p->dmax);
        return DEM_EDATA;
    }
    if (!(p->density > 0 && p->density < 1)) {
        snprintf(err, errlen, "density %g must be in (0, 1)", p->density);
        return DEM_EDATA;
    }
    const double rmin = 0.5 * p->dmin, rmax = 0.5 * p->dmax;
    size_t n = 0, cap = 1024;
    double *r = xmalloc(cap * sizeof *r);
    double sum = 0; /* sum of pi r^2, mm^2 */
    if (p->grains > 0) {
        /* N grains; the box takes the area sum / density at the aspect W:H. */
        n = (size_t)p->grains;
        r = xrealloc(r, n * sizeof *r);
        for (size_t k = 0; k < n; k++) {
            r[k] = 0.5 * draw_diameter(rng, p);
            sum += M_PI * r[k] * r[k];
        }
        double area = sum / p->density, aspect = p->width / p->height;
        g->box_width = sqrt(area * aspect);
        g->box_height = area / g->box_width;
    } else {
        /* Fixed box: draw until the next grain would overshoot the target
         * area A, then close the deficit D exactly: a last grain of area D
         * if its radius is at least rmin, else grow the last grains (from
         * the last backwards, each up to rmax).  Only equal-size grains
         * (dmin = dmax) can leave a deficit; then the nearer of N and N+1
         * grains is taken and must be within 0.001 of the target. */
        g->box_width = p->width;
        g->box_height = p->height;
        const double target = p->density * p->width * p->height;
        if (target / (M_PI * rmin * rmin) > (double)DEM_MAX_ROWS) {
            free(r);
            snprintf(err, errlen, "the box would hold more than %lld grains", DEM_MAX_ROWS);
            return DEM_EDATA;
        }
        for (;;) {
            double rk = 0.5 * draw_diameter(rng, p);
            double ak = M_PI * rk * rk;
            if (sum + ak <= target) {
                if (n >= (size_t)PACK_MAX_GRAINS) { /* the expected count was near the cap */
                    free(r);
                    snprintf(err, errlen, "the box holds more than %lld grains (the maximum)",
                             PACK_MAX_GRAINS);
                    return DEM_EDATA;
                }
                if (n == cap)
                    r = xrealloc(r, (cap *= 2) * sizeof *r);
                r[n++] = rk;
                sum += ak;
                continue;
            }
            double deficit = target - sum;
            if (deficit >= M_PI * rmin * rmin) {
                if (n == cap)
                    r = xrealloc(r, (cap *= 2) * sizeof *r);
                r[n] = sqrt(deficit / M_PI);
                sum += M_PI * r[n] * r[n];
                n++;
                break;
            }
            for (size_t k = n; k-- > 0 && deficit > 0;) {
                double room = M_PI * (rmax * rmax - r[k] * r[k]);
                if (room <= 0)
                    continue;
                if (room >= deficit) {
                    r[k] = sqrt(r[k] * r[k] + deficit / M_PI);
                    deficit = 0;
                } else {
                    r[k] = rmax;
                    deficit -= room;
                }
            }
            if (deficit > 0 && M_PI * rmax * rmax - deficit < deficit) {
                if (n == cap)
                    r = xrealloc(r, (cap *= 2) * sizeof *r);
                r[n++] = rmax;
            }
            sum = 0;
            for (size_t k = 0; k < n; k++)
                sum += M_PI * r[k] * r[k];
            break;
        }
    }
    double dens = sum / (g->box_width * g->box_height);
    if (n == 0 || fabs(dens - p->density) > 0.001) {
        free(r);
        snprintf(err, errlen,
                 "cannot reach areal density %g within 0.001 with diameters %g-%g in a %g x %g mm"
                 " box (best %.6f with %zu grains); use --grains or another size range",
                 p->density, p->dmin, p->dmax, g->box_width, g->box_height, dens, n);
        return DEM_EDATA;
    }
    g->n = n;
    g->r = xrealloc(r, (n ? n : 1) * sizeof *r);
    g->x = xcalloc(n ? n : 1, sizeof *g->x);
    g->y = xcalloc(n ? n : 1, sizeof *g->y);
    return DEM_OK;
}

dem_status pack_draw_radii(const pack_params *p, grain_set *g, char *err, size_t errlen)
{
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(rng, p->seed);
    dem_status rc = draw_radii(p, rng, g, err, errlen);
    gsl_rng_free(rng);
    return rc;
}

double pack_areal_density(const grain_set *g)
{
    double sum = 0;
    for (size_t k = 0; k < g->n; k++)
        sum += M_PI * g->r[k] * g->r[k];
    return sum / (g->box_width * g->box_height);
}

/* Reorder the grains by cell (rows of cells of width h, bottom to top, left
 * to right, stable), so neighbours are close in memory and ids follow the
 * position. */
static void spatial_sort(grain_set *g, double h)
{
    size_t n = g->n;
    if (n < 2)
        return;
    cell_grid c;
    cells_build(&c, n, g->x, g->y, h);
    double *t = xmalloc(n * sizeof *t);
    double *arr[3] = {g->x, g->y, g->r};
    for (int a = 0; a < 3; a++) {
        for (size_t k = 0; k < n; k++)
            t[k] = arr[a][c.item[k]];
        memcpy(arr[a], t, n * sizeof *t);
    }
    free(t);
    cells_free(&c);
}

/* The end of a packing: an independent check of the result with a fresh
 * cell list (no overlap, the minimum gap kept), the spatial order, and the
 * report's density and gap.  `how` names the method in the message. */
static dem_status pack_finish(const pack_params *p, grain_set *g, double rmax, const char *how,
                              pack_report *rep, char *err, size_t errlen)
{
    size_t i, j;
    if (cells_first_overlap(g->n, g->x, g->y, g->r, p->min_gap, 0.0, &i, &j)) {
        snprintf(err, errlen, "internal error: grains %zu and %zu overlap after %s", i, j, how);
        grain_set_free(g);
        return DEM_EDATA;
    }
    spatial_sort(g, 2 * rmax);
    rep->areal_density = pack_areal_density(g);
    rep->min_gap = pack_min_gap(g);
    return DEM_OK;
}


dem_status pack_generate(const pack_params *p, grain_set *g, pack_report *rep, char *err,
                         size_t errlen)
{
    memset(rep, 0, sizeof *rep);
    if (!(p->width > 0) || !(p->height > 0)) {
        snprintf(err, errlen, "box %g x %g mm must have positive sides", p->width, p->height);
        return DEM_EDATA;
    }
    if (p->grains > PACK_MAX_GRAINS) {
        snprintf(err, errlen, "at most %lld grains", PACK_MAX_GRAINS);
        return DEM_EDATA;
    }
    /* One mt19937 stream: first the radii, then the positions. */
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(rng, p->seed);
    if (draw_radii(p, rng, g, err, errlen) != 0) {
        gsl_rng_free(rng);
        return DEM_EDATA;
    }
    if (g->n > (size_t)UINT32_MAX) {
        gsl_rng_free(rng);
        grain_set_free(g);
        snprintf(err, errlen, "too many grains (%zu)", g->n);
        return DEM_EDATA;
    }
    const double W = g->box_width, H = g->box_height;
    double rmax = 0;
    for (size_t k = 0; k < g->n; k++)
        if (g->r[k] > rmax)
            rmax = g->r[k];
    if (W < 2 * rmax * (1 + 10 * RELAX_INFLATE) || H < 2 * rmax * (1 + 10 * RELAX_INFLATE)) {
        snprintf(err, errlen, "box %g x %g mm is smaller than the largest grain (d = %g mm)", W,
                 H, 2 * rmax);
        gsl_rng_free(rng);
        grain_set_free(g);
        return DEM_EDATA;
    }
    if (p->method == PACK_RSA) {
        dem_status rc = pack_rsa_place(p, g, rng, rep, err, errlen);
        gsl_rng_free(rng);
        if (rc != 0 || g->n == 0) {
            if (rc == 0)
                snprintf(err, errlen, "random sequential addition placed no grain");
            grain_set_free(g);
            return DEM_EDATA;
        }
        return pack_finish(p, g, rmax, "RSA", rep, err, errlen);
    }
    /* Random placement with the whole grain inside the box. */
    for (size_t k = 0; k < g->n; k++) {
        double rk = g->r[k];
        g->x[k] = rk + (W - 2 * rk) * gsl_rng_uniform(rng);
        g->y[k] = rk + (H - 2 * rk) * gsl_rng_uniform(rng);
    }
    gsl_rng_free(rng);
    spatial_sort(g, 2 * rmax);
    if (pack_relax(p, g, &rep->iterations, err, errlen) != 0) {
        grain_set_free(g);
        return DEM_EDATA;
    }
    return pack_finish(p, g, rmax, "relaxation", rep, err, errlen);
}

typedef struct {
    const double *r;
    double best;
} gap_ctx;

static int gap_pair(size_t i, size_t j, double d2, void *vctx)
{
    gap_ctx *c = vctx;
    double gp = sqrt(d2) - c->r[i] - c->r[j];
    if (gp < c->best)
        c->best = gp;
    return 0;
}

double pack_min_gap(const grain_set *g)
{
    if (g->n < 2)
        return INFINITY;
    double rmax = 0;
    for (size_t k = 0; k < g->n; k++)
        if (g->r[k] > rmax)
            rmax = g->r[k];
    /* Widen the search until some pair is found; the smallest gap among
     * centres within cutoff is the global one once best <= cutoff - 2 rmax. */
    for (double cutoff = 3 * rmax;; cutoff *= 2) {
        cell_grid c;
        cells_build(&c, g->n, g->x, g->y, cutoff);
        gap_ctx ctx = {.r = g->r, .best = INFINITY};
        cells_for_each_pair(&c, cutoff, gap_pair, &ctx);
        cells_free(&c);
        if (ctx.best <= cutoff - 2 * rmax)
            return ctx.best;
    }
}

/* The figures of the grains common to both pack_print_* functions. */
static void print_grain_stats(FILE *f, const grain_set *g, double min_gap)
{
    stat_fint(f, "grains", (long long)g->n);
    stat_fdouble(f, "areal_density", pack_areal_density(g));
    stat_fdouble(f, "box_width", g->box_width);
    stat_fdouble(f, "box_height", g->box_height);
    stat_fdouble(f, "min_gap", min_gap);
}

void pack_print_stats(FILE *f, int method, const pack_report *rep, const grain_set *g)
{
    if (method == PACK_RSA) {
        stat_fdouble(f, "density_reached", rep->areal_density);
        stat_fint(f, "rsa_jammed", rep->jammed);
        stat_fint(f, "rsa_drawn", (long long)rep->drawn);
        stat_fint(f, "rsa_placed", (long long)rep->placed);
        stat_fint(f, "rsa_attempts", rep->attempts);
    } else {
        stat_fint(f, "relax_steps", rep->iterations);
    }
    print_grain_stats(f, g, rep->min_gap);
}

void pack_print_import_stats(FILE *f, const pack_import_report *rep, const grain_set *g)
{
    stat_fdouble(f, "max_overlap_ratio", rep->max_overlap_ratio);
    stat_fint(f, "shrunk_grains", (long long)rep->shrunk);
    print_grain_stats(f, g, pack_min_gap(g));
}
