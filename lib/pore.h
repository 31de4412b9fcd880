/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The pore network of a cemented specimen (paper section 4.3.2, Fig. 8):
 * pores are the bounded faces of the planar graph whose vertices are the
 * grain centres and whose edges are the grain-grain bonds; one conduit
 * crosses each bond and joins the pores on either side of it.  A bond on
 * the outer boundary carries a conduit from its pore to the nearest wall.
 * Also here: the deformed conduit geometry of a frame (radius from the
 * bond's deformed length, path length from its width), coalescence of the
 * pores around fractured grains, and the conversion to the generic
 * network that lib/flow.h solves.  See docs/MODEL-flow.md. */
#ifndef DEM_PORE_H
#define DEM_PORE_H

#include <stddef.h>
#include <stdint.h>

#include "flow.h"
#include "model.h"

/* Face code of the region outside the bond graph (the unbounded face). */
#define PORE_OUTSIDE (-1)
/* Face code of a bond that is not a grain-grain bond (a platen bond). */
#define PORE_NOT_A_FACE (-2)

typedef struct {
    /* Pores: bounded faces, numbered 0..npore-1 in order of discovery. */
    size_t npore;
    double *x, *y;  /* polygon centroid of the face (grain centres), mm */
    double *area;   /* face area (grain centres; minus nested islands), mm^2 */
    /* Conduits: one per grain-grain bond whose two sides are different
     * faces.  pore_b < 0 is the wall code (WALL_BOTTOM.. WALL_RIGHT) of a
     * boundary conduit from pore_a to the outside. */
    size_t nconduit;
    int64_t *bond, *pore_a, *pore_b;
    /* Per bond (nbond = bonds in the specimen): the face on the left of
     * a->b and on its right (pore id, PORE_OUTSIDE, or PORE_NOT_A_FACE for
     * platen bonds), and its conduit (-1: none). */
    size_t nbond;
    int64_t *face_left, *face_right, *bond_conduit;
    /* Graph statistics */
    size_t nvertex;    /* grains with at least one grain-grain bond */
    size_t nedge;      /* grain-grain bonds */
    size_t ncomponent; /* connected components of the bond graph (with edges) */
    size_t nisland;    /* components lying inside a pore of another one */
} pore_network;

/* The bounding box {x0, x1, y0, y1} of the centres of the grains with a
 * grain-grain bond (the pore network's grains), at the displacements ux,
 * uy (NULL: undeformed); +-INFINITY when there is none. */
void pore_network_span(const grain_set *g, const bond_set *b, const double *ux, const double *uy,
                       double box[4]);
/* Reassign every boundary conduit (pore_b < 0) to the side nearest to its
 * bond's midpoint of the network's span (the bounding box of the centres of
 * the grains with a grain-grain bond) instead of the box's (ties in the
 * same order).  Where the last row of grains stands back from a wall, the
 * box's nearest wall of a corner bond can be the side one: on a lattice in
 * a 20 x 40 mm box the top row's first bond, 0.55 mm from the left wall and
 * 0.68 mm below the top, was a left conduit (docs/MODEL-flow.md). */
void pore_walls_by_span(pore_network *pn, const grain_set *g, const bond_set *b);
/* Build the pore network of grains g and bonds b.  Fails (returns
 * DEM_EDATA with a message in err) on inconsistent geometry: a bond joining
 * coincident centres, two bonds joining the same grains, crossing bonds. */
dem_status pore_network_build(pore_network *pn, const grain_set *g, const bond_set *b,
                              char *err, size_t errlen);
void pore_network_free(pore_network *pn);

/* Deformed geometry of every conduit: ux, uy are grain displacements (NULL
 * for the undeformed state).  For conduit c across bond (a,b):
 * dn = (u_b - u_a).n with n the unit vector from a to b (opening positive,
 * as in the mechanics), radius = c_r * (L + dn), or 0 when L + dn <= 0
 * (closed), length = c_l * W.  radius[] and length[] have nconduit
 * entries. */
void pore_conduit_geometry(const pore_network *pn, const grain_set *g, const bond_set *b,
                           const double *ux, const double *uy, double radius_factor,
                           double length_factor, double *radius, double *length);

/* The same on the deformed geometry (frames of load-step --geometry
 * updated, whose displacements are total ones from the packed positions
 * and large): dn = |d0 + u_b - u_a| - |d0|, the change of the centre
 * distance measured along the deformed line of centres (d0 = x_b - x_a),
 * instead of its projection on the packed direction n.  The two agree to
 * first order in the displacements (pore_conduit_geometry is that first
 * order, the frozen loop's small-displacement kinematics); a rigid
 * rotation of a pair leaves this dn at 0 (docs/MODEL-flow.md). */
void pore_conduit_geometry_updated(const pore_network *pn, const grain_set *g, const bond_set *b,
                                   const double *ux, const double *uy, double radius_factor,
                                   double length_factor, double *radius, double *length);

/* Hagen-Poiseuille conductance of a circular conduit, pi r^4 / (8 l)
 * (Eq. 4; viscosity 1, it cancels in the permeability).  0 for r <= 0. */
double pore_conductance(double radius, double length);

/* Coalesce the pores around fractured grains (broken[grain] != 0): the
 * pores on both sides of every grain-grain bond of a broken grain become
 * one.  The outside does not coalesce with pores.  map[p] receives the
 * coalesced pore of pore p, numbered 0..result-1 in order of the smallest
 * original pore; returns the number of coalesced pores.  broken NULL: the
 * identity map. */
size_t pore_coalesce(const pore_network *pn, const bond_set *b, const unsigned char *broken,
                     int64_t *map);

/* The generic flow network of the coalesced pores: node = coalesced pore,
 * one conduit per pore-network conduit whose ends are different
 * coalesced pores, conductance from radius/length.  net is allocated
 * here (flow_network_free). */
void pore_flow_network(const pore_network *pn, const int64_t *map, size_t nmerged,
                       const double *radius, const double *length, flow_network *net);

#endif
