/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Fuzz harness for flow's whole input path as a library call
 * (permeability_stream: typed readers, frames and displacements, the pore network,
 * the solves): any stream gives 0 with finite permeabilities, -1 with a
 * message naming the input, or -2 (numerical failure) with a message. */
#include <math.h>

#include "permeability.h"
#include "fuzz.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    dem_stream s;
    char err[1024] = "";
    if (fuzz_read(data, size, &s) != 0)
        return 0;
    permeability_options o = {.direction = FLOW_BOTH,
                      .method = (int)(size & 1) ? FLOW_PCG : FLOW_DIRECT,
                      .ordering = ORDERING_AUTO,
                      .pcg_tol = 1e-10,
                      .balance_tol = FLOW_BALANCE_TOL,
                      .balance_warn = FLOW_BALANCE_WARN,
                      .radius_factor = 1,
                      .length_factor = 1};
    permeability_stats st;
    int rc = permeability_stream(&s, &o, &st, err, sizeof err);
    FUZZ_ASSERT(rc == DEM_OK || rc == DEM_EDATA || rc == DEM_ESINGULAR,
                "permeability_stream returned %d", (int)rc);
    if (rc == -1)
        fuzz_names_input(err);
    else if (rc == -2)
        FUZZ_ASSERT(err[0] != '\0', "numerical failure without a message");
    else
        FUZZ_ASSERT(isfinite(st.kyy) && isfinite(st.kxx) && st.kyy >= 0 && st.kxx >= 0,
                    "k_yy %g k_xx %g", st.kyy, st.kxx);
    dem_stream_free(&s);
    return 0;
}
