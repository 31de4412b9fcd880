/* SPDX-License-Identifier: GPL-2.0-or-later */
/* calibrate's laboratory (calibrate_internal.h): the specimens of the ensemble
 * and the standard tests (unconfined compression, direct tension, the
 * undeformed k0, the confined tests and their Mohr-Coulomb fit, k against
 * hydrostatic pressure).  A test is the pipeline a user runs, `assemble |
 * load-step [| flow]` on the specimen's `pack | cement` stream, through
 * the tools' modules (lib/modules.h) and so through their checks
 * (bond_material_finish, event_options_check, the build's check against
 * the stream, the lineage): no private copy of the pipeline. */
#include "calibrate_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bond.h"
#include "cement.h"
#include "model.h"
#include "pack.h"
#include "permeability.h"
#include "records.h"
#include "stream.h"

#ifndef M_PI /* not in C11 <math.h>: GSL brought it to the file this came from */
#define M_PI 3.14159265358979323846
#endif

/* ------------------------------------------------------------------ specimens */

static void probe_paths(cal_lab *L, int i);

/* Each seed's specimen as `pack --grains N --seed S | cement --ratio R`
 * makes it, through the pack and cement modules (their checks included):
 * a pack error's advice names pack's options, so it is said in
 * calibrate's. */
dem_status cal_lab_make_specimens(cal_lab *L)
{
    double t0 = dem_seconds();
    L->nsp = L->o->nseed;
    L->sp = xcalloc((size_t)L->nsp, sizeof *L->sp);
    for (int i = 0; i < L->nsp; i++) {
        cal_lab_specimen *sp = &L->sp[i];
        pack_request pr;
        pack_request_defaults(&pr);
        pr.p.grains = L->o->grains, pr.p.seed = (long)L->o->seed[i];
        dem_stream_init(&sp->cemented);
        char name[64]; /* what the readers' messages call the specimen */
        snprintf(name, sizeof name, "seed %lu's specimen", L->o->seed[i]);
        sp->cemented.source = xstrdup(name);
        dem_status st = pack_module_stream(&pr, &sp->cemented, NULL, L->err, L->errlen);
        if (st != DEM_OK) {
            char why[1024], *advice;
            snprintf(why, sizeof why, "%s", L->err);
            if ((advice = strstr(why, ": the density")) != NULL)
                *advice = 0; /* pack's --density advice: not an option here */
            if (st == DEM_EUSAGE || strstr(why, "GB of memory")) /* pack's checks refused */
                snprintf(L->err, L->errlen, "seed %lu: no specimen of %ld grains (pack: %s)",
                         L->o->seed[i], L->o->grains, why);
            else /* the packing failed: too few grains for the box at that density */
                snprintf(L->err, L->errlen, "seed %lu: no specimen of %ld grains at "
                         "calibrate's areal density 0.64 (calibrate has no --density): give "
                         "more --grains (pack: %s)", L->o->seed[i], L->o->grains, why);
            return st;
        }
        cement_params cp;
        cement_params_defaults(&cp);
        cp.ratio = L->cement_ratio;
        if ((st = cement_module(&cp, NULL, &sp->cemented, L->err, L->errlen)) != DEM_OK)
            return st;
        /* the specimen's grains and bonds: counts, and which bonds are a platen's */
        if ((st = grains_from_stream(&sp->cemented, &sp->g, 1, L->err, L->errlen)) != DEM_OK ||
            (st = bonds_from_stream(&sp->cemented, &sp->g, &sp->b, L->err, L->errlen)) != DEM_OK)
            return st;
        probe_paths(L, i);
    }
    L->t_specimens += dem_seconds() - t0;
    return DEM_OK;
}

/* Table 2's bond material under the cal_lab's model, as assemble's options
 * give it (the frictional model's friction slope is assemble's rule). */
void cal_lab_material(const cal_lab *L, bond_material *mat)
{
    bond_material_defaults(mat);
    mat->model = L->model;
}

void cal_lab_free(cal_lab *L)
{
    for (int i = 0; i < L->nsp; i++) {
        grain_set_free(&L->sp[i].g);
        bond_set_free(&L->sp[i].b);
        dem_stream_free(&L->sp[i].cemented);
    }
    free(L->sp);
    L->sp = NULL;
}

/* The name of a test in messages. */
static const char *test_name(int tension, int loading)
{
    return tension                          ? "tension"
           : loading == LOADING_HYDROSTATIC ? "hydrostatic"
           : loading == LOADING_CONFINED    ? "confined"
           : loading == LOADING_BIAXIAL     ? "proportional confined"
                                            : "unconfined";
}

/* A rule of a module refused the test (a usage error of the tool): say
 * which seed, test and tool, since calibrate has not the option named. */
static void refused(cal_lab *L, unsigned long seed, int tension, int loading, const char *tool)
{
    char *msg = xstrdup(L->err);
    snprintf(L->err, L->errlen, "seed %lu, %s test: %s refuses it: %s", seed,
             test_name(tension, loading), tool, msg);
    free(msg);
}

/* A test's message prefixed with its seed and test (a seed left out of the
 * ensemble is reported with it). */
static void on_seed(cal_lab *L, unsigned long seed, int tension, int loading)
{
    char *msg = xstrdup(L->err);
    snprintf(L->err, L->errlen, "seed %lu, %s test: %s", seed, test_name(tension, loading), msg);
    free(msg);
}

/* assemble's request for a test: the material as its options give it,
 * the loading (confined: the confinement as --confinement would give it,
 * in model units; biaxial: the ratio sigma1 / sigma3 given as
 * confinement, as --ratio); tension: the end caps glued stronger than the
 * rock (the platen bonds CAL_GLUE_FACTOR x wider, a power of 2: exact). */
static void test_assembly(const bond_material *mat, int tension, int loading,
                          double confinement, assemble_request *ar, char *conf, size_t len)
{
    assemble_request_defaults(ar);
    ar->mat = *mat;
    ar->mo.loading = loading;
    if (loading == LOADING_BIAXIAL)
        ar->mo.ratio = confinement, ar->given.ratio = 1;
    if (loading == LOADING_CONFINED) {
        char b[40];
        dem_fmt_double(b, confinement); /* the shortest digits that give the double back */
        snprintf(conf, len, "%s", b);
        ar->given.confinement = conf;
    }
    if (tension)
        ar->platen_bond_scale = CAL_GLUE_FACTOR;
}

/* The load-bearing paths of seed i's specimen before any test: assemble
 * (its skeleton, without load-step) under each loading class the run uses:
 * the unconfined and tension tests' (the top and bottom platens), and the
 * confined or hydrostatic tests' (all four; the confinement or ratio does
 * not change the skeleton).  A seed without one (assemble's exit 3) is left
 * out of the ensemble now, so that every test and every mean of the run is
 * over the same seeds; any other refusal is the test's own to report. */
static void probe_paths(cal_lab *L, int i)
{
    static const double ra[CAL_NCONF] = CAL_CONF_RATIOS;
    int prop = L->confined_path == CAL_PATH_PROPORTIONAL;
    int loading[2] = {LOADING_UNIAXIAL_AXIAL, -1};
    double conf[2] = {0, 0};
    if (L->probe_confined)
        loading[1] = prop ? LOADING_BIAXIAL : LOADING_CONFINED, conf[1] = prop ? ra[0] : 0;
    else if (L->probe_hydrostatic)
        loading[1] = LOADING_HYDROSTATIC;
    bond_material mat;
    cal_lab_material(L, &mat);
    for (int k = 0; k < 2 && loading[k] >= 0; k++) {
        assemble_request ar;
        char cbuf[64];
        test_assembly(&mat, 0, loading[k], conf[k], &ar, cbuf, sizeof cbuf);
        dem_stream s;
        module_stream_copy(&s, &L->sp[i].cemented);
        double tb = 0;
        dem_status st = assemble_module(&ar, NULL, &s, &tb, L->err, L->errlen);
        dem_stream_free(&s);
        if (st == DEM_ECOLLAPSE) {
            on_seed(L, L->o->seed[i], 0, loading[k]);
            L->sp[i].left_out = 1;
            snprintf(L->sp[i].left_out_why, sizeof L->sp[i].left_out_why, "%s", L->err);
            break;
        }
    }
    L->err[0] = 0;
}

/* with_flow: k_yy of frame 0 into sp->k0 or, with kframe, of every frame
 * (one an event, frames_every 1) into kframe[0..max_events] (allocated). */
static dem_status test_flow(cal_lab *L, cal_lab_specimen *sp, dem_stream *s,
                            const event_records *ev, long max_events, double **kframe)
{
    flow_request fr;
    flow_request_defaults(&fr);
    fr.o.direction = FLOW_DIR_Y;
    fr.o.layer_thickness = L->units.layer_thickness_mm, fr.layer_given = 1;
    permeability_stats ps;
    double t = 0;
    dem_status st = flow_module(&fr, NULL, s, &ps, &t, L->err, L->errlen);
    L->t_flow += t;
    if (!kframe) {
        sp->k0 = ps.kyy;
        return st;
    }
    frame_records frs = {0};
    if (st == DEM_OK)
        st = records_read_frames(s, ev, &frs, L->err, L->errlen);
    dem_section *pm = st == DEM_OK ? dem_find(s, "permeability") : NULL;
    int cf = pm ? dem_col(pm, "frame") : -1, ck = pm ? dem_col(pm, "kyy") : -1;
    *kframe = xcalloc((size_t)max_events + 1, sizeof **kframe);
    for (long e = 0; e <= max_events; e++)
        (*kframe)[e] = NAN;
    for (size_t i = 0; pm && cf >= 0 && ck >= 0 && i < pm->nrow; i++) {
        int64_t f = DEM_I(pm, i, cf);
        if (f >= 0 && (size_t)f < frs.n && frs.row[f].event >= 0 &&
            frs.row[f].event <= max_events)
            (*kframe)[frs.row[f].event] = DEM_F(pm, i, ck);
    }
    frame_records_free(&frs);
    return st;
}

/* One test on one specimen, as the user's pipeline `assemble | load-step
 * [| flow]` runs it on the specimen's stream, through the modules and
 * their checks: the events into ev.  loading: LOADING_UNIAXIAL_AXIAL,
 * _HYDROSTATIC, _CONFINED at confinement (model units), _BIAXIAL at the
 * ratio sigma1 / sigma3 given as confinement; tension: the uniaxial case
 * pulled, with glued end caps; with_flow: one event, then k of frame 0
 * (max_events > 0 with kframe: every event a frame, test_flow). */
static dem_status run_gen(cal_lab *L, cal_lab_specimen *sp, const bond_material *mat,
                          int tension, int with_flow, event_records *ev, unsigned long seed,
                          int loading, double confinement, long max_events, double **kframe)
{
    assemble_request ar;
    char conf[64];
    test_assembly(mat, tension, loading, confinement, &ar, conf, sizeof conf);
    dem_stream s;
    module_stream_copy(&s, &sp->cemented);
    double tb = 0;
    dem_status st = assemble_module(&ar, NULL, &s, &tb, L->err, L->errlen);
    L->t_build += tb;
    if (st != DEM_OK) {
        if (st == DEM_EUSAGE)
            refused(L, seed, tension, loading, "assemble");
        if (st == DEM_ECOLLAPSE) /* no load-bearing path: the seed is left out */
            on_seed(L, seed, tension, loading);
        dem_stream_free(&s);
        return st;
    }
    load_step_request lr;
    load_step_request_defaults(&lr);
    lr.eo.frames_every = 0;
    lr.eo.until_post_peak = L->o->until_post_peak;
    if (with_flow)
        lr.eo.max_events = 1;
    if (kframe && max_events > 0)
        lr.eo.max_events = max_events, lr.eo.frames_every = 1;
    lr.reverse_load = tension;
    load_step_result res;
    st = load_step_module(&lr, NULL, &s, &res, L->err, L->errlen);
    L->t_build += res.t_build, L->t_events += res.t_events;
    if (!res.ran && st == DEM_EUSAGE)
        refused(L, seed, tension, loading, "load-step");
    if (!res.ran && st == DEM_ECOLLAPSE) /* no load-bearing path before any event */
        on_seed(L, seed, tension, loading);
    if (res.ran) {
        L->runs++;
        if (st == DEM_ECOLLAPSE) /* the specimen broke after its peak: the events hold it */
            st = DEM_OK;
        if (st != DEM_OK) {
            char *msg = xstrdup(L->err);
            snprintf(L->err, L->errlen, "seed %lu, %s test: %s", seed, test_name(tension, loading),
                     msg);
            free(msg);
        }
    }
    const dem_section *bs = dem_find(&s, "bonds");
    int cj = bs ? dem_col(bs, "joint") : -1; /* --model flat-joint: element rows */
    if (st == DEM_OK)
        st = records_read_events(&s, sp->g.n, cj >= 0 ? bs->nrow : sp->b.n, 1, ev, L->err,
                                 L->errlen);
    for (size_t k = 0; st == DEM_OK && cj >= 0 && k < ev->n; k++) /* an element names its joint */
        if (ev->row[k].mode == MODE_TENSILE || ev->row[k].mode == MODE_SHEAR)
            ev->row[k].element = DEM_I(bs, (size_t)ev->row[k].element, cj);
    if (st == DEM_OK && with_flow)
        st = test_flow(L, sp, &s, ev, max_events, kframe);
    dem_stream_free(&s);
    return st;
}

static dem_status run_test(cal_lab *L, cal_lab_specimen *sp, const bond_material *mat,
                           int tension, int with_flow, event_records *ev, unsigned long seed)
{
    return run_gen(L, sp, mat, tension, with_flow, ev, seed, LOADING_UNIAXIAL_AXIAL, 0, 0, NULL);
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
static dem_status hydrostatic_events(cal_lab *L, int i, const bond_material *mat, event_records *ev,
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
static dem_status hydrostatic_curve(cal_lab *L, int i, const bond_material *mat, int np,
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

dem_status cal_lab_hydrostatic(cal_lab *L, int i, const bond_material *mat, double p,
                                   cal_specimen *c, FILE *curves, double pressure_mpa)
{
    if (L->sp[i].left_out)
        return DEM_OK;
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
 * and sigma3 its lateral stress.  friction, cohesion: cal_mohr_coulomb's
 * rule (q > 0; NaN for q <= 0). */
static dem_status confined_props(cal_lab *L, int i, const bond_material *mat, cal_specimen *c,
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
    cal_mohr_coulomb(CAL_NCONF, c->conf_s3, c->conf_s1, &c->q, &c->c0, &c->friction,
                     &c->cohesion);
    return DEM_OK;
}

/* A seed's properties before its tests: NaN (and the left-out mark of its
 * specimen, which stays for the rest of the run). */
static void specimen_blank(const cal_lab_specimen *sp, cal_specimen *c)
{
    c->ucs = c->e50 = c->poisson = c->tensile = c->k0 = NAN;
    c->q = c->c0 = c->friction = c->cohesion = c->khydro = c->crush_h = NAN;
    for (int k = 0; k < CAL_NCONF; k++)
        c->conf_s3[k] = c->conf_s1[k] = NAN;
    for (int k = 0; k < CAL_NKR; k++)
        c->kr[k] = NAN;
    c->events_c = c->events_t = c->platen_failures_t = 0;
    c->left_out = sp->left_out;
    snprintf(c->left_out_why, sizeof c->left_out_why, "%s", sp->left_out_why);
}

/* A test of seed i found no load-bearing path (exit 3 of assemble or of
 * load-step before any event: the packing's geometry, not the material):
 * the seed is left out of the ensemble for the rest of the run, with the
 * message (L->err, which names seed and test) as its reason. */
static void leave_out(cal_lab *L, int i, cal_specimen *c)
{
    cal_lab_specimen *sp = &L->sp[i];
    sp->left_out = 1;
    snprintf(sp->left_out_why, sizeof sp->left_out_why, "%s", L->err);
    L->err[0] = 0;
    specimen_blank(sp, c);
}

dem_status cal_lab_ensemble(cal_lab *L, const bond_material *mat, int need_c, int need_t,
                            int need_k, int need_conf, double p_hydro, double p_hydro_mpa,
                            cal_specimen *spec, FILE *curves, double stress_scale,
                            double strain_scale)
{
    for (int i = 0; i < L->nsp; i++) {
        cal_specimen *c = &spec[i];
        specimen_blank(&L->sp[i], c);
        if (L->sp[i].left_out)
            continue;
        event_records ev = {0};
        dem_status st;
        if (need_k && !(L->sp[i].k0 > 0)) {
            st = run_test(L, &L->sp[i], mat, 0, 1, &ev, L->o->seed[i]);
            event_records_free(&ev);
            if (st == DEM_ECOLLAPSE) {
                leave_out(L, i, c);
                continue;
            }
            if (st != DEM_OK)
                return st;
        }
        c->k0 = L->sp[i].k0;
        if (need_c) {
            st = run_test(L, &L->sp[i], mat, 0, 0, &ev, L->o->seed[i]);
            if (st == DEM_ECOLLAPSE) {
                leave_out(L, i, c);
                continue;
            }
            if (st != DEM_OK)
                return st;
            compression_props(&ev, c);
            write_curve(curves, &L->units, L->o->seed[i], "unconfined", &ev, stress_scale,
                        strain_scale);
            event_records_free(&ev);
        }
        if (need_t) {
            st = run_test(L, &L->sp[i], mat, 1, 0, &ev, L->o->seed[i]);
            if (st == DEM_ECOLLAPSE) {
                leave_out(L, i, c);
                continue;
            }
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
            if (st == DEM_ECOLLAPSE) {
                leave_out(L, i, c);
                continue;
            }
            if (st != DEM_OK)
                return st;
        }
        if (p_hydro > 0) {
            st = cal_lab_hydrostatic(L, i, mat, p_hydro, c, curves, p_hydro_mpa);
            if (st != DEM_OK)
                return st;
        }
    }
    return cal_lab_any_left(L);
}

dem_status cal_lab_any_left(cal_lab *L)
{
    int first = -1, n = 0;
    for (int i = 0; i < L->nsp; i++)
        if (L->sp[i].left_out)
            n++, first = first < 0 ? i : first;
        else
            return DEM_OK;
    if (n > 0)
        return dem_fail(L->err, L->errlen, DEM_ECOLLAPSE,
                        "every seed was left out of the ensemble (%s; docs/MODEL-calibration.md)",
                        L->sp[first].left_out_why);
    return DEM_OK;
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
                   : p == CAL_FRICTION ? spec[i].friction
                   : p == CAL_COHESION ? spec[i].cohesion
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
void cal_physical_stats(const dem_units *u, const cal_specimen *spec, int n, int p,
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

double cal_misfit(const rock_file *r, const double *pred, const double *kr)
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
dem_status cal_lab_kr(cal_lab *L, const rock_file *r, const bond_material *mat,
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
        if (L->sp[i].left_out)
            continue;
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
void cal_kr_stats(const cal_specimen *spec, int n, int j, double *mean, double *sd)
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
dem_status cal_lab_k_pressure(cal_lab *L, const bond_material *mat, double kfac,
                                   cal_result *res)
{
    double crush = INFINITY;
    long runs0 = L->runs;
    int n = 0; /* the seeds in the ensemble */
    for (int i = 0; i < L->nsp; i++) {
        if (L->sp[i].left_out)
            continue;
        n++;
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
        if (L->sp[i].left_out)
            continue;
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
