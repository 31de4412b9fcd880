/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Microcrack statistics (cracks.h), the core: reads the events, frames,
 * displacements, permeability and pore-network sections, checks them row
 * by row, and computes the counts, fabric tensors, damage onset, density
 * map and the shear band's position of the paper's section 5
 * (crack_analyze).  The band's search, significance and motion are in
 * cracks_band.c, the --stats keys and TSV tables in cracks_tables.c, the
 * helpers they share in cracks_internal.h.  Definitions are in
 * docs/MODEL-cracks.md. */
#include "cracks.h"

#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cracks_internal.h"
#include "pore.h"
#include "records.h"
#include "util.h"

/* lambda_min below this fraction of lambda_max counts as zero (all planes
 * parallel): the eigenvalue ratio is then undefined, not a huge number. */
#define EIGEN_ZERO_REL 1e-9
/* Angles this close below 180 degrees are 0 (the same plane). */
#define WRAP_TOL_DEG 1e-9

void crack_options_default(crack_options *o)
{
    o->strain_bin = 0;
    o->angle_bin = 10;
    o->nonlinear_tol = 0.02;
    o->grid_nx = 10;
    o->band_width = 0;
    o->band_step = 0.25;
    o->band_from = CRACK_BAND_POST;
    o->load_axis = CRACK_AXIS_AUTO;
    o->onset_fraction = 0.01;
    o->onset_tables = 0;
    o->band_trials = 199;
    o->band_seed = 1;
    o->band_alpha = 0.01;
}

/* ---------------------------------------------------------------- reading */


/* Row of frame id f, or -1: frames are numbered 0..n-1 (records.h). */
static long frame_row(const crack_data *d, int64_t f)
{
    return f >= 0 && (uint64_t)f < d->nf ? (long)f : -1;
}

/* Row of event number e (strictly increasing), or -1. */
long crack_event_row(const crack_data *d, int64_t e)
{
    size_t lo = 0, hi = d->ne;
    while (lo < hi) {
        size_t mid = (lo + hi) / 2;
        if (d->event[mid] < e)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo < d->ne && d->event[lo] == e ? (long)lo : -1;
}

/* Frame row holding the state of event e: the last frame whose event is
 * <= e (optionally only frames with a permeability row), or -1. */
long crack_frame_for_event(const crack_data *d, int64_t e, int need_perm)
{
    long best = -1;
    for (size_t k = 0; k < d->nf && d->frame_event[k] <= e; k++)
        if (!need_perm || (d->has_perm && d->frame_perm[k] >= 0))
            best = (long)k;
    return best;
}

/* Events, frames and displacements: load-step's records (records.h),
 * copied into the arrays the statistics use. */
static int read_records(const dem_stream *s, crack_data *d, char *err, size_t errlen)
{
    event_records ev;
    frame_records fr;
    displacement_records dp;
    memset(&fr, 0, sizeof fr);
    memset(&dp, 0, sizeof dp);
    int rc = -1;
    /* a stream straight from assemble (or from cement on a loaded one,
     * which drops the old events): say what to do, not only what is missing */
    if (!dem_find(s, "events")) {
        snprintf(err, errlen, "%s: missing section 'events': no loading run in this stream; "
                 "run load-step on it first (crack-stats analyses the events of a run)",
                 s->source);
        return -1;
    }
    if (records_read_events(s, d->g.n, d->b.n, 1, &ev, err, errlen) != 0 ||
        records_read_frames(s, &ev, &fr, err, errlen) != 0 ||
        records_read_displacements(s, &fr, d->g.n, 0, &dp, err, errlen) != 0)
        goto out;
    /* contact events (MODE_CONTACT, non-proportional loading) and losses of
     * stability (MODE_STABILITY: the failure that follows is recorded at the
     * same load factor and strains, so the load curve keeps its point;
     * docs/MODEL-stability.md) are not cracks */
    size_t n = 0;
    for (size_t r = 0; r < ev.n; r++)
        n += bond_mode_is_crack(ev.row[r].mode);
    size_t m = n ? n : 1;
    d->events_sec = ev.sec;
    d->ne = n;
    d->event = xcalloc(m, sizeof *d->event);
    d->element = xcalloc(m, sizeof *d->element);
    d->mode = xcalloc(m, sizeof *d->mode);
    double **f[] = {&d->load_factor,  &d->axial_stress,   &d->lateral_stress,
                    &d->axial_strain, &d->lateral_strain, &d->volumetric_strain,
                    &d->x,            &d->y,              &d->angle};
    for (size_t k = 0; k < sizeof f / sizeof *f; k++)
        *f[k] = xcalloc(m, sizeof(double));
    for (size_t q = 0, r = 0; q < ev.n; q++) {
        const event_record *e = ev.row + q;
        if (!bond_mode_is_crack(e->mode))
            continue;
        d->event[r] = e->event;
        d->element[r] = e->element;
        d->mode[r] = e->mode;
        d->load_factor[r] = e->load_factor;
        d->axial_stress[r] = e->axial_stress;
        d->lateral_stress[r] = e->lateral_stress;
        d->axial_strain[r] = e->axial_strain;
        d->lateral_strain[r] = e->lateral_strain;
        d->volumetric_strain[r] = e->volumetric_strain;
        d->x[r] = e->x;
        d->y[r] = e->y;
        d->angle[r] = e->angle;
        r++;
    }
    d->bond_failed_event = xcalloc(d->b.n + 1, sizeof *d->bond_failed_event);
    d->bond_failed_mode = xcalloc(d->b.n + 1, sizeof *d->bond_failed_mode);
    records_bond_failures(&ev, d->b.a, d->b.b, d->b.n, d->g.n, d->bond_failed_event,
                          d->bond_failed_mode);
    if (fr.n) {
        d->nf = fr.n;
        d->frame_id = xcalloc(fr.n, sizeof *d->frame_id);
        d->frame_event = xcalloc(fr.n, sizeof *d->frame_event);
        d->frame_load = xcalloc(fr.n, sizeof *d->frame_load);
        d->frame_strain = xcalloc(fr.n, sizeof *d->frame_strain);
        for (size_t k = 0; k < fr.n; k++) {
            d->frame_id[k] = (int64_t)k;
            d->frame_event[k] = fr.row[k].event;
            d->frame_load[k] = fr.row[k].load_factor;
            d->frame_strain[k] = fr.row[k].axial_strain;
        }
    }
    if (dp.sec) {
        size_t ng = d->g.n ? d->g.n : 1, cells = d->nf * ng;
        d->ux = xcalloc(cells, sizeof *d->ux);
        d->uy = xcalloc(cells, sizeof *d->uy);
        d->rot = xcalloc(cells, sizeof *d->rot);
        d->has_disp = 1;
        for (size_t k = 0; k < d->nf; k++)
            records_frame_displacements(&dp, k, d->ux + k * d->g.n, d->uy + k * d->g.n,
                                        d->rot + k * d->g.n);
    }
    rc = 0;
out:
    event_records_free(&ev);
    frame_records_free(&fr);
    displacement_records_free(&dp);
    return rc;
}

static int read_permeability(const dem_stream *s, crack_data *d, char *err, size_t errlen)
{
    const dem_section *sec = dem_find(s, "permeability");
    if (!sec)
        return 0;
    if (!d->nf) {
        snprintf(err, errlen, "%s: section 'permeability' without a 'frames' section",
                 s->source);
        return -1;
    }
    int c[5];
    if (records_need_cols(sec, "frame:i kyy:f kxx:f kyy_rel:f kxx_rel:f", c, err, errlen) != 0)
        return -1;
    size_t n = sec->nrow, m = n ? n : 1;
    d->has_perm = 1;
    d->np = n;
    d->frame_perm = xmalloc_array(d->nf, sizeof *d->frame_perm);
    for (size_t k = 0; k < d->nf; k++)
        d->frame_perm[k] = -1;
    d->perm_frame = xcalloc(m, sizeof *d->perm_frame);
    d->kyy = xcalloc(m, sizeof *d->kyy);
    d->kxx = xcalloc(m, sizeof *d->kxx);
    d->kyy_rel = xcalloc(m, sizeof *d->kyy_rel);
    d->kxx_rel = xcalloc(m, sizeof *d->kxx_rel);
    for (size_t r = 0; r < n; r++) {
        int64_t f = DEM_I(sec, r, c[0]);
        long fr = frame_row(d, f);
        if (fr < 0)
            return dem_row_error(err, errlen, sec, r, "permeability of frame %" PRId64
                            ", which is not in the frames section", f);
        if (d->frame_perm[fr] >= 0)
            return dem_row_error(err, errlen, sec, r, "second permeability row for frame %" PRId64,
                            f);
        d->frame_perm[fr] = (long)r;
        d->perm_frame[r] = f;
        d->kyy[r] = DEM_F(sec, r, c[1]);
        d->kxx[r] = DEM_F(sec, r, c[2]);
        d->kyy_rel[r] = DEM_F(sec, r, c[3]);
        d->kxx_rel[r] = DEM_F(sec, r, c[4]);
        if (d->kyy[r] < 0 || d->kxx[r] < 0 || d->kyy_rel[r] < 0 || d->kxx_rel[r] < 0)
            return dem_row_error(err, errlen, sec, r, "negative permeability");
    }
    return 0;
}

static int read_pores(const dem_stream *s, crack_data *d, char *err, size_t errlen)
{
    const dem_section *ps = dem_find(s, "pores"), *cs = dem_find(s, "conduits");
    if (!ps && !cs)
        return 0;
    if (!ps || !cs) {
        snprintf(err, errlen, "%s: section '%s' without section '%s'", s->source,
                 ps ? "pores" : "conduits", ps ? "conduits" : "pores");
        return -1;
    }
    int c[6];
    if (records_need_cols(ps, "id:i x:f y:f area:f", c, err, errlen) != 0)
        return -1;
    size_t n = ps->nrow, m = n ? n : 1;
    d->npore = n;
    d->pore_x = xcalloc(m, sizeof(double));
    d->pore_y = xcalloc(m, sizeof(double));
    d->pore_area = xcalloc(m, sizeof(double));
    for (size_t r = 0; r < n; r++) {
        if (DEM_I(ps, r, c[0]) != (int64_t)r)
            return dem_row_error(err, errlen, ps, r, "pore ids must be 0..n-1 in order (got %" PRId64
                            ")", DEM_I(ps, r, c[0]));
        d->pore_x[r] = DEM_F(ps, r, c[1]);
        d->pore_y[r] = DEM_F(ps, r, c[2]);
        d->pore_area[r] = DEM_F(ps, r, c[3]);
    }
    if (records_need_cols(cs, "id:i bond:i pore_a:i pore_b:i radius:f length:f", c, err,
                          errlen) != 0)
        return -1;
    n = cs->nrow;
    m = n ? n : 1;
    d->ncond = n;
    d->cond_bond = xcalloc(m, sizeof(int64_t));
    d->cond_a = xcalloc(m, sizeof(int64_t));
    d->cond_b = xcalloc(m, sizeof(int64_t));
    d->cond_radius = xcalloc(m, sizeof(double));
    d->cond_length = xcalloc(m, sizeof(double));
    for (size_t r = 0; r < n; r++) {
        int64_t a = DEM_I(cs, r, c[2]), b = DEM_I(cs, r, c[3]);
        if (DEM_I(cs, r, c[0]) != (int64_t)r)
            return dem_row_error(err, errlen, cs, r, "conduit ids must be 0..n-1 in order (got %"
                            PRId64 ")", DEM_I(cs, r, c[0]));
        if (a < 0 || (uint64_t)a >= d->npore)
            return dem_row_error(err, errlen, cs, r, "pore_a %" PRId64 " is not a pore (0..%zu)", a,
                            d->npore ? d->npore - 1 : 0);
        if (b < WALL_RIGHT || (b >= 0 && (uint64_t)b >= d->npore))
            return dem_row_error(err, errlen, cs, r,
                            "pore_b %" PRId64 " is neither a pore nor a wall code (-1..-4)", b);
        d->cond_bond[r] = DEM_I(cs, r, c[1]);
        d->cond_a[r] = a;
        d->cond_b[r] = b;
        d->cond_radius[r] = DEM_F(cs, r, c[4]);
        d->cond_length[r] = DEM_F(cs, r, c[5]);
        if (!(d->cond_length[r] > 0) || d->cond_radius[r] < 0)
            return dem_row_error(err, errlen, cs, r, "conduit radius %g / length %g (need r >= 0, l > 0)",
                            d->cond_radius[r], d->cond_length[r]);
    }
    return 0;
}

dem_status crack_data_from_stream(const dem_stream *s, crack_data *d, char *err, size_t errlen)
{
    memset(d, 0, sizeof *d);
    if (grains_from_stream(s, &d->g, 0, err, errlen) != 0 ||
        bonds_from_stream(s, &d->g, &d->b, err, errlen) != 0 ||
        read_records(s, d, err, errlen) != 0 || read_permeability(s, d, err, errlen) != 0 ||
        read_pores(s, d, err, errlen) != 0) {
        crack_data_free(d); /* a rejected stream leaves nothing allocated */
        return DEM_EDATA;
    }
    return DEM_OK;
}

void crack_data_free(crack_data *d)
{
    grain_set_free(&d->g);
    bond_set_free(&d->b);
    void *p[] = {d->event,      d->element,     d->mode,        d->load_factor, d->axial_stress,
                 d->lateral_stress, d->axial_strain, d->lateral_strain, d->volumetric_strain,
                 d->x,          d->y,           d->angle,       d->frame_id,    d->frame_event,
                 d->frame_load, d->frame_strain, d->ux,         d->uy,          d->rot,
                 d->frame_perm, d->perm_frame,  d->kyy,         d->kxx,         d->kyy_rel,
                 d->kxx_rel,    d->pore_x,      d->pore_y,      d->pore_area,   d->cond_bond,
                 d->cond_a,     d->cond_b,      d->cond_radius, d->cond_length,
                 d->bond_failed_event, d->bond_failed_mode};
    for (size_t k = 0; k < sizeof p / sizeof *p; k++)
        free(p[k]);
    memset(d, 0, sizeof *d);
}

/* ------------------------------------------------------------- statistics */

double crack_wrap180(double a)
{
    a = fmod(a, 180.0);
    if (a < 0)
        a += 180.0;
    /* rounding can leave an angle a hair below 180 (a vertical axis plus
     * 90 degrees): that is the same direction as 0 */
    if (a >= 180.0 - WRAP_TOL_DEG)
        a = 0;
    return a;
}

double crack_acute_angle(double a, double b)
{
    double d = crack_wrap180(a - b);
    return d > 90 ? 180 - d : d;
}

void crack_fabric_of(const double *angle, size_t n, crack_fabric *f)
{
    memset(f, 0, sizeof *f);
    f->n = n;
    f->eigen_ratio = -1;
    if (!n)
        return;
    double sxx = 0, syy = 0, sxy = 0;
    for (size_t i = 0; i < n; i++) {
        double c = cos(angle[i] * DEG), s = sin(angle[i] * DEG);
        sxx += c * c;
        syy += s * s;
        sxy += c * s;
    }
    f->nxx = sxx / (double)n;
    f->nyy = syy / (double)n;
    f->nxy = sxy / (double)n;
    double mean = 0.5 * (f->nxx + f->nyy);
    double half = 0.5 * (f->nxx - f->nyy);
    double rad = sqrt(half * half + f->nxy * f->nxy);
    f->lambda_max = mean + rad;
    f->lambda_min = mean - rad;
    f->anisotropy = (f->lambda_max - f->lambda_min) / (f->lambda_max + f->lambda_min);
    f->eigen_ratio =
        f->lambda_min > EIGEN_ZERO_REL * f->lambda_max ? f->lambda_max / f->lambda_min : -1;
    f->dominant = crack_wrap180(0.5 * atan2(2 * f->nxy, f->nxx - f->nyy) / DEG);
}

/* Rows of the crack-density grid: nx cells across, square cells, at
 * most CRACK_GRID_MAX rows whatever the box's aspect (a box of 1e-300 x
 * 1e300 mm must not ask for 1e600 cells). */
#define CRACK_GRID_MAX 10000
int crack_grid_rows(int nx, double box_w, double box_h)
{
    double ny = round(nx * (box_h / box_w));
    return !(ny >= 1) ? 1 : ny > CRACK_GRID_MAX ? CRACK_GRID_MAX : (int)ny;
}

/* The density map is bounded by the specimen: at most
 * max(CRACK_CELLS_MIN, CRACK_CELLS_PER_GRAIN N) cells for N grains.  At a
 * packing density near 0.64 that is cells of about half the mean grain
 * diameter in a large specimen (finer cells only split a grain's cracks
 * between empty neighbours), and a 100 x 100 map for any specimen. */
#define CRACK_CELLS_MIN 10000
#define CRACK_CELLS_PER_GRAIN 4

dem_status crack_check_options(const crack_options *o, char *err, size_t errlen)
{
    double nbin = 180.0 / o->angle_bin;
    if (fabs(nbin - round(nbin)) > 1e-9 * nbin) {
        snprintf(err, errlen, "bad value for --angle-bin: %g does not divide 180", o->angle_bin);
        return DEM_EUSAGE;
    }
    return DEM_OK;
}

dem_status crack_check_grid(const crack_data *d, int nx, char *err, size_t errlen)
{
    double W = d->g.box_width, H = d->g.box_height;
    double cap = CRACK_CELLS_PER_GRAIN * (double)d->g.n;
    if (cap < CRACK_CELLS_MIN)
        cap = CRACK_CELLS_MIN;
    double cells = (double)nx * crack_grid_rows(nx, W, H);
    if (cells <= cap)
        return DEM_OK;
    int best = nx; /* the largest allowed --grid, for the message */
    while (best > 1 && (double)best * crack_grid_rows(best, W, H) > cap)
        best = best > 64 && (double)(best / 2) * crack_grid_rows(best / 2, W, H) > cap ? best / 2
                                                                                : best - 1;
    snprintf(err, errlen,
             "--grid %d gives %.0f density cells (%d x %d); at most max(%d, %d per grain) = %.0f "
             "for this specimen of %zu grains (cells of about half a grain diameter): use --grid "
             "%d or less",
             nx, cells, nx, crack_grid_rows(nx, W, H), CRACK_CELLS_MIN, CRACK_CELLS_PER_GRAIN, cap,
             d->g.n, best);
    return DEM_EUSAGE;
}

/* Cell index of coordinate v in [0, size) split into n cells, clamped to
 * 0..n-1 before converting (a point far outside the box is no overflow). */
long crack_grid_cell(double v, double size, int n)
{
    double k = floor(v / size * n);
    return !(k >= 0) ? 0 : k >= n ? n - 1 : (long)k;
}

void crack_angle_histogram(const double *angle, size_t n, size_t nbin, size_t *count)
{
    memset(count, 0, nbin * sizeof *count);
    double w = 180.0 / (double)nbin;
    for (size_t i = 0; i < n; i++) {
        size_t k = (size_t)(crack_wrap180(angle[i]) / w);
        count[k < nbin ? k : nbin - 1]++;
    }
}

int crack_cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

double crack_gini(const double *v, size_t n)
{
    if (!n)
        return -1;
    double *s = xmalloc_array(n, sizeof *s), sum = 0, wsum = 0;
    memcpy(s, v, n * sizeof *s);
    qsort(s, n, sizeof *s, crack_cmp_double);
    for (size_t i = 0; i < n; i++) {
        sum += s[i];
        wsum += (double)(i + 1) * s[i];
    }
    free(s);
    if (!(sum > 0))
        return -1;
    return 2 * wsum / ((double)n * sum) - ((double)n + 1) / (double)n;
}

size_t crack_interface_angles(const crack_data *d, double *angle)
{
    size_t n = 0;
    for (size_t k = 0; k < d->b.n; k++)
        if (d->b.b[k] >= 0) {
            size_t a = (size_t)d->b.a[k], b = (size_t)d->b.b[k];
            double axis = atan2(d->g.y[b] - d->g.y[a], d->g.x[b] - d->g.x[a]) / DEG;
            angle[n++] = crack_wrap180(axis + 90); /* the interface plane is normal to the axis */
        }
    return n;
}

/* Onset measures beside the first crack (docs/MODEL-cracks.md): crack
 * initiation, the first event e at which e / bonds >= fraction (every event
 * is one crack: a bond failure or a grain fracture), at or before the peak
 * (undefined when the fraction is reached only after it), and crack damage, the
 * event of the largest volumetric strain (compaction positive) at or before
 * the peak.  Needs r->peak and r->peak_load_factor. */
void crack_onset_measures(const crack_data *d, double fraction, crack_summary *r)
{
    r->onset_fraction = fraction;
    r->bonds = d->b.n;
    r->onset_initiation = r->onset_damage = -1;
    r->onset_initiation_event = r->onset_damage_event = -1;
    if (!d->ne || !(r->peak_load_factor > 0) || r->peak < 0)
        return;
    if (d->b.n > 0 && fraction > 0) {
        double need = fraction * (double)d->b.n;
        for (size_t i = 0; i <= (size_t)r->peak; i++)
            if ((double)(i + 1) >= need * (1 - 1e-12)) {
                r->onset_initiation = d->load_factor[i] / r->peak_load_factor;
                r->onset_initiation_event = (long)d->event[i];
                break;
            }
    }
    size_t best = 0;
    for (size_t i = 1; i <= (size_t)r->peak; i++)
        if (d->volumetric_strain[i] > d->volumetric_strain[best])
            best = i;
    r->onset_damage = d->load_factor[best] / r->peak_load_factor;
    r->onset_damage_event = (long)d->event[best];
}

/* The flat-joint model's partial and joint cracks, in event order: an
 * element crack breaks its element, a grain's fracture every element of
 * the grain's joints (the engine turns them into contacts, lib/laws/bond.c
 * bond_after_crush); an element crack is partial while another element of
 * its joint is unbroken. */
static void joint_cracks(const crack_data *d, crack_summary *r)
{
    const bond_set *b = &d->b;
    r->flat_joint = 1;
    r->joints = bonds_joint_count(b);
    unsigned char *broken = xcalloc(b->n ? b->n : 1, 1);
    for (size_t i = 0; i < d->ne; i++) {
        int64_t el = d->element[i];
        if (d->mode[i] == MODE_GRAIN) {
            for (size_t k = 0; k < b->n; k++)
                if (b->a[k] == el || b->b[k] == el)
                    broken[k] = 1;
            continue;
        }
        size_t k = (size_t)el, lo = k, hi = k + 1;
        broken[k] = 1;
        while (lo > 0 && b->joint[lo - 1] == b->joint[k])
            lo--;
        while (hi < b->n && b->joint[hi] == b->joint[k])
            hi++;
        int bonded = 0;
        for (size_t e = lo; e < hi; e++)
            bonded += !broken[e];
        if (bonded)
            r->partial_cracks++;
        else
            r->joint_cracks++;
    }
    free(broken);
}

void crack_analyze(const crack_data *d, const crack_options *o, crack_summary *r)
{
    memset(r, 0, sizeof *r);
    r->peak = -1;
    r->onset_first_crack = r->onset_nonlinear = -1;
    r->onset_nonlinear_event = -1;
    r->density_gini = -1;
    r->box_width = d->g.box_width;
    r->box_height = d->g.box_height;
    for (size_t i = 0; i < d->ne; i++) {
        r->cracks++;
        r->tensile += d->mode[i] == MODE_TENSILE;
        r->shear += d->mode[i] == MODE_SHEAR;
        r->grain += d->mode[i] == MODE_GRAIN;
        if (r->peak < 0 || d->load_factor[i] > r->peak_load_factor) {
            r->peak = (long)i;
            r->peak_load_factor = d->load_factor[i];
            r->peak_event = d->event[i];
        }
    }
    /* load axis: the direction of the larger applied stress at the peak */
    r->load_axis = o->load_axis;
    if (r->load_axis == CRACK_AXIS_AUTO)
        r->load_axis = r->peak >= 0 && fabs(d->lateral_stress[r->peak]) >
                                           fabs(d->axial_stress[r->peak])
                           ? CRACK_AXIS_X
                           : CRACK_AXIS_Y;
    const double *strain = r->load_axis == CRACK_AXIS_X ? d->lateral_strain : d->axial_strain;
    if (d->ne && r->peak_load_factor > 0) {
        r->onset_first_crack = d->load_factor[0] / r->peak_load_factor;
        /* secant stiffness load / strain against its value at the first
         * event (the elastic stiffness: nothing has failed before it) */
        if (strain[0] > 0 && d->load_factor[0] > 0) {
            double s0 = d->load_factor[0] / strain[0];
            for (size_t i = 1; i < d->ne; i++)
                if (strain[i] > 0 && d->load_factor[i] / strain[i] < (1 - o->nonlinear_tol) * s0) {
                    r->onset_nonlinear = d->load_factor[i] / r->peak_load_factor;
                    r->onset_nonlinear_event = (long)d->event[i];
                    break;
                }
        }
    }
    crack_onset_measures(d, o->onset_fraction, r);
    /* fabric of crack planes and of all grain-grain interfaces */
    crack_fabric_of(d->angle, d->ne, &r->crack_fab);
    double *ia = xmalloc_array(d->b.n, sizeof *ia);
    size_t ni = crack_interface_angles(d, ia);
    crack_fabric_of(ia, ni, &r->interface_fab);
    r->interfaces = ni;
    free(ia);
    /* strain bins (Fig. 9b) */
    double lo = 0, hi = 0;
    for (size_t i = 0; i < d->ne; i++) {
        if (d->axial_strain[i] < lo)
            lo = d->axial_strain[i];
        if (d->axial_strain[i] > hi)
            hi = d->axial_strain[i];
    }
    r->strain_bin = o->strain_bin > 0 ? o->strain_bin : (hi - lo) / 20;
    /* density map: Gini coefficient of the cell counts */
    int nx = o->grid_nx;
    int ny = crack_grid_rows(nx, d->g.box_width, d->g.box_height);
    if (d->ne) {
        double *cnt = xcalloc((size_t)nx * (size_t)ny, sizeof *cnt);
        for (size_t i = 0; i < d->ne; i++) {
            long ix = crack_grid_cell(d->x[i], d->g.box_width, nx);
            long iy = crack_grid_cell(d->y[i], d->g.box_height, ny);
            cnt[iy * nx + ix] += 1;
        }
        r->density_gini = crack_gini(cnt, (size_t)nx * (size_t)ny);
        free(cnt);
    }
    /* shear band (Fig. 11) */
    double mean_r = 0;
    for (size_t k = 0; k < d->g.n; k++)
        mean_r += d->g.r[k];
    mean_r = d->g.n ? mean_r / (double)d->g.n : 0;
    r->band_width = o->band_width > 0 ? o->band_width
                    : mean_r > 0      ? 8 * mean_r /* 4 mean grain diameters */
                                      : d->g.box_width / 5;
    size_t first = o->band_from == CRACK_BAND_ALL || r->peak < 0 ? 0 : (size_t)r->peak + 1;
    if (d->ne > first) {
        r->band_ok = crack_band_search(d->x + first, d->y + first, d->ne - first,
                                       d->g.box_width, d->g.box_height, r->band_width,
                                       o->band_step, &r->band) == 0;
    } else {
        r->band.n_used = 0;
    }
    if (r->band_ok)
        r->band_angle = crack_acute_angle(r->band.direction,
                                          r->load_axis == CRACK_AXIS_X ? 0.0 : 90.0);
    crack_band_kinematics(d, o, first, r);
    if (d->b.joint)
        joint_cracks(d, r);
}

