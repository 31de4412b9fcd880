/* SPDX-License-Identifier: GPL-2.0-or-later */
/* The damped dynamics of lib/solver/dynamics.c on small systems: the
 * two-bar (von Mises) truss driven through a soft spring under
 * displacement control past its limit point, where the apex snaps through;
 * FIRE 2.0 and Cundall's local damping must each end, at every control
 * step, in the stable equilibrium of the analytic equation (the upper
 * branch before the limit, the inverted one after it), the snap at the
 * analytic limit control; FIRE's steps against local damping's are
 * printed.  Plus the stops: a held dof stays, a callback's code and a
 * non-finite force end the motion with their reasons. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "dynamics.h"
#include "unit.h"

/* The truss: supports at (-A, 0) and (A, 0), the apex (x, y), packed at
 * (0, H); bars of axial stiffness KB; the apex pulled down by a spring KS
 * whose other end is at height yc (the control). */
#define A 1.0
#define H 0.3
#define KB 1.0
#define KS 0.02

typedef struct {
    double yc;
    long evals;
    int fail_at;     /* the force returns 7 at this evaluation (0: never) */
    int nan_at;      /* ... a NaN force */
    int held_x;      /* x is held: its force is the support's */
} truss;

static double L0(void) { return sqrt(A * A + H * H); }

static int truss_force(void *ctx, const double *x, double *f)
{
    truss *t = ctx;
    t->evals++;
    if (t->fail_at && t->evals >= t->fail_at)
        return 7;
    f[0] = f[1] = 0;
    for (int s = -1; s <= 1; s += 2) { /* the bar from (s A, 0) */
        double dx = x[0] - s * A, dy = x[1], l = hypot(dx, dy);
        double T = KB * (l - L0()); /* tension positive */
        f[0] -= T * dx / l, f[1] -= T * dy / l;
    }
    f[1] -= KS * (x[1] - t->yc);
    if (t->nan_at && t->evals >= t->nan_at)
        f[0] = NAN;
    return 0;
}

static double truss_measure(void *ctx, const double *x, const double *f)
{
    const truss *t = ctx;
    (void)x;
    return hypot(t->held_x ? 0 : f[0], f[1]) / (KB * L0());
}

/* dE/dy on the axis x = 0, and its derivative (by central difference). */
static double g(double y, double yc)
{
    double l = hypot(A, y);
    return 2 * KB * (l - L0()) * y / l + KS * (y - yc);
}

/* The stable roots of g on the axis (g' > 0), from a fine grid and
 * bisection; their number, the one nearest y_near in *root. */
static int stable_roots(double yc, double y_near, double *root)
{
    int n = 0;
    double best = INFINITY;
    const int N = 20000;
    double lo = -4, hi = 4, step = (hi - lo) / N;
    for (int i = 0; i < N; i++) {
        double a = lo + i * step, b = a + step, ga = g(a, yc), gb = g(b, yc);
        if (!(ga < 0 && gb >= 0)) /* g rising through 0: a minimum of the energy */
            continue;
        for (int it = 0; it < 200; it++) {
            double mid = 0.5 * (a + b);
            if (g(mid, yc) < 0)
                a = mid;
            else
                b = mid;
        }
        double r = 0.5 * (a + b);
        n++;
        if (fabs(r - y_near) < best)
            best = fabs(r - y_near), *root = r;
    }
    return n;
}

/* The control yc at the limit point: the smallest yc(y) = y + N(y) / KS on
 * the upper branch, N(y) = 2 KB (l - L0) y / l (golden-section search on
 * y in (0, H)). */
static double limit_control(void)
{
    double a = 0, b = H, r = 0.5 * (sqrt(5) - 1);
    for (int it = 0; it < 200; it++) {
        double c = b - r * (b - a), d = a + r * (b - a);
        double yc_c = c + 2 * KB * (hypot(A, c) - L0()) * c / hypot(A, c) / KS;
        double yc_d = d + 2 * KB * (hypot(A, d) - L0()) * d / hypot(A, d) / KS;
        if (yc_c < yc_d)
            b = d;
        else
            a = c;
    }
    double y = 0.5 * (a + b);
    return y + 2 * KB * (hypot(A, y) - L0()) * y / hypot(A, y) / KS;
}

/* Drive the control down from H by du per step with the scheme; checks
 * every state against the analytic stable root.  Returns the total steps. */
static long drive(int scheme, double *yc_snap, double *y_after, double *y_root_after,
                  double *worst)
{
    truss t = {0};
    double x[2] = {0, H}, mass[2] = {2 * (2 * KB + KS), 2 * (2 * KB + KS)};
    dyn_problem p = {.n = 2, .x = x, .mass = mass, .force = truss_force,
                     .measure = truss_measure, .ctx = &t};
    dyn_params q;
    dyn_defaults(&q, scheme);
    q.tol = 1e-12;
    q.stall = 1000000;
    long steps = 0;
    double du = 0.01;
    *yc_snap = NAN, *worst = 0;
    for (int i = 1; i <= 100; i++) {
        t.yc = H - i * du;
        double y0 = x[1];
        dyn_result r;
        int why = dyn_run(&p, &q, &r);
        steps += r.steps;
        double root = NAN;
        int nr = stable_roots(t.yc, x[1], &root);
        double err = fabs(x[1] - root) / L0();
        if (why != DYN_CONVERGED || err > *worst)
            *worst = why != DYN_CONVERGED ? INFINITY : err;
        if (isnan(*yc_snap) && y0 - x[1] > 10 * du) { /* the snap */
            *yc_snap = t.yc, *y_after = x[1], *y_root_after = root;
            CHECK(nr == 1, "%s: past the limit one stable equilibrium is left (%d)",
                  scheme == DYN_FIRE ? "FIRE" : "damping", nr);
        }
    }
    return steps;
}

int main(void)
{
    double yc_lim = limit_control();
    long st[2];
    for (int scheme = DYN_FIRE; scheme <= DYN_DAMPING; scheme++) {
        const char *name = scheme == DYN_FIRE ? "FIRE 2.0" : "local damping 0.7";
        double yc_snap, y_after = NAN, y_root = NAN, worst;
        st[scheme] = drive(scheme, &yc_snap, &y_after, &y_root, &worst);
        CHECK(worst <= 1e-9, "%s: every control step ends in the analytic stable equilibrium "
                             "nearest it (worst |y - y*| / L0 = %.3g)", name, worst);
        CHECK(!isnan(yc_snap) && yc_snap <= yc_lim && yc_snap > yc_lim - 0.01,
              "%s: the apex snaps at the first control step past the limit point "
              "(snap at yc %.6g, limit %.6g)", name, yc_snap, yc_lim);
        CHECK(!isnan(yc_snap) && y_after < 0 && fabs(y_after - y_root) <= 1e-9 * L0(),
              "%s: the snap-through ends in the analytic second equilibrium (y %.12g, "
              "analytic %.12g)", name, y_after, y_root);
    }
    printf("# von Mises truss, 100 control steps to 1e-12: FIRE 2.0 %ld steps, local damping "
           "0.7 %ld steps (%.2f x)\n", st[0], st[1], (double)st[1] / (double)st[0]);
    CHECK(st[0] < st[1], "FIRE 2.0 relaxes in fewer steps than local damping (%ld vs %ld)", st[0],
          st[1]);

    /* a held dof (mass 0) does not move; the callback's code and a NaN end it */
    truss t = {.yc = 0.1, .held_x = 1};
    double x[2] = {0.05, H}, mass[2] = {0, 2 * (2 * KB + KS)};
    dyn_problem p = {.n = 2, .x = x, .mass = mass, .force = truss_force,
                     .measure = truss_measure, .ctx = &t};
    dyn_params q;
    dyn_defaults(&q, DYN_FIRE);
    dyn_result r;
    int why = dyn_run(&p, &q, &r);
    CHECK(x[0] == 0.05, "a held dof is not moved (x %.17g)", x[0]);
    CHECK(why == DYN_CONVERGED && r.measure <= q.tol,
          "the free dof comes to rest (%s, %ld steps, measure %.3g)", dyn_reason_name(why),
          r.steps, r.measure);
    t = (truss){.yc = 0.1, .fail_at = 5};
    x[0] = 0, x[1] = H, mass[0] = mass[1];
    why = dyn_run(&p, &q, &r);
    CHECK(why == DYN_CALLBACK && r.code == 7 && r.evals == 5,
          "the callback's code stops the motion (%s, code %d, %ld evaluations)",
          dyn_reason_name(why), r.code, r.evals);
    t = (truss){.yc = 0.1, .nan_at = 3};
    x[0] = 0, x[1] = H;
    why = dyn_run(&p, &q, &r);
    CHECK(why == DYN_NONFINITE, "a NaN force stops the motion (%s)", dyn_reason_name(why));
    q.stall = 10, q.tol = 0;
    t = (truss){.yc = 0.1};
    x[0] = 0, x[1] = H;
    why = dyn_run(&p, &q, &r);
    CHECK(why == DYN_STALLED || why == DYN_CONVERGED,
          "at tolerance 0 the motion ends when it no longer converges (%s after %ld steps)",
          dyn_reason_name(why), r.steps);
    return unit_failures != 0;
}
