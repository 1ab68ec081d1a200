/* RBE3 joint centre nodes: src/fe keeps the reference node's DOFs as
 * equations (ring translations become dependent), so a joint node tied to
 * its bearing ring by an RBE3 can be loaded, fixed and be a Craig-Bampton
 * interface.
 *  1. Static response: a hex bar clamped at x = 0, its far face tied by an
 *     RBE3 (uneven weights, reference node off the face) and loaded at the
 *     reference node by a force and a moment, against a dense
 *     Lagrange-multiplier solve of the bar without the coupling and the
 *     constraint u_R = A u_ring written here independently: the weighted
 *     least-squares rigid fit about R, (u_R, theta) minimizing
 *     sum w_i |u_i - u_R - theta x (x_i - x_R)|^2, by its normal equations.
 *  2. Reduction of a solid bar and of a shell strip on two RBE3 joint nodes
 *     (12 interface DOFs): rigid-body residual, analytic mass, centre and
 *     inertia, the checks, and Rayleigh-Ritz with joint A fixed in both the
 *     full and the reduced model (every reduced eigenvalue an upper bound;
 *     equal to round-off with all interior modes). */
#include <lapacke.h>
#undef I
#include <float.h>
#include <stdlib.h>

#include "flexcms/dense.h"
#include "flexcms/reduce.h"
#include "fx_test.h"
#include "red_checks.h"
#include "red_models.h"

enum { BX = 6, BY = 2, BZ = 2 };

static const double A_ = 0.3, B_ = 0.05, C_ = 0.04, RHO = 7800;

/* The hex bar [0,A] x [0,B] x [0,C] with node sets FACE_A (x = 0) and
 * FACE_B (x = A). */
static fe_model *box(fx_ctx *ctx)
{
    return hex_bar(BX, BY, BZ, A_, B_, C_, RHO, 0, ctx);
}

static void clamp_face_a(fe_model *m, fx_ctx *ctx)
{
    size_t n = 0;
    const long *ids = fe_model_nset(m, "FACE_A", &n);
    for (size_t k = 0; k < n; k++)
        EXPECT_OK(ctx, fe_model_add_spc(m, ids[k], FE_DOFS_TRANS, ctx));
}

static void test_static(fx_ctx *ctx)
{
    const long R = 9001;
    const double xR[3] = {A_ + 0.02, 0.5 * B_ + 0.004, 0.5 * C_ - 0.003};
    const double f[6] = {120, -60, 90, 4, -3, 7};
    size_t nring = 0;
    fe_model *m1 = box(ctx), *m0 = box(ctx);
    clamp_face_a(m1, ctx);
    clamp_face_a(m0, ctx);
    const long *ring = fe_model_nset(m1, "FACE_B", &nring);
    double *w = malloc(nring * sizeof *w);
    for (size_t q = 0; q < nring; q++) w[q] = 1 + 0.37 * (double)q;
    EXPECT_OK(ctx, fe_model_add_node(m1, R, xR[0], xR[1], xR[2], ctx));
    EXPECT_OK(ctx, fe_model_add_rbe3(m1, R, FE_DOFS_ALL, ring, w, nring, ctx));
    fe_system *s1 = NULL, *s0 = NULL;
    EXPECT_OK(ctx, fe_assemble(m1, NULL, &s1, ctx));
    EXPECT_OK(ctx, fe_assemble(m0, NULL, &s0, ctx));
    if (!s1 || !s0) goto done;
    /* flexcms: K u = f at the reference node's equations, u_all = T u. */
    const size_t n1 = fe_system_ndof(s1), nall = fe_system_nall(s1);
    double *u = calloc(n1, sizeof *u), *ua = malloc(nall * sizeof *ua);
    for (int c = 1; c <= 6; c++) {
        const fx_idx e = fe_system_find_dof(s1, R, c);
        EXPECT(e >= 0);
        if (e >= 0) u[e] = f[c - 1];
    }
    fx_chol *F = NULL;
    EXPECT_OK(ctx, fx_chol_create(&F, fe_system_K(s1), "K", NULL, ctx));
    EXPECT_OK(ctx, fx_chol_solve(F, u, n1, 1, ctx));
    fx_chol_destroy(&F, ctx);
    EXPECT_OK(ctx, fx_sparse_mult(fe_system_T(s1), 0, 1.0, u, n1, 0.0, ua, nall, 1, ctx));

    /* Reference: the constraint by normal equations, then the dense KKT
     * system [K0 0 -A'; 0 0 I; -A I 0] [u; u_R; lambda] = [0; f; 0]. */
    const size_t n0 = fe_system_ndof(s0), nk = n0 + 12;
    double Nn[36] = {0}, *Bm = calloc(6 * n0, sizeof *Bm);
    for (size_t q = 0; q < nring; q++) {
        const double *x = fe_model_node_xyz(m1, (size_t)fe_model_node_index(m1, ring[q]));
        const double d[3] = {x[0] - xR[0], x[1] - xR[1], x[2] - xR[2]};
        /* G = [I, -[d]x] (3 x 6): u_i ~ u_R + theta x d = u_R - d x theta */
        double G[18] = {0};
        for (int a = 0; a < 3; a++) G[a + 3 * a] = 1;
        const double dx[9] = {0, d[2], -d[1], -d[2], 0, d[0], d[1], -d[0], 0};
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++) G[a + 3 * (3 + b)] = -dx[a + 3 * b];
        for (int r = 0; r < 6; r++)
            for (int c = 0; c < 6; c++)
                for (int a = 0; a < 3; a++) Nn[r + 6 * c] += w[q] * G[a + 3 * r] * G[a + 3 * c];
        for (int a = 0; a < 3; a++) {
            const fx_idx e = fe_system_find_dof(s0, ring[q], a + 1);
            EXPECT(e >= 0);
            if (e < 0) continue;
            for (int r = 0; r < 6; r++) Bm[r + 6 * (size_t)e] += w[q] * G[a + 3 * r];
        }
    }
    EXPECT_OK(ctx, fx_dense_posv(6, n0, Nn, 6, Bm, 6, ctx));   /* Bm := A */
    double *K0 = NULL, *KKT = calloc(nk * nk, sizeof *KKT), *rhs = calloc(nk, sizeof *rhs);
    EXPECT_OK(ctx, fx_sparse_to_dense(fe_system_K(s0), &K0, ctx));
    for (size_t j = 0; j < n0; j++)
        for (size_t i = 0; i < n0; i++) KKT[i + nk * j] = K0[i + n0 * j];
    for (size_t j = 0; j < n0; j++)
        for (int r = 0; r < 6; r++) {
            KKT[j + nk * (n0 + 6 + r)] = -Bm[r + 6 * j];    /* -A' */
            KKT[n0 + 6 + r + nk * j] = -Bm[r + 6 * j];      /* -A  */
        }
    for (int r = 0; r < 6; r++) {
        KKT[n0 + r + nk * (n0 + 6 + r)] = 1;
        KKT[n0 + 6 + r + nk * (n0 + r)] = 1;
        rhs[n0 + r] = f[r];
    }
    lapack_int *piv = malloc(nk * sizeof *piv);
    EXPECT(LAPACKE_dgesv(LAPACK_COL_MAJOR, (lapack_int)nk, 1, KKT, (lapack_int)nk, piv, rhs,
                         (lapack_int)nk) == 0);
    /* The reference node's motion and every node's displacement agree. */
    double umax = 0, err = 0, eR = 0, uR = 0;
    for (size_t k = 0; k < n0; k++) umax = fmax(umax, fabs(rhs[k]));
    for (size_t k = 0; k < nall; k++) {
        const long node = fe_system_all_node(s1, k);
        const int c = fe_system_all_comp(s1, k);
        if (node == R) {
            eR = fmax(eR, fabs(ua[k] - rhs[n0 + c - 1]));
            uR = fmax(uR, fabs(rhs[n0 + c - 1]));
            continue;
        }
        const fx_idx e0 = fe_system_find_dof(s0, node, c);
        if (e0 >= 0) err = fmax(err, fabs(ua[k] - rhs[e0]));
    }
    EXPECT(umax > 0 && uR > 0);
    EXPECT_NEAR(err / umax, 0, 0, 1e-9);
    EXPECT_NEAR(eR / uR, 0, 0, 1e-9);
    free(u);
    free(ua);
    free(Bm);
    free(K0);
    free(KKT);
    free(rhs);
    free(piv);
done:
    free(w);
    fe_system_destroy(&s1, ctx);
    fe_system_destroy(&s0, ctx);
    fe_model_destroy(&m1);
    fe_model_destroy(&m0);
}

/* Reduces sys on joints JA, JB (RBE3 reference nodes ja, jb): checks, and
 * Rayleigh-Ritz with JA fixed against the full model. */
static const red_body *reduce_and_bound(const fe_system *sys, long ja, red_cb **pcb,
                                        fx_ctx *ctx)
{
    const char *spec[] = {"JA,JB"};
    fx_idx *beq = NULL;
    size_t nb = 0;
    EXPECT_OK(ctx, red_select_dofs(sys, spec, 1, "interface", &beq, &nb, ctx));
    EXPECT_EQ_INT(nb, 12);
    const size_t n = fe_system_ndof(sys), ni = n - nb;
    double *Kd = NULL, *Md = NULL;
    EXPECT_OK(ctx, fx_sparse_to_dense(fe_system_K(sys), &Kd, ctx));
    EXPECT_OK(ctx, fx_sparse_to_dense(fe_system_M(sys), &Md, ctx));
    int *fixf = calloc(n, sizeof *fixf), fixr[64];
    for (int c = 1; c <= 6; c++) {
        const fx_idx e = fe_system_find_dof(sys, ja, c);
        EXPECT(e >= 0);
        if (e >= 0) fixf[e] = 1;
    }
    double *wf = malloc(n * sizeof *wf);
    const size_t nff = fixed_eigs(n, Kd, n, Md, n, fixf, wf, ctx);
    EXPECT_EQ_INT(nff, n - 6);
    const red_body *out = NULL;
    const size_t counts[3] = {4, 12, ni};
    double prev[64];
    for (int q = 0; q < 3; q++) {
        red_opts o = {.nmodes = counts[q]};
        red_cb *cb = NULL;
        EXPECT_OK(ctx, red_cb_create(&cb, sys, beq, nb, &o, ctx));
        if (!cb) continue;
        const red_body *b = red_cb_body(cb);
        for (size_t k = 0; k < nb; k++) fixr[k] = b->bnode[k] == ja;
        unsigned char fx8[12];
        for (size_t k = 0; k < nb; k++) fx8[k] = (unsigned char)fixr[k];
        size_t nfree = 0;
        double *lam = NULL, *Q = NULL;
        EXPECT_OK(ctx, red_body_modes(b, b->nm, fx8, &nfree, &lam, &Q, ctx));
        EXPECT_EQ_INT(nfree, 6 + b->nm);
        const size_t ncmp = nfree < 20 ? nfree : 20;
        for (size_t k = 0; k < ncmp && lam; k++) {
            /* both dense eigensolves are accurate to about eps lambda_max
             * (absolute): the shell's drilling penalty makes that 1e-8
             * relative for its first mode */
            const double tol = 1e-12 + 20 * DBL_EPSILON * wf[nff - 1] / wf[k];
            EXPECT(lam[k] >= wf[k] * (1 - tol));
            const double err = (lam[k] - wf[k]) / wf[k];
            if (q == 1 && k < 10) EXPECT(err <= prev[k] * (1 + 1e-6) + 1e-12);
            if (q == 2) EXPECT_NEAR(err, 0, 0, tol);
            prev[k] = err;
        }
        free(lam);
        free(Q);
        if (q < 2) {
            red_cb_destroy(&cb, ctx);
        } else {
            *pcb = cb;
            out = b;
        }
    }
    free(beq);
    free(Kd);
    free(Md);
    free(fixf);
    free(wf);
    return out;
}

static void test_solid(fx_ctx *ctx)
{
    fe_model *m = box(ctx);
    long ja = 0, jb = 0;
    EXPECT_OK(ctx, red_add_joint_node(m, "JA", "FACE_A", 1, &ja, ctx));
    EXPECT_OK(ctx, red_add_joint_node(m, "JB", "FACE_B", 1, &jb, ctx));
    fe_system *sys = NULL;
    red_cb *cb = NULL;
    EXPECT_OK(ctx, fe_assemble(m, NULL, &sys, ctx));
    if (!sys) goto done;
    /* a ring node's translations can be dependent, the joint node's not */
    EXPECT(fe_system_find_dof(sys, ja, FE_RX) >= 0);
    EXPECT_EQ_INT(fe_system_nall(sys) - fe_system_ndof(sys), 12);
    const red_body *b = reduce_and_bound(sys, ja, &cb, ctx);
    if (!b) goto done;
    const double L[3] = {A_, B_, C_};
    check_box_inertia(b, RHO * A_ * B_ * C_, L);
    EXPECT(b->check_rigid_residual < 1e-12);
    EXPECT(b->check_rigid_repro < 1e-10);
    EXPECT(b->check_mass_rel < 1e-12);
    EXPECT(b->check_com_rel < 1e-12);
    EXPECT(b->check_inertia_rel < 1e-12);
    check_field_rigid(b, 3);
done:
    red_cb_destroy(&cb, ctx);
    fe_system_destroy(&sys, ctx);
    fe_model_destroy(&m);
}

enum { SX = 12, SY = 3 };
static long sid(int i, int j) { return strip_id(SX, i, j); }

static void test_shell(fx_ctx *ctx)
{
    const double L = 0.6, W = 0.1, t = 0.004, rho = 2700;
    fe_model *m = s4_strip(SX, SY, L, W, t, rho, ctx);
    red_cb *cb = NULL;
    fe_system *sys = NULL;
    /* Each end's ring: its first two columns of nodes (an edge alone is
     * collinear: the RBE3 fit could not take a rotation about it). */
    long ea[2 * (SY + 1)], eb[2 * (SY + 1)];
    for (int j = 0; j <= SY; j++)
        for (int c = 0; c < 2; c++) {
            ea[2 * j + c] = sid(c, j);
            eb[2 * j + c] = sid(SX - c, j);
        }
    EXPECT_OK(ctx, fe_model_add_nset(m, "END_A", ea, 2 * (SY + 1), ctx));
    EXPECT_OK(ctx, fe_model_add_nset(m, "END_B", eb, 2 * (SY + 1), ctx));
    long ja = 0, jb = 0;
    EXPECT_OK(ctx, red_add_joint_node(m, "JA", "END_A", 1, &ja, ctx));
    EXPECT_OK(ctx, red_add_joint_node(m, "JB", "END_B", 1, &jb, ctx));
    EXPECT_OK(ctx, fe_assemble(m, NULL, &sys, ctx));
    if (!sys) goto done;
    const red_body *b = reduce_and_bound(sys, ja, &cb, ctx);
    if (!b) goto done;
    check_plate_inertia(b, rho * t * L * W, L, W, t);
    EXPECT(b->check_rigid_residual < 1e-10);
    EXPECT(b->check_mass_rel < 1e-12);
    EXPECT(b->check_com_rel < 1e-10);
    EXPECT(b->check_inertia_rel < 1e-10);
    check_field_rigid(b, 3);
done:
    red_cb_destroy(&cb, ctx);
    fe_system_destroy(&sys, ctx);
    fe_model_destroy(&m);
}

int main(void)
{
    fx_ctx *ctx = fx_ctx_create();
    fx_ctx_set_verbosity(ctx, FX_LOG_ERROR);
    test_static(ctx);
    test_solid(ctx);
    test_shell(ctx);
    fx_ctx_destroy(&ctx);
    return fx_test_done("red_rbe3");
}
