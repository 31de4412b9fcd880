/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The shared pieces of the contact laws (laws.h). */
#include "laws.h"

#include <math.h>

int law_coulomb_return(double ft, double lim, double *fs)
{
    if (fabs(ft) <= lim) {
        *fs = ft;
        return 0;
    }
    *fs = copysign(lim, ft); /* on the cone: exactly mu |fn| */
    return 1;
}

double law_lever_arm(double ra, double rb, double c)
{
    return ra + 0.5 * (c - ra - rb);
}
