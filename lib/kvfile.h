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

/* Open path; magic: the first line "MAGIC 1" is required (NULL: none).
 * DEM_OK, or DEM_EDATA with "path: reason". */
dem_status kv_open(kv_file *k, const char *path, const char *magic, char *err, size_t errlen);
/* The first word of the next line with one (its first line checked
 * against the magic: "path:line: not a WHAT file ..." in err and *st
 * DEM_EDATA); NULL at the end of the file or after an error. */
char *kv_next(kv_file *k, const char *what, dem_status *st, char *err, size_t errlen);
/* The next word of the current line (NULL: none), or all the rest of it
 * up to the line end (NULL: nothing). */
char *kv_word(kv_file *k);
char *kv_rest(kv_file *k);
/* Close; with st DEM_OK, a read error or a file without its first line
 * ("path: empty (first line must be 'MAGIC 1')") is DEM_EDATA. */
dem_status kv_close(kv_file *k, dem_status st, char *err, size_t errlen);

#endif
