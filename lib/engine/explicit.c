/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The explicit strategy of the event engine (load-step --solver explicit;
 * docs/MODEL-large.md, "The explicit mode"): the other end of the trade
 * from the event-driven loop.  The updated geometry's state and springs
 * (lib/engine/updated.c, its init, records and checks; large_eval of
 * lib/engine/updated_springs.c, every spring's force by its law on the
 * deformed geometry) are driven by explicit damped steps while the top
 * platen moves at a constant strain rate, PFC's way: central differences,
 * density scaling (each dof's mass the Gershgorin row sum of the springs'
 * stiffness, so that the unit step is stable; the step is the unit of
 * time), Cundall's local damping (each dof's unbalanced force less
 * alpha |f| against its velocity).  The axial load factor is the platen's
 * reaction.  At every step each element is checked against its envelope
 * (bond.h, by the updated geometry's cascade check); a failure is an event
 * recorded at the step's state and degraded by the engine's rule
 * (loop_degrade), and every element beyond its envelope at that state
 * fails next.  No linear system is solved for the steps: the factor is
 * left stale (a contact scan rebuilds it, mech_add_springs, on the intact
 * stiffness). */
#include "updated.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "util.h"

/* The explicit run beside the updated geometry's state (x->gs, a
 * large_ctx first): velocities and masses per dof, the grains' positions
 * at the last contact scan, the per-grain scratch of the envelope check. */
typedef struct {
    double *V;               /* velocity (displacement per step) of each dof */
    double *mass;            /* density-scaled mass of each dof (0: no spring, not moved) */
    double *Uscan;           /* U at the last contact scan */
    double *fmax;            /* per grain: the check's scratch */
    int64_t *fbond;
    double *kn_keep, *ks_keep; /* the springs' stiffness around a contact scan */
    size_t keep_cap;
    event_options o_degrade; /* the run's options with exact: the factor marked stale */
    double dtop;             /* the top platen's displacement per step (rate x H) */
    double res;              /* |R| / |F_ext| at the last eval */
    int settle;              /* --explicit-settle: the platen holds until res <= it */
    candidate one;
} explicit_run;

static large_ctx *ctx_of(loop_ctx *x) { return x->gs; }

/* The masses: each dof's Gershgorin row sum of sum k b b' over its springs
 * (kn bn bn' + ks bs bs' on the gradients of the last geometry), with each
 * spring's stiffest state (intact, or a contact's, or its current law's
 * tangent), so that the step stays stable as springs soften and close:
 * omega_max <= 1 < 2, the central-difference limit. */
static void explicit_masses(explicit_run *E, large_ctx *L)
{
    large_masses(L, fmax(1, L->m->mat.contact_stiffness), E->mass);
}

/* The forces at the current state (large_eval), the load factor set to
 * the top platen's reaction (R[top] = 0: lambda F[top] + F_c[top] is the
 * springs' force on the platen, so the lateral load follows it as the
 * loading's ratio asks).  Returns |R| / |F_ext| over the free dofs. */
static double explicit_eval(large_ctx *L)
{
    const mech_system *m = L->m;
    int64_t top = m->dof_top;
    large_eval(L, L->U, L->lambda);
    double dl = -L->R[top] / m->F[top];
    L->lambda += dl;
    for (size_t j = 0; j < L->nd; j++) {
        L->R[j] += dl * m->F[j];
        L->Fext[j] += dl * m->F[j];
    }
    L->R[top] = 0;
    double fn = large_norm2(L->Fext, L->nd);
    return large_norm2(L->R, L->nd) / (fn > 0 ? fn : 1);
}

/* One dof's step: its velocity changed by the unbalanced force less the
 * local damping against its velocity relative to vref (the homogeneous
 * deformation's at its place), and its displacement by the new velocity. */
static void damp_step(explicit_run *E, large_ctx *L, size_t j, double vref, double alpha)
{
    double f = L->R[j], v = E->V[j], w = v - vref;
    f -= alpha * fabs(f) * (w > 0 ? 1 : w < 0 ? -1 : 0);
    E->V[j] = v + f / E->mass[j];
    L->U[j] += E->V[j];
}

/* One step from the forces of the last eval: central differences with
 * unit step and density-scaled masses, and Cundall's local damping (the
 * force less alpha |f| sign(v), v of the half step before) on each grain's
 * velocity relative to the homogeneous deformation of the platens' motion
 * (v_x = v_right x / W, v_y = v_top y / H): the steady motion of a
 * quasi-static compression is not a velocity to damp (damped, it drags
 * every grain moving with the platen, and the fluctuations' rectified
 * damping lags the specimen behind it: docs/MODEL-large.md).  The top
 * platen moves by the rate, or stays (hold: a settling after a failure). */
static void explicit_advance(explicit_run *E, large_ctx *L, double alpha, int hold)
{
    const mech_system *m = L->m;
    int64_t top = m->dof_top, right = m->dof_right;
    double vt = hold ? 0 : -E->dtop, vr = right >= 0 ? E->V[right] : 0;
    for (size_t g = 0; g < L->ng; g++) {
        int64_t d = m->gdof[g];
        if (d < 0)
            continue;
        double vx = vr * L->xc[g] / L->W, vy = vt * L->yc[g] / L->H;
        for (int c = 0; c < 3; c++)
            if (E->mass[d + c] > 0)
                damp_step(E, L, (size_t)(d + c), c == 0 ? vx : c == 1 ? vy : 0, alpha);
    }
    if (right >= 0 && E->mass[right] > 0)
        damp_step(E, L, (size_t)right, 0, alpha);
    L->U[top] += vt;
    E->V[top] = vt;
}

/* The velocities of a start: the homogeneous field of the platen's
 * motion, v_y = -rate y (the lateral and rotational ones 0). */
static void affine_start(explicit_run *E, large_ctx *L, double rate)
{
    const mech_system *m = L->m;
    memset(E->V, 0, L->nd * sizeof *E->V);
    for (size_t g = 0; g < L->ng; g++)
        if (m->gdof[g] >= 0)
            E->V[m->gdof[g] + 1] = -rate * L->yc[g];
}

/* A contact scan is due once a grain moved half the candidate margin
 * since the last one: two grains farther apart than the margin then cannot
 * have met (a Verlet list's rule). */
static int scan_due(const explicit_run *E, const large_ctx *L)
{
    const mech_system *m = L->m;
    double lim = 0.5 * L->o->solver.contact_margin * L->rmin, lim2 = lim * lim;
    for (size_t g = 0; g < L->ng; g++) {
        int64_t d = m->gdof[g];
        if (d < 0)
            continue;
        double dx = L->U[d] - E->Uscan[d], dy = L->U[d + 1] - E->Uscan[d + 1];
        if (dx * dx + dy * dy >= lim2)
            return 1;
    }
    return 0;
}

/* The candidate contacts around the current positions (the updated
 * geometry's scan, large_scan_contacts), the membrane on the deformed
 * boundary, and the masses again when springs were added.  The scan's new
 * pattern is factored (mech_add_springs): on the intact stiffness of the
 * stream's springs, which is positive definite where the damaged one need
 * not be (a grain whose bonds all failed), and which no step here solves
 * with; their stiffness is put back after. */
static int explicit_scan(loop_ctx *x, explicit_run *E, large_ctx *L)
{
    mech_system *m = L->m;
    size_t nb = L->nb, added = 0;
    if (E->keep_cap < nb) {
        E->keep_cap = 2 * nb;
        E->kn_keep = xrealloc(E->kn_keep, E->keep_cap * sizeof *E->kn_keep);
        E->ks_keep = xrealloc(E->ks_keep, E->keep_cap * sizeof *E->ks_keep);
    }
    memcpy(E->kn_keep, m->kn, nb * sizeof *m->kn);
    memcpy(E->ks_keep, m->ks, nb * sizeof *m->ks);
    for (size_t k = 0; k < L->nb0; k++)
        m->kn[k] = m->kn0[k], m->ks[k] = m->ks0[k];
    int st = large_scan_contacts(L, L->o->solver.contact_margin, &added);
    memcpy(m->kn, E->kn_keep, nb * sizeof *m->kn);
    memcpy(m->ks, E->ks_keep, nb * sizeof *m->ks);
    if (st)
        return st;
    x->st->explicit_scans++;
    x->st->contacts_formed += (long)added;
    memcpy(E->Uscan, L->U, L->nd * sizeof *L->U);
    if (m->sides == SIDES_MEMBRANE &&
        (st = mech_membrane_update(m, L->xc, L->yc, L->ytop, x->msg, x->msglen)))
        return st;
    if (added)
        explicit_masses(E, L);
    return 0;
}

/* Steps until an element is beyond its envelope (a failure: the step's
 * state is the event's) or the platen reaches --until-strain (the run
 * stops there, after its last event).  Each step: the forces and the
 * platen's reaction, a contact scan when due, the envelope check, the
 * Coulomb contacts' reference accepted, the step.  With --explicit-settle
 * TOL, after a failure the platen holds and the steps relax the specimen
 * until |R| / |F_ext| <= TOL before any element is checked again (the
 * event-driven loop's rule: the elements beyond their envelope at the new
 * equilibrium fail next), then the loading resumes from the platen's
 * homogeneous field. */
static int explicit_next(loop_ctx *x, engine_step *s, int *stop)
{
    explicit_run *E = x->ss;
    large_ctx *L = ctx_of(x);
    const event_options *o = x->o;
    const mech_system *m = x->m;
    s->batch = &E->one;
    s->n = 1;
    s->cap = INFINITY;
    s->pick_mode = 0;
    for (;;) {
        if (dem_interrupted)
            return loop_interrupted(x);
        E->res = explicit_eval(L);
        if (!isfinite(E->res))
            return loop_say(x, EXIT_DATA,
                            "the explicit steps diverged after %ld steps (a force is not finite)",
                            x->st->explicit_steps);
        if (scan_due(E, L)) {
            int st = explicit_scan(x, E, L);
            if (st)
                return st;
            E->res = explicit_eval(L);
        }
        if (E->settle && E->res > o->explicit_settle) { /* held: relax on, no checks */
            large_accept_contacts(L);
            explicit_advance(E, L, o->explicit_damping, 1);
            x->st->explicit_steps++, x->st->explicit_settle_steps++;
            continue;
        }
        if (E->settle) /* settled: the loading goes on from the platen's field */
            E->settle = 0, affine_start(E, L, o->explicit_rate);
        int kind = 0;
        size_t id = 0;
        if (large_beyond(L, E->fmax, E->fbond, &kind, &id)) {
            E->one = (candidate){L->lambda, kind, id};
            s->what = STEP_FAILURES;
            return 0;
        }
        if (-L->U[m->dof_top] / m->box_height - x->strain0 >= o->until_strain) {
            x->st->stop = EVENT_STOP_STRAIN;
            *stop = 1;
            return 0;
        }
        large_accept_contacts(L);
        explicit_advance(E, L, o->explicit_damping, 0);
        x->st->explicit_steps++;
    }
}

/* Degrade the element by the engine's rule, on the stream's springs (the
 * grain incidence is theirs) and with the factor marked stale instead of
 * updated (no step solves with it). */
static int explicit_degrade(loop_ctx *x, const engine_step *s, const event_rec *r, int *stop)
{
    (void)s, (void)stop;
    explicit_run *E = x->ss;
    large_ctx *L = ctx_of(x);
    const event_options *o = x->o;
    x->u = L->U;
    x->m->nbond = L->nb0;
    x->o = &E->o_degrade;
    int st = loop_degrade(x, r);
    x->o = o;
    x->m->nbond = L->nb;
    E->settle = o->explicit_settle > 0;
    return st;
}

/* The updated geometry's state (its init: the springs on the packed
 * geometry, the candidate contacts, a held confinement settled by its
 * restoration), then the drive: masses, velocities from rest except the
 * affine field of the platen's motion (v_y = -rate y: the transient of a
 * platen started against a specimen at rest is not part of the trade). */
static int explicit_init(loop_ctx *x, int *stop)
{
    int status = updated_geometry.init(x, stop);
    explicit_run *E = xcalloc(1, sizeof *E);
    x->ss = E;
    if (status)
        return status;
    large_ctx *L = ctx_of(x);
    const mech_system *m = x->m;
    event_stats *st = x->st;
    st->updated = 0; /* its stats are the restoration's: the explicit ones instead */
    st->explicit_run = 1;
    size_t nd1 = L->nd ? L->nd : 1, ng1 = L->ng ? L->ng : 1;
    E->V = xcalloc(nd1, sizeof *E->V);
    E->mass = xcalloc(nd1, sizeof *E->mass);
    E->Uscan = xcalloc(nd1, sizeof *E->Uscan);
    E->fmax = xcalloc(ng1, sizeof *E->fmax);
    E->fbond = xcalloc(ng1, sizeof *E->fbond);
    E->o_degrade = *x->o;
    E->o_degrade.exact = 1;
    E->dtop = x->o->explicit_rate * m->box_height;
    memcpy(E->Uscan, L->U, L->nd * sizeof *L->U);
    explicit_eval(L);
    large_put_geometry(L); /* the gradients of the masses: this state's */
    explicit_masses(E, L);
    affine_start(E, L, x->o->explicit_rate);
    return 0;
}

static int explicit_equilibrium(loop_ctx *x)
{
    (void)x; /* no equilibrium is restored: the steps go on */
    return 0;
}

static void explicit_element(loop_ctx *x, const candidate *c, const engine_step *s,
                             event_rec *r)
{
    updated_geometry.element(x, c, s, r);
}

static void explicit_before_record(loop_ctx *x, event_rec *r)
{
    updated_geometry.before_record(x, r);
}

/* After the record: the quasi-static measure, |R| / |F_ext| of the step,
 * at the first failure and at the peak. */
static void explicit_after_record(loop_ctx *x, const event_rec *r)
{
    explicit_run *E = x->ss;
    event_stats *st = x->st;
    updated_geometry.after_record(x, r);
    if (bond_mode_is_crack(r->mode) && st->tensile + st->shear + st->grain == 1)
        st->explicit_unbalanced_first = E->res;
    if (st->peak_event == st->events)
        st->explicit_unbalanced_peak = E->res;
}

static void explicit_end(loop_ctx *x, int status) { updated_geometry.end(x, status); }

static void explicit_finish(loop_ctx *x, dem_stream *out) { updated_geometry.finish(x, out); }

static void explicit_free(loop_ctx *x)
{
    explicit_run *E = x->ss;
    if (E) {
        free(E->V), free(E->mass), free(E->Uscan), free(E->fmax), free(E->fbond);
        free(E->kn_keep), free(E->ks_keep);
        free(E);
    }
    x->ss = NULL;
    if (x->gs)
        updated_geometry.free(x);
}

const geometry_ops explicit_geometry = {
    .name = "explicit",
    .controls = CONTROL_DISPLACEMENT,
    .features = FEATURE_FRICTIONAL | FEATURE_PLATEN_FRICTION,
    .proportional_only = 0,
    .why_not = "its steps drive the top platen at --explicit-rate on the updated geometry's "
               "springs; no force-controlled ramp, stress path, stability check, bending "
               "springs, flat-joint elements or rolling limit (not measured in this mode)",
    .init = explicit_init,
    .equilibrium = explicit_equilibrium,
    .next = explicit_next,
    .element = explicit_element,
    .degrade = explicit_degrade,
    .before_record = explicit_before_record,
    .after_record = explicit_after_record,
    .end = explicit_end,
    .finish = explicit_finish,
    .free = explicit_free,
};
