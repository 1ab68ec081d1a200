/* Dense helpers over BLAS and LAPACK. */
#include "fx_impl.h"

#include <cblas.h>
#include <lapacke.h>
#include <stdlib.h>

#include "flexcms/dense.h"

/* Tall and skinny products (a long dimension of a million rows against
 * blocks of tens of columns: Lanczos's Gram-Schmidt and basis updates, the
 * projections of a reduction) are memory-bound, and OpenBLAS runs them on
 * one thread (its small-matrix kernels); split over the long dimension they
 * use the bandwidth of every core.  Below these sizes one call is better. */
enum { GEMM_SPLIT_ROWS = 65536, GEMM_SPLIT_SMALL = 512 };

typedef struct gemm_job {
    int transa, transb, np;
    size_t m, n, k;
    double alpha, beta;
    const double *A, *B;
    size_t lda, ldb, ldc;
    double *C, *part;            /* part: np - 1 partial m x n blocks (k split) */
} gemm_job;

static void gemm_call(int ta, int tb, size_t m, size_t n, size_t k, double alpha,
                      const double *A, size_t lda, const double *B, size_t ldb, double beta,
                      double *C, size_t ldc)
{
    cblas_dgemm(CblasColMajor, ta ? CblasTrans : CblasNoTrans, tb ? CblasTrans : CblasNoTrans,
                (int)m, (int)n, (int)k, alpha, A, (int)lda, B, (int)ldb, beta, C, (int)ldc);
}

/* Part q: rows of A and C (op(A) = A), or a slice of the inner dimension
 * (A' B) into its own partial block (part 0 into C). */
static int gemm_part(void *arg, int q)
{
    const gemm_job *j = arg;
    size_t r0, nr;
    if (!j->transa) {
        fx__part(j->m, j->np, q, &r0, &nr);
        gemm_call(0, j->transb, nr, j->n, j->k, j->alpha, j->A + r0, j->lda, j->B, j->ldb,
                  j->beta, j->C + r0, j->ldc);
        return 0;
    }
    fx__part(j->k, j->np, q, &r0, &nr);
    if (q)
        gemm_call(1, 0, j->m, j->n, nr, j->alpha, j->A + r0, j->lda, j->B + r0, j->ldb, 0.0,
                  j->part + (size_t)(q - 1) * j->m * j->n, j->m);
    else
        gemm_call(1, 0, j->m, j->n, nr, j->alpha, j->A, j->lda, j->B, j->ldb, j->beta, j->C,
                  j->ldc);
    return 0;
}

void fx_dense_gemm(int transa, int transb, size_t m, size_t n, size_t k,
                   double alpha, const double *A, size_t lda, const double *B,
                   size_t ldb, double beta, double *C, size_t ldc)
{
    if (m == 0 || n == 0) return;
    const int np = fx_threads();
    /* A (m x k, m long) times a small B; or A' B with k long (B not transposed). */
    const int rows = !transa && m >= GEMM_SPLIT_ROWS && n <= GEMM_SPLIT_SMALL &&
                     k <= GEMM_SPLIT_SMALL;
    const int inner = transa && !transb && k >= GEMM_SPLIT_ROWS && m <= GEMM_SPLIT_SMALL &&
                      n <= GEMM_SPLIT_SMALL;
    gemm_job j = {transa, transb, np, m, n, k, alpha, beta, A, B, lda, ldb, ldc, C, NULL};
    /* (Without memory for the partial blocks: one call, as for small sizes.) */
    if (np < 2 || !(rows || inner) ||
        (inner && !(j.part = malloc((size_t)(np - 1) * m * n * sizeof *j.part)))) {
        gemm_call(transa, transb, m, n, k, alpha, A, lda, B, ldb, beta, C, ldc);
        return;
    }
    fx_run_parts(np, gemm_part, &j);
    if (inner)
        for (int q = 1; q < np; q++) {
            const double *P = j.part + (size_t)(q - 1) * m * n;
            for (size_t c = 0; c < n; c++)
                for (size_t i = 0; i < m; i++) C[i + c * ldc] += P[i + c * m];
        }
    free(j.part);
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
