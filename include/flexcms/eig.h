/* src/eig: the sparse generalized symmetric eigensolver K x = lambda M x.
 *
 * Shift-invert about sigma over one CHOLMOD factorization of K - sigma M,
 * certified by a Sturm count; small problems go to dense LAPACK. */
#ifndef FLEXCMS_EIG_H
#define FLEXCMS_EIG_H

#include "flexcms/sparse.h"

typedef struct eig_opts {
    size_t nev;           /* lowest nev modes (0: use fmax_hz)                 */
    double fmax_hz;       /* or every mode below this frequency (0: unused)    */
    double sigma;         /* shift; NAN: chosen automatically (negative for
                             free-free models so K - sigma M is definite)     */
    size_t dense_below;   /* use dense LAPACK when n < this (0: default)       */
    double tol;           /* relative residual target (0: default 1e-10)       */
} eig_opts;

typedef struct eig_result {
    size_t n;             /* problem size                                      */
    size_t nev;           /* modes returned                                    */
    double *lambda;       /* nev eigenvalues, ascending (rad^2/s^2)            */
    double *X;            /* n x nev mass-normalized modes, column-major       */
    double *residual;     /* ||K x - lambda M x|| / ||K x|| per mode           */
    size_t nrigid;        /* modes whose frequency is zero to tolerance        */
    long sturm_count;     /* eigenvalues below the certification shift, -1: not
                             certified                                         */
    int certified;        /* 1: Sturm count confirms none below the highest
                             reported was missed                               */
} eig_result;

void eig_opts_default(eig_opts *o);

/* Solves K x = lambda M x (both upper-stored symmetric, M positive
 * semi-definite).  A singular K - sigma M is reported as FX_ESINGULAR with
 * the failing equation in the message; *bad_eq (may be NULL) receives it so
 * the caller can name the node and component. */
FX_NODISCARD fx_code eig_solve(const cholmod_sparse *K, const cholmod_sparse *M,
                               const eig_opts *opts, eig_result **out,
                               fx_idx *bad_eq, fx_ctx *ctx);

/* The same with a factorization of K that the caller already holds (sigma
 * = 0; K positive definite), as the Craig-Bampton reduction does for K_ii. */
FX_NODISCARD fx_code eig_solve_factored(const cholmod_sparse *K, const cholmod_sparse *M,
                                        fx_chol *Kfactor, const eig_opts *opts,
                                        eig_result **out, fx_ctx *ctx);

void eig_result_destroy(eig_result **r);

#endif
