/* SPDX-License-Identifier: GPL-2.0-or-later */
/* crack-stats: microcrack statistics of a loaded specimen (paper section 5,
 * Figs. 9-16) from the events, frames and permeability of a stream, written
 * as TSV tables into a folder for the figure scripts.  The stream is copied
 * to stdout only with --pass (the tables are the product; see
 * docs/MODEL-cracks.md).  The body is the crack-stats module
 * (lib/tool_crack_stats.c). */
#include <stdio.h>

#include "cracks.h"
#include "modules.h"
#include "opt.h"
#include "tool.h"
#include "util.h"

/* What crack-stats is told besides the request. */
typedef struct {
    const char *input;
    int stats, format;
} crack_args;

static void parse_options(int argc, char **argv, crack_stats_request *rq, crack_args *a)
{
    *rq = (crack_stats_request){0};
    crack_options *co = &rq->co;
    crack_options_default(co);
    *a = (crack_args){0};
    /* --onset-fraction given or not: the default stays crack_options_default's */
    const double onset_default = co->onset_fraction;
    char onset_help[320];
    snprintf(onset_help, sizeof onset_help,
             "crack initiation: the load at which this fraction of the bonds has cracked "
             "(default %g; given: also in summary.tsv and curve.tsv)",
             onset_default);
    const opt_spec opts[] = {
        {"out", OPT_STRING, &rq->out, NULL, "write the TSV tables into this folder (created)", 1, 0,
         NULL},
        {"pass", OPT_FLAG, &rq->pass, NULL, "copy the stream to stdout (history line added)", 1, 0,
         NULL},
        {"strain-bin", OPT_DOUBLE, &co->strain_bin, OPT_DEST,
         "axial-strain interval of the crack counts (0: strain range / 20)", 0, 1e300, NULL},
        {"angle-bin", OPT_DOUBLE, &co->angle_bin, OPT_DEST,
         "orientation bin width in degrees (must divide 180)", 0.01, 90, NULL},
        {"nonlinear-tol", OPT_DOUBLE, &co->nonlinear_tol, OPT_DEST,
         "relative drop of the secant stiffness that marks nonlinearity", 1e-9, 0.99, NULL},
        {"onset-fraction", OPT_DOUBLE, &co->onset_fraction, NULL, onset_help, 1e-9, 1, NULL},
        {"grid", OPT_INT, &co->grid_nx, OPT_DEST,
         "crack-density cells across the specimen width (at most max(10^4, 4 per grain) "
         "cells in all)", 1, 10000, NULL},
        {"band-width", OPT_DOUBLE, &co->band_width, OPT_DEST,
         "shear-band search width in mm (0: 4 mean grain diameters)", 0, 1e300, NULL},
        {"band-step", OPT_DOUBLE, &co->band_step, OPT_DEST,
         "orientation step of the shear-band search, degrees", 0.01, 10, NULL},
        {"band-from", OPT_CHOICE, &co->band_from, OPT_DEST,
         "cracks the shear band is searched in: after the peak, or all", 1, 0,
         CRACK_BAND_CHOICES},
        {"band-trials", OPT_LONG, &co->band_trials, OPT_DEST,
         "sets of uniform random cracks for the band's Monte-Carlo p-value (0: not tested)", 0,
         100000, NULL},
        {"band-seed", OPT_LONG, &co->band_seed, OPT_DEST,
         "seed of those sets (GSL mt19937; the same seed, the same p-value)", 0, 1e9,
         NULL},
        {"band-alpha", OPT_DOUBLE, &co->band_alpha, OPT_DEST,
         "the band is significant when its p-value is at most this", 1e-9, 0.5, NULL},
        {"load-axis", OPT_CHOICE, &co->load_axis, OPT_DEST,
         "maximum load direction (auto: the larger stress at the peak)", 1, 0,
         CRACK_AXIS_CHOICES},
        {"specimen-at", OPT_STRING, &rq->specimen_at, NULL,
         "events for specimen tables: comma list of N, peak, last, pre:F, post:F", 1, 0, NULL},
        TOOL_OPT_STATS_HELP(&a->stats, "print key<TAB>value statistics on stderr"),
        {"format", OPT_CHOICE, &a->format, "auto", "encoding of the --pass stream", 1, 0,
         TOOL_FORMAT_CHOICES},
        {NULL, 0, NULL, NULL, NULL, 0, 0, NULL}};
    const opt_table table = {
        "crack-stats", "[options] [FILE]",
        "Microcrack statistics of a loaded specimen (paper section 5): load, strain and k/k0 "
        "curves, crack counts per strain interval by mode, orientation histograms of cracks and "
        "interfaces with fabric anisotropy, damage onset, crack density and the shear band with its "
        "kinematics (slip and opening across it, significance, crossing, band or split). "
        "Tables go to --out DIR; the stream is copied to stdout only with --pass.",
        opts, 1};
    char *pos[1] = {NULL};
    co->onset_fraction = -1; /* not given: the default, tables as before */
    int npos = opt_parse(&table, argc, argv, pos);
    a->input = npos ? pos[0] : NULL;
    co->onset_tables = co->onset_fraction > 0;
    if (!co->onset_tables)
        co->onset_fraction = onset_default;
    if (!rq->out && !rq->pass && !a->stats)
        die(EXIT_USAGE, "nothing to do: give --out DIR, --pass or --stats (try --help)");
}

int main(int argc, char **argv)
{
    crack_stats_request rq;
    crack_args a;
    parse_options(argc, argv, &rq, &a);
    const module_io io = {a.input, a.format, a.stats, argc, argv};
    char err[1024];
    tool_exit_on(crack_stats_module(&rq, &io, err, sizeof err), err);
    return 0;
}
