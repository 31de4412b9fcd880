/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The mechanical model in the stream (mech.h): the material and loading
 * header keys written by assemble and read back by the tools after it, the
 * pins section, the springs and skeleton sections with the check that a
 * stream was not edited after assemble, and K in Matrix Market form. */
#include "mech.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "util.h"
#include "boundary.h"
#include "joint.h"

int mech_write_matrix_market(mech_system *m, FILE *fk, FILE *frhs)
{
    const int64_t *Kp = mech_K_colptr(m), *Ki = mech_K_rows(m);
    const double *Kx = mech_K_values(m);
    size_t n = m->ndof;
    char buf[32];
    fprintf(fk, "%%%%MatrixMarket matrix coordinate real symmetric\n");
    fprintf(fk, "%% K = TM^T KM TM (Eq. 5) of the intact specimen, pins included\n");
    fprintf(fk, "%zu %zu %ld\n", n, n, (long)Kp[n]);
    for (size_t j = 0; j < n; j++) {
        for (int64_t p = Kp[j]; p < Kp[j + 1]; p++) {
            dem_fmt_double(buf, Kx[p]);
            /* upper entry (i, j) written as the lower entry (j, i) */
            fprintf(fk, "%zu %ld %s\n", j + 1, (long)Ki[p] + 1, buf);
        }
    }
    fprintf(frhs, "%%%%MatrixMarket matrix array real general\n");
    fprintf(frhs, "%% unit load pattern F\n%zu 1\n", n);
    for (size_t j = 0; j < n; j++) {
        dem_fmt_double(buf, m->F[j]);
        fprintf(frhs, "%s\n", buf);
    }
    if (ferror(fk) || ferror(frhs)) {
        if (!errno)
            errno = EIO;
        return -1;
    }
    return 0;
}

static const char *const param_keys[] = {"material_e",
                                   "material_g",
                                   "material_ct",
                                   "material_cs",
                                   "material_cg",
                                   "material_stiffness_scale",
                                   "material_residual",
                                   "material_shear_reduction",
                                   "material_friction_slope",
                                   "loading_ratio"};

static double *param_slot(bond_material *mat, mech_options *o, int k)
{
    double *slots[] = {&mat->E,         &mat->G,
                       &mat->Ct,        &mat->Cs,
                       &mat->Cg,        &mat->stiffness_scale,
                       &mat->residual,  &mat->shear_reduction,
                       &mat->friction_slope, &o->ratio};
    return slots[k];
}

/* The material model's keys (assemble --model): material_model,
 * material_friction and material_shear_teeth, written only for the
 * frictional model (absent: the paper's rules). */
static void mech_model_params_to_stream(dem_stream *s, const bond_material *mat)
{
    if (mat->model == BOND_MODEL_FRICTIONAL) {
        dem_set(s, "material_model", "frictional");
        dem_set_double(s, "material_friction", mat->friction);
        dem_set_int(s, "material_shear_teeth", mat->shear_teeth);
    } else if (mat->model == BOND_MODEL_FLAT_JOINT) { /* an element fails once: no teeth */
        dem_set(s, "material_model", "flat-joint");
        dem_set_double(s, "material_friction", mat->friction);
        dem_unset(s, "material_shear_teeth");
    } else {
        dem_unset(s, "material_model");
        dem_unset(s, "material_friction");
        dem_unset(s, "material_shear_teeth");
    }
    if (mat->model == BOND_MODEL_FLAT_JOINT)
        dem_set_int(s, "material_joint_elements", mat->joint_elements);
    else
        dem_unset(s, "material_joint_elements");
}

static dem_status mech_model_params_from_stream(const dem_stream *s, bond_material *mat,
                                                char *err, size_t errlen)
{
    bond_material def;
    bond_material_defaults(&def);
    mat->model = def.model;
    mat->friction = def.friction;
    mat->shear_teeth = def.shear_teeth;
    const char *name = dem_get(s, "material_model");
    if (!name)
        return DEM_OK;
    if (bond_model_index(name) >= 0)
        mat->model = bond_model_index(name);
    else {
        snprintf(err, errlen, "%s: header key material_model is '%s', not one of %s", s->source,
                 name, BOND_MODEL_CHOICES);
        return DEM_EDATA;
    }
    if (dem_get(s, "material_friction") &&
        dem_get_double(s, "material_friction", &mat->friction, err, errlen) != 0)
        return DEM_EDATA;
    if (dem_get(s, "material_shear_teeth")) {
        long long v;
        if (dem_get_int(s, "material_shear_teeth", &v, err, errlen) != 0)
            return DEM_EDATA;
        if (v < 1 || v > 1000) {
            snprintf(err, errlen, "%s: header key material_shear_teeth is %lld, not in [1, 1000]",
                     s->source, v);
            return DEM_EDATA;
        }
        mat->shear_teeth = (int)v;
    }
    mat->joint_elements = def.joint_elements;
    if (mat->model == BOND_MODEL_FLAT_JOINT) {
        long long v;
        if (dem_get_int(s, "material_joint_elements", &v, err, errlen) != 0)
            return DEM_EDATA;
        if (v < JOINT_ELEMENTS_MIN || v > JOINT_ELEMENTS_MAX) {
            snprintf(err, errlen, "%s: header key material_joint_elements is %lld, not in [%s]",
                     s->source, v, JOINT_ELEMENTS_RANGE);
            return DEM_EDATA;
        }
        mat->joint_elements = (int)v;
    }
    return DEM_OK;
}

void mech_params_to_stream(dem_stream *s, const bond_material *mat, const mech_options *o)
{
    bond_material mm = *mat;
    mech_options oo = *o;
    for (int k = 0; k < 10; k++)
        dem_set_double(s, param_keys[k], *param_slot(&mm, &oo, k));
    dem_set(s, "loading", mech_loading_name(o->loading));
    if (o->loading == LOADING_CONFINED)
        dem_set_double(s, "loading_confinement", o->confinement);
    else
        dem_unset(s, "loading_confinement");
    /* options beyond the paper's rules: written only when on */
    /* (and removed when off: a stream assembled again without them) */
    mech_model_params_to_stream(s, mat);
    if (mat->contact) {
        dem_set_int(s, "material_contact", 1);
        dem_set_double(s, "material_contact_stiffness", mat->contact_stiffness);
    } else if (bond_model_coulomb(mat)) {
        dem_unset(s, "material_contact");
        dem_set_double(s, "material_contact_stiffness", mat->contact_stiffness);
    } else {
        dem_unset(s, "material_contact");
        dem_unset(s, "material_contact_stiffness");
    }
    if (mat->shear_softening > 0)
        dem_set_int(s, "material_shear_softening", mat->shear_softening);
    else
        dem_unset(s, "material_shear_softening");
    if (mat->stiffness_length == BOND_LENGTH_CENTRE)
        dem_set(s, "material_stiffness_length", "centre");
    else
        dem_unset(s, "material_stiffness_length");
    if (mat->bending > 0) /* --bending (docs/MODEL-bending.md) */
        dem_set_double(s, "material_bending", mat->bending);
    else
        dem_unset(s, "material_bending");
    /* written when on (absent: the fewer-than-two-bonds rule alone, as in
     * streams assembled before it existed) */
    if (o->mechanism_tol > 0)
        dem_set_double(s, "mechanism_tol", o->mechanism_tol);
    else
        dem_unset(s, "mechanism_tol");
    /* laboratory boundaries: written when not the paper's rigid, frictionless platens */
    if (o->sides == SIDES_MEMBRANE)
        dem_set(s, "loading_sides", boundary_sides_name(o->sides));
    else
        dem_unset(s, "loading_sides");
    if (o->platen_friction > 0)
        dem_set_double(s, "loading_platen_friction", o->platen_friction);
    else
        dem_unset(s, "loading_platen_friction");
}

/* The laboratory boundaries' header keys (absent: rigid, frictionless platens). */
static dem_status boundary_from_stream(const dem_stream *s, mech_options *o, char *err,
                                       size_t errlen)
{
    o->sides = SIDES_PLATEN;
    o->platen_friction = 0;
    const char *sd = dem_get(s, "loading_sides");
    if (sd && (o->sides = boundary_sides_index(sd)) < 0) {
        snprintf(err, errlen, "%s: header key loading_sides is '%s', not one of %s", s->source,
                 sd, SIDES_CHOICES);
        return DEM_EDATA;
    }
    if (dem_get(s, "loading_platen_friction")) {
        if (dem_get_double(s, "loading_platen_friction", &o->platen_friction, err, errlen) != 0)
            return DEM_EDATA;
        if (!boundary_platen_friction_ok(o->platen_friction)) {
            snprintf(err, errlen, "%s: header key loading_platen_friction is %g, not in [0, %g]",
                     s->source, o->platen_friction, BOUNDARY_PLATEN_FRICTION_MAX);
            return DEM_EDATA;
        }
    }
    return DEM_OK;
}

dem_status mech_params_from_stream(const dem_stream *s, bond_material *mat, mech_options *o,
                                   char *err, size_t errlen)
{
    dem_status bad_status;
    for (int k = 0; k < 10; k++) {
        if (!dem_get(s, param_keys[k])) {
            snprintf(err, errlen, "%s: missing header key %s (run assemble first)", s->source,
                     param_keys[k]);
            return DEM_EDATA;
        }
        if (dem_get_double(s, param_keys[k], param_slot(mat, o, k), err, errlen) != 0)
            return DEM_EDATA;
    }
    /* optional keys (absent: the paper's rules) */
    bond_material def;
    bond_material_defaults(&def);
    mat->contact = def.contact;
    mat->contact_stiffness = def.contact_stiffness;
    mat->shear_softening = def.shear_softening;
    const char *const opt_int[2] = {"material_contact", "material_shear_softening"};
    int *opt_dst[2] = {&mat->contact, &mat->shear_softening};
    for (int k = 0; k < 2; k++) {
        long long v;
        if (!dem_get(s, opt_int[k]))
            continue;
        if (dem_get_int(s, opt_int[k], &v, err, errlen) != 0)
            return DEM_EDATA;
        if (v < 0 || v > 1000) {
            snprintf(err, errlen, "%s: header key %s is %lld, not in [0, 1000]", s->source,
                     opt_int[k], v);
            return DEM_EDATA;
        }
        *opt_dst[k] = (int)v;
    }
    if (dem_get(s, "material_contact_stiffness") &&
        dem_get_double(s, "material_contact_stiffness", &mat->contact_stiffness, err, errlen) !=
            0)
        return DEM_EDATA;
    if (mech_model_params_from_stream(s, mat, err, errlen) != 0)
        return DEM_EDATA;
    mat->stiffness_length = def.stiffness_length;
    const char *sl = dem_get(s, "material_stiffness_length");
    if (sl) {
        if (strcmp(sl, "gap") == 0)
            mat->stiffness_length = BOND_LENGTH_GAP;
        else if (strcmp(sl, "centre") == 0)
            mat->stiffness_length = BOND_LENGTH_CENTRE;
        else {
            snprintf(err, errlen, "%s: header key material_stiffness_length is '%s', not one of "
                     "%s", s->source, sl, BOND_LENGTH_CHOICES);
            return DEM_EDATA;
        }
    }
    mat->bending = def.bending;
    if (dem_get(s, "material_bending") &&
        dem_get_double(s, "material_bending", &mat->bending, err, errlen) != 0)
        return -1;
    o->mechanism_tol = 0;
    if (dem_get(s, "mechanism_tol")) {
        if (dem_get_double(s, "mechanism_tol", &o->mechanism_tol, err, errlen) != 0)
            return DEM_EDATA;
        if (!(o->mechanism_tol >= 0 && o->mechanism_tol < 1)) {
            snprintf(err, errlen, "%s: header key mechanism_tol is %g, not in [0, 1)", s->source,
                     o->mechanism_tol);
            return DEM_EDATA;
        }
    }
    const char *ld = dem_get(s, "loading");
    o->loading = mech_loading_index(ld);
    if (o->loading < 0) {
        snprintf(err, errlen, "%s: header key loading is '%s', not one of %s", s->source,
                 ld ? ld : "(missing)", MECH_LOADING_CHOICES);
        return DEM_EDATA;
    }
    o->confinement = 0;
    if (o->loading == LOADING_CONFINED) {
        if (!dem_get(s, "loading_confinement")) {
            snprintf(err, errlen, "%s: missing header key loading_confinement (loading confined)",
                     s->source);
            return DEM_EDATA;
        }
        if (dem_get_double(s, "loading_confinement", &o->confinement, err, errlen) != 0)
            return DEM_EDATA;
        if (!(o->confinement >= 0 && o->confinement < 1e300)) {
            snprintf(err, errlen, "%s: header key loading_confinement is %g, not >= 0",
                     s->source, o->confinement);
            return DEM_EDATA;
        }
    }
    if ((bad_status = boundary_from_stream(s, o, err, errlen)) != DEM_OK)
        return bad_status;
    const char *bad = bond_material_check(mat);
    if (bad || !(o->ratio > 0)) {
        snprintf(err, errlen, "%s: bad material header: %s", s->source,
                 bad ? bad : "loading_ratio must be positive");
        return DEM_EDATA;
    }
    return DEM_OK;
}

dem_status mech_pins_from_stream(const dem_stream *s, mech_options *o, char *err,
                                 size_t errlen)
{
    o->npin = 0;
    o->pin_dof = NULL;
    o->pin_k = NULL;
    dem_section *pn = dem_find(s, "pins");
    if (!pn)
        return DEM_OK;
    int cd = dem_need_col(pn, "dof", 'i', err, errlen);
    int ck = cd < 0 ? -1 : dem_need_col(pn, "stiffness", 'f', err, errlen);
    if (ck < 0)
        return DEM_EDATA;
    int64_t *dof = xmalloc_array(pn->nrow, sizeof *dof);
    double *k = xmalloc_array(pn->nrow, sizeof *k);
    for (size_t r = 0; r < pn->nrow; r++) {
        dof[r] = DEM_I(pn, r, cd);
        k[r] = DEM_F(pn, r, ck);
        if (dof[r] < 0 || !(k[r] > 0) || !isfinite(k[r])) {
            free(dof);
            free(k);
            return dem_row_error(err, errlen, pn, r,
                                 "pin: dof %lld must be >= 0 and stiffness %g finite and > 0",
                                 (long long)DEM_I(pn, r, cd), DEM_F(pn, r, ck));
        }
    }
    o->npin = pn->nrow;
    o->pin_dof = dof;
    o->pin_k = k;
    return DEM_OK;
}

void mech_system_to_stream(dem_stream *s, const mech_system *m)
{
    dem_set_int(s, "dof_count", (long long)m->ndof);
    dem_set_int(s, "dof_top", (long long)m->dof_top);
    dem_set_int(s, "dof_right", (long long)m->dof_right);
    dem_section *sp = dem_new_section(s, "springs", "bond:i active:i kn:f ks:f", m->nbond);
    for (size_t k = 0; k < m->nbond; k++) {
        DEM_I(sp, k, 0) = (int64_t)k;
        DEM_I(sp, k, 1) = m->active[k];
        DEM_F(sp, k, 2) = m->kn0[k];
        DEM_F(sp, k, 3) = m->ks0[k];
    }
    dem_section *sk = dem_new_section(s, "skeleton", "grain:i dof:i status:i", m->ngrain);
    for (size_t g = 0; g < m->ngrain; g++) {
        DEM_I(sk, g, 0) = (int64_t)g;
        DEM_I(sk, g, 1) = m->gdof[g];
        DEM_I(sk, g, 2) = m->gstatus[g];
    }
    dem_section *pn = dem_new_section(s, "pins", "dof:i stiffness:f", m->npin);
    for (size_t p = 0; p < m->npin; p++) {
        DEM_I(pn, p, 0) = m->pin_dof[p];
        DEM_F(pn, p, 1) = m->pin_k[p];
    }
}

dem_status mech_check_stream(const dem_stream *s, const mech_system *m, char *err,
                             size_t errlen)
{
    dem_section *sp = dem_require(s, "springs", err, errlen);
    dem_section *sk = sp ? dem_require(s, "skeleton", err, errlen) : NULL;
    if (!sk)
        return DEM_EDATA;
    int ca = dem_need_col(sp, "active", 'i', err, errlen);
    int cn = ca < 0 ? -1 : dem_need_col(sp, "kn", 'f', err, errlen);
    int cs = cn < 0 ? -1 : dem_need_col(sp, "ks", 'f', err, errlen);
    int cd = cs < 0 ? -1 : dem_need_col(sk, "dof", 'i', err, errlen);
    if (cd < 0)
        return DEM_EDATA;
    char where[512];
    if (sp->nrow != m->nbond || sk->nrow != m->ngrain) {
        const dem_section *bad = sp->nrow != m->nbond ? sp : sk;
        if (bad->nrow > 0)
            dem_where(bad, 0, where, sizeof where);
        else
            snprintf(where, sizeof where, "%s", s->source);
        snprintf(err, errlen,
                 "%s: springs/skeleton have %zu/%zu rows for %zu bonds and %zu grains: the "
                 "stream changed after assemble (rerun assemble)",
                 where, sp->nrow, sk->nrow, m->nbond, m->ngrain);
        return DEM_EDATA;
    }
    for (size_t k = 0; k < m->nbond; k++) {
        if (DEM_I(sp, k, ca) != m->active[k] || DEM_F(sp, k, cn) != m->kn0[k] ||
            DEM_F(sp, k, cs) != m->ks0[k]) {
            dem_where(sp, k, where, sizeof where);
            snprintf(err, errlen,
                     "%s: spring of bond %zu does not match the bonds and material header: the "
                     "stream changed after assemble (rerun assemble)",
                     where, k);
            return DEM_EDATA;
        }
    }
    for (size_t g = 0; g < m->ngrain; g++) {
        if (DEM_I(sk, g, cd) != m->gdof[g]) {
            dem_where(sk, g, where, sizeof where);
            snprintf(err, errlen,
                     "%s: dof of grain %zu does not match the rebuilt skeleton: the stream "
                     "changed after assemble (rerun assemble)",
                     where, g);
            return DEM_EDATA;
        }
    }
    return DEM_OK;
}
