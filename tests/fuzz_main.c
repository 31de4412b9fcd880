/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Replay driver for the fuzz harnesses without libFuzzer: runs
 * LLVMFuzzerTestOneInput once on every file named on the command line (a
 * folder: on every file in it, in name order), so the seed corpora and
 * the kept crashing inputs (fixtures/fuzz-*, fixtures/regress-*) run under
 * the normal compiler, ASan (make check-asan) and valgrind.
 * With --prefixes first, every prefix of every file (truncated at every
 * byte offset) is run through the harness as well, and a file that is a
 * stream must have every proper prefix rejected by the reader with a
 * message naming the input and a line or byte offset (a text stream may
 * lose only its final newline). */
#include <dirent.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "fuzz.h"

static int prefixes;

/* Every proper prefix of a stream is rejected, with "fuzz:LINE:" or
 * "fuzz: byte N:" in the message; returns the number of failures. */
static int check_prefix(const uint8_t *data, size_t len, size_t full, const char *path)
{
    char err[1024];
    dem_stream s;
    FILE *f = fmemopen((void *)data, len ? len : 1, "rb");
    if (!f)
        return 0;
    if (len == 0) { /* fmemopen cannot open an empty buffer: read nothing */
        fclose(f);
        f = fopen("/dev/null", "rb");
    }
    int rc = dem_read_file(&s, f, FUZZ_SOURCE, err, sizeof err);
    fclose(f);
    dem_stream_free(&s);
    int text = full > 16 && memcmp(data, "DEMSTREAM 1 text", 16) == 0;
    if (rc == 0 && !(text && len == full - 1)) {
        fprintf(stderr, "%s: prefix of %zu of %zu bytes accepted\n", path, len, full);
        return 1;
    }
    const char *p = err + strlen(FUZZ_SOURCE);
    int n = 0;
    if (rc != 0 && strncmp(err, FUZZ_SOURCE, strlen(FUZZ_SOURCE)) == 0) {
        if (sscanf(p, ":%*d:%n", &n) != EOF && n == 0)
            sscanf(p, ": byte %*d:%n", &n);
        if (n > 0)
            return 0;
    }
    if (rc != 0) {
        fprintf(stderr, "%s: prefix of %zu bytes: message names no line or byte: %s\n", path,
                len, err);
        return 1;
    }
    return 0;
}

static int run_file(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        fprintf(stderr, "fuzz replay: cannot open %s\n", path);
        return -1;
    }
    size_t cap = 4096, n = 0, got;
    uint8_t *buf = malloc(cap);
    while (buf && (got = fread(buf + n, 1, cap - n, f)) > 0) {
        n += got;
        if (n == cap) {
            uint8_t *nb = realloc(buf, cap *= 2);
            if (!nb) {
                free(buf);
                buf = NULL;
            } else {
                buf = nb;
            }
        }
    }
    fclose(f);
    if (!buf)
        return -1;
    /* libFuzzer hands the target a buffer of exactly the input's size */
    uint8_t *exact = malloc(n ? n : 1);
    if (!exact) {
        free(buf);
        return -1;
    }
    memcpy(exact, buf, n);
    free(buf);
    LLVMFuzzerTestOneInput(exact, n);
    int bad = 0;
    if (prefixes) {
        int stream = n > 9 && memcmp(exact, "DEMSTREAM", 9) == 0;
        for (size_t len = 0; len < n; len++) {
            uint8_t *cut = malloc(len ? len : 1); /* exact size: ASan sees any overread */
            if (!cut)
                break;
            memcpy(cut, exact, len);
            /* a stream's prefixes stop in the reader, which check_prefix
             * runs; the harness sees the one a text stream may lose */
            if (!stream || len == n - 1)
                LLVMFuzzerTestOneInput(cut, len);
            if (stream)
                bad += check_prefix(cut, len, n, path);
            free(cut);
        }
    }
    free(exact);
    return bad ? -1 : 0;
}

static int by_name(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

int main(int argc, char **argv)
{
    int files = 0, bad = 0, first = 1;
    if (argc > 1 && strcmp(argv[1], "--prefixes") == 0) {
        prefixes = 1;
        first = 2;
    }
    for (int i = first; i < argc; i++) {
        struct stat st;
        if (stat(argv[i], &st) != 0) {
            fprintf(stderr, "fuzz replay: cannot open %s\n", argv[i]);
            bad = 1;
            continue;
        }
        if (!S_ISDIR(st.st_mode)) {
            bad |= run_file(argv[i]) != 0;
            files++;
            continue;
        }
        DIR *d = opendir(argv[i]);
        if (!d) {
            bad = 1;
            continue;
        }
        char **names = NULL;
        size_t nn = 0;
        struct dirent *e;
        while ((e = readdir(d)) != NULL) {
            if (e->d_name[0] == '.')
                continue;
            char **nl = realloc(names, (nn + 1) * sizeof *names);
            if (!nl)
                break;
            names = nl;
            size_t len = strlen(argv[i]) + strlen(e->d_name) + 2;
            names[nn] = malloc(len);
            if (!names[nn])
                break;
            snprintf(names[nn], len, "%s/%s", argv[i], e->d_name);
            nn++;
        }
        closedir(d);
        qsort(names, nn, sizeof *names, by_name);
        for (size_t k = 0; k < nn; k++) {
            bad |= run_file(names[k]) != 0;
            files++;
            free(names[k]);
        }
        free(names);
    }
    printf("%d inputs replayed\n", files);
    return bad;
}
