/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The tools' modules on a stream in memory (lib/modules.h, issue 32 item
 * 5): pack | cement | assemble | load-step | flow run as calibrate runs
 * them; a copy of a stream is the stream; the assemble request's
 * platen_bond_scale (calibrate's glued end caps) widens exactly the platen
 * bonds, relative to the stream's header key (assembling again never
 * widens twice, 1 gives the cement's widths back), refuses a scale outside
 * [1, 1024], and load-step's reader accepts the glued widths only with the
 * key; load-step's reverse_load pulls instead of pushing (other events);
 * a rule of load-step refuses in memory as on the command line; flow runs
 * in memory. */
#include <math.h>
#include <string.h>

#include "modules.h"
#include "records.h"
#include "unit.h"

/* pack --grains 200 --seed 2 | cement, in memory. */
static void specimen(dem_stream *s)
{
    char err[1024];
    pack_request pr;
    pack_request_defaults(&pr);
    pr.p.grains = 200, pr.p.seed = 2;
    dem_stream_init(s);
    CHECK(pack_module_stream(&pr, s, NULL, err, sizeof err) == DEM_OK, "pack module: %s",
          "a packing in memory");
    cement_params cp;
    cement_params_defaults(&cp);
    CHECK(cement_module(&cp, NULL, s, err, sizeof err) == DEM_OK, "cement module: bonds");
}

/* The width column of the bonds section. */
static double width(const dem_stream *s, size_t k)
{
    const dem_section *b = dem_find(s, "bonds");
    return DEM_F(b, k, dem_col(b, "width"));
}

static int is_platen(const dem_stream *s, size_t k)
{
    const dem_section *b = dem_find(s, "bonds");
    return DEM_I(b, k, dem_col(b, "b")) < 0;
}

/* Loaded uniaxially (pushed or pulled), the events' load factors. */
static size_t load(dem_stream *s, int pull, double *lf, size_t max)
{
    char err[1024];
    load_step_request lr;
    load_step_request_defaults(&lr);
    lr.eo.frames_every = 0, lr.eo.max_events = 20, lr.reverse_load = pull;
    load_step_result res;
    dem_status st = load_step_module(&lr, NULL, s, &res, err, sizeof err);
    CHECK(st == DEM_OK || st == DEM_ECOLLAPSE, "load-step module %s: %s", pull ? "pulled" : "pushed",
          st == DEM_OK || st == DEM_ECOLLAPSE ? "ran" : err);
    const dem_section *ev = dem_find(s, "events");
    size_t n = 0;
    for (; ev && n < ev->nrow && n < max; n++)
        lf[n] = DEM_F(ev, n, dem_col(ev, "load_factor"));
    return n;
}

int main(void)
{
    char err[1024];
    dem_stream cem, s;
    specimen(&cem);
    /* a copy is the stream */
    module_stream_copy(&s, &cem);
    const dem_section *a = dem_find(&cem, "bonds"), *b = dem_find(&s, "bonds");
    CHECK(a && b && a->nrow == b->nrow && a->ncol == b->ncol &&
              memcmp(a->cell, b->cell, a->nrow * (size_t)a->ncol * sizeof *a->cell) == 0 &&
              s.nkv == cem.nkv,
          "module_stream_copy: the same header lines and bonds, bit for bit");

    /* glued end caps: the platen bonds 8 x wider, exactly, the others untouched */
    assemble_request ar;
    assemble_request_defaults(&ar);
    ar.mo.loading = LOADING_UNIAXIAL_AXIAL;
    ar.platen_bond_scale = 8;
    CHECK(assemble_module(&ar, NULL, &s, NULL, err, sizeof err) == DEM_OK, "assemble, glued: %s",
          "built");
    size_t nb = dem_find(&s, "bonds")->nrow, platen = 0, bad = 0;
    for (size_t k = 0; k < nb; k++) {
        platen += is_platen(&s, k);
        bad += width(&s, k) != width(&cem, k) * (is_platen(&s, k) ? 8 : 1);
    }
    CHECK(platen > 0 && bad == 0, "platen_bond_scale 8: the %zu platen bonds 8 x wider, the "
          "others as cemented (%zu wrong)", platen, bad);
    const char *key = dem_get(&s, MODEL_PLATEN_BOND_SCALE);
    CHECK(key && strcmp(key, "8") == 0, "header key platen_bond_scale 8 (%s)", key ? key : "none");
    /* assembling again at 8 does not widen twice; at 1 the cement's widths come back */
    CHECK(assemble_module(&ar, NULL, &s, NULL, err, sizeof err) == DEM_OK, "assemble again at 8");
    bad = 0;
    for (size_t k = 0; k < nb; k++)
        bad += width(&s, k) != width(&cem, k) * (is_platen(&s, k) ? 8 : 1);
    CHECK(bad == 0, "assembled twice at 8: still 8 x (%zu wrong)", bad);
    double pulled[20], pushed[20];
    size_t np = load(&s, 1, pulled, 20);
    dem_stream back;
    module_stream_copy(&back, &s);
    ar.platen_bond_scale = 1;
    CHECK(assemble_module(&ar, NULL, &back, NULL, err, sizeof err) == DEM_OK, "assemble at 1");
    bad = 0;
    for (size_t k = 0; k < nb; k++)
        bad += width(&back, k) != width(&cem, k);
    CHECK(bad == 0 && !dem_get(&back, MODEL_PLATEN_BOND_SCALE),
          "platen_bond_scale 1: the cement's widths back, no key (%zu wrong)", bad);
    dem_stream_free(&back);
    ar.platen_bond_scale = 2000;
    CHECK(assemble_module(&ar, NULL, &s, NULL, err, sizeof err) == DEM_EUSAGE &&
              strstr(err, "platen bond scale 2000 is not in [1, 1024]"),
          "platen_bond_scale 2000 refused: %s", err);

    /* the glued widths without the key: load-step's reader refuses them */
    dem_unset(&s, MODEL_PLATEN_BOND_SCALE);
    load_step_request lr;
    load_step_request_defaults(&lr);
    CHECK(load_step_module(&lr, NULL, &s, NULL, err, sizeof err) == DEM_EDATA &&
              strstr(err, "wider than the cement layers allow"),
          "glued widths without platen_bond_scale: refused (%s)", err);
    dem_stream_free(&s);

    /* pushed: other events than pulled (the load reversed is a different test) */
    module_stream_copy(&s, &cem);
    ar.platen_bond_scale = 8;
    CHECK(assemble_module(&ar, NULL, &s, NULL, err, sizeof err) == DEM_OK, "assemble, glued");
    size_t nq = load(&s, 0, pushed, 20);
    int same = np == nq;
    for (size_t k = 0; same && k < np; k++)
        same = pulled[k] == pushed[k];
    CHECK(np > 0 && nq > 0 && !same, "reverse_load: %zu pulled events, %zu pushed, not the same",
          np, nq);
    dem_stream_free(&s);

    /* a rule of load-step in memory: --confinement on a stream not assembled confined */
    module_stream_copy(&s, &cem);
    ar.platen_bond_scale = 1;
    CHECK(assemble_module(&ar, NULL, &s, NULL, err, sizeof err) == DEM_OK, "assemble");
    lr.confinement = "3";
    CHECK(load_step_module(&lr, NULL, &s, NULL, err, sizeof err) == DEM_EUSAGE &&
              strstr(err, "--confinement needs a stream assembled with --loading confined"),
          "load-step's rule in memory: %s", err);
    /* flow in memory: k of frame 0 of the undeformed specimen, positive */
    flow_request fr;
    flow_request_defaults(&fr);
    permeability_stats ps;
    CHECK(flow_module(&fr, NULL, &s, &ps, NULL, err, sizeof err) == DEM_OK && ps.kyy > 0 &&
              dem_find(&s, "permeability"),
          "flow module in memory: k_yy %g > 0", ps.kyy);
    dem_stream_free(&s);
    dem_stream_free(&cem);
    return unit_failures != 0;
}
