/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The stream in memory (stream.h, docs/FORMAT.md): the number rule every
 * reader of text follows (dem_parse_double, dem_parse_int), the header's
 * key-value lines, the sections and their rows and columns, and the
 * messages that point at a row.  The reader is stream_read.c, the writer
 * stream_write.c, which tool owns which section stream_lineage.c; the
 * pieces they share are declared in stream_internal.h. */
#include "stream.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "stream_internal.h"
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

/* ---- pieces shared by the reader, the writer and the sections -------- */

int stream_valid_name(const char *s, int allow_upper)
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

dem_section *stream_section_alloc(const char *name)
{
    dem_section *sec = xcalloc(1, sizeof *sec);
    sec->name = xstrdup(name);
    sec->first_line = 0;
    sec->data_offset = -1;
    return sec;
}

void stream_section_free(dem_section *sec)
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

void stream_reserve_rows(dem_section *sec, size_t rows)
{
    if (rows <= sec->cap)
        return;
    size_t cap = sec->cap ? sec->cap : 16;
    while (cap < rows)
        cap *= 2;
    sec->cell = xrealloc(sec->cell, cap * (size_t)(sec->ncol ? sec->ncol : 1) * sizeof(dem_cell));
    sec->cap = cap;
}

int stream_little_endian(void)
{
    uint16_t one = 1;
    unsigned char b;
    memcpy(&b, &one, 1);
    return b == 1;
}

uint64_t stream_swap64(uint64_t v)
{
    return ((v & 0xffull) << 56) | ((v & 0xff00ull) << 40) | ((v & 0xff0000ull) << 24) |
           ((v & 0xff000000ull) << 8) | ((v >> 8) & 0xff000000ull) | ((v >> 24) & 0xff0000ull) |
           ((v >> 40) & 0xff00ull) | (v >> 56);
}

/* Room for element n of an array of n: capacity doubles at each power of
 * two, so n appends cost O(n) copies, not O(n^2). */
static void *grow_for(void *p, size_t n, size_t elt)
{
    if (n == 0)
        return xrealloc(p, 4 * elt);
    if (n >= 4 && (n & (n - 1)) == 0)
        return xrealloc(p, 2 * n * elt);
    return p;
}

int stream_add_kv(dem_stream *s, const char *key, const char *value)
{
    s->kv = grow_for(s->kv, s->nkv, sizeof *s->kv);
    s->kv[s->nkv].key = xstrdup(key);
    s->kv[s->nkv].value = xstrdup(value);
    s->nkv++;
    return 0;
}

void stream_add_section(dem_stream *s, dem_section *sec)
{
    s->sec = grow_for(s->sec, s->nsec, sizeof *s->sec);
    s->sec[s->nsec++] = sec;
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
        stream_section_free(s->sec[i]);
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
    if (!stream_valid_name(key, 0) || strchr(value, '\t') || strchr(value, '\n'))
        die(EXIT_DATA, "internal error: bad header line '%s %s'", key, value);
    for (size_t i = 0; i < s->nkv; i++)
        if (strcmp(s->kv[i].key, key) == 0) {
            free(s->kv[i].value);
            s->kv[i].value = xstrdup(value);
            return;
        }
    stream_add_kv(s, key, value);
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

const char *stream_source(const dem_stream *s) { return s->source ? s->source : "stream"; }

dem_status dem_get_double(const dem_stream *s, const char *key, double *v, char *err,
                          size_t errlen)
{
    const char *t = dem_get(s, key);
    if (!t) {
        snprintf(err, errlen, "%s: missing header key '%s'", stream_source(s), key);
        return DEM_EDATA;
    }
    double x;
    int why = dem_parse_double(t, DEM_NUL, &x);
    if (why) {
        snprintf(err, errlen, "%s: header key '%s': '%.40s' is not a finite number (%s)", stream_source(s),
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
        snprintf(err, errlen, "%s: missing header key '%s'", stream_source(s), key);
        return DEM_EDATA;
    }
    long long x;
    if (dem_parse_int(t, DEM_NUL, &x)) {
        snprintf(err, errlen, "%s: header key '%s': '%.40s' is not an integer", stream_source(s), key, t);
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
    stream_add_kv(s, "history", b);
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
        snprintf(err, errlen, "%s: missing section '%s'", stream_source(s), name);
    return sec;
}

dem_section *dem_new_section(dem_stream *s, const char *name, const char *columns, size_t nrow)
{
    dem_section *sec = stream_section_alloc(name);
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
            stream_section_free(s->sec[i]);
            s->sec[i] = sec;
            return sec;
        }
    stream_add_section(s, sec);
    return sec;
}

void dem_remove_section(dem_stream *s, const char *name)
{
    for (size_t i = 0; i < s->nsec; i++)
        if (strcmp(s->sec[i]->name, name) == 0) {
            stream_section_free(s->sec[i]);
            memmove(&s->sec[i], &s->sec[i + 1], (s->nsec - i - 1) * sizeof *s->sec);
            s->nsec--;
            return;
        }
}

size_t dem_add_row(dem_section *sec)
{
    stream_reserve_rows(sec, sec->nrow + 1);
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

