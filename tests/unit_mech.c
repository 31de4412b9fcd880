/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The mechanical system (lib/mech.c) and the event loop (lib/engine/events.c) on
 * assemblies small enough to solve by hand, plus a regular triangular
 * lattice whose macroscopic modulus is known in closed form.  Each block
 * says how its expected numbers were computed. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "events.h"
#include "mech.h"
#include "unit.h"
#include "util.h"

#define SQ3 1.7320508075688772935

static bond_material mat;

static void add_bond(bond_set *b, size_t k, int64_t a, int64_t c, double w, double l, double gap)
{
    b->a[k] = a, b->b[k] = c, b->width[k] = w, b->length[k] = l, b->gap[k] = gap;
}

static int build(mech_system *m, grain_set *g, bond_set *b, int loading, double ratio)
{
    mech_options o = {.loading = loading, .ratio = ratio, .ordering = ORDERING_AMD};
    char err[512];
    int st = mech_build(m, g, b, &mat, &o, err, sizeof err);
    if (st)
        printf("# mech_build: %s\n", err);
    return st;
}

static int solve(mech_system *m, double *u)
{
    char err[512];
    double r;
    int st = mech_solve(m, u, &r, err, sizeof err);
    if (st)
        printf("# mech_solve: %s\n", err);
    return st;
}

static void spring_force(const mech_system *m, size_t k, const double *u, double *fn, double *fs)
{
    double dn, ds;
    mech_spring_disp(m, k, u, &dn, &ds);
    *fn = m->kn[k] * dn;
    *fs = m->ks[k] * ds;
}

/* Run the event loop for at most n events; returns its status. */
static int run_events(mech_system *m, long n, dem_stream *out, event_stats *st)
{
    event_options o;
    event_options_defaults(&o);
    o.max_events = n;
    o.check = 1;
    char msg[512] = "";
    int s = events_run(m, &o, out, st, msg, sizeof msg);
    if (msg[0])
        printf("# events_run: %s\n", msg);
    return s;
}

/* 1. Two grains in a vertical column between the platens (uniaxial-axial):
 * bottom wall - A - B - top wall, springs in series.  Under the unit load
 * (F_top = -1) every spring carries f_n = -1, so
 *   u_A = -1/k1, u_B = -(1/k1 + 1/k2), u_top = -(1/k1 + 1/k2 + 1/k3)
 * with k = E W / L.  No shear.  The column has unloaded rigid modes
 * (sideways translation, hinge rotations), pinned with zero force.  Grain
 * fracture (Eq. 3) of the smaller grain A first: lambda = Cg pi r_A / 1. */
static void two_grain_column(void)
{
    grain_set g;
    grain_set_alloc(&g, 2);
    g.box_width = 2, g.box_height = 4.1;
    g.x[0] = 1, g.y[0] = 0.95, g.r[0] = 0.9;  /* bottom gap 0.05 */
    g.x[1] = 1, g.y[1] = 3.0, g.r[1] = 1.0;   /* gap to A 0.15, to top 0.1 */
    bond_set b;
    bond_set_alloc(&b, 3);
    add_bond(&b, 0, 0, WALL_BOTTOM, 0.2, 0.05, 0.05);
    add_bond(&b, 1, 0, 1, 0.3, 0.15, 0.15);
    add_bond(&b, 2, 1, WALL_TOP, 0.4, 0.1, 0.1);
    mech_system m;
    CHECK(build(&m, &g, &b, LOADING_UNIAXIAL_AXIAL, 4) == 0, "column: build");
    double k1 = 200 * 0.2 / 0.05, k2 = 200 * 0.3 / 0.15, k3 = 200 * 0.4 / 0.1;
    CHECK(m.ndof == 7, "column: 2 grains x 3 + top platen = 7 dofs (got %zu)", m.ndof);
    CHECK(m.npin >= 1, "column: unloaded rigid modes pinned (%zu pins)", m.npin);
    double u[7];
    CHECK(solve(&m, u) == 0, "column: solve");
    CHECK_REL(u[m.gdof[0] + 1], -1 / k1, 1e-12, "column: u_A");
    CHECK_REL(u[m.gdof[1] + 1], -(1 / k1 + 1 / k2), 1e-12, "column: u_B");
    CHECK_REL(u[m.dof_top], -(1 / k1 + 1 / k2 + 1 / k3), 1e-12, "column: u_top");
    for (size_t k = 0; k < 3; k++) {
        double fn, fs;
        spring_force(&m, k, u, &fn, &fs);
        CHECK_REL(fn, -1.0, 1e-12, "column: spring force");
        CHECK(fabs(fs) < 1e-12, "column: no shear force (%g)", fs);
    }
    CHECK(mech_pin_force(&m, u) < 1e-12, "column: pins carry no force");
    CHECK(mech_equilibrium(&m, u) < 1e-12, "column: equilibrium");
    dem_stream out;
    dem_stream_init(&out);
    event_stats st;
    CHECK(run_events(&m, 1, &out, &st) == 0, "column: one event");
    dem_section *ev = dem_find(&out, "events");
    CHECK(ev && ev->nrow == 1, "column: events section");
    if (ev && ev->nrow == 1) {
        CHECK_REL(DEM_F(ev, 0, 1), 80 * 3.14159265358979323846 * 0.9, 1e-12,
                  "column: Eq. 3 load factor of grain A");
        CHECK(DEM_I(ev, 0, 7) == 0 && DEM_I(ev, 0, 8) == MODE_GRAIN, "column: grain 0, mode 3");
        CHECK_REL(DEM_F(ev, 0, 11), 90.0, 1e-12, "column: split parallel to the load");
        CHECK_REL(DEM_F(ev, 0, 2), DEM_F(ev, 0, 1) / 2, 1e-12, "column: axial stress lambda/W");
        CHECK_REL(DEM_F(ev, 0, 4), -DEM_F(ev, 0, 1) * u[m.dof_top] / 4.1, 1e-12,
                  "column: axial strain -u_top/H");
    }
    dem_section *fr = dem_find(&out, "frames");
    CHECK(fr && fr->nrow == 2, "column: frames 0 and 1");
    dem_stream_free(&out);
    mech_free(&m);
    grain_set_free(&g);
    bond_set_free(&b);
}

/* 2. Three equal grains in an equilateral triangle, biaxial: A (bottom
 * left, bonded to bottom and left platens), C (bottom right, bottom and
 * right), B (top, top platen).  11 dofs (9 + top + right), 11 spring
 * forces: statically determinate, so the forces follow from equilibrium
 * alone.  Moments: each grain's wall forces pass through its centre and
 * la = lb = d/2, so the moment balances fs_AB + fs_AC = fs_AB + fs_BC =
 * fs_AC + fs_BC = 0 give fs = 0 everywhere.  Top platen: f_top = -1.
 * B: x: f_AB = f_BC = f, y: sqrt3 f + 1 = 0 -> f = -1/sqrt3.  Right
 * platen: f_right = -q with q = H / (ratio W).  C, x: f_AC + f/2 - f_right
 * = 0 -> f_AC = -q + 1/(2 sqrt3).  A, C bottom: -1/2 each; left: -q.
 * Work: F.u = sum f^2 / k.  First failure: AC in tension (f_AC > 0) at
 * lambda = Ct W_AC / f_AC, crack plane vertical (90 degrees) at the AC
 * contact point. */
static void three_grain_truss(void)
{
    double r = 1, gap = 0.1, d = 2 * r + gap;
    grain_set g;
    grain_set_alloc(&g, 3);
    g.x[0] = 1, g.y[0] = 1, g.r[0] = r;
    g.x[1] = 1 + d / 2, g.y[1] = 1 + d * SQ3 / 2, g.r[1] = r;
    g.x[2] = 1 + d, g.y[2] = 1, g.r[2] = r;
    g.box_width = g.x[2] + 1;
    g.box_height = g.y[1] + 1;
    bond_set b;
    bond_set_alloc(&b, 8);
    add_bond(&b, 0, 0, 1, 0.5, gap, gap);           /* AB */
    add_bond(&b, 1, 0, 2, 0.5, gap, gap);           /* AC */
    add_bond(&b, 2, 1, 2, 0.5, gap, gap);           /* BC */
    add_bond(&b, 3, 0, WALL_BOTTOM, 0.3, 0.01, 0);  /* walls: L floored at 0.01 */
    add_bond(&b, 4, 0, WALL_LEFT, 0.3, 0.01, 0);
    add_bond(&b, 5, 2, WALL_BOTTOM, 0.3, 0.01, 0);
    add_bond(&b, 6, 2, WALL_RIGHT, 0.3, 0.01, 0);
    add_bond(&b, 7, 1, WALL_TOP, 0.3, 0.01, 0);
    mech_system m;
    CHECK(build(&m, &g, &b, LOADING_BIAXIAL, 4) == 0, "truss: build");
    CHECK(m.npin == 0, "truss: rigid, no pins (%zu)", m.npin);
    double q = g.box_height / (4 * g.box_width), f = -1 / SQ3;
    double want[8] = {f, -q + 1 / (2 * SQ3), f, -0.5, -q, -0.5, -q, -1};
    double u[11];
    CHECK(solve(&m, u) == 0, "truss: solve");
    double work = 0;
    for (size_t k = 0; k < 8; k++) {
        double fn, fs;
        spring_force(&m, k, u, &fn, &fs);
        char what[64];
        snprintf(what, sizeof what, "truss: f_n of bond %zu", k);
        CHECK_REL(fn, want[k], 1e-12, what);
        CHECK(fabs(fs) < 1e-12, "truss: f_s of bond %zu is 0 (%g)", k, fs);
        work += fn * fn / m.kn[k];
    }
    CHECK_REL(-u[m.dof_top] - q * u[m.dof_right], work, 1e-12, "truss: F.u = sum f^2/k");
    CHECK(mech_equilibrium(&m, u) < 1e-12, "truss: equilibrium");

    /* rigid motions and the hinge: no spring deformation */
    double v[11], x0 = 0.3, y0 = -0.7, w = 1e-3;
    for (int mode = 0; mode < 3; mode++) {
        memset(v, 0, sizeof v);
        for (size_t i = 0; i < 3; i++) {
            int64_t dd = m.gdof[i];
            if (mode == 0) /* rotation about (x0, y0) */
                v[dd] = -w * (g.y[i] - y0), v[dd + 1] = w * (g.x[i] - x0), v[dd + 2] = w;
            else if (mode == 1) /* translation */
                v[dd] = 0.2, v[dd + 1] = -0.1;
        }
        if (mode == 2) { /* B rotates about the AB contact point, A fixed */
            double px = m.cx[0], py = m.cy[0];
            int64_t dd = m.gdof[1];
            v[dd] = -w * (g.y[1] - py), v[dd + 1] = w * (g.x[1] - px), v[dd + 2] = w;
        }
        double dn, ds;
        mech_spring_disp(&m, mode == 2 ? 0 : 2, v, &dn, &ds);
        CHECK(fabs(dn) < 1e-15 && fabs(ds) < 1e-15, "truss: rigid mode %d deforms no bond", mode);
    }
    /* opening along n and sliding along t of bond AC (n = +x, t = +y) */
    memset(v, 0, sizeof v);
    v[m.gdof[2]] = 1e-3;
    double dn, ds;
    mech_spring_disp(&m, 1, v, &dn, &ds);
    CHECK_REL(dn, 1e-3, 1e-12, "truss: opening");
    memset(v, 0, sizeof v);
    v[m.gdof[2] + 1] = 1e-3;
    mech_spring_disp(&m, 1, v, &dn, &ds);
    CHECK(fabs(dn) < 1e-18, "truss: sliding has no opening");
    CHECK_REL(ds, 1e-3, 1e-12, "truss: sliding");

    dem_stream out;
    dem_stream_init(&out);
    event_stats st;
    int s = run_events(&m, 20, &out, &st);
    CHECK(s == 0 || s == EXIT_COLLAPSE, "truss: event loop ends defined (%d)", s);
    dem_section *ev = dem_find(&out, "events");
    CHECK(ev && ev->nrow >= 1, "truss: events recorded");
    if (ev && ev->nrow >= 1) {
        CHECK_REL(DEM_F(ev, 0, 1), 10 * 0.5 / want[1], 1e-12, "truss: lambda of AC = Ct W / f");
        CHECK(DEM_I(ev, 0, 7) == 1 && DEM_I(ev, 0, 8) == MODE_TENSILE, "truss: AC tensile");
        CHECK_REL(DEM_F(ev, 0, 9), 1 + d / 2, 1e-12, "truss: crack at the AC contact (x)");
        CHECK_REL(DEM_F(ev, 0, 11), 90.0, 1e-12, "truss: crack plane vertical");
        CHECK_REL(DEM_F(ev, 0, 3), DEM_F(ev, 0, 1) / (4 * g.box_width), 1e-12,
                  "truss: lateral stress lambda / (ratio W)");
        CHECK_REL(DEM_F(ev, 0, 6), DEM_F(ev, 0, 4) + DEM_F(ev, 0, 5), 1e-15,
                  "truss: volumetric = axial + lateral");
    }
    CHECK(st.max_imbalance < 1e-9, "truss: equilibrium at every event (%g)", st.max_imbalance);
    dem_stream_free(&out);
    mech_free(&m);
    grain_set_free(&g);
    bond_set_free(&b);
}

/* 3. Triangular lattice of equal grains, columns along y (bond directions
 * 90, 30, 150 degrees), spacing d, uniaxial-axial.  Energy per grain
 * (1/2) d^2 sum_{3 directions} [kn (n.e.n)^2 + ks (n.e.t)^2] over the cell
 * area (sqrt3/2) d^2 gives, with sum cos^2 2phi = sum sin^2 2phi = 3/2,
 *   lambda + mu = (sqrt3/2) kn,   mu = (sqrt3/4)(kn + ks)
 * (for ks = 0 the central-force result E = 2k/sqrt3, nu = 1/3: e.g.
 * Ostoja-Starzewski, Appl. Mech. Rev. 55 (2002) 35), so the plane modulus
 *   E2 = 4 mu (lambda+mu)/(lambda+2mu) = 2 sqrt3 kn (kn+ks) / (3kn+ks),
 *   nu2 = (kn - ks) / (3kn + ks).
 * Uniform rotations vanish and the affine field is in equilibrium in the
 * bulk.  With this orientation the bonds missing at a free vertical edge
 * come in mirror pairs (150, 210) whose x-force is sqrt3 [kn a + (kn+ks)
 * b/2] d with a = (exx+eyy)/2, b = (exx-eyy)/2 -- zero exactly when
 * sigma_xx = 0 -- and whose moments cancel; the bonds missing at the top
 * and bottom give y-forces only.  The platen bonds are given the stiffness
 * that supplies exactly those missing forces for the affine field, so the
 * affine field is THE solution iff nu2 is right, and the stress carried
 * across the specimen over its strain is E2 iff the lattice constants are
 * right.  Width of the specimen: (columns) x h, h = sqrt3 d / 2. */
static void hex_lattice(void)
{
    double r = 0.5, gap = 0.02, d = 2 * r + gap, h = SQ3 * d / 2, L = gap, W = 0.1;
    int ncol = 9, nrow = 8; /* ncol odd: both edge columns are of the even kind */
    double kn = 200 * W / L, ks = 400 * W / L;
    double E2 = 2 * SQ3 * kn * (kn + ks) / (3 * kn + ks), nu = (kn - ks) / (3 * kn + ks);
    /* even columns: y = y0 + d/2 + k d, k < nrow; odd: y = y0 + k d, k <= nrow */
    size_t n = 0, cap = (size_t)ncol * (nrow + 1);
    int *col = xcalloc(cap, sizeof *col), *row = xcalloc(cap, sizeof *row);
    for (int j = 0; j < ncol; j++)
        for (int k = 0; k < (j % 2 ? nrow + 1 : nrow); k++)
            col[n] = j, row[n] = k, n++;
    double y0 = 1.0, x0 = 1.0;
    grain_set g;
    grain_set_alloc(&g, n);
    for (size_t i = 0; i < n; i++) {
        g.x[i] = x0 + col[i] * h;
        g.y[i] = y0 + row[i] * d + (col[i] % 2 ? 0 : d / 2);
        g.r[i] = r;
    }
    g.box_width = x0 + (ncol - 1) * h + 1;
    g.box_height = y0 + nrow * d + 1;
    /* affine field: eyy (compression), exx = -nu eyy, about (xc, yb) */
    double eyy = -1e-3, exx = -nu * eyy, yb = 0.0;
    /* grain index by (col, row) */
    int *idx = xcalloc((size_t)ncol * (nrow + 1), sizeof *idx);
    for (size_t i = 0; i < n; i++)
        idx[col[i] * (nrow + 1) + row[i]] = (int)i;
    /* neighbours: same column +-1 row (90/270), adjacent columns +-d/2 */
    size_t nb = 0, bcap = 6 * n;
    bond_set b;
    bond_set_alloc(&b, bcap);
    double *missing_y = xcalloc(n, sizeof *missing_y);
    for (size_t i = 0; i < n; i++) {
        for (int dir = 0; dir < 6; dir++) {
            double phi = (90 + 60 * dir) * 3.14159265358979323846 / 180;
            double nx = cos(phi), ny = sin(phi);
            double xn = g.x[i] + d * nx, yn = g.y[i] + d * ny;
            int found = -1;
            for (size_t k = 0; k < n; k++)
                if (fabs(g.x[k] - xn) < 1e-9 && fabs(g.y[k] - yn) < 1e-9)
                    found = (int)k;
            if (found > (int)i)
                add_bond(&b, nb++, (int64_t)i, found, W, L, gap);
            if (found >= 0)
                continue;
            /* missing bond: its internal force on grain i (as bond end a):
             * -n fn - t fs with fn = kn d n.e.n, fs = ks d n.e.t */
            double tx = -ny, ty = nx;
            double ene = exx * nx * nx + eyy * ny * ny, ent = exx * nx * tx + eyy * ny * ty;
            double fn = kn * d * ene, fs = ks * d * ent;
            missing_y[i] += -ny * fn - ty * fs;
        }
    }
    (void)idx;
    /* platen bonds: top and bottom grains of each column */
    double utop = eyy * (g.box_height - yb) * 1.5; /* beyond every top grain */
    size_t first_wall = nb;
    for (size_t i = 0; i < n; i++) {
        int top = row[i] == (col[i] % 2 ? nrow : nrow - 1), bottom = row[i] == 0;
        if (!top && !bottom)
            continue;
        double uy = eyy * (g.y[i] - yb);
        /* wall contribution on the grain = the missing bonds' contribution:
         * top: (0, -fn_w), dn = u_top - uy; bottom: (0, fn_w), dn = uy - 0 */
        double fnw = top ? -missing_y[i] : missing_y[i];
        double dn = top ? utop - uy : uy;
        double knw = fnw / dn, lw = 0.01;
        add_bond(&b, nb++, (int64_t)i, top ? WALL_TOP : WALL_BOTTOM, knw * lw / 200, lw,
                 top ? g.box_height - g.y[i] - r : g.y[i] - r);
    }
    b.n = nb;
    CHECK(nb > first_wall, "lattice: %zu grains, %zu bonds", n, nb);
    mech_system m;
    CHECK(build(&m, &g, &b, LOADING_UNIAXIAL_AXIAL, 4) == 0, "lattice: build");
    double *u = xcalloc(m.ndof, sizeof *u);
    CHECK(solve(&m, u) == 0, "lattice: solve");
    /* the unit load scales the affine field by 1/P_affine, P_affine = the
     * total top platen force */
    double P = 0;
    for (size_t k = first_wall; k < nb; k++)
        if (b.b[k] == WALL_TOP)
            P += -(-missing_y[b.a[k]]); /* platen eq.: sum fn_w = F_top = -P */
    double s = 1.0 / P;
    /* compare with the affine field up to the pinned x translation */
    double worst = 0, umax = 0, xshift = u[m.gdof[0]] - s * exx * g.x[0];
    for (size_t i = 0; i < n; i++) {
        int64_t dd = m.gdof[i];
        double ax = s * exx * g.x[i] + xshift, ay = s * eyy * (g.y[i] - yb);
        worst = fmax(worst, fmax(fabs(u[dd] - ax), fabs(u[dd + 1] - ay)));
        worst = fmax(worst, fabs(u[dd + 2]) * r);
        umax = fmax(umax, fmax(fabs(ax), fabs(ay)));
    }
    CHECK(worst <= 1e-9 * umax, "lattice: solution is the affine field (%.3g relative)",
          worst / umax);
    /* macroscopic modulus: the mean (Love-Weber) stress of the grains with
     * all six neighbours, sigma_yy = (1/2A0) sum_bonds d n_y (n_y f_n +
     * t_y f_s), over the strain of the lattice */
    int it = idx[1 * (nrow + 1) + nrow], ib = idx[1 * (nrow + 1) + 0]; /* column 1 ends */
    double strain = (u[m.gdof[it] + 1] - u[m.gdof[ib] + 1]) / (g.y[it] - g.y[ib]);
    int *nbonds = xcalloc(n, sizeof *nbonds);
    double *syy = xcalloc(n, sizeof *syy), A0 = SQ3 / 2 * d * d;
    for (size_t k = 0; k < first_wall; k++) {
        double fn, fs, nx = m.nx[k], ny = m.ny[k], ty = nx;
        spring_force(&m, k, u, &fn, &fs);
        double c = d * ny * (ny * fn + ty * fs) / (2 * A0);
        (void)nx;
        syy[b.a[k]] += c, syy[b.b[k]] += c;
        nbonds[b.a[k]]++, nbonds[b.b[k]]++;
    }
    double stress = 0;
    size_t ninner = 0;
    for (size_t i = 0; i < n; i++)
        if (nbonds[i] == 6)
            stress += syy[i], ninner++;
    stress /= (double)ninner;
    CHECK(ninner > 20, "lattice: %zu grains with six neighbours", ninner);
    CHECK_REL(stress / strain, E2, 1e-9, "lattice: modulus = 2 sqrt3 kn (kn+ks)/(3kn+ks)");
    free(nbonds);
    free(syy);
    double lat = (u[m.gdof[idx[(ncol - 1) * (nrow + 1) + 3]]] - u[m.gdof[idx[0 * (nrow + 1) + 3]]]) /
                 ((ncol - 1) * h);
    CHECK_REL(-lat / strain, nu, 1e-9, "lattice: Poisson ratio (kn-ks)/(3kn+ks)");
    CHECK(mech_equilibrium(&m, u) < 1e-12, "lattice: equilibrium");
    free(u);
    free(missing_y);
    free(idx);
    free(col);
    free(row);
    mech_free(&m);
    grain_set_free(&g);
    bond_set_free(&b);
}

/* 4. Degenerate specimens: a rattler, a dangling chain, an inclined column
 * (a loaded mechanism: no load-bearing path), and a specimen missing a platen. */
static void degenerate(void)
{
    /* the column of test 1 plus a rattler and a dangling 2-grain chain on A */
    grain_set g;
    grain_set_alloc(&g, 5);
    g.box_width = 8, g.box_height = 4.1;
    g.x[0] = 1, g.y[0] = 0.95, g.r[0] = 0.9;
    g.x[1] = 1, g.y[1] = 3.0, g.r[1] = 1.0;
    g.x[2] = 6, g.y[2] = 2, g.r[2] = 0.5;  /* rattler */
    g.x[3] = 2.5, g.y[3] = 0.95, g.r[3] = 0.5;
    g.x[4] = 3.6, g.y[4] = 0.95, g.r[4] = 0.5;
    bond_set b;
    bond_set_alloc(&b, 5);
    add_bond(&b, 0, 0, WALL_BOTTOM, 0.2, 0.05, 0.05);
    add_bond(&b, 1, 0, 1, 0.3, 0.15, 0.15);
    add_bond(&b, 2, 1, WALL_TOP, 0.4, 0.1, 0.1);
    add_bond(&b, 3, 0, 3, 0.1, 0.1, 0.1);
    add_bond(&b, 4, 3, 4, 0.1, 0.1, 0.1);
    mech_system m;
    CHECK(build(&m, &g, &b, LOADING_UNIAXIAL_AXIAL, 4) == 0, "degenerate: build");
    CHECK(m.nrattler == 1 && m.gstatus[2] == GRAIN_RATTLER, "degenerate: one rattler");
    CHECK(m.nmechanism == 2 && m.gdof[3] < 0 && m.gdof[4] < 0,
          "degenerate: dangling chain pruned recursively (%zu)", m.nmechanism);
    double u[7];
    CHECK(m.ndof == 7 && solve(&m, u) == 0, "degenerate: solve the skeleton");
    CHECK_REL(u[m.dof_top], -(1 / 800.0 + 1 / 400.0 + 1 / 800.0), 1e-12,
              "degenerate: pruned grains change nothing");
    mech_free(&m);

    /* inclined column: B off-axis, the pair topples -> no load-bearing path */
    g.x[1] = 1.6;
    g.y[1] = 0.95 + sqrt(2.05 * 2.05 - 0.6 * 0.6);
    g.box_height = g.y[1] + 1.1;
    b.n = 3;
    CHECK(build(&m, &g, &b, LOADING_UNIAXIAL_AXIAL, 4) == 0, "inclined: build");
    {
        /* the toppling mode is pinned and the pin takes the load: mech_pin_force
         * says so (the loop stops on it, EVENT_PIN_FORCE_TOL), while the balance
         * of every dof, the pin's reaction counted, holds */
        double ui[8] = {0};
        CHECK(m.npin > 0 && m.ndof <= 8 && solve(&m, ui) == 0, "inclined: solve (%zu pins)",
              m.npin);
        double pf = mech_pin_force(&m, ui), eq = mech_equilibrium(&m, ui);
        CHECK(pf > EVENT_PIN_FORCE_TOL, "inclined: the pin carries load (%g of |F|)", pf);
        CHECK(eq < 1e-12, "inclined: equilibrium with the pin's reaction (%g)", eq);
    }
    dem_stream out;
    dem_stream_init(&out);
    event_stats st;
    event_options o;
    event_options_defaults(&o);
    char msg[256];
    int s = events_run(&m, &o, &out, &st, msg, sizeof msg);
    CHECK(s == EXIT_COLLAPSE, "inclined: collapse, exit 3 (%d: %s)", s, msg);
    CHECK(dem_find(&out, "events") && dem_find(&out, "events")->nrow == 0,
          "inclined: empty events section written");
    dem_stream_free(&out);
    mech_free(&m);

    /* biaxial with no grain on the right platen */
    g.x[1] = 1;
    g.y[1] = 3.0;
    g.box_height = 4.1;
    mech_options mo = {.loading = LOADING_BIAXIAL, .ratio = 4, .ordering = ORDERING_AMD};
    s = mech_build(&m, &g, &b, &mat, &mo, msg, sizeof msg);
    CHECK(s == EXIT_COLLAPSE && strstr(msg, "right"), "no right platen bond: exit 3 (%s)", msg);
    mech_free(&m);
    grain_set_free(&g);
    bond_set_free(&b);
}

/* assemble --stats: these keys in this order, the counts of the column. */
static void print_build_stats(void)
{
    grain_set g;
    grain_set_alloc(&g, 2);
    g.box_width = 2, g.box_height = 4.1;
    g.x[0] = 1, g.y[0] = 0.95, g.r[0] = 0.9;
    g.x[1] = 1, g.y[1] = 3.0, g.r[1] = 1.0;
    bond_set b;
    bond_set_alloc(&b, 3);
    add_bond(&b, 0, 0, WALL_BOTTOM, 0.2, 0.05, 0.05);
    add_bond(&b, 1, 0, 1, 0.3, 0.15, 0.15);
    add_bond(&b, 2, 1, WALL_TOP, 0.4, 0.1, 0.1);
    mech_system m;
    CHECK(build(&m, &g, &b, LOADING_UNIAXIAL_AXIAL, 4) == 0, "stats column: build");
    FILE *f = tmpfile();
    if (f)
        mech_print_build_stats(f, &m);
    const char *got = unit_file_text(f);
    const char *keys[] = {"grains", "bonds", "active_bonds", "dofs", "rattlers", "mechanisms",
                          "mechanisms_conditioning", "mechanisms_linkage", "pins", "nnz_K",
                          "rcond", "ordering", "factor_nnz", "factor_flops", "seconds_analyze",
                          "seconds_first_factor", "pin_rounds", "pin_suspects",
                          "pin_suspects_rigid", "seconds_factor"};
    size_t nk = sizeof keys / sizeof *keys, k = 0;
    const char *p = got;
    for (; k < nk && *p; k++) {
        size_t len = strlen(keys[k]);
        if (strncmp(p, keys[k], len) != 0 || p[len] != '\t')
            break;
        p = strchr(p, '\n');
        p = p ? p + 1 : "";
    }
    CHECK(k == nk && *p == '\0', "mech_print_build_stats: %zu keys in order, nothing else "
          "(matched %zu; got:\n%s)", nk, k, got);
    const char *head = "grains\t2\nbonds\t3\nactive_bonds\t3\ndofs\t7\nrattlers\t0\n";
    CHECK(strncmp(got, head, strlen(head)) == 0,
          "mech_print_build_stats: grains 2, bonds 3, active 3, dofs 7, rattlers 0");
    CHECK(strstr(got, "\nordering\tamd\n") != NULL, "mech_print_build_stats: ordering amd");
    mech_free(&m);
    grain_set_free(&g);
    bond_set_free(&b);
}

int main(void)
{
    bond_material_defaults(&mat);
    two_grain_column();
    three_grain_truss();
    hex_lattice();
    degenerate();
    print_build_stats();
    UNIT_DONE();
}
