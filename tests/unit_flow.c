/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Flow solve (lib/flow.c) against analytical networks: square and
 * hexagonal lattices of identical conduits, conduits in series and in
 * parallel; the scaling laws k ~ r^4 and k ~ 1/l; isolated clusters
 * ignored; no inlet-outlet path gives k = 0; a specimen turned by 90
 * degrees swaps k_xx and k_yy; flow balance; analysis reuse and the PCG
 * mode against the direct solve; malformed networks rejected. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "flow.h"
#include "model.h"
#include "pore.h"
#include "unit.h"

static uint64_t rng_state = 0x9E3779B97F4A7C15ULL;
static double urand(void)
{
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 7;
    rng_state ^= rng_state << 17;
    return (double)(rng_state >> 11) / 9007199254740992.0;
}

/* Solve one direction, failing the test on an error. */
static flow_result solve(flow_solver *s, const flow_network *net, int dir)
{
    flow_result r;
    char err[512];
    int rc = flow_solve(s, net, dir, &r, err, sizeof err);
    if (rc != 0) {
        CHECK(0, "flow_solve: %s", err);
        memset(&r, 0, sizeof r);
    }
    return r;
}

static double solve_q(const flow_network *net, int dir, double *balance)
{
    flow_solver *s = flow_solver_new(FLOW_DIRECT, 1e-10, 1e-10);
    flow_result r = solve(s, net, dir);
    flow_solver_free(s);
    if (balance)
        *balance = r.balance;
    return r.q;
}

/* A specimen: grains on a (jittered) grid with identical or random bonds. */
typedef struct {
    grain_set g;
    bond_set b;
} specimen;

static void lattice(specimen *s, int nx, int ny, double a, double jitter, double pdiag,
                    int identical)
{
    double m = 0.5 * a;
    grain_set_alloc(&s->g, (size_t)(nx * ny));
    bond_set_alloc(&s->b, (size_t)(3 * nx * ny));
    s->g.box_width = 2 * m + (nx - 1) * a;
    s->g.box_height = 2 * m + (ny - 1) * a;
    for (int j = 0; j < ny; j++)
        for (int i = 0; i < nx; i++) {
            int k = j * nx + i;
            s->g.x[k] = m + i * a + jitter * a * (urand() - 0.5);
            s->g.y[k] = m + j * a + jitter * a * (urand() - 0.5);
            s->g.r[k] = 0.3 * a;
        }
    size_t nb = 0;
    for (int j = 0; j < ny; j++)
        for (int i = 0; i < nx; i++) {
            int k = j * nx + i, pair[3][2];
            int np = 0;
            if (i + 1 < nx) { pair[np][0] = k; pair[np][1] = k + 1; np++; }
            if (j + 1 < ny) { pair[np][0] = k; pair[np][1] = k + nx; np++; }
            if (i + 1 < nx && j + 1 < ny && urand() < pdiag) {
                if (urand() < 0.5) { pair[np][0] = k; pair[np][1] = k + nx + 1; }
                else { pair[np][0] = k + 1; pair[np][1] = k + nx; }
                np++;
            }
            for (int q = 0; q < np; q++) {
                s->b.a[nb] = pair[q][0];
                s->b.b[nb] = pair[q][1];
                s->b.width[nb] = identical ? 0.2 * a : 0.2 * a * (0.5 + urand());
                s->b.length[nb] = identical ? 0.1 * a : 0.1 * a * (0.5 + urand());
                s->b.gap[nb] = s->b.length[nb];
                nb++;
            }
        }
    s->b.n = nb;
}

static void spec_free(specimen *s)
{
    grain_set_free(&s->g);
    bond_set_free(&s->b);
}

/* k_yy and k_xx of a specimen (undeformed, no fracture). */
static void spec_k(const specimen *s, double cr, double cl, double t, double *kyy, double *kxx,
                   double *worst_balance)
{
    pore_network pn;
    char err[512];
    if (pore_network_build(&pn, &s->g, &s->b, err, sizeof err) != 0) {
        CHECK(0, "pore network: %s", err);
        *kyy = *kxx = 0;
        return;
    }
    double *rad = malloc(pn.nconduit * sizeof *rad), *len = malloc(pn.nconduit * sizeof *len);
    int64_t *map = malloc(pn.npore * sizeof *map);
    pore_conduit_geometry(&pn, &s->g, &s->b, NULL, NULL, cr, cl, rad, len);
    size_t nm = pore_coalesce(&pn, &s->b, NULL, map);
    flow_network net;
    pore_flow_network(&pn, map, nm, rad, len, &net);
    double W = s->g.box_width, H = s->g.box_height, by, bx;
    *kyy = flow_permeability(solve_q(&net, FLOW_DIR_Y, &by), H, W, t);
    *kxx = flow_permeability(solve_q(&net, FLOW_DIR_X, &bx), W, H, t);
    if (worst_balance)
        *worst_balance = fmax(*worst_balance, fmax(by, bx));
    flow_network_free(&net);
    free(rad);
    free(len);
    free(map);
    pore_network_free(&pn);
}

static void test_square_lattice(void)
{
    /* nx x ny grains on a square grid, spacing a, identical bonds (W, L):
     * (nx-1) x (ny-1) square pores.  For k_yy, a vertical conduit crosses
     * each horizontal bond; pore column i sees ny conduits in series (the
     * bottom row of bonds to the inlet, ny-2 internal, the top row to the
     * outlet).  Every column is identical, so each row of pores is at one
     * pressure, the horizontal conduits carry nothing, and
     *   Q = (nx - 1) g / ny,   g = pi (c_r L)^4 / (8 c_l W),
     *   k_yy = Q H / (W_box t).
     * Likewise k_xx = ((ny - 1) g / nx) W_box / (H t). */
    int nx = 7, ny = 11;
    double a = 0.5, t = 0.4;
    specimen s;
    lattice(&s, nx, ny, a, 0, 0, 1);
    double kyy, kxx, bal = 0;
    spec_k(&s, 1.0, 1.0, t, &kyy, &kxx, &bal);
    double g = pore_conductance(0.1 * a, 0.2 * a), W = s.g.box_width, H = s.g.box_height;
    CHECK_REL(kyy, (nx - 1) * g / ny * H / (W * t), 1e-12, "square lattice k_yy analytical");
    CHECK_REL(kxx, (ny - 1) * g / nx * W / (H * t), 1e-12, "square lattice k_xx analytical");
    CHECK(bal <= 1e-10, "square lattice flow balance %.3g <= 1e-10", bal);
    spec_free(&s);
}

static void test_hexagonal(void)
{
    /* Honeycomb of identical conduits g, periodic in x (n cells around, so
     * there are no side walls), with one bond in three vertical.  Levels
     * 0..2m-1 of n nodes each: vertical bonds from level 2k to 2k+1 (node
     * i to node i), zigzag bonds from level 2k+1 node i to level 2k+2 nodes
     * i and i+1 (mod n).  Every node of a level has the same surroundings,
     * so the levels are isobars and the network is a series of layers:
     * the inlet layer (n conduits), m vertical layers (n in parallel), m-1
     * zigzag layers (2n in parallel) and the outlet layer (n):
     *   1/Q = (m + 2) / (n g) + (m - 1) / (2 n g).
     * (Per period of height 3a/2 and width n sqrt(3) a this is the sheet
     * conductance g / sqrt(3) of the infinite honeycomb.)  In x there is
     * no wall, so no path: k_xx = 0. */
    int n = 12, m = 9;
    double g = 0.37;
    size_t nn = (size_t)(2 * m * n), nc = (size_t)(n * m + 2 * n * (m - 1) + 2 * n);
    flow_network net;
    flow_network_alloc(&net, nn, nc);
    size_t c = 0;
#define NODE(level, i) ((int64_t)(level) * n + ((i) % n))
    for (int k = 0; k < m; k++)
        for (int i = 0; i < n; i++) {
            net.a[c] = NODE(2 * k, i);
            net.b[c] = NODE(2 * k + 1, i);
            net.g[c++] = g;
        }
    for (int k = 0; k + 1 < m; k++)
        for (int i = 0; i < n; i++)
            for (int d = 0; d < 2; d++) {
                net.a[c] = NODE(2 * k + 1, i);
                net.b[c] = NODE(2 * k + 2, i + d);
                net.g[c++] = g;
            }
    for (int i = 0; i < n; i++) {
        net.a[c] = NODE(0, i);
        net.b[c] = WALL_BOTTOM;
        net.g[c++] = g;
        net.a[c] = NODE(2 * m - 1, i);
        net.b[c] = WALL_TOP;
        net.g[c++] = g;
    }
#undef NODE
    CHECK(c == nc, "honeycomb conduits %zu", c);
    double bal;
    double q = solve_q(&net, FLOW_DIR_Y, &bal);
    double want = 1.0 / ((m + 2) / (n * g) + (m - 1) / (2.0 * n * g));
    CHECK_REL(q, want, 1e-12, "hexagonal network conductance analytical");
    CHECK(bal <= 1e-10, "hexagonal flow balance %.3g", bal);
    /* High contrast: the zigzag layer in the middle 1e-9 times narrower in
     * conductance (as conduits across nearly touching grains are): the
     * same layer sum with 1/(2 n g 1e-9) for that layer.  The pressure
     * drop across the wide inlet layer is ~1e-9, where 1 - p loses nine
     * digits; the flows are computed without forming it (flow.c). */
    int mid = m / 2;
    size_t z0 = (size_t)(n * m) + (size_t)(2 * n * (mid - 1));
    for (size_t k = z0; k < z0 + (size_t)(2 * n); k++)
        net.g[k] = 1e-9 * g;
    q = solve_q(&net, FLOW_DIR_Y, &bal);
    want = 1.0 / ((m + 2) / (n * g) + (m - 2) / (2.0 * n * g) + 1 / (2.0 * n * g * 1e-9));
    CHECK_REL(q, want, 1e-12, "hexagonal network with a 1e-9 bottleneck layer analytical");
    CHECK(bal <= 1e-10, "bottleneck flow balance %.3g", bal);
    flow_solver *s = flow_solver_new(FLOW_DIRECT, 1e-10, 1e-10);
    flow_result r = solve(s, &net, FLOW_DIR_X);
    CHECK(r.connected == 0 && r.q == 0 && !isnan(r.q),
          "no inlet-outlet path (no side walls): not connected, q = 0, not NaN");
    /* All outlet conduits closed: no path either. */
    for (size_t k = 0; k < nc; k++)
        if (net.b[k] == WALL_TOP)
            net.g[k] = 0;
    r = solve(s, &net, FLOW_DIR_Y);
    CHECK(r.connected == 0 && r.q == 0, "outlet conduits closed: not connected, q = 0");
    flow_solver_free(s);
    flow_network_free(&net);
}

static void test_series_parallel(void)
{
    /* Series: inlet -g3- node 0 -g1- node 1 -g4- outlet.
     * Parallel: the same with a second conduit g2 between nodes 0 and 1. */
    double g1 = 0.3, g2 = 1.7, g3 = 2.5, g4 = 0.9;
    flow_network net;
    flow_network_alloc(&net, 2, 4);
    int64_t a[4] = {0, 0, 1, 0}, b[4] = {WALL_BOTTOM, 1, WALL_TOP, 1};
    double gg[4] = {g3, g1, g4, g2};
    memcpy(net.a, a, sizeof a);
    memcpy(net.b, b, sizeof b);
    memcpy(net.g, gg, sizeof gg);
    net.ncond = 3;
    flow_solver *s = flow_solver_new(FLOW_DIRECT, 1e-10, 1e-10);
    flow_result r = solve(s, &net, FLOW_DIR_Y);
    CHECK_REL(r.q, 1 / (1 / g3 + 1 / g1 + 1 / g4), 1e-14, "conduits in series: 1/Q = sum 1/g");
    double p[2];
    flow_solver_pressures(s, 2, p);
    CHECK_REL(p[0], 1 - r.q / g3, 1e-14, "series: pressure after the first conduit");
    net.ncond = 4;
    r = solve(s, &net, FLOW_DIR_Y);
    CHECK_REL(r.q, 1 / (1 / g3 + 1 / (g1 + g2) + 1 / g4), 1e-14,
              "conduits in parallel: conductances add");
    CHECK(r.analyzed, "a new conduit between the same nodes is a new pattern (analysis)");
    /* The same pair joined twice is one matrix entry; the solve is the
     * same as with a single conduit g1 + g2. */
    net.ncond = 3;
    net.g[1] = g1 + g2;
    flow_result r1 = solve(s, &net, FLOW_DIR_Y);
    CHECK_REL(r1.q, r.q, 1e-14, "two parallel conduits = one with the summed conductance");
    flow_solver_free(s);
    flow_network_free(&net);
}

static void test_scaling(void)
{
    specimen s;
    lattice(&s, 23, 31, 0.5, 0.3, 0.5, 0);
    double k0y, k0x, ky, kx, bal = 0, sc = 1.7;
    spec_k(&s, 1, 1, 0.5, &k0y, &k0x, &bal);
    spec_k(&s, sc, 1, 0.5, &ky, &kx, &bal);
    CHECK_REL(ky, k0y * pow(sc, 4), 1e-12, "radii x s: k_yy x s^4");
    CHECK_REL(kx, k0x * pow(sc, 4), 1e-12, "radii x s: k_xx x s^4");
    spec_k(&s, 1, sc, 0.5, &ky, &kx, &bal);
    CHECK_REL(ky, k0y / sc, 1e-12, "lengths x s: k_yy / s");
    CHECK_REL(kx, k0x / sc, 1e-12, "lengths x s: k_xx / s");
    CHECK(bal <= 1e-10, "random specimen flow balance %.3g <= 1e-10", bal);
    CHECK(k0y > 0 && k0x > 0, "random specimen: k_yy %.6g, k_xx %.6g", k0y, k0x);

    /* Turned by 90 degrees counter-clockwise: (x, y) -> (H - y, x), box
     * W x H -> H x W.  Old x flow becomes new y flow. */
    specimen r;
    grain_set_alloc(&r.g, s.g.n);
    bond_set_alloc(&r.b, s.b.n);
    r.g.box_width = s.g.box_height;
    r.g.box_height = s.g.box_width;
    for (size_t k = 0; k < s.g.n; k++) {
        r.g.x[k] = s.g.box_height - s.g.y[k];
        r.g.y[k] = s.g.x[k];
        r.g.r[k] = s.g.r[k];
    }
    memcpy(r.b.a, s.b.a, s.b.n * sizeof *r.b.a);
    memcpy(r.b.b, s.b.b, s.b.n * sizeof *r.b.b);
    memcpy(r.b.width, s.b.width, s.b.n * sizeof *r.b.width);
    memcpy(r.b.length, s.b.length, s.b.n * sizeof *r.b.length);
    memcpy(r.b.gap, s.b.gap, s.b.n * sizeof *r.b.gap);
    double rky, rkx;
    spec_k(&r, 1, 1, 0.5, &rky, &rkx, NULL);
    CHECK_REL(rky, k0x, 1e-12, "turned 90 degrees: new k_yy = old k_xx");
    CHECK_REL(rkx, k0y, 1e-12, "turned 90 degrees: new k_xx = old k_yy");
    spec_free(&r);
    spec_free(&s);
}

static void test_isolated(void)
{
    /* A random specimen's network, then the same with two extra clusters:
     * a triangle of pores joined to nothing, and a chain hanging from the
     * inlet only (touches one reservoir).  Both are left out; Q is the
     * same. */
    specimen s;
    lattice(&s, 15, 19, 0.5, 0.3, 0.5, 0);
    pore_network pn;
    char err[512];
    pore_network_build(&pn, &s.g, &s.b, err, sizeof err);
    double *rad = malloc(pn.nconduit * sizeof *rad), *len = malloc(pn.nconduit * sizeof *len);
    int64_t *map = malloc(pn.npore * sizeof *map);
    pore_conduit_geometry(&pn, &s.g, &s.b, NULL, NULL, 1, 1, rad, len);
    size_t nm = pore_coalesce(&pn, &s.b, NULL, map);
    flow_network net, big;
    pore_flow_network(&pn, map, nm, rad, len, &net);
    flow_network_alloc(&big, net.nnode + 6, net.ncond + 6);
    memcpy(big.a, net.a, net.ncond * sizeof *big.a);
    memcpy(big.b, net.b, net.ncond * sizeof *big.b);
    memcpy(big.g, net.g, net.ncond * sizeof *big.g);
    int64_t n0 = (int64_t)net.nnode;
    int64_t ea[6] = {n0, n0 + 1, n0 + 2, n0 + 3, n0 + 4, n0 + 5};
    int64_t eb[6] = {n0 + 1, n0 + 2, n0, WALL_BOTTOM, n0 + 3, n0 + 4};
    for (int k = 0; k < 6; k++) {
        big.a[net.ncond + (size_t)k] = ea[k];
        big.b[net.ncond + (size_t)k] = eb[k];
        big.g[net.ncond + (size_t)k] = 0.5 + k;
    }
    double b1, b2;
    double q = solve_q(&net, FLOW_DIR_Y, &b1), qb = solve_q(&big, FLOW_DIR_Y, &b2);
    CHECK_REL(qb, q, 1e-12, "isolated cluster and inlet-only chain ignored: same Q");
    flow_solver *sv = flow_solver_new(FLOW_DIRECT, 1e-10, 1e-10);
    flow_result r = solve(sv, &big, FLOW_DIR_Y);
    CHECK(r.nodes == net.nnode, "the 6 cluster nodes are left out (%zu of %zu solved)", r.nodes,
          big.nnode);
    /* Closing every conduit of one pore isolates it: left out, k finite. */
    int64_t victim = net.a[0];
    for (size_t c = 0; c < big.ncond; c++)
        if (big.a[c] == victim || big.b[c] == victim)
            big.g[c] = 0;
    r = solve(sv, &big, FLOW_DIR_Y);
    CHECK(r.connected && r.nodes == net.nnode - 1 && isfinite(r.q) && r.q > 0,
          "a pore cut off by closed conduits is left out (%zu solved)", r.nodes);
    flow_solver_free(sv);
    flow_network_free(&big);
    flow_network_free(&net);
    free(rad);
    free(len);
    free(map);
    pore_network_free(&pn);
    spec_free(&s);
}

static void test_reuse_and_pcg(void)
{
    /* A random network solved for a sequence of slightly changed
     * conductances (as between frames): the direct solver analyses once
     * and factors every time; PCG, preconditioned by the last factor,
     * agrees with it and factors less often. */
    specimen s;
    lattice(&s, 40, 50, 0.5, 0.3, 0.5, 0);
    pore_network pn;
    char err[512];
    pore_network_build(&pn, &s.g, &s.b, err, sizeof err);
    double *rad = malloc(pn.nconduit * sizeof *rad), *len = malloc(pn.nconduit * sizeof *len);
    int64_t *map = malloc(pn.npore * sizeof *map);
    pore_conduit_geometry(&pn, &s.g, &s.b, NULL, NULL, 1, 1, rad, len);
    size_t nm = pore_coalesce(&pn, &s.b, NULL, map);
    flow_network net;
    pore_flow_network(&pn, map, nm, rad, len, &net);
    double *g0 = malloc(net.ncond * sizeof *g0);
    memcpy(g0, net.g, net.ncond * sizeof *g0);
    flow_solver *d = flow_solver_new(FLOW_DIRECT, 1e-10, 1e-10),
                *p = flow_solver_new(FLOW_PCG, 1e-10, 1e-10);
    double worst = 0, worst_bal = 0;
    int frames = 12, pcg_iters = 0;
    for (int f = 0; f < frames; f++) {
        for (size_t c = 0; c < net.ncond; c++)
            net.g[c] = g0[c] * pow(1 + 0.01 * f * (urand() - 0.5), 4);
        flow_result rd = solve(d, &net, FLOW_DIR_Y), rp = solve(p, &net, FLOW_DIR_Y);
        worst = fmax(worst, fabs(rp.q - rd.q) / rd.q);
        worst_bal = fmax(worst_bal, fmax(rd.balance, rp.balance));
        pcg_iters += rp.iterations;
    }
    CHECK(flow_solver_analyses(d) == 1 && flow_solver_factorizations(d) == frames,
          "direct: 1 analysis, %d factorizations (got %ld, %ld)", frames,
          flow_solver_analyses(d), flow_solver_factorizations(d));
    CHECK(flow_solver_analyses(p) == 1 && flow_solver_factorizations(p) < frames,
          "pcg: 1 analysis, %ld factorizations for %d solves, %d iterations",
          flow_solver_factorizations(p), frames, pcg_iters);
    CHECK(worst <= 1e-9, "pcg (tol 1e-10) vs direct: worst relative difference in Q %.3g <= 1e-9",
          worst);
    CHECK(worst_bal <= 1e-10, "flow balance of all solves %.3g <= 1e-10", worst_bal);
    /* Topology change (a conduit dropped, as by coalescence): new analysis. */
    net.ncond--;
    flow_result r = solve(d, &net, FLOW_DIR_Y);
    CHECK(r.analyzed && flow_solver_analyses(d) == 2, "topology change: new analysis");
    /* Malformed networks. */
    net.ncond++;
    flow_result rr;
    double keep = net.g[3];
    net.g[3] = -1;
    CHECK(flow_solve(d, &net, FLOW_DIR_Y, &rr, err, sizeof err) == DEM_EDATA && strstr(err, "conductance"),
          "negative conductance rejected: %s", err);
    net.g[3] = NAN;
    CHECK(flow_solve(d, &net, FLOW_DIR_Y, &rr, err, sizeof err) == DEM_EDATA, "NaN conductance rejected");
    net.g[3] = keep;
    int64_t kb = net.b[5];
    net.b[5] = (int64_t)net.nnode;
    CHECK(flow_solve(d, &net, FLOW_DIR_Y, &rr, err, sizeof err) == DEM_EDATA && strstr(err, "neither"),
          "conduit to a missing node rejected: %s", err);
    net.b[5] = -7;
    CHECK(flow_solve(d, &net, FLOW_DIR_Y, &rr, err, sizeof err) == DEM_EDATA,
          "conduit to an unknown wall code rejected");
    net.b[5] = kb;
    flow_solver_free(d);
    flow_solver_free(p);
    free(g0);
    flow_network_free(&net);
    free(rad);
    free(len);
    free(map);
    pore_network_free(&pn);
    spec_free(&s);
}

int main(void)
{
    test_square_lattice();
    test_hexagonal();
    test_series_parallel();
    test_scaling();
    test_isolated();
    test_reuse_and_pcg();
    UNIT_DONE();
}
