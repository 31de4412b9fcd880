/* SPDX-License-Identifier: GPL-2.0-or-later */
/* One option table per tool: each option is declared once with its type,
 * default, range and one-line help, and --help is generated from it.
 * Unknown options and bad values are usage errors (exit 2). */
#ifndef DEM_OPT_H
#define DEM_OPT_H

#include <stddef.h>
#include <stdio.h>

/* OPT_STATS: a flag (int*) that may also be given as --NAME=FILE; the FILE
 * is left in opt_stats_file (tool.h's TOOL_OPT_STATS, and opt_parse sends
 * the stats there). */
/* OPT_LONG: an integer into a long (the library's counts: events, grains),
 * so no tool keeps an int copy of a long field. */
typedef enum { OPT_FLAG, OPT_INT, OPT_DOUBLE, OPT_STRING, OPT_CHOICE, OPT_STATS, OPT_LONG } opt_kind;

typedef struct {
    const char *name;    /* long name without the leading "--" */
    opt_kind kind;
    void *dest;          /* int* (FLAG, INT, CHOICE index), long* (LONG), double*,
                          * const char** */
    const char *deflt;   /* default as text (NULL: none / flag off; OPT_DEST: the value
                          * already in dest, set by the library's *_defaults) */
    const char *help;    /* one line */
    double min, max;     /* inclusive range for INT, LONG and DOUBLE (min > max: no check) */
    const char *choices; /* CHOICE: "a|b|c"; dest receives the index */
} opt_spec;

/* deflt of an option whose default is the value its destination holds
 * before opt_parse (a library's *_defaults function): stated once, there,
 * and shown by --help from the destination. */
extern const char opt_dest_default[];
#define OPT_DEST opt_dest_default

typedef struct {
    const char *tool;
    const char *synopsis; /* e.g. "[options] [FILE]" */
    const char *purpose;  /* one paragraph printed by --help */
    const opt_spec *opts; /* terminated by an entry with name == NULL */
    int max_positional;   /* how many non-option arguments are allowed */
} opt_table;

/* The FILE of an OPT_STATS option given as --stats=FILE in the last parse
 * (NULL: none, the stats go to stderr). */
extern const char *opt_stats_file;

/* Set defaults, parse argv, handle --help, --help=man and --version (exit 0).  Returns
 * the number of positional arguments, stored in pos[] (at most
 * max_positional).  Dies with status 2 on any usage error.  With
 * --stats=FILE, FILE is opened for the stats (exit 1 if it cannot be). */
int opt_parse(const opt_table *t, int argc, char **argv, char **pos);

/* The same parser without side effects beyond the destinations: never
 * exits, prints or sets the program name.  Returns the number of
 * positional arguments (>= 0), OPT_HELP or OPT_VERSION when --help or
 * --version was given (nothing printed), or OPT_ERROR with the usage
 * message in err.  opt_parse is this plus the printing and exiting. */
enum { OPT_ERROR = -1, OPT_HELP = -2, OPT_VERSION = -3 };
int opt_parse_r(const opt_table *t, int argc, char **argv, char **pos, char *err,
                size_t errlen);

/* Print the generated help text. */
void opt_help(const opt_table *t, FILE *f);
/* Print the manual page (roff, man(7)) generated from the same table: NAME,
 * SYNOPSIS, DESCRIPTION (the purpose), OPTIONS (each option's line of
 * --help), EXIT STATUS, SEE ALSO.  A tool prints it for --help=man. */
void opt_man(const opt_table *t, FILE *f);
/* Was option --name given on the command line (as --name V or --name=V,
 * before a "--")?  For defaults that depend on another option (a model's
 * own default of a shared option). */
int opt_given(int argc, char **argv, const char *name);

#endif
