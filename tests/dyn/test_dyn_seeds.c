/* Seed 000 (Ham 1991): the steel four-bar (crank 1 m, coupler 2 m, rocker
 * 2.5 m, ground 3 m, A = 1e-4 m^2, torque 5 + 2 sin(A1) N m, A1(0) = 1.1
 * rad, at rest), all three links flexible beams (beam_link.h, pinned
 * frames).  The seed's rigid model completes a crank revolution in about
 * 1.8 s and its flexible (truss) model is slightly slower.  Reference: the
 * rigid one-DOF Lagrange / RK4 model (fourbar_ref.h).  Two flexible
 * variants: truss-like links (axially flexible, bending stiffness of a
 * 100 x 100 mm section, as Ham's bars cannot bend) and round steel rods of
 * the same area (I = pi r^4 / 4, bending frequencies of a few Hz). */
#include <math.h>
#include <stdlib.h>

#include "beam_link.h"
#include "flexcms/dyn.h"
#include "fourbar_ref.h"
#include "fx_test.h"

static fx_ctx *ctx;

static double revolution(double I, int *ok)
{
    const double rho = 7800, E = 2.1e11, A = 1e-4;
    const double l[3] = {1.0, 2.0, 2.5}, l1 = 3.0, a2 = 1.1;
    fb_ref f = {l1, l[0], l[1], l[2], rho * A * l[0], rho * A * l[1], rho * A * l[2], 0, 5, 2, 1};
    double a3, a4;
    fb_pos(&f, a2, &a3, &a4);
    const double ang[3] = {a2, a3, a4};
    const double org[3][2] = {{0, 0}, {l[0] * cos(a2), l[0] * sin(a2)}, {l1, 0}};
    const char *names[3] = {"crank", "coupler", "rocker"};
    dyn_model *m = NULL;
    *ok = dyn_model_create(&m, 2, ctx) == FX_OK;
    size_t b[3], p[8], j;
    for (int i = 0; i < 3 && *ok; i++) {
        link_props lp = {l[i], E, A, I, rho, 6, 3};
        red_body *rb = beam_link(&lp, ctx);
        dyn_flex_opts fo = {0};
        fo.ref = DYN_REF_PINNED;
        fo.node_a = 1;
        fo.node_b = lp.nel + 1;
        fo.rediag = 1;
        fo.nmodes = 3;
        dyn_pose pose = {{org[i][0], org[i][1], 0}, ang[i], {0}};
        char n0[32], n1[32];
        snprintf(n0, sizeof n0, "%s.0", names[i]);
        snprintf(n1, sizeof n1, "%s.1", names[i]);
        *ok = rb && dyn_add_flexible(m, names[i], &rb, &fo, &pose, &b[i], ctx) == FX_OK &&
              dyn_add_node_point(m, b[i], n0, 1, &p[2 + 2 * i], ctx) == FX_OK &&
              dyn_add_node_point(m, b[i], n1, lp.nel + 1, &p[3 + 2 * i], ctx) == FX_OK;
    }
    const double z[3] = {0, 0, 0}, o4[3] = {l1, 0, 0};
    *ok = *ok && dyn_add_point(m, 0, "O2", z, &p[0], ctx) == FX_OK &&
          dyn_add_point(m, 0, "O4", o4, &p[1], ctx) == FX_OK &&
          dyn_add_joint(m, DYN_REVOLUTE, "A1", p[0], p[2], NULL, &j, ctx) == FX_OK &&
          dyn_joint_initial(m, j, a2, 0.0, ctx) == FX_OK &&
          dyn_drive_force(m, j, "5 + 2*sin(A1)", "seed 000", ctx) == FX_OK &&
          dyn_add_joint(m, DYN_REVOLUTE, "B", p[3], p[4], NULL, NULL, ctx) == FX_OK &&
          dyn_add_joint(m, DYN_REVOLUTE, "C", p[5], p[7], NULL, NULL, ctx) == FX_OK &&
          dyn_add_joint(m, DYN_REVOLUTE, "D", p[1], p[6], NULL, NULL, ctx) == FX_OK;
    double T = NAN;
    dyn_sim *s = NULL;
    dyn_opts o;
    dyn_opts_default(&o);
    o.h = 2e-4;
    o.rho_inf = 0.8;
    if (*ok && dyn_sim_create(&s, m, &o, ctx) == FX_OK) {
        double tp = 0, ap = dyn_joint_coord(s, j);
        while (dyn_sim_time(s) < 3.0 - 1e-9) {
            if (dyn_sim_step(s, 3.0, ctx)) break;
            const double t = dyn_sim_time(s), a = dyn_joint_coord(s, j);
            if (a >= a2 + 2 * M_PI) {
                T = tp + (a2 + 2 * M_PI - ap) / (a - ap) * (t - tp);
                break;
            }
            tp = t;
            ap = a;
        }
        fprintf(stderr, "  I = %.3g m^4: first frequencies crank %.3g, coupler %.3g, rocker "
                "%.3g Hz\n", I, dyn_body_freq_hz(m, b[0], 0), dyn_body_freq_hz(m, b[1], 0),
                dyn_body_freq_hz(m, b[2], 0));
    }
    if (fx_ctx_code(ctx)) {
        fprintf(stderr, "%s\n", fx_ctx_status(ctx)->msg);
        fx_ctx_clear(ctx);
        *ok = 0;
    }
    dyn_sim_destroy(&s);
    dyn_model_destroy(&m);
    return T;
}

static double rigid_revolution(void)
{
    const double mu = 7800 * 1e-4;
    fb_ref f = {3.0, 1.0, 2.0, 2.5, mu, 2 * mu, 2.5 * mu, 0.0, 5.0, 2.0, 1.0};
    double a = 1.1, w = 0.0, t = 0.0;
    const double h = 1e-4;
    while (t < 10) {
        const double ap = a;
        fb_rk4(&f, &a, &w, h, 1);
        t += h;
        if (a >= 1.1 + 2 * M_PI) return t - h + (1.1 + 2 * M_PI - ap) / (a - ap) * h;
    }
    return NAN;
}

int main(void)
{
    ctx = fx_ctx_create();
    fx_ctx_set_verbosity(ctx, FX_LOG_ERROR);
    const double Tr = rigid_revolution();
    int ok1, ok2;
    fprintf(stderr, "Ham's four-bar (seed 000), crank revolution from A1 = 1.1 rad at rest:\n");
    const double Tt = revolution(0.1 * 0.1 * 0.1 * 0.1 / 12, &ok1);
    const double r = sqrt(1e-4 / M_PI);
    const double Tb = revolution(M_PI * pow(r, 4) / 4, &ok2);
    fprintf(stderr, "  rigid (Lagrange/RK4) %.4f s; truss-like flexible links %.4f s (%+.3f%%); "
            "round rods in bending %.4f s (%+.2f%%)\n", Tr, Tt, 100 * (Tt / Tr - 1), Tb,
            100 * (Tb / Tr - 1));
    EXPECT(ok1 && ok2);
    EXPECT_NEAR(Tr, 1.8, 0.05, 0.0);
    /* flexible slightly slower than rigid (the seed's finding) */
    EXPECT(Tt >= Tr - 1e-4 * Tr);
    EXPECT_NEAR(Tt, Tr, 0.01, 0.0);
    EXPECT(Tb > Tr);
    fx_ctx_destroy(&ctx);
    return fx_test_done("dyn_seeds");
}
