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


static void bond_force(const law_params *p, const law_input *in, law_output *out)
{
    law_bond_force(p, in, out);
}

const spring_law law_cement_bond = {"cement bond", cement_stiffness, bond_force};

/* ---- the grain contact: no tension, Coulomb friction ---- */

static void contact_stiffness(const law_params *p, const law_input *in, int side, double *kn,
                              double *ks)
{
    double floor;
    bond_contact_stiffness(p->mat, side, in->crushes, in->kn0, in->ks0, kn, ks, &floor);
}


static void contact_force(const law_params *p, const law_input *in, law_output *out)
{
    law_contact_force(p, in, out);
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


static void platen_force(const law_params *p, const law_input *in, law_output *out)
{
    law_platen_contact_force(p, in, out);
}

const spring_law law_platen_contact = {"platen contact", platen_stiffness, platen_force};

/* ---- the membrane (assemble --sides membrane) ---- */

static void membrane_force(double p, double trib, int right, double *fx, double *kxx)
{
    *fx = (right ? -1.0 : 1.0) * p * trib;
    *kxx = 0;
}

const membrane_law law_membrane = {"membrane", membrane_force};

const spring_law *law_of_state(const bond_material *mat, int state)
{
    return state == BOND_CONTACT && bond_model_coulomb(mat) ? &law_grain_contact
                                                                         : &law_cement_bond;
}
