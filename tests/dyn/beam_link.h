/* A uniform planar beam link for the dyn tests: nel Euler-Bernoulli
 * elements of the fe library along x from 0 to L (node ids 1..nel+1),
 * reduced by src/reduce (Craig-Bampton: interface UX UY RZ of both end
 * nodes, nmodes fixed-interface modes, field mass data, recovery rows for
 * every DOF).  As an independent check of the inertia data dyn depends on,
 * the helper recomputes the field mass matrices G_ab by 4-point Gauss
 * quadrature of the element interpolation (axial u linear, transverse v
 * Hermite cubic), checks that fe's consistent mass equals G_xx + G_yy, and
 * compares S_ab = T' G_ab T and sx_ab = X0_a' G_ab T (T from red_cb_expand)
 * with the reducer's. */
#ifndef BEAM_LINK_H
#define BEAM_LINK_H

#include <math.h>
#include <stdlib.h>
#include <stdio.h>
#include <string.h>

#include "flexcms/dense.h"
#include "flexcms/reduce.h"

typedef struct link_props {
    double L, E, A, I, rho;
    int nel;
    size_t nmodes;
} link_props;

/* Largest |M_fe - (G_xx + G_yy)| / max |M_fe|, and the largest difference
 * of the reducer's S and sx from the quadrature ones (relative to their
 * largest entry), of the last link built. */
static double beam_link_mass_check, beam_link_S_check;

/* The link's mesh: nel Euler-Bernoulli elements along x from 0 to L (node
 * ids 1..nel+1), planar (dim 2) or in space (dim 3: Iy = 5 I, so no
 * degenerate bending pairs, local y = global y); NULL on failure. */
static inline fe_model *beam_link_mesh(const link_props *p, int dim, fx_ctx *ctx)
{
    fe_model *m = NULL;
    const double l = p->L / p->nel;
    int im, is, ok = fe_model_create(&m, dim, ctx) == FX_OK;
    for (int k = 0; ok && k <= p->nel; k++)
        ok = fe_model_add_node(m, k + 1, k * l, 0, 0, ctx) == FX_OK;
    fe_material mat = {"link", p->E, 0.3, p->rho};
    ok = ok && fe_model_add_material(m, &mat, &im, ctx) == FX_OK;
    fe_section sec = {0};
    sec.name = "link";
    sec.kind = FE_SEC_BEAM;
    sec.material = im;
    sec.area = p->A;
    sec.Iz = p->I;
    sec.Iy = dim == 3 ? 5 * p->I : p->I;
    sec.J = 2 * p->I;
    sec.orient[1] = dim == 3;
    ok = ok && fe_model_add_section(m, &sec, &is, ctx) == FX_OK;
    for (int e = 0; ok && e < p->nel; e++) {
        const long nodes[2] = {e + 1, e + 2};
        ok = fe_model_add_element(m, e + 1, FE_BEAM2, nodes, is, ctx) == FX_OK;
    }
    if (!ok) fe_model_destroy(&m);
    return m;
}

/* The body of the beam mesh m (nodes 1..nn along it) reduced with all
 * DOFs of both end nodes as the interface and the options ro; NULL on
 * failure. */
static inline red_body *beam_ends_body(const fe_model *m, int nn, const red_opts *ro,
                                       fx_ctx *ctx)
{
    fe_system *sys = NULL;
    red_cb *cb = NULL;
    red_body *body = NULL;
    fx_idx *beq = NULL;
    size_t nb = 0;
    fe_assemble_opts ao = {FE_MASS_CONSISTENT, 0, NULL};
    char spec[64];
    snprintf(spec, sizeof spec, "1,%d", nn);
    const char *specs[1] = {spec};
    if (!fe_assemble(m, &ao, &sys, ctx) &&
        !red_select_dofs(sys, specs, 1, "interface", &beq, &nb, ctx) &&
        !red_cb_create(&cb, sys, beq, nb, ro, ctx))
        body = red_cb_take_body(cb);
    free(beq);
    red_cb_destroy(&cb, ctx);
    fe_system_destroy(&sys, ctx);
    return body;
}

static red_body *beam_link(const link_props *p, fx_ctx *ctx)
{
    fe_model *m = NULL;
    fe_system *sys = NULL;
    red_cb *cb = NULL;
    red_body *body = NULL;
    fx_idx *beq = NULL, *rec = NULL;
    size_t nb = 0, nrec = 0;
    double *I = NULL, *U = NULL, *G = NULL, *tmp = NULL, *Sq = NULL, *Md = NULL;
    const int nn = p->nel + 1;
    const double l = p->L / p->nel;
    if (!(m = beam_link_mesh(p, 2, ctx))) goto done;
    fe_assemble_opts ao = {FE_MASS_CONSISTENT, 0, NULL};
    if (fe_assemble(m, &ao, &sys, ctx)) goto done;
    char spec[64];
    snprintf(spec, sizeof spec, "1,%d", nn);
    const char *specs[1] = {spec}, *all[1] = {"all"};
    if (red_select_dofs(sys, specs, 1, "interface", &beq, &nb, ctx) ||
        red_select_all_dofs(sys, all, 1, "recovery", &rec, &nrec, ctx))
        goto done;
    red_opts ro = {0};
    ro.nmodes = p->nmodes;
    ro.rec = rec;
    ro.nrec = nrec;
    ro.source = "tests/dyn/beam_link.h";
    if (red_cb_create(&cb, sys, beq, nb, &ro, ctx)) goto done;
    const size_t nd = fe_system_ndof(sys), n = nb + p->nmodes;
    I = calloc(n * n, sizeof *I);
    U = calloc(nd * n, sizeof *U);
    G = calloc(3 * nd * nd, sizeof *G);   /* G_xx, G_yy, G_xy */
    tmp = calloc(nd * n, sizeof *tmp);
    Sq = calloc(n * n, sizeof *Sq);
    Md = calloc(nd * nd, sizeof *Md);
    if (!I || !U || !G || !tmp || !Sq || !Md) goto done;
    for (size_t i = 0; i < n; i++) I[i + n * i] = 1.0;
    if (red_cb_expand(cb, I, n, n, U, nd, ctx)) goto done;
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
    {
        const cholmod_sparse *M = fe_system_M(sys);
        const fx_idx *Mp = M->p, *Mi = M->i;
        const double *Mx = M->x;
        double mx = 0.0, dmax = 0.0;
        for (size_t j = 0; j < nd; j++)
            for (fx_idx k = Mp[j]; k < Mp[j + 1]; k++) {
                Md[Mi[k] + nd * j] = Mx[k];
                Md[j + nd * Mi[k]] = Mx[k];
            }
        for (size_t k = 0; k < nd * nd; k++) {
            mx = fmax(mx, fabs(Md[k]));
            dmax = fmax(dmax, fabs(Md[k] - G[k] - G[nd * nd + k]));
        }
        beam_link_mass_check = dmax / mx;
    }
    body = red_cb_take_body(cb);
    /* S_xx, S_yy, S_xy and sx_xx, sx_xy against the reducer's */
    const int blk[3][2] = {{0, 0}, {1, 1}, {0, 1}};
    double smax = 0.0, sdiff = 0.0, xmax = 0.0, xdiff = 0.0;
    for (int q = 0; q < 3 && body->have_field_mass; q++) {
        fx_dense_gemm(0, 0, nd, n, nd, 1.0, G + (size_t)q * nd * nd, nd, U, nd, 0.0, tmp, nd);
        fx_dense_gemm(1, 0, n, n, nd, 1.0, U, nd, tmp, nd, 0.0, Sq, n);
        const double *S = body->S + (size_t)(blk[q][0] + 3 * blk[q][1]) * n * n;
        for (size_t k = 0; k < n * n; k++) {
            smax = fmax(smax, fabs(Sq[k]));
            sdiff = fmax(sdiff, fabs(Sq[k] - S[k]));
        }
        if (blk[q][0] == 0) {
            const double *sx = body->sx + (size_t)(blk[q][0] + 3 * blk[q][1]) * n;
            for (size_t j = 0; j < n; j++) {
                double sum = 0.0;
                for (size_t i = 0; i < nd; i++)
                    if (fe_system_dof_comp(sys, i) == FE_UX)
                        sum += fe_system_dof_xyz(sys, i)[0] * tmp[i + nd * j];
                xmax = fmax(xmax, fabs(sum));
                xdiff = fmax(xdiff, fabs(sum - sx[j]));
            }
        }
    }
    beam_link_S_check = body->have_field_mass ? fmax(sdiff / smax, xdiff / xmax) : INFINITY;
done:
    free(I);
    free(U);
    free(G);
    free(tmp);
    free(Sq);
    free(Md);
    free(beq);
    free(rec);
    red_cb_destroy(&cb, ctx);
    fe_system_destroy(&sys, ctx);
    fe_model_destroy(&m);
    if (fx_ctx_code(ctx)) red_body_destroy(&body);
    return body;
}

#endif
