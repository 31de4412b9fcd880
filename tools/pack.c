/* SPDX-License-Identifier: GPL-2.0-or-later */
/* pack: a random packing of discs in a box without overlaps (paper
 * section 4.3.3), or a packing imported from a TSV file; writes the
 * "grains" section.  The body is the pack module (lib/tool_pack.c), the
 * method lib/pack.c. */
#include <stdio.h>

#include "modules.h"
#include "opt.h"
#include "pack.h"
#include "tool.h"
#include "util.h"

/* The relaxation's progress reports on stderr, "pack: ..." (pack.h). */
static void progress_to_stderr(void *arg, const char *line)
{
    (void)arg;
    fprintf(stderr, "%s: %s\n", dem_progname, line);
}

/* What pack is told besides the request. */
typedef struct {
    int stats, format;
} pack_args;

static void parse_options(int argc, char **argv, pack_request *rq, pack_args *a)
{
    pack_request_defaults(rq);
    pack_params *p = &rq->p;
    const opt_spec opts[] = {
        {"width", OPT_DOUBLE, &p->width, OPT_DEST,
         "box width W, mm (with --grains: the aspect W:H)", 1e-6, 1e7, NULL},
        {"height", OPT_DOUBLE, &p->height, OPT_DEST, "box height H, mm", 1e-6, 1e7, NULL},
        {"dmin", OPT_DOUBLE, &p->dmin, OPT_DEST, "smallest grain diameter, mm", 1e-9, 1e6, NULL},
        {"dmax", OPT_DOUBLE, &p->dmax, OPT_DEST, "largest grain diameter, mm", 1e-9, 1e6, NULL},
        {"distribution", OPT_CHOICE, &p->distribution, OPT_DEST,
         "diameter distribution: uniform in [dmin,dmax], or lognormal with median "
         "sqrt(dmin dmax) truncated to [dmin,dmax]",
         0, -1, PACK_DISTRIBUTION_CHOICES},
        {"sigma-ln", OPT_DOUBLE, &p->sigma_ln, OPT_DEST,
         "lognormal: standard deviation of ln(diameter)", 1e-6, 2, NULL},
        {"density", OPT_DOUBLE, &p->density, OPT_DEST,
         "target areal density (grain area / box area)", 0.01, 0.9, NULL},
        {"min-gap", OPT_DOUBLE, &p->min_gap, OPT_DEST, "smallest surface gap between grains, mm",
         0, 1e6, NULL},
        {"grains", OPT_LONG, &p->grains, OPT_DEST,
         "number of grains, the box scaled at the aspect W:H to hold them (0: fill the box)", 0,
         (double)PACK_MAX_GRAINS, NULL},
        {"seed", OPT_LONG, &p->seed, OPT_DEST, "seed of GSL's mt19937 generator", 1, 2147483647,
         NULL},
        {"method", OPT_CHOICE, &p->method, OPT_DEST,
         "placement: relax = random, overlaps relaxed apart; rsa = random sequential addition "
         "(docs/MODEL-pack-cement.md)", 0, -1, PACK_METHOD_CHOICES},
        {"rsa-attempts", OPT_LONG, &p->rsa_attempts, OPT_DEST,
         "rsa: consecutive failed positions of one grain that mean jammed", 1, 2000000000, NULL},
        {"accept-jamming", OPT_FLAG, &p->accept_jamming, NULL,
         "rsa: keep a jammed packing below the target density (else exit 1)", 0, -1, NULL},
        {"max-iter", OPT_LONG, &p->max_iter, OPT_DEST, "limit on relaxation steps", 1,
         2000000000, NULL},
        {"from", OPT_STRING, &rq->from, NULL,
         "import grains from a TSV of x y radius (mm), '#' comments; box from --width/--height",
         0, -1, NULL},
        {"overlap-tol", OPT_DOUBLE, &rq->overlap_tol, OPT_DEST,
         "--from: overlaps up to this fraction of the smaller radius are shrunk away", 0, 0.01,
         NULL},
        {"max-memory", OPT_DOUBLE, &rq->max_memory, "0",
         "refuse a packing that needs more memory than this, GB (0: half the physical memory)",
         0, 1e9, NULL},
        {"progress", OPT_DOUBLE, &p->progress_seconds, OPT_DEST,
         "a progress line on stderr every this many seconds (0: every second, on a terminal)",
         0, 1e300, NULL},
        TOOL_OPT_STATS(&a->stats),
        TOOL_OPT_FORMAT(&a->format, "text"),
        TOOL_OPT_END,
    };
    const opt_table table = {
        "pack", "[options]",
        "Make a random packing of non-overlapping discs in the box [0,W] x [0,H] at a target "
        "areal density, or import one with --from; write the grains section.",
        opts, 0};
    opt_parse(&table, argc, argv, NULL);
    p->progress = p->progress_seconds > 0 || dem_stderr_is_tty();
    p->progress_fn = progress_to_stderr;
}

int main(int argc, char **argv)
{
    pack_request rq;
    pack_args a;
    parse_options(argc, argv, &rq, &a);
    const module_io io = {NULL, a.format, a.stats, argc, argv};
    char err[1024];
    tool_exit_on(pack_module(&rq, &io, err, sizeof err), err);
    return 0;
}
