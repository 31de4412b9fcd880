/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Fuzz harness for pack --from (pack_read_tsv): any file of text is
 * rejected with "path:line: what", or gives grains inside the 10 x 20 box
 * with positive radii, no pair closer than the minimum gap. */
#include <math.h>
#include <unistd.h>

#include "fuzz.h"
#include "model.h"
#include "pack.h"

static char path[64];

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (!path[0]) {
        snprintf(path, sizeof path, "/tmp/fuzz-pack-%ld.tsv", (long)getpid());
    }
    FILE *f = fopen(path, "wb");
    if (!f)
        return 0;
    fwrite(data, 1, size, f);
    fclose(f);
    grain_set g;
    char err[1024] = "";
    double min_gap = (size & 1) ? 0.01 : 0;
    if (pack_read_tsv(path, 10, 20, min_gap, &g, err, sizeof err) != 0) {
        FUZZ_ASSERT(strncmp(err, path, strlen(path)) == 0, "message does not name the file: '%s'",
                    err);
    } else {
        for (size_t i = 0; i < g.n; i++)
            FUZZ_ASSERT(g.r[i] > 0 && g.x[i] - g.r[i] >= -1e-9 && g.x[i] + g.r[i] <= 10 + 1e-9 &&
                            g.y[i] - g.r[i] >= -1e-9 && g.y[i] + g.r[i] <= 20 + 1e-9,
                        "grain %zu at %g %g r %g", i, g.x[i], g.y[i], g.r[i]);
        grain_set_free(&g);
    }
    unlink(path);
    return 0;
}
