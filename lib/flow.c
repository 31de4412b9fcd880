/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Network flow solve (Eq. 6) with CHOLMOD and the PCG fast mode, and the
 * stream driver of the `flow` tool (see flow.h, docs/MODEL-flow.md). */
#include "flow.h"

#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cholmod.h>

#include "model.h"
#include "pore.h"
#include "util.h"

void flow_network_alloc(flow_network *net, size_t nnode, size_t ncond)
{
    net->nnode = nnode;
    net->ncond = ncond;
    net->a = xmalloc((ncond ? ncond : 1) * sizeof *net->a);
    net->b = xmalloc((ncond ? ncond : 1) * sizeof *net->b);
    net->g = xmalloc((ncond ? ncond : 1) * sizeof *net->g);
}

void flow_network_free(flow_network *net)
{
    free(net->a);
    free(net->b);
    free(net->g);
    memset(net, 0, sizeof *net);
}

double flow_permeability(double q, double length, double width, double thickness)
{
    return q * length / (width * thickness); /* Darcy: Q = k W t dP / (mu L), mu = 1 */
}

/* PCG: at most this many iterations before falling back to a direct
 * solve, and a fresh factor for later solves when a solve needed more
 * than PCG_REFRESH iterations. */
#define PCG_MAXIT 200
#define PCG_REFRESH 60 /* the solve and its refinement together */
/* Iterative refinement of a direct solve: at most MAX_REFINE steps, until
 * a step changes the flow rates by less than REFINE_TOL (relative). */
#define MAX_REFINE 6
#define REFINE_TOL 1e-13
#define REFINE_PCG_TOL 1e-6 /* PCG on a correction: relative to its residual */

struct flow_solver {
    cholmod_common c;
    int method, ordering;
    double pcg_tol, balance_tol;
    /* Pattern of the reduced system: the network's conduit endpoints and
     * the set of solved nodes it was built for. */
    int have_pattern;
    size_t net_nnode, net_ncond;
    int64_t *pat_a, *pat_b;
    unsigned char *pat_kept;
    int64_t *row;   /* network node -> reduced row, -1 if left out */
    size_t n;       /* reduced size */
    cholmod_sparse *A; /* upper triangle (stype 1), sorted, packed */
    int64_t *slot;  /* per conduit: position of its off-diagonal entry in A->x, or -1 */
    int *diag;      /* per row: position of the diagonal in A->x */
    cholmod_factor *L;
    int have_numeric;  /* L holds a numeric factor of a matrix with this pattern */
    cholmod_dense *B, *B2, *X, *Y, *E, *R;
    /* B: right-hand side for inlet 1, outlet 0 (solution p); B2: for inlet
     * 0, outlet 1 (written by --matrix-market only). */
    double *p, *plo;   /* the last solution (reduced), as p + plo: plo holds
                        * the refinement's corrections below p's last bit */
    int have_solution; /* p belongs to the current pattern */
    int dir;           /* direction of the last solve */
    long analyses, factorizations, iterations;
};

flow_solver *flow_solver_new(int method, double pcg_tol, double balance_tol)
{
    flow_solver *s = xcalloc(1, sizeof *s);
    cholmod_start(&s->c);
    s->c.print = 0; /* CHOLMOD prints on stdout: report through our messages instead */
    s->c.error_handler = NULL;
    /* Supernodal only for large fill (flops / nnz(L) >= 300, CHOLMOD's
     * default is 40): with the reference BLAS of this machine the
     * simplicial factorization is faster for networks up to ~3e5 pores
     * (docs/MODEL-flow.md, Performance). */
    s->c.supernodal_switch = 300;
    s->method = method;
    s->ordering = FLOW_ORDERING_AMD;
    s->pcg_tol = pcg_tol;
    s->balance_tol = balance_tol;
    return s;
}

void flow_solver_set_ordering(flow_solver *s, int ordering) { s->ordering = ordering; }

static void set_ordering(flow_solver *s)
{
    int ord = s->ordering;
    if (ord == FLOW_ORDERING_AUTO)
        ord = s->n >= FLOW_AUTO_METIS_ROWS ? FLOW_ORDERING_METIS : FLOW_ORDERING_AMD;
    if (ord == FLOW_ORDERING_DEFAULT) {
        s->c.nmethods = 0;
        return;
    }
    s->c.nmethods = 1;
    s->c.method[0].ordering = ord == FLOW_ORDERING_METIS ? CHOLMOD_METIS : CHOLMOD_AMD;
    s->c.postorder = 1;
}

static void free_pattern(flow_solver *s)
{
    cholmod_free_sparse(&s->A, &s->c);
    cholmod_free_factor(&s->L, &s->c);
    cholmod_free_dense(&s->B, &s->c);
    cholmod_free_dense(&s->B2, &s->c);
    cholmod_free_dense(&s->X, &s->c);
    cholmod_free_dense(&s->Y, &s->c);
    cholmod_free_dense(&s->E, &s->c);
    cholmod_free_dense(&s->R, &s->c);
    free(s->pat_a);
    free(s->pat_b);
    free(s->pat_kept);
    free(s->row);
    free(s->slot);
    free(s->diag);
    free(s->p);
    free(s->plo);
    s->plo = NULL;
    s->pat_a = s->pat_b = NULL;
    s->pat_kept = NULL;
    s->row = s->slot = NULL;
    s->diag = NULL;
    s->p = NULL;
    s->have_pattern = s->have_numeric = s->have_solution = 0;
    s->n = 0;
}

void flow_solver_free(flow_solver *s)
{
    if (!s)
        return;
    free_pattern(s);
    cholmod_finish(&s->c);
    free(s);
}

long flow_solver_analyses(const flow_solver *s) { return s->analyses; }
long flow_solver_factorizations(const flow_solver *s) { return s->factorizations; }
long flow_solver_iterations(const flow_solver *s) { return s->iterations; }

static int64_t uf_find(int64_t *parent, int64_t x)
{
    while (parent[x] != x) {
        parent[x] = parent[parent[x]];
        x = parent[x];
    }
    return x;
}

typedef struct {
    int64_t rowi, cond;
} col_entry;

static int cmp_col_entry(const void *p, const void *q)
{
    const col_entry *a = p, *b = q;
    if (a->rowi != b->rowi)
        return a->rowi < b->rowi ? -1 : 1;
    return (a->cond > b->cond) - (a->cond < b->cond);
}

/* Build the upper-triangular pattern of the reduced Laplacian for the
 * kept nodes: one entry per pair of kept nodes joined by any conduit
 * (whatever its conductance, so that closing a conduit keeps the
 * pattern), and the diagonal. */
static void build_pattern(flow_solver *s, const flow_network *net, const unsigned char *kept)
{
    free_pattern(s);
    size_t nn = net->nnode, nc = net->ncond;
    s->net_nnode = nn;
    s->net_ncond = nc;
    s->pat_a = xmalloc((nc ? nc : 1) * sizeof *s->pat_a);
    s->pat_b = xmalloc((nc ? nc : 1) * sizeof *s->pat_b);
    memcpy(s->pat_a, net->a, nc * sizeof *s->pat_a);
    memcpy(s->pat_b, net->b, nc * sizeof *s->pat_b);
    s->pat_kept = xmalloc(nn ? nn : 1);
    memcpy(s->pat_kept, kept, nn);
    s->row = xmalloc((nn ? nn : 1) * sizeof *s->row);
    size_t n = 0;
    for (size_t v = 0; v < nn; v++)
        s->row[v] = kept[v] ? (int64_t)n++ : -1;
    s->n = n;
    /* Off-diagonal entries grouped by column (the larger row index). */
    int64_t *cnt = xcalloc(n + 1, sizeof *cnt);
    for (size_t c = 0; c < nc; c++) {
        int64_t b = net->b[c];
        if (b < 0 || net->a[c] == b)
            continue;
        int64_t ra = s->row[net->a[c]], rb = s->row[b];
        if (ra < 0 || rb < 0)
            continue;
        cnt[(ra > rb ? ra : rb) + 1]++;
    }
    for (size_t j = 0; j < n; j++)
        cnt[j + 1] += cnt[j];
    size_t noff = (size_t)cnt[n];
    col_entry *ent = xmalloc((noff ? noff : 1) * sizeof *ent);
    int64_t *fill = xmalloc((n ? n : 1) * sizeof *fill);
    memcpy(fill, cnt, n * sizeof *fill);
    for (size_t c = 0; c < nc; c++) {
        int64_t b = net->b[c];
        if (b < 0 || net->a[c] == b)
            continue;
        int64_t ra = s->row[net->a[c]], rb = s->row[b];
        if (ra < 0 || rb < 0)
            continue;
        int64_t j = ra > rb ? ra : rb, i = ra > rb ? rb : ra;
        ent[fill[j]].rowi = i;
        ent[fill[j]].cond = (int64_t)c;
        fill[j]++;
    }
    free(fill);
    /* Count distinct rows per column to size A. */
    size_t nz = n;
    for (size_t j = 0; j < n; j++) {
        col_entry *e = ent + cnt[j];
        size_t k = (size_t)(cnt[j + 1] - cnt[j]);
        if (k > 1)
            qsort(e, k, sizeof *e, cmp_col_entry);
        for (size_t t = 0; t < k; t++)
            if (t == 0 || e[t].rowi != e[t - 1].rowi)
                nz++;
    }
    s->A = cholmod_allocate_sparse(n, n, nz, 1, 1, 1, CHOLMOD_REAL, &s->c);
    if (!s->A)
        die(EXIT_DATA, "out of memory for a %zu x %zu flow matrix", n, n);
    int *Ap = s->A->p, *Ai = s->A->i;
    s->slot = xmalloc((nc ? nc : 1) * sizeof *s->slot);
    for (size_t c = 0; c < nc; c++)
        s->slot[c] = -1;
    s->diag = xmalloc((n ? n : 1) * sizeof *s->diag);
    int pos = 0;
    for (size_t j = 0; j < n; j++) {
        Ap[j] = pos;
        col_entry *e = ent + cnt[j];
        size_t k = (size_t)(cnt[j + 1] - cnt[j]);
        for (size_t t = 0; t < k; t++) {
            if (t == 0 || e[t].rowi != e[t - 1].rowi)
                Ai[pos++] = (int)e[t].rowi;
            s->slot[e[t].cond] = pos - 1;
        }
        s->diag[j] = pos;
        Ai[pos++] = (int)j;
    }
    Ap[n] = pos;
    free(ent);
    free(cnt);
    s->B = cholmod_zeros(n, 1, CHOLMOD_REAL, &s->c);
    s->B2 = cholmod_zeros(n, 1, CHOLMOD_REAL, &s->c);
    s->R = cholmod_zeros(n, 1, CHOLMOD_REAL, &s->c);
    s->p = xcalloc(n ? n : 1, sizeof *s->p);
    s->plo = xcalloc(n ? n : 1, sizeof *s->plo);
    if (!s->B || !s->B2 || !s->R)
        die(EXIT_DATA, "out of memory for the flow right-hand side");
    s->have_pattern = 1;
}

/* y = A x for the symmetric A stored as its upper triangle. */
static void sym_matvec(const cholmod_sparse *A, const double *x, double *y)
{
    const int *Ap = A->p, *Ai = A->i;
    const double *Ax = A->x;
    size_t n = A->ncol;
    memset(y, 0, n * sizeof *y);
    for (size_t j = 0; j < n; j++) {
        double xj = x[j], acc = 0;
        for (int k = Ap[j]; k < Ap[j + 1]; k++) {
            int i = Ai[k];
            y[i] += Ax[k] * xj;
            if ((size_t)i != j)
                acc += Ax[k] * x[i];
        }
        y[j] += acc;
    }
}

/* The role of conduit c in the reduced system of the current pattern:
 * CONDUIT_INNER between solved rows *ra and *rb, CONDUIT_INLET /
 * CONDUIT_OUTLET from solved row *ra to that reservoir, CONDUIT_NONE
 * otherwise (closed, a side wall, inside a merged pore, or touching a pore
 * left out).  The matrix, the residual and the reservoir flows all use it,
 * so they count the same conduits. */
enum { CONDUIT_NONE, CONDUIT_INNER, CONDUIT_INLET, CONDUIT_OUTLET };
static int conduit_rows(const flow_solver *s, const flow_network *net, size_t c, int64_t inlet,
                        int64_t outlet, int64_t *ra, int64_t *rb)
{
    int64_t b = net->b[c];
    *ra = s->row[net->a[c]];
    if (*ra < 0 || !(net->g[c] > 0))
        return CONDUIT_NONE;
    if (b >= 0) {
        *rb = s->row[b];
        return *rb < 0 || *rb == *ra ? CONDUIT_NONE : CONDUIT_INNER;
    }
    return b == inlet ? CONDUIT_INLET : b == outlet ? CONDUIT_OUTLET : CONDUIT_NONE;
}

/* Inflow from the inlet and outflow into the outlet of the solution
 * p + plo: Q_in = sum g (1 - p_i - plo_i) over the inlet conduits, Q_out =
 * sum g (p_i + plo_i) over the outlet ones.  1 - p_i is exact where it
 * matters (p_i in [1/2, 2], Sterbenz), so a wide inlet conduit with a tiny
 * pressure drop keeps its digits. */
static void boundary_flows(const flow_solver *s, const flow_network *net, int64_t inlet,
                           int64_t outlet, double *qin, double *qout)
{
    double in = 0, out = 0;
    for (size_t c = 0; c < net->ncond; c++) {
        int64_t r, rb;
        int kind = conduit_rows(s, net, c, inlet, outlet, &r, &rb);
        if (kind == CONDUIT_INLET)
            in += net->g[c] * ((1 - s->p[r]) - s->plo[r]);
        else if (kind == CONDUIT_OUTLET)
            out += net->g[c] * (s->p[r] + s->plo[r]);
    }
    *qin = in;
    *qout = out;
}

/* The residual of Eq. 6 as the net flow into each solved node, summed
 * conduit by conduit: r_i = sum_c g_c (P_other - P_i) with P = p + plo and
 * the reservoirs at 1 (inlet) and 0 (outlet).  The pressure difference
 * across a conduit is formed first, and exactly where the two pressures are
 * close (Sterbenz), so each term is its conduit's flow to a relative eps:
 * the rounding of r is eps x the conduit flows (at most the total flow),
 * not eps x g_max x P as in b - A x.  sum_i r_i = Q_in - Q_out, so driving
 * r to rounding level is what makes inflow and outflow agree to 1e-10 on
 * networks whose conductances span more decades than double resolves. */
static void flux_residual(const flow_solver *s, const flow_network *net, int64_t inlet,
                          int64_t outlet, double *r)
{
    const double *p = s->p, *lo = s->plo;
    memset(r, 0, s->n * sizeof *r);
    for (size_t c = 0; c < net->ncond; c++) {
        double g = net->g[c];
        int64_t ra, rb;
        switch (conduit_rows(s, net, c, inlet, outlet, &ra, &rb)) {
        case CONDUIT_INNER: {
            double f = g * ((p[rb] - p[ra]) + (lo[rb] - lo[ra]));
            r[ra] += f;
            r[rb] -= f;
            break;
        }
        case CONDUIT_INLET:
            r[ra] += g * ((1 - p[ra]) - lo[ra]);
            break;
        case CONDUIT_OUTLET:
            r[ra] -= g * (p[ra] + lo[ra]);
            break;
        }
    }
}

static double balance_of(double qin, double qout)
{
    double m = fmax(fabs(qin), fabs(qout));
    return m > 0 ? fabs(qin - qout) / m : 0;
}

static int factorize(flow_solver *s, char *err, size_t errlen)
{
    if (!s->L) {
        set_ordering(s);
        s->L = cholmod_analyze(s->A, &s->c);
        if (!s->L) {
            snprintf(err, errlen, "CHOLMOD analysis failed (status %d)", s->c.status);
            return -2;
        }
        s->analyses++;
    }
    if (!cholmod_factorize(s->A, s->L, &s->c) || s->c.status == CHOLMOD_NOT_POSDEF) {
        snprintf(err, errlen,
                 "flow matrix is not positive definite (CHOLMOD status %d, column %d of %zu)",
                 s->c.status, (int)s->L->minor, s->n);
        s->have_numeric = 0;
        return -2;
    }
    s->factorizations++;
    s->have_numeric = 1;
    return 0;
}

/* z = M^{-1} r with the current factor; r and z are n-vectors. */
static int precond(flow_solver *s, const double *r, double *z)
{
    memcpy(s->R->x, r, s->n * sizeof *r);
    if (!cholmod_solve2(CHOLMOD_A, s->L, s->R, NULL, &s->X, NULL, &s->Y, &s->E, &s->c))
        return -1;
    memcpy(z, s->X->x, s->n * sizeof *z);
    return 0;
}

static double dot(const double *a, const double *b, size_t n)
{
    double acc = 0;
    for (size_t i = 0; i < n; i++)
        acc += a[i] * b[i];
    return acc;
}

/* Preconditioned conjugate gradients for A x = b from the warm start in
 * x, until |r| <= tol |b|.  Returns the iterations, or -1 if it did not
 * converge in PCG_MAXIT. */
static int pcg(flow_solver *s, const double *b, double *x, double tol)
{
    size_t n = s->n;
    double *r = xmalloc(n * sizeof *r), *z = xmalloc(n * sizeof *z), *d = xmalloc(n * sizeof *d),
           *q = xmalloc(n * sizeof *q);
    double bn = sqrt(dot(b, b, n));
    sym_matvec(s->A, x, q);
    for (size_t i = 0; i < n; i++)
        r[i] = b[i] - q[i];
    int it = 0, done = 0;
    if (precond(s, r, z) == 0) {
        memcpy(d, z, n * sizeof *d);
        double rz = dot(r, z, n);
        for (;;) {
            if (sqrt(dot(r, r, n)) <= tol * bn) {
                done = 1;
                break;
            }
            if (it >= PCG_MAXIT)
                break;
            sym_matvec(s->A, d, q);
            double dq = dot(d, q, n);
            if (!(dq > 0))
                break;
            double alpha = rz / dq;
            for (size_t i = 0; i < n; i++) {
                x[i] += alpha * d[i];
                r[i] -= alpha * q[i];
            }
            if (precond(s, r, z) != 0)
                break;
            double rz1 = dot(r, z, n);
            double beta = rz1 / rz;
            rz = rz1;
            for (size_t i = 0; i < n; i++)
                d[i] = z[i] + beta * d[i];
            it++;
        }
    }
    free(r);
    free(z);
    free(d);
    free(q);
    s->iterations += it;
    return done ? it : -1;
}

/* Correction of the solution p + plo from its flux residual:
 * dz = A^-1 r by the factor (direct) or by PCG preconditioned with it
 * (fast mode; relative tolerance REFINE_PCG_TOL), added to plo.  Steps until
 * one changes both flow rates by less than REFINE_TOL (relative), at most
 * MAX_REFINE.  Returns the steps, or -1 if a solve failed. */
static int refine(flow_solver *s, const flow_network *net, int64_t inlet, int64_t outlet,
                  int use_pcg, long *iterations)
{
    double *r = xmalloc(s->n * sizeof *r), *dz = xmalloc(s->n * sizeof *dz);
    double qin, qout;
    boundary_flows(s, net, inlet, outlet, &qin, &qout);
    int k = 0, bad = 0;
    while (k < MAX_REFINE) {
        flux_residual(s, net, inlet, outlet, r);
        int it = -1;
        if (use_pcg) {
            memset(dz, 0, s->n * sizeof *dz);
            it = pcg(s, r, dz, REFINE_PCG_TOL);
            if (it >= 0 && iterations)
                *iterations += it;
        }
        if (it < 0 && precond(s, r, dz) != 0) {
            bad = 1;
            break;
        }
        for (size_t i = 0; i < s->n; i++)
            s->plo[i] += dz[i];
        k++;
        double qin1, qout1;
        boundary_flows(s, net, inlet, outlet, &qin1, &qout1);
        int done = fabs(qin1 - qin) <= REFINE_TOL * fabs(qin1) &&
                   fabs(qout1 - qout) <= REFINE_TOL * fabs(qout1);
        qin = qin1;
        qout = qout1;
        if (done)
            break;
    }
    free(r);
    free(dz);
    return bad ? -1 : k;
}

static int solve_rhs(flow_solver *s, cholmod_dense *B, double *x, char *err, size_t errlen)
{
    if (!cholmod_solve2(CHOLMOD_A, s->L, B, NULL, &s->X, NULL, &s->Y, &s->E, &s->c)) {
        snprintf(err, errlen, "CHOLMOD solve failed (status %d)", s->c.status);
        return -2;
    }
    memcpy(x, s->X->x, s->n * sizeof *x);
    return 0;
}

static int direct_solve(flow_solver *s, const flow_network *net, int64_t inlet, int64_t outlet,
                        flow_result *res, char *err, size_t errlen)
{
    int rc = factorize(s, err, errlen);
    if (rc != 0)
        return rc;
    res->factorized = 1;
    if ((rc = solve_rhs(s, s->B, s->p, err, errlen)) != 0)
        return rc;
    memset(s->plo, 0, s->n * sizeof *s->plo);
    /* Iterative refinement on the flux residual: the factor of a network
     * whose conductances span many decades (r^4 of bond lengths from l_min
     * up) carries errors of order eps x cond(A), and p in double cannot
     * resolve the pressure drop across the widest conduits; plo carries
     * what p cannot. */
    int k = refine(s, net, inlet, outlet, 0, NULL);
    if (k < 0) {
        snprintf(err, errlen, "CHOLMOD solve failed in refinement (status %d)", s->c.status);
        return -2;
    }
    res->refinements = k;
    return 0;
}

int flow_solve(flow_solver *s, const flow_network *net, int direction, flow_result *res,
               char *err, size_t errlen)
{
    memset(res, 0, sizeof *res);
    size_t nn = net->nnode, nc = net->ncond;
    int64_t inlet = direction == FLOW_DIR_Y ? -1 : -3, outlet = direction == FLOW_DIR_Y ? -2 : -4;
    for (size_t c = 0; c < nc; c++) {
        if (net->a[c] < 0 || (size_t)net->a[c] >= nn) {
            snprintf(err, errlen, "conduit %zu: node %lld is not one of the %zu nodes", c,
                     (long long)net->a[c], nn);
            return -1;
        }
        if (net->b[c] < -4 || (net->b[c] >= 0 && (size_t)net->b[c] >= nn)) {
            snprintf(err, errlen, "conduit %zu: end %lld is neither a node (0..%zu) nor a wall (-1..-4)",
                     c, (long long)net->b[c], nn ? nn - 1 : 0);
            return -1;
        }
        if (!isfinite(net->g[c]) || net->g[c] < 0) {
            snprintf(err, errlen, "conduit %zu: conductance %g is not a finite value >= 0", c,
                     net->g[c]);
            return -1;
        }
    }
    /* Nodes connected through open conduits to both reservoirs. */
    int64_t *parent = xmalloc((nn ? nn : 1) * sizeof *parent);
    for (size_t v = 0; v < nn; v++)
        parent[v] = (int64_t)v;
    for (size_t c = 0; c < nc; c++) {
        int64_t b = net->b[c];
        if (b < 0 || !(net->g[c] > 0))
            continue;
        int64_t ra = uf_find(parent, net->a[c]), rb = uf_find(parent, b);
        if (ra != rb)
            parent[ra < rb ? rb : ra] = ra < rb ? ra : rb;
    }
    unsigned char *touch = xcalloc(nn ? nn : 1, 1), *kept = xcalloc(nn ? nn : 1, 1);
    for (size_t c = 0; c < nc; c++) {
        int64_t b = net->b[c];
        if ((b != inlet && b != outlet) || !(net->g[c] > 0))
            continue;
        touch[uf_find(parent, net->a[c])] |= b == inlet ? 1 : 2;
    }
    size_t nkept = 0;
    for (size_t v = 0; v < nn; v++)
        if (touch[uf_find(parent, (int64_t)v)] == 3) {
            kept[v] = 1;
            nkept++;
        }
    free(parent);
    free(touch);
    s->dir = direction;
    if (nkept == 0) {
        free(kept);
        s->have_solution = 0;
        res->connected = 0;
        return 0;
    }
    res->connected = 1;
    int same = s->have_pattern && s->net_nnode == nn && s->net_ncond == nc &&
               memcmp(s->pat_a, net->a, nc * sizeof *net->a) == 0 &&
               memcmp(s->pat_b, net->b, nc * sizeof *net->b) == 0 &&
               memcmp(s->pat_kept, kept, nn) == 0;
    if (!same) {
        build_pattern(s, net, kept);
        res->analyzed = 1;
    }
    free(kept);
    res->nodes = s->n;

    /* Values: the Laplacian of the open conduits among the solved nodes
     * plus, on the diagonal, the conduits to the inlet and outlet, whose
     * known pressures (1 and 0) move to the right-hand side (Eq. 6 with
     * the reservoirs eliminated). */
    double *Ax = s->A->x, *bx = s->B->x, *bx2 = s->B2->x;
    memset(Ax, 0, s->A->nzmax * sizeof *Ax);
    memset(bx, 0, s->n * sizeof *bx);
    memset(bx2, 0, s->n * sizeof *bx2);
    for (size_t c = 0; c < nc; c++) {
        double g = net->g[c];
        int64_t ra, rb;
        int kind = conduit_rows(s, net, c, inlet, outlet, &ra, &rb);
        if (kind == CONDUIT_INNER) {
            Ax[s->slot[c]] -= g;
            Ax[s->diag[ra]] += g;
            Ax[s->diag[rb]] += g;
            res->conduits++;
        } else if (kind != CONDUIT_NONE) {
            Ax[s->diag[ra]] += g;
            if (kind == CONDUIT_INLET)
                bx[ra] += g; /* g * P_in, P_in = 1 */
            else
                bx2[ra] += g; /* the reversed problem: P_out = 1 */
            res->conduits++;
        }
    }

    int rc = 0;
    int solved = 0;
    if (s->method == FLOW_PCG && s->have_numeric && same && s->have_solution) {
        /* warm start from the last solution, folded into double */
        for (size_t i = 0; i < s->n; i++)
            s->p[i] += s->plo[i], s->plo[i] = 0;
        long it = pcg(s, s->B->x, s->p, s->pcg_tol);
        int k = it < 0 ? -1 : refine(s, net, inlet, outlet, 1, &it);
        if (k >= 0) {
            res->refinements = k;
            res->iterations = it;
            solved = 1;
            if (it > PCG_REFRESH) {
                rc = factorize(s, err, errlen); /* a fresh preconditioner for later solves */
                res->factorized = 1;
            }
        } else {
            res->iterations = PCG_MAXIT;
            memset(s->p, 0, s->n * sizeof *s->p);
            memset(s->plo, 0, s->n * sizeof *s->plo);
        }
    }
    if (!solved)
        rc = direct_solve(s, net, inlet, outlet, res, err, errlen);
    if (rc != 0) {
        s->have_solution = 0;
        return rc;
    }
    s->have_solution = 1;
    boundary_flows(s, net, inlet, outlet, &res->q_in, &res->q_out);
    res->q = 0.5 * (res->q_in + res->q_out);
    res->balance = balance_of(res->q_in, res->q_out);
    if (!(res->balance <= s->balance_tol)) {
        snprintf(err, errlen,
                 "flow balance %.3g exceeds %.3g (inflow %.17g, outflow %.17g): the conductances "
                 "are too disparate for double precision (see --balance-tol)",
                 res->balance, s->balance_tol, res->q_in, res->q_out);
        return -2;
    }
    return 0;
}

void flow_solver_pressures(const flow_solver *s, size_t nnode, double *p)
{
    for (size_t v = 0; v < nnode; v++)
        p[v] = (s->have_solution && s->row && v < s->net_nnode && s->row[v] >= 0)
                   ? s->p[s->row[v]] + s->plo[s->row[v]]
                   : -1;
}

int flow_write_matrix_market(const flow_solver *s, const char *path, double k_factor,
                             char *err, size_t errlen)
{
    if (!s->have_solution) {
        snprintf(err, errlen, "%s: no system to write (no inlet-outlet path)", path);
        return -1;
    }
    char fmt[32];
    FILE *f = fopen(path, "w");
    if (!f) {
        snprintf(err, errlen, "%s: cannot create: %s", path, strerror(errno));
        return -1;
    }
    const int *Ap = s->A->p, *Ai = s->A->i;
    const double *Ax = s->A->x;
    fprintf(f, "%%%%MatrixMarket matrix coordinate real symmetric\n");
    fprintf(f, "%% reduced flow system A p = b of `flow` (Eq. 6, reservoirs eliminated)\n");
    dem_fmt_double(fmt, k_factor);
    fprintf(f, "%% solve A p = b_in (column 1 of the .rhs file); flow rate q = b_out'p (column 2);"
               " k = q * k_factor ; k_factor = %s\n", fmt);
    fprintf(f, "%zu %zu %d\n", s->n, s->n, Ap[s->n]);
    /* Stored upper triangle (row <= col) written as the lower one. */
    for (size_t j = 0; j < s->n; j++)
        for (int k = Ap[j]; k < Ap[j + 1]; k++) {
            dem_fmt_double(fmt, Ax[k]);
            fprintf(f, "%zu %d %s\n", j + 1, Ai[k] + 1, fmt);
        }
    int bad = ferror(f);
    bad |= fclose(f) != 0;
    size_t len = strlen(path) + 5;
    char *rpath = xmalloc(len);
    snprintf(rpath, len, "%s.rhs", path);
    f = fopen(rpath, "w");
    if (!f) {
        snprintf(err, errlen, "%s: cannot create: %s", rpath, strerror(errno));
        free(rpath);
        return -1;
    }
    fprintf(f, "%%%%MatrixMarket matrix array real general\n");
    fprintf(f, "%% column 1: b_in (inlet conductances x P_in = 1), column 2: b_out (outlet "
               "conductances)\n%zu 2\n", s->n);
    for (int w = 0; w < 2; w++) {
        const double *bx = (w ? s->B2 : s->B)->x;
        for (size_t i = 0; i < s->n; i++) {
            dem_fmt_double(fmt, bx[i]);
            fprintf(f, "%s\n", fmt);
        }
    }
    bad |= ferror(f);
    bad |= fclose(f) != 0;
    if (bad) {
        snprintf(err, errlen, "%s: write error", path);
        free(rpath);
        return -1;
    }
    free(rpath);
    return 0;
}

/* ---- the `flow` tool's stream driver ---- */

typedef struct {
    dem_section *fr, *disp;
    size_t nframe;
    int cf_event, cf_ub, cf_ut, cf_ul, cf_ur;
    int cd_ux, cd_uy, cd_grain;
    int64_t *disp_start; /* per frame: rows of that frame in disp_rows (nframe+1) */
    int64_t *disp_rows;
    int64_t *frac_event; /* grain-fracture events sorted by event number */
    int64_t *frac_grain;
    size_t nfrac;
} frame_input;

static void frame_input_free(frame_input *fi)
{
    free(fi->disp_start);
    free(fi->disp_rows);
    free(fi->frac_event);
    free(fi->frac_grain);
}


typedef struct {
    int64_t event, grain;
} frac_key;

static int cmp_frac(const void *p, const void *q)
{
    const frac_key *a = p, *b = q;
    if (a->event != b->event)
        return a->event < b->event ? -1 : 1;
    return (a->grain > b->grain) - (a->grain < b->grain);
}

/* Read and check frames, displacements and grain-fracture events. */
static int read_frames(const dem_stream *s, size_t ngrain, frame_input *fi, char *err,
                       size_t errlen)
{
    memset(fi, 0, sizeof *fi);
    const char *src = s->source ? s->source : "stream";
    fi->fr = dem_find(s, "frames");
    fi->disp = dem_find(s, "displacements");
    if (fi->disp && !fi->fr) {
        snprintf(err, errlen, "%s: section 'displacements' without a 'frames' section", src);
        return -1;
    }
    if (!fi->fr)
        return 0;
    if (!fi->disp) {
        snprintf(err, errlen,
                 "%s: missing section 'displacements' (the frames section needs the grain "
                 "displacements of every frame)",
                 src);
        return -1;
    }
    dem_section *fr = fi->fr, *d = fi->disp;
    int cf_frame;
    if ((cf_frame = dem_need_col(fr, "frame", 'i', err, errlen)) < 0 ||
        (fi->cf_event = dem_need_col(fr, "event", 'i', err, errlen)) < 0 ||
        (fi->cf_ub = dem_need_col(fr, "u_bottom", 'f', err, errlen)) < 0 ||
        (fi->cf_ut = dem_need_col(fr, "u_top", 'f', err, errlen)) < 0 ||
        (fi->cf_ul = dem_need_col(fr, "u_left", 'f', err, errlen)) < 0 ||
        (fi->cf_ur = dem_need_col(fr, "u_right", 'f', err, errlen)) < 0)
        return -1;
    int cd_frame;
    if ((cd_frame = dem_need_col(d, "frame", 'i', err, errlen)) < 0 ||
        (fi->cd_grain = dem_need_col(d, "grain", 'i', err, errlen)) < 0 ||
        (fi->cd_ux = dem_need_col(d, "ux", 'f', err, errlen)) < 0 ||
        (fi->cd_uy = dem_need_col(d, "uy", 'f', err, errlen)) < 0)
        return -1;
    size_t nf = fr->nrow;
    if (nf == 0) {
        snprintf(err, errlen, "%s: section 'frames' has no rows (frame 0, the undeformed state, is "
                 "required)", src);
        return -1;
    }
    for (size_t k = 0; k < nf; k++)
        if (DEM_I(fr, k, cf_frame) != (int64_t)k)
            return dem_row_error(err, errlen, fr, k,
                             "frame %lld out of order: frames are numbered 0..n-1 in order "
                             "(expected %zu)",
                             (long long)DEM_I(fr, k, cf_frame), k);
    if (DEM_I(fr, 0, fi->cf_event) != 0)
        return dem_row_error(err, errlen, fr, 0, "frame 0 (the undeformed state) has event %lld, not 0",
                         (long long)DEM_I(fr, 0, fi->cf_event));
    fi->nframe = nf;
    /* Displacement rows grouped by frame, each grain once. */
    fi->disp_start = xcalloc(nf + 1, sizeof *fi->disp_start);
    for (size_t r = 0; r < d->nrow; r++) {
        int64_t f = DEM_I(d, r, cd_frame), gr = DEM_I(d, r, fi->cd_grain);
        if (f < 0 || (size_t)f >= nf)
            return dem_row_error(err, errlen, d, r,
                             "displacement of frame %lld, but the frames are 0..%zu", (long long)f,
                             nf - 1);
        if (gr < 0 || (size_t)gr >= ngrain)
            return dem_row_error(err, errlen, d, r,
                             "displacement of missing grain %lld (grains are 0..%zu)",
                             (long long)gr, ngrain ? ngrain - 1 : 0);
        fi->disp_start[f + 1]++;
    }
    for (size_t f = 0; f < nf; f++)
        fi->disp_start[f + 1] += fi->disp_start[f];
    fi->disp_rows = xmalloc((d->nrow ? d->nrow : 1) * sizeof *fi->disp_rows);
    int64_t *fill = xmalloc(nf * sizeof *fill);
    memcpy(fill, fi->disp_start, nf * sizeof *fill);
    for (size_t r = 0; r < d->nrow; r++)
        fi->disp_rows[fill[DEM_I(d, r, cd_frame)]++] = (int64_t)r;
    free(fill);
    int64_t *seen = xmalloc((ngrain ? ngrain : 1) * sizeof *seen);
    for (size_t v = 0; v < ngrain; v++)
        seen[v] = -1;
    int rc = 0;
    for (size_t f = 0; f < nf && rc == 0; f++) {
        size_t cnt = (size_t)(fi->disp_start[f + 1] - fi->disp_start[f]);
        if (cnt == 0 && f == 0)
            continue; /* the undeformed frame may leave its zero displacements out */
        if (cnt == 0) {
            rc = dem_row_error(err, errlen, fr, f, "frame %zu has no displacements", f);
            break;
        }
        for (int64_t k = fi->disp_start[f]; k < fi->disp_start[f + 1]; k++) {
            size_t r = (size_t)fi->disp_rows[k];
            int64_t gr = DEM_I(d, r, fi->cd_grain);
            if (seen[gr] >= 0 && (size_t)DEM_I(d, (size_t)seen[gr], cd_frame) == f) {
                char first[512];
                dem_where(d, (size_t)seen[gr], first, sizeof first);
                rc = dem_row_error(err, errlen, d, r,
                               "second displacement of grain %lld in frame %zu (first at %s)",
                               (long long)gr, f, first);
                break;
            }
            seen[gr] = (int64_t)r;
        }
        if (rc == 0 && cnt != ngrain)
            rc = dem_row_error(err, errlen, fr, f, "frame %zu has displacements for %zu of %zu grains",
                           f, cnt, ngrain);
    }
    free(seen);
    if (rc != 0)
        return rc;
    /* Grain fractures (mode 3): they coalesce pores from the frames of
     * later events on. */
    dem_section *ev = dem_find(s, "events");
    if (ev) {
        int ce, cel, cm;
        if ((ce = dem_need_col(ev, "event", 'i', err, errlen)) < 0 ||
            (cel = dem_need_col(ev, "element", 'i', err, errlen)) < 0 ||
            (cm = dem_need_col(ev, "mode", 'i', err, errlen)) < 0)
            return -1;
        frac_key *fk = xmalloc((ev->nrow ? ev->nrow : 1) * sizeof *fk);
        for (size_t r = 0; r < ev->nrow; r++) {
            if (DEM_I(ev, r, cm) != 3)
                continue;
            int64_t gr = DEM_I(ev, r, cel);
            if (gr < 0 || (size_t)gr >= ngrain) {
                free(fk);
                return dem_row_error(err, errlen, ev, r,
                                 "grain fracture (mode 3) of missing grain %lld (grains are "
                                 "0..%zu)",
                                 (long long)gr, ngrain ? ngrain - 1 : 0);
            }
            fk[fi->nfrac].event = DEM_I(ev, r, ce);
            fk[fi->nfrac].grain = gr;
            fi->nfrac++;
        }
        qsort(fk, fi->nfrac, sizeof *fk, cmp_frac);
        fi->frac_event = xmalloc((fi->nfrac ? fi->nfrac : 1) * sizeof *fi->frac_event);
        fi->frac_grain = xmalloc((fi->nfrac ? fi->nfrac : 1) * sizeof *fi->frac_grain);
        for (size_t k = 0; k < fi->nfrac; k++) {
            fi->frac_event[k] = fk[k].event;
            fi->frac_grain[k] = fk[k].grain;
        }
        free(fk);
    }
    return 0;
}

typedef struct {
    flow_solver *s;
    const flow_network *net;
    int dir, rc;
    flow_result res;
    char err[700];
} solve_job;

static void *solve_job_run(void *p)
{
    solve_job *j = p;
    j->rc = flow_solve(j->s, j->net, j->dir, &j->res, j->err, sizeof j->err);
    return NULL;
}

int flow_stream(dem_stream *s, const flow_options *o, flow_stats *st, char *err,
                size_t errlen)
{
    return flow_stream_pressures(s, o, 0, st, err, errlen);
}

int flow_stream_pressures(dem_stream *s, const flow_options *o, int pressures, flow_stats *st,
                          char *err, size_t errlen)
{
    memset(st, 0, sizeof *st);
    const char *src = s->source ? s->source : "stream";
    grain_set g;
    bond_set b;
    if (grains_from_stream(s, &g, 0, err, errlen) != 0)
        return -1;
    if (bonds_from_stream(s, &g, &b, err, errlen) != 0) {
        grain_set_free(&g);
        return -1;
    }
    int rc = -1;
    frame_input fi;
    pore_network pn;
    memset(&pn, 0, sizeof pn);
    flow_solver *solver[2] = {NULL, NULL};
    double *radius = NULL, *length = NULL, *ux = NULL, *uy = NULL;
    int64_t *map = NULL;
    unsigned char *broken = NULL;
    flow_network net;
    memset(&net, 0, sizeof net);
    if (read_frames(s, g.n, &fi, err, errlen) != 0)
        goto out;
    if (g.n == 0) {
        snprintf(err, errlen, "%s: no grains", src);
        goto out;
    }
    double t = o->layer_thickness;
    if (!(t > 0)) {
        double sr = 0;
        for (size_t k = 0; k < g.n; k++)
            sr += g.r[k];
        t = 2 * sr / (double)g.n; /* one mean grain diameter */
    }
    st->layer_thickness = t;

    double t0 = dem_seconds();
    char perr[900];
    if (pore_network_build(&pn, &g, &b, perr, sizeof perr) != 0) {
        snprintf(err, errlen, "%s: bonds: %s", src, perr);
        goto out;
    }
    st->seconds_network = dem_seconds() - t0;
    st->pores = pn.npore;
    st->conduits = pn.nconduit;
    st->islands = pn.nisland;

    /* The undeformed pore network, for plots (Fig. 8) and export. */
    size_t nc = pn.nconduit;
    radius = xmalloc((nc ? nc : 1) * sizeof *radius);
    length = xmalloc((nc ? nc : 1) * sizeof *length);
    pore_conduit_geometry(&pn, &g, &b, NULL, NULL, o->radius_factor, o->length_factor, radius,
                          length);
    dem_section *ps = dem_new_section(s, "pores", "id:i x:f y:f area:f", pn.npore);
    for (size_t p = 0; p < pn.npore; p++) {
        DEM_I(ps, p, 0) = (int64_t)p;
        DEM_F(ps, p, 1) = pn.x[p];
        DEM_F(ps, p, 2) = pn.y[p];
        DEM_F(ps, p, 3) = pn.area[p];
    }
    dem_section *cs =
        dem_new_section(s, "conduits", "id:i bond:i pore_a:i pore_b:i radius:f length:f", nc);
    for (size_t c = 0; c < nc; c++) {
        DEM_I(cs, c, 0) = (int64_t)c;
        DEM_I(cs, c, 1) = pn.bond[c];
        DEM_I(cs, c, 2) = pn.pore_a[c];
        DEM_I(cs, c, 3) = pn.pore_b[c];
        DEM_F(cs, c, 4) = radius[c];
        DEM_F(cs, c, 5) = length[c];
    }

    int want[2] = {o->direction != FLOW_DIR_X, o->direction != FLOW_DIR_Y};
    for (int dir = 0; dir < 2; dir++)
        if (want[dir]) {
            solver[dir] = flow_solver_new(o->method, o->pcg_tol, o->balance_tol);
            flow_solver_set_ordering(solver[dir], o->ordering);
        }
    size_t nframe = fi.fr ? fi.nframe : 1;
    ux = xmalloc(g.n * sizeof *ux);
    uy = xmalloc(g.n * sizeof *uy);
    map = xmalloc((pn.npore ? pn.npore : 1) * sizeof *map);
    broken = xcalloc(g.n, 1);
    size_t nmerged = pore_coalesce(&pn, &b, NULL, map), applied = 0;
    double *kk = xmalloc(nframe * 2 * sizeof *kk), *bal = xcalloc(nframe, sizeof *bal);
    /* --pressures: per frame, pore and direction (frame-major); -1 for a
     * pore left out of the solve or a direction not computed. */
    double *pp = NULL, *pnode = NULL;
    if (pressures) {
        pp = xmalloc((nframe * pn.npore > 0 ? 2 * nframe * pn.npore : 1) * sizeof *pp);
        pnode = xmalloc((pn.npore ? pn.npore : 1) * sizeof *pnode);
    }
    double t1 = dem_seconds();
    int warned_rel[2] = {0, 0}, mm_written = 0;
    /* Frames whose platens have passed through each other (a collapsed
     * specimen's last critical state) have no permeability: no row. */
    char *collapsed = xcalloc(nframe, 1);
    size_t ncollapsed = 0;
    for (size_t f = 0; f < nframe; f++) {
        double W = g.box_width, Hh = g.box_height;
        const double *pux = NULL, *puy = NULL;
        int64_t event = 0;
        if (fi.fr) {
            event = DEM_I(fi.fr, f, fi.cf_event);
            /* Deformed box from the platen displacements. */
            Hh += DEM_F(fi.fr, f, fi.cf_ut) - DEM_F(fi.fr, f, fi.cf_ub);
            W += DEM_F(fi.fr, f, fi.cf_ur) - DEM_F(fi.fr, f, fi.cf_ul);
            if (fi.disp_start[f + 1] > fi.disp_start[f]) {
                for (int64_t k = fi.disp_start[f]; k < fi.disp_start[f + 1]; k++) {
                    size_t r = (size_t)fi.disp_rows[k];
                    int64_t gr = DEM_I(fi.disp, r, fi.cd_grain);
                    ux[gr] = DEM_F(fi.disp, r, fi.cd_ux);
                    uy[gr] = DEM_F(fi.disp, r, fi.cd_uy);
                }
                pux = ux;
                puy = uy;
            }
            if (!(Hh > 0) || !(W > 0)) {
                char where[512];
                dem_where(fi.fr, f, where, sizeof where);
                warn("%s: frame %zu: deformed box %g x %g is not positive (the specimen has "
                     "collapsed): no permeability row for this frame", where, f, W, Hh);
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
        /* The two directions are independent systems: solve them on two
         * threads (each solver has its own CHOLMOD context). */
        solve_job job[2];
        pthread_t th;
        int threaded = 0;
        for (int dir = 0; dir < 2; dir++) {
            job[dir].s = solver[dir];
            job[dir].net = &net;
            job[dir].dir = dir;
            job[dir].rc = 0;
        }
        if (want[0] && want[1] && pthread_create(&th, NULL, solve_job_run, &job[1]) == 0)
            threaded = 1;
        if (want[0])
            solve_job_run(&job[0]);
        if (threaded)
            pthread_join(th, NULL);
        else if (want[1])
            solve_job_run(&job[1]);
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
            int r = job[dir].rc;
            if (r != 0) {
                snprintf(err, errlen, "%s: frame %zu, %s direction: %s", src, f,
                         dir == FLOW_DIR_Y ? "y" : "x", job[dir].err);
                rc = r;
                goto out_frames_rc;
            }
            if (!res.connected) {
                warn("frame %zu: no open path from %s: k_%s = 0", f,
                     dir == FLOW_DIR_Y ? "bottom to top" : "left to right",
                     dir == FLOW_DIR_Y ? "yy" : "xx");
                continue;
            }
            double k = dir == FLOW_DIR_Y ? flow_permeability(res.q, Hh, W, t)
                                         : flow_permeability(res.q, W, Hh, t);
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
                double kf = dir == FLOW_DIR_Y ? Hh / (W * t) : W / (Hh * t);
                if (flow_write_matrix_market(solver[dir], o->matrix_market, kf, serr,
                                             sizeof serr) != 0) {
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
    if (st->balance_warnings)
        warn("%zu solve%s missed the flow-balance target %.0e (worst %.3g at frame %zu): the "
             "conductances span too many decades for double precision; k is accurate to about "
             "the balance, which the permeability section records per frame",
             st->balance_warnings, st->balance_warnings > 1 ? "s" : "", o->balance_warn,
             st->flow_balance, st->worst_balance_frame);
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
            else if (want[dir] && !warned_rel[dir]) {
                warn("k_%s of frame 0 is 0: relative k_%s written as 0", dir ? "xx" : "yy",
                     dir ? "xx" : "yy");
                warned_rel[dir] = 1;
            }
            DEM_F(pm, rw, 3 + dir) = rel;
        }
        DEM_F(pm, rw, 5) = bal[f];
    }
    free(collapsed);
    collapsed = NULL;
    if (pp) {
        dem_section *sp = dem_new_section(s, "pressures", "frame:i pore:i p_y:f p_x:f",
                                          nframe * pn.npore);
        for (size_t f = 0, r = 0; f < nframe; f++)
            for (size_t p = 0; p < pn.npore; p++, r++) {
                DEM_I(sp, r, 0) = (int64_t)f;
                DEM_I(sp, r, 1) = (int64_t)p;
                DEM_F(sp, r, 2) = pp[2 * r];
                DEM_F(sp, r, 3) = pp[2 * r + 1];
            }
    } else {
        dem_remove_section(s, "pressures"); /* stale: of an earlier run */
    }
    st->kyy = kk[0];
    st->kxx = kk[1];
    st->kyy_final = kk[2 * (nframe - 1)];
    st->kxx_final = kk[2 * (nframe - 1) + 1];
    dem_set(s, "flow_direction", o->direction == FLOW_DIR_Y ? "y" : o->direction == FLOW_DIR_X ? "x" : "both");
    dem_set_double(s, "flow_layer_thickness", t);
    dem_set(s, "flow_units", "mm^2");
    dem_set_double(s, "flow_radius_factor", o->radius_factor);
    dem_set_double(s, "flow_length_factor", o->length_factor);
    rc = 0;
    goto out_frames_rc;
out_frames:
    rc = -1;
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
