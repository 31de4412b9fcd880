/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Microcrack statistics of the paper's section 5 (Figs. 9-16) computed from
 * the events, frames and permeability records of a stream: the load,
 * strain and permeability curve, crack counts per axial-strain interval by
 * mode, orientation histograms of crack planes against all bond
 * interfaces with fabric-tensor anisotropy, damage onset, a crack-density
 * map with a shear-band search, and the tables the figure scripts and the
 * specimen plots read.  Definitions: docs/MODEL-cracks.md. */
#ifndef DEM_CRACKS_H
#define DEM_CRACKS_H

#include <stddef.h>
#include <stdio.h>
#include <stdint.h>

#include "model.h"
#include "stream.h"
#include "util.h" /* dem_status */

enum { CRACK_AXIS_AUTO = 0, CRACK_AXIS_Y = 1, CRACK_AXIS_X = 2 };
#define CRACK_AXIS_CHOICES "auto|y|x" /* --load-axis, in the enum's order */
enum { CRACK_BAND_POST = 0, CRACK_BAND_ALL = 1 };
#define CRACK_BAND_CHOICES "post|all" /* --band-from, in the enum's order */

/* Failure modes, bond states and wall codes are the bond law's (bond.h,
 * through model.h): MODE_TENSILE, MODE_SHEAR, MODE_GRAIN, bond_mode_name. */

typedef struct {
    double strain_bin;    /* axial-strain interval width; <= 0: range / 20 */
    double angle_bin;     /* orientation bin width, degrees; must divide 180 */
    double nonlinear_tol; /* secant stiffness drop that marks nonlinearity */
    int grid_nx;          /* density-map cells across the width */
    double band_width;    /* shear-band search width, mm; <= 0: 4 mean grain diameters */
    double band_step;     /* orientation step of the band search, degrees */
    int band_from;        /* CRACK_BAND_POST or CRACK_BAND_ALL */
    int load_axis;        /* CRACK_AXIS_* */
    double onset_fraction; /* crack initiation: fraction of the bonds failed (0.01) */
    int onset_tables;     /* also write the onset measures into summary.tsv and the
                           * crack_fraction column of curve.tsv (crack-stats
                           * --onset-fraction given; off keeps the tables as before) */
    /* the band's significance (docs/MODEL-cracks.md "The band's kinematics") */
    long band_trials;     /* Monte-Carlo sets of uniform cracks (0: not tested) */
    long band_seed;       /* GSL mt19937 seed of those sets */
    double band_alpha;    /* significant when the p-value is <= this */
} crack_options;

void crack_options_default(crack_options *o);

/* Everything crack-stats reads from a stream, checked. */
typedef struct {
    grain_set g;
    bond_set b;
    /* events (one row per failure) */
    size_t ne;
    int64_t *event, *element;
    int *mode;
    double *load_factor, *axial_stress, *lateral_stress;
    double *axial_strain, *lateral_strain, *volumetric_strain;
    double *x, *y, *angle;
    const dem_section *events_sec;
    /* per bond: the event that first broke it and how (records.h,
     * records_bond_failures; 0 / 0 for a bond never broken) */
    int64_t *bond_failed_event;
    int *bond_failed_mode;
    /* frames (nf = 0 when absent) */
    size_t nf;
    int64_t *frame_id, *frame_event;
    double *frame_load, *frame_strain;
    /* displacements per frame: disp[frame row][grain] (NULL when absent) */
    double *ux, *uy, *rot; /* nf * g.n, row-major, zero where not given */
    int has_disp;
    /* permeability per frame row (has_perm = 0 when absent); frame_perm[k]
     * is the permeability row of frame row k, or -1 */
    int has_perm;
    long *frame_perm;
    size_t np;
    int64_t *perm_frame;
    double *kyy, *kxx, *kyy_rel, *kxx_rel;
    /* pore network (npore = 0 when absent) */
    size_t npore, ncond;
    double *pore_x, *pore_y, *pore_area;
    int64_t *cond_bond, *cond_a, *cond_b;
    double *cond_radius, *cond_length;
} crack_data;

/* Read and check; DEM_OK, or DEM_EDATA with "file:line: what" in err. */
dem_status crack_data_from_stream(const dem_stream *s, crack_data *d, char *err, size_t errlen);
void crack_data_free(crack_data *d);

/* Fabric tensor N = mean(n n^T) of unit vectors n = (cos a, sin a) of
 * plane angles a (degrees), its eigenvalues and the dominant direction. */
typedef struct {
    size_t n;
    double nxx, nyy, nxy;
    double lambda_max, lambda_min;
    double anisotropy;   /* lambda_max - lambda_min (trace 1): 0 isotropic, 1 parallel */
    double eigen_ratio;  /* lambda_max / lambda_min; < 0 when lambda_min is numerically 0 */
    double dominant;     /* eigenvector of lambda_max, degrees in [0, 180) */
} crack_fabric;

void crack_fabric_of(const double *angle_deg, size_t n, crack_fabric *f);

/* Interface-plane angles (degrees, [0, 180)) of the grain-grain bonds
 * (the plane normal to the centre-to-centre axis); angle must hold b.n
 * values.  Returns their number.  Wall bonds are left out. */
size_t crack_interface_angles(const crack_data *d, double *angle);

/* Histogram of angles in [0, 180) into nbin = 180 / bin bins. */
void crack_angle_histogram(const double *angle_deg, size_t n, size_t nbin, size_t *count);

/* Gini coefficient of non-negative values (0: equal, -> 1: concentrated);
 * < 0 when the sum is 0. */
double crack_gini(const double *v, size_t n);

/* Shear-band search: the strip of the given width (mm) that contains the
 * most points, over line directions 0..180 degrees in steps of step_deg
 * (Hough-type), refined by the principal axis of the points in the strip. */
typedef struct {
    size_t n_used;      /* points searched */
    size_t n_in;        /* points in the best strip */
    double direction;   /* strip direction, degrees ccw from +x, [0, 180) */
    double offset;      /* strip centre line: -sin(d) x + cos(d) y = offset (mm) */
    double fraction;    /* n_in / n_used */
    double area_fraction; /* area of strip within the box / box area */
    double localization;  /* (fraction - area_fraction) / (1 - area_fraction) */
} crack_band;

/* 0, or -1 when fewer than 2 points. */
int crack_band_search(const double *x, const double *y, size_t n, double box_w, double box_h,
                      double width, double step_deg, crack_band *band);

/* The band's kinematics (docs/MODEL-cracks.md "The band's kinematics").
 * Relative motion of the grains on the two sides of the band's centre line
 * rho = -sin(d) x + cos(d) y = offset: the mean displacement increment
 * (frame 1 minus frame 0) of the grains whose reference centres lie at
 * rho - offset in [side_in, side_out], minus that of the grains at
 * rho - offset in [-side_out, -side_in], projected on t = (cos d, sin d)
 * (slip) and n = (-sin d, cos d) (opening: > 0 the sides move apart). */
typedef struct {
    int ok;                  /* both sides hold grains */
    size_t n_pos, n_neg;     /* grains in the side strips */
    double side_in, side_out; /* the strips' distances from the centre line, mm */
    double slip, opening;    /* mm */
    double slip_ratio;       /* |slip| / |opening|; INFINITY when only the opening
                              * is 0; < 0 undefined (no motion at all, or !ok) */
} crack_band_motion;

int crack_band_motion_of(const grain_set *g, const double *ux0, const double *uy0,
                         const double *ux1, const double *uy1, double direction, double offset,
                         double side_in, double side_out, crack_band_motion *m);

/* Significance of the densest strip: the statistic T is the largest number
 * of points in a strip of the width over the directions 0, 1, .., 179
 * degrees (CRACK_BAND_SIG_STEP); the same T of up to `trials` sets of as
 * many points uniform in the box (GSL mt19937 seeded with `seed`) gives the
 * Monte-Carlo p-value (1 + #{T_k >= T}) / (trials + 1), sequential
 * (Besag & Clifford 1991): the sets stop at the CRACK_BAND_SIG_STOP-th
 * one with T_k >= T, after L < trials sets, and then p = CRACK_BAND_SIG_STOP
 * / L.  It stops only when the full test's p would be >= (STOP + 1) /
 * (trials + 1), and then p >= STOP / trials, so significance at any alpha
 * below STOP / trials (0.05 at 199 trials) is decided as by the full test. */
#define CRACK_BAND_SIG_STEP 1.0
#define CRACK_BAND_SIG_STOP 10
typedef struct {
    size_t trials;
    size_t sets;         /* sets drawn (< trials when stopped early) */
    unsigned long seed;
    size_t count;        /* T of the points */
    size_t exceed;       /* sets with T_k >= T */
    double p_value;      /* < 0: not tested (trials 0 or fewer than 2 points) */
} crack_band_sig;

void crack_band_significance(const double *x, const double *y, size_t n, double box_w,
                             double box_h, double width, size_t trials, unsigned long seed,
                             crack_band_sig *s);

/* Whether the band crosses the specimen: its centre line clipped to the
 * box is the chord (ends on two sides of the box); split into
 * max(1, round(chord / width)) equal segments, the coverage is the fraction
 * of segments holding at least one point of the strip; it crosses when the
 * coverage is >= CRACK_BAND_COVER_MIN. */
#define CRACK_BAND_COVER_MIN 0.8
enum { CRACK_SIDE_BOTTOM = 0, CRACK_SIDE_LEFT = 1, CRACK_SIDE_RIGHT = 2, CRACK_SIDE_TOP = 3 };
typedef struct {
    int ok;               /* the centre line meets the box */
    double chord;         /* mm */
    size_t segments, covered;
    double coverage;
    int crosses;
    int end_side[2];      /* CRACK_SIDE_* of the chord's ends, smaller first */
} crack_band_cross;

void crack_band_crossing(const double *x, const double *y, size_t n, double box_w, double box_h,
                         double direction, double offset, double width, crack_band_cross *c);

/* The band's class: "none" (no band searched, or not significant),
 * "split" (at less than CRACK_SPLIT_ANGLE degrees to the load axis, or a
 * slip ratio below 1), "undetermined" (inclined and significant, but no
 * motion measured), "partial" (inclined, sliding, but not crossing the
 * specimen) or "band".  p < 0: significance not tested (not required);
 * ratio < 0: no motion. */
#define CRACK_SPLIT_ANGLE 15.0
const char *crack_band_class(int band_ok, double p_value, double alpha, double angle,
                             double slip_ratio, int crosses);

/* Acute angle (degrees, [0, 90]) between two directions given in degrees. */
double crack_acute_angle(double a_deg, double b_deg);

/* The scalar results (the --stats keys and summary.tsv). */
typedef struct {
    size_t cracks, tensile, shear, grain;
    long peak;               /* event row of the peak load, -1 without events */
    int64_t peak_event;      /* its event number (0 without events) */
    double peak_load_factor;
    double onset_first_crack;   /* load at event 1 / peak; < 0 undefined */
    double onset_nonlinear;     /* < 0 undefined */
    long onset_nonlinear_event; /* event number, -1 undefined */
    /* crack initiation: load / peak at the first event at or before the
     * peak at which the cracks so far reach onset_fraction of the bonds
     * (docs/MODEL-cracks.md) */
    double onset_fraction;      /* the fraction asked for */
    double onset_initiation;    /* < 0 undefined (not reached by the peak, or no bonds) */
    long onset_initiation_event; /* event number, -1 undefined */
    /* crack damage: load / peak at the largest volumetric compaction up to
     * the peak (the volumetric strain reversal of rock tests) */
    double onset_damage;        /* < 0 undefined */
    long onset_damage_event;    /* event number, -1 undefined */
    size_t bonds;               /* bonds of the specimen (the fraction's denominator) */
    crack_fabric crack_fab, interface_fab;
    size_t interfaces;
    int load_axis;              /* CRACK_AXIS_Y or CRACK_AXIS_X (resolved) */
    double band_width;          /* resolved, mm */
    int band_ok;
    crack_band band;
    double band_angle;          /* acute angle band - load axis, degrees */
    /* the band's kinematics (docs/MODEL-cracks.md) */
    long motion_frame_from, motion_frame_to; /* frame ids of the motion; -1 none */
    crack_band_motion motion;   /* ok = 0 without two frames with displacements */
    crack_band_sig sig;
    double band_alpha;
    crack_band_cross cross;
    const char *band_class;
    double density_gini;        /* < 0 undefined */
    double strain_bin;          /* resolved */
    double box_width, box_height; /* mm, for the figure scripts */
    /* the flat-joint model (bonds with a joint column; docs/MODEL-flat-joint.md):
     * its joints, the element cracks that leave their joint partly bonded
     * (partial cracks: load-step's partial_failures) and those that break
     * a joint's last bonded element (joint cracks); a crushed grain's
     * elements are broken, not cracks of their own */
    int flat_joint;
    size_t joints, partial_cracks, joint_cracks;
} crack_summary;

void crack_analyze(const crack_data *d, const crack_options *o, crack_summary *r);

/* The crack-initiation and crack-damage fields of r (part of crack_analyze;
 * needs r->peak and r->peak_load_factor set). */
void crack_onset_measures(const crack_data *d, double fraction, crack_summary *r);

/* Print the --stats lines to f (without "seconds"). */
void crack_print_stats(FILE *f, const crack_summary *r);

/* Resolve a --specimen-at list ("12,peak,last,pre:0.75,post:0.8") to event
 * numbers (0 = undeformed), *count of them.  Returns DEM_OK, or DEM_EUSAGE
 * with a message. */
dem_status crack_parse_events(const crack_data *d, const crack_summary *r, const char *list,
                              int64_t **events, char ***tokens, size_t *count, char *err,
                              size_t errlen);

/* Write every table into dir (created if missing); specimen tables for the
 * given events.  Each table is written as NAME.tmp and registered
 * (lib/tmpfiles.h): it gets its name only at crack_commit_tables, and is
 * removed if the process exits or is killed before; curve.tsv comes last.
 * DEM_OK, or DEM_EDATA with a message, or DEM_EUSAGE when an option does
 * not fit the data (--strain-bin: too many intervals; exit 2). */
dem_status crack_write_tables(const crack_data *d, const crack_options *o, const crack_summary *r,
                              const char *dir, const int64_t *at, char *const *tokens, size_t nat,
                              char *err, size_t errlen);

/* The options that need no data: the orientation bin must divide 180
 * degrees.  DEM_OK, or DEM_EUSAGE with the message. */
dem_status crack_check_options(const crack_options *o, char *err, size_t errlen);

/* The --grid bound (docs/MODEL-cracks.md): nx cells across give at most
 * max(10^4, 4 N) density cells for N grains.  DEM_OK, or DEM_EUSAGE with
 * a message naming the largest nx allowed. */
dem_status crack_check_grid(const crack_data *d, int nx, char *err, size_t errlen);

/* Rename the tables written to their names, once everything else (the
 * --pass stream and stdout's close) succeeded.  DEM_OK, or DEM_EDATA with
 * a message. */
dem_status crack_commit_tables(char *err, size_t errlen);

#endif
