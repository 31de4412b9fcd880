/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Laboratory boundaries (assemble --sides, --platen-friction;
 * docs/MODEL-boundaries.md): the grains a flexible lateral membrane
 * touches and the length of membrane each one carries (the membrane's
 * state, its forces and its stats, on plain arrays: the mechanical system
 * keeps one boundary_membrane_state and passes its dof numbering in; the
 * platen contact's and the membrane's laws are lib/laws/springs.c's).
 * The membrane is a uniform pressure p on the boundary grains; grain i of a side takes
 * the horizontal force p t_i, its tributary length t_i the part of the
 * side's height [ylo, yhi] nearer to it than to the side's other grains
 * (in y), so the side's resultant is p (yhi - ylo) exactly: the pressure
 * times the deformed length of the side. */
#ifndef DEM_BOUNDARY_H
#define DEM_BOUNDARY_H

#include <stddef.h>
#include <stdint.h>

/* assemble --sides, in the header value order (loading_sides). */
enum { SIDES_PLATEN = 0, SIDES_MEMBRANE = 1 };
#define SIDES_CHOICES "platen|membrane"
const char *boundary_sides_name(int sides);
int boundary_sides_index(const char *name); /* -1 if unknown */

/* Rays per smallest radius of the membrane search (boundary_membrane). */
#define BOUNDARY_RAYS_PER_RADIUS 4

/* The grains of one side (right: +x, else -x) a membrane touches: the
 * grain that reaches farthest out along each horizontal ray, the rays
 * BOUNDARY_RAYS_PER_RADIUS per smallest radius apart over [ylo, yhi],
 * among the grains with use[i] nonzero (NULL: all).  Their indices go to
 * grain[] sorted by y (then index), their tributary lengths to trib[]
 * (both at least n long); returns how many.  0 when no grain is hit or
 * yhi <= ylo. */
size_t boundary_membrane(const double *x, const double *y, const double *r,
                         const unsigned char *use, size_t n, double ylo, double yhi, int right,
                         int64_t *grain, double *trib);

/* The membrane's state (assemble --sides membrane): the grains each side
 * touches, sorted by y, and their tributary lengths (mm); side 0 is the
 * left, 1 the right.  All zero: no membrane found yet. */
typedef struct {
    size_t n[2];       /* grains on each side */
    int64_t *grain[2]; /* their ids */
    double *trib[2];   /* their tributary lengths (mm) */
    size_t cap;        /* entries the arrays hold */
} boundary_membrane_state;

/* Both sides' grains and tributary lengths found again (boundary_membrane,
 * the side's height [0, yhi]) on the centres x, y with radii r, among the
 * n grains with use[i] nonzero (NULL: all).  Returns -1, or the first side
 * (0 left, 1 right) the membrane touches no grain of. */
int boundary_membrane_find(boundary_membrane_state *s, const double *x, const double *y,
                           const double *r, const unsigned char *use, size_t n, double yhi);
/* The membrane's pressure p into f: f[dof[i]] = p t_i inward (+x on the
 * left side, -x on the right) for each membrane grain i, dof[i] its ux
 * dof; f is left alone when p is 0 or f is NULL. */
void boundary_membrane_load(const boundary_membrane_state *s, const int64_t *dof, double p,
                            double *f);
/* f[dof[i]] = 0 at every membrane grain i (f NULL: nothing). */
void boundary_membrane_clear(const boundary_membrane_state *s, const int64_t *dof, double *f);
/* The membrane's grains, both sides. */
size_t boundary_membrane_grains(const boundary_membrane_state *s);
/* The right side's resultant in f over the pressure p, -sum f[dof[i]] / p
 * (the side's length when f holds that pressure); 0 for f NULL or p 0. */
double boundary_membrane_length(const boundary_membrane_state *s, const int64_t *dof,
                                const double *f, double p);
void boundary_membrane_free(boundary_membrane_state *s);

/* The platen friction mu of assemble --platen-friction: in [0, this]
 * (the one range check, for the option, the library and the stream). */
#define BOUNDARY_PLATEN_FRICTION_MAX 10.0
int boundary_platen_friction_ok(double mu);

/* The platen contacts' stats at a state (load-step --stats): the platen
 * springs of n in compression (fn < 0) into *contacts, those on their
 * Coulomb limit |fs| = mu |fn| into *sliding, the largest |fs| / (mu |fn|)
 * into *max_ratio (each added to, or raised from, what it holds). */
void boundary_platen_stats(double mu, size_t n, const int *active, const int *wall,
                           const double *fn, const double *fs, long *contacts, long *sliding,
                           double *max_ratio);

#endif
