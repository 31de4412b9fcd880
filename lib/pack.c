/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Random disc packings (pack.h): radii drawn to the target areal density,
 * random placement, then FIRE minimisation of a soft overlap energy until
 * no two discs overlap and every disc is inside the box.  Also the import
 * of a packing from a TSV file.  Method and reasons: docs/MODEL-pack-cement.md. */
#include "pack.h"

#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include "cells.h"
#include "util.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* The soft contact distance is inflated by this relative amount while the
 * relaxation stops as soon as the true contact distance is free: the last
 * overlaps then vanish in finitely many steps instead of decaying forever.
 * Contacts end up with gaps between 0 and about 1e-5 (r_a + r_b). */
#define RELAX_INFLATE 1e-5
/* The reader's box tolerance (model.c) applied to imported packings too;
 * their overlaps have their own tolerance (--overlap-tol, pack.h). */
#define BOX_TOL_MM 1e-9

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

typedef struct {
    uint32_t *i, *j;
    size_t n, cap;
    const double *r;
    double gap, skin;
} pair_list;

static int collect_pair(size_t i, size_t j, double d2, void *vctx)
{
    pair_list *pl = vctx;
    double s = (pl->r[i] + pl->r[j] + pl->gap) * (1 + RELAX_INFLATE) + pl->skin;
    if (d2 >= s * s)
        return 0;
    if (pl->n == pl->cap) {
        pl->cap = pl->cap ? 2 * pl->cap : 4096;
        pl->i = xrealloc(pl->i, pl->cap * sizeof *pl->i);
        pl->j = xrealloc(pl->j, pl->cap * sizeof *pl->j);
    }
    pl->i[pl->n] = (uint32_t)i;
    pl->j[pl->n] = (uint32_t)j;
    pl->n++;
    return 0;
}

/* FIRE (Bitzek et al. 2006, Phys. Rev. Lett. 97, 170201) on the energy
 * sum over pairs of 1/2 (s_ij - d_ij)^2 for d_ij < s_ij, plus the same for
 * grains crossing a wall, with unit masses and stiffnesses.  relax() stops
 * when no pair is closer than r_i + r_j + min_gap and every grain is inside
 * the box.  Its steps are the functions fire_* below. */

/* FIRE parameters (the published defaults; times in units of sqrt(m/k)). */
#define FIRE_DT_MAX 0.5
#define FIRE_F_INC 1.1
#define FIRE_F_DEC 0.5
#define FIRE_ALPHA0 0.1
#define FIRE_F_ALPHA 0.99
#define FIRE_N_MIN 5
#define FIRE_DT0 0.1

typedef struct {
    size_t n;
    double W, H, gap;
    double *x, *y, *r;        /* the grain_set's arrays */
    double rmax, skin, step_cap;
    double *vx, *vy, *fx, *fy;
    double *xr, *yr;          /* positions when the neighbour list was built */
    pair_list pl;             /* the neighbour list */
    double dt, alpha;
    int n_pos;                /* steps in a row with P > 0 */
    size_t bad_pairs, bad_walls; /* of the last forces: pairs too close, grains out */
    double worst;             /* ... the largest overlap, mm */
} fire_state;

static void fire_start(fire_state *s, const pack_params *p, grain_set *g)
{
    memset(s, 0, sizeof *s);
    s->n = g->n;
    s->W = g->box_width, s->H = g->box_height, s->gap = p->min_gap;
    s->x = g->x, s->y = g->y, s->r = g->r;
    double rmax = 0, rmin = INFINITY;
    for (size_t k = 0; k < s->n; k++) {
        if (s->r[k] > rmax)
            rmax = s->r[k];
        if (s->r[k] < rmin)
            rmin = s->r[k];
    }
    s->rmax = rmax;
    s->skin = 0.3 * rmax, s->step_cap = 0.1 * rmin;
    size_t n = s->n;
    s->vx = xcalloc(n, sizeof *s->vx), s->vy = xcalloc(n, sizeof *s->vy);
    s->fx = xmalloc(n * sizeof *s->fx), s->fy = xmalloc(n * sizeof *s->fy);
    s->xr = xmalloc(n * sizeof *s->xr), s->yr = xmalloc(n * sizeof *s->yr);
    s->pl = (pair_list){.r = s->r, .gap = s->gap, .skin = s->skin};
    s->dt = FIRE_DT0, s->alpha = FIRE_ALPHA0;
}

static void fire_free(fire_state *s)
{
    free(s->vx);
    free(s->vy);
    free(s->fx);
    free(s->fy);
    free(s->xr);
    free(s->yr);
    free(s->pl.i);
    free(s->pl.j);
}

/* The pairs closer than the inflated contact distance plus the skin. */
static void fire_neighbours(fire_state *s)
{
    size_t n = s->n;
    cell_grid c;
    cells_build(&c, n, s->x, s->y, 2 * s->rmax * (1 + RELAX_INFLATE) + s->gap + s->skin);
    s->pl.n = 0;
    cells_for_each_pair(&c, c.h, collect_pair, &s->pl);
    cells_free(&c);
    memcpy(s->xr, s->x, n * sizeof *s->x);
    memcpy(s->yr, s->y, n * sizeof *s->y);
}

/* Forces of the soft pair and wall contacts; counts the pairs closer than
 * r_i + r_j + gap and the grains crossing a wall. */
static void fire_forces(fire_state *s)
{
    const size_t n = s->n;
    const double W = s->W, H = s->H, gap = s->gap;
    const double *x = s->x, *y = s->y, *r = s->r;
    double *fx = s->fx, *fy = s->fy;
    memset(fx, 0, n * sizeof *fx);
    memset(fy, 0, n * sizeof *fy);
    size_t bad_pairs = 0, bad_walls = 0;
    double worst = 0;
    for (size_t k = 0; k < s->pl.n; k++) {
        size_t i = s->pl.i[k], j = s->pl.j[k];
        double s0 = r[i] + r[j] + gap, sc = s0 * (1 + RELAX_INFLATE);
        double dx = x[j] - x[i], dy = y[j] - y[i], d2 = dx * dx + dy * dy;
        if (d2 >= sc * sc)
            continue;
        double d = sqrt(d2), ux, uy;
        if (d > 1e-12 * sc) {
            ux = dx / d;
            uy = dy / d;
        } else { /* coincident centres: separate along x, deterministically */
            ux = 1;
            uy = 0;
        }
        double f = sc - d;
        fx[i] -= f * ux;
        fy[i] -= f * uy;
        fx[j] += f * ux;
        fy[j] += f * uy;
        if (d2 < s0 * s0) {
            bad_pairs++;
            if (s0 - d > worst)
                worst = s0 - d;
        }
    }
    for (size_t i = 0; i < n; i++) {
        double lo = r[i] * (1 + RELAX_INFLATE);
        if (x[i] < lo)
            fx[i] += lo - x[i];
        if (x[i] > W - lo)
            fx[i] -= x[i] - (W - lo);
        if (y[i] < lo)
            fy[i] += lo - y[i];
        if (y[i] > H - lo)
            fy[i] -= y[i] - (H - lo);
        if (x[i] - r[i] < 0 || x[i] + r[i] > W || y[i] - r[i] < 0 || y[i] + r[i] > H)
            bad_walls++;
    }
    s->bad_pairs = bad_pairs, s->bad_walls = bad_walls, s->worst = worst;
}

/* One FIRE step: P = F.v decides between accelerating and restarting, then
 * the velocities mix toward the force and the grains move (each at most
 * step_cap).  Returns 1 when a grain moved far enough from its position at
 * the last neighbour list that the list must be rebuilt. */
static int fire_step(fire_state *s)
{
    const size_t n = s->n;
    double *x = s->x, *y = s->y, *vx = s->vx, *vy = s->vy;
    const double *fx = s->fx, *fy = s->fy, step_cap = s->step_cap;
    double P = 0, vv = 0, ff = 0;
    for (size_t i = 0; i < n; i++) {
        P += fx[i] * vx[i] + fy[i] * vy[i];
        ff += fx[i] * fx[i] + fy[i] * fy[i];
    }
    if (P > 0) {
        if (++s->n_pos > FIRE_N_MIN) {
            s->dt = s->dt * FIRE_F_INC < FIRE_DT_MAX ? s->dt * FIRE_F_INC : FIRE_DT_MAX;
            s->alpha *= FIRE_F_ALPHA;
        }
    } else {
        s->n_pos = 0;
        s->dt *= FIRE_F_DEC;
        s->alpha = FIRE_ALPHA0;
        memset(vx, 0, n * sizeof *vx);
        memset(vy, 0, n * sizeof *vy);
    }
    const double dt = s->dt, alpha = s->alpha;
    for (size_t i = 0; i < n; i++) {
        vx[i] += dt * fx[i];
        vy[i] += dt * fy[i];
        vv += vx[i] * vx[i] + vy[i] * vy[i];
    }
    double mix = ff > 0 ? alpha * sqrt(vv / ff) : 0;
    double moved2 = 0;
    for (size_t i = 0; i < n; i++) {
        vx[i] = (1 - alpha) * vx[i] + mix * fx[i];
        vy[i] = (1 - alpha) * vy[i] + mix * fy[i];
        double sx = dt * vx[i], sy = dt * vy[i], s2 = sx * sx + sy * sy;
        if (s2 > step_cap * step_cap) { /* keeps the neighbour list valid */
            double k = step_cap / sqrt(s2);
            sx *= k;
            sy *= k;
        }
        x[i] += sx;
        y[i] += sy;
        double ex = x[i] - s->xr[i], ey = y[i] - s->yr[i], e2 = ex * ex + ey * ey;
        if (e2 > moved2)
            moved2 = e2;
    }
    return 4 * moved2 > s->skin * s->skin;
}

/* The message of a relaxation that ran out of steps. */
static dem_status relax_failure(const fire_state *s, const pack_params *p, long long steps,
                                char *err, size_t errlen)
{
    /* With a minimum gap the discs that must not overlap are r + gap/2. */
    double eff = 0;
    for (size_t i = 0; i < s->n; i++)
        eff += M_PI * (s->r[i] + 0.5 * s->gap) * (s->r[i] + 0.5 * s->gap);
    eff /= s->W * s->H;
    snprintf(err, errlen,
             "overlaps did not relax away in %lld steps (%zu pairs overlap, largest %.3g mm;"
             " %zu grains cross a wall): the density %g (%.3g counting half the minimum gap"
             " around each grain) is probably above jamming for these sizes; lower --density"
             " or --min-gap, or raise --max-iter",
             steps, s->bad_pairs, s->worst, s->bad_walls, p->density, eff);
    return DEM_EDATA;
}

static dem_status relax(const pack_params *p, grain_set *g, long long *iters, char *err,
                        size_t errlen)
{
    fire_state s;
    fire_start(&s, p, g);
    int need_list = 1, ok = 0;
    double t_start = dem_seconds(), t_last = t_start;
    const double every = p->progress_seconds > 0 ? p->progress_seconds : 1;
    long long it;
    for (it = 0; it < p->max_iter; it++) {
        if (need_list) {
            fire_neighbours(&s);
            need_list = 0;
        }
        fire_forces(&s);
        if (s.bad_pairs == 0 && s.bad_walls == 0) {
            ok = 1;
            break;
        }
        if (p->progress && p->progress_fn && dem_seconds() - t_last >= every) {
            t_last = dem_seconds();
            char line[160];
            snprintf(line, sizeof line,
                     "relaxing: step %lld, %zu overlapping pairs (largest %.3g mm), %.0f s", it,
                     s.bad_pairs, s.worst, t_last - t_start);
            p->progress_fn(p->progress_arg, line);
        }
        if (fire_step(&s))
            need_list = 1;
    }
    *iters = it;
    dem_status rc = ok ? DEM_OK : relax_failure(&s, p, it, err, errlen);
    fire_free(&s);
    return rc;
}

/* Random sequential addition (pack.h, PACK_RSA): grains in the order drawn,
 * each at uniform random positions with the whole grain inside the box,
 * accepted at the first position where no placed grain is closer than
 * r_i + r_j + min_gap.  Placed grains are kept in a bucket grid of cells
 * of width >= 2 rmax + min_gap (head/next lists), so a test looks at the
 * 3 x 3 cells around the position.  Stops when a grain fails rsa_attempts
 * times in a row (jammed): then g->n is the number placed. */
static dem_status rsa_place(const pack_params *p, grain_set *g, gsl_rng *rng, pack_report *rep,
                            char *err, size_t errlen)
{
    const size_t n = g->n;
    const double W = g->box_width, H = g->box_height, gap = p->min_gap;
    const long long limit = p->rsa_attempts > 0 ? p->rsa_attempts : PACK_RSA_ATTEMPTS;
    double rmax = 0;
    for (size_t k = 0; k < n; k++)
        if (g->r[k] > rmax)
            rmax = g->r[k];
    double h = 2 * rmax + gap;
    size_t nx = (size_t)(W / h) + 1, ny = (size_t)(H / h) + 1;
    /* keep the grid O(n) for a large min_gap */
    while ((double)nx * (double)ny > 4.0 * (double)n + 64) {
        h *= 2;
        nx = (size_t)(W / h) + 1;
        ny = (size_t)(H / h) + 1;
    }
    long *head = xmalloc(nx * ny * sizeof *head), *next = xmalloc((n ? n : 1) * sizeof *next);
    for (size_t c = 0; c < nx * ny; c++)
        head[c] = -1;
    size_t placed = 0;
    long long attempts = 0;
    int jammed = 0;
    for (size_t k = 0; k < n && !jammed; k++) {
        double rk = g->r[k];
        long long fails = 0;
        for (;;) {
            double x = rk + (W - 2 * rk) * gsl_rng_uniform(rng);
            double y = rk + (H - 2 * rk) * gsl_rng_uniform(rng);
            attempts++;
            size_t cx = (size_t)(x / h), cy = (size_t)(y / h);
            if (cx >= nx)
                cx = nx - 1;
            if (cy >= ny)
                cy = ny - 1;
            int free_here = 1;
            for (size_t jy = cy ? cy - 1 : 0; jy <= cy + 1 && jy < ny && free_here; jy++)
                for (size_t jx = cx ? cx - 1 : 0; jx <= cx + 1 && jx < nx && free_here; jx++)
                    for (long j = head[jy * nx + jx]; j >= 0; j = next[j]) {
                        double dx = g->x[j] - x, dy = g->y[j] - y, s0 = rk + g->r[j] + gap;
                        if (dx * dx + dy * dy < s0 * s0) {
                            free_here = 0;
                            break;
                        }
                    }
            if (free_here) {
                /* grains are placed in index order, so k == placed */
                g->x[k] = x;
                g->y[k] = y;
                next[k] = head[cy * nx + cx];
                head[cy * nx + cx] = (long)k;
                placed++;
                break;
            }
            if (++fails >= limit) {
                jammed = 1;
                break;
            }
        }
    }
    free(head);
    free(next);
    rep->drawn = n;
    rep->placed = placed;
    rep->attempts = attempts;
    rep->jammed = jammed;
    if (jammed) {
        double sum = 0, want = 0;
        for (size_t k = 0; k < n; k++) {
            want += M_PI * g->r[k] * g->r[k];
            if (k < placed)
                sum += M_PI * g->r[k] * g->r[k];
        }
        double reached = sum / (W * H), target = want / (W * H);
        if (!p->accept_jamming) {
            snprintf(err, errlen,
                     "random sequential addition jammed at areal density %.4f (%zu of %zu grains "
                     "placed; grain %zu found no free place in %lld consecutive attempts), below "
                     "the target %.4g: lower --density to at most %.4f, or give --accept-jamming "
                     "to keep the jammed packing",
                     reached, placed, n, placed + 1, limit, target, reached);
            return DEM_EDATA;
        }
        g->n = placed;
    }
    return DEM_OK;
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
        dem_status rc = rsa_place(p, g, rng, rep, err, errlen);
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
    if (relax(p, g, &rep->iterations, err, errlen) != 0) {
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
