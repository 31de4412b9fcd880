/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Minimal unit-test helpers: each check prints "ok - ..." or "not ok - ..."
 * (counted by tests/run.sh); main returns non-zero if any check failed. */
#ifndef DEM_UNIT_H
#define DEM_UNIT_H
#include <math.h>
#include <stdio.h>

static int unit_failures;

#define CHECK(cond, ...)                                                                       \
    do {                                                                                       \
        if (cond) {                                                                            \
            printf("ok - ");                                                                   \
        } else {                                                                               \
            printf("not ok - %s:%d: ", __FILE__, __LINE__);                                    \
            unit_failures++;                                                                   \
        }                                                                                      \
        printf(__VA_ARGS__);                                                                   \
        printf("\n");                                                                          \
    } while (0)

/* |a - b| <= tol * max(|b|, tiny): relative check with the tolerance stated at the call. */
#define CHECK_REL(a, b, tol, what)                                                             \
    do {                                                                                       \
        double a_ = (a), b_ = (b);                                                             \
        double d_ = fabs(a_ - b_), s_ = fabs(b_) > 1e-300 ? fabs(b_) : 1e-300;                 \
        CHECK(d_ <= (tol) * s_, "%s: %.17g vs %.17g (rel %.3g, tol %.1g)", what, a_, b_,       \
              d_ / s_, (double)(tol));                                                         \
    } while (0)

/* What a function wrote to f = tmpfile() (for the *_print_stats
 * functions): read back, closed, as a NUL-terminated static buffer ("" if
 * f is NULL). */
static inline const char *unit_file_text(FILE *f)
{
    static char buf[8192];
    size_t n = 0;
    if (f) {
        rewind(f);
        n = fread(buf, 1, sizeof buf - 1, f);
        fclose(f);
    }
    buf[n] = '\0';
    return buf;
}

#define UNIT_DONE() return unit_failures ? 1 : 0

#endif
