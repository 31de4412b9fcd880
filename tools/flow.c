/* SPDX-License-Identifier: GPL-2.0-or-later */
/* flow: the pore network of a cemented specimen and its permeability
 * k_yy (bottom to top) and k_xx (left to right) for the undeformed state
 * and every frame of load-step (paper section 4.3.2, Eqs. 4 and 6).
 * Adds the pores, conduits and permeability sections (and, with
 * --pressures, the pore pressures of every solve); passes the rest of
 * the stream through.  The body is the flow module (lib/tool_flow.c);
 * see docs/MODEL-flow.md. */
#include <stdio.h>

#include "modules.h"
#include "opt.h"
#include "permeability.h"
#include "tool.h"
#include "util.h"

int main(int argc, char **argv)
{
    int format = 0, stats = 0;
    flow_request rq;
    flow_request_defaults(&rq);
    const opt_spec opts[] = {
        {"direction", OPT_CHOICE, &rq.o.direction, OPT_DEST,
         "flow direction: y (bottom to top), x (left to right) or both", 0, -1, "y|x|both"},
        {"solver", OPT_CHOICE, &rq.o.method, OPT_DEST,
         "direct (CHOLMOD factor every frame) or pcg (CG preconditioned by the last factor)", 0,
         -1, "direct|pcg"},
        {"ordering", OPT_CHOICE, &rq.o.ordering, OPT_DEST,
         "fill-reducing ordering of CHOLMOD (auto: amd below 200000 pores, metis from there)", 0,
         -1, ORDERING_CHOICES},
        {"pcg-tol", OPT_DOUBLE, &rq.o.pcg_tol, OPT_DEST, "relative residual at which PCG stops", 1e-16,
         1e-2, NULL},
        {"balance-tol", OPT_DOUBLE, &rq.o.balance_tol, OPT_DEST,
         "largest accepted relative mismatch of inflow and outflow (else exit 4)", 1e-16, 1,
         NULL},
        {"balance-warn", OPT_DOUBLE, &rq.o.balance_warn, OPT_DEST,
         "flow-balance target: solves that miss it are counted and reported", 1e-16, 1, NULL},
        {"radius-factor", OPT_DOUBLE, &rq.o.radius_factor, OPT_DEST,
         "c_r in conduit radius r_p = c_r (L + dn)", 1e-6, 1e6, NULL},
        {"length-factor", OPT_DOUBLE, &rq.o.length_factor, OPT_DEST,
         "c_l in conduit path length l_p = c_l W", 1e-6, 1e6, NULL},
        {"layer-thickness", OPT_DOUBLE, &rq.o.layer_thickness, OPT_DEST,
         "layer thickness t in mm for Darcy's law (0: the mean grain diameter)", 0, 1e6, NULL},
        {"darcy-section", OPT_CHOICE, &rq.o.darcy_section, OPT_DEST,
         "cross-section of Darcy's law: span of the network's grain centres, or box side "
         "(docs/MODEL-flow.md)", 0, -1, FLOW_SECTION_CHOICES},
        {"matrix-market", OPT_STRING, &rq.o.matrix_market, NULL,
         "write the frame-0 system (y, or x with --direction x) to FILE and FILE.rhs", 0, -1,
         NULL},
        {"pressures", OPT_FLAG, &rq.pressures, NULL,
         "add the section pressures: every pore's pressure in every frame's solves", 0, -1,
         NULL},
        {"format", OPT_CHOICE, &format, "auto", "output encoding", 0, -1, TOOL_FORMAT_CHOICES},
        TOOL_OPT_STATS_HELP(&stats, "write pores, conduits, kyy, kxx, anisotropy, flow_balance, "
                                    "frames, seconds to stderr"),
        {NULL, 0, NULL, NULL, NULL, 0, 0, NULL}};
    const opt_table table = {
        "flow", "[options] [FILE]",
        "Build the pore network of a cemented specimen (pores = faces of the bond graph, one "
        "Hagen-Poiseuille conduit across each bond) and compute the permeability k_yy and k_xx "
        "(mm^2) of the undeformed state and of every frame, absolute and relative to frame 0. "
        "Adds the sections pores, conduits and permeability (and, with --pressures, pressures).",
        opts, 1};
    char *pos[1] = {NULL};
    opt_parse(&table, argc, argv, pos);

    rq.radius_given = opt_given(argc, argv, "radius-factor");
    rq.length_given = opt_given(argc, argv, "length-factor");
    rq.layer_given = opt_given(argc, argv, "layer-thickness");
    const module_io io = {pos[0], format, stats, argc, argv};
    char err[1024];
    tool_exit_on(flow_module(&rq, &io, NULL, NULL, NULL, err, sizeof err), err);
    return 0;
}
