/* SPDX-License-Identifier: GPL-2.0-or-later */
/* load-step: the event-driven loading of section 4.3.3 on an assembled
 * stream: one event per failure (bond tensile / shear, grain fracture),
 * frames of displacements at a cadence, the solver knobs of the CHOLMOD
 * update/downdate scheme.  The loop is lib/events.c, the system lib/mech.c. */
#include <stdio.h>
#include <string.h>

#include "events.h"
#include "mech.h"
#include "model.h"
#include "opt.h"
#include "stream.h"
#include "tool.h"
#include "util.h"

int main(int argc, char **argv)
{
    event_options eo;
    event_options_defaults(&eo);
    int events = 0, post_peak_window = 1, refactor_every = 0, frames_every = 0, ordering = 0;
    int solve_mode = 0, stats, format;
    const char *frames_at = NULL;
    const opt_spec opts[] = {
        {"events", OPT_INT, &events, "0", "stop after this many events (0: no limit)", 0,
         2000000000, NULL},
        {"until-post-peak", OPT_DOUBLE, &eo.until_post_peak, "0",
         "stop after the peak once the load factor is <= F x peak (0: off)", 0, 1, NULL},
        {"post-peak-window", OPT_INT, &post_peak_window, "1",
         "--until-post-peak: ... for this many consecutive events (1: the first fall below)",
         1, 2000000000, NULL},
        {"until-strain", OPT_DOUBLE, &eo.until_strain, "0",
         "stop after the first event whose axial strain is >= this (0: off)", 0, 1e300, NULL},
        {"refactor-every", OPT_INT, &refactor_every, "1000",
         "refactor the stiffness matrix after this many factor updates", 1, 2000000000, NULL},
        {"residual-tol", OPT_DOUBLE, &eo.residual_tol, "1e-10",
         "refactor when |K u - F| / |F| exceeds this", 1e-16, 1, NULL},
        {"exact", OPT_FLAG, &eo.exact, NULL, "refactor at every event (no updates)", 0, -1,
         NULL},
        {"frames-every", OPT_INT, &frames_every, "1",
         "a displacement frame every K events (0: only the peak and the last; frame 0 always)",
         0, 2000000000, NULL},
        {"frames-at", OPT_STRING, &frames_at, NULL,
         "also frames at load fractions: F = first event reaching F x the peak, post:G = "
         "first event after the peak at or below G x peak (comma list)", 0, -1, NULL},
        {"batch-tol", OPT_DOUBLE, &eo.batch_tol, "0",
         "fail in one step every element whose load factor is within (1 + TOL) of the "
         "smallest (0: one element per step, exact)", 0, 1e300, NULL},
        {"rcond-min", OPT_DOUBLE, &eo.rcond_min, "1e-15",
         "stop (exit 4) when the condition estimate of a fresh factorization is below this",
         0, 1, NULL},
        {"rcond-drop", OPT_DOUBLE, &eo.rcond_drop, "1e-3",
         "refactor when the updated factor's condition estimate falls below this x the "
         "last fresh one", 0, 1, NULL},
        {"max-compliance", OPT_DOUBLE, &eo.max_compliance, "0",
         "collapse (exit 3) when F'u under the unit load exceeds this x the intact "
         "specimen's: the load is carried by failed bonds (0: min(0.1/residual, 1e6))", 0, 1e300,
         NULL},
        {"ordering", OPT_CHOICE, &ordering, "auto",
         "fill-reducing ordering of CHOLMOD (auto: amd below 200000 dofs, metis from there)", 0, -1,
         ORDERING_CHOICES},
        {"solve", OPT_CHOICE, &solve_mode, "correction",
         "after factor updates: correction = u0 + K^-1 (F - K u0), the residual nonzero only at "
         "the changed springs (a sparse forward and a dense back solve); full = a full solve",
         0, -1, "correction|full"},
        {"check", OPT_FLAG, &eo.check, NULL,
         "verify equilibrium (1e-9) and the residual at every event; exit 1 if violated", 0, -1,
         NULL},
        {"progress", OPT_DOUBLE, &eo.progress_seconds, "0",
         "a progress line on stderr every this many seconds: event, load factor, peak, strain, "
         "time (0: only on a terminal, redrawn)", 0, 1e300, NULL},
        TOOL_OPT_STATS(&stats),
        TOOL_OPT_FORMAT(&format, "as the input"),
        TOOL_OPT_END,
    };
    const opt_table table = {
        "load-step", "[options] [FILE]",
        "Read an assembled stream and run the event-driven loading (section 4.3.3): solve "
        "under the unit load, find the element with the smallest load factor to failure, "
        "record it, degrade it, repeat.  Adds sections events, frames and displacements.  "
        "Exit 3 when the specimen can no longer carry load: no load path between the "
        "platens, a pin carrying load, a compliance above --max-compliance, or K not "
        "positive definite (a zero pivot at a factorization).  Exit 4 when the system is "
        "numerically singular (rcond below --rcond-min, a non-finite solution, or a residual "
        "above --residual-tol after refactorization and iterative refinement).  Every event "
        "so far is written in both cases.",
        opts, 1};
    char *pos[1] = {NULL};
    opt_parse(&table, argc, argv, pos);
    eo.max_events = events;
    eo.post_peak_window = post_peak_window;
    eo.refactor_every = refactor_every;
    eo.frames_every = frames_every;
    eo.full_solve = solve_mode == 1;
    eo.progress = eo.progress_seconds > 0 ? 2 : dem_stderr_is_tty();
    char err[1024];
    if (event_parse_frames_at(&eo, frames_at, err, sizeof err) != 0)
        die(EXIT_USAGE, "%s", err);
    double t0 = dem_seconds();

    dem_stream s;
    dem_stream_init(&s);
    tool_read(&s, pos[0]);
    grain_set g;
    bond_set b;
    bond_material mat;
    mech_options mo = {.ordering = ordering};
    bond_material_defaults(&mat);
    if (grains_from_stream(&s, &g, 1, err, sizeof err) != 0 ||
        bonds_from_stream(&s, &g, &b, err, sizeof err) != 0 ||
        mech_params_from_stream(&s, &mat, &mo, err, sizeof err) != 0 ||
        mech_pins_from_stream(&s, &mo, err, sizeof err) != 0)
        tool_fail(err);
    mech_system m;
    int st = mech_build(&m, &g, &b, &mat, &mo, err, sizeof err);
    free((void *)mo.pin_dof);
    free((void *)mo.pin_k);
    if (st)
        die(st, "%s", err);
    if (mech_check_stream(&s, &m, err, sizeof err) != 0)
        tool_fail(err);
    double t_build = dem_seconds() - t0, t_factor_build = m.t_factor;
    event_stats es;
    char msg[1024] = "";
    st = events_run(&m, &eo, &s, &es, msg, sizeof msg);
    if (st == 0 && msg[0])
        warn("%s", msg);
    if (st == 0 || st == EXIT_COLLAPSE || st == EXIT_SINGULAR)
        tool_write(&s, format, argc, argv);
    if (stats) {
        stat_int("events", es.events);
        stat_double("peak_load_factor", es.peak_load_factor);
        stat_int("peak_event", es.peak_event);
        stat_double("axial_strain_at_peak", es.axial_strain_at_peak);
        stat_double("first_failure_load_fraction", es.first_failure_load_fraction);
        stat_int("tensile", es.tensile);
        stat_int("shear", es.shear);
        stat_int("grain", es.grain);
        stat_int("updates", m.updates);
        stat_int("updown_calls", m.updown_calls);
        stat_int("refactorizations", m.refactorizations);
        stat_int("residual_refactorizations", es.residual_refactors);
        stat_double("max_residual", es.max_residual);
        if (eo.check)
            stat_double("max_imbalance", es.max_imbalance);
        stat_double("max_pin_force", es.max_pin_force);
        stat_double("rcond", m.rcond);
        stat_double("rcond_min", m.rcond_min);
        stat_int("rcond_refactorizations", es.rcond_refactors);
        stat_int("refinements", m.refinements);
        stat_int("correction_solves", m.corrections);
        stat_int("correction_fallbacks", m.correction_fallbacks);
        stat_double("max_update_residual", es.max_update_residual);
        stat_int("batches", es.batches);
        stat_double("max_compliance_ratio", es.max_compliance_ratio);
        stat_int("residual_floor_accepts", es.floor_accepts);
        stat_int("load_path_searches", es.path_searches);
        stat_int("rattlers", (long long)m.nrattler);
        stat_int("mechanisms", (long long)m.nmechanism);
        stat_int("pins", (long long)m.npin);
        stat_int("status_iterations", es.status_iterations);
        stat_int("status_unresolved", es.status_unresolved);
        stat_int("frames", es.frames);
        stat_int("dofs", (long long)m.ndof);
        stat_int("pin_rounds", m.pin_rounds);
        stat_str("ordering", m.analyze_ordering == CHOLMOD_AMD     ? "amd"
                             : m.analyze_ordering == CHOLMOD_METIS ? "metis"
                             : m.analyze_ordering == CHOLMOD_NESDIS ? "nesdis"
                                                                   : "other");
        stat_double("factor_nnz", m.analyze_lnz);
        stat_double("factor_flops", m.analyze_flops);
        stat_double("seconds_analyze", m.t_analyze);
        stat_double("seconds_first_factor", m.t_first_factor);
        stat_str("stop", es.stop_reason);
        stat_double("seconds_build", t_build);
        stat_double("seconds_update", m.t_update);
        stat_double("seconds_solve", m.t_solve);
        stat_double("seconds_factor", m.t_factor);
        stat_double("seconds_factor_loop", m.t_factor - t_factor_build);
        stat_double("seconds_search", es.t_search);
        stat_double("seconds", dem_seconds() - t0);
    }
    if (st)
        die(st, "%s", msg);
    mech_free(&m);
    bond_set_free(&b);
    grain_set_free(&g);
    dem_stream_free(&s);
    return 0;
}
