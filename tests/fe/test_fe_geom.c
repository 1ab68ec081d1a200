/* Geometric stiffness of trusses and beams (fe_assemble_geometric) against
 * closed-form buckling loads: the prestress of a static solve of a unit
 * axial load, then K x = lambda (-K_sigma) x.
 * - pinned Euler column, planar and spatial Euler-Bernoulli beams:
 *   P_cr = pi^2 E I / L^2; cubic Hermite elements with the consistent
 *   geometric stiffness converge from above as h^4 (5.1e-4, 3.3e-5, 2.1e-6
 *   at 4, 8, 16 elements: 16x per halving);
 * - spatial beam with Iy = 5 Iz: the next loads 4 P_cr (second mode,
 *   same plane) and 5 P_cr (the stiffer plane);
 * - Timoshenko column (P_E / kGA = 0.31): Engesser's P_cr = P_E / (1 + P_E /
 *   (k G A)), converging from above as h^2 (5.8e-4 at 16 elements, 1.4e-4
 *   at 32);
 * - a rigid bar (truss) propped by a lateral spring k at its top: P_cr = k L
 *   exactly (no discretisation);
 * - one distorted element of each continuum type (C3D4 C3D10 C3D8 C3D8I
 *   C3D20 C3D20R C3D6 C3D15, CPS4 CPS8 CPE3) and flat shell (S3 S4 S8) in
 *   the stress S of a linear displacement field eps x: for any two linear
 *   fields v = A x, w = B x, v' K_sigma w = V sum_kl S_kl A_k . B_l (A_k
 *   the column k), exactly (to 1e-12), since isoparametric elements
 *   interpolate linear fields and their stress exactly (the incompatible
 *   modes stay at zero: the patch test). */
#include "fe_test_util.h"

/* Lowest nw buckling loads of the system (load case f over its equations)
 * into lam; returns the largest |N| of the prestress. */
static double buckling(const fe_system *s, const double *f, int nw, double *lam, fx_ctx *ctx)
{
    const size_t n = fe_system_ndof(s);
    double *u = malloc(n * sizeof *u), *K = NULL, *G = NULL, *w = malloc(n * sizeof *w);
    cholmod_sparse *Kg = NULL;
    double nmax = 0;
    for (int k = 0; k < nw; k++) lam[k] = NAN;
    if (!u || !w) goto done;
    memcpy(u, f, n * sizeof *u);
    EXPECT_OK(ctx, fet_solve(s, u, ctx));
    EXPECT_OK(ctx, fe_assemble_geometric(s, u, &Kg, &nmax, ctx));
    if (!Kg) goto done;
    EXPECT_OK(ctx, fx_sparse_to_dense(Kg, &G, ctx));
    EXPECT_OK(ctx, fx_sparse_to_dense(fe_system_K(s), &K, ctx));
    if (!G || !K) goto done;
    double asym = 0, gmax = 0;
    for (size_t j = 0; j < n; j++)
        for (size_t i = 0; i < n; i++) {
            asym = fmax(asym, fabs(G[i + n * j] - G[j + n * i]));
            gmax = fmax(gmax, fabs(G[i + n * j]));
        }
    for (size_t k = 0; k < n * n; k++) G[k] = -G[k];
    EXPECT(asym <= 1e-12 * gmax);
    /* -K_sigma x = mu K x: mu = 1 / lambda, the largest first */
    EXPECT_OK(ctx, fx_dense_sygv(n, G, n, K, n, w, ctx));
    for (int k = 0; k < nw; k++) lam[k] = 1 / w[n - 1 - k];
done:
    fx_sparse_free(&Kg, ctx);
    free(u);
    free(K);
    free(G);
    free(w);
    return nmax;
}

/* A line of ne elements from the origin along d, length L. */
static fe_model *column(int dim, fe_elem_type t, const fe_section *sec0, int ne,
                        const double d[3], double L, fx_ctx *ctx)
{
    fe_model *m = NULL;
    EXPECT_OK(ctx, fe_model_create(&m, dim, ctx));
    fe_material mat = {"steel", 2.1e11, 0.3, 7800};
    int im, is;
    EXPECT_OK(ctx, fe_model_add_material(m, &mat, &im, ctx));
    fe_section sec = *sec0;
    sec.material = im;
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

/* Pinned planar column along y (the element frames turned by 90 degrees),
 * unit compression at the top. */
static void test_planar_euler(fx_ctx *ctx)
{
    const double L = 3, I = 2e-6, E = 2.1e11, Pe = M_PI * M_PI * E * I / (L * L);
    const fe_section sec = {.name = "c", .kind = FE_SEC_BEAM, .area = 1e-3, .Iz = I};
    double err[3];
    for (int r = 0; r < 3; r++) {
        const int ne = 4 << r;
        fe_model *m = column(2, FE_BEAM2, &sec, ne, (double[3]){0, 1, 0}, L, ctx);
        EXPECT_OK(ctx, fe_model_add_spc(m, 1, FE_DOF_BIT(FE_UX) | FE_DOF_BIT(FE_UY), ctx));
        EXPECT_OK(ctx, fe_model_add_spc(m, ne + 1, FE_DOF_BIT(FE_UX), ctx));
        fe_system *s = NULL;
        EXPECT_OK(ctx, fe_assemble(m, NULL, &s, ctx));
        if (!s) {
            fe_model_destroy(&m);
            return;
        }
        double *f = calloc(fe_system_ndof(s), sizeof *f), lam[1];
        f[fe_system_find_dof(s, ne + 1, FE_UY)] = -1;
        const double N = buckling(s, f, 1, lam, ctx);
        EXPECT_NEAR(N, 1, 1e-10, 0);
        err[r] = lam[0] / Pe - 1;
        printf("planar pinned column, %2d B23: P_cr / (pi^2 EI/L^2) - 1 = %.3e\n", ne, err[r]);
        free(f);
        fe_system_destroy(&s, ctx);
        fe_model_destroy(&m);
    }
    EXPECT(err[0] > 0 && err[1] > 0 && err[2] > 0);          /* from above */
    EXPECT(err[2] < 1e-4);
    EXPECT_NEAR(err[0] / err[1], 16, 0.05, 0);                /* h^4 */
    EXPECT_NEAR(err[1] / err[2], 16, 0.05, 0);
}

/* Spatial pinned column along x, Iy = 5 Iz: the lowest three loads are
 * P_cr, 4 P_cr (both bending in x-y) and 5 P_cr (x-z). */
static void test_spatial_euler(fx_ctx *ctx)
{
    const double L = 2, I = 1e-6, E = 2.1e11, Pe = M_PI * M_PI * E * I / (L * L);
    const int ne = 16;
    fe_section sec = {.name = "c", .kind = FE_SEC_BEAM, .area = 1e-3, .Iz = I, .Iy = 5 * I,
                      .J = 2 * I};
    sec.orient[1] = 1;
    fe_model *m = column(3, FE_BEAM2, &sec, ne, (double[3]){1, 0, 0}, L, ctx);
    EXPECT_OK(ctx, fe_model_add_spc(m, 1, FE_DOFS_TRANS | FE_DOF_BIT(FE_RX), ctx));
    EXPECT_OK(ctx, fe_model_add_spc(m, ne + 1, FE_DOF_BIT(FE_UY) | FE_DOF_BIT(FE_UZ), ctx));
    fe_system *s = NULL;
    EXPECT_OK(ctx, fe_assemble(m, NULL, &s, ctx));
    if (s) {
        double *f = calloc(fe_system_ndof(s), sizeof *f), lam[3];
        f[fe_system_find_dof(s, ne + 1, FE_UX)] = -1;
        buckling(s, f, 3, lam, ctx);
        printf("spatial pinned column, 16 B31: P_cr / pi^2 EI_z/L^2 = %.6f %.6f %.6f\n",
               lam[0] / Pe, lam[1] / Pe, lam[2] / Pe);
        EXPECT_NEAR(lam[0] / Pe, 1, 2e-5, 0);
        EXPECT_NEAR(lam[1] / Pe, 4, 4 * 4e-4, 0);
        EXPECT_NEAR(lam[2] / Pe, 5, 5 * 2e-5, 0);
        free(f);
    }
    fe_system_destroy(&s, ctx);
    fe_model_destroy(&m);
}

/* A stubby Timoshenko column: shear lowers the load to Engesser's. */
static void test_timoshenko(fx_ctx *ctx)
{
    const double L = 1, A = 0.02, I = 2e-4, E = 2.1e11, G = E / 2.6, k = 5. / 6;
    const double Pe = M_PI * M_PI * E * I / (L * L), Pen = Pe / (1 + Pe / (k * G * A));
    fe_section sec = {.name = "c", .kind = FE_SEC_BEAM, .area = A, .Iz = I, .Iy = 3 * I,
                      .J = 2 * I, .ky = k, .kz = k};
    sec.orient[1] = 1;
    double err[2] = {NAN, NAN};
    for (int r = 0; r < 2; r++) {
        const int ne = 16 << r;
        fe_model *m = column(3, FE_BEAM2_TIM, &sec, ne, (double[3]){1, 0, 0}, L, ctx);
        EXPECT_OK(ctx, fe_model_add_spc(m, 1, FE_DOFS_TRANS | FE_DOF_BIT(FE_RX), ctx));
        EXPECT_OK(ctx, fe_model_add_spc(m, ne + 1, FE_DOF_BIT(FE_UY) | FE_DOF_BIT(FE_UZ),
                                        ctx));
        fe_system *s = NULL;
        EXPECT_OK(ctx, fe_assemble(m, NULL, &s, ctx));
        if (s) {
            double *f = calloc(fe_system_ndof(s), sizeof *f), lam[1];
            f[fe_system_find_dof(s, ne + 1, FE_UX)] = -1;
            buckling(s, f, 1, lam, ctx);
            err[r] = lam[0] / Pen - 1;
            printf("Timoshenko column, %d B31: P_cr / Engesser - 1 = %.3e (Euler: %.4f)\n",
                   ne, err[r], Pe / Pen - 1);
            free(f);
        }
        fe_system_destroy(&s, ctx);
        fe_model_destroy(&m);
    }
    EXPECT(err[0] > 0 && err[0] < 1e-3 && err[1] > 0 && err[1] < 2e-4);
    EXPECT_NEAR(err[0] / err[1], 4, 0.05, 0);                 /* h^2 */
}

/* One truss from a pin at the origin to (L cos a, L sin a), a grounded
 * spring k across it at the top, compressed along its axis: P_cr = k L. */
static void test_truss_spring(fx_ctx *ctx)
{
    const double L = 1.5, k = 3e5, a = 0.4, c = cos(a), sn = sin(a);
    fe_model *m = NULL;
    EXPECT_OK(ctx, fe_model_create(&m, 2, ctx));
    fe_material mat = {"steel", 2.1e11, 0.3, 7800};
    fe_section sec = {.name = "t", .kind = FE_SEC_TRUSS, .area = 1e-4};
    int im, is;
    EXPECT_OK(ctx, fe_model_add_material(m, &mat, &im, ctx));
    sec.material = im;
    EXPECT_OK(ctx, fe_model_add_section(m, &sec, &is, ctx));
    EXPECT_OK(ctx, fe_model_add_node(m, 1, 0, 0, 0, ctx));
    EXPECT_OK(ctx, fe_model_add_node(m, 2, L * c, L * sn, 0, ctx));
    EXPECT_OK(ctx, fe_model_add_element(m, 1, FE_TRUSS2, (const long[2]){1, 2}, is, ctx));
    /* an axial spring (SPRINGA) from the top across the bar to a fixed node */
    EXPECT_OK(ctx, fe_model_add_node(m, 3, L * c - 0.5 * sn, L * sn + 0.5 * c, 0, ctx));
    EXPECT_OK(ctx, fe_model_add_spring(m, 2, 0, 3, 0, k, ctx));
    EXPECT_OK(ctx, fe_model_add_spc(m, 1, FE_DOF_BIT(FE_UX) | FE_DOF_BIT(FE_UY), ctx));
    EXPECT_OK(ctx, fe_model_add_spc(m, 3, FE_DOF_BIT(FE_UX) | FE_DOF_BIT(FE_UY), ctx));
    fe_system *s = NULL;
    EXPECT_OK(ctx, fe_assemble(m, NULL, &s, ctx));
    if (s) {
        double *f = calloc(fe_system_ndof(s), sizeof *f), lam[1];
        f[fe_system_find_dof(s, 2, FE_UX)] = -c;
        f[fe_system_find_dof(s, 2, FE_UY)] = -sn;
        buckling(s, f, 1, lam, ctx);
        printf("propped truss: P_cr / (k L) = %.12f\n", lam[0] / (k * L));
        EXPECT_NEAR(lam[0], k * L, 1e-9, 0);
        free(f);
    }
    fe_system_destroy(&s, ctx);
    fe_model_destroy(&m);
}

/* Natural node coordinates of type t (Abaqus order) into xi; returns the
 * node count. */
static int natural_nodes(fe_elem_type t, double (*xi)[3])
{
    static const signed char h20[20][3] = {
        {-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1}, {-1, -1, 1}, {1, -1, 1}, {1, 1, 1},
        {-1, 1, 1},   {0, -1, -1}, {1, 0, -1}, {0, 1, -1},  {-1, 0, -1}, {0, -1, 1}, {1, 0, 1},
        {0, 1, 1},    {-1, 0, 1},  {-1, -1, 0}, {1, -1, 0}, {1, 1, 0},   {-1, 1, 0}};
    static const signed char q8[8][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1},
                                         {0, -1},  {1, 0},  {0, 1}, {-1, 0}};
    static const double tet[10][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1},
                                      {.5, 0, 0}, {.5, .5, 0}, {0, .5, 0},
                                      {0, 0, .5}, {.5, 0, .5}, {0, .5, .5}};
    static const double tri[6][2] = {{0, 0}, {1, 0}, {0, 1}, {.5, 0}, {.5, .5}, {0, .5}};
    const int nn = fe_elem_type_nnodes(t);
    for (int a = 0; a < nn; a++) {
        double *x = xi[a];
        x[0] = x[1] = x[2] = 0;
        switch (t) {
        case FE_HEX8: case FE_HEX8I: case FE_HEX20: case FE_HEX20R:
            for (int k = 0; k < 3; k++) x[k] = h20[a][k];
            break;
        case FE_Q4: case FE_Q8: case FE_S4: case FE_S8:
            x[0] = q8[a][0], x[1] = q8[a][1];
            break;
        case FE_T3: case FE_S3:
            x[0] = tri[a][0], x[1] = tri[a][1];
            break;
        case FE_TET4: case FE_TET10:
            for (int k = 0; k < 3; k++) x[k] = tet[a][k];
            break;
        default: {                      /* wedges: corners, mid-sides, verticals */
            static const int edge[3][2] = {{0, 1}, {1, 2}, {2, 0}};
            if (a < 6) {
                x[0] = tri[a % 3][0], x[1] = tri[a % 3][1], x[2] = a < 3 ? -1 : 1;
            } else if (a < 12) {
                const int v = (a - 6) % 3;
                for (int k = 0; k < 2; k++)
                    x[k] = (tri[edge[v][0]][k] + tri[edge[v][1]][k]) / 2;
                x[2] = a < 9 ? -1 : 1;
            } else {
                x[0] = tri[a - 12][0], x[1] = tri[a - 12][1];
            }
        }
        }
    }
    return nn;
}

/* v' K_sigma w of one element of type t against the closed form. */
static void uniform_stress(fe_elem_type t, fe_section_kind kind, fx_ctx *ctx)
{
    const double E = 2e11, nu = 0.3, rho = 7800, th = 0.01;
    const int planar = kind == FE_SEC_PLANE_STRESS || kind == FE_SEC_PLANE_STRAIN;
    const int shell = kind == FE_SEC_SHELL, flat = planar || shell;
    double xi[20][3];
    const int nn = natural_nodes(t, xi);
    fe_model *m = NULL;
    EXPECT_OK(ctx, fe_model_create(&m, planar ? 2 : 3, ctx));
    fe_material mat = {"steel", E, nu, rho};
    int im, is;
    EXPECT_OK(ctx, fe_model_add_material(m, &mat, &im, ctx));
    fe_section sec = {.name = "s", .kind = kind, .material = im, .thickness = th};
    EXPECT_OK(ctx, fe_model_add_section(m, &sec, &is, ctx));
    /* an affine map and a fixed small distortion of every node */
    static const double A[3][3] = {{0.9, 0.2, 0.1}, {-0.1, 1.1, 0.15}, {0.05, -0.2, 0.8}};
    long ids[20];
    for (int a = 0; a < nn; a++) {
        double x[3];
        for (int i = 0; i < 3; i++) {
            x[i] = 0.03 * sin(3.1 * a + 1.7 * i);
            for (int k = 0; k < 3; k++) x[i] += A[i][k] * xi[a][k];
        }
        if (flat) x[2] = 0;
        ids[a] = a + 1;
        EXPECT_OK(ctx, fe_model_add_node(m, a + 1, x[0], x[1], x[2], ctx));
    }
    EXPECT_OK(ctx, fe_model_add_element(m, 1, t, ids, is, ctx));
    fe_system *s = NULL;
    EXPECT_OK(ctx, fe_assemble(m, NULL, &s, ctx));
    if (!s) {
        fe_model_destroy(&m);
        return;
    }
    /* strain eps (in-plane only for plane elements and shells), its stress */
    double eps[3][3] = {{1e-3, 2e-4, -3e-4}, {2e-4, -5e-4, 1e-4}, {-3e-4, 1e-4, 7e-4}};
    double S[3][3] = {{0}};
    if (flat) {
        eps[0][2] = eps[2][0] = eps[1][2] = eps[2][1] = eps[2][2] = 0;
        const double c = kind == FE_SEC_PLANE_STRAIN ? 0 : 1;
        /* plane stress: E/(1-nu^2); plane strain: lambda + 2 mu, lambda */
        const double lam = c ? E * nu / (1 - nu * nu) : E * nu / ((1 + nu) * (1 - 2 * nu));
        const double mu = E / (2 * (1 + nu)), tr = eps[0][0] + eps[1][1];
        for (int i = 0; i < 2; i++)
            for (int j = 0; j < 2; j++) S[i][j] = (i == j) * lam * tr + 2 * mu * eps[i][j];
    } else {
        const double lam = E * nu / ((1 + nu) * (1 - 2 * nu)), mu = E / (2 * (1 + nu));
        const double tr = eps[0][0] + eps[1][1] + eps[2][2];
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) S[i][j] = (i == j) * lam * tr + 2 * mu * eps[i][j];
    }
    static const double Av[3][3] = {{0.3, -1.2, 0.5}, {0.7, 0.2, -0.4}, {-0.6, 0.9, 1.1}};
    static const double Bv[3][3] = {{-0.8, 0.1, 0.6}, {0.4, -0.3, 0.2}, {1.0, 0.5, -0.7}};
    const size_t n = fe_system_ndof(s);
    double *u = calloc(n, sizeof *u), *v = calloc(n, sizeof *v), *w = calloc(n, sizeof *w);
    double *tx = calloc(n, sizeof *tx);
    for (size_t j = 0; j < n; j++) {
        const int c = fe_system_dof_comp(s, j);
        const double *x = fe_system_dof_xyz(s, j);
        if (c > 3) continue;                    /* shells: no rotation */
        for (int k = 0; k < 3; k++) {
            u[j] += eps[c - 1][k] * x[k];
            v[j] += Av[c - 1][k] * x[k];
            w[j] += Bv[c - 1][k] * x[k];
        }
        tx[j] = c == 1;
    }
    const double V = fet_quad(fe_system_M(s), tx, tx, ctx) / (rho * (flat ? th : 1));
    double want = 0;
    for (int k = 0; k < 3; k++)
        for (int l = 0; l < 3; l++) {
            double d = 0;
            for (int c = 0; c < (planar ? 2 : 3); c++) d += Av[c][k] * Bv[c][l];
            want += S[k][l] * d;
        }
    want *= V * (flat ? th : 1);
    cholmod_sparse *Kg = NULL;
    EXPECT_OK(ctx, fe_assemble_geometric(s, u, &Kg, NULL, ctx));
    if (Kg) {
        const double got = fet_quad(Kg, v, w, ctx), back = fet_quad(Kg, w, v, ctx);
        printf("uniform stress, one %-6s: v' K_sigma w = %.15g, want %.15g (%.1e)\n",
               fe_elem_type_name(t), got, want, fabs(got / want - 1));
        EXPECT_NEAR(got, want, 1e-12, 0);
        EXPECT_NEAR(back, want, 1e-12, 0);
    }
    fx_sparse_free(&Kg, ctx);
    free(u);
    free(v);
    free(w);
    free(tx);
    fe_system_destroy(&s, ctx);
    fe_model_destroy(&m);
}

static void test_uniform_stress(fx_ctx *ctx)
{
    static const fe_elem_type solid[] = {FE_TET4, FE_TET10, FE_HEX8, FE_HEX8I,
                                         FE_HEX20, FE_HEX20R, FE_WEDGE6, FE_WEDGE15};
    for (size_t k = 0; k < sizeof solid / sizeof solid[0]; k++)
        uniform_stress(solid[k], FE_SEC_SOLID, ctx);
    uniform_stress(FE_Q4, FE_SEC_PLANE_STRESS, ctx);
    uniform_stress(FE_Q8, FE_SEC_PLANE_STRESS, ctx);
    uniform_stress(FE_T3, FE_SEC_PLANE_STRAIN, ctx);
    uniform_stress(FE_S3, FE_SEC_SHELL, ctx);
    uniform_stress(FE_S4, FE_SEC_SHELL, ctx);
    uniform_stress(FE_S8, FE_SEC_SHELL, ctx);
}

int main(void)
{
    fx_ctx *ctx = fx_ctx_create();
    test_planar_euler(ctx);
    test_spatial_euler(ctx);
    test_timoshenko(ctx);
    test_truss_spring(ctx);
    test_uniform_stress(ctx);
    fx_ctx_destroy(&ctx);
    return fx_test_done("fe_geom");
}
