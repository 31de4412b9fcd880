/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Every grain a body on the updated geometry (docs/MODEL-large.md, "Every
 * grain is a body"): a grain that its springs no longer hold shows as a
 * zero pivot of K, and gets the tangent's regularisation (its pins of
 * mech_all_grain_dofs, in K only) so that it moves as a body instead of
 * ending the run. */
#include "updated.h"

#include <stdint.h>

/* A zero pivot of K (EXIT_COLLAPSE from a factorization): a grain its
 * springs no longer hold (every one open or broken, or one frictionless
 * contact) is a body with no stiffness of its own; its dofs get the
 * tangent's regularisation (its pins of mech_all_grain_dofs, never in the
 * residual) and K is factored again.  A zero pivot on a platen's dof, or
 * on a grain regularised already, stays a collapse: no load-bearing path
 * (EXIT_SINGULAR of an exact zero pivot likewise). */
/* The dof of K's zero pivot in the last factorization (-1: none): the
 * minor where CHOLMOD stopped, else a zero in D (an exact zero pivot that
 * LDL' passes through, which leaves rcond 0). */
static int64_t zero_pivot_dof(const large_ctx *L)
{
    const mech_system *m = L->m;
    size_t order;
    long minor = mech_factor_minor(m, &order);
    const int64_t *perm = mech_factor_perm(m->factor);
    if (!perm)
        return -1;
    if (minor >= 0 && (size_t)minor < order)
        return perm[minor];
    for (size_t j = 0; j < order; j++)
        if (mech_factor_pivot(m->factor, j) == 0)
            return perm[j];
    return -1;
}

int large_regularise(large_ctx *L, int st)
{
    mech_system *m = L->m;
    for (size_t tries = 0; (st == EXIT_COLLAPSE || st == EXIT_SINGULAR) && tries <= L->ng;
         tries++) {
        int64_t dof = zero_pivot_dof(L), g = dof >= 0 ? L->dof_grain[dof] : -1;
        if (g < 0)
            return st;
        double *pk = m->pin_k + L->npin0 + 3 * g;
        if (pk[0] > 0)
            return st;
        pk[0] = pk[1] = L->reg, pk[2] = L->reg * m->gr[g] * m->gr[g];
        L->st->regularised++;
        L->uv_ok = 0;
        st = mech_refactor(m, L->x->msg, L->x->msglen);
    }
    return st;
}
