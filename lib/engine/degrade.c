/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Step 5 of section 4.3.3, the same on every geometry: the failed
 * element's contribution reduced (a bond's stiffness by the paper's rules
 * or the frictional model's teeth and contacts; a grain's fracture, Eq. 3,
 * turns its bonds) as a low-rank change of the factor. */
#include "degrade.h"

#include "springs.h"

#include <math.h>
#include <stdlib.h>

/* ---- the frictional model (assemble --model frictional) ---- */

/* Fractures of the grains of bond k (their contacts' stiffness factor). */
int degrade_contact_crushes(const mech_system *m, size_t k)
{
    return m->fractured[m->ba[k]] + (m->bb[k] >= 0 ? m->fractured[m->bb[k]] : 0);
}

void degrade_count_joint(loop_ctx *x, const event_rec *r)
{
    if (!x->m->joint || r->kind != 0 || !bond_mode_is_crack(r->mode))
        return;
    size_t k = (size_t)r->element;
    const mech_system *m = x->m;
    size_t lo = k, hi = k + 1;
    while (lo > 0 && m->joint[lo - 1] == m->joint[k])
        lo--;
    while (hi < m->nbond && m->joint[hi] == m->joint[k])
        hi++;
    int bonded = 0;
    for (size_t e = lo; e < hi; e++)
        bonded += e != k && m->state[e] == BOND_INTACT;
    if (bonded)
        x->st->partial_failures++;
    else
        x->st->joint_failures++;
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
        double dn, ds, kn, ks;
        mech_spring_disp(m, k, x->u, &dn, &ds);
        m->tension_side[k] = dn > 0;
        /* the stiffness its law gives on its side (a contact or a bond's tooth) */
        law_input in = {.kn0 = m->kn0[k], .ks0 = m->ks0[k], .state = m->state[k],
                        .shear_failures = m->shear_failures[k],
                        .crushes = degrade_contact_crushes(m, k)};
        law_params lp = {.mat = &m->mat};
        law_of_state(&m->mat, m->state[k])->stiffness(&lp, &in, m->tension_side[k], &kn, &ks);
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
    if (bond_model_coulomb(&m->mat)) /* a flat joint's element: the same rules */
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

