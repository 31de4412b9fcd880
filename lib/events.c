/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The event loop of section 4.3.3 (events.h): one failure per event, the
 * critical state recorded as load factor, stresses, strains, element, mode
 * and crack geometry; frames of displacements at a cadence; stop rules
 * (event count, post-peak fraction, no load path, singular system). */
#include "events.h"

#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "util.h"

void event_options_defaults(event_options *o)
{
    memset(o, 0, sizeof *o);
    o->refactor_every = 1000;
    o->residual_tol = 1e-10;
    o->frames_every = 1;
    o->status_cap = 50;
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

typedef struct {
    long event;
    double lambda, axial_strain, ub, ut, ul, ur;
    double *u; /* unit-load displacements (ndof), NULL for frame 0 */
} frame;

typedef struct {
    mech_system *m;
    const event_options *o;
    event_stats *st;
    size_t *gstart, *ginc; /* grain -> active bond incidence */
    double *u, *lam_b, *lam_g;
    long updates_at_refactor;
    char *msg;
    size_t msglen;
} loop_ctx;

static int say(loop_ctx *x, int status, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
static int say(loop_ctx *x, int status, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(x->msg, x->msglen, fmt, ap);
    va_end(ap);
    return status;
}

static int refactor(loop_ctx *x)
{
    x->updates_at_refactor = x->m->updates;
    return mech_refactor(x->m, x->msg, x->msglen);
}

/* Solve, refactoring when the update count or the residual says so. */
static int solve(loop_ctx *x, double *resid)
{
    mech_system *m = x->m;
    int st;
    if (!m->stale && m->updates - x->updates_at_refactor >= x->o->refactor_every &&
        (st = refactor(x)))
        return st;
    if (m->stale)
        x->updates_at_refactor = m->updates;
    if ((st = mech_solve(m, x->u, resid, x->msg, x->msglen)))
        return st;
    if (*resid > x->o->residual_tol) {
        x->st->residual_refactors++;
        if ((st = refactor(x)) || (st = mech_solve(m, x->u, resid, x->msg, x->msglen)))
            return st;
    }
    if (*resid > x->st->max_residual)
        x->st->max_residual = *resid;
    return 0;
}

/* Shear-failed bonds: Kn full in compression, residual in tension.  Flip
 * every bond whose normal displacement disagrees with its current side
 * (rank-1 change each), re-solve, until no bond changes side. */
static int consistent_status(loop_ctx *x, double *resid)
{
    mech_system *m = x->m;
    for (int iter = 0;; iter++) {
        size_t nflip = 0;
        for (size_t k = 0; k < m->nbond; k++) {
            if (!m->active[k] || m->state[k] != BOND_SHEAR)
                continue;
            double dn, ds;
            mech_spring_disp(m, k, x->u, &dn, &ds);
            int want = m->tension_side[k];
            if (dn > 0)
                want = 1;
            else if (dn < 0)
                want = 0;
            if (want == m->tension_side[k])
                continue;
            if (iter >= x->o->status_cap) { /* cycling: keep the current sides */
                x->st->status_unresolved++;
                return 0;
            }
            m->tension_side[k] = want;
            double kn, ks;
            bond_stiffness(&m->mat, BOND_SHEAR, want, m->kn0[k], m->ks0[k], &kn, &ks);
            int st = mech_set_spring(m, k, kn, ks, !x->o->exact, x->msg, x->msglen);
            if (st)
                return st;
            nflip++;
        }
        if (!nflip)
            return 0;
        x->st->status_iterations++;
        int st = solve(x, resid);
        if (st)
            return st;
    }
}

/* Is there a path of intact or shear-failed bonds from a grain bonded to
 * the loaded wall to a grain bonded to the resisting wall? */
static int load_path(loop_ctx *x, int64_t from_wall, int64_t to_wall, char *seen, size_t *queue)
{
    mech_system *m = x->m;
    size_t head = 0, tail = 0;
    memset(seen, 0, m->ngrain ? m->ngrain : 1);
    for (size_t k = 0; k < m->nbond; k++) {
        if (!m->active[k] || m->bb[k] != from_wall)
            continue;
        if (m->state[k] != BOND_INTACT && m->state[k] != BOND_SHEAR)
            continue;
        if (!seen[m->ba[k]])
            seen[m->ba[k]] = 1, queue[tail++] = (size_t)m->ba[k];
    }
    while (head < tail) {
        size_t g = queue[head++];
        for (size_t e = x->gstart[g]; e < x->gstart[g + 1]; e++) {
            size_t k = x->ginc[e];
            if (m->state[k] != BOND_INTACT && m->state[k] != BOND_SHEAR)
                continue;
            if (m->bb[k] == to_wall)
                return 1;
            int64_t o = m->ba[k] == (int64_t)g ? m->bb[k] : m->ba[k];
            if (o >= 0 && !seen[o])
                seen[o] = 1, queue[tail++] = (size_t)o;
        }
    }
    return 0;
}

typedef struct {
    double lambda, sigma_axial, sigma_lateral, eps_axial, eps_lateral;
    double ub, ut, ul, ur;
    long element;
    int mode, kind; /* kind 0 bond, 1 grain */
    double x, y, angle;
} event_rec;

/* Platen (or gauge) displacements and strains at load factor lambda. */
static void kinematics(const mech_system *m, const double *u, double lambda, event_rec *r)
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

static void stresses(const mech_system *m, const double *u, double lambda, event_rec *r)
{
    double W = m->box_width, H = m->box_height;
    if (m->loading == LOADING_BIAXIAL) {
        r->sigma_axial = lambda / W;
        r->sigma_lateral = lambda / (m->ratio * W);
    } else if (m->loading == LOADING_UNIAXIAL_AXIAL) {
        r->sigma_axial = lambda / W;
        r->sigma_lateral = 0;
    } else {
        /* the held top platen's reaction, compression positive */
        double f = 0;
        for (size_t k = 0; k < m->nbond; k++) {
            if (!m->active[k] || m->bb[k] != WALL_TOP)
                continue;
            double dn, ds;
            mech_spring_disp(m, k, u, &dn, &ds);
            f -= m->kn[k] * dn;
        }
        r->sigma_axial = lambda * f / W;
        r->sigma_lateral = lambda / H;
    }
}

/* Step 4: load factor of every intact element; the smallest wins. */
static int search(loop_ctx *x, event_rec *r, double *fmax, int64_t *fbond)
{
    mech_system *m = x->m;
    const bond_material *mat = &m->mat;
    double best = INFINITY;
    for (size_t g = 0; g < m->ngrain; g++)
        fmax[g] = 0, fbond[g] = -1;
    for (size_t k = 0; k < m->nbond; k++) {
        x->lam_b[k] = INFINITY;
        if (!m->active[k] || (m->state[k] != BOND_INTACT && m->state[k] != BOND_SHEAR))
            continue;
        double dn, ds;
        mech_spring_disp(m, k, x->u, &dn, &ds);
        double fn = m->kn[k] * dn, fs = m->ks[k] * ds;
        if (fn < 0) { /* compressive normal force on both grains (Eq. 3) */
            int64_t ends[2] = {m->ba[k], m->bb[k]};
            for (int e = 0; e < 2; e++)
                if (ends[e] >= 0 && -fn > fmax[ends[e]])
                    fmax[ends[e]] = -fn, fbond[ends[e]] = (int64_t)k;
        }
        if (m->state[k] != BOND_INTACT) /* a shear-failed bond is not checked again */
            continue;
        double W = m->width[k];
        x->lam_b[k] = bond_load_factor(mat, fn / W, fabs(fs) / W, m->wall[k]);
        if (x->lam_b[k] < best)
            best = x->lam_b[k];
    }
    for (size_t g = 0; g < m->ngrain; g++) {
        x->lam_g[g] = INFINITY;
        if (m->gdof[g] < 0 || m->fractured[g])
            continue;
        x->lam_g[g] = grain_load_factor(mat, m->gr[g], fmax[g]);
        if (x->lam_g[g] < best)
            best = x->lam_g[g];
    }
    if (!isfinite(best))
        return 0;
    double cut = best * (1 + EVENT_TIE_REL);
    r->kind = -1;
    for (size_t k = 0; k < m->nbond && r->kind < 0; k++) {
        if (x->lam_b[k] <= cut) {
            double dn, ds;
            mech_spring_disp(m, k, x->u, &dn, &ds);
            double W = m->width[k];
            r->kind = 0;
            r->element = (long)k;
            r->lambda = x->lam_b[k];
            r->mode = bond_failure_mode(mat, m->kn[k] * dn / W, fabs(m->ks[k] * ds) / W,
                                        m->wall[k]);
            r->x = m->cx[k];
            r->y = m->cy[k];
            r->angle = event_angle(-m->ny[k], m->nx[k]); /* the crack plane: along t */
        }
    }
    for (size_t g = 0; g < m->ngrain && r->kind < 0; g++) {
        if (x->lam_g[g] <= cut) {
            int64_t k = fbond[g];
            r->kind = 1;
            r->element = (long)g;
            r->lambda = x->lam_g[g];
            r->mode = MODE_GRAIN;
            r->x = m->gx[g];
            r->y = m->gy[g];
            /* splitting parallel to the largest compressive force */
            r->angle = event_angle(m->nx[k], m->ny[k]);
        }
    }
    return 1;
}

/* Step 5: reduce the failed element's contribution. */
static int degrade(loop_ctx *x, const event_rec *r)
{
    mech_system *m = x->m;
    int upd = !x->o->exact;
    double kn, ks;
    if (r->kind == 0) {
        size_t k = (size_t)r->element;
        double dn, ds;
        mech_spring_disp(m, k, x->u, &dn, &ds);
        m->state[k] = r->mode == MODE_TENSILE ? BOND_TENSILE : BOND_SHEAR;
        m->tension_side[k] = dn > 0;
        bond_stiffness(&m->mat, m->state[k], m->tension_side[k], m->kn0[k], m->ks0[k], &kn, &ks);
        return mech_set_spring(m, k, kn, ks, upd, x->msg, x->msglen);
    }
    size_t g = (size_t)r->element;
    m->fractured[g] = 1;
    for (size_t e = x->gstart[g]; e < x->gstart[g + 1]; e++) {
        size_t k = x->ginc[e];
        if (m->state[k] != BOND_INTACT && m->state[k] != BOND_SHEAR)
            continue;
        m->state[k] = BOND_BROKEN;
        bond_stiffness(&m->mat, BOND_BROKEN, 0, m->kn0[k], m->ks0[k], &kn, &ks);
        int st = mech_set_spring(m, k, kn, ks, upd, x->msg, x->msglen);
        if (st)
            return st;
    }
    return 0;
}

static int frame_cmp(const void *pa, const void *pb)
{
    const frame *a = pa, *b = pb;
    return (a->event > b->event) - (a->event < b->event);
}

static void write_output(loop_ctx *x, dem_stream *out, const event_rec *ev, size_t nev,
                         frame *fr, size_t nfr)
{
    mech_system *m = x->m;
    dem_section *se =
        dem_new_section(out, "events",
                        "event:i load_factor:f axial_stress:f lateral_stress:f axial_strain:f "
                        "lateral_strain:f volumetric_strain:f element:i mode:i x:f y:f angle:f",
                        nev);
    for (size_t i = 0; i < nev; i++) {
        const event_rec *r = ev + i;
        DEM_I(se, i, 0) = (int64_t)(i + 1);
        DEM_F(se, i, 1) = r->lambda;
        DEM_F(se, i, 2) = r->sigma_axial;
        DEM_F(se, i, 3) = r->sigma_lateral;
        DEM_F(se, i, 4) = r->eps_axial;
        DEM_F(se, i, 5) = r->eps_lateral;
        DEM_F(se, i, 6) = r->eps_axial + r->eps_lateral;
        DEM_I(se, i, 7) = r->element;
        DEM_I(se, i, 8) = r->mode;
        DEM_F(se, i, 9) = r->x;
        DEM_F(se, i, 10) = r->y;
        DEM_F(se, i, 11) = r->angle;
    }
    qsort(fr, nfr, sizeof *fr, frame_cmp);
    dem_section *sf = dem_new_section(
        out, "frames",
        "frame:i event:i load_factor:f axial_strain:f u_bottom:f u_top:f u_left:f u_right:f", nfr);
    dem_section *sd = dem_new_section(out, "displacements", "frame:i grain:i ux:f uy:f rot:f",
                                      nfr * m->ngrain);
    size_t row = 0;
    for (size_t i = 0; i < nfr; i++) {
        const frame *f = fr + i;
        DEM_I(sf, i, 0) = (int64_t)i;
        DEM_I(sf, i, 1) = f->event;
        DEM_F(sf, i, 2) = f->lambda;
        DEM_F(sf, i, 3) = f->axial_strain;
        DEM_F(sf, i, 4) = f->ub;
        DEM_F(sf, i, 5) = f->ut;
        DEM_F(sf, i, 6) = f->ul;
        DEM_F(sf, i, 7) = f->ur;
        for (size_t g = 0; g < m->ngrain; g++, row++) {
            DEM_I(sd, row, 0) = (int64_t)i;
            DEM_I(sd, row, 1) = (int64_t)g;
            int64_t d = m->gdof[g];
            for (int c = 0; c < 3; c++) /* pruned grains and frame 0: zero */
                DEM_F(sd, row, 2 + c) = (f->u && d >= 0) ? f->lambda * f->u[d + c] : 0.0;
        }
    }
    x->st->frames = (long)nfr;
}

static frame make_frame(const mech_system *m, const event_rec *r, long event, const double *u)
{
    frame f;
    f.event = event;
    f.lambda = r->lambda;
    f.axial_strain = r->eps_axial;
    f.ub = r->ub, f.ut = r->ut, f.ul = r->ul, f.ur = r->ur;
    f.u = xmalloc((m->ndof ? m->ndof : 1) * sizeof *f.u);
    memcpy(f.u, u, m->ndof * sizeof *f.u);
    return f;
}

int events_run(mech_system *m, const event_options *o, dem_stream *out, event_stats *st,
               char *msg, size_t msglen)
{
    memset(st, 0, sizeof *st);
    loop_ctx x = {.m = m, .o = o, .st = st, .msg = msg, .msglen = msglen};
    size_t ng = m->ngrain, nb = m->nbond, ng1 = ng ? ng : 1;
    x.u = xcalloc(m->ndof ? m->ndof : 1, sizeof *x.u);
    x.lam_b = xcalloc(nb ? nb : 1, sizeof *x.lam_b);
    x.lam_g = xcalloc(ng1, sizeof *x.lam_g);
    x.gstart = xcalloc(ng + 1, sizeof *x.gstart);
    for (size_t k = 0; k < nb; k++) {
        if (!m->active[k])
            continue;
        x.gstart[m->ba[k] + 1]++;
        if (m->bb[k] >= 0)
            x.gstart[m->bb[k] + 1]++;
    }
    for (size_t g = 0; g < ng; g++)
        x.gstart[g + 1] += x.gstart[g];
    x.ginc = xcalloc(x.gstart[ng] ? x.gstart[ng] : 1, sizeof *x.ginc);
    size_t *fill = xcalloc(ng1, sizeof *fill);
    for (size_t k = 0; k < nb; k++) {
        if (!m->active[k])
            continue;
        x.ginc[x.gstart[m->ba[k]] + fill[m->ba[k]]++] = k;
        if (m->bb[k] >= 0)
            x.ginc[x.gstart[m->bb[k]] + fill[m->bb[k]]++] = k;
    }
    free(fill);
    double *fmax = xcalloc(ng1, sizeof *fmax);
    int64_t *fbond = xcalloc(ng1, sizeof *fbond);
    char *seen = xcalloc(ng1, 1);
    size_t *queue = xcalloc(ng1, sizeof *queue);
    double *upeak = xcalloc(m->ndof ? m->ndof : 1, sizeof *upeak);
    size_t nev = 0, cap = 64, nfr = 0, frcap = 16;
    event_rec *ev = xmalloc(cap * sizeof *ev);
    frame *fr = xmalloc(frcap * sizeof *fr);
    memset(fr, 0, sizeof *fr); /* frame 0: undeformed, event 0 */
    nfr = 1;
    int status = 0;
    event_rec peak_rec, last_rec;
    memset(&peak_rec, 0, sizeof peak_rec);
    memset(&last_rec, 0, sizeof last_rec);
    double *ulast = xcalloc(m->ndof ? m->ndof : 1, sizeof *ulast);
    double t_last_progress = dem_seconds();
    x.updates_at_refactor = m->updates;
    snprintf(st->stop_reason, sizeof st->stop_reason, "running");

    for (;;) {
        if (o->max_events > 0 && (long)nev >= o->max_events) {
            snprintf(st->stop_reason, sizeof st->stop_reason, "events");
            break;
        }
        /* Step 3: unit load solve, with a consistent status */
        double resid;
        if (o->exact && nev > 0)
            m->stale = 1;
        if ((status = solve(&x, &resid)) || (status = consistent_status(&x, &resid)))
            break;
        double pin = mech_pin_force(m, x.u);
        if (pin > st->max_pin_force)
            st->max_pin_force = pin;
        if (pin > EVENT_PIN_FORCE_TOL) {
            snprintf(st->stop_reason, sizeof st->stop_reason, "collapse");
            status = say(&x, EXIT_COLLAPSE,
                         "no load path: the load is carried by a rigid mode (pin force %g)", pin);
            break;
        }
        if (o->check) {
            double eq = mech_equilibrium(m, x.u);
            if (eq > st->max_imbalance)
                st->max_imbalance = eq;
            if (eq > EVENT_CHECK_EQUILIBRIUM || resid > o->residual_tol) {
                status = say(&x, EXIT_DATA,
                             "check failed before event %zu: equilibrium %g (tol %g), residual %g "
                             "(tol %g)",
                             nev + 1, eq, EVENT_CHECK_EQUILIBRIUM, resid, o->residual_tol);
                break;
            }
        }
        /* Step 4: the next failure */
        double t0 = dem_seconds();
        event_rec r;
        memset(&r, 0, sizeof r);
        int found = search(&x, &r, fmax, fbond);
        st->t_search += dem_seconds() - t0;
        if (!found) {
            snprintf(st->stop_reason, sizeof st->stop_reason, "no-failure-possible");
            say(&x, 0, "no element can fail under this load pattern");
            break;
        }
        kinematics(m, x.u, r.lambda, &r);
        stresses(m, x.u, r.lambda, &r);
        if (nev == cap)
            ev = xrealloc(ev, (cap *= 2) * sizeof *ev);
        ev[nev++] = r;
        long e = (long)nev;
        st->tensile += r.mode == MODE_TENSILE;
        st->shear += r.mode == MODE_SHEAR;
        st->grain += r.mode == MODE_GRAIN;
        int is_peak = nev == 1 || r.lambda > st->peak_load_factor;
        if (is_peak) {
            st->peak_load_factor = r.lambda;
            st->peak_event = e;
            st->axial_strain_at_peak = r.eps_axial;
            peak_rec = r;
            memcpy(upeak, x.u, m->ndof * sizeof *upeak);
        }
        memcpy(ulast, x.u, m->ndof * sizeof *ulast);
        last_rec = r;
        if (o->frames_every > 0 && e % o->frames_every == 0) {
            if (nfr == frcap)
                fr = xrealloc(fr, (frcap *= 2) * sizeof *fr);
            fr[nfr++] = make_frame(m, &r, e, x.u);
        }
        if (o->progress && dem_seconds() - t_last_progress > 0.5) {
            fprintf(stderr, "\r%s: event %ld load factor %.6g peak %.6g   ", dem_progname, e,
                    r.lambda, st->peak_load_factor);
            t_last_progress = dem_seconds();
        }
        int stop_post_peak = o->until_post_peak > 0 && e > st->peak_event &&
                             r.lambda <= o->until_post_peak * st->peak_load_factor;
        /* Step 5: degrade */
        if (!stop_post_peak && !(o->max_events > 0 && e >= o->max_events) &&
            (status = degrade(&x, &r)))
            break;
        if (stop_post_peak) {
            snprintf(st->stop_reason, sizeof st->stop_reason, "post-peak");
            break;
        }
        if (o->max_events > 0 && e >= o->max_events)
            continue; /* the loop head stops */
        /* no load path left: collapse (section 4.3.3 stops; exit 3) */
        int axial = m->loading != LOADING_UNIAXIAL_LATERAL;
        int lateral = m->loading != LOADING_UNIAXIAL_AXIAL;
        int lost_axial = axial && !load_path(&x, WALL_TOP, WALL_BOTTOM, seen, queue);
        int lost_lateral = lateral && !load_path(&x, WALL_RIGHT, WALL_LEFT, seen, queue);
        if (lost_axial || lost_lateral) {
            snprintf(st->stop_reason, sizeof st->stop_reason, "collapse");
            status = say(&x, EXIT_COLLAPSE,
                         "specimen collapsed after event %ld: no load path between the %s "
                         "platens",
                         e, lost_axial ? "top and bottom" : "left and right");
            break;
        }
    }
    if (status && status != EXIT_COLLAPSE)
        snprintf(st->stop_reason, sizeof st->stop_reason, "error");
    if (o->progress && nev)
        fputc('\n', stderr);
    /* the peak and the last event always have a frame */
    for (int which = 0; which < 2 && nev; which++) {
        long want = which ? (long)nev : st->peak_event;
        int have = 0;
        for (size_t i = 0; i < nfr; i++)
            have |= fr[i].event == want;
        if (have)
            continue;
        if (nfr == frcap)
            fr = xrealloc(fr, (frcap *= 2) * sizeof *fr);
        fr[nfr++] = which ? make_frame(m, &last_rec, want, ulast)
                          : make_frame(m, &peak_rec, want, upeak);
    }
    st->events = (long)nev;
    st->first_failure_load_fraction =
        nev && st->peak_load_factor > 0 ? ev[0].lambda / st->peak_load_factor : 0;
    write_output(&x, out, ev, nev, fr, nfr);
    for (size_t i = 0; i < nfr; i++)
        free(fr[i].u);
    free(fr), free(ev), free(upeak), free(ulast), free(queue), free(seen), free(fbond), free(fmax);
    free(x.u), free(x.lam_b), free(x.lam_g), free(x.gstart), free(x.ginc);
    return status;
}
