/* SPDX-License-Identifier: GPL-2.0-or-later */
/* load-step: the event-driven loading of section 4.3.3 on an assembled
 * stream: one event per failure (bond tensile / shear, grain fracture),
 * frames of displacements at a cadence, the solver knobs of the CHOLMOD
 * update/downdate scheme.  The loop is lib/events.c, the system lib/mech.c. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "event_options.h"
#include "events.h"
#include "mech.h"
#include "model.h"
#include "opt.h"
#include "solver.h"
#include "stability.h"
#include "stress_path.h"
#include "units.h"
#include "stream.h"
#include "tool.h"
#include "util.h"

/* The loop's progress reports on stderr, "load-step: ..." (events.h). */
static void progress_to_stderr(void *arg, const char *line, int kind)
{
    (void)arg;
    if (kind == EVENT_PROGRESS_REDRAW)
        fprintf(stderr, "\r%s: %s", dem_progname, line);
    else if (kind == EVENT_PROGRESS_LINE) {
        fprintf(stderr, "%s: %s\n", dem_progname, line);
        fflush(stderr);
    } else
        fputc('\n', stderr);
}

/* The options as given. */
typedef struct {
    event_options eo;
    int ordering, solve_mode, stats, format;
    const char *frames_at, *path_file, *confinement, *input;
} args;

/* The option table (--help is generated from it), parsed into a. */
static void parse_args(int argc, char **argv, args *a)
{
    memset(a, 0, sizeof *a);
    event_options_defaults(&a->eo);
    const opt_spec opts[] = {
        {"events", OPT_LONG, &a->eo.max_events, OPT_DEST, "stop after this many events (0: no limit)", 0,
         2000000000, NULL},
        {"until-post-peak", OPT_DOUBLE, &a->eo.until_post_peak, OPT_DEST,
         "stop after the peak once the load factor is <= X x peak, X this option's value "
         "(0.5: half the peak; 0: off)", 0, 1, NULL},
        {"post-peak-window", OPT_LONG, &a->eo.post_peak_window, OPT_DEST,
         "--until-post-peak: ... for this many consecutive events (1: the first fall below)",
         1, 2000000000, NULL},
        {"until-strain", OPT_DOUBLE, &a->eo.until_strain, OPT_DEST,
         "stop after the first event whose axial strain is >= this (0: off)", 0, 1e300, NULL},
        {"refactor-every", OPT_LONG, &a->eo.refactor_every, OPT_DEST,
         "refactor the stiffness matrix after this many factor updates", 1, 2000000000, NULL},
        {"residual-tol", OPT_DOUBLE, &a->eo.residual_tol, OPT_DEST,
         "refactor when |K u - F| / |F| exceeds this", 1e-16, 1, NULL},
        {"exact", OPT_FLAG, &a->eo.exact, NULL, "refactor at every event (no updates)", 0, -1,
         NULL},
        {"frames-every", OPT_LONG, &a->eo.frames_every, OPT_DEST,
         "a displacement frame every N events (0: only the peak and the last; frame 0 always)",
         0, 2000000000, NULL},
        {"frames-at", OPT_STRING, &a->frames_at, NULL,
         "also frames at load fractions: F = first event reaching F x the peak, post:G = "
         "first event after the peak at or below G x peak (comma list)", 0, -1, NULL},
        {"frame-bonds", OPT_CHOICE, &a->eo.frame_stiffness, "state",
         "bond_states of the frames: state, or stiffness (also each bond's kn, ks in K; "
         "docs/FORMAT.md)", 0, -1, EVENT_FRAME_BONDS_CHOICES},
        {"batch-tol", OPT_DOUBLE, &a->eo.batch_tol, OPT_DEST,
         "fail in one step every element whose load factor is within (1 + TOL) of the "
         "smallest (0: one element per step, exact)", 0, 1e300, NULL},
        {"rcond-min", OPT_DOUBLE, &a->eo.rcond_min, OPT_DEST,
         "stop (exit 4) when the condition estimate of a fresh factorization is below this",
         0, 1, NULL},
        {"rcond-drop", OPT_DOUBLE, &a->eo.rcond_drop, OPT_DEST,
         "refactor when the updated factor's condition estimate falls below this x the "
         "last fresh one", 0, 1, NULL},
        {"max-compliance", OPT_DOUBLE, &a->eo.max_compliance, OPT_DEST,
         "collapse (exit 3) when F'u exceeds this x the intact specimen's (0: "
         "min(0.1/residual, 1e6))", 0, 1e300, NULL},
        {"ordering", OPT_CHOICE, &a->ordering, "auto",
         "fill-reducing ordering of CHOLMOD (auto: amd below 200000 dofs, metis from there)", 0, -1,
         ORDERING_CHOICES},
        {"solve", OPT_CHOICE, &a->solve_mode, "correction",
         "after factor updates: correction = u0 + K^-1 (F - K u0) from the changed springs "
         "only; full = a full solve", 0, -1, "correction|full"},
        {"check", OPT_FLAG, &a->eo.check, NULL,
         "verify equilibrium (1e-9) and the residual at every event; exit 1 if violated", 0, -1,
         NULL},
        {"progress", OPT_DOUBLE, &a->eo.progress_seconds, OPT_DEST,
         "a progress line on stderr every this many seconds: event, load factor, peak, strain, "
         "time (0: only on a terminal, redrawn)", 0, 1e300, NULL},
        {"confinement", OPT_STRING, &a->confinement, NULL,
         "--loading confined: run at this confining stress instead of the header's (the "
         "stream's stress units, or a number and MPa when the stream has units)", 0, -1, NULL},
        {"path", OPT_STRING, &a->path_file, NULL,
         "a stress path file of stages (docs/FORMAT.md, Path files; both platens free; on a "
         "confined stream it starts with the row hold C C)", 0, -1, NULL},
        {"stability-every", OPT_LONG, &a->eo.stability_every, OPT_DEST,
         "check the stability of the damage state every N events (0: off; on at every event for "
         "--model frictional); safe at N = 1 only (docs/MODEL-stability.md)", 0, 2000000000, NULL},
        {"stability-terms", OPT_CHOICE, &a->eo.stability_terms, "full",
         "--stability-every: the second-order terms of K_sigma (docs/MODEL-stability.md)", 0, -1,
         STABILITY_TERMS_CHOICES},
        {"stability-next", OPT_CHOICE, &a->eo.stability_next, "nearest",
         "--stability-every: the damage after a loss of stability, recorded at its load "
         "(nearest: the element nearest failure; mode: the element the buckling mode fails "
         "first)", 0, -1, EVENT_STABILITY_NEXT_CHOICES},
        {"stability-test", OPT_CHOICE, &a->eo.stability_test, "cholesky",
         "--stability-every: how a check decides K + mu K_sigma positive definite (cholesky: "
         "LL', stopped at a non-positive pivot; inertia: LDL', the reference)", 0, -1,
         STABILITY_TEST_CHOICES},
        {"stability-multiplier", OPT_FLAG, &a->eo.stability_multiplier, NULL,
         "--stability-every: compute the multiplier at every check, also above the next "
         "failure (stats stability_min_mu, stability_last_mu; slower)", 0, -1, NULL},
        {"slip-loop", OPT_CHOICE, &a->eo.slip_loop, "combined",
         "--model frictional's slip loop: combined, secant, or reference "
         "(docs/MODEL-frictional.md, The slip loop)", 0, -1, EVENT_SLIP_LOOP_CHOICES},
        {"geometry", OPT_CHOICE, &a->eo.geometry, "frozen",
         "the geometry of the solves: frozen = the packed one (the paper's); updated = the "
         "deformed one, an incremental loop (docs/MODEL-large.md)", 0, -1,
         EVENT_GEOMETRY_CHOICES},
        {"control", OPT_CHOICE, &a->eo.control, "force",
         "--geometry updated: what increases, the load factor (force) or the top platen's "
         "compression (displacement; the axial stress is its reaction over W)", 0, -1,
         EVENT_CONTROL_CHOICES},
        {"geometry-tol", OPT_DOUBLE, &a->eo.geometry_tol, OPT_DEST,
         "--geometry updated: refactor once a spring normal turned by this (rad) since the "
         "last factorization (0: at every geometry update)", 0, 1, NULL},
        {"max-increment", OPT_DOUBLE, &a->eo.max_increment, OPT_DEST,
         "--control displacement: the largest axial strain increment between geometry "
         "updates (0: up to the next failure)", 0, 1, NULL},
        SOLVER_OPTS(&a->eo.solver),
        TOOL_OPT_STATS(&a->stats),
        TOOL_OPT_FORMAT(&a->format, "as the input"),
        TOOL_OPT_END,
    };
    const opt_table table = {
        "load-step", "[options] [FILE]",
        "Read an assembled stream and run the event-driven loading (section 4.3.3): solve "
        "under the unit load, find the element with the smallest load factor to failure, "
        "record it, degrade it, repeat.  Adds sections events, frames, displacements and "
        "bond_states.  "
        "Exit 3 when the specimen can no longer carry load: no load-bearing path between the "
        "platens, a pin carrying load, a compliance above --max-compliance, or K not "
        "positive definite (a zero pivot at a factorization).  Exit 4 when the system is "
        "numerically singular (rcond below --rcond-min, a non-finite solution, or a residual "
        "above --residual-tol after refactorization and iterative refinement).  Every event "
        "so far is written in both cases.",
        opts, 1};
    char *pos[1] = {NULL};
    opt_parse(&table, argc, argv, pos);
    a->input = pos[0];
    event_options *eo = &a->eo;
    eo->full_solve = a->solve_mode == 1;
    eo->progress = eo->progress_seconds > 0 ? 2 : dem_stderr_is_tty();
    eo->progress_fn = progress_to_stderr;
    char err[1024];
    tool_exit_on(event_parse_frames_at(eo, a->frames_at, err, sizeof err), err);
}

/* What the run says on stderr beyond its status: an unsettled slip loop,
 * a soft mode of the skeleton. */
static void run_warnings(const event_stats *es)
{
    /* the frictional model: a slip loop that did not settle is said */
    if (es->slip_unsettled)
        warn("the slip statuses did not settle at %ld of %ld events: contacts off the Coulomb "
             "law by up to %.3g |fn| (at the floor of their secant, or at the --status-cap; "
             "stats slip_*)",
             es->slip_unsettled, es->events, es->max_slip_violation);
    /* a soft mode of the intact skeleton (docs/MODEL-mechanics.md, Pruning) */
    const mech_motion *mf = &es->motion_first, *mp = &es->motion_to_peak;
    if (mf->disp_ratio > MECH_MOTION_WARN || mf->turn_ratio > MECH_MOTION_WARN)
        warn("at the first event grain %lld travels %.3g times the platen displacement and "
             "grain %lld turns its surface by %.3g times it (bound %g): a soft mode of the "
             "intact skeleton (try assemble --mechanism-tol; stats *_grain_*)",
             (long long)mf->disp_grain, mf->disp_ratio, (long long)mf->turn_grain,
             mf->turn_ratio, MECH_MOTION_WARN);
    else if (mp->disp_ratio > MECH_MOTION_WARN || mp->turn_ratio > MECH_MOTION_WARN)
        warn("up to the peak grain %lld travels %.3g times the platen displacement and grain "
             "%lld turns its surface by %.3g times it (bound %g): a soft mode of the damaged "
             "skeleton (stats *_grain_*)",
             (long long)mp->disp_grain, mp->disp_ratio, (long long)mp->turn_grain,
             mp->turn_ratio, MECH_MOTION_WARN);
}

int main(int argc, char **argv)
{
    args a;
    parse_args(argc, argv, &a);
    char err[1024];
    stress_path path = {0};
    if (a.path_file) {
        tool_exit_on(path_read(&path, a.path_file, err, sizeof err), err);
        a.eo.path = &path;
    }
    double t0 = dem_seconds();
    dem_stream s;
    dem_stream_init(&s);
    tool_read(&s, a.input);
    grain_set g;
    bond_set b;
    bond_material mat;
    mech_options mo = {.ordering = a.ordering};
    bond_material_defaults(&mat);
    tool_exit_on(grains_from_stream(&s, &g, 1, err, sizeof err), err);
    tool_exit_on(bonds_from_stream(&s, &g, &b, err, sizeof err), err);
    tool_exit_on(mech_params_from_stream(&s, &mat, &mo, err, sizeof err), err);
    tool_exit_on(mech_pins_from_stream(&s, &mo, err, sizeof err), err);
    event_run_choices rc = {opt_given(argc, argv, "stability-every"), -1,
                            opt_given(argc, argv, "control") ||
                                opt_given(argc, argv, "geometry-tol") ||
                                opt_given(argc, argv, "max-increment")};
    if (a.confinement) {
        dem_units u;
        int have = units_from_stream(&s, &u, err, sizeof err);
        tool_exit_on(have < 0 ? DEM_EDATA : DEM_OK, err);
        tool_exit_on(event_confinement_parse(a.confinement, have ? &u : NULL, &rc.confinement,
                                             err, sizeof err), err);
    }
    tool_exit_on(event_options_check(&a.eo, &mat, &mo, &rc, err, sizeof err), err);
    mech_system m;
    dem_status st = mech_build(&m, &g, &b, &mat, &mo, err, sizeof err);
    free((void *)mo.pin_dof);
    free((void *)mo.pin_k);
    tool_exit_on(st, err);
    tool_exit_on(mech_check_stream(&s, &m, err, sizeof err), err);
    tool_exit_on(dem_check_lineage(&s, err, sizeof err), err);
    double t_build = dem_seconds() - t0, t_factor_build = m.t_factor;
    event_stats es;
    char msg[1024] = "";
    st = events_run(&m, &a.eo, &s, &es, msg, sizeof msg);
    if (st == DEM_OK && msg[0])
        warn("%s", msg);
    run_warnings(&es);
    event_run_header(&s, a.eo.path, &mo, rc.confinement >= 0);
    /* new frames: a permeability computed from the old ones goes */
    char dropped_names[256];
    size_t dropped = dem_drop_downstream(&s, "load-step", dropped_names, sizeof dropped_names);
    if (st == DEM_OK || st == DEM_ECOLLAPSE || st == DEM_ESINGULAR)
        tool_write(&s, a.format, argc, argv);
    if (a.stats) {
        events_print_stats(dem_stats_stream(), &es, &m, a.eo.check, t_build,
                           m.t_factor - t_factor_build);
        stat_double("seconds", dem_seconds() - t0);
        stat_int("dropped_sections", (long long)dropped);
        if (dropped)
            stat_str("dropped", dropped_names);
    }
    tool_exit_on(st, msg);
    mech_free(&m);
    path_free(&path);
    bond_set_free(&b);
    grain_set_free(&g);
    dem_stream_free(&s);
    return 0;
}
