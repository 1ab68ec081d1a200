/* Dense eigensolver wrappers against closed forms; the tall and skinny
 * products split over threads against plain loops. */
#include <math.h>
#include <stdlib.h>

#include "flexcms/dense.h"
#include "fx_test.h"

/* K = tridiag(-1, 2, -1), M = I: lambda_k = 2 - 2 cos(k pi / (n + 1)). */
static void test_tridiagonal(fx_ctx *ctx)
{
    enum { n = 30 };
    double K[n * n] = {0}, M[n * n] = {0}, w[n];
    for (int i = 0; i < n; i++) {
        K[i + i * n] = 2;
        M[i + i * n] = 1;
        if (i + 1 < n) K[i + (i + 1) * n] = K[i + 1 + i * n] = -1;
    }
    double K2[n * n], M2[n * n];
    memcpy(K2, K, sizeof K);
    memcpy(M2, M, sizeof M);
    EXPECT_OK(ctx, fx_dense_sygv(n, K, n, M, n, w, ctx));
    for (int k = 1; k <= n; k++)
        EXPECT_NEAR(w[k - 1], 2 - 2 * cos(k * M_PI / (n + 1)), 0, 1e-13);
    /* Eigenvectors are M-orthonormal: here simply orthonormal. */
    double err = 0;
    for (int a = 0; a < n; a++)
        for (int b = 0; b < n; b++) {
            double s = 0;
            for (int i = 0; i < n; i++) s += K[i + a * n] * K[i + b * n];
            err = fmax(err, fabs(s - (a == b)));
        }
    EXPECT_NEAR(err, 0, 0, 1e-13);

    /* A range of them with dsygvx and a scaled mass: lambda / 4. */
    for (int i = 0; i < n; i++) M2[i + i * n] = 4;
    double w2[3], Z[n * 3];
    EXPECT_OK(ctx, fx_dense_sygvx(n, K2, n, M2, n, 2, 4, w2, Z, n, ctx));
    for (int k = 2; k <= 4; k++)
        EXPECT_NEAR(w2[k - 2], (2 - 2 * cos(k * M_PI / (n + 1))) / 4, 0, 1e-14);
}

static void test_not_posdef(fx_ctx *ctx)
{
    double A[4] = {1, 0, 0, 1}, B[4] = {1, 0, 0, -1}, w[2];
    EXPECT(fx_dense_sygv(2, A, 2, B, 2, w, ctx) == FX_ENOTSPD);
    EXPECT_STR_CONTAINS(fx_ctx_status(ctx)->msg, "not positive definite");
    fx_ctx_clear(ctx);
    double P[4] = {4, 2, 2, 3}, X[2] = {2, 1};
    EXPECT_OK(ctx, fx_dense_posv(2, 1, P, 2, X, 2, ctx));
    EXPECT_NEAR(X[0], 0.5, 1e-15, 0);   /* 4x + 2y = 2, 2x + 3y = 1 */
    EXPECT_NEAR(X[1], 0.0, 0, 1e-15);
}

/* fx_dense_gemm splits A B (A 70001 rows) over its rows and A' B over the
 * inner dimension on FX_THREADS = 3 threads (uneven parts): both must equal
 * the plain sums, with beta C kept. */
static void test_tall_gemm(void)
{
    enum { N = 70001, P = 5, Q = 3 };
    double *A = malloc((size_t)N * P * sizeof *A), *B = malloc((size_t)N * Q * sizeof *B);
    double *W = malloc((size_t)P * Q * sizeof *W), *C = malloc((size_t)N * Q * sizeof *C);
    double *D = malloc((size_t)P * Q * sizeof *D);
    EXPECT(A && B && W && C && D);
    if (!A || !B || !W || !C || !D) goto done;
    for (size_t i = 0; i < (size_t)N * P; i++) A[i] = sin(0.37 * (double)i);
    for (size_t i = 0; i < (size_t)N * Q; i++) B[i] = C[i] = cos(0.11 * (double)i);
    for (size_t i = 0; i < (size_t)P * Q; i++) W[i] = D[i] = 0.5 - 0.1 * (double)i;
    /* C = 2 A W + 3 C (A: N x P, W: P x Q) */
    fx_dense_gemm(0, 0, N, Q, P, 2.0, A, N, W, P, 3.0, C, N);
    double err = 0;
    for (size_t c = 0; c < Q; c++)
        for (size_t r = 0; r < N; r++) {
            double v = 3.0 * B[r + c * N];
            for (size_t k = 0; k < P; k++) v += 2.0 * A[r + k * N] * W[k + c * P];
            err = fmax(err, fabs(C[r + c * N] - v));
        }
    EXPECT_NEAR(err, 0, 0, 1e-13);
    /* D = 2 A' B + 3 D (inner dimension N) */
    fx_dense_gemm(1, 0, P, Q, N, 2.0, A, N, B, N, 3.0, D, P);
    err = 0;
    double big = 0;
    for (size_t c = 0; c < Q; c++)
        for (size_t k = 0; k < P; k++) {
            double v = 0;
            for (size_t r = 0; r < N; r++) v += A[r + k * N] * B[r + c * N];
            v = 2.0 * v + 3.0 * W[k + c * P];
            err = fmax(err, fabs(D[k + c * P] - v));
            big = fmax(big, fabs(v));
        }
    EXPECT(big > 1);
    EXPECT_NEAR(err / big, 0, 0, 1e-12);
done:
    free(A);
    free(B);
    free(W);
    free(C);
    free(D);
}

int main(void)
{
    setenv("FX_THREADS", "3", 1);          /* read once, at the first product */
    fx_ctx *ctx = fx_ctx_create();
    test_tridiagonal(ctx);
    test_not_posdef(ctx);
    test_tall_gemm();
    fx_ctx_destroy(&ctx);
    return fx_test_done("test_base_dense");
}
