/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Physical units of the model's values (units.h, docs/MODEL-units.md).
 * Strain, Poisson's ratio and angles are dimensionless in both. */
#include "units.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "kvfile.h"

/* the exact round trip needs a significand wider than a double's by a few
 * bits (x86-64's 80-bit long double has 64) */
_Static_assert(LDBL_MANT_DIG >= DBL_MANT_DIG + 8, "long double too narrow for exact unit round trips");

void units_defaults(dem_units *u)
{
    u->stiffness_unit_gpa = 1;
    u->length_unit_mm = 1;
    u->viscosity_mpa_s = 1;
    u->layer_thickness_mm = 0;
}

static const char *const unit_keys[] = {"stiffness_unit_gpa", "length_unit_mm", "viscosity_mpa_s",
                                        "layer_thickness_mm"};

int units_parse_key(dem_units *u, const char *key, const char *value, const char *where,
                    dem_status *st, char *err, size_t errlen)
{
    double *dest[] = {&u->stiffness_unit_gpa, &u->length_unit_mm, &u->viscosity_mpa_s,
                      &u->layer_thickness_mm};
    for (int k = 0; k < 4; k++) {
        if (strcmp(key, unit_keys[k]) != 0)
            continue;
        double v;
        *st = DEM_OK;
        if (!value || dem_parse_double(value, strlen(value), &v) != 0 || !isfinite(v) ||
            v <= 0) {
            snprintf(err, errlen, "%s: %s must be a positive number, not '%s'", where, key,
                     value ? value : "");
            *st = DEM_EDATA;
        } else
            *dest[k] = v;
        return 1;
    }
    return 0;
}

typedef struct {
    dem_units *u;
    int seen[4];
} units_ctx;

/* One line of a units file, at k->where. */
static dem_status units_line(void *vctx, kv_file *kf, const char *key, char *err,
                             size_t errlen)
{
    units_ctx *c = vctx;
    char *value = kv_word(kf), *extra = kv_word(kf);
    const char *where = kf->where;
    int k = 0;
    while (k < 4 && strcmp(key, unit_keys[k]) != 0)
        k++;
    if (k == 4)
        return dem_fail(err, errlen, DEM_EDATA,
                        "%s: unknown key '%s' (known: stiffness_unit_gpa length_unit_mm "
                        "viscosity_mpa_s layer_thickness_mm)",
                        where, key);
    if (c->seen[k]++)
        return dem_fail(err, errlen, DEM_EDATA, "%s: key %s given twice", where, key);
    if (extra)
        return dem_fail(err, errlen, DEM_EDATA, "%s: one value expected after %s, found '%s' too",
                        where, key, extra);
    dem_status st = DEM_OK;
    units_parse_key(c->u, key, value, where, &st, err, errlen);
    return st;
}

dem_status units_read(const char *path, dem_units *u, char *err, size_t errlen)
{
    units_defaults(u);
    units_ctx c = {.u = u};
    return kv_read(path, NULL, "units", units_line, &c, NULL, err, errlen);
}

static const char *const header_keys[] = {"units_stiffness_gpa", "units_length_mm",
                                          "units_viscosity_mpa_s", "units_layer_thickness_mm"};

void units_to_stream(dem_stream *s, const dem_units *u)
{
    dem_set_double(s, header_keys[0], u->stiffness_unit_gpa);
    dem_set_double(s, header_keys[1], u->length_unit_mm);
    dem_set_double(s, header_keys[2], u->viscosity_mpa_s);
    dem_set_double(s, header_keys[3], u->layer_thickness_mm);
}

void units_unset_stream(dem_stream *s)
{
    for (int k = 0; k < 4; k++)
        dem_unset(s, header_keys[k]);
}

int units_from_stream(const dem_stream *s, dem_units *u, char *err, size_t errlen)
{
    units_defaults(u);
    if (!dem_get(s, header_keys[0]))
        return 0;
    double *dest[] = {&u->stiffness_unit_gpa, &u->length_unit_mm, &u->viscosity_mpa_s,
                      &u->layer_thickness_mm};
    for (int k = 0; k < 4; k++) {
        if (dem_get_double(s, header_keys[k], dest[k], err, errlen) != 0)
            return -1;
        if (!(*dest[k] > 0) && k < 3) {
            snprintf(err, errlen, "%s: header key %s must be positive", s->source, header_keys[k]);
            return -1;
        }
    }
    return 1;
}

/* One model stress unit is stiffness_unit_gpa GPa = 1000 x that in MPa. */
long double units_stress_to_mpa(const dem_units *u, double x)
{
    return (long double)x * ((long double)u->stiffness_unit_gpa * 1000.0L);
}
double units_stress_from_mpa(const dem_units *u, long double mpa)
{
    return (double)(mpa / ((long double)u->stiffness_unit_gpa * 1000.0L));
}
long double units_modulus_to_gpa(const dem_units *u, double x)
{
    return (long double)x * (long double)u->stiffness_unit_gpa;
}
double units_modulus_from_gpa(const dem_units *u, long double gpa)
{
    return (double)(gpa / (long double)u->stiffness_unit_gpa);
}
/* k in model mm^2: (length unit in m)^2 = (length_unit_mm 1e-3)^2 */
static long double perm_m2_factor(const dem_units *u)
{
    long double l = (long double)u->length_unit_mm * 1e-3L;
    return l * l;
}
long double units_perm_to_m2(const dem_units *u, double k)
{
    return (long double)k * perm_m2_factor(u);
}
long double units_perm_to_md(const dem_units *u, double k)
{
    return (long double)k * (perm_m2_factor(u) / UNITS_MILLIDARCY_M2);
}
double units_perm_from_md(const dem_units *u, long double md)
{
    return (double)(md / (perm_m2_factor(u) / UNITS_MILLIDARCY_M2));
}
long double units_length_to_mm(const dem_units *u, double x)
{
    return (long double)x * (long double)u->length_unit_mm;
}
double units_length_from_mm(const dem_units *u, long double mm)
{
    return (double)(mm / (long double)u->length_unit_mm);
}

int units_column_kind(const char *name)
{
    static const char *const stress[] = {"axial_stress", "lateral_stress"};
    static const char *const perm[] = {"kyy", "kxx"};
    static const char *const length[] = {"x",      "y",     "r",        "width",  "length",
                                         "gap",    "radius", "ux",      "uy",     "u_bottom",
                                         "u_top",  "u_left", "u_right"};
    for (size_t k = 0; k < sizeof stress / sizeof *stress; k++)
        if (strcmp(name, stress[k]) == 0)
            return UNITS_STRESS;
    for (size_t k = 0; k < sizeof perm / sizeof *perm; k++)
        if (strcmp(name, perm[k]) == 0)
            return UNITS_PERM;
    for (size_t k = 0; k < sizeof length / sizeof *length; k++)
        if (strcmp(name, length[k]) == 0)
            return UNITS_LENGTH;
    return UNITS_NONE;
}

const char *units_kind_suffix(int kind)
{
    return kind == UNITS_STRESS ? "MPa" : kind == UNITS_PERM ? "mD" : kind == UNITS_LENGTH ? "mm" : "";
}

long double units_convert(const dem_units *u, int kind, double x)
{
    return kind == UNITS_STRESS ? units_stress_to_mpa(u, x)
           : kind == UNITS_PERM ? units_perm_to_md(u, x)
           : kind == UNITS_LENGTH ? units_length_to_mm(u, x)
                                  : (long double)x;
}

int units_write_section_tsv(FILE *f, const dem_section *sec, const dem_units *u)
{
    int kind[64] = {0};
    for (int c = 0; c < sec->ncol; c++) {
        fprintf(f, "%s%s", c ? "\t" : "", sec->col[c]);
        if (u && sec->type[c] == 'f')
            kind[c] = units_column_kind(sec->col[c]);
    }
    for (int c = 0; c < sec->ncol; c++)
        if (kind[c])
            fprintf(f, "\t%s_%s", sec->col[c], units_kind_suffix(kind[c]));
    fputc('\n', f);
    char b[40];
    for (size_t r = 0; r < sec->nrow; r++) {
        for (int c = 0; c < sec->ncol; c++) {
            if (c)
                fputc('\t', f);
            if (sec->type[c] == 'i')
                fprintf(f, "%lld", (long long)DEM_I(sec, r, c));
            else {
                dem_fmt_double(b, DEM_F(sec, r, c));
                fputs(b, f);
            }
        }
        for (int c = 0; c < sec->ncol; c++)
            if (kind[c])
                units_fmt(b, sizeof b, u, kind[c], DEM_F(sec, r, c)), fprintf(f, "\t%s", b);
        fputc('\n', f);
        if (ferror(f))
            return -1;
    }
    return 0;
}

void units_fmt(char *buf, size_t len, const dem_units *u, int kind, double x)
{
    long double y = kind == UNITS_MODULUS ? units_modulus_to_gpa(u, x) : units_convert(u, kind, x);
    for (int d = 1; d <= UNITS_DIGITS; d++) {
        snprintf(buf, len, "%.*Lg", d, y);
        long double back = strtold(buf, NULL);
        double m = kind == UNITS_STRESS    ? units_stress_from_mpa(u, back)
                   : kind == UNITS_PERM    ? units_perm_from_md(u, back)
                   : kind == UNITS_LENGTH  ? units_length_from_mm(u, back)
                   : kind == UNITS_MODULUS ? units_modulus_from_gpa(u, back)
                                           : (double)back;
        if (m == x || !isfinite(y)) /* the shortest that reads back exactly */
            return;
    }
}
