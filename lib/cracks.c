/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Microcrack statistics (cracks.h): reads the events, frames, displacements,
 * permeability and pore-network sections, checks them row by row, and
 * computes the curves, histograms, fabric tensors, damage onset and
 * shear-band localization of the paper's section 5; writes the TSV tables
 * the figure scripts read.  Definitions are in docs/MODEL-cracks.md. */
#include "cracks.h"

#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>

#include <gsl/gsl_rng.h>

#include "pore.h"
#include "records.h"
#include "tmpfiles.h"
#include "util.h"

#define DEG (M_PI / 180.0)
#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* lambda_min below this fraction of lambda_max counts as zero (all planes
 * parallel): the eigenvalue ratio is then undefined, not a huge number. */
#define EIGEN_ZERO_REL 1e-9
/* Angles this close below 180 degrees are 0 (the same plane). */
#define WRAP_TOL_DEG 1e-9
/* Cap on strain bins, so a tiny --strain-bin cannot exhaust memory. */
#define MAX_STRAIN_BINS 1000000
/* Band refinement keeps at least this fraction of the scan's count. */
#define REFINE_KEEP 0.9
/* Cap on --specimen-at entries. */
#define MAX_SPECIMEN_AT 64

void crack_options_default(crack_options *o)
{
    o->strain_bin = 0;
    o->angle_bin = 10;
    o->nonlinear_tol = 0.02;
    o->grid_nx = 10;
    o->band_width = 0;
    o->band_step = 0.25;
    o->band_from = CRACK_BAND_POST;
    o->load_axis = CRACK_AXIS_AUTO;
    o->onset_fraction = 0.01;
    o->onset_tables = 0;
    o->band_trials = 199;
    o->band_seed = 1;
    o->band_alpha = 0.01;
}

/* ---------------------------------------------------------------- reading */


/* Row of frame id f, or -1: frames are numbered 0..n-1 (records.h). */
static long frame_row(const crack_data *d, int64_t f)
{
    return f >= 0 && (uint64_t)f < d->nf ? (long)f : -1;
}

/* Row of event number e (strictly increasing), or -1. */
static long event_row(const crack_data *d, int64_t e)
{
    size_t lo = 0, hi = d->ne;
    while (lo < hi) {
        size_t mid = (lo + hi) / 2;
        if (d->event[mid] < e)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo < d->ne && d->event[lo] == e ? (long)lo : -1;
}

/* Events, frames and displacements: load-step's records (records.h),
 * copied into the arrays the statistics use. */
static int read_records(const dem_stream *s, crack_data *d, char *err, size_t errlen)
{
    event_records ev;
    frame_records fr;
    displacement_records dp;
    memset(&fr, 0, sizeof fr);
    memset(&dp, 0, sizeof dp);
    int rc = -1;
    if (records_read_events(s, d->g.n, d->b.n, 1, &ev, err, errlen) != 0 ||
        records_read_frames(s, &ev, &fr, err, errlen) != 0 ||
        records_read_displacements(s, &fr, d->g.n, 0, &dp, err, errlen) != 0)
        goto out;
    /* contact events (MODE_CONTACT, non-proportional loading) and losses of
     * stability (MODE_STABILITY: the failure that follows is recorded at the
     * same load factor and strains, so the load curve keeps its point;
     * docs/MODEL-stability.md) are not cracks */
    size_t n = 0;
    for (size_t r = 0; r < ev.n; r++)
        n += bond_mode_is_crack(ev.row[r].mode);
    size_t m = n ? n : 1;
    d->events_sec = ev.sec;
    d->ne = n;
    d->event = xcalloc(m, sizeof *d->event);
    d->element = xcalloc(m, sizeof *d->element);
    d->mode = xcalloc(m, sizeof *d->mode);
    double **f[] = {&d->load_factor,  &d->axial_stress,   &d->lateral_stress,
                    &d->axial_strain, &d->lateral_strain, &d->volumetric_strain,
                    &d->x,            &d->y,              &d->angle};
    for (size_t k = 0; k < sizeof f / sizeof *f; k++)
        *f[k] = xcalloc(m, sizeof(double));
    for (size_t q = 0, r = 0; q < ev.n; q++) {
        const event_record *e = ev.row + q;
        if (!bond_mode_is_crack(e->mode))
            continue;
        d->event[r] = e->event;
        d->element[r] = e->element;
        d->mode[r] = e->mode;
        d->load_factor[r] = e->load_factor;
        d->axial_stress[r] = e->axial_stress;
        d->lateral_stress[r] = e->lateral_stress;
        d->axial_strain[r] = e->axial_strain;
        d->lateral_strain[r] = e->lateral_strain;
        d->volumetric_strain[r] = e->volumetric_strain;
        d->x[r] = e->x;
        d->y[r] = e->y;
        d->angle[r] = e->angle;
        r++;
    }
    d->bond_failed_event = xcalloc(d->b.n + 1, sizeof *d->bond_failed_event);
    d->bond_failed_mode = xcalloc(d->b.n + 1, sizeof *d->bond_failed_mode);
    records_bond_failures(&ev, d->b.a, d->b.b, d->b.n, d->g.n, d->bond_failed_event,
                          d->bond_failed_mode);
    if (fr.n) {
        d->nf = fr.n;
        d->frame_id = xcalloc(fr.n, sizeof *d->frame_id);
        d->frame_event = xcalloc(fr.n, sizeof *d->frame_event);
        d->frame_load = xcalloc(fr.n, sizeof *d->frame_load);
        d->frame_strain = xcalloc(fr.n, sizeof *d->frame_strain);
        for (size_t k = 0; k < fr.n; k++) {
            d->frame_id[k] = (int64_t)k;
            d->frame_event[k] = fr.row[k].event;
            d->frame_load[k] = fr.row[k].load_factor;
            d->frame_strain[k] = fr.row[k].axial_strain;
        }
    }
    if (dp.sec) {
        size_t ng = d->g.n ? d->g.n : 1, cells = d->nf * ng;
        d->ux = xcalloc(cells, sizeof *d->ux);
        d->uy = xcalloc(cells, sizeof *d->uy);
        d->rot = xcalloc(cells, sizeof *d->rot);
        d->has_disp = 1;
        for (size_t k = 0; k < d->nf; k++)
            records_frame_displacements(&dp, k, d->ux + k * d->g.n, d->uy + k * d->g.n,
                                        d->rot + k * d->g.n);
    }
    rc = 0;
out:
    event_records_free(&ev);
    frame_records_free(&fr);
    displacement_records_free(&dp);
    return rc;
}

static int read_permeability(const dem_stream *s, crack_data *d, char *err, size_t errlen)
{
    const dem_section *sec = dem_find(s, "permeability");
    if (!sec)
        return 0;
    if (!d->nf) {
        snprintf(err, errlen, "%s: section 'permeability' without a 'frames' section",
                 s->source);
        return -1;
    }
    int c[5];
    if (records_need_cols(sec, "frame:i kyy:f kxx:f kyy_rel:f kxx_rel:f", c, err, errlen) != 0)
        return -1;
    size_t n = sec->nrow, m = n ? n : 1;
    d->has_perm = 1;
    d->np = n;
    d->frame_perm = xmalloc_array(d->nf, sizeof *d->frame_perm);
    for (size_t k = 0; k < d->nf; k++)
        d->frame_perm[k] = -1;
    d->perm_frame = xcalloc(m, sizeof *d->perm_frame);
    d->kyy = xcalloc(m, sizeof *d->kyy);
    d->kxx = xcalloc(m, sizeof *d->kxx);
    d->kyy_rel = xcalloc(m, sizeof *d->kyy_rel);
    d->kxx_rel = xcalloc(m, sizeof *d->kxx_rel);
    for (size_t r = 0; r < n; r++) {
        int64_t f = DEM_I(sec, r, c[0]);
        long fr = frame_row(d, f);
        if (fr < 0)
            return dem_row_error(err, errlen, sec, r, "permeability of frame %" PRId64
                            ", which is not in the frames section", f);
        if (d->frame_perm[fr] >= 0)
            return dem_row_error(err, errlen, sec, r, "second permeability row for frame %" PRId64,
                            f);
        d->frame_perm[fr] = (long)r;
        d->perm_frame[r] = f;
        d->kyy[r] = DEM_F(sec, r, c[1]);
        d->kxx[r] = DEM_F(sec, r, c[2]);
        d->kyy_rel[r] = DEM_F(sec, r, c[3]);
        d->kxx_rel[r] = DEM_F(sec, r, c[4]);
        if (d->kyy[r] < 0 || d->kxx[r] < 0 || d->kyy_rel[r] < 0 || d->kxx_rel[r] < 0)
            return dem_row_error(err, errlen, sec, r, "negative permeability");
    }
    return 0;
}

static int read_pores(const dem_stream *s, crack_data *d, char *err, size_t errlen)
{
    const dem_section *ps = dem_find(s, "pores"), *cs = dem_find(s, "conduits");
    if (!ps && !cs)
        return 0;
    if (!ps || !cs) {
        snprintf(err, errlen, "%s: section '%s' without section '%s'", s->source,
                 ps ? "pores" : "conduits", ps ? "conduits" : "pores");
        return -1;
    }
    int c[6];
    if (records_need_cols(ps, "id:i x:f y:f area:f", c, err, errlen) != 0)
        return -1;
    size_t n = ps->nrow, m = n ? n : 1;
    d->npore = n;
    d->pore_x = xcalloc(m, sizeof(double));
    d->pore_y = xcalloc(m, sizeof(double));
    d->pore_area = xcalloc(m, sizeof(double));
    for (size_t r = 0; r < n; r++) {
        if (DEM_I(ps, r, c[0]) != (int64_t)r)
            return dem_row_error(err, errlen, ps, r, "pore ids must be 0..n-1 in order (got %" PRId64
                            ")", DEM_I(ps, r, c[0]));
        d->pore_x[r] = DEM_F(ps, r, c[1]);
        d->pore_y[r] = DEM_F(ps, r, c[2]);
        d->pore_area[r] = DEM_F(ps, r, c[3]);
    }
    if (records_need_cols(cs, "id:i bond:i pore_a:i pore_b:i radius:f length:f", c, err,
                          errlen) != 0)
        return -1;
    n = cs->nrow;
    m = n ? n : 1;
    d->ncond = n;
    d->cond_bond = xcalloc(m, sizeof(int64_t));
    d->cond_a = xcalloc(m, sizeof(int64_t));
    d->cond_b = xcalloc(m, sizeof(int64_t));
    d->cond_radius = xcalloc(m, sizeof(double));
    d->cond_length = xcalloc(m, sizeof(double));
    for (size_t r = 0; r < n; r++) {
        int64_t a = DEM_I(cs, r, c[2]), b = DEM_I(cs, r, c[3]);
        if (DEM_I(cs, r, c[0]) != (int64_t)r)
            return dem_row_error(err, errlen, cs, r, "conduit ids must be 0..n-1 in order (got %"
                            PRId64 ")", DEM_I(cs, r, c[0]));
        if (a < 0 || (uint64_t)a >= d->npore)
            return dem_row_error(err, errlen, cs, r, "pore_a %" PRId64 " is not a pore (0..%zu)", a,
                            d->npore ? d->npore - 1 : 0);
        if (b < WALL_RIGHT || (b >= 0 && (uint64_t)b >= d->npore))
            return dem_row_error(err, errlen, cs, r,
                            "pore_b %" PRId64 " is neither a pore nor a wall code (-1..-4)", b);
        d->cond_bond[r] = DEM_I(cs, r, c[1]);
        d->cond_a[r] = a;
        d->cond_b[r] = b;
        d->cond_radius[r] = DEM_F(cs, r, c[4]);
        d->cond_length[r] = DEM_F(cs, r, c[5]);
        if (!(d->cond_length[r] > 0) || d->cond_radius[r] < 0)
            return dem_row_error(err, errlen, cs, r, "conduit radius %g / length %g (need r >= 0, l > 0)",
                            d->cond_radius[r], d->cond_length[r]);
    }
    return 0;
}

dem_status crack_data_from_stream(const dem_stream *s, crack_data *d, char *err, size_t errlen)
{
    memset(d, 0, sizeof *d);
    if (grains_from_stream(s, &d->g, 0, err, errlen) != 0 ||
        bonds_from_stream(s, &d->g, &d->b, err, errlen) != 0 ||
        read_records(s, d, err, errlen) != 0 || read_permeability(s, d, err, errlen) != 0 ||
        read_pores(s, d, err, errlen) != 0) {
        crack_data_free(d); /* a rejected stream leaves nothing allocated */
        return DEM_EDATA;
    }
    return DEM_OK;
}

void crack_data_free(crack_data *d)
{
    grain_set_free(&d->g);
    bond_set_free(&d->b);
    void *p[] = {d->event,      d->element,     d->mode,        d->load_factor, d->axial_stress,
                 d->lateral_stress, d->axial_strain, d->lateral_strain, d->volumetric_strain,
                 d->x,          d->y,           d->angle,       d->frame_id,    d->frame_event,
                 d->frame_load, d->frame_strain, d->ux,         d->uy,          d->rot,
                 d->frame_perm, d->perm_frame,  d->kyy,         d->kxx,         d->kyy_rel,
                 d->kxx_rel,    d->pore_x,      d->pore_y,      d->pore_area,   d->cond_bond,
                 d->cond_a,     d->cond_b,      d->cond_radius, d->cond_length,
                 d->bond_failed_event, d->bond_failed_mode};
    for (size_t k = 0; k < sizeof p / sizeof *p; k++)
        free(p[k]);
    memset(d, 0, sizeof *d);
}

/* ------------------------------------------------------------- statistics */

static double wrap180(double a)
{
    a = fmod(a, 180.0);
    if (a < 0)
        a += 180.0;
    /* rounding can leave an angle a hair below 180 (a vertical axis plus
     * 90 degrees): that is the same direction as 0 */
    if (a >= 180.0 - WRAP_TOL_DEG)
        a = 0;
    return a;
}

double crack_acute_angle(double a, double b)
{
    double d = wrap180(a - b);
    return d > 90 ? 180 - d : d;
}

void crack_fabric_of(const double *angle, size_t n, crack_fabric *f)
{
    memset(f, 0, sizeof *f);
    f->n = n;
    f->eigen_ratio = -1;
    if (!n)
        return;
    double sxx = 0, syy = 0, sxy = 0;
    for (size_t i = 0; i < n; i++) {
        double c = cos(angle[i] * DEG), s = sin(angle[i] * DEG);
        sxx += c * c;
        syy += s * s;
        sxy += c * s;
    }
    f->nxx = sxx / (double)n;
    f->nyy = syy / (double)n;
    f->nxy = sxy / (double)n;
    double mean = 0.5 * (f->nxx + f->nyy);
    double half = 0.5 * (f->nxx - f->nyy);
    double rad = sqrt(half * half + f->nxy * f->nxy);
    f->lambda_max = mean + rad;
    f->lambda_min = mean - rad;
    f->anisotropy = (f->lambda_max - f->lambda_min) / (f->lambda_max + f->lambda_min);
    f->eigen_ratio =
        f->lambda_min > EIGEN_ZERO_REL * f->lambda_max ? f->lambda_max / f->lambda_min : -1;
    f->dominant = wrap180(0.5 * atan2(2 * f->nxy, f->nxx - f->nyy) / DEG);
}

/* Rows of the crack-density grid: nx cells across, square cells, at
 * most CRACK_GRID_MAX rows whatever the box's aspect (a box of 1e-300 x
 * 1e300 mm must not ask for 1e600 cells). */
#define CRACK_GRID_MAX 10000
static int grid_rows(int nx, double box_w, double box_h)
{
    double ny = round(nx * (box_h / box_w));
    return !(ny >= 1) ? 1 : ny > CRACK_GRID_MAX ? CRACK_GRID_MAX : (int)ny;
}

/* The density map is bounded by the specimen: at most
 * max(CRACK_CELLS_MIN, CRACK_CELLS_PER_GRAIN N) cells for N grains.  At a
 * packing density near 0.64 that is cells of about half the mean grain
 * diameter in a large specimen (finer cells only split a grain's cracks
 * between empty neighbours), and a 100 x 100 map for any specimen. */
#define CRACK_CELLS_MIN 10000
#define CRACK_CELLS_PER_GRAIN 4

dem_status crack_check_options(const crack_options *o, char *err, size_t errlen)
{
    double nbin = 180.0 / o->angle_bin;
    if (fabs(nbin - round(nbin)) > 1e-9 * nbin) {
        snprintf(err, errlen, "bad value for --angle-bin: %g does not divide 180", o->angle_bin);
        return DEM_EUSAGE;
    }
    return DEM_OK;
}

dem_status crack_check_grid(const crack_data *d, int nx, char *err, size_t errlen)
{
    double W = d->g.box_width, H = d->g.box_height;
    double cap = CRACK_CELLS_PER_GRAIN * (double)d->g.n;
    if (cap < CRACK_CELLS_MIN)
        cap = CRACK_CELLS_MIN;
    double cells = (double)nx * grid_rows(nx, W, H);
    if (cells <= cap)
        return DEM_OK;
    int best = nx; /* the largest allowed --grid, for the message */
    while (best > 1 && (double)best * grid_rows(best, W, H) > cap)
        best = best > 64 && (double)(best / 2) * grid_rows(best / 2, W, H) > cap ? best / 2
                                                                                : best - 1;
    snprintf(err, errlen,
             "--grid %d gives %.0f density cells (%d x %d); at most max(%d, %d per grain) = %.0f "
             "for this specimen of %zu grains (cells of about half a grain diameter): use --grid "
             "%d or less",
             nx, cells, nx, grid_rows(nx, W, H), CRACK_CELLS_MIN, CRACK_CELLS_PER_GRAIN, cap,
             d->g.n, best);
    return DEM_EUSAGE;
}

/* Cell index of coordinate v in [0, size) split into n cells, clamped to
 * 0..n-1 before converting (a point far outside the box is no overflow). */
static long grid_cell(double v, double size, int n)
{
    double k = floor(v / size * n);
    return !(k >= 0) ? 0 : k >= n ? n - 1 : (long)k;
}

void crack_angle_histogram(const double *angle, size_t n, size_t nbin, size_t *count)
{
    memset(count, 0, nbin * sizeof *count);
    double w = 180.0 / (double)nbin;
    for (size_t i = 0; i < n; i++) {
        size_t k = (size_t)(wrap180(angle[i]) / w);
        count[k < nbin ? k : nbin - 1]++;
    }
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

double crack_gini(const double *v, size_t n)
{
    if (!n)
        return -1;
    double *s = xmalloc_array(n, sizeof *s), sum = 0, wsum = 0;
    memcpy(s, v, n * sizeof *s);
    qsort(s, n, sizeof *s, cmp_double);
    for (size_t i = 0; i < n; i++) {
        sum += s[i];
        wsum += (double)(i + 1) * s[i];
    }
    free(s);
    if (!(sum > 0))
        return -1;
    return 2 * wsum / ((double)n * sum) - ((double)n + 1) / (double)n;
}

/* Best strip of width w at direction phi (degrees): most points with
 * |rho - offset| <= w/2, rho = -sin(phi) x + cos(phi) y; ties go to the
 * tightest window (smallest variance of rho). */
typedef struct {
    size_t count;
    double var, offset;
} strip_fit;

static strip_fit best_strip(const double *x, const double *y, size_t n, double phi, double w,
                            double *rho)
{
    double sn = sin(phi * DEG), cs = cos(phi * DEG);
    for (size_t i = 0; i < n; i++)
        rho[i] = -sn * x[i] + cs * y[i];
    qsort(rho, n, sizeof *rho, cmp_double);
    strip_fit best = {0, INFINITY, 0};
    size_t j = 0;
    double s1 = 0, s2 = 0; /* sums over the window [i, j) */
    for (size_t i = 0; i < n; i++) {
        while (j < n && rho[j] - rho[i] <= w) {
            s1 += rho[j];
            s2 += rho[j] * rho[j];
            j++;
        }
        size_t k = j - i;
        double mean = s1 / (double)k;
        double var = s2 / (double)k - mean * mean;
        if (var < 0)
            var = 0;
        if (k > best.count || (k == best.count && var < best.var)) {
            best.count = k;
            best.var = var;
            best.offset = 0.5 * (rho[i] + rho[j - 1]);
        }
        s1 -= rho[i];
        s2 -= rho[i] * rho[i];
    }
    return best;
}

/* Principal direction (degrees) of the points within the strip. */
static int strip_axis(const double *x, const double *y, size_t n, double phi, double offset,
                      double w, double *dir)
{
    double sn = sin(phi * DEG), cs = cos(phi * DEG);
    double mx = 0, my = 0;
    size_t k = 0;
    for (size_t i = 0; i < n; i++)
        if (fabs(-sn * x[i] + cs * y[i] - offset) <= 0.5 * w + 1e-12) {
            mx += x[i];
            my += y[i];
            k++;
        }
    if (k < 3)
        return -1;
    mx /= (double)k;
    my /= (double)k;
    double cxx = 0, cyy = 0, cxy = 0;
    for (size_t i = 0; i < n; i++)
        if (fabs(-sn * x[i] + cs * y[i] - offset) <= 0.5 * w + 1e-12) {
            double dx = x[i] - mx, dy = y[i] - my;
            cxx += dx * dx;
            cyy += dy * dy;
            cxy += dx * dy;
        }
    *dir = wrap180(0.5 * atan2(2 * cxy, cxx - cyy) / DEG);
    return 0;
}

/* Area of the box [0,bw]x[0,bh] between the lines rho = lo and rho = hi. */
static double clip_half(double (*p)[2], int n, double nx, double ny, double c, double sign,
                        double (*out)[2])
{
    /* keep points with sign * (n.p - c) <= 0 */
    int m = 0;
    for (int i = 0; i < n; i++) {
        const double *a = p[i], *b = p[(i + 1) % n];
        double fa = sign * (nx * a[0] + ny * a[1] - c), fb = sign * (nx * b[0] + ny * b[1] - c);
        if (fa <= 0) {
            out[m][0] = a[0];
            out[m][1] = a[1];
            m++;
        }
        if ((fa < 0 && fb > 0) || (fa > 0 && fb < 0)) {
            double t = fa / (fa - fb);
            out[m][0] = a[0] + t * (b[0] - a[0]);
            out[m][1] = a[1] + t * (b[1] - a[1]);
            m++;
        }
    }
    return (double)m;
}

static double strip_area(double bw, double bh, double phi, double lo, double hi)
{
    double p[12][2] = {{0, 0}, {bw, 0}, {bw, bh}, {0, bh}}, q[12][2];
    double nx = -sin(phi * DEG), ny = cos(phi * DEG);
    int n = (int)clip_half(p, 4, nx, ny, hi, 1, q);
    n = (int)clip_half(q, n, nx, ny, lo, -1, p);
    double a = 0;
    for (int i = 0; i < n; i++) {
        const double *u = p[i], *v = p[(i + 1) % n];
        a += u[0] * v[1] - v[0] * u[1];
    }
    return 0.5 * fabs(a);
}

int crack_band_search(const double *x, const double *y, size_t n, double bw, double bh,
                      double w, double step, crack_band *band)
{
    memset(band, 0, sizeof *band);
    band->n_used = n;
    if (n < 2)
        return -1;
    double *rho = xmalloc_array(n, sizeof *rho);
    size_t nstep = (size_t)ceil(180.0 / step - 1e-9);
    strip_fit best = {0, INFINITY, 0};
    double best_phi = 0;
    for (size_t k = 0; k < nstep; k++) { /* Hough-type scan over directions */
        double phi = (double)k * 180.0 / (double)nstep;
        strip_fit f = best_strip(x, y, n, phi, w, rho);
        if (f.count > best.count || (f.count == best.count && f.var < best.var)) {
            best = f;
            best_phi = phi;
        }
    }
    /* The count is flat over a range of directions when the strip is wider
     * than the band, and its maximum is then set by a few background points
     * at the strip's edges.  Refine the direction by the principal axis of
     * the points in the strip (with the strip re-fitted), as long as the
     * strip keeps at least REFINE_KEEP of the scan's count. */
    size_t scan_count = best.count;
    for (int it = 0; it < 10; it++) {
        double dir;
        if (strip_axis(x, y, n, best_phi, best.offset, w, &dir) != 0)
            break;
        strip_fit f = best_strip(x, y, n, dir, w, rho);
        if ((double)f.count < REFINE_KEEP * (double)scan_count)
            break;
        double change = crack_acute_angle(dir, best_phi);
        best = f;
        best_phi = dir;
        if (change < 1e-6)
            break;
    }
    free(rho);
    band->n_in = best.count;
    band->direction = best_phi;
    band->offset = best.offset;
    band->fraction = (double)best.count / (double)n;
    band->area_fraction =
        strip_area(bw, bh, best_phi, best.offset - 0.5 * w, best.offset + 0.5 * w) / (bw * bh);
    band->localization = band->area_fraction < 1
                             ? (band->fraction - band->area_fraction) / (1 - band->area_fraction)
                             : 0;
    return 0;
}

size_t crack_interface_angles(const crack_data *d, double *angle)
{
    size_t n = 0;
    for (size_t k = 0; k < d->b.n; k++)
        if (d->b.b[k] >= 0) {
            size_t a = (size_t)d->b.a[k], b = (size_t)d->b.b[k];
            double axis = atan2(d->g.y[b] - d->g.y[a], d->g.x[b] - d->g.x[a]) / DEG;
            angle[n++] = wrap180(axis + 90); /* the interface plane is normal to the axis */
        }
    return n;
}

/* Onset measures beside the first crack (docs/MODEL-cracks.md): crack
 * initiation, the first event e at which e / bonds >= fraction (every event
 * is one crack: a bond failure or a grain fracture), at or before the peak
 * (undefined when the fraction is reached only after it), and crack damage, the
 * event of the largest volumetric strain (compaction positive) at or before
 * the peak.  Needs r->peak and r->peak_load_factor. */
void crack_onset_measures(const crack_data *d, double fraction, crack_summary *r)
{
    r->onset_fraction = fraction;
    r->bonds = d->b.n;
    r->onset_initiation = r->onset_damage = -1;
    r->onset_initiation_event = r->onset_damage_event = -1;
    if (!d->ne || !(r->peak_load_factor > 0) || r->peak < 0)
        return;
    if (d->b.n > 0 && fraction > 0) {
        double need = fraction * (double)d->b.n;
        for (size_t i = 0; i <= (size_t)r->peak; i++)
            if ((double)(i + 1) >= need * (1 - 1e-12)) {
                r->onset_initiation = d->load_factor[i] / r->peak_load_factor;
                r->onset_initiation_event = (long)d->event[i];
                break;
            }
    }
    size_t best = 0;
    for (size_t i = 1; i <= (size_t)r->peak; i++)
        if (d->volumetric_strain[i] > d->volumetric_strain[best])
            best = i;
    r->onset_damage = d->load_factor[best] / r->peak_load_factor;
    r->onset_damage_event = (long)d->event[best];
}

static void band_kinematics(const crack_data *d, const crack_options *o, size_t first,
                            crack_summary *r);

void crack_analyze(const crack_data *d, const crack_options *o, crack_summary *r)
{
    memset(r, 0, sizeof *r);
    r->peak = -1;
    r->onset_first_crack = r->onset_nonlinear = -1;
    r->onset_nonlinear_event = -1;
    r->density_gini = -1;
    r->box_width = d->g.box_width;
    r->box_height = d->g.box_height;
    for (size_t i = 0; i < d->ne; i++) {
        r->cracks++;
        r->tensile += d->mode[i] == MODE_TENSILE;
        r->shear += d->mode[i] == MODE_SHEAR;
        r->grain += d->mode[i] == MODE_GRAIN;
        if (r->peak < 0 || d->load_factor[i] > r->peak_load_factor) {
            r->peak = (long)i;
            r->peak_load_factor = d->load_factor[i];
            r->peak_event = d->event[i];
        }
    }
    /* load axis: the direction of the larger applied stress at the peak */
    r->load_axis = o->load_axis;
    if (r->load_axis == CRACK_AXIS_AUTO)
        r->load_axis = r->peak >= 0 && fabs(d->lateral_stress[r->peak]) >
                                           fabs(d->axial_stress[r->peak])
                           ? CRACK_AXIS_X
                           : CRACK_AXIS_Y;
    const double *strain = r->load_axis == CRACK_AXIS_X ? d->lateral_strain : d->axial_strain;
    if (d->ne && r->peak_load_factor > 0) {
        r->onset_first_crack = d->load_factor[0] / r->peak_load_factor;
        /* secant stiffness load / strain against its value at the first
         * event (the elastic stiffness: nothing has failed before it) */
        if (strain[0] > 0 && d->load_factor[0] > 0) {
            double s0 = d->load_factor[0] / strain[0];
            for (size_t i = 1; i < d->ne; i++)
                if (strain[i] > 0 && d->load_factor[i] / strain[i] < (1 - o->nonlinear_tol) * s0) {
                    r->onset_nonlinear = d->load_factor[i] / r->peak_load_factor;
                    r->onset_nonlinear_event = (long)d->event[i];
                    break;
                }
        }
    }
    crack_onset_measures(d, o->onset_fraction, r);
    /* fabric of crack planes and of all grain-grain interfaces */
    crack_fabric_of(d->angle, d->ne, &r->crack_fab);
    double *ia = xmalloc_array(d->b.n, sizeof *ia);
    size_t ni = crack_interface_angles(d, ia);
    crack_fabric_of(ia, ni, &r->interface_fab);
    r->interfaces = ni;
    free(ia);
    /* strain bins (Fig. 9b) */
    double lo = 0, hi = 0;
    for (size_t i = 0; i < d->ne; i++) {
        if (d->axial_strain[i] < lo)
            lo = d->axial_strain[i];
        if (d->axial_strain[i] > hi)
            hi = d->axial_strain[i];
    }
    r->strain_bin = o->strain_bin > 0 ? o->strain_bin : (hi - lo) / 20;
    /* density map: Gini coefficient of the cell counts */
    int nx = o->grid_nx;
    int ny = grid_rows(nx, d->g.box_width, d->g.box_height);
    if (d->ne) {
        double *cnt = xcalloc((size_t)nx * (size_t)ny, sizeof *cnt);
        for (size_t i = 0; i < d->ne; i++) {
            long ix = grid_cell(d->x[i], d->g.box_width, nx);
            long iy = grid_cell(d->y[i], d->g.box_height, ny);
            cnt[iy * nx + ix] += 1;
        }
        r->density_gini = crack_gini(cnt, (size_t)nx * (size_t)ny);
        free(cnt);
    }
    /* shear band (Fig. 11) */
    double mean_r = 0;
    for (size_t k = 0; k < d->g.n; k++)
        mean_r += d->g.r[k];
    mean_r = d->g.n ? mean_r / (double)d->g.n : 0;
    r->band_width = o->band_width > 0 ? o->band_width
                    : mean_r > 0      ? 8 * mean_r /* 4 mean grain diameters */
                                      : d->g.box_width / 5;
    size_t first = o->band_from == CRACK_BAND_ALL || r->peak < 0 ? 0 : (size_t)r->peak + 1;
    if (d->ne > first) {
        r->band_ok = crack_band_search(d->x + first, d->y + first, d->ne - first,
                                       d->g.box_width, d->g.box_height, r->band_width,
                                       o->band_step, &r->band) == 0;
    } else {
        r->band.n_used = 0;
    }
    if (r->band_ok)
        r->band_angle = crack_acute_angle(r->band.direction,
                                          r->load_axis == CRACK_AXIS_X ? 0.0 : 90.0);
    band_kinematics(d, o, first, r);
}

/* ---------------------------------------------------------------- output */

static void put_double(FILE *f, const char *key, double v, int defined)
{
    if (defined)
        fprintf(f, "%s\t%.9g\n", key, v);
    else
        fprintf(f, "%s\t\n", key);
}

static void summary_emit(const crack_summary *r, FILE *f)
{
    fprintf(f, "cracks\t%zu\ntensile\t%zu\nshear\t%zu\ngrain\t%zu\n", r->cracks, r->tensile,
            r->shear, r->grain);
    put_double(f, "peak_load_factor", r->peak_load_factor, r->peak >= 0);
    fprintf(f, "peak_event\t%" PRId64 "\n", r->peak_event);
    put_double(f, "onset_first_crack", r->onset_first_crack, r->onset_first_crack >= 0);
    put_double(f, "onset_nonlinear", r->onset_nonlinear, r->onset_nonlinear >= 0);
    fprintf(f, "onset_nonlinear_event\t%ld\n", r->onset_nonlinear_event);
    put_double(f, "crack_anisotropy", r->crack_fab.eigen_ratio, r->crack_fab.eigen_ratio > 0);
    put_double(f, "crack_fabric_a", r->crack_fab.anisotropy, r->crack_fab.n > 0);
    put_double(f, "dominant_crack_angle", r->crack_fab.dominant, r->crack_fab.n > 0);
    fprintf(f, "interfaces\t%zu\n", r->interfaces);
    put_double(f, "interface_anisotropy", r->interface_fab.eigen_ratio,
               r->interface_fab.eigen_ratio > 0);
    put_double(f, "interface_fabric_a", r->interface_fab.anisotropy, r->interface_fab.n > 0);
    put_double(f, "dominant_interface_angle", r->interface_fab.dominant, r->interface_fab.n > 0);
    fprintf(f, "load_axis\t%s\n", r->load_axis == CRACK_AXIS_X ? "x" : "y");
    put_double(f, "band_width", r->band_width, 1);
    fprintf(f, "band_cracks\t%zu\n", r->band.n_used);
    put_double(f, "band_direction", r->band.direction, r->band_ok);
    put_double(f, "band_angle", r->band_angle, r->band_ok);
    put_double(f, "band_fraction", r->band.fraction, r->band_ok);
    put_double(f, "band_area_fraction", r->band.area_fraction, r->band_ok);
    put_double(f, "localization", r->band.localization, r->band_ok);
    put_double(f, "density_gini", r->density_gini, r->density_gini >= 0);
    put_double(f, "strain_bin", r->strain_bin, 1);
    put_double(f, "box_width", r->box_width, 1);
    put_double(f, "box_height", r->box_height, 1);
}

/* The onset measures beyond first crack and nonlinearity: in --stats
 * always, in summary.tsv only with crack_options.onset_tables. */
static void onset_emit(const crack_summary *r, FILE *f)
{
    put_double(f, "onset_fraction", r->onset_fraction, 1);
    fprintf(f, "bonds\t%zu\n", r->bonds);
    put_double(f, "onset_initiation", r->onset_initiation, r->onset_initiation >= 0);
    fprintf(f, "onset_initiation_event\t%ld\n", r->onset_initiation_event);
    put_double(f, "onset_damage", r->onset_damage, r->onset_damage >= 0);
    fprintf(f, "onset_damage_event\t%ld\n", r->onset_damage_event);
}

/* The band's kinematics (docs/MODEL-cracks.md): after every other key in
 * --stats and summary.tsv, so that the keys before stay as they were. */
static void band_emit(const crack_summary *r, FILE *f)
{
    static const char *const side[] = {"bottom", "left", "right", "top"};
    const crack_band_sig *s = &r->sig;
    const crack_band_cross *c = &r->cross;
    const crack_band_motion *m = &r->motion;
    int ok = r->band_ok, tested = s->p_value >= 0, mv = r->motion_frame_from >= 0;
    fprintf(f, "band_trials\t%zu\nband_trials_run\t%zu\nband_seed\t%lu\n", s->trials, s->sets,
            s->seed);
    put_double(f, "band_alpha", r->band_alpha, 1);
    put_double(f, "band_strip_max", (double)s->count, ok);
    put_double(f, "band_p_value", s->p_value, tested);
    put_double(f, "band_significant", s->p_value <= r->band_alpha, tested);
    put_double(f, "band_chord", c->chord, ok && c->ok);
    put_double(f, "band_coverage", c->coverage, ok && c->segments > 0);
    put_double(f, "band_crosses", c->crosses, ok && c->segments > 0);
    if (ok && c->ok)
        fprintf(f, "band_ends\t%s-%s\n", side[c->end_side[0]], side[c->end_side[1]]);
    else
        fprintf(f, "band_ends\t\n");
    fprintf(f, "band_motion_frame_from\t%ld\nband_motion_frame_to\t%ld\n", r->motion_frame_from,
            r->motion_frame_to);
    put_double(f, "band_side_from", m->side_in, mv);
    put_double(f, "band_side_to", m->side_out, mv);
    put_double(f, "band_side_grains_pos", (double)m->n_pos, mv);
    put_double(f, "band_side_grains_neg", (double)m->n_neg, mv);
    put_double(f, "band_slip", m->slip, m->ok);
    put_double(f, "band_opening", m->opening, m->ok);
    put_double(f, "band_slip_ratio", m->slip_ratio, m->ok && m->slip_ratio >= 0);
    fprintf(f, "band_class\t%s\n", r->band_class ? r->band_class : "none");
}

void crack_print_stats(FILE *f, const crack_summary *r)
{
    summary_emit(r, f);
    onset_emit(r, f);
    band_emit(r, f);
    if (f == dem_stats_stream())
        dem_stats_flush();
}

/* First event row at or before the peak with load_rel >= frac, or after
 * the peak with load_rel <= frac. */
static long event_at_fraction(const crack_data *d, const crack_summary *r, double frac, int post)
{
    if (r->peak < 0)
        return -1;
    size_t from = post ? (size_t)r->peak + 1 : 0, to = post ? d->ne : (size_t)r->peak + 1;
    for (size_t i = from; i < to; i++) {
        double rel = d->load_factor[i] / r->peak_load_factor;
        if (post ? rel <= frac : rel >= frac)
            return (long)i;
    }
    return -1;
}

dem_status crack_parse_events(const crack_data *d, const crack_summary *r, const char *list,
                              int64_t **events, char ***tokens, size_t *count, char *err,
                              size_t errlen)
{
    *events = NULL;
    *tokens = NULL;
    *count = 0;
    if (!list || !*list)
        return DEM_OK;
    char *buf = xstrdup(list), *save = NULL;
    int64_t *ev = xcalloc(MAX_SPECIMEN_AT, sizeof *ev);
    char **tok = xcalloc(MAX_SPECIMEN_AT, sizeof *tok);
    int n = 0;
    for (char *t = strtok_r(buf, ",", &save); t; t = strtok_r(NULL, ",", &save)) {
        if (n == MAX_SPECIMEN_AT) {
            snprintf(err, errlen, "--specimen-at: more than %d entries", MAX_SPECIMEN_AT);
            goto fail;
        }
        long row = -2;
        if (strcmp(t, "peak") == 0) {
            row = r->peak;
        } else if (strcmp(t, "last") == 0) {
            row = (long)d->ne - 1;
        } else if (strncmp(t, "pre:", 4) == 0 || strncmp(t, "post:", 5) == 0) {
            int post = t[1] == 'o';
            const char *v = t + (post ? 5 : 4);
            double frac = 0; /* the number rule (dem_parse_double, docs/FORMAT.md) */
            if (dem_parse_double(v, DEM_NUL, &frac) != DEM_NUM_OK || !(frac > 0 && frac <= 1)) {
                snprintf(err, errlen, "--specimen-at: '%s': fraction of the peak must be in (0, 1]",
                         t);
                goto fail;
            }
            row = event_at_fraction(d, r, frac, post);
            if (row < 0) {
                snprintf(err, errlen, "--specimen-at: '%s': no %s-peak event with load %s %g of "
                         "the peak", t, post ? "post" : "pre", post ? "<=" : ">=", frac);
                goto fail;
            }
        } else {
            long long e = 0;
            if (dem_parse_int(t, DEM_NUL, &e) != DEM_NUM_OK) {
                snprintf(err, errlen, "--specimen-at: '%s' is not an event number, peak, last, "
                         "pre:F or post:F", t);
                goto fail;
            }
            if (e == 0) {
                ev[n] = 0;
                tok[n++] = xstrdup(t);
                continue;
            }
            row = event_row(d, e);
            if (row < 0) {
                snprintf(err, errlen, "--specimen-at: event %lld is not in the events section", e);
                goto fail;
            }
        }
        ev[n] = row < 0 ? 0 : d->event[row]; /* no events: the undeformed state */
        tok[n++] = xstrdup(t);
    }
    free(buf);
    *events = ev;
    *tokens = tok;
    *count = (size_t)n;
    return DEM_OK;
fail:
    for (int k = 0; k < n; k++)
        free(tok[k]);
    free(tok);
    free(ev);
    free(buf);
    return DEM_EUSAGE;
}

/* Each table is written to NAME.tmp, registered (lib/tmpfiles.h), and
 * renamed to NAME by crack_commit_tables only once the whole run went well
 * (stdout's close included), so a crack-stats that fails, dies or is
 * interrupted leaves no table that looks finished and no .tmp (curve.tsv,
 * the make target, is written and renamed last). */
typedef struct {
    FILE *f;
    char path[4096], tmp[4100];
} tsv;

static int tsv_open(tsv *t, const char *dir, const char *name, char *err, size_t errlen)
{
    snprintf(t->path, sizeof t->path, "%s/%s", dir, name);
    snprintf(t->tmp, sizeof t->tmp, "%s.tmp", t->path);
    /* registered before it exists, so that a signal between the two
     * cannot leave the .tmp behind */
    if (tmpfiles_add(t->tmp, t->path, err, errlen) != 0)
        return -1;
    t->f = fopen(t->tmp, "w");
    if (!t->f) {
        snprintf(err, errlen, "cannot write %s: %s", t->path, strerror(errno));
        tmpfiles_drop(t->tmp);
        return -1;
    }
    return 0;
}

static int tsv_close(tsv *t, char *err, size_t errlen)
{
    int bad = ferror(t->f);
    if (fclose(t->f) != 0 || bad) {
        snprintf(err, errlen, "error writing %s: %s", t->path, strerror(errno ? errno : EIO));
        tmpfiles_drop(t->tmp);
        return -1;
    }
    return 0; /* renamed by crack_commit_tables */
}

/* A table given up half-written (another write failed first). */
static void tsv_abandon(tsv *t)
{
    fclose(t->f);
    tmpfiles_drop(t->tmp);
}

/* A table cell: a number, or an empty field when undefined. */
static void cell(FILE *f, double v, int defined, int last)
{
    if (defined)
        fprintf(f, "%.9g", v);
    fputc(last ? '\n' : '\t', f);
}

/* Frame row holding the state of event e: the last frame whose event is
 * <= e (optionally only frames with a permeability row), or -1. */
static long frame_for_event(const crack_data *d, int64_t e, int need_perm)
{
    long best = -1;
    for (size_t k = 0; k < d->nf && d->frame_event[k] <= e; k++)
        if (!need_perm || (d->has_perm && d->frame_perm[k] >= 0))
            best = (long)k;
    return best;
}

/* Endpoint of a bond's far side: grain b's centre or the wall point. */
static void bond_far_point(const crack_data *d, size_t k, double *px, double *py)
{
    size_t a = (size_t)d->b.a[k];
    int64_t b = d->b.b[k];
    *px = d->g.x[a];
    *py = d->g.y[a];
    switch (b) {
    case WALL_BOTTOM: *py = 0; break;
    case WALL_TOP: *py = d->g.box_height; break;
    case WALL_LEFT: *px = 0; break;
    case WALL_RIGHT: *px = d->g.box_width; break;
    default:
        *px = d->g.x[b];
        *py = d->g.y[b];
    }
}

static void wall_point(const crack_data *d, int64_t wall, double x, double y, double *px,
                       double *py)
{
    *px = x;
    *py = y;
    switch (wall) {
    case WALL_BOTTOM: *py = 0; break;
    case WALL_TOP: *py = d->g.box_height; break;
    case WALL_LEFT: *px = 0; break;
    default: *px = d->g.box_width; break;
    }
}

static int write_curve(const crack_data *d, const crack_summary *r, int onset, const char *dir,
                       char *err, size_t errlen)
{
    tsv t;
    if (tsv_open(&t, dir, "curve.tsv", err, errlen) != 0)
        return -1;
    FILE *f = t.f;
    fprintf(f, "event\tload_factor\tload_rel\taxial_stress\tlateral_stress\taxial_strain\t"
               "lateral_strain\tvolumetric_strain\tkyy_rel\tkxx_rel\tk_frame\tmode\tcracks\t"
               "tensile\tshear\tgrain%s\n", onset ? "\tcrack_fraction" : "");
    size_t cum[4] = {0, 0, 0, 0};
    for (size_t i = 0; i <= d->ne; i++) {
        int64_t e = i ? d->event[i - 1] : 0;
        long fr = frame_for_event(d, e, 1);
        long pr = fr >= 0 ? d->frame_perm[fr] : -1;
        fprintf(f, "%" PRId64 "\t", e);
        if (i) {
            size_t j = i - 1;
            cum[d->mode[j]]++;
            cell(f, d->load_factor[j], 1, 0);
            cell(f, d->load_factor[j] / r->peak_load_factor, r->peak_load_factor > 0, 0);
            cell(f, d->axial_stress[j], 1, 0);
            cell(f, d->lateral_stress[j], 1, 0);
            cell(f, d->axial_strain[j], 1, 0);
            cell(f, d->lateral_strain[j], 1, 0);
            cell(f, d->volumetric_strain[j], 1, 0);
        } else {
            fprintf(f, "0\t0\t0\t0\t0\t0\t0\t");
        }
        cell(f, pr >= 0 ? d->kyy_rel[pr] : 0, pr >= 0, 0);
        cell(f, pr >= 0 ? d->kxx_rel[pr] : 0, pr >= 0, 0);
        fprintf(f, "%" PRId64 "\t%s\t%zu\t%zu\t%zu\t%zu", pr >= 0 ? d->frame_id[fr] : -1,
                bond_mode_name(i ? d->mode[i - 1] : 0), cum[1] + cum[2] + cum[3], cum[1], cum[2],
                cum[3]);
        if (onset) /* cracks so far over the bonds: the crack initiation measure */
            fprintf(f, "\t%.9g", r->bonds ? (double)(cum[1] + cum[2] + cum[3]) / (double)r->bonds
                                           : 0.0);
        fputc('\n', f);
    }
    return tsv_close(&t, err, errlen);
}

static int write_perm(const crack_data *d, const crack_summary *r, const char *dir, char *err,
                      size_t errlen)
{
    tsv t;
    if (tsv_open(&t, dir, "perm.tsv", err, errlen) != 0)
        return -1;
    FILE *f = t.f;
    fprintf(f, "frame\tevent\tload_factor\tload_rel\taxial_strain\tkyy\tkxx\tkyy_rel\tkxx_rel\t"
               "post_peak\n");
    int64_t peak_event = r->peak >= 0 ? d->event[r->peak] : 0;
    for (size_t k = 0; k < d->nf && d->has_perm; k++) {
        long p = d->frame_perm[k];
        if (p < 0)
            continue;
        fprintf(f, "%" PRId64 "\t%" PRId64 "\t", d->frame_id[k], d->frame_event[k]);
        cell(f, d->frame_load[k], 1, 0);
        cell(f, d->frame_load[k] / r->peak_load_factor, r->peak_load_factor > 0, 0);
        cell(f, d->frame_strain[k], 1, 0);
        cell(f, d->kyy[p], 1, 0);
        cell(f, d->kxx[p], 1, 0);
        cell(f, d->kyy_rel[p], 1, 0);
        cell(f, d->kxx_rel[p], 1, 0);
        fprintf(f, "%d\n", r->peak >= 0 && d->frame_event[k] > peak_event);
    }
    return tsv_close(&t, err, errlen);
}

static int write_counts(const crack_data *d, const crack_summary *r, const char *dir,
                        size_t nbin, double lo, char *err, size_t errlen)
{
    tsv t;
    if (tsv_open(&t, dir, "counts.tsv", err, errlen) != 0)
        return -1;
    FILE *f = t.f;
    fprintf(f, "bin\tstrain_lo\tstrain_hi\tstrain_mid\ttensile\tshear\tgrain\ttotal\tcumulative\n");
    size_t *c = xcalloc(nbin * 4 + 4, sizeof *c);
    double w = r->strain_bin;
    for (size_t i = 0; i < d->ne; i++) {
        long k = w > 0 ? (long)floor((d->axial_strain[i] - lo) / w) : 0;
        k = k < 0 ? 0 : k >= (long)nbin ? (long)nbin - 1 : k;
        c[4 * k + (size_t)d->mode[i]]++;
    }
    size_t cum = 0;
    for (size_t k = 0; k < nbin && d->ne; k++) {
        size_t tot = c[4 * k + 1] + c[4 * k + 2] + c[4 * k + 3];
        cum += tot;
        fprintf(f, "%zu\t%.9g\t%.9g\t%.9g\t%zu\t%zu\t%zu\t%zu\t%zu\n", k, lo + (double)k * w,
                lo + (double)(k + 1) * w, lo + ((double)k + 0.5) * w, c[4 * k + 1], c[4 * k + 2],
                c[4 * k + 3], tot, cum);
    }
    free(c);
    return tsv_close(&t, err, errlen);
}

static int write_rose(const crack_data *d, const crack_options *o, const crack_summary *r,
                      const char *dir, char *err, size_t errlen)
{
    size_t nbin = (size_t)lround(180.0 / o->angle_bin);
    size_t n = d->ne;
    size_t *all = xcalloc(nbin, sizeof *all), *sub[5], *itf = xcalloc(nbin, sizeof *itf);
    double *a = xmalloc((n + d->b.n + 1) * sizeof *a);
    crack_angle_histogram(d->angle, n, nbin, all);
    /* by mode, then pre-peak and post-peak */
    for (int s = 0; s < 5; s++) {
        size_t m = 0;
        for (size_t i = 0; i < n; i++) {
            int take = s < 3 ? d->mode[i] == s + 1
                       : s == 3 ? (long)i <= r->peak
                                : (long)i > r->peak;
            if (take)
                a[m++] = d->angle[i];
        }
        sub[s] = xcalloc(nbin, sizeof *sub[s]);
        crack_angle_histogram(a, m, nbin, sub[s]);
    }
    size_t m = crack_interface_angles(d, a);
    crack_angle_histogram(a, m, nbin, itf);
    free(a);
    tsv t;
    int rc = tsv_open(&t, dir, "rose.tsv", err, errlen);
    if (rc == 0) {
        FILE *f = t.f;
        fprintf(f, "bin\tangle_lo\tangle_hi\tangle_mid\tcracks\tcracks_err\tcracks_frac\t"
                   "cracks_frac_err\ttensile\tshear\tgrain\tprepeak\tpostpeak\tinterfaces\t"
                   "interfaces_err\tinterfaces_frac\tinterfaces_frac_err\n");
        double w = 180.0 / (double)nbin, nc = (double)n, ni = (double)m;
        for (size_t k = 0; k < nbin; k++) {
            fprintf(f, "%zu\t%.9g\t%.9g\t%.9g\t%zu\t", k, k * w, (k + 1) * w, (k + 0.5) * w, all[k]);
            cell(f, sqrt((double)all[k]), 1, 0);
            cell(f, all[k] / nc, n > 0, 0);
            cell(f, sqrt((double)all[k]) / nc, n > 0, 0);
            fprintf(f, "%zu\t%zu\t%zu\t%zu\t%zu\t%zu\t", sub[0][k], sub[1][k], sub[2][k],
                    sub[3][k], sub[4][k], itf[k]);
            cell(f, sqrt((double)itf[k]), 1, 0);
            cell(f, itf[k] / ni, m > 0, 0);
            cell(f, sqrt((double)itf[k]) / ni, m > 0, 1);
        }
        rc = tsv_close(&t, err, errlen);
    }
    for (int s = 0; s < 5; s++)
        free(sub[s]);
    free(all);
    free(itf);
    return rc;
}

static void fabric_row(FILE *f, const char *name, const crack_fabric *fb)
{
    fprintf(f, "%s\t%zu\t", name, fb->n);
    int ok = fb->n > 0;
    cell(f, fb->nxx, ok, 0);
    cell(f, fb->nyy, ok, 0);
    cell(f, fb->nxy, ok, 0);
    cell(f, fb->lambda_max, ok, 0);
    cell(f, fb->lambda_min, ok, 0);
    cell(f, fb->anisotropy, ok, 0);
    cell(f, fb->eigen_ratio, fb->eigen_ratio > 0, 0);
    cell(f, fb->dominant, ok, 1);
}

static int write_fabric(const crack_data *d, const crack_summary *r, const char *dir, char *err,
                        size_t errlen)
{
    tsv t;
    if (tsv_open(&t, dir, "fabric.tsv", err, errlen) != 0)
        return -1;
    FILE *f = t.f;
    fprintf(f, "set\tn\tn_xx\tn_yy\tn_xy\tlambda_max\tlambda_min\tanisotropy\teigen_ratio\t"
               "dominant_angle\n");
    fabric_row(f, "cracks", &r->crack_fab);
    double *a = xmalloc((d->ne + 1) * sizeof *a);
    static const char *const names[] = {"tensile", "shear", "grain", "prepeak", "postpeak"};
    for (int s = 0; s < 5; s++) {
        size_t m = 0;
        for (size_t i = 0; i < d->ne; i++) {
            int take = s < 3 ? d->mode[i] == s + 1
                       : s == 3 ? (long)i <= r->peak
                                : (long)i > r->peak;
            if (take)
                a[m++] = d->angle[i];
        }
        crack_fabric fb;
        crack_fabric_of(a, m, &fb);
        fabric_row(f, names[s], &fb);
    }
    free(a);
    fabric_row(f, "interfaces", &r->interface_fab);
    return tsv_close(&t, err, errlen);
}

static int write_density(const crack_data *d, const crack_options *o, const crack_summary *r,
                         const char *dir, char *err, size_t errlen)
{
    int nx = o->grid_nx;
    int ny = grid_rows(nx, d->g.box_width, d->g.box_height);
    size_t nc = (size_t)nx * (size_t)ny;
    size_t *all = xcalloc(nc, sizeof *all), *post = xcalloc(nc, sizeof *post);
    for (size_t i = 0; i < d->ne; i++) {
        long ix = grid_cell(d->x[i], d->g.box_width, nx);
        long iy = grid_cell(d->y[i], d->g.box_height, ny);
        all[iy * nx + ix]++;
        post[iy * nx + ix] += (long)i > r->peak;
    }
    tsv t;
    int rc = tsv_open(&t, dir, "density.tsv", err, errlen);
    if (rc == 0) {
        double dx = d->g.box_width / nx, dy = d->g.box_height / ny;
        fprintf(t.f, "ix\tiy\tx_lo\tx_hi\ty_lo\ty_hi\tx\ty\tcracks\tpostpeak\tdensity\n");
        for (int iy = 0; iy < ny; iy++)
            for (int ix = 0; ix < nx; ix++) {
                size_t k = (size_t)iy * (size_t)nx + (size_t)ix;
                fprintf(t.f, "%d\t%d\t%.9g\t%.9g\t%.9g\t%.9g\t%.9g\t%.9g\t%zu\t%zu\t%.9g\n", ix,
                        iy, ix * dx, (ix + 1) * dx, iy * dy, (iy + 1) * dy, (ix + 0.5) * dx,
                        (iy + 0.5) * dy, all[k], post[k], all[k] / (dx * dy));
            }
        rc = tsv_close(&t, err, errlen);
    }
    free(all);
    free(post);
    return rc;
}

/* The band's centre line and edges, clipped to the box. */
static int clip_line(double bw, double bh, double phi, double off, double p[2][2])
{
    double ux = cos(phi * DEG), uy = sin(phi * DEG), nx = -uy, ny = ux;
    double cx = off * nx, cy = off * ny; /* a point on the line */
    double t0 = -INFINITY, t1 = INFINITY;
    double o[2] = {cx, cy}, u[2] = {ux, uy}, hi[2] = {bw, bh};
    for (int k = 0; k < 2; k++) {
        if (fabs(u[k]) < 1e-15) {
            if (o[k] < 0 || o[k] > hi[k])
                return -1;
            continue;
        }
        double a = (0 - o[k]) / u[k], b = (hi[k] - o[k]) / u[k];
        if (a > b) {
            double s = a;
            a = b;
            b = s;
        }
        t0 = a > t0 ? a : t0;
        t1 = b < t1 ? b : t1;
    }
    if (t0 > t1)
        return -1;
    p[0][0] = cx + t0 * ux;
    p[0][1] = cy + t0 * uy;
    p[1][0] = cx + t1 * ux;
    p[1][1] = cy + t1 * uy;
    return 0;
}

static int write_band(const crack_data *d, const crack_summary *r, const char *dir, char *err,
                      size_t errlen)
{
    tsv t;
    if (tsv_open(&t, dir, "band.tsv", err, errlen) != 0)
        return -1;
    fprintf(t.f, "line\tx0\ty0\tdx\tdy\n");
    static const char *const names[] = {"centre", "edge_low", "edge_high"};
    for (int k = 0; k < 3 && r->band_ok; k++) {
        double off = r->band.offset + (k == 0 ? 0 : k == 1 ? -0.5 : 0.5) * r->band_width, p[2][2];
        if (clip_line(d->g.box_width, d->g.box_height, r->band.direction, off, p) != 0)
            continue;
        fprintf(t.f, "%s\t%.9g\t%.9g\t%.9g\t%.9g\n", names[k], p[0][0], p[0][1],
                p[1][0] - p[0][0], p[1][1] - p[0][1]);
    }
    return tsv_close(&t, err, errlen);
}

static int write_bonds(const crack_data *d, const char *dir, char *err, size_t errlen)
{
    tsv t;
    if (tsv_open(&t, dir, "bonds.tsv", err, errlen) != 0)
        return -1;
    const int64_t *ev = d->bond_failed_event;
    const int *mode = d->bond_failed_mode;
    fprintf(t.f, "id\ta\tb\tkind\tx0\ty0\tdx\tdy\twidth\tlength\tgap\tinterface_angle\t"
                 "failed_event\tfailed_mode\n");
    for (size_t k = 0; k < d->b.n; k++) {
        size_t a = (size_t)d->b.a[k];
        double px, py;
        bond_far_point(d, k, &px, &py);
        double dx = px - d->g.x[a], dy = py - d->g.y[a];
        fprintf(t.f, "%zu\t%" PRId64 "\t%" PRId64 "\t%s\t%.9g\t%.9g\t%.9g\t%.9g\t%.9g\t%.9g\t%.9g\t"
                     "%.9g\t%" PRId64 "\t%s\n",
                k, d->b.a[k], d->b.b[k], d->b.b[k] >= 0 ? "grain" : "wall", d->g.x[a], d->g.y[a],
                dx, dy, d->b.width[k], d->b.length[k], d->b.gap[k],
                wrap180(atan2(dy, dx) / DEG + 90), ev[k], bond_mode_name(mode[k]));
    }
    return tsv_close(&t, err, errlen);
}

static int write_pore_tables(const crack_data *d, const char *dir, char *err, size_t errlen)
{
    tsv t;
    if (tsv_open(&t, dir, "pores.tsv", err, errlen) != 0)
        return -1;
    fprintf(t.f, "id\tx\ty\tarea\n");
    for (size_t k = 0; k < d->npore; k++)
        fprintf(t.f, "%zu\t%.9g\t%.9g\t%.9g\n", k, d->pore_x[k], d->pore_y[k], d->pore_area[k]);
    if (tsv_close(&t, err, errlen) != 0 || tsv_open(&t, dir, "conduits.tsv", err, errlen) != 0)
        return -1;
    fprintf(t.f, "id\tbond\tpore_a\tpore_b\tkind\tx0\ty0\tdx\tdy\tradius\tlength\tconductance\n");
    for (size_t k = 0; k < d->ncond; k++) {
        size_t a = (size_t)d->cond_a[k];
        int64_t b = d->cond_b[k];
        double px, py;
        if (b >= 0) {
            px = d->pore_x[b];
            py = d->pore_y[b];
        } else {
            wall_point(d, b, d->pore_x[a], d->pore_y[a], &px, &py);
        }
        double r = d->cond_radius[k], l = d->cond_length[k];
        fprintf(t.f, "%zu\t%" PRId64 "\t%zu\t%" PRId64 "\t%s\t%.9g\t%.9g\t%.9g\t%.9g\t%.9g\t%.9g\t"
                     "%.9g\n",
                k, d->cond_bond[k], a, b, b >= 0 ? "internal" : "boundary", d->pore_x[a],
                d->pore_y[a], px - d->pore_x[a], py - d->pore_y[a], r, l,
                pore_conductance(r, l) /* Eq. 4: pi r^4 / (8 mu l), the flow's */);
    }
    return tsv_close(&t, err, errlen);
}

static int write_specimen(const crack_data *d, const crack_summary *r, const char *dir,
                          const int64_t *at, char *const *tokens, size_t nat, char *err,
                          size_t errlen)
{
    tsv idx;
    if (tsv_open(&idx, dir, "specimen_index.tsv", err, errlen) != 0)
        return -1;
    fprintf(idx.f, "name\tevent\tframe\tload_rel\taxial_strain\tcracks\tgrains_file\tcracks_file\n");
    for (size_t s = 0; s < nat; s++) {
        int64_t e = at[s];
        long row = e ? event_row(d, e) : -1;
        long fr = frame_for_event(d, e, 0);
        if (fr >= 0 && !d->has_disp)
            fr = -1;
        char gname[64], cname[64];
        snprintf(gname, sizeof gname, "grains_at_%" PRId64 ".tsv", e);
        snprintf(cname, sizeof cname, "cracks_at_%" PRId64 ".tsv", e);
        fprintf(idx.f, "%s\t%" PRId64 "\t%" PRId64 "\t", tokens[s], e,
                fr >= 0 ? d->frame_id[fr] : -1);
        cell(idx.f, row >= 0 ? d->load_factor[row] / r->peak_load_factor : 0,
             row < 0 || r->peak_load_factor > 0, 0);
        cell(idx.f, row >= 0 ? d->axial_strain[row] : 0, 1, 0);
        fprintf(idx.f, "%ld\t%s\t%s\n", row + 1, gname, cname);
        /* grains: broken when fractured at or before e */
        tsv t;
        if (tsv_open(&t, dir, gname, err, errlen) != 0)
            goto fail;
        char *broken = xcalloc(d->g.n + 1, 1);
        for (long i = 0; i <= row; i++)
            if (d->mode[i] == MODE_GRAIN)
                broken[d->element[i]] = 1;
        fprintf(t.f, "id\tx\ty\tr\tux\tuy\trot\tbroken\n");
        for (size_t k = 0; k < d->g.n; k++) {
            size_t c = fr >= 0 ? (size_t)fr * d->g.n + k : 0;
            fprintf(t.f, "%zu\t%.9g\t%.9g\t%.9g\t%.9g\t%.9g\t%.9g\t%d\n", k, d->g.x[k], d->g.y[k],
                    d->g.r[k], fr >= 0 ? d->ux[c] : 0, fr >= 0 ? d->uy[c] : 0,
                    fr >= 0 ? d->rot[c] : 0, broken[k]);
        }
        free(broken);
        if (tsv_close(&t, err, errlen) != 0 || tsv_open(&t, dir, cname, err, errlen) != 0)
            goto fail;
        /* cracks up to e: a segment along the crack plane, as long as the
         * bond width (bond cracks) or the grain diameter (grain fracture) */
        fprintf(t.f, "event\tmode\tmode_name\telement\tx\ty\tangle\tlength\tx0\ty0\tdx\tdy\t"
                     "post_peak\n");
        for (long i = 0; i <= row; i++) {
            double len = d->mode[i] == MODE_GRAIN ? 2 * d->g.r[d->element[i]]
                                                   : d->b.width[d->element[i]];
            double ux = cos(d->angle[i] * DEG) * len, uy = sin(d->angle[i] * DEG) * len;
            fprintf(t.f, "%" PRId64 "\t%d\t%s\t%" PRId64 "\t%.9g\t%.9g\t%.9g\t%.9g\t%.9g\t%.9g\t"
                         "%.9g\t%.9g\t%d\n",
                    d->event[i], d->mode[i], bond_mode_name(d->mode[i]), d->element[i], d->x[i],
                    d->y[i], d->angle[i], len, d->x[i] - 0.5 * ux, d->y[i] - 0.5 * uy, ux, uy,
                    i > r->peak);
        }
        if (tsv_close(&t, err, errlen) != 0)
            goto fail;
    }
    return tsv_close(&idx, err, errlen);
fail:
    tsv_abandon(&idx);
    return -1;
}

static int write_summary(const crack_summary *r, int onset, const char *dir, char *err,
                         size_t errlen)
{
    tsv t;
    if (tsv_open(&t, dir, "summary.tsv", err, errlen) != 0)
        return -1;
    fprintf(t.f, "key\tvalue\n");
    summary_emit(r, t.f);
    if (onset)
        onset_emit(r, t.f);
    band_emit(r, t.f);
    return tsv_close(&t, err, errlen);
}

dem_status crack_write_tables(const crack_data *d, const crack_options *o, const crack_summary *r,
                              const char *dir, const int64_t *at, char *const *tokens, size_t nat,
                              char *err, size_t errlen)
{
    /* check sizes before writing anything */
    double lo = 0, hi = 0;
    for (size_t i = 0; i < d->ne; i++) {
        lo = d->axial_strain[i] < lo ? d->axial_strain[i] : lo;
        hi = d->axial_strain[i] > hi ? d->axial_strain[i] : hi;
    }
    double nb = r->strain_bin > 0 ? ceil((hi - lo) / r->strain_bin) : 1;
    if (!(nb >= 1)) /* also NaN: an infinite strain range over an infinite bin */
        nb = 1;
    if (nb > MAX_STRAIN_BINS) {
        snprintf(err, errlen, "bad value for --strain-bin: %g gives %.3g intervals over the "
                 "strain range %g (at most %d)", r->strain_bin, nb, hi - lo, MAX_STRAIN_BINS);
        return DEM_EUSAGE;
    }
    if (mkdir(dir, 0777) != 0 && errno != EEXIST) {
        snprintf(err, errlen, "cannot create folder %s: %s", dir, strerror(errno));
        return DEM_EDATA;
    }
    /* curve.tsv last: it is the experiment's make target, so it exists only
     * when every other table is complete */
    if (write_perm(d, r, dir, err, errlen) != 0 ||
        write_counts(d, r, dir, (size_t)nb, lo, err, errlen) != 0 ||
        write_rose(d, o, r, dir, err, errlen) != 0 || write_fabric(d, r, dir, err, errlen) != 0 ||
        write_density(d, o, r, dir, err, errlen) != 0 || write_band(d, r, dir, err, errlen) != 0 ||
        write_bonds(d, dir, err, errlen) != 0 || write_pore_tables(d, dir, err, errlen) != 0 ||
        write_specimen(d, r, dir, at, tokens, nat, err, errlen) != 0 ||
        write_summary(r, o->onset_tables, dir, err, errlen) != 0 ||
        write_curve(d, r, o->onset_tables, dir, err, errlen) != 0)
        return DEM_EDATA;
    return DEM_OK;
}

dem_status crack_commit_tables(char *err, size_t errlen)
{
    return tmpfiles_commit(err, errlen);
}

/* ------------------------------------------------- the band's kinematics */

/* The side strips of the motion lie from max(3 D, w / 2) to 3 D beyond
 * that from the band's centre line (D the mean grain diameter, w the band
 * width): 3-6 D with the default w = 4 D, always outside the band. */
#define BAND_SIDE_IN_D 3.0
#define BAND_SIDE_SPAN_D 3.0
/* Cap on the chord's segments (a --band-width far below a grain). */
#define BAND_MAX_SEGMENTS 100000

int crack_band_motion_of(const grain_set *g, const double *ux0, const double *uy0,
                         const double *ux1, const double *uy1, double direction, double offset,
                         double side_in, double side_out, crack_band_motion *m)
{
    memset(m, 0, sizeof *m);
    m->side_in = side_in;
    m->side_out = side_out;
    m->slip_ratio = -1;
    double sn = sin(direction * DEG), cs = cos(direction * DEG);
    double sum[2][2] = {{0, 0}, {0, 0}}; /* [side + / -][x, y] */
    for (size_t k = 0; k < g->n; k++) {
        double s = -sn * g->x[k] + cs * g->y[k] - offset, a = fabs(s);
        if (!(a >= side_in && a <= side_out))
            continue;
        int side = s < 0;
        sum[side][0] += ux1[k] - ux0[k];
        sum[side][1] += uy1[k] - uy0[k];
        if (side)
            m->n_neg++;
        else
            m->n_pos++;
    }
    if (!m->n_pos || !m->n_neg)
        return -1;
    double np = (double)m->n_pos, nn = (double)m->n_neg;
    double dx = sum[0][0] / np - sum[1][0] / nn, dy = sum[0][1] / np - sum[1][1] / nn;
    m->slip = cs * dx + sn * dy;
    m->opening = -sn * dx + cs * dy;
    m->ok = 1;
    double as = fabs(m->slip), ao = fabs(m->opening);
    m->slip_ratio = ao > 0 ? as / ao : as > 0 ? INFINITY : -1;
    return 0;
}

/* Most values of the sorted r[0..n) within a window of width w (the
 * count of best_strip). */
static size_t window_max(const double *r, size_t n, double w)
{
    size_t best = 0, j = 0;
    for (size_t i = 0; i < n; i++) {
        while (j < n && r[j] - r[i] <= w)
            j++;
        size_t c = j > i ? j - i : 0; /* j may lag only if a difference is NaN */
        best = c > best ? c : best;
    }
    return best;
}

/* Sort a short run by insertion, a long one by qsort. */
static void sort_run(double *v, size_t n)
{
    if (n > 32) {
        qsort(v, n, sizeof *v, cmp_double);
        return;
    }
    for (size_t i = 1; i < n; i++) {
        double t = v[i];
        size_t j = i;
        for (; j > 0 && v[j - 1] > t; j--)
            v[j] = v[j - 1];
        v[j] = t;
    }
}

/* Largest count of points in a strip of width w over the directions 0, 1,
 * .., 179 degrees.  rho and tmp hold n values, bin 4 n + 2.  The values
 * rho = -sin(phi) x + cos(phi) y are binned in cells of width w and sorted
 * cell by cell (a bucket sort; a plain sort when the cells would be too
 * many).  With stop_at > 0 only whether some direction reaches stop_at is
 * asked (the result is >= stop_at exactly when one does): a strip of width
 * w lies in two neighbouring cells, so a direction whose largest pair of
 * neighbouring cells holds fewer is not counted, and the scan stops at the
 * first direction that reaches it. */
static size_t strip_max_count(const double *x, const double *y, size_t n, double w, double *rho,
                              double *tmp, size_t *bin, size_t stop_at)
{
    size_t best = 0, nstep = (size_t)lround(180.0 / CRACK_BAND_SIG_STEP), nbin_max = 4 * n + 2;
    for (size_t k = 0; k < nstep && !(stop_at && best >= stop_at); k++) {
        double phi = (double)k * CRACK_BAND_SIG_STEP;
        double sn = sin(phi * DEG), cs = cos(phi * DEG), lo = INFINITY, hi = -INFINITY;
        for (size_t i = 0; i < n; i++) {
            rho[i] = -sn * x[i] + cs * y[i];
            lo = rho[i] < lo ? rho[i] : lo;
            hi = rho[i] > hi ? rho[i] : hi;
        }
        double cells = floor((hi - lo) / w) + 2;
        if (!(cells <= (double)nbin_max)) {
            qsort(rho, n, sizeof *rho, cmp_double);
            size_t c = window_max(rho, n, w);
            best = c > best ? c : best;
            continue;
        }
        size_t nb = (size_t)cells, bound = 0;
        memset(bin, 0, nb * sizeof *bin);
#define CELL_OF(v) ((size_t)(((v) - lo) / w) < nb ? (size_t)(((v) - lo) / w) : nb - 1)
        for (size_t i = 0; i < n; i++)
            bin[CELL_OF(rho[i])]++;
        for (size_t j = 0; j + 1 < nb; j++)
            bound = bin[j] + bin[j + 1] > bound ? bin[j] + bin[j + 1] : bound;
        if (stop_at && bound < stop_at)
            continue;
        for (size_t j = 0, acc = 0; j < nb; j++) { /* counts -> starts */
            size_t c = bin[j];
            bin[j] = acc;
            acc += c;
        }
        for (size_t i = 0; i < n; i++) /* bin[j] becomes the end of cell j */
            tmp[bin[CELL_OF(rho[i])]++] = rho[i];
#undef CELL_OF
        for (size_t j = 0; j < nb; j++)
            sort_run(tmp + (j ? bin[j - 1] : 0), bin[j] - (j ? bin[j - 1] : 0));
        size_t c = window_max(tmp, n, w);
        best = c > best ? c : best;
    }
    return best;
}

void crack_band_significance(const double *x, const double *y, size_t n, double bw, double bh,
                             double width, size_t trials, unsigned long seed, crack_band_sig *s)
{
    memset(s, 0, sizeof *s);
    s->trials = trials;
    s->seed = seed;
    s->p_value = -1;
    if (n < 2)
        return;
    double *rho = xmalloc_array(n, sizeof *rho);
    double *tmp = xmalloc_array(n, sizeof *tmp);
    size_t *bin = xmalloc_array(4 * n + 2, sizeof *bin);
    s->count = strip_max_count(x, y, n, width, rho, tmp, bin, 0);
    if (trials) {
        double *rx = xmalloc_array(n, sizeof *rx), *ry = xmalloc_array(n, sizeof *ry);
        gsl_rng *g = gsl_rng_alloc(gsl_rng_mt19937);
        if (!g)
            die(1, "out of memory (GSL random number generator)");
        gsl_rng_set(g, seed);
        while (s->sets < trials && s->exceed < CRACK_BAND_SIG_STOP) {
            /* the points first, then the scan: its early stop draws no number */
            for (size_t i = 0; i < n; i++) {
                rx[i] = bw * gsl_rng_uniform(g);
                ry[i] = bh * gsl_rng_uniform(g);
            }
            s->exceed += strip_max_count(rx, ry, n, width, rho, tmp, bin, s->count) >= s->count;
            s->sets++;
        }
        gsl_rng_free(g);
        free(rx);
        free(ry);
        /* Besag & Clifford's sequential p-value when stopped early */
        s->p_value = s->exceed == CRACK_BAND_SIG_STOP && s->sets < trials
                         ? (double)CRACK_BAND_SIG_STOP / (double)s->sets
                         : (1.0 + (double)s->exceed) / (1.0 + (double)trials);
    }
    free(bin);
    free(tmp);
    free(rho);
}

/* The side of the box a point of its boundary lies on (the nearest). */
static int box_side(double bw, double bh, const double *p)
{
    double dist[4] = {fabs(p[1]), fabs(p[0]), fabs(p[0] - bw), fabs(p[1] - bh)};
    int best = 0;
    for (int k = 1; k < 4; k++)
        if (dist[k] < dist[best])
            best = k;
    return best;
}

void crack_band_crossing(const double *x, const double *y, size_t n, double bw, double bh,
                         double direction, double offset, double width, crack_band_cross *c)
{
    memset(c, 0, sizeof *c);
    c->end_side[0] = c->end_side[1] = -1;
    double p[2][2];
    if (clip_line(bw, bh, direction, offset, p) != 0)
        return;
    c->ok = 1;
    int s0 = box_side(bw, bh, p[0]), s1 = box_side(bw, bh, p[1]);
    c->end_side[0] = s0 < s1 ? s0 : s1;
    c->end_side[1] = s0 < s1 ? s1 : s0;
    double ux = cos(direction * DEG), uy = sin(direction * DEG);
    c->chord = hypot(p[1][0] - p[0][0], p[1][1] - p[0][1]);
    if (!(c->chord > 0) || !(width > 0))
        return;
    double m = round(c->chord / width);
    c->segments = m < 1 ? 1 : m > BAND_MAX_SEGMENTS ? BAND_MAX_SEGMENTS : (size_t)m;
    char *hit = xcalloc(c->segments, 1);
    for (size_t i = 0; i < n; i++) {
        if (!(fabs(-uy * x[i] + ux * y[i] - offset) <= 0.5 * width + 1e-12))
            continue;
        double t = ((x[i] - p[0][0]) * ux + (y[i] - p[0][1]) * uy) / c->chord;
        double k = floor(t * (double)c->segments);
        size_t j = !(k >= 0) ? 0 : k >= (double)c->segments ? c->segments - 1 : (size_t)k;
        c->covered += !hit[j];
        hit[j] = 1;
    }
    free(hit);
    c->coverage = (double)c->covered / (double)c->segments;
    c->crosses = c->coverage >= CRACK_BAND_COVER_MIN;
}

const char *crack_band_class(int band_ok, double p_value, double alpha, double angle,
                             double slip_ratio, int crosses)
{
    if (!band_ok || (p_value >= 0 && !(p_value <= alpha)))
        return "none";
    if (angle < CRACK_SPLIT_ANGLE || (slip_ratio >= 0 && slip_ratio < 1))
        return "split";
    if (slip_ratio < 0)
        return "undetermined";
    return crosses ? "band" : "partial";
}

/* Significance, crossing and motion of the band found by crack_analyze in
 * the cracks first.. (docs/MODEL-cracks.md "The band's kinematics"). */
static void band_kinematics(const crack_data *d, const crack_options *o, size_t first,
                            crack_summary *r)
{
    r->motion_frame_from = r->motion_frame_to = -1;
    memset(&r->motion, 0, sizeof r->motion);
    r->motion.slip_ratio = -1;
    memset(&r->sig, 0, sizeof r->sig);
    r->sig.trials = (size_t)o->band_trials;
    r->sig.seed = (unsigned long)o->band_seed;
    r->sig.p_value = -1;
    r->band_alpha = o->band_alpha;
    memset(&r->cross, 0, sizeof r->cross);
    r->cross.end_side[0] = r->cross.end_side[1] = -1;
    r->band_class = "none";
    if (!r->band_ok)
        return;
    double W = d->g.box_width, H = d->g.box_height, w = r->band_width;
    const double *x = d->x + first, *y = d->y + first;
    size_t n = d->ne - first;
    crack_band_significance(x, y, n, W, H, w, (size_t)o->band_trials,
                            (unsigned long)o->band_seed, &r->sig);
    crack_band_crossing(x, y, n, W, H, r->band.direction, r->band.offset, w, &r->cross);
    /* the motion from the frame of the peak (all cracks: the undeformed
     * frame 0) to the last frame */
    long f0 = o->band_from == CRACK_BAND_ALL || r->peak < 0 ? 0
                                                            : frame_for_event(d, r->peak_event, 0);
    long f1 = (long)d->nf - 1;
    if (d->has_disp && f0 >= 0 && f1 > f0) {
        double mean_r = 0;
        for (size_t k = 0; k < d->g.n; k++)
            mean_r += d->g.r[k];
        double D = d->g.n ? 2 * mean_r / (double)d->g.n : 0;
        if (!(D > 0))
            D = w / 4;
        double in = fmax(BAND_SIDE_IN_D * D, 0.5 * w), out = in + BAND_SIDE_SPAN_D * D;
        size_t ng = d->g.n, a = (size_t)f0 * ng, b = (size_t)f1 * ng;
        crack_band_motion_of(&d->g, d->ux + a, d->uy + a, d->ux + b, d->uy + b,
                             r->band.direction, r->band.offset, in, out, &r->motion);
        r->motion_frame_from = (long)d->frame_id[f0];
        r->motion_frame_to = (long)d->frame_id[f1];
    }
    r->band_class = crack_band_class(1, r->sig.p_value, o->band_alpha, r->band_angle,
                                     r->motion.ok ? r->motion.slip_ratio : -1,
                                     r->cross.crosses);
}
