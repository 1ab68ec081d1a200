/* Flexible bodies in the floating frame, against independent references:
 * - a link clamped to ground through its frame: the static tip deflection
 *   it is released from is P L^3 / 3EI; it then oscillates at the reduced
 *   model's first frequency (and near the Euler-Bernoulli cantilever's
 *   1.8751^2 sqrt(EI / rho A L^4) / 2 pi) and decays at the Rayleigh ratio
 *   zeta = alpha / 2w + beta w / 2 given by two ratios at two frequencies;
 * - a very stiff flexible coupler reproduces the rigid four-bar of the
 *   one-DOF Lagrange / RK4 reference (fourbar_ref.h) to 1e-4;
 * - an undamped four-bar with a flexible coupler swinging under gravity
 *   keeps its energy within 1e-6 of the largest kinetic energy with
 *   rho_inf = 1; with Rayleigh damping the energy decays monotonically.
 * The links are fe beams reduced by src/reduce (beam_link.h, which also
 * checks the reducer's field mass data against quadrature). */
#include <math.h>
#include <stdlib.h>

#include "beam_link.h"
#include "dyn_test_util.h"
#include "flexcms/dense.h"
#include "flexcms/dyn.h"
#include "fx_test.h"

static fx_ctx *ctx;

static void test_clamped_release(void)
{
    link_props lp = {0.5, 7.1e10, 40e-6, 9e-12 * 1e3, 2770, 10, 6};
    red_body *rb = beam_link(&lp, ctx);
    EXPECT(rb != NULL);
    if (!rb) {
        fx_test_report(ctx, "beam_link");
        fx_ctx_clear(ctx);
        return;
    }
    EXPECT_NEAR(beam_link_mass_check, 0.0, 0.0, 1e-10);
    EXPECT_NEAR(beam_link_S_check, 0.0, 0.0, 1e-10);
    fprintf(stderr, "beam link: fe mass vs quadrature G_xx + G_yy %.2g, reducer's S, sx vs "
            "quadrature %.2g\n", beam_link_mass_check, beam_link_S_check);
    EXPECT_NEAR(rb->mass, lp.rho * lp.A * lp.L, 1e-12, 0.0);
    dyn_model *m = NULL;
    EXPECT_OK(ctx, dyn_model_create(&m, 2, ctx));
    dyn_flex_opts fo = dyn_test_clamped(DYN_DAMP_TWO_RATIOS);
    size_t b, tipn = (size_t)lp.nel + 1;
    dyn_pose pose = {{0, 0, 0}, 0.0, {0}};
    /* the ratios are placed at the first two frequencies below */
    fo.zeta[0] = fo.zeta[1] = 0.02;
    fo.freq_hz[0] = 1.0;
    fo.freq_hz[1] = 2.0;
    {
        /* first a body without damping to learn its frequencies */
        dyn_model *m0 = NULL;
        red_body *rb0 = beam_link(&lp, ctx);
        dyn_flex_opts f0 = fo;
        f0.damping = DYN_DAMP_NONE;
        size_t b0;
        EXPECT_OK(ctx, dyn_model_create(&m0, 2, ctx));
        EXPECT_OK(ctx, dyn_add_flexible(m0, "link", &rb0, &f0, &pose, &b0, ctx));
        fo.freq_hz[0] = dyn_body_freq_hz(m0, b0, 0);
        fo.freq_hz[1] = dyn_body_freq_hz(m0, b0, 1);
        dyn_model_destroy(&m0);
    }
    long iuy = -1;
    for (size_t k = 0; k < rb->nb; k++)
        if (rb->bnode[k] == (long)tipn && rb->bcomp[k] == 2) iuy = (long)k;
    EXPECT(iuy >= 0);
    const size_t n = rb->n;
    EXPECT_OK(ctx, dyn_add_flexible(m, "link", &rb, &fo, &pose, &b, ctx));
    dyn_test_clamp(m, b, ctx);
    const size_t nf = dyn_body_nelastic(m, b);
    const double f1 = dyn_body_freq_hz(m, b, 0), w1 = 2 * M_PI * f1;
    const double EI = lp.E * lp.I, rA = lp.rho * lp.A;
    const double f1_eb = 1.87510407 * 1.87510407 * sqrt(EI / (rA * pow(lp.L, 4))) / (2 * M_PI);
    fprintf(stderr, "clamped link: reduced first frequency %.6f Hz, Euler-Bernoulli %.6f Hz\n",
            f1, f1_eb);
    EXPECT_NEAR(f1, f1_eb, 1e-4, 0.0);
    /* static deflection under a tip load P (UY of the tip node) */
    const double P = 0.5;
    const double *Kf = dyn_body_elastic_stiffness(m, b), *B = dyn_body_basis(m, b);
    double *q0 = calloc(nf, sizeof *q0), *Kc = malloc(nf * nf * sizeof *Kc);
    for (size_t j = 0; j < nf; j++) q0[j] = P * B[iuy + n * j];
    memcpy(Kc, Kf, nf * nf * sizeof *Kc);
    EXPECT_OK(ctx, fx_dense_posv(nf, 1, Kc, nf, q0, nf, ctx));
    double tip = 0.0;
    for (size_t j = 0; j < nf; j++) tip += B[iuy + n * j] * q0[j];
    EXPECT_NEAR(tip, P * pow(lp.L, 3) / (3 * EI), 1e-9, 0.0);
    EXPECT_OK(ctx, dyn_body_initial_elastic(m, b, q0, ctx));
    double alpha, beta;
    dyn_body_rayleigh(m, b, &alpha, &beta);
    const double zeta1 = alpha / (2 * w1) + beta * w1 / 2;
    EXPECT_NEAR(zeta1, 0.02, 1e-12, 0.0);
    dyn_sim *s = dyn_test_sim(m, 1.0 / (f1 * 400), 1.0, ctx);
    if (s) {
        const size_t off = dyn_body_offset(m, b);
        double tprev = 0, xprev = dyn_sim_q(s)[off + 3], first = NAN, last = NAN;
        double peaks[64];
        int nz = 0, np = 0;
        double x1 = xprev, x2 = xprev;
        double tipx[3] = {0};
        const double tipx0[3] = {lp.L, 0, 0};
        dyn_recovered_position(s, b, (long)tipn, tipx0, tipx);
        EXPECT_NEAR(tipx[1], tip, 1e-9, 0.0);
        const double t_end = 12.0 / f1;
        while (dyn_sim_time(s) < t_end - 1e-12) {
            if (dyn_sim_step(s, t_end, ctx)) break;
            const double t = dyn_sim_time(s), x = dyn_sim_q(s)[off + 3];
            if (xprev < 0 && x >= 0) {
                const double tc = tprev + (-xprev) / (x - xprev) * (t - tprev);
                if (nz == 0) first = tc;
                last = tc;
                nz++;
            }
            /* peaks of |x| by a parabola through three samples */
            if (x2 > 0 && x1 > x2 && x1 > x && np < 64) {
                const double den = x2 - 2 * x1 + x;
                peaks[np++] = x1 - 0.125 * (x2 - x) * (x2 - x) / den;
            }
            x2 = x1;
            x1 = x;
            tprev = t;
            xprev = x;
        }
        const double Td = (last - first) / (nz - 1);
        const double fd = 1.0 / Td, fd_ref = f1 * sqrt(1 - zeta1 * zeta1);
        const double dec = log(peaks[0] / peaks[np - 1]) / (np - 1);
        const double zeta = dec / sqrt(4 * M_PI * M_PI + dec * dec);
        fprintf(stderr, "released link: damped frequency %.6f Hz (reduced model %.6f Hz), "
                "decay ratio %.6f (Rayleigh %.6f) over %d peaks\n", fd, fd_ref, zeta, zeta1, np);
        EXPECT_NEAR(fd, fd_ref, 2e-4, 0.0);
        EXPECT_NEAR(zeta, zeta1, 1e-2, 0.0);
    }
    free(q0);
    free(Kc);
    dyn_sim_destroy(&s);
    dyn_model_destroy(&m);
}

/* The four-bar of fb_ref (dyn_test_util.h), the coupler a flexible beam
 * link with a pinned frame (fo: node 1 to node nel+1). */
static dyn_model *fourbar_flex(const fb_ref *f, double a2, const char *torque,
                               const link_props *lp, const dyn_flex_opts *fo, size_t *bcoupler)
{
    dyn_test_fb o = {.torque = torque};
    o.flex[1] = beam_link(lp, ctx);
    o.fo[1] = *fo;
    size_t b[3];
    dyn_model *m = o.flex[1] ? dyn_test_fourbar(f, a2, &o, b, ctx) : NULL;
    if (m) *bcoupler = b[1];
    return m;
}

/* beam props giving mass m over length L and first pinned-pinned bending
 * frequency f (Euler-Bernoulli) */
static link_props link_for(double L, double mass, double f, int nel, size_t nmodes)
{
    link_props lp = {L, 7.0e10, 1e-4, 0, mass / (1e-4 * L), nel, nmodes};
    const double rA = mass / L, k = 2 * L * L * f / M_PI;
    lp.I = rA * k * k / lp.E;
    return lp;
}

static void test_stiff_coupler(void)
{
    fb_ref f = {0.3, 0.1, 0.35, 0.25, 0.5, 1.2, 0.9, -9.81, 0.15, 0.07, 1.0};
    link_props lp = link_for(f.l3, f.m3, 4000.0, 8, 4);
    lp.E *= 400;   /* axial frequency near 20 kHz, same bending stiffness */
    lp.I /= 400;
    const dyn_flex_opts fo = dyn_test_pinned(lp.nel + 1, 0);
    size_t bcp;
    dyn_model *m = fourbar_flex(&f, 0.6, "0.15 + 0.07*sin(A1)", &lp, &fo, &bcp);
    EXPECT(m != NULL);
    if (!m) return;
    fprintf(stderr, "stiff coupler: %zu elastic coordinates, first frequency %.1f Hz\n",
            dyn_body_nelastic(m, bcp), dyn_body_freq_hz(m, bcp, 0));
    dyn_sim *s = dyn_test_sim(m, 1e-4, 0.8, ctx);
    if (s)
        fprintf(stderr, "stiff flexible coupler vs rigid Lagrange/RK4: crank angle max rel "
                "error %.3g\n", dyn_test_fourbar_vs_rk4(s, m, &f, 0.6, ctx));
    dyn_sim_destroy(&s);
    dyn_model_destroy(&m);
}

static void energy_run(double alpha, double beta, double *drel, int *monotone, int *swings)
{
    fb_ref f = {3.0, 1.0, 3.5, 2.5, 5.0, 12.0, 9.0, -9.81, 0.0, 0.0, 1.0};
    link_props lp = link_for(f.l3, f.m3, 8.0, 8, 3);
    dyn_flex_opts fo = dyn_test_pinned(lp.nel + 1, 3);
    if (alpha > 0 || beta > 0) {
        fo.damping = DYN_DAMP_RAYLEIGH;
        fo.alpha = alpha;
        fo.beta = beta;
    }
    size_t bcp;
    dyn_model *m = fourbar_flex(&f, 2.5, NULL, &lp, &fo, &bcp);
    EXPECT(m != NULL);
    if (!m) {
        fprintf(stderr, "model: %s\n", fx_ctx_status(ctx)->msg);
        fx_ctx_clear(ctx);
        return;
    }
    dyn_sim *s = dyn_test_sim(m, 1e-4, 1.0, ctx);
    *monotone = 1;
    *swings = 0;
    if (s) {
        const dyn_test_energy e = dyn_test_fourbar_energy(s, m, 6.0, ctx);
        *drel = e.drel;
        *monotone = e.monotone;
        *swings = e.swings;
        fprintf(stderr, "flexible four-bar, alpha %g beta %g: %d swings, max strain energy "
                "%.3g J, max |dE| / max T = %.3g, final E - E0 = %.3g J\n", alpha, beta,
                e.swings, e.smax, e.drel, e.dend);
    }
    dyn_sim_destroy(&s);
    dyn_model_destroy(&m);
}

static void test_energy_flex(void)
{
    double d;
    int mono, sw;
    energy_run(0, 0, &d, &mono, &sw);
    EXPECT(sw >= 4);
    EXPECT_NEAR(d, 0.0, 0.0, 1e-6);
    energy_run(0.5, 2e-3, &d, &mono, &sw);
    EXPECT(mono);
}

int main(void)
{
    ctx = fx_ctx_create();
    fx_ctx_set_verbosity(ctx, FX_LOG_ERROR);
    test_clamped_release();
    test_stiff_coupler();
    test_energy_flex();
    fx_ctx_destroy(&ctx);
    return fx_test_done("dyn_flex");
}
