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
    event_run_choices c = {given, conf};
    o->path = p;
    err[0] = 0;
    return event_options_check(o, &mat, &mo, &c, err, 512);
}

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
    event_options_defaults(&o);
    o.stability_next = EVENT_STABILITY_NEXT_MODE;
    CHECK(run(&o, BOND_MODEL_FRICTIONAL, LOADING_BIAXIAL, NULL, 0, -1, err) == DEM_OK,
          "frictional: --stability-next mode accepted with the default check (%s)", err);
    event_options_defaults(&o);
    o.stability_next = EVENT_STABILITY_NEXT_MODE;
    CHECK(run(&o, BOND_MODEL_FRICTIONAL, LOADING_BIAXIAL, NULL, 1, -1, err) == DEM_EUSAGE &&
              strstr(err, "need the stability check"),
          "frictional with --stability-every 0: --stability-next refused (%s)", err);
    event_options_defaults(&o);
    o.stability_multiplier = 1;
    CHECK(run(&o, BOND_MODEL_PAPER, LOADING_BIAXIAL, NULL, 0, -1, err) == DEM_EUSAGE,
          "paper model: --stability-multiplier without the check refused");
    event_options_defaults(&o);
    CHECK(run(&o, BOND_MODEL_FRICTIONAL, LOADING_CONFINED, NULL, 0, -1, err) == DEM_EUSAGE &&
              strstr(err, "proportional loading only"),
          "frictional under confinement refused (%s)", err);
    event_options_defaults(&o);
    o.stability_every = 5;
    CHECK(run(&o, BOND_MODEL_PAPER, LOADING_CONFINED, NULL, 1, -1, err) == DEM_EUSAGE,
          "the stability check under confinement refused");
    stress_path p = {.source = "p.tsv", .n = 0};
    event_options_defaults(&o);
    CHECK(run(&o, BOND_MODEL_PAPER, LOADING_CONFINED, &p, 0, -1, err) == DEM_EUSAGE &&
              strstr(err, "hold 1 1"),
          "a path from 0 on a stream confined at 1 refused (%s)", err);
    p.start_axial = p.start_lateral = 1;
    event_options_defaults(&o);
    CHECK(run(&o, BOND_MODEL_PAPER, LOADING_CONFINED, &p, 0, -1, err) == DEM_OK,
          "a path from hold 1 1 on a stream confined at 1 accepted");
    event_options_defaults(&o);
    CHECK(run(&o, BOND_MODEL_PAPER, LOADING_UNIAXIAL_AXIAL, &p, 0, -1, err) == DEM_EUSAGE,
          "a path on a uniaxial stream refused");
    event_options_defaults(&o);
    CHECK(run(&o, BOND_MODEL_PAPER, LOADING_CONFINED, &p, 0, 2, err) == DEM_EUSAGE &&
              strstr(err, "exclude each other"),
          "--confinement with --path refused");
    event_options_defaults(&o);
    CHECK(run(&o, BOND_MODEL_PAPER, LOADING_BIAXIAL, NULL, 0, 2, err) == DEM_EUSAGE,
          "--confinement on a biaxial stream refused");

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
