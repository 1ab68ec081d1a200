/* RBE2 and RBE3 couplings, eliminated by a sparse map u_all = T u.
 *
 * RBE2: each coupled component of a dependent node d follows the
 * independent node I rigidly: u_d = u_I + theta_I x (x_d - x_I),
 * theta_d = theta_I.  I gets all the model's components (3 planar, 6
 * spatial), whatever its mesh has.
 *
 * RBE3: the reference node R moves with the weighted least-squares rigid
 * fit of the independent nodes' translations: with weights w_i, centroid
 * x_c = sum w_i x_i / W, r_i = x_i - x_c and A = sum w_i (|r_i|^2 I - r_i
 * r_i'), the fit is a = sum w_i u_i / W, theta = A^-1 sum w_i r_i x u_i, and
 * u_R = a + theta x (x_R - x_c), theta_R = theta.  Rigid motions of the
 * independent nodes are reproduced exactly; R's components in ref_mask are
 * dependent.  A coupling may not depend on another coupling's dependent
 * DOFs (no chains). */
#include <math.h>
#include <string.h>

#include "fe_elem_impl.h"
#include "fe_impl.h"

static unsigned dim_mask(int dim)
{
    return dim == 2 ? FE_DOF_BIT(FE_UX) | FE_DOF_BIT(FE_UY) | FE_DOF_BIT(FE_RZ)
                    : FE_DOFS_ALL;
}

static unsigned trans_mask(int dim)
{
    return dim == 2 ? FE_DOF_BIT(FE_UX) | FE_DOF_BIT(FE_UY) : FE_DOFS_TRANS;
}

static long cpl_node(const fe_model *m, long id, const char *what, long at, fx_ctx *ctx)
{
    long i = fe_model_node_index(m, id);
    if (i < 0) FX_FAIL(ctx, FX_EINVAL, "%s at node %ld: node %ld does not exist", what, at, id);
    return i;
}

static fx_code mark_dep(unsigned *dep, long i, unsigned mask, const fe_model *m,
                        const char *what, long at, fx_ctx *ctx)
{
    if (dep[i] & mask) {
        int c = 1;
        while (!((dep[i] & mask) & FE_DOF_BIT(c))) c++;
        return FX_FAIL(ctx, FX_EINVAL, "%s at node %ld: node %ld %s is already dependent "
                       "in another coupling", what, at, m->node_id[i], fe_dof_name(c));
    }
    dep[i] |= mask;
    return FX_OK;
}

fx_code fe__mpc_activate(const fe_model *m, unsigned *active, unsigned *dep, fx_ctx *ctx)
{
    const unsigned all = dim_mask(m->dim), tr = trans_mask(m->dim);
    fx_code rc;
    /* Reference and independent nodes first: their DOFs must exist before
     * the dependent masks are taken from what is active. */
    for (size_t k = 0; k < m->nrbe2; k++) {
        long I = cpl_node(m, m->rbe2[k].node, "RBE2", m->rbe2[k].node, ctx);
        if (I < 0) return fx_ctx_code(ctx);
        active[I] |= all;
    }
    for (size_t k = 0; k < m->nrbe3; k++) {
        const fe__coupling *c = &m->rbe3[k];
        long R = cpl_node(m, c->node, "RBE3", c->node, ctx);
        if (R < 0) return fx_ctx_code(ctx);
        if (!(c->mask & all))
            return FX_FAIL(ctx, FX_EINVAL, "RBE3 at node %ld: none of its components "
                           "exists in a %s model", c->node, m->dim == 2 ? "planar" : "spatial");
        active[R] |= c->mask & all;
        double W = 0;
        for (size_t q = 0; q < c->n; q++) {
            const long id = m->cpl_nodes[c->first + q];
            long i = cpl_node(m, id, "RBE3", c->node, ctx);
            if (i < 0) return fx_ctx_code(ctx);
            if ((active[i] & tr) != tr)
                return FX_FAIL(ctx, FX_EINVAL, "RBE3 at node %ld: independent node %ld has "
                               "no translations (no element uses it)", c->node, id);
            if (i == R)
                return FX_FAIL(ctx, FX_EINVAL, "RBE3 at node %ld: the reference node is "
                               "also one of its independent nodes", c->node);
            W += m->cpl_weights[c->first + q];
        }
        if (!(W > 0))
            return FX_FAIL(ctx, FX_EINVAL, "RBE3 at node %ld: the weights sum to %g",
                           c->node, W);
    }
    for (size_t k = 0; k < m->nrbe2; k++) {
        const fe__coupling *c = &m->rbe2[k];
        const long I = fe_model_node_index(m, c->node);
        for (size_t q = 0; q < c->n; q++) {
            const long id = m->cpl_nodes[c->first + q];
            long d = cpl_node(m, id, "RBE2", c->node, ctx);
            if (d < 0) return fx_ctx_code(ctx);
            if (d == I)
                return FX_FAIL(ctx, FX_EINVAL, "RBE2 at node %ld: the independent node is "
                               "also one of its dependent nodes", c->node);
            if ((rc = mark_dep(dep, d, c->mask & active[d] & all, m, "RBE2", c->node, ctx)))
                return rc;
        }
    }
    for (size_t k = 0; k < m->nrbe3; k++) {
        const fe__coupling *c = &m->rbe3[k];
        const long R = fe_model_node_index(m, c->node);
        if ((rc = mark_dep(dep, R, c->mask & all, m, "RBE3", c->node, ctx))) return rc;
    }
    return FX_OK;
}

/* ---- the transformation ------------------------------------------------- */
typedef struct mpc_build {
    const fe_model *m;
    const fe__dofmap *map;
    fx_coo *ti, *ta;
} mpc_build;

/* Row of a dependent DOF (node i, component c): its intermediate and all
 * indices. */
static void dof_rows(const fe__dofmap *map, long i, int c, fx_idx *ri, fx_idx *ra)
{
    *ra = map->first_all[i] + fe__rank(map->active[i], c);
    *ri = map->first_int[i] + fe__rank(map->active[i] & ~map->fixed[i], c);
}

/* Adds coef * (node j, component c) to the dependent rows. */
static fx_code add_term(mpc_build *b, fx_idx ri, fx_idx ra, long j, int c, double coef,
                        const char *what, long at, fx_ctx *ctx)
{
    const fe__dofmap *map = b->map;
    const unsigned bit = FE_DOF_BIT(c);
    if (coef == 0 || (map->fixed[j] & bit)) return FX_OK;   /* fixed: contributes 0 */
    if (map->dep[j] & bit)
        return FX_FAIL(ctx, FX_EINVAL, "%s at node %ld depends on node %ld %s, which is "
                       "itself dependent in another coupling (chained couplings are not "
                       "supported)", what, at, b->m->node_id[j], fe_dof_name(c));
    const fx_idx col = map->first_ind[j] +
                       fe__rank(map->active[j] & ~map->fixed[j] & ~map->dep[j], c);
    fx_code rc = fx_coo_add(b->ti, ri, col, coef, ctx);
    return rc ? rc : fx_coo_add(b->ta, ra, col, coef, ctx);
}

static fx_code rbe2_rows(mpc_build *b, const fe__coupling *cp, fx_ctx *ctx)
{
    const fe_model *m = b->m;
    const fe__dofmap *map = b->map;
    const long I = fe_model_node_index(m, cp->node);
    const double *xI = m->xyz + 3 * I;
    fx_code rc = FX_OK;
    for (size_t q = 0; q < cp->n && !rc; q++) {
        const long d = fe_model_node_index(m, m->cpl_nodes[cp->first + q]);
        const double *xd = m->xyz + 3 * d;
        const double r[3] = {xd[0] - xI[0], xd[1] - xI[1], m->dim == 3 ? xd[2] - xI[2] : 0};
        const unsigned mask = cp->mask & map->active[d] & dim_mask(m->dim);
        for (int c = 1; c <= 6 && !rc; c++) {
            if (!(mask & FE_DOF_BIT(c)) || (map->fixed[d] & FE_DOF_BIT(c))) continue;
            fx_idx ri, ra;
            dof_rows(map, d, c, &ri, &ra);
            /* theta x r: x = th_y r_z - th_z r_y, y = th_z r_x - th_x r_z,
             * z = th_x r_y - th_y r_x */
            static const int ta[3] = {FE_RY, FE_RZ, FE_RX}, tb[3] = {FE_RZ, FE_RX, FE_RY};
            static const int ra_[3] = {2, 0, 1}, rb_[3] = {1, 2, 0};
            if ((rc = add_term(b, ri, ra, I, c, 1.0, "RBE2", cp->node, ctx))) break;
            if (c > 3) continue;
            const int k = c - 1;
            if (m->dim == 3 || ta[k] == FE_RZ)
                rc = add_term(b, ri, ra, I, ta[k], r[ra_[k]], "RBE2", cp->node, ctx);
            if (!rc && (m->dim == 3 || tb[k] == FE_RZ))
                rc = add_term(b, ri, ra, I, tb[k], -r[rb_[k]], "RBE2", cp->node, ctx);
        }
    }
    return rc;
}

/* Inverse of a symmetric 3 x 3 matrix; returns 0 if (nearly) singular. */
static int inv3(const double A[9], double B[9])
{
    B[0] = A[4] * A[8] - A[5] * A[7];
    B[1] = A[2] * A[7] - A[1] * A[8];
    B[2] = A[1] * A[5] - A[2] * A[4];
    B[3] = A[5] * A[6] - A[3] * A[8];
    B[4] = A[0] * A[8] - A[2] * A[6];
    B[5] = A[2] * A[3] - A[0] * A[5];
    B[6] = A[3] * A[7] - A[4] * A[6];
    B[7] = A[1] * A[6] - A[0] * A[7];
    B[8] = A[0] * A[4] - A[1] * A[3];
    const double det = A[0] * B[0] + A[1] * B[3] + A[2] * B[6];
    const double tr = A[0] + A[4] + A[8];
    if (!(fabs(det) > 1e-12 * tr * tr * tr)) return 0;
    for (int k = 0; k < 9; k++) B[k] /= det;
    return 1;
}

static fx_code rbe3_rows(mpc_build *b, const fe__coupling *cp, fx_ctx *ctx)
{
    const fe_model *m = b->m;
    const fe__dofmap *map = b->map;
    const int dim = m->dim;
    const long R = fe_model_node_index(m, cp->node);
    const double *w = m->cpl_weights + cp->first;
    const long *ids = m->cpl_nodes + cp->first;
    double W = 0, xc[3] = {0}, size = 0;
    for (size_t q = 0; q < cp->n; q++) {
        const double *x = m->xyz + 3 * fe_model_node_index(m, ids[q]);
        W += w[q];
        for (int k = 0; k < dim; k++) xc[k] += w[q] * x[k];
    }
    for (int k = 0; k < dim; k++) xc[k] /= W;
    double A[9] = {0};
    for (size_t q = 0; q < cp->n; q++) {
        const double *x = m->xyz + 3 * fe_model_node_index(m, ids[q]);
        double r[3] = {0}, rr = 0;
        for (int k = 0; k < dim; k++) {
            r[k] = x[k] - xc[k];
            rr += r[k] * r[k];
        }
        size = fmax(size, sqrt(rr));
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) A[i + 3 * j] += w[q] * ((i == j) * rr - r[i] * r[j]);
    }
    const double *xR = m->xyz + 3 * R;
    double d[3] = {0}, dn = 0;
    for (int k = 0; k < dim; k++) {
        d[k] = xR[k] - xc[k];
        dn += d[k] * d[k];
    }
    const unsigned mask = cp->mask & dim_mask(dim) & ~map->fixed[R];
    const int need_rot = (mask & ~FE_DOFS_TRANS) || sqrt(dn) > 1e-12 * size;
    double Ai[9] = {0};
    if (need_rot) {
        if (dim == 3 && !inv3(A, Ai))
            return FX_FAIL(ctx, FX_EINVAL, "RBE3 at node %ld: its independent nodes are "
                           "collinear, so the rotation of the fit is undefined", cp->node);
        if (dim == 2) {
            if (!(A[8] > 0))
                return FX_FAIL(ctx, FX_EINVAL, "RBE3 at node %ld: its independent nodes "
                               "coincide, so the rotation of the fit is undefined", cp->node);
            Ai[8] = 1 / A[8];
        }
    }
    fx_code rc = FX_OK;
    for (size_t q = 0; q < cp->n && !rc; q++) {
        const long j = fe_model_node_index(m, ids[q]);
        const double *x = m->xyz + 3 * j;
        double r[3] = {0};
        for (int k = 0; k < dim; k++) r[k] = x[k] - xc[k];
        /* dtheta/du_j = w_j Ai [r]x ; du_R/du_j = w_j / W I - [d]x dtheta/du_j */
        const double rx[9] = {0, r[2], -r[1], -r[2], 0, r[0], r[1], -r[0], 0};  /* col-major */
        const double dx[9] = {0, d[2], -d[1], -d[2], 0, d[0], d[1], -d[0], 0};
        double Th[9] = {0}, U[9];
        for (int c = 0; c < 3; c++)
            for (int i = 0; i < 3; i++)
                for (int k = 0; k < 3; k++) Th[i + 3 * c] += w[q] * Ai[i + 3 * k] * rx[k + 3 * c];
        for (int c = 0; c < 3; c++)
            for (int i = 0; i < 3; i++) {
                double s = (i == c) * w[q] / W;
                for (int k = 0; k < 3; k++) s -= dx[i + 3 * k] * Th[k + 3 * c];
                U[i + 3 * c] = s;
            }
        for (int cR = 1; cR <= 6 && !rc; cR++) {
            if (!(mask & FE_DOF_BIT(cR))) continue;
            fx_idx ri, ra;
            dof_rows(map, R, cR, &ri, &ra);
            for (int cj = 1; cj <= dim && !rc; cj++) {
                const double coef = cR <= 3 ? U[(cR - 1) + 3 * (cj - 1)]
                                            : Th[(cR - 4) + 3 * (cj - 1)];
                rc = add_term(b, ri, ra, j, cj, coef, "RBE3", cp->node, ctx);
            }
        }
    }
    return rc;
}

fx_code fe__mpc_transform(const fe_model *m, const fe__dofmap *map, cholmod_sparse **Tint,
                          cholmod_sparse **Tall, fx_ctx *ctx)
{
    mpc_build b = {m, map, NULL, NULL};
    fx_code rc;
    if ((rc = fx_coo_create(&b.ti, (fx_idx)map->nint, (fx_idx)map->n, 0, map->nint, ctx)) ||
        (rc = fx_coo_create(&b.ta, (fx_idx)map->nall, (fx_idx)map->n, 0, map->nint, ctx)))
        goto done;
    for (size_t i = 0; i < map->nn && !rc; i++) {
        const unsigned ind = map->active[i] & ~map->fixed[i] & ~map->dep[i];
        for (int c = 1; c <= 6 && !rc; c++) {
            if (!(ind & FE_DOF_BIT(c))) continue;
            fx_idx ri, ra;
            dof_rows(map, (long)i, c, &ri, &ra);
            const fx_idx col = map->first_ind[i] + fe__rank(ind, c);
            if (!(rc = fx_coo_add(b.ti, ri, col, 1.0, ctx)))
                rc = fx_coo_add(b.ta, ra, col, 1.0, ctx);
        }
    }
    for (size_t k = 0; k < m->nrbe2 && !rc; k++) rc = rbe2_rows(&b, &m->rbe2[k], ctx);
    for (size_t k = 0; k < m->nrbe3 && !rc; k++) rc = rbe3_rows(&b, &m->rbe3[k], ctx);
    if (!rc && !(rc = fx_coo_to_sparse(b.ti, Tint, ctx)) &&
        (rc = fx_coo_to_sparse(b.ta, Tall, ctx)))
        fx_sparse_free(Tint, ctx);
done:
    fx_coo_destroy(&b.ti);
    fx_coo_destroy(&b.ta);
    return rc;
}
