/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The factor of K (mech.h, factor.h; section 4.3.3), the one file that
 * holds the solver's objects (struct mech_factor): K assembled as CHOLMOD
 * triplets, the analysis and the simplicial LDL' factorization, the pins
 * of the unloaded rigid modes found from its pivots, the rank-1/2/3 update
 * and downdate of the factor when springs change (cholmod_updown; the
 * changes themselves are lib/mech_springs.c's), rcond and the inertia,
 * and the solves' CHOLMOD side (the full solves with their buffers, the
 * sparse forward and dense back solves of the correction, the refinement's
 * and the tangent's solves); their logic is lib/mech_solve.c's. */
#include "mech.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <cholmod.h>

#include "factor.h"
#include "mech_internal.h"
#include "util.h"

/* K's CHOLMOD integers are mech_csc's int64_t (K's arrays are shared). */
_Static_assert(sizeof(SuiteSparse_long) == sizeof(int64_t), "SuiteSparse_long is not 64-bit");

struct mech_factor {
    cholmod_common c;   /* parameters, statistics, workspace (K is allocated with it) */
    cholmod_sparse *K;  /* K (upper triangle; its arrays are mech_system's K) */
    cholmod_factor *L;  /* simplicial LDL' of K (updatable) */
    int64_t *pinv;      /* inverse of L->Perm */
    cholmod_dense *X, *B, *Y, *E;         /* the full solve: B = F */
    cholmod_dense *B2, *X2, *Y2s, *E2s;   /* the two-column solve: B2 = [F Fc] */
    cholmod_dense *Z2c, *X2c, *Y2c, *E2c; /* the two-column correction solve */
    cholmod_dense *Zc2;                   /* ... its one-vector case */
    cholmod_dense *Rc, *Zc, *Xc, *Yc, *Ec, *Y2, *E2; /* correction buffers (factor's order) */
    cholmod_sparse *Bset, *Xset;          /* ... the rows of the sparse forward solve */
    char *cmark;                          /* touched rows of Rc */
    cholmod_dense *Rr, *Dr, *Yr, *Er;     /* the refinement's solve */
    mech_factor *parent; /* a twin (mech_factor_twin): the factor whose solver it uses */
    int ll;              /* a twin: LL' (1) or LDL' (0) */
};

/* The solver of f: its own, or its parent's for a twin. */
static cholmod_common *solver(mech_factor *f) { return f->parent ? &f->parent->c : &f->c; }

mech_factor *mech_factor_new(void)
{
    mech_factor *f = xcalloc(1, sizeof *f);
    cholmod_l_start(&f->c);
    f->c.print = 0;
    f->c.error_handler = NULL;
    return f;
}

void mech_factor_free(mech_factor *f)
{
    if (!f)
        return;
    if (f->parent) {
        cholmod_l_free_factor(&f->L, solver(f));
        free(f);
        return;
    }
    cholmod_l_free_factor(&f->L, &f->c);
    cholmod_dense **cd[] = {&f->X,   &f->B,   &f->Y,   &f->E,   &f->Rc,  &f->Zc,  &f->Xc,
                            &f->Yc,  &f->Ec,  &f->Y2,  &f->E2,  &f->B2,  &f->X2,  &f->Y2s,
                            &f->E2s, &f->Z2c, &f->X2c, &f->Y2c, &f->E2c, &f->Zc2, &f->Rr,
                            &f->Dr,  &f->Yr,  &f->Er};
    for (size_t i = 0; i < sizeof cd / sizeof *cd; i++)
        cholmod_l_free_dense(cd[i], &f->c);
    cholmod_l_free_sparse(&f->Bset, &f->c);
    cholmod_l_free_sparse(&f->Xset, &f->c);
    cholmod_l_finish(&f->c);
    free(f->cmark), free(f->pinv), free(f);
}

void mech_factor_release(mech_system *m)
{
    if (m->factor)
        cholmod_l_free_sparse(&m->factor->K, &m->factor->c);
    mech_factor_free(m->factor);
    m->factor = NULL;
    m->K = (mech_csc){0};
}

void mech_factor_drop(mech_system *m)
{
    cholmod_l_free_sparse(&m->factor->K, &m->factor->c);
    cholmod_l_free_factor(&m->factor->L, &m->factor->c);
    m->K = (mech_csc){0};
}

const char *mech_ordering_name(const mech_system *m)
{
    return m->analyze_ordering == CHOLMOD_AMD      ? "amd"
           : m->analyze_ordering == CHOLMOD_METIS  ? "metis"
           : m->analyze_ordering == CHOLMOD_NESDIS ? "nesdis"
                                                   : "other";
}

size_t mech_factor_order(const mech_factor *f) { return f->L ? f->L->n : 0; }

const int64_t *mech_factor_perm(const mech_factor *f)
{
    return f->L ? (const int64_t *)f->L->Perm : NULL;
}

double mech_factor_pivot(const mech_factor *f, size_t j)
{
    return ((const double *)f->L->x)[((const SuiteSparse_long *)f->L->p)[j]];
}

int mech_factor_last_status(const mech_factor *f)
{
    return f->parent ? f->parent->c.status : f->c.status;
}

int mech_factor_solve(mech_factor *f, const double *b, double *x)
{
    cholmod_common *c = solver(f);
    size_t n = f->L->n;
    cholmod_dense *B = cholmod_l_zeros(n, 1, CHOLMOD_REAL, c);
    if (!B)
        return -1;
    memcpy(B->x, b, n * sizeof *b);
    cholmod_dense *X = cholmod_l_solve(CHOLMOD_A, f->L, B, c);
    cholmod_l_free_dense(&B, c);
    if (!X)
        return -1;
    memcpy(x, X->x, n * sizeof *x);
    cholmod_l_free_dense(&X, c);
    return 0;
}

mech_factor *mech_factor_twin(mech_factor *f, int ll)
{
    mech_factor *t = xcalloc(1, sizeof *t);
    t->parent = f, t->ll = ll;
    return t;
}

/* The LL' twin's analysis: K's pattern, the parent's permutation given,
 * simplicial and postordered, the solver's settings restored. */
static cholmod_factor *analyze_ll(mech_factor *t, cholmod_sparse *A)
{
    cholmod_common *c = solver(t);
    int supernodal = c->supernodal, nmethods = c->nmethods, ordering = c->method[0].ordering,
        postorder = c->postorder;
    c->supernodal = CHOLMOD_SIMPLICIAL;
    c->nmethods = 1;
    c->method[0].ordering = CHOLMOD_GIVEN;
    c->postorder = 1;
    cholmod_factor *L = cholmod_l_analyze_p(A, t->parent->L->Perm, NULL, 0, c);
    c->supernodal = supernodal, c->nmethods = nmethods, c->method[0].ordering = ordering;
    c->postorder = postorder;
    return L;
}

int mech_factor_twin_factorize(mech_factor *t, const double *x)
{
    cholmod_common *c = solver(t);
    /* the matrix: K's pattern (its arrays, read only), the values x */
    cholmod_sparse A = *t->parent->K;
    A.x = (double *)x;
    if (!t->L && !t->ll && !(t->L = cholmod_l_copy_factor(t->parent->L, c)))
        return -1;
    if (!t->L && t->ll && !(t->L = analyze_ll(t, &A)))
        return -2;
    int final_ll = c->final_ll;
    if (t->ll)
        c->final_ll = 1; /* LL': stops at the first non-positive pivot (LDL' does not) */
    cholmod_l_factorize(&A, t->L, c);
    c->final_ll = final_ll;
    return c->status < 0 ? -3 : 0;
}

long mech_factor_nonpositive_pivots(const mech_factor *f)
{
    const SuiteSparse_long *Lp = f->L->p;
    const double *Lx = f->L->x;
    size_t n = f->L->n, upto = (size_t)f->L->minor < n ? (size_t)f->L->minor : n;
    long neg = upto < n; /* a zero pivot stops LDL': singular */
    for (size_t j = 0; j < upto; j++)
        neg += !(Lx[Lp[j]] > 0);
    return neg;
}

int mech_factor_completed(const mech_factor *f)
{
    return mech_factor_last_status(f) != CHOLMOD_NOT_POSDEF && (size_t)f->L->minor >= f->L->n;
}

int mech_factor_status(const mech_system *m) { return m->factor->c.status; }

static double kdiag(const mech_system *m, int64_t j)
{
    return m->K.x[mech_sparse_pos(&m->K, j, j)];
}

static void set_ordering(mech_system *m)
{
    mech_factor *f = m->factor;
    cholmod_common *c = &f->c;
    c->supernodal = CHOLMOD_SIMPLICIAL; /* cholmod_updown needs simplicial LDL' */
    c->final_ll = 0;
    c->final_super = 0;
    ordering_apply(c, m->ordering, m->ndof);
}

static int factor_status(mech_system *m, char *err, size_t errlen)
{
    mech_factor *f = m->factor;
    if (f->c.status < 0)
        return mech_fail(err, errlen, EXIT_SINGULAR, "CHOLMOD factorization failed (status %d)",
                         f->c.status);
    /* a zero (or NaN) pivot of LDL': the specimen can carry no load (exit 3) */
    if (f->c.status == CHOLMOD_NOT_POSDEF || (size_t)f->L->minor < f->L->n)
        return mech_fail(err, errlen, EXIT_COLLAPSE,
                         "the specimen can no longer carry load: K not positive definite "
                         "(CHOLMOD minor %ld of %zu: a zero pivot)",
                         (long)f->L->minor, f->L->n);
    return 0;
}

void mech_factor_invalidate(mech_system *m) { m->stale = 1; }

int mech_factor_stale(const mech_system *m) { return m->stale; }

long mech_factor_minor(const mech_system *m, size_t *order)
{
    mech_factor *f = m->factor;
    *order = f->L->n;
    return (long)f->L->minor;
}

static dem_status refactor_values(mech_system *m, const double *extra, char *err, size_t errlen);

dem_status mech_refactor(mech_system *m, char *err, size_t errlen)
{
    return refactor_values(m, NULL, err, errlen);
}

dem_status mech_refactor_extra(mech_system *m, const double *extra, char *err, size_t errlen)
{
    return refactor_values(m, extra, err, errlen);
}

/* The numeric factorization of K's values afresh, plus extra (K's pattern,
 * NULL: none) while factoring; K keeps the springs' values. */
static dem_status refactor_values(mech_system *m, const double *extra, char *err, size_t errlen)
{
    mech_factor *f = m->factor;
    double t0 = dem_seconds();
    mech_reassemble(m);
    size_t nnz = (size_t)m->K.p[m->ndof];
    double *Kx = m->K.x, *keep = NULL;
    if (extra) {
        keep = xmalloc((nnz ? nnz : 1) * sizeof *keep);
        memcpy(keep, Kx, nnz * sizeof *keep);
        for (size_t i = 0; i < nnz; i++)
            Kx[i] += extra[i];
    }
    int ok = cholmod_l_factorize(f->K, f->L, &f->c);
    if (keep) {
        memcpy(Kx, keep, nnz * sizeof *keep);
        free(keep);
    }
    if (!ok && f->c.status < 0)
        return mech_fail(err, errlen, EXIT_SINGULAR, "CHOLMOD factorization failed (status %d)",
                         f->c.status);
    int st = factor_status(m, err, errlen);
    m->refactorizations++;
    m->stale = 0;
    m->have_u0 = 0; /* a fresh factor: the next solve is a full one */
    m->have_u0c = 0;
    m->npend = 0;
    m->rcond = m->rcond_fresh = cholmod_l_rcond(f->L, &f->c);
    m->rcond_at_updown = m->updown_calls;
    if (m->rcond < m->rcond_min)
        m->rcond_min = m->rcond;
    m->t_factor += dem_seconds() - t0;
    if (st)
        return st;
    if (!(m->rcond > 0) || !isfinite(m->rcond))
        return mech_fail(err, errlen, EXIT_SINGULAR, "stiffness matrix is singular (rcond %g)",
                         m->rcond);
    return 0;
}

/* Is pivot j of the current LDL' factor a rigid mode (MECH_MODE_TOL)?
 * z = P' L^-T e_j satisfies z'Kz = D_j in exact arithmetic; evaluated from
 * K's entries it is free of the factor's rounding. */
int mech_pivot_is_rigid(mech_system *m, size_t j)
{
    mech_factor *f = m->factor;
    cholmod_dense *E = cholmod_l_zeros(m->ndof, 1, CHOLMOD_REAL, &f->c);
    if (!E)
        return 0;
    ((double *)E->x)[j] = 1;
    cholmod_dense *Zp = cholmod_l_solve(CHOLMOD_Lt, f->L, E, &f->c);
    cholmod_dense *Z = Zp ? cholmod_l_solve(CHOLMOD_Pt, f->L, Zp, &f->c) : NULL;
    int rigid = 0;
    if (Z) {
        const int64_t *Kp = m->K.p, *Ki = m->K.i;
        const double *Kx = m->K.x, *z = Z->x;
        double q = 0, qa = 0;
        for (size_t col = 0; col < m->ndof; col++)
            for (SuiteSparse_long p = Kp[col]; p < Kp[col + 1]; p++) {
                size_t i = (size_t)Ki[p];
                double v = Kx[p] * z[i] * z[col] * (i == col ? 1 : 2);
                q += v, qa += fabs(v);
            }
        rigid = qa > 0 && isfinite(q) && fabs(q) < MECH_MODE_TOL * qa;
    }
    cholmod_l_free_dense(&E, &f->c);
    cholmod_l_free_dense(&Zp, &f->c);
    cholmod_l_free_dense(&Z, &f->c);
    return rigid;
}

/* Pivots D_j of the simplicial LDL' factor that are tiny against the
 * diagonal of K mark rigid modes of the skeleton (mechanisms, floating
 * clusters, the free x-translation of the uniaxial case).  Pin each such
 * dof with a spring of its own diagonal size.  A pin on an unloaded rigid
 * mode carries exactly zero force (z^T F = 0); a loaded one would carry
 * the load, which mech_pin_force detects. */
static int pin_rigid_modes(mech_system *m, char *err, size_t errlen)
{
    mech_factor *f = m->factor;
    double dscale = 0;
    size_t npos = 0;
    for (size_t j = 0; j < m->ndof; j++) {
        double kd = kdiag(m, (int64_t)j);
        if (kd > 0)
            dscale += kd, npos++;
    }
    dscale = npos ? dscale / (double)npos : 1;
    for (int round = 0; round < 8; round++) {
        const SuiteSparse_long *Lp = f->L->p, *Perm = f->L->Perm;
        const double *Lx = f->L->x;
        /* an exactly zero pivot stops LDL' at L->minor: pin it, look no further */
        size_t upto = (size_t)f->L->minor < m->ndof ? (size_t)f->L->minor + 1 : m->ndof;
        size_t added = 0, tested = 0;
        for (size_t j = 0; j < upto; j++) {
            int64_t dof = Perm[j];
            double kd = kdiag(m, dof), dj = Lx[Lp[j]];
            if (j + 1 < upto || upto == m->ndof) {
                double scale = kd > 0 ? kd : dscale;
                if (dj > MECH_PIVOT_SUSPECT * scale)
                    continue;
                if (dj > MECH_PIVOT_TOL * scale) {
                    if (tested++ >= MECH_SUSPECTS_MAX)
                        continue;
                    m->pin_suspects++;
                    if (!mech_pivot_is_rigid(m, j))
                        continue;
                    m->pin_suspects_rigid++;
                }
            }
            double kp = kd > 0 ? kd : dscale;
            m->pin_dof = xrealloc(m->pin_dof, (m->npin + 1) * sizeof *m->pin_dof);
            m->pin_k = xrealloc(m->pin_k, (m->npin + 1) * sizeof *m->pin_k);
            m->pin_dof[m->npin] = dof;
            m->pin_k[m->npin] = kp;
            m->npin++;
            added++;
        }
        if (!added)
            return factor_status(m, err, errlen);
        for (size_t p = m->npin - added; p < m->npin; p++)
            m->K.x[mech_sparse_pos(&m->K, m->pin_dof[p], m->pin_dof[p])] += m->pin_k[p];
        double t0 = dem_seconds();
        cholmod_l_factorize(f->K, f->L, &f->c);
        m->t_factor += dem_seconds() - t0;
        m->pin_rounds++;
        if (f->c.status < 0)
            return mech_fail(err, errlen, EXIT_SINGULAR,
                             "CHOLMOD factorization failed (status %d)", f->c.status);
    }
    return mech_fail(err, errlen, EXIT_SINGULAR,
                     "could not restrain the rigid modes of the skeleton");
}

void mech_inverse_perm(mech_system *m)
{
    mech_factor *f = m->factor;
    const SuiteSparse_long *Perm = f->L->Perm;
    for (size_t j = 0; j < m->ndof; j++)
        f->pinv[Perm[j]] = (int64_t)j;
}

/* K = TM^T KM TM (Eq. 5) as triplets; every structural entry is kept,
 * even where it is zero now, so degraded bonds keep their place in the
 * pattern and the analysis stays valid. */
int mech_assemble_K(mech_system *m, char *err, size_t errlen)
{
    cholmod_common *c = &m->factor->c;
    size_t nd = m->ndof;
    size_t nt = nd;
    for (size_t k = 0; k < m->nbond; k++)
        nt += 21;
    cholmod_triplet *T = cholmod_l_allocate_triplet(nd, nd, nt, 1, CHOLMOD_REAL, c);
    if (!T)
        return mech_fail(err, errlen, EXIT_DATA, "out of memory assembling K (%zu dofs)", nd);
    SuiteSparse_long *Ti = T->i, *Tj = T->j;
    double *Tx = T->x;
    size_t t = 0;
    for (size_t j = 0; j < nd; j++)
        Ti[t] = Tj[t] = (SuiteSparse_long)j, Tx[t++] = 0;
    for (size_t k = 0; k < m->nbond; k++) {
        const int64_t *d = m->sdof + 6 * k;
        const double *bn = m->bn + 6 * k, *bs = m->bs + 6 * k;
        for (int p = 0; p < 6; p++) {
            if (d[p] < 0)
                continue;
            for (int q = 0; q < 6; q++) {
                if (d[q] < 0 || d[p] > d[q])
                    continue;
                Ti[t] = d[p], Tj[t] = d[q];
                Tx[t++] = m->kn[k] * bn[p] * bn[q] + m->ks[k] * bs[p] * bs[q];
            }
        }
    }
    T->nnz = t;
    cholmod_sparse *K = cholmod_l_triplet_to_sparse(T, t, c);
    cholmod_l_free_triplet(&T, c);
    if (!K)
        return mech_fail(err, errlen, EXIT_DATA, "out of memory assembling K (%zu dofs)", nd);
    m->factor->K = K;
    m->K = (mech_csc){nd, K->p, K->i, K->x};
    return 0;
}

/* The CHOLMOD analysis (fill-reducing ordering, symbolic factor). */
int mech_analyze_K(mech_system *m, char *err, size_t errlen)
{
    mech_factor *f = m->factor;
    set_ordering(m);
    double t0 = dem_seconds();
    f->L = cholmod_l_analyze(f->K, &f->c);
    if (!f->L)
        return mech_fail(err, errlen,
                         f->c.status == CHOLMOD_NOT_INSTALLED ? EXIT_USAGE : EXIT_DATA,
                         "CHOLMOD analysis failed (status %d%s)", f->c.status,
                         f->c.status == CHOLMOD_NOT_INSTALLED ? ": ordering not installed" : "");
    m->t_analyze = dem_seconds() - t0;
    m->t_factor += m->t_analyze;
    m->analyze_lnz = f->c.lnz;
    m->analyze_flops = f->c.fl;
    m->analyze_ordering = f->L->ordering;
    return 0;
}

/* The first factorization (LDL' even if some rigid mode makes a pivot ~0),
 * the pins of the unloaded rigid modes, the factor's rcond, the solve's
 * right-hand side. */
int mech_first_factor(mech_system *m, char *err, size_t errlen)
{
    mech_factor *f = m->factor;
    size_t nd = m->ndof;
    f->pinv = xcalloc(nd ? nd : 1, sizeof *f->pinv);
    double t0 = dem_seconds();
    cholmod_l_factorize(f->K, f->L, &f->c);
    m->t_first_factor = dem_seconds() - t0;
    m->t_factor += m->t_first_factor;
    if (f->c.status < 0)
        return mech_fail(err, errlen, EXIT_SINGULAR, "CHOLMOD factorization failed (status %d)",
                         f->c.status);
    int st = pin_rigid_modes(m, err, errlen);
    if (st)
        return st;
    m->rcond = m->rcond_fresh = m->rcond_min = cholmod_l_rcond(f->L, &f->c);
    m->rcond_at_updown = m->updown_calls;
    m->refactorizations = 0;
    mech_inverse_perm(m);
    f->B = cholmod_l_zeros(nd, 1, CHOLMOD_REAL, &f->c);
    memcpy(f->B->x, m->F, nd * sizeof(double));
    return 0;
}

/* One cholmod_updown call: L L' +/- C C' with the columns of C given as
 * scale^2 times the coefficient vectors (rows permuted into the factor's
 * order with the inverse of L->Perm, as cholmod_submatrix(C, L->Perm)
 * would; each column sorted). */

/* Apply the update (update 1) or downdate (0) of the columns C to K's
 * factor, and free C.  0, or EXIT_SINGULAR with a message. */
static int updown_apply(mech_system *m, int update, cholmod_sparse *C, char *err, size_t errlen)
{
    mech_factor *f = m->factor;
    int ok = cholmod_l_updown(update, C, f->L, &f->c);
    cholmod_l_free_sparse(&C, &f->c);
    m->updown_calls++;
    if (!ok || f->c.status < 0)
        return mech_fail(err, errlen, EXIT_SINGULAR,
                         "CHOLMOD update/downdate failed (status %d)", f->c.status);
    return 0;
}

/* Append the column sc vec of a spring's 6 local dofs d (rows in the
 * factor's order, sorted) to C's arrays from entry nz, the column starting
 * at start; the new nz. */
static SuiteSparse_long column_append(const mech_system *m, const int64_t *d, double sc,
                                      const double *vec, SuiteSparse_long start,
                                      SuiteSparse_long nz, SuiteSparse_long *Ci, double *Cx)
{
    mech_factor *f = m->factor;
    for (int p = 0; p < 6; p++) {
        if (d[p] < 0)
            continue;
        SuiteSparse_long r = f->pinv[d[p]];
        SuiteSparse_long q = nz++;
        while (q > start && Ci[q - 1] > r) { /* insertion sort */
            Ci[q] = Ci[q - 1];
            Cx[q] = Cx[q - 1];
            q--;
        }
        Ci[q] = r;
        Cx[q] = sc * vec[p];
    }
    return nz;
}

int mech_updown(mech_system *m, size_t k, int update, const double *scale2,
                const double *const *vec, int ncol, char *err, size_t errlen)
{
    mech_factor *f = m->factor;
    const int64_t *d = m->sdof + 6 * k;
    cholmod_sparse *C = cholmod_l_allocate_sparse(m->ndof, (size_t)ncol, 6 * (size_t)ncol, 1, 1,
                                                  0, CHOLMOD_REAL, &f->c);
    if (!C)
        return mech_fail(err, errlen, EXIT_DATA, "out of memory in the factor update");
    SuiteSparse_long *Cp = C->p, *Ci = C->i;
    double *Cx = C->x;
    SuiteSparse_long nz = 0;
    for (int col = 0; col < ncol; col++) {
        Cp[col] = nz;
        double sc = sqrt(scale2[col]);
        nz = column_append(m, d, sc, vec[col], Cp[col], nz, Ci, Cx);
    }
    Cp[ncol] = nz;
    return updown_apply(m, update, C, err, errlen);
}

/* One cholmod_updown call for many springs: L L' + C C' (update) or
 * L L' - C C' with a column sqrt(|dk|) b for each entry of the list whose
 * change dk has that sign (rows in the factor's order, each column sorted,
 * as updown does for one spring).  CHOLMOD takes the columns up to 8 at a
 * time along the union of their paths: one traversal for a pass of the
 * slip loop instead of one per spring. */
int mech_updown_many(mech_system *m, int update, size_t n, const size_t *bond,
                     const double *dkn, const double *dks, char *err, size_t errlen)
{
    mech_factor *f = m->factor;
    size_t ncol = 0;
    for (size_t i = 0; i < n; i++)
        ncol += (update ? dkn[i] > 0 : dkn[i] < 0) + (update ? dks[i] > 0 : dks[i] < 0);
    if (!ncol)
        return 0;
    cholmod_sparse *C = cholmod_l_allocate_sparse(m->ndof, ncol, 6 * ncol, 1, 1, 0, CHOLMOD_REAL,
                                                  &f->c);
    if (!C)
        return mech_fail(err, errlen, EXIT_DATA, "out of memory in the factor update");
    SuiteSparse_long *Cp = C->p, *Ci = C->i;
    double *Cx = C->x;
    SuiteSparse_long nz = 0;
    size_t col = 0;
    for (size_t i = 0; i < n; i++) {
        const int64_t *d = m->sdof + 6 * bond[i];
        for (int w = 0; w < 2; w++) {
            double dk = w ? dks[i] : dkn[i];
            if (!(update ? dk > 0 : dk < 0))
                continue;
            const double *vec = (w ? m->bs : m->bn) + 6 * bond[i];
            double sc = sqrt(fabs(dk));
            Cp[col] = nz;
            nz = column_append(m, d, sc, vec, Cp[col], nz, Ci, Cx);
            col++;
        }
    }
    Cp[ncol] = nz;
    return updown_apply(m, update, C, err, errlen);
}

double mech_current_rcond(mech_system *m)
{
    mech_factor *f = m->factor;
    if (!m->stale && m->updown_calls != m->rcond_at_updown) {
        m->rcond = cholmod_l_rcond(f->L, &f->c);
        m->rcond_at_updown = m->updown_calls;
        if (m->rcond < m->rcond_min)
            m->rcond_min = m->rcond;
    }
    return m->rcond;
}

/* Negative pivots D_jj of the current simplicial LDL' factor (its
 * inertia: K + K_sigma is positive definite only with none). */
size_t mech_factor_negative_pivots(const mech_system *m)
{
    mech_factor *f = m->factor;
    const cholmod_factor *L = f->L;
    if (!L || L->is_super || L->is_ll)
        return 0;
    const SuiteSparse_long *Lp = L->p;
    const double *Lx = L->x;
    size_t neg = 0;
    for (size_t j = 0; j < L->n; j++)
        neg += Lx[Lp[j]] < 0;
    return neg;
}

/* ---- the solves' CHOLMOD side (their logic: lib/mech_solve.c) ---- */

const double *mech_factor_solve_F(mech_system *m)
{
    mech_factor *f = m->factor;
    memcpy(f->B->x, m->F, m->ndof * sizeof(double));
    if (!cholmod_l_solve2(CHOLMOD_A, f->L, f->B, NULL, &f->X, NULL, &f->Y, &f->E, &f->c))
        return NULL;
    return f->X->x;
}

const double *mech_factor_solve_pair(mech_system *m, int *oom)
{
    mech_factor *f = m->factor;
    size_t n = m->ndof;
    *oom = 0;
    if (!f->B2) {
        f->B2 = cholmod_l_zeros(n, 2, CHOLMOD_REAL, &f->c);
        if (!f->B2) {
            *oom = 1;
            return NULL;
        }
    }
    memcpy(f->B2->x, m->F, n * sizeof(double));
    memcpy((double *)f->B2->x + n, m->Fc, n * sizeof(double));
    if (!cholmod_l_solve2(CHOLMOD_A, f->L, f->B2, NULL, &f->X2, NULL, &f->Y2s, &f->E2s, &f->c))
        return NULL;
    return f->X2->x;
}

const double *mech_factor_solve_refine(mech_system *m, const double *r, int *oom)
{
    mech_factor *f = m->factor;
    size_t n = m->ndof;
    *oom = 0;
    if (!f->Rr)
        f->Rr = cholmod_l_zeros(n, 1, CHOLMOD_REAL, &f->c);
    if (!f->Rr) {
        *oom = 1;
        return NULL;
    }
    memcpy(f->Rr->x, r, n * sizeof *r);
    if (!cholmod_l_solve2(CHOLMOD_A, f->L, f->Rr, NULL, &f->Dr, NULL, &f->Yr, &f->Er, &f->c))
        return NULL;
    return f->Dr->x;
}

int mech_factor_solve_rhs(mech_system *m, const double *rhs, double *x)
{
    mech_factor *f = m->factor;
    cholmod_dense *B = cholmod_l_zeros(m->ndof, 1, CHOLMOD_REAL, &f->c);
    if (!B)
        return -1;
    memcpy(B->x, rhs, m->ndof * sizeof(double));
    cholmod_dense *X = cholmod_l_solve(CHOLMOD_A, f->L, B, &f->c);
    cholmod_l_free_dense(&B, &f->c);
    if (!X)
        return -2;
    memcpy(x, X->x, m->ndof * sizeof(double));
    cholmod_l_free_dense(&X, &f->c);
    return 0;
}

/* The forward half of the correction solve for the reference solution
 * u0: y = L^-1 P r, r = -sum over the pending changes of b (dk b'u0), on
 * the elimination tree above the changed springs' rows (cholmod_solve2
 * with Bset), written into the dense column zcol (zero elsewhere; NULL:
 * the single right-hand side's Zc).  0, or 1: the caller solves in full. */
static int correction_forward(mech_system *m, const double *u0, double *zcol)
{
    mech_factor *f = m->factor;
    size_t n = m->ndof;
    cholmod_common *c = &f->c;
    if (!f->Rc) {
        f->Rc = cholmod_l_zeros(n, 1, CHOLMOD_REAL, c);
        f->Zc = cholmod_l_zeros(n, 1, CHOLMOD_REAL, c);
        f->cmark = xcalloc(n ? n : 1, 1);
        if (!f->Rc || !f->Zc)
            return 1;
    }
    if (!zcol) /* the single right-hand side's buffer */
        zcol = f->Zc->x;
    size_t cap = 6 * m->npend;
    if (!f->Bset || f->Bset->nzmax < cap) {
        if (f->Bset)
            cholmod_l_free_sparse(&f->Bset, c);
        f->Bset =
            cholmod_l_allocate_sparse(n, 1, cap < 64 ? 64 : 2 * cap, 1, 1, 0, CHOLMOD_PATTERN, c);
        if (!f->Bset)
            return 1;
    }
    double *R = f->Rc->x;
    SuiteSparse_long *Bi = f->Bset->i, *Bp = f->Bset->p;
    size_t nz = 0;
    for (size_t q = 0; q < m->npend; q++) {
        size_t k = m->pend_k[q];
        const int64_t *d = m->sdof + 6 * k;
        const double *bn = m->bn + 6 * k, *bs = m->bs + 6 * k;
        double dn, ds;
        mech_spring_disp(m, k, u0, &dn, &ds);
        double fn = m->pend_dkn[q] * dn, fs = m->pend_dks[q] * ds;
        double mr = m->pend_dkr && m->pend_dkr[q] != 0 /* --bending */
                        ? m->pend_dkr[q] * mech_spring_rot(m, k, u0)
                        : 0;
        for (int p = 0; p < 6; p++) {
            if (d[p] < 0)
                continue;
            SuiteSparse_long i = f->pinv[d[p]];
            R[i] -= bn[p] * fn + bs[p] * fs + mech_bend_br[p] * mr;
            if (!f->cmark[i])
                f->cmark[i] = 1, Bi[nz++] = i;
        }
    }
    for (size_t a = 1; a < nz; a++) {
        SuiteSparse_long v = Bi[a];
        size_t b = a;
        for (; b > 0 && Bi[b - 1] > v; b--)
            Bi[b] = Bi[b - 1];
        Bi[b] = v;
    }
    Bp[0] = 0, Bp[1] = (SuiteSparse_long)nz;
    int ok = cholmod_l_solve2(CHOLMOD_L, f->L, f->Rc, f->Bset, &f->Xc, &f->Xset, &f->Y2, &f->E2, c);
    for (size_t a = 0; a < nz; a++)
        R[Bi[a]] = 0, f->cmark[Bi[a]] = 0;
    if (!ok)
        return 1;
    const double *Xv = f->Xc->x;
    const SuiteSparse_long *Xi = f->Xset->i, *Xp = f->Xset->p;
    for (SuiteSparse_long a = Xp[0]; a < Xp[1]; a++)
        zcol[Xi[a]] = Xv[Xi[a]];
    return 0;
}

int mech_factor_correct(mech_system *m, const double *u0, double *u)
{
    mech_factor *f = m->factor;
    /* y = L^-1 P r on the elimination tree of the changed rows, into Zc */
    if (correction_forward(m, u0, NULL))
        return 1;
    double *Z = f->Zc->x;
    const SuiteSparse_long *Xi = f->Xset->i, *Xp = f->Xset->p;
    int ok = cholmod_l_solve2(CHOLMOD_DLt, f->L, f->Zc, NULL, &f->X, NULL, &f->Yc, &f->Ec, &f->c);
    for (SuiteSparse_long a = Xp[0]; a < Xp[1]; a++)
        Z[Xi[a]] = 0;
    if (!ok)
        return 1;
    const double *z = f->X->x;
    const SuiteSparse_long *Perm = f->L->Perm;
    for (size_t i = 0; i < m->ndof; i++) {
        size_t j = (size_t)Perm[i];
        u[j] = u0[j] + z[i];
    }
    return 0;
}

int mech_factor_correct_one(mech_system *m, int by_c, double scale, double *u, double *uc)
{
    mech_factor *f = m->factor;
    size_t n = m->ndof;
    if (!f->Zc2) {
        f->Zc2 = cholmod_l_zeros(n, 1, CHOLMOD_REAL, &f->c);
        if (!f->Zc2)
            return 1;
    }
    double *Z = f->Zc2->x;
    int bad = correction_forward(m, by_c ? m->u0c : m->u0, Z);
    int ok = !bad && cholmod_l_solve2(CHOLMOD_DLt, f->L, f->Zc2, NULL, &f->X2c, NULL, &f->Y2c,
                                      &f->E2c, &f->c);
    memset(Z, 0, n * sizeof *Z);
    if (!ok)
        return 1;
    const double *z = f->X2c->x;
    const SuiteSparse_long *Perm = f->L->Perm;
    for (size_t i = 0; i < n; i++) {
        size_t j = (size_t)Perm[i];
        u[j] = m->u0[j] + (by_c ? 0 : z[i]);
        uc[j] = m->u0c[j] + scale * z[i];
    }
    return 0;
}

int mech_factor_correct_pair(mech_system *m, double *u, double *uc)
{
    mech_factor *f = m->factor;
    size_t n = m->ndof;
    if (!f->Z2c) {
        f->Z2c = cholmod_l_zeros(n, 2, CHOLMOD_REAL, &f->c);
        if (!f->Z2c)
            return 1;
    }
    double *Z = f->Z2c->x;
    int bad = correction_forward(m, m->u0, Z) || correction_forward(m, m->u0c, Z + n);
    int ok = !bad && cholmod_l_solve2(CHOLMOD_DLt, f->L, f->Z2c, NULL, &f->X2c, NULL, &f->Y2c,
                                      &f->E2c, &f->c);
    memset(Z, 0, 2 * n * sizeof *Z);
    if (!ok)
        return 1;
    const double *z = f->X2c->x;
    const SuiteSparse_long *Perm = f->L->Perm;
    for (size_t i = 0; i < n; i++) {
        size_t j = (size_t)Perm[i];
        u[j] = m->u0[j] + z[i];
        uc[j] = m->u0c[j] + z[n + i];
    }
    return 0;
}
