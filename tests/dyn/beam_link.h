/* A uniform planar beam link for the dyn tests: nel Euler-Bernoulli
 * elements of the fe library along x from 0 to L (node ids 1..nel+1),
 * assembled by fe_assemble and reduced HERE by a dense Craig-Bampton
 * (interface UX UY RZ of both end nodes, nmodes fixed-interface modes,
 * recovery rows for every DOF): src/reduce needs the sparse eigensolver for
 * fixed-interface modes, which has not landed, and does not provide the
 * field mass matrices G_ab yet.  The dense reduction follows DESIGN.md
 * section 5 literally (T formed explicitly); G_ab come from 4-point Gauss
 * quadrature of the element interpolation (axial u linear, transverse v
 * Hermite cubic), and the helper checks that fe's consistent mass equals
 * G_xx + G_yy, the same integrals. */
#ifndef BEAM_LINK_H
#define BEAM_LINK_H

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "flexcms/dense.h"
#include "flexcms/reduce.h"

typedef struct link_props {
    double L, E, A, I, rho;
    int nel;
    size_t nmodes;
} link_props;

/* Largest |M_fe - (G_xx + G_yy)| / max |M_fe| of the last link built. */
static double beam_link_mass_check;

static red_body *beam_link(const link_props *p, fx_ctx *ctx)
{
    fe_model *m = NULL;
    fe_system *sys = NULL;
    red_body *body = NULL;
    double *K = NULL, *M = NULL, *G = NULL, *T = NULL, *tmp = NULL, *Kii = NULL, *Mii = NULL;
    double *w = NULL, *R = NULL;
    size_t *bi = NULL, *ii = NULL;
    const int nn = p->nel + 1;
    const double l = p->L / p->nel;
    if (fe_model_create(&m, 2, ctx)) goto done;
    for (int k = 0; k < nn; k++)
        if (fe_model_add_node(m, k + 1, k * l, 0, 0, ctx)) goto done;
    fe_material mat = {"link", p->E, 0.3, p->rho};
    int im, is;
    if (fe_model_add_material(m, &mat, &im, ctx)) goto done;
    fe_section sec = {0};
    strcpy(sec.name, "link");
    sec.kind = FE_SEC_BEAM;
    sec.material = im;
    sec.area = p->A;
    sec.Iz = sec.Iy = p->I;
    sec.J = 2 * p->I;
    if (fe_model_add_section(m, &sec, &is, ctx)) goto done;
    for (int e = 0; e < p->nel; e++) {
        const long nodes[2] = {e + 1, e + 2};
        if (fe_model_add_element(m, e + 1, FE_BEAM2, nodes, is, ctx)) goto done;
    }
    fe_assemble_opts ao = {FE_MASS_CONSISTENT, 0, NULL};
    if (fe_assemble(m, &ao, &sys, ctx)) goto done;
    const size_t nd = fe_system_ndof(sys), nm = p->nmodes;
    K = calloc(nd * nd, sizeof *K);
    M = calloc(nd * nd, sizeof *M);
    G = calloc(3 * nd * nd, sizeof *G);   /* G_xx, G_yy, G_xy */
    bi = malloc(nd * sizeof *bi);
    ii = malloc(nd * sizeof *ii);
    if (!K || !M || !G || !bi || !ii) goto done;
    const cholmod_sparse *mats[2] = {fe_system_K(sys), fe_system_M(sys)};
    double *dense[2] = {K, M};
    for (int q = 0; q < 2; q++) {
        const fx_idx *Ap = mats[q]->p, *Ai = mats[q]->i;
        const double *Ax = mats[q]->x;
        for (size_t j = 0; j < nd; j++)
            for (fx_idx k = Ap[j]; k < Ap[j + 1]; k++) {
                dense[q][Ai[k] + nd * j] = Ax[k];
                dense[q][j + nd * Ai[k]] = Ax[k];
            }
    }
    size_t nb = 0, ni = 0;
    for (size_t e = 0; e < nd; e++) {
        const long id = fe_system_dof_node(sys, e);
        if (id == 1 || id == nn) bi[nb++] = e;
        else ii[ni++] = e;
    }
    const size_t n = nb + nm;
    T = calloc(nd * n, sizeof *T);
    Kii = malloc(ni * ni * sizeof *Kii);
    Mii = malloc(ni * ni * sizeof *Mii);
    w = malloc(ni * sizeof *w);
    tmp = calloc(nd * (n > 4 ? n : 4), sizeof *tmp);
    R = calloc(4 * nd, sizeof *R);
    if (!T || !Kii || !Mii || !w || !tmp || !R) goto done;
    /* constraint modes Psi = -Kii^-1 Kib into T's interior rows */
    for (size_t a = 0; a < ni; a++)
        for (size_t c = 0; c < ni; c++) Kii[a + ni * c] = K[ii[a] + nd * ii[c]];
    for (size_t a = 0; a < ni; a++)
        for (size_t c = 0; c < nb; c++) tmp[a + ni * c] = -K[ii[a] + nd * bi[c]];
    if (fx_dense_posv(ni, nb, Kii, ni, tmp, ni, ctx)) goto done;
    for (size_t c = 0; c < nb; c++) {
        T[bi[c] + nd * c] = 1.0;
        for (size_t a = 0; a < ni; a++) T[ii[a] + nd * c] = tmp[a + ni * c];
    }
    /* fixed-interface modes */
    for (size_t a = 0; a < ni; a++)
        for (size_t c = 0; c < ni; c++) {
            Kii[a + ni * c] = K[ii[a] + nd * ii[c]];
            Mii[a + ni * c] = M[ii[a] + nd * ii[c]];
        }
    if (fx_dense_sygv(ni, Kii, ni, Mii, ni, w, ctx)) goto done;
    for (size_t k = 0; k < nm; k++)
        for (size_t a = 0; a < ni; a++) T[ii[a] + nd * (nb + k)] = Kii[a + ni * k];
    if (red_body_alloc(&body, 2, nb, nm, 2, nd, ctx)) goto done;
    /* K_cb, M_cb */
    fx_dense_gemm(0, 0, nd, n, nd, 1.0, K, nd, T, nd, 0.0, tmp, nd);
    fx_dense_gemm(1, 0, n, n, nd, 1.0, T, nd, tmp, nd, 0.0, body->K, n);
    fx_dense_gemm(0, 0, nd, n, nd, 1.0, M, nd, T, nd, 0.0, tmp, nd);
    fx_dense_gemm(1, 0, n, n, nd, 1.0, T, nd, tmp, nd, 0.0, body->M, n);
    for (size_t c = 0; c < nb; c++) {
        body->bnode[c] = fe_system_dof_node(sys, bi[c]);
        body->bcomp[c] = fe_system_dof_comp(sys, bi[c]);
    }
    body->inode[0] = 1;
    body->inode[1] = nn;
    body->ixyz[3] = p->L;
    for (size_t k = 0; k < nm; k++) body->freq_hz[k] = sqrt(w[k]) / (2 * M_PI);
    /* rigid fields t_x, t_y, r_z and the position field X0 */
    for (size_t e = 0; e < nd; e++) {
        const int c = fe_system_dof_comp(sys, e);
        const double *x = fe_system_dof_xyz(sys, e);
        R[e] = c == FE_UX;
        R[e + nd] = c == FE_UY;
        R[e + 2 * nd] = c == FE_UX ? -x[1] : c == FE_UY ? x[0] : 1.0;
        R[e + 3 * nd] = c == FE_UX ? x[0] : c == FE_UY ? x[1] : 0.0;
    }
    double *MR = calloc(4 * nd, sizeof *MR);
    if (!MR) goto done;
    fx_dense_gemm(0, 0, nd, 4, nd, 1.0, M, nd, R, nd, 0.0, MR, nd);
    double dm = 0, s0 = 0, s1 = 0, jz = 0;
    for (size_t e = 0; e < nd; e++) {
        dm += R[e] * MR[e];
        s0 += R[e + 3 * nd] * MR[e];
        s1 += R[e + 3 * nd] * MR[e + nd];
        jz += R[e + 2 * nd] * MR[e + 2 * nd];
    }
    body->mass = dm;
    body->first_moment[0] = s0;
    body->first_moment[1] = s1;
    body->inertia[8] = jz;
    for (size_t j = 0; j < n; j++) {
        double cx = 0, cy = 0, cr = 0;
        for (size_t e = 0; e < nd; e++) {
            cx += MR[e] * T[e + nd * j];
            cy += MR[e + nd] * T[e + nd * j];
            cr += MR[e + 2 * nd] * T[e + nd * j];
        }
        body->Ct[0 + 3 * j] = cx;
        body->Ct[1 + 3 * j] = cy;
        body->Cr[2 + 3 * j] = cr;
    }
    free(MR);
    /* field mass by quadrature */
    const double gx[4] = {0.0694318442029737, 0.3300094782075719, 0.6699905217924281,
                          0.9305681557970263};
    const double gw[4] = {0.1739274225831181, 0.3260725774168819, 0.3260725774168819,
                          0.1739274225831181};
    const double rA = p->rho * p->A;
    for (int e = 0; e < p->nel; e++) {
        const long a = e + 1, b = e + 2;
        const fx_idx ux[2] = {fe_system_find_dof(sys, a, FE_UX), fe_system_find_dof(sys, b, FE_UX)};
        const fx_idx vy[4] = {fe_system_find_dof(sys, a, FE_UY), fe_system_find_dof(sys, a, FE_RZ),
                              fe_system_find_dof(sys, b, FE_UY), fe_system_find_dof(sys, b, FE_RZ)};
        for (int k = 0; k < 4; k++) {
            const double x = gx[k], wq = gw[k] * rA * l;
            const double Nu[2] = {1 - x, x};
            const double Nv[4] = {1 - 3 * x * x + 2 * x * x * x, l * (x - 2 * x * x + x * x * x),
                                  3 * x * x - 2 * x * x * x, l * (-x * x + x * x * x)};
            for (int i = 0; i < 2; i++)
                for (int j = 0; j < 2; j++) G[ux[i] + nd * ux[j]] += wq * Nu[i] * Nu[j];
            for (int i = 0; i < 4; i++)
                for (int j = 0; j < 4; j++) G[nd * nd + vy[i] + nd * vy[j]] += wq * Nv[i] * Nv[j];
            for (int i = 0; i < 2; i++)
                for (int j = 0; j < 4; j++) G[2 * nd * nd + ux[i] + nd * vy[j]] += wq * Nu[i] * Nv[j];
        }
    }
    double mx = 0.0, dmax = 0.0;
    for (size_t k = 0; k < nd * nd; k++) {
        mx = fmax(mx, fabs(M[k]));
        dmax = fmax(dmax, fabs(M[k] - G[k] - G[nd * nd + k]));
    }
    beam_link_mass_check = dmax / mx;
    /* S_ab = T' G_ab T: blocks xx (a=0,b=0), yy (1,1), xy (0,1), yx = xy' */
    const int blk[3][2] = {{0, 0}, {1, 1}, {0, 1}};
    for (int q = 0; q < 3; q++) {
        const double *Gq = G + (size_t)q * nd * nd;
        fx_dense_gemm(0, 0, nd, n, nd, 1.0, Gq, nd, T, nd, 0.0, tmp, nd);
        double *S = body->S + (size_t)(blk[q][0] + 3 * blk[q][1]) * n * n;
        fx_dense_gemm(1, 0, n, n, nd, 1.0, T, nd, tmp, nd, 0.0, S, n);
        if (q == 2) {
            double *St = body->S + (size_t)(1 + 3 * 0) * n * n;
            for (size_t i = 0; i < n; i++)
                for (size_t j = 0; j < n; j++) St[i + n * j] = S[j + n * i];
        }
        if (blk[q][0] == 0) {   /* sx_ab = X0_x' G_ab T (y0 = 0) */
            double *sx = body->sx + (size_t)(blk[q][0] + 3 * blk[q][1]) * n;
            for (size_t j = 0; j < n; j++) {
                double sum = 0.0;
                for (size_t i = 0; i < nd; i++) sum += R[i + 3 * nd] * tmp[i + nd * j] *
                                                       (fe_system_dof_comp(sys, i) == FE_UX);
                sx[j] = sum;
            }
        }
    }
    body->have_field_mass = 1;
    for (size_t e = 0; e < nd; e++) {
        body->rnode[e] = fe_system_dof_node(sys, e);
        body->rcomp[e] = fe_system_dof_comp(sys, e);
        for (size_t j = 0; j < n; j++) body->Trec[e + nd * j] = T[e + nd * j];
    }
    snprintf(body->source, sizeof body->source, "tests/dyn/beam_link.h");
done:
    free(K);
    free(M);
    free(G);
    free(T);
    free(tmp);
    free(Kii);
    free(Mii);
    free(w);
    free(R);
    free(bi);
    free(ii);
    fe_system_destroy(&sys, ctx);
    fe_model_destroy(&m);
    if (fx_ctx_code(ctx)) red_body_destroy(&body);
    return body;
}

#endif
