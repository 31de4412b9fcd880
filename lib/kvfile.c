/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The key-value file reader (kvfile.h) of material.c, units.c and
 * calibrate.c's rock files. */
#include "kvfile.h"

#include <errno.h>
#include <string.h>

#define KV_SPACE " \t\r\n"

static dem_status kv_open(kv_file *k, const char *path, const char *magic, char *err, size_t errlen)
{
    memset(k, 0, sizeof *k);
    k->path = path;
    k->magic = magic;
    k->f = fopen(path, "r");
    if (!k->f)
        return dem_fail(err, errlen, DEM_EDATA, "%s: %s", path, strerror(errno));
    return DEM_OK;
}

static char *kv_next(kv_file *k, const char *what, dem_status *st, char *err, size_t errlen)
{
    while (*st == DEM_OK && fgets(k->buf, sizeof k->buf, k->f)) {
        k->line++;
        snprintf(k->where, sizeof k->where, "%s:%ld", k->path, k->line);
        char *hash = strchr(k->buf, '#');
        if (hash)
            *hash = 0;
        char *key = strtok_r(k->buf, KV_SPACE, &k->save);
        if (!key)
            continue;
        if (k->magic && !k->have_magic) {
            const char *v = kv_word(k), *extra = kv_word(k);
            if (strcmp(key, k->magic) != 0 || !v || strcmp(v, "1") != 0 || extra)
                *st = dem_fail(err, errlen, DEM_EDATA,
                               "%s: not a %s file (first line must be '%s 1')", k->where, what,
                               k->magic);
            k->have_magic = 1;
            continue;
        }
        return key;
    }
    return NULL;
}

char *kv_word(kv_file *k) { return strtok_r(NULL, KV_SPACE, &k->save); }

char *kv_rest(kv_file *k) { return strtok_r(NULL, "\r\n", &k->save); }

static dem_status kv_close(kv_file *k, dem_status st, char *err, size_t errlen)
{
    if (st == DEM_OK && ferror(k->f))
        st = dem_fail(err, errlen, DEM_EDATA, "%s: read error", k->path);
    if (st == DEM_OK && k->magic && !k->have_magic)
        st = dem_fail(err, errlen, DEM_EDATA, "%s: empty (first line must be '%s 1')", k->path,
                      k->magic);
    fclose(k->f);
    k->f = NULL;
    return st;
}

dem_status kv_read(const char *path, const char *magic, const char *what, kv_line_fn *fn,
                   void *ctx, long *lines, char *err, size_t errlen)
{
    kv_file k;
    dem_status st = kv_open(&k, path, magic, err, errlen);
    if (st != DEM_OK)
        return st;
    for (char *key; (key = kv_next(&k, what, &st, err, errlen));)
        st = fn(ctx, &k, key, err, errlen);
    if (lines)
        *lines = k.line;
    return kv_close(&k, st, err, errlen);
}
