/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The path-file reader (stress_path.h, docs/FORMAT.md "Path files"): a header
 * line "kind until target", one stage per row, '#' comments and blank
 * lines skipped; each bad row is an error naming file:line. */
#include "stress_path.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "stream.h" /* dem_parse_double, the number rule; dem_split_tabs */

static const char *const kind_names[] = {"hydrostatic", "axial", "lateral", "unload-axial",
                                         "unload-lateral"};

const char *path_kind_name(int kind)
{
    return kind >= 0 && kind < 5 ? kind_names[kind] : "?";
}

double path_measure(const path_stage *s, double sa, double sl)
{
    if (s->kind == STAGE_HYDROSTATIC)
        return 0.5 * (sa + sl);
    return s->kind == STAGE_AXIAL || s->kind == STAGE_UNLOAD_AXIAL ? sa : sl;
}

double path_rate(const path_stage *s, double W)
{
    /* hydrostatic: both stresses rise by lambda / W, so does the mean */
    return (s->kind == STAGE_HYDROSTATIC ? 1 : s->da != 0 ? s->da : s->dl) / W;
}

#define PATH_FAIL(...) dem_fail(err, errlen, DEM_EDATA, __VA_ARGS__)

/* A hold row (f: hold AXIAL LATERAL), only as the first stage: the
 * stresses the path starts from. */
static dem_status parse_hold(char **f, const char *where, stress_path *p, long *line_hold,
                             long line, double *sa, double *sl, char *err, size_t errlen)
{
    double v[2];
    if (p->n > 0 || *line_hold)
        return PATH_FAIL("%s: a hold row may only be the first stage (it sets the stresses the path "
                 "starts from)", where);
    for (int k = 0; k < 2; k++)
        if (dem_parse_double(f[1 + k], DEM_NUL, &v[k]) != DEM_NUM_OK || !(v[k] >= 0))
            return PATH_FAIL("%s: bad held %s stress '%s' (hold AXIAL LATERAL: numbers >= 0, "
                     "compression positive)", where, k ? "lateral" : "axial", f[1 + k]);
    p->start_axial = *sa = v[0];
    p->start_lateral = *sl = v[1];
    *line_hold = line;
    return DEM_OK;
}

/* A stress target v of stage g while the start (sa, sl) is known: it must
 * be beyond the start in the stage's direction; the start of the next
 * stage follows. */
static dem_status stress_target(const path_stage *g, double v, const char *where, double *sa,
                                double *sl, char *err, size_t errlen)
{
    double from = path_measure(g, *sa, *sl);
    int up = path_rate(g, 1) > 0;
    if (up ? !(v > from) : !(v < from))
        return PATH_FAIL("%s: non-monotone target: %s stress %g is not %s the stage's start %g "
                 "(a%s %s stage %s it)",
                 where, g->kind == STAGE_HYDROSTATIC ? "mean" : g->da != 0 ? "axial" : "lateral",
                 v, up ? "above" : "below", from,
                 g->kind == STAGE_HYDROSTATIC || g->kind == STAGE_AXIAL ? "n" : "",
                 kind_names[g->kind], up ? "raises" : "lowers");
    if (g->kind == STAGE_HYDROSTATIC)
        *sa += v - from, *sl += v - from;
    else if (g->da != 0)
        *sa = v;
    else
        *sl = v;
    return DEM_OK;
}

/* A stage row (f: kind until target) after the stages of p; *start_known
 * and (sa, sl): the stresses it starts from, while they are known. */
static dem_status parse_stage(char **f, const char *where, long line, const stress_path *p,
                              int *start_known, double *sa, double *sl, path_stage *g,
                              char *err, size_t errlen)
{
    *g = (path_stage){.line = line, .kind = -1};
    for (int k = 0; k < 5; k++)
        if (strcmp(f[0], kind_names[k]) == 0)
            g->kind = k;
    if (g->kind < 0)
        return PATH_FAIL("%s: unknown stage kind '%s' (hold, or one of %s)", where, f[0],
                 PATH_STAGE_KINDS);
    g->da = g->kind == STAGE_HYDROSTATIC || g->kind == STAGE_AXIAL ? 1
            : g->kind == STAGE_UNLOAD_AXIAL                        ? -1
                                                                   : 0;
    g->dl = g->kind == STAGE_HYDROSTATIC || g->kind == STAGE_LATERAL ? 1
            : g->kind == STAGE_UNLOAD_LATERAL                        ? -1
                                                                     : 0;
    if (strcmp(f[1], "stress") == 0)
        g->until = UNTIL_STRESS;
    else if (strcmp(f[1], "failures") == 0)
        g->until = UNTIL_FAILURES;
    else if (strcmp(f[1], "none") == 0)
        g->until = UNTIL_NONE;
    else
        return PATH_FAIL("%s: unknown until '%s' (stress, failures or none)", where, f[1]);
    if (p->n > 0 && p->stage[p->n - 1].until == UNTIL_NONE)
        return PATH_FAIL("%s: a stage after one ramped until none (line %ld): only the last stage may "
                 "have no target", where, p->stage[p->n - 1].line);
    if (g->until == UNTIL_NONE) {
        if (strcmp(f[2], "-") != 0)
            return PATH_FAIL("%s: until none takes the target '-', not '%s'", where, f[2]);
    } else if (g->until == UNTIL_FAILURES) {
        long long v;
        if (dem_parse_int(f[2], DEM_NUL, &v) != DEM_NUM_OK || v < 1 || v > 2000000000)
            return PATH_FAIL("%s: bad failure count '%s' (an integer from 1 to 2000000000)", where, f[2]);
        g->target = (double)v;
        *start_known = 0;
    } else {
        double v;
        if (dem_parse_double(f[2], DEM_NUL, &v) != DEM_NUM_OK || !(v >= 0))
            return PATH_FAIL("%s: bad target stress '%s' (a number >= 0, compression positive)", where,
                     f[2]);
        g->target = v;
        if (*start_known)
            return stress_target(g, v, where, sa, sl, err, errlen);
    }
    return DEM_OK;
}

dem_status path_parse(stress_path *p, const char *text, const char *source, char *err,
                      size_t errlen)
{
    memset(p, 0, sizeof *p);
    snprintf(p->source, sizeof p->source, "%s", source);
    size_t cap = 0;
    char *buf = xmalloc(strlen(text) + 1);
    strcpy(buf, text);
    int have_header = 0, start_known = 1;
    double sa = 0, sl = 0; /* the stresses a stage starts from, while known */
    long line = 0, line_hold = 0;
    char where[600];
    dem_status st = DEM_OK;
    for (char *s = buf; s && *s && !st;) {
        char *nl = strchr(s, '\n');
        if (nl)
            *nl = 0;
        line++;
        snprintf(where, sizeof where, "%s:%ld", source, line);
        char *row = s;
        s = nl ? nl + 1 : NULL;
        size_t len = strlen(row);
        if (len && row[len - 1] == '\r')
            row[--len] = 0;
        if (row[0] == '#' || strspn(row, " \t") == len)
            continue;
        char *f[4];
        int nf = dem_split_tabs(row, f, 4);
        if (!have_header) {
            if (nf != 3 || strcmp(f[0], "kind") || strcmp(f[1], "until") || strcmp(f[2], "target"))
                st = PATH_FAIL("%s: expected the header line 'kind<TAB>until<TAB>target'", where);
            have_header = 1;
            continue;
        }
        if (nf != 3) {
            st = PATH_FAIL("%s: expected 3 tab-separated fields (kind, until, target), got %d", where, nf);
            break;
        }
        if (strcmp(f[0], "hold") == 0) {
            st = parse_hold(f, where, p, &line_hold, line, &sa, &sl, err, errlen);
            continue;
        }
        path_stage g;
        st = parse_stage(f, where, line, p, &start_known, &sa, &sl, &g, err, errlen);
        if (st)
            break;
        if (p->n == cap)
            p->stage = xrealloc(p->stage, (cap = 2 * cap + 4) * sizeof *p->stage);
        p->stage[p->n++] = g;
    }
    free(buf);
    if (!st && !have_header)
        st = PATH_FAIL("%s: empty path file (no header line 'kind<TAB>until<TAB>target')", source);
    else if (!st && p->n == 0)
        st = PATH_FAIL("%s: no stages after the header line", source);
    if (st)
        path_free(p);
    return st;
}

dem_status path_read(stress_path *p, const char *file, char *err, size_t errlen)
{
    memset(p, 0, sizeof *p);
    FILE *f = fopen(file, "rb");
    if (!f) {
        return PATH_FAIL("cannot open path file %s: %s", file, strerror(errno));
    }
    size_t n = 0, cap = 4096;
    char *text = xmalloc(cap);
    size_t got;
    while ((got = fread(text + n, 1, cap - n - 1, f)) > 0) {
        n += got;
        if (n + 1 == cap)
            text = xrealloc(text, cap *= 2);
    }
    int rerr = ferror(f);
    fclose(f);
    text[n] = 0;
    dem_status st;
    if (rerr)
        st = PATH_FAIL("error reading path file %s", file);
    else if (memchr(text, 0, n))
        st = PATH_FAIL("%s: not a text file (a NUL byte)", file);
    else
        st = path_parse(p, text, file, err, errlen);
    free(text);
    return st;
}

void path_free(stress_path *p)
{
    free(p->stage);
    p->stage = NULL;
    p->n = 0;
}
