/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Equilibrium on the deformed geometry at a fixed control (updated.h):
 * R = F_ext - f_int(U) = 0 by Newton on K + K_sigma, on the consistent
 * tangent while Coulomb contacts slide, with limited and backtracked steps,
 * the platen's sideways shift, and dynamic relaxation when Newton stalls
 * (docs/MODEL-large.md, "Equilibrium on the deformed geometry"). */
#include "updated.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dynamics.h"
#include "util.h"

/* ---- equilibrium at a fixed control ---- */


/* ---- instabilities crossed by motion (lib/solver/dynamics.h) ---- */

/* The masses of the dynamics: each dof's Gershgorin row sum of the
 * springs' stiffness, so that a unit time step is stable (the scheme of
 * PFC's density scaling); a spring's stiffness is bounded by the largest
 * it can take in the motion (a bond's intact Kn0, Ks0; a contact's, open
 * or not, the contact stiffness), so that a contact that closes within the
 * motion is stable too.  Stream pins add theirs; every grain's mass is
 * at least four contacts' (a grain no spring holds yet). */
static void motion_masses(large_ctx *L, double *mass)
{
    mech_system *m = L->m;
    memset(mass, 0, L->nd * sizeof *mass);
    for (size_t k = 0; k < L->nb; k++) {
        if (!m->active[k])
            continue;
        double kn = fmax(L->kn_t[k], fmax(m->kn[k], m->kn0[k]));
        double ks = fmax(fmax(L->ks_e[k], L->ks_t[k]), fmax(m->ks[k], m->ks0[k]));
        if (k >= L->nb0)
            kn = fmax(kn, L->kn_contact), ks = fmax(ks, L->ks_contact);
        large_mass_add(m, k, kn, ks, mass);
    }
    for (size_t p = 0; p < L->npin0; p++)
        mass[m->pin_dof[p]] += m->pin_k[p];
    /* a floor: a grain no spring holds yet (a free grain under the
     * membrane's pressure) moves as if it had four contacts' stiffness */
    for (size_t g = 0; g < L->ng; g++) {
        int64_t d = m->gdof[g];
        double r = m->gr[g], floor = 8 * 1.4142135623730951 * L->kn_contact;
        mass[d] = fmax(mass[d], floor), mass[d + 1] = fmax(mass[d + 1], floor);
        mass[d + 2] = fmax(mass[d + 2], floor * r * r);
    }
    if (L->o->control == EVENT_CONTROL_DISPLACEMENT)
        mass[m->dof_top] = 0; /* the driven platen is held */
}

/* PFC's mean unbalanced-force ratio of the last eval: the mean over the
 * grains of |unbalanced force| (the residual's force and its moment over
 * the radius, sqrt(Rx^2 + Ry^2 + (Rt / r)^2)) over the mean over the
 * springs that carry a force of |contact force| = sqrt(fn^2 + fs^2). */
double large_unbalanced_ratio(const large_ctx *L)
{
    const mech_system *m = L->m;
    double su = 0, sc = 0;
    size_t nu = 0, nc = 0;
    for (size_t g = 0; g < L->ng; g++) {
        int64_t d = m->gdof[g];
        if (d < 0)
            continue;
        double mt = L->R[d + 2] / m->gr[g];
        su += sqrt(L->R[d] * L->R[d] + L->R[d + 1] * L->R[d + 1] + mt * mt), nu++;
    }
    for (size_t k = 0; k < L->nb; k++)
        if (m->active[k] && (L->fn[k] != 0 || L->fs[k] != 0))
            sc += hypot(L->fn[k], L->fs[k]), nc++;
    if (!nu)
        return 0;
    if (!(sc > 0)) /* nothing carries a force: the ratio to the external load */
        return su > 0 ? su / fmax(large_norm2(L->Fext, L->nd), 1e-300) : 0;
    return (su / (double)nu) / (sc / (double)nc);
}

#define MOTION_INTERRUPTED (-1) /* the force's code for SIGINT, SIGTERM */

/* The state of a motion: the restoration's context, the masses, the
 * positions at the last look for contacts, the work of the loads. */
typedef struct {
    large_ctx *L;
    restore_info *ri;
    double *mass, *uscan, *uprev;
    int status;          /* a failure of the contact search (its exit code) */
} motion;

/* The residual of the state U = L->U (the dynamics moves it in place);
 * under displacement control the top platen stays and lambda is its
 * reaction.  Contacts are looked for once a grain moved half the
 * candidates' margin since the last look (two grains then cannot cross
 * the margin between looks), and the masses follow the new springs. */
static int motion_force(void *vc, const double *x, double *f)
{
    motion *c = vc;
    large_ctx *L = c->L;
    mech_system *m = L->m;
    if (dem_interrupted)
        return MOTION_INTERRUPTED;
    large_eval(L, x, L->lambda);
    double far = 0, w = 0;
    for (size_t g = 0; g < L->ng; g++) {
        int64_t d = m->gdof[g];
        if (d >= 0)
            far = fmax(far, hypot(x[d] - c->uscan[d], x[d + 1] - c->uscan[d + 1]));
    }
    if (far > 0.5 * L->o->solver.contact_margin * L->rmin) {
        size_t nb = L->nb;
        if ((c->status = large_look_for_contacts(L)))
            return c->status;
        memcpy(c->uscan, x, L->nd * sizeof *x);
        if (L->nb != nb) {
            motion_masses(L, c->mass);
            large_eval(L, x, L->lambda);
        }
    }
    if (L->o->control == EVENT_CONTROL_DISPLACEMENT) { /* the reaction: R[top] = 0 */
        double dl = -L->R[m->dof_top] / m->F[m->dof_top];
        L->lambda += dl;
        for (size_t j = 0; j < L->nd; j++)
            L->R[j] += dl * m->F[j];
    }
    for (size_t j = 0; j < L->nd; j++)
        w += L->Fext[j] * (x[j] - c->uprev[j]);
    c->ri->work += w;
    memcpy(c->uprev, x, L->nd * sizeof *x);
    memcpy(f, L->R, L->nd * sizeof *f);
    L->st->relaxation_steps++;
    return 0;
}

static double motion_measure(void *vc, const double *x, const double *f)
{
    (void)x, (void)f;
    return large_unbalanced_ratio(((motion *)vc)->L);
}

/* One motion from L->U by the scheme; the reason (dynamics.h), *st a
 * failure's exit code. */
static int motion_run(large_ctx *L, restore_info *ri, int scheme, long *steps, int *st)
{
    size_t nd1 = L->nd ? L->nd : 1;
    motion c = {.L = L, .ri = ri};
    c.mass = xcalloc(nd1, sizeof *c.mass);
    c.uscan = xcalloc(nd1, sizeof *c.uscan), c.uprev = xcalloc(nd1, sizeof *c.uprev);
    memcpy(c.uscan, L->U, L->nd * sizeof *L->U);
    memcpy(c.uprev, L->U, L->nd * sizeof *L->U);
    large_eval(L, L->U, L->lambda);
    motion_masses(L, c.mass);
    dyn_params q;
    dyn_defaults(&q, scheme);
    q.tol = L->o->solver.unbalanced;
    q.damping = L->o->solver.relax_damping;
    q.stall = L->o->solver.relax_stall;
    /* the masses bound the stiffness: the unit step is at the stability
     * limit of the explicit step, so FIRE's step does not grow past it
     * (FIRE 2.0's dt_max = 10 dt_MD: its dt_MD is well below the limit);
     * measured on a 300-grain specimen's first instability: 3.4 -> 1e-5
     * within 20 000 steps at dt_max 1, 1e-4 after 300 000 at dt_max 2 */
    q.dt_max = 1;
    dyn_problem p = {.n = L->nd, .x = L->U, .mass = c.mass, .force = motion_force,
                     .measure = motion_measure, .ctx = &c};
    dyn_result r;
    int why = dyn_run(&p, &q, &r);
    *steps = r.steps;
    *st = why == DYN_CALLBACK ? r.code : 0;
    free(c.mass), free(c.uscan), free(c.uprev);
    return why;
}

/* The dynamics across an instability (--solver-dynamics), from L->U to
 * rest at an equilibrium within --solver-unbalanced; with --solver-compare
 * the other scheme first runs the same motion from the same state (its
 * steps and seconds counted apart, its end discarded; the candidate
 * contacts it added are open springs, which change no force).  Returns
 * the reason; *st a failure's exit code; the residual |R| / |F| in *res. */
static int relax_motion(large_ctx *L, restore_info *ri, double *res, int *st)
{
    const solver_params *sp = &L->o->solver;
    long steps;
    if (sp->compare) {
        double *U0 = xcalloc(L->nd ? L->nd : 1, sizeof *U0), lam0 = L->lambda;
        memcpy(U0, L->U, L->nd * sizeof *U0);
        restore_info ri0 = *ri;
        long rs0 = L->st->relaxation_steps;
        double t0 = dem_seconds();
        int why = motion_run(L, &ri0, !sp->dynamics, &steps, st);
        L->st->t_compare += dem_seconds() - t0;
        L->st->compare_steps += steps;
        L->st->compare_stalled += why != DYN_CONVERGED;
        L->st->relaxation_steps = rs0;
        memcpy(L->U, U0, L->nd * sizeof *U0);
        L->lambda = lam0;
        free(U0);
        if (*st)
            return why;
    }
    double t0 = dem_seconds();
    int why = motion_run(L, ri, sp->dynamics, &steps, st);
    L->st->t_relax += dem_seconds() - t0;
    L->st->relax_stalled += why != DYN_CONVERGED && !*st;
    *res = large_eval(L, L->U, L->lambda);
    return why;
}

/* The end of a restoration at the state L->U (its residual res): the
 * stats, the contacts' reference, the exact tangent of the equilibrium. */
static int restored(large_ctx *L, restore_info *ri, int it, double res, int reason)
{
    L->st->restore_reasons[reason]++;
    L->st->restore_last = reason;
    if (res > L->st->max_equilibrium_residual)
        L->st->max_equilibrium_residual = res;
    double ub = large_unbalanced_ratio(L); /* of the last eval: the state L->U */
    if (ub > L->st->max_unbalanced_ratio)
        L->st->max_unbalanced_ratio = ub;
    ri->iterations = it;
    large_accept_contacts(L);
    return large_apply_tangent(L, 0);
}

/* The best state of a restoration (U, lambda, its residual). */
typedef struct {
    double res, lambda;
    int it;
} restore_best;

static double back_to_best(large_ctx *L, const restore_best *b)
{
    memcpy(L->U, L->Ubest, L->nd * sizeof *L->U);
    L->lambda = b->lambda;
    return large_eval(L, L->U, L->lambda);
}

/* The step length of L->du capped at --solver-step-fraction r_min of grain
 * translation. */
static double step_cap(large_ctx *L, restore_info *ri)
{
    const mech_system *m = L->m;
    double big = 0, cap = L->o->solver.step_fraction * L->rmin;
    for (size_t g = 0; g < L->ng; g++) {
        int64_t d = m->gdof[g];
        if (d >= 0) /* a translation, or a rotation's arc at the grain's surface */
            big = fmax(big, fmax(hypot(L->du[d], L->du[d + 1]), m->gr[g] * fabs(L->du[d + 2])));
    }
    if (big > cap)
        return ri->limited++, cap / big;
    return 1;
}

/* The Newton direction of the residual L->R into L->du (and *dlam, the
 * reaction's change under displacement control), its step length capped
 * (*alpha). */
static int newton_direction(large_ctx *L, restore_info *ri, double *dlam, double *alpha)
{
    mech_system *m = L->m;
    int st;
    if ((st = large_tangent_check(L)) || (st = large_sym_solve(L, L->R, L->du)))
        return st;
    L->st->equilibrium_iterations++;
    *dlam = 0;
    if (L->o->control == EVENT_CONTROL_DISPLACEMENT) { /* keep the platen: du - c u_v */
        if ((st = large_unit_solve(L)))
            return st;
        double c = L->du[m->dof_top] / L->uv[m->dof_top];
        for (size_t j = 0; j < L->nd; j++)
            L->du[j] -= c * L->uv[j];
        *dlam = -c;
    }
    *alpha = step_cap(L, ri);
    return 0;
}

/* The same on the consistent tangent (a fresh LU factor of the state of
 * the last eval, at L->U); -1 when it is singular. */
static int lu_direction(large_ctx *L, restore_info *ri, double *dlam, double *alpha)
{
    const mech_system *m = L->m;
    if (large_lu_factor(L) || large_lu_solve(L, L->R, L->du))
        return -1;
    L->st->equilibrium_iterations++;
    *dlam = 0;
    if (L->o->control == EVENT_CONTROL_DISPLACEMENT) {
        double *uf = L->lu.uf;
        if (large_lu_solve(L, m->F, uf) || !(fabs(uf[m->dof_top]) > 0))
            return -1;
        double c = L->du[m->dof_top] / uf[m->dof_top];
        for (size_t j = 0; j < L->nd; j++)
            L->du[j] -= c * uf[j];
        *dlam = -c;
    }
    *alpha = step_cap(L, ri);
    return 0;
}

/* A step of the relaxation along L->du: it lowers the energy (E_el less
 * the loads' work, trapezoid) or the residual; halved until it does.
 * The trial state is in L->Ut, L->lambda_t; *rt its residual, *w the
 * work.  1 when a step descends. */
static int descent_step(large_ctx *L, double res, double e_cur, double alpha,
                        double dlam, double *rt, double *w)
{
    const mech_system *m = L->m;
    for (int half = 0; half <= L->o->solver.halvings; half++) {
        for (size_t j = 0; j < L->nd; j++)
            L->Ut[j] = L->U[j] + alpha * L->du[j];
        L->lambda_t = L->lambda + alpha * dlam;
        *rt = large_eval(L, L->Ut, L->lambda_t);
        *w = 0;
        for (size_t j = 0; j < L->nd; j++) {
            double f0 = L->lambda * m->F[j] + (m->Fc ? m->Fc[j] : 0);
            *w += 0.5 * (f0 + L->Fext[j]) * (L->Ut[j] - L->U[j]);
        }
        if (*rt < res || L->energy - *w < e_cur)
            return 1;
        alpha *= 0.5;
    }
    return 0;
}

/* The net sideways force on the specimen after a rigid translation delta
 * of every grain along x: only the platen contacts' Coulomb forces change
 * (grain-grain springs and the platens' normal springs are blind to it,
 * the membrane's forces are fixed), each clamped to its limit. */
static double shifted_force(const large_ctx *L, double fx, double delta)
{
    const mech_system *m = L->m;
    for (size_t k = 0; k < L->nb0; k++) {
        if (!m->active[k] || !m->wall[k])
            continue;
        double b0 = m->bs[6 * k], lim = m->platen_friction * fmax(0, -L->fn[k]);
        double ft = L->fs_c[k] + m->ks0[k] * (L->ds[k] + b0 * delta - L->ds_c[k]);
        fx -= fmax(-lim, fmin(lim, ft)) * b0;
    }
    return fx;
}

/* A membrane with platen friction (docs/MODEL-boundaries.md): nothing but
 * the platen contacts holds the specimen sideways, and once most of them
 * slide (the specimen's lateral strain slips every contact but those near
 * the middle) Newton's step barely moves that mode, whose stiffness is the
 * few sticking contacts'.  The net sideways force is a monotone, piecewise
 * linear function of a rigid translation delta (shifted_force), so its root
 * is found by bisection and the grains moved by it, the mode solved
 * exactly; the rest is left to Newton.  At the last eval (L->U).  1 when
 * it moved the grains. */
static int platen_shift(large_ctx *L)
{
    const mech_system *m = L->m;
    if (m->sides != SIDES_MEMBRANE || !(m->platen_friction > 0))
        return 0;
    double fx = 0, span = 0;
    for (size_t g = 0; g < L->ng; g++)
        if (m->gdof[g] >= 0)
            fx += L->Fext[m->gdof[g]];
    for (size_t k = 0; k < L->nb0; k++)
        if (m->active[k] && m->wall[k] && m->ks0[k] > 0) /* every contact past its limit */
            span = fmax(span, (fabs(L->fs_c[k] + m->ks0[k] * (L->ds[k] - L->ds_c[k])) +
                               m->platen_friction * fabs(L->fn[k])) / m->ks0[k]);
    double lo = -2 * span - L->o->solver.step_fraction * L->rmin, hi = -lo;
    double flo = shifted_force(L, fx, lo), fhi = shifted_force(L, fx, hi);
    double f0 = shifted_force(L, fx, 0);
    if (!(flo > 0 && fhi < 0) || f0 == 0) /* no root in reach: a sideways mechanism */
        return 0;
    for (int it = 0; it < 200 && hi - lo > 1e-15 * (span + L->rmin); it++) {
        double mid = 0.5 * (lo + hi);
        if (shifted_force(L, fx, mid) > 0)
            lo = mid;
        else
            hi = mid;
    }
    double delta = 0.5 * (lo + hi);
    for (size_t g = 0; g < L->ng; g++)
        if (m->gdof[g] >= 0)
            L->U[m->gdof[g]] += delta;
    return 1;
}

/* The trial state of descent_step becomes the state.  A step that left
 * more than --solver-slow of the residual asks for a fresh tangent (whose
 * refresh also looks for contacts); with --solver-capped-refresh 0 a step
 * the cap limited does not (its length was the cap's, not the tangent's),
 * and contacts are looked for once a grain moved half the candidates'
 * margin since the last look, as in the motions, so that two grains cannot
 * cross the margin between looks however rare the refreshes. */
static int take_step(large_ctx *L, restore_info *ri, double w, double rt, double *res,
                     double *e_cur, int *slow, int capped)
{
    ri->work += w;
    *e_cur = L->energy;
    memcpy(L->U, L->Ut, L->nd * sizeof *L->U);
    L->lambda = L->lambda_t;
    if (platen_shift(L)) /* the membrane specimen's sideways translation */
        rt = large_eval(L, L->U, L->lambda), *e_cur = L->energy;
    const solver_params *sp = &L->o->solver;
    *slow = !(rt < sp->slow * *res) && (!capped || sp->capped_refresh);
    *res = rt;
    if (!sp->capped_refresh &&
        large_moved_since_look(L, L->U) > 0.5 * sp->contact_margin * L->rmin) {
        size_t nb = L->nb;
        int st = large_look_for_contacts(L);
        if (st)
            return st;
        if (L->nb != nb)
            *res = large_eval(L, L->U, L->lambda), *e_cur = L->energy;
    }
    return 0;
}

/* A step along the Newton direction L->du of the consistent tangent:
 * backtracking until the residual falls by a fraction of the step
 * (Armijo's rule on |R|, for which the Newton direction of the exact
 * Jacobian is a descent direction; the elastic energy is not a merit
 * function of a non-associated friction law).  As descent_step: the trial
 * in L->Ut, L->lambda_t, *rt, *w; 1 when it descends. */
static int lu_descent(large_ctx *L, double res, double alpha, double dlam, double *rt, double *w)
{
    const mech_system *m = L->m;
    for (int half = 0; half <= L->o->solver.lu_halvings; half++) {
        for (size_t j = 0; j < L->nd; j++)
            L->Ut[j] = L->U[j] + alpha * L->du[j];
        L->lambda_t = L->lambda + alpha * dlam;
        *rt = large_eval(L, L->Ut, L->lambda_t);
        if (*rt <= (1 - 1e-4 * alpha) * res) {
            *w = 0;
            for (size_t j = 0; j < L->nd; j++) {
                double f0 = L->lambda * m->F[j] + (m->Fc ? m->Fc[j] : 0);
                *w += 0.5 * (f0 + L->Fext[j]) * (L->Ut[j] - L->U[j]);
            }
            return 1;
        }
        alpha *= 0.5;
    }
    return 0;
}

static void lu_off(large_ctx *L, int it)
{
    L->lu_on = 0;
    L->lu_off_it = it;
}

/* Newton on the consistent tangent from iteration it, when sliding
 * contacts exist: at once at the start of a restoration, then again
 * --solver-lu-retry iterations after it went off (the symmetric tangent's
 * steps of descent carried the state through an instability, or past the
 * statuses that cycled), --solver-lu-tries times at most. */
static void lu_maybe_on(large_ctx *L, int it, double res)
{
    if (L->lu_on || L->stick || L->lu_tries >= L->o->solver.lu_tries ||
        (L->lu_tries && it - L->lu_off_it < L->o->solver.lu_retry) || !large_sliding_contacts(L))
        return;
    L->lu_on = 1, L->lu_tries++;
    L->lu_best = res, L->lu_best_it = it;
}

/* One Newton iteration of restore on the consistent tangent (sliding
 * contacts): contacts looked for every --solver-refresh-iter iterations, a
 * fresh LU factor, a descent step.  A singular tangent or a step that
 * does not descend hands the restoration to the symmetric tangent
 * (lu_off, *slow set so that it starts with a fresh factor). */
static int lu_iteration(large_ctx *L, restore_info *ri, int it, double *res, double *e_cur,
                        int *slow)
{
    int st;
    if (it > 0 && it % L->o->solver.refresh_iter == 0) {
        size_t nb = L->nb;
        if ((st = large_look_for_contacts(L)))
            return st;
        if (L->nb != nb)
            *res = large_eval(L, L->U, L->lambda), *e_cur = L->energy;
    }
    double dlam, alpha, rt, w;
    if (lu_direction(L, ri, &dlam, &alpha)) {
        lu_off(L, it), *slow = 1;
        return 0;
    }
    if (!lu_descent(L, *res, alpha, dlam, &rt, &w)) {
        lu_off(L, it), *slow = 1;
        *res = large_eval(L, L->U, L->lambda), *e_cur = L->energy;
        return 0;
    }
    if ((st = take_step(L, ri, w, rt, res, e_cur, slow, alpha < 1)))
        return st;
    if (rt < 0.5 * L->lu_best)
        L->lu_best = rt, L->lu_best_it = it;
    return 0;
}

/* The residual at its last tenfold fall, and the iteration. */
typedef struct {
    double res;
    int it;
} tenfold;

/* Newton converges only linearly (no tenfold fall of the residual in
 * --solver-stall iterations: sliding contacts whose statuses it keeps
 * changing) at a state with |R| / |F| <= --solver-accept: 1 when that
 * state is at rest within the dynamics' own criterion, PFC's ratio <=
 * --solver-unbalanced, an equilibrium to the stated tolerance as a
 * motion's end would be (stat slow_accepted; measured: the laboratory
 * boundaries' runs spent 80 % of their iterations in such tails, 1000,
 * then a motion that ended at once, then 500 more). */
static int linear_tail(large_ctx *L, int it, double *res, double *e_cur, tenfold *dec)
{
    if (*res <= 0.1 * dec->res)
        dec->res = *res, dec->it = it;
    if (it - dec->it < L->o->solver.stall || *res > L->o->solver.accept)
        return 0;
    *res = large_eval(L, L->U, L->lambda), *e_cur = L->energy;
    if (large_unbalanced_ratio(L) <= L->o->solver.unbalanced) {
        L->st->slow_accepted++;
        return 1;
    }
    dec->res = *res, dec->it = it;
    return 0;
}

/* Restore equilibrium at the current control (force: lambda fixed;
 * displacement: the top platen fixed, lambda its reaction) from L->U,
 * L->lambda: while contacts slide, Newton on the consistent tangent
 * (lu_iteration: LU, Armijo on |R|) until it stalls, again every
 * --solver-lu-retry symmetric iterations (--solver-lu-tries times); otherwise
 * Newton steps of descent on K + K_sigma (newton_direction, descent_step),
 * a fresh tangent when a step leaves more than --solver-slow of the residual
 * (and every --solver-refresh-iter steps), the material tangent alone when
 * K + K_sigma gives no descent, sticking tangents after --solver-stall
 * steps without a new best, then dynamic relaxation, after which Newton
 * resumes from the relaxed state (--solver-relax-rounds relaxations at most). */
int large_restore(large_ctx *L, restore_info *ri)
{
    double tol = L->o->residual_tol;
    double res = large_eval(L, L->U, L->lambda), e_cur = L->energy;
    memset(ri, 0, sizeof *ri);
    memset(L->flips, 0, L->nb);
    int slow = 0, last_refresh = 0, relaxed = 0, st, round_it = 0, have_rest = 0;
    double lam_rest = 0, *Urest = L->Urest;
    restore_best b = {res, L->lambda, 0};
    tenfold dec = {res, 0};
    L->no_ksig = 0;
    L->stick = 0;
    L->lu_on = L->lu_tries = 0;
    memcpy(L->Ubest, L->U, L->nd * sizeof *L->U);
    for (int it = 0;; it++) {
        if (dem_interrupted)
            return loop_interrupted(L->x);
        if (res < b.res)
            b = (restore_best){res, L->lambda, it}, memcpy(L->Ubest, L->U, L->nd * sizeof *L->U);
        if (L->lu_on && it - L->lu_best_it >= L->o->solver.lu_stall) /* LU stalled: symmetric */
            lu_off(L, it), slow = 1;
        if (it - b.it >= L->o->solver.stall && !L->stick) {
            /* stalled (modified Newton cycling between two states of
             * sliding contacts, whose tangent lacks the coupling mu kn of
             * their shear force to their normal motion): their elastic
             * tangent from here on, the return mapping's own iteration */
            L->stick = 1, b.it = it, slow = 1;
            res = large_eval(L, L->U, L->lambda);
            e_cur = L->energy;
            L->st->stick_restores++;
        }
        if (it - b.it >= L->o->solver.stall && b.res <= L->o->solver.accept) {
            /* a cycle of statuses at a kink: the best state it reached */
            L->st->unsettled++;
            return restored(L, ri, it, back_to_best(L, &b), SOLVER_ACCEPTED);
        }
        if (res <= fmax(tol, L->floor))
            return restored(L, ri, it, res, SOLVER_CONVERGED);
        if (linear_tail(L, it, &res, &e_cur, &dec))
            return restored(L, ri, it, res, SOLVER_ACCEPTED);
        if ((L->stick && it - b.it >= L->o->solver.stall) || it - round_it >= L->o->solver.max_iter) {
            /* Newton stalled with sticking tangents too: an instability,
             * crossed by the damped dynamics to rest at an equilibrium */
            if (res > b.res)
                back_to_best(L, &b);
            int why = relax_motion(L, ri, &res, &st);
            L->st->relaxations++;
            if (st)
                return st == MOTION_INTERRUPTED ? loop_interrupted(L->x) : st;
            ri->limited++; /* a motion: an instability event */
            if (res < b.res)
                b = (restore_best){res, L->lambda, it}, memcpy(L->Ubest, L->U, L->nd * sizeof *L->U);
            if (res <= fmax(tol, L->floor))
                return restored(L, ri, it, res, SOLVER_RELAXED);
            if (why == DYN_CONVERGED) { /* at rest within --solver-unbalanced: kept */
                have_rest = 1, lam_rest = L->lambda;
                memcpy(Urest, L->U, L->nd * sizeof *L->U);
            }
            if (++relaxed < L->o->solver.relax_rounds) {
                /* Newton again from the state at rest: it ends the motion
                 * quadratically where the smooth stage is reached */
                L->stick = 0, L->lu_tries = 0, b.it = it, slow = 1, round_it = it;
                res = large_eval(L, L->U, L->lambda), e_cur = L->energy;
                continue;
            }
            if (have_rest) { /* the equilibrium of the dynamics, to its tolerance */
                memcpy(L->U, Urest, L->nd * sizeof *L->U);
                L->lambda = lam_rest;
                res = large_eval(L, L->U, L->lambda);
                return restored(L, ri, it, res, SOLVER_RELAXED);
            }
            if (b.res <= L->o->solver.accept) { /* slow to the end: the best */
                L->st->unsettled++;
                return restored(L, ri, it, back_to_best(L, &b), SOLVER_ACCEPTED);
            }
            L->st->restore_reasons[SOLVER_FAILED]++;
            L->st->restore_last = SOLVER_FAILED;
            return large_fail_at(L, EXIT_UNRESTORED,
                           "equilibrium not restored after %d iterations (|R| / |F| = %.3g; "
                           "the dynamics %s) after %zu events, at axial strain %.6g (from the "
                           "start of the axial stage): the solver failed, the run stopped short "
                           "of its stop rule (every event so far written; the --solver-* "
                           "options steer the restoration)",
                           it, res, dyn_reason_name(why), L->x->rr->nev,
                           L->st->last_axial_strain);
        }
        lu_maybe_on(L, it, res); /* sliding contacts: Newton on the consistent tangent */
        if (L->lu_on) {
            if ((st = lu_iteration(L, ri, it, &res, &e_cur, &slow)))
                return st;
            continue;
        }
        if ((st = large_apply_tangent(L, 1)))
            return st;
        /* a fresh tangent when the last step did not halve the residual
         * (the factor's geometry or statuses are too far from this state),
         * and at least every --solver-refresh-iter iterations */
        if (it > 0 && (slow || it - last_refresh >= L->o->solver.refresh_iter)) {
            last_refresh = it;
            if (it % (2 * L->o->solver.refresh_iter) == 0)
                memset(L->flips, 0, L->nb); /* the pinned tangents are exact again */
            if ((st = large_refresh_tangent(L)) || (st = large_look_for_contacts(L)))
                return st;
            res = large_eval(L, L->U, L->lambda);
            e_cur = L->energy;
            if ((st = large_apply_tangent(L, 1)))
                return st;
        }
        double dlam, alpha, rt = 0, w = 0; /* set by descent_step (--solver-halvings >= 0) */
        if ((st = newton_direction(L, ri, &dlam, &alpha)))
            return st;
        if (!descent_step(L, res, e_cur, alpha, dlam, &rt, &w) && !L->no_ksig) {
            /* no descent along (K + K_sigma)^-1 R: K alone (positive
             * definite, so K^-1 R descends the springs' energy) */
            L->no_ksig = 1, slow = 1;
            res = large_eval(L, L->U, L->lambda);
            continue;
        }
        if ((st = take_step(L, ri, w, rt, &res, &e_cur, &slow, alpha < 1)))
            return st;
    }
}
