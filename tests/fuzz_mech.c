/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Fuzz harness for the input path of assemble and load-step as library
 * calls: grains, bonds, the material and loading keys, the mechanical
 * system and the check of an assembled stream against it.  Any stream is
 * rejected with a message (naming the input, for the readers), or
 * builds. */
#include "fuzz.h"
#include "mech.h"
#include "model.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    dem_stream s;
    char err[1024] = "";
    if (fuzz_read(data, size, &s) != 0)
        return 0;
    grain_set g;
    bond_set b;
    if (grains_from_stream(&s, &g, 1, err, sizeof err) != 0) {
        fuzz_names_input(err);
        dem_stream_free(&s);
        return 0;
    }
    if (bonds_from_stream(&s, &g, &b, err, sizeof err) != 0) {
        fuzz_names_input(err);
        grain_set_free(&g);
        dem_stream_free(&s);
        return 0;
    }
    bond_material mat;
    bond_material_defaults(&mat);
    mech_options mo = {0};
    int have_params = dem_get(&s, "material_E") != NULL;
    if (have_params && mech_params_from_stream(&s, &mat, &mo, err, sizeof err) != 0) {
        fuzz_names_input(err);
    } else if (g.n <= 200 && b.n <= 600) {
        mech_system m;
        int st = mech_build(&m, &g, &b, &mat, &mo, err, sizeof err);
        if (st == 0) {
            if (have_params && mech_check_stream(&s, &m, err, sizeof err) != 0)
                fuzz_names_input(err);
            mech_free(&m);
        } else {
            FUZZ_ASSERT(err[0] != '\0', "mech_build failed (%d) without a message", st);
        }
    }
    bond_set_free(&b);
    grain_set_free(&g);
    dem_stream_free(&s);
    return 0;
}
