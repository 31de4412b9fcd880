/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Large displacements: the incremental event loop on the deformed geometry
 * (load-step --geometry updated; docs/MODEL-mechanics.md, "Large
 * displacements").
 *
 * State carried from event to event: the total displacement U of every
 * grain (ux, uy, theta) and platen from the packed positions, the load
 * factor lambda of the ramped load F (F_ext = F_c + lambda F), and every
 * spring's status (and, for a Coulomb contact, its tangential force).
 *
 * Spring deformation, total and objective, from the current positions:
 *   grain-grain:  dn = |d| - |d0|,  d = d0 + (u_b - u_a)  (computed as
 *                 (2 d0.D + D.D) / (|d| + |d0|), free of cancellation);
 *                 ds = (l_a + l_b) dalpha - l_a theta_a - l_b theta_b,
 *                 dalpha the turn of the line of centres, l_a, l_b the
 *                 lever arms (Eq. 2's springs at the contact point): 0 for
 *                 any rigid motion, bs . u to first order;
 *   wall:         dn = the change of the grain-platen gap.
 * Forces fn = kn dn, fs = ks ds (the secant springs of the paper's rules);
 * a Coulomb contact (frictional model, and grains that meet) carries
 * fs_trial = fs_0 + ks (ds - ds_0) returned to |fs| <= mu |fn|.  The
 * internal force is sum fn bn + fs bs with bn, bs of the current geometry
 * (the forces act along the current normal and tangent at the current
 * contact point).  Equilibrium, R = F_ext - f_int(U) = 0, is restored by
 * Newton on K + K_sigma (CHOLMOD, updated with low rank as springs change,
 * refreshed when a step is slow or the normals turned by --geometry-tol)
 * and, while Coulomb contacts slide, on the consistent tangent that holds
 * their mu kn coupling (not symmetric: UMFPACK LU, afresh every step);
 * each step a descent step limited to LARGE_STEP_FRACTION of the smallest
 * radius (docs/MODEL-large.md, "Equilibrium on the deformed geometry").
 *
 * An event: from an equilibrium, the unit solve u_v = K^-1 F gives every
 * element's stress rate; bond_load_factor_affine / grain_load_factor_affine
 * (the two-right-hand-side machinery: current state plus t times the rate)
 * give the increment t of the control to its envelope.  The smallest t is
 * taken (force control: t = dlambda; displacement control: t = the top
 * platen's compression increment, dlambda = t / (-u_v[top])), the state
 * moves there, equilibrium is restored on the deformed geometry, the
 * element fails and is degraded; every element then beyond its envelope at
 * the same control fails too (a cascade), and an equilibrium that needs
 * the limited steps or more than LARGE_PLAIN_ITER iterations is an
 * instability event (MODE_INSTABILITY): the state moved at the same
 * control to the next stable equilibrium. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <umfpack.h>

#include "cells.h"
#include "events.h"
#include "events_loop.h"
#include "records.h"
#include "util.h"

/* The largest grain translation of one equilibrium step, times the
 * smallest radius (the relaxation's step; contacts are looked for between
 * steps). */
#define LARGE_STEP_FRACTION 0.05
/* Iterations of a plain equilibrium restoration; more is an instability. */
#define LARGE_PLAIN_ITER 30
/* Iterations of one restoration at most (then: equilibrium lost, exit 3). */
#define LARGE_MAX_ITER 1000
/* Halvings of a step whose residual grew (then it is taken as it is: the
 * residual of a relaxation need not fall at every step). */
#define LARGE_HALVINGS 3
/* Tangent changes of a spring in one restoration after which it only
 * stiffens (apply_tangent). */
#define LARGE_FLIPS 2
/* Dynamic relaxation (relax_dynamic): steps at most, local damping. */
#define LARGE_DR_STEPS 20000
#define LARGE_DR_DAMPING 0.7
/* Relaxations of one restoration at most (Newton again after each). */
#define LARGE_DR_ROUNDS 3
/* A restoration whose best residual has not fallen for LARGE_STALL
 * iterations ends at that best state when it is at most LARGE_ACCEPT (a
 * cycle of contact statuses at a kink of their laws; stat unsettled). */
#define LARGE_STALL 60
#define LARGE_ACCEPT 1e-5
/* A step that leaves more than this of the residual asks for a fresh tangent. */
#define LARGE_SLOW 0.5
/* A fresh tangent after this many iterations of one restoration. */
#define LARGE_REFRESH_ITER 8
/* Halvings of a step on the consistent tangent (lu_descent) before it
 * gives way to the symmetric one. */
#define LARGE_LU_HALVINGS 12
/* Iterations without halving the residual after which the consistent
 * tangent (lu_tangent) gives way to the symmetric one; symmetric
 * iterations before it is tried again; tries in one restoration. */
#define LARGE_LU_STALL 10
#define LARGE_LU_RETRY 8
#define LARGE_LU_TRIES 8
/* Pairs within this gap (times the smaller radius) are candidate contacts. */
#define LARGE_CONTACT_MARGIN 0.3
/* A grain that moves more than this (times its radius) in an instability
 * counts as moved. */
#define LARGE_MOVED 0.1
/* An element at a proportional factor below 1 - this is beyond its
 * envelope (a cascade failure). */
#define LARGE_BEYOND 1e-9

/* The consistent tangent of the restoration with sliding contacts:
 * d f_int / dU including the coupling of a sliding contact's shear force
 * to its normal motion (not symmetric), in the full (both triangles)
 * pattern of K, factored by UMFPACK. */
typedef struct {
    SuiteSparse_long n, *Ap, *Ai;
    double *Ax;
    const cholmod_sparse *K;     /* the K whose pattern this is */
    size_t nnz_K;
    void *symbolic, *numeric;
    double *uf;                  /* A^-1 F (displacement control) */
} lu_tangent;

typedef struct {
    loop_ctx x;
    mech_system *m;
    const event_options *o;
    event_stats *st;
    size_t nd, ng, nb0, nb;      /* dofs, grains, springs of the stream, all springs */
    const double *gx0, *gy0;     /* packed centres */
    double *xc, *yc;             /* current centres (m->gx, m->gy point here) */
    double *U, *Ut, *R, *du, *uv, *Fext, *Ubest;
    double lambda, lambda_t;     /* load factor: accepted, trial */
    double H, W, rmin;
    double ytop;                 /* the top platen's position at the last eval */
    /* per spring (nb) */
    double *d0x, *d0y, *c0;      /* grain-grain: packed centre vector and its length */
    double *len0;                /* rest length: |d0| (contacts: ra + rb) */
    double *dn, *ds, *fn, *fs;   /* at the trial state */
    double *ds_c, *fs_c;         /* contacts: ds and fs at the last accepted state */
    double *kn_t, *ks_t;         /* the tangent each spring should have at the trial state */
    double *ks_e;                /* Coulomb contacts: the sticking stiffness (elastic energy) */
    double *nxf, *nyf;           /* normal at the last factorization */
    unsigned char *coulomb;      /* the spring is a Coulomb contact now */
    unsigned char *flips;        /* tangent changes of the spring in this restoration */
    signed char *slide;          /* Coulomb contacts on the limit: sliding under
                                  * compression (mu > 0), the sign of fs; 2 open or
                                  * frictionless (fs = 0); 0 sticking, or not a contact */
    lu_tangent lu;               /* the consistent tangent (sliding contacts) */
    int lu_on;                   /* this restoration: Newton on lu now */
    int lu_tries, lu_off_it;     /* ... turns on so far, the iteration it last went off */
    int lu_best_it;              /* ... the iteration its residual last halved */
    double lu_best;              /* ... that residual */
    double kn_contact, ks_contact; /* a new contact's stiffness */
    int uv_ok;                   /* uv solves the current factor */
    double energy;               /* elastic energy of the trial state */
    double floor;                /* rounding floor of |R| at the trial state */
    /* the pairs linked by a spring, sorted keys a * ng + b (a < b) */
    uint64_t *pairs;
    size_t npairs;
    double *lam_b, *lam_g;
    double *ksig;                /* K_sigma's values (refresh_tangent) */
    int no_ksig;                 /* this restoration: the material tangent only */
    int stick;                   /* this restoration: sliding contacts on their elastic
                                  * tangent (after a stall) */
    double *gnx, *gny, *gdist, *gcx, *gcy; /* per spring at the last eval: normal, centre
                                            * distance, contact point */
} large_ctx;

static int fail_at(large_ctx *L, int status, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static int fail_at(large_ctx *L, int status, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(L->x.msg, L->x.msglen, fmt, ap);
    va_end(ap);
    return status;
}

static double norm2(const double *v, size_t n)
{
    double s = 0;
    for (size_t j = 0; j < n; j++)
        s += v[j] * v[j];
    return sqrt(s);
}

/* ---- positions and spring deformation ---- */

static void grain_pos(const large_ctx *L, const double *U, size_t g, double *x, double *y,
                      double *th)
{
    int64_t d = L->m->gdof[g];
    *x = L->gx0[g] + (d >= 0 ? U[d] : 0);
    *y = L->gy0[g] + (d >= 0 ? U[d + 1] : 0);
    *th = d >= 0 ? U[d + 2] : 0;
}

/* Relative centre displacement D = u_b - u_a of a grain pair. */
static void pair_rel(const large_ctx *L, const double *U, size_t k, double *Dx, double *Dy)
{
    const mech_system *m = L->m;
    int64_t da = m->gdof[m->ba[k]], db = m->gdof[m->bb[k]];
    *Dx = (db >= 0 ? U[db] : 0) - (da >= 0 ? U[da] : 0);
    *Dy = (db >= 0 ? U[db + 1] : 0) - (da >= 0 ? U[da + 1] : 0);
}

/* dn of a wall spring: the change of the grain-platen gap. */
static double wall_dn(const large_ctx *L, const double *U, size_t k)
{
    const mech_system *m = L->m;
    int64_t d = m->gdof[m->ba[k]];
    double ux = d >= 0 ? U[d] : 0, uy = d >= 0 ? U[d + 1] : 0;
    double ut = m->dof_top >= 0 ? U[m->dof_top] : 0, ur = m->dof_right >= 0 ? U[m->dof_right] : 0;
    switch (m->bb[k]) {
    case WALL_BOTTOM: return uy;
    case WALL_TOP: return ut - uy;
    case WALL_LEFT: return ux;
    default: return ur - ux;
    }
}

/* A platen contact under assemble --platen-friction (docs/MODEL-boundaries.md):
 * intact, its bond's normal spring (tension and compression) and a shear
 * spring Ks0 whose force fs_c + Ks0 (ds - ds_c) is returned to
 * |fs| <= mu max(0, -fn); once its bond has failed it lifts off: a
 * Coulomb contact with the platen, closed at contact stiffness x Kn0, open
 * at the residual, friction mu (coulomb[k] set: no longer checked). */
static void platen_law(large_ctx *L, size_t k)
{
    mech_system *m = L->m;
    const bond_material *mat = &m->mat;
    double dn = L->dn[k], ks = m->ks0[k];
    int intact = m->state[k] == BOND_INTACT;
    double kn = boundary_platen_kn(intact, dn, m->kn0[k], mat->contact_stiffness, mat->residual);
    L->coulomb[k] = (unsigned char)!intact;
    L->slide[k] = 0; /* the elastic tangent in the LU too: no sliding coupling */
    double fn, ft, kt;
    /* the tangent is the elastic Ks0, sliding or not (the initial-stiffness
     * method): a sliding platen contact's own tangent, zero, leaves the
     * specimen's sideways translation free when most of them slide (a
     * membrane holds none of it), and Newton then stalls at the first
     * state (seen on a 5 x 10 mm specimen at mu 0.05-5) */
    boundary_platen_force(m->platen_friction, kn, ks, ks, dn, L->ds[k], L->fs_c[k], L->ds_c[k],
                          &fn, &ft, &kt);
    L->fn[k] = fn, L->fs[k] = ft;
    L->ks_e[k] = ks;
    L->kn_t[k] = kn, L->ks_t[k] = kt;
}

/* The tangent and forces of spring k at dn, ds (trial state). */
static void spring_law(large_ctx *L, size_t k)
{
    mech_system *m = L->m;
    const bond_material *mat = &m->mat;
    if (m->wall[k] && m->platen_friction > 0) {
        platen_law(L, k);
        return;
    }
    double dn = L->dn[k], ds = L->ds[k], kn, ks;
    int contact = k >= L->nb0 || (m->state[k] == BOND_CONTACT && mat->model == BOND_MODEL_FRICTIONAL);
    L->coulomb[k] = (unsigned char)contact;
    L->slide[k] = 0;
    if (contact) {
        double ks_stick, ks_floor, mu = mat->model == BOND_MODEL_FRICTIONAL ? mat->friction : 0;
        if (k >= L->nb0) {
            kn = dn < 0 ? L->kn_contact : 0;
            ks_stick = dn < 0 ? L->ks_contact : 0;
            ks_floor = 0;
        } else {
            int crushes = m->fractured[m->ba[k]] + (m->bb[k] >= 0 ? m->fractured[m->bb[k]] : 0);
            bond_contact_stiffness(mat, dn > 0, crushes, m->kn0[k], m->ks0[k], &kn, &ks_stick,
                                   &ks_floor);
        }
        double fn = kn * dn;
        double ft = L->fs_c[k] + ks_stick * (ds - L->ds_c[k]);
        double lim = fn < 0 ? mu * -fn : 0;
        ks = ks_stick;
        if (fabs(ft) > lim) { /* sliding (or open): on the Coulomb limit, the secant of
                               * the elastic trial (the frictional model's secant,
                               * min(stick, mu |fn| / |ds|), floored) as its tangent */
            ks = L->stick && fn < 0 ? ks_stick : ks_floor;
            L->slide[k] = lim > 0 ? (ft > 0 ? 1 : -1) : 2;
            ft = ft > 0 ? lim : -lim;
        }
        if (!(lim > 0)) /* open or frictionless: fs = 0 whatever ds does */
            L->slide[k] = 2;
        L->fn[k] = fn, L->fs[k] = ft;
        L->ks_e[k] = ks_stick;
    } else {
        kn = m->kn[k], ks = m->ks[k];
        if (bond_side_dependent(mat, m->state[k])) {
            int side = dn > 0 ? 1 : dn < 0 ? 0 : m->tension_side[k];
            bond_stiffness_n(mat, m->state[k], side, m->shear_failures[k], m->kn0[k], m->ks0[k],
                             &kn, &ks);
        }
        L->fn[k] = kn * dn, L->fs[k] = ks * ds;
    }
    L->kn_t[k] = kn, L->ks_t[k] = ks;
}

static void fext(large_ctx *L, double lambda, double *f)
{
    const mech_system *m = L->m;
    for (size_t j = 0; j < L->nd; j++)
        f[j] = lambda * m->F[j] + (m->Fc ? m->Fc[j] : 0);
}

/* The trial state U, lambda: centres, every spring's deformation, forces
 * and wanted tangent, the residual R = F_ext - f_int, the elastic energy
 * and the residual's rounding floor.  Returns |R| / |F_ext|. */
static double eval(large_ctx *L, const double *U, double lambda)
{
    mech_system *m = L->m;
    for (size_t g = 0; g < L->ng; g++) {
        double th;
        grain_pos(L, U, g, &L->xc[g], &L->yc[g], &th);
    }
    L->ytop = L->H + (m->dof_top >= 0 ? U[m->dof_top] : 0);
    fext(L, lambda, L->Fext);
    double *R = L->R, mag = 0, energy = 0;
    memcpy(R, L->Fext, L->nd * sizeof *R);
    for (size_t k = 0; k < L->nb; k++) {
        if (!m->active[k])
            continue;
        int64_t a = m->ba[k], b = m->bb[k];
        const int64_t *d = m->sdof + 6 * k;
        double bn[6] = {0}, bs[6] = {0};
        if (b >= 0) {
            double Dx, Dy;
            pair_rel(L, U, k, &Dx, &Dy);
            double dx = L->d0x[k] + Dx, dy = L->d0y[k] + Dy, dist = sqrt(dx * dx + dy * dy);
            double c0 = L->c0[k];
            /* |d| - |d0| without cancellation, then against the rest length */
            double ddist = (2 * (L->d0x[k] * Dx + L->d0y[k] * Dy) + Dx * Dx + Dy * Dy) /
                           (dist + c0);
            L->dn[k] = ddist + (c0 - L->len0[k]);
            double nx = dx / dist, ny = dy / dist, tx = -ny, ty = nx;
            double ra = m->gr[a], rb = m->gr[b];
            double la0 = ra + 0.5 * (c0 - ra - rb), lb0 = c0 - la0, sc = c0 / dist;
            double turn = atan2(L->d0x[k] * Dy - L->d0y[k] * Dx,
                                c0 * c0 + L->d0x[k] * Dx + L->d0y[k] * Dy);
            double tha = m->gdof[a] >= 0 ? U[m->gdof[a] + 2] : 0;
            double thb = m->gdof[b] >= 0 ? U[m->gdof[b] + 2] : 0;
            /* the slip at the contact: the turn of the line of centres
             * against the grains' own rotations, on the packed lever arms
             * (0 for a rigid motion and for rolling without slip; its
             * gradient is bs below, exactly) */
            L->ds[k] = c0 * turn - la0 * tha - lb0 * thb;
            bn[0] = -nx, bn[1] = -ny, bn[3] = nx, bn[4] = ny;
            bs[0] = -tx * sc, bs[1] = -ty * sc, bs[2] = -la0, bs[3] = tx * sc, bs[4] = ty * sc,
            bs[5] = -lb0;
            L->gnx[k] = nx, L->gny[k] = ny, L->gdist[k] = dist;
            L->gcx[k] = L->xc[a] + (ra + 0.5 * (dist - ra - rb)) * nx;
            L->gcy[k] = L->yc[a] + (ra + 0.5 * (dist - ra - rb)) * ny;
        } else {
            L->dn[k] = wall_dn(L, U, k);
            L->ds[k] = 0;
            double nx = m->nx[k], ny = m->ny[k];
            bn[0] = -nx, bn[1] = -ny;
            bn[2] = (b == WALL_BOTTOM || b == WALL_TOP) ? ny : nx;
            if (m->platen_friction > 0) /* the platen's shear spring: ds = bs . U, exact on
                                         * a straight platen (mech.c, spring_geometry) */
                for (int p = 0; p < 6; p++)
                    if ((bs[p] = m->bs[6 * k + p]) != 0 && d[p] >= 0)
                        L->ds[k] += bs[p] * U[d[p]];
            L->gnx[k] = nx, L->gny[k] = ny, L->gdist[k] = 0;
            L->gcx[k] = L->xc[a] + m->gr[a] * nx, L->gcy[k] = L->yc[a] + m->gr[a] * ny;
        }
        spring_law(L, k);
        double fn = L->fn[k], fs = L->fs[k];
        for (int p = 0; p < 6; p++)
            if (d[p] >= 0)
                R[d[p]] -= fn * bn[p] + fs * bs[p];
        if (m->kr[k] != 0 && d[2] >= 0 && d[5] >= 0) { /* --bending: M = kr dtheta */
            double M = m->kr[k] * (U[d[5]] - U[d[2]]);
            R[d[2]] += M, R[d[5]] -= M;
            energy += 0.5 * M * (U[d[5]] - U[d[2]]);
        }
        mag += fabs(fn) + fabs(fs);
        energy += 0.5 * fn * L->dn[k];
        if (L->coulomb[k] || (b < 0 && m->platen_friction > 0))
            energy += L->ks_e[k] > 0 ? 0.5 * fs * fs / L->ks_e[k] : 0;
        else
            energy += 0.5 * fs * L->ds[k];
    }
    for (size_t p = 0; p < m->npin; p++) {
        R[m->pin_dof[p]] -= m->pin_k[p] * U[m->pin_dof[p]];
        energy += 0.5 * m->pin_k[p] * U[m->pin_dof[p]] * U[m->pin_dof[p]];
    }
    double fnorm = norm2(L->Fext, L->nd);
    if (!(fnorm > 0))
        fnorm = m->Fnorm > 0 ? m->Fnorm * fmax(fabs(lambda), 1e-300) : 1;
    L->energy = energy;
    L->floor = 1e3 * 2.220446049250313e-16 * (mag + norm2(L->Fext, L->nd)) / fnorm;
    return norm2(R, L->nd) / fnorm;
}

/* Put the wanted tangents into K (low-rank factor updates, or a fresh
 * factorization when many change).  stiffen: within a restoration, a
 * spring whose tangent changed LARGE_FLIPS times already only rises (a
 * bilinear contact or a stick-slip switch whose tangent flips at every
 * iteration makes modified Newton cycle between two states; with the
 * stiffer of the two it converges, as the initial-stiffness method does;
 * the other springs keep their exact tangent, and the pinned ones get it
 * back at every fresh tangent, so that a contact pinned stiff does not
 * slow the iteration down to the ratio of its two stiffnesses). */
static int apply_tangent(large_ctx *L, int stiffen)
{
    mech_system *m = L->m;
    size_t n = 0;
    size_t *idx = (size_t *)L->x.chg;
    for (size_t k = 0; k < L->nb; k++) {
        if (!m->active[k])
            continue;
        double kn = L->kn_t[k], ks = L->ks_t[k];
        if (stiffen && L->flips[k] >= LARGE_FLIPS)
            kn = fmax(kn, m->kn[k]), ks = fmax(ks, m->ks[k]);
        if (kn != m->kn[k] || ks != m->ks[k]) {
            if (stiffen && L->flips[k] < 255)
                L->flips[k]++;
            idx[n] = k;
            L->x.chg_kn[n] = kn;
            L->x.chg_ks[n] = ks;
            n++;
        }
        if (!L->coulomb[k] && bond_side_dependent(&m->mat, m->state[k]))
            m->tension_side[k] = L->dn[k] > 0 ? 1 : L->dn[k] < 0 ? 0 : m->tension_side[k];
    }
    if (!n)
        return 0;
    L->uv_ok = 0;
    int upd = n <= EVENT_SLIP_REFACTOR_MIN + L->nd / EVENT_SLIP_REFACTOR_DOFS && !L->o->exact;
    return mech_set_springs(m, n, idx, L->x.chg_kn, L->x.chg_ks, upd, L->x.msg, L->x.msglen);
}

/* The springs of K on the geometry of the last eval: normals, contact
 * points and bn, bs (the gradients of dn and ds there), then K's values
 * afresh (the factor is left as it is). */
static void put_geometry(large_ctx *L)
{
    mech_system *m = L->m;
    for (size_t k = 0; k < L->nb; k++) {
        int64_t a = m->ba[k], b = m->bb[k];
        m->nx[k] = L->gnx[k], m->ny[k] = L->gny[k];
        m->cx[k] = L->gcx[k], m->cy[k] = L->gcy[k];
        if (b < 0)
            continue;
        double *bn = m->bn + 6 * k, *bs = m->bs + 6 * k;
        double nx = L->gnx[k], ny = L->gny[k], tx = -ny, ty = nx, c0 = L->c0[k];
        double sc = L->gdist[k] > 0 ? c0 / L->gdist[k] : 1;
        double la0 = m->gr[a] + 0.5 * (c0 - m->gr[a] - m->gr[b]), lb0 = c0 - la0;
        bn[0] = -nx, bn[1] = -ny, bn[2] = 0, bn[3] = nx, bn[4] = ny, bn[5] = 0;
        bs[0] = -tx * sc, bs[1] = -ty * sc, bs[2] = -la0, bs[3] = tx * sc, bs[4] = ty * sc,
        bs[5] = -lb0;
    }
    mech_reassemble(m);
}

/* The 6 x 6 initial-stress block of grain-grain spring k on its local
 * dofs, from the forces of the last eval: the second derivatives of
 * dn = |d| - |d0| and ds = c0 turn(d) on the relative translation D,
 * fn (I - n n') / |d| and -fs c0 (t n' + n t') / |d|^2, on [u_a; u_b] as
 * [H -H; -H H].  0 when the spring has none. */
static int ksigma_block(const large_ctx *L, size_t k, double ks[36])
{
    const mech_system *m = L->m;
    if (!m->active[k] || m->bb[k] < 0 || (L->fn[k] == 0 && L->fs[k] == 0))
        return 0;
    double nx = L->gnx[k], ny = L->gny[k], tx = -ny, ty = nx, dist = L->gdist[k];
    double a = L->fn[k] / dist, c = -L->fs[k] * L->c0[k] / (dist * dist);
    double H[2][2] = {{a * tx * tx + c * 2 * tx * nx, a * tx * ty + c * (tx * ny + nx * ty)},
                      {a * ty * tx + c * (ty * nx + ny * tx), a * ty * ty + c * 2 * ty * ny}};
    memset(ks, 0, 36 * sizeof *ks);
    const int pos[2][2] = {{0, 1}, {3, 4}};
    for (int i = 0; i < 2; i++)
        for (int j = 0; j < 2; j++)
            for (int p = 0; p < 2; p++)
                for (int q = 0; q < 2; q++)
                    ks[6 * pos[i][p] + pos[j][q]] = (i == j ? 1 : -1) * H[p][q];
    return 1;
}

/* The initial-stress stiffness K_sigma of the forces of the last eval
 * in K's pattern: with K's springs on bn, bs it is the Hessian of the
 * springs' energy, Newton's tangent (Coulomb contacts: their secant). */
static void ksigma_values(large_ctx *L, double *x)
{
    mech_system *m = L->m;
    size_t nnz = (size_t)((const SuiteSparse_long *)m->K->p)[m->ndof];
    memset(x, 0, nnz * sizeof *x);
    double ks[36];
    for (size_t k = 0; k < L->nb; k++) {
        if (!ksigma_block(L, k, ks))
            continue;
        const int64_t *d = m->sdof + 6 * k;
        for (int p = 0; p < 6; p++)
            for (int q = 0; q < 6; q++)
                if (d[p] >= 0 && d[q] >= 0 && d[p] <= d[q])
                    x[mech_sparse_pos(m->K, d[p], d[q])] += ks[6 * p + q];
    }
}

/* ---- the consistent tangent of sliding contacts (UMFPACK) ----
 * A sliding Coulomb contact carries fs = sign(fs) mu |fn| = -sign(fs) mu
 * kn dn: its shear force follows its normal motion, d fs = -sign(fs) mu kn
 * d dn, and d f_int holds bs (-sign(fs) mu kn) bn' beside the springs'
 * kn bn bn' + ks bs bs' and K_sigma.  That term has no symmetric
 * counterpart (friction is not associated), so this tangent is factored
 * by LU: the exact Jacobian of R on the piecewise smooth return mapping
 * (a semi-smooth Newton on the contact statuses of the trial state). */

/* The gradients bn, bs of spring k's dn, ds at the last eval (eval's). */
static void spring_grads(const large_ctx *L, size_t k, double bn[6], double bs[6])
{
    const mech_system *m = L->m;
    int64_t a = m->ba[k], b = m->bb[k];
    memset(bn, 0, 6 * sizeof *bn);
    memset(bs, 0, 6 * sizeof *bs);
    double nx = L->gnx[k], ny = L->gny[k];
    if (b < 0) {
        bn[0] = -nx, bn[1] = -ny;
        bn[2] = (b == WALL_BOTTOM || b == WALL_TOP) ? ny : nx;
        if (m->platen_friction > 0) /* the platen's shear spring (spring_geometry) */
            memcpy(bs, m->bs + 6 * k, 6 * sizeof *bs);
        return;
    }
    double tx = -ny, ty = nx, c0 = L->c0[k], sc = c0 / L->gdist[k];
    double la0 = m->gr[a] + 0.5 * (c0 - m->gr[a] - m->gr[b]), lb0 = c0 - la0;
    bn[0] = -nx, bn[1] = -ny, bn[3] = nx, bn[4] = ny;
    bs[0] = -tx * sc, bs[1] = -ty * sc, bs[2] = -la0, bs[3] = tx * sc, bs[4] = ty * sc,
    bs[5] = -lb0;
}

static void lu_drop(lu_tangent *T)
{
    if (T->numeric)
        umfpack_dl_free_numeric(&T->numeric);
    if (T->symbolic)
        umfpack_dl_free_symbolic(&T->symbolic);
    free(T->Ap), free(T->Ai), free(T->Ax), free(T->uf);
    memset(T, 0, sizeof *T);
}

/* The full pattern of K (both triangles, rows sorted in each column),
 * rebuilt when K's pattern changed (contacts added). */
static void lu_pattern(large_ctx *L)
{
    lu_tangent *T = &L->lu;
    const cholmod_sparse *K = L->m->K;
    const SuiteSparse_long *Kp = K->p, *Ki = K->i;
    SuiteSparse_long n = (SuiteSparse_long)K->ncol, nz = Kp[n];
    if (T->Ap && T->K == K && T->nnz_K == (size_t)nz && T->n == n)
        return;
    lu_drop(T);
    T->n = n, T->K = K, T->nnz_K = (size_t)nz;
    T->Ap = xcalloc((size_t)n + 1, sizeof *T->Ap);
    SuiteSparse_long *next = xcalloc((size_t)n + 1, sizeof *next);
    for (SuiteSparse_long j = 0; j < n; j++)
        for (SuiteSparse_long p = Kp[j]; p < Kp[j + 1]; p++)
            T->Ap[j + 1]++, T->Ap[Ki[p] + 1] += Ki[p] != j;
    for (SuiteSparse_long j = 0; j < n; j++)
        T->Ap[j + 1] += T->Ap[j];
    size_t nfull = (size_t)T->Ap[n];
    T->Ai = xcalloc(nfull ? nfull : 1, sizeof *T->Ai);
    T->Ax = xcalloc(nfull ? nfull : 1, sizeof *T->Ax);
    T->uf = xcalloc(n ? (size_t)n : 1, sizeof *T->uf);
    memcpy(next, T->Ap, (size_t)n * sizeof *next);
    for (SuiteSparse_long j = 0; j < n; j++) /* the upper part: rows <= j */
        for (SuiteSparse_long p = Kp[j]; p < Kp[j + 1]; p++)
            T->Ai[next[j]++] = Ki[p];
    for (SuiteSparse_long j = 0; j < n; j++) /* the lower part: rows > i, ascending */
        for (SuiteSparse_long p = Kp[j]; p < Kp[j + 1]; p++)
            if (Ki[p] != j)
                T->Ai[next[Ki[p]]++] = j;
    free(next);
}

/* Position of (row i, column j) in the full pattern; -1 if absent. */
static SuiteSparse_long lu_pos(const lu_tangent *T, int64_t i, int64_t j)
{
    SuiteSparse_long lo = T->Ap[j], hi = T->Ap[j + 1] - 1;
    while (lo <= hi) {
        SuiteSparse_long mid = lo + (hi - lo) / 2;
        if (T->Ai[mid] == i)
            return mid;
        if (T->Ai[mid] < i)
            lo = mid + 1;
        else
            hi = mid - 1;
    }
    return -1;
}

/* A = d f_int / dU at the last eval (the wanted tangents kn_t, ks_t, the
 * sliding coupling, K_sigma, bending, pins) into L->lu.Ax; consistent 0:
 * the symmetric tangent instead (each contact on the limit with its
 * floored secant ks_t and no coupling, as the CHOLMOD factor has it). */
static void lu_assemble(large_ctx *L, int consistent)
{
    const mech_system *m = L->m;
    lu_tangent *T = &L->lu;
    memset(T->Ax, 0, (size_t)T->Ap[T->n] * sizeof *T->Ax);
    double bn[6], bs[6], kg[36];
    for (size_t k = 0; k < L->nb; k++) {
        if (!m->active[k])
            continue;
        const int64_t *d = m->sdof + 6 * k;
        spring_grads(L, k, bn, bs);
        double kn = L->kn_t[k], ks = L->ks_t[k], kr = m->kr[k], c = 0;
        if (consistent && L->slide[k] && !L->stick) /* on the limit: fs follows fn, not ds */
            ks = 0, c = L->slide[k] == 2 ? 0 : -L->slide[k] * m->mat.friction * kn;
        int geo = ksigma_block(L, k, kg);
        for (int p = 0; p < 6; p++) {
            if (d[p] < 0)
                continue;
            for (int q = 0; q < 6; q++) {
                if (d[q] < 0)
                    continue;
                double v = kn * bn[p] * bn[q] + ks * bs[p] * bs[q] + c * bs[p] * bn[q];
                if (geo)
                    v += kg[6 * p + q];
                if (kr != 0 && (p == 2 || p == 5) && (q == 2 || q == 5))
                    v += p == q ? kr : -kr;
                SuiteSparse_long at = v != 0 ? lu_pos(T, d[p], d[q]) : -1;
                if (at >= 0) /* every spring's block is in K's pattern */
                    T->Ax[at] += v;
            }
        }
    }
    for (size_t p = 0; p < m->npin; p++)
        T->Ax[lu_pos(T, m->pin_dof[p], m->pin_dof[p])] += m->pin_k[p];
}

/* Factor the consistent tangent of the last eval.  0, or -1 when UMFPACK
 * finds it singular (or fails). */
static int lu_factor(large_ctx *L)
{
    lu_tangent *T = &L->lu;
    lu_pattern(L);
    lu_assemble(L, 1);
    double t0 = dem_seconds();
    SuiteSparse_long s = UMFPACK_OK;
    if (!T->symbolic)
        s = umfpack_dl_symbolic(T->n, T->n, T->Ap, T->Ai, T->Ax, &T->symbolic, NULL, NULL);
    if (T->numeric)
        umfpack_dl_free_numeric(&T->numeric);
    if (s == UMFPACK_OK)
        s = umfpack_dl_numeric(T->Ap, T->Ai, T->Ax, T->symbolic, &T->numeric, NULL, NULL);
    L->m->t_factor += dem_seconds() - t0;
    if (s != UMFPACK_OK && T->numeric)
        umfpack_dl_free_numeric(&T->numeric);
    return s == UMFPACK_OK ? 0 : -1;
}

/* x = A^-1 b with the LU factor; -1 when not finite. */
static int lu_solve(large_ctx *L, const double *b, double *x)
{
    lu_tangent *T = &L->lu;
    double t0 = dem_seconds();
    SuiteSparse_long s =
        umfpack_dl_solve(UMFPACK_A, T->Ap, T->Ai, T->Ax, x, b, T->numeric, NULL, NULL);
    L->m->t_solve += dem_seconds() - t0;
    if (s != UMFPACK_OK)
        return -1;
    for (SuiteSparse_long j = 0; j < T->n; j++)
        if (!isfinite(x[j]))
            return -1;
    return 0;
}

/* The tangent of lu_assemble against central differences of the residual
 * at L->U, L->lambda along a pseudo-random direction v (entries in [-1, 1],
 * the driven platen's 0 under displacement control), step s = h r_min:
 * |A v - (R(U - s v) - R(U + s v)) / 2s| / |A v|.  The state's eval is
 * redone at the end.  For tests/unit_large.c. */
__attribute__((unused)) static double lu_fd_error(large_ctx *L, double h, int consistent)
{
    size_t nd = L->nd;
    double *v = xcalloc(nd, sizeof *v), *Rp = xcalloc(nd, sizeof *Rp), *Up = xcalloc(nd, sizeof *Up);
    double *Av = xcalloc(nd, sizeof *Av);
    uint64_t x = 88172645463325252ull;
    for (size_t j = 0; j < nd; j++) {
        x ^= x << 13, x ^= x >> 7, x ^= x << 17;
        v[j] = ((double)(x >> 11) / 9007199254740992.0 - 0.5) * 2;
    }
    if (L->o->control == EVENT_CONTROL_DISPLACEMENT && L->m->dof_top >= 0)
        v[L->m->dof_top] = 0;
    eval(L, L->U, L->lambda);
    lu_pattern(L);
    lu_assemble(L, consistent);
    const lu_tangent *T = &L->lu;
    for (SuiteSparse_long j = 0; j < T->n; j++)
        for (SuiteSparse_long p = T->Ap[j]; p < T->Ap[j + 1]; p++)
            Av[T->Ai[p]] += T->Ax[p] * v[j];
    double step = h * L->rmin;
    for (size_t j = 0; j < nd; j++)
        Up[j] = L->U[j] + step * v[j];
    eval(L, Up, L->lambda);
    memcpy(Rp, L->R, nd * sizeof *Rp);
    for (size_t j = 0; j < nd; j++)
        Up[j] = L->U[j] - step * v[j];
    eval(L, Up, L->lambda);
    double e = 0, a = 0;
    for (size_t j = 0; j < nd; j++) {
        double fd = (L->R[j] - Rp[j]) / (2 * step);
        e += (fd - Av[j]) * (fd - Av[j]), a += Av[j] * Av[j];
    }
    eval(L, L->U, L->lambda);
    free(v), free(Rp), free(Up), free(Av);
    return sqrt(e / a);
}

/* Sliding contacts at the last eval (frictional model only). */
static size_t sliding_contacts(const large_ctx *L)
{
    size_t n = 0;
    for (size_t k = 0; k < L->nb; k++)
        n += L->m->active[k] && (L->slide[k] == 1 || L->slide[k] == -1);
    return n;
}

/* A fresh tangent on the current geometry (normals, lever arms): the
 * factor of K + K_sigma (Newton's tangent), or of K alone where that is
 * not positive definite (a buckling mode: the restoration's limited steps
 * follow it). */
static int refresh_tangent(large_ctx *L)
{
    mech_system *m = L->m;
    put_geometry(L);
    for (size_t k = 0; k < L->nb; k++)
        L->nxf[k] = m->nx[k], L->nyf[k] = m->ny[k];
    L->uv_ok = 0;
    L->st->geometry_refactors++;
    size_t nnz = (size_t)((const SuiteSparse_long *)m->K->p)[m->ndof];
    L->ksig = xrealloc(L->ksig, (nnz ? nnz : 1) * sizeof *L->ksig);
    ksigma_values(L, L->ksig);
    int st = L->no_ksig ? EXIT_COLLAPSE : mech_refactor_extra(m, L->ksig, L->x.msg, L->x.msglen);
    if (st == EXIT_COLLAPSE || st == EXIT_SINGULAR || (!st && mech_factor_negative_pivots(m))) {
        L->st->tangent_indefinite += !L->no_ksig;
        st = mech_refactor(m, L->x.msg, L->x.msglen);
    }
    return st;
}

/* Largest turn (radians) of a spring normal since the last factorization. */
static double turn_since_factor(const large_ctx *L)
{
    const mech_system *m = L->m;
    double worst = 0;
    for (size_t k = 0; k < L->nb; k++) {
        if (!m->active[k] || m->bb[k] < 0)
            continue;
        double c = m->nx[k] * L->nxf[k] + m->ny[k] * L->nyf[k];
        double s = m->nx[k] * L->nyf[k] - m->ny[k] * L->nxf[k];
        double t = fabs(atan2(s, c));
        if (t > worst)
            worst = t;
    }
    return worst;
}

/* The factor after low-rank changes: K_sigma of the forces before a
 * spring softened may leave it indefinite; then a fresh tangent. */
static int tangent_check(large_ctx *L)
{
    if (!mech_factor_negative_pivots(L->m))
        return 0;
    return refresh_tangent(L);
}

static int unit_solve(large_ctx *L)
{
    if (L->uv_ok)
        return 0;
    int st = tangent_check(L);
    if (!st)
        st = mech_solve_rhs(L->m, L->m->F, L->uv, L->x.msg, L->x.msglen);
    if (st)
        return st;
    L->uv_ok = 1;
    if (L->o->control == EVENT_CONTROL_DISPLACEMENT && !(-L->uv[L->m->dof_top] > 0))
        return fail_at(L, EXIT_COLLAPSE,
                       "the top platen does not move under its load (compliance %g): no axial "
                       "load-bearing path",
                       -L->uv[L->m->dof_top]);
    return 0;
}

/* The Coulomb contacts' state of the accepted U becomes their reference. */
static void accept_contacts(large_ctx *L)
{
    for (size_t k = 0; k < L->nb; k++)
        L->ds_c[k] = L->ds[k], L->fs_c[k] = L->fs[k];
}

/* ---- contacts between grains that meet ---- */

static int key_cmp(const void *a, const void *b)
{
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return (x > y) - (x < y);
}

static uint64_t pair_key(const large_ctx *L, int64_t a, int64_t b)
{
    return a < b ? (uint64_t)a * L->ng + (uint64_t)b : (uint64_t)b * L->ng + (uint64_t)a;
}

static void index_pairs(large_ctx *L)
{
    const mech_system *m = L->m;
    free(L->pairs);
    L->pairs = xcalloc(L->nb + 1, sizeof *L->pairs);
    L->npairs = 0;
    for (size_t k = 0; k < L->nb; k++)
        if (m->bb[k] >= 0)
            L->pairs[L->npairs++] = pair_key(L, m->ba[k], m->bb[k]);
    qsort(L->pairs, L->npairs, sizeof *L->pairs, key_cmp);
}

typedef struct {
    large_ctx *L;
    double margin;
    int64_t *a, *b;
    size_t n, cap;
} scan_ctx;

static int scan_pair(size_t i, size_t j, double d2, void *vc)
{
    scan_ctx *c = vc;
    large_ctx *L = c->L;
    const mech_system *m = L->m;
    if (m->gdof[i] < 0 || m->gdof[j] < 0)
        return 0;
    double ri = m->gr[i], rj = m->gr[j];
    if (sqrt(d2) > ri + rj + c->margin * fmin(ri, rj))
        return 0;
    uint64_t key = pair_key(L, (int64_t)i, (int64_t)j);
    if (bsearch(&key, L->pairs, L->npairs, sizeof key, key_cmp))
        return 0;
    if (c->n == c->cap) {
        c->cap = 2 * c->cap + 64;
        c->a = xrealloc(c->a, c->cap * sizeof *c->a);
        c->b = xrealloc(c->b, c->cap * sizeof *c->b);
    }
    c->a[c->n] = (int64_t)i, c->b[c->n] = (int64_t)j;
    c->n++;
    return 0;
}

static void grow_arrays(large_ctx *L, size_t nb)
{
#define G(p) (p) = xrealloc((p), (nb ? nb : 1) * sizeof *(p))
    G(L->d0x), G(L->d0y), G(L->c0), G(L->len0), G(L->dn), G(L->ds), G(L->fn), G(L->fs), G(L->ds_c);
    G(L->fs_c), G(L->kn_t), G(L->ks_t), G(L->ks_e), G(L->nxf), G(L->nyf), G(L->coulomb), G(L->flips);
    G(L->slide);
    G(L->gnx), G(L->gny), G(L->gdist), G(L->gcx), G(L->gcy);
    G(L->x.chg), G(L->x.chg_kn), G(L->x.chg_ks);
#undef G
}

/* Candidate contacts: the pairs of load-bearing grains closer than
 * `margin` times the smaller radius that no spring links yet become
 * contact springs (open: no stiffness until they touch).  Their rest
 * length is ra + rb.  *added: how many. */
static int scan_contacts(large_ctx *L, double margin, size_t *added)
{
    mech_system *m = L->m;
    double rmax = 0;
    for (size_t g = 0; g < L->ng; g++)
        rmax = fmax(rmax, m->gr[g]);
    cell_grid cg;
    double cut = 2 * rmax * (1 + margin);
    cells_build(&cg, L->ng, L->xc, L->yc, cut);
    scan_ctx c = {.L = L, .margin = margin};
    cells_for_each_pair(&cg, cut, scan_pair, &c);
    cells_free(&cg);
    *added = c.n;
    if (!c.n)
        return 0;
    double *kn0 = xcalloc(c.n, sizeof *kn0), *ks0 = xcalloc(c.n, sizeof *ks0);
    double *w = xcalloc(c.n, sizeof *w);
    for (size_t i = 0; i < c.n; i++) {
        kn0[i] = L->kn_contact, ks0[i] = L->ks_contact;
        w[i] = fmin(m->gr[c.a[i]], m->gr[c.b[i]]);
    }
    size_t nb_old = L->nb;
    int st = mech_add_springs(m, c.n, c.a, c.b, kn0, ks0, w, BOND_CONTACT, L->x.msg, L->x.msglen);
    free(kn0), free(ks0), free(w);
    if (!st) {
        L->nb = m->nbond;
        grow_arrays(L, L->nb);
        for (size_t k = nb_old; k < L->nb; k++) {
            int64_t a = m->ba[k], b = m->bb[k];
            L->d0x[k] = L->gx0[b] - L->gx0[a], L->d0y[k] = L->gy0[b] - L->gy0[a];
            L->c0[k] = sqrt(L->d0x[k] * L->d0x[k] + L->d0y[k] * L->d0y[k]);
            L->len0[k] = m->gr[a] + m->gr[b];
            L->ds_c[k] = L->fs_c[k] = 0;
            L->nxf[k] = m->nx[k], L->nyf[k] = m->ny[k];
        }
        /* the contact's ds counts from the state where it was found */
        eval(L, L->U, L->lambda);
        for (size_t k = nb_old; k < L->nb; k++)
            L->ds_c[k] = L->ds[k];
        index_pairs(L);
        L->uv_ok = 0;
    }
    free(c.a), free(c.b);
    return st;
}

/* Contacts formed since the last look: touching pairs that are not yet
 * springs trigger a scan of the candidate margin around the deformed
 * positions (a new pattern, analysis and factorization). */
static int look_for_contacts(large_ctx *L)
{
    size_t added = 0;
    int st = scan_contacts(L, LARGE_CONTACT_MARGIN, &added);
    if (!st && added)
        L->st->contacts_formed += (long)added;
    return st;
}

/* ---- equilibrium at a fixed control ---- */

typedef struct {
    int iterations, limited;   /* iterations; steps limited in length */
    double work;               /* work of the external loads over the restoration */
} restore_info;

/* Dynamic relaxation (the explicit scheme of PFC and YADE: central
 * differences with density scaling, unit time step, Cundall's local
 * damping 0.7), the last resort of a restoration whose Newton iteration
 * stalls among the kinks of sliding contacts: from L->U, at most
 * LARGE_DR_STEPS steps, until |R| / |F| <= tol.  Masses: each dof's
 * Gershgorin row sum of the springs' stiffness (stable at unit step).
 * Under displacement control the top platen stays and lambda is its
 * reaction.  Returns the residual reached. */
static double relax_dynamic(large_ctx *L, double tol, restore_info *ri)
{
    mech_system *m = L->m;
    size_t nd = L->nd;
    double *mass = L->Ut, *v = L->du; /* scratch */
    memset(mass, 0, nd * sizeof *mass);
    memset(v, 0, nd * sizeof *v);
    for (size_t k = 0; k < L->nb; k++) {
        if (!m->active[k])
            continue;
        const int64_t *d = m->sdof + 6 * k;
        const double *bn = m->bn + 6 * k, *bs = m->bs + 6 * k;
        double kn = fmax(L->kn_t[k], m->kn[k]), ks = fmax(L->ks_e[k], fmax(L->ks_t[k], m->ks[k]));
        double sn = 0, ss = 0;
        for (int q = 0; q < 6; q++)
            if (d[q] >= 0)
                sn += fabs(bn[q]), ss += fabs(bs[q]);
        for (int p = 0; p < 6; p++)
            if (d[p] >= 0)
                mass[d[p]] += kn * fabs(bn[p]) * sn + ks * fabs(bs[p]) * ss + fabs(m->kr[k]) * 2;
    }
    for (size_t p = 0; p < m->npin; p++)
        mass[m->pin_dof[p]] += m->pin_k[p];
    int disp = L->o->control == EVENT_CONTROL_DISPLACEMENT;
    int64_t top = m->dof_top;
    double res = eval(L, L->U, L->lambda);
    for (long step = 0; step < LARGE_DR_STEPS; step++) {
        if (disp) { /* the reaction: R[top] = 0 */
            double dl = -L->R[top] / m->F[top];
            L->lambda += dl;
            for (size_t j = 0; j < nd; j++)
                L->R[j] += dl * m->F[j];
            res = norm2(L->R, nd) / fmax(norm2(L->Fext, nd), 1e-300);
        }
        if (res <= tol)
            break;
        double w = 0;
        for (size_t j = 0; j < nd; j++) {
            if ((disp && (int64_t)j == top) || !(mass[j] > 0))
                continue;
            double f = L->R[j];
            f -= LARGE_DR_DAMPING * fabs(f) * (v[j] > 0 ? 1 : v[j] < 0 ? -1 : 0);
            v[j] += f / mass[j];
            L->U[j] += v[j];
            w += L->Fext[j] * v[j];
        }
        ri->work += w;
        res = eval(L, L->U, L->lambda);
        L->st->relaxation_steps++;
    }
    return res;
}

/* The end of a restoration at the state L->U (its residual res): the
 * stats, the contacts' reference, the exact tangent of the equilibrium. */
static int restored(large_ctx *L, restore_info *ri, int it, double res)
{
    if (res > L->st->max_equilibrium_residual)
        L->st->max_equilibrium_residual = res;
    ri->iterations = it;
    accept_contacts(L);
    return apply_tangent(L, 0);
}

/* The best state of a restoration (U, lambda, its residual). */
typedef struct {
    double res, lambda;
    int it;
} restore_best;

static double back_to_best(large_ctx *L, const restore_best *b)
{
    memcpy(L->U, L->Ubest, L->nd * sizeof *L->U);
    L->lambda = b->lambda;
    return eval(L, L->U, L->lambda);
}

/* The step length of L->du capped at LARGE_STEP_FRACTION r_min of grain
 * translation. */
static double step_cap(large_ctx *L, restore_info *ri)
{
    const mech_system *m = L->m;
    double big = 0, cap = LARGE_STEP_FRACTION * L->rmin;
    for (size_t g = 0; g < L->ng; g++) {
        int64_t d = m->gdof[g];
        if (d >= 0)
            big = fmax(big, hypot(L->du[d], L->du[d + 1]));
    }
    if (big > cap)
        return ri->limited++, cap / big;
    return 1;
}

/* The Newton direction of the residual L->R into L->du (and *dlam, the
 * reaction's change under displacement control), its step length capped
 * (*alpha). */
static int newton_direction(large_ctx *L, restore_info *ri, double *dlam, double *alpha)
{
    mech_system *m = L->m;
    int st;
    if ((st = tangent_check(L)) || (st = mech_solve_rhs(m, L->R, L->du, L->x.msg, L->x.msglen)))
        return st;
    L->st->equilibrium_iterations++;
    *dlam = 0;
    if (L->o->control == EVENT_CONTROL_DISPLACEMENT) { /* keep the platen: du - c u_v */
        if ((st = unit_solve(L)))
            return st;
        double c = L->du[m->dof_top] / L->uv[m->dof_top];
        for (size_t j = 0; j < L->nd; j++)
            L->du[j] -= c * L->uv[j];
        *dlam = -c;
    }
    *alpha = step_cap(L, ri);
    return 0;
}

/* The same on the consistent tangent (a fresh LU factor of the state of
 * the last eval, at L->U); -1 when it is singular. */
static int lu_direction(large_ctx *L, restore_info *ri, double *dlam, double *alpha)
{
    const mech_system *m = L->m;
    if (lu_factor(L) || lu_solve(L, L->R, L->du))
        return -1;
    L->st->equilibrium_iterations++;
    *dlam = 0;
    if (L->o->control == EVENT_CONTROL_DISPLACEMENT) {
        double *uf = L->lu.uf;
        if (lu_solve(L, m->F, uf) || !(fabs(uf[m->dof_top]) > 0))
            return -1;
        double c = L->du[m->dof_top] / uf[m->dof_top];
        for (size_t j = 0; j < L->nd; j++)
            L->du[j] -= c * uf[j];
        *dlam = -c;
    }
    *alpha = step_cap(L, ri);
    return 0;
}

/* A step of the relaxation along L->du: it lowers the energy (E_el less
 * the loads' work, trapezoid) or the residual; halved until it does.
 * The trial state is in L->Ut, L->lambda_t; *rt its residual, *w the
 * work.  1 when a step descends. */
static int descent_step(large_ctx *L, double res, double e_cur, double alpha,
                        double dlam, double *rt, double *w)
{
    const mech_system *m = L->m;
    for (int half = 0; half <= LARGE_HALVINGS; half++) {
        for (size_t j = 0; j < L->nd; j++)
            L->Ut[j] = L->U[j] + alpha * L->du[j];
        L->lambda_t = L->lambda + alpha * dlam;
        *rt = eval(L, L->Ut, L->lambda_t);
        *w = 0;
        for (size_t j = 0; j < L->nd; j++) {
            double f0 = L->lambda * m->F[j] + (m->Fc ? m->Fc[j] : 0);
            *w += 0.5 * (f0 + L->Fext[j]) * (L->Ut[j] - L->U[j]);
        }
        if (*rt < res || L->energy - *w < e_cur)
            return 1;
        alpha *= 0.5;
    }
    return 0;
}

/* The net sideways force on the specimen after a rigid translation delta
 * of every grain along x: only the platen contacts' Coulomb forces change
 * (grain-grain springs and the platens' normal springs are blind to it,
 * the membrane's forces are fixed), each clamped to its limit. */
static double shifted_force(const large_ctx *L, double fx, double delta)
{
    const mech_system *m = L->m;
    for (size_t k = 0; k < L->nb0; k++) {
        if (!m->active[k] || !m->wall[k])
            continue;
        double b0 = m->bs[6 * k], lim = m->platen_friction * fmax(0, -L->fn[k]);
        double ft = L->fs_c[k] + m->ks0[k] * (L->ds[k] + b0 * delta - L->ds_c[k]);
        fx -= fmax(-lim, fmin(lim, ft)) * b0;
    }
    return fx;
}

/* A membrane with platen friction (docs/MODEL-boundaries.md): nothing but
 * the platen contacts holds the specimen sideways, and once most of them
 * slide (the specimen's lateral strain slips every contact but those near
 * the middle) Newton's step barely moves that mode, whose stiffness is the
 * few sticking contacts'.  The net sideways force is a monotone, piecewise
 * linear function of a rigid translation delta (shifted_force), so its root
 * is found by bisection and the grains moved by it, the mode solved
 * exactly; the rest is left to Newton.  At the last eval (L->U).  1 when
 * it moved the grains. */
static int platen_shift(large_ctx *L)
{
    const mech_system *m = L->m;
    if (m->sides != SIDES_MEMBRANE || !(m->platen_friction > 0))
        return 0;
    double fx = 0, span = 0;
    for (size_t g = 0; g < L->ng; g++)
        if (m->gdof[g] >= 0)
            fx += L->Fext[m->gdof[g]];
    for (size_t k = 0; k < L->nb0; k++)
        if (m->active[k] && m->wall[k] && m->ks0[k] > 0) /* every contact past its limit */
            span = fmax(span, (fabs(L->fs_c[k] + m->ks0[k] * (L->ds[k] - L->ds_c[k])) +
                               m->platen_friction * fabs(L->fn[k])) / m->ks0[k]);
    double lo = -2 * span - LARGE_STEP_FRACTION * L->rmin, hi = -lo;
    double flo = shifted_force(L, fx, lo), fhi = shifted_force(L, fx, hi);
    double f0 = shifted_force(L, fx, 0);
    if (!(flo > 0 && fhi < 0) || f0 == 0) /* no root in reach: a sideways mechanism */
        return 0;
    for (int it = 0; it < 200 && hi - lo > 1e-15 * (span + L->rmin); it++) {
        double mid = 0.5 * (lo + hi);
        if (shifted_force(L, fx, mid) > 0)
            lo = mid;
        else
            hi = mid;
    }
    double delta = 0.5 * (lo + hi);
    for (size_t g = 0; g < L->ng; g++)
        if (m->gdof[g] >= 0)
            L->U[m->gdof[g]] += delta;
    return 1;
}

/* The trial state of descent_step becomes the state. */
static void take_step(large_ctx *L, restore_info *ri, double w, double rt, double *res,
                      double *e_cur, int *slow)
{
    ri->work += w;
    *e_cur = L->energy;
    memcpy(L->U, L->Ut, L->nd * sizeof *L->U);
    L->lambda = L->lambda_t;
    if (platen_shift(L)) /* the membrane specimen's sideways translation */
        rt = eval(L, L->U, L->lambda), *e_cur = L->energy;
    *slow = !(rt < LARGE_SLOW * *res);
    *res = rt;
}

/* A step along the Newton direction L->du of the consistent tangent:
 * backtracking until the residual falls by a fraction of the step
 * (Armijo's rule on |R|, for which the Newton direction of the exact
 * Jacobian is a descent direction; the elastic energy is not a merit
 * function of a non-associated friction law).  As descent_step: the trial
 * in L->Ut, L->lambda_t, *rt, *w; 1 when it descends. */
static int lu_descent(large_ctx *L, double res, double alpha, double dlam, double *rt, double *w)
{
    const mech_system *m = L->m;
    for (int half = 0; half <= LARGE_LU_HALVINGS; half++) {
        for (size_t j = 0; j < L->nd; j++)
            L->Ut[j] = L->U[j] + alpha * L->du[j];
        L->lambda_t = L->lambda + alpha * dlam;
        *rt = eval(L, L->Ut, L->lambda_t);
        if (*rt <= (1 - 1e-4 * alpha) * res) {
            *w = 0;
            for (size_t j = 0; j < L->nd; j++) {
                double f0 = L->lambda * m->F[j] + (m->Fc ? m->Fc[j] : 0);
                *w += 0.5 * (f0 + L->Fext[j]) * (L->Ut[j] - L->U[j]);
            }
            return 1;
        }
        alpha *= 0.5;
    }
    return 0;
}

static void lu_off(large_ctx *L, int it)
{
    L->lu_on = 0;
    L->lu_off_it = it;
}

/* Newton on the consistent tangent from iteration it, when sliding
 * contacts exist: at once at the start of a restoration, then again
 * LARGE_LU_RETRY iterations after it went off (the symmetric tangent's
 * steps of descent carried the state through an instability, or past the
 * statuses that cycled), LARGE_LU_TRIES times at most. */
static void lu_maybe_on(large_ctx *L, int it, double res)
{
    if (L->lu_on || L->stick || L->lu_tries >= LARGE_LU_TRIES ||
        (L->lu_tries && it - L->lu_off_it < LARGE_LU_RETRY) || !sliding_contacts(L))
        return;
    L->lu_on = 1, L->lu_tries++;
    L->lu_best = res, L->lu_best_it = it;
}

/* One Newton iteration of restore on the consistent tangent (sliding
 * contacts): contacts looked for every LARGE_REFRESH_ITER iterations, a
 * fresh LU factor, a descent step.  A singular tangent or a step that
 * does not descend hands the restoration to the symmetric tangent
 * (lu_off, *slow set so that it starts with a fresh factor). */
static int lu_iteration(large_ctx *L, restore_info *ri, int it, double *res, double *e_cur,
                        int *slow)
{
    int st;
    if (it > 0 && it % LARGE_REFRESH_ITER == 0) {
        size_t nb = L->nb;
        if ((st = look_for_contacts(L)))
            return st;
        if (L->nb != nb)
            *res = eval(L, L->U, L->lambda), *e_cur = L->energy;
    }
    double dlam, alpha, rt, w;
    if (lu_direction(L, ri, &dlam, &alpha)) {
        lu_off(L, it), *slow = 1;
        return 0;
    }
    if (!lu_descent(L, *res, alpha, dlam, &rt, &w)) {
        lu_off(L, it), *slow = 1;
        *res = eval(L, L->U, L->lambda), *e_cur = L->energy;
        return 0;
    }
    take_step(L, ri, w, rt, res, e_cur, slow);
    if (rt < 0.5 * L->lu_best)
        L->lu_best = rt, L->lu_best_it = it;
    return 0;
}

/* Restore equilibrium at the current control (force: lambda fixed;
 * displacement: the top platen fixed, lambda its reaction) from L->U,
 * L->lambda: while contacts slide, Newton on the consistent tangent
 * (lu_iteration: LU, Armijo on |R|) until it stalls, again every
 * LARGE_LU_RETRY symmetric iterations (LARGE_LU_TRIES times); otherwise
 * Newton steps of descent on K + K_sigma (newton_direction, descent_step),
 * a fresh tangent when a step leaves more than LARGE_SLOW of the residual
 * (and every LARGE_REFRESH_ITER steps), the material tangent alone when
 * K + K_sigma gives no descent, sticking tangents after LARGE_STALL
 * steps without a new best, then dynamic relaxation, after which Newton
 * resumes from the relaxed state (LARGE_DR_ROUNDS relaxations at most). */
static int restore(large_ctx *L, restore_info *ri)
{
    double tol = L->o->residual_tol;
    double res = eval(L, L->U, L->lambda), e_cur = L->energy;
    memset(ri, 0, sizeof *ri);
    memset(L->flips, 0, L->nb);
    int slow = 0, last_refresh = 0, relaxed = 0, st;
    restore_best b = {res, L->lambda, 0};
    L->no_ksig = 0;
    L->stick = 0;
    L->lu_on = L->lu_tries = 0;
    memcpy(L->Ubest, L->U, L->nd * sizeof *L->U);
    for (int it = 0;; it++) {
        if (res < b.res)
            b = (restore_best){res, L->lambda, it}, memcpy(L->Ubest, L->U, L->nd * sizeof *L->U);
        if (L->lu_on && it - L->lu_best_it >= LARGE_LU_STALL) /* LU stalled: symmetric */
            lu_off(L, it), slow = 1;
        if (it - b.it >= LARGE_STALL && !L->stick) {
            /* stalled (modified Newton cycling between two states of
             * sliding contacts, whose tangent lacks the coupling mu kn of
             * their shear force to their normal motion): their elastic
             * tangent from here on, the return mapping's own iteration */
            L->stick = 1, b.it = it, slow = 1;
            res = eval(L, L->U, L->lambda);
            e_cur = L->energy;
            L->st->stick_restores++;
        }
        if (it - b.it >= LARGE_STALL && b.res <= LARGE_ACCEPT) {
            /* a cycle of statuses at a kink: the best state it reached */
            L->st->unsettled++;
            return restored(L, ri, it, back_to_best(L, &b));
        }
        if (res <= fmax(tol, L->floor))
            return restored(L, ri, it, res);
        if ((L->stick && it - b.it >= LARGE_STALL) || it >= LARGE_MAX_ITER) {
            /* Newton stalled with sticking tangents too: dynamic relaxation */
            if (res > b.res)
                back_to_best(L, &b);
            res = relax_dynamic(L, fmax(tol, L->floor), ri);
            L->st->relaxations++;
            int better = res < b.res;
            if (better)
                b = (restore_best){res, L->lambda, it}, memcpy(L->Ubest, L->U, L->nd * sizeof *L->U);
            if (res <= fmax(tol, L->floor))
                return ri->limited++, restored(L, ri, LARGE_MAX_ITER, res);
            if (++relaxed < LARGE_DR_ROUNDS && it < LARGE_MAX_ITER) {
                /* the relaxation carried the state along a long motion
                 * (lower residual or not): Newton again from there (it
                 * ends quadratically where the relaxation creeps); the
                 * best state is kept for the acceptance */
                L->stick = 0, L->lu_tries = 0, b.it = it, slow = 1;
                res = eval(L, L->U, L->lambda), e_cur = L->energy;
                continue;
            }
            it = LARGE_MAX_ITER;
            if (b.res <= LARGE_ACCEPT) { /* slow to the end: the best */
                L->st->unsettled++;
                return restored(L, ri, it, back_to_best(L, &b));
            }
            return fail_at(L, EXIT_COLLAPSE,
                           "equilibrium not restored after %d iterations (|R| / |F| = %.3g): the "
                           "specimen can no longer carry load at this control (every event so "
                           "far written)",
                           it, res);
        }
        lu_maybe_on(L, it, res); /* sliding contacts: Newton on the consistent tangent */
        if (L->lu_on) {
            if ((st = lu_iteration(L, ri, it, &res, &e_cur, &slow)))
                return st;
            continue;
        }
        if ((st = apply_tangent(L, 1)))
            return st;
        /* a fresh tangent when the last step did not halve the residual
         * (the factor's geometry or statuses are too far from this state),
         * and at least every LARGE_REFRESH_ITER iterations */
        if (it > 0 && (slow || it - last_refresh >= LARGE_REFRESH_ITER)) {
            last_refresh = it;
            if (it % (2 * LARGE_REFRESH_ITER) == 0)
                memset(L->flips, 0, L->nb); /* the pinned tangents are exact again */
            if ((st = refresh_tangent(L)) || (st = look_for_contacts(L)))
                return st;
            res = eval(L, L->U, L->lambda);
            e_cur = L->energy;
            if ((st = apply_tangent(L, 1)))
                return st;
        }
        double dlam, alpha, rt, w;
        if ((st = newton_direction(L, ri, &dlam, &alpha)))
            return st;
        if (!descent_step(L, res, e_cur, alpha, dlam, &rt, &w) && !L->no_ksig) {
            /* no descent along (K + K_sigma)^-1 R: K alone (positive
             * definite, so K^-1 R descends the springs' energy) */
            L->no_ksig = 1, slow = 1;
            res = eval(L, L->U, L->lambda);
            continue;
        }
        take_step(L, ri, w, rt, &res, &e_cur, &slow);
    }
}

/* ---- elements: state, proportional factor, rates ---- */

static int bond_is_checked(const large_ctx *L, size_t k)
{
    const mech_system *m = L->m;
    return k < L->nb0 && m->active[k] && !L->coulomb[k] && bond_checked(&m->mat, m->state[k]);
}

static int bears(const large_ctx *L, size_t k)
{
    const mech_system *m = L->m;
    if (!m->active[k])
        return 0;
    if (L->coulomb[k])
        return L->fn[k] < 0;
    return bond_bears_compression(&m->mat, m->state[k]);
}

/* Each grain's largest compressive bond force at the trial state into
 * fmax (and its bond in fbond). */
static void grain_forces(large_ctx *L, double *fmax, int64_t *fbond)
{
    const mech_system *m = L->m;
    for (size_t g = 0; g < L->ng; g++)
        fmax[g] = 0, fbond[g] = -1;
    for (size_t k = 0; k < L->nb; k++) {
        if (!bears(L, k) || !(L->fn[k] < 0))
            continue;
        int64_t e[2] = {m->ba[k], m->bb[k]};
        for (int i = 0; i < 2; i++)
            if (e[i] >= 0 && -L->fn[k] > fmax[e[i]])
                fmax[e[i]] = -L->fn[k], fbond[e[i]] = (int64_t)k;
    }
}

static double grain_factor(const large_ctx *L, size_t g, double fmax)
{
    const mech_system *m = L->m;
    if (m->gdof[g] < 0 || !grain_checked(&m->mat, m->fractured[g]))
        return INFINITY;
    double f = grain_load_factor(&m->mat, m->gr[g], fmax);
    return m->fractured[g] ? f * grain_strength_factor(&m->mat, m->fractured[g]) : f;
}

static double bond_factor(const large_ctx *L, size_t k)
{
    const mech_system *m = L->m;
    double W = m->width[k];
    return bond_load_factor_n(&m->mat, L->fn[k] / W, fabs(L->fs[k]) / W, m->wall[k],
                              m->state[k] == BOND_SHEAR ? m->shear_failures[k] : 0);
}

/* The most overloaded element at the trial state (proportional factor
 * below 1 - LARGE_BEYOND): *kind 0 bond, 1 grain; 0 when none. */
static int beyond(large_ctx *L, double *fmax, int64_t *fbond, int *kind, size_t *id)
{
    double best = 1 - LARGE_BEYOND;
    int found = 0;
    for (size_t k = 0; k < L->nb0; k++) {
        if (!bond_is_checked(L, k))
            continue;
        double f = bond_factor(L, k);
        if (f < best)
            best = f, *kind = 0, *id = k, found = 1;
    }
    grain_forces(L, fmax, fbond);
    for (size_t g = 0; g < L->ng; g++) {
        double f = grain_factor(L, g, fmax[g]);
        if (f < best)
            best = f, *kind = 1, *id = g, found = 1;
    }
    return found;
}

/* The increment t >= 0 of the control that brings the next element to
 * its envelope along the unit rate (L->uv scaled to the control):
 * *kind, *id; INFINITY when none can fail. */
static double next_failure(large_ctx *L, double scale, int *kind, size_t *id)
{
    mech_system *m = L->m;
    const bond_material *mat = &m->mat;
    double best = INFINITY;
    for (size_t g = 0; g < L->ng; g++)
        L->lam_g[g] = INFINITY;
    for (size_t k = 0; k < L->nb; k++) {
        if (k < L->nb0)
            L->lam_b[k] = INFINITY;
        if (!m->active[k])
            continue;
        double dnv, dsv;
        mech_spring_disp(m, k, L->uv, &dnv, &dsv);
        dnv *= scale, dsv *= scale;
        double fnv = L->kn_t[k] * dnv, fsv = L->ks_t[k] * dsv;
        if (bears(L, k)) { /* Eq. 3 along the increment */
            int64_t e[2] = {m->ba[k], m->bb[k]};
            for (int i = 0; i < 2; i++) {
                int64_t g = e[i];
                if (g < 0 || m->gdof[g] < 0 || !grain_checked(mat, m->fractured[g]))
                    continue;
                double sf = m->fractured[g] ? grain_strength_factor(mat, m->fractured[g]) : 1;
                double lg = grain_load_factor_affine(mat, m->gr[g], -L->fn[k] / sf, -fnv / sf, 0);
                if (lg < L->lam_g[g])
                    L->lam_g[g] = lg;
            }
        }
        if (!bond_is_checked(L, k))
            continue;
        double W = m->width[k];
        L->lam_b[k] = bond_load_factor_affine(mat, L->fn[k] / W, L->fs[k] / W, fnv / W, fsv / W,
                                              m->wall[k], 0);
        if (L->lam_b[k] < best)
            best = L->lam_b[k], *kind = 0, *id = k;
    }
    for (size_t g = 0; g < L->ng; g++)
        if (L->lam_g[g] < best)
            best = L->lam_g[g], *kind = 1, *id = g;
    return best;
}

/* ---- records ---- */

/* The stream's springs only, for the record keeping of events.c. */
static void stream_bonds(large_ctx *L) { L->m->nbond = L->nb0; }
static void all_bonds(large_ctx *L) { L->m->nbond = L->nb; }

static void state_rec(large_ctx *L, event_rec *r)
{
    const mech_system *m = L->m;
    r->lambda = L->lambda;
    r->total = 1;
    loop_kinematics(m, L->U, 1.0, r);
    double fa = m->dof_top >= 0 ? -(L->lambda * m->F[m->dof_top] + (m->Fc ? m->Fc[m->dof_top] : 0))
                                : 0;
    double fl = m->dof_right >= 0
                    ? -(L->lambda * m->F[m->dof_right] + (m->Fc ? m->Fc[m->dof_right] : 0))
                    : 0;
    r->sigma_axial = fa / L->W;
    /* a membrane: its pressure (assemble --sides membrane) */
    r->sigma_lateral = m->sides == SIDES_MEMBRANE ? L->lambda * m->mem_ramp + m->mem_held
                                                  : fl / L->H;
}

static void element_state(large_ctx *L, int kind, size_t id, const int64_t *fbond, event_rec *r)
{
    const mech_system *m = L->m;
    memset(r, 0, sizeof *r);
    state_rec(L, r);
    r->kind = kind;
    r->element = (long)id;
    if (kind == 0) {
        double W = m->width[id];
        r->mode = bond_failure_mode(&m->mat, L->fn[id] / W, fabs(L->fs[id]) / W, m->wall[id]);
        r->x = m->cx[id], r->y = m->cy[id];
        r->angle = event_angle(-m->ny[id], m->nx[id]);
    } else {
        int64_t k = fbond[id];
        r->mode = MODE_GRAIN;
        r->x = L->xc[id], r->y = L->yc[id];
        r->angle = k >= 0 ? event_angle(m->nx[k], m->ny[k]) : 0;
    }
}

static void overlap(large_ctx *L)
{
    const mech_system *m = L->m;
    double worst = L->st->max_overlap_ratio;
    for (size_t k = 0; k < L->nb; k++) {
        if (!m->active[k] || m->bb[k] < 0)
            continue;
        int64_t a = m->ba[k], b = m->bb[k];
        double dist = hypot(L->xc[b] - L->xc[a], L->yc[b] - L->yc[a]);
        double ov = (m->gr[a] + m->gr[b] - dist) / fmin(m->gr[a], m->gr[b]);
        if (ov > worst)
            worst = ov;
    }
    L->st->max_overlap_ratio = worst;
}

/* Record r; 1 when a stop rule fired (or the event limit: 2). */
static int record(large_ctx *L, run_record *rr, event_rec *r)
{
    put_geometry(L); /* contact points and normals of this state (K's values only) */
    if (r->kind == 0 && r->mode != MODE_INSTABILITY)
        r->x = L->m->cx[r->element], r->y = L->m->cy[r->element],
        r->angle = event_angle(-L->m->ny[r->element], L->m->nx[r->element]);
    L->x.u = L->U;
    stream_bonds(L);
    long e = loop_record_event(&L->x, rr, r);
    loop_progress(&L->x, rr, e, r);
    int stop = loop_stop_rule(&L->x, rr, e, r);
    all_bonds(L);
    overlap(L);
    return stop;
}

/* ---- the instability record ---- */

typedef struct {
    int64_t *event, *grain, *moved;
    double *energy, *drop;
    size_t n, cap;
} instab_log;

static void instab_push(instab_log *g, long event, int64_t grain, double energy, double drop,
                        int64_t moved)
{
    if (g->n == g->cap) {
        g->cap = 2 * g->cap + 16;
        g->event = xrealloc(g->event, g->cap * sizeof *g->event);
        g->grain = xrealloc(g->grain, g->cap * sizeof *g->grain);
        g->moved = xrealloc(g->moved, g->cap * sizeof *g->moved);
        g->energy = xrealloc(g->energy, g->cap * sizeof *g->energy);
        g->drop = xrealloc(g->drop, g->cap * sizeof *g->drop);
    }
    g->event[g->n] = event, g->grain[g->n] = grain, g->moved[g->n] = moved;
    g->energy[g->n] = energy, g->drop[g->n] = drop;
    g->n++;
}

/* Restore equilibrium after a change at a fixed control; an instability
 * (limited steps, or more than LARGE_PLAIN_ITER iterations) is recorded as
 * its own event.  *stop from the stop rules. */
static int settle(large_ctx *L, run_record *rr, instab_log *il, double *U0, int *stop)
{
    const mech_system *m = L->m;
    memcpy(U0, L->U, L->nd * sizeof *U0);
    double lam0 = L->lambda, e0 = (eval(L, L->U, L->lambda), L->energy);
    restore_info ri;
    int st = restore(L, &ri);
    if (st)
        return st;
    *stop = 0;
    if (!ri.limited && ri.iterations <= LARGE_PLAIN_ITER)
        return 0;
    /* the motion at this control: grains moved, the one that moved most */
    int64_t most = -1, moved = 0;
    double far = 0;
    for (size_t g = 0; g < L->ng; g++) {
        int64_t d = m->gdof[g];
        if (d < 0)
            continue;
        double s = hypot(L->U[d] - U0[d], L->U[d + 1] - U0[d + 1]);
        moved += s > LARGE_MOVED * m->gr[g];
        if (s > far)
            far = s, most = (int64_t)g;
    }
    double released = e0 + ri.work - L->energy;
    event_rec r;
    memset(&r, 0, sizeof r);
    state_rec(L, &r);
    r.kind = 2;
    r.mode = MODE_INSTABILITY;
    r.element = (long)most;
    r.x = most >= 0 ? L->xc[most] : 0, r.y = most >= 0 ? L->yc[most] : 0;
    r.angle = 0;
    L->st->instability_events++;
    L->st->energy_released += released;
    *stop = record(L, rr, &r);
    instab_push(il, (long)rr->nev, most, released, lam0 - L->lambda, moved);
    return 0;
}

static void write_instabilities(dem_stream *out, const instab_log *il)
{
    dem_section *s = dem_new_section(out, "instabilities",
                                     "event:i grain:i energy:f force_drop:f grains_moved:i", il->n);
    for (size_t i = 0; i < il->n; i++) {
        DEM_I(s, i, 0) = il->event[i];
        DEM_I(s, i, 1) = il->grain[i];
        DEM_F(s, i, 2) = il->energy[i];
        DEM_F(s, i, 3) = il->drop[i];
        DEM_I(s, i, 4) = il->moved[i];
    }
}

/* ---- the loop ---- */

static int double_cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median_kn0(const mech_system *m, size_t nb)
{
    double *v = xcalloc(nb ? nb : 1, sizeof *v);
    size_t n = 0;
    for (size_t k = 0; k < nb; k++)
        if (m->active[k] && m->bb[k] >= 0)
            v[n++] = m->kn0[k];
    double med = 0;
    if (n) {
        qsort(v, n, sizeof *v, double_cmp);
        med = v[n / 2];
    }
    free(v);
    return med;
}

static int large_init(large_ctx *L)
{
    mech_system *m = L->m;
    L->nd = m->ndof, L->ng = m->ngrain, L->nb0 = L->nb = m->nbond;
    L->H = m->box_height, L->W = m->box_width;
    L->gx0 = m->gx, L->gy0 = m->gy;
    size_t ng1 = L->ng ? L->ng : 1, nd1 = L->nd ? L->nd : 1;
    L->xc = xcalloc(ng1, sizeof *L->xc), L->yc = xcalloc(ng1, sizeof *L->yc);
    memcpy(L->xc, L->gx0, L->ng * sizeof *L->xc);
    memcpy(L->yc, L->gy0, L->ng * sizeof *L->yc);
    m->gx = L->xc, m->gy = L->yc;
    L->U = xcalloc(nd1, sizeof *L->U), L->Ut = xcalloc(nd1, sizeof *L->Ut);
    L->Ubest = xcalloc(nd1, sizeof *L->Ubest);
    L->R = xcalloc(nd1, sizeof *L->R), L->du = xcalloc(nd1, sizeof *L->du);
    L->uv = xcalloc(nd1, sizeof *L->uv), L->Fext = xcalloc(nd1, sizeof *L->Fext);
    L->lam_b = xcalloc(L->nb0 ? L->nb0 : 1, sizeof *L->lam_b);
    L->lam_g = xcalloc(ng1, sizeof *L->lam_g);
    grow_arrays(L, L->nb);
    /* the Coulomb contacts' reference: none yet (a stream whose springs
     * are contacts already starts from fs = 0 at the packed state) */
    memset(L->ds_c, 0, L->nb * sizeof *L->ds_c);
    memset(L->fs_c, 0, L->nb * sizeof *L->fs_c);
    L->rmin = INFINITY;
    for (size_t g = 0; g < L->ng; g++)
        if (m->gdof[g] >= 0)
            L->rmin = fmin(L->rmin, m->gr[g]);
    for (size_t k = 0; k < L->nb; k++) {
        int64_t a = m->ba[k], b = m->bb[k];
        L->d0x[k] = b >= 0 ? L->gx0[b] - L->gx0[a] : 0;
        L->d0y[k] = b >= 0 ? L->gy0[b] - L->gy0[a] : 0;
        L->c0[k] = L->len0[k] = sqrt(L->d0x[k] * L->d0x[k] + L->d0y[k] * L->d0y[k]);
        L->nxf[k] = m->nx[k], L->nyf[k] = m->ny[k];
    }
    /* a contact between grains that meet: the median grain bond's Kn0
     * times the contact stiffness; frictional: Ks = Kn G / E, mu; the
     * paper's rules: frictionless */
    L->kn_contact = m->mat.contact_stiffness * median_kn0(m, L->nb);
    L->ks_contact = m->mat.model == BOND_MODEL_FRICTIONAL ? L->kn_contact * m->mat.G / m->mat.E : 0;
    index_pairs(L);
    eval(L, L->U, 0);
    size_t added;
    int st = scan_contacts(L, LARGE_CONTACT_MARGIN, &added);
    L->st->contacts_formed = 0; /* the candidates of the packed state are not contacts formed */
    return st;
}

/* A membrane (assemble --sides membrane) put on the deformed boundary of
 * the last eval: its grains, tributary lengths and forces found again
 * (mech_membrane_update), the unit solve stale.  0 without a membrane. */
static int membrane_on_boundary(large_ctx *L)
{
    mech_system *m = L->m;
    if (m->sides != SIDES_MEMBRANE)
        return 0;
    L->uv_ok = 0;
    return mech_membrane_update(m, L->xc, L->yc, L->ytop, L->x.msg, L->x.msglen);
}

/* The platen contacts' stats at the last state (event_stats). */
static void platen_stats(large_ctx *L)
{
    mech_system *m = L->m;
    event_stats *st = L->st;
    st->platen_friction = m->platen_friction > 0;
    if (!st->platen_friction)
        return;
    eval(L, L->U, L->lambda);
    for (size_t k = 0; k < L->nb0; k++) {
        if (!m->active[k] || !m->wall[k] || !(L->fn[k] < 0))
            continue;
        double r = fabs(L->fs[k]) / (m->platen_friction * -L->fn[k]);
        st->platen_contacts++;
        st->platen_sliding += r >= 1 - 1e-12;
        st->max_platen_friction_ratio = fmax(st->max_platen_friction_ratio, r);
    }
}

static void large_free(large_ctx *L)
{
    free(L->xc), free(L->yc), free(L->U), free(L->Ubest), free(L->Ut), free(L->R), free(L->du), free(L->uv);
    free(L->Fext), free(L->lam_b), free(L->lam_g), free(L->d0x), free(L->d0y), free(L->c0), free(L->len0);
    free(L->dn), free(L->ds), free(L->fn), free(L->fs), free(L->ds_c), free(L->fs_c);
    free(L->kn_t), free(L->ks_t), free(L->ks_e), free(L->nxf), free(L->nyf), free(L->coulomb), free(L->flips), free(L->slide), free(L->pairs), free(L->ksig);
    free(L->gnx), free(L->gny), free(L->gdist), free(L->gcx), free(L->gcy);
    lu_drop(&L->lu);
    free(L->x.chg), free(L->x.chg_kn), free(L->x.chg_ks), free(L->x.gstart), free(L->x.ginc);
}

/* One failure and its cascade at the control reached: record, degrade,
 * restore (instabilities recorded), then every element beyond its
 * envelope in turn.  *stop from the stop rules. */
static int fail_and_cascade(large_ctx *L, run_record *rr, instab_log *il, double *U0,
                            double *fmax, int64_t *fbond, int kind, size_t id, int *stop)
{
    int st = 0, first = 1;
    while (!*stop) {
        event_rec r;
        grain_forces(L, fmax, fbond);
        element_state(L, kind, id, fbond, &r);
        *stop = record(L, rr, &r);
        L->st->cascade_events += !first;
        if (*stop)
            break;
        L->x.u = L->U;
        stream_bonds(L);
        st = loop_degrade(&L->x, &r);
        all_bonds(L);
        if (st)
            return st;
        L->uv_ok = 0;
        if ((st = settle(L, rr, il, U0, stop)) || *stop)
            break;
        first = 0;
        if (!beyond(L, fmax, fbond, &kind, &id))
            break;
    }
    return st;
}

dem_status events_run_updated(mech_system *m, const event_options *o, dem_stream *out,
                              event_stats *st, char *msg, size_t msglen)
{
    memset(st, 0, sizeof *st);
    st->updated = 1;
    st->stability_min_mu = st->stability_last_mu = INFINITY;
    st->affine = m->Fc != NULL;
    large_ctx L = {.m = m, .o = o, .st = st};
    L.x = (loop_ctx){.m = m, .o = o, .st = st, .msg = msg, .msglen = msglen};
    m->correction_tol = 0; /* every solve a full one on the current factor */
    const double *gx0 = m->gx, *gy0 = m->gy;
    int status = 0;
    if (o->control == EVENT_CONTROL_DISPLACEMENT && m->dof_top < 0)
        status = fail_at(&L, EXIT_USAGE,
                         "--control displacement drives the top platen, which is held under "
                         "--loading %s",
                         mech_loading_name(m->loading));
    if (!status)
        status = large_init(&L);
    stream_bonds(&L);
    loop_incidence(&L.x); /* the stream's springs: grain fractures */
    all_bonds(&L);
    size_t ng1 = L.ng ? L.ng : 1;
    double *fmax = xcalloc(ng1, sizeof *fmax), *U0 = xcalloc(L.nd ? L.nd : 1, sizeof *U0);
    int64_t *fbond = xcalloc(ng1, sizeof *fbond);
    instab_log il = {0};
    run_record rr;
    stream_bonds(&L);
    loop_record_init(&rr, m, o);
    all_bonds(&L);
    st->stop = EVENT_STOP_RUNNING;
    int stop = 0, disp = o->control == EVENT_CONTROL_DISPLACEMENT;
    /* the held part first (confined): equilibrium under F_c at lambda 0,
     * the platens free (the laboratory's confinement before the axial
     * drive), its cascade; then the control */
    event_options o_held = *o;
    o_held.control = EVENT_CONTROL_FORCE;
    L.o = &o_held;
    if (!status)
        status = settle(&L, &rr, &il, U0, &stop);
    L.o = o;
    while (!status && !stop) {
        if (o->max_events > 0 && (long)rr.nev >= o->max_events) {
            st->stop = EVENT_STOP_EVENTS;
            break;
        }
        int kind;
        size_t id;
        if (beyond(&L, fmax, fbond, &kind, &id)) { /* a failure at this control */
            status = fail_and_cascade(&L, &rr, &il, U0, fmax, fbond, kind, id, &stop);
            continue;
        }
        /* a fresh tangent once the normals turned by --geometry-tol */
        put_geometry(&L);
        st->geometry_updates++;
        if ((status = membrane_on_boundary(&L)))
            break;
        if ((o->geometry_tol <= 0 || turn_since_factor(&L) > o->geometry_tol) &&
            (status = refresh_tangent(&L)))
            break;
        if ((status = look_for_contacts(&L)) || (status = unit_solve(&L)))
            break;
        eval(&L, L.U, L.lambda);
        if ((status = apply_tangent(&L, 0)) || (status = unit_solve(&L)))
            break;
        double scale = disp ? 1 / -L.uv[m->dof_top] : 1; /* rates per unit of the control */
        double t0 = dem_seconds();
        double t = next_failure(&L, scale, &kind, &id);
        st->t_search += dem_seconds() - t0;
        double cap = disp && o->max_increment > 0 ? o->max_increment * L.H : INFINITY;
        if (!isfinite(t) && !isfinite(cap)) {
            st->stop = EVENT_STOP_NO_FAILURE;
            fail_at(&L, 0, "no element can fail under this load pattern");
            break;
        }
        int step_only = t > cap;
        if (step_only)
            t = cap, st->increments++;
        for (size_t j = 0; j < L.nd; j++)
            L.U[j] += t * scale * L.uv[j];
        L.lambda += t * scale;
        if ((status = settle(&L, &rr, &il, U0, &stop)) || stop)
            break;
        if (!step_only)
            status = fail_and_cascade(&L, &rr, &il, U0, fmax, fbond, kind, id, &stop);
    }
    if (stop == 2)
        st->stop = EVENT_STOP_EVENTS;
    if (status && status != EXIT_COLLAPSE)
        st->stop = EVENT_STOP_ERROR;
    else if (status == EXIT_COLLAPSE)
        st->stop = EVENT_STOP_COLLAPSE;
    if (o->progress == 1 && rr.nev && o->progress_fn)
        o->progress_fn(o->progress_arg, "", EVENT_PROGRESS_END);
    stream_bonds(&L);
    loop_final_frames(&L.x, &rr);
    st->events = (long)rr.nev;
    st->first_failure_load_fraction = loop_first_failure_fraction(&rr, st);
    loop_write_output(&L.x, out, rr.ev, rr.nev, rr.fr, rr.nfr);
    write_instabilities(out, &il);
    /* the largest share of instability events one grain moved most in */
    if (il.n) {
        long *cnt = xcalloc(ng1, sizeof *cnt), best = 0;
        for (size_t i = 0; i < il.n; i++)
            if (il.grain[i] >= 0 && ++cnt[il.grain[i]] > best)
                best = cnt[il.grain[i]];
        st->instability_max_grain_share = (double)best / (double)il.n;
        free(cnt);
    }
    for (size_t k = 0; k < L.nb; k++)
        st->contacts += m->active[k] && (k >= L.nb0 ? L.dn[k] < 0 : m->state[k] == BOND_CONTACT);
    platen_stats(&L);
    loop_record_free(&rr);
    m->gx = gx0, m->gy = gy0;
    free(il.event), free(il.grain), free(il.moved), free(il.energy), free(il.drop);
    free(fmax), free(fbond), free(U0);
    large_free(&L);
    return status;
}
