/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The reader of the small key-value text files (material, units and rock
 * files, docs/FORMAT.md): lines of whitespace-separated words, '#' to the
 * end of a line a comment, blank lines skipped, an optional first line
 * "MAGIC 1".  Each line's place is "path:line" for the messages. */
#ifndef DEM_KVFILE_H
#define DEM_KVFILE_H

#include <stddef.h>
#include <stdio.h>

#include "util.h" /* dem_status */

typedef struct {
    FILE *f;
    const char *path;
    long line;          /* the current line's number */
    char where[1100];   /* "path:line" of the current line */
    char buf[2048];
    char *save;         /* the rest of the current line (strtok_r) */
    const char *magic;  /* the first line's word (NULL: no first line) */
    int have_magic;
} kv_file;

/* The next word of the current line (NULL: none), or all the rest of it
 * up to the line end (NULL: nothing). */
char *kv_word(kv_file *k);
char *kv_rest(kv_file *k);
/* Read path: fn(ctx, k, key, ...) for the first word of every line after
 * the first ("MAGIC 1" when magic is not NULL, else none), with k->where
 * its place and kv_word, kv_rest the rest of it, until fn returns other
 * than DEM_OK.  DEM_EDATA with "path: ..." or "path:line: ..." for a file
 * that cannot be opened or read, or a bad or missing first line ("not a
 * WHAT file", "empty").  *lines (may be NULL): the last line's number. */
typedef dem_status kv_line_fn(void *ctx, kv_file *k, const char *key, char *err, size_t errlen);
dem_status kv_read(const char *path, const char *magic, const char *what, kv_line_fn *fn,
                   void *ctx, long *lines, char *err, size_t errlen);

#endif
