/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The restoration's parameters, their defaults and header keys, and its
 * convergence reasons (solver.h).  The defaults are the values the
 * updated loop was developed and measured with (docs/MODEL-large.md). */
#include "solver.h"

#include <stdio.h>
#include <string.h>

#include "opt.h"

#define SOLVER_DEFAULT(p, type, field, kind, name, def, ...) (p)->field = def;
void solver_defaults(solver_params *p)
{
    SOLVER_KNOBS(SOLVER_DEFAULT, p)
}

const char *solver_reason_name(int reason)
{
    static const char *const name[] = {"converged", "relaxed", "accepted", "failed"};
    return reason >= 0 && reason < SOLVER_NREASONS ? name[reason] : "none";
}

#define SOLVER_KNOB(a, type, field, kind, name, ...)                                           \
    {#field, kind == OPT_DOUBLE ? 0 : kind == OPT_INT ? 1 : 2, offsetof(solver_params, field)},
const solver_knob solver_knobs[] = {SOLVER_KNOBS(SOLVER_KNOB, 0)};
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
