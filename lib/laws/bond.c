/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The bond law (see bond.h): Eq. 2 stiffness, the Fig. 6 envelope and the
 * load factor to reach it, Eq. 3 grain fracture, failure classes and the
 * degradation rules of section 4.3.1.  docs/MODEL-mechanics.md explains the
 * interpretation of each rule. */
#include "bond.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

#include "joint.h"

void bond_material_defaults(bond_material *m)
{
    /* Table 2 of the paper */
    m->E = 200;
    m->G = 400;
    m->Ct = 10;
    m->Cs = 20;
    m->Cg = 80;
    m->stiffness_scale = 1;
    m->residual = 1e-3;      /* section 4.3.1: "0.001 times the initial values" */
    m->shear_reduction = 0.7; /* section 4.3.1: "from 50% to 90%" */
    m->friction_slope = 0;
    m->contact = 0;           /* the paper: broken bonds carry nothing */
    m->contact_stiffness = 1;
    m->shear_softening = 0;   /* the paper: a shear-failed bond is not checked again */
    m->stiffness_length = BOND_LENGTH_GAP; /* the paper: L is the gap (floored at l_min) */
    m->model = BOND_MODEL_PAPER;
    m->friction = 0.5;        /* --model frictional only */
    m->shear_teeth = 3;       /* --model frictional only */
    m->bending = 0;           /* the paper: no rotational resistance of a bond */
    m->joint_elements = 0;    /* --model flat-joint only */
    m->rolling_friction = 0;  /* the paper: contacts that form roll freely */
}

const char *bond_model_name(int model)
{
    return model == BOND_MODEL_FRICTIONAL   ? "frictional"
           : model == BOND_MODEL_FLAT_JOINT ? "flat-joint"
                                            : "paper";
}

int bond_model_index(const char *name)
{
    static const char *const names[] = {"paper", "frictional", "flat-joint"};
    for (int k = 0; k < 3; k++)
        if (name && strcmp(name, names[k]) == 0)
            return k;
    return -1;
}

int bond_model_coulomb(const bond_material *m)
{
    return m->model == BOND_MODEL_FRICTIONAL || m->model == BOND_MODEL_FLAT_JOINT;
}

int bond_joint_elements_ok(double n)
{
    return n == floor(n) && n >= JOINT_ELEMENTS_MIN && n <= JOINT_ELEMENTS_MAX;
}

int bond_bending_ok(double f) { return f >= 0 && f <= BOND_BENDING_MAX; }

int bond_friction_ok(double mu) { return mu >= 0 && mu <= BOND_FRICTION_MAX; }

const char *bond_material_check(const bond_material *m)
{
    if (!(m->E > 0 && isfinite(m->E)))
        return "E must be positive (material_e)";
    if (!(m->G > 0 && isfinite(m->G)))
        return "G must be positive (material_g)";
    if (!(m->Ct > 0 && isfinite(m->Ct)))
        return "Ct must be positive (material_ct)";
    if (!(m->Cs > 0 && isfinite(m->Cs)))
        return "Cs must be positive (material_cs)";
    if (!(m->Cg > 0 && isfinite(m->Cg)))
        return "Cg must be positive (material_cg)";
    if (!(m->stiffness_scale > 0 && isfinite(m->stiffness_scale)))
        return "the stiffness scale must be positive (material_stiffness_scale)";
    if (!(m->residual >= 1e-12 && m->residual < 1))
        return "the residual stiffness fraction must be in [1e-12, 1) (material_residual)";
    if (!(m->shear_reduction >= 0 && m->shear_reduction < 1))
        return "the shear reduction must be in [0, 1) (material_shear_reduction)";
    if (!(m->friction_slope >= 0 && isfinite(m->friction_slope)))
        return "the friction slope must be >= 0 (material_friction_slope)";
    if (m->contact != 0 && m->contact != 1)
        return "contact must be 0 or 1 (material_contact)";
    if (!(m->contact_stiffness > 0 && m->contact_stiffness <= 1e6))
        return "the contact stiffness must be in (0, 1e6] (material_contact_stiffness)";
    if (!(m->shear_softening >= 0 && m->shear_softening <= 1000))
        return "shear softening must be in [0, 1000] (material_shear_softening)";
    if (m->stiffness_length != BOND_LENGTH_GAP && m->stiffness_length != BOND_LENGTH_CENTRE)
        return "the stiffness length must be gap or centre (material_stiffness_length)";
    if (m->model != BOND_MODEL_PAPER && m->model != BOND_MODEL_FRICTIONAL &&
        m->model != BOND_MODEL_FLAT_JOINT)
        return "the model must be paper, frictional or flat-joint (material_model)";
    if (m->model == BOND_MODEL_FLAT_JOINT ? !bond_joint_elements_ok(m->joint_elements)
                                          : m->joint_elements != 0)
        return "the joint elements must be in [" JOINT_ELEMENTS_RANGE "] (flat-joint model only) (material_joint_elements)";
    if (m->model == BOND_MODEL_FLAT_JOINT && m->bending > 0)
        return "the flat-joint model's elements resist the rotation (no --bending)";
    if (!bond_friction_ok(m->friction))
        return "the friction must be in [0, " BOND_FRICTION_MAX_STR "] (material_friction)";
    if (!(m->shear_teeth >= 1 && m->shear_teeth <= 1000))
        return "the shear teeth must be in [1, 1000] (material_shear_teeth)";
    if (!bond_bending_ok(m->bending))
        return "the bending factor must be in [0, " BOND_BENDING_MAX_STR "] (material_bending)";
    if (!(m->rolling_friction >= 0 && m->rolling_friction <= BOND_ROLLING_FRICTION_MAX))
        return "the rolling friction must be in [0, " BOND_ROLLING_FRICTION_MAX_STR
               "] (material_rolling_friction)";
    if (m->rolling_friction > 0 && !bond_model_coulomb(m))
        return "the rolling friction is the frictional and flat-joint models' (their contacts' "
               "shear stiffness sets the rolling spring's)";
    if (bond_model_coulomb(m) && (m->contact || m->shear_softening))
        return "the frictional and flat-joint models have their own contacts (no --contact, "
               "--shear-softening)";
    return NULL;
}

double bond_stiffness_length(const bond_material *m, double length, double centre_distance)
{
    return m->stiffness_length == BOND_LENGTH_CENTRE ? centre_distance : length;
}

/* Eq. 2 */
double bond_kn(const bond_material *m, double width, double length)
{
    return m->stiffness_scale * m->E * width / length;
}

/* Eq. 2 */
double bond_ks(const bond_material *m, double width, double length)
{
    return m->stiffness_scale * m->G * width / length;
}

/* Fig. 6.  Tension side (sigma > 0): the straight line sigma/Ct + tau/Cs = 1
 * from (Ct, 0) to (0, Cs).  Compression side: tau = Cs + mu (-sigma), a flat
 * cap at Cs for mu = 0 (our reading of "bi-linear").  Along the ray
 * (lambda a, lambda b):
 *   a > 0:  lambda (a/Ct + b/Cs) = 1
 *   a <= 0: lambda b = Cs - mu lambda a  ->  lambda = Cs / (b + mu a). */
double bond_load_factor(const bond_material *m, double sigma1, double tau1, int wall)
{
    double a = sigma1, b = fabs(tau1);
    if (wall)
        return a > 0 ? m->Ct / a : INFINITY;
    if (a > 0)
        return 1.0 / (a / m->Ct + b / m->Cs);
    double den = b + m->friction_slope * a;
    return den > 0 ? m->Cs / den : INFINITY;
}

int bond_failure_mode(const bond_material *m, double sigma1, double tau1, int wall)
{
    if (wall)
        return MODE_TENSILE;
    if (sigma1 > 0 && sigma1 / m->Ct >= fabs(tau1) / m->Cs)
        return MODE_TENSILE;
    return MODE_SHEAR;
}

/* Eq. 3: f_n / (pi r_g) >= C_g with f_n = lambda fmax1. */
double grain_load_factor(const bond_material *m, double radius, double fmax1)
{
    if (!(fmax1 > 0))
        return INFINITY;
    return m->Cg * 3.14159265358979323846 * radius / fmax1;
}

void bond_stiffness(const bond_material *m, int state, int tension_side, double kn0, double ks0,
                    double *kn, double *ks)
{
    bond_stiffness_n(m, state, tension_side, state == BOND_SHEAR ? 1 : 0, kn0, ks0, kn, ks);
}

void bond_stiffness_n(const bond_material *m, int state, int tension_side, int nshear, double kn0,
                      double ks0, double *kn, double *ks)
{
    switch (state) {
    case BOND_CONTACT: { /* sticking, no crushed grain (events.c settles slip and crushes) */
        double floor;
        bond_contact_stiffness(m, tension_side, 0, kn0, ks0, kn, ks, &floor);
        break;
    }
    case BOND_TENSILE:
    case BOND_BROKEN:
    case BOND_SHEAR_BROKEN:
        /* section 4.3.1: "0.001 times the initial values"; --contact: the
         * grains still touch through the broken cement, so closing the gap
         * below its initial width is resisted (no friction, no tension).
         * The law stays homogeneous (f = K dn, kink at dn = 0), as the
         * proportional load factor of section 4.3.3 needs. */
        *kn = (m->contact && !tension_side ? m->contact_stiffness : m->residual) * kn0;
        *ks = m->residual * ks0;
        break;
    case BOND_SHEAR:
        /* "eliminated for additional tensile displacement": a residual keeps
         * K positive definite */
        *kn = tension_side ? m->residual * kn0 : kn0;
        *ks = ks0;
        for (int i = 0; i < (nshear > 0 ? nshear : 1); i++)
            *ks = (1 - m->shear_reduction) * *ks;
        break;
    default:
        *kn = kn0;
        *ks = ks0;
        break;
    }
}

int bond_side_dependent(const bond_material *m, int state)
{
    if (state == BOND_SHEAR || state == BOND_CONTACT)
        return 1;
    return m->contact && (state == BOND_TENSILE || state == BOND_BROKEN ||
                          state == BOND_SHEAR_BROKEN);
}

int bond_checked(const bond_material *m, int state)
{
    return state == BOND_INTACT ||
           (state == BOND_SHEAR && (m->shear_softening > 0 || m->model == BOND_MODEL_FRICTIONAL));
    /* flat-joint: an element fails once (BOND_CONTACT), BOND_SHEAR never occurs */
}

int bond_bears_compression(const bond_material *m, int state)
{
    return state == BOND_INTACT || state == BOND_SHEAR || state == BOND_CONTACT || m->contact;
}

int bond_after_failure(const bond_material *m, int state, int mode, int *nshear)
{
    int fric = m->model == BOND_MODEL_FRICTIONAL;
    /* flat-joint (Potyondy 2012): a bonded element that fails in tension or
     * shear is unbonded at once, a Coulomb contact */
    if (m->model == BOND_MODEL_FLAT_JOINT)
        return BOND_CONTACT;
    if (mode != MODE_SHEAR)
        return fric ? BOND_CONTACT : BOND_TENSILE;
    if (state == BOND_INTACT)
        *nshear = 0;
    ++*nshear;
    if (fric)
        return *nshear >= m->shear_teeth ? BOND_CONTACT : BOND_SHEAR;
    if (m->shear_softening > 0 && *nshear >= m->shear_softening)
        return BOND_SHEAR_BROKEN;
    return BOND_SHEAR;
}

const char *bond_mode_name(int mode)
{
    static const char *const name[] = {"none", "tensile", "shear", "grain", "stability", "contact",
                                       "instability"};
    return mode >= MODE_TENSILE && mode <= MODE_INSTABILITY ? name[mode] : name[0];
}

int bond_mode_is_crack(int mode)
{
    return mode == MODE_TENSILE || mode == MODE_SHEAR || mode == MODE_GRAIN;
}

/* Distance past the envelope, f = |tau| - h(sigma), on one piece of the
 * path where the signs of sigma and tau are fixed (tension_branch, st):
 * f = c0 + c1 lambda.  h = Cs (1 - sigma / Ct) on the tension side, Cs +
 * mu (-sigma) on the compression side (Fig. 6; bond_load_factor). */
static void envelope_piece(const bond_material *m, double s0, double t0, double s1, double t1,
                           int tension_branch, double st, double *c0, double *c1)
{
    if (tension_branch) {
        *c0 = st * t0 - m->Cs + m->Cs * s0 / m->Ct;
        *c1 = st * t1 + m->Cs * s1 / m->Ct;
    } else {
        *c0 = st * t0 - m->Cs + m->friction_slope * s0;
        *c1 = st * t1 + m->friction_slope * s1;
    }
}

double bond_load_factor_affine(const bond_material *m, double s0, double t0, double s1, double t1,
                               int wall, double lo)
{
    if (wall) {
        if (s0 + lo * s1 >= m->Ct)
            return lo;
        return s1 > 0 ? fmax(lo, (m->Ct - s0) / s1) : INFINITY;
    }
    /* the pieces: breakpoints where sigma or tau is zero, above lo */
    double bp[3];
    int nb = 0;
    if (s1 != 0 && -s0 / s1 > lo)
        bp[nb++] = -s0 / s1;
    if (t1 != 0 && -t0 / t1 > lo)
        bp[nb++] = -t0 / t1;
    if (nb == 2 && bp[1] < bp[0]) {
        double t = bp[0];
        bp[0] = bp[1], bp[1] = t;
    }
    bp[nb] = INFINITY;
    double a = lo;
    for (int piece = 0; piece <= nb; piece++) {
        double b = bp[piece];
        /* the signs inside the piece: at its middle, or beyond every
         * breakpoint the sign of the slope (of the value when flat) */
        int tension;
        double st;
        if (isfinite(b)) {
            double mid = 0.5 * (a + b);
            tension = s0 + mid * s1 > 0;
            st = t0 + mid * t1 >= 0 ? 1 : -1;
        } else {
            tension = s1 != 0 ? s1 > 0 : s0 > 0;
            st = t1 != 0 ? (t1 > 0 ? 1 : -1) : (t0 >= 0 ? 1 : -1);
        }
        double c0, c1;
        envelope_piece(m, s0, t0, s1, t1, tension, st, &c0, &c1);
        if (c0 + c1 * a >= 0)
            return a;
        if (c1 > 0) {
            double root = -c0 / c1;
            if (root <= b)
                return fmax(root, a);
        }
        a = b;
    }
    return INFINITY;
}

double grain_load_factor_affine(const bond_material *m, double radius, double c0, double c1,
                                double lo)
{
    double limit = m->Cg * 3.14159265358979323846 * radius; /* Eq. 3 */
    if (c0 + lo * c1 >= limit)
        return lo;
    return c1 > 0 ? fmax(lo, (limit - c0) / c1) : INFINITY;
}

int bond_after_grain_fracture(int state)
{
    return state == BOND_INTACT || state == BOND_SHEAR ? BOND_BROKEN : state;
}

/* ---- the frictional model (docs/MODEL-frictional.md, "The frictional model") ---- */

double bond_cohesion_factor(const bond_material *m, int nshear)
{
    if (m->model != BOND_MODEL_FRICTIONAL || nshear <= 0)
        return 1;
    if (nshear >= m->shear_teeth)
        return 0;
    return (double)(m->shear_teeth - nshear) / m->shear_teeth;
}

/* Fig. 6 with the cohesion (Ct, Cs) times c: tension side
 * lambda (a/(c Ct) + b/(c Cs)) = 1; compression side lambda b = c Cs - mu_b
 * lambda a.  The friction slope is not reduced: a tooth loses cohesion,
 * not friction. */
double bond_load_factor_n(const bond_material *m, double sigma1, double tau1, int wall, int nshear)
{
    double c = bond_cohesion_factor(m, nshear);
    if (c == 1)
        return bond_load_factor(m, sigma1, tau1, wall);
    if (!(c > 0))
        return INFINITY;
    bond_material r = *m;
    r.Ct *= c;
    r.Cs *= c;
    return bond_load_factor(&r, sigma1, tau1, wall);
}

double bond_crush_factor(const bond_material *m, int crushes)
{
    if (!bond_model_coulomb(m) || crushes <= 0)
        return 1;
    return pow(BOND_CRUSH_FACTOR, crushes);
}

double grain_strength_factor(const bond_material *m, int crushes)
{
    return bond_model_coulomb(m) && crushes > 0 ? BOND_CRUSH_FACTOR : 1;
}

int grain_checked(const bond_material *m, int crushes)
{
    if (!bond_model_coulomb(m))
        return crushes == 0;
    return crushes < BOND_CRUSH_MAX;
}

void bond_contact_stiffness(const bond_material *m, int tension_side, int crushes, double kn0,
                            double ks0, double *kn, double *ks_stick, double *ks_floor)
{
    double c = bond_crush_factor(m, crushes);
    *ks_floor = m->residual * ks0;
    if (tension_side) { /* open: no normal force, so no friction */
        *kn = m->residual * kn0;
        *ks_stick = *ks_floor;
        return;
    }
    *kn = m->contact_stiffness * c * kn0;
    *ks_stick = m->contact_stiffness * c * ks0;
    if (*ks_stick < *ks_floor)
        *ks_stick = *ks_floor;
}

int bond_after_crush(const bond_material *m, int state)
{
    if (!bond_model_coulomb(m))
        return bond_after_grain_fracture(state);
    return BOND_CONTACT;
}

double bond_bending_kr0(const bond_material *m, double kn0, double width)
{
    return m->bending > 0 ? m->bending * kn0 * width * width / 12 : 0;
}

double bond_bending_stiffness(const bond_material *m, int state, double kr0)
{
    return state == BOND_INTACT ? kr0 : m->residual * kr0;
}

double bond_bending_load_factor(const bond_material *m, double sigma_b1, int nshear)
{
    double c = bond_cohesion_factor(m, nshear);
    if (!(sigma_b1 > 0) || !(c > 0))
        return INFINITY;
    return c * m->Ct / sigma_b1;
}
