/* Internals of src/eig; never included outside it. */
#ifndef EIG_IMPL_H
#define EIG_IMPL_H

#include "flexcms/eig.h"

typedef struct eig__lanczos_opts {
    size_t nev;            /* the nev eigenvalues nearest above sigma, or (0) */
    double lambda_cut;     /* every eigenvalue below lambda_cut               */
    size_t block;          /* block size                                      */
    double tol;            /* ||Op y - theta y||_M <= tol |theta|             */
    size_t max_restart;
} eig__lanczos_opts;

typedef struct eig__lanczos_out {
    size_t nconv;          /* pairs returned                                  */
    double *lambda;        /* nconv, ascending                                */
    double *X;             /* n x nconv, M-orthonormal                        */
    double lambda_next;    /* smallest converged eigenvalue above the ones
                              returned (NAN: none converged)                  */
    int exhausted;         /* the Krylov space became invariant: X is an
                              M-orthonormal basis of it (lambda unset)      */
    size_t nsolve, nrestart, basis_max;
    size_t nwanted_conv;   /* on FX_ENOCONV: wanted pairs that had converged  */
    size_t nwanted;        /* on FX_ENOCONV: pairs wanted                     */
} eig__lanczos_out;

/* Block shift-invert Lanczos for K x = lambda M x with F the Cholesky factor
 * of K - sigma M, sigma below the wanted eigenvalues.  Full
 * reorthogonalization in the M inner product, thick restarts. */
FX_NODISCARD fx_code eig__lanczos(const cholmod_sparse *M, fx_chol *F, double sigma,
                                  const eig__lanczos_opts *o, eig__lanczos_out *out,
                                  fx_ctx *ctx);
void eig__lanczos_out_free(eig__lanczos_out *out);

/* K - s M (upper-stored); one pass over the values when K and M have the
 * same pattern. */
FX_NODISCARD fx_code eig__shifted(const cholmod_sparse *K, const cholmod_sparse *M,
                                  double s, cholmod_sparse **out, fx_ctx *ctx);

/* Sturm count with a choice of factorization; perm (may be NULL) is a
 * fill-reducing order for MUMPS (perm[k]: the k-th pivot's equation). */
enum { EIG_STURM_AUTO = 0, EIG_STURM_CHOLMOD = 1, EIG_STURM_MUMPS = 2 };
FX_NODISCARD fx_code eig__sturm_count(const cholmod_sparse *K, const cholmod_sparse *M,
                                      double s, const fx_idx *perm, int method,
                                      long *count, fx_ctx *ctx);

#endif
