/* RBE2 and RBE3 couplings eliminated by u_all = T u: a tied ring moves
 * rigidly and matches a model with very stiff spokes; the RBE3 reference
 * node gets the weighted average and reproduces rigid motions; rigid-mode
 * counts and masses survive the elimination; T' A T by blocks equals the
 * dense product. */
#include "fe_elem_impl.h"
#include "fe_test_util.h"

static const double E = 7e10, NU = 0.33, RHO = 2700;
enum { NR = 8, CENTRE = 100, TIP = 50 };

/* A ring of NR beam nodes (ids 1..NR, radius 0.1 in the x-y plane) with a
 * beam arm from node 1 to node TIP; stiff = 1 adds stiff spokes from the
 * centre instead of a coupling. */
static fe_model *ring_model(int stiff, fx_ctx *ctx)
{
    fe_model *m = NULL;
    if (fe_model_create(&m, 3, ctx)) return NULL;
    fe_material mat = {"alu", E, NU, RHO}, hard = {"hard", E * 1e4, NU, RHO * 1e-6};
    int im, ih, ib, is;
    fe_section b = {.name = "b", .kind = FE_SEC_BEAM, .area = 1e-4, .Iy = 1e-9, .Iz = 2e-9,
                    .J = 1.5e-9, .orient = {0, 0, 1}};
    int ok = !fe_model_add_material(m, &mat, &im, ctx) &&
             !fe_model_add_material(m, &hard, &ih, ctx);
    b.material = im;
    ok = ok && !fe_model_add_section(m, &b, &ib, ctx);
    b.material = ih;
    b.orient[0] = 0.3;                      /* spokes are radial, some lie along z */
    ok = ok && !fe_model_add_section(m, &b, &is, ctx);
    for (int k = 0; k < NR && ok; k++) {
        const double a = 2 * M_PI * k / NR;
        ok = !fe_model_add_node(m, k + 1, 0.1 * cos(a), 0.1 * sin(a), 0, ctx);
    }
    ok = ok && !fe_model_add_node(m, CENTRE, 0, 0, 0.02, ctx) &&
         !fe_model_add_node(m, TIP, 0.6, 0.05, 0.1, ctx);
    for (int k = 0; k < NR && ok; k++)
        ok = !fe_model_add_element(m, k + 1, FE_BEAM2, (const long[2]){k + 1, (k + 1) % NR + 1},
                                   ib, ctx);
    ok = ok && !fe_model_add_element(m, 20, FE_BEAM2, (const long[2]){1, TIP}, ib, ctx);
    if (stiff)
        for (int k = 0; k < NR && ok; k++)
            ok = !fe_model_add_element(m, 30 + k, FE_BEAM2, (const long[2]){CENTRE, k + 1},
                                       is, ctx);
    else {
        long ring[NR];
        for (int k = 0; k < NR; k++) ring[k] = k + 1;
        ok = ok && !fe_model_add_rbe2(m, CENTRE, FE_DOFS_ALL, ring, NR, ctx);
    }
    if (!ok) fe_model_destroy(&m);
    return m;
}

static void test_rbe2_ring(fx_ctx *ctx)
{
    fe_model *m = ring_model(0, ctx), *ms = ring_model(1, ctx);
    EXPECT(m && ms);
    if (!m || !ms) goto done0;
    EXPECT_OK(ctx, fe_model_add_spc(m, TIP, FE_DOFS_ALL, ctx));
    EXPECT_OK(ctx, fe_model_add_spc(ms, TIP, FE_DOFS_ALL, ctx));
    fe_system *s = NULL, *ss = NULL;
    EXPECT_OK(ctx, fe_assemble(m, NULL, &s, ctx));
    EXPECT_OK(ctx, fe_assemble(ms, NULL, &ss, ctx));
    if (!s || !ss) goto done;
    /* ring nodes are dependent: only the centre's 6 DOFs and node TIP's
     * (fixed) remain besides nothing else */
    EXPECT_EQ_INT(fe_system_ndof(s), 6);
    EXPECT(fe_system_find_dof(s, 3, FE_UX) < 0);
    EXPECT_OK(ctx, fx_sparse_check(fe_system_K(s), "K", ctx));
    const double load[6] = {30, -20, 50, 2, -3, 1.5};
    const size_t n = fe_system_ndof(s), ns = fe_system_ndof(ss);
    double f[6], *fs = calloc(ns, sizeof *fs);
    for (int c = 0; c < 6; c++) {
        f[fe_system_find_dof(s, CENTRE, FE_UX + c)] = load[c];
        fs[fe_system_find_dof(ss, CENTRE, FE_UX + c)] = load[c];
    }
    EXPECT_OK(ctx, fet_solve(s, f, ctx));
    EXPECT_OK(ctx, fet_solve(ss, fs, ctx));
    double uc[6], ucs[6], scale = 0;
    for (int c = 0; c < 6; c++) {
        uc[c] = f[fe_system_find_dof(s, CENTRE, FE_UX + c)];
        ucs[c] = fs[fe_system_find_dof(ss, CENTRE, FE_UX + c)];
        scale = fmax(scale, fabs(ucs[c]));
    }
    /* the stiff spokes approximate the rigid coupling (1e4 stiffer) */
    for (int c = 0; c < 6; c++) EXPECT_NEAR(uc[c], ucs[c], 0, 1e-4 * scale);
    /* the ring, recovered through T, moves rigidly with the centre */
    const cholmod_sparse *T = fe_system_T(s);
    const size_t nall = fe_system_nall(s);
    double *ua = calloc(nall, sizeof *ua);
    EXPECT_OK(ctx, fx_sparse_mult(T, 0, 1.0, f, n, 0.0, ua, nall, 1, ctx));
    const double xc[3] = {0, 0, 0.02};
    double err = 0;
    for (size_t k = 0; k < nall; k++) {
        const long node = fe_system_all_node(s, k);
        const int c = fe_system_all_comp(s, k);
        if (node < 1 || node > NR) continue;
        const double a = 2 * M_PI * (node - 1) / NR;
        const double r[3] = {0.1 * cos(a) - xc[0], 0.1 * sin(a) - xc[1], -xc[2]};
        const double *th = uc + 3;
        const double rig[6] = {uc[0] + th[1] * r[2] - th[2] * r[1],
                               uc[1] + th[2] * r[0] - th[0] * r[2],
                               uc[2] + th[0] * r[1] - th[1] * r[0], th[0], th[1], th[2]};
        err = fmax(err, fabs(ua[k] - rig[c - 1]));
    }
    EXPECT_NEAR(err, 0, 0, 1e-12 * scale);
    free(ua);
    free(fs);
done:
    fe_system_destroy(&s, ctx);
    fe_system_destroy(&ss, ctx);
done0:
    fe_model_destroy(&m);
    fe_model_destroy(&ms);
}

/* RBE3: reference node at the weighted centroid of ring nodes 1..NR
 * (weights 1..NR) takes the weighted average of their translations and
 * reproduces any rigid motion of them. */
static void test_rbe3(fx_ctx *ctx)
{
    fe_model *m = ring_model(1, ctx);        /* spokes make it a stiff wheel */
    EXPECT(m != NULL);
    if (!m) return;
    long ring[NR];
    double w[NR], W = 0, xc[3] = {0};
    for (int k = 0; k < NR; k++) {
        ring[k] = k + 1;
        w[k] = k + 1;
        W += w[k];
    }
    for (int k = 0; k < NR; k++) {
        const double a = 2 * M_PI * k / NR;
        xc[0] += w[k] * 0.1 * cos(a) / W;
        xc[1] += w[k] * 0.1 * sin(a) / W;
    }
    EXPECT_OK(ctx, fe_model_add_node(m, 200, xc[0], xc[1], 0, ctx));
    EXPECT_OK(ctx, fe_model_add_node(m, 201, 0.05, -0.3, 0.2, ctx));   /* off-centre */
    EXPECT_OK(ctx, fe_model_add_rbe3(m, 200, FE_DOFS_TRANS, ring, w, NR, ctx));
    EXPECT_OK(ctx, fe_model_add_rbe3(m, 201, FE_DOFS_ALL, ring, w, NR, ctx));
    fe_system *s = NULL;
    EXPECT_OK(ctx, fe_assemble(m, NULL, &s, ctx));
    if (!s) goto done;
    /* Both fit the same ring (six parameters): six ring translations and
     * three reference translations become dependent. */
    const size_t n = fe_system_ndof(s), nall = fe_system_nall(s);
    EXPECT_EQ_INT(nall - n, 9);
    double *u = malloc(n * sizeof *u), *ua = malloc(nall * sizeof *ua);
    unsigned long long seed = 3;
    for (size_t k = 0; k < n; k++) {
        seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
        u[k] = (double)(seed >> 11) / 9007199254740992.0 - 0.5;
    }
    EXPECT_OK(ctx, fx_sparse_mult(fe_system_T(s), 0, 1.0, u, n, 0.0, ua, nall, 1, ctx));
    double avg[3] = {0}, got[3] = {0};
    for (size_t k = 0; k < nall; k++) {
        const long node = fe_system_all_node(s, k);
        const int c = fe_system_all_comp(s, k);
        if (node >= 1 && node <= NR && c <= 3) avg[c - 1] += w[node - 1] * ua[k] / W;
        if (node == 200) got[c - 1] = ua[k];
    }
    for (int c = 0; c < 3; c++) EXPECT_NEAR(got[c], avg[c], 0, 1e-15);
    /* a rigid motion of the whole model: the off-centre node 201 follows */
    for (int k = 3; k < 6; k++) {
        fet_rigid(s, k, u);
        EXPECT_OK(ctx, fx_sparse_mult(fe_system_T(s), 0, 1.0, u, n, 0.0, ua, nall, 1, ctx));
        const double x[3] = {0.05, -0.3, 0.2};
        for (size_t q = 0; q < nall; q++) {
            if (fe_system_all_node(s, q) != 201) continue;
            const int c = fe_system_all_comp(s, q);
            const int a = k - 3;
            const double e[3] = {a == 0, a == 1, a == 2};
            const double cr[3] = {e[1] * x[2] - e[2] * x[1], e[2] * x[0] - e[0] * x[2],
                                  e[0] * x[1] - e[1] * x[0]};
            EXPECT_NEAR(ua[q], c <= 3 ? cr[c - 1] : (c - 4 == a), 0, 1e-13);
        }
    }
    free(u);
    free(ua);
done:
    fe_system_destroy(&s, ctx);
    fe_model_destroy(&m);
}

/* Free-free with both couplings and a payload on the RBE2 centre: still
 * exactly 6 rigid modes; the mass includes the payload. */
static void test_free_free(fx_ctx *ctx)
{
    fe_model *m = ring_model(0, ctx);
    EXPECT(m != NULL);
    if (!m) return;
    /* translations only, at the centroid of its two nodes (no rotation) */
    EXPECT_OK(ctx, fe_model_add_node(m, 300, 0.3, 0.025, 0.06, ctx));
    EXPECT_OK(ctx, fe_model_add_rbe3(m, 300, FE_DOFS_TRANS, (const long[2]){TIP, CENTRE},
                                     NULL, 2, ctx));
    EXPECT_OK(ctx, fe_model_add_point_mass(m, CENTRE, 1.5, (double[6]){1e-3, 2e-3, 3e-3, 0, 0, 0},
                                           ctx));
    fe_system *s = NULL;
    EXPECT_OK(ctx, fe_assemble(m, NULL, &s, ctx));
    if (s) {
        const size_t n = fe_system_ndof(s);
        double *w = fet_eigenvalues(s, ctx), *r = malloc(n * sizeof *r);
        EXPECT(w != NULL);
        if (w) EXPECT_EQ_INT(fet_count_zero(w, n, 1e-10, 1e-7), 6);
        double L = 0.6 * sqrt(2 - 2 * cos(2 * M_PI / NR)) / 0.6 * 0.1 * NR;   /* ring */
        L += sqrt(pow(0.6 - 0.1, 2) + 0.05 * 0.05 + 0.1 * 0.1);
        const double mass = RHO * 1e-4 * L + 1.5;
        for (int k = 0; k < 3; k++) {
            fet_rigid(s, k, r);
            EXPECT_NEAR(fet_quad(fe_system_M(s), r, r, ctx), mass, 1e-12, 0);
        }
        free(w);
        free(r);
    }
    fe_system_destroy(&s, ctx);
    fe_model_destroy(&m);
}

static void test_bad_couplings(fx_ctx *ctx)
{
    fe_model *m = ring_model(0, ctx);
    fe_system *s = NULL;
    EXPECT_OK(ctx, fe_model_add_spc(m, 2, FE_DOF_BIT(FE_UZ), ctx));
    EXPECT(fe_assemble(m, NULL, &s, ctx) == FX_EINVAL);
    EXPECT_STR_CONTAINS(fx_ctx_status(ctx)->msg, "node 2 UZ is both fixed and dependent");
    fx_ctx_clear(ctx);
    fe_model_destroy(&m);
    m = ring_model(0, ctx);
    EXPECT_OK(ctx, fe_model_add_node(m, 400, 1, 1, 1, ctx));
    EXPECT_OK(ctx, fe_model_add_rbe2(m, 400, FE_DOFS_ALL, (const long[1]){CENTRE}, 1, ctx));
    EXPECT(fe_assemble(m, NULL, &s, ctx) == FX_EINVAL);
    EXPECT_STR_CONTAINS(fx_ctx_status(ctx)->msg, "chained couplings");
    fx_ctx_clear(ctx);
    fe_model_destroy(&m);
    /* equations: on a DOF no element has, a dependent DOF fixed, one tied to
     * an RBE2's dependent DOF, a dependent DOF twice */
    m = ring_model(1, ctx);
    EXPECT_OK(ctx, fe_model_add_node(m, 401, 1, 1, 1, ctx));
    EXPECT_OK(ctx, fe_model_add_equation(m, 2, (const long[]){TIP, 401}, (const int[]){1, 1},
                                         (const double[]){1, -1}, ctx));
    EXPECT(fe_assemble(m, NULL, &s, ctx) == FX_EINVAL);
    EXPECT_STR_CONTAINS(fx_ctx_status(ctx)->msg, "equation at node 50: node 401 UX is "
                        "not a DOF of the model");
    fx_ctx_clear(ctx);
    fe_model_destroy(&m);
    m = ring_model(1, ctx);
    EXPECT_OK(ctx, fe_model_add_equation(m, 2, (const long[]){TIP, 1}, (const int[]){2, 2},
                                         (const double[]){1, -1}, ctx));
    EXPECT_OK(ctx, fe_model_add_spc(m, TIP, FE_DOF_BIT(FE_UY), ctx));
    EXPECT(fe_assemble(m, NULL, &s, ctx) == FX_EINVAL);
    EXPECT_STR_CONTAINS(fx_ctx_status(ctx)->msg, "node 50 UY is both fixed and dependent");
    fx_ctx_clear(ctx);
    fe_model_destroy(&m);
    m = ring_model(0, ctx);
    EXPECT_OK(ctx, fe_model_add_equation(m, 2, (const long[]){TIP, 2}, (const int[]){3, 3},
                                         (const double[]){1, -2}, ctx));
    EXPECT(fe_assemble(m, NULL, &s, ctx) == FX_EINVAL);
    EXPECT_STR_CONTAINS(fx_ctx_status(ctx)->msg, "chained couplings");
    fx_ctx_clear(ctx);
    EXPECT(fe_model_add_equation(m, 2, (const long[]){TIP, TIP}, (const int[]){3, 3},
                                 (const double[]){1, -2}, ctx) == FX_EINVAL);
    EXPECT_STR_CONTAINS(fx_ctx_status(ctx)->msg, "the dependent DOF UZ appears twice");
    fx_ctx_clear(ctx);
    fe_model_destroy(&m);
}

/* An equation u_tip,x = 0.5 u_1,x + 0.5 u_5,x: T's row is the equation,
 * and the rigid translation along x still carries the whole mass. */
static void test_equation(fx_ctx *ctx)
{
    fe_model *m = ring_model(1, ctx);
    fe_system *s = NULL;
    EXPECT_OK(ctx, fe_model_add_equation(m, 3, (const long[]){TIP, 1, 5},
                                         (const int[]){1, 1, 1},
                                         (const double[]){-2, 1, 1}, ctx));
    EXPECT_OK(ctx, fe_assemble(m, NULL, &s, ctx));
    if (s) {
        const size_t n = fe_system_ndof(s);
        EXPECT(fe_system_find_dof(s, TIP, FE_UX) < 0);
        double *u = calloc(n, sizeof *u), *ua = calloc(fe_system_nall(s), sizeof *ua);
        const long a = fe_system_find_dof(s, 1, FE_UX), b = fe_system_find_dof(s, 5, FE_UX);
        EXPECT(a >= 0 && b >= 0 && u && ua);
        if (a >= 0 && b >= 0 && u && ua) {
            u[a] = 0.3;
            u[b] = 0.7;
            const cholmod_sparse *T = fe_system_T(s);      /* ua = T u */
            const fx_idx *Tp = T->p, *Ti = T->i;
            const double *Tx = T->x;
            for (size_t j = 0; j < n; j++)
                for (fx_idx q = Tp[j]; q < Tp[j + 1]; q++) ua[Ti[q]] += Tx[q] * u[j];
            double got = NAN;
            for (size_t k = 0; k < fe_system_nall(s); k++)
                if (fe_system_all_node(s, k) == TIP && fe_system_all_comp(s, k) == FE_UX)
                    got = ua[k];
            EXPECT_NEAR(got, 0.5, 1e-15, 0);
        }
        free(u);
        free(ua);
    }
    fe_system_destroy(&s, ctx);
    fe_model_destroy(&m);
}

/* fe__congruence against the dense T' A T: 12 rows of which 7 are identity
 * rows (columns 0..6, in order), 4 dependent rows on several columns and one
 * fixed (empty) row, for an upper-stored symmetric and an unsymmetric A. */
static void test_congruence(fx_ctx *ctx)
{
    enum { NR = 12, NC = 7 };
    const fx_idx col[NR] = {0, 1, -1, 2, 3, -1, -1, 4, -1, 5, 6, -1};
    unsigned long long seed = 12345;
    double Td[NR * NC] = {0};
    fx_coo *tt = NULL, *ts = NULL, *tu = NULL;
    cholmod_sparse *T = NULL, *As = NULL, *Au = NULL, *C = NULL;
    EXPECT_OK(ctx, fx_coo_create(&tt, NR, NC, 0, 0, ctx));
    EXPECT_OK(ctx, fx_coo_create(&ts, NR, NR, 1, 0, ctx));
    EXPECT_OK(ctx, fx_coo_create(&tu, NR, NR, 0, 0, ctx));
    for (int r = 0; r < NR; r++) {
        if (col[r] >= 0) Td[r + NR * col[r]] = 1;
        else if (r != 6)                               /* row 6: fixed */
            for (int c = r % 3; c < NC; c += 2) {
                seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
                Td[r + NR * c] = (double)(seed >> 40) / (1 << 24) - 0.5;
            }
        for (int c = 0; c < NC; c++)
            if (Td[r + NR * c] != 0) EXPECT_OK(ctx, fx_coo_add(tt, r, c, Td[r + NR * c], ctx));
    }
    for (int j = 0; j < NR; j++)
        for (int i = 0; i < NR; i++) {
            seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
            const double v = (double)(seed >> 40) / (1 << 24) - 0.5;
            if ((i * 7 + j * 3) % 5 == 0) continue;                 /* some zeros */
            EXPECT_OK(ctx, fx_coo_add(tu, i, j, v, ctx));
            if (i <= j) EXPECT_OK(ctx, fx_coo_add(ts, i, j, v, ctx));
        }
    EXPECT_OK(ctx, fx_coo_to_sparse(tt, &T, ctx));
    EXPECT_OK(ctx, fx_coo_to_sparse(ts, &As, ctx));
    EXPECT_OK(ctx, fx_coo_to_sparse(tu, &Au, ctx));
    for (int w = 0; w < 2 && T && As && Au; w++) {
        const cholmod_sparse *A = w ? Au : As;
        double *Ad = NULL, *Cd = NULL;
        EXPECT_OK(ctx, fe__congruence(A, T, col, &C, ctx));
        EXPECT_OK(ctx, fx_sparse_to_dense(A, &Ad, ctx));
        if (C) {
            EXPECT_EQ_INT(C->stype, A->stype);
            EXPECT_OK(ctx, fx_sparse_to_dense(C, &Cd, ctx));
        }
        double err = 0, big = 0;
        for (int b = 0; b < NC && Ad && Cd; b++)
            for (int a = 0; a < NC; a++) {
                double v = 0;                          /* (T' A T)_ab */
                for (int i = 0; i < NR; i++)
                    for (int j = 0; j < NR; j++) v += Td[i + NR * a] * Ad[i + NR * j] * Td[j + NR * b];
                err = fmax(err, fabs(v - Cd[a + NC * b]));
                big = fmax(big, fabs(v));
            }
        EXPECT(big > 0.1);
        EXPECT_NEAR(err / big, 0, 0, 1e-14);
        free(Ad);
        free(Cd);
        fx_sparse_free(&C, ctx);
    }
    /* Identity rows whose columns do not increase: refused. */
    const fx_idx swapped[NR] = {1, 0, -1, 2, 3, -1, -1, 4, -1, 5, 6, -1};
    if (T && As) {
        EXPECT(fe__congruence(As, T, swapped, &C, ctx) == FX_EINVAL);
        EXPECT_STR_CONTAINS(fx_ctx_status(ctx)->msg, "identity row 0 is column 1");
        fx_ctx_clear(ctx);
    }
    fx_coo_destroy(&tt);
    fx_coo_destroy(&ts);
    fx_coo_destroy(&tu);
    fx_sparse_free(&T, ctx);
    fx_sparse_free(&As, ctx);
    fx_sparse_free(&Au, ctx);
}

int main(void)
{
    fx_ctx *ctx = fx_ctx_create();
    test_rbe2_ring(ctx);
    test_rbe3(ctx);
    test_free_free(ctx);
    test_bad_couplings(ctx);
    test_equation(ctx);
    test_congruence(ctx);
    fx_ctx_destroy(&ctx);
    return fx_test_done("test_fe_mpc");
}
