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
 * preconditioned by the last factor.  Also here: the `flow` tool's
 * stream driver (frames, displacements, grain-fracture events).  See
 * docs/MODEL-flow.md. */
#ifndef DEM_FLOW_H
#define DEM_FLOW_H

#include <stddef.h>
#include <stdint.h>

#include "stream.h"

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
    int64_t *b; /* other node, or a wall code (-1 bottom, -2 top, -3 left, -4 right) */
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
/* Fill-reducing ordering of the factor: AUTO is AMD below
 * FLOW_AUTO_METIS_ROWS unknowns and METIS from there (fewer nonzeros in L,
 * so cheaper PCG iterations and factorizations on large networks; see
 * docs/MODEL-flow.md, Performance).  Set before the first solve. */
enum { FLOW_ORDERING_AMD = 0, FLOW_ORDERING_METIS = 1, FLOW_ORDERING_DEFAULT = 2,
       FLOW_ORDERING_AUTO = 3 };
#define FLOW_ORDERING_CHOICES "amd|metis|default|auto"
#define FLOW_AUTO_METIS_ROWS 200000
void flow_solver_set_ordering(flow_solver *s, int ordering);
void flow_solver_free(flow_solver *s);
/* Counters since creation. */
long flow_solver_analyses(const flow_solver *s);
long flow_solver_factorizations(const flow_solver *s);
long flow_solver_iterations(const flow_solver *s);

/* Solve for the given direction with inlet pressure 1 and outlet 0.
 * Nodes not connected (through conduits with g > 0) to both the inlet and
 * the outlet are left out.  Returns 0; -1 with a message for a malformed
 * network (bad node index, negative or non-finite conductance); -2 when
 * the system is numerically singular or the flow balance exceeds
 * balance_tol. */
int flow_solve(flow_solver *s, const flow_network *net, int direction, flow_result *res,
               char *err, size_t errlen);

/* Pressures of the last solve, per network node (NAN-free: nodes left out
 * get -1).  p must hold net->nnode values. */
void flow_solver_pressures(const flow_solver *s, size_t nnode, double *p);

/* Write the reduced system of the last solve as Matrix Market: the
 * symmetric matrix A to path and, to path.rhs, an n x 2 array: b_in (the
 * inlet conductances of each node, times the inlet pressure 1) and b_out
 * (the outlet conductances).  With A p = b_in the flow rate is
 * q = b_out' p and k = q * k_factor (written as a comment).
 * Returns 0 or -1 with a message. */
int flow_write_matrix_market(const flow_solver *s, const char *path, double k_factor,
                             char *err, size_t errlen);

/* Darcy permeability (mm^2) of a 2-D layer: q is the flow rate per unit
 * pressure drop with viscosity 1, length the extent along the flow,
 * width the extent across it, thickness the layer thickness (mm):
 * k = q * length / (width * thickness). */
double flow_permeability(double q, double length, double width, double thickness);

/* ---- the `flow` tool ---- */

enum { FLOW_BOTH = 2 }; /* with FLOW_DIR_Y, FLOW_DIR_X as --direction values */

typedef struct {
    int direction;          /* FLOW_DIR_Y, FLOW_DIR_X or FLOW_BOTH */
    int method;             /* FLOW_DIRECT or FLOW_PCG */
    int ordering;           /* FLOW_ORDERING_* (--ordering) */
    double pcg_tol;
    double balance_tol;     /* fail above this (exit 4) */
    double balance_warn;    /* report solves above this */
    double radius_factor;   /* c_r in r_p = c_r (L + dn) */
    double length_factor;   /* c_l in l_p = c_l W */
    double layer_thickness; /* mm; <= 0: the mean grain diameter */
    const char *matrix_market; /* NULL or the path for the frame-0 y system */
} flow_options;

typedef struct {
    size_t pores, conduits, frames, islands;
    double kyy, kxx;             /* frame 0 */
    double kyy_final, kxx_final; /* last frame */
    double flow_balance;         /* worst over all solves */
    size_t balance_warnings;     /* solves above balance_warn */
    size_t worst_balance_frame;
    long analyses, factorizations, iterations;
    double seconds_network;      /* building the pore network */
    double seconds_solve;        /* all frames */
    double layer_thickness;
} flow_stats;

/* Compute the pore network and permeabilities of stream s (in place: adds
 * the pores, conduits and permeability sections and the flow_* header
 * keys, leaves everything else untouched).  Returns 0; -1 with a message
 * for bad input (exit 1); -2 for a numerical failure (exit 4). */
int flow_stream(dem_stream *s, const flow_options *o, flow_stats *st, char *err,
                size_t errlen);

/* The same; pressures != 0 adds the section pressures (frame:i pore:i
 * p_y:f p_x:f): for every frame and pore, the pore pressure of the y solve
 * (bottom 1, top 0) and of the x solve (left 1, right 0), -1 for a pore
 * left out of the solve (not connected to both reservoirs) or a direction
 * not computed.  Without it, a pressures section of the input (of an
 * earlier run) is removed. */
int flow_stream_pressures(dem_stream *s, const flow_options *o, int pressures, flow_stats *st,
                          char *err, size_t errlen);

#endif
