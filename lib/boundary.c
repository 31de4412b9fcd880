/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Laboratory boundaries: the membrane's grains, tributary lengths and
 * forces (boundary.h; docs/MODEL-boundaries.md). */
#include "boundary.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "springs.h"
#include "util.h"

static const char *const sides_names[] = {"platen", "membrane"};

const char *boundary_sides_name(int sides)
{
    return sides == SIDES_MEMBRANE ? sides_names[1] : sides_names[0];
}

int boundary_sides_index(const char *name)
{
    for (int k = 0; name && k < 2; k++)
        if (strcmp(name, sides_names[k]) == 0)
            return k;
    return -1;
}

static const double *sort_y;

static int cmp_y(const void *a, const void *b)
{
    int64_t i = *(const int64_t *)a, j = *(const int64_t *)b;
    if (sort_y[i] != sort_y[j])
        return sort_y[i] < sort_y[j] ? -1 : 1;
    return (i > j) - (i < j);
}

size_t boundary_membrane(const double *x, const double *y, const double *r,
                         const unsigned char *use, size_t n, double ylo, double yhi, int right,
                         int64_t *grain, double *trib)
{
    double rmin = INFINITY;
    for (size_t i = 0; i < n; i++)
        if ((!use || use[i]) && r[i] > 0)
            rmin = fmin(rmin, r[i]);
    if (!(yhi > ylo) || !isfinite(rmin))
        return 0;
    double h = rmin / BOUNDARY_RAYS_PER_RADIUS;
    size_t nray = (size_t)ceil((yhi - ylo) / h);
    if (nray < 1)
        nray = 1;
    h = (yhi - ylo) / (double)nray;
    int64_t *best = xcalloc(nray, sizeof *best);
    double *reach = xcalloc(nray, sizeof *reach);
    for (size_t j = 0; j < nray; j++)
        best[j] = -1;
    double sign = right ? 1 : -1;
    for (size_t i = 0; i < n; i++) {
        if ((use && !use[i]) || !(r[i] > 0))
            continue;
        /* the rays y_j = ylo + (j + 1/2) h that cross the disc */
        double jlo = ceil((y[i] - r[i] - ylo) / h - 0.5), jhi = floor((y[i] + r[i] - ylo) / h - 0.5);
        if (jlo < 0)
            jlo = 0;
        if (jhi > (double)nray - 1)
            jhi = (double)nray - 1;
        for (double jj = jlo; jj <= jhi; jj++) {
            size_t j = (size_t)jj;
            double dy = ylo + (jj + 0.5) * h - y[i];
            if (!(fabs(dy) < r[i]))
                continue;
            double e = sign * x[i] + sqrt(r[i] * r[i] - dy * dy); /* how far out, on that side */
            if (best[j] < 0 || e > reach[j])
                best[j] = (int64_t)i, reach[j] = e;
        }
    }
    size_t m = 0;
    unsigned char *seen = xcalloc(n ? n : 1, 1); /* a grain hit by rays apart is one grain */
    for (size_t j = 0; j < nray; j++)
        if (best[j] >= 0 && !seen[best[j]])
            seen[best[j]] = 1, grain[m++] = best[j];
    free(seen);
    sort_y = y;
    qsort(grain, m, sizeof *grain, cmp_y);
    for (size_t q = 0; q < m; q++) {
        double lo = q ? 0.5 * (y[grain[q - 1]] + y[grain[q]]) : ylo;
        double hi = q + 1 < m ? 0.5 * (y[grain[q]] + y[grain[q + 1]]) : yhi;
        trib[q] = hi - lo;
    }
    free(best), free(reach);
    return m;
}

int boundary_membrane_find(boundary_membrane_state *s, const double *x, const double *y,
                           const double *r, const unsigned char *use, size_t n, double yhi)
{
    size_t n1 = n ? n : 1;
    for (int side = 0; side < 2; side++)
        if (!s->grain[side] || s->cap < n1) {
            s->grain[side] = xrealloc(s->grain[side], n1 * sizeof *s->grain[side]);
            s->trib[side] = xrealloc(s->trib[side], n1 * sizeof *s->trib[side]);
        }
    if (s->cap < n1)
        s->cap = n1;
    for (int side = 0; side < 2; side++)
        s->n[side] = boundary_membrane(x, y, r, use, n, 0, yhi, side, s->grain[side],
                                       s->trib[side]);
    return !s->n[0] ? 0 : !s->n[1] ? 1 : -1;
}

void boundary_membrane_load(const boundary_membrane_state *s, const int64_t *dof, double p,
                            double *f)
{
    if (!f || p == 0)
        return;
    for (int side = 0; side < 2; side++)
        for (size_t q = 0; q < s->n[side]; q++) {
            double fx, kxx;
            law_membrane.force(p, s->trib[side][q], side, &fx, &kxx);
            f[dof[s->grain[side][q]]] = fx;
        }
}

void boundary_membrane_clear(const boundary_membrane_state *s, const int64_t *dof, double *f)
{
    for (int side = 0; f && side < 2; side++)
        for (size_t q = 0; q < s->n[side]; q++)
            f[dof[s->grain[side][q]]] = 0;
}

size_t boundary_membrane_grains(const boundary_membrane_state *s) { return s->n[0] + s->n[1]; }

double boundary_membrane_length(const boundary_membrane_state *s, const int64_t *dof,
                                const double *f, double p)
{
    if (!f || p == 0)
        return 0;
    double sum = 0;
    for (size_t q = 0; q < s->n[1]; q++)
        sum -= f[dof[s->grain[1][q]]];
    return sum / p;
}

void boundary_membrane_free(boundary_membrane_state *s)
{
    for (int side = 0; side < 2; side++)
        free(s->grain[side]), free(s->trib[side]);
    memset(s, 0, sizeof *s);
}

int boundary_platen_friction_ok(double mu)
{
    return mu >= 0 && mu <= BOUNDARY_PLATEN_FRICTION_MAX;
}

void boundary_platen_stats(double mu, size_t n, const int *active, const int *wall,
                           const double *fn, const double *fs, long *contacts, long *sliding,
                           double *max_ratio)
{
    for (size_t k = 0; k < n; k++) {
        if (!active[k] || !wall[k] || !(fn[k] < 0))
            continue;
        double r = fabs(fs[k]) / (mu * -fn[k]);
        (*contacts)++;
        *sliding += r >= 1 - 1e-12;
        *max_ratio = fmax(*max_ratio, r);
    }
}
