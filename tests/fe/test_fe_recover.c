/* Strain and stress recovery against closed forms: beam bending strain
 * -M y / (E I) along a cantilever, uniform tension N / (E A), torsion shear;
 * every continuum element recovers the exact strain of a linear field on a
 * distorted mesh; Q4 with incompatible modes recovers pure bending exactly;
 * shells recover membrane and bending surface strains. */
#include "fe_test_mesh.h"
#include "fe_test_util.h"

static const fe_material STEEL = {"steel", 2.1e11, 0.3, 7800};

static void test_beam(int dim, fx_ctx *ctx)
{
    const double L = 2, A = 1e-3, Iy = 3e-6, Iz = 8e-6, J = 5e-6, P = 1e3, Q = 5e4, T = 300;
    const double E = STEEL.E, G = E / (2 * (1 + STEEL.nu));
    const int ne = 5;
    fe_model *m = NULL;
    EXPECT_OK(ctx, fe_model_create(&m, dim, ctx));
    int im, is;
    EXPECT_OK(ctx, fe_model_add_material(m, &STEEL, &im, ctx));
    fe_section sec = {.name = "b", .kind = FE_SEC_BEAM, .material = im, .area = A, .Iy = Iy,
                      .Iz = Iz, .J = J, .orient = {0, 1, 0}};
    EXPECT_OK(ctx, fe_model_add_section(m, &sec, &is, ctx));
    for (int k = 0; k <= ne; k++) EXPECT_OK(ctx, fe_model_add_node(m, k + 1, L * k / ne, 0, 0, ctx));
    for (int k = 1; k <= ne; k++)
        EXPECT_OK(ctx, fe_model_add_element(m, k, FE_BEAM2, (const long[2]){k, k + 1}, is, ctx));
    EXPECT_OK(ctx, fe_model_add_spc(m, 1, FE_DOFS_ALL, ctx));
    fe_system *s = NULL;
    EXPECT_OK(ctx, fe_assemble(m, NULL, &s, ctx));
    if (!s) goto done;
    const size_t n = fe_system_ndof(s);
    double *u = calloc(n, sizeof *u);
    const long tip = ne + 1;
    u[fe_system_find_dof(s, tip, FE_UX)] = Q;
    u[fe_system_find_dof(s, tip, FE_UY)] = P;
    if (dim == 3) {
        u[fe_system_find_dof(s, tip, FE_UZ)] = 2 * P;
        u[fe_system_find_dof(s, tip, FE_RX)] = T;
    }
    EXPECT_OK(ctx, fet_solve(s, u, ctx));
    const double y = 0.04, z = dim == 3 ? -0.03 : 0;
    for (int e = 1; e <= ne; e++)
        for (int q = -1; q <= 1; q++) {
            const double xi[3] = {q, y, z};
            const double x = L / ne * (e - 1 + (q + 1) / 2.0);
            double eps[6], sig[6];
            EXPECT_OK(ctx, fe_recover_strain(s, u, e, xi, eps, sig, ctx));
            /* v-bending M_z = P (L - x), w-bending M_y from 2P */
            double want = Q / (E * A) - P * (L - x) * y / (E * Iz);
            if (dim == 3) want += -2 * P * (L - x) * z / (E * Iy);
            EXPECT_NEAR(eps[0], want, 1e-9, 1e-15);
            EXPECT_NEAR(sig[0], E * want, 1e-9, 1e-4);
            if (dim == 3) {
                EXPECT_NEAR(eps[4], y * T / (G * J), 1e-9, 1e-15);
                EXPECT_NEAR(eps[3], -z * T / (G * J), 1e-9, 1e-15);
            }
        }
    free(u);
done:
    fe_system_destroy(&s, ctx);
    fe_model_destroy(&m);
}

/* u = a + G x on a distorted mesh of every continuum type: the strain is
 * sym(G) at any point (plane stress: zz from Poisson). */
static void test_linear_fields(fx_ctx *ctx)
{
    static const fe_elem_type types[8] = {FE_T3, FE_Q4, FE_T6, FE_Q8,
                                          FE_TET4, FE_TET10, FE_HEX8, FE_HEX20};
    const double Gm[9] = {1e-3, -4e-4, 2e-4, 3e-4, 2e-3, -1e-4, -2e-4, 5e-4, -1e-3};
    for (int k = 0; k < 8; k++) {
        const int dim = types[k] >= FE_TET4 ? 3 : 2;
        const fet_grid g = {{2, 2, dim == 3 ? 2 : 0}, {1, 0.8, 0.6}, 0.2};
        fe_model *m = NULL;
        EXPECT_OK(ctx, fe_model_create(&m, dim, ctx));
        int im, is;
        EXPECT_OK(ctx, fe_model_add_material(m, &STEEL, &im, ctx));
        fe_section sec = {.name = "s", .kind = dim == 3 ? FE_SEC_SOLID : FE_SEC_PLANE_STRESS,
                          .material = im, .thickness = 0.01};
        EXPECT_OK(ctx, fe_model_add_section(m, &sec, &is, ctx));
        const long ne = fet_mesh(m, &g, types[k], is, ctx);
        fe_system *s = NULL;
        EXPECT_OK(ctx, fe_assemble(m, NULL, &s, ctx));
        if (!s) {
            fe_model_destroy(&m);
            continue;
        }
        const size_t n = fe_system_ndof(s);
        double *u = malloc(n * sizeof *u);
        for (size_t j = 0; j < n; j++) {
            const int c = fe_system_dof_comp(s, j) - 1;
            const double *x = fe_system_dof_xyz(s, j);
            u[j] = 1e-4;
            for (int d = 0; d < dim; d++) u[j] += Gm[c + 3 * d] * x[d];
        }
        double want[6] = {Gm[0], Gm[4], dim == 3 ? Gm[8] : 0, Gm[3] + Gm[1],
                          dim == 3 ? Gm[6] + Gm[2] : 0, dim == 3 ? Gm[7] + Gm[5] : 0};
        if (dim == 2) want[2] = -STEEL.nu / (1 - STEEL.nu) * (want[0] + want[1]);
        double worst = 0;
        for (long e = 1; e <= ne; e += 3) {
            const double xi[3] = {0.21, 0.17, dim == 3 ? 0.13 : 0};
            double eps[6];
            EXPECT_OK(ctx, fe_recover_strain(s, u, e, xi, eps, NULL, ctx));
            for (int c = 0; c < 6; c++) worst = fmax(worst, fabs(eps[c] - want[c]));
        }
        EXPECT_NEAR(worst, 0, 0, 1e-15);
        fe_system_destroy(&s, ctx);
        fe_model_destroy(&m);
        free(u);
    }
}

/* Q4 cantilever 10 x 1 (elements 1 x 0.5, 2 high) under a tip couple
 * (linear traction sigma = -E k y): the incompatible modes make pure
 * bending exact, so eps_xx = -k y at any point. */
static void test_q4_bending(fx_ctx *ctx)
{
    const double L = 10, h = 1, t = 0.1, k = 1e-4, E = STEEL.E;
    const fet_grid g = {{10, 2, 0}, {L, h, 0}, 0};
    fe_model *m = NULL;
    EXPECT_OK(ctx, fe_model_create(&m, 2, ctx));
    int im, is;
    EXPECT_OK(ctx, fe_model_add_material(m, &STEEL, &im, ctx));
    fe_section sec = {.name = "s", .kind = FE_SEC_PLANE_STRESS, .material = im, .thickness = t};
    EXPECT_OK(ctx, fe_model_add_section(m, &sec, &is, ctx));
    EXPECT(fet_mesh(m, &g, FE_Q4, is, ctx) == 20);
    const double yc = h / 2;   /* neutral axis */
    for (size_t i = 0; i < fe_model_nnodes(m); i++) {
        const double *x = fe_model_node_xyz(m, i);
        if (x[0] == 0)
            EXPECT_OK(ctx, fe_model_add_spc(m, fe_model_node_id(m, i),
                                            FE_DOF_BIT(FE_UX) | (x[1] == yc ? FE_DOF_BIT(FE_UY) : 0),
                                            ctx));
    }
    fe_system *s = NULL;
    EXPECT_OK(ctx, fe_assemble(m, NULL, &s, ctx));
    if (!s) goto done;
    const size_t n = fe_system_ndof(s);
    double *f = calloc(n, sizeof *f);
    for (int e = 0; e < 2; e++) {           /* tip edge segments */
        const double y0 = h * e / 2, y1 = h * (e + 1) / 2;
        const long n0 = fet_gid(&g, 20, 2 * e, 0), n1 = fet_gid(&g, 20, 2 * e + 2, 0);
        for (int q = 0; q < 2; q++) {
            const double r = q ? 0.57735026918962576 : -0.57735026918962576;
            const double y = (y0 + y1) / 2 + r * (y1 - y0) / 2;
            const double w = (y1 - y0) / 2 * t * (-E * k * (y - yc));
            f[fe_system_find_dof(s, n0, FE_UX)] += w * (1 - r) / 2;
            f[fe_system_find_dof(s, n1, FE_UX)] += w * (1 + r) / 2;
        }
    }
    EXPECT_OK(ctx, fet_solve(s, f, ctx));
    for (long e = 1; e <= 20; e += 3) {
        const double xi[3] = {0.3, 0.8, 0};
        double eps[6];
        EXPECT_OK(ctx, fe_recover_strain(s, f, e, xi, eps, NULL, ctx));
        /* element row: elements 1..10 bottom, 11..20 top */
        const double y = (e > 10 ? h / 2 : 0) + (xi[1] + 1) / 2 * h / 2;
        EXPECT_NEAR(eps[0], -k * (y - yc), 1e-8, 0);
        EXPECT_NEAR(eps[3], 0, 0, 1e-8 * k);
    }
    free(f);
done:
    fe_system_destroy(&s, ctx);
    fe_model_destroy(&m);
}

/* Shells: membrane u = G x and constant curvature w = (a x^2 + b y^2 +
 * c x y) / 2 on a flat distorted mesh; surface (xi[2] = 1, z = t/2) strain
 * xx = G_xx - a t/2, yy = G_yy - b t/2, xy = G_xy + G_yx - c t/2. */
static void test_shells(fx_ctx *ctx)
{
    static const fe_elem_type topo[3] = {FE_T3, FE_Q4, FE_Q8};
    static const fe_elem_type shells[3] = {FE_S3, FE_S4, FE_S8};
    const double t = 0.01, a = 0.3, b = -0.2, c = 0.15;
    const double G[4] = {1e-3, 4e-4, -3e-4, 2e-3};     /* du_i/dx_j at i + 2 j */
    for (int k = 0; k < 3; k++) {
        /* S8's quadratic completeness needs parallelograms: undistorted */
        const fet_grid g = {{3, 3, 0}, {0.6, 0.5, 0}, k == 2 ? 0 : 0.15};
        fe_model *m = fet_shell_model(&g, topo[k], shells[k], &STEEL, t, NULL, ctx);
        fe_system *s = NULL;
        EXPECT_OK(ctx, fe_assemble(m, NULL, &s, ctx));
        if (!s) {
            fe_model_destroy(&m);
            continue;
        }
        const size_t n = fe_system_ndof(s);
        double *u = malloc(n * sizeof *u);
        for (size_t j = 0; j < n; j++) {
            const int cc = fe_system_dof_comp(s, j);
            const double *x = fe_system_dof_xyz(s, j);
            double v = 0;
            if (cc <= 2) v = G[cc - 1] * x[0] + G[cc + 1] * x[1];
            if (cc == FE_RZ) v = 0.5 * (G[1] - G[2]);
            if (cc == FE_UZ) v = 0.5 * (a * x[0] * x[0] + b * x[1] * x[1] + c * x[0] * x[1]);
            if (cc == FE_RX) v = b * x[1] + 0.5 * c * x[0];
            if (cc == FE_RY) v = -(a * x[0] + 0.5 * c * x[1]);
            u[j] = v;
        }
        const double z = t / 2;
        double want[6] = {G[0] - a * z, G[3] - b * z, 0, G[1] + G[2] - c * z, 0, 0};
        want[2] = -STEEL.nu / (1 - STEEL.nu) * (want[0] + want[1]);
        double worst = 0;
        for (long e = 1; e <= (long)fe_model_nelements(m); e += 2) {
            const double xi[3] = {0.2, 0.3, 1};
            double eps[6], sig[6];
            EXPECT_OK(ctx, fe_recover_strain(s, u, e, xi, eps, sig, ctx));
            for (int q = 0; q < 6; q++) worst = fmax(worst, fabs(eps[q] - want[q]));
            EXPECT_NEAR(sig[2], 0, 0, 1e-6 * fabs(sig[0]));   /* plane stress */
        }
        EXPECT_NEAR(worst, 0, 0, 1e-12);
        fprintf(stderr, "%s surface strain: worst error %.1e\n", fe_elem_type_name(shells[k]),
                worst);
        free(u);
        fe_system_destroy(&s, ctx);
        fe_model_destroy(&m);
    }
}

int main(void)
{
    fx_ctx *ctx = fx_ctx_create();
    test_beam(2, ctx);
    test_beam(3, ctx);
    test_linear_fields(ctx);
    test_q4_bending(ctx);
    test_shells(ctx);
    fx_ctx_destroy(&ctx);
    return fx_test_done("test_fe_recover");
}
