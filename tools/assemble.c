/* SPDX-License-Identifier: GPL-2.0-or-later */
/* assemble: turn a cemented specimen into a model stream: material and
 * loading header keys, the springs of every bond (Eq. 2), the skeleton of
 * load-bearing grains with their degrees of freedom, the pins of unloaded
 * rigid modes; --matrix-market writes the initial K (Eq. 5) and the unit
 * load for an outside solver.  The body is the assemble module (lib/tool_assemble.c), the
 * mechanics lib/mech.c. */
#include <stdio.h>

#include "assembly.h"
#include "bond.h"
#include "joint.h"
#include "mech.h"
#include "modules.h"
#include "opt.h"
#include "tool.h"
#include "util.h"
#include "boundary.h"

/* What assemble is told besides the request. */
typedef struct {
    int stats, format;
} assemble_args;

static void parse_options(int argc, char **argv, assemble_request *rq, assemble_args *a,
                          char **pos)
{
    assemble_request_defaults(rq);
    bond_material *mat = &rq->mat;
    mech_options *mo = &rq->mo;
    *a = (assemble_args){0};
    const opt_spec opts[] = {
        {"E", OPT_DOUBLE, &mat->E, OPT_DEST, "normal stiffness factor of the bonds (Eq. 2, Table 2)",
         1e-300, 1e300, NULL},
        {"G", OPT_DOUBLE, &mat->G, OPT_DEST, "shear stiffness factor of the bonds (Eq. 2, Table 2)",
         1e-300, 1e300, NULL},
        {"Ct", OPT_DOUBLE, &mat->Ct, OPT_DEST, "bond tensile strength (Fig. 6, Table 2)", 1e-300,
         1e300, NULL},
        {"Cs", OPT_DOUBLE, &mat->Cs, OPT_DEST, "bond pure-shear strength (Fig. 6, Table 2)", 1e-300,
         1e300, NULL},
        {"Cg", OPT_DOUBLE, &mat->Cg, OPT_DEST, "grain tensile strength (Eq. 3, Table 2)", 1e-300,
         1e300, NULL},
        {"stiffness-scale", OPT_DOUBLE, &mat->stiffness_scale, OPT_DEST,
         "K/K0: factor on E and G, not on the strengths (Fig. 13)", 1e-6, 1e6, NULL},
        {"residual", OPT_DOUBLE, &mat->residual, OPT_DEST,
         "stiffness fraction left after a tensile failure (section 4.3.1)", 1e-12, 0.5, NULL},
        {"shear-reduction", OPT_DOUBLE, &mat->shear_reduction, OPT_DEST,
         "fraction of Ks removed by a shear failure (section 4.3.1: 50-90%)", 0.5, 0.9, NULL},
        {"friction-slope", OPT_DOUBLE, &mat->friction_slope, OPT_DEST,
         "slope mu of the compressive branch tau = Cs + mu (-sigma) of the envelope", 0, 100,
         NULL},
        {"contact", OPT_FLAG, &mat->contact, NULL,
         "a broken bond is a frictionless contact: Kn in compression (not the paper's rule; "
         "docs/MODEL-frictional.md)",
         0, -1, NULL},
        {"contact-stiffness", OPT_DOUBLE, &mat->contact_stiffness, OPT_DEST,
         "--contact: normal stiffness of a closed contact, times the bond's initial Kn", 1e-6,
         1e6, NULL},
        {"shear-softening", OPT_INT, &mat->shear_softening, OPT_DEST,
         "N > 0: a shear-failed bond is checked again, Ks x (1 - shear reduction) each time, "
         "broken at the N-th (0: the paper's rule)",
         0, 1000, NULL},
        {"stiffness-length", OPT_CHOICE, &mat->stiffness_length, "gap",
         "the L of Kn = E W / L, Ks = G W / L (Eq. 2): gap (the paper's) or centre distance "
         "(docs/MODEL.md)", 0, -1, BOND_LENGTH_CHOICES},
        {"material", OPT_STRING, &rq->given.material_path, NULL,
         "material file (calibrate's, docs/FORMAT.md): its E G Ct Cs Cg, model and units "
         "instead of the options; its cement_ratio must match the stream's", 0, -1, NULL},
        {"units", OPT_STRING, &rq->given.units_path, NULL,
         "units file (docs/MODEL-units.md): write the header keys units_* that map the "
         "dimensionless values to GPa, MPa, mm and millidarcy (absent: dimensionless only)",
         0, -1, NULL},
        {"model", OPT_CHOICE, &mat->model, "paper",
         "material model: paper (section 4.3.1), frictional (Coulomb contacts, shear teeth; "
         "docs/MODEL-frictional.md) or flat-joint (each bond a flat interface of elements that "
         "fail one by one and resist the rotation; docs/MODEL-flat-joint.md)",
         0, -1, BOND_MODEL_CHOICES},
        {"joint-elements", OPT_INT, &mat->joint_elements, JOINT_ELEMENTS_DEFAULT_STR,
         "--model flat-joint: elements of each bond's interface, each a bond row of width W / n "
         "with its own springs and strength", JOINT_ELEMENTS_MIN, JOINT_ELEMENTS_MAX, NULL},
        {"friction", OPT_DOUBLE, &mat->friction, OPT_DEST,
         "--model frictional or flat-joint: friction coefficient mu of the contacts (a flat "
         "joint's broken elements), |fs| <= mu |fn|", 0, BOND_FRICTION_MAX,
         NULL},
        {"rolling-friction", OPT_DOUBLE, &mat->rolling_friction, OPT_DEST,
         "--model frictional or flat-joint: the contacts that form in the run (load-step "
         "--geometry updated) resist rolling, k_r = k_s rbar^2 up to mu_r rbar f_n (PFC's "
         "rolling-resistance linear model; 0: they roll freely; docs/MODEL-flat-joint.md)", 0,
         BOND_ROLLING_FRICTION_MAX, NULL},
        {"shear-teeth", OPT_INT, &mat->shear_teeth, OPT_DEST,
         "--model frictional: shear failures that remove a bond's cohesion, the N-th leaving a "
         "frictional contact", 1, 1000, NULL},
        {"bending", OPT_DOUBLE, &mat->bending, OPT_DEST,
         "rotational stiffness Kr = F Kn W^2 / 12 of the intact grain-grain bonds and their "
         "bending stress in the tensile check (0: none; docs/MODEL-bending.md)", 0,
         BOND_BENDING_MAX, NULL},
        {"loading", OPT_CHOICE, &mo->loading, OPT_DEST, "loading case", 0, -1,
         MECH_LOADING_CHOICES},
        {"ratio", OPT_DOUBLE, &mo->ratio, OPT_DEST, "biaxial: axial over lateral stress", 1e-6, 1e6,
         NULL},
        {"confinement", OPT_STRING, &rq->given.confinement, NULL,
         "confined: the confining stress held on both platens (the stream's stress units, or "
         "a number and MPa with --units or --material, e.g. 5MPa) [default 0]", 0, -1, NULL},
        {"sides", OPT_CHOICE, &mo->sides, OPT_DEST,
         "lateral boundary: rigid frictionless platens (the paper's), or a membrane, a uniform "
         "pressure on the boundary grains (docs/MODEL-boundaries.md)", 0, -1, SIDES_CHOICES},
        {"platen-friction", OPT_DOUBLE, &mo->platen_friction, OPT_DEST,
         "Coulomb friction mu of every platen contact, whose failed bonds then lift off in "
         "tension (0: frictionless; needs load-step --geometry updated)", 0,
         BOUNDARY_PLATEN_FRICTION_MAX, NULL},
        {"mechanism-tol", OPT_DOUBLE, &mo->mechanism_tol, OPT_DEST,
         "prune as mechanisms the grains whose springs' geometric conditioning is below this "
         "(0: only grains with fewer than two bonds; docs/MODEL-mechanics.md)", 0, 0.5, NULL},
        {"ordering", OPT_CHOICE, &mo->ordering, OPT_DEST,
         "fill-reducing ordering of CHOLMOD for the rigid-mode detection (auto: amd below "
         "200000 dofs, metis from there)", 0, -1, ORDERING_CHOICES},
        {"matrix-market", OPT_STRING, &rq->mm_path, NULL,
         "write the initial K (real symmetric coordinate) to this file", 0, -1, NULL},
        {"rhs", OPT_STRING, &rq->rhs_path, NULL,
         "write the unit load vector here (default: the --matrix-market name + .rhs)", 0, -1,
         NULL},
        TOOL_OPT_STATS(&a->stats),
        TOOL_OPT_FORMAT(&a->format, "as the input"),
        TOOL_OPT_END,
    };
    const opt_table table = {
        "assemble", "[options] [FILE]",
        "Read a cemented specimen (grains, bonds) and write the model stream load-step needs: "
        "header keys material_* and loading*, sections springs (bond, active, kn, ks), "
        "skeleton (grain, dof, status 0 load-bearing / 1 rattler / 2 mechanism) and pins "
        "(dof, stiffness).  Platens are rigid, frictionless unless --platen-friction makes their "
        "contacts frictional (--sides membrane: the lateral ones a membrane); the bottom and "
        "left ones are held.  --contact and --shear-softening are options beyond the paper's rules "
        "(header keys material_contact, material_contact_stiffness, material_shear_softening, "
        "material_stiffness_length, written only when on).  Other sections pass through.",
        opts, 1};
    opt_parse(&table, argc, argv, pos);
    if (rq->rhs_path && !rq->mm_path)
        die(EXIT_USAGE, "--rhs needs --matrix-market");
    rq->given.friction = opt_given(argc, argv, "friction");
    rq->given.shear_teeth = opt_given(argc, argv, "shear-teeth");
    rq->given.friction_slope = opt_given(argc, argv, "friction-slope");
    rq->given.ratio = opt_given(argc, argv, "ratio");
    rq->given.model = opt_given(argc, argv, "model");
    rq->given.joint_elements = opt_given(argc, argv, "joint-elements");
}

int main(int argc, char **argv)
{
    assemble_request rq;
    assemble_args a;
    char *pos[1] = {NULL};
    parse_options(argc, argv, &rq, &a, pos);
    const module_io io = {pos[0], a.format, a.stats, argc, argv};
    char err[1200];
    tool_exit_on(assemble_module(&rq, &io, NULL, NULL, err, sizeof err), err);
    return 0;
}
