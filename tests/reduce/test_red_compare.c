/* red_compare_run against a dense LAPACK computation of the same small
 * model: a planar Euler-Bernoulli beam of 10 elements, interface both ends
 * (6 DOFs), the root node fixed in both models.  The reference builds its
 * own Craig-Bampton basis T = [I 0; Psi Phi] (dposv for Psi = -K_ii^-1
 * K_ib, dsygv for the fixed-interface modes Phi), solves the full and the
 * reduced pencils with dsygv, expands the reduced modes (u = T q) and takes
 * the MAC of every pair: the library's frequencies, pairing and MAC must
 * match at the main mode count and at each count of the sweep. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "flexcms/reduce.h"
#include "red_models.h"

static const beam_props steel = {2.1e11, 1e-4, 1e-8, 7850};

/* Dense reference at m fixed-interface modes: the nc = free interface DOFs
 * + m reduced frequencies in hz (Hz) and the MAC of every full mode k with
 * every reduced mode j in mac[k + Kc j] (the first 2 Kc reduced modes, as
 * the pairing searches).  Returns nc. */
static size_t reference(size_t n, const double *K, const double *M, const fx_idx *beq,
                        size_t nb, const int *fixed, size_t m, const double *Xf, size_t Kc,
                        double *hz, double *mac, fx_ctx *ctx)
{
    const size_t ni = n - nb, nr = nb + m;
    int *isb = calloc(n, sizeof *isb);
    size_t *ii = malloc(ni * sizeof *ii);
    for (size_t k = 0; k < nb; k++) isb[beq[k]] = 1;
    for (size_t k = 0, q = 0; k < n; k++)
        if (!isb[k]) ii[q++] = k;
    double *Kii = malloc(ni * ni * sizeof *Kii), *Mii = malloc(ni * ni * sizeof *Mii);
    double *Psi = malloc(ni * nb * sizeof *Psi), *w = malloc(ni * sizeof *w);
    for (size_t j = 0; j < ni; j++)
        for (size_t i = 0; i < ni; i++) {
            Kii[i + j * ni] = K[ii[i] + ii[j] * n];
            Mii[i + j * ni] = M[ii[i] + ii[j] * n];
        }
    for (size_t j = 0; j < nb; j++)
        for (size_t i = 0; i < ni; i++) Psi[i + j * ni] = -K[ii[i] + beq[j] * n];
    double *F = malloc(ni * ni * sizeof *F);
    memcpy(F, Kii, ni * ni * sizeof *F);
    EXPECT_OK(ctx, fx_dense_posv(ni, nb, F, ni, Psi, ni, ctx));
    EXPECT_OK(ctx, fx_dense_sygv(ni, Kii, ni, Mii, ni, w, ctx));   /* Kii: the modes */
    /* T (n x nr), the fixed interface columns dropped */
    double *T = calloc(n * nr, sizeof *T);
    size_t nc = 0;
    for (size_t j = 0; j < nb; j++) {
        if (fixed[beq[j]]) continue;
        T[beq[j] + nc * n] = 1;
        for (size_t i = 0; i < ni; i++) T[ii[i] + nc * n] = Psi[i + j * ni];
        nc++;
    }
    for (size_t j = 0; j < m; j++, nc++)
        for (size_t i = 0; i < ni; i++) T[ii[i] + nc * n] = Kii[i + j * ni];
    double *W = malloc(n * nc * sizeof *W), *Kr = malloc(nc * nc * sizeof *Kr);
    double *Mr = malloc(nc * nc * sizeof *Mr), *wr = malloc(nc * sizeof *wr);
    fx_dense_gemm(0, 0, n, nc, n, 1.0, K, n, T, n, 0.0, W, n);
    fx_dense_gemm(1, 0, nc, nc, n, 1.0, T, n, W, n, 0.0, Kr, nc);
    fx_dense_gemm(0, 0, n, nc, n, 1.0, M, n, T, n, 0.0, W, n);
    fx_dense_gemm(1, 0, nc, nc, n, 1.0, T, n, W, n, 0.0, Mr, nc);
    EXPECT_OK(ctx, fx_dense_sygv(nc, Kr, nc, Mr, nc, wr, ctx));
    double *U = malloc(n * nc * sizeof *U), *MU = malloc(n * nc * sizeof *MU);
    fx_dense_gemm(0, 0, n, nc, nc, 1.0, T, n, Kr, nc, 0.0, U, n);
    fx_dense_gemm(0, 0, n, nc, n, 1.0, M, n, U, n, 0.0, MU, n);
    for (size_t j = 0; j < nc; j++) hz[j] = sqrt(fmax(wr[j], 0)) / (2 * M_PI);
    for (size_t j = 0; j < nc && j < 2 * Kc; j++) {
        double uu = 0;
        for (size_t i = 0; i < n; i++) uu += U[i + j * n] * MU[i + j * n];
        for (size_t k = 0; k < Kc; k++) {
            double xu = 0;
            for (size_t i = 0; i < n; i++) xu += Xf[i + k * n] * MU[i + j * n];
            mac[k + Kc * j] = xu * xu / uu;   /* the full modes are M-normalized */
        }
    }
    free(isb);
    free(ii);
    free(Kii);
    free(Mii);
    free(Psi);
    free(w);
    free(F);
    free(T);
    free(W);
    free(Kr);
    free(Mr);
    free(wr);
    free(U);
    free(MU);
    return nc;
}

int main(void)
{
    fx_ctx *ctx = fx_ctx_create();
    fx_ctx_set_verbosity(ctx, FX_LOG_ERROR);
    fe_model *geo = NULL;
    const double x0[2] = {0, 0};
    fe_system *sys = beam_system(&geo, 10, 2.0, x0, 1, 0, &steel, ctx);
    if (!sys) return 1;
    const size_t n = fe_system_ndof(sys);
    const char *spec[] = {"ENDS"}, *root[] = {"ROOT"};
    fx_idx *beq = NULL, *feq = NULL;
    size_t nb = 0, nf = 0;
    EXPECT_OK(ctx, red_select_dofs(sys, spec, 1, "interface", &beq, &nb, ctx));
    EXPECT_OK(ctx, red_select_dofs(sys, root, 1, "--fix", &feq, &nf, ctx));
    EXPECT_EQ_INT(nb, 6);
    EXPECT_EQ_INT(nf, 3);
    const size_t nm = 6, sweep[3] = {1, 2, 4}, Kc = 6;
    const red_opts ro = {.nmodes = nm};
    red_cb *cb = NULL;
    red_compare *r = NULL;
    EXPECT_OK(ctx, red_cb_create(&cb, sys, beq, nb, &ro, ctx));
    const red_compare_opts co = {.nmodes = RED_ALL_MODES, .ncompare = Kc, .sweep = sweep,
                                 .nsweep = 3, .fixeq = feq, .nfix = nf};
    if (cb) EXPECT_OK(ctx, red_compare_run(cb, sys, beq, nb, &co, &r, ctx));
    if (!r) return fx_test_done("red_compare") | 1;
    EXPECT_EQ_INT(r->K, Kc);
    EXPECT_EQ_INT(r->nfixed, 3);
    EXPECT_EQ_INT(r->nrigid, 0);
    EXPECT_EQ_INT(r->ncount, 4);

    /* The full model, dense: the root's DOFs removed. */
    double *K = NULL, *M = NULL;
    EXPECT_OK(ctx, fx_sparse_to_dense(fe_system_K(sys), &K, ctx));
    EXPECT_OK(ctx, fx_sparse_to_dense(fe_system_M(sys), &M, ctx));
    int *fixed = calloc(n, sizeof *fixed);
    for (size_t k = 0; k < nf; k++) fixed[feq[k]] = 1;
    const size_t nfr = n - nf;
    double *a = malloc(nfr * nfr * sizeof *a), *b = malloc(nfr * nfr * sizeof *b);
    double *wf = malloc(nfr * sizeof *wf), *Xf = calloc(n * Kc, sizeof *Xf);
    size_t *keep = malloc(nfr * sizeof *keep);
    for (size_t k = 0, q = 0; k < n; k++)
        if (!fixed[k]) keep[q++] = k;
    for (size_t j = 0; j < nfr; j++)
        for (size_t i = 0; i < nfr; i++) {
            a[i + j * nfr] = K[keep[i] + keep[j] * n];
            b[i + j * nfr] = M[keep[i] + keep[j] * n];
        }
    EXPECT_OK(ctx, fx_dense_sygv(nfr, a, nfr, b, nfr, wf, ctx));
    for (size_t k = 0; k < Kc; k++) {
        for (size_t i = 0; i < nfr; i++) Xf[keep[i] + k * n] = a[i + k * nfr];
        EXPECT_NEAR(r->full_hz[k], sqrt(wf[k]) / (2 * M_PI), 1e-9, 0);
    }
    /* Each count: frequencies, pairing and MAC against the reference. */
    for (size_t c = 0; c < r->ncount; c++) {
        const size_t m = r->count[c];
        EXPECT_EQ_INT(m, c ? sweep[c - 1] : nm);
        double hz[64], mac[6 * 12];
        const size_t nred = reference(n, K, M, beq, nb, fixed, m, Xf, Kc, hz, mac, ctx);
        EXPECT_EQ_INT(nred, 3 + m);   /* the tip's 3 DOFs and the modes */
        size_t npaired = 0;
        unsigned char used[12] = {0};
        for (size_t k = 0; k < Kc; k++) {
            const long got = r->reduced_index[k + c * Kc];
            if (got == RED_UNPAIRED) {
                EXPECT(isnan(r->mac[k + c * Kc]) && isnan(r->reduced_hz[k + c * Kc]));
                continue;
            }
            npaired++;
            EXPECT(got >= 0 && (size_t)got < nred && !used[got]);
            if (got < 0 || (size_t)got >= nred || used[got]) continue;
            used[got] = 1;
            /* a shape with a clear counterpart pairs with it */
            size_t best = 0;
            for (size_t j = 1; j < nred && j < 2 * Kc; j++)
                if (mac[k + Kc * j] > mac[k + Kc * best]) best = j;
            if (mac[k + Kc * best] > 0.5) EXPECT_EQ_INT(got, best);
            EXPECT_NEAR(r->mac[k + c * Kc], mac[k + Kc * got], 1e-8, 1e-12);
            EXPECT_NEAR(r->reduced_hz[k + c * Kc], hz[got], 1e-9, 0);
            if (got == (long)k) {   /* Rayleigh-Ritz: the k-th is an upper bound */
                EXPECT_NEAR(r->rel_error[k + c * Kc],
                            (hz[got] - r->full_hz[k]) / r->full_hz[k], 1e-6, 1e-12);
                EXPECT(r->rel_error[k + c * Kc] >= -1e-9);
            }
        }
        EXPECT_EQ_INT(npaired, nred < Kc ? nred : Kc);
        /* the modes below the truncation pair one to one, MAC near 1 */
        if (m >= 4)
            for (size_t k = 0; k < m && k < Kc; k++) {
                EXPECT_EQ_INT(r->reduced_index[k + c * Kc], k);
                EXPECT(r->mac[k + c * Kc] > 0.99);
            }
    }
    /* A fixed DOF off the interface is refused. */
    const char *mid[] = {"5"};
    fx_idx *meq = NULL;
    size_t nmid = 0;
    EXPECT_OK(ctx, red_select_dofs(sys, mid, 1, "--fix", &meq, &nmid, ctx));
    const red_compare_opts bad = {.nmodes = 2, .fixeq = meq, .nfix = nmid};
    red_compare *rb = NULL;
    EXPECT(red_compare_run(cb, sys, beq, nb, &bad, &rb, ctx) == FX_EINVAL && !rb);
    EXPECT(strstr(fx_ctx_status(ctx)->msg, "node 5 UX is not an interface DOF") != NULL);
    fx_ctx_clear(ctx);
    free(meq);
    red_compare_destroy(&r);
    red_cb_destroy(&cb, ctx);
    free(K);
    free(M);
    free(fixed);
    free(a);
    free(b);
    free(wf);
    free(Xf);
    free(keep);
    free(beq);
    free(feq);
    fe_system_destroy(&sys, ctx);
    fe_model_destroy(&geo);
    fx_ctx_destroy(&ctx);
    return fx_test_done("red_compare");
}
