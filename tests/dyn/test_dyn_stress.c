/* Stress at a reduced body's gauges on a simulation's own state
 * (dyn_gauges, src/dyn/dyn_stress.c).  A link clamped to ground, released
 * from a static tip deflection, vibrates; at every step:
 * - strain and stress equal the body file's rows times [u_b; eta] = B q_f,
 *   summed by hand as the simulation's own gauge channel does (1e-12);
 * - the quasi-static response, in modal coordinates (rediag: Mf = I, Kf =
 *   diag w^2), is the closed form q_i + (q_i'' + 2 zeta_i w_i q_i') / w_i^2
 *   with the study's modal ratios zeta_i (1e-10 of max |q|; in this free
 *   vibration without loads it is zero up to the integrator's error), and with
 *   Rayleigh damping q_i + (q_i'' + alpha q_i') / w_i^2 + beta q_i'.  The
 *   former tool left modal damping out: its result misses the damping term,
 *   which this motion makes larger than 1e-3 of the response. */
#include <math.h>
#include <stdlib.h>

#include "beam_link.h"
#include "dyn_test_util.h"
#include "flexcms/dense.h"
#include "flexcms/dyn.h"
#include "fx_test.h"

enum { NG = 2 };

static void run(fx_ctx *ctx, dyn_damping_kind kind)
{
    link_props lp = {0.5, 7.1e10, 40e-6, 9e-12 * 1e3, 2770, 10, 6};
    red_body *rb = beam_link(&lp, ctx);
    if (!rb) {
        EXPECT(rb != NULL);
        return;
    }
    /* two gauges with rows of known numbers over [u_b; eta] */
    const size_t n = rb->n;
    EXPECT_OK(ctx, red_body_alloc_gauges(rb, NG, ctx));
    for (size_t q = 0; q < n; q++)
        for (size_t r = 0; r < 6 * NG; r++) {
            rb->Erec[r + 6 * NG * q] = 1e-3 * sin(1.0 + r + 7.0 * q);
            rb->Srec[r + 6 * NG * q] = 7e7 * cos(2.0 + 3.0 * r + q);
        }
    dyn_model *m = NULL;
    EXPECT_OK(ctx, dyn_model_create(&m, 2, ctx));
    dyn_flex_opts fo = {0};
    fo.ref = DYN_REF_CLAMPED;
    fo.node_a = 1;
    fo.rediag = 1;
    fo.damping = kind;
    const double zeta[4] = {0.05, 0.02, 0.08, 0.03};
    if (kind == DYN_DAMP_MODAL) {
        for (int k = 0; k < 4; k++) fo.zeta[k] = zeta[k];
        fo.nzeta = 4;
    } else {
        fo.alpha = 3.0;
        fo.beta = 2e-5;
    }
    size_t b, pg, pb;
    dyn_pose pose = {{0, 0, 0}, 0.0, {0}};
    EXPECT_OK(ctx, dyn_add_flexible(m, "link", &rb, &fo, &pose, &b, ctx));
    const double z[3] = {0, 0, 0};
    EXPECT_OK(ctx, dyn_add_point(m, 0, "wall", z, &pg, ctx));
    EXPECT_OK(ctx, dyn_add_node_point(m, b, "root", 1, &pb, ctx));
    EXPECT_OK(ctx, dyn_add_joint(m, DYN_FIXED, "clamp", pg, pb, NULL, NULL, ctx));
    const size_t nf = dyn_body_nelastic(m, b);
    double *q0 = calloc(nf, sizeof *q0);
    for (size_t j = 0; j < nf; j++) q0[j] = 1e-3 / (1.0 + j);   /* several modes at once */
    EXPECT_OK(ctx, dyn_body_initial_elastic(m, b, q0, ctx));
    dyn_gauges *g = NULL;
    EXPECT_OK(ctx, dyn_gauges_create(&g, m, b, ctx));
    const double f1 = dyn_body_freq_hz(m, b, 0);
    dyn_sim *s = dyn_test_sim(m, 1.0 / (f1 * 200), 0.9, ctx);
    if (!s || !g) goto done;
    EXPECT_EQ_INT(dyn_gauges_count(g), NG);
    EXPECT_EQ_INT(dyn_gauges_nelastic(g), nf);
    double alpha, beta;
    dyn_body_rayleigh(m, b, &alpha, &beta);
    const double *B = dyn_body_basis(m, b);
    const red_body *body = NULL;
    (void)body;
    double eps[6 * NG], sig[6 * NG], qs[64], worst_eval = 0, worst_qs = 0, damp_part = 0;
    for (int step = 0; step < 400; step++) {
        if (step && dyn_sim_step(s, 1e9, ctx)) {
            EXPECT(0);
            break;
        }
        const double *q, *qd, *qdd;
        dyn_sim_elastic(s, m, b, &q, &qd, &qdd);
        dyn_gauges_eval(g, q, eps, sig);
        /* by hand: sum over [u_b; eta] of the row times B q_f */
        double smax = 0, emax = 0, de = 0, ds = 0;
        for (size_t r = 0; r < 6 * NG; r++) {
            double e = 0, sg = 0;
            for (size_t k = 0; k < n; k++) {
                double u = 0;
                for (size_t j = 0; j < nf; j++) u += B[k + n * j] * q[j];
                e += 1e-3 * sin(1.0 + r + 7.0 * k) * u;
                sg += 7e7 * cos(2.0 + 3.0 * r + k) * u;
            }
            de = fmax(de, fabs(eps[r] - e));
            ds = fmax(ds, fabs(sig[r] - sg));
            emax = fmax(emax, fabs(e));
            smax = fmax(smax, fabs(sg));
        }
        worst_eval = fmax(worst_eval, fmax(de / emax, ds / smax));
        dyn_gauges_quasi_static(g, q, qd, qdd, qs);
        double qmax = 0, d = 0, dp = 0;
        for (size_t i = 0; i < nf; i++) {
            const double w = 2 * M_PI * dyn_body_freq_hz(m, b, i), w2 = w * w;
            const double c = kind == DYN_DAMP_MODAL ? 2 * zeta[i < 4 ? i : 3] * w : alpha;
            const double ref = q[i] + (qdd[i] + c * qd[i]) / w2 +
                               (kind == DYN_DAMP_MODAL ? 0 : beta * qd[i]);
            qmax = fmax(qmax, fabs(q[i]));
            d = fmax(d, fabs(qs[i] - ref));
            dp = fmax(dp, fabs(c * qd[i] / w2));
        }
        worst_qs = fmax(worst_qs, d / qmax);
        damp_part = fmax(damp_part, dp / qmax);
    }
    fprintf(stderr, "%s damping: gauge rows %.2g, quasi-static vs closed form %.2g, damping "
            "term up to %.2g of the response\n", kind == DYN_DAMP_MODAL ? "modal" : "Rayleigh",
            worst_eval, worst_qs, damp_part);
    EXPECT(worst_eval < 1e-12);
    EXPECT(worst_qs < 1e-10);
    EXPECT(damp_part > 1e-3);   /* the test sees damping left out */
    /* the von Mises stress of a uniaxial state is its magnitude */
    const double ux[6] = {-3.0, 0, 0, 0, 0, 0}, sh[6] = {0, 0, 0, 2.0, 0, 0};
    EXPECT_NEAR(dyn_von_mises(ux), 3.0, 1e-15, 0);
    EXPECT_NEAR(dyn_von_mises(sh), 2.0 * sqrt(3.0), 1e-15, 0);
done:
    dyn_sim_destroy(&s);
    dyn_gauges_destroy(&g);
    /* a rigid body has no gauges */
    dyn_gauges *none = NULL;
    EXPECT(dyn_gauges_create(&none, m, 0, ctx) == FX_EINVAL && !none);
    fx_ctx_clear(ctx);
    dyn_model_destroy(&m);
    free(q0);
}

int main(void)
{
    fx_ctx *ctx = fx_ctx_create();
    fx_ctx_set_verbosity(ctx, FX_LOG_ERROR);
    run(ctx, DYN_DAMP_MODAL);
    run(ctx, DYN_DAMP_RAYLEIGH);
    fx_ctx_destroy(&ctx);
    return fx_test_done("dyn_stress");
}
