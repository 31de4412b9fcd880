/* SPDX-License-Identifier: GPL-2.0-or-later */
/* dem-cat: check a stream, convert its encoding, or extract one section as
 * a plain TSV table (names line, then rows) for awk, gnuplot or a spreadsheet.
 * The body is the dem-cat module (lib/tool_dem_cat.c). */
#include <stdio.h>

#include "modules.h"
#include "opt.h"
#include "tool.h"
#include "util.h"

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

    const dem_cat_request rq = {section, key, units_path, physical};
    const module_io io = {pos[0], format, stats, argc, argv};
    char err[1200];
    tool_exit_on(dem_cat_module(&rq, &io, err, sizeof err), err);
    return 0;
}
