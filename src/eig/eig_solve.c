/* The generalized symmetric eigensolver: input checks, the choice of shift
 * and path (dense LAPACK or sparse shift-invert Lanczos), residuals,
 * rigid-body modes and the Sturm-count certification. */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <cblas.h>
#include <lapacke.h>

#include "eig_impl.h"
#include "flexcms/dense.h"
#include "flexcms/io.h"

/* Below this size the dense path is cheaper than any factorization. */
enum { EIG_DENSE_BELOW = 300, EIG_RES_COLS = 16, EIG_ROW_CHUNK = 512 };
/* A certificate also promises eigenpairs: no mode's residual above this
 * (the relative eigenvalue error of an isolated mode is about its square). */
#define EIG_CERT_RESIDUAL 1e-6
/* Automatic certification while the simplicial LDL' costs at most this many
 * flops (3-10 s at the measured 0.3-1 Gflop/s, docs/eigensolver.md). */

void eig_opts_default(eig_opts *o)
{
    *o = (eig_opts){.nev = 0, .fmax_hz = 0, .sigma = NAN, .dense_below = 0,
                    .tol = 0, .block = 0, .certify = -1, .rigid_tol = 0};
}

void eig_result_destroy(eig_result **pr)
{
    if (!pr || !*pr) return;
    free((*pr)->lambda);
    free((*pr)->X);
    free((*pr)->residual);
    free(*pr);
    *pr = NULL;
}

/* A certificate is never issued on non-finite data: refuse it first. */
static fx_code check_finite(const cholmod_sparse *A, const char *name, fx_ctx *ctx)
{
    const fx_idx *Ap = A->p, *Ai = A->i;
    const double *Ax = A->x;
    for (size_t j = 0; j < A->ncol; j++)
        for (fx_idx p = Ap[j]; p < Ap[j + 1]; p++)
            if (!isfinite(Ax[p]))
                return FX_FAIL(ctx, FX_EINVAL, "eig_solve: %s(%lld, %lld) = %g is not a "
                               "finite number (0-based equations)", name, (long long)Ai[p],
                               (long long)j, Ax[p]);
    return FX_OK;
}

static fx_code check_input(const cholmod_sparse *K, const cholmod_sparse *M,
                           const eig_opts *o, fx_ctx *ctx)
{
    if (!K || !M || !o) return FX_FAIL(ctx, FX_EINVAL, "eig_solve: NULL argument");
    if (K->nrow != K->ncol || M->nrow != M->ncol || K->nrow != M->nrow)
        return FX_FAIL(ctx, FX_EINVAL, "eig_solve: K is %zu x %zu and M %zu x %zu; "
                       "both must be square of the same size", K->nrow, K->ncol,
                       M->nrow, M->ncol);
    if (K->stype <= 0 || M->stype <= 0)
        return FX_FAIL(ctx, FX_EINVAL, "eig_solve: K and M must be upper-stored "
                       "symmetric (stype %d and %d)", K->stype, M->stype);
    if (K->nrow == 0) return FX_FAIL(ctx, FX_EINVAL, "eig_solve: the model has no DOFs");
    fx_code rc;
    if ((rc = check_finite(K, "K", ctx)) || (rc = check_finite(M, "M", ctx))) return rc;
    if (o->nev && o->fmax_hz != 0)
        return FX_FAIL(ctx, FX_EINVAL, "eig_solve: give either a number of modes "
                       "(%zu) or a cut-off frequency (%g Hz), not both", o->nev,
                       o->fmax_hz);
    if (!o->nev && !(o->fmax_hz > 0 && isfinite(o->fmax_hz)))
        return FX_FAIL(ctx, FX_EINVAL, "eig_solve: expected a number of modes > 0 or "
                       "a positive finite cut-off frequency, got %zu modes and %g Hz",
                       o->nev, o->fmax_hz);
    if (o->nev > K->nrow)
        return FX_FAIL(ctx, FX_EINVAL, "eig_solve: %zu modes asked for, but the model "
                       "has only %zu DOFs", o->nev, K->nrow);
    if (o->tol < 0 || o->rigid_tol < 0)
        return FX_FAIL(ctx, FX_EINVAL, "eig_solve: negative tolerance");
    return FX_OK;
}

/* max_i K_ii / M_ii over M_ii > 0: a lower bound of the largest eigenvalue
 * (a Rayleigh quotient), the scale for "zero" eigenvalues and shifts. */
static double diag_ratio_max(const cholmod_sparse *K, const cholmod_sparse *M)
{
    double s = 0;
    for (size_t j = 0; j < K->nrow; j++) {
        const double m = fx_sparse_get(M, (fx_idx)j, (fx_idx)j);
        const double k = fx_sparse_get(K, (fx_idx)j, (fx_idx)j);
        if (m > 0 && k / m > s) s = k / m;
    }
    return s;
}

static fx_code result_alloc(size_t n, size_t nev, eig_result **out, fx_ctx *ctx)
{
    eig_result *r = fx_calloc(ctx, 1, sizeof *r);
    if (!r) return fx_ctx_code(ctx);
    r->n = n;
    r->nev = nev;
    r->lambda = fx_malloc(ctx, nev ? nev : 1, sizeof *r->lambda);
    r->X = fx_malloc(ctx, n * (nev ? nev : 1), sizeof *r->X);
    r->residual = fx_malloc(ctx, nev ? nev : 1, sizeof *r->residual);
    r->sturm_count = -1;
    r->sturm_shift = NAN;
    r->sturm_expected = -1;
    r->sigma = NAN;
    if (!r->lambda || !r->X || !r->residual) {
        eig_result_destroy(&r);
        return fx_ctx_code(ctx);
    }
    *out = r;
    return FX_OK;
}

/* K X and M X of the modes from the Rayleigh-Ritz step (n x nev each,
 * rotated with X), so that the residuals need no more sparse products. */
typedef struct eig_products {
    double *KX, *MX;
} eig_products;

static void flip(double *x, size_t n)
{
    for (size_t i = 0; i < n; i++) x[i] = -x[i];
}

/* The rigid-body modes: the leading ones whose eigenvalue is round-off,
 * |lambda| <= tol max(||K||_1 ||x||^2, max_i K_ii / M_ii) for mass-normalized
 * x (a rigid motion has x' K x = 0 up to eps ||K|| ||x||^2, and up to eps
 * lambda_max, which max K_ii / M_ii bounds from below, when a light DOF
 * pollutes the vector), and that stand 1e4 below the first elastic mode
 * (next: lambda after the last reported, NAN: unknown).  The gap is what a
 * large max K_ii / M_ii (a light or drilling DOF) cannot fake: an elastic
 * mode under the threshold still has elastic modes close above it. */
static size_t count_rigid(const eig_result *r, double k1, double scale, double tol,
                          double next)
{
    const size_t n = r->n;
    size_t nr = 0;
    while (nr < r->nev) {
        const double *x = r->X + nr * n;
        double xx = 0;
        for (size_t i = 0; i < n; i++) xx += x[i] * x[i];
        if (!(fabs(r->lambda[nr]) <= tol * fmax(k1 * xx, scale))) break;
        nr++;
    }
    while (nr > 0) {
        const double above = nr < r->nev ? r->lambda[nr] : next;
        if (isnan(above) || fabs(r->lambda[nr - 1]) <= 1e-4 * above) break;
        nr--;
    }
    return nr;
}

/* Signs (largest entry positive, for reproducible output), residuals and
 * the rigid-body count (count_rigid).  Rigid modes have K x = 0, so ||K x||
 * is round-off: their residual is scaled by ||K||_1 ||x|| instead (a
 * backward error).  pr (may be NULL) holds K X and M X already. */
static fx_code finish(const cholmod_sparse *K, const cholmod_sparse *M, eig_result *r,
                      double rigid_tol, double scale, double next, const eig_products *pr,
                      fx_ctx *ctx)
{
    const size_t n = r->n;
    const double t0 = fx_wtime();
    /* Finite K and M whose scales overflow in the solve (an entry of
     * -1e308) give NaN: an error naming the mode, never a result. */
    for (size_t j = 0; j < r->nev; j++) {
        double s = r->lambda[j] * 0.0;
        for (size_t i = 0; i < n; i++) s += r->X[i + j * n] * 0.0;
        if (s != 0)
            return FX_FAIL(ctx, FX_ENOCONV, "eig_solve: mode %zu came out as %g with a "
                           "non-finite shape: K and M exceed the floating-point range "
                           "(||K||_1 = %g, ||M||_1 = %g)", j + 1, r->lambda[j],
                           fx_sparse_norm1(K, ctx), fx_sparse_norm1(M, ctx));
    }
    for (size_t j = 0; j < r->nev; j++) {
        double *x = r->X + j * n, big = 0;
        for (size_t i = 0; i < n; i++)
            if (fabs(x[i]) > fabs(big)) big = x[i];
        if (big < 0) {
            flip(x, n);
            if (pr) {
                flip(pr->KX + j * n, n);
                flip(pr->MX + j * n, n);
            }
        }
    }
    const double k1 = fx_sparse_norm1(K, ctx);
    r->nrigid = count_rigid(r, k1, scale, rigid_tol, next);
    double *KX = pr ? NULL : fx_malloc(ctx, n * EIG_RES_COLS, sizeof *KX);
    double *MX = pr ? NULL : fx_malloc(ctx, n * EIG_RES_COLS, sizeof *MX);
    fx_code rc = fx_ctx_code(ctx);
    if (!pr && (!KX || !MX)) goto done;
    for (size_t j0 = 0; j0 < r->nev; j0 += EIG_RES_COLS) {
        const size_t nc = r->nev - j0 < EIG_RES_COLS ? r->nev - j0 : EIG_RES_COLS;
        const double *X = r->X + j0 * n;
        if (pr) {
            KX = pr->KX + j0 * n;
            MX = pr->MX + j0 * n;
        } else if ((rc = fx_sparse_mult(K, 0, 1.0, X, n, 0.0, KX, n, nc, ctx)) ||
                   (rc = fx_sparse_mult(M, 0, 1.0, X, n, 0.0, MX, n, nc, ctx))) {
            goto done;
        }
        for (size_t c = 0; c < nc; c++) {
            const double lam = r->lambda[j0 + c];
            double rr = 0, kk = 0, xx = 0, s = 1;
            for (size_t i = 0; i < n; i++) {
                const double kx = KX[i + c * n], d = kx - lam * MX[i + c * n];
                rr += d * d;
                kk += kx * kx;
                xx += X[i + c * n] * X[i + c * n];
            }
            /* Squares of finite entries above 1e154 overflow (an *ELASTIC
             * of 1e308 gave residuals NaN, exit 0): the sums again, scaled
             * by the largest entry. */
            if (!isfinite(rr) || !isfinite(kk)) {
                s = 0;
                for (size_t i = 0; i < n; i++) {
                    const double kx = KX[i + c * n], d = kx - lam * MX[i + c * n];
                    s = fmax(s, fmax(fabs(kx), fabs(d)));
                }
                rr = kk = 0;
                for (size_t i = 0; s > 0 && i < n; i++) {
                    const double kx = KX[i + c * n], d = kx - lam * MX[i + c * n];
                    rr += (d / s) * (d / s);
                    kk += (kx / s) * (kx / s);
                }
            }
            const int rigid = j0 + c < r->nrigid;
            r->residual[j0 + c] = rigid ? s * sqrt(rr) / (k1 * sqrt(xx)) : sqrt(rr / kk);
            if (!isfinite(r->residual[j0 + c])) {
                rc = FX_FAIL(ctx, FX_ENOCONV, "eig_solve: mode %zu (%g) has no finite "
                             "residual: K x or M x exceeds the floating-point range "
                             "(||K||_1 = %g)", j0 + c + 1, r->lambda[j0 + c], k1);
                goto done;
            }
        }
    }
done:
    if (!pr) {
        free(KX);
        free(MX);
    }
    fx_timing_add(ctx, "residuals", fx_wtime() - t0);
    return rc;
}

/* The k x k pencil A z = mu B z with B semi-definite: B = U diag(d) U'
 * first, directions with d_i <= k eps max(d) dropped (a numerically
 * dependent basis), then S' A S for S = U_keep diag(d)^-1/2.  On return
 * C (k x kk, ld k) holds Z = S V, mu[0..kk) ascending; A, B are destroyed. */
static fx_code ritz_pencil(size_t k, double *A, double *B, double *C, double *d,
                           double *mu, size_t *kk_out, fx_ctx *ctx)
{
    lapack_int info = LAPACKE_dsyevd(LAPACK_COL_MAJOR, 'V', 'U', (lapack_int)k, B,
                                     (lapack_int)k, d);
    if (info)
        return FX_FAIL(ctx, FX_ENOCONV, "Rayleigh-Ritz: dsyevd of X'MX failed (%d)",
                       (int)info);
    size_t first = 0;
    while (first < k && !(d[first] > (double)k * DBL_EPSILON * d[k - 1])) first++;
    const size_t kk = k - first;
    double *S = B + first * k;                     /* k x kk */
    for (size_t j = 0; j < kk; j++) cblas_dscal((int)k, 1.0 / sqrt(d[first + j]), S + j * k, 1);
    fx_dense_gemm(0, 0, k, kk, k, 1.0, A, k, S, k, 0.0, C, k);      /* A S */
    fx_dense_gemm(1, 0, kk, kk, k, 1.0, S, k, C, k, 0.0, A, kk);    /* S' A S */
    info = LAPACKE_dsyevd(LAPACK_COL_MAJOR, 'V', 'U', (lapack_int)kk, A, (lapack_int)kk, mu);
    if (info)
        return FX_FAIL(ctx, FX_ENOCONV, "Rayleigh-Ritz: dsyevd failed (%d)", (int)info);
    fx_dense_gemm(0, 0, k, kk, kk, 1.0, S, k, A, kk, 0.0, C, k);    /* Z = S V */
    *kk_out = kk;
    return FX_OK;
}

/* Y(:, 0:kk) = Y Z in place, Y n x k, Z k x kk (ld k), T a row chunk. */
static void rotate_rows(double *Y, size_t n, size_t k, const double *Z, size_t kk,
                        double *T)
{
    for (size_t r0 = 0; r0 < n; r0 += EIG_ROW_CHUNK) {
        const size_t nr = n - r0 < EIG_ROW_CHUNK ? n - r0 : EIG_ROW_CHUNK;
        fx_dense_gemm(0, 0, nr, kk, k, 1.0, Y + r0, n, Z, k, 0.0, T, EIG_ROW_CHUNK);
        for (size_t j = 0; j < kk; j++)
            memcpy(Y + r0 + j * n, T + j * EIG_ROW_CHUNK, nr * sizeof *T);
    }
}

/* Rayleigh-Ritz with K and M themselves on span(X): X' K X z = mu X' M X z,
 * X <- X Z.  The Lanczos values come from the projected shift-inverted
 * operator, whose eigenvalues dsyevd resolves to eps times the largest
 * (1 / |sigma| for rigid-body modes); here each eigenvalue is as accurate
 * as its vector allows.  A numerically dependent X (an exhausted Krylov
 * space) is fine: r->nev may shrink.  K X and M X, rotated with X, are
 * returned in pr for the residuals. */
static fx_code refine(const cholmod_sparse *K, const cholmod_sparse *M, eig_result *r,
                      eig_products *pr, fx_ctx *ctx)
{
    const size_t n = r->n, k = r->nev;
    if (k == 0) return FX_OK;
    const double t0 = fx_wtime();
    double *A = fx_malloc(ctx, k * k, sizeof *A), *B = fx_malloc(ctx, k * k, sizeof *B);
    double *C = fx_malloc(ctx, k * k, sizeof *C), *d = fx_malloc(ctx, k, sizeof *d);
    double *KX = fx_malloc(ctx, n * k, sizeof *KX), *MX = fx_malloc(ctx, n * k, sizeof *MX);
    double *T = fx_malloc(ctx, (size_t)EIG_ROW_CHUNK * k, sizeof *T);
    fx_code rc = fx_ctx_code(ctx);
    size_t kk = 0;
    if (!A || !B || !C || !d || !KX || !MX || !T) goto done;
    if ((rc = fx_sparse_mult(K, 0, 1.0, r->X, n, 0.0, KX, n, k, ctx)) ||
        (rc = fx_sparse_mult(M, 0, 1.0, r->X, n, 0.0, MX, n, k, ctx)))
        goto done;
    fx_dense_gemm(1, 0, k, k, n, 1.0, r->X, n, KX, n, 0.0, A, k);
    fx_dense_gemm(1, 0, k, k, n, 1.0, r->X, n, MX, n, 0.0, B, k);
    if ((rc = ritz_pencil(k, A, B, C, d, r->lambda, &kk, ctx))) goto done;
    rotate_rows(r->X, n, k, C, kk, T);              /* X Z, (K X) Z, (M X) Z */
    rotate_rows(KX, n, k, C, kk, T);
    rotate_rows(MX, n, k, C, kk, T);
    r->nev = kk;
    pr->KX = KX;
    pr->MX = MX;
    KX = MX = NULL;
done:
    free(A);
    free(B);
    free(C);
    free(d);
    free(KX);
    free(MX);
    free(T);
    fx_timing_add(ctx, "rayleigh-ritz (K, M)", fx_wtime() - t0);
    return rc;
}

/* Proves (or disproves) that no eigenvalue below the highest reported one
 * was missed: count the eigenvalues below a shift just above it.  The
 * shift keeps clear of round-off (relative 1e-4, absolute 1e-11 of the
 * diagonal scale) and of the next converged eigenvalue, if known. */
static fx_code certify(const cholmod_sparse *K, const cholmod_sparse *M, eig_result *r,
                       double lambda_next, double scale, const fx_idx *perm,
                       eig_count_fn counter, void *cdata, const char *how, fx_ctx *ctx)
{
    if (r->nev == 0) {
        r->certification = "nothing to certify (no modes)";
        return FX_OK;
    }
    const double top = r->lambda[r->nev - 1];
    double delta = fmax(1e-4 * fabs(top), 1e-11 * scale);
    long expected = (long)r->nev;
    if (isfinite(lambda_next) && lambda_next > top) {
        if (lambda_next - top <= 1e-8 * fabs(top)) {
            expected++;                  /* a repeated eigenvalue straddles nev */
            fx_warn(ctx, "eigenvalue %zu (%.10g) is repeated: one more mode has "
                    "the same frequency; ask for %zu modes to get all of them",
                    r->nev, top, r->nev + 1);
        } else if (top + delta >= lambda_next) {
            delta = 0.5 * (lambda_next - top);
        }
    }
    const double s = top + delta;
    long count = -1;
    const int method = eig_sturm_have_mumps() ? EIG_STURM_MUMPS : EIG_STURM_CHOLMOD;
    fx_code rc = counter ? counter(cdata, s, &count, ctx)
                         : eig__sturm_count(K, M, s, perm, method, &count, ctx);
    if (rc) return rc;
    r->certification = counter ? how
                     : method == EIG_STURM_MUMPS ? "Sturm count (MUMPS LDL')"
                                                 : "Sturm count (CHOLMOD simplicial LDL')";
    r->sturm_shift = s;
    r->sturm_count = count;
    r->sturm_expected = expected;
    r->certified = count == expected;
    if (!r->certified)
        fx_warn(ctx, "NOT certified: the Sturm count at lambda = %.10g (%.6g Hz) finds "
                "%ld eigenvalues below it, but %ld were found: %s", s,
                sqrt(fmax(s, 0)) / (2 * M_PI), count, expected,
                count > expected ? "modes were missed; rerun with a larger block "
                "(--block) or a tighter tolerance"
                : "fewer eigenvalues than modes reported (wrong shift or round-off "
                  "at rigid-body level)");
    return FX_OK;
}

/* Whether to run the Sturm count; when not, r->certification says why. */
static int want_certify(const eig_opts *o, double flops, eig_result *r)
{
    if (o->certify == 0) {
        r->certification = "skipped (--no-certify)";
        return 0;
    }
    if (o->certify > 0 || flops <= EIG_CERTIFY_AUTO_FLOPS ||
        (o->certify == -1 && eig_sturm_have_mumps()))
        return 1;
    if (o->certify == -2) {
        r->certification = "skipped (the factor costs more than 3e9 flops; --certify "
                           "forces it)";
        return 0;
    }
    r->certification = "skipped (no MUMPS in this build and the simplicial LDL' "
                       "would cost more than 3e9 flops; --certify forces it)";
    return 0;
}

/* An exhausted Krylov space comes back whole, as a basis X that the
 * M semi-inner product of a singular M let carry null(M) components
 * unseen; K would see them and pick wrong modes from it (one C3D20R:
 * residuals up to 31, mode 24 at 107 MHz for 7.59).  The Ritz pairs of
 * the operator Op = (K - sigma M)^-1 M itself need only M products:
 * (M X)' (Op X) z = theta (M X)' X z; each Ritz vector is then purified,
 * y = Op X z / theta, which maps null(M) to zero, one column at a time so
 * that rigid (theta ~ 1/|sigma|) and elastic columns keep their scale.
 * Pairs with theta at round-off are the infinite eigenvalues: dropped. */
static fx_code purify(const cholmod_sparse *M, fx_chol *F, eig_result *r, fx_ctx *ctx)
{
    const size_t n = r->n, k = r->nev;
    if (k == 0) return FX_OK;
    double *P = fx_malloc(ctx, n * k, sizeof *P), *MX = fx_malloc(ctx, n * k, sizeof *MX);
    double *A = fx_malloc(ctx, k * k, sizeof *A), *B = fx_malloc(ctx, k * k, sizeof *B);
    double *C = fx_malloc(ctx, k * k, sizeof *C), *d = fx_malloc(ctx, k, sizeof *d);
    double *theta = fx_malloc(ctx, k, sizeof *theta);
    double *T = fx_malloc(ctx, (size_t)EIG_ROW_CHUNK * k, sizeof *T);
    fx_code rc = fx_ctx_code(ctx);
    size_t kk = 0;
    if (!P || !MX || !A || !B || !C || !d || !theta || !T) goto done;
    if ((rc = fx_sparse_mult(M, 0, 1.0, r->X, n, 0.0, MX, n, k, ctx))) goto done;
    memcpy(P, MX, n * k * sizeof *P);
    if ((rc = fx_chol_solve(F, P, n, k, ctx))) goto done;           /* P = Op X */
    fx_dense_gemm(1, 0, k, k, n, 1.0, MX, n, P, n, 0.0, A, k);
    for (size_t j = 0; j < k; j++)                  /* symmetric in exact arithmetic */
        for (size_t i = 0; i < j; i++)
            A[i + j * k] = A[j + i * k] = 0.5 * (A[i + j * k] + A[j + i * k]);
    fx_dense_gemm(1, 0, k, k, n, 1.0, MX, n, r->X, n, 0.0, B, k);
    if ((rc = ritz_pencil(k, A, B, C, d, theta, &kk, ctx))) goto done;
    /* theta ascending: keep those above round-off, scaled by 1 / theta. */
    size_t first = 0;
    while (first < kk && !(theta[first] > 1e-12 * theta[kk - 1])) first++;
    for (size_t j = first; j < kk; j++)
        for (size_t i = 0; i < k; i++) C[i + (j - first) * k] = C[i + j * k] / theta[j];
    rotate_rows(P, n, k, C, kk - first, T);
    memcpy(r->X, P, n * (kk - first) * sizeof *P);
    r->nev = kk - first;
done:
    free(P);
    free(MX);
    free(A);
    free(B);
    free(C);
    free(d);
    free(theta);
    free(T);
    return rc;
}

static size_t worst_residual(const eig_result *r)
{
    size_t w = 0;
    for (size_t j = 1; j < r->nev; j++)
        if (!(r->residual[j] <= r->residual[w])) w = j;
    return w;
}

/* A Sturm count proves that no eigenvalue was missed, not that the
 * reported pairs are eigenpairs: a large residual withdraws the
 * certificate, naming the mode. */
static void gate_residuals(eig_result *r, fx_ctx *ctx)
{
    if (!r->certified || r->nev == 0) return;
    const size_t w = worst_residual(r);
    if (r->residual[w] <= EIG_CERT_RESIDUAL) return;
    r->certified = 0;
    r->certification = "refused: a residual is above 1e-6";
    fx_warn(ctx, "NOT certified: mode %zu has the residual %.3g, above %.0e: the modes "
            "are not accurate eigenpairs", w + 1, r->residual[w], EIG_CERT_RESIDUAL);
}

/* The finite eigenpairs when M is singular (a lone C3D20R: the 2x2x2 rule
 * leaves M rank 24 of 60): M x = mu (K + s M) x, whose mu = 1 / (lambda + s)
 * is 0 for the infinite ones.  K + s M is definite unless a DOF has neither
 * stiffness nor mass.  On entry *A, *B hold K and M densely; on return *A
 * holds the M-normalized vectors of the nfin finite eigenvalues w[0..nfin),
 * ascending (the two arrays trade places). */
static fx_code sygv_singular_mass(size_t n, double **A, double **B, double s, double *w,
                                  size_t *nfin, fx_ctx *ctx)
{
    double *X = *A, *Y = *B;
    for (size_t p = 0; p < n * n; p++) {            /* X <- M, Y <- K + s M */
        const double k = X[p], m = Y[p];
        X[p] = m;
        Y[p] = k + s * m;
    }
    fx_code rc = fx_dense_sygv(n, X, n, Y, n, w, ctx);
    if (rc == FX_ENOTSPD)
        return FX_FAIL(ctx, FX_ESINGULAR, "K + s M is singular too: a DOF has neither "
                       "stiffness nor mass");
    if (rc) return rc;
    /* Ascending mu: the finite eigenvalues are the top ones, in reverse;
     * x' (K + s M) x = 1 means x' M x = mu. */
    size_t nf = 0;
    while (nf < n && w[n - 1 - nf] > 1e-12 * w[n - 1]) nf++;
    for (size_t k = 0; k < nf; k++) {
        const double mu = w[n - 1 - k];
        for (size_t i = 0; i < n; i++) Y[i + k * n] = X[i + (n - 1 - k) * n] / sqrt(mu);
    }
    for (size_t i = 0; i < n / 2; i++) {             /* w <- w reversed */
        const double t = w[i];
        w[i] = w[n - 1 - i];
        w[n - 1 - i] = t;
    }
    for (size_t k = 0; k < nf; k++) w[k] = 1 / w[k] - s;
    *A = Y;
    *B = X;
    *nfin = nf;
    return FX_OK;
}

/* All eigenpairs by LAPACK dsygvd; a singular M goes the shifted way. */
static fx_code solve_dense(const cholmod_sparse *K, const cholmod_sparse *M,
                           const eig_opts *o, double scale, eig_result **out,
                           fx_ctx *ctx)
{
    const size_t n = K->nrow;
    double *A = NULL, *B = NULL, *w = fx_malloc(ctx, n, sizeof *w);
    fx_code rc = fx_ctx_code(ctx);
    const double t0 = fx_wtime();
    size_t nfin = n;
    if (!w) goto done;
    if ((rc = fx_sparse_to_dense(K, &A, ctx)) || (rc = fx_sparse_to_dense(M, &B, ctx)))
        goto done;
    if ((rc = fx_dense_sygv(n, A, n, B, n, w, ctx)) == FX_ENOTSPD) {
        fx_ctx_clear(ctx);
        free(A);
        free(B);
        A = B = NULL;
        if ((rc = fx_sparse_to_dense(K, &A, ctx)) || (rc = fx_sparse_to_dense(M, &B, ctx)) ||
            (rc = sygv_singular_mass(n, &A, &B, 1e-6 * scale, w, &nfin, ctx)))
            goto done;
        if (o->nev > nfin) {
            rc = FX_FAIL(ctx, FX_EINVAL, "eig_solve: %zu modes asked for, but the mass "
                         "matrix is singular: the model has %zu finite eigenvalues",
                         o->nev, nfin);
            goto done;
        }
        fx_warn(ctx, "the mass matrix is singular: %zu of %zu eigenvalues are infinite "
                "and left out", n - nfin, n);
    }
    if (rc) goto done;
    /* A stiffness with a negative eigenvalue beyond round-off is not one
     * (a line lost from a CalculiX .sti gave mode 1 = -16939 Hz, reported
     * as the complete spectrum): the caller names the failing column. */
    if (nfin && w[0] < -o->rigid_tol * scale) {
        rc = FX_FAIL(ctx, FX_ESINGULAR, "K is indefinite (a stiffness matrix is positive "
                     "semi-definite): its lowest eigenvalue is %.6g, below the rigid-body "
                     "tolerance -%.3g", w[0], o->rigid_tol * scale);
        goto done;
    }
    size_t nev = o->nev;
    if (!nev) {
        const double cut = pow(2 * M_PI * o->fmax_hz, 2);
        while (nev < nfin && w[nev] < cut) nev++;
    }
    /* A repeated eigenvalue that nev cuts through: say how many modes
     * complete it (the whole spectrum is at hand). */
    if (nev && nev < nfin) {
        const double top = w[nev - 1], tol = fmax(1e-8 * fabs(top), o->rigid_tol * scale);
        size_t end = nev;
        while (end < nfin && w[end] - top <= tol) end++;
        if (end > nev)
            fx_warn(ctx, "eigenvalue %zu (%.10g) is repeated: modes %zu..%zu have the same "
                    "frequency; ask for %zu modes to get all of them", nev, top, nev + 1,
                    end, end);
    }
    eig_result *r = NULL;
    if ((rc = result_alloc(n, nev, &r, ctx))) goto done;
    memcpy(r->lambda, w, nev * sizeof *w);
    memcpy(r->X, A, n * nev * sizeof *A);
    r->dense = 1;
    r->certified = 1;      /* the complete spectrum: nothing can be missed */
    r->certification = "complete spectrum (dense)";
    fx_timing_add(ctx, "dense eigensolve", fx_wtime() - t0);
    /* The shifted solve loses digits as lambda / s grows: one Rayleigh-Ritz
     * step with K and M restores them. */
    eig_products pr = {NULL, NULL};
    if (nfin < n && (rc = refine(K, M, r, &pr, ctx))) {
        eig_result_destroy(&r);
        goto done;
    }
    rc = finish(K, M, r, o->rigid_tol, scale, nev < nfin ? w[nev] : NAN,
                pr.KX ? &pr : NULL, ctx);
    free(pr.KX);
    free(pr.MX);
    if (rc) {
        eig_result_destroy(&r);
        goto done;
    }
    gate_residuals(r, ctx);
    *out = r;
done:
    free(A);
    free(B);
    free(w);
    return rc;
}

/* Shift-invert Lanczos on the factor F of K - sigma M, then residuals and
 * certification.  An owned factor (*owned == F) is freed before the Sturm
 * count, which needs as much memory again. */
static fx_code solve_sparse(const cholmod_sparse *K, const cholmod_sparse *M,
                            fx_chol *F, fx_chol **owned, double sigma, const eig_opts *o,
                            double scale, eig_result **out, fx_ctx *ctx)
{
    eig__lanczos_opts lo = {
        .nev = o->nev,
        .lambda_cut = o->nev ? 0 : pow(2 * M_PI * o->fmax_hz, 2),
        .block = o->block ? o->block : 8,
        .tol = 0.1 * o->tol,   /* the K-M residual runs ~5x the Lanczos one */
        .max_restart = 200,
    };
    eig__lanczos_out lz;
    const double t0 = fx_wtime();
    fx_code rc = eig__lanczos(M, F, sigma, &lo, &lz, ctx);
    fx_progress_end(ctx);
    fx_timing_add(ctx, "lanczos", fx_wtime() - t0);
    if (rc) return rc;
    if (o->nev && lz.nconv < o->nev) {   /* exhausted below nev */
        rc = FX_FAIL(ctx, FX_ENOCONV, "Lanczos: the Krylov space is exhausted after "
                     "%zu of %zu modes (the mass matrix has rank %zu or less?)",
                     lz.nconv, o->nev, lz.nconv);
        eig__lanczos_out_free(&lz);
        return rc;
    }
    eig_result *r = calloc(1, sizeof *r);
    if (!r) {
        eig__lanczos_out_free(&lz);
        return FX_FAIL(ctx, FX_ENOMEM, "eig_result");
    }
    r->n = K->nrow;
    r->nev = lz.nconv;
    r->lambda = lz.lambda;
    r->X = lz.X;
    r->residual = fx_malloc(ctx, r->nev ? r->nev : 1, sizeof *r->residual);
    r->sigma = sigma;
    r->sturm_count = -1;
    r->sturm_shift = NAN;
    r->sturm_expected = -1;
    r->block = lo.block < K->nrow ? lo.block : K->nrow;
    r->nsolve = lz.nsolve;
    r->nrestart = lz.nrestart;
    r->basis_max = lz.basis_max;
    r->factor_flops = fx_chol_flops(F);
    r->factor_nnz = fx_chol_nnz(F);
    if (!r->residual) rc = fx_ctx_code(ctx);
    eig_products pr = {NULL, NULL};
    if (!rc && lz.exhausted) rc = purify(M, F, r, ctx);
    if (!rc) rc = refine(K, M, r, &pr, ctx);
    if (!rc && o->nev && r->nev < o->nev)
        rc = FX_FAIL(ctx, FX_ENOCONV, "Lanczos: only %zu independent modes of %zu found "
                     "(the mass matrix has rank %zu or less?)", r->nev, o->nev, r->nev);
    if (!rc && lz.exhausted) {          /* keep the wanted ones of the space */
        size_t keep = r->nev;
        if (o->nev) {
            keep = o->nev < r->nev ? o->nev : r->nev;
        } else {
            keep = 0;
            while (keep < r->nev && r->lambda[keep] < lo.lambda_cut) keep++;
        }
        lz.lambda_next = keep < r->nev ? r->lambda[keep] : NAN;
        r->nev = keep;
    }
    if (!rc)
        rc = finish(K, M, r, o->rigid_tol, scale, lz.lambda_next, pr.KX ? &pr : NULL, ctx);
    free(pr.KX);
    free(pr.MX);
    fx_idx *perm = NULL;
    if (!rc && want_certify(o, r->factor_flops, r)) {
        /* MUMPS takes the factor's (METIS or AMD) order: no second ordering. */
        const fx_idx *p = fx_chol_perm(F);
        if (p && (perm = fx_malloc(ctx, r->n, sizeof *perm)))
            memcpy(perm, p, r->n * sizeof *perm);
        if (p && !perm) rc = fx_ctx_code(ctx);
        if (owned) fx_chol_destroy(owned, ctx);
        if (!rc) rc = certify(K, M, r, lz.lambda_next, scale, perm, NULL, NULL, NULL, ctx);
        if (!rc) gate_residuals(r, ctx);
    }
    free(perm);
    if (rc) {
        eig_result_destroy(&r);
        return rc;
    }
    *out = r;
    return FX_OK;
}

static void fill_defaults(const eig_opts *in, eig_opts *o)
{
    *o = *in;
    if (o->tol == 0) o->tol = 1e-10;
    if (o->rigid_tol == 0) o->rigid_tol = 1e-12;
    if (o->dense_below == 0) o->dense_below = EIG_DENSE_BELOW;
}

fx_code eig_solve(const cholmod_sparse *K, const cholmod_sparse *M, const eig_opts *opts,
                  eig_result **out, fx_idx *bad_eq, fx_ctx *ctx)
{
    if (bad_eq) *bad_eq = -1;
    fx_code rc = check_input(K, M, opts, ctx);
    if (rc) return rc;
    eig_opts o;
    fill_defaults(opts, &o);
    const double scale = diag_ratio_max(K, M);
    if (!(scale > 0))
        return FX_FAIL(ctx, FX_EINVAL, "eig_solve: the mass matrix has no positive "
                       "diagonal entry matched by a positive stiffness");
    if (K->nrow < o.dense_below) {
        rc = solve_dense(K, M, &o, scale, out, ctx);
        if (rc == FX_ESINGULAR && bad_eq) {
            /* The first column where K - sigma M (sigma just below zero) stops
             * being positive definite, for the caller's message. */
            cholmod_sparse *A = NULL;
            fx_chol *F = NULL;
            fx_ctx *tmp = fx_ctx_create();
            if (tmp && !eig__shifted(K, M, -o.rigid_tol * scale, &A, tmp) &&
                fx_chol_create(&F, A, "K - sigma M", bad_eq, tmp) != FX_ENOTSPD)
                *bad_eq = -1;
            fx_chol_destroy(&F, tmp);
            fx_sparse_free(&A, tmp);
            fx_ctx_destroy(&tmp);
            if (*bad_eq >= 0)
                rc = FX_PREFIX(ctx, FX_ESINGULAR, "the factor of K - sigma M first fails at "
                               "(0-based) equation %lld", (long long)*bad_eq);
        }
        if (rc != FX_ENOTSPD) return rc;
        fx_ctx_clear(ctx);                /* singular M: the sparse path copes */
    }
    /* A slightly negative automatic shift makes K - sigma M definite for a
     * free-free model yet leaves the low spectrum well separated.  If
     * round-off still defeats it, one retry with a larger shift. */
    const int automatic = !isfinite(o.sigma);
    double sigma = automatic ? -1e-9 * scale : o.sigma;
    cholmod_sparse *A = NULL;
    fx_chol *F = NULL;
    fx_idx col = -1;
    for (int attempt = 0;; attempt++) {
        const double t0 = fx_wtime();
        if ((rc = eig__shifted(K, M, sigma, &A, ctx))) goto done;
        fx_timing_add(ctx, "shift", fx_wtime() - t0);
        rc = fx_chol_create(&F, A, "K - sigma M", &col, ctx);
        fx_sparse_free(&A, ctx);
        if (rc != FX_ENOTSPD) break;
        fx_ctx_clear(ctx);
        if (!automatic || attempt == 1) {
            if (bad_eq) *bad_eq = col;
            rc = FX_FAIL(ctx, FX_ESINGULAR, "K - sigma M (sigma = %.6g) is singular or "
                         "indefinite at (0-based) equation %lld: %s", sigma, (long long)col,
                         automatic ? "a DOF with neither stiffness nor mass, or a "
                         "mechanism without mass"
                         : "the shift must lie below the lowest eigenvalue");
            goto done;
        }
        sigma *= 1e3;
    }
    if (rc) goto done;
    rc = solve_sparse(K, M, F, &F, sigma, &o, scale, out, ctx);
done:
    fx_chol_destroy(&F, ctx);
    return rc;
}

double eig_auto_shift(const cholmod_sparse *K, const cholmod_sparse *M)
{
    return -1e-9 * diag_ratio_max(K, M);
}

fx_code eig_result_create(size_t n, size_t nev, eig_result **out, fx_ctx *ctx)
{
    return result_alloc(n, nev, out, ctx);
}

fx_code eig_result_finish(const cholmod_sparse *K, const cholmod_sparse *M,
                          const eig_opts *opts, eig_result *r, double lambda_next,
                          eig_count_fn count, void *cdata, const char *how, fx_ctx *ctx)
{
    fx_code rc = check_input(K, M, opts, ctx);
    if (rc) return rc;
    eig_opts o;
    fill_defaults(opts, &o);
    const double scale = diag_ratio_max(K, M);
    eig_products pr = {NULL, NULL};
    const size_t found = r->nev;
    rc = refine(K, M, r, &pr, ctx);
    if (!rc && o.nev && r->nev < o.nev)
        rc = FX_FAIL(ctx, FX_ENOCONV, "%s: only %zu independent modes of %zu found", how,
                     r->nev, o.nev);
    if (!rc && r->nev < found) lambda_next = NAN;
    if (!rc) rc = finish(K, M, r, o.rigid_tol, scale, lambda_next, pr.KX ? &pr : NULL, ctx);
    free(pr.KX);
    free(pr.MX);
    /* the engine's factorization is a parallel LDL' that counts as it goes */
    if (!rc && o.certify != 0) rc = certify(K, M, r, lambda_next, scale, NULL, count, cdata,
                                            how, ctx);
    else if (!rc) r->certification = "skipped (--no-certify)";
    if (!rc) gate_residuals(r, ctx);
    return rc;
}

fx_code eig_solve_factored(const cholmod_sparse *K, const cholmod_sparse *M,
                           fx_chol *Kfactor, const eig_opts *opts, eig_result **out,
                           fx_ctx *ctx)
{
    fx_code rc = check_input(K, M, opts, ctx);
    if (rc) return rc;
    if (!Kfactor || (size_t)fx_chol_n(Kfactor) != K->nrow)
        return FX_FAIL(ctx, FX_EINVAL, "eig_solve_factored: the factor does not match "
                       "K (%zu equations)", K->nrow);
    eig_opts o;
    fill_defaults(opts, &o);
    const double scale = diag_ratio_max(K, M);
    return solve_sparse(K, M, Kfactor, NULL, 0.0, &o, scale, out, ctx);
}

double eig_freq_hz(double lambda)
{
    return copysign(sqrt(fabs(lambda)), lambda) / (2 * M_PI);
}

fx_code eig_result_write_csv(const eig_result *r, const char *path, fx_ctx *ctx)
{
    fx_ofile *f = NULL;
    fx_code rc = fx_ofile_open(&f, path, ctx);
    if (rc) return rc;
    FILE *fp = fx_ofile_stream(f);
    fprintf(fp, "mode,frequency_hz,eigenvalue,residual,rigid\n");
    for (size_t k = 0; k < r->nev; k++)   /* ascending: the rigid ones come first */
        fprintf(fp, "%zu,%.12g,%.17g,%.3e,%d\n", k + 1, eig_freq_hz(r->lambda[k]),
                r->lambda[k], r->residual[k], k < r->nrigid);
    return fx_ofile_commit(&f, ctx);
}
