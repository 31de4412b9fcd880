/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Unit tests of the packing (lib/pack.c): areal density within 0.001 of
 * the target (0.5, 0.64, 0.75, 0.80), no overlaps and every grain inside the
 * box (brute force O(N^2)), --min-gap honoured, determinism for a seed,
 * different seeds differ, --grains N scaling, diameters in range for both
 * distributions, the equal-size density rule, and pack_min_gap against
 * brute force. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "pack.h"
#include "unit.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

static pack_params defaults(void)
{
    return (pack_params){.width = 10, .height = 20, .dmin = 0.4, .dmax = 0.6, .density = 0.64,
                         .sigma_ln = 0.2, .seed = 1, .max_iter = 100000};
}

/* Smallest gap over all pairs and the worst wall violation, brute force. */
static void brute(const grain_set *g, double *min_gap, double *outside)
{
    double mg = INFINITY, out = -INFINITY;
    for (size_t i = 0; i < g->n; i++) {
        for (size_t j = i + 1; j < g->n; j++) {
            double d = hypot(g->x[j] - g->x[i], g->y[j] - g->y[i]) - g->r[i] - g->r[j];
            if (d < mg)
                mg = d;
        }
        double o = fmax(fmax(g->r[i] - g->x[i], g->x[i] + g->r[i] - g->box_width),
                        fmax(g->r[i] - g->y[i], g->y[i] + g->r[i] - g->box_height));
        if (o > out)
            out = o;
    }
    *min_gap = mg;
    *outside = out;
}

static void test_densities(void)
{
    const double target[] = {0.5, 0.64, 0.75, 0.80};
    for (int k = 0; k < 4; k++) {
        pack_params p = defaults();
        p.density = target[k];
        grain_set g;
        pack_report rep;
        char err[512];
        if (pack_generate(&p, &g, &rep, err, sizeof err) != 0) {
            CHECK(0, "density %g: %s", target[k], err);
            continue;
        }
        double dens = pack_areal_density(&g), mg, out;
        CHECK(fabs(dens - target[k]) <= 0.001, "density %g: achieved %.6f (tol 0.001)", target[k],
              dens);
        CHECK(fabs(rep.areal_density - dens) < 1e-15, "density %g: reported = recomputed",
              target[k]);
        brute(&g, &mg, &out);
        CHECK(mg >= 0, "density %g: no overlap, brute force over %zu grains (min gap %.3g mm)",
              target[k], g.n, mg);
        CHECK(out <= 0, "density %g: all grains inside the box (worst %.3g mm)", target[k], out);
        /* sqrt(d2) there, hypot here: equal to rounding (1e-15 mm). */
        CHECK(fabs(rep.min_gap - mg) <= 1e-15, "density %g: pack_min_gap %.17g = brute force %.17g",
              target[k], rep.min_gap, mg);
        size_t bad = 0;
        for (size_t i = 0; i < g.n; i++)
            bad += !(2 * g.r[i] >= p.dmin - 1e-15 && 2 * g.r[i] <= p.dmax + 1e-15);
        CHECK(bad == 0, "density %g: diameters in [0.4, 0.6]", target[k]);
        grain_set_free(&g);
    }
}

static void test_min_gap(void)
{
    pack_params p = defaults();
    p.width = 5;
    p.height = 8;
    p.min_gap = 0.02;
    grain_set g;
    pack_report rep;
    char err[512];
    if (pack_generate(&p, &g, &rep, err, sizeof err) != 0) {
        CHECK(0, "min gap 0.02: %s", err);
        return;
    }
    double mg, out;
    brute(&g, &mg, &out);
    CHECK(mg >= 0.02, "min gap 0.02 honoured (brute force %.17g)", mg);
    CHECK(out <= 0, "min gap: inside the box");
    CHECK(fabs(pack_areal_density(&g) - 0.64) <= 0.001, "min gap: density kept");
    grain_set_free(&g);
}

static void test_determinism(void)
{
    pack_params p = defaults();
    p.width = 6;
    p.height = 6;
    grain_set a, b, c;
    pack_report rep;
    char err[512];
    int ok = pack_generate(&p, &a, &rep, err, sizeof err) == 0 &&
             pack_generate(&p, &b, &rep, err, sizeof err) == 0;
    p.seed = 2;
    ok = ok && pack_generate(&p, &c, &rep, err, sizeof err) == 0;
    CHECK(ok, "determinism: three packings made");
    if (!ok)
        return;
    CHECK(a.n == b.n && memcmp(a.x, b.x, a.n * sizeof *a.x) == 0 &&
              memcmp(a.y, b.y, a.n * sizeof *a.y) == 0 && memcmp(a.r, b.r, a.n * sizeof *a.r) == 0,
          "same seed: bit-identical packings");
    CHECK(a.n != c.n || memcmp(a.x, c.x, a.n * sizeof *a.x) != 0,
          "seeds 1 and 2 give different packings");
    grain_set_free(&a);
    grain_set_free(&b);
    grain_set_free(&c);
}

static void test_grains_n(void)
{
    pack_params p = defaults();
    p.grains = 1100;
    grain_set g;
    pack_report rep;
    char err[512];
    if (pack_generate(&p, &g, &rep, err, sizeof err) != 0) {
        CHECK(0, "--grains 1100: %s", err);
        return;
    }
    CHECK(g.n == 1100, "--grains 1100 gives 1100 grains");
    CHECK_REL(g.box_width / g.box_height, 0.5, 1e-14, "--grains keeps the aspect 10:20");
    CHECK(fabs(pack_areal_density(&g) - 0.64) < 1e-12, "--grains: density exact (%.15f)",
          pack_areal_density(&g));
    /* E[d^2] = 0.25 + 0.2^2/12, mean area pi/4 x 0.253333 = 0.19897 mm^2;
     * 1100 x 0.19897 / 0.64 = 342 mm^2: about 13.1 x 26.2 mm. */
    CHECK(g.box_width > 12.6 && g.box_width < 13.5, "--grains 1100: width %.3f about 13 mm",
          g.box_width);
    double mg, out;
    brute(&g, &mg, &out);
    CHECK(mg >= 0 && out <= 0, "--grains 1100: no overlap, inside");
    grain_set_free(&g);
}

static void test_lognormal(void)
{
    pack_params p = defaults();
    p.distribution = PACK_LOGNORMAL;
    p.sigma_ln = 0.3;
    p.dmin = 0.2;
    p.dmax = 0.8;
    grain_set g;
    pack_report rep;
    char err[512];
    if (pack_generate(&p, &g, &rep, err, sizeof err) != 0) {
        CHECK(0, "lognormal: %s", err);
        return;
    }
    size_t bad = 0;
    double sl = 0;
    for (size_t i = 0; i < g.n; i++) {
        bad += !(2 * g.r[i] >= 0.2 && 2 * g.r[i] <= 0.8);
        sl += log(2 * g.r[i]);
    }
    CHECK(bad == 0, "lognormal: diameters in [0.2, 0.8]");
    /* Median sqrt(0.2 x 0.8) = 0.4: mean of ln d within 0.05 of ln 0.4
     * (truncation at +-1.39 sigma on either side is symmetric in ln d). */
    CHECK(fabs(sl / (double)g.n - log(0.4)) < 0.05, "lognormal: mean ln d %.4f near ln 0.4",
          sl / (double)g.n);
    CHECK(fabs(pack_areal_density(&g) - 0.64) <= 0.001, "lognormal: density");
    double mg, out;
    brute(&g, &mg, &out);
    CHECK(mg >= 0 && out <= 0, "lognormal: no overlap, inside");
    grain_set_free(&g);
}

static void test_equal_sizes(void)
{
    /* dmin = dmax = 0.5 in 10 x 20 at 0.64: 0.64 x 200 / (pi 0.0625) =
     * 651.9 grains; 652 is nearer: density 652 pi 0.0625 / 200 = 0.640099. */
    pack_params p = defaults();
    p.dmin = p.dmax = 0.5;
    grain_set g;
    char err[512];
    CHECK(pack_draw_radii(&p, &g, err, sizeof err) == 0 && g.n == 652,
          "equal sizes: nearest count 652 (got %zu)", g.n);
    CHECK_REL(pack_areal_density(&g), 652 * M_PI * 0.0625 / 200, 1e-12,
              "equal sizes: density (sum of 652 terms, tol 1e-12)");
    grain_set_free(&g);
    /* In a 1 x 1 box one more or one less grain of d 0.5 moves the density
     * by 0.196: the target cannot be met within 0.001 and that is an error. */
    p.width = p.height = 1;
    p.density = 0.3;
    CHECK(pack_draw_radii(&p, &g, err, sizeof err) != 0 && strstr(err, "within 0.001"),
          "equal sizes in a tiny box: refused (%s)", err);
}

/* Random sequential addition: below jamming every grain is placed at the
 * target density with no overlap and the min gap kept; above it the call
 * fails naming the density reached, or with accept_jamming returns the
 * jammed packing at that density. */
static void test_rsa(void)
{
    pack_params p = defaults();
    p.method = PACK_RSA;
    p.density = 0.35;
    p.min_gap = 0.02;
    grain_set g;
    pack_report rep;
    char err[512];
    if (pack_generate(&p, &g, &rep, err, sizeof err) != 0) {
        CHECK(0, "rsa 0.35: %s", err);
    } else {
        double mg, out;
        brute(&g, &mg, &out);
        CHECK(!rep.jammed && rep.placed == rep.drawn && g.n == rep.drawn,
              "rsa 0.35: all %zu grains placed", g.n);
        CHECK(fabs(pack_areal_density(&g) - 0.35) <= 0.001, "rsa 0.35: density %.6f (tol 0.001)",
              pack_areal_density(&g));
        CHECK(mg >= 0.02 - 1e-12, "rsa: min gap %.6g >= 0.02 (brute force)", mg);
        CHECK(out <= 1e-12, "rsa: every grain inside the box (worst %.3g)", out);
        grain_set_free(&g);
    }
    p.density = 0.64;
    p.min_gap = 0;
    int rc = pack_generate(&p, &g, &rep, err, sizeof err);
    CHECK(rc == DEM_EDATA && strstr(err, "jammed at areal density") &&
              strstr(err, "--accept-jamming"),
          "rsa 0.64: DEM_EDATA (got %d) naming the jamming density: %s", rc,
          rc ? err : "(no error)");
    char jam_err[512];
    snprintf(jam_err, sizeof jam_err, "%s", err);
    p.accept_jamming = 1;
    if (pack_generate(&p, &g, &rep, err, sizeof err) != 0) {
        CHECK(0, "rsa 0.64 accept: %s", err);
        return;
    }
    double mg, out, dens = pack_areal_density(&g);
    brute(&g, &mg, &out);
    char want[64];
    snprintf(want, sizeof want, "%.4f", dens);
    CHECK(rep.jammed && rep.placed == g.n && g.n < rep.drawn, "accept: jammed, %zu of %zu placed",
          g.n, rep.drawn);
    CHECK(strstr(jam_err, want) != NULL, "the error named the density the jammed packing has (%s)",
          want);
    CHECK(dens > 0.40 && dens < 0.56, "jammed density %.4f in (0.40, 0.56)", dens);
    CHECK(mg >= -1e-12 && out <= 1e-12, "jammed packing: no overlap (%.3g), inside (%.3g)", mg,
          out);
    grain_set_free(&g);
}

/* The relaxation's progress goes to the caller's function (the library
 * prints nothing): every step's report with progress_seconds tiny. */
typedef struct {
    int calls;
    char first[160];
} progress_log;

static void log_progress(void *arg, const char *line)
{
    progress_log *l = arg;
    if (l->calls++ == 0)
        snprintf(l->first, sizeof l->first, "%s", line);
}

static void test_progress(void)
{
    pack_params p = defaults();
    p.width = 5;
    p.height = 5;
    progress_log log = {0};
    p.progress = 1;
    p.progress_seconds = 1e-300;
    p.progress_fn = log_progress;
    p.progress_arg = &log;
    grain_set g;
    pack_report rep;
    char err[512];
    int rc = pack_generate(&p, &g, &rep, err, sizeof err);
    CHECK(rc == DEM_OK, "progress: packing made (%s)", rc ? err : "ok");
    if (rc)
        return;
    CHECK(log.calls >= 1 && log.calls <= rep.iterations,
          "progress: reports through the callback, at most one per step (%d for %lld steps)",
          log.calls, rep.iterations);
    CHECK(strncmp(log.first, "relaxing: step 0, ", 18) == 0 &&
              strstr(log.first, "overlapping pairs"),
          "progress: the first report is step 0's line (got '%s')", log.first);
    grain_set_free(&g);
    p.progress = 0;
    log.calls = 0;
    rc = pack_generate(&p, &g, &rep, err, sizeof err);
    CHECK(rc == DEM_OK && log.calls == 0, "progress off: no report (%d)", log.calls);
    if (rc == DEM_OK)
        grain_set_free(&g);
}

/* pack --stats: the method's figures, then the grains'; these keys in
 * this order. */
static void test_print_stats(void)
{
    grain_set g;
    grain_set_alloc(&g, 2);
    g.box_width = 4, g.box_height = 2;
    g.x[0] = 1, g.y[0] = 1, g.r[0] = 0.5;
    g.x[1] = 3, g.y[1] = 1, g.r[1] = 0.5; /* gap 1, density pi/16 */
    pack_report rep = {.areal_density = 0.25, .min_gap = 0.125, .iterations = 17,
                       .jammed = 1, .drawn = 9, .placed = 2, .attempts = 1234};
    FILE *f = tmpfile();
    if (f)
        pack_print_stats(f, PACK_RELAX, &rep, &g);
    const char *got = unit_file_text(f);
    const char *want = "relax_steps\t17\ngrains\t2\nareal_density\t0.19634954084936207\n"
                       "box_width\t4\nbox_height\t2\nmin_gap\t0.125\n";
    CHECK(strcmp(got, want) == 0, "pack_print_stats relax: keys, order, values (got:\n%s)", got);
    f = tmpfile();
    if (f)
        pack_print_stats(f, PACK_RSA, &rep, &g);
    got = unit_file_text(f);
    want = "density_reached\t0.25\nrsa_jammed\t1\nrsa_drawn\t9\nrsa_placed\t2\n"
           "rsa_attempts\t1234\ngrains\t2\nareal_density\t0.19634954084936207\n"
           "box_width\t4\nbox_height\t2\nmin_gap\t0.125\n";
    CHECK(strcmp(got, want) == 0, "pack_print_stats rsa: keys, order, values (got:\n%s)", got);
    pack_import_report irep = {.max_overlap_ratio = 5e-10, .shrunk = 2};
    f = tmpfile();
    if (f)
        pack_print_import_stats(f, &irep, &g);
    got = unit_file_text(f);
    want = "max_overlap_ratio\t5e-10\nshrunk_grains\t2\ngrains\t2\n"
           "areal_density\t0.19634954084936207\nbox_width\t4\nbox_height\t2\nmin_gap\t1\n";
    CHECK(strcmp(got, want) == 0,
          "pack_print_import_stats: keys, order, min_gap measured on the grains (got:\n%s)", got);
    grain_set_free(&g);
}

int main(void)
{
    test_densities();
    test_min_gap();
    test_determinism();
    test_grains_n();
    test_lognormal();
    test_equal_sizes();
    test_rsa();
    test_print_stats();
    test_progress();
    UNIT_DONE();
}
