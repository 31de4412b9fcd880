/* SPDX-License-Identifier: GPL-2.0-or-later */
/* event_options_check (lib/event_options.c), the one statement of the
 * rules between a run's options and its model that load-step and calibrate
 * share (issues 27, 28 item 11): each rule on its own, the frictional
 * model's default stability check applied before the rule of the
 * --stability-* options, and event_confinement_parse. */
#include <string.h>

#include "event_options.h"
#include "unit.h"

static dem_status run(event_options *o, int model, int loading, const stress_path *p,
                      int given, double conf, char *err)
{
    bond_material mat;
    bond_material_defaults(&mat);
    mat.model = model;
    mech_options mo = {.loading = loading, .confinement = 1};
    event_run_choices c = {.stability_given = given, .confinement = conf};
    o->path = p;
    err[0] = 0;
    return event_options_check(o, &mat, &mo, &c, err, 512);
}

/* One rule's case: the options changed from the defaults (an --stability-*
 * option, a stability interval), the model and loading, a path (0: none,
 * 1: from 0, 2: from hold 1 1), --stability-every given, --confinement
 * (< 0: not given); the status wanted and a piece of its message. */
typedef struct {
    const char *what;
    int option, model, loading, path, given;
    double conf;
    dem_status want;
    const char *msg;
} rule_case;
enum { OPT_NONE, OPT_NEXT_MODE, OPT_MULTIPLIER, OPT_EVERY_5 };

int main(void)
{
    event_options o;
    char err[512];
    event_options_defaults(&o);
    CHECK(run(&o, BOND_MODEL_PAPER, LOADING_BIAXIAL, NULL, 0, -1, err) == DEM_OK &&
              o.stability_every == 0, "paper model, biaxial: accepted, no stability check");
    event_options_defaults(&o);
    CHECK(run(&o, BOND_MODEL_FRICTIONAL, LOADING_BIAXIAL, NULL, 0, -1, err) == DEM_OK &&
              o.stability_every == EVENT_STABILITY_RECOMMENDED,
          "frictional: the stability check on by default (every %ld)", o.stability_every);
    const int P = BOND_MODEL_PAPER, F = BOND_MODEL_FRICTIONAL;
    const rule_case cases[] = {
        {"frictional: --stability-next mode with the default check", OPT_NEXT_MODE, F,
         LOADING_BIAXIAL, 0, 0, -1, DEM_OK, ""},
        {"frictional, --stability-every 0: --stability-next refused", OPT_NEXT_MODE, F,
         LOADING_BIAXIAL, 0, 1, -1, DEM_EUSAGE, "need the stability check"},
        {"paper model: --stability-multiplier without the check refused", OPT_MULTIPLIER, P,
         LOADING_BIAXIAL, 0, 0, -1, DEM_EUSAGE, "need the stability check"},
        {"frictional under confinement refused", OPT_NONE, F, LOADING_CONFINED, 0, 0, -1,
         DEM_EUSAGE, "proportional loading only"},
        {"the stability check under confinement refused", OPT_EVERY_5, P, LOADING_CONFINED, 0,
         1, -1, DEM_EUSAGE, "--stability-every runs under proportional loading only"},
        {"a path from 0 on a stream confined at 1 refused", OPT_NONE, P, LOADING_CONFINED, 1, 0,
         -1, DEM_EUSAGE, "hold 1 1"},
        {"a path from hold 1 1 on a stream confined at 1 accepted", OPT_NONE, P,
         LOADING_CONFINED, 2, 0, -1, DEM_OK, ""},
        {"a path on a uniaxial stream refused", OPT_NONE, P, LOADING_UNIAXIAL_AXIAL, 2, 0, -1,
         DEM_EUSAGE, "both platens free"},
        {"--confinement with --path refused", OPT_NONE, P, LOADING_CONFINED, 2, 0, 2, DEM_EUSAGE,
         "exclude each other"},
        {"--confinement on a biaxial stream refused", OPT_NONE, P, LOADING_BIAXIAL, 0, 0, 2,
         DEM_EUSAGE, "needs a stream assembled with --loading confined"},
    };
    for (size_t k = 0; k < sizeof cases / sizeof *cases; k++) {
        const rule_case *c = cases + k;
        stress_path p = {.source = "p.tsv", .n = 0};
        p.start_axial = p.start_lateral = c->path == 2 ? 1 : 0;
        event_options_defaults(&o);
        if (c->option == OPT_NEXT_MODE)
            o.stability_next = EVENT_STABILITY_NEXT_MODE;
        o.stability_multiplier = c->option == OPT_MULTIPLIER;
        o.stability_every = c->option == OPT_EVERY_5 ? 5 : 0;
        dem_status st =
            run(&o, c->model, c->loading, c->path ? &p : NULL, c->given, c->conf, err);
        CHECK(st == c->want && strstr(err, c->msg), "%s (status %d, '%s')", c->what, (int)st, err);
    }

    dem_units u;
    units_defaults(&u);
    u.stiffness_unit_gpa = 0.01;
    double x = -1;
    CHECK(event_confinement_parse("5MPa", &u, &x, err, sizeof err) == DEM_OK &&
              fabs(x - 0.5) < 1e-15, "5MPa at 0.01 GPa a unit: 0.5 (%.17g)", x);
    CHECK(event_confinement_parse("5MPa", NULL, &x, err, sizeof err) == DEM_EUSAGE,
          "5MPa without units refused");
    CHECK(event_confinement_parse("3", NULL, &x, err, sizeof err) == DEM_OK && x == 3,
          "3: model units");
    CHECK(event_confinement_parse("2e12", NULL, &x, err, sizeof err) == DEM_EUSAGE,
          "2e12: above the range");
    CHECK(event_confinement_parse("MPa", &u, &x, err, sizeof err) == DEM_EUSAGE,
          "MPa alone refused");
    return unit_failures != 0;
}
