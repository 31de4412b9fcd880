/* SPDX-License-Identifier: GPL-2.0-or-later */
/* What the modules share (modules.h): a stream's copy, for a caller that
 * runs a module on a stream it keeps (calibrate's specimens, one per seed,
 * loaded by several tests). */
#include "modules.h"

#include <stdio.h>
#include <stdlib.h>

/* Through the binary encoding, which carries every header line (repeated
 * history lines too) and every double exactly: the copy is what a reader
 * of the written stream would get. */
void module_stream_copy(dem_stream *dst, const dem_stream *src)
{
    char *buf = NULL, err[1024];
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    if (!f || dem_write(src, f, DEM_BINARY) != 0 || fclose(f) != 0)
        die(EXIT_DATA, "internal error: cannot copy the stream %s", src->source ? src->source : "");
    FILE *r = fmemopen(buf, len, "r");
    if (!r || dem_read_file(dst, r, src->source ? src->source : "(memory)", err, sizeof err) !=
                  DEM_OK)
        die(EXIT_DATA, "internal error: copy of the stream: %s", err);
    fclose(r);
    free(buf);
    dst->encoding = src->encoding;
}
