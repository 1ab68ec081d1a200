/* A shell link (S4 plate strip, 6 DOF per node) whose end edges are tied by
 * RBE2 to joint centre nodes, reduced on those two nodes (12 DOFs).  The
 * translational mass of the plate [0,L] x [0,W] at z = 0 (density rho,
 * thickness t, m = rho t L W): centre (L/2, W/2, 0); about the corner
 * J_xx = m (W^2/3 + t^2/12), J_yy = m (L^2/3 + t^2/12) (the t^2 terms are the
 * shell's rotary inertia rho t^3/12 per area), J_xy = -m L W / 4, and
 * J_zz = m (L^2 + W^2) / 3 plus rho t^3 L W / 12: src/fe gives the drilling
 * rotation the same rotary inertia (physically absent, 1e-5 relative here).
 * The checks compare M_cb with the full M for all of J. */
#include <stdlib.h>

#include "flexcms/reduce.h"
#include "fx_test.h"
#include "red_checks.h"
#include "red_models.h"

enum { NX = 24, NY = 4 };

static long nid(int i, int j) { return strip_id(NX, i, j); }

int main(void)
{
    fx_ctx *ctx = fx_ctx_create();
    fx_ctx_set_verbosity(ctx, FX_LOG_ERROR);
    const double L = 0.6, W = 0.1, t = 0.004, rho = 2700;
    fe_model *m = s4_strip(NX, NY, L, W, t, rho, ctx);
    long ea[NY + 1], eb[NY + 1];
    for (int j = 0; j <= NY; j++) {
        ea[j] = nid(0, j);
        eb[j] = nid(NX, j);
    }
    EXPECT_OK(ctx, fe_model_add_nset(m, "EDGE_A", ea, NY + 1, ctx));
    EXPECT_OK(ctx, fe_model_add_nset(m, "EDGE_B", eb, NY + 1, ctx));
    long ja = 0, jb = 0;
    EXPECT_OK(ctx, red_add_joint_node(m, "JA", "EDGE_A", 0, &ja, ctx));
    EXPECT_OK(ctx, red_add_joint_node(m, "JB", "EDGE_B", 0, &jb, ctx));
    fe_assemble_opts ao = {.mass = FE_MASS_CONSISTENT};
    fe_system *sys = NULL;
    EXPECT_OK(ctx, fe_assemble(m, &ao, &sys, ctx));
    if (!sys) return fx_test_done("red_shell");
    const char *spec[] = {"JA,JB"};
    red_cb *cb = cb_on(sys, spec, 1, 12, ctx);
    if (!cb) return fx_test_done("red_shell");
    const red_body *b = red_cb_body(cb);
    check_plate_inertia(b, rho * t * L * W, L, W, t);
    EXPECT(b->check_rigid_residual < 1e-10);
    EXPECT(b->check_rigid_repro < 1e-8);
    EXPECT(b->check_mass_rel < 1e-12);
    /* The centre and inertia of M_cb rest on the interface rigid vectors,
     * which reproduce rigid motion to check_rigid_repro (3e-11 here, from
     * the drilling-penalized shell's conditioning): 1e-10. */
    EXPECT(b->check_com_rel < 1e-10);
    EXPECT(b->check_inertia_rel < 1e-10);
    check_field_rigid(b, 3);
    red_cb_destroy(&cb, ctx);
    fe_system_destroy(&sys, ctx);
    fe_model_destroy(&m);
    fx_ctx_destroy(&ctx);
    return fx_test_done("red_shell");
}
