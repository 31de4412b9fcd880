/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Shared plumbing for every tool: the one die()/warn() pair, checked
 * allocation, exit codes, and closing stdout with an error check. */
#ifndef DEM_UTIL_H
#define DEM_UTIL_H

#include <signal.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#define DEM_VERSION "0.1.0"

/* Exit statuses shared by every tool (docs/FORMAT.md, README). */
enum {
    EXIT_OK = 0,
    EXIT_DATA = 1,     /* bad input data or a runtime failure */
    EXIT_USAGE = 2,    /* bad command line */
    EXIT_COLLAPSE = 3, /* the specimen can no longer carry load */
    EXIT_SINGULAR = 4, /* a system is numerically singular */
    EXIT_UNRESTORED = 5 /* the solver did not restore equilibrium: the run stopped short */
};
/* A run interrupted by signal N exits 128 + N (dem_interrupted). */

/* The status library functions return, the message in the caller's
 * buffer: its values are the exit statuses above, so that a tool maps a
 * status to its exit code once (tool_exit_on in tool.h). */
typedef enum {
    DEM_OK = EXIT_OK,
    DEM_EDATA = EXIT_DATA,         /* bad input data or a runtime failure */
    DEM_EUSAGE = EXIT_USAGE,       /* a parameter that does not fit (an option of the tool) */
    DEM_ECOLLAPSE = EXIT_COLLAPSE, /* the specimen can no longer carry load */
    DEM_ESINGULAR = EXIT_SINGULAR, /* a system is numerically singular */
    DEM_EUNRESTORED = EXIT_UNRESTORED, /* equilibrium not restored: the run stopped short */
    DEM_EINTERRUPTED = 128         /* SIGINT or SIGTERM arrived (dem_catch_interrupts) */
} dem_status;

/* SIGINT and SIGTERM set dem_interrupted to the signal's number instead of
 * ending the process, so that a long run can stop at its next step, write
 * what it has computed and exit 128 + the signal (tool_exit_on). */
extern volatile sig_atomic_t dem_interrupted;
void dem_catch_interrupts(void);

/* A library function's failure: the message formatted into err (errlen
 * bytes, truncated if longer) and the status returned, so a caller writes
 * `return dem_fail(err, errlen, DEM_EDATA, "%s:%ld: ...", path, line);`. */
dem_status dem_fail(char *err, size_t errlen, dem_status status, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));

/* Name used as the prefix of every message ("tool: ..."). */
extern const char *dem_progname;

void dem_set_progname(const char *argv0);
void die(int status, const char *fmt, ...)
    __attribute__((format(printf, 2, 3), noreturn));
void warn(const char *fmt, ...) __attribute__((format(printf, 1, 2)));

void *xmalloc(size_t n);
void *xcalloc(size_t n, size_t size);
void *xrealloc(void *p, size_t n);
/* n elements of size bytes (at least one, so a zero count is a valid
 * pointer); dies when n * size overflows, as xmalloc does out of memory. */
void *xmalloc_array(size_t n, size_t size);

/* Union-find over parent[] (parent[x] == x for a root): the root of x, with
 * path halving; the union of the sets of a and b, the smaller root kept. */
int64_t uf_find(int64_t *parent, int64_t x);
void uf_union(int64_t *parent, int64_t a, int64_t b);
char *xstrdup(const char *s);

/* Flush and close stdout; die with status 1 if anything failed, so a full
 * disk or a closed pipe fails the tool instead of leaving a truncated file. */
void close_stdout_or_die(void);

/* Wall-clock seconds from a monotonic clock, for --stats timings. */
double dem_seconds(void);

/* Physical memory of the machine, bytes (sysconf; 0 if unknown). */
double dem_physical_memory(void);

/* True when stderr is a terminal (progress lines are shown only then). */
int dem_stderr_is_tty(void);

/* Write a "key<TAB>value" statistics line to the stats stream: stderr, or
 * the file of --stats=FILE.  A write error on the file is fatal (exit 1). */
void stat_int(const char *key, long long v);
void stat_double(const char *key, double v);
void stat_str(const char *key, const char *v);
/* Send the stats to path instead of stderr (truncated; opt_parse calls it
 * for --stats=FILE).  Dies with status 1 when the file cannot be opened. */
void dem_stats_to_file(const char *path);
/* The stats stream, for lines written directly; call dem_stats_flush()
 * after them (flushes a file and dies with status 1 on a write error). */
FILE *dem_stats_stream(void);
void dem_stats_flush(void);
/* The same to f (the modules' *_print_stats functions take the stream). */
void stat_fint(FILE *f, const char *key, long long v);
void stat_fdouble(FILE *f, const char *key, double v);
void stat_fstr(FILE *f, const char *key, const char *v);

/* Format a double with the fewest significant digits (15..17) that parse
 * back to the same bits; buf must hold at least 32 bytes. */
void dem_fmt_double(char *buf, double v);

#endif
