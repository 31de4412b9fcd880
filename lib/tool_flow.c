/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The flow module (modules.h): the lineage check of the stream, the
 * material's c_r, c_l and layer thickness where no option gives them, the
 * pore network and the permeability of every frame (lib/permeability.c),
 * its warnings and stats.  flow's main() and calibrate's tests both run
 * it. */
#include "modules.h"

#include "material.h"
#include "tool.h"

void flow_request_defaults(flow_request *rq)
{
    *rq = (flow_request){0};
    permeability_options_defaults(&rq->o);
}

dem_status flow_module(const flow_request *rq, const module_io *io, dem_stream *mem,
                       permeability_stats *ps, double *t_flow, char *err, size_t errlen)
{
    dem_stream own, *s = mem;
    dem_status st;
    if (io) {
        s = &own;
        if ((st = dem_read_path(s, io->input, err, errlen)) != DEM_OK)
            return st;
    }
    double t0 = dem_seconds();
    permeability_stats own_ps;
    if (!ps)
        ps = &own_ps;
    permeability_options o = rq->o;
    if ((st = dem_check_lineage(s, err, errlen)) != DEM_OK)
        goto done;
    /* the material's c_r, c_l and layer thickness (assemble --material,
     * --units), where no option gives them */
    if (material_flow_from_stream(s, rq->radius_given ? NULL : &o.radius_factor,
                                  rq->length_given ? NULL : &o.length_factor,
                                  rq->layer_given ? NULL : &o.layer_thickness, err,
                                  errlen) != 0) {
        st = DEM_EDATA;
        goto done;
    }
    st = permeability_stream_pressures(s, &o, rq->pressures, ps, err, errlen);
    if (t_flow)
        *t_flow = dem_seconds() - t0;
    char msg[1024];
    for (size_t k = 0; io && permeability_warning(ps, &o, k, msg, sizeof msg); k++)
        warn("%s", msg);
    if (st != DEM_OK || !io)
        goto done;
    if (io->stats) {
        permeability_print_stats(dem_stats_stream(), ps);
        stat_double("seconds", dem_seconds() - t0);
    }
    tool_write(s, io->format, io->argc, io->argv);
done:
    if (io)
        dem_stream_free(s);
    return st;
}
