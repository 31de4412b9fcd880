/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The spring laws (springs.h): stiffness on a side and force and tangent
 * at a deformation, per kind of spring. */
#include "springs.h"

#include <math.h>

#include "laws.h"

/* ---- the cement bond: the paper's springs in the stiffness of its state ---- */

static void cement_stiffness(const law_params *p, const law_input *in, int side, double *kn,
                           double *ks)
{
    bond_stiffness_n(p->mat, in->state, side, in->shear_failures, in->kn0, in->ks0, kn, ks);
}

/* fn = kn dn, fs = ks ds with the stiffness of the state; a side-dependent
 * bond (shear-failed: Kn in compression only) takes the side of its dn
 * (at dn = 0 the side it has). */
static void bond_force(const law_params *p, const law_input *in, law_output *out)
{
    double kn = in->kn, ks = in->ks;
    if (bond_side_dependent(p->mat, in->state)) {
        int side = in->dn > 0 ? 1 : in->dn < 0 ? 0 : in->tension_side;
        cement_stiffness(p, in, side, &kn, &ks);
    }
    *out = (law_output){.fn = kn * in->dn, .fs = ks * in->ds, .kn = kn, .ks = ks};
    out->ks_e = 0; /* not a Coulomb contact: its tangent is its elastic stiffness */
}

const spring_law law_cement_bond = {"cement bond", cement_stiffness, bond_force};

/* ---- the grain contact: no tension, Coulomb friction ---- */

static void contact_stiffness(const law_params *p, const law_input *in, int side, double *kn,
                              double *ks)
{
    double floor;
    bond_contact_stiffness(p->mat, side, in->crushes, in->kn0, in->ks0, kn, ks, &floor);
}

/* The trial fs_c + ks_stick (ds - ds_c) returned to |fs| <= mu |fn| in
 * compression, fs = 0 open; sliding (or open), the tangent is the secant of
 * the elastic trial floored (the frictional model's), or the sticking one
 * when the restoration asks for it. */
static void contact_force(const law_params *p, const law_input *in, law_output *out)
{
    const bond_material *mat = p->mat;
    double dn = in->dn, kn, ks_stick, ks_floor;
    double mu = mat->model == BOND_MODEL_FRICTIONAL ? mat->friction : 0;
    if (in->formed) {
        kn = dn < 0 ? p->kn_contact : 0;
        ks_stick = dn < 0 ? p->ks_contact : 0;
        ks_floor = 0;
    } else
        bond_contact_stiffness(mat, dn > 0, in->crushes, in->kn0, in->ks0, &kn, &ks_stick,
                               &ks_floor);
    double fn = kn * dn;
    double ft = in->fs_c + ks_stick * (in->ds - in->ds_c);
    double lim = fn < 0 ? mu * -fn : 0;
    double ks = ks_stick, fs;
    int slide = 0;
    if (law_coulomb_return(ft, lim, &fs)) {
        ks = in->stick && fn < 0 ? ks_stick : ks_floor;
        slide = lim > 0 ? (ft > 0 ? 1 : -1) : 2;
    }
    if (!(lim > 0)) /* open or frictionless: fs = 0 whatever ds does */
        slide = 2;
    *out = (law_output){.fn = fn, .fs = fs, .kn = kn, .ks = ks, .ks_e = ks_stick, .coulomb = 1,
                        .slide = slide};
}

const spring_law law_grain_contact = {"grain contact", contact_stiffness, contact_force};

/* ---- the platen contact (assemble --platen-friction) ---- */

double law_platen_kn(int intact, double dn, double kn0, double contact_stiffness,
                     double residual)
{
    if (intact)
        return kn0;
    return (dn < 0 ? contact_stiffness : residual) * kn0;
}

int law_platen_force(double mu, double kn, double ks, double floor, double dn, double ds,
                     double fs_c, double ds_c, double *fn, double *fs, double *kt)
{
    *fn = kn * dn;
    double lim = mu * fmax(0, -*fn), ft = fs_c + ks * (ds - ds_c);
    int sliding = law_coulomb_return(ft, lim, fs);
    *kt = sliding ? floor : ks;
    return sliding;
}

static void platen_stiffness(const law_params *p, const law_input *in, int side, double *kn,
                             double *ks)
{
    *kn = law_platen_kn(in->state == BOND_INTACT, side ? 1 : -1, in->kn0,
                        p->mat->contact_stiffness, p->mat->residual);
    *ks = in->ks0;
}

/* Intact, its bond's normal spring (tension and compression) and a shear
 * spring Ks0; once its bond has failed it lifts off: a Coulomb contact with
 * the platen.  The tangent is the elastic Ks0, sliding or not (the
 * initial-stiffness method): a sliding platen contact's own tangent, zero,
 * leaves the specimen's sideways translation free when most of them slide
 * (a membrane holds none of it), and Newton then stalls at the first state
 * (seen on a 5 x 10 mm specimen at mu 0.05-5); so no sliding coupling in
 * the consistent tangent either (slide 0). */
static void platen_force(const law_params *p, const law_input *in, law_output *out)
{
    const bond_material *mat = p->mat;
    double ks = in->ks0, fn, ft, kt;
    int intact = in->state == BOND_INTACT;
    double kn = law_platen_kn(intact, in->dn, in->kn0, mat->contact_stiffness, mat->residual);
    law_platen_force(p->platen_friction, kn, ks, ks, in->dn, in->ds, in->fs_c, in->ds_c, &fn,
                     &ft, &kt);
    *out = (law_output){.fn = fn, .fs = ft, .kn = kn, .ks = kt, .ks_e = ks,
                        .coulomb = !intact, .slide = 0};
}

const spring_law law_platen_contact = {"platen contact", platen_stiffness, platen_force};

const spring_law *law_of_state(const bond_material *mat, int state)
{
    return state == BOND_CONTACT && mat->model == BOND_MODEL_FRICTIONAL ? &law_grain_contact
                                                                         : &law_cement_bond;
}
