/* Floquet multipliers (src/dyn/dyn_floquet.c) of the Mathieu oscillator
 * x'' + (delta + eps cos t) x = 0, period 2 pi, against its stability chart:
 * the first instability tongue about delta = 1/4 is bounded, for small
 * eps, by delta = 1/4 +- eps/2 - eps^2/8 -+ eps^3/32 + O(eps^4) (the
 * Mathieu characteristic values a_1, b_1 = 1 +- q - q^2/8 -+ q^3/64 with
 * a = 4 delta, q = 2 eps; Abramowitz & Stegun 20.2.25).  Also: the undamped system conserves phase volume, so the
 * multipliers' product det Phi(T) = 1; with constant coefficients
 * (eps = 0) they are exp(+-i sqrt(delta) T); a damped oscillator's are
 * exp(-c T / 2) in modulus. */
#include "fx_test.h"
#include "flexcms/dyn.h"

typedef struct mathieu { double delta, eps, c; } mathieu;

static void rhs(double t, const double *x, double *dx, void *user)
{
    const mathieu *p = user;
    dx[0] = x[1];
    dx[1] = -(p->delta + p->eps * cos(t)) * x[0] - p->c * x[1];
}

static double rho(double delta, double eps, fx_ctx *ctx)
{
    mathieu p = {delta, eps, 0.0};
    dyn_floquet *f = NULL;
    double r = NAN;
    EXPECT_OK(ctx, dyn_floquet_linear(2, rhs, &p, 2 * M_PI, 2000, &f, ctx));
    if (f) r = f->rho;
    dyn_floquet_destroy(&f);
    return r;
}

/* The tongue's edge between a stable d_out and an unstable d_in, by
 * bisection on rho > 1 + 1e-7. */
static double edge(double d_out, double d_in, double eps, fx_ctx *ctx)
{
    for (int it = 0; it < 40; it++) {
        const double d = 0.5 * (d_out + d_in);
        if (rho(d, eps, ctx) > 1 + 1e-7) d_in = d;
        else d_out = d;
    }
    return 0.5 * (d_out + d_in);
}

int main(void)
{
    fx_ctx *ctx = fx_ctx_create();
    /* eps = 0: multipliers exp(+-i sqrt(delta) 2 pi) */
    mathieu p = {0.3, 0.0, 0.0};
    dyn_floquet *f = NULL;
    EXPECT_OK(ctx, dyn_floquet_linear(2, rhs, &p, 2 * M_PI, 2000, &f, ctx));
    if (f) {
        const double th = sqrt(0.3) * 2 * M_PI;
        EXPECT_NEAR(f->mre[0], cos(th), 0, 1e-10);
        EXPECT_NEAR(fabs(f->mim[0]), fabs(sin(th)), 0, 1e-10);
        EXPECT_NEAR(f->rho, 1.0, 0, 1e-10);
    }
    dyn_floquet_destroy(&f);
    /* damped, c = 0.05: |multiplier| = exp(-c T / 2) */
    p = (mathieu){0.3, 0.0, 0.05};
    EXPECT_OK(ctx, dyn_floquet_linear(2, rhs, &p, 2 * M_PI, 2000, &f, ctx));
    if (f) EXPECT_NEAR(f->rho, exp(-0.05 * M_PI), 1e-10, 0);
    dyn_floquet_destroy(&f);
    /* the tongue at eps = 0.1 and 0.2: inside unstable, outside stable,
     * det Phi = 1, the edges at 1/4 +- eps/2 - eps^2/8 to O(eps^3) */
    const double eps_list[2] = {0.1, 0.2};
    for (int k = 0; k < 2; k++) {
        const double e = eps_list[k];
        p = (mathieu){0.25, e, 0.0};
        EXPECT_OK(ctx, dyn_floquet_linear(2, rhs, &p, 2 * M_PI, 2000, &f, ctx));
        if (f) {
            const double det = f->Phi[0] * f->Phi[3] - f->Phi[1] * f->Phi[2];
            EXPECT_NEAR(det, 1.0, 0, 1e-10);
            EXPECT(f->rho > 1.1);                 /* deep inside the tongue */
        }
        dyn_floquet_destroy(&f);
        EXPECT(rho(0.25 + 0.8 * e, e, ctx) < 1 + 1e-9);   /* outside: on the unit circle */
        EXPECT(rho(0.25 - 0.8 * e, e, ctx) < 1 + 1e-9);
        const double up = edge(0.25 + 0.8 * e, 0.25, e, ctx);
        const double lo = edge(0.25 - 0.8 * e, 0.25, e, ctx);
        const double e3 = e * e * e / 32;
        const double want_up = 0.25 + e / 2 - e * e / 8 - e3;
        const double want_lo = 0.25 - e / 2 - e * e / 8 + e3;
        fprintf(stderr, "Mathieu eps %.1f: tongue %.7f .. %.7f, the series %.7f .. %.7f\n",
                e, lo, up, want_lo, want_up);
        /* what the series leaves out: O(eps^4) */
        EXPECT_NEAR(up, want_up, 0, e * e * e * e / 8);
        EXPECT_NEAR(lo, want_lo, 0, e * e * e * e / 8);
    }
    /* bad input */
    EXPECT(dyn_floquet_linear(2, rhs, &p, 0.0, 10, &f, ctx) == FX_EINVAL);
    fx_ctx_clear(ctx);
    fx_ctx_destroy(&ctx);
    return fx_test_done("dyn_floquet");
}
