/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The LU factor of a square sparse matrix that is not symmetric (factor.h,
 * struct mech_lu): the updated geometry's consistent tangent of sliding
 * contacts.  UMFPACK behind it only; the symbolic analysis is kept while
 * the object lives (the caller makes a new one when the pattern changes).
 * The solve without refinement serves an older factor as the
 * preconditioner of a newer matrix (issue 33 item 3). */
#include "factor.h"

#include <stdlib.h>

#include <umfpack.h>

#include "util.h"

struct mech_lu {
    void *symbolic, *numeric;
    /* the matrix of the last factorization, borrowed (UMFPACK's solve
     * refines against it) */
    int64_t n;
    const int64_t *Ap, *Ai;
    const double *Ax;
};

mech_lu *mech_lu_new(void)
{
    return xcalloc(1, sizeof(mech_lu));
}

void mech_lu_free(mech_lu *f)
{
    if (!f)
        return;
    if (f->numeric)
        umfpack_dl_free_numeric(&f->numeric);
    if (f->symbolic)
        umfpack_dl_free_symbolic(&f->symbolic);
    free(f);
}

int mech_lu_factor(mech_lu *f, int64_t n, const int64_t *Ap, const int64_t *Ai, const double *Ax)
{
    SuiteSparse_long s = UMFPACK_OK;
    if (!f->symbolic)
        s = umfpack_dl_symbolic(n, n, Ap, Ai, Ax, &f->symbolic, NULL, NULL);
    if (f->numeric)
        umfpack_dl_free_numeric(&f->numeric);
    if (s == UMFPACK_OK)
        s = umfpack_dl_numeric(Ap, Ai, Ax, f->symbolic, &f->numeric, NULL, NULL);
    if (s != UMFPACK_OK && f->numeric)
        umfpack_dl_free_numeric(&f->numeric);
    f->n = n, f->Ap = Ap, f->Ai = Ai, f->Ax = Ax;
    return s == UMFPACK_OK ? 0 : -1;
}

int mech_lu_solve(const mech_lu *f, const double *b, double *x)
{
    SuiteSparse_long s =
        umfpack_dl_solve(UMFPACK_A, f->Ap, f->Ai, f->Ax, x, b, f->numeric, NULL, NULL);
    return s == UMFPACK_OK ? 0 : -1;
}

int mech_lu_psolve(const mech_lu *f, const double *b, double *x)
{
    /* no iterative refinement: it would refine against the matrix of the
     * factorization, which the preconditioned system no longer is (and
     * whose arrays may be gone), so none is given */
    double control[UMFPACK_CONTROL];
    umfpack_dl_defaults(control);
    control[UMFPACK_IRSTEP] = 0;
    if (!f->numeric)
        return -1;
    SuiteSparse_long s =
        umfpack_dl_solve(UMFPACK_A, NULL, NULL, NULL, x, b, f->numeric, control, NULL);
    return s == UMFPACK_OK ? 0 : -1;
}

int mech_lu_has_factor(const mech_lu *f) { return f && f->numeric; }
