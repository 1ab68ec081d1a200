/* Block shift-invert Lanczos with full reorthogonalization.
 *
 * Op = (K - sigma M)^{-1} M is self-adjoint in the M inner product; its
 * eigenvalues are theta = 1 / (lambda - sigma).  The basis Q (and M Q, kept
 * so reorthogonalization needs no further mass products) grows a block of b
 * columns per step: W = Op Q_last is orthogonalized against all of Q by
 * block classical Gram-Schmidt, twice (Kahan's "twice is enough"), then
 * within the block by modified Gram-Schmidt.  The coefficients fill the
 * projected matrix H = Q' M Op Q column block by column block, so a thick
 * restart (keep the best Ritz vectors, continue from the residual block) is
 * just a diagonal H plus the next block.  One solve handles b right-hand
 * sides: a supernodal factor is read once per block, not once per vector. */
#include <cblas.h>
#include <lapacke.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "eig_impl.h"
#include "flexcms/dense.h"

enum { CHUNK = 512 };            /* rows per pass of the in-place basis update */

typedef struct lz {
    size_t n, b, cap;            /* cap: basis capacity in columns           */
    double *Q, *MQ;              /* n x cap                                  */
    double *W, *MW;              /* n x b: the block being built             */
    double *H;                   /* cap x cap, upper triangle used           */
    double *C, *C2;              /* cap x b Gram-Schmidt coefficients        */
    double *R;                   /* b x b                                    */
    double *S, *theta, *res;     /* Ritz vectors of H (cap x cap), values    */
    double *Ssel, *tmp;          /* cap x cap; CHUNK x cap                   */
    double *nrm0;                /* 2 b                                      */
    unsigned long long seed;
    const cholmod_sparse *M;
    fx_chol *F;
    size_t nsolve;
    double tmass;                /* seconds in mass products so far          */
    int exhausted;               /* the Krylov space is invariant            */
    size_t nlock;                /* Q(:, 0:nlock) are locked Ritz vectors    */
    size_t nvalid;               /* exhausted: W(:, 0:nvalid) are new        */
} lz;

static void lz_free(lz *z)
{
    free(z->Q);
    free(z->MQ);
    free(z->W);
    free(z->MW);
    free(z->H);
    free(z->C);
    free(z->C2);
    free(z->R);
    free(z->S);
    free(z->theta);
    free(z->res);
    free(z->Ssel);
    free(z->tmp);
    free(z->nrm0);
}

/* Grows the basis capacity to cap columns, keeping the first m. */
static fx_code lz_reserve(lz *z, size_t cap, size_t m, fx_ctx *ctx)
{
    if (cap <= z->cap) return FX_OK;
    double *Q = fx_realloc(ctx, z->Q, z->n * cap, sizeof *Q);
    if (!Q) return fx_ctx_code(ctx);
    z->Q = Q;
    double *MQ = fx_realloc(ctx, z->MQ, z->n * cap, sizeof *MQ);
    if (!MQ) return fx_ctx_code(ctx);
    z->MQ = MQ;
    double *H = fx_calloc(ctx, cap * cap, sizeof *H);
    if (!H) return fx_ctx_code(ctx);
    for (size_t j = 0; j < m; j++)
        memcpy(H + j * cap, z->H + j * z->cap, m * sizeof *H);
    free(z->H);
    z->H = H;
    free(z->C);
    free(z->C2);
    free(z->S);
    free(z->theta);
    free(z->res);
    free(z->Ssel);
    free(z->tmp);
    z->C = fx_malloc(ctx, cap * z->b, sizeof *z->C);
    z->C2 = fx_malloc(ctx, cap * z->b, sizeof *z->C2);
    z->S = fx_malloc(ctx, cap * cap, sizeof *z->S);
    z->theta = fx_malloc(ctx, cap, sizeof *z->theta);
    z->res = fx_malloc(ctx, cap, sizeof *z->res);
    z->Ssel = fx_malloc(ctx, cap * cap, sizeof *z->Ssel);
    z->tmp = fx_malloc(ctx, (size_t)CHUNK * cap, sizeof *z->tmp);
    z->cap = cap;
    if (!z->C || !z->C2 || !z->S || !z->theta || !z->res || !z->Ssel || !z->tmp)
        return fx_ctx_code(ctx);
    return FX_OK;
}

static double lz_rand(lz *z)
{
    z->seed = z->seed * 6364136223846793005ULL + 1442695040888963407ULL;
    return (double)(z->seed >> 11) / 9007199254740992.0 - 0.5;
}

static double dot(size_t n, const double *x, const double *y)
{
    return cblas_ddot((int)n, x, 1, y, 1);
}

/* W(:, 0:k) = Op applied to the vectors whose mass products are in B. */
static fx_code lz_op(lz *z, const double *B, double *W, size_t k, fx_ctx *ctx)
{
    memcpy(W, B, z->n * k * sizeof *W);
    z->nsolve += k;
    return fx_chol_solve(z->F, W, z->n, k, ctx);
}

static fx_code lz_mass(lz *z, const double *X, double *MX, size_t k, fx_ctx *ctx)
{
    double t0 = fx_wtime();
    fx_code rc = fx_sparse_mult(z->M, 0, 1.0, X, z->n, 0.0, MX, z->n, k, ctx);
    t0 = fx_wtime() - t0;
    z->tmass += t0;
    fx_timing_add(ctx, "mass products", t0);
    return rc;
}

/* Block CGS2 of W (k columns) against Q(:, 0:m) in the M inner product,
 * coefficients into C (ld cap).  Q' M W = (M Q)' W, so no product with M
 * is needed here: M W is computed once, afterwards (lz_orth_block). */
static void lz_cgs2(lz *z, size_t m, double *W, size_t k)
{
    const size_t n = z->n, ld = z->cap;
    if (m == 0) {
        memset(z->C, 0, ld * k * sizeof *z->C);
        return;
    }
    fx_dense_gemm(1, 0, m, k, n, 1.0, z->MQ, n, W, n, 0.0, z->C, ld);
    fx_dense_gemm(0, 0, n, k, m, -1.0, z->Q, n, z->C, ld, 1.0, W, n);
    fx_dense_gemm(1, 0, m, k, n, 1.0, z->MQ, n, W, n, 0.0, z->C2, ld);
    fx_dense_gemm(0, 0, n, k, m, -1.0, z->Q, n, z->C2, ld, 1.0, W, n);
    for (size_t c = 0; c < k; c++)
        for (size_t i = 0; i < m; i++) z->C[i + c * ld] += z->C2[i + c * ld];
}

/* Orthogonalizes column c of W against columns 0..c-1 (twice), adding the
 * coefficients to R(:, c); returns its M-norm afterwards. */
static double lz_mgs_col(lz *z, double *W, double *MW, size_t c, double *R)
{
    const size_t n = z->n;
    double *w = W + c * n, *mw = MW + c * n;
    for (int pass = 0; pass < 2; pass++)
        for (size_t i = 0; i < c; i++) {
            const double r = dot(n, W + i * n, mw);
            cblas_daxpy((int)n, -r, W + i * n, 1, w, 1);
            cblas_daxpy((int)n, -r, MW + i * n, 1, mw, 1);
            if (R) R[i + c * z->b] += r;
        }
    return sqrt(fmax(dot(n, w, mw), 0.0));
}

/* Orthogonalizes one column against Q(:, 0:m) twice (no coefficients
 * kept), then M w afresh. */
static fx_code lz_orth_against_q(lz *z, size_t m, double *w, double *mw, fx_ctx *ctx)
{
    const size_t n = z->n;
    double *c = z->C2;
    for (int pass = 0; pass < 2 && m > 0; pass++) {
        fx_dense_gemm(1, 0, m, 1, n, 1.0, z->MQ, n, w, n, 0.0, c, z->cap);
        fx_dense_gemm(0, 0, n, 1, m, -1.0, z->Q, n, c, z->cap, 1.0, w, n);
    }
    return lz_mass(z, w, mw, 1, ctx);
}

/* M-orthonormalizes the block W against Q(:, 0:m) and within itself:
 * W_in = Q C + W_out R, and sets M W.  One product with M per block: after
 * the Gram-Schmidt against Q (which needs only M Q); within the block M W
 * is updated with the same coefficients, and recomputed when a column lost
 * so much of its norm there that the update cancelled (an updated M W,
 * fed back through the solve, grows the loss of orthogonality by orders of
 * magnitude per step).  A column that is numerically dependent (the Krylov
 * space is nearly invariant) is replaced by Op applied to a random vector,
 * with R(c, c) = 0; when that is dependent too, the space is exhausted. */
static fx_code lz_orth_block(lz *z, size_t m, fx_ctx *ctx)
{
    const size_t n = z->n, b = z->b;
    const double t0 = fx_wtime(), tm0 = z->tmass;
    fx_code rc = FX_OK;
    lz_cgs2(z, m, z->W, b);
    if ((rc = lz_mass(z, z->W, z->MW, b, ctx))) goto done;
    for (int again = 0; again < 2; again++) {
        int cancelled = 0;
        memset(z->R, 0, b * b * sizeof *z->R);
        /* Norms after the Gram-Schmidt against Q, and before it (W_in = Q C
         * + W with Q M-orthonormal, so ||W_in||^2 = ||C||^2 + ||W||^2). */
        double *nrm1 = z->nrm0 + b;
        for (size_t c = 0; c < b; c++) {
            const double w2 = fmax(dot(n, z->W + c * n, z->MW + c * n), 0.0);
            double c2 = 0;
            for (size_t i = 0; i < m; i++) c2 += z->C[i + c * z->cap] * z->C[i + c * z->cap];
            nrm1[c] = sqrt(w2);
            z->nrm0[c] = sqrt(w2 + c2);
        }
        for (size_t c = 0; c < b; c++) {
            double *w = z->W + c * n, *mw = z->MW + c * n;
            double nrm = lz_mgs_col(z, z->W, z->MW, c, z->R);
            if (nrm > 1e-11 * z->nrm0[c] && nrm > 0) {
                z->R[c + c * b] = nrm;
                if (nrm < 1e-3 * nrm1[c]) cancelled = 1;
            } else {
                z->R[c + c * b] = 0.0;
                for (int attempt = 0; attempt < 3; attempt++) {
                    for (size_t i = 0; i < n; i++) mw[i] = lz_rand(z);
                    if ((rc = lz_op(z, mw, w, 1, ctx))) goto done;
                    if ((rc = lz_mass(z, w, mw, 1, ctx))) goto done;
                    const double nr0 = sqrt(fmax(dot(n, w, mw), 0.0));
                    if ((rc = lz_orth_against_q(z, m, w, mw, ctx))) goto done;
                    nrm = lz_mgs_col(z, z->W, z->MW, c, NULL);
                    if (nrm > 1e-8 * nr0 && nrm > 0) break;
                    nrm = 0;
                }
                if (nrm == 0) {                  /* no new direction: invariant */
                    z->exhausted = 1;
                    z->nvalid = c;
                    break;
                }
                cancelled = 1;
            }
            cblas_dscal((int)n, 1.0 / nrm, w, 1);
            cblas_dscal((int)n, 1.0 / nrm, mw, 1);
        }
        if (!cancelled || z->exhausted || again) break;
        /* Recompute M W and orthonormalize the block once more; W_in = Q C
         * + W R R2 then, so R becomes R2 R. */
        double *R1 = z->Ssel;
        memcpy(R1, z->R, b * b * sizeof *R1);
        if ((rc = lz_mass(z, z->W, z->MW, b, ctx))) goto done;
        double *R2 = z->tmp;
        memset(z->R, 0, b * b * sizeof *z->R);
        for (size_t c = 0; c < b; c++) {
            double nrm = lz_mgs_col(z, z->W, z->MW, c, z->R);
            z->R[c + c * b] = nrm;
            cblas_dscal((int)n, 1.0 / nrm, z->W + c * n, 1);
            cblas_dscal((int)n, 1.0 / nrm, z->MW + c * n, 1);
        }
        memcpy(R2, z->R, b * b * sizeof *R2);
        fx_dense_gemm(0, 0, b, b, b, 1.0, R2, b, R1, b, 0.0, z->R, b);
        break;
    }
done:
    fx_timing_add(ctx, "orthogonalization", fx_wtime() - t0 - (z->tmass - tm0));
    return rc;
}

/* Rayleigh-Ritz on the active part H(l:m, l:m) (l = nlock): theta
 * descending into z->theta, vectors in z->S (ld m - l, column j belongs to
 * theta[j]), residual estimates ||R S_last||. */
static fx_code lz_ritz(lz *z, size_t m, fx_ctx *ctx)
{
    const size_t ld = z->cap, b = z->b, l = z->nlock, ma = m - l;
    double t0 = fx_wtime();
    for (size_t j = 0; j < ma; j++)
        memcpy(z->Ssel + j * ma, z->H + l + (l + j) * ld, (j + 1) * sizeof *z->S);
    lapack_int info = LAPACKE_dsyevd(LAPACK_COL_MAJOR, 'V', 'U', (lapack_int)ma,
                                     z->Ssel, (lapack_int)ma, z->res);
    if (info)
        return FX_FAIL(ctx, FX_ENOCONV, "Lanczos: dsyevd of the %zu x %zu projected "
                       "matrix failed (info %d)", ma, ma, (int)info);
    for (size_t j = 0; j < ma; j++) {             /* reverse: descending theta */
        const size_t s = ma - 1 - j;
        z->theta[j] = z->res[s];
        memcpy(z->S + j * ma, z->Ssel + s * ma, ma * sizeof *z->S);
    }
    for (size_t j = 0; j < ma; j++) {
        const double *sl = z->S + j * ma + (ma - b);
        double r2 = 0;
        for (size_t i = 0; i < b; i++) {
            double v = 0;
            for (size_t k = i; k < b; k++) v += z->R[i + k * b] * sl[k];
            r2 += v * v;
        }
        z->res[j] = z->exhausted ? 0.0 : sqrt(r2);
    }
    fx_timing_add(ctx, "rayleigh-ritz", fx_wtime() - t0);
    return FX_OK;
}

/* Q(:, 0:k) = Q(:, 0:ma) S(:, 0:k) in place (Q an n x ma block). */
static void lz_rotate(lz *z, double *Q, size_t ma, size_t k)
{
    const size_t n = z->n;
    for (size_t r0 = 0; r0 < n; r0 += CHUNK) {
        const size_t nr = n - r0 < CHUNK ? n - r0 : CHUNK;
        fx_dense_gemm(0, 0, nr, k, ma, 1.0, Q + r0, n, z->S, ma, 0.0, z->tmp, CHUNK);
        for (size_t j = 0; j < k; j++)
            memcpy(Q + r0 + j * n, z->tmp + j * CHUNK, nr * sizeof *Q);
    }
}

static int lz_conv(const lz *z, size_t j, double tol)
{
    return z->res[j] <= tol * fabs(z->theta[j]);
}

/* Replaces the active basis by its first k Ritz vectors followed by the
 * block W; H becomes diag(theta) (a thick restart). */
static void lz_restart(lz *z, size_t m, size_t k)
{
    const size_t n = z->n, l = z->nlock;
    lz_rotate(z, z->Q + l * n, m - l, k);
    lz_rotate(z, z->MQ + l * n, m - l, k);
    for (size_t j = l; j < m; j++) memset(z->H + j * z->cap, 0, z->cap * sizeof *z->H);
    for (size_t j = 0; j < k; j++) z->H[l + j + (l + j) * z->cap] = z->theta[j];
    memcpy(z->Q + (l + k) * n, z->W, n * z->b * sizeof *z->Q);
    memcpy(z->MQ + (l + k) * n, z->MW, n * z->b * sizeof *z->MQ);
}

static int cmp_desc(const void *a, const void *b)
{
    const double x = ((const double *)a)[0], y = ((const double *)b)[0];
    return (x < y) - (x > y);
}

void eig__lanczos_out_free(eig__lanczos_out *out)
{
    free(out->lambda);
    free(out->X);
    out->lambda = out->X = NULL;
    out->nconv = 0;
}

/* Converged pairs this far above the smallest wanted one are locked: kept
 * for orthogonalization, left out of the projected matrix, whose
 * eigenvalues dsyevd resolves only to eps times the largest.  (Rigid-body
 * modes at a small negative shift are 1e9 above the elastic ones.) */
#define LZ_LOCK_RATIO 1e6

fx_code eig__lanczos(const cholmod_sparse *M, fx_chol *F, double sigma,
                     const eig__lanczos_opts *o, eig__lanczos_out *out, fx_ctx *ctx)
{
    const size_t n = M->nrow;
    lz z = {.n = n, .M = M, .F = F, .seed = 0x9E3779B97F4A7C15ULL};
    memset(out, 0, sizeof *out);
    out->lambda_next = NAN;
    size_t b = o->block ? o->block : 8;
    const size_t nev = o->nev;
    const double theta_cut = nev ? 0.0 : 1.0 / (o->lambda_cut - sigma);
    if (b > n) b = n;
    z.b = b;
    /* Basis large enough for the wanted pairs plus room to converge them:
     * 36 columns beyond the old nwant + max(nwant, 32) + 2 b avoid most
     * restarts for 20 modes (the shell boxes: 144 solves, 1 restart, instead
     * of 168 and 3; +0.6 GB of basis at 1M DOFs). */
    size_t nwant = nev ? nev : 16;
    size_t cap = nwant + (nwant > 32 ? nwant : 32) + 2 * b + 36;
    if (cap > n) cap = n;
    if (cap < 3 * b && 3 * b <= n) cap = 3 * b;
    fx_code rc;
    double *order = NULL;
    z.W = fx_malloc(ctx, n * b, sizeof *z.W);
    z.MW = fx_malloc(ctx, n * b, sizeof *z.MW);
    z.R = fx_malloc(ctx, b * b, sizeof *z.R);
    z.nrm0 = fx_malloc(ctx, 2 * b, sizeof *z.nrm0);
    z.H = fx_calloc(ctx, 1, sizeof *z.H);
    if (!z.W || !z.MW || !z.R || !z.nrm0 || !z.H) {
        rc = fx_ctx_code(ctx);
        goto fail;
    }
    if ((rc = lz_reserve(&z, cap, 0, ctx))) goto fail;

    /* Start block: Op applied to random vectors, so it lies in the range of
     * Op (no components along an infinite eigenvalue of a singular M). */
    for (size_t i = 0; i < n * b; i++) z.MW[i] = lz_rand(&z);
    if ((rc = lz_op(&z, z.MW, z.W, b, ctx))) goto fail;
    if ((rc = lz_orth_block(&z, 0, ctx))) goto fail;
    memcpy(z.Q, z.W, n * b * sizeof *z.Q);
    memcpy(z.MQ, z.MW, n * b * sizeof *z.MQ);
    size_t m = b, nrestart = 0, basis_max = b, nok = 0, nact = 0;
    z.exhausted = 0;
    for (;;) {
        const size_t last = m - b, l = z.nlock;
        if ((rc = lz_op(&z, z.MQ + last * n, z.W, b, ctx))) goto fail;
        if ((rc = lz_orth_block(&z, m, ctx))) goto fail;
        for (size_t c = 0; c < b; c++)        /* coefficients on locked: dropped */
            memcpy(z.H + l + (last + c) * z.cap, z.C + l + c * z.cap,
                   (m - l) * sizeof *z.H);
        if ((rc = lz_ritz(&z, m, ctx))) goto fail;
        const size_t ma = m - l;

        /* Which active Ritz pairs are wanted, and have they converged? */
        /* One pair beyond the wanted ones must converge too (a fence): the
         * Sturm shift goes between them, and a repeated eigenvalue that
         * straddles nev is seen. */
        size_t need;
        if (nev) {
            nact = nev - l < ma ? nev - l : ma;
            need = nact + 1 < ma ? nact + 1 : ma;
        } else {
            size_t above = 0;
            while (above < ma && z.theta[above] >= theta_cut) above++;
            nact = above + 1 < ma ? above + 1 : ma;
            need = nact;
        }
        nwant = l + need;
        nok = 0;
        while (nok < need && lz_conv(&z, nok, o->tol)) nok++;
        {
            char what[64];       /* lowest-N mode: the N wanted and the fence */
            const size_t tot = nev ? (nev + 1 < n ? nev + 1 : n) : nwant;
            snprintf(what, sizeof what, "Lanczos: %zu of %zu converged, %zu solves",
                     l + nok, tot, z.nsolve);
            fx_progress(ctx, what, (double)(l + nok), (double)tot);
        }
        size_t nlk = 0;          /* locked for good: converged 1000x tighter */
        if (nact > 0)
            while (nlk < nok && nlk + 1 < nact &&
                   z.theta[nlk] >= LZ_LOCK_RATIO * z.theta[nact - 1] &&
                   lz_conv(&z, nlk, 1e-3 * o->tol))
                nlk++;
        if (nlk > 0 && !z.exhausted) {
            /* Lock them and start the active part afresh from W: the
             * other Ritz vectors carry the round-off of the large ones. */
            if (l + nlk + b > z.cap) {
                rc = FX_FAIL(ctx, FX_ENOCONV, "Lanczos: no room to lock %zu modes", nlk);
                goto fail;
            }
            lz_rotate(&z, z.Q + l * n, ma, nlk);
            lz_rotate(&z, z.MQ + l * n, ma, nlk);
            for (size_t j = 0; j < nlk; j++) z.H[l + j + (l + j) * z.cap] = z.theta[j];
            z.nlock += nlk;
            m = z.nlock;
            for (size_t j = m; j < z.cap; j++)
                memset(z.H + j * z.cap, 0, z.cap * sizeof *z.H);
            memcpy(z.Q + m * n, z.W, n * b * sizeof *z.Q);
            memcpy(z.MQ + m * n, z.MW, n * b * sizeof *z.MQ);
            m += b;
            continue;
        }
        const int enough = nev ? ma > nact : (nact < ma || z.exhausted);
        if ((nok == need && enough) || z.exhausted) break;

        /* Full basis: grow it when the wanted set outgrew it, else restart. */
        if (m + b > z.cap && nwant + 2 * b + 16 > z.cap && z.cap < n) {
            size_t ncap = 2 * nwant + 2 * b + 16;
            if (ncap > n) ncap = n;
            if ((rc = lz_reserve(&z, ncap, m, ctx))) goto fail;
        }
        if (m + b <= z.cap) {
            memcpy(z.Q + m * n, z.W, n * b * sizeof *z.Q);
            memcpy(z.MQ + m * n, z.MW, n * b * sizeof *z.MQ);
            m += b;
            if (m > basis_max) basis_max = m;
            continue;
        }
        if (++nrestart > o->max_restart || z.cap < l + 2 * b + 1) {
            out->nwanted_conv = l + nok;
            out->nwanted = nwant;
            rc = FX_FAIL(ctx, FX_ENOCONV, "Lanczos: %zu of %zu wanted modes converged "
                         "after %zu restarts (basis %zu columns, block %zu, tol %g); "
                         "ask for fewer modes, or a larger block or tolerance",
                         l + nok, nwant, nrestart - 1, z.cap, b, o->tol);
            goto fail;
        }
        const size_t room = z.cap - 2 * b - l;
        size_t keep = nact + (room > nact ? (room - nact) / 2 : 0);
        if (keep > room) keep = room;
        if (keep > ma) keep = ma;
        lz_restart(&z, m, keep);
        m = l + keep + b;
    }

    /* Wanted pairs: the locked ones and the active ones (in cut-off mode
     * those below the cut; the fence is not). */
    size_t nsel = nact;
    const size_t l = z.nlock, ma = m - l;
    if (z.exhausted) {
        /* An invariant space, span(Q, W(:, 0:nvalid)): return a basis of it
         * (the caller's Rayleigh-Ritz with K and M is then exact). */
        const size_t nb = m + z.nvalid;
        out->lambda = fx_calloc(ctx, nb, sizeof *out->lambda);
        out->X = fx_malloc(ctx, n * nb, sizeof *out->X);
        if (!out->lambda || !out->X) {
            rc = fx_ctx_code(ctx);
            goto fail;
        }
        memcpy(out->X, z.Q, n * m * sizeof *out->X);
        memcpy(out->X + m * n, z.W, n * z.nvalid * sizeof *out->X);
        out->exhausted = 1;
        out->nconv = nb;
        out->nsolve = z.nsolve;
        out->nrestart = nrestart;
        out->basis_max = nb;
        lz_free(&z);
        return FX_OK;
    } else if (!nev) {
        while (nsel > 0 && !(z.theta[nsel - 1] >= theta_cut)) nsel--;
    }
    for (size_t j = nsel; j < ma; j++)
        if (lz_conv(&z, j, o->tol) && z.theta[j] > 0) {
            out->lambda_next = sigma + 1.0 / z.theta[j];
            break;
        }
    const size_t nout = l + nsel;
    out->lambda = fx_malloc(ctx, nout ? nout : 1, sizeof *out->lambda);
    out->X = fx_malloc(ctx, n * (nout ? nout : 1), sizeof *out->X);
    order = fx_malloc(ctx, 2 * (nout ? nout : 1), sizeof *order);
    if (!out->lambda || !out->X || !order) {
        rc = fx_ctx_code(ctx);
        goto fail;
    }
    for (size_t j = 0; j < nsel; j++)
        if (!(z.theta[j] > 0)) {
            rc = FX_FAIL(ctx, FX_ENOCONV, "Lanczos: Ritz value %zu is %g, not positive: "
                         "the shift %g is not below the wanted eigenvalues", j + 1,
                         z.theta[j], sigma);
            goto fail;
        }
    /* X = [active Ritz vectors, locked ones (Q(:, 0:l))], then sorted by
     * theta descending (lambda ascending). */
    memcpy(out->X + nsel * n, z.Q, n * l * sizeof *z.Q);
    fx_dense_gemm(0, 0, n, nsel, ma, 1.0, z.Q + l * n, n, z.S, ma, 0.0, out->X, n);
    for (size_t j = 0; j < nout; j++) {
        order[2 * j] = j < nsel ? z.theta[j] : z.H[(j - nsel) + (j - nsel) * z.cap];
        order[2 * j + 1] = (double)j;
    }
    qsort(order, nout, 2 * sizeof *order, cmp_desc);
    /* Permute the columns through Q's storage (no longer needed). */
    for (size_t j = 0; j < nout; j++) {
        const size_t src = (size_t)order[2 * j + 1];
        memcpy(z.Q + j * n, out->X + src * n, n * sizeof *z.Q);
        out->lambda[j] = sigma + 1.0 / order[2 * j];
    }
    memcpy(out->X, z.Q, n * nout * sizeof *out->X);
    out->nconv = nout;
    out->nsolve = z.nsolve;
    out->nrestart = nrestart;
    out->basis_max = basis_max;
    free(order);
    lz_free(&z);
    return FX_OK;
fail:
    out->nsolve = z.nsolve;
    free(order);
    eig__lanczos_out_free(out);
    lz_free(&z);
    return rc;
}
