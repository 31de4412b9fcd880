/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The event engine of section 4.3.3 (events.h): one loop, the driver,
 * over a control (what the load is at a control value, the stop rule,
 * the stages: lib/engine/control.c) and a geometry (equilibrium, the rates of
 * the next failure, degrade-and-settle: the frozen geometry of the paper,
 * lib/engine/frozen.c, or the updated one, lib/engine/updated.c), run.h.  Each event:
 * equilibrium, the next step from the rates, and for each element of the
 * step its critical state recorded as an event (load factor, stresses,
 * strains, element, mode and crack geometry; frames at a cadence) and the
 * element degraded; then the checks after a failure and the control's
 * stages, until a stop rule holds (event count, post-peak fraction,
 * strain, no load-bearing path, singular system, the end of a path). */
#include "events.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "degrade.h"
#include "records.h"
#include "run.h"
#include "util.h"

void event_options_defaults(event_options *o)
{
    memset(o, 0, sizeof *o);
    o->refactor_every = 1000;
    o->residual_tol = 1e-10;
    o->frames_every = 1;
    o->status_cap = 50;
    o->post_peak_window = 1;
    o->rcond_min = 1e-15;
    o->rcond_drop = 1e-3;
    o->refine_steps = 10;
    o->geometry_tol = EVENT_GEOMETRY_TOL_DEFAULT;
    o->max_increment = EVENT_MAX_INCREMENT_DEFAULT;
    solver_defaults(&o->solver);
    o->explicit_rate = EVENT_EXPLICIT_RATE_DEFAULT;
    o->explicit_damping = EVENT_EXPLICIT_DAMPING_DEFAULT;
}

dem_status event_parse_frames_at(event_options *o, const char *list, char *err, size_t errlen)
{
    o->nframes_pre = o->nframes_post = 0;
    if (!list || !*list)
        return DEM_OK;
    const char *p = list;
    while (*p) {
        int post = strncmp(p, "post:", 5) == 0;
        const char *q = post ? p + 5 : p;
        /* the number rule of the streams (dem_parse_double, docs/FORMAT.md) */
        const char *end = q + strcspn(q, ",");
        double v = 0;
        if (dem_parse_double(q, (size_t)(end - q), &v) != DEM_NUM_OK || !(v > 0) ||
            !(post ? v < 1 : v <= 1)) {
            snprintf(err, errlen,
                     "--frames-at: bad entry at '%s' (want F in (0, 1] or post:G with G in "
                     "(0, 1), comma separated)",
                     p);
            return DEM_EUSAGE;
        }
        int *n = post ? &o->nframes_post : &o->nframes_pre;
        if (*n >= EVENT_FRAMES_AT_MAX) {
            snprintf(err, errlen, "--frames-at: more than %d entries of one kind",
                     EVENT_FRAMES_AT_MAX);
            return DEM_EUSAGE;
        }
        (post ? o->frames_post : o->frames_pre)[(*n)++] = v;
        p = *end ? end + 1 : end;
        if (*end && !*p) {
            snprintf(err, errlen, "--frames-at: trailing comma in '%s'", list);
            return DEM_EUSAGE;
        }
    }
    return DEM_OK;
}


/* The control a run will have, from its options and the stream's loading
 * (as run_control picks it from the built system). */
static const control_ops *control_of(const event_options *o, int confined)
{
    if (o->control == EVENT_CONTROL_DISPLACEMENT)
        return &displacement_control;
    if (o->path)
        return &path_control;
    return confined ? &held_ramp_control : &proportional_control;
}

/* The option that asks for a control, and what asks for a feature, with
 * why the geometries that refuse it do. */
static const char *control_asked(const control_ops *c)
{
    return c == &path_control           ? "--path"
           : c == &displacement_control ? "--control displacement"
           : c == &held_ramp_control    ? "--loading confined"
                                        : "the proportional loading";
}
static const struct {
    int bit;
    const char *asked, *proportional_why;
    const char *geometry_why; /* why a geometry without it refuses it (NULL: its why_not) */
} feature_asked[] = {
    {FEATURE_STABILITY, "--stability-every",
     "the initial-stress stiffness of u_c + lambda u_v is not built; docs/MODEL-stability.md",
     NULL},
    {FEATURE_BENDING, "a stream assembled with --bending", "", NULL},
    {FEATURE_FRICTIONAL, "--model frictional",
     "its slip statuses are settled for u = lambda u1, not for u_c + lambda u_v; "
     "docs/MODEL-frictional.md; --geometry updated runs it there", NULL},
    {FEATURE_PLATEN_FRICTION, "a stream assembled with --platen-friction", "", NULL},
    {FEATURE_FLAT_JOINT, "a stream assembled with --model flat-joint",
     "its slip statuses are settled for u = lambda u1, as the frictional model's; "
     "docs/MODEL-flat-joint.md", NULL},
    {FEATURE_ROLLING, "a stream assembled with --rolling-friction", "",
     "its rolling limit is on the contacts that form in the run, which the frozen geometry "
     "does not find; docs/MODEL-flat-joint.md"},
};

/* The strategy of a run: the geometry of --geometry, or the explicit
 * steps of --solver explicit (on the updated geometry). */
static const geometry_ops *geometry_of(const event_options *o)
{
    if (o->solver_mode == EVENT_SOLVER_EXPLICIT)
        return &explicit_geometry;
    return o->geometry == EVENT_GEOMETRY_UPDATED ? &updated_geometry : &frozen_geometry;
}

/* The refusals of the explicit strategy (its declarations in explicit.c). */
static dem_status explicit_refusal(const geometry_ops *g, const control_ops *c, int features,
                                   char *err, size_t errlen)
{
    if (!(g->controls & c->kind))
        return dem_fail(err, errlen, DEM_EUSAGE,
                        "--solver explicit does not run %s (the %s control): %s; give "
                        "--control displacement (docs/MODEL-large.md)",
                        control_asked(c), c->name, g->why_not);
    for (size_t i = 0; i < sizeof feature_asked / sizeof *feature_asked; i++)
        if ((features & feature_asked[i].bit) && !(g->features & feature_asked[i].bit))
            return dem_fail(err, errlen, DEM_EUSAGE, "--solver explicit does not run %s (%s)",
                            feature_asked[i].asked, g->why_not);
    return DEM_OK;
}

dem_status events_check_run(const event_options *o, int confined, int features, char *err,
                            size_t errlen)
{
    const geometry_ops *g = geometry_of(o);
    const control_ops *c = control_of(o, confined);
    if (g == &explicit_geometry)
        return explicit_refusal(g, c, features, err, errlen);
    const geometry_ops *other = g == &updated_geometry ? &frozen_geometry : &updated_geometry;
    if (!(g->controls & c->kind))
        return dem_fail(err, errlen, DEM_EUSAGE,
                        "--geometry %s does not run %s (the %s control): %s (docs/MODEL-large.md)",
                        g->name, control_asked(c), c->name, g->why_not);
    for (size_t i = 0; i < sizeof feature_asked / sizeof *feature_asked; i++) {
        int bit = feature_asked[i].bit;
        if (!(features & bit))
            continue;
        const char *why = feature_asked[i].geometry_why ? feature_asked[i].geometry_why
                                                        : g->why_not;
        if (!(g->features & bit) && (other->features & bit))
            return dem_fail(err, errlen, DEM_EUSAGE, "%s runs on --geometry %s only (%s)",
                            feature_asked[i].asked, other->name, why);
        if (!(g->features & bit))
            return dem_fail(err, errlen, DEM_EUSAGE, "--geometry %s does not run %s (%s)",
                            g->name, feature_asked[i].asked, why);
        if ((g->proportional_only & bit) && c != &proportional_control)
            return dem_fail(err, errlen, DEM_EUSAGE,
                            "%s runs under proportional loading only on --geometry %s (%s): not "
                            "with --path or --loading confined",
                            feature_asked[i].asked, g->name, feature_asked[i].proportional_why);
    }
    return DEM_OK;
}

/* The control of a run: the geometry's control option, the stream's held
 * part and the stress path. */
static const control_ops *run_control(const mech_system *m, const event_options *o)
{
    return control_of(o, m->Fc != NULL);
}

/* The elements of a step, in turn: the critical state recorded, the stop
 * rules, the element degraded (and, on the updated geometry, settled). */
static int run_step(loop_ctx *x, const engine_step *s, int *stop)
{
    const geometry_ops *g = x->geo;
    mech_system *m = x->m;
    int status = 0;
    for (size_t bi = 0; bi < s->n && !*stop && !status; bi++) {
        const candidate *c = s->batch + bi;
        /* a bond broken by a grain fracture earlier in this batch */
        if (c->kind == 0 && !bond_checked(&m->mat, m->state[c->id]))
            continue;
        event_rec r;
        g->element(x, c, s, &r);
        *stop = loop_record(x, &r);
        degrade_count_joint(x, &r); /* --model flat-joint */
        if (!*stop)
            status = g->degrade(x, s, &r, stop); /* Step 5 */
        if (s->what == STEP_FAILURES)
            x->lam_done = r.lambda, x->stage_failures++;
    }
    return status;
}

/* One event's trace: from an equilibrium, the geometry's next steps (a
 * crossing goes on from where it is; failures, the end of a stage or of
 * an increment end the trace).  The last step in *s. */
static int run_trace(loop_ctx *x, engine_step *s, int *stop)
{
    for (;;) {
        int status = x->geo->next(x, s, stop);
        if (status || *stop)
            return status;
        if (s->what == STEP_NONE) {
            x->st->stop = EVENT_STOP_NO_FAILURE;
            loop_say(x, 0, "no element can fail under this load pattern");
            *stop = 1;
            return 0;
        }
        if (s->what == STEP_STAGE_END || s->what == STEP_INCREMENT)
            return 0;
        if ((status = run_step(x, s, stop)) || *stop || s->what != STEP_CROSSING)
            return status;
    }
}

/* The loop: until a stop rule holds or a status ends it. */
static int run_loop(loop_ctx *x, int stop)
{
    const event_options *o = x->o;
    int status = 0;
    while (!status && stop != 1) {
        if (o->max_events > 0 && (long)x->rr->nev >= o->max_events) {
            x->st->stop = EVENT_STOP_EVENTS;
            break;
        }
        if (dem_interrupted) {
            status = loop_interrupted(x);
            break;
        }
        stop = 0;
        if ((status = x->geo->equilibrium(x))) /* Step 3 */
            break;
        engine_step s = {0};
        if ((status = run_trace(x, &s, &stop)) || stop)
            continue;
        if (s.what == STEP_FAILURES && x->geo->after && (status = x->geo->after(x, &s)))
            break;
        if (x->ctl->advance)
            status = x->ctl->advance(x, &s, &stop);
    }
    return status;
}

dem_status events_run(mech_system *m, const event_options *o, dem_stream *out, event_stats *st,
                      char *msg, size_t msglen)
{
    memset(st, 0, sizeof *st);
    st->stability_min_mu = st->stability_last_mu = INFINITY;
    const geometry_ops *g = geometry_of(o);
    const control_ops *c = run_control(m, o);
    run_record rr;
    loop_ctx x = {.m = m, .o = o, .st = st, .rr = &rr, .geo = g, .ctl = c, .msg = msg,
                  .msglen = msglen};
    if (!(g->controls & c->kind)) { /* the strategies' declarations */
        snprintf(msg, msglen, "--geometry %s does not run the %s control", g->name, c->name);
        return (dem_status)EXIT_USAGE;
    }
    loop_record_init(&rr, m, o);
    st->stop = EVENT_STOP_RUNNING;
    st->until_strain = o->until_strain;
    int stop = 0, status = g->init(&x, &stop);
    if (!status)
        status = c->begin(&x);
    if (!status)
        status = run_loop(&x, stop);
    if (status == DEM_EINTERRUPTED)
        st->stop = EVENT_STOP_INTERRUPTED;
    else if (status == EXIT_UNRESTORED)
        st->stop = EVENT_STOP_UNRESTORED;
    else if (status && status != EXIT_COLLAPSE)
        st->stop = EVENT_STOP_ERROR;
    if (g->end)
        g->end(&x, status);
    if (o->progress == 1 && rr.nev && o->progress_fn)
        o->progress_fn(o->progress_arg, "", EVENT_PROGRESS_END);
    loop_final_frames(&x, &rr);
    st->events = (long)rr.nev;
    st->first_failure_load_fraction = loop_first_failure_fraction(&rr, st);
    loop_write_output(&x, out, rr.ev, rr.nev, rr.fr, rr.nfr);
    if (g->finish)
        g->finish(&x, out);
    if (c->finish)
        c->finish(&x, out);
    loop_record_free(&rr);
    if (c->free)
        c->free(&x);
    g->free(&x);
    return status;
}

static void print_counts(FILE *f, const event_stats *es, const mech_system *m, int check)
{
    stat_fint(f, "events", es->events);
    stat_fdouble(f, "peak_load_factor", es->peak_load_factor);
    stat_fint(f, "peak_event", es->peak_event);
    stat_fdouble(f, "axial_strain_at_peak", es->axial_strain_at_peak);
    stat_fdouble(f, "first_failure_load_fraction", es->first_failure_load_fraction);
    stat_fint(f, "tensile", es->tensile);
    stat_fint(f, "shear", es->shear);
    stat_fint(f, "grain", es->grain);
    if (es->affine) { /* only for non-proportional runs: a default run's stats are unchanged */
        stat_fint(f, "contact", es->contact);
        stat_fint(f, "cascade", es->cascade);
        stat_fint(f, "stages", es->stages);
    }
    stat_fint(f, "updates", m->updates);
    stat_fint(f, "updown_calls", m->updown_calls);
    stat_fint(f, "refactorizations", m->refactorizations);
    stat_fint(f, "residual_refactorizations", es->residual_refactors);
    stat_fdouble(f, "max_residual", es->max_residual);
    if (check)
        stat_fdouble(f, "max_imbalance", es->max_imbalance);
    stat_fdouble(f, "max_pin_force", es->max_pin_force);
    stat_fdouble(f, "rcond", m->rcond);
    stat_fdouble(f, "rcond_min", m->rcond_min);
    stat_fint(f, "rcond_refactorizations", es->rcond_refactors);
    stat_fint(f, "refinements", m->refinements);
    stat_fint(f, "correction_solves", m->corrections);
    stat_fint(f, "correction_fallbacks", m->correction_fallbacks);
    stat_fdouble(f, "max_update_residual", es->max_update_residual);
    stat_fint(f, "batches", es->batches);
    stat_fdouble(f, "max_compliance_ratio", es->max_compliance_ratio);
    const char *mname[3] = {"first", "peak", "max"};
    const mech_motion *mm[3] = {&es->motion_first, &es->motion_to_peak, &es->motion_max};
    for (int k = 0; k < 3; k++) {
        char key[64];
        snprintf(key, sizeof key, "%s_grain_displacement_ratio", mname[k]);
        stat_fdouble(f, key, mm[k]->disp_ratio);
        snprintf(key, sizeof key, "%s_grain_turn_ratio", mname[k]);
        stat_fdouble(f, key, mm[k]->turn_ratio);
        snprintf(key, sizeof key, "%s_grain_rotation", mname[k]);
        stat_fdouble(f, key, mm[k]->rotation);
    }
    stat_fint(f, "residual_floor_accepts", es->floor_accepts);
    stat_fint(f, "load_path_searches", es->bearing_path_searches);
    stat_fint(f, "rattlers", (long long)m->nrattler);
    stat_fint(f, "mechanisms", (long long)m->nmechanism);
    stat_fint(f, "pins", (long long)m->npin);
    stat_fint(f, "status_iterations", es->status_iterations);
    stat_fint(f, "status_unresolved", es->status_unresolved);
    if (bond_model_coulomb(&m->mat)) { /* the paper's model: its stats unchanged */
        stat_fint(f, "slip_iterations", es->slip_iterations);
        stat_fint(f, "slip_changes", es->slip_changes);
        stat_fint(f, "slip_refactorizations", es->slip_refactors);
        stat_fint(f, "slip_extrapolations", es->slip_extrapolations);
        stat_fint(f, "slip_capped", es->slip_capped);
        stat_fint(f, "slip_unsettled", es->slip_unsettled);
        stat_fdouble(f, "max_slip_violation", es->max_slip_violation);
        stat_fint(f, "contacts", es->contacts);
    }
    stat_fdouble(f, "max_overlap_ratio", es->max_overlap_ratio);
    if (m->mat.bending > 0) /* --bending only: the default stats unchanged */
        stat_fint(f, "bending_failures", es->bending_failures);
    if (m->joint) { /* --model flat-joint only */
        stat_fint(f, "partial_failures", es->partial_failures);
        stat_fint(f, "joint_failures", es->joint_failures);
    }
}

void events_print_stats(FILE *f, const event_stats *es, const mech_system *m, int check,
                        double seconds_build, double seconds_factor_loop)
{
    print_counts(f, es, m, check);
    stat_fint(f, "frames", es->frames);
    stat_fint(f, "dofs", (long long)m->ndof);
    stat_fint(f, "pin_rounds", m->pin_rounds);
    stat_fstr(f, "ordering", mech_ordering_name(m));
    stat_fdouble(f, "factor_nnz", m->analyze_lnz);
    stat_fdouble(f, "factor_flops", m->analyze_flops);
    stat_fdouble(f, "seconds_analyze", m->t_analyze);
    stat_fdouble(f, "seconds_first_factor", m->t_first_factor);
    stat_fstr(f, "stop", event_stop_name(es->stop));
    if (es->stop == EVENT_STOP_UNRESTORED || es->stop == EVENT_STOP_INTERRUPTED) {
        /* a run that stopped short: where, and where it was to go (make, REPORT.md) */
        stat_fdouble(f, "stopped_at_axial_strain", es->last_axial_strain);
        /* confining: the held confinement was still settling (no axial stage yet) */
        stat_fstr(f, "stopped_in_stage", es->last_held ? "confining" : "axial");
        if (es->until_strain > 0)
            stat_fdouble(f, "until_strain", es->until_strain);
    }
    stat_fdouble(f, "seconds_build", seconds_build);
    stat_fdouble(f, "seconds_update", m->t_update);
    stat_fdouble(f, "seconds_solve", m->t_solve);
    stat_fdouble(f, "seconds_factor", m->t_factor);
    stat_fdouble(f, "seconds_factor_loop", seconds_factor_loop);
    stat_fdouble(f, "seconds_search", es->t_search);
    if (es->updated) { /* --geometry updated only: a default run's stats unchanged */
        stat_fint(f, "geometry_updates", es->geometry_updates);
        stat_fint(f, "geometry_refactors", es->geometry_refactors);
        stat_fint(f, "tangent_indefinite", es->tangent_indefinite);
        stat_fint(f, "equilibrium_iterations", es->equilibrium_iterations);
        stat_fdouble(f, "max_equilibrium_residual", es->max_equilibrium_residual);
        stat_fint(f, "unsettled", es->unsettled);
        stat_fint(f, "stick_restores", es->stick_restores);
        stat_fint(f, "relaxations", es->relaxations);
        stat_fint(f, "relaxation_steps", es->relaxation_steps);
        stat_fdouble(f, "seconds_relax", es->t_relax);
        stat_fint(f, "relax_stalled", es->relax_stalled);
        stat_fdouble(f, "max_unbalanced_ratio", es->max_unbalanced_ratio);
        stat_fint(f, "free_grains", es->free_grains);
        stat_fint(f, "regularised", es->regularised);
        stat_fint(f, "slow_accepted", es->slow_accepted);
        if (es->compare_steps > 0) { /* --solver-compare only */
            stat_fint(f, "compare_steps", es->compare_steps);
            stat_fdouble(f, "seconds_compare", es->t_compare);
            stat_fint(f, "compare_stalled", es->compare_stalled);
        }
        /* the factorizations (Cholesky's numeric ones and the consistent
         * tangent's LU) and the preconditioned solves that stand in for
         * them (the share of the run: seconds_factor_share) */
        stat_fint(f, "factorizations", m->refactorizations + es->lu_factorizations);
        stat_fint(f, "lu_factorizations", es->lu_factorizations);
        stat_fint(f, "krylov_solves", es->krylov_solves);
        stat_fint(f, "krylov_iterations", es->krylov_iterations);
        stat_fint(f, "krylov_fallbacks", es->krylov_fallbacks);
        stat_fdouble(f, "seconds_lu_factor", es->t_lu_factor);
        stat_fint(f, "contacts_formed", es->contacts_formed);
        stat_fint(f, "cascade_events", es->cascade_events);
        stat_fint(f, "increments", es->increments);
        stat_fdouble(f, "axial_stage_strain", es->axial_stage_strain);
        stat_fint(f, "instability_events", es->instability_events);
        stat_fdouble(f, "instability_max_grain_share", es->instability_max_grain_share);
        stat_fdouble(f, "energy_released", es->energy_released);
        for (int r = 0; r < SOLVER_NREASONS; r++) { /* the restorations' convergence reasons */
            char key[48];
            snprintf(key, sizeof key, "restore_%s", solver_reason_name(r));
            stat_fint(f, key, es->restore_reasons[r]);
        }
        stat_fstr(f, "restore_reason", solver_reason_name(es->restore_last));
    }
    if (es->explicit_run) { /* --solver explicit only: a default run's stats unchanged */
        stat_fint(f, "explicit_steps", es->explicit_steps);
        stat_fint(f, "explicit_settle_steps", es->explicit_settle_steps);
        stat_fint(f, "explicit_contact_scans", es->explicit_scans);
        stat_fint(f, "contacts_formed", es->contacts_formed);
        stat_fdouble(f, "axial_stage_strain", es->axial_stage_strain);
        stat_fdouble(f, "explicit_unbalanced_first_failure", es->explicit_unbalanced_first);
        stat_fdouble(f, "explicit_unbalanced_peak", es->explicit_unbalanced_peak);
    }
    if (m->sides == SIDES_MEMBRANE) { /* assemble --sides membrane only: at the last state */
        long grains;
        double length;
        mech_membrane_stats(m, &grains, &length);
        stat_fint(f, "membrane_grains", grains);
        stat_fdouble(f, "membrane_resultant_length", length);
    }
    if (es->platen_friction) { /* assemble --platen-friction only */
        stat_fint(f, "platen_contacts", es->platen_contacts);
        stat_fint(f, "platen_sliding", es->platen_sliding);
        stat_fdouble(f, "max_platen_friction_ratio", es->max_platen_friction_ratio);
    }
    if (es->stability_checks > 0) { /* --stability-every only: a default run's stats unchanged */
        stat_fint(f, "stability_checks", es->stability_checks);
        stat_fint(f, "stability_events", es->stability_events);
        stat_fint(f, "stability_factorizations", es->stability_factorizations);
        stat_fint(f, "stability_mode_triggers", es->stability_mode_triggers);
        stat_fdouble(f, "stability_min_mu", es->stability_min_mu);
        stat_fdouble(f, "stability_last_mu", es->stability_last_mu);
        stat_fdouble(f, "seconds_stability", es->t_stability);
    }
}

