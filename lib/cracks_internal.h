/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Private to the crack-statistics module (cracks.c, cracks_band.c,
 * cracks_tables.c; public interface cracks.h): the helpers its pieces
 * share, so that the angle wrap, the density grid, the frame lookup and the
 * band's clipped line are each written once.  Nothing outside lib/cracks*.c
 * includes this. */
#ifndef DEM_CRACKS_INTERNAL_H
#define DEM_CRACKS_INTERNAL_H

#include <math.h>
#include <stddef.h>
#include <stdint.h>

#include "cracks.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif
#define DEG (M_PI / 180.0)

/* An angle in degrees folded into [0, 180): a plane's direction. */
double crack_wrap180(double a);
/* qsort comparison of doubles, ascending. */
int crack_cmp_double(const void *a, const void *b);
/* Rows of the density grid of nx cells across the box (square cells,
 * capped), and the clamped cell index of coordinate v in [0, size). */
int crack_grid_rows(int nx, double box_w, double box_h);
long crack_grid_cell(double v, double size, int n);
/* Row of event number e in the events, or -1. */
long crack_event_row(const crack_data *d, int64_t e);
/* Frame row holding the state of event e: the last frame whose event is
 * <= e (with need_perm, only frames with a permeability row), or -1. */
long crack_frame_for_event(const crack_data *d, int64_t e, int need_perm);
/* The line rho = off at direction phi (degrees) clipped to the box
 * [0,bw] x [0,bh]: its two ends in p; -1 when it misses the box. */
int crack_clip_line(double bw, double bh, double phi, double off, double p[2][2]);
/* The band's significance, crossing and motion (cracks_band.c), for the
 * band crack_analyze found in the cracks first..ne-1. */
void crack_band_kinematics(const crack_data *d, const crack_options *o, size_t first,
                           crack_summary *r);

#endif
