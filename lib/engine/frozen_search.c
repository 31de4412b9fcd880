/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The rates of the next failure on the frozen geometry (frozen.h), step 4
 * of section 4.3.3: the load factor of every element to its envelope (the
 * bond's of Fig. 6, bond_load_factor_n; a grain's fracture, Eq. 3) under
 * the unit load, or along u_c + lambda u_v under a held part with the
 * crossings of the side-dependent bonds; the batch of elements that fail
 * in one step; the critical state of an element; and the stability of the
 * damaged skeleton (docs/MODEL-stability.md). */
#include "frozen.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "util.h"

/* --bending: the load factor at which the parallel-bond tensile stress
 * f_n / W + 6 |M| / W^2 (M = Kr dtheta, unit load) of bond k reaches its
 * tensile strength (bond_bending_load_factor). */
static double bending_load_factor(const mech_system *m, size_t k, const double *u, double fn)
{
    double W = m->width[k], M = m->kr[k] * mech_spring_rot(m, k, u);
    return bond_bending_load_factor(&m->mat, fn / W + 6 * fabs(M) / (W * W),
                                    m->state[k] == BOND_SHEAR ? m->shear_failures[k] : 0);
}

/* Eq. 3's largest compressive normal force on the grains of spring k: fn
 * (< 0: compression) of the bond k, or of the flat joint whose first
 * element is k. */
static void eq3_note(const mech_system *m, size_t k, double fn, double *fmax, int64_t *fbond)
{
    if (fn < 0) { /* compressive normal force on both grains (Eq. 3) */
        int64_t ends[2] = {m->ba[k], m->bb[k]};
        for (int e = 0; e < 2; e++)
            if (ends[e] >= 0 && -fn > fmax[ends[e]])
                fmax[ends[e]] = -fn, fbond[ends[e]] = (int64_t)k;
    }
}

/* The flat-joint model: Eq. 3 takes a joint's net normal force, the sum
 * over its elements (consecutive springs) that bear compression; flushed
 * at the joint's last element. */
static void eq3_joint(const mech_system *m, size_t k, double fn, double *jsum, size_t *jfirst,
                      double *fmax, int64_t *fbond)
{
    if (k == 0 || m->joint[k] != m->joint[k - 1])
        *jsum = 0, *jfirst = k;
    *jsum += fn;
    if (k + 1 == m->nbond || m->joint[k + 1] != m->joint[k])
        eq3_note(m, *jfirst, *jsum, fmax, fbond);
}

/* Step 4: load factor of every intact element (x->lam_b, x->lam_g); the
 * smallest in *lambda_min.  0 when no element can fail. */
int frozen_search(loop_ctx *x, double *lambda_min, double *fmax, int64_t *fbond)
{
    mech_system *m = x->m;
    const bond_material *mat = &m->mat;
    double best = INFINITY, jsum = 0;
    size_t jfirst = 0;
    for (size_t g = 0; g < m->ngrain; g++)
        fmax[g] = 0, fbond[g] = -1;
    for (size_t k = 0; k < m->nbond; k++) {
        x->lam_b[k] = INFINITY;
        int on = m->active[k] && bond_bears_compression(mat, m->state[k]);
        double dn = 0, ds = 0, fn = 0, fs = 0;
        if (on) {
            mech_spring_disp(m, k, x->u, &dn, &ds);
            fn = m->kn[k] * dn, fs = m->ks[k] * ds;
        }
        if (m->joint)
            eq3_joint(m, k, fn, &jsum, &jfirst, fmax, fbond);
        else if (on)
            eq3_note(m, k, fn, fmax, fbond);
        if (!on)
            continue;
        if (!bond_checked(mat, m->state[k])) /* the paper: a shear-failed bond is not */
            continue;                          /* checked again (--shear-softening: it is) */
        double W = m->width[k];
        x->lam_b[k] = bond_load_factor_n(mat, fn / W, fabs(fs) / W, m->wall[k],
                                         m->state[k] == BOND_SHEAR ? m->shear_failures[k] : 0);
        if (m->kr[k] != 0) /* --bending: the parallel bond's tensile stress */
            x->lam_b[k] = fmin(x->lam_b[k], bending_load_factor(m, k, x->u, fn));
        if (x->lam_b[k] < best)
            best = x->lam_b[k];
    }
    for (size_t g = 0; g < m->ngrain; g++) {
        x->lam_g[g] = INFINITY;
        if (m->gdof[g] < 0 || !grain_checked(mat, m->fractured[g]))
            continue;
        x->lam_g[g] = grain_load_factor(mat, m->gr[g], fmax[g]);
        if (m->fractured[g]) /* the frictional model: a crushed grain crushes again */
            x->lam_g[g] *= grain_strength_factor(mat, m->fractured[g]);
        if (x->lam_g[g] < best)
            best = x->lam_g[g];
    }
    if (!isfinite(best))
        return 0;
    *lambda_min = best;
    return 1;
}

/* The critical state of element (kind, id) at its own load factor. */
void frozen_element_rec(loop_ctx *x, int kind, size_t id, const int64_t *fbond, event_rec *r)
{
    mech_system *m = x->m;
    memset(r, 0, sizeof *r);
    r->kind = kind;
    r->element = (long)id;
    if (kind == 0) {
        double dn, ds;
        mech_spring_disp(m, id, x->u, &dn, &ds);
        double W = m->width[id];
        r->lambda = x->lam_b[id];
        r->mode = bond_failure_mode(&m->mat, m->kn[id] * dn / W, fabs(m->ks[id] * ds) / W,
                                    m->wall[id]);
        if (m->kr[id] != 0 && /* --bending: the bending criterion came first */
            bending_load_factor(m, id, x->u, m->kn[id] * dn) <=
                bond_load_factor_n(&m->mat, m->kn[id] * dn / W, fabs(m->ks[id] * ds) / W,
                                   m->wall[id],
                                   m->state[id] == BOND_SHEAR ? m->shear_failures[id] : 0))
            r->mode = MODE_TENSILE, x->st->bending_failures++;
        r->x = m->cx[id];
        r->y = m->cy[id];
        r->angle = event_angle(-m->ny[id], m->nx[id]); /* the crack plane: along t */
    } else {
        int64_t k = fbond[id];
        r->lambda = x->lam_g[id];
        r->mode = MODE_GRAIN;
        r->x = m->gx[id];
        r->y = m->gy[id];
        /* splitting parallel to the largest compressive force */
        r->angle = event_angle(m->nx[k], m->ny[k]);
    }
}

static int candidate_cmp(const void *pa, const void *pb)
{
    const candidate *a = pa, *b = pb;
    if (a->lambda != b->lambda)
        return a->lambda < b->lambda ? -1 : 1;
    if (a->kind != b->kind)
        return a->kind - b->kind;
    return (a->id > b->id) - (a->id < b->id);
}

/* The elements that fail in this step: the one with the smallest load
 * factor (ties within EVENT_TIE_REL: the lowest kind, then id), and with
 * --batch-tol every element within (1 + tol) of it, in order of load
 * factor.  Returns the count; *list is reallocated as needed. */
size_t frozen_batch(loop_ctx *x, double best, candidate **list, size_t *cap)
{
    mech_system *m = x->m;
    double tol = x->o->batch_tol;
    double cut = best * (1 + (tol > EVENT_TIE_REL ? tol : EVENT_TIE_REL));
    size_t n = 0;
    for (int kind = 0; kind < 2; kind++) {
        size_t cnt = kind ? m->ngrain : m->nbond;
        const double *lam = kind ? x->lam_g : x->lam_b;
        for (size_t k = 0; k < cnt; k++) {
            if (!(lam[k] <= cut))
                continue;
            if (n == *cap)
                *list = xrealloc(*list, (*cap = 2 * *cap + 16) * sizeof **list);
            (*list)[n++] = (candidate){lam[k], kind, k};
        }
    }
    if (!(tol > 0)) { /* one element: a tie goes to the lowest kind, then id */
        size_t w = 0;
        for (size_t i = 1; i < n; i++)
            if ((*list)[i].kind < (*list)[w].kind ||
                ((*list)[i].kind == (*list)[w].kind && (*list)[i].id < (*list)[w].id))
                w = i;
        (*list)[0] = (*list)[w];
        return n ? 1 : 0;
    }
    qsort(*list, n, sizeof **list, candidate_cmp);
    return n;
}

/* The next event of the trace from a->lo: every element's factor
 * (x->lam_b, x->lam_g, >= lo), each side-dependent bond's crossing
 * (a->lam_s), and at a restart the cascade: the element with the smallest
 * proportional factor <= 1 under the held part alone (*ckind, *cid; -1
 * when none).  *lam_f: the smallest factor, *lam_x and *kx: the first
 * crossing.  One pass over the bonds; a bond whose factor is surely above
 * the smallest so far (mech_envelope_clear) gets INFINITY in x->lam_b
 * instead (batch_collect reads only those near the smallest), and a grain
 * factor through a bond end only where the force already crushes the grain
 * at lo or grows (c1 > 0) to the limit below 2 x the smallest so far: the
 * same numbers as grain_load_factor_affine and bond_load_factor_affine for
 * every element that can be the event. */
void frozen_affine_search(loop_ctx *x, frozen_ctx *a, int64_t *fbond, double *fmaxc,
                          int64_t *fbondc, double *lam_f, double *lam_x, size_t *kx, int *ckind,
                          size_t *cid)
{
    mech_system *m = x->m;
    const bond_material *mat = &m->mat;
    double lo = a->lo, best = INFINITY, bestx = INFINITY, bests = INFINITY;
    double tie = x->o->batch_tol > EVENT_TIE_REL ? x->o->batch_tol : EVENT_TIE_REL;
    int cascade = lo == 0;
    /* the state rules of bond.c, once per search (states 0..7) */
    unsigned char side_dep[8], bears[8], checked[8];
    for (int s = 0; s < 8; s++)
        side_dep[s] = (unsigned char)bond_side_dependent(mat, s),
        bears[s] = (unsigned char)bond_bears_compression(mat, s),
        checked[s] = (unsigned char)bond_checked(mat, s);
    *ckind = -1;
    *cid = 0;
    *kx = 0;
    for (size_t g = 0; g < m->ngrain; g++)
        x->lam_g[g] = INFINITY, fbond[g] = -1, fmaxc[g] = 0, fbondc[g] = -1;
    for (size_t k = 0; k < m->nbond; k++) {
        x->lam_b[k] = INFINITY;
        a->lam_s[k] = INFINITY;
        if (!m->active[k])
            continue;
        int s = m->state[k];
        int in8 = s >= 0 && s < 8;
        double dnv, dsv, dnc, dsc;
        mech_spring_disp_pair(m, k, x->u, a->uc, &dnv, &dsv, &dnc, &dsc);
        if (!a->no_crossings && (in8 ? side_dep[s] : bond_side_dependent(mat, s))) {
            /* dn = dnc + lambda dnv leaving the bond's side */
            int out = m->tension_side[k] ? dnv < 0 : dnv > 0;
            if (out) {
                a->lam_s[k] = fmax(lo, -dnc / dnv);
                if (a->lam_s[k] < bestx)
                    bestx = a->lam_s[k], *kx = k;
            }
        }
        if (!(in8 ? bears[s] : bond_bears_compression(mat, s)))
            continue;
        double fnv = m->kn[k] * dnv, fsv = m->ks[k] * dsv;
        double fnc = m->kn[k] * dnc, fsc = m->ks[k] * dsc;
        int64_t ends[2] = {m->ba[k], m->bb[k]};
        for (int e = 0; e < 2; e++) { /* Eq. 3, the compressive force -fn on both grains */
            int64_t g = ends[e];
            if (g < 0)
                continue;
            if (cascade && -fnc > fmaxc[g])
                fmaxc[g] = -fnc, fbondc[g] = (int64_t)k;
            /* grain_load_factor_affine is INFINITY for a force not growing
             * (c1 <= 0) below the limit at lo, and (limit - c0) / c1 when it
             * grows: skipped when surely above 2 x the smallest so far */
            double c0 = -fnc, c1 = -fnv, lim = mat->Cg * 3.14159265358979323846 * m->gr[g];
            if (c1 > 0 ? lim - c0 > 2 * best * (1 + tie) * c1 * (1 + 1e-9)
                       : !(c0 + lo * c1 >= lim))
                continue;
            double lg = grain_load_factor_affine(mat, m->gr[g], -fnc, -fnv, lo);
            if (lg < x->lam_g[g])
                x->lam_g[g] = lg, fbond[g] = (int64_t)k;
        }
        if (!(in8 ? checked[s] : bond_checked(mat, s)))
            continue;
        double W = m->width[k];
        double s0 = fnc / W, t0 = fsc / W, s1 = fnv / W, t1 = fsv / W;
        if (mech_envelope_clear(mat, s0, t0, s1, t1, m->wall[k], lo, 2 * best * (1 + tie)))
            continue;
        x->lam_b[k] = bond_load_factor_affine(mat, s0, t0, s1, t1, m->wall[k], lo);
        if (x->lam_b[k] < best)
            best = x->lam_b[k];
        if (cascade && x->lam_b[k] == 0) { /* beyond the envelope under the held part */
            double sfac = bond_load_factor(mat, s0, fabs(fsc) / W, m->wall[k]);
            if (sfac <= 1 && sfac < bests)
                bests = sfac, *ckind = 0, *cid = k;
        }
    }
    for (size_t g = 0; g < m->ngrain; g++) {
        if (m->gdof[g] < 0 || m->fractured[g]) {
            x->lam_g[g] = INFINITY;
            continue;
        }
        if (x->lam_g[g] < best)
            best = x->lam_g[g];
        if (cascade && x->lam_g[g] == 0) {
            double sfac = grain_load_factor(mat, m->gr[g], fmaxc[g]);
            if (sfac <= 1 && sfac < bests)
                bests = sfac, *ckind = 1, *cid = g;
        }
    }
    *lam_f = best;
    *lam_x = bestx;
}

/* The critical state of an element (kind 0 bond, 1 grain, 2 a bond's
 * crossing) at lambda: mode at that state, place, angle. */
void frozen_affine_element_rec(loop_ctx *x, frozen_ctx *a, int kind, size_t id,
                               const int64_t *fbond, double lambda, event_rec *r)
{
    mech_system *m = x->m;
    memset(r, 0, sizeof *r);
    r->kind = kind == 1;
    r->element = (long)id;
    r->lambda = lambda;
    r->total = 1;
    if (kind != 1) {
        double dnv, dsv, dnc, dsc, W = m->width[id];
        mech_spring_disp(m, id, x->u, &dnv, &dsv);
        mech_spring_disp(m, id, a->uc, &dnc, &dsc);
        r->mode = kind == 2 ? MODE_CONTACT
                            : bond_failure_mode(&m->mat, m->kn[id] * (dnc + lambda * dnv) / W,
                                                fabs(m->ks[id] * (dsc + lambda * dsv)) / W,
                                                m->wall[id]);
        r->x = m->cx[id];
        r->y = m->cy[id];
        r->angle = event_angle(-m->ny[id], m->nx[id]);
    } else {
        int64_t k = fbond[id];
        r->mode = MODE_GRAIN;
        r->x = m->gx[id];
        r->y = m->gy[id];
        r->angle = k >= 0 ? event_angle(m->nx[k], m->ny[k]) : 0;
    }
    for (size_t j = 0; j < m->ndof; j++)
        a->ut[j] = a->uc[j] + lambda * x->u[j];
    loop_kinematics(m, a->ut, 1.0, r);
    x->ctl->stresses(x, lambda, r);
}

/* Stability of the damage state (stability.h; docs/MODEL-stability.md,
 * "Stability of the damaged skeleton"), every o->stability_every events
 * (s NULL: off): the multiplier mu of K + mu K_sigma(u1) below the next
 * failure's load factor lambda_min is the capacity of this damage state,
 * recorded as an event of its own (MODE_STABILITY at load factor mu, the
 * element and position those of the buckling mode's largest-amplitude
 * grain); *cap = mu then caps the load factor of the failure that follows
 * (the damage that comes next: the element nearest failure, or with
 * --stability-next mode the element the mode fails first, then in *pick
 * with its failure mode in *pick_mode), else INFINITY.  Between the every-N
 * checks, a check is made when the last mode's Rayleigh quotient falls
 * below lambda_min.  *stop is the control's stop rule's verdict on the stability event.
 * 0 or a status with the message. */
int frozen_stability_step(loop_ctx *x, stability_system *s, double lambda_min,
                          double *cap, int *stop, candidate *pick, int *pick_mode)
{
    *pick_mode = 0;
    const event_options *o = x->o;
    event_stats *st = x->st;
    mech_system *m = x->m;
    *cap = INFINITY;
    if (!s)
        return 0;
    /* between the checks, the last mode's Rayleigh quotient (no factorization)
     * still bounds the multiplier: below the next failure, check now */
    if ((long)x->rr->nev % o->stability_every != 0) {
        if (!s->have_mode || !(stability_mode_bound(s, m, x->u) < lambda_min * (1 - EVENT_TIE_REL)))
            return 0;
        st->stability_mode_triggers++;
    }
    int status;
    if (!s->A) {
        if ((status = stability_init(s, m, o->stability_terms, x->msg, x->msglen)))
            return status;
        s->test = o->stability_test;
    }
    double mu;
    long f0 = s->factorizations;
    status = stability_multiplier(s, m, x->u, lambda_min, o->stability_multiplier, &mu, x->msg,
                                  x->msglen);
    st->stability_checks++;
    st->stability_factorizations += s->factorizations - f0;
    st->t_stability = s->seconds;
    if (status)
        return status;
    st->stability_last_mu = mu;
    if (mu < st->stability_min_mu)
        st->stability_min_mu = mu;
    if (!(mu < lambda_min * (1 - EVENT_TIE_REL)))
        return 0;
    event_rec r;
    memset(&r, 0, sizeof r);
    r.kind = 2;
    r.mode = MODE_STABILITY;
    r.lambda = mu;
    r.element = (long)s->mode_grain;
    if (s->mode_grain >= 0) {
        int64_t g = s->mode_grain, d = m->gdof[g];
        r.x = m->gx[g];
        r.y = m->gy[g];
        r.angle = event_angle(s->mode[d], s->mode[d + 1]); /* the grain's buckling motion */
    }
    loop_kinematics(m, x->u, mu, &r);
    x->ctl->stresses(x, mu, &r);
    long e = loop_record_event(x, x->rr, &r);
    st->stability_events++;
    loop_progress(x, x->rr, e, &r);
    *stop = x->ctl->stop_rule(x, e, &r);
    *cap = mu;
    int kind;
    size_t id;
    if (o->stability_next == EVENT_STABILITY_NEXT_MODE &&
        stability_mode_failure(s, m, x->u, mu, x->gstart, x->ginc, x->lam_g, &kind, &id,
                               pick_mode)) /* else the element nearest failure */
        *pick = (candidate){mu, kind, id};
    return 0;
}

