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

static int read_frames(const dem_stream *s, size_t ngrain, size_t nbond, frame_input *fi,
                       char *err, size_t errlen)
{
    memset(fi, 0, sizeof *fi);
    event_records ev;
    if (records_read_frames(s, NULL, &fi->fr, err, errlen) != 0 ||
        records_read_displacements(s, &fi->fr, ngrain, 1, &fi->disp, err, errlen) != 0)
        return -1;
    if (records_read_events(s, ngrain, nbond, 0, &ev, err, errlen) != 0) {
        event_records_free(&ev);
        return -1;
    }
    /* Grain fractures coalesce pores from the frames of later events on. */
    fi->nfrac = records_grain_fractures(&ev, &fi->frac_event, &fi->frac_grain);
    event_records_free(&ev);
    return 0;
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

dem_status permeability_stream(dem_stream *s, const permeability_options *o, permeability_stats *st, char *err,
                size_t errlen)
{
    return permeability_stream_pressures(s, o, 0, st, err, errlen);
}

dem_status permeability_stream_pressures(dem_stream *s, const permeability_options *o, int pressures, permeability_stats *st,
                          char *err, size_t errlen)
{
    memset(st, 0, sizeof *st);
    const char *src = s->source ? s->source : "stream";
    grain_set g;
    bond_set b;
    if (grains_from_stream(s, &g, 0, err, errlen) != 0)
        return DEM_EDATA;
    if (bonds_from_stream(s, &g, &b, err, errlen) != 0) {
        grain_set_free(&g);
        return DEM_EDATA;
    }
    dem_status rc = DEM_EDATA;
    frame_input fi;
    pore_network pn;
    memset(&pn, 0, sizeof pn);
    flow_solver *solver[2] = {NULL, NULL};
    double *radius = NULL, *length = NULL, *ux = NULL, *uy = NULL;
    int64_t *map = NULL;
    unsigned char *broken = NULL;
    flow_network net;
    memset(&net, 0, sizeof net);
    if (read_frames(s, g.n, b.n, &fi, err, errlen) != 0)
        goto out;
    if (g.n == 0) {
        snprintf(err, errlen, "%s: no grains", src);
        goto out;
    }
    double t = layer_thickness(o, &g);
    st->layer_thickness = t;

    double t0 = dem_seconds();
    char perr[900];
    if (pore_network_build(&pn, &g, &b, perr, sizeof perr) != 0) {
        snprintf(err, errlen, "%s: bonds: %s", src, perr);
        goto out;
    }
    if (o->darcy_section == FLOW_SECTION_SPAN)
        pore_walls_by_span(&pn, &g, &b);
    st->seconds_network = dem_seconds() - t0;
    st->pores = pn.npore;
    st->conduits = pn.nconduit;
    st->islands = pn.nisland;

    /* The undeformed pore network, for plots (Fig. 8) and export. */
    size_t nc = pn.nconduit;
    radius = xmalloc_array(nc, sizeof *radius);
    length = xmalloc_array(nc, sizeof *length);
    pore_conduit_geometry(&pn, &g, &b, NULL, NULL, o->radius_factor, o->length_factor, radius,
                          length);
    write_network(s, &pn, radius, length);

    int want[2] = {o->direction != FLOW_DIR_X, o->direction != FLOW_DIR_Y};
    for (int dir = 0; dir < 2; dir++)
        if (want[dir]) {
            solver[dir] = flow_solver_new(o->method, o->pcg_tol, o->balance_tol);
            flow_solver_set_ordering(solver[dir], o->ordering);
        }
    size_t nframe = fi.fr.n ? fi.fr.n : 1;
    ux = xmalloc(g.n * sizeof *ux);
    uy = xmalloc(g.n * sizeof *uy);
    map = xmalloc_array(pn.npore, sizeof *map);
    broken = xcalloc(g.n, 1);
    size_t nmerged = pore_coalesce(&pn, &b, NULL, map), applied = 0;
    double *kk = xmalloc(nframe * 2 * sizeof *kk), *bal = xcalloc(nframe, sizeof *bal);
    /* --pressures: per frame, pore and direction (frame-major); -1 for a
     * pore left out of the solve or a direction not computed. */
    double *pp = NULL, *pnode = NULL;
    if (pressures) {
        pp = xmalloc((nframe * pn.npore > 0 ? 2 * nframe * pn.npore : 1) * sizeof *pp);
        pnode = xmalloc_array(pn.npore, sizeof *pnode);
    }
    double t1 = dem_seconds();
    int mm_written = 0;
    /* Frames whose platens have passed through each other (a collapsed
     * specimen's last critical state) have no permeability: no row. */
    char *collapsed = xcalloc(nframe, 1);
    size_t ncollapsed = 0;
    double span_x0 = g.box_width, span_y0 = g.box_height;
    if (o->darcy_section == FLOW_SECTION_SPAN)
        network_span(&g, &b, &span_x0, &span_y0);
    for (size_t f = 0; f < nframe; f++) {
        double W = g.box_width, Hh = g.box_height;
        const double *pux = NULL, *puy = NULL;
        int64_t event = 0;
        if (fi.fr.n) {
            const frame_record *fw = fi.fr.row + f;
            event = fw->event;
            /* Deformed box from the platen displacements. */
            Hh += fw->u_top - fw->u_bottom;
            W += fw->u_right - fw->u_left;
            if (records_frame_displacements(&fi.disp, f, ux, uy, NULL) > 0) {
                pux = ux;
                puy = uy;
            }
            if (!(Hh > 0) || !(W > 0)) {
                if (st->collapsed_frames++ == 0) {
                    st->collapsed_first = f;
                    st->collapsed_width = W;
                    st->collapsed_height = Hh;
                    dem_where(fi.fr.sec, f, st->collapsed_where, sizeof st->collapsed_where);
                }
                collapsed[f] = 1;
                ncollapsed++;
                if (pp)
                    for (size_t q = 0; q < 2 * pn.npore; q++)
                        pp[2 * f * pn.npore + q] = -1;
                continue;
            }
        }
        /* Grain fractures of events before this frame's event have been
         * applied at its critical state (docs/FORMAT.md, frame semantics). */
        size_t upto = 0;
        while (upto < fi.nfrac && fi.frac_event[upto] < event)
            upto++;
        if (upto != applied) {
            memset(broken, 0, g.n);
            for (size_t k = 0; k < upto; k++)
                broken[fi.frac_grain[k]] = 1;
            nmerged = pore_coalesce(&pn, &b, broken, map);
            applied = upto;
        }
        pore_conduit_geometry(&pn, &g, &b, pux, puy, o->radius_factor, o->length_factor, radius,
                              length);
        flow_network_free(&net);
        pore_flow_network(&pn, map, nmerged, radius, length, &net);
        solve_job job[2];
        solve_both(solver, want, &net, job);
        /* Darcy: k = Q L / (A t); A across the flow (darcy_section), deformed
         * with the box */
        double ax = span_x0 + (W - g.box_width), ay = span_y0 + (Hh - g.box_height);
        for (int dir = 0; dir < 2; dir++) {
            kk[2 * f + (size_t)dir] = 0;
            if (pp) {
                /* Pressures of the coalesced pores (network nodes), -1 when
                 * left out; every pore of a coalesced pore gets its value. */
                if (want[dir] && job[dir].rc == 0)
                    flow_solver_pressures(solver[dir], nmerged, pnode);
                for (size_t p = 0; p < pn.npore; p++)
                    pp[2 * (f * pn.npore + p) + (size_t)dir] =
                        want[dir] && job[dir].rc == 0 ? pnode[map[p]] : -1;
            }
            if (!want[dir])
                continue;
            flow_result res = job[dir].res;
            char serr[700];
            dem_status r = job[dir].rc;
            if (r != DEM_OK) {
                snprintf(err, errlen, "%s: frame %zu, %s direction: %s", src, f,
                         dir == FLOW_DIR_Y ? "y" : "x", job[dir].err);
                rc = r;
                goto out_frames_rc;
            }
            if (!res.connected) {
                if (st->disconnected[dir]++ == 0)
                    st->disconnected_first[dir] = f;
                continue;
            }
            double k = dir == FLOW_DIR_Y ? flow_permeability(res.q, Hh, ax, t)
                                         : flow_permeability(res.q, W, ay, t);
            kk[2 * f + (size_t)dir] = k;
            if (res.balance > bal[f])
                bal[f] = res.balance;
            if (res.balance > st->flow_balance) {
                st->flow_balance = res.balance;
                st->worst_balance_frame = f;
            }
            if (res.balance > o->balance_warn)
                st->balance_warnings++;
            if (f == 0 && o->matrix_market &&
                dir == (o->direction == FLOW_DIR_X ? FLOW_DIR_X : FLOW_DIR_Y)) {
                double kf = dir == FLOW_DIR_Y ? Hh / (ax * t) : W / (ay * t);
                if (flow_write_matrix_market(solver[dir], o->matrix_market, kf, serr,
                                             sizeof serr) != DEM_OK) {
                    snprintf(err, errlen, "%s", serr);
                    goto out_frames;
                }
                mm_written = 1;
            }
        }
    }
    if (o->matrix_market && !mm_written) {
        snprintf(err, errlen, "%s: --matrix-market %s: frame 0 has no inlet-outlet path, no "
                 "system to write", src, o->matrix_market);
        goto out_frames;
    }
    st->seconds_solve = dem_seconds() - t1;
    st->frames = nframe;
    dem_section *pm = dem_new_section(
        s, "permeability", "frame:i kyy:f kxx:f kyy_rel:f kxx_rel:f flow_balance:f",
        nframe - ncollapsed);
    for (size_t f = 0, row = 0; f < nframe; f++) {
        if (collapsed[f])
            continue;
        size_t rw = row++;
        DEM_I(pm, rw, 0) = (int64_t)f;
        for (int dir = 0; dir < 2; dir++) {
            double k = kk[2 * f + (size_t)dir], k0 = kk[(size_t)dir];
            DEM_F(pm, rw, 1 + dir) = k;
            double rel = 0;
            if (k0 > 0)
                rel = k / k0;
            else if (want[dir])
                st->zero_k0[dir] = 1;
            DEM_F(pm, rw, 3 + dir) = rel;
        }
        DEM_F(pm, rw, 5) = bal[f];
    }
    free(collapsed);
    collapsed = NULL;
    write_pressures(s, pp, nframe, pn.npore);
    st->kyy = kk[0];
    st->kxx = kk[1];
    st->kyy_final = kk[2 * (nframe - 1)];
    st->kxx_final = kk[2 * (nframe - 1) + 1];
    dem_set(s, "flow_direction", o->direction == FLOW_DIR_Y ? "y" : o->direction == FLOW_DIR_X ? "x" : "both");
    dem_set_double(s, "flow_layer_thickness", t);
    dem_set(s, "flow_darcy_section", o->darcy_section == FLOW_SECTION_BOX ? "box" : "span");
    dem_set(s, "flow_units", "mm^2");
    dem_set_double(s, "flow_radius_factor", o->radius_factor);
    dem_set_double(s, "flow_length_factor", o->length_factor);
    rc = DEM_OK;
    goto out_frames_rc;
out_frames:
    rc = DEM_EDATA;
out_frames_rc:
    free(collapsed);
    for (int dir = 0; dir < 2; dir++)
        if (solver[dir]) {
            st->analyses += flow_solver_analyses(solver[dir]);
            st->factorizations += flow_solver_factorizations(solver[dir]);
            st->iterations += flow_solver_iterations(solver[dir]);
        }
    free(kk);
    free(bal);
    free(pp);
    free(pnode);
out:
    for (int dir = 0; dir < 2; dir++)
        flow_solver_free(solver[dir]);
    flow_network_free(&net);
    free(radius);
    free(length);
    free(ux);
    free(uy);
    free(map);
    free(broken);
    pore_network_free(&pn);
    frame_input_free(&fi);
    grain_set_free(&g);
    bond_set_free(&b);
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
