/* Nodal fields of DOF-space vectors (fe_system_nodal_field), with and
 * without dependent DOFs, checked by hand: a rigid link moves node 2 with
 * node 3 as u2 = u3 + theta3 x (x2 - x3), theta2 = theta3. */
#include <stdlib.h>

#include "flexcms/fe.h"
#include "fx_test.h"

static void test_truss(fx_ctx *ctx)
{
    fe_model *m = NULL;
    fe_system *s = NULL;
    fe_assemble_opts ao = {.mass = FE_MASS_CONSISTENT};
    EXPECT_OK(ctx, fe_model_read(DATA_DIR "/truss2d.inp", NULL, &m, ctx));
    if (m) EXPECT_OK(ctx, fe_assemble(m, &ao, &s, ctx));
    if (!s) {
        fe_model_destroy(&m);
        return;
    }
    const size_t n = fe_system_ndof(s), nn = fe_model_nnodes(m);
    double *u = malloc(n * sizeof *u), *f = malloc(3 * nn * sizeof *f);
    for (size_t k = 0; k < n; k++)
        u[k] = 100.0 * (double)fe_system_dof_node(s, k) + fe_system_dof_comp(s, k);
    EXPECT_OK(ctx, fe_system_nodal_field(s, u, FE_UX, f, ctx));
    /* Node 1 is pinned (1, 2), node 3 on a roller (2); z is not a DOF. */
    for (size_t i = 0; i < nn; i++) {
        const long id = fe_model_node_id(m, i);
        const int fixed1 = id == 1, fixed2 = id == 1 || id == 3;
        EXPECT(f[3 * i] == (fixed1 ? 0 : 100.0 * (double)id + 1));
        EXPECT(f[3 * i + 1] == (fixed2 ? 0 : 100.0 * (double)id + 2));
        EXPECT(f[3 * i + 2] == 0);
    }
    EXPECT(fe_system_nodal_field(s, u, FE_UY, f, ctx) == FX_EINVAL);
    fx_ctx_clear(ctx);
    free(u);
    free(f);
    fe_system_destroy(&s, ctx);
    fe_model_destroy(&m);
}

static void test_rigid_link(fx_ctx *ctx)
{
    fe_model *m = NULL;
    fe_system *s = NULL;
    fe_assemble_opts ao = {.mass = FE_MASS_CONSISTENT};
    EXPECT_OK(ctx, fe_model_read(DATA_DIR "/beam_rbe2.inp", NULL, &m, ctx));
    if (m) EXPECT_OK(ctx, fe_assemble(m, &ao, &s, ctx));
    if (!s) {
        fe_model_destroy(&m);
        return;
    }
    EXPECT(fe_system_T(s) != NULL);
    EXPECT(fe_system_find_dof(s, 2, FE_UX) < 0);          /* dependent */
    const size_t n = fe_system_ndof(s), nn = fe_model_nnodes(m);
    double *u = calloc(n, sizeof *u), *t = malloc(3 * nn * sizeof *t),
           *r = malloc(3 * nn * sizeof *r);
    /* Node 3: u = (1, 2, 3) mm, theta = (0.1, 0.2, 0.3) mrad. */
    const double u3[3] = {1e-3, 2e-3, 3e-3}, th[3] = {1e-4, 2e-4, 3e-4};
    for (int c = 0; c < 3; c++) {
        u[fe_system_find_dof(s, 3, FE_UX + c)] = u3[c];
        u[fe_system_find_dof(s, 3, FE_RX + c)] = th[c];
    }
    EXPECT_OK(ctx, fe_system_nodal_field(s, u, FE_UX, t, ctx));
    EXPECT_OK(ctx, fe_system_nodal_field(s, u, FE_RX, r, ctx));
    const size_t i3 = (size_t)fe_model_node_index(m, 3), i2 = (size_t)fe_model_node_index(m, 2);
    const double d[3] = {0, -0.5, 0};                       /* x2 - x3 */
    const double want[3] = {u3[0] + th[1] * d[2] - th[2] * d[1],
                            u3[1] + th[2] * d[0] - th[0] * d[2],
                            u3[2] + th[0] * d[1] - th[1] * d[0]};
    for (int c = 0; c < 3; c++) {
        EXPECT_NEAR(t[3 * i2 + c], want[c], 1e-14, 1e-18);
        EXPECT_NEAR(r[3 * i2 + c], th[c], 1e-14, 0);
        EXPECT_NEAR(t[3 * i3 + c], u3[c], 0, 0);
    }
    /* The clamped node stays at rest. */
    const size_t i1 = (size_t)fe_model_node_index(m, 1);
    EXPECT(t[3 * i1] == 0 && r[3 * i1 + 2] == 0);
    free(u);
    free(t);
    free(r);
    fe_system_destroy(&s, ctx);
    fe_model_destroy(&m);
}

int main(void)
{
    fx_ctx *ctx = fx_ctx_create();
    fx_ctx_set_verbosity(ctx, FX_LOG_ERROR);
    test_truss(ctx);
    test_rigid_link(ctx);
    fx_ctx_destroy(&ctx);
    return fx_test_done("formats_vtu");
}
