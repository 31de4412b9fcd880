/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The friction-angle machinery of calibrate (lib/calibrate_lab.c, issue 26
 * item 2): the Mohr-Coulomb fit recovers friction angles of 30 and 45 deg
 * and their cohesion from peaks on those envelopes, at the constant path's
 * confinements and at the proportional path's ratios (which reach 45 deg:
 * the smallest ratio, 6, is above q = 5.83), and within the scatter from an
 * ensemble of perturbed "seeds"; q < 1 gives a negative signed angle, q <= 0
 * none, and the counts of that one rule (cal_count_friction).  The model
 * itself produces neither angle (docs/MODEL-calibration.md,
 * "Measured"): this tests the fit, the recovery of a real calibration is in
 * t_calibrate. */
#include <math.h>

#include "calibrate.h"
#include "unit.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

static double q_of(double phi_deg)
{
    double s = sin(phi_deg * M_PI / 180);
    return (1 + s) / (1 - s);
}

int main(void)
{
    static const double fr[CAL_NCONF] = CAL_CONF_FRACTIONS, ra[CAL_NCONF] = CAL_CONF_RATIOS;
    const double angles[2] = {30, 45}, coh = 12.5; /* MPa */
    for (int a = 0; a < 2; a++) {
        double phi = angles[a] * M_PI / 180, q = q_of(angles[a]);
        double c0 = 2 * coh * cos(phi) / (1 - sin(phi)); /* the UCS of the envelope */
        double s3[CAL_NCONF], s1[CAL_NCONF], fq, fc0, fphi, fc;
        /* constant path: sigma3 = fraction x UCS */
        for (int k = 0; k < CAL_NCONF; k++)
            s3[k] = fr[k] * c0, s1[k] = c0 + q * s3[k];
        cal_mohr_coulomb(CAL_NCONF, s3, s1, &fq, &fc0, &fphi, &fc);
        CHECK_REL(fphi, angles[a], 1e-12, "constant path: friction angle recovered");
        CHECK_REL(fc, coh, 1e-12, "constant path: cohesion recovered");
        /* proportional path: the peak where sigma1 = R sigma3 meets the
         * envelope, sigma1 = C0 / (1 - q / R) (reached only for R > q) */
        int reached = 1;
        for (int k = 0; k < CAL_NCONF; k++) {
            reached &= ra[k] > q;
            s1[k] = c0 / (1 - q / ra[k]), s3[k] = s1[k] / ra[k];
        }
        CHECK(reached, "proportional path: every ratio (20, 10, 6) above q = %.4g of %g deg",
              q, angles[a]);
        cal_mohr_coulomb(CAL_NCONF, s3, s1, &fq, &fc0, &fphi, &fc);
        CHECK_REL(fphi, angles[a], 1e-10, "proportional path: friction angle recovered");
        CHECK_REL(fc, coh, 1e-10, "proportional path: cohesion recovered");
        /* an ensemble of 8 seeds, each peak off the envelope by a fixed
         * pseudo-random 5 %: the mean angle within the seeds' sd */
        double sum = 0, sum2 = 0;
        unsigned x = 12345;
        for (int i = 0; i < 8; i++) {
            for (int k = 0; k < CAL_NCONF; k++) {
                x = x * 1103515245u + 12345u;
                double e = ((x >> 16) % 2001) / 1000.0 - 1; /* -1..1 */
                s3[k] = fr[k] * c0, s1[k] = (c0 + q * s3[k]) * (1 + 0.05 * e);
            }
            cal_mohr_coulomb(CAL_NCONF, s3, s1, &fq, &fc0, &fphi, &fc);
            sum += fphi, sum2 += fphi * fphi;
        }
        double mean = sum / 8, sd = sqrt((sum2 - 8 * mean * mean) / 7);
        CHECK(fabs(mean - angles[a]) <= sd && sd > 0,
              "8 perturbed seeds (5 %% on each peak): mean %.3g deg within the seed sd %.3g of "
              "%g deg", mean, sd, angles[a]);
    }
    /* q < 1: the signed angle is negative; q <= 0: none */
    double s3[3] = {1, 2, 3}, s1[3] = {10, 10.5, 11}, q, c0, phi, c;
    cal_mohr_coulomb(3, s3, s1, &q, &c0, &phi, &c);
    CHECK_REL(q, 0.5, 1e-12, "q of a flat envelope");
    CHECK_REL(phi, asin(-1.0 / 3) * 180 / M_PI, 1e-12, "q = 0.5: phi = asin(-1/3) < 0");
    double s1f[3] = {10, 9, 8};
    cal_mohr_coulomb(3, s3, s1f, &q, &c0, &phi, &c);
    CHECK(q < 0 && isnan(phi) && isnan(c), "q = %g <= 0: no angle, no cohesion", q);
    /* the counts of the one rule (issue 35 item 8): seeds with q 3.85,
     * 1.44, 0.70 (a negative angle), -0.08, -2.8 (none), one left out */
    static cal_result res; /* large: not on the stack */
    const double qs[6] = {3.85, 1.44, 0.70, -0.08, -2.8, NAN};
    res.nseed = 6;
    for (int i = 0; i < 6; i++) {
        cal_specimen *sp = &res.spec[i];
        double t3[3] = {1, 2, 3}, t1[3];
        for (int k = 0; k < 3; k++)
            t1[k] = 10 + qs[i] * t3[k];
        cal_mohr_coulomb(3, t3, t1, &sp->q, &sp->c0, &sp->friction, &sp->cohesion);
        sp->left_out = i == 5;
    }
    cal_friction_counts n = cal_count_friction(&res);
    CHECK(n.with == 3 && n.negative == 1 && n.without == 2 && n.used == 5 && n.left_out == 1,
          "counts: %d with an angle (%d negative), %d without, %d used, %d left out "
          "(want 3, 1, 2, 5, 1)", n.with, n.negative, n.without, n.used, n.left_out);
    CHECK(res.spec[2].friction < 0 && isnan(res.spec[3].friction),
          "q = 0.70: an angle (%.4g deg < 0); q = -0.08: none", res.spec[2].friction);
    return unit_failures != 0;
}
