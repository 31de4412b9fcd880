/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The solves of the frozen geometry (frozen.h): the unit load u1 = K^-1 F,
 * or the pair u_v = K^-1 F, u_c = K^-1 F_c under a held part, on the
 * factor kept up to date by low-rank updates; the refactorization policy
 * (--refactor-every, --rcond-drop, --rcond-min, drift of the residual),
 * residual acceptance (--residual-tol or the rounding floor) and iterative
 * refinement; and the tension / compression side of every side-dependent
 * bond made consistent with the sign of its dn (section 4.3.3: a
 * shear-failed bond keeps Kn in compression only). */
#include "frozen.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "util.h"

int frozen_refactor(loop_ctx *x)
{
    x->updates_at_refactor = x->m->updates;
    return mech_refactor(x->m, x->msg, x->msglen);
}

/* Is the factor fresh (no update since the last numeric factorization)? */
static int fresh_factor(const loop_ctx *x)
{
    return !mech_factor_stale(x->m) && x->m->updates == x->updates_at_refactor;
}

static int singular(loop_ctx *x)
{
    return loop_say(x, EXIT_SINGULAR,
               "the stiffness matrix is numerically singular after %ld events: rcond %.3g "
               "below --rcond-min %.3g (a grain or cluster held only by failed bonds of "
               "residual stiffness %g; raise --residual or the l_min of cement)",
               x->st->events, x->m->rcond_fresh, x->o->rcond_min, x->m->mat.residual);
}

/* Solve, refactoring when the update count, the condition estimate or the
 * residual says so; after a fresh factorization, iterative refinement.
 * A residual that stays above the tolerance, or a fresh factor whose
 * rcond is below --rcond-min, is a numerically singular system. */
/* Before a solve: refactor after --refactor-every updates, or when the
 * updated factor's condition estimate drops (--rcond-drop, --rcond-min);
 * a stale factor is refactored by the solve, which resets the count. */
static int factor_due(loop_ctx *x)
{
    mech_system *m = x->m;
    const event_options *o = x->o;
    int st;
    if (!mech_factor_stale(m) && m->updates - x->updates_at_refactor >= o->refactor_every &&
        (st = frozen_refactor(x)))
        return st;
    if (!mech_factor_stale(m) && !fresh_factor(x)) { /* updated factor: watch its condition */
        double rc = mech_current_rcond(m);
        if (!(rc >= o->rcond_drop * m->rcond_fresh) || !(rc >= o->rcond_min)) {
            x->st->rcond_refactors++;
            if ((st = frozen_refactor(x)))
                return st;
        }
    }
    if (mech_factor_stale(m))
        x->updates_at_refactor = m->updates;
    return 0;
}

int frozen_solve(loop_ctx *x, double *resid)
{
    mech_system *m = x->m;
    const event_options *o = x->o;
    int st;
    if ((st = factor_due(x)))
        return st;
    if ((st = mech_solve(m, x->u, resid, x->msg, x->msglen)))
        return st;
    if (!fresh_factor(x) && *resid > x->st->max_update_residual)
        x->st->max_update_residual = *resid;
    if (fresh_factor(x) && !(m->rcond_fresh >= o->rcond_min))
        return singular(x);
    x->resid_limit = o->residual_tol;
    for (int pass = 0; pass < 2 && !(*resid <= o->residual_tol); pass++) {
        /* as good as double precision allows: accept (a soft, nearly free
         * part of the specimen makes |K| |u| large; --max-compliance
         * decides whether that is a collapse) */
        double floor = EVENT_FLOOR_FACTOR * mech_residual_floor(m, x->u);
        if (*resid <= floor) {
            x->st->floor_accepts++;
            x->resid_limit = floor;
            break;
        }
        if (pass)
            break;
        if (!fresh_factor(x)) { /* drift of the updated factor */
            x->st->residual_refactors++;
            if ((st = frozen_refactor(x)) || (st = mech_solve(m, x->u, resid, x->msg, x->msglen)))
                return st;
            if (!(m->rcond_fresh >= o->rcond_min))
                return singular(x);
        }
        if (*resid > o->residual_tol &&
            (st = mech_refine(m, x->u, resid, o->residual_tol, o->refine_steps, x->msg,
                              x->msglen)))
            return st;
    }
    if (!(*resid <= x->resid_limit))
        return loop_say(x, EXIT_SINGULAR,
                   "the stiffness matrix is numerically singular after %ld events: the "
                   "residual |K u - F| / |F| = %.3g stays above --residual-tol %.3g after "
                   "refactorization and %d refinement steps (rcond %.3g)",
                   x->st->events, *resid, o->residual_tol, o->refine_steps, m->rcond_fresh);
    if (*resid > x->st->max_residual)
        x->st->max_residual = *resid;
    return 0;
}

/* Put side-dependent bond k on side `want` (1 opening, 0 closing) with the
 * stiffness bond_stiffness_n gives it there (a rank-1 change, updated in
 * the factor unless --exact).  0 or a status with the message. */
int frozen_set_side(loop_ctx *x, size_t k, int want)
{
    mech_system *m = x->m;
    m->tension_side[k] = want;
    double kn, ks;
    bond_stiffness_n(&m->mat, m->state[k], want, m->shear_failures[k], m->kn0[k], m->ks0[k], &kn,
                     &ks);
    return mech_set_spring(m, k, kn, ks, !x->o->exact, x->msg, x->msglen);
}

/* The loop of consistent_status and consistent_status_affine: each side
 * from the sign of dn under uc (x->u when uc is NULL), a tie under uc by the
 * sign under x->u; flip, re-solve with resolve(x, arg, resid), until no bond
 * changes side or the --status-cap (cycling: the current sides kept). */
static int settle_sides(loop_ctx *x, const double *uc,
                        int (*resolve)(loop_ctx *, void *, double *), void *arg, double *resid)
{
    mech_system *m = x->m;
    for (int iter = 0;; iter++) {
        size_t nflip = 0;
        for (size_t k = 0; k < m->nbond; k++) {
            if (!m->active[k] || !bond_side_dependent(&m->mat, m->state[k]))
                continue;
            double dn, ds;
            mech_spring_disp(m, k, uc ? uc : x->u, &dn, &ds);
            int want = m->tension_side[k];
            if (dn > 0)
                want = 1;
            else if (dn < 0)
                want = 0;
            else if (uc) {
                double dv, dsv;
                mech_spring_disp(m, k, x->u, &dv, &dsv);
                if (dv > 0)
                    want = 1;
                else if (dv < 0)
                    want = 0;
            }
            if (want == m->tension_side[k])
                continue;
            if (iter >= x->o->status_cap) { /* cycling: keep the current sides */
                x->st->status_unresolved++;
                return 0;
            }
            int st = frozen_set_side(x, k, want);
            if (st)
                return st;
            nflip++;
        }
        if (!nflip)
            return 0;
        x->st->status_iterations++;
        int st = resolve(x, arg, resid);
        if (st)
            return st;
    }
}

static int resolve_plain(loop_ctx *x, void *arg, double *resid)
{
    (void)arg;
    return frozen_solve(x, resid);
}

/* Shear-failed bonds: Kn full in compression, residual in tension (and,
 * with --contact, broken bonds: contact in compression, residual in
 * tension; bond_side_dependent).  Flip every bond whose normal displacement
 * disagrees with its current side (rank-1 change each), re-solve, until no
 * bond changes side. */
int frozen_consistent_status(loop_ctx *x, double *resid)
{
    return settle_sides(x, NULL, resolve_plain, NULL, resid);
}

/* Side-dependent bonds whose side disagrees with the sign of their normal
 * displacement (0 after consistent_status unless its cap was hit). */
size_t frozen_side_mismatches(const loop_ctx *x)
{
    const mech_system *m = x->m;
    size_t n = 0;
    for (size_t k = 0; k < m->nbond; k++) {
        if (!m->active[k] || !bond_side_dependent(&m->mat, m->state[k]))
            continue;
        double dn, ds;
        mech_spring_disp(m, k, x->u, &dn, &ds);
        n += (dn > 0 && !m->tension_side[k]) || (dn < 0 && m->tension_side[k]);
    }
    return n;
}

/* A contact-event cap per trace: a bond may cross back after others flip,
 * but not without end. */
#define EVENT_CROSSINGS_PER_BOND 4

/* frozen_solve() for the pair F, F_c: the same refactorization policy, residual
 * acceptance (tolerance or rounding floor, each right-hand side against
 * its own norm), refactorization on drift and iterative refinement. */
int frozen_solve_pair(loop_ctx *x, frozen_ctx *a, double *resid)
{
    mech_system *m = x->m;
    const event_options *o = x->o;
    int st;
    double residc = 0;
    if ((st = factor_due(x)))
        return st;
    if ((st = mech_solve_pair(m, x->u, a->uc, resid, &residc, x->msg, x->msglen)))
        return st;
    if (!fresh_factor(x) && fmax(*resid, residc) > x->st->max_update_residual)
        x->st->max_update_residual = fmax(*resid, residc);
    if (fresh_factor(x) && !(m->rcond_fresh >= o->rcond_min))
        return singular(x);
    double lim = o->residual_tol, limc = o->residual_tol;
    for (int pass = 0; pass < 2 && !(*resid <= lim && residc <= limc); pass++) {
        double fl = EVENT_FLOOR_FACTOR * mech_residual_floor(m, x->u);
        double flc = EVENT_FLOOR_FACTOR * mech_residual_floor_rhs(m, m->Fc, m->Fcnorm, a->uc);
        if (*resid <= fmax(lim, fl) && residc <= fmax(limc, flc)) {
            x->st->floor_accepts++;
            lim = fmax(lim, fl), limc = fmax(limc, flc);
            break;
        }
        if (pass)
            break;
        if (!fresh_factor(x)) {
            x->st->residual_refactors++;
            if ((st = frozen_refactor(x)) ||
                (st = mech_solve_pair(m, x->u, a->uc, resid, &residc, x->msg, x->msglen)))
                return st;
            if (!(m->rcond_fresh >= o->rcond_min))
                return singular(x);
        }
        if (*resid > lim && (st = mech_refine_rhs(m, 0, x->u, resid, lim, o->refine_steps,
                                                  x->msg, x->msglen)))
            return st;
        if (residc > limc && (st = mech_refine_rhs(m, 1, a->uc, &residc, limc, o->refine_steps,
                                                   x->msg, x->msglen)))
            return st;
    }
    x->resid_limit = fmax(lim, limc);
    if (!(*resid <= lim && residc <= limc))
        return loop_say(x, EXIT_SINGULAR,
                   "the stiffness matrix is numerically singular after %ld events: the "
                   "residuals |K u - F| / |F| = %.3g and |K u_c - F_c| / |F_c| = %.3g stay above "
                   "--residual-tol %.3g after refactorization and %d refinement steps (rcond %.3g)",
                   x->st->events, *resid, residc, o->residual_tol, o->refine_steps,
                   m->rcond_fresh);
    *resid = fmax(*resid, residc);
    if (*resid > x->st->max_residual)
        x->st->max_residual = *resid;
    return 0;
}

/* A contact event flips bond k: remember its side at the trace's start. */
void frozen_note_flip(frozen_ctx *a, const mech_system *m, size_t k)
{
    if (a->in_flipped[k])
        return;
    a->in_flipped[k] = 1;
    a->side0[k] = (unsigned char)m->tension_side[k];
    a->flipped[a->nflipped++] = k;
}

/* Before a restart's solve: the bonds this trace's contact events flipped
 * go back to their sides at the trace's start, in the factor updates of
 * the restart's one solve (the release of the ramped part; without it
 * consistent_status_affine flips them back after that solve, and every
 * crossing costs a solve more).  consistent_status_affine then checks
 * every side against dn under the held part, these included (a bond that
 * stays crossed, say after the failure, flips again there). */
int frozen_flip_back(loop_ctx *x, frozen_ctx *a)
{
    mech_system *m = x->m;
    int st = 0;
    for (size_t i = 0; i < a->nflipped; i++) {
        size_t k = a->flipped[i];
        a->in_flipped[k] = 0;
        if (!st && m->active[k] && bond_side_dependent(&m->mat, m->state[k]) &&
            m->tension_side[k] != a->side0[k])
            st = frozen_set_side(x, k, a->side0[k]);
    }
    a->nflipped = 0;
    return st;
}

static int resolve_pair(loop_ctx *x, void *a, double *resid)
{
    return frozen_solve_pair(x, a, resid);
}

/* The side of a side-dependent bond at a restart (lambda = 0): the sign of
 * its dn under the held part, a tie (dn_c = 0, e.g. nothing held yet) by
 * the sign under the ramped part, as the proportional consistent_status.
 * Flips are the release of the ramped part, not events.  (The frictional
 * slip statuses of the frictional model, when they exist, are made
 * consistent here and have their crossings found in affine_search.) */
int frozen_consistent_status_affine(loop_ctx *x, frozen_ctx *a, double *resid)
{
    return settle_sides(x, a->uc, resolve_pair, a, resid);
}

/* --check: side-dependent bonds whose side disagrees with dn at lambda 0
 * (the tie dn_c = 0 by the ramped part), after consistent_status_affine. */
size_t frozen_side_mismatches_affine(const loop_ctx *x, const frozen_ctx *a)
{
    const mech_system *m = x->m;
    size_t n = 0;
    for (size_t k = 0; k < m->nbond; k++) {
        if (!m->active[k] || !bond_side_dependent(&m->mat, m->state[k]))
            continue;
        double dn, ds, dv, dsv;
        mech_spring_disp(m, k, a->uc, &dn, &ds);
        mech_spring_disp(m, k, x->u, &dv, &dsv);
        if (dn == 0)
            dn = dv;
        n += (dn > 0 && !m->tension_side[k]) || (dn < 0 && m->tension_side[k]);
    }
    return n;
}

