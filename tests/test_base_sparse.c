/* Sparse helpers against dense references computed independently here. */
#include <math.h>
#include <stdlib.h>

#include "flexcms/dense.h"
#include "flexcms/sparse.h"
#include "fx_test.h"

/* A reproducible pseudo-random sequence (no libc rand state). */
static double lcg(unsigned long long *s)
{
    *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
    return (double)(*s >> 11) / 9007199254740992.0 - 0.5;
}

enum { N = 40 };

/* Dense symmetric positive definite reference with random sparsity. */
static void make_spd(double *D, unsigned long long seed)
{
    memset(D, 0, sizeof(double) * N * N);
    for (int j = 0; j < N; j++)
        for (int i = 0; i < j; i++)
            if (lcg(&seed) > 0.3) D[i + j * N] = D[j + i * N] = lcg(&seed);
    for (int j = 0; j < N; j++) D[j + j * N] = N;   /* diagonally dominant */
}

static void test_assembly(fx_ctx *ctx)
{
    double D[N * N];
    make_spd(D, 7);
    fx_coo *t = NULL;
    EXPECT_OK(ctx, fx_coo_create(&t, N, N, 1, 0, ctx));
    /* Each entry added in two halves, half of them from the lower triangle:
     * duplicates must be summed and folded into the upper triangle. */
    for (int j = 0; j < N; j++)
        for (int i = 0; i <= j; i++) {
            if (D[i + j * N] == 0) continue;
            EXPECT_OK(ctx, fx_coo_add(t, i, j, 0.25 * D[i + j * N], ctx));
            EXPECT_OK(ctx, fx_coo_add(t, j, i, 0.75 * D[i + j * N], ctx));
        }
    cholmod_sparse *A = NULL;
    EXPECT_OK(ctx, fx_coo_to_sparse(t, &A, ctx));
    EXPECT_OK(ctx, fx_sparse_check(A, "A", ctx));
    EXPECT(A->stype > 0);
    double *Ad = NULL;
    EXPECT_OK(ctx, fx_sparse_to_dense(A, &Ad, ctx));
    double err = 0;
    for (int k = 0; k < N * N; k++) err = fmax(err, fabs(Ad[k] - D[k]));
    EXPECT_NEAR(err, 0, 0, 1e-15 * N);

    /* Block assembly skips negative indices. */
    fx_coo *tb = NULL;
    EXPECT_OK(ctx, fx_coo_create(&tb, 3, 3, 1, 0, ctx));
    const fx_idx idx[3] = {2, -1, 0};
    const double blk[9] = {4, 1, 2, 1, 5, 3, 2, 3, 6};
    EXPECT_OK(ctx, fx_coo_add_block(tb, 3, idx, blk, ctx));
    EXPECT_OK(ctx, fx_coo_add_block(tb, 3, idx, blk, ctx));
    cholmod_sparse *B = NULL;
    EXPECT_OK(ctx, fx_coo_to_sparse(tb, &B, ctx));
    EXPECT_NEAR(fx_sparse_get(B, 2, 2), 8, 0, 0);
    EXPECT_NEAR(fx_sparse_get(B, 0, 0), 12, 0, 0);
    EXPECT_NEAR(fx_sparse_get(B, 0, 2), 4, 0, 0);
    EXPECT_NEAR(fx_sparse_get(B, 2, 0), 4, 0, 0);
    EXPECT_NEAR(fx_sparse_get(B, 1, 1), 0, 0, 0);

    /* Out-of-range entries are refused. */
    EXPECT(fx_coo_add(tb, 3, 0, 1.0, ctx) == FX_EINVAL);
    fx_ctx_clear(ctx);

    /* Sub-matrices: symmetric diagonal block and an off-diagonal block. */
    const fx_idx rows[5] = {3, 17, 0, 39, 8};
    const fx_idx cols[4] = {5, 3, 21, 30};
    cholmod_sparse *S = NULL, *R = NULL;
    EXPECT_OK(ctx, fx_sparse_submatrix(A, rows, 5, rows, 5, &S, ctx));
    EXPECT_OK(ctx, fx_sparse_submatrix(A, rows, 5, cols, 4, &R, ctx));
    EXPECT(S && S->stype > 0);
    EXPECT(R && R->stype == 0);
    double se = 0, re = 0;
    for (int a = 0; a < 5; a++) {
        for (int b = 0; b < 5; b++)
            se = fmax(se, fabs(fx_sparse_get(S, a, b) - D[rows[a] + rows[b] * N]));
        for (int b = 0; b < 4; b++)
            re = fmax(re, fabs(fx_sparse_get(R, a, b) - D[rows[a] + cols[b] * N]));
    }
    EXPECT_NEAR(se, 0, 0, 1e-15);
    EXPECT_NEAR(re, 0, 0, 1e-15);

    /* Products against dense gemm, plain and transposed. */
    double X[N * 3], Y[N * 3], Yd[N * 3];
    unsigned long long s = 99;
    for (int k = 0; k < N * 3; k++) X[k] = lcg(&s);
    EXPECT_OK(ctx, fx_sparse_mult(A, 0, 2.0, X, N, 0.0, Y, N, 3, ctx));
    fx_dense_gemm(0, 0, N, 3, N, 2.0, D, N, X, N, 0.0, Yd, N);
    double me = 0;
    for (int k = 0; k < N * 3; k++) me = fmax(me, fabs(Y[k] - Yd[k]));
    EXPECT_NEAR(me, 0, 0, 1e-12);
    double Yr[4 * 3], Yrd[4 * 3], Xr[5 * 3], Rd[5 * 4];
    for (int k = 0; k < 15; k++) Xr[k] = lcg(&s);
    for (int a = 0; a < 5; a++)
        for (int b = 0; b < 4; b++) Rd[a + b * 5] = D[rows[a] + cols[b] * N];
    EXPECT_OK(ctx, fx_sparse_mult(R, 1, 1.0, Xr, 5, 0.0, Yr, 4, 3, ctx));
    fx_dense_gemm(1, 0, 4, 3, 5, 1.0, Rd, 5, Xr, 5, 0.0, Yrd, 4);
    me = 0;
    for (int k = 0; k < 12; k++) me = fmax(me, fabs(Yr[k] - Yrd[k]));
    EXPECT_NEAR(me, 0, 0, 1e-13);

    /* Cholesky solve: relative residual of the CHOLMOD demo's form. */
    fx_chol *F = NULL;
    fx_idx bad = 7;
    EXPECT_OK(ctx, fx_chol_create(&F, A, "A", &bad, ctx));
    EXPECT_EQ_INT(bad, -1);
    double Bm[N * 2];
    for (int k = 0; k < N * 2; k++) Bm[k] = X[k];
    EXPECT_OK(ctx, fx_chol_solve(F, Bm, N, 2, ctx));
    double r[N * 2];
    EXPECT_OK(ctx, fx_sparse_mult(A, 0, 1.0, Bm, N, 0.0, r, N, 2, ctx));
    double rn = 0, xn = 0, bn = 0;
    for (int k = 0; k < N * 2; k++) {
        rn = fmax(rn, fabs(r[k] - X[k]));
        xn = fmax(xn, fabs(Bm[k]));
        bn = fmax(bn, fabs(X[k]));
    }
    EXPECT(rn / (fx_sparse_norm1(A, ctx) * xn + bn) <= 1e-14);

    /* C = A - 2 A = -A; then -A is not positive definite at column 0. */
    cholmod_sparse *C = NULL;
    EXPECT_OK(ctx, fx_sparse_add(A, 1.0, A, -2.0, &C, ctx));
    fx_chol *G = NULL;
    EXPECT(fx_chol_create(&G, C, "C", &bad, ctx) == FX_ENOTSPD);
    EXPECT(G == NULL);
    EXPECT(bad >= 0 && bad < N);
    fx_ctx_clear(ctx);

    fx_chol_destroy(&F, ctx);
    fx_sparse_free(&A, ctx);
    fx_sparse_free(&B, ctx);
    fx_sparse_free(&C, ctx);
    fx_sparse_free(&S, ctx);
    fx_sparse_free(&R, ctx);
    fx_coo_destroy(&t);
    fx_coo_destroy(&tb);
    free(Ad);
}

/* A singular matrix with one zero row: the failing column is that DOF. */
static void test_singular_column(fx_ctx *ctx)
{
    fx_coo *t = NULL;
    EXPECT_OK(ctx, fx_coo_create(&t, 6, 6, 1, 0, ctx));
    for (int i = 0; i < 6; i++)
        if (i != 4) EXPECT_OK(ctx, fx_coo_add(t, i, i, 2.0, ctx));
    for (int i = 0; i + 1 < 6; i++)
        if (i != 4 && i + 1 != 4) EXPECT_OK(ctx, fx_coo_add(t, i, i + 1, -1.0, ctx));
    cholmod_sparse *A = NULL;
    EXPECT_OK(ctx, fx_coo_to_sparse(t, &A, ctx));
    fx_chol *F = NULL;
    fx_idx bad = -1;
    EXPECT(fx_chol_create(&F, A, "K", &bad, ctx) == FX_ENOTSPD);
    EXPECT_EQ_INT(bad, 4);
    fx_ctx_clear(ctx);
    fx_sparse_free(&A, ctx);
    fx_coo_destroy(&t);
}

/* Products and solves with many columns are split over threads (here 2,
 * FX_THREADS); each column must be what a one-column call gives, and the
 * solve must satisfy A x = b.  A 2D Laplacian plus identity, big enough to
 * cross the thresholds for splitting. */
static void test_threads(fx_ctx *ctx)
{
    EXPECT_EQ_INT(fx_threads(), 2);
    const int g = 150, n = g * g, nc = 64;
    fx_coo *t = NULL;
    EXPECT_OK(ctx, fx_coo_create(&t, n, n, 1, (size_t)3 * n, ctx));
    for (int y = 0; y < g; y++)
        for (int x = 0; x < g; x++) {
            const int i = x + g * y;
            EXPECT_OK(ctx, fx_coo_add(t, i, i, 5.0, ctx));
            if (x + 1 < g) EXPECT_OK(ctx, fx_coo_add(t, i, i + 1, -1.0, ctx));
            if (y + 1 < g) EXPECT_OK(ctx, fx_coo_add(t, i, i + g, -1.0, ctx));
        }
    cholmod_sparse *A = NULL;
    EXPECT_OK(ctx, fx_coo_to_sparse(t, &A, ctx));
    double *X = malloc(sizeof(double) * n * nc), *Y = malloc(sizeof(double) * n * nc);
    double *Y1 = malloc(sizeof(double) * n), *B = malloc(sizeof(double) * n * nc);
    unsigned long long seed = 3;
    for (size_t k = 0; k < (size_t)n * nc; k++) X[k] = lcg(&seed);
    EXPECT_OK(ctx, fx_sparse_mult(A, 0, 1.0, X, n, 0.0, Y, n, nc, ctx));
    int same = 1;
    for (int c = 0; c < nc; c++) {
        EXPECT_OK(ctx, fx_sparse_mult(A, 0, 1.0, X + (size_t)c * n, n, 0.0, Y1, n, 1, ctx));
        same &= !memcmp(Y1, Y + (size_t)c * n, sizeof(double) * n);
    }
    EXPECT(same);
    /* Solve 32 columns at once, then check the residual against the product. */
    fx_chol *F = NULL;
    EXPECT_OK(ctx, fx_chol_create(&F, A, "Laplacian", NULL, ctx));
    memcpy(B, X, sizeof(double) * n * 32);
    if (F) EXPECT_OK(ctx, fx_chol_solve(F, B, n, 32, ctx));
    EXPECT_OK(ctx, fx_sparse_mult(A, 0, 1.0, B, n, 0.0, Y, n, 32, ctx));
    double err = 0;
    for (size_t k = 0; k < (size_t)n * 32; k++) err = fmax(err, fabs(Y[k] - X[k]));
    EXPECT_NEAR(err, 0, 0, 1e-12);
    if (F) EXPECT_OK(ctx, fx_chol_solve(F, B, n, 32, ctx));   /* reused workspace */
    fx_chol_destroy(&F, ctx);
    free(X);
    free(Y);
    free(Y1);
    free(B);
    fx_sparse_free(&A, ctx);
    fx_coo_destroy(&t);
}

int main(void)
{
    setenv("FX_THREADS", "2", 1);
    fx_ctx *ctx = fx_ctx_create();
    test_assembly(ctx);
    test_singular_column(ctx);
    test_threads(ctx);
    fx_ctx_destroy(&ctx);
    return fx_test_done("test_base_sparse");
}
