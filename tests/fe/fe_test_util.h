/* Helpers shared by the fe tests: dense copies of an assembled system,
 * dense generalized eigenvalues, static solves, rigid-body fields. */
#ifndef FE_TEST_UTIL_H
#define FE_TEST_UTIL_H

#include <math.h>
#include <stdlib.h>

#include "flexcms/dense.h"
#include "flexcms/fe.h"
#include "fx_test.h"

/* All eigenvalues of K x = lambda M x (dense LAPACK) into a malloc'ed array
 * (ascending); NULL on failure. */
static inline double *fet_eigenvalues(const fe_system *s, fx_ctx *ctx)
{
    const size_t n = fe_system_ndof(s);
    double *K = NULL, *M = NULL, *w = malloc(n * sizeof *w);
    if (fx_sparse_to_dense(fe_system_K(s), &K, ctx) ||
        fx_sparse_to_dense(fe_system_M(s), &M, ctx) || !w ||
        fx_dense_sygv(n, K, n, M, n, w, ctx)) {
        free(w);
        w = NULL;
    }
    free(K);
    free(M);
    return w;
}

/* Number of eigenvalues below tol * lambda_max; also checks the gap: the
 * next one must exceed gap * lambda_max. */
static inline int fet_count_zero(const double *w, size_t n, double tol, double gap)
{
    const double wmax = w[n - 1];
    size_t k = 0;
    while (k < n && fabs(w[k]) <= tol * wmax) k++;
    if (k < n && !(w[k] > gap * wmax)) return -1;
    return (int)k;
}

/* Solves K u = f with the sparse Cholesky factor; f is overwritten. */
static inline fx_code fet_solve(const fe_system *s, double *f, fx_ctx *ctx)
{
    fx_chol *F = NULL;
    fx_code rc = fx_chol_create(&F, fe_system_K(s), "K", NULL, ctx);
    if (!rc) rc = fx_chol_solve(F, f, fe_system_ndof(s), 1, ctx);
    fx_chol_destroy(&F, ctx);
    return rc;
}

/* Rigid field k (0..2 translations, 3..5 rotations about the origin) over
 * the system's equations. */
static inline void fet_rigid(const fe_system *s, int k, double *r)
{
    const size_t n = fe_system_ndof(s);
    for (size_t j = 0; j < n; j++) {
        const int c = fe_system_dof_comp(s, j);
        const double *x = fe_system_dof_xyz(s, j);
        double v = 0;
        if (k < 3) {
            v = c == k + 1;
        } else {
            const int a = k - 3;          /* rotation about axis a: e_a x x */
            if (c <= 3) {
                const int i = c - 1;
                const double e[3] = {a == 0, a == 1, a == 2};
                const double cr[3] = {e[1] * x[2] - e[2] * x[1], e[2] * x[0] - e[0] * x[2],
                                      e[0] * x[1] - e[1] * x[0]};
                v = cr[i];
            } else {
                v = c - 4 == a;
            }
        }
        r[j] = v;
    }
}

/* a' A b for a symmetric sparse A. */
static inline double fet_quad(const cholmod_sparse *A, const double *a, const double *b,
                              fx_ctx *ctx)
{
    const size_t n = A->nrow;
    double *y = calloc(n, sizeof *y), s = 0;
    if (!y || fx_sparse_mult(A, 0, 1.0, b, n, 0.0, y, n, 1, ctx)) s = NAN;
    else
        for (size_t i = 0; i < n; i++) s += a[i] * y[i];
    free(y);
    return s;
}

/* ||A r||_inf for a symmetric sparse A. */
static inline double fet_resid(const cholmod_sparse *A, const double *r, fx_ctx *ctx)
{
    const size_t n = A->nrow;
    double *y = calloc(n, sizeof *y), s = 0;
    if (!y || fx_sparse_mult(A, 0, 1.0, r, n, 0.0, y, n, 1, ctx)) s = NAN;
    else
        for (size_t i = 0; i < n; i++) s = fmax(s, fabs(y[i]));
    free(y);
    return s;
}

/* Clamps every DOF of the nodes of m at x = 0. */
static inline void fet_clamp_x0(fe_model *m, fx_ctx *ctx)
{
    for (size_t i = 0; i < fe_model_nnodes(m); i++)
        if (fe_model_node_xyz(m, i)[0] == 0)
            EXPECT_OK(ctx, fe_model_add_spc(m, fe_model_node_id(m, i), FE_DOFS_ALL, ctx));
}

/* The first bending pair of the cantilever system s (length L, bending
 * stiffness EI, mass per length rhoA) against Euler-Bernoulli's
 * 1.8751^2 sqrt(EI / (rho A L^4)), to 2 %: the first's relative error, NAN
 * (a failed check) if s is NULL or the eigensolve fails. */
static inline double fet_bending_pair(const fe_system *s, double L, double EI, double rhoA,
                                      fx_ctx *ctx)
{
    double *w = s ? fet_eigenvalues(s, ctx) : NULL;
    EXPECT(w != NULL);
    if (!w) return NAN;
    const double want = 1.87510407 * 1.87510407 * sqrt(EI / (rhoA * L * L * L * L));
    for (int k = 0; k < 2; k++) EXPECT_NEAR(sqrt(w[k]), want, 0.02, 0);
    const double err = (sqrt(w[0]) - want) / want;
    free(w);
    return err;
}

#endif
