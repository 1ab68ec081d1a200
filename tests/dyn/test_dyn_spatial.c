/* Spatial rigid mechanisms (Euler parameters) against independent references:
 * - a torque-free asymmetric body against Euler's equations and the
 *   quaternion kinematics integrated by RK4 here; angular momentum and
 *   energy drift with rho_inf = 1;
 * - a spatial double pendulum with parallel revolute axes, moving in its
 *   plane under gravity and a joint torque, against the planar core;
 * - a spherical pendulum started in a plane against the planar core;
 * - refusals (inertia, axis-less joints, drivers on spherical joints). */
#include <math.h>
#include <string.h>

#include "flexcms/dyn.h"
#include "dyn_test_util.h"
#include "fx_test.h"

static fx_ctx *ctx;

/* Euler's equations J w' = -w x J w (principal axes) and p' = L' w / 2. */
static void euler_rhs(const void *Jp, double t, const double *y, double *dy)
{
    (void)t;
    const double *J = Jp, *w = y, *p = y + 3;
    dy[0] = (J[1] - J[2]) * w[1] * w[2] / J[0];
    dy[1] = (J[2] - J[0]) * w[2] * w[0] / J[1];
    dy[2] = (J[0] - J[1]) * w[0] * w[1] / J[2];
    /* p' = 1/2 [-e . w; e0 w + e x w]  (body angular velocity) */
    dy[3] = -0.5 * (p[1] * w[0] + p[2] * w[1] + p[3] * w[2]);
    dy[4] = 0.5 * (p[0] * w[0] + p[2] * w[2] - p[3] * w[1]);
    dy[5] = 0.5 * (p[0] * w[1] + p[3] * w[0] - p[1] * w[2]);
    dy[6] = 0.5 * (p[0] * w[2] + p[1] * w[1] - p[2] * w[0]);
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
    double A[9];
    dyn_test_rot(q + 3, A);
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
    dyn_sim *s = dyn_test_sim(m, h, 1.0, ctx);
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
                if (dyn_sim_step(s, tk, ctx)) {
                    dyn_test_step_failed(ctx);
                    break;
                }
            dyn_test_rk4(euler_rhs, J, 7, t, y, tk - t, 20000);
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
                    if (dyn_sim_step(s[d], tk, ctx)) {
                        dyn_test_step_failed(ctx);
                        break;
                    }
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

/* The yaw-pitch arm of dyn_test_util.h built here: link 1 turns about
 * the vertical z at the origin, link 2 pitches about link 1's y axis at
 * P = (a, 0, 0) of link 1, which turns it down: its pitch is minus the
 * reference's th2 (link 2's axes x, z and y those of Ia, It and Ip). */
/* prescribed: 0 torque-driven yaw from rate 1.5; 1 yaw = 0.8 sin 2t */
static void arm_case(int prescribed)
{
    const double a = 0.4, l2 = 0.6, m1 = 2.0, m2 = 1.5, g = 9.81, th20 = 0.3;
    const double I1c = m1 * a * a / 12, I2c = m2 * l2 * l2 / 12, eps = 2e-3;
    const dyn_test_arm ref = {0.01 + I1c + m1 * a * a / 4, m2, a, l2 / 2, eps, I2c, I2c, g,
                              prescribed};
    dyn_model *m = NULL;
    EXPECT_OK(ctx, dyn_model_create(&m, 3, ctx));
    if (!m) return;
    /* link 1 about its joint axis z: I1; its other inertias are carried by
     * the joint (any positive values) */
    dyn_rigid r1 = {m1, {a / 2, 0, 0}, 0.0, {0.02, I1c + 0.01, I1c + 0.01, 0, 0, 0}};
    dyn_rigid r2 = {m2, {l2 / 2, 0, 0}, 0.0, {eps, I2c, I2c, 0, 0, 0}};
    dyn_pose p1 = {{0, 0, 0}, 0.0, {1, 0, 0, 0}};
    dyn_pose p2 = {{a, 0, 0}, 0.0, {cos(th20 / 2), 0, sin(th20 / 2), 0}};
    size_t b1, b2, o, q1, q2, q3, j1, j2;
    const double z[3] = {0, 0, 0}, P[3] = {a, 0, 0}, ez[3] = {0, 0, 1}, ey[3] = {0, 1, 0};
    EXPECT_OK(ctx, dyn_add_rigid(m, "link1", &r1, &p1, &b1, ctx));
    EXPECT_OK(ctx, dyn_add_rigid(m, "link2", &r2, &p2, &b2, ctx));
    EXPECT_OK(ctx, dyn_add_point(m, 0, "O", z, &o, ctx));
    EXPECT_OK(ctx, dyn_add_point(m, b1, "l1.0", z, &q1, ctx));
    EXPECT_OK(ctx, dyn_add_point(m, b1, "l1.P", P, &q2, ctx));
    EXPECT_OK(ctx, dyn_add_point(m, b2, "l2.0", z, &q3, ctx));
    EXPECT_OK(ctx, dyn_add_joint(m, DYN_REVOLUTE, "yaw", o, q1, ez, &j1, ctx));
    EXPECT_OK(ctx, dyn_add_joint(m, DYN_REVOLUTE, "pitch", q2, q3, ey, &j2, ctx));
    if (prescribed)
        EXPECT_OK(ctx, dyn_drive_motion(m, j1, "0.8*sin(2*t)", "test", ctx));
    else
        EXPECT_OK(ctx, dyn_drive_force(m, j1, "0.5*sin(2*t)", "test", ctx));
    EXPECT_OK(ctx, dyn_drive_force(m, j2, "-0.2*qd", "test", ctx));
    if (!prescribed) EXPECT_OK(ctx, dyn_joint_initial(m, j1, NAN, 1.5, ctx));
    const double gv[3] = {0, 0, -g};
    dyn_set_gravity(m, gv);
    dyn_sim *s = dyn_test_sim(m, 2e-4, 0.9, ctx);
    if (s) {
        double y[4] = {dyn_joint_coord(s, j1), -(dyn_joint_coord(s, j2) + th20),
                       dyn_joint_rate(s, j1), -dyn_joint_rate(s, j2)}, t = 0.0, err = 0.0;
        EXPECT_NEAR(y[2], prescribed ? 1.6 : 1.5, 1e-12, 0.0);
        for (int k = 1; k <= 10; k++) {
            const double tk = 0.1 * k;
            while (dyn_sim_time(s) < tk - 1e-9)
                if (dyn_sim_step(s, tk, ctx)) {
                    dyn_test_step_failed(ctx);
                    break;
                }
            dyn_test_rk4(dyn_test_arm_rhs, &ref, 4, t, y, tk - t, 2000);
            t = tk;
            err = fmax(err, fabs(dyn_joint_coord(s, j1) - y[0]));
            err = fmax(err, fabs(dyn_joint_coord(s, j2) + th20 + y[1]));
            err = fmax(err, 0.1 * fabs(dyn_joint_rate(s, j2) + y[3]));
        }
        fprintf(stderr, "yaw-pitch arm (%s) vs Lagrange/RK4, 1 s, h 2e-4: max angle error "
                "%.3g rad (th2 moved to %.3f rad)\n",
                prescribed ? "yaw prescribed 0.8 sin 2t" : "yaw torque", err, -y[1]);
        EXPECT(err < 1e-6);
    }
    dyn_sim_destroy(&s);
    dyn_model_destroy(&m);
}

/* Conical pendulum: a rod (length l, axial inertia Ia, transverse It about
 * the pivot) on a spherical joint at the origin turning steadily about the
 * vertical at angle alpha needs (It - Ia) W^2 cos(alpha) = m g l / 2.
 * With halves, the rod is two bodies of half the length held by a fixed
 * joint (posed with a relative turn about the rod, which the joint keeps). */
static void conical_pendulum(int halves)
{
    const double l = 0.7, ms = 1.1, g = 9.81, al = 0.6, Ia = 1e-3;
    const double It = ms * l * l / 3, W = sqrt(ms * g * l / 2 / ((It - Ia) * cos(al)));
    dyn_model *m = NULL;
    EXPECT_OK(ctx, dyn_model_create(&m, 3, ctx));
    if (!m) return;
    /* body x axis along the rod, hanging at alpha from -z in the x-z plane:
     * x_body = (-sin al, 0, -cos al) is e_x turned about y by pi/2 + al,
     * so the tip starts at azimuth pi */
    const double ang = M_PI / 2 + al;
    const double lh = halves ? l / 2 : l, mh = halves ? ms / 2 : ms;
    dyn_rigid r = {mh, {lh / 2, 0, 0}, 0.0,
                   {halves ? Ia / 2 : Ia, mh * lh * lh / 12, mh * lh * lh / 12, 0, 0, 0}};
    dyn_pose pose = {{0, 0, 0}, 0.0, {cos(ang / 2), 0, sin(ang / 2), 0}};
    size_t b, b2, pm, p2, tip;
    const double z[3] = {0, 0, 0}, e[3] = {lh, 0, 0};
    const double w0[3] = {0, 0, W}, gv[3] = {0, 0, -g};
    EXPECT_OK(ctx, dyn_add_rigid(m, "rod", &r, &pose, &b, ctx));
    EXPECT(dyn_test_pin(m, b, DYN_SPHERICAL, "S", NULL, NULL, ctx));
    EXPECT_OK(ctx, dyn_body_initial_velocity(m, b, z, w0, ctx));
    if (halves) {
        /* the second half turned by 1 rad about the rod: its x axis is the same */
        const double c = cos(ang / 2), sn = sin(ang / 2), c1 = cos(0.5), s1 = sin(0.5);
        /* p = p_first * p_x(1 rad) */
        dyn_pose pose2 = {{-lh * sin(al), 0, -lh * cos(al)}, 0.0,
                          {c * c1, c * s1, sn * c1, -sn * s1}};
        const double v2[3] = {0, -W * lh * sin(al), 0};
        EXPECT_OK(ctx, dyn_add_rigid(m, "rod2", &r, &pose2, &b2, ctx));
        EXPECT_OK(ctx, dyn_add_point(m, b, "mid", e, &pm, ctx));
        EXPECT_OK(ctx, dyn_add_point(m, b2, "mid2", z, &p2, ctx));
        EXPECT_OK(ctx, dyn_add_joint(m, DYN_FIXED, "F", pm, p2, NULL, NULL, ctx));
        EXPECT_OK(ctx, dyn_body_initial_velocity(m, b2, v2, w0, ctx));
        EXPECT_OK(ctx, dyn_add_point(m, b2, "tip", e, &tip, ctx));
    } else {
        EXPECT_OK(ctx, dyn_add_point(m, b, "tip", e, &tip, ctx));
    }
    dyn_set_gravity(m, gv);
    dyn_sim *s = dyn_test_sim(m, 1e-3, 1.0, ctx);
    if (s) {
        const double T = 2 * M_PI / W;
        double hz = 0.0, az = 0.0, x[3];
        for (int k = 1; k <= 40; k++) {
            const double tk = 3 * T * k / 40;
            while (dyn_sim_time(s) < tk - 1e-9)
                if (dyn_sim_step(s, tk, ctx)) {
                    dyn_test_step_failed(ctx);
                    break;
                }
            dyn_point_position(s, tip, x);
            hz = fmax(hz, fabs(x[2] + l * cos(al)));
            double d = fmod(atan2(x[1], x[0]) - M_PI - W * tk, 2 * M_PI);
            if (d > M_PI) d -= 2 * M_PI;
            if (d < -M_PI) d += 2 * M_PI;
            az = fmax(az, fabs(d));
        }
        fprintf(stderr, "conical pendulum%s (alpha 0.6, 3 turns of %.4f s, h 1e-3): tip "
                "height error %.3g m, azimuth error %.3g rad (%.2g of the 6 pi turned)\n",
                halves ? " of two halves and a fixed joint" : "", T, hz, az, az / (6 * M_PI));
        /* one body keeps the discrete steady cone to round-off; two bodies
         * through the fixed joint's rows oscillate about it at the level
         * of the time discretisation (4.6e-8 m at h = 1e-3) */
        EXPECT(hz < (halves ? 1e-6 : 1e-8));
        /* the phase error of a second-order scheme, about (W h)^2 / 12 relative */
        EXPECT(az < 2e-6 * 6 * M_PI);
    }
    dyn_sim_destroy(&s);
    dyn_model_destroy(&m);
}

static void test_arm_vs_lagrange(void)
{
    arm_case(0);
    arm_case(1);
}

static void test_conical_pendulum(void)
{
    conical_pendulum(0);
    conical_pendulum(1);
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
    EXPECT(dyn_add_joint(m, DYN_PRISMATIC, "pr", p0, p1, z, NULL, ctx) == FX_EINVAL);
    fx_ctx_clear(ctx);
    EXPECT_OK(ctx, dyn_add_joint(m, DYN_SPHERICAL, "s", p0, p1, NULL, &j, ctx));
    EXPECT(dyn_drive_motion(m, j, "t", "test", ctx) == FX_EINVAL);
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
    test_arm_vs_lagrange();
    test_conical_pendulum();
    test_refusals();
    fx_ctx_destroy(&ctx);
    return fx_test_done("dyn_spatial");
}
