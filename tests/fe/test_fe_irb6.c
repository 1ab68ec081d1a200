/* The seed 002 IRb6 upper-arm box (600 mm, 100 x 140 mm, 5 mm aluminium
 * walls, clamped-free) with S8 shells on 12960 DOF, solved with eig_solve:
 * the first bending frequencies against CalculiX's 290 / 378 Hz
 * (docs/theory.md section 6, 50k DOF) within 1%, and below the Timoshenko-beam 298 / 382 Hz
 * and the seed's Euler-Bernoulli 321 / 417 Hz (shear and shear lag). */
#include "fe_test_mesh.h"
#include "fe_test_util.h"
#include "flexcms/eig.h"

int main(void)
{
    fx_ctx *ctx = fx_ctx_create();
    const fe_material alu = {"alu", 7e10, 0.33, 2700};
    fe_model *m = fet_box_model(0.6, 0.095, 0.135, 0.005, 30, 5, 7, 1, &alu, ctx);
    EXPECT(m != NULL);
    fe_system *s = NULL;
    eig_result *r = NULL;
    if (m) fet_clamp_x0(m, ctx);
    if (m) EXPECT_OK(ctx, fe_assemble(m, NULL, &s, ctx));
    if (s) {
        eig_opts o;
        eig_opts_default(&o);
        o.nev = 4;
        EXPECT_OK(ctx, eig_solve(fe_system_K(s), fe_system_M(s), &o, &r, NULL, ctx));
    }
    if (r) {
        const double f1 = sqrt(r->lambda[0]) / (2 * M_PI), f2 = sqrt(r->lambda[1]) / (2 * M_PI);
        fprintf(stderr, "IRb6 box, S8, %zu DOF: %.1f Hz, %.1f Hz (CalculiX 290, 378)\n",
                fe_system_ndof(s), f1, f2);
        EXPECT_NEAR(f1, 290, 0.01, 0);
        EXPECT_NEAR(f2, 378, 0.01, 0);
        EXPECT(f1 < 298 && f2 < 382);
        EXPECT(r->certified);
    }
    eig_result_destroy(&r);
    fe_system_destroy(&s, ctx);
    fe_model_destroy(&m);
    fx_ctx_destroy(&ctx);
    return fx_test_done("test_fe_irb6");
}
