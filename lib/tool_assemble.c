/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The assemble module (modules.h): the rules of the options and the
 * material files (bond_material_finish), the stream's grains and bonds,
 * the material file's cement ratio against the stream's, the build of K
 * (lib/mech.c), the Matrix Market export, and the model stream: header
 * keys material_* and loading*, sections springs, skeleton, pins.
 * assemble's main() and calibrate's tests both run it. */
#include "modules.h"

#include <string.h>

#include "material.h"
#include "model.h"
#include "tool.h"

void assemble_request_defaults(assemble_request *rq)
{
    memset(rq, 0, sizeof *rq);
    bond_material_defaults(&rq->mat);
    mech_options_defaults(&rq->mo);
    rq->platen_bond_scale = 1;
}

/* The --stats lines of the build. */
static void print_stats(FILE *f, const void *m) { mech_print_build_stats(f, m); }

/* platen_bond_scale: the platen bonds (b < 0: a wall) that many times
 * wider than cement made them, in the bond set the build reads and in the
 * stream's bonds section (header key platen_bond_scale, which the bonds'
 * reader checks the widths against), so that load-step's build from the
 * stream is the same.  Relative to the stream's key: assembling again
 * never widens twice, and scale 1 gives the cement's widths back. */
static dem_status scale_platen_bonds(dem_stream *s, bond_set *b, double scale, char *err,
                                     size_t errlen)
{
    double now = 1;
    if (dem_get(s, MODEL_PLATEN_BOND_SCALE) &&
        dem_get_double(s, MODEL_PLATEN_BOND_SCALE, &now, err, errlen) != DEM_OK)
        return DEM_EDATA;
    if (scale == now)
        return DEM_OK;
    if (!(scale >= 1 && scale <= MODEL_PLATEN_BOND_SCALE_MAX))
        return dem_fail(err, errlen, DEM_EUSAGE, "platen bond scale %g is not in [1, %g]",
                        scale, MODEL_PLATEN_BOND_SCALE_MAX);
    for (size_t k = 0; k < b->n; k++)
        if (b->b[k] < 0)
            b->width[k] *= scale / now; /* powers of 2 (CAL_GLUE_FACTOR): exact */
    bonds_to_stream(s, b);
    if (scale == 1)
        dem_unset(s, MODEL_PLATEN_BOND_SCALE);
    else
        dem_set_double(s, MODEL_PLATEN_BOND_SCALE, scale);
    return DEM_OK;
}

/* The flat-joint model's elements (lib/laws/joint.h): n < 0 joins the
 * elements of a stream assembled before as flat-joint into its cement
 * bonds (in b and in the stream: assembling again starts from the cement
 * bonds; nothing to do for a stream without elements), n 0 leaves b
 * alone, n > 0 splits every grain-grain bond of b into n elements, in b
 * and in the stream's bonds section. */
static dem_status joint_bonds(dem_stream *s, bond_set *b, int n)
{
    bond_set out;
    if (n == 0 || (n < 0 && !b->joint))
        return DEM_OK;
    if (n < 0)
        bonds_join_elements(b, &out);
    else
        bonds_split_joints(b, n, &out);
    bond_set_free(b);
    *b = out;
    bonds_to_stream(s, b);
    return DEM_OK;
}

dem_status assemble_module(const assemble_request *rq, const module_io *io, dem_stream *mem,
                           double *t_build, char *err, size_t errlen)
{
    bond_material mat = rq->mat;
    mech_options mo = rq->mo;
    assembly_files files;
    dem_status st = bond_material_finish(&mat, &mo, &rq->given, &files, err, errlen);
    if (st != DEM_OK)
        return st;
    double t0 = dem_seconds();
    dem_stream own, *s = mem;
    if (io) {
        s = &own;
        if ((st = dem_read_path(s, io->input, err, errlen)) != DEM_OK)
            return st;
    }
    grain_set g = {0};
    bond_set b = {0};
    mech_system m;
    int built = 0;
    if ((st = grains_from_stream(s, &g, 1, err, errlen)) != DEM_OK ||
        (st = bonds_from_stream(s, &g, &b, err, errlen)) != DEM_OK ||
        (st = assembly_check_cement_ratio(&files, rq->given.material_path, s, err, errlen)) !=
            DEM_OK)
        goto done;
    if ((st = joint_bonds(s, &b, -1)) != DEM_OK ||
        (st = scale_platen_bonds(s, &b, rq->platen_bond_scale, err, errlen)) != DEM_OK ||
        (st = joint_bonds(s, &b, mat.model == BOND_MODEL_FLAT_JOINT ? mat.joint_elements : 0)) !=
            DEM_OK)
        goto done;
    double tb = dem_seconds();
    st = mech_build(&m, &g, &b, &mat, &mo, err, errlen);
    if (t_build)
        *t_build = dem_seconds() - tb;
    if (st != DEM_OK)
        goto done;
    built = 1;
    if (rq->mm_path &&
        (st = assembly_write_matrix_market(&m, rq->mm_path, rq->rhs_path, err, errlen)) != DEM_OK)
        goto done;
    mech_params_to_stream(s, &mat, &mo);
    material_to_stream(s, rq->given.material_path ? &files.mp : NULL,
                       files.have_units ? &files.units : NULL);
    mech_system_to_stream(s, &m);
    /* new springs and material: what was computed from the old goes */
    if (io)
        tool_finish(s, io->format, io->argc, io->argv, io->stats, print_stats, &m, t0);
    else
        dem_drop_downstream(s, "assemble", NULL, 0);
done:
    if (built)
        mech_free(&m);
    bond_set_free(&b);
    grain_set_free(&g);
    if (io)
        dem_stream_free(s);
    return st;
}
