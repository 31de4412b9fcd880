/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Option parsing and --help generation from a tool's option table. */
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "opt.h"
#include "stream.h"
#include "util.h"

const char *opt_stats_file;
const char opt_dest_default[] = "(the destination's value)";

/* The n-th name of choices "a|b|c" into buf. */
static void choice_name(const char *choices, int n, char *buf, size_t len)
{
    const char *p = choices;
    for (int i = 0; i < n && p; i++) {
        p = strchr(p, '|');
        if (p)
            p++;
    }
    size_t k = p ? strcspn(p, "|") : 0;
    snprintf(buf, len, "%.*s", (int)k, p ? p : "");
}

/* The default shown by --help: the text of the table, or with OPT_DEST the
 * value in the destination.  NULL: none to show. */
static const char *default_text(const opt_spec *o, char *buf, size_t len)
{
    if (o->deflt != OPT_DEST)
        return o->deflt;
    switch (o->kind) {
    case OPT_INT: snprintf(buf, len, "%d", *(const int *)o->dest); break;
    case OPT_LONG: snprintf(buf, len, "%ld", *(const long *)o->dest); break;
    case OPT_DOUBLE: {
        snprintf(buf, len, "%g", *(const double *)o->dest);
        char *e = strchr(buf, 'e'); /* 1e-06 as written in a table: 1e-6 */
        if (e && (e[1] == '-' || e[1] == '+') && e[2] == '0' && e[3])
            memmove(e + 2, e + 3, strlen(e + 3) + 1);
        break;
    }
    case OPT_CHOICE: choice_name(o->choices, *(const int *)o->dest, buf, len); break;
    case OPT_STRING:
        if (!*(const char *const *)o->dest)
            return NULL;
        snprintf(buf, len, "%s", *(const char *const *)o->dest);
        break;
    case OPT_FLAG:
    case OPT_STATS: return NULL;
    }
    return buf;
}

static int choice_index(const char *choices, const char *v)
{
    size_t n = strlen(v);
    int idx = 0;
    const char *p = choices;
    while (*p) {
        const char *e = strchr(p, '|');
        size_t len = e ? (size_t)(e - p) : strlen(p);
        if (len == n && strncmp(p, v, n) == 0)
            return idx;
        idx++;
        if (!e)
            break;
        p = e + 1;
    }
    return -1;
}

/* Store v into o's destination; 0, or -1 with the message in err. */
static int set_value(const opt_spec *o, const char *v, int from_default, char *err,
                     size_t errlen)
{
    const char *what = from_default ? "default of" : "value for";
    switch (o->kind) {
    case OPT_FLAG:
    case OPT_STATS:
        *(int *)o->dest = 1;
        break;
    case OPT_INT:
    case OPT_LONG: {
        long long x = 0;
        /* the number rule of the streams (dem_parse_int, docs/FORMAT.md) */
        int why = dem_parse_int(v, DEM_NUL, &x);
        if (why == DEM_NUM_SYNTAX) {
            snprintf(err, errlen, "bad %s --%s: '%.40s%s' is not an integer", what, o->name, v,
                     strlen(v) > 40 ? "..." : "");
            return -1;
        }
        if (why == DEM_NUM_RANGE) /* beyond int64: outside any range below */
            x = v[0] == '-' ? LLONG_MIN : LLONG_MAX;
        if (o->min <= o->max && (x < o->min || x > o->max)) {
            snprintf(err, errlen, "bad %s --%s: %.40s%s is outside [%g, %g]", what, o->name, v,
                     strlen(v) > 40 ? "..." : "", o->min, o->max);
            return -1;
        }
        if (o->kind == OPT_LONG) {
            if (x < LONG_MIN || x > LONG_MAX) {
                snprintf(err, errlen, "bad %s --%s: %.40s%s is outside [%ld, %ld]", what,
                         o->name, v, strlen(v) > 40 ? "..." : "", LONG_MIN, LONG_MAX);
                return -1;
            }
            *(long *)o->dest = (long)x;
            break;
        }
        /* the destination is an int: never truncate silently (nor wrap: a
         * value beyond int64 is out of range too) */
        if (x < INT_MIN || x > INT_MAX) {
            snprintf(err, errlen, "bad %s --%s: %.40s%s is outside [%d, %d]", what, o->name, v,
                     strlen(v) > 40 ? "..." : "", INT_MIN, INT_MAX);
            return -1;
        }
        *(int *)o->dest = (int)x;
        break;
    }
    case OPT_DOUBLE: {
        double x;
        int why = dem_parse_double(v, DEM_NUL, &x);
        if (why) {
            snprintf(err, errlen, "bad %s --%s: '%.40s%s' is not a finite number (%s)", what,
                     o->name, v, strlen(v) > 40 ? "..." : "", dem_number_why(why));
            return -1;
        }
        /* the value as parsed, with %g: never a 300-digit echo */
        if (o->min <= o->max && (x < o->min || x > o->max)) {
            snprintf(err, errlen, "bad %s --%s: %g is outside [%g, %g]", what, o->name, x,
                     o->min, o->max);
            return -1;
        }
        *(double *)o->dest = x;
        break;
    }
    case OPT_STRING:
        *(const char **)o->dest = v;
        break;
    case OPT_CHOICE: {
        int i = choice_index(o->choices, v);
        if (i < 0) {
            snprintf(err, errlen, "bad %s --%s: '%s' is not one of %s", what, o->name, v,
                     o->choices);
            return -1;
        }
        *(int *)o->dest = i;
        break;
    }
    }
    return 0;
}

void opt_help(const opt_table *t, FILE *f)
{
    fprintf(f, "usage: %s %s\n\n%s\n\noptions:\n", t->tool, t->synopsis, t->purpose);
    for (const opt_spec *o = t->opts; o->name; o++) {
        char lhs[96];
        const char *arg = o->kind == OPT_FLAG     ? ""
                          : o->kind == OPT_STATS  ? "[=FILE]"
                          : o->kind == OPT_INT    ? " N"
                          : o->kind == OPT_LONG   ? " N"
                          : o->kind == OPT_DOUBLE ? " X"
                          : o->kind == OPT_CHOICE ? " WHICH"
                                                  : " S";
        snprintf(lhs, sizeof lhs, "--%s%s", o->name, arg);
        fprintf(f, "  %-26s %s", lhs, o->help);
        if (o->kind == OPT_CHOICE)
            fprintf(f, " (%s)", o->choices);
        if (o->kind == OPT_STATS)
            fprintf(f, " (=FILE: to FILE instead)");
        char dbuf[64];
        const char *d = default_text(o, dbuf, sizeof dbuf);
        if (d && o->kind != OPT_FLAG)
            fprintf(f, " [default %s]", d);
        if ((o->kind == OPT_INT || o->kind == OPT_LONG || o->kind == OPT_DOUBLE) &&
            o->min <= o->max)
            fprintf(f, " {%g..%g}", o->min, o->max);
        fputc('\n', f);
    }
    fprintf(f, "  %-26s %s\n  %-26s %s\n", "--help", "print this help and exit", "--version",
            "print the version and exit");
}

/* The parser itself never exits or prints, so the fuzzer (tests/fuzz_opt.c)
 * and tests can call it on any argv; opt_parse below is the tools' wrapper. */
int opt_parse_r(const opt_table *t, int argc, char **argv, char **pos, char *err,
                size_t errlen)
{
    int npos = 0, only_pos = 0;
    const char *prev_stats = NULL; /* "--stats FILE" gets a hint */
    opt_stats_file = NULL;
    for (const opt_spec *o = t->opts; o->name; o++) {
        if (o->kind == OPT_FLAG || o->kind == OPT_STATS)
            *(int *)o->dest = 0;
        else if (o->deflt == OPT_DEST)
            continue; /* the library's default, already there */
        else if (o->deflt) {
            if (set_value(o, o->deflt, 1, err, errlen) != 0)
                return OPT_ERROR;
        } else if (o->kind == OPT_STRING)
            *(const char **)o->dest = NULL;
    }
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (only_pos || a[0] != '-' || a[1] == '\0') {
            if (npos >= t->max_positional) {
                if (prev_stats && i > 1 && argv[i - 1] == prev_stats)
                    snprintf(err, errlen,
                             "unexpected argument '%s' (to write the stats to a file: %s=%s)", a,
                             prev_stats, a);
                else
                    snprintf(err, errlen, "unexpected argument '%s' (try --help)", a);
                return OPT_ERROR;
            }
            pos[npos++] = argv[i];
            continue;
        }
        if (strcmp(a, "--") == 0) {
            only_pos = 1;
            continue;
        }
        if (strncmp(a, "--", 2) != 0) {
            snprintf(err, errlen, "unknown option '%s' (options are long: try --help)", a);
            return OPT_ERROR;
        }
        const char *name = a + 2;
        const char *eq = strchr(name, '=');
        size_t nlen = eq ? (size_t)(eq - name) : strlen(name);
        if (nlen == 4 && strncmp(name, "help", 4) == 0)
            return OPT_HELP;
        if (nlen == 7 && strncmp(name, "version", 7) == 0)
            return OPT_VERSION;
        const opt_spec *o = t->opts;
        for (; o->name; o++)
            if (strlen(o->name) == nlen && strncmp(o->name, name, nlen) == 0)
                break;
        if (!o->name) {
            snprintf(err, errlen, "unknown option '--%.*s' (try --help)", (int)nlen, name);
            return OPT_ERROR;
        }
        if (o->kind == OPT_FLAG) {
            if (eq) {
                snprintf(err, errlen, "option --%s takes no value", o->name);
                return OPT_ERROR;
            }
            set_value(o, NULL, 0, err, errlen);
            continue;
        }
        if (o->kind == OPT_STATS) {
            set_value(o, NULL, 0, err, errlen);
            if (!eq) {
                prev_stats = a;
                continue;
            }
            if (!eq[1]) {
                snprintf(err, errlen, "option --%s=FILE needs a file name after '='", o->name);
                return OPT_ERROR;
            }
            opt_stats_file = eq + 1;
            continue;
        }
        const char *v;
        if (eq)
            v = eq + 1;
        else if (i + 1 < argc)
            v = argv[++i];
        else {
            snprintf(err, errlen, "option --%s needs a value", o->name);
            return OPT_ERROR;
        }
        if (set_value(o, v, 0, err, errlen) != 0)
            return OPT_ERROR;
    }
    return npos;
}

int opt_parse(const opt_table *t, int argc, char **argv, char **pos)
{
    char err[1024];
    dem_set_progname(t->tool);
    int n = opt_parse_r(t, argc, argv, pos, err, sizeof err);
    if (n == OPT_HELP) {
        opt_help(t, stdout);
        close_stdout_or_die();
        exit(0);
    }
    if (n == OPT_VERSION) {
        printf("%s %s\n", t->tool, DEM_VERSION);
        close_stdout_or_die();
        exit(0);
    }
    if (n == OPT_ERROR)
        die(EXIT_USAGE, "%s", err);
    if (opt_stats_file)
        dem_stats_to_file(opt_stats_file);
    return n;
}

int opt_given(int argc, char **argv, const char *name)
{
    size_t n = strlen(name);
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--") == 0)
            break;
        if (strncmp(argv[i], "--", 2) == 0 && strncmp(argv[i] + 2, name, n) == 0 &&
            (argv[i][2 + n] == 0 || argv[i][2 + n] == '='))
            return 1;
    }
    return 0;
}
