/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Option parsing and --help generation from a tool's option table. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "opt.h"
#include "util.h"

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

static void set_value(const opt_spec *o, const char *v, int from_default)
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
        if (errno || end == v || *end)
            die(EXIT_USAGE, "bad %s --%s: '%s' is not an integer", what, o->name, v);
        if (o->min <= o->max && (x < o->min || x > o->max))
            die(EXIT_USAGE, "bad %s --%s: %s is outside [%g, %g]", what, o->name, v, o->min,
                o->max);
        *(int *)o->dest = (int)x;
        break;
    }
    case OPT_DOUBLE: {
        errno = 0;
        double x = strtod(v, &end);
        if (errno || end == v || *end || !isfinite(x))
            die(EXIT_USAGE, "bad %s --%s: '%s' is not a finite number", what, o->name, v);
        if (o->min <= o->max && (x < o->min || x > o->max))
            die(EXIT_USAGE, "bad %s --%s: %s is outside [%g, %g]", what, o->name, v, o->min,
                o->max);
        *(double *)o->dest = x;
        break;
    }
    case OPT_STRING:
        *(const char **)o->dest = v;
        break;
    case OPT_CHOICE: {
        int i = choice_index(o->choices, v);
        if (i < 0)
            die(EXIT_USAGE, "bad %s --%s: '%s' is not one of %s", what, o->name, v, o->choices);
        *(int *)o->dest = i;
        break;
    }
    }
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
        if (o->deflt && o->kind != OPT_FLAG)
            fprintf(f, " [default %s]", o->deflt);
        if ((o->kind == OPT_INT || o->kind == OPT_DOUBLE) && o->min <= o->max)
            fprintf(f, " {%g..%g}", o->min, o->max);
        fputc('\n', f);
    }
    fprintf(f, "  %-26s %s\n  %-26s %s\n", "--help", "print this help and exit", "--version",
            "print the version and exit");
}

int opt_parse(const opt_table *t, int argc, char **argv, char **pos)
{
    int npos = 0, only_pos = 0;
    dem_set_progname(t->tool);
    for (const opt_spec *o = t->opts; o->name; o++) {
        if (o->kind == OPT_FLAG)
            *(int *)o->dest = 0;
        else if (o->deflt)
            set_value(o, o->deflt, 1);
        else if (o->kind == OPT_STRING)
            *(const char **)o->dest = NULL;
    }
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (only_pos || a[0] != '-' || a[1] == '\0') {
            if (npos >= t->max_positional)
                die(EXIT_USAGE, "unexpected argument '%s' (try --help)", a);
            pos[npos++] = argv[i];
            continue;
        }
        if (strcmp(a, "--") == 0) {
            only_pos = 1;
            continue;
        }
        if (strncmp(a, "--", 2) != 0)
            die(EXIT_USAGE, "unknown option '%s' (options are long: try --help)", a);
        const char *name = a + 2;
        const char *eq = strchr(name, '=');
        size_t nlen = eq ? (size_t)(eq - name) : strlen(name);
        if (nlen == 4 && strncmp(name, "help", 4) == 0) {
            opt_help(t, stdout);
            close_stdout_or_die();
            exit(0);
        }
        if (nlen == 7 && strncmp(name, "version", 7) == 0) {
            printf("%s %s\n", t->tool, DEM_VERSION);
            close_stdout_or_die();
            exit(0);
        }
        const opt_spec *o = t->opts;
        for (; o->name; o++)
            if (strlen(o->name) == nlen && strncmp(o->name, name, nlen) == 0)
                break;
        if (!o->name)
            die(EXIT_USAGE, "unknown option '--%.*s' (try --help)", (int)nlen, name);
        if (o->kind == OPT_FLAG) {
            if (eq)
                die(EXIT_USAGE, "option --%s takes no value", o->name);
            set_value(o, NULL, 0);
            continue;
        }
        const char *v;
        if (eq)
            v = eq + 1;
        else if (i + 1 < argc)
            v = argv[++i];
        else
            die(EXIT_USAGE, "option --%s needs a value", o->name);
        set_value(o, v, 0);
    }
    return npos;
}
