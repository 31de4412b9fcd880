/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Private to the packing module (pack.c, pack_place.c, pack_import.c;
 * public interface pack.h): the two placement methods pack_generate
 * chooses between, and the contact inflation they share.  Nothing outside
 * lib/pack*.c includes this. */
#ifndef DEM_PACK_INTERNAL_H
#define DEM_PACK_INTERNAL_H

#include <gsl/gsl_rng.h>

#include "pack.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* The soft contact distance is inflated by this relative amount while the
 * relaxation stops as soon as the true contact distance is free: the last
 * overlaps then vanish in finitely many steps instead of decaying forever.
 * Contacts end up with gaps between 0 and about 1e-5 (r_a + r_b). */
#define RELAX_INFLATE 1e-5

/* PACK_RELAX: FIRE minimisation of the soft overlap energy from the
 * grains' current positions until no pair is closer than r_i + r_j +
 * min_gap and every grain is inside the box; *iters the steps taken.
 * DEM_EDATA with the message when max_iter steps do not suffice. */
dem_status pack_relax(const pack_params *p, grain_set *g, long long *iters, char *err,
                      size_t errlen);
/* PACK_RSA: random sequential addition of the drawn grains, positions
 * from rng; fills rep's drawn, placed, attempts and jammed.  A jammed
 * packing is DEM_EDATA unless p->accept_jamming (then g->n is the number
 * placed). */
dem_status pack_rsa_place(const pack_params *p, grain_set *g, gsl_rng *rng, pack_report *rep,
                          char *err, size_t errlen);

#endif
