/* Dense helpers over BLAS and LAPACK (column-major storage throughout). */
#ifndef FLEXCMS_DENSE_H
#define FLEXCMS_DENSE_H

#include <stddef.h>

#include "flexcms/base.h"

/* C = alpha op(A) op(B) + beta C, op(X) = X or X' (trans != 0). */
void fx_dense_gemm(int transa, int transb, size_t m, size_t n, size_t k,
                   double alpha, const double *A, size_t lda, const double *B,
                   size_t ldb, double beta, double *C, size_t ldc);

/* All eigenpairs of A x = lambda B x (A symmetric, B symmetric positive
 * definite), ascending in w.  A is overwritten by the B-orthonormal
 * eigenvectors, B by its Cholesky factor.  LAPACK dsygvd. */
FX_NODISCARD fx_code fx_dense_sygv(size_t n, double *A, size_t lda, double *B,
                                   size_t ldb, double *w, fx_ctx *ctx);

/* Eigenpairs il..iu (1-based, inclusive) of A x = lambda B x into w and Z
 * (n x (iu-il+1), leading dimension ldz).  A and B are destroyed.  dsygvx. */
FX_NODISCARD fx_code fx_dense_sygvx(size_t n, double *A, size_t lda, double *B,
                                    size_t ldb, size_t il, size_t iu, double *w,
                                    double *Z, size_t ldz, fx_ctx *ctx);

/* Solves A X = B for symmetric positive definite A (overwritten by its
 * factor); B (n x nrhs) is overwritten by X.  dposv. */
FX_NODISCARD fx_code fx_dense_posv(size_t n, size_t nrhs, double *A, size_t lda,
                                   double *B, size_t ldb, fx_ctx *ctx);

#endif
