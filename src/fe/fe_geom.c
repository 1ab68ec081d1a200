/* Geometric (initial-stress) stiffness K_sigma of a model at the stress
 * state of a displacement: the second-order part of the strain energy of
 * the prestress, assembled from the elements (fe__elem_geometric: trusses,
 * 2-node beams, shells, plane and solid elements) over all DOFs and reduced with T, as the field mass
 * is (fe_field.c).  K x = lambda K_sigma x is the linear buckling problem;
 * a reduced body's K_sigma per unit load stiffens it in the dynamics. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fe_elem_impl.h"
#include "fe_impl.h"
#include "fe_system_impl.h"

fx_code fe_assemble_geometric(const fe_system *s, const double *u, cholmod_sparse **Kg,
                              double *max_force, fx_ctx *ctx)
{
    *Kg = NULL;
    if (!s->model || s->model->nelem == 0 || s->nall == 0 || !s->assembled)
        return FX_FAIL(ctx, FX_EINVAL, "geometric stiffness: the system has no elements "
                       "to integrate (matrices imported without a model?)");
    double *ua = fx_malloc(ctx, s->nall, sizeof *ua);
    if (!ua) return fx_ctx_code(ctx);
    fx_code rc = FX_OK;
    if (s->T) rc = fx_sparse_mult(s->T, 0, 1.0, u, s->n, 0.0, ua, s->nall, 1, ctx);
    else memcpy(ua, u, s->n * sizeof *ua);
    if (!rc) rc = fe__geometric_all(s, ua, Kg, max_force, ctx);
    free(ua);
    return rc;
}

fx_code fe__geometric_all(const fe_system *s, const double *ua, cholmod_sparse **Kg,
                          double *max_force, fx_ctx *ctx)
{
    const fe_model *m = s->model;
    *Kg = NULL;
    fx_code rc = FX_OK;
    fx_coo *t = NULL;
    cholmod_sparse *Ka = NULL;
    fx_idx *first = fx_malloc(ctx, m->nnodes + 1, sizeof *first);
    unsigned *active = fx_calloc(ctx, m->nnodes + 1, sizeof *active);
    double *work = fx_malloc(ctx, FE__WS_DOUBLES, sizeof *work);
    fx_idx *col = s->T ? fx_malloc(ctx, s->nall, sizeof *col) : NULL;
    double fmax = 0;
    fe__ws ws = {work};
    if (!first || !active || !work || (s->T && !col)) goto fail;
    if ((rc = fe__all_dofs(s, "geometric stiffness", first, active, ctx))) goto done;
    if ((rc = fx_coo_create(&t, (fx_idx)s->nall, (fx_idx)s->nall, 0, 0, ctx))) goto done;
    for (size_t e = 0; e < m->nelem; e++) {
        fe__elem el;
        fx_idx g[FE__MAXDOF];
        const int nd = fe__elem_all_dofs(m, e, first, active, &el, g);
        double ue[FE__MAXDOF], kg[FE__MAXDOF * FE__MAXDOF], N = 0;
        for (int p = 0; p < nd; p++) ue[p] = ua[g[p]];
        if ((rc = fe__elem_geometric(&el, ue, kg, &ws, &N, ctx))) goto done;
        if (fabs(N) > fmax) fmax = fabs(N);
        if ((rc = fx_coo_add_block(t, nd, g, kg, ctx))) goto done;
    }
    if ((rc = fx_coo_to_sparse(t, &Ka, ctx))) goto done;
    if (!s->T) {
        *Kg = Ka;
        Ka = NULL;
    } else {
        fe__eq_of_all(s, col);
        if ((rc = fe__congruence(Ka, s->T, col, Kg, ctx))) goto done;
    }
    if (max_force) *max_force = fmax;
    goto done;
fail:
    rc = fx_ctx_code(ctx);
done:
    fx_coo_destroy(&t);
    fx_sparse_free(&Ka, ctx);
    free(first);
    free(active);
    free(work);
    free(col);
    return rc;
}
