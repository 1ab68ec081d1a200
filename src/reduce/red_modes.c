/* Fixed-interface modes: the eigensolver over the factor of K_ii that the
 * constraint modes used (sigma = 0). */
#include <stdlib.h>
#include <string.h>

#include "flexcms/eig.h"
#include "red_impl.h"

fx_code red__interior_modes(const cholmod_sparse *Kii, const cholmod_sparse *Mii,
                            fx_chol *F, const red_opts *opts, size_t *nm, double **lambda,
                            double **Phi, fx_ctx *ctx)
{
    const size_t ni = Kii->nrow;
    if (opts->nmodes > ni)
        return FX_FAIL(ctx, FX_EINVAL, "%zu fixed-interface modes asked for, but the "
                       "interior has only %zu DOFs", opts->nmodes, ni);
    eig_opts eo;
    eig_opts_default(&eo);
    eo.nev = opts->nmodes;
    eo.fmax_hz = opts->nmodes ? 0 : opts->fmax_hz;
    eig_result *r = NULL;
    fx_code rc = eig_solve_factored(Kii, Mii, F, &eo, &r, ctx);
    if (rc) return rc;
    double *lam = fx_malloc(ctx, r->nev ? r->nev : 1, sizeof *lam);
    double *X = fx_malloc(ctx, ni * (r->nev ? r->nev : 1), sizeof *X);
    if (!lam || !X) {
        free(lam);
        free(X);
        eig_result_destroy(&r);
        return fx_ctx_code(ctx);
    }
    memcpy(lam, r->lambda, r->nev * sizeof *lam);
    memcpy(X, r->X, ni * r->nev * sizeof *X);
    *nm = r->nev;
    *lambda = lam;
    *Phi = X;
    eig_result_destroy(&r);
    return FX_OK;
}
