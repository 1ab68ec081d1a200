/* Spatial studies and Denavit-Hartenberg arms (docs/study-file.md):
 * - a 3-link IRb6-like arm from DH rows, driven by prescribed joint
 *   motions: the tool point against the DH forward kinematics computed
 *   here (own 4 x 4 products) at many instants;
 * - a rigid two-link spatial arm (yaw, then pitch about a horizontal axis
 *   through DH alpha = pi/2) from a study file, torque-driven under
 *   gravity with a damper: against its Lagrange equations (derived below)
 *   integrated by RK4 here, to 1e-6;
 * - the arm with 14 Hz flexible joints behind spline trajectories: the
 *   tool-point deviation channel against the rigid arm at the motor
 *   angles, zero for the rigid version;
 * - study-file errors with file:line:column. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "flexcms/dyn.h"
#include "dyn_test_util.h"
#include "fx_test.h"

static fx_ctx *ctx;

static int write_file(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    if (!f) return 0;
    fputs(text, f);
    return fclose(f) == 0;
}

static dyn_study *read_study(const char *path, const char *text)
{
    dyn_study *st = NULL;
    EXPECT(write_file(path, text));
    EXPECT_OK(ctx, dyn_study_read(path, &st, ctx));
    return st;
}

/* Standard DH: A = Rz(th) Tz(d) Tx(a) Rx(al), row-major here. */
static void dh(double a, double al, double d, double th, double A[4][4])
{
    const double ct = cos(th), st = sin(th), ca = cos(al), sa = sin(al);
    const double M[4][4] = {{ct, -st * ca, st * sa, a * ct},
                            {st, ct * ca, -ct * sa, a * st},
                            {0, sa, ca, d},
                            {0, 0, 0, 1}};
    memcpy(A, M, sizeof M);
}

static void mul4(double A[4][4], double B[4][4])
{
    double C[4][4];
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            C[i][j] = 0.0;
            for (int k = 0; k < 4; k++) C[i][j] += A[i][k] * B[k][j];
        }
    memcpy(A, C, sizeof C);
}

static const char *irb6 =
    "title: IRb6-like arm, 3 revolute joints from DH rows\n"
    "dim: 3\n"
    "arm:\n"
    "  dh: [[0, 1.5707963267948966, 0.7, 0.2],\n"
    "       [0.45, 0, 0, 1.2],\n"
    "       [0.6, 0, 0, -1.9]]\n"
    "  joints: [base, shoulder, elbow]\n"
    "  tool: [0.1, 0.02, 0.03]\n"
    "  links:\n"
    "    - {name: column, mass: 20, com: [0, -0.2, 0], inertia: [0.5, 0.3, 0.5]}\n"
    "    - {name: lower, mass: 7.26, com: [-0.245, 0.01, 0.005], inertia: [0.0598, 0.306, 0.306]}\n"
    "    - {name: upper, mass: 10.79, com: [-0.312, 0, 0], inertia: [0.0313, 1.12, 1.12]}\n"
    "gravity: [0, 0, -9.81]\n"
    "drivers:\n"
    "  - {joint: base, motion: \"0.2 + 0.8*sin(1.3*t)\"}\n"
    "  - {joint: shoulder, motion: \"1.2 - 0.5*sin(2*t)\"}\n"
    "  - {joint: elbow, motion: \"-1.9 + 0.7*t\"}\n"
    "analysis: {t_end: 1.0, step: 0.01}\n"
    "outputs:\n"
    "  channels: [position upper.tool, deviation upper.tool, torque shoulder, reaction elbow]\n";

static void test_dh_forward_kinematics(void)
{
    dyn_study *st = read_study("arm_fk.yaml", irb6);
    if (!st) return;
    dyn_model *m = dyn_study_model(st);
    size_t tool, jb, js, je;
    EXPECT(dyn_point_find(m, "upper.tool", &tool));
    EXPECT(dyn_joint_find(m, "base", &jb) && dyn_joint_find(m, "shoulder", &js) &&
           dyn_joint_find(m, "elbow", &je));
    dyn_sim *s = NULL;
    EXPECT_OK(ctx, dyn_sim_create(&s, m, dyn_study_opts(st), ctx));
    double err = 0.0, aerr = 0.0, x[3] = {0, 0, 0};
    for (int k = 0; s && k <= 20 && dyn_test_advance(s, 0.05 * k, ctx); k++) {
        const double t = 0.05 * k;
        const double th[3] = {0.2 + 0.8 * sin(1.3 * t), 1.2 - 0.5 * sin(2 * t), -1.9 + 0.7 * t};
        const double row[3][3] = {{0, M_PI / 2, 0.7}, {0.45, 0, 0}, {0.6, 0, 0}};
        double T[4][4] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}}, A[4][4];
        for (int i = 0; i < 3; i++) {
            dh(row[i][0], row[i][1], row[i][2], th[i], A);
            mul4(T, A);
        }
        const double p[4] = {0.1, 0.02, 0.03, 1};
        dyn_point_position(s, tool, x);
        for (int i = 0; i < 3; i++) {
            double want = 0.0;
            for (int j = 0; j < 4; j++) want += T[i][j] * p[j];
            err = fmax(err, fabs(x[i] - want));
        }
        aerr = fmax(aerr, fabs(dyn_joint_coord(s, jb) - th[0]) +
                              fabs(dyn_joint_coord(s, js) - th[1]) +
                              fabs(dyn_joint_coord(s, je) - th[2]));
    }
    fprintf(stderr, "DH arm (3 revolute joints, IRb6-like), prescribed motions, 1 s: tool point "
            "vs DH forward kinematics %.3g m, joint angles (DH theta) %.3g rad; tool ends at "
            "(%.4f %.4f %.4f)\n", err, aerr, x[0], x[1], x[2]);
    EXPECT(err < 1e-9);
    EXPECT(aerr < 1e-9);
    dyn_sim_destroy(&s);
    /* the whole study: the deviation from the rigid arm is zero here */
    dyn_run_info info;
    EXPECT_OK(ctx, dyn_study_run(st, "arm_fk.out", &info, ctx));
    for (size_t c = 0; c < info.nchannels; c++)
        if (!strcmp(info.ch[c].name, "upper.tool.dev")) {
            fprintf(stderr, "  rigid arm: tool deviation peak %.3g m\n", info.ch[c].peak);
            EXPECT(info.ch[c].peak < 1e-9);
        }
    dyn_study_destroy(&st);
}

/* Two-link arm: link 1 turns about the vertical z0 (DH row [a1, pi/2, 0,
 * 0]), so joint 2's axis z1 is horizontal; link 2 (DH row [l2, 0, 0, th20])
 * pitches about it, th2 up from the horizontal: the yaw-pitch arm of
 * dyn_test_util.h, link 2's axes x2 (along it), y2 and z2 (the pitch
 * axis) those of Ia, It and Ip. */
static void test_two_link_lagrange(void)
{
    /* link 1: a1 = 0.4, mass 2, centre halfway (-0.2, 0, 0) in frame 1;
     * about z0 (= y1): Iyy_c + m (a1/2)^2.  link 2: l2 = 0.6, mass 1.5,
     * centre (-0.3, 0, 0) in frame 2 (a2 = 0.6 puts frame 2 at its tip). */
    dyn_study *st = read_study("arm2.yaml",
        "title: two-link spatial arm (yaw, pitch) from DH rows\n"
        "dim: 3\n"
        "arm:\n"
        "  dh: [[0.4, 1.5707963267948966, 0, 0], [0.6, 0, 0, -0.3]]\n"
        "  joints: [yaw, pitch]\n"
        "  links:\n"
        "    - {name: l1, mass: 2.0, com: [-0.2, 0, 0], inertia: [0.02, 0.0366666666666667, 0.0366666666666667]}\n"
        "    - {name: l2, mass: 1.5, com: [-0.3, 0, 0], inertia: [0.002, 0.045, 0.045]}\n"
        "initial: [{joint: yaw, rate: 1.5}]\n"
        "gravity: [0, 0, -9.81]\n"
        "drivers:\n"
        "  - {joint: yaw, torque: \"0.5*sin(2*t)\"}\n"
        "  - {joint: pitch, torque: \"-0.2*qd\"}\n"
        "analysis: {t_end: 1.0, step: 2.0e-4, rho_inf: 0.9}\n");
    if (!st) return;
    /* link 1 about z0: its Iyy (frame 1's y is z0) about the centre plus
     * m (a1/2)^2; the yaw joint's initial rate */
    const dyn_test_arm ref = {0.0366666666666667 + 2.0 * 0.04, 1.5, 0.4, 0.3, 0.002, 0.045,
                              0.045, 9.81, 0};
    dyn_model *m = dyn_study_model(st);
    size_t j1, j2;
    EXPECT(dyn_joint_find(m, "yaw", &j1) && dyn_joint_find(m, "pitch", &j2));
    dyn_sim *s = NULL;
    EXPECT_OK(ctx, dyn_sim_create(&s, m, dyn_study_opts(st), ctx));
    double err = 0.0, y[4] = {0, -0.3, 1.5, 0}, t = 0.0;
    if (s) {
        EXPECT_NEAR(dyn_joint_coord(s, j2), -0.3, 1e-12, 1e-12);
        EXPECT_NEAR(dyn_joint_rate(s, j1), 1.5, 1e-12, 0.0);
        y[3] = dyn_joint_rate(s, j2);   /* the minimum-norm start */
    }
    for (int k = 1; s && k <= 10 && dyn_test_advance(s, 0.1 * k, ctx); k++) {
        dyn_test_rk4(dyn_test_arm_rhs, &ref, 4, t, y, 0.1 * k - t, 2000);
        t = 0.1 * k;
        err = fmax(err, fabs(dyn_joint_coord(s, j1) - y[0]));
        err = fmax(err, fabs(dyn_joint_coord(s, j2) - y[1]));
        err = fmax(err, 0.1 * fabs(dyn_joint_rate(s, j2) - y[3]));
    }
    fprintf(stderr, "two-link DH arm from a study file vs its Lagrange equations by RK4, 1 s, "
            "h 2e-4: max joint-angle error %.3g rad (pitch %.3f -> %.3f rad)\n", err, -0.3,
            y[1]);
    EXPECT(err < 1e-6);
    dyn_sim_destroy(&s);
    dyn_study_destroy(&st);
}

/* The IRb6-like arm with flexible joints (14 Hz about the shoulder and
 * elbow with the arm's inertia, seed 002 section 6.3) behind spline
 * trajectories: the tool deviates from the rigid arm at the motor angles,
 * by about the static deflection under gravity. */
static void test_flexible_joints_deviation(void)
{
    char *text = malloc(8192);
    EXPECT(text != NULL);
    if (!text) return;
    const char *flex =
        "drivers:\n"
        "  - {joint: base, table: [[0, 0.2], [0.3, 0.2], [0.8, 0.7], [1.2, 0.7]]}\n"
        "  - {joint: shoulder, table: [[0, 1.2], [0.3, 1.2], [0.8, 0.9], [1.2, 0.9]], stiffness: 5.4e4, damping: 61}\n"
        "  - {joint: elbow, table: [[0, -1.9], [0.3, -1.9], [0.8, -1.5], [1.2, -1.5]], stiffness: 2.8e4, damping: 32}\n"
        "payload: [{point: upper.tool, mass: 3.12}]\n"
        "analysis: {t_end: 1.2, step: 1.0e-3}\n"
        "outputs:\n"
        "  channels: [deviation upper.tool, torque shoulder, motor shoulder, angle shoulder]\n";
    const char *cut = strstr(irb6, "drivers:");
    snprintf(text, 8192, "%.*s%s", (int)(cut - irb6), irb6, flex);
    dyn_study *st = read_study("arm_flex.yaml", text);
    free(text);
    if (!st) return;
    dyn_run_info info;
    EXPECT_OK(ctx, dyn_study_run(st, "arm_flex.out", &info, ctx));
    double dev = NAN, tq = NAN;
    for (size_t c = 0; c < info.nchannels; c++) {
        if (!strcmp(info.ch[c].name, "upper.tool.dev")) dev = info.ch[c].peak;
        if (!strcmp(info.ch[c].name, "shoulder.torque")) tq = info.ch[c].peak;
    }
    fprintf(stderr, "IRb6-like arm, flexible shoulder and elbow, spline point-to-point move, "
            "3.12 kg payload: tool deviation peak %.3g m (second half), shoulder torque peak "
            "%.4g N m; %zu steps in %.3f s\n", dev, tq, info.stats.steps, info.wall_s);
    /* gravity on the payload and the upper arm over the joint springs:
     * millimetres, not zero and not metres */
    EXPECT(dev > 1e-4 && dev < 2e-2);
    EXPECT(tq > 10 && tq < 500);
    dyn_study_destroy(&st);
}

/* start: static.  One link (mass 2, centre 0.3 m out) on a flexible joint
 * about z (k = 500, motor held at 0), gravity -y: k (0 - th) = m g c cos th
 * at rest, the link then stays there. */
static void test_static_start(void)
{
    dyn_study *st = read_study("arm_static.yaml",
        "dim: 3\n"
        "arm:\n"
        "  dh: [[0.6, 0, 0, 0]]\n"
        "  links: [{name: bar, mass: 2.0, com: [-0.3, 0, 0], inertia: [0.001, 0.06, 0.06]}]\n"
        "gravity: [0, -9.81, 0]\n"
        "drivers: [{joint: J1, motion: \"0\", stiffness: 500, damping: 1}]\n"
        "analysis: {t_end: 0.5, step: 1.0e-3, start: static}\n"
        "outputs: {window: [0, 0.5], channels: [angle J1, torque J1]}\n");
    if (!st) return;
    double th = 0.0;
    for (int i = 0; i < 100; i++) th = -2.0 * 9.81 * 0.3 * cos(th) / 500;
    dyn_run_info info;
    EXPECT_OK(ctx, dyn_study_run(st, "arm_static.out", &info, ctx));
    for (size_t c = 0; c < info.nchannels; c++)
        if (!strcmp(info.ch[c].name, "J1.angle")) {
            fprintf(stderr, "static start of a link on a flexible joint: angle %.12f .. %.12f "
                    "rad, closed form %.12f\n", info.ch[c].min, info.ch[c].max, th);
            EXPECT_NEAR(info.ch[c].min, th, 1e-9, 0.0);
            EXPECT_NEAR(info.ch[c].max, th, 1e-9, 0.0);
        }
    dyn_study_destroy(&st);
}

static void test_errors(void)
{
    static const struct {
        const char *text, *want;
    } cases[] = {
        {"dim: 3\nbodies:\n  - {name: b, mass: 1, inertia: [1, 1], position: [0, 0, 0]}\n"
         "analysis: {t_end: 1, step: 0.1}\n", "arm_err.yaml:3: malformed input: column"},
        {"dim: 3\nbodies:\n  - {name: b, mass: 1, angle: 0.3}\nanalysis: {t_end: 1, step: 0.1}\n",
         "orientation is quat"},
        {"dim: 2\narm: {dh: [[0, 0, 0, 0]], links: [{name: a, mass: 1}]}\n"
         "analysis: {t_end: 1, step: 0.1}\n", "needs a spatial study"},
        {"dim: 3\narm: {dh: [[0, 0, 0, 0], [1, 0, 0, 0]], links: [{name: a, mass: 1}]}\n"
         "analysis: {t_end: 1, step: 0.1}\n", "expected a list of 2 bodies"},
        {"dim: 4\nbodies: []\nanalysis: {t_end: 1, step: 0.1}\n", "dim: expected 2"},
        {"dim: 3\narm: {dh: [[0, 0, 0, 0]], links: [{name: a, mass: 1, inertia: [1, 1, 1]}]}\n"
         "drivers: [{joint: J1, table: [[0, 1], [0, 2]]}]\nanalysis: {t_end: 1, step: 0.1}\n",
         "times must increase"},
        {"dim: 3\narm: {dh: [[0, 0, 0, 0]], links: [{name: a, mass: 1, inertia: [1, 1, 1]}]}\n"
         "drivers: [{joint: J1, torque: \"1\", stiffness: 10}]\nanalysis: {t_end: 1, step: 0.1}\n",
         "needs the motor's"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        EXPECT(write_file("arm_err.yaml", cases[i].text));
        dyn_study *st = NULL;
        EXPECT(dyn_study_read("arm_err.yaml", &st, ctx) != FX_OK);
        char b[1200];
        fx_status_format(fx_ctx_status(ctx), b, sizeof b);
        if (!strstr(b, cases[i].want)) fprintf(stderr, "case %zu: got '%s'\n", i, b);
        EXPECT_STR_CONTAINS(b, cases[i].want);
        fx_ctx_clear(ctx);
        dyn_study_destroy(&st);
    }
}

int main(void)
{
    /* the study files and outputs (relative names) go to a directory of
     * their own, removed at the end */
    char dir[64];
    if (!fx_test_mkdtemp(dir, sizeof dir, "fx_dyn_arm") || chdir(dir) != 0) return 1;
    ctx = fx_ctx_create();
    test_dh_forward_kinematics();
    test_two_link_lagrange();
    test_flexible_joints_deviation();
    test_static_start();
    test_errors();
    fx_ctx_destroy(&ctx);
    if (chdir("/") != 0 || !fx_test_rmtree(dir)) fprintf(stderr, "could not remove %s\n", dir);
    return fx_test_done("dyn_arm");
}
