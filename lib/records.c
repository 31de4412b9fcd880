/* SPDX-License-Identifier: GPL-2.0-or-later */
/* load-step's records: the one column layout, writer and reader of the
 * events, frames, displacements and bond_states sections (records.h). */
#include "records.h"

#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "util.h"

#define EVENT_COLUMNS                                                                          \
    "event:i load_factor:f axial_stress:f lateral_stress:f axial_strain:f lateral_strain:f "   \
    "volumetric_strain:f element:i mode:i x:f y:f angle:f"
#define FRAME_COLUMNS                                                                          \
    "frame:i event:i load_factor:f axial_strain:f u_bottom:f u_top:f u_left:f u_right:f"
#define DISPLACEMENT_COLUMNS "frame:i grain:i ux:f uy:f rot:f"
#define BOND_STATE_COLUMNS "frame:i bond:i state:i"
#define BOND_STIFFNESS_COLUMNS "kn:f ks:f" /* after BOND_STATE_COLUMNS */

/* dem_row_error's "file:line: what" in err, and the status DEM_EDATA. */
#define records_error(...) (dem_row_error(__VA_ARGS__), DEM_EDATA)

static const char *source_of(const dem_stream *s) { return s->source ? s->source : "stream"; }

dem_status records_need_cols(const dem_section *sec, const char *spec, int *col, char *err,
                             size_t errlen)
{
    char buf[512];
    snprintf(buf, sizeof buf, "%s", spec);
    char *save = NULL;
    int k = 0;
    for (char *t = strtok_r(buf, " ", &save); t && k < 16; t = strtok_r(NULL, " ", &save)) {
        char *colon = strchr(t, ':');
        *colon = '\0';
        col[k] = dem_need_col(sec, t, colon[1], err, errlen);
        if (col[k] < 0)
            return DEM_EDATA;
        k++;
    }
    return DEM_OK;
}

/* ------------------------------------------------------------------ events */

dem_section *records_new_events(dem_stream *out, size_t n)
{
    return dem_new_section(out, "events", EVENT_COLUMNS, n);
}

void records_put_event(dem_section *sec, size_t i, const event_record *r)
{
    DEM_I(sec, i, 0) = r->event;
    DEM_F(sec, i, 1) = r->load_factor;
    DEM_F(sec, i, 2) = r->axial_stress;
    DEM_F(sec, i, 3) = r->lateral_stress;
    DEM_F(sec, i, 4) = r->axial_strain;
    DEM_F(sec, i, 5) = r->lateral_strain;
    DEM_F(sec, i, 6) = r->volumetric_strain;
    DEM_I(sec, i, 7) = r->element;
    DEM_I(sec, i, 8) = r->mode;
    DEM_F(sec, i, 9) = r->x;
    DEM_F(sec, i, 10) = r->y;
    DEM_F(sec, i, 11) = r->angle;
}

dem_status records_read_events(const dem_stream *s, size_t ngrain, size_t nbond, int required,
                               event_records *ev, char *err, size_t errlen)
{
    memset(ev, 0, sizeof *ev);
    const dem_section *sec = required ? dem_require(s, "events", err, errlen)
                                      : dem_find(s, "events");
    if (!sec)
        return required ? DEM_EDATA : DEM_OK;
    int c[12];
    if (records_need_cols(sec, EVENT_COLUMNS, c, err, errlen) != 0)
        return DEM_EDATA;
    size_t n = sec->nrow;
    ev->sec = sec;
    ev->row = xcalloc(n ? n : 1, sizeof *ev->row);
    const char *ld = dem_get(s, "loading");
    int held = ld && strcmp(ld, "confined") == 0; /* an affine load: F_c + lambda F */
    for (size_t r = 0; r < n; r++) {
        event_record *e = ev->row + r;
        e->event = DEM_I(sec, r, c[0]);
        e->load_factor = DEM_F(sec, r, c[1]);
        e->axial_stress = DEM_F(sec, r, c[2]);
        e->lateral_stress = DEM_F(sec, r, c[3]);
        e->axial_strain = DEM_F(sec, r, c[4]);
        e->lateral_strain = DEM_F(sec, r, c[5]);
        e->volumetric_strain = DEM_F(sec, r, c[6]);
        e->element = DEM_I(sec, r, c[7]);
        int64_t mode = DEM_I(sec, r, c[8]);
        e->x = DEM_F(sec, r, c[9]);
        e->y = DEM_F(sec, r, c[10]);
        e->angle = DEM_F(sec, r, c[11]);
        int64_t el = e->element;
        if (r == 0 && e->event < 1)
            return records_error(err, errlen, sec, r,
                                 "event number %" PRId64 " (events count from 1)", e->event);
        if (r > 0 && e->event <= ev->row[r - 1].event)
            return records_error(err, errlen, sec, r,
                                 "event numbers must increase: %" PRId64 " after %" PRId64,
                                 e->event, ev->row[r - 1].event);
        if (mode < MODE_TENSILE || mode > MODE_INSTABILITY)
            return records_error(err, errlen, sec, r,
                                 "unknown failure mode %" PRId64
                                 " (1 tensile, 2 shear, 3 grain, 4 stability, 5 contact, "
                                 "6 instability)",
                                 mode);
        e->mode = (int)mode;
        /* loss of stability: no crack; the buckling mode's largest-amplitude grain or -1 */
        if ((mode == MODE_STABILITY || mode == MODE_INSTABILITY) && (el < -1 || el >= (int64_t)ngrain))
            return records_error(err, errlen, sec, r,
                                 "stability event at grain %" PRId64 ", but grains are -1..%zu",
                                 el, ngrain ? ngrain - 1 : 0);
        if (mode == MODE_GRAIN && (el < 0 || (uint64_t)el >= ngrain))
            return records_error(err, errlen, sec, r,
                                 "grain fracture of grain %" PRId64 ", but grains are 0..%zu", el,
                                 ngrain ? ngrain - 1 : 0);
        if (mode != MODE_GRAIN && mode != MODE_STABILITY && mode != MODE_INSTABILITY && (el < 0 || (uint64_t)el >= nbond))
            return records_error(err, errlen, sec, r,
                                 "%s failure of bond %" PRId64 ", but bonds are 0..%zu",
                                 bond_mode_name((int)mode), el, nbond ? nbond - 1 : 0);
        if (!(e->angle >= 0 && e->angle < 180))
            return records_error(err, errlen, sec, r, "crack angle %g outside [0, 180) degrees",
                                 e->angle);
        /* confined: lambda is the axial force over the held confinement's, and
         * under displacement control past a peak the axial stress can fall
         * below the confinement (lambda < 0); proportional loads start at 0 */
        if (e->load_factor < 0 && !held)
            return records_error(err, errlen, sec, r, "negative load factor %g", e->load_factor);
    }
    ev->n = n;
    return DEM_OK;
}

void event_records_free(event_records *ev)
{
    free(ev->row);
    memset(ev, 0, sizeof *ev);
}

size_t records_grain_fractures(const event_records *ev, int64_t **event, int64_t **grain)
{
    size_t n = 0;
    for (size_t i = 0; i < ev->n; i++)
        n += ev->row[i].mode == MODE_GRAIN;
    *event = xmalloc_array(n, sizeof **event);
    *grain = xmalloc_array(n, sizeof **grain);
    n = 0;
    for (size_t i = 0; i < ev->n; i++)
        if (ev->row[i].mode == MODE_GRAIN) {
            (*event)[n] = ev->row[i].event;
            (*grain)[n] = ev->row[i].element;
            n++;
        }
    return n;
}

void records_bond_failures(const event_records *ev, const int64_t *bond_a, const int64_t *bond_b,
                           size_t nbond, size_t ngrain, int64_t *ev_of, int *mode)
{
    for (size_t k = 0; k < nbond; k++) {
        ev_of[k] = 0;
        mode[k] = 0;
    }
    int64_t *grain_ev = xcalloc(ngrain ? ngrain : 1, sizeof *grain_ev);
    for (size_t i = 0; i < ev->n; i++) {
        const event_record *e = ev->row + i;
        if (!bond_mode_is_crack(e->mode)) /* contact or stability: not a failure */
            continue;
        if (e->mode == MODE_GRAIN) {
            if (!grain_ev[e->element])
                grain_ev[e->element] = e->event;
        } else if (!ev_of[e->element] || mode[e->element] == MODE_SHEAR) {
            /* a shear-failed bond may later fail in tension: keep the first
             * event, but report the final mode */
            if (!ev_of[e->element])
                ev_of[e->element] = e->event;
            mode[e->element] = e->mode;
        }
    }
    for (size_t k = 0; k < nbond; k++) {
        int64_t ga = grain_ev[bond_a[k]], gb = bond_b[k] >= 0 ? grain_ev[bond_b[k]] : 0;
        int64_t g = ga && gb ? (ga < gb ? ga : gb) : ga ? ga : gb;
        if (g && (!ev_of[k] || g < ev_of[k])) {
            ev_of[k] = g;
            mode[k] = MODE_GRAIN;
        }
    }
    free(grain_ev);
}

/* ------------------------------------------------------------------ frames */

dem_section *records_new_frames(dem_stream *out, size_t n)
{
    return dem_new_section(out, "frames", FRAME_COLUMNS, n);
}

void records_put_frame(dem_section *sec, size_t i, const frame_record *r)
{
    DEM_I(sec, i, 0) = (int64_t)i;
    DEM_I(sec, i, 1) = r->event;
    DEM_F(sec, i, 2) = r->load_factor;
    DEM_F(sec, i, 3) = r->axial_strain;
    DEM_F(sec, i, 4) = r->u_bottom;
    DEM_F(sec, i, 5) = r->u_top;
    DEM_F(sec, i, 6) = r->u_left;
    DEM_F(sec, i, 7) = r->u_right;
}

/* Is event number e a row of ev (event numbers increase)? */
static int has_event(const event_records *ev, int64_t e)
{
    size_t lo = 0, hi = ev->n;
    while (lo < hi) {
        size_t mid = (lo + hi) / 2;
        if (ev->row[mid].event < e)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo < ev->n && ev->row[lo].event == e;
}

dem_status records_read_frames(const dem_stream *s, const event_records *ev, frame_records *fr,
                               char *err, size_t errlen)
{
    memset(fr, 0, sizeof *fr);
    const dem_section *sec = dem_find(s, "frames");
    if (!sec)
        return DEM_OK;
    int c[8];
    if (records_need_cols(sec, FRAME_COLUMNS, c, err, errlen) != 0)
        return DEM_EDATA;
    size_t n = sec->nrow;
    if (n == 0) {
        snprintf(err, errlen,
                 "%s: section 'frames' has no rows (frame 0, the undeformed state, is required)",
                 source_of(s));
        return DEM_EDATA;
    }
    fr->row = xcalloc(n, sizeof *fr->row);
    fr->sec = sec;
    for (size_t k = 0; k < n; k++) {
        frame_record *f = fr->row + k;
        int64_t id = DEM_I(sec, k, c[0]);
        f->event = DEM_I(sec, k, c[1]);
        f->load_factor = DEM_F(sec, k, c[2]);
        f->axial_strain = DEM_F(sec, k, c[3]);
        f->u_bottom = DEM_F(sec, k, c[4]);
        f->u_top = DEM_F(sec, k, c[5]);
        f->u_left = DEM_F(sec, k, c[6]);
        f->u_right = DEM_F(sec, k, c[7]);
        if (id != (int64_t)k)
            return records_error(err, errlen, sec, k,
                                 "frame %" PRId64 " out of order: frames are numbered 0..n-1 in "
                                 "order (expected %zu)",
                                 id, k);
        if (k == 0 && f->event != 0)
            return records_error(err, errlen, sec, 0,
                                 "frame 0 (the undeformed state) has event %" PRId64 ", not 0",
                                 f->event);
        if (k > 0 && f->event < fr->row[k - 1].event)
            return records_error(err, errlen, sec, k,
                                 "frame events must not decrease: %" PRId64 " after %" PRId64,
                                 f->event, fr->row[k - 1].event);
        if (ev && f->event != 0 && !has_event(ev, f->event))
            return records_error(err, errlen, sec, k,
                                 "frame %zu names event %" PRId64
                                 ", which is not in the events section",
                                 k, f->event);
    }
    fr->n = n;
    return DEM_OK;
}

void frame_records_free(frame_records *fr)
{
    free(fr->row);
    memset(fr, 0, sizeof *fr);
}

/* ----------------------------------------------------------- displacements */

dem_section *records_new_displacements(dem_stream *out, size_t n)
{
    return dem_new_section(out, "displacements", DISPLACEMENT_COLUMNS, n);
}

void records_put_displacement(dem_section *sec, size_t row, int64_t frame, int64_t grain,
                              double ux, double uy, double rot)
{
    DEM_I(sec, row, 0) = frame;
    DEM_I(sec, row, 1) = grain;
    DEM_F(sec, row, 2) = ux;
    DEM_F(sec, row, 3) = uy;
    DEM_F(sec, row, 4) = rot;
}

/* Every frame but frame 0 has every grain, each once. */
static dem_status check_frame_rows(const displacement_records *d, const frame_records *fr,
                                   int cd_frame, int cd_grain, char *err, size_t errlen)
{
    int64_t *seen = xmalloc_array(d->ngrain, sizeof *seen);
    for (size_t v = 0; v < d->ngrain; v++)
        seen[v] = -1;
    dem_status rc = DEM_OK;
    for (size_t f = 0; f < d->nframe && rc == 0; f++) {
        size_t cnt = (size_t)(d->start[f + 1] - d->start[f]);
        if (cnt == 0 && f == 0)
            continue; /* the undeformed frame may leave its zero displacements out */
        if (cnt == 0) {
            rc = records_error(err, errlen, fr->sec, f, "frame %zu has no displacements", f);
            break;
        }
        for (int64_t k = d->start[f]; k < d->start[f + 1]; k++) {
            size_t r = (size_t)d->rows[k];
            int64_t gr = DEM_I(d->sec, r, cd_grain);
            if (seen[gr] >= 0 && (size_t)DEM_I(d->sec, (size_t)seen[gr], cd_frame) == f) {
                char first[512];
                dem_where(d->sec, (size_t)seen[gr], first, sizeof first);
                rc = records_error(err, errlen, d->sec, r,
                                   "second displacement of grain %" PRId64
                                   " in frame %zu (first at %s)",
                                   gr, f, first);
                break;
            }
            seen[gr] = (int64_t)r;
        }
        if (rc == 0 && cnt != d->ngrain)
            rc = records_error(err, errlen, fr->sec, f,
                               "frame %zu has displacements for %zu of %zu grains", f, cnt,
                               d->ngrain);
    }
    free(seen);
    return rc;
}

dem_status records_read_displacements(const dem_stream *s, const frame_records *fr,
                                      size_t ngrain, int required, displacement_records *d,
                                      char *err, size_t errlen)
{
    memset(d, 0, sizeof *d);
    const dem_section *sec = dem_find(s, "displacements");
    if (sec && !fr->n) {
        snprintf(err, errlen, "%s: section 'displacements' without a 'frames' section",
                 source_of(s));
        return DEM_EDATA;
    }
    if (!sec) {
        if (fr->n && required) {
            snprintf(err, errlen,
                     "%s: missing section 'displacements' (the frames section needs the grain "
                     "displacements of every frame)",
                     source_of(s));
            return DEM_EDATA;
        }
        return DEM_OK;
    }
    int c[5];
    if (records_need_cols(sec, DISPLACEMENT_COLUMNS, c, err, errlen) != 0)
        return DEM_EDATA;
    size_t nf = fr->n;
    d->sec = sec;
    d->nframe = nf;
    d->ngrain = ngrain;
    d->c_grain = c[1];
    d->c_ux = c[2];
    d->c_uy = c[3];
    d->c_rot = c[4];
    /* Rows grouped by frame. */
    d->start = xcalloc(nf + 1, sizeof *d->start);
    for (size_t r = 0; r < sec->nrow; r++) {
        int64_t f = DEM_I(sec, r, c[0]), gr = DEM_I(sec, r, c[1]);
        if (f < 0 || (size_t)f >= nf)
            return records_error(err, errlen, sec, r,
                                 "displacement of frame %" PRId64 ", but the frames are 0..%zu", f,
                                 nf - 1);
        if (gr < 0 || (size_t)gr >= ngrain)
            return records_error(err, errlen, sec, r,
                                 "displacement of grain %" PRId64 ", but grains are 0..%zu", gr,
                                 ngrain ? ngrain - 1 : 0);
        d->start[f + 1]++;
    }
    for (size_t f = 0; f < nf; f++)
        d->start[f + 1] += d->start[f];
    d->rows = xmalloc_array(sec->nrow, sizeof *d->rows);
    int64_t *fill = xmalloc_array(nf, sizeof *fill);
    memcpy(fill, d->start, nf * sizeof *fill);
    for (size_t r = 0; r < sec->nrow; r++)
        d->rows[fill[DEM_I(sec, r, c[0])]++] = (int64_t)r;
    free(fill);
    return check_frame_rows(d, fr, c[0], c[1], err, errlen);
}

size_t records_frame_displacements(const displacement_records *d, size_t f, double *ux,
                                   double *uy, double *rot)
{
    if (!d->sec || f >= d->nframe)
        return 0;
    const dem_section *sec = d->sec;
    for (int64_t k = d->start[f]; k < d->start[f + 1]; k++) {
        size_t r = (size_t)d->rows[k];
        int64_t gr = DEM_I(sec, r, d->c_grain);
        if (ux)
            ux[gr] = DEM_F(sec, r, d->c_ux);
        if (uy)
            uy[gr] = DEM_F(sec, r, d->c_uy);
        if (rot)
            rot[gr] = DEM_F(sec, r, d->c_rot);
    }
    return (size_t)(d->start[f + 1] - d->start[f]);
}

void displacement_records_free(displacement_records *d)
{
    free(d->start);
    free(d->rows);
    memset(d, 0, sizeof *d);
}

/* ------------------------------------------------------------- bond states */

dem_section *records_new_bond_states(dem_stream *out, size_t n)
{
    return dem_new_section(out, "bond_states", BOND_STATE_COLUMNS, n);
}

void records_put_bond_state(dem_section *sec, size_t row, int64_t frame, int64_t bond, int state)
{
    DEM_I(sec, row, 0) = frame;
    DEM_I(sec, row, 1) = bond;
    DEM_I(sec, row, 2) = state;
}

dem_section *records_new_bond_stiffness(dem_stream *out, size_t n)
{
    return dem_new_section(out, "bond_states", BOND_STATE_COLUMNS " " BOND_STIFFNESS_COLUMNS, n);
}

void records_put_bond_stiffness(dem_section *sec, size_t row, double kn, double ks)
{
    DEM_F(sec, row, 3) = kn;
    DEM_F(sec, row, 4) = ks;
}

/* The kn, ks columns of a bond_states section (rows already checked) into
 * bs->kn, bs->ks; none: left NULL. */
static dem_status read_bond_stiffness(const dem_section *sec, const int *c3, bond_state_records *bs,
                                      char *err, size_t errlen)
{
    if (dem_col(sec, "kn") < 0 && dem_col(sec, "ks") < 0)
        return DEM_OK;
    int c[2];
    if (records_need_cols(sec, BOND_STIFFNESS_COLUMNS, c, err, errlen) != 0)
        return DEM_EDATA;
    size_t cells = bs->nframe * bs->nbond;
    double *kn = xmalloc_array(cells ? cells : 1, sizeof *kn);
    double *ks = xmalloc_array(cells ? cells : 1, sizeof *ks);
    for (size_t r = 0; r < sec->nrow; r++) {
        double vn = DEM_F(sec, r, c[0]), vs = DEM_F(sec, r, c[1]);
        if (!(isfinite(vn) && vn >= 0) || !(isfinite(vs) && vs >= 0)) {
            free(kn), free(ks);
            int n_bad = !(isfinite(vn) && vn >= 0);
            return records_error(err, errlen, sec, r,
                                 "bond %" PRId64 " in frame %" PRId64
                                 ": stiffness %s = %g (finite and >= 0 expected)",
                                 DEM_I(sec, r, c3[1]), DEM_I(sec, r, c3[0]), n_bad ? "kn" : "ks",
                                 n_bad ? vn : vs);
        }
        size_t at = (size_t)DEM_I(sec, r, c3[0]) * bs->nbond + (size_t)DEM_I(sec, r, c3[1]);
        kn[at] = vn;
        ks[at] = vs;
    }
    bs->kn = kn;
    bs->ks = ks;
    return DEM_OK;
}

dem_status records_read_bond_states(const dem_stream *s, const frame_records *fr, size_t nbond,
                                    bond_state_records *bs, char *err, size_t errlen)
{
    memset(bs, 0, sizeof *bs);
    const dem_section *sec = dem_find(s, "bond_states");
    if (!sec)
        return DEM_OK;
    if (!fr->n) {
        snprintf(err, errlen, "%s: section 'bond_states' without a 'frames' section",
                 source_of(s));
        return DEM_EDATA;
    }
    int c[3];
    if (records_need_cols(sec, BOND_STATE_COLUMNS, c, err, errlen) != 0)
        return DEM_EDATA;
    size_t nf = fr->n, cells = nf * nbond;
    if (nbond && cells / nbond != nf) {
        snprintf(err, errlen, "%s: bond_states: %zu frames x %zu bonds overflows", source_of(s),
                 nf, nbond);
        return DEM_EDATA;
    }
    /* 255: not given yet */
    unsigned char *st = xmalloc_array(cells, 1);
    memset(st, 255, cells);
    dem_status rc = DEM_OK;
    for (size_t r = 0; r < sec->nrow && rc == 0; r++) {
        int64_t f = DEM_I(sec, r, c[0]), k = DEM_I(sec, r, c[1]), v = DEM_I(sec, r, c[2]);
        if (f < 0 || (size_t)f >= nf)
            rc = records_error(err, errlen, sec, r,
                               "bond state of frame %" PRId64 ", but the frames are 0..%zu", f,
                               nf - 1);
        else if (k < 0 || (size_t)k >= nbond)
            rc = records_error(err, errlen, sec, r,
                               "bond state of bond %" PRId64 ", but bonds are 0..%zu", k,
                               nbond ? nbond - 1 : 0);
        else if (v < BOND_INTACT || v > BOND_CONTACT)
            rc = records_error(err, errlen, sec, r, "unknown bond state %" PRId64 " (0..%d)", v,
                               BOND_CONTACT);
        else if (st[(size_t)f * nbond + (size_t)k] != 255)
            rc = records_error(err, errlen, sec, r,
                               "second state of bond %" PRId64 " in frame %" PRId64, k, f);
        else
            st[(size_t)f * nbond + (size_t)k] = (unsigned char)v;
    }
    if (rc == 0 && sec->nrow != cells)
        rc = records_error(err, errlen, sec, 0,
                           "section 'bond_states' has %zu rows, not one per frame and bond "
                           "(%zu x %zu)",
                           sec->nrow, nf, nbond);
    if (rc != 0) {
        free(st);
        return rc;
    }
    bs->nframe = nf;
    bs->nbond = nbond;
    bs->state = st;
    if ((rc = read_bond_stiffness(sec, c, bs, err, errlen)) != DEM_OK)
        bond_state_records_free(bs);
    return rc;
}

void bond_state_records_free(bond_state_records *bs)
{
    free(bs->state);
    free(bs->kn);
    free(bs->ks);
    memset(bs, 0, sizeof *bs);
}
