/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The stream writer (stream.h, docs/FORMAT.md): the magic line, the header
 * lines, then each section as tab-separated text (doubles with the fewest
 * of 15-17 digits that read back exactly, dem_fmt_double) or as fixed
 * little-endian binary.  It
 * refuses a non-finite double (EDOM), which no reader would accept.  Part
 * of the stream module (stream_internal.h). */
#include "stream.h"

#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <string.h>

#include "stream_internal.h"
#include "util.h"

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
    int swap = !stream_little_endian();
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
                u = stream_swap64(u);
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

