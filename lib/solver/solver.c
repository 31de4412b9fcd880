/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The restoration's parameters, their defaults and header keys, and its
 * convergence reasons (solver.h).  The defaults are the values the
 * updated loop was developed and measured with (docs/MODEL-large.md). */
#include "solver.h"

#include <stdio.h>
#include <string.h>

void solver_defaults(solver_params *p)
{
    *p = (solver_params){.step_fraction = 0.05,
                         .plain_iter = 30,
                         .max_iter = 1000,
                         .halvings = 3,
                         .flips = 2,
                         .relax_steps = 20000,
                         .relax_damping = 0.7,
                         .relax_rounds = 3,
                         .stall = 60,
                         .accept = 1e-5,
                         .slow = 0.5,
                         .refresh_iter = 8,
                         .lu_halvings = 12,
                         .lu_stall = 10,
                         .lu_retry = 8,
                         .lu_tries = 8,
                         .contact_margin = 0.3,
                         .moved = 0.1,
                         .beyond = 1e-9};
}

const char *solver_reason_name(int reason)
{
    static const char *const name[] = {"converged", "relaxed", "accepted", "failed"};
    return reason >= 0 && reason < SOLVER_NREASONS ? name[reason] : "none";
}

#define K(field, kind, name) {name, kind, offsetof(solver_params, field)}
const solver_knob solver_knobs[] = {
    K(step_fraction, 0, "step_fraction"), K(plain_iter, 1, "plain_iter"),
    K(max_iter, 1, "max_iter"),           K(halvings, 1, "halvings"),
    K(flips, 1, "flips"),                 K(relax_steps, 2, "relax_steps"),
    K(relax_damping, 0, "relax_damping"), K(relax_rounds, 1, "relax_rounds"),
    K(stall, 1, "stall"),                 K(accept, 0, "accept"),
    K(slow, 0, "slow"),                   K(refresh_iter, 1, "refresh_iter"),
    K(lu_halvings, 1, "lu_halvings"),     K(lu_stall, 1, "lu_stall"),
    K(lu_retry, 1, "lu_retry"),           K(lu_tries, 1, "lu_tries"),
    K(contact_margin, 0, "contact_margin"), K(moved, 0, "moved"),
    K(beyond, 0, "beyond"),
};
#undef K
const size_t solver_nknobs = sizeof solver_knobs / sizeof *solver_knobs;

/* Does knob k of p differ from its default in d? */
static int differs(const solver_knob *k, const solver_params *p, const solver_params *d)
{
    const char *a = (const char *)p + k->offset, *b = (const char *)d + k->offset;
    size_t n = k->kind == 0 ? sizeof(double) : k->kind == 1 ? sizeof(int) : sizeof(long);
    return memcmp(a, b, n) != 0;
}

int solver_is_default(const solver_params *p)
{
    solver_params d;
    solver_defaults(&d);
    for (size_t i = 0; i < solver_nknobs; i++)
        if (differs(solver_knobs + i, p, &d))
            return 0;
    return 1;
}

void solver_header(dem_stream *s, const solver_params *p)
{
    solver_params d;
    solver_defaults(&d);
    for (size_t i = 0; i < solver_nknobs; i++) {
        const solver_knob *k = solver_knobs + i;
        const char *a = (const char *)p + k->offset;
        if (!differs(k, p, &d))
            continue;
        char key[64];
        snprintf(key, sizeof key, "solver_%s", k->name);
        if (k->kind == 0) {
            double v;
            memcpy(&v, a, sizeof v);
            dem_set_double(s, key, v);
        } else if (k->kind == 1) {
            int v;
            memcpy(&v, a, sizeof v);
            dem_set_int(s, key, v);
        } else {
            long v;
            memcpy(&v, a, sizeof v);
            dem_set_int(s, key, v);
        }
    }
}
