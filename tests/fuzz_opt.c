/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Fuzz harness for option parsing: the input, split at NUL bytes, is an
 * argv parsed by opt_parse_r (the non-exiting core of every tool's
 * opt_parse) against a table with one option of every kind and range; the
 * last argument is also given to load-step's --frames-at parser.  Either
 * the parse fails with a message, or every destination holds a value
 * inside its declared range. */
#include <math.h>

#include "events.h"
#include "fuzz.h"
#include "opt.h"

#define MAX_ARGS 64

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *buf = malloc(size + 1);
    if (!buf)
        return 0;
    memcpy(buf, data, size);
    buf[size] = '\0';
    char *argv[MAX_ARGS + 2];
    int argc = 0;
    argv[argc++] = "fuzz";
    for (char *p = buf; p <= buf + size && argc <= MAX_ARGS; p += strlen(p) + 1)
        argv[argc++] = p;
    argv[argc] = NULL;

    int flag = -7, n = -7, choice = -7, bounded = -7;
    double x = NAN, unbounded = NAN;
    const char *str = "unset", *str2 = "unset";
    const opt_spec opts[] = {
        {"stats", OPT_STATS, &flag, NULL, "a flag that may take =FILE", 0, -1, NULL},
        {"n", OPT_INT, &n, "3", "int in a range", -5, 1000, NULL},
        {"any-int", OPT_INT, &bounded, "0", "int without a range", 0, -1, NULL},
        {"x", OPT_DOUBLE, &x, "0.5", "double in a range", 1e-9, 1e6, NULL},
        {"y", OPT_DOUBLE, &unbounded, "0", "double without a range", 0, -1, NULL},
        {"from", OPT_STRING, &str, NULL, "a string", 0, -1, NULL},
        {"name", OPT_STRING, &str2, "dflt", "a string with a default", 0, -1, NULL},
        {"format", OPT_CHOICE, &choice, "auto", "a choice", 0, -1, "auto|text|binary"},
        {NULL, 0, NULL, NULL, NULL, 0, 0, NULL},
    };
    const opt_table t = {"fuzz", "[options] [FILE]", "fuzzed", opts, 1};
    char *pos[1] = {NULL};
    char err[1024] = "";
    int rc = opt_parse_r(&t, argc, argv, pos, err, sizeof err);
    if (rc == OPT_ERROR) {
        FUZZ_ASSERT(err[0] != '\0', "usage error without a message");
    } else if (rc != OPT_HELP && rc != OPT_VERSION) {
        FUZZ_ASSERT(rc == 0 || rc == 1, "%d positional arguments", rc);
        FUZZ_ASSERT(rc == 0 || pos[0] != NULL, "positional argument not stored");
        FUZZ_ASSERT(flag == 0 || flag == 1, "flag %d", flag);
        FUZZ_ASSERT(!opt_stats_file || (flag == 1 && opt_stats_file[0] &&
                                        opt_stats_file > buf && opt_stats_file < buf + size + 1),
                    "--stats=FILE '%s' with flag %d", opt_stats_file ? opt_stats_file : "", flag);
        FUZZ_ASSERT(n >= -5 && n <= 1000, "--n %d", n);
        FUZZ_ASSERT(x >= 1e-9 && x <= 1e6, "--x %g", x);
        FUZZ_ASSERT(isfinite(unbounded), "--y %g", unbounded);
        FUZZ_ASSERT(choice >= 0 && choice <= 2, "--format %d", choice);
        FUZZ_ASSERT(str2 != NULL, "--name lost its default");
    }

    event_options eo;
    event_options_defaults(&eo);
    err[0] = '\0';
    if (event_parse_frames_at(&eo, argv[argc - 1], err, sizeof err) != 0)
        FUZZ_ASSERT(err[0] != '\0', "--frames-at refused without a message");
    free(buf);
    return 0;
}
