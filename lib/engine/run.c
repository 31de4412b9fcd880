/* SPDX-License-Identifier: GPL-2.0-or-later */
/* What a run of the event engine records, the same for every control and
 * geometry (run.h): an event's critical state with its counts, peak and
 * last states and frames (--frames-every, --frames-at, the peak, the last
 * event), the progress report, the base stop rules (--until-post-peak,
 * --until-strain, --events), and the events, frames and displacements
 * sections of the output (section 4.3.3's record of each event). */
#include "run.h"

#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "records.h"
#include "util.h"

int loop_say(loop_ctx *x, int status, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(x->msg, x->msglen, fmt, ap);
    va_end(ap);
    return status;
}

/* Keep the largest grain motion of the run (mech_grain_motion). */
static void motion_fold(mech_motion *acc, const mech_motion *mo)
{
    if (mo->disp_ratio > acc->disp_ratio)
        acc->disp_ratio = mo->disp_ratio, acc->disp_grain = mo->disp_grain;
    if (mo->turn_ratio > acc->turn_ratio)
        acc->turn_ratio = mo->turn_ratio, acc->turn_grain = mo->turn_grain;
    if (mo->rotation > acc->rotation)
        acc->rotation = mo->rotation, acc->rot_grain = mo->rot_grain;
}

void loop_grain_motion(const mech_system *m, const double *u, double lambda, long event,
                         event_stats *st)
{
    mech_motion mo;
    mech_grain_motion(m, u, lambda, &mo);
    if (event == 1)
        st->motion_first = mo;
    motion_fold(&st->motion_max, &mo);
}

double event_angle(double dx, double dy)
{
    double a = atan2(dy, dx) * (180.0 / 3.14159265358979323846);
    if (a < 0)
        a += 180;
    if (a >= 180)
        a -= 180;
    if (a < 0 || a >= 180) /* -0 and rounding at the ends */
        a = 0;
    return a;
}

/* The largest overlap of two grains at load factor lambda (any bond
 * state): -(gap0 + lambda dn) / min(r_a, r_b), into the stats. */
void loop_overlap_stat(loop_ctx *x, double lambda)
{
    const mech_system *m = x->m;
    double worst = x->st->max_overlap_ratio;
    for (size_t k = 0; k < m->nbond; k++) {
        if (!m->active[k] || m->bb[k] < 0)
            continue;
        double dn, ds;
        mech_spring_disp(m, k, x->u, &dn, &ds);
        double ov = -(x->gap0[k] + lambda * dn) / fmin(m->gr[m->ba[k]], m->gr[m->bb[k]]);
        if (ov > worst)
            worst = ov;
    }
    x->st->max_overlap_ratio = worst;
}

/* Platen (or gauge) displacements and strains at load factor lambda. */
void loop_kinematics(const mech_system *m, const double *u, double lambda, event_rec *r)
{
    r->ub = 0;
    r->ut = m->dof_top >= 0 ? lambda * u[m->dof_top] : 0;
    r->ul = 0;
    r->ur = m->dof_right >= 0 ? lambda * u[m->dof_right] : 0;
    if (m->have_lateral_gauge) {
        double sl = 0, sr = 0;
        size_t nl = 0, nr = 0;
        for (const int64_t *p = m->gauge_left; p && *p >= 0; p++)
            sl += u[m->gdof[*p]], nl++;
        for (const int64_t *p = m->gauge_right; p && *p >= 0; p++)
            sr += u[m->gdof[*p]], nr++;
        r->ul = nl ? lambda * sl / (double)nl : 0;
        r->ur = nr ? lambda * sr / (double)nr : 0;
    }
    r->eps_axial = (r->ub - r->ut) / m->box_height;
    r->eps_lateral = (r->ul - r->ur) / m->box_width;
}

static int frame_cmp(const void *pa, const void *pb)
{
    const frame *a = pa, *b = pb;
    return (a->event > b->event) - (a->event < b->event);
}

void loop_write_output(loop_ctx *x, dem_stream *out, const event_rec *ev, size_t nev,
                         frame *fr, size_t nfr)
{
    mech_system *m = x->m;
    dem_section *se = records_new_events(out, nev);
    for (size_t i = 0; i < nev; i++) {
        const event_rec *r = ev + i;
        event_record row = {.event = (int64_t)(i + 1),
                            .load_factor = r->lambda,
                            .axial_stress = r->sigma_axial,
                            .lateral_stress = r->sigma_lateral,
                            .axial_strain = r->eps_axial,
                            .lateral_strain = r->eps_lateral,
                            .volumetric_strain = r->eps_axial + r->eps_lateral,
                            .element = r->element,
                            .mode = r->mode,
                            .x = r->x,
                            .y = r->y,
                            .angle = r->angle};
        records_put_event(se, i, &row);
    }
    qsort(fr, nfr, sizeof *fr, frame_cmp);
    dem_section *sf = records_new_frames(out, nfr);
    dem_section *sd = records_new_displacements(out, nfr * m->ngrain);
    int stiff = x->o->frame_stiffness;
    dem_section *sb = stiff ? records_new_bond_stiffness(out, nfr * m->nbond)
                            : records_new_bond_states(out, nfr * m->nbond);
    for (size_t i = 0, rb = 0; i < nfr; i++)
        for (size_t k = 0; k < m->nbond; k++, rb++) { /* frame 0 (u == NULL): the intact specimen */
            records_put_bond_state(sb, rb, (int64_t)i, (int64_t)k,
                                   fr[i].u ? fr[i].state[k] : BOND_INTACT);
            if (stiff) /* the stiffness in K: none for a bond not in the system */
                records_put_bond_stiffness(
                    sb, rb, !m->active[k] ? 0.0 : fr[i].u ? fr[i].kn[k] : m->kn0[k],
                    !m->active[k] ? 0.0 : fr[i].u ? fr[i].ks[k] : m->ks0[k]);
        }
    size_t row = 0;
    for (size_t i = 0; i < nfr; i++) {
        const frame *f = fr + i;
        frame_record fw = {.event = f->event,
                           .load_factor = f->lambda,
                           .axial_strain = f->axial_strain,
                           .u_bottom = f->ub,
                           .u_top = f->ut,
                           .u_left = f->ul,
                           .u_right = f->ur};
        records_put_frame(sf, i, &fw);
        for (size_t g = 0; g < m->ngrain; g++, row++) {
            int64_t d = m->gdof[g];
            double u[3];
            for (int c = 0; c < 3; c++) /* pruned grains and frame 0: zero */
                u[c] = (f->u && d >= 0) ? (f->total ? f->u[d + c] : f->lambda * f->u[d + c])
                                        : 0.0;
            records_put_displacement(sd, row, (int64_t)i, (int64_t)g, u[0], u[1], u[2]);
        }
    }
    x->st->frames = (long)nfr;
}

/* A frame of event `event`: its critical state, with the bond states of
 * that moment (events 1..e-1 applied): `state` (m->state when the frame is
 * taken as the event is recorded, or a snapshot kept from that moment) and,
 * with --frame-bonds stiffness, the bond stiffness kn, ks of that moment
 * (m->kn, m->ks as the solve of u had them, or a snapshot; NULL: not kept). */
static frame make_frame_state(const mech_system *m, const event_rec *r, long event,
                              const double *u, const int *state, const double *kn,
                              const double *ks)
{
    frame f;
    size_t nd1 = m->ndof ? m->ndof : 1, nk = kn ? 2 * m->nbond : 0;
    f.event = event;
    f.lambda = r->lambda;
    f.axial_strain = r->eps_axial;
    f.ub = r->ub, f.ut = r->ut, f.ul = r->ul, f.ur = r->ur;
    f.u = xmalloc((nd1 + nk) * sizeof *f.u + (m->nbond ? m->nbond : 1) * sizeof(int));
    memcpy(f.u, u, m->ndof * sizeof *f.u);
    f.kn = f.ks = NULL;
    if (kn) {
        f.kn = f.u + nd1;
        f.ks = f.kn + m->nbond;
        memcpy(f.kn, kn, m->nbond * sizeof *f.kn);
        memcpy(f.ks, ks, m->nbond * sizeof *f.ks);
    }
    f.state = (int *)(f.u + nd1 + nk);
    memcpy(f.state, state, m->nbond * sizeof(int));
    f.total = r->total;
    return f;
}

/* A frame of the system as it is (stiff: with m->kn, m->ks). */
static frame make_frame(const mech_system *m, const event_rec *r, long event, const double *u,
                        int stiff)
{
    return make_frame_state(m, r, event, u, m->state, stiff ? m->kn : NULL,
                            stiff ? m->ks : NULL);
}

static void frames_at_init(frames_at *f, const event_options *o)
{
    memset(f, 0, sizeof *f);
    f->o = o;
    f->fmin = 1;
    for (int i = 0; i < o->nframes_pre; i++)
        if (o->frames_pre[i] < f->fmin)
            f->fmin = o->frames_pre[i];
}

static void frames_at_event(frames_at *f, const mech_system *m, const event_rec *r, long e,
                            const double *u, int is_peak, double peak)
{
    const event_options *o = f->o;
    if (is_peak) {
        for (int i = 0; i < o->nframes_post; i++)
            if (f->have_post[i])
                free(f->post[i].u), f->have_post[i] = 0;
        if (o->nframes_pre) {
            size_t keep = 0;
            for (size_t i = 0; i < f->nrec; i++) {
                if (f->rec[i].lambda >= f->fmin * peak)
                    f->rec[keep++] = f->rec[i];
                else
                    free(f->rec[i].u);
            }
            f->nrec = keep;
            if (f->nrec == f->reccap)
                f->rec = xrealloc(f->rec, (f->reccap = 2 * f->reccap + 8) * sizeof *f->rec);
            f->rec[f->nrec++] = make_frame(m, r, e, u, o->frame_stiffness);
        }
        return;
    }
    for (int i = 0; i < o->nframes_post; i++)
        if (!f->have_post[i] && r->lambda <= o->frames_post[i] * peak)
            f->post[i] = make_frame(m, r, e, u, o->frame_stiffness), f->have_post[i] = 1;
}

static void add_frame(frame **fr, size_t *nfr, size_t *cap, frame *f)
{
    for (size_t i = 0; i < *nfr; i++) {
        if ((*fr)[i].event == f->event) { /* already there */
            free(f->u);
            f->u = NULL;
            return;
        }
    }
    if (*nfr == *cap)
        *fr = xrealloc(*fr, (*cap *= 2) * sizeof **fr);
    (*fr)[(*nfr)++] = *f;
    f->u = NULL;
}

static void frames_at_finish(frames_at *f, const event_options *o, double peak, frame **fr,
                             size_t *nfr, size_t *cap)
{
    for (int i = 0; i < o->nframes_pre; i++) {
        for (size_t k = 0; k < f->nrec; k++) {
            if (f->rec[k].lambda >= o->frames_pre[i] * peak) {
                if (f->rec[k].u) {
                    add_frame(fr, nfr, cap, &f->rec[k]);
                }
                break;
            }
        }
    }
    for (int i = 0; i < o->nframes_post; i++)
        if (f->have_post[i])
            add_frame(fr, nfr, cap, &f->post[i]);
    for (size_t k = 0; k < f->nrec; k++)
        free(f->rec[k].u);
    free(f->rec);
}

const char *event_stop_name(int stop)
{
    static const char *const name[] = {"running", "events", "collapse", "no-failure-possible",
                                       "post-peak", "strain", "error", "path-end",
                                       "equilibrium-not-restored", "interrupted"};
    return stop >= EVENT_STOP_RUNNING && stop <= EVENT_STOP_INTERRUPTED ? name[stop] : "unknown";
}

/* Step 1 of the loop's set-up: the active bonds of every grain (x->gstart,
 * x->ginc), for grain fractures (Eq. 3) and the load-bearing paths. */
void loop_incidence(loop_ctx *x)
{
    const mech_system *m = x->m;
    size_t ng = m->ngrain, nb = m->nbond;
    x->gstart = xcalloc(ng + 1, sizeof *x->gstart);
    for (size_t k = 0; k < nb; k++) {
        if (!m->active[k])
            continue;
        x->gstart[m->ba[k] + 1]++;
        if (m->bb[k] >= 0)
            x->gstart[m->bb[k] + 1]++;
    }
    for (size_t g = 0; g < ng; g++)
        x->gstart[g + 1] += x->gstart[g];
    x->ginc = xcalloc(x->gstart[ng] ? x->gstart[ng] : 1, sizeof *x->ginc);
    size_t *fill = xcalloc(ng ? ng : 1, sizeof *fill);
    for (size_t k = 0; k < nb; k++) {
        if (!m->active[k])
            continue;
        x->ginc[x->gstart[m->ba[k]] + fill[m->ba[k]]++] = k;
        if (m->bb[k] >= 0)
            x->ginc[x->gstart[m->bb[k]] + fill[m->bb[k]]++] = k;
    }
    free(fill);
}

void loop_record_init(run_record *rr, const mech_system *m, const event_options *o)
{
    memset(rr, 0, sizeof *rr);
    rr->cap = 64;
    rr->frcap = 16;
    rr->ev = xmalloc(rr->cap * sizeof *rr->ev);
    rr->fr = xmalloc(rr->frcap * sizeof *rr->fr);
    memset(rr->fr, 0, sizeof *rr->fr); /* frame 0: undeformed, event 0 */
    rr->nfr = 1;
    rr->upeak = xcalloc(m->ndof ? m->ndof : 1, sizeof *rr->upeak);
    rr->ulast = xcalloc(m->ndof ? m->ndof : 1, sizeof *rr->ulast);
    rr->speak = xcalloc(m->nbond ? m->nbond : 1, sizeof *rr->speak);
    rr->slast = xcalloc(m->nbond ? m->nbond : 1, sizeof *rr->slast);
    if (o->frame_stiffness) {
        rr->kpeak = xcalloc(2 * m->nbond + 1, sizeof *rr->kpeak);
        rr->klast = xcalloc(2 * m->nbond + 1, sizeof *rr->klast);
    }
    rr->t_last_progress = rr->t_start = dem_seconds();
    frames_at_init(&rr->fa, o);
}

void loop_record_free(run_record *rr)
{
    for (size_t i = 0; i < rr->nfr; i++)
        free(rr->fr[i].u);
    free(rr->fr), free(rr->ev), free(rr->upeak), free(rr->ulast), free(rr->speak),
        free(rr->slast), free(rr->kpeak), free(rr->klast);
}

static void push_frame(run_record *rr, frame f)
{
    if (rr->nfr == rr->frcap)
        rr->fr = xrealloc(rr->fr, (rr->frcap *= 2) * sizeof *rr->fr);
    rr->fr[rr->nfr++] = f;
}

/* m->kn, m->ks into k (kn then ks; NULL: not kept). */
static void keep_stiffness(const mech_system *m, double *k)
{
    if (k) {
        memcpy(k, m->kn, m->nbond * sizeof *k);
        memcpy(k + m->nbond, m->ks, m->nbond * sizeof *k);
    }
}

/* Record event r (its number is returned): the event, the counts, the peak
 * and last states, and the frames due at it. */
long loop_record_event(loop_ctx *x, run_record *rr, const event_rec *r)
{
    mech_system *m = x->m;
    event_stats *st = x->st;
    if (rr->nev == rr->cap)
        rr->ev = xrealloc(rr->ev, (rr->cap *= 2) * sizeof *rr->ev);
    rr->ev[rr->nev++] = *r;
    st->events = (long)rr->nev;
    long e = (long)rr->nev;
    st->tensile += r->mode == MODE_TENSILE;
    st->shear += r->mode == MODE_SHEAR;
    st->grain += r->mode == MODE_GRAIN;
    st->contact += r->mode == MODE_CONTACT;
    loop_grain_motion(m, x->u, r->total ? 1.0 : r->lambda, e, st);
    /* the peak is a failure's (bond_mode_is_crack, the rule of records.c and
     * crack-stats): a contact or stability event is not one */
    int is_peak = bond_mode_is_crack(r->mode) &&
                  (!st->peak_event || r->lambda > st->peak_load_factor);
    if (is_peak) {
        st->peak_load_factor = r->lambda;
        st->peak_event = e;
        st->axial_strain_at_peak = r->eps_axial;
        st->motion_to_peak = st->motion_max;
        rr->peak_rec = *r;
        memcpy(rr->upeak, x->u, m->ndof * sizeof *rr->upeak);
        memcpy(rr->speak, m->state, m->nbond * sizeof *rr->speak);
        keep_stiffness(m, rr->kpeak);
    }
    memcpy(rr->ulast, x->u, m->ndof * sizeof *rr->ulast);
    memcpy(rr->slast, m->state, m->nbond * sizeof *rr->slast);
    keep_stiffness(m, rr->klast);
    rr->last_rec = *r;
    st->last_axial_strain = r->eps_axial - x->strain0; /* from the axial stage's start */
    st->last_held = x->held_stage;
    if (x->o->frames_every > 0 && e % x->o->frames_every == 0)
        push_frame(rr, make_frame(m, r, e, x->u, x->o->frame_stiffness));
    frames_at_event(&rr->fa, m, r, e, x->u, is_peak, st->peak_load_factor);
    return e;
}

/* The progress report (--progress, or a terminal), through the caller's
 * o->progress_fn (the library does not print). */
void loop_progress(loop_ctx *x, run_record *rr, long e, const event_rec *r)
{
    const event_options *o = x->o;
    const event_stats *st = x->st;
    char line[384];
    if (!o->progress_fn)
        return;
    if (o->progress == 1 && dem_seconds() - rr->t_last_progress > 0.5) {
        snprintf(line, sizeof line, "event %ld load factor %.6g peak %.6g   ", e, r->lambda,
                 st->peak_load_factor);
        o->progress_fn(o->progress_arg, line, EVENT_PROGRESS_REDRAW);
        rr->t_last_progress = dem_seconds();
    } else if (o->progress == 2 && dem_seconds() - rr->t_last_progress >= o->progress_seconds) {
        double t = dem_seconds() - rr->t_start, s = r->eps_axial - x->strain0, rest = -1;
        if (o->until_strain > 0 && s > 0) /* the rest at this pace: strain, else events */
            rest = t * (o->until_strain - s) / s;
        else if (o->max_events > 0)
            rest = t * (double)(o->max_events - e) / (double)e;
        char eta[48] = "unknown";
        if (rest >= 0)
            snprintf(eta, sizeof eta, "%.0f s", rest);
        snprintf(line, sizeof line,
                 "progress: event %ld load factor %.9g peak %.9g at event %ld axial "
                 "strain %.6g seconds %.1f axial stress %.6g lateral stress %.6g "
                 "remaining %s",
                 e, r->lambda, st->peak_load_factor, st->peak_event, r->eps_axial, t,
                 r->sigma_axial, r->sigma_lateral, eta);
        o->progress_fn(o->progress_arg, line, EVENT_PROGRESS_LINE);
        rr->t_last_progress = dem_seconds();
    }
}

/* The load factor of the first failure (bond_mode_is_crack) over the peak's
 * (0: none). */
double loop_first_failure_fraction(const run_record *rr, const event_stats *st)
{
    for (size_t i = 0; i < rr->nev && st->peak_load_factor > 0; i++)
        if (bond_mode_is_crack(rr->ev[i].mode))
            return rr->ev[i].lambda / st->peak_load_factor;
    return 0;
}

/* The stop rules after event e: 1 stop (st->stop set), 2 the event limit
 * (the loop head stops), 0 go on. */
int loop_stop_rule(loop_ctx *x, run_record *rr, long e, const event_rec *r)
{
    const event_options *o = x->o;
    event_stats *st = x->st;
    /* the load stayed at or below F x peak for post_peak_window events */
    int below = o->until_post_peak > 0 && e > st->peak_event && st->peak_load_factor > 0 &&
                r->lambda <= o->until_post_peak * st->peak_load_factor;
    if (bond_mode_is_crack(r->mode)) /* only failures count (record_event's peak) */
        rr->below_peak = below ? rr->below_peak + 1 : 0;
    if (rr->below_peak > 0 && rr->below_peak >= o->post_peak_window) {
        st->stop = EVENT_STOP_POST_PEAK;
        return 1;
    }
    if (o->until_strain > 0 && !x->held_stage && r->eps_axial - x->strain0 >= o->until_strain) {
        st->stop = EVENT_STOP_STRAIN;
        return 1;
    }
    if (o->max_events > 0 && e >= o->max_events)
        return 2;
    return 0;
}

/* The peak and the last event always have a frame; then the --frames-at ones. */
void loop_final_frames(loop_ctx *x, run_record *rr)
{
    const mech_system *m = x->m;
    const event_stats *st = x->st;
    for (int which = 0; which < 2 && rr->nev; which++) {
        long want = which ? (long)rr->nev : st->peak_event;
        int have = 0;
        for (size_t i = 0; i < rr->nfr; i++)
            have |= rr->fr[i].event == want;
        if (have)
            continue;
        const double *k = which ? rr->klast : rr->kpeak;
        push_frame(rr, which ? make_frame_state(m, &rr->last_rec, want, rr->ulast, rr->slast, k,
                                                k ? k + m->nbond : NULL)
                            : make_frame_state(m, &rr->peak_rec, want, rr->upeak, rr->speak, k,
                                               k ? k + m->nbond : NULL));
    }
    frames_at_finish(&rr->fa, x->o, st->peak_load_factor, &rr->fr, &rr->nfr, &rr->frcap);
}

int loop_interrupted(loop_ctx *x)
{
    return loop_say(x, DEM_EINTERRUPTED,
                    "interrupted by signal %d after %zu events, at axial strain %.6g (from the "
                    "start of the axial stage): the events and frames so far written",
                    (int)dem_interrupted, x->rr->nev, x->st->last_axial_strain);
}

int loop_record(loop_ctx *x, event_rec *r)
{
    const geometry_ops *g = x->geo;
    if (g->before_record)
        g->before_record(x, r);
    long e = loop_record_event(x, x->rr, r);
    if (g->after_record)
        g->after_record(x, r);
    loop_progress(x, x->rr, e, r);
    return x->ctl->stop_rule(x, e, r);
}
