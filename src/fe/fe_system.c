/* The assembled system: K and M over the independent DOFs, the DOF map, and
 * the map from independent DOFs to all active DOFs. */
#include <stdlib.h>
#include <string.h>

#include "fe_impl.h"
#include "fe_system_impl.h"

fx_code fe__system_alloc(fe_system **out, size_t n, size_t nall, fx_ctx *ctx)
{
    fe_system *s = fx_calloc(ctx, 1, sizeof *s);
    if (!s) return fx_ctx_code(ctx);
    s->n = n;
    s->nall = nall;
    s->node = fx_malloc(ctx, n, sizeof *s->node);
    s->comp = fx_malloc(ctx, n, sizeof *s->comp);
    s->all_node = fx_malloc(ctx, nall, sizeof *s->all_node);
    s->all_comp = fx_malloc(ctx, nall, sizeof *s->all_comp);
    if (!s->node || !s->comp || !s->all_node || !s->all_comp ||
        fx_idmap_create(&s->eq_of, n, ctx)) {
        fe_system_destroy(&s, ctx);
        return fx_ctx_code(ctx);
    }
    *out = s;
    return FX_OK;
}

/* Key of (node, component) in the equation map. */
static long dof_key(long node, int comp) { return node * 8 + comp; }

fx_code fe__system_index(fe_system *s, fx_ctx *ctx)
{
    for (size_t k = 0; k < s->n; k++) {
        fx_code rc = fx_idmap_put(s->eq_of, dof_key(s->node[k], s->comp[k]), (long)k, ctx);
        if (rc == FX_EINVAL)
            return FX_FAIL(ctx, FX_EINVAL, "DOF map: node %ld %s appears twice", s->node[k],
                           fe_dof_name(s->comp[k]));
        if (rc) return rc;
    }
    return FX_OK;
}

fx_code fe_system_from_matrices(cholmod_sparse *K, cholmod_sparse *M, const long *node,
                                const int *comp, const fe_model *geometry, fe_system **out,
                                fx_ctx *ctx)
{
    const size_t n = K->nrow;
    if (K->ncol != n || M->nrow != n || M->ncol != n || K->stype <= 0 || M->stype <= 0)
        return FX_FAIL(ctx, FX_EINVAL, "K (%zu x %zu) and M (%zu x %zu) must be square, "
                       "of one size and stored as symmetric upper triangles",
                       K->nrow, K->ncol, M->nrow, M->ncol);
    if (!node && geometry)
        return FX_FAIL(ctx, FX_EINVAL, "matrices without a DOF map cannot take a geometry");
    for (size_t k = 0; node && k < n; k++)
        if (node[k] <= 0 || comp[k] < 1 || comp[k] > 6)
            return FX_FAIL(ctx, FX_EINVAL, "DOF map entry %zu: node %ld component %d (want "
                           "a positive node id and a component 1..6)", k + 1, node[k],
                           comp[k]);
    fe_system *s = NULL;
    fx_code rc = fe__system_alloc(&s, n, n, ctx);
    if (rc) return rc;
    s->no_map = !node;
    if (node) {
        memcpy(s->node, node, n * sizeof *node);
        memcpy(s->comp, comp, n * sizeof *comp);
    } else {                       /* no node: fe_system_find_dof finds none */
        memset(s->node, 0, n * sizeof *s->node);
        memset(s->comp, 0, n * sizeof *s->comp);
    }
    memcpy(s->all_node, s->node, n * sizeof *node);
    memcpy(s->all_comp, s->comp, n * sizeof *comp);
    if (node && (rc = fe__system_index(s, ctx))) {
        fe_system_destroy(&s, ctx);
        return rc;
    }
    if (geometry && (rc = fe__system_set_geometry(s, geometry, ctx))) {
        fe_system_destroy(&s, ctx);
        return rc;
    }
    s->K = K;
    s->M = M;
    *out = s;
    return FX_OK;
}

fx_code fe__system_set_geometry(fe_system *s, const fe_model *geometry, fx_ctx *ctx)
{
    if (s->no_map)
        return FX_FAIL(ctx, FX_EINVAL, "matrices without a DOF map cannot take a geometry");
    for (size_t k = 0; k < s->n; k++)
        if (fe_model_node_index(geometry, s->node[k]) < 0)
            return FX_FAIL(ctx, FX_EINVAL, "DOF map names node %ld, which the geometry "
                           "does not have", s->node[k]);
    s->model = geometry;
    return FX_OK;
}

size_t fe_system_ndof(const fe_system *s) { return s->n; }
const cholmod_sparse *fe_system_K(const fe_system *s) { return s->K; }
const cholmod_sparse *fe_system_M(const fe_system *s) { return s->M; }
long fe_system_dof_node(const fe_system *s, size_t eq) { return s->node[eq]; }
int fe_system_dof_comp(const fe_system *s, size_t eq) { return s->comp[eq]; }
const fe_model *fe_system_model(const fe_system *s) { return s->model; }
int fe_system_assembled(const fe_system *s) { return s->assembled; }
size_t fe_system_nall(const fe_system *s) { return s->nall; }
long fe_system_all_node(const fe_system *s, size_t k) { return s->all_node[k]; }
int fe_system_all_comp(const fe_system *s, size_t k) { return s->all_comp[k]; }
const cholmod_sparse *fe_system_T(const fe_system *s) { return s->T; }

fx_idx fe_system_find_dof(const fe_system *s, long node, int comp)
{
    return fx_idmap_get(s->eq_of, dof_key(node, comp));
}

/* Does coupling c name node id among its dependent (RBE2) or ring (RBE3) nodes? */
static int coupled(const fe_model *m, const fe__coupling *c, long id)
{
    for (size_t q = 0; q < c->n; q++)
        if (m->cpl_nodes[c->first + q] == id) return 1;
    return 0;
}

long fe_system_dof_coupling(const fe_system *s, long node, int comp, int *kind)
{
    const fe_model *m = s->model;
    *kind = 0;
    if (!m || !s->T || comp < 1 || comp > 6 || fe_system_find_dof(s, node, comp) >= 0) return 0;
    long ref = 0;
    int k = 0;
    for (size_t c = 0; c < m->nrbe2 && !ref; c++)
        if ((m->rbe2[c].mask & FE_DOF_BIT(comp)) && coupled(m, &m->rbe2[c], node))
            ref = m->rbe2[c].node, k = 2;
    /* an RBE3 makes ring translations dependent (UX UY in a planar model) */
    for (size_t c = 0; c < m->nrbe3 && !ref && comp <= m->dim; c++)
        if (coupled(m, &m->rbe3[c], node)) ref = m->rbe3[c].node, k = 3;
    if (!ref) return 0;
    /* not an equation yet coupled: dependent if its row of T is not empty
     * (a fixed or inactive DOF has none) */
    size_t a = 0;
    while (a < s->nall && !(s->all_node[a] == node && s->all_comp[a] == comp)) a++;
    if (a == s->nall) return 0;
    const fx_idx *Tp = s->T->p, *Ti = s->T->i;
    for (fx_idx p = 0; p < Tp[s->T->ncol]; p++)
        if ((size_t)Ti[p] == a) {
            *kind = k;
            return ref;
        }
    return 0;
}

const char *fe_system_describe_dof(const fe_system *s, size_t eq, char *buf, size_t size)
{
    if (eq >= s->n) snprintf(buf, size, "equation %zu (out of range)", eq);
    else if (s->no_map) snprintf(buf, size, "row %zu (no DOF map)", eq + 1);
    else snprintf(buf, size, "node %ld %s", s->node[eq], fe_dof_name(s->comp[eq]));
    return buf;
}

fx_code fe_system_prefix_dof(const fe_system *s, size_t eq, fx_code code, const char *input,
                             fx_ctx *ctx)
{
    if (s->no_map) return FX_PREFIX(ctx, code, "row %zu of %s", eq + 1, input);
    char dof[128];
    return FX_PREFIX_IN(ctx, code, input, 0, "%s", fe_system_describe_dof(s, eq, dof, sizeof dof));
}

const double *fe_system_node_xyz(const fe_system *s, long node)
{
    if (!s->model) return NULL;
    const long i = fe_model_node_index(s->model, node);
    return i < 0 ? NULL : fe_model_node_xyz(s->model, (size_t)i);
}

const double *fe_system_dof_xyz(const fe_system *s, size_t eq)
{
    return eq < s->n ? fe_system_node_xyz(s, s->node[eq]) : NULL;
}

void fe_system_destroy(fe_system **ps, fx_ctx *ctx)
{
    if (!ps || !*ps) return;
    fe_system *s = *ps;
    fx_sparse_free(&s->K, ctx);
    fx_sparse_free(&s->M, ctx);
    fx_sparse_free(&s->T, ctx);
    free(s->node);
    free(s->comp);
    free(s->all_node);
    free(s->all_comp);
    fx_idmap_destroy(&s->eq_of);
    free(s);
    *ps = NULL;
}

/* Root of k in the union-find forest p (with path halving). */
static size_t uf_root(size_t *p, size_t k)
{
    while (p[k] != k) k = p[k] = p[p[k]];
    return k;
}

static void uf_join(size_t *p, size_t a, size_t b)
{
    a = uf_root(p, a);
    b = uf_root(p, b);
    if (a != b) p[a < b ? b : a] = a < b ? a : b;   /* the smaller index is the root */
}

fx_code fe_system_pieces(const fe_system *s, fe_pieces *out, fx_ctx *ctx)
{
    memset(out, 0, sizeof *out);
    const size_t n = s->n;
    if (!n) return FX_OK;
    size_t *p = fx_malloc(ctx, 2 * n, sizeof *p), *size = p ? p + n : NULL;
    if (!p) return fx_ctx_code(ctx);
    for (size_t k = 0; k < n; k++) p[k] = k;
    const fx_idx *Kp = s->K->p, *Ki = s->K->i;
    const double *Kx = s->K->x;
    for (size_t j = 0; j < n; j++)
        for (fx_idx q = Kp[j]; q < Kp[j + 1]; q++)
            if (Kx[q] != 0) uf_join(p, (size_t)Ki[q], j);
    /* The DOFs of one node move one point of the body. */
    for (size_t e = 0; e < n; e++)
        for (int c = 1; c <= 6; c++) {
            const long f = fx_idmap_get(s->eq_of, s->node[e] * 8 + c);
            if (f >= 0) uf_join(p, e, (size_t)f);
        }
    memset(size, 0, n * sizeof *size);
    for (size_t k = 0; k < n; k++) size[uf_root(p, k)]++;
    for (size_t k = 0; k < n; k++) {
        if (!size[k]) continue;
        if (out->count++ == 0) {
            out->node[0] = s->node[k];
            out->ndof[0] = size[k];
        } else if (out->count == 2) {
            out->node[1] = s->node[k];
            out->ndof[1] = size[k];
        }
    }
    free(p);
    return FX_OK;
}
