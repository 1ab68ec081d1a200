/* Floquet stability of a running mechanism (src/dyn/dyn_shoot.c) against
 * its own transient: the seed 001 four-bar with the flexible coupler
 * (data/studies/seed001/fourbar.yaml, the full floating-frame dynamics,
 * 8 elastic modes, 2 % modal damping), at its 308.44 rpm (stable) and at
 * 4500 rpm (inside the band the stability sweep finds unstable).
 * - The shot orbit is the periodic response: a plain simulation from the
 *   study's start, after the start-up has decayed (30 periods), follows it
 *   step by step over a period.
 * - From the periodic orbit x* plus a small perturbation, a plain
 *   simulation's deviations d_k = x(kT) - x* obey d_{k+1} = Phi d_k; once
 *   the dominant pair of multipliers is left, d_{k+2} = p d_{k+1} + q d_k
 *   (Prony's method, least squares over the 16 states), and the roots of
 *   z^2 - p z - q are those multipliers.  The transient's growth (decay)
 *   rate log|z| / T equals the Floquet prediction log(rho) / T.
 * - The forward-difference monodromy does not depend on its step.
 * - What goes unstable at 4500 rpm: the coupler's first bending mode alone,
 *   at -1 (a principal parametric resonance, docs/frf.md). */
#include "dyn_test_util.h"

#include <lapacke.h>   /* after it: complex.h's I */

/* The largest |root| of z^2 - p z - q. */
static double prony_rho(const double *d0, const double *d1, const double *d2, size_t n)
{
    double a11 = 0, a12 = 0, a22 = 0, b1 = 0, b2 = 0;
    for (size_t i = 0; i < n; i++) {
        a11 += d1[i] * d1[i];
        a12 += d1[i] * d0[i];
        a22 += d0[i] * d0[i];
        b1 += d1[i] * d2[i];
        b2 += d0[i] * d2[i];
    }
    const double det = a11 * a22 - a12 * a12;
    const double p = (b1 * a22 - a12 * b2) / det, q = (a11 * b2 - a12 * b1) / det;
    const double disc = p * p + 4 * q;
    if (disc < 0) return sqrt(-q);   /* a complex pair: |z|^2 = -q */
    return fmax(fabs(0.5 * (p + sqrt(disc))), fabs(0.5 * (p - sqrt(disc))));
}

/* The elastic coordinates' indices in q (planar bodies: 3 frame
 * coordinates first); returns their count. */
static size_t elastic_at(const dyn_model *m, size_t *at, size_t max)
{
    size_t k = 0;
    for (size_t b = 1; b < dyn_model_nbodies(m); b++)
        for (size_t j = 0; j < dyn_body_nelastic(m, b) && k < max; j++)
            at[k++] = dyn_body_offset(m, b) + 3 + j;
    return k;
}

/* The periodic response without the start-up: the shot orbit against a
 * plain simulation from the study's own start (elastic coordinates at
 * rest) after `periods` periods, step by step over the last one (every
 * elastic coordinate, relative to the orbit's largest).  Returns that
 * largest difference. */
static double orbit_vs_transient(dyn_model *m, const dyn_opts *o0, int periods, fx_ctx *ctx)
{
    double T = NAN, err = NAN;
    size_t joint, at[64];
    double w;
    EXPECT_OK(ctx, dyn_shoot_driver(m, &joint, &w, ctx));
    T = 2 * M_PI / fabs(w);
    dyn_shoot *sh = NULL;
    EXPECT_OK(ctx, dyn_shoot_periodic(m, o0, T, NULL, &sh, ctx));
    if (!sh) return err;
    const size_t ne = elastic_at(m, at, 64);
    EXPECT(2 * ne == sh->n);
    dyn_opts o = *o0;
    o.adaptive = 0;
    o.h = T / (double)sh->steps;
    dyn_sim *orb = NULL, *run = NULL;
    EXPECT_OK(ctx, dyn_sim_create(&orb, m, &o, ctx));
    EXPECT_OK(ctx, dyn_sim_create(&run, m, &o, ctx));
    const size_t nq = orb ? dyn_sim_nq(orb) : 0;
    double *q = calloc(nq, sizeof *q), *v = calloc(nq, sizeof *v);
    double *path = calloc(sh->steps * ne, sizeof *path);
    if (orb && run && q && v && path) {
        /* the orbit: one period from x* */
        memcpy(q, dyn_sim_q(orb), nq * sizeof *q);
        memcpy(v, dyn_sim_qd(orb), nq * sizeof *v);
        for (size_t i = 0; i < ne; i++) {
            q[at[i]] = sh->x[i];
            v[at[i]] = sh->x[ne + i];
        }
        EXPECT_OK(ctx, dyn_sim_restart_state(orb, q, v, ctx));
        double size = 0;
        for (size_t k = 0; k < sh->steps && !fx_ctx_code(ctx); k++) {
            if (dyn_sim_step(orb, 1e30, ctx)) dyn_test_step_failed(ctx);
            for (size_t i = 0; i < ne; i++) {
                path[ne * k + i] = dyn_sim_q(orb)[at[i]];
                size = fmax(size, fabs(path[ne * k + i]));
            }
        }
        /* the transient: periods - 1 periods, then the last step by step */
        const size_t skip = sh->steps * (size_t)(periods - 1);
        for (size_t k = 0; k < skip && !fx_ctx_code(ctx); k++)
            if (dyn_sim_step(run, 1e30, ctx)) dyn_test_step_failed(ctx);
        double e0 = 0;
        for (size_t i = 0; i < ne; i++) e0 = fmax(e0, fabs(dyn_sim_q(run)[at[i]] - sh->x[i]));
        err = 0;
        for (size_t k = 0; k < sh->steps && !fx_ctx_code(ctx); k++) {
            if (dyn_sim_step(run, 1e30, ctx)) dyn_test_step_failed(ctx);
            for (size_t i = 0; i < ne; i++)
                err = fmax(err, fabs(dyn_sim_q(run)[at[i]] - path[ne * k + i]));
        }
        err /= size;
        fprintf(stderr, "seed 001 at %g rpm: orbit |q_f| up to %.4g; a transient from rest "
                "after %d periods (%zu steps each) %.3g of it off at t = %d T, %.3g over the "
                "last period (Floquet rho %.4f: start-up decayed to %.1e)\n",
                w * 30 / M_PI, size, periods, sh->steps, e0 / size, periods - 1, err,
                sh->floquet->rho, pow(sh->floquet->rho, periods - 1));
    }
    free(q);
    free(v);
    free(path);
    dyn_sim_destroy(&orb);
    dyn_sim_destroy(&run);
    dyn_shoot_destroy(&sh);
    return err;
}

/* The periodic orbit at rpm (so: NULL for the defaults), NULL on failure. */
static dyn_shoot *shoot_at(dyn_model *m, const dyn_opts *o, size_t joint, double rpm,
                           const dyn_shoot_opts *so, fx_ctx *ctx)
{
    const double w = rpm * M_PI / 30;
    dyn_shoot *sh = NULL;
    EXPECT_OK(ctx, dyn_shoot_set_speed(m, joint, w, ctx));
    EXPECT_OK(ctx, dyn_shoot_periodic(m, o, 2 * M_PI / w, so, &sh, ctx));
    return sh;
}

/* The finite-difference monodromy does not depend on its step: at speed
 * rpm, Phi and rho with the shots' relative step 1e-5 and 1e-7 against
 * the default 1e-6 (their largest differences, relative, out). */
static void fd_step_independent(dyn_model *m, const dyn_opts *o, size_t joint, double rpm,
                                double *dphi, double *drho, fx_ctx *ctx)
{
    *dphi = *drho = NAN;
    dyn_shoot *ref = shoot_at(m, o, joint, rpm, NULL, ctx);
    if (!ref) return;
    const size_t nn = ref->n * ref->n;
    double big = 0;
    for (size_t i = 0; i < nn; i++) big = fmax(big, fabs(ref->Phi[i]));
    *dphi = *drho = 0;
    for (int k = 0; k < 2; k++) {
        dyn_shoot_opts so;
        dyn_shoot_opts_default(&so);
        so.fd_step = k ? 1e-7 : 1e-5;
        dyn_shoot *sh = shoot_at(m, o, joint, rpm, &so, ctx);
        if (!sh) break;
        for (size_t i = 0; i < nn; i++) *dphi = fmax(*dphi, fabs(sh->Phi[i] - ref->Phi[i]) / big);
        *drho = fmax(*drho, fabs(sh->floquet->rho / ref->floquet->rho - 1));
        dyn_shoot_destroy(&sh);
    }
    fprintf(stderr, "seed 001 at %g rpm: fd steps 1e-5 and 1e-7 against 1e-6: Phi %.2e, rho "
            "%.2e apart (relative)\n", rpm, *dphi, *drho);
    dyn_shoot_destroy(&ref);
}

/* What goes unstable at rpm: the largest multiplier (re, im out) and the
 * share of each elastic coordinate in its eigenvector (share[i] = |v_i| /
 * max |v_j| over the coordinates, not the rates). */
static void dominant(dyn_model *m, const dyn_opts *o, size_t joint, double rpm, double *re,
                     double *im, double *share, fx_ctx *ctx)
{
    dyn_shoot *sh = shoot_at(m, o, joint, rpm, NULL, ctx);
    if (!sh) return;
    const size_t n = sh->n, ne = n / 2;
    EXPECT(ne <= 64);
    double *A = ne <= 64 ? malloc(n * n * sizeof *A) : NULL, *wr = malloc(n * sizeof *wr);
    double *wi = malloc(n * sizeof *wi), *V = malloc(n * n * sizeof *V);
    if (A && wr && wi && V) {
        memcpy(A, sh->Phi, n * n * sizeof *A);
        EXPECT(LAPACKE_dgeev(LAPACK_COL_MAJOR, 'N', 'V', (lapack_int)n, A, (lapack_int)n, wr,
                             wi, NULL, 1, V, (lapack_int)n) == 0);
        size_t k = 0;
        for (size_t i = 1; i < n; i++)
            if (hypot(wr[i], wi[i]) > hypot(wr[k], wi[k])) k = i;
        *re = wr[k];
        *im = wi[k];
        double big = 0;
        for (size_t i = 0; i < ne; i++) big = fmax(big, fabs(V[i + n * k]));
        for (size_t i = 0; i < ne; i++) share[i] = fabs(V[i + n * k]) / big;
        fprintf(stderr, "seed 001 at %g rpm: largest multiplier %.6f%+.6fi, its eigenvector's "
                "elastic coordinates:", rpm, *re, *im);
        for (size_t i = 0; i < ne; i++) fprintf(stderr, " %.1e", share[i]);
        fputc('\n', stderr);
    }
    free(A);
    free(wr);
    free(wi);
    free(V);
    dyn_shoot_destroy(&sh);
}

/* At speed rpm: the Floquet rho and the transient's, over `periods`. */
static void check_speed(dyn_model *m, const dyn_opts *o0, size_t joint, double rpm,
                        int periods, double *rho_floquet, double *rho_transient, fx_ctx *ctx)
{
    *rho_floquet = *rho_transient = NAN;
    const double w = rpm * M_PI / 30, T = 2 * M_PI / w;
    dyn_shoot *sh = shoot_at(m, o0, joint, rpm, NULL, ctx);
    if (!sh) return;
    *rho_floquet = sh->floquet->rho;
    const size_t n = sh->n, ne = n / 2;
    size_t at[64];
    EXPECT(elastic_at(m, at, 64) == ne);
    dyn_opts o = *o0;
    o.adaptive = 0;
    o.h = T / (double)sh->steps;
    dyn_sim *s = NULL;
    EXPECT_OK(ctx, dyn_sim_create(&s, m, &o, ctx));
    const size_t nq = s ? dyn_sim_nq(s) : 0;
    double *q = calloc(nq, sizeof *q), *v = calloc(nq, sizeof *v);
    double *d = calloc((size_t)(periods + 1) * n, sizeof *d);
    double size = 0;
    for (size_t i = 0; i < ne; i++) size = fmax(size, fabs(sh->x[i]));
    if (s && q && v && d) {
        memcpy(q, dyn_sim_q(s), nq * sizeof *q);
        memcpy(v, dyn_sim_qd(s), nq * sizeof *v);
        for (size_t i = 0; i < ne; i++) {
            q[at[i]] = sh->x[i] + (i == 0 ? 1e-4 * size : 0.0);
            v[at[i]] = sh->x[ne + i];
        }
        EXPECT_OK(ctx, dyn_sim_restart_state(s, q, v, ctx));
        for (int p = 1; p <= periods && !fx_ctx_code(ctx); p++) {
            for (size_t st = 0; st < sh->steps; st++)
                if (dyn_sim_step(s, 1e30, ctx)) {
                    dyn_test_step_failed(ctx);
                    break;
                }
            for (size_t i = 0; i < ne; i++) {
                d[n * p + i] = dyn_sim_q(s)[at[i]] - sh->x[i];
                d[n * p + ne + i] = (dyn_sim_qd(s)[at[i]] - sh->x[ne + i]) / w;
            }
        }
        /* differences of successive deviations: the same recurrence,
         * without the offset of the transient's own orbit from x* (the
         * integrator carries its accelerations across periods, a shot
         * starts from consistent ones) */
        double *dd = d + n * (size_t)(periods - 3);
        for (size_t i = 0; i < 3 * n; i++) dd[i] = dd[i + n] - dd[i];
        *rho_transient = prony_rho(dd, dd + n, dd + 2 * n, n);
        fprintf(stderr, "seed 001 at %g rpm (T %.5f s, %zu steps, %d Newton): Floquet rho "
                "%.6f, transient over %d periods %.6f; rates log(rho)/T %.4f and %.4f 1/s\n",
                rpm, T, sh->steps, sh->iters, *rho_floquet, periods, *rho_transient,
                log(*rho_floquet) / T, log(*rho_transient) / T);
    }
    free(q);
    free(v);
    free(d);
    dyn_sim_destroy(&s);
    dyn_shoot_destroy(&sh);
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: test_dyn_stability DATA_DIR\n");
        return 2;
    }
    fx_ctx *ctx = fx_ctx_create();
    char path[4096];
    snprintf(path, sizeof path, "%s/studies/seed001/fourbar.yaml", argv[1]);
    dyn_study *st = NULL;
    EXPECT_OK(ctx, dyn_study_read(path, &st, ctx));
    if (!st) return fx_test_done("dyn_stability");
    dyn_model *m = dyn_study_model(st);
    const dyn_opts *o = dyn_study_opts(st);
    size_t joint;
    double w0;
    EXPECT_OK(ctx, dyn_shoot_driver(m, &joint, &w0, ctx));
    EXPECT_NEAR(w0 * 30 / M_PI, 308.44, 1e-12, 0);
    /* the shot orbit is the periodic response a long run settles into */
    const double e = orbit_vs_transient(m, o, 30, ctx);
    EXPECT(e <= 1e-7);
    double rf, rt;
    /* stable: the first coupler mode's pair, exp(-zeta w_1 T) ~ 0.31 */
    check_speed(m, o, joint, 308.44, 6, &rf, &rt, ctx);
    EXPECT(rf < 1);
    EXPECT_NEAR(log(rt), log(rf), 0, 1e-3);
    /* unstable: the transient grows at the predicted rate */
    check_speed(m, o, joint, 4500, 20, &rf, &rt, ctx);
    EXPECT(rf > 1.1);
    EXPECT_NEAR(log(rt), log(rf), 0, 1e-3);
    /* the forward differences' step does not matter (the elastic motion is
     * linear to 1e-8 over 1e-8 .. 1e-4 of the orbit's size) */
    double dphi, drho;
    fd_step_independent(m, o, joint, 4500, &dphi, &drho, ctx);
    EXPECT(dphi <= 1e-7 && drho <= 1e-7);
    /* the band is the principal parametric resonance of the coupler's first
     * bending mode: a real multiplier below -1 (the response at half the
     * crank frequency) whose eigenvector is that mode alone */
    double re = NAN, im = NAN, share[64] = {NAN};
    dominant(m, o, joint, 4500, &re, &im, share, ctx);
    EXPECT(re < -1.2 && im == 0);
    EXPECT_NEAR(share[0], 1, 0, 0);
    for (int i = 1; i < 8; i++) EXPECT(share[i] <= 1e-9);
    EXPECT_OK(ctx, dyn_shoot_set_speed(m, joint, w0, ctx));
    /* the sweep finds the band and gives the model its speed back */
    const double sp[3] = {4000 * M_PI / 30, 4500 * M_PI / 30, 5500 * M_PI / 30};
    dyn_stability *sw = NULL;
    EXPECT_OK(ctx, dyn_stability_sweep(m, o, sp, 3, NULL, &sw, ctx));
    if (sw) {
        EXPECT(sw->rho[0] < 1 && sw->rho[1] > 1 && sw->rho[2] < 1);
        EXPECT(sw->nbands == 1);
        EXPECT(sw->band[0] == 1 && sw->band[1] == 1);
        EXPECT(sw->coord[1] == 0);   /* the first mode, as dominant() finds */
    }
    dyn_stability_destroy(&sw);
    double w1;
    EXPECT_OK(ctx, dyn_shoot_driver(m, &joint, &w1, ctx));
    EXPECT_NEAR(w1, w0, 1e-15, 0);
    dyn_study_destroy(&st);
    fx_ctx_destroy(&ctx);
    return fx_test_done("dyn_stability");
}
