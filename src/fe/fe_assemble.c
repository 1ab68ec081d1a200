/* Assembly of K and M from a model: input checks, DOF numbering, the
 * sparsity pattern, and one pass over the elements that adds each element
 * matrix straight into its precomputed value slots.
 *
 * Equations are numbered node by node (node insertion order), components
 * ascending, so the free DOFs of a node are consecutive.  The pattern is
 * built from the node graph: column j at node b holds, for every neighbour
 * node a < b, all free DOFs of a, then the free DOFs of b up to j.  The
 * offset of neighbour a inside every column of b is the same (goff), so an
 * element entry's slot is Ap[j] + goff(a in b) + (i - first(a)): no search
 * over rows, no triplets, and peak memory is the final matrices plus the
 * node graph. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fe_elem_impl.h"
#include <stdint.h>

#include "fe_impl.h"
#include "fe_system_impl.h"

typedef struct asm_state {
    const fe_model *m;
    fe_mass_kind mass;
    int dim;
    size_t nn, ne;
    long *conn;                  /* node indices, parallel to m->conn        */
    unsigned *active, *fixed;    /* component masks per node                 */
    unsigned *dep;               /* components dependent in an RBE2/RBE3     */
    fx_idx *first;               /* first intermediate equation of each node */
    int *nfree;                  /* its intermediate (not fixed) DOFs        */
    fx_idx *first_ind, *first_all;   /* first independent DOF, first DOF     */
    size_t n, nall, nind;        /* intermediate, all active, independent    */
    size_t *gp;                  /* node graph: neighbours a <= b of node b  */
    long *gi;
    size_t *goff;                /* offset of neighbour gi[k] in b's columns */
    size_t ng, capg;
    cholmod_sparse *K, *M;
} asm_state;

static void state_free(asm_state *s, fx_ctx *ctx)
{
    free(s->conn);
    free(s->active);
    free(s->fixed);
    free(s->first);
    free(s->nfree);
    free(s->dep);
    free(s->first_ind);
    free(s->first_all);
    free(s->gp);
    free(s->gi);
    free(s->goff);
    fx_sparse_free(&s->K, ctx);
    fx_sparse_free(&s->M, ctx);
}

/* ---- input checks ----------------------------------------------------- */
static fe_section_kind wanted_section(fe_elem_type t)
{
    switch (t) {
    case FE_TRUSS2: return FE_SEC_TRUSS;
    case FE_BEAM2:
    case FE_BEAM2_TIM: case FE_BEAM3: case FE_BEAM3R: return FE_SEC_BEAM;
    case FE_T3: case FE_Q4: case FE_T6: case FE_Q8: return FE_SEC_PLANE_STRESS;
    case FE_S3: case FE_S4: case FE_S8: return FE_SEC_SHELL;
    default: return FE_SEC_SOLID;
    }
}

static const char *section_kind_name(fe_section_kind k)
{
    static const char *const names[] = {"truss", "beam", "plane stress", "plane strain",
                                        "shell", "solid"};
    return (unsigned)k <= FE_SEC_SOLID ? names[k] : "unknown";
}

static int positive(double v) { return v > 0 && isfinite(v); }

#define ELEM_FAIL(ctx, v, ...)                                                      \
    elem_fail((ctx), __FILE__, __LINE__, (v), __VA_ARGS__)

static fx_code elem_fail(fx_ctx *ctx, const char *file, int line, const fe_element_view *v,
                         const char *fmt, ...) FX_PRINTF(5, 6);

static fx_code elem_fail(fx_ctx *ctx, const char *file, int line, const fe_element_view *v,
                         const char *fmt, ...)
{
    char what[600];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(what, sizeof what, fmt, ap);
    va_end(ap);
    return fx_fail_at(ctx, FX_EINVAL, file, line, NULL, 0, 0, "element %ld (%s): %s",
                      v->id, v->type_name, what);
}

/* An anisotropic material: solids only, a positive definite stiffness;
 * material axes that define a frame. */
static fx_code check_material_axes(fx_ctx *ctx, const fe_element_view *v,
                                   const fe_section *sec, const fe_material *mat,
                                   const double *Cp, fe_section_kind want)
{
    if (Cp) {
        if (want != FE_SEC_SOLID)
            return ELEM_FAIL(ctx, v, "material '%s' is anisotropic: only solid elements "
                             "take anisotropic elasticity", mat->name);
        double C[36];
        fe__unpack_stiffness(Cp, C);
        for (int k = 0; k < 36; k++)
            if (!isfinite(C[k]))
                return ELEM_FAIL(ctx, v, "material '%s': stiffness entry %d is %g",
                                 mat->name, k + 1, C[k]);
        if (!fe__small_posv(6, C, 0, NULL))
            return ELEM_FAIL(ctx, v, "material '%s': the elastic stiffness is not positive "
                             "definite", mat->name);
    }
    if (sec->csys == FE_CSYS_GLOBAL) return FX_OK;
    if (want != FE_SEC_SOLID)
        return ELEM_FAIL(ctx, v, "section '%s': material axes (an orientation) are "
                         "supported on solid sections only", sec->name);
    const double *a = sec->csys_a, *b = sec->csys_b;
    double u[3], w[3];
    for (int k = 0; k < 3; k++) {
        u[k] = sec->csys == FE_CSYS_RECT ? a[k] : b[k] - a[k];
        w[k] = b[k];
    }
    const double cr[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2],
                          u[0] * w[1] - u[1] * w[0]};
    const double nu2 = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
    const double nw2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
    const double nc2 = cr[0] * cr[0] + cr[1] * cr[1] + cr[2] * cr[2];
    if (!(nu2 > 0) || (sec->csys == FE_CSYS_RECT && !(nc2 > 1e-20 * nu2 * nw2)))
        return ELEM_FAIL(ctx, v, "section '%s': the orientation's points %s", sec->name,
                         sec->csys == FE_CSYS_RECT ? "a and b do not span a plane (a is "
                                                     "zero or b is parallel to it)"
                                                   : "a and b coincide (no axis)");
    return FX_OK;
}

static fx_code check_properties(const asm_state *s, const fe_element_view *v, fx_ctx *ctx)
{
    const fe_model *m = s->m;
    if (!fe__elem_dofs(v->type, s->dim))
        return ELEM_FAIL(ctx, v, "this element type is not available in a %s model",
                         s->dim == 2 ? "planar" : "spatial");
    if (v->section < 0 || (size_t)v->section >= fe_model_nsections(m))
        return ELEM_FAIL(ctx, v, "refers to section %d, which does not exist (the "
                         "model has %zu)", v->section, fe_model_nsections(m));
    const fe_section *sec = fe_model_section(m, v->section);
    const fe_section_kind want = wanted_section(v->type);
    const int plane_ok = want == FE_SEC_PLANE_STRESS && sec->kind == FE_SEC_PLANE_STRAIN;
    if (sec->kind != want && !plane_ok)
        return ELEM_FAIL(ctx, v, "section '%s' is a %s section, this element needs a %s "
                         "section", sec->name, section_kind_name(sec->kind),
                         section_kind_name(want));
    if (sec->material < 0 || (size_t)sec->material >= fe_model_nmaterials(m))
        return ELEM_FAIL(ctx, v, "section '%s' refers to material %d, which does not "
                         "exist", sec->name, sec->material);
    const fe_material *mat = fe_model_material(m, sec->material);
    const double *Cp = fe_model_material_stiffness(m, sec->material);
    fx_code rc = check_material_axes(ctx, v, sec, mat, Cp, want);
    if (rc) return rc;
    if (!Cp && !positive(mat->E))       /* an anisotropic one has no E, nu */
        return ELEM_FAIL(ctx, v, "material '%s': Young's modulus E = %g must be positive",
                         mat->name, mat->E);
    if (!Cp && !(mat->nu > -1 && mat->nu < 0.5))
        return ELEM_FAIL(ctx, v, "material '%s': Poisson's ratio nu = %g must lie in "
                         "(-1, 0.5)", mat->name, mat->nu);
    if (!positive(mat->rho))
        return ELEM_FAIL(ctx, v, "material '%s': density rho = %g must be positive",
                         mat->name, mat->rho);
    /* Eigenvalues scale as E / rho (anisotropic: C11 / rho): past the double
     * range, every frequency is infinite or NaN. */
    const double E = Cp ? Cp[0] : mat->E;
    if (!isfinite(E / mat->rho) || !(E / mat->rho > 1e-200))
        return ELEM_FAIL(ctx, v, "material '%s': %s / rho = %g / %g is out of "
                         "floating-point range", mat->name, Cp ? "C11" : "E", E, mat->rho);
    switch (want) {
    case FE_SEC_TRUSS:
        if (!positive(sec->area))
            return ELEM_FAIL(ctx, v, "section '%s': area %g must be positive", sec->name,
                             sec->area);
        break;
    case FE_SEC_BEAM:
        if (!positive(sec->area))
            return ELEM_FAIL(ctx, v, "section '%s': area %g must be positive", sec->name,
                             sec->area);
        if (!positive(sec->Iz))
            return ELEM_FAIL(ctx, v, "section '%s': Iz = %g must be positive%s",
                             sec->name, sec->Iz,
                             s->dim == 2 ? " (a planar beam bends about z)" : "");
        if (s->dim == 3 && !positive(sec->Iy))
            return ELEM_FAIL(ctx, v, "section '%s': Iy = %g must be positive", sec->name,
                             sec->Iy);
        if (s->dim == 3 && !positive(sec->J))
            return ELEM_FAIL(ctx, v, "section '%s': torsion constant J = %g must be "
                             "positive", sec->name, sec->J);
        if ((v->type == FE_BEAM2_TIM || v->type == FE_BEAM3 || v->type == FE_BEAM3R) && (!positive(sec->ky) || !positive(sec->kz)))
            return ELEM_FAIL(ctx, v, "section '%s': shear factors ky = %g, kz = %g must "
                             "be positive for a Timoshenko beam", sec->name, sec->ky,
                             sec->kz);
        break;
    case FE_SEC_SHELL:
        if (sec->nodal_thickness) {
            for (int a = 0; a < v->nnodes; a++) {
                const long i = fe_model_node_index(m, v->nodes[a]);
                if (i >= 0 && !((size_t)i < m->nnode_t && m->node_t[i] > 0))
                    return ELEM_FAIL(ctx, v, "section '%s' takes the thickness from the "
                                     "nodes, node %ld has none", sec->name, v->nodes[a]);
            }
            break;
        }
        /* fall through */
    case FE_SEC_PLANE_STRESS:
        if (!positive(sec->thickness))
            return ELEM_FAIL(ctx, v, "section '%s': thickness %g must be positive",
                             sec->name, sec->thickness);
        break;
    default:
        break;
    }
    return FX_OK;
}

/* Resolves node ids to indices, refuses missing and coincident nodes. */
static fx_code check_nodes(asm_state *s, size_t e, const fe_element_view *v, fx_ctx *ctx)
{
    const fe_model *m = s->m;
    long *idx = s->conn + m->elem_first[e];
    for (int k = 0; k < v->nnodes; k++) {
        idx[k] = fe_model_node_index(m, v->nodes[k]);
        if (idx[k] < 0)
            return ELEM_FAIL(ctx, v, "refers to node %ld, which does not exist",
                             v->nodes[k]);
    }
    double size = 0;
    for (int a = 0; a < v->nnodes; a++)
        for (int b = 0; b < a; b++) {
            const double *xa = m->xyz + 3 * idx[a], *xb = m->xyz + 3 * idx[b];
            size = fmax(size, fabs(xa[0] - xb[0]) + fabs(xa[1] - xb[1]) +
                                  fabs(xa[2] - xb[2]));
        }
    for (int a = 0; a < v->nnodes; a++)
        for (int b = 0; b < a; b++) {
            const double *xa = m->xyz + 3 * idx[a], *xb = m->xyz + 3 * idx[b];
            const double d = fabs(xa[0] - xb[0]) + fabs(xa[1] - xb[1]) +
                             (s->dim == 3 ? fabs(xa[2] - xb[2]) : 0);
            if (!(d > 1e-12 * size))
                return ELEM_FAIL(ctx, v, "nodes %ld and %ld coincide", v->nodes[b],
                                 v->nodes[a]);
        }
    return FX_OK;
}

static long node_or_fail(const fe_model *m, long id, const char *what, fx_ctx *ctx)
{
    long i = fe_model_node_index(m, id);
    if (i < 0) FX_FAIL(ctx, FX_EINVAL, "%s at node %ld: no such node", what, id);
    return i;
}

/* Components a point mass or spring may use in a model of dimension dim. */
static unsigned dim_mask(int dim)
{
    return dim == 2 ? FE_DOF_BIT(FE_UX) | FE_DOF_BIT(FE_UY) | FE_DOF_BIT(FE_RZ)
                    : FE_DOFS_ALL;
}

/* Element, point-mass and spring checks; activates the DOFs they use. */
static fx_code check_and_activate(asm_state *s, fx_ctx *ctx)
{
    const fe_model *m = s->m;
    fx_code rc;
    for (size_t e = 0; e < s->ne; e++) {
        fe_element_view v;
        fe_model_element(m, e, &v);
        if ((rc = check_properties(s, &v, ctx)) || (rc = check_nodes(s, e, &v, ctx)))
            return rc;
        const unsigned mask = fe__elem_dofs(v.type, s->dim);
        const long *idx = s->conn + m->elem_first[e];
        for (int k = 0; k < v.nnodes; k++) s->active[idx[k]] |= mask;
    }
    for (size_t k = 0; k < m->npmass; k++) {
        const fe__pmass *p = &m->pmass[k];
        long i = node_or_fail(m, p->node, "point mass", ctx);
        if (i < 0) return fx_ctx_code(ctx);
        for (int c = 0; c < 6; c++)
            if (!isfinite(p->inertia[c]))
                return FX_FAIL(ctx, FX_EINVAL, "point mass at node %ld: inertia entry %d "
                               "is %g", p->node, c + 1, p->inertia[c]);
        s->active[i] |= s->dim == 2 ? FE_DOF_BIT(FE_UX) | FE_DOF_BIT(FE_UY) : FE_DOFS_TRANS;
        for (int c = 0; c < 3; c++)
            if (p->inertia[c] != 0 && (s->dim == 3 || c == 2))
                s->active[i] |= FE_DOF_BIT(FE_RX + c);
    }
    for (size_t k = 0; k < m->nspring; k++) {
        const fe__spring *p = &m->spring[k];
        long i1 = node_or_fail(m, p->n1, "spring", ctx);
        if (i1 < 0) return fx_ctx_code(ctx);
        long i2 = p->n2 ? node_or_fail(m, p->n2, "spring", ctx) : -1;
        if (p->n2 && i2 < 0) return fx_ctx_code(ctx);
        if (!positive(p->k))
            return FX_FAIL(ctx, FX_EINVAL, "spring at node %ld %s: stiffness %g must be "
                           "positive", p->n1, p->c1 ? fe_dof_name(p->c1) : "(axial)", p->k);
        if (p->c1 == 0) {            /* axial: the translations of both nodes */
            const double *x1 = m->xyz + 3 * i1, *x2 = m->xyz + 3 * i2;
            if (x1[0] == x2[0] && x1[1] == x2[1] && x1[2] == x2[2])
                return FX_FAIL(ctx, FX_EINVAL, "axial spring between nodes %ld and %ld: "
                               "the nodes coincide (no axis)", p->n1, p->n2);
            const unsigned t = dim_mask(s->dim) & FE_DOFS_TRANS;
            s->active[i1] |= t;
            s->active[i2] |= t;
            continue;
        }
        if (!(dim_mask(s->dim) & FE_DOF_BIT(p->c1)) ||
            (p->n2 && !(dim_mask(s->dim) & FE_DOF_BIT(p->c2))))
            return FX_FAIL(ctx, FX_EINVAL, "spring at node %ld: a planar model has "
                           "components UX UY RZ only", p->n1);
        if (i1 == i2 && p->c1 == p->c2)
            return FX_FAIL(ctx, FX_EINVAL, "spring at node %ld %s connects the DOF to "
                           "itself", p->n1, fe_dof_name(p->c1));
        s->active[i1] |= FE_DOF_BIT(p->c1);
        if (p->n2) s->active[i2] |= FE_DOF_BIT(p->c2);
    }
    return fe__mpc_activate(m, s->active, s->dep, ctx);
}

static fx_code apply_constraints(asm_state *s, const fe_assemble_opts *o, fx_ctx *ctx)
{
    const fe_model *m = s->m;
    if (o->keep_spc) return FX_OK;
    for (size_t k = 0; k < m->nspc; k++) {
        long i = node_or_fail(m, m->spc[k].node, "constraint", ctx);
        if (i < 0) return fx_ctx_code(ctx);
        s->fixed[i] |= m->spc[k].mask & s->active[i];   /* inactive: nothing to fix */
    }
    for (const char *const *name = o->fix_nsets; name && *name; name++) {
        size_t n;
        const long *ids = fe_model_nset(m, *name, &n);
        if (!ids)
            return FX_FAIL(ctx, FX_EINVAL, "node set '%s' to clamp does not exist", *name);
        for (size_t k = 0; k < n; k++) {
            long i = node_or_fail(m, ids[k], "clamped set", ctx);
            if (i < 0) return fx_ctx_code(ctx);
            s->fixed[i] = s->active[i];
        }
    }
    for (size_t i = 0; i < s->nn; i++)
        if (s->fixed[i] & s->dep[i]) {
            int c = 1;
            while (!(s->fixed[i] & s->dep[i] & FE_DOF_BIT(c))) c++;
            return FX_FAIL(ctx, FX_EINVAL, "node %ld %s is both fixed and dependent in an "
                           "RBE2/RBE3 coupling or an equation; fix the coupling's "
                           "independent node instead", m->node_id[i], fe_dof_name(c));
        }
    return FX_OK;
}

static void number_dofs(asm_state *s)
{
    size_t eq = 0, all = 0, ind = 0;
    for (size_t i = 0; i < s->nn; i++) {
        s->first[i] = (fx_idx)eq;
        s->first_all[i] = (fx_idx)all;
        s->first_ind[i] = (fx_idx)ind;
        const int nf = fe__mask_count(s->active[i] & ~s->fixed[i]);
        s->nfree[i] = nf;
        eq += (size_t)nf;
        all += (size_t)fe__mask_count(s->active[i]);
        ind += (size_t)fe__mask_count(s->active[i] & ~s->fixed[i] & ~s->dep[i]);
    }
    s->n = eq;
    s->nall = all;
    s->nind = ind;
}

/* Equation of component c (1..6) of node i, -1 if inactive or fixed. */
static fx_idx eq_of(const asm_state *s, long i, int c)
{
    const unsigned bit = FE_DOF_BIT(c), freem = s->active[i] & ~s->fixed[i];
    if (!(freem & bit)) return -1;
    return s->first[i] + fe__mask_count(freem & (bit - 1));
}

/* ---- the node graph and the pattern ----------------------------------- */
static int cmp_long(const void *a, const void *b)
{
    const long x = *(const long *)a, y = *(const long *)b;
    return (x > y) - (x < y);
}

static fx_code build_graph(asm_state *s, fx_ctx *ctx)
{
    const fe_model *m = s->m;
    /* Incidence: node -> items (elements, then two-node springs). */
    size_t *ip = fx_calloc(ctx, s->nn + 1, sizeof *ip);
    size_t *ii = NULL;
    long *mark = fx_malloc(ctx, s->nn, sizeof *mark);
    fx_code rc = FX_OK;
    if (!ip || !mark) goto fail;
    for (size_t e = 0; e < s->ne; e++) {
        const size_t f = m->elem_first[e];
        const int nn = fe_elem_type_nnodes((fe_elem_type)m->elem_type[e]);
        for (int k = 0; k < nn; k++) ip[s->conn[f + k] + 1]++;
    }
    for (size_t k = 0; k < m->nspring; k++)
        if (m->spring[k].n2) {
            ip[fe_model_node_index(m, m->spring[k].n1) + 1]++;
            ip[fe_model_node_index(m, m->spring[k].n2) + 1]++;
        }
    for (size_t i = 0; i < s->nn; i++) ip[i + 1] += ip[i];
    if (!(ii = fx_malloc(ctx, ip[s->nn] + 1, sizeof *ii))) goto fail;
    for (size_t e = 0; e < s->ne; e++) {
        const size_t f = m->elem_first[e];
        const int nn = fe_elem_type_nnodes((fe_elem_type)m->elem_type[e]);
        for (int k = 0; k < nn; k++) ii[ip[s->conn[f + k]]++] = e;
    }
    for (size_t k = 0; k < m->nspring; k++)
        if (m->spring[k].n2) {
            ii[ip[fe_model_node_index(m, m->spring[k].n1)]++] = s->ne + k;
            ii[ip[fe_model_node_index(m, m->spring[k].n2)]++] = s->ne + k;
        }
    for (size_t i = s->nn; i > 0; i--) ip[i] = ip[i - 1];
    ip[0] = 0;

    for (size_t i = 0; i < s->nn; i++) mark[i] = -1;
    if (!(s->gp = fx_malloc(ctx, s->nn + 1, sizeof *s->gp))) goto fail;
    s->ng = 0;
    for (size_t b = 0; b < s->nn; b++) {
        s->gp[b] = s->ng;
        if (!s->nfree[b]) continue;
        for (size_t q = ip[b]; q < ip[b + 1]; q++) {
            long nodes2[2];
            const long *nodes;
            int nn;
            if (ii[q] < s->ne) {
                nodes = s->conn + m->elem_first[ii[q]];
                nn = fe_elem_type_nnodes((fe_elem_type)m->elem_type[ii[q]]);
            } else {
                const fe__spring *p = &m->spring[ii[q] - s->ne];
                nodes2[0] = fe_model_node_index(m, p->n1);
                nodes2[1] = fe_model_node_index(m, p->n2);
                nodes = nodes2;
                nn = 2;
            }
            for (int k = 0; k < nn; k++) {
                const long a = nodes[k];
                if ((size_t)a > b || mark[a] == (long)b || !s->nfree[a]) continue;
                mark[a] = (long)b;
                if (fx_grow((void **)&s->gi, &s->capg, s->ng + 1, sizeof *s->gi, ctx))
                    goto fail;
                s->gi[s->ng++] = a;
            }
        }
        if (mark[b] != (long)b) {              /* point masses, grounded springs */
            if (fx_grow((void **)&s->gi, &s->capg, s->ng + 1, sizeof *s->gi, ctx))
                goto fail;
            s->gi[s->ng++] = (long)b;
        }
        qsort(s->gi + s->gp[b], s->ng - s->gp[b], sizeof *s->gi, cmp_long);
    }
    s->gp[s->nn] = s->ng;
    if (!(s->goff = fx_malloc(ctx, s->ng + 1, sizeof *s->goff))) goto fail;
    for (size_t b = 0; b < s->nn; b++) {
        size_t off = 0;
        for (size_t k = s->gp[b]; k < s->gp[b + 1]; k++) {
            s->goff[k] = off;
            off += (size_t)s->nfree[s->gi[k]];
        }
    }
    goto done;
fail:
    rc = fx_ctx_code(ctx);
done:
    free(ip);
    free(ii);
    free(mark);
    return rc;
}

/* Offset of neighbour a among node b's neighbours (a <= b, in the graph). */
static size_t graph_off(const asm_state *s, long a, long b)
{
    size_t lo = s->gp[b], hi = s->gp[b + 1];
    while (hi - lo > 1) {
        const size_t mid = (lo + hi) / 2;
        if (s->gi[mid] <= a) lo = mid;
        else hi = mid;
    }
    return s->goff[lo];
}

/* Upper-triangle pattern over the graph, or (self_only) over each node's
 * own block, as used by a lumped mass. */
static fx_code build_pattern(const asm_state *s, int self_only, cholmod_sparse **out,
                             fx_ctx *ctx)
{
    size_t nnz = 0;
    for (size_t b = 0; b < s->nn; b++) {
        const size_t nf = (size_t)s->nfree[b];
        if (!nf) continue;
        size_t below = 0;
        if (!self_only)
            for (size_t k = s->gp[b]; k < s->gp[b + 1]; k++)
                if ((size_t)s->gi[k] != b) below += (size_t)s->nfree[s->gi[k]];
        nnz += nf * below + nf * (nf + 1) / 2;
    }
    cholmod_sparse *A = cholmod_l_allocate_sparse(s->n, s->n, nnz, 1, 1, 1, CHOLMOD_REAL,
                                                  fx_cholmod(ctx));
    if (!A) return fx_cholmod_fail(ctx, "allocating the matrix pattern");
    fx_idx *Ap = A->p, *Ai = A->i;
    size_t p = 0;
    for (size_t b = 0; b < s->nn; b++)
        for (int r = 0; r < s->nfree[b]; r++) {
            const fx_idx j = s->first[b] + r;
            Ap[j] = (fx_idx)p;
            if (!self_only)
                for (size_t k = s->gp[b]; k < s->gp[b + 1]; k++) {
                    const long a = s->gi[k];
                    if ((size_t)a == b) continue;
                    for (int t = 0; t < s->nfree[a]; t++) Ai[p++] = s->first[a] + t;
                }
            for (int t = 0; t <= r; t++) Ai[p++] = s->first[b] + t;
        }
    Ap[s->n] = (fx_idx)p;
    memset(A->x, 0, nnz * sizeof(double));
    *out = A;
    return FX_OK;
}

/* ---- element loop ----------------------------------------------------- */
/* Element matrices are integrated on fx_threads() threads, a chunk of
 * elements at a time, into a buffer; they are added to K and M by one
 * thread in element order, so the sums are bit-identical to a serial
 * loop.  A worker has its own scratch and context: an element that fails
 * is integrated again on the caller's context for the error message. */
enum { ASM_CHUNK = 256, ASM_STRIDE = 2 * FE__MAXDOF * FE__MAXDOF };

typedef struct asm_job {
    const asm_state *s;
    size_t e0, ne;               /* elements e0 .. e0 + ne - 1 of the chunk */
    int np, lumped;
    double *buf;                 /* ne x ASM_STRIDE: ke, then me            */
    fe__ws ws[FX_THREADS_MAX];
    fx_ctx *tctx[FX_THREADS_MAX];
    size_t bad[FX_THREADS_MAX];  /* first element that failed, or SIZE_MAX  */
} asm_job;

/* 1 when element e's matrices ke and me (nd x nd each) are finite: x * 0
 * is 0 for finite x and NaN otherwise, and NaN survives the sum. */
static int finite_matrices(const fe_model *m, int dim, size_t e, const double *ke,
                           const double *me)
{
    fe_element_view v;
    fe_model_element(m, e, &v);
    const unsigned mask = fe__elem_dofs(v.type, dim);
    int nc = 0;
    for (int c = 1; c <= 6; c++) nc += (mask & FE_DOF_BIT(c)) != 0;
    const size_t nd = (size_t)nc * (size_t)v.nnodes;
    double s = 0;
    for (size_t i = 0; i < nd * nd; i++) s += ke[i] * 0.0 + me[i] * 0.0;
    return s == 0;
}

static int asm_part(void *arg, int k)
{
    asm_job *j = arg;
    const asm_state *s = j->s;
    const fe_model *m = s->m;
    j->bad[k] = SIZE_MAX;
    for (size_t q = (size_t)k; q < j->ne; q += (size_t)j->np) {
        const size_t e = j->e0 + q;
        double *ke = j->buf + q * ASM_STRIDE, *me = ke + FE__MAXDOF * FE__MAXDOF;
        const long *idx = s->conn + m->elem_first[e];
        fe__elem el;
        fe__elem_load(m, e, idx, &el);
        if (fe__elem_matrices(&el, ke, me, &j->ws[k], j->tctx[k]) ||
            !finite_matrices(m, s->dim, e, ke, me)) {
            j->bad[k] = e;
            return 1;
        }
        if (j->lumped) {
            fe_element_view v;
            fe_model_element(m, e, &v);
            const unsigned mask = fe__elem_dofs(v.type, s->dim);
            int comps[6], nc = 0;
            for (int c = 1; c <= 6; c++)
                if (mask & FE_DOF_BIT(c)) comps[nc++] = c;
            fe__lump_mass(s->mass, v.nnodes, nc, comps, me);
        }
    }
    return 0;
}

static fx_code add_elements(asm_state *s, fx_ctx *ctx)
{
    const fe_model *m = s->m;
    const int lumped = s->mass != FE_MASS_CONSISTENT;
    int np = fx_threads();
    if ((size_t)np > s->ne / 64 + 1) np = (int)(s->ne / 64 + 1);   /* small models */
    asm_job *j = fx_calloc(ctx, 1, sizeof *j);
    if (!j) return fx_ctx_code(ctx);
    *j = (asm_job){.s = s, .np = np, .lumped = lumped};
    j->buf = fx_malloc(ctx, (size_t)ASM_CHUNK * ASM_STRIDE, sizeof *j->buf);
    fx_code rc = fx_ctx_code(ctx);
    for (int k = 0; k < np && !rc; k++) {
        j->ws[k].buf = fx_malloc(ctx, FE__WS_DOUBLES, sizeof(double));
        j->tctx[k] = k ? fx_ctx_create() : ctx;
        if (!j->ws[k].buf) rc = fx_ctx_code(ctx);
        else if (!j->tctx[k]) rc = FX_FAIL(ctx, FX_ENOMEM, "assembly: worker context");
    }
    if (!j->buf && !rc) rc = fx_ctx_code(ctx);
    fx_idx *Kp = s->K->p, *Mp = s->M->p;
    double *Kx = s->K->x, *Mx = s->M->x;
    for (size_t e0 = 0; e0 < s->ne && !rc; e0 += ASM_CHUNK) {
        j->e0 = e0;
        j->ne = s->ne - e0 < ASM_CHUNK ? s->ne - e0 : ASM_CHUNK;
        if (np > 1 ? fx_run_parts(np, asm_part, j) : asm_part(j, 0)) {
            size_t bad = SIZE_MAX;
            for (int k = 0; k < np; k++)
                if (j->bad[k] < bad) bad = j->bad[k];
            fe__elem el;
            fe__elem_load(m, bad, s->conn + m->elem_first[bad], &el);
            rc = fe__elem_matrices(&el, j->buf, j->buf + FE__MAXDOF * FE__MAXDOF,
                                   &j->ws[0], ctx);
            if (!rc && !finite_matrices(m, s->dim, bad, j->buf,
                                        j->buf + FE__MAXDOF * FE__MAXDOF)) {
                fe_element_view v;
                fe_model_element(m, bad, &v);
                rc = ELEM_FAIL(ctx, &v, "its stiffness or mass matrix is not finite: "
                               "material '%s' (E = %g, rho = %g) is out of floating-point "
                               "range", el.mat->name, el.mat->E, el.mat->rho);
            }
            if (!rc) rc = FX_FAIL(ctx, FX_EEXTERN, "assembly: element %zu failed "
                                  "on a worker thread only", bad);
            break;
        }
        for (size_t q = 0; q < j->ne; q++) {
            const size_t e = e0 + q;
            const double *ke = j->buf + q * ASM_STRIDE, *me = ke + FE__MAXDOF * FE__MAXDOF;
            fe_element_view v;
            fe_model_element(m, e, &v);
            const long *idx = s->conn + m->elem_first[e];
            const unsigned mask = fe__elem_dofs(v.type, s->dim);
            int comps[6], nc = 0;
            for (int c = 1; c <= 6; c++)
                if (mask & FE_DOF_BIT(c)) comps[nc++] = c;
            const int nd = nc * v.nnodes;
            fx_idx g[FE__MAXDOF];
            for (int r = 0; r < nd; r++) g[r] = eq_of(s, idx[r / nc], comps[r % nc]);
            /* Slot base of each node pair: Ap[j] + base + i. */
            fx_idx base[FE__MAXNODE][FE__MAXNODE];
            for (int lb = 0; lb < v.nnodes; lb++)
                for (int la = 0; la < v.nnodes; la++)
                    if (idx[la] <= idx[lb] && s->nfree[idx[la]] && s->nfree[idx[lb]])
                        base[la][lb] = (fx_idx)graph_off(s, idx[la], idx[lb]) -
                                       s->first[idx[la]];
            for (int qq = 0; qq < nd; qq++) {
                const fx_idx jj = g[qq];
                if (jj < 0) continue;
                const int lb = qq / nc;
                for (int p = 0; p < nd; p++) {
                    const fx_idx i = g[p];
                    if (i < 0 || i > jj) continue;
                    const int la = p / nc;
                    const fx_idx slot = Kp[jj] + base[la][lb] + i;
                    Kx[slot] += ke[p + qq * nd];
                    if (!lumped) Mx[slot] += me[p + qq * nd];
                }
                if (lumped) Mx[Mp[jj] + jj - s->first[idx[lb]]] += me[qq + qq * nd];
            }
        }
        fx_progress(ctx, "assembling", (double)(e0 + j->ne), (double)s->ne);
    }
    fx_progress_end(ctx);
    for (int k = 0; k < np; k++) {
        free(j->ws[k].buf);
        if (k) fx_ctx_destroy(&j->tctx[k]);
    }
    free(j->buf);
    free(j);
    return rc;
}

/* Slot of (i, j), i <= j, both at node b, in a matrix with pattern kind. */
static fx_idx self_slot(const asm_state *s, const cholmod_sparse *A, int self_only, long b,
                        fx_idx i, fx_idx j)
{
    const fx_idx *Ap = A->p;
    const fx_idx off = self_only ? 0 : (fx_idx)graph_off(s, b, b);
    return Ap[j] + off + i - s->first[b];
}

static void add_point_masses(asm_state *s)
{
    const fe_model *m = s->m;
    const int self_only = s->mass != FE_MASS_CONSISTENT;
    double *Mx = s->M->x;
    for (size_t k = 0; k < m->npmass; k++) {
        const fe__pmass *p = &m->pmass[k];
        const long b = fe_model_node_index(m, p->node);
        /* 6 x 6 nodal mass: m I on translations, the inertia tensor on
         * rotations (J11 J22 J33 J12 J13 J23). */
        const double *J = p->inertia;
        double mm[6][6] = {{0}};
        for (int c = 0; c < 3; c++) mm[c][c] = p->mass;
        mm[3][3] = J[0], mm[4][4] = J[1], mm[5][5] = J[2];
        mm[3][4] = mm[4][3] = J[3];
        mm[3][5] = mm[5][3] = J[4];
        mm[4][5] = mm[5][4] = J[5];
        for (int cj = 1; cj <= 6; cj++) {
            const fx_idx j = eq_of(s, b, cj);
            if (j < 0) continue;
            for (int ci = 1; ci <= cj; ci++) {
                const fx_idx i = eq_of(s, b, ci);
                if (i < 0 || mm[ci - 1][cj - 1] == 0) continue;
                Mx[self_slot(s, s->M, self_only, b, i, j)] += mm[ci - 1][cj - 1];
            }
        }
    }
}

/* k n n' on the translations of nodes a and b (n the unit vector from a
 * to b): K_aa = K_bb = k n n', K_ab = -k n n'. */
static void add_axial_spring(asm_state *s, long a, long b, double k)
{
    const fe_model *m = s->m;
    const fx_idx *Kp = s->K->p;
    double *Kx = s->K->x;
    const double *xa = m->xyz + 3 * a, *xb = m->xyz + 3 * b;
    double n[3], L = 0;
    for (int c = 0; c < 3; c++) {
        n[c] = xb[c] - xa[c];
        L += n[c] * n[c];
    }
    L = sqrt(L);
    const int nc = s->dim == 2 ? 2 : 3;
    for (int ci = 1; ci <= nc; ci++)
        for (int cj = 1; cj <= nc; cj++) {
            const double v = k * n[ci - 1] * n[cj - 1] / (L * L);
            const fx_idx ia = eq_of(s, a, ci), ja = eq_of(s, a, cj);
            const fx_idx ib = eq_of(s, b, ci), jb = eq_of(s, b, cj);
            if (ia >= 0 && ja >= 0 && ia <= ja) Kx[self_slot(s, s->K, 0, a, ia, ja)] += v;
            if (ib >= 0 && jb >= 0 && ib <= jb) Kx[self_slot(s, s->K, 0, b, ib, jb)] += v;
            /* the coupling (a ci, b cj), in the column of the later equation */
            if (ia < 0 || jb < 0) continue;
            const long na = ia < jb ? a : b, nb = ia < jb ? b : a;
            const fx_idx r = ia < jb ? ia : jb, c = ia < jb ? jb : ia;
            Kx[Kp[c] + (fx_idx)graph_off(s, na, nb) + r - s->first[na]] -= v;
        }
}

static void add_springs(asm_state *s)
{
    const fe_model *m = s->m;
    const fx_idx *Kp = s->K->p;
    double *Kx = s->K->x;
    for (size_t k = 0; k < m->nspring; k++) {
        const fe__spring *p = &m->spring[k];
        const long a = fe_model_node_index(m, p->n1);
        const long b = p->n2 ? fe_model_node_index(m, p->n2) : -1;
        if (p->c1 == 0) {
            add_axial_spring(s, a, b, p->k);
            continue;
        }
        const fx_idx i = eq_of(s, a, p->c1), j = b >= 0 ? eq_of(s, b, p->c2) : -1;
        if (i >= 0) Kx[self_slot(s, s->K, 0, a, i, i)] += p->k;
        if (j >= 0) Kx[self_slot(s, s->K, 0, b, j, j)] += p->k;
        if (i >= 0 && j >= 0) {
            /* the coupling, in the column of the later equation */
            const long na = i < j ? a : b, nb = i < j ? b : a;
            const fx_idx r = i < j ? i : j, c = i < j ? j : i;
            Kx[Kp[c] + (fx_idx)graph_off(s, na, nb) + r - s->first[na]] -= p->k;
        }
    }
}

/* ---- the system --------------------------------------------------------- */
/* Couplings: K = Tint' K_int Tint and M likewise; T = Tall. */
static fx_code eliminate_couplings(asm_state *s, fe_system *sys, fx_ctx *ctx)
{
    const fe__dofmap map = {s->nn, s->dim, s->active, s->fixed, s->dep, s->first_all,
                            s->first, s->first_ind, s->nall, s->n, s->nind};
    cholmod_sparse *Ti = NULL;
    fx_idx *col = fx_malloc(ctx, s->n + 1, sizeof *col);   /* of each int row */
    if (!col) return fx_ctx_code(ctx);
    for (size_t i = 0; i < s->nn; i++) {
        const unsigned free_dofs = s->active[i] & ~s->fixed[i];
        const unsigned ind = free_dofs & ~s->dep[i];
        for (int c = 1; c <= 6; c++)
            if (free_dofs & FE_DOF_BIT(c))
                col[s->first[i] + fe__rank(free_dofs, c)] =
                    ind & FE_DOF_BIT(c) ? s->first_ind[i] + fe__rank(ind, c) : -1;
    }
    fx_code rc = fe__mpc_transform(s->m, &map, &Ti, &sys->T, ctx);
    if (!rc && !(rc = fe__congruence(s->K, Ti, col, &sys->K, ctx)))
        rc = fe__congruence(s->M, Ti, col, &sys->M, ctx);
    free(col);
    fx_sparse_free(&Ti, ctx);
    return rc;
}

static fx_code make_system(asm_state *s, fe_system **out, fx_ctx *ctx)
{
    fe_system *sys = NULL;
    fx_code rc = fe__system_alloc(&sys, s->nind, s->nall, ctx);
    if (rc) return rc;
    const int mpc = s->m->nrbe2 + s->m->nrbe3 + s->m->neq > 0;
    cholmod_sparse *T = NULL;
    if (!mpc && s->nall != s->n) {
        /* u_all = T u: a selection, the fixed rows are zero. */
        T = cholmod_l_allocate_sparse(s->nall, s->n, s->n, 1, 1, 0, CHOLMOD_REAL,
                                      fx_cholmod(ctx));
        if (!T) {
            fe_system_destroy(&sys, ctx);
            return fx_cholmod_fail(ctx, "allocating T");
        }
    }
    for (size_t i = 0; i < s->nn; i++) {
        const unsigned ind = s->active[i] & ~s->fixed[i] & ~s->dep[i];
        for (int c = 1; c <= 6; c++) {
            if (!(s->active[i] & FE_DOF_BIT(c))) continue;
            const fx_idx all = s->first_all[i] + fe__rank(s->active[i], c);
            sys->all_node[all] = s->m->node_id[i];
            sys->all_comp[all] = c;
            if (!(ind & FE_DOF_BIT(c))) continue;
            const fx_idx eq = s->first_ind[i] + fe__rank(ind, c);
            sys->node[eq] = s->m->node_id[i];
            sys->comp[eq] = c;
            if (T) {
                ((fx_idx *)T->p)[eq] = eq;
                ((fx_idx *)T->i)[eq] = all;
                ((double *)T->x)[eq] = 1.0;
            }
        }
    }
    if (T) ((fx_idx *)T->p)[s->n] = (fx_idx)s->n;
    sys->T = T;
    if ((rc = fe__system_index(sys, ctx))) goto fail;
    if (mpc) {
        if ((rc = eliminate_couplings(s, sys, ctx))) goto fail;
    } else {
        sys->K = s->K;
        sys->M = s->M;
        s->K = s->M = NULL;
    }
    sys->model = s->m;
    sys->assembled = 1;
    *out = sys;
    return FX_OK;
fail:
    fe_system_destroy(&sys, ctx);
    return rc;
}

fx_code fe_assemble(const fe_model *m, const fe_assemble_opts *opts, fe_system **out,
                    fx_ctx *ctx)
{
    const fe_assemble_opts defaults = {FE_MASS_CONSISTENT, 0, NULL};
    const fe_assemble_opts *o = opts ? opts : &defaults;
    if ((unsigned)o->mass > FE_MASS_HRZ)
        return FX_FAIL(ctx, FX_EINVAL, "fe_assemble: unknown mass kind %d", (int)o->mass);
    asm_state s = {.m = m, .mass = o->mass, .dim = m->dim, .nn = m->nnodes,
                   .ne = m->nelem};
    double t0 = fx_wtime();
    fx_code rc = FX_OK;
    s.conn = fx_malloc(ctx, m->nconn + 1, sizeof *s.conn);
    s.active = fx_calloc(ctx, s.nn + 1, sizeof *s.active);
    s.fixed = fx_calloc(ctx, s.nn + 1, sizeof *s.fixed);
    s.first = fx_malloc(ctx, s.nn + 1, sizeof *s.first);
    s.nfree = fx_malloc(ctx, s.nn + 1, sizeof *s.nfree);
    s.dep = fx_calloc(ctx, s.nn + 1, sizeof *s.dep);
    s.first_ind = fx_malloc(ctx, s.nn + 1, sizeof *s.first_ind);
    s.first_all = fx_malloc(ctx, s.nn + 1, sizeof *s.first_all);
    if (!s.conn || !s.active || !s.fixed || !s.first || !s.nfree || !s.dep ||
        !s.first_ind || !s.first_all)
        goto fail;
    if ((rc = check_and_activate(&s, ctx)) || (rc = apply_constraints(&s, o, ctx)) ||
        (rc = fe__mpc_rbe3_dependent(m, s.fixed, s.dep, ctx)))
        goto fail;
    number_dofs(&s);
    if (s.nind == 0) {
        rc = FX_FAIL(ctx, FX_EINVAL, "model%s%s has no free degrees of freedom "
                     "(no elements, or everything is fixed)", m->source ? " " : "",
                     m->source ? m->source : "");
        goto fail;
    }
    fx_timing_add(ctx, "fe check and numbering", fx_wtime() - t0);
    t0 = fx_wtime();
    if ((rc = build_graph(&s, ctx)) || (rc = build_pattern(&s, 0, &s.K, ctx)) ||
        (rc = build_pattern(&s, o->mass != FE_MASS_CONSISTENT, &s.M, ctx)))
        goto fail;
    fx_timing_add(ctx, "fe pattern", fx_wtime() - t0);
    t0 = fx_wtime();
    if ((rc = add_elements(&s, ctx))) goto fail;
    add_point_masses(&s);
    add_springs(&s);
    fx_timing_add(ctx, "fe element matrices", fx_wtime() - t0);
    if ((rc = make_system(&s, out, ctx))) goto fail;
    state_free(&s, ctx);
    if (fe_model_has_preload(m) && (rc = fe__prestress(*out, ctx))) {
        fe_system_destroy(out, ctx);
        return rc;
    }
    return FX_OK;
fail:
    if (!rc) rc = fx_ctx_code(ctx);
    state_free(&s, ctx);
    return rc;
}

fx_code fe_system_check_stiffness(const fe_system *s, fx_idx *bad_eq, fx_ctx *ctx)
{
    if (bad_eq) *bad_eq = -1;
    char dof[96];
    /* A zero diagonal names the DOF exactly; otherwise the factorization's
     * failing column is a DOF of the singular part. */
    for (size_t j = 0; j < s->n; j++)
        if (!(fx_sparse_get(s->K, (fx_idx)j, (fx_idx)j) > 0)) {
            if (bad_eq) *bad_eq = (fx_idx)j;
            return FX_FAIL(ctx, FX_ENOTSPD, "stiffness: %s has no stiffness (zero "
                           "diagonal: nothing elastic acts on it - a truss node's "
                           "rotation, a shell's drilling, or a node held only by "
                           "masses)", fe_system_describe_dof(s, j, dof, sizeof dof));
        }
    fx_chol *F = NULL;
    fx_idx col = -1;
    fx_code rc = fx_chol_create(&F, s->K, "stiffness", &col, ctx);
    fx_chol_destroy(&F, ctx);
    if (rc == FX_ENOTSPD && col >= 0) {
        if (bad_eq) *bad_eq = col;
        return FX_PREFIX(ctx, FX_ENOTSPD, "K is singular at %s",
                         fe_system_describe_dof(s, (size_t)col, dof, sizeof dof));
    }
    return rc;
}
