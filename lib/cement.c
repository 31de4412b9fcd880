/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Cement bonds between grains and to the walls (cement.h): candidate bonds
 * from overlapping layer circles (cell list over the centres), crossing
 * pairs from a cell list over the bond midpoints, then a greedy planar
 * selection in a fixed order of preference.  docs/MODEL-pack-cement.md. */
#include "cement.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "cells.h"
#include "util.h"

double cement_lens_width(double Ra, double Rb, double d)
{
    if (!(d < Ra + Rb))
        return 0;
    double big = Ra > Rb ? Ra : Rb, small = Ra > Rb ? Rb : Ra;
    /* The chord is the widest part of the lens only while it lies between
     * the two centres; past that the smaller circle's diameter is. */
    if (d * d <= (big - small) * (big + small))
        return 2 * small;
    /* Common chord of two circles (Fig. 5): with a = (d^2 + Ra^2 - Rb^2) / 2d
     * the half chord is sqrt(Ra^2 - a^2); the factored form below is the
     * same quantity without the cancellation near tangency. */
    double q = (Ra + Rb - d) * (d - Ra + Rb) * (d + Ra - Rb) * (Ra + Rb + d);
    return q > 0 ? sqrt(q) / d : 0;
}

double cement_wall_width(double R, double h)
{
    if (!(h < R))
        return 0;
    return 2 * sqrt((R - h) * (R + h));
}

/* Twice the signed area of the triangle (a, b, c). */
static double orient(double ax, double ay, double bx, double by, double cx, double cy)
{
    return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
}

/* c on the segment a-b, given that the three are collinear. */
static int within(double ax, double ay, double bx, double by, double cx, double cy)
{
    return cx >= fmin(ax, bx) && cx <= fmax(ax, bx) && cy >= fmin(ay, by) && cy <= fmax(ay, by);
}

static int sgn(double v) { return (v > 0) - (v < 0); }

int segments_cross(double p1x, double p1y, double p2x, double p2y, double q1x, double q1y,
                   double q2x, double q2y)
{
    int o1 = sgn(orient(p1x, p1y, p2x, p2y, q1x, q1y));
    int o2 = sgn(orient(p1x, p1y, p2x, p2y, q2x, q2y));
    int o3 = sgn(orient(q1x, q1y, q2x, q2y, p1x, p1y));
    int o4 = sgn(orient(q1x, q1y, q2x, q2y, p2x, p2y));
    if (o1 * o2 < 0 && o3 * o4 < 0)
        return 1;
    if (o1 == 0 && within(p1x, p1y, p2x, p2y, q1x, q1y))
        return 1;
    if (o2 == 0 && within(p1x, p1y, p2x, p2y, q2x, q2y))
        return 1;
    if (o3 == 0 && within(q1x, q1y, q2x, q2y, p1x, p1y))
        return 1;
    if (o4 == 0 && within(q1x, q1y, q2x, q2y, p2x, p2y))
        return 1;
    return 0;
}

/* Segment of a bond from grain a to b (grain or wall code). */
static void segment_of(const grain_set *g, int64_t a, int64_t b, double seg[4])
{
    seg[0] = g->x[a];
    seg[1] = g->y[a];
    switch (b) {
    case WALL_BOTTOM:
        seg[2] = g->x[a];
        seg[3] = 0;
        break;
    case WALL_TOP:
        seg[2] = g->x[a];
        seg[3] = g->box_height;
        break;
    case WALL_LEFT:
        seg[2] = 0;
        seg[3] = g->y[a];
        break;
    case WALL_RIGHT:
        seg[2] = g->box_width;
        seg[3] = g->y[a];
        break;
    default:
        seg[2] = g->x[b];
        seg[3] = g->y[b];
    }
}

static int share_grain(int64_t a1, int64_t b1, int64_t a2, int64_t b2)
{
    return a1 == a2 || (b1 >= 0 && (b1 == a2 || b1 == b2)) || (b2 >= 0 && b2 == a1);
}

/* Do two bond segments conflict?  Bonds meeting at a common grain centre
 * only conflict when they run along each other (collinear, the far end of
 * one on the other); otherwise the closed segments must not meet. */
static int segments_conflict(int shared, const double s[4], const double t[4])
{
    if (!shared)
        return segments_cross(s[0], s[1], s[2], s[3], t[0], t[1], t[2], t[3]);
    /* Find the common end point and the two far ends. */
    double cx, cy, px, py, qx, qy;
    if (s[0] == t[0] && s[1] == t[1]) {
        cx = s[0], cy = s[1], px = s[2], py = s[3], qx = t[2], qy = t[3];
    } else if (s[0] == t[2] && s[1] == t[3]) {
        cx = s[0], cy = s[1], px = s[2], py = s[3], qx = t[0], qy = t[1];
    } else if (s[2] == t[0] && s[3] == t[1]) {
        cx = s[2], cy = s[3], px = s[0], py = s[1], qx = t[2], qy = t[3];
    } else {
        cx = s[2], cy = s[3], px = s[0], py = s[1], qx = t[0], qy = t[1];
    }
    if (orient(cx, cy, px, py, qx, qy) != 0)
        return 0;
    return within(cx, cy, px, py, qx, qy) || within(cx, cy, qx, qy, px, py);
}

void cement_bond_segment(const grain_set *g, const bond_set *b, size_t k, double seg[4])
{
    segment_of(g, b->a[k], b->b[k], seg);
}

int cement_bonds_cross(const grain_set *g, const bond_set *b, size_t i, size_t j)
{
    double s[4], t[4];
    cement_bond_segment(g, b, i, s);
    cement_bond_segment(g, b, j, t);
    return segments_conflict(share_grain(b->a[i], b->b[i], b->a[j], b->b[j]), s, t);
}

/* ---- building --------------------------------------------------------- */

typedef struct {
    int64_t a, b;    /* b: grain > a, or a wall code */
    int64_t bkey;    /* sort key of b: grains by id, then walls -1, -2, -3, -4 */
    double w, gap;
} candidate;

typedef struct {
    candidate *c;
    size_t n, cap;
    const grain_set *g;
    const double *R; /* layer radii */
} cand_list;

static void push_candidate(cand_list *cl, int64_t a, int64_t b, double w, double gap)
{
    if (cl->n == cl->cap) {
        cl->cap = cl->cap ? 2 * cl->cap : 1024;
        cl->c = xrealloc(cl->c, cl->cap * sizeof *cl->c);
    }
    int64_t n = (int64_t)cl->g->n;
    cl->c[cl->n++] = (candidate){a, b, b >= 0 ? b : n - b, w, gap};
}

static int pair_candidate(size_t i, size_t j, double d2, void *vctx)
{
    cand_list *cl = vctx;
    double d = sqrt(d2);
    if (!(d < cl->R[i] + cl->R[j]))
        return 0;
    double w = cement_lens_width(cl->R[i], cl->R[j], d);
    if (w > 0)
        push_candidate(cl, (int64_t)i, (int64_t)j, w, d - cl->g->r[i] - cl->g->r[j]);
    return 0;
}

static int cand_cmp(const void *pa, const void *pb)
{
    const candidate *p = pa, *q = pb;
    if (p->a != q->a)
        return p->a < q->a ? -1 : 1;
    return p->bkey < q->bkey ? -1 : p->bkey > q->bkey;
}

typedef struct {
    double gap, w;
    size_t idx;
} pref;

/* Order of preference when two bonds cross: smaller gap (the closer, more
 * cemented contact), then larger W, then smaller candidate index. */
static int pref_cmp(const void *pa, const void *pb)
{
    const pref *p = pa, *q = pb;
    if (p->gap != q->gap)
        return p->gap < q->gap ? -1 : 1;
    if (p->w != q->w)
        return p->w > q->w ? -1 : 1;
    return p->idx < q->idx ? -1 : p->idx > q->idx;
}

typedef struct {
    const candidate *c;
    const double *seg;  /* 4 per candidate */
    const double *half; /* half length per candidate */
    size_t *pi, *pj;
    size_t n, cap;
} cross_ctx;

static int cross_pair(size_t i, size_t j, double d2, void *vctx)
{
    cross_ctx *x = vctx;
    double reach = x->half[i] + x->half[j];
    if (d2 > reach * reach)
        return 0;
    const candidate *ci = &x->c[i], *cj = &x->c[j];
    if (!segments_conflict(share_grain(ci->a, ci->b, cj->a, cj->b), x->seg + 4 * i,
                           x->seg + 4 * j))
        return 0;
    if (x->n == x->cap) {
        x->cap = x->cap ? 2 * x->cap : 1024;
        x->pi = xrealloc(x->pi, x->cap * sizeof *x->pi);
        x->pj = xrealloc(x->pj, x->cap * sizeof *x->pj);
    }
    x->pi[x->n] = i;
    x->pj[x->n] = j;
    x->n++;
    return 0;
}

void cement_summary(const grain_set *g, const bond_set *b, cement_report *rep)
{
    size_t *deg = xcalloc(g->n ? g->n : 1, sizeof *deg);
    double qmax = 0, qmin = INFINITY;
    rep->bonds = b->n;
    rep->grain_bonds = rep->wall_bonds = rep->floored = 0;
    for (size_t k = 0; k < b->n; k++) {
        deg[b->a[k]]++;
        if (b->b[k] >= 0) {
            deg[b->b[k]]++;
            rep->grain_bonds++;
        } else {
            rep->wall_bonds++;
        }
        double q = b->width[k] / b->length[k];
        if (q > qmax)
            qmax = q;
        if (q < qmin)
            qmin = q;
        if (b->gap[k] < b->length[k])
            rep->floored++;
    }
    rep->rattlers = 0;
    for (size_t i = 0; i < g->n; i++)
        if (deg[i] == 0)
            rep->rattlers++;
    free(deg);
    rep->coordination = g->n ? 2.0 * (double)rep->grain_bonds / (double)g->n : 0;
    rep->stiffness_contrast = b->n ? qmax / qmin : 0;
}

/* The crossing pairs of the m candidate bonds c (xc->pi, xc->pj, xc->n). */
static void find_crossings(const grain_set *g, const candidate *c, size_t m, cross_ctx *xc)
{
    /* Crossing pairs.  Two crossing segments have midpoints at most
     * (len_i + len_j) / 2 apart, so a cell list over the midpoints with
     * cells as wide as the longest segment finds them all. */
    double *seg = xmalloc((m ? m : 1) * 4 * sizeof *seg);
    double *half = xmalloc((m ? m : 1) * sizeof *half);
    double *mx = xmalloc((m ? m : 1) * sizeof *mx), *my = xmalloc((m ? m : 1) * sizeof *my);
    double longest = 0;
    for (size_t k = 0; k < m; k++) {
        double *s = seg + 4 * k;
        segment_of(g, c[k].a, c[k].b, s);
        mx[k] = 0.5 * (s[0] + s[2]);
        my[k] = 0.5 * (s[1] + s[3]);
        half[k] = 0.5 * hypot(s[2] - s[0], s[3] - s[1]);
        if (2 * half[k] > longest)
            longest = 2 * half[k];
    }
    xc->seg = seg, xc->half = half;
    if (m > 1 && longest > 0) {
        cell_grid cg;
        cells_build(&cg, m, mx, my, longest);
        cells_for_each_pair(&cg, longest, cross_pair, xc);
        cells_free(&cg);
    }
    free(mx);
    free(my);
    free(seg);
    free(half);
    xc->seg = xc->half = NULL;
}

void cement_params_defaults(cement_params *p) { *p = (cement_params){.ratio = 0.25, .l_min = 0}; }

dem_status cement_build(const grain_set *g, const cement_params *p, bond_set *out,
                        cement_report *rep, char *err, size_t errlen)
{
    memset(out, 0, sizeof *out);
    memset(rep, 0, sizeof *rep);
    if (!(p->ratio > 0) || !isfinite(p->ratio)) {
        snprintf(err, errlen, "cement ratio %g must be > 0", p->ratio);
        return DEM_EDATA;
    }
    const size_t n = g->n;
    double mean_d = 0;
    for (size_t i = 0; i < n; i++)
        mean_d += 2 * g->r[i];
    mean_d = n ? mean_d / (double)n : 0;
    double l_min = p->l_min > 0 ? p->l_min : 0.01 * mean_d;
    if (!(l_min > 0)) {
        snprintf(err, errlen, "no grains to derive l_min from; give --l-min");
        return DEM_EDATA;
    }
    rep->l_min = l_min;
    /* Layer radius R = r + t with t = ratio x 2r (section 4.3.3). */
    double *R = xmalloc((n ? n : 1) * sizeof *R), Rmax = 0;
    for (size_t i = 0; i < n; i++) {
        R[i] = g->r[i] * (1 + 2 * p->ratio);
        if (R[i] > Rmax)
            Rmax = R[i];
    }
    cand_list cl = {.g = g, .R = R};
    if (n > 1) {
        cell_grid c;
        cells_build(&c, n, g->x, g->y, 2 * Rmax);
        cells_for_each_pair(&c, 2 * Rmax, pair_candidate, &cl);
        cells_free(&c);
    }
    /* Wall bonds: a layer reaching a wall (distance h < R) bonds to it. */
    for (size_t i = 0; i < n; i++) {
        const double h[4] = {g->y[i], g->box_height - g->y[i], g->x[i], g->box_width - g->x[i]};
        const int64_t code[4] = {WALL_BOTTOM, WALL_TOP, WALL_LEFT, WALL_RIGHT};
        for (int k = 0; k < 4; k++) {
            double w = cement_wall_width(R[i], h[k]);
            if (w > 0)
                push_candidate(&cl, (int64_t)i, code[k], w, h[k] - g->r[i]);
        }
    }
    free(R);
    const size_t m = cl.n;
    if (m > 1)
        qsort(cl.c, m, sizeof *cl.c, cand_cmp);

    cross_ctx xc = {.c = cl.c};
    find_crossings(g, cl.c, m, &xc);

    /* Greedy planar selection: bonds in order of preference; each is kept
     * unless it crosses a bond already kept. */
    unsigned char *kept = xcalloc(m ? m : 1, 1);
    size_t *start = xcalloc(m + 1, sizeof *start);
    size_t *adj = xmalloc((xc.n > 0 ? 2 * xc.n : 1) * sizeof *adj);
    for (size_t k = 0; k < xc.n; k++) {
        start[xc.pi[k] + 1]++;
        start[xc.pj[k] + 1]++;
    }
    for (size_t k = 0; k < m; k++)
        start[k + 1] += start[k];
    size_t *fill = xmalloc((m ? m : 1) * sizeof *fill);
    memcpy(fill, start, m * sizeof *fill);
    for (size_t k = 0; k < xc.n; k++) {
        adj[fill[xc.pi[k]]++] = xc.pj[k];
        adj[fill[xc.pj[k]]++] = xc.pi[k];
    }
    free(fill);
    free(xc.pi);
    free(xc.pj);
    pref *order = xmalloc((m ? m : 1) * sizeof *order);
    for (size_t k = 0; k < m; k++)
        order[k] = (pref){cl.c[k].gap, cl.c[k].w, k};
    if (m > 1)
        qsort(order, m, sizeof *order, pref_cmp);
    size_t nkept = 0;
    for (size_t q = 0; q < m; q++) {
        size_t k = order[q].idx;
        int keep = 1;
        for (size_t e = start[k]; e < start[k + 1]; e++)
            if (kept[adj[e]]) {
                keep = 0;
                break;
            }
        kept[k] = (unsigned char)keep;
        nkept += (size_t)keep;
    }
    free(order);
    free(start);
    free(adj);

    bond_set_alloc(out, nkept);
    size_t o = 0;
    for (size_t k = 0; k < m; k++) {
        if (!kept[k])
            continue;
        out->a[o] = cl.c[k].a;
        out->b[o] = cl.c[k].b;
        out->width[o] = cl.c[k].w;
        out->gap[o] = cl.c[k].gap;
        out->length[o] = cl.c[k].gap > l_min ? cl.c[k].gap : l_min; /* L = max(gap, l_min) */
        o++;
    }
    free(kept);
    free(cl.c);
    cement_summary(g, out, rep);
    rep->l_min = l_min;
    rep->crossings_removed = m - nkept;
    return DEM_OK;
}

void cement_print_stats(FILE *f, const cement_report *rep)
{
    stat_fint(f, "bonds", (long long)rep->bonds);
    stat_fint(f, "wall_bonds", (long long)rep->wall_bonds);
    stat_fdouble(f, "coordination", rep->coordination);
    stat_fint(f, "rattlers", (long long)rep->rattlers);
    stat_fint(f, "crossings_removed", (long long)rep->crossings_removed);
    stat_fdouble(f, "stiffness_contrast", rep->stiffness_contrast);
    stat_fdouble(f, "l_min", rep->l_min);
    stat_fint(f, "floored", (long long)rep->floored);
}
