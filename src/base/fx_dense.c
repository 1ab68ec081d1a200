/* Dense helpers over BLAS and LAPACK. */
#include "fx_impl.h"

#include <cblas.h>
#include <lapacke.h>
#include <stdlib.h>

#include "flexcms/dense.h"

void fx_dense_gemm(int transa, int transb, size_t m, size_t n, size_t k,
                   double alpha, const double *A, size_t lda, const double *B,
                   size_t ldb, double beta, double *C, size_t ldc)
{
    if (m == 0 || n == 0) return;
    cblas_dgemm(CblasColMajor, transa ? CblasTrans : CblasNoTrans,
                transb ? CblasTrans : CblasNoTrans, (int)m, (int)n, (int)k, alpha,
                A, (int)lda, B, (int)ldb, beta, C, (int)ldc);
}

/* LAPACK's info for the generalized symmetric drivers. */
static fx_code sygv_info(lapack_int info, size_t n, const char *routine, fx_ctx *ctx)
{
    if (info == 0) return FX_OK;
    if (info < 0)
        return FX_FAIL(ctx, FX_EINVAL, "%s: argument %d is invalid", routine,
                       (int)-info);
    if ((size_t)info > n)
        return FX_FAIL(ctx, FX_ENOTSPD, "%s: the mass matrix is not positive "
                       "definite (leading minor %zu of %zu)", routine,
                       (size_t)info - n, n);
    return FX_FAIL(ctx, FX_ENOCONV, "%s: %d eigenvalues did not converge",
                   routine, (int)info);
}

fx_code fx_dense_sygv(size_t n, double *A, size_t lda, double *B, size_t ldb,
                      double *w, fx_ctx *ctx)
{
    if (n == 0) return FX_OK;
    lapack_int info = LAPACKE_dsygvd(LAPACK_COL_MAJOR, 1, 'V', 'U', (lapack_int)n,
                                     A, (lapack_int)lda, B, (lapack_int)ldb, w);
    return sygv_info(info, n, "dsygvd", ctx);
}

fx_code fx_dense_sygvx(size_t n, double *A, size_t lda, double *B, size_t ldb,
                       size_t il, size_t iu, double *w, double *Z, size_t ldz,
                       fx_ctx *ctx)
{
    if (il < 1 || iu < il || iu > n)
        return FX_FAIL(ctx, FX_EINVAL, "dsygvx: eigenvalue range %zu..%zu outside "
                       "1..%zu", il, iu, n);
    lapack_int m = 0;
    lapack_int *ifail = malloc(n * sizeof *ifail);
    double *wall = malloc(n * sizeof *wall);
    if (!ifail || !wall) {
        free(ifail);
        free(wall);
        return FX_FAIL(ctx, FX_ENOMEM, "dsygvx workspace for n = %zu", n);
    }
    lapack_int info = LAPACKE_dsygvx(LAPACK_COL_MAJOR, 1, 'V', 'I', 'U', (lapack_int)n,
                                     A, (lapack_int)lda, B, (lapack_int)ldb, 0.0, 0.0,
                                     (lapack_int)il, (lapack_int)iu, 0.0, &m, wall, Z,
                                     (lapack_int)ldz, ifail);
    for (lapack_int k = 0; k < m; k++) w[k] = wall[k];
    free(ifail);
    free(wall);
    return sygv_info(info, n, "dsygvx", ctx);
}

fx_code fx_dense_posv(size_t n, size_t nrhs, double *A, size_t lda, double *B,
                      size_t ldb, fx_ctx *ctx)
{
    if (n == 0) return FX_OK;
    lapack_int info = LAPACKE_dposv(LAPACK_COL_MAJOR, 'U', (lapack_int)n,
                                    (lapack_int)nrhs, A, (lapack_int)lda, B,
                                    (lapack_int)ldb);
    if (info < 0)
        return FX_FAIL(ctx, FX_EINVAL, "dposv: argument %d is invalid", (int)-info);
    if (info > 0)
        return FX_FAIL(ctx, FX_ENOTSPD, "dposv: not positive definite (leading "
                       "minor %d of %zu)", (int)info, n);
    return FX_OK;
}
