/* Small systems built in code for the reduction tests (until the element
 * library is on main): a spring-mass chain and a planar Euler-Bernoulli
 * frame, with textbook element matrices (Cook et al., ch. 2 and 11) and an
 * independent dense static condensation to compare the reduction with. */
#ifndef RED_MODELS_H
#define RED_MODELS_H

#include <stdlib.h>

#include "flexcms/dense.h"
#include "flexcms/fe.h"
#include "flexcms/reduce.h"
#include "flexcms/sparse.h"
#include "fx_test.h"

/* Node id of grid point (i, j, k) of a hex bar with nx x ny elements in
 * x and y. */
static inline long hex_bar_id(int nx, int ny, int i, int j, int k)
{
    return 1 + i + (nx + 1) * (j + (ny + 1) * k);
}

/* The steel hex8 bar [0,a] x [0,b] x [0,c], nx x ny x nz elements, density
 * rho, with node sets FACE_A (x = 0; without its first node if uneven) and
 * FACE_B (x = a). */
static inline fe_model *hex_bar(int nx, int ny, int nz, double a, double b, double c,
                                double rho, int uneven, fx_ctx *ctx)
{
    fe_model *m = NULL;
    EXPECT_OK(ctx, fe_model_create(&m, 3, ctx));
    fe_material mat = {.name = "steel", .E = 2.1e11, .nu = 0.3, .rho = rho};
    int imat = -1, isec = -1;
    EXPECT_OK(ctx, fe_model_add_material(m, &mat, &imat, ctx));
    fe_section sec = {.name = "solid", .kind = FE_SEC_SOLID, .material = imat};
    EXPECT_OK(ctx, fe_model_add_section(m, &sec, &isec, ctx));
    for (int k = 0; k <= nz; k++)
        for (int j = 0; j <= ny; j++)
            for (int i = 0; i <= nx; i++)
                EXPECT_OK(ctx, fe_model_add_node(m, hex_bar_id(nx, ny, i, j, k), a * i / nx,
                                                 b * j / ny, c * k / nz, ctx));
    long eid = 1;
    for (int k = 0; k < nz; k++)
        for (int j = 0; j < ny; j++)
            for (int i = 0; i < nx; i++) {
                static const int di[8] = {0, 1, 1, 0, 0, 1, 1, 0};   /* C3D8 order */
                static const int dj[8] = {0, 0, 1, 1, 0, 0, 1, 1};
                long n[8];
                for (int v = 0; v < 8; v++)
                    n[v] = hex_bar_id(nx, ny, i + di[v], j + dj[v], k + v / 4);
                EXPECT_OK(ctx, fe_model_add_element(m, eid++, FE_HEX8I, n, isec, ctx));
            }
    const size_t nface = (size_t)(ny + 1) * (size_t)(nz + 1);
    long *fa = malloc(2 * nface * sizeof *fa), *fb = fa + nface;
    size_t nf = 0;
    for (int k = 0; k <= nz; k++)
        for (int j = 0; j <= ny; j++) {
            fa[nf] = hex_bar_id(nx, ny, 0, j, k);
            fb[nf++] = hex_bar_id(nx, ny, nx, j, k);
        }
    EXPECT_OK(ctx, fe_model_add_nset(m, "FACE_A", fa + (uneven ? 1 : 0),
                                     nf - (uneven ? 1 : 0), ctx));
    EXPECT_OK(ctx, fe_model_add_nset(m, "FACE_B", fb, nf, ctx));
    free(fa);
    return m;
}

/* Node id of grid point (i, j) of a plate strip with nx elements along x. */
static inline long strip_id(int nx, int i, int j)
{
    return 1 + i + (nx + 1) * j;
}

/* The aluminium S4 plate strip [0,L] x [0,W] at z = 0, nx x ny elements,
 * thickness t, density rho. */
static inline fe_model *s4_strip(int nx, int ny, double L, double W, double t, double rho,
                                 fx_ctx *ctx)
{
    fe_model *m = NULL;
    EXPECT_OK(ctx, fe_model_create(&m, 3, ctx));
    fe_material mat = {.name = "al", .E = 7e10, .nu = 0.33, .rho = rho};
    int imat = -1, isec = -1;
    EXPECT_OK(ctx, fe_model_add_material(m, &mat, &imat, ctx));
    fe_section sec = {.name = "plate", .kind = FE_SEC_SHELL, .material = imat, .thickness = t};
    EXPECT_OK(ctx, fe_model_add_section(m, &sec, &isec, ctx));
    for (int j = 0; j <= ny; j++)
        for (int i = 0; i <= nx; i++)
            EXPECT_OK(ctx, fe_model_add_node(m, strip_id(nx, i, j), L * i / nx, W * j / ny, 0,
                                             ctx));
    long eid = 1;
    for (int j = 0; j < ny; j++)
        for (int i = 0; i < nx; i++) {
            const long n[4] = {strip_id(nx, i, j), strip_id(nx, i + 1, j),
                               strip_id(nx, i + 1, j + 1), strip_id(nx, i, j + 1)};
            EXPECT_OK(ctx, fe_model_add_element(m, eid++, FE_S4, n, isec, ctx));
        }
    return m;
}

/* Craig-Bampton of sys, default options, on the interface that the nspec
 * selections specs give; checks that it has nb DOFs.  NULL on failure (a
 * failed check). */
static inline red_cb *cb_on(const fe_system *sys, const char *const *specs, size_t nspec,
                            size_t nb, fx_ctx *ctx)
{
    fx_idx *beq = NULL;
    size_t n = 0;
    red_cb *cb = NULL;
    red_opts o = {0};
    EXPECT_OK(ctx, red_select_dofs(sys, specs, nspec, "interface", &beq, &n, ctx));
    EXPECT_EQ_INT(n, nb);
    if (beq) EXPECT_OK(ctx, red_cb_create(&cb, sys, beq, n, &o, ctx));
    free(beq);
    return cb;
}

/* A chain of nel bars along x (UX only): node k+1 at x = k h; element e
 * has stiffness k0 (1 + 0.1 e) and mass m0 (1 + 0.05 e), consistent. */
static inline fe_system *chain_system(fe_model **geo, int nel, double h, double k0, double m0,
                               fx_ctx *ctx)
{
    const int n = nel + 1;
    fe_model *m = NULL;
    fx_coo *tk = NULL, *tm = NULL;
    if (fe_model_create(&m, 3, ctx) || fx_coo_create(&tk, n, n, 1, 0, ctx) ||
        fx_coo_create(&tm, n, n, 1, 0, ctx))
        return NULL;
    long *node = malloc((size_t)n * sizeof *node);
    int *comp = malloc((size_t)n * sizeof *comp);
    for (int k = 0; k < n; k++) {
        if (fe_model_add_node(m, k + 1, k * h, 0, 0, ctx)) return NULL;
        node[k] = k + 1;
        comp[k] = FE_UX;
    }
    for (int e = 0; e < nel; e++) {
        const double ke = k0 * (1 + 0.1 * e), me = m0 * (1 + 0.05 * e);
        const double Ke[4] = {ke, -ke, -ke, ke};
        const double Me[4] = {me / 3, me / 6, me / 6, me / 3};
        const fx_idx idx[2] = {e, e + 1};
        if (fx_coo_add_block(tk, 2, idx, Ke, ctx) || fx_coo_add_block(tm, 2, idx, Me, ctx))
            return NULL;
    }
    cholmod_sparse *K = NULL, *M = NULL;
    fe_system *s = NULL;
    if (fx_coo_to_sparse(tk, &K, ctx) || fx_coo_to_sparse(tm, &M, ctx) ||
        fe_system_from_matrices(K, M, node, comp, m, &s, ctx))
        return NULL;
    fx_coo_destroy(&tk);
    fx_coo_destroy(&tm);
    free(node);
    free(comp);
    *geo = m;
    return s;
}

typedef struct beam_props {
    double E, A, I, rho;
} beam_props;

/* A planar frame of nel Euler-Bernoulli elements (DOFs UX UY RZ, node-major)
 * from x0 along the unit direction (c, s), length L; node ids 1..nel+1.
 * Node set "ENDS" = {1, nel+1}; "TIP" = {nel+1}; "ROOT" = {1}. */
static inline fe_system *beam_system(fe_model **geo, int nel, double L, const double x0[2],
                              double c, double s, const beam_props *p, fx_ctx *ctx)
{
    const int nn = nel + 1, n = 3 * nn;
    const double l = L / nel, EA = p->E * p->A / l, EI = p->E * p->I;
    const double ma = p->rho * p->A * l;
    fe_model *m = NULL;
    fx_coo *tk = NULL, *tm = NULL;
    if (fe_model_create(&m, 2, ctx) || fx_coo_create(&tk, n, n, 1, 0, ctx) ||
        fx_coo_create(&tm, n, n, 1, 0, ctx))
        return NULL;
    long *node = malloc((size_t)n * sizeof *node);
    int *comp = malloc((size_t)n * sizeof *comp);
    for (int k = 0; k < nn; k++) {
        if (fe_model_add_node(m, k + 1, x0[0] + k * l * c, x0[1] + k * l * s, 0, ctx))
            return NULL;
        for (int d = 0; d < 3; d++) {
            node[3 * k + d] = k + 1;
            comp[3 * k + d] = d < 2 ? FE_UX + d : FE_RZ;
        }
    }
    const long ends[2] = {1, nn}, tip = nn, root = 1;
    if (fe_model_add_nset(m, "ENDS", ends, 2, ctx) || fe_model_add_nset(m, "TIP", &tip, 1, ctx) ||
        fe_model_add_nset(m, "ROOT", &root, 1, ctx))
        return NULL;
    /* Local element matrices, order (u1 v1 th1 u2 v2 th2). */
    double Kl[36] = {0}, Ml[36] = {0};
    const double kb[4][4] = {{12, 6 * l, -12, 6 * l},
                             {6 * l, 4 * l * l, -6 * l, 2 * l * l},
                             {-12, -6 * l, 12, -6 * l},
                             {6 * l, 2 * l * l, -6 * l, 4 * l * l}};
    const double mb[4][4] = {{156, 22 * l, 54, -13 * l},
                             {22 * l, 4 * l * l, 13 * l, -3 * l * l},
                             {54, 13 * l, 156, -22 * l},
                             {-13 * l, -3 * l * l, -22 * l, 4 * l * l}};
    const int bi[4] = {1, 2, 4, 5}, ai[2] = {0, 3};
    for (int a = 0; a < 2; a++)
        for (int b = 0; b < 2; b++) {
            Kl[ai[a] + 6 * ai[b]] = a == b ? EA : -EA;
            Ml[ai[a] + 6 * ai[b]] = ma * (a == b ? 2.0 : 1.0) / 6;
        }
    for (int a = 0; a < 4; a++)
        for (int b = 0; b < 4; b++) {
            Kl[bi[a] + 6 * bi[b]] = EI / (l * l * l) * kb[a][b];
            Ml[bi[a] + 6 * bi[b]] = ma / 420 * mb[a][b];
        }
    /* Global = R' local R, R = diag(r, r), r = [c s 0; -s c 0; 0 0 1]. */
    double R[36] = {0}, tmp[36], Kg[36], Mg[36];
    for (int b = 0; b < 2; b++) {
        const int o = 3 * b;
        R[o + 0 + 6 * (o + 0)] = c;
        R[o + 0 + 6 * (o + 1)] = s;
        R[o + 1 + 6 * (o + 0)] = -s;
        R[o + 1 + 6 * (o + 1)] = c;
        R[o + 2 + 6 * (o + 2)] = 1;
    }
    fx_dense_gemm(0, 0, 6, 6, 6, 1.0, Kl, 6, R, 6, 0.0, tmp, 6);
    fx_dense_gemm(1, 0, 6, 6, 6, 1.0, R, 6, tmp, 6, 0.0, Kg, 6);
    fx_dense_gemm(0, 0, 6, 6, 6, 1.0, Ml, 6, R, 6, 0.0, tmp, 6);
    fx_dense_gemm(1, 0, 6, 6, 6, 1.0, R, 6, tmp, 6, 0.0, Mg, 6);
    for (int e = 0; e < nel; e++) {
        fx_idx idx[6];
        for (int d = 0; d < 6; d++) idx[d] = 3 * e + d;
        if (fx_coo_add_block(tk, 6, idx, Kg, ctx) || fx_coo_add_block(tm, 6, idx, Mg, ctx))
            return NULL;
    }
    cholmod_sparse *K = NULL, *M = NULL;
    fe_system *sys = NULL;
    if (fx_coo_to_sparse(tk, &K, ctx) || fx_coo_to_sparse(tm, &M, ctx) ||
        fe_system_from_matrices(K, M, node, comp, m, &sys, ctx))
        return NULL;
    fx_coo_destroy(&tk);
    fx_coo_destroy(&tm);
    free(node);
    free(comp);
    *geo = m;
    return sys;
}

/* Dense reference: T = [I; -K_ii^{-1} K_ib] (rows in system order, nb
 * columns) by LAPACK dposv, Guyan K_red = T' K T and M_red = T' M T. */
static inline void dense_guyan(const fe_system *sys, const fx_idx *beq, size_t nb, double *T,
                        double *Kred, double *Mred, fx_ctx *ctx)
{
    const size_t n = fe_system_ndof(sys), ni = n - nb;
    double *K = NULL, *M = NULL;
    EXPECT_OK(ctx, fx_sparse_to_dense(fe_system_K(sys), &K, ctx));
    EXPECT_OK(ctx, fx_sparse_to_dense(fe_system_M(sys), &M, ctx));
    int *isb = calloc(n, sizeof *isb);
    size_t *ii = malloc(ni * sizeof *ii);
    for (size_t k = 0; k < nb; k++) isb[beq[k]] = 1;
    size_t q = 0;
    for (size_t k = 0; k < n; k++)
        if (!isb[k]) ii[q++] = k;
    double *Kii = malloc(ni * ni * sizeof *Kii), *X = malloc(ni * nb * sizeof *X);
    for (size_t j = 0; j < ni; j++)
        for (size_t i = 0; i < ni; i++) Kii[i + j * ni] = K[ii[i] + ii[j] * n];
    for (size_t j = 0; j < nb; j++)
        for (size_t i = 0; i < ni; i++) X[i + j * ni] = K[ii[i] + beq[j] * n];
    EXPECT_OK(ctx, fx_dense_posv(ni, nb, Kii, ni, X, ni, ctx));
    for (size_t j = 0; j < nb; j++) {
        for (size_t k = 0; k < n; k++) T[k + j * n] = 0;
        for (size_t k = 0; k < nb; k++) T[beq[k] + j * n] = k == j;
        for (size_t i = 0; i < ni; i++) T[ii[i] + j * n] = -X[i + j * ni];
    }
    double *W = malloc(n * nb * sizeof *W);
    fx_dense_gemm(0, 0, n, nb, n, 1.0, K, n, T, n, 0.0, W, n);
    fx_dense_gemm(1, 0, nb, nb, n, 1.0, T, n, W, n, 0.0, Kred, nb);
    fx_dense_gemm(0, 0, n, nb, n, 1.0, M, n, T, n, 0.0, W, n);
    fx_dense_gemm(1, 0, nb, nb, n, 1.0, T, n, W, n, 0.0, Mred, nb);
    free(K);
    free(M);
    free(isb);
    free(ii);
    free(Kii);
    free(X);
    free(W);
}

/* max |A - B| / max |B| over the leading nb x nb block (lda, ldb). */
static inline double rel_diff(const double *A, size_t lda, const double *B, size_t ldb, size_t nb)
{
    double d = 0, s = 0;
    for (size_t j = 0; j < nb; j++)
        for (size_t i = 0; i < nb; i++) {
            d = fmax(d, fabs(A[i + j * lda] - B[i + j * ldb]));
            s = fmax(s, fabs(B[i + j * ldb]));
        }
    return d / s;
}

/* Eigenvalues of (K, M), n x n dense (leading dimensions), with the
 * flagged rows and columns removed; returns the size left. */
static inline size_t fixed_eigs(size_t n, const double *K, size_t ldk, const double *M,
                                size_t ldm, const int *fixed, double *w, fx_ctx *ctx)
{
    size_t *keep = malloc(n * sizeof *keep), m = 0;
    for (size_t k = 0; k < n; k++)
        if (!fixed[k]) keep[m++] = k;
    double *a = malloc(m * m * sizeof *a), *b = malloc(m * m * sizeof *b);
    for (size_t j = 0; j < m; j++)
        for (size_t i = 0; i < m; i++) {
            a[i + j * m] = K[keep[i] + keep[j] * ldk];
            b[i + j * m] = M[keep[i] + keep[j] * ldm];
        }
    EXPECT_OK(ctx, fx_dense_sygv(m, a, m, b, m, w, ctx));
    free(keep);
    free(a);
    free(b);
    return m;
}

/* Eigenvalues of the dense pencil (A, B), n x n (copies). */
static inline void dense_eigs(size_t n, const double *A, size_t lda, const double *B, size_t ldb,
                       double *w, fx_ctx *ctx)
{
    double *a = malloc(n * n * sizeof *a), *b = malloc(n * n * sizeof *b);
    for (size_t j = 0; j < n; j++)
        for (size_t i = 0; i < n; i++) {
            a[i + j * n] = A[i + j * lda];
            b[i + j * n] = B[i + j * ldb];
        }
    EXPECT_OK(ctx, fx_dense_sygv(n, a, n, b, n, w, ctx));
    free(a);
    free(b);
}

#endif
