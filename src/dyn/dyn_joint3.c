/* Spatial joints (dim 3): their constraint rows, joint coordinates and
 * reactions, all from the point kinematics of dyn_point.c (dyn__pk: position,
 * rotation A, angular velocity w, Jacobians J and Jphi with dw/dt = Jphi
 * qdd exactly, acceleration bias zeta).  docs/dyn-spatial.md.
 *
 * Each joint carries a frame on body a: its unit axis u and two normals
 * n1, n2 (n1 x n2 = u), and b's images of u and n1 as posed (ub, mb).  Two
 * kinds of rows:
 * - dot rows, body-fixed vectors a (on a) and b (on b) stay orthogonal:
 *   Phi = A_a a . A_b b, variation (a x b) . (dpi_a - dpi_b);
 * - line rows, b's point stays on a's line along n through a's point:
 *   Phi = d . n, d = r_b - r_a, variation n . (dr_b - dr_a) + (n x d) . dpi_a,
 *   second derivative less the part in qdd
 *   n . (zeta_b - zeta_a) + 2 (w_a x n) . d' + d . (w_a x (w_a x n)).
 *
 *   revolute     3 point rows + n1.ub, n2.ub                 angle about u
 *   spherical    3 point rows
 *   universal    3 point rows + u.vb (vb b's second axis)
 *   fixed        3 point rows + n1.ub, n2.ub, n2.mb
 *   prismatic    line rows along n1, n2 + n1.ub, n2.ub, n2.mb   travel d.u
 *   cylindrical  line rows along n1, n2 + n1.ub, n2.ub          angle about u
 *
 * The angle is atan2(n2 . m, n1 . m), m = b's image of n1, plus the
 * coordinate as posed (qoff), counted over whole turns from the last
 * accepted state (qprev, the simulation's), so omega t and torques work
 * past pi. */
#include <math.h>
#include <string.h>

#include "dyn_impl.h"

fx_code dyn__joint3_init(dyn__joint *j, const char *name, dyn_joint_type type,
                         const double axis[3], fx_ctx *ctx)
{
    double u[3] = {1, 0, 0};
    if (type != DYN_SPHERICAL && type != DYN_FIXED) {
        const double L = axis ? sqrt(dyn__dot3(axis, axis)) : 0.0;
        if (!(L > 0))
            return FX_FAIL(ctx, FX_EINVAL, "joint '%s' in a spatial mechanism needs an axis",
                           name);
        for (int i = 0; i < 3; i++) u[i] = axis[i] / L;
    }
    memcpy(j->axis, u, sizeof u);
    /* n1: the unit vector of the coordinate axis least aligned with u,
     * made orthogonal to it; n2 = u x n1 */
    int k = 0;
    for (int i = 1; i < 3; i++)
        if (fabs(u[i]) < fabs(u[k])) k = i;
    double n1[3] = {0, 0, 0};
    n1[k] = 1.0;
    const double d = dyn__dot3(n1, u);
    for (int i = 0; i < 3; i++) n1[i] -= d * u[i];
    const double L = sqrt(dyn__dot3(n1, n1));
    for (int i = 0; i < 3; i++) j->n1[i] = n1[i] / L;
    dyn__cross(u, j->n1, j->n2);
    switch (type) {
    case DYN_SPHERICAL: j->nrow = 3; break;
    case DYN_UNIVERSAL: j->nrow = 4; break;
    case DYN_REVOLUTE: j->nrow = 5; break;
    case DYN_CYLINDRICAL: j->nrow = 4; break;
    case DYN_PRISMATIC: j->nrow = 5; break;
    case DYN_FIXED: j->nrow = 6; break;
    default: return FX_FAIL(ctx, FX_EINVAL, "joint '%s': unknown type %d", name, (int)type);
    }
    return FX_OK;
}

void dyn__joint3_pose(const dyn_model *m, dyn__joint *j)
{
    const dyn__body *ba = &m->bodies[m->points[j->pa].body];
    const dyn__body *bb = &m->bodies[m->points[j->pb].body];
    double pa[7] = {0, 0, 0, 1, 0, 0, 0}, pb[7] = {0, 0, 0, 1, 0, 0, 0}, Aa[9], Ab[9];
    if (ba->kind != DYN__GROUND) dyn__pose_coords(ba, pa);
    if (bb->kind != DYN__GROUND) dyn__pose_coords(bb, pb);
    dyn__ep_rot(pa + 3, Aa);
    dyn__ep_rot(pb + 3, Ab);
    double g[3];
    dyn__mat3v(Aa, j->axis, g);
    dyn__mat3tv(Ab, g, j->ub);
    dyn__mat3v(Aa, j->n1, g);
    dyn__mat3tv(Ab, g, j->mb);
    const double L2 = dyn__dot3(j->axis2, j->axis2);
    if (j->type == DYN_UNIVERSAL && L2 > 0)
        for (int i = 0; i < 3; i++) j->vb[i] = j->axis2[i] / sqrt(L2);
    else
        memcpy(j->vb, j->mb, sizeof j->vb);
}

/* Spatial orientation row: A_a al . A_b bl = 0 with its Jacobian and the
 * acceleration right-hand side -((wa x (wa x a)) . b + 2 (wa x a) . (wb x b)
 * + a . (wb x (wb x b))). */
static void dot_row(const dyn_model *m, size_t ba, size_t bb, const dyn__pk *ka,
                    const dyn__pk *kb, const double al[3], const double bl[3], size_t r,
                    double *Phi, double *Phiq, size_t ld, double *Phit, double *gacc)
{
    double a[3], b[3], axb[3];
    dyn__mat3v(ka->A, al, a);
    dyn__mat3v(kb->A, bl, b);
    dyn__cross(a, b, axb);
    if (Phi) Phi[r] = dyn__dot3(a, b);
    if (Phit) Phit[r] = 0.0;
    if (gacc) {
        double wa[3], wwa[3], wb[3], wwb[3];
        dyn__cross(ka->w, a, wa);
        dyn__cross(ka->w, wa, wwa);
        dyn__cross(kb->w, b, wb);
        dyn__cross(kb->w, wb, wwb);
        double ba_[3], bb_[3];   /* the angular velocities' biases (flexible nodes) */
        dyn__cross(ka->wb, a, ba_);
        dyn__cross(kb->wb, b, bb_);
        gacc[r] = -(dyn__dot3(wwa, b) + 2 * dyn__dot3(wa, wb) + dyn__dot3(a, wwb) +
                    dyn__dot3(ba_, b) + dyn__dot3(a, bb_));
    }
    if (Phiq)
        for (int i = 0; i < 3; i++) {
            dyn__add_block(m, ba, ka->Jphi + i, 3, axb[i], Phiq + r, ld);
            dyn__add_block(m, bb, kb->Jphi + i, 3, -axb[i], Phiq + r, ld);
        }
}

/* d . n (n = A_a nl): its value, its gradient added into row (stride rs;
 * NULL: not wanted), its rate and its acceleration bias. */
static double along(const dyn_model *m, size_t ba, size_t bb, const dyn__pk *ka,
                    const dyn__pk *kb, const double nl[3], double *row, size_t rs,
                    double *rate, double *bias)
{
    double n[3], d[3], dd[3], nd[3], wn[3], wwn[3];
    dyn__mat3v(ka->A, nl, n);
    for (int i = 0; i < 3; i++) {
        d[i] = kb->r[i] - ka->r[i];
        dd[i] = kb->rd[i] - ka->rd[i];
    }
    dyn__cross(ka->w, n, wn);
    if (row) {
        dyn__cross(n, d, nd);
        for (int i = 0; i < 3; i++) {
            dyn__add_block(m, bb, kb->J + i, 3, n[i], row, rs);
            dyn__add_block(m, ba, ka->J + i, 3, -n[i], row, rs);
            dyn__add_block(m, ba, ka->Jphi + i, 3, nd[i], row, rs);
        }
    }
    if (rate) *rate = dyn__dot3(n, dd) + dyn__dot3(d, wn);
    if (bias) {
        dyn__cross(ka->w, wn, wwn);
        double dz[3] = {kb->zeta[0] - ka->zeta[0], kb->zeta[1] - ka->zeta[1],
                        kb->zeta[2] - ka->zeta[2]};
        double bn[3];
        dyn__cross(ka->wb, n, bn);
        *bias = dyn__dot3(n, dz) + 2 * dyn__dot3(wn, dd) + dyn__dot3(d, wwn) + dyn__dot3(d, bn);
    }
    return dyn__dot3(d, n);
}

static void line_row(const dyn_model *m, size_t ba, size_t bb, const dyn__pk *ka,
                     const dyn__pk *kb, const double nl[3], size_t r, double *Phi,
                     double *Phiq, size_t ld, double *Phit, double *gacc)
{
    double bias;
    const double v = along(m, ba, bb, ka, kb, nl, Phiq ? Phiq + r : NULL, ld, NULL,
                           gacc ? &bias : NULL);
    if (Phi) Phi[r] = v;
    if (Phit) Phit[r] = 0.0;
    if (gacc) gacc[r] = -bias;
}

void dyn__joint3_rows(const dyn_model *m, const dyn__joint *j, const dyn__pk *ka,
                      const dyn__pk *kb, double *Phi, double *Phiq, size_t ld, double *Phit,
                      double *gacc)
{
    const size_t ba = m->points[j->pa].body, bb = m->points[j->pb].body;
    size_t r = j->row;
    const int line = j->type == DYN_PRISMATIC || j->type == DYN_CYLINDRICAL;
    if (line) {
        line_row(m, ba, bb, ka, kb, j->n1, r++, Phi, Phiq, ld, Phit, gacc);
        line_row(m, ba, bb, ka, kb, j->n2, r++, Phi, Phiq, ld, Phit, gacc);
    } else {
        dyn__point_rows(m, j, ka, kb, Phi, Phiq, ld, Phit, gacc);
        r += 3;
    }
    if (j->type == DYN_SPHERICAL) return;
    if (j->type == DYN_UNIVERSAL) {
        dot_row(m, ba, bb, ka, kb, j->axis, j->vb, r, Phi, Phiq, ld, Phit, gacc);
        return;
    }
    dot_row(m, ba, bb, ka, kb, j->n1, j->ub, r++, Phi, Phiq, ld, Phit, gacc);
    dot_row(m, ba, bb, ka, kb, j->n2, j->ub, r++, Phi, Phiq, ld, Phit, gacc);
    if (j->type == DYN_FIXED || j->type == DYN_PRISMATIC)
        dot_row(m, ba, bb, ka, kb, j->n2, j->mb, r, Phi, Phiq, ld, Phit, gacc);
}

double dyn__joint3_coord(const dyn_model *m, const dyn__joint *j, double qprev,
                         const dyn__pk *ka, const dyn__pk *kb, size_t nq, double *G,
                         double *rate, double *bias)
{
    const size_t ba = m->points[j->pa].body, bb = m->points[j->pb].body;
    if (G) memset(G, 0, nq * sizeof *G);
    if (j->type == DYN_PRISMATIC)
        return along(m, ba, bb, ka, kb, j->axis, G, 1, rate, bias);
    if (!dyn__has_angle(j)) {
        if (rate) *rate = 0.0;
        if (bias) *bias = 0.0;
        return 0.0;
    }
    /* angle about the axis: atan2(n2 . m, n1 . m), m = b's image of n1;
     * its variation is kv . (dpi_b - dpi_a), kv = m x (x n2 - y n1) / (x^2 + y^2) */
    double n1[3], n2[3], mv[3], kv[3], t[3];
    dyn__mat3v(ka->A, j->n1, n1);
    dyn__mat3v(ka->A, j->n2, n2);
    dyn__mat3v(kb->A, j->mb, mv);
    const double x = dyn__dot3(n1, mv), y = dyn__dot3(n2, mv), r2 = x * x + y * y;
    for (int i = 0; i < 3; i++) t[i] = (x * n2[i] - y * n1[i]) / r2;
    dyn__cross(mv, t, kv);
    if (G)
        for (int i = 0; i < 3; i++) {
            dyn__add_block(m, bb, kb->Jphi + i, 3, kv[i], G, 1);
            dyn__add_block(m, ba, ka->Jphi + i, 3, -kv[i], G, 1);
        }
    const double dw[3] = {kb->w[0] - ka->w[0], kb->w[1] - ka->w[1], kb->w[2] - ka->w[2]};
    if (rate) *rate = dyn__dot3(kv, dw);
    if (bias) {
        /* on the constraint kv is a's axis u, so d kv/dt = w_a x u */
        double u[3], wu[3];
        dyn__mat3v(ka->A, j->axis, u);
        dyn__cross(ka->w, u, wu);
        *bias = dyn__dot3(wu, dw) + dyn__dot3(kv, kb->wb) - dyn__dot3(kv, ka->wb);
    }
    const double c = atan2(y, x) + j->qoff;
    return c + 2 * M_PI * round((qprev - c) / (2 * M_PI));
}

void dyn__joint3_reaction(const dyn_model *m, const dyn__joint *j, const double *q,
                          const double *lam, double f[3], double mom[3], double *ws)
{
    dyn__pk ka = {0}, kb = {0};
    dyn__pk_init(m, ws, &ka, &kb);
    dyn__point_kin(m, j->pa, q, NULL, 0, &ka);
    dyn__point_kin(m, j->pb, q, NULL, 0, &kb);
    const double *l = lam + j->row;
    double v[3], w[3], c[3];
    memset(f, 0, 3 * sizeof *f);
    memset(mom, 0, 3 * sizeof *mom);
    size_t r = 0;
    if (j->type == DYN_PRISMATIC || j->type == DYN_CYLINDRICAL) {
        /* d . n rows: force -lambda n on b, at b's point */
        dyn__mat3v(ka.A, j->n1, v);
        dyn__mat3v(ka.A, j->n2, w);
        for (int i = 0; i < 3; i++) f[i] = -(l[0] * v[i] + l[1] * w[i]);
        r = 2;
    } else {
        for (int i = 0; i < 3; i++) f[i] = l[i];
        r = 3;
    }
    /* dot rows a . b: moment lambda (a x b) on b */
    const double *pairs[3][2] = {{j->n1, j->ub}, {j->n2, j->ub}, {j->n2, j->mb}};
    size_t np = 0;
    if (j->type == DYN_UNIVERSAL) {
        pairs[0][0] = j->axis;
        pairs[0][1] = j->vb;
        np = 1;
    } else if (j->type == DYN_REVOLUTE || j->type == DYN_CYLINDRICAL) {
        np = 2;
    } else if (j->type == DYN_FIXED || j->type == DYN_PRISMATIC) {
        np = 3;
    }
    for (size_t k = 0; k < np; k++, r++) {
        dyn__mat3v(ka.A, pairs[k][0], v);
        dyn__mat3v(kb.A, pairs[k][1], w);
        dyn__cross(v, w, c);
        for (int i = 0; i < 3; i++) mom[i] += l[r] * c[i];
    }
    if (dyn__has_mrow(j)) {
        /* the prescribed motion's row s - f(t): -lambda along the axis */
        const double lm = lam[j->mrow];
        dyn__mat3v(ka.A, j->axis, v);
        for (int i = 0; i < 3; i++) {
            if (j->type == DYN_PRISMATIC) f[i] -= lm * v[i];
            else mom[i] -= lm * v[i];
        }
    }
}
