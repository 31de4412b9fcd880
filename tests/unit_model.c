/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Unit tests of the checked grain/bond views (lib/model.c) and the cell
 * list (lib/cells.c): each malformed input is its own check of the return
 * value, the message and its "file:line" location; the cell list is
 * compared with brute force on random points. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_rng.h>

#include "cells.h"
#include "model.h"
#include "unit.h"

/* Write a text stream with a 3-line header, one grains section (rows as
 * given) and optionally a bonds section.  Grain row k is on line 8 + k. */
static void write_stream(const char *path, const char *box, const char *const *grains,
                         int ngr, const char *const *bonds, int nb)
{
    FILE *f = fopen(path, "w");
    fprintf(f, "DEMSTREAM 1 text\n%send_header\n", box);
    fprintf(f, "section grains %d\nid\tx\ty\tr\ni\tf\tf\tf\n", ngr);
    for (int k = 0; k < ngr; k++)
        fprintf(f, "%s\n", grains[k]);
    if (bonds) {
        fprintf(f, "section bonds %d\nid\ta\tb\twidth\tlength\tgap\ni\ti\ti\tf\tf\tf\n", nb);
        for (int k = 0; k < nb; k++)
            fprintf(f, "%s\n", bonds[k]);
    }
    fprintf(f, "end_stream\n");
    fclose(f);
}

#define BOX "box_width 10\nbox_height 10\n"
static const char *good_grains[] = {"0\t1\t1\t0.5", "1\t2\t1\t0.5", "2\t1.5\t2\t0.5"};

/* Read path and the grains; 0 on success, else the message in err. */
static int read_grains(const char *path, int check_overlap, grain_set *g, char *err,
                       size_t errlen)
{
    dem_stream s;
    dem_stream_init(&s);
    int rc = dem_read_path(&s, path, err, errlen);
    if (rc == 0)
        rc = grains_from_stream(&s, g, check_overlap, err, errlen);
    dem_stream_free(&s);
    return rc;
}

static void expect_grains_error(const char *what, const char *row1, const char *box,
                                const char *want, const char *where)
{
    const char *rows[3] = {good_grains[0], row1, good_grains[2]};
    write_stream("bad.dem", box, rows, 3, NULL, 0);
    grain_set g;
    char err[1024] = "";
    int rc = read_grains("bad.dem", 1, &g, err, sizeof err);
    CHECK(rc == DEM_EDATA && strstr(err, want) && strncmp(err, where, strlen(where)) == 0,
          "%s: rejected (DEM_EDATA, got %d) with '%s' at %s (got: %s)", what, rc, want, where,
          err);
}

static void test_grains(void)
{
    write_stream("good.dem", BOX, good_grains, 3, NULL, 0);
    grain_set g;
    char err[1024] = "";
    CHECK(read_grains("good.dem", 1, &g, err, sizeof err) == 0 && g.n == 3 && g.x[2] == 1.5 &&
              g.r[1] == 0.5 && g.box_width == 10,
          "good grains read (%s)", err);
    /* Round trip through grains_to_stream. */
    dem_stream s;
    dem_stream_init(&s);
    grains_to_stream(&s, &g);
    FILE *f = fopen("rt.dem", "w");
    CHECK(dem_write(&s, f, DEM_BINARY) == 0, "grains_to_stream written");
    fclose(f);
    dem_stream_free(&s);
    grain_set h;
    CHECK(read_grains("rt.dem", 1, &h, err, sizeof err) == 0 && h.n == 3 &&
              memcmp(h.x, g.x, 3 * sizeof *h.x) == 0 && memcmp(h.r, g.r, 3 * sizeof *h.r) == 0,
          "grains round trip through the binary encoding");
    grain_set_free(&h);
    grain_set_free(&g);

    /* Row 1 (line 9) replaced by a bad one, one case each. */
    expect_grains_error("radius 0", "1\t2\t1\t0", BOX, "radius 0 <= 0", "bad.dem:9: ");
    expect_grains_error("negative radius", "1\t2\t1\t-0.1", BOX, "<= 0", "bad.dem:9: ");
    expect_grains_error("overlap", "1\t1.9\t1\t0.5", BOX, "grains 0 and 1 overlap",
                        "bad.dem:9: ");
    expect_grains_error("outside right", "1\t9.6\t1\t0.5", BOX, "outside the box",
                        "bad.dem:9: ");
    expect_grains_error("outside bottom", "1\t5\t0.4\t0.5", BOX, "outside the box",
                        "bad.dem:9: ");
    expect_grains_error("duplicate id", "0\t5\t5\t0.5", BOX, "duplicate id 0", "bad.dem:9: ");
    expect_grains_error("ids out of order", "5\t5\t5\t0.5", BOX, "ids out of order",
                        "bad.dem:9: ");
    expect_grains_error("missing box_height", "1\t5\t5\t0.5", "box_width 10\n", "box_height",
                        "bad.dem");
    /* Touching within the wall tolerance (1e-9 mm) is accepted, beyond it not. */
    const char *edge[3] = {good_grains[0], "1\t9.5000000005\t5\t0.5", good_grains[2]};
    write_stream("edge.dem", BOX, edge, 3, NULL, 0);
    CHECK(read_grains("edge.dem", 1, &g, err, sizeof err) == 0, "5e-10 mm past the wall: ok");
    grain_set_free(&g);
    expect_grains_error("2e-9 mm past the wall", "1\t9.500000002\t5\t0.5", BOX,
                        "outside the box", "bad.dem:9: ");
    /* Touching grains (d = r_a + r_b) are not overlapping. */
    const char *touch[3] = {good_grains[0], "1\t2\t1\t0.5", "2\t3\t1\t0.5"};
    write_stream("touch.dem", BOX, touch, 3, NULL, 0);
    CHECK(read_grains("touch.dem", 1, &g, err, sizeof err) == 0, "touching grains accepted");
    grain_set_free(&g);
    /* check_overlap = 0 lets overlapping grains through (deformed states). */
    const char *ov[3] = {good_grains[0], "1\t1.5\t1\t0.5", good_grains[2]};
    write_stream("ov.dem", BOX, ov, 3, NULL, 0);
    CHECK(read_grains("ov.dem", 0, &g, err, sizeof err) == 0, "overlap allowed when unchecked");
    grain_set_free(&g);
}

static void expect_bonds_error(const char *what, const char *row1, const char *want)
{
    const char *bonds[3] = {"0\t0\t1\t0.5\t0.01\t0", row1, "2\t1\t2\t0.5\t0.01\t0.1"};
    write_stream("badb.dem", BOX, good_grains, 3, bonds, 3);
    dem_stream s;
    dem_stream_init(&s);
    char err[1024] = "";
    grain_set g;
    bond_set b;
    int rc = dem_read_path(&s, "badb.dem", err, sizeof err);
    if (rc == 0)
        rc = grains_from_stream(&s, &g, 1, err, sizeof err);
    if (rc == 0) {
        /* The bonds section starts on line 11 + 3: row 1 is line 15. */
        rc = bonds_from_stream(&s, &g, &b, err, sizeof err);
        CHECK(rc == DEM_EDATA && strstr(err, want) && strncmp(err, "badb.dem:15: ", 13) == 0,
              "%s: rejected (DEM_EDATA, got %d) with '%s' at badb.dem:15 (got: %s)", what, rc,
              want, err);
        if (rc == 0)
            bond_set_free(&b);
        grain_set_free(&g);
    } else {
        CHECK(0, "%s: stream itself unreadable: %s", what, err);
    }
    dem_stream_free(&s);
}

static void test_bonds(void)
{
    const char *bonds[3] = {"0\t0\t1\t0.5\t0.01\t0", "1\t0\t-1\t0.3\t0.02\t0.02",
                            "2\t1\t2\t0.5\t0.01\t0.1"};
    write_stream("goodb.dem", BOX, good_grains, 3, bonds, 3);
    dem_stream s;
    dem_stream_init(&s);
    char err[1024] = "";
    grain_set g;
    bond_set b;
    int ok = dem_read_path(&s, "goodb.dem", err, sizeof err) == 0 &&
             grains_from_stream(&s, &g, 1, err, sizeof err) == 0 &&
             bonds_from_stream(&s, &g, &b, err, sizeof err) == 0;
    CHECK(ok && b.n == 3 && b.b[1] == WALL_BOTTOM && b.width[2] == 0.5 && b.gap[2] == 0.1,
          "good bonds read (%s)", err);
    if (ok) {
        dem_stream t;
        dem_stream_init(&t);
        bonds_to_stream(&t, &b);
        dem_section *sec = dem_find(&t, "bonds");
        CHECK(sec && sec->nrow == 3 && DEM_I(sec, 1, 2) == WALL_BOTTOM &&
                  DEM_F(sec, 2, 5) == 0.1,
              "bonds_to_stream writes the same rows");
        dem_stream_free(&t);
        bond_set_free(&b);
        grain_set_free(&g);
    }
    dem_stream_free(&s);

    expect_bonds_error("missing grain b", "1\t0\t7\t0.5\t0.01\t0", "missing grain b = 7");
    expect_bonds_error("missing grain a", "1\t3\t-1\t0.5\t0.01\t0", "missing grain a = 3");
    expect_bonds_error("bond to itself", "1\t1\t1\t0.5\t0.01\t0", "bond to itself");
    expect_bonds_error("duplicate pair", "1\t0\t1\t0.4\t0.01\t0", "duplicate bond 1 between 0 and 1");
    expect_bonds_error("width 0", "1\t0\t2\t0\t0.01\t0", "width 0 <= 0");
    expect_bonds_error("length 0", "1\t0\t2\t0.5\t0\t0", "length 0 <= 0");
    expect_bonds_error("b < a", "1\t2\t0\t0.5\t0.01\t0", "grain pairs have b > a");
    expect_bonds_error("unknown wall", "1\t0\t-5\t0.5\t0.01\t0", "wall code");
    expect_bonds_error("duplicate bond id", "0\t0\t2\t0.5\t0.01\t0", "duplicate id 0");
    expect_bonds_error("bond ids out of order", "4\t0\t2\t0.5\t0.01\t0", "ids out of order");
}

typedef struct {
    size_t count;
    double sum; /* sum of i * 1e6 + j over pairs, order-free fingerprint */
} pair_acc;

static int acc_pair(size_t i, size_t j, double d2, void *ctx)
{
    (void)d2;
    pair_acc *a = ctx;
    a->count++;
    a->sum += (double)i * 1e6 + (double)j + (i >= j ? 1e18 : 0); /* i < j required */
    return 0;
}

static void test_cells(void)
{
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(rng, 5);
    const size_t n = 2000;
    double *x = malloc(n * sizeof *x), *y = malloc(n * sizeof *y), *r = malloc(n * sizeof *r);
    for (size_t i = 0; i < n; i++) {
        x[i] = 50 * gsl_rng_uniform(rng);
        y[i] = 20 * gsl_rng_uniform(rng);
        r[i] = 0.1;
    }
    const double cut[3] = {0.3, 1.0, 4.0};
    for (int k = 0; k < 3; k++) {
        pair_acc brute = {0, 0}, fast = {0, 0};
        for (size_t i = 0; i < n; i++)
            for (size_t j = i + 1; j < n; j++) {
                double dx = x[j] - x[i], dy = y[j] - y[i];
                if (dx * dx + dy * dy <= cut[k] * cut[k])
                    acc_pair(i, j, 0, &brute);
            }
        cell_grid c;
        cells_build(&c, n, x, y, cut[k]);
        cells_for_each_pair(&c, cut[k], acc_pair, &fast);
        cells_free(&c);
        CHECK(fast.count == brute.count && fast.sum == brute.sum,
              "cell list pairs within %g: %zu = brute force %zu", cut[k], fast.count,
              brute.count);
    }
    /* A sparse set in a huge box: the grid is capped at O(n) cells. */
    x[0] = 1e6;
    cell_grid c;
    cells_build(&c, n, x, y, 0.3);
    CHECK(c.nx * c.ny <= 4 * n + 64, "sparse points: %zu cells for %zu points", c.nx * c.ny, n);
    pair_acc fast = {0, 0}, brute = {0, 0};
    cells_for_each_pair(&c, 0.3, acc_pair, &fast);
    cells_free(&c);
    for (size_t i = 0; i < n; i++)
        for (size_t j = i + 1; j < n; j++) {
            double dx = x[j] - x[i], dy = y[j] - y[i];
            if (dx * dx + dy * dy <= 0.09)
                acc_pair(i, j, 0, &brute);
        }
    CHECK(fast.count == brute.count && fast.sum == brute.sum,
          "sparse points: pairs = brute force (%zu)", brute.count);
    /* First overlap: the pair with the smallest j, then the smallest i. */
    size_t bi = 0, bj = 0, fi = 0, fj = 0;
    int found = 0;
    for (size_t j = 1; j < n && !found; j++)
        for (size_t i = 0; i < j; i++)
            if (hypot(x[j] - x[i], y[j] - y[i]) < 0.2) {
                bi = i;
                bj = j;
                found = 1;
                break;
            }
    CHECK(found && cells_first_overlap(n, x, y, r, 0.0, 0.0, &fi, &fj) && fi == bi && fj == bj,
          "first overlap (%zu, %zu) = brute force (%zu, %zu)", fi, fj, bi, bj);
    free(x);
    free(y);
    free(r);
    gsl_rng_free(rng);
}

int main(void)
{
    test_grains();
    test_bonds();
    test_cells();
    UNIT_DONE();
}
