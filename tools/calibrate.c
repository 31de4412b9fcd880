/* SPDX-License-Identifier: GPL-2.0-or-later */
/* calibrate: find the micro-parameters (E, G, Ct, Cs, Cg, c_r) that make an
 * ensemble of specimens reproduce a rock's laboratory properties (a rock
 * file), and write them as a material file for `assemble --material`; or,
 * with --predict MATERIAL, run the standard tests (unconfined compression,
 * direct tension, undeformed k) with a given material.  The body is the
 * calibrate module (lib/tool_calibrate.c), the work lib/calibrate*.c;
 * docs/MODEL-units.md explains the method. */
#include <stdio.h>

#include "calibrate.h"
#include "joint.h"
#include "modules.h"
#include "opt.h"
#include "tool.h"
#include "util.h"

static void progress_to_stderr(void *arg, const char *line, int end)
{
    (void)arg;
    if (end)
        fputc('\n', stderr);
    else
        fprintf(stderr, "\r%s: %s\033[K", dem_progname, line);
    fflush(stderr);
}

/* What calibrate is told besides the search's options. */
typedef struct {
    const char *seeds, *out_dir, *material_out, *predict, *rock_out;
    int confined_path; /* 0 default, 1 constant, 2 proportional */
    char *rock_path; /* the positional ROCKFILE (NULL with --predict) */
} cal_args;

static void parse_options(int argc, char **argv, cal_options *co, cal_args *a)
{
    cal_options_defaults(co);
    *a = (cal_args){.seeds = "1-8"};
    const opt_spec opts[] = {
        {"seeds", OPT_STRING, &a->seeds, OPT_DEST, "the ensemble's packing seeds (1-8, 1,3,5, 2-4,9)",
         0, -1, NULL},
        {"grains", OPT_LONG, &co->grains, OPT_DEST,
         "grains per specimen (pack --grains; 0: the paper's 10 x 20 mm box)", 0, 10000000,
         NULL},
        {"until-post-peak", OPT_DOUBLE, &co->until_post_peak, OPT_DEST,
         "each test stops at the first fall below this fraction of its peak (load-step's rule)",
         0.01, 0.99, NULL},
        {"max-evals", OPT_INT, &co->max_evals, OPT_DEST,
         "most ensemble evaluations of the shape search (Nelder-Mead, GSL nmsimplex2)", 1,
         100000, NULL},
        {"simplex-tol", OPT_DOUBLE, &co->simplex_tol, OPT_DEST,
         "stop the search when the simplex is smaller than this (in log G/E, log Cs/Ct)", 1e-6,
         1, NULL},
        {"material", OPT_STRING, &a->material_out, NULL,
         "write the calibrated material file here (assemble --material reads it)", 0, -1, NULL},
        {"out", OPT_STRING, &a->out_dir, NULL,
         "write the tables achieved, seeds, curves, confined, k-pressure and search (.tsv) here", 0, -1,
         NULL},
        {"predict", OPT_STRING, &a->predict, NULL,
         "no calibration: run the standard tests with this material file", 0, -1, NULL},
        {"confined", OPT_FLAG, &co->confined, NULL,
         "--predict: also the confined test (friction angle, cohesion; a target of each in "
         "--rock-out)", 0, 0, NULL},
        {"hydrostatic-pressure", OPT_DOUBLE, &co->hydro_mpa, NULL,
         "--predict: also k at this hydrostatic pressure, MPa (k_hydrostatic@P in --rock-out)",
         1e-300, 1e300, NULL},
        {"model", OPT_CHOICE, &co->model, "paper",
         "the material model of every specimen (assemble --model; the default is the rock "
         "file's model line, or --predict's material file's; a line naming another model is "
         "an error)", 0, -1, BOND_MODEL_CHOICES},
        {"joint-elements", OPT_INT, &co->joint_elements, NULL,
         "the flat-joint model's elements per interface (assemble --joint-elements; default: "
         "the rock file's or material file's joint_elements line, else "
         JOINT_ELEMENTS_DEFAULT_STR ")", JOINT_ELEMENTS_MIN, JOINT_ELEMENTS_MAX, NULL},
        {"friction", OPT_DOUBLE, &co->friction, NULL,
         "the contacts' friction coefficient of the frictional and flat-joint models "
         "(assemble --friction; default: the rock file's or material file's friction line, "
         "else assemble's 0.5)", 0, BOND_FRICTION_MAX, NULL},
        {"confined-path", OPT_CHOICE, &a->confined_path, "default",
         "--predict --confined: sigma3 held (constant) or sigma1/sigma3 held (proportional; "
         "default: proportional for the frictional and flat-joint models, constant for the "
         "paper's)", 0, -1,
         "default|constant|proportional"},
        {"rock-out", OPT_STRING, &a->rock_out, NULL,
         "--predict: also write the achieved means as a rock file (uncertainty: the standard "
         "error of the mean, seed sd / sqrt(seeds))",
         0, -1, NULL},
        TOOL_OPT_END,
    };
    const opt_table table = {
        "calibrate", "[options] ROCKFILE | --predict MATERIAL [options]",
        "Calibrate the micro-parameters to a rock file's targets (UCS, E at 50 % UCS, Poisson's "
        "ratio, tensile strength, k0, friction angle, cohesion, k at a hydrostatic pressure; "
        "docs/FORMAT.md 'Rock files') over an ensemble of "
        "specimens: the shape ratios G/E and Cs/Ct are searched (Nelder-Mead), the stiffness "
        "and strength scales and c_r follow in closed form, and the found parameters are run "
        "once more as a check.  Writes the material file (--material), the tables (--out) and "
        "a key<TAB>value summary on stdout: achieved properties with their seed spread, the "
        "misfit, specimen runs, time, identified and unidentifiable parameters (a property no "
        "target constrains is 'not identified', without a number, except the modulus, shown "
        "flagged; a value outside the rock file's range is flagged on stderr and in "
        "achieved.tsv; docs/MODEL-calibration.md).  A seed without a load-bearing path (a "
        "test's exit 3 before any event) is left out, said on stderr and in the summary "
        "(seeds_left_out); the run exits 3 only when every seed is.  The material file records "
        "the model (model paper|frictional|flat-joint, the flat joint's joint_elements, and a "
        "given friction).  "
        "Progress on a terminal.",
        opts, 1};
    char *pos[1] = {NULL};
    int npos = opt_parse(&table, argc, argv, pos);
    a->rock_path = npos ? pos[0] : NULL;
    char err[2048];
    if (cal_parse_seeds(co, a->seeds, err, sizeof err) != 0)
        die(EXIT_USAGE, "%s", err);
    co->progress = dem_stderr_is_tty();
    co->k_pressure = a->out_dir != NULL; /* k-pressure.tsv */
    co->progress_fn = progress_to_stderr;
    if (a->predict && npos)
        die(EXIT_USAGE, "--predict runs a material file: no rock file with it");
    if (!a->predict && !npos)
        die(EXIT_USAGE, "a rock file is needed (or --predict MATERIAL); see --help");
    if ((co->confined || co->hydro_mpa > 0) && !a->predict)
        die(EXIT_USAGE, "--confined and --hydrostatic-pressure need --predict (a rock file names "
            "its own tests)");
    if (a->rock_out && !a->predict)
        die(EXIT_USAGE, "--rock-out needs --predict");
    if (a->predict && a->material_out)
        die(EXIT_USAGE, "--material writes a calibrated material: not with --predict");
    co->confined_path = a->confined_path == 0 ? -1
                        : a->confined_path == 1 ? CAL_PATH_CONSTANT
                                                : CAL_PATH_PROPORTIONAL;
    if (!a->predict && opt_given(argc, argv, "confined-path"))
        die(EXIT_USAGE, "--confined-path needs --predict (a rock file names its own: a "
            "confined_path line)");
    if (a->confined_path && !co->confined)
        die(EXIT_USAGE, "--confined-path needs --confined");
    if (co->model != BOND_MODEL_PAPER && co->confined_path == CAL_PATH_CONSTANT)
        die(EXIT_USAGE, "--confined-path constant: the %s model runs under proportional "
            "loading only in the frozen geometry (docs/MODEL-%s.md)", bond_model_name(co->model),
            bond_model_name(co->model));
}

int main(int argc, char **argv)
{
    calibrate_request rq;
    cal_args a;
    parse_options(argc, argv, &rq.co, &a);
    rq.rock_path = a.rock_path, rq.predict = a.predict;
    rq.out_dir = a.out_dir, rq.material_out = a.material_out, rq.rock_out = a.rock_out;
    rq.model_given = opt_given(argc, argv, "model");
    char err[2048];
    tool_exit_on(calibrate_module(&rq, err, sizeof err), err);
    return 0;
}
