/* Craig-Bampton reduction by the block formulas of docs/theory.md section 4.
 *
 * T = [I 0; Psi Phi] is never formed: Psi (ni x nb) and Phi (ni x nm) are
 * kept dense, and every product with T is done block by block. */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "flexcms/dense.h"
#include "flexcms/eig.h"
#include "red_impl.h"

struct red_cb {
    const fe_system *sys;
    size_t n, nb, ni, nm;
    fx_idx *beq, *ieq;     /* interface and interior equations             */
    fx_idx *pos;           /* per equation: b position, or -1 - i position */
    double *Psi, *Phi;     /* ni x nb, ni x nm                             */
    double factor_flops;   /* of K_ii's Cholesky factor                    */
    const eig_engine *eng; /* holds that factor instead (NULL: CHOLMOD)    */
    double *mom;           /* N x 9, column a + 3 b: int rho x_a phi^b dV of
                              each equation's field (for the centrifugal
                              loads; NULL: no geometric stiffness)          */
    red_body *body;
};

/* Constraint-mode solves go in column blocks of this width, which bounds
 * CHOLMOD's solve workspace while keeping the supernodal solve blocked. */
enum { SOLVE_BLOCK = 32 };

/* A rigid field is reproduced when K times it is this small (relative). */
static const double FREE_TOL = 1e-8;
/* Fixed-interface modes must diagonalize M_ii and K_ii to this. */
static const double MODE_TOL = 1e-8;
/* Constraint modes must reproduce rigid motion to this (relative). */
static const double REPRO_TOL = 1e-6;

void red_cb_destroy(red_cb **pcb, fx_ctx *ctx)
{
    (void)ctx;
    if (!pcb || !*pcb) return;
    red_cb *cb = *pcb;
    free(cb->beq);
    free(cb->ieq);
    free(cb->pos);
    free(cb->Psi);
    free(cb->Phi);
    free(cb->mom);
    red_body_destroy(&cb->body);
    free(cb);
    *pcb = NULL;
}

double red_cb_factor_flops(const red_cb *cb) { return cb->factor_flops; }

const red_body *red_cb_body(const red_cb *cb) { return cb->body; }

red_body *red_cb_take_body(red_cb *cb)
{
    red_body *b = cb->body;
    cb->body = NULL;
    return b;
}

static fx_code partition(red_cb *cb, const fx_idx *beq, size_t nb, fx_ctx *ctx)
{
    const size_t n = cb->n;
    if (nb == 0 || nb > n)
        return FX_FAIL(ctx, FX_EINVAL, "the interface has %zu of the model's %zu DOFs; "
                       "it needs at least one and at most all of them", nb, n);
    cb->nb = nb;
    cb->ni = n - nb;
    cb->beq = fx_malloc(ctx, nb, sizeof *cb->beq);
    cb->ieq = fx_malloc(ctx, cb->ni, sizeof *cb->ieq);
    cb->pos = fx_malloc(ctx, n, sizeof *cb->pos);
    if (!cb->beq || !cb->ieq || !cb->pos) return fx_ctx_code(ctx);
    for (size_t k = 0; k < n; k++) cb->pos[k] = 0;
    for (size_t k = 0; k < nb; k++) {
        if (beq[k] < 0 || (size_t)beq[k] >= n || (k && beq[k] <= beq[k - 1]))
            return FX_FAIL(ctx, FX_EINVAL, "interface equation %lld (entry %zu) is out of "
                           "range 0..%zu or not sorted and distinct", (long long)beq[k], k,
                           n - 1);
        cb->beq[k] = beq[k];
        cb->pos[beq[k]] = 1;
    }
    size_t nb_ = 0, ni_ = 0;
    for (size_t k = 0; k < n; k++) {
        if (cb->pos[k]) {
            cb->pos[k] = (fx_idx)nb_++;
        } else {
            cb->ieq[ni_] = (fx_idx)k;
            cb->pos[k] = -1 - (fx_idx)ni_++;
        }
    }
    return FX_OK;
}

/* A failed K_ii factorization, said in the user's terms. */
static fx_code refuse_singular(const red_cb *cb, fx_idx bad, fx_ctx *ctx)
{
    char where[96] = "an unknown DOF";
    if (bad >= 0 && (size_t)bad < cb->ni)
        fe_system_describe_dof(cb->sys, (size_t)cb->ieq[bad], where, sizeof where);
    return FX_PREFIX(ctx, FX_ENOTSPD, "the interior stiffness K_ii is singular at %s: the "
                   "interface (%zu DOFs) does not restrain all rigid-body motion of the "
                   "body, or the model has a mechanism or a DOF without stiffness there. "
                   "Craig-Bampton needs an interface that fixes the body (for example all "
                   "DOFs of a joint node, or translations of three non-collinear nodes); "
                   "this reduction does not shift free interiors", where, cb->nb);
}

static void symmetrize(double *A, size_t n)
{
    for (size_t j = 0; j < n; j++)
        for (size_t i = 0; i < j; i++) {
            const double v = 0.5 * (A[i + j * n] + A[j + i * n]);
            A[i + j * n] = A[j + i * n] = v;
        }
}

static double dot(const double *x, const double *y, size_t n)
{
    double s = 0;
    for (size_t k = 0; k < n; k++) s += x[k] * y[k];
    return s;
}

static double norm2(const double *x, size_t n) { return sqrt(dot(x, x, n)); }

/* Symmetric products A' B (n x n, inner dimension k) by column blocks of
 * this width: only the blocks on and above the diagonal are multiplied
 * (about half the flops of one gemm), then mirrored. */
enum { SYM_BLOCK = 256 };

/* C(0:j0+w, j0:j0+w) = A(:, 0:j0+w)' Bj, Bj the columns j0.. of B. */
static void sym_block(size_t k, const double *A, size_t lda, const double *Bj, size_t ldb,
                      size_t j0, size_t w, double *C, size_t ldc)
{
    fx_dense_gemm(1, 0, j0 + w, w, k, 1.0, A, lda, Bj, ldb, 0.0, C + j0 * ldc, ldc);
}

static void mirror_upper(double *C, size_t n, size_t ldc)
{
    for (size_t j = 0; j < n; j++)
        for (size_t i = j + 1; i < n; i++) C[i + j * ldc] = C[j + i * ldc];
}

/* C = A' B when the result is symmetric. */
static void gemm_symmetric(size_t n, size_t k, const double *A, size_t lda, const double *B,
                           size_t ldb, double *C, size_t ldc)
{
    for (size_t j0 = 0; j0 < n; j0 += SYM_BLOCK)
        sym_block(k, A, lda, B + j0 * ldb, ldb, j0, n - j0 < SYM_BLOCK ? n - j0 : SYM_BLOCK,
                  C, ldc);
    mirror_upper(C, n, ldc);
}

/* out = T' Y (n x ncol, leading dimension ldo) for ncol fields Y over the
 * equations (leading dimension ldy). */
static fx_code apply_Tt(const red_cb *cb, const double *Y, size_t ldy, size_t ncol,
                        double *out, size_t ldo, fx_ctx *ctx)
{
    const size_t nb = cb->nb, ni = cb->ni, nm = cb->nm;
    double *yi = fx_malloc(ctx, ni * (ncol ? ncol : 1), sizeof *yi);
    if (!yi) return fx_ctx_code(ctx);
    for (size_t c = 0; c < ncol; c++) {
        for (size_t q = 0; q < ni; q++) yi[q + c * ni] = Y[cb->ieq[q] + c * ldy];
        for (size_t k = 0; k < nb; k++) out[k + c * ldo] = Y[cb->beq[k] + c * ldy];
    }
    fx_dense_gemm(1, 0, nb, ncol, ni, 1.0, cb->Psi, ni, yi, ni, 1.0, out, ldo);
    if (nm) fx_dense_gemm(1, 0, nm, ncol, ni, 1.0, cb->Phi, ni, yi, ni, 0.0, out + nb, ldo);
    free(yi);
    return FX_OK;
}

fx_code red_cb_expand(const red_cb *cb, const double *q, size_t ldq, size_t ncol,
                      double *u, size_t ldu, fx_ctx *ctx)
{
    const size_t nb = cb->nb, ni = cb->ni, nm = cb->nm;
    if (ldq < nb + nm || ldu < cb->n)
        return FX_FAIL(ctx, FX_EINVAL, "red_cb_expand: leading dimensions %zu, %zu too "
                       "small for %zu reduced and %zu full rows", ldq, ldu, nb + nm, cb->n);
    double *ui = fx_malloc(ctx, ni * (ncol ? ncol : 1), sizeof *ui);
    if (!ui) return fx_ctx_code(ctx);
    fx_dense_gemm(0, 0, ni, ncol, nb, 1.0, cb->Psi, ni, q, ldq, 0.0, ui, ni);
    if (nm) fx_dense_gemm(0, 0, ni, ncol, nm, 1.0, cb->Phi, ni, q + nb, ldq, 1.0, ui, ni);
    for (size_t c = 0; c < ncol; c++) {
        for (size_t k = 0; k < nb; k++) u[cb->beq[k] + c * ldu] = q[k + c * ldq];
        for (size_t k = 0; k < ni; k++) u[cb->ieq[k] + c * ldu] = ui[k + c * ni];
    }
    free(ui);
    return FX_OK;
}

/* B <- K_ii^-1 B with the factor, CHOLMOD's or the engine's. */
static fx_code kii_solve(const red_cb *cb, fx_chol *F, double *B, size_t ncol, fx_ctx *ctx)
{
    return cb->eng ? cb->eng->solve_factored(cb->eng->data, B, cb->ni, ncol, ctx)
                   : fx_chol_solve(F, B, cb->ni, ncol, ctx);
}

/* Psi = -K_ii^{-1} K_ib, by multi-column solves with the factor. */
static fx_code constraint_modes(red_cb *cb, const cholmod_sparse *Kib, fx_chol *F,
                                fx_ctx *ctx)
{
    const size_t ni = cb->ni, nb = cb->nb;
    double t0 = fx_wtime();
    cb->Psi = fx_calloc(ctx, ni * nb, sizeof *cb->Psi);
    if (!cb->Psi) return fx_ctx_code(ctx);
    const fx_idx *Ap = Kib->p, *Ai = Kib->i;
    const double *Ax = Kib->x;
    for (size_t j = 0; j < nb; j++)
        for (fx_idx p = Ap[j]; p < Ap[j + 1]; p++) cb->Psi[Ai[p] + j * ni] -= Ax[p];
    for (size_t j = 0; j < nb; j += SOLVE_BLOCK) {
        const size_t w = nb - j < SOLVE_BLOCK ? nb - j : SOLVE_BLOCK;
        fx_code rc = kii_solve(cb, F, cb->Psi + j * ni, w, ctx);
        if (rc) return rc;
        fx_progress(ctx, "constraint modes", (double)(j + w), (double)nb);
    }
    fx_progress_end(ctx);
    fx_timing_add(ctx, "constraint modes", fx_wtime() - t0);
    return FX_OK;
}

/* K_cb and M_cb by the block formulas. */
static fx_code project(red_cb *cb, const cholmod_sparse *K, const cholmod_sparse *M,
                       const cholmod_sparse *Kii, const cholmod_sparse *Kib,
                       const cholmod_sparse *Mii,
                       const cholmod_sparse *Mib, const double *lambda, fx_ctx *ctx)
{
    const size_t nb = cb->nb, ni = cb->ni, nm = cb->nm, n = nb + nm;
    red_body *b = cb->body;
    double t0 = fx_wtime();
    cholmod_sparse *Kbb_s = NULL, *Mbb_s = NULL;
    double *Kbb = NULL, *Mbb = NULL, *W = NULL, *G = NULL, *Mbe = NULL;
    fx_code rc;
    if ((rc = fx_sparse_submatrix(K, cb->beq, (fx_idx)nb, cb->beq, (fx_idx)nb, &Kbb_s, ctx)) ||
        (rc = fx_sparse_submatrix(M, cb->beq, (fx_idx)nb, cb->beq, (fx_idx)nb, &Mbb_s, ctx)) ||
        (rc = fx_sparse_to_dense(Kbb_s, &Kbb, ctx)) ||
        (rc = fx_sparse_to_dense(Mbb_s, &Mbb, ctx)))
        goto done;
    const size_t wmax = nb < SYM_BLOCK ? nb : SYM_BLOCK;
    W = fx_malloc(ctx, ni * wmax, sizeof *W);
    G = fx_malloc(ctx, nb * nb, sizeof *G);
    Mbe = fx_calloc(ctx, nb * (nm ? nm : 1), sizeof *Mbe);
    if (!W || !G || !Mbe) {
        rc = fx_ctx_code(ctx);
        goto done;
    }
    /* Kbb_hat = K_bb + K_bi Psi */
    if ((rc = fx_sparse_mult(Kib, 1, 1.0, cb->Psi, ni, 1.0, Kbb, nb, nb, ctx))) goto done;
    symmetrize(Kbb, nb);
    /* Mbb_hat = M_bb + M_bi Psi + Psi' M_ib + Psi' M_ii Psi and
     * Mbe = (M_bi + Psi' M_ii) Phi = M_ib' Phi + W' Phi, W = M_ii Psi taken
     * by column blocks (ni x SYM_BLOCK, not ni x nb). */
    if ((rc = fx_sparse_mult(Mib, 1, 1.0, cb->Psi, ni, 0.0, G, nb, nb, ctx))) goto done;
    for (size_t j = 0; j < nb; j++)
        for (size_t i = 0; i < nb; i++) Mbb[i + j * nb] += G[i + j * nb] + G[j + i * nb];
    symmetrize(Mbb, nb);
    if (nm && (rc = fx_sparse_mult(Mib, 1, 1.0, cb->Phi, ni, 0.0, Mbe, nb, nm, ctx)))
        goto done;
    for (size_t j0 = 0; j0 < nb; j0 += SYM_BLOCK) {
        const size_t w = nb - j0 < SYM_BLOCK ? nb - j0 : SYM_BLOCK;
        if ((rc = fx_sparse_mult(Mii, 0, 1.0, cb->Psi + j0 * ni, ni, 0.0, W, ni, w, ctx)))
            goto done;
        sym_block(ni, cb->Psi, ni, W, ni, j0, w, G, nb);       /* Psi' M_ii Psi */
        if (nm) fx_dense_gemm(1, 0, w, nm, ni, 1.0, W, ni, cb->Phi, ni, 1.0, Mbe + j0, nb);
    }
    mirror_upper(G, nb, nb);
    for (size_t k = 0; k < nb * nb; k++) Mbb[k] += G[k];
    for (size_t j = 0; j < nb; j++)
        for (size_t i = 0; i < nb; i++) {
            b->K[i + j * n] = Kbb[i + j * nb];
            b->M[i + j * n] = Mbb[i + j * nb];
        }
    for (size_t k = 0; k < nm; k++) {
        for (size_t i = 0; i < nb; i++) {
            b->M[i + (nb + k) * n] = Mbe[i + k * nb];
            b->M[nb + k + i * n] = Mbe[i + k * nb];
        }
        b->K[nb + k + (nb + k) * n] = lambda[k];
        b->M[nb + k + (nb + k) * n] = 1.0;
    }
    /* Phi' M_ii Phi = I and Phi' K_ii Phi = Omega^2, as the modal blocks of
     * M_cb and K_cb assume: only then are they T' M T and T' K T (and the
     * Rayleigh-Ritz bounds hold).  An inaccurate eigenpair is refused. */
    if (nm) {
        double *MP = fx_malloc(ctx, ni * nm, sizeof *MP);
        double *PMP = fx_malloc(ctx, nm * nm, sizeof *PMP);
        if (!MP || !PMP ||
            (rc = fx_sparse_mult(Mii, 0, 1.0, cb->Phi, ni, 0.0, MP, ni, nm, ctx))) {
            free(MP);
            free(PMP);
            rc = fx_ctx_code(ctx);
            goto done;
        }
        fx_dense_gemm(1, 0, nm, nm, ni, 1.0, cb->Phi, ni, MP, ni, 0.0, PMP, nm);
        double e = 0;
        for (size_t j = 0; j < nm; j++)
            for (size_t i = 0; i < nm; i++)
                e = fmax(e, fabs(PMP[i + j * nm] - (i == j ? 1.0 : 0.0)));
        b->check_ortho = e;
        if ((rc = fx_sparse_mult(Kii, 0, 1.0, cb->Phi, ni, 0.0, MP, ni, nm, ctx))) {
            free(MP);
            free(PMP);
            goto done;
        }
        fx_dense_gemm(1, 0, nm, nm, ni, 1.0, cb->Phi, ni, MP, ni, 0.0, PMP, nm);
        double ek = 0;
        size_t worst = 0;
        for (size_t j = 0; j < nm; j++)
            for (size_t i = 0; i < nm; i++) {
                const double d = fabs(PMP[i + j * nm] - (i == j ? lambda[j] : 0.0)) /
                                 fmax(lambda[nm - 1], DBL_MIN);
                if (d > ek) {
                    ek = d;
                    worst = j;
                }
            }
        free(MP);
        free(PMP);
        if (e > MODE_TOL || ek > MODE_TOL) {
            rc = FX_FAIL(ctx, FX_ENOCONV, "fixed-interface mode %zu (%.6g Hz) is not an "
                         "accurate eigenpair of the interior (Phi' M_ii Phi - I: %.2g, "
                         "Phi' K_ii Phi - Omega^2: %.2g relative, above %.0e), so K_cb and "
                         "M_cb would not be a projection of the model", worst + 1,
                         sqrt(fmax(lambda[worst], 0.0)) / (2 * M_PI), e, ek, MODE_TOL);
            goto done;
        }
    }
    fx_timing_add(ctx, "projection", fx_wtime() - t0);
done:
    fx_sparse_free(&Kbb_s, ctx);
    fx_sparse_free(&Mbb_s, ctx);
    free(Kbb);
    free(Mbb);
    free(W);
    free(G);
    free(Mbe);
    return rc;
}

/* e_a x x (a = 0, 1, 2), component c (0, 1, 2). */
static double cross_e(int a, const double *x, int c)
{
    static const int next[3] = {1, 2, 0};
    const int a1 = next[a], a2 = next[a1];
    if (c == a2) return x[a1];
    if (c == a1) return -x[a2];
    return 0;
}

/* Rigid fields R (n x 7): t_x t_y t_z r_x r_y r_z and the position field
 * X0; returns 0 without node coordinates. */
static int rigid_fields(const fe_system *sys, double *R, double *size)
{
    const size_t n = fe_system_ndof(sys);
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (size_t j = 0; j < n; j++) {
        const double *x = fe_system_dof_xyz(sys, j);
        if (!x) return 0;
        const int c = fe_system_dof_comp(sys, j) - 1;
        for (int a = 0; a < 3; a++) {
            lo[a] = fmin(lo[a], x[a]);
            hi[a] = fmax(hi[a], x[a]);
            R[j + (size_t)a * n] = c == a;
            R[j + (size_t)(3 + a) * n] = c < 3 ? cross_e(a, x, c) : (c - 3 == a);
        }
        R[j + 6 * n] = c < 3 ? x[c] : 0;
    }
    *size = 0;
    for (int a = 0; a < 3; a++) *size += (hi[a] - lo[a]) * (hi[a] - lo[a]);
    *size = sqrt(*size);
    return 1;
}

/* First moments s_d from C[a + 3 c] = t_a' M r_c: s_d = t_e' M r_f =
 * -t_f' M r_e for (d, e, f) cyclic.  Rigid fields are exact in the
 * independent DOFs also when couplings made nodes dependent (whose position
 * field X0 is not), so these are the model's moments; seen[d] = 0 where
 * neither pair of fields exists (a planar model's s_z, a 1-D chain), and
 * s_d is then left as it is. */
static void moments_from_rotations(const double C[9], const int used[6], double s[3],
                                   int seen[3])
{
    for (int d = 0; d < 3; d++) {
        const int e = (d + 1) % 3, f = (d + 2) % 3;
        const int hp = used[e] && used[3 + f], hq = used[f] && used[3 + e];
        const double p = C[e + 3 * f], q = -C[f + 3 * e];
        seen[d] = hp || hq;
        if (seen[d]) s[d] = hp && hq ? 0.5 * (p + q) : hp ? p : q;
    }
}

/* Mass, first moment and inertia of the full model; Ct and Cr; the
 * rigid-body and mass-property checks of the reduced model. */
static fx_code invariants(red_cb *cb, const cholmod_sparse *K, const cholmod_sparse *M,
                          fx_ctx *ctx)
{
    const size_t n = cb->n, nb = cb->nb, ni = cb->ni, nr = nb + cb->nm;
    red_body *b = cb->body;
    double t0 = fx_wtime();
    double *R = fx_malloc(ctx, n * 7, sizeof *R);
    double *MR = fx_malloc(ctx, n * 7, sizeof *MR);
    double *KR = fx_malloc(ctx, n * 6, sizeof *KR);
    double *row = fx_malloc(ctx, nr * 6, sizeof *row);     /* T' M R, 6 fields */
    double *Rb = fx_malloc(ctx, nb * 6, sizeof *Rb);
    double *KRb = fx_malloc(ctx, nb * 6, sizeof *KRb);
    double *MRb = fx_malloc(ctx, nb * 6, sizeof *MRb);
    double *Ei = NULL;                                     /* R_i - Psi R_b */
    fx_code rc = fx_ctx_code(ctx);
    if (rc) goto done;
    double size = 0;
    const int geo = rigid_fields(cb->sys, R, &size);
    b->check_rigid_residual = b->check_mass_rel = b->check_com_rel = NAN;
    b->check_inertia_rel = b->check_rigid_repro = NAN;
    if (!geo) {
        /* Translations need no coordinates: mass and Ct are still exact. */
        for (size_t j = 0; j < n; j++) {
            const int c = fe_system_dof_comp(cb->sys, j) - 1;
            for (int a = 0; a < 3; a++) R[j + (size_t)a * n] = c == a;
            for (int a = 3; a < 7; a++) R[j + (size_t)a * n] = 0;
        }
        fx_warn(ctx, "the model has no node coordinates: the body's first moment, "
                "inertia tensor and Cr, and the rigid-body checks, are not available "
                "(NaN)");
    }
    if ((rc = fx_sparse_mult(M, 0, 1.0, R, n, 0.0, MR, n, 7, ctx)) ||
        (rc = fx_sparse_mult(K, 0, 1.0, R, n, 0.0, KR, n, 6, ctx)))
        goto done;
    b->mass = 0;
    for (int a = 0; a < 3 && b->mass == 0; a++)
        b->mass = dot(R + (size_t)a * n, MR + (size_t)a * n, n);
    int used[6];
    for (int a = 0; a < 6; a++) used[a] = norm2(R + (size_t)a * n, n) > 0;
    if (geo) {
        /* t_a' M X0 is the first moment only without couplings: X0 in the
         * independent DOFs puts a dependent node at its master's position.
         * The rigid rotations give it exactly; X0 where they cannot. */
        double C[9];
        int seen[3];
        for (int a = 0; a < 3; a++) {
            b->first_moment[a] = dot(R + (size_t)a * n, MR + 6 * n, n);
            for (int c = 0; c < 3; c++)
                C[a + 3 * c] = dot(R + (size_t)a * n, MR + (size_t)(3 + c) * n, n);
        }
        moments_from_rotations(C, used, b->first_moment, seen);
    }
    if ((rc = apply_Tt(cb, MR, n, 6, row, nr, ctx))) goto done;
    for (int a = 0; a < 3; a++) {
        if (!geo) b->first_moment[a] = NAN;
        for (int c = 0; c < 3; c++)
            b->inertia[a + 3 * c] = geo ? dot(R + (size_t)(3 + a) * n,
                                              MR + (size_t)(3 + c) * n, n) : NAN;
        for (size_t j = 0; j < nr; j++) {
            b->Ct[a + 3 * j] = row[j + (size_t)a * nr];
            b->Cr[a + 3 * j] = geo ? row[j + (size_t)(3 + a) * nr] : NAN;
        }
    }
    if (!geo) goto timed;

    /* Is the model free-free (K annihilates every non-zero rigid field)? */
    const double knorm = fx_sparse_norm1(K, ctx);
    int is_free = 1;
    for (int a = 0; a < 6; a++) {
        const double rn = norm2(R + (size_t)a * n, n);
        if (used[a] && norm2(KR + (size_t)a * n, n) > FREE_TOL * knorm * rn) is_free = 0;
    }
    if (!is_free) {
        fx_info(ctx, "the model is not free-free (constraints or grounded springs): the "
                "rigid-body and mass-property checks do not apply");
        goto timed;
    }
    /* The constraint modes reproduce rigid motion: R_i = Psi R_b. */
    for (int a = 0; a < 6; a++) {
        double *rb = Rb + (size_t)a * nb;
        for (size_t k = 0; k < nb; k++) rb[k] = R[cb->beq[k] + (size_t)a * n];
    }
    Ei = fx_malloc(ctx, ni * 6, sizeof *Ei);
    if (!Ei) {
        rc = fx_ctx_code(ctx);
        goto done;
    }
    for (int a = 0; a < 6; a++)
        for (size_t q = 0; q < ni; q++) Ei[q + (size_t)a * ni] = R[cb->ieq[q] + (size_t)a * n];
    fx_dense_gemm(0, 0, ni, 6, nb, -1.0, cb->Psi, ni, Rb, nb, 1.0, Ei, ni);
    double repro = 0;
    int worst = 0;
    for (int a = 0; a < 6; a++) {
        if (!used[a]) continue;
        const double e = norm2(Ei + (size_t)a * ni, ni) / norm2(R + (size_t)a * n, n);
        if (e > repro) {
            repro = e;
            worst = a;
        }
    }
    b->check_rigid_repro = repro;
    if (repro > REPRO_TOL) {
        static const char *const motion[6] = {
            "translation in x", "translation in y", "translation in z",
            "rotation about x", "rotation about y", "rotation about z"};
        rc = FX_FAIL(ctx, FX_ESINGULAR, "the interface (%zu DOFs) does not restrain all "
                     "rigid-body motion of the body: its constraint modes do not reproduce "
                     "the rigid %s (relative error %.2g > %.0e), so K_ii is singular to "
                     "round-off. Add interface DOFs that fix the body (for example all DOFs "
                     "of a joint node); this reduction does not shift free interiors", nb,
                     motion[worst], repro, REPRO_TOL);
        goto done;
    }
    /* K_cb and M_cb applied to the interface rigid vectors. */
    fx_dense_gemm(0, 0, nb, 6, nb, 1.0, b->K, nr, Rb, nb, 0.0, KRb, nb);
    fx_dense_gemm(0, 0, nb, 6, nb, 1.0, b->M, nr, Rb, nb, 0.0, MRb, nb);
    /* Scaled by the unreduced interface block: K_cb's own is ~0 for a
     * statically determinate interface. */
    cholmod_sparse *Kbb = NULL;
    if ((rc = fx_sparse_submatrix(K, cb->beq, (fx_idx)nb, cb->beq, (fx_idx)nb, &Kbb, ctx)))
        goto done;
    double kf = 0;
    {
        const fx_idx *Kp = Kbb->p, *Ki = Kbb->i;
        const double *Kx = Kbb->x;
        for (size_t j = 0; j < nb; j++)
            for (fx_idx p = Kp[j]; p < Kp[j + 1]; p++)
                kf += (Kbb->stype && (size_t)Ki[p] != j ? 2 : 1) * Kx[p] * Kx[p];
    }
    fx_sparse_free(&Kbb, ctx);
    kf = sqrt(kf);
    double res = 0;
    for (int a = 0; a < 6; a++) {
        const double rn = norm2(Rb + (size_t)a * nb, nb);
        if (used[a] && rn > 0)
            res = fmax(res, norm2(KRb + (size_t)a * nb, nb) / (kf * rn));
    }
    b->check_rigid_residual = res;
    /* Mass properties of M_cb: m = t' M t, first moments from t_b' M r_c
     * (t_x' M r_y = s_z and so on), J_ab = r_a' M r_b. */
    double mcb = 0, C[9], Jcb[9];
    for (int a = 0; a < 3 && mcb == 0; a++)
        mcb = dot(Rb + (size_t)a * nb, MRb + (size_t)a * nb, nb);
    for (int a = 0; a < 3; a++)
        for (int c = 0; c < 3; c++) {
            C[a + 3 * c] = dot(Rb + (size_t)a * nb, MRb + (size_t)(3 + c) * nb, nb);
            Jcb[a + 3 * c] = dot(Rb + (size_t)(3 + a) * nb, MRb + (size_t)(3 + c) * nb, nb);
        }
    /* s_d = t_e' M r_f = -t_f' M r_e; a planar model has only one of the
     * two, and a model without the fields (a 1-D chain) neither. */
    double scb[3] = {0};
    int seen[3];
    moments_from_rotations(C, used, scb, seen);
    b->check_mass_rel = fabs(mcb - b->mass) / b->mass;
    double dc = 0, dj = 0, jn = 0;
    int nseen = 0;
    for (int a = 0; a < 3; a++) {
        if (!seen[a]) continue;
        const double d = scb[a] / mcb - b->first_moment[a] / b->mass;
        dc += d * d;
        nseen++;
    }
    for (int k = 0; k < 9; k++) {
        dj += (Jcb[k] - b->inertia[k]) * (Jcb[k] - b->inertia[k]);
        jn += b->inertia[k] * b->inertia[k];
    }
    b->check_com_rel = !nseen ? NAN : size > 0 ? sqrt(dc) / size : sqrt(dc);
    b->check_inertia_rel = jn > 0 ? sqrt(dj / jn) : sqrt(dj);
timed:
    fx_timing_add(ctx, "checks", fx_wtime() - t0);
done:
    free(R);
    free(MR);
    free(KR);
    free(row);
    free(Rb);
    free(KRb);
    free(MRb);
    free(Ei);
    return rc;
}

/* Rows of T (the identity on the interface, [Psi Phi] inside) at the
 * equations eq[0..ne), into Tr (ne x n, leading dimension ne). */
static void gather_T(const red_cb *cb, const fx_idx *eq, size_t ne, double *Tr)
{
    const size_t nb = cb->nb, ni = cb->ni, n = nb + cb->nm;
    for (size_t c = 0; c < n; c++) {
        const double *col = c < nb ? cb->Psi + c * ni : cb->Phi + (c - nb) * ni;
        double *out = Tr + c * ne;
        for (size_t r = 0; r < ne; r++) {
            const fx_idx p = cb->pos[eq[r]];
            out[r] = p >= 0 ? (double)((size_t)p == c) : col[-1 - p];
        }
    }
}

/* The equations where G has a row (rows) and a column (cols) entry. */
static fx_code support(const cholmod_sparse *G, fx_idx **rows, size_t *nr, fx_idx **cols,
                       size_t *nc, fx_ctx *ctx)
{
    const size_t N = G->nrow;
    const fx_idx *Gp = G->p, *Gi = G->i;
    char *mark = fx_calloc(ctx, N, 1);
    *rows = fx_malloc(ctx, N, sizeof **rows);
    *cols = fx_malloc(ctx, N, sizeof **cols);
    if (!mark || !*rows || !*cols) {
        free(mark);
        return fx_ctx_code(ctx);
    }
    *nc = 0;
    for (size_t j = 0; j < N; j++) {
        if (Gp[j + 1] > Gp[j]) (*cols)[(*nc)++] = (fx_idx)j;
        for (fx_idx p = Gp[j]; p < Gp[j + 1]; p++) mark[Gi[p]] = 1;
    }
    *nr = 0;
    for (size_t k = 0; k < N; k++)
        if (mark[k]) (*rows)[(*nr)++] = (fx_idx)k;
    free(mark);
    return FX_OK;
}

/* S_ac = T' G T over the support of G only: a shell's or solid's G_ac has
 * rows at the DOFs that move component a (a third or a sixth of them), so
 * the gathered rows of T make the products that much smaller than with T
 * over all equations, and a symmetric S_aa needs only its triangle. */
static fx_code field_pair(const red_cb *cb, const cholmod_sparse *G, int symmetric,
                          double *S, fx_ctx *ctx)
{
    const size_t n = cb->nb + cb->nm;
    fx_idx *rows = NULL, *cols = NULL;
    size_t nr = 0, nc = 0;
    double *Tr = NULL, *Tc = NULL, *W = NULL;
    cholmod_sparse *Gs = NULL;
    fx_code rc = support(G, &rows, &nr, &cols, &nc, ctx);
    if (rc) goto done;
    if (nr == 0 || nc == 0) {
        memset(S, 0, n * n * sizeof *S);
        goto done;
    }
    symmetric = symmetric && nr == nc && !memcmp(rows, cols, nr * sizeof *rows);
    Tr = fx_malloc(ctx, nr * n, sizeof *Tr);
    Tc = symmetric ? Tr : fx_malloc(ctx, nc * n, sizeof *Tc);
    W = fx_malloc(ctx, nr * n, sizeof *W);
    if (!Tr || !Tc || !W) {
        rc = fx_ctx_code(ctx);
        goto done;
    }
    gather_T(cb, rows, nr, Tr);
    if (!symmetric) gather_T(cb, cols, nc, Tc);
    if ((rc = fx_sparse_submatrix(G, rows, (fx_idx)nr, cols, (fx_idx)nc, &Gs, ctx)) ||
        (rc = fx_sparse_mult(Gs, 0, 1.0, Tc, nc, 0.0, W, nr, n, ctx)))
        goto done;
    if (symmetric) gemm_symmetric(n, nr, Tr, nr, W, nr, S, n);
    else fx_dense_gemm(1, 0, n, n, nr, 1.0, Tr, nr, W, nr, 0.0, S, n);
done:
    fx_sparse_free(&Gs, ctx);
    if (Tc != Tr) free(Tc);
    free(Tr);
    free(W);
    free(rows);
    free(cols);
    return rc;
}

/* S and sx from src/fe's field mass matrices, when the system was assembled
 * from a model with elements; checked by t_a' G_aa t_a = m. */
static fx_code field_mass(red_cb *cb, fx_ctx *ctx)
{
    red_body *b = cb->body;
    const fe_model *m = fe_system_model(cb->sys);
    const size_t N = cb->n, n = b->n;
    if (!m || fe_model_nelements(m) == 0 || !fe_system_assembled(cb->sys)) {
        fx_info(ctx, "no element model: the field-mass data S and sx are not available");
        return FX_OK;
    }
    const double t0 = fx_wtime();
    const int na = b->dim == 2 ? 2 : 3;
    double *xg = fx_malloc(ctx, 2 * N * (size_t)na, sizeof *xg), *t = fx_malloc(ctx, N, sizeof *t);
    double *Gt = fx_malloc(ctx, N, sizeof *Gt);
    double *S = fx_malloc(ctx, n * n, sizeof *S), *sx = fx_malloc(ctx, 2 * n, sizeof *sx);
    fx_code rc = fx_ctx_code(ctx);
    cholmod_sparse *Gs[3] = {NULL, NULL, NULL};
    if (rc) goto done;
    for (int a = 0; a < na && !rc; a++) {
        /* G_aa .. G_a,na-1 in one pass over the elements */
        int ab[6];
        for (int c = a; c < na; c++) {
            ab[2 * (c - a)] = a;
            ab[2 * (c - a) + 1] = c;
        }
        const double ta = fx_wtime();
        rc = fe_assemble_field_mass_pairs(cb->sys, na - a, ab, Gs, xg, ctx);
        fx_timing_add(ctx, "field mass assembly", fx_wtime() - ta);
        if (rc) {
            if (rc == FX_ENOMEM) goto done;
            fx_warn(ctx, "field mass matrices unavailable (%s): S and sx are not stored",
                    fx_ctx_status(ctx)->msg);
            fx_ctx_clear(ctx);
            rc = FX_OK;
            goto done;
        }
        for (int c = a; c < na && !rc; c++) {
            const cholmod_sparse *G = Gs[c - a];
            const double *xgc = xg + 2 * N * (size_t)(c - a);
            if (a == c) {
                /* A rigid translation in a carries the whole mass. */
                for (size_t j = 0; j < N; j++) t[j] = fe_system_dof_comp(cb->sys, j) == a + 1;
                if ((rc = fx_sparse_mult(G, 0, 1.0, t, N, 0.0, Gt, N, 1, ctx))) goto done;
                double mt = 0;
                for (size_t j = 0; j < N; j++) mt += t[j] * Gt[j];
                if (!(fabs(mt - b->mass) <= 1e-8 * fabs(b->mass))) {
                    fx_warn(ctx, "field mass G_%c%c carries mass %.10g, not the model's %.10g: "
                            "S and sx are not stored", "xyz"[a], "xyz"[a], mt, b->mass);
                    goto done;
                }
            }
            if ((rc = field_pair(cb, G, a == c, S, ctx))) goto done;
            double *Sab = b->S + (size_t)(a + 3 * c) * n * n, *Sba = b->S + (size_t)(c + 3 * a) * n * n;
            for (size_t j = 0; j < n; j++)
                for (size_t i = 0; i < n; i++) {
                    Sab[i + j * n] = S[i + j * n];
                    Sba[j + i * n] = S[i + j * n];
                }
            if (cb->mom) {
                memcpy(cb->mom + (size_t)(a + 3 * c) * N, xgc, N * sizeof *xgc);
                memcpy(cb->mom + (size_t)(c + 3 * a) * N, xgc + (a != c ? N : 0),
                       N * sizeof *xgc);
            }
            /* sx_ab = T' G_ab' X0 and sx_ba = T' G_ba' X0 = T' G_ab X0. */
            if ((rc = apply_Tt(cb, xgc, N, a != c ? 2 : 1, sx, n, ctx))) goto done;
            memcpy(b->sx + (size_t)(a + 3 * c) * n, sx, n * sizeof *sx);
            if (a != c) memcpy(b->sx + (size_t)(c + 3 * a) * n, sx + n, n * sizeof *sx);
        }
        for (int k = 0; k < 3; k++) fx_sparse_free(&Gs[k], ctx);
    }
    b->have_field_mass = 1;
done:
    if (!b->have_field_mass) {
        memset(b->S, 0, 9 * n * n * sizeof *b->S);
        memset(b->sx, 0, 9 * n * sizeof *b->sx);
    }
    for (int k = 0; k < 3; k++) fx_sparse_free(&Gs[k], ctx);
    free(xg);
    free(t);
    free(Gt);
    free(S);
    free(sx);
    fx_timing_add(ctx, "field mass", fx_wtime() - t0);
    return rc;
}

/* Whether the body's elements all have a geometric stiffness in src/fe
 * (trusses and beams). */
static int has_geometric(const fe_system *sys)
{
    const fe_model *m = fe_system_model(sys);
    if (!m || fe_model_nelements(m) == 0 || !fe_system_assembled(sys)) return 0;
    for (size_t e = 0; e < fe_model_nelements(m); e++) {
        fe_element_view v;
        fe_model_element(m, e, &v);
        if (v.type != FE_TRUSS2 && v.type != FE_BEAM2 && v.type != FE_BEAM2_TIM) return 0;
    }
    return 1;
}

/* Kw: for each product w_a w_b the centrifugal load f = sum_ab A_ba
 * int rho x_a phi^b (|w|^2 x - w (w.x) = A x per unit product), the
 * interior's static response with the interface held, and T' K_sigma T;
 * Kb: T' K_sigma T of each constraint mode (a unit displacement of one
 * interface DOF, the others held, the interior unloaded). */
static fx_code geometric(red_cb *cb, fx_chol *F, fx_ctx *ctx)
{
    red_body *b = cb->body;
    const size_t N = cb->n, n = b->n, ni = cb->ni;
    /* per product: (a, b, coefficient) terms of f; a + 3 b indexes mom */
    static const struct { int na; int a[2], b[2]; double c[2]; } prod[6] = {
        {2, {1, 2}, {1, 2}, {1, 1}}, {2, {0, 2}, {0, 2}, {1, 1}}, {2, {0, 1}, {0, 1}, {1, 1}},
        {2, {1, 0}, {0, 1}, {-1, -1}}, {2, {2, 1}, {1, 2}, {-1, -1}},
        {2, {0, 2}, {2, 0}, {-1, -1}}};
    const double t0 = fx_wtime();
    double *u = fx_malloc(ctx, N, sizeof *u), *ui = fx_malloc(ctx, ni + 1, sizeof *ui);
    double *S = fx_malloc(ctx, n * n, sizeof *S);
    cholmod_sparse *Kg = NULL;
    fx_code rc = fx_ctx_code(ctx);
    if (!rc) rc = red_body_alloc_geometric(b, ctx);
    for (size_t p = 0; p < 6 + cb->nb && !rc; p++) {
        memset(u, 0, N * sizeof *u);
        if (p < 6) {
            for (size_t q = 0; q < ni; q++) {
                double f = 0;
                for (int k = 0; k < prod[p].na; k++)
                    f += prod[p].c[k] * cb->mom[(size_t)(prod[p].a[k] + 3 * prod[p].b[k]) * N +
                                                (size_t)cb->ieq[q]];
                ui[q] = f;
            }
            if (ni && (rc = kii_solve(cb, F, ui, 1, ctx))) break;
        } else {
            const size_t k = p - 6;
            memcpy(ui, cb->Psi + k * ni, ni * sizeof *ui);
            u[cb->beq[k]] = 1.0;
        }
        for (size_t q = 0; q < ni; q++) u[cb->ieq[q]] = ui[q];
        if ((rc = fe_assemble_geometric(cb->sys, u, &Kg, NULL, ctx)) ||
            (rc = field_pair(cb, Kg, 1, S, ctx)))
            break;
        fx_sparse_free(&Kg, ctx);
        symmetrize(S, n);
        memcpy(p < 6 ? b->Kw + p * n * n : b->Kb + (p - 6) * n * n, S, n * n * sizeof *S);
    }
    fx_sparse_free(&Kg, ctx);
    free(u);
    free(ui);
    free(S);
    fx_timing_add(ctx, "geometric stiffness", fx_wtime() - t0);
    return rc;
}

/* Strain and stress rows at the gauges: E T_cb and S T_cb, row by row
 * (T' e for each row e of fe's 6 x n operators). */
static fx_code gauges(red_cb *cb, const red_opts *o, fx_ctx *ctx)
{
    red_body *b = cb->body;
    const size_t N = cb->n, n = b->n, ng = o->ngauge;
    fx_code rc = red_body_alloc_gauges(b, ng, ctx);
    if (rc) return rc;
    double *e = fx_malloc(ctx, 6 * N, sizeof *e), *row = fx_malloc(ctx, 6 * n, sizeof *row);
    cholmod_sparse *E = NULL, *S = NULL;
    if (!e || !row) rc = fx_ctx_code(ctx);
    for (size_t g = 0; g < ng && !rc; g++) {
        b->gelem[g] = o->gauge_elem[g];
        memcpy(b->gxi + 3 * g, o->gauge_xi + 3 * g, 3 * sizeof *b->gxi);
        if ((rc = fe_strain_operator(cb->sys, o->gauge_elem[g], o->gauge_xi + 3 * g, &E, &S,
                                     ctx)))
            break;
        for (int w = 0; w < 2; w++) {
            const cholmod_sparse *A = w ? S : E;
            double *out = w ? b->Srec : b->Erec;
            const fx_idx *Ap = A->p, *Ai = A->i;
            const double *Ax = A->x;
            memset(e, 0, 6 * N * sizeof *e);          /* the 6 rows, as columns */
            for (size_t j = 0; j < N; j++)
                for (fx_idx p = Ap[j]; p < Ap[j + 1]; p++) e[j + (size_t)Ai[p] * N] += Ax[p];
            if ((rc = apply_Tt(cb, e, N, 6, row, n, ctx))) break;
            for (size_t c = 0; c < 6; c++)
                for (size_t k = 0; k < n; k++) out[6 * g + c + k * 6 * ng] = row[k + c * n];
        }
        fx_sparse_free(&E, ctx);
        fx_sparse_free(&S, ctx);
    }
    fx_sparse_free(&E, ctx);
    fx_sparse_free(&S, ctx);
    free(e);
    free(row);
    return rc;
}

/* Rows of T_fe T_cb at the requested all-DOF indices. */
static fx_code recovery(red_cb *cb, const red_opts *o, fx_ctx *ctx)
{
    red_body *b = cb->body;
    const size_t nb = cb->nb, ni = cb->ni, nm = cb->nm, nr = nb + nm, nrec = o->nrec;
    const size_t nall = fe_system_nall(cb->sys);
    const cholmod_sparse *Tfe = fe_system_T(cb->sys);
    cholmod_sparse *Tt = NULL;
    if (Tfe && !(Tt = cholmod_l_transpose((cholmod_sparse *)Tfe, 1, fx_cholmod(ctx))))
        return fx_cholmod_fail(ctx, "transpose of the constraint map T");
    for (size_t r = 0; r < nrec; r++) {
        const fx_idx k = o->rec[r];
        if (k < 0 || (size_t)k >= nall) {
            fx_sparse_free(&Tt, ctx);
            return FX_FAIL(ctx, FX_EINVAL, "recovery DOF %lld outside 0..%zu",
                           (long long)k, nall - 1);
        }
        b->rnode[r] = fe_system_all_node(cb->sys, (size_t)k);
        b->rcomp[r] = fe_system_all_comp(cb->sys, (size_t)k);
        const double *x = fe_system_node_xyz(cb->sys, b->rnode[r]);
        if (x) memcpy(b->rxyz + 3 * r, x, 3 * sizeof *x);
        fx_idx p0 = 0, p1 = 1;
        const fx_idx *Ti = &k;
        const double one = 1.0, *Tx = &one;
        if (Tt) {
            const fx_idx *Tp = Tt->p;
            p0 = Tp[k];
            p1 = Tp[k + 1];
            Ti = (const fx_idx *)Tt->i;
            Tx = Tt->x;
        }
        for (fx_idx p = p0; p < p1; p++) {
            const fx_idx j = Ti[Tt ? p : 0];
            const double w = Tx[Tt ? p : 0];
            const fx_idx pj = cb->pos[j];
            if (pj >= 0) {
                b->Trec[r + (size_t)pj * nrec] += w;
                continue;
            }
            const size_t q = (size_t)(-1 - pj);
            for (size_t c = 0; c < nb; c++) b->Trec[r + c * nrec] += w * cb->Psi[q + c * ni];
            for (size_t c = 0; c < nm; c++)
                b->Trec[r + (nb + c) * nrec] += w * cb->Phi[q + c * ni];
        }
    }
    (void)nr;
    fx_sparse_free(&Tt, ctx);
    return FX_OK;
}

static void release_factor(red_cb *cb, fx_chol **F, fx_ctx *ctx)
{
    fx_chol_destroy(F, ctx);
    if (cb->eng) cb->eng->release(cb->eng->data);
    cb->eng = NULL;
}

fx_code red_cb_create(red_cb **out, const fe_system *sys, const fx_idx *beq, size_t nb,
                      const red_opts *o, fx_ctx *ctx)
{
    red_cb *cb = fx_calloc(ctx, 1, sizeof *cb);
    if (!cb) return fx_ctx_code(ctx);
    cb->sys = sys;
    cb->n = fe_system_ndof(sys);
    const cholmod_sparse *K = fe_system_K(sys), *M = fe_system_M(sys);
    cholmod_sparse *Kii = NULL, *Mii = NULL, *Kib = NULL, *Mib = NULL;
    fx_chol *F = NULL;
    double *lambda = NULL, missed = NAN;
    fx_code rc;
    /* Two pieces can each hang on the interface and pass every check of
     * the reduction: refuse them here (a deleted element line does it). */
    fe_pieces pc;
    if ((rc = fe_system_pieces(sys, &pc, ctx))) goto fail;
    if (pc.count > 1) {
        rc = FX_FAIL(ctx, FX_EINVAL, "the body is in %zu pieces that no element joins: "
                     "node %ld's piece has %zu DOFs, node %ld's %zu (a missing element or "
                     "coupling?)", pc.count, pc.node[0], pc.ndof[0], pc.node[1], pc.ndof[1]);
        goto fail;
    }
    if ((rc = partition(cb, beq, nb, ctx))) goto fail;
    const size_t ni = cb->ni;
    if ((rc = fx_sparse_submatrix(K, cb->ieq, (fx_idx)ni, cb->ieq, (fx_idx)ni, &Kii, ctx)) ||
        (rc = fx_sparse_submatrix(M, cb->ieq, (fx_idx)ni, cb->ieq, (fx_idx)ni, &Mii, ctx)) ||
        (rc = fx_sparse_submatrix(K, cb->ieq, (fx_idx)ni, cb->beq, (fx_idx)nb, &Kib, ctx)) ||
        (rc = fx_sparse_submatrix(M, cb->ieq, (fx_idx)ni, cb->beq, (fx_idx)nb, &Mib, ctx)))
        goto fail;
    if (ni == 0) {
        /* Every DOF is interface (one truss or beam element between two
         * joints): T = I, the body is the model itself, exactly. */
        if (o->nmodes)
            fx_warn(ctx, "the interface takes all %zu DOFs: there is no interior, so no "
                    "fixed-interface mode (-n %zu ignored); the body is exact", nb,
                    o->nmodes);
        if (!(cb->Psi = fx_calloc(ctx, 1, sizeof *cb->Psi))) {
            rc = fx_ctx_code(ctx);
            goto fail;
        }
        missed = 0;
    } else {
        fx_idx bad = -1;
        if (o->engine) {
            if ((rc = o->engine->factor(o->engine->data, Kii, "K_ii", ctx))) goto fail;
            cb->eng = o->engine;
            cb->factor_flops = o->engine->factor_flops(o->engine->data);
        } else if ((rc = fx_chol_create(&F, Kii, "K_ii", &bad, ctx))) {
            if (rc == FX_ENOTSPD) rc = refuse_singular(cb, bad, ctx);
            goto fail;
        } else {
            cb->factor_flops = fx_chol_flops(F);
        }
        if ((rc = constraint_modes(cb, Kib, F, ctx))) goto fail;
    }
    if (ni && (o->nmodes || o->fmax_hz > 0)) {
        double t0 = fx_wtime();
        if ((rc = red__interior_modes(Kii, Mii, F, o, &cb->nm, &lambda, &cb->Phi, &missed,
                                      ctx)))
            goto fail;
        fx_timing_add(ctx, "eigensolve", fx_wtime() - t0);
    }
    /* The factor serves the centrifugal load cases of the geometric
     * stiffness (line-element bodies, small); otherwise its memory goes
     * back now. */
    const int geo = ni && has_geometric(sys);
    if (!geo) release_factor(cb, &F, ctx);
    const int dim = fe_system_model(sys) ? fe_model_dim(fe_system_model(sys)) : 3;
    /* Distinct interface nodes, in order of first appearance. */
    size_t ninode = 0;
    for (size_t k = 0; k < nb; k++) {
        const long id = fe_system_dof_node(sys, (size_t)cb->beq[k]);
        size_t j = 0;
        while (j < k && fe_system_dof_node(sys, (size_t)cb->beq[j]) != id) j++;
        ninode += j == k;
    }
    if ((rc = red_body_alloc(&cb->body, dim, nb, cb->nm, ninode, o->nrec, ctx))) goto fail;
    red_body *b = cb->body;
    b->ndof_full = cb->n;
    b->ninode = 0;
    for (size_t k = 0; k < nb; k++) {
        const size_t e = (size_t)cb->beq[k];
        b->bnode[k] = fe_system_dof_node(sys, e);
        b->bcomp[k] = fe_system_dof_comp(sys, e);
        size_t j = 0;
        while (j < b->ninode && b->inode[j] != b->bnode[k]) j++;
        if (j < b->ninode) continue;
        const double *x = fe_system_dof_xyz(sys, e);
        b->inode[b->ninode] = b->bnode[k];
        for (int a = 0; a < 3; a++) b->ixyz[3 * b->ninode + a] = x ? x[a] : NAN;
        b->ninode++;
    }
    for (size_t k = 0; k < cb->nm; k++)
        b->freq_hz[k] = sqrt(fmax(lambda[k], 0.0)) / (2 * M_PI);
    b->have_field_mass = 0;
    b->check_sturm_missed = missed;
    if ((rc = red_body_set_provenance(b, o->source, o->options, o->units, ctx))) goto fail;
    if ((rc = project(cb, K, M, Kii, Kib, Mii, Mib, lambda, ctx))) goto fail;
    if ((rc = invariants(cb, K, M, ctx))) goto fail;
    if (geo && !(cb->mom = fx_calloc(ctx, 9 * cb->n, sizeof *cb->mom))) {
        rc = fx_ctx_code(ctx);
        goto fail;
    }
    if ((rc = field_mass(cb, ctx))) goto fail;
    if (geo && b->have_field_mass && (rc = geometric(cb, F, ctx))) goto fail;
    release_factor(cb, &F, ctx);
    free(cb->mom);
    cb->mom = NULL;
    if (o->nrec && (rc = recovery(cb, o, ctx))) goto fail;
    if (o->ngauge && (rc = gauges(cb, o, ctx))) goto fail;
    fx_sparse_free(&Kii, ctx);
    fx_sparse_free(&Mii, ctx);
    fx_sparse_free(&Kib, ctx);
    fx_sparse_free(&Mib, ctx);
    free(lambda);
    *out = cb;
    return FX_OK;
fail:
    release_factor(cb, &F, ctx);
    fx_sparse_free(&Kii, ctx);
    fx_sparse_free(&Mii, ctx);
    fx_sparse_free(&Kib, ctx);
    fx_sparse_free(&Mib, ctx);
    free(lambda);
    red_cb_destroy(&cb, ctx);
    return rc;
}
