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

#endif
