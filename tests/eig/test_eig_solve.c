/* The sparse eigensolver against independent references: the discrete
 * closed form of a fixed-free bar with consistent mass, separable grids
 * whose eigenvalues are sums of the 1D ones (repeated pairs), dense LAPACK
 * on small lattices, rigid-body counts of free-free lattices, Sturm counts,
 * and the error paths. */
#include <lapacke.h>
#include <stdlib.h>

#include "flexcms/dense.h"
#include "flexcms/eig.h"
#include "flexcms/io.h"
#include "fx_test.h"
#include "src/eig/eig_impl.h"

#ifndef DATA_DIR
#define DATA_DIR "data"
#endif

static int cmp_double(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Fixed-free chain of N two-node bar elements, consistent mass (E = rho =
 * A = 1, length 1): with u_j = sin(j t) the interior equations give
 * lambda = 6/h^2 (1 - cos t)/(2 + cos t), and the free end holds when
 * cos(N t) = 0, so t_k = (2k - 1) pi / (2N). */
static double bar_lambda(int N, int k, double E, double rho, double h)
{
    (void)N;
    const double t = (2.0 * k - 1) * M_PI / (2.0 * N);
    return 6 * E / (rho * h * h) * (1 - cos(t)) / (2 + cos(t));
}

/* Tridiagonal 1D matrices (node 0 clamped and removed), dense N x N. */
static void bar_dense(int N, double *K1, double *M1)
{
    const double h = 1.0 / N;
    memset(K1, 0, sizeof(double) * N * N);
    memset(M1, 0, sizeof(double) * N * N);
    for (int e = 0; e < N; e++) {           /* element e joins nodes e, e+1 */
        const int a = e - 1, b = e;          /* equations (node - 1)          */
        const double k = 1.0 / h, m = h / 6;
        if (a >= 0) {
            K1[a + a * N] += k;
            M1[a + a * N] += 2 * m;
            K1[a + b * N] -= k;
            K1[b + a * N] -= k;
            M1[a + b * N] += m;
            M1[b + a * N] += m;
        }
        K1[b + b * N] += k;
        M1[b + b * N] += 2 * m;
    }
}

/* Separable grid: K = Kx (x) My + Mx (x) Ky, M = Mx (x) My, eigenvalues
 * lambda_i + lambda_j of the 1D chains. */
static void grid_model(int N, cholmod_sparse **K, cholmod_sparse **M, fx_ctx *ctx)
{
    double *K1 = malloc(sizeof(double) * N * N), *M1 = malloc(sizeof(double) * N * N);
    bar_dense(N, K1, M1);
    fx_coo *tk = NULL, *tm = NULL;
    const fx_idx n = (fx_idx)N * N;
    EXPECT_OK(ctx, fx_coo_create(&tk, n, n, 1, 0, ctx));
    EXPECT_OK(ctx, fx_coo_create(&tm, n, n, 1, 0, ctx));
    for (int ix = 0; ix < N; ix++)
        for (int iy = 0; iy < N; iy++)
            for (int jx = ix - 1; jx <= ix + 1; jx++)
                for (int jy = iy - 1; jy <= iy + 1; jy++) {
                    if (jx < 0 || jy < 0 || jx >= N || jy >= N) continue;
                    const fx_idx p = ix + (fx_idx)N * iy, q = jx + (fx_idx)N * jy;
                    if (p > q) continue;
                    const double kx = K1[ix + jx * N], mx = M1[ix + jx * N];
                    const double ky = K1[iy + jy * N], my = M1[iy + jy * N];
                    EXPECT_OK(ctx, fx_coo_add(tk, p, q, kx * my + mx * ky, ctx));
                    EXPECT_OK(ctx, fx_coo_add(tm, p, q, mx * my, ctx));
                }
    EXPECT_OK(ctx, fx_coo_to_sparse(tk, K, ctx));
    EXPECT_OK(ctx, fx_coo_to_sparse(tm, M, ctx));
    fx_coo_destroy(&tk);
    fx_coo_destroy(&tm);
    free(K1);
    free(M1);
}

static double *grid_lambdas(int N)
{
    double *w = malloc(sizeof(double) * N * N);
    for (int i = 0; i < N; i++)
        for (int j = 0; j < N; j++)
            w[i + N * j] = bar_lambda(N, i + 1, 1, 1, 1.0 / N) +
                           bar_lambda(N, j + 1, 1, 1, 1.0 / N);
    qsort(w, (size_t)N * N, sizeof *w, cmp_double);
    return w;
}

static unsigned long long rng = 12345;
static double urand(void)
{
    rng = rng * 6364136223846793005ULL + 1442695040888963407ULL;
    return (double)(rng >> 11) / 9007199254740992.0;
}

/* A spring-mass lattice of nx x ny (x nz) nodes with every cell's edges
 * and diagonals as axial springs (so it is rigid, no mechanism), random
 * stiffnesses and masses.  dim 2: 2 DOFs per node, 3 rigid modes; dim 3:
 * 3 DOFs per node, 6 rigid modes.  clamp: the DOFs of the x = 0 nodes are
 * removed. */
static void lattice(int dim, int nx, int ny, int nz, int clamp, cholmod_sparse **K,
                    cholmod_sparse **M, double **xyz, fx_ctx *ctx)
{
    if (dim == 2) nz = 1;
    const int nn = nx * ny * nz;
    fx_idx *eq = malloc(sizeof(fx_idx) * nn * dim);
    double *X = malloc(sizeof(double) * nn * 3);
    fx_idx n = 0;
    for (int k = 0; k < nz; k++)
        for (int j = 0; j < ny; j++)
            for (int i = 0; i < nx; i++) {
                const int node = i + nx * (j + ny * k);
                X[3 * node] = i;
                X[3 * node + 1] = j;
                X[3 * node + 2] = k;
                for (int c = 0; c < dim; c++)
                    eq[dim * node + c] = clamp && i == 0 ? -1 : n++;
            }
    fx_coo *tk = NULL, *tm = NULL;
    EXPECT_OK(ctx, fx_coo_create(&tk, n, n, 1, 0, ctx));
    EXPECT_OK(ctx, fx_coo_create(&tm, n, n, 1, 0, ctx));
    for (int a = 0; a < nn; a++) {
        const double m = 1 + urand();
        for (int c = 0; c < dim; c++)
            if (eq[dim * a + c] >= 0)
                EXPECT_OK(ctx, fx_coo_add(tm, eq[dim * a + c], eq[dim * a + c], m, ctx));
        for (int b = a + 1; b < nn; b++) {
            double d[3], len2 = 0;
            int cheb = 0;
            for (int c = 0; c < 3; c++) {
                d[c] = X[3 * b + c] - X[3 * a + c];
                len2 += d[c] * d[c];
                if (fabs(d[c]) > cheb) cheb = (int)fabs(d[c]);
            }
            if (cheb != 1) continue;               /* neighbours in one cell */
            const double kk = (1 + urand()) / len2;
            double blk[36];
            fx_idx idx[6];
            for (int c = 0; c < dim; c++) {
                idx[c] = eq[dim * a + c];
                idx[dim + c] = eq[dim * b + c];
            }
            const int nd = 2 * dim;
            for (int r = 0; r < dim; r++)
                for (int c = 0; c < dim; c++) {
                    const double v = kk * d[r] * d[c];
                    blk[r + c * nd] = blk[dim + r + (dim + c) * nd] = v;
                    blk[dim + r + c * nd] = blk[r + (dim + c) * nd] = -v;
                }
            EXPECT_OK(ctx, fx_coo_add_block(tk, nd, idx, blk, ctx));
        }
    }
    EXPECT_OK(ctx, fx_coo_to_sparse(tk, K, ctx));
    EXPECT_OK(ctx, fx_coo_to_sparse(tm, M, ctx));
    fx_coo_destroy(&tk);
    fx_coo_destroy(&tm);
    free(eq);
    if (xyz) *xyz = X;
    else free(X);
}

/* Largest sine of the principal angles between span(A) and span(B), both
 * n x k and M-orthonormal: singular values of A' M B are the cosines. */
static double subspace_sin(const cholmod_sparse *M, const double *A, const double *B,
                           size_t n, size_t k, fx_ctx *ctx)
{
    double *MB = malloc(sizeof(double) * n * k), *G = malloc(sizeof(double) * k * k);
    double *s = malloc(sizeof(double) * k), *sup = malloc(sizeof(double) * k);
    EXPECT_OK(ctx, fx_sparse_mult(M, 0, 1, B, n, 0, MB, n, k, ctx));
    fx_dense_gemm(1, 0, k, k, n, 1, A, n, MB, n, 0, G, k);
    LAPACKE_dgesvd(LAPACK_COL_MAJOR, 'N', 'N', (int)k, (int)k, G, (int)k, s, NULL, 1,
                   NULL, 1, sup);
    const double cmin = fmin(s[k - 1], 1.0);
    free(MB);
    free(G);
    free(s);
    free(sup);
    return sqrt(1 - cmin * cmin);
}

/* Dense reference: all eigenpairs of (K, M) by LAPACK. */
static void dense_ref(const cholmod_sparse *K, const cholmod_sparse *M, double **w,
                      double **Z, fx_ctx *ctx)
{
    const size_t n = K->nrow;
    double *B = NULL;
    *w = malloc(sizeof(double) * n);
    EXPECT_OK(ctx, fx_sparse_to_dense(K, Z, ctx));
    EXPECT_OK(ctx, fx_sparse_to_dense(M, &B, ctx));
    EXPECT_OK(ctx, fx_dense_sygv(n, *Z, n, B, n, *w, ctx));
    free(B);
}

/* nev modes on the dense path (path 0) or by Lanczos (path 1), always
 * certified; checks the path taken and the number of modes. */
static eig_result *solve_on_path(const cholmod_sparse *K, const cholmod_sparse *M,
                                 size_t nev, int path, size_t block, fx_ctx *ctx)
{
    eig_opts o;
    eig_opts_default(&o);
    o.nev = nev;
    o.dense_below = path ? 1 : 0;
    o.block = block;
    o.certify = 1;
    eig_result *r = NULL;
    EXPECT_OK(ctx, eig_solve(K, M, &o, &r, NULL, ctx));
    if (!r) return NULL;
    EXPECT_EQ_INT(r->nev, nev);
    EXPECT_EQ_INT(r->dense, !path);
    return r;
}

static void test_bar10(fx_ctx *ctx)
{
    cholmod_sparse *K = NULL, *M = NULL;
    EXPECT_OK(ctx, fx_mm_read_sparse(DATA_DIR "/examples/bar10_K.mtx", &K, NULL, ctx));
    EXPECT_OK(ctx, fx_mm_read_sparse(DATA_DIR "/examples/bar10_M.mtx", &M, NULL, ctx));
    if (!K || !M) return;
    const double E = 210e9, rho = 7850, h = 0.1;
    for (int path = 0; path < 2; path++) {      /* dense, then sparse Lanczos */
        eig_result *r = solve_on_path(K, M, path ? 4 : 10, path, 2, ctx);
        if (!r) continue;
        for (size_t k = 0; k < r->nev; k++) {
            EXPECT_NEAR(r->lambda[k], bar_lambda(10, (int)k + 1, E, rho, h), 1e-10, 0);
            EXPECT(r->residual[k] < 1e-9);
        }
        EXPECT_EQ_INT(r->nrigid, 0);
        EXPECT(r->certified);
        if (path) EXPECT_EQ_INT(r->sturm_count, 4);
        /* mass-normalized: x' M x = 1 */
        double Mx[10];
        EXPECT_OK(ctx, fx_sparse_mult(M, 0, 1, r->X, 10, 0, Mx, 10, 1, ctx));
        double xmx = 0;
        for (int i = 0; i < 10; i++) xmx += r->X[i] * Mx[i];
        EXPECT_NEAR(xmx, 1, 1e-12, 0);
        /* continuum limit (1/4L) sqrt(E/rho) = 1293 Hz; the discrete 1294.4 Hz is h^2 above it */
        EXPECT_NEAR(sqrt(r->lambda[0]) / (2 * M_PI), sqrt(E / rho) / 4, 2e-3, 0);
        eig_result_destroy(&r);
    }
    fx_sparse_free(&K, ctx);
    fx_sparse_free(&M, ctx);
}

/* Grid: repeated pairs lambda_i + lambda_j = lambda_j + lambda_i, all found
 * once, lowest N and by cut-off, and hundreds of modes. */
static void test_grid(fx_ctx *ctx)
{
    const int N = 40;
    cholmod_sparse *K = NULL, *M = NULL;
    grid_model(N, &K, &M, ctx);
    double *w = grid_lambdas(N);
    size_t nevs[2] = {30, 250};
    for (int t = 0; t < 2; t++) {
        /* Whole clusters: a repeated pair is not split at nev. */
        while (w[nevs[t]] - w[nevs[t] - 1] < 1e-9 * w[nevs[t]]) nevs[t]++;
        eig_opts o;
        eig_opts_default(&o);
        o.nev = nevs[t];
        o.certify = 1;
        eig_result *r = NULL;
        EXPECT_OK(ctx, eig_solve(K, M, &o, &r, NULL, ctx));
        if (!r) continue;
        EXPECT_EQ_INT(r->nev, o.nev);
        double emax = 0, rmax = 0;
        for (size_t k = 0; k < r->nev; k++) {
            emax = fmax(emax, fabs(r->lambda[k] - w[k]) / w[k]);
            rmax = fmax(rmax, r->residual[k]);
        }
        EXPECT_NEAR(emax, 0, 0, 1e-10);
        EXPECT(rmax < 1e-8);
        EXPECT(r->certified);
        EXPECT_EQ_INT(r->sturm_count, r->sturm_expected);
        fprintf(stderr, "grid %d x %d, %zu modes: max rel eigenvalue error %.2e, max "
                "residual %.2e, %zu solves, %zu restarts, basis %zu\n", N, N, o.nev,
                emax, rmax, r->nsolve, r->nrestart, r->basis_max);
        eig_result_destroy(&r);
    }
    /* Cut-off between two distinct eigenvalues: every one below it. */
    {
        size_t want = 50;
        while (w[want] - w[want - 1] < 1e-6 * w[want]) want++;
        const double cut = 0.5 * (w[want - 1] + w[want]);
        eig_opts o;
        eig_opts_default(&o);
        o.fmax_hz = sqrt(cut) / (2 * M_PI);
        o.certify = 1;
        eig_result *r = NULL;
        EXPECT_OK(ctx, eig_solve(K, M, &o, &r, NULL, ctx));
        if (r) {
            EXPECT_EQ_INT(r->nev, want);
            for (size_t k = 0; k < r->nev && k < want; k++)
                EXPECT_NEAR(r->lambda[k], w[k], 1e-10, 0);
            EXPECT(r->certified);
        }
        eig_result_destroy(&r);
        /* Sturm count at the cut against the closed-form count. */
        long cnt = -1;
        EXPECT_OK(ctx, eig_sturm_count(K, M, cut, &cnt, ctx));
        EXPECT_EQ_INT(cnt, want);
    }
    /* Both factorizations (CHOLMOD's simplicial LDL', MUMPS in its own and
     * in a given order) against the closed-form count, at shifts between
     * distinct eigenvalues from the first to past the 400th. */
    {
        const size_t n = K->nrow;
        fx_idx *rev = malloc(n * sizeof *rev);
        for (size_t k = 0; k < n; k++) rev[k] = (fx_idx)(n - 1 - k);
        int nchecked = 0;
        for (size_t k0 = 1; k0 < 420; k0 += 41) {
            size_t k = k0;
            while (w[k] - w[k - 1] < 1e-6 * w[k]) k++;
            const double s = 0.5 * (w[k - 1] + w[k]);
            for (int m = 0; m < 3; m++) {
                if (m > 0 && !eig_sturm_have_mumps()) continue;
                long cnt = -1;
                EXPECT_OK(ctx, eig__sturm_count(K, M, s, m == 2 ? rev : NULL,
                                                m ? EIG_STURM_MUMPS : EIG_STURM_CHOLMOD,
                                                &cnt, ctx));
                EXPECT_EQ_INT(cnt, k);
                nchecked++;
            }
        }
        fprintf(stderr, "Sturm counts checked: %d (MUMPS %s)\n", nchecked,
                eig_sturm_have_mumps() ? "in the build" : "not in the build");
        free(rev);
    }
    /* A deliberately bad solve: single vectors and a loose tolerance stop
     * the Lanczos before the sixth mode is right (or found).  The Sturm
     * count must then disagree with what was reported, and agree with the
     * closed-form count below its shift. */
    {
        eig_opts o;
        eig_opts_default(&o);
        o.nev = 6;
        o.block = 1;
        o.tol = 0.3;
        o.certify = 1;
        eig_result *r = NULL;
        EXPECT_OK(ctx, eig_solve(K, M, &o, &r, NULL, ctx));
        if (r) {
            long ntrue = 0;                  /* true eigenvalues below the shift */
            while (w[ntrue] < r->sturm_shift) ntrue++;
            EXPECT_EQ_INT(r->sturm_count, ntrue);
            EXPECT(ntrue > (long)r->nev);
            EXPECT(!r->certified);
        }
        eig_result_destroy(&r);
        fx_ctx_clear(ctx);
    }
    free(w);
    fx_sparse_free(&K, ctx);
    fx_sparse_free(&M, ctx);
}

/* Clamped 3D lattice: Lanczos against dense LAPACK, eigenvalues and
 * subspaces; the same through a factor of K the caller holds. */
static void test_vs_dense(fx_ctx *ctx)
{
    cholmod_sparse *K = NULL, *M = NULL;
    lattice(3, 6, 4, 4, 1, &K, &M, NULL, ctx);
    const size_t n = K->nrow, nev = 24;
    double *w = NULL, *Z = NULL;
    dense_ref(K, M, &w, &Z, ctx);
    eig_opts o;
    eig_opts_default(&o);
    o.nev = nev;
    o.dense_below = 1;
    o.certify = 1;
    eig_result *r = NULL;
    EXPECT_OK(ctx, eig_solve(K, M, &o, &r, NULL, ctx));
    if (r) {
        double emax = 0;
        for (size_t k = 0; k < nev; k++) emax = fmax(emax, fabs(r->lambda[k] / w[k] - 1));
        EXPECT_NEAR(emax, 0, 0, 1e-10);
        EXPECT(subspace_sin(M, Z, r->X, n, nev, ctx) < 1e-6);
        /* mode by mode (the spectrum is simple: random springs) */
        double smax = 0;
        for (size_t k = 0; k < nev; k++)
            smax = fmax(smax, subspace_sin(M, Z + k * n, r->X + k * n, n, 1, ctx));
        EXPECT(smax < 1e-6);
        EXPECT(r->certified);
        EXPECT_EQ_INT(r->nrigid, 0);
        fprintf(stderr, "lattice n = %zu: eigenvalue error %.2e, mode angle %.2e\n", n,
                emax, smax);
    }
    eig_result_destroy(&r);

    fx_chol *F = NULL;
    EXPECT_OK(ctx, fx_chol_create(&F, K, "K", NULL, ctx));
    EXPECT_OK(ctx, eig_solve_factored(K, M, F, &o, &r, ctx));
    if (r) {
        for (size_t k = 0; k < nev; k++) EXPECT_NEAR(r->lambda[k], w[k], 1e-10, 0);
        EXPECT_NEAR(r->sigma, 0, 0, 0);
        EXPECT(r->certified);
    }
    eig_result_destroy(&r);
    fx_chol_destroy(&F, ctx);
    free(w);
    free(Z);
    fx_sparse_free(&K, ctx);
    fx_sparse_free(&M, ctx);
}

/* Free-free lattices: exactly 6 (3D) or 3 (planar) rigid-body modes that
 * span the rigid motions, then the elastic ones as LAPACK has them. */
static void test_free_free(fx_ctx *ctx)
{
    for (int dim = 2; dim <= 3; dim++) {
        cholmod_sparse *K = NULL, *M = NULL;
        double *xyz = NULL;
        if (dim == 2) lattice(2, 12, 10, 1, 0, &K, &M, &xyz, ctx);
        else lattice(3, 5, 4, 4, 0, &K, &M, &xyz, ctx);
        const size_t n = K->nrow, nr = dim == 2 ? 3 : 6, nev = nr + 8;
        double *w = NULL, *Z = NULL;
        dense_ref(K, M, &w, &Z, ctx);
        for (int path = 0; path < 2; path++) {
            eig_opts o;
            eig_opts_default(&o);
            o.nev = nev;
            o.dense_below = path ? 1 : 0;
            o.certify = 1;
            eig_result *r = NULL;
            EXPECT_OK(ctx, eig_solve(K, M, &o, &r, NULL, ctx));
            if (!r) continue;
            EXPECT_EQ_INT(r->nrigid, nr);
            EXPECT(r->certified);
            if (path) EXPECT(r->sigma < 0);
            for (size_t k = nr; k < nev; k++) EXPECT_NEAR(r->lambda[k], w[k], 1e-10, 0);
            double rres = 0;
            for (size_t k = 0; k < nr; k++) rres = fmax(rres, r->residual[k]);
            EXPECT_NEAR(rres, 0, 0, 1e-9);   /* ~ the Lanczos tolerance */
            /* Rigid fields (translations; rotations about z, and x, y in 3D)
             * lie in the span of the rigid modes: R = X X' M R. */
            const size_t nnode = n / (size_t)dim;
            double *R = calloc(n * nr, sizeof *R);
            for (size_t a = 0; a < nnode; a++) {
                const double *p = xyz + 3 * a;
                for (int c = 0; c < dim; c++) R[dim * a + c + (size_t)c * n] = 1;
                R[dim * a + 0 + dim * n] = -p[1];     /* about z */
                R[dim * a + 1 + dim * n] = p[0];
                if (dim == 3) {
                    R[3 * a + 1 + 4 * n] = -p[2];    /* about x */
                    R[3 * a + 2 + 4 * n] = p[1];
                    R[3 * a + 2 + 5 * n] = -p[0];    /* about y */
                    R[3 * a + 0 + 5 * n] = p[2];
                }
            }
            double *MR = malloc(sizeof(double) * n * nr), *c = malloc(sizeof(double) * nr * nr);
            EXPECT_OK(ctx, fx_sparse_mult(M, 0, 1, R, n, 0, MR, n, nr, ctx));
            fx_dense_gemm(1, 0, nr, nr, n, 1, r->X, n, MR, n, 0, c, nr);
            double rnorm = 0, enorm = 0;
            for (size_t k = 0; k < n * nr; k++) rnorm = fmax(rnorm, fabs(R[k]));
            fx_dense_gemm(0, 0, n, nr, nr, -1, r->X, n, c, nr, 1, R, n);
            for (size_t k = 0; k < n * nr; k++) enorm = fmax(enorm, fabs(R[k]));
            EXPECT(enorm < 1e-8 * rnorm);
            free(R);
            free(MR);
            free(c);
            eig_result_destroy(&r);
        }
        free(w);
        free(Z);
        free(xyz);
        fx_sparse_free(&K, ctx);
        fx_sparse_free(&M, ctx);
    }
}

/* Bad input and singular K - sigma M name the equation. */
/* Rigid-body modes are not counted against max K_ii / M_ii alone: a
 * spring chain of unit masses and springs with one light mass (1e-8:
 * K_ii / M_ii = 2e8), clamped to ground by its first spring (K positive
 * definite: no rigid mode; lambda_1 = 0.0062, which the old test |lambda| <
 * 1e-10 max K_ii / M_ii = 0.02 called rigid) or free (exactly one, the
 * translation, whose eigenvalue comes out at 1.8e-9 .. 4.6e-9: eps
 * lambda_max, not zero), dense and sparse. */
static void test_rigid_count(fx_ctx *ctx)
{
    enum { N = 20 };
    for (int clamped = 0; clamped <= 1; clamped++) {
        fx_coo *tk = NULL, *tm = NULL;
        EXPECT_OK(ctx, fx_coo_create(&tk, N, N, 1, 0, ctx));
        EXPECT_OK(ctx, fx_coo_create(&tm, N, N, 1, 0, ctx));
        for (fx_idx i = 0; i < N; i++)
            EXPECT_OK(ctx, fx_coo_add(tm, i, i, i == N / 2 ? 1e-8 : 1.0, ctx));
        if (clamped) EXPECT_OK(ctx, fx_coo_add(tk, 0, 0, 1.0, ctx));
        for (fx_idx i = 0; i + 1 < N; i++) {     /* spring between i and i + 1 */
            EXPECT_OK(ctx, fx_coo_add(tk, i, i, 1.0, ctx));
            EXPECT_OK(ctx, fx_coo_add(tk, i + 1, i + 1, 1.0, ctx));
            EXPECT_OK(ctx, fx_coo_add(tk, i, i + 1, -1.0, ctx));
        }
        cholmod_sparse *K = NULL, *M = NULL;
        EXPECT_OK(ctx, fx_coo_to_sparse(tk, &K, ctx));
        EXPECT_OK(ctx, fx_coo_to_sparse(tm, &M, ctx));
        fx_coo_destroy(&tk);
        fx_coo_destroy(&tm);
        for (int path = 0; path < 2 && K && M; path++) {
            eig_opts o;
            eig_opts_default(&o);
            o.nev = 4;
            o.dense_below = path ? 1 : 0;
            eig_result *r = NULL;
            EXPECT_OK(ctx, eig_solve(K, M, &o, &r, NULL, ctx));
            if (!r) continue;
            EXPECT_EQ_INT(r->nrigid, clamped ? 0 : 1);
            if (clamped) EXPECT(r->lambda[0] > 1e-3 && r->lambda[0] < 1e-2);
            eig_result_destroy(&r);
        }
        fx_sparse_free(&K, ctx);
        fx_sparse_free(&M, ctx);
    }
}

static void test_errors(fx_ctx *ctx)
{
    cholmod_sparse *K = NULL, *M = NULL;
    grid_model(6, &K, &M, ctx);
    eig_opts o;
    eig_opts_default(&o);
    eig_result *r = NULL;
    char buf[1200];
    EXPECT(eig_solve(K, M, &o, &r, NULL, ctx) == FX_EINVAL);      /* neither */
    EXPECT_STR_CONTAINS(fx_status_format(fx_ctx_status(ctx), buf, sizeof buf),
                        "number of modes");
    fx_ctx_clear(ctx);
    o.nev = 37;
    EXPECT(eig_solve(K, M, &o, &r, NULL, ctx) == FX_EINVAL);
    EXPECT_STR_CONTAINS(fx_status_format(fx_ctx_status(ctx), buf, sizeof buf),
                        "only 36 DOFs");
    fx_ctx_clear(ctx);
    o.nev = 0;
    o.fmax_hz = -5;
    EXPECT(eig_solve(K, M, &o, &r, NULL, ctx) == FX_EINVAL);
    fx_ctx_clear(ctx);
    EXPECT(r == NULL);

    /* A shift above the lowest eigenvalue: the Cholesky factor fails. */
    eig_opts_default(&o);
    o.nev = 3;
    o.dense_below = 1;
    o.sigma = 1e3 * bar_lambda(6, 1, 1, 1, 1.0 / 6);
    fx_idx bad = -1;
    EXPECT(eig_solve(K, M, &o, &r, &bad, ctx) == FX_ESINGULAR);
    EXPECT(bad >= 0);
    fx_ctx_clear(ctx);
    fx_sparse_free(&K, ctx);
    fx_sparse_free(&M, ctx);

    /* Equation 17 of a free lattice has neither stiffness nor mass. */
    lattice(3, 3, 3, 3, 0, &K, &M, NULL, ctx);
    const size_t n = K->nrow;
    /* Zero row and column 17 in copies of K and M. */
    cholmod_sparse *Kz = cholmod_l_copy_sparse(K, fx_cholmod(ctx));
    cholmod_sparse *Mz = cholmod_l_copy_sparse(M, fx_cholmod(ctx));
    for (cholmod_sparse *A = Kz;; A = Mz) {
        const fx_idx *Ap = A->p, *Ai = A->i;
        double *Ax = A->x;
        for (size_t j = 0; j < n; j++)
            for (fx_idx p = Ap[j]; p < Ap[j + 1]; p++)
                if (j == 17 || Ai[p] == 17) Ax[p] = 0;
        if (A == Mz) break;
    }
    eig_opts_default(&o);
    o.nev = 4;
    o.dense_below = 1;
    bad = -1;
    EXPECT(eig_solve(Kz, Mz, &o, &r, &bad, ctx) == FX_ESINGULAR);
    EXPECT_EQ_INT(bad, 17);
    EXPECT_STR_CONTAINS(fx_status_format(fx_ctx_status(ctx), buf, sizeof buf),
                        "equation 17");
    fx_ctx_clear(ctx);
    fx_sparse_free(&Kz, ctx);
    fx_sparse_free(&Mz, ctx);
    fx_sparse_free(&K, ctx);
    fx_sparse_free(&M, ctx);
}

/* Upper-stored symmetric n x n from the upper triangle given row-wise. */
static cholmod_sparse *small_sym(int n, const double *upper, fx_ctx *ctx)
{
    fx_coo *t = NULL;
    cholmod_sparse *A = NULL;
    if (fx_coo_create(&t, n, n, 1, 0, ctx)) return NULL;
    for (int i = 0, k = 0; i < n; i++)
        for (int j = i; j < n; j++, k++)
            if (upper[k] != 0 && fx_coo_add(t, i, j, upper[k], ctx)) goto done;
    if (fx_coo_to_sparse(t, &A, ctx)) A = NULL;
done:
    fx_coo_destroy(&t);
    return A;
}

static char warned[2048];
static void keep_warning(fx_log_level level, const char *msg, void *user)
{
    (void)user;
    if (level == FX_LOG_WARN) snprintf(warned, sizeof warned, "%s", msg);
}

/* Data that no eigenproblem of a structure has: refused with the cause,
 * never reported as the complete spectrum (the dense path said "nothing
 * missed" of mode 1 = -16939 Hz and of NaN frequencies before). */
static void test_bad_data(fx_ctx *ctx)
{
    eig_opts o;
    eig_opts_default(&o);
    o.nev = 1;
    eig_result *r = NULL;
    char buf[1200];
    fx_idx bad = -1;
    /* [1 2; 2 1] has eigenvalues -1 and 3; its LDL' pivot 2 is 1 - 4 = -3. */
    const double kind[3] = {1, 2, 1}, mi2[3] = {1, 0, 1};
    cholmod_sparse *K = small_sym(2, kind, ctx), *M = small_sym(2, mi2, ctx);
    EXPECT_EQ_INT(eig_solve(K, M, &o, &r, &bad, ctx), FX_ESINGULAR);
    EXPECT_EQ_INT(bad, 1);
    EXPECT_STR_CONTAINS(fx_status_format(fx_ctx_status(ctx), buf, sizeof buf),
                        "K is indefinite (a stiffness matrix is positive semi-definite): its "
                        "lowest eigenvalue is -1,");
    EXPECT(r == NULL);
    fx_ctx_clear(ctx);
    fx_sparse_free(&K, ctx);
    /* A NaN entry is refused before anything is solved. */
    const double knan[3] = {1, NAN, 1};
    K = small_sym(2, knan, ctx);
    EXPECT_EQ_INT(eig_solve(K, M, &o, &r, NULL, ctx), FX_EINVAL);
    EXPECT_STR_CONTAINS(fx_status_format(fx_ctx_status(ctx), buf, sizeof buf),
                        "K(0, 1) = nan is not a finite number");
    fx_ctx_clear(ctx);
    fx_sparse_free(&K, ctx);
    fx_sparse_free(&M, ctx);
    /* Finite data whose eigenvalues overflow: 1e308 / 1e-300. */
    const double khuge[3] = {1e308, 0, 1e308}, mtiny[3] = {1e-300, 0, 1e-300};
    K = small_sym(2, khuge, ctx);
    M = small_sym(2, mtiny, ctx);
    const fx_code rc = eig_solve(K, M, &o, &r, NULL, ctx);
    EXPECT(rc != FX_OK && r == NULL);
    EXPECT_STR_CONTAINS(fx_status_format(fx_ctx_status(ctx), buf, sizeof buf), "finite");
    fx_ctx_clear(ctx);
    fx_sparse_free(&K, ctx);
    fx_sparse_free(&M, ctx);

    /* Finite data whose residual sums overflow when squared (an *ELASTIC
     * of 1e308 on a truss: modes printed residuals -nan, exit 0): the
     * eigenpairs of diag(1e304, 2e304, 3e304) with M = I are exact. */
    const double kbig[6] = {1e304, 0, 0, 2e304, 0, 3e304}, mid[6] = {1, 0, 0, 1, 0, 1};
    K = small_sym(3, kbig, ctx);
    M = small_sym(3, mid, ctx);
    o.nev = 2;
    EXPECT_OK(ctx, eig_solve(K, M, &o, &r, NULL, ctx));
    if (r) {
        for (size_t j = 0; j < 2; j++) {
            EXPECT_NEAR(r->lambda[j], (double)(j + 1) * 1e304, 1e-12, 0);
            EXPECT(r->residual[j] <= 1e-12);
        }
        EXPECT(r->certified);
    }
    eig_result_destroy(&r);
    fx_ctx_clear(ctx);
    fx_sparse_free(&K, ctx);
    fx_sparse_free(&M, ctx);
    o.nev = 1;

    /* diag(1, 4, 4, 4, 9): 2 modes cut the triple 4; 4 modes complete it. */
    const double kd[15] = {1, 0, 0, 0, 0, 4, 0, 0, 0, 4, 0, 0, 4, 0, 9};
    const double md[15] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 1, 0, 1};
    K = small_sym(5, kd, ctx);
    M = small_sym(5, md, ctx);
    fx_ctx_set_verbosity(ctx, FX_LOG_WARN);
    fx_ctx_set_log_sink(ctx, keep_warning, NULL);
    o.nev = 2;
    EXPECT_OK(ctx, eig_solve(K, M, &o, &r, NULL, ctx));
    EXPECT_STR_CONTAINS(warned, "eigenvalue 2 (4) is repeated: modes 3..4 have the same "
                                "frequency; ask for 4 modes");
    eig_result_destroy(&r);
    warned[0] = 0;
    o.nev = 4;                                   /* the whole cluster: no word */
    EXPECT_OK(ctx, eig_solve(K, M, &o, &r, NULL, ctx));
    EXPECT(warned[0] == 0);
    if (r) EXPECT_NEAR(r->lambda[3], 4.0, 1e-14, 0);
    eig_result_destroy(&r);
    fx_ctx_set_log_sink(ctx, NULL, NULL);
    fx_ctx_set_verbosity(ctx, FX_LOG_ERROR);
    fx_sparse_free(&K, ctx);
    fx_sparse_free(&M, ctx);
}

/* A singular mass: a fixed-free chain of N springs (stiffness 1 + j/N)
 * with point masses on all nodes but every `every`-th.  Reference: the
 * massless DOFs condensed out exactly (K_mm - K_mo K_oo^-1 K_om, then dense
 * LAPACK on the masses alone).  Both paths must give the finite modes
 * certified with small residuals (one C3D20R, M of rank 24 of 36, came out
 * with residuals up to 31, a mode 14x too high, and "certified"), and a
 * cut-off frequency must select them by their eigenvalues: with more than
 * half the DOFs massed the dense path's eigenvalue list was reversed in
 * place over itself. */
static void singular_mass_chain(int every, fx_ctx *ctx)
{
    enum { N = 40 };
    double Kd[N * N] = {0}, m[N] = {0};
    for (int e = 0; e < N; e++) {                 /* spring e: node e to e+1 */
        const int a = e - 1, b = e;               /* equation = node - 1     */
        const double k = 1 + (double)e / N;
        if (a >= 0) {
            Kd[a + a * N] += k;
            Kd[a + b * N] -= k;
            Kd[b + a * N] -= k;
        }
        Kd[b + b * N] += k;
    }
    int im[N], io[N], nm = 0, no = 0;
    for (int i = 0; i < N; i++) {
        if (i % every) m[i] = 1 + 0.1 * i;
        if (m[i] > 0) im[nm++] = i; else io[no++] = i;
    }
    /* Kc = K_mm - K_mo K_oo^-1 K_om */
    double Koo[N * N], Kom[N * N], Kc[N * N], Mc[N * N] = {0}, w[N];
    for (int j = 0; j < no; j++)
        for (int i = 0; i < no; i++) Koo[i + j * no] = Kd[io[i] + io[j] * N];
    for (int j = 0; j < nm; j++)
        for (int i = 0; i < no; i++) Kom[i + j * no] = Kd[io[i] + im[j] * N];
    EXPECT_EQ_INT(LAPACKE_dposv(LAPACK_COL_MAJOR, 'U', no, nm, Koo, no, Kom, no), 0);
    for (int j = 0; j < nm; j++)
        for (int i = 0; i < nm; i++) {
            double s = Kd[im[i] + im[j] * N];
            for (int l = 0; l < no; l++) s -= Kd[im[i] + io[l] * N] * Kom[l + j * no];
            Kc[i + j * nm] = s;
        }
    for (int i = 0; i < nm; i++) Mc[i + i * nm] = m[im[i]];
    EXPECT_EQ_INT(LAPACKE_dsygv(LAPACK_COL_MAJOR, 1, 'N', 'U', nm, Kc, nm, Mc, nm, w), 0);

    double up[N * (N + 1) / 2], mu[N * (N + 1) / 2];
    for (int i = 0, k = 0; i < N; i++)
        for (int j = i; j < N; j++, k++) {
            up[k] = Kd[i + j * N];
            mu[k] = i == j ? m[i] : 0;
        }
    cholmod_sparse *K = small_sym(N, up, ctx), *M = small_sym(N, mu, ctx);
    const size_t nevs[2] = {5, (size_t)nm};
    for (int path = 0; path < 2; path++)          /* dense, then Lanczos */
        for (int c = 0; c < 2; c++) {
            eig_result *r = solve_on_path(K, M, nevs[c], path, 0, ctx);
            if (!r) continue;
            EXPECT(r->certified);
            const double tol = 1e-11;
            for (size_t k = 0; k < r->nev; k++) {
                EXPECT_NEAR(r->lambda[k], w[k], tol, 0);
                EXPECT(r->residual[k] < tol);
            }
            eig_result_destroy(&r);
        }
    eig_opts o;
    eig_opts_default(&o);
    eig_result *r = NULL;
    /* A cut-off between the last two finite modes: all but the last. */
    o.fmax_hz = (sqrt(w[nm - 2]) + sqrt(w[nm - 1])) / (4 * M_PI);
    EXPECT_OK(ctx, eig_solve(K, M, &o, &r, NULL, ctx));
    if (r) EXPECT_EQ_INT(r->nev, nm - 1);
    eig_result_destroy(&r);
    /* More modes than finite eigenvalues: said, not padded. */
    o.fmax_hz = 0;
    o.nev = (size_t)nm + 1;
    char buf[1200], want[100];
    EXPECT_EQ_INT(eig_solve(K, M, &o, &r, NULL, ctx), FX_EINVAL);
    snprintf(want, sizeof want, "the mass matrix is singular: the model has %d finite "
             "eigenvalues", nm);
    EXPECT_STR_CONTAINS(fx_status_format(fx_ctx_status(ctx), buf, sizeof buf), want);
    fx_ctx_clear(ctx);
    fx_sparse_free(&K, ctx);
    fx_sparse_free(&M, ctx);
}

static void test_singular_mass(fx_ctx *ctx)
{
    singular_mass_chain(2, ctx);                  /* 20 of 40 DOFs massed */
    singular_mass_chain(4, ctx);                  /* 30 of 40 */
}

/* A certificate promises accurate pairs: with a Lanczos tolerance far too
 * loose for them, the Sturm count still matches, yet no certificate. */
static void test_certificate_needs_residuals(fx_ctx *ctx)
{
    cholmod_sparse *K = NULL, *M = NULL;
    grid_model(30, &K, &M, ctx);
    const double tols[2] = {0, 1e-3};
    for (int t = 0; t < 2; t++) {
        eig_opts o;
        eig_opts_default(&o);
        o.nev = 12;
        o.tol = tols[t];
        o.certify = 1;
        eig_result *r = NULL;
        EXPECT_OK(ctx, eig_solve(K, M, &o, &r, NULL, ctx));
        if (!r) continue;
        double worst = 0;
        for (size_t k = 0; k < r->nev; k++) worst = fmax(worst, r->residual[k]);
        EXPECT(r->sturm_count == r->sturm_expected);
        EXPECT_EQ_INT(r->certified, worst <= 1e-6);
        if (t) EXPECT(worst > 1e-6);           /* the loose case is exercised */
        else EXPECT(r->certified);
        eig_result_destroy(&r);
    }
    fx_sparse_free(&K, ctx);
    fx_sparse_free(&M, ctx);
}

int main(void)
{
    fx_ctx *ctx = fx_ctx_create();
    fx_ctx_set_verbosity(ctx, FX_LOG_ERROR);
    test_bar10(ctx);
    test_grid(ctx);
    test_vs_dense(ctx);
    test_free_free(ctx);
    test_rigid_count(ctx);
    test_errors(ctx);
    test_bad_data(ctx);
    test_singular_mass(ctx);
    test_certificate_needs_residuals(ctx);
    fx_ctx_destroy(&ctx);
    return fx_test_done("eig_solve");
}
