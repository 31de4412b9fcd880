/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The pore network (see pore.h): faces of the planar bond graph by the
 * half-edge traversal, conduits across bonds, nested islands, deformed
 * conduit geometry and the coalescence of pores around broken grains. */
#include "pore.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "util.h"

typedef struct {
    int64_t lo, hi, bond;
} pair_key;

static int cmp_pair(const void *p, const void *q)
{
    const pair_key *a = p, *b = q;
    if (a->lo != b->lo)
        return a->lo < b->lo ? -1 : 1;
    if (a->hi != b->hi)
        return a->hi < b->hi ? -1 : 1;
    return (a->bond > b->bond) - (a->bond < b->bond);
}

/* The half-edge structure of the grain-grain bond graph. */
typedef struct {
    size_t ne;          /* edges (grain-grain bonds) */
    int64_t *edge_bond; /* edge -> bond id */
    int64_t *tail;      /* half-edge h: 2e is a->b, 2e+1 is b->a */
    int64_t *start;     /* per grain: first outgoing half-edge in rot[] (ngrain+1) */
    int64_t *rot;       /* outgoing half-edges of each grain, counter-clockwise */
    int64_t *pos;       /* half-edge -> its index within its tail's rotation */
} halfedges;

static int64_t he_head(const halfedges *H, int64_t h) { return H->tail[h ^ 1]; }

/* The half-edge after h along the face on the left of h: at the head v,
 * the outgoing half-edge just clockwise of the twin of h. */
static int64_t he_next(const halfedges *H, int64_t h)
{
    int64_t v = he_head(H, h);
    int64_t t = h ^ 1;
    int64_t d = H->start[v + 1] - H->start[v];
    int64_t i = H->pos[t];
    return H->rot[H->start[v] + (i + d - 1) % d];
}

/* A half-edge with its direction, for the rotation sort around a vertex:
 * by angle, ties by half-edge (the order in which they are filled in). */
typedef struct {
    double angle;
    int64_t h;
} angle_key;

static int cmp_angle(const void *p, const void *q)
{
    const angle_key *a = p, *b = q;
    if (a->angle != b->angle)
        return (a->angle > b->angle) - (a->angle < b->angle);
    return (a->h > b->h) - (a->h < b->h);
}

/* Ray-casting test of (px,py) against the closed polyline of cycle
 * starting at half-edge h0 with len half-edges. */
static int point_in_cycle(const halfedges *H, const grain_set *g, int64_t h0, int64_t len,
                          double px, double py)
{
    int inside = 0;
    int64_t h = h0;
    for (int64_t k = 0; k < len; k++) {
        int64_t u = H->tail[h], v = he_head(H, h);
        double x1 = g->x[u], y1 = g->y[u], x2 = g->x[v], y2 = g->y[v];
        if ((y1 > py) != (y2 > py)) {
            double xc = x1 + (py - y1) * (x2 - x1) / (y2 - y1);
            if (px < xc)
                inside = !inside;
        }
        h = he_next(H, h);
    }
    return inside;
}

/* Nearest wall of a point in the box [0,W] x [0,H]; ties go to the first
 * of bottom, top, left, right. */
static int64_t nearest_wall(double x, double y, double W, double Hb)
{
    double d[4] = {y, Hb - y, x, W - x};
    int64_t code[4] = {WALL_BOTTOM, WALL_TOP, WALL_LEFT, WALL_RIGHT};
    int best = 0;
    for (int k = 1; k < 4; k++)
        if (d[k] < d[best])
            best = k;
    return code[best];
}

void pore_network_span(const grain_set *g, const bond_set *b, const double *ux, const double *uy,
                       double box[4])
{
    double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
    for (size_t k = 0; k < b->n; k++) {
        if (b->b[k] < 0)
            continue;
        int64_t ends[2] = {b->a[k], b->b[k]};
        for (int e = 0; e < 2; e++) {
            size_t i = (size_t)ends[e];
            double x = g->x[i] + (ux ? ux[i] : 0), y = g->y[i] + (uy ? uy[i] : 0);
            x0 = fmin(x0, x), x1 = fmax(x1, x), y0 = fmin(y0, y), y1 = fmax(y1, y);
        }
    }
    box[0] = x0, box[1] = x1, box[2] = y0, box[3] = y1;
}

void pore_walls_by_span(pore_network *pn, const grain_set *g, const bond_set *b)
{
    double box[4];
    pore_network_span(g, b, NULL, NULL, box);
    double x0 = box[0], x1 = box[1], y0 = box[2], y1 = box[3];
    for (size_t c = 0; c < pn->nconduit; c++) {
        if (pn->pore_b[c] >= 0)
            continue;
        size_t i = (size_t)pn->bond[c];
        int64_t a = b->a[i], bb = b->b[i];
        double mx = 0.5 * (g->x[a] + g->x[bb]), my = 0.5 * (g->y[a] + g->y[bb]);
        pn->pore_b[c] = nearest_wall(mx - x0, my - y0, x1 - x0, y1 - y0);
    }
}

/* Step: consistency of the bond graph's edges: no bond between coincident
 * centres, no two bonds between the same grains (either would make the
 * rotation order ambiguous).  DEM_OK, or DEM_EDATA with the message. */
static dem_status check_edges(const halfedges *H, const grain_set *g, const bond_set *b,
                              char *err, size_t errlen)
{
    size_t ne = H->ne;
    pair_key *pk = xmalloc_array(ne, sizeof *pk);
    for (size_t e = 0; e < ne; e++) {
        int64_t i = H->edge_bond[e], a = b->a[i], c = b->b[i];
        if (g->x[a] == g->x[c] && g->y[a] == g->y[c]) {
            snprintf(err, errlen, "bond %lld joins grains %lld and %lld whose centres coincide",
                     (long long)i, (long long)a, (long long)c);
            free(pk);
            return DEM_EDATA;
        }
        pk[e].lo = a < c ? a : c;
        pk[e].hi = a < c ? c : a;
        pk[e].bond = i;
    }
    qsort(pk, ne, sizeof *pk, cmp_pair);
    for (size_t e = 1; e < ne; e++)
        if (pk[e].lo == pk[e - 1].lo && pk[e].hi == pk[e - 1].hi) {
            snprintf(err, errlen, "bonds %lld and %lld both join grains %lld and %lld",
                     (long long)pk[e - 1].bond, (long long)pk[e].bond, (long long)pk[e].lo,
                     (long long)pk[e].hi);
            free(pk);
            return DEM_EDATA;
        }
    free(pk);

    return DEM_OK;
}

/* Step: the half-edges (2e from a to b, 2e+1 back) and the
 * counter-clockwise rotation of the half-edges at every grain. */
static void build_rotation(halfedges *H, const grain_set *g, const bond_set *b)
{
    size_t ng = g->n, ne = H->ne, nh = 2 * ne;
    H->tail = xmalloc_array(nh, sizeof *H->tail);
    double *ang = xmalloc_array(nh, sizeof *ang);
    H->start = xcalloc(ng + 1, sizeof *H->start);
    for (size_t e = 0; e < ne; e++) {
        int64_t i = H->edge_bond[e], a = b->a[i], c = b->b[i];
        H->tail[2 * e] = a;
        H->tail[2 * e + 1] = c;
        ang[2 * e] = atan2(g->y[c] - g->y[a], g->x[c] - g->x[a]);
        ang[2 * e + 1] = atan2(g->y[a] - g->y[c], g->x[a] - g->x[c]);
        H->start[a + 1]++;
        H->start[c + 1]++;
    }
    for (size_t v = 0; v < ng; v++)
        H->start[v + 1] += H->start[v];
    H->rot = xmalloc_array(nh, sizeof *H->rot);
    int64_t *fill = xmalloc_array(ng, sizeof *fill);
    memcpy(fill, H->start, ng * sizeof *fill);
    for (size_t h = 0; h < nh; h++)
        H->rot[fill[H->tail[h]]++] = (int64_t)h;
    free(fill);
    angle_key *key = xmalloc_array(nh, sizeof *key);
    for (size_t v = 0; v < ng; v++) {
        int64_t s0 = H->start[v], d = H->start[v + 1] - s0;
        if (d < 2)
            continue;
        for (int64_t k = 0; k < d; k++) {
            key[k].h = H->rot[s0 + k];
            key[k].angle = ang[key[k].h];
        }
        qsort(key, (size_t)d, sizeof *key, cmp_angle);
        for (int64_t k = 0; k < d; k++)
            H->rot[s0 + k] = key[k].h;
    }
    free(key);
    free(ang);
    H->pos = xmalloc_array(nh, sizeof *H->pos);
    for (size_t v = 0; v < ng; v++)
        for (int64_t k = H->start[v]; k < H->start[v + 1]; k++)
            H->pos[H->rot[k]] = k - H->start[v];

}

/* The face cycles of the rotation system: per cycle its first half-edge,
 * length, signed area, centroid and bounding box; per half-edge its cycle. */
typedef struct {
    size_t n;
    int64_t *of; /* half-edge -> cycle */
    int64_t *start, *len;
    double *area, *cx, *cy, *box; /* box: x0 x1 y0 y1 per cycle */
} face_cycles;

/* Step: the face cycles, with signed area and first moments about a local
 * origin. */
static void trace_faces(const halfedges *Hp, const grain_set *g, face_cycles *fc)
{
    const halfedges H = *Hp;
    size_t nh = 2 * H.ne;
    int64_t *cyc = xmalloc_array(nh, sizeof *cyc);
    for (size_t h = 0; h < nh; h++)
        cyc[h] = -1;
    size_t ncyc = 0, cap = 16;
    int64_t *cstart = xmalloc_array(cap, sizeof *cstart), *clen = xmalloc_array(cap, sizeof *clen);
    double *carea = xmalloc_array(cap, sizeof *carea), *ccx = xmalloc_array(cap, sizeof *ccx),
           *ccy = xmalloc_array(cap, sizeof *ccy), *cbox = xmalloc_array(4 * cap, sizeof *cbox);
    for (size_t h0 = 0; h0 < nh; h0++) {
        if (cyc[h0] >= 0)
            continue;
        if (ncyc == cap) {
            cap *= 2;
            cstart = xrealloc(cstart, cap * sizeof *cstart);
            clen = xrealloc(clen, cap * sizeof *clen);
            carea = xrealloc(carea, cap * sizeof *carea);
            ccx = xrealloc(ccx, cap * sizeof *ccx);
            ccy = xrealloc(ccy, cap * sizeof *ccy);
            cbox = xrealloc(cbox, 4 * cap * sizeof *cbox);
        }
        double ox = g->x[H.tail[h0]], oy = g->y[H.tail[h0]];
        double a2 = 0, mx = 0, my = 0;
        double x0 = ox, x1 = ox, y0 = oy, y1 = oy;
        int64_t h = (int64_t)h0, len = 0;
        do {
            cyc[h] = (int64_t)ncyc;
            int64_t u = H.tail[h], v = he_head(&H, h);
            double xu = g->x[u] - ox, yu = g->y[u] - oy, xv = g->x[v] - ox, yv = g->y[v] - oy;
            double cr = xu * yv - xv * yu;
            a2 += cr;
            mx += (xu + xv) * cr;
            my += (yu + yv) * cr;
            if (g->x[v] < x0) x0 = g->x[v];
            if (g->x[v] > x1) x1 = g->x[v];
            if (g->y[v] < y0) y0 = g->y[v];
            if (g->y[v] > y1) y1 = g->y[v];
            len++;
            h = he_next(&H, h);
        } while (h != (int64_t)h0);
        cstart[ncyc] = (int64_t)h0;
        clen[ncyc] = len;
        carea[ncyc] = 0.5 * a2;
        /* Polygon centroid (1/(6A)) sum (x_i + x_j) cross_ij, shifted back. */
        ccx[ncyc] = a2 != 0 ? ox + mx / (3 * a2) : ox;
        ccy[ncyc] = a2 != 0 ? oy + my / (3 * a2) : oy;
        cbox[4 * ncyc] = x0;
        cbox[4 * ncyc + 1] = x1;
        cbox[4 * ncyc + 2] = y0;
        cbox[4 * ncyc + 3] = y1;
        ncyc++;
    }
    fc->n = ncyc;
    fc->of = cyc;
    fc->start = cstart;
    fc->len = clen;
    fc->area = carea;
    fc->cx = ccx;
    fc->cy = ccy;
    fc->box = cbox;
}

/* The connected components of the bond graph: per grain its component (-1
 * for a grain without a grain-grain bond); per component its vertices,
 * edges, face cycles and outer cycle (the one of smallest signed area:
 * bounded faces are counter-clockwise with positive area, the outer
 * boundary clockwise or of zero area); per cycle its component. */
typedef struct {
    size_t n, nvert;
    int64_t *of;
    int64_t *nv, *ne, *nf, *outer;
    int64_t *cyc_comp;
} components;

static void components_free(components *cp)
{
    free(cp->of);
    free(cp->nv);
    free(cp->ne);
    free(cp->nf);
    free(cp->outer);
    free(cp->cyc_comp);
}

static void face_cycles_free(face_cycles *fc)
{
    free(fc->of);
    free(fc->start);
    free(fc->len);
    free(fc->area);
    free(fc->cx);
    free(fc->cy);
    free(fc->box);
}

/* Step: the connected components, their counts and outer cycles. */
static void find_components(const halfedges *H, const grain_set *g, const face_cycles *fc,
                            components *cp)
{
    size_t ng = g->n, ne = H->ne;
    int64_t *parent = xmalloc_array(ng, sizeof *parent);
    for (size_t v = 0; v < ng; v++)
        parent[v] = (int64_t)v;
    for (size_t e = 0; e < ne; e++)
        uf_union(parent, H->tail[2 * e], H->tail[2 * e + 1]);
    int64_t *comp_of = xmalloc_array(ng, sizeof *comp_of);
    size_t ncomp = 0, nvert = 0;
    for (size_t v = 0; v < ng; v++)
        comp_of[v] = -1;
    for (size_t v = 0; v < ng; v++) {
        if (H->start[v + 1] == H->start[v])
            continue;
        nvert++;
        int64_t r = uf_find(parent, (int64_t)v);
        if (comp_of[r] < 0)
            comp_of[r] = (int64_t)ncomp++;
        comp_of[v] = comp_of[r];
    }
    free(parent);
    size_t nc1 = ncomp ? ncomp : 1;
    int64_t *cv = xcalloc(nc1, sizeof *cv), *cedge = xcalloc(nc1, sizeof *cedge),
            *cf = xcalloc(nc1, sizeof *cf), *outer = xmalloc_array(ncomp, sizeof *outer);
    for (size_t k = 0; k < ncomp; k++)
        outer[k] = -1;
    for (size_t v = 0; v < ng; v++)
        if (comp_of[v] >= 0)
            cv[comp_of[v]]++;
    for (size_t e = 0; e < ne; e++)
        cedge[comp_of[H->tail[2 * e]]]++;
    int64_t *cyc_comp = xmalloc_array(fc->n, sizeof *cyc_comp);
    for (size_t c = 0; c < fc->n; c++) {
        int64_t k = comp_of[H->tail[fc->start[c]]];
        cyc_comp[c] = k;
        cf[k]++;
        if (outer[k] < 0 || fc->area[c] < fc->area[outer[k]])
            outer[k] = (int64_t)c;
    }
    *cp = (components){.n = ncomp, .nvert = nvert, .of = comp_of, .nv = cv, .ne = cedge,
                       .nf = cf, .outer = outer, .cyc_comp = cyc_comp};
}

/* Step: planarity.  A straight-line drawing without crossings gives a
 * rotation system of genus 0 (V - E + F = 2 per component). */
static dem_status check_planar(const halfedges *H, const face_cycles *fc, const components *cp,
                               char *err, size_t errlen)
{
    for (size_t k = 0; k < cp->n; k++)
        if (cp->nv[k] - cp->ne[k] + cp->nf[k] != 2) {
            int64_t c = cp->outer[k];
            snprintf(err, errlen,
                     "bonds cross: the bond graph is not planar (component near grain %lld: "
                     "V - E + F = %lld, not 2)",
                     (long long)H->tail[fc->start[c]],
                     (long long)(cp->nv[k] - cp->ne[k] + cp->nf[k]));
            return DEM_EDATA;
        }
    return DEM_OK;
}

/* The pores being built: cycle -> pore (PORE_OUTSIDE for an outer cycle,
 * or an island's outer cycle the pore that holds it), pore -> its cycle,
 * and the first moments of area of each pore (area times centroid). */
typedef struct {
    int64_t *cyc_pore, *pore_cyc;
    double *mx, *my;
} pore_faces;

static void pore_faces_free(pore_faces *pf)
{
    free(pf->cyc_pore);
    free(pf->pore_cyc);
    free(pf->mx);
    free(pf->my);
}

/* Step: every bounded face a pore, numbered in cycle order, with its area
 * and first moments; every face but the outer ones must have positive
 * area (else bonds cross). */
static dem_status number_pores(const halfedges *H, const grain_set *g, const face_cycles *fc,
                               const components *cp, pore_network *pn, pore_faces *pf,
                               char *err, size_t errlen)
{
    size_t ncyc = fc->n;
    pf->cyc_pore = xmalloc_array(ncyc, sizeof *pf->cyc_pore);
    size_t npore = 0;
    for (size_t c = 0; c < ncyc; c++) {
        if (cp->outer[cp->cyc_comp[c]] == (int64_t)c) {
            pf->cyc_pore[c] = PORE_OUTSIDE;
            continue;
        }
        if (!(fc->area[c] > 0)) {
            int64_t u = H->tail[fc->start[c]];
            snprintf(err, errlen,
                     "bonds cross near grain %lld (%g, %g): a face of the bond graph has area %g",
                     (long long)u, g->x[u], g->y[u], fc->area[c]);
            return DEM_EDATA;
        }
        pf->cyc_pore[c] = (int64_t)npore++;
    }
    pf->pore_cyc = xmalloc_array(npore, sizeof *pf->pore_cyc);
    for (size_t c = 0; c < ncyc; c++)
        if (pf->cyc_pore[c] >= 0)
            pf->pore_cyc[pf->cyc_pore[c]] = (int64_t)c;
    pn->npore = npore;
    pn->x = xmalloc_array(npore, sizeof *pn->x);
    pn->y = xmalloc_array(npore, sizeof *pn->y);
    pn->area = xmalloc_array(npore, sizeof *pn->area);
    pf->mx = xmalloc_array(npore, sizeof *pf->mx);
    pf->my = xmalloc_array(npore, sizeof *pf->my);
    for (size_t p = 0; p < npore; p++) {
        int64_t c = pf->pore_cyc[p];
        pn->area[p] = fc->area[c];
        pf->mx[p] = fc->area[c] * fc->cx[c];
        pf->my[p] = fc->area[c] * fc->cy[c];
    }
    return DEM_OK;
}

/* Step: islands, a component inside a pore of another component.  Its
 * outer boundary is a hole of that pore, so the conduits across its outer
 * bonds end in that pore, not at a wall.  The containing pore is the
 * smallest one (of another component) whose polygon holds a vertex of the
 * island; candidates come from a uniform grid of pore boxes. */
static void attach_islands(const halfedges *H, const grain_set *g, const face_cycles *fc,
                           const components *cp, pore_network *pn, pore_faces *pf)
{
    size_t npore = pn->npore, ncomp = cp->n;
    if (!(ncomp > 1 && npore > 0))
        return;
    const double *cbox = fc->box, *carea = fc->area;
    const int64_t *pore_cyc = pf->pore_cyc;
    double X0 = INFINITY, X1 = -INFINITY, Y0 = INFINITY, Y1 = -INFINITY;
    for (size_t p = 0; p < npore; p++) {
        const double *bx = cbox + 4 * pore_cyc[p];
        if (bx[0] < X0) X0 = bx[0];
        if (bx[1] > X1) X1 = bx[1];
        if (bx[2] < Y0) Y0 = bx[2];
        if (bx[3] > Y1) Y1 = bx[3];
    }
    int64_t G = (int64_t)ceil(sqrt((double)npore));
    if (G < 1)
        G = 1;
    double sx = (X1 - X0) / (double)G, sy = (Y1 - Y0) / (double)G;
    if (!(sx > 0)) sx = 1;
    if (!(sy > 0)) sy = 1;
#define CELL_X(x) ((int64_t)fmin((double)(G - 1), fmax(0.0, floor(((x) - X0) / sx))))
#define CELL_Y(y) ((int64_t)fmin((double)(G - 1), fmax(0.0, floor(((y) - Y0) / sy))))
    /* the grid of pore boxes: pores of cell q at items[cstartg[q] ..
     * cstartg[q + 1]) */
    int64_t *cstartg = xcalloc((size_t)(G * G + 1), sizeof *cstartg);
    for (size_t p = 0; p < npore; p++) {
        const double *bx = cbox + 4 * pore_cyc[p];
        for (int64_t iy = CELL_Y(bx[2]); iy <= CELL_Y(bx[3]); iy++)
            for (int64_t ix = CELL_X(bx[0]); ix <= CELL_X(bx[1]); ix++)
                cstartg[iy * G + ix + 1]++;
    }
    for (int64_t q = 0; q < G * G; q++)
        cstartg[q + 1] += cstartg[q];
    int64_t *cur = xmalloc_array((size_t)(G * G), sizeof *cur);
    memcpy(cur, cstartg, (size_t)(G * G) * sizeof *cur);
    int64_t *items = xmalloc_array((size_t)(cstartg[G * G] ? cstartg[G * G] : 1), sizeof *items);
    for (size_t p = 0; p < npore; p++) {
        const double *bx = cbox + 4 * pore_cyc[p];
        for (int64_t iy = CELL_Y(bx[2]); iy <= CELL_Y(bx[3]); iy++)
            for (int64_t ix = CELL_X(bx[0]); ix <= CELL_X(bx[1]); ix++)
                items[cur[iy * G + ix]++] = (int64_t)p;
    }
    for (size_t k = 0; k < ncomp; k++) {
        int64_t oc = cp->outer[k];
        int64_t v = H->tail[fc->start[oc]];
        double px = g->x[v], py = g->y[v];
        if (px < X0 || px > X1 || py < Y0 || py > Y1)
            continue;
        int64_t q = CELL_Y(py) * G + CELL_X(px);
        int64_t best = -1;
        for (int64_t t = cstartg[q]; t < cstartg[q + 1]; t++) {
            int64_t p = items[t], c = pore_cyc[p];
            const double *bx = cbox + 4 * c;
            if (cp->cyc_comp[c] == (int64_t)k || px < bx[0] || px > bx[1] || py < bx[2] ||
                py > bx[3])
                continue;
            if (best >= 0 && carea[c] >= carea[pore_cyc[best]])
                continue;
            if (point_in_cycle(H, g, fc->start[c], fc->len[c], px, py))
                best = p;
        }
        if (best >= 0) {
            pf->cyc_pore[oc] = best;
            pn->area[best] += carea[oc];
            pf->mx[best] += carea[oc] * fc->cx[oc];
            pf->my[best] += carea[oc] * fc->cy[oc];
            pn->nisland++;
        }
    }
    free(cur);
    free(items);
    free(cstartg);
#undef CELL_X
#undef CELL_Y
}

/* Step: the faces on both sides of every bond, and one conduit across each
 * bond with different faces on its sides (to the nearest wall of the box
 * when one side is outside). */
static void build_conduits(const halfedges *H, const grain_set *g, const bond_set *b,
                           const face_cycles *fc, const pore_faces *pf, pore_network *pn)
{
    size_t nb = b->n, ne = H->ne;
    pn->nbond = nb;
    pn->face_left = xmalloc_array(nb, sizeof *pn->face_left);
    pn->face_right = xmalloc_array(nb, sizeof *pn->face_right);
    pn->bond_conduit = xmalloc_array(nb, sizeof *pn->bond_conduit);
    for (size_t i = 0; i < nb; i++) {
        pn->face_left[i] = pn->face_right[i] = PORE_NOT_A_FACE;
        pn->bond_conduit[i] = -1;
    }
    pn->bond = xmalloc_array(ne, sizeof *pn->bond);
    pn->pore_a = xmalloc_array(ne, sizeof *pn->pore_a);
    pn->pore_b = xmalloc_array(ne, sizeof *pn->pore_b);
    for (size_t e = 0; e < ne; e++) {
        int64_t i = H->edge_bond[e];
        int64_t fl = pf->cyc_pore[fc->of[2 * e]], fr = pf->cyc_pore[fc->of[2 * e + 1]];
        pn->face_left[i] = fl;
        pn->face_right[i] = fr;
        if (fl == fr)
            continue; /* a dangling bond or a bridge: joins a face to itself */
        size_t c = pn->nconduit++;
        pn->bond[c] = i;
        pn->bond_conduit[i] = (int64_t)c;
        if (fl >= 0 && fr >= 0) {
            pn->pore_a[c] = fl;
            pn->pore_b[c] = fr;
        } else {
            int64_t a = b->a[i], bb = b->b[i];
            pn->pore_a[c] = fl >= 0 ? fl : fr;
            pn->pore_b[c] = nearest_wall(0.5 * (g->x[a] + g->x[bb]), 0.5 * (g->y[a] + g->y[bb]),
                                         g->box_width, g->box_height);
        }
    }
}

dem_status pore_network_build(pore_network *pn, const grain_set *g, const bond_set *b,
                              char *err, size_t errlen)
{
    memset(pn, 0, sizeof *pn);
    size_t nb = b->n;
    halfedges H;
    memset(&H, 0, sizeof H);
    face_cycles fc;
    memset(&fc, 0, sizeof fc);
    components cp;
    memset(&cp, 0, sizeof cp);
    pore_faces pf;
    memset(&pf, 0, sizeof pf);

    /* Edges: the grain-grain bonds. */
    H.edge_bond = xmalloc_array(nb, sizeof *H.edge_bond);
    for (size_t i = 0; i < nb; i++)
        if (b->b[i] >= 0)
            H.edge_bond[H.ne++] = (int64_t)i;
    dem_status rc = check_edges(&H, g, b, err, errlen);
    if (rc == DEM_OK) {
        build_rotation(&H, g, b);
        trace_faces(&H, g, &fc);
        find_components(&H, g, &fc, &cp);
        rc = check_planar(&H, &fc, &cp, err, errlen);
    }
    if (rc == DEM_OK)
        rc = number_pores(&H, g, &fc, &cp, pn, &pf, err, errlen);
    if (rc == DEM_OK) {
        attach_islands(&H, g, &fc, &cp, pn, &pf);
        for (size_t p = 0; p < pn->npore; p++) {
            pn->x[p] = pf.mx[p] / pn->area[p];
            pn->y[p] = pf.my[p] / pn->area[p];
        }
        build_conduits(&H, g, b, &fc, &pf, pn);
        pn->nvertex = cp.nvert;
        pn->nedge = H.ne;
        pn->ncomponent = cp.n;
    }
    pore_faces_free(&pf);
    components_free(&cp);
    face_cycles_free(&fc);
    free(H.edge_bond);
    free(H.tail);
    free(H.start);
    free(H.rot);
    free(H.pos);
    if (rc != DEM_OK)
        pore_network_free(pn);
    return rc;
}

void pore_network_free(pore_network *pn)
{
    free(pn->x);
    free(pn->y);
    free(pn->area);
    free(pn->bond);
    free(pn->pore_a);
    free(pn->pore_b);
    free(pn->face_left);
    free(pn->face_right);
    free(pn->bond_conduit);
    memset(pn, 0, sizeof *pn);
}

void pore_conduit_geometry(const pore_network *pn, const grain_set *g, const bond_set *b,
                           const double *ux, const double *uy, double radius_factor,
                           double length_factor, double *radius, double *length)
{
    for (size_t c = 0; c < pn->nconduit; c++) {
        int64_t i = pn->bond[c], a = b->a[i], bb = b->b[i];
        double dn = 0;
        if (ux) {
            double nx = g->x[bb] - g->x[a], ny = g->y[bb] - g->y[a];
            double d = hypot(nx, ny);
            nx /= d;
            ny /= d;
            dn = (ux[bb] - ux[a]) * nx + (uy[bb] - uy[a]) * ny;
        }
        double lp = b->length[i] + dn; /* deformed bond length L + dn */
        radius[c] = lp > 0 ? radius_factor * lp : 0;
        length[c] = length_factor * b->width[i];
    }
}

void pore_conduit_geometry_updated(const pore_network *pn, const grain_set *g, const bond_set *b,
                                   const double *ux, const double *uy, double radius_factor,
                                   double length_factor, double *radius, double *length)
{
    for (size_t c = 0; c < pn->nconduit; c++) {
        int64_t i = pn->bond[c], a = b->a[i], bb = b->b[i];
        double dn = 0;
        if (ux) {
            /* d0 the packed line of centres, D = u_b - u_a, d = d0 + D the
             * deformed one: dn = |d| - |d0|, the change of the centre
             * distance along the deformed direction d / |d|, written as
             * (2 d0.D + D.D) / (|d| + |d0|) so that a small change keeps
             * its digits (as lib/large.c's spring length). */
            double d0x = g->x[bb] - g->x[a], d0y = g->y[bb] - g->y[a];
            double Dx = ux[bb] - ux[a], Dy = uy[bb] - uy[a];
            double c0 = hypot(d0x, d0y), d = hypot(d0x + Dx, d0y + Dy);
            dn = (2 * (d0x * Dx + d0y * Dy) + Dx * Dx + Dy * Dy) / (d + c0);
        }
        double lp = b->length[i] + dn; /* deformed bond length L + dn */
        radius[c] = lp > 0 ? radius_factor * lp : 0;
        length[c] = length_factor * b->width[i];
    }
}

double pore_conductance(double radius, double length)
{
    if (!(radius > 0))
        return 0;
    double r2 = radius * radius;
    return 3.14159265358979323846 * r2 * r2 / (8 * length); /* Eq. 4, Hagen-Poiseuille with mu = 1 */
}

size_t pore_coalesce(const pore_network *pn, const bond_set *b, const unsigned char *broken,
                     int64_t *map)
{
    size_t np = pn->npore;
    if (!broken) {
        for (size_t p = 0; p < np; p++)
            map[p] = (int64_t)p;
        return np;
    }
    int64_t *parent = xmalloc_array(np, sizeof *parent);
    for (size_t p = 0; p < np; p++)
        parent[p] = (int64_t)p;
    for (size_t i = 0; i < pn->nbond; i++) {
        if (b->b[i] < 0 || !(broken[b->a[i]] || broken[b->b[i]]))
            continue;
        int64_t fl = pn->face_left[i], fr = pn->face_right[i];
        if (fl >= 0 && fr >= 0)
            uf_union(parent, fl, fr);
    }
    /* Roots are the smallest member of their set, so numbering in
     * increasing pore order meets each root before its members. */
    size_t n = 0;
    for (size_t p = 0; p < np; p++) {
        int64_t r = uf_find(parent, (int64_t)p);
        map[p] = r == (int64_t)p ? (int64_t)n++ : map[r];
    }
    free(parent);
    return n;
}

void pore_flow_network(const pore_network *pn, const int64_t *map, size_t nmerged,
                       const double *radius, const double *length, flow_network *net)
{
    size_t m = 0;
    for (size_t c = 0; c < pn->nconduit; c++)
        if (pn->pore_b[c] < 0 || map[pn->pore_a[c]] != map[pn->pore_b[c]])
            m++;
    flow_network_alloc(net, nmerged, m);
    m = 0;
    for (size_t c = 0; c < pn->nconduit; c++) {
        int64_t a = map[pn->pore_a[c]];
        int64_t bb = pn->pore_b[c] < 0 ? pn->pore_b[c] : map[pn->pore_b[c]];
        if (a == bb)
            continue; /* the coalesced pore joined to itself */
        net->a[m] = a;
        net->b[m] = bb;
        net->g[m] = pore_conductance(radius[c], length[c]);
        m++;
    }
}
