/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Steady single-phase flow through a network of conduits and the
 * permeability that follows from it (paper Eq. 6, {Q} = [A][KP][A]^T{P}).
 * The network is generic: nodes, conduits with a conductance, and
 * boundary conduits that end at a wall (bottom, top, left, right).  For
 * the y direction the bottom is the inlet reservoir (pressure 1), the top
 * the outlet (pressure 0) and the sides are closed; for x, left to right.
 * The Laplacian with the reservoirs eliminated is SPD and is factored by
 * CHOLMOD: one symbolic analysis per sparsity pattern, one numeric
 * factorization per solve; or, in PCG mode, conjugate gradients
 * preconditioned by the last factor.  The `flow` tool's per-frame driver
 * is lib/permeability.h.  See docs/MODEL-flow.md. */
#ifndef DEM_FLOW_H
#define DEM_FLOW_H

#include <stddef.h>
#include <stdint.h>

#include "ordering.h"
#include "util.h" /* dem_status */

enum { FLOW_DIR_Y = 0, FLOW_DIR_X = 1 };
enum { FLOW_DIRECT = 0, FLOW_PCG = 1 };

/* Flow balance: a solve whose inflow and outflow differ by more than
 * FLOW_BALANCE_WARN (relative) is reported; more than FLOW_BALANCE_TOL stops
 * the tool (exit 4).  The refinement on the flux residual (flow.c) brings
 * networks whose conductances span eight or more decades (r^4 of bond
 * lengths from l_min up) to about 1e-15; the two levels remain for a network
 * the refinement cannot fix. */
#define FLOW_BALANCE_WARN 1e-10
#define FLOW_BALANCE_TOL 1e-6

typedef struct {
    size_t nnode;
    size_t ncond;
    int64_t *a; /* node of each conduit */
    int64_t *b; /* other node, or a wall code (WALL_BOTTOM, WALL_TOP, WALL_LEFT, WALL_RIGHT: bond.h) */
    double *g;  /* conductance >= 0 (0: closed) */
} flow_network;

void flow_network_alloc(flow_network *net, size_t nnode, size_t ncond);
void flow_network_free(flow_network *net);

typedef struct {
    int connected;          /* 0: no inlet-outlet path (q = 0) */
    double q;               /* network conductance: flow rate per unit pressure drop */
    double q_in, q_out;     /* inflow from the inlet, outflow into the outlet (see flow.c) */
    double balance;         /* |q_in - q_out| / max(|q_in|, |q_out|) */
    size_t nodes;           /* nodes in the solved (reduced) system */
    size_t conduits;        /* conduits with both ends (or the node end) solved */
    int analyzed;           /* this solve did a new symbolic analysis */
    int factorized;         /* this solve did a numeric factorization */
    int iterations;         /* PCG iterations (0 for a direct solve) */
    int refinements;        /* iterative-refinement steps of a direct solve */
} flow_result;

typedef struct flow_solver flow_solver;

/* method FLOW_DIRECT or FLOW_PCG; pcg_tol: relative residual of PCG;
 * balance_tol: the largest accepted flow balance. */
flow_solver *flow_solver_new(int method, double pcg_tol, double balance_tol);
/* Fill-reducing ordering of the factor (ORDERING_*, ordering.h); set
 * before the first solve. */
void flow_solver_set_ordering(flow_solver *s, int ordering);
void flow_solver_free(flow_solver *s);
/* Counters since creation. */
long flow_solver_analyses(const flow_solver *s);
long flow_solver_factorizations(const flow_solver *s);
long flow_solver_iterations(const flow_solver *s);

/* Solve for the given direction with inlet pressure 1 and outlet 0.
 * Nodes not connected (through conduits with g > 0) to both the inlet and
 * the outlet are left out.  Returns DEM_OK; DEM_EDATA with a message for a
 * malformed network (bad node index, negative or non-finite conductance)
 * or no memory; DEM_ESINGULAR when the system is numerically singular or
 * the flow balance exceeds balance_tol. */
dem_status flow_solve(flow_solver *s, const flow_network *net, int direction, flow_result *res,
                      char *err, size_t errlen);

/* Pressures of the last solve, per network node (NAN-free: nodes left out
 * get -1).  p must hold net->nnode values. */
void flow_solver_pressures(const flow_solver *s, size_t nnode, double *p);

/* Write the reduced system of the last solve as Matrix Market: the
 * symmetric matrix A to path and, to path.rhs, an n x 2 array: b_in (the
 * inlet conductances of each node, times the inlet pressure 1) and b_out
 * (the outlet conductances).  With A p = b_in the flow rate is
 * q = b_out' p and k = q * k_factor (written as a comment).
 * Returns DEM_OK or DEM_EDATA with a message. */
dem_status flow_write_matrix_market(const flow_solver *s, const char *path, double k_factor,
                                    char *err, size_t errlen);

/* Darcy permeability (mm^2) of a 2-D layer: q is the flow rate per unit
 * pressure drop with viscosity 1, length the extent along the flow,
 * width the extent across it, thickness the layer thickness (mm):
 * k = q * length / (width * thickness). */
double flow_permeability(double q, double length, double width, double thickness);

#endif
