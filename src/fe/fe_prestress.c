/* Preload and prestress: the static state a model's stiffness is taken
 * about (CalculiX's *STATIC step before a *STEP, PERTURBATION *FREQUENCY).
 * The load over all DOFs is f = nodal forces + body loads - K u_p: a body
 * load is each element's consistent mass times the load field at its nodes
 * (rho g, rho omega^2 r: exact for fields the element interpolates), u_p
 * the prescribed displacements of fixed DOFs.  K u = T' f is solved with
 * CHOLMOD and K becomes K + K_sigma(T u + u_p) (fe__geometric_all). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fe_elem_impl.h"
#include "fe_impl.h"
#include "fe_system_impl.h"
#include "flexcms/sparse.h"

void fe__preload_free(fe__preload *p)
{
    if (!p) return;
    free(p->force);
    free(p->disp);
    free(p->body);
    free(p);
}

static fe__preload *preload(fe_model *m, fx_ctx *ctx)
{
    if (!m->pre) m->pre = fx_calloc(ctx, 1, sizeof *m->pre);
    return m->pre;
}

static fx_code add_pload(fe_model *m, int disp, long node, int comp, double value,
                         fx_ctx *ctx)
{
    const char *what = disp ? "prescribed displacement" : "nodal load";
    if (fe_model_node_index(m, node) < 0)
        return FX_FAIL(ctx, FX_EINVAL, "%s: node %ld does not exist", what, node);
    if (comp < 1 || comp > 6)
        return FX_FAIL(ctx, FX_EINVAL, "%s at node %ld: component %d is not 1..6", what,
                       node, comp);
    if (!isfinite(value))
        return FX_FAIL(ctx, FX_EINVAL, "%s at node %ld: the value is not finite", what, node);
    fe__preload *p = preload(m, ctx);
    if (!p) return fx_ctx_code(ctx);
    fe__pload **arr = disp ? &p->disp : &p->force;
    size_t *n = disp ? &p->ndisp : &p->nforce, *cap = disp ? &p->capdisp : &p->capforce;
    if (fx_grow((void **)arr, cap, *n + 1, sizeof **arr, ctx)) return fx_ctx_code(ctx);
    (*arr)[(*n)++] = (fe__pload){node, comp, value};
    return FX_OK;
}

fx_code fe_model_add_nodal_load(fe_model *m, long node, int comp, double value, fx_ctx *ctx)
{
    return add_pload(m, 0, node, comp, value, ctx);
}

fx_code fe_model_add_prescribed(fe_model *m, long node, int comp, double value, fx_ctx *ctx)
{
    return add_pload(m, 1, node, comp, value, ctx);
}

fx_code fe_model_add_body_load(fe_model *m, fe_body_load_kind kind, const char *elset,
                               double value, const double point[3], const double dir[3],
                               fx_ctx *ctx)
{
    if (kind != FE_BODY_GRAV && kind != FE_BODY_CENTRIF)
        return FX_FAIL(ctx, FX_EINVAL, "body load: unknown kind %d", (int)kind);
    size_t ne;
    if (elset && !fe_model_elset(m, elset, &ne))
        return FX_FAIL(ctx, FX_EINVAL, "body load: no element set '%s'", elset);
    const size_t cap = sizeof ((fe__bload){0}).elset;
    if (elset && strlen(elset) >= cap)
        return FX_FAIL(ctx, FX_EINVAL, "body load: element set name of %zu characters "
                       "(at most %zu)", strlen(elset), cap - 1);
    const double d = sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
    if (!(d > 0) || !isfinite(d) || !isfinite(value) ||
        (point && !(isfinite(point[0]) && isfinite(point[1]) && isfinite(point[2]))))
        return FX_FAIL(ctx, FX_EINVAL, "body load: expected a finite value and a non-zero "
                       "direction");
    fe__preload *p = preload(m, ctx);
    if (!p) return fx_ctx_code(ctx);
    if (fx_grow((void **)&p->body, &p->capbody, p->nbody + 1, sizeof *p->body, ctx))
        return fx_ctx_code(ctx);
    fe__bload *b = &p->body[p->nbody++];
    memset(b, 0, sizeof *b);
    b->kind = kind;
    if (elset) snprintf(b->elset, sizeof b->elset, "%s", elset);
    b->value = value;
    for (int k = 0; k < 3; k++) {
        b->dir[k] = dir[k] / d;
        b->point[k] = point ? point[k] : 0;
    }
    return FX_OK;
}

int fe_model_has_preload(const fe_model *m)
{
    const fe__preload *p = m->pre;
    return p && (p->nforce || p->ndisp || p->nbody);
}

int fe_system_prestressed(const fe_system *s, double *umax)
{
    if (umax) *umax = s->prestressed ? s->umax : 0;
    return s->prestressed;
}

/* The all-DOF index of (node, comp), or -1 when no element activates it. */
static fx_idx all_index(const fe_model *m, const fx_idx *first, const unsigned *active,
                        long node, int comp)
{
    const long i = fe_model_node_index(m, node);
    if (i < 0 || !(active[i] & FE_DOF_BIT(comp))) return -1;
    return first[i] + fe__rank(active[i], comp);
}

/* The load field of body load b at point x in component c (1..3). */
static double body_field(const fe__bload *b, const double *x, int c)
{
    if (b->kind == FE_BODY_GRAV) return b->value * b->dir[c - 1];
    double r[3], d = 0;
    for (int k = 0; k < 3; k++) {
        r[k] = x[k] - b->point[k];
        d += r[k] * b->dir[k];
    }
    return b->value * (r[c - 1] - d * b->dir[c - 1]);
}

/* fa += body loads and -K u_p, element by element; on[e * nb + k]: body
 * load k acts on element e. */
static fx_code element_loads(const fe_system *s, const fx_idx *first, const unsigned *active,
                             const unsigned char *on, const double *up, double *fa,
                             fx_ctx *ctx)
{
    const fe_model *m = s->model;
    const fe__preload *p = m->pre;
    const size_t nb = p->nbody;
    double *ke = fx_malloc(ctx, 2 * FE__MAXDOF * FE__MAXDOF + FE__WS_DOUBLES, sizeof *ke);
    if (!ke) return fx_ctx_code(ctx);
    double *me = ke + FE__MAXDOF * FE__MAXDOF;
    fe__ws ws = {me + FE__MAXDOF * FE__MAXDOF};
    fx_code rc = FX_OK;
    for (size_t e = 0; e < m->nelem && !rc; e++) {
        fe__elem el;
        fx_idx g[FE__MAXDOF];
        const int nd = fe__elem_all_dofs(m, e, first, active, &el, g);
        int any = 0, disp = 0;
        for (size_t k = 0; k < nb; k++) any |= on[e * nb + k];
        for (int q = 0; q < nd; q++) disp |= up[g[q]] != 0;
        if (!any && !disp) continue;
        if ((rc = fe__elem_matrices(&el, ke, me, &ws, ctx))) break;
        double fe[FE__MAXDOF];
        for (int q = 0; q < nd; q++) fe[q] = 0;
        for (size_t k = 0; k < nb; k++) {
            if (!on[e * nb + k]) continue;
            for (int q = 0; q < nd; q++) {
                const int c = s->all_comp[g[q]];
                const double *x = fe_system_node_xyz(s, s->all_node[g[q]]);
                const double v = c <= 3 ? body_field(&p->body[k], x, c) : 0;
                if (v == 0) continue;
                for (int r = 0; r < nd; r++) fe[r] += me[r + nd * q] * v;
            }
        }
        if (disp)
            for (int q = 0; q < nd; q++)
                if (up[g[q]] != 0)
                    for (int r = 0; r < nd; r++) fe[r] -= ke[r + nd * q] * up[g[q]];
        for (int q = 0; q < nd; q++) fa[g[q]] += fe[q];
    }
    free(ke);
    return rc;
}

/* The preload over all DOFs: fa (forces), up (prescribed displacements). */
static fx_code load_vectors(const fe_system *s, const fx_idx *first, const unsigned *active,
                            double *fa, double *up, fx_ctx *ctx)
{
    const fe_model *m = s->model;
    const fe__preload *p = m->pre;
    for (size_t k = 0; k < p->nforce; k++) {
        const fe__pload *f = &p->force[k];
        const fx_idx i = all_index(m, first, active, f->node, f->comp);
        if (i < 0)
            return FX_FAIL(ctx, FX_EINVAL, "preload: the load on node %ld %s acts on a DOF "
                           "that no element of the model has", f->node,
                           fe_dof_name(f->comp));
        fa[i] += f->value;
    }
    for (size_t k = 0; k < p->ndisp; k++) {
        const fe__pload *d = &p->disp[k];
        const fx_idx i = all_index(m, first, active, d->node, d->comp);
        int kind = 0;
        if (i < 0)
            return FX_FAIL(ctx, FX_EINVAL, "preload: the prescribed displacement of node "
                           "%ld %s is on a DOF that no element of the model has", d->node,
                           fe_dof_name(d->comp));
        const fx_idx eq = fe_system_find_dof(s, d->node, d->comp);
        fe_system_dof_coupling(s, d->node, d->comp, &kind);
        if (eq >= 0 || kind)
            return FX_FAIL(ctx, FX_EUNSUP, "preload: node %ld %s has a prescribed "
                           "displacement but is %s in the step's system (only fixed DOFs "
                           "take one)", d->node, fe_dof_name(d->comp),
                           eq >= 0 ? "free" : "coupled");
        up[i] = d->value;
    }
    if (p->ndisp)
        for (size_t k = 0; k < m->nspring; k++)
            for (int end = 0; end < 2; end++) {
                const long node = end ? m->spring[k].n2 : m->spring[k].n1;
                for (size_t j = 0; node && j < p->ndisp; j++)
                    if (p->disp[j].node == node)
                        return FX_FAIL(ctx, FX_EUNSUP, "preload: node %ld has a prescribed "
                                       "displacement and a spring: not supported", node);
            }
    return FX_OK;
}

/* Which body loads act on which elements (nelem x nbody flags). */
static unsigned char *body_sets(const fe_model *m, fx_ctx *ctx)
{
    const size_t nb = m->pre->nbody;
    unsigned char *on = fx_calloc(ctx, m->nelem * nb + 1, 1);
    if (!on) return NULL;
    for (size_t k = 0; k < nb; k++) {
        const fe__bload *b = &m->pre->body[k];
        if (!b->elset[0]) {
            for (size_t e = 0; e < m->nelem; e++) on[e * nb + k] = 1;
            continue;
        }
        size_t n = 0;
        const long *ids = fe_model_elset(m, b->elset, &n);
        for (size_t i = 0; i < n; i++) {
            const long e = fe_model_element_index(m, ids[i]);
            if (e >= 0) on[(size_t)e * nb + k] = 1;
        }
    }
    return on;
}

fx_code fe__prestress(fe_system *s, fx_ctx *ctx)
{
    const fe_model *m = s->model;
    const size_t nall = s->nall, n = s->n;
    const double t0 = fx_wtime();
    fx_code rc = FX_OK;
    fx_chol *F = NULL;
    cholmod_sparse *Kg = NULL, *Ku = NULL, *Kn = NULL;
    fx_idx *first = fx_malloc(ctx, m->nnodes + 1, sizeof *first);
    unsigned *active = fx_calloc(ctx, m->nnodes + 1, sizeof *active);
    double *fa = fx_calloc(ctx, nall, sizeof *fa), *up = fx_calloc(ctx, nall, sizeof *up);
    double *u = fx_calloc(ctx, n, sizeof *u), *ua = fx_malloc(ctx, nall, sizeof *ua);
    unsigned char *on = first && active ? body_sets(m, ctx) : NULL;
    if (!first || !active || !fa || !up || !u || !ua || !on) goto fail;
    if ((rc = fe__all_dofs(s, "preload", first, active, ctx)) ||
        (rc = load_vectors(s, first, active, fa, up, ctx)) ||
        (rc = element_loads(s, first, active, on, up, fa, ctx)))
        goto done;
    if (s->T) rc = fx_sparse_mult(s->T, 1, 1.0, fa, nall, 0.0, u, n, 1, ctx);
    else memcpy(u, fa, n * sizeof *u);
    if (rc) goto done;
    fx_idx col = -1;
    if ((rc = fx_chol_create(&F, s->K, "preload static solve", &col, ctx))) {
        char dof[96];
        if (rc == FX_ENOTSPD && col >= 0)
            rc = FX_PREFIX(ctx, FX_ENOTSPD, "preload: K is singular at %s (the static "
                           "step's supports leave it free)",
                           fe_system_describe_dof(s, (size_t)col, dof, sizeof dof));
        goto done;
    }
    if ((rc = fx_chol_solve(F, u, n, 1, ctx))) goto done;
    if (s->T) {
        if ((rc = fx_sparse_mult(s->T, 0, 1.0, u, n, 0.0, ua, nall, 1, ctx))) goto done;
    } else {
        memcpy(ua, u, n * sizeof *ua);
    }
    double umax = 0;
    for (size_t k = 0; k < nall; k++) {
        ua[k] += up[k];
        if (s->all_comp[k] <= 3 && fabs(ua[k]) > umax) umax = fabs(ua[k]);
    }
    if ((rc = fe__geometric_all(s, ua, &Kg, NULL, ctx))) goto done;
    /* K (upper-stored) + K_sigma (both triangles stored): its upper part */
    if (!(Ku = cholmod_l_copy(Kg, 1, 1, fx_cholmod(ctx)))) {
        rc = fx_cholmod_fail(ctx, "upper part of K_sigma");
        goto done;
    }
    if ((rc = fx_sparse_add(s->K, 1.0, Ku, 1.0, &Kn, ctx))) goto done;
    fx_sparse_free(&s->K, ctx);
    s->K = Kn;
    Kn = NULL;
    s->prestressed = 1;
    s->umax = umax;
    fx_info(ctx, "preload: static solve, largest displacement %.6g; stiffness K + K_sigma",
            umax);
    goto done;
fail:
    rc = fx_ctx_code(ctx);
done:
    fx_chol_destroy(&F, ctx);
    fx_sparse_free(&Kg, ctx);
    fx_sparse_free(&Ku, ctx);
    fx_sparse_free(&Kn, ctx);
    free(first);
    free(active);
    free(fa);
    free(up);
    free(u);
    free(ua);
    free(on);
    fx_timing_add(ctx, "preload", fx_wtime() - t0);
    return rc;
}
