/* SPDX-License-Identifier: GPL-2.0-or-later */
/* libFuzzer harness for the stream reader, both encodings: any input must
 * either be rejected with a message or read, re-written in both encodings
 * and read back to the same content.  Built by `make fuzz` with clang. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "stream.h"

static void roundtrip(const dem_stream *s, dem_encoding enc)
{
    char *buf = NULL, err[512];
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    if (dem_write(s, f, enc) != 0)
        abort();
    fclose(f);
    dem_stream back;
    f = fmemopen(buf, len, "rb");
    if (dem_read_file(&back, f, "rt", err, sizeof err) != 0) {
        fprintf(stderr, "re-read failed: %s\n", err);
        abort();
    }
    fclose(f);
    if (back.nsec != s->nsec || back.nkv != s->nkv)
        abort();
    for (size_t i = 0; i < s->nsec; i++) {
        const dem_section *a = s->sec[i], *b = back.sec[i];
        if (a->nrow != b->nrow || a->ncol != b->ncol ||
            memcmp(a->cell, b->cell, a->nrow * (size_t)a->ncol * sizeof(dem_cell)) != 0)
            abort();
    }
    dem_stream_free(&back);
    free(buf);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char err[512];
    dem_stream s;
    if (size == 0)
        return 0;
    FILE *f = fmemopen((void *)data, size, "rb");
    if (!f)
        return 0;
    int rc = dem_read_file(&s, f, "fuzz", err, sizeof err);
    fclose(f);
    if (rc == 0) {
        roundtrip(&s, DEM_TEXT);
        roundtrip(&s, DEM_BINARY);
    } else if (strncmp(err, "fuzz", 4) != 0) {
        abort(); /* every message names the input */
    }
    dem_stream_free(&s);
    return 0;
}
