/* The mechanism model: bodies, points, joints, drivers, forces, gauges. */
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include "dyn_impl.h"
#include "flexcms/dense.h"
#include "flexcms/idmap.h"

/* Appends one zeroed element to a growing array. */
static void *push(void **arr, size_t *n, size_t *cap, size_t size, fx_ctx *ctx)
{
    if (*n == *cap) {
        size_t nc = *cap ? 2 * *cap : 8;
        void *p = fx_realloc(ctx, *arr, nc, size);
        if (!p) return NULL;
        *arr = p;
        *cap = nc;
    }
    void *e = (char *)*arr + *n * size;
    memset(e, 0, size);
    (*n)++;
    return e;
}
#define PUSH(m, what, ctx) \
    push((void **)&(m)->what, &(m)->n##what, &(m)->cap_##what, sizeof *(m)->what, ctx)

static fx_code check_name(const char *kind, const char *name, fx_ctx *ctx)
{
    if (!name || !*name) return FX_FAIL(ctx, FX_EINVAL, "a %s needs a name", kind);
    return FX_OK;
}

/* Constraint rows: the joints' in their order, then the prescribed
 * motions'; renumbered whenever a joint or a motion is added. */
static void number_rows(dyn_model *m)
{
    size_t row = 0;
    for (size_t j = 0; j < m->njoints; j++) {
        m->joints[j].row = row;
        row += m->joints[j].nrow;
    }
    for (size_t j = 0; j < m->njoints; j++)
        if (dyn__has_mrow(&m->joints[j])) m->joints[j].mrow = row++;
}

fx_code dyn_model_create(dyn_model **out, int dim, fx_ctx *ctx)
{
    if (dim != 2 && dim != 3)
        return FX_FAIL(ctx, FX_EINVAL, "a mechanism is planar (2) or spatial (3), not dim %d",
                       dim);
    dyn_model *m = fx_calloc(ctx, 1, sizeof *m);
    if (!m) return fx_ctx_code(ctx);
    m->dim = dim;
    dyn__body *g = PUSH(m, bodies, ctx);
    if (!g) {
        dyn_model_destroy(&m);
        return fx_ctx_code(ctx);
    }
    if (!(g->name = fx_aprintf(ctx, "ground"))) {
        dyn_model_destroy(&m);
        return fx_ctx_code(ctx);
    }
    g->kind = DYN__GROUND;
    *out = m;
    return FX_OK;
}

/* Releases what a body owns (also a half-built one). */
static void body_free(dyn__body *b)
{
    double *arr[] = {b->C, b->g, b->Ss, b->Gt, b->crz, b->Mf, b->Kf, b->Df, b->B,
                     b->freq_hz, b->q0, b->C3, b->Cr3, b->D3, b->S3, b->Kw, b->Kj};
    for (size_t k = 0; k < sizeof arr / sizeof arr[0]; k++) free(arr[k]);
    red_body_destroy(&b->rb);
    free(b->name);
}

void dyn_model_destroy(dyn_model **pm)
{
    if (!pm || !*pm) return;
    dyn_model *m = *pm;
    for (size_t i = 0; i < m->nbodies; i++) body_free(&m->bodies[i]);
    for (size_t i = 0; i < m->npoints; i++) {
        free(m->points[i].E);
        free(m->points[i].e);
    }
    for (size_t i = 0; i < m->njoints; i++) {
        dyn__expr_free(&m->joints[i].mexpr);
        dyn__expr_free(&m->joints[i].fexpr);
        dyn__spline_free(&m->joints[i].table);
    }
    for (size_t i = 0; i < m->npforces; i++) {
        dyn__expr_free(&m->pforces[i].fx);
        dyn__expr_free(&m->pforces[i].fy);
        dyn__expr_free(&m->pforces[i].fz);
    }
    for (size_t i = 0; i < m->ngauges; i++) {
        free(m->gauges[i].w);
        free(m->gauges[i].name);
    }
    for (size_t i = 0; i < m->npoints; i++) free(m->points[i].name);
    for (size_t i = 0; i < m->njoints; i++) free(m->joints[i].name);
    for (size_t i = 0; i < m->nsprings; i++) free(m->springs[i].name);
    for (size_t i = 0; i < m->ncouplings; i++) free(m->couplings[i].name);
    free(m->bodies);
    free(m->points);
    free(m->joints);
    free(m->pforces);
    free(m->springs);
    free(m->couplings);
    free(m->gauges);
    free(m);
    *pm = NULL;
}

/* The index of the record called name among n records of size sz whose
 * name (a char *) is at offset off: bodies, points, joints, gauges. */
static int find_named(const void *recs, size_t n, size_t sz, size_t off, const char *name,
                      size_t *index)
{
    for (size_t i = 0; i < n; i++) {
        const char *ri = *(char *const *)((const char *)recs + i * sz + off);
        if (ri && !strcmp(ri, name)) {
            *index = i;
            return 1;
        }
    }
    return 0;
}

int dyn_body_find(const dyn_model *m, const char *name, size_t *body)
{
    return find_named(m->bodies, m->nbodies, sizeof *m->bodies, offsetof(dyn__body, name), name,
                      body);
}

int dyn_point_find(const dyn_model *m, const char *name, size_t *point)
{
    return find_named(m->points, m->npoints, sizeof *m->points, offsetof(dyn__point, name),
                      name, point);
}

int dyn_joint_find(const dyn_model *m, const char *name, size_t *joint)
{
    return find_named(m->joints, m->njoints, sizeof *m->joints, offsetof(dyn__joint, name),
                      name, joint);
}

int dyn_gauge_find(const dyn_model *m, const char *name, size_t *gauge)
{
    return find_named(m->gauges, m->ngauges, sizeof *m->gauges, offsetof(dyn__gauge, name),
                      name, gauge);
}

size_t dyn_model_nbodies(const dyn_model *m) { return m->nbodies; }
const char *dyn_body_name(const dyn_model *m, size_t b) { return m->bodies[b].name; }
const char *dyn_joint_name(const dyn_model *m, size_t j) { return m->joints[j].name; }
size_t dyn_body_nelastic(const dyn_model *m, size_t b) { return m->bodies[b].nf; }
size_t dyn_body_offset(const dyn_model *m, size_t b) { return m->bodies[b].off; }

double dyn_body_freq_hz(const dyn_model *m, size_t b, size_t i)
{
    const dyn__body *bd = &m->bodies[b];
    return bd->freq_hz && i < bd->nf ? bd->freq_hz[i] : 0.0;
}

void dyn_body_rayleigh(const dyn_model *m, size_t b, double *alpha, double *beta)
{
    *alpha = m->bodies[b].alpha;
    *beta = m->bodies[b].beta;
}

static fx_code new_body(dyn_model *m, const char *name, const dyn_pose *pose,
                        dyn__body **out, size_t *id, fx_ctx *ctx)
{
    size_t dup;
    if (check_name("body", name, ctx)) return fx_ctx_code(ctx);
    if (dyn_body_find(m, name, &dup))
        return FX_FAIL(ctx, FX_EINVAL, "body '%s' is defined twice", name);
    dyn__body *b = PUSH(m, bodies, ctx);
    if (!b) return fx_ctx_code(ctx);
    if (!(b->name = fx_aprintf(ctx, "%s", name))) return fx_ctx_code(ctx);
    if (pose) b->pose0 = *pose;
    b->alpha = b->beta = 0.0;
    const dyn__body *prev = &m->bodies[m->nbodies - 2];
    b->off = prev->kind == DYN__GROUND ? 0 : prev->off + dyn__nframe(m) + prev->nf;
    if (id) *id = m->nbodies - 1;
    *out = b;
    return FX_OK;
}

/* Spatial rigid body: the inertia tensor about the frame origin (parallel
 * axes), after checking that the one about the centre of mass is positive
 * semi-definite by its principal minors. */
static fx_code add_rigid3(dyn_model *m, const char *name, const dyn_rigid *r,
                          const dyn_pose *pose, size_t *id, fx_ctx *ctx)
{
    const double *I = r->inertia3;
    const double Ic[9] = {I[0], I[3], I[5], I[3], I[1], I[4], I[5], I[4], I[2]};
    const double d2 = I[0] * I[1] - I[3] * I[3];
    const double d3 = I[0] * (I[1] * I[2] - I[4] * I[4]) - I[3] * (I[3] * I[2] - I[4] * I[5]) +
                      I[5] * (I[3] * I[4] - I[1] * I[5]);
    const double sc = fmax(fmax(fabs(I[0]), fabs(I[1])), fabs(I[2]));
    if (!(r->mass > 0) || !(I[0] >= 0 && I[1] >= 0 && I[2] >= 0) || d2 < -1e-12 * sc * sc ||
        d3 < -1e-12 * sc * sc * sc)
        return FX_FAIL(ctx, FX_EINVAL, "body '%s': mass (%g) must be > 0 and the inertia tensor "
                       "(%g %g %g %g %g %g) positive semi-definite", name, r->mass, I[0],
                       I[1], I[2], I[3], I[4], I[5]);
    dyn__body *b;
    if (new_body(m, name, pose, &b, id, ctx)) return fx_ctx_code(ctx);
    b->kind = DYN__RIGID;
    b->m = r->mass;
    const double *c = r->com, cc = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
    for (int i = 0; i < 3; i++) {
        b->s[i] = r->mass * c[i];
        for (int k = 0; k < 3; k++)
            b->Jo[i + 3 * k] = Ic[i + 3 * k] + r->mass * ((i == k) * cc - c[i] * c[k]);
    }
    return FX_OK;
}

fx_code dyn_add_rigid(dyn_model *m, const char *name, const dyn_rigid *r,
                      const dyn_pose *pose, size_t *id, fx_ctx *ctx)
{
    if (m->dim == 3) return add_rigid3(m, name, r, pose, id, ctx);
    if (!(r->mass > 0) || !(r->inertia >= 0))
        return FX_FAIL(ctx, FX_EINVAL, "body '%s': mass must be > 0 and inertia >= 0 "
                       "(got %g, %g)", name, r->mass, r->inertia);
    dyn__body *b;
    if (new_body(m, name, pose, &b, id, ctx)) return fx_ctx_code(ctx);
    b->kind = DYN__RIGID;
    b->m = r->mass;
    b->s[0] = r->mass * r->com[0];
    b->s[1] = r->mass * r->com[1];
    b->J0 = r->inertia + r->mass * (r->com[0] * r->com[0] + r->com[1] * r->com[1]);
    return FX_OK;
}

/* Index of (node, comp) among the reduced body's interface DOFs, or -1. */
static long bdof(const red_body *rb, long node, int comp)
{
    for (size_t i = 0; i < rb->nb; i++)
        if (rb->bnode[i] == node && rb->bcomp[i] == comp) return (long)i;
    return -1;
}

static const double *inode_xyz(const red_body *rb, long node)
{
    for (size_t i = 0; i < rb->ninode; i++)
        if (rb->inode[i] == node) return rb->ixyz + 3 * i;
    return NULL;
}

/* Adds one reference condition row (n values) to R (capacity 6 rows). */
static void ref_row(double *R, size_t n, size_t *k, const long *idx, const double *c, int nc)
{
    double *r = R + *k * n;
    memset(r, 0, n * sizeof *r);
    for (int i = 0; i < nc; i++) r[idx[i]] += c[i];
    (*k)++;
}

/* Unit vectors n1, n2 completing the unit vector d (n1 x n2 = d). */
static void normals(const double d[3], double n1[3], double n2[3])
{
    int k = 0;
    for (int i = 1; i < 3; i++)
        if (fabs(d[i]) < fabs(d[k])) k = i;
    double t[3] = {0, 0, 0}, L = 0.0;
    t[k] = 1.0;
    const double dd = t[0] * d[0] + t[1] * d[1] + t[2] * d[2];
    for (int i = 0; i < 3; i++) {
        t[i] -= dd * d[i];
        L += t[i] * t[i];
    }
    for (int i = 0; i < 3; i++) n1[i] = t[i] / sqrt(L);
    n2[0] = d[1] * n1[2] - d[2] * n1[1];
    n2[1] = d[2] * n1[0] - d[0] * n1[2];
    n2[2] = d[0] * n1[1] - d[1] * n1[0];
}

/* The basis B of the elastic coordinates after the reference conditions,
 * each a linear condition r' x = 0 on the reduced coordinates x = [u_b;
 * eta]: by Gauss-Jordan elimination, each condition's pivot (its largest
 * coefficient, the last of equal ones) is a dependent coordinate and the
 * others are kept, in order, with B the null space of the conditions.
 * Clamped: every DOF of node A.  Pinned, planar: UX, UY at A and the
 * displacement at B normal to AB; spatial: UX, UY, UZ at A, the two
 * components at B normal to AB, and the component at C normal to ABC (or
 * without C the rotation at A about AB). */
static fx_code reference_basis(const red_body *rb, const dyn_flex_opts *o, const char *name,
                               double **Bout, size_t *nfout, fx_ctx *ctx)
{
    const size_t n = rb->n;
    const int d3 = rb->dim == 3;
    size_t k = 0, cap = 6 + rb->nb;
    double *R = fx_calloc(ctx, cap * n, sizeof *R);
    size_t *piv = fx_calloc(ctx, cap, sizeof *piv);
    int *role = fx_calloc(ctx, n, sizeof *role);   /* 0 kept, 1 dependent */
    fx_code rc = FX_OK;
    if (!R || !piv || !role) goto done;
    const double *xa = inode_xyz(rb, o->node_a);
    if (!xa) {
        rc = FX_FAIL(ctx, FX_EINVAL, "body '%s': reference node %ld is not an interface "
                     "node of the reduced body", name, o->node_a);
        goto done;
    }
    const double one = 1.0;
    if (o->ref == DYN_REF_CLAMPED) {
        for (size_t i = 0; i < rb->nb; i++)
            if (rb->bnode[i] == o->node_a) {
                const long ii = (long)i;
                ref_row(R, n, &k, &ii, &one, 1);
            }
    } else {
        const int nd = d3 ? 3 : 2;
        long ia[3], ib[3];
        const double *xb = inode_xyz(rb, o->node_b);
        int ok = xb != NULL;
        for (int c = 0; c < nd; c++) {
            ia[c] = bdof(rb, o->node_a, c + 1);
            ib[c] = bdof(rb, o->node_b, c + 1);
            ok = ok && ia[c] >= 0 && ib[c] >= 0;
        }
        if (!ok) {
            rc = FX_FAIL(ctx, FX_EINVAL, "body '%s': a pinned frame needs the translations "
                         "of interface nodes %ld and %ld", name, o->node_a, o->node_b);
            goto done;
        }
        double dv[3] = {0, 0, 0}, L = 0.0;
        for (int c = 0; c < nd; c++) {
            dv[c] = xb[c] - xa[c];
            L += dv[c] * dv[c];
        }
        L = sqrt(L);
        if (!(L > 0)) {
            rc = FX_FAIL(ctx, FX_EINVAL, "body '%s': reference nodes %ld and %ld coincide",
                         name, o->node_a, o->node_b);
            goto done;
        }
        for (int c = 0; c < 3; c++) dv[c] /= L;
        for (int c = 0; c < nd; c++) ref_row(R, n, &k, ia + c, &one, 1);
        if (!d3) {
            const double nn[2] = {-dv[1], dv[0]};   /* n . u_B = 0 */
            ref_row(R, n, &k, ib, nn, 2);
        } else {
            double n1[3], n2[3];
            normals(dv, n1, n2);
            ref_row(R, n, &k, ib, n1, 3);
            ref_row(R, n, &k, ib, n2, 3);
            const double *xc = o->node_c ? inode_xyz(rb, o->node_c) : NULL;
            long ic[3];
            if (o->node_c) {
                int okc = xc != NULL;
                for (int c = 0; c < 3; c++) okc = okc && (ic[c] = bdof(rb, o->node_c, c + 1)) >= 0;
                double e[3] = {xc ? xc[0] - xa[0] : 0, xc ? xc[1] - xa[1] : 0,
                               xc ? xc[2] - xa[2] : 0}, nc[3];
                nc[0] = dv[1] * e[2] - dv[2] * e[1];
                nc[1] = dv[2] * e[0] - dv[0] * e[2];
                nc[2] = dv[0] * e[1] - dv[1] * e[0];
                const double Ln = sqrt(nc[0] * nc[0] + nc[1] * nc[1] + nc[2] * nc[2]);
                if (!okc || !(Ln > 1e-9 * L)) {
                    rc = FX_FAIL(ctx, FX_EINVAL, "body '%s': the third reference node %ld "
                                 "must be an interface node with translations, off the line "
                                 "of nodes %ld and %ld", name, o->node_c, o->node_a, o->node_b);
                    goto done;
                }
                for (int c = 0; c < 3; c++) nc[c] /= Ln;
                ref_row(R, n, &k, ic, nc, 3);
            } else {
                long ir[3];
                int okr = 1;
                for (int c = 0; c < 3; c++) okr = okr && (ir[c] = bdof(rb, o->node_a, c + 4)) >= 0;
                if (!okr) {
                    rc = FX_FAIL(ctx, FX_EINVAL, "body '%s': a spatial pinned frame needs a "
                                 "third node (node_c) or the rotations of node %ld", name,
                                 o->node_a);
                    goto done;
                }
                ref_row(R, n, &k, ir, dv, 3);
            }
        }
    }
    /* Gauss-Jordan on the k conditions. */
    for (size_t r = 0; r < k; r++) {
        double *row = R + r * n, big = 0.0;
        size_t p = 0;
        for (size_t j = 0; j < n; j++)
            if (fabs(row[j]) >= big && fabs(row[j]) > 0) {
                big = fabs(row[j]);
                p = j;
            }
        if (!(big > 1e-12)) {
            rc = FX_FAIL(ctx, FX_EINVAL, "body '%s': reference condition %zu repeats the "
                         "others", name, r + 1);
            goto done;
        }
        const double pv = row[p];
        for (size_t j = 0; j < n; j++) row[j] /= pv;
        for (size_t r2 = 0; r2 < k; r2++) {
            if (r2 == r) continue;
            double *o2 = R + r2 * n, f = o2[p];
            if (f != 0.0)
                for (size_t j = 0; j < n; j++) o2[j] -= f * row[j];
        }
        piv[r] = p;
        role[p] = 1;
    }
    size_t nf = 0;
    for (size_t i = 0; i < n; i++) nf += role[i] == 0;
    double *B = fx_calloc(ctx, n * (nf ? nf : 1), sizeof *B);
    if (!B) goto done;
    for (size_t i = 0, c = 0; i < n; i++)
        if (role[i] == 0) {
            B[i + n * c] = 1.0;
            for (size_t r = 0; r < k; r++) B[piv[r] + n * c] = -R[r * n + i];
            c++;
        }
    *Bout = B;
    *nfout = nf;
done:
    free(R);
    free(piv);
    free(role);
    return rc ? rc : fx_ctx_code(ctx);
}

/* Rayleigh coefficients from two ratios at two frequencies (docs/theory.md 5). */
static void two_ratio_rayleigh(const double z[2], const double f[2], double *a, double *b)
{
    const double w1 = 2 * M_PI * f[0], w2 = 2 * M_PI * f[1], d = w2 * w2 - w1 * w1;
    *a = 2 * w1 * w2 * (z[0] * w2 - z[1] * w1) / d;
    *b = 2 * (z[1] * w2 - z[0] * w1) / d;
}

/* The body's modes with its reference conditions (basis B0, nf0 columns):
 * Kc, Mc = B0' K B0, B0' M B0, eigenvalues w and the Mc-orthonormal modes
 * Phi (nf0 x nf0; Mfac the factor's scratch), for the rediagonalised
 * coordinates, the modal damping and the frequencies reported. */
static fx_code reference_modes(const dyn__body *b, const double *B0, size_t nf0, double *Kc,
                               double *Mc, double *Phi, double *Mfac, double *w,
                               double *tmp, fx_ctx *ctx)
{
    const red_body *rb = b->rb;
    const size_t n = rb->n;
    dyn__congruence(n, nf0, rb->K, B0, tmp, Kc);
    dyn__congruence(n, nf0, rb->M, B0, tmp, Mc);
    memcpy(Phi, Kc, nf0 * nf0 * sizeof *Phi);
    memcpy(Mfac, Mc, nf0 * nf0 * sizeof *Mfac);
    if (fx_dense_sygv(nf0, Phi, nf0, Mfac, nf0, w, ctx)) {
        return FX_PREFIX(ctx, FX_ENOTSPD, "body '%s': the reduced mass matrix with the "
                         "reference conditions is not positive definite", b->name);
    }
    for (size_t i = 0; i < nf0; i++)
        if (!(w[i] > 0))
            return FX_FAIL(ctx, FX_ESINGULAR, "body '%s': elastic mode %zu has eigenvalue "
                           "%g: the reference conditions leave a rigid-body motion",
                           b->name, i + 1, w[i]);
    return FX_OK;
}

/* The elastic coordinates: B, Mf, Kf and the frequencies, either the
 * first o->nmodes reference modes (rediag) or the reduced coordinates
 * in the basis B0 as they are. */
static fx_code elastic_coords(dyn__body *b, const dyn_flex_opts *o, const double *B0,
                              size_t nf0, const double *Kc, const double *Mc,
                              const double *Phi, const double *w, fx_ctx *ctx)
{
    const size_t n = b->rb->n;
    size_t nf = nf0;
    if (o->rediag && o->nmodes && o->nmodes < nf0) nf = o->nmodes;
    b->nf = nf;
    b->B = fx_calloc(ctx, n * nf + 1, sizeof *b->B);
    b->Mf = fx_calloc(ctx, nf * nf + 1, sizeof *b->Mf);
    b->Kf = fx_calloc(ctx, nf * nf + 1, sizeof *b->Kf);
    b->Df = fx_calloc(ctx, nf * nf + 1, sizeof *b->Df);
    b->freq_hz = fx_calloc(ctx, nf + 1, sizeof *b->freq_hz);
    if (fx_ctx_code(ctx)) return fx_ctx_code(ctx);
    if (o->rediag) {
        fx_dense_gemm(0, 0, n, nf, nf0, 1.0, B0, n, Phi, nf0, 0.0, b->B, n);
        for (size_t i = 0; i < nf; i++) {
            b->Mf[i + nf * i] = 1.0;
            b->Kf[i + nf * i] = w[i];
        }
    } else {
        memcpy(b->B, B0, n * nf * sizeof *b->B);
        memcpy(b->Mf, Mc, nf * nf * sizeof *b->Mf);
        memcpy(b->Kf, Kc, nf * nf * sizeof *b->Kf);
    }
    for (size_t i = 0; i < nf; i++) b->freq_hz[i] = sqrt(w[i]) / (2 * M_PI);
    return FX_OK;
}

/* Damping on the elastic coordinates only: Rayleigh (given, or from two
 * ratios) or modal, D = M Phi diag(2 zeta w) Phi' M in the kept
 * coordinates (MP: nf x nf scratch). */
static void elastic_damping(dyn__body *b, const dyn_flex_opts *o, size_t nf0, const double *Mc,
                            const double *Phi, const double *w, double *MP)
{
    const size_t nf = b->nf;
    b->alpha = b->beta = 0.0;
    if (o->damping == DYN_DAMP_RAYLEIGH) {
        b->alpha = o->alpha;
        b->beta = o->beta;
    } else if (o->damping == DYN_DAMP_TWO_RATIOS) {
        two_ratio_rayleigh(o->zeta, o->freq_hz, &b->alpha, &b->beta);
    }
    if (o->damping != DYN_DAMP_MODAL) {
        for (size_t i = 0; i < nf * nf; i++)
            b->Df[i] = b->alpha * b->Mf[i] + b->beta * b->Kf[i];
        return;
    }
    b->alpha = b->beta = NAN;
    /* MP = Mf Phi_kept (Phi_kept = I with rediag) */
    for (size_t j = 0; j < nf; j++)
        for (size_t i = 0; i < nf; i++) {
            double sum = 0.0;
            if (o->rediag) sum = i == j;
            else
                for (size_t k = 0; k < nf; k++) sum += Mc[i + nf * k] * Phi[k + nf0 * j];
            MP[i + nf * j] = sum;
        }
    for (size_t k = 0; k < nf; k++) {
        size_t iz = k < o->nzeta ? k : o->nzeta - 1;
        double dk = 2 * o->zeta[iz] * sqrt(w[k]);
        for (size_t j = 0; j < nf; j++)
            for (size_t i = 0; i < nf; i++)
                b->Df[i + nf * j] += dk * MP[i + nf * k] * MP[j + nf * k];
    }
}

/* The interface displacements U (n x nb) of unit loads on each interface
 * DOF, the body held by the conditions of basis B0 (nf0 columns): U_k =
 * B0 Kc^-1 B0' e_k, Kc = B0' K B0 (interface part only: K is block
 * diagonal and the conditions are on the interface). */
static fx_code unit_load_response(const red_body *rb, const double *B0, size_t nf0,
                                  double *U, fx_ctx *ctx)
{
    const size_t n = rb->n, nb = rb->nb;
    double *Kc = fx_malloc(ctx, nf0 * nf0 + 1, sizeof *Kc);
    double *X = fx_malloc(ctx, nf0 * nb + 1, sizeof *X);
    double *tmp = fx_malloc(ctx, n * nf0 + 1, sizeof *tmp);
    fx_code rc = fx_ctx_code(ctx);
    if (!rc) {
        dyn__congruence(n, nf0, rb->K, B0, tmp, Kc);
        for (size_t k = 0; k < nb; k++)              /* X = B0' e_k */
            for (size_t i = 0; i < nf0; i++) X[i + nf0 * k] = B0[k + n * i];
        rc = fx_dense_posv(nf0, nb, Kc, nf0, X, nf0, ctx);
    }
    if (!rc) fx_dense_gemm(0, 0, n, nb, nf0, 1.0, B0, n, X, nf0, 0.0, U, n);
    free(Kc);
    free(X);
    free(tmp);
    return rc;
}

/* The stiffening per unit interface load over q_f: the stress of a unit
 * load on interface DOF k with the body held by its reference conditions
 * is sum_j U_jk Kb_j (unit_load_response), and over q_f Kj_k = B' (sum_j
 * U_jk Kb_j) B: the foreshortening of DOF k, its displacement E_k q -
 * q' Kj_k q / 2, on which a force f_k does the work -f_k q' Kj_k q / 2.
 * A pinned frame takes the mean of the stresses with its conditions and
 * with A and B swapped: for the axial loads of a link the
 * mean of the forces at its two ends, so the axial inertia between them
 * (a linear axial force along a uniform link, weighted symmetrically by
 * the pinned bending modes) is not put on one end. */
static fx_code interface_stiffening(dyn__body *b, const dyn_flex_opts *o, const double *B0,
                                    size_t nf0, fx_ctx *ctx)
{
    const red_body *rb = b->rb;
    const size_t n = rb->n, nb = rb->nb, nf = b->nf;
    const int two = o->ref == DYN_REF_PINNED;
    double *B1 = NULL;
    size_t nf1 = 0;
    b->Kj = fx_calloc(ctx, nb * nf * nf + 1, sizeof *b->Kj);
    double *U = fx_malloc(ctx, 2 * n * nb + 1, sizeof *U);
    double *S = fx_malloc(ctx, n * n, sizeof *S), *tmp = fx_malloc(ctx, n * nf + 1, sizeof *tmp);
    fx_code rc = fx_ctx_code(ctx);
    if (!rc) rc = unit_load_response(rb, B0, nf0, U, ctx);
    if (!rc && two) {
        dyn_flex_opts sw = *o;
        sw.node_a = o->node_b;
        sw.node_b = o->node_a;
        if (!(rc = reference_basis(rb, &sw, b->name, &B1, &nf1, ctx)))
            rc = unit_load_response(rb, B1, nf1, U + n * nb, ctx);
    }
    for (size_t k = 0; !rc && k < nb; k++) {
        memset(S, 0, n * n * sizeof *S);
        for (int h = 0; h <= two; h++)
            for (size_t j = 0; j < nb; j++) {
                const double u = U[h * n * nb + j + n * k] / (1 + two), *Kb = rb->Kb + j * n * n;
                if (u != 0.0)
                    for (size_t i = 0; i < n * n; i++) S[i] += u * Kb[i];
            }
        dyn__congruence(n, nf, S, b->B, tmp, b->Kj + k * nf * nf);
    }
    free(B1);
    free(U);
    free(S);
    free(tmp);
    return rc;
}

/* The geometric stiffening blocks over q_f, B' Kw_p B (planar: w_z^2 only),
 * and those per unit interface load (from Kb). */
static fx_code stiffening(dyn__body *b, const dyn_flex_opts *o, const double *B0,
                          size_t nf0, fx_ctx *ctx)
{
    const red_body *rb = b->rb;
    if (o->stiffening == DYN_STIFF_OFF || (!rb->Kw && o->stiffening == DYN_STIFF_AUTO))
        return FX_OK;
    if (!rb->Kw)
        return FX_FAIL(ctx, FX_EINVAL, "body '%s': stiffening: on, but its body file has no "
                       "geometric stiffness (reduced before format 2, or from elements "
                       "other than trusses and beams)", b->name);
    const size_t n = rb->n, nf = b->nf, np = rb->dim == 3 ? 6 : 1;
    b->Kw = fx_calloc(ctx, np * nf * nf + 1, sizeof *b->Kw);
    double *tmp = fx_malloc(ctx, n * nf + 1, sizeof *tmp);
    if (b->Kw && tmp)
        for (size_t p = 0; p < np; p++)
            dyn__congruence(n, nf, rb->Kw + (np == 1 ? 2 : p) * n * n, b->B, tmp,
                            b->Kw + p * nf * nf);
    free(tmp);
    if (fx_ctx_code(ctx)) return fx_ctx_code(ctx);
    if (!rb->Kb) {
        /* on by default when the data is there: said only when asked for */
        if (o->stiffening == DYN_STIFF_ON)
            fx_warn(ctx, "body '%s': the body file has the centrifugal geometric stiffness "
                    "but not that of interface loads (format 2): the joint loads do not "
                    "stiffen it (reduce it again)", b->name);
        return FX_OK;
    }
    return interface_stiffening(b, o, B0, nf0, ctx);
}

/* A flexible body from its reduced body: the reference basis, the modes
 * with the reference conditions, the elastic coordinates and their
 * damping, then the inertia invariants of its kind (planar or spatial).
 * On failure the body's arrays are left for body_free. */
static fx_code flex_setup(dyn__body *b, const dyn_flex_opts *o, fx_ctx *ctx)
{
    const red_body *rb = b->rb;
    const size_t n = rb->n;
    size_t nf0 = 0;
    double *B0 = NULL, *Kc = NULL, *Mc = NULL, *Phi = NULL, *Mfac = NULL, *w = NULL;
    double *tmp = NULL;
    fx_code rc = reference_basis(rb, o, b->name, &B0, &nf0, ctx);
    if (rc) return rc;
    Kc = fx_malloc(ctx, nf0 * nf0 + 1, sizeof *Kc);
    Mc = fx_malloc(ctx, nf0 * nf0 + 1, sizeof *Mc);
    Phi = fx_malloc(ctx, nf0 * nf0 + 1, sizeof *Phi);
    Mfac = fx_malloc(ctx, nf0 * nf0 + 1, sizeof *Mfac);
    w = fx_malloc(ctx, nf0 + 1, sizeof *w);
    tmp = fx_malloc(ctx, n * (nf0 + 1), sizeof *tmp);
    if ((rc = fx_ctx_code(ctx)) ||
        (rc = reference_modes(b, B0, nf0, Kc, Mc, Phi, Mfac, w, tmp, ctx)) ||
        (rc = elastic_coords(b, o, B0, nf0, Kc, Mc, Phi, w, ctx)))
        goto done;
    elastic_damping(b, o, nf0, Mc, Phi, w, tmp);
    if ((rc = stiffening(b, o, B0, nf0, ctx))) goto done;
    rc = rb->dim == 3 ? dyn__flex3_setup(b, ctx) : dyn__body2_setup(b, ctx);
done:
    free(B0);
    free(Kc);
    free(Mc);
    free(Phi);
    free(Mfac);
    free(w);
    free(tmp);
    return rc;
}

fx_code dyn_add_flexible(dyn_model *m, const char *name, red_body **body,
                         const dyn_flex_opts *o, const dyn_pose *pose, size_t *id,
                         fx_ctx *ctx)
{
    red_body *rb = *body;
    *body = NULL;
    if (rb->dim != m->dim) {
        red_body_destroy(&rb);
        return FX_FAIL(ctx, FX_EUNSUP, "body '%s': the reduced body is %s (dim %d); "
                       "the mechanism is %s", name, rb->dim == 3 ? "spatial" : "planar",
                       rb->dim, m->dim == 3 ? "spatial" : "planar");
    }
    if (!(rb->mass > 0)) {
        red_body_destroy(&rb);
        return FX_FAIL(ctx, FX_EINVAL, "body '%s': the reduced body has no mass", name);
    }
    if ((o->damping == DYN_DAMP_MODAL && (o->nzeta == 0 || o->nzeta > 16)) ||
        (o->damping == DYN_DAMP_TWO_RATIOS &&
         !(o->freq_hz[0] > 0 && o->freq_hz[1] > 0 && o->freq_hz[0] != o->freq_hz[1]))) {
        red_body_destroy(&rb);
        return FX_FAIL(ctx, FX_EINVAL, "body '%s': damping needs 1..16 modal ratios, or "
                       "two ratios at two distinct positive frequencies", name);
    }
    dyn__body *b;
    size_t bid;
    if (new_body(m, name, pose, &b, &bid, ctx)) {
        red_body_destroy(&rb);
        return fx_ctx_code(ctx);
    }
    b->kind = DYN__FLEX;
    b->rb = rb;
    if (flex_setup(b, o, ctx)) {
        m->nbodies--;   /* the body is not added; release what setup allocated */
        body_free(b);
        return fx_ctx_code(ctx);
    }
    if (id) *id = bid;
    return FX_OK;
}

static fx_code new_point(dyn_model *m, size_t body, const char *name, dyn__point **out,
                         size_t *id, fx_ctx *ctx)
{
    size_t dup;
    if (check_name("point", name, ctx)) return fx_ctx_code(ctx);
    if (body >= m->nbodies)
        return FX_FAIL(ctx, FX_EINVAL, "point '%s': no body %zu", name, body);
    if (dyn_point_find(m, name, &dup))
        return FX_FAIL(ctx, FX_EINVAL, "point '%s' is defined twice", name);
    dyn__point *p = PUSH(m, points, ctx);
    if (!p) return fx_ctx_code(ctx);
    if (!(p->name = fx_aprintf(ctx, "%s", name))) return fx_ctx_code(ctx);
    p->body = body;
    if (id) *id = m->npoints - 1;
    *out = p;
    return FX_OK;
}

fx_code dyn_add_point(dyn_model *m, size_t body, const char *name, const double xyz[3],
                      size_t *id, fx_ctx *ctx)
{
    if (body < m->nbodies && m->bodies[body].kind == DYN__FLEX)
        return FX_FAIL(ctx, FX_EINVAL, "point '%s' on flexible body '%s': give an "
                       "interface node", name, m->bodies[body].name);
    dyn__point *p;
    if (new_point(m, body, name, &p, id, ctx)) return fx_ctx_code(ctx);
    p->x[0] = xyz[0];
    p->x[1] = xyz[1];
    p->x[2] = m->dim == 3 ? xyz[2] : 0.0;
    return FX_OK;
}

/* Spatial node point: translations UX, UY, UZ (required) and the small
 * rotations RX, RY, RZ where the node has them (otherwise the point turns
 * with the frame). */
static fx_code node_point3(dyn_model *m, size_t body, const char *name, long node,
                           const double *x, size_t *id, fx_ctx *ctx)
{
    const dyn__body *b = &m->bodies[body];
    const red_body *rb = b->rb;
    long ic[6];
    for (int c = 0; c < 6; c++) ic[c] = bdof(rb, node, c + 1);
    if (!x || ic[0] < 0 || ic[1] < 0 || ic[2] < 0)
        return FX_FAIL(ctx, FX_EINVAL, "point '%s': node %ld is not an interface node "
                       "(with UX, UY, UZ) of body '%s'", name, node, b->name);
    const size_t nf = b->nf, n = rb->n;
    double *E = fx_calloc(ctx, 3 * nf + 1, sizeof *E);
    double *e = fx_calloc(ctx, 3 * nf + 1, sizeof *e);
    dyn__point *p;
    if (!E || !e || new_point(m, body, name, &p, id, ctx)) {
        free(E);
        free(e);
        return fx_ctx_code(ctx);
    }
    for (size_t j = 0; j < nf; j++)
        for (int c = 0; c < 3; c++) {
            E[c + 3 * j] = b->B[ic[c] + n * j];
            if (ic[3 + c] >= 0) e[c + 3 * j] = b->B[ic[3 + c] + n * j];
        }
    for (int c = 0; c < 3 && b->Kj; c++) p->H[c] = b->Kj + (size_t)ic[c] * nf * nf;
    memcpy(p->x, x, 3 * sizeof *x);
    p->E = E;
    p->e = e;
    p->node = node;
    return FX_OK;
}

/* A point at a node that is not an interface node: its motion from the
 * stored rows of T (reduce --recover), its place from the body file's
 * recovery coordinates.  Small rotations where the rows have them. */
static fx_code recovery_point(dyn_model *m, size_t body, const char *name, long node,
                              size_t *id, fx_ctx *ctx)
{
    const dyn__body *b = &m->bodies[body];
    const red_body *rb = b->rb;
    const double *x = NULL;
    for (size_t r = 0; r < rb->nrec && !x; r++)
        if (rb->rnode[r] == node) x = rb->rxyz + 3 * r;
    if (!x)
        return FX_FAIL(ctx, FX_EINVAL, "point '%s': node %ld is neither an interface node "
                       "nor a recovery node of body '%s' (reduce with --recover all, or "
                       "--recover SET with the node in SET)", name, node, b->name);
    if (isnan(x[0]))
        return FX_FAIL(ctx, FX_EINVAL, "point '%s': body '%s' has no coordinates of "
                       "recovery node %ld (reduced without geometry, or by a flexcms "
                       "before recovery/xyz: reduce it again)", name, b->name, node);
    const int d3 = m->dim == 3;
    const size_t nf = b->nf, dim = d3 ? 3 : 2, nrot = d3 ? 3 : 1;
    double *E = fx_calloc(ctx, dim * nf + 1, sizeof *E);
    double *e = fx_calloc(ctx, nrot * nf + 1, sizeof *e);
    double *row = fx_calloc(ctx, nf + 1, sizeof *row);
    dyn__point *p = NULL;
    if (!E || !e || !row) goto fail;
    for (size_t c = 0; c < dim; c++) {
        if (!dyn__recovery_row(b, node, (int)c + 1, row)) {
            FX_FAIL(ctx, FX_EINVAL, "point '%s': body '%s' has no recovery row for node "
                    "%ld U%c", name, b->name, node, "XYZ"[c]);
            goto fail;
        }
        for (size_t j = 0; j < nf; j++) E[c + dim * j] = row[j];
    }
    for (size_t c = 0; c < nrot; c++)
        if (dyn__recovery_row(b, node, d3 ? (int)c + 4 : 6, row))
            for (size_t j = 0; j < nf; j++) e[c + nrot * j] = row[j];
    if (new_point(m, body, name, &p, id, ctx)) goto fail;
    free(row);
    for (size_t a = 0; a < 3; a++) p->x[a] = a < dim ? x[a] : 0.0;
    p->E = E;
    p->e = e;
    p->node = node;
    p->recovered = 1;
    return FX_OK;
fail:
    free(E);
    free(e);
    free(row);
    return fx_ctx_code(ctx);
}

/* Whether (node, comp) has a recovery row. */
static int has_recovery_row(const red_body *rb, long node, int comp)
{
    for (size_t r = 0; r < rb->nrec; r++)
        if (rb->rnode[r] == node && rb->rcomp[r] == comp) return 1;
    return 0;
}

fx_code dyn_add_carried_point(dyn_model *m, size_t body, const char *name, const double xyz[3],
                              size_t *id, fx_ctx *ctx)
{
    if (body >= m->nbodies || m->bodies[body].kind != DYN__FLEX)
        return dyn_add_point(m, body, name, xyz, id, ctx);
    const dyn__body *b = &m->bodies[body];
    const red_body *rb = b->rb;
    if (m->dim != 3)
        return FX_FAIL(ctx, FX_EINVAL, "point '%s' on flexible body '%s': a point carried by a "
                       "node needs a spatial model", name, b->name);
    /* the nearest node with all three rotations: interface, then recovery */
    long node = 0;
    double best = INFINITY;
    for (size_t k = 0; k < rb->ninode + rb->nrec; k++) {
        const int rec = k >= rb->ninode;
        const long n = rec ? rb->rnode[k - rb->ninode] : rb->inode[k];
        const double *x = rec ? rb->rxyz + 3 * (k - rb->ninode) : rb->ixyz + 3 * k;
        int rot = 1;
        for (int c = 4; c <= 6; c++) rot &= rec ? has_recovery_row(rb, n, c) : bdof(rb, n, c) >= 0;
        const double d = (x[0] - xyz[0]) * (x[0] - xyz[0]) + (x[1] - xyz[1]) * (x[1] - xyz[1]) +
                         (x[2] - xyz[2]) * (x[2] - xyz[2]);
        if (rot && d < best) {
            best = d;
            node = n;
        }
    }
    if (!node)
        return FX_FAIL(ctx, FX_EINVAL, "point '%s' on flexible body '%s': no interface or "
                       "recovery node of the body has rotations to carry it", name, b->name);
    size_t k;
    if (dyn_add_node_point(m, body, name, node, &k, ctx)) return fx_ctx_code(ctx);
    /* u = u_n + theta_n x d: E += e x d, column by column */
    dyn__point *p = &m->points[k];
    const double d[3] = {xyz[0] - p->x[0], xyz[1] - p->x[1], xyz[2] - p->x[2]};
    for (size_t j = 0; j < b->nf; j++) {
        const double *e = p->e + 3 * j;
        double *E = p->E + 3 * j;
        E[0] += e[1] * d[2] - e[2] * d[1];
        E[1] += e[2] * d[0] - e[0] * d[2];
        E[2] += e[0] * d[1] - e[1] * d[0];
    }
    memcpy(p->x, xyz, 3 * sizeof *xyz);
    if (id) *id = k;
    return FX_OK;
}

/* Joints, springs and forces act at interface nodes only: a load at a
 * recovery node has no static mode in the basis, so its quasi-static
 * response would be missing. */
static fx_code check_loadable(const dyn_model *m, size_t point, const char *what,
                              fx_ctx *ctx)
{
    const dyn__point *p = &m->points[point];
    if (!p->recovered) return FX_OK;
    return FX_FAIL(ctx, FX_EINVAL, "%s: point '%s' is at node %ld of body '%s', a recovery "
                   "node: joints, springs and forces need an interface node (add it to "
                   "the interface: reduce -i)", what, p->name, p->node,
                   m->bodies[p->body].name);
}

fx_code dyn_add_node_point(dyn_model *m, size_t body, const char *name, long node,
                           size_t *id, fx_ctx *ctx)
{
    if (body >= m->nbodies || m->bodies[body].kind != DYN__FLEX)
        return FX_FAIL(ctx, FX_EINVAL, "point '%s': node %ld needs a flexible body", name,
                       node);
    const dyn__body *b = &m->bodies[body];
    const red_body *rb = b->rb;
    const double *x = inode_xyz(rb, node);
    if (!x) return recovery_point(m, body, name, node, id, ctx);
    if (m->dim == 3) return node_point3(m, body, name, node, x, id, ctx);
    long ix = bdof(rb, node, 1), iy = bdof(rb, node, 2), iz = bdof(rb, node, 6);
    if (!x || ix < 0 || iy < 0)
        return FX_FAIL(ctx, FX_EINVAL, "point '%s': node %ld is not an interface node "
                       "(with UX, UY) of body '%s'", name, node, b->name);
    const size_t nf = b->nf, n = rb->n;
    double *E = fx_calloc(ctx, 2 * nf + 1, sizeof *E);
    double *e = fx_calloc(ctx, nf + 1, sizeof *e);
    dyn__point *p;
    if (!E || !e || new_point(m, body, name, &p, id, ctx)) {
        free(E);
        free(e);
        return fx_ctx_code(ctx);
    }
    for (size_t j = 0; j < nf; j++) {
        E[0 + 2 * j] = b->B[ix + n * j];
        E[1 + 2 * j] = b->B[iy + n * j];
        if (iz >= 0) e[j] = b->B[iz + n * j];
    }
    p->x[0] = x[0];
    p->x[1] = x[1];
    if (b->Kj) {
        p->H[0] = b->Kj + (size_t)ix * nf * nf;
        p->H[1] = b->Kj + (size_t)iy * nf * nf;
    }
    p->E = E;
    p->e = e;
    p->node = node;
    return FX_OK;
}

/* Spatial joint: type, axis and frame checked and set in dyn_joint3.c. */
static fx_code add_joint3(dyn_model *m, dyn_joint_type type, const char *name, size_t pa,
                          size_t pb, const double axis[3], size_t *id, fx_ctx *ctx)
{
    dyn__joint tmp;
    memset(&tmp, 0, sizeof tmp);
    if (dyn__joint3_init(&tmp, name, type, axis, ctx)) return fx_ctx_code(ctx);
    dyn__joint *j = PUSH(m, joints, ctx);
    if (!j) return fx_ctx_code(ctx);
    *j = tmp;
    if (!(j->name = fx_aprintf(ctx, "%s", name))) return fx_ctx_code(ctx);
    j->type = type;
    j->pa = pa;
    j->pb = pb;
    j->q0 = j->qd0 = NAN;
    dyn__joint3_pose(m, j);
    number_rows(m);
    if (id) *id = m->njoints - 1;
    return FX_OK;
}

fx_code dyn_add_joint(dyn_model *m, dyn_joint_type type, const char *name, size_t pa,
                      size_t pb, const double axis[3], size_t *id, fx_ctx *ctx)
{
    size_t dup;
    if (check_name("joint", name, ctx)) return fx_ctx_code(ctx);
    if (dyn_joint_find(m, name, &dup))
        return FX_FAIL(ctx, FX_EINVAL, "joint '%s' is defined twice", name);
    if (pa >= m->npoints || pb >= m->npoints)
        return FX_FAIL(ctx, FX_EINVAL, "joint '%s': unknown point", name);
    if (check_loadable(m, pa, "joint", ctx) || check_loadable(m, pb, "joint", ctx))
        return fx_ctx_code(ctx);
    if (m->points[pa].body == m->points[pb].body)
        return FX_FAIL(ctx, FX_EINVAL, "joint '%s': both points are on body '%s'", name,
                       m->bodies[m->points[pa].body].name);
    if (m->dim == 3) return add_joint3(m, type, name, pa, pb, axis, id, ctx);
    if (type == DYN_SPHERICAL || type == DYN_UNIVERSAL || type == DYN_CYLINDRICAL)
        return FX_FAIL(ctx, FX_EINVAL, "joint '%s': spherical, universal and cylindrical "
                       "joints need a spatial mechanism", name);
    double ax[2] = {1, 0};
    if (type == DYN_PRISMATIC) {
        double L = axis ? hypot(axis[0], axis[1]) : 0.0;
        if (!(L > 0))
            return FX_FAIL(ctx, FX_EINVAL, "prismatic joint '%s' needs an axis", name);
        ax[0] = axis[0] / L;
        ax[1] = axis[1] / L;
    }
    dyn__joint *j = PUSH(m, joints, ctx);
    if (!j) return fx_ctx_code(ctx);
    if (!(j->name = fx_aprintf(ctx, "%s", name))) return fx_ctx_code(ctx);
    j->type = type;
    j->pa = pa;
    j->pb = pb;
    j->axis[0] = ax[0];
    j->axis[1] = ax[1];
    j->nrow = type == DYN_FIXED ? 3 : 2;
    j->q0 = j->qd0 = NAN;
    /* the relative angle a prismatic or fixed joint holds, as posed */
    if (type != DYN_REVOLUTE)
        j->phi0 = m->bodies[m->points[pb].body].pose0.angle -
                  m->bodies[m->points[pa].body].pose0.angle;
    number_rows(m);
    if (id) *id = m->njoints - 1;
    return FX_OK;
}

/* Only joints with a coordinate take drivers, one of each kind (force: a
 * torque/force driver, else a prescribed motion). */
static fx_code check_drivable(const dyn_model *m, size_t joint, int force, fx_ctx *ctx)
{
    if (joint >= m->njoints) return FX_FAIL(ctx, FX_EINVAL, "no joint %zu", joint);
    const dyn__joint *j = &m->joints[joint];
    if (j->type == DYN_FIXED || j->type == DYN_SPHERICAL || j->type == DYN_UNIVERSAL)
        return FX_FAIL(ctx, FX_EINVAL, "joint '%s': a fixed, spherical or universal joint "
                       "cannot be driven", j->name);
    if (force ? j->force : j->motion)
        return FX_FAIL(ctx, FX_EINVAL, "joint '%s': already has a %s", j->name,
                       force ? "torque/force driver" : "prescribed motion");
    return FX_OK;
}

fx_code dyn_drive_motion(dyn_model *m, size_t joint, const char *expr_t, const char *where,
                         fx_ctx *ctx)
{
    if (check_drivable(m, joint, 0, ctx)) return fx_ctx_code(ctx);
    dyn__joint *j = &m->joints[joint];
    if (dyn__expr_parse(&j->mexpr, expr_t, 0, NULL, where, ctx)) return fx_ctx_code(ctx);
    j->motion = 1;
    number_rows(m);
    return FX_OK;
}

fx_code dyn_drive_table(dyn_model *m, size_t joint, size_t n, const double *t,
                        const double *q, double v0, double v1, const char *where,
                        fx_ctx *ctx)
{
    if (check_drivable(m, joint, 0, ctx)) return fx_ctx_code(ctx);
    dyn__joint *j = &m->joints[joint];
    const char *w = where ? where : "motion table";
    if (n < 2) return FX_FAIL(ctx, FX_EINVAL, "%s: a motion table needs at least 2 rows", w);
    for (size_t i = 0; i < n; i++)
        if (!isfinite(t[i]) || !isfinite(q[i]) || (i > 0 && !(t[i] > t[i - 1])))
            return FX_FAIL(ctx, FX_EINVAL, "%s: row %zu: times must increase and values be "
                           "finite (t %g, q %g)", w, i + 1, t[i], q[i]);
    dyn__spline *sp;
    if (dyn__spline_create(&sp, n, t, q, v0, v1, ctx)) return fx_ctx_code(ctx);
    j->table = sp;
    j->motion = 1;
    number_rows(m);
    return FX_OK;
}

fx_code dyn_joint_flexibility(dyn_model *m, size_t joint, double k, double c, fx_ctx *ctx)
{
    if (joint >= m->njoints) return FX_FAIL(ctx, FX_EINVAL, "no joint %zu", joint);
    dyn__joint *j = &m->joints[joint];
    if (!j->motion || j->flex || !(k > 0) || !(c >= 0))
        return FX_FAIL(ctx, FX_EINVAL, "joint '%s': a flexible joint needs a prescribed "
                       "(motor) motion first, once, and stiffness > 0, damping >= 0 (got "
                       "%g, %g)", j->name, k, c);
    j->flex = 1;
    j->kflex = k;
    j->cflex = c;
    number_rows(m);
    return FX_OK;
}

fx_code dyn_joint_axis2(dyn_model *m, size_t joint, const double axis_b[3], fx_ctx *ctx)
{
    if (joint >= m->njoints || m->joints[joint].type != DYN_UNIVERSAL)
        return FX_FAIL(ctx, FX_EINVAL, "a second axis needs a universal joint");
    dyn__joint *j = &m->joints[joint];
    if (!(dyn__dot3(axis_b, axis_b) > 0))
        return FX_FAIL(ctx, FX_EINVAL, "joint '%s': the second axis is zero", j->name);
    memcpy(j->axis2, axis_b, sizeof j->axis2);
    dyn__joint3_pose(m, j);
    return FX_OK;
}

fx_code dyn_joint_posed(dyn_model *m, size_t joint, double q_posed, fx_ctx *ctx)
{
    if (joint >= m->njoints || m->dim != 3 ||
        (m->joints[joint].type != DYN_REVOLUTE && m->joints[joint].type != DYN_CYLINDRICAL))
        return FX_FAIL(ctx, FX_EINVAL, "the posed angle is for spatial revolute and "
                       "cylindrical joints");
    m->joints[joint].qoff = q_posed;
    return FX_OK;
}

fx_code dyn_add_point_mass(dyn_model *m, size_t point, double mass, fx_ctx *ctx)
{
    if (point >= m->npoints || !(mass > 0))
        return FX_FAIL(ctx, FX_EINVAL, "point mass: needs a point and a mass > 0 (got %g)",
                       mass);
    const dyn__point *p = &m->points[point];
    dyn__body *b = &m->bodies[p->body];
    if (b->kind != DYN__RIGID)
        return FX_FAIL(ctx, FX_EUNSUP, "point mass at '%s': only on a rigid body (body '%s'); "
                       "attach a small rigid body by a fixed joint instead", p->name, b->name);
    const double *x = p->x, xx = dyn__dot3(x, x);
    b->m += mass;
    for (int i = 0; i < 3; i++) {
        b->s[i] += mass * x[i];
        for (int k = 0; k < 3; k++) b->Jo[i + 3 * k] += mass * ((i == k) * xx - x[i] * x[k]);
    }
    b->J0 += mass * (x[0] * x[0] + x[1] * x[1]);
    return FX_OK;
}

fx_code dyn_drive_force(dyn_model *m, size_t joint, const char *expr, const char *where,
                        fx_ctx *ctx)
{
    if (check_drivable(m, joint, 1, ctx)) return fx_ctx_code(ctx);
    dyn__joint *j = &m->joints[joint];
    if (dyn__expr_parse(&j->fexpr, expr, 1, j->name, where, ctx)) return fx_ctx_code(ctx);
    j->force = 1;
    return FX_OK;
}

fx_code dyn_joint_initial(dyn_model *m, size_t joint, double q0, double qd0, fx_ctx *ctx)
{
    if (joint >= m->njoints) return FX_FAIL(ctx, FX_EINVAL, "no joint %zu", joint);
    m->joints[joint].q0 = q0;
    m->joints[joint].qd0 = qd0;
    return FX_OK;
}

fx_code dyn_body_initial_velocity(dyn_model *m, size_t body, const double v[3],
                                  const double w[3], fx_ctx *ctx)
{
    if (body == 0 || body >= m->nbodies)
        return FX_FAIL(ctx, FX_EINVAL, "initial velocity: no moving body %zu", body);
    memcpy(m->bodies[body].v0, v, sizeof m->bodies[body].v0);
    memcpy(m->bodies[body].w0, w, sizeof m->bodies[body].w0);
    return FX_OK;
}

void dyn_set_gravity(dyn_model *m, const double g[3])
{
    memcpy(m->gravity, g, sizeof m->gravity);
}

fx_code dyn_add_point_force3(dyn_model *m, size_t point, const char *fx, const char *fy,
                             const char *fz, const char *where, fx_ctx *ctx)
{
    if (point >= m->npoints) return FX_FAIL(ctx, FX_EINVAL, "no point %zu", point);
    if (check_loadable(m, point, where ? where : "point force", ctx)) return fx_ctx_code(ctx);
    if (fz && m->dim != 3)
        return FX_FAIL(ctx, FX_EINVAL, "%s: a z force needs a spatial mechanism",
                       where ? where : "point force");
    dyn__pforce *f = PUSH(m, pforces, ctx);
    if (!f) return fx_ctx_code(ctx);
    f->point = point;
    if (dyn__expr_parse(&f->fx, fx, 0, NULL, where, ctx) ||
        dyn__expr_parse(&f->fy, fy, 0, NULL, where, ctx) ||
        (fz && dyn__expr_parse(&f->fz, fz, 0, NULL, where, ctx))) {
        dyn__expr_free(&f->fx);
        dyn__expr_free(&f->fy);
        dyn__expr_free(&f->fz);
        m->npforces--;
        return fx_ctx_code(ctx);
    }
    return FX_OK;
}

fx_code dyn_add_spring(dyn_model *m, const char *name, size_t pa, size_t pb, double k,
                       double c, double L0, fx_ctx *ctx)
{
    if (check_name("spring", name, ctx)) return fx_ctx_code(ctx);
    if (pa >= m->npoints || pb >= m->npoints || pa == pb)
        return FX_FAIL(ctx, FX_EINVAL, "spring '%s': needs two distinct points", name);
    if (check_loadable(m, pa, "spring", ctx) || check_loadable(m, pb, "spring", ctx))
        return fx_ctx_code(ctx);
    if (!(k >= 0 && c >= 0))
        return FX_FAIL(ctx, FX_EINVAL, "spring '%s': stiffness and damping must be >= 0",
                       name);
    dyn__spring *s = PUSH(m, springs, ctx);
    if (!s) return fx_ctx_code(ctx);
    if (!(s->name = fx_aprintf(ctx, "%s", name))) return fx_ctx_code(ctx);
    s->pa = pa;
    s->pb = pb;
    s->k = k;
    s->c = c;
    s->L0 = L0;
    return FX_OK;
}

fx_code dyn_add_joint_coupling(dyn_model *m, const char *name, size_t ja, size_t jb,
                               double ratio, double k, double c, fx_ctx *ctx)
{
    if (check_name("joint coupling", name, ctx))
        return fx_ctx_code(ctx);
    if (ja >= m->njoints || jb >= m->njoints || ja == jb)
        return FX_FAIL(ctx, FX_EINVAL, "joint coupling '%s': needs two distinct joints", name);
    for (int i = 0; i < 2; i++) {
        const dyn__joint *j = &m->joints[i ? jb : ja];
        if (j->type == DYN_FIXED || j->type == DYN_SPHERICAL || j->type == DYN_UNIVERSAL)
            return FX_FAIL(ctx, FX_EINVAL, "joint coupling '%s': joint '%s' has no coordinate",
                           name, j->name);
    }
    if (!(k >= 0 && c >= 0 && isfinite(ratio) && ratio != 0))
        return FX_FAIL(ctx, FX_EINVAL, "joint coupling '%s': stiffness and damping must be >= 0 "
                       "and the ratio finite and not 0", name);
    dyn__coupling *cp = PUSH(m, couplings, ctx);
    if (!cp) return fx_ctx_code(ctx);
    if (!(cp->name = fx_aprintf(ctx, "%s", name))) return fx_ctx_code(ctx);
    cp->ja = ja;
    cp->jb = jb;
    cp->ratio = ratio;
    cp->k = k;
    cp->c = c;
    return FX_OK;
}

/* Entry j of the body file's recovery row r over the body's elastic
 * coordinates: Trec row r times column j of B. */
static double recovery_entry(const dyn__body *b, size_t r, size_t j)
{
    const red_body *rb = b->rb;
    double s = 0.0;
    for (size_t i = 0; i < rb->n; i++) s += rb->Trec[r + rb->nrec * i] * b->B[i + rb->n * j];
    return s;
}

/* Recovery row of (node, comp) in the body's coordinates: Trec row times B. */
int dyn__recovery_row(const dyn__body *b, long node, int comp, double *row)
{
    const red_body *rb = b->rb;
    for (size_t r = 0; r < rb->nrec; r++)
        if (rb->rnode[r] == node && rb->rcomp[r] == comp) {
            for (size_t j = 0; j < b->nf; j++) row[j] = recovery_entry(b, r, j);
            return 1;
        }
    return 0;
}

double dyn__recovered(const dyn__body *b, size_t r, const double *qf)
{
    double val = 0.0;
    for (size_t j = 0; j < b->nf; j++) val += recovery_entry(b, r, j) * qf[j];
    return val;
}

fx_code dyn_add_gauge(dyn_model *m, size_t body, const char *name, long n1,
                      const double x1[3], long n2, const double x2[3], double xi,
                      const double off[3], double E, size_t *id, fx_ctx *ctx)
{
    size_t dup;
    if (check_name("gauge", name, ctx)) return fx_ctx_code(ctx);
    if (body >= m->nbodies || m->bodies[body].kind != DYN__FLEX)
        return FX_FAIL(ctx, FX_EINVAL, "gauge '%s' needs a flexible body", name);
    if (dyn_gauge_find(m, name, &dup))
        return FX_FAIL(ctx, FX_EINVAL, "gauge '%s' is defined twice", name);
    const dyn__body *b = &m->bodies[body];
    const size_t nf = b->nf;
    const int d3 = m->dim == 3;
    double e1[3] = {x2[0] - x1[0], x2[1] - x1[1], d3 ? x2[2] - x1[2] : 0.0};
    const double L = sqrt(dyn__dot3(e1, e1));
    if (!(L > 0) || !(xi >= 0 && xi <= 1))
        return FX_FAIL(ctx, FX_EINVAL, "gauge '%s': nodes %ld and %ld must be distinct and "
                       "0 <= xi <= 1", name, n1, n2);
    for (int i = 0; i < 3; i++) e1[i] /= L;
    /* Element frame: e1 axial, e2 towards the fibre (its offset less the
     * axial part), e3 = e1 x e2; the bending in the plane (e1, e2) has
     * slope theta . e3, so strain = du1/ds - y d2u2/ds2, y = |offset|. */
    double o[3] = {off[0], off[1], d3 ? off[2] : 0.0}, e2[3], e3[3];
    const double oa = dyn__dot3(o, e1);
    for (int i = 0; i < 3; i++) o[i] -= oa * e1[i];
    const double y = sqrt(dyn__dot3(o, o));
    if (y > 1e-12 * L) {
        for (int i = 0; i < 3; i++) e2[i] = o[i] / y;
    } else {                   /* on the axis: any normal (no bending term) */
        const double t[3] = {fabs(e1[0]) < 0.9 ? 1.0 : 0.0, fabs(e1[0]) < 0.9 ? 0.0 : 1.0, 0};
        dyn__cross(e1, t, e3);
        dyn__cross(e3, e1, e2);
        const double n2 = sqrt(dyn__dot3(e2, e2));
        for (int i = 0; i < 3; i++) e2[i] /= n2;
    }
    dyn__cross(e1, e2, e3);
    /* rows of each node: UX UY UZ RX RY RZ (planar: UX UY RZ, the others 0) */
    double *rows = fx_calloc(ctx, 12 * nf + 1, sizeof *rows);
    double *w = fx_calloc(ctx, nf + 1, sizeof *w);
    if (!rows || !w) goto fail;
    static const char *const cname[6] = {"UX", "UY", "UZ", "RX", "RY", "RZ"};
    const long nodes[2] = {n1, n2};
    for (int a = 0; a < 2; a++)
        for (int c = 0; c < 6; c++) {
            if (!d3 && c != 0 && c != 1 && c != 5) continue;
            if (!dyn__recovery_row(b, nodes[a], c + 1, rows + (6 * a + c) * nf)) {
                FX_FAIL(ctx, FX_EINVAL, "gauge '%s': body '%s' has no recovery row for "
                        "node %ld %s", name, b->name, nodes[a], cname[c]);
                goto fail;
            }
        }
    const double h1 = -6 + 12 * xi, h2 = (-4 + 6 * xi) * L, h3 = 6 - 12 * xi,
                 h4 = (-2 + 6 * xi) * L;
    for (size_t j = 0; j < nf; j++) {
        double u[2], v[2], t[2];
        for (int a = 0; a < 2; a++) {
            const double *r = rows + 6 * a * nf + j;
            const double tr[3] = {r[0], r[nf], r[2 * nf]}, rr[3] = {r[3 * nf], r[4 * nf],
                                                                    r[5 * nf]};
            u[a] = dyn__dot3(e1, tr);
            v[a] = dyn__dot3(e2, tr);
            t[a] = dyn__dot3(e3, rr);
        }
        const double curv = (h1 * v[0] + h2 * t[0] + h3 * v[1] + h4 * t[1]) / (L * L);
        w[j] = (u[1] - u[0]) / L - y * curv;
    }
    dyn__gauge *g = PUSH(m, gauges, ctx);
    if (!g) goto fail;
    if (!(g->name = fx_aprintf(ctx, "%s", name))) return fx_ctx_code(ctx);
    g->body = body;
    g->w = w;
    g->E = E;
    free(rows);
    if (id) *id = m->ngauges - 1;
    return FX_OK;
fail:
    free(rows);
    free(w);
    return fx_ctx_code(ctx);
}

fx_code dyn_body_initial_elastic(dyn_model *m, size_t body, const double *q0, fx_ctx *ctx)
{
    if (body >= m->nbodies || m->bodies[body].kind != DYN__FLEX)
        return FX_FAIL(ctx, FX_EINVAL, "initial elastic coordinates need a flexible body");
    dyn__body *b = &m->bodies[body];
    if (!b->q0 && !(b->q0 = fx_calloc(ctx, b->nf + 1, sizeof *b->q0))) return fx_ctx_code(ctx);
    memcpy(b->q0, q0, b->nf * sizeof *b->q0);
    return FX_OK;
}

const double *dyn_body_elastic_stiffness(const dyn_model *m, size_t body)
{
    return m->bodies[body].Kf;
}

const double *dyn_body_basis(const dyn_model *m, size_t body)
{
    return m->bodies[body].B;
}
