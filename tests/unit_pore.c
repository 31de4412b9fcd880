/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Pore network (lib/pore.c): faces of small hand-made bond graphs checked
 * exactly (a square, a 3x3 grid, a dangling bond, a bridge, a nested
 * island), crossing bonds rejected, Euler's formula and the pore areas on
 * random specimens, deformed conduit radius, and grain-fracture
 * coalescence. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "model.h"
#include "pore.h"
#include "unit.h"

/* A specimen under construction: grains and bonds appended by hand. */
typedef struct {
    grain_set g;
    bond_set b;
} specimen;

static void spec_init(specimen *s, size_t maxg, size_t maxb, double W, double H)
{
    grain_set_alloc(&s->g, maxg);
    bond_set_alloc(&s->b, maxb);
    s->g.n = 0;
    s->b.n = 0;
    s->g.box_width = W;
    s->g.box_height = H;
}

static int64_t grain(specimen *s, double x, double y)
{
    size_t k = s->g.n++;
    s->g.x[k] = x;
    s->g.y[k] = y;
    s->g.r[k] = 0.1;
    return (int64_t)k;
}

static void bond(specimen *s, int64_t a, int64_t b)
{
    size_t k = s->b.n++;
    s->b.a[k] = a < b || b < 0 ? a : b;
    s->b.b[k] = a < b || b < 0 ? b : a;
    s->b.width[k] = 0.1;
    s->b.length[k] = 0.05;
    s->b.gap[k] = 0.05;
}

static void spec_free(specimen *s)
{
    grain_set_free(&s->g);
    bond_set_free(&s->b);
}

/* nx x ny grid of grains, spacing 1, origin (0.5, 0.5), all grid bonds. */
static void grid(specimen *s, int nx, int ny)
{
    spec_init(s, (size_t)(nx * ny), (size_t)(2 * nx * ny), nx, ny);
    for (int j = 0; j < ny; j++)
        for (int i = 0; i < nx; i++)
            grain(s, 0.5 + i, 0.5 + j);
    for (int j = 0; j < ny; j++)
        for (int i = 0; i < nx; i++) {
            if (i + 1 < nx)
                bond(s, j * nx + i, j * nx + i + 1);
            if (j + 1 < ny)
                bond(s, j * nx + i, (j + 1) * nx + i);
        }
}

static uint64_t rng_state = 88172645463325252ULL;
static double urand(void)
{
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 7;
    rng_state ^= rng_state << 17;
    return (double)(rng_state >> 11) / 9007199254740992.0;
}

/* The test's own union-find, independent of util.h's uf_find. */
static int64_t ref_find(int64_t *p, int64_t x)
{
    while (p[x] != x)
        x = p[x] = p[p[x]];
    return x;
}

static void test_square(void)
{
    specimen s;
    spec_init(&s, 4, 4, 2, 2);
    grain(&s, 0.5, 0.5);
    grain(&s, 1.5, 0.5);
    grain(&s, 1.5, 1.5);
    grain(&s, 0.5, 1.5);
    bond(&s, 0, 1);
    bond(&s, 1, 2);
    bond(&s, 2, 3);
    bond(&s, 0, 3);
    pore_network pn;
    char err[512];
    int rc = pore_network_build(&pn, &s.g, &s.b, err, sizeof err);
    CHECK(rc == 0, "square builds: %s", rc ? err : "");
    CHECK(pn.npore == 1, "4 grains in a square with 4 bonds: 1 pore (got %zu)", pn.npore);
    CHECK_REL(pn.area[0], 1.0, 1e-15, "square pore area");
    CHECK_REL(pn.x[0], 1.0, 1e-15, "square pore centroid x");
    CHECK_REL(pn.y[0], 1.0, 1e-15, "square pore centroid y");
    CHECK(pn.nconduit == 4, "4 boundary conduits (got %zu)", pn.nconduit);
    /* Bond 0 is the bottom edge, 1 right, 2 top, 3 left. */
    int64_t want[4] = {WALL_BOTTOM, WALL_RIGHT, WALL_TOP, WALL_LEFT};
    int okw = 1;
    for (size_t c = 0; c < pn.nconduit; c++)
        okw &= pn.pore_a[c] == 0 && pn.pore_b[c] == want[pn.bond[c]];
    CHECK(okw, "boundary conduits go to the nearest wall of their bond");
    pore_network_free(&pn);
    spec_free(&s);
}

static void test_grid3(void)
{
    specimen s;
    grid(&s, 3, 3);
    pore_network pn;
    char err[512];
    int rc = pore_network_build(&pn, &s.g, &s.b, err, sizeof err);
    CHECK(rc == 0, "3x3 grid builds: %s", rc ? err : "");
    CHECK(pn.npore == 4, "3x3 grid: 4 pores (got %zu)", pn.npore);
    CHECK(pn.nconduit == 12, "3x3 grid: 12 conduits (got %zu)", pn.nconduit);
    size_t internal = 0, walls[5] = {0};
    double amin = 1e9, amax = 0;
    for (size_t c = 0; c < pn.nconduit; c++) {
        if (pn.pore_b[c] >= 0)
            internal++;
        else
            walls[-pn.pore_b[c]]++;
    }
    for (size_t p = 0; p < pn.npore; p++) {
        amin = fmin(amin, pn.area[p]);
        amax = fmax(amax, pn.area[p]);
    }
    CHECK(internal == 4 && walls[1] == 2 && walls[2] == 2 && walls[3] == 2 && walls[4] == 2,
          "3x3 grid: 4 internal conduits and 2 to each wall (%zu; %zu %zu %zu %zu)", internal,
          walls[1], walls[2], walls[3], walls[4]);
    CHECK(fabs(amin - 1) < 1e-15 && fabs(amax - 1) < 1e-15, "3x3 grid: unit pore areas");
    /* Coalescence: breaking the centre grain (4) merges the 4 pores;
     * breaking a corner grain (0) merges nothing (its bonds border the
     * outside). */
    int64_t map[4];
    unsigned char broken[9] = {0};
    broken[4] = 1;
    size_t nm = pore_coalesce(&pn, &s.b, broken, map);
    CHECK(nm == 1 && map[0] == 0 && map[1] == 0 && map[2] == 0 && map[3] == 0,
          "broken centre grain: 4 pores coalesce into 1 (got %zu)", nm);
    double *rad = malloc(pn.nconduit * sizeof *rad), *len = malloc(pn.nconduit * sizeof *len);
    pore_conduit_geometry(&pn, &s.g, &s.b, NULL, NULL, 1, 1, rad, len);
    flow_network net;
    pore_flow_network(&pn, map, nm, rad, len, &net);
    CHECK(net.nnode == 1 && net.ncond == 8,
          "coalesced: the 4 conduits across the broken grain's bonds are dropped (%zu nodes, "
          "%zu conduits)",
          net.nnode, net.ncond);
    flow_network_free(&net);
    broken[4] = 0;
    broken[0] = 1;
    nm = pore_coalesce(&pn, &s.b, broken, map);
    CHECK(nm == 4, "broken corner grain: no coalescence (got %zu pores)", nm);
    broken[0] = 0;
    broken[1] = 1; /* bottom-middle: bond 1-4 separates pores 0 and 1 */
    nm = pore_coalesce(&pn, &s.b, broken, map);
    CHECK(nm == 3, "broken edge grain: 2 pores coalesce (got %zu pores)", nm);
    free(rad);
    free(len);
    pore_network_free(&pn);
    spec_free(&s);
}

static void test_dangling_bridge(void)
{
    /* Square with a grain inside bonded to one corner (dangling bond), and
     * a second square joined to the first by a bridge bond. */
    specimen s;
    spec_init(&s, 9, 10, 6, 3);
    grain(&s, 0.5, 0.5);
    grain(&s, 2.5, 0.5);
    grain(&s, 2.5, 2.5);
    grain(&s, 0.5, 2.5);
    grain(&s, 1.2, 1.0); /* 4: inside, bonded to 0 */
    grain(&s, 3.5, 0.5);
    grain(&s, 5.5, 0.5);
    grain(&s, 5.5, 2.5);
    grain(&s, 3.5, 2.5);
    bond(&s, 0, 1);
    bond(&s, 1, 2);
    bond(&s, 2, 3);
    bond(&s, 0, 3);
    bond(&s, 0, 4); /* dangling */
    bond(&s, 1, 5); /* bridge */
    bond(&s, 5, 6);
    bond(&s, 6, 7);
    bond(&s, 7, 8);
    bond(&s, 5, 8);
    pore_network pn;
    char err[512];
    int rc = pore_network_build(&pn, &s.g, &s.b, err, sizeof err);
    CHECK(rc == 0, "dangling/bridge specimen builds: %s", rc ? err : "");
    CHECK(pn.npore == 2, "dangling bond and bridge: 2 pores (got %zu)", pn.npore);
    CHECK(pn.bond_conduit[4] < 0 && pn.face_left[4] == pn.face_right[4] && pn.face_left[4] >= 0,
          "dangling bond: both sides in the same pore, no conduit");
    CHECK(pn.bond_conduit[5] < 0 && pn.face_left[5] == PORE_OUTSIDE &&
              pn.face_right[5] == PORE_OUTSIDE,
          "bridge: both sides outside, no conduit");
    CHECK(pn.nconduit == 8, "8 conduits (got %zu)", pn.nconduit);
    CHECK_REL(pn.area[pn.face_left[4]], 4.0, 1e-15, "the dangling bond does not change the area");
    CHECK(pn.ncomponent == 1, "one component");
    pore_network_free(&pn);
    spec_free(&s);
}

static void test_island(void)
{
    /* Ring of a 4x4 grid perimeter (12 grains, 12 bonds: one pore of area
     * 9) around a bonded triangle (an island with one pore). */
    specimen s;
    spec_init(&s, 15, 15, 4, 4);
    int ring[12][2] = {{0, 0}, {1, 0}, {2, 0}, {3, 0}, {3, 1}, {3, 2},
                       {3, 3}, {2, 3}, {1, 3}, {0, 3}, {0, 2}, {0, 1}};
    for (int k = 0; k < 12; k++)
        grain(&s, 0.5 + ring[k][0], 0.5 + ring[k][1]);
    for (int k = 0; k < 12; k++)
        bond(&s, k, (k + 1) % 12);
    int64_t t0 = grain(&s, 1.5, 1.5), t1 = grain(&s, 2.5, 1.5), t2 = grain(&s, 2.0, 2.5);
    bond(&s, t0, t1);
    bond(&s, t1, t2);
    bond(&s, t0, t2);
    pore_network pn;
    char err[512];
    int rc = pore_network_build(&pn, &s.g, &s.b, err, sizeof err);
    CHECK(rc == 0, "island specimen builds: %s", rc ? err : "");
    CHECK(pn.npore == 2 && pn.nisland == 1 && pn.ncomponent == 2,
          "ring with a nested triangle: 2 pores, 1 island, 2 components (%zu, %zu, %zu)",
          pn.npore, pn.nisland, pn.ncomponent);
    int64_t tri = pn.face_left[12] >= 0 && pn.area[pn.face_left[12]] < 1 ? pn.face_left[12]
                                                                        : pn.face_right[12];
    int64_t big = tri == 0 ? 1 : 0;
    CHECK_REL(pn.area[tri], 0.5, 1e-14, "island pore area (triangle 1 x 1 / 2)");
    CHECK_REL(pn.area[big], 9.0 - 0.5, 1e-14, "ring pore area minus the island");
    /* Centroid of the ring pore with the hole: (9 * (2,2) - 0.5 * (2, 11/6)) / 8.5 */
    CHECK_REL(pn.y[big], (9.0 * 2 - 0.5 * (1.5 + 1.5 + 2.5) / 3) / 8.5, 1e-14,
              "ring pore centroid accounts for the hole");
    int inner_ok = 1;
    for (size_t c = 0; c < pn.nconduit; c++)
        if (pn.bond[c] >= 12)
            inner_ok &= (pn.pore_a[c] == tri && pn.pore_b[c] == big) ||
                        (pn.pore_a[c] == big && pn.pore_b[c] == tri);
    CHECK(inner_ok && pn.nconduit == 15,
          "island conduits join the island pore to the surrounding pore, not a wall (%zu)",
          pn.nconduit);
    pore_network_free(&pn);
    spec_free(&s);
}

static void test_bad(void)
{
    specimen s;
    char err[512];
    pore_network pn;
    spec_init(&s, 4, 6, 2, 2);
    grain(&s, 0.5, 0.5);
    grain(&s, 1.5, 0.5);
    grain(&s, 1.5, 1.5);
    grain(&s, 0.5, 1.5);
    bond(&s, 0, 1);
    bond(&s, 1, 2);
    bond(&s, 2, 3);
    bond(&s, 0, 3);
    bond(&s, 0, 2);
    bond(&s, 1, 3); /* crosses 0-2 */
    int rc = pore_network_build(&pn, &s.g, &s.b, err, sizeof err);
    CHECK(rc != 0 && strstr(err, "cross"), "crossing bonds rejected: %s", rc ? err : "accepted");
    s.b.n = 5;
    s.g.x[2] = s.g.x[0];
    s.g.y[2] = s.g.y[0];
    rc = pore_network_build(&pn, &s.g, &s.b, err, sizeof err);
    CHECK(rc != 0 && strstr(err, "coincide"), "coincident centres rejected: %s",
          rc ? err : "accepted");
    spec_free(&s);
}

/* Random planar specimens: jittered grid, grid bonds dropped with
 * probability 0.25 (dangling bonds, bridges, several components, islands),
 * one diagonal per cell with probability 0.5.  Checks Euler's formula
 * V - E + F = 1 + C with V, E, C counted here independently and F = pores
 * + 1 (the outside), and, for complete grids, that the pore areas add up
 * to the area of the perimeter polygon. */
static void test_random(void)
{
    int euler_ok = 1, area_ok = 1, trials = 0;
    double worst_area = 0;
    size_t islands = 0;
    for (int t = 0; t < 40; t++) {
        int nx = 4 + (int)(urand() * 20), ny = 4 + (int)(urand() * 20);
        double drop = t % 2 ? 0.25 : 0;
        specimen s;
        spec_init(&s, (size_t)(nx * ny), (size_t)(3 * nx * ny), nx, ny);
        for (int j = 0; j < ny; j++)
            for (int i = 0; i < nx; i++)
                grain(&s, 0.5 + i + 0.2 * (urand() - 0.5), 0.5 + j + 0.2 * (urand() - 0.5));
        for (int j = 0; j < ny; j++)
            for (int i = 0; i < nx; i++) {
                int k = j * nx + i;
                if (i + 1 < nx && urand() >= drop)
                    bond(&s, k, k + 1);
                if (j + 1 < ny && urand() >= drop)
                    bond(&s, k, k + nx);
                if (i + 1 < nx && j + 1 < ny && urand() < 0.5) {
                    if (urand() < 0.5)
                        bond(&s, k, k + nx + 1);
                    else
                        bond(&s, k + 1, k + nx);
                }
            }
        pore_network pn;
        char err[512];
        if (pore_network_build(&pn, &s.g, &s.b, err, sizeof err) != 0) {
            CHECK(0, "random specimen %d: %s", t, err);
            spec_free(&s);
            continue;
        }
        trials++;
        int64_t *par = malloc(s.g.n * sizeof *par);
        int *deg = calloc(s.g.n, sizeof *deg);
        for (size_t v = 0; v < s.g.n; v++)
            par[v] = (int64_t)v;
        for (size_t e = 0; e < s.b.n; e++) {
            deg[s.b.a[e]]++;
            deg[s.b.b[e]]++;
            int64_t ra = ref_find(par, s.b.a[e]), rb = ref_find(par, s.b.b[e]);
            if (ra != rb)
                par[ra] = rb;
        }
        long V = 0, C = 0, E = (long)s.b.n;
        for (size_t v = 0; v < s.g.n; v++)
            if (deg[v]) {
                V++;
                if (ref_find(par, (int64_t)v) == (int64_t)v)
                    C++;
            }
        long F = (long)pn.npore + 1;
        if (V - E + F != 1 + C) {
            euler_ok = 0;
            printf("# specimen %d: V %ld E %ld F %ld C %ld\n", t, V, E, F, C);
        }
        islands += pn.nisland;
        if (drop == 0) {
            /* Perimeter polygon (counter-clockwise) of the complete grid. */
            double a2 = 0;
            int nper = 2 * (nx - 1) + 2 * (ny - 1);
            for (int q = 0; q < nper; q++) {
                int idx[2];
                for (int w = 0; w < 2; w++) {
                    int m = (q + w) % nper, i, j;
                    if (m < nx - 1) { i = m; j = 0; }
                    else if (m < nx - 1 + ny - 1) { i = nx - 1; j = m - (nx - 1); }
                    else if (m < 2 * (nx - 1) + ny - 1) { i = nx - 1 - (m - (nx - 1 + ny - 1)); j = ny - 1; }
                    else { i = 0; j = ny - 1 - (m - (2 * (nx - 1) + ny - 1)); }
                    idx[w] = j * nx + i;
                }
                a2 += s.g.x[idx[0]] * s.g.y[idx[1]] - s.g.x[idx[1]] * s.g.y[idx[0]];
            }
            double sum = 0;
            for (size_t p = 0; p < pn.npore; p++)
                sum += pn.area[p];
            double rel = fabs(sum - 0.5 * a2) / (0.5 * a2);
            worst_area = fmax(worst_area, rel);
            if (rel > 1e-12)
                area_ok = 0;
        }
        free(par);
        free(deg);
        pore_network_free(&pn);
        spec_free(&s);
    }
    CHECK(euler_ok && trials == 40, "Euler V - E + F = 1 + C on %d random specimens", trials);
    CHECK(area_ok, "pore areas add up to the perimeter polygon (worst rel %.3g, tol 1e-12)",
          worst_area);
    printf("# islands found in the random specimens: %zu\n", islands);
}

static void test_geometry(void)
{
    specimen s;
    spec_init(&s, 4, 4, 3, 3);
    grain(&s, 0.5, 0.5);
    grain(&s, 1.5, 0.5);
    grain(&s, 1.5, 1.5);
    grain(&s, 0.5, 1.5);
    bond(&s, 0, 1);
    bond(&s, 1, 2);
    bond(&s, 2, 3);
    bond(&s, 0, 3);
    pore_network pn;
    char err[512];
    pore_network_build(&pn, &s.g, &s.b, err, sizeof err);
    double ux[4] = {0, 0.01, 0, -0.06}, uy[4] = {0, 0.02, 0.03, 0};
    double rad[4], len[4];
    pore_conduit_geometry(&pn, &s.g, &s.b, ux, uy, 2.0, 3.0, rad, len);
    /* Bond 0 (0->1, n = +x): dn = 0.01, r = 2 (0.05 + 0.01).  Bond 1
     * (1->2, n = +y): dn = 0.03 - 0.02 = 0.01.  Bond 2 (2->3, stored a=2,
     * b=3, n = -x): dn = -(-0.06 - 0) = 0.06 opening.  Bond 3 (0->3, n =
     * +y): dn = 0, but ux3 does not count. */
    double want[4] = {2 * 0.06, 2 * 0.06, 2 * 0.11, 2 * 0.05};
    int ok = 1;
    for (size_t c = 0; c < 4; c++)
        ok &= fabs(rad[c] - want[pn.bond[c]]) < 1e-15 && fabs(len[c] - 0.3) < 1e-15;
    CHECK(ok, "deformed radius c_r (L + dn) with dn = (u_b - u_a).n, length c_l W");
    ux[1] = -0.05; /* bond 0 closes exactly: L + dn = 0 */
    pore_conduit_geometry(&pn, &s.g, &s.b, ux, uy, 1.0, 1.0, rad, len);
    double r0 = -1;
    for (size_t c = 0; c < 4; c++)
        if (pn.bond[c] == 0)
            r0 = rad[c];
    CHECK(r0 == 0 && pore_conductance(r0, 0.1) == 0, "a bond compressed by L closes its conduit");
    CHECK_REL(pore_conductance(0.1, 0.2), 3.14159265358979323846 * 1e-4 / 1.6, 1e-15,
              "Hagen-Poiseuille pi r^4 / (8 l)");
    pore_network_free(&pn);
    spec_free(&s);
}

/* The deformed geometry (--geometry updated frames): dn = |d0 + D| - |d0|
 * along the deformed line of centres.  A rigid rotation of the square by
 * 30 degrees about grain 0 leaves every conduit as packed, where the
 * small-displacement rule shortens every bond by c0 (1 - cos 30) = 0.134,
 * more than L = 0.05, and closes them all; a shear of
 * grain 1 across its bond opens that conduit by sqrt(c0^2 + s^2) - c0,
 * where the projection on the packed direction gives 0. */
static void test_geometry_updated(void)
{
    specimen s;
    spec_init(&s, 4, 4, 3, 3);
    grain(&s, 0.5, 0.5);
    grain(&s, 1.5, 0.5);
    grain(&s, 1.5, 1.5);
    grain(&s, 0.5, 1.5);
    bond(&s, 0, 1);
    bond(&s, 1, 2);
    bond(&s, 2, 3);
    bond(&s, 0, 3);
    pore_network pn;
    char err[512];
    pore_network_build(&pn, &s.g, &s.b, err, sizeof err);
    double ux[4], uy[4], rad[4], len[4], rlin[4];
    double ca = cos(3.14159265358979323846 / 6), sa = 0.5;
    for (int k = 0; k < 4; k++) {
        double x = s.g.x[k] - 0.5, y = s.g.y[k] - 0.5;
        ux[k] = ca * x - sa * y - x;
        uy[k] = sa * x + ca * y - y;
    }
    pore_conduit_geometry_updated(&pn, &s.g, &s.b, ux, uy, 2.0, 3.0, rad, len);
    pore_conduit_geometry(&pn, &s.g, &s.b, ux, uy, 2.0, 3.0, rlin, len);
    double worst = 0, worst_lin = 0;
    for (size_t c = 0; c < 4; c++) {
        worst = fmax(worst, fabs(rad[c] - 2 * 0.05));
        worst_lin = fmax(worst_lin, rlin[c]); /* 0.05 - (1 - cos 30) < 0: closed */
    }
    CHECK(worst < 1e-15, "rigid rotation by 30 deg: deformed conduits as packed (worst %.3g)",
          worst);
    CHECK(worst_lin < 1e-15 && pn.nconduit == 4,
          "the same rotation, small-displacement rule: L - c0 (1 - cos 30) < 0 closes all four (largest r %.3g)",
          worst_lin);
    double zx[4] = {0, 0, 0, 0}, zy[4] = {0, 0.3, 0, 0};
    pore_conduit_geometry_updated(&pn, &s.g, &s.b, zx, zy, 1.0, 1.0, rad, len);
    pore_conduit_geometry(&pn, &s.g, &s.b, zx, zy, 1.0, 1.0, rlin, len);
    double r_b0 = -1, rl_b0 = -1, r_b1 = -1;
    for (size_t c = 0; c < 4; c++) {
        if (pn.bond[c] == 0)
            r_b0 = rad[c], rl_b0 = rlin[c];
        if (pn.bond[c] == 1)
            r_b1 = rad[c];
    }
    /* grain 1 moves up by 0.3: bond 0 (0->1) is sheared across its packed
     * direction; bond 1 (1->2) shortens to 0.7, dn = -0.3 < -L: closed */
    CHECK_REL(r_b0, 0.05 + sqrt(1 + 0.09) - 1, 1e-14,
              "shear across a bond opens it by sqrt(c0^2 + s^2) - c0");
    CHECK(rl_b0 == 0.05, "the small-displacement rule: the same shear leaves it at L");
    CHECK(r_b1 == 0, "a bond shortened by more than L closes");
    pore_network_free(&pn);
    spec_free(&s);
}

int main(void)
{
    test_square();
    test_grid3();
    test_dangling_bridge();
    test_island();
    test_bad();
    test_random();
    test_geometry();
    test_geometry_updated();
    UNIT_DONE();
}
