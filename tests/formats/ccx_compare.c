/* flexcms's assembly of a deck against the K and M that CalculiX wrote for
 * it (*FREQUENCY, SOLVER=MATRIXSTORAGE: JOB.sti, JOB.mas, JOB.dof):
 * entries through the DOF maps, total mass, and the lowest eigenvalues of
 * both pairs by a dense LAPACK solve (dsygvd).
 * With OUTDIR, the imported system is also written there as Matrix Market
 * (for flexcms modes).
 * Usage: ccx_compare DECK.inp JOB.sti NEV [OUTDIR]
 * Prints "key value..." lines for tests/formats/py/ccx_check.py. */
#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "flexcms/fe.h"
#include "fx_test.h"

static double *eigenvalues(const fe_system *s, fx_ctx *ctx)
{
    const size_t n = fe_system_ndof(s);
    double *K = NULL, *M = NULL, *w = malloc(n * sizeof *w);
    if (!w || fx_sparse_to_dense(fe_system_K(s), &K, ctx) ||
        fx_sparse_to_dense(fe_system_M(s), &M, ctx) ||
        LAPACKE_dsygvd(LAPACK_COL_MAJOR, 1, 'N', 'U', (lapack_int)n, K, (lapack_int)n, M,
                       (lapack_int)n, w) != 0) {
        free(w);
        w = NULL;
    }
    free(K);
    free(M);
    return w;
}

static double total_mass(const fe_system *s, fx_ctx *ctx)
{
    const size_t n = fe_system_ndof(s);
    double *t = calloc(2 * n, sizeof *t), m = 0;
    for (size_t k = 0; k < n; k++) t[k] = fe_system_dof_comp(s, k) == FE_UX;
    if (fx_sparse_mult(fe_system_M(s), 0, 1.0, t, n, 0.0, t + n, n, 1, ctx)) m = NAN;
    for (size_t k = 0; k < n; k++) m += t[k] * t[n + k];
    free(t);
    return m;
}

int main(int argc, char **argv)
{
    if (argc != 4 && argc != 5) return 2;
    const int nev = atoi(argv[3]);
    fx_ctx *ctx = fx_ctx_create();
    fx_ctx_set_verbosity(ctx, FX_LOG_ERROR);
    fe_model *m = NULL;
    fe_system *a = NULL, *b = NULL;
    double *wa = NULL, *wb = NULL;
    int status = 1;
    fe_assemble_opts ao = {.mass = FE_MASS_CONSISTENT};
    if (fe_model_read(argv[1], NULL, &m, ctx) || fe_assemble(m, &ao, &a, ctx) ||
        fe_system_read_matrices(argv[2], NULL, NULL, NULL, &b, ctx))
        goto done;
    if (argc == 5 && fe_system_write_mtx(b, argv[4], "CalculiX matrices", ctx)) goto done;
    const size_t n = fe_system_ndof(a);
    printf("dofs %zu %zu\n", n, fe_system_ndof(b));
    /* Entry by entry where the DOF maps agree (C3D8I adds internal DOFs). */
    int same = n == fe_system_ndof(b);
    for (size_t i = 0; same && i < n; i++)
        same = fe_system_find_dof(b, fe_system_dof_node(a, i), fe_system_dof_comp(a, i)) >= 0;
    if (same) {
        double err[2] = {0, 0}, big[2];
        for (int w = 0; w < 2; w++) {
            const cholmod_sparse *A = w ? fe_system_M(a) : fe_system_K(a);
            const cholmod_sparse *B = w ? fe_system_M(b) : fe_system_K(b);
            big[w] = fx_sparse_maxabs(A);
            for (size_t i = 0; i < n; i++) {
                fx_idx bi = fe_system_find_dof(b, fe_system_dof_node(a, i), fe_system_dof_comp(a, i));
                for (size_t j = i; j < n; j++) {
                    fx_idx bj = fe_system_find_dof(b, fe_system_dof_node(a, j),
                                                   fe_system_dof_comp(a, j));
                    err[w] = fmax(err[w], fabs(fx_sparse_get(A, (fx_idx)i, (fx_idx)j) -
                                               fx_sparse_get(B, bi, bj)));
                }
            }
        }
        printf("matrix_diff %.3e %.3e\n", err[0] / big[0], err[1] / big[1]);
    } else {
        printf("matrix_diff none\n");
    }
    printf("mass %.17g %.17g\n", total_mass(a, ctx), total_mass(b, ctx));
    if (!(wa = eigenvalues(a, ctx))) {
        fprintf(stderr, "ccx_compare: dense eigensolve of flexcms's K, M failed\n");
        goto done;
    }
    printf("flexcms");
    for (int k = 0; k < nev; k++) printf(" %.17g", wa[k]);
    printf("\n");
    /* ccx's C3D8I adds internal DOFs without mass: no dense solve there. */
    if (same) {
        if (!(wb = eigenvalues(b, ctx))) {
            fprintf(stderr, "ccx_compare: dense eigensolve of ccx's K, M failed\n");
            goto done;
        }
        printf("ccx_matrices");
        for (int k = 0; k < nev; k++) printf(" %.17g", wb[k]);
        printf("\n");
    }
    status = 0;
done:
    if (status) fx_test_report(ctx, "ccx_compare");
    free(wa);
    free(wb);
    fe_system_destroy(&a, ctx);
    fe_system_destroy(&b, ctx);
    fe_model_destroy(&m);
    fx_ctx_destroy(&ctx);
    return status;
}
