/* Spatial flexible bodies in the floating frame of reference (Shabana,
 * Dynamics of Multibody Systems, ch. 5), derivation in docs/dyn-spatial.md.
 *
 * Coordinates R (3), Euler parameters p (4), elastic q_f (nf).  A material
 * point at x (undeformed, body frame) is at r = R + A u, u = x + Phi q_f,
 * with body angular velocity w = 2 L p' (L' p' = 0, so w' = 2 L p'').
 * From the reduced body (include/flexcms/reduce.h) after the reference
 * basis B: C = Ct B, Cr3 = Cr B, D_ab = B' sx_ab (entry j: int x_a
 * phi_j^b dm), S_ab = B' S_ab B (entry ij: int phi_i^a phi_j^b dm) and
 *   W_ab = D_ba + S_ab q          (entry j: int phi_j^a u_b dm)
 *   c(q) = s + C q                 first moment
 *   dP_ab = q . (D_ab + W_ab)      (int u_a u_b - x_a x_b) dm
 *   J(q) = J0 + tr(dP) I - dP      inertia about the origin
 *   Ib_a = Cr3_a + sum_bc eps_abc (S_cb q)   int u x phi dm   (3 x nf)
 * Kinetic energy
 *   T = m/2 R'.R' + R'. A (w x c + C q') + w' J w / 2 + w' Ib q' + q'' Mf q' / 2
 * Mass matrix (over R, p, q_f)
 *   m I,  -2 A c~ L,  A C;   4 L' J L,  2 L' Ib;   Mf
 * Force vector (gravity g, quadratic velocity terms moved to the right)
 *   Q_R = m g - A (w x (w x c) + 2 w x C q')
 *   Q_p = 2 L' (c x A'g - w x J w - J' w - w x Ib q')
 *   Q_f = C' A'g + sum_ab (d_ab |w|^2 - w_a w_b) W_ab - G(w) q' - Kf q - Df q'
 * with J' = tr(P') I - P', P'_ab = q' . (W_ab + W_ba), and the
 * antisymmetric gyroscopic matrix G(w) = 2 sum_abc eps_abc w_a S_cb.
 * Geometric stiffening (b->Kw): the foreshortening the centrifugal stress
 * stiffens against lowers the inertia, J(q) - Wg(q) with Wg_aa = q' Kw_aa q
 * and Wg_ab = q' Kw_ab q / 2 (a != b, the body file's six products), so
 * T = ... - w' Wg w / 2: Q_f gains -sum_p w_a w_b Kw_p q, J' the rate of
 * -Wg (docs/theory.md section 5). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "dyn_impl.h"
#include "flexcms/dense.h"

/* The cyclic triples (a, b, c) with eps_abc = 1. */
static const int CYC[3][3] = {{0, 1, 2}, {1, 2, 0}, {2, 0, 1}};

fx_code dyn__flex3_setup(dyn__body *b, fx_ctx *ctx)
{
    const red_body *rb = b->rb;
    const size_t n = rb->n, nf = b->nf;
    b->C3 = fx_calloc(ctx, 3 * nf + 1, sizeof *b->C3);
    b->Cr3 = fx_calloc(ctx, 3 * nf + 1, sizeof *b->Cr3);
    b->D3 = fx_calloc(ctx, 9 * nf + 1, sizeof *b->D3);
    b->S3 = fx_calloc(ctx, 9 * nf * nf + 1, sizeof *b->S3);
    double *tmp = fx_malloc(ctx, n * nf + 1, sizeof *tmp);
    if (fx_ctx_code(ctx)) {
        free(tmp);
        return fx_ctx_code(ctx);
    }
    b->m = rb->mass;
    memcpy(b->s, rb->first_moment, sizeof b->s);
    memcpy(b->Jo, rb->inertia, sizeof b->Jo);
    /* C = Ct B, Cr3 = Cr B (3 x n times n x nf) */
    fx_dense_gemm(0, 0, 3, nf, n, 1.0, rb->Ct, 3, b->B, n, 0.0, b->C3, 3);
    fx_dense_gemm(0, 0, 3, nf, n, 1.0, rb->Cr, 3, b->B, n, 0.0, b->Cr3, 3);
    if (rb->have_field_mass) {
        /* D_ab = B' sx_ab: rows of the 9 x n matrix sx (one per ab) times B */
        fx_dense_gemm(1, 0, nf, 9, n, 1.0, b->B, n, rb->sx, n, 0.0, b->D3, nf);
        for (int ab = 0; ab < 9; ab++) {
            fx_dense_gemm(0, 0, n, nf, n, 1.0, rb->S + (size_t)ab * n * n, n, b->B, n, 0.0,
                          tmp, n);
            fx_dense_gemm(1, 0, nf, nf, n, 1.0, b->B, n, tmp, n, 0.0,
                          b->S3 + (size_t)ab * nf * nf, nf);
        }
    } else {
        fx_warn(ctx, "body '%s': the reduced body has no field mass matrices: the inertia "
                "tensor, the rotation-elastic coupling and the centrifugal and gyroscopic "
                "terms are taken at the undeformed shape (constant J0, Cr)", b->name);
    }
    free(tmp);
    return FX_OK;
}

/* W_ab = D_ba + S_ab q (9 nf), and optionally V_ab = S_ab v (9 nf). */
static void field_products(const dyn__body *b, const double *qf, const double *vf, double *W,
                           double *V)
{
    const size_t nf = b->nf;
    for (int a = 0; a < 3; a++)
        for (int c = 0; c < 3; c++) {
            const double *S = b->S3 + (size_t)(a + 3 * c) * nf * nf;
            double *w = W + (size_t)(a + 3 * c) * nf, *u = V ? V + (size_t)(a + 3 * c) * nf : NULL;
            memcpy(w, b->D3 + (size_t)(c + 3 * a) * nf, nf * sizeof *w);
            if (u) memset(u, 0, nf * sizeof *u);
            for (size_t i = 0; i < nf; i++) {
                const double qi = qf[i], vi = vf ? vf[i] : 0.0;
                const double *col = S + nf * i;
                for (size_t j = 0; j < nf; j++) {
                    w[j] += col[j] * qi;
                    if (u) u[j] += col[j] * vi;
                }
            }
        }
}

/* The products w_a w_b of the stiffening blocks, in the body file's order. */
static const int PROD[6][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {1, 2}, {2, 0}};

/* Wg(q) and (vf not NULL) its rate, 3 x 3 column-major. */
static void stiff_inertia(const dyn__body *b, const double *qf, const double *vf, double Wg[9],
                          double Wgd[9])
{
    const size_t nf = b->nf;
    memset(Wg, 0, 9 * sizeof *Wg);
    if (Wgd) memset(Wgd, 0, 9 * sizeof *Wgd);
    for (int p = 0; p < 6; p++) {
        const double *K = b->Kw + (size_t)p * nf * nf;
        double qkq = 0, qkv = 0;
        for (size_t j = 0; j < nf; j++) {
            double kj = 0;
            for (size_t i = 0; i < nf; i++) kj += K[j + nf * i] * qf[i];
            qkq += kj * qf[j];
            if (vf) qkv += kj * vf[j];
        }
        const int a = PROD[p][0], c = PROD[p][1], diag = a == c;
        Wg[a + 3 * c] = Wg[c + 3 * a] = diag ? qkq : 0.5 * qkq;
        if (Wgd) Wgd[a + 3 * c] = Wgd[c + 3 * a] = diag ? 2 * qkv : qkv;
    }
}

/* c, J (column-major) and the coupling Ib (3 x nf) at q from W. */
static void inertia_at(const dyn__body *b, const double *qf, const double *W, double c[3],
                       double J[9], double *Ib)
{
    const size_t nf = b->nf;
    double dP[9];
    for (int a = 0; a < 3; a++) {
        c[a] = b->s[a];
        for (size_t j = 0; j < nf; j++) c[a] += b->C3[a + 3 * j] * qf[j];
    }
    for (int ab = 0; ab < 9; ab++) {
        const double *d = b->D3 + (size_t)ab * nf, *w = W + (size_t)ab * nf;
        double sum = 0.0;
        for (size_t j = 0; j < nf; j++) sum += qf[j] * (d[j] + w[j]);
        dP[ab] = sum;
    }
    const double tr = dP[0] + dP[4] + dP[8];
    for (int a = 0; a < 3; a++)
        for (int k = 0; k < 3; k++) {
            /* dP is symmetric up to round-off: use its symmetric part */
            const double p = 0.5 * (dP[a + 3 * k] + dP[k + 3 * a]);
            J[a + 3 * k] = b->Jo[a + 3 * k] + (a == k) * tr - p;
        }
    if (b->Kw) {
        double Wg[9];
        stiff_inertia(b, qf, NULL, Wg, NULL);
        for (int k = 0; k < 9; k++) J[k] -= Wg[k];
    }
    for (int t = 0; t < 3; t++) {
        const int a = CYC[t][0], bb = CYC[t][1], cc = CYC[t][2];
        /* sum_bc eps_abc (S_cb q) = (W_cb - D_bc) - (W_bc - D_cb) */
        const double *Wcb = W + (size_t)(cc + 3 * bb) * nf, *Dbc = b->D3 + (size_t)(bb + 3 * cc) * nf;
        const double *Wbc = W + (size_t)(bb + 3 * cc) * nf, *Dcb = b->D3 + (size_t)(cc + 3 * bb) * nf;
        for (size_t j = 0; j < nf; j++)
            Ib[a + 3 * j] = b->Cr3[a + 3 * j] + (Wcb[j] - Dbc[j]) - (Wbc[j] - Dcb[j]);
    }
}

void dyn__flex3_eq(const dyn__body *b, const double *q, const double *v, const double g[3],
                   double *Mb, size_t ld, double *Qb, double *Kt, double *Ct, size_t ldk,
                   double *ws)
{
    const size_t nf = b->nf;
    const double *qf = q + 7, *vf = v + 7;
    double *W = ws, *V = ws + 9 * nf, *Ib = ws + 18 * nf;   /* Ib: 3 nf more */
    double A[9], L[12], w[3] = {0, 0, 0}, c[3], J[9];
    dyn__ep_rot(q + 3, A);
    dyn__ep_L(q + 3, L);
    for (int i = 0; i < 3; i++)
        for (int k = 0; k < 4; k++) w[i] += 2 * L[i + 3 * k] * v[3 + k];
    field_products(b, qf, vf, W, V);
    inertia_at(b, qf, W, c, J, Ib);
    double Cv[3] = {0, 0, 0}, Ibv[3] = {0, 0, 0}, Pd[9];
    for (size_t j = 0; j < nf; j++)
        for (int a = 0; a < 3; a++) {
            Cv[a] += b->C3[a + 3 * j] * vf[j];
            Ibv[a] += Ib[a + 3 * j] * vf[j];
        }
    for (int a = 0; a < 3; a++)
        for (int k = 0; k < 3; k++) {
            const double *w1 = W + (size_t)(a + 3 * k) * nf, *w2 = W + (size_t)(k + 3 * a) * nf;
            double sum = 0.0;
            for (size_t j = 0; j < nf; j++) sum += vf[j] * (w1[j] + w2[j]);
            Pd[a + 3 * k] = sum;
        }
    const double trd = Pd[0] + Pd[4] + Pd[8];
    double Jd[9];
    for (int i = 0; i < 9; i++) Jd[i] = -Pd[i];
    for (int a = 0; a < 3; a++) Jd[a + 3 * a] += trd;
    if (b->Kw) {
        double Wg[9], Wgd[9];
        stiff_inertia(b, qf, vf, Wg, Wgd);
        for (int i = 0; i < 9; i++) Jd[i] -= Wgd[i];
    }

    if (Mb) {
#define MB(i, j) Mb[(i) + ld * (j)]
        dyn__frame_mass3(b->m, c, J, A, L, Mb, ld);
        for (size_t j = 0; j < nf; j++) {
            double AC[3];
            dyn__mat3v(A, b->C3 + 3 * j, AC);
            for (int i = 0; i < 3; i++) MB(i, 7 + j) = MB(7 + j, i) = AC[i];
            for (int k = 0; k < 4; k++)
                MB(3 + k, 7 + j) = MB(7 + j, 3 + k) = 2 * dyn__dot3(L + 3 * k, Ib + 3 * j);
            for (size_t i = 0; i < nf; i++) MB(7 + i, 7 + j) = b->Mf[i + nf * j];
        }
#undef MB
    }
    /* Q_R */
    double wc[3], wwc[3], wCv[3], t3[3], Atg[3];
    dyn__cross(w, c, wc);
    dyn__cross(w, wc, wwc);
    dyn__cross(w, Cv, wCv);
    for (int i = 0; i < 3; i++) t3[i] = wwc[i] + 2 * wCv[i];
    double At3[3];
    dyn__mat3v(A, t3, At3);
    for (int i = 0; i < 3; i++) Qb[i] = b->m * g[i] - At3[i];
    /* Q_p */
    dyn__mat3tv(A, g, Atg);
    double cg[3], Jw[3], wJw[3], Jdw[3], wIb[3], mom[3];
    dyn__cross(c, Atg, cg);
    dyn__mat3v(J, w, Jw);
    dyn__cross(w, Jw, wJw);
    dyn__mat3v(Jd, w, Jdw);
    dyn__cross(w, Ibv, wIb);
    for (int i = 0; i < 3; i++) mom[i] = cg[i] - wJw[i] - Jdw[i] - wIb[i];
    for (int k = 0; k < 4; k++) Qb[3 + k] = 2 * dyn__dot3(L + 3 * k, mom);
    /* Q_f */
    const double w2 = dyn__dot3(w, w);
    double cf[9];   /* d_ab |w|^2 - w_a w_b */
    for (int a = 0; a < 3; a++)
        for (int k = 0; k < 3; k++) cf[a + 3 * k] = (a == k) * w2 - w[a] * w[k];
    for (size_t j = 0; j < nf; j++) {
        double f = dyn__dot3(b->C3 + 3 * j, Atg);
        for (int ab = 0; ab < 9; ab++) f += cf[ab] * W[(size_t)ab * nf + j];
        for (int t = 0; t < 3; t++) {
            const int a = CYC[t][0], bb = CYC[t][1], cc = CYC[t][2];
            f -= 2 * w[a] * (V[(size_t)(cc + 3 * bb) * nf + j] - V[(size_t)(bb + 3 * cc) * nf + j]);
        }
        for (size_t i = 0; i < nf; i++)
            f -= b->Kf[j + nf * i] * qf[i] + b->Df[j + nf * i] * vf[i];
        for (int p = 0; b->Kw && p < 6; p++) {
            const double ww = w[PROD[p][0]] * w[PROD[p][1]], *K = b->Kw + (size_t)p * nf * nf;
            for (size_t i = 0; i < nf; i++) f -= ww * K[j + nf * i] * qf[i];
        }
        Qb[7 + j] = f;
    }
    if (Kt) {
        for (size_t jc = 0; jc < nf; jc++)
            for (size_t i = 0; i < nf; i++) {
                double kt = b->Kf[i + nf * jc], ct = b->Df[i + nf * jc];
                for (int ab = 0; ab < 9; ab++) kt -= cf[ab] * b->S3[(size_t)ab * nf * nf + i + nf * jc];
                for (int p = 0; b->Kw && p < 6; p++)
                    kt += w[PROD[p][0]] * w[PROD[p][1]] * b->Kw[(size_t)p * nf * nf + i + nf * jc];
                for (int t = 0; t < 3; t++) {
                    const int a = CYC[t][0], bb = CYC[t][1], cc = CYC[t][2];
                    ct += 2 * w[a] * (b->S3[(size_t)(cc + 3 * bb) * nf * nf + i + nf * jc] -
                                      b->S3[(size_t)(bb + 3 * cc) * nf * nf + i + nf * jc]);
                }
                Kt[(7 + i) + ldk * (7 + jc)] = kt;
                Ct[(7 + i) + ldk * (7 + jc)] = ct;
            }
    }
}

void dyn__flex3_point_kin(const dyn__point *p, const dyn__body *b, const double *q,
                          const double *v, int rigid, dyn__pk *k)
{
    const size_t nf = b->nf, ne = rigid ? 0 : nf;
    const double *qb = q + b->off, *vb = v ? v + b->off : NULL;
    double A[9], G[12], u[3], a[3], th[3] = {0, 0, 0}, Eq[3] = {0, 0, 0}, thd[3] = {0, 0, 0};
    dyn__ep_rot(qb + 3, A);
    dyn__ep_G(qb + 3, G);
    double vhv[3] = {0, 0, 0};
    memcpy(u, p->x, sizeof u);
    for (size_t j = 0; j < ne; j++)
        for (int i = 0; i < 3; i++) {
            /* the foreshortening: E - H q in the Jacobian, -q'Hq/2 in u */
            double hq = 0, hv = 0;
            for (size_t l = 0; p->H[i] && l < nf; l++) {
                hq += p->H[i][j + nf * l] * qb[7 + l];
                if (vb) hv += p->H[i][j + nf * l] * vb[7 + l];
            }
            u[i] += (p->E[i + 3 * j] - 0.5 * hq) * qb[7 + j];
            th[i] += p->e[i + 3 * j] * qb[7 + j];
            if (vb) {
                Eq[i] += (p->E[i + 3 * j] - hq) * vb[7 + j];
                thd[i] += p->e[i + 3 * j] * vb[7 + j];
                vhv[i] += hv * vb[7 + j];
            }
        }
    dyn__mat3v(A, u, a);
    for (int i = 0; i < 3; i++) k->r[i] = qb[i] + a[i];
    /* The node's frame A Rot(th) (Rot = exp th~, Rodrigues), its angular
     * velocity w + A Jl th' (Jl = I + c1 th~ + c2 th~^2, the left Jacobian
     * of exp: d/dt exp th~ = (Jl th')~ exp th~), so that its variation is
     * exactly Jphi dq; the rate of Jl th' less Jl th'' is w x A Jl th' +
     * A (th' x (th x th')) / 6 (to second order in th). */
    const double t2 = dyn__dot3(th, th), t = sqrt(t2);
    const double s1 = t > 1e-4 ? sin(t) / t : 1 - t2 / 6;
    const double c0 = t > 1e-4 ? (1 - cos(t)) / t2 : 0.5 - t2 / 24;
    const double c2 = t > 1e-4 ? (t - sin(t)) / (t2 * t) : 1.0 / 6 - t2 / 120;
    double Jl[9], Rt[9];
    for (int col = 0; col < 3; col++) {
        double ec[3] = {0, 0, 0}, tc[3], ttc[3];
        ec[col] = 1.0;
        dyn__cross(th, ec, tc);
        dyn__cross(th, tc, ttc);
        for (int i = 0; i < 3; i++) {
            Rt[i + 3 * col] = ec[i] + s1 * tc[i] + c0 * ttc[i];
            Jl[i + 3 * col] = ec[i] + c0 * tc[i] + c2 * ttc[i];
        }
    }
    for (int col = 0; col < 3; col++) dyn__mat3v(A, Rt + 3 * col, k->A + 3 * col);
    k->phi = k->phid = 0.0;
    memset(k->wb, 0, sizeof k->wb);
    if (vb) {
        double wg[3], wa[3], AEq[3], wAEq[3], Jt[3], AJt[3], tt[3], ttt[3], Attt[3], wAJ[3];
        for (int i = 0; i < 3; i++)
            wg[i] = 2 * (G[i] * vb[3] + G[i + 3] * vb[4] + G[i + 6] * vb[5] + G[i + 9] * vb[6]);
        dyn__mat3v(A, Eq, AEq);
        dyn__mat3v(Jl, thd, Jt);
        dyn__mat3v(A, Jt, AJt);
        dyn__cross(wg, a, wa);
        dyn__cross(wg, wa, k->zeta);
        dyn__cross(wg, AEq, wAEq);
        dyn__cross(th, thd, tt);
        dyn__cross(thd, tt, ttt);
        dyn__mat3v(A, ttt, Attt);
        dyn__cross(wg, AJt, wAJ);
        double Avhv[3];
        dyn__mat3v(A, vhv, Avhv);
        for (int i = 0; i < 3; i++) {
            k->rd[i] = vb[i] + wa[i] + AEq[i];
            k->zeta[i] += 2 * wAEq[i] - Avhv[i];
            k->w[i] = wg[i] + AJt[i];
            if (!rigid) k->wb[i] = wAJ[i] + Attt[i] / 6;
        }
    } else {
        memset(k->rd, 0, sizeof k->rd);
        memset(k->zeta, 0, sizeof k->zeta);
        memset(k->w, 0, sizeof k->w);
    }
    const size_t nb = 7 + nf;
    if (k->J) {
        memset(k->J, 0, 3 * nb * sizeof *k->J);
        for (int i = 0; i < 3; i++) k->J[i + 3 * i] = 1.0;
        for (int c = 0; c < 4; c++) {
            double ag[3];
            dyn__cross(a, G + 3 * c, ag);
            for (int i = 0; i < 3; i++) k->J[i + 3 * (3 + c)] = -2 * ag[i];
        }
        for (size_t j = 0; j < ne; j++) {
            double ej[3];
            for (int i = 0; i < 3; i++) {
                ej[i] = p->E[i + 3 * j];
                for (size_t l = 0; p->H[i] && l < nf; l++) ej[i] -= p->H[i][j + nf * l] * qb[7 + l];
            }
            dyn__mat3v(A, ej, k->J + 3 * (7 + j));
        }
    }
    if (k->Jphi) {
        memset(k->Jphi, 0, 3 * nb * sizeof *k->Jphi);
        for (int i = 0; i < 12; i++) k->Jphi[9 + i] = 2 * G[i];
        for (size_t j = 0; j < ne; j++) {
            double Je[3];
            dyn__mat3v(Jl, p->e + 3 * j, Je);
            dyn__mat3v(A, Je, k->Jphi + 3 * (7 + j));
        }
    }
}


/* The frame's rotation A, angular velocity w (global), and, over the
 * elastic coordinates, the first moment c and the inertia tensor J about the
 * origin, with the products of field_products in W (12 nf) and the
 * rotation-elastic coupling Ib at W + 9 nf: what the energy and the momenta
 * both need. */
static void frame_state(const dyn__body *b, const double *q, const double *v, double *W,
                        double A[9], double w[3], double c[3], double J[9])
{
    double L[12];
    dyn__ep_rot(q + 3, A);
    dyn__ep_L(q + 3, L);
    for (int i = 0; i < 3; i++) {
        w[i] = 0.0;
        for (int k = 0; k < 4; k++) w[i] += 2 * L[i + 3 * k] * v[3 + k];
    }
    field_products(b, q + 7, NULL, W, NULL);
    inertia_at(b, q + 7, W, c, J, W + 9 * b->nf);
}
void dyn__flex3_energy(const dyn__body *b, const double *q, const double *v,
                       const double g[3], double *W, double *kin, double *strain,
                       double *grav)
{
    const size_t nf = b->nf;
    double *Ib = W + 9 * nf;
    const double *qf = q + 7, *vf = v + 7;
    double A[9], w[3], c[3], J[9];
    frame_state(b, q, v, W, A, w, c, J);
    double wc[3], t[3] = {0, 0, 0}, At[3], Jw[3], Ac[3];
    dyn__cross(w, c, wc);
    for (size_t j = 0; j < nf; j++)
        for (int a = 0; a < 3; a++) t[a] += b->C3[a + 3 * j] * vf[j];
    for (int a = 0; a < 3; a++) t[a] += wc[a];
    dyn__mat3v(A, t, At);
    dyn__mat3v(J, w, Jw);
    double T = b->m * dyn__dot3(v, v) + 2 * dyn__dot3(v, At) + dyn__dot3(w, Jw), U = 0.0;
    for (size_t j = 0; j < nf; j++) {
        double mv = 0.0, kq = 0.0;
        for (size_t i = 0; i < nf; i++) {
            mv += b->Mf[j + nf * i] * vf[i];
            kq += b->Kf[j + nf * i] * qf[i];
        }
        T += vf[j] * (mv + 2 * dyn__dot3(w, Ib + 3 * j));
        U += 0.5 * qf[j] * kq;
    }
    dyn__mat3v(A, c, Ac);
    *kin = 0.5 * T;
    *strain = U;
    *grav = -(b->m * dyn__dot3(g, q) + dyn__dot3(g, Ac));
}

void dyn__flex3_momentum(const dyn__body *b, const double *q, const double *v, double *W,
                         double P[3], double H[3])
{
    /* P = m R' + A (w x c + C q'); H about the origin = R x P + A c x R'
     * + A (J w + Ib q') */
    const size_t nf = b->nf;
    double *Ib = W + 9 * nf;
    const double *vf = v + 7;
    double A[9], w[3], c[3], J[9];
    frame_state(b, q, v, W, A, w, c, J);
    double t[3] = {0, 0, 0}, h[3], wc[3], At[3], Ah[3], Ac[3], RP[3], cR[3];
    dyn__cross(w, c, wc);
    dyn__mat3v(J, w, h);
    for (size_t j = 0; j < nf; j++)
        for (int a = 0; a < 3; a++) {
            t[a] += b->C3[a + 3 * j] * vf[j];
            h[a] += Ib[a + 3 * j] * vf[j];
        }
    for (int a = 0; a < 3; a++) t[a] += wc[a];
    dyn__mat3v(A, t, At);
    dyn__mat3v(A, h, Ah);
    dyn__mat3v(A, c, Ac);
    for (int i = 0; i < 3; i++) P[i] = b->m * v[i] + At[i];
    dyn__cross(q, P, RP);
    dyn__cross(Ac, v, cR);
    for (int i = 0; i < 3; i++) H[i] = RP[i] + cR[i] + Ah[i];
}
