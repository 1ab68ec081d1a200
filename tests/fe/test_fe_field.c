/* Field mass matrices G_ab: sum_a G_aa is the translational-field mass
 * (equal to M where M has no rotary or twist inertia), rigid translations
 * give the body's mass, point masses appear at their node, and for a planar
 * truss G_yx - G_xy is seed 000's gyroscopic matrix int N' Q N dm =
 * rho A L / 6 [2 1; 1 2] (x) [0 -1; 1 0] (Ham 1991). */
#include "fe_test_mesh.h"
#include "fe_test_util.h"

static const fe_material STEEL = {"steel", 2.1e11, 0.3, 7800};

static cholmod_sparse *field(const fe_system *s, int a, int b, fx_ctx *ctx)
{
    cholmod_sparse *G = NULL;
    EXPECT_OK(ctx, fe_assemble_field_mass(s, a, b, &G, ctx));
    if (G) EXPECT_OK(ctx, fx_sparse_check(G, "G", ctx));
    return G;
}

/* max |sum_a G_aa - M| over entries (i, j) where both pass keep(). */
static double sum_diff(const fe_system *s, int dim, int trans_only, fx_ctx *ctx)
{
    const size_t n = fe_system_ndof(s);
    double *S = calloc(n * n, sizeof *S), *M = NULL, err = 0;
    for (int a = 0; a < dim; a++) {
        cholmod_sparse *G = field(s, a, a, ctx);
        double *D = NULL;
        if (G && !fx_sparse_to_dense(G, &D, ctx))
            for (size_t k = 0; k < n * n; k++) S[k] += D[k];
        free(D);
        fx_sparse_free(&G, ctx);
    }
    EXPECT_OK(ctx, fx_sparse_to_dense(fe_system_M(s), &M, ctx));
    const double mmax = fx_sparse_maxabs(fe_system_M(s));
    for (size_t j = 0; M && j < n; j++)
        for (size_t i = 0; i < n; i++) {
            if (trans_only && (fe_system_dof_comp(s, i) > 3 || fe_system_dof_comp(s, j) > 3))
                continue;
            err = fmax(err, fabs(S[i + n * j] - M[i + n * j]) / mmax);
        }
    free(S);
    free(M);
    return err;
}

static void test_truss_gyroscopic(fx_ctx *ctx)
{
    fe_model *m = NULL;
    EXPECT_OK(ctx, fe_model_create(&m, 2, ctx));
    int im, is;
    EXPECT_OK(ctx, fe_model_add_material(m, &STEEL, &im, ctx));
    fe_section sec = {.name = "rod", .kind = FE_SEC_TRUSS, .material = im, .area = 1e-4};
    EXPECT_OK(ctx, fe_model_add_section(m, &sec, &is, ctx));
    EXPECT_OK(ctx, fe_model_add_node(m, 1, 0.2, 0.1, 0, ctx));
    EXPECT_OK(ctx, fe_model_add_node(m, 2, 1.0, 0.7, 0, ctx));
    EXPECT_OK(ctx, fe_model_add_element(m, 1, FE_TRUSS2, (const long[2]){1, 2}, is, ctx));
    fe_system *s = NULL;
    EXPECT_OK(ctx, fe_assemble(m, NULL, &s, ctx));
    if (s) {
        const double m6 = 7800 * 1e-4 * 1.0 / 6;   /* length 1 */
        cholmod_sparse *Gxy = field(s, 0, 1, ctx), *Gyx = field(s, 1, 0, ctx);
        /* order x1 y1 x2 y2; [2 1; 1 2] (x) Q, Q = [0 -1; 1 0] */
        const double want[4][4] = {{0, -2, 0, -1}, {2, 0, 1, 0}, {0, -1, 0, -2}, {1, 0, 2, 0}};
        for (int i = 0; i < 4 && Gxy && Gyx; i++)
            for (int j = 0; j < 4; j++)
                EXPECT_NEAR(fx_sparse_get(Gyx, i, j) - fx_sparse_get(Gxy, i, j),
                            m6 * want[i][j], 0, 1e-15);
        fx_sparse_free(&Gxy, ctx);
        fx_sparse_free(&Gyx, ctx);
        EXPECT_NEAR(sum_diff(s, 2, 0, ctx), 0, 0, 1e-15);
        /* the planar z blocks are zero */
        cholmod_sparse *Gz = field(s, 2, 0, ctx);
        if (Gz) EXPECT_NEAR(fx_sparse_maxabs(Gz), 0, 0, 0);
        fx_sparse_free(&Gz, ctx);
    }
    fe_system_destroy(&s, ctx);
    fe_model_destroy(&m);
}

/* Models of each family: sum_a G_aa against M, and rigid translations. */
static void check_model(fe_model *m, int trans_only, double mass, const char *what,
                        fx_ctx *ctx)
{
    fe_system *s = NULL;
    EXPECT_OK(ctx, fe_assemble(m, NULL, &s, ctx));
    if (!s) return;
    const int dim = fe_model_dim(m);
    const double err = sum_diff(s, dim, trans_only, ctx);
    EXPECT_NEAR(err, 0, 0, 1e-13);
    const size_t n = fe_system_ndof(s);
    double *t = malloc(n * sizeof *t), tot = 0;
    for (int a = 0; a < dim; a++) {
        cholmod_sparse *G = field(s, a, a, ctx);
        fet_rigid(s, a, t);
        if (G) {
            /* G is unsymmetric storage: a' G a through a dense product */
            double *y = calloc(fe_system_ndof(s), sizeof *y);
            EXPECT_OK(ctx, fx_sparse_mult(G, 0, 1.0, t, n, 0.0, y, n, 1, ctx));
            for (size_t k = 0; k < n; k++) tot += t[k] * y[k];
            free(y);
        }
        fx_sparse_free(&G, ctx);
    }
    EXPECT_NEAR(tot, dim * mass, 1e-12, 0);
    fprintf(stderr, "%s: |sum G_aa - M| / max M = %.1e, rigid mass error %.1e\n", what, err,
            fabs(tot - dim * mass) / (dim * mass));
    free(t);
    fe_system_destroy(&s, ctx);
}

static void test_families(fx_ctx *ctx)
{
    /* planar beam frame (no rotary inertia: sum G_aa = M exactly) with a
     * point mass */
    fe_model *m = NULL;
    EXPECT_OK(ctx, fe_model_create(&m, 2, ctx));
    int im, ib;
    EXPECT_OK(ctx, fe_model_add_material(m, &STEEL, &im, ctx));
    fe_section b = {.name = "b", .kind = FE_SEC_BEAM, .material = im, .area = 1e-3, .Iz = 1e-6};
    EXPECT_OK(ctx, fe_model_add_section(m, &b, &ib, ctx));
    EXPECT_OK(ctx, fe_model_add_node(m, 1, 0, 0, 0, ctx));
    EXPECT_OK(ctx, fe_model_add_node(m, 2, 0.6, 0.8, 0, ctx));
    EXPECT_OK(ctx, fe_model_add_node(m, 3, 1.6, 0.8, 0, ctx));
    EXPECT_OK(ctx, fe_model_add_element(m, 1, FE_BEAM2, (const long[2]){1, 2}, ib, ctx));
    EXPECT_OK(ctx, fe_model_add_element(m, 2, FE_BEAM2, (const long[2]){2, 3}, ib, ctx));
    EXPECT_OK(ctx, fe_model_add_point_mass(m, 3, 4.0, NULL, ctx));
    check_model(m, 0, 7800 * 1e-3 * 2 + 4.0, "planar beams + point mass", ctx);
    fe_model_destroy(&m);
    /* 3D beams: the translational block of M (twist inertia is rotational) */
    EXPECT_OK(ctx, fe_model_create(&m, 3, ctx));
    EXPECT_OK(ctx, fe_model_add_material(m, &STEEL, &im, ctx));
    fe_section b3 = {.name = "b", .kind = FE_SEC_BEAM, .material = im, .area = 1e-3,
                     .Iy = 2e-6, .Iz = 1e-6, .J = 1e-6, .orient = {0, 0, 1}};
    EXPECT_OK(ctx, fe_model_add_section(m, &b3, &ib, ctx));
    EXPECT_OK(ctx, fe_model_add_node(m, 1, 0, 0, 0, ctx));
    EXPECT_OK(ctx, fe_model_add_node(m, 2, 0.6, 0.8, 0, ctx));
    EXPECT_OK(ctx, fe_model_add_element(m, 1, FE_BEAM2, (const long[2]){1, 2}, ib, ctx));
    check_model(m, 1, 7800 * 1e-3, "3D beam", ctx);
    fe_model_destroy(&m);
    /* continuum: sum G_aa = M */
    static const fe_elem_type cont[4] = {FE_Q8, FE_T6, FE_TET10, FE_HEX20};
    for (int k = 0; k < 4; k++) {
        const int dim = cont[k] >= FE_TET4 ? 3 : 2;
        const fet_grid g = {{2, 2, dim == 3 ? 2 : 0}, {0.4, 0.3, 0.2}, 0.1};
        EXPECT_OK(ctx, fe_model_create(&m, dim, ctx));
        int is;
        EXPECT_OK(ctx, fe_model_add_material(m, &STEEL, &im, ctx));
        fe_section sec = {.name = "s", .kind = dim == 3 ? FE_SEC_SOLID : FE_SEC_PLANE_STRESS,
                          .material = im, .thickness = 0.01};
        EXPECT_OK(ctx, fe_model_add_section(m, &sec, &is, ctx));
        EXPECT(fet_mesh(m, &g, cont[k], is, ctx) > 0);
        const double vol = 0.4 * 0.3 * (dim == 3 ? 0.2 : 0.01);
        check_model(m, 0, 7800 * vol, fe_elem_type_name(cont[k]), ctx);
        fe_model_destroy(&m);
    }
    /* shells: the translational block (M adds rotary inertia) */
    for (int k = 0; k < 2; k++) {
        const fet_grid g = {{3, 2, 0}, {0.6, 0.4, 0}, 0.1};
        m = fet_shell_model(&g, k ? FE_Q8 : FE_Q4, k ? FE_S8 : FE_S4, &STEEL, 0.005, NULL, ctx);
        if (m) check_model(m, 1, 7800 * 0.6 * 0.4 * 0.005, k ? "S8" : "S4", ctx);
        fe_model_destroy(&m);
    }
}

/* With couplings and constraints G lives on the independent DOFs: a free
 * RBE2-tied payload still counts once. */
static void test_reduced(fx_ctx *ctx)
{
    fe_model *m = NULL;
    EXPECT_OK(ctx, fe_model_create(&m, 3, ctx));
    int im, it;
    EXPECT_OK(ctx, fe_model_add_material(m, &STEEL, &im, ctx));
    fe_section t = {.name = "rod", .kind = FE_SEC_TRUSS, .material = im, .area = 1e-4};
    EXPECT_OK(ctx, fe_model_add_section(m, &t, &it, ctx));
    const double x[4][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    for (int k = 0; k < 4; k++)
        EXPECT_OK(ctx, fe_model_add_node(m, k + 1, x[k][0], x[k][1], x[k][2], ctx));
    int e = 1;
    for (int a = 0; a < 4; a++)
        for (int b = a + 1; b < 4; b++)
            EXPECT_OK(ctx, fe_model_add_element(m, e++, FE_TRUSS2, (const long[2]){a + 1, b + 1},
                                                it, ctx));
    EXPECT_OK(ctx, fe_model_add_node(m, 9, 0.3, 0.3, 0.3, ctx));
    EXPECT_OK(ctx, fe_model_add_rbe2(m, 9, FE_DOFS_ALL, (const long[3]){2, 3, 4}, 3, ctx));
    EXPECT_OK(ctx, fe_model_add_point_mass(m, 2, 1.5, NULL, ctx));
    const double L = 3 + 3 * sqrt(2.0);
    check_model(m, 1, 7800 * 1e-4 * L + 1.5, "truss tetrahedron with an RBE2", ctx);
    fe_model_destroy(&m);
}

/* Timoshenko beam: M - sum_a G_aa is exactly the rotary inertia rho I of
 * the rotation field (the interdependent shape functions G_k) plus the twist
 * inertia, integrated here independently (3-point Gauss, exact for the
 * quartic integrand) - a check of the consistent mass coefficients. */
static void test_timoshenko_mass(fx_ctx *ctx)
{
    const double L = 0.3, A = 4e-3, Iy = 2e-6, Iz = 1e-6, J = 1.5e-6, k = 5. / 6;
    const double E = STEEL.E, G = E / (2 * (1 + STEEL.nu)), rho = STEEL.rho;
    fe_model *m = NULL;
    EXPECT_OK(ctx, fe_model_create(&m, 3, ctx));
    int im, is;
    EXPECT_OK(ctx, fe_model_add_material(m, &STEEL, &im, ctx));
    fe_section sec = {.name = "t", .kind = FE_SEC_BEAM, .material = im, .area = A, .Iy = Iy,
                      .Iz = Iz, .J = J, .ky = k, .kz = k, .orient = {0, 1, 0}};
    EXPECT_OK(ctx, fe_model_add_section(m, &sec, &is, ctx));
    EXPECT_OK(ctx, fe_model_add_node(m, 1, 0, 0, 0, ctx));
    EXPECT_OK(ctx, fe_model_add_node(m, 2, L, 0, 0, ctx));
    EXPECT_OK(ctx, fe_model_add_element(m, 1, FE_BEAM2_TIM, (const long[2]){1, 2}, is, ctx));
    fe_system *s = NULL;
    EXPECT_OK(ctx, fe_assemble(m, NULL, &s, ctx));
    if (!s) goto done;
    double *M = NULL, S[144] = {0};
    EXPECT_OK(ctx, fx_sparse_to_dense(fe_system_M(s), &M, ctx));
    for (int a = 0; a < 3; a++) {
        cholmod_sparse *Ga = field(s, a, a, ctx);
        double *D = NULL;
        if (Ga && !fx_sparse_to_dense(Ga, &D, ctx))
            for (int q = 0; q < 144; q++) S[q] += D[q];
        free(D);
        fx_sparse_free(&Ga, ctx);
    }
    /* expected M - sum G: rotary blocks of both planes and twist */
    double W[144] = {0};
    static const double gx[3] = {0.11270166537925831, 0.5, 0.88729833462074169};
    static const double gw[3] = {5. / 18, 8. / 18, 5. / 18};
    for (int pl = 0; pl < 2; pl++) {
        const double I = pl ? Iy : Iz, phi = 12 * E * I / (k * G * A * L * L), f = 1 / (1 + phi);
        const int idx[4] = {pl ? 2 : 1, pl ? 4 : 5, pl ? 8 : 7, pl ? 10 : 11};
        const double sg[4] = {1, pl ? -1 : 1, 1, pl ? -1 : 1};   /* psi = -theta_y */
        for (int q = 0; q < 3; q++) {
            const double x = gx[q];
            const double Gk[4] = {6 * f / L * (x * x - x), f * (3 * x * x - (4 + phi) * x + 1 + phi),
                                  -6 * f / L * (x * x - x), f * (3 * x * x - (2 - phi) * x)};
            for (int i = 0; i < 4; i++)
                for (int j = 0; j < 4; j++)
                    W[idx[i] + 12 * idx[j]] += gw[q] * L * rho * I * sg[i] * Gk[i] * sg[j] * Gk[j];
        }
    }
    const double tw = rho * (Iy + Iz) * L / 6;
    W[3 + 12 * 3] = W[9 + 12 * 9] = 2 * tw;
    W[3 + 12 * 9] = W[9 + 12 * 3] = tw;
    double err = 0, scale = 0;
    for (int q = 0; M && q < 144; q++) {
        err = fmax(err, fabs(M[q] - S[q] - W[q]));
        scale = fmax(scale, fabs(M[q]));
    }
    EXPECT_NEAR(err / scale, 0, 0, 1e-14);
    fprintf(stderr, "Timoshenko mass: |M - sum G - rotary - twist| / max M = %.1e\n",
            err / scale);
    free(M);
done:
    fe_system_destroy(&s, ctx);
    fe_model_destroy(&m);
}

int main(void)
{
    fx_ctx *ctx = fx_ctx_create();
    test_truss_gyroscopic(ctx);
    test_families(ctx);
    test_reduced(ctx);
    test_timoshenko_mass(ctx);
    fx_ctx_destroy(&ctx);
    return fx_test_done("test_fe_field");
}
