/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Helpers shared by the fuzz harnesses (tests/fuzz_*.c): read a fuzzed
 * stream from memory, and insist that every rejection names the input.
 * The harnesses build two ways: with clang's libFuzzer (`make fuzz`,
 * `make fuzz-short`) and, with tests/fuzz_main.c, as plain replay programs
 * that `make test` runs on the seed corpora and the kept crashing inputs
 * (tests/t_fuzz_regress.sh). */
#ifndef DEM_FUZZ_H
#define DEM_FUZZ_H

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "stream.h"

#define FUZZ_SOURCE "fuzz"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* A broken promise of the code under test: say which, then abort so that
 * libFuzzer keeps the input and the replay program fails. */
#define FUZZ_ASSERT(cond, ...)                                                             \
    do {                                                                                   \
        if (!(cond)) {                                                                     \
            fprintf(stderr, "fuzz: %s:%d: %s: ", __FILE__, __LINE__, #cond);               \
            fprintf(stderr, __VA_ARGS__);                                                  \
            fputc('\n', stderr);                                                           \
            abort();                                                                       \
        }                                                                                  \
    } while (0)

/* Every message about bad input starts with the input's name. */
static inline void fuzz_names_input(const char *err)
{
    FUZZ_ASSERT(strncmp(err, FUZZ_SOURCE, strlen(FUZZ_SOURCE)) == 0,
                "message does not name the input: '%s'", err);
}

/* Read data as a stream named "fuzz"; 0 on success, -1 (message checked)
 * when the reader rejects it. */
static inline int fuzz_read(const uint8_t *data, size_t size, dem_stream *s)
{
    char err[1024];
    if (size == 0)
        return -1;
    FILE *f = fmemopen((void *)data, size, "rb");
    if (!f)
        return -1;
    int rc = dem_read_file(s, f, FUZZ_SOURCE, err, sizeof err);
    fclose(f);
    if (rc != 0) {
        fuzz_names_input(err);
        return -1;
    }
    return 0;
}

#endif
