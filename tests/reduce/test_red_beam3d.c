/* Inertia invariants of a reduced 3D frame assembled by src/fe: a skew
 * Euler-Bernoulli beam with a point mass, free-free, reduced on both ends.
 * Closed forms: a slender rod x(s) = x0 + s e, 0 <= s <= L, has
 *   m = rho A L,  s = rho A L (x0 + L e / 2),
 *   J = rho A [L (|x0|^2 I - x0 x0') + L^2 (x0.e I - (x0 e' + e x0') / 2)
 *              + L^3 / 3 (I - e e')] + rho (Iy + Iz) L e e'
 * (the last term is the element's twist inertia); a point mass mp with
 * rotary inertia Ip at p adds mp, mp p and mp (|p|^2 I - p p') + Ip. */
#include <stdlib.h>

#include "flexcms/reduce.h"
#include "fx_test.h"
#include "red_checks.h"
#include "red_models.h"

int main(void)
{
    fx_ctx *ctx = fx_ctx_create();
    fx_ctx_set_verbosity(ctx, FX_LOG_ERROR);
    const int nel = 6;
    const double L = 1.3, x0[3] = {0.2, -0.1, 0.4}, d[3] = {1, 2, 2};   /* |d| = 3 */
    const double e[3] = {d[0] / 3, d[1] / 3, d[2] / 3};
    const double E = 7e10, rho = 2700, A = 3e-4, Iy = 2e-8, Iz = 5e-8, Jt = 6e-8;
    const double mp = 0.35, Ip[6] = {1e-3, 2e-3, 3e-3, 1e-4, 0, -2e-4};  /* xx yy zz xy xz yz */
    fe_model *m = NULL;
    EXPECT_OK(ctx, fe_model_create(&m, 3, ctx));
    fe_material mat = {.name = "al", .E = E, .nu = 0.33, .rho = rho};
    int imat = -1, isec = -1;
    EXPECT_OK(ctx, fe_model_add_material(m, &mat, &imat, ctx));
    fe_section sec = {.name = "rod", .kind = FE_SEC_BEAM, .material = imat, .area = A,
                      .Iy = Iy, .Iz = Iz, .J = Jt, .orient = {0, 0, 1}};
    EXPECT_OK(ctx, fe_model_add_section(m, &sec, &isec, ctx));
    for (int k = 0; k <= nel; k++) {
        const double s = L * k / nel;
        EXPECT_OK(ctx, fe_model_add_node(m, 10 + k, x0[0] + s * e[0], x0[1] + s * e[1],
                                         x0[2] + s * e[2], ctx));
    }
    for (int k = 0; k < nel; k++) {
        const long nodes[2] = {10 + k, 11 + k};
        EXPECT_OK(ctx, fe_model_add_element(m, 100 + k, FE_BEAM2, nodes, isec, ctx));
    }
    const long pm_node = 13, ends[2] = {10, 10 + nel};
    EXPECT_OK(ctx, fe_model_add_point_mass(m, pm_node, mp, Ip, ctx));
    EXPECT_OK(ctx, fe_model_add_nset(m, "JOINTS", ends, 2, ctx));
    fe_assemble_opts ao = {.mass = FE_MASS_CONSISTENT};
    fe_system *sys = NULL;
    EXPECT_OK(ctx, fe_assemble(m, &ao, &sys, ctx));
    if (!sys) return fx_test_done("red_beam3d");

    const char *spec[] = {"JOINTS"};
    red_cb *cb = cb_on(sys, spec, 1, 12, ctx);
    if (!cb) return fx_test_done("red_beam3d");
    const red_body *b = red_cb_body(cb);

    const double *p = NULL;
    for (size_t i = 0; i < fe_model_nnodes(m); i++)
        if (fe_model_node_id(m, i) == pm_node) p = fe_model_node_xyz(m, i);
    const double ml = rho * A * L;
    double J[9], xe = 0, r2 = 0, p2 = 0;
    for (int a = 0; a < 3; a++) {
        xe += x0[a] * e[a];
        r2 += x0[a] * x0[a];
        p2 += p[a] * p[a];
    }
    const double Ipm[9] = {Ip[0], Ip[3], Ip[4], Ip[3], Ip[1], Ip[5], Ip[4], Ip[5], Ip[2]};
    for (int a = 0; a < 3; a++)
        for (int c = 0; c < 3; c++) {
            const double I = a == c;
            J[a + 3 * c] = rho * A * (L * (r2 * I - x0[a] * x0[c]) +
                                      L * L * (xe * I - 0.5 * (x0[a] * e[c] + e[a] * x0[c])) +
                                      L * L * L / 3 * (I - e[a] * e[c])) +
                           rho * (Iy + Iz) * L * e[a] * e[c] +
                           mp * (p2 * I - p[a] * p[c]) + Ipm[a + 3 * c];
        }
    EXPECT_NEAR(b->mass, ml + mp, 1e-13, 0);
    for (int a = 0; a < 3; a++)
        EXPECT_NEAR(b->first_moment[a], ml * (x0[a] + 0.5 * L * e[a]) + mp * p[a], 1e-12,
                    1e-15);
    double jn = 0;
    for (int k = 0; k < 9; k++) jn = fmax(jn, fabs(J[k]));
    for (int k = 0; k < 9; k++) EXPECT_NEAR(b->inertia[k], J[k], 0, 1e-12 * jn);
    EXPECT(b->check_rigid_residual < 1e-10);
    EXPECT(b->check_rigid_repro < 1e-10);
    EXPECT(b->check_mass_rel < 1e-12);
    EXPECT(b->check_com_rel < 1e-12);
    EXPECT(b->check_inertia_rel < 1e-12);
    check_field_rigid(b, 3);

    /* With one end clamped (an SPC) the model is not free: the rigid-body
     * checks do not apply and are NaN. */
    red_cb_destroy(&cb, ctx);
    fe_system_destroy(&sys, ctx);
    EXPECT_OK(ctx, fe_model_add_spc(m, 10, FE_DOFS_ALL, ctx));
    EXPECT_OK(ctx, fe_assemble(m, &ao, &sys, ctx));
    const char *tip[] = {"16"};
    cb = cb_on(sys, tip, 1, 6, ctx);
    if (cb) {
        b = red_cb_body(cb);
        EXPECT(isnan(b->check_rigid_residual) && isnan(b->check_mass_rel));
    }
    red_cb_destroy(&cb, ctx);
    fe_system_destroy(&sys, ctx);
    fe_model_destroy(&m);
    fx_ctx_destroy(&ctx);
    return fx_test_done("red_beam3d");
}
