/* Drivers and expressions: the expressions of the study file (libmatheval,
 * with their symbolic derivatives), motion tables (cubic splines), and what
 * a joint's drivers impose: the prescribed (motor) coordinate and the
 * generalized force of its torque driver and flexible coupling. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "dyn_impl.h"

void dyn__expr_free(dyn__expr *e)
{
    fx_expr_destroy(&e->f);
    free(e->text);
    e->text = NULL;
}

double dyn__expr_eval(const dyn__expr *e, dyn__which which, double t, double q, double qd)
{
    const double vals[] = {t, q, qd};
    return fx_expr_eval(e->f, (size_t)which, vals);
}

/* Parses text; a joint's name used as a variable is its coordinate q. */
fx_code dyn__expr_parse(dyn__expr *e, const char *text, int of_joint,
                        const char *joint_name, const char *where, fx_ctx *ctx)
{
    memset(e, 0, sizeof *e);
    const char *w = where ? where : "expression";
    size_t len = strlen(text);
    /* Substitute the joint name by q (whole identifiers only). */
    char *buf = fx_malloc(ctx, 2 * len + 8, 1);
    if (!buf) return fx_ctx_code(ctx);
    size_t jl = joint_name ? strlen(joint_name) : 0, o = 0;
    for (size_t i = 0; i < len;) {
        int idstart = i == 0 || !(text[i - 1] == '_' || (text[i - 1] >= '0' && text[i - 1] <= '9') ||
                                  ((text[i - 1] | 32) >= 'a' && (text[i - 1] | 32) <= 'z'));
        if (of_joint && jl && idstart && !strncmp(text + i, joint_name, jl)) {
            char c = text[i + jl];
            int idend = !(c == '_' || (c >= '0' && c <= '9') || ((c | 32) >= 'a' && (c | 32) <= 'z'));
            if (idend) {
                buf[o++] = 'q';
                i += jl;
                continue;
            }
        }
        buf[o++] = text[i++];
    }
    buf[o] = 0;
    /* The variables and derivatives in dyn__which order. */
    static const char *const vars[] = {"t", "q", "qd"};
    static const char *const ders[] = {"t", "t t", "q", "qd"};
    fx_code rc = fx_expr_create(&e->f, buf, of_joint ? 3 : 1, vars, of_joint ? 4 : 2, ders, w,
                                ctx);
    free(buf);
    if (rc) return rc;
    e->text = strdup(text);
    if (!e->text) {
        dyn__expr_free(e);
        return FX_FAIL(ctx, FX_ENOMEM, "expression text");
    }
    /* A constant or a function that cannot be evaluated at 0 is suspicious. */
    double v = dyn__expr_eval(e, DYN__F, 0.0, 0.0, 0.0);
    if (!isfinite(v)) fx_warn(ctx, "%s: \"%s\" is not finite at t = q = qd = 0", w, text);
    return FX_OK;
}

/* Natural or clamped cubic spline through (t, y): second derivatives y2
 * from the tridiagonal system (Thomas algorithm; u is n scratch). */
static void spline_setup(size_t n, const double *t, const double *y, double v0, double v1,
                         double *y2, double *u)
{
    if (isnan(v0)) {
        y2[0] = u[0] = 0.0;
    } else {
        y2[0] = -0.5;
        u[0] = 3.0 / (t[1] - t[0]) * ((y[1] - y[0]) / (t[1] - t[0]) - v0);
    }
    for (size_t i = 1; i + 1 < n; i++) {
        const double sig = (t[i] - t[i - 1]) / (t[i + 1] - t[i - 1]);
        const double p = sig * y2[i - 1] + 2.0;
        y2[i] = (sig - 1.0) / p;
        const double d = (y[i + 1] - y[i]) / (t[i + 1] - t[i]) -
                         (y[i] - y[i - 1]) / (t[i] - t[i - 1]);
        u[i] = (6.0 * d / (t[i + 1] - t[i - 1]) - sig * u[i - 1]) / p;
    }
    double qn = 0.0, un = 0.0;
    if (!isnan(v1)) {
        const double h = t[n - 1] - t[n - 2];
        qn = 0.5;
        un = 3.0 / h * (v1 - (y[n - 1] - y[n - 2]) / h);
    }
    y2[n - 1] = (un - qn * u[n - 2]) / (qn * y2[n - 2] + 1.0);
    for (size_t k = n - 1; k-- > 0;) y2[k] = y2[k] * y2[k + 1] + u[k];
}

/* Value and first two derivatives of the spline at t; straight lines
 * with the end slopes outside [t0, tn]. */
static void spline_eval(const dyn__spline *sp, double t, double f[3])
{
    const size_t n = sp->n;
    const double *x = sp->t, *y = sp->y, *y2 = sp->y2;
    size_t lo = 0, hi = n - 1;
    if (t < x[0] || t > x[n - 1]) {
        const int end = t > x[n - 1];
        const size_t i = end ? n - 2 : 0;
        const double h = x[i + 1] - x[i];
        const double slope = (y[i + 1] - y[i]) / h +
                             (end ? h * (y2[i] + 2 * y2[i + 1]) / 6 : -h * (2 * y2[i] + y2[i + 1]) / 6);
        const double te = end ? x[n - 1] : x[0], ye = end ? y[n - 1] : y[0];
        f[0] = ye + slope * (t - te);
        f[1] = slope;
        f[2] = 0.0;
        return;
    }
    while (hi - lo > 1) {
        const size_t mid = (lo + hi) / 2;
        if (x[mid] > t) hi = mid;
        else lo = mid;
    }
    const double h = x[hi] - x[lo], a = (x[hi] - t) / h, b = (t - x[lo]) / h;
    f[0] = a * y[lo] + b * y[hi] + ((a * a * a - a) * y2[lo] + (b * b * b - b) * y2[hi]) * h * h / 6;
    f[1] = (y[hi] - y[lo]) / h + (-(3 * a * a - 1) * y2[lo] + (3 * b * b - 1) * y2[hi]) * h / 6;
    f[2] = a * y2[lo] + b * y2[hi];
}

void dyn__spline_free(dyn__spline **sp)
{
    if (!*sp) return;
    free((*sp)->t);
    free((*sp)->y);
    free((*sp)->y2);
    free(*sp);
    *sp = NULL;
}

fx_code dyn__spline_create(dyn__spline **out, size_t n, const double *t, const double *q,
                          double v0, double v1, fx_ctx *ctx)
{
    dyn__spline *sp = fx_calloc(ctx, 1, sizeof *sp);
    double *u = fx_malloc(ctx, n, sizeof *u);
    if (sp) {
        sp->t = fx_malloc(ctx, n, sizeof *sp->t);
        sp->y = fx_malloc(ctx, n, sizeof *sp->y);
        sp->y2 = fx_malloc(ctx, n, sizeof *sp->y2);
    }
    if (fx_ctx_code(ctx)) {
        dyn__spline_free(&sp);
        free(u);
        return fx_ctx_code(ctx);
    }
    sp->n = n;
    memcpy(sp->t, t, n * sizeof *t);
    memcpy(sp->y, q, n * sizeof *q);
    spline_setup(n, t, q, v0, v1, sp->y2, u);
    free(u);
    *out = sp;
    return FX_OK;
}

void dyn__motion_eval(const dyn__joint *j, double t, double f[3])
{
    if (j->table) {
        spline_eval(j->table, t, f);
        return;
    }
    f[0] = dyn__expr_eval(&j->mexpr, DYN__F, t, 0, 0);
    f[1] = dyn__expr_eval(&j->mexpr, DYN__DT, t, 0, 0);
    f[2] = dyn__expr_eval(&j->mexpr, DYN__DTT, t, 0, 0);
}

double dyn__joint_drive(const dyn__joint *j, double t, double s, double rate, double *ds,
                        double *drate)
{
    double tau = 0.0, tq = 0.0, tv = 0.0;
    if (j->force) {
        tau = dyn__expr_eval(&j->fexpr, DYN__F, t, s, rate);
        if (ds) tq = dyn__expr_eval(&j->fexpr, DYN__DQ, t, s, rate);
        if (drate) tv = dyn__expr_eval(&j->fexpr, DYN__DQD, t, s, rate);
    }
    if (j->flex) {
        double f[3];
        dyn__motion_eval(j, t, f);
        tau += j->kflex * (f[0] - s) + j->cflex * (f[1] - rate);
        tq -= j->kflex;
        tv -= j->cflex;
    }
    if (ds) *ds = tq;
    if (drate) *drate = tv;
    return tau;
}
