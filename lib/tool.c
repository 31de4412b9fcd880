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
    if (st != DEM_OK)
        die((int)st, "%s", msg);
}

void tool_read(dem_stream *s, const char *path)
{
    char err[1024];
    if (dem_read_path(s, path, err, sizeof err) != 0)
        tool_fail(err);
}

void tool_write(dem_stream *s, int format_choice, int argc, char **argv)
{
    dem_encoding enc = format_choice == TOOL_FORMAT_TEXT     ? DEM_TEXT
                       : format_choice == TOOL_FORMAT_BINARY ? DEM_BINARY
                                                             : s->encoding;
    /* A closed pipe must fail with a message like a full disk does, not
     * kill the tool silently: take EPIPE from write() instead of SIGPIPE. */
    signal(SIGPIPE, SIG_IGN);
    dem_add_history(s, dem_progname, argc, argv);
    if (dem_write(s, stdout, enc) != 0)
        die(EXIT_DATA, "error writing standard output: %s", strerror(errno ? errno : EIO));
    close_stdout_or_die();
}
