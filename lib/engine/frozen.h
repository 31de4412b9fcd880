/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The frozen geometry of the event engine (the paper's loop, section
 * 4.3.3; internal to lib/frozen*.c): equilibrium on the packed geometry
 * under the unit load (proportional control) or the pair F_c, F (held +
 * ramp and path controls; docs/MODEL-mechanics.md, "Non-proportional
 * loading"), the load factor of every element, and the degradation of the
 * one that fails.
 *   lib/engine/frozen_solve.c   the solves: factor policy, residual acceptance,
 *                        the tension / compression sides of the bonds;
 *   lib/engine/frozen_slip.c    the frictional model's slip statuses;
 *   lib/engine/frozen_search.c  the load factors of the next failure, the
 *                        critical state of an element, the stability step;
 *   lib/engine/frozen.c         the strategy table, the checks after a solve and
 *                        the load-bearing paths. */
#ifndef DEM_FROZEN_H
#define DEM_FROZEN_H

#include "run.h"
#include "stability.h"

/* The bonds of the last load-bearing path found between two walls: while every one
 * of them still bears compression the path stands and no search is needed
 * (a failure away from it cannot cut it).  At 10^6 grains the search over
 * the whole specimen after every event was a fifth of the event's time. */
typedef struct {
    size_t *bond; /* wall bond, grain bonds..., wall bond (reversed) */
    size_t n;
    int have;
} bearing_path_witness;

/* Scratch of the load-path searches. */
typedef struct {
    char *seen;
    size_t *queue, *pbond;
    bearing_path_witness axial, lateral;
} bearing_scratch;

/* The frozen geometry's state: the search's scratch and, under a held
 * part (two right-hand sides), the trace of u_c + lambda u_v. */
typedef struct {
    double *fmax, *fmaxc;  /* per grain: largest compressive bond force (rate; held part) */
    int64_t *fbond, *fbondc; /* ... and its bond */
    bearing_scratch ps;
    candidate *batch;
    size_t batch_cap;
    stability_system stab;
    int cascade;           /* the step is the cascade at lambda 0 (fbondc) */
    /* two right-hand sides */
    double *uv;            /* K^-1 F (x->u points here between records) */
    double *uc;            /* K^-1 F_c */
    double *ut;            /* the total displacement of the event being recorded */
    double *lam_s;         /* per bond: lambda of its dn = 0 crossing (side-dependent bonds) */
    double lo;             /* the trace's lower end: 0 at a restart, else the last crossing */
    long crossings;        /* contact events in this trace (capped) */
    long cross_cap;
    int no_crossings;      /* the cap was hit: crossings ignored until the restart */
    int strain0_set;       /* x->strain0 taken at the first restart */
    /* the bonds flipped by this trace's contact events and their sides at
     * its start (flip_back puts them back before the restart's solve) */
    size_t *flipped, nflipped;
    unsigned char *side0, *in_flipped;
} frozen_ctx;

/* lib/engine/frozen_solve.c */
int frozen_refactor(loop_ctx *x);
int frozen_solve(loop_ctx *x, double *resid);
int frozen_solve_pair(loop_ctx *x, frozen_ctx *a, double *resid);
int frozen_set_side(loop_ctx *x, size_t k, int want);
int frozen_consistent_status(loop_ctx *x, double *resid);
int frozen_consistent_status_affine(loop_ctx *x, frozen_ctx *a, double *resid);
size_t frozen_side_mismatches(const loop_ctx *x);
size_t frozen_side_mismatches_affine(const loop_ctx *x, const frozen_ctx *a);
int frozen_flip_back(loop_ctx *x, frozen_ctx *a);
void frozen_note_flip(frozen_ctx *a, const mech_system *m, size_t k);

/* lib/engine/frozen_slip.c */
void frozen_slip_init(loop_ctx *x);
int frozen_slip_status(loop_ctx *x, double *resid);

/* lib/engine/frozen_search.c */
int frozen_search(loop_ctx *x, double *lambda_min, double *fmax, int64_t *fbond);
size_t frozen_batch(loop_ctx *x, double best, candidate **list, size_t *cap);
void frozen_element_rec(loop_ctx *x, int kind, size_t id, const int64_t *fbond, event_rec *r);
void frozen_affine_search(loop_ctx *x, frozen_ctx *a, int64_t *fbond, double *fmaxc,
                          int64_t *fbondc, double *lam_f, double *lam_x, size_t *kx, int *ckind,
                          size_t *cid);
void frozen_affine_element_rec(loop_ctx *x, frozen_ctx *a, int kind, size_t id,
                               const int64_t *fbond, double lambda, event_rec *r);
int frozen_stability_step(loop_ctx *x, stability_system *s, double lambda_min, double *cap,
                          int *stop, candidate *pick, int *pick_mode);

#endif
