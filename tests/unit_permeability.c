/* SPDX-License-Identifier: GPL-2.0-or-later */
/* lib/permeability.h, the flow tool's driver as a library: it returns a
 * status and counts what went wrong in single frames in its stats instead
 * of printing (nothing reaches stderr), and permeability_warning words the
 * counts for the tool.  Four grains in a square (one pore), frame 1 with
 * the platens passed through each other (a collapsed specimen). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "permeability.h"
#include "records.h"
#include "unit.h"
#include "util.h"

static void square(dem_stream *s)
{
    dem_stream_init(s);
    s->source = xstrdup("square");
    dem_set(s, "box_width", "2");
    dem_set(s, "box_height", "2");
    dem_section *g = dem_new_section(s, "grains", "id:i x:f y:f r:f", 4);
    const double xy[4][2] = {{0.5, 0.5}, {1.5, 0.5}, {1.5, 1.5}, {0.5, 1.5}};
    for (size_t k = 0; k < 4; k++) {
        DEM_I(g, k, 0) = (int64_t)k;
        DEM_F(g, k, 1) = xy[k][0];
        DEM_F(g, k, 2) = xy[k][1];
        DEM_F(g, k, 3) = 0.2;
    }
    dem_section *b = dem_new_section(s, "bonds", "id:i a:i b:i width:f length:f gap:f", 4);
    const int64_t ab[4][2] = {{0, 1}, {1, 2}, {2, 3}, {0, 3}};
    for (size_t k = 0; k < 4; k++) {
        DEM_I(b, k, 0) = (int64_t)k;
        DEM_I(b, k, 1) = ab[k][0];
        DEM_I(b, k, 2) = ab[k][1];
        DEM_F(b, k, 3) = 0.1;
        DEM_F(b, k, 4) = 0.6;
        DEM_F(b, k, 5) = 0.6;
    }
    dem_section *fr = records_new_frames(s, 2);
    const frame_record f0 = {.event = 0}, f1 = {.event = 0, .u_top = -3};
    records_put_frame(fr, 0, &f0);
    records_put_frame(fr, 1, &f1);
    dem_section *d = records_new_displacements(s, 4);
    for (int64_t k = 0; k < 4; k++)
        records_put_displacement(d, (size_t)k, 1, k, 0, 0, 0);
}

/* Which load-step made the frames: the last load-step history line, its
 * last --geometry (separate value or =value); other tools' lines do not
 * count. */
static void test_geometry_marker(void)
{
    static const struct {
        const char *lines[3];
        int want;
    } cases[] = {
        {{"pack 0.1.0 --seed 1", NULL, NULL}, 0},
        {{"load-step 0.1.0 --until-post-peak 0.5", NULL, NULL}, 0},
        {{"load-step 0.1.0 --geometry updated --control displacement", NULL, NULL}, 1},
        {{"load-step 0.1.0 --geometry=updated", NULL, NULL}, 1},
        {{"load-step 0.1.0 --geometry updated --geometry frozen", NULL, NULL}, 0},
        {{"load-step 0.1.0 --geometry=frozen --geometry=updated", NULL, NULL}, 1},
        {{"load-step 0.1.0 --geometry updated", "load-step 0.1.0 --until-strain 0.01", NULL}, 0},
        {{"load-step 0.1.0 --geometry updated", "flow 0.1.0 --geometry frozen", NULL}, 1},
        {{"load-step 0.1.0 --geometry-tol 0.1 updated", NULL, NULL}, 0},
        {{"load-step 0.1.0 --geometry updatedx", NULL, NULL}, 0},
    };
    int ok = 1;
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        dem_stream s;
        dem_stream_init(&s);
        for (int j = 0; j < 3 && cases[k].lines[j]; j++) {
            /* a history line as dem_add_history writes it: "TOOL VERSION ARGS" */
            const char *line = cases[k].lines[j];
            const char *sp = strchr(line, ' ');
            char tool[32];
            snprintf(tool, sizeof tool, "%.*s", (int)(sp - line), line);
            char *rest = xstrdup(sp + 1 + strcspn(sp + 1, " ") + 1);
            char *av[16] = {tool};
            int ac = 1;
            for (char *w = strtok(rest, " "); w && ac < 16; w = strtok(NULL, " "))
                av[ac++] = w;
            dem_add_history(&s, tool, ac, av);
            free(rest);
        }
        int got = permeability_geometry_updated(&s);
        if (got != cases[k].want) {
            ok = 0;
            printf("# case %zu: got %d, want %d\n", k, got, cases[k].want);
        }
        dem_stream_free(&s);
    }
    CHECK(ok, "the frames' geometry from the last load-step's --geometry (%zu cases)",
          sizeof cases / sizeof cases[0]);
}

int main(void)
{
    test_geometry_marker();
    dem_stream s;
    square(&s);
    permeability_options o;
    permeability_options_defaults(&o);
    permeability_stats st;
    char err[512] = "";
    fflush(stderr);
    FILE *cap = tmpfile();
    int saved = dup(2);
    dup2(fileno(cap), 2);
    dem_status rc = permeability_stream(&s, &o, &st, err, sizeof err);
    fflush(stderr);
    dup2(saved, 2);
    close(saved);
    long printed = ftell(cap) >= 0 ? (fseek(cap, 0, SEEK_END), ftell(cap)) : -1;
    fclose(cap);
    CHECK(rc == DEM_OK, "a collapsed frame is not an error (%s)", err);
    CHECK(printed == 0, "the library printed nothing on stderr (%ld bytes)", printed);
    CHECK(st.frames == 2 && st.collapsed_frames == 1 && st.collapsed_first == 1,
          "counted: 1 collapsed frame, frame 1 (got %zu, first %zu)", st.collapsed_frames,
          st.collapsed_first);
    CHECK(st.kyy > 0 && st.kxx > 0, "frame 0 has a permeability (k_yy %g, k_xx %g)", st.kyy,
          st.kxx);
    char msg[512] = "";
    CHECK(permeability_warning(&st, &o, 0, msg, sizeof msg) == 1 &&
              strstr(msg, "frame 1: deformed box 2 x -1 is not positive"),
          "warning 0 words it: '%s'", msg);
    CHECK(permeability_warning(&st, &o, 1, msg, sizeof msg) == 0, "and there is no other");
    dem_section *pm = dem_find(&s, "permeability");
    CHECK(pm && pm->nrow == 1, "the collapsed frame has no permeability row");
    dem_stream_free(&s);
    UNIT_DONE();
}
