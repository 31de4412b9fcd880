/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The spring laws (lib/laws/springs.c), one entry per kind, by hand:
 * - the cement bond: fn = kn dn, fs = ks ds in the stiffness of its state;
 *   a shear-failed bond has Kn in compression only (the paper's rule,
 *   section 4.3.3), its side taken from dn;
 * - the grain contact: no tension, Coulomb friction |fs| <= mu |fn| with
 *   the sign of the trial force, fs = 0 open; a contact that formed in the
 *   run has the contact stiffness it is given;
 * - the platen contact: intact, Kn0 both ways and the shear spring Ks0
 *   returned to mu |fn|; failed, it lifts off (residual) and closes at the
 *   contact stiffness;
 * - each law's stiffness on a side (the frozen geometry's) is its force's
 *   tangent at a deformation on that side (the updated geometry's): both
 *   geometries run the same law;
 * - law_of_state: a broken bond of the frictional model is a grain
 *   contact, of the paper's rules a cement bond with its residual springs. */
#include <math.h>

#include "springs.h"
#include "unit.h"

int main(void)
{
    bond_material mat;
    bond_material_defaults(&mat);
    law_params p = {.mat = &mat, .platen_friction = 0.5, .kn_contact = 7, .ks_contact = 3};
    law_output o;
    double kn, ks;

    /* the cement bond */
    law_input b = {.dn = -0.01, .ds = 0.02, .kn = 100, .ks = 40, .kn0 = 100, .ks0 = 40,
                   .state = BOND_INTACT};
    law_cement_bond.force(&p, &b, &o);
    CHECK(o.fn == 100 * -0.01 && o.fs == 40 * 0.02 && o.kn == 100 && o.ks == 40 && !o.coulomb &&
              o.slide == 0 && o.ks_e == 0,
          "intact bond: fn = kn dn, fs = ks ds, its own tangent, not a Coulomb contact");
    b.state = BOND_SHEAR, b.shear_failures = 1;
    law_cement_bond.stiffness(&p, &b, 0, &kn, &ks);
    law_cement_bond.force(&p, &b, &o);
    CHECK(o.kn == kn && o.ks == ks && kn == 100, "shear-failed, compressed: Kn (%g), the tangent "
          "its stiffness on the compression side gives", kn);
    b.dn = 0.01;
    law_cement_bond.stiffness(&p, &b, 1, &kn, &ks);
    law_cement_bond.force(&p, &b, &o);
    CHECK(o.kn == kn && kn < 100 && o.fn == kn * 0.01,
          "shear-failed, opened: the residual normal stiffness (%g), as its tension side", kn);

    /* the grain contact (frictional model) */
    mat.model = BOND_MODEL_FRICTIONAL;
    law_input c = {.dn = -0.01, .ds = 0.001, .kn0 = 100, .ks0 = 40, .state = BOND_CONTACT};
    law_grain_contact.force(&p, &c, &o);
    double fn = o.fn;
    CHECK(o.coulomb && o.slide == 0 && fabs(o.fs) < mat.friction * -fn && fn < 0,
          "contact, small shear: sticks (|fs| %g < mu |fn| %g)", fabs(o.fs), mat.friction * -fn);
    law_grain_contact.stiffness(&p, &c, 0, &kn, &ks);
    CHECK(o.kn == kn && o.ks_e == ks, "... its tangent is its stiffness on the closed side");
    c.ds = 1;
    law_grain_contact.force(&p, &c, &o);
    CHECK(o.slide == 1 && o.fs == mat.friction * -o.fn, "contact, large shear: slides at mu |fn| "
          "(%g = %g)", o.fs, mat.friction * -o.fn);
    c.ds = -1;
    law_grain_contact.force(&p, &c, &o);
    CHECK(o.slide == -1 && o.fs == -mat.friction * -o.fn, "... with the sign of the trial force");
    c.dn = 0.01;
    law_grain_contact.force(&p, &c, &o);
    CHECK(o.slide == 2 && o.fs == 0, "contact, open: no shear force (slide 2)");
    law_input f = {.dn = -0.02, .ds = 0, .formed = 1};
    law_grain_contact.force(&p, &f, &o);
    CHECK(o.fn == 7 * -0.02 && o.kn == 7 && o.ks_e == 3,
          "a contact that formed in the run: the contact stiffness given (kn 7, ks 3)");
    f.dn = 0.02;
    law_grain_contact.force(&p, &f, &o);
    CHECK(o.fn == 0 && o.kn == 0, "... and no tension");

    /* the platen contact */
    law_input q = {.dn = 0.01, .ds = 0.1, .kn0 = 50, .ks0 = 20, .state = BOND_INTACT};
    law_platen_contact.force(&p, &q, &o);
    CHECK(o.fn == 50 * 0.01 && !o.coulomb && o.slide == 0 && o.ks_e == 20,
          "intact platen bond: Kn0 in tension too, not yet a Coulomb contact");
    q.dn = -0.01;
    law_platen_contact.force(&p, &q, &o);
    CHECK(o.fs == 0.5 * -o.fn && o.ks == 20, "intact, sheared past mu |fn|: returned to it, the "
          "elastic Ks0 as its tangent (the initial-stiffness method)");
    q.state = BOND_TENSILE, q.dn = 0.01, q.ds = 0;
    law_platen_contact.force(&p, &q, &o);
    CHECK(o.coulomb && o.kn == 50 * mat.residual, "failed, open: lifted off (residual x Kn0)");
    q.dn = -0.01;
    law_platen_contact.force(&p, &q, &o);
    law_platen_contact.stiffness(&p, &q, 0, &kn, &ks);
    CHECK(o.kn == 50 * mat.contact_stiffness && kn == o.kn,
          "failed, closed: contact stiffness x Kn0, as its closed side's stiffness");

    /* the membrane: a pressure on the tributary length, inward, no stiffness */
    double fx, kxx;
    law_membrane.force(2.5, 0.4, 0, &fx, &kxx);
    CHECK(fx == 2.5 * 0.4 && kxx == 0, "membrane, left side: fx = p t = %g inward (+x), tangent 0",
          fx);
    law_membrane.force(2.5, 0.4, 1, &fx, &kxx);
    CHECK(fx == -2.5 * 0.4 && kxx == 0, "membrane, right side: fx = -p t = %g (inward is -x)", fx);

    /* the law of a state */
    CHECK(law_of_state(&mat, BOND_CONTACT) == &law_grain_contact &&
              law_of_state(&mat, BOND_SHEAR) == &law_cement_bond,
          "frictional model: a broken bond is a grain contact, a shear tooth a cement bond");
    mat.model = BOND_MODEL_PAPER;
    CHECK(law_of_state(&mat, BOND_CONTACT) == &law_cement_bond,
          "the paper's rules (--contact): a broken bond keeps the cement bond's springs");
    UNIT_DONE();
}
