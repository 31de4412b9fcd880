/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The frozen geometry (frozen.h), the paper's loop of section 4.3.3 as a
 * strategy of the engine (run.h): at the head of an event the unit solve
 * with consistent statuses and the checks that stop a collapsed specimen;
 * the next step from every element's load factor (a failure or a
 * --batch-tol batch, after the stability check; under a held part the
 * trace of u_c + lambda u_v with its crossings and the cascade at lambda
 * 0); degradation of the failed element; the load-bearing paths after a
 * failure (section 4.3.3 stops when none is left). */
#include "frozen.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "degrade.h"
#include "util.h"

/* A contact-event cap per trace: a bond may cross back after others flip,
 * but not without end. */
#define EVENT_CROSSINGS_PER_BOND 4

static int witness_holds(const mech_system *m, const bearing_path_witness *w)
{
    if (!w->have)
        return 0;
    for (size_t i = 0; i < w->n; i++) {
        size_t k = w->bond[i];
        if (!m->active[k] || !bond_bears_compression(&m->mat, m->state[k]))
            return 0;
    }
    return 1;
}

/* --check: is the witness a chain of bonds from to_wall back to from_wall,
 * each sharing a grain with the next? */
static int witness_connected(const mech_system *m, const bearing_path_witness *w, int64_t from_wall,
                             int64_t to_wall)
{
    if (w->n < 2 || m->bb[w->bond[0]] != to_wall || m->bb[w->bond[w->n - 1]] != from_wall)
        return 0;
    int64_t c = m->ba[w->bond[0]]; /* the grain the walk is at */
    for (size_t i = 1; i < w->n; i++) {
        size_t k = w->bond[i];
        if (m->ba[k] != c && m->bb[k] != c)
            return 0;
        c = m->ba[k] == c ? m->bb[k] : m->ba[k];
    }
    return c == from_wall;
}

/* Is there a path of intact or shear-failed bonds (with --contact, of any
 * bonds: a contact carries compression; bond_bears_compression) from a
 * grain bonded to the loaded wall to a grain bonded to the resisting wall?
 * A breadth-first search when the witness (the path found last time) is
 * cut; pbond[g] is the bond the search reached grain g by. */
static int bearing_path(loop_ctx *x, int64_t from_wall, int64_t to_wall, char *seen, size_t *queue,
                     size_t *pbond, bearing_path_witness *w)
{
    mech_system *m = x->m;
    if (witness_holds(m, w))
        return 1;
    w->have = 0;
    x->st->bearing_path_searches++;
    size_t head = 0, tail = 0;
    memset(seen, 0, m->ngrain ? m->ngrain : 1);
    for (size_t k = 0; k < m->nbond; k++) {
        if (!m->active[k] || m->bb[k] != from_wall)
            continue;
        if (!bond_bears_compression(&m->mat, m->state[k]))
            continue;
        if (!seen[m->ba[k]])
            seen[m->ba[k]] = 1, pbond[m->ba[k]] = k, queue[tail++] = (size_t)m->ba[k];
    }
    while (head < tail) {
        size_t g = queue[head++];
        for (size_t e = x->gstart[g]; e < x->gstart[g + 1]; e++) {
            size_t k = x->ginc[e];
            if (!bond_bears_compression(&m->mat, m->state[k]))
                continue;
            if (m->bb[k] == to_wall) { /* found: keep it as the witness */
                w->n = 0;
                w->bond[w->n++] = k;
                for (size_t c = g;;) {
                    size_t kb = pbond[c];
                    w->bond[w->n++] = kb;
                    if (m->bb[kb] < 0) /* the wall bond the search started from */
                        break;
                    c = m->ba[kb] == (int64_t)c ? (size_t)m->bb[kb] : (size_t)m->ba[kb];
                }
                w->have = 1;
                if (x->o->check && !witness_connected(m, w, from_wall, to_wall))
                    return -1;
                return 1;
            }
            int64_t o = m->ba[k] == (int64_t)g ? m->bb[k] : m->ba[k];
            if (o >= 0 && !seen[o])
                seen[o] = 1, pbond[o] = k, queue[tail++] = (size_t)o;
        }
    }
    return 0;
}

/* The checks after a solve that stop the loop when the specimen has
 * collapsed (compliance, pin force) or, with --check, when equilibrium or
 * the normal-law sides fail.  0 to go on, else the status (message set). */
static int collapse_checks(loop_ctx *x, size_t nev, double resid, long unresolved0)
{
    mech_system *m = x->m;
    const event_options *o = x->o;
    event_stats *st = x->st;
    double compliance = 0; /* F'u under the unit load, over the intact specimen's */
    for (size_t j = 0; j < m->ndof; j++)
        compliance += m->F[j] * x->u[j];
    if (nev == 0)
        x->compliance0 = compliance;
    compliance = x->compliance0 > 0 ? compliance / x->compliance0 : 1;
    if (compliance > st->max_compliance_ratio)
        st->max_compliance_ratio = compliance;
    /* auto: 0.1 / residual (the load goes through failed bonds in series),
     * at most 1e6 (beyond, the stiff springs' forces lose digits) */
    double max_compliance = o->max_compliance > 0 ? o->max_compliance
                                                  : fmin(0.1 / m->mat.residual, 1e6);
    if (compliance > max_compliance) {
        st->stop = EVENT_STOP_COLLAPSE;
        return loop_say(x, EXIT_COLLAPSE,
                   "specimen collapsed after event %zu: no load-bearing path of intact bonds, "
                   "the load is carried by failed bonds (compliance %.3g times the "
                   "intact specimen's, above --max-compliance %.3g)",
                   nev, compliance, max_compliance);
    }
    double pin = mech_pin_force(m, x->u);
    if (pin > st->max_pin_force)
        st->max_pin_force = pin;
    if (pin > EVENT_PIN_FORCE_TOL) {
        st->stop = EVENT_STOP_COLLAPSE;
        return loop_say(x, EXIT_COLLAPSE,
                   "no load-bearing path: the load is carried by a rigid mode (pin force %g)", pin);
    }
    if (!o->check)
        return 0;
    double eq = mech_equilibrium(m, x->u);
    if (eq > st->max_imbalance)
        st->max_imbalance = eq;
    double eq_tol = x->resid_limit > EVENT_CHECK_EQUILIBRIUM ? x->resid_limit
                                                           : EVENT_CHECK_EQUILIBRIUM;
    if (eq > eq_tol || resid > x->resid_limit)
        return loop_say(x, EXIT_DATA,
                   "check failed before event %zu: equilibrium %g (tol %g), residual %g "
                   "(tol %g)",
                   nev + 1, eq, eq_tol, resid, x->resid_limit);
    size_t bad = st->status_unresolved == unresolved0 ? frozen_side_mismatches(x) : 0;
    if (bad)
        return loop_say(x, EXIT_DATA,
                   "check failed before event %zu: %zu bonds on the wrong side of "
                   "their normal law (tension / compression status)",
                   nev + 1, bad);
    return 0;
}

/* No load-bearing path left between the platens of the loading: collapse (section
 * 4.3.3 stops; exit 3).  0, or the status with the message. */
static int check_bearing_paths(loop_ctx *x, long e, bearing_scratch *ps)
{
    const mech_system *m = x->m;
    int axial = m->loading != LOADING_UNIAXIAL_LATERAL;
    int lateral = m->loading != LOADING_UNIAXIAL_AXIAL && m->sides == SIDES_PLATEN;
    int bearing_axial = axial ? bearing_path(x, WALL_TOP, WALL_BOTTOM, ps->seen, ps->queue, ps->pbond,
                                       &ps->axial)
                           : 1;
    int bearing_lateral = lateral ? bearing_path(x, WALL_RIGHT, WALL_LEFT, ps->seen, ps->queue,
                                           ps->pbond, &ps->lateral)
                               : 1;
    if (bearing_axial < 0 || bearing_lateral < 0)
        return loop_say(x, EXIT_DATA,
                   "check failed after event %ld: the load-bearing path found is not a chain of "
                   "bonds between the platens",
                   e);
    int lost_axial = !bearing_axial, lost_lateral = !bearing_lateral;
    if (lost_axial || lost_lateral) {
        x->st->stop = EVENT_STOP_COLLAPSE;
        return loop_say(x, EXIT_COLLAPSE,
                   "specimen collapsed after event %ld: no load-bearing path between the %s "
                   "platens",
                   e, lost_axial ? "top and bottom" : "left and right");
    }
    return 0;
}

static int frozen_init(loop_ctx *x, int *stop)
{
    mech_system *m = x->m;
    const event_options *o = x->o;
    *stop = 0;
    frozen_ctx *a = xcalloc(1, sizeof *a);
    x->gs = a;
    /* the correction solve after factor updates (not with --exact: its
     * reference is a full solve with a fresh factor every event) */
    m->correction_tol = o->exact || o->full_solve ? 0 : o->residual_tol;
    size_t ng = m->ngrain, nb = m->nbond, ng1 = ng ? ng : 1, nd1 = m->ndof ? m->ndof : 1;
    size_t nb1 = nb ? nb : 1;
    x->u = a->uv = xcalloc(nd1, sizeof *a->uv);
    x->lam_b = xcalloc(nb1, sizeof *x->lam_b);
    x->lam_g = xcalloc(ng1, sizeof *x->lam_g);
    loop_incidence(x);
    a->fmax = xcalloc(ng1, sizeof *a->fmax);
    a->fbond = xcalloc(ng1, sizeof *a->fbond);
    a->ps = (bearing_scratch){.seen = xcalloc(ng1, 1),
                              .queue = xcalloc(ng1, sizeof *a->ps.queue),
                              .pbond = xcalloc(ng1, sizeof *a->ps.pbond),
                              .axial = {.bond = xcalloc(ng + 2, sizeof(size_t))},
                              .lateral = {.bond = xcalloc(ng + 2, sizeof(size_t))}};
    x->updates_at_refactor = m->updates;
    if (!x->ctl->two_rhs) {
        frozen_slip_init(x);
        return 0;
    }
    x->st->affine = 1;
    x->new_stage = 1;
    a->uc = xcalloc(nd1, sizeof(double));
    a->ut = xcalloc(nd1, sizeof(double));
    a->lam_s = xcalloc(nb1, sizeof(double));
    a->flipped = xcalloc(nb1, sizeof(size_t));
    a->side0 = xcalloc(nb1, 1);
    a->in_flipped = xcalloc(nb1, 1);
    a->fbondc = xcalloc(ng1, sizeof *a->fbondc);
    a->fmaxc = xcalloc(ng1, sizeof *a->fmaxc);
    a->cross_cap = EVENT_CROSSINGS_PER_BOND * (long)nb + 64;
    return 0;
}

/* A zero pivot of a factorization: the specimen can no longer carry load. */
static int zero_pivot(loop_ctx *x)
{
    size_t order;
    long minor = mech_factor_minor(x->m, &order);
    return loop_say(x, EXIT_COLLAPSE,
                    "the specimen can no longer carry load: K not positive definite at event "
                    "%zu (CHOLMOD minor %ld of %zu: a zero pivot; every event so far written)",
                    x->rr->nev, minor, order);
}

/* The head of an equilibrium: a fresh factor every event with --exact;
 * the unresolved-status count before it (--check's side test). */
static long equilibrium_begin(loop_ctx *x)
{
    if (x->o->exact && x->rr->nev > 0)
        mech_factor_invalidate(x->m);
    return x->st->status_unresolved;
}

/* Step 3: unit load solve, with a consistent status, and the checks. */
static int equilibrium_unit(loop_ctx *x)
{
    mech_system *m = x->m;
    event_stats *st = x->st;
    double resid;
    int status;
    long unresolved0 = equilibrium_begin(x);
    if ((status = frozen_solve(x, &resid)) ||
        (status = bond_model_coulomb(&m->mat) ? frozen_slip_status(x, &resid)
                                              : frozen_consistent_status(x, &resid))) {
        if (status == EXIT_COLLAPSE && st->stop != EVENT_STOP_COLLAPSE) {
            st->stop = EVENT_STOP_COLLAPSE;
            zero_pivot(x);
        }
        return status;
    }
    return collapse_checks(x, x->rr->nev, resid, unresolved0);
}

/* --check under a held part: equilibrium of both solves and the sides at
 * lambda 0; the held load must not go through a rigid mode. */
static int held_checks(loop_ctx *x, frozen_ctx *a, double resid, long unresolved0)
{
    mech_system *m = x->m;
    const event_options *o = x->o;
    event_stats *st = x->st;
    size_t nev = x->rr->nev;
    if (o->check) {
        double eq = mech_equilibrium(m, x->u);
        if (eq > st->max_imbalance)
            st->max_imbalance = eq;
        double eq_tol = fmax(x->resid_limit, EVENT_CHECK_EQUILIBRIUM);
        size_t bad =
            st->status_unresolved == unresolved0 ? frozen_side_mismatches_affine(x, a) : 0;
        if (eq > eq_tol || resid > x->resid_limit || bad)
            return loop_say(x, EXIT_DATA,
                            "check failed before event %zu: equilibrium %g (tol %g), residual "
                            "%g (tol %g), %zu bonds on the wrong side of their normal law at "
                            "lambda 0", nev + 1, eq, eq_tol, resid, x->resid_limit, bad);
    }
    double pinc = m->Fcnorm > 0 ? mech_pin_force_rhs(m, m->Fc, a->uc) : 0;
    if (pinc > st->max_pin_force)
        st->max_pin_force = pinc;
    if (pinc > EVENT_PIN_FORCE_TOL) {
        st->stop = EVENT_STOP_COLLAPSE;
        return loop_say(x, EXIT_COLLAPSE,
                        "no load-bearing path: the held load is carried by a rigid mode (pin "
                        "force %g)", pinc);
    }
    if (o->check && m->Fcnorm > 0) {
        double eq = mech_equilibrium_rhs(m, m->Fc, a->uc);
        if (eq > st->max_imbalance)
            st->max_imbalance = eq;
        double eq_tol = fmax(x->resid_limit, EVENT_CHECK_EQUILIBRIUM);
        if (eq > eq_tol)
            return loop_say(x, EXIT_DATA,
                            "check failed before event %zu: equilibrium of the held part %g "
                            "(tol %g)", nev + 1, eq, eq_tol);
    }
    return 0;
}

/* A restart at lambda = 0 under a held part: solve both, sides consistent
 * with the held part, the checks. */
static int equilibrium_pair(loop_ctx *x)
{
    mech_system *m = x->m;
    frozen_ctx *a = x->gs;
    event_stats *st = x->st;
    double resid;
    int status;
    long unresolved0 = equilibrium_begin(x);
    a->lo = 0;
    a->crossings = 0;
    a->no_crossings = 0;
    if ((status = frozen_flip_back(x, a)) || (status = frozen_solve_pair(x, a, &resid)) ||
        (status = frozen_consistent_status_affine(x, a, &resid))) {
        if (status == EXIT_COLLAPSE) {
            st->stop = EVENT_STOP_COLLAPSE;
            zero_pivot(x);
        }
        return status;
    }
    if (x->new_stage && x->rr->nev > 0) { /* the compliance of a new ramp against its own start */
        double c0 = 0;
        for (size_t j = 0; j < m->ndof; j++)
            c0 += m->F[j] * x->u[j];
        x->compliance0 = c0;
    }
    x->new_stage = 0;
    if (x->ctl->kind == CONTROL_HELD_RAMP && !a->strain0_set) {
        /* the axial stage starts from the held confinement: --until-strain counts from it */
        event_rec r0;
        loop_kinematics(m, a->uc, 1.0, &r0);
        x->strain0 = x->st->axial_stage_strain = r0.eps_axial, a->strain0_set = 1;
    }
    /* the shared checks without --check's side test (the sides here are
     * those at lambda = 0: frozen_side_mismatches_affine) */
    const event_options *o = x->o;
    event_options onc = *o;
    onc.check = 0;
    x->o = &onc;
    status = collapse_checks(x, x->rr->nev, resid, unresolved0);
    x->o = o;
    return status ? status : held_checks(x, a, resid, unresolved0);
}

static int frozen_equilibrium(loop_ctx *x)
{
    return x->ctl->two_rhs ? equilibrium_pair(x) : equilibrium_unit(x);
}

/* Step 4 under the unit load: the next failure (with --batch-tol: every
 * element near it), after the stability check of this damage state. */
static int next_unit(loop_ctx *x, engine_step *s, int *stop)
{
    frozen_ctx *a = x->gs;
    double t0 = dem_seconds(), lambda_min;
    int found = frozen_search(x, &lambda_min, a->fmax, a->fbond);
    s->n = found ? frozen_batch(x, lambda_min, &a->batch, &a->batch_cap) : 0;
    x->st->t_search += dem_seconds() - t0;
    if (!found) {
        s->what = STEP_NONE;
        return 0;
    }
    x->st->batches++;
    s->what = STEP_FAILURES;
    int status = frozen_stability_step(x, x->o->stability_every > 0 ? &a->stab : NULL,
                                       lambda_min, &s->cap, stop, a->batch, &s->pick_mode);
    if (s->pick_mode)
        s->n = 1;
    s->batch = a->batch;
    return status;
}

/* The next step of the trace from a->lo under a held part: the stage's
 * end, a crossing, the cascade at lambda 0, or failures. */
static int next_pair(loop_ctx *x, engine_step *s, int *stop)
{
    (void)stop;
    frozen_ctx *a = x->gs;
    double t0 = dem_seconds(), lam_f, lam_x;
    size_t kx, cid;
    int ckind;
    frozen_affine_search(x, a, a->fbond, a->fmaxc, a->fbondc, &lam_f, &lam_x, &kx, &ckind,
                         &cid);
    x->st->t_search += dem_seconds() - t0;
    if (!a->batch_cap)
        a->batch = xrealloc(a->batch, (a->batch_cap = 16) * sizeof *a->batch);
    s->batch = a->batch;
    if (ckind < 0 && fmin(lam_f, lam_x) > x->lam_end) { /* the stage's target */
        x->lam_done = x->lam_end;
        s->what = STEP_STAGE_END;
        return 0;
    }
    if (ckind < 0 && lam_x < lam_f) { /* a contact event: the side flips */
        a->batch[0] = (candidate){lam_x, 2, kx};
        s->n = 1;
        s->what = STEP_CROSSING;
        return 0;
    }
    if (ckind < 0 && !isfinite(lam_f)) {
        s->what = STEP_NONE;
        return 0;
    }
    /* failures: the cascade at lambda 0 one at a time, else as the
     * proportional loop (one element, or a --batch-tol batch) */
    a->cascade = ckind >= 0;
    if (a->cascade) {
        a->batch[0] = (candidate){0, ckind, cid};
        s->n = 1;
        x->st->cascade++;
    } else
        s->n = frozen_batch(x, lam_f, &a->batch, &a->batch_cap);
    s->batch = a->batch;
    x->st->batches++;
    s->what = STEP_FAILURES;
    return 0;
}

static int frozen_next(loop_ctx *x, engine_step *s, int *stop)
{
    s->cap = INFINITY;
    s->pick_mode = 0;
    return x->ctl->two_rhs ? next_pair(x, s, stop) : next_unit(x, s, stop);
}

/* The critical state of an element of the step. */
static void frozen_element(loop_ctx *x, const candidate *c, const engine_step *s, event_rec *r)
{
    frozen_ctx *a = x->gs;
    if (x->ctl->two_rhs) {
        frozen_affine_element_rec(x, a, c->kind, c->id, a->cascade ? a->fbondc : a->fbond,
                                  c->lambda, r);
        return;
    }
    frozen_element_rec(x, c->kind, c->id, a->fbond, r);
    if (r->lambda > s->cap)
        r->lambda = s->cap;
    if (s->pick_mode)
        r->mode = s->pick_mode;
    loop_kinematics(x->m, x->u, r->lambda, r);
    x->ctl->stresses(x, r->lambda, r);
    loop_overlap_stat(x, r->lambda);
}

/* Under a held part an event is recorded with its total displacement. */
static void frozen_before_record(loop_ctx *x, event_rec *r)
{
    (void)r;
    if (x->ctl->two_rhs)
        x->u = ((frozen_ctx *)x->gs)->ut;
}

static void frozen_after_record(loop_ctx *x, const event_rec *r)
{
    (void)r;
    x->u = ((frozen_ctx *)x->gs)->uv;
}

/* A crossing: the bond's side flips, the trace goes on from its lambda. */
static int cross(loop_ctx *x, const event_rec *r)
{
    mech_system *m = x->m;
    frozen_ctx *a = x->gs;
    size_t kx = (size_t)r->element;
    frozen_note_flip(a, m, kx);
    m->tension_side[kx] = !m->tension_side[kx];
    double kn, ks, resid;
    bond_stiffness_n(&m->mat, m->state[kx], m->tension_side[kx], m->shear_failures[kx],
                     m->kn0[kx], m->ks0[kx], &kn, &ks);
    int status;
    if ((status = mech_set_spring(m, kx, kn, ks, !x->o->exact, x->msg, x->msglen)) ||
        (status = frozen_solve_pair(x, a, &resid)))
        return status;
    a->lo = r->lambda;
    if (++a->crossings > a->cross_cap) {
        x->st->status_unresolved++;
        a->no_crossings = 1;
    }
    return 0;
}

/* Step 5: degrade the element (a crossing: flip its side). */
static int frozen_degrade(loop_ctx *x, const engine_step *s, const event_rec *r, int *stop)
{
    (void)stop;
    if (s->what == STEP_CROSSING)
        return cross(x, r);
    frozen_ctx *a = x->gs;
    if (x->ctl->two_rhs)
        x->u = a->ut;
    int status = loop_degrade(x, r);
    x->u = a->uv;
    return status;
}

static int frozen_after(loop_ctx *x, const engine_step *s)
{
    (void)s;
    return check_bearing_paths(x, (long)x->rr->nev, &((frozen_ctx *)x->gs)->ps);
}

/* The platens at lambda along u_c + lambda u_v (a stage's end). */
static void frozen_state_at(loop_ctx *x, double lambda, event_rec *r)
{
    frozen_ctx *a = x->gs;
    mech_system *m = x->m;
    for (size_t j = 0; j < m->ndof; j++)
        a->ut[j] = a->uc[j] + lambda * x->u[j];
    loop_kinematics(m, a->ut, 1.0, r);
}

static void frozen_finish(loop_ctx *x, dem_stream *out)
{
    (void)out;
    frozen_ctx *a = x->gs;
    mech_system *m = x->m;
    if (x->ctl->two_rhs)
        return;
    x->st->t_stability = a->stab.seconds;
    for (size_t k = 0; k < m->nbond; k++)
        x->st->contacts += m->active[k] && m->state[k] == BOND_CONTACT;
}

static void frozen_free(loop_ctx *x)
{
    frozen_ctx *a = x->gs;
    stability_free(&a->stab, x->m);
    free(a->ps.queue), free(a->ps.seen), free(a->ps.pbond), free(a->ps.axial.bond),
        free(a->ps.lateral.bond);
    free(a->fbond), free(a->fbondc), free(a->fmax), free(a->fmaxc), free(a->batch);
    free(a->uc), free(a->ut), free(a->lam_s), free(a->flipped), free(a->side0),
        free(a->in_flipped);
    free(a->uv), free(x->lam_b), free(x->lam_g), free(x->gstart), free(x->ginc);
    free(x->gap0), free(x->chg), free(x->chg_kn), free(x->chg_ks), free(x->chg_side);
    free(x->cand), free(x->slip_d), free(x->slip_x), free(x->slip_pass);
    free(a);
    x->gs = NULL;
}

const geometry_ops frozen_geometry = {
    .name = "frozen",
    .controls = CONTROL_PROPORTIONAL | CONTROL_HELD_RAMP | CONTROL_PATH,
    .features = FEATURE_STABILITY | FEATURE_BENDING | FEATURE_FRICTIONAL | FEATURE_FLAT_JOINT,
    /* the frictional model's slip statuses are settled for u = lambda u1, not
     * for u_c + lambda u_v; the initial-stress stiffness of u_c + lambda u_v
     * is not built (docs/MODEL-frictional.md, docs/MODEL-stability.md) */
    .proportional_only = FEATURE_STABILITY | FEATURE_FRICTIONAL | FEATURE_FLAT_JOINT,
    .why_not = "on the packed geometry a platen contact's slip is not followed",
    .init = frozen_init,
    .equilibrium = frozen_equilibrium,
    .next = frozen_next,
    .element = frozen_element,
    .degrade = frozen_degrade,
    .after = frozen_after,
    .state_at = frozen_state_at,
    .before_record = frozen_before_record,
    .after_record = frozen_after_record,
    .finish = frozen_finish,
    .free = frozen_free,
};
