/* SPDX-License-Identifier: GPL-2.0-or-later */
/* assemble's choices before the build (assembly.h): the rules once, so
 * that a tool and a test reach them through one call. */
#include "assembly.h"

#include "event_options.h"
#include "joint.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>

void mech_options_defaults(mech_options *o)
{
    /* biaxial at axial/lateral 4 (section 5), AMD/METIS by size, the
     * mechanism tolerance of docs/MODEL-mechanics.md (Pruning) */
    *o = (mech_options){.loading = LOADING_BIAXIAL, .ratio = 4, .confinement = 0,
                        .ordering = 0, .mechanism_tol = 1e-2};
}

/* The options that belong to one material model, and the frictional
 * model's own default of --friction-slope (mu_b). */
static dem_status model_options(bond_material *mat, const assembly_given *given, char *err,
                                size_t errlen)
{
    bond_material def;
    bond_material_defaults(&def);
    int fj = mat->model == BOND_MODEL_FLAT_JOINT;
    if (!fj) {
        if (given->joint_elements)
            return dem_fail(err, errlen, DEM_EUSAGE, "--joint-elements needs --model flat-joint");
        mat->joint_elements = 0;
    } else {
        if (mat->joint_elements == 0) /* not from the option table (calibrate's requests) */
            mat->joint_elements = JOINT_ELEMENTS_DEFAULT;
        if (given->shear_teeth)
            return dem_fail(err, errlen, DEM_EUSAGE,
                            "--shear-teeth is the frictional model's (a flat joint's element "
                            "fails once)");
        if (mat->bending > 0)
            return dem_fail(err, errlen, DEM_EUSAGE,
                            "--bending is not for --model flat-joint (its elements resist the "
                            "rotation: docs/MODEL-flat-joint.md)");
    }
    if (!bond_model_coulomb(mat)) {
        if (!mat->contact && mat->contact_stiffness != def.contact_stiffness)
            return dem_fail(err, errlen, DEM_EUSAGE,
                            "--contact-stiffness needs --contact or --model frictional");
        if (given->friction)
            return dem_fail(err, errlen, DEM_EUSAGE, "--friction needs --model frictional");
        if (given->shear_teeth)
            return dem_fail(err, errlen, DEM_EUSAGE, "--shear-teeth needs --model frictional");
        return DEM_OK;
    }
    if (mat->contact)
        return dem_fail(err, errlen, DEM_EUSAGE,
                        "--contact is the paper model's option (--model frictional has its own "
                        "contacts)");
    if (mat->shear_softening)
        return dem_fail(err, errlen, DEM_EUSAGE,
                        "--shear-softening is the paper model's option (--model frictional has "
                        "--shear-teeth)");
    if (!given->friction_slope)
        mat->friction_slope = BOND_FRICTIONAL_SLOPE_DEFAULT;
    return DEM_OK;
}

dem_status bond_material_finish(bond_material *mat, mech_options *mo,
                                const assembly_given *given, assembly_files *files, char *err,
                                size_t errlen)
{
    dem_status st;
    files->have_units = 0;
    if (given->material_path) {
        bond_material def;
        bond_material_defaults(&def);
        if (mat->E != def.E || mat->G != def.G || mat->Ct != def.Ct || mat->Cs != def.Cs ||
            mat->Cg != def.Cg || mat->stiffness_scale != def.stiffness_scale)
            return dem_fail(err, errlen, DEM_EUSAGE,
                            "--material sets E G Ct Cs Cg: not with --E, --G, --Ct, --Cs, --Cg "
                            "or --stiffness-scale");
        if (material_read(given->material_path, &files->mp, err, errlen) != DEM_OK)
            return DEM_EDATA;
        /* the model the material was calibrated for (its `model` line; a
         * file without one leaves --model's): the file's parameters belong
         * to it, so another --model is refused */
        const material_params *mp = &files->mp;
        if (mp->model >= 0 && given->model && mat->model != mp->model)
            return dem_fail(err, errlen, DEM_EUSAGE,
                            "--model %s: the material file %s:%ld is calibrated for model %s "
                            "(leave out --model, or give --model %s)",
                            bond_model_name(mat->model), given->material_path, mp->model_line,
                            bond_model_name(mp->model), bond_model_name(mp->model));
        if (mp->model >= 0)
            mat->model = mp->model;
        if ((mp->joint_elements > 0 && given->joint_elements) ||
            (mp->bending > 0 && mat->bending > 0))
            return dem_fail(err, errlen, DEM_EUSAGE,
                            "--material %s sets %s: not with --%s", given->material_path,
                            mp->bending > 0 ? "bending" : "joint_elements",
                            mp->bending > 0 ? "bending" : "joint-elements");
        material_apply(mp, mat);
        if (mp->have_units)
            files->units = mp->units, files->have_units = 1;
    }
    /* after the material file, whose model decides which options belong */
    if ((st = model_options(mat, given, err, errlen)) != DEM_OK)
        return st;
    if (given->units_path) {
        if (units_read(given->units_path, &files->units, err, errlen) != DEM_OK)
            return DEM_EDATA;
        files->have_units = 1;
    }
    if (given->confinement &&
        (st = event_confinement_parse(given->confinement, files->have_units ? &files->units : NULL,
                                      &mo->confinement, err, errlen)) != DEM_OK)
        return st;
    if (mo->confinement != 0 && mo->loading != LOADING_CONFINED)
        return dem_fail(err, errlen, DEM_EUSAGE, "--confinement needs --loading confined");
    if (given->ratio && mo->loading != LOADING_BIAXIAL)
        return dem_fail(err, errlen, DEM_EUSAGE,
                        "--ratio is the biaxial loading's (axial over lateral stress): not with "
                        "--loading %s", mech_loading_name(mo->loading));
    return DEM_OK;
}

dem_status assembly_check_cement_ratio(const assembly_files *files, const char *material_path,
                                       const dem_stream *s, char *err, size_t errlen)
{
    const material_params *mp = &files->mp;
    if (!material_path || !(mp->cement_ratio > 0))
        return DEM_OK;
    const char *cr = dem_get(s, "cement_ratio");
    double ratio;
    char want[40];
    dem_fmt_double(want, mp->cement_ratio);
    if (!cr || dem_parse_double(cr, strlen(cr), &ratio) != 0 || ratio != mp->cement_ratio)
        return dem_fail(err, errlen, DEM_EDATA,
                        "%s:%ld: cement_ratio %s of the material file does not match the "
                        "stream's %s (cement --ratio %s)",
                        material_path, mp->cement_ratio_line, want, cr ? cr : "(none)", want);
    return DEM_OK;
}

dem_status assembly_write_matrix_market(mech_system *m, const char *mm_path,
                                        const char *rhs_path, char *err, size_t errlen)
{
    char rhs_buf[4096];
    if (!rhs_path) {
        snprintf(rhs_buf, sizeof rhs_buf, "%s.rhs", mm_path);
        rhs_path = rhs_buf;
    }
    FILE *fk = fopen(mm_path, "w"), *fr = fk ? fopen(rhs_path, "w") : NULL;
    if (!fk || !fr) {
        int e = errno;
        if (fk)
            fclose(fk);
        return dem_fail(err, errlen, DEM_EDATA, "cannot write %s: %s", fk ? rhs_path : mm_path,
                        strerror(e));
    }
    int bad = mech_write_matrix_market(m, fk, fr);
    bad |= fclose(fk) != 0;
    bad |= fclose(fr) != 0;
    if (bad)
        return dem_fail(err, errlen, DEM_EDATA, "error writing %s: %s", mm_path,
                        strerror(errno ? errno : EIO));
    return DEM_OK;
}
