/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Private to the stream module (stream.c, stream_read.c, stream_write.c,
 * stream_lineage.c; public interface stream.h): the pieces the reader, the
 * writer and the in-memory stream share, so that a name rule, a section's
 * storage and the byte order are each written once.  Nothing outside
 * lib/stream*.c includes this. */
#ifndef DEM_STREAM_INTERNAL_H
#define DEM_STREAM_INTERNAL_H

#include <stddef.h>
#include <stdint.h>

#include "stream.h"

/* A header key or section name: a-z, digits, _ (with allow_upper, A-Z too:
 * column names); not empty. */
int stream_valid_name(const char *s, int allow_upper);
/* An empty section named name (no columns, no rows), and its release. */
dem_section *stream_section_alloc(const char *name);
void stream_section_free(dem_section *sec);
/* Room for at least rows rows in sec (capacity doubles). */
void stream_reserve_rows(dem_section *sec, size_t rows);
/* The binary encoding is little-endian: 1 when this machine is, and the
 * byte swap of one 8-byte cell otherwise. */
int stream_little_endian(void);
uint64_t stream_swap64(uint64_t v);
/* Append a header line (no duplicate check) or a section (owned by s). */
int stream_add_kv(dem_stream *s, const char *key, const char *value);
void stream_add_section(dem_stream *s, dem_section *sec);
/* The stream's source name for messages ("stream" when it has none). */
const char *stream_source(const dem_stream *s);

#endif
