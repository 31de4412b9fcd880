/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Which tool writes each section and what it is computed from
 * (docs/FORMAT.md, "Lineage"): a tool that rewrites a section drops the
 * sections and header keys computed from it (dem_drop_downstream), and a
 * reader refuses a stream whose sections' row counts show that they were
 * computed from another stream (dem_check_lineage).  Part of the stream
 * module (stream_internal.h). */
#include "stream.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "stream_internal.h"
#include "util.h"

/* ---- lineage ---------------------------------------------------------- */

/* Every section a tool writes, with the sections it is computed from
 * (docs/FORMAT.md).  Flow reads events for the grain fractures, frames and
 * displacements for the deformed conduits; bond_states, written with them,
 * goes with them. */
static const struct {
    const char *section, *tool, *from;
} lineage[] = {
    {"grains", "pack", ""},
    {"bonds", "cement", "grains"},
    {"springs", "assemble", "grains bonds"},
    {"skeleton", "assemble", "grains bonds"},
    {"pins", "assemble", "grains bonds"},
    {"events", "load-step", "grains bonds springs skeleton pins"},
    {"frames", "load-step", "grains bonds springs skeleton pins"},
    {"displacements", "load-step", "grains bonds springs skeleton pins"},
    {"bond_states", "load-step", "grains bonds springs skeleton pins"},
    {"stages", "load-step", "grains bonds springs skeleton pins"},
    {"pores", "flow", "grains bonds"},
    {"conduits", "flow", "grains bonds"},
    {"permeability", "flow", "grains bonds events frames displacements bond_states"},
    {"pressures", "flow", "grains bonds events frames displacements bond_states"},
};
#define NLINEAGE (sizeof lineage / sizeof lineage[0])

/* Header keys that describe a section (a key ending in '_' is a prefix):
 * dropped with it.  The material keys are what the springs and therefore
 * the events were computed with. */
static const struct {
    const char *key, *section;
} key_owner[] = {
    {"load_path", "events"},
    {"cement_ratio", "bonds"},       {"l_min", "bonds"},
    {"material_", "springs"},        {"loading", "springs"},
    {"loading_ratio", "springs"},    {"dof_count", "springs"},
    {"mechanism_tol", "springs"},
    {"loading_sides", "springs"},    {"loading_platen_friction", "springs"},
    {"dof_top", "springs"},          {"dof_right", "springs"},
    {"flow_radius_factor", "conduits"}, {"flow_length_factor", "conduits"},
    {"flow_direction", "permeability"}, {"flow_layer_thickness", "permeability"},
    {"flow_units", "permeability"},  {"flow_darcy_section", "permeability"},
};

static int word_in(const char *word, const char *list)
{
    size_t n = strlen(word);
    for (const char *p = list; (p = strstr(p, word)) != NULL; p += n)
        if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0'))
            return 1;
    return 0;
}

static const char *key_section(const char *key)
{
    for (size_t k = 0; k < sizeof key_owner / sizeof key_owner[0]; k++) {
        size_t n = strlen(key_owner[k].key);
        if (key_owner[k].key[n - 1] == '_' ? strncmp(key, key_owner[k].key, n) == 0
                                           : strcmp(key, key_owner[k].key) == 0)
            return key_owner[k].section;
    }
    return NULL;
}

size_t dem_drop_downstream(dem_stream *s, const char *tool, char *names, size_t len)
{
    /* changed: the sections rewritten now, then those dropped in turn */
    char changed[1024] = "";
    int stale[NLINEAGE] = {0};
    size_t dropped = 0;
    for (size_t k = 0; k < NLINEAGE; k++)
        if (strcmp(lineage[k].tool, tool) == 0) {
            strcat(changed, " ");
            strcat(changed, lineage[k].section);
        }
    if (names && len)
        names[0] = '\0';
    for (int again = 1; again;) {
        again = 0;
        for (size_t k = 0; k < NLINEAGE; k++) {
            if (stale[k] || strcmp(lineage[k].tool, tool) == 0 || !dem_find(s, lineage[k].section))
                continue;
            for (const char *p = lineage[k].from; *p;) {
                char w[32];
                size_t n = strcspn(p, " ");
                snprintf(w, sizeof w, "%.*s", (int)n, p);
                if (word_in(w, changed)) {
                    stale[k] = again = 1;
                    strcat(changed, " ");
                    strcat(changed, lineage[k].section);
                    break;
                }
                p += n;
                p += *p == ' ';
            }
        }
    }
    for (size_t k = 0; k < NLINEAGE; k++) {
        if (!stale[k])
            continue;
        dem_remove_section(s, lineage[k].section);
        if (names && len) {
            size_t u = strlen(names);
            snprintf(names + u, len - u, "%s%s", u ? "," : "", lineage[k].section);
        }
        dropped++;
    }
    /* the header keys of what is gone (history lines stay: provenance) */
    size_t o = 0;
    for (size_t i = 0; i < s->nkv; i++) {
        const char *sec = key_section(s->kv[i].key);
        int gone = 0;
        for (size_t k = 0; sec && k < NLINEAGE; k++)
            if (stale[k] && strcmp(lineage[k].section, sec) == 0)
                gone = 1;
        if (gone) {
            free(s->kv[i].key);
            free(s->kv[i].value);
        } else {
            s->kv[o++] = s->kv[i];
        }
    }
    s->nkv = o;
    return dropped;
}

static const char *writer_of(const char *section)
{
    for (size_t k = 0; k < NLINEAGE; k++)
        if (strcmp(lineage[k].section, section) == 0)
            return lineage[k].tool;
    return "its tool";
}

static dem_status lineage_error(const dem_stream *s, const dem_section *sec, size_t want,
                                const char *rel, const char *what, char *err, size_t errlen)
{
    char where[512];
    if (sec->nrow > 0)
        dem_where(sec, 0, where, sizeof where); /* the first row: file:line or byte */
    else
        snprintf(where, sizeof where, "%s", stream_source(s));
    snprintf(err, errlen,
             "%s: section '%s' has %zu rows, %s %zu (%s): it was computed from another "
             "stream (rerun %s on this one)",
             where, sec->name, sec->nrow, rel, want, what, writer_of(sec->name));
    return DEM_EDATA;
}

dem_status dem_check_lineage(const dem_stream *s, char *err, size_t errlen)
{
    const dem_section *grains = dem_find(s, "grains"), *bonds = dem_find(s, "bonds"),
                      *frames = dem_find(s, "frames"), *pores = dem_find(s, "pores"), *x;
    char what[160];
    size_t nf = frames ? frames->nrow : 1;
    if (bonds && (x = dem_find(s, "springs")) && x->nrow != bonds->nrow)
        return lineage_error(s, x, bonds->nrow, "expected", "one per bond", err, errlen);
    if (grains && (x = dem_find(s, "skeleton")) && x->nrow != grains->nrow)
        return lineage_error(s, x, grains->nrow, "expected", "one per grain", err, errlen);
    if (grains && frames && (x = dem_find(s, "displacements")) &&
        x->nrow != frames->nrow * grains->nrow) {
        /* name the first frame that is short, as flow does, when the ids allow */
        int cf = dem_col(frames, "frame"), cd = dem_col(x, "frame");
        size_t first = SIZE_MAX, got = 0;
        if (cf >= 0 && cd >= 0 && frames->type[cf] == 'i' && x->type[cd] == 'i') {
            size_t *count = xcalloc(frames->nrow ? frames->nrow : 1, sizeof *count);
            for (size_t r = 0; r < x->nrow; r++) {
                int64_t f = DEM_I(x, r, cd);
                if (f >= 0 && (uint64_t)f < frames->nrow)
                    count[f]++;
            }
            for (size_t r = 0; r < frames->nrow && first == SIZE_MAX; r++) {
                int64_t f = DEM_I(frames, r, cf);
                if (f >= 0 && (uint64_t)f < frames->nrow && count[f] != grains->nrow)
                    first = (size_t)f, got = count[f];
            }
            free(count);
        }
        if (first != SIZE_MAX && got == 0)
            snprintf(what, sizeof what, "%zu frames x %zu grains; frame %zu has no displacements",
                     frames->nrow, grains->nrow, first);
        else if (first != SIZE_MAX)
            snprintf(what, sizeof what, "%zu frames x %zu grains; frame %zu has %zu", frames->nrow,
                     grains->nrow, first, got);
        else
            snprintf(what, sizeof what, "%zu frames x %zu grains", frames->nrow, grains->nrow);
        return lineage_error(s, x, frames->nrow * grains->nrow, "expected", what, err, errlen);
    }
    if (bonds && frames && (x = dem_find(s, "bond_states")) &&
        x->nrow != frames->nrow * bonds->nrow) {
        snprintf(what, sizeof what, "%zu frames x %zu bonds", frames->nrow, bonds->nrow);
        return lineage_error(s, x, frames->nrow * bonds->nrow, "expected", what, err, errlen);
    }
    int cb;
    if (bonds && (x = dem_find(s, "conduits")) && (cb = dem_col(x, "bond")) >= 0 &&
        x->type[cb] == 'i')
        for (size_t r = 0; r < x->nrow; r++)
            if (DEM_I(x, r, cb) < 0 || (uint64_t)DEM_I(x, r, cb) >= bonds->nrow) {
                char where[512];
                dem_where(x, r, where, sizeof where);
                snprintf(err, errlen,
                         "%s: conduit %zu crosses bond %lld, but there are %zu bonds: it was "
                         "computed from another stream (rerun flow on this one)",
                         where, r, (long long)DEM_I(x, r, cb), bonds->nrow);
                return DEM_EDATA;
            }
    if ((x = dem_find(s, "permeability")) && x->nrow > nf)
        return lineage_error(s, x, nf, "more than the",
                             frames ? "frames, at most one row each"
                                    : "frame of a stream without frames",
                             err, errlen);
    if (pores && (x = dem_find(s, "pressures")) && x->nrow != nf * pores->nrow) {
        snprintf(what, sizeof what, "%zu frames x %zu pores", nf, pores->nrow);
        return lineage_error(s, x, nf * pores->nrow, "expected", what, err, errlen);
    }
    return DEM_OK;
}
