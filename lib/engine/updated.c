/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The updated geometry as a strategy of the engine (updated.h, run.h;
 * load-step --geometry updated; docs/MODEL-large.md): from an
 * equilibrium, the unit solve on the deformed geometry gives every
 * element's rate and the increment of the control to the next failure;
 * the state moves there and equilibrium is restored; the element fails
 * and is degraded, equilibrium restored again; every element then beyond
 * its envelope at the same control fails next (a cascade), and an
 * equilibrium that needed a motion is an instability event of its own. */
#include "updated.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "boundary.h"
#include "cells.h"
#include "degrade.h"
#include "joint.h"
#include "util.h"

/* ---- elements: state, proportional factor, rates ---- */

static int bond_is_checked(const large_ctx *L, size_t k)
{
    const mech_system *m = L->m;
    return k < L->nb0 && m->active[k] && !L->coulomb[k] && bond_checked(&m->mat, m->state[k]);
}

static int bears(const large_ctx *L, size_t k)
{
    const mech_system *m = L->m;
    if (!m->active[k])
        return 0;
    if (L->coulomb[k])
        return L->fn[k] < 0;
    return bond_bears_compression(&m->mat, m->state[k]);
}

/* Eq. 3: the compressive normal force fn < 0 of spring k on its grains. */
static void grain_note(const mech_system *m, size_t k, double fn, double *fmax, int64_t *fbond)
{
    int64_t e[2] = {m->ba[k], m->bb[k]};
    for (int i = 0; i < 2; i++)
        if (e[i] >= 0 && -fn > fmax[e[i]])
            fmax[e[i]] = -fn, fbond[e[i]] = (int64_t)k;
}

/* Each grain's largest compressive bond force at the trial state into
 * fmax (and its bond in fbond).  The flat joint (the stream's springs
 * with a joint): the joint's net normal force, the sum over its elements
 * that bear (as the frozen loop's eq3_joint), noted at its first element. */
static void grain_forces(large_ctx *L, double *fmax, int64_t *fbond)
{
    const mech_system *m = L->m;
    double jsum = 0;
    size_t jfirst = 0;
    for (size_t g = 0; g < L->ng; g++)
        fmax[g] = 0, fbond[g] = -1;
    for (size_t k = 0; k < L->nb; k++) {
        if (m->joint && k < L->nb0) {
            if (k == 0 || m->joint[k] != m->joint[k - 1])
                jsum = 0, jfirst = k;
            jsum += bears(L, k) ? L->fn[k] : 0;
            if (joint_last_element(m->joint, L->nb0, k) && jsum < 0)
                grain_note(m, jfirst, jsum, fmax, fbond);
            continue;
        }
        if (!bears(L, k) || !(L->fn[k] < 0))
            continue;
        grain_note(m, k, L->fn[k], fmax, fbond);
    }
}

static double grain_factor(const large_ctx *L, size_t g, double fmax)
{
    const mech_system *m = L->m;
    if (m->gdof[g] < 0 || !grain_checked(&m->mat, m->fractured[g]))
        return INFINITY;
    double f = grain_load_factor(&m->mat, m->gr[g], fmax);
    return m->fractured[g] ? f * grain_strength_factor(&m->mat, m->fractured[g]) : f;
}

static double bond_factor(const large_ctx *L, size_t k)
{
    const mech_system *m = L->m;
    double W = m->width[k];
    return bond_load_factor_n(&m->mat, L->fn[k] / W, fabs(L->fs[k]) / W, m->wall[k],
                              m->state[k] == BOND_SHEAR ? m->shear_failures[k] : 0);
}

/* The most overloaded element at the trial state (proportional factor
 * below 1 - --solver-beyond): *kind 0 bond, 1 grain; 0 when none. */
static int beyond(large_ctx *L, double *fmax, int64_t *fbond, int *kind, size_t *id)
{
    double best = 1 - L->o->solver.beyond;
    int found = 0;
    for (size_t k = 0; k < L->nb0; k++) {
        if (!bond_is_checked(L, k))
            continue;
        double f = bond_factor(L, k);
        if (f < best)
            best = f, *kind = 0, *id = k, found = 1;
    }
    grain_forces(L, fmax, fbond);
    for (size_t g = 0; g < L->ng; g++) {
        double f = grain_factor(L, g, fmax[g]);
        if (f < best)
            best = f, *kind = 1, *id = g, found = 1;
    }
    return found;
}

/* Eq. 3 along the increment: the load factor of the grains of spring k
 * under its normal force fn + t fnv into lam_g. */
static void grain_rate(large_ctx *L, size_t k, double fn, double fnv)
{
    const mech_system *m = L->m;
    const bond_material *mat = &m->mat;
    int64_t e[2] = {m->ba[k], m->bb[k]};
    for (int i = 0; i < 2; i++) {
        int64_t g = e[i];
        if (g < 0 || m->gdof[g] < 0 || !grain_checked(mat, m->fractured[g]))
            continue;
        double sf = m->fractured[g] ? grain_strength_factor(mat, m->fractured[g]) : 1;
        double lg = grain_load_factor_affine(mat, m->gr[g], -fn / sf, -fnv / sf, 0);
        if (lg < L->lam_g[g])
            L->lam_g[g] = lg;
    }
}

/* The increment t >= 0 of the control that brings the next element to
 * its envelope along the unit rate (L->uv scaled to the control):
 * *kind, *id; INFINITY when none can fail. */
static double next_failure(large_ctx *L, double scale, int *kind, size_t *id)
{
    mech_system *m = L->m;
    const bond_material *mat = &m->mat;
    double best = INFINITY;
    for (size_t g = 0; g < L->ng; g++)
        L->lam_g[g] = INFINITY;
    double jf = 0, jv = 0; /* the flat joint: its net normal force and rate */
    for (size_t k = 0; k < L->nb; k++) {
        if (k < L->nb0)
            L->lam_b[k] = INFINITY;
        int joint = m->joint && k < L->nb0;
        if (joint && (k == 0 || m->joint[k] != m->joint[k - 1]))
            jf = jv = 0;
        double dnv = 0, dsv = 0;
        if (m->active[k]) {
            mech_spring_disp(m, k, L->uv, &dnv, &dsv);
            dnv *= scale, dsv *= scale;
        }
        double fnv = L->kn_t[k] * dnv, fsv = L->ks_t[k] * dsv;
        if (joint) { /* Eq. 3 on the joint's net force, at its last element */
            if (bears(L, k))
                jf += L->fn[k], jv += fnv;
            if (joint_last_element(m->joint, L->nb0, k))
                grain_rate(L, k, jf, jv);
        }
        if (!m->active[k])
            continue;
        if (!joint && bears(L, k)) /* Eq. 3 along the increment */
            grain_rate(L, k, L->fn[k], fnv);
        if (!bond_is_checked(L, k))
            continue;
        double W = m->width[k];
        L->lam_b[k] = bond_load_factor_affine(mat, L->fn[k] / W, L->fs[k] / W, fnv / W, fsv / W,
                                              m->wall[k], 0);
        if (L->lam_b[k] < best)
            best = L->lam_b[k], *kind = 0, *id = k;
    }
    for (size_t g = 0; g < L->ng; g++)
        if (L->lam_g[g] < best)
            best = L->lam_g[g], *kind = 1, *id = g;
    return best;
}

/* ---- records ---- */

/* The stream's springs only, for the record keeping of events.c. */
static void stream_bonds(large_ctx *L) { L->m->nbond = L->nb0; }
static void all_bonds(large_ctx *L) { L->m->nbond = L->nb; }

static void state_rec(large_ctx *L, event_rec *r)
{
    const mech_system *m = L->m;
    r->lambda = L->lambda;
    r->total = 1;
    loop_kinematics(m, L->U, 1.0, r);
    double fa = m->dof_top >= 0 ? -(L->lambda * m->F[m->dof_top] + (m->Fc ? m->Fc[m->dof_top] : 0))
                                : 0;
    double fl = m->dof_right >= 0
                    ? -(L->lambda * m->F[m->dof_right] + (m->Fc ? m->Fc[m->dof_right] : 0))
                    : 0;
    r->sigma_axial = fa / L->W;
    /* a membrane: its pressure (assemble --sides membrane) */
    r->sigma_lateral = m->sides == SIDES_MEMBRANE ? L->lambda * m->mem_ramp + m->mem_held
                                                  : fl / L->H;
}

static void element_state(large_ctx *L, int kind, size_t id, const int64_t *fbond, event_rec *r)
{
    const mech_system *m = L->m;
    memset(r, 0, sizeof *r);
    state_rec(L, r);
    r->kind = kind;
    r->element = (long)id;
    if (kind == 0) {
        double W = m->width[id];
        r->mode = bond_failure_mode(&m->mat, L->fn[id] / W, fabs(L->fs[id]) / W, m->wall[id]);
        r->x = m->cx[id], r->y = m->cy[id];
        r->angle = event_angle(-m->ny[id], m->nx[id]);
    } else {
        int64_t k = fbond[id];
        r->mode = MODE_GRAIN;
        r->x = L->xc[id], r->y = L->yc[id];
        r->angle = k >= 0 ? event_angle(m->nx[k], m->ny[k]) : 0;
    }
}

typedef struct {
    const large_ctx *L;
    double worst;
} overlap_scan;

static int overlap_pair(size_t i, size_t j, double d2, void *vc)
{
    overlap_scan *c = vc;
    const double *r = c->L->m->gr;
    double ov = (r[i] + r[j] - sqrt(d2)) / fmin(r[i], r[j]);
    if (ov > c->worst)
        c->worst = ov;
    return 0;
}

/* The largest overlap of two grains at this state, over every pair (the
 * cell list at the current centres), linked by a spring or not. */
static void overlap(large_ctx *L)
{
    const mech_system *m = L->m;
    double rmax = 0;
    for (size_t g = 0; g < L->ng; g++)
        rmax = fmax(rmax, m->gr[g]);
    cell_grid cg;
    cells_build(&cg, L->ng, L->xc, L->yc, 2 * rmax);
    overlap_scan c = {L, L->st->max_overlap_ratio};
    cells_for_each_pair(&cg, 2 * rmax, overlap_pair, &c);
    cells_free(&cg);
    L->st->max_overlap_ratio = c.worst;
}

/* The state an event is recorded with: contact points and normals of
 * this state (K's values only), the total displacement, the stream's
 * springs only (the record keeping of lib/engine/run.c). */
static void updated_before_record(loop_ctx *x, event_rec *r)
{
    large_ctx *L = x->gs;
    large_put_geometry(L);
    if (r->kind == 0 && r->mode != MODE_INSTABILITY)
        r->x = L->m->cx[r->element], r->y = L->m->cy[r->element],
        r->angle = event_angle(-L->m->ny[r->element], L->m->nx[r->element]);
    L->x->u = L->U;
    stream_bonds(L);
}

static void updated_after_record(loop_ctx *x, const event_rec *r)
{
    (void)r;
    large_ctx *L = x->gs;
    all_bonds(L);
    overlap(L);
}

/* ---- the instability record ---- */

typedef struct {
    int64_t *event, *grain, *moved;
    double *energy, *drop;
    size_t n, cap;
} instab_log;

static void instab_push(instab_log *g, long event, int64_t grain, double energy, double drop,
                        int64_t moved)
{
    if (g->n == g->cap) {
        g->cap = 2 * g->cap + 16;
        g->event = xrealloc(g->event, g->cap * sizeof *g->event);
        g->grain = xrealloc(g->grain, g->cap * sizeof *g->grain);
        g->moved = xrealloc(g->moved, g->cap * sizeof *g->moved);
        g->energy = xrealloc(g->energy, g->cap * sizeof *g->energy);
        g->drop = xrealloc(g->drop, g->cap * sizeof *g->drop);
    }
    g->event[g->n] = event, g->grain[g->n] = grain, g->moved[g->n] = moved;
    g->energy[g->n] = energy, g->drop[g->n] = drop;
    g->n++;
}

/* Restore equilibrium after a change at a fixed control; an instability
 * (limited steps, or more than --solver-plain-iter iterations) is recorded as
 * its own event.  *stop from the stop rules. */
static int settle(large_ctx *L, instab_log *il, double *U0, int *stop)
{
    const mech_system *m = L->m;
    memcpy(U0, L->U, L->nd * sizeof *U0);
    double lam0 = L->lambda, e0 = (large_eval(L, L->U, L->lambda), L->energy);
    restore_info ri;
    int st = large_restore(L, &ri);
    if (st)
        return st;
    *stop = 0;
    if (!ri.limited && ri.iterations <= L->o->solver.plain_iter)
        return 0;
    /* the motion at this control: grains moved, the one that moved most */
    int64_t most = -1, moved = 0;
    double far = 0;
    for (size_t g = 0; g < L->ng; g++) {
        int64_t d = m->gdof[g];
        if (d < 0)
            continue;
        double s = hypot(L->U[d] - U0[d], L->U[d + 1] - U0[d + 1]);
        moved += s > L->o->solver.moved * m->gr[g];
        if (s > far)
            far = s, most = (int64_t)g;
    }
    double released = e0 + ri.work - L->energy;
    event_rec r;
    memset(&r, 0, sizeof r);
    state_rec(L, &r);
    r.kind = 2;
    r.mode = MODE_INSTABILITY;
    r.element = (long)most;
    r.x = most >= 0 ? L->xc[most] : 0, r.y = most >= 0 ? L->yc[most] : 0;
    r.angle = 0;
    L->st->instability_events++;
    L->st->energy_released += released;
    *stop = loop_record(L->x, &r);
    instab_push(il, (long)L->x->rr->nev, most, released, lam0 - L->lambda, moved);
    return 0;
}

static void write_instabilities(dem_stream *out, const instab_log *il)
{
    dem_section *s = dem_new_section(out, "instabilities",
                                     "event:i grain:i energy:f force_drop:f grains_moved:i", il->n);
    for (size_t i = 0; i < il->n; i++) {
        DEM_I(s, i, 0) = il->event[i];
        DEM_I(s, i, 1) = il->grain[i];
        DEM_F(s, i, 2) = il->energy[i];
        DEM_F(s, i, 3) = il->drop[i];
        DEM_I(s, i, 4) = il->moved[i];
    }
}

/* ---- the loop ---- */

static int double_cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median_kn0(const mech_system *m, size_t nb)
{
    double *v = xcalloc(nb ? nb : 1, sizeof *v);
    size_t n = 0;
    for (size_t k = 0; k < nb; k++)
        if (m->active[k] && m->bb[k] >= 0)
            v[n++] = m->kn0[k];
    double med = 0;
    if (n) {
        qsort(v, n, sizeof *v, double_cmp);
        med = v[n / 2];
    }
    free(v);
    return med;
}

/* Every grain a body: the rattlers and mechanisms get dofs of their own,
 * each with a regularisation of the tangent (mech_all_grain_dofs: 1e-8 of
 * a contact's normal stiffness, times r^2 on a rotation) that is in K only,
 * never in the residual, so that it changes no equilibrium; the skeleton's
 * dofs have none, so its tangent stays exact (docs/MODEL-large.md, "Every
 * grain is a body"). */
#define LARGE_TANGENT_REG 1e-8

static int large_init(large_ctx *L)
{
    mech_system *m = L->m;
    L->ng = m->ngrain, L->nb0 = L->nb = m->nbond;
    L->npin0 = m->npin;
    /* a contact between grains that meet: the median grain bond's Kn0
     * times the contact stiffness; frictional: Ks = Kn G / E, mu; the
     * paper's rules: frictionless */
    L->kn_contact = m->mat.contact_stiffness * median_kn0(m, L->nb);
    if (m->joint) /* the flat joint: the median cement bond's Kn0, not its elements' */
        L->kn_contact *= m->mat.joint_elements;
    L->ks_contact = bond_model_coulomb(&m->mat) ? L->kn_contact * m->mat.G / m->mat.E : 0;
    size_t nfree = 0;
    L->reg = LARGE_TANGENT_REG * L->kn_contact;
    int st = mech_all_grain_dofs(m, L->reg, &nfree, L->x->msg, L->x->msglen);
    if (st)
        return st;
    L->st->free_grains = (long)nfree;
    L->nd = m->ndof;
    L->dof_grain = xcalloc(L->nd ? L->nd : 1, sizeof *L->dof_grain);
    for (size_t j = 0; j < L->nd; j++)
        L->dof_grain[j] = -1;
    for (size_t g = 0; g < L->ng; g++)
        for (int c = 0; c < 3; c++)
            L->dof_grain[m->gdof[g] + c] = (int64_t)g;
    L->H = m->box_height, L->W = m->box_width;
    L->gx0 = m->gx, L->gy0 = m->gy;
    size_t ng1 = L->ng ? L->ng : 1, nd1 = L->nd ? L->nd : 1;
    L->xc = xcalloc(ng1, sizeof *L->xc), L->yc = xcalloc(ng1, sizeof *L->yc);
    memcpy(L->xc, L->gx0, L->ng * sizeof *L->xc);
    memcpy(L->yc, L->gy0, L->ng * sizeof *L->yc);
    L->U = xcalloc(nd1, sizeof *L->U), L->Ut = xcalloc(nd1, sizeof *L->Ut);
    L->Ubest = xcalloc(nd1, sizeof *L->Ubest), L->Urest = xcalloc(nd1, sizeof *L->Urest);
    L->Ulook = xcalloc(nd1, sizeof *L->Ulook);
    L->R = xcalloc(nd1, sizeof *L->R), L->du = xcalloc(nd1, sizeof *L->du);
    L->uv = xcalloc(nd1, sizeof *L->uv), L->Fext = xcalloc(nd1, sizeof *L->Fext);
    L->lam_b = xcalloc(L->nb0 ? L->nb0 : 1, sizeof *L->lam_b);
    L->lam_g = xcalloc(ng1, sizeof *L->lam_g);
    large_grow_arrays(L, 0, L->nb);
    /* the Coulomb contacts' reference: none yet (a stream whose springs
     * are contacts already starts from fs = 0 at the packed state) */
    memset(L->ds_c, 0, L->nb * sizeof *L->ds_c);
    memset(L->fs_c, 0, L->nb * sizeof *L->fs_c);
    L->rmin = INFINITY;
    for (size_t g = 0; g < L->ng; g++)
        if (m->gdof[g] >= 0)
            L->rmin = fmin(L->rmin, m->gr[g]);
    for (size_t k = 0; k < L->nb; k++) {
        int64_t a = m->ba[k], b = m->bb[k];
        L->d0x[k] = b >= 0 ? L->gx0[b] - L->gx0[a] : 0;
        L->d0y[k] = b >= 0 ? L->gy0[b] - L->gy0[a] : 0;
        L->c0[k] = L->len0[k] = sqrt(L->d0x[k] * L->d0x[k] + L->d0y[k] * L->d0y[k]);
        L->nxf[k] = m->nx[k], L->nyf[k] = m->ny[k];
    }
    L->law = (law_params){.mat = &m->mat, .platen_friction = m->platen_friction,
                          .kn_contact = L->kn_contact, .ks_contact = L->ks_contact,
                          .rolling_friction = m->mat.rolling_friction};
    large_index_pairs(L);
    large_eval(L, L->U, 0);
    size_t added;
    st = large_scan_contacts(L, L->o->solver.contact_margin, &added);
    L->st->contacts_formed = 0; /* the candidates of the packed state are not contacts formed */
    return st;
}

/* A membrane (assemble --sides membrane) put on the deformed boundary of
 * the last eval: its grains, tributary lengths and forces found again
 * (mech_membrane_update), the unit solve stale.  0 without a membrane. */
static int membrane_on_boundary(large_ctx *L)
{
    mech_system *m = L->m;
    if (m->sides != SIDES_MEMBRANE)
        return 0;
    L->uv_ok = 0;
    return mech_membrane_update(m, L->xc, L->yc, L->ytop, L->x->msg, L->x->msglen);
}

/* The platen contacts' stats at the last state (event_stats): the
 * stream's platen springs and the platen contacts formed in the run. */
static void platen_stats(large_ctx *L)
{
    mech_system *m = L->m;
    event_stats *st = L->st;
    st->platen_friction = m->platen_friction > 0;
    if (!st->platen_friction)
        return;
    large_eval(L, L->U, L->lambda);
    boundary_platen_stats(m->platen_friction, L->nb, m->active, m->wall, L->fn, L->fs,
                          &st->platen_contacts, &st->platen_sliding,
                          &st->max_platen_friction_ratio);
}

static void large_free(large_ctx *L)
{
    free(L->xc), free(L->yc), free(L->U), free(L->Ubest), free(L->Urest), free(L->Ulook), free(L->dof_grain), free(L->Ut), free(L->R), free(L->du), free(L->uv);
    free(L->Fext), free(L->lam_b), free(L->lam_g), free(L->d0x), free(L->d0y), free(L->c0), free(L->len0);
    free(L->dn), free(L->ds), free(L->fn), free(L->fs), free(L->ds_c), free(L->fs_c);
    free(L->kn_t), free(L->ks_t), free(L->ks_e), free(L->nxf), free(L->nyf), free(L->coulomb), free(L->flips), free(L->slide), free(L->pairs), free(L->ksig);
    free(L->gnx), free(L->gny), free(L->gdist), free(L->gcx), free(L->gcy);
    free(L->rot), free(L->rot_c), free(L->mr), free(L->mr_c), free(L->kr_t);
    large_lu_drop(&L->lu);
    free(L->x->chg), free(L->x->chg_kn), free(L->x->chg_ks), free(L->x->gstart), free(L->x->ginc);
}

/* The run on the updated geometry: the geometry's state (first, so that
 * x->gs is it) and the loop's scratch. */
typedef struct {
    large_ctx L;
    double *fmax, *U0;
    int64_t *fbond;
    instab_log il;
    int after_failure;       /* the last step degraded and settled a failure */
    candidate one;           /* the element of the step */
    event_options o_held;    /* the held part's settling: force control */
} updated_run;

static int updated_init(loop_ctx *x, int *stop)
{
    mech_system *m = x->m;
    const event_options *o = x->o;
    event_stats *st = x->st;
    updated_run *R = xcalloc(1, sizeof *R);
    large_ctx *L = &R->L;
    x->gs = R;
    *stop = 0;
    st->updated = 1;
    st->affine = m->Fc != NULL;
    st->restore_last = -1; /* none yet */
    L->m = m, L->o = o, L->st = st, L->x = x;
    m->correction_tol = 0; /* every solve a full one on the current factor */
    int status = 0;
    if (o->control == EVENT_CONTROL_DISPLACEMENT && m->dof_top < 0)
        status = large_fail_at(L,
                               EXIT_USAGE,
                               "--control displacement drives the top platen, which is held "
                               "under --loading %s",
                               mech_loading_name(m->loading));
    if (!status)
        status = large_init(L);
    if (!status) { /* the records' copies of U: every grain's dofs now */
        size_t nd1 = L->nd ? L->nd : 1;
        free(x->rr->upeak), free(x->rr->ulast);
        x->rr->upeak = xcalloc(nd1, sizeof *x->rr->upeak);
        x->rr->ulast = xcalloc(nd1, sizeof *x->rr->ulast);
    }
    stream_bonds(L);
    loop_incidence(x); /* the stream's springs: grain fractures */
    all_bonds(L);
    size_t ng1 = L->ng ? L->ng : 1;
    R->fmax = xcalloc(ng1, sizeof *R->fmax), R->U0 = xcalloc(L->nd ? L->nd : 1, sizeof *R->U0);
    R->fbond = xcalloc(ng1, sizeof *R->fbond);
    /* the held part first (confined): equilibrium under F_c at lambda 0,
     * the platens free (the laboratory's confinement before the axial
     * drive), its cascade; then the control */
    R->o_held = *o;
    R->o_held.control = EVENT_CONTROL_FORCE;
    L->o = &R->o_held;
    x->held_stage = 1;
    if (!status)
        status = settle(L, &R->il, R->U0, stop);
    x->held_stage = 0;
    L->o = o;
    if (!status) { /* the axial stage starts here: --until-strain counts from it */
        event_rec r0;
        memset(&r0, 0, sizeof r0);
        state_rec(L, &r0);
        x->strain0 = st->axial_stage_strain = r0.eps_axial;
    }
    return status;
}

static int updated_equilibrium(loop_ctx *x)
{
    (void)x; /* every step ends in equilibrium (settle) */
    return 0;
}

/* A failure at this control (an element beyond its envelope: the cascade),
 * else the unit solve on the deformed geometry, the increment of the
 * control to the next failure (or --max-increment), the step and its
 * equilibrium. */
static int updated_next(loop_ctx *x, engine_step *s, int *stop)
{
    updated_run *R = x->gs;
    large_ctx *L = &R->L;
    mech_system *m = x->m;
    const event_options *o = x->o;
    event_stats *st = x->st;
    int kind = 0, status;
    size_t id = 0;
    s->batch = &R->one;
    s->n = 1;
    s->cap = INFINITY;
    s->pick_mode = 0;
    if (beyond(L, R->fmax, R->fbond, &kind, &id)) { /* a failure at this control */
        st->cascade_events += R->after_failure;
        R->one = (candidate){L->lambda, kind, id};
        s->what = STEP_FAILURES;
        return 0;
    }
    R->after_failure = 0;
    /* a fresh tangent once the normals turned by --geometry-tol */
    large_put_geometry(L);
    st->geometry_updates++;
    if ((status = membrane_on_boundary(L)))
        return status;
    if ((o->geometry_tol <= 0 || large_turn_since_factor(L) > o->geometry_tol) &&
        (status = large_refresh_tangent(L)))
        return status;
    if ((status = large_look_for_contacts(L)) || (status = large_unit_solve(L)))
        return status;
    large_eval(L, L->U, L->lambda);
    if ((status = large_apply_tangent(L, 0)) || (status = large_unit_solve(L)))
        return status;
    int disp = o->control == EVENT_CONTROL_DISPLACEMENT;
    double scale = disp ? 1 / -L->uv[m->dof_top] : 1; /* rates per unit of the control */
    double t0 = dem_seconds();
    double t = next_failure(L, scale, &kind, &id);
    st->t_search += dem_seconds() - t0;
    double cap = disp && o->max_increment > 0 ? o->max_increment * L->H : INFINITY;
    if (!isfinite(t) && !isfinite(cap)) {
        s->what = STEP_NONE;
        return 0;
    }
    int step_only = t > cap;
    if (step_only)
        t = cap, st->increments++;
    for (size_t j = 0; j < L->nd; j++)
        L->U[j] += t * scale * L->uv[j];
    L->lambda += t * scale;
    if ((status = settle(L, &R->il, R->U0, stop)) || *stop)
        return status;
    R->one = (candidate){L->lambda, kind, id};
    s->what = step_only ? STEP_INCREMENT : STEP_FAILURES;
    return 0;
}

static void updated_element(loop_ctx *x, const candidate *c, const engine_step *s, event_rec *r)
{
    (void)s;
    updated_run *R = x->gs;
    grain_forces(&R->L, R->fmax, R->fbond);
    element_state(&R->L, c->kind, c->id, R->fbond, r);
}

/* Degrade the element and restore equilibrium at the same control. */
static int updated_degrade(loop_ctx *x, const engine_step *s, const event_rec *r, int *stop)
{
    (void)s;
    updated_run *R = x->gs;
    large_ctx *L = &R->L;
    L->x->u = L->U;
    stream_bonds(L);
    int st = loop_degrade(x, r);
    all_bonds(L);
    if (st)
        return st;
    L->uv_ok = 0;
    st = settle(L, &R->il, R->U0, stop);
    R->after_failure = 1;
    return st;
}

static void updated_end(loop_ctx *x, int status)
{
    updated_run *R = x->gs;
    if (status == EXIT_COLLAPSE)
        x->st->stop = EVENT_STOP_COLLAPSE;
    stream_bonds(&R->L);
}

/* The instabilities section, the largest share of instability events one
 * grain moved most in, the contacts and the platens' stats. */
static void updated_finish(loop_ctx *x, dem_stream *out)
{
    updated_run *R = x->gs;
    large_ctx *L = &R->L;
    mech_system *m = x->m;
    event_stats *st = x->st;
    instab_log *il = &R->il;
    write_instabilities(out, il);
    solver_header(out, &x->o->solver); /* the knobs given, where not the defaults */
    if (il->n) {
        long *cnt = xcalloc(L->ng ? L->ng : 1, sizeof *cnt), best = 0;
        for (size_t i = 0; i < il->n; i++)
            if (il->grain[i] >= 0 && ++cnt[il->grain[i]] > best)
                best = cnt[il->grain[i]];
        st->instability_max_grain_share = (double)best / (double)il->n;
        free(cnt);
    }
    for (size_t k = 0; k < L->nb; k++)
        st->contacts += m->active[k] && (k >= L->nb0 ? L->dn[k] < 0 : m->state[k] == BOND_CONTACT);
    platen_stats(L);
}

static void updated_free(loop_ctx *x)
{
    updated_run *R = x->gs;
    instab_log *il = &R->il;
    free(il->event), free(il->grain), free(il->moved), free(il->energy), free(il->drop);
    free(R->fmax), free(R->fbond), free(R->U0);
    large_free(&R->L);
    free(R);
    x->gs = NULL;
}

const geometry_ops updated_geometry = {
    .name = "updated",
    .controls = CONTROL_PROPORTIONAL | CONTROL_HELD_RAMP | CONTROL_DISPLACEMENT,
    .features = FEATURE_FRICTIONAL | FEATURE_PLATEN_FRICTION | FEATURE_FLAT_JOINT | FEATURE_ROLLING,
    .proportional_only = 0,
    .why_not = "an instability is a motion of the grains there, not a check; stress paths and "
               "bending springs are not on it yet",
    .init = updated_init,
    .equilibrium = updated_equilibrium,
    .next = updated_next,
    .element = updated_element,
    .degrade = updated_degrade,
    .before_record = updated_before_record,
    .after_record = updated_after_record,
    .end = updated_end,
    .finish = updated_finish,
    .free = updated_free,
};

/* The check of the explicit steps (lib/engine/explicit.c) at each step:
 * the most overloaded element at the state of the last eval, by the same
 * envelope and threshold as the cascade here. */
int large_beyond(large_ctx *L, double *fmax, int64_t *fbond, int *kind, size_t *id)
{
    return beyond(L, fmax, fbond, kind, id);
}
