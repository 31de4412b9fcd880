/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The fill-reducing ordering choice of every CHOLMOD analysis (ordering.h). */
#include "ordering.h"

#include <cholmod.h>

void ordering_apply(cholmod_common *c, int ordering, size_t n)
{
    int ord = ordering;
    if (ord == ORDERING_AUTO)
        ord = n >= ORDERING_AUTO_METIS_ROWS ? ORDERING_METIS : ORDERING_AMD;
    if (ord != ORDERING_AMD && ord != ORDERING_METIS) {
        c->nmethods = 0;
        return;
    }
    c->nmethods = 1;
    c->method[0].ordering = ord == ORDERING_METIS ? CHOLMOD_METIS : CHOLMOD_AMD;
    c->postorder = 1;
}
