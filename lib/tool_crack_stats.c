/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The crack-stats module (modules.h): the checks of the options and of
 * the stream, the microcrack analysis (lib/cracks.c), the tables into
 * their folder (named only once the stream and stdout went well), the
 * stream with --pass, the stats.  crack-stats' main() runs it. */
#include "modules.h"

#include <stdlib.h>

#include "tool.h"

dem_status crack_stats_module(const crack_stats_request *rq, const module_io *io, char *err,
                              size_t errlen)
{
    double t0 = dem_seconds();
    const crack_options *co = &rq->co;
    dem_status st = crack_check_options(co, err, errlen);
    if (st != DEM_OK)
        return st;
    dem_stream s;
    if ((st = dem_read_path(&s, io->input, err, errlen)) != DEM_OK)
        return st;
    crack_data d;
    if ((st = dem_check_lineage(&s, err, errlen)) != DEM_OK) {
        dem_stream_free(&s);
        return st;
    }
    if ((st = crack_data_from_stream(&s, &d, err, errlen)) != DEM_OK) {
        dem_stream_free(&s);
        return st;
    }
    int64_t *at = NULL;
    char **tokens = NULL;
    size_t nat = 0;
    crack_summary r;
    if ((st = crack_check_grid(&d, co->grid_nx, err, errlen)) != DEM_OK)
        goto done;
    crack_analyze(&d, co, &r);
    if ((st = crack_parse_events(&d, &r, rq->specimen_at, &at, &tokens, &nat, err, errlen)) !=
        DEM_OK)
        goto done;
    if (rq->out &&
        (st = crack_write_tables(&d, co, &r, rq->out, at, tokens, nat, err, errlen)) != DEM_OK)
        goto done;
    if (rq->pass)
        tool_write(&s, io->format, io->argc, io->argv);
    /* the tables get their names only now: a failed stream or close above
     * has already removed them (exit) */
    if (rq->out && (st = crack_commit_tables(err, errlen)) != DEM_OK)
        goto done;
    if (io->stats) {
        crack_print_stats(dem_stats_stream(), &r);
        stat_double("seconds", dem_seconds() - t0);
    }
done:
    for (size_t k = 0; k < nat; k++)
        free(tokens[k]);
    free(tokens);
    free(at);
    crack_data_free(&d);
    dem_stream_free(&s);
    return st;
}
