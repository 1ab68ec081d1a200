/* Bad input is refused with a message naming the element (or node) and
 * what is wrong, and nothing is returned; a DOF without stiffness is named
 * by node and component. */
#include "fe_test_util.h"

enum { BAD_E, BAD_NU, BAD_RHO, BAD_AREA, BAD_IZ, BAD_SECTION, BAD_KIND, BAD_NODE,
       BAD_COINCIDENT, BAD_ORIENT, BAD_SHELL2D, BAD_OVERFLOW, BAD_RHO_TINY, NBAD };

/* A two-element 3D model (a truss 7 and a beam 8), broken in one way. */
static fe_model *broken_model(int what, fx_ctx *ctx)
{
    fe_model *m = NULL;
    if (fe_model_create(&m, what == BAD_SHELL2D ? 2 : 3, ctx)) return NULL;
    fe_material mat = {"alu", 7e10, 0.33, 2700};
    if (what == BAD_E) mat.E = -1;
    if (what == BAD_NU) mat.nu = 0.5;
    if (what == BAD_RHO) mat.rho = 0;
    if (what == BAD_OVERFLOW) mat.E = 1e308;      /* E A / L = 1e312: Inf */
    if (what == BAD_RHO_TINY) mat.rho = 1e-300;   /* E / rho = 7e310: Inf */
    int im, it, ib;
    fe_section t = {.name = "rod", .kind = FE_SEC_TRUSS, .area = 1e-4};
    fe_section b = {.name = "bar", .kind = FE_SEC_BEAM, .area = 1e-4, .Iy = 1e-9,
                    .Iz = 1e-9, .J = 2e-9, .orient = {0, 0, 1}};
    if (what == BAD_AREA) t.area = 0;
    if (what == BAD_OVERFLOW) t.area = 1e4;
    if (what == BAD_IZ) b.Iz = -1e-9;
    if (what == BAD_ORIENT) b.orient[0] = 1, b.orient[2] = 0;
    if (what == BAD_KIND) t.kind = FE_SEC_SHELL;
    if (fe_model_add_material(m, &mat, &im, ctx)) goto fail;
    t.material = b.material = im;
    if (fe_model_add_section(m, &t, &it, ctx) || fe_model_add_section(m, &b, &ib, ctx))
        goto fail;
    if (fe_model_add_node(m, 1, 0, 0, 0, ctx) || fe_model_add_node(m, 2, 1, 0, 0, ctx) ||
        fe_model_add_node(m, 3, what == BAD_COINCIDENT ? 1 : 2, 0, 0, ctx) ||
        fe_model_add_node(m, 4, 0, 1, 0, ctx))
        goto fail;
    const long n7[2] = {1, what == BAD_NODE ? 99 : 2}, n8[2] = {2, 3};
    if (fe_model_add_element(m, 7, FE_TRUSS2, n7, what == BAD_SECTION ? 5 : it, ctx) ||
        fe_model_add_element(m, 8, FE_BEAM2, n8, ib, ctx))
        goto fail;
    if (what == BAD_SHELL2D &&
        fe_model_add_element(m, 9, FE_S4, (const long[4]){1, 2, 3, 4}, it, ctx))
        goto fail;
    return m;
fail:
    fe_model_destroy(&m);
    return NULL;
}

static void test_bad_elements(fx_ctx *ctx)
{
    static const char *const want[NBAD][2] = {
        [BAD_E] = {"element 7", "Young's modulus"},
        [BAD_NU] = {"element 7", "Poisson's ratio nu = 0.5"},
        [BAD_RHO] = {"element 7", "density"},
        [BAD_AREA] = {"element 7", "area 0 must be positive"},
        [BAD_IZ] = {"element 8", "Iz"},
        [BAD_SECTION] = {"element 7", "section 5, which does not exist"},
        [BAD_KIND] = {"element 7", "needs a truss section"},
        [BAD_NODE] = {"element 7", "node 99, which does not exist"},
        [BAD_COINCIDENT] = {"element 8", "nodes 2 and 3 coincide"},
        [BAD_ORIENT] = {"element 8", "parallel to the beam axis"},
        [BAD_SHELL2D] = {"element 9", "not available in a planar model"},
        [BAD_OVERFLOW] = {"element 7", "its stiffness or mass matrix is not finite: material "
                          "'alu' (E = 1e+308, rho = 2700) is out of floating-point range"},
        [BAD_RHO_TINY] = {"element 7", "material 'alu': E / rho = 7e+10 / 1e-300 is out of "
                          "floating-point range"},
    };
    for (int what = 0; what < NBAD; what++) {
        fe_model *m = broken_model(what, ctx);
        EXPECT(m != NULL);
        if (!m) continue;
        fe_system *sys = NULL;
        fx_code rc = fe_assemble(m, NULL, &sys, ctx);
        EXPECT(rc == FX_EINVAL);
        EXPECT(sys == NULL);
        const char *msg = fx_ctx_status(ctx)->msg;
        EXPECT_STR_CONTAINS(msg, want[what][0]);
        EXPECT_STR_CONTAINS(msg, want[what][1]);
        fx_ctx_clear(ctx);
        fe_model_destroy(&m);
    }
    /* the unbroken model assembles */
    fe_model *m = broken_model(-1, ctx);
    fe_system *sys = NULL;
    EXPECT_OK(ctx, fe_assemble(m, NULL, &sys, ctx));
    fe_system_destroy(&sys, ctx);
    /* constraints and springs name their node */
    EXPECT_OK(ctx, fe_model_add_spc(m, 42, FE_DOFS_ALL, ctx));
    EXPECT(fe_assemble(m, NULL, &sys, ctx) == FX_EINVAL);
    EXPECT_STR_CONTAINS(fx_ctx_status(ctx)->msg, "node 42");
    fx_ctx_clear(ctx);
    fe_model_destroy(&m);
    m = broken_model(-1, ctx);
    EXPECT_OK(ctx, fe_model_add_spring(m, 3, FE_UY, 0, 0, -5, ctx));
    EXPECT(fe_assemble(m, NULL, &sys, ctx) == FX_EINVAL);
    EXPECT_STR_CONTAINS(fx_ctx_status(ctx)->msg, "spring at node 3 UY");
    fx_ctx_clear(ctx);
    fe_model_destroy(&m);
    m = broken_model(-1, ctx);
    const char *const sets[] = {"nope", NULL};
    fe_assemble_opts o = {.fix_nsets = sets};
    EXPECT(fe_assemble(m, &o, &sys, ctx) == FX_EINVAL);
    EXPECT_STR_CONTAINS(fx_ctx_status(ctx)->msg, "'nope'");
    fx_ctx_clear(ctx);
    fe_model_destroy(&m);
}

/* Planar truss: a pinned triangle is stiff; an unbraced square is a
 * mechanism; a node held only by a point mass has no stiffness at all. */
static void test_check_stiffness(fx_ctx *ctx)
{
    fe_model *m = NULL;
    EXPECT_OK(ctx, fe_model_create(&m, 2, ctx));
    fe_material mat = {"steel", 2.1e11, 0.3, 7800};
    int im, it;
    EXPECT_OK(ctx, fe_model_add_material(m, &mat, &im, ctx));
    fe_section t = {.name = "rod", .kind = FE_SEC_TRUSS, .material = im, .area = 1e-4};
    EXPECT_OK(ctx, fe_model_add_section(m, &t, &it, ctx));
    const double xy[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    for (int k = 0; k < 4; k++)
        EXPECT_OK(ctx, fe_model_add_node(m, k + 1, xy[k][0], xy[k][1], 0, ctx));
    for (int k = 0; k < 4; k++)
        EXPECT_OK(ctx, fe_model_add_element(m, k + 1, FE_TRUSS2,
                                            (long[2]){k + 1, (k + 1) % 4 + 1}, it, ctx));
    EXPECT_OK(ctx, fe_model_add_spc(m, 1, FE_DOF_BIT(FE_UX) | FE_DOF_BIT(FE_UY), ctx));
    EXPECT_OK(ctx, fe_model_add_spc(m, 2, FE_DOF_BIT(FE_UY), ctx));
    fe_system *sys = NULL;
    fx_idx bad = -2;
    EXPECT_OK(ctx, fe_assemble(m, NULL, &sys, ctx));
    if (sys) {
        EXPECT(fe_system_check_stiffness(sys, &bad, ctx) == FX_ENOTSPD);
        EXPECT(bad >= 0);
        EXPECT_STR_CONTAINS(fx_ctx_status(ctx)->msg, "K is singular at node ");
        fx_ctx_clear(ctx);
    }
    fe_system_destroy(&sys, ctx);
    /* brace it: now positive definite */
    EXPECT_OK(ctx, fe_model_add_element(m, 5, FE_TRUSS2, (long[2]){1, 3}, it, ctx));
    EXPECT_OK(ctx, fe_assemble(m, NULL, &sys, ctx));
    if (sys) {
        EXPECT_OK(ctx, fe_system_check_stiffness(sys, &bad, ctx));
        EXPECT_EQ_INT(bad, -1);
    }
    fe_system_destroy(&sys, ctx);
    /* a node with only a point mass */
    EXPECT_OK(ctx, fe_model_add_node(m, 9, 3, 3, 0, ctx));
    EXPECT_OK(ctx, fe_model_add_point_mass(m, 9, 1.0, NULL, ctx));
    EXPECT_OK(ctx, fe_assemble(m, NULL, &sys, ctx));
    if (sys) {
        EXPECT(fe_system_check_stiffness(sys, &bad, ctx) == FX_ENOTSPD);
        EXPECT_STR_CONTAINS(fx_ctx_status(ctx)->msg, "node 9 UX has no stiffness");
        EXPECT_EQ_INT(bad, fe_system_find_dof(sys, 9, FE_UX));
        fx_ctx_clear(ctx);
    }
    fe_system_destroy(&sys, ctx);
    fe_model_destroy(&m);
}

/* A shell of zero thickness and a Timoshenko beam without shear factors. */
static void test_bad_shell_and_timoshenko(fx_ctx *ctx)
{
    for (int what = 0; what < 2; what++) {
        fe_model *m = NULL;
        EXPECT_OK(ctx, fe_model_create(&m, 3, ctx));
        fe_material mat = {"alu", 7e10, 0.33, 2700};
        int im, is;
        EXPECT_OK(ctx, fe_model_add_material(m, &mat, &im, ctx));
        fe_section shell = {.name = "skin", .kind = FE_SEC_SHELL, .material = im};
        fe_section tim = {.name = "thick", .kind = FE_SEC_BEAM, .material = im, .area = 1e-4,
                          .Iy = 1e-9, .Iz = 1e-9, .J = 1e-9, .orient = {0, 0, 1}};
        EXPECT_OK(ctx, fe_model_add_section(m, what ? &tim : &shell, &is, ctx));
        const double xy[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
        for (int k = 0; k < 4; k++)
            EXPECT_OK(ctx, fe_model_add_node(m, k + 1, xy[k][0], xy[k][1], 0, ctx));
        if (what)
            EXPECT_OK(ctx, fe_model_add_element(m, 3, FE_BEAM2_TIM, (const long[2]){1, 2}, is, ctx));
        else
            EXPECT_OK(ctx, fe_model_add_element(m, 3, FE_S4, (const long[4]){1, 2, 3, 4}, is, ctx));
        fe_system *s = NULL;
        EXPECT(fe_assemble(m, NULL, &s, ctx) == FX_EINVAL);
        EXPECT(s == NULL);
        EXPECT_STR_CONTAINS(fx_ctx_status(ctx)->msg, what ? "element 3 (B31T)" : "element 3 (S4)");
        EXPECT_STR_CONTAINS(fx_ctx_status(ctx)->msg, what ? "shear factors" : "thickness 0");
        fx_ctx_clear(ctx);
        fe_model_destroy(&m);
    }
}

/* An empty node set (a group with no nodes yet) is a set of 0 nodes, and
 * nodes added later land in it; UBSan runs this (memcpy with NULL). */
static void test_empty_set(fx_ctx *ctx)
{
    fe_model *m = NULL;
    EXPECT_OK(ctx, fe_model_create(&m, 3, ctx));
    EXPECT_OK(ctx, fe_model_add_nset(m, "RING", NULL, 0, ctx));
    size_t n = 99;
    fe_model_nset(m, "RING", &n);
    EXPECT(n == 0);
    EXPECT(fe_model_nnsets(m) == 1);
    const long ids[2] = {4, 7};
    EXPECT_OK(ctx, fe_model_add_nset(m, "RING", ids, 2, ctx));
    const long *got = fe_model_nset(m, "RING", &n);
    EXPECT(n == 2 && got && got[0] == 4 && got[1] == 7);
    fe_model_destroy(&m);
}

int main(void)
{
    fx_ctx *ctx = fx_ctx_create();
    fx_ctx_set_verbosity(ctx, FX_LOG_ERROR);
    test_bad_elements(ctx);
    test_check_stiffness(ctx);
    test_bad_shell_and_timoshenko(ctx);
    test_empty_set(ctx);
    fx_ctx_destroy(&ctx);
    return fx_test_done("test_fe_input");
}
