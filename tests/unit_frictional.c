/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The frictional model (assemble --model frictional; lib/laws/bond.c, the slip
 * loop of lib/engine/events.c; docs/MODEL-frictional.md "The frictional model")
 * against hand cases:
 * - the law: contacts, shear teeth, crushed grains (values by hand);
 * - a grain B pressed down between two rigid blocks (2 x 2 grains with a
 *   diagonal, on the bottom platen, one against the left platen, one
 *   against the right one) through two frictional contacts with vertical
 *   tangents.  The right platen's force Q = lambda H / (ratio W) goes through
 *   both contacts as their normal force, the top platen's P = lambda is
 *   carried by their tangential forces alone (P / 2 each), so the column
 *   holds while ratio W / (2 H) <= mu and is a mechanism above: the
 *   analytic stress ratio 2 mu H / W;
 * - with a grain B0 under B (an intact bond, on the bottom platen) the
 *   contacts slide and carry exactly mu |fn|, the rest goes through B0;
 * - the same specimen under 7 x the unit load: every status the same, every
 *   displacement 7 x (homogeneity: statuses do not depend on the load);
 * - a closed contact that opens. */
#include <math.h>
#include <string.h>

#include "bond.h"
#include "events.h"
#include "mech.h"
#include "unit.h"

static void law(void)
{
    bond_material m;
    bond_material_defaults(&m);
    CHECK(m.model == BOND_MODEL_PAPER && m.friction == 0.5 && m.shear_teeth == 3,
          "defaults: the paper's model; friction 0.5 and 3 teeth for the frictional one");
    int n = 0;
    CHECK(bond_after_failure(&m, BOND_INTACT, MODE_TENSILE, &n) == BOND_TENSILE,
          "paper: tension failure -> tensile-failed");
    CHECK(bond_after_crush(&m, BOND_INTACT) == BOND_BROKEN, "paper: crush -> broken");
    CHECK(bond_cohesion_factor(&m, 2) == 1 && bond_crush_factor(&m, 2) == 1 &&
              grain_strength_factor(&m, 1) == 1 && !grain_checked(&m, 1) && grain_checked(&m, 0),
          "paper: no teeth, no reduced stiffness, a fractured grain is not checked again");
    m.model = BOND_MODEL_FRICTIONAL;
    CHECK(bond_material_check(&m) == NULL, "frictional is valid");
    n = 0;
    CHECK(bond_after_failure(&m, BOND_INTACT, MODE_TENSILE, &n) == BOND_CONTACT,
          "frictional: tension failure -> contact");
    int s = BOND_INTACT;
    n = 0;
    s = bond_after_failure(&m, s, MODE_SHEAR, &n);
    CHECK(s == BOND_SHEAR && n == 1, "tooth 1 -> shear-failed");
    CHECK_REL(bond_cohesion_factor(&m, 1), 2.0 / 3, 1e-15, "tooth 1: cohesion 2/3");
    s = bond_after_failure(&m, s, MODE_SHEAR, &n);
    CHECK(s == BOND_SHEAR && n == 2, "tooth 2 -> shear-failed");
    CHECK(bond_checked(&m, BOND_SHEAR) && !bond_checked(&m, BOND_CONTACT),
          "a tooth is checked again, a contact is not");
    s = bond_after_failure(&m, s, MODE_SHEAR, &n);
    CHECK(s == BOND_CONTACT && n == 3, "tooth 3 -> contact");
    CHECK(bond_cohesion_factor(&m, 3) == 0, "no cohesion after the last tooth");
    /* tooth n: the envelope of Fig. 6 with (Ct, Cs) x (N - n) / N, mu_b kept:
     * compression sigma1 = -1, tau1 = 2: lambda = c Cs / (tau1 + mu_b sigma1) */
    m.friction_slope = 0.5;
    CHECK_REL(bond_load_factor_n(&m, -1, 2, 0, 1), (2.0 / 3) * 20 / (2 - 0.5), 1e-14,
              "tooth 1 in compression: lambda = (2/3) 20 / (2 - 0.5)");
    CHECK_REL(bond_load_factor_n(&m, 1, 1, 0, 2), 1 / (1 / (10 / 3.0) + 1 / (20 / 3.0)), 1e-14,
              "tooth 2 in tension: lambda (a / (Ct/3) + b / (Cs/3)) = 1");
    CHECK(bond_load_factor_n(&m, -1, 2, 0, 0) == bond_load_factor(&m, -1, 2, 0),
          "no tooth: the intact envelope");
    double kn, ks, fl;
    bond_contact_stiffness(&m, 0, 0, 1000, 2000, &kn, &ks, &fl);
    CHECK(kn == 1000 && ks == 2000 && fl == 2, "closed contact: Kn0, stick Ks0, floor 1e-3 Ks0");
    bond_contact_stiffness(&m, 1, 0, 1000, 2000, &kn, &ks, &fl);
    CHECK(kn == 1 && ks == 2, "open contact: residual Kn0 and Ks0 (no normal force, no friction)");
    bond_contact_stiffness(&m, 0, 2, 1000, 2000, &kn, &ks, &fl);
    CHECK(kn == 250 && ks == 500, "contact of crushed grains (2 crushes): x 0.25");
    CHECK(bond_after_crush(&m, BOND_INTACT) == BOND_CONTACT &&
              bond_after_crush(&m, BOND_SHEAR) == BOND_CONTACT &&
              bond_after_crush(&m, BOND_CONTACT) == BOND_CONTACT,
          "frictional: a crush leaves contacts");
    CHECK(grain_strength_factor(&m, 2) == 0.5 && grain_checked(&m, 2) &&
              !grain_checked(&m, BOND_CRUSH_MAX),
          "a crushed grain crushes again at 0.5 Cg, up to %d times", BOND_CRUSH_MAX);
    m.shear_teeth = 0;
    CHECK(bond_material_check(&m) != NULL, "0 teeth rejected");
    m.shear_teeth = 3;
    m.friction = -0.1;
    CHECK(bond_material_check(&m) != NULL, "negative friction rejected");
    m.friction = 0.5;
    m.contact = 1;
    CHECK(bond_material_check(&m) != NULL, "--contact with the frictional model rejected");
}

/* ---- the blocks ---- */
#define R0 0.5
static const double cx[5] = {0.52, 1.54, 2.56, 3.58, 4.60}, cy[2] = {0.52, 1.54};
#define BOX_W 5.12
#define BOX_H 2.06
enum { NG_COLUMN = 9, NG_SLIDE = 10 };
/* grains: L block 0-3, B 4, R block 5-8, B0 9 */
static const int gcol[NG_SLIDE] = {0, 1, 0, 1, 2, 3, 4, 3, 4, 2};
static const int grow[NG_SLIDE] = {0, 0, 1, 1, 1, 0, 0, 1, 1, 0};
static const int64_t bonds_a[] = {0, 2, 0, 1, 0, 0, 1, 0, 2, 5, 7, 5, 6, 6, 5, 6, 6, 8, 4, 3, 4,
                                  9, 9};
static const int64_t bonds_b[] = {1, 3, 2, 3, 3, WALL_BOTTOM, WALL_BOTTOM, WALL_LEFT, WALL_LEFT,
                                  6, 8, 7, 8, 7, WALL_BOTTOM, WALL_BOTTOM, WALL_RIGHT, WALL_RIGHT,
                                  WALL_TOP, 4, 7, WALL_BOTTOM, 4};
enum { NB_COLUMN = 21, NB_SLIDE = 23, K_LB = 19, K_RB = 20 };

typedef struct {
    grain_set g;
    bond_set b;
    mech_system m;
    int built;
} blocks;

static int build(blocks *s, int slide, double ratio, double mu, int open_test)
{
    memset(s, 0, sizeof *s);
    size_t ng = slide ? NG_SLIDE : NG_COLUMN, nb = slide ? NB_SLIDE : NB_COLUMN;
    grain_set_alloc(&s->g, ng);
    s->g.box_width = BOX_W, s->g.box_height = BOX_H;
    for (size_t i = 0; i < ng; i++)
        s->g.x[i] = cx[gcol[i]], s->g.y[i] = cy[grow[i]], s->g.r[i] = R0;
    bond_set_alloc(&s->b, nb);
    for (size_t k = 0; k < nb; k++) {
        s->b.a[k] = bonds_a[k], s->b.b[k] = bonds_b[k];
        s->b.width[k] = 0.3, s->b.length[k] = 0.02, s->b.gap[k] = 0.02;
    }
    bond_material mat;
    bond_material_defaults(&mat);
    mat.model = BOND_MODEL_FRICTIONAL;
    mat.friction = mu;
    mat.friction_slope = 0.5;
    mech_options o = {.loading = LOADING_BIAXIAL, .ratio = ratio, .ordering = ORDERING_AMD};
    char err[512];
    if (mech_build(&s->m, &s->g, &s->b, &mat, &o, err, sizeof err) != 0) {
        printf("# mech_build: %s\n", err);
        return -1;
    }
    s->built = 1;
    int nk = open_test ? (int)nb : 2;
    for (int i = 0; i < nk; i++) {
        size_t k = open_test ? (size_t)i : (size_t)(i ? K_RB : K_LB);
        if (open_test && k != K_LB && k != K_RB && bonds_b[k] >= 0)
            continue; /* the open test: the platen bonds become contacts too */
        double kn, ks, fl;
        s->m.state[k] = BOND_CONTACT;
        s->m.tension_side[k] = 0;
        bond_contact_stiffness(&s->m.mat, 0, 0, s->m.kn0[k], s->m.ks0[k], &kn, &ks, &fl);
        if (mech_set_spring(&s->m, k, kn, ks, 0, err, sizeof err) != 0)
            printf("# mech_set_spring: %s\n", err);
    }
    return 0;
}

static void done(blocks *s)
{
    if (s->built)
        mech_free(&s->m);
    bond_set_free(&s->b);
    grain_set_free(&s->g);
}

/* One event; the settled unit solution in u (re-solved with the final
 * springs), the status in *rc, the stats in *st, lambda of event 1. */
static int run_slip_loop = EVENT_SLIP_LOOP_COMBINED; /* the loop run1 runs */

static double run1(blocks *s, double scale, double *u, event_stats *st, int *rc, char *msg,
                   size_t msglen)
{
    mech_system *m = &s->m;
    for (size_t j = 0; j < m->ndof; j++) /* (the full solve copies F for CHOLMOD) */
        m->F[j] *= scale;
    m->Fnorm *= scale;
    event_options eo;
    event_options_defaults(&eo);
    eo.max_events = 1;
    eo.check = 1;
    eo.slip_loop = run_slip_loop;
    dem_stream out;
    dem_stream_init(&out);
    msg[0] = 0;
    *rc = events_run(m, &eo, &out, st, msg, msglen);
    double lam = NAN;
    dem_section *ev = dem_find(&out, "events");
    if (ev && ev->nrow == 1)
        lam = DEM_F(ev, 0, 1);
    double resid;
    char err[256];
    if (mech_solve(m, u, &resid, err, sizeof err) != 0)
        printf("# mech_solve: %s\n", err);
    dem_stream_free(&out);
    return lam;
}

static void forces(const mech_system *m, const double *u, size_t k, double *fn, double *fs)
{
    double dn, ds;
    mech_spring_disp(m, k, u, &dn, &ds);
    *fn = m->kn[k] * dn, *fs = m->ks[k] * ds;
}

static void column(void)
{
    double mu = 0.5, rc_ratio = 2 * mu * BOX_H / BOX_W; /* 0.40234 */
    char msg[512];
    for (int side = 0; side < 2; side++) {
        double ratio = rc_ratio * (side ? 1.02 : 0.98);
        blocks s;
        if (build(&s, 0, ratio, mu, 0) != 0) {
            CHECK(0, "column: built");
            done(&s);
            continue;
        }
        double u[64];
        event_stats st;
        int rc;
        run1(&s, 1, u, &st, &rc, msg, sizeof msg);
        if (!side) {
            double fnl, fsl, fnr, fsr;
            forces(&s.m, u, K_LB, &fnl, &fsl);
            forces(&s.m, u, K_RB, &fnr, &fsr);
            CHECK(rc == 0 && st.events == 1, "column at 0.98 x the analytic ratio %.5f holds "
                  "(exit %d, %ld events: %s)", rc_ratio, rc, st.events, msg);
            CHECK_REL(fabs(fsl) + fabs(fsr), 1.0, 1e-9,
                      "column: the contacts' tangential forces carry P = 1");
            CHECK_REL(fabs(fnl), BOX_H / (ratio * BOX_W), 1e-9,
                      "column: the left contact's normal force is Q = H / (ratio W)");
            CHECK(fabs(fsl) <= mu * fabs(fnl) && s.m.ks[K_LB] == s.m.ks0[K_LB],
                  "column: below the ratio the contacts stick (|fs|/|fn| = %.4f)",
                  fabs(fsl / fnl));
        } else {
            CHECK(rc == EXIT_COLLAPSE && st.stop == EVENT_STOP_COLLAPSE && st.events == 0,
                  "column at 1.02 x the analytic ratio collapses at once (exit %d, %ld "
                  "events: %s)", rc, st.events, msg);
            CHECK(strstr(msg, "frictional mechanism") != NULL, "column: the message names it");
        }
        done(&s);
    }
}

static void slide(void)
{
    double mu = 0.05, ratio = 4;
    char msg[512];
    blocks s1, s7;
    if (build(&s1, 1, ratio, mu, 0) || build(&s7, 1, ratio, mu, 0)) {
        CHECK(0, "slide: built");
        done(&s1), done(&s7);
        return;
    }
    double u1[64], u7[64];
    event_stats st1, st7;
    int rc1, rc7;
    double l1 = run1(&s1, 1, u1, &st1, &rc1, msg, sizeof msg);
    CHECK(rc1 == 0 && st1.events == 1, "slide: one event (exit %d: %s)", rc1, msg);
    double l7 = run1(&s7, 7, u7, &st7, &rc7, msg, sizeof msg);
    CHECK(st1.slip_iterations > 0 && st1.slip_unsettled == 0,
          "slide: the contacts slid (%ld passes), settled", st1.slip_iterations);
    for (int i = 0; i < 2; i++) {
        size_t k = i ? K_RB : K_LB;
        double fn, fs;
        forces(&s1.m, u1, k, &fn, &fs);
        CHECK(fn < 0 && s1.m.ks[k] < s1.m.ks0[k], "slide: contact %zu closed and sliding", k);
        CHECK_REL(fabs(fs), mu * fabs(fn), 2 * EVENT_SLIP_TOL,
                  "slide: contact sliding at exactly mu |fn| (loop tolerance)");
        CHECK_REL(s7.m.ks[k], s1.m.ks[k], 1e-9, "homogeneity: the same secant under 7 x the load");
    }
    CHECK(rc7 == 0 && st7.slip_iterations == st1.slip_iterations,
          "homogeneity: the same passes (%ld, %ld)", st1.slip_iterations, st7.slip_iterations);
    CHECK_REL(7 * l7, l1, 1e-9, "homogeneity: lambda / 7 under 7 x the load");
    double worst = 0, umax = 0;
    for (size_t j = 0; j < s1.m.ndof; j++) {
        worst = fmax(worst, fabs(u7[j] - 7 * u1[j]));
        umax = fmax(umax, fabs(7 * u1[j]));
    }
    CHECK(worst <= 1e-9 * umax, "homogeneity: u = 7 x u1 (%.3g of %.3g)", worst, umax);
    for (size_t k = 0; k < s1.m.nbond; k++)
        if (s1.m.state[k] != s7.m.state[k] || s1.m.tension_side[k] != s7.m.tension_side[k])
            CHECK(0, "homogeneity: bond %zu has the same state and side", k);
    done(&s1), done(&s7);
}

/* The three slip loops (load-step --slip-loop) from the same state: the
 * combined and the secant loop settle the sliding contacts of the slide
 * case at the reference loop's secants (to the loop's tolerance), sides
 * and load factor; the secant loop in no more passes. */
static void loops(void)
{
    static const int which[3] = {EVENT_SLIP_LOOP_REFERENCE, EVENT_SLIP_LOOP_COMBINED,
                                 EVENT_SLIP_LOOP_SECANT};
    static const char *name[3] = {"reference", "combined", "secant"};
    blocks s[3];
    double u[3][64], lam[3];
    event_stats st[3];
    int rc[3];
    char msg[512];
    for (int i = 0; i < 3; i++) {
        if (build(&s[i], 1, 4, 0.05, 0) != 0) {
            CHECK(0, "loops: built");
            for (int j = 0; j <= i; j++)
                done(&s[j]);
            return;
        }
        run_slip_loop = which[i];
        lam[i] = run1(&s[i], 1, u[i], &st[i], &rc[i], msg, sizeof msg);
        CHECK(rc[i] == 0 && st[i].events == 1 && st[i].slip_unsettled == 0,
              "loops: %s: one event, settled (exit %d, %ld passes: %s)", name[i], rc[i],
              st[i].slip_iterations, msg);
    }
    run_slip_loop = EVENT_SLIP_LOOP_COMBINED;
    for (int i = 1; i < 3; i++) {
        char what[128];
        snprintf(what, sizeof what, "loops: %s: the reference's load factor", name[i]);
        CHECK_REL(lam[i], lam[0], 1e-8, what);
        for (int c = 0; c < 2; c++) {
            size_t k = c ? K_RB : K_LB;
            CHECK(s[0].m.ks[k] < s[0].m.ks0[k], "loops: contact %zu slides", k);
            snprintf(what, sizeof what, "loops: %s: contact %zu at the reference's secant",
                     name[i], k);
            CHECK_REL(s[i].m.ks[k], s[0].m.ks[k], 2 * EVENT_SLIP_TOL, what);
        }
        int same = 1;
        for (size_t k = 0; k < s[0].m.nbond; k++)
            same &= s[i].m.state[k] == s[0].m.state[k] &&
                    s[i].m.tension_side[k] == s[0].m.tension_side[k];
        CHECK(same, "loops: %s: every bond in the reference's state and side", name[i]);
    }
    CHECK(st[1].slip_iterations == st[0].slip_iterations && st[1].slip_extrapolations == 0,
          "loops: combined: the reference's passes (%ld, %ld), no extrapolation",
          st[1].slip_iterations, st[0].slip_iterations);
    CHECK(st[2].slip_iterations < st[0].slip_iterations && st[2].slip_extrapolations > 0,
          "loops: secant: fewer passes (%ld < %ld; %ld secant steps)", st[2].slip_iterations,
          st[0].slip_iterations, st[2].slip_extrapolations);
    for (int i = 0; i < 3; i++)
        done(&s[i]);
}

/* Every platen bond and the two contacts start as closed contacts; the
 * platen bonds of the rigid blocks that the load lifts open. */
static void opening(void)
{
    blocks s;
    char msg[512];
    if (build(&s, 1, 4, 0.05, 1) != 0) {
        CHECK(0, "open: built");
        done(&s);
        return;
    }
    double u[64];
    event_stats st;
    int rc;
    run1(&s, 1, u, &st, &rc, msg, sizeof msg);
    CHECK(rc == 0, "open: one event (exit %d: %s)", rc, msg);
    int opened = 0, bad = 0;
    for (size_t k = 0; k < s.m.nbond; k++) {
        if (s.m.state[k] != BOND_CONTACT)
            continue;
        double dn, ds;
        mech_spring_disp(&s.m, k, u, &dn, &ds);
        if (s.m.tension_side[k]) {
            opened++;
            bad += !(dn > 0) || s.m.kn[k] != s.m.mat.residual * s.m.kn0[k];
            printf("# open: contact %zu (grain %lld, wall %lld) opened, dn %.3g\n", k,
                   (long long)s.m.ba[k], (long long)s.m.bb[k], dn);
        } else {
            bad += dn > 0 || s.m.kn[k] != s.m.kn0[k];
        }
    }
    CHECK(opened > 0, "open: a closed contact opened (%d)", opened);
    CHECK(bad == 0, "open: every contact on the side of its dn, open ones at residual Kn");
    done(&s);
}

int main(void)
{
    law();
    column();
    slide();
    loops();
    opening();
    UNIT_DONE();
}
