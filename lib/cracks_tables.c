/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The output of the crack statistics (cracks.h): the --stats keys, the
 * --specimen-at list, and the TSV tables the figure scripts and specimen
 * plots read (curve, perm, counts, rose, fabric, density, band, bonds,
 * pores, conduits, specimen snapshots, summary), each written to a
 * temporary and renamed only when the whole run went well.  Part of the
 * crack-statistics module; the numbers come from crack_analyze (cracks.c,
 * cracks_band.c).  Columns are described in docs/MODEL-cracks.md. */
#include "cracks.h"

#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>

#include "cracks_internal.h"
#include "pore.h"
#include "tmpfiles.h"
#include "util.h"

/* Cap on strain bins, so a tiny --strain-bin cannot exhaust memory. */
#define MAX_STRAIN_BINS 1000000
/* Cap on --specimen-at entries. */
#define MAX_SPECIMEN_AT 64

static void put_double(FILE *f, const char *key, double v, int defined)
{
    if (defined)
        fprintf(f, "%s\t%.9g\n", key, v);
    else
        fprintf(f, "%s\t\n", key);
}

static void summary_emit(const crack_summary *r, FILE *f)
{
    fprintf(f, "cracks\t%zu\ntensile\t%zu\nshear\t%zu\ngrain\t%zu\n", r->cracks, r->tensile,
            r->shear, r->grain);
    put_double(f, "peak_load_factor", r->peak_load_factor, r->peak >= 0);
    fprintf(f, "peak_event\t%" PRId64 "\n", r->peak_event);
    put_double(f, "onset_first_crack", r->onset_first_crack, r->onset_first_crack >= 0);
    put_double(f, "onset_nonlinear", r->onset_nonlinear, r->onset_nonlinear >= 0);
    fprintf(f, "onset_nonlinear_event\t%ld\n", r->onset_nonlinear_event);
    put_double(f, "crack_anisotropy", r->crack_fab.eigen_ratio, r->crack_fab.eigen_ratio > 0);
    put_double(f, "crack_fabric_a", r->crack_fab.anisotropy, r->crack_fab.n > 0);
    put_double(f, "dominant_crack_angle", r->crack_fab.dominant, r->crack_fab.n > 0);
    fprintf(f, "interfaces\t%zu\n", r->interfaces);
    put_double(f, "interface_anisotropy", r->interface_fab.eigen_ratio,
               r->interface_fab.eigen_ratio > 0);
    put_double(f, "interface_fabric_a", r->interface_fab.anisotropy, r->interface_fab.n > 0);
    put_double(f, "dominant_interface_angle", r->interface_fab.dominant, r->interface_fab.n > 0);
    fprintf(f, "load_axis\t%s\n", r->load_axis == CRACK_AXIS_X ? "x" : "y");
    put_double(f, "band_width", r->band_width, 1);
    fprintf(f, "band_cracks\t%zu\n", r->band.n_used);
    put_double(f, "band_direction", r->band.direction, r->band_ok);
    put_double(f, "band_angle", r->band_angle, r->band_ok);
    put_double(f, "band_fraction", r->band.fraction, r->band_ok);
    put_double(f, "band_area_fraction", r->band.area_fraction, r->band_ok);
    put_double(f, "localization", r->band.localization, r->band_ok);
    put_double(f, "density_gini", r->density_gini, r->density_gini >= 0);
    put_double(f, "strain_bin", r->strain_bin, 1);
    put_double(f, "box_width", r->box_width, 1);
    put_double(f, "box_height", r->box_height, 1);
}

/* The onset measures beyond first crack and nonlinearity: in --stats
 * always, in summary.tsv only with crack_options.onset_tables. */
static void onset_emit(const crack_summary *r, FILE *f)
{
    put_double(f, "onset_fraction", r->onset_fraction, 1);
    fprintf(f, "bonds\t%zu\n", r->bonds);
    put_double(f, "onset_initiation", r->onset_initiation, r->onset_initiation >= 0);
    fprintf(f, "onset_initiation_event\t%ld\n", r->onset_initiation_event);
    put_double(f, "onset_damage", r->onset_damage, r->onset_damage >= 0);
    fprintf(f, "onset_damage_event\t%ld\n", r->onset_damage_event);
}

/* The band's kinematics (docs/MODEL-cracks.md): after every other key in
 * --stats and summary.tsv, so that the keys before stay as they were. */
static void band_emit(const crack_summary *r, FILE *f)
{
    static const char *const side[] = {"bottom", "left", "right", "top"};
    const crack_band_sig *s = &r->sig;
    const crack_band_cross *c = &r->cross;
    const crack_band_motion *m = &r->motion;
    int ok = r->band_ok, tested = s->p_value >= 0, mv = r->motion_frame_from >= 0;
    fprintf(f, "band_trials\t%zu\nband_trials_run\t%zu\nband_seed\t%lu\n", s->trials, s->sets,
            s->seed);
    put_double(f, "band_alpha", r->band_alpha, 1);
    put_double(f, "band_strip_max", (double)s->count, ok);
    put_double(f, "band_p_value", s->p_value, tested);
    put_double(f, "band_significant", s->p_value <= r->band_alpha, tested);
    put_double(f, "band_chord", c->chord, ok && c->ok);
    put_double(f, "band_coverage", c->coverage, ok && c->segments > 0);
    put_double(f, "band_crosses", c->crosses, ok && c->segments > 0);
    if (ok && c->ok)
        fprintf(f, "band_ends\t%s-%s\n", side[c->end_side[0]], side[c->end_side[1]]);
    else
        fprintf(f, "band_ends\t\n");
    fprintf(f, "band_motion_frame_from\t%ld\nband_motion_frame_to\t%ld\n", r->motion_frame_from,
            r->motion_frame_to);
    put_double(f, "band_side_from", m->side_in, mv);
    put_double(f, "band_side_to", m->side_out, mv);
    put_double(f, "band_side_grains_pos", (double)m->n_pos, mv);
    put_double(f, "band_side_grains_neg", (double)m->n_neg, mv);
    put_double(f, "band_slip", m->slip, m->ok);
    put_double(f, "band_opening", m->opening, m->ok);
    put_double(f, "band_slip_ratio", m->slip_ratio, m->ok && m->slip_ratio >= 0);
    fprintf(f, "band_class\t%s\n", r->band_class ? r->band_class : "none");
}

void crack_print_stats(FILE *f, const crack_summary *r)
{
    summary_emit(r, f);
    onset_emit(r, f);
    band_emit(r, f);
    if (r->flat_joint) /* --model flat-joint only: the keys of the others unchanged */
        fprintf(f, "joints\t%zu\npartial_cracks\t%zu\njoint_cracks\t%zu\n", r->joints,
                r->partial_cracks, r->joint_cracks);
    if (f == dem_stats_stream())
        dem_stats_flush();
}

/* First event row at or before the peak with load_rel >= frac, or after
 * the peak with load_rel <= frac. */
static long event_at_fraction(const crack_data *d, const crack_summary *r, double frac, int post)
{
    if (r->peak < 0)
        return -1;
    size_t from = post ? (size_t)r->peak + 1 : 0, to = post ? d->ne : (size_t)r->peak + 1;
    for (size_t i = from; i < to; i++) {
        double rel = d->load_factor[i] / r->peak_load_factor;
        if (post ? rel <= frac : rel >= frac)
            return (long)i;
    }
    return -1;
}

dem_status crack_parse_events(const crack_data *d, const crack_summary *r, const char *list,
                              int64_t **events, char ***tokens, size_t *count, char *err,
                              size_t errlen)
{
    *events = NULL;
    *tokens = NULL;
    *count = 0;
    if (!list || !*list)
        return DEM_OK;
    char *buf = xstrdup(list), *save = NULL;
    int64_t *ev = xcalloc(MAX_SPECIMEN_AT, sizeof *ev);
    char **tok = xcalloc(MAX_SPECIMEN_AT, sizeof *tok);
    int n = 0;
    for (char *t = strtok_r(buf, ",", &save); t; t = strtok_r(NULL, ",", &save)) {
        if (n == MAX_SPECIMEN_AT) {
            snprintf(err, errlen, "--specimen-at: more than %d entries", MAX_SPECIMEN_AT);
            goto fail;
        }
        long row = -2;
        if (strcmp(t, "peak") == 0) {
            row = r->peak;
        } else if (strcmp(t, "last") == 0) {
            row = (long)d->ne - 1;
        } else if (strncmp(t, "pre:", 4) == 0 || strncmp(t, "post:", 5) == 0) {
            int post = t[1] == 'o';
            const char *v = t + (post ? 5 : 4);
            double frac = 0; /* the number rule (dem_parse_double, docs/FORMAT.md) */
            if (dem_parse_double(v, DEM_NUL, &frac) != DEM_NUM_OK || !(frac > 0 && frac <= 1)) {
                snprintf(err, errlen, "--specimen-at: '%s': fraction of the peak must be in (0, 1]",
                         t);
                goto fail;
            }
            row = event_at_fraction(d, r, frac, post);
            if (row < 0) {
                snprintf(err, errlen, "--specimen-at: '%s': no %s-peak event with load %s %g of "
                         "the peak", t, post ? "post" : "pre", post ? "<=" : ">=", frac);
                goto fail;
            }
        } else {
            long long e = 0;
            if (dem_parse_int(t, DEM_NUL, &e) != DEM_NUM_OK) {
                snprintf(err, errlen, "--specimen-at: '%s' is not an event number, peak, last, "
                         "pre:F or post:F", t);
                goto fail;
            }
            if (e == 0) {
                ev[n] = 0;
                tok[n++] = xstrdup(t);
                continue;
            }
            row = crack_event_row(d, e);
            if (row < 0) {
                snprintf(err, errlen, "--specimen-at: event %lld is not in the events section", e);
                goto fail;
            }
        }
        ev[n] = row < 0 ? 0 : d->event[row]; /* no events: the undeformed state */
        tok[n++] = xstrdup(t);
    }
    free(buf);
    *events = ev;
    *tokens = tok;
    *count = (size_t)n;
    return DEM_OK;
fail:
    for (int k = 0; k < n; k++)
        free(tok[k]);
    free(tok);
    free(ev);
    free(buf);
    return DEM_EUSAGE;
}

/* Each table is written to NAME.tmp, registered (lib/tmpfiles.h), and
 * renamed to NAME by crack_commit_tables only once the whole run went well
 * (stdout's close included), so a crack-stats that fails, dies or is
 * interrupted leaves no table that looks finished and no .tmp (curve.tsv,
 * the make target, is written and renamed last). */
typedef struct {
    FILE *f;
    char path[4096], tmp[4100];
} tsv;

static int tsv_open(tsv *t, const char *dir, const char *name, char *err, size_t errlen)
{
    snprintf(t->path, sizeof t->path, "%s/%s", dir, name);
    snprintf(t->tmp, sizeof t->tmp, "%s.tmp", t->path);
    /* registered before it exists, so that a signal between the two
     * cannot leave the .tmp behind */
    if (tmpfiles_add(t->tmp, t->path, err, errlen) != 0)
        return -1;
    t->f = fopen(t->tmp, "w");
    if (!t->f) {
        snprintf(err, errlen, "cannot write %s: %s", t->path, strerror(errno));
        tmpfiles_drop(t->tmp);
        return -1;
    }
    return 0;
}

static int tsv_close(tsv *t, char *err, size_t errlen)
{
    int bad = ferror(t->f);
    if (fclose(t->f) != 0 || bad) {
        snprintf(err, errlen, "error writing %s: %s", t->path, strerror(errno ? errno : EIO));
        tmpfiles_drop(t->tmp);
        return -1;
    }
    return 0; /* renamed by crack_commit_tables */
}

/* A table given up half-written (another write failed first). */
static void tsv_abandon(tsv *t)
{
    fclose(t->f);
    tmpfiles_drop(t->tmp);
}

/* A table cell: a number, or an empty field when undefined. */
static void cell(FILE *f, double v, int defined, int last)
{
    if (defined)
        fprintf(f, "%.9g", v);
    fputc(last ? '\n' : '\t', f);
}

/* Endpoint of a bond's far side: grain b's centre or the wall point. */
static void bond_far_point(const crack_data *d, size_t k, double *px, double *py)
{
    size_t a = (size_t)d->b.a[k];
    int64_t b = d->b.b[k];
    *px = d->g.x[a];
    *py = d->g.y[a];
    switch (b) {
    case WALL_BOTTOM: *py = 0; break;
    case WALL_TOP: *py = d->g.box_height; break;
    case WALL_LEFT: *px = 0; break;
    case WALL_RIGHT: *px = d->g.box_width; break;
    default:
        *px = d->g.x[b];
        *py = d->g.y[b];
    }
}

static void wall_point(const crack_data *d, int64_t wall, double x, double y, double *px,
                       double *py)
{
    *px = x;
    *py = y;
    switch (wall) {
    case WALL_BOTTOM: *py = 0; break;
    case WALL_TOP: *py = d->g.box_height; break;
    case WALL_LEFT: *px = 0; break;
    default: *px = d->g.box_width; break;
    }
}

static int write_curve(const crack_data *d, const crack_summary *r, int onset, const char *dir,
                       char *err, size_t errlen)
{
    tsv t;
    if (tsv_open(&t, dir, "curve.tsv", err, errlen) != 0)
        return -1;
    FILE *f = t.f;
    fprintf(f, "event\tload_factor\tload_rel\taxial_stress\tlateral_stress\taxial_strain\t"
               "lateral_strain\tvolumetric_strain\tkyy_rel\tkxx_rel\tk_frame\tmode\tcracks\t"
               "tensile\tshear\tgrain%s\n", onset ? "\tcrack_fraction" : "");
    size_t cum[4] = {0, 0, 0, 0};
    for (size_t i = 0; i <= d->ne; i++) {
        int64_t e = i ? d->event[i - 1] : 0;
        long fr = crack_frame_for_event(d, e, 1);
        long pr = fr >= 0 ? d->frame_perm[fr] : -1;
        fprintf(f, "%" PRId64 "\t", e);
        if (i) {
            size_t j = i - 1;
            cum[d->mode[j]]++;
            cell(f, d->load_factor[j], 1, 0);
            cell(f, d->load_factor[j] / r->peak_load_factor, r->peak_load_factor > 0, 0);
            cell(f, d->axial_stress[j], 1, 0);
            cell(f, d->lateral_stress[j], 1, 0);
            cell(f, d->axial_strain[j], 1, 0);
            cell(f, d->lateral_strain[j], 1, 0);
            cell(f, d->volumetric_strain[j], 1, 0);
        } else {
            fprintf(f, "0\t0\t0\t0\t0\t0\t0\t");
        }
        cell(f, pr >= 0 ? d->kyy_rel[pr] : 0, pr >= 0, 0);
        cell(f, pr >= 0 ? d->kxx_rel[pr] : 0, pr >= 0, 0);
        fprintf(f, "%" PRId64 "\t%s\t%zu\t%zu\t%zu\t%zu", pr >= 0 ? d->frame_id[fr] : -1,
                bond_mode_name(i ? d->mode[i - 1] : 0), cum[1] + cum[2] + cum[3], cum[1], cum[2],
                cum[3]);
        if (onset) /* cracks so far over the bonds: the crack initiation measure */
            fprintf(f, "\t%.9g", r->bonds ? (double)(cum[1] + cum[2] + cum[3]) / (double)r->bonds
                                           : 0.0);
        fputc('\n', f);
    }
    return tsv_close(&t, err, errlen);
}

static int write_perm(const crack_data *d, const crack_summary *r, const char *dir, char *err,
                      size_t errlen)
{
    tsv t;
    if (tsv_open(&t, dir, "perm.tsv", err, errlen) != 0)
        return -1;
    FILE *f = t.f;
    fprintf(f, "frame\tevent\tload_factor\tload_rel\taxial_strain\tkyy\tkxx\tkyy_rel\tkxx_rel\t"
               "post_peak\n");
    int64_t peak_event = r->peak >= 0 ? d->event[r->peak] : 0;
    for (size_t k = 0; k < d->nf && d->has_perm; k++) {
        long p = d->frame_perm[k];
        if (p < 0)
            continue;
        fprintf(f, "%" PRId64 "\t%" PRId64 "\t", d->frame_id[k], d->frame_event[k]);
        cell(f, d->frame_load[k], 1, 0);
        cell(f, d->frame_load[k] / r->peak_load_factor, r->peak_load_factor > 0, 0);
        cell(f, d->frame_strain[k], 1, 0);
        cell(f, d->kyy[p], 1, 0);
        cell(f, d->kxx[p], 1, 0);
        cell(f, d->kyy_rel[p], 1, 0);
        cell(f, d->kxx_rel[p], 1, 0);
        fprintf(f, "%d\n", r->peak >= 0 && d->frame_event[k] > peak_event);
    }
    return tsv_close(&t, err, errlen);
}

static int write_counts(const crack_data *d, const crack_summary *r, const char *dir,
                        size_t nbin, double lo, char *err, size_t errlen)
{
    tsv t;
    if (tsv_open(&t, dir, "counts.tsv", err, errlen) != 0)
        return -1;
    FILE *f = t.f;
    fprintf(f, "bin\tstrain_lo\tstrain_hi\tstrain_mid\ttensile\tshear\tgrain\ttotal\tcumulative\n");
    size_t *c = xcalloc(nbin * 4 + 4, sizeof *c);
    double w = r->strain_bin;
    for (size_t i = 0; i < d->ne; i++) {
        long k = w > 0 ? (long)floor((d->axial_strain[i] - lo) / w) : 0;
        k = k < 0 ? 0 : k >= (long)nbin ? (long)nbin - 1 : k;
        c[4 * k + (size_t)d->mode[i]]++;
    }
    size_t cum = 0;
    for (size_t k = 0; k < nbin && d->ne; k++) {
        size_t tot = c[4 * k + 1] + c[4 * k + 2] + c[4 * k + 3];
        cum += tot;
        fprintf(f, "%zu\t%.9g\t%.9g\t%.9g\t%zu\t%zu\t%zu\t%zu\t%zu\n", k, lo + (double)k * w,
                lo + (double)(k + 1) * w, lo + ((double)k + 0.5) * w, c[4 * k + 1], c[4 * k + 2],
                c[4 * k + 3], tot, cum);
    }
    free(c);
    return tsv_close(&t, err, errlen);
}

static int write_rose(const crack_data *d, const crack_options *o, const crack_summary *r,
                      const char *dir, char *err, size_t errlen)
{
    size_t nbin = (size_t)lround(180.0 / o->angle_bin);
    size_t n = d->ne;
    size_t *all = xcalloc(nbin, sizeof *all), *sub[5], *itf = xcalloc(nbin, sizeof *itf);
    double *a = xmalloc((n + d->b.n + 1) * sizeof *a);
    crack_angle_histogram(d->angle, n, nbin, all);
    /* by mode, then pre-peak and post-peak */
    for (int s = 0; s < 5; s++) {
        size_t m = 0;
        for (size_t i = 0; i < n; i++) {
            int take = s < 3 ? d->mode[i] == s + 1
                       : s == 3 ? (long)i <= r->peak
                                : (long)i > r->peak;
            if (take)
                a[m++] = d->angle[i];
        }
        sub[s] = xcalloc(nbin, sizeof *sub[s]);
        crack_angle_histogram(a, m, nbin, sub[s]);
    }
    size_t m = crack_interface_angles(d, a);
    crack_angle_histogram(a, m, nbin, itf);
    free(a);
    tsv t;
    int rc = tsv_open(&t, dir, "rose.tsv", err, errlen);
    if (rc == 0) {
        FILE *f = t.f;
        fprintf(f, "bin\tangle_lo\tangle_hi\tangle_mid\tcracks\tcracks_err\tcracks_frac\t"
                   "cracks_frac_err\ttensile\tshear\tgrain\tprepeak\tpostpeak\tinterfaces\t"
                   "interfaces_err\tinterfaces_frac\tinterfaces_frac_err\n");
        double w = 180.0 / (double)nbin, nc = (double)n, ni = (double)m;
        for (size_t k = 0; k < nbin; k++) {
            fprintf(f, "%zu\t%.9g\t%.9g\t%.9g\t%zu\t", k, k * w, (k + 1) * w, (k + 0.5) * w, all[k]);
            cell(f, sqrt((double)all[k]), 1, 0);
            cell(f, all[k] / nc, n > 0, 0);
            cell(f, sqrt((double)all[k]) / nc, n > 0, 0);
            fprintf(f, "%zu\t%zu\t%zu\t%zu\t%zu\t%zu\t", sub[0][k], sub[1][k], sub[2][k],
                    sub[3][k], sub[4][k], itf[k]);
            cell(f, sqrt((double)itf[k]), 1, 0);
            cell(f, itf[k] / ni, m > 0, 0);
            cell(f, sqrt((double)itf[k]) / ni, m > 0, 1);
        }
        rc = tsv_close(&t, err, errlen);
    }
    for (int s = 0; s < 5; s++)
        free(sub[s]);
    free(all);
    free(itf);
    return rc;
}

static void fabric_row(FILE *f, const char *name, const crack_fabric *fb)
{
    fprintf(f, "%s\t%zu\t", name, fb->n);
    int ok = fb->n > 0;
    cell(f, fb->nxx, ok, 0);
    cell(f, fb->nyy, ok, 0);
    cell(f, fb->nxy, ok, 0);
    cell(f, fb->lambda_max, ok, 0);
    cell(f, fb->lambda_min, ok, 0);
    cell(f, fb->anisotropy, ok, 0);
    cell(f, fb->eigen_ratio, fb->eigen_ratio > 0, 0);
    cell(f, fb->dominant, ok, 1);
}

static int write_fabric(const crack_data *d, const crack_summary *r, const char *dir, char *err,
                        size_t errlen)
{
    tsv t;
    if (tsv_open(&t, dir, "fabric.tsv", err, errlen) != 0)
        return -1;
    FILE *f = t.f;
    fprintf(f, "set\tn\tn_xx\tn_yy\tn_xy\tlambda_max\tlambda_min\tanisotropy\teigen_ratio\t"
               "dominant_angle\n");
    fabric_row(f, "cracks", &r->crack_fab);
    double *a = xmalloc((d->ne + 1) * sizeof *a);
    static const char *const names[] = {"tensile", "shear", "grain", "prepeak", "postpeak"};
    for (int s = 0; s < 5; s++) {
        size_t m = 0;
        for (size_t i = 0; i < d->ne; i++) {
            int take = s < 3 ? d->mode[i] == s + 1
                       : s == 3 ? (long)i <= r->peak
                                : (long)i > r->peak;
            if (take)
                a[m++] = d->angle[i];
        }
        crack_fabric fb;
        crack_fabric_of(a, m, &fb);
        fabric_row(f, names[s], &fb);
    }
    free(a);
    fabric_row(f, "interfaces", &r->interface_fab);
    return tsv_close(&t, err, errlen);
}

static int write_density(const crack_data *d, const crack_options *o, const crack_summary *r,
                         const char *dir, char *err, size_t errlen)
{
    int nx = o->grid_nx;
    int ny = crack_grid_rows(nx, d->g.box_width, d->g.box_height);
    size_t nc = (size_t)nx * (size_t)ny;
    size_t *all = xcalloc(nc, sizeof *all), *post = xcalloc(nc, sizeof *post);
    for (size_t i = 0; i < d->ne; i++) {
        long ix = crack_grid_cell(d->x[i], d->g.box_width, nx);
        long iy = crack_grid_cell(d->y[i], d->g.box_height, ny);
        all[iy * nx + ix]++;
        post[iy * nx + ix] += (long)i > r->peak;
    }
    tsv t;
    int rc = tsv_open(&t, dir, "density.tsv", err, errlen);
    if (rc == 0) {
        double dx = d->g.box_width / nx, dy = d->g.box_height / ny;
        fprintf(t.f, "ix\tiy\tx_lo\tx_hi\ty_lo\ty_hi\tx\ty\tcracks\tpostpeak\tdensity\n");
        for (int iy = 0; iy < ny; iy++)
            for (int ix = 0; ix < nx; ix++) {
                size_t k = (size_t)iy * (size_t)nx + (size_t)ix;
                fprintf(t.f, "%d\t%d\t%.9g\t%.9g\t%.9g\t%.9g\t%.9g\t%.9g\t%zu\t%zu\t%.9g\n", ix,
                        iy, ix * dx, (ix + 1) * dx, iy * dy, (iy + 1) * dy, (ix + 0.5) * dx,
                        (iy + 0.5) * dy, all[k], post[k], all[k] / (dx * dy));
            }
        rc = tsv_close(&t, err, errlen);
    }
    free(all);
    free(post);
    return rc;
}

static int write_band(const crack_data *d, const crack_summary *r, const char *dir, char *err,
                      size_t errlen)
{
    tsv t;
    if (tsv_open(&t, dir, "band.tsv", err, errlen) != 0)
        return -1;
    fprintf(t.f, "line\tx0\ty0\tdx\tdy\n");
    static const char *const names[] = {"centre", "edge_low", "edge_high"};
    for (int k = 0; k < 3 && r->band_ok; k++) {
        double off = r->band.offset + (k == 0 ? 0 : k == 1 ? -0.5 : 0.5) * r->band_width, p[2][2];
        if (crack_clip_line(d->g.box_width, d->g.box_height, r->band.direction, off, p) != 0)
            continue;
        fprintf(t.f, "%s\t%.9g\t%.9g\t%.9g\t%.9g\n", names[k], p[0][0], p[0][1],
                p[1][0] - p[0][0], p[1][1] - p[0][1]);
    }
    return tsv_close(&t, err, errlen);
}

static int write_bonds(const crack_data *d, const char *dir, char *err, size_t errlen)
{
    tsv t;
    if (tsv_open(&t, dir, "bonds.tsv", err, errlen) != 0)
        return -1;
    const int64_t *ev = d->bond_failed_event;
    const int *mode = d->bond_failed_mode;
    fprintf(t.f, "id\ta\tb\tkind\tx0\ty0\tdx\tdy\twidth\tlength\tgap\tinterface_angle\t"
                 "failed_event\tfailed_mode\n");
    for (size_t k = 0; k < d->b.n; k++) {
        size_t a = (size_t)d->b.a[k];
        double px, py;
        bond_far_point(d, k, &px, &py);
        double dx = px - d->g.x[a], dy = py - d->g.y[a];
        fprintf(t.f, "%zu\t%" PRId64 "\t%" PRId64 "\t%s\t%.9g\t%.9g\t%.9g\t%.9g\t%.9g\t%.9g\t%.9g\t"
                     "%.9g\t%" PRId64 "\t%s\n",
                k, d->b.a[k], d->b.b[k], d->b.b[k] >= 0 ? "grain" : "wall", d->g.x[a], d->g.y[a],
                dx, dy, d->b.width[k], d->b.length[k], d->b.gap[k],
                crack_wrap180(atan2(dy, dx) / DEG + 90), ev[k], bond_mode_name(mode[k]));
    }
    return tsv_close(&t, err, errlen);
}

static int write_pore_tables(const crack_data *d, const char *dir, char *err, size_t errlen)
{
    tsv t;
    if (tsv_open(&t, dir, "pores.tsv", err, errlen) != 0)
        return -1;
    fprintf(t.f, "id\tx\ty\tarea\n");
    for (size_t k = 0; k < d->npore; k++)
        fprintf(t.f, "%zu\t%.9g\t%.9g\t%.9g\n", k, d->pore_x[k], d->pore_y[k], d->pore_area[k]);
    if (tsv_close(&t, err, errlen) != 0 || tsv_open(&t, dir, "conduits.tsv", err, errlen) != 0)
        return -1;
    fprintf(t.f, "id\tbond\tpore_a\tpore_b\tkind\tx0\ty0\tdx\tdy\tradius\tlength\tconductance\n");
    for (size_t k = 0; k < d->ncond; k++) {
        size_t a = (size_t)d->cond_a[k];
        int64_t b = d->cond_b[k];
        double px, py;
        if (b >= 0) {
            px = d->pore_x[b];
            py = d->pore_y[b];
        } else {
            wall_point(d, b, d->pore_x[a], d->pore_y[a], &px, &py);
        }
        double r = d->cond_radius[k], l = d->cond_length[k];
        fprintf(t.f, "%zu\t%" PRId64 "\t%zu\t%" PRId64 "\t%s\t%.9g\t%.9g\t%.9g\t%.9g\t%.9g\t%.9g\t"
                     "%.9g\n",
                k, d->cond_bond[k], a, b, b >= 0 ? "internal" : "boundary", d->pore_x[a],
                d->pore_y[a], px - d->pore_x[a], py - d->pore_y[a], r, l,
                pore_conductance(r, l) /* Eq. 4: pi r^4 / (8 mu l), the flow's */);
    }
    return tsv_close(&t, err, errlen);
}

static int write_specimen(const crack_data *d, const crack_summary *r, const char *dir,
                          const int64_t *at, char *const *tokens, size_t nat, char *err,
                          size_t errlen)
{
    tsv idx;
    if (tsv_open(&idx, dir, "specimen_index.tsv", err, errlen) != 0)
        return -1;
    fprintf(idx.f, "name\tevent\tframe\tload_rel\taxial_strain\tcracks\tgrains_file\tcracks_file\n");
    for (size_t s = 0; s < nat; s++) {
        int64_t e = at[s];
        long row = e ? crack_event_row(d, e) : -1;
        long fr = crack_frame_for_event(d, e, 0);
        if (fr >= 0 && !d->has_disp)
            fr = -1;
        char gname[64], cname[64];
        snprintf(gname, sizeof gname, "grains_at_%" PRId64 ".tsv", e);
        snprintf(cname, sizeof cname, "cracks_at_%" PRId64 ".tsv", e);
        fprintf(idx.f, "%s\t%" PRId64 "\t%" PRId64 "\t", tokens[s], e,
                fr >= 0 ? d->frame_id[fr] : -1);
        cell(idx.f, row >= 0 ? d->load_factor[row] / r->peak_load_factor : 0,
             row < 0 || r->peak_load_factor > 0, 0);
        cell(idx.f, row >= 0 ? d->axial_strain[row] : 0, 1, 0);
        fprintf(idx.f, "%ld\t%s\t%s\n", row + 1, gname, cname);
        /* grains: broken when fractured at or before e */
        tsv t;
        if (tsv_open(&t, dir, gname, err, errlen) != 0)
            goto fail;
        char *broken = xcalloc(d->g.n + 1, 1);
        for (long i = 0; i <= row; i++)
            if (d->mode[i] == MODE_GRAIN)
                broken[d->element[i]] = 1;
        fprintf(t.f, "id\tx\ty\tr\tux\tuy\trot\tbroken\n");
        for (size_t k = 0; k < d->g.n; k++) {
            size_t c = fr >= 0 ? (size_t)fr * d->g.n + k : 0;
            fprintf(t.f, "%zu\t%.9g\t%.9g\t%.9g\t%.9g\t%.9g\t%.9g\t%d\n", k, d->g.x[k], d->g.y[k],
                    d->g.r[k], fr >= 0 ? d->ux[c] : 0, fr >= 0 ? d->uy[c] : 0,
                    fr >= 0 ? d->rot[c] : 0, broken[k]);
        }
        free(broken);
        if (tsv_close(&t, err, errlen) != 0 || tsv_open(&t, dir, cname, err, errlen) != 0)
            goto fail;
        /* cracks up to e: a segment along the crack plane, as long as the
         * bond width (bond cracks) or the grain diameter (grain fracture) */
        fprintf(t.f, "event\tmode\tmode_name\telement\tx\ty\tangle\tlength\tx0\ty0\tdx\tdy\t"
                     "post_peak\n");
        for (long i = 0; i <= row; i++) {
            double len = d->mode[i] == MODE_GRAIN ? 2 * d->g.r[d->element[i]]
                                                   : d->b.width[d->element[i]];
            double ux = cos(d->angle[i] * DEG) * len, uy = sin(d->angle[i] * DEG) * len;
            fprintf(t.f, "%" PRId64 "\t%d\t%s\t%" PRId64 "\t%.9g\t%.9g\t%.9g\t%.9g\t%.9g\t%.9g\t"
                         "%.9g\t%.9g\t%d\n",
                    d->event[i], d->mode[i], bond_mode_name(d->mode[i]), d->element[i], d->x[i],
                    d->y[i], d->angle[i], len, d->x[i] - 0.5 * ux, d->y[i] - 0.5 * uy, ux, uy,
                    i > r->peak);
        }
        if (tsv_close(&t, err, errlen) != 0)
            goto fail;
    }
    return tsv_close(&idx, err, errlen);
fail:
    tsv_abandon(&idx);
    return -1;
}

static int write_summary(const crack_summary *r, int onset, const char *dir, char *err,
                         size_t errlen)
{
    tsv t;
    if (tsv_open(&t, dir, "summary.tsv", err, errlen) != 0)
        return -1;
    fprintf(t.f, "key\tvalue\n");
    summary_emit(r, t.f);
    if (onset)
        onset_emit(r, t.f);
    band_emit(r, t.f);
    return tsv_close(&t, err, errlen);
}

dem_status crack_write_tables(const crack_data *d, const crack_options *o, const crack_summary *r,
                              const char *dir, const int64_t *at, char *const *tokens, size_t nat,
                              char *err, size_t errlen)
{
    /* check sizes before writing anything */
    double lo = 0, hi = 0;
    for (size_t i = 0; i < d->ne; i++) {
        lo = d->axial_strain[i] < lo ? d->axial_strain[i] : lo;
        hi = d->axial_strain[i] > hi ? d->axial_strain[i] : hi;
    }
    double nb = r->strain_bin > 0 ? ceil((hi - lo) / r->strain_bin) : 1;
    if (!(nb >= 1)) /* also NaN: an infinite strain range over an infinite bin */
        nb = 1;
    if (nb > MAX_STRAIN_BINS) {
        snprintf(err, errlen, "bad value for --strain-bin: %g gives %.3g intervals over the "
                 "strain range %g (at most %d)", r->strain_bin, nb, hi - lo, MAX_STRAIN_BINS);
        return DEM_EUSAGE;
    }
    if (mkdir(dir, 0777) != 0 && errno != EEXIST) {
        snprintf(err, errlen, "cannot create folder %s: %s", dir, strerror(errno));
        return DEM_EDATA;
    }
    /* curve.tsv last: it is the experiment's make target, so it exists only
     * when every other table is complete */
    if (write_perm(d, r, dir, err, errlen) != 0 ||
        write_counts(d, r, dir, (size_t)nb, lo, err, errlen) != 0 ||
        write_rose(d, o, r, dir, err, errlen) != 0 || write_fabric(d, r, dir, err, errlen) != 0 ||
        write_density(d, o, r, dir, err, errlen) != 0 || write_band(d, r, dir, err, errlen) != 0 ||
        write_bonds(d, dir, err, errlen) != 0 || write_pore_tables(d, dir, err, errlen) != 0 ||
        write_specimen(d, r, dir, at, tokens, nat, err, errlen) != 0 ||
        write_summary(r, o->onset_tables, dir, err, errlen) != 0 ||
        write_curve(d, r, o->onset_tables, dir, err, errlen) != 0)
        return DEM_EDATA;
    return DEM_OK;
}

dem_status crack_commit_tables(char *err, size_t errlen)
{
    return tmpfiles_commit(err, errlen);
}

