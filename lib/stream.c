/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Reader and writer of the stream format (docs/FORMAT.md), both encodings.
 * The reader never trusts a count for allocation beyond what it has read,
 * checks every field, and reports the exact line or byte offset. */
#include "stream.h"

#include <ctype.h>
#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "util.h"

/* ---- numbers ---------------------------------------------------------- */

/* Length of the decimal-number syntax at s (0: none); *integer set when
 * it has neither a point nor an exponent. */
static size_t decimal_syntax(const char *s, size_t len, int *integer)
{
    size_t i = 0, digits = 0;
    *integer = 1;
    if (i < len && (s[i] == '+' || s[i] == '-'))
        i++;
    while (i < len && isdigit((unsigned char)s[i]))
        i++, digits++;
    if (i < len && s[i] == '.') {
        *integer = 0;
        i++;
        while (i < len && isdigit((unsigned char)s[i]))
            i++, digits++;
    }
    if (!digits)
        return 0;
    if (i < len && (s[i] == 'e' || s[i] == 'E')) {
        size_t j = i + 1, ed = 0;
        if (j < len && (s[j] == '+' || s[j] == '-'))
            j++;
        while (j < len && isdigit((unsigned char)s[j]))
            j++, ed++;
        if (!ed)
            return 0;
        *integer = 0;
        i = j;
    }
    return i;
}

/* Copy s[0..len) NUL-terminated into buf (or a heap copy when long). */
static char *terminated(const char *s, size_t len, char *buf, size_t cap)
{
    char *t = len < cap ? buf : xmalloc(len + 1);
    memcpy(t, s, len);
    t[len] = '\0';
    return t;
}

/* inf, infinity, nan, nan(...) in any case: named in messages as such */
static int nonfinite_word(const char *s, size_t len)
{
    if (len && (*s == '+' || *s == '-'))
        s++, len--;
    char w[4] = "";
    for (size_t k = 0; k < 3 && k < len; k++)
        w[k] = (char)tolower((unsigned char)s[k]);
    return len >= 3 && (strcmp(w, "inf") == 0 || strcmp(w, "nan") == 0);
}

int dem_parse_double(const char *s, size_t len, double *v)
{
    int integer;
    if (len == DEM_NUL)
        len = strlen(s);
    if (decimal_syntax(s, len, &integer) != len || len == 0)
        return nonfinite_word(s, len) ? DEM_NUM_NONFINITE : DEM_NUM_SYNTAX;
    char buf[128];
    char *t = terminated(s, len, buf, sizeof buf);
    errno = 0;
    double x = strtod(t, NULL);
    int range = errno == ERANGE;
    int zero_digits = 1; /* all digits of the significand zero */
    for (const char *p = t; *p && *p != 'e' && *p != 'E'; p++)
        if (*p >= '1' && *p <= '9')
            zero_digits = 0;
    if (t != buf)
        free(t);
    if (!isfinite(x))
        return DEM_NUM_RANGE;
    if (range && x == 0 && !zero_digits)
        return DEM_NUM_TINY;
    *v = x;
    return DEM_NUM_OK;
}

int dem_parse_int(const char *s, size_t len, long long *v)
{
    int integer;
    if (len == DEM_NUL)
        len = strlen(s);
    if (len == 0 || decimal_syntax(s, len, &integer) != len || !integer)
        return DEM_NUM_SYNTAX;
    char buf[128];
    char *t = terminated(s, len, buf, sizeof buf);
    errno = 0;
    long long x = strtoll(t, NULL, 10);
    int range = errno == ERANGE;
    if (t != buf)
        free(t);
    if (range)
        return DEM_NUM_RANGE;
    *v = x;
    return DEM_NUM_OK;
}

const char *dem_number_why(int code)
{
    switch (code) {
    case DEM_NUM_SYNTAX:
        return "not a decimal number";
    case DEM_NUM_NONFINITE:
        return "not finite";
    case DEM_NUM_RANGE:
        return "beyond the largest double, 1.8e308";
    case DEM_NUM_TINY:
        return "nonzero but below the smallest double, 4.9e-324";
    }
    return "a number";
}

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

static int valid_name(const char *s, int allow_upper)
{
    if (!*s)
        return 0;
    for (; *s; s++) {
        unsigned char c = (unsigned char)*s;
        if (!(islower(c) || isdigit(c) || c == '_' || (allow_upper && isupper(c))))
            return 0;
    }
    return 1;
}

int dem_split_tabs(char *line, char **field, int max)
{
    int n = 0;
    char *p = line;
    for (;;) {
        if (n < max)
            field[n] = p;
        n++;
        char *t = strchr(p, '\t');
        if (!t)
            break;
        *t = '\0';
        p = t + 1;
    }
    return n;
}

static dem_section *section_alloc(const char *name)
{
    dem_section *sec = xcalloc(1, sizeof *sec);
    sec->name = xstrdup(name);
    sec->first_line = 0;
    sec->data_offset = -1;
    return sec;
}

static void section_free(dem_section *sec)
{
    if (!sec)
        return;
    for (int c = 0; c < sec->ncol; c++)
        free(sec->col[c]);
    free(sec->col);
    free(sec->type);
    free(sec->cell);
    free(sec->name);
    free(sec);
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
        if (!valid_name(f[c], 1))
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

static void reserve_rows(dem_section *sec, size_t rows)
{
    if (rows <= sec->cap)
        return;
    size_t cap = sec->cap ? sec->cap : 16;
    while (cap < rows)
        cap *= 2;
    sec->cell = xrealloc(sec->cell, cap * (size_t)(sec->ncol ? sec->ncol : 1) * sizeof(dem_cell));
    sec->cap = cap;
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
    reserve_rows(sec, first_cap ? first_cap : 1);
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
        reserve_rows(sec, (size_t)k + 1);
        dem_cell *row = sec->cell + (size_t)k * (size_t)sec->ncol;
        for (int c = 0; c < n; c++)
            if (parse_cell(r, sec, c, f[c], &row[c]) != 0)
                return -1;
        sec->nrow = (size_t)k + 1;
    }
    return 0;
}

static int little_endian(void)
{
    uint16_t one = 1;
    unsigned char b;
    memcpy(&b, &one, 1);
    return b == 1;
}

static uint64_t swap64(uint64_t v)
{
    return ((v & 0xffull) << 56) | ((v & 0xff00ull) << 40) | ((v & 0xff0000ull) << 24) |
           ((v & 0xff000000ull) << 8) | ((v >> 8) & 0xff000000ull) | ((v >> 24) & 0xff0000ull) |
           ((v >> 40) & 0xff00ull) | (v >> 56);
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
    int swap = !little_endian();
    /* Read in chunks so a lying count on a short file allocates no more
     * than what is actually there. */
    size_t chunk_rows = rowbytes ? (1u << 20) / rowbytes + 1 : 1;
    long long k = 0;
    while (k < rows) {
        size_t take = (size_t)(rows - k) < chunk_rows ? (size_t)(rows - k) : chunk_rows;
        reserve_rows(sec, (size_t)k + take);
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
                    u = swap64(u);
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

/* Room for element n of an array of n: capacity doubles at each power of
 * two, so n appends cost O(n) copies, not O(n^2) (issue 18, item 3). */
static void *grow_for(void *p, size_t n, size_t elt)
{
    if (n == 0)
        return xrealloc(p, 4 * elt);
    if (n >= 4 && (n & (n - 1)) == 0)
        return xrealloc(p, 2 * n * elt);
    return p;
}

static int add_kv(dem_stream *s, const char *key, const char *value)
{
    s->kv = grow_for(s->kv, s->nkv, sizeof *s->kv);
    s->kv[s->nkv].key = xstrdup(key);
    s->kv[s->nkv].value = xstrdup(value);
    s->nkv++;
    return 0;
}

static void add_section(dem_stream *s, dem_section *sec)
{
    s->sec = grow_for(s->sec, s->nsec, sizeof *s->sec);
    s->sec[s->nsec++] = sec;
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
        if (!valid_name(r->line, 0))
            return fail_at(r, "bad header key '%s' (letters a-z, digits, _)",
                           shown(r->line, buf, sizeof buf));
        if (strchr(sp + 1, '\t'))
            return fail_at(r, "header value of '%s' contains a tab", r->line);
        add_kv(s, r->line, sp + 1);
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
    if (!valid_name(f[1], 0) || strlen(f[1]) >= namelen) {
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
    dem_section *sec = section_alloc(name);
    sec->source = s->source;
    add_section(s, sec);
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

/* ---- writing ---------------------------------------------------------- */

static int write_text_section(const dem_section *sec, FILE *f)
{
    char b[40];
    fprintf(f, "section %s %zu\n", sec->name, sec->nrow);
    for (int c = 0; c < sec->ncol; c++)
        fprintf(f, "%s%s", c ? "\t" : "", sec->col[c]);
    fputc('\n', f);
    for (int c = 0; c < sec->ncol; c++)
        fprintf(f, "%s%c", c ? "\t" : "", sec->type[c]);
    fputc('\n', f);
    for (size_t k = 0; k < sec->nrow; k++) {
        const dem_cell *row = sec->cell + k * (size_t)sec->ncol;
        for (int c = 0; c < sec->ncol; c++) {
            if (c)
                fputc('\t', f);
            if (sec->type[c] == 'i') {
                fprintf(f, "%" PRId64, row[c].i);
            } else {
                if (!isfinite(row[c].f)) {
                    errno = EDOM;
                    return -1;
                }
                dem_fmt_double(b, row[c].f);
                fputs(b, f);
            }
        }
        if (fputc('\n', f) == EOF)
            return -1;
    }
    return ferror(f) ? -1 : 0;
}

static int write_binary_section(const dem_section *sec, FILE *f)
{
    size_t rowbytes = (size_t)sec->ncol * 8;
    fprintf(f, "section %s %zu %d %zu\n", sec->name, sec->nrow, sec->ncol, sec->nrow * rowbytes);
    for (int c = 0; c < sec->ncol; c++)
        fprintf(f, "%s%s", c ? "\t" : "", sec->col[c]);
    fputc('\n', f);
    for (int c = 0; c < sec->ncol; c++)
        fprintf(f, "%s%c", c ? "\t" : "", sec->type[c]);
    fputc('\n', f);
    int swap = !little_endian();
    for (size_t k = 0; k < sec->nrow; k++) {
        const dem_cell *row = sec->cell + k * (size_t)sec->ncol;
        for (int c = 0; c < sec->ncol; c++)
            if (sec->type[c] == 'f' && !isfinite(row[c].f)) {
                errno = EDOM;
                return -1;
            }
        if (!swap) {
            if (fwrite(row, 1, rowbytes, f) != rowbytes)
                return -1;
        } else {
            for (int c = 0; c < sec->ncol; c++) {
                uint64_t u;
                memcpy(&u, &row[c], 8);
                u = swap64(u);
                if (fwrite(&u, 1, 8, f) != 8)
                    return -1;
            }
        }
    }
    fputc('\n', f);
    return ferror(f) ? -1 : 0;
}

int dem_write(const dem_stream *s, FILE *f, dem_encoding enc)
{
    fprintf(f, "%s %d %s\n", DEM_MAGIC, DEM_FORMAT_VERSION, enc == DEM_TEXT ? "text" : "binary");
    for (size_t i = 0; i < s->nkv; i++)
        fprintf(f, "%s %s\n", s->kv[i].key, s->kv[i].value);
    fputs("end_header\n", f);
    for (size_t i = 0; i < s->nsec; i++) {
        int rc = enc == DEM_TEXT ? write_text_section(s->sec[i], f)
                                 : write_binary_section(s->sec[i], f);
        if (rc != 0)
            return -1;
    }
    fputs("end_stream\n", f);
    return ferror(f) ? -1 : 0;
}

/* ---- header and sections ---------------------------------------------- */

void dem_stream_init(dem_stream *s) { memset(s, 0, sizeof *s); }

void dem_stream_free(dem_stream *s)
{
    for (size_t i = 0; i < s->nkv; i++) {
        free(s->kv[i].key);
        free(s->kv[i].value);
    }
    free(s->kv);
    for (size_t i = 0; i < s->nsec; i++)
        section_free(s->sec[i]);
    free(s->sec);
    free(s->source);
    memset(s, 0, sizeof *s);
}

const char *dem_get(const dem_stream *s, const char *key)
{
    for (size_t i = 0; i < s->nkv; i++)
        if (strcmp(s->kv[i].key, key) == 0)
            return s->kv[i].value;
    return NULL;
}

void dem_set(dem_stream *s, const char *key, const char *value)
{
    /* the writer refuses what the reader would reject */
    if (!valid_name(key, 0) || strchr(value, '\t') || strchr(value, '\n'))
        die(EXIT_DATA, "internal error: bad header line '%s %s'", key, value);
    for (size_t i = 0; i < s->nkv; i++)
        if (strcmp(s->kv[i].key, key) == 0) {
            free(s->kv[i].value);
            s->kv[i].value = xstrdup(value);
            return;
        }
    add_kv(s, key, value);
}

void dem_unset(dem_stream *s, const char *key)
{
    size_t o = 0;
    for (size_t i = 0; i < s->nkv; i++) {
        if (strcmp(s->kv[i].key, key) == 0) {
            free(s->kv[i].key);
            free(s->kv[i].value);
        } else {
            s->kv[o++] = s->kv[i];
        }
    }
    s->nkv = o;
}

void dem_set_double(dem_stream *s, const char *key, double v)
{
    char b[40];
    dem_fmt_double(b, v);
    dem_set(s, key, b);
}

void dem_set_int(dem_stream *s, const char *key, long long v)
{
    char b[32];
    snprintf(b, sizeof b, "%lld", v);
    dem_set(s, key, b);
}

static const char *src(const dem_stream *s) { return s->source ? s->source : "stream"; }

dem_status dem_get_double(const dem_stream *s, const char *key, double *v, char *err,
                          size_t errlen)
{
    const char *t = dem_get(s, key);
    if (!t) {
        snprintf(err, errlen, "%s: missing header key '%s'", src(s), key);
        return DEM_EDATA;
    }
    double x;
    int why = dem_parse_double(t, DEM_NUL, &x);
    if (why) {
        snprintf(err, errlen, "%s: header key '%s': '%.40s' is not a finite number (%s)", src(s),
                 key, t, dem_number_why(why));
        return DEM_EDATA;
    }
    *v = x;
    return DEM_OK;
}

dem_status dem_get_int(const dem_stream *s, const char *key, long long *v, char *err,
                       size_t errlen)
{
    const char *t = dem_get(s, key);
    if (!t) {
        snprintf(err, errlen, "%s: missing header key '%s'", src(s), key);
        return DEM_EDATA;
    }
    long long x;
    if (dem_parse_int(t, DEM_NUL, &x)) {
        snprintf(err, errlen, "%s: header key '%s': '%.40s' is not an integer", src(s), key, t);
        return DEM_EDATA;
    }
    *v = x;
    return DEM_OK;
}

void dem_add_history(dem_stream *s, const char *tool, int argc, char **argv)
{
    size_t cap = 256, n = 0;
    char *b = xmalloc(cap);
    n = (size_t)snprintf(b, cap, "%s %s", tool, DEM_VERSION);
    for (int i = 1; i < argc; i++) {
        size_t len = strlen(argv[i]);
        while (n + len + 4 >= cap) {
            cap *= 2;
            b = xrealloc(b, cap);
        }
        b[n++] = ' ';
        for (size_t j = 0; j < len; j++) {
            char c = argv[i][j];
            b[n++] = (c == '\t' || c == '\n' || c == '\r') ? ' ' : c;
        }
        b[n] = '\0';
    }
    add_kv(s, "history", b);
    free(b);
}

dem_section *dem_find(const dem_stream *s, const char *name)
{
    for (size_t i = 0; i < s->nsec; i++)
        if (strcmp(s->sec[i]->name, name) == 0)
            return s->sec[i];
    return NULL;
}

dem_section *dem_require(const dem_stream *s, const char *name, char *err, size_t errlen)
{
    dem_section *sec = dem_find(s, name);
    if (!sec)
        snprintf(err, errlen, "%s: missing section '%s'", src(s), name);
    return sec;
}

dem_section *dem_new_section(dem_stream *s, const char *name, const char *columns, size_t nrow)
{
    dem_section *sec = section_alloc(name);
    char *spec = xstrdup(columns), *save;
    sec->col = xcalloc(DEM_MAX_COLS, sizeof *sec->col);
    sec->type = xcalloc(DEM_MAX_COLS + 1, 1);
    for (char *t = strtok_r(spec, " ", &save); t; t = strtok_r(NULL, " ", &save)) {
        char *colon = strchr(t, ':');
        if (!colon || (colon[1] != 'i' && colon[1] != 'f') || colon[2] || sec->ncol >= DEM_MAX_COLS)
            die(EXIT_DATA, "internal error: bad column spec '%s' for section '%s'", t, name);
        *colon = '\0';
        sec->col[sec->ncol] = xstrdup(t);
        sec->type[sec->ncol] = colon[1];
        sec->ncol++;
    }
    free(spec);
    sec->source = s->source;
    sec->nrow = nrow;
    sec->cap = nrow;
    sec->cell = xcalloc(nrow ? nrow : 1, (size_t)sec->ncol * sizeof(dem_cell)); /* n x size */
    for (size_t i = 0; i < s->nsec; i++)
        if (strcmp(s->sec[i]->name, name) == 0) {
            section_free(s->sec[i]);
            s->sec[i] = sec;
            return sec;
        }
    add_section(s, sec);
    return sec;
}

void dem_remove_section(dem_stream *s, const char *name)
{
    for (size_t i = 0; i < s->nsec; i++)
        if (strcmp(s->sec[i]->name, name) == 0) {
            section_free(s->sec[i]);
            memmove(&s->sec[i], &s->sec[i + 1], (s->nsec - i - 1) * sizeof *s->sec);
            s->nsec--;
            return;
        }
}

size_t dem_add_row(dem_section *sec)
{
    reserve_rows(sec, sec->nrow + 1);
    memset(sec->cell + sec->nrow * (size_t)sec->ncol, 0, (size_t)sec->ncol * sizeof(dem_cell));
    return sec->nrow++;
}

int dem_col(const dem_section *sec, const char *name)
{
    for (int c = 0; c < sec->ncol; c++)
        if (strcmp(sec->col[c], name) == 0)
            return c;
    return -1;
}

int dem_need_col(const dem_section *sec, const char *name, char type, char *err, size_t errlen)
{
    int c = dem_col(sec, name);
    const char *source = sec->source ? sec->source : "stream";
    if (c < 0) {
        snprintf(err, errlen, "%s: section '%s' has no column '%s'", source, sec->name, name);
        return -1;
    }
    if (sec->type[c] != type) {
        snprintf(err, errlen, "%s: section '%s', column '%s' has type %c (expected %c)", source,
                 sec->name, name, sec->type[c], type);
        return -1;
    }
    return c;
}

void dem_where(const dem_section *sec, size_t row, char *buf, size_t len)
{
    const char *source = sec->source ? sec->source : "stream";
    if (sec->first_line > 0)
        snprintf(buf, len, "%s:%ld", source, sec->first_line + (long)row);
    else if (sec->data_offset >= 0)
        snprintf(buf, len, "%s: byte %lld", source,
                 sec->data_offset + (long long)row * (long long)sec->ncol * 8);
    else
        snprintf(buf, len, "%s: section %s row %zu", source, sec->name, row);
}

dem_status dem_row_error(char *err, size_t errlen, const dem_section *sec, size_t row,
                         const char *fmt, ...)
{
    char where[512];
    dem_where(sec, row, where, sizeof where);
    int k = snprintf(err, errlen, "%s: ", where);
    if (k < 0 || (size_t)k >= errlen)
        return DEM_EDATA;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err + k, errlen - (size_t)k, fmt, ap);
    va_end(ap);
    return DEM_EDATA;
}

/* ---- lineage ---------------------------------------------------------- */

/* Every section a tool writes, with the sections it is computed from
 * (docs/FORMAT.md).  Flow reads events for the grain fractures, frames and
 * displacements for the deformed conduits; bond_states, written with them,
 * goes with them. */
static const struct {
    const char *section, *tool, *from;
} lineage[] = {
    {"grains", "pack", ""},
    {"bonds", "cement", "grains"},
    {"springs", "assemble", "grains bonds"},
    {"skeleton", "assemble", "grains bonds"},
    {"pins", "assemble", "grains bonds"},
    {"events", "load-step", "grains bonds springs skeleton pins"},
    {"frames", "load-step", "grains bonds springs skeleton pins"},
    {"displacements", "load-step", "grains bonds springs skeleton pins"},
    {"bond_states", "load-step", "grains bonds springs skeleton pins"},
    {"stages", "load-step", "grains bonds springs skeleton pins"},
    {"pores", "flow", "grains bonds"},
    {"conduits", "flow", "grains bonds"},
    {"permeability", "flow", "grains bonds events frames displacements bond_states"},
    {"pressures", "flow", "grains bonds events frames displacements bond_states"},
};
#define NLINEAGE (sizeof lineage / sizeof lineage[0])

/* Header keys that describe a section (a key ending in '_' is a prefix):
 * dropped with it.  The material keys are what the springs and therefore
 * the events were computed with. */
static const struct {
    const char *key, *section;
} key_owner[] = {
    {"load_path", "events"},
    {"cement_ratio", "bonds"},       {"l_min", "bonds"},
    {"material_", "springs"},        {"loading", "springs"},
    {"loading_ratio", "springs"},    {"dof_count", "springs"},
    {"mechanism_tol", "springs"},
    {"loading_sides", "springs"},    {"loading_platen_friction", "springs"},
    {"dof_top", "springs"},          {"dof_right", "springs"},
    {"flow_radius_factor", "conduits"}, {"flow_length_factor", "conduits"},
    {"flow_direction", "permeability"}, {"flow_layer_thickness", "permeability"},
    {"flow_units", "permeability"},  {"flow_darcy_section", "permeability"},
};

static int word_in(const char *word, const char *list)
{
    size_t n = strlen(word);
    for (const char *p = list; (p = strstr(p, word)) != NULL; p += n)
        if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0'))
            return 1;
    return 0;
}

static const char *key_section(const char *key)
{
    for (size_t k = 0; k < sizeof key_owner / sizeof key_owner[0]; k++) {
        size_t n = strlen(key_owner[k].key);
        if (key_owner[k].key[n - 1] == '_' ? strncmp(key, key_owner[k].key, n) == 0
                                           : strcmp(key, key_owner[k].key) == 0)
            return key_owner[k].section;
    }
    return NULL;
}

size_t dem_drop_downstream(dem_stream *s, const char *tool, char *names, size_t len)
{
    /* changed: the sections rewritten now, then those dropped in turn */
    char changed[1024] = "";
    int stale[NLINEAGE] = {0};
    size_t dropped = 0;
    for (size_t k = 0; k < NLINEAGE; k++)
        if (strcmp(lineage[k].tool, tool) == 0) {
            strcat(changed, " ");
            strcat(changed, lineage[k].section);
        }
    if (names && len)
        names[0] = '\0';
    for (int again = 1; again;) {
        again = 0;
        for (size_t k = 0; k < NLINEAGE; k++) {
            if (stale[k] || strcmp(lineage[k].tool, tool) == 0 || !dem_find(s, lineage[k].section))
                continue;
            for (const char *p = lineage[k].from; *p;) {
                char w[32];
                size_t n = strcspn(p, " ");
                snprintf(w, sizeof w, "%.*s", (int)n, p);
                if (word_in(w, changed)) {
                    stale[k] = again = 1;
                    strcat(changed, " ");
                    strcat(changed, lineage[k].section);
                    break;
                }
                p += n;
                p += *p == ' ';
            }
        }
    }
    for (size_t k = 0; k < NLINEAGE; k++) {
        if (!stale[k])
            continue;
        dem_remove_section(s, lineage[k].section);
        if (names && len) {
            size_t u = strlen(names);
            snprintf(names + u, len - u, "%s%s", u ? "," : "", lineage[k].section);
        }
        dropped++;
    }
    /* the header keys of what is gone (history lines stay: provenance) */
    size_t o = 0;
    for (size_t i = 0; i < s->nkv; i++) {
        const char *sec = key_section(s->kv[i].key);
        int gone = 0;
        for (size_t k = 0; sec && k < NLINEAGE; k++)
            if (stale[k] && strcmp(lineage[k].section, sec) == 0)
                gone = 1;
        if (gone) {
            free(s->kv[i].key);
            free(s->kv[i].value);
        } else {
            s->kv[o++] = s->kv[i];
        }
    }
    s->nkv = o;
    return dropped;
}

static const char *writer_of(const char *section)
{
    for (size_t k = 0; k < NLINEAGE; k++)
        if (strcmp(lineage[k].section, section) == 0)
            return lineage[k].tool;
    return "its tool";
}

static dem_status lineage_error(const dem_stream *s, const dem_section *sec, size_t want,
                                const char *rel, const char *what, char *err, size_t errlen)
{
    char where[512];
    if (sec->nrow > 0)
        dem_where(sec, 0, where, sizeof where); /* the first row: file:line or byte */
    else
        snprintf(where, sizeof where, "%s", src(s));
    snprintf(err, errlen,
             "%s: section '%s' has %zu rows, %s %zu (%s): it was computed from another "
             "stream (rerun %s on this one)",
             where, sec->name, sec->nrow, rel, want, what, writer_of(sec->name));
    return DEM_EDATA;
}

dem_status dem_check_lineage(const dem_stream *s, char *err, size_t errlen)
{
    const dem_section *grains = dem_find(s, "grains"), *bonds = dem_find(s, "bonds"),
                      *frames = dem_find(s, "frames"), *pores = dem_find(s, "pores"), *x;
    char what[160];
    size_t nf = frames ? frames->nrow : 1;
    if (bonds && (x = dem_find(s, "springs")) && x->nrow != bonds->nrow)
        return lineage_error(s, x, bonds->nrow, "expected", "one per bond", err, errlen);
    if (grains && (x = dem_find(s, "skeleton")) && x->nrow != grains->nrow)
        return lineage_error(s, x, grains->nrow, "expected", "one per grain", err, errlen);
    if (grains && frames && (x = dem_find(s, "displacements")) &&
        x->nrow != frames->nrow * grains->nrow) {
        /* name the first frame that is short, as flow does, when the ids allow */
        int cf = dem_col(frames, "frame"), cd = dem_col(x, "frame");
        size_t first = SIZE_MAX, got = 0;
        if (cf >= 0 && cd >= 0 && frames->type[cf] == 'i' && x->type[cd] == 'i') {
            size_t *count = xcalloc(frames->nrow ? frames->nrow : 1, sizeof *count);
            for (size_t r = 0; r < x->nrow; r++) {
                int64_t f = DEM_I(x, r, cd);
                if (f >= 0 && (uint64_t)f < frames->nrow)
                    count[f]++;
            }
            for (size_t r = 0; r < frames->nrow && first == SIZE_MAX; r++) {
                int64_t f = DEM_I(frames, r, cf);
                if (f >= 0 && (uint64_t)f < frames->nrow && count[f] != grains->nrow)
                    first = (size_t)f, got = count[f];
            }
            free(count);
        }
        if (first != SIZE_MAX && got == 0)
            snprintf(what, sizeof what, "%zu frames x %zu grains; frame %zu has no displacements",
                     frames->nrow, grains->nrow, first);
        else if (first != SIZE_MAX)
            snprintf(what, sizeof what, "%zu frames x %zu grains; frame %zu has %zu", frames->nrow,
                     grains->nrow, first, got);
        else
            snprintf(what, sizeof what, "%zu frames x %zu grains", frames->nrow, grains->nrow);
        return lineage_error(s, x, frames->nrow * grains->nrow, "expected", what, err, errlen);
    }
    if (bonds && frames && (x = dem_find(s, "bond_states")) &&
        x->nrow != frames->nrow * bonds->nrow) {
        snprintf(what, sizeof what, "%zu frames x %zu bonds", frames->nrow, bonds->nrow);
        return lineage_error(s, x, frames->nrow * bonds->nrow, "expected", what, err, errlen);
    }
    int cb;
    if (bonds && (x = dem_find(s, "conduits")) && (cb = dem_col(x, "bond")) >= 0 &&
        x->type[cb] == 'i')
        for (size_t r = 0; r < x->nrow; r++)
            if (DEM_I(x, r, cb) < 0 || (uint64_t)DEM_I(x, r, cb) >= bonds->nrow) {
                char where[512];
                dem_where(x, r, where, sizeof where);
                snprintf(err, errlen,
                         "%s: conduit %zu crosses bond %lld, but there are %zu bonds: it was "
                         "computed from another stream (rerun flow on this one)",
                         where, r, (long long)DEM_I(x, r, cb), bonds->nrow);
                return DEM_EDATA;
            }
    if ((x = dem_find(s, "permeability")) && x->nrow > nf)
        return lineage_error(s, x, nf, "more than the",
                             frames ? "frames, at most one row each"
                                    : "frame of a stream without frames",
                             err, errlen);
    if (pores && (x = dem_find(s, "pressures")) && x->nrow != nf * pores->nrow) {
        snprintf(what, sizeof what, "%zu frames x %zu pores", nf, pores->nrow);
        return lineage_error(s, x, nf * pores->nrow, "expected", what, err, errlen);
    }
    return DEM_OK;
}
