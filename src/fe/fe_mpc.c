/* RBE2 and RBE3 couplings and linear equations, eliminated by a sparse map
 * u_all = T u.
 *
 * Equation: sum c_k u_k = 0 makes its first DOF dependent, u_0 = -sum_k>0
 * c_k / c_0 u_k.
 *
 * RBE2: each coupled component of a dependent node d follows the
 * independent node I rigidly: u_d = u_I + theta_I x (x_d - x_I),
 * theta_d = theta_I.  I gets all the model's components (3 planar, 6
 * spatial), whatever its mesh has.
 *
 * RBE3: the reference node R moves with the weighted least-squares rigid
 * fit of the ring nodes' translations: with weights w_i, centroid
 * x_c = sum w_i x_i / W, r_i = x_i - x_c and A = sum w_i (|r_i|^2 I - r_i
 * r_i'), the fit is a = sum w_i u_i / W, theta = A^-1 sum w_i r_i x u_i, and
 * u_R = a + theta x (x_R - x_c), theta_R = theta: a linear constraint
 * u_R = A_R u_ring on R's components in ref_mask.  Rigid motions of the
 * ring are reproduced exactly.  R's DOFs stay independent (equations: an
 * RBE3 joint node can be loaded, fixed or be a Craig-Bampton interface) and
 * as many ring translations as R has constrained components become
 * dependent (Nastran's UM set on the ring): the constraints C u = 0 of a
 * group of RBE3s that share nodes are stacked, their dependent DOFs m are
 * chosen by QR with column pivoting of C over the ring translations (not
 * fixed, not a reference or RBE2 independent node), and u_m = -C_m^-1 C_o
 * u_o.  The rows of T for m are dense over the ring, so K = T' K T couples
 * the ring's DOFs with each other; every other row is the identity.  A
 * coupling may not depend on another coupling's dependent DOFs (no chains). */
#include <lapacke.h>
#undef I   /* complex.h, from lapacke.h: this file names nodes I */
#include <math.h>
#include <stdlib.h>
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
    /* Equations tie DOFs that elements have: a term on a DOF nothing else
     * uses would add a DOF with neither stiffness nor mass. */
    for (size_t k = 0; k < m->neq; k++) {
        const size_t f = m->eq[k].first;
        const long at = m->eqterm[f].node;
        for (size_t q = 0; q < m->eq[k].n; q++) {
            const long id = m->eqterm[f + q].node;
            const int c = m->eqterm[f + q].comp;
            const long i = cpl_node(m, id, "equation", at, ctx);
            if (i < 0) return fx_ctx_code(ctx);
            if (!(active[i] & all & FE_DOF_BIT(c)))
                return FX_FAIL(ctx, FX_EINVAL, "equation at node %ld: node %ld %s is not "
                               "a DOF of the model (no element, spring or mass uses it)",
                               at, id, fe_dof_name(c));
        }
        const long d = fe_model_node_index(m, at);
        if ((rc = mark_dep(dep, d, FE_DOF_BIT(m->eqterm[f].comp), m, "equation", at, ctx)))
            return rc;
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

/* u_0 = -sum_k>0 c_k / c_0 u_k (u_0 is never fixed: refused at assembly). */
static fx_code equation_rows(mpc_build *b, size_t k, fx_ctx *ctx)
{
    const fe_model *m = b->m;
    const size_t f = m->eq[k].first;
    const long at = m->eqterm[f].node, d = fe_model_node_index(m, at);
    fx_idx ri, ra;
    dof_rows(b->map, d, m->eqterm[f].comp, &ri, &ra);
    fx_code rc = FX_OK;
    for (size_t q = 1; q < m->eq[k].n && !rc; q++)
        rc = add_term(b, ri, ra, fe_model_node_index(m, m->eqterm[f + q].node),
                      m->eqterm[f + q].comp, -m->eqterm[f + q].coef / m->eqterm[f].coef,
                      "equation", at, ctx);
    return rc;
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
    const double det = fe__adj3(A, B);
    const double tr = A[0] + A[4] + A[8];
    if (!(fabs(det) > 1e-12 * tr * tr * tr)) return 0;
    for (int k = 0; k < 9; k++) B[k] /= det;
    return 1;
}

/* The fit of one RBE3: coef[(cR - 1) + 6 (cj - 1) + 18 q] = du_R(cR) /
 * du_q(cj) for its ring node q and translation cj = 1..dim, cR = 1..6;
 * *size is the ring's radius about its weighted centroid. */
static fx_code rbe3_fit(const fe_model *m, const fe__coupling *cp, double *coef, double *size,
                        fx_ctx *ctx)
{
    const int dim = m->dim;
    const double *w = m->cpl_weights + cp->first;
    const long *ids = m->cpl_nodes + cp->first;
    double W = 0, xc[3] = {0};
    *size = 0;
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
        *size = fmax(*size, sqrt(rr));
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) A[i + 3 * j] += w[q] * ((i == j) * rr - r[i] * r[j]);
    }
    const double *xR = m->xyz + 3 * fe_model_node_index(m, cp->node);
    double d[3] = {0}, dn = 0;
    for (int k = 0; k < dim; k++) {
        d[k] = xR[k] - xc[k];
        dn += d[k] * d[k];
    }
    const unsigned mask = cp->mask & dim_mask(dim);
    const int need_rot = (mask & ~FE_DOFS_TRANS) || sqrt(dn) > 1e-12 * *size;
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
    for (size_t q = 0; q < cp->n; q++) {
        const double *x = m->xyz + 3 * fe_model_node_index(m, ids[q]);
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
        for (int cj = 1; cj <= 3; cj++)
            for (int cR = 1; cR <= 6; cR++)
                coef[(cR - 1) + 6 * (cj - 1) + 18 * q] =
                    cR <= 3 ? U[(cR - 1) + 3 * (cj - 1)] : Th[(cR - 4) + 3 * (cj - 1)];
    }
    return FX_OK;
}

/* ---- RBE3 groups ---------------------------------------------------------
 * RBE3s that share a node (reference or ring) are solved together.  The
 * group's constraints C u = 0, one row per constrained reference component
 * (the fit minus u_R), over columns that are the free (not fixed) reference
 * components and ring translations. */
enum { ROLE_REF = 1, ROLE_RBE2 = 2 };

typedef struct rbe3_group {
    size_t nrow, ncol;
    long *cnode;             /* column: node index                          */
    int *ccomp;              /* and component                               */
    unsigned char *cand;     /* may become dependent                        */
    double *C;               /* nrow x ncol, column-major                   */
    double *scale;           /* per row: the pivot choice's row scaling     */
    long first;              /* reference node id of the group's first RBE3 */
} rbe3_group;

static void group_free(rbe3_group *g)
{
    free(g->cnode);
    free(g->ccomp);
    free(g->cand);
    free(g->C);
    free(g->scale);
    memset(g, 0, sizeof *g);
}

/* Column of (node i, component c), created on first use; -1 when fixed. */
static long group_col(rbe3_group *g, long *colmap, const unsigned *fixed,
                      const unsigned char *role, long i, int c)
{
    if (fixed[i] & FE_DOF_BIT(c)) return -1;
    long *slot = colmap + 6 * i + (c - 1);
    if (*slot < 0) {
        *slot = (long)g->ncol;
        g->cnode[g->ncol] = i;
        g->ccomp[g->ncol] = c;
        g->cand[g->ncol] = role[i] & ROLE_RBE2 ? 0 : role[i] & ROLE_REF ? 2 : c <= 3;
        g->ncol++;
    }
    return *slot;
}

static fx_code group_build(const fe_model *m, const unsigned *fixed, const unsigned char *role,
                           const size_t *mem, size_t nmem, long *colmap, rbe3_group *g,
                           fx_ctx *ctx)
{
    const unsigned all = dim_mask(m->dim);
    size_t nrow = 0, cmax = 0, nring = 0;
    for (size_t k = 0; k < nmem; k++) {
        const fe__coupling *cp = &m->rbe3[mem[k]];
        nrow += (size_t)fe__mask_count(cp->mask & all);
        cmax += 6 + 3 * cp->n;
        if (cp->n > nring) nring = cp->n;
    }
    g->first = m->rbe3[mem[0]].node;
    g->nrow = nrow;
    g->cnode = fx_malloc(ctx, cmax, sizeof *g->cnode);
    g->ccomp = fx_malloc(ctx, cmax, sizeof *g->ccomp);
    g->cand = fx_malloc(ctx, cmax, sizeof *g->cand);
    g->C = fx_calloc(ctx, nrow * cmax, sizeof *g->C);
    g->scale = fx_malloc(ctx, nrow, sizeof *g->scale);
    double *coef = fx_malloc(ctx, 18 * nring, sizeof *coef);
    fx_code rc = fx_ctx_code(ctx);
    size_t r0 = 0;
    for (size_t k = 0; k < nmem && !rc; k++) {
        const fe__coupling *cp = &m->rbe3[mem[k]];
        const long R = fe_model_node_index(m, cp->node);
        double size = 0;
        if ((rc = rbe3_fit(m, cp, coef, &size, ctx))) break;
        size_t r = r0;
        for (int cR = 1; cR <= 6; cR++) {
            if (!(cp->mask & all & FE_DOF_BIT(cR))) continue;
            g->scale[r] = cR <= 3 || size == 0 ? 1 : size;
            const long cr = group_col(g, colmap, fixed, role, R, cR);
            if (cr >= 0) g->C[r + nrow * (size_t)cr] -= 1;
            for (size_t q = 0; q < cp->n; q++) {
                const long j = fe_model_node_index(m, m->cpl_nodes[cp->first + q]);
                for (int cj = 1; cj <= m->dim; cj++) {
                    const long col = group_col(g, colmap, fixed, role, j, cj);
                    if (col >= 0) g->C[r + nrow * (size_t)col] += coef[(cR - 1) + 6 * (cj - 1) + 18 * q];
                }
            }
            r++;
        }
        r0 = r;
    }
    for (size_t c = 0; c < g->ncol; c++) colmap[6 * g->cnode[c] + g->ccomp[c] - 1] = -1;
    free(coef);
    return rc;
}

/* QR with column pivoting of the nrow x nc matrix A (overwritten): the
 * numerical rank (pivots above 1e-8 of the largest, or of ref when ref > 0)
 * and the pivot order in jpvt (0-based); Q's first rank columns in Q when
 * Q is not NULL (nrow x nrow workspace). */
static fx_code qrcp(size_t nrow, size_t nc, double *A, double ref, lapack_int *jpvt,
                    double *tau, double *Q, size_t *rank, fx_ctx *ctx)
{
    *rank = 0;
    if (nc == 0) return FX_OK;
    for (size_t c = 0; c < nc; c++) jpvt[c] = 0;
    lapack_int info = LAPACKE_dgeqp3(LAPACK_COL_MAJOR, (lapack_int)nrow, (lapack_int)nc, A,
                                     (lapack_int)nrow, jpvt, tau);
    if (info != 0) return FX_FAIL(ctx, FX_EEXTERN, "RBE3: dgeqp3 failed (%d)", (int)info);
    const size_t kmax = nrow < nc ? nrow : nc;
    const double tol = 1e-8 * (ref > 0 ? ref : fabs(A[0]));
    while (*rank < kmax && fabs(A[*rank + nrow * *rank]) > tol) (*rank)++;
    for (size_t c = 0; c < nc; c++) jpvt[c]--;
    if (Q && *rank) {
        for (size_t k = 0; k < *rank; k++)
            memcpy(Q + nrow * k, A + nrow * k, nrow * sizeof *Q);
        info = LAPACKE_dorgqr(LAPACK_COL_MAJOR, (lapack_int)nrow, (lapack_int)*rank,
                              (lapack_int)*rank, Q, (lapack_int)nrow, tau);
        if (info != 0) return FX_FAIL(ctx, FX_EEXTERN, "RBE3: dorgqr failed (%d)", (int)info);
    }
    return FX_OK;
}

/* Chooses the group's dependent DOFs and marks them: ring translations
 * first (QR with column pivoting, rows scaled to lengths), and reference
 * components only for the constraints the ring cannot take (two RBE3s fit
 * to the same ring: one reference then follows the other). */
static fx_code group_choose(const fe_model *m, const rbe3_group *g, unsigned *dep, fx_ctx *ctx)
{
    const size_t nrow = g->nrow, ncol = g->ncol;
    for (size_t c = 0; c < ncol; c++)
        if (dep[g->cnode[c]] & FE_DOF_BIT(g->ccomp[c]))
            return FX_FAIL(ctx, FX_EINVAL, "RBE3 at node %ld depends on node %ld %s, which is "
                           "itself dependent in another coupling (chained couplings are not "
                           "supported)", g->first, m->node_id[g->cnode[c]],
                           fe_dof_name(g->ccomp[c]));
    double *A = fx_malloc(ctx, nrow * ncol, sizeof *A), *tau = fx_malloc(ctx, nrow, sizeof *tau);
    double *Q = fx_malloc(ctx, nrow * nrow, sizeof *Q);
    size_t *idx = fx_malloc(ctx, ncol, sizeof *idx);
    lapack_int *jpvt = fx_malloc(ctx, ncol, sizeof *jpvt);
    fx_code rc = fx_ctx_code(ctx);
    if (rc) goto done;
    double amax = 0;
    for (size_t k = 0; k < nrow * ncol; k++) amax = fmax(amax, fabs(g->C[k]));
    size_t nsel = 0;
    for (int stage = 1; stage <= 2 && nsel < nrow; stage++) {
        size_t q = 0;
        for (size_t c = 0; c < ncol; c++) {
            if (g->cand[c] != stage) continue;
            idx[q] = c;
            for (size_t r = 0; r < nrow; r++)
                A[r + nrow * q] = g->scale[r] * g->C[r + nrow * c];
            q++;
        }
        if (stage == 2 && q) {
            /* the reference columns less their part in the chosen span */
            for (size_t c = 0; c < q; c++)
                for (size_t k = 0; k < nsel; k++) {
                    double d = 0;
                    for (size_t r = 0; r < nrow; r++) d += Q[r + nrow * k] * A[r + nrow * c];
                    for (size_t r = 0; r < nrow; r++) A[r + nrow * c] -= d * Q[r + nrow * k];
                }
        }
        size_t rank = 0;
        if ((rc = qrcp(nrow, q, A, stage == 2 ? amax : 0, jpvt, tau, stage == 1 ? Q : NULL,
                       &rank, ctx)))
            goto done;
        if (nsel + rank > nrow) rank = nrow - nsel;
        for (size_t k = 0; k < rank; k++) {
            const size_t c = idx[jpvt[k]];
            dep[g->cnode[c]] |= FE_DOF_BIT(g->ccomp[c]);
        }
        nsel += rank;
    }
    if (nsel < nrow)
        rc = FX_FAIL(ctx, FX_EINVAL, "RBE3 at node %ld: its weighted-average constraints "
                     "have rank %zu of %zu over the free ring translations and reference "
                     "DOFs, so the reference motion is not determined by the ring (too few, "
                     "fixed or collinear ring nodes)", g->first, nsel, nrow);
done:
    free(A);
    free(tau);
    free(Q);
    free(idx);
    free(jpvt);
    return rc;
}

/* Rows of T for the group's dependent DOFs: u_m = -C_m^-1 C_o u_o. */
static fx_code group_rows(mpc_build *b, const fe__dofmap *map, const rbe3_group *g,
                          fx_ctx *ctx)
{
    const size_t nrow = g->nrow, ncol = g->ncol;
    size_t *mcol = fx_malloc(ctx, nrow, sizeof *mcol);
    double *Cm = fx_malloc(ctx, nrow * nrow, sizeof *Cm);
    double *X = fx_malloc(ctx, nrow * ncol, sizeof *X);
    unsigned char *ism = fx_calloc(ctx, ncol, 1);
    lapack_int *piv = fx_malloc(ctx, nrow, sizeof *piv);
    fx_code rc = fx_ctx_code(ctx);
    if (rc) goto done;
    size_t nm = 0;
    for (size_t c = 0; c < ncol; c++)
        if (g->cand[c] && (map->dep[g->cnode[c]] & FE_DOF_BIT(g->ccomp[c]))) {
            if (nm < nrow) mcol[nm] = c;
            nm++;
            ism[c] = 1;
        }
    if (nm != nrow) {
        rc = FX_FAIL(ctx, FX_EINVAL, "RBE3 at node %ld: %zu dependent ring DOFs for %zu "
                     "constraints", g->first, nm, nrow);
        goto done;
    }
    for (size_t k = 0; k < nrow; k++)
        memcpy(Cm + nrow * k, g->C + nrow * mcol[k], nrow * sizeof *Cm);
    memcpy(X, g->C, nrow * ncol * sizeof *X);
    lapack_int info = LAPACKE_dgesv(LAPACK_COL_MAJOR, (lapack_int)nrow, (lapack_int)ncol, Cm,
                                    (lapack_int)nrow, piv, X, (lapack_int)nrow);
    if (info != 0) {
        rc = FX_FAIL(ctx, FX_ESINGULAR, "RBE3 at node %ld: singular dependent block (%d)",
                     g->first, (int)info);
        goto done;
    }
    for (size_t k = 0; k < nrow && !rc; k++) {
        fx_idx ri, ra;
        dof_rows(map, g->cnode[mcol[k]], g->ccomp[mcol[k]], &ri, &ra);
        for (size_t c = 0; c < ncol && !rc; c++)
            if (!ism[c])
                rc = add_term(b, ri, ra, g->cnode[c], g->ccomp[c], -X[k + nrow * c], "RBE3",
                              g->first, ctx);
    }
done:
    free(mcol);
    free(Cm);
    free(X);
    free(ism);
    free(piv);
    return rc;
}

static size_t uf_find(size_t *p, size_t k)
{
    while (p[k] != k) k = p[k] = p[p[k]];
    return k;
}

/* Every RBE3 group: chooses its dependent DOFs into dep (b NULL), or adds
 * its rows to T (b given; map's dep holds the choice). */
static fx_code rbe3_groups(const fe_model *m, const unsigned *fixed, unsigned *dep,
                           mpc_build *b, const fe__dofmap *map, fx_ctx *ctx)
{
    const size_t nn = m->nnodes, n3 = m->nrbe3;
    long *owner = fx_malloc(ctx, nn + 1, sizeof *owner);
    long *colmap = fx_malloc(ctx, 6 * nn + 1, sizeof *colmap);
    unsigned char *role = fx_calloc(ctx, nn + 1, 1);
    size_t *par = fx_malloc(ctx, n3, sizeof *par), *mem = fx_malloc(ctx, n3, sizeof *mem);
    fx_code rc = fx_ctx_code(ctx);
    if (rc) goto done;
    for (size_t i = 0; i < nn; i++) owner[i] = -1;
    for (size_t i = 0; i < 6 * nn; i++) colmap[i] = -1;
    for (size_t k = 0; k < m->nrbe2; k++) role[fe_model_node_index(m, m->rbe2[k].node)] |= ROLE_RBE2;
    for (size_t k = 0; k < n3; k++) {
        par[k] = k;
        role[fe_model_node_index(m, m->rbe3[k].node)] |= ROLE_REF;
    }
    for (size_t k = 0; k < n3; k++) {
        const fe__coupling *cp = &m->rbe3[k];
        for (size_t q = 0; q <= cp->n; q++) {
            const long i = fe_model_node_index(m, q ? m->cpl_nodes[cp->first + q - 1] : cp->node);
            if (owner[i] < 0) {
                owner[i] = (long)k;
                continue;
            }
            const size_t a = uf_find(par, k), c = uf_find(par, (size_t)owner[i]);
            if (a != c) par[a < c ? c : a] = a < c ? a : c;
        }
    }
    for (size_t root = 0; root < n3 && !rc; root++) {
        if (uf_find(par, root) != root) continue;
        size_t nmem = 0;
        for (size_t k = root; k < n3; k++)
            if (uf_find(par, k) == root) mem[nmem++] = k;
        rbe3_group g = {0};
        if (!(rc = group_build(m, fixed, role, mem, nmem, colmap, &g, ctx)))
            rc = b ? group_rows(b, map, &g, ctx) : group_choose(m, &g, dep, ctx);
        group_free(&g);
    }
done:
    free(owner);
    free(colmap);
    free(role);
    free(par);
    free(mem);
    return rc;
}

fx_code fe__mpc_rbe3_dependent(const fe_model *m, const unsigned *fixed, unsigned *dep,
                               fx_ctx *ctx)
{
    return m->nrbe3 ? rbe3_groups(m, fixed, dep, NULL, NULL, ctx) : FX_OK;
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
    for (size_t k = 0; k < m->neq && !rc; k++) rc = equation_rows(&b, k, ctx);
    if (!rc && m->nrbe3) rc = rbe3_groups(m, map->fixed, NULL, &b, map, ctx);
    if (!rc && !(rc = fx_coo_to_sparse(b.ti, Tint, ctx)) &&
        (rc = fx_coo_to_sparse(b.ta, Tall, ctx)))
        fx_sparse_free(Tint, ctx);
done:
    fx_coo_destroy(&b.ti);
    fx_coo_destroy(&b.ta);
    return rc;
}

/* C = A(I, I) + Y in one pass, both sorted (Y: few entries, may be NULL);
 * cholmod_l_add would sort its result by two transposes of the whole
 * matrix.  A(I, I) keeps A's storage (stype); col_of_row maps A's rows. */
static fx_code add_identity_block(const cholmod_sparse *A, const fx_idx *I, fx_idx nI,
                                  const fx_idx *col_of_row, const cholmod_sparse *Y,
                                  cholmod_sparse **C, fx_ctx *ctx)
{
    const fx_idx *Ap = A->p, *Ai = A->i, *Yp = Y ? Y->p : NULL, *Yi = Y ? Y->i : NULL;
    const double *Ax = A->x, *Yx = Y ? Y->x : NULL;
    const int sym = A->stype > 0;
    if (!A->sorted || (Y && !Y->sorted) || !A->packed)
        return FX_FAIL(ctx, FX_EINVAL, "T' A T: the matrices must be sorted and packed");
    for (int pass = 0; pass < 2; pass++) {
        fx_idx *Cp = pass ? (*C)->p : NULL, *Ci = pass ? (*C)->i : NULL;
        double *Cx = pass ? (*C)->x : NULL;
        size_t q = 0;
        for (fx_idx k = 0; k < nI; k++) {
            const fx_idx j = I[k];
            if (pass) Cp[k] = (fx_idx)q;
            fx_idx p = Ap[j], y = Y ? Yp[k] : 0;
            const fx_idx pe = Ap[j + 1], ye = Y ? Yp[k + 1] : 0;
            for (;;) {
                while (p < pe && (col_of_row[Ai[p]] < 0 || (sym && Ai[p] > j))) p++;
                const fx_idx ra = p < pe ? col_of_row[Ai[p]] : -1;
                const fx_idx ry = y < ye ? Yi[y] : -1;
                if (ra < 0 && ry < 0) break;
                const fx_idx r = ra < 0 ? ry : ry < 0 ? ra : ra < ry ? ra : ry;
                double v = 0;
                if (r == ra) v += Ax[p++];
                if (r == ry) v += Yx[y++];
                if (pass) Ci[q] = r, Cx[q] = v;
                q++;
            }
        }
        if (pass) {
            Cp[nI] = (fx_idx)q;
        } else if (!(*C = cholmod_l_allocate_sparse((size_t)nI, (size_t)nI, q, 1, 1, A->stype,
                                                     CHOLMOD_REAL, fx_cholmod(ctx)))) {
            return fx_cholmod_fail(ctx, "T' A T");
        }
    }
    return FX_OK;
}

/* With T = P + D (P the identity rows I, D the other rows d),
 *   T' A T = A_II + A_Id D_d + D_d' A_dI + D_d' A_dd D_d,
 * where only A_II is large, and it is a plain extraction: two general sparse
 * products over the whole matrix cost seconds at 1M DOFs, this a fraction. */
fx_code fe__congruence(const cholmod_sparse *A, const cholmod_sparse *T,
                       const fx_idx *col_of_row, cholmod_sparse **C, fx_ctx *ctx)
{
    cholmod_common *cc = fx_cholmod(ctx);
    const size_t nr = T->nrow, nc = T->ncol;
    const int sym = A->stype > 0;
    fx_idx *I = fx_malloc(ctx, nc + 1, sizeof *I), *d = fx_malloc(ctx, nr + 1, sizeof *d);
    fx_idx *dpos = fx_malloc(ctx, nr + 1, sizeof *dpos);
    cholmod_sparse *AId = NULL, *AdI = NULL, *Add = NULL, *Dd = NULL,
                   *Ddt = NULL, *X = NULL, *X2 = NULL, *G = NULL, *H = NULL, *Y1 = NULL,
                   *Y = NULL, *Yu = NULL;
    fx_coo *t = NULL;
    fx_code rc = fx_ctx_code(ctx);
    if (rc) goto done;
    /* d: the rows that carry something besides an identity (fixed rows are
     * empty and drop out). */
    const fx_idx *Tp = T->p, *Ti = T->i;
    const double *Tx = T->x;
    for (size_t r = 0; r < nr; r++) dpos[r] = 0;
    for (size_t q = 0; q < (size_t)Tp[nc]; q++) dpos[Ti[q]] = 1;
    fx_idx nI = 0, nd = 0;
    for (size_t r = 0; r < nr; r++) {
        if (col_of_row[r] >= 0) {
            if (col_of_row[r] != nI) {
                rc = FX_FAIL(ctx, FX_EINVAL, "T' A T: identity row %zu is column %lld, "
                             "expected %lld", r, (long long)col_of_row[r], (long long)nI);
                goto done;
            }
            I[nI++] = (fx_idx)r;
            dpos[r] = -1;
        } else if (dpos[r]) {
            dpos[r] = nd;
            d[nd++] = (fx_idx)r;
        } else {
            dpos[r] = -1;
        }
    }
    if ((size_t)nI != nc) {
        rc = FX_FAIL(ctx, FX_EINVAL, "T' A T: %lld identity rows for %zu columns",
                     (long long)nI, nc);
        goto done;
    }
    if (nd == 0) {
        rc = add_identity_block(A, I, nI, col_of_row, NULL, C, ctx);
        goto done;
    }
    if ((rc = fx_coo_create(&t, nd, (fx_idx)nc, 0, 0, ctx))) goto done;
    for (size_t c = 0; c < nc && !rc; c++)
        for (fx_idx q = Tp[c]; q < Tp[c + 1] && !rc; q++)
            if (dpos[Ti[q]] >= 0) rc = fx_coo_add(t, dpos[Ti[q]], (fx_idx)c, Tx[q], ctx);
    if (rc || (rc = fx_coo_to_sparse(t, &Dd, ctx))) goto done;
    if (!(Ddt = cholmod_l_transpose(Dd, 1, cc))) {
        rc = fx_cholmod_fail(ctx, "T' A T");
        goto done;
    }
    if ((rc = fx_sparse_submatrix(A, I, nI, d, nd, &AId, ctx)) ||
        (rc = fx_sparse_submatrix(A, d, nd, d, nd, &Add, ctx)) ||
        (!sym && (rc = fx_sparse_submatrix(A, d, nd, I, nI, &AdI, ctx))))
        goto done;
    const double one[2] = {1, 0};
    if (!(X = cholmod_l_ssmult(AId, Dd, 0, 1, 1, cc)) ||
        !(X2 = sym ? cholmod_l_transpose(X, 1, cc) : cholmod_l_ssmult(Ddt, AdI, 0, 1, 1, cc)) ||
        !(G = cholmod_l_ssmult(Add, Dd, 0, 1, 1, cc)) ||
        !(H = cholmod_l_ssmult(Ddt, G, 0, 1, 1, cc)) ||
        !(Y1 = cholmod_l_add(X, X2, (double *)one, (double *)one, 1, 1, cc)) ||
        !(Y = cholmod_l_add(Y1, H, (double *)one, (double *)one, 1, 1, cc)) ||
        (sym && !(Yu = cholmod_l_copy(Y, 1, 1, cc)))) {
        rc = fx_cholmod_fail(ctx, "T' A T");
        goto done;
    }
    rc = add_identity_block(A, I, nI, col_of_row, sym ? Yu : Y, C, ctx);
done:
    fx_coo_destroy(&t);
    free(I);
    free(d);
    free(dpos);
    cholmod_sparse **all[] = {&AId, &AdI, &Add, &Dd, &Ddt, &X, &X2, &G, &H, &Y1, &Y, &Yu};
    for (size_t k = 0; k < sizeof all / sizeof *all; k++) cholmod_l_free_sparse(all[k], cc);
    return rc;
}
