/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The factorization benchmark of pipelines/bench-factor.sh (issue 33 item
 * 5; docs/studies/2026-12-25-factor.md): K (assemble --matrix-market)
 * analysed once with AMD (as mech.c does), then factored R times by
 * CHOLMOD's simplicial LDL' (today's K factor, updatable) and R times by
 * its supernodal LL' (BLAS-3 on dense fronts: which BLAS the process loads
 * decides its speed), each factorization's CPU seconds (process CPU
 * clock, so that BLAS threads count).  The unloaded rigid modes that
 * mech.c pins would stop an LL' early: each diagonal entry gets 1e-6 of
 * the mean diagonal, so that both factorizations run to the end.  Prints one line per method: method,
 * the median and minimum CPU seconds, lnz, flops.
 * Usage: bench_cholmod K.mtx [R] */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include <cholmod.h>

static double cpu(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static int run(cholmod_sparse *A, int super, int reps, cholmod_common *c)
{
    c->supernodal = super ? CHOLMOD_SUPERNODAL : CHOLMOD_SIMPLICIAL;
    c->nmethods = 1;
    c->method[0].ordering = CHOLMOD_AMD;
    c->postorder = 1;
    c->final_ll = 0;
    cholmod_factor *L = cholmod_l_analyze(A, c);
    if (!L)
        return 1;
    double *t = malloc((size_t)reps * sizeof *t);
    for (int r = 0; r < reps; r++) {
        double t0 = cpu();
        cholmod_l_factorize(A, L, c);
        t[r] = cpu() - t0;
        if (c->status != CHOLMOD_OK || L->minor < L->n)
            return 1;
    }
    qsort(t, (size_t)reps, sizeof *t, cmp);
    printf("%s\t%.6f\t%.6f\t%.0f\t%.4g\n", super ? "supernodal" : "simplicial", t[reps / 2], t[0],
           c->lnz, c->fl);
    free(t);
    cholmod_l_free_factor(&L, c);
    return 0;
}

int main(int argc, char **argv)
{
    if (argc < 2 || argc > 3) {
        fprintf(stderr, "usage: bench_cholmod K.mtx [REPEATS]\n");
        return 2;
    }
    int reps = argc > 2 ? atoi(argv[2]) : 11;
    if (reps < 1)
        reps = 1;
    FILE *f = fopen(argv[1], "r");
    if (!f) {
        fprintf(stderr, "bench_cholmod: cannot open %s\n", argv[1]);
        return 1;
    }
    cholmod_common c;
    cholmod_l_start(&c);
    c.print = 0;
    cholmod_sparse *A = cholmod_l_read_sparse(f, &c);
    fclose(f);
    if (!A) {
        fprintf(stderr, "bench_cholmod: %s: not a sparse matrix\n", argv[1]);
        return 1;
    }
    /* the pins' stand-in: a shift of the diagonal (upper triangle stored) */
    SuiteSparse_long *Ap = A->p, *Ai = A->i;
    double *Ax = A->x, dsum = 0;
    size_t n = A->ncol;
    for (size_t j = 0; j < n; j++)
        for (SuiteSparse_long p = Ap[j]; p < Ap[j + 1]; p++)
            dsum += (size_t)Ai[p] == j ? Ax[p] : 0;
    for (size_t j = 0; j < n; j++)
        for (SuiteSparse_long p = Ap[j]; p < Ap[j + 1]; p++)
            Ax[p] += (size_t)Ai[p] == j ? 1e-6 * dsum / (double)(n ? n : 1) : 0;
    int bad = run(A, 0, reps, &c) || run(A, 1, reps, &c);
    cholmod_l_free_sparse(&A, &c);
    cholmod_l_finish(&c);
    if (bad)
        fprintf(stderr, "bench_cholmod: the factorization failed (status %d)\n", c.status);
    return bad;
}
