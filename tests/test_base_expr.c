/* Piecewise expressions: values and derivatives against closed forms,
 * one-sided derivatives at a switch (finite, never the NaN a Dirac delta
 * gives), the Kane-Ryan-Banerjee spin-up profile, and refusals. */
#include <math.h>
#include <string.h>

#include "flexcms/expr.h"
#include "fx_test.h"

static const char *const tvars[] = {"t", "q", "qd"};
static const char *const tders[] = {"t", "t t", "q", "qd"};

static fx_expr *make(fx_ctx *ctx, const char *text)
{
    fx_expr *e = NULL;
    EXPECT_OK(ctx, fx_expr_create(&e, text, 3, tvars, 4, tders, "test", ctx));
    return e;
}

static double at(const fx_expr *e, size_t which, double t, double q, double qd)
{
    const double v[3] = {t, q, qd};
    return fx_expr_eval(e, which, v);
}

static void test_smooth(fx_ctx *ctx)
{
    fx_expr *e = make(ctx, "sin(t)*t^2 + q*qd");
    if (!e) return;
    EXPECT_EQ_INT(fx_expr_npieces(e), 1);
    for (double t = -1; t <= 2; t += 0.75) {
        EXPECT_NEAR(at(e, 0, t, 2, 3), sin(t) * t * t + 6, 1e-14, 1e-15);
        EXPECT_NEAR(at(e, 1, t, 2, 3), cos(t) * t * t + 2 * t * sin(t), 1e-13, 1e-14);
        EXPECT_NEAR(at(e, 2, t, 2, 3), -sin(t) * t * t + 4 * t * cos(t) + 2 * sin(t), 1e-13,
                    1e-14);
        EXPECT_NEAR(at(e, 3, t, 2, 3), 3, 0, 0);
        EXPECT_NEAR(at(e, 4, t, 2, 3), 2, 0, 0);
    }
    fx_expr_destroy(&e);
}

/* A ramp then hold: value, one-sided rate and acceleration, exactly at the
 * corner too. */
static void test_ramp(fx_ctx *ctx)
{
    fx_expr *e = make(ctx, "if(t < 1, t^2, 2*t - 1)");
    if (!e) return;
    EXPECT_EQ_INT(fx_expr_npieces(e), 2);
    EXPECT_NEAR(at(e, 0, 0.5, 0, 0), 0.25, 1e-15, 0);
    EXPECT_NEAR(at(e, 1, 0.5, 0, 0), 1.0, 1e-15, 0);
    EXPECT_NEAR(at(e, 2, 0.5, 0, 0), 2.0, 1e-15, 0);
    EXPECT_NEAR(at(e, 0, 1.0, 0, 0), 1.0, 1e-15, 0);    /* the t >= 1 branch */
    EXPECT_NEAR(at(e, 1, 1.0, 0, 0), 2.0, 1e-15, 0);
    EXPECT_NEAR(at(e, 2, 1.0, 0, 0), 0.0, 0, 0);
    EXPECT_NEAR(at(e, 0, 3.0, 0, 0), 5.0, 1e-15, 0);
    fx_expr_destroy(&e);

    /* min, max, abs, step and nesting, against the same by hand. */
    e = make(ctx, "if(min(t, 2) > 1, abs(t - 3), 4*step(t - 0.5)) + max(t, 0)^2");
    if (!e) return;
    const double ts[] = {-1, 0.25, 0.5, 0.75, 1.5, 2.5, 3.0, 3.5, 5};
    for (size_t k = 0; k < sizeof ts / sizeof *ts; k++) {
        const double t = ts[k];
        const double a = fmin(t, 2) > 1 ? fabs(t - 3) : (t - 0.5 >= 0 ? 4 : 0);
        const double da = fmin(t, 2) > 1 ? (t - 3 >= 0 ? 1 : -1) : 0;
        const double m = fmax(t, 0);
        EXPECT_NEAR(at(e, 0, t, 0, 0), a + m * m, 1e-15, 0);
        EXPECT_NEAR(at(e, 1, t, 0, 0), da + (t >= 0 ? 2 * t : 0), 1e-15, 0);
        EXPECT(isfinite(at(e, 2, t, 0, 0)));
    }
    fx_expr_destroy(&e);

    /* A friction-like torque: the derivative by the rate takes the side. */
    e = make(ctx, "if(qd > 0, 2*qd, -3*qd) + q^2");
    if (!e) return;
    EXPECT_NEAR(at(e, 4, 0, 1, 1), 2, 0, 0);
    EXPECT_NEAR(at(e, 4, 0, 1, -1), -3, 0, 0);
    EXPECT_NEAR(at(e, 3, 0, 1.5, -1), 3, 0, 0);
    fx_expr_destroy(&e);
}

/* The hub angle of the spin-up beam (Kane, Ryan and Banerjee 1987):
 * theta = (Ws/Ts) (t^2/2 + (Ts/2pi)^2 (cos(2 pi t/Ts) - 1)) for t < Ts,
 * Ws (t - Ts/2) after: rate and acceleration in closed form. */
static void test_spinup(fx_ctx *ctx)
{
    const double Ws = 6, Ts = 15, c = Ts / (2 * M_PI);
    fx_expr *e = make(ctx, "if(t < 15, (6/15)*(t^2/2 + (15/(2*pi))^2*(cos(2*pi*t/15) - 1)), "
                           "6*(t - 15/2))");
    if (!e) return;
    const double ts[] = {0, 3, 7.5, 14.999, 15, 20};
    for (size_t k = 0; k < sizeof ts / sizeof *ts; k++) {
        const double t = ts[k];
        double th, w, a;
        if (t < Ts) {
            th = Ws / Ts * (t * t / 2 + c * c * (cos(t / c) - 1));
            w = Ws / Ts * (t - c * sin(t / c));
            a = Ws / Ts * (1 - cos(t / c));
        } else {
            th = Ws * (t - Ts / 2);
            w = Ws;
            a = 0;
        }
        EXPECT_NEAR(at(e, 0, t, 0, 0), th, 1e-13, 1e-13);
        EXPECT_NEAR(at(e, 1, t, 0, 0), w, 1e-13, 1e-13);
        EXPECT_NEAR(at(e, 2, t, 0, 0), a, 1e-12, 1e-12);
    }
    /* Continuous in value and rate at Ts: the two sides agree. */
    EXPECT_NEAR(at(e, 0, Ts * (1 - 1e-12), 0, 0), at(e, 0, Ts, 0, 0), 1e-10, 0);
    EXPECT_NEAR(at(e, 1, Ts * (1 - 1e-12), 0, 0), at(e, 1, Ts, 0, 0), 1e-10, 0);
    fx_expr_destroy(&e);
}

static void refused(fx_ctx *ctx, const char *text, const char *why)
{
    fx_expr *e = NULL;
    EXPECT(fx_expr_create(&e, text, 3, tvars, 4, tders, "joint 'A' torque", ctx) == FX_EPARSE);
    EXPECT(e == NULL);
    EXPECT_STR_CONTAINS(fx_ctx_status(ctx)->msg, "joint 'A' torque: ");
    EXPECT_STR_CONTAINS(fx_ctx_status(ctx)->msg, why);
    fx_ctx_clear(ctx);
}

static void test_refused(fx_ctx *ctx)
{
    refused(ctx, "sin(x)", "unknown variable 'x' in \"sin(x)\" (expected t, q, qd)");
    refused(ctx, "if(t < 1, x, 2)", "unknown variable 'x'");
    refused(ctx, "if(t > 1, q)", "if() takes 3 arguments");
    refused(ctx, "min(t)", "min() takes 2 arguments, not 1");
    refused(ctx, "if(t, 1, 2)", "must be one comparison");
    refused(ctx, "if(t == 1, 1, 2)", "must be one comparison");
    refused(ctx, "if(0 < t < 1, 1, 2)", "must be one comparison");
    refused(ctx, "abs(t", "unbalanced parentheses");
    refused(ctx, "t +* 2", "cannot parse expression");
    /* 11 independent switches: 2048 pieces. */
    refused(ctx, "step(t-1)+step(t-2)+step(t-3)+step(t-4)+step(t-5)+step(t-6)+step(t-7)+"
                 "step(t-8)+step(t-9)+step(t-10)+step(t-11)", "more than 1024 smooth pieces");
    /* Nesting that would be exponential is cut by the same bound. */
    char deep[512] = "";
    for (int k = 0; k < 40; k++) strcat(deep, "abs(");
    strcat(deep, "t");
    for (int k = 0; k < 40; k++) strcat(deep, ")");
    refused(ctx, deep, "smooth pieces");
}

int main(void)
{
    fx_ctx *ctx = fx_ctx_create();
    fx_ctx_set_verbosity(ctx, FX_LOG_ERROR);
    test_smooth(ctx);
    test_ramp(ctx);
    test_spinup(ctx);
    test_refused(ctx);
    fx_ctx_destroy(&ctx);
    return fx_test_done("base_expr");
}
