/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Messages, checked allocation and stdout closing shared by all tools. */
#include "util.h"

#include <errno.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

const char *dem_progname = "dem";

volatile sig_atomic_t dem_interrupted;

static volatile time_t interrupted_at;

/* The first SIGINT or SIGTERM asks the run to stop at its next step; one
 * that comes a second or more later (a user's second Ctrl-C) stops it now.
 * One within the second is the same request delivered twice (timeout(1)
 * signals both the command and its process group). */
static void on_interrupt(int sig)
{
    time_t now = time(NULL); /* async-signal-safe */
    if (dem_interrupted && now - interrupted_at >= 1) {
        signal(sig, SIG_DFL);
        raise(sig);
        return;
    }
    if (!dem_interrupted)
        interrupted_at = now;
    dem_interrupted = sig;
}

void dem_catch_interrupts(void)
{
    static const int sigs[] = {SIGINT, SIGTERM};
    for (size_t k = 0; k < sizeof sigs / sizeof *sigs; k++) {
        struct sigaction now, sa;
        /* a signal the caller ignores (nohup, a background job) stays ignored */
        if (sigaction(sigs[k], NULL, &now) == 0 && now.sa_handler == SIG_IGN)
            continue;
        memset(&sa, 0, sizeof sa);
        sa.sa_handler = on_interrupt;
        sigemptyset(&sa.sa_mask);
        sigaction(sigs[k], &sa, NULL);
    }
}

void dem_set_progname(const char *argv0)
{
    const char *slash = strrchr(argv0, '/');
    dem_progname = slash ? slash + 1 : argv0;
}

void die(int status, const char *fmt, ...)
{
    va_list ap;
    fflush(stdout);
    fprintf(stderr, "%s: ", dem_progname);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
    exit(status);
}

void warn(const char *fmt, ...)
{
    va_list ap;
    fprintf(stderr, "%s: warning: ", dem_progname);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
}

dem_status dem_fail(char *err, size_t errlen, dem_status status, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    if (err && errlen)
        vsnprintf(err, errlen, fmt, ap);
    va_end(ap);
    return status;
}

void *xmalloc(size_t n)
{
    void *p = malloc(n ? n : 1);
    if (!p)
        die(EXIT_DATA, "out of memory allocating %zu bytes", n);
    return p;
}

void *xcalloc(size_t n, size_t size)
{
    void *p = calloc(n ? n : 1, size ? size : 1);
    if (!p)
        die(EXIT_DATA, "out of memory allocating %zu x %zu bytes", n, size);
    return p;
}

void *xrealloc(void *p, size_t n)
{
    void *q = realloc(p, n ? n : 1);
    if (!q)
        die(EXIT_DATA, "out of memory allocating %zu bytes", n);
    return q;
}

void *xmalloc_array(size_t n, size_t size)
{
    if (n == 0)
        n = 1;
    if (size && n > SIZE_MAX / size)
        die(EXIT_DATA, "out of memory: %zu x %zu bytes overflows", n, size);
    return xmalloc(n * size);
}

int64_t uf_find(int64_t *parent, int64_t x)
{
    while (parent[x] != x) {
        parent[x] = parent[parent[x]];
        x = parent[x];
    }
    return x;
}

void uf_union(int64_t *parent, int64_t a, int64_t b)
{
    a = uf_find(parent, a);
    b = uf_find(parent, b);
    if (a == b)
        return;
    if (a < b)
        parent[b] = a;
    else
        parent[a] = b;
}

char *xstrdup(const char *s)
{
    size_t n = strlen(s) + 1;
    char *p = xmalloc(n);
    memcpy(p, s, n);
    return p;
}

void close_stdout_or_die(void)
{
    int bad = 0;
    if (fflush(stdout) != 0 || ferror(stdout))
        bad = errno ? errno : EIO;
    if (fclose(stdout) != 0 && !bad)
        bad = errno ? errno : EIO;
    /* EPIPE: the reader closed early (`| head`), not an error (tool.h) */
    if (bad && bad != EPIPE)
        die(EXIT_DATA, "error writing standard output: %s", strerror(bad));
}

double dem_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

double dem_physical_memory(void)
{
    long pages = sysconf(_SC_PHYS_PAGES), size = sysconf(_SC_PAGESIZE);
    return pages > 0 && size > 0 ? (double)pages * (double)size : 0;
}

int dem_stderr_is_tty(void) { return isatty(2); }

/* --stats=FILE: the file and its name (NULL: stderr). */
static FILE *stats_file;
static const char *stats_path;

void dem_stats_to_file(const char *path)
{
    FILE *f = fopen(path, "w");
    if (!f)
        die(EXIT_DATA, "cannot write the stats file %s: %s", path, strerror(errno));
    stats_file = f;
    stats_path = path;
}

FILE *dem_stats_stream(void) { return stats_file ? stats_file : stderr; }

void dem_stats_flush(void)
{
    if (!stats_file)
        return;
    if (fflush(stats_file) != 0 || ferror(stats_file)) {
        int e = errno ? errno : EIO;
        stats_file = NULL; /* the message goes to stderr */
        die(EXIT_DATA, "error writing the stats file %s: %s", stats_path, strerror(e));
    }
}

/* A line to f; to the --stats=FILE file, checked at once. */
void stat_fint(FILE *f, const char *key, long long v)
{
    fprintf(f, "%s\t%lld\n", key, v);
    if (f == stats_file)
        dem_stats_flush();
}

void stat_fdouble(FILE *f, const char *key, double v)
{
    char b[32];
    dem_fmt_double(b, v);
    fprintf(f, "%s\t%s\n", key, b);
    if (f == stats_file)
        dem_stats_flush();
}

void stat_fstr(FILE *f, const char *key, const char *v)
{
    fprintf(f, "%s\t%s\n", key, v);
    if (f == stats_file)
        dem_stats_flush();
}

void stat_int(const char *key, long long v) { stat_fint(dem_stats_stream(), key, v); }
void stat_double(const char *key, double v) { stat_fdouble(dem_stats_stream(), key, v); }
void stat_str(const char *key, const char *v) { stat_fstr(dem_stats_stream(), key, v); }

void dem_fmt_double(char *buf, double v)
{
    /* The nearest 16-digit decimal is at least as close to v as the nearest
     * 15-digit one, so this gives the same string as trying 15, 16, 17 in
     * turn, with at most two conversions each way. */
    char b15[32];
    snprintf(buf, 32, "%.16g", v);
    if (strtod(buf, NULL) != v) {
        snprintf(buf, 32, "%.17g", v);
        return;
    }
    snprintf(b15, sizeof b15, "%.15g", v);
    if (strtod(b15, NULL) == v)
        memcpy(buf, b15, strlen(b15) + 1);
}
