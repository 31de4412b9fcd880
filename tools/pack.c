/* SPDX-License-Identifier: GPL-2.0-or-later */
/* pack: a random packing of discs in a box without overlaps (paper
 * section 4.3.3), or a packing imported from a TSV file; writes the
 * "grains" section.  The method is in lib/pack.c. */
#include <math.h>
#include <stdio.h>

#include "model.h"
#include "opt.h"
#include "pack.h"
#include "stream.h"
#include "tool.h"
#include "util.h"

/* The relaxation's progress reports on stderr, "pack: ..." (pack.h). */
static void progress_to_stderr(void *arg, const char *line)
{
    (void)arg;
    fprintf(stderr, "%s: %s\n", dem_progname, line);
}

int main(int argc, char **argv)
{
    double width, height, dmin, dmax, sigma_ln, density, min_gap, overlap_tol, max_memory,
        progress;
    int distribution, grains, seed, max_iter, stats, format, method, rsa_attempts,
        accept_jamming;
    const char *from;
    const opt_spec opts[] = {
        {"width", OPT_DOUBLE, &width, "10", "box width W, mm (with --grains: the aspect W:H)",
         1e-6, 1e7, NULL},
        {"height", OPT_DOUBLE, &height, "20", "box height H, mm", 1e-6, 1e7, NULL},
        {"dmin", OPT_DOUBLE, &dmin, "0.4", "smallest grain diameter, mm", 1e-9, 1e6, NULL},
        {"dmax", OPT_DOUBLE, &dmax, "0.6", "largest grain diameter, mm", 1e-9, 1e6, NULL},
        {"distribution", OPT_CHOICE, &distribution, "uniform",
         "diameter distribution: uniform in [dmin,dmax], or lognormal with median "
         "sqrt(dmin dmax) truncated to [dmin,dmax]",
         0, -1, PACK_DISTRIBUTION_CHOICES},
        {"sigma-ln", OPT_DOUBLE, &sigma_ln, "0.2",
         "lognormal: standard deviation of ln(diameter)", 1e-6, 2, NULL},
        {"density", OPT_DOUBLE, &density, "0.64", "target areal density (grain area / box area)",
         0.01, 0.9, NULL},
        {"min-gap", OPT_DOUBLE, &min_gap, "0", "smallest surface gap between grains, mm", 0, 1e6,
         NULL},
        {"grains", OPT_INT, &grains, "0",
         "number of grains; the box is scaled at the aspect W:H to hold them at the target "
         "density (0: fill the given box)",
         0, (double)PACK_MAX_GRAINS, NULL},
        {"seed", OPT_INT, &seed, "1", "seed of GSL's mt19937 generator", 1, 2147483647, NULL},
        {"method", OPT_CHOICE, &method, "relax",
         "placement: relax = random positions, overlaps relaxed apart (many grains touch); "
         "rsa = random sequential addition, each grain at random free positions, no overlaps, "
         "grains need not touch (the paper's wording, section 4.3.3; jams near density 0.55)",
         0, -1, PACK_METHOD_CHOICES},
        {"rsa-attempts", OPT_INT, &rsa_attempts, "100000",
         "rsa: consecutive failed positions of one grain that mean the packing is jammed "
         "(placement stops; stat density_reached)", 1, 2000000000, NULL},
        {"accept-jamming", OPT_FLAG, &accept_jamming, NULL,
         "rsa: keep the jammed packing when the target density is above jamming (otherwise "
         "exit 1 naming the density reached)", 0, -1, NULL},
        {"max-iter", OPT_INT, &max_iter, "100000", "limit on relaxation steps", 1, 2000000000,
         NULL},
        {"from", OPT_STRING, &from, NULL,
         "import grains from a TSV of x y radius (mm), '#' comments; box from --width/--height",
         0, -1, NULL},
        {"overlap-tol", OPT_DOUBLE, &overlap_tol, "1e-9",
         "--from: accept overlaps (or gaps short of --min-gap) up to this fraction of the "
         "smaller radius, and shrink the two grains to remove them (stats max_overlap_ratio, "
         "shrunk_grains)",
         0, 0.01, NULL},
        {"max-memory", OPT_DOUBLE, &max_memory, "0",
         "refuse a packing that needs more memory than this, GB (10^9 bytes; 0: half the "
         "physical memory; the need is 128 bytes per grain, docs/MODEL-pack-cement.md)",
         0, 1e9, NULL},
        {"progress", OPT_DOUBLE, &progress, "0",
         "a progress line on stderr every this many seconds: relaxation step, overlapping "
         "pairs, time (0: every second, only on a terminal)", 0, 1e300, NULL},
        TOOL_OPT_STATS(&stats),
        TOOL_OPT_FORMAT(&format, "text"),
        TOOL_OPT_END,
    };
    const opt_table table = {
        "pack", "[options]",
        "Make a random packing of non-overlapping discs in the box [0,W] x [0,H] at a target "
        "areal density (radii drawn to the density, random placement, overlaps relaxed away), "
        "or place grains by random sequential addition (--method rsa, stops at jamming), "
        "or import one with --from; write the grains section.",
        opts, 0};
    opt_parse(&table, argc, argv, NULL);
    double t0 = dem_seconds();
    if (dmax < dmin)
        die(EXIT_USAGE, "--dmax %g is smaller than --dmin %g", dmax, dmin);
    if (from && grains > 0)
        die(EXIT_USAGE, "--from and --grains cannot be combined (the file fixes the grains)");
    if (from && method == PACK_RSA)
        die(EXIT_USAGE, "--from and --method rsa cannot be combined (the file fixes the grains)");
    if (method != PACK_RSA && accept_jamming)
        die(EXIT_USAGE, "--accept-jamming needs --method rsa");
    if (method != PACK_RSA && rsa_attempts != PACK_RSA_ATTEMPTS)
        die(EXIT_USAGE, "--rsa-attempts needs --method rsa");

    char err[1024];
    grain_set g;
    dem_stream s;
    dem_stream_init(&s);
    if (from) {
        pack_import_report irep;
        tool_exit_on(pack_read_tsv_tol(from, width, height, min_gap, overlap_tol, &g, &irep, err,
                                       sizeof err),
                     err);
        grains_to_stream(&s, &g);
        dem_set(&s, "units", "mm");
        if (stats)
            pack_print_import_stats(dem_stats_stream(), &irep, &g);
    } else {
        pack_params p = {.width = width, .height = height, .dmin = dmin, .dmax = dmax,
                         .distribution = distribution, .sigma_ln = sigma_ln,
                         .density = density, .min_gap = min_gap, .grains = grains,
                         .seed = (unsigned long)seed, .max_iter = max_iter,
                         .progress = progress > 0 || dem_stderr_is_tty(),
                         .progress_seconds = progress, .progress_fn = progress_to_stderr,
                         .method = method,
                         .rsa_attempts = rsa_attempts, .accept_jamming = accept_jamming};
        /* what the request needs, before anything is allocated */
        double n = pack_expected_grains(&p), need = pack_memory_needed(n);
        double phys = dem_physical_memory();
        double limit = max_memory > 0 ? max_memory * 1e9 : 0.5 * phys;
        if (n > (double)PACK_MAX_GRAINS)
            die(EXIT_USAGE,
                "a %g x %g mm box at density %g holds about %.3g grains, more than the maximum "
                "%lld (the limit of --grains); it would need about %.3g GB of memory",
                width, height, density, n, PACK_MAX_GRAINS, need / 1e9);
        if (limit > 0 && need > limit) {
            char what[96];
            if (grains > 0)
                snprintf(what, sizeof what, "--grains %d needs", grains);
            else
                snprintf(what, sizeof what, "a %g x %g mm box of about %.3g grains needs", width,
                         height, n);
            die(EXIT_DATA,
                "%s about %.3g GB of memory, more than the limit of %.3g GB (--max-memory%s; "
                "this machine has %.3g GB)",
                what, need / 1e9, limit / 1e9,
                max_memory > 0 ? "" : ", default half the physical memory", phys / 1e9);
        }
        if (p.progress)
            fprintf(stderr, "%s: %.0f grains, about %.3g GB of memory (limit %.3g GB)\n",
                    dem_progname, n, need / 1e9, limit / 1e9);
        pack_report rep;
        tool_exit_on(pack_generate(&p, &g, &rep, err, sizeof err), err);
        grains_to_stream(&s, &g);
        dem_set(&s, "units", "mm");
        dem_set_int(&s, "seed", seed);
        if (stats)
            pack_print_stats(dem_stats_stream(), method, &rep, &g);
    }
    tool_write(&s, format, argc, argv);
    if (stats)
        stat_double("seconds", dem_seconds() - t0);
    grain_set_free(&g);
    dem_stream_free(&s);
    return 0;
}
