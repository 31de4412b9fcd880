/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The cement module (modules.h): the cement layer of a packing and its
 * bonds (lib/cement.c) as the bonds section with the header keys
 * cement_ratio and l_min; what was computed from the old bonds goes.
 * cement's main() and calibrate's specimens both run it. */
#include "modules.h"

#include "model.h"
#include "tool.h"

static void print_stats(FILE *f, const void *rep) { cement_print_stats(f, rep); }

dem_status cement_module(const cement_params *p, const module_io *io, dem_stream *mem,
                         char *err, size_t errlen)
{
    double t0 = dem_seconds();
    dem_stream own, *s = mem;
    dem_status st;
    if (io) {
        s = &own;
        if ((st = dem_read_path(s, io->input, err, errlen)) != DEM_OK)
            return st;
    }
    grain_set g;
    bond_set b;
    cement_report rep;
    if ((st = grains_from_stream(s, &g, 1, err, errlen)) != DEM_OK)
        goto done;
    if ((st = cement_build(&g, p, &b, &rep, err, errlen)) == DEM_OK) {
        bonds_to_stream(s, &b);
        dem_set_double(s, "cement_ratio", p->ratio);
        dem_set_double(s, "l_min", rep.l_min);
        dem_unset(s, MODEL_PLATEN_BOND_SCALE); /* the new bonds are the cement's own */
        /* new bonds: what was computed from the old ones goes (docs/FORMAT.md) */
        if (io)
            tool_finish(s, io->format, io->argc, io->argv, io->stats, print_stats, &rep, t0);
        else
            dem_drop_downstream(s, "cement", NULL, 0);
        bond_set_free(&b);
    }
    grain_set_free(&g);
done:
    if (io)
        dem_stream_free(s);
    return st;
}
