/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The solver of the updated geometry's restoration of equilibrium (lib/
 * updated_restore.c; docs/MODEL-large.md, "Equilibrium on the deformed
 * geometry"), as an object with parameters and a convergence reason (after
 * PETSc's SNES): every knob has a default (solver_defaults), a load-step
 * option --solver-NAME (SOLVER_OPTS, in --help), and a header key
 * solver_NAME written only when it differs from its default; each
 * restoration ends with a reason counted in the stats. */
#ifndef DEM_SOLVER_H
#define DEM_SOLVER_H

#include <stddef.h>

#include "stream.h"

typedef struct {
    double step_fraction;  /* the largest grain translation of a step, x the smallest radius */
    int plain_iter;        /* iterations of a plain restoration; more is an instability */
    int max_iter;          /* iterations of one restoration before dynamic relaxation / failure */
    int halvings;          /* halvings of a step whose residual grew */
    int flips;             /* tangent changes of a spring after which it only stiffens */
    long relax_steps;      /* dynamic relaxation: steps at most */
    double relax_damping;  /* ... Cundall's local damping */
    int relax_rounds;      /* relaxations of one restoration at most (Newton after each) */
    int stall;             /* iterations without a new best residual: a stall */
    double accept;         /* a stalled restoration ends at its best state if |R| / |F| <= this */
    double slow;           /* a step that leaves more of the residual asks for a fresh tangent */
    int refresh_iter;      /* a fresh tangent after this many iterations */
    int lu_halvings;       /* halvings of a step on the consistent tangent */
    int lu_stall;          /* iterations without halving its residual: back to the symmetric */
    int lu_retry;          /* symmetric iterations before the consistent tangent is tried again */
    int lu_tries;          /* tries of the consistent tangent in one restoration */
    double contact_margin; /* pairs within this gap (x the smaller radius) are candidate contacts */
    double moved;          /* a grain that moves more than this (x its radius) in an instability */
    double beyond;         /* an element below 1 - this of its envelope fails in the cascade */
} solver_params;

void solver_defaults(solver_params *p);

/* Why a restoration ended. */
enum {
    SOLVER_CONVERGED = 0, /* |R| / |F| at the tolerance (Newton) */
    SOLVER_RELAXED,       /* ... after dynamic relaxation */
    SOLVER_ACCEPTED,      /* stalled at a best state with |R| / |F| <= accept */
    SOLVER_FAILED,        /* not restored: the run ends (exit 3) */
    SOLVER_NREASONS
};
const char *solver_reason_name(int reason);

/* The knobs, for options and header keys. */
typedef struct {
    const char *name;  /* option --solver-NAME, header key solver_NAME (with _ for -) */
    int kind;          /* 0 double, 1 int, 2 long */
    size_t offset;     /* in solver_params */
} solver_knob;
extern const solver_knob solver_knobs[];
extern const size_t solver_nknobs;

/* 1 when every knob has its default. */
int solver_is_default(const solver_params *p);
/* The header keys of the knobs that differ from their defaults. */
void solver_header(dem_stream *s, const solver_params *p);

/* The load-step options of the knobs (rows of an opt_spec table; opt.h). */
#define SOLVER_OPT(p, field, kind, name, lo, hi, help)                                          \
    {"solver-" name, kind, &(p)->field, OPT_DEST, "--geometry updated, the restoration: " help,  \
     lo, hi, NULL}
#define SOLVER_OPTS(p)                                                                         \
    SOLVER_OPT(p, step_fraction, OPT_DOUBLE, "step-fraction", 1e-6, 1,                          \
               "the largest grain translation of a step, times the smallest radius"),           \
    SOLVER_OPT(p, plain_iter, OPT_INT, "plain-iter", 1, 1000000,                                \
               "iterations of a plain restoration; more (or a limited step) is an instability"), \
    SOLVER_OPT(p, max_iter, OPT_INT, "max-iter", 1, 100000000,                                  \
               "iterations of one restoration before dynamic relaxation"),                      \
    SOLVER_OPT(p, halvings, OPT_INT, "halvings", 0, 60, "halvings of a step whose residual grew"), \
    SOLVER_OPT(p, flips, OPT_INT, "flips", 0, 1000000,                                          \
               "tangent changes of a spring in one restoration after which it only stiffens"),  \
    SOLVER_OPT(p, relax_steps, OPT_LONG, "relax-steps", 1, 2000000000,                          \
               "dynamic relaxation: steps at most"),                                            \
    SOLVER_OPT(p, relax_damping, OPT_DOUBLE, "relax-damping", 0, 0.999999,                      \
               "dynamic relaxation: Cundall's local damping"),                                  \
    SOLVER_OPT(p, relax_rounds, OPT_INT, "relax-rounds", 1, 1000000,                            \
               "relaxations of one restoration at most (Newton again after each)"),             \
    SOLVER_OPT(p, stall, OPT_INT, "stall", 1, 100000000,                                        \
               "iterations without a new best residual that make a stall"),                     \
    SOLVER_OPT(p, accept, OPT_DOUBLE, "accept", 0, 1,                                           \
               "a stalled restoration ends at its best state if |R| / |F| <= this (stat "       \
               "restore_accepted)"),                                                            \
    SOLVER_OPT(p, slow, OPT_DOUBLE, "slow", 0, 1,                                               \
               "a step that leaves more than this of the residual asks for a fresh tangent"),   \
    SOLVER_OPT(p, refresh_iter, OPT_INT, "refresh-iter", 1, 100000000,                          \
               "a fresh tangent after this many iterations of one restoration"),                \
    SOLVER_OPT(p, lu_halvings, OPT_INT, "lu-halvings", 0, 60,                                   \
               "halvings of a step on the consistent (LU) tangent"),                            \
    SOLVER_OPT(p, lu_stall, OPT_INT, "lu-stall", 1, 100000000,                                  \
               "iterations without halving the residual after which the LU tangent gives way"), \
    SOLVER_OPT(p, lu_retry, OPT_INT, "lu-retry", 1, 100000000,                                  \
               "symmetric iterations before the LU tangent is tried again"),                    \
    SOLVER_OPT(p, lu_tries, OPT_INT, "lu-tries", 0, 100000000,                                  \
               "tries of the LU tangent in one restoration"),                                   \
    SOLVER_OPT(p, contact_margin, OPT_DOUBLE, "contact-margin", 0, 10,                          \
               "pairs within this gap (times the smaller radius) are candidate contacts"),      \
    SOLVER_OPT(p, moved, OPT_DOUBLE, "moved", 0, 1e6,                                           \
               "a grain that moves more than this (times its radius) in an instability moved"), \
    SOLVER_OPT(p, beyond, OPT_DOUBLE, "beyond", 0, 0.5,                                         \
               "an element below 1 - this of its envelope fails in the cascade")

#endif
