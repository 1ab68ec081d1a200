/* Craig-Bampton with fixed-interface modes (the eigensolver over the same
 * K_ii factor as the constraint modes):
 *  - with every interior mode kept the reduction is exact: its eigenvalues
 *    are the full model's (dense LAPACK) to round-off;
 *  - Rayleigh-Ritz: with the same DOFs fixed, every reduced eigenvalue is
 *    an upper bound of the full one and the error falls as modes are added;
 *  - a cantilever reduced with its clamp as interface reproduces the
 *    Euler-Bernoulli frequencies (beta_k L = 1.87510, 4.69409, 7.85476,
 *    10.99554, 14.13717; f = (beta L)^2 / (2 pi L^2) sqrt(E I / (rho A))). */
#include <stdlib.h>
#include <unistd.h>

#include "flexcms/reduce.h"
#include "red_models.h"

static const beam_props steel = {2.1e11, 1e-4, 1e-8, 7850};

static void test_exact_and_bounds(fx_ctx *ctx)
{
    fe_model *geo = NULL;
    const double x0[2] = {0, 0};
    fe_system *sys = beam_system(&geo, 8, 2.0, x0, 1, 0, &steel, ctx);
    if (!sys) return;
    const size_t n = fe_system_ndof(sys);
    const char *spec[] = {"ENDS"};
    fx_idx *beq = NULL;
    size_t nb = 0;
    EXPECT_OK(ctx, red_select_dofs(sys, spec, 1, "interface", &beq, &nb, ctx));
    double *Kd = NULL, *Md = NULL;
    EXPECT_OK(ctx, fx_sparse_to_dense(fe_system_K(sys), &Kd, ctx));
    EXPECT_OK(ctx, fx_sparse_to_dense(fe_system_M(sys), &Md, ctx));
    /* The root node's three DOFs fixed in both models. */
    int *fixf = calloc(n, sizeof *fixf), fixr[64] = {0};
    for (size_t k = 0; k < 3; k++) fixf[k] = 1;
    double *wf = malloc(n * sizeof *wf), wr[64];
    fixed_eigs(n, Kd, n, Md, n, fixf, wf, ctx);

    /* Every interior mode: exact.  Free-free here (3 rigid modes). */
    red_opts o = {.nmodes = n - nb};
    red_cb *cb = NULL;
    EXPECT_OK(ctx, red_cb_create(&cb, sys, beq, nb, &o, ctx));
    if (cb) {
        const red_body *b = red_cb_body(cb);
        EXPECT_EQ_INT(b->n, n);
        EXPECT(b->check_ortho < 1e-10);
        double *we = malloc(n * sizeof *we);
        int none[64] = {0};
        fixed_eigs(n, Kd, n, Md, n, none, we, ctx);
        fixed_eigs(b->n, b->K, b->n, b->M, b->n, none, wr, ctx);
        for (size_t k = 0; k < 3; k++) EXPECT_NEAR(wr[k], 0, 0, 1e-10 * we[3]);
        for (size_t k = 3; k < n; k++) EXPECT_NEAR(wr[k], we[k], 1e-9, 0);
        free(we);
    }
    red_cb_destroy(&cb, ctx);

    /* Rayleigh-Ritz with the root fixed, as modes are added. */
    double prev[64];
    const size_t counts[4] = {1, 2, 4, 8};
    for (int c = 0; c < 4; c++) {
        o.nmodes = counts[c];
        EXPECT_OK(ctx, red_cb_create(&cb, sys, beq, nb, &o, ctx));
        if (!cb) continue;
        const red_body *b = red_cb_body(cb);
        for (size_t k = 0; k < b->nb; k++) fixr[k] = b->bnode[k] == 1;
        const size_t nfr = fixed_eigs(b->n, b->K, b->n, b->M, b->n, fixr, wr, ctx);
        EXPECT_EQ_INT(nfr, 3 + counts[c]);
        for (size_t k = 0; k < nfr; k++) {
            EXPECT(wr[k] >= wf[k] * (1 - 1e-10));
            const double err = (wr[k] - wf[k]) / wf[k];
            if (c > 0 && k < 3 + counts[c - 1]) EXPECT(err <= prev[k] * (1 + 1e-6) + 1e-12);
            prev[k] = err;
        }
        /* The lowest bending mode converges fast: 8 modes, well under 1e-6. */
        if (c == 3) EXPECT(prev[0] < 1e-6);
        red_cb_destroy(&cb, ctx);
    }
    free(fixf);
    free(wf);
    free(Kd);
    free(Md);
    free(beq);
    fe_system_destroy(&sys, ctx);
    fe_model_destroy(&geo);
}

/* A planar cantilever of nel Euler-Bernoulli elements from src/fe (free in
 * the model: the clamp is the interface); node sets CLAMP and TIP. */
static fe_system *cantilever(fe_model **pm, int nel, double L, double E, double rho, double A,
                             double I, fx_ctx *ctx)
{
    fe_model *m = NULL;
    if (fe_model_create(&m, 2, ctx)) return NULL;
    fe_material mat = {.name = "steel", .E = E, .nu = 0.3, .rho = rho};
    int imat = -1, isec = -1;
    EXPECT_OK(ctx, fe_model_add_material(m, &mat, &imat, ctx));
    fe_section sec = {.name = "bar", .kind = FE_SEC_BEAM, .material = imat, .area = A,
                      .Iy = I, .Iz = I, .J = 2 * I};
    EXPECT_OK(ctx, fe_model_add_section(m, &sec, &isec, ctx));
    for (int k = 0; k <= nel; k++) EXPECT_OK(ctx, fe_model_add_node(m, k + 1, L * k / nel, 0, 0, ctx));
    for (int k = 0; k < nel; k++) {
        const long nodes[2] = {k + 1, k + 2};
        EXPECT_OK(ctx, fe_model_add_element(m, k + 1, FE_BEAM2, nodes, isec, ctx));
    }
    const long root = 1, tip = nel + 1;
    EXPECT_OK(ctx, fe_model_add_nset(m, "CLAMP", &root, 1, ctx));
    EXPECT_OK(ctx, fe_model_add_nset(m, "TIP", &tip, 1, ctx));
    fe_assemble_opts ao = {.mass = FE_MASS_CONSISTENT};
    fe_system *sys = NULL;
    EXPECT_OK(ctx, fe_assemble(m, &ao, &sys, ctx));
    *pm = m;
    return sys;
}

static void test_cantilever(fx_ctx *ctx)
{
    const double L = 1.5, E = 2.1e11, rho = 7850, A = 4e-4, I = 3e-9;
    static const double bl[5] = {1.875104069, 4.694091133, 7.854757438, 10.99554073,
                                 14.13716839};
    double fa[5];
    for (int k = 0; k < 5; k++)
        fa[k] = bl[k] * bl[k] / (2 * M_PI * L * L) * sqrt(E * I / (rho * A));
    const char *clamp[] = {"CLAMP"}, *both[] = {"CLAMP", "TIP"};
    fx_idx *beq = NULL;
    size_t nb = 0;
    red_cb *cb = NULL;

    /* Clamp as interface: the fixed-interface modes are the cantilever's
     * bending modes (the first axial one is near 860 Hz, above these).  On
     * 30 and 60 elements: within 1e-5 of Euler-Bernoulli on the fine mesh,
     * and the error falls as h^4 (Hermite cubics, consistent mass). */
    double err[2][5];
    fe_model *m = NULL;
    fe_system *sys = NULL;
    for (int g = 0; g < 2; g++) {
        sys = cantilever(&m, g ? 60 : 30, L, E, rho, A, I, ctx);
        if (!sys) return;
        EXPECT_OK(ctx, red_select_dofs(sys, clamp, 1, "interface", &beq, &nb, ctx));
        red_opts o = {.nmodes = 5};
        EXPECT_OK(ctx, red_cb_create(&cb, sys, beq, nb, &o, ctx));
        for (int k = 0; k < 5; k++)
            err[g][k] = cb ? (red_cb_body(cb)->freq_hz[k] - fa[k]) / fa[k] : NAN;
        red_cb_destroy(&cb, ctx);
        free(beq);
        if (g == 0) {
            fe_system_destroy(&sys, ctx);
            fe_model_destroy(&m);
        }
    }
    for (int k = 0; k < 5; k++) {
        EXPECT(err[1][k] >= 0 && err[1][k] < 1e-5);
        if (k > 0) EXPECT(err[0][k] / err[1][k] > 14 && err[0][k] / err[1][k] < 18);
    }

    /* Clamp and tip as interface, the clamp fixed in the reduced model: the
     * reduced model's own eigenvalues give the cantilever's frequencies,
     * within 1e-4 with 20 fixed-interface modes. */
    EXPECT_OK(ctx, red_select_dofs(sys, both, 2, "interface", &beq, &nb, ctx));
    red_opts o = {.nmodes = 20};
    EXPECT_OK(ctx, red_cb_create(&cb, sys, beq, nb, &o, ctx));
    if (cb) {
        const red_body *b = red_cb_body(cb);
        int fix[64] = {0};
        for (size_t k = 0; k < b->nb; k++) fix[k] = b->bnode[k] == 1;
        double w[64];
        fixed_eigs(b->n, b->K, b->n, b->M, b->n, fix, w, ctx);
        for (int k = 0; k < 5; k++) {
            const double f = sqrt(w[k]) / (2 * M_PI);
            /* Rayleigh-Ritz against the full FE cantilever (the fixed-interface
             * frequencies above); 1e-7 allows the dense eigensolver's round-off
             * for the lowest mode, lambda_max / lambda_1 ~ 1e9 here. */
            EXPECT(f >= fa[k] * (1 + err[1][k]) * (1 - 1e-7));
            EXPECT_NEAR(f, fa[k], 1e-4, 0);
        }
    }
    red_cb_destroy(&cb, ctx);
    free(beq);

    /* By cut-off frequency: every fixed-interface mode below 1.5 f3. */
    EXPECT_OK(ctx, red_select_dofs(sys, clamp, 1, "interface", &beq, &nb, ctx));
    o.nmodes = 0;
    o.fmax_hz = 1.5 * fa[2];
    EXPECT_OK(ctx, red_cb_create(&cb, sys, beq, nb, &o, ctx));
    if (cb) EXPECT_EQ_INT(red_cb_body(cb)->nm, 3);
    red_cb_destroy(&cb, ctx);
    free(beq);
    fe_system_destroy(&sys, ctx);
    fe_model_destroy(&m);
}

/* Strain gauges: a cantilever (clamp and tip as interface, Guyan, exact for
 * tip loads) with a tip force P; at the root, fibre offset y, the bending
 * strain is -y P L / (E I) and the stress E times it (Hermite elements are
 * exact for a tip load).  The stored rows agree with fe_recover_strain of
 * the expanded displacement, and survive the body file. */
static void test_gauges(fx_ctx *ctx)
{
    const double L = 1.2, E = 2.1e11, rho = 7850, A = 4e-4, I = 3e-9, P = 50, y = 0.01;
    fe_model *m = NULL;
    fe_system *sys = cantilever(&m, 30, L, E, rho, A, I, ctx);
    if (!sys) return;
    const char *both[] = {"CLAMP", "TIP"};
    fx_idx *beq = NULL;
    size_t nb = 0;
    EXPECT_OK(ctx, red_select_dofs(sys, both, 2, "interface", &beq, &nb, ctx));
    const long gelem[2] = {1, 17};
    const double gxi[6] = {-1, y, 0, 0.3, -y, 0};
    red_opts o = {.gauge_elem = gelem, .gauge_xi = gxi, .ngauge = 2};
    red_cb *cb = NULL;
    EXPECT_OK(ctx, red_cb_create(&cb, sys, beq, nb, &o, ctx));
    if (!cb) return;
    const red_body *b = red_cb_body(cb);
    EXPECT_EQ_INT(b->ngauge, 2);
    /* Tip DOFs are b coordinates 3..5 (UX UY RZ): solve K_tt q_t = (0, P, 0). */
    double Kt[9], q[6] = {0, 0, 0, 0, P, 0};
    for (int j = 0; j < 3; j++)
        for (int i = 0; i < 3; i++) Kt[i + 3 * j] = b->K[3 + i + (3 + j) * b->n];
    EXPECT_OK(ctx, fx_dense_posv(3, 1, Kt, 3, q + 3, 3, ctx));
    const size_t n = b->n, ng = b->ngauge;
    double eps = 0, sig = 0;
    for (size_t k = 0; k < n; k++) {
        eps += b->Erec[0 + k * 6 * ng] * q[k];
        sig += b->Srec[0 + k * 6 * ng] * q[k];
    }
    EXPECT_NEAR(eps, -y * P * L / (E * I), 1e-8, 0);
    EXPECT_NEAR(sig, -y * P * L / I, 1e-8, 0);
    /* The second gauge against fe's recovery of u = T q. */
    const size_t N = fe_system_ndof(sys);
    double *u = malloc(N * sizeof *u), st[6], ss[6];
    EXPECT_OK(ctx, red_cb_expand(cb, q, n, 1, u, N, ctx));
    EXPECT_OK(ctx, fe_recover_strain(sys, u, gelem[1], gxi + 3, st, ss, ctx));
    for (int c = 0; c < 6; c++) {
        double e2 = 0, s2 = 0;
        for (size_t k = 0; k < n; k++) {
            e2 += b->Erec[6 + c + k * 6 * ng] * q[k];
            s2 += b->Srec[6 + c + k * 6 * ng] * q[k];
        }
        EXPECT_NEAR(e2, st[c], 1e-10, 1e-12 * fabs(eps));
        EXPECT_NEAR(s2, ss[c], 1e-10, 1e-12 * fabs(sig));
    }
    /* Through the file. */
    char path[] = "/tmp/red_gauge_XXXXXX";
    int fd = mkstemp(path);
    EXPECT(fd >= 0);
    if (fd >= 0) close(fd);
    EXPECT_OK(ctx, red_body_write(b, path, ctx));
    red_body *r = NULL;
    EXPECT_OK(ctx, red_body_read(path, &r, ctx));
    if (r) {
        EXPECT_EQ_INT(r->ngauge, 2);
        EXPECT_EQ_INT(r->gelem[1], 17);
        EXPECT(r->gxi[4] == -y);
        EXPECT(!memcmp(r->Erec, b->Erec, 6 * ng * n * sizeof *r->Erec));
        EXPECT(!memcmp(r->Srec, b->Srec, 6 * ng * n * sizeof *r->Srec));
    }
    red_body_destroy(&r);
    unlink(path);
    free(u);
    free(beq);
    red_cb_destroy(&cb, ctx);
    fe_system_destroy(&sys, ctx);
    fe_model_destroy(&m);
}

int main(void)
{
    fx_ctx *ctx = fx_ctx_create();
    fx_ctx_set_verbosity(ctx, FX_LOG_ERROR);
    test_exact_and_bounds(ctx);
    test_cantilever(ctx);
    test_gauges(ctx);
    fx_ctx_destroy(&ctx);
    return fx_test_done("red_modes");
}
