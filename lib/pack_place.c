/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The placements of a packing (pack_internal.h), which pack_generate
 * (pack.c) chooses between: FIRE minimisation of a soft overlap energy from
 * random positions until no two discs overlap and every disc is inside the
 * box (PACK_RELAX, with a cell-list neighbour list), and random sequential
 * addition (PACK_RSA).  Part of the packing module.  Method and reasons:
 * docs/MODEL-pack-cement.md. */
#include "pack.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_rng.h>

#include "cells.h"
#include "pack_internal.h"
#include "util.h"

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

dem_status pack_relax(const pack_params *p, grain_set *g, long long *iters, char *err,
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
dem_status pack_rsa_place(const pack_params *p, grain_set *g, gsl_rng *rng, pack_report *rep,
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
