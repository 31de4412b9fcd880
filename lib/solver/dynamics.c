/* SPDX-License-Identifier: GPL-2.0-or-later */
/* FIRE 2.0 and Cundall's local damping on a caller's force and masses
 * (dynamics.h): the damped motion that ends at rest at an equilibrium. */
#include "dynamics.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "util.h"

const char *dyn_reason_name(int reason)
{
    static const char *const name[] = {"converged", "stalled", "stuck",
                                       "non-finite", "callback", "capped"};
    return reason >= 0 && reason <= DYN_CAPPED ? name[reason] : "none";
}

void dyn_defaults(dyn_params *q, int scheme)
{
    *q = (dyn_params){.scheme = scheme, .tol = 1e-5, .dt = 1, .damping = 0.7,
                      .dt_max = 10, .dt_min = 0.02, .n_delay = 20, .n_neg_max = 2000,
                      .f_inc = 1.1, .f_dec = 0.5, .alpha0 = 0.25, .f_alpha = 0.99,
                      .stall = 0, .max_steps = 0};
}

typedef struct {
    const dyn_problem *p;
    const dyn_params *q;
    dyn_result *r;
    double *v, *f;
    double best;      /* the best measure so far */
    long best_step;   /* ... the step it last fell by 1 % */
} dyn_state;

static double kinetic(const dyn_problem *p, const double *v)
{
    double e = 0;
    for (size_t j = 0; j < p->n; j++)
        if (p->mass[j] > 0)
            e += 0.5 * p->mass[j] * v[j] * v[j];
    return e;
}

/* The force at p->x and the end tests; -1 to go on, else the reason. */
static int evaluate(dyn_state *s, long step)
{
    const dyn_problem *p = s->p;
    dyn_result *r = s->r;
    int c = p->force(p->ctx, p->x, s->f);
    r->evals++;
    if (c) {
        r->code = c;
        return DYN_CALLBACK;
    }
    for (size_t j = 0; j < p->n; j++)
        if (!isfinite(s->f[j]) || !isfinite(p->x[j]))
            return DYN_NONFINITE;
    r->measure = p->measure(p->ctx, p->x, s->f);
    if (!isfinite(r->measure))
        return DYN_NONFINITE;
    double ke = kinetic(p, s->v);
    if (ke > r->ke_max)
        r->ke_max = ke;
    if (r->measure <= s->q->tol && ke <= s->q->tol * r->ke_max)
        return DYN_CONVERGED;
    if (r->measure < 0.99 * s->best)
        s->best = r->measure, s->best_step = step;
    if (s->q->stall > 0 && step - s->best_step >= s->q->stall)
        return DYN_STALLED;
    if (s->q->max_steps > 0 && step >= s->q->max_steps)
        return DYN_CAPPED;
    return -1;
}

/* One step of Cundall's local damping: v += dt (f - c |f| sign v) / m. */
static void damping_step(dyn_state *s)
{
    const dyn_problem *p = s->p;
    double c = s->q->damping, dt = s->q->dt;
    for (size_t j = 0; j < p->n; j++) {
        if (!(p->mass[j] > 0))
            continue;
        double f = s->f[j], v = s->v[j];
        f -= c * fabs(f) * (v > 0 ? 1 : v < 0 ? -1 : 0);
        s->v[j] += dt * f / p->mass[j];
        p->x[j] += dt * s->v[j];
    }
}

/* FIRE 2.0's state between steps. */
typedef struct {
    double dt, alpha;
    long npos, nneg;
} fire_state;

/* One step of FIRE 2.0 (Algorithm 2, semi-implicit Euler).  0, or
 * DYN_STUCK after n_neg_max uphill steps in a row. */
static int fire_step(dyn_state *s, fire_state *fs, long step)
{
    const dyn_problem *p = s->p;
    const dyn_params *q = s->q;
    size_t n = p->n;
    double P = 0;
    for (size_t j = 0; j < n; j++)
        if (p->mass[j] > 0)
            P += s->f[j] * s->v[j];
    if (P > 0) {
        fs->npos++, fs->nneg = 0;
        if (fs->npos > q->n_delay) {
            fs->dt = fmin(fs->dt * q->f_inc, q->dt_max * q->dt);
            fs->alpha *= q->f_alpha;
        }
    } else {
        fs->npos = 0;
        if (++fs->nneg > q->n_neg_max)
            return DYN_STUCK;
        if (step >= q->n_delay) { /* the initial delay: no change of dt in the first steps */
            fs->dt = fmax(fs->dt * q->f_dec, q->dt_min * q->dt);
            fs->alpha = q->alpha0;
        }
        for (size_t j = 0; j < n; j++) /* back half a step, at rest */
            if (p->mass[j] > 0)
                p->x[j] -= 0.5 * fs->dt * s->v[j], s->v[j] = 0;
    }
    double vn = 0, fn = 0; /* |sqrt(M) v|, |M^-1/2 f| */
    for (size_t j = 0; j < n; j++) {
        if (!(p->mass[j] > 0))
            continue;
        s->v[j] += fs->dt * s->f[j] / p->mass[j];
        vn += p->mass[j] * s->v[j] * s->v[j];
        fn += s->f[j] * s->f[j] / p->mass[j];
    }
    double mix = fn > 0 ? fs->alpha * sqrt(vn / fn) : 0;
    for (size_t j = 0; j < n; j++) {
        if (!(p->mass[j] > 0))
            continue;
        s->v[j] = (1 - fs->alpha) * s->v[j] + mix * s->f[j] / p->mass[j];
        p->x[j] += fs->dt * s->v[j];
    }
    return 0;
}

int dyn_run(const dyn_problem *p, const dyn_params *q, dyn_result *r)
{
    size_t n1 = p->n ? p->n : 1;
    dyn_state s = {.p = p, .q = q, .r = r, .best = INFINITY, .best_step = 0};
    memset(r, 0, sizeof *r);
    s.v = xcalloc(n1, sizeof *s.v);
    s.f = xcalloc(n1, sizeof *s.f);
    fire_state fs = {.dt = q->dt, .alpha = q->alpha0};
    long step = 0;
    int why;
    while ((why = evaluate(&s, step)) < 0) {
        if (q->scheme == DYN_FIRE) {
            if ((why = fire_step(&s, &fs, step)))
                break;
        } else {
            damping_step(&s);
        }
        step++;
    }
    r->steps = step;
    r->reason = why;
    free(s.v);
    free(s.f);
    return why;
}
