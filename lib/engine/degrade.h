/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Step 5 of section 4.3.3: degrade the failed element (lib/engine/degrade.c). */
#ifndef DEM_DEGRADE_H
#define DEM_DEGRADE_H

#include "run.h"

/* Reduce the failed element of r (the paper's rules or the frictional
 * model); the side of a side-dependent bond from x->u.  0 or a status. */
int loop_degrade(loop_ctx *x, const event_rec *r);
/* The flat-joint model: the failure of element r->element (recorded, not
 * yet degraded) counted as a partial failure while another element of its
 * joint is still bonded, else as its joint's failure (stats
 * partial_failures, joint_failures; crack-stats' partial and joint
 * cracks).  No-op for the other models and for grain events. */
void degrade_count_joint(loop_ctx *x, const event_rec *r);
/* Fractures of the grains of bond k (their contacts' stiffness factor). */
int degrade_contact_crushes(const mech_system *m, size_t k);

#endif
