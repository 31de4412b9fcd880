/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The controls of the event engine (run.h): what the load is at a value of
 * the control, the stop rule, and the stages.
 *   proportional  F lambda (the paper's loading, u = lambda u1);
 *   held + ramp   F_c + lambda F, a held confinement and a ramped part
 *                 (--loading confined; docs/MODEL-mechanics.md,
 *                 "Non-proportional loading");
 *   path          the stages of a stress path (--path), each a held part
 *                 and a ramp from where the stage before ended;
 *   displacement  the top platen's compression (--control displacement,
 *                 the updated geometry; docs/MODEL-large.md). */
#include "run.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "util.h"

/* The stages of a held + ramp or path run. */
typedef struct {
    const stress_path *path; /* NULL: one stage, the stream's loading */
    size_t stage;
    double stage_peak;       /* a path's stop rule --until-post-peak: the stage's own peak */
    long stage_peak_event, stage_below;
    /* the end of every stage reached (the stages section of a path run) */
    struct stage_end {
        long stage, line, event;
        double sa, sl, ea, el;
    } *ends;
    size_t nends, ends_cap;
} stage_ctx;

static void stresses_of(const mech_system *m, const double *u, double lambda, event_rec *r)
{
    double W = m->box_width, H = m->box_height;
    if (m->loading == LOADING_BIAXIAL) {
        r->sigma_axial = lambda / W;
        r->sigma_lateral = lambda / (m->ratio * W);
    } else if (m->loading == LOADING_HYDROSTATIC) {
        r->sigma_axial = lambda / W;
        r->sigma_lateral = lambda / W;
    } else if (m->loading == LOADING_UNIAXIAL_AXIAL) {
        r->sigma_axial = lambda / W;
        r->sigma_lateral = 0;
    } else {
        /* the held top platen's reaction, compression positive */
        double f = 0;
        for (size_t k = 0; k < m->nbond; k++) {
            if (!m->active[k] || m->bb[k] != WALL_TOP)
                continue;
            double dn, ds;
            mech_spring_disp(m, k, u, &dn, &ds);
            f -= m->kn[k] * dn;
        }
        r->sigma_axial = lambda * f / W;
        r->sigma_lateral = lambda / H;
    }
}

/* The proportional load at lambda: the stresses of the loading. */
static void proportional_stresses(loop_ctx *x, double lambda, event_rec *r)
{
    stresses_of(x->m, x->u, lambda, r);
}

/* The held part and lambda times the ramp. */
static void held_ramp_stresses(loop_ctx *x, double lambda, event_rec *r)
{
    const mech_system *m = x->m;
    r->sigma_axial = m->held_axial + lambda * m->ramp_axial / m->box_width;
    r->sigma_lateral = m->held_lateral + lambda * m->ramp_lateral / m->box_width;
}

static int plain_stop_rule(loop_ctx *x, long e, const event_rec *r)
{
    return loop_stop_rule(x, x->rr, e, r);
}

/* The stop rules of a path run: those of loop_stop_rule with --until-post-peak
 * against the stage's own peak of load factor (the load factor starts
 * from 0 in every stage). */
static int path_stop_rule(loop_ctx *x, long e, const event_rec *r)
{
    stage_ctx *a = x->cs;
    const event_options *o = x->o;
    int failure = bond_mode_is_crack(r->mode); /* as stop_rule: only failures count */
    if (failure && (r->lambda > a->stage_peak || !a->stage_peak_event))
        a->stage_peak = r->lambda, a->stage_peak_event = e;
    int below = o->until_post_peak > 0 && e > a->stage_peak_event && a->stage_peak > 0 &&
                r->lambda <= o->until_post_peak * a->stage_peak;
    if (failure)
        a->stage_below = below ? a->stage_below + 1 : 0;
    if (a->stage_below > 0 && a->stage_below >= o->post_peak_window) {
        x->st->stop = EVENT_STOP_POST_PEAK;
        return 1;
    }
    event_options no_peak = *o;
    no_peak.until_post_peak = 0;
    x->o = &no_peak;
    int stop = loop_stop_rule(x, x->rr, e, r);
    x->o = o;
    return stop;
}

/* The held stresses and ramp of stage i, and its end in load factor
 * (INFINITY: none).  0, or EXIT_DATA for a target behind the start. */
static int stage_begin(loop_ctx *x, stage_ctx *a, double sa, double sl, double *lam_end)
{
    mech_system *m = x->m;
    *lam_end = INFINITY;
    x->stage_failures = 0;
    a->stage_peak = 0, a->stage_peak_event = 0, a->stage_below = 0;
    if (!a->path)
        return 0;
    const path_stage *g = a->path->stage + a->stage;
    int st = mech_set_affine_load(m, sa, sl, g->da, g->dl, x->msg, x->msglen);
    if (st)
        return st;
    if (g->until == UNTIL_STRESS) {
        double from = path_measure(g, sa, sl), rate = path_rate(g, m->box_width);
        *lam_end = (g->target - from) / rate;
        if (!(*lam_end > 0))
            return loop_say(x, EXIT_DATA,
                       "%s:%ld: non-monotone target: %s stress %g is not %s the stage's start "
                       "%g (reached after the failures of the stage before)",
                       a->path->source, g->line, g->kind == STAGE_HYDROSTATIC ? "mean" : "the",
                       g->target, rate > 0 ? "above" : "below", from);
    }
    return 0;
}

static int stages_begin(loop_ctx *x)
{
    const event_options *o = x->o;
    stage_ctx *a = xcalloc(1, sizeof *a);
    x->cs = a;
    a->path = o->path;
    x->lam_end = INFINITY;
    if (o->path && !mech_loading_both_platens(x->m->loading))
        return loop_say(x, EXIT_USAGE,
                        "--path needs both platens free (a stream assembled with --loading "
                        "biaxial, hydrostatic or confined, not %s)",
                        mech_loading_name(x->m->loading));
    return stage_begin(x, a, o->path ? o->path->start_axial : 0,
                       o->path ? o->path->start_lateral : 0, &x->lam_end);
}

/* After a step: a stage ends at its target (the step says so) or after
 * its count of failures; the next stage starts from this one's end. */
static int stages_advance(loop_ctx *x, const engine_step *s, int *stop)
{
    stage_ctx *a = x->cs;
    mech_system *m = x->m;
    const path_stage *g = a->path ? a->path->stage + a->stage : NULL;
    int stage_done = s->what == STEP_STAGE_END;
    if (g && g->until == UNTIL_FAILURES && x->stage_failures >= (long)g->target)
        stage_done = 1;
    if (!stage_done)
        return 0;
    double lam_done = x->lam_done;
    x->st->stages++;
    double sa = m->held_axial + lam_done * m->ramp_axial / m->box_width;
    double sl = m->held_lateral + lam_done * m->ramp_lateral / m->box_width;
    if (a->nends == a->ends_cap)
        a->ends = xrealloc(a->ends, (a->ends_cap = 2 * a->ends_cap + 8) * sizeof *a->ends);
    event_rec er;
    x->geo->state_at(x, lam_done, &er);
    a->ends[a->nends++] = (struct stage_end){(long)a->stage + 1,
                                             a->path ? a->path->stage[a->stage].line : 0,
                                             (long)x->rr->nev, sa, sl, er.eps_axial,
                                             er.eps_lateral};
    if (!a->path || ++a->stage >= a->path->n) {
        x->st->stop = EVENT_STOP_PATH_END;
        *stop = 1;
        return 0;
    }
    int st = stage_begin(x, a, sa, sl, &x->lam_end);
    if (!st)
        x->new_stage = 1;
    return st;
}

/* Where each stage ended: the states between the events (a path run). */
static void stages_finish(loop_ctx *x, dem_stream *out)
{
    stage_ctx *a = x->cs;
    if (!a || !a->path)
        return;
    dem_section *sg = dem_new_section(out, "stages",
                                      "stage:i line:i event:i axial_stress:f lateral_stress:f "
                                      "axial_strain:f lateral_strain:f",
                                      a->nends);
    for (size_t i = 0; i < a->nends; i++) {
        DEM_I(sg, i, 0) = a->ends[i].stage;
        DEM_I(sg, i, 1) = a->ends[i].line;
        DEM_I(sg, i, 2) = a->ends[i].event;
        DEM_F(sg, i, 3) = a->ends[i].sa;
        DEM_F(sg, i, 4) = a->ends[i].sl;
        DEM_F(sg, i, 5) = a->ends[i].ea;
        DEM_F(sg, i, 6) = a->ends[i].el;
    }
}

static void stages_free(loop_ctx *x)
{
    stage_ctx *a = x->cs;
    if (a)
        free(a->ends);
    free(a);
    x->cs = NULL;
}

static int no_begin(loop_ctx *x)
{
    x->lam_end = INFINITY;
    return 0;
}

const control_ops proportional_control = {
    .name = "proportional",
    .kind = CONTROL_PROPORTIONAL,
    .begin = no_begin,
    .stresses = proportional_stresses,
    .stop_rule = plain_stop_rule,
};

const control_ops held_ramp_control = {
    .name = "held confinement and ramp",
    .kind = CONTROL_HELD_RAMP,
    .two_rhs = 1,
    .begin = stages_begin,
    .stresses = held_ramp_stresses,
    .stop_rule = plain_stop_rule,
    .advance = stages_advance,
    .finish = stages_finish,
    .free = stages_free,
};

const control_ops path_control = {
    .name = "stress path",
    .kind = CONTROL_PATH,
    .two_rhs = 1,
    .begin = stages_begin,
    .stresses = held_ramp_stresses,
    .stop_rule = path_stop_rule,
    .advance = stages_advance,
    .finish = stages_finish,
    .free = stages_free,
};

const control_ops displacement_control = {
    .name = "displacement",
    .kind = CONTROL_DISPLACEMENT,
    .begin = no_begin,
    .stresses = proportional_stresses,
    .stop_rule = plain_stop_rule,
};
