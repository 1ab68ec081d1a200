/* What the dynamics tests share: a failed step is a failed check (with
 * its message), never silent; classical RK4, the yaw-pitch arm's Lagrange
 * equations and the full FE static sag as references; the four-bar of
 * fourbar_ref.h as a model. */
#ifndef FLEXCMS_DYN_TEST_UTIL_H
#define FLEXCMS_DYN_TEST_UTIL_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "flexcms/dyn.h"
#include "flexcms/fe.h"
#include "flexcms/sparse.h"
#include "fourbar_ref.h"
#include "fx_test.h"

static inline void dyn_test_step_failed(fx_ctx *ctx)
{
    fx_test_report(ctx, "step failed");
    fx_test_fails++;
    fx_ctx_clear(ctx);
}

/* Classical RK4 for y' = f(p, t, y) (n <= 8) from t over T in steps. */
typedef void dyn_test_rhs(const void *p, double t, const double *y, double *dy);

static inline void dyn_test_rk4(dyn_test_rhs *f, const void *p, int n, double t, double *y,
                                double T, int steps)
{
    const double h = T / steps;
    for (int k = 0; k < steps; k++, t += h) {
        double k1[8], k2[8], k3[8], k4[8], u[8];
        f(p, t, y, k1);
        for (int i = 0; i < n; i++) u[i] = y[i] + 0.5 * h * k1[i];
        f(p, t + 0.5 * h, u, k2);
        for (int i = 0; i < n; i++) u[i] = y[i] + 0.5 * h * k2[i];
        f(p, t + 0.5 * h, u, k3);
        for (int i = 0; i < n; i++) u[i] = y[i] + h * k3[i];
        f(p, t + h, u, k4);
        for (int i = 0; i < n; i++) y[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    }
}

/* Yaw-pitch arm: link 1 turns about the vertical z0 (th1), link 2 (mass
 * m2, centre c2 along it) pitches about a horizontal axis at a1 from z0
 * (th2 up from the horizontal).  With rho = a1 + c2 cos th2 the
 * horizontal distance of link 2's centre, link 2's body angular velocity
 * (th1' sin th2, th1' cos th2, th2') along its axis, the transverse axis
 * and the pitch axis, and I1 link 1's inertia about z0, T and V give
 *   M11 = I1 + m2 rho^2 + Ia sin^2 th2 + It cos^2 th2,  M22 = m2 c2^2 + Ip,
 *   V = m2 g c2 sin th2,
 *   M11 th1'' + dM th1' th2' = tau1,
 *   M22 th2'' - dM th1'^2 / 2 + m2 g c2 cos th2 = tau2,
 *   dM = dM11/dth2 = -2 m2 rho c2 sin th2 + 2 (Ia - It) sin th2 cos th2,
 * with tau1 = 0.5 sin 2t, tau2 = -0.2 th2' (a damper), or th1 = 0.8 sin 2t
 * prescribed.  y = (th1, th2, th1', th2'). */
typedef struct dyn_test_arm {
    double I1, m2, a1, c2, Ia, It, Ip, g;
    int prescribed;
} dyn_test_arm;

static inline void dyn_test_arm_rhs(const void *p, double t, const double *y, double *dy)
{
    const dyn_test_arm *r = p;
    const double s = sin(y[1]), c = cos(y[1]), rho = r->a1 + r->c2 * c;
    const double M11 = r->I1 + r->m2 * rho * rho + r->Ia * s * s + r->It * c * c;
    const double M22 = r->m2 * r->c2 * r->c2 + r->Ip;
    const double dM = -2 * r->m2 * rho * r->c2 * s + 2 * (r->Ia - r->It) * s * c;
    const double tau1 = 0.5 * sin(2 * t), tau2 = -0.2 * y[3];
    dy[0] = y[2];
    dy[1] = y[3];
    dy[2] = r->prescribed ? -3.2 * sin(2 * t) : (tau1 - dM * y[2] * y[3]) / M11;
    dy[3] = (tau2 + 0.5 * dM * y[2] * y[2] - r->m2 * r->g * r->c2 * c) / M22;
}

/* Joins body b of m to the ground by a joint "name" of type jt (axis: its
 * direction or NULL) between the ground point "name.0" at the origin and
 * b's point "name.1" at its frame origin; *j (may be NULL) the joint.  0,
 * the status printed, on failure. */
static inline int dyn_test_pin(dyn_model *m, size_t b, dyn_joint_type jt, const char *name,
                               const double *axis, size_t *j, fx_ctx *ctx)
{
    const double z[3] = {0, 0, 0};
    char n0[64], n1[64];
    snprintf(n0, sizeof n0, "%s.0", name);
    snprintf(n1, sizeof n1, "%s.1", name);
    size_t p0, p1;
    if (dyn_add_point(m, 0, n0, z, &p0, ctx) || dyn_add_point(m, b, n1, z, &p1, ctx) ||
        dyn_add_joint(m, jt, name, p0, p1, axis, j, ctx)) {
        fx_test_report(ctx, name);
        fx_ctx_clear(ctx);
        return 0;
    }
    return 1;
}

/* A simulation of m with step h and rho_inf, the other options default;
 * NULL (a failed check) if m does not assemble. */
static inline dyn_sim *dyn_test_sim(dyn_model *m, double h, double rho_inf, fx_ctx *ctx)
{
    dyn_opts o;
    dyn_opts_default(&o);
    o.h = h;
    o.rho_inf = rho_inf;
    dyn_sim *s = NULL;
    EXPECT_OK(ctx, dyn_sim_create(&s, m, &o, ctx));
    return s;
}

/* Steps s to time t; 0 (a failed check) if a step fails. */
static inline int dyn_test_advance(dyn_sim *s, double t, fx_ctx *ctx)
{
    while (dyn_sim_time(s) < t - 1e-10)
        if (dyn_sim_step(s, t, ctx)) {
            dyn_test_step_failed(ctx);
            return 0;
        }
    return 1;
}

/* The rotation matrix (column-major) of the unit quaternion e. */
static inline void dyn_test_rot(const double e[4], double A[9])
{
    const double e0 = e[0], e1 = e[1], e2 = e[2], e3 = e[3];
    const double R[9] = {e0 * e0 + e1 * e1 - e2 * e2 - e3 * e3, 2 * (e1 * e2 + e0 * e3),
                         2 * (e1 * e3 - e0 * e2), 2 * (e1 * e2 - e0 * e3),
                         e0 * e0 - e1 * e1 + e2 * e2 - e3 * e3, 2 * (e2 * e3 + e0 * e1),
                         2 * (e1 * e3 + e0 * e2), 2 * (e2 * e3 - e0 * e1),
                         e0 * e0 - e1 * e1 - e2 * e2 + e3 * e3};
    memcpy(A, R, sizeof R);
}

/* A body turned by the quaternion quat: quat normalised into e, its
 * rotation A, and the gravity g (global) in the body frame, gb = A' g. */
static inline void dyn_test_turned(const double quat[4], const double g[3], double e[4],
                                   double A[9], double gb[3])
{
    double qn = 0.0;
    for (int i = 0; i < 4; i++) qn += quat[i] * quat[i];
    for (int i = 0; i < 4; i++) e[i] = quat[i] / sqrt(qn);
    dyn_test_rot(e, A);
    for (int i = 0; i < 3; i++) gb[i] = A[3 * i] * g[0] + A[3 * i + 1] * g[1] + A[3 * i + 2] * g[2];
}

/* The full FE static displacement of sys under the gravity gb (body
 * frame) with node clamp held: K_ii u_i = (M g)_i over every equation i but
 * the clamp's, one Cholesky solve.  nd values (0 at the clamp); NULL, a
 * failed check, on failure. */
static inline double *dyn_test_static_sag(const fe_system *sys, long clamp, const double gb[3],
                                          fx_ctx *ctx)
{
    const size_t nd = fe_system_ndof(sys);
    double *gf = calloc(nd, sizeof *gf), *f = calloc(nd, sizeof *f), *fi = calloc(nd, sizeof *fi);
    double *u = calloc(nd, sizeof *u);
    fx_idx *keep = calloc(nd, sizeof *keep);
    cholmod_sparse *Kii = NULL;
    fx_chol *F = NULL;
    size_t ni = 0;
    int ok = gf && f && fi && u && keep;
    for (size_t e = 0; ok && e < nd; e++) {
        const int c = fe_system_dof_comp(sys, e);
        if (c <= 3) gf[e] = gb[c - 1];
        if (fe_system_dof_node(sys, e) != clamp) keep[ni++] = (fx_idx)e;
    }
    ok = ok && fx_sparse_mult(fe_system_M(sys), 0, 1.0, gf, nd, 0.0, f, nd, 1, ctx) == FX_OK;
    for (size_t k = 0; ok && k < ni; k++) fi[k] = f[keep[k]];
    ok = ok &&
         fx_sparse_submatrix(fe_system_K(sys), keep, (fx_idx)ni, keep, (fx_idx)ni, &Kii, ctx) ==
             FX_OK &&
         fx_chol_create(&F, Kii, "K_ii", NULL, ctx) == FX_OK &&
         fx_chol_solve(F, fi, ni, 1, ctx) == FX_OK;
    for (size_t k = 0; ok && k < ni; k++) u[keep[k]] = fi[k];
    fx_chol_destroy(&F, ctx);
    fx_sparse_free(&Kii, ctx);
    free(gf);
    free(f);
    free(fi);
    free(keep);
    if (!ok) {
        fx_test_report(ctx, "static FE solution");
        fx_test_fails++;
        fx_ctx_clear(ctx);
        free(u);
        return NULL;
    }
    return u;
}

/* Options of a flexible body clamped at node, critically damped in every
 * mode (it comes to rest in its static deflection). */
static inline dyn_flex_opts dyn_test_clamped_critical(long node)
{
    dyn_flex_opts fo = {0};
    fo.ref = DYN_REF_CLAMPED;
    fo.node_a = node;
    fo.rediag = 1;
    fo.damping = DYN_DAMP_MODAL;
    fo.zeta[0] = 1.0;
    fo.nzeta = 1;
    return fo;
}

/* Options of a flexible link with a pinned frame from node 1 to node_b,
 * rediagonalised, nmodes elastic modes (0: all). */
/* Flexible-body options of a link clamped at node 1 (its frame on that
 * node), re-diagonalized, with the damping given. */
static inline dyn_flex_opts dyn_test_clamped(dyn_damping_kind damping)
{
    dyn_flex_opts fo = {0};
    fo.ref = DYN_REF_CLAMPED;
    fo.node_a = 1;
    fo.rediag = 1;
    fo.damping = damping;
    return fo;
}

/* Welds node 1 of body b to the ground's origin (a fixed joint "clamp"). */
static inline void dyn_test_clamp(dyn_model *m, size_t b, fx_ctx *ctx)
{
    const double z[3] = {0, 0, 0};
    size_t pg, pb;
    EXPECT_OK(ctx, dyn_add_point(m, 0, "wall", z, &pg, ctx));
    EXPECT_OK(ctx, dyn_add_node_point(m, b, "root", 1, &pb, ctx));
    EXPECT_OK(ctx, dyn_add_joint(m, DYN_FIXED, "clamp", pg, pb, NULL, NULL, ctx));
}

static inline dyn_flex_opts dyn_test_pinned(long node_b, size_t nmodes)
{
    dyn_flex_opts fo = {0};
    fo.ref = DYN_REF_PINNED;
    fo.node_a = 1;
    fo.node_b = node_b;
    fo.rediag = 1;
    fo.nmodes = nmodes;
    return fo;
}

/* How dyn_test_fourbar builds the links and drives the crank. */
typedef struct dyn_test_fb {
    const char *torque, *motion;   /* on the crank joint A1, or NULL             */
    int rough;                     /* poses at rounded angles, the coupler off its
                                      joint: the assembly must find the exact ones */
    red_body *flex[3];             /* crank, coupler, rocker: a flexible body
                                      (taken), NULL for a uniform rigid rod      */
    dyn_flex_opts fo[3];           /* of the flexible ones; joined at node_a, node_b */
} dyn_test_fb;

/* The four-bar of f at crank angle a2: links "crank", "coupler", "rocker"
 * with frames at their proximal joints and x along them, revolute joints
 * A1 (O2 to crank, at a2 and at rest unless driven by motion), B, C and D
 * (rocker to O4), gravity f->gy.  b (may be NULL): the bodies.  NULL, the
 * status printed, on failure. */
static inline dyn_model *dyn_test_fourbar(const fb_ref *f, double a2, dyn_test_fb *o,
                                          size_t b[3], fx_ctx *ctx)
{
    double a3, a4;
    fb_pos(f, a2, &a3, &a4);
    const double l[3] = {f->l2, f->l3, f->l4}, ms[3] = {f->m2, f->m3, f->m4};
    const char *names[3] = {"crank", "coupler", "rocker"};
    double ang[3] = {a2, a3, a4};
    double org[3][2] = {{0, 0}, {f->l2 * cos(a2), f->l2 * sin(a2)}, {f->l1, 0}};
    if (o->rough) {
        for (int i = 0; i < 3; i++) ang[i] = round(ang[i] * 10) / 10;
        org[1][0] += 0.01;
        org[1][1] -= 0.01;
    }
    const int flex[3] = {o->flex[0] != NULL, o->flex[1] != NULL, o->flex[2] != NULL};
    dyn_model *m = NULL;
    size_t bb[3], p[8], j;
    int ok = dyn_model_create(&m, 2, ctx) == FX_OK;
    for (int i = 0; i < 3 && ok; i++) {
        dyn_pose pose = {{org[i][0], org[i][1], 0}, ang[i], {0}};
        const dyn_rigid r = {ms[i], {l[i] / 2, 0, 0}, ms[i] * l[i] * l[i] / 12, {0}};
        ok = (flex[i] ? dyn_add_flexible(m, names[i], &o->flex[i], &o->fo[i], &pose, &bb[i], ctx)
                      : dyn_add_rigid(m, names[i], &r, &pose, &bb[i], ctx)) == FX_OK;
    }
    const double z[3] = {0, 0, 0}, o4[3] = {f->l1, 0, 0}, g[3] = {0, f->gy, 0};
    ok = ok && dyn_add_point(m, 0, "O2", z, &p[0], ctx) == FX_OK &&
         dyn_add_point(m, 0, "O4", o4, &p[1], ctx) == FX_OK;
    for (int i = 0; i < 3 && ok; i++) {
        char n0[16], n1[16];
        snprintf(n0, sizeof n0, "%s.0", names[i]);
        snprintf(n1, sizeof n1, "%s.1", names[i]);
        const double e[3] = {l[i], 0, 0};
        if (flex[i])
            ok = dyn_add_node_point(m, bb[i], n0, o->fo[i].node_a, &p[2 + 2 * i], ctx) == FX_OK &&
                 dyn_add_node_point(m, bb[i], n1, o->fo[i].node_b, &p[3 + 2 * i], ctx) == FX_OK;
        else
            ok = dyn_add_point(m, bb[i], n0, z, &p[2 + 2 * i], ctx) == FX_OK &&
                 dyn_add_point(m, bb[i], n1, e, &p[3 + 2 * i], ctx) == FX_OK;
    }
    ok = ok && dyn_add_joint(m, DYN_REVOLUTE, "A1", p[0], p[2], NULL, &j, ctx) == FX_OK &&
         (o->motion ? dyn_drive_motion(m, j, o->motion, "test", ctx)
                    : dyn_joint_initial(m, j, a2, 0.0, ctx)) == FX_OK &&
         (!o->torque || dyn_drive_force(m, j, o->torque, "test", ctx) == FX_OK) &&
         dyn_add_joint(m, DYN_REVOLUTE, "B", p[3], p[4], NULL, NULL, ctx) == FX_OK &&
         dyn_add_joint(m, DYN_REVOLUTE, "C", p[5], p[7], NULL, NULL, ctx) == FX_OK &&
         dyn_add_joint(m, DYN_REVOLUTE, "D", p[1], p[6], NULL, NULL, ctx) == FX_OK;
    for (int i = 0; i < 3; i++) red_body_destroy(&o->flex[i]);
    if (!ok) {
        fx_test_report(ctx, "fourbar");
        fx_ctx_clear(ctx);
        dyn_model_destroy(&m);
        return NULL;
    }
    dyn_set_gravity(m, g);
    if (b) memcpy(b, bb, sizeof bb);
    return m;
}

/* The crank and rocker angles and the crank rate of s (the four-bar of f
 * started at a20, at rest) against the Lagrange/RK4 reference every 0.2 s
 * to 1 s; returns the largest relative crank-angle error. */
static inline double dyn_test_fourbar_vs_rk4(dyn_sim *s, const dyn_model *m, const fb_ref *f,
                                             double a20, fx_ctx *ctx)
{
    size_t crank, rocker;
    EXPECT(dyn_joint_find(m, "A1", &crank) && dyn_joint_find(m, "D", &rocker));
    EXPECT_NEAR(dyn_joint_coord(s, crank), a20, 1e-12, 1e-12);
    double a2 = a20, w = 0.0, t = 0.0, maxrel = 0.0;
    for (int k = 1; k <= 5 && dyn_test_advance(s, 0.2 * k, ctx); k++) {
        const double tk = 0.2 * k;
        fb_rk4(f, &a2, &w, tk - t, 4000);
        t = tk;
        const double got = dyn_joint_coord(s, crank);
        EXPECT_NEAR(got, a2, 1e-4, 0.0);
        EXPECT_NEAR(dyn_joint_rate(s, crank), w, 1e-4, 1e-4 * fabs(w));
        double a3, a4;
        fb_pos(f, a2, &a3, &a4);
        /* rocker joint angle = rocker angle - ground (0) */
        EXPECT_NEAR(dyn_joint_coord(s, rocker), a4, 1e-4, 1e-6);
        maxrel = fmax(maxrel, fabs(got - a2) / fabs(a2));
    }
    return maxrel;
}

/* The energy of a four-bar run to t_end: the largest |E - E0| over the
 * largest kinetic energy, the largest strain energy, E - E0 at the end,
 * the crank's (A1) changes of direction, and whether E sampled every 50
 * ms never rose by more than 1e-6 of the largest kinetic energy (between
 * samples the trapezoidal energy error, ~1e-7 of T, may wiggle). */
typedef struct dyn_test_energy {
    double drel, smax, dend;
    int swings, monotone;
} dyn_test_energy;

static inline dyn_test_energy dyn_test_fourbar_energy(dyn_sim *s, const dyn_model *m,
                                                      double t_end, fx_ctx *ctx)
{
    dyn_test_energy r = {NAN, 0.0, NAN, 0, 1};
    dyn_energy e0, e;
    dyn_sim_energy(s, &e0);
    e = e0;
    double dmax = 0.0, kmax = 0.0, eprev = e0.total, rp = 0.0;
    size_t crank;
    EXPECT(dyn_joint_find(m, "A1", &crank));
    while (dyn_sim_time(s) < t_end - 1e-9) {
        if (dyn_sim_step(s, t_end, ctx)) {
            dyn_test_step_failed(ctx);
            break;
        }
        dyn_sim_energy(s, &e);
        dmax = fmax(dmax, fabs(e.total - e0.total));
        kmax = fmax(kmax, e.kinetic);
        r.smax = fmax(r.smax, e.strain);
        if (fmod(dyn_sim_time(s) + 1e-9, 0.05) < 1e-4) {
            if (e.total > eprev + 1e-6 * kmax) r.monotone = 0;
            eprev = e.total;
        }
        const double w = dyn_joint_rate(s, crank);
        r.swings += (rp > 0) != (w > 0);
        rp = w;
    }
    r.drel = dmax / kmax;
    r.dend = e.total - e0.total;
    return r;
}

/* Time for joint j of s to advance by 2 pi from a0 (interpolated), NAN if
 * not by t_end or if a step fails (a failed check). */
static inline double dyn_test_revolution_time(dyn_sim *s, size_t j, double a0, double t_end,
                                              fx_ctx *ctx)
{
    /* the joint coordinate is continuous (not wrapped): angle of the frame */
    double tp = dyn_sim_time(s), ap = dyn_joint_coord(s, j);
    while (dyn_sim_time(s) < t_end - 1e-9) {
        if (dyn_sim_step(s, t_end, ctx)) {
            dyn_test_step_failed(ctx);
            return NAN;
        }
        const double t = dyn_sim_time(s), a = dyn_joint_coord(s, j);
        if (a >= a0 + 2 * M_PI) return tp + (a0 + 2 * M_PI - ap) / (a - ap) * (t - tp);
        tp = t;
        ap = a;
    }
    return NAN;
}

#endif
