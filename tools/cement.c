/* SPDX-License-Identifier: GPL-2.0-or-later */
/* cement: add the cement/overgrowth layer to a packing and write the
 * "bonds" section (grain-grain and grain-wall bonds, planar).  The
 * geometry is in lib/cement.c. */
#include <stdio.h>

#include "cement.h"
#include "model.h"
#include "opt.h"
#include "stream.h"
#include "tool.h"
#include "util.h"

static void print_stats(FILE *f, const void *rep) { cement_print_stats(f, rep); }

int main(int argc, char **argv)
{
    cement_params p;
    cement_params_defaults(&p);
    int stats, format;
    const opt_spec opts[] = {
        {"ratio", OPT_DOUBLE, &p.ratio, OPT_DEST,
         "cement layer thickness / grain diameter (layer radius R = r + ratio x 2r)", 1e-6, 100,
         NULL},
        {"l-min", OPT_DOUBLE, &p.l_min, NULL,
         "floor of the bond length L = max(gap, l_min), mm (default 0.01 x mean grain diameter)",
         1e-12, 1e6, NULL},
        TOOL_OPT_STATS(&stats),
        TOOL_OPT_FORMAT(&format, "as the input"),
        TOOL_OPT_END,
    };
    const opt_table table = {
        "cement", "[options] [FILE]",
        "Read a packing (grains), add a cement layer of thickness ratio x diameter to every "
        "grain, and write a bond wherever two layers overlap or a layer reaches a wall: width "
        "W = chord of the overlap, length L = max(surface gap, l_min); crossing bonds are "
        "removed so the bond graph is planar.  Other sections pass through.",
        opts, 1};
    char *pos[1] = {NULL};
    opt_parse(&table, argc, argv, pos);
    double t0 = dem_seconds();

    dem_stream s;
    dem_stream_init(&s);
    tool_read(&s, pos[0]);
    char err[1024];
    grain_set g;
    tool_exit_on(grains_from_stream(&s, &g, 1, err, sizeof err), err);
    bond_set b;
    cement_report rep;
    tool_exit_on(cement_build(&g, &p, &b, &rep, err, sizeof err), err);
    bonds_to_stream(&s, &b);
    dem_set_double(&s, "cement_ratio", p.ratio);
    dem_set_double(&s, "l_min", rep.l_min);
    /* new bonds: what was computed from the old ones goes (docs/FORMAT.md) */
    tool_finish(&s, format, argc, argv, stats, print_stats, &rep, t0);
    bond_set_free(&b);
    grain_set_free(&g);
    dem_stream_free(&s);
    return 0;
}
