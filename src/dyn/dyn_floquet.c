/* Floquet analysis of a linear system with periodic coefficients,
 * x' = A(t) x, A(t + T) = A(t) (include/flexcms/dyn.h).
 *
 * The monodromy matrix Phi(T) (Phi' = A Phi, Phi(0) = I) is integrated
 * column by column with the classical fourth-order Runge-Kutta method at a
 * fixed step T / nsteps (global error O(h^4)); its eigenvalues are the
 * Floquet multipliers, and the solution is stable when every multiplier
 * lies in the closed unit disc.  The variational equations of a running
 * mechanism are such a system; the Mathieu oscillator is the classic test. */
#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "flexcms/dyn.h"

void dyn_floquet_destroy(dyn_floquet **pf)
{
    if (!pf || !*pf) return;
    free((*pf)->Phi);
    free((*pf)->mre);
    free((*pf)->mim);
    free((*pf)->vbig);
    free(*pf);
    *pf = NULL;
}

/* A dyn_floquet holding a copy of Phi (n x n), its eigenvalues and the
 * largest one's eigenvector (moduli: a complex pair's columns are its real
 * and imaginary parts). */
fx_code dyn_floquet_monodromy(size_t n, const double *Phi, dyn_floquet **out, fx_ctx *ctx)
{
    if (!n) return FX_FAIL(ctx, FX_EINVAL, "Floquet: an empty monodromy matrix");
    dyn_floquet *f = fx_calloc(ctx, 1, sizeof *f);
    double *A = fx_malloc(ctx, 2 * n * n, sizeof *A), *V = A ? A + n * n : NULL;
    if (f) {
        f->Phi = fx_malloc(ctx, n * n, sizeof *f->Phi);
        f->mre = fx_malloc(ctx, n, sizeof *f->mre);
        f->mim = fx_malloc(ctx, n, sizeof *f->mim);
        f->vbig = fx_malloc(ctx, n, sizeof *f->vbig);
    }
    fx_code rc = fx_ctx_code(ctx);
    if (rc) goto fail;
    f->n = n;
    for (size_t i = 0; i < n * n; i++)
        if (!isfinite(Phi[i])) {
            rc = FX_FAIL(ctx, FX_ENOCONV, "Floquet: the monodromy matrix is not finite (entry "
                         "%zu, %zu)", i % n + 1, i / n + 1);
            goto fail;
        }
    memcpy(f->Phi, Phi, n * n * sizeof *Phi);
    memcpy(A, Phi, n * n * sizeof *A);
    lapack_int info = LAPACKE_dgeev(LAPACK_COL_MAJOR, 'N', 'V', (lapack_int)n, A,
                                    (lapack_int)n, f->mre, f->mim, NULL, 1, V, (lapack_int)n);
    if (info != 0) {
        rc = FX_FAIL(ctx, FX_EEXTERN, "Floquet: dgeev of the monodromy matrix failed (info "
                     "%d)", (int)info);
        goto fail;
    }
    f->rho = 0.0;
    for (size_t i = 0; i < n; i++)
        if (hypot(f->mre[i], f->mim[i]) > f->rho) {
            f->rho = hypot(f->mre[i], f->mim[i]);
            f->big = i;
        }
    /* a pair's second member (negative imaginary part) is the first's conjugate */
    const size_t c = f->big - (f->mim[f->big] < 0);
    double vmax = 0.0;
    for (size_t i = 0; i < n; i++) {
        f->vbig[i] = f->mim[c] != 0 ? hypot(V[i + n * c], V[i + n * (c + 1)])
                                    : fabs(V[i + n * c]);
        vmax = fmax(vmax, f->vbig[i]);
    }
    for (size_t i = 0; i < n; i++) f->vbig[i] /= vmax;
    free(A);
    *out = f;
    return FX_OK;
fail:
    free(A);
    dyn_floquet_destroy(&f);
    return rc;
}

fx_code dyn_floquet_linear(size_t n, dyn_floquet_rhs rhs, void *user, double period,
                           size_t nsteps, dyn_floquet **out, fx_ctx *ctx)
{
    if (!n || !(period > 0) || !isfinite(period) || nsteps < 1)
        return FX_FAIL(ctx, FX_EINVAL, "Floquet: %zu states, period %g, %zu steps; expected "
                       "n >= 1, a finite period > 0, steps >= 1", n, period, nsteps);
    double *ws = fx_malloc(ctx, 6 * n, sizeof *ws), *Phi = fx_malloc(ctx, n * n, sizeof *Phi);
    fx_code rc = fx_ctx_code(ctx);
    if (rc) goto done;
    const double h = period / (double)nsteps;
    double *x = ws, *k1 = ws + n, *k2 = ws + 2 * n, *k3 = ws + 3 * n, *k4 = ws + 4 * n;
    double *y = ws + 5 * n;
    for (size_t c = 0; c < n; c++) {
        memset(x, 0, n * sizeof *x);
        x[c] = 1.0;
        for (size_t s = 0; s < nsteps; s++) {
            const double t = period * (double)s / (double)nsteps;
            rhs(t, x, k1, user);
            for (size_t i = 0; i < n; i++) y[i] = x[i] + 0.5 * h * k1[i];
            rhs(t + 0.5 * h, y, k2, user);
            for (size_t i = 0; i < n; i++) y[i] = x[i] + 0.5 * h * k2[i];
            rhs(t + 0.5 * h, y, k3, user);
            for (size_t i = 0; i < n; i++) y[i] = x[i] + h * k3[i];
            rhs(t + h, y, k4, user);
            for (size_t i = 0; i < n; i++)
                x[i] += h / 6.0 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
        }
        for (size_t i = 0; i < n; i++) {
            if (!isfinite(x[i])) {
                rc = FX_FAIL(ctx, FX_ENOCONV, "Floquet: the response to initial state %zu is "
                             "not finite after one period (step %g too large?)", c + 1, h);
                goto done;
            }
            Phi[i + n * c] = x[i];
        }
    }
    rc = dyn_floquet_monodromy(n, Phi, out, ctx);
done:
    free(ws);
    free(Phi);
    return rc;
}
