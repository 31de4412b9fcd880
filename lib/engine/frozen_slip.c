/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The frictional model's slip statuses on the frozen geometry (frozen.h;
 * docs/MODEL-frictional.md): after the unit solve, every shear tooth and
 * Coulomb contact gets the side and the secant stiffness its law gives
 * under u = lambda u1 (homogeneous in lambda, so settled once per damage
 * state), re-solved until no spring changes (the slip loop, with its
 * extrapolation and its cap). */
#include "frozen.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "degrade.h"
#include "util.h"

/* The state bond k (a shear tooth or a contact) should have under x->u:
 * its side and stiffness in *side, *kn, *ks; returns 1 when that differs
 * from the current one.  first: one of the first EVENT_SLIP_RAISE_PASSES
 * passes of an event, where a sliding contact's secant may rise again (to
 * min(stick, mu |fn| / |ds|)); in later passes a secant only falls. */
static int slip_target(const loop_ctx *x, size_t k, int first, int *side, double *kn, double *ks)
{
    const mech_system *m = x->m;
    const bond_material *mat = &m->mat;
    double dn, ds;
    mech_spring_disp(m, k, x->u, &dn, &ds);
    int want = m->tension_side[k];
    if (dn > 0)
        want = 1;
    else if (dn < 0)
        want = 0;
    *side = want;
    if (m->state[k] != BOND_CONTACT) { /* a shear tooth: the paper's side rule */
        bond_stiffness_n(mat, m->state[k], want, m->shear_failures[k], m->kn0[k], m->ks0[k], kn,
                         ks);
        return want != m->tension_side[k];
    }
    double stick, floor;
    bond_contact_stiffness(mat, want, degrade_contact_crushes(m, k), m->kn0[k], m->ks0[k], kn, &stick,
                           &floor);
    double ads = fabs(ds), cap = mat->friction * *kn * fabs(dn); /* mu |fn| at this u */
    double target = ads > 0 && cap < stick * ads ? cap / ads : stick;
    if (target < floor)
        target = floor;
    if (want) /* open: no normal force, no friction */
        target = floor;
    double cur = m->ks[k];
    /* the first pass may raise the secant; later ones only lower it, so a
     * contact that closes again within the event keeps its open one (the
     * floor): closing with a raised secant made contacts near dn = 0
     * chatter open / closed without end */
    double ks_new = first || cur > stick ? target : fmin(target, cur);
    if (want != m->tension_side[k] || cur > stick ||
        (first ? fabs(ks_new - cur) > EVENT_SLIP_TOL * cur : ks_new < cur * (1 - EVENT_SLIP_TOL))) {
        *ks = ks_new;
        return 1;
    }
    *ks = cur;
    return 0;
}

/* How far the closed contacts are off the Coulomb law under x->u: the
 * largest | |fs|/|fn| - mu | of a slipping contact (secant below its stick
 * stiffness) and the largest excess |fs|/|fn| - mu of a sticking one, |fn|
 * floored at EVENT_SLIP_FREF x the largest contact normal force; the count
 * of contacts beyond EVENT_SLIP_LAW_TOL in *noff.  only: just these nonly bonds
 * (the reference force is still the largest of all contacts). */
static double slip_violation(const loop_ctx *x, size_t *noff, const size_t *only, size_t nonly)
{
    const mech_system *m = x->m;
    const bond_material *mat = &m->mat;
    double fmaxn = 0, worst = 0;
    *noff = 0;
    for (int pass = 0; pass < 2; pass++) {
        size_t nk = pass && only ? nonly : m->nbond;
        for (size_t i = 0; i < nk; i++) {
            size_t k = pass && only ? only[i] : i;
            if (!m->active[k] || m->state[k] != BOND_CONTACT || m->tension_side[k] || m->wall[k])
                continue;
            double dn, ds;
            mech_spring_disp(m, k, x->u, &dn, &ds);
            double fn = fabs(m->kn[k] * fmin(dn, 0)), fs = fabs(m->ks[k] * ds);
            if (!pass) {
                fmaxn = fmax(fmaxn, fn);
                continue;
            }
            double kn, stick, floor;
            bond_contact_stiffness(mat, 0, degrade_contact_crushes(m, k), m->kn0[k], m->ks0[k], &kn,
                                   &stick, &floor);
            double ref = fmax(fn, EVENT_SLIP_FREF * fmaxn);
            if (!(ref > 0))
                continue;
            double r = (fs - mat->friction * fn) / ref;
            int slipping = m->ks[k] < stick * (1 - EVENT_SLIP_TOL);
            double v = slipping ? fabs(r) : fmax(r, 0);
            if (v > EVENT_SLIP_LAW_TOL)
                ++*noff;
            worst = fmax(worst, v);
        }
    }
    return worst;
}

/* The fraction of the load's work F'u stored in the tangential springs of
 * closed contacts at the floor of their secant that still carry more than
 * mu |fn| (their secant would go lower but cannot). */
static double floor_work(const loop_ctx *x)
{
    const mech_system *m = x->m;
    double w = 0, fu = 0;
    for (size_t j = 0; j < m->ndof; j++)
        fu += m->F[j] * x->u[j];
    for (size_t k = 0; k < m->nbond; k++) {
        if (!m->active[k] || m->state[k] != BOND_CONTACT || m->tension_side[k] || m->wall[k])
            continue;
        double dn, ds, kn, stick, floor;
        bond_contact_stiffness(&m->mat, 0, degrade_contact_crushes(m, k), m->kn0[k], m->ks0[k], &kn,
                               &stick, &floor);
        if (m->ks[k] > floor * (1 + EVENT_SLIP_TOL))
            continue;
        mech_spring_disp(m, k, x->u, &dn, &ds);
        if (fabs(m->ks[k] * ds) > (m->mat.friction + EVENT_SLIP_TOL) * fabs(m->kn[k] * fmin(dn, 0)))
            w += m->ks[k] * ds * ds;
    }
    return fu > 0 ? w / fu : 0;
}

/* The secant slip loop's acceleration (docs/MODEL-frictional.md, "The slip
 * loop"): a secant method on each closed contact's fixed-point equation
 * T(ks) = ks, T the plain target min(stick, mu |fn| / |ds|) (in
 * x->chg_ks[i]).  In pass `iter` of the raising passes, a contact changed
 * in the last pass, at ks_prev with residual g_prev = T(ks_prev) - ks_prev,
 * has now g = T(ks) - ks; the line through the two points has slope
 * r = 1 + (g - g_prev) / (ks - ks_prev) of T, and the step goes to its zero
 * ks + g / (1 - r) when |r| < EVENT_SLIP_ACCEL_QMAX (a contraction) and
 * both |g| and |ks - ks_prev| are above EVENT_SLIP_ACCEL_MIN of ks (far
 * above the rounding of update against --exact), within [floor, stick];
 * else the plain step ks = T(ks).  The last EVENT_SLIP_PLAIN_PASSES
 * raising passes and the later (lowering) passes are plain steps, so the
 * loop ends on the reference loop's test: no plain step above the
 * tolerance. */
static void slip_accelerate(loop_ctx *x, size_t i, int iter)
{
    mech_system *m = x->m;
    size_t k = x->chg[i];
    double cur = m->ks[k], g = x->chg_ks[i] - cur;
    int chain = x->slip_pass[k] == iter - 1;
    double xp = x->slip_x[k], gp = x->slip_d[k];
    x->slip_pass[k] = iter, x->slip_x[k] = cur, x->slip_d[k] = g;
    if (!chain || m->state[k] != BOND_CONTACT || x->chg_side[i] ||
        x->chg_side[i] != m->tension_side[k] ||
        iter >= EVENT_SLIP_RAISE_PASSES - EVENT_SLIP_PLAIN_PASSES)
        return;
    double dx = cur - xp, t = x->chg_ks[i];
    double kn, stick, floor;
    bond_contact_stiffness(&m->mat, 0, degrade_contact_crushes(m, k), m->kn0[k], m->ks0[k], &kn, &stick,
                           &floor);
    if (!(fabs(g) > EVENT_SLIP_ACCEL_MIN * cur) || !(fabs(dx) > EVENT_SLIP_ACCEL_MIN * cur))
        return;
    double r = 1 + (g - gp) / dx;
    if (!(fabs(r) < EVENT_SLIP_ACCEL_QMAX))
        return;
    if (!(t < stick) || !(t > floor)) /* at a kink of T: plain */
        return;
    x->chg_ks[i] = fmin(stick, fmax(floor, cur + g / (1 - r)));
    x->st->slip_extrapolations++;
}

/* The frictional model's status loop (in place of consistent_status):
 * shear teeth and contacts brought to the side of their normal
 * displacement, closed contacts' secant tangential stiffness to
 * min(stick, mu |fn| / |ds|), re-solving after each pass.  Only the first
 * pass of an event may raise a secant; later ones lower it (or flip a
 * side), so the loop ends at the floor at worst.  A pass with few changes
 * updates the factor (rank <= 2 each: all in one combined update, or one
 * update per spring with --slip-loop reference), one with many refactors;
 * --slip-loop secant accelerates the raising passes (slip_accelerate).  At the
 * cap (--status-cap) the secants still falling are set to the floor and
 * solved once more.  Then a frictional mechanism (floor_work above
 * EVENT_SLIP_FLOOR_WORK) is a collapse (exit 3); contacts still off their
 * law count the event in slip_unsettled. */
int frozen_slip_status(loop_ctx *x, double *resid)
{
    mech_system *m = x->m;
    event_stats *st = x->st;
    size_t limit = EVENT_SLIP_REFACTOR_MIN + m->ndof / EVENT_SLIP_REFACTOR_DOFS;
    int capped = 0, fast = x->o->slip_loop != EVENT_SLIP_LOOP_REFERENCE;
    int secant = x->o->slip_loop == EVENT_SLIP_LOOP_SECANT;
    /* the candidates: a bond's state does not change within the loop */
    size_t ncand = 0;
    for (size_t k = 0; k < m->nbond; k++)
        if (m->active[k] && bond_side_dependent(&m->mat, m->state[k])) {
            x->cand[ncand++] = k;
            x->slip_pass[k] = -1;
        }
    for (int iter = 0;; iter++) {
        size_t n = 0;
        for (size_t c = 0; c < ncand; c++) {
            size_t k = x->cand[c];
            int side;
            double kn, ks;
            if (!slip_target(x, k, iter < EVENT_SLIP_RAISE_PASSES, &side, &kn, &ks))
                continue;
            x->chg[n] = k, x->chg_side[n] = side, x->chg_kn[n] = kn, x->chg_ks[n] = ks;
            if (secant)
                slip_accelerate(x, n, iter);
            n++;
        }
        if (n && !capped && iter >= x->o->status_cap) {
            /* at the cap the secants still falling go to their limit at
             * most, the floor (a contact loaded by a soft surrounding falls
             * geometrically: the frictional mechanism of a sliding column
             * takes hundreds of passes to reach it) */
            capped = 1;
            st->slip_capped++;
            for (size_t i = 0; i < n; i++) {
                size_t k = x->chg[i];
                double kn, stick, floor;
                if (m->state[k] != BOND_CONTACT || x->chg_side[i] != m->tension_side[k] ||
                    !(x->chg_ks[i] < m->ks[k]))
                    continue;
                bond_contact_stiffness(&m->mat, x->chg_side[i], degrade_contact_crushes(m, k), m->kn0[k],
                                       m->ks0[k], &kn, &stick, &floor);
                x->chg_ks[i] = floor;
            }
        } else if (!n || capped) {
            size_t noff = 0;
            double v = slip_violation(x, &noff, NULL, 0);
            if (v > st->max_slip_violation)
                st->max_slip_violation = v;
            if (n || noff)
                st->slip_unsettled++;
            if (n) /* sides left as they are (--check does not test them) */
                st->status_unresolved++;
            double wf = floor_work(x);
            if (wf > EVENT_SLIP_FLOOR_WORK) {
                st->stop = EVENT_STOP_COLLAPSE;
                return loop_say(x, EXIT_COLLAPSE,
                           "the specimen can no longer carry load at event %ld: contacts "
                           "sliding at the floor of their tangential stiffness, still above "
                           "|fs| = %g |fn|, carry %.3g of the load's work: a frictional "
                           "mechanism",
                           st->events + 1, m->mat.friction, wf);
            }
            return 0;
        }
        int upd = !x->o->exact && n <= limit;
        if (!upd && !x->o->exact)
            st->slip_refactors++;
        for (size_t i = 0; i < n; i++)
            m->tension_side[x->chg[i]] = x->chg_side[i];
        if (fast) { /* one combined update (rank <= 2 n) of the factor */
            int rc = mech_set_springs(m, n, x->chg, x->chg_kn, x->chg_ks, upd, x->msg, x->msglen);
            if (rc)
                return rc;
        }
        for (size_t i = 0; i < n && !fast; i++) {
            size_t k = x->chg[i];
            int rc = mech_set_spring(m, k, x->chg_kn[i], x->chg_ks[i], upd, x->msg, x->msglen);
            if (rc)
                return rc;
        }
        st->slip_changes += (long)n;
        st->slip_iterations++;
        st->status_iterations++;
        int rc = frozen_solve(x, resid);
        if (rc)
            return rc;
    }
}

/* Scratch of the frictional model and of the overlap stat. */
void frozen_slip_init(loop_ctx *x)
{
    const mech_system *m = x->m;
    size_t nb1 = m->nbond ? m->nbond : 1;
    x->gap0 = xcalloc(nb1, sizeof *x->gap0);
    for (size_t k = 0; k < m->nbond; k++) {
        if (m->bb[k] < 0)
            continue;
        size_t a = (size_t)m->ba[k], b = (size_t)m->bb[k];
        x->gap0[k] = hypot(m->gx[b] - m->gx[a], m->gy[b] - m->gy[a]) - m->gr[a] - m->gr[b];
    }
    x->chg = xcalloc(nb1, sizeof *x->chg);
    x->chg_kn = xcalloc(nb1, sizeof *x->chg_kn);
    x->chg_ks = xcalloc(nb1, sizeof *x->chg_ks);
    x->chg_side = xcalloc(nb1, sizeof *x->chg_side);
    x->cand = xcalloc(nb1, sizeof *x->cand);
    x->slip_d = xcalloc(nb1, sizeof *x->slip_d);
    x->slip_x = xcalloc(nb1, sizeof *x->slip_x);
    x->slip_pass = xcalloc(nb1, sizeof *x->slip_pass);
}

