/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The load patterns of the mechanical system (mech.h): the loading cases'
 * names, the unit load F of each case, the held and ramped parts of a
 * non-proportional load (F_c + lambda F), the lateral strain gauge, and
 * the membrane's forces in F and F_c (the membrane's grains and
 * tributary lengths are lib/boundary.c's; docs/MODEL-boundaries.md). */
#include "mech.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "mech_internal.h"
#include "util.h"

static const char *const loading_names[] = {"biaxial", "uniaxial-axial", "uniaxial-lateral",
                                            "hydrostatic", "confined"};

const char *mech_loading_name(int loading)
{
    return loading >= 0 && loading < 5 ? loading_names[loading] : "?";
}

int mech_loading_both_platens(int loading)
{
    return loading == LOADING_BIAXIAL || loading == LOADING_HYDROSTATIC ||
           loading == LOADING_CONFINED;
}

int mech_loading_index(const char *name)
{
    for (int k = 0; k < 5; k++)
        if (name && strcmp(name, loading_names[k]) == 0)
            return k;
    return -1;
}

/* ---- the membrane (assemble --sides membrane; docs/MODEL-boundaries.md) ---- */

/* The membrane's forces into F and Fc (the pressures m->mem_ramp and
 * m->mem_held on its grains' tributary lengths), then the norms; the
 * next solves are full ones. */
static void membrane_forces(mech_system *m)
{
    size_t nd = m->ndof;
    boundary_membrane_load(&m->membrane, m->gdof, m->mem_ramp, m->F);
    boundary_membrane_load(&m->membrane, m->gdof, m->mem_held, m->Fc);
    double f2 = 0, c2 = 0;
    for (size_t j = 0; j < nd; j++)
        f2 += m->F[j] * m->F[j], c2 += m->Fc ? m->Fc[j] * m->Fc[j] : 0;
    m->Fnorm = sqrt(f2);
    m->Fcnorm = sqrt(c2);
    m->have_u0 = m->have_u0c = 0;
    m->npend = 0;
}

dem_status mech_membrane_update(mech_system *m, const double *x, const double *y, double yhi,
                                char *err, size_t errlen)
{
    if (m->sides != SIDES_MEMBRANE)
        return DEM_OK;
    size_t ng = m->ngrain, ng1 = ng ? ng : 1;
    unsigned char *use = xcalloc(ng1, 1);
    /* the skeleton's grains as assembled: the free grains of the updated
     * geometry (mech_all_grain_dofs) are bodies inside the membrane, not
     * under it (a dead load on a free grain at the boundary, with nothing
     * in its way, carried it out of the specimen and on without end) */
    for (size_t g = 0; g < ng; g++)
        use[g] = m->gdof[g] >= 0 && m->gstatus[g] == GRAIN_LOADBEARING;
    /* the old grains' forces out of F and Fc before the new grains' go in */
    boundary_membrane_clear(&m->membrane, m->gdof, m->F);
    boundary_membrane_clear(&m->membrane, m->gdof, m->Fc);
    int empty = boundary_membrane_find(&m->membrane, x, y, m->gr, use, ng, yhi);
    free(use);
    if (empty >= 0)
        return mech_fail(err, errlen, EXIT_COLLAPSE,
                         "the membrane touches no load-bearing grain on the %s side",
                         empty ? "right" : "left");
    const boundary_membrane_state *mb = &m->membrane;
    if (!m->gauge_left) {
        m->gauge_left = xcalloc(ng1 + 1, sizeof *m->gauge_left);
        m->gauge_right = xcalloc(ng1 + 1, sizeof *m->gauge_right);
    }
    m->have_lateral_gauge = 1;
    memcpy(m->gauge_left, mb->grain[0], mb->n[0] * sizeof *m->gauge_left);
    memcpy(m->gauge_right, mb->grain[1], mb->n[1] * sizeof *m->gauge_right);
    m->gauge_left[mb->n[0]] = m->gauge_right[mb->n[1]] = -1;
    membrane_forces(m);
    return DEM_OK;
}

void mech_membrane_stats(const mech_system *m, long *grains, double *length)
{
    *grains = 0, *length = 0;
    if (m->sides != SIDES_MEMBRANE)
        return;
    *grains = (long)boundary_membrane_grains(&m->membrane);
    if (m->mem_ramp != 0)
        *length = boundary_membrane_length(&m->membrane, m->gdof, m->F, m->mem_ramp);
    else
        *length = boundary_membrane_length(&m->membrane, m->gdof, m->Fc, m->mem_held);
}

/* The unit load with a membrane: the axial force on the top platen as
 * with platens, the lateral stress as the membrane's pressure (biaxial:
 * 1 / (ratio W) per unit lambda; hydrostatic 1 / W; uniaxial-lateral:
 * 1 / H, the load factor the lateral force; uniaxial-axial: none, the
 * membrane the lateral gauge; confined: the confinement held on both). */
static void membrane_unit_load(mech_system *m, const mech_options *o)
{
    double W = m->box_width, H = m->box_height;
    m->mem_ramp = m->mem_held = 0;
    if (m->dof_top >= 0)
        m->F[m->dof_top] = -1;
    if (o->loading == LOADING_BIAXIAL)
        m->mem_ramp = 1 / (m->ratio * W);
    else if (o->loading == LOADING_HYDROSTATIC)
        m->mem_ramp = 1 / W;
    else if (o->loading == LOADING_UNIAXIAL_LATERAL)
        m->mem_ramp = 1 / H;
    if (o->loading == LOADING_CONFINED) {
        m->Fc = xcalloc(m->ndof ? m->ndof : 1, sizeof *m->Fc);
        m->Fc[m->dof_top] = o->confinement != 0 ? -o->confinement * W : 0;
        m->held_axial = m->held_lateral = m->mem_held = o->confinement;
        m->ramp_axial = 1, m->ramp_lateral = 0;
    }
}

/* Unit load pattern (load factor = axial force P, or the lateral force
 * for uniaxial-lateral).  Biaxial: lateral force P H / (ratio W), so
 * axial stress P / W over lateral stress is the ratio. */
void mech_unit_load(mech_system *m, const mech_options *o)
{
    size_t nd = m->ndof;
    m->F = xcalloc(nd, sizeof *m->F);
    if (m->sides == SIDES_MEMBRANE) {
        membrane_unit_load(m, o);
        return;
    }
    if (o->loading == LOADING_BIAXIAL) {
        m->F[m->dof_top] = -1;
        m->F[m->dof_right] = -m->box_height / (m->ratio * m->box_width);
    } else if (o->loading == LOADING_HYDROSTATIC) { /* the biaxial case at ratio 1 */
        m->F[m->dof_top] = -1;
        m->F[m->dof_right] = -m->box_height / m->box_width;
    } else if (o->loading == LOADING_CONFINED) {
        /* ramped: the axial force; held: the confinement on both platens */
        char err[64];
        m->F[m->dof_top] = -1;
        m->Fc = xcalloc(nd, sizeof *m->Fc);
        mech_set_affine_load(m, o->confinement, o->confinement, 1, 0, err, sizeof err);
    } else if (o->loading == LOADING_UNIAXIAL_AXIAL) {
        m->F[m->dof_top] = -1;
    } else {
        m->F[m->dof_right] = -1;
    }
    double f2 = 0;
    for (size_t j = 0; j < nd; j++)
        f2 += m->F[j] * m->F[j];
    m->Fnorm = sqrt(f2);
}

/* Lateral strain gauge of the uniaxial-axial case: the grains bonded to
 * the (inactive) side walls, else the extreme load-bearing grains. */
void mech_lateral_gauge(mech_system *m, const grain_set *g, const bond_set *b)
{
    size_t ng1 = g->n ? g->n : 1;
    m->have_lateral_gauge = 1;
    m->gauge_left = xcalloc(ng1 + 1, sizeof *m->gauge_left);
    m->gauge_right = xcalloc(ng1 + 1, sizeof *m->gauge_right);
    size_t nl = 0, nr = 0;
    for (size_t k = 0; k < b->n; k++) {
        int64_t a = b->a[k];
        if (m->gdof[a] < 0)
            continue;
        if (b->b[k] == WALL_LEFT)
            m->gauge_left[nl++] = a;
        else if (b->b[k] == WALL_RIGHT)
            m->gauge_right[nr++] = a;
    }
    int64_t gl = -1, gr = -1;
    for (size_t k = 0; k < g->n; k++) {
        if (m->gdof[k] < 0)
            continue;
        if (gl < 0 || g->x[k] - g->r[k] < g->x[gl] - g->r[gl])
            gl = (int64_t)k;
        if (gr < 0 || g->x[k] + g->r[k] > g->x[gr] + g->r[gr])
            gr = (int64_t)k;
    }
    if (!nl)
        m->gauge_left[nl++] = gl;
    if (!nr)
        m->gauge_right[nr++] = gr;
    m->gauge_left[nl] = m->gauge_right[nr] = -1;
}

dem_status mech_set_affine_load(mech_system *m, double sa, double sl, double da, double dl,
                                char *err, size_t errlen)
{
    if (m->dof_top < 0 || (m->dof_right < 0 && m->sides == SIDES_PLATEN) ||
        (m->sides == SIDES_MEMBRANE && !mech_loading_both_platens(m->loading)))
        return mech_fail(err, errlen, EXIT_USAGE,
                         "a non-proportional load needs both platens free (loading biaxial, "
                         "hydrostatic or confined, not %s)", mech_loading_name(m->loading));
    if (!isfinite(sa) || !isfinite(sl) || !isfinite(da) || !isfinite(dl) || (da == 0 && dl == 0))
        return mech_fail(err, errlen, EXIT_USAGE,
                         "bad non-proportional load (%g, %g) + lambda (%g, %g)",
                         sa, sl, da, dl);
    size_t nd = m->ndof;
    if (!m->Fc)
        m->Fc = xcalloc(nd ? nd : 1, sizeof *m->Fc);
    double W = m->box_width, H = m->box_height;
    memset(m->F, 0, nd * sizeof *m->F);
    memset(m->Fc, 0, nd * sizeof *m->Fc);
    if (m->sides == SIDES_MEMBRANE) { /* the lateral stresses as the membrane's pressure */
        m->F[m->dof_top] = da != 0 ? -da : 0;
        m->Fc[m->dof_top] = sa != 0 ? -sa * W : 0;
        m->mem_ramp = dl / W, m->mem_held = sl;
        m->held_axial = sa, m->held_lateral = sl, m->ramp_axial = da, m->ramp_lateral = dl;
        membrane_forces(m);
        return 0;
    }
    /* (no negative zeros: a zero entry stays +0) */
    m->F[m->dof_top] = da != 0 ? -da : 0;
    m->F[m->dof_right] = dl != 0 ? -dl * H / W : 0;
    m->Fc[m->dof_top] = sa != 0 ? -sa * W : 0;
    m->Fc[m->dof_right] = sl != 0 ? -sl * H : 0;
    m->held_axial = sa, m->held_lateral = sl, m->ramp_axial = da, m->ramp_lateral = dl;
    double f2 = 0, c2 = 0;
    for (size_t j = 0; j < nd; j++)
        f2 += m->F[j] * m->F[j], c2 += m->Fc[j] * m->Fc[j];
    m->Fnorm = sqrt(f2);
    m->Fcnorm = sqrt(c2);
    m->have_u0 = m->have_u0c = 0; /* new right-hand sides: full solves next */
    m->npend = 0;
    return 0;
}
