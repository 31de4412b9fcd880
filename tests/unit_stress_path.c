/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Non-proportional loading (docs/MODEL-mechanics.md): the affine critical
 * factors of the bond envelope (Fig. 6) and of grain fracture (Eq. 3)
 * against the proportional ones and against a brute-force scan of the
 * path; the path-file reader (each error its own check, with file:line);
 * and, on fixtures/cement_small.dem, (1) the two-load solve against two
 * separate proportional solves (1e-10), (2) a two-stage path against the
 * concatenation of two single-stage runs on the same system (the second
 * held at the first's end): the same events, load factors to 1e-8. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bond.h"
#include "events.h"
#include "mech.h"
#include "model.h"
#include "stress_path.h"
#include "records.h"
#include "stream.h"
#include "unit.h"
#include "util.h"

static grain_set g;
static bond_set b;

/* f = |tau| - h(sigma) along the path (Fig. 6, bond.c) */
static double past_envelope(const bond_material *m, double s0, double t0, double s1, double t1,
                            double lam)
{
    double s = s0 + lam * s1, t = fabs(t0 + lam * t1);
    double h = s > 0 ? m->Cs * (1 - s / m->Ct) : m->Cs + m->friction_slope * (-s);
    return t - h;
}

static double rnd(unsigned *seed)
{
    *seed = *seed * 1103515245u + 12345u;
    return ((*seed >> 8) & 0xffff) / 65535.0;
}

static void affine_factors(void)
{
    bond_material m;
    bond_material_defaults(&m);
    /* nothing held: the proportional factor */
    double worst = 0;
    int both_inf = 1;
    unsigned seed = 7;
    for (int i = 0; i < 2000; i++) {
        double a = 40 * (rnd(&seed) - 0.5), t = 40 * (rnd(&seed) - 0.5);
        int wall = i % 7 == 0;
        double lp = bond_load_factor(&m, a, fabs(t), wall);
        double la = bond_load_factor_affine(&m, 0, 0, a, t, wall, 0);
        if (isinf(lp) || isinf(la))
            both_inf &= isinf(lp) && isinf(la);
        else
            worst = fmax(worst, fabs(la - lp) / lp);
    }
    CHECK(worst <= 1e-14 && both_inf,
          "affine factor with nothing held = bond_load_factor over 2000 rays (worst rel %.3g, "
          "infinite alike %d)", worst, both_inf);
    /* with a held part and a lower end: on the envelope at the factor, inside before it
     * (a scan of 4000 points), or inside all along up to 1e4 when infinite */
    int bad = 0, finite = 0, at_lo = 0;
    for (int fs = 0; fs < 2; fs++) {
        m.friction_slope = fs ? 0.5 : 0;
        for (int i = 0; i < 1500; i++) {
            double s0 = 16 * (rnd(&seed) - 0.6), t0 = 16 * (rnd(&seed) - 0.5);
            double s1 = 4 * (rnd(&seed) - 0.5), t1 = 4 * (rnd(&seed) - 0.5);
            double lo = i % 3 ? 0 : 2 * rnd(&seed);
            double l = bond_load_factor_affine(&m, s0, t0, s1, t1, 0, lo);
            double end = isfinite(l) ? l : 1e4;
            if (isfinite(l)) {
                finite++;
                if (l == lo && past_envelope(&m, s0, t0, s1, t1, lo) >= 0) {
                    at_lo++;
                    continue;
                }
                bad += !(fabs(past_envelope(&m, s0, t0, s1, t1, l)) <= 1e-9 * m.Cs) || l < lo;
            }
            for (int k = 0; k < 4000; k++) {
                double lam = lo + (end - lo) * k / 4000.0;
                bad += past_envelope(&m, s0, t0, s1, t1, lam) >= 1e-12 * m.Cs;
            }
        }
    }
    CHECK(bad == 0 && finite > 300 && at_lo > 10,
          "affine bond factor: on the envelope at it, inside before it (3000 paths, %d finite, "
          "%d already beyond at lo, %d violations)", finite, at_lo, bad);
    m.friction_slope = 0;
    /* wall bonds: sigma reaching Ct */
    CHECK(fabs(bond_load_factor_affine(&m, 4, 0, 2, 0, 1, 0) - 3) < 1e-15 &&
              bond_load_factor_affine(&m, 12, 0, -1, 0, 1, 0.5) == 0.5 &&
              isinf(bond_load_factor_affine(&m, 4, 0, -2, 0, 1, 0)),
          "affine wall factor: (10 - 4) / 2 = 3; beyond at lo: lo; closing: never");
    /* grains (Eq. 3): limit Cg pi r */
    double lim = m.Cg * 3.14159265358979323846 * 0.5;
    CHECK(fabs(grain_load_factor_affine(&m, 0.5, 10, 2, 0) - (lim - 10) / 2) <= 1e-15 * lim &&
              grain_load_factor_affine(&m, 0.5, lim, 0, 0) == 0 &&
              isinf(grain_load_factor_affine(&m, 0.5, 10, -1, 0)) &&
              fabs(grain_load_factor_affine(&m, 0.5, 0, 3, 0) -
                   grain_load_factor(&m, 0.5, 3)) <= 1e-15 * lim,
          "affine grain factor: (limit - c0) / c1; at the limit: 0; unloading: never; nothing "
          "held: grain_load_factor");
}

/* mech_envelope_clear (the search's skip of a bond that cannot be the next
 * event): never says clear below the exact factor, and says it for most
 * paths whose factor is above 2 c (not a test that cannot fail) */
static void envelope_clear(void)
{
    bond_material m;
    bond_material_defaults(&m);
    unsigned seed = 11;
    int wrong = 0, far = 0, cleared_far = 0, cleared = 0;
    /* friction slopes 0, 0.5 and 3 (above Cs / Ct = 2: h is not concave,
     * the crossing of sigma = 0 is where g peaks) */
    for (int fs = 0; fs < 3; fs++) {
        m.friction_slope = fs == 2 ? 3 : fs ? 0.5 : 0;
        for (int i = 0; i < 3000; i++) {
            double s0 = 16 * (rnd(&seed) - 0.6), t0 = 16 * (rnd(&seed) - 0.5);
            double s1 = 4 * (rnd(&seed) - 0.5), t1 = 4 * (rnd(&seed) - 0.5);
            double lo = i % 3 ? 0 : 2 * rnd(&seed), c = lo + 10 * rnd(&seed);
            int wall = i % 7 == 0;
            double l = bond_load_factor_affine(&m, s0, t0, s1, t1, wall, lo);
            int clear = mech_envelope_clear(&m, s0, t0, s1, t1, wall, lo, c);
            cleared += clear;
            wrong += clear && !(l > c);
            if (l > 2 * c && c > lo)
                far++, cleared_far += clear;
        }
    }
    /* by hand, friction slope 3: sigma -1 -> 1 and |tau| 22.6 -> 17.6 on [0, 2]; g =
     * -0.4 at both ends, +0.1 at sigma = 0 (lambda 1): fails at 0.8 */
    double lk = bond_load_factor_affine(&m, -1, 22.6, 1, -2.5, 0, 0);
    int kink = !mech_envelope_clear(&m, -1, 22.6, 1, -2.5, 0, 0, 2) && fabs(lk - 0.8) < 1e-12;
    m.friction_slope = 0;
    CHECK(kink, "mech_envelope_clear: not clear on [0, 2] for a path inside the envelope at both "
                "ends and beyond it at sigma = 0 (factor %.15g = 0.8)", lk);
    CHECK(wrong == 0 && cleared > 500 && cleared_far > far / 2,
          "mech_envelope_clear: never below the exact factor over 9000 paths (%d wrong), clear "
          "for %d, and for %d of the %d with a factor above 2 c", wrong, cleared, cleared_far,
          far);
    CHECK(!mech_envelope_clear(&m, 4, 0, 2, 0, 1, 0, 3) &&
              mech_envelope_clear(&m, 4, 0, 2, 0, 1, 0, 2.9) &&
              !mech_envelope_clear(&m, 0, 0, 1, 1, 0, 1, 1) &&
              !mech_envelope_clear(&m, 0, 0, 1, 1, 0, 0, INFINITY),
          "mech_envelope_clear: a wall bond of factor 3 is clear below 3, not at it; no "
          "interval (c <= lo) or an infinite c: not clear");
}

static void parse_ok(void)
{
    stress_path p;
    char err[512];
    const char *text = "# a lab path\nkind\tuntil\ttarget\n\nhold\t1\t1\nhydrostatic\tstress\t5\n"
                       "axial\tfailures\t20\nunload-axial\tstress\t6\nlateral\tstress\t10\n"
                       "axial\tnone\t-\n";
    dem_status st = path_parse(&p, text, "lab.tsv", err, sizeof err);
    CHECK(st == DEM_OK && p.n == 5 && p.start_axial == 1 && p.start_lateral == 1 &&
              p.stage[0].kind == STAGE_HYDROSTATIC && p.stage[0].target == 5 &&
              p.stage[0].line == 5 && p.stage[1].until == UNTIL_FAILURES &&
              p.stage[1].target == 20 && p.stage[2].da == -1 && p.stage[2].dl == 0 &&
              p.stage[3].da == 0 && p.stage[3].dl == 1 && p.stage[4].until == UNTIL_NONE,
          "path_parse: a hold row and 5 stages with kinds, directions, targets and lines (%s)",
          st ? err : "ok");
    CHECK(st == DEM_OK && path_measure(&p.stage[0], 2, 4) == 3 &&
              path_measure(&p.stage[3], 2, 4) == 4 && path_rate(&p.stage[2], 4) == -0.25,
          "path_measure: mean for hydrostatic, the ramped stress otherwise; rate -1/W unloading");
    path_free(&p);
}

static void parse_bad(const char *what, const char *text, const char *want)
{
    stress_path p;
    char err[512] = "";
    dem_status st = path_parse(&p, text, "p.tsv", err, sizeof err);
    CHECK(st == DEM_EDATA && strstr(err, want) != NULL, "path_parse %s: '%s' in '%s'", what, want,
          err);
}

/* Build the fixture's system for a loading. */
static int build(mech_system *m, int loading, double ratio, double confinement)
{
    bond_material mat;
    bond_material_defaults(&mat);
    mech_options o = {.loading = loading, .ratio = ratio, .confinement = confinement};
    char err[512];
    int st = mech_build(m, &g, &b, &mat, &o, err, sizeof err);
    if (st)
        printf("not ok - mech_build: %s\n", err);
    return st;
}

static double maxabs(const double *u, size_t n)
{
    double w = 0;
    for (size_t j = 0; j < n; j++)
        w = fmax(w, fabs(u[j]));
    return w;
}

/* u_c + lambda u of the confined system = the biaxial solution at the same
 * stresses (the ratio (S + lambda / W) / S, the load S W + lambda). */
static void two_loads(void)
{
    mech_system c, p;
    double S = 3, lam = 17;
    if (build(&c, LOADING_CONFINED, 4, S))
        return;
    double W = c.box_width, sa = S + lam / W;
    if (build(&p, LOADING_BIAXIAL, sa / S, 0)) {
        mech_free(&c);
        return;
    }
    size_t n = c.ndof;
    double *u = calloc(n, sizeof *u), *uc = calloc(n, sizeof *uc), *up = calloc(n, sizeof *up);
    double r1, r2, r3;
    char err[512];
    int st = mech_solve_pair(&c, u, uc, &r1, &r2, err, sizeof err) ||
             mech_solve(&p, up, &r3, err, sizeof err);
    double d = 0;
    for (size_t j = 0; j < n; j++) {
        double ut = uc[j] + lam * u[j];
        d = fmax(d, fabs(ut - sa * W * up[j]));
        up[j] *= sa * W;
    }
    CHECK(!st && n == p.ndof && d <= 1e-10 * maxabs(up, n) && r1 < 1e-12 && r2 < 1e-12,
          "confined S=3 at lambda 17: u_c + lambda u = the biaxial solution at ratio %.6g, load "
          "%.6g (max diff %.3g of %.3g; residuals %.2g %.2g)", sa / S, sa * W, d, maxabs(up, n),
          r1, r2);
    free(u), free(uc), free(up);
    mech_free(&c);
    mech_free(&p);
}

static size_t run_path(mech_system *m, const char *text, event_record **rows, event_stats *es)
{
    stress_path path;
    char err[512], msg[512] = "";
    *rows = NULL;
    if (path_parse(&path, text, "t.tsv", err, sizeof err)) {
        printf("not ok - path_parse: %s\n", err);
        return 0;
    }
    event_options o;
    event_options_defaults(&o);
    o.path = &path;
    o.frames_every = 0;
    dem_stream out;
    dem_stream_init(&out);
    int st = events_run(m, &o, &out, es, msg, sizeof msg);
    event_records ev = {0};
    size_t n = 0;
    if ((st == 0 || st == EXIT_COLLAPSE) &&
        records_read_events(&out, m->ngrain, m->nbond, 1, &ev, err, sizeof err) == 0) {
        n = ev.n;
        *rows = malloc((n ? n : 1) * sizeof **rows);
        memcpy(*rows, ev.row, n * sizeof **rows);
    } else
        printf("# run: %d %s\n", st, msg);
    event_records_free(&ev);
    dem_stream_free(&out);
    path_free(&path);
    return n;
}

static void concatenation(void)
{
    mech_system m1, m2;
    if (build(&m1, LOADING_BIAXIAL, 4, 0) || build(&m2, LOADING_BIAXIAL, 4, 0))
        return;
    event_record *ab, *a, *bb;
    event_stats e1, e2, e3;
    size_t nab = run_path(&m1, "kind\tuntil\ttarget\nhydrostatic\tstress\t4\n"
                               "axial\tfailures\t8\nunload-axial\tstress\t5\n", &ab, &e1);
    size_t na = run_path(&m2, "kind\tuntil\ttarget\nhydrostatic\tstress\t4\n"
                              "axial\tfailures\t8\n", &a, &e2);
    /* the second run starts from the first's end: held at the last failure's stresses */
    char text[256];
    snprintf(text, sizeof text, "kind\tuntil\ttarget\nhold\t%.17g\t%.17g\nunload-axial\tstress\t5\n",
             na ? a[na - 1].axial_stress : 0, na ? a[na - 1].lateral_stress : 0);
    size_t nb = run_path(&m2, text, &bb, &e3);
    int same = nab == na + nb && na >= 8 && nb > 0;
    double worst = 0;
    for (size_t i = 0; same && i < nab; i++) {
        const event_record *x = i < na ? a + i : bb + (i - na), *y = ab + i;
        same &= x->element == y->element && x->mode == y->mode;
        double s = fmax(fabs(y->load_factor), 1e-300);
        worst = fmax(worst, fabs(x->load_factor - y->load_factor) / s);
        worst = fmax(worst, fabs(x->axial_stress - y->axial_stress) / fabs(y->axial_stress));
    }
    CHECK(same && worst <= 1e-8 && e1.stop == EVENT_STOP_PATH_END && e1.stages == 3,
          "two-stage path = the concatenation of its stages on one system: %zu = %zu + %zu "
          "events, same elements and modes, load factors and stresses to %.3g (<= 1e-8), stop "
          "%s after %ld stages", nab, na, nb, worst, event_stop_name(e1.stop), e1.stages);
    size_t cascade = 0;
    for (size_t i = 0; i < nb; i++)
        cascade += bb[i].load_factor == 0;
    CHECK(cascade > 0 && e3.cascade == (long)cascade,
          "the second run begins with a cascade at lambda 0 under the held stresses (%zu events, "
          "stats %ld)", cascade, e3.cascade);
    free(ab), free(a), free(bb);
    mech_free(&m1);
    mech_free(&m2);
}

int main(void)
{
    affine_factors();
    envelope_clear();
    parse_ok();
    const char *H = "kind\tuntil\ttarget\n";
    char t[512];
    parse_bad("without a header", "hydrostatic\tstress\t5\n", "p.tsv:1: expected the header line");
    snprintf(t, sizeof t, "%shydrostatic\tstress\n", H);
    parse_bad("two fields", t, "p.tsv:2: expected 3 tab-separated fields");
    snprintf(t, sizeof t, "%s# c\ntriaxial\tstress\t5\n", H);
    parse_bad("an unknown kind", t, "p.tsv:3: unknown stage kind 'triaxial'");
    snprintf(t, sizeof t, "%saxial\tstrain\t5\n", H);
    parse_bad("an unknown until", t, "p.tsv:2: unknown until 'strain'");
    snprintf(t, sizeof t, "%saxial\tstress\t-1\n", H);
    parse_bad("a negative target", t, "p.tsv:2: bad target stress '-1'");
    snprintf(t, sizeof t, "%saxial\tstress\tfive\n", H);
    parse_bad("a target not a number", t, "p.tsv:2: bad target stress 'five'");
    snprintf(t, sizeof t, "%saxial\tfailures\t0\n", H);
    parse_bad("a failure count 0", t, "p.tsv:2: bad failure count '0'");
    snprintf(t, sizeof t, "%saxial\tstress\t10\naxial\tstress\t8\n", H);
    parse_bad("a loading target below the start", t,
              "p.tsv:3: non-monotone target: axial stress 8 is not above the stage's start 10");
    snprintf(t, sizeof t, "%shydrostatic\tstress\t4\nunload-lateral\tstress\t6\n", H);
    parse_bad("an unloading target above the start", t,
              "p.tsv:3: non-monotone target: lateral stress 6 is not below the stage's start 4");
    snprintf(t, sizeof t, "%saxial\tnone\t-\nlateral\tstress\t3\n", H);
    parse_bad("a stage after until none", t, "p.tsv:3: a stage after one ramped until none");
    snprintf(t, sizeof t, "%saxial\tnone\t5\n", H);
    parse_bad("until none with a target", t, "p.tsv:2: until none takes the target '-'");
    snprintf(t, sizeof t, "%saxial\tstress\t3\nhold\t1\t1\n", H);
    parse_bad("a hold row not first", t, "p.tsv:3: a hold row may only be the first stage");
    snprintf(t, sizeof t, "%shold\t1\tx\n", H);
    parse_bad("a bad held stress", t, "p.tsv:2: bad held lateral stress 'x'");
    parse_bad("no stages", H, "p.tsv: no stages after the header line");
    parse_bad("an empty file", "# nothing\n", "p.tsv: empty path file");

    const char *fx = getenv("FIXTURES");
    char path[4096], err[1024];
    snprintf(path, sizeof path, "%s/cement_small.dem", fx ? fx : "fixtures");
    dem_stream s;
    dem_stream_init(&s);
    if (dem_read_path(&s, path, err, sizeof err) || grains_from_stream(&s, &g, 1, err, sizeof err) ||
        bonds_from_stream(&s, &g, &b, err, sizeof err)) {
        printf("not ok - read %s: %s\n", path, err);
        return 1;
    }
    two_loads();
    concatenation();
    bond_set_free(&b);
    grain_set_free(&g);
    dem_stream_free(&s);
    UNIT_DONE();
}
