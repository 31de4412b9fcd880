/* SPDX-License-Identifier: GPL-2.0-or-later */
/* What every tool's main() does around its work: read the input stream
 * (file argument or stdin) or die with the reader's message, stamp the
 * provenance line, and write the stream to stdout, checking the close. */
#ifndef DEM_TOOL_H
#define DEM_TOOL_H

#include "stream.h"
#include "util.h" /* dem_status */

/* --format values: "auto" keeps the input's encoding (text when there is
 * no input), or force one. */
#define TOOL_FORMAT_CHOICES "auto|text|binary"
enum { TOOL_FORMAT_AUTO = 0, TOOL_FORMAT_TEXT = 1, TOOL_FORMAT_BINARY = 2 };

/* The option-table entries every tool shares (lib/opt.h), and the end of a
 * table.  TOOL_OPT_FORMAT's help names what "auto" means for the tool. */
#define TOOL_OPT_STATS(dest) TOOL_OPT_STATS_HELP(dest, "write a summary to stderr (key<TAB>value)")
/* The same with the tool's own description of the summary.  --stats=FILE
 * writes it to FILE instead (lib/opt.h, OPT_STATS). */
#define TOOL_OPT_STATS_HELP(dest, help) {"stats", OPT_STATS, (dest), NULL, help, 0, -1, NULL}
#define TOOL_OPT_FORMAT(dest, auto_means)                                                      \
    {"format", OPT_CHOICE, (dest), "auto", "output encoding (auto = " auto_means ")", 0, -1,    \
     TOOL_FORMAT_CHOICES}
#define TOOL_OPT_END {NULL, 0, NULL, NULL, NULL, 0, 0, NULL}

/* Read path (NULL or "-" = stdin); on error print the message and exit 1. */
void tool_read(dem_stream *s, const char *path);
/* Add the history line, write to stdout in the chosen encoding, close
 * stdout with a check (exit 1 on failure: a full disk, a closed stdout, a
 * file size limit).  SIGPIPE is ignored from here on; a reader that has
 * gone (EPIPE: `tool | head`) is not an error, as for coreutils and
 * netpbm consumers: the write stops quietly and the tool goes on to its
 * --stats and its own exit status. */
void tool_write(dem_stream *s, int format_choice, int argc, char **argv);
/* The end a tool shares that replaces part of a stream: drop the sections
 * computed from the parts it replaced (dem_drop_downstream, by the tool's
 * name), write the stream (tool_write), and with stats: the tool's own
 * (print_stats(f, arg), NULL: none), dropped_sections and dropped, then
 * seconds since t0. */
typedef void tool_stats_fn(FILE *f, const void *arg);
void tool_finish(dem_stream *s, int format_choice, int argc, char **argv, int stats,
                 tool_stats_fn *print_stats, const void *arg, double t0);
/* The two halves of that policy for tools that write stdout themselves
 * (dem-cat): ignore SIGPIPE; after a failed write with errno err, return
 * quietly on EPIPE with stdout closed (do not close it again), else die
 * with status 1 and the reason. */
void tool_ignore_sigpipe(void);
void tool_write_failed(int err);
/* A library call's status to the tool's exit: nothing for DEM_OK, else the
 * message and exit with the status (its value is the exit code). */
void tool_exit_on(dem_status st, const char *msg);
/* Die with status 1 and a message already formatted by a library call. */
void tool_fail(const char *msg) __attribute__((noreturn));

#endif
