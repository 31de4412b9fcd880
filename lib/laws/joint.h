/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The flat joint (assemble --model flat-joint; Potyondy 2012, ARMA 12-501;
 * Jiang, Yu & Harris 2005 for the 2-D bonded contact of finite width):
 * a cement bond of width W is a flat interface split into n elements of
 * width W / n, each a bond row of its own in the stream's bonds section
 * (columns joint, the cement bond it belongs to, and offset, the position
 * of its centre along the bond's tangent from the contact point).  Each
 * element has the normal and shear springs of Eq. 2 for its width (the
 * bond's Kn and Ks shared by area) acting at its offset, so the interface
 * resists the relative rotation of its grains with sum Kn_i s_i^2 =
 * Kn W^2 / 12 (1 - 1 / n^2) and lifts off one element at a time.  This
 * module splits a bond set into elements and joins them again, and gives
 * the hand formulas of an interface (the unit test's reference).
 * docs/MODEL-flat-joint.md. */
#ifndef DEM_JOINT_H
#define DEM_JOINT_H

#include <stddef.h>
#include <stdint.h>

/* assemble --joint-elements: the range and the default (the reason for
 * it: docs/MODEL-flat-joint.md, "The number of elements"). */
#define JOINT_ELEMENTS_MIN 2
#define JOINT_ELEMENTS_MAX 64
#define JOINT_ELEMENTS_RANGE "2, 64"
#define JOINT_ELEMENTS_DEFAULT 4
#define JOINT_ELEMENTS_DEFAULT_STR "4"

/* The offset of element i of n (0 <= i < n) of an interface of width W:
 * the centre of the i-th of n equal parts, (i + 1/2) W / n - W / 2. */
double joint_element_offset(double width, int n, int i);

/* The interface's hand formulas for n equal elements of normal stiffness
 * kn each (the interface's Kn = n kn) under a net compressive normal force
 * fn > 0 (shared equally while all are closed) and a relative rotation:
 *   joint_rot_stiffness: sum kn s_i^2 (Kn W^2 / 12 (1 - 1 / n^2));
 *   joint_liftoff_moment: the moment at which the outermost element's
 *     compression reaches zero, fn sum s_i^2 / (n s_max) (fn W / 6 as n
 *     grows);
 *   joint_moment_limit: fn times the outermost element's lever arm,
 *     fn s_max = fn W (n - 1) / (2 n) (fn W / 2 as n grows). */
double joint_rot_stiffness(double kn, double width, int n);
double joint_liftoff_moment(double fn, double width, int n);
double joint_moment_limit(double fn, double width, int n);

/* ---- an element on the deformed geometry (load-step --geometry updated;
 * docs/MODEL-flat-joint.md, "On the updated geometry") ----
 * The element at offset s of a grain-grain spring whose current normal is
 * n and tangent t = (tx, ty) = (-ny, nx): its normal opening is that of
 * the point c + s t of the interface, carried by the two grains,
 *   dn_i = dn + s (theta_a - theta_b),
 * dn the bond's objective opening |d| - L0 on the current line of centres
 * (lib/engine/updated_springs.c), theta the grains' total rotations; its
 * shear ds_i is the bond's (a point of the flat interface moves along n,
 * not t, as the grains turn about it).  A rigid motion of the pair turns
 * both grains and the line of centres alike (theta_a = theta_b, dn = 0):
 * no element is loaded, at any angle.  The offset term is linear in the
 * rotations (the first order of the material point's motion in the
 * relative rotation, which a bonded element keeps below its failure strain
 * and a lifted edge carries no force at), so the gradient bn gains s, -s
 * on the rotation dofs and nothing else, and the updated geometry's
 * tangent kn bn bn' + K_sigma of |d| stays its exact Jacobian. */
static inline void joint_element_opening(double s, double theta_a, double theta_b, double *dn)
{
    *dn += s * (theta_a - theta_b);
}

/* ... its gradient on the spring's 6 dofs (bn, the bond's on entry) and
 * the element's point on the interface (cx, cy: the contact point on
 * entry; NULL: left alone). */
static inline void joint_element_grads(double s, double tx, double ty, double bn[6], double *cx,
                                       double *cy)
{
    bn[2] = s, bn[5] = -s;
    if (cx)
        *cx += s * tx, *cy += s * ty;
}

/* The elements of a joint are consecutive rows (bonds_split_joints):
 * is row k the last of its joint among the n rows with a joint? */
static inline int joint_last_element(const int64_t *joint, size_t n, size_t k)
{
    return k + 1 >= n || joint[k + 1] != joint[k];
}

#endif
