/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Calibration to a rock's laboratory properties (calibrate.h,
 * docs/MODEL-units.md "Calibration").  The scalings it relies on were
 * measured with the suite before use: E and G times 0.6 leave every event's
 * element and load factor unchanged (to 4e-12) and divide every strain by
 * 0.6 (to 3e-12); Ct, Cs, Cg times 2 double every load factor and strain
 * exactly; k of every frame is proportional to c_r^4 / c_l (exact to the
 * printed digits) and to 1 / layer thickness. */
#include "calibrate_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_multimin.h>

#include "bond.h"
#include "cement.h"

/* The search state: shape -> closed-form scales -> predicted means. */
typedef struct {
    cal_lab *L;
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
    cal_lab *L = x->L;
    if (L->st != DEM_OK)
        return 1e300;
    bond_material mat;
    cal_lab_material(L, &mat);
    mat.E = x->E0, mat.G = g_over_e * x->E0;
    mat.Ct = x->Ct0, mat.Cs = cs_over_ct * x->Ct0, mat.Cg = r->cg_over_ct * x->Ct0;
    L->st = cal_lab_ensemble(L, &mat, x->need_c, x->need_t, x->need_k, x->need_conf, 0, 0, x->spec,
                       NULL, 1, 1);
    x->evals++;
    if (L->st != DEM_OK)
        return 1e300;
    int n = L->nsp;
    double mu[CAL_NPROP], sd[CAL_NPROP];
    for (int p = 0; p < CAL_NPROP; p++)
        cal_physical_stats(&L->units, x->spec, n, p, &mu[p], &sd[p]);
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
            L->st = cal_lab_hydrostatic(L, i, &real, pm, &x->spec[i], NULL,
                                     r->t[CAL_K_HYDRO].pressure_mpa);
        if (L->st != DEM_OK) { /* the rock file's line names the target */
            char *m = xstrdup(L->err);
            snprintf(L->err, L->errlen, "%s:%ld: %s", r->path, r->t[CAL_K_HYDRO].line, m);
            free(m);
            return 1e300;
        }
        cal_physical_stats(&L->units, x->spec, n, CAL_K_HYDRO, &mu[CAL_K_HYDRO], &sd[CAL_K_HYDRO]);
    }
    /* k / k0 at the k_ratio_hydrostatic pressures: run with the scales, as
     * k_hydrostatic (independent of c_r) */
    for (int j = 0; j < CAL_NKR; j++)
        x->kr_pred[j] = NAN;
    if (r->nkr > 0) {
        bond_material real = mat;
        real.E *= x->b, real.G *= x->b, real.Ct *= x->a, real.Cs *= x->a, real.Cg *= x->a;
        if ((L->st = cal_lab_kr(L, r, &real, x->spec)) != DEM_OK)
            return 1e300;
        for (int j = 0; j < r->nkr; j++) {
            double sdj;
            cal_kr_stats(x->spec, n, j, &x->kr_pred[j], &sdj);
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
    double mf = cal_misfit(r, x->pred, x->kr_pred);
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
    if (cal_searched_g(r))
        g = exp(gsl_vector_get(v, k++));
    if (cal_searched_s(r))
        s = exp(gsl_vector_get(v, k++));
    /* the physical range of the ratios: outside, a wall */
    if (g < 0.05 || g > 20 || s < 0.2 || s > 20)
        return 1e30;
    return evaluate(a->x, g, s);
}

/* The envelope of the seeds' mean confined peaks (q_mean, C0 in MPa). */
static void envelope_of_means(const cal_lab *L, cal_result *res)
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

static void result_common(cal_lab *L, cal_result *res, double t0)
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
    cal_lab L = {.o = o, .cement_ratio = r->cement_ratio, .units = r->units, .err = err,
             .errlen = errlen, .model = r->model, .confined_path = r->confined_path,
             .probe_confined = r->t[CAL_FRICTION].set || r->t[CAL_COHESION].set,
             .probe_hydrostatic = r->t[CAL_K_HYDRO].set || r->nkr > 0 || o->k_pressure};
    dem_status st = cal_lab_make_specimens(&L);
    if (st != DEM_OK) {
        cal_lab_free(&L);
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
    int dim = cal_searched_g(r) + cal_searched_s(r);
    if (dim > 0) {
        nm_arg a = {x, g, s};
        gsl_vector *v = gsl_vector_alloc((size_t)dim), *step = gsl_vector_alloc((size_t)dim);
        int k = 0;
        if (cal_searched_g(r))
            gsl_vector_set(v, k++, log(g));
        if (cal_searched_s(r))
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
        m->model = r->model; /* recorded as the material file's model line */
        m->radius_factor = x->cr, m->length_factor = 1;
        m->have_units = 1, m->units = r->units;
        res->identified[CALP_STIFFNESS] = r->t[CAL_E50].set;
        res->identified[CALP_G_OVER_E] = cal_searched_g(r);
        res->identified[CALP_STRENGTH] = r->t[CAL_UCS].set || r->t[CAL_TENSILE].set;
        res->identified[CALP_CS_OVER_CT] = cal_searched_s(r);
        res->identified[CALP_CG_OVER_CT] = 0;
        res->identified[CALP_RADIUS] = r->t[CAL_K0].set;
        res->identified[CALP_LENGTH] = 0;
        res->identified[CALP_CEMENT] = 0;
        /* the check: the found parameters run for real (not the closed form) */
        bond_material mat;
        cal_lab_material(&L, &mat);
        material_apply(m, &mat);
        if (curves)
            fprintf(curves, "seed\ttest\tevent\tstress\taxial_strain\tlateral_strain\t"
                            "stress_MPa\n");
        /* every test, also those without a target (predicted, in the tables) */
        double ph = r->t[CAL_K_HYDRO].set ? r->t[CAL_K_HYDRO].pressure_mpa : 0;
        st = cal_lab_ensemble(&L, &mat, 1, 1, 1, x->need_conf,
                        ph > 0 ? units_stress_from_mpa(&L.units, ph) : 0, ph, res->spec,
                        curves, 1, 1);
        if (st != DEM_OK && strncmp(err, "k_hydrostatic@", 14) == 0) { /* name the line */
            char *m = xstrdup(err);
            snprintf(err, errlen, "%s:%ld: %s", r->path, r->t[CAL_K_HYDRO].line, m);
            free(m);
        }
        if (st == DEM_OK)
            st = cal_lab_kr(&L, r, &mat, res->spec);
        res->nkr = r->nkr;
        for (int j = 0; j < r->nkr; j++)
            cal_kr_stats(res->spec, L.nsp, j, &res->kr_mean[j], &res->kr_sd[j]);
        for (int i = 0; i < L.nsp; i++) /* k with the found c_r (c_l = 1); left out: 0, nan */
            res->spec[i].k0 = L.sp[i].k0 * pow(x->cr, 4), res->spec[i].khydro *= pow(x->cr, 4);
        if (st == DEM_OK && o->k_pressure)
            st = cal_lab_k_pressure(&L, &mat, pow(x->cr, 4), res);
        res->nseed = L.nsp;
        for (int p = 0; p < CAL_NPROP; p++)
            res->mean[p] = res->sd[p] = NAN;
        for (int p = 0; p < CAL_NPROP; p++)
            cal_physical_stats(&L.units, res->spec, L.nsp, p, &res->mean[p], &res->sd[p]);
        double pm[CAL_NPROP];
        for (int p = 0; p < CAL_NPROP; p++)
            pm[p] = res->mean[p];
        res->misfit = cal_misfit(r, pm, res->kr_mean);
        for (int p = 0; p < CAL_NPROP; p++)
            res->ntarget += r->t[p].set;
        res->ntarget += r->nkr;
    }
    result_common(&L, res, t0);
    free(x);
    cal_lab_free(&L);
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
    cal_lab L = {.o = o, .cement_ratio = m->cement_ratio > 0 ? m->cement_ratio : cp.ratio,
             .err = err, .errlen = errlen, .model = o->model,
             .confined_path = o->confined_path >= 0 ? o->confined_path
                              : o->model != BOND_MODEL_PAPER ? CAL_PATH_PROPORTIONAL
                                                                 : CAL_PATH_CONSTANT,
             .probe_confined = o->confined,
             .probe_hydrostatic = o->hydro_mpa > 0 || o->k_pressure};
    if (m->have_units)
        L.units = m->units;
    else
        units_defaults(&L.units);
    dem_status st = cal_lab_make_specimens(&L);
    if (st == DEM_OK) {
        bond_material mat;
        cal_lab_material(&L, &mat);
        material_apply(m, &mat);
        if (curves)
            fprintf(curves, "seed\ttest\tevent\tstress\taxial_strain\tlateral_strain\t"
                            "stress_MPa\n");
        double ph = o->hydro_mpa;
        st = cal_lab_ensemble(&L, &mat, 1, 1, 1, o->confined,
                        ph > 0 ? units_stress_from_mpa(&L.units, ph) : 0, ph, res->spec, curves,
                        1, 1);
        double kf = pow(m->radius_factor, 4) / m->length_factor;
        if (st == DEM_OK && o->k_pressure)
            st = cal_lab_k_pressure(&L, &mat, kf, res);
        res->nseed = L.nsp;
        for (int i = 0; i < L.nsp; i++)
            res->spec[i].k0 *= kf, res->spec[i].khydro *= kf;
        res->hydro_mpa = ph;
        for (int p = 0; p < CAL_NPROP; p++)
            res->mean[p] = res->sd[p] = NAN;
        for (int p = 0; p < CAL_NPROP; p++)
            cal_physical_stats(&L.units, res->spec, L.nsp, p, &res->mean[p], &res->sd[p]);
    }
    result_common(&L, res, t0);
    cal_lab_free(&L);
    return st;
}

