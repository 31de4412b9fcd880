/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Laboratory boundaries: the membrane's grains and tributary lengths
 * (boundary.h; docs/MODEL-boundaries.md). */
#include "boundary.h"


#include <math.h>
#include <stdlib.h>
#include <string.h>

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

