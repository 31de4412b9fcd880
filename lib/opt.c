/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Option parsing and --help generation from a tool's option table. */
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "opt.h"
#include "util.h"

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
    case OPT_FLAG: return NULL;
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
    char *end;
    switch (o->kind) {
    case OPT_FLAG:
        *(int *)o->dest = 1;
        break;
    case OPT_INT: {
        errno = 0;
        long long x = strtoll(v, &end, 10);
        if (errno || end == v || *end) {
            snprintf(err, errlen, "bad %s --%s: '%s' is not an integer", what, o->name, v);
            return -1;
        }
        if (o->min <= o->max && (x < o->min || x > o->max)) {
            snprintf(err, errlen, "bad %s --%s: %s is outside [%g, %g]", what, o->name, v,
                     o->min, o->max);
            return -1;
        }
        /* the destination is an int: never truncate silently */
        if (x < INT_MIN || x > INT_MAX) {
            snprintf(err, errlen, "bad %s --%s: %s is outside [%d, %d]", what, o->name, v,
                     INT_MIN, INT_MAX);
            return -1;
        }
        *(int *)o->dest = (int)x;
        break;
    }
    case OPT_DOUBLE: {
        errno = 0;
        double x = strtod(v, &end);
        if (errno || end == v || *end || !isfinite(x)) {
            snprintf(err, errlen, "bad %s --%s: '%s' is not a finite number", what, o->name, v);
            return -1;
        }
        if (o->min <= o->max && (x < o->min || x > o->max)) {
            snprintf(err, errlen, "bad %s --%s: %s is outside [%g, %g]", what, o->name, v,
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
                          : o->kind == OPT_INT    ? " N"
                          : o->kind == OPT_DOUBLE ? " X"
                          : o->kind == OPT_CHOICE ? " WHICH"
                                                  : " S";
        snprintf(lhs, sizeof lhs, "--%s%s", o->name, arg);
        fprintf(f, "  %-26s %s", lhs, o->help);
        if (o->kind == OPT_CHOICE)
            fprintf(f, " (%s)", o->choices);
        char dbuf[64];
        const char *d = default_text(o, dbuf, sizeof dbuf);
        if (d && o->kind != OPT_FLAG)
            fprintf(f, " [default %s]", d);
        if ((o->kind == OPT_INT || o->kind == OPT_DOUBLE) && o->min <= o->max)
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
    for (const opt_spec *o = t->opts; o->name; o++) {
        if (o->kind == OPT_FLAG)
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
    return n;
}
