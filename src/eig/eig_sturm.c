/* Sturm count: the inertia of K - s M from a simplicial LDL' factorization.
 * By Sylvester's law of inertia the number of negative pivots d_jj equals
 * the number of eigenvalues of K x = lambda M x below s (M positive
 * semi-definite, K - s M nonsingular).  CHOLMOD's supernodal factorization
 * is LL' only, so this one is simplicial: same fill, same flops, a lower
 * flop rate (see docs/eigensolver.md for its cost on large models). */
#include <math.h>

#include "eig_impl.h"

fx_code eig_sturm_count(const cholmod_sparse *K, const cholmod_sparse *M, double s,
                        long *count, fx_ctx *ctx)
{
    if (!isfinite(s))
        return FX_FAIL(ctx, FX_EINVAL, "Sturm count: shift %g is not finite", s);
    cholmod_sparse *A = NULL;
    fx_code rc = fx_sparse_add(K, 1.0, M, -s, &A, ctx);
    if (rc) return rc;
    cholmod_common *cc = fx_cholmod(ctx);
    const int supernodal = cc->supernodal, final_ll = cc->final_ll;
    cc->supernodal = CHOLMOD_SIMPLICIAL;
    cc->final_ll = 0;
    const double t0 = fx_wtime();
    cholmod_factor *L = cholmod_l_analyze(A, cc);
    int ok = L && cholmod_l_factorize(A, L, cc);
    cc->supernodal = supernodal;
    cc->final_ll = final_ll;
    fx_timing_add(ctx, "sturm count", fx_wtime() - t0);
    if (!ok || cc->status < CHOLMOD_OK) {
        rc = fx_cholmod_fail(ctx, "Sturm count (LDL' of K - s M)");
        goto done;
    }
    if (L->is_super || L->is_ll) {
        rc = FX_FAIL(ctx, FX_EEXTERN, "Sturm count: CHOLMOD did not return a "
                     "simplicial LDL' factor");
        goto done;
    }
    const fx_idx *Lp = L->p, *perm = L->Perm;
    const double *Lx = L->x;
    if (cc->status == CHOLMOD_NOT_POSDEF && (size_t)L->minor < L->n) {
        const fx_idx col = perm ? perm[L->minor] : (fx_idx)L->minor;
        rc = FX_FAIL(ctx, FX_ESINGULAR, "Sturm count: K - s M (s = %.17g) has a zero "
                     "pivot at equation %lld: s is an eigenvalue or the model has "
                     "a DOF without stiffness and mass", s, (long long)col);
        goto done;
    }
    long neg = 0;
    for (size_t j = 0; j < L->n; j++)
        if (Lx[Lp[j]] < 0) neg++;
    *count = neg;
done:
    cholmod_l_free_factor(&L, cc);
    fx_sparse_free(&A, ctx);
    return rc;
}
