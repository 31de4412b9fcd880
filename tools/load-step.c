/* SPDX-License-Identifier: GPL-2.0-or-later */
/* load-step: the event-driven loading of section 4.3.3 on an assembled
 * stream: one event per failure (bond tensile / shear, grain fracture),
 * frames of displacements at a cadence, the solver knobs of the CHOLMOD
 * update/downdate scheme.  The body is the load-step module (lib/tool_load_step.c), the loop
 * lib/engine/events.c, the system lib/mech.c. */
#include <stdio.h>
#include <string.h>

#include "event_options.h"
#include "events.h"
#include "modules.h"
#include "opt.h"
#include "solver.h"
#include "stability.h"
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
    load_step_request rq;
    int solve_mode, stats, format;
    const char *frames_at, *input;
} args;

/* What --help and the manual page say load-step does. */
static const char load_step_purpose[] =
    "Read an assembled stream and run the event-driven loading (section 4.3.3): solve "
    "under the unit load, find the element with the smallest load factor to failure, "
    "record it, degrade it, repeat.  Adds sections events, frames, displacements and "
    "bond_states.  "
    "Exit 3 when the specimen can no longer carry load: no load-bearing path between the "
    "platens, a pin carrying load, a compliance above --max-compliance, or K not "
    "positive definite (a zero pivot at a factorization).  Exit 4 when the system is "
    "numerically singular (rcond below --rcond-min, a non-finite solution, or a residual "
    "above --residual-tol after refactorization and iterative refinement).  Exit 5 when the "
    "solver of --geometry updated did not restore equilibrium (the run stopped short of its "
    "stop rule).  SIGINT or SIGTERM stop the run at its next step, exit 128 + the signal.  "
    "Every event so far is written in all these cases.";

/* The explicit mode's options (--solver explicit: lib/engine/explicit.c), rows of the
 * table below. */
#define EXPLICIT_OPTS(eo)                                                                      \
        {"solver", OPT_CHOICE, &(eo)->solver_mode, "event",                                    \
         "--geometry updated: the loop, event-driven (event: from failure to failure, in "     \
         "equilibrium at each) or by explicit damped steps at a platen rate (explicit: "       \
         "needs --control displacement and --until-strain; docs/MODEL-large.md)", 0, -1,       \
         EVENT_SOLVER_CHOICES},                                                                \
        {"explicit-rate", OPT_DOUBLE, &(eo)->explicit_rate, OPT_DEST,                          \
         "--solver explicit: the top platen's axial strain per step (density-scaled masses: "  \
         "the step is the unit of time)", 1e-12, 1e-2, NULL},                                  \
        {"explicit-damping", OPT_DOUBLE, &(eo)->explicit_damping, OPT_DEST,                    \
         "--solver explicit: Cundall's local damping (the share of each dof's unbalanced "     \
         "force taken off against its velocity)", 0, 0.99, NULL},                              \
        {"explicit-settle", OPT_DOUBLE, &(eo)->explicit_settle, OPT_DEST,                      \
         "--solver explicit: after a failure, hold the platen until |R| / |F_ext| <= this, "   \
         "then check the elements again (0: off, the loading goes on)", 0, 1, NULL},

/* The option table (--help is generated from it), parsed into a. */
static void parse_args(int argc, char **argv, args *a)
{
    memset(a, 0, sizeof *a);
    load_step_request_defaults(&a->rq);
    const opt_spec opts[] = {
        {"events", OPT_LONG, &a->rq.eo.max_events, OPT_DEST, "stop after this many events (0: no limit)", 0,
         2000000000, NULL},
        {"until-post-peak", OPT_DOUBLE, &a->rq.eo.until_post_peak, OPT_DEST,
         "stop after the peak once the load factor is <= X x peak, X this option's value "
         "(0.5: half the peak; 0: off)", 0, 1, NULL},
        {"post-peak-window", OPT_LONG, &a->rq.eo.post_peak_window, OPT_DEST,
         "--until-post-peak: ... for this many consecutive events (1: the first fall below)",
         1, 2000000000, NULL},
        {"until-strain", OPT_DOUBLE, &a->rq.eo.until_strain, OPT_DEST,
         "stop after the first event whose axial strain, counted from the start of the axial "
         "stage (after a held confinement, as a laboratory counts it), is >= this (0: off)",
         0, 1e300, NULL},
        {"refactor-every", OPT_LONG, &a->rq.eo.refactor_every, OPT_DEST,
         "refactor the stiffness matrix after this many factor updates", 1, 2000000000, NULL},
        {"residual-tol", OPT_DOUBLE, &a->rq.eo.residual_tol, OPT_DEST,
         "--geometry frozen: refactor when a solve's |K u - F| / |F| exceeds this; --geometry "
         "updated: the equilibrium tolerance of each restoration, |R| / |F_ext| <= this "
         "(docs/MODEL-large.md)", 1e-16, 1, NULL},
        {"exact", OPT_FLAG, &a->rq.eo.exact, NULL, "refactor at every event (no updates)", 0, -1,
         NULL},
        {"frames-every", OPT_LONG, &a->rq.eo.frames_every, OPT_DEST,
         "a displacement frame every N events (0: only the peak and the last; frame 0 always)",
         0, 2000000000, NULL},
        {"frames-at", OPT_STRING, &a->frames_at, NULL,
         "also frames at load fractions: F = first event reaching F x the peak, post:G = "
         "first event after the peak at or below G x peak (comma list)", 0, -1, NULL},
        {"frame-bonds", OPT_CHOICE, &a->rq.eo.frame_stiffness, "state",
         "bond_states of the frames: state, or stiffness (also each bond's kn, ks in K; "
         "docs/FORMAT.md)", 0, -1, EVENT_FRAME_BONDS_CHOICES},
        {"batch-tol", OPT_DOUBLE, &a->rq.eo.batch_tol, OPT_DEST,
         "fail in one step every element whose load factor is within (1 + TOL) of the "
         "smallest (0: one element per step, exact)", 0, 1e300, NULL},
        {"rcond-min", OPT_DOUBLE, &a->rq.eo.rcond_min, OPT_DEST,
         "stop (exit 4) when the condition estimate of a fresh factorization is below this",
         0, 1, NULL},
        {"rcond-drop", OPT_DOUBLE, &a->rq.eo.rcond_drop, OPT_DEST,
         "refactor when the updated factor's condition estimate falls below this x the "
         "last fresh one", 0, 1, NULL},
        {"max-compliance", OPT_DOUBLE, &a->rq.eo.max_compliance, OPT_DEST,
         "collapse (exit 3) when F'u exceeds this x the intact specimen's (0: "
         "min(0.1/residual, 1e6))", 0, 1e300, NULL},
        {"ordering", OPT_CHOICE, &a->rq.ordering, "auto",
         "fill-reducing ordering of CHOLMOD (auto: amd below 200000 dofs, metis from there)", 0, -1,
         ORDERING_CHOICES},
        {"solve", OPT_CHOICE, &a->solve_mode, "correction",
         "after factor updates: correction = u0 + K^-1 (F - K u0) from the changed springs "
         "only; full = a full solve", 0, -1, "correction|full"},
        {"check", OPT_FLAG, &a->rq.eo.check, NULL,
         "verify equilibrium (1e-9) and the residual at every event; exit 1 if violated", 0, -1,
         NULL},
        {"progress", OPT_DOUBLE, &a->rq.eo.progress_seconds, OPT_DEST,
         "a progress line on stderr every this many seconds: event, load factor, peak, strain, "
         "time (0: only on a terminal, redrawn)", 0, 1e300, NULL},
        {"confinement", OPT_STRING, &a->rq.confinement, NULL,
         "--loading confined: run at this confining stress instead of the header's (the "
         "stream's stress units, or a number and MPa when the stream has units)", 0, -1, NULL},
        {"path", OPT_STRING, &a->rq.path_file, NULL,
         "a stress path file of stages (docs/FORMAT.md, Path files; both platens free; on a "
         "confined stream it starts with the row hold C C)", 0, -1, NULL},
        {"stability-every", OPT_LONG, &a->rq.eo.stability_every, OPT_DEST,
         "check the stability of the damage state every N events (0: off; on at every event for "
         "--model frictional); safe at N = 1 only (docs/MODEL-stability.md)", 0, 2000000000, NULL},
        {"stability-terms", OPT_CHOICE, &a->rq.eo.stability_terms, "full",
         "--stability-every: the second-order terms of K_sigma (docs/MODEL-stability.md)", 0, -1,
         STABILITY_TERMS_CHOICES},
        {"stability-next", OPT_CHOICE, &a->rq.eo.stability_next, "nearest",
         "--stability-every: the damage after a loss of stability, recorded at its load "
         "(nearest: the element nearest failure; mode: the element the buckling mode fails "
         "first)", 0, -1, EVENT_STABILITY_NEXT_CHOICES},
        {"stability-test", OPT_CHOICE, &a->rq.eo.stability_test, "cholesky",
         "--stability-every: how a check decides K + mu K_sigma positive definite (cholesky: "
         "LL', stopped at a non-positive pivot; inertia: LDL', the reference)", 0, -1,
         STABILITY_TEST_CHOICES},
        {"stability-multiplier", OPT_FLAG, &a->rq.eo.stability_multiplier, NULL,
         "--stability-every: compute the multiplier at every check, also above the next "
         "failure (stats stability_min_mu, stability_last_mu; slower)", 0, -1, NULL},
        {"slip-loop", OPT_CHOICE, &a->rq.eo.slip_loop, "combined",
         "--model frictional's slip loop: combined, secant, or reference "
         "(docs/MODEL-frictional.md, The slip loop)", 0, -1, EVENT_SLIP_LOOP_CHOICES},
        {"geometry", OPT_CHOICE, &a->rq.eo.geometry, "frozen",
         "the geometry of the solves: frozen = the packed one (the paper's); updated = the "
         "deformed one, an incremental loop (docs/MODEL-large.md)", 0, -1,
         EVENT_GEOMETRY_CHOICES},
        {"control", OPT_CHOICE, &a->rq.eo.control, "force",
         "--geometry updated: what increases, the load factor (force) or the top platen's "
         "compression (displacement; the axial stress is its reaction over W)", 0, -1,
         EVENT_CONTROL_CHOICES},
        {"geometry-tol", OPT_DOUBLE, &a->rq.eo.geometry_tol, OPT_DEST,
         "--geometry updated: refactor once a spring normal turned by this (rad) since the "
         "last factorization (0: at every geometry update)", 0, 1, NULL},
        {"max-increment", OPT_DOUBLE, &a->rq.eo.max_increment, OPT_DEST,
         "--control displacement: the largest axial strain increment between geometry "
         "updates (0: up to the next failure)", 0, 1, NULL},
        SOLVER_OPTS(&a->rq.eo.solver)
        EXPLICIT_OPTS(&a->rq.eo)
        TOOL_OPT_STATS(&a->stats),
        TOOL_OPT_FORMAT(&a->format, "as the input"),
        TOOL_OPT_END,
    };
    const opt_table table = {"load-step", "[options] [FILE]", load_step_purpose, opts, 1};
    char *pos[1] = {NULL};
    opt_parse(&table, argc, argv, pos);
    a->input = pos[0];
    event_options *eo = &a->rq.eo;
    eo->full_solve = a->solve_mode == 1;
    eo->progress = eo->progress_seconds > 0 ? 2 : dem_stderr_is_tty();
    eo->progress_fn = progress_to_stderr;
    char err[1024];
    tool_exit_on(event_parse_frames_at(eo, a->frames_at, err, sizeof err), err);
}

int main(int argc, char **argv)
{
    args a;
    parse_args(argc, argv, &a);
    a.rq.given.stability_given = opt_given(argc, argv, "stability-every");
    a.rq.given.steps_given = opt_given(argc, argv, "geometry-tol") ||
                             opt_given(argc, argv, "max-increment");
    a.rq.given.explicit_given = opt_given(argc, argv, "explicit-rate") ||
                                opt_given(argc, argv, "explicit-damping") ||
                                opt_given(argc, argv, "explicit-settle");
    a.rq.given.updated_given = opt_given(argc, argv, "control") ||
                               opt_given(argc, argv, "geometry-tol") ||
                               opt_given(argc, argv, "max-increment");
    const module_io io = {a.input, a.format, a.stats, argc, argv};
    char err[1024];
    dem_catch_interrupts(); /* SIGINT, SIGTERM: the events so far written, exit 128 + N */
    tool_exit_on(load_step_module(&a.rq, &io, NULL, NULL, err, sizeof err), err);
    return 0;
}
