/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Shared input/output plumbing of the tools (see tool.h). */
#include "tool.h"

#include <errno.h>
#include <signal.h>
#include <string.h>

#include "util.h"

void tool_fail(const char *msg) { die(EXIT_DATA, "%s", msg); }

void tool_exit_on(dem_status st, const char *msg)
{
    if (st == DEM_EINTERRUPTED)
        die(128 + (int)dem_interrupted, "%s", msg);
    if (st != DEM_OK)
        die((int)st, "%s", msg);
}

void tool_read(dem_stream *s, const char *path)
{
    char err[1024];
    tool_exit_on(dem_read_path(s, path, err, sizeof err), err);
}

void tool_write(dem_stream *s, int format_choice, int argc, char **argv)
{
    dem_encoding enc = format_choice == TOOL_FORMAT_TEXT     ? DEM_TEXT
                       : format_choice == TOOL_FORMAT_BINARY ? DEM_BINARY
                                                             : s->encoding;
    tool_ignore_sigpipe();
    dem_add_history(s, dem_progname, argc, argv);
    if (dem_write(s, stdout, enc) != 0) {
        tool_write_failed(errno);
        return;
    }
    close_stdout_or_die();
}

void tool_finish(dem_stream *s, int format_choice, int argc, char **argv, int stats,
                 tool_stats_fn *print_stats, const void *arg, double t0)
{
    char dropped_names[256];
    size_t dropped = dem_drop_downstream(s, dem_progname, dropped_names, sizeof dropped_names);
    if (stats) {
        if (print_stats)
            print_stats(dem_stats_stream(), arg);
        stat_int("dropped_sections", (long long)dropped);
        if (dropped)
            stat_str("dropped", dropped_names);
    }
    tool_write(s, format_choice, argc, argv);
    if (stats)
        stat_double("seconds", dem_seconds() - t0);
}

void tool_ignore_sigpipe(void)
{
    /* Take EPIPE from write() instead of being killed by SIGPIPE, so the
     * tool can tell a reader that has gone (not an error) from a failed
     * write (an error), and finish its work, --stats and exit status. */
    signal(SIGPIPE, SIG_IGN);
}

void tool_write_failed(int err)
{
    if (err == EPIPE) {
        /* The reader closed early (`| head`): what it read is what it
         * wanted.  Close stdout quietly so nothing is retried at exit
         * (the caller does not close it again). */
        fclose(stdout);
        return;
    }
    die(EXIT_DATA, "error writing standard output: %s", strerror(err ? err : EIO));
}
