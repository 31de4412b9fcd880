/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Unit tests of the crack statistics (lib/cracks.c): fabric tensor and
 * histograms on angle sets with known answers, the Gini coefficient, the
 * orientation histogram of an isotropic random bond set (flat within its
 * statistical error, chi-square), the shear-band search on synthetic
 * bands at 30 and 60 degrees to the vertical (found within 3 degrees), and
 * the band's kinematics (docs/MODEL-cracks.md): slip and opening of a
 * rigid-block motion across a band of cracks at 30 degrees to the load,
 * band or split, the Monte-Carlo significance and the crossing. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "cracks.h"
#include "unit.h"
#include "util.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* Deterministic uniform numbers in [0, 1) (xorshift64*). */
static uint64_t rng_state = 88172645463325252ULL;
static double urand(void)
{
    rng_state ^= rng_state >> 12;
    rng_state ^= rng_state << 25;
    rng_state ^= rng_state >> 27;
    return (double)((rng_state * 2685821657736338717ULL) >> 11) / 9007199254740992.0;
}

static void test_fabric(void)
{
    crack_fabric f;
    double same[5] = {30, 30, 30, 30, 30};
    crack_fabric_of(same, 5, &f);
    CHECK(fabs(f.dominant - 30) < 1e-9, "parallel planes at 30: dominant %.12g", f.dominant);
    CHECK(fabs(f.anisotropy - 1) < 1e-12, "parallel planes: anisotropy %.12g = 1", f.anisotropy);
    CHECK(f.eigen_ratio < 0, "parallel planes: eigenvalue ratio undefined (%g)", f.eigen_ratio);
    double even[18];
    for (int k = 0; k < 18; k++)
        even[k] = 10.0 * k + 5;
    crack_fabric_of(even, 18, &f);
    CHECK(fabs(f.anisotropy) < 1e-12, "evenly spread planes: anisotropy %.3g = 0", f.anisotropy);
    CHECK(fabs(f.eigen_ratio - 1) < 1e-12, "evenly spread planes: eigenvalue ratio %.15g = 1",
          f.eigen_ratio);
    CHECK(fabs(f.lambda_max + f.lambda_min - 1) < 1e-14, "trace of N is 1");
    /* two planes 0 and 90 three times as often as 0: N = diag(1/4, 3/4) */
    double two[4] = {0, 90, 90, 90};
    crack_fabric_of(two, 4, &f);
    CHECK_REL(f.lambda_max, 0.75, 1e-12, "lambda_max of {0, 90, 90, 90}");
    CHECK_REL(f.eigen_ratio, 3.0, 1e-12, "eigenvalue ratio of {0, 90, 90, 90}");
    CHECK(fabs(f.dominant - 90) < 1e-9, "dominant of {0, 90, 90, 90}: %.12g", f.dominant);
    /* wrap-around: 175 and 5 average to 0, not 90 */
    double wrap[2] = {175, 5};
    crack_fabric_of(wrap, 2, &f);
    CHECK(crack_acute_angle(f.dominant, 0) < 1e-9, "dominant of {175, 5} is 0: %.12g",
          f.dominant);
    CHECK(fabs(crack_acute_angle(170, 10) - 20) < 1e-12, "acute angle 170/10 is 20");
    CHECK(fabs(crack_acute_angle(30, 90) - 60) < 1e-12, "acute angle 30/90 is 60");
}

static void test_histogram(void)
{
    double a[7] = {0, 9.999, 10, 95, 179.999, 180 - 1e-12, 45};
    size_t c[18];
    crack_angle_histogram(a, 7, 18, c);
    CHECK(c[0] == 3, "bin 0-10 holds 0, 9.999 and 180-1e-12 (= 0): %zu", c[0]);
    CHECK(c[1] == 1 && c[9] == 1 && c[17] == 1 && c[4] == 1, "bins 1, 4, 9, 17 hold one each");
    size_t tot = 0;
    for (int k = 0; k < 18; k++)
        tot += c[k];
    CHECK(tot == 7, "histogram total %zu = 7", tot);
}

static void test_gini(void)
{
    double eq[10], one[10] = {0};
    for (int k = 0; k < 10; k++)
        eq[k] = 3;
    one[4] = 7;
    CHECK(fabs(crack_gini(eq, 10)) < 1e-12, "Gini of equal cells is 0");
    CHECK_REL(crack_gini(one, 10), 0.9, 1e-12, "Gini of one occupied cell of 10 is (n-1)/n");
    double z[3] = {0, 0, 0};
    CHECK(crack_gini(z, 3) < 0, "Gini of empty cells is undefined");
}

/* Random sequential addition of non-overlapping grains, bonds between
 * grains closer than a gap cutoff: an isotropic bond set. */
static void random_specimen(crack_data *d, double bw, double bh, size_t ngrain, double gap_cut)
{
    memset(d, 0, sizeof *d);
    grain_set_alloc(&d->g, ngrain);
    d->g.box_width = bw;
    d->g.box_height = bh;
    size_t n = 0;
    for (long tries = 0; n < ngrain && tries < 2000000; tries++) {
        double r = 0.2 + 0.1 * urand();
        double x = r + (bw - 2 * r) * urand(), y = r + (bh - 2 * r) * urand();
        int ok = 1;
        for (size_t k = 0; k < n && ok; k++) {
            double dx = x - d->g.x[k], dy = y - d->g.y[k];
            ok = dx * dx + dy * dy >= (r + d->g.r[k]) * (r + d->g.r[k]);
        }
        if (ok) {
            d->g.x[n] = x;
            d->g.y[n] = y;
            d->g.r[n] = r;
            n++;
        }
    }
    d->g.n = n;
    size_t m = 0, cap = 8 * n;
    bond_set_alloc(&d->b, cap);
    for (size_t a = 0; a < n; a++)
        for (size_t b = a + 1; b < n && m < cap; b++) {
            double dx = d->g.x[b] - d->g.x[a], dy = d->g.y[b] - d->g.y[a];
            double gap = sqrt(dx * dx + dy * dy) - d->g.r[a] - d->g.r[b];
            if (gap < gap_cut) {
                d->b.a[m] = (int64_t)a;
                d->b.b[m] = (int64_t)b;
                d->b.width[m] = 0.1;
                d->b.length[m] = gap > 0.01 ? gap : 0.01;
                d->b.gap[m] = gap;
                m++;
            }
        }
    d->b.n = m;
}

/* chi-square of a histogram against a flat one; worst |n - mean| / sqrt(mean) */
static double chi_square(const size_t *c, size_t nbin, size_t total, double *worst_sigma)
{
    double mean = (double)total / (double)nbin, chi = 0;
    *worst_sigma = 0;
    for (size_t k = 0; k < nbin; k++) {
        double z = ((double)c[k] - mean) / sqrt(mean);
        chi += z * z;
        if (fabs(z) > *worst_sigma)
            *worst_sigma = fabs(z);
    }
    return chi;
}

static void test_isotropic_interfaces(void)
{
    crack_data d;
    random_specimen(&d, 20, 40, 2600, 0.08);
    double *a = xmalloc((d.b.n + 1) * sizeof *a);
    size_t ni = crack_interface_angles(&d, a);
    size_t c[18];
    crack_angle_histogram(a, ni, 18, c);
    double worst, chi = chi_square(c, 18, ni, &worst);
    CHECK(ni > 2500, "random specimen: %zu grains, %zu interfaces (> 2500)", d.g.n, ni);
    /* 17 degrees of freedom: P(chi2 > 40.79) = 0.001 */
    CHECK(chi < 40.79, "isotropic interfaces: chi-square %.2f < 40.79 (17 dof, p = 0.001)", chi);
    CHECK(worst < 4, "isotropic interfaces: every 10-degree bin within 4 sigma (worst %.2f)",
          worst);
    crack_fabric f;
    crack_fabric_of(a, ni, &f);
    /* for n isotropic planes, the anisotropy 2|N - I/2| is ~ 1/sqrt(n) */
    CHECK(f.anisotropy < 4 / sqrt((double)ni),
          "isotropic interfaces: fabric anisotropy %.4f < 4/sqrt(n) = %.4f", f.anisotropy,
          4 / sqrt((double)ni));
    free(a);
    crack_data_free(&d);

    /* negative control: a square lattice has interfaces only at 0 and 90 */
    memset(&d, 0, sizeof d);
    size_t nx = 40, ny = 80;
    grain_set_alloc(&d.g, nx * ny);
    d.g.box_width = 20;
    d.g.box_height = 40;
    for (size_t j = 0; j < ny; j++)
        for (size_t i = 0; i < nx; i++) {
            d.g.x[j * nx + i] = 0.25 + 0.5 * (double)i;
            d.g.y[j * nx + i] = 0.25 + 0.5 * (double)j;
            d.g.r[j * nx + i] = 0.24;
        }
    bond_set_alloc(&d.b, 2 * nx * ny);
    size_t m = 0;
    for (size_t j = 0; j < ny; j++)
        for (size_t i = 0; i < nx; i++) {
            if (i + 1 < nx) {
                d.b.a[m] = (int64_t)(j * nx + i);
                d.b.b[m++] = (int64_t)(j * nx + i + 1);
            }
            if (j + 1 < ny) {
                d.b.a[m] = (int64_t)(j * nx + i);
                d.b.b[m++] = (int64_t)((j + 1) * nx + i);
            }
        }
    d.b.n = m;
    a = xmalloc((m + 1) * sizeof *a);
    ni = crack_interface_angles(&d, a);
    crack_angle_histogram(a, ni, 18, c);
    chi = chi_square(c, 18, ni, &worst);
    CHECK(chi > 1000 && c[0] + c[9] == ni,
          "square lattice: all interfaces at 0 and 90, chi-square %.0f fails flatness", chi);
    crack_fabric_of(a, ni, &f);
    CHECK(f.anisotropy < 0.01, "square lattice: the fabric tensor is isotropic (a = %.4f)",
          f.anisotropy);
    free(a);
    crack_data_free(&d);
}

/* n_band points in a band of half-width hw along direction phi through
 * the box centre, plus n_bg uniform background points. */
static size_t synthetic_band(double *x, double *y, double bw, double bh, double phi, double hw,
                             size_t n_band, size_t n_bg)
{
    double ux = cos(phi * M_PI / 180), uy = sin(phi * M_PI / 180);
    size_t n = 0;
    while (n < n_band) {
        double t = (urand() - 0.5) * 2 * sqrt(bw * bw + bh * bh);
        double s = (urand() - 0.5) * 2 * hw;
        double px = 0.5 * bw + t * ux - s * uy, py = 0.5 * bh + t * uy + s * ux;
        if (px >= 0 && px <= bw && py >= 0 && py <= bh) {
            x[n] = px;
            y[n] = py;
            n++;
        }
    }
    for (size_t k = 0; k < n_bg; k++) {
        x[n] = bw * urand();
        y[n] = bh * urand();
        n++;
    }
    return n;
}

static void test_band(void)
{
    double x[1200], y[1200];
    crack_band b;
    /* 30 and 60 degrees to the vertical, both tilts */
    const double to_vertical[4] = {30, 60, -30, -60};
    for (int k = 0; k < 4; k++) {
        double phi = 90 - to_vertical[k];
        size_t n = synthetic_band(x, y, 10, 20, phi, 0.5, 300, 300);
        int rc = crack_band_search(x, y, n, 10, 20, 1.5, 0.25, &b);
        double err = crack_acute_angle(b.direction, phi);
        double rel = crack_acute_angle(b.direction, 90);
        CHECK(rc == 0 && err < 3, "band at %g deg to vertical (direction %g): found %.2f, error "
              "%.2f < 3 deg", to_vertical[k], phi, b.direction, err);
        CHECK(fabs(rel - fabs(to_vertical[k])) < 3, "band angle to the load axis %.2f ~ %g", rel,
              fabs(to_vertical[k]));
        CHECK(b.localization > 0.4 && b.n_in >= 290,
              "band holds %zu of %zu points, localization %.3f > 0.4", b.n_in, n,
              b.localization);
    }
    /* uniform points: no band, localization small */
    size_t n = synthetic_band(x, y, 10, 20, 0, 0.5, 0, 600);
    crack_band_search(x, y, n, 10, 20, 1.5, 0.25, &b);
    CHECK(b.localization < 0.15, "uniform cracks: localization %.3f < 0.15", b.localization);
    /* a vertical band x in [4.5, 5.5]: strip [4, 6] covers 1/5 of the box */
    for (int k = 0; k < 100; k++) {
        x[k] = 4.5 + fmod(0.37 * k, 1.0);
        y[k] = 0.2 * k;
    }
    x[100] = 5.5;
    y[100] = 3;
    crack_band_search(x, y, 101, 10, 20, 2, 0.25, &b);
    CHECK(crack_acute_angle(b.direction, 90) < 1, "vertical band: direction %.3f",
          b.direction);
    CHECK(b.n_in == 101, "vertical band holds all points (%zu)", b.n_in);
    CHECK(fabs(b.area_fraction - 0.2) < 0.02, "vertical strip of width 2 in a 10 mm box: area "
          "fraction %.4f ~ 0.2", b.area_fraction);
    CHECK(crack_band_search(x, y, 1, 10, 20, 2, 0.25, &b) != 0, "one point: no band");
}

/* A 20 x 40 lattice of grains (r 0.24 mm, box 10 x 20 mm), 40 uniform
 * cracks up to the peak (event 40), then npost cracks exactly on the line
 * through the box centre at phi degrees from +x (the whole chord, or its
 * half t < 0), or uniform; frames 0 (undeformed), 1 (peak: a homogeneous
 * strain field) and 2 (last event: frame 1 plus a rigid-block motion, the
 * side rho > offset moved by +D/2 and the other by -D/2, D = slip t +
 * open n).  The C twin of fixtures/band_blocks_gen.awk. */
static void block_specimen(crack_data *d, double phi, double slip, double open, int half,
                           int uniform, size_t npost)
{
    memset(d, 0, sizeof *d);
    size_t nx = 20, ny = 40, ng = nx * ny, npre = 40, n = npre + npost;
    double W = 10, H = 20, a = phi * M_PI / 180, tx = cos(a), ty = sin(a);
    double cx = W / 2, cy = H / 2, off = -ty * cx + tx * cy;
    grain_set_alloc(&d->g, ng);
    d->g.box_width = W;
    d->g.box_height = H;
    for (size_t j = 0; j < ny; j++)
        for (size_t i = 0; i < nx; i++) {
            d->g.x[j * nx + i] = 0.25 + 0.5 * (double)i;
            d->g.y[j * nx + i] = 0.25 + 0.5 * (double)j;
            d->g.r[j * nx + i] = 0.24;
        }
    d->ne = n;
    d->event = xcalloc(n, sizeof *d->event);
    d->element = xcalloc(n, sizeof *d->element);
    d->mode = xcalloc(n, sizeof *d->mode);
    double **f[] = {&d->load_factor,  &d->axial_stress,   &d->lateral_stress,
                    &d->axial_strain, &d->lateral_strain, &d->volumetric_strain,
                    &d->x,            &d->y,              &d->angle};
    for (size_t k = 0; k < sizeof f / sizeof *f; k++)
        *f[k] = xcalloc(n, sizeof(double));
    double T = fmin(fabs(tx) > 0 ? cx / fabs(tx) : INFINITY, fabs(ty) > 0 ? cy / fabs(ty) : INFINITY);
    for (size_t e = 0; e < n; e++) {
        double lf, q = (double)(e - npre) + 0.5;
        if (e < npre) {
            lf = 5 + 5 * (double)(e + 1) / (double)npre;
            d->x[e] = W * urand();
            d->y[e] = H * urand();
        } else {
            lf = 10 - 4 * (double)(e + 1 - npre) / (double)npost;
            double t = half ? -T + q * T / (double)npost : -T + q * 2 * T / (double)npost;
            d->x[e] = uniform ? W * urand() : cx + t * tx;
            d->y[e] = uniform ? H * urand() : cy + t * ty;
        }
        d->event[e] = (int64_t)e + 1;
        d->mode[e] = 1 + (int)(e % 2);
        d->load_factor[e] = d->axial_stress[e] = lf;
        d->lateral_stress[e] = lf / 4;
        d->axial_strain[e] = 0.001 * (double)(e + 1) / (double)n;
        d->angle[e] = 90;
    }
    d->nf = 3;
    d->frame_id = xcalloc(3, sizeof *d->frame_id);
    d->frame_event = xcalloc(3, sizeof *d->frame_event);
    d->frame_load = xcalloc(3, sizeof *d->frame_load);
    d->frame_strain = xcalloc(3, sizeof *d->frame_strain);
    for (int k = 0; k < 3; k++)
        d->frame_id[k] = k;
    d->frame_event[1] = (int64_t)npre;
    d->frame_event[2] = (int64_t)n;
    d->ux = xcalloc(3 * ng, sizeof *d->ux);
    d->uy = xcalloc(3 * ng, sizeof *d->uy);
    d->rot = xcalloc(3 * ng, sizeof *d->rot);
    d->has_disp = 1;
    double dx = slip * tx - open * ty, dy = slip * ty + open * tx;
    for (size_t k = 0; k < ng; k++) {
        double hx = 0.0003 * (d->g.x[k] - cx), hy = -0.001 * d->g.y[k];
        double s = -ty * d->g.x[k] + tx * d->g.y[k] - off, h = s > 0 ? 0.5 : s < 0 ? -0.5 : 0;
        d->ux[ng + k] = hx;
        d->uy[ng + k] = hy;
        d->ux[2 * ng + k] = hx + h * dx;
        d->uy[2 * ng + k] = hy + h * dy;
    }
}

/* The test: a band of cracks at 30 degrees to the load axis with
 * a rigid-block motion across it; the same cracks with the blocks moved
 * apart across the band (opening, no slip); an axial split. */
static void test_band_kinematics(void)
{
    crack_data d;
    crack_options co;
    crack_options_default(&co);
    crack_summary r;
    /* slip 0.002 mm along the band, opening 0.0005 mm: ratio 4 */
    block_specimen(&d, 60, 0.002, 0.0005, 0, 0, 60);
    crack_analyze(&d, &co, &r);
    CHECK(r.band_ok && fabs(r.band_angle - 30) < 1e-9,
          "band of cracks at 30 deg to the load: band_angle %.12g (1e-9)", r.band_angle);
    CHECK(r.motion.ok && r.motion_frame_from == 1 && r.motion_frame_to == 2,
          "motion between the peak frame and the last (%ld -> %ld)", r.motion_frame_from,
          r.motion_frame_to);
    CHECK_REL(r.motion.slip, 0.002, 1e-9, "slip of the rigid blocks (1e-9)");
    CHECK_REL(r.motion.opening, 0.0005, 1e-9, "opening of the rigid blocks (1e-9)");
    CHECK_REL(r.motion.slip_ratio, 4, 1e-9, "band_slip_ratio of the imposed motion (1e-9)");
    /* side strips 3-6 D = 1.44-2.88 mm from the line, the same grains each side */
    CHECK_REL(r.motion.side_in, 1.44, 1e-12, "side strips from 3 D");
    CHECK_REL(r.motion.side_out, 2.88, 1e-12, "side strips to 6 D");
    CHECK(r.motion.n_pos > 50 && r.motion.n_pos == r.motion.n_neg,
          "side strips: %zu and %zu grains", r.motion.n_pos, r.motion.n_neg);
    CHECK(r.sig.p_value == 1.0 / 200 && r.sig.count == 60,
          "significance: all 60 cracks in the densest strip, p = 1/200 (%g)", r.sig.p_value);
    CHECK(r.cross.crosses && r.cross.coverage == 1 && r.cross.end_side[0] == CRACK_SIDE_LEFT &&
              r.cross.end_side[1] == CRACK_SIDE_RIGHT,
          "crosses the specimen (coverage %g, left to right)", r.cross.coverage);
    CHECK(strcmp(r.band_class, "band") == 0, "class '%s' = band", r.band_class);
    crack_data_free(&d);

    /* the same cracks, the blocks moved apart across the band */
    block_specimen(&d, 60, 0, 0.001, 0, 0, 60);
    crack_analyze(&d, &co, &r);
    CHECK(fabs(r.motion.slip) < 1e-15 && fabs(r.motion.opening - 0.001) < 1e-15 &&
              r.motion.slip_ratio < 1e-9,
          "opening without slip: slip %.3g, opening %.17g, ratio %.3g (< 1e-9)", r.motion.slip,
          r.motion.opening, r.motion.slip_ratio);
    CHECK(strcmp(r.band_class, "split") == 0, "opening without slip: class '%s' = split",
          r.band_class);
    crack_data_free(&d);

    /* an axial split: cracks along the load axis, the sides pulled apart laterally */
    block_specimen(&d, 90, 0, 0.001, 0, 0, 60);
    crack_analyze(&d, &co, &r);
    CHECK(r.band_angle < 1e-9 && strcmp(r.band_class, "split") == 0 &&
              r.cross.end_side[0] == CRACK_SIDE_BOTTOM && r.cross.end_side[1] == CRACK_SIDE_TOP,
          "axial split: angle %.3g, class '%s' = split, bottom to top", r.band_angle,
          r.band_class);
    crack_data_free(&d);

    /* the band on half of the chord: significant, sliding, not crossing */
    block_specimen(&d, 60, 0.002, 0.0005, 1, 0, 60);
    crack_analyze(&d, &co, &r);
    CHECK(fabs(r.cross.coverage - 0.5) < 0.06 && !r.cross.crosses &&
              strcmp(r.band_class, "partial") == 0,
          "half a band: coverage %.3f, class '%s' = partial", r.cross.coverage, r.band_class);
    crack_data_free(&d);

    /* no frames: the motion is undefined, an inclined band undetermined */
    block_specimen(&d, 60, 0.002, 0.0005, 0, 0, 60);
    d.has_disp = 0;
    crack_analyze(&d, &co, &r);
    CHECK(!r.motion.ok && r.motion_frame_from == -1 && strcmp(r.band_class, "undetermined") == 0,
          "without displacements: no motion, class '%s' = undetermined", r.band_class);
    crack_data_free(&d);
}

/* The rigid-block motion straight through crack_band_motion_of: the sides
 * chosen by the reference centres, the increment from frame 0 to frame 1. */
static void test_band_motion(void)
{
    grain_set g;
    grain_set_alloc(&g, 4);
    double x[4] = {0, 0, 0, 0}, y[4] = {2, 3, -2.5, 10}, u0[4] = {1, 1, 1, 1};
    double ux1[4] = {1.3, 1.3, 1.1, 9}, uy1[4] = {0.2, 0.2, -0.1, 9};
    for (int k = 0; k < 4; k++) {
        g.x[k] = x[k];
        g.y[k] = y[k];
        g.r[k] = 0.1;
    }
    double uy0[4] = {0, 0, 0, 0};
    crack_band_motion m;
    /* direction 0 (the x axis), offset 0: sides y in [2, 3] and [-3, -2] */
    crack_band_motion_of(&g, u0, uy0, ux1, uy1, 0, 0, 2, 3, &m);
    CHECK(m.ok && m.n_pos == 2 && m.n_neg == 1, "grains per side: %zu, %zu (2, 1; y = 10 left out)",
          m.n_pos, m.n_neg);
    CHECK(fabs(m.slip - 0.2) < 1e-15 && fabs(m.opening - 0.3) < 1e-15,
          "slip %.17g = 0.3 - 0.1, opening %.17g = 0.2 + 0.1", m.slip, m.opening);
    CHECK_REL(m.slip_ratio, 2.0 / 3, 1e-14, "slip ratio 0.2 / 0.3");
    crack_band_motion_of(&g, u0, uy0, ux1, uy1, 0, 0, 4, 5, &m);
    CHECK(!m.ok && m.slip_ratio < 0, "empty side strips: no motion");
    grain_set_free(&g);
}

static void test_band_significance(void)
{
    double x[600], y[600];
    crack_band_sig s, s2;
    /* a band: none of 199 uniform sets reaches its densest strip */
    size_t n = synthetic_band(x, y, 10, 20, 60, 0.5, 150, 50);
    crack_band_significance(x, y, n, 10, 20, 1.92, 199, 1, &s);
    CHECK(s.exceed == 0 && s.p_value == 1.0 / 200, "band of 150 + 50 uniform: p = 1/200 (%g, "
          "T = %zu)", s.p_value, s.count);
    crack_band_significance(x, y, n, 10, 20, 1.92, 199, 1, &s2);
    CHECK(s2.p_value == s.p_value && s2.count == s.count, "the same seed, the same p-value");
    CHECK(s.sets == 199, "no set as dense as the band: all 199 drawn (%zu)", s.sets);
    /* uniform cracks: p-values of 20 sets spread over (0, 1], few below 0.01 */
    int below = 0;
    double mean = 0;
    for (int k = 0; k < 20; k++) {
        n = synthetic_band(x, y, 10, 20, 0, 0.5, 0, 200);
        crack_band_significance(x, y, n, 10, 20, 1.92, 99, (unsigned long)k + 1, &s);
        /* the sequential p-value: 10 / sets when the 10th dense set came first */
        if (s.exceed == CRACK_BAND_SIG_STOP && s.sets < 99 &&
            fabs(s.p_value - 10.0 / (double)s.sets) > 1e-15)
            below += 100;
        below += s.p_value <= 0.01;
        mean += s.p_value / 20;
    }
    /* P(>= 3 of 20 below 0.01) = 0.001 for a p-value uniform on {0.01, .., 1} */
    CHECK(below <= 2, "uniform cracks: %d of 20 sets significant at 0.01 (<= 2)", below);
    /* the mean of 20 uniform p-values: 0.5 +- 0.065 */
    CHECK(mean > 0.3 && mean < 0.7, "uniform cracks: mean p-value %.3f in 0.3-0.7", mean);
    crack_band_significance(x, y, 1, 10, 20, 1.92, 99, 1, &s);
    CHECK(s.p_value < 0, "one crack: not tested");
    crack_band_significance(x, y, 200, 10, 20, 1.92, 0, 1, &s);
    CHECK(s.p_value < 0 && s.count > 0, "0 trials: the statistic, no p-value");
}

static void test_band_crossing(void)
{
    double x[100], y[100];
    crack_band_cross c;
    /* 10 points on the diagonal of a 10 x 10 box, segments of width 2: 7 */
    for (int k = 0; k < 10; k++)
        x[k] = y[k] = 0.5 + k;
    double off = 0; /* direction 45: rho = (y - x) / sqrt 2 */
    crack_band_crossing(x, y, 10, 10, 10, 45, off, 2, &c);
    CHECK(c.ok && fabs(c.chord - 10 * sqrt(2)) < 1e-12 && c.segments == 7 && c.covered == 7 &&
              c.crosses,
          "diagonal: chord %.6f, %zu of %zu segments, crosses", c.chord, c.covered, c.segments);
    CHECK(c.end_side[0] == CRACK_SIDE_BOTTOM || c.end_side[0] == CRACK_SIDE_LEFT,
          "diagonal ends at a corner: side %d", c.end_side[0]);
    crack_band_crossing(x, y, 5, 10, 10, 45, off, 2, &c);
    CHECK(c.covered == 4 && !c.crosses, "half the diagonal: %zu of 7 segments, no crossing",
          c.covered);
    crack_band_crossing(x, y, 10, 10, 10, 0, 50, 2, &c);
    CHECK(!c.ok && !c.crosses, "a line outside the box: no chord");
}

static void test_band_class(void)
{
    CHECK(strcmp(crack_band_class(0, 0.005, 0.01, 30, 4, 1), "none") == 0, "no band: none");
    CHECK(strcmp(crack_band_class(1, 0.02, 0.01, 30, 4, 1), "none") == 0, "p > alpha: none");
    CHECK(strcmp(crack_band_class(1, 0.01, 0.01, 30, 4, 1), "band") == 0, "p = alpha: band");
    CHECK(strcmp(crack_band_class(1, 0.005, 0.01, 14.9, 4, 1), "split") == 0,
          "angle below 15: split");
    CHECK(strcmp(crack_band_class(1, 0.005, 0.01, 30, 0.99, 1), "split") == 0,
          "slip ratio below 1: split");
    CHECK(strcmp(crack_band_class(1, 0.005, 0.01, 30, INFINITY, 1), "band") == 0,
          "pure slip (ratio inf): band");
    CHECK(strcmp(crack_band_class(1, 0.005, 0.01, 30, 4, 0), "partial") == 0,
          "not crossing: partial");
    CHECK(strcmp(crack_band_class(1, 0.005, 0.01, 30, -1, 1), "undetermined") == 0,
          "no motion: undetermined");
    CHECK(strcmp(crack_band_class(1, -1, 0.01, 30, 4, 1), "band") == 0,
          "significance not tested (0 trials): not required");
}

/* The statuses (util.h): a --grid or --specimen-at that does not fit is
 * DEM_EUSAGE (exit 2), with its message. */
static void test_status(void)
{
    crack_data d;
    random_specimen(&d, 10, 20, 50, 0.08);
    char err[512] = "";
    CHECK(crack_check_grid(&d, 10, err, sizeof err) == DEM_OK, "grid 10 x 20 fits (%s)", err);
    int st = crack_check_grid(&d, 100, err, sizeof err);
    CHECK(st == DEM_EUSAGE && strstr(err, "--grid 100 gives 20000 density cells"),
          "grid 100 x 200 over 10^4 cells: DEM_EUSAGE (got %d): %s", st, err);
    crack_options co;
    crack_options_default(&co);
    crack_summary r;
    crack_analyze(&d, &co, &r);
    int64_t *at = NULL;
    char **tokens = NULL;
    size_t n = 99;
    st = crack_parse_events(&d, &r, "0,last", &at, &tokens, &n, err, sizeof err);
    CHECK(st == DEM_OK && n == 2 && at[0] == 0 && at[1] == 0 && strcmp(tokens[1], "last") == 0,
          "specimen-at 0,last without events: DEM_OK, 2 entries, both the undeformed state");
    for (size_t k = 0; st == DEM_OK && k < n; k++)
        free(tokens[k]);
    free(tokens);
    free(at);
    n = 99;
    st = crack_parse_events(&d, &r, "0,bogus", &at, &tokens, &n, err, sizeof err);
    CHECK(st == DEM_EUSAGE && n == 0 && at == NULL && strstr(err, "'bogus' is not an event"),
          "specimen-at bogus: DEM_EUSAGE (got %d), no entries: %s", st, err);
    crack_data_free(&d);
}

int main(void)
{
    test_fabric();
    test_histogram();
    test_gini();
    test_isotropic_interfaces();
    test_band();
    test_band_kinematics();
    test_band_motion();
    test_band_significance();
    test_band_crossing();
    test_band_class();
    test_status();
    UNIT_DONE();
}
