/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Calibration to a rock's laboratory properties (calibrate.h,
 * docs/MODEL-units.md "Calibration").  The scalings it relies on were
 * measured with the suite before use: E and G times 0.6 leave every event's
 * element and load factor unchanged (to 4e-12) and divide every strain by
 * 0.6 (to 3e-12); Ct, Cs, Cg times 2 double every load factor and strain
 * exactly; k of every frame is proportional to c_r^4 / c_l (exact to the
 * printed digits) and to 1 / layer thickness. */
#include "calibrate.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_multimin.h>

#include "bond.h"
#include "cement.h"
#include "event_options.h"
#include "events.h"
#include "kvfile.h"
#include "mech.h"
#include "model.h"
#include "pack.h"
#include "permeability.h"
#include "records.h"
#include "stream.h"

static const char *const prop_names[CAL_NPROP] = {
    "ucs", "e50", "poisson", "tensile", "k0", "friction_angle", "cohesion", "k_hydrostatic"};
static const char *const prop_units[CAL_NPROP] = {"MPa", "GPa", "1", "MPa", "mD", "deg", "MPa",
                                                  "mD"};
static const char *const prop_tests[CAL_NPROP] = {"unconfined", "unconfined", "unconfined",
                                                  "tension",    "flow",       "confined",
                                                  "confined",   "hydrostatic"};
static const char *const param_names[CALP_N] = {
    "stiffness_scale (E, G)", "G/E", "strength_scale (Ct, Cs, Cg)", "Cs/Ct", "Cg/Ct",
    "radius_factor c_r",       "length_factor c_l", "cement_ratio"};

const char *cal_prop_name(int p) { return p >= 0 && p < CAL_NPROP ? prop_names[p] : "?"; }
const char *cal_prop_unit(int p) { return p >= 0 && p < CAL_NPROP ? prop_units[p] : "?"; }
const char *cal_prop_test(int p) { return p >= 0 && p < CAL_NPROP ? prop_tests[p] : "?"; }
const char *cal_param_name(int k) { return k >= 0 && k < CALP_N ? param_names[k] : "?"; }

int cal_test_available(const char *test)
{
    return strcmp(test, "unconfined") == 0 || strcmp(test, "tension") == 0 ||
           strcmp(test, "flow") == 0 || strcmp(test, "confined") == 0 ||
           strcmp(test, "hydrostatic") == 0;
}

/* ------------------------------------------------------------------ rock files */

static int parse_pos(const char *s, double *v)
{
    return s && dem_parse_double(s, strlen(s), v) == 0 && isfinite(*v);
}

/* Fjaer et al., Petroleum Related Rock Mechanics, 2nd ed., App. A, Table
 * A.1, sandstones (../shared/ROCK-DATA.md "sandstones in general"): the
 * ranges a rock file gets without a range line.  Density 2.0-2.65 g/cm3 is
 * in the table too, but the model predicts no density. */
int cal_default_range(int p, double *lo, double *hi)
{
    switch (p) {
    case CAL_UCS: *lo = 1, *hi = 250; return 1;
    case CAL_E50: *lo = 0.1, *hi = 30; return 1;
    case CAL_POISSON: *lo = 0, *hi = 0.45; return 1;
    default: return 0;
    }
}
#define CAL_DEFAULT_RANGE_SOURCE "sandstones, Fjaer et al. 2008, Table A.1 (default)"

static int prop_index(const char *name)
{
    int p = 0;
    while (name && p < CAL_NPROP && strcmp(name, prop_names[p]) != 0)
        p++;
    return name ? p : CAL_NPROP;
}

static int blank(const char *s) { return !s || strspn(s, " \t") == strlen(s); }

/* A target line, target NAME VALUE UNCERTAINTY UNIT SOURCE, at k->where. */
static dem_status rock_target(rock_file *r, kv_file *k, int *nt, char *err, size_t errlen)
{
    const char *w = k->where;
    char *name = kv_word(k), *val = kv_word(k), *sd = kv_word(k), *unit = kv_word(k);
    char *src = kv_rest(k);
    /* NAME@P: at a confining / hydrostatic pressure P (MPa); required by
     * k_hydrostatic (k against pressure, one line per pressure) and
     * k_ratio_hydrostatic (k / k0, one line per pressure), refused by the others */
    char *at = name ? strchr(name, '@') : NULL;
    double pressure = 0;
    if (at)
        *at = 0;
    int ratio = name && strcmp(name, "k_ratio_hydrostatic") == 0;
    int p = ratio ? -1 : prop_index(name);
    double v, s;
    if (!name || p == CAL_NPROP)
        return dem_fail(err, errlen, DEM_EDATA,
                        "%s: unknown target '%s' (known: ucs e50 poisson tensile k0 "
                        "friction_angle cohesion k_hydrostatic@P k_ratio_hydrostatic@P)", w,
                        name ? name : "");
    if ((ratio || p == CAL_K_HYDRO) &&
        (!at || !parse_pos(at + 1, &pressure) || !(pressure > 0)))
        return dem_fail(err, errlen, DEM_EDATA,
                        "%s: target %s needs its pressure: %s@P with P in MPa, > 0 (e.g. "
                        "%s@10)", w, name, name, name);
    if (!ratio && p != CAL_K_HYDRO && at)
        return dem_fail(err, errlen, DEM_EDATA, "%s: target %s takes no @pressure", w, name);
    cal_target *t = ratio ? NULL : &r->t[p];
    if (ratio) {
        for (int j = 0; j < r->nkr; j++)
            if (r->kr[j].pressure_mpa == pressure)
                return dem_fail(err, errlen, DEM_EDATA,
                                "%s: target k_ratio_hydrostatic@%g given twice (first at line "
                                "%ld)", w, pressure, r->kr[j].line);
        if (r->nkr == CAL_NKR)
            return dem_fail(err, errlen, DEM_EDATA,
                            "%s: more than %d k_ratio_hydrostatic lines", w, CAL_NKR);
        t = &r->kr[r->nkr];
    }
    if (t->set && p == CAL_K_HYDRO)
        return dem_fail(err, errlen, DEM_EDATA,
                        "%s: target k_hydrostatic given twice (first at line %ld, @%g): one "
                        "pressure per rock file (k against pressure: k_ratio_hydrostatic@P, "
                        "one line per pressure)", w, t->line, t->pressure_mpa);
    if (t->set)
        return dem_fail(err, errlen, DEM_EDATA, "%s: target %s given twice (first at line %ld)",
                        w, name, t->line);
    if (!parse_pos(val, &v))
        return dem_fail(err, errlen, DEM_EDATA, "%s: target %s: value '%s' is not a number", w,
                        name, val ? val : "");
    if (!sd || !parse_pos(sd, &s))
        return dem_fail(err, errlen, DEM_EDATA,
                        "%s: target %s: uncertainty missing or not a number ('%s'; the line is "
                        "target NAME VALUE UNCERTAINTY UNIT SOURCE)", w, name, sd ? sd : "");
    if (!(s > 0))
        return dem_fail(err, errlen, DEM_EDATA, "%s: target %s: uncertainty %g must be positive",
                        w, name, s);
    const char *want = ratio ? "1" : prop_units[p];
    if (!unit || strcmp(unit, want) != 0)
        return dem_fail(err, errlen, DEM_EDATA, "%s: target %s: unit '%s', expected %s", w, name,
                        unit ? unit : "", want);
    if (blank(src))
        return dem_fail(err, errlen, DEM_EDATA,
                        "%s: target %s: no source (cite where the value comes from)", w, name);
    if (ratio ? !(v > 0 && v < 100)
              : (p == CAL_POISSON && !(v > -1 && v < 0.5)) ||
                    (p == CAL_FRICTION && !(v > 0 && v < 90)) ||
                    (p != CAL_POISSON && p != CAL_FRICTION && !(v > 0)))
        return dem_fail(err, errlen, DEM_EDATA, "%s: target %s: impossible value %g %s", w, name,
                        v, want);
    t->set = 1, t->value = v, t->sd = s, t->line = k->line, t->pressure_mpa = pressure;
    src += strspn(src, " \t");
    snprintf(t->source, sizeof t->source, "%s", src);
    if (ratio)
        r->nkr++;
    (*nt)++;
    return DEM_OK;
}

/* A range line, range NAME LO HI UNIT SOURCE, at k->where. */
static dem_status rock_range(rock_file *r, kv_file *k, char *err, size_t errlen)
{
    const char *w = k->where;
    char *name = kv_word(k), *lo = kv_word(k), *hi = kv_word(k), *unit = kv_word(k);
    char *src = kv_rest(k);
    int p = prop_index(name);
    double a, b;
    if (!name || p == CAL_NPROP)
        return dem_fail(err, errlen, DEM_EDATA,
                        "%s: range of an unknown property '%s' (known: ucs e50 poisson tensile "
                        "k0 friction_angle cohesion k_hydrostatic; the line is range NAME LO HI "
                        "UNIT SOURCE)", w, name ? name : "");
    cal_range *g = &r->range[p];
    if (g->set)
        return dem_fail(err, errlen, DEM_EDATA, "%s: range %s given twice (first at line %ld)",
                        w, name, g->line);
    if (!parse_pos(lo, &a) || !parse_pos(hi, &b))
        return dem_fail(err, errlen, DEM_EDATA,
                        "%s: range %s: LO '%s' and HI '%s' must be numbers (range NAME LO HI "
                        "UNIT SOURCE)", w, name, lo ? lo : "", hi ? hi : "");
    if (!(a < b))
        return dem_fail(err, errlen, DEM_EDATA, "%s: range %s: LO %g is not below HI %g", w,
                        name, a, b);
    if (!unit || strcmp(unit, prop_units[p]) != 0)
        return dem_fail(err, errlen, DEM_EDATA, "%s: range %s: unit '%s', expected %s", w, name,
                        unit ? unit : "", prop_units[p]);
    if (blank(src))
        return dem_fail(err, errlen, DEM_EDATA,
                        "%s: range %s: no source (cite where the range comes from)", w, name);
    g->set = 1, g->lo = a, g->hi = b, g->line = k->line;
    src += strspn(src, " \t");
    snprintf(g->source, sizeof g->source, "%s", src);
    return DEM_OK;
}

/* model paper|frictional, confined_path constant|proportional, at k->where. */
static dem_status rock_choice(rock_file *r, kv_file *k, const char *key, int *seen, char *err,
                              size_t errlen)
{
    const char *w = k->where;
    char *val = kv_word(k), *extra = kv_word(k);
    int is_model = strcmp(key, "model") == 0;
    const char *a = is_model ? "paper" : "constant", *b = is_model ? "frictional" : "proportional";
    if ((*seen)++)
        return dem_fail(err, errlen, DEM_EDATA, "%s: key %s given twice", w, key);
    if (!val || (strcmp(val, a) != 0 && strcmp(val, b) != 0) || extra)
        return dem_fail(err, errlen, DEM_EDATA, "%s: %s: '%s%s%s' is not %s or %s", w, key,
                        val ? val : "", extra ? " " : "", extra ? extra : "", a, b);
    int v = strcmp(val, b) == 0;
    if (is_model)
        r->model = v ? BOND_MODEL_FRICTIONAL : BOND_MODEL_PAPER;
    else
        r->confined_path = v ? CAL_PATH_PROPORTIONAL : CAL_PATH_CONSTANT;
    return DEM_OK;
}

/* A key line of a rock file other than target and missing, at k->where. */
static dem_status rock_key(rock_file *r, kv_file *k, const char *key, int *seen_key,
                           char *err, size_t errlen)
{
    const char *w = k->where;
    char *val = kv_word(k), *extra = kv_word(k);
    static const char *const keys[] = {"name", "cement_ratio", "start_g_over_e",
                                       "start_cs_over_ct", "cg_over_ct"};
    int i = 0;
    while (i < 5 && strcmp(key, keys[i]) != 0)
        i++;
    if (i < 5 && seen_key[i]++)
        return dem_fail(err, errlen, DEM_EDATA, "%s: key %s given twice", w, key);
    if (i < 5 && extra)
        return dem_fail(err, errlen, DEM_EDATA, "%s: one value expected after %s, found '%s' too",
                        w, key, extra);
    double v;
    dem_status st = DEM_OK;
    if (i == 0) {
        if (!val)
            return dem_fail(err, errlen, DEM_EDATA, "%s: name needs a value", w);
        snprintf(r->name, sizeof r->name, "%s", val);
    } else if (i < 5) {
        double *dest[] = {NULL, &r->cement_ratio, &r->start_g_over_e, &r->start_cs_over_ct,
                          &r->cg_over_ct};
        if (!parse_pos(val, &v) || !(v > 0) || (i == 1 && !(v < 1)))
            return dem_fail(err, errlen, DEM_EDATA, "%s: %s: impossible value '%s'", w, key,
                            val ? val : "");
        *dest[i] = v;
    } else if (units_parse_key(&r->units, key, val, w, &st, err, errlen)) {
        if (st == DEM_OK && extra)
            return dem_fail(err, errlen, DEM_EDATA,
                            "%s: one value expected after %s, found '%s' too", w, key, extra);
    } else
        return dem_fail(err, errlen, DEM_EDATA,
                        "%s: unknown key '%s' (known: name target missing range model "
                        "confined_path cement_ratio start_g_over_e start_cs_over_ct cg_over_ct "
                        "stiffness_unit_gpa length_unit_mm viscosity_mpa_s layer_thickness_mm)",
                        w, key);
    return st;
}

typedef struct {
    rock_file *r;
    int nt, seen_key[8], seen_model, seen_path;
    long path_line;
} rock_ctx;

/* One line of a rock file: target, missing, range, model, confined_path or a key. */
static dem_status rock_line(void *vctx, kv_file *k, const char *key, char *err, size_t errlen)
{
    rock_ctx *c = vctx;
    if (strcmp(key, "target") == 0)
        return rock_target(c->r, k, &c->nt, err, errlen);
    if (strcmp(key, "range") == 0)
        return rock_range(c->r, k, err, errlen);
    if (strcmp(key, "model") == 0)
        return rock_choice(c->r, k, key, &c->seen_model, err, errlen);
    if (strcmp(key, "confined_path") == 0) {
        c->path_line = k->line;
        return rock_choice(c->r, k, key, &c->seen_path, err, errlen);
    }
    if (strcmp(key, "missing") == 0) {
        char *rest = kv_rest(k);
        if (!rest)
            return dem_fail(err, errlen, DEM_EDATA,
                            "%s: missing: name the value and why it is missing", k->where);
        if (c->r->nmissing < CAL_MISSING_MAX)
            snprintf(c->r->missing[c->r->nmissing++], sizeof c->r->missing[0], "%s", rest);
        return DEM_OK;
    }
    return rock_key(c->r, k, key, c->seen_key, err, errlen);
}

dem_status rock_read(const char *path, rock_file *r, char *err, size_t errlen)
{
    memset(r, 0, sizeof *r);
    snprintf(r->path, sizeof r->path, "%s", path);
    units_defaults(&r->units);
    cement_params cp;
    cement_params_defaults(&cp);
    r->cement_ratio = cp.ratio;
    r->start_g_over_e = 2, r->start_cs_over_ct = 2, r->cg_over_ct = 8; /* Table 2's ratios */
    r->model = BOND_MODEL_PAPER, r->confined_path = -1;
    rock_ctx c = {.r = r};
    long lines;
    dem_status st = kv_read(path, "demrock-rock", "rock", rock_line, &c, &lines, err, errlen);
    if (st == DEM_OK && c.nt == 0)
        st = dem_fail(err, errlen, DEM_EDATA, "%s:%ld: no target: nothing to calibrate", path,
                      lines);
    if (st == DEM_OK && r->t[CAL_UCS].set && r->t[CAL_TENSILE].set &&
        !(r->t[CAL_TENSILE].value < r->t[CAL_UCS].value))
        st = dem_fail(err, errlen, DEM_EDATA,
                      "%s:%ld: impossible: tensile strength %g MPa is not below the UCS %g MPa "
                      "(line %ld)", path, r->t[CAL_TENSILE].line, r->t[CAL_TENSILE].value,
                      r->t[CAL_UCS].value, r->t[CAL_UCS].line);
    /* the frozen-geometry frictional model runs proportional loading only
     * (event_options_check): its confined tests hold sigma1 / sigma3 */
    if (r->confined_path < 0)
        r->confined_path =
            r->model == BOND_MODEL_FRICTIONAL ? CAL_PATH_PROPORTIONAL : CAL_PATH_CONSTANT;
    else if (st == DEM_OK && r->model == BOND_MODEL_FRICTIONAL &&
             r->confined_path == CAL_PATH_CONSTANT)
        st = dem_fail(err, errlen, DEM_EDATA,
                      "%s:%ld: confined_path constant: the frictional model runs under "
                      "proportional loading only in the frozen geometry (docs/MODEL-frictional.md; "
                      "the updated loop is not used for calibration): confined_path proportional",
                      path, c.path_line);
    for (int p = 0; p < CAL_NPROP; p++)
        if (!r->range[p].set && cal_default_range(p, &r->range[p].lo, &r->range[p].hi)) {
            r->range[p].set = 1, r->range[p].line = 0;
            snprintf(r->range[p].source, sizeof r->range[p].source, "%s",
                     CAL_DEFAULT_RANGE_SOURCE);
        }
    if (!r->name[0])
        snprintf(r->name, sizeof r->name, "rock");
    return st;
}

/* ------------------------------------------------------------------ options */

void cal_options_defaults(cal_options *o)
{
    memset(o, 0, sizeof *o);
    o->nseed = 8;
    for (int k = 0; k < 8; k++)
        o->seed[k] = (unsigned long)k + 1;
    o->grains = 650;
    o->until_post_peak = 0.5;
    o->max_evals = 60;
    o->simplex_tol = 0.01;
}

int cal_parse_seeds(cal_options *o, const char *list, char *err, size_t errlen)
{
    int n = 0;
    const char *p = list;
    while (p && *p) {
        char *end;
        errno = 0;
        long a = strtol(p, &end, 10), b = a;
        if (end == p || a < 0 || errno) {
            snprintf(err, errlen, "--seeds '%s': not a list like 1-8 or 1,3,5", list);
            return -1;
        }
        if (*end == '-') {
            const char *q = end + 1;
            b = strtol(q, &end, 10);
            if (end == q || b < a) {
                snprintf(err, errlen, "--seeds '%s': bad range", list);
                return -1;
            }
        }
        for (long s = a; s <= b; s++) {
            if (n >= 256) {
                snprintf(err, errlen, "--seeds '%s': more than 256 seeds", list);
                return -1;
            }
            for (int k = 0; k < n; k++)
                if (o->seed[k] == (unsigned long)s) { /* one specimen counted twice */
                    snprintf(err, errlen, "--seeds '%s': seed %ld given twice", list, s);
                    return -1;
                }
            o->seed[n++] = (unsigned long)s;
        }
        if (*end == ',')
            end++;
        else if (*end) {
            snprintf(err, errlen, "--seeds '%s': not a list like 1-8 or 1,3,5", list);
            return -1;
        }
        p = end;
    }
    if (n == 0) {
        snprintf(err, errlen, "--seeds '%s': no seed", list);
        return -1;
    }
    o->nseed = n;
    return 0;
}

/* ------------------------------------------------------------------ specimens */

typedef struct {
    grain_set g;
    bond_set b;
    double k0; /* frame 0 k_yy, mm^2, c_r = c_l = 1 */
} specimen;

typedef struct {
    const cal_options *o;
    double cement_ratio;
    int model, confined_path; /* BOND_MODEL_*, CAL_PATH_* */
    dem_units units;
    specimen *sp;
    int nsp;
    long runs;
    double t_specimens, t_build, t_events, t_flow;
    char *err;
    size_t errlen;
    dem_status st;
} lab;

static dem_status make_specimens(lab *L)
{
    double t0 = dem_seconds();
    L->nsp = L->o->nseed;
    L->sp = xcalloc((size_t)L->nsp, sizeof *L->sp);
    for (int i = 0; i < L->nsp; i++) {
        pack_params p;
        pack_params_defaults(&p);
        p.grains = L->o->grains, p.seed = (long)L->o->seed[i];
        pack_report rep;
        dem_status st = pack_generate(&p, &L->sp[i].g, &rep, L->err, L->errlen);
        if (st != DEM_OK) { /* pack's advice names its own options: say calibrate's */
            char why[1024], *advice;
            snprintf(why, sizeof why, "%s", L->err);
            if ((advice = strstr(why, ": the density")) != NULL)
                *advice = 0; /* pack's --density advice: not an option here */
            snprintf(L->err, L->errlen, "seed %lu: no specimen of %ld grains at calibrate's "
                     "areal density 0.64 (calibrate has no --density): give more --grains "
                     "(pack: %s)", L->o->seed[i], L->o->grains, why);
            return st;
        }
        cement_params cp;
        cement_params_defaults(&cp);
        cp.ratio = L->cement_ratio;
        cement_report crep;
        if (cement_build(&L->sp[i].g, &cp, &L->sp[i].b, &crep, L->err, L->errlen) != 0)
            return DEM_EDATA;
    }
    L->t_specimens += dem_seconds() - t0;
    return DEM_OK;
}

/* Table 2's bond material under the lab's model (the frictional model's
 * intact-bond friction slope, as assemble --model frictional sets it). */
static void lab_material(const lab *L, bond_material *mat)
{
    bond_material_defaults(mat);
    mat->model = L->model;
    if (L->model == BOND_MODEL_FRICTIONAL)
        mat->friction_slope = BOND_FRICTIONAL_SLOPE_DEFAULT;
}

static void free_specimens(lab *L)
{
    for (int i = 0; i < L->nsp; i++) {
        grain_set_free(&L->sp[i].g);
        bond_set_free(&L->sp[i].b);
    }
    free(L->sp);
    L->sp = NULL;
}

/* One test on one specimen: the events of uniaxial loading (tension: the
 * unit load reversed), into ev.  with_flow: the full stream, then k of
 * frame 0 (one event is enough for it). */
/* The general run: loading (LOADING_UNIAXIAL_AXIAL, _HYDROSTATIC,
 * _CONFINED at confinement, model units; _BIAXIAL at the ratio sigma1 /
 * sigma3 given as confinement); max_events > 0 with with_flow: k_yy
 * of every frame (one a event) into kframe[0..max_events] (allocated). */
static dem_status run_gen(lab *L, specimen *sp, const bond_material *mat, int tension,
                          int with_flow, event_records *ev, unsigned long seed, int loading,
                          double confinement, long max_events, double **kframe);

static dem_status run_test(lab *L, specimen *sp, const bond_material *mat, int tension,
                           int with_flow, event_records *ev, unsigned long seed)
{
    return run_gen(L, sp, mat, tension, with_flow, ev, seed, LOADING_UNIAXIAL_AXIAL, 0, 0, NULL);
}

static dem_status run_gen(lab *L, specimen *sp, const bond_material *mat, int tension,
                          int with_flow, event_records *ev, unsigned long seed, int loading,
                          double confinement, long max_events, double **kframe)
{
    mech_options mo;
    mech_options_defaults(&mo);
    mo.loading = loading, mo.ratio = loading == LOADING_UNIAXIAL_AXIAL ? 4 : 1;
    mo.confinement = confinement;
    if (loading == LOADING_BIAXIAL)
        mo.ratio = confinement, mo.confinement = 0;
    mech_system m;
    double t0 = dem_seconds();
    /* tension: end caps glued stronger than the rock (the platen bonds
     * CAL_GLUE_FACTOR x wider; mech_build copies the widths) */
    if (tension)
        for (size_t k = 0; k < sp->b.n; k++)
            if (sp->b.b[k] < 0)
                sp->b.width[k] *= CAL_GLUE_FACTOR;
    dem_status st = mech_build(&m, &sp->g, &sp->b, mat, &mo, L->err, L->errlen);
    if (tension)
        for (size_t k = 0; k < sp->b.n; k++)
            if (sp->b.b[k] < 0)
                sp->b.width[k] /= CAL_GLUE_FACTOR; /* a power of 2: exact */
    L->t_build += dem_seconds() - t0;
    if (st != DEM_OK)
        return st;
    if (tension)
        for (size_t j = 0; j < m.ndof; j++)
            m.F[j] = -m.F[j];
    event_options eo;
    event_options_defaults(&eo);
    eo.frames_every = 0;
    eo.until_post_peak = L->o->until_post_peak;
    if (with_flow)
        eo.max_events = 1;
    if (kframe && max_events > 0)
        eo.max_events = max_events, eo.frames_every = 1;
    /* load-step's rules for the material and the loading (its model's
     * stability check, proportional loading for the frictional model) */
    const event_run_choices given = {0, -1, 0};
    if ((st = event_options_check(&eo, mat, &mo, &given, L->err, L->errlen)) != DEM_OK) {
        mech_free(&m);
        return st;
    }
    dem_stream s;
    dem_stream_init(&s);
    if (with_flow) {
        grains_to_stream(&s, &sp->g);
        dem_set(&s, "units", "mm");
        dem_set_int(&s, "seed", (long long)seed);
        bonds_to_stream(&s, &sp->b);
        dem_set_double(&s, "cement_ratio", L->cement_ratio);
        mech_params_to_stream(&s, mat, &mo);
        mech_system_to_stream(&s, &m);
    }
    event_stats es;
    char msg[1024] = "";
    t0 = dem_seconds();
    st = events_run(&m, &eo, &s, &es, msg, sizeof msg);
    L->t_events += dem_seconds() - t0;
    L->runs++;
    if (st == DEM_ECOLLAPSE) /* the specimen broke after its peak: the events hold it */
        st = DEM_OK;
    if (st != DEM_OK)
        snprintf(L->err, L->errlen, "seed %lu, %s test: %s", seed,
                 tension                             ? "tension"
                 : loading == LOADING_HYDROSTATIC    ? "hydrostatic"
                 : loading == LOADING_CONFINED       ? "confined"
                 : loading == LOADING_BIAXIAL        ? "proportional confined"
                                                     : "unconfined",
                 msg);
    if (st == DEM_OK)
        st = records_read_events(&s, sp->g.n, sp->b.n, 1, ev, L->err, L->errlen);
    if (st == DEM_OK && with_flow) {
        permeability_options po;
        permeability_options_defaults(&po);
        po.direction = FLOW_DIR_Y;
        po.layer_thickness = L->units.layer_thickness_mm;
        permeability_stats ps;
        t0 = dem_seconds();
        st = permeability_stream(&s, &po, &ps, L->err, L->errlen);
        L->t_flow += dem_seconds() - t0;
        if (kframe) { /* k_yy per frame, by the frame's event (frames_every 1) */
            frame_records fr = {0};
            if (st == DEM_OK)
                st = records_read_frames(&s, ev, &fr, L->err, L->errlen);
            dem_section *pm = st == DEM_OK ? dem_find(&s, "permeability") : NULL;
            int cf = pm ? dem_col(pm, "frame") : -1, ck = pm ? dem_col(pm, "kyy") : -1;
            *kframe = xcalloc((size_t)max_events + 1, sizeof **kframe);
            for (long e = 0; e <= max_events; e++)
                (*kframe)[e] = NAN;
            for (size_t i = 0; pm && cf >= 0 && ck >= 0 && i < pm->nrow; i++) {
                int64_t f = DEM_I(pm, i, cf);
                if (f >= 0 && (size_t)f < fr.n && fr.row[f].event >= 0 &&
                    fr.row[f].event <= max_events)
                    (*kframe)[fr.row[f].event] = DEM_F(pm, i, ck);
            }
            frame_records_free(&fr);
        } else
            sp->k0 = ps.kyy;
    }
    mech_free(&m);
    dem_stream_free(&s);
    return st;
}

/* Compression: UCS the largest axial stress; E50 and Poisson's ratio of the
 * state that carries 50 % of UCS: the first event whose critical stress
 * reaches 0.5 UCS (each state of the sequentially linear model is linear
 * through the origin, so its secant is its modulus). */
static void compression_props(const event_records *ev, cal_specimen *c)
{
    double peak = 0;
    for (size_t i = 0; i < ev->n; i++)
        peak = fmax(peak, ev->row[i].axial_stress);
    c->ucs = peak;
    c->e50 = c->poisson = NAN;
    for (size_t i = 0; i < ev->n; i++)
        if (ev->row[i].axial_stress >= 0.5 * peak && ev->row[i].axial_strain > 0) {
            c->e50 = ev->row[i].axial_stress / ev->row[i].axial_strain;
            c->poisson = -ev->row[i].lateral_strain / ev->row[i].axial_strain;
            break;
        }
    c->events_c = (long)ev->n;
}

static void write_curve(FILE *f, const dem_units *u, unsigned long seed, const char *test,
                        const event_records *ev, double stress_scale, double strain_scale)
{
    if (!f)
        return;
    for (size_t i = 0; i < ev->n; i++) {
        const event_record *r = &ev->row[i];
        double s = r->axial_stress * stress_scale, ea = r->axial_strain * strain_scale,
               el = r->lateral_strain * strain_scale;
        char mpa[40];
        units_fmt(mpa, sizeof mpa, u, UNITS_STRESS, s);
        fprintf(f, "%lu\t%s\t%lld\t%.17g\t%.17g\t%.17g\t%s\n", seed, test,
                (long long)r->event, s, ea, el, mpa);
    }
}

/* Hydrostatic: the events (stress, largest stress carried into *crush). */
static dem_status hydrostatic_events(lab *L, int i, const bond_material *mat, event_records *ev,
                                     FILE *curves, double *crush)
{
    dem_status st = run_gen(L, &L->sp[i], mat, 0, 0, ev, L->o->seed[i], LOADING_HYDROSTATIC, 0,
                            0, NULL);
    if (st != DEM_OK)
        return st;
    double peak = 0;
    for (size_t k = 0; k < ev->n; k++)
        peak = fmax(peak, ev->row[k].axial_stress);
    *crush = peak;
    write_curve(curves, &L->units, L->o->seed[i], "hydrostatic", ev, 1, 1);
    return DEM_OK;
}

/* Hydrostatic: k_yy at the pressures p[0..np) (model units, increasing).
 * The first event whose stress reaches p bounds it; k is interpolated
 * linearly in stress between that event's critical state and the one before
 * (frame 0 at stress 0; the stress before: the largest carried so far).  A
 * pressure the specimen never carries: DEM_EDATA (pressure_mpa names it). */
static dem_status hydrostatic_curve(lab *L, int i, const bond_material *mat, int np,
                                    const double *p, double *k, double *crush, FILE *curves,
                                    double pressure_mpa)
{
    event_records ev = {0};
    dem_status st = hydrostatic_events(L, i, mat, &ev, curves, crush);
    if (st != DEM_OK)
        return st;
    if (!(p[np - 1] <= *crush)) {
        snprintf(L->err, L->errlen,
                 "k_hydrostatic@%g: seed %lu crushes before that pressure (the largest "
                 "hydrostatic stress it carries is %.4Lg MPa)", pressure_mpa, L->o->seed[i],
                 units_stress_to_mpa(&L->units, *crush));
        event_records_free(&ev);
        return DEM_EDATA;
    }
    long *je = xcalloc((size_t)np, sizeof *je), *jp = xcalloc((size_t)np, sizeof *jp);
    double *sj = xcalloc((size_t)np, sizeof *sj), *sp = xcalloc((size_t)np, sizeof *sp);
    for (int q = 0; q < np; q++) {
        double prev = 0;
        for (size_t e = 0; e < ev.n; e++) {
            if (ev.row[e].axial_stress >= p[q]) {
                je[q] = (long)ev.row[e].event, jp[q] = e > 0 ? (long)ev.row[e - 1].event : 0;
                sj[q] = ev.row[e].axial_stress, sp[q] = prev;
                break;
            }
            prev = fmax(prev, ev.row[e].axial_stress);
        }
    }
    event_records_free(&ev);
    double *kf = NULL;
    st = run_gen(L, &L->sp[i], mat, 0, 1, &ev, L->o->seed[i], LOADING_HYDROSTATIC, 0,
                 je[np - 1], &kf);
    event_records_free(&ev);
    for (int q = 0; st == DEM_OK && q < np; q++) {
        double ka = kf[jp[q]], kb = kf[je[q]];
        double t = sj[q] > sp[q] ? (p[q] - sp[q]) / (sj[q] - sp[q]) : 1;
        k[q] = ka + t * (kb - ka);
        if (!isfinite(k[q])) {
            snprintf(L->err, L->errlen, "seed %lu, hydrostatic test: no permeability at "
                     "events %ld / %ld", L->o->seed[i], jp[q], je[q]);
            st = DEM_EDATA;
        }
    }
    free(kf), free(je), free(jp), free(sj), free(sp);
    return st;
}

static dem_status hydrostatic_prop(lab *L, int i, const bond_material *mat, double p,
                                   cal_specimen *c, FILE *curves, double pressure_mpa)
{
    return hydrostatic_curve(L, i, mat, 1, &p, &c->khydro, &c->crush_h, curves, pressure_mpa);
}

void cal_mohr_coulomb(int n, const double *s3, const double *s1, double *q, double *c0,
                      double *phi_deg, double *cohesion)
{
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (int k = 0; k < n; k++)
        sx += s3[k], sy += s1[k], sxx += s3[k] * s3[k], sxy += s3[k] * s1[k];
    double den = n * sxx - sx * sx;
    *q = den > 0 ? (n * sxy - sx * sy) / den : NAN;
    *c0 = (sy - *q * sx) / n;
    *phi_deg = *cohesion = NAN;
    if (*q > 0) {
        double sphi = (*q - 1) / (*q + 1), phi = asin(sphi);
        *phi_deg = phi * 180 / M_PI;
        *cohesion = *c0 * (1 - sphi) / (2 * cos(phi));
    }
}

/* Confined: the peak axial stress at CAL_NCONF confinements, fitted with
 * sigma1 = q sigma3 + C0 (mohr_coulomb).  Constant path: sigma3 held at
 * CAL_CONF_FRACTIONS x ucs (the specimen's own UCS, model units), the peak
 * the failures' (a contact event is not one).  Proportional path: sigma1 /
 * sigma3 held at CAL_CONF_RATIOS (biaxial loading), the peak the largest
 * axial stress of the run (a stability event is the skeleton's capacity)
 * and sigma3 its lateral stress.  friction, cohesion: NaN when q <= 1 ("no
 * friction angle"); friction_signed: the angle for any q > 0. */
static dem_status confined_props(lab *L, int i, const bond_material *mat, cal_specimen *c,
                                 FILE *curves)
{
    static const double fr[CAL_NCONF] = CAL_CONF_FRACTIONS, ra[CAL_NCONF] = CAL_CONF_RATIOS;
    int prop = L->confined_path == CAL_PATH_PROPORTIONAL;
    for (int k = 0; k < CAL_NCONF; k++) {
        double s3 = fr[k] * c->ucs;
        event_records ev = {0};
        dem_status st = run_gen(L, &L->sp[i], mat, 0, 0, &ev, L->o->seed[i],
                                prop ? LOADING_BIAXIAL : LOADING_CONFINED, prop ? ra[k] : s3, 0,
                                NULL);
        if (st != DEM_OK)
            return st;
        double peak = -INFINITY, lat = prop ? NAN : s3;
        for (size_t e = 0; e < ev.n; e++)
            if (prop ? ev.row[e].mode != MODE_CONTACT : bond_mode_is_crack(ev.row[e].mode))
                if (ev.row[e].axial_stress > peak) {
                    peak = ev.row[e].axial_stress;
                    if (prop)
                        lat = ev.row[e].lateral_stress;
                }
        char name[32];
        if (prop)
            snprintf(name, sizeof name, "ratio@%g", ra[k]);
        else
            snprintf(name, sizeof name, "confined@%.3g", fr[k]);
        write_curve(curves, &L->units, L->o->seed[i], name, &ev, 1, 1);
        event_records_free(&ev);
        c->conf_s3[k] = lat, c->conf_s1[k] = peak;
    }
    cal_mohr_coulomb(CAL_NCONF, c->conf_s3, c->conf_s1, &c->q, &c->c0, &c->friction_signed,
                 &c->cohesion_signed);
    c->friction = c->q > 1 ? c->friction_signed : NAN;
    c->cohesion = c->q > 1 ? c->cohesion_signed : NAN;
    return DEM_OK;
}

/* The ensemble with (E, G, Ct, Cs, Cg): properties per seed in model units.
 * need_t: run the tension test; need_k: k0 (once per specimen). */
static dem_status ensemble_x(lab *L, const bond_material *mat, int need_c, int need_t,
                             int need_k, int need_conf, double p_hydro, double p_hydro_mpa,
                             cal_specimen *spec, FILE *curves, double stress_scale,
                             double strain_scale);

/* need_conf: the confined test (needs need_c); p_hydro > 0: k_yy at that
 * hydrostatic pressure (model units; p_hydro_mpa for messages). */
static dem_status ensemble_x(lab *L, const bond_material *mat, int need_c, int need_t,
                             int need_k, int need_conf, double p_hydro, double p_hydro_mpa,
                             cal_specimen *spec, FILE *curves, double stress_scale,
                             double strain_scale)
{
    for (int i = 0; i < L->nsp; i++) {
        cal_specimen *c = &spec[i];
        c->ucs = c->e50 = c->poisson = c->tensile = NAN;
        c->q = c->c0 = c->friction = c->cohesion = c->khydro = c->crush_h = NAN;
        c->friction_signed = c->cohesion_signed = NAN;
        for (int k = 0; k < CAL_NCONF; k++)
            c->conf_s3[k] = c->conf_s1[k] = NAN;
        for (int k = 0; k < CAL_NKR; k++)
            c->kr[k] = NAN;
        event_records ev = {0};
        dem_status st;
        if (need_k && !(L->sp[i].k0 > 0)) {
            st = run_test(L, &L->sp[i], mat, 0, 1, &ev, L->o->seed[i]);
            event_records_free(&ev);
            if (st != DEM_OK)
                return st;
        }
        c->k0 = L->sp[i].k0;
        if (need_c) {
            st = run_test(L, &L->sp[i], mat, 0, 0, &ev, L->o->seed[i]);
            if (st != DEM_OK)
                return st;
            compression_props(&ev, c);
            write_curve(curves, &L->units, L->o->seed[i], "unconfined", &ev, stress_scale,
                        strain_scale);
            event_records_free(&ev);
        }
        if (need_t) {
            st = run_test(L, &L->sp[i], mat, 1, 0, &ev, L->o->seed[i]);
            if (st != DEM_OK)
                return st;
            double peak = 0;
            size_t kp = 0;
            for (size_t k = 0; k < ev.n; k++)
                if (ev.row[k].axial_stress > peak)
                    peak = ev.row[k].axial_stress, kp = k;
            c->tensile = peak;
            c->platen_failures_t = 0;
            for (size_t k = 0; k < ev.n && k <= kp; k++)
                c->platen_failures_t += ev.row[k].mode != MODE_GRAIN &&
                                        L->sp[i].b.b[ev.row[k].element] < 0;
            c->events_t = (long)ev.n;
            write_curve(curves, &L->units, L->o->seed[i], "tension", &ev, stress_scale,
                        strain_scale);
            event_records_free(&ev);
        }
        if (need_conf && need_c) {
            st = confined_props(L, i, mat, c, curves);
            if (st != DEM_OK)
                return st;
        }
        if (p_hydro > 0) {
            st = hydrostatic_prop(L, i, mat, p_hydro, c, curves, p_hydro_mpa);
            if (st != DEM_OK)
                return st;
        }
    }
    return DEM_OK;
}

/* Means (geometric for k0) and sample sd over the seeds, model units. */
static void stats_of(const cal_specimen *spec, int n, int p, double *mean, double *sd)
{
    double s = 0, s2 = 0;
    int m = 0;
    for (int i = 0; i < n; i++) {
        double v = p == CAL_UCS        ? spec[i].ucs
                   : p == CAL_E50      ? spec[i].e50
                   : p == CAL_POISSON  ? spec[i].poisson
                   : p == CAL_TENSILE  ? spec[i].tensile
                   : p == CAL_FRICTION ? spec[i].friction_signed
                   : p == CAL_COHESION ? spec[i].cohesion_signed
                   : p == CAL_K_HYDRO  ? spec[i].khydro
                                       : spec[i].k0;
        if (p == CAL_K0 || p == CAL_K_HYDRO)
            v = v > 0 ? log(v) : NAN;
        if (!isfinite(v))
            continue;
        s += v, s2 += v * v, m++;
    }
    double mu = m ? s / m : NAN, var = m > 1 ? (s2 - m * mu * mu) / (m - 1) : 0;
    *mean = mu;
    *sd = sqrt(fmax(var, 0));
}

/* Physical mean and sd of property p (k0: geometric mean, and the sd of
 * log10 k written as a factor: mean x 10^sd - mean, an upper spread). */
static void physical_stats(const dem_units *u, const cal_specimen *spec, int n, int p,
                           double *mean, double *sd)
{
    double mu, s;
    stats_of(spec, n, p, &mu, &s);
    if (p == CAL_UCS || p == CAL_TENSILE || p == CAL_COHESION)
        *mean = (double)units_stress_to_mpa(u, mu), *sd = (double)units_stress_to_mpa(u, s);
    else if (p == CAL_E50)
        *mean = (double)units_modulus_to_gpa(u, mu), *sd = (double)units_modulus_to_gpa(u, s);
    else if (p == CAL_K0 || p == CAL_K_HYDRO) {
        *mean = (double)units_perm_to_md(u, exp(mu));
        *sd = *mean * (exp(s) - 1);
    } else
        *mean = mu, *sd = s;
}

static double misfit_of(const rock_file *r, const double *pred, const double *kr)
{
    double m = 0;
    for (int p = 0; p < CAL_NPROP; p++)
        if (r->t[p].set && isfinite(pred[p])) {
            double z = (pred[p] - r->t[p].value) / r->t[p].sd;
            m += z * z;
        }
    for (int j = 0; kr && j < r->nkr; j++)
        if (isfinite(kr[j])) {
            double z = (kr[j] - r->kr[j].value) / r->kr[j].sd;
            m += z * z;
        }
    return m;
}

/* k_ratio_hydrostatic@P: k_yy / k0 of every seed at the rock file's
 * pressures (MPa, converted with the material's units: mat carries the
 * real scales), into spec[i].kr; a pressure a seed never carries names the
 * target's line. */
static dem_status kr_props(lab *L, const rock_file *r, const bond_material *mat,
                           cal_specimen *spec)
{
    if (r->nkr == 0)
        return DEM_OK;
    int ord[CAL_NKR];
    double p[CAL_NKR], k[CAL_NKR];
    for (int j = 0; j < r->nkr; j++)
        ord[j] = j;
    for (int a = 1; a < r->nkr; a++) /* by pressure: hydrostatic_curve wants them increasing */
        for (int b = a; b > 0 && r->kr[ord[b]].pressure_mpa < r->kr[ord[b - 1]].pressure_mpa; b--) {
            int t = ord[b];
            ord[b] = ord[b - 1], ord[b - 1] = t;
        }
    for (int j = 0; j < r->nkr; j++)
        p[j] = units_stress_from_mpa(&L->units, r->kr[ord[j]].pressure_mpa);
    for (int i = 0; i < L->nsp; i++) {
        double crush;
        const cal_target *last = &r->kr[ord[r->nkr - 1]];
        dem_status st = hydrostatic_curve(L, i, mat, r->nkr, p, k, &crush, NULL,
                                          last->pressure_mpa);
        if (st != DEM_OK) {
            char *m = xstrdup(L->err);
            if (strncmp(m, "k_hydrostatic@", 14) == 0)
                snprintf(L->err, L->errlen, "%s:%ld: k_ratio_hydrostatic@%s", r->path, last->line,
                         m + 14);
            else
                snprintf(L->err, L->errlen, "%s:%ld: %s", r->path, last->line, m);
            free(m);
            return st;
        }
        for (int j = 0; j < r->nkr; j++)
            spec[i].kr[ord[j]] = k[j] / L->sp[i].k0;
    }
    return DEM_OK;
}

/* Mean and sample sd of k_ratio j over the seeds. */
static void kr_stats(const cal_specimen *spec, int n, int j, double *mean, double *sd)
{
    double s = 0, s2 = 0;
    int m = 0;
    for (int i = 0; i < n; i++)
        if (isfinite(spec[i].kr[j]))
            s += spec[i].kr[j], s2 += spec[i].kr[j] * spec[i].kr[j], m++;
    *mean = m ? s / m : NAN;
    *sd = m > 1 ? sqrt(fmax((s2 - m * *mean * *mean) / (m - 1), 0)) : 0;
}

/* The predicted k against hydrostatic pressure (cal_result kp_*): at
 * CAL_NKP fractions of the smallest crushing pressure over the seeds;
 * kfac: c_r^4 / c_l of the material. */
static dem_status k_pressure_table(lab *L, const bond_material *mat, double kfac,
                                   cal_result *res)
{
    double crush = INFINITY;
    long runs0 = L->runs;
    for (int i = 0; i < L->nsp; i++) {
        event_records ev = {0};
        double c;
        dem_status st = hydrostatic_events(L, i, mat, &ev, NULL, &c);
        event_records_free(&ev);
        if (st != DEM_OK)
            return st;
        crush = fmin(crush, c);
    }
    double p[CAL_NKP], k[CAL_NKP];
    res->nkp = CAL_NKP;
    for (int q = 0; q < CAL_NKP; q++)
        p[q] = crush * (q + 1) / (CAL_NKP + 1.0);
    double lg[CAL_NKP] = {0}, lg2[CAL_NKP] = {0}, lr[CAL_NKP] = {0};
    for (int i = 0; i < L->nsp; i++) {
        double c;
        dem_status st = hydrostatic_curve(L, i, mat, CAL_NKP, p, k, &c, NULL,
                                          (double)units_stress_to_mpa(&L->units, p[CAL_NKP - 1]));
        if (st != DEM_OK)
            return st;
        for (int q = 0; q < CAL_NKP; q++) {
            double v = log(k[q] * kfac);
            lg[q] += v, lg2[q] += v * v, lr[q] += log(k[q] / L->sp[i].k0);
        }
    }
    int n = L->nsp;
    for (int q = 0; q < CAL_NKP; q++) {
        double mu = lg[q] / n, var = n > 1 ? (lg2[q] - n * mu * mu) / (n - 1) : 0;
        res->kp_stress[q] = p[q];
        res->kp_mpa[q] = (double)units_stress_to_mpa(&L->units, p[q]);
        res->kp_md[q] = (double)units_perm_to_md(&L->units, exp(mu));
        res->kp_md_sd[q] = res->kp_md[q] * (exp(sqrt(fmax(var, 0))) - 1);
        res->kp_rel[q] = exp(lr[q] / n);
    }
    res->runs_kp = L->runs - runs0;
    L->runs = runs0;
    return DEM_OK;
}

/* The search state: shape -> closed-form scales -> predicted means. */
typedef struct {
    lab *L;
    const rock_file *r;
    cal_specimen spec[256];
    double E0, Ct0;
    int need_c, need_t, need_k, need_conf;
    /* result of the last evaluation */
    double b, a, cr;     /* stiffness scale, strength scale, c_r */
    double pred[CAL_NPROP], kr_pred[CAL_NKR];
    long evals;
    double best, best_g, best_s; /* the best shape evaluated (misfit, G/E, Cs/Ct) */
    FILE *search;
    double t_start;
} search_ctx;

static double evaluate(search_ctx *x, double g_over_e, double cs_over_ct)
{
    const rock_file *r = x->r;
    lab *L = x->L;
    if (L->st != DEM_OK)
        return 1e300;
    bond_material mat;
    lab_material(L, &mat);
    mat.E = x->E0, mat.G = g_over_e * x->E0;
    mat.Ct = x->Ct0, mat.Cs = cs_over_ct * x->Ct0, mat.Cg = r->cg_over_ct * x->Ct0;
    L->st = ensemble_x(L, &mat, x->need_c, x->need_t, x->need_k, x->need_conf, 0, 0, x->spec,
                       NULL, 1, 1);
    x->evals++;
    if (L->st != DEM_OK)
        return 1e300;
    int n = L->nsp;
    double mu[CAL_NPROP], sd[CAL_NPROP];
    for (int p = 0; p < CAL_NPROP; p++)
        physical_stats(&L->units, x->spec, n, p, &mu[p], &sd[p]);
    /* stiffness scale b: E50 (the only target in GPa) */
    x->b = r->t[CAL_E50].set ? r->t[CAL_E50].value / mu[CAL_E50] : 1;
    /* strength scale a: weighted least squares over ucs and tensile */
    double num = 0, den = 0;
    if (r->t[CAL_UCS].set) {
        double w = 1 / (r->t[CAL_UCS].sd * r->t[CAL_UCS].sd);
        num += w * mu[CAL_UCS] * r->t[CAL_UCS].value, den += w * mu[CAL_UCS] * mu[CAL_UCS];
    }
    if (r->t[CAL_TENSILE].set) {
        double w = 1 / (r->t[CAL_TENSILE].sd * r->t[CAL_TENSILE].sd);
        num += w * mu[CAL_TENSILE] * r->t[CAL_TENSILE].value;
        den += w * mu[CAL_TENSILE] * mu[CAL_TENSILE];
    }
    if (r->t[CAL_COHESION].set && isfinite(mu[CAL_COHESION])) { /* a stress: scales with a */
        double w = 1 / (r->t[CAL_COHESION].sd * r->t[CAL_COHESION].sd);
        num += w * mu[CAL_COHESION] * r->t[CAL_COHESION].value;
        den += w * mu[CAL_COHESION] * mu[CAL_COHESION];
    }
    x->a = den > 0 ? num / den : 1;
    /* k at the hydrostatic pressure: strains and damage at a physical
     * pressure depend on both scales, so it is run with them (c_r = 1) */
    if (r->t[CAL_K_HYDRO].set) {
        bond_material real = mat;
        real.E *= x->b, real.G *= x->b, real.Ct *= x->a, real.Cs *= x->a, real.Cg *= x->a;
        double pm = units_stress_from_mpa(&L->units, r->t[CAL_K_HYDRO].pressure_mpa);
        for (int i = 0; i < n && L->st == DEM_OK; i++)
            L->st = hydrostatic_prop(L, i, &real, pm, &x->spec[i], NULL,
                                     r->t[CAL_K_HYDRO].pressure_mpa);
        if (L->st != DEM_OK) { /* the rock file's line names the target */
            char *m = xstrdup(L->err);
            snprintf(L->err, L->errlen, "%s:%ld: %s", r->path, r->t[CAL_K_HYDRO].line, m);
            free(m);
            return 1e300;
        }
        physical_stats(&L->units, x->spec, n, CAL_K_HYDRO, &mu[CAL_K_HYDRO], &sd[CAL_K_HYDRO]);
    }
    /* k / k0 at the k_ratio_hydrostatic pressures: run with the scales, as
     * k_hydrostatic (independent of c_r) */
    for (int j = 0; j < CAL_NKR; j++)
        x->kr_pred[j] = NAN;
    if (r->nkr > 0) {
        bond_material real = mat;
        real.E *= x->b, real.G *= x->b, real.Ct *= x->a, real.Cs *= x->a, real.Cg *= x->a;
        if ((L->st = kr_props(L, r, &real, x->spec)) != DEM_OK)
            return 1e300;
        for (int j = 0; j < r->nkr; j++) {
            double sdj;
            kr_stats(x->spec, n, j, &x->kr_pred[j], &sdj);
        }
    }
    /* c_r: every k proportional to c_r^4 (c_l = 1): from k0, else from k_hydrostatic */
    x->cr = r->t[CAL_K0].set       ? pow(r->t[CAL_K0].value / mu[CAL_K0], 0.25)
            : r->t[CAL_K_HYDRO].set ? pow(r->t[CAL_K_HYDRO].value / mu[CAL_K_HYDRO], 0.25)
                                    : 1;
    for (int p = 0; p < CAL_NPROP; p++)
        x->pred[p] = NAN;
    x->pred[CAL_UCS] = x->a * mu[CAL_UCS];
    x->pred[CAL_TENSILE] = x->a * mu[CAL_TENSILE];
    x->pred[CAL_E50] = x->b * mu[CAL_E50];
    x->pred[CAL_POISSON] = mu[CAL_POISSON];
    x->pred[CAL_K0] = pow(x->cr, 4) * mu[CAL_K0];
    /* friction angle: a shape target, the seeds' mean of asin((q-1)/(q+1))
     * (negative where q < 1: continuous for the search; -90 deg when no seed
     * has q > 0) */
    x->pred[CAL_FRICTION] = isfinite(mu[CAL_FRICTION]) ? mu[CAL_FRICTION] : -90;
    x->pred[CAL_COHESION] = x->a * (isfinite(mu[CAL_COHESION]) ? mu[CAL_COHESION] : 0);
    x->pred[CAL_K_HYDRO] = pow(x->cr, 4) * mu[CAL_K_HYDRO];
    double mf = misfit_of(r, x->pred, x->kr_pred);
    if (x->evals == 1 || mf < x->best)
        x->best = mf, x->best_g = g_over_e, x->best_s = cs_over_ct;
    if (x->search)
        fprintf(x->search,
                "%ld\t%.17g\t%.17g\t%.17g\t%.17g\t%.17g\t%.17g\t%.17g\t%.17g\t%.17g\n",
                x->evals, g_over_e, cs_over_ct, mf, x->pred[CAL_UCS], x->pred[CAL_E50],
                x->pred[CAL_POISSON], x->pred[CAL_TENSILE], x->pred[CAL_K0],
                x->need_conf ? x->pred[CAL_FRICTION] : NAN);
    if (L->o->progress && L->o->progress_fn) {
        char line[256];
        snprintf(line, sizeof line,
                 "evaluation %ld: G/E %.4g Cs/Ct %.4g misfit %.4g, friction %.3g deg, %ld "
                 "specimen runs, %.1f s", x->evals, g_over_e, cs_over_ct, mf,
                 x->pred[CAL_FRICTION], L->runs, dem_seconds() - x->t_start);
        L->o->progress_fn(L->o->progress_arg, line, 0);
    }
    return mf;
}

static int searched_g(const rock_file *r) { return r->t[CAL_POISSON].set; }
/* Cs/Ct: set by the ratio of two strengths, or by the friction angle (a shape target) */
static int searched_s(const rock_file *r)
{
    return (r->t[CAL_UCS].set && r->t[CAL_TENSILE].set) || r->t[CAL_FRICTION].set;
}

typedef struct {
    search_ctx *x;
    double g0, s0;
} nm_arg;

static double nm_f(const gsl_vector *v, void *arg)
{
    nm_arg *a = arg;
    const rock_file *r = a->x->r;
    int k = 0;
    double g = a->g0, s = a->s0;
    if (searched_g(r))
        g = exp(gsl_vector_get(v, k++));
    if (searched_s(r))
        s = exp(gsl_vector_get(v, k++));
    /* the physical range of the ratios: outside, a wall */
    if (g < 0.05 || g > 20 || s < 0.2 || s > 20)
        return 1e30;
    return evaluate(a->x, g, s);
}

/* The envelope of the seeds' mean confined peaks (q_mean, C0 in MPa). */
static void envelope_of_means(const lab *L, cal_result *res)
{
    double s3[CAL_NCONF], s1[CAL_NCONF], c0, phi, c;
    res->q_mean = res->c0_mean_mpa = NAN;
    for (int k = 0; k < CAL_NCONF; k++) {
        double a = 0, b = 0;
        int m = 0;
        for (int i = 0; i < res->nseed; i++)
            if (isfinite(res->spec[i].conf_s1[k]) && isfinite(res->spec[i].conf_s3[k]))
                a += res->spec[i].conf_s3[k], b += res->spec[i].conf_s1[k], m++;
        if (m == 0)
            return;
        s3[k] = a / m, s1[k] = b / m;
    }
    cal_mohr_coulomb(CAL_NCONF, s3, s1, &res->q_mean, &c0, &phi, &c);
    res->c0_mean_mpa = (double)units_stress_to_mpa(&L->units, c0);
}

static void result_common(lab *L, cal_result *res, double t0)
{
    res->model = L->model, res->confined_path = L->confined_path;
    envelope_of_means(L, res);
    res->runs = L->runs;
    res->seconds = dem_seconds() - t0;
    res->t_specimens = L->t_specimens, res->t_build = L->t_build, res->t_events = L->t_events;
    res->t_flow = L->t_flow;
}

dem_status cal_calibrate(const rock_file *r, const cal_options *o, cal_result *res, FILE *curves,
                         FILE *search, char *err, size_t errlen)
{
    double t0 = dem_seconds();
    memset(res, 0, sizeof *res);
    lab L = {.o = o, .cement_ratio = r->cement_ratio, .units = r->units, .err = err,
             .errlen = errlen, .model = r->model, .confined_path = r->confined_path};
    dem_status st = make_specimens(&L);
    if (st != DEM_OK) {
        free_specimens(&L);
        return st;
    }
    search_ctx *x = xcalloc(1, sizeof *x);
    bond_material def;
    bond_material_defaults(&def);
    x->L = &L, x->r = r, x->E0 = def.E, x->Ct0 = def.Ct, x->search = search, x->t_start = t0;
    x->need_conf = r->t[CAL_FRICTION].set || r->t[CAL_COHESION].set;
    x->need_c = r->t[CAL_UCS].set || r->t[CAL_E50].set || r->t[CAL_POISSON].set || x->need_conf;
    x->need_t = r->t[CAL_TENSILE].set;
    x->need_k = r->t[CAL_K0].set || r->nkr > 0;
    if (search)
        fprintf(search, "evaluation\tg_over_e\tcs_over_ct\tmisfit\tucs_MPa\te50_GPa\tpoisson\t"
                        "tensile_MPa\tk0_mD\tfriction_angle_deg\n");
    double g = r->start_g_over_e, s = r->start_cs_over_ct;
    int dim = searched_g(r) + searched_s(r);
    if (dim > 0) {
        nm_arg a = {x, g, s};
        gsl_vector *v = gsl_vector_alloc((size_t)dim), *step = gsl_vector_alloc((size_t)dim);
        int k = 0;
        if (searched_g(r))
            gsl_vector_set(v, k++, log(g));
        if (searched_s(r))
            gsl_vector_set(v, k++, log(s));
        gsl_vector_set_all(step, 0.4); /* a factor of 1.5 */
        gsl_multimin_function fn = {nm_f, (size_t)dim, &a};
        gsl_multimin_fminimizer *mm =
            gsl_multimin_fminimizer_alloc(gsl_multimin_fminimizer_nmsimplex2, (size_t)dim);
        gsl_multimin_fminimizer_set(mm, &fn, v, step);
        while (L.st == DEM_OK && x->evals < o->max_evals) {
            if (gsl_multimin_fminimizer_iterate(mm))
                break;
            if (gsl_multimin_fminimizer_size(mm) < o->simplex_tol)
                break;
            if (mm->fval < 1e-6) /* targets met far inside their uncertainties */
                break;
        }
        /* the best shape evaluated (the simplex's best vertex is one of them) */
        if (x->evals > 0)
            g = x->best_g, s = x->best_s;
        gsl_multimin_fminimizer_free(mm);
        gsl_vector_free(v);
        gsl_vector_free(step);
    }
    if (L.st == DEM_OK)
        evaluate(x, g, s); /* the scales of the best shape */
    st = L.st;
    if (st == DEM_OK) {
        memcpy(res->predicted, x->pred, sizeof res->predicted);
        memcpy(res->kr_predicted, x->kr_pred, sizeof res->kr_predicted);
        res->evals = x->evals;
        material_params *m = &res->mat;
        material_defaults(m);
        m->E = x->b * x->E0, m->G = x->b * g * x->E0;
        m->Ct = x->a * x->Ct0, m->Cs = x->a * s * x->Ct0, m->Cg = x->a * r->cg_over_ct * x->Ct0;
        m->cement_ratio = r->cement_ratio;
        m->radius_factor = x->cr, m->length_factor = 1;
        m->have_units = 1, m->units = r->units;
        res->identified[CALP_STIFFNESS] = r->t[CAL_E50].set;
        res->identified[CALP_G_OVER_E] = searched_g(r);
        res->identified[CALP_STRENGTH] = r->t[CAL_UCS].set || r->t[CAL_TENSILE].set;
        res->identified[CALP_CS_OVER_CT] = searched_s(r);
        res->identified[CALP_CG_OVER_CT] = 0;
        res->identified[CALP_RADIUS] = r->t[CAL_K0].set;
        res->identified[CALP_LENGTH] = 0;
        res->identified[CALP_CEMENT] = 0;
        /* the check: the found parameters run for real (not the closed form) */
        bond_material mat;
        lab_material(&L, &mat);
        material_apply(m, &mat);
        if (curves)
            fprintf(curves, "seed\ttest\tevent\tstress\taxial_strain\tlateral_strain\t"
                            "stress_MPa\n");
        /* every test, also those without a target (predicted, in the tables) */
        double ph = r->t[CAL_K_HYDRO].set ? r->t[CAL_K_HYDRO].pressure_mpa : 0;
        st = ensemble_x(&L, &mat, 1, 1, 1, x->need_conf,
                        ph > 0 ? units_stress_from_mpa(&L.units, ph) : 0, ph, res->spec,
                        curves, 1, 1);
        if (st != DEM_OK && strncmp(err, "k_hydrostatic@", 14) == 0) { /* name the line */
            char *m = xstrdup(err);
            snprintf(err, errlen, "%s:%ld: %s", r->path, r->t[CAL_K_HYDRO].line, m);
            free(m);
        }
        if (st == DEM_OK)
            st = kr_props(&L, r, &mat, res->spec);
        res->nkr = r->nkr;
        for (int j = 0; j < r->nkr; j++)
            kr_stats(res->spec, L.nsp, j, &res->kr_mean[j], &res->kr_sd[j]);
        for (int i = 0; i < L.nsp; i++) /* k with the found c_r: exact scaling (c_l = 1) */
            res->spec[i].k0 = L.sp[i].k0 * pow(x->cr, 4), res->spec[i].khydro *= pow(x->cr, 4);
        if (st == DEM_OK && o->k_pressure)
            st = k_pressure_table(&L, &mat, pow(x->cr, 4), res);
        res->nseed = L.nsp;
        for (int p = 0; p < CAL_NPROP; p++)
            res->mean[p] = res->sd[p] = NAN;
        for (int p = 0; p < CAL_NPROP; p++)
            physical_stats(&L.units, res->spec, L.nsp, p, &res->mean[p], &res->sd[p]);
        double pm[CAL_NPROP];
        for (int p = 0; p < CAL_NPROP; p++)
            pm[p] = res->mean[p];
        res->misfit = misfit_of(r, pm, res->kr_mean);
        for (int p = 0; p < CAL_NPROP; p++)
            res->ntarget += r->t[p].set;
        res->ntarget += r->nkr;
    }
    result_common(&L, res, t0);
    free(x);
    free_specimens(&L);
    return st;
}

dem_status cal_predict(const material_params *m, const cal_options *o, cal_result *res,
                       FILE *curves, char *err, size_t errlen)
{
    double t0 = dem_seconds();
    memset(res, 0, sizeof *res);
    res->mat = *m;
    cement_params cp;
    cement_params_defaults(&cp);
    lab L = {.o = o, .cement_ratio = m->cement_ratio > 0 ? m->cement_ratio : cp.ratio,
             .err = err, .errlen = errlen, .model = o->model,
             .confined_path = o->confined_path >= 0 ? o->confined_path
                              : o->model == BOND_MODEL_FRICTIONAL ? CAL_PATH_PROPORTIONAL
                                                                 : CAL_PATH_CONSTANT};
    if (m->have_units)
        L.units = m->units;
    else
        units_defaults(&L.units);
    dem_status st = make_specimens(&L);
    if (st == DEM_OK) {
        bond_material mat;
        lab_material(&L, &mat);
        material_apply(m, &mat);
        if (curves)
            fprintf(curves, "seed\ttest\tevent\tstress\taxial_strain\tlateral_strain\t"
                            "stress_MPa\n");
        double ph = o->hydro_mpa;
        st = ensemble_x(&L, &mat, 1, 1, 1, o->confined,
                        ph > 0 ? units_stress_from_mpa(&L.units, ph) : 0, ph, res->spec, curves,
                        1, 1);
        double kf = pow(m->radius_factor, 4) / m->length_factor;
        if (st == DEM_OK && o->k_pressure)
            st = k_pressure_table(&L, &mat, kf, res);
        res->nseed = L.nsp;
        for (int i = 0; i < L.nsp; i++)
            res->spec[i].k0 *= kf, res->spec[i].khydro *= kf;
        res->hydro_mpa = ph;
        for (int p = 0; p < CAL_NPROP; p++)
            res->mean[p] = res->sd[p] = NAN;
        for (int p = 0; p < CAL_NPROP; p++)
            physical_stats(&L.units, res->spec, L.nsp, p, &res->mean[p], &res->sd[p]);
    }
    result_common(&L, res, t0);
    free_specimens(&L);
    return st;
}

/* ------------------------------------------------------------------ output */

/* The seeds with a friction angle (q > 1; docs/MODEL-units.md). */
static int seeds_with_friction(const cal_result *res)
{
    int n = 0;
    for (int i = 0; i < res->nseed; i++)
        n += isfinite(res->spec[i].friction);
    return n;
}

void cal_write_rock(FILE *f, const cal_result *res, const char *name)
{
    fprintf(f, "demrock-rock 1\n# targets made by calibrate --predict from a material file: "
               "the ensemble means, the standard error of the mean (seed sd / sqrt(seeds)) as the uncertainty\n");
    fprintf(f, "name %s\n", name);
    const material_params *m = &res->mat;
    char b[40];
    if (m->cement_ratio > 0) {
        dem_fmt_double(b, m->cement_ratio);
        fprintf(f, "cement_ratio %s\n", b);
    }
    dem_fmt_double(b, m->Cg / m->Ct);
    fprintf(f, "cg_over_ct %s\n", b);
    if (m->have_units) {
        dem_fmt_double(b, m->units.stiffness_unit_gpa);
        fprintf(f, "stiffness_unit_gpa %s\n", b);
        dem_fmt_double(b, m->units.length_unit_mm);
        fprintf(f, "length_unit_mm %s\n", b);
    }
    if (res->model == BOND_MODEL_FRICTIONAL)
        fprintf(f, "model frictional\n");
    if (res->confined_path == CAL_PATH_PROPORTIONAL && res->model != BOND_MODEL_FRICTIONAL)
        fprintf(f, "confined_path proportional\n");
    int confined_ran = 0; /* a fitted q on some seed: the confined tests ran */
    for (int i = 0; i < res->nseed; i++)
        confined_ran |= isfinite(res->spec[i].q);
    for (int p = 0; p < CAL_NPROP; p++) {
        if (!isfinite(res->mean[p]) && !(confined_ran && (p == CAL_FRICTION || p == CAL_COHESION)))
            continue;
        /* seeds with a friction angle (q > 1); the target is the mean of the
         * signed angles of the seeds with q > 0 (as the search scores it),
         * written only when it is a friction angle (> 0) */
        int nf = p == CAL_FRICTION || p == CAL_COHESION ? seeds_with_friction(res) : res->nseed;
        if (nf < 2) {
            fprintf(f, "# %s: only %d of %d seeds have one (q > 1): no target\n", prop_names[p],
                    nf, res->nseed);
            continue;
        }
        if ((p == CAL_FRICTION || p == CAL_COHESION) && !(res->mean[CAL_FRICTION] > 0)) {
            fprintf(f, "# %s: the seeds' mean friction angle is %.4g deg (the strength falls "
                       "with confinement on average): no target\n", prop_names[p],
                    res->mean[CAL_FRICTION]);
            continue;
        }
        if (p == CAL_FRICTION || p == CAL_COHESION) { /* over the seeds with q > 0 */
            nf = 0;
            for (int i = 0; i < res->nseed; i++)
                nf += isfinite(res->spec[i].friction_signed);
        }
        /* the standard error of the ensemble mean: the mean is the target */
        double sd = res->sd[p] > 0 ? res->sd[p] / sqrt((double)nf) : fabs(res->mean[p]) * 1e-3;
        char name[64];
        snprintf(name, sizeof name, "%s", prop_names[p]);
        if (p == CAL_K_HYDRO)
            snprintf(name, sizeof name, "%s@%.17g", prop_names[p], res->hydro_mpa);
        fprintf(f, "target %s %.17g %.17g %s generated by calibrate --predict (%d seeds)\n",
                name, res->mean[p], sd, prop_units[p], res->nseed);
    }
}

/* What each property depends on beyond its own target (the parameters that
 * set it, docs/MODEL-calibration.md "Identified"): the stress scale
 * (strength), the modulus scale (stiffness), G/E, Cs/Ct and c_r. */
static int strength_fixed(const rock_file *r)
{
    return r->t[CAL_UCS].set || r->t[CAL_TENSILE].set || r->t[CAL_COHESION].set;
}

int cal_identified(const rock_file *r, const cal_result *res, int p, char *why, size_t len)
{
    (void)res;
    const char *need = NULL;
    if (r->t[p].set)
        return 1; /* a target: calibrated to it (its z says how well) */
    int strength = strength_fixed(r), stiff = r->t[CAL_E50].set, ge = searched_g(r),
        cs = searched_s(r), cr = r->t[CAL_K0].set || r->t[CAL_K_HYDRO].set;
    switch (p) {
    case CAL_UCS:
        if (!strength)
            need = "strength_scale (Ct, Cs, Cg) held at Table 2: a ucs, tensile or cohesion "
                   "target fixes it";
        break;
    case CAL_TENSILE:
    case CAL_COHESION:
        if (!strength)
            need = "strength_scale (Ct, Cs, Cg) held at Table 2: a ucs, tensile or cohesion "
                   "target fixes it";
        else if (!cs)
            need = "Cs/Ct held (UCS over it is a shape of the model): a tensile target with "
                   "the ucs, or a friction_angle target, fixes it";
        break;
    case CAL_E50:
        if (!stiff)
            need = "stiffness_scale (E, G) held at Table 2: an e50 target fixes it";
        break;
    case CAL_POISSON:
        if (!ge)
            need = "G/E held at Table 2's 2: a poisson target fixes it";
        break;
    case CAL_K0:
        if (!cr)
            need = "radius_factor c_r held at 1: a k0 or k_hydrostatic target fixes it";
        break;
    case CAL_FRICTION:
        if (!cs)
            need = "Cs/Ct held: a friction_angle target (or ucs with tensile) fixes it";
        break;
    case CAL_K_HYDRO:
        if (!cr)
            need = "radius_factor c_r held at 1: a k0 target fixes it";
        else if (!strength || !stiff)
            need = "the stress and strain of a pressure in MPa need the strength_scale and "
                   "stiffness_scale: ucs (or tensile) and e50 targets fix them";
        break;
    }
    if (need)
        snprintf(why, len, "not identified: %s", need);
    return !need;
}

/* A k_ratio_hydrostatic target's pressure in model units needs both scales. */
static int kr_identified(const rock_file *r, char *why, size_t len)
{
    if (strength_fixed(r) && r->t[CAL_E50].set)
        return 1;
    int sf = strength_fixed(r), ef = r->t[CAL_E50].set;
    snprintf(why, len, "not reproducible: a pressure in MPa is a model stress only through the "
             "strength and stiffness scales; %s held at Table 2 (no %s target), so the value "
             "is the held scales'",
             !sf && !ef ? "both are" : !sf ? "the strength scale is" : "the stiffness scale is",
             !sf && !ef ? "ucs, tensile nor e50" : !sf ? "ucs or tensile" : "e50");
    return 0;
}

/* The range flag of a value: "ok", "out of range", or "no range". */
static const char *range_flag(const rock_file *r, int p, double v)
{
    if (!r->range[p].set || !isfinite(v))
        return "no range";
    return v >= r->range[p].lo && v <= r->range[p].hi ? "in range" : "OUT OF RANGE";
}

static void range_cols(FILE *f, const rock_file *r, int p)
{
    if (r->range[p].set)
        fprintf(f, "\t%.17g\t%.17g\t%s", r->range[p].lo, r->range[p].hi, r->range[p].source);
    else
        fprintf(f, "\tnan\tnan\t");
}

void cal_write_achieved(FILE *f, const rock_file *r, const cal_result *res)
{
    fprintf(f, "property\tunit\ttest\ttarget\tuncertainty\tachieved\tseed_sd\tz\tsource\t"
               "range_lo\trange_hi\trange_source\tflag\n");
    for (int p = 0; p < CAL_NPROP; p++) {
        if (!r->t[p].set && !(p <= CAL_K0) && !isfinite(res->mean[p]))
            continue;
        char why[400];
        int id = cal_identified(r, res, p, why, sizeof why);
        if (r->t[p].set)
            fprintf(f, "%s\t%s\t%s\t%.17g\t%.17g\t%.17g\t%.17g\t%.6g\t%s", prop_names[p],
                    prop_units[p], prop_tests[p], r->t[p].value, r->t[p].sd, res->mean[p],
                    res->sd[p], (res->mean[p] - r->t[p].value) / r->t[p].sd, r->t[p].source);
        else if (id && isfinite(res->mean[p]))
            fprintf(f, "%s\t%s\t%s\tnan\tnan\t%.17g\t%.17g\tnan\t(no target: predicted)",
                    prop_names[p], prop_units[p], prop_tests[p], res->mean[p], res->sd[p]);
        else if (!id) /* no number: the held parameter decides it */
            fprintf(f, "%s\t%s\t%s\tnan\tnan\tnan\tnan\tnan\t(no target)", prop_names[p],
                    prop_units[p], prop_tests[p]);
        else
            continue;
        range_cols(f, r, p);
        fprintf(f, "\t%s\n", id ? range_flag(r, p, res->mean[p]) : why);
    }
    for (int j = 0; j < res->nkr; j++) {
        const cal_target *t = &r->kr[j];
        char why[400];
        int id = kr_identified(r, why, sizeof why);
        fprintf(f, "k_ratio_hydrostatic@%g\t1\thydrostatic\t%.17g\t%.17g\t%.17g\t%.17g\t%.6g\t%s"
                   "\tnan\tnan\t\t%s\n", t->pressure_mpa, t->value, t->sd, res->kr_mean[j],
                res->kr_sd[j], (res->kr_mean[j] - t->value) / t->sd, t->source,
                id ? "no range" : why);
    }
}

int cal_range_warnings(FILE *f, const char *tool, const rock_file *r, const cal_result *res)
{
    int n = 0;
    for (int p = 0; p < CAL_NPROP; p++) {
        char why[400];
        double v = res->mean[p];
        if (!r->range[p].set || !isfinite(v) || !cal_identified(r, res, p, why, sizeof why) ||
            (v >= r->range[p].lo && v <= r->range[p].hi))
            continue;
        char where[600];
        if (r->range[p].line > 0)
            snprintf(where, sizeof where, "%s:%ld", r->path, r->range[p].line);
        else
            snprintf(where, sizeof where, "%s", r->path);
        fprintf(f, "%s: %s: %s %s %.4g %s is outside the range %g-%g %s (%s)\n", tool, where,
                r->t[p].set ? "achieved" : "predicted", prop_names[p], v, prop_units[p],
                r->range[p].lo, r->range[p].hi, prop_units[p], r->range[p].source);
        n++;
    }
    return n;
}

void cal_write_confined(FILE *f, const cal_result *res)
{
    static const double fr[CAL_NCONF] = CAL_CONF_FRACTIONS, ra[CAL_NCONF] = CAL_CONF_RATIOS;
    const dem_units *u = &res->mat.units;
    dem_units d;
    if (!res->mat.have_units)
        units_defaults(&d), u = &d;
    int prop = res->confined_path == CAL_PATH_PROPORTIONAL;
    fprintf(f, "specimen\ttest\tpath\tsetting\tsigma3\tsigma1\tsigma3_MPa\tsigma1_MPa\tq\t"
               "friction_deg\tcohesion_MPa\n");
    for (int i = 0; i < res->nseed; i++) {
        const cal_specimen *c = &res->spec[i];
        for (int k = 0; k < CAL_NCONF; k++) {
            if (!isfinite(c->conf_s1[k]))
                continue;
            fprintf(f, "%d\t%d\t%s\t%.17g\t%.17g\t%.17g\t%.17g\t%.17g\t%.17g\t%.17g\t%.17g\n",
                    i, k, prop ? "ratio" : "sigma3_over_ucs", prop ? ra[k] : fr[k],
                    c->conf_s3[k], c->conf_s1[k],
                    (double)units_stress_to_mpa(u, c->conf_s3[k]),
                    (double)units_stress_to_mpa(u, c->conf_s1[k]), c->q, c->friction_signed,
                    (double)units_stress_to_mpa(u, c->cohesion_signed));
        }
    }
}

void cal_write_k_pressure(FILE *f, const cal_result *res)
{
    fprintf(f, "pressure\tpressure_MPa\tk_yy_mD\tk_yy_seed_sd_mD\tk_yy_over_k0\n");
    for (int q = 0; q < res->nkp; q++)
        fprintf(f, "%.17g\t%.17g\t%.17g\t%.17g\t%.17g\n", res->kp_stress[q], res->kp_mpa[q],
                res->kp_md[q], res->kp_md_sd[q], res->kp_rel[q]);
}

void cal_write_seeds(FILE *f, const rock_file *r, const cal_result *res)
{
    const dem_units *u = &res->mat.units;
    dem_units d;
    if (!res->mat.have_units)
        units_defaults(&d), u = &d;
    fprintf(f, "specimen\tucs\te50\tpoisson\ttensile\tk0\tucs_MPa\te50_GPa\ttensile_MPa\tk0_mD\t"
               "events_unconfined\tevents_tension\tplaten_failures_tension\tq\tfriction_deg\t"
               "cohesion_MPa\tk_hydrostatic_mD\n");
    for (int i = 0; i < res->nseed; i++) {
        const cal_specimen *c = &res->spec[i];
        /* the physical columns with the digits their doubles support (units_fmt) */
        const int kind[6] = {UNITS_STRESS, UNITS_MODULUS, UNITS_STRESS,
                             UNITS_PERM,   UNITS_STRESS,  UNITS_PERM};
        const double v[6] = {c->ucs, c->e50, c->tensile, c->k0, c->cohesion, c->khydro};
        /* a calibration's property no target identifies: no physical number
         * (the dimensionless columns stay: they are the held parameters') */
        const int prop[6] = {CAL_UCS, CAL_E50, CAL_TENSILE, CAL_K0, CAL_COHESION, CAL_K_HYDRO};
        char ph[6][40], why[400];
        for (int k = 0; k < 6; k++) {
            if (r && !cal_identified(r, res, prop[k], why, sizeof why))
                snprintf(ph[k], sizeof ph[k], "nan");
            else
                units_fmt(ph[k], sizeof ph[k], u, kind[k], v[k]);
        }
        fprintf(f, "%d\t%.17g\t%.17g\t%.17g\t%.17g\t%.17g\t%s\t%s\t%s\t%s\t%ld\t%ld\t%ld", i,
                c->ucs, c->e50, c->poisson, c->tensile, c->k0, ph[0], ph[1], ph[2], ph[3],
                c->events_c, c->events_t, c->platen_failures_t);
        fprintf(f, "\t%.17g\t%.17g\t%s\t%s\n", c->q, c->friction, ph[4], ph[5]);
    }
}

void cal_print_summary(FILE *f, const rock_file *r, const cal_result *res)
{
    stat_fstr(f, "rock", r ? r->name : "(predict)");
    stat_fint(f, "seeds", res->nseed);
    if (r) {
        stat_fint(f, "targets", res->ntarget);
        stat_fdouble(f, "misfit", res->misfit);
        stat_fdouble(f, "misfit_per_target", res->ntarget ? res->misfit / res->ntarget : 0);
        stat_fint(f, "evaluations", res->evals);
    }
    stat_fint(f, "specimen_runs", res->runs);
    if (res->nkp)
        stat_fint(f, "specimen_runs_k_pressure", res->runs_kp);
    stat_fdouble(f, "seconds", res->seconds);
    stat_fdouble(f, "seconds_specimens", res->t_specimens);
    stat_fdouble(f, "seconds_build", res->t_build);
    stat_fdouble(f, "seconds_events", res->t_events);
    stat_fdouble(f, "seconds_flow", res->t_flow);
    for (int p = 0; p < CAL_NPROP; p++) {
        char k[64];
        if (p > CAL_K0 && !(r && r->t[p].set) && !isfinite(res->mean[p]))
            continue;
        /* a friction angle (and its cohesion) only where q > 1: say from how
         * many seeds, and no scatter from fewer than two */
        int conf = p == CAL_FRICTION || p == CAL_COHESION, nf = seeds_with_friction(res);
        snprintf(k, sizeof k, "%s_%s", prop_names[p], prop_units[p]);
        char why[400];
        if (r && !cal_identified(r, res, p, why, sizeof why)) { /* not a number */
            stat_fstr(f, k, why);
            continue;
        }
        stat_fdouble(f, k, res->mean[p]);
        snprintf(k, sizeof k, "%s_seed_sd", prop_names[p]);
        stat_fdouble(f, k, conf && nf < 2 ? NAN : res->sd[p]);
        if (conf) {
            snprintf(k, sizeof k, "%s_seeds", prop_names[p]);
            stat_fint(f, k, nf);
            snprintf(k, sizeof k, "%s_seeds_none", prop_names[p]);
            stat_fint(f, k, res->nseed - nf);
        }
        if (r && r->t[p].set) {
            snprintf(k, sizeof k, "%s_target", prop_names[p]);
            stat_fdouble(f, k, r->t[p].value);
            snprintf(k, sizeof k, "%s_closed_form", prop_names[p]);
            stat_fdouble(f, k, res->predicted[p]);
        }
    }
    for (int j = 0; r && j < res->nkr; j++) {
        char k[64];
        snprintf(k, sizeof k, "k_ratio_hydrostatic@%g", r->kr[j].pressure_mpa);
        stat_fdouble(f, k, res->kr_mean[j]);
        snprintf(k, sizeof k, "k_ratio_hydrostatic@%g_seed_sd", r->kr[j].pressure_mpa);
        stat_fdouble(f, k, res->kr_sd[j]);
        snprintf(k, sizeof k, "k_ratio_hydrostatic@%g_target", r->kr[j].pressure_mpa);
        stat_fdouble(f, k, r->kr[j].value);
    }
    stat_fstr(f, "model", res->model == BOND_MODEL_FRICTIONAL ? "frictional" : "paper");
    if (isfinite(res->q_mean)) {
        stat_fstr(f, "confined_path",
                  res->confined_path == CAL_PATH_PROPORTIONAL ? "proportional" : "constant");
        stat_fdouble(f, "q_of_mean_peaks", res->q_mean);
        stat_fdouble(f, "c0_of_mean_peaks_MPa", res->c0_mean_mpa);
        /* the angle of the means' envelope, and how many seeds the achieved
         * mean leaves out (q <= 0: no angle at all) */
        stat_fdouble(f, "friction_angle_of_mean_peaks_deg",
                     res->q_mean > 0 ? asin((res->q_mean - 1) / (res->q_mean + 1)) * 180 / M_PI
                                     : NAN);
        int np = 0;
        for (int i = 0; i < res->nseed; i++)
            np += isfinite(res->spec[i].friction_signed);
        stat_fint(f, "seeds_q_not_positive", res->nseed - np);
    }
    const material_params *m = &res->mat;
    stat_fdouble(f, "E", m->E);
    stat_fdouble(f, "G", m->G);
    stat_fdouble(f, "Ct", m->Ct);
    stat_fdouble(f, "Cs", m->Cs);
    stat_fdouble(f, "Cg", m->Cg);
    stat_fdouble(f, "radius_factor", m->radius_factor);
    if (r && (r->t[CAL_FRICTION].set || r->t[CAL_COHESION].set))
        stat_fint(f, "seeds_no_friction_angle", res->nseed - seeds_with_friction(res));
    if (r) {
        char ids[512] = "", un[512] = "";
        for (int k = 0; k < CALP_N; k++) {
            char *d = res->identified[k] ? ids : un;
            size_t n = strlen(d);
            snprintf(d + n, 512 - n, "%s%s", n ? "; " : "", param_names[k]);
        }
        stat_fstr(f, "identified", ids[0] ? ids : "(none)");
        stat_fstr(f, "unidentifiable", un[0] ? un : "(none)");
        for (int k = 0; k < r->nmissing; k++)
            stat_fstr(f, "missing", r->missing[k]);
    }
}
