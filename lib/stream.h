/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The one stream format every tool reads and writes (docs/FORMAT.md):
 * a magic line with version and encoding, "key value" header lines, an
 * end-of-header marker, then named sections.  A section is a table of
 * named, typed columns (64-bit integers or doubles), held here row-major.
 * Text and binary encodings carry the same content; converting between
 * them is lossless.  Readers report precise errors as "file:line: what"
 * (text) or "file: byte N: what" (binary) and never crash on bad input. */
#ifndef DEM_STREAM_H
#define DEM_STREAM_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "util.h" /* dem_status */

#define DEM_MAGIC "DEMSTREAM"
#define DEM_FORMAT_VERSION 1
#define DEM_MAX_ROWS 2000000000LL /* cap on any row count (explained on error) */
#define DEM_MAX_COLS 64

typedef enum { DEM_TEXT = 0, DEM_BINARY = 1 } dem_encoding;

typedef union {
    double f;
    int64_t i;
} dem_cell;

typedef struct {
    char *name;
    int ncol;
    char **col;  /* column names */
    char *type;  /* per column: 'i' (int64) or 'f' (double); NUL-terminated */
    size_t nrow;
    size_t cap;  /* allocated rows */
    dem_cell *cell; /* nrow * ncol, row-major */
    /* Where the rows came from, for messages about a row (0 / -1: made here) */
    long first_line;         /* text: line number of row 0 */
    long long data_offset;   /* binary: byte offset of row 0 */
    const char *source;      /* file name used in messages */
} dem_section;

typedef struct {
    char *key;
    char *value;
} dem_kv;

typedef struct {
    char *source;        /* "stdin" or the path, for messages */
    dem_encoding encoding; /* encoding it was read in (output default) */
    size_t nkv;
    dem_kv *kv;          /* header lines in order; "history" may repeat */
    size_t nsec;
    dem_section **sec;   /* sections in stream order */
} dem_stream;

/* Cell access (row r, column c). */
#define DEM_F(s, r, c) ((s)->cell[(size_t)(r) * (size_t)(s)->ncol + (size_t)(c)].f)
#define DEM_I(s, r, c) ((s)->cell[(size_t)(r) * (size_t)(s)->ncol + (size_t)(c)].i)

void dem_stream_init(dem_stream *s);
void dem_stream_free(dem_stream *s);

/* Read a whole stream.  path NULL or "-" means stdin.  Returns DEM_OK, or
 * DEM_EDATA with a complete message ("file:line: what is wrong") in err
 * and s left empty (nothing to free). */
dem_status dem_read_path(dem_stream *s, const char *path, char *err, size_t errlen);
dem_status dem_read_file(dem_stream *s, FILE *f, const char *source, char *err,
                         size_t errlen);

/* Write the stream in the given encoding.  Returns 0 or -1 (errno set). */
int dem_write(const dem_stream *s, FILE *f, dem_encoding enc);

/* Header.  dem_get returns the value of the first line with that key or
 * NULL.  dem_set replaces the value of an existing key or appends one. */
const char *dem_get(const dem_stream *s, const char *key);
void dem_set(dem_stream *s, const char *key, const char *value);
/* Remove a header key (nothing if absent); the order of the others is kept. */
void dem_unset(dem_stream *s, const char *key);
void dem_set_double(dem_stream *s, const char *key, double v);
void dem_set_int(dem_stream *s, const char *key, long long v);
/* Parse a header value as a finite double / integer; DEM_EDATA with the
 * message if missing or malformed. */
dem_status dem_get_double(const dem_stream *s, const char *key, double *v, char *err,
                          size_t errlen);
dem_status dem_get_int(const dem_stream *s, const char *key, long long *v, char *err,
                       size_t errlen);
/* Append "history TOOL VERSION ARGS..." (no time, user or host). */
void dem_add_history(dem_stream *s, const char *tool, int argc, char **argv);

/* Sections. */
dem_section *dem_find(const dem_stream *s, const char *name);
/* Find a section or fail with "source: missing section 'name' (needed by ...)". */
dem_section *dem_require(const dem_stream *s, const char *name, char *err, size_t errlen);
/* Create a section with columns given as "name:i name:f ..." and nrow
 * zeroed rows.  An existing section of that name is replaced in place
 * (keeping its position); otherwise the new one is appended. */
dem_section *dem_new_section(dem_stream *s, const char *name, const char *columns, size_t nrow);
void dem_remove_section(dem_stream *s, const char *name);
/* Append one zeroed row and return its index (grows capacity). */
size_t dem_add_row(dem_section *sec);

/* Column index of name, or -1. */
int dem_col(const dem_section *sec, const char *name);
/* Column index of name with the given type, or -1 with a message. */
int dem_need_col(const dem_section *sec, const char *name, char type, char *err, size_t errlen);
/* "file:line" (text) or "file: byte N" (binary) for a row, for messages. */
void dem_where(const dem_section *sec, size_t row, char *buf, size_t len);
/* Write "file:line: message" about one row into err; returns DEM_EDATA
 * (for "return dem_row_error(...)" in readers). */
dem_status dem_row_error(char *err, size_t errlen, const dem_section *sec, size_t row,
                         const char *fmt, ...) __attribute__((format(printf, 5, 6)));

/* The number rule of every reader: stream cells and header values, option
 * values (lib/opt.c) and pack --from's TSV (docs/FORMAT.md, "Numbers").
 * A double is decimal: [+-] digits [. digits] [e|E [+-] digits] (at least
 * one digit before the exponent), nothing before or after; it is rounded
 * to the nearest double.  Rejected: hexadecimal (0x10), inf and nan in any
 * spelling, a magnitude beyond DBL_MAX, and a nonzero number that rounds
 * to 0 (below half the smallest subnormal, 2.5e-324).  Subnormals (1e-320)
 * are accepted: the writer writes every finite double.  An integer is
 * [+-] digits within int64.  s[0..len) is parsed (len DEM_NUL: up to the
 * NUL).  Returns DEM_NUM_OK or the reason it is not a number. */
enum { DEM_NUM_OK = 0, DEM_NUM_SYNTAX, DEM_NUM_NONFINITE, DEM_NUM_RANGE, DEM_NUM_TINY };
#define DEM_NUL ((size_t)-1)
int dem_parse_double(const char *s, size_t len, double *v);
int dem_parse_int(const char *s, size_t len, long long *v);
/* A short reason for messages: "not a decimal number", ... */
const char *dem_number_why(int code);

/* Split line in place at tabs into fields; returns the number of fields
 * (field[] gets at most max of them). */
int dem_split_tabs(char *line, char **field, int max);

/* Lineage of the sections the tools write (docs/FORMAT.md, "Lineage"):
 * which tool writes each and what it is computed from.  After a tool has
 * written its sections, dem_drop_downstream removes every section present
 * that was computed, directly or through another present section, from
 * one the tool has just rewritten, with the header keys that describe the
 * dropped sections (material_* with springs, flow_* with flow's sections).
 * Sections the table does not know pass through.  Returns the number of
 * sections dropped; their names, comma-separated, go into names (may be
 * NULL). */
size_t dem_drop_downstream(dem_stream *s, const char *tool, char *names, size_t len);
/* The reader's check that the sections of a stream belong together: row
 * counts of springs/skeleton against bonds and grains, the bond of each
 * conduit within the bonds,
 * displacements and bond_states against frames x grains / bonds,
 * permeability and pressures against frames and pores.  DEM_OK, or
 * DEM_EDATA with "source: section 'x' has N rows ...: computed from
 * another stream". */
dem_status dem_check_lineage(const dem_stream *s, char *err, size_t errlen);

/* Parse an --format value ("text" / "binary") - helpers for tools. */
#define DEM_FORMAT_CHOICES "text|binary"

#endif
