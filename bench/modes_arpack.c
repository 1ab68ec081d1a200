/* The eigensolver choice, measured: ARPACK-ng (dsaupd/dseupd, mode 3,
 * B-inner product, one vector per solve) against flexcms's block Lanczos
 * (eig_solve) on the same K, M, the same shift and the same CHOLMOD factor
 * settings.  Prints one JSON line per method.
 *
 * Usage: modes_arpack K.mtx M.mtx NEV [BLOCK ...] */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "flexcms/eig.h"
#include "flexcms/io.h"

void dsaupd_(int *ido, const char *bmat, const int *n, const char *which, const int *nev,
             const double *tol, double *resid, const int *ncv, double *v, const int *ldv,
             int *iparam, int *ipntr, double *workd, double *workl, const int *lworkl,
             int *info, size_t lbmat, size_t lwhich);
void dseupd_(const int *rvec, const char *howmny, int *select, double *d, double *z,
             const int *ldz, const double *sigma, const char *bmat, const int *n,
             const char *which, const int *nev, const double *tol, double *resid,
             const int *ncv, double *v, const int *ldv, int *iparam, int *ipntr,
             double *workd, double *workl, const int *lworkl, int *info, size_t lhowmny,
             size_t lbmat, size_t lwhich);

static double diag_scale(const cholmod_sparse *K, const cholmod_sparse *M)
{
    double s = 0;
    for (size_t j = 0; j < K->nrow; j++) {
        const double m = fx_sparse_get(M, (fx_idx)j, (fx_idx)j);
        const double k = fx_sparse_get(K, (fx_idx)j, (fx_idx)j);
        if (m > 0 && k / m > s) s = k / m;
    }
    return s;
}

static int run_arpack(const cholmod_sparse *K, const cholmod_sparse *M, int nev,
                      double *lam, fx_ctx *ctx)
{
    const int n = (int)K->nrow, ncv = 2 * nev + 1 < n ? 2 * nev + 1 : n;
    const double sigma = -1e-9 * diag_scale(K, M), tol = 1e-11;
    cholmod_sparse *A = NULL;
    fx_chol *F = NULL;
    double t0 = fx_wtime();
    if (fx_sparse_add(K, 1.0, M, -sigma, &A, ctx) ||
        fx_chol_create(&F, A, "K - sigma M", NULL, ctx))
        return 1;
    const double tfac = fx_wtime() - t0;
    const int lworkl = ncv * (ncv + 8);
    double *resid = calloc((size_t)n, sizeof *resid);
    double *V = malloc(sizeof(double) * (size_t)n * (size_t)ncv);
    double *workd = malloc(sizeof(double) * 3 * (size_t)n);
    double *workl = malloc(sizeof(double) * (size_t)lworkl);
    double *Z = malloc(sizeof(double) * (size_t)n * (size_t)nev);
    double *d = malloc(sizeof(double) * (size_t)nev);
    int *select = calloc((size_t)ncv, sizeof *select);
    int iparam[11] = {0}, ipntr[14] = {0}, ido = 0, info = 0, nop = 0;
    iparam[0] = 1;
    iparam[2] = 1000;
    iparam[6] = 3;
    t0 = fx_wtime();
    for (;;) {
        dsaupd_(&ido, "G", &n, "LM", &nev, &tol, resid, &ncv, V, &n, iparam, ipntr,
                workd, workl, &lworkl, &info, 1, 2);
        double *x = workd + ipntr[0] - 1, *y = workd + ipntr[1] - 1;
        if (ido == -1 || ido == 1) {
            /* y = (K - sigma M)^{-1} M x; for ido = 1, M x is at ipntr[2]. */
            if (ido == -1) {
                if (fx_sparse_mult(M, 0, 1.0, x, (size_t)n, 0.0, y, (size_t)n, 1, ctx))
                    return 1;
            } else {
                memcpy(y, workd + ipntr[2] - 1, sizeof(double) * (size_t)n);
            }
            if (fx_chol_solve(F, y, (size_t)n, 1, ctx)) return 1;
            nop++;
        } else if (ido == 2) {
            if (fx_sparse_mult(M, 0, 1.0, x, (size_t)n, 0.0, y, (size_t)n, 1, ctx)) return 1;
        } else {
            break;
        }
    }
    const double titer = fx_wtime() - t0;
    int rvec = 1, ierr = 0;
    if (info >= 0)
        dseupd_(&rvec, "A", select, d, Z, &n, &sigma, "G", &n, "LM", &nev, &tol, resid,
                &ncv, V, &n, iparam, ipntr, workd, workl, &lworkl, &ierr, 1, 1, 2);
    for (int k = 0; k < nev; k++) lam[k] = d[k];
    printf("{\"method\":\"arpack\",\"n\":%d,\"nev\":%d,\"ncv\":%d,\"info\":%d,\"ierr\":%d,"
           "\"solves\":%d,\"factor_s\":%.3f,\"iterations_s\":%.3f,\"f1_hz\":%.6f}\n", n, nev,
           ncv, info, ierr, nop, tfac, titer, sqrt(d[0]) / (2 * M_PI));
    free(resid);
    free(V);
    free(workd);
    free(workl);
    free(Z);
    free(d);
    free(select);
    fx_chol_destroy(&F, ctx);
    fx_sparse_free(&A, ctx);
    return info < 0 || ierr != 0;
}

/* Seconds so far in shift, ordering and factorization. */
static double factor_seconds(const fx_ctx *ctx)
{
    double t = 0;
    for (size_t i = 0; i < fx_timing_count(ctx); i++)
        if (!strcmp(fx_timing_name(ctx, i), "factorization") ||
            !strcmp(fx_timing_name(ctx, i), "ordering") ||
            !strcmp(fx_timing_name(ctx, i), "shift"))
            t += fx_timing_seconds(ctx, i);
    return t;
}

int main(int argc, char **argv)
{
    if (argc < 4) {
        fprintf(stderr, "usage: modes_arpack K.mtx M.mtx NEV [BLOCK ...]\n");
        return 2;
    }
    fx_ctx *ctx = fx_ctx_create();
    cholmod_sparse *K = NULL, *M = NULL;
    const int nev = atoi(argv[3]);
    if (fx_mm_read_sparse(argv[1], &K, NULL, ctx) || fx_mm_read_sparse(argv[2], &M, NULL, ctx))
        goto fail;
    double *lam = malloc(sizeof(double) * (size_t)nev);
    if (run_arpack(K, M, nev, lam, ctx)) goto fail;
    for (int a = 4; a < argc; a++) {
        eig_opts o;
        eig_opts_default(&o);
        o.nev = (size_t)nev;
        o.block = (size_t)atoi(argv[a]);
        o.certify = 0;
        eig_result *r = NULL;
        const double f0 = factor_seconds(ctx), t0 = fx_wtime();
        if (eig_solve(K, M, &o, &r, NULL, ctx)) goto fail;
        const double tfac = factor_seconds(ctx) - f0;
        double maxdiff = 0;
        for (int k = 0; k < nev; k++) maxdiff = fmax(maxdiff, fabs(r->lambda[k] / lam[k] - 1));
        printf("{\"method\":\"block-lanczos\",\"block\":%zu,\"solves\":%zu,\"restarts\":%zu,"
               "\"factor_s\":%.3f,\"iterations_s\":%.3f,\"max_rel_diff_vs_arpack\":%.2e}\n",
               r->block, r->nsolve, r->nrestart, tfac, fx_wtime() - t0 - tfac, maxdiff);
        eig_result_destroy(&r);
    }
    free(lam);
    fx_sparse_free(&K, ctx);
    fx_sparse_free(&M, ctx);
    fx_ctx_destroy(&ctx);
    return 0;
fail: {
    char buf[1200];
    fprintf(stderr, "modes_arpack: %s\n", fx_status_format(fx_ctx_status(ctx), buf, sizeof buf));
    return 1;
}
}
