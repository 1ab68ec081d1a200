/* Plane (T3 Q4 T6 Q8) and solid (tet4 tet10 hex8 hex8i hex20 hex20r wedge6
 * wedge15) elements: rigid
 * motions have zero strain energy, the patch test (a linear displacement
 * field leaves the interior nodes in equilibrium on a distorted mesh), mass
 * = rho x volume in every direction, inverted elements are refused, an
 * in-plane cantilever against beam theory on a coarse mesh, and the first
 * bending frequency of a slender solid bar against Euler-Bernoulli. */
#include "fe_test_mesh.h"
#include "fe_test_util.h"

static const double E = 7e10, NU = 0.3, RHO = 2700, TH = 0.01;

static const fe_elem_type all_types[12] = {FE_T3, FE_Q4, FE_T6, FE_Q8,
                                           FE_TET4, FE_TET10, FE_HEX8, FE_HEX20,
                                           FE_HEX8I, FE_HEX20R, FE_WEDGE6, FE_WEDGE15};

static int is_solid(fe_elem_type t) { return t >= FE_TET4; }

/* The mesh topology of a type (formulations of one shape share it). */
static fe_elem_type topology(fe_elem_type t)
{
    return t == FE_HEX8I ? FE_HEX8 : t == FE_HEX20R ? FE_HEX20 : t;
}

static fe_model *grid_model(fe_elem_type t, const fet_grid *g, int strain, fx_ctx *ctx)
{
    fe_model *m = NULL;
    const int dim = is_solid(t) ? 3 : 2;
    if (fe_model_create(&m, dim, ctx)) return NULL;
    fe_material mat = {"alu", E, NU, RHO};
    int im, is;
    fe_section sec = {.name = "s", .kind = dim == 3 ? FE_SEC_SOLID
                                        : strain ? FE_SEC_PLANE_STRAIN : FE_SEC_PLANE_STRESS,
                      .thickness = TH};
    if (fe_model_add_material(m, &mat, &im, ctx)) goto fail;
    sec.material = im;
    if (fe_model_add_section(m, &sec, &is, ctx) || fet_mesh_as(m, g, topology(t), t, is, ctx) < 0)
        goto fail;
    return m;
fail:
    fe_model_destroy(&m);
    return NULL;
}

/* Rigid motions, mass, and the patch test on a distorted 3 x 3 (x 3) grid. */
static void test_patch(fe_elem_type t, int strain, fx_ctx *ctx)
{
    const int dim = is_solid(t) ? 3 : 2;
    const fet_grid g = {{3, 3, dim == 3 ? 3 : 0}, {1.0, 0.8, 0.6}, 0.2};
    fe_model *m = grid_model(t, &g, strain, ctx);
    EXPECT(m != NULL);
    if (!m) return;
    fe_system *s = NULL;
    EXPECT_OK(ctx, fe_assemble(m, NULL, &s, ctx));
    if (!s) goto done;
    const size_t n = fe_system_ndof(s);
    const cholmod_sparse *K = fe_system_K(s), *M = fe_system_M(s);
    double *u = malloc(n * sizeof *u), *f = malloc(n * sizeof *f);
    const double kmax = fx_sparse_maxabs(K);
    const double vol = g.L[0] * g.L[1] * (dim == 3 ? g.L[2] : TH);
    /* rigid motions: zero forces; translations carry the whole mass */
    for (int k = 0; k < 6; k++) {
        if (dim == 2 && (k == 2 || k == 3 || k == 4)) continue;
        fet_rigid(s, k, u);
        EXPECT_NEAR(fet_resid(K, u, ctx) / kmax, 0, 0, 1e-12);
        if (k < dim) EXPECT_NEAR(fet_quad(M, u, u, ctx), RHO * vol, 1e-12, 0);
    }
    /* patch test: u = a + G x with a full gradient G */
    const double G[9] = {1e-3, -4e-4, 2e-4, 3e-4, 2e-3, -1e-4, -2e-4, 5e-4, -1e-3};
    for (size_t j = 0; j < n; j++) {
        const int c = fe_system_dof_comp(s, j) - 1;
        const double *x = fe_system_dof_xyz(s, j);
        u[j] = 1e-3 * (c + 1);
        for (int d = 0; d < dim; d++) u[j] += G[c + 3 * d] * x[d];
    }
    EXPECT_OK(ctx, fx_sparse_mult(K, 0, 1.0, u, n, 0.0, f, n, 1, ctx));
    double worst = 0, fmaxb = 0;
    for (size_t j = 0; j < n; j++) {
        const double *x = fe_system_dof_xyz(s, j);
        int boundary = 0;
        for (int d = 0; d < dim; d++)
            boundary |= fabs(x[d]) < 1e-12 || fabs(x[d] - g.L[d]) < 1e-12;
        if (boundary) fmaxb = fmax(fmaxb, fabs(f[j]));
        else worst = fmax(worst, fabs(f[j]));
    }
    EXPECT(fmaxb > 0);
    EXPECT_NEAR(worst / fmaxb, 0, 0, 1e-10);
    fprintf(stderr, "%s%s: patch-test interior residual / boundary force %.1e\n",
            fe_elem_type_name(t), strain ? " (plane strain)" : "", worst / fmaxb);
    /* lumped masses keep the total too */
    for (int kind = FE_MASS_ROWSUM; kind <= FE_MASS_HRZ; kind++) {
        fe_system *sl = NULL;
        fe_assemble_opts o = {.mass = (fe_mass_kind)kind};
        EXPECT_OK(ctx, fe_assemble(m, &o, &sl, ctx));
        if (!sl) continue;
        for (int k = 0; k < dim; k++) {
            fet_rigid(sl, k, u);
            EXPECT_NEAR(fet_quad(fe_system_M(sl), u, u, ctx), RHO * vol, 1e-12, 0);
        }
        /* HRZ keeps every diagonal positive (row-sum does not for T6/tet10) */
        if (kind == FE_MASS_HRZ)
            for (size_t j = 0; j < n; j++)
                EXPECT(fx_sparse_get(fe_system_M(sl), (fx_idx)j, (fx_idx)j) > 0);
        fe_system_destroy(&sl, ctx);
    }
    free(u);
    free(f);
done:
    fe_system_destroy(&s, ctx);
    fe_model_destroy(&m);
}

/* An element turned inside out is refused, naming it. */
static void test_inverted(fe_elem_type t, fx_ctx *ctx)
{
    const int dim = is_solid(t) ? 3 : 2;
    const fet_grid g = {{1, 1, dim == 3 ? 1 : 0}, {1, 1, 1}, 0};
    fe_model *m = grid_model(t, &g, 0, ctx);
    if (!m) return;
    /* mirror the model: every element's orientation flips */
    fe_model *mm = NULL;
    EXPECT_OK(ctx, fe_model_create(&mm, dim, ctx));
    for (size_t i = 0; i < fe_model_nnodes(m); i++) {
        const double *x = fe_model_node_xyz(m, i);
        EXPECT_OK(ctx, fe_model_add_node(mm, fe_model_node_id(m, i), -x[0], x[1], x[2], ctx));
    }
    EXPECT_OK(ctx, fe_model_add_material(mm, fe_model_material(m, 0), NULL, ctx));
    EXPECT_OK(ctx, fe_model_add_section(mm, fe_model_section(m, 0), NULL, ctx));
    for (size_t e = 0; e < fe_model_nelements(m); e++) {
        fe_element_view v;
        fe_model_element(m, e, &v);
        EXPECT_OK(ctx, fe_model_add_element(mm, v.id, v.type, v.nodes, v.section, ctx));
    }
    fe_system *s = NULL;
    EXPECT(fe_assemble(mm, NULL, &s, ctx) == FX_EINVAL);
    EXPECT(s == NULL);
    EXPECT_STR_CONTAINS(fx_ctx_status(ctx)->msg, "element 1 (");
    EXPECT_STR_CONTAINS(fx_ctx_status(ctx)->msg, "non-positive Jacobian");
    fx_ctx_clear(ctx);
    fe_model_destroy(&mm);
    fe_model_destroy(&m);
}

/* Plane-stress cantilever L x h (10 x 1), clamped at x = 0, parabolic shear
 * P at x = L.  Reference: Timoshenko beam theory, PL^3 / (3EI) + PL / (k G A),
 * k = 5/6.  Coarse meshes: 10 x 2 (Q4), 5 x 1 (Q8). */
static void test_plane_cantilever(fe_elem_type t, int nx, int ny, fx_ctx *ctx)
{
    const double L = 10, h = 1, P = 1e3;
    const fet_grid g = {{nx, ny, 0}, {L, h, 0}, 0};
    fe_model *m = grid_model(t, &g, 0, ctx);
    if (!m) return;
    fet_clamp_x0(m, ctx);
    fe_system *s = NULL;
    EXPECT_OK(ctx, fe_assemble(m, NULL, &s, ctx));
    if (!s) goto done;
    const size_t n = fe_system_ndof(s);
    double *f = calloc(n, sizeof *f);
    /* consistent nodal loads of tau(y) = 3P/(2 h t) (1 - 4 (y - h/2)^2 / h^2)
     * on the tip edge, element edge by element edge (3-point Gauss) */
    const int quad = t == FE_Q8 || t == FE_T6;
    for (int e = 0; e < ny; e++) {
        const double y0 = h * e / ny, y1 = h * (e + 1) / ny;
        const long base = 2 * nx;   /* refined grid column of the tip */
        const long ids[3] = {fet_gid(&g, (int)base, 2 * e, 0), fet_gid(&g, (int)base, 2 * e + 1, 0),
                             fet_gid(&g, (int)base, 2 * e + 2, 0)};
        static const double gp[3] = {-0.77459666924148338, 0, 0.77459666924148338};
        static const double gw[3] = {5. / 9, 8. / 9, 5. / 9};
        for (int q = 0; q < 3; q++) {
            const double r = gp[q], y = (y0 + y1) / 2 + r * (y1 - y0) / 2;
            const double tau = 1.5 * P / (h * TH) * (1 - 4 * (y - h / 2) * (y - h / 2) / (h * h));
            const double wq = gw[q] * (y1 - y0) / 2 * TH * tau;
            const double N[3] = {quad ? r * (r - 1) / 2 : (1 - r) / 2, quad ? 1 - r * r : 0,
                                 quad ? r * (r + 1) / 2 : (1 + r) / 2};
            for (int a = 0; a < 3; a++)
                if (N[a] != 0) f[fe_system_find_dof(s, ids[a], FE_UY)] += wq * N[a];
        }
    }
    EXPECT_OK(ctx, fet_solve(s, f, ctx));
    const fx_idx tip = fe_system_find_dof(s, fet_gid(&g, 2 * nx, ny, 0), FE_UY);
    const double I = TH * h * h * h / 12, G = E / (2 * (1 + NU));
    const double want = P * L * L * L / (3 * E * I) + P * L / (5. / 6 * G * h * TH);
    EXPECT_NEAR(f[tip], want, 0.02, 0);
    fprintf(stderr, "%s cantilever %d x %d: tip deflection error vs Timoshenko beam %.2f%%\n",
            fe_elem_type_name(t), nx, ny, 100 * (f[tip] - want) / want);
    free(f);
done:
    fe_system_destroy(&s, ctx);
    fe_model_destroy(&m);
}

/* Slender solid bar 1 x 0.05 x 0.05, clamped at x = 0: the first bending
 * pair against Euler-Bernoulli 1.8751^2 sqrt(EI / (rho A L^4)), and the
 * first torsion-free axial check is left to the beam tests. */
static void test_solid_bar(fe_elem_type t, int nx, int nyz, fx_ctx *ctx)
{
    const double L = 1, a = 0.05;
    const fet_grid g = {{nx, nyz, nyz}, {L, a, a}, 0};
    fe_model *m = grid_model(t, &g, 0, ctx);
    if (!m) return;
    fet_clamp_x0(m, ctx);
    fe_system *s = NULL;
    EXPECT_OK(ctx, fe_assemble(m, NULL, &s, ctx));
    const double err = fet_bending_pair(s, L, E * a * a * a * a / 12, RHO * a * a, ctx);
    if (s)
        fprintf(stderr, "%s bar %d x %d x %d (%zu DOF): first bending %.2f%% from "
                "Euler-Bernoulli\n", fe_elem_type_name(t), nx, nyz, nyz, fe_system_ndof(s),
                100 * err);
    fe_system_destroy(&s, ctx);
    fe_model_destroy(&m);
}

int main(void)
{
    fx_ctx *ctx = fx_ctx_create();
    for (int k = 0; k < 12; k++) {
        test_patch(all_types[k], 0, ctx);
        test_inverted(all_types[k], ctx);
    }
    test_patch(FE_Q4, 1, ctx);
    test_patch(FE_T6, 1, ctx);
    test_plane_cantilever(FE_Q4, 10, 2, ctx);
    test_plane_cantilever(FE_Q8, 5, 1, ctx);
    test_plane_cantilever(FE_T6, 10, 2, ctx);
    test_solid_bar(FE_HEX8I, 20, 2, ctx);
    test_solid_bar(FE_HEX20, 10, 1, ctx);
    test_solid_bar(FE_TET10, 10, 1, ctx);
    fx_ctx_destroy(&ctx);
    return fx_test_done("test_fe_continuum");
}
