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
/* The value of the --help that ended the last parse ("man" for --help=man;
 * NULL for a plain --help): opt_parse prints the manual page for "man". */
static const char *help_value;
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

/* The left column of an option's --help line: --name and its argument. */
static void option_lhs(const opt_spec *o, char *buf, size_t len)
{
    const char *arg = o->kind == OPT_FLAG     ? ""
                      : o->kind == OPT_STATS  ? "[=FILE]"
                      : o->kind == OPT_INT    ? " N"
                      : o->kind == OPT_LONG   ? " N"
                      : o->kind == OPT_DOUBLE ? " X"
                      : o->kind == OPT_CHOICE ? " WHICH"
                                              : " S";
    snprintf(buf, len, "--%s%s", o->name, arg);
}

/* The right column of an option's --help line: its help, choices, default
 * and range.  --help and the manual page (opt_man) both print this, so the
 * page says exactly what --help says. */
static void option_desc(const opt_spec *o, FILE *f)
{
    fprintf(f, "%s", o->help);
    if (o->kind == OPT_CHOICE)
        fprintf(f, " (%s)", o->choices);
    if (o->kind == OPT_STATS)
        fprintf(f, " (=FILE: to FILE instead)");
    char dbuf[64];
    const char *d = default_text(o, dbuf, sizeof dbuf);
    if (d && o->kind != OPT_FLAG)
        fprintf(f, " [default %s]", d);
    if ((o->kind == OPT_INT || o->kind == OPT_LONG || o->kind == OPT_DOUBLE) && o->min <= o->max)
        fprintf(f, " {%g..%g}", o->min, o->max);
}

static const char help_help[] = "print this help and exit";
static const char version_help[] = "print the version and exit";

void opt_help(const opt_table *t, FILE *f)
{
    fprintf(f, "usage: %s %s\n\n%s\n\noptions:\n", t->tool, t->synopsis, t->purpose);
    for (const opt_spec *o = t->opts; o->name; o++) {
        char lhs[96];
        option_lhs(o, lhs, sizeof lhs);
        fprintf(f, "  %-26s ", lhs);
        option_desc(o, f);
        fputc('\n', f);
    }
    fprintf(f, "  %-26s %s\n  %-26s %s\n", "--help", help_help, "--version", version_help);
}

/* ---- the manual page: the same table as roff (man(7) macros) ---- */

/* s as roff text: backslashes as \e, every '-' as \- (options and ranges
 * copy as typed), and a line that would start with '.' or '\'' (a request)
 * behind \&; after a '|' (the choices a|b|c) a break point \: so a narrow
 * terminal can break a long list of choices. */
static void man_text(FILE *f, const char *s)
{
    int line_start = 1;
    for (; *s; s++) {
        if (line_start && (*s == '.' || *s == '\''))
            fputs("\\&", f);
        line_start = 0;
        if (*s == '\\')
            fputs("\\e", f);
        else if (*s == '-')
            fputs("\\-", f);
        else if (*s == '|')
            fputs("|\\:", f);
        else {
            fputc(*s, f);
            line_start = *s == '\n';
        }
    }
}

/* The tag line of an option: \fB--name\fR and its argument in italics. */
static void man_option_tag(FILE *f, const opt_spec *o)
{
    char lhs[96];
    option_lhs(o, lhs, sizeof lhs);
    size_t n = 2 + strlen(o->name);
    fputs("\\fB", f);
    char name[96];
    snprintf(name, sizeof name, "%.*s", (int)n, lhs);
    man_text(f, name);
    fputs("\\fR", f);
    const char *arg = lhs + n;
    if (*arg == ' ') {
        fputs(" \\fI", f);
        man_text(f, arg + 1);
        fputs("\\fR", f);
    } else if (*arg) { /* [=FILE] */
        fputs("[=\\fI", f);
        man_text(f, arg + 2);
        fputs("\\fR", f);
    }
    fputc('\n', f);
}

/* The NAME line: the purpose's first clause (up to the first ':' or '.'
 * followed by a blank, outside parentheses) without its parenthesized
 * asides, first letter in lower case: a whatis line, not the paragraph. */
static void man_name_line(FILE *f, const opt_table *t)
{
    const char *p = t->purpose;
    char *first = xmalloc(strlen(p) + 1);
    size_t k = 0;
    int depth = 0;
    for (size_t n = 0; p[n]; n++) {
        if (depth == 0 && (p[n] == ':' || p[n] == '.') && (p[n + 1] == ' ' || !p[n + 1]))
            break;
        if (p[n] == '(') {
            depth++;
            while (k > 0 && first[k - 1] == ' ') /* the blank before the aside */
                k--;
        } else if (p[n] == ')' && depth > 0)
            depth--;
        else if (depth == 0)
            first[k++] = p[n];
    }
    first[k] = '\0';
    if (first[0] >= 'A' && first[0] <= 'Z' && first[1] >= 'a' && first[1] <= 'z')
        first[0] = (char)(first[0] - 'A' + 'a');
    man_text(f, t->tool);
    fputs(" \\- ", f);
    man_text(f, first);
    fputc('\n', f);
    free(first);
}

/* The tools of the suite, for SEE ALSO (tests/t_man.sh checks that every
 * tools/NAME.c is here). */
static const char *const suite_tools[] = {"pack", "cement", "assemble", "load-step", "flow",
                                          "crack-stats", "dem-cat", "calibrate"};

/* The exit codes of every tool (util.h's enum, README.md). */
static const struct {
    int code;
    const char *meaning;
} exit_codes[] = {
    {EXIT_OK, "success"},
    {EXIT_DATA, "bad data or a runtime failure"},
    {EXIT_USAGE, "bad usage (an unknown option, a bad value)"},
    {EXIT_COLLAPSE, "the specimen can no longer carry load"},
    {EXIT_SINGULAR, "a system is numerically singular"},
    {EXIT_UNRESTORED, "the solver did not restore equilibrium: the run stopped short (what was computed is written)"},
};

void opt_man(const opt_table *t, FILE *f)
{
    fputs(".\\\" Generated from the tool's option table by '", f);
    man_text(f, t->tool);
    fputs(" \\-\\-help=man' (lib/opt.c); do not edit.\n", f);
    char title[64];
    snprintf(title, sizeof title, "%s", t->tool);
    for (char *c = title; *c; c++)
        if (*c >= 'a' && *c <= 'z')
            *c = (char)(*c - 'a' + 'A');
    fputs(".TH ", f);
    man_text(f, title);
    fputs(" 1 \"\" \"demrock " DEM_VERSION "\" \"demrock manual\"\n.nh\n.ad l\n", f);
    fputs(".SH NAME\n", f);
    man_name_line(f, t);
    fputs(".SH SYNOPSIS\n.B ", f);
    man_text(f, t->tool);
    fputc('\n', f);
    man_text(f, t->synopsis);
    fputs("\n.SH DESCRIPTION\n", f);
    man_text(f, t->purpose);
    fputs("\n.SH OPTIONS\n", f);
    for (const opt_spec *o = t->opts; o->name; o++) {
        fputs(".TP\n", f);
        man_option_tag(f, o);
        char *desc = NULL;
        size_t len = 0;
        FILE *m = open_memstream(&desc, &len);
        if (!m)
            die(EXIT_DATA, "out of memory");
        option_desc(o, m);
        if (fclose(m) != 0)
            die(EXIT_DATA, "out of memory");
        man_text(f, desc);
        fputc('\n', f);
        free(desc);
    }
    fputs(".TP\n\\fB\\-\\-help\\fR\n", f);
    man_text(f, help_help);
    fputs("\n.TP\n\\fB\\-\\-version\\fR\n", f);
    man_text(f, version_help);
    fputs("\n.SH EXIT STATUS\nEvery tool of the suite exits with:\n", f);
    for (size_t i = 0; i < sizeof exit_codes / sizeof exit_codes[0]; i++)
        fprintf(f, ".TP\n.B %d\n%s\n", exit_codes[i].code, exit_codes[i].meaning);
    fputs(".TP\n.B 128+N\ninterrupted by signal N (SIGINT, SIGTERM): load\\-step writes the "
          "events and frames computed so far\n", f);
    fputs(".SH SEE ALSO\n", f);
    size_t nt = sizeof suite_tools / sizeof suite_tools[0], shown = 0;
    for (size_t i = 0; i < nt; i++) {
        if (strcmp(suite_tools[i], t->tool) == 0)
            continue;
        fputs(".BR ", f);
        man_text(f, suite_tools[i]);
        fputs(shown + 2 < nt ? " (1),\n" : " (1)\n", f);
        shown++;
    }
    fputs(".PP\n"
          "The stream the tools exchange: docs/FORMAT.md; the model and its options:\n"
          "docs/MODEL.md; both in the source tree.\n",
          f);
}

/* The parser itself never exits or prints, so the fuzzer (tests/fuzz_opt.c)
 * and tests can call it on any argv; opt_parse below is the tools' wrapper. */
int opt_parse_r(const opt_table *t, int argc, char **argv, char **pos, char *err,
                size_t errlen)
{
    int npos = 0, only_pos = 0;
    const char *prev_stats = NULL; /* "--stats FILE" gets a hint */
    opt_stats_file = NULL;
    help_value = NULL;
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
        if (nlen == 4 && strncmp(name, "help", 4) == 0) {
            help_value = eq ? eq + 1 : NULL;
            return OPT_HELP;
        }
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
        /* --help=man: the manual page (make man); any other value, as
         * before, the help */
        if (help_value && strcmp(help_value, "man") == 0)
            opt_man(t, stdout);
        else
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
