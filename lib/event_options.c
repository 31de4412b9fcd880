/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The cross-option rules of a loading run (event_options.h), shared by
 * load-step and calibrate so that a rule is stated once. */
#include "event_options.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "stability.h"

dem_status event_options_check(event_options *o, const bond_material *mat, mech_options *mo,
                               const event_run_choices *c, char *err, size_t errlen)
{
    const stress_path *path = o->path;
    if (c->confinement >= 0) {
        if (path) {
            snprintf(err, errlen, "--confinement and --path exclude each other (a path sets "
                                  "the stresses)");
            return DEM_EUSAGE;
        }
        if (mo->loading != LOADING_CONFINED) {
            snprintf(err, errlen, "--confinement needs a stream assembled with --loading "
                     "confined (this one: %s)", mech_loading_name(mo->loading));
            return DEM_EUSAGE;
        }
        mo->confinement = c->confinement;
    }
    int updated = o->geometry == EVENT_GEOMETRY_UPDATED;
    if (!updated && !solver_is_default(&o->solver)) {
        snprintf(err, errlen, "the --solver-* options need --geometry updated (they steer its "
                              "restoration of equilibrium)");
        return DEM_EUSAGE;
    }
    if (!updated && c->updated_given) {
        snprintf(err, errlen, "--control, --geometry-tol and --max-increment need --geometry "
                              "updated");
        return DEM_EUSAGE;
    }
    int explicit_mode = o->solver_mode == EVENT_SOLVER_EXPLICIT;
    if (!explicit_mode && c->explicit_given) {
        snprintf(err, errlen, "--explicit-rate, --explicit-damping and --explicit-settle need --solver explicit");
        return DEM_EUSAGE;
    }
    if (explicit_mode && !updated) {
        snprintf(err, errlen, "--solver explicit needs --geometry updated (its steps move the "
                              "grains on the springs of the deformed geometry; "
                              "docs/MODEL-large.md)");
        return DEM_EUSAGE;
    }
    if (explicit_mode && path) { /* the displacement control would leave it unread */
        snprintf(err, errlen, "--solver explicit does not run --path (its steps drive the top "
                              "platen at --explicit-rate)");
        return DEM_EUSAGE;
    }
    if (explicit_mode && c->steps_given) {
        snprintf(err, errlen, "--geometry-tol and --max-increment steer the event-driven loop's "
                              "steps; --solver explicit steps at --explicit-rate");
        return DEM_EUSAGE;
    }
    /* what the run asks of the strategies against what they declare (events.h) */
    int features = (c->stability_given && o->stability_every > 0 ? FEATURE_STABILITY : 0) |
                   (mat->bending > 0 ? FEATURE_BENDING : 0) |
                   (mat->model == BOND_MODEL_FRICTIONAL ? FEATURE_FRICTIONAL : 0) |
                   (mat->model == BOND_MODEL_FLAT_JOINT ? FEATURE_FLAT_JOINT : 0) |
                   (mo->platen_friction > 0 ? FEATURE_PLATEN_FRICTION : 0);
    dem_status st = events_check_run(o, mo->loading == LOADING_CONFINED, features, err, errlen);
    if (st != DEM_OK)
        return st;
    if (explicit_mode && !(o->until_strain > 0)) {
        snprintf(err, errlen, "--solver explicit needs --until-strain (the platen's travel: "
                              "the run ends there)");
        return DEM_EUSAGE;
    }
    if (updated) { /* the incremental loop (docs/MODEL-large.md) */
        if (o->control == EVENT_CONTROL_DISPLACEMENT && mo->loading == LOADING_UNIAXIAL_LATERAL) {
            snprintf(err, errlen, "--control displacement drives the top platen, which is held "
                     "under --loading uniaxial-lateral");
            return DEM_EUSAGE;
        }
        return DEM_OK;
    }
    /* the frictional model (and the flat-joint model, whose broken
     * elements are its contacts) runs with the stability check on unless
     * --stability-every is given (0: off; docs/MODEL-stability.md) */
    if (bond_model_coulomb(mat) && !c->stability_given)
        o->stability_every = EVENT_STABILITY_RECOMMENDED;
    if ((o->stability_multiplier || o->stability_terms != STABILITY_TERMS_FULL ||
         o->stability_next != EVENT_STABILITY_NEXT_NEAREST ||
         o->stability_test != STABILITY_TEST_CHOLESKY) &&
        !o->stability_every) {
        snprintf(err, errlen, "--stability-terms, --stability-next, --stability-test and "
                 "--stability-multiplier need the stability check (--stability-every N, on by "
                 "default for a --model frictional stream)");
        return DEM_EUSAGE;
    }
    if (path && !mech_loading_both_platens(mo->loading)) {
        snprintf(err, errlen, "--path needs a stream assembled with --loading biaxial, "
                 "hydrostatic or confined (both platens free; this one: %s)",
                 mech_loading_name(mo->loading));
        return DEM_EUSAGE;
    }
    /* a path holds its own start (its "hold" row, else 0): on a confined
     * stream it must be the stream's confinement, or the run and the header's
     * loading_confinement would disagree */
    if (path && mo->loading == LOADING_CONFINED &&
        (path->start_axial != mo->confinement || path->start_lateral != mo->confinement)) {
        char cs[40], a[40], l[40];
        dem_fmt_double(cs, mo->confinement);
        dem_fmt_double(a, path->start_axial);
        dem_fmt_double(l, path->start_lateral);
        snprintf(err, errlen, "%s: the path starts from axial %s, lateral %s, not from the "
                 "stream's confinement %s (loading_confinement): begin the path file with "
                 "the row \"hold %s %s\", or assemble with --loading biaxial",
                 path->source, a, l, cs, cs, cs);
        return DEM_EUSAGE;
    }
    return DEM_OK;
}

dem_status event_confinement_parse(const char *text, const dem_units *u, double *model,
                                   char *err, size_t errlen)
{
    size_t n = strlen(text);
    int mpa = n > 3 && strcmp(text + n - 3, "MPa") == 0;
    double v;
    if (dem_parse_double(text, mpa ? n - 3 : n, &v) != DEM_NUM_OK || !(v >= 0)) {
        snprintf(err, errlen, "--confinement: '%s' is not a stress >= 0 (a number in the "
                 "stream's stress units, or a number and MPa)", text);
        return DEM_EUSAGE;
    }
    if (mpa && !u) {
        snprintf(err, errlen, "--confinement %s: the stream has no units (units_* header keys: "
                 "assemble --units or --material): give the stress in model units", text);
        return DEM_EUSAGE;
    }
    double x = mpa ? units_stress_from_mpa(u, (long double)v) : v;
    if (!(x <= EVENT_CONFINEMENT_MAX)) {
        snprintf(err, errlen, "--confinement %s: above %g model stress units", text,
                 EVENT_CONFINEMENT_MAX);
        return DEM_EUSAGE;
    }
    *model = x;
    return DEM_OK;
}

void event_run_header(dem_stream *s, const stress_path *path, const mech_options *mo,
                      int confinement_given)
{
    /* a path run records its stages (the file is not part of the stream),
     * every one of them; written only with --path, so other streams are
     * unchanged */
    if (path) {
        char tok[128]; /* one stage: a kind, an until and a %.17g number */
        size_t n = (size_t)snprintf(tok, sizeof tok, "hold:%.17g:%.17g", path->start_axial,
                                    path->start_lateral);
        char *desc = xmalloc(n + 1 + path->n * sizeof tok);
        memcpy(desc, tok, n + 1);
        for (size_t i = 0; i < path->n; i++) {
            const path_stage *g = path->stage + i;
            int w = snprintf(tok, sizeof tok, ";%s:%s:%.17g", path_kind_name(g->kind),
                             g->until == UNTIL_STRESS     ? "stress"
                             : g->until == UNTIL_FAILURES ? "failures"
                                                          : "none",
                             g->until == UNTIL_NONE ? 0.0 : g->target);
            memcpy(desc + n, tok, (size_t)w + 1);
            n += (size_t)w;
        }
        dem_set(s, "load_path", desc);
        free(desc);
    } else
        dem_unset(s, "load_path");
    if (confinement_given)
        dem_set_double(s, "loading_confinement", mo->confinement);
}
