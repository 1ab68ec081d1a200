/* Fixed-interface modes, until src/eig provides eig_solve_factored: only
 * the Guyan reduction (no modes) is available in this build. */
#include "red_impl.h"

fx_code red__interior_modes(const cholmod_sparse *Kii, const cholmod_sparse *Mii,
                            fx_chol *F, const red_opts *opts, size_t *nm, double **lambda,
                            double **Phi, fx_ctx *ctx)
{
    (void)Kii, (void)Mii, (void)F, (void)nm, (void)lambda, (void)Phi;
    return FX_FAIL(ctx, FX_EUNSUP, "fixed-interface modes (-n %zu, fmax %g Hz) need the "
                   "sparse eigensolver, which this build does not have yet; use -n 0 "
                   "(Guyan reduction)", opts->nmodes, opts->fmax_hz);
}
