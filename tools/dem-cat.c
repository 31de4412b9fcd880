/* SPDX-License-Identifier: GPL-2.0-or-later */
/* dem-cat: check a stream, convert its encoding, or extract one section as
 * a plain TSV table (names line, then rows) for awk, gnuplot or a spreadsheet. */
#include <errno.h>
#include <stdio.h>

#include "opt.h"
#include "stream.h"
#include "tool.h"
#include "material.h"
#include "units.h"
#include "util.h"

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

int main(int argc, char **argv)
{
    int format = 0, stats = 0;
    const char *section = NULL, *key = NULL, *units_path = NULL;
    int physical = 0;
    const opt_spec opts[] = {
        {"format", OPT_CHOICE, &format, "auto", "output encoding", 0, -1, TOOL_FORMAT_CHOICES},
        {"section", OPT_STRING, &section, NULL,
         "write only this section as plain TSV (column names, then rows)", 0, -1, NULL},
        {"header", OPT_STRING, &key, NULL, "write only the value of this header key", 0, -1,
         NULL},
        {"physical", OPT_FLAG, &physical, NULL,
         "--section: add NAME_MPa, NAME_mD or NAME_mm columns from the units_* keys or --units "
         "(docs/MODEL-units.md)", 0, -1, NULL},
        {"units", OPT_STRING, &units_path, NULL,
         "--physical: the units file to use instead of the stream's units_* keys", 0, -1, NULL},
        TOOL_OPT_STATS_HELP(&stats, "write section row counts to stderr"),
        {NULL, 0, NULL, NULL, NULL, 0, 0, NULL}};
    const opt_table table = {"dem-cat", "[options] [FILE]",
                             "Read a stream (FILE or stdin), check it, and write it again in the "
                             "chosen encoding, or extract one section or header value.",
                             opts, 1};
    char *pos[1] = {NULL};
    opt_parse(&table, argc, argv, pos);
    if (section && key)
        die(EXIT_USAGE, "--section and --header exclude each other");
    if (physical && !section)
        die(EXIT_USAGE, "--physical needs --section");
    if (units_path && !physical)
        die(EXIT_USAGE, "--units needs --physical");

    dem_units units;
    char uerr[1200];
    if (units_path && units_read(units_path, &units, uerr, sizeof uerr) != DEM_OK)
        die(EXIT_DATA, "%s", uerr);
    dem_stream s;
    tool_read(&s, pos[0]);
    if (physical && !units_path) {
        int have = units_from_stream(&s, &units, uerr, sizeof uerr);
        if (have < 0)
            die(EXIT_DATA, "%s", uerr);
        if (have == 0)
            die(EXIT_DATA, "%s: no units_* header keys for --physical (assemble --units FILE, "
                           "or dem-cat --units FILE)", s.source);
    }
    if (physical && material_check_layer(&s, &units, uerr, sizeof uerr) != 0)
        die(EXIT_DATA, "%s", uerr);
    if (stats)
        for (size_t i = 0; i < s.nsec; i++)
            stat_int(s.sec[i]->name, (long long)s.sec[i]->nrow);
    /* a reader that has gone is not an error, a full disk is (tool.h) */
    tool_ignore_sigpipe();
    if (key) {
        const char *v = dem_get(&s, key);
        if (!v)
            die(EXIT_DATA, "%s: no header key '%s'", s.source, key);
        printf("%s\n", v);
    } else if (section) {
        dem_section *sec = dem_find(&s, section);
        if (!sec) {
            char names[1024];
            section_names(&s, names, sizeof names);
            die(EXIT_DATA, "%s: no section '%s' (its sections: %s)", s.source, section, names);
        }
        if (units_write_section_tsv(stdout, sec, physical ? &units : NULL) != 0) {
            tool_write_failed(errno); /* returns only on EPIPE, stdout closed */
            dem_stream_free(&s);
            return 0;
        }
    } else {
        /* A pure re-encoding adds no history line: the content is unchanged,
         * so text -> binary -> text gives back the same bytes. */
        dem_encoding enc = format == TOOL_FORMAT_TEXT     ? DEM_TEXT
                           : format == TOOL_FORMAT_BINARY ? DEM_BINARY
                                                          : s.encoding;
        if (dem_write(&s, stdout, enc) != 0) {
            tool_write_failed(errno);
            dem_stream_free(&s);
            return 0;
        }
    }
    close_stdout_or_die();
    dem_stream_free(&s);
    return 0;
}
