/* Preload and prestress (fe_prestress.c): fe_assemble of a model with a
 * preload gives K + K_sigma of the static solution.
 * - taut beam: a pinned-pinned planar Euler-Bernoulli beam under axial
 *   tension T (a nodal force at its roller end, or the same stretch as a
 *   prescribed displacement EA d / L = T): w_n^2 = ((n pi/L)^4 EI + (n pi /
 *   L)^2 T) / (rho A), 40 B23, the lowest three to 2e-5 (measured 2.2e-8,
 *   4.0e-7, 2.1e-6: discretisation); the tension raises them 9.22%, 2.38%,
 *   1.07% over the unloaded beam; force and stretch agree to 1e-10;
 * - a vertical truss bar hanging under gravity: tip displacement
 *   rho g L^2 / (2 E), and a radial bar spinning about its root
 *   (centrifugal): rho omega^2 L^3 / (3 E); linear elements with
 *   consistent loads are exact at the nodes in 1D (1e-12);
 * - a singular preload (a roller end without the axial support) names the
 *   node and DOF. */
#include <string.h>

#include "fe_test_util.h"

enum { NE = 40 };

static const double L = 2, E = 2.1e11, A = 1e-3, I = 2e-7, RHO = 7800;

/* A line of ne elements of type t from the origin along d. */
static fe_model *line(int dim, fe_elem_type t, int ne, const double d[3], fx_ctx *ctx)
{
    fe_model *m = NULL;
    EXPECT_OK(ctx, fe_model_create(&m, dim, ctx));
    fe_material mat = {"steel", E, 0.3, RHO};
    int im, is;
    EXPECT_OK(ctx, fe_model_add_material(m, &mat, &im, ctx));
    fe_section sec = {.name = "c", .kind = t == FE_TRUSS2 ? FE_SEC_TRUSS : FE_SEC_BEAM,
                      .material = im, .area = A, .Iz = I, .Iy = I, .J = 2 * I};
    EXPECT_OK(ctx, fe_model_add_section(m, &sec, &is, ctx));
    for (int k = 0; k <= ne; k++)
        EXPECT_OK(ctx, fe_model_add_node(m, k + 1, L * k / ne * d[0], L * k / ne * d[1],
                                         L * k / ne * d[2], ctx));
    for (int k = 1; k <= ne; k++) {
        const long nodes[2] = {k, k + 1};
        EXPECT_OK(ctx, fe_model_add_element(m, k, t, nodes, is, ctx));
    }
    return m;
}

/* The lowest three frequencies [rad/s] of the pinned-pinned beam along x
 * under tension T: by a nodal force (how 0), a prescribed stretch (1), or
 * none (2). */
static void taut(int how, double T, double *w3, fx_ctx *ctx)
{
    fe_model *m = line(2, FE_BEAM2, NE, (double[3]){1, 0, 0}, ctx);
    EXPECT_OK(ctx, fe_model_add_spc(m, 1, FE_DOF_BIT(FE_UX) | FE_DOF_BIT(FE_UY), ctx));
    EXPECT_OK(ctx, fe_model_add_spc(m, NE + 1, FE_DOF_BIT(FE_UY) |
                                    (how == 1 ? FE_DOF_BIT(FE_UX) : 0), ctx));
    if (how == 0) EXPECT_OK(ctx, fe_model_add_nodal_load(m, NE + 1, FE_UX, T, ctx));
    if (how == 1) EXPECT_OK(ctx, fe_model_add_prescribed(m, NE + 1, FE_UX, T * L / (E * A),
                                                         ctx));
    EXPECT(fe_model_has_preload(m) == (how != 2));
    fe_system *s = NULL;
    EXPECT_OK(ctx, fe_assemble(m, NULL, &s, ctx));
    double umax = -1;
    if (s) {
        EXPECT(fe_system_prestressed(s, &umax) == (how != 2));
        EXPECT_NEAR(umax, how == 2 ? 0 : T * L / (E * A), 1e-12, 0);
        double *w = fet_eigenvalues(s, ctx);
        EXPECT(w != NULL);
        for (int k = 0; k < 3; k++) w3[k] = w ? sqrt(w[k]) : NAN;
        free(w);
    }
    fe_system_destroy(&s, ctx);
    fe_model_destroy(&m);
}

static void test_taut_beam(fx_ctx *ctx)
{
    const double T = 2e4;
    double w[3][3];
    for (int how = 0; how < 3; how++) taut(how, T, w[how], ctx);
    for (int k = 0; k < 3; k++) {
        const double b = (k + 1) * M_PI / L;
        const double want = sqrt((b * b * b * b * E * I + b * b * T) / (RHO * A));
        const double free0 = sqrt(b * b * b * b * E * I / (RHO * A));
        printf("taut beam mode %d: %.9g (force) %.9g (stretch) rad/s, closed form %.9g "
               "(%.1e), unloaded %.9g (+%.2f%%)\n", k + 1, w[0][k], w[1][k], want,
               w[0][k] / want - 1, w[2][k], 100 * (want / free0 - 1));
        EXPECT_NEAR(w[0][k], want, 2e-5, 0);
        EXPECT_NEAR(w[1][k], w[0][k], 1e-10, 0);
        EXPECT_NEAR(w[2][k], free0, 2e-5, 0);
    }
}

/* Tip displacement of a bar along d under body load b (GRAV along d, or
 * CENTRIF about an axis through the root normal to d). */
static double bar_tip(fe_body_load_kind b, double value, fx_ctx *ctx)
{
    const double d[3] = {0, 0, -1};
    fe_model *m = line(3, FE_TRUSS2, 8, d, ctx);
    EXPECT_OK(ctx, fe_model_add_spc(m, 1, FE_DOFS_TRANS, ctx));
    for (int k = 2; k <= 9; k++)     /* only the axial motion is free */
        EXPECT_OK(ctx, fe_model_add_spc(m, k, FE_DOF_BIT(FE_UX) | FE_DOF_BIT(FE_UY), ctx));
    const double origin[3] = {0, 0, 0}, axis[3] = {0, 1, 0};
    EXPECT_OK(ctx, fe_model_add_body_load(m, b, NULL, value, origin,
                                          b == FE_BODY_GRAV ? d : axis, ctx));
    fe_system *s = NULL;
    EXPECT_OK(ctx, fe_assemble(m, NULL, &s, ctx));
    double umax = NAN;
    if (s) fe_system_prestressed(s, &umax);
    fe_system_destroy(&s, ctx);
    fe_model_destroy(&m);
    return umax;
}

static void test_body_loads(fx_ctx *ctx)
{
    const double g = 9.81, w2 = 400 * 400;
    const double ug = bar_tip(FE_BODY_GRAV, g, ctx), uc = bar_tip(FE_BODY_CENTRIF, w2, ctx);
    printf("hanging bar: tip %.12g m, rho g L^2/2E %.12g; spinning bar: tip %.12g m, "
           "rho w^2 L^3/3E %.12g\n", ug, RHO * g * L * L / (2 * E), uc,
           RHO * w2 * L * L * L / (3 * E));
    EXPECT_NEAR(ug, RHO * g * L * L / (2 * E), 1e-12, 0);
    EXPECT_NEAR(uc, RHO * w2 * L * L * L / (3 * E), 1e-12, 0);
}

static void test_singular(fx_ctx *ctx)
{
    fe_model *m = line(2, FE_BEAM2, 4, (double[3]){1, 0, 0}, ctx);
    EXPECT_OK(ctx, fe_model_add_spc(m, 1, FE_DOF_BIT(FE_UY), ctx));
    EXPECT_OK(ctx, fe_model_add_spc(m, 5, FE_DOF_BIT(FE_UY), ctx));
    EXPECT_OK(ctx, fe_model_add_nodal_load(m, 5, FE_UX, 1e3, ctx));
    fe_system *s = NULL;
    EXPECT(fe_assemble(m, NULL, &s, ctx) == FX_ENOTSPD);
    EXPECT(s == NULL);
    const char *msg = fx_ctx_status(ctx)->msg;
    printf("singular preload: %s\n", msg);
    EXPECT(strstr(msg, "preload") && strstr(msg, "UX"));
    fx_ctx_clear(ctx);
    fe_model_destroy(&m);
}

int main(void)
{
    fx_ctx *ctx = fx_ctx_create();
    test_taut_beam(ctx);
    test_body_loads(ctx);
    test_singular(ctx);
    fx_ctx_destroy(&ctx);
    return fx_test_done("fe_prestress");
}
