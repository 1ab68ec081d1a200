/* The reduced body: allocation and release. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "flexcms/dense.h"
#include "flexcms/reduce.h"

fx_code red_body_alloc(red_body **out, int dim, size_t nb, size_t nm, size_t ninode,
                       size_t nrec, fx_ctx *ctx)
{
    if (dim != 2 && dim != 3)
        return FX_FAIL(ctx, FX_EINVAL, "a body is planar (2) or spatial (3), not %d", dim);
    red_body *b = fx_calloc(ctx, 1, sizeof *b);
    if (!b) return fx_ctx_code(ctx);
    const size_t n = nb + nm;
    b->dim = dim;
    b->n = n;
    b->nb = nb;
    b->nm = nm;
    b->ninode = ninode;
    b->nrec = nrec;
    b->K = fx_calloc(ctx, n * n, sizeof *b->K);
    b->M = fx_calloc(ctx, n * n, sizeof *b->M);
    b->bnode = fx_calloc(ctx, nb, sizeof *b->bnode);
    b->bcomp = fx_calloc(ctx, nb, sizeof *b->bcomp);
    b->inode = fx_calloc(ctx, ninode, sizeof *b->inode);
    b->ixyz = fx_calloc(ctx, 3 * ninode, sizeof *b->ixyz);
    b->freq_hz = fx_calloc(ctx, nm, sizeof *b->freq_hz);
    b->Ct = fx_calloc(ctx, 3 * n, sizeof *b->Ct);
    b->Cr = fx_calloc(ctx, 3 * n, sizeof *b->Cr);
    b->S = fx_calloc(ctx, 9 * n * n, sizeof *b->S);
    b->sx = fx_calloc(ctx, 9 * n, sizeof *b->sx);
    if (nrec) {
        b->rnode = fx_calloc(ctx, nrec, sizeof *b->rnode);
        b->rcomp = fx_calloc(ctx, nrec, sizeof *b->rcomp);
        b->Trec = fx_calloc(ctx, nrec * n, sizeof *b->Trec);
        if ((b->rxyz = fx_malloc(ctx, 3 * nrec, sizeof *b->rxyz)))
            for (size_t k = 0; k < 3 * nrec; k++) b->rxyz[k] = NAN;
    }
    if (fx_ctx_code(ctx) || red_body_set_provenance(b, NULL, NULL, NULL, ctx)) {
        red_body_destroy(&b);
        return fx_ctx_code(ctx);
    }
    *out = b;
    return FX_OK;
}

fx_code red_body_alloc_geometric(red_body *b, fx_ctx *ctx)
{
    if (!b->Kw) b->Kw = fx_calloc(ctx, 6 * b->n * b->n, sizeof *b->Kw);
    if (!b->Kb) b->Kb = fx_calloc(ctx, b->nb * b->n * b->n + 1, sizeof *b->Kb);
    return b->Kw && b->Kb ? FX_OK : fx_ctx_code(ctx);
}

fx_code red_body_alloc_gauges(red_body *b, size_t ngauge, fx_ctx *ctx)
{
    if (b->ngauge || !ngauge)
        return ngauge ? FX_FAIL(ctx, FX_EINVAL, "the body already has gauges") : FX_OK;
    b->gelem = fx_calloc(ctx, ngauge, sizeof *b->gelem);
    b->gxi = fx_calloc(ctx, 3 * ngauge, sizeof *b->gxi);
    b->Erec = fx_calloc(ctx, 6 * ngauge * b->n, sizeof *b->Erec);
    b->Srec = fx_calloc(ctx, 6 * ngauge * b->n, sizeof *b->Srec);
    if (!b->gelem || !b->gxi || !b->Erec || !b->Srec) {
        free(b->gelem);
        free(b->gxi);
        free(b->Erec);
        free(b->Srec);
        b->gelem = NULL;
        b->gxi = b->Erec = b->Srec = NULL;
        return fx_ctx_code(ctx);
    }
    b->ngauge = ngauge;
    return FX_OK;
}

fx_code red_body_set_provenance(red_body *b, const char *source, const char *options,
                                const char *units, fx_ctx *ctx)
{
    char *s = fx_aprintf(ctx, "%s", source ? source : "");
    char *o = fx_aprintf(ctx, "%s", options ? options : "");
    char *u = fx_aprintf(ctx, "%s", units ? units : "");
    if (!s || !o || !u) {
        free(s);
        free(o);
        free(u);
        return fx_ctx_code(ctx);
    }
    free(b->source);
    free(b->options);
    free(b->units);
    b->source = s;
    b->options = o;
    b->units = u;
    return FX_OK;
}

void red_body_destroy(red_body **pb)
{
    if (!pb || !*pb) return;
    red_body *b = *pb;
    free(b->source);
    free(b->options);
    free(b->units);
    free(b->K);
    free(b->M);
    free(b->bnode);
    free(b->bcomp);
    free(b->inode);
    free(b->ixyz);
    free(b->freq_hz);
    free(b->Ct);
    free(b->Cr);
    free(b->S);
    free(b->sx);
    free(b->Kw);
    free(b->Kb);
    free(b->rnode);
    free(b->rcomp);
    free(b->Trec);
    free(b->rxyz);
    free(b->gelem);
    free(b->gxi);
    free(b->Erec);
    free(b->Srec);
    free(b);
    *pb = NULL;
}

fx_code red_body_modes(const red_body *b, size_t nm_use, const unsigned char *fixed,
                       size_t *nfree, double **lambda, double **Q, fx_ctx *ctx)
{
    if (nm_use > b->nm)
        return FX_FAIL(ctx, FX_EINVAL, "%zu modal coordinates asked for; the body has %zu",
                       nm_use, b->nm);
    const size_t nu = b->nb + nm_use, n = b->n;
    size_t *keep = fx_malloc(ctx, nu, sizeof *keep), m = 0;
    if (!keep) return fx_ctx_code(ctx);
    for (size_t k = 0; k < nu; k++)
        if (k >= b->nb || !fixed || !fixed[k]) keep[m++] = k;
    double *A = fx_malloc(ctx, m ? m * m : 1, sizeof *A);
    double *B = fx_malloc(ctx, m ? m * m : 1, sizeof *B);
    double *w = fx_malloc(ctx, m ? m : 1, sizeof *w);
    double *X = fx_calloc(ctx, nu * (m ? m : 1), sizeof *X);
    fx_code rc = fx_ctx_code(ctx);
    if (!rc) {
        for (size_t j = 0; j < m; j++)
            for (size_t i = 0; i < m; i++) {
                A[i + j * m] = b->K[keep[i] + keep[j] * n];
                B[i + j * m] = b->M[keep[i] + keep[j] * n];
            }
        rc = fx_dense_sygv(m, A, m, B, m, w, ctx);
    }
    if (!rc) {
        for (size_t j = 0; j < m; j++)
            for (size_t i = 0; i < m; i++) X[keep[i] + j * nu] = A[i + j * m];
        *nfree = m;
        *lambda = w;
        *Q = X;
        w = X = NULL;
    }
    free(keep);
    free(A);
    free(B);
    free(w);
    free(X);
    return rc;
}
