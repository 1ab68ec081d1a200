/* Sparse helpers over CHOLMOD's 64-bit interface (cholmod_l_*).
 *
 * Symmetric matrices are stored as one triangle, the upper (stype > 0), in
 * compressed-column form.  All cholmod objects passed in and returned must
 * belong to the context's Common (fx_cholmod(ctx)). */
#ifndef FLEXCMS_SPARSE_H
#define FLEXCMS_SPARSE_H

#include <stdint.h>

#include <cholmod.h>

#include "flexcms/base.h"

typedef SuiteSparse_long fx_idx;

/* ---- triplet assembly (duplicates summed) ---------------------------- */
typedef struct fx_coo fx_coo;

/* stype > 0: symmetric, entries of either triangle are folded into the
 * upper one; stype == 0: unsymmetric.  nz_hint may be 0. */
FX_NODISCARD fx_code fx_coo_create(fx_coo **out, fx_idx nrow, fx_idx ncol,
                                   int stype, size_t nz_hint, fx_ctx *ctx);
FX_NODISCARD fx_code fx_coo_add(fx_coo *t, fx_idx i, fx_idx j, double v, fx_ctx *ctx);
/* Adds a dense block a (n x n, column-major) at global indices idx[];
 * negative indices are skipped (constrained or inactive DOFs). */
FX_NODISCARD fx_code fx_coo_add_block(fx_coo *t, int n, const fx_idx *idx,
                                      const double *a, fx_ctx *ctx);
size_t fx_coo_nnz(const fx_coo *t);
/* Compressed-column matrix with duplicates summed, sorted row indices. */
FX_NODISCARD fx_code fx_coo_to_sparse(const fx_coo *t, cholmod_sparse **out, fx_ctx *ctx);
void fx_coo_destroy(fx_coo **t);

/* ---- operations ------------------------------------------------------ */
/* C = alpha A + beta B (same shape and stype). */
FX_NODISCARD fx_code fx_sparse_add(const cholmod_sparse *A, double alpha,
                                   const cholmod_sparse *B, double beta,
                                   cholmod_sparse **C, fx_ctx *ctx);

/* Sub-matrix A(rows, cols) of a general or upper-stored symmetric A.
 * rows/cols are lists of distinct indices.  The result is unsymmetric
 * (stype 0), except when rows and cols are the same list and A is
 * symmetric: then it is upper-stored symmetric. */
FX_NODISCARD fx_code fx_sparse_submatrix(const cholmod_sparse *A,
                                         const fx_idx *rows, fx_idx nrows,
                                         const fx_idx *cols, fx_idx ncols,
                                         cholmod_sparse **out, fx_ctx *ctx);

/* Y = alpha op(A) X + beta Y for dense column-major blocks X (ncol columns,
 * leading dimension ldx) and Y (ldy); op(A) = A or A' (trans != 0).
 * Symmetric storage is honoured. */
FX_NODISCARD fx_code fx_sparse_mult(const cholmod_sparse *A, int trans,
                                    double alpha, const double *X, size_t ldx,
                                    double beta, double *Y, size_t ldy,
                                    size_t ncol, fx_ctx *ctx);

/* Largest absolute entry, and ||A||_1 (= ||A||_inf for symmetric A). */
double fx_sparse_maxabs(const cholmod_sparse *A);
double fx_sparse_norm1(const cholmod_sparse *A, fx_ctx *ctx);

/* Entry (i, j), honouring symmetric storage; 0 when not stored. */
double fx_sparse_get(const cholmod_sparse *A, fx_idx i, fx_idx j);

/* Dense column-major copy (full, both triangles), for tests and small
 * problems: caller frees with free(). */
FX_NODISCARD fx_code fx_sparse_to_dense(const cholmod_sparse *A, double **out, fx_ctx *ctx);

/* Checks structure (cholmod_l_check_sparse) and that every value is finite. */
FX_NODISCARD fx_code fx_sparse_check(const cholmod_sparse *A, const char *what, fx_ctx *ctx);

void fx_sparse_free(cholmod_sparse **A, fx_ctx *ctx);

/* ---- Cholesky factor of a symmetric positive definite matrix ---------- */
typedef struct fx_chol fx_chol;

/* Analyses and factors A (upper-stored symmetric).  A zero or negative pivot
 * is FX_ENOTSPD and *bad_col (if not NULL) receives the original column of
 * the failure, so the caller can name the node and component; it is -1 on
 * success. */
FX_NODISCARD fx_code fx_chol_create(fx_chol **out, const cholmod_sparse *A,
                                    const char *what, fx_idx *bad_col, fx_ctx *ctx);
fx_idx fx_chol_n(const fx_chol *F);
/* X = A^{-1} B, in place, for ncol columns of leading dimension ld. */
FX_NODISCARD fx_code fx_chol_solve(fx_chol *F, double *B, size_t ld, size_t ncol,
                                   fx_ctx *ctx);
/* Nonzeros in the factor and flop count of the numeric factorization. */
double fx_chol_nnz(const fx_chol *F);
double fx_chol_flops(const fx_chol *F);
/* The fill-reducing order: perm[k] is the equation of the k-th pivot
 * (NULL: natural order).  Owned by F. */
const fx_idx *fx_chol_perm(const fx_chol *F);
void fx_chol_destroy(fx_chol **F, fx_ctx *ctx);

#endif
