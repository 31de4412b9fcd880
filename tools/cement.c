/* SPDX-License-Identifier: GPL-2.0-or-later */
/* cement: add the cement/overgrowth layer to a packing and write the
 * "bonds" section (grain-grain and grain-wall bonds, planar).  The body
 * is the cement module (lib/tool_cement.c), the geometry lib/cement.c. */
#include <stdio.h>

#include "cement.h"
#include "modules.h"
#include "opt.h"
#include "tool.h"
#include "util.h"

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
    const module_io io = {pos[0], format, stats, argc, argv};
    char err[1024];
    tool_exit_on(cement_module(&p, &io, NULL, err, sizeof err), err);
    return 0;
}
