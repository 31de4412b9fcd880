/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Every grain a body on the updated geometry (docs/MODEL-large.md, "Every
 * grain is a body"): a grain that its springs no longer hold shows as a
 * zero pivot of K, and gets the tangent's regularisation (its pins of
 * mech_all_grain_dofs, in K only) so that it moves as a body instead of
 * ending the run; the bodies' masses of the damped dynamics
 * (large_masses); and the look for the contacts that form between any
 * two grains, or a grain and a platen (large_look_for_contacts), with the
 * distance the grains moved since it (large_moved_since_look). */
#include "updated.h"

#include <math.h>
#include <stdint.h>
#include <string.h>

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

/* Each dof's Gershgorin row sum of sum k b b' over its springs (kn bn bn' +
 * ks bs bs' on the gradients of the last geometry, 2 |kr| of a bending
 * spring) and the pins: the masses of the damped dynamics (dynamic
 * relaxation, the explicit mode) that keep a unit time step stable.  Each
 * spring's kn, ks is the largest of its current stiffness and its law's
 * tangent at the last eval, and with floor > 0 also floor x its intact
 * stiffness (so the step stays stable as springs soften and close). */
void large_mass_add(const mech_system *m, size_t k, double kn, double ks, double *mass)
{
    const int64_t *d = m->sdof + 6 * k;
    const double *bn = m->bn + 6 * k, *bs = m->bs + 6 * k;
        double sn = 0, ss = 0;
        for (int q = 0; q < 6; q++)
            if (d[q] >= 0)
                sn += fabs(bn[q]), ss += fabs(bs[q]);
        for (int p = 0; p < 6; p++)
            if (d[p] >= 0)
                mass[d[p]] += kn * fabs(bn[p]) * sn + ks * fabs(bs[p]) * ss + fabs(m->kr[k]) * 2;
}

void large_masses(const large_ctx *L, double floor, double *mass)
{
    const mech_system *m = L->m;
    memset(mass, 0, L->nd * sizeof *mass);
    for (size_t k = 0; k < L->nb; k++) {
        if (!m->active[k])
            continue;
        double kn = fmax(L->kn_t[k], m->kn[k]), ks = fmax(L->ks_e[k], fmax(L->ks_t[k], m->ks[k]));
        if (floor > 0)
            kn = fmax(kn, floor * m->kn0[k]), ks = fmax(ks, floor * m->ks0[k]);
        large_mass_add(m, k, kn, ks, mass);
    }
    for (size_t p = 0; p < m->npin; p++)
        mass[m->pin_dof[p]] += m->pin_k[p];
}

/* Contacts formed since the last look: touching pairs that are not yet
 * springs trigger a scan of the candidate margin around the deformed
 * positions (a new pattern, analysis and factorization). */
int large_look_for_contacts(large_ctx *L)
{
    size_t added = 0;
    int st = large_scan_contacts(L, L->o->solver.contact_margin, &added);
    if (!st && added)
        L->st->contacts_formed += (long)added;
    memcpy(L->Ulook, L->U, L->nd * sizeof *L->U);
    return st;
}

double large_moved_since_look(const large_ctx *L, const double *U)
{
    const mech_system *m = L->m;
    double far = 0;
    for (size_t g = 0; g < L->ng; g++) {
        int64_t d = m->gdof[g];
        if (d >= 0)
            far = fmax(far, hypot(U[d] - L->Ulook[d], U[d + 1] - L->Ulook[d + 1]));
    }
    return far;
}
