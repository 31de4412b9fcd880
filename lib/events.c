/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The event loop of section 4.3.3 (events.h): one failure per event, the
 * critical state recorded as load factor, stresses, strains, element, mode
 * and crack geometry; frames of displacements at a cadence; stop rules
 * (event count, post-peak fraction, no load-bearing path, singular system). */
#include "events.h"

#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "events_loop.h"
#include "records.h"
#include "stability.h"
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

/* Keep the largest grain motion of the run (mech_grain_motion). */
static void motion_fold(mech_motion *acc, const mech_motion *mo)
{
    if (mo->disp_ratio > acc->disp_ratio)
        acc->disp_ratio = mo->disp_ratio, acc->disp_grain = mo->disp_grain;
    if (mo->turn_ratio > acc->turn_ratio)
        acc->turn_ratio = mo->turn_ratio, acc->turn_grain = mo->turn_grain;
    if (mo->rotation > acc->rotation)
        acc->rotation = mo->rotation, acc->rot_grain = mo->rot_grain;
}

void loop_grain_motion(const mech_system *m, const double *u, double lambda, long event,
                         event_stats *st)
{
    mech_motion mo;
    mech_grain_motion(m, u, lambda, &mo);
    if (event == 1)
        st->motion_first = mo;
    motion_fold(&st->motion_max, &mo);
}

double event_angle(double dx, double dy)
{
    double a = atan2(dy, dx) * (180.0 / 3.14159265358979323846);
    if (a < 0)
        a += 180;
    if (a >= 180)
        a -= 180;
    if (a < 0 || a >= 180) /* -0 and rounding at the ends */
        a = 0;
    return a;
}



static int say(loop_ctx *x, int status, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
static int say(loop_ctx *x, int status, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(x->msg, x->msglen, fmt, ap);
    va_end(ap);
    return status;
}

static int refactor(loop_ctx *x)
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
    return say(x, EXIT_SINGULAR,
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
        (st = refactor(x)))
        return st;
    if (!mech_factor_stale(m) && !fresh_factor(x)) { /* updated factor: watch its condition */
        double rc = mech_current_rcond(m);
        if (!(rc >= o->rcond_drop * m->rcond_fresh) || !(rc >= o->rcond_min)) {
            x->st->rcond_refactors++;
            if ((st = refactor(x)))
                return st;
        }
    }
    if (mech_factor_stale(m))
        x->updates_at_refactor = m->updates;
    return 0;
}

static int solve(loop_ctx *x, double *resid)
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
            if ((st = refactor(x)) || (st = mech_solve(m, x->u, resid, x->msg, x->msglen)))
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
        return say(x, EXIT_SINGULAR,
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
static int set_side(loop_ctx *x, size_t k, int want)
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
            int st = set_side(x, k, want);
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
    return solve(x, resid);
}

/* Shear-failed bonds: Kn full in compression, residual in tension (and,
 * with --contact, broken bonds: contact in compression, residual in
 * tension; bond_side_dependent).  Flip every bond whose normal displacement
 * disagrees with its current side (rank-1 change each), re-solve, until no
 * bond changes side. */
static int consistent_status(loop_ctx *x, double *resid)
{
    return settle_sides(x, NULL, resolve_plain, NULL, resid);
}

/* ---- the frictional model (assemble --model frictional) ---- */

/* Fractures of the grains of bond k (their contacts' stiffness factor). */
static int contact_crushes(const mech_system *m, size_t k)
{
    return m->fractured[m->ba[k]] + (m->bb[k] >= 0 ? m->fractured[m->bb[k]] : 0);
}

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
    bond_contact_stiffness(mat, want, contact_crushes(m, k), m->kn0[k], m->ks0[k], kn, &stick,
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
            bond_contact_stiffness(mat, 0, contact_crushes(m, k), m->kn0[k], m->ks0[k], &kn,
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
        bond_contact_stiffness(&m->mat, 0, contact_crushes(m, k), m->kn0[k], m->ks0[k], &kn,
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
    bond_contact_stiffness(&m->mat, 0, contact_crushes(m, k), m->kn0[k], m->ks0[k], &kn, &stick,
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
static int frictional_status(loop_ctx *x, double *resid)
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
                bond_contact_stiffness(&m->mat, x->chg_side[i], contact_crushes(m, k), m->kn0[k],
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
                return say(x, EXIT_COLLAPSE,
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
        int rc = solve(x, resid);
        if (rc)
            return rc;
    }
}

/* Scratch of the frictional model and of the overlap stat. */
static void frictional_init(loop_ctx *x)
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

/* The largest overlap of two grains at load factor lambda (any bond
 * state): -(gap0 + lambda dn) / min(r_a, r_b), into the stats. */
void loop_overlap_stat(loop_ctx *x, double lambda)
{
    const mech_system *m = x->m;
    double worst = x->st->max_overlap_ratio;
    for (size_t k = 0; k < m->nbond; k++) {
        if (!m->active[k] || m->bb[k] < 0)
            continue;
        double dn, ds;
        mech_spring_disp(m, k, x->u, &dn, &ds);
        double ov = -(x->gap0[k] + lambda * dn) / fmin(m->gr[m->ba[k]], m->gr[m->bb[k]]);
        if (ov > worst)
            worst = ov;
    }
    x->st->max_overlap_ratio = worst;
}

/* Side-dependent bonds whose side disagrees with the sign of their normal
 * displacement (0 after consistent_status unless its cap was hit). */
static size_t side_mismatches(const loop_ctx *x)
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

/* The bonds of the last load-bearing path found between two walls: while every one
 * of them still bears compression the path stands and no search is needed
 * (a failure away from it cannot cut it).  At 10^6 grains the search over
 * the whole specimen after every event was a fifth of the event's time. */
typedef struct {
    size_t *bond; /* wall bond, grain bonds..., wall bond (reversed) */
    size_t n;
    int have;
} bearing_path_witness;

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


/* Platen (or gauge) displacements and strains at load factor lambda. */
void loop_kinematics(const mech_system *m, const double *u, double lambda, event_rec *r)
{
    r->ub = 0;
    r->ut = m->dof_top >= 0 ? lambda * u[m->dof_top] : 0;
    r->ul = 0;
    r->ur = m->dof_right >= 0 ? lambda * u[m->dof_right] : 0;
    if (m->have_lateral_gauge) {
        double sl = 0, sr = 0;
        size_t nl = 0, nr = 0;
        for (const int64_t *p = m->gauge_left; p && *p >= 0; p++)
            sl += u[m->gdof[*p]], nl++;
        for (const int64_t *p = m->gauge_right; p && *p >= 0; p++)
            sr += u[m->gdof[*p]], nr++;
        r->ul = nl ? lambda * sl / (double)nl : 0;
        r->ur = nr ? lambda * sr / (double)nr : 0;
    }
    r->eps_axial = (r->ub - r->ut) / m->box_height;
    r->eps_lateral = (r->ul - r->ur) / m->box_width;
}

static void stresses(const mech_system *m, const double *u, double lambda, event_rec *r)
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

/* --bending: the load factor at which the parallel-bond tensile stress
 * f_n / W + 6 |M| / W^2 (M = Kr dtheta, unit load) of bond k reaches its
 * tensile strength (bond_bending_load_factor). */
static double bending_load_factor(const mech_system *m, size_t k, const double *u, double fn)
{
    double W = m->width[k], M = m->kr[k] * mech_spring_rot(m, k, u);
    return bond_bending_load_factor(&m->mat, fn / W + 6 * fabs(M) / (W * W),
                                    m->state[k] == BOND_SHEAR ? m->shear_failures[k] : 0);
}

/* Step 4: load factor of every intact element (x->lam_b, x->lam_g); the
 * smallest in *lambda_min.  0 when no element can fail. */
static int search(loop_ctx *x, double *lambda_min, double *fmax, int64_t *fbond)
{
    mech_system *m = x->m;
    const bond_material *mat = &m->mat;
    double best = INFINITY;
    for (size_t g = 0; g < m->ngrain; g++)
        fmax[g] = 0, fbond[g] = -1;
    for (size_t k = 0; k < m->nbond; k++) {
        x->lam_b[k] = INFINITY;
        if (!m->active[k] || !bond_bears_compression(mat, m->state[k]))
            continue;
        double dn, ds;
        mech_spring_disp(m, k, x->u, &dn, &ds);
        double fn = m->kn[k] * dn, fs = m->ks[k] * ds;
        if (fn < 0) { /* compressive normal force on both grains (Eq. 3) */
            int64_t ends[2] = {m->ba[k], m->bb[k]};
            for (int e = 0; e < 2; e++)
                if (ends[e] >= 0 && -fn > fmax[ends[e]])
                    fmax[ends[e]] = -fn, fbond[ends[e]] = (int64_t)k;
        }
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
static void element_rec(loop_ctx *x, int kind, size_t id, const int64_t *fbond, event_rec *r)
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

typedef struct {
    double lambda;
    int kind;
    size_t id;
} candidate;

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
static size_t batch_collect(loop_ctx *x, double best, candidate **list, size_t *cap)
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

/* Step 5 of the frictional model: a bond's failure (a shear tooth, or a
 * contact after a tension failure or the last tooth) and a grain's
 * crushing (its bonds become contacts, their stiffness and its strength
 * times BOND_CRUSH_FACTOR per crush).  A new contact starts sticking; the
 * slip loop of the next solve settles it. */
static int frictional_degrade(loop_ctx *x, const event_rec *r)
{
    mech_system *m = x->m;
    int upd = !x->o->exact;
    size_t first = 0, last = 0;
    size_t one[1];
    const size_t *list = one;
    if (r->kind == 0) {
        size_t k = (size_t)r->element;
        m->state[k] = bond_after_failure(&m->mat, m->state[k], r->mode, &m->shear_failures[k]);
        one[0] = k;
        last = 1;
    } else {
        size_t g = (size_t)r->element;
        m->fractured[g]++;
        list = x->ginc;
        first = x->gstart[g], last = x->gstart[g + 1];
        for (size_t e = first; e < last; e++)
            m->state[list[e]] = bond_after_crush(&m->mat, m->state[list[e]]);
    }
    for (size_t e = first; e < last; e++) {
        size_t k = list[e];
        double dn, ds, kn, ks, floor;
        mech_spring_disp(m, k, x->u, &dn, &ds);
        m->tension_side[k] = dn > 0;
        if (m->state[k] == BOND_CONTACT)
            bond_contact_stiffness(&m->mat, m->tension_side[k], contact_crushes(m, k), m->kn0[k],
                                   m->ks0[k], &kn, &ks, &floor);
        else
            bond_stiffness_n(&m->mat, m->state[k], m->tension_side[k], m->shear_failures[k],
                             m->kn0[k], m->ks0[k], &kn, &ks);
        double kr = bond_bending_stiffness(&m->mat, m->state[k], m->kr0[k]);
        int st = mech_set_spring_kr(m, k, kn, ks, kr, upd, x->msg, x->msglen);
        if (st)
            return st;
    }
    return 0;
}

/* Step 5: reduce the failed element's contribution. */
int loop_degrade(loop_ctx *x, const event_rec *r)
{
    mech_system *m = x->m;
    if (m->mat.model == BOND_MODEL_FRICTIONAL)
        return frictional_degrade(x, r);
    int upd = !x->o->exact;
    double kn, ks;
    if (r->kind == 0) {
        size_t k = (size_t)r->element;
        double dn, ds;
        mech_spring_disp(m, k, x->u, &dn, &ds);
        m->state[k] = bond_after_failure(&m->mat, m->state[k], r->mode, &m->shear_failures[k]);
        m->tension_side[k] = dn > 0;
        bond_stiffness_n(&m->mat, m->state[k], m->tension_side[k], m->shear_failures[k],
                         m->kn0[k], m->ks0[k], &kn, &ks);
        return mech_set_spring_kr(m, k, kn, ks,
                                  bond_bending_stiffness(&m->mat, m->state[k], m->kr0[k]), upd,
                                  x->msg, x->msglen);
    }
    size_t g = (size_t)r->element;
    m->fractured[g] = 1;
    for (size_t e = x->gstart[g]; e < x->gstart[g + 1]; e++) {
        size_t k = x->ginc[e];
        int after = bond_after_grain_fracture(m->state[k]);
        if (after == m->state[k])
            continue;
        double dn, ds; /* the side matters with --contact */
        mech_spring_disp(m, k, x->u, &dn, &ds);
        m->state[k] = after;
        m->tension_side[k] = dn > 0;
        bond_stiffness_n(&m->mat, after, m->tension_side[k], 0, m->kn0[k], m->ks0[k], &kn, &ks);
        int st = mech_set_spring_kr(m, k, kn, ks, bond_bending_stiffness(&m->mat, after, m->kr0[k]),
                                    upd, x->msg, x->msglen);
        if (st)
            return st;
    }
    return 0;
}

static int frame_cmp(const void *pa, const void *pb)
{
    const frame *a = pa, *b = pb;
    return (a->event > b->event) - (a->event < b->event);
}

void loop_write_output(loop_ctx *x, dem_stream *out, const event_rec *ev, size_t nev,
                         frame *fr, size_t nfr)
{
    mech_system *m = x->m;
    dem_section *se = records_new_events(out, nev);
    for (size_t i = 0; i < nev; i++) {
        const event_rec *r = ev + i;
        event_record row = {.event = (int64_t)(i + 1),
                            .load_factor = r->lambda,
                            .axial_stress = r->sigma_axial,
                            .lateral_stress = r->sigma_lateral,
                            .axial_strain = r->eps_axial,
                            .lateral_strain = r->eps_lateral,
                            .volumetric_strain = r->eps_axial + r->eps_lateral,
                            .element = r->element,
                            .mode = r->mode,
                            .x = r->x,
                            .y = r->y,
                            .angle = r->angle};
        records_put_event(se, i, &row);
    }
    qsort(fr, nfr, sizeof *fr, frame_cmp);
    dem_section *sf = records_new_frames(out, nfr);
    dem_section *sd = records_new_displacements(out, nfr * m->ngrain);
    int stiff = x->o->frame_stiffness;
    dem_section *sb = stiff ? records_new_bond_stiffness(out, nfr * m->nbond)
                            : records_new_bond_states(out, nfr * m->nbond);
    for (size_t i = 0, rb = 0; i < nfr; i++)
        for (size_t k = 0; k < m->nbond; k++, rb++) { /* frame 0 (u == NULL): the intact specimen */
            records_put_bond_state(sb, rb, (int64_t)i, (int64_t)k,
                                   fr[i].u ? fr[i].state[k] : BOND_INTACT);
            if (stiff) /* the stiffness in K: none for a bond not in the system */
                records_put_bond_stiffness(
                    sb, rb, !m->active[k] ? 0.0 : fr[i].u ? fr[i].kn[k] : m->kn0[k],
                    !m->active[k] ? 0.0 : fr[i].u ? fr[i].ks[k] : m->ks0[k]);
        }
    size_t row = 0;
    for (size_t i = 0; i < nfr; i++) {
        const frame *f = fr + i;
        frame_record fw = {.event = f->event,
                           .load_factor = f->lambda,
                           .axial_strain = f->axial_strain,
                           .u_bottom = f->ub,
                           .u_top = f->ut,
                           .u_left = f->ul,
                           .u_right = f->ur};
        records_put_frame(sf, i, &fw);
        for (size_t g = 0; g < m->ngrain; g++, row++) {
            int64_t d = m->gdof[g];
            double u[3];
            for (int c = 0; c < 3; c++) /* pruned grains and frame 0: zero */
                u[c] = (f->u && d >= 0) ? (f->total ? f->u[d + c] : f->lambda * f->u[d + c])
                                        : 0.0;
            records_put_displacement(sd, row, (int64_t)i, (int64_t)g, u[0], u[1], u[2]);
        }
    }
    x->st->frames = (long)nfr;
}

/* A frame of event `event`: its critical state, with the bond states of
 * that moment (events 1..e-1 applied): `state` (m->state when the frame is
 * taken as the event is recorded, or a snapshot kept from that moment) and,
 * with --frame-bonds stiffness, the bond stiffness kn, ks of that moment
 * (m->kn, m->ks as the solve of u had them, or a snapshot; NULL: not kept). */
static frame make_frame_state(const mech_system *m, const event_rec *r, long event,
                              const double *u, const int *state, const double *kn,
                              const double *ks)
{
    frame f;
    size_t nd1 = m->ndof ? m->ndof : 1, nk = kn ? 2 * m->nbond : 0;
    f.event = event;
    f.lambda = r->lambda;
    f.axial_strain = r->eps_axial;
    f.ub = r->ub, f.ut = r->ut, f.ul = r->ul, f.ur = r->ur;
    f.u = xmalloc((nd1 + nk) * sizeof *f.u + (m->nbond ? m->nbond : 1) * sizeof(int));
    memcpy(f.u, u, m->ndof * sizeof *f.u);
    f.kn = f.ks = NULL;
    if (kn) {
        f.kn = f.u + nd1;
        f.ks = f.kn + m->nbond;
        memcpy(f.kn, kn, m->nbond * sizeof *f.kn);
        memcpy(f.ks, ks, m->nbond * sizeof *f.ks);
    }
    f.state = (int *)(f.u + nd1 + nk);
    memcpy(f.state, state, m->nbond * sizeof(int));
    f.total = r->total;
    return f;
}

/* A frame of the system as it is (stiff: with m->kn, m->ks). */
static frame make_frame(const mech_system *m, const event_rec *r, long event, const double *u,
                        int stiff)
{
    return make_frame_state(m, r, event, u, m->state, stiff ? m->kn : NULL,
                            stiff ? m->ks : NULL);
}


static void frames_at_init(frames_at *f, const event_options *o)
{
    memset(f, 0, sizeof *f);
    f->o = o;
    f->fmin = 1;
    for (int i = 0; i < o->nframes_pre; i++)
        if (o->frames_pre[i] < f->fmin)
            f->fmin = o->frames_pre[i];
}

static void frames_at_event(frames_at *f, const mech_system *m, const event_rec *r, long e,
                            const double *u, int is_peak, double peak)
{
    const event_options *o = f->o;
    if (is_peak) {
        for (int i = 0; i < o->nframes_post; i++)
            if (f->have_post[i])
                free(f->post[i].u), f->have_post[i] = 0;
        if (o->nframes_pre) {
            size_t keep = 0;
            for (size_t i = 0; i < f->nrec; i++) {
                if (f->rec[i].lambda >= f->fmin * peak)
                    f->rec[keep++] = f->rec[i];
                else
                    free(f->rec[i].u);
            }
            f->nrec = keep;
            if (f->nrec == f->reccap)
                f->rec = xrealloc(f->rec, (f->reccap = 2 * f->reccap + 8) * sizeof *f->rec);
            f->rec[f->nrec++] = make_frame(m, r, e, u, o->frame_stiffness);
        }
        return;
    }
    for (int i = 0; i < o->nframes_post; i++)
        if (!f->have_post[i] && r->lambda <= o->frames_post[i] * peak)
            f->post[i] = make_frame(m, r, e, u, o->frame_stiffness), f->have_post[i] = 1;
}

static void add_frame(frame **fr, size_t *nfr, size_t *cap, frame *f)
{
    for (size_t i = 0; i < *nfr; i++) {
        if ((*fr)[i].event == f->event) { /* already there */
            free(f->u);
            f->u = NULL;
            return;
        }
    }
    if (*nfr == *cap)
        *fr = xrealloc(*fr, (*cap *= 2) * sizeof **fr);
    (*fr)[(*nfr)++] = *f;
    f->u = NULL;
}

static void frames_at_finish(frames_at *f, const event_options *o, double peak, frame **fr,
                             size_t *nfr, size_t *cap)
{
    for (int i = 0; i < o->nframes_pre; i++) {
        for (size_t k = 0; k < f->nrec; k++) {
            if (f->rec[k].lambda >= o->frames_pre[i] * peak) {
                if (f->rec[k].u) {
                    add_frame(fr, nfr, cap, &f->rec[k]);
                }
                break;
            }
        }
    }
    for (int i = 0; i < o->nframes_post; i++)
        if (f->have_post[i])
            add_frame(fr, nfr, cap, &f->post[i]);
    for (size_t k = 0; k < f->nrec; k++)
        free(f->rec[k].u);
    free(f->rec);
}

const char *event_stop_name(int stop)
{
    static const char *const name[] = {"running", "events", "collapse", "no-failure-possible",
                                       "post-peak", "strain", "error", "path-end"};
    return stop >= EVENT_STOP_RUNNING && stop <= EVENT_STOP_PATH_END ? name[stop] : "unknown";
}

/* Step 1 of the loop's set-up: the active bonds of every grain (x->gstart,
 * x->ginc), for grain fractures (Eq. 3) and the load-bearing paths. */
void loop_incidence(loop_ctx *x)
{
    const mech_system *m = x->m;
    size_t ng = m->ngrain, nb = m->nbond;
    x->gstart = xcalloc(ng + 1, sizeof *x->gstart);
    for (size_t k = 0; k < nb; k++) {
        if (!m->active[k])
            continue;
        x->gstart[m->ba[k] + 1]++;
        if (m->bb[k] >= 0)
            x->gstart[m->bb[k] + 1]++;
    }
    for (size_t g = 0; g < ng; g++)
        x->gstart[g + 1] += x->gstart[g];
    x->ginc = xcalloc(x->gstart[ng] ? x->gstart[ng] : 1, sizeof *x->ginc);
    size_t *fill = xcalloc(ng ? ng : 1, sizeof *fill);
    for (size_t k = 0; k < nb; k++) {
        if (!m->active[k])
            continue;
        x->ginc[x->gstart[m->ba[k]] + fill[m->ba[k]]++] = k;
        if (m->bb[k] >= 0)
            x->ginc[x->gstart[m->bb[k]] + fill[m->bb[k]]++] = k;
    }
    free(fill);
}


void loop_record_init(run_record *rr, const mech_system *m, const event_options *o)
{
    memset(rr, 0, sizeof *rr);
    rr->cap = 64;
    rr->frcap = 16;
    rr->ev = xmalloc(rr->cap * sizeof *rr->ev);
    rr->fr = xmalloc(rr->frcap * sizeof *rr->fr);
    memset(rr->fr, 0, sizeof *rr->fr); /* frame 0: undeformed, event 0 */
    rr->nfr = 1;
    rr->upeak = xcalloc(m->ndof ? m->ndof : 1, sizeof *rr->upeak);
    rr->ulast = xcalloc(m->ndof ? m->ndof : 1, sizeof *rr->ulast);
    rr->speak = xcalloc(m->nbond ? m->nbond : 1, sizeof *rr->speak);
    rr->slast = xcalloc(m->nbond ? m->nbond : 1, sizeof *rr->slast);
    if (o->frame_stiffness) {
        rr->kpeak = xcalloc(2 * m->nbond + 1, sizeof *rr->kpeak);
        rr->klast = xcalloc(2 * m->nbond + 1, sizeof *rr->klast);
    }
    rr->t_last_progress = rr->t_start = dem_seconds();
    frames_at_init(&rr->fa, o);
}

void loop_record_free(run_record *rr)
{
    for (size_t i = 0; i < rr->nfr; i++)
        free(rr->fr[i].u);
    free(rr->fr), free(rr->ev), free(rr->upeak), free(rr->ulast), free(rr->speak),
        free(rr->slast), free(rr->kpeak), free(rr->klast);
}

static void push_frame(run_record *rr, frame f)
{
    if (rr->nfr == rr->frcap)
        rr->fr = xrealloc(rr->fr, (rr->frcap *= 2) * sizeof *rr->fr);
    rr->fr[rr->nfr++] = f;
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
        return say(x, EXIT_COLLAPSE,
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
        return say(x, EXIT_COLLAPSE,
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
        return say(x, EXIT_DATA,
                   "check failed before event %zu: equilibrium %g (tol %g), residual %g "
                   "(tol %g)",
                   nev + 1, eq, eq_tol, resid, x->resid_limit);
    size_t bad = st->status_unresolved == unresolved0 ? side_mismatches(x) : 0;
    if (bad)
        return say(x, EXIT_DATA,
                   "check failed before event %zu: %zu bonds on the wrong side of "
                   "their normal law (tension / compression status)",
                   nev + 1, bad);
    return 0;
}

/* m->kn, m->ks into k (kn then ks; NULL: not kept). */
static void keep_stiffness(const mech_system *m, double *k)
{
    if (k) {
        memcpy(k, m->kn, m->nbond * sizeof *k);
        memcpy(k + m->nbond, m->ks, m->nbond * sizeof *k);
    }
}

/* Record event r (its number is returned): the event, the counts, the peak
 * and last states, and the frames due at it. */
long loop_record_event(loop_ctx *x, run_record *rr, const event_rec *r)
{
    mech_system *m = x->m;
    event_stats *st = x->st;
    if (rr->nev == rr->cap)
        rr->ev = xrealloc(rr->ev, (rr->cap *= 2) * sizeof *rr->ev);
    rr->ev[rr->nev++] = *r;
    st->events = (long)rr->nev;
    long e = (long)rr->nev;
    st->tensile += r->mode == MODE_TENSILE;
    st->shear += r->mode == MODE_SHEAR;
    st->grain += r->mode == MODE_GRAIN;
    st->contact += r->mode == MODE_CONTACT;
    loop_grain_motion(m, x->u, r->total ? 1.0 : r->lambda, e, st);
    /* the peak is a failure's (bond_mode_is_crack, the rule of records.c and
     * crack-stats): a contact or stability event is not one */
    int is_peak = bond_mode_is_crack(r->mode) &&
                  (!st->peak_event || r->lambda > st->peak_load_factor);
    if (is_peak) {
        st->peak_load_factor = r->lambda;
        st->peak_event = e;
        st->axial_strain_at_peak = r->eps_axial;
        st->motion_to_peak = st->motion_max;
        rr->peak_rec = *r;
        memcpy(rr->upeak, x->u, m->ndof * sizeof *rr->upeak);
        memcpy(rr->speak, m->state, m->nbond * sizeof *rr->speak);
        keep_stiffness(m, rr->kpeak);
    }
    memcpy(rr->ulast, x->u, m->ndof * sizeof *rr->ulast);
    memcpy(rr->slast, m->state, m->nbond * sizeof *rr->slast);
    keep_stiffness(m, rr->klast);
    rr->last_rec = *r;
    if (x->o->frames_every > 0 && e % x->o->frames_every == 0)
        push_frame(rr, make_frame(m, r, e, x->u, x->o->frame_stiffness));
    frames_at_event(&rr->fa, m, r, e, x->u, is_peak, st->peak_load_factor);
    return e;
}

/* The progress report (--progress, or a terminal), through the caller's
 * o->progress_fn (the library does not print). */
void loop_progress(loop_ctx *x, run_record *rr, long e, const event_rec *r)
{
    const event_options *o = x->o;
    const event_stats *st = x->st;
    char line[256];
    if (!o->progress_fn)
        return;
    if (o->progress == 1 && dem_seconds() - rr->t_last_progress > 0.5) {
        snprintf(line, sizeof line, "event %ld load factor %.6g peak %.6g   ", e, r->lambda,
                 st->peak_load_factor);
        o->progress_fn(o->progress_arg, line, EVENT_PROGRESS_REDRAW);
        rr->t_last_progress = dem_seconds();
    } else if (o->progress == 2 && dem_seconds() - rr->t_last_progress >= o->progress_seconds) {
        snprintf(line, sizeof line,
                 "progress: event %ld load factor %.9g peak %.9g at event %ld axial "
                 "strain %.6g seconds %.1f",
                 e, r->lambda, st->peak_load_factor, st->peak_event, r->eps_axial,
                 dem_seconds() - rr->t_start);
        o->progress_fn(o->progress_arg, line, EVENT_PROGRESS_LINE);
        rr->t_last_progress = dem_seconds();
    }
}

/* The load factor of the first failure (bond_mode_is_crack) over the peak's
 * (0: none). */
double loop_first_failure_fraction(const run_record *rr, const event_stats *st)
{
    for (size_t i = 0; i < rr->nev && st->peak_load_factor > 0; i++)
        if (bond_mode_is_crack(rr->ev[i].mode))
            return rr->ev[i].lambda / st->peak_load_factor;
    return 0;
}

/* The stop rules after event e: 1 stop (st->stop set), 2 the event limit
 * (the loop head stops), 0 go on. */
int loop_stop_rule(loop_ctx *x, run_record *rr, long e, const event_rec *r)
{
    const event_options *o = x->o;
    event_stats *st = x->st;
    /* the load stayed at or below F x peak for post_peak_window events */
    int below = o->until_post_peak > 0 && e > st->peak_event && st->peak_load_factor > 0 &&
                r->lambda <= o->until_post_peak * st->peak_load_factor;
    if (bond_mode_is_crack(r->mode)) /* only failures count (record_event's peak) */
        rr->below_peak = below ? rr->below_peak + 1 : 0;
    if (rr->below_peak > 0 && rr->below_peak >= o->post_peak_window) {
        st->stop = EVENT_STOP_POST_PEAK;
        return 1;
    }
    if (o->until_strain > 0 && r->eps_axial >= o->until_strain) {
        st->stop = EVENT_STOP_STRAIN;
        return 1;
    }
    if (o->max_events > 0 && e >= o->max_events)
        return 2;
    return 0;
}

/* Scratch of the load-path searches. */
typedef struct {
    char *seen;
    size_t *queue, *pbond;
    bearing_path_witness axial, lateral;
} bearing_scratch;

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
        return say(x, EXIT_DATA,
                   "check failed after event %ld: the load-bearing path found is not a chain of "
                   "bonds between the platens",
                   e);
    int lost_axial = !bearing_axial, lost_lateral = !bearing_lateral;
    if (lost_axial || lost_lateral) {
        x->st->stop = EVENT_STOP_COLLAPSE;
        return say(x, EXIT_COLLAPSE,
                   "specimen collapsed after event %ld: no load-bearing path between the %s "
                   "platens",
                   e, lost_axial ? "top and bottom" : "left and right");
    }
    return 0;
}

/* The peak and the last event always have a frame; then the --frames-at ones. */
void loop_final_frames(loop_ctx *x, run_record *rr)
{
    const mech_system *m = x->m;
    const event_stats *st = x->st;
    for (int which = 0; which < 2 && rr->nev; which++) {
        long want = which ? (long)rr->nev : st->peak_event;
        int have = 0;
        for (size_t i = 0; i < rr->nfr; i++)
            have |= rr->fr[i].event == want;
        if (have)
            continue;
        const double *k = which ? rr->klast : rr->kpeak;
        push_frame(rr, which ? make_frame_state(m, &rr->last_rec, want, rr->ulast, rr->slast, k,
                                                k ? k + m->nbond : NULL)
                            : make_frame_state(m, &rr->peak_rec, want, rr->upeak, rr->speak, k,
                                               k ? k + m->nbond : NULL));
    }
    frames_at_finish(&rr->fa, x->o, st->peak_load_factor, &rr->fr, &rr->nfr, &rr->frcap);
}

static dem_status events_run_affine(mech_system *m, const event_options *o, dem_stream *out,
                                    event_stats *st, char *msg, size_t msglen);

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
 * below lambda_min.  *stop is loop_stop_rule's verdict on the stability event.
 * 0 or a status with the message. */
static int stability_step(loop_ctx *x, run_record *rr, stability_system *s, double lambda_min,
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
    if ((long)rr->nev % o->stability_every != 0) {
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
    stresses(m, x->u, mu, &r);
    long e = loop_record_event(x, rr, &r);
    st->stability_events++;
    loop_progress(x, rr, e, &r);
    *stop = loop_stop_rule(x, rr, e, &r);
    *cap = mu;
    int kind;
    size_t id;
    if (o->stability_next == EVENT_STABILITY_NEXT_MODE &&
        stability_mode_failure(s, m, x->u, mu, x->gstart, x->ginc, x->lam_g, &kind, &id,
                               pick_mode)) /* else the element nearest failure */
        *pick = (candidate){mu, kind, id};
    return 0;
}

dem_status events_run(mech_system *m, const event_options *o, dem_stream *out, event_stats *st,
                      char *msg, size_t msglen)
{
    if (o->geometry == EVENT_GEOMETRY_UPDATED) /* the incremental loop (lib/large.c) */
        return events_run_updated(m, o, out, st, msg, msglen);
    if (m->Fc || o->path) /* non-proportional loading */
        return events_run_affine(m, o, out, st, msg, msglen);
    memset(st, 0, sizeof *st);
    st->stability_min_mu = st->stability_last_mu = INFINITY;
    stability_system stab;
    memset(&stab, 0, sizeof stab);
    loop_ctx x = {.m = m, .o = o, .st = st, .msg = msg, .msglen = msglen};
    /* the correction solve after factor updates (not with --exact: its
     * reference is a full solve with a fresh factor every event) */
    m->correction_tol = o->exact || o->full_solve ? 0 : o->residual_tol;
    size_t ng = m->ngrain, nb = m->nbond, ng1 = ng ? ng : 1;
    x.u = xcalloc(m->ndof ? m->ndof : 1, sizeof *x.u);
    x.lam_b = xcalloc(nb ? nb : 1, sizeof *x.lam_b);
    x.lam_g = xcalloc(ng1, sizeof *x.lam_g);
    loop_incidence(&x);
    frictional_init(&x);
    double *fmax = xcalloc(ng1, sizeof *fmax);
    int64_t *fbond = xcalloc(ng1, sizeof *fbond);
    bearing_scratch ps = {.seen = xcalloc(ng1, 1),
                       .queue = xcalloc(ng1, sizeof *ps.queue),
                       .pbond = xcalloc(ng1, sizeof *ps.pbond),
                       .axial = {.bond = xcalloc(ng + 2, sizeof(size_t))},
                       .lateral = {.bond = xcalloc(ng + 2, sizeof(size_t))}};
    run_record rr;
    loop_record_init(&rr, m, o);
    int status = 0;
    x.updates_at_refactor = m->updates;
    st->stop = EVENT_STOP_RUNNING;
    candidate *batch = NULL;
    size_t batch_cap = 0;

    for (;;) {
        if (o->max_events > 0 && (long)rr.nev >= o->max_events) {
            st->stop = EVENT_STOP_EVENTS;
            break;
        }
        /* Step 3: unit load solve, with a consistent status */
        double resid;
        long unresolved0 = st->status_unresolved;
        if (o->exact && rr.nev > 0)
            mech_factor_invalidate(m);
        if ((status = solve(&x, &resid)) ||
            (status = m->mat.model == BOND_MODEL_FRICTIONAL ? frictional_status(&x, &resid)
                                                            : consistent_status(&x, &resid))) {
            if (status == EXIT_COLLAPSE && st->stop != EVENT_STOP_COLLAPSE) {
                /* a factorization found a zero pivot */
                st->stop = EVENT_STOP_COLLAPSE;
                size_t order;
                long minor = mech_factor_minor(m, &order);
                say(&x, EXIT_COLLAPSE,
                    "the specimen can no longer carry load: K not positive definite at event "
                    "%zu (CHOLMOD minor %ld of %zu: a zero pivot; every event so far written)",
                    rr.nev, minor, order);
            }
            break;
        }
        if ((status = collapse_checks(&x, rr.nev, resid, unresolved0)))
            break;
        /* Step 4: the next failure (with --batch-tol: every element near it) */
        double t0 = dem_seconds(), lambda_min;
        int found = search(&x, &lambda_min, fmax, fbond);
        size_t nbatch = found ? batch_collect(&x, lambda_min, &batch, &batch_cap) : 0;
        st->t_search += dem_seconds() - t0;
        if (!found) {
            st->stop = EVENT_STOP_NO_FAILURE;
            say(&x, 0, "no element can fail under this load pattern");
            break;
        }
        st->batches++;
        int stop = 0;
        double cap; /* the stability limit of this damage state */
        int pick_mode; /* --stability-next mode: the element the buckling mode fails */
        status = stability_step(&x, &rr, o->stability_every > 0 ? &stab : NULL, lambda_min, &cap,
                                &stop, batch, &pick_mode);
        if (pick_mode)
            nbatch = 1;
        for (size_t bi = 0; bi < nbatch && !stop && !status; bi++) {
            const candidate *c = batch + bi;
            /* a bond broken by a grain fracture earlier in this batch */
            if (c->kind == 0 && !bond_checked(&m->mat, m->state[c->id]))
                continue;
            event_rec r;
            element_rec(&x, c->kind, c->id, fbond, &r);
            if (r.lambda > cap)
                r.lambda = cap;
            if (pick_mode)
                r.mode = pick_mode;
            loop_kinematics(m, x.u, r.lambda, &r);
            stresses(m, x.u, r.lambda, &r);
            long e = loop_record_event(&x, &rr, &r);
            loop_overlap_stat(&x, r.lambda);
            loop_progress(&x, &rr, e, &r);
            stop = loop_stop_rule(&x, &rr, e, &r);
            if (!stop)
                status = loop_degrade(&x, &r); /* Step 5: loop_degrade */
        }
        if (status || stop == 1)
            break;
        if (stop == 2)
            continue;
        if ((status = check_bearing_paths(&x, (long)rr.nev, &ps)))
            break;
    }
    if (status && status != EXIT_COLLAPSE)
        st->stop = EVENT_STOP_ERROR;
    if (o->progress == 1 && rr.nev && o->progress_fn)
        o->progress_fn(o->progress_arg, "", EVENT_PROGRESS_END);
    loop_final_frames(&x, &rr);
    st->events = (long)rr.nev;
    st->first_failure_load_fraction = loop_first_failure_fraction(&rr, st);
    loop_write_output(&x, out, rr.ev, rr.nev, rr.fr, rr.nfr);
    loop_record_free(&rr);
    st->t_stability = stab.seconds;
    stability_free(&stab, m);
    free(ps.queue), free(ps.seen), free(ps.pbond), free(ps.axial.bond), free(ps.lateral.bond);
    free(fbond), free(fmax);
    for (size_t k = 0; k < nb; k++)
        st->contacts += m->active[k] && m->state[k] == BOND_CONTACT;
    free(x.u), free(x.lam_b), free(x.lam_g), free(x.gstart), free(x.ginc), free(batch);
    free(x.gap0), free(x.chg), free(x.chg_kn), free(x.chg_ks), free(x.chg_side);
    free(x.cand), free(x.slip_d), free(x.slip_x), free(x.slip_pass);
    return status;
}

void events_print_stats(FILE *f, const event_stats *es, const mech_system *m, int check,
                        double seconds_build, double seconds_factor_loop)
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
    if (m->mat.model == BOND_MODEL_FRICTIONAL) { /* the paper's model: its stats unchanged */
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
    stat_fint(f, "frames", es->frames);
    stat_fint(f, "dofs", (long long)m->ndof);
    stat_fint(f, "pin_rounds", m->pin_rounds);
    stat_fstr(f, "ordering", m->analyze_ordering == CHOLMOD_AMD     ? "amd"
                         : m->analyze_ordering == CHOLMOD_METIS ? "metis"
                         : m->analyze_ordering == CHOLMOD_NESDIS ? "nesdis"
                                                               : "other");
    stat_fdouble(f, "factor_nnz", m->analyze_lnz);
    stat_fdouble(f, "factor_flops", m->analyze_flops);
    stat_fdouble(f, "seconds_analyze", m->t_analyze);
    stat_fdouble(f, "seconds_first_factor", m->t_first_factor);
    stat_fstr(f, "stop", event_stop_name(es->stop));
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
        stat_fint(f, "contacts_formed", es->contacts_formed);
        stat_fint(f, "cascade_events", es->cascade_events);
        stat_fint(f, "increments", es->increments);
        stat_fint(f, "instability_events", es->instability_events);
        stat_fdouble(f, "instability_max_grain_share", es->instability_max_grain_share);
        stat_fdouble(f, "energy_released", es->energy_released);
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

/* ==== Non-proportional loading (docs/MODEL-mechanics.md, "Non-proportional
 * loading"): the load is F_c + lambda F, a held part and a ramped one; the
 * displacement u_c + lambda u with u_c = K^-1 F_c and u = K^-1 F from one
 * factorization.  Every step is a linear analysis of the damaged specimen
 * from lambda = 0 (the saw-tooth of the sequentially linear model: the
 * ramped part is released after a failure, the held part stays): elements
 * that fail under the held part alone go first, one per event at lambda 0
 * in the order of their proportional factor under F_c (the most overloaded
 * first); then the smallest lambda >= 0 at which an element reaches its
 * envelope (bond_load_factor_affine, grain_load_factor_affine) or a
 * side-dependent bond's dn crosses 0 (a MODE_CONTACT event: its side flips,
 * the trace goes on from that lambda). ==== */

typedef struct {
    double *uc;       /* K^-1 F_c */
    double *ut;       /* the total displacement of the event being recorded */
    double *lam_s;    /* per bond: lambda of its dn = 0 crossing (side-dependent bonds) */
    double lo;        /* the trace's lower end: 0 at a restart, else the last crossing */
    long crossings;   /* contact events in this trace (capped) */
    int no_crossings; /* the cap was hit: crossings ignored until the restart */
    /* the bonds flipped by this trace's contact events and their sides at
     * its start (flip_back puts them back before the restart's solve) */
    size_t *flipped, nflipped;
    unsigned char *side0, *in_flipped;
    /* the stages (a path file, or one stage of the stream's loading) */
    const stress_path *path;
    size_t stage;
    long stage_failures;
    double stage_peak;   /* a path's stop rule --until-post-peak: the stage's own peak */
    long stage_peak_event, stage_below;
    /* the end of every stage reached (the stages section of a path run) */
    struct stage_end {
        long stage, line, event;
        double sa, sl, ea, el;
    } *ends;
    size_t nends, ends_cap;
} affine_ctx;

/* The stop rules of a path run: those of loop_stop_rule with --until-post-peak
 * against the stage's own peak of load factor (the load factor starts
 * from 0 in every stage). */
static int affine_stop_rule(loop_ctx *x, affine_ctx *a, run_record *rr, long e,
                            const event_rec *r)
{
    if (!a->path)
        return loop_stop_rule(x, rr, e, r);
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
    int stop = loop_stop_rule(x, rr, e, r);
    x->o = o;
    return stop;
}

/* A contact-event cap per trace: a bond may cross back after others flip,
 * but not without end. */
#define EVENT_CROSSINGS_PER_BOND 4

/* solve() for the pair F, F_c: the same refactorization policy, residual
 * acceptance (tolerance or rounding floor, each right-hand side against
 * its own norm), refactorization on drift and iterative refinement. */
static int solve_pair(loop_ctx *x, affine_ctx *a, double *resid)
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
            if ((st = refactor(x)) ||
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
        return say(x, EXIT_SINGULAR,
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
static void note_flip(affine_ctx *a, const mech_system *m, size_t k)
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
static int flip_back(loop_ctx *x, affine_ctx *a)
{
    mech_system *m = x->m;
    int st = 0;
    for (size_t i = 0; i < a->nflipped; i++) {
        size_t k = a->flipped[i];
        a->in_flipped[k] = 0;
        if (!st && m->active[k] && bond_side_dependent(&m->mat, m->state[k]) &&
            m->tension_side[k] != a->side0[k])
            st = set_side(x, k, a->side0[k]);
    }
    a->nflipped = 0;
    return st;
}

static int resolve_pair(loop_ctx *x, void *a, double *resid)
{
    return solve_pair(x, a, resid);
}

/* The side of a side-dependent bond at a restart (lambda = 0): the sign of
 * its dn under the held part, a tie (dn_c = 0, e.g. nothing held yet) by
 * the sign under the ramped part, as the proportional consistent_status.
 * Flips are the release of the ramped part, not events.  (The frictional
 * slip statuses of the frictional model, when they exist, are made
 * consistent here and have their crossings found in affine_search.) */
static int consistent_status_affine(loop_ctx *x, affine_ctx *a, double *resid)
{
    return settle_sides(x, a->uc, resolve_pair, a, resid);
}

/* --check: side-dependent bonds whose side disagrees with dn at lambda 0
 * (the tie dn_c = 0 by the ramped part), after consistent_status_affine. */
static size_t side_mismatches_affine(const loop_ctx *x, const affine_ctx *a)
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
static void affine_search(loop_ctx *x, affine_ctx *a, int64_t *fbond, double *fmaxc,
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
static void affine_element_rec(loop_ctx *x, affine_ctx *a, int kind, size_t id,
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
    r->sigma_axial = m->held_axial + lambda * m->ramp_axial / m->box_width;
    r->sigma_lateral = m->held_lateral + lambda * m->ramp_lateral / m->box_width;
}

/* The held stresses and ramp of stage i, and its end in load factor
 * (INFINITY: none).  0, or EXIT_DATA for a target behind the start. */
static int stage_begin(loop_ctx *x, affine_ctx *a, double sa, double sl, double *lam_end)
{
    mech_system *m = x->m;
    *lam_end = INFINITY;
    a->stage_failures = 0;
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
            return say(x, EXIT_DATA,
                       "%s:%ld: non-monotone target: %s stress %g is not %s the stage's start "
                       "%g (reached after the failures of the stage before)",
                       a->path->source, g->line, g->kind == STAGE_HYDROSTATIC ? "mean" : "the",
                       g->target, rate > 0 ? "above" : "below", from);
    }
    return 0;
}

static dem_status events_run_affine(mech_system *m, const event_options *o, dem_stream *out,
                                    event_stats *st, char *msg, size_t msglen)
{
    memset(st, 0, sizeof *st);
    st->affine = 1;
    loop_ctx x = {.m = m, .o = o, .st = st, .msg = msg, .msglen = msglen};
    m->correction_tol = o->exact || o->full_solve ? 0 : o->residual_tol;
    size_t ng = m->ngrain, nb = m->nbond, ng1 = ng ? ng : 1, nd1 = m->ndof ? m->ndof : 1;
    double *uv = xcalloc(nd1, sizeof *uv);
    x.u = uv;
    x.lam_b = xcalloc(nb ? nb : 1, sizeof *x.lam_b);
    x.lam_g = xcalloc(ng1, sizeof *x.lam_g);
    loop_incidence(&x);
    affine_ctx a = {.uc = xcalloc(nd1, sizeof(double)),
                    .ut = xcalloc(nd1, sizeof(double)),
                    .lam_s = xcalloc(nb ? nb : 1, sizeof(double)),
                    .flipped = xcalloc(nb ? nb : 1, sizeof(size_t)),
                    .side0 = xcalloc(nb ? nb : 1, 1),
                    .in_flipped = xcalloc(nb ? nb : 1, 1),
                    .path = o->path};
    double *fmaxc = xcalloc(ng1, sizeof *fmaxc);
    int64_t *fbond = xcalloc(ng1, sizeof *fbond), *fbondc = xcalloc(ng1, sizeof *fbondc);
    bearing_scratch ps = {.seen = xcalloc(ng1, 1),
                       .queue = xcalloc(ng1, sizeof *ps.queue),
                       .pbond = xcalloc(ng1, sizeof *ps.pbond),
                       .axial = {.bond = xcalloc(ng + 2, sizeof(size_t))},
                       .lateral = {.bond = xcalloc(ng + 2, sizeof(size_t))}};
    run_record rr;
    loop_record_init(&rr, m, o);
    int status = 0, new_stage = 1;
    x.updates_at_refactor = m->updates;
    st->stop = EVENT_STOP_RUNNING;
    candidate *batch = NULL;
    size_t batch_cap = 0;
    double lam_end = INFINITY;
    long cross_cap = EVENT_CROSSINGS_PER_BOND * (long)nb + 64;
    if (o->path && !mech_loading_both_platens(m->loading))
        status = say(&x, EXIT_USAGE,
                     "--path needs both platens free (a stream assembled with --loading "
                     "biaxial, hydrostatic or confined, not %s)",
                     mech_loading_name(m->loading));
    else
        status = stage_begin(&x, &a, o->path ? o->path->start_axial : 0,
                             o->path ? o->path->start_lateral : 0, &lam_end);

    while (!status) {
        if (o->max_events > 0 && (long)rr.nev >= o->max_events) {
            st->stop = EVENT_STOP_EVENTS;
            break;
        }
        /* a restart at lambda = 0: solve both, sides consistent with the held part */
        double resid;
        long unresolved0 = st->status_unresolved;
        if (o->exact && rr.nev > 0)
            mech_factor_invalidate(m);
        a.lo = 0;
        a.crossings = 0;
        a.no_crossings = 0;
        if ((status = flip_back(&x, &a)) || (status = solve_pair(&x, &a, &resid)) ||
            (status = consistent_status_affine(&x, &a, &resid))) {
            if (status == EXIT_COLLAPSE) {
                st->stop = EVENT_STOP_COLLAPSE;
                size_t order;
                long minor = mech_factor_minor(m, &order);
                say(&x, EXIT_COLLAPSE,
                    "the specimen can no longer carry load: K not positive definite at event "
                    "%zu (CHOLMOD minor %ld of %zu: a zero pivot; every event so far written)",
                    rr.nev, minor, order);
            }
            break;
        }
        if (new_stage && rr.nev > 0) { /* the compliance of a new ramp against its own start */
            double c0 = 0;
            for (size_t j = 0; j < m->ndof; j++)
                c0 += m->F[j] * x.u[j];
            x.compliance0 = c0;
        }
        new_stage = 0;
        /* the shared checks without --check's side test (the sides here are
         * those at lambda = 0: side_mismatches_affine) */
        event_options onc = *o;
        onc.check = 0;
        x.o = &onc;
        status = collapse_checks(&x, rr.nev, resid, unresolved0);
        x.o = o;
        if (status)
            break;
        if (o->check) {
            double eq = mech_equilibrium(m, x.u);
            if (eq > st->max_imbalance)
                st->max_imbalance = eq;
            double eq_tol = fmax(x.resid_limit, EVENT_CHECK_EQUILIBRIUM);
            size_t bad = st->status_unresolved == unresolved0 ? side_mismatches_affine(&x, &a) : 0;
            if (eq > eq_tol || resid > x.resid_limit || bad) {
                status = say(&x, EXIT_DATA,
                             "check failed before event %zu: equilibrium %g (tol %g), residual "
                             "%g (tol %g), %zu bonds on the wrong side of their normal law at "
                             "lambda 0", rr.nev + 1, eq, eq_tol, resid, x.resid_limit, bad);
                break;
            }
        }
        double pinc = m->Fcnorm > 0 ? mech_pin_force_rhs(m, m->Fc, a.uc) : 0;
        if (pinc > st->max_pin_force)
            st->max_pin_force = pinc;
        if (pinc > EVENT_PIN_FORCE_TOL) {
            st->stop = EVENT_STOP_COLLAPSE;
            status = say(&x, EXIT_COLLAPSE,
                         "no load-bearing path: the held load is carried by a rigid mode (pin force %g)",
                         pinc);
            break;
        }
        if (o->check && m->Fcnorm > 0) {
            double eq = mech_equilibrium_rhs(m, m->Fc, a.uc);
            if (eq > st->max_imbalance)
                st->max_imbalance = eq;
            double eq_tol = fmax(x.resid_limit, EVENT_CHECK_EQUILIBRIUM);
            if (eq > eq_tol) {
                status = say(&x, EXIT_DATA,
                             "check failed before event %zu: equilibrium of the held part %g "
                             "(tol %g)", rr.nev + 1, eq, eq_tol);
                break;
            }
        }
        /* the trace: crossings, then a failure (or the stage's end) */
        int stop = 0, failed = 0, stage_done = 0;
        double lam_done = 0;
        while (!stop && !status && !failed && !stage_done) {
            double t0 = dem_seconds(), lam_f, lam_x;
            size_t kx, cid;
            int ckind;
            affine_search(&x, &a, fbond, fmaxc, fbondc, &lam_f, &lam_x, &kx, &ckind, &cid);
            st->t_search += dem_seconds() - t0;
            if (ckind < 0 && fmin(lam_f, lam_x) > lam_end) { /* the stage's target */
                stage_done = 1;
                lam_done = lam_end;
                break;
            }
            if (ckind < 0 && lam_x < lam_f) { /* a contact event: the side flips */
                event_rec r;
                affine_element_rec(&x, &a, 2, kx, fbond, lam_x, &r);
                x.u = a.ut;
                long e = loop_record_event(&x, &rr, &r);
                x.u = uv;
                loop_progress(&x, &rr, e, &r);
                stop = affine_stop_rule(&x, &a, &rr, e, &r);
                if (stop)
                    break;
                note_flip(&a, m, kx);
                m->tension_side[kx] = !m->tension_side[kx];
                double kn, ks;
                bond_stiffness_n(&m->mat, m->state[kx], m->tension_side[kx],
                                 m->shear_failures[kx], m->kn0[kx], m->ks0[kx], &kn, &ks);
                if ((status = mech_set_spring(m, kx, kn, ks, !o->exact, msg, msglen)) ||
                    (status = solve_pair(&x, &a, &resid)))
                    break;
                a.lo = lam_x;
                if (++a.crossings > cross_cap) {
                    st->status_unresolved++;
                    a.no_crossings = 1;
                }
                continue;
            }
            if (ckind < 0 && !isfinite(lam_f)) {
                st->stop = EVENT_STOP_NO_FAILURE;
                say(&x, 0, "no element can fail under this load pattern");
                stop = 1;
                break;
            }
            /* failures: the cascade at lambda 0 one at a time, else as the
             * proportional loop (one element, or a --batch-tol batch) */
            size_t nbatch;
            if (ckind >= 0) {
                if (!batch_cap)
                    batch = xrealloc(batch, (batch_cap = 16) * sizeof *batch);
                batch[0] = (candidate){0, ckind, cid};
                nbatch = 1;
                st->cascade++;
            } else
                nbatch = batch_collect(&x, lam_f, &batch, &batch_cap);
            st->batches++;
            for (size_t bi = 0; bi < nbatch && !stop && !status; bi++) {
                const candidate *c = batch + bi;
                if (c->kind == 0 && !bond_checked(&m->mat, m->state[c->id]))
                    continue;
                event_rec r;
                affine_element_rec(&x, &a, c->kind, c->id, ckind >= 0 ? fbondc : fbond,
                                   c->lambda, &r);
                x.u = a.ut;
                long e = loop_record_event(&x, &rr, &r);
                loop_progress(&x, &rr, e, &r);
                stop = affine_stop_rule(&x, &a, &rr, e, &r);
                if (!stop)
                    status = loop_degrade(&x, &r);
                x.u = uv;
                lam_done = r.lambda;
                a.stage_failures++;
            }
            failed = 1;
        }
        if (status || stop == 1)
            break;
        if (stop == 2)
            continue;
        if (failed && (status = check_bearing_paths(&x, (long)rr.nev, &ps)))
            break;
        const path_stage *g = a.path ? a.path->stage + a.stage : NULL;
        if (g && g->until == UNTIL_FAILURES && a.stage_failures >= (long)g->target)
            stage_done = 1;
        if (stage_done) { /* the next stage starts from this one's end */
            st->stages++;
            double sa = m->held_axial + lam_done * m->ramp_axial / m->box_width;
            double sl = m->held_lateral + lam_done * m->ramp_lateral / m->box_width;
            if (a.nends == a.ends_cap)
                a.ends = xrealloc(a.ends, (a.ends_cap = 2 * a.ends_cap + 8) * sizeof *a.ends);
            event_rec er;
            for (size_t j = 0; j < m->ndof; j++)
                a.ut[j] = a.uc[j] + lam_done * x.u[j];
            loop_kinematics(m, a.ut, 1.0, &er);
            a.ends[a.nends++] = (struct stage_end){(long)a.stage + 1,
                                                   a.path ? a.path->stage[a.stage].line : 0,
                                                   (long)rr.nev, sa, sl, er.eps_axial,
                                                   er.eps_lateral};
            if (!a.path || ++a.stage >= a.path->n) {
                st->stop = EVENT_STOP_PATH_END;
                break;
            }
            if ((status = stage_begin(&x, &a, sa, sl, &lam_end)))
                break;
            new_stage = 1;
        }
    }
    if (status && status != EXIT_COLLAPSE)
        st->stop = EVENT_STOP_ERROR;
    if (o->progress == 1 && rr.nev && o->progress_fn)
        o->progress_fn(o->progress_arg, "", EVENT_PROGRESS_END);
    loop_final_frames(&x, &rr);
    st->events = (long)rr.nev;
    st->first_failure_load_fraction = loop_first_failure_fraction(&rr, st);
    loop_write_output(&x, out, rr.ev, rr.nev, rr.fr, rr.nfr);
    if (o->path) { /* where each stage ended: the states between the events */
        dem_section *sg = dem_new_section(out, "stages",
                                          "stage:i line:i event:i axial_stress:f lateral_stress:f "
                                          "axial_strain:f lateral_strain:f",
                                          a.nends);
        for (size_t i = 0; i < a.nends; i++) {
            DEM_I(sg, i, 0) = a.ends[i].stage;
            DEM_I(sg, i, 1) = a.ends[i].line;
            DEM_I(sg, i, 2) = a.ends[i].event;
            DEM_F(sg, i, 3) = a.ends[i].sa;
            DEM_F(sg, i, 4) = a.ends[i].sl;
            DEM_F(sg, i, 5) = a.ends[i].ea;
            DEM_F(sg, i, 6) = a.ends[i].el;
        }
    }
    free(a.ends);
    loop_record_free(&rr);
    free(ps.queue), free(ps.seen), free(ps.pbond), free(ps.axial.bond), free(ps.lateral.bond);
    free(fbond), free(fbondc), free(fmaxc);
    free(a.uc), free(a.ut), free(a.lam_s), free(a.flipped), free(a.side0), free(a.in_flipped);
    free(uv), free(x.lam_b), free(x.lam_g), free(x.gstart), free(x.ginc), free(batch);
    return status;
}
