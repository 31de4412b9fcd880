/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The pieces of the contact laws that more than one spring kind uses
 * (lib/laws/laws.c): the Coulomb return of a trial shear force and the lever
 * arm of a grain-grain spring's contact point.  A spring kind's law (the
 * cement bond of lib/laws/bond.c, the grain and platen contacts of the updated
 * geometry, lib/engine/updated_springs.c and lib/boundary.c) calls these, so each
 * is written once. */
#ifndef DEM_LAWS_H
#define DEM_LAWS_H

/* The Coulomb return: the trial shear force ft back to |fs| <= lim
 * (lim = mu max(0, -fn) >= 0).  Returns 1 when ft was beyond the limit
 * (sliding, or open at lim 0): fs = lim with the sign of ft. */
int law_coulomb_return(double ft, double lim, double *fs);

/* The lever arm of grain a (radius ra) to the contact point of a spring
 * of centre distance c between grains of radii ra and rb: the middle of
 * the gap (or of the overlap) between the two surfaces; grain b's is
 * c minus it. */
double law_lever_arm(double ra, double rb, double c);

#endif
