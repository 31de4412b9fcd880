/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Rock files and calibrate's options (calibrate.h): the properties a rock
 * file can name and their tests, the reader of the file's targets, ranges,
 * model, confined path and keys (docs/FORMAT.md, "Rock files"), the seeds
 * list, and which shape parameters the targets set.  The search and the
 * forward run are lib/calibrate_search.c, their tests lib/calibrate_lab.c,
 * the report lib/calibrate_report.c. */
#include "calibrate.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bond.h"
#include "cement.h"
#include "joint.h"
#include "kvfile.h"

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
 * A.1, sandstones (fixtures/rocks/SOURCES.md "sandstones in general"): the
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

/* model paper|frictional|flat-joint (BOND_MODEL_CHOICES), confined_path
 * constant|proportional, at k->where. */
static dem_status rock_choice(rock_file *r, kv_file *k, const char *key, int *seen, char *err,
                              size_t errlen)
{
    const char *w = k->where;
    char *val = kv_word(k), *extra = kv_word(k);
    int is_model = strcmp(key, "model") == 0;
    if ((*seen)++)
        return dem_fail(err, errlen, DEM_EDATA, "%s: key %s given twice", w, key);
    int v = !val || extra                        ? -1
            : is_model                           ? bond_model_index(val)
            : strcmp(val, "constant") == 0       ? CAL_PATH_CONSTANT
            : strcmp(val, "proportional") == 0   ? CAL_PATH_PROPORTIONAL
                                                 : -1;
    if (v < 0)
        return dem_fail(err, errlen, DEM_EDATA, "%s: %s: '%s%s%s' is not %s", w, key,
                        val ? val : "", extra ? " " : "", extra ? extra : "",
                        is_model ? "paper, frictional or flat-joint" : "constant or proportional");
    if (is_model)
        r->model = v, r->model_line = k->line;
    else
        r->confined_path = v, r->confined_path_line = k->line;
    return DEM_OK;
}

/* KEY X: one number that ok accepts (want names its range in the
 * message), given at most once (*line: the line it was given at, 0
 * before), at k->where. */
static dem_status rock_number(kv_file *k, const char *key, long *line, int (*ok)(double),
                              const char *want, double *v, char *err, size_t errlen)
{
    const char *w = k->where;
    char *val = kv_word(k), *extra = kv_word(k);
    if (*line)
        return dem_fail(err, errlen, DEM_EDATA, "%s: key %s given twice (first at line %ld)", w,
                        key, *line);
    if (!val || extra || !parse_pos(val, v) || !ok(*v))
        return dem_fail(err, errlen, DEM_EDATA, "%s: %s must be %s, not '%s%s%s'", w, key, want,
                        val ? val : "", extra ? " " : "", extra ? extra : "");
    *line = k->line;
    return DEM_OK;
}

/* friction MU (models frictional and flat-joint: in [0, BOND_FRICTION_MAX],
 * assemble --friction's range), at k->where. */
static dem_status rock_friction(rock_file *r, kv_file *k, char *err, size_t errlen)
{
    double v;
    dem_status st = rock_number(k, "friction", &r->friction_line, bond_friction_ok,
                                "a number in [0, " BOND_FRICTION_MAX_STR "]", &v, err, errlen);
    if (!st)
        r->have_friction = 1, r->friction = v;
    return st;
}

/* joint_elements N (model flat-joint: an integer in [JOINT_ELEMENTS_MIN,
 * MAX], assemble --joint-elements' range: lib/laws/bond.c), at k->where. */
static dem_status rock_joint_elements(rock_file *r, kv_file *k, char *err, size_t errlen)
{
    double v;
    dem_status st = rock_number(k, "joint_elements", &r->joint_elements_line,
                                bond_joint_elements_ok, "an integer in [" JOINT_ELEMENTS_RANGE "]",
                                &v, err, errlen);
    if (!st)
        r->joint_elements = (int)v;
    return st;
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
                        "joint_elements friction confined_path cement_ratio start_g_over_e start_cs_over_ct cg_over_ct "
                        "stiffness_unit_gpa length_unit_mm viscosity_mpa_s layer_thickness_mm)",
                        w, key);
    return st;
}

typedef struct {
    rock_file *r;
    int nt, seen_key[8], seen_model, seen_path;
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
    if (strcmp(key, "confined_path") == 0)
        return rock_choice(c->r, k, key, &c->seen_path, err, errlen);
    if (strcmp(key, "joint_elements") == 0)
        return rock_joint_elements(c->r, k, err, errlen);
    if (strcmp(key, "friction") == 0)
        return rock_friction(c->r, k, err, errlen);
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

/* The confined path of r's model: the rock file's line, else the model's
 * default.  The frozen-geometry frictional and flat-joint models run under
 * proportional loading only (event_options_check): their confined tests
 * hold sigma1 / sigma3, and a confined_path constant line is refused. */
static dem_status rock_confined_path(rock_file *r, char *err, size_t errlen)
{
    int coulomb = r->model == BOND_MODEL_FRICTIONAL || r->model == BOND_MODEL_FLAT_JOINT;
    if (!r->confined_path_line)
        r->confined_path = coulomb ? CAL_PATH_PROPORTIONAL : CAL_PATH_CONSTANT;
    else if (coulomb && r->confined_path == CAL_PATH_CONSTANT)
        return dem_fail(err, errlen, DEM_EDATA,
                        "%s:%ld: confined_path constant: the %s model runs under proportional "
                        "loading only in the frozen geometry (docs/MODEL-%s.md; the updated loop "
                        "is not used for calibration): confined_path proportional",
                        r->path, r->confined_path_line, bond_model_name(r->model),
                        bond_model_name(r->model));
    return DEM_OK;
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
    r->model = BOND_MODEL_PAPER, r->confined_path = CAL_PATH_CONSTANT;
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
    if (st == DEM_OK && r->joint_elements_line && r->model != BOND_MODEL_FLAT_JOINT)
        st = dem_fail(err, errlen, DEM_EDATA,
                      "%s:%ld: joint_elements needs the line model flat-joint", path,
                      r->joint_elements_line);
    if (st == DEM_OK && r->friction_line && r->model != BOND_MODEL_FRICTIONAL &&
        r->model != BOND_MODEL_FLAT_JOINT)
        st = dem_fail(err, errlen, DEM_EDATA,
                      "%s:%ld: friction needs the line model frictional or flat-joint (the "
                      "paper model has no contact friction)", path, r->friction_line);
    if (st == DEM_OK)
        st = rock_confined_path(r, err, errlen);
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

dem_status rock_apply_options(rock_file *r, int model_given, int model, int joint_elements,
                              double friction, char *err, size_t errlen)
{
    if (model_given && r->model_line && model != r->model)
        return dem_fail(err, errlen, DEM_EUSAGE,
                        "--model %s: the rock file %s:%ld names model %s (leave out --model, or "
                        "give --model %s)", bond_model_name(model), r->path, r->model_line,
                        bond_model_name(r->model), bond_model_name(r->model));
    if (model_given)
        r->model = model;
    if (joint_elements > 0 && r->model != BOND_MODEL_FLAT_JOINT)
        return dem_fail(err, errlen, DEM_EUSAGE, "--joint-elements needs the model flat-joint "
                        "(--model flat-joint, or the rock file's model line)");
    if (joint_elements > 0 && r->joint_elements_line)
        return dem_fail(err, errlen, DEM_EUSAGE,
                        "--joint-elements %d: the rock file %s:%ld sets joint_elements %d (leave "
                        "out one of them)", joint_elements, r->path, r->joint_elements_line,
                        r->joint_elements);
    if (joint_elements > 0)
        r->joint_elements = joint_elements;
    if (friction >= 0 && r->model != BOND_MODEL_FRICTIONAL && r->model != BOND_MODEL_FLAT_JOINT)
        return dem_fail(err, errlen, DEM_EUSAGE, "--friction needs the model frictional or "
                        "flat-joint (--model, or the rock file's model line)");
    if (friction >= 0 && r->friction_line)
        return dem_fail(err, errlen, DEM_EUSAGE,
                        "--friction %g: the rock file %s:%ld sets friction %g (leave out one of "
                        "them)", friction, r->path, r->friction_line, r->friction);
    if (friction >= 0)
        r->have_friction = 1, r->friction = friction;
    dem_status st = rock_confined_path(r, err, errlen);
    return st == DEM_EDATA ? DEM_EUSAGE : st; /* a --model the path line does not allow */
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
    o->friction = -1; /* not given: assemble's */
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

int cal_searched_g(const rock_file *r) { return r->t[CAL_POISSON].set; }
/* Cs/Ct: set by the ratio of two strengths, or by the friction angle (a shape target) */
int cal_searched_s(const rock_file *r)
{
    return (r->t[CAL_UCS].set && r->t[CAL_TENSILE].set) || r->t[CAL_FRICTION].set;
}
