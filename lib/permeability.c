/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The per-frame permeability driver of the `flow` tool (permeability.h):
 * reads the frames, displacements and grain fractures of a stream, builds
 * the pore network (pore.h), coalesces it and deforms its conduits frame
 * by frame, solves both directions (flow.h) and writes the pores,
 * conduits, permeability and pressures sections.  See docs/MODEL-flow.md. */
#include "permeability.h"

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bond.h"
#include "flow.h"
#include "model.h"
#include "pore.h"
#include "records.h"
#include "util.h"

void permeability_options_defaults(permeability_options *o)
{
    *o = (permeability_options){.direction = FLOW_BOTH,
                                .method = FLOW_DIRECT,
                                .ordering = ORDERING_AUTO,
                                .pcg_tol = 1e-10,
                                .balance_tol = FLOW_BALANCE_TOL,
                                .balance_warn = FLOW_BALANCE_WARN,
                                .radius_factor = 1,
                                .length_factor = 1,
                                .layer_thickness = 0,
                                .darcy_section = FLOW_SECTION_SPAN,
                                .matrix_market = NULL};
}

/* Is token p[0..n) the word w? */
static int word_is(const char *p, size_t n, const char *w)
{
    return strlen(w) == n && strncmp(p, w, n) == 0;
}

int permeability_geometry_updated(const dem_stream *s)
{
    const char *last = NULL;
    for (size_t k = 0; k < s->nkv; k++)
        if (strcmp(s->kv[k].key, "history") == 0 && strncmp(s->kv[k].value, "load-step ", 10) == 0)
            last = s->kv[k].value;
    /* the arguments of that run, separated by single spaces
     * (dem_add_history); the last --geometry given counts */
    int updated = 0;
    size_t prevn = 0;
    for (const char *p = last, *prev = NULL; p && *p;) {
        size_t n = strcspn(p, " ");
        if (word_is(p, n, "--geometry=updated") || word_is(p, n, "--geometry=frozen"))
            updated = p[11] == 'u';
        else if (prev && word_is(prev, prevn, "--geometry"))
            updated = word_is(p, n, "updated");
        prev = p;
        prevn = n;
        p += n;
        p += *p == ' ';
    }
    return updated;
}

/* The records flow reads (records.h): frames, their displacements and
 * the grain fractures of the events, in event order. */
typedef struct {
    frame_records fr;
    displacement_records disp;
    int64_t *frac_event, *frac_grain;
    size_t nfrac;
} frame_input;

static void frame_input_free(frame_input *fi)
{
    frame_records_free(&fi->fr);
    displacement_records_free(&fi->disp);
    free(fi->frac_event);
    free(fi->frac_grain);
}

static dem_status read_frames(const dem_stream *s, size_t ngrain, size_t nbond, frame_input *fi,
                              char *err, size_t errlen)
{
    memset(fi, 0, sizeof *fi);
    event_records ev;
    if (records_read_frames(s, NULL, &fi->fr, err, errlen) != DEM_OK ||
        records_read_displacements(s, &fi->fr, ngrain, 1, &fi->disp, err, errlen) != DEM_OK)
        return DEM_EDATA;
    if (records_read_events(s, ngrain, nbond, 0, &ev, err, errlen) != DEM_OK) {
        event_records_free(&ev);
        return DEM_EDATA;
    }
    /* Grain fractures coalesce pores from the frames of later events on. */
    fi->nfrac = records_grain_fractures(&ev, &fi->frac_event, &fi->frac_grain);
    event_records_free(&ev);
    return DEM_OK;
}

typedef struct {
    flow_solver *s;
    const flow_network *net;
    int dir;
    dem_status rc;
    flow_result res;
    char err[700];
} solve_job;

static void *solve_job_run(void *p)
{
    solve_job *j = p;
    j->rc = flow_solve(j->s, j->net, j->dir, &j->res, j->err, sizeof j->err);
    return NULL;
}

/* Step: the sections pores and conduits of the undeformed network. */
static void write_network(dem_stream *s, const pore_network *pn, const double *radius,
                          const double *length)
{
    dem_section *ps = dem_new_section(s, "pores", "id:i x:f y:f area:f", pn->npore);
    for (size_t p = 0; p < pn->npore; p++) {
        DEM_I(ps, p, 0) = (int64_t)p;
        DEM_F(ps, p, 1) = pn->x[p];
        DEM_F(ps, p, 2) = pn->y[p];
        DEM_F(ps, p, 3) = pn->area[p];
    }
    dem_section *cs =
        dem_new_section(s, "conduits", "id:i bond:i pore_a:i pore_b:i radius:f length:f",
                        pn->nconduit);
    for (size_t c = 0; c < pn->nconduit; c++) {
        DEM_I(cs, c, 0) = (int64_t)c;
        DEM_I(cs, c, 1) = pn->bond[c];
        DEM_I(cs, c, 2) = pn->pore_a[c];
        DEM_I(cs, c, 3) = pn->pore_b[c];
        DEM_F(cs, c, 4) = radius[c];
        DEM_F(cs, c, 5) = length[c];
    }

}

/* The span of the centres of the grains in the pore network (those with a
 * grain-grain bond) along x and y, undeformed: the cross-section of
 * Darcy's law across the flow (FLOW_SECTION_SPAN).  The channels of a
 * network lie between its outer grain centres: an isotropic lattice of
 * n x m grains at spacing a carries n - 1 channels along y over the span
 * (n - 1) a, and m - 1 along x over (m - 1) a, so k_yy = k_xx in any box,
 * where the box (n a + margins) counted one channel too many across.  A
 * frame's span is this one changed by the platens' displacements, as the
 * box is: the extreme grains themselves can travel far on a soft mode of
 * a damaged skeleton (a weak-cement specimen's grain moved 4 mm, 50 x the
 * platen, and their span took k/k0 from 0.87 to 0.57). */
static void network_span(const grain_set *g, const bond_set *b, double *span_x, double *span_y)
{
    double box[4];
    pore_network_span(g, b, NULL, NULL, box);
    *span_x = box[1] > box[0] ? box[1] - box[0] : 0;
    *span_y = box[3] > box[2] ? box[3] - box[2] : 0;
}

/* The layer thickness of Darcy's law: the option, or one mean grain
 * diameter (g->n > 0). */
static double layer_thickness(const permeability_options *o, const grain_set *g)
{
    double t = o->layer_thickness;
    if (!(t > 0)) {
        double sr = 0;
        for (size_t k = 0; k < g->n; k++)
            sr += g->r[k];
        t = 2 * sr / (double)g->n; /* one mean grain diameter */
    }
    return t;
}

/* Step: the solves of the wanted directions of one frame's network.  The
 * two directions are independent systems: they run on two threads (each
 * solver has its own CHOLMOD context). */
static void solve_both(flow_solver *const solver[2], const int want[2], const flow_network *net,
                       solve_job job[2])
{
    pthread_t th;
    int threaded = 0;
    for (int dir = 0; dir < 2; dir++) {
        job[dir].s = solver[dir];
        job[dir].net = net;
        job[dir].dir = dir;
        job[dir].rc = DEM_OK;
    }
    if (want[0] && want[1] && pthread_create(&th, NULL, solve_job_run, &job[1]) == 0)
        threaded = 1;
    if (want[0])
        solve_job_run(&job[0]);
    if (threaded)
        pthread_join(th, NULL);
    else if (want[1])
        solve_job_run(&job[1]);
}

/* Step: the section pressures (frame-major, pp[2 (f npore + p) + dir]),
 * or, without --pressures (pp NULL), the removal of a stale one of an
 * earlier run. */
static void write_pressures(dem_stream *s, const double *pp, size_t nframe, size_t npore)
{
    if (!pp) {
        dem_remove_section(s, "pressures");
        return;
    }
    dem_section *sp =
        dem_new_section(s, "pressures", "frame:i pore:i p_y:f p_x:f", nframe * npore);
    for (size_t f = 0, r = 0; f < nframe; f++)
        for (size_t p = 0; p < npore; p++, r++) {
            DEM_I(sp, r, 0) = (int64_t)f;
            DEM_I(sp, r, 1) = (int64_t)p;
            DEM_F(sp, r, 2) = pp[2 * r];
            DEM_F(sp, r, 3) = pp[2 * r + 1];
        }
}

dem_status permeability_stream(dem_stream *s, const permeability_options *o,
                               permeability_stats *st, char *err, size_t errlen)
{
    return permeability_stream_pressures(s, o, 0, st, err, errlen);
}

/* One run of the driver: the specimen and its records, the pore network,
 * the two solvers and what every frame adds (k, balance, pressures). */
typedef struct {
    const permeability_options *o;
    const char *src;
    grain_set g;
    bond_set b;
    frame_input fi;
    pore_network pn;
    double t;                /* layer thickness (mm) */
    int updated;             /* frames of the deformed geometry (--geometry updated) */
    double span_x0, span_y0; /* Darcy's undeformed cross-section along x, y */
    int want[2];             /* directions solved */
    flow_solver *solver[2];
    flow_network net;        /* the network of the frame being solved */
    double *radius, *length; /* per conduit, the frame's geometry */
    double *ux, *uy;         /* per grain, the frame's displacements */
    int64_t *map;            /* pore -> network node (coalesced pores) */
    unsigned char *broken;   /* per grain: fractured before the frame */
    size_t nmerged, applied; /* network nodes; grain fractures applied */
    size_t nframe;
    double *kk, *bal;        /* per frame: k of each direction, worst balance */
    double *pp, *pnode;      /* --pressures: per frame, pore, direction; per node */
    char *collapsed;         /* per frame: no permeability (collapsed box) */
    size_t ncollapsed;
    int mm_written;          /* --matrix-market file written */
} perm_run;

static void perm_run_free(perm_run *r, permeability_stats *st)
{
    for (int dir = 0; dir < 2; dir++)
        if (r->solver[dir]) {
            st->analyses += flow_solver_analyses(r->solver[dir]);
            st->factorizations += flow_solver_factorizations(r->solver[dir]);
            st->iterations += flow_solver_iterations(r->solver[dir]);
            flow_solver_free(r->solver[dir]);
        }
    flow_network_free(&r->net);
    free(r->radius);
    free(r->length);
    free(r->ux);
    free(r->uy);
    free(r->map);
    free(r->broken);
    free(r->kk);
    free(r->bal);
    free(r->pp);
    free(r->pnode);
    free(r->collapsed);
    pore_network_free(&r->pn);
    frame_input_free(&r->fi);
    grain_set_free(&r->g);
    bond_set_free(&r->b);
}

/* Step: the specimen (grains, bonds) and load-step's records. */
static dem_status perm_read(const dem_stream *s, perm_run *r, permeability_stats *st, char *err,
                            size_t errlen)
{
    if (grains_from_stream(s, &r->g, 0, err, errlen) != DEM_OK)
        return DEM_EDATA;
    if (bonds_from_stream(s, &r->g, &r->b, err, errlen) != DEM_OK)
        return DEM_EDATA;
    if (read_frames(s, r->g.n, r->b.n, &r->fi, err, errlen) != DEM_OK)
        return DEM_EDATA;
    if (r->b.joint) {
        /* the flat-joint model: the pore network's edges are the cement
         * bonds (joints), not their elements (one conduit across each
         * interface, whose aperture the grains' displacements give, partly
         * broken or not; docs/MODEL-flow.md) */
        bond_set joints;
        bonds_join_elements(&r->b, &joints);
        bond_set_free(&r->b);
        r->b = joints;
    }
    if (r->g.n == 0) {
        snprintf(err, errlen, "%s: no grains", r->src);
        return DEM_EDATA;
    }
    r->t = layer_thickness(r->o, &r->g);
    st->layer_thickness = r->t;
    r->updated = permeability_geometry_updated(s);
    return DEM_OK;
}

/* Step: the undeformed pore network, its sections pores and conduits (for
 * plots, Fig. 8, and export), the solvers and the per-frame arrays. */
static dem_status perm_network(dem_stream *s, perm_run *r, int pressures,
                               permeability_stats *st, char *err, size_t errlen)
{
    const permeability_options *o = r->o;
    double t0 = dem_seconds();
    char perr[900];
    if (pore_network_build(&r->pn, &r->g, &r->b, perr, sizeof perr) != DEM_OK) {
        snprintf(err, errlen, "%s: bonds: %s", r->src, perr);
        return DEM_EDATA;
    }
    if (o->darcy_section == FLOW_SECTION_SPAN)
        pore_walls_by_span(&r->pn, &r->g, &r->b);
    st->seconds_network = dem_seconds() - t0;
    st->pores = r->pn.npore;
    st->conduits = r->pn.nconduit;
    st->islands = r->pn.nisland;

    size_t nc = r->pn.nconduit, npore = r->pn.npore;
    r->radius = xmalloc_array(nc, sizeof *r->radius);
    r->length = xmalloc_array(nc, sizeof *r->length);
    pore_conduit_geometry(&r->pn, &r->g, &r->b, NULL, NULL, o->radius_factor, o->length_factor,
                          r->radius, r->length);
    write_network(s, &r->pn, r->radius, r->length);

    r->want[0] = o->direction != FLOW_DIR_X;
    r->want[1] = o->direction != FLOW_DIR_Y;
    for (int dir = 0; dir < 2; dir++)
        if (r->want[dir]) {
            r->solver[dir] = flow_solver_new(o->method, o->pcg_tol, o->balance_tol);
            flow_solver_set_ordering(r->solver[dir], o->ordering);
        }
    r->nframe = r->fi.fr.n ? r->fi.fr.n : 1;
    r->ux = xmalloc_array(r->g.n, sizeof *r->ux);
    r->uy = xmalloc_array(r->g.n, sizeof *r->uy);
    r->map = xmalloc_array(npore, sizeof *r->map);
    r->broken = xcalloc(r->g.n, 1);
    r->nmerged = pore_coalesce(&r->pn, &r->b, NULL, r->map);
    r->kk = xcalloc(2 * r->nframe, sizeof *r->kk); /* a collapsed frame keeps 0 */
    r->bal = xcalloc(r->nframe, sizeof *r->bal);
    /* --pressures: per frame, pore and direction (frame-major); -1 for a
     * pore left out of the solve or a direction not computed. */
    if (pressures) {
        r->pp = xmalloc_array(r->nframe * npore > 0 ? 2 * r->nframe * npore : 1, sizeof *r->pp);
        r->pnode = xmalloc_array(npore, sizeof *r->pnode);
    }
    /* Frames whose platens have passed through each other (a collapsed
     * specimen's last critical state) have no permeability: no row. */
    r->collapsed = xcalloc(r->nframe, 1);
    r->span_x0 = r->g.box_width;
    r->span_y0 = r->g.box_height;
    if (o->darcy_section == FLOW_SECTION_SPAN)
        network_span(&r->g, &r->b, &r->span_x0, &r->span_y0);
    return DEM_OK;
}

/* Step: the deformed box of frame f from the platen displacements, and
 * the grains' displacements (*pux, *puy; NULL: none given).  0, or 1 for a
 * frame whose box is not positive (the specimen has collapsed: counted,
 * its pressures -1). */
static int perm_frame_box(perm_run *r, size_t f, double *W, double *Hh, int64_t *event,
                          const double **pux, const double **puy, permeability_stats *st)
{
    *W = r->g.box_width;
    *Hh = r->g.box_height;
    *pux = *puy = NULL;
    *event = 0;
    if (!r->fi.fr.n)
        return 0;
    const frame_record *fw = r->fi.fr.row + f;
    *event = fw->event;
    *Hh += fw->u_top - fw->u_bottom;
    *W += fw->u_right - fw->u_left;
    if (records_frame_displacements(&r->fi.disp, f, r->ux, r->uy, NULL) > 0) {
        *pux = r->ux;
        *puy = r->uy;
    }
    if (*Hh > 0 && *W > 0)
        return 0;
    if (st->collapsed_frames++ == 0) {
        st->collapsed_first = f;
        st->collapsed_width = *W;
        st->collapsed_height = *Hh;
        dem_where(r->fi.fr.sec, f, st->collapsed_where, sizeof st->collapsed_where);
    }
    r->collapsed[f] = 1;
    r->ncollapsed++;
    if (r->pp)
        for (size_t q = 0; q < 2 * r->pn.npore; q++)
            r->pp[2 * f * r->pn.npore + q] = -1;
    return 1;
}

/* Step: grain fractures of events before this frame's event have been
 * applied at its critical state (docs/FORMAT.md, frame semantics): the
 * pores around them coalesce. */
static void perm_frame_fractures(perm_run *r, int64_t event)
{
    size_t upto = 0;
    while (upto < r->fi.nfrac && r->fi.frac_event[upto] < event)
        upto++;
    if (upto == r->applied)
        return;
    memset(r->broken, 0, r->g.n);
    for (size_t k = 0; k < upto; k++)
        r->broken[r->fi.frac_grain[k]] = 1;
    r->nmerged = pore_coalesce(&r->pn, &r->b, r->broken, r->map);
    r->applied = upto;
}

/* Step: the solves' results of frame f: pressures, Darcy's k, balance,
 * disconnected networks and the --matrix-market file. */
static dem_status perm_frame_results(perm_run *r, size_t f, double W, double Hh,
                                     const solve_job job[2], permeability_stats *st, char *err,
                                     size_t errlen)
{
    const permeability_options *o = r->o;
    const grain_set *g = &r->g;
    size_t npore = r->pn.npore;
    double t = r->t;
    /* Darcy: k = Q L / (A t); A across the flow (darcy_section), deformed
     * with the box */
    double ax = r->span_x0 + (W - g->box_width), ay = r->span_y0 + (Hh - g->box_height);
    for (int dir = 0; dir < 2; dir++) {
        int want = r->want[dir];
        r->kk[2 * f + (size_t)dir] = 0;
        if (r->pp) {
            /* Pressures of the coalesced pores (network nodes), -1 when
             * left out; every pore of a coalesced pore gets its value. */
            if (want && job[dir].rc == 0)
                flow_solver_pressures(r->solver[dir], r->nmerged, r->pnode);
            for (size_t p = 0; p < npore; p++)
                r->pp[2 * (f * npore + p) + (size_t)dir] =
                    want && job[dir].rc == 0 ? r->pnode[r->map[p]] : -1;
        }
        if (!want)
            continue;
        flow_result res = job[dir].res;
        char serr[700];
        dem_status rc = job[dir].rc;
        if (rc != DEM_OK) {
            snprintf(err, errlen, "%s: frame %zu, %s direction: %s", r->src, f,
                     dir == FLOW_DIR_Y ? "y" : "x", job[dir].err);
            return rc;
        }
        if (!res.connected) {
            if (st->disconnected[dir]++ == 0)
                st->disconnected_first[dir] = f;
            continue;
        }
        double k = dir == FLOW_DIR_Y ? flow_permeability(res.q, Hh, ax, t)
                                     : flow_permeability(res.q, W, ay, t);
        r->kk[2 * f + (size_t)dir] = k;
        if (res.balance > r->bal[f])
            r->bal[f] = res.balance;
        if (res.balance > st->flow_balance) {
            st->flow_balance = res.balance;
            st->worst_balance_frame = f;
        }
        if (res.balance > o->balance_warn)
            st->balance_warnings++;
        if (f == 0 && o->matrix_market &&
            dir == (o->direction == FLOW_DIR_X ? FLOW_DIR_X : FLOW_DIR_Y)) {
            double kf = dir == FLOW_DIR_Y ? Hh / (ax * t) : W / (ay * t);
            if (flow_write_matrix_market(r->solver[dir], o->matrix_market, kf, serr,
                                         sizeof serr) != DEM_OK) {
                snprintf(err, errlen, "%s", serr);
                return DEM_EDATA;
            }
            r->mm_written = 1;
        }
    }
    return DEM_OK;
}

/* Step: one frame: its box and displacements, the coalesced pores, the
 * deformed conduits, the solves and their results. */
static dem_status perm_frame(perm_run *r, size_t f, permeability_stats *st, char *err,
                             size_t errlen)
{
    const permeability_options *o = r->o;
    double W, Hh;
    int64_t event;
    const double *pux, *puy;
    if (perm_frame_box(r, f, &W, &Hh, &event, &pux, &puy, st))
        return DEM_OK;
    perm_frame_fractures(r, event);
    /* the frames of --geometry updated hold large total displacements: the
     * conduits open along the deformed line of centres (docs/MODEL-flow.md) */
    (r->updated ? pore_conduit_geometry_updated : pore_conduit_geometry)(
        &r->pn, &r->g, &r->b, pux, puy, o->radius_factor, o->length_factor, r->radius, r->length);
    flow_network_free(&r->net);
    pore_flow_network(&r->pn, r->map, r->nmerged, r->radius, r->length, &r->net);
    solve_job job[2];
    solve_both(r->solver, r->want, &r->net, job);
    return perm_frame_results(r, f, W, Hh, job, st, err, errlen);
}

/* Step: the section permeability (one row per frame that is not
 * collapsed: k, k relative to frame 0, worst balance) and the stats of
 * frame 0 and the last frame. */
static void write_permeability(dem_stream *s, perm_run *r, permeability_stats *st)
{
    size_t nframe = r->nframe;
    const double *kk = r->kk;
    dem_section *pm = dem_new_section(
        s, "permeability", "frame:i kyy:f kxx:f kyy_rel:f kxx_rel:f flow_balance:f",
        nframe - r->ncollapsed);
    for (size_t f = 0, row = 0; f < nframe; f++) {
        if (r->collapsed[f])
            continue;
        size_t rw = row++;
        DEM_I(pm, rw, 0) = (int64_t)f;
        for (int dir = 0; dir < 2; dir++) {
            double k = kk[2 * f + (size_t)dir], k0 = kk[(size_t)dir];
            DEM_F(pm, rw, 1 + dir) = k;
            double rel = 0;
            if (k0 > 0)
                rel = k / k0;
            else if (r->want[dir])
                st->zero_k0[dir] = 1;
            DEM_F(pm, rw, 3 + dir) = rel;
        }
        DEM_F(pm, rw, 5) = r->bal[f];
    }
    st->kyy = kk[0];
    st->kxx = kk[1];
    st->kyy_final = kk[2 * (nframe - 1)];
    st->kxx_final = kk[2 * (nframe - 1) + 1];
}

/* Step: the header keys that describe flow's sections. */
static void write_flow_keys(dem_stream *s, const permeability_options *o, double t, int updated)
{
    dem_set(s, "flow_direction",
            o->direction == FLOW_DIR_Y ? "y" : o->direction == FLOW_DIR_X ? "x" : "both");
    dem_set_double(s, "flow_layer_thickness", t);
    dem_set(s, "flow_darcy_section", o->darcy_section == FLOW_SECTION_BOX ? "box" : "span");
    dem_set(s, "flow_units", "mm^2");
    dem_set_double(s, "flow_radius_factor", o->radius_factor);
    dem_set_double(s, "flow_length_factor", o->length_factor);
    /* written on the deformed geometry only, so that a frozen run's
     * header is what it was; a stale one (the stream reflowed after a
     * frozen load-step) is removed */
    if (updated)
        dem_set(s, "flow_geometry", "updated");
    else
        dem_unset(s, "flow_geometry");
}

dem_status permeability_stream_pressures(dem_stream *s, const permeability_options *o,
                                         int pressures, permeability_stats *st, char *err,
                                         size_t errlen)
{
    memset(st, 0, sizeof *st);
    perm_run r;
    memset(&r, 0, sizeof r);
    r.o = o;
    r.src = s->source ? s->source : "stream";
    dem_status rc = perm_read(s, &r, st, err, errlen);
    if (rc == DEM_OK)
        rc = perm_network(s, &r, pressures, st, err, errlen);
    if (rc == DEM_OK) {
        double t1 = dem_seconds();
        for (size_t f = 0; f < r.nframe && rc == DEM_OK; f++)
            rc = perm_frame(&r, f, st, err, errlen);
        if (rc == DEM_OK && o->matrix_market && !r.mm_written) {
            snprintf(err, errlen, "%s: --matrix-market %s: frame 0 has no inlet-outlet path, "
                     "no system to write", r.src, o->matrix_market);
            rc = DEM_EDATA;
        }
        if (rc == DEM_OK) {
            st->seconds_solve = dem_seconds() - t1;
            st->frames = r.nframe;
            write_permeability(s, &r, st);
            write_pressures(s, r.pp, r.nframe, r.pn.npore);
            write_flow_keys(s, o, r.t, r.updated);
        }
    }
    perm_run_free(&r, st);
    return rc;
}

void permeability_print_stats(FILE *f, const permeability_stats *st)
{
    stat_fint(f, "pores", (long long)st->pores);
    stat_fint(f, "conduits", (long long)st->conduits);
    stat_fint(f, "islands", (long long)st->islands);
    stat_fdouble(f, "kyy", st->kyy);
    stat_fdouble(f, "kxx", st->kxx);
    stat_fdouble(f, "anisotropy", st->kxx > 0 ? st->kyy / st->kxx : 0);
    stat_fdouble(f, "kyy_final", st->kyy_final);
    stat_fdouble(f, "kxx_final", st->kxx_final);
    stat_fdouble(f, "anisotropy_final", st->kxx_final > 0 ? st->kyy_final / st->kxx_final : 0);
    stat_fdouble(f, "flow_balance", st->flow_balance);
    stat_fint(f, "balance_warnings", (long long)st->balance_warnings);
    stat_fint(f, "frames", (long long)st->frames);
    stat_fdouble(f, "layer_thickness", st->layer_thickness);
    stat_fint(f, "analyses", st->analyses);
    stat_fint(f, "factorizations", st->factorizations);
    stat_fint(f, "pcg_iterations", st->iterations);
    stat_fdouble(f, "seconds_network", st->seconds_network);
    stat_fdouble(f, "seconds_solve", st->seconds_solve);
}

int permeability_warning(const permeability_stats *st, const permeability_options *o, size_t k,
                         char *buf, size_t len)
{
    char more[64];
    if (st->collapsed_frames && k-- == 0) {
        snprintf(more, sizeof more, " (%zu frames in all)", st->collapsed_frames);
        snprintf(buf, len,
                 "%s: frame %zu: deformed box %g x %g is not positive (the specimen has "
                 "collapsed): no permeability row for this frame%s",
                 st->collapsed_where, st->collapsed_first, st->collapsed_width,
                 st->collapsed_height, st->collapsed_frames > 1 ? more : "");
        return 1;
    }
    for (int dir = 0; dir < 2; dir++)
        if (st->disconnected[dir] && k-- == 0) {
            snprintf(more, sizeof more, " (%zu frames in all)", st->disconnected[dir]);
            snprintf(buf, len, "frame %zu: no open path from %s: k_%s = 0%s",
                     st->disconnected_first[dir], dir == FLOW_DIR_Y ? "bottom to top" : "left to right",
                     dir == FLOW_DIR_Y ? "yy" : "xx", st->disconnected[dir] > 1 ? more : "");
            return 1;
        }
    if (st->balance_warnings && k-- == 0) {
        snprintf(buf, len,
                 "%zu solve%s missed the flow-balance target %.0e (worst %.3g at frame %zu): the "
                 "conductances span too many decades for double precision; k is accurate to "
                 "about the balance, which the permeability section records per frame",
                 st->balance_warnings, st->balance_warnings > 1 ? "s" : "", o->balance_warn,
                 st->flow_balance, st->worst_balance_frame);
        return 1;
    }
    for (int dir = 0; dir < 2; dir++)
        if (st->zero_k0[dir] && k-- == 0) {
            snprintf(buf, len, "k_%s of frame 0 is 0: relative k_%s written as 0",
                     dir ? "xx" : "yy", dir ? "xx" : "yy");
            return 1;
        }
    return 0;
}
