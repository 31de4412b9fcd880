/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The shear band of the crack statistics (cracks.h; the paper's Fig. 11):
 * the strip of the post-peak cracks found by a scan over directions
 * (crack_band_search), its Monte-Carlo significance against uniform
 * cracks, how far it crosses the specimen, the slip and opening of the
 * grains on its two sides, and the class these give (band, partial, split,
 * none).  Part of the crack-statistics module: crack_analyze (cracks.c)
 * calls it, the tables (cracks_tables.c) print it.  Definitions in
 * docs/MODEL-cracks.md "The band's kinematics". */
#include "cracks.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_rng.h>

#include "cracks_internal.h"
#include "util.h"

/* Band refinement keeps at least this fraction of the scan's count. */
#define REFINE_KEEP 0.9

/* ------------------------------------------------------ the band search */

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
    qsort(rho, n, sizeof *rho, crack_cmp_double);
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
    *dir = crack_wrap180(0.5 * atan2(2 * cxy, cxx - cyy) / DEG);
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

/* The band's centre line and edges, clipped to the box. */
int crack_clip_line(double bw, double bh, double phi, double off, double p[2][2])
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
        qsort(v, n, sizeof *v, crack_cmp_double);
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
            qsort(rho, n, sizeof *rho, crack_cmp_double);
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
    if (crack_clip_line(bw, bh, direction, offset, p) != 0)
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
void crack_band_kinematics(const crack_data *d, const crack_options *o, size_t first,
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
                                                            : crack_frame_for_event(d, r->peak_event, 0);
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
