/* The model: storage of nodes, elements, properties, sets and constraints,
 * all addressed by the user's ids. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "fe_impl.h"

static const struct { const char *name; int nnodes; } elem_info[FE_NTYPES] = {
    [FE_TRUSS2] = {"T3D2", 2},  [FE_BEAM2] = {"B33", 2},  [FE_BEAM2_TIM] = {"B31T", 2},
    [FE_T3] = {"CPS3", 3},      [FE_Q4] = {"CPS4", 4},     [FE_T6] = {"CPS6", 6},
    [FE_Q8] = {"CPS8", 8},      [FE_S3] = {"S3", 3},       [FE_S4] = {"S4", 4},
    [FE_S8] = {"S8", 8},        [FE_TET4] = {"C3D4", 4},   [FE_TET10] = {"C3D10", 10},
    [FE_HEX8] = {"C3D8", 8},    [FE_HEX20] = {"C3D20", 20},  [FE_HEX8I] = {"C3D8I", 8},
    [FE_HEX20R] = {"C3D20R", 20}, [FE_WEDGE6] = {"C3D6", 6}, [FE_WEDGE15] = {"C3D15", 15},
    [FE_BEAM3] = {"B32", 3},     [FE_BEAM3R] = {"B32R", 3},
};

const char *fe_elem_type_name(fe_elem_type t)
{
    return (unsigned)t < FE_NTYPES ? elem_info[t].name : "?";
}

const char *fe_elem_type_label(fe_elem_type t, int dim)
{
    if (dim == 2 && t == FE_TRUSS2) return "T2D2";
    if (dim == 2 && t == FE_BEAM2) return "B23";
    return fe_elem_type_name(t);
}

int fe_elem_type_nnodes(fe_elem_type t)
{
    return (unsigned)t < FE_NTYPES ? elem_info[t].nnodes : 0;
}

const char *fe_dof_name(int comp)
{
    static const char *const names[] = {"?", "UX", "UY", "UZ", "RX", "RY", "RZ"};
    return comp >= 1 && comp <= 6 ? names[comp] : names[0];
}

fx_code fe_model_create(fe_model **out, int dim, fx_ctx *ctx)
{
    if (dim != 2 && dim != 3)
        return FX_FAIL(ctx, FX_EINVAL, "a model is planar (2) or spatial (3), not %d", dim);
    fe_model *m = fx_calloc(ctx, 1, sizeof *m);
    if (!m) return fx_ctx_code(ctx);
    m->dim = dim;
    if (fx_idmap_create(&m->node_map, 1024, ctx) || fx_idmap_create(&m->elem_map, 1024, ctx)) {
        fe_model_destroy(&m);
        return fx_ctx_code(ctx);
    }
    *out = m;
    return FX_OK;
}

static void free_sets(fe__set *s, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        free(s[i].name);
        free(s[i].ids);
    }
    free(s);
}

void fe_model_destroy(fe_model **pm)
{
    if (!pm || !*pm) return;
    fe_model *m = *pm;
    free(m->source);
    free(m->node_id);
    free(m->xyz);
    fx_idmap_destroy(&m->node_map);
    free(m->elem_id);
    free(m->elem_type);
    free(m->elem_tname);
    for (size_t i = 0; i < m->ntname; i++) free(m->tname[i]);
    free(m->tname);
    free(m->elem_section);
    free(m->elem_first);
    free(m->conn);
    fx_idmap_destroy(&m->elem_map);
    for (size_t i = 0; i < m->nmat; i++) free((char *)m->mat[i].name);
    free(m->mat);
    for (size_t i = 0; i < m->nsec; i++) free((char *)m->sec[i].name);
    free(m->sec);
    free_sets(m->nsets, m->nnsets);
    free_sets(m->elsets, m->nelsets);
    free(m->spc);
    free(m->pmass);
    free(m->spring);
    free(m->rbe2);
    free(m->rbe3);
    free(m->cpl_nodes);
    free(m->cpl_weights);
    free(m->eqterm);
    free(m->eq);
    free(m->node_t);
    fe__preload_free(m->pre);
    free(m->aniso);
    free(m);
    *pm = NULL;
}

int fe_model_dim(const fe_model *m) { return m->dim; }

void fe_model_set_source(fe_model *m, const char *source)
{
    char *s = source ? strdup(source) : NULL;   /* out of memory: messages lose the path */
    free(m->source);
    m->source = s;
}

#define GROW(ctx, arr, cap, need) \
    fx_grow((void **)&(arr), &(cap), (need), sizeof *(arr), (ctx))

fx_code fe_model_add_node(fe_model *m, long id, double x, double y, double z, fx_ctx *ctx)
{
    if (id <= 0) return FX_FAIL(ctx, FX_EINVAL, "node id %ld: ids must be positive", id);
    size_t cap = m->capnodes;
    if (GROW(ctx, m->node_id, cap, m->nnodes + 1)) return fx_ctx_code(ctx);
    cap = m->capnodes;
    if (fx_grow((void **)&m->xyz, &cap, m->nnodes + 1, 3 * sizeof *m->xyz, ctx))
        return fx_ctx_code(ctx);
    m->capnodes = cap;
    fx_code rc = fx_idmap_put(m->node_map, id, (long)m->nnodes, ctx);
    if (rc == FX_EINVAL) return FX_FAIL(ctx, FX_EINVAL, "node %ld is defined twice", id);
    if (rc) return rc;
    m->node_id[m->nnodes] = id;
    double *p = m->xyz + 3 * m->nnodes;
    p[0] = x;
    p[1] = y;
    p[2] = z;
    m->nnodes++;
    return FX_OK;
}

fx_code fe_model_add_material(fe_model *m, const fe_material *mat, int *index, fx_ctx *ctx)
{
    if (GROW(ctx, m->mat, m->capmat, m->nmat + 1)) return fx_ctx_code(ctx);
    char *name = fx_aprintf(ctx, "%s", mat->name ? mat->name : "");
    if (!name) return fx_ctx_code(ctx);
    m->mat[m->nmat] = *mat;
    m->mat[m->nmat].name = name;
    if (index) *index = (int)m->nmat;
    m->nmat++;
    return FX_OK;
}

fx_code fe_model_add_section(fe_model *m, const fe_section *sec, int *index, fx_ctx *ctx)
{
    if (GROW(ctx, m->sec, m->capsec, m->nsec + 1)) return fx_ctx_code(ctx);
    char *name = fx_aprintf(ctx, "%s", sec->name ? sec->name : "");
    if (!name) return fx_ctx_code(ctx);
    m->sec[m->nsec] = *sec;
    m->sec[m->nsec].name = name;
    if (index) *index = (int)m->nsec;
    m->nsec++;
    return FX_OK;
}

fx_code fe_model_add_element(fe_model *m, long id, fe_elem_type type, const long *nodes,
                             int section, fx_ctx *ctx)
{
    if ((unsigned)type >= FE_NTYPES)
        return FX_FAIL(ctx, FX_EINVAL, "element %ld: unknown type %d", id, (int)type);
    if (id <= 0) return FX_FAIL(ctx, FX_EINVAL, "element id %ld: ids must be positive", id);
    const size_t nn = (size_t)elem_info[type].nnodes;
    size_t cap = m->capelem;
    if (GROW(ctx, m->elem_id, cap, m->nelem + 1)) return fx_ctx_code(ctx);
    cap = m->capelem;
    if (GROW(ctx, m->elem_type, cap, m->nelem + 1)) return fx_ctx_code(ctx);
    cap = m->capelem;
    if (GROW(ctx, m->elem_tname, cap, m->nelem + 1)) return fx_ctx_code(ctx);
    cap = m->capelem;
    if (GROW(ctx, m->elem_section, cap, m->nelem + 1)) return fx_ctx_code(ctx);
    cap = m->capelem;
    if (GROW(ctx, m->elem_first, cap, m->nelem + 1)) return fx_ctx_code(ctx);
    m->capelem = cap;
    if (GROW(ctx, m->conn, m->capconn, m->nconn + nn)) return fx_ctx_code(ctx);
    fx_code rc = fx_idmap_put(m->elem_map, id, (long)m->nelem, ctx);
    if (rc == FX_EINVAL) return FX_FAIL(ctx, FX_EINVAL, "element %ld is defined twice", id);
    if (rc) return rc;
    m->elem_id[m->nelem] = id;
    m->elem_type[m->nelem] = (unsigned char)type;
    m->elem_tname[m->nelem] = m->cur_tname;
    m->elem_section[m->nelem] = section;
    m->elem_first[m->nelem] = m->nconn;
    memcpy(m->conn + m->nconn, nodes, nn * sizeof *nodes);
    m->nconn += nn;
    m->nelem++;
    return FX_OK;
}

fx_code fe_model_set_type_name(fe_model *m, const char *name, fx_ctx *ctx)
{
    m->cur_tname = 0;
    if (!name || !*name) return FX_OK;
    size_t i = 0;
    while (i < m->ntname && strcmp(m->tname[i], name)) i++;
    if (i == m->ntname) {
        if (m->ntname >= 65535)
            return FX_FAIL(ctx, FX_EINVAL, "element type '%.40s': more than 65535 type names",
                           name);
        if (GROW(ctx, m->tname, m->captname, m->ntname + 1)) return fx_ctx_code(ctx);
        if (!(m->tname[i] = fx_aprintf(ctx, "%s", name))) return fx_ctx_code(ctx);
        m->ntname++;
    }
    m->cur_tname = (unsigned short)(i + 1);
    return FX_OK;
}

fx_code fe__drop_repeats(long *ids, size_t *n, fx_ctx *ctx)
{
    fx_idmap *seen = NULL;
    if (fx_idmap_create(&seen, *n, ctx)) return fx_ctx_code(ctx);
    size_t kept = 0;
    for (size_t i = 0; i < *n; i++) {
        if (fx_idmap_get(seen, ids[i]) >= 0) continue;
        if (fx_idmap_put(seen, ids[i], 0, ctx)) {
            fx_idmap_destroy(&seen);
            return fx_ctx_code(ctx);
        }
        ids[kept++] = ids[i];
    }
    fx_idmap_destroy(&seen);
    *n = kept;
    return FX_OK;
}

static fx_code add_to_set(fe__set **sets, size_t *nsets, size_t *capsets, const char *name,
                          const long *ids, size_t n, fx_ctx *ctx)
{
    fe__set *s = NULL;
    for (size_t i = 0; i < *nsets; i++)
        if (!strcmp((*sets)[i].name, name)) s = &(*sets)[i];
    if (!s) {
        char *copy = fx_aprintf(ctx, "%s", name);
        if (!copy || fx_grow((void **)sets, capsets, *nsets + 1, sizeof **sets, ctx)) {
            free(copy);
            return fx_ctx_code(ctx);
        }
        s = &(*sets)[(*nsets)++];
        memset(s, 0, sizeof *s);
        s->name = copy;
    }
    if (n == 0) return FX_OK;   /* an empty set is created; memcpy needs non-NULL */
    /* Before the set grows its repeats go, and it grows to twice what it
     * needs, so that the next pass comes after as many ids again. */
    if (s->n + n > s->cap && (fe__drop_repeats(s->ids, &s->n, ctx) ||
                              fx_grow((void **)&s->ids, &s->cap, 2 * (s->n + n),
                                      sizeof *s->ids, ctx)))
        return fx_ctx_code(ctx);
    memcpy(s->ids + s->n, ids, n * sizeof *ids);
    s->n += n;
    return FX_OK;
}

fx_code fe_model_add_nset(fe_model *m, const char *name, const long *ids, size_t n, fx_ctx *ctx)
{
    return add_to_set(&m->nsets, &m->nnsets, &m->capnsets, name, ids, n, ctx);
}

fx_code fe_model_add_elset(fe_model *m, const char *name, const long *ids, size_t n,
                           fx_ctx *ctx)
{
    return add_to_set(&m->elsets, &m->nelsets, &m->capelsets, name, ids, n, ctx);
}

static fx_code check_comp_mask(unsigned mask, const char *what, long node, fx_ctx *ctx)
{
    if (mask == 0 || (mask & ~FE_DOFS_ALL))
        return FX_FAIL(ctx, FX_EINVAL, "%s at node %ld: components must be 1..6", what, node);
    return FX_OK;
}

fx_code fe_model_add_spc(fe_model *m, long node, unsigned dof_mask, fx_ctx *ctx)
{
    if (check_comp_mask(dof_mask, "constraint", node, ctx)) return fx_ctx_code(ctx);
    if (GROW(ctx, m->spc, m->capspc, m->nspc + 1)) return fx_ctx_code(ctx);
    m->spc[m->nspc++] = (fe__spc){node, dof_mask};
    return FX_OK;
}

fx_code fe_model_add_point_mass(fe_model *m, long node, double mass, const double inertia[6],
                                fx_ctx *ctx)
{
    if (!(mass >= 0))
        return FX_FAIL(ctx, FX_EINVAL, "point mass at node %ld: mass %g is negative", node, mass);
    if (GROW(ctx, m->pmass, m->cappmass, m->npmass + 1)) return fx_ctx_code(ctx);
    fe__pmass *p = &m->pmass[m->npmass++];
    p->node = node;
    p->mass = mass;
    for (int k = 0; k < 6; k++) p->inertia[k] = inertia ? inertia[k] : 0.0;
    return FX_OK;
}

fx_code fe_model_set_material_stiffness(fe_model *m, int material, const double C[21],
                                        fx_ctx *ctx)
{
    if (material < 0 || (size_t)material >= m->nmat)
        return FX_FAIL(ctx, FX_EINVAL, "anisotropic stiffness of material %d: no such "
                       "material", material);
    size_t k = 0;
    while (k < m->naniso && m->aniso[k].mat != material) k++;
    if (k == m->naniso) {
        if (GROW(ctx, m->aniso, m->capaniso, m->naniso + 1)) return fx_ctx_code(ctx);
        m->aniso[m->naniso++].mat = material;
    }
    memcpy(m->aniso[k].C, C, sizeof m->aniso[k].C);
    return FX_OK;
}

const double *fe_model_material_stiffness(const fe_model *m, int material)
{
    for (size_t k = 0; k < m->naniso; k++)
        if (m->aniso[k].mat == material) return m->aniso[k].C;
    return NULL;
}

fx_code fe_model_set_node_thickness(fe_model *m, long node, double t, fx_ctx *ctx)
{
    const long i = fe_model_node_index(m, node);
    if (i < 0)
        return FX_FAIL(ctx, FX_EINVAL, "nodal thickness at node %ld: no such node", node);
    if (!(t > 0 && isfinite(t)))
        return FX_FAIL(ctx, FX_EINVAL, "nodal thickness at node %ld: %g is not positive",
                       node, t);
    if ((size_t)i >= m->nnode_t) {
        double *nt = fx_realloc(ctx, m->node_t, m->nnodes, sizeof *nt);
        if (!nt) return fx_ctx_code(ctx);
        for (size_t k = m->nnode_t; k < m->nnodes; k++) nt[k] = 0;
        m->node_t = nt;
        m->nnode_t = m->nnodes;
    }
    m->node_t[i] = t;
    return FX_OK;
}

fx_code fe_model_add_spring(fe_model *m, long n1, int c1, long n2, int c2, double k,
                            fx_ctx *ctx)
{
    const int axial = c1 == 0 && c2 == 0;
    if (axial && (!n2 || n2 == n1))
        return FX_FAIL(ctx, FX_EINVAL, "axial spring at node %ld: needs a second, "
                       "distinct node", n1);
    if (!axial && (c1 < 1 || c1 > 6 || (n2 && (c2 < 1 || c2 > 6))))
        return FX_FAIL(ctx, FX_EINVAL, "spring at node %ld: components must be 1..6", n1);
    if (GROW(ctx, m->spring, m->capspring, m->nspring + 1)) return fx_ctx_code(ctx);
    m->spring[m->nspring++] = (fe__spring){n1, n2, c1, c2, k};
    return FX_OK;
}

static fx_code add_coupling(fe_model *m, fe__coupling **arr, size_t *na, size_t *cap,
                            long node, unsigned mask, const long *nodes, const double *w,
                            size_t n, const char *what, fx_ctx *ctx)
{
    if (check_comp_mask(mask, what, node, ctx)) return fx_ctx_code(ctx);
    if (n == 0) return FX_FAIL(ctx, FX_EINVAL, "%s at node %ld ties no nodes", what, node);
    if (fx_grow((void **)arr, cap, *na + 1, sizeof **arr, ctx)) return fx_ctx_code(ctx);
    size_t capn = m->capcpl;
    if (GROW(ctx, m->cpl_nodes, capn, m->ncpl + n)) return fx_ctx_code(ctx);
    if (GROW(ctx, m->cpl_weights, m->capcplw, m->ncpl + n)) return fx_ctx_code(ctx);
    m->capcpl = capn;
    for (size_t i = 0; i < n; i++) {
        if (w && !(w[i] >= 0))
            return FX_FAIL(ctx, FX_EINVAL, "%s at node %ld: weight %g of node %ld is "
                           "negative", what, node, w[i], nodes[i]);
        m->cpl_nodes[m->ncpl + i] = nodes[i];
        m->cpl_weights[m->ncpl + i] = w ? w[i] : 1.0;
    }
    (*arr)[(*na)++] = (fe__coupling){node, mask, m->ncpl, n};
    m->ncpl += n;
    return FX_OK;
}

fx_code fe_model_add_equation(fe_model *m, size_t n, const long *nodes, const int *comps,
                              const double *coefs, fx_ctx *ctx)
{
    if (n < 2)
        return FX_FAIL(ctx, FX_EINVAL, "equation at node %ld: needs at least two terms "
                       "(one term would fix the DOF: a boundary condition)", n ? nodes[0] : 0);
    for (size_t k = 0; k < n; k++) {
        if (comps[k] < 1 || comps[k] > 6)
            return FX_FAIL(ctx, FX_EINVAL, "equation at node %ld: component %d of node %ld "
                           "is not 1..6", nodes[0], comps[k], nodes[k]);
        if (!isfinite(coefs[k]) || (k == 0 && coefs[k] == 0))
            return FX_FAIL(ctx, FX_EINVAL, "equation at node %ld: coefficient %g of node "
                           "%ld %s%s", nodes[0], coefs[k], nodes[k], fe_dof_name(comps[k]),
                           k ? "" : " (the dependent DOF's must not be 0)");
        if (k && nodes[k] == nodes[0] && comps[k] == comps[0])
            return FX_FAIL(ctx, FX_EINVAL, "equation at node %ld: the dependent DOF %s "
                           "appears twice", nodes[0], fe_dof_name(comps[0]));
    }
    if (GROW(ctx, m->eq, m->capeq, m->neq + 1) ||
        GROW(ctx, m->eqterm, m->capeqterm, m->neqterm + n))
        return fx_ctx_code(ctx);
    m->eq[m->neq].first = m->neqterm;
    m->eq[m->neq++].n = n;
    for (size_t k = 0; k < n; k++) {
        m->eqterm[m->neqterm].node = nodes[k];
        m->eqterm[m->neqterm].comp = comps[k];
        m->eqterm[m->neqterm++].coef = coefs[k];
    }
    return FX_OK;
}

fx_code fe_model_add_rbe2(fe_model *m, long indep, unsigned dof_mask, const long *dep,
                          size_t n, fx_ctx *ctx)
{
    return add_coupling(m, &m->rbe2, &m->nrbe2, &m->caprbe2, indep, dof_mask, dep, NULL, n,
                        "RBE2", ctx);
}

fx_code fe_model_add_rbe3(fe_model *m, long ref, unsigned ref_mask, const long *indep,
                          const double *w, size_t n, fx_ctx *ctx)
{
    return add_coupling(m, &m->rbe3, &m->nrbe3, &m->caprbe3, ref, ref_mask, indep, w, n,
                        "RBE3", ctx);
}

/* ---- reading ---------------------------------------------------------- */
size_t fe_model_nnodes(const fe_model *m) { return m->nnodes; }
size_t fe_model_nelements(const fe_model *m) { return m->nelem; }
long fe_model_node_id(const fe_model *m, size_t i) { return m->node_id[i]; }
const double *fe_model_node_xyz(const fe_model *m, size_t i) { return m->xyz + 3 * i; }
long fe_model_node_index(const fe_model *m, long id) { return fx_idmap_get(m->node_map, id); }
long fe_model_element_index(const fe_model *m, long id) { return fx_idmap_get(m->elem_map, id); }

void fe_model_element(const fe_model *m, size_t i, fe_element_view *out)
{
    out->id = m->elem_id[i];
    out->type = (fe_elem_type)m->elem_type[i];
    out->type_name = m->elem_tname[i] ? m->tname[m->elem_tname[i] - 1]
                                      : fe_elem_type_label(out->type, m->dim);
    out->nnodes = elem_info[out->type].nnodes;
    out->nodes = m->conn + m->elem_first[i];
    out->section = m->elem_section[i];
}

long fe_model_element_nearest(const fe_model *m, const double at[3], double centre[3],
                              double xi[3])
{
    double best = INFINITY;
    long id = 0;
    for (size_t e = 0; e < m->nelem; e++) {
        fe_element_view v;
        fe_model_element(m, e, &v);
        double c[3] = {0, 0, 0};
        for (int k = 0; k < v.nnodes; k++) {
            const double *x = fe_model_node_xyz(m, (size_t)fe_model_node_index(m, v.nodes[k]));
            for (int a = 0; a < 3; a++) c[a] += x[a] / v.nnodes;
        }
        const double d = hypot(hypot(c[0] - at[0], c[1] - at[1]), c[2] - at[2]);
        if (!(d < best)) continue;
        best = d;
        id = v.id;
        memcpy(centre, c, sizeof c);
        const int tri = v.type == FE_T3 || v.type == FE_T6 || v.type == FE_S3;
        const int tet = v.type == FE_TET4 || v.type == FE_TET10;
        const double z = tri ? 1.0 / 3 : tet ? 0.25 : 0;
        xi[0] = xi[1] = z;
        xi[2] = tet ? z : 0;
    }
    return id;
}

size_t fe_model_nmaterials(const fe_model *m) { return m->nmat; }
const fe_material *fe_model_material(const fe_model *m, int i) { return &m->mat[i]; }
size_t fe_model_nsections(const fe_model *m) { return m->nsec; }
const fe_section *fe_model_section(const fe_model *m, int i) { return &m->sec[i]; }

/* Names are case-insensitive (docs/formats.md); a set whose name matches
 * exactly wins over one that differs in case only (gmsh keeps case). */
static const fe__set *find_set(const fe__set *s, size_t n, const char *name)
{
    const fe__set *fold = NULL;
    for (size_t i = 0; i < n; i++) {
        if (!strcmp(s[i].name, name)) return &s[i];
        if (!fold && !strcasecmp(s[i].name, name)) fold = &s[i];
    }
    return fold;
}

const long *fe_model_nset(const fe_model *m, const char *name, size_t *n)
{
    const fe__set *s = find_set(m->nsets, m->nnsets, name);
    if (n) *n = s ? s->n : 0;
    return s ? s->ids : NULL;
}

const long *fe_model_elset(const fe_model *m, const char *name, size_t *n)
{
    const fe__set *s = find_set(m->elsets, m->nelsets, name);
    if (n) *n = s ? s->n : 0;
    return s ? s->ids : NULL;
}

size_t fe_model_nnsets(const fe_model *m) { return m->nnsets; }
const char *fe_model_nset_name(const fe_model *m, size_t i) { return m->nsets[i].name; }

fx_code fe_model_assign_section(fe_model *m, const char *elset, int section, fx_ctx *ctx)
{
    if (section < 0 || (size_t)section >= m->nsec)
        return FX_FAIL(ctx, FX_EINVAL, "section %d does not exist", section);
    size_t n;
    const long *ids = fe_model_elset(m, elset, &n);
    if (!ids) return FX_FAIL(ctx, FX_EINVAL, "element set '%s' does not exist", elset);
    for (size_t k = 0; k < n; k++) {
        long e = fe_model_element_index(m, ids[k]);
        if (e < 0)
            return FX_FAIL(ctx, FX_EINVAL, "element set '%s' names element %ld, which "
                           "does not exist", elset, ids[k]);
        m->elem_section[e] = section;
    }
    return FX_OK;
}
