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

/* The knobs, each once: X(a, type, field, option kind, option name,
 * default, min, max, what it sets) (a: the caller's argument).  The
 * struct, the defaults, the header keys (solver_FIELD) and load-step's
 * options (--solver-NAME) are all made from this list. */
#define SOLVER_KNOBS(X, a)                                                                     \
    X(a, double, step_fraction, OPT_DOUBLE, "step-fraction", 0.05, 1e-6, 1,                    \
      "the largest grain translation of a step, times the smallest radius")                   \
    X(a, int, plain_iter, OPT_INT, "plain-iter", 30, 1, 1000000,                               \
      "iterations of a plain restoration; more (or a limited step) is an instability")        \
    X(a, int, max_iter, OPT_INT, "max-iter", 200, 1, 100000000,                                \
      "iterations of one restoration before dynamic relaxation")                              \
    X(a, int, halvings, OPT_INT, "halvings", 3, 0, 60, "halvings of a step whose residual grew") \
    X(a, int, flips, OPT_INT, "flips", 2, 0, 1000000,                                          \
      "tangent changes of a spring in one restoration after which it only stiffens")          \
    X(a, double, unbalanced, OPT_DOUBLE, "unbalanced", 1e-5, 1e-15, 1,                         \
      "the dynamics across an instability ends when the mean unbalanced-force ratio (PFC's) " \
      "is below this and its kinetic energy is spent")                                        \
    X(a, int, dynamics, OPT_INT, "dynamics", 0, 0, 1,                                          \
      "the dynamics across an instability: 0 FIRE 2.0, 1 Cundall's local damping")            \
    X(a, long, relax_stall, OPT_LONG, "relax-stall", 20000, 1, 2000000000,                    \
      "the dynamics provably does not converge: its best ratio did not fall by 1 % in this "  \
      "many steps")                                                                           \
    X(a, int, compare, OPT_INT, "compare", 0, 0, 1,                                            \
      "1: each motion is also run by the other scheme from the same state, its steps and "    \
      "seconds in the stats (measurement)")                                                   \
    X(a, double, relax_damping, OPT_DOUBLE, "relax-damping", 0.7, 0, 0.999999,                 \
      "the dynamics: Cundall's local damping coefficient")                                    \
    X(a, int, relax_rounds, OPT_INT, "relax-rounds", 3, 1, 1000000,                            \
      "relaxations of one restoration at most (Newton again after each)")                     \
    X(a, int, stall, OPT_INT, "stall", 60, 1, 100000000,                                       \
      "iterations without a new best residual that make a stall")                             \
    X(a, double, accept, OPT_DOUBLE, "accept", 1e-5, 0, 1,                                     \
      "a stalled restoration ends at its best state if |R| / |F| <= this (stat "               \
      "restore_accepted)")                                                                    \
    X(a, double, slow, OPT_DOUBLE, "slow", 0.5, 0, 1,                                          \
      "a step that leaves more than this of the residual asks for a fresh tangent")           \
    X(a, int, refresh_iter, OPT_INT, "refresh-iter", 8, 1, 100000000,                          \
      "a fresh tangent after this many iterations of one restoration")                        \
    X(a, int, capped_refresh, OPT_INT, "capped-refresh", 1, 0, 1,                              \
      "1: a step capped by --solver-step-fraction that leaves more than --solver-slow of the " \
      "residual asks for a fresh tangent, and contacts are looked for at the refreshes; 0: "   \
      "it does not, and contacts are looked for once a grain moved half the margin (fewer "    \
      "factorizations, measured: docs/studies/2026-12-25-cost.md)")                           \
    X(a, int, lu_halvings, OPT_INT, "lu-halvings", 12, 0, 60,                                  \
      "halvings of a step on the consistent (LU) tangent")                                    \
    X(a, int, lu_stall, OPT_INT, "lu-stall", 10, 1, 100000000,                                 \
      "iterations without halving the residual after which the LU tangent gives way")         \
    X(a, int, lu_retry, OPT_INT, "lu-retry", 8, 1, 100000000,                                  \
      "symmetric iterations before the LU tangent is tried again")                            \
    X(a, int, lu_tries, OPT_INT, "lu-tries", 8, 0, 100000000,                                  \
      "tries of the LU tangent in one restoration")                                           \
    X(a, double, contact_margin, OPT_DOUBLE, "contact-margin", 0.3, 0, 10,                     \
      "pairs within this gap (times the smaller radius) are candidate contacts")              \
    X(a, double, moved, OPT_DOUBLE, "moved", 0.1, 0, 1e6,                                      \
      "a grain that moves more than this (times its radius) in an instability moved")         \
    X(a, double, beyond, OPT_DOUBLE, "beyond", 1e-9, 0, 0.5,                                   \
      "an element below 1 - this of its envelope fails in the cascade")                       \
    X(a, int, lu_reuse, OPT_INT, "lu-reuse", 1, 0, 1,                                          \
      "1: the LU factor of the consistent tangent is kept across iterations and events, the "  \
      "preconditioner of GMRES on the current tangent; 0: a fresh LU every iteration")        \
    X(a, int, tangent_reuse, OPT_INT, "tangent-reuse", 0, 0, 1,                                \
      "1: a fresh tangent K + K_sigma is solved by GMRES with the last Cholesky factor as "    \
      "preconditioner until a solve needs more than --solver-krylov-refactor iterations; 0: "  \
      "factored afresh every time")                                                            \
    X(a, double, krylov_tol, OPT_DOUBLE, "krylov-tol", 1e-12, 1e-15, 0.1,                      \
      "GMRES on the consistent tangent: the relative residual of a solve")                    \
    X(a, int, krylov_max, OPT_INT, "krylov-max", 30, 1, 1000,                                  \
      "GMRES iterations of one solve before a fresh LU factorization")                        \
    X(a, int, krylov_refactor, OPT_INT, "krylov-refactor", 8, 1, 1000,                         \
      "a solve that took more GMRES iterations than this asks for a fresh LU at the next one")

#define SOLVER_FIELD(a, type, field, ...) type field;
typedef struct {
    SOLVER_KNOBS(SOLVER_FIELD, 0)
} solver_params;

void solver_defaults(solver_params *p);

/* Why a restoration ended. */
enum {
    SOLVER_CONVERGED = 0, /* |R| / |F| at the tolerance (Newton) */
    SOLVER_RELAXED,       /* ... after dynamic relaxation */
    SOLVER_ACCEPTED,      /* stalled at a best state with |R| / |F| <= accept */
    SOLVER_FAILED,        /* not restored: the run stops short (exit 5) */
    SOLVER_NREASONS
};
const char *solver_reason_name(int reason);

/* The knobs, for options and header keys. */
typedef struct {
    const char *name;  /* header key solver_NAME (the field's name) */
    int kind;          /* 0 double, 1 int, 2 long */
    size_t offset;     /* in solver_params */
} solver_knob;
extern const solver_knob solver_knobs[];
extern const size_t solver_nknobs;

/* 1 when every knob has its default. */
int solver_is_default(const solver_params *p);
/* The header keys of the knobs that differ from their defaults. */
void solver_header(dem_stream *s, const solver_params *p);

/* The load-step options of the knobs (rows of an opt_spec table, opt.h;
 * each row ends with its comma). */
#define SOLVER_OPT(p, type, field, kind, name, def, lo, hi, help)                              \
    {"solver-" name, kind, &(p)->field, OPT_DEST, "--geometry updated, the restoration: " help,  \
     lo, hi, NULL},
#define SOLVER_OPTS(p) SOLVER_KNOBS(SOLVER_OPT, p)

#endif
