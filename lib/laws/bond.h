/* SPDX-License-Identifier: GPL-2.0-or-later */
/* THE bond law of the model (paper section 4.3.1): bond spring stiffness
 * (Eq. 2), the bi-linear failure envelope of Fig. 6 and the load factor that
 * brings a bond to it, the grain fracture criterion (Eq. 3), how a failure is
 * classed, and how a failed bond is degraded.  Every other module asks this
 * one; nothing else knows a strength or a degradation rule. */
#ifndef DEM_BOND_H
#define DEM_BOND_H

/* Material and degradation parameters (Table 2 defaults). */
typedef struct {
    double E, G;            /* normal and shear stiffness factors (Eq. 2) */
    double Ct, Cs, Cg;      /* bond tensile, bond shear, grain tensile strength */
    double stiffness_scale; /* K/K0 of Fig. 13: multiplies E and G, not strengths */
    double residual;        /* fraction of stiffness left after tensile failure */
    double shear_reduction; /* fraction of Ks removed by a shear failure */
    double friction_slope;  /* mu of the compressive branch tau = Cs + mu (-sigma) */
    /* Options beyond the paper's rules (docs/MODEL-frictional.md); the defaults
     * are the paper's rules. */
    int contact;              /* a broken bond is a frictionless compression-only contact */
    double contact_stiffness; /* its normal stiffness in compression, times Kn0 */
    int shear_softening;      /* N > 0: a shear-failed bond is checked again; the N-th
                               * shear failure breaks it.  0: never checked again. */
    int stiffness_length;     /* BOND_LENGTH_*: the L of Eq. 2 (the paper: the gap) */
    /* assemble --model frictional (docs/MODEL-frictional.md, "The frictional
     * model"): broken elements are unilateral Coulomb contacts, shear
     * failure in teeth, crushed grains crush again. */
    int model;                /* BOND_MODEL_* */
    double friction;          /* mu of the contacts: |fs| <= mu |fn| */
    int shear_teeth;          /* shear failures that remove the cohesion (the last: a contact) */
    /* assemble --bending F (docs/MODEL-bending.md, "Bond rotational
     * resistance"): each intact grain-grain bond has a rotational spring
     * Kr = F Kn0 W^2 / 12 (Potyondy & Cundall 2004's parallel bond); 0 (the
     * default): none. */
    double bending;
    /* assemble --model flat-joint (docs/MODEL-flat-joint.md): each cement
     * bond is a flat interface split into this many elements (the bonds
     * section's rows; lib/laws/joint.h); 0 for the other models. */
    int joint_elements;
    /* assemble --rolling-friction MU_R (docs/MODEL-flat-joint.md, "The
     * rolling limit"): the contacts that form in the run (grains that
     * meet, load-step --geometry updated) resist rolling up to mu_r rbar
     * f_n (springs.h, law_rolling_moment); 0 (the default): they roll
     * freely.  The frictional and flat-joint models only. */
    double rolling_friction;
} bond_material;

/* Material models (assemble --model): the paper's rules (the default),
 * the frictional model and the flat-joint model (Potyondy 2012: each
 * element of a flat interface a bond of the frictional model's law, a
 * broken element a Coulomb contact; docs/MODEL-flat-joint.md). */
enum { BOND_MODEL_PAPER = 0, BOND_MODEL_FRICTIONAL = 1, BOND_MODEL_FLAT_JOINT = 2 };
#define BOND_MODEL_CHOICES "paper|frictional|flat-joint"
/* The model's name ("paper", "frictional", "flat-joint") and its index
 * from a name (-1 if unknown). */
const char *bond_model_name(int model);
int bond_model_index(const char *name);
/* Does the model make broken elements unilateral Coulomb contacts and
 * crushed grains crush again (the frictional and the flat-joint models)? */
int bond_model_coulomb(const bond_material *m);
/* assemble --rolling-friction: the largest mu_r (a moment arm of mu_r
 * rbar; 1 would put it at the effective radius itself). */
#define BOND_ROLLING_FRICTION_MAX 1
#define BOND_ROLLING_FRICTION_MAX_STR "1"
/* Frictional model: the default slope mu_b of the intact bonds' compressive
 * branch (the contacts' mu, so the frictional part of the strength is the
 * same before and after the cohesion is gone; docs/MODEL-frictional.md). */
#define BOND_FRICTIONAL_SLOPE_DEFAULT 0.5
/* Frictional model: each fracture of a grain multiplies the stiffness of
 * its contacts by this; a crushed grain's strength is this x Cg (not
 * compounded: a strength halved at each crush while the force on the grain
 * falls less made one grain crush ten times in a row, its contacts at 1e-3
 * Kn0 and 14 % overlap); a grain crushed BOND_CRUSH_MAX times is not
 * checked again. */
#define BOND_CRUSH_FACTOR 0.5
#define BOND_CRUSH_MAX 3

/* The length L in Kn = E W / L, Ks = G W / L (Eq. 2).  GAP: the bonds
 * section's length max(gap, l_min), the paper's rule (the default);
 * CENTRE: the distance between the grain centres (grain bonds) or from the
 * centre to the wall (wall bonds), as PFC's parallel bond and YADE use, so
 * the stiffness stays finite as the grains touch.  The strength rule
 * (sigma = f_n / W against Ct, tau = |f_s| / W against Cs) is the same for
 * both: a bond fails at the strain dn / L = Ct / E of its own L.
 * docs/MODEL.md, docs/MODEL-pack-cement.md. */
enum { BOND_LENGTH_GAP = 0, BOND_LENGTH_CENTRE = 1 };
#define BOND_LENGTH_CHOICES "gap|centre"

/* The L of Eq. 2 for a bond of bonds-section length `length` whose centre
 * distance (grain bond) or centre-to-wall distance (wall bond) is
 * `centre_distance`, under m->stiffness_length. */
double bond_stiffness_length(const bond_material *m, double length, double centre_distance);

/* Table 2: E 200, G 400, Ct 10, Cs 20, Cg 80; scale 1, residual 1e-3,
 * shear reduction 0.7, friction slope 0; no contact (contact stiffness 1),
 * no shear softening, no joint elements. */
void bond_material_defaults(bond_material *m);
/* NULL if valid, else a message naming the bad parameter and, in
 * parentheses, its header key. */
const char *bond_material_check(const bond_material *m);
/* The ranges of the model parameters that a material file also gives
 * (lib/material.c), checked here once: a flat joint's elements, an
 * integer in [JOINT_ELEMENTS_MIN, JOINT_ELEMENTS_MAX]; the bending factor,
 * in [0, BOND_BENDING_MAX]. */
#define BOND_BENDING_MAX 1e6
#define BOND_BENDING_MAX_STR "1e6"
int bond_joint_elements_ok(double n);
int bond_bending_ok(double f);
/* The contacts' (and a flat joint's broken elements') friction mu, in
 * [0, BOND_FRICTION_MAX]: assemble's, calibrate's, a material file's and
 * a rock file's. */
#define BOND_FRICTION_MAX 10
#define BOND_FRICTION_MAX_STR "10"
int bond_friction_ok(double mu);

/* State of a bond (values are stable: they are written to streams). */
enum {
    BOND_INTACT = 0,  /* elastic, checked for failure */
    BOND_TENSILE = 1, /* failed in tension: Kn, Ks at residual */
    BOND_SHEAR = 2,   /* failed in shear: Ks reduced, Kn only in compression */
    BOND_BROKEN = 3,  /* broken by the fracture of one of its grains: as tensile */
    BOND_SHEAR_BROKEN = 4, /* --shear-softening N: failed in shear N times: as tensile */
    BOND_CONTACT = 5       /* frictional model: a unilateral Coulomb contact (no cohesion) */
};

/* Failure modes of an event (the events.mode column). */
enum { MODE_TENSILE = 1, MODE_SHEAR = 2, MODE_GRAIN = 3 };
/* Loss of stability of the damage state (load-step --stability-every; not
 * a crack: element is the buckling mode's largest-amplitude grain). */
enum { MODE_STABILITY = 4 };
/* A side-dependent bond crossing dn = 0 under non-proportional loading
 * (docs/MODEL-mechanics.md, Non-proportional loading): an event, not a crack. */
#define MODE_CONTACT 5
/* load-step --geometry updated: the state moved at a fixed control to the
 * next stable equilibrium (docs/MODEL-mechanics.md, "Large displacements");
 * not a crack: element is the grain that moved most. */
#define MODE_INSTABILITY 6
/* Name of a failure mode ("tensile", "shear", "grain", "stability",
 * "contact"; "none" otherwise). */
const char *bond_mode_name(int mode);
/* Is an event of this mode a crack (tensile, shear, grain)?  Stability and
 * contact events are not. */
int bond_mode_is_crack(int mode);

/* Wall codes: the other end of a grain-to-wall (platen) bond in bonds.b, and
 * of a boundary conduit of the pore network (values are stable: they are
 * written to streams). */
enum { WALL_BOTTOM = -1, WALL_TOP = -2, WALL_LEFT = -3, WALL_RIGHT = -4 };

/* The grain fracture rule (section 4.3.3): when a grain fractures, each of
 * its bonds that is intact or shear-failed becomes BOND_BROKEN; a bond
 * failed in tension or broken stays as it is.  Returns the state after the
 * fracture of one of the grains of a bond in state `state`. */
int bond_after_grain_fracture(int state);

/* Eq. 2: Kn = E W / L, Ks = G W / L, both times the stiffness scale. */
double bond_kn(const bond_material *m, double width, double length);
double bond_ks(const bond_material *m, double width, double length);

/* Load factor that brings a bond to the envelope of Fig. 6, from its normal
 * stress sigma1 = f_n / W (tension positive) and shear stress tau1 = |f_s| / W
 * under the unit load.  Forces scale with the load factor, so the state at
 * load factor lambda is (lambda sigma1, lambda tau1).  Returns INFINITY when
 * the ray never reaches the envelope.  wall: a platen bond (normal spring
 * only, frictionless), which fails only in tension at sigma = Ct. */
double bond_load_factor(const bond_material *m, double sigma1, double tau1, int wall);

/* Non-proportional loading (docs/MODEL-mechanics.md): the state of a bond
 * is affine in the load factor, sigma = s0 + lambda s1, tau = t0 + lambda t1
 * (t signed: the shear force's sign may change along the path).  The
 * smallest lambda >= lo at which |tau| reaches the envelope of Fig. 6
 * (the same envelope as bond_load_factor: tension line, compressive cap
 * tau = Cs + mu (-sigma)); lo itself when the bond is on or beyond it at
 * lo; INFINITY when never.  Wall bonds: sigma reaching Ct.  The path is
 * split where sigma or tau changes sign; on each piece the distance to
 * the envelope is linear in lambda. */
double bond_load_factor_affine(const bond_material *m, double s0, double t0, double s1, double t1,
                               int wall, double lo);

/* Eq. 3 along an affine path: the smallest lambda >= lo at which the
 * compressive normal force c0 + lambda c1 of one bond on a grain of radius
 * r reaches Cg pi r (lo when already there; INFINITY when never).  A
 * grain's factor is the smallest over its bonds (the largest of affine
 * forces first reaches the bound where one of them does). */
double grain_load_factor_affine(const bond_material *m, double radius, double c0, double c1,
                                double lo);

/* Mode of a failure reached along the ray (sigma1, tau1): MODE_TENSILE when
 * on the tension side with sigma/Ct >= tau/Cs, else MODE_SHEAR.  Wall bonds
 * are always MODE_TENSILE. */
int bond_failure_mode(const bond_material *m, double sigma1, double tau1, int wall);

/* Eq. 3: load factor at which a grain of radius r fractures, given the
 * largest compressive normal force fmax1 (> 0) on it under the unit load:
 * lambda fmax1 / (pi r) = Cg.  INFINITY when fmax1 <= 0. */
double grain_load_factor(const bond_material *m, double radius, double fmax1);

/* Current spring stiffness of a bond from its initial values, its state and,
 * for a shear-failed bond, which side of the normal law it is on
 * (tension_side: normal displacement opening).  Tensile / broken: both at
 * residual; shear: Ks (1 - shear_reduction), Kn unchanged in compression and
 * at residual in tension. */
void bond_stiffness(const bond_material *m, int state, int tension_side, double kn0, double ks0,
                    double *kn, double *ks);

/* The same with the number of shear failures nshear of the bond (>= 1 for
 * a shear-failed bond; bond_stiffness uses 1):
 *   intact:                 Kn0, Ks0
 *   shear-failed:           Kn0 in compression, residual Kn0 in tension;
 *                           Ks0 (1 - shear_reduction)^nshear
 *   tensile, broken, shear-broken: residual Kn0, residual Ks0, except with
 *                           --contact in compression (tension_side 0):
 *                           Kn = contact_stiffness Kn0 (frictionless contact). */
void bond_stiffness_n(const bond_material *m, int state, int tension_side, int nshear, double kn0,
                      double ks0, double *kn, double *ks);

/* Does the stiffness of a bond in this state depend on the sign of its
 * normal displacement (so the event loop must keep its side consistent)?
 * Shear-failed bonds always; broken ones with --contact. */
int bond_side_dependent(const bond_material *m, int state);

/* Is a bond in this state checked for failure?  Intact bonds always;
 * shear-failed ones with --shear-softening. */
int bond_checked(const bond_material *m, int state);

/* Can a bond in this state carry compression between its grains (so it
 * bears on them in Eq. 3 and is part of a load-bearing path)?  Intact and
 * shear-failed bonds; broken ones with --contact. */
int bond_bears_compression(const bond_material *m, int state);

/* State after a failure of the given mode (MODE_TENSILE or MODE_SHEAR) of a
 * bond in state `state` with nshear shear failures so far; *nshear is
 * updated.  Tensile: BOND_TENSILE.  Shear: BOND_SHEAR with one more shear
 * failure, or BOND_SHEAR_BROKEN once --shear-softening N shear failures are
 * reached. */
int bond_after_failure(const bond_material *m, int state, int mode, int *nshear);

/* ---- the frictional model (assemble --model frictional) ---- */

/* Cohesion left after n shear teeth: (N - n) / N of Ct and Cs (1 for the
 * paper's model and for n = 0). */
double bond_cohesion_factor(const bond_material *m, int nshear);

/* bond_load_factor with the cohesion of a bond with nshear shear failures
 * (the paper's model: bond_load_factor). */
double bond_load_factor_n(const bond_material *m, double sigma1, double tau1, int wall, int nshear);

/* Contact stiffness factor after `crushes` fractures (BOND_CRUSH_FACTOR^crushes;
 * 1 for the paper's model), the grain strength factor (BOND_CRUSH_FACTOR
 * once crushed) and whether such a grain is still checked. */
double bond_crush_factor(const bond_material *m, int crushes);
double grain_strength_factor(const bond_material *m, int crushes);
int grain_checked(const bond_material *m, int crushes);

/* Stiffness of a contact (BOND_CONTACT) whose grains have crushed `crushes`
 * times in all: opening (tension_side) residual Kn0 and residual Ks0;
 * closing contact_stiffness Kn0 c and, sticking, contact_stiffness Ks0 c,
 * c = BOND_CRUSH_FACTOR^crushes.  *ks_floor: the smallest secant tangential
 * stiffness of a slipping contact (residual Ks0). */
void bond_contact_stiffness(const bond_material *m, int tension_side, int crushes, double kn0,
                            double ks0, double *kn, double *ks_stick, double *ks_floor);

/* State of a bond of a grain that fractures under the model (the paper's:
 * bond_after_grain_fracture; the frictional model: every bond becomes a
 * contact). */
int bond_after_crush(const bond_material *m, int state);

/* ---- bond rotational resistance (assemble --bending) ---- */

/* Kr0 = bending Kn0 W^2 / 12 of a grain-grain bond (0 when --bending is 0):
 * the parallel bond's k_n I / A for a beam of width W and unit depth. */
double bond_bending_kr0(const bond_material *m, double kn0, double width);

/* Current Kr of a bond in `state`: Kr0 while intact, residual Kr0 after any
 * failure (tensile, shear tooth, crush, contact): the cement that resists
 * the relative rotation is what broke. */
double bond_bending_stiffness(const bond_material *m, int state, double kr0);

/* Load factor at which the parallel-bond tensile stress under the unit
 * load, sigma_b1 = f_n / W + 6 |M| / W^2 (M = Kr dtheta), reaches the
 * tensile strength c Ct (c = bond_cohesion_factor of nshear): c Ct /
 * sigma_b1, INFINITY when sigma_b1 <= 0.  The search takes the smaller of
 * this and bond_load_factor_n; a bond that fails at this one fails in
 * tension. */
double bond_bending_load_factor(const bond_material *m, double sigma_b1, int nshear);

#endif
