/* Strain and stress at a reduced body's gauges from a flexible body's
 * elastic coordinates, and the quasi-static response (include/flexcms/dyn.h,
 * "Stress at gauges"; docs/run.md).
 *
 * The body file holds strain and stress rows at each gauge (reduce
 * --gauge: Erec, Srec over [u_b; eta]); the body's basis B maps its elastic
 * coordinates ([u_b; eta] = B q_f), so strain = Erec B q_f.  The elastic
 * equations are Mf q'' + Df q' + Kf q = Q(t), Q the loads of the rigid-body
 * motion; the quasi-static response drops the elastic inertia and damping,
 * Kf q_qs = Q: q_qs = q + Kf^-1 (Mf q'' + Df q'), with the body's own Mf,
 * Kf and Df, the matrices the integrator uses (modal damping included). */
#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "dyn_impl.h"
#include "flexcms/dense.h"

struct dyn_gauges {
    size_t nf, ng;
    const dyn__body *b;          /* the body (the model outlives this)     */
    double *G, *H;               /* 6 ng x nf: Erec B, Srec B              */
    double *L;                   /* nf x nf: Cholesky factor of Kf         */
    double *y;                   /* nf: workspace                          */
};

void dyn_gauges_destroy(dyn_gauges **pg)
{
    if (!pg || !*pg) return;
    dyn_gauges *g = *pg;
    free(g->G);
    free(g->H);
    free(g->L);
    free(g->y);
    free(g);
    *pg = NULL;
}

fx_code dyn_gauges_create(dyn_gauges **out, const dyn_model *m, size_t body, fx_ctx *ctx)
{
    *out = NULL;
    if (body >= m->nbodies || m->bodies[body].kind != DYN__FLEX)
        return FX_FAIL(ctx, FX_EINVAL, "gauges: body %zu is not a flexible body", body);
    const dyn__body *b = &m->bodies[body];
    const red_body *rb = b->rb;
    const size_t nf = b->nf, n = rb->n, nr = 6 * rb->ngauge;
    if (nf == 0)
        return FX_FAIL(ctx, FX_EINVAL, "gauges: body '%s' has no elastic coordinates", b->name);
    dyn_gauges *g = fx_calloc(ctx, 1, sizeof *g);
    if (!g) return fx_ctx_code(ctx);
    g->nf = nf;
    g->ng = rb->ngauge;
    g->b = b;
    g->G = fx_malloc(ctx, nr * nf + 1, sizeof *g->G);
    g->H = fx_malloc(ctx, nr * nf + 1, sizeof *g->H);
    g->L = fx_malloc(ctx, nf * nf, sizeof *g->L);
    g->y = fx_malloc(ctx, nf, sizeof *g->y);
    if (fx_ctx_code(ctx)) {
        dyn_gauges_destroy(&g);
        return fx_ctx_code(ctx);
    }
    if (nr) {
        fx_dense_gemm(0, 0, nr, nf, n, 1.0, rb->Erec, nr, b->B, n, 0.0, g->G, nr);
        fx_dense_gemm(0, 0, nr, nf, n, 1.0, rb->Srec, nr, b->B, n, 0.0, g->H, nr);
    }
    memcpy(g->L, b->Kf, nf * nf * sizeof *g->L);
    if (LAPACKE_dpotrf(LAPACK_COL_MAJOR, 'U', (lapack_int)nf, g->L, (lapack_int)nf) != 0) {
        dyn_gauges_destroy(&g);
        return FX_FAIL(ctx, FX_ENOTSPD, "gauges: body '%s': the elastic stiffness is not "
                       "positive definite", b->name);
    }
    *out = g;
    return FX_OK;
}

size_t dyn_gauges_count(const dyn_gauges *g) { return g->ng; }
size_t dyn_gauges_nelastic(const dyn_gauges *g) { return g->nf; }

void dyn_gauges_eval(const dyn_gauges *g, const double *qf, double *eps, double *sig)
{
    const size_t nr = 6 * g->ng;
    for (size_t k = 0; k < g->ng; k++) {
        fx_dense_gemm(0, 0, 6, 1, g->nf, 1.0, g->G + 6 * k, nr, qf, g->nf, 0.0, eps + 6 * k, 6);
        fx_dense_gemm(0, 0, 6, 1, g->nf, 1.0, g->H + 6 * k, nr, qf, g->nf, 0.0, sig + 6 * k, 6);
    }
}

void dyn_gauges_quasi_static(dyn_gauges *g, const double *qf, const double *qfd,
                             const double *qfdd, double *qqs)
{
    const size_t nf = g->nf;
    const dyn__body *b = g->b;
    double *y = g->y;
    /* Rayleigh: Kf^-1 Df q' = Kf^-1 Mf alpha q' + beta q' exactly (fewer
     * round-offs); otherwise (modal) the body's Df. */
    const int rayleigh = isfinite(b->alpha) && isfinite(b->beta);
    if (rayleigh) {
        for (size_t j = 0; j < nf; j++) qqs[j] = qfdd[j] + b->alpha * qfd[j];
        fx_dense_gemm(0, 0, nf, 1, nf, 1.0, b->Mf, nf, qqs, nf, 0.0, y, nf);
    } else {
        fx_dense_gemm(0, 0, nf, 1, nf, 1.0, b->Mf, nf, qfdd, nf, 0.0, y, nf);
        fx_dense_gemm(0, 0, nf, 1, nf, 1.0, b->Df, nf, qfd, nf, 1.0, y, nf);
    }
    LAPACKE_dpotrs(LAPACK_COL_MAJOR, 'U', (lapack_int)nf, 1, g->L, (lapack_int)nf, y,
                   (lapack_int)nf);
    for (size_t j = 0; j < nf; j++) qqs[j] = qf[j] + y[j] + (rayleigh ? b->beta * qfd[j] : 0);
}

double dyn_von_mises(const double s[6])
{
    const double a = s[0] - s[1], b = s[1] - s[2], c = s[2] - s[0];
    return sqrt(0.5 * (a * a + b * b + c * c) + 3 * (s[3] * s[3] + s[4] * s[4] + s[5] * s[5]));
}

void dyn_sim_elastic(const dyn_sim *s, const dyn_model *m, size_t body, const double **q,
                     const double **qd, const double **qdd)
{
    const size_t off = dyn_body_offset(m, body) + (m->dim == 3 ? 7 : 3);
    *q = dyn_sim_q(s) + off;
    *qd = dyn_sim_qd(s) + off;
    *qdd = dyn_sim_qdd(s) + off;
}
