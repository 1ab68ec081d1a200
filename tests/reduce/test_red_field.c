/* The field-mass data and M_cb of bodies with large interfaces against
 * the plain dense products with T = [I 0; Psi Phi] over every equation:
 * S_ab = T' (G_ab T) and M_cb = T' (M T).  The reduction takes the products
 * over the support of G_ab only and only the triangle of a symmetric result,
 * by column blocks of 256: the S4 strip with both end edges as interface
 * (2 x 41 nodes, 492 DOFs, 12 modes) has a block and a partial one, the hex bar
 * (translations only) unsymmetric supports of a third of the equations.
 * Agreement to 1e-12 of the largest entry (measured: about 1e-15). */
#include <math.h>
#include <stdlib.h>

#include "flexcms/dense.h"
#include "flexcms/reduce.h"
#include "flexcms/sparse.h"
#include "fx_test.h"
#include "red_models.h"

enum { SX = 6, SY = 40 };

/* R = T' (A T) by one sparse product and one gemm over all N equations. */
static void dense_congruence(const cholmod_sparse *A, const double *T, size_t N, size_t n,
                             double *R, fx_ctx *ctx)
{
    double *W = malloc(N * n * sizeof *W);
    EXPECT_OK(ctx, fx_sparse_mult(A, 0, 1.0, T, N, 0.0, W, N, n, ctx));
    fx_dense_gemm(1, 0, n, n, N, 1.0, T, N, W, N, 0.0, R, n);
    free(W);
}

static void check(fe_model *m, const char *const *spec, size_t nb, size_t nmodes,
                  fx_ctx *ctx)
{
    fe_assemble_opts ao = {.mass = FE_MASS_CONSISTENT};
    fe_system *sys = NULL;
    EXPECT_OK(ctx, fe_assemble(m, &ao, &sys, ctx));
    if (!sys) return;
    fx_idx *beq = NULL;
    size_t nsel = 0;
    red_cb *cb = NULL;
    red_opts o = {.nmodes = nmodes};
    EXPECT_OK(ctx, red_select_dofs(sys, spec, 2, "interface", &beq, &nsel, ctx));
    EXPECT_EQ_INT(nsel, nb);
    if (beq) EXPECT_OK(ctx, red_cb_create(&cb, sys, beq, nsel, &o, ctx));
    free(beq);
    if (!cb) {
        fe_system_destroy(&sys, ctx);
        return;
    }
    const red_body *b = red_cb_body(cb);
    const size_t N = fe_system_ndof(sys), n = b->n;
    EXPECT_EQ_INT(n, nb + nmodes);
    EXPECT_EQ_INT(b->have_field_mass, 1);
    double *I = calloc(n * n, sizeof *I), *T = malloc(N * n * sizeof *T);
    double *R = malloc(n * n * sizeof *R);
    for (size_t k = 0; k < n; k++) I[k + k * n] = 1;
    EXPECT_OK(ctx, red_cb_expand(cb, I, n, n, T, N, ctx));
    dense_congruence(fe_system_M(sys), T, N, n, R, ctx);
    EXPECT_NEAR(rel_diff(b->M, n, R, n, n), 0, 0, 1e-12);
    for (int a = 0; a < 3; a++)
        for (int c = 0; c < 3; c++) {
            cholmod_sparse *G = NULL;
            EXPECT_OK(ctx, fe_assemble_field_mass(sys, a, c, &G, ctx));
            if (!G) continue;
            dense_congruence(G, T, N, n, R, ctx);
            EXPECT_NEAR(rel_diff(b->S + (size_t)(a + 3 * c) * n * n, n, R, n, n), 0, 0, 1e-12);
            fx_sparse_free(&G, ctx);
        }
    free(I);
    free(T);
    free(R);
    red_cb_destroy(&cb, ctx);
    fe_system_destroy(&sys, ctx);
}

int main(void)
{
    fx_ctx *ctx = fx_ctx_create();
    fx_ctx_set_verbosity(ctx, FX_LOG_ERROR);
    /* S4 strip, both short edges (SY + 1 nodes each) as interface. */
    fe_model *m = s4_strip(SX, SY, 0.12, 0.4, 0.004, 2700, ctx);
    long ea[SY + 1], eb[SY + 1];
    for (int j = 0; j <= SY; j++) {
        ea[j] = strip_id(SX, 0, j);
        eb[j] = strip_id(SX, SX, j);
    }
    EXPECT_OK(ctx, fe_model_add_nset(m, "EDGE_A", ea, SY + 1, ctx));
    EXPECT_OK(ctx, fe_model_add_nset(m, "EDGE_B", eb, SY + 1, ctx));
    const char *edges[] = {"EDGE_A", "EDGE_B"};
    check(m, edges, 12 * (SY + 1), 12, ctx);
    fe_model_destroy(&m);
    /* Hex bar, both end faces (3 x 3 nodes, translations) as interface. */
    m = hex_bar(8, 2, 2, 0.4, 0.06, 0.04, 7800, 0, ctx);
    const char *faces[] = {"FACE_A", "FACE_B"};
    check(m, faces, 54, 8, ctx);
    fe_model_destroy(&m);
    fx_ctx_destroy(&ctx);
    return fx_test_done("red_field");
}
