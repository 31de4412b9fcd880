/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The spring laws (lib/laws/springs.c), one entry per kind of spring: the
 * cement bond (the paper's normal and shear springs, Kn = E W / L,
 * Ks = G W / L, with the stiffness of its state and side: bond.h), the
 * grain contact (a broken bond of the frictional model, or two grains that
 * met: Coulomb friction on a no-tension contact) and the platen contact
 * (assemble --platen-friction: a platen bond with a shear spring, then a
 * Coulomb contact that lifts off), and the membrane (assemble --sides
 * membrane: a pressure on the grains of a side, law_membrane).  Each
 * spring gives
 *   stiffness  the secant stiffness on a side (the frozen geometry's K: a
 *              failed element's degradation, a side's flip), and
 *   force      force and tangent at a deformation (the updated geometry's
 *              residual and tangent),
 * so both geometries run the same laws, and a new law (a flat joint, a
 * rolling limit) is a new entry. */
#ifndef DEM_SPRINGS_H
#define DEM_SPRINGS_H

#include <math.h>

#include "bond.h"
#include "laws.h"

typedef struct {
    const bond_material *mat;
    double platen_friction;        /* mu of the platen contacts (0: frictionless) */
    double kn_contact, ks_contact; /* the stiffness of a contact that formed in the run */
} law_params;

/* One spring at a trial deformation. */
typedef struct {
    double dn, ds;       /* normal and shear deformation */
    double fs_c, ds_c;   /* a Coulomb contact's shear force and ds at the last accepted state */
    double kn, ks;       /* the spring's current stiffness (a cement bond: its state's) */
    double kn0, ks0;     /* its intact stiffness */
    int state, tension_side, shear_failures;
    int crushes;         /* fractures of its grains (a contact's stiffness factor) */
    int formed;          /* a contact that formed in the run (no bond behind it) */
    int stick;           /* the restoration asks for sticking tangents */
} law_input;

typedef struct {
    double fn, fs;       /* forces */
    double kn, ks;       /* the tangent */
    double ks_e;         /* a Coulomb contact's sticking stiffness (its elastic energy; 0 else) */
    int coulomb;         /* a Coulomb contact now */
    int slide;           /* 0 sticking (or not a contact), +-1 sliding with the sign of fs,
                          * 2 open or frictionless (fs = 0) */
} law_output;

typedef struct {
    const char *name;
    void (*stiffness)(const law_params *p, const law_input *in, int tension_side, double *kn,
                      double *ks);
    void (*force)(const law_params *p, const law_input *in, law_output *out);
} spring_law;

extern const spring_law law_cement_bond, law_grain_contact, law_platen_contact;

/* The membrane (assemble --sides membrane; docs/MODEL-boundaries.md): a
 * pressure p on a grain's tributary length t of a side (lib/boundary.c owns
 * the grains and their lengths, found again on the deformed boundary at
 * each event) pushes it inward with fx = p t (+x on the left side, -x on
 * the right).  It has no stiffness of its own: a dead load on the current
 * tributary lengths, its tangent d fx / d ux is 0 (between two searches
 * the lengths do not move with the grains).  Both geometries take their
 * membrane forces from here (boundary_membrane_load). */
typedef struct {
    const char *name;
    void (*force)(double p, double trib, int right, double *fx, double *kxx);
} membrane_law;

extern const membrane_law law_membrane;

/* The law of a spring of the stream in this state (a broken bond of the
 * frictional model is a grain contact; the paper's broken bonds keep the
 * cement bond's residual springs). */
const spring_law *law_of_state(const bond_material *mat, int state);

/* The platen contact's pieces (docs/MODEL-boundaries.md): the normal
 * stiffness (intact: Kn0; failed: contact stiffness x Kn0 closed, the
 * residual open) and the force of a shear spring ks whose trial
 * fs_c + ks (ds - ds_c) is returned to |fs| <= mu max(0, -fn), tangent kt
 * (ks sticking, floor sliding); returns 1 when sliding. */
double law_platen_kn(int intact, double dn, double kn0, double contact_stiffness,
                     double residual);
int law_platen_force(double mu, double kn, double ks, double floor, double dn, double ds,
                     double fs_c, double ds_c, double *fn, double *fs, double *kt);

/* ---- the force laws themselves, inline: the updated geometry calls them
 * per spring at every evaluation of the residual (its hot path), the
 * table's entries (springs.c) wrap them ---- */

/* fn = kn dn, fs = ks ds with the stiffness of the state; a side-dependent
 * bond (shear-failed: Kn in compression only) takes the side of its dn
 * (at dn = 0 the side it has). */
static inline void law_bond_force(const law_params *p, const law_input *in, law_output *out)
{
    double kn = in->kn, ks = in->ks;
    if (bond_side_dependent(p->mat, in->state)) {
        int side = in->dn > 0 ? 1 : in->dn < 0 ? 0 : in->tension_side;
        bond_stiffness_n(p->mat, in->state, side, in->shear_failures, in->kn0, in->ks0, &kn, &ks);
    }
    *out = (law_output){.fn = kn * in->dn, .fs = ks * in->ds, .kn = kn, .ks = ks};
    out->ks_e = 0; /* not a Coulomb contact: its tangent is its elastic stiffness */
}

/* The trial fs_c + ks_stick (ds - ds_c) returned to |fs| <= mu |fn| in
 * compression, fs = 0 open; sliding (or open), the tangent is the secant of
 * the elastic trial floored (the frictional model's), or the sticking one
 * when the restoration asks for it. */
static inline void law_contact_force(const law_params *p, const law_input *in, law_output *out)
{
    const bond_material *mat = p->mat;
    double dn = in->dn, kn, ks_stick, ks_floor;
    double mu = bond_model_coulomb(mat) ? mat->friction : 0;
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

/* Intact, its bond's normal spring (tension and compression) and a shear
 * spring Ks0; once its bond has failed it lifts off: a Coulomb contact with
 * the platen.  The tangent is the elastic Ks0, sliding or not (the
 * initial-stiffness method): a sliding platen contact's own tangent, zero,
 * leaves the specimen's sideways translation free when most of them slide
 * (a membrane holds none of it), and Newton then stalls at the first state
 * (seen on a 5 x 10 mm specimen at mu 0.05-5); so no sliding coupling in
 * the consistent tangent either (slide 0). */
static inline void law_platen_contact_force(const law_params *p, const law_input *in, law_output *out)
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

#endif
