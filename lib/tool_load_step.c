/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The load-step module (modules.h): the event-driven loading of section
 * 4.3.3 on an assembled stream, with every check of the tool: the path
 * file, the stream's specimen, material, loading and pins, the rules
 * between the loading options and the model (event_options_check), the
 * build checked against the stream's springs, skeleton and pins, the
 * lineage of the stream's sections.  load-step's main() and calibrate's
 * tests both run it. */
#include "modules.h"

#include <stdlib.h>
#include <string.h>

#include "stress_path.h"
#include "tool.h"
#include "units.h"

void load_step_request_defaults(load_step_request *rq)
{
    memset(rq, 0, sizeof *rq);
    event_options_defaults(&rq->eo);
    rq->given.confinement = -1;
}

/* What the run says on stderr beyond its status: an unsettled slip loop,
 * a soft mode of the skeleton. */
static void run_warnings(const event_stats *es)
{
    /* the frictional model: a slip loop that did not settle is said */
    if (es->slip_unsettled)
        warn("the slip statuses did not settle at %ld of %ld events: contacts off the Coulomb "
             "law by up to %.3g |fn| (at the floor of their secant, or at the --status-cap; "
             "stats slip_*)",
             es->slip_unsettled, es->events, es->max_slip_violation);
    /* a soft mode of the intact skeleton (docs/MODEL-mechanics.md, Pruning) */
    const mech_motion *mf = &es->motion_first, *mp = &es->motion_to_peak;
    if (mf->disp_ratio > MECH_MOTION_WARN || mf->turn_ratio > MECH_MOTION_WARN)
        warn("at the first event grain %lld travels %.3g times the platen displacement and "
             "grain %lld turns its surface by %.3g times it (bound %g): a soft mode of the "
             "intact skeleton (try assemble --mechanism-tol; stats *_grain_*)",
             (long long)mf->disp_grain, mf->disp_ratio, (long long)mf->turn_grain,
             mf->turn_ratio, MECH_MOTION_WARN);
    else if (mp->disp_ratio > MECH_MOTION_WARN || mp->turn_ratio > MECH_MOTION_WARN)
        warn("up to the peak grain %lld travels %.3g times the platen displacement and grain "
             "%lld turns its surface by %.3g times it (bound %g): a soft mode of the damaged "
             "skeleton (stats *_grain_*)",
             (long long)mp->disp_grain, mp->disp_ratio, (long long)mp->turn_grain,
             mp->turn_ratio, MECH_MOTION_WARN);
}

/* The specimen, material, loading and pins of s, the rules of the run
 * (the confinement given in the stream's units), the build and its check
 * against the stream; a system in *m only on DEM_OK. */
static dem_status build_from_stream(const load_step_request *rq, dem_stream *s,
                                    event_options *eo, event_run_choices *rc, grain_set *g,
                                    bond_set *b, mech_system *m, mech_options *mo, char *err,
                                    size_t errlen)
{
    bond_material mat;
    *mo = (mech_options){.ordering = rq->ordering};
    bond_material_defaults(&mat);
    dem_status st;
    if ((st = grains_from_stream(s, g, 1, err, errlen)) != DEM_OK)
        return st;
    if ((st = bonds_from_stream(s, g, b, err, errlen)) != DEM_OK ||
        (st = mech_params_from_stream(s, &mat, mo, err, errlen)) != DEM_OK ||
        (st = mech_pins_from_stream(s, mo, err, errlen)) != DEM_OK)
        goto fail;
    if (rq->confinement) {
        dem_units u;
        int have = units_from_stream(s, &u, err, errlen);
        if (have < 0) {
            st = DEM_EDATA;
            goto fail;
        }
        if ((st = event_confinement_parse(rq->confinement, have ? &u : NULL, &rc->confinement,
                                          err, errlen)) != DEM_OK)
            goto fail;
    }
    if ((st = event_options_check(eo, &mat, mo, rc, err, errlen)) != DEM_OK)
        goto fail;
    st = mech_build(m, g, b, &mat, mo, err, errlen);
    free((void *)mo->pin_dof);
    free((void *)mo->pin_k);
    mo->pin_dof = NULL, mo->pin_k = NULL, mo->npin = 0;
    if (st != DEM_OK)
        goto fail;
    if (rq->reverse_load) /* pulled instead of pushed: the same pattern, the other sign */
        for (size_t j = 0; j < m->ndof; j++)
            m->F[j] = -m->F[j];
    if ((st = mech_check_stream(s, m, err, errlen)) == DEM_OK &&
        (st = dem_check_lineage(s, err, errlen)) == DEM_OK)
        return DEM_OK;
    mech_free(m);
fail:
    free((void *)mo->pin_dof);
    free((void *)mo->pin_k);
    bond_set_free(b);
    grain_set_free(g);
    return st;
}

dem_status load_step_module(const load_step_request *rq, const module_io *io, dem_stream *mem,
                            load_step_result *res, char *err, size_t errlen)
{
    load_step_result own_res;
    if (!res)
        res = &own_res;
    memset(res, 0, sizeof *res);
    event_options eo = rq->eo;
    event_run_choices rc = rq->given;
    rc.confinement = -1;
    stress_path path = {0};
    dem_status st;
    if (rq->path_file) {
        if ((st = path_read(&path, rq->path_file, err, errlen)) != DEM_OK)
            return st;
        eo.path = &path;
    }
    double t0 = dem_seconds();
    dem_stream own, *s = mem;
    if (io) {
        s = &own;
        if ((st = dem_read_path(s, io->input, err, errlen)) != DEM_OK) {
            path_free(&path);
            return st;
        }
    }
    grain_set g = {0};
    bond_set b = {0};
    mech_system m;
    mech_options mo;
    st = build_from_stream(rq, s, &eo, &rc, &g, &b, &m, &mo, err, errlen);
    if (st != DEM_OK) {
        if (io)
            dem_stream_free(s);
        path_free(&path);
        return st;
    }
    double t_build = dem_seconds() - t0, t_factor_build = m.t_factor;
    res->t_build = t_build;
    char msg[1024] = "";
    double t1 = dem_seconds();
    st = events_run(&m, &eo, s, &res->es, msg, sizeof msg);
    res->t_events = dem_seconds() - t1;
    res->ran = 1;
    if (io && st == DEM_OK && msg[0])
        warn("%s", msg);
    if (io)
        run_warnings(&res->es);
    event_run_header(s, eo.path, &mo, rc.confinement >= 0);
    /* new frames: a permeability computed from the old ones goes */
    char dropped_names[256];
    size_t dropped = dem_drop_downstream(s, "load-step", dropped_names, sizeof dropped_names);
    if (io && (st == DEM_OK || st == DEM_ECOLLAPSE || st == DEM_ESINGULAR ||
               st == DEM_EUNRESTORED || st == DEM_EINTERRUPTED))
        tool_write(s, io->format, io->argc, io->argv);
    if (io && io->stats) {
        events_print_stats(dem_stats_stream(), &res->es, &m, eo.check, t_build,
                           m.t_factor - t_factor_build);
        double seconds = dem_seconds() - t0;
        stat_double("seconds", seconds);
        if (res->es.updated) /* the factorizations' share of the run (issue 33) */
            stat_double("seconds_factor_share",
                        seconds > m.t_factor ? m.t_factor / seconds : seconds > 0 ? 1 : 0);
        stat_int("dropped_sections", (long long)dropped);
        if (dropped)
            stat_str("dropped", dropped_names);
    }
    if (st != DEM_OK)
        snprintf(err, errlen, "%s", msg);
    mech_free(&m);
    path_free(&path);
    bond_set_free(&b);
    grain_set_free(&g);
    if (io)
        dem_stream_free(s);
    return st;
}
