/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Fuzz harness for crack-stats' reader and analysis (lib/cracks.h): any
 * stream is rejected with a message naming the input, or read, analysed
 * and its --specimen-at list resolved without a crash. */
#include "cracks.h"
#include "fuzz.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    dem_stream s;
    char err[1024];
    if (fuzz_read(data, size, &s) != 0)
        return 0;
    crack_data d;
    if (crack_data_from_stream(&s, &d, err, sizeof err) != 0) {
        fuzz_names_input(err);
        dem_stream_free(&s);
        return 0;
    }
    crack_options co;
    crack_options_default(&co);
    crack_summary r;
    crack_analyze(&d, &co, &r);
    int64_t *at = NULL;
    char **tokens = NULL;
    size_t nat = 0;
    crack_parse_events(&d, &r, "0,peak,last,pre:0.75,post:0.5,1", &at, &tokens, &nat, err,
                       sizeof err);
    for (size_t k = 0; k < nat; k++)
        free(tokens[k]);
    free(tokens);
    free(at);
    crack_data_free(&d);
    dem_stream_free(&s);
    return 0;
}
