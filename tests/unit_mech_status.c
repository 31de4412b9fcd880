/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Paper mode (no --contact): the tension / compression status of
 * shear-failed bonds (Kn full in compression, residual in tension) after
 * the re-solve iteration of lib/engine/events.c, on the small checked-in specimen
 * fixtures/cement_small.dem (39 grains, biaxial, ratio 4), plus the
 * not-positive-definite exit (3) forced through the mech API.  For every
 * prefix of N events: (1) every shear-failed bond's Kn is on the side its
 * dn says; (2) a fresh system built with those statuses fixed from the
 * start gives the same displacements (1e-10) and, run for one event, the
 * same N-th event (element, mode, load factor 1e-10) with no status
 * iteration; (3) over the run, some shear-failed bond changes side between
 * events (else (1) and (2) would test nothing). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "events.h"
#include "mech.h"
#include "model.h"
#include "stream.h"
#include "unit.h"
#include "util.h"

static grain_set g;
static bond_set b;
static bond_material mat;

static int build(mech_system *m)
{
    mech_options o = {.loading = LOADING_BIAXIAL, .ratio = 4, .ordering = ORDERING_AMD};
    char err[512];
    int st = mech_build(m, &g, &b, &mat, &o, err, sizeof err);
    if (st)
        printf("# mech_build: %s\n", err);
    return st;
}

static int run(mech_system *m, long n, int exact, dem_stream *out, event_stats *es)
{
    event_options o;
    event_options_defaults(&o);
    o.max_events = n;
    o.exact = exact;
    o.frames_every = 0;
    char msg[512] = "";
    int st = events_run(m, &o, out, es, msg, sizeof msg);
    if (st)
        printf("# events_run: %s\n", msg);
    return st;
}

/* Solve the current state afresh (refactor, solve). */
static int fresh_solve(mech_system *m, double *u)
{
    char err[512];
    double r;
    int st = mech_refactor(m, err, sizeof err);
    if (!st)
        st = mech_solve(m, u, &r, err, sizeof err);
    if (st)
        printf("# solve: %s\n", err);
    return st;
}

static void status_runs(void)
{
    enum { NMAX = 24 };
    int *prev_side = xcalloc(b.n, sizeof *prev_side), *prev_state = xcalloc(b.n, sizeof *prev_state);
    int changes = 0, side_bonds_seen = 0, all_consistent = 1, all_equal = 1, all_event = 1;
    double worst_u = 0, worst_lam = 0;
    long iterations = 0;
    for (long n = 1; n <= NMAX; n++) {
        mech_system m, m2;
        if (build(&m))
            break;
        dem_stream out;
        dem_stream_init(&out);
        event_stats es;
        int st = run(&m, n, 0, &out, &es);
        if (st || es.events < n) { /* the specimen collapsed before n events */
            mech_free(&m);
            dem_stream_free(&out);
            break;
        }
        iterations = es.status_iterations;
        /* m now holds the state after events 1..n-1 and its consistent status */
        double *u = xcalloc(m.ndof, sizeof *u), *u2 = xcalloc(m.ndof, sizeof *u2);
        if (fresh_solve(&m, u))
            all_consistent = 0;
        for (size_t k = 0; k < m.nbond; k++) {
            if (!m.active[k] || !bond_side_dependent(&m.mat, m.state[k]))
                continue;
            side_bonds_seen++;
            double dn, ds;
            mech_spring_disp(&m, k, u, &dn, &ds);
            double kn, ks;
            bond_stiffness_n(&m.mat, m.state[k], dn > 0, m.shear_failures[k], m.kn0[k],
                             m.ks0[k], &kn, &ks);
            if ((dn > 0 && !m.tension_side[k]) || (dn < 0 && m.tension_side[k]) ||
                (dn != 0 && m.kn[k] != kn)) {
                printf("# n %ld bond %zu: dn %g, side %d, kn %g (want %g)\n", n, k, dn,
                       m.tension_side[k], m.kn[k], kn);
                all_consistent = 0;
            }
            if (prev_state[k] == m.state[k] && prev_side[k] != m.tension_side[k])
                changes++;
        }
        for (size_t k = 0; k < m.nbond; k++)
            prev_state[k] = m.state[k], prev_side[k] = m.tension_side[k];
        /* the same statuses fixed from the start */
        char err[512];
        if (build(&m2))
            break;
        for (size_t k = 0; k < m.nbond; k++) {
            m2.state[k] = m.state[k];
            m2.tension_side[k] = m.tension_side[k];
            m2.shear_failures[k] = m.shear_failures[k];
            double kn, ks;
            bond_stiffness_n(&m2.mat, m2.state[k], m2.tension_side[k], m2.shear_failures[k],
                             m2.kn0[k], m2.ks0[k], &kn, &ks);
            if (mech_set_spring(&m2, k, kn, ks, 0, err, sizeof err))
                printf("# mech_set_spring: %s\n", err), all_equal = 0;
        }
        for (size_t i = 0; i < m.ngrain; i++)
            m2.fractured[i] = m.fractured[i];
        if (fresh_solve(&m2, u2))
            all_equal = 0;
        double du = 0, un = 0;
        for (size_t j = 0; j < m.ndof; j++) {
            du = fmax(du, fabs(u[j] - u2[j]));
            un = fmax(un, fabs(u[j]));
        }
        worst_u = fmax(worst_u, un > 0 ? du / un : du);
        /* one event of the fixed-status system = the n-th event */
        dem_stream out2;
        dem_stream_init(&out2);
        event_stats es2;
        if (run(&m2, 1, 1, &out2, &es2) || es2.events != 1 || es2.status_iterations != 0) {
            printf("# n %ld: fixed-status run: %ld events, %ld status iterations\n", n,
                   es2.events, es2.status_iterations);
            all_event = 0;
        } else {
            const dem_section *e1 = dem_find(&out, "events"), *e2 = dem_find(&out2, "events");
            size_t r = (size_t)n - 1;
            double l1 = DEM_F(e1, r, 1), l2 = DEM_F(e2, 0, 1);
            worst_lam = fmax(worst_lam, fabs(l1 - l2) / fabs(l1));
            if (DEM_I(e1, r, 7) != DEM_I(e2, 0, 7) || DEM_I(e1, r, 8) != DEM_I(e2, 0, 8)) {
                printf("# n %ld: event %lld mode %lld vs %lld mode %lld\n", n,
                       (long long)DEM_I(e1, r, 7), (long long)DEM_I(e1, r, 8),
                       (long long)DEM_I(e2, 0, 7), (long long)DEM_I(e2, 0, 8));
                all_event = 0;
            }
        }
        free(u), free(u2);
        mech_free(&m), mech_free(&m2);
        dem_stream_free(&out), dem_stream_free(&out2);
    }
    printf("# %d side-dependent bond states checked, %d side changes, %ld status iterations\n",
           side_bonds_seen, changes, iterations);
    CHECK(side_bonds_seen > 0 && iterations > 0, "shear-failed bonds and status re-solves occur");
    CHECK(changes > 0, "a shear-failed bond changes side between events (%d)", changes);
    CHECK(all_consistent, "every shear-failed bond's Kn is on the side of its dn");
    CHECK(all_equal && worst_u <= 1e-10,
          "status fixed from the start: same displacements (%.3g <= 1e-10)",
          worst_u);
    CHECK(all_event, "status fixed from the start: same next element and mode, no re-solve");
    CHECK(worst_lam <= 1e-10, "status fixed from the start: same load factor (%.3g <= 1e-10)",
          worst_lam);
    free(prev_side), free(prev_state);
}

/* A zero stiffness is not something the bond law produces (residual >=
 * 1e-12), so a not-positive-definite K is forced through the API: every
 * spring of grain 0 set to zero leaves its three dofs with zero pivots. */
static void not_posdef(void)
{
    mech_system m;
    if (build(&m))
        return;
    char err[512];
    for (size_t k = 0; k < m.nbond; k++)
        if (m.active[k] && (m.ba[k] == 0 || m.bb[k] == 0))
            mech_set_spring(&m, k, 0, 0, 0, err, sizeof err);
    int st = mech_refactor(&m, err, sizeof err);
    CHECK(st == EXIT_COLLAPSE && strstr(err, "no longer carry load") &&
              strstr(err, "not positive definite"),
          "zero pivot: mech_refactor exits 3, 'can no longer carry load' (%d: %s)", st, err);
    event_options o;
    event_options_defaults(&o);
    o.exact = 1;
    dem_stream out;
    dem_stream_init(&out);
    event_stats es;
    char msg[512] = "";
    m.stale = 1;
    st = events_run(&m, &o, &out, &es, msg, sizeof msg);
    CHECK(st == EXIT_COLLAPSE && strstr(msg, "K not positive definite at event 0") &&
              es.stop == EVENT_STOP_COLLAPSE,
          "events_run: exit 3, 'K not positive definite at event 0', stop collapse (%d: %s)", st,
          msg);
    CHECK(dem_find(&out, "events") && dem_find(&out, "events")->nrow == 0,
          "events_run: the (empty) events section is still written");
    dem_stream_free(&out);
    mech_free(&m);
}

int main(void)
{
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
    bond_material_defaults(&mat);
    status_runs();
    not_posdef();
    bond_set_free(&b);
    grain_set_free(&g);
    dem_stream_free(&s);
    UNIT_DONE();
}
