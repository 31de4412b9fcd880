/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Unit tests of the cement geometry (lib/cement.c): bond width W and length
 * L on hand-computed two-, three- and four-grain cases, wall bonds, the
 * crossing rule, and planarity plus W/L invariants on random packings
 * (brute-force O(m^2) crossing check). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cement.h"
#include "pack.h"
#include "unit.h"

#define TOL 1e-14 /* relative, for the hand-computed cases */

static void set_grains(grain_set *g, size_t n, const double *xyz, double w, double h)
{
    grain_set_alloc(g, n);
    g->box_width = w;
    g->box_height = h;
    for (size_t k = 0; k < n; k++) {
        g->x[k] = xyz[3 * k];
        g->y[k] = xyz[3 * k + 1];
        g->r[k] = xyz[3 * k + 2];
    }
}

static void test_lens(void)
{
    /* Equal layers R = 0.3 at d = 0.48: the chord is at d/2 = 0.24 from
     * each centre, half chord sqrt(0.3^2 - 0.24^2) = 0.18 (3-4-5 x 0.06),
     * so W = 0.36. */
    CHECK_REL(cement_lens_width(0.3, 0.3, 0.48), 0.36, TOL, "lens W, equal layers 0.3, d 0.48");
    /* Unequal: Ra = 0.39, Rb = 0.45, d = 0.42 (the 5-12-13 and 9-12-15
     * triangles x 0.03): a = (d^2 + Ra^2 - Rb^2) / 2d = (0.1764 + 0.1521 -
     * 0.2025) / 0.84 = 0.15, half chord sqrt(0.1521 - 0.0225) = 0.36, so
     * W = 0.72 (and d - a = 0.27 = 9 x 0.03). */
    CHECK_REL(cement_lens_width(0.39, 0.45, 0.42), 0.72, TOL, "lens W, 0.39/0.45 at d 0.42");
    CHECK_REL(cement_lens_width(0.45, 0.39, 0.42), 0.72, TOL, "lens W symmetric in Ra, Rb");
    /* One layer inside the other: Ra = 1.5, Rb = 0.15, d = 1.15
     * (d + Rb = 1.3 < 1.5): the overlap is the whole small layer, whose
     * width across the line of centres is 2 Rb = 0.3. */
    CHECK_REL(cement_lens_width(1.5, 0.15, 1.15), 0.3, TOL, "lens W, contained layer = 2 Rb");
    /* The switch point d^2 = Ra^2 - Rb^2 (chord through the small centre):
     * Ra = 0.5, Rb = 0.3, d = 0.4 gives chord 2 x 0.3 = 0.6 from both sides. */
    CHECK_REL(cement_lens_width(0.5, 0.3, 0.4), 0.6, TOL, "lens W at the chord/diameter switch");
    CHECK_REL(cement_lens_width(0.5, 0.3, 0.4 * (1 + 1e-9)), 0.6, 1e-8,
              "lens W continuous past the switch");
    CHECK(cement_lens_width(0.3, 0.3, 0.6) == 0, "lens W = 0 at external tangency");
    CHECK(cement_lens_width(0.3, 0.3, 0.7) == 0, "lens W = 0 for separate layers");
    /* Wall: R = 0.3 at h = 0.24 from the wall: 2 sqrt(0.09 - 0.0576) = 0.36. */
    CHECK_REL(cement_wall_width(0.3, 0.24), 0.36, TOL, "wall W, R 0.3 at h 0.24");
    CHECK(cement_wall_width(0.3, 0.3) == 0, "wall W = 0 when the layer just touches the wall");
}

static void test_two_grains(void)
{
    /* r = 0.2 each at d = 0.48, ratio 0.25: t = 0.25 x 0.4 = 0.1, R = 0.3,
     * W = 0.36 (test_lens), gap L = 0.48 - 0.4 = 0.08.  Box 10 x 10: the
     * layers are 4.7 mm from the walls, so no wall bonds. */
    const double xyz[] = {2, 2, 0.2, 2.48, 2, 0.2};
    grain_set g;
    set_grains(&g, 2, xyz, 10, 10);
    cement_params p = {.ratio = 0.25, .l_min = 0.005};
    bond_set b;
    cement_report rep;
    char err[256];
    CHECK(cement_build(&g, &p, &b, &rep, err, sizeof err) == 0, "two grains: cement_build");
    CHECK(b.n == 1 && b.a[0] == 0 && b.b[0] == 1, "two grains: one bond 0-1 (got %zu)", b.n);
    if (b.n == 1) {
        CHECK_REL(b.width[0], 0.36, TOL, "two grains: W");
        CHECK_REL(b.gap[0], 0.08, TOL, "two grains: gap");
        CHECK_REL(b.length[0], 0.08, TOL, "two grains: L = gap above l_min");
    }
    CHECK(rep.coordination == 1 && rep.rattlers == 0 && rep.wall_bonds == 0,
          "two grains: coordination 1, no rattlers, no wall bonds");
    CHECK_REL(rep.stiffness_contrast, 1.0, TOL, "two grains: stiffness contrast 1");
    bond_set_free(&b);
    grain_set_free(&g);

    /* Touching grains r = 0.195 and 0.225 at d = 0.42 with ratio 0.5:
     * R = 2r = 0.39 and 0.45, W = 0.72 (test_lens); gap 0, so L = l_min. */
    const double xyz2[] = {2, 2, 0.195, 2.42, 2, 0.225};
    set_grains(&g, 2, xyz2, 10, 10);
    p = (cement_params){.ratio = 0.5, .l_min = 0.004};
    CHECK(cement_build(&g, &p, &b, &rep, err, sizeof err) == 0 && b.n == 1,
          "touching grains: one bond");
    if (b.n == 1) {
        CHECK_REL(b.width[0], 0.72, TOL, "touching grains: W");
        CHECK(fabs(b.gap[0]) < 1e-15, "touching grains: gap 0 (%.3g)", b.gap[0]);
        CHECK(b.length[0] == 0.004, "touching grains: L = l_min exactly");
    }
    CHECK(rep.floored == 1, "touching grains: one floored bond");
    bond_set_free(&b);
    grain_set_free(&g);

    /* Default l_min = 0.01 x mean diameter = 0.01 x 0.42 = 0.0042. */
    set_grains(&g, 2, xyz2, 10, 10);
    p = (cement_params){.ratio = 0.5, .l_min = 0};
    CHECK(cement_build(&g, &p, &b, &rep, err, sizeof err) == 0 && b.n == 1,
          "default l_min: one bond");
    CHECK_REL(rep.l_min, 0.0042, TOL, "default l_min = 0.01 x mean diameter");
    if (b.n == 1)
        CHECK_REL(b.length[0], 0.0042, TOL, "default l_min applied to L");
    bond_set_free(&b);
    grain_set_free(&g);
}

static void test_three_grains(void)
{
    /* Equilateral triangle of side 0.48, r = 0.2, ratio 0.25: three bonds
     * with W = 0.36, L = 0.08 each; coordination 2 x 3 / 3 = 2. */
    const double s = 0.48, hgt = 0.48 * sqrt(3.0) / 2;
    const double xyz[] = {3, 3, 0.2, 3 + s, 3, 0.2, 3 + s / 2, 3 + hgt, 0.2};
    grain_set g;
    set_grains(&g, 3, xyz, 10, 10);
    cement_params p = {.ratio = 0.25, .l_min = 0.005};
    bond_set b;
    cement_report rep;
    char err[256];
    CHECK(cement_build(&g, &p, &b, &rep, err, sizeof err) == 0 && b.n == 3,
          "triangle: three bonds (got %zu)", b.n);
    const int64_t wa[3] = {0, 0, 1}, wb[3] = {1, 2, 2};
    for (size_t k = 0; k < b.n && k < 3; k++) {
        CHECK(b.a[k] == wa[k] && b.b[k] == wb[k], "triangle: bond %zu is %lld-%lld", k,
              (long long)wa[k], (long long)wb[k]);
        CHECK_REL(b.width[k], 0.36, TOL, "triangle: W");
        CHECK_REL(b.length[k], 0.08, TOL, "triangle: L");
    }
    CHECK_REL(rep.coordination, 2.0, TOL, "triangle: coordination 2");
    bond_set_free(&b);
    grain_set_free(&g);

    /* Three grains with a wall: grain 0 r = 0.2 at (5, 0.24): bottom wall
     * bond W = 0.36, gap 0.24 - 0.2 = 0.04; grain 1 in the corner at
     * (0.24, 0.24): bottom and left wall bonds, both W 0.36, gap 0.04,
     * bottom (-1) before left (-3); grain 2 far from everything: rattler. */
    const double xyz2[] = {5, 0.24, 0.2, 0.24, 0.24, 0.2, 5, 5, 0.2};
    set_grains(&g, 3, xyz2, 10, 10);
    CHECK(cement_build(&g, &p, &b, &rep, err, sizeof err) == 0 && b.n == 3,
          "wall bonds: three bonds (got %zu)", b.n);
    const int64_t ca[3] = {0, 1, 1}, cb[3] = {WALL_BOTTOM, WALL_BOTTOM, WALL_LEFT};
    for (size_t k = 0; k < b.n && k < 3; k++) {
        CHECK(b.a[k] == ca[k] && b.b[k] == cb[k], "wall bond %zu: %lld to wall %lld", k,
              (long long)ca[k], (long long)cb[k]);
        CHECK_REL(b.width[k], 0.36, TOL, "wall bond W = 2 sqrt(R^2 - h^2)");
        CHECK_REL(b.gap[k], 0.04, 1e-13, "wall bond gap = h - r");
        CHECK_REL(b.length[k], 0.04, 1e-13, "wall bond L = max(gap, l_min)");
    }
    CHECK(rep.wall_bonds == 3 && rep.rattlers == 1 && rep.coordination == 0,
          "wall bonds: 3 wall bonds, 1 rattler, coordination 0");
    bond_set_free(&b);
    grain_set_free(&g);
}

static void test_crossing_rule(void)
{
    /* Rhombus: grains 0 (5, 5-a), 1 (5, 5+a), 2 (5-c, 5), 3 (5+c, 5), r =
     * 0.2, ratio 0.25 (R = 0.3, bond when d < 0.6).  a = 0.29, c = 0.28:
     * sides sqrt(a^2 + c^2) = 0.4031 (gap 0.0031), diagonals 0.58 (gap
     * 0.18) and 0.56 (gap 0.16) cross.  The rule keeps the smaller gap:
     * diagonal 2-3 stays, 0-1 goes. */
    const double a = 0.29, c = 0.28;
    const double xyz[] = {5, 5 - a, 0.2, 5, 5 + a, 0.2, 5 - c, 5, 0.2, 5 + c, 5, 0.2};
    grain_set g;
    set_grains(&g, 4, xyz, 10, 10);
    cement_params p = {.ratio = 0.25, .l_min = 0.005};
    bond_set b;
    cement_report rep;
    char err[256];
    CHECK(cement_build(&g, &p, &b, &rep, err, sizeof err) == 0, "rhombus: build");
    int has01 = 0, has23 = 0;
    for (size_t k = 0; k < b.n; k++) {
        has01 |= b.a[k] == 0 && b.b[k] == 1;
        has23 |= b.a[k] == 2 && b.b[k] == 3;
    }
    CHECK(b.n == 5 && rep.crossings_removed == 1 && has23 && !has01,
          "rhombus: the diagonal with the larger gap is removed (%zu bonds, %zu removed)", b.n,
          rep.crossings_removed);
    bond_set_free(&b);
    grain_set_free(&g);

    /* A square (a = c): equal gaps and widths, so the tie goes to the
     * smaller candidate index: 0-1 (first in a, b order) stays. */
    const double e = 0.285;
    const double xyz2[] = {5, 5 - e, 0.2, 5, 5 + e, 0.2, 5 - e, 5, 0.2, 5 + e, 5, 0.2};
    set_grains(&g, 4, xyz2, 10, 10);
    CHECK(cement_build(&g, &p, &b, &rep, err, sizeof err) == 0, "square: build");
    has01 = has23 = 0;
    for (size_t k = 0; k < b.n; k++) {
        has01 |= b.a[k] == 0 && b.b[k] == 1;
        has23 |= b.a[k] == 2 && b.b[k] == 3;
    }
    CHECK(b.n == 5 && rep.crossings_removed == 1 && has01 && !has23,
          "square: tie broken by candidate order (0-1 kept)");
    bond_set_free(&b);
    grain_set_free(&g);

    /* Segment predicate: a proper crossing, a T touch, disjoint, collinear. */
    CHECK(segments_cross(0, 0, 2, 2, 0, 2, 2, 0), "X crossing");
    CHECK(segments_cross(0, 0, 2, 0, 1, 0, 1, 1), "T touch counts");
    CHECK(!segments_cross(0, 0, 1, 0, 0, 1, 1, 1), "parallel apart");
    CHECK(segments_cross(0, 0, 2, 0, 1, 0, 3, 0), "collinear overlapping");
    CHECK(!segments_cross(0, 0, 1, 0, 2, 0, 3, 0), "collinear apart");
}

/* Brute force: no two bonds conflict; W, L, gap as recomputed. */
static void check_specimen(const grain_set *g, const bond_set *b, double ratio, double l_min,
                           const char *what)
{
    size_t crossings = 0, bad_geom = 0;
    for (size_t i = 0; i < b->n; i++)
        for (size_t j = i + 1; j < b->n; j++)
            crossings += (size_t)cement_bonds_cross(g, b, i, j);
    double worst = 0;
    for (size_t k = 0; k < b->n; k++) {
        int64_t a = b->a[k], c = b->b[k];
        double Ra = g->r[a] * (1 + 2 * ratio), w, gap;
        if (c >= 0) {
            double d = hypot(g->x[c] - g->x[a], g->y[c] - g->y[a]);
            w = cement_lens_width(Ra, g->r[c] * (1 + 2 * ratio), d);
            gap = d - g->r[a] - g->r[c];
            if (c <= a)
                bad_geom++;
        } else {
            double h = c == WALL_BOTTOM ? g->y[a]
                       : c == WALL_TOP  ? g->box_height - g->y[a]
                       : c == WALL_LEFT ? g->x[a]
                                        : g->box_width - g->x[a];
            w = 2 * sqrt(Ra * Ra - h * h);
            gap = h - g->r[a];
        }
        double L = gap > l_min ? gap : l_min;
        double e = fmax(fabs(w - b->width[k]) / w,
                        fmax(fabs(gap - b->gap[k]) / fmax(fabs(gap), 1e-3),
                             fabs(L - b->length[k]) / L));
        if (e > worst)
            worst = e;
        if (!(b->width[k] > 0 && b->length[k] > 0))
            bad_geom++;
    }
    CHECK(crossings == 0, "%s: planar, brute force over %zu bonds (%zu crossing pairs)", what,
          b->n, crossings);
    CHECK(worst < 1e-12 && bad_geom == 0, "%s: W, gap, L recomputed (worst rel %.3g)", what,
          worst);
    /* Bonds sorted by a, then b, walls last (-1, -2, -3, -4). */
    size_t unsorted = 0;
    for (size_t k = 1; k < b->n; k++) {
        int64_t k0 = b->b[k - 1] >= 0 ? b->b[k - 1] : (int64_t)g->n - b->b[k - 1];
        int64_t k1 = b->b[k] >= 0 ? b->b[k] : (int64_t)g->n - b->b[k];
        if (b->a[k - 1] > b->a[k] || (b->a[k - 1] == b->a[k] && k0 >= k1))
            unsorted++;
    }
    CHECK(unsorted == 0, "%s: bonds in (a, b) order, walls last", what);
}

static void test_random_planarity(void)
{
    const double ratios[] = {0.25, 0.25, 0.25, 0.5, 1.0};
    for (int k = 0; k < 5; k++) {
        pack_params p = {.width = 4, .height = 6, .dmin = 0.4, .dmax = 0.6, .density = 0.64,
                         .seed = (unsigned long)(11 + k), .max_iter = 100000};
        if (k == 2) { /* a wider size range and a sparse packing */
            p.dmin = 0.1;
            p.density = 0.5;
        }
        grain_set g;
        pack_report pr;
        char err[512];
        if (pack_generate(&p, &g, &pr, err, sizeof err) != 0) {
            CHECK(0, "pack for planarity: %s", err);
            continue;
        }
        cement_params cp = {.ratio = ratios[k], .l_min = 0};
        bond_set b;
        cement_report rep;
        CHECK(cement_build(&g, &cp, &b, &rep, err, sizeof err) == 0, "cement random packing");
        char what[128];
        snprintf(what, sizeof what, "seed %d, ratio %g, %zu grains, %zu removed", 11 + k,
                 ratios[k], g.n, rep.crossings_removed);
        check_specimen(&g, &b, ratios[k], rep.l_min, what);
        if (ratios[k] >= 0.5)
            CHECK(rep.crossings_removed > 0, "%s: thick layers do produce crossings", what);
        bond_set_free(&b);
        grain_set_free(&g);
    }
}

/* cement --stats: the report's figures, these keys in this order. */
static void test_print_stats(void)
{
    cement_report rep = {.bonds = 5, .grain_bonds = 3, .wall_bonds = 2, .rattlers = 1,
                         .crossings_removed = 4, .coordination = 1.5,
                         .stiffness_contrast = 3.25, .l_min = 0.005, .floored = 2};
    FILE *f = tmpfile();
    if (f)
        cement_print_stats(f, &rep);
    const char *want = "bonds\t5\nwall_bonds\t2\ncoordination\t1.5\nrattlers\t1\n"
                       "crossings_removed\t4\nstiffness_contrast\t3.25\nl_min\t0.005\n"
                       "floored\t2\n";
    const char *got = unit_file_text(f);
    CHECK(strcmp(got, want) == 0, "cement_print_stats: keys, order, values (got:\n%s)", got);
}

int main(void)
{
    test_lens();
    test_two_grains();
    test_three_grains();
    test_crossing_rule();
    test_random_planarity();
    test_print_stats();
    UNIT_DONE();
}
