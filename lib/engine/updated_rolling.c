/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The rolling limit of the contacts that form on the updated geometry
 * (assemble --rolling-friction; updated.h; docs/MODEL-flat-joint.md, "The
 * rolling limit"): each contact's rolling moment by its law
 * (lib/laws/springs.h, law_rolling_moment) on the residual, and its
 * rolling spring's tangent into K.  Called from the springs' evaluation
 * and tangent (lib/engine/updated_springs.c) for the springs past the
 * stream's when the option is on. */
#include "updated.h"

#include <math.h>

#include "springs.h"

/* assemble --rolling-friction: the rolling moment of contact k (formed in
 * the run) at the trial state U by its law (springs.h), on the residual
 * R as a moment M = k_r (theta_b - theta_a) on b and -M on a (the sign of
 * --bending's); its wanted tangent into kr_t.  Returns its elastic energy. */
double large_rolling_moment(large_ctx *L, size_t k, const double *U, double *R)
{
    const mech_system *m = L->m;
    const int64_t *d = m->sdof + 6 * k;
    double ra = m->gr[m->ba[k]], rb = m->gr[m->bb[k]];
    double kr = law_rolling_stiffness(L->ks_contact, ra, rb), M;
    L->rot[k] = (d[5] >= 0 ? U[d[5]] : 0) - (d[2] >= 0 ? U[d[2]] : 0);
    law_rolling_moment(L->law.rolling_friction, kr, law_rolling_radius(ra, rb), L->fn[k], L->rot[k],
                       L->rot_c[k], L->mr_c[k], &M, &L->kr_t[k]);
    L->mr[k] = M;
    if (d[2] >= 0)
        R[d[2]] += M;
    if (d[5] >= 0)
        R[d[5]] -= M;
    return kr > 0 ? 0.5 * M * M / kr : 0;
}

/* assemble --rolling-friction: contact k's wanted tangents kn, ks and its
 * rolling spring's into K, one spring's low-rank update (rank <= 3; with
 * stiffen, a rolling spring whose tangent flipped --solver-flips times
 * keeps the stiffer, as large_apply_tangent's springs). */
int large_rolling_tangent(large_ctx *L, size_t k, double kn, double ks, int stiffen)
{
    mech_system *m = L->m;
    double kr = L->kr_t[k];
    if (stiffen && L->flips[k] >= L->o->solver.flips)
        kr = fmax(kr, m->kr[k]);
    if (stiffen && L->flips[k] < 255)
        L->flips[k]++;
    L->uv_ok = 0;
    return mech_set_spring_kr(m, k, kn, ks, kr, !L->o->exact, L->x->msg, L->x->msglen);
}
