/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The calibrate tool's body (calibrate.h; a module like those of modules.h): the rock file or the material file,
 * the calibration or the standard tests (lib/calibrate_search.c, whose specimens
 * run the pack, cement, assemble, load-step and flow modules), the tables
 * of --out, the material file, the rock file of --rock-out, the range
 * warnings and the summary.  Every file is written under a registered
 * temporary (tmpfiles.h) and renamed with the others once the whole run
 * (stdout's close included) succeeded.  calibrate's main() runs it. */
#include "calibrate.h"
#include "modules.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "material.h"
#include "tmpfiles.h"
#include "tool.h"

/* DIR/name (dir NULL: name) written under its name + .tmp and registered
 * (tmpfiles.h): renamed together by tmpfiles_commit once the whole run
 * succeeded, removed on a failure, SIGINT or SIGTERM.  NULL with the
 * message on a failure. */
static FILE *open_table(const char *dir, const char *name, char *tmp, size_t len, char *err,
                        size_t errlen, dem_status *st)
{
    char final[4096];
    if ((size_t)snprintf(final, sizeof final, "%s%s%s", dir ? dir : "", dir ? "/" : "", name) >=
            sizeof final ||
        (size_t)snprintf(tmp, len, "%.4090s.tmp", final) >= len) {
        *st = dem_fail(err, errlen, DEM_EUSAGE, "%s%s%s: the path is too long", dir ? dir : "",
                       dir ? "/" : "", name);
        return NULL;
    }
    /* registered before it exists: a signal between the two would
     * otherwise leave the .tmp behind (t_calibrate_out's SIGTERM, seen) */
    if ((*st = tmpfiles_add(tmp, final, err, errlen)) != DEM_OK)
        return NULL;
    FILE *f = fopen(tmp, "w");
    if (!f)
        *st = dem_fail(err, errlen, DEM_EDATA, "cannot write %s: %s", tmp, strerror(errno));
    return f;
}

static dem_status finish_table(FILE *f, const char *tmp, char *err, size_t errlen)
{
    if (ferror(f) | (fclose(f) != 0))
        return dem_fail(err, errlen, DEM_EDATA, "error writing %s: %s", tmp,
                        strerror(errno ? errno : EIO));
    return DEM_OK;
}

/* --out DIR: made when missing (with its parents, as mkdir -p). */
static dem_status make_folder(const char *dir, char *err, size_t errlen)
{
    char path[4096];
    snprintf(path, sizeof path, "%s", dir);
    for (char *p = path + 1;; p++)
        if (*p == '/' || !*p) {
            char c = *p;
            *p = 0;
            if (mkdir(path, 0777) != 0 && errno != EEXIST)
                return dem_fail(err, errlen, DEM_EDATA, "--out %s: cannot make %s: %s", dir,
                                path, strerror(errno));
            if (!(*p = c))
                break;
        }
    struct stat sb;
    if (stat(dir, &sb) != 0 || !S_ISDIR(sb.st_mode))
        return dem_fail(err, errlen, DEM_EDATA, "--out %s: not a folder", dir);
    return DEM_OK;
}

/* One table or file: opened under its temporary, written by write(f,
 * rock, res), finished. */
typedef void table_writer(FILE *f, const rock_file *rock, const cal_result *res);
static dem_status write_table(const char *dir, const char *name, table_writer *write,
                              const rock_file *rock, const cal_result *res, char *err,
                              size_t errlen)
{
    char tmp[4200];
    dem_status st;
    FILE *f = open_table(dir, name, tmp, sizeof tmp, err, errlen, &st);
    if (!f)
        return st;
    write(f, rock, res);
    return finish_table(f, tmp, err, errlen);
}

static void seeds_table(FILE *f, const rock_file *r, const cal_result *res)
{
    cal_write_seeds(f, r, res);
}
static void k_pressure_table(FILE *f, const rock_file *r, const cal_result *res)
{
    (void)r;
    cal_write_k_pressure(f, res);
}
static void confined_table(FILE *f, const rock_file *r, const cal_result *res)
{
    (void)r;
    cal_write_confined(f, res);
}
static void achieved_table(FILE *f, const rock_file *r, const cal_result *res)
{
    cal_write_achieved(f, r, res);
}
static void rock_out(FILE *f, const rock_file *r, const cal_result *res)
{
    (void)r;
    cal_write_rock(f, res, "predicted");
}

/* The tables of --out that follow the run: seeds, k-pressure, confined, achieved. */
static dem_status write_tables(const char *out_dir, const rock_file *rock, const cal_result *res,
                               char *err, size_t errlen)
{
    dem_status st;
    if ((st = write_table(out_dir, "seeds.tsv", seeds_table, rock, res, err, errlen)) !=
            DEM_OK ||
        (st = write_table(out_dir, "k-pressure.tsv", k_pressure_table, rock, res, err,
                          errlen)) != DEM_OK ||
        (st = write_table(out_dir, "confined.tsv", confined_table, rock, res, err, errlen)) !=
            DEM_OK)
        return st;
    return rock ? write_table(out_dir, "achieved.tsv", achieved_table, rock, res, err, errlen)
                : DEM_OK;
}

/* --material and --rock-out: each written under a registered temporary
 * (removed on a signal), renamed when complete. */
static dem_status write_files(const calibrate_request *rq, const rock_file *rock,
                              const cal_result *res, char *err, size_t errlen)
{
    dem_status st = DEM_OK;
    if (rq->material_out) {
        char tmp[4200], comment[1024];
        FILE *f = open_table(NULL, rq->material_out, tmp, sizeof tmp, err, errlen, &st);
        if (!f)
            return st;
        cal_friction_counts n = cal_count_friction(res);
        char left[80] = "";
        if (n.left_out)
            snprintf(left, sizeof left, " (%d more left out: no load-bearing path)", n.left_out);
        snprintf(comment, sizeof comment,
                 "calibrated by calibrate to %s (rock %s): misfit %.4g over %d targets, %d "
                 "seeds%s of %ld grains, %ld specimen runs",
                 rq->rock_path, rock->name, res->misfit, res->ntarget, n.used, left,
                 rq->co.grains, res->runs);
        if (material_write(f, &res->mat, comment) != 0) {
            fclose(f);
            return dem_fail(err, errlen, DEM_EDATA, "error writing %s: %s", tmp,
                            strerror(errno ? errno : EIO));
        }
        if ((st = finish_table(f, tmp, err, errlen)) != DEM_OK)
            return st;
    }
    if (rq->rock_out)
        st = write_table(NULL, rq->rock_out, rock_out, rock, res, err, errlen);
    return st;
}

/* The run: --predict's standard tests or the calibration to the rock
 * file, with their curves (and the search) into --out. */
static dem_status run(const calibrate_request *rq, rock_file **rock, cal_result *res,
                      char *err, size_t errlen)
{
    char tmp_c[4200] = "", tmp_s[4200] = "";
    FILE *curves = NULL, *search = NULL;
    dem_status st = DEM_OK;
    if (rq->predict) {
        material_params mp;
        if (material_read(rq->predict, &mp, err, errlen) != DEM_OK)
            return DEM_EDATA;
        /* the model the material was calibrated for (its model line) */
        cal_options co = rq->co;
        if (mp.model >= 0 && rq->model_given && co.model != mp.model)
            return dem_fail(err, errlen, DEM_EUSAGE,
                            "--model %s: the material file %s:%ld is calibrated for model %s "
                            "(leave out --model, or give --model %s)",
                            bond_model_name(co.model), rq->predict, mp.model_line,
                            bond_model_name(mp.model), bond_model_name(mp.model));
        if (mp.model >= 0)
            co.model = mp.model;
        if (rq->out_dir &&
            !(curves = open_table(rq->out_dir, "curves.tsv", tmp_c, sizeof tmp_c, err, errlen,
                                  &st)))
            return st;
        st = cal_predict(&mp, &co, res, curves, err, errlen);
    } else {
        *rock = xcalloc(1, sizeof **rock);
        if (rock_read(rq->rock_path, *rock, err, errlen) != DEM_OK)
            return DEM_EDATA;
        if (rq->out_dir &&
            (!(curves = open_table(rq->out_dir, "curves.tsv", tmp_c, sizeof tmp_c, err, errlen,
                                   &st)) ||
             !(search = open_table(rq->out_dir, "search.tsv", tmp_s, sizeof tmp_s, err, errlen,
                                   &st)))) {
            if (curves)
                fclose(curves);
            return st;
        }
        st = cal_calibrate(*rock, &rq->co, res, curves, search, err, errlen);
    }
    if (rq->co.progress && !rq->predict && rq->co.progress_fn)
        rq->co.progress_fn(rq->co.progress_arg, "", 1);
    if (st != DEM_OK) { /* the registered temporaries go at exit */
        if (curves)
            fclose(curves);
        if (search)
            fclose(search);
        return st;
    }
    if (curves && (st = finish_table(curves, tmp_c, err, errlen)) != DEM_OK) {
        if (search)
            fclose(search);
        return st;
    }
    if (search)
        st = finish_table(search, tmp_s, err, errlen);
    return st;
}

dem_status calibrate_module(const calibrate_request *rq, char *err, size_t errlen)
{
    dem_status st;
    if (rq->out_dir && (st = make_folder(rq->out_dir, err, errlen)) != DEM_OK)
        return st;
    cal_result *res = xcalloc(1, sizeof *res);
    rock_file *rock = NULL;
    if ((st = run(rq, &rock, res, err, errlen)) == DEM_OK &&
        (!rq->out_dir || (st = write_tables(rq->out_dir, rock, res, err, errlen)) == DEM_OK) &&
        (st = write_files(rq, rock, res, err, errlen)) == DEM_OK) {
        cal_left_out_warnings(stderr, dem_progname, res);
        if (rock)
            cal_range_warnings(stderr, dem_progname, rock, res);
        cal_print_summary(stdout, rock, res);
        close_stdout_or_die();
        st = tmpfiles_commit(err, errlen); /* every file, or none */
    }
    free(res);
    free(rock);
    return st;
}
