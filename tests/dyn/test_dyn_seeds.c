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
#include "dyn_test_util.h"
#include "flexcms/dyn.h"
#include "fx_test.h"

static fx_ctx *ctx;

static double revolution(double I, int *ok)
{
    const double rho = 7800, E = 2.1e11, A = 1e-4;
    const double l[3] = {1.0, 2.0, 2.5}, l1 = 3.0, a2 = 1.1;
    fb_ref f = {l1, l[0], l[1], l[2], rho * A * l[0], rho * A * l[1], rho * A * l[2], 0, 5, 2, 1};
    dyn_test_fb fb = {.torque = "5 + 2*sin(A1)"};
    *ok = 1;
    for (int i = 0; i < 3; i++) {
        link_props lp = {l[i], E, A, I, rho, 6, 3};
        fb.flex[i] = beam_link(&lp, ctx);
        *ok &= fb.flex[i] != NULL;
        fb.fo[i] = dyn_test_pinned(lp.nel + 1, 3);
    }
    size_t b[3] = {0, 0, 0}, j = 0;
    dyn_model *m = *ok ? dyn_test_fourbar(&f, a2, &fb, b, ctx) : NULL;
    for (int i = 0; i < 3; i++) red_body_destroy(&fb.flex[i]);   /* if not taken */
    *ok = m && dyn_joint_find(m, "A1", &j);
    double T = NAN;
    dyn_sim *s = NULL;
    dyn_opts o;
    dyn_opts_default(&o);
    o.h = 2e-4;
    o.rho_inf = 0.8;
    if (*ok && dyn_sim_create(&s, m, &o, ctx) == FX_OK) {
        T = dyn_test_revolution_time(s, j, a2, 3.0, ctx);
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

int main(void)
{
    ctx = fx_ctx_create();
    fx_ctx_set_verbosity(ctx, FX_LOG_ERROR);
    const double mu = 7800 * 1e-4;
    const fb_ref fr = {3.0, 1.0, 2.0, 2.5, mu, 2 * mu, 2.5 * mu, 0.0, 5.0, 2.0, 1.0};
    const double Tr = fb_revolution_time(&fr, 1.1);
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
