/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Material files: reader and writer (material.h). */
#include "material.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "joint.h"
#include "kvfile.h"
#include "stream.h"

void material_defaults(material_params *p)
{
    bond_material m;
    bond_material_defaults(&m);
    p->E = m.E, p->G = m.G, p->Ct = m.Ct, p->Cs = m.Cs, p->Cg = m.Cg;
    p->cement_ratio = 0;
    p->cement_ratio_line = 0;
    p->radius_factor = p->length_factor = 1;
    p->model = -1, p->model_line = 0;
    p->joint_elements = 0, p->bending = 0;
    p->joint_elements_line = p->bending_line = 0;
    p->have_friction = 0, p->friction = 0, p->friction_line = 0;
    p->have_units = 0;
    units_defaults(&p->units);
}

enum { K_E, K_G, K_CT, K_CS, K_CG, K_RATIO, K_RF, K_LF, K_N };
static const char *const keys[K_N] = {"E",            "G",             "Ct",           "Cs",
                                      "Cg",           "cement_ratio",  "radius_factor",
                                      "length_factor"};

/* One key of a material file (the bond factors, cement_ratio, flow's
 * factors, the units keys) at k->where. */
typedef struct {
    material_params *p;
    int seen[K_N], seen_model, seen_joint, seen_bending, seen_friction;
} material_ctx;

/* joint_elements N (an integer in [JOINT_ELEMENTS_MIN, MAX]), bending F
 * (in (0, BOND_BENDING_MAX], assemble --bending's range but 0) or friction
 * MU (in [0, BOND_FRICTION_MAX], assemble --friction's), at where. */
static dem_status material_model_param(material_ctx *c, kv_file *k, const char *key,
                                       const char *value, char *err, size_t errlen)
{
    int joint = strcmp(key, "joint_elements") == 0, fric = strcmp(key, "friction") == 0;
    if ((*(joint ? &c->seen_joint : fric ? &c->seen_friction : &c->seen_bending))++)
        return dem_fail(err, errlen, DEM_EDATA, "%s: key %s given twice", k->where, key);
    double v;
    int bad = !value || dem_parse_double(value, strlen(value), &v) != 0 || !isfinite(v);
    /* the ranges are the model's (lib/laws/bond.c); a file's bending is not 0 */
    if (fric)
        bad = bad || !bond_friction_ok(v);
    else
        bad = bad || !(joint ? bond_joint_elements_ok(v) : v > 0 && bond_bending_ok(v));
    if (bad)
        return dem_fail(err, errlen, DEM_EDATA, "%s: %s must be %s, not '%s'", k->where, key,
                        joint  ? "an integer in [" JOINT_ELEMENTS_RANGE "]"
                        : fric ? "in [0, " BOND_FRICTION_MAX_STR "]"
                               : "in (0, " BOND_BENDING_MAX_STR "]",
                        value ? value : "");
    if (joint)
        c->p->joint_elements = (int)v, c->p->joint_elements_line = k->line;
    else if (fric)
        c->p->have_friction = 1, c->p->friction = v, c->p->friction_line = k->line;
    else
        c->p->bending = v, c->p->bending_line = k->line;
    return DEM_OK;
}

/* model paper|frictional|flat-joint (BOND_MODEL_CHOICES), at where. */
static dem_status material_model_key(material_ctx *c, kv_file *k, const char *value,
                                     char *err, size_t errlen)
{
    if (c->seen_model++)
        return dem_fail(err, errlen, DEM_EDATA, "%s: key model given twice", k->where);
    if (bond_model_index(value) < 0)
        return dem_fail(err, errlen, DEM_EDATA,
                        "%s: model must be paper, frictional or flat-joint, not '%s'", k->where,
                        value ? value : "");
    c->p->model = bond_model_index(value);
    c->p->model_line = k->line;
    return DEM_OK;
}

static dem_status material_key(void *vctx, kv_file *k, const char *key, char *err,
                               size_t errlen)
{
    material_ctx *c = vctx;
    material_params *p = c->p;
    int *seen = c->seen;
    double *dest[K_N] = {&p->E,           &p->G,           &p->Ct,
                         &p->Cs,          &p->Cg,          &p->cement_ratio,
                         &p->radius_factor, &p->length_factor};
    const char *where = k->where;
    char *value = kv_word(k), *extra = kv_word(k);
    if (extra)
        return dem_fail(err, errlen, DEM_EDATA, "%s: one value expected after %s, found '%s' too",
                        where, key, extra);
    if (strcmp(key, "model") == 0)
        return material_model_key(c, k, value, err, errlen);
    if (strcmp(key, "joint_elements") == 0 || strcmp(key, "bending") == 0 ||
        strcmp(key, "friction") == 0)
        return material_model_param(c, k, key, value, err, errlen);
    int i = 0;
    while (i < K_N && strcmp(key, keys[i]) != 0)
        i++;
    dem_status st = DEM_OK;
    if (i == K_N) {
        if (units_parse_key(&p->units, key, value, where, &st, err, errlen)) {
            p->have_units = 1;
            return st;
        }
        return dem_fail(err, errlen, DEM_EDATA,
                        "%s: unknown key '%s' (known: E G Ct Cs Cg cement_ratio radius_factor "
                        "length_factor model joint_elements bending friction stiffness_unit_gpa "
                        "length_unit_mm viscosity_mpa_s layer_thickness_mm)",
                        where, key);
    }
    double v;
    if (seen[i]++)
        return dem_fail(err, errlen, DEM_EDATA, "%s: key %s given twice", where, key);
    if (!value || dem_parse_double(value, strlen(value), &v) != 0 || !isfinite(v) || v <= 0)
        return dem_fail(err, errlen, DEM_EDATA, "%s: %s must be a positive number, not '%s'",
                        where, key, value ? value : "");
    if (i == K_RATIO && v >= 1)
        return dem_fail(err, errlen, DEM_EDATA,
                        "%s: cement_ratio %g is not below 1 (a layer thinner than the grain "
                        "diameter)",
                        where, v);
    *dest[i] = v;
    if (i == K_RATIO)
        p->cement_ratio_line = k->line;
    return DEM_OK;
}

dem_status material_read(const char *path, material_params *p, char *err, size_t errlen)
{
    material_defaults(p);
    material_ctx c = {.p = p};
    long lines;
    dem_status st =
        kv_read(path, MATERIAL_MAGIC, "material", material_key, &c, &lines, err, errlen);
    for (int i = 0; st == DEM_OK && i <= K_CG; i++)
        if (!c.seen[i])
            st = dem_fail(err, errlen, DEM_EDATA, "%s:%ld: required key %s missing", path, lines,
                          keys[i]);
    if (st == DEM_OK && p->joint_elements && p->model != BOND_MODEL_FLAT_JOINT)
        st = dem_fail(err, errlen, DEM_EDATA, "%s:%ld: joint_elements needs the line model "
                      "flat-joint", path, p->joint_elements_line);
    if (st == DEM_OK && p->have_friction && p->model != BOND_MODEL_FRICTIONAL &&
        p->model != BOND_MODEL_FLAT_JOINT)
        st = dem_fail(err, errlen, DEM_EDATA, "%s:%ld: friction needs the line model "
                      "frictional or flat-joint (the paper model has no contact friction)", path,
                      p->friction_line);
    if (st == DEM_OK && p->bending > 0 && p->model == BOND_MODEL_FLAT_JOINT)
        st = dem_fail(err, errlen, DEM_EDATA, "%s:%ld: bending is not for model flat-joint (its "
                      "elements resist the rotation)", path, p->bending_line);
    return st;
}

int material_write(FILE *f, const material_params *p, const char *comment)
{
    char buf[40];
    fprintf(f, "%s 1\n", MATERIAL_MAGIC);
    if (comment) {
        const char *c = comment;
        while (*c) {
            const char *nl = strchr(c, '\n');
            size_t n = nl ? (size_t)(nl - c) : strlen(c);
            fprintf(f, "# %.*s\n", (int)n, c);
            c += n + (nl != NULL);
        }
    }
    if (p->model >= 0)
        fprintf(f, "model %s\n", bond_model_name(p->model));
    if (p->joint_elements > 0)
        fprintf(f, "joint_elements %d\n", p->joint_elements);
    if (p->bending > 0) {
        dem_fmt_double(buf, p->bending);
        fprintf(f, "bending %s\n", buf);
    }
    if (p->have_friction) {
        dem_fmt_double(buf, p->friction);
        fprintf(f, "friction %s\n", buf);
    }
    const double v[K_N] = {p->E,  p->G,           p->Ct,           p->Cs,
                           p->Cg, p->cement_ratio, p->radius_factor, p->length_factor};
    for (int k = 0; k < K_N; k++) {
        if (k == K_RATIO && !(p->cement_ratio > 0))
            continue;
        dem_fmt_double(buf, v[k]);
        fprintf(f, "%s %s\n", keys[k], buf);
    }
    if (p->have_units) {
        dem_fmt_double(buf, p->units.stiffness_unit_gpa);
        fprintf(f, "stiffness_unit_gpa %s\n", buf);
        dem_fmt_double(buf, p->units.length_unit_mm);
        fprintf(f, "length_unit_mm %s\n", buf);
        dem_fmt_double(buf, p->units.viscosity_mpa_s);
        fprintf(f, "viscosity_mpa_s %s\n", buf);
        if (p->units.layer_thickness_mm > 0) {
            dem_fmt_double(buf, p->units.layer_thickness_mm);
            fprintf(f, "layer_thickness_mm %s\n", buf);
        }
    }
    return ferror(f) ? -1 : 0;
}

void material_apply(const material_params *p, bond_material *mat)
{
    mat->E = p->E, mat->G = p->G, mat->Ct = p->Ct, mat->Cs = p->Cs, mat->Cg = p->Cg;
    mat->stiffness_scale = 1;
    if (p->joint_elements > 0)
        mat->joint_elements = p->joint_elements;
    if (p->bending > 0)
        mat->bending = p->bending;
    if (p->have_friction)
        mat->friction = p->friction;
}

void material_to_stream(dem_stream *s, const material_params *p, const dem_units *u)
{
    dem_unset(s, "material_radius_factor");
    dem_unset(s, "material_length_factor");
    units_unset_stream(s);
    if (p && p->radius_factor != 1)
        dem_set_double(s, "material_radius_factor", p->radius_factor);
    if (p && p->length_factor != 1)
        dem_set_double(s, "material_length_factor", p->length_factor);
    if (u)
        units_to_stream(s, u);
}

int material_flow_from_stream(const dem_stream *s, double *radius_factor, double *length_factor,
                              double *layer_thickness, char *err, size_t errlen)
{
    const char *key[2] = {"material_radius_factor", "material_length_factor"};
    double *dest[2] = {radius_factor, length_factor};
    for (int k = 0; k < 2; k++)
        if (dest[k] && dem_get(s, key[k])) {
            if (dem_get_double(s, key[k], dest[k], err, errlen) != 0)
                return -1;
            if (!(*dest[k] > 0)) {
                snprintf(err, errlen, "%s: header key %s must be positive", s->source, key[k]);
                return -1;
            }
        }
    dem_units u;
    int have = units_from_stream(s, &u, err, errlen);
    if (have < 0)
        return -1;
    if (have && layer_thickness && u.layer_thickness_mm > 0)
        *layer_thickness = u.layer_thickness_mm;
    return 0;
}

int material_check_layer(const dem_stream *s, const dem_units *u, char *err, size_t errlen)
{
    double t;
    if (!(u->layer_thickness_mm > 0) || !dem_get(s, "flow_layer_thickness"))
        return 0;
    if (dem_get_double(s, "flow_layer_thickness", &t, err, errlen) != 0)
        return -1;
    if (t == u->layer_thickness_mm)
        return 0;
    char a[40], b[40];
    dem_fmt_double(a, t);
    dem_fmt_double(b, u->layer_thickness_mm);
    snprintf(err, errlen, "%s: flow computed the permeability with layer thickness %s "
             "(flow_layer_thickness), the units give %s: run flow on a stream with these units "
             "(assemble --units or --material) or with --layer-thickness %s", s->source, a, b, b);
    return -1;
}
