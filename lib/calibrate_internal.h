/* SPDX-License-Identifier: GPL-2.0-or-later */
/* calibrate's laboratory (not an API beyond calibrate's files): the
 * specimens of the ensemble and the standard tests run on them
 * (lib/calibrate_lab.c), used by the search and the forward run
 * (lib/calibrate_search.c).  Every test runs the modules of the tools
 * (lib/modules.h) on the specimen's stream: `pack | cement` once per
 * seed, then `assemble | load-step [| flow]` per test, with their checks. */
#ifndef DEM_CALIBRATE_INTERNAL_H
#define DEM_CALIBRATE_INTERNAL_H

#include <stdio.h>

#include "calibrate.h"
#include "modules.h"
#include "records.h"

/* One seed's specimen: its stream as pack and cement made it, and its
 * grains and bonds read back from it (counts; which bonds are a platen's). */
typedef struct {
    dem_stream cemented;
    grain_set g;
    bond_set b;
    double k0; /* frame 0 k_yy, mm^2, c_r = c_l = 1 */
    int left_out; /* a test found no load-bearing path: out of the ensemble */
    char left_out_why[400];
} cal_lab_specimen;

typedef struct {
    const cal_options *o;
    double cement_ratio;
    int model, confined_path; /* BOND_MODEL_*, CAL_PATH_* */
    int joint_elements;       /* the flat-joint model's (0: assemble's default) */
    int have_friction;        /* the Coulomb models' contact friction given (else assemble's) */
    double friction;
    dem_units units;
    cal_lab_specimen *sp;
    int nsp;
    long runs;
    double t_specimens, t_build, t_events, t_flow;
    char *err;
    size_t errlen;
    dem_status st;
    /* the tests with side platens the run has, whose load-bearing paths
     * cal_lab_make_specimens checks before any test: confined (of
     * confined_path), hydrostatic (k_hydrostatic, k_ratio, k-pressure) */
    int probe_confined, probe_hydrostatic;
} cal_lab;

/* The specimens of o's seeds (pack, cement modules); cal_lab_free frees
 * them.  A seed without a load-bearing path under a loading the run uses
 * (assemble's exit 3: the unconfined and tension tests', and those of
 * probe_confined, probe_hydrostatic) is left out of the ensemble before
 * any test. */
dem_status cal_lab_make_specimens(cal_lab *L);
void cal_lab_free(cal_lab *L);
/* Table 2's bond material under the lab's model, as assemble's options give it. */
void cal_lab_material(const cal_lab *L, bond_material *mat);
/* The ensemble with material mat: properties per seed in model units into
 * spec.  need_c: the unconfined compression; need_t: the direct tension;
 * need_k: k0 (once per specimen); need_conf: the confined test (needs
 * need_c); p_hydro > 0: k_yy at that hydrostatic pressure (model units;
 * p_hydro_mpa for messages).  Every test's curve to curves (may be NULL). */
dem_status cal_lab_ensemble(cal_lab *L, const bond_material *mat, int need_c, int need_t,
                            int need_k, int need_conf, double p_hydro, double p_hydro_mpa,
                            cal_specimen *spec, FILE *curves, double stress_scale,
                            double strain_scale);
/* A seed whose test finds no load-bearing path is left out of the ensemble
 * (cal_specimen.left_out, for the rest of the run; its properties NaN) and
 * the others go on; DEM_ECOLLAPSE with the first reason when every seed is
 * left out (cal_lab_any_left, which cal_lab_ensemble returns). */
dem_status cal_lab_any_left(cal_lab *L);
/* k_yy of seed i at the hydrostatic pressure p (model units) into c->khydro
 * (a left-out seed: nothing, DEM_OK). */
dem_status cal_lab_hydrostatic(cal_lab *L, int i, const bond_material *mat, double p,
                               cal_specimen *c, FILE *curves, double pressure_mpa);
/* k_ratio_hydrostatic@P of every seed at the rock file's pressures into spec[i].kr. */
dem_status cal_lab_kr(cal_lab *L, const rock_file *r, const bond_material *mat,
                      cal_specimen *spec);
/* The predicted k against hydrostatic pressure (res->kp_*); kfac: c_r^4 / c_l. */
dem_status cal_lab_k_pressure(cal_lab *L, const bond_material *mat, double kfac,
                              cal_result *res);

/* Physical mean and sd of property p over n seeds (k0, k_hydrostatic: geometric). */
void cal_physical_stats(const dem_units *u, const cal_specimen *spec, int n, int p,
                        double *mean, double *sd);
/* Mean and sample sd of k_ratio j over the seeds. */
void cal_kr_stats(const cal_specimen *spec, int n, int j, double *mean, double *sd);
/* Sum over the rock file's targets of ((pred - target) / uncertainty)^2. */
double cal_misfit(const rock_file *r, const double *pred, const double *kr);

#endif
