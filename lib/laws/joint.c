/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The flat joint's element positions and its hand formulas (joint.h):
 * n equal elements of an interface of width W at the centres of its n
 * parts.  docs/MODEL-flat-joint.md. */
#include "joint.h"

#include <math.h>

double joint_element_offset(double width, int n, int i)
{
    return ((i + 0.5) / n - 0.5) * width;
}

/* sum over i of s_i^2 for n equal parts of a width W: W^2 (n^2 - 1) / (12 n) */
static double sum_s2(double width, int n)
{
    return width * width * ((double)n * n - 1) / (12.0 * n);
}

double joint_rot_stiffness(double kn, double width, int n)
{
    return kn * sum_s2(width, n);
}

/* The element forces under fn and a rotation: f_i = -fn / n + kn s_i
 * dtheta (tension positive); the outermost compressed one opens when
 * kn s_max dtheta = fn / n, at M = kn dtheta sum s_i^2. */
double joint_liftoff_moment(double fn, double width, int n)
{
    double smax = fabs(joint_element_offset(width, n, n - 1));
    return fn * sum_s2(width, n) / (n * smax);
}

double joint_moment_limit(double fn, double width, int n)
{
    return fn * fabs(joint_element_offset(width, n, n - 1));
}
