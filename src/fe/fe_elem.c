/* Element dispatch, DOF masks, mass lumping and line-element frames. */
#include <math.h>
#include <string.h>

#include "fe_elem_impl.h"
#include "fe_impl.h"

unsigned fe__elem_dofs(fe_elem_type t, int dim)
{
    const unsigned planar = FE_DOF_BIT(FE_UX) | FE_DOF_BIT(FE_UY);
    switch (t) {
    case FE_TRUSS2:
        return dim == 2 ? planar : FE_DOFS_TRANS;
    case FE_BEAM2:
        return dim == 2 ? planar | FE_DOF_BIT(FE_RZ) : FE_DOFS_ALL;
    case FE_BEAM2_TIM: case FE_BEAM3: case FE_BEAM3R:
        return dim == 3 ? FE_DOFS_ALL : 0;
    case FE_T3: case FE_Q4: case FE_T6: case FE_Q8:
        return dim == 2 ? planar : 0;
    case FE_TET4: case FE_TET10: case FE_HEX8: case FE_HEX20:
    case FE_HEX8I: case FE_HEX20R: case FE_WEDGE6: case FE_WEDGE15:
        return dim == 3 ? FE_DOFS_TRANS : 0;
    case FE_S3: case FE_S4: case FE_S8:
        return dim == 3 ? FE_DOFS_ALL : 0;
    default:
        return 0;
    }
}

int fe__mask_count(unsigned mask)
{
    int n = 0;
    for (; mask; mask &= mask - 1) n++;
    return n;
}

double fe__adj3(const double A[9], double B[9])
{
    B[0] = A[4] * A[8] - A[7] * A[5];
    B[1] = A[7] * A[2] - A[1] * A[8];
    B[2] = A[1] * A[5] - A[4] * A[2];
    B[3] = A[6] * A[5] - A[3] * A[8];
    B[4] = A[0] * A[8] - A[6] * A[2];
    B[5] = A[3] * A[2] - A[0] * A[5];
    B[6] = A[3] * A[7] - A[6] * A[4];
    B[7] = A[6] * A[1] - A[0] * A[7];
    B[8] = A[0] * A[4] - A[3] * A[1];
    return A[0] * B[0] + A[3] * B[1] + A[6] * B[2];
}

fx_code fe__elem_matrices(const fe__elem *e, double *ke, double *me, fe__ws *ws,
                          fx_ctx *ctx)
{
    switch (e->type) {
    case FE_TRUSS2:
        return fe__truss_matrices(e, ke, me, ctx);
    case FE_BEAM2:
    case FE_BEAM2_TIM:
        return fe__beam_matrices(e, ke, me, ws->buf, ctx);
    case FE_BEAM3: case FE_BEAM3R:
        return fe__beam3_matrices(e, ke, me, ctx);
    case FE_T3: case FE_Q4: case FE_T6: case FE_Q8:
    case FE_TET4: case FE_TET10: case FE_HEX8: case FE_HEX20:
    case FE_HEX8I: case FE_HEX20R: case FE_WEDGE6: case FE_WEDGE15:
        return fe__continuum_matrices(e, ke, me, NULL, ws->buf, ctx);
    case FE_S3: case FE_S4: case FE_S8:
        return fe__shell_matrices(e, ke, me, NULL, ws->buf, ctx);
    default:
        return FX_FAIL(ctx, FX_EUNSUP, "element %ld: type %s is not implemented", e->id,
                       fe_elem_type_label(e->type, e->dim));
    }
}

fx_code fe__elem_geometric(const fe__elem *e, const double *ue, double *kg, fe__ws *ws,
                           double *force, fx_ctx *ctx)
{
    *force = 0;
    switch (e->type) {
    case FE_TRUSS2:
        fe__truss_geometric(e, ue, kg, force);
        return FX_OK;
    case FE_BEAM2:
    case FE_BEAM2_TIM:
        return fe__beam_geometric(e, ue, kg, ws->buf, force, ctx);
    case FE_T3: case FE_Q4: case FE_T6: case FE_Q8:
    case FE_TET4: case FE_TET10: case FE_HEX8: case FE_HEX20:
    case FE_HEX8I: case FE_HEX20R: case FE_WEDGE6: case FE_WEDGE15:
        return fe__continuum_geometric(e, ue, kg, ws->buf, ctx);
    case FE_S3: case FE_S4: case FE_S8:
        return fe__shell_geometric(e, ue, kg, ws->buf, ctx);
    default:
        return FX_FAIL(ctx, FX_EUNSUP, "geometric stiffness: element %ld is a %s, which has "
                       "none here (trusses, 2-node beams, shells and continuum elements "
                       "have one)", e->id, e->tname);
    }
}

int fe__elem_field(const fe__elem *e, double *wq, double *Phi, fx_ctx *ctx, fx_code *rc)
{
    *rc = FX_OK;
    switch (e->type) {
    case FE_TRUSS2:
        return fe__truss_field(e, wq, Phi);
    case FE_BEAM2:
    case FE_BEAM2_TIM:
        return fe__beam_field(e, wq, Phi, ctx, rc);
    case FE_BEAM3: case FE_BEAM3R:
        return fe__beam3_field(e, wq, Phi, ctx, rc);
    case FE_S3: case FE_S4: case FE_S8:
        return fe__shell_field(e, wq, Phi, ctx, rc);
    default:
        return fe__continuum_field(e, wq, Phi, ctx, rc);
    }
}

/* HRZ (Hinton, Rock and Zienkiewicz 1976): the diagonal of the consistent
 * mass scaled so each component keeps its block total, sum_ij M_ij over
 * the element's DOFs of that component (the element mass for a
 * translation; for a rotation the twist inertia of a beam, the rotary
 * inertia of a shell).  Row-sum: entry i of component c is sum_j M_ij over
 * the DOFs j of component c (M t_c for a translation).  A rotational block
 * without a positive total (an Euler-Bernoulli beam's bending rotations
 * can sum to little) falls back to the diagonal scaled by the overall
 * translational ratio, so M stays definite.  Quadratic elements (T6, Q8,
 * tet10, hex20, S8) have zero or negative row sums at their corners:
 * row-sum falls back to HRZ for such an element. */
void fe__lump_mass(fe_mass_kind kind, int nn, int nc, const int *comps, double *me)
{
    const int nd = nn * nc;
    double block[7] = {0}, diag[7] = {0}, lump[FE__MAXDOF];
    for (int c = 0; c < nd; c++) {
        const int kc = comps[c % nc];
        diag[kc] += me[c + c * nd];
        double row = 0;
        for (int r = 0; r < nd; r++)
            if (comps[r % nc] == kc) row += me[r + c * nd];
        block[kc] += row;
        lump[c] = row;
    }
    const double trans = (block[1] + block[2] + block[3]) / (diag[1] + diag[2] + diag[3]);
    for (int c = 0; c < nd && kind == FE_MASS_ROWSUM; c++)
        if (comps[c % nc] <= 3 && !(lump[c] > 0)) kind = FE_MASS_HRZ;
    for (int c = 0; c < nd; c++) {
        const int kc = comps[c % nc];
        const double d = me[c + c * nd];
        if (!(block[kc] > 0) || !(lump[c] > 0 || kind == FE_MASS_HRZ)) lump[c] = trans * d;
        else if (kind == FE_MASS_HRZ) lump[c] = d * block[kc] / diag[kc];
    }
    memset(me, 0, sizeof *me * (size_t)nd * (size_t)nd);
    for (int c = 0; c < nd; c++) me[c + c * nd] = lump[c];
}

double fe__line_frame(const double *x1, const double *x2, const double *orient,
                      double R[9])
{
    double *e1 = R, *e2 = R + 3, *e3 = R + 6;
    double L = 0;
    for (int k = 0; k < 3; k++) {
        e1[k] = x2[k] - x1[k];
        L += e1[k] * e1[k];
    }
    L = sqrt(L);
    if (!(L > 0)) return 0;
    for (int k = 0; k < 3; k++) e1[k] /= L;
    double vn = sqrt(orient[0] * orient[0] + orient[1] * orient[1] + orient[2] * orient[2]);
    if (!(vn > 0)) return -1;
    double d = (orient[0] * e1[0] + orient[1] * e1[1] + orient[2] * e1[2]) / vn;
    double nrm = 0;
    for (int k = 0; k < 3; k++) {
        e2[k] = orient[k] / vn - d * e1[k];
        nrm += e2[k] * e2[k];
    }
    nrm = sqrt(nrm);
    if (nrm < 1e-6) return -1;            /* orientation along the axis */
    for (int k = 0; k < 3; k++) e2[k] /= nrm;
    e3[0] = e1[1] * e2[2] - e1[2] * e2[1];
    e3[1] = e1[2] * e2[0] - e1[0] * e2[2];
    e3[2] = e1[0] * e2[1] - e1[1] * e2[0];
    return L;
}

void fe__elem_load(const fe_model *m, size_t e, const long *idx, fe__elem *el)
{
    fe_element_view v;
    fe_model_element(m, e, &v);
    el->id = v.id;
    el->type = v.type;
    el->tname = v.type_name;
    el->dim = m->dim;
    el->nn = v.nnodes;
    el->sec = fe_model_section(m, v.section);
    el->mat = fe_model_material(m, el->sec->material);
    el->C = fe_model_material_stiffness(m, el->sec->material);
    for (int k = 0; k < v.nnodes; k++) {
        memcpy(el->x + 3 * k, m->xyz + 3 * idx[k], 3 * sizeof(double));
        const double tn = (size_t)idx[k] < m->nnode_t ? m->node_t[idx[k]] : 0;
        el->t[k] = el->sec->nodal_thickness && el->sec->kind == FE_SEC_SHELL ? tn
                                                                   : el->sec->thickness;
    }
}
