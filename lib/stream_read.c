/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The stream reader (stream.h, docs/FORMAT.md), both encodings: the magic
 * line, the header, each section's line, column names and types, then its
 * rows as text or as little-endian binary, up to end_stream.  It never
 * trusts a count for allocation beyond what it has read, checks every
 * field, and reports the exact line or byte offset.  Part of the stream
 * module (stream_internal.h). */
#include "stream.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "stream_internal.h"
#include "util.h"

/* ---- reading ---------------------------------------------------------- */

typedef struct {
    FILE *f;
    const char *source;
    char *line;     /* current line without the newline */
    size_t cap;
    long lineno;    /* line number of the current line (1-based) */
    long long pos;  /* byte offset just after the current line */
    long long line_start; /* byte offset of the current line */
    int bytes_mode; /* after binary data: report byte offsets, not lines */
    int had_newline; /* the current line ended with a newline */
    char *err;
    size_t errlen;
} reader;

static int fail_at(reader *r, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static int fail_at(reader *r, const char *fmt, ...)
{
    va_list ap;
    int n = r->bytes_mode ? snprintf(r->err, r->errlen, "%s: byte %lld: ", r->source, r->line_start)
                          : snprintf(r->err, r->errlen, "%s:%ld: ", r->source, r->lineno);
    if (n < 0 || (size_t)n >= r->errlen)
        return -1;
    va_start(ap, fmt);
    vsnprintf(r->err + n, r->errlen - (size_t)n, fmt, ap);
    va_end(ap);
    return -1;
}

static int fail_byte(reader *r, long long off, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static int fail_byte(reader *r, long long off, const char *fmt, ...)
{
    va_list ap;
    int n = snprintf(r->err, r->errlen, "%s: byte %lld: ", r->source, off);
    if (n < 0 || (size_t)n >= r->errlen)
        return -1;
    va_start(ap, fmt);
    vsnprintf(r->err + n, r->errlen - (size_t)n, fmt, ap);
    va_end(ap);
    return -1;
}

/* Read one line; returns 1 on a line, 0 at EOF, -1 on a read error.  A
 * final line without newline is still a line.  NUL bytes are rejected. */
static int next_line(reader *r)
{
    size_t n = 0;
    int c;
    r->line_start = r->pos;
    while ((c = getc(r->f)) != EOF) {
        r->pos++;
        if (c == '\n')
            break;
        if (c == '\0') {
            r->lineno++;
            return fail_at(r, "NUL byte in a text line (binary data where text was expected?)"),
                   -1;
        }
        if (n + 1 >= r->cap) {
            if (r->cap > (1u << 24)) {
                r->lineno++;
                return fail_at(r, "line longer than 16 MiB"), -1;
            }
            r->cap = r->cap ? 2 * r->cap : 256;
            r->line = xrealloc(r->line, r->cap);
        }
        r->line[n++] = (char)c;
    }
    if (ferror(r->f)) {
        r->lineno++;
        return fail_at(r, "read error: %s", strerror(errno)), -1;
    }
    if (c == EOF && n == 0)
        return 0;
    r->had_newline = c == '\n';
    if (!r->line) {
        r->cap = 256;
        r->line = xmalloc(r->cap);
    }
    if (n > 0 && r->line[n - 1] == '\r')
        n--;
    r->line[n] = '\0';
    r->lineno++;
    return 1;
}

/* Show at most 40 characters of bad text in messages. */
static const char *shown(const char *s, char *buf, size_t len)
{
    size_t n = strlen(s);
    if (n + 1 <= len && n <= 40) {
        memcpy(buf, s, n + 1);
    } else {
        snprintf(buf, len, "%.40s...", s);
    }
    for (char *p = buf; *p; p++)
        if (!isprint((unsigned char)*p))
            *p = '?';
    return buf;
}

static int parse_count(const char *s, long long *v)
{
    char *end;
    if (!*s || !isdigit((unsigned char)*s))
        return -1;
    errno = 0;
    long long x = strtoll(s, &end, 10);
    if (errno || *end)
        return -1;
    *v = x;
    return 0;
}

static int read_columns(reader *r, dem_section *sec)
{
    char *f[DEM_MAX_COLS + 1];
    char buf[64];
    int rc = next_line(r);
    if (rc <= 0)
        return rc < 0 ? -1
                      : fail_at(r, "truncated: section '%s' ends before its column names",
                                sec->name);
    int n = dem_split_tabs(r->line, f, DEM_MAX_COLS + 1);
    if (n > DEM_MAX_COLS)
        return fail_at(r, "section '%s' has %d columns (limit %d)", sec->name, n, DEM_MAX_COLS);
    sec->ncol = n;
    sec->col = xcalloc((size_t)n, sizeof *sec->col);
    for (int c = 0; c < n; c++) {
        if (!stream_valid_name(f[c], 1))
            return fail_at(r, "section '%s': bad column name '%s'", sec->name,
                           shown(f[c], buf, sizeof buf));
        for (int d = 0; d < c; d++)
            if (strcmp(sec->col[d], f[c]) == 0)
                return fail_at(r, "section '%s': duplicate column '%s'", sec->name, f[c]);
        sec->col[c] = xstrdup(f[c]);
    }
    rc = next_line(r);
    if (rc <= 0)
        return rc < 0 ? -1
                      : fail_at(r, "truncated: section '%s' ends before its column types",
                                sec->name);
    int m = dem_split_tabs(r->line, f, DEM_MAX_COLS + 1);
    if (m != n)
        return fail_at(r, "section '%s': %d column types for %d columns", sec->name, m, n);
    sec->type = xcalloc((size_t)n + 1, 1);
    for (int c = 0; c < n; c++) {
        if (strcmp(f[c], "i") != 0 && strcmp(f[c], "f") != 0)
            return fail_at(r, "section '%s': column '%s' has type '%s' (expected i or f)",
                           sec->name, sec->col[c], shown(f[c], buf, sizeof buf));
        sec->type[c] = f[c][0];
    }
    return 0;
}

static int parse_cell(reader *r, dem_section *sec, int c, const char *s, dem_cell *out)
{
    char buf[64];
    if (!*s)
        return fail_at(r, "section '%s', column '%s': empty field", sec->name, sec->col[c]);
    if (sec->type[c] == 'i') {
        long long x;
        int why = dem_parse_int(s, DEM_NUL, &x);
        if (why == DEM_NUM_RANGE)
            return fail_at(r, "section '%s', column '%s': '%s' is not an integer (out of the "
                           "range of int64)", sec->name, sec->col[c], shown(s, buf, sizeof buf));
        if (why)
            return fail_at(r, "section '%s', column '%s': '%s' is not an integer", sec->name,
                           sec->col[c], shown(s, buf, sizeof buf));
        out->i = x;
    } else {
        double x;
        int why = dem_parse_double(s, DEM_NUL, &x);
        if (why == DEM_NUM_NONFINITE)
            return fail_at(r, "section '%s', column '%s': non-finite value '%s'", sec->name,
                           sec->col[c], shown(s, buf, sizeof buf));
        if (why)
            return fail_at(r, "section '%s', column '%s': '%s' is not a number (%s)", sec->name,
                           sec->col[c], shown(s, buf, sizeof buf), dem_number_why(why));
        out->f = x;
    }
    return 0;
}

static int read_text_rows(reader *r, dem_section *sec, long long rows)
{
    char *f[DEM_MAX_COLS + 1];
    size_t first_cap = rows < 65536 ? (size_t)rows : 65536;
    stream_reserve_rows(sec, first_cap ? first_cap : 1);
    for (long long k = 0; k < rows; k++) {
        int rc = next_line(r);
        if (rc < 0)
            return -1;
        if (rc == 0)
            return fail_at(r, "truncated: section '%s' declares %lld rows, got %lld", sec->name,
                           rows, k);
        if (k == 0)
            sec->first_line = r->lineno;
        if (strncmp(r->line, "section ", 8) == 0 || strcmp(r->line, "end_stream") == 0)
            return fail_at(r, "section '%s' declares %lld rows, got %lld", sec->name, rows, k);
        int n = dem_split_tabs(r->line, f, DEM_MAX_COLS + 1);
        if (n != sec->ncol)
            return fail_at(r, "section '%s': %d fields where %d columns are declared", sec->name,
                           n, sec->ncol);
        stream_reserve_rows(sec, (size_t)k + 1);
        dem_cell *row = sec->cell + (size_t)k * (size_t)sec->ncol;
        for (int c = 0; c < n; c++)
            if (parse_cell(r, sec, c, f[c], &row[c]) != 0)
                return -1;
        sec->nrow = (size_t)k + 1;
    }
    return 0;
}

static int read_binary_rows(reader *r, dem_section *sec, long long rows, long long bytes)
{
    long long want = rows * (long long)sec->ncol * 8;
    if (bytes != want)
        return fail_at(r, "section '%s': byte count %lld does not match %lld rows x %d columns x 8",
                       sec->name, bytes, rows, sec->ncol);
    sec->data_offset = r->pos;
    size_t rowbytes = (size_t)sec->ncol * 8;
    long long got = 0;
    int swap = !stream_little_endian();
    /* Read in chunks so a lying count on a short file allocates no more
     * than what is actually there. */
    size_t chunk_rows = rowbytes ? (1u << 20) / rowbytes + 1 : 1;
    long long k = 0;
    while (k < rows) {
        size_t take = (size_t)(rows - k) < chunk_rows ? (size_t)(rows - k) : chunk_rows;
        stream_reserve_rows(sec, (size_t)k + take);
        unsigned char *dst = (unsigned char *)(sec->cell + (size_t)k * (size_t)sec->ncol);
        size_t n = fread(dst, 1, take * rowbytes, r->f);
        got += (long long)n;
        r->pos += (long long)n;
        if (n != take * rowbytes) {
            if (ferror(r->f))
                return fail_byte(r, r->pos, "read error: %s", strerror(errno));
            return fail_byte(r, sec->data_offset,
                             "truncated: section '%s' got %lld of %lld bytes", sec->name, got,
                             bytes);
        }
        for (size_t j = 0; j < take; j++) {
            dem_cell *row = sec->cell + ((size_t)k + j) * (size_t)sec->ncol;
            for (int c = 0; c < sec->ncol; c++) {
                if (swap) {
                    uint64_t u;
                    memcpy(&u, &row[c], 8);
                    u = stream_swap64(u);
                    memcpy(&row[c], &u, 8);
                }
                if (sec->type[c] == 'f' && !isfinite(row[c].f))
                    return fail_byte(r,
                                     sec->data_offset + ((k + (long long)j) * (long long)sec->ncol + c) * 8,
                                     "section '%s', row %lld, column '%s': non-finite value",
                                     sec->name, k + (long long)j, sec->col[c]);
            }
        }
        k += (long long)take;
        sec->nrow = (size_t)k;
    }
    /* the newline after the data block */
    int c = getc(r->f);
    if (c != '\n') {
        if (c == EOF)
            return fail_byte(r, r->pos, "truncated: section '%s' data not followed by a newline",
                             sec->name);
        return fail_byte(r, r->pos, "section '%s': data block longer than its %lld bytes",
                         sec->name, bytes);
    }
    r->pos++;
    r->bytes_mode = 1; /* line numbers are meaningless after binary data */
    return 0;
}

/* The names seen so far (sections, header keys), for the duplicate checks
 * of the reader: open addressing on an FNV-1a hash, so reading n sections
 * is O(n), where a scan of the list per section was O(n^2) (100 000 empty
 * sections: 51 s before, docs/PERFORMANCE.md).  Keys point into the stream. */
typedef struct {
    const char **slot;
    size_t cap, n; /* cap a power of two, n < cap / 2 */
} name_set;

static size_t name_hash(const char *k)
{
    uint64_t h = 1469598103934665603ull;
    for (; *k; k++)
        h = (h ^ (unsigned char)*k) * 1099511628211ull;
    return (size_t)h;
}

/* Add k; returns 1 if it was there already. */
static int name_set_add(name_set *t, const char *k)
{
    if (2 * (t->n + 1) > t->cap) {
        size_t cap = t->cap ? 2 * t->cap : 64;
        name_set u = {xcalloc(cap, sizeof *u.slot), cap, 0};
        for (size_t i = 0; i < t->cap; i++)
            if (t->slot[i])
                name_set_add(&u, t->slot[i]);
        free(t->slot);
        *t = u;
    }
    size_t i = name_hash(k) & (t->cap - 1);
    for (; t->slot[i]; i = (i + 1) & (t->cap - 1))
        if (strcmp(t->slot[i], k) == 0)
            return 1;
    t->slot[i] = k;
    t->n++;
    return 0;
}

/* Messages after binary data cannot name a line; use the byte offset. */
static int fail_here(reader *r, const char *msg) { return fail_at(r, "%s", msg); }

/* dem_read_file's steps, in order; each returns 0, or -1 with the message
 * in r->err. */

/* The magic line: "DEM VERSION text|binary". */
static int read_magic(reader *r, dem_stream *s)
{
    char buf[64];
    int rc = next_line(r);
    if (rc < 0)
        return -1;
    if (rc == 0)
        return fail_at(r, "empty input (expected a stream starting with '%s %d text|binary')",
                       DEM_MAGIC, DEM_FORMAT_VERSION);
    char magic[16] = "", enc[16] = "";
    int ver = 0, used = 0;
    if (sscanf(r->line, "%15s %d %15s%n", magic, &ver, enc, &used) != 3 ||
        strcmp(magic, DEM_MAGIC) != 0 || r->line[used] != '\0')
        return fail_at(r, "not a DEM stream: expected '%s %d text|binary', got '%s'", DEM_MAGIC,
                       DEM_FORMAT_VERSION, shown(r->line, buf, sizeof buf));
    if (ver != DEM_FORMAT_VERSION)
        return fail_at(r, "unsupported format version %d (this reader knows version %d)", ver,
                       DEM_FORMAT_VERSION);
    if (strcmp(enc, "text") == 0)
        s->encoding = DEM_TEXT;
    else if (strcmp(enc, "binary") == 0)
        s->encoding = DEM_BINARY;
    else
        return fail_at(r, "unknown encoding '%s' (expected text or binary)",
                       shown(enc, buf, sizeof buf));
    return 0;
}

/* The header's "key value" lines up to end_header; keys other than
 * history at most once. */
static int read_header(reader *r, dem_stream *s, name_set *keys)
{
    char buf[64];
    for (;;) {
        int rc = next_line(r);
        if (rc < 0)
            return -1;
        if (rc == 0)
            return fail_at(r, "truncated: header has no end_header line");
        if (strcmp(r->line, "end_header") == 0)
            return 0;
        char *sp = strchr(r->line, ' ');
        if (!sp || sp == r->line)
            return fail_at(r, "header line is not 'key value': '%s'",
                           shown(r->line, buf, sizeof buf));
        *sp = '\0';
        if (!stream_valid_name(r->line, 0))
            return fail_at(r, "bad header key '%s' (letters a-z, digits, _)",
                           shown(r->line, buf, sizeof buf));
        if (strchr(sp + 1, '\t'))
            return fail_at(r, "header value of '%s' contains a tab", r->line);
        stream_add_kv(s, r->line, sp + 1);
        if (strcmp(r->line, "history") != 0 && name_set_add(keys, s->kv[s->nkv - 1].key))
            return fail_at(r, "duplicate header key '%s'", r->line);
    }
}

/* A section line (the current line): "section NAME ROWS" in text, "section
 * NAME ROWS COLS BYTES" in binary, fields separated by single spaces; the
 * counts within the limits and consistent.  cols and bytes are -1 in text. */
static int parse_section_line(reader *r, const dem_stream *s, char *name, size_t namelen,
                              long long *rows, long long *cols, long long *bytes)
{
    char buf[64], msg[256];
    *rows = *cols = *bytes = -1;
    char *f[8];
    int n = dem_split_tabs(r->line, f, 8);
    if (n == 1) {
        /* fields are space separated on the section line */
        char *p = r->line, *save;
        n = 0;
        for (char *t = strtok_r(p, " ", &save); t && n < 8; t = strtok_r(NULL, " ", &save))
            f[n++] = t;
        if (strtok_r(NULL, " ", &save))
            n = 99;
    } else {
        n = 99;
    }
    int want = s->encoding == DEM_TEXT ? 3 : 5;
    if (n < 1 || strcmp(f[0], "section") != 0) {
        snprintf(msg, sizeof msg, "expected 'section NAME ROWS%s' or end_stream, got '%s'",
                 s->encoding == DEM_TEXT ? "" : " COLS BYTES", shown(r->line, buf, sizeof buf));
        return fail_here(r, msg);
    }
    if (n != want || parse_count(f[2], rows) != 0 ||
        (want == 5 && (parse_count(f[3], cols) != 0 || parse_count(f[4], bytes) != 0))) {
        snprintf(msg, sizeof msg, "malformed section line (expected 'section NAME ROWS%s')",
                 s->encoding == DEM_TEXT ? "" : " COLS BYTES");
        return fail_here(r, msg);
    }
    if (!stream_valid_name(f[1], 0) || strlen(f[1]) >= namelen) {
        snprintf(msg, sizeof msg, "bad section name '%s'", shown(f[1], buf, sizeof buf));
        return fail_here(r, msg);
    }
    strcpy(name, f[1]);
    if (*rows > DEM_MAX_ROWS) {
        snprintf(msg, sizeof msg, "section '%s' declares %lld rows, over the limit of %lld", name,
                 *rows, DEM_MAX_ROWS);
        return fail_here(r, msg);
    }
    if (want == 5 && *cols > DEM_MAX_COLS) {
        snprintf(msg, sizeof msg, "section '%s' declares %lld columns, over the limit of %d",
                 name, *cols, DEM_MAX_COLS);
        return fail_here(r, msg);
    }
    if (want == 5 && *bytes != *rows * *cols * 8) {
        snprintf(msg, sizeof msg,
                 "section '%s': byte count %lld does not match %lld rows x %lld columns x 8", name,
                 *bytes, *rows, *cols);
        return fail_here(r, msg);
    }
    return 0;
}

/* One section after its section line: a new name, its columns line, its
 * rows (text or binary). */
static int read_section(reader *r, dem_stream *s, name_set *names)
{
    char name[128], msg[256];
    long long rows, cols, bytes;
    if (parse_section_line(r, s, name, sizeof name, &rows, &cols, &bytes) != 0)
        return -1;
    long long section_off = r->line_start;
    dem_section *sec = stream_section_alloc(name);
    sec->source = s->source;
    stream_add_section(s, sec);
    if (name_set_add(names, sec->name)) {
        snprintf(msg, sizeof msg, "duplicate section '%s'", name);
        return fail_here(r, msg);
    }
    if (read_columns(r, sec) != 0)
        return -1;
    if (s->encoding == DEM_BINARY && cols != sec->ncol) {
        r->line_start = section_off;
        return fail_at(r, "section '%s' declares %lld columns but names %d", name, cols,
                       sec->ncol);
    }
    if (s->encoding == DEM_TEXT)
        return read_text_rows(r, sec, rows);
    return read_binary_rows(r, sec, rows, bytes);
}

/* The sections up to end_stream (with its newline in binary). */
static int read_sections(reader *r, dem_stream *s, name_set *names)
{
    for (;;) {
        int rc = next_line(r);
        if (rc < 0)
            return -1;
        if (rc == 0) {
            r->line_start = r->pos;
            return fail_at(r, "truncated: stream has no end_stream line");
        }
        if (strcmp(r->line, "end_stream") == 0) {
            if (s->encoding == DEM_BINARY && !r->had_newline)
                return fail_at(r, "truncated: end_stream line has no newline");
            return 0;
        }
        if (read_section(r, s, names) != 0)
            return -1;
    }
}

/* Nothing after end_stream. */
static int read_end(reader *r)
{
    if (getc(r->f) != EOF) {
        r->lineno++;
        r->line_start = r->pos;
        return fail_at(r, "data after end_stream");
    }
    return 0;
}

dem_status dem_read_file(dem_stream *s, FILE *f, const char *source, char *err,
                         size_t errlen)
{
    reader r = {.f = f, .source = source, .err = err, .errlen = errlen};
    name_set keys = {0}, names = {0};
    dem_stream_init(s);
    s->source = xstrdup(source);
    err[0] = '\0';
    int rc = read_magic(&r, s) != 0 || read_header(&r, s, &keys) != 0 ||
                     read_sections(&r, s, &names) != 0 || read_end(&r) != 0
                 ? -1
                 : 0;
    free(r.line);
    free(keys.slot);
    free(names.slot);
    if (rc == 0)
        return DEM_OK;
    if (!err[0])
        snprintf(err, errlen, "%s: unreadable stream", source);
    dem_stream_free(s); /* a rejected stream holds nothing (freeing it again is harmless) */
    return DEM_EDATA;
}

dem_status dem_read_path(dem_stream *s, const char *path, char *err, size_t errlen)
{
    if (!path || strcmp(path, "-") == 0)
        return dem_read_file(s, stdin, "stdin", err, errlen);
    FILE *f = fopen(path, "rb");
    if (!f) {
        dem_stream_init(s);
        snprintf(err, errlen, "%s: cannot open: %s", path, strerror(errno));
        return DEM_EDATA;
    }
    dem_status rc = dem_read_file(s, f, path, err, errlen);
    fclose(f);
    return rc;
}

