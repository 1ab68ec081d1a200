/* A solid link (hex8 box) whose end faces are tied by RBE2 to joint centre
 * nodes, reduced on those two nodes (12 DOFs).  The element mass integrates
 * quadratic fields exactly, so the mass properties of the box
 * [0,a] x [0,b] x [0,c] (density rho, m = rho a b c) hold to round-off:
 * centre (a, b, c) / 2; about the corner J_xx = m (b^2 + c^2) / 3 (and
 * cyclic), J_xy = -m a b / 4 (and the other products).  The second run
 * ties an uneven ring (face A without one corner) whose joint node is its
 * node centroid, away from the ring's mass centroid: the dependent nodes'
 * position is not representable by the independent DOFs, and the first
 * moment and sx must still be the box's (they once were 5e-5 off). */
#include <stdlib.h>

#include "flexcms/reduce.h"
#include "fx_test.h"
#include "red_checks.h"
#include "red_models.h"

enum { NX = 8, NY = 2, NZ = 2 };

static void run(fx_ctx *ctx, int uneven)
{
    const double a = 0.4, bw = 0.06, c = 0.04, rho = 7800;
    fe_model *m = hex_bar(NX, NY, NZ, a, bw, c, rho, uneven, ctx);
    long ja = 0, jb = 0;
    EXPECT_OK(ctx, red_add_joint_node(m, "JA", "FACE_A", 0, &ja, ctx));
    EXPECT_OK(ctx, red_add_joint_node(m, "JB", "FACE_B", 0, &jb, ctx));
    fe_assemble_opts ao = {.mass = FE_MASS_CONSISTENT};
    fe_system *sys = NULL;
    EXPECT_OK(ctx, fe_assemble(m, &ao, &sys, ctx));
    if (!sys) return;
    const char *spec[] = {"JA", "JB"};
    red_cb *cb = cb_on(sys, spec, 2, 12, ctx);
    if (!cb) return;
    const red_body *b = red_cb_body(cb);
    const double L[3] = {a, bw, c};
    check_box_inertia(b, rho * a * bw * c, L);
    EXPECT_NEAR(b->ixyz[0], 0, 0, 1e-15);
    if (!uneven) EXPECT_NEAR(b->ixyz[4], bw / 2, 1e-14, 0);
    if (uneven) EXPECT(b->ixyz[1] > bw / 2 + 1e-3);
    EXPECT(b->check_rigid_residual < 1e-10);
    EXPECT(b->check_rigid_repro < 1e-9);
    EXPECT(b->check_mass_rel < 1e-12);
    EXPECT(b->check_com_rel < 1e-12);
    EXPECT(b->check_inertia_rel < 1e-12);

    /* Field mass data: solids have no rotary inertia, so S_xx + S_yy + S_zz
     * is M_cb. */
    EXPECT_EQ_INT(b->have_field_mass, 1);
    const size_t n = b->n;
    double dm = 0, mn = 0;
    for (size_t j = 0; j < n; j++)
        for (size_t i = 0; i < n; i++) {
            double s = 0;
            for (int a = 0; a < 3; a++) s += b->S[(size_t)(a + 3 * a) * n * n + i + j * n];
            dm = fmax(dm, fabs(s - b->M[i + j * n]));
            mn = fmax(mn, fabs(b->M[i + j * n]));
        }
    EXPECT_NEAR(dm / mn, 0, 0, 1e-12);
    check_field_rigid(b, 3);
    red_cb_destroy(&cb, ctx);
    fe_system_destroy(&sys, ctx);
    fe_model_destroy(&m);
}

int main(void)
{
    fx_ctx *ctx = fx_ctx_create();
    fx_ctx_set_verbosity(ctx, FX_LOG_ERROR);
    run(ctx, 0);
    run(ctx, 1);
    fx_ctx_destroy(&ctx);
    return fx_test_done("red_solid");
}
