/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Calibration of the micro-parameters to a rock's laboratory properties
 * (docs/MODEL-units.md, "Calibration"): rock files (targets with their
 * uncertainties and the tests they come from), the standard tests on an
 * ensemble of specimens (unconfined compression: UCS, E at 50 % of UCS,
 * Poisson's ratio; direct tension: tensile strength; the undeformed
 * specimen's k0), the closed-form scales (stiffness, strength, c_r) and the
 * search over the dimensionless shape parameters (G/E, Cs/Ct).  Specimens
 * are made and loaded by the tools' modules (lib/modules.h), with every
 * check of the tools, in memory: each seed's `pack | cement` stream is made
 * once and reused by every evaluation, each test is `assemble | load-step
 * [| flow]` on a copy of it (lib/calibrate_lab.c), and the tension test is
 * the uniaxial case with its unit load reversed (load-step's
 * reverse_load), without a new loading case in mech.c. */
#ifndef DEM_CALIBRATE_H
#define DEM_CALIBRATE_H

#include <stddef.h>
#include <stdio.h>

#include "material.h"
#include "units.h"
#include "util.h" /* dem_status */

/* Direct tension: the platen bonds are this many times wider (stronger and
 * stiffer) than cement makes them, as a laboratory's epoxy end caps are
 * stronger than the rock: with the cement's own platen bonds 16 of the 31
 * failures up to the peak of seeds 1-8 (650 grains) were platen bonds; with
 * 8 (and 128) none is, and the mean strength is 1.824 (1.830) against 1.463
 * with the cement's own (docs/MODEL-units.md).  A power of two, so the widened widths are
 * exact (assemble_request.platen_bond_scale). */
#define CAL_GLUE_FACTOR 8.0
/* the confined test's confining stresses, as fractions of the specimen's UCS */
#define CAL_NCONF 3
#define CAL_NKP 6 /* pressures of the predicted k against hydrostatic pressure */
#define CAL_CONF_FRACTIONS {0.05, 0.15, 0.3}
/* the proportional confined paths (rock file "confined_path proportional",
 * the default of "model frictional"): sigma1 / sigma3 held at these ratios
 * to the peak (biaxial loading); each peak is one point (sigma3, sigma1) of
 * the envelope.  A ratio below q never reaches the envelope (sigma1 =
 * C0 / (1 - q / R)), so the ratios bound the reachable q at 6 (45.6 deg). */
#define CAL_CONF_RATIOS {20.0, 10.0, 6.0}
#define CAL_NKR 8 /* k_ratio_hydrostatic@P lines of a rock file, at most */

/* The properties a rock file can name, the test each comes from. */
enum {
    CAL_UCS = 0,      /* unconfined compressive strength, MPa (test unconfined) */
    CAL_E50,          /* Young's modulus at 50 % of UCS, GPa (unconfined) */
    CAL_POISSON,      /* Poisson's ratio at 50 % of UCS, 1 (unconfined) */
    CAL_TENSILE,      /* tensile strength, MPa (tension: direct tension) */
    CAL_K0,           /* permeability of the undeformed specimen, mD (flow) */
    CAL_FRICTION,     /* friction angle, degrees (confined: Mohr-Coulomb fit of the peaks) */
    CAL_COHESION,     /* cohesion, MPa (confined) */
    CAL_K_HYDRO,      /* k at a hydrostatic pressure, mD (hydrostatic) */
    CAL_NPROP
};
const char *cal_prop_name(int p);
const char *cal_prop_unit(int p);
const char *cal_prop_test(int p);
/* The tests this build can run: unconfined, tension, flow (confined and
 * hydrostatic need the stress paths of load-step --path). */
int cal_test_available(const char *test);

typedef struct {
    int set;
    double value, sd;  /* physical units (cal_prop_unit) */
    double pressure_mpa; /* NAME@P: the test's pressure (k_hydrostatic), else 0 */
    long line;         /* in the rock file */
    char source[400];
} cal_target;

/* A range line, range NAME LO HI UNIT SOURCE: the values the rock type can
 * have; a prediction outside is flagged (achieved.tsv, stderr).  Without a
 * line: the sandstone ranges of Fjaer et al., Petroleum Related Rock
 * Mechanics, 2nd ed., App. A, Table A.1 (ucs 1-250 MPa, e50 0.1-30 GPa,
 * poisson 0-0.45; fixtures/rocks/SOURCES.md), line 0. */
typedef struct {
    int set;
    double lo, hi;
    long line;
    char source[400];
} cal_range;

/* The path of the confined tests (rock file "confined_path"): sigma3 held
 * (CAL_CONF_FRACTIONS of the UCS), or sigma1 / sigma3 held (CAL_CONF_RATIOS). */
enum { CAL_PATH_CONSTANT = 0, CAL_PATH_PROPORTIONAL = 1 };

#define CAL_MISSING_MAX 16
typedef struct {
    char path[512];
    char name[64];
    cal_target t[CAL_NPROP];
    dem_units units;
    double cement_ratio;   /* cement layer ratio (held: not identified by these targets) */
    double start_g_over_e, start_cs_over_ct, cg_over_ct; /* start of the search; Cg/Ct held */
    int nmissing;
    char missing[CAL_MISSING_MAX][200]; /* "name: why" of the values the literature lacks */
    int model;             /* BOND_MODEL_* (rock file "model paper|frictional|flat-joint") */
    long model_line;       /* its line (0: no model line, the paper's model) */
    /* "joint_elements N" (model flat-joint only): the elements per interface
     * of every specimen (0: assemble's default, JOINT_ELEMENTS_DEFAULT) */
    int joint_elements;
    long joint_elements_line;
    /* "friction MU" (models frictional and flat-joint only, in [0, 10]): the
     * contacts' friction coefficient of every specimen, held (assemble
     * --friction; the flat joint's broken elements) */
    int have_friction;
    double friction;
    long friction_line;
    int confined_path;     /* CAL_PATH_* of the confined tests */
    long confined_path_line; /* its line (0: the model's default) */
    cal_range range[CAL_NPROP];
    /* k_ratio_hydrostatic@P: k / k0 at hydrostatic pressure P (MPa), one line
     * per pressure, increasing order not required */
    int nkr;
    cal_target kr[CAL_NKR];
} rock_file;
/* The default range of property p (0: none). */
int cal_default_range(int p, double *lo, double *hi);

/* Read a rock file (docs/FORMAT.md, "Rock files").  DEM_OK, or DEM_EDATA
 * with "path:line: what" for unknown keys, a target without an uncertainty,
 * unit or source, a unit that is not the property's, an impossible value,
 * a target whose test this build cannot run, or no target at all. */
dem_status rock_read(const char *path, rock_file *r, char *err, size_t errlen);
/* calibrate --model M (model_given), --joint-elements N (> 0) and
 * --friction MU (>= 0) on a rock file read by rock_read: the rock file's
 * model line, when it has one, must be M (DEM_EUSAGE otherwise: its targets
 * and keys are that model's), N is the flat-joint model's and MU a
 * Coulomb model's (frictional, flat-joint), each DEM_EUSAGE with another
 * model or beside the file's own line; the confined path's default
 * follows the model.  DEM_OK, or the status with a message. */
dem_status rock_apply_options(rock_file *r, int model_given, int model, int joint_elements,
                              double friction, char *err, size_t errlen);

/* The specimens and how they are loaded. */
typedef struct {
    int nseed;
    unsigned long seed[256];
    long grains;               /* per specimen (pack --grains); 0: the paper's 10 x 20 mm box */
    double until_post_peak;    /* stop rule of each test */
    int max_evals;             /* shape evaluations of the search */
    double simplex_tol;        /* stop when the simplex size (in log of the shape) is below */
    int progress;              /* progress lines through progress_fn */
    int k_pressure;            /* also the predicted k against hydrostatic pressure (kp_*) */
    int confined;              /* cal_predict: also the confined test (friction, cohesion) */
    double hydro_mpa;          /* cal_predict: > 0, also k at this hydrostatic pressure, MPa */
    int model;                 /* cal_predict: BOND_MODEL_* (calibrate --model) */
    /* cal_predict: elements per interface of the flat-joint model
     * (calibrate --joint-elements; 0: the material file's joint_elements,
     * else assemble's default).  cal_calibrate takes the rock file's. */
    int joint_elements;
    double friction;           /* calibrate --friction (< 0: not given) */
    int confined_path;         /* cal_predict: CAL_PATH_* (-1: the model's default) */
    void (*progress_fn)(void *arg, const char *line, int end);
    void *progress_arg;
} cal_options;
void cal_options_defaults(cal_options *o); /* seeds 1-8, 650 grains, 0.5, 60 evaluations, 0.01 */
/* "1-8", "1,3,5", "2-4,9": 0, or -1 with a message. */
int cal_parse_seeds(cal_options *o, const char *list, char *err, size_t errlen);

/* One specimen's measured properties (model units; NaN when the test was not run). */
typedef struct {
    double ucs, e50, poisson, tensile, k0; /* stresses, modulus: model units; k0: mm^2 */
    /* confined: the Mohr-Coulomb fit sigma1 = q sigma3 + C0 of the peak axial
     * stresses at CAL_NCONF confinements (fractions CAL_CONF_FRACTIONS of the
     * specimen's UCS); friction and cohesion by the one rule of
     * cal_mohr_coulomb: for q > 0 (phi < 0 when q < 1), NaN for q <= 0 */
    double q, c0, friction, cohesion;
    double khydro;   /* k_yy at the hydrostatic pressure of the target, mm^2 (c_r = 1) */
    double kr[CAL_NKR]; /* k_yy / k0 at the k_ratio_hydrostatic pressures */
    double conf_s3[CAL_NCONF], conf_s1[CAL_NCONF]; /* the confined peaks (model units) */
    double crush_h;  /* the largest hydrostatic stress of the run (model units) */
    long events_c, events_t;
    long platen_failures_t; /* tension: platen-bond failures up to the peak (0 with glued caps) */
    /* left out of the ensemble: a test of the seed found no load-bearing
     * path (assemble or load-step exit 3 before any event); every property
     * NaN, the reason in left_out_why */
    int left_out;
    char left_out_why[400];
} cal_specimen;

/* The result of a calibration or of the forward run (cal_predict). */
typedef struct {
    material_params mat;
    int nseed;
    cal_specimen spec[256];
    double mean[CAL_NPROP], sd[CAL_NPROP]; /* physical units over the seeds (k0: geometric) */
    double misfit;          /* sum over targets of ((mean - target) / uncertainty)^2 */
    int ntarget;
    int identified[8];      /* per parameter below: 1 identified, 0 held (unidentifiable) */
    long runs;              /* specimen runs (tests) */
    double hydro_mpa;       /* cal_predict: the pressure of khydro (0: not run) */
    long runs_kp;           /* of them not counted in runs: the k-pressure table's */
    long evals;             /* shape evaluations */
    double seconds, t_specimens, t_build, t_events, t_flow;
    double predicted[CAL_NPROP]; /* the closed form's prediction before the final check run */
    /* cal_options k_pressure: the predicted k against hydrostatic pressure,
     * at CAL_NKP fractions 1/(CAL_NKP+1) .. of the smallest crushing pressure
     * over the seeds (geometric means over the seeds) */
    int nkp;
    double kp_stress[CAL_NKP], kp_mpa[CAL_NKP], kp_md[CAL_NKP], kp_md_sd[CAL_NKP],
        kp_rel[CAL_NKP];
    int nkr;                         /* k_ratio_hydrostatic targets run */
    double kr_mean[CAL_NKR], kr_sd[CAL_NKR], kr_predicted[CAL_NKR];
    int model, confined_path;        /* what ran */
    int joint_elements;              /* elements per interface that ran (flat-joint; else 0) */
    double friction;                 /* the contacts' mu that ran (frictional, flat-joint) */
    double q_mean, c0_mean_mpa;      /* the envelope fitted to the seeds' mean peaks */
} cal_result;
/* The Mohr-Coulomb line sigma1 = q sigma3 + C0 through n points (s3, s1)
 * by least squares; phi = asin((q - 1)/(q + 1)) in degrees and the cohesion
 * c = C0 (1 - sin phi) / (2 cos phi) for any q > 0 (phi < 0: the strength
 * falls with confinement), NaN for q <= 0.  This is the one rule of a
 * friction angle (docs/MODEL-units.md, The standard tests): every table,
 * the summary, the search and --rock-out count and average by it. */
void cal_mohr_coulomb(int n, const double *s3, const double *s1, double *q, double *c0,
                      double *phi_deg, double *cohesion);
/* The counts of that rule over the seeds of res that were not left out:
 * with a friction angle (q > 0), of them with a negative one (0 < q < 1),
 * and without one (q <= 0, or no fit).  with + without = the seeds used. */
typedef struct {
    int with, negative, without, used, left_out;
} cal_friction_counts;
cal_friction_counts cal_count_friction(const cal_result *res);

/* The shape parameters a rock file's targets set, which the search varies:
 * G/E (a poisson target), Cs/Ct (ucs with tensile, or a friction angle). */
int cal_searched_g(const rock_file *r);
int cal_searched_s(const rock_file *r);

/* Parameters in cal_result.identified. */
enum { CALP_STIFFNESS = 0, CALP_G_OVER_E, CALP_STRENGTH, CALP_CS_OVER_CT, CALP_CG_OVER_CT,
       CALP_RADIUS, CALP_LENGTH, CALP_CEMENT, CALP_N };
const char *cal_param_name(int k);

/* Calibrate: searched shape, closed-form scales, a final check run with the
 * found parameters.  The specimens' curves of the final run go to curves
 * (TSV; may be NULL), every evaluation to search (may be NULL).  DEM_OK, or
 * a status with a message. */
dem_status cal_calibrate(const rock_file *r, const cal_options *o, cal_result *res, FILE *curves,
                         FILE *search, char *err, size_t errlen);
/* The standard tests with a given material (its units, cement ratio: 0 =
 * cement's default 0.25): the forward problem, the make targets' lab
 * tests, and the recovery test's target generator. */
dem_status cal_predict(const material_params *m, const cal_options *o, cal_result *res,
                       FILE *curves, char *err, size_t errlen);
/* A rock file of the result's means with the seed sd as uncertainties
 * (the recovery test's targets). */
void cal_write_rock(FILE *f, const cal_result *res, const char *name);
/* Is property p of the result identified by the rock file's targets?  1,
 * or 0 with why[] naming the held parameter and the target that fixes it. */
int cal_identified(const rock_file *r, const cal_result *res, int p, char *why, size_t len);
/* The achieved-properties table (TSV: a range and a flag column) and the
 * key<TAB>value summary.  cal_range_warnings: one stderr line per
 * identified prediction outside its range (tool: path:line: ...); the count. */
void cal_write_achieved(FILE *f, const rock_file *r, const cal_result *res);
int cal_range_warnings(FILE *f, const char *tool, const rock_file *r, const cal_result *res);
/* One stderr line per seed left out of the ensemble (tool: seed S left
 * out: why), and how many the means are over; the count. */
int cal_left_out_warnings(FILE *f, const char *tool, const cal_result *res);
/* confined.tsv: every seed's confined peaks (sigma3, sigma1, MPa) and its fit. */
void cal_write_confined(FILE *f, const cal_result *res);
/* seeds.tsv: every specimen's properties; with a rock file (NULL: --predict),
 * the physical columns of a property it does not identify are nan. */
void cal_write_seeds(FILE *f, const rock_file *r, const cal_result *res);
/* k-pressure.tsv: the predicted k against hydrostatic pressure (kp_*). */
void cal_write_k_pressure(FILE *f, const cal_result *res);
void cal_print_summary(FILE *f, const rock_file *r, const cal_result *res);

/* ---- the calibrate tool's body (lib/calibrate_tool.c; a module like those of
 * modules.h): the micro-parameters of a rock, or the standard tests ---- */
typedef struct {
    cal_options co;
    const char *rock_path;    /* the rock file (NULL with predict) */
    const char *predict;      /* --predict MATERIAL */
    const char *out_dir, *material_out, *rock_out; /* --out, --material, --rock-out */
    int model_given; /* --model given (else the rock file's or --predict's material file's
                      * model line decides) */
} calibrate_request;
/* The run, its tables and files (each under a registered temporary,
 * renamed together when everything succeeded), the range warnings on
 * stderr and the summary on stdout. */
dem_status calibrate_module(const calibrate_request *rq, char *err, size_t errlen);

#endif
