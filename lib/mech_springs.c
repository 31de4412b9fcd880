/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Spring changes of the mechanical system (mech.h): a bond's new stiffness
 * into K's values, the pending list the correction solve (lib/mech_solve.c)
 * works from, and the factor's rank updates (lib/mech_factor.c:
 * mech_updown, mech_updown_many), or the factor marked stale. */
#include "mech.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "mech_internal.h"
#include "util.h"

dem_status mech_set_spring(mech_system *m, size_t k, double kn, double ks, int update, char *err,
                           size_t errlen)
{
    return mech_set_spring_kr(m, k, kn, ks, m->kr[k], update, err, errlen);
}

/* Record a stiffness change of spring k as pending (the correction solve's
 * low-rank term), when the system keeps a base solution u0. */
static void pend_push(mech_system *m, size_t k, double dkn, double dks, double dkr)
{
    if (!m->have_u0)
        return;
    if (m->npend == m->pend_cap) {
        m->pend_cap = m->pend_cap ? 2 * m->pend_cap : 16;
        m->pend_k = xrealloc(m->pend_k, m->pend_cap * sizeof *m->pend_k);
        m->pend_dkn = xrealloc(m->pend_dkn, m->pend_cap * sizeof *m->pend_dkn);
        m->pend_dks = xrealloc(m->pend_dks, m->pend_cap * sizeof *m->pend_dks);
        m->pend_dkr = xrealloc(m->pend_dkr, m->pend_cap * sizeof *m->pend_dkr);
    }
    m->pend_k[m->npend] = k, m->pend_dkn[m->npend] = dkn, m->pend_dks[m->npend] = dks;
    m->pend_dkr[m->npend] = dkr;
    m->npend++;
}

dem_status mech_set_spring_kr(mech_system *m, size_t k, double kn, double ks, double kr,
                              int update, char *err, size_t errlen)
{
    double dkn = kn - m->kn[k], dks = ks - m->ks[k], dkr = kr - m->kr[k];
    m->kn[k] = kn;
    m->ks[k] = ks;
    m->kr[k] = kr;
    if (!m->active[k] || (dkn == 0 && dks == 0 && dkr == 0))
        return 0;
    double t0 = dem_seconds();
    pend_push(m, k, dkn, dks, dkr);
    mech_add_spring_values(m, k, dkn, dks);
    mech_add_bending_values(m, k, dkr);
    if (!update || m->stale) {
        m->stale = 1;
        m->t_update += dem_seconds() - t0;
        return 0;
    }
    /* K_new = K + dkn bn bn' + dks bs bs': decreases as one downdate,
     * increases as one update */
    double s2[3];
    const double *v[3];
    int nc = 0, st = 0;
    if (dkn < 0)
        s2[nc] = -dkn, v[nc++] = m->bn + 6 * k;
    if (dks < 0)
        s2[nc] = -dks, v[nc++] = m->bs + 6 * k;
    if (dkr < 0)
        s2[nc] = -dkr, v[nc++] = mech_bend_br;
    if (nc)
        st = mech_updown(m, k, 0, s2, v, nc, err, errlen);
    nc = 0;
    if (!st && dkn > 0)
        s2[nc] = dkn, v[nc++] = m->bn + 6 * k;
    if (!st && dks > 0)
        s2[nc] = dks, v[nc++] = m->bs + 6 * k;
    if (!st && dkr > 0)
        s2[nc] = dkr, v[nc++] = mech_bend_br;
    if (!st && nc)
        st = mech_updown(m, k, 1, s2, v, nc, err, errlen);
    m->updates++;
    m->t_update += dem_seconds() - t0;
    return st;
}

dem_status mech_set_springs(mech_system *m, size_t n, const size_t *bond, const double *kn,
                            const double *ks, int update, char *err, size_t errlen)
{
    double t0 = dem_seconds();
    double *dkn = xmalloc_array(n ? n : 1, sizeof *dkn);
    double *dks = xmalloc_array(n ? n : 1, sizeof *dks);
    size_t *kept = xmalloc_array(n ? n : 1, sizeof *kept), nk = 0;
    for (size_t i = 0; i < n; i++) {
        size_t k = bond[i];
        double a = kn[i] - m->kn[k], b = ks[i] - m->ks[k];
        m->kn[k] = kn[i];
        m->ks[k] = ks[i];
        if (!m->active[k] || (a == 0 && b == 0))
            continue;
        pend_push(m, k, a, b, 0);
        mech_add_spring_values(m, k, a, b);
        kept[nk] = k, dkn[nk] = a, dks[nk] = b, nk++;
    }
    int st = 0;
    if (nk && (!update || m->stale)) {
        m->stale = 1;
    } else if (nk) {
        /* increases first: K plus them is positive definite whenever the
         * old K is, so only the last call can meet the new K's pivots */
        st = mech_updown_many(m, 1, nk, kept, dkn, dks, err, errlen);
        if (!st)
            st = mech_updown_many(m, 0, nk, kept, dkn, dks, err, errlen);
        m->updates += (long)nk;
    }
    free(dkn), free(dks), free(kept);
    m->t_update += dem_seconds() - t0;
    return st;
}
