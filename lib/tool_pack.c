/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The pack module (modules.h): the checks of the packing's parameters
 * and of its memory, a random packing (lib/pack.c) or an import of a TSV
 * of discs, the grains section and its stats.  pack's main() and
 * calibrate's specimens both run it. */
#include "modules.h"

#include <string.h>

#include "model.h"
#include "tool.h"

void pack_request_defaults(pack_request *rq)
{
    memset(rq, 0, sizeof *rq);
    pack_params_defaults(&rq->p);
    rq->overlap_tol = PACK_OVERLAP_TOL;
}

dem_status pack_module_stream(const pack_request *rq, dem_stream *s, FILE *stats, char *err,
                              size_t errlen)
{
    const pack_params *p = &rq->p;
    dem_status st = pack_params_check(p, rq->from, err, errlen);
    if (st != DEM_OK)
        return st;
    grain_set g;
    if (rq->from) {
        pack_import_report irep;
        if ((st = pack_read_tsv_tol(rq->from, p->width, p->height, p->min_gap, rq->overlap_tol,
                                    &g, &irep, err, errlen)) != DEM_OK)
            return st;
        grains_to_stream(s, &g);
        dem_set(s, "units", "mm");
        if (stats)
            pack_print_import_stats(stats, &irep, &g);
    } else {
        double n, limit;
        if ((st = pack_memory_check(p, rq->max_memory, &n, &limit, err, errlen)) != DEM_OK)
            return st;
        if (p->progress)
            fprintf(stderr, "%s: %.0f grains, about %.3g GB of memory (limit %.3g GB)\n",
                    dem_progname, n, pack_memory_needed(n) / 1e9, limit / 1e9);
        pack_report rep;
        if ((st = pack_generate(p, &g, &rep, err, errlen)) != DEM_OK)
            return st;
        grains_to_stream(s, &g);
        dem_set(s, "units", "mm");
        dem_set_int(s, "seed", p->seed);
        if (stats)
            pack_print_stats(stats, p->method, &rep, &g);
    }
    grain_set_free(&g);
    return DEM_OK;
}

dem_status pack_module(const pack_request *rq, const module_io *io, char *err, size_t errlen)
{
    double t0 = dem_seconds();
    dem_stream s;
    dem_stream_init(&s);
    dem_status st = pack_module_stream(rq, &s, io->stats ? dem_stats_stream() : NULL, err,
                                       errlen);
    if (st == DEM_OK) {
        tool_write(&s, io->format, io->argc, io->argv);
        if (io->stats)
            stat_double("seconds", dem_seconds() - t0);
    }
    dem_stream_free(&s);
    return st;
}
