/* SPDX-License-Identifier: GPL-2.0-or-later */
/* assemble: turn a cemented specimen into a model stream: material and
 * loading header keys, the springs of every bond (Eq. 2), the skeleton of
 * load-bearing grains with their degrees of freedom, the pins of unloaded
 * rigid modes; --matrix-market writes the initial K (Eq. 5) and the unit
 * load for an outside solver.  The mechanics are in lib/mech.c. */
#include <errno.h>
#include <stdio.h>
#include <string.h>

#include "bond.h"
#include "event_options.h"
#include "material.h"
#include "mech.h"
#include "model.h"
#include "opt.h"
#include "stream.h"
#include "tool.h"
#include "units.h"
#include "util.h"

/* The options that belong to one material model, and the frictional
 * model's own default of --friction-slope (mu_b). */
static void model_options(bond_material *mat, int argc, char **argv)
{
    bond_material def;
    bond_material_defaults(&def);
    if (mat->model != BOND_MODEL_FRICTIONAL) {
        if (!mat->contact && mat->contact_stiffness != def.contact_stiffness)
            die(EXIT_USAGE, "--contact-stiffness needs --contact or --model frictional");
        if (opt_given(argc, argv, "friction"))
            die(EXIT_USAGE, "--friction needs --model frictional");
        if (opt_given(argc, argv, "shear-teeth"))
            die(EXIT_USAGE, "--shear-teeth needs --model frictional");
        return;
    }
    if (mat->contact)
        die(EXIT_USAGE, "--contact is the paper model's option (--model frictional has its own "
                        "contacts)");
    if (mat->shear_softening)
        die(EXIT_USAGE, "--shear-softening is the paper model's option (--model frictional has "
                        "--shear-teeth)");
    if (!opt_given(argc, argv, "friction-slope"))
        mat->friction_slope = BOND_FRICTIONAL_SLOPE_DEFAULT;
}

int main(int argc, char **argv)
{
    bond_material mat;
    mech_options mo = {0};
    const char *mm_path = NULL, *rhs_path = NULL, *material_path = NULL, *units_path = NULL;
    const char *confinement = "0";
    int stats, format, ordering = 0;
    const opt_spec opts[] = {
        {"E", OPT_DOUBLE, &mat.E, OPT_DEST, "normal stiffness factor of the bonds (Eq. 2, Table 2)",
         1e-300, 1e300, NULL},
        {"G", OPT_DOUBLE, &mat.G, OPT_DEST, "shear stiffness factor of the bonds (Eq. 2, Table 2)",
         1e-300, 1e300, NULL},
        {"Ct", OPT_DOUBLE, &mat.Ct, OPT_DEST, "bond tensile strength (Fig. 6, Table 2)", 1e-300,
         1e300, NULL},
        {"Cs", OPT_DOUBLE, &mat.Cs, OPT_DEST, "bond pure-shear strength (Fig. 6, Table 2)", 1e-300,
         1e300, NULL},
        {"Cg", OPT_DOUBLE, &mat.Cg, OPT_DEST, "grain tensile strength (Eq. 3, Table 2)", 1e-300,
         1e300, NULL},
        {"stiffness-scale", OPT_DOUBLE, &mat.stiffness_scale, OPT_DEST,
         "K/K0: factor on E and G, not on the strengths (Fig. 13)", 1e-6, 1e6, NULL},
        {"residual", OPT_DOUBLE, &mat.residual, OPT_DEST,
         "stiffness fraction left after a tensile failure (section 4.3.1)", 1e-12, 0.5, NULL},
        {"shear-reduction", OPT_DOUBLE, &mat.shear_reduction, OPT_DEST,
         "fraction of Ks removed by a shear failure (section 4.3.1: 50-90%)", 0.5, 0.9, NULL},
        {"friction-slope", OPT_DOUBLE, &mat.friction_slope, OPT_DEST,
         "slope mu of the compressive branch tau = Cs + mu (-sigma) of the envelope", 0, 100,
         NULL},
        {"contact", OPT_FLAG, &mat.contact, NULL,
         "a broken bond is a frictionless contact: Kn in compression (not the paper's rule; "
         "docs/MODEL-options.md)",
         0, -1, NULL},
        {"contact-stiffness", OPT_DOUBLE, &mat.contact_stiffness, OPT_DEST,
         "--contact: normal stiffness of a closed contact, times the bond's initial Kn", 1e-6,
         1e6, NULL},
        {"shear-softening", OPT_INT, &mat.shear_softening, OPT_DEST,
         "N > 0: a shear-failed bond is checked again, Ks x (1 - shear reduction) at each "
         "shear failure, broken at the N-th (0: the paper's rule, never checked again)",
         0, 1000, NULL},
        {"stiffness-length", OPT_CHOICE, &mat.stiffness_length, "gap",
         "the L in Kn = E W / L, Ks = G W / L (Eq. 2): gap = the bond's length max(gap, l_min), "
         "the paper's rule; centre = the centre distance (centre to wall for wall bonds), finite "
         "as grains touch, as PFC and YADE use (header key material_stiffness_length, written "
         "only for centre; docs/MODEL.md)", 0, -1, BOND_LENGTH_CHOICES},
        {"material", OPT_STRING, &material_path, NULL,
         "material file (calibrate's; docs/FORMAT.md): its E G Ct Cs Cg replace --E --G --Ct "
         "--Cs --Cg and --stiffness-scale, its cement_ratio must match the stream's, its units "
         "keys are written as with --units", 0, -1, NULL},
        {"units", OPT_STRING, &units_path, NULL,
         "units file (docs/MODEL-units.md): write the header keys units_* that map the "
         "dimensionless values to GPa, MPa, mm and millidarcy (absent: dimensionless only)",
         0, -1, NULL},
        {"model", OPT_CHOICE, &mat.model, "paper",
         "material model: paper = the paper's rules (section 4.3.1); frictional = broken "
         "elements are unilateral Coulomb contacts, intact bonds have the Coulomb compressive "
         "branch (--friction-slope, default 0.5 for this model), shear failure in --shear-teeth "
         "teeth, crushed grains crush again (header keys material_model, material_friction, "
         "material_shear_teeth, written only for frictional; docs/MODEL-options.md)",
         0, -1, BOND_MODEL_CHOICES},
        {"friction", OPT_DOUBLE, &mat.friction, OPT_DEST,
         "--model frictional: friction coefficient mu of the contacts, |fs| <= mu |fn|", 0, 10,
         NULL},
        {"shear-teeth", OPT_INT, &mat.shear_teeth, OPT_DEST,
         "--model frictional: shear failures that remove a bond's cohesion, Ct and Cs x "
         "(N - n) / N and Ks x (1 - shear reduction) after the n-th; the N-th leaves a "
         "frictional contact", 1, 1000, NULL},
        {"bending", OPT_DOUBLE, &mat.bending, OPT_DEST,
         "rotational resistance of the intact grain-grain bonds: Kr = F Kn W^2 / 12 on the "
         "relative rotation of the two grains, the parallel-bond tensile stress f_n / W + "
         "6 |M| / W^2 in the tensile check, Kr at residual after any failure (Potyondy & "
         "Cundall 2004; 0: none, the paper's rules; header key material_bending, written only "
         "when nonzero; docs/MODEL-options.md)", 0, 1e6, NULL},
        {"loading", OPT_CHOICE, &mo.loading, "biaxial", "loading case", 0, -1,
         MECH_LOADING_CHOICES},
        {"ratio", OPT_DOUBLE, &mo.ratio, "4", "biaxial: axial over lateral stress", 1e-6, 1e6,
         NULL},
        {"confinement", OPT_STRING, &confinement, "0",
         "confined: the confining stress held on both platens while the axial load is raised "
         "(the stream's stress units, or a number and MPa with --units or --material, e.g. 5MPa; "
         "header key loading_confinement)", 0, -1, NULL},
        {"mechanism-tol", OPT_DOUBLE, &mo.mechanism_tol, "1e-2",
         "prune as mechanisms the grains whose springs' geometric conditioning (smallest over "
         "largest eigenvalue, unit stiffness) is below this, and statically determinate linkages "
         "of minimally supported grains (Maxwell count; 0: only grains with fewer than two "
         "bonds, the rule before; docs/MODEL-mechanics.md)", 0, 0.5, NULL},
        {"ordering", OPT_CHOICE, &ordering, "auto",
         "fill-reducing ordering of CHOLMOD for the rigid-mode detection (auto: amd below "
         "200000 dofs, metis from there)", 0, -1, ORDERING_CHOICES},
        {"matrix-market", OPT_STRING, &mm_path, NULL,
         "write the initial K (real symmetric coordinate) to this file", 0, -1, NULL},
        {"rhs", OPT_STRING, &rhs_path, NULL,
         "write the unit load vector here (default: the --matrix-market name + .rhs)", 0, -1,
         NULL},
        TOOL_OPT_STATS(&stats),
        TOOL_OPT_FORMAT(&format, "as the input"),
        TOOL_OPT_END,
    };
    const opt_table table = {
        "assemble", "[options] [FILE]",
        "Read a cemented specimen (grains, bonds) and write the model stream load-step needs: "
        "header keys material_* and loading*, sections springs (bond, active, kn, ks), "
        "skeleton (grain, dof, status 0 load-bearing / 1 rattler / 2 mechanism) and pins "
        "(dof, stiffness).  Platens are rigid and frictionless; the bottom and left ones are "
        "held.  --contact and --shear-softening are options beyond the paper's rules "
        "(header keys material_contact, material_contact_stiffness, material_shear_softening, "
        "material_stiffness_length, written only when on).  Other sections pass through.",
        opts, 1};
    bond_material_defaults(&mat);
    char *pos[1] = {NULL};
    opt_parse(&table, argc, argv, pos);
    if (rhs_path && !mm_path)
        die(EXIT_USAGE, "--rhs needs --matrix-market");
    model_options(&mat, argc, argv);
    mo.ordering = ordering;
    char uerr[1200];
    material_params mp;
    dem_units units;
    int have_units = 0;
    if (material_path) {
        bond_material def;
        bond_material_defaults(&def);
        if (mat.E != def.E || mat.G != def.G || mat.Ct != def.Ct || mat.Cs != def.Cs ||
            mat.Cg != def.Cg || mat.stiffness_scale != def.stiffness_scale)
            die(EXIT_USAGE, "--material sets E G Ct Cs Cg: not with --E, --G, --Ct, --Cs, --Cg "
                            "or --stiffness-scale");
        if (material_read(material_path, &mp, uerr, sizeof uerr) != DEM_OK)
            die(EXIT_DATA, "%s", uerr);
        material_apply(&mp, &mat);
        if (mp.have_units)
            units = mp.units, have_units = 1;
    }
    if (units_path) {
        if (units_read(units_path, &units, uerr, sizeof uerr) != DEM_OK)
            die(EXIT_DATA, "%s", uerr);
        have_units = 1;
    }
    tool_exit_on(event_confinement_parse(confinement, have_units ? &units : NULL,
                                         &mo.confinement, uerr, sizeof uerr), uerr);
    if (mo.confinement != 0 && mo.loading != LOADING_CONFINED)
        die(EXIT_USAGE, "--confinement needs --loading confined");
    if (opt_given(argc, argv, "ratio") && mo.loading != LOADING_BIAXIAL)
        die(EXIT_USAGE, "--ratio is the biaxial loading's (axial over lateral stress): not with "
                        "--loading %s", mech_loading_name(mo.loading));
    double t0 = dem_seconds();

    dem_stream s;
    dem_stream_init(&s);
    tool_read(&s, pos[0]);
    char err[1024];
    grain_set g;
    bond_set b;
    tool_exit_on(grains_from_stream(&s, &g, 1, err, sizeof err), err);
    tool_exit_on(bonds_from_stream(&s, &g, &b, err, sizeof err), err);
    if (material_path && mp.cement_ratio > 0) {
        const char *cr = dem_get(&s, "cement_ratio");
        double ratio;
        char want[40];
        dem_fmt_double(want, mp.cement_ratio);
        if (!cr || dem_parse_double(cr, strlen(cr), &ratio) != 0 || ratio != mp.cement_ratio)
            die(EXIT_DATA, "%s:%ld: cement_ratio %s of the material file does not match the "
                           "stream's %s (cement --ratio %s)",
                material_path, mp.cement_ratio_line, want, cr ? cr : "(none)", want);
    }
    mech_system m;
    tool_exit_on(mech_build(&m, &g, &b, &mat, &mo, err, sizeof err), err);
    if (mm_path) {
        char rhs_buf[4096];
        if (!rhs_path) {
            snprintf(rhs_buf, sizeof rhs_buf, "%s.rhs", mm_path);
            rhs_path = rhs_buf;
        }
        FILE *fk = fopen(mm_path, "w"), *fr = fk ? fopen(rhs_path, "w") : NULL;
        if (!fk || !fr)
            die(EXIT_DATA, "cannot write %s: %s", fk ? rhs_path : mm_path, strerror(errno));
        int bad = mech_write_matrix_market(&m, fk, fr);
        bad |= fclose(fk) != 0;
        bad |= fclose(fr) != 0;
        if (bad)
            die(EXIT_DATA, "error writing %s: %s", mm_path, strerror(errno ? errno : EIO));
    }
    mech_params_to_stream(&s, &mat, &mo);
    material_to_stream(&s, material_path ? &mp : NULL, have_units ? &units : NULL);
    mech_system_to_stream(&s, &m);
    /* new springs and material: what was computed from the old goes */
    char dropped_names[256];
    size_t dropped = dem_drop_downstream(&s, "assemble", dropped_names, sizeof dropped_names);
    if (stats) {
        mech_print_build_stats(dem_stats_stream(), &m);
        stat_int("dropped_sections", (long long)dropped);
        if (dropped)
            stat_str("dropped", dropped_names);
    }
    tool_write(&s, format, argc, argv);
    if (stats)
        stat_double("seconds", dem_seconds() - t0);
    mech_free(&m);
    bond_set_free(&b);
    grain_set_free(&g);
    dem_stream_free(&s);
    return 0;
}
