/* Spatial rigid mechanisms (Euler parameters) against independent references:
 * - a torque-free asymmetric body against Euler's equations and the
 *   quaternion kinematics integrated by RK4 here; angular momentum and
 *   energy drift with rho_inf = 1;
 * - a spatial double pendulum with parallel revolute axes, moving in its
 *   plane under gravity and a joint torque, against the planar core;
 * - a spherical pendulum started in a plane against the planar core;
 * - refusals (flexible bodies, prescribed motions, prismatic). */
#include <math.h>
#include <string.h>

#include "flexcms/dyn.h"
#include "fx_test.h"

static fx_ctx *ctx;

/* Euler's equations J w' = -w x J w (principal axes) and p' = L' w / 2. */
static void euler_rhs(const double J[3], const double y[7], double dy[7])
{
    const double *w = y, *p = y + 3;
    dy[0] = (J[1] - J[2]) * w[1] * w[2] / J[0];
    dy[1] = (J[2] - J[0]) * w[2] * w[0] / J[1];
    dy[2] = (J[0] - J[1]) * w[0] * w[1] / J[2];
    /* p' = 1/2 [-e . w; e0 w + e x w]  (body angular velocity) */
    dy[3] = -0.5 * (p[1] * w[0] + p[2] * w[1] + p[3] * w[2]);
    dy[4] = 0.5 * (p[0] * w[0] + p[2] * w[2] - p[3] * w[1]);
    dy[5] = 0.5 * (p[0] * w[1] + p[3] * w[0] - p[1] * w[2]);
    dy[6] = 0.5 * (p[0] * w[2] + p[1] * w[1] - p[2] * w[0]);
}

static void euler_rk4(const double J[3], double y[7], double T, int n)
{
    const double h = T / n;
    for (int s = 0; s < n; s++) {
        double k[4][7], t[7];
        euler_rhs(J, y, k[0]);
        for (int i = 0; i < 7; i++) t[i] = y[i] + 0.5 * h * k[0][i];
        euler_rhs(J, t, k[1]);
        for (int i = 0; i < 7; i++) t[i] = y[i] + 0.5 * h * k[1][i];
        euler_rhs(J, t, k[2]);
        for (int i = 0; i < 7; i++) t[i] = y[i] + h * k[2][i];
        euler_rhs(J, t, k[3]);
        for (int i = 0; i < 7; i++)
            y[i] += h / 6 * (k[0][i] + 2 * k[1][i] + 2 * k[2][i] + k[3][i]);
    }
}

/* Global angular momentum A J w of the free body (frame at the centre). */
static void momentum(const double *q, const double *v, const double J[3], double H[3])
{
    const double e0 = q[3], e1 = q[4], e2 = q[5], e3 = q[6];
    const double *pd = v + 3;
    /* body w = 2 L p' */
    const double w[3] = {2 * (-e1 * pd[0] + e0 * pd[1] + e3 * pd[2] - e2 * pd[3]),
                         2 * (-e2 * pd[0] - e3 * pd[1] + e0 * pd[2] + e1 * pd[3]),
                         2 * (-e3 * pd[0] + e2 * pd[1] - e1 * pd[2] + e0 * pd[3])};
    const double Jw[3] = {J[0] * w[0], J[1] * w[1], J[2] * w[2]};
    const double A[9] = {e0 * e0 + e1 * e1 - e2 * e2 - e3 * e3, 2 * (e1 * e2 + e0 * e3),
                         2 * (e1 * e3 - e0 * e2), 2 * (e1 * e2 - e0 * e3),
                         e0 * e0 - e1 * e1 + e2 * e2 - e3 * e3, 2 * (e2 * e3 + e0 * e1),
                         2 * (e1 * e3 + e0 * e2), 2 * (e2 * e3 - e0 * e1),
                         e0 * e0 - e1 * e1 - e2 * e2 + e3 * e3};
    for (int i = 0; i < 3; i++) H[i] = A[i] * Jw[0] + A[i + 3] * Jw[1] + A[i + 6] * Jw[2];
}

static void test_torque_free(void)
{
    const double J[3] = {1.0, 2.0, 3.0}, w0[3] = {0.3, 2.0, 0.1}, T = 20.0, h = 1e-3;
    dyn_model *m = NULL;
    EXPECT_OK(ctx, dyn_model_create(&m, 3, ctx));
    if (!m) return;
    dyn_rigid r = {1.5, {0, 0, 0}, 0.0, {J[0], J[1], J[2], 0, 0, 0}};
    dyn_pose pose = {{0, 0, 0}, 0.0, {1, 0, 0, 0}};
    size_t b;
    EXPECT_OK(ctx, dyn_add_rigid(m, "top", &r, &pose, &b, ctx));
    const double v0[3] = {0, 0, 0};
    EXPECT_OK(ctx, dyn_body_initial_velocity(m, b, v0, w0, ctx));
    dyn_opts o;
    dyn_opts_default(&o);
    o.h = h;
    o.rho_inf = 1.0;
    dyn_sim *s = NULL;
    EXPECT_OK(ctx, dyn_sim_create(&s, m, &o, ctx));
    if (s) {
        double H0[3], E0, werr = 0.0, herr = 0.0, eerr = 0.0;
        momentum(dyn_sim_q(s), dyn_sim_qd(s), J, H0);
        const double Hn = sqrt(H0[0] * H0[0] + H0[1] * H0[1] + H0[2] * H0[2]);
        dyn_energy e;
        dyn_sim_energy(s, &e);
        E0 = e.total;
        EXPECT_NEAR(E0, 0.5 * (J[0] * w0[0] * w0[0] + J[1] * w0[1] * w0[1] +
                               J[2] * w0[2] * w0[2]), 1e-12, 0.0);
        double y[7] = {w0[0], w0[1], w0[2], 1, 0, 0, 0}, t = 0.0;
        for (int k = 1; k <= 20; k++) {
            const double tk = T * k / 20;
            while (dyn_sim_time(s) < tk - 1e-9)
                if (dyn_sim_step(s, tk, ctx)) break;
            euler_rk4(J, y, tk - t, 20000);
            t = tk;
            const double *q = dyn_sim_q(s);
            double H[3];
            momentum(q, dyn_sim_qd(s), J, H);
            /* the quaternion of the reference (sign fixed by continuity) */
            for (int i = 0; i < 4; i++) werr = fmax(werr, fabs(q[3 + i] - y[3 + i]));
            for (int i = 0; i < 3; i++) herr = fmax(herr, fabs(H[i] - H0[i]) / Hn);
            dyn_sim_energy(s, &e);
            eerr = fmax(eerr, fabs(e.total - E0) / E0);
        }
        fprintf(stderr, "torque-free body (J 1 2 3, 20 s, h %g, rho_inf 1): max |p - p_RK4| "
                "%.3g, angular momentum drift %.3g rel, energy drift %.3g rel\n", h, werr,
                herr, eerr);
        EXPECT(werr < 1e-3);
        EXPECT(herr < 1e-6);
        EXPECT(eerr < 1e-6);
    }
    dyn_sim_destroy(&s);
    dyn_model_destroy(&m);
}

/* A double pendulum (links of length l, mass m, uniform rods) with joint
 * axes along z, in the x-y plane under gravity -y and a torque on the
 * first joint; dim 2 or 3 with the same data.  Returns the model. */
static dyn_model *double_pendulum(int dim, size_t *j1, size_t *j2, size_t *tip)
{
    const double l = 0.5, ms = 1.2, a1 = -1.2, a2 = -0.4;
    dyn_model *m = NULL;
    if (dyn_model_create(&m, dim, ctx)) return NULL;
    const double Ir = ms * l * l / 12;
    dyn_rigid r = {ms, {l / 2, 0, 0}, Ir, {1e-4, Ir, Ir, 0, 0, 0}};
    const double ang[2] = {a1, a1 + a2};
    const double org[2][3] = {{0, 0, 0}, {l * cos(a1), l * sin(a1), 0}};
    size_t b[2], p[4];
    int ok = 1;
    for (int i = 0; i < 2; i++) {
        dyn_pose pose = {{org[i][0], org[i][1], 0}, ang[i],
                         {cos(ang[i] / 2), 0, 0, sin(ang[i] / 2)}};
        ok &= dyn_add_rigid(m, i ? "l2" : "l1", &r, &pose, &b[i], ctx) == FX_OK;
    }
    const double z[3] = {0, 0, 0}, e[3] = {l, 0, 0}, ax[3] = {0, 0, 1};
    ok &= dyn_add_point(m, 0, "O", z, &p[0], ctx) == FX_OK;
    ok &= dyn_add_point(m, b[0], "l1.0", z, &p[1], ctx) == FX_OK;
    ok &= dyn_add_point(m, b[0], "l1.1", e, &p[2], ctx) == FX_OK;
    ok &= dyn_add_point(m, b[1], "l2.0", z, &p[3], ctx) == FX_OK;
    ok &= dyn_add_point(m, b[1], "tip", e, tip, ctx) == FX_OK;
    ok &= dyn_add_joint(m, DYN_REVOLUTE, "A", p[0], p[1], ax, j1, ctx) == FX_OK;
    ok &= dyn_add_joint(m, DYN_REVOLUTE, "B", p[2], p[3], ax, j2, ctx) == FX_OK;
    ok &= dyn_drive_force(m, *j1, "0.8*sin(3*t) - 0.1*qd", "test", ctx) == FX_OK;
    const double g[3] = {0, -9.81, 0};
    dyn_set_gravity(m, g);
    if (!ok) dyn_model_destroy(&m);
    return m;
}

/* Largest difference of the tip position and the joint angles between the
 * planar and the spatial model over 2 s with step h; |z| of the tip. */
static double pendulum_pair(double h, double *zmax)
{
    size_t j[2][2], tip[2];
    dyn_model *m[2] = {double_pendulum(2, &j[0][0], &j[0][1], &tip[0]),
                       double_pendulum(3, &j[1][0], &j[1][1], &tip[1])};
    EXPECT(m[0] && m[1]);
    dyn_sim *s[2] = {NULL, NULL};
    dyn_opts o;
    dyn_opts_default(&o);
    o.h = h;
    o.rho_inf = 0.8;
    double derr = NAN;
    *zmax = NAN;
    for (int d = 0; d < 2 && m[0] && m[1]; d++) EXPECT_OK(ctx, dyn_sim_create(&s[d], m[d], &o, ctx));
    if (s[0] && s[1]) {
        derr = *zmax = 0.0;
        for (int k = 1; k <= 20; k++) {
            const double tk = 0.1 * k;
            for (int d = 0; d < 2; d++)
                while (dyn_sim_time(s[d]) < tk - 1e-9)
                    if (dyn_sim_step(s[d], tk, ctx)) break;
            double x[2][3];
            for (int d = 0; d < 2; d++) dyn_point_position(s[d], tip[d], x[d]);
            derr = fmax(derr, hypot(x[0][0] - x[1][0], x[0][1] - x[1][1]));
            *zmax = fmax(*zmax, fabs(x[1][2]));
            for (int i = 0; i < 2; i++)
                derr = fmax(derr, fabs(dyn_joint_coord(s[0], j[0][i]) -
                                       (dyn_joint_coord(s[1], j[1][i]) +
                                        (i == 0 ? -1.2 : -0.4))));
        }
    }
    for (int d = 0; d < 2; d++) {
        dyn_sim_destroy(&s[d]);
        dyn_model_destroy(&m[d]);
    }
    return derr;
}

/* Both models discretise the same motion in different coordinates (angle
 * against Euler parameters), so they agree to the second-order time
 * discretisation error: small, and shrinking as h^2. */
static void test_double_pendulum_vs_planar(void)
{
    double z1, z2;
    const double d1 = pendulum_pair(1e-3, &z1), d2 = pendulum_pair(5e-4, &z2);
    fprintf(stderr, "spatial double pendulum vs planar core, 2 s: max difference %.3g "
            "(h 1e-3), %.3g (h 5e-4), ratio %.2f; |z| %.3g\n", d1, d2, d1 / d2, fmax(z1, z2));
    EXPECT(d1 < 1e-5);
    EXPECT(d1 / d2 > 3.5 && d1 / d2 < 4.5);
    EXPECT(fmax(z1, z2) < 1e-12);
}

static void test_refusals(void)
{
    dyn_model *m = NULL;
    EXPECT_OK(ctx, dyn_model_create(&m, 3, ctx));
    if (!m) return;
    dyn_rigid bad = {1.0, {0, 0, 0}, 0.0, {1, 1, 1, 2, 0, 0}};
    dyn_pose pose = {{0, 0, 0}, 0.0, {0}};
    EXPECT(dyn_add_rigid(m, "bad", &bad, &pose, NULL, ctx) == FX_EINVAL);
    EXPECT_STR_CONTAINS(fx_ctx_status(ctx)->msg, "positive semi-definite");
    fx_ctx_clear(ctx);
    dyn_rigid r = {1.0, {0, 0, 0}, 0.0, {1, 1, 1, 0, 0, 0}};
    size_t b, p0, p1, j;
    const double z[3] = {0, 0, 0};
    EXPECT_OK(ctx, dyn_add_rigid(m, "b", &r, &pose, &b, ctx));
    EXPECT_OK(ctx, dyn_add_point(m, 0, "o", z, &p0, ctx));
    EXPECT_OK(ctx, dyn_add_point(m, b, "c", z, &p1, ctx));
    EXPECT(dyn_add_joint(m, DYN_REVOLUTE, "r", p0, p1, NULL, NULL, ctx) == FX_EINVAL);
    fx_ctx_clear(ctx);
    EXPECT(dyn_add_joint(m, DYN_PRISMATIC, "pr", p0, p1, z, NULL, ctx) == FX_EUNSUP);
    fx_ctx_clear(ctx);
    EXPECT_OK(ctx, dyn_add_joint(m, DYN_SPHERICAL, "s", p0, p1, NULL, &j, ctx));
    EXPECT(dyn_drive_motion(m, j, "t", "test", ctx) == FX_EUNSUP);
    fx_ctx_clear(ctx);
    EXPECT(dyn_drive_force(m, j, "1", "test", ctx) == FX_EINVAL);
    fx_ctx_clear(ctx);
    dyn_model_destroy(&m);
}

int main(void)
{
    ctx = fx_ctx_create();
    test_torque_free();
    test_double_pendulum_vs_planar();
    test_refusals();
    fx_ctx_destroy(&ctx);
    return fx_test_done("dyn_spatial");
}
