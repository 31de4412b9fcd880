/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The dem-cat module (modules.h): read and check a stream, then write it
 * again in the chosen encoding, or one section as plain TSV (with the
 * physical columns of the units), or one header value.  dem-cat's main()
 * runs it. */
#include "modules.h"

#include <errno.h>
#include <stdio.h>

#include "material.h"
#include "tool.h"
#include "units.h"

/* "a, b, c" of the stream's sections in stream order (for the message of a
 * --section the stream does not have), or "none". */
static void section_names(const dem_stream *s, char *buf, size_t len)
{
    size_t n = 0;
    buf[0] = '\0';
    for (size_t i = 0; i < s->nsec && n + 1 < len; i++) {
        int w = snprintf(buf + n, len - n, "%s%s", i ? ", " : "", s->sec[i]->name);
        if (w < 0 || (size_t)w >= len - n) {
            snprintf(buf + (len > 5 ? len - 5 : 0), len > 5 ? 5 : len, "...");
            return;
        }
        n += (size_t)w;
    }
    if (s->nsec == 0)
        snprintf(buf, len, "none");
}

/* --section: the section as TSV; DEM_OK also when the reader has gone. */
static dem_status write_section(const dem_stream *s, const dem_cat_request *rq,
                                const dem_units *units, char *err, size_t errlen)
{
    dem_section *sec = dem_find(s, rq->section);
    if (!sec) {
        char names[1024];
        section_names(s, names, sizeof names);
        return dem_fail(err, errlen, DEM_EDATA, "%s: no section '%s' (its sections: %s)",
                        s->source, rq->section, names);
    }
    if (units_write_section_tsv(stdout, sec, rq->physical ? units : NULL) != 0) {
        tool_write_failed(errno); /* returns only on EPIPE, stdout closed */
        return DEM_OK;
    }
    close_stdout_or_die();
    return DEM_OK;
}

dem_status dem_cat_module(const dem_cat_request *rq, const module_io *io, char *err,
                          size_t errlen)
{
    dem_units units;
    if (rq->units_path && units_read(rq->units_path, &units, err, errlen) != DEM_OK)
        return DEM_EDATA;
    dem_stream s;
    dem_status st = dem_read_path(&s, io->input, err, errlen);
    if (st != DEM_OK)
        return st;
    if (rq->physical && !rq->units_path) {
        int have = units_from_stream(&s, &units, err, errlen);
        if (have == 0)
            dem_fail(err, errlen, DEM_EDATA,
                     "%s: no units_* header keys for --physical (assemble --units FILE, or "
                     "dem-cat --units FILE)", s.source);
        if (have <= 0) {
            dem_stream_free(&s);
            return DEM_EDATA;
        }
    }
    if (rq->physical && material_check_layer(&s, &units, err, errlen) != 0) {
        dem_stream_free(&s);
        return DEM_EDATA;
    }
    if (io->stats)
        for (size_t i = 0; i < s.nsec; i++)
            stat_int(s.sec[i]->name, (long long)s.sec[i]->nrow);
    /* a reader that has gone is not an error, a full disk is (tool.h) */
    tool_ignore_sigpipe();
    if (rq->key) {
        const char *v = dem_get(&s, rq->key);
        if (!v)
            st = dem_fail(err, errlen, DEM_EDATA, "%s: no header key '%s'", s.source, rq->key);
        else {
            printf("%s\n", v);
            close_stdout_or_die();
        }
    } else if (rq->section)
        st = write_section(&s, rq, &units, err, errlen);
    else {
        /* A pure re-encoding adds no history line: the content is unchanged,
         * so text -> binary -> text gives back the same bytes. */
        dem_encoding enc = io->format == TOOL_FORMAT_TEXT     ? DEM_TEXT
                           : io->format == TOOL_FORMAT_BINARY ? DEM_BINARY
                                                              : s.encoding;
        if (dem_write(&s, stdout, enc) != 0)
            tool_write_failed(errno);
        else
            close_stdout_or_die();
    }
    dem_stream_free(&s);
    return st;
}
