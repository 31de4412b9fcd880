/* SPDX-License-Identifier: GPL-2.0-or-later */
/* lib/records.h: load-step's records written by the typed writers read
 * back by the typed readers unchanged, one rule for each bad record (the
 * same message whichever tool reads it), and the two derived views: the
 * grain fractures in event order and the event that first broke each bond. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "records.h"
#include "unit.h"
#include "util.h"

/* 3 grains, 2 bonds (0-1, 1-2); 3 events: bond 0 shear (1), grain 2
 * fractures (2), bond 0 tensile (3); frames 0 (event 0) and 1 (event 3). */
static void build(dem_stream *s)
{
    dem_stream_init(s);
    s->source = xstrdup("mem");
    dem_section *se = records_new_events(s, 3);
    const event_record ev[3] = {
        {.event = 1, .load_factor = 0.5, .element = 0, .mode = MODE_SHEAR, .angle = 10},
        {.event = 2, .load_factor = 0.75, .element = 2, .mode = MODE_GRAIN, .angle = 90},
        {.event = 3, .load_factor = 0.25, .element = 0, .mode = MODE_TENSILE, .angle = 170.5}};
    for (size_t i = 0; i < 3; i++)
        records_put_event(se, i, &ev[i]);
    dem_section *sf = records_new_frames(s, 2);
    const frame_record fr[2] = {{.event = 0}, {.event = 3, .load_factor = 0.25, .u_top = -0.125}};
    records_put_frame(sf, 0, &fr[0]);
    records_put_frame(sf, 1, &fr[1]);
    dem_section *sd = records_new_displacements(s, 3);
    for (int64_t g = 0; g < 3; g++)
        records_put_displacement(sd, (size_t)g, 1, g, 0.5 * (double)g, -0.25, 1e-3);
    dem_section *sb = records_new_bond_states(s, 4);
    records_put_bond_state(sb, 0, 0, 0, BOND_INTACT);
    records_put_bond_state(sb, 1, 0, 1, BOND_INTACT);
    records_put_bond_state(sb, 2, 1, 0, BOND_TENSILE);
    records_put_bond_state(sb, 3, 1, 1, BOND_BROKEN);
}

/* The status of the first reader that fails, DEM_OK if none. */
static dem_status read_all(const dem_stream *s, event_records *ev, frame_records *fr,
                           displacement_records *dp, bond_state_records *bs, char *err,
                           size_t len)
{
    memset(fr, 0, sizeof *fr);
    memset(dp, 0, sizeof *dp);
    memset(bs, 0, sizeof *bs);
    dem_status st;
    if ((st = records_read_events(s, 3, 2, 1, ev, err, len)) ||
        (st = records_read_frames(s, ev, fr, err, len)) ||
        (st = records_read_displacements(s, fr, 3, 1, dp, err, len)))
        return st;
    return records_read_bond_states(s, fr, 2, bs, err, len);
}

static void free_all(event_records *ev, frame_records *fr, displacement_records *dp,
                     bond_state_records *bs)
{
    event_records_free(ev);
    frame_records_free(fr);
    displacement_records_free(dp);
    bond_state_records_free(bs);
}

/* The message of reading s after edit(s), or "" when it reads. */
static void expect_error(const char *what, void (*edit)(dem_stream *), const char *want)
{
    dem_stream s;
    build(&s);
    edit(&s);
    event_records ev;
    frame_records fr;
    displacement_records dp;
    bond_state_records bs;
    char err[512] = "";
    int rc = read_all(&s, &ev, &fr, &dp, &bs, err, sizeof err);
    CHECK(rc == DEM_EDATA && strstr(err, want), "%s: rejected (DEM_EDATA, got %d) with '%s' "
          "(got '%s')", what, rc, want, err);
    free_all(&ev, &fr, &dp, &bs);
    dem_stream_free(&s);
}

static void frame_gap(dem_stream *s) { DEM_I(dem_find(s, "frames"), 1, 0) = 2; }
static void frame0_event(dem_stream *s) { DEM_I(dem_find(s, "frames"), 0, 1) = 1; }
static void frame_event_missing(dem_stream *s) { DEM_I(dem_find(s, "frames"), 1, 1) = 9; }
static void event_order(dem_stream *s) { DEM_I(dem_find(s, "events"), 2, 0) = 2; }
static void event_mode(dem_stream *s) { DEM_I(dem_find(s, "events"), 0, 8) = 9; }
static void event_stability_grain(dem_stream *s)
{
    DEM_I(dem_find(s, "events"), 0, 8) = MODE_STABILITY;
    DEM_I(dem_find(s, "events"), 0, 7) = 3;
}
static void event_grain(dem_stream *s) { DEM_I(dem_find(s, "events"), 1, 7) = 3; }
static void disp_twice(dem_stream *s) { DEM_I(dem_find(s, "displacements"), 2, 1) = 1; }
static void disp_grain(dem_stream *s) { DEM_I(dem_find(s, "displacements"), 2, 1) = 7; }
static void state_unknown(dem_stream *s) { DEM_I(dem_find(s, "bond_states"), 3, 2) = 10; }
static void state_twice(dem_stream *s) { DEM_I(dem_find(s, "bond_states"), 3, 1) = 0; }
static void no_displacements(dem_stream *s) { dem_remove_section(s, "displacements"); }

/* bond_states with kn, ks (load-step --frame-bonds stiffness): the states
 * of build(), kn = 100 f + 10 k + 0.5, ks = kn / 4 (nrow rows). */
static void stiffness_rows(dem_stream *s, size_t nrow)
{
    dem_remove_section(s, "bond_states");
    dem_section *sb = records_new_bond_stiffness(s, nrow);
    const int state[4] = {BOND_INTACT, BOND_INTACT, BOND_TENSILE, BOND_BROKEN};
    for (size_t r = 0; r < nrow; r++) {
        double kn = 100.0 * (double)(r / 2) + 10.0 * (double)(r % 2) + 0.5;
        records_put_bond_state(sb, r, (int64_t)(r / 2), (int64_t)(r % 2), state[r]);
        records_put_bond_stiffness(sb, r, kn, kn / 4);
    }
}
static void stiffness(dem_stream *s) { stiffness_rows(s, 4); }
static void stiffness_short(dem_stream *s) { stiffness_rows(s, 3); }
static void stiffness_negative(dem_stream *s)
{
    stiffness(s);
    DEM_F(dem_find(s, "bond_states"), 3, 3) = -1;
}
static void stiffness_nan(dem_stream *s)
{
    stiffness(s);
    DEM_F(dem_find(s, "bond_states"), 2, 4) = NAN;
}
static void stiffness_no_ks(dem_stream *s)
{
    dem_remove_section(s, "bond_states");
    dem_section *sb = dem_new_section(s, "bond_states", "frame:i bond:i state:i kn:f", 4);
    for (size_t r = 0; r < 4; r++) {
        records_put_bond_state(sb, r, (int64_t)(r / 2), (int64_t)(r % 2), BOND_INTACT);
        DEM_F(sb, r, 3) = 1;
    }
}

int main(void)
{
    dem_stream s;
    build(&s);
    event_records ev;
    frame_records fr;
    displacement_records dp;
    bond_state_records bs;
    char err[512] = "";
    int rc = read_all(&s, &ev, &fr, &dp, &bs, err, sizeof err);
    CHECK(rc == 0, "written records read back (%s)", err);
    if (rc == 0) {
        CHECK(ev.n == 3 && ev.row[2].event == 3 && ev.row[2].mode == MODE_TENSILE &&
                  ev.row[2].angle == 170.5 && ev.row[1].element == 2,
              "events: every field as written");
        CHECK(fr.n == 2 && fr.row[1].event == 3 && fr.row[1].u_top == -0.125,
              "frames: every field as written");
        double ux[3] = {9, 9, 9}, uy[3], rot[3];
        CHECK(records_frame_displacements(&dp, 0, ux, uy, rot) == 0 && ux[0] == 9,
              "frame 0 may leave its zero displacements out (grains left as they are)");
        CHECK(records_frame_displacements(&dp, 1, ux, uy, rot) == 3 && ux[2] == 1 &&
                  uy[1] == -0.25 && rot[0] == 1e-3,
              "frame 1: the displacements of every grain");
        CHECK(bs.state && bs.state[1 * 2 + 0] == BOND_TENSILE &&
                  bs.state[1 * 2 + 1] == BOND_BROKEN && bs.state[0] == BOND_INTACT,
              "bond_states: the state of every bond in every frame");
        int64_t *fe, *fg;
        size_t nf = records_grain_fractures(&ev, &fe, &fg);
        CHECK(nf == 1 && fe[0] == 2 && fg[0] == 2, "one grain fracture: event 2, grain 2");
        free(fe);
        free(fg);
        const int64_t a[2] = {0, 1}, b[2] = {1, 2};
        int64_t first[2];
        int mode[2];
        records_bond_failures(&ev, a, b, 2, 3, first, mode);
        CHECK(first[0] == 1 && mode[0] == MODE_TENSILE,
              "bond 0: first broken at event 1 (shear), reported with its later mode tensile "
              "(got %lld, %d)", (long long)first[0], mode[0]);
        CHECK(first[1] == 2 && mode[1] == MODE_GRAIN,
              "bond 1: broken by the fracture of grain 2 at event 2 (got %lld, %d)",
              (long long)first[1], mode[1]);
    }
    free_all(&ev, &fr, &dp, &bs);
    dem_stream_free(&s);

    /* kn, ks: absent without the columns; with them, every value as put,
     * through the text and the binary encoding (exact) */
    build(&s);
    rc = read_all(&s, &ev, &fr, &dp, &bs, err, sizeof err);
    CHECK(rc == 0 && bs.state && !bs.kn && !bs.ks, "bond_states without kn, ks: kn, ks NULL");
    free_all(&ev, &fr, &dp, &bs);
    stiffness(&s);
    for (int enc = 0; enc < 3; enc++) { /* in memory, text, binary */
        dem_stream t;
        dem_stream *in = &s;
        char *buf = NULL;
        size_t len = 0;
        if (enc > 0) {
            FILE *f = open_memstream(&buf, &len);
            dem_write(&s, f, enc == 1 ? DEM_TEXT : DEM_BINARY);
            fclose(f);
            f = fmemopen(buf, len, "r");
            dem_stream_init(&t);
            CHECK(dem_read_file(&t, f, "mem", err, sizeof err) == 0, "stream read back (%s)", err);
            fclose(f);
            in = &t;
        }
        rc = read_all(in, &ev, &fr, &dp, &bs, err, sizeof err);
        int same = rc == 0 && bs.kn && bs.ks && bs.state[3] == BOND_BROKEN;
        for (size_t r = 0; same && r < 4; r++) {
            double kn = 100.0 * (double)(r / 2) + 10.0 * (double)(r % 2) + 0.5;
            same = bs.kn[r] == kn && bs.ks[r] == kn / 4;
        }
        CHECK(same, "bond_states kn, ks (%s): every value as put, frame-major (%s)",
              enc == 0 ? "in memory" : enc == 1 ? "text" : "binary", err);
        free_all(&ev, &fr, &dp, &bs);
        if (enc > 0) {
            dem_stream_free(&t);
            free(buf);
        }
    }
    dem_stream_free(&s);

    expect_error("frame ids with a gap", frame_gap, "frames are numbered 0..n-1");
    expect_error("frame 0 not at event 0", frame0_event, "has event 1, not 0");
    expect_error("a frame naming a missing event", frame_event_missing,
                 "frame 1 names event 9, which is not in the events section");
    expect_error("events out of order", event_order, "event numbers must increase: 2 after 2");
    expect_error("unknown failure mode", event_mode, "unknown failure mode 9");
    expect_error("stability event at a missing grain", event_stability_grain,
                 "stability event at grain 3, but grains are -1..2");
    expect_error("fracture of a missing grain", event_grain,
                 "grain fracture of grain 3, but grains are 0..2");
    expect_error("a grain twice in a frame", disp_twice, "second displacement of grain 1 in frame 1");
    expect_error("displacement of a missing grain", disp_grain,
                 "displacement of grain 7, but grains are 0..2");
    expect_error("unknown bond state", state_unknown, "unknown bond state 10");
    expect_error("a bond twice in a frame", state_twice, "second state of bond 0 in frame 1");
    expect_error("kn, ks with a row short", stiffness_short,
                 "mem: section bond_states row 0: section 'bond_states' has 3 rows, not one per "
                 "frame and bond (2 x 2)");
    expect_error("a negative kn", stiffness_negative,
                 "bond 1 in frame 1: stiffness kn = -1 (finite and >= 0 expected)");
    expect_error("a NaN ks", stiffness_nan,
                 "bond 0 in frame 1: stiffness ks = nan (finite and >= 0 expected)");
    expect_error("kn without ks", stiffness_no_ks, "section 'bond_states' has no column 'ks'");
    expect_error("frames without displacements", no_displacements,
                 "missing section 'displacements'");
    UNIT_DONE();
}
