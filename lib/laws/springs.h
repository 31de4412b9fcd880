/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The spring laws (lib/laws/springs.c), one entry per kind of spring: the
 * cement bond (the paper's normal and shear springs, Kn = E W / L,
 * Ks = G W / L, with the stiffness of its state and side: bond.h), the
 * grain contact (a broken bond of the frictional model, or two grains that
 * met: Coulomb friction on a no-tension contact) and the platen contact
 * (assemble --platen-friction: a platen bond with a shear spring, then a
 * Coulomb contact that lifts off).  Each gives
 *   stiffness  the secant stiffness on a side (the frozen geometry's K: a
 *              failed element's degradation, a side's flip), and
 *   force      force and tangent at a deformation (the updated geometry's
 *              residual and tangent),
 * so both geometries run the same laws, and a new law (a flat joint, a
 * rolling limit) is a new entry. */
#ifndef DEM_SPRINGS_H
#define DEM_SPRINGS_H

#include "bond.h"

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

#endif
