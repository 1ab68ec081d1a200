/* Shells S3, S4, S8: rigid motions (zero energy, exactly 6 zero modes on a
 * curved free panel), mass = rho t area, membrane and bending patch tests on
 * distorted meshes, Leissa's square plates (simply supported and
 * cantilevered, nu = 0.3) and a thin-walled box cantilever against
 * Euler-Bernoulli. */
#include "fe_test_mesh.h"
#include "fe_test_util.h"

static const fe_material ALU = {"alu", 7e10, 0.3, 2700};

static const fe_elem_type topo[3] = {FE_T3, FE_Q4, FE_Q8};
static const fe_elem_type shells[3] = {FE_S3, FE_S4, FE_S8};

/* a cylindrical panel of radius 1.2 over the grid */
static void cylinder(const double *in, double *out)
{
    const double R = 1.2, a = in[1] / R;
    out[0] = in[0];
    out[1] = R * sin(a);
    out[2] = R * (1 - cos(a));
}

static void test_rigid_and_mass(int k, fx_ctx *ctx)
{
    const fet_grid g = {{3, 3, 0}, {0.6, 0.5, 0}, 0.15};
    fe_model *m = fet_shell_model(&g, topo[k], shells[k], &ALU, 0.01, cylinder, ctx);
    EXPECT(m != NULL);
    if (!m) return;
    fe_system *s = NULL;
    EXPECT_OK(ctx, fe_assemble(m, NULL, &s, ctx));
    if (s) {
        const size_t n = fe_system_ndof(s);
        double *w = fet_eigenvalues(s, ctx), *r = malloc(n * sizeof *r);
        EXPECT(w != NULL);
        if (w) {
            const int nz = fet_count_zero(w, n, 1e-10, 1e-8);
            EXPECT_EQ_INT(nz, 6);
            fprintf(stderr, "%s curved free panel: %d zero modes, next/max %.1e\n",
                    fe_elem_type_name(shells[k]), nz, w[6] / w[n - 1]);
        }
        const double kmax = fx_sparse_maxabs(fe_system_K(s));
        for (int q = 0; q < 6; q++) {
            fet_rigid(s, q, r);
            EXPECT_NEAR(fet_resid(fe_system_K(s), r, ctx) / kmax, 0, 0, 1e-12);
        }
        free(w);
        free(r);
    }
    fe_system_destroy(&s, ctx);
    fe_model_destroy(&m);
    /* flat distorted panel: mass rho t A in each direction, every scheme */
    m = fet_shell_model(&g, topo[k], shells[k], &ALU, 0.01, NULL, ctx);
    for (int kind = 0; kind < 3 && m; kind++) {
        fe_assemble_opts o = {.mass = (fe_mass_kind)kind};
        EXPECT_OK(ctx, fe_assemble(m, &o, &s, ctx));
        if (!s) continue;
        double *r = malloc(fe_system_ndof(s) * sizeof *r);
        for (int q = 0; q < 3; q++) {
            fet_rigid(s, q, r);
            EXPECT_NEAR(fet_quad(fe_system_M(s), r, r, ctx), 2700 * 0.01 * 0.6 * 0.5, 1e-12, 0);
        }
        free(r);
        fe_system_destroy(&s, ctx);
    }
    fe_model_destroy(&m);
}

/* Patch tests on a flat distorted mesh: (a) membrane u = G x with the
 * matching drilling rotation; (b) constant curvature w = (a x^2 + b y^2 +
 * c x y) / 2 with theta_x = w,y, theta_y = -w,x (no transverse shear).
 * Interior nodes must be in equilibrium. */
static void test_patch(int k, double perturb, fx_ctx *ctx)
{
    const fet_grid g = {{3, 3, 0}, {0.6, 0.5, 0}, perturb};
    fe_model *m = fet_shell_model(&g, topo[k], shells[k], &ALU, 0.01, NULL, ctx);
    fe_system *s = NULL;
    EXPECT_OK(ctx, fe_assemble(m, NULL, &s, ctx));
    if (!s) goto done;
    const size_t n = fe_system_ndof(s);
    double *u = malloc(n * sizeof *u), *f = malloc(n * sizeof *f);
    /* serendipity S8 holds every quadratic only on parallelograms: its
     * bending patch is the undistorted mesh */
    for (int test = 0; test < (shells[k] == FE_S8 && perturb != 0 ? 1 : 2); test++) {
        const double G[4] = {1e-3, 4e-4, -3e-4, 2e-3};   /* du_i/dx_j, i + 2 j */
        const double a = 0.3, b = -0.2, c = 0.15;
        for (size_t j = 0; j < n; j++) {
            const int cc = fe_system_dof_comp(s, j);
            const double *x = fe_system_dof_xyz(s, j);
            double v = 0;
            if (test == 0) {
                if (cc <= 2) v = G[cc - 1] * x[0] + G[cc + 1] * x[1];
                if (cc == FE_RZ) v = 0.5 * (G[1] - G[2]);
            } else {
                if (cc == FE_UZ) v = 0.5 * (a * x[0] * x[0] + b * x[1] * x[1] + c * x[0] * x[1]);
                if (cc == FE_RX) v = b * x[1] + 0.5 * c * x[0];
                if (cc == FE_RY) v = -(a * x[0] + 0.5 * c * x[1]);
            }
            u[j] = v;
        }
        EXPECT_OK(ctx, fx_sparse_mult(fe_system_K(s), 0, 1.0, u, n, 0.0, f, n, 1, ctx));
        double worst = 0, fb = 0;
        for (size_t j = 0; j < n; j++) {
            const double *x = fe_system_dof_xyz(s, j);
            const int bnd = fabs(x[0]) < 1e-12 || fabs(x[0] - 0.6) < 1e-12 ||
                            fabs(x[1]) < 1e-12 || fabs(x[1] - 0.5) < 1e-12;
            if (bnd) fb = fmax(fb, fabs(f[j]));
            else worst = fmax(worst, fabs(f[j]));
        }
        EXPECT_NEAR(worst / fb, 0, 0, 1e-9);
        fprintf(stderr, "%s %s patch test (%s mesh): interior residual / boundary force "
                "%.1e\n", fe_elem_type_name(shells[k]), test ? "bending" : "membrane",
                perturb != 0 ? "distorted" : "rectangular", worst / fb);
    }
    free(u);
    free(f);
done:
    fe_system_destroy(&s, ctx);
    fe_model_destroy(&m);
}

/* Square plate a = 1, t = 0.01 (a/t = 100): lambda = omega a^2 sqrt(rho t / D).
 * Leissa (1969), nu = 0.3: SSSS 19.739, 49.348, 49.348, 78.957; CFFF
 * 3.4917, 8.5246, 21.429.  The lowest nmodes within tol. */
static void test_leissa(int k, int ne, int cantilever, double tol, int nmodes, fx_ctx *ctx)
{
    static const double ss[4] = {19.7392, 49.3480, 49.3480, 78.9568};
    static const double cf[3] = {3.4917, 8.5246, 21.429};
    const double a = 1, t = 0.01;
    const fet_grid g = {{ne, ne, 0}, {a, a, 0}, 0};
    fe_model *m = fet_shell_model(&g, topo[k], shells[k], &ALU, t, NULL, ctx);
    if (!m) return;
    for (size_t i = 0; i < fe_model_nnodes(m); i++) {
        const double *x = fe_model_node_xyz(m, i);
        const long id = fe_model_node_id(m, i);
        if (cantilever && x[0] == 0)
            EXPECT_OK(ctx, fe_model_add_spc(m, id, FE_DOFS_ALL, ctx));
        if (!cantilever && (x[0] == 0 || x[0] == a || x[1] == 0 || x[1] == a))
            EXPECT_OK(ctx, fe_model_add_spc(m, id, FE_DOF_BIT(FE_UZ), ctx));
    }
    if (!cantilever) {   /* in-plane rigid motions */
        EXPECT_OK(ctx, fe_model_add_spc(m, fet_gid(&g, 0, 0, 0),
                                        FE_DOF_BIT(FE_UX) | FE_DOF_BIT(FE_UY), ctx));
        EXPECT_OK(ctx, fe_model_add_spc(m, fet_gid(&g, 2 * ne, 0, 0), FE_DOF_BIT(FE_UY), ctx));
    }
    fe_system *s = NULL;
    EXPECT_OK(ctx, fe_assemble(m, NULL, &s, ctx));
    double *w = s ? fet_eigenvalues(s, ctx) : NULL;
    EXPECT(w != NULL);
    if (w) {
        const double D = ALU.E * t * t * t / (12 * (1 - ALU.nu * ALU.nu));
        const int nm = nmodes;
        double worst = 0;
        for (int q = 0; q < nm; q++) {
            const double lam = sqrt(w[q]) * a * a * sqrt(ALU.rho * t / D);
            const double want = cantilever ? cf[q] : ss[q];
            fprintf(stderr, "  mode %d: %.4f (Leissa %.4f)\n", q + 1, lam, want);
            EXPECT_NEAR(lam, want, tol, 0);
            worst = fmax(worst, fabs(lam - want) / want);
        }
        fprintf(stderr, "%s %dx%d %s plate (%zu DOF): worst error of the first %d vs "
                "Leissa %.2f%%\n", fe_elem_type_name(shells[k]), ne, ne,
                cantilever ? "cantilever" : "simply supported", fe_system_ndof(s), nm,
                100 * worst);
    }
    free(w);
    fe_system_destroy(&s, ctx);
    fe_model_destroy(&m);
}

/* Box tube L = 1, 0.05 x 0.05 mid-line, t = 2.5 mm, clamped at x = 0: the
 * first bending pair against Euler-Bernoulli with the shell's I = 2/3 b^3 t
 * + b t^3 / 6 and A = 4 b t. */
static void test_box_bar(int quadratic, int nx, int nside, fx_ctx *ctx)
{
    const double L = 1, b = 0.05, t = 0.0025;
    fe_model *m = fet_box_model(L, b, b, t, nx, nside, nside, quadratic, &ALU, ctx);
    if (!m) return;
    fet_clamp_x0(m, ctx);
    fe_system *s = NULL;
    EXPECT_OK(ctx, fe_assemble(m, NULL, &s, ctx));
    const double I = 2.0 / 3 * b * b * b * t + b * t * t * t / 6, A = 4 * b * t;
    const double err = fet_bending_pair(s, L, ALU.E * I, ALU.rho * A, ctx);
    if (s)
        fprintf(stderr, "%s box bar %d x %d per side (%zu DOF): first bending %.2f%% from "
                "Euler-Bernoulli\n", quadratic ? "S8" : "S4", nx, nside, fe_system_ndof(s),
                100 * err);
    fe_system_destroy(&s, ctx);
    fe_model_destroy(&m);
}

int main(void)
{
    fx_ctx *ctx = fx_ctx_create();
    for (int k = 0; k < 3; k++) {
        test_rigid_and_mass(k, ctx);
        test_patch(k, 0.15, ctx);
    }
    test_patch(2, 0, ctx);
    test_leissa(1, 16, 0, 0.02, 4, ctx);
    test_leissa(1, 12, 1, 0.02, 3, ctx);
    test_leissa(2, 6, 0, 0.02, 4, ctx);
    test_leissa(2, 6, 1, 0.02, 3, ctx);
    /* S3 (MITC3) is stiffer: the first mode only, within 5% */
    test_leissa(0, 12, 0, 0.05, 1, ctx);
    test_box_bar(0, 20, 2, ctx);
    test_box_bar(1, 10, 1, ctx);
    fx_ctx_destroy(&ctx);
    return fx_test_done("test_fe_shell");
}
