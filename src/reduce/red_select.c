/* DOF selections ("JOINT_A:1,2,6,17") and joint centre nodes. */
#include <ctype.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "flexcms/idmap.h"
#include "flexcms/io.h"
#include "flexcms/reduce.h"
#include "red_impl.h"

int red__comp_of(const char *s)
{
    if (s[0] >= '1' && s[0] <= '6' && s[1] == '\0') return s[0] - '0';
    for (int c = 1; c <= 6; c++)
        if (!strcasecmp(s, fe_dof_name(c))) return c;
    return 0;
}

/* Components after ':': "126", "6" or one name. */
static int parse_comps(const char *s, unsigned *mask)
{
    int c = red__comp_of(s);
    if (c) {
        *mask |= FE_DOF_BIT(c);
        return 1;
    }
    if (!*s) return 0;
    for (const char *p = s; *p; p++) {
        if (*p < '1' || *p > '6') return 0;
        *mask |= FE_DOF_BIT(*p - '0');
    }
    return 1;
}

static char *trim(char *s)
{
    while (isspace((unsigned char)*s)) s++;
    char *e = s + strlen(s);
    while (e > s && isspace((unsigned char)e[-1])) *--e = '\0';
    return s;
}

static int cmp_idx(const void *a, const void *b)
{
    const fx_idx x = *(const fx_idx *)a, y = *(const fx_idx *)b;
    return (x > y) - (x < y);
}

/* Where the DOFs are looked up: the system's equations, or all active DOFs
 * through a map built here. */
typedef struct lookup {
    const fe_system *sys;
    fx_idmap *all;             /* node * 8 + comp -> all-DOF index, or NULL */
} lookup;

static fx_idx find(const lookup *lk, long node, int comp)
{
    if (!lk->all) return fe_system_find_dof(lk->sys, node, comp);
    return fx_idmap_get(lk->all, node * 8 + comp);
}

typedef struct idx_list {
    fx_idx *v;
    size_t n, cap;
} idx_list;

static fx_code push(idx_list *l, fx_idx e, fx_ctx *ctx)
{
    fx_code rc = fx_grow((void **)&l->v, &l->cap, l->n + 1, sizeof *l->v, ctx);
    if (!rc) l->v[l->n++] = e;
    return rc;
}

/* Does node id exist (in the model, or as some DOF of the system)? */
static int node_exists(const lookup *lk, long id)
{
    const fe_model *m = fe_system_model(lk->sys);
    if (m) return fe_model_node_index(m, id) >= 0;
    for (int c = 1; c <= 6; c++)
        if (find(lk, id, c) >= 0) return 1;
    return 0;
}

/* A DOF that a coupling made dependent is no equation, yet belongs to the
 * nodes a user sees on the joint: say which coupling, and to select its
 * joint centre node (by the node set that holds only it, if there is one). */
static fx_code dependent_dof(const lookup *lk, const char *what, const char *item, long id,
                             int c, fx_ctx *ctx)
{
    int kind = 0;
    const long ref = lk->all ? 0 : fe_system_dof_coupling(lk->sys, id, c, &kind);
    if (!ref) return FX_OK;
    const fe_model *m = fe_system_model(lk->sys);
    char set[120];
    snprintf(set, sizeof set, "node %ld", ref);
    for (size_t k = 0; k < fe_model_nnsets(m); k++) {
        size_t n = 0;
        const long *ids = fe_model_nset(m, fe_model_nset_name(m, k), &n);
        if (n == 1 && ids[0] == ref) {
            snprintf(set, sizeof set, "node set '%s'", fe_model_nset_name(m, k));
            break;
        }
    }
    return FX_FAIL(ctx, FX_EINVAL, "%s '%s': node %ld %s is dependent on a coupling: the "
                   "%s at node %ld %s, so they cannot be selected; select the joint centre "
                   "node instead: %s", what, item, id, fe_dof_name(c),
                   kind == 3 ? "RBE3" : "RBE2", ref,
                   kind == 3 ? "makes as many of its ring's translations dependent as its "
                               "joint node has components (they follow the joint node and "
                               "the rest of the ring)"
                             : "moves its dependent nodes rigidly with that independent node",
                   set);
}

static fx_code add_node(const lookup *lk, const char *what, const char *item, long id,
                        unsigned mask, idx_list *out, fx_ctx *ctx)
{
    const char *kind = lk->all ? "an active DOF of the model"
                               : "an equation (it is unused by the elements, fixed, or "
                                 "dependent on a coupling)";
    if (!mask) {
        size_t before = out->n;
        for (int c = 1; c <= 6; c++) {
            fx_idx e = find(lk, id, c);
            if (e < 0 && dependent_dof(lk, what, item, id, c, ctx)) return fx_ctx_code(ctx);
            if (e >= 0 && push(out, e, ctx)) return fx_ctx_code(ctx);
        }
        if (out->n == before)
            return FX_FAIL(ctx, FX_EINVAL, "%s '%s': node %ld has no DOF that is %s", what,
                           item, id, kind);
        return FX_OK;
    }
    for (int c = 1; c <= 6; c++) {
        if (!(mask & FE_DOF_BIT(c))) continue;
        fx_idx e = find(lk, id, c);
        if (e < 0 && dependent_dof(lk, what, item, id, c, ctx)) return fx_ctx_code(ctx);
        if (e < 0)
            return FX_FAIL(ctx, FX_EINVAL, "%s '%s': node %ld %s is not %s", what, item, id,
                           fe_dof_name(c), kind);
        if (push(out, e, ctx)) return fx_ctx_code(ctx);
    }
    return FX_OK;
}

static fx_code resolve(const lookup *lk, const char *what, const char *name,
                       unsigned mask, idx_list *out, fx_ctx *ctx)
{
    const fe_model *m = fe_system_model(lk->sys);
    size_t nn = 0;
    const long *ids = m ? fe_model_nset(m, name, &nn) : NULL;
    if (ids) {
        if (nn == 0) return FX_FAIL(ctx, FX_EINVAL, "%s: node set '%s' is empty", what, name);
        for (size_t k = 0; k < nn; k++)
            if (add_node(lk, what, name, ids[k], mask, out, ctx)) return fx_ctx_code(ctx);
        return FX_OK;
    }
    long id;
    if (fx_parse_long(name, &id) && id > 0) {
        if (!node_exists(lk, id))
            return FX_FAIL(ctx, FX_EINVAL, "%s: there is no node %ld", what, id);
        return add_node(lk, what, name, id, mask, out, ctx);
    }
    char sets[200] = "";
    size_t used = 0, ns = m ? fe_model_nnsets(m) : 0;
    for (size_t k = 0; k < ns && used + 1 < sizeof sets; k++) {
        int w = snprintf(sets + used, sizeof sets - used, "%s%s", k ? ", " : "",
                         fe_model_nset_name(m, k));
        if (w < 0) break;
        used += (size_t)w;
    }
    if (used >= sizeof sets) strcpy(sets + sizeof sets - 5, "...");
    return FX_FAIL(ctx, FX_EINVAL, "%s: '%s' is neither a node set of the model nor a "
                   "node id (node sets: %s)", what, name, ns ? sets : "none");
}

static fx_code select_dofs(const lookup *lk, const char *const *spec, size_t nspec,
                           const char *what, fx_idx **eqs, size_t *neq, fx_ctx *ctx)
{
    idx_list out = {0};
    char *buf = NULL;
    fx_code rc = FX_OK;
    for (size_t s = 0; s < nspec && !rc; s++) {
        free(buf);
        if (!(buf = strdup(spec[s]))) {
            rc = FX_FAIL(ctx, FX_ENOMEM, "%s: copying the selection", what);
            break;
        }
        /* Items are resolved when the next one starts, so that trailing
         * component tokens can extend the current one first. */
        char *item = NULL;
        unsigned mask = 0;
        int has_comps = 0;
        char *save = NULL;
        for (char *tok = strtok_r(buf, ",", &save);; tok = strtok_r(NULL, ",", &save)) {
            char *t = tok ? trim(tok) : NULL;
            if (t && has_comps && red__comp_of(t)) {
                mask |= FE_DOF_BIT(red__comp_of(t));
                continue;
            }
            if (item && (rc = resolve(lk, what, item, mask, &out, ctx))) break;
            if (!t) break;
            if (!*t) {
                rc = FX_FAIL(ctx, FX_EINVAL, "%s \"%s\": empty item", what, spec[s]);
                break;
            }
            item = t;
            mask = 0;
            has_comps = 0;
            char *colon = strchr(t, ':');
            if (colon) {
                *colon = '\0';
                char *cs = trim(colon + 1);
                item = trim(t);
                if (!parse_comps(cs, &mask)) {
                    rc = FX_FAIL(ctx, FX_EINVAL, "%s '%s': components \"%s\" are not "
                                 "digits 1..6 or names UX UY UZ RX RY RZ", what, item, cs);
                    break;
                }
                has_comps = 1;
            }
        }
    }
    free(buf);
    if (!rc && out.n == 0) rc = FX_FAIL(ctx, FX_EINVAL, "%s: nothing selected", what);
    if (rc) {
        free(out.v);
        return rc;
    }
    qsort(out.v, out.n, sizeof *out.v, cmp_idx);
    size_t k = 0;
    for (size_t j = 0; j < out.n; j++)
        if (k == 0 || out.v[j] != out.v[k - 1]) out.v[k++] = out.v[j];
    *eqs = out.v;
    *neq = k;
    return FX_OK;
}

fx_code red_select_dofs(const fe_system *sys, const char *const *spec, size_t nspec,
                        const char *what, fx_idx **eqs, size_t *neq, fx_ctx *ctx)
{
    const lookup lk = {sys, NULL};
    return select_dofs(&lk, spec, nspec, what, eqs, neq, ctx);
}

fx_code red_select_all_dofs(const fe_system *sys, const char *const *spec, size_t nspec,
                            const char *what, fx_idx **idx, size_t *nidx, fx_ctx *ctx)
{
    const size_t nall = fe_system_nall(sys);
    if (nspec == 1 && !strcmp(spec[0], "all")) {
        fx_idx *v = fx_malloc(ctx, nall, sizeof *v);
        if (!v) return fx_ctx_code(ctx);
        for (size_t k = 0; k < nall; k++) v[k] = (fx_idx)k;
        *idx = v;
        *nidx = nall;
        return FX_OK;
    }
    lookup lk = {sys, NULL};
    fx_code rc = fx_idmap_create(&lk.all, nall, ctx);
    for (size_t k = 0; k < nall && !rc; k++)
        rc = fx_idmap_put(lk.all, fe_system_all_node(sys, k) * 8 + fe_system_all_comp(sys, k),
                          (long)k, ctx);
    if (!rc) rc = select_dofs(&lk, spec, nspec, what, idx, nidx, ctx);
    fx_idmap_destroy(&lk.all);
    return rc;
}

fx_code red_add_joint_node(fe_model *m, const char *name, const char *ring, int rbe3,
                           long *node, fx_ctx *ctx)
{
    size_t n = 0;
    const long *ids = fe_model_nset(m, ring, &n);
    if (!ids || n == 0)
        return FX_FAIL(ctx, FX_EINVAL, "joint %s: the model has no (non-empty) node set "
                       "'%s' for its bearing ring", name, ring);
    if (fe_model_nset(m, name, &(size_t){0}))
        return FX_FAIL(ctx, FX_EINVAL, "joint %s: the model already has a node set of "
                       "that name", name);
    long *ring_ids = fx_malloc(ctx, n, sizeof *ring_ids);
    if (!ring_ids) return fx_ctx_code(ctx);
    memcpy(ring_ids, ids, n * sizeof *ids);
    double c[3] = {0, 0, 0};
    fx_code rc = FX_OK;
    for (size_t k = 0; k < n && !rc; k++) {
        long i = fe_model_node_index(m, ring_ids[k]);
        if (i < 0) {
            rc = FX_FAIL(ctx, FX_EINVAL, "joint %s: ring set '%s' names node %ld, which "
                         "the model does not have", name, ring, ring_ids[k]);
            break;
        }
        const double *x = fe_model_node_xyz(m, (size_t)i);
        for (int a = 0; a < 3; a++) c[a] += x[a] / (double)n;
    }
    long id = 0;
    for (size_t i = 0; i < fe_model_nnodes(m); i++)
        if (fe_model_node_id(m, i) > id) id = fe_model_node_id(m, i);
    id++;
    const unsigned mask = fe_model_dim(m) == 2
                              ? FE_DOF_BIT(FE_UX) | FE_DOF_BIT(FE_UY) | FE_DOF_BIT(FE_RZ)
                              : FE_DOFS_ALL;
    if (!rc) rc = fe_model_add_node(m, id, c[0], c[1], c[2], ctx);
    if (!rc)
        rc = rbe3 ? fe_model_add_rbe3(m, id, mask, ring_ids, NULL, n, ctx)
                  : fe_model_add_rbe2(m, id, mask, ring_ids, n, ctx);
    if (!rc) rc = fe_model_add_nset(m, name, &id, 1, ctx);
    free(ring_ids);
    if (!rc && node) *node = id;
    return rc;
}
