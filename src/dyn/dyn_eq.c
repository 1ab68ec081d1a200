/* Planar kinematics and the equations of motion of the floating frame.
 *
 * A body's coordinates are R (2), theta and q_f.  A material point with
 * undeformed body-frame position u0 and elastic displacement Phi q_f is at
 * r = R + A(theta) p, p = u0 + Phi q_f, so with Om = [0 -1; 1 0]
 *   r'' = R'' + A (theta'' Om p + Phi q_f'') + A (-theta'^2 p + 2 theta' Om Phi q_f').
 * Virtual work of the inertia forces over the body, with the invariants of
 * the reduced body (dyn_impl.h), gives the mass matrix
 *   M_RR = m I, M_Rt = A Om c, M_Rf = A C, M_tt = Jt, M_tf = h, M_ff = Mf
 * and the quadratic velocity terms (moved to the right-hand side)
 *   qv_R = A (-theta'^2 c + 2 theta' Om C q_f')
 *   qv_t = 2 theta' (g + Ss q_f)' q_f'
 *   qv_f = -theta'^2 (g + Ss q_f) - 2 theta' Gt q_f'
 * (centrifugal, Coriolis; Gt is the antisymmetric gyroscopic matrix of
 * seed 000).  These are the Lagrange equations of T = 1/2 v' M(q) v. */
#include <math.h>
#include <string.h>

#include "dyn_impl.h"

static void rot(double th, double A[4])
{
    const double c = cos(th), s = sin(th);
    A[0] = c; A[1] = s; A[2] = -s; A[3] = c;   /* column-major */
}

/* ---- spatial: Euler parameters (docs/dyn-spatial.md) ------------------ */
void dyn__ep_G(const double p[4], double G[12])
{
    const double e0 = p[0], e1 = p[1], e2 = p[2], e3 = p[3];
    const double g[12] = {-e1, -e2, -e3, e0, e3, -e2, -e3, e0, e1, e2, -e1, e0};
    memcpy(G, g, sizeof g);
}

void dyn__ep_L(const double p[4], double L[12])
{
    const double e0 = p[0], e1 = p[1], e2 = p[2], e3 = p[3];
    const double l[12] = {-e1, -e2, -e3, e0, -e3, e2, e3, e0, -e1, -e2, e1, e0};
    memcpy(L, l, sizeof l);
}

void dyn__ep_rot(const double p[4], double A[9])
{
    double G[12], L[12];
    dyn__ep_G(p, G);
    dyn__ep_L(p, L);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            double sum = 0.0;
            for (int k = 0; k < 4; k++) sum += G[i + 3 * k] * L[j + 3 * k];
            A[i + 3 * j] = sum;
        }
}

/* Spatial rigid point: r = R + A x, w = 2 G p', J = [I, -2 (A x)~ G],
 * Jphi = [0, 2 G], zeta = w x (w x A x) (G' p' = 0 makes dw/dt = 2 G p''). */
static void point_kin3(const dyn__point *p, const dyn__body *b, const double *q,
                       const double *v, int rigid, dyn__pk *k)
{
    static const double I9[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    if (b->kind == DYN__GROUND) {
        memcpy(k->r, p->x, sizeof k->r);
        memcpy(k->A, I9, sizeof k->A);
        memset(k->rd, 0, sizeof k->rd);
        memset(k->zeta, 0, sizeof k->zeta);
        memset(k->w, 0, sizeof k->w);
        memset(k->wb, 0, sizeof k->wb);
        k->phi = k->phid = 0.0;
        return;
    }
    if (b->kind == DYN__FLEX) {
        dyn__flex3_point_kin(p, b, q, v, rigid, k);
        return;
    }
    const double *qb = q + b->off, *vb = v ? v + b->off : NULL;
    double G[12], a[3];
    dyn__ep_rot(qb + 3, k->A);
    dyn__ep_G(qb + 3, G);
    dyn__mat3v(k->A, p->x, a);
    for (int i = 0; i < 3; i++) k->r[i] = qb[i] + a[i];
    k->phi = k->phid = 0.0;
    memset(k->wb, 0, sizeof k->wb);
    if (vb) {
        double wa[3];
        for (int i = 0; i < 3; i++)
            k->w[i] = 2 * (G[i] * vb[3] + G[i + 3] * vb[4] + G[i + 6] * vb[5] + G[i + 9] * vb[6]);
        dyn__cross(k->w, a, wa);
        dyn__cross(k->w, wa, k->zeta);
        for (int i = 0; i < 3; i++) k->rd[i] = vb[i] + wa[i];
    } else {
        memset(k->rd, 0, sizeof k->rd);
        memset(k->zeta, 0, sizeof k->zeta);
        memset(k->w, 0, sizeof k->w);
    }
    if (k->J) {
        memset(k->J, 0, 21 * sizeof *k->J);
        for (int i = 0; i < 3; i++) k->J[i + 3 * i] = 1.0;
        for (int c = 0; c < 4; c++) {
            const double *g = G + 3 * c;
            double ag[3];
            dyn__cross(a, g, ag);   /* a~ g */
            for (int i = 0; i < 3; i++) k->J[i + 3 * (3 + c)] = -2 * ag[i];
        }
    }
    if (k->Jphi) {
        memset(k->Jphi, 0, 21 * sizeof *k->Jphi);
        for (int i = 0; i < 12; i++) k->Jphi[9 + i] = 2 * G[i];
    }
}

size_t dyn__pk_ws(const dyn_model *m)
{
    /* spatial flexible bodies use 21 nf of it in dyn__assemble */
    return 12 * (dyn__nframe(m) + dyn__nfmax(m)) + (m->dim == 3 ? 9 * dyn__nfmax(m) : 0);
}

void dyn__point_kin(const dyn_model *m, size_t pi, const double *q, const double *v,
                    int rigid, dyn__pk *k)
{
    const dyn__point *p = &m->points[pi];
    const dyn__body *b = &m->bodies[p->body];
    if (m->dim == 3) {
        point_kin3(p, b, q, v, rigid, k);
        return;
    }
    if (b->kind == DYN__GROUND) {
        k->r[0] = p->x[0];
        k->r[1] = p->x[1];
        k->rd[0] = k->rd[1] = k->zeta[0] = k->zeta[1] = 0.0;
        k->phi = k->phid = 0.0;
        return;
    }
    const size_t nf = rigid ? 0 : (p->E ? b->nf : 0), nb = 3 + b->nf;
    const double *qb = q + b->off, *vb = v ? v + b->off : NULL;
    double A[4];
    rot(qb[2], A);
    double pl[2] = {p->x[0], p->x[1]}, el[2] = {0, 0};   /* p and Phi q_f' (local) */
    double phi = qb[2], phid = vb ? vb[2] : 0.0;
    for (size_t j = 0; j < nf; j++) {
        pl[0] += p->E[2 * j] * qb[3 + j];
        pl[1] += p->E[2 * j + 1] * qb[3 + j];
        phi += p->e[j] * qb[3 + j];
        if (vb) {
            el[0] += p->E[2 * j] * vb[3 + j];
            el[1] += p->E[2 * j + 1] * vb[3 + j];
            phid += p->e[j] * vb[3 + j];
        }
    }
    const double Ap[2] = {A[0] * pl[0] + A[2] * pl[1], A[1] * pl[0] + A[3] * pl[1]};
    const double AOp[2] = {-Ap[1], Ap[0]};              /* A Om p = Om A p */
    const double Ae[2] = {A[0] * el[0] + A[2] * el[1], A[1] * el[0] + A[3] * el[1]};
    k->r[0] = qb[0] + Ap[0];
    k->r[1] = qb[1] + Ap[1];
    k->phi = phi;
    k->phid = phid;
    if (vb) {
        const double td = vb[2];
        k->rd[0] = vb[0] + td * AOp[0] + Ae[0];
        k->rd[1] = vb[1] + td * AOp[1] + Ae[1];
        k->zeta[0] = -td * td * Ap[0] - 2 * td * Ae[1];
        k->zeta[1] = -td * td * Ap[1] + 2 * td * Ae[0];
    } else {
        k->rd[0] = k->rd[1] = k->zeta[0] = k->zeta[1] = 0.0;
    }
    if (k->J) {
        memset(k->J, 0, 2 * nb * sizeof *k->J);
        k->J[0] = 1.0;
        k->J[3] = 1.0;
        k->J[4] = AOp[0];
        k->J[5] = AOp[1];
        for (size_t j = 0; j < nf; j++) {
            k->J[2 * (3 + j)] = A[0] * p->E[2 * j] + A[2] * p->E[2 * j + 1];
            k->J[2 * (3 + j) + 1] = A[1] * p->E[2 * j] + A[3] * p->E[2 * j + 1];
        }
    }
    if (k->Jphi) {
        memset(k->Jphi, 0, nb * sizeof *k->Jphi);
        k->Jphi[2] = 1.0;
        for (size_t j = 0; j < nf; j++) k->Jphi[3 + j] = p->e[j];
    }
}

size_t dyn__nc(const dyn_model *m)
{
    size_t n = 0;
    for (size_t i = 0; i < m->njoints; i++) n += m->joints[i].nrow + (size_t)dyn__has_mrow(&m->joints[i]);
    if (m->dim == 3) n += m->nbodies - 1;   /* Euler-parameter normalisation */
    return n;
}

/* Scatter helpers: add s * (row over a body block) into a global row. */
void dyn__add_block(const dyn_model *m, size_t body, const double *blk, size_t stride,
                    double s, double *row, size_t rstride)
{
    const dyn__body *b = &m->bodies[body];
    if (b->kind == DYN__GROUND) return;
    for (size_t j = 0; j < dyn__nframe(m) + b->nf; j++)
        row[(b->off + j) * rstride] += s * blk[j * stride];
}

/* The joint coordinate's gradient over q into G (nq, zeroed here) and its
 * value and rate; k1, k2 are the point kinematics. */
static double joint_coord_grad(const dyn_model *m, const dyn__joint *j, const dyn__pk *ka,
                               const dyn__pk *kb, size_t nq, double *G, double *rate,
                               double *bias)
{
    if (m->dim == 3) return dyn__joint3_coord(m, j, ka, kb, nq, G, rate, bias);
    const size_t ba = m->points[j->pa].body, bb = m->points[j->pb].body;
    if (G) memset(G, 0, nq * sizeof *G);
    if (j->type == DYN_REVOLUTE || j->type == DYN_FIXED) {
        if (G) {
            dyn__add_block(m, bb, kb->Jphi, 1, 1.0, G, 1);
            dyn__add_block(m, ba, ka->Jphi, 1, -1.0, G, 1);
        }
        if (rate) *rate = kb->phid - ka->phid;
        if (bias) *bias = 0.0;
        return kb->phi - ka->phi;
    }
    /* Prismatic: s = d . u, u = Rot(phi_a) axis. */
    const double c = cos(ka->phi), sn = sin(ka->phi);
    const double u[2] = {c * j->axis[0] - sn * j->axis[1], sn * j->axis[0] + c * j->axis[1]};
    const double Ou[2] = {-u[1], u[0]};
    const double d[2] = {kb->r[0] - ka->r[0], kb->r[1] - ka->r[1]};
    const double dd[2] = {kb->rd[0] - ka->rd[0], kb->rd[1] - ka->rd[1]};
    const double dOu = d[0] * Ou[0] + d[1] * Ou[1];
    if (G) {
        dyn__add_block(m, bb, kb->J, 2, u[0], G, 1);
        dyn__add_block(m, bb, kb->J + 1, 2, u[1], G, 1);
        dyn__add_block(m, ba, ka->J, 2, -u[0], G, 1);
        dyn__add_block(m, ba, ka->J + 1, 2, -u[1], G, 1);
        dyn__add_block(m, ba, ka->Jphi, 1, dOu, G, 1);
    }
    const double w = ka->phid;
    if (rate) *rate = dd[0] * u[0] + dd[1] * u[1] + w * dOu;
    if (bias)
        *bias = u[0] * (kb->zeta[0] - ka->zeta[0]) + u[1] * (kb->zeta[1] - ka->zeta[1]) +
                2 * w * (dd[0] * Ou[0] + dd[1] * Ou[1]) - w * w * (d[0] * u[0] + d[1] * u[1]);
    return d[0] * u[0] + d[1] * u[1];
}

/* Workspace layout for point kinematics: two J and two Jphi blocks of
 * 3 nbmax each. */
static void pk_init(const dyn_model *m, double *ws, dyn__pk *ka, dyn__pk *kb)
{
    const size_t nb = dyn__nframe(m) + dyn__nfmax(m);
    ka->J = ws;
    kb->J = ws + 3 * nb;
    ka->Jphi = ws + 6 * nb;
    kb->Jphi = ws + 9 * nb;
}
#define PK_WS(m) dyn__pk_ws(m)

double dyn__joint_coord(const dyn_model *m, size_t ji, const double *q, const double *v,
                        double *rate, double *ws)
{
    const dyn__joint *j = &m->joints[ji];
    dyn__pk ka, kb;
    pk_init(m, ws, &ka, &kb);
    dyn__point_kin(m, j->pa, q, v, 0, &ka);
    dyn__point_kin(m, j->pb, q, v, 0, &kb);
    return joint_coord_grad(m, j, &ka, &kb, 0, NULL, rate, NULL);
}

void dyn__constraints(const dyn_model *m, size_t nq, const double *q, const double *v,
                      double t, int ked, double *Phi, double *Phiq, size_t ld, double *Phit,
                      double *gacc, double *ws)
{
    dyn__pk ka, kb;
    pk_init(m, ws, &ka, &kb);
    double *G = ws + PK_WS(m);
    const size_t nc = dyn__nc(m);
    if (Phiq)
        for (size_t c = 0; c < nq; c++) memset(Phiq + c * ld, 0, nc * sizeof *Phiq);
    for (size_t ji = 0; ji < m->njoints; ji++) {
        const dyn__joint *j = &m->joints[ji];
        const size_t ba = m->points[j->pa].body, bb = m->points[j->pb].body;
        dyn__point_kin(m, j->pa, q, v, ked, &ka);
        dyn__point_kin(m, j->pb, q, v, ked, &kb);
        size_t r = j->row;
        const int dim = m->dim;
        if (dim == 3) dyn__joint3_rows(m, j, &ka, &kb, Phi, Phiq, ld, Phit, gacc);
        if (dim == 2 && j->type != DYN_PRISMATIC) {
            for (int a = 0; a < dim; a++, r++) {
                if (Phi) Phi[r] = ka.r[a] - kb.r[a];
                if (Phit) Phit[r] = 0.0;
                if (gacc) gacc[r] = -(ka.zeta[a] - kb.zeta[a]);
                if (Phiq) {
                    dyn__add_block(m, ba, ka.J + a, (size_t)dim, 1.0, Phiq + r, ld);
                    dyn__add_block(m, bb, kb.J + a, (size_t)dim, -1.0, Phiq + r, ld);
                }
            }
        }
        if (dim == 2 && (j->type == DYN_FIXED || j->type == DYN_PRISMATIC)) {
            /* relative angle */
            if (Phi) Phi[r] = kb.phi - ka.phi - j->phi0;
            if (Phit) Phit[r] = 0.0;
            if (gacc) gacc[r] = 0.0;
            if (Phiq) {
                dyn__add_block(m, bb, kb.Jphi, 1, 1.0, Phiq + r, ld);
                dyn__add_block(m, ba, ka.Jphi, 1, -1.0, Phiq + r, ld);
            }
            r++;
        }
        if (dim == 2 && j->type == DYN_PRISMATIC) {
            /* d . n = 0, n = Om u */
            const double c = cos(ka.phi), sn = sin(ka.phi);
            const double u[2] = {c * j->axis[0] - sn * j->axis[1],
                                 sn * j->axis[0] + c * j->axis[1]};
            const double n[2] = {-u[1], u[0]}, On[2] = {-n[1], n[0]};
            const double d[2] = {kb.r[0] - ka.r[0], kb.r[1] - ka.r[1]};
            const double dd[2] = {kb.rd[0] - ka.rd[0], kb.rd[1] - ka.rd[1]};
            const double w = ka.phid;
            if (Phi) Phi[r] = d[0] * n[0] + d[1] * n[1];
            if (Phit) Phit[r] = 0.0;
            if (gacc)
                gacc[r] = -(n[0] * (kb.zeta[0] - ka.zeta[0]) + n[1] * (kb.zeta[1] - ka.zeta[1]) +
                            2 * w * (dd[0] * On[0] + dd[1] * On[1]) -
                            w * w * (d[0] * n[0] + d[1] * n[1]));
            if (Phiq) {
                dyn__add_block(m, bb, kb.J, 2, n[0], Phiq + r, ld);
                dyn__add_block(m, bb, kb.J + 1, 2, n[1], Phiq + r, ld);
                dyn__add_block(m, ba, ka.J, 2, -n[0], Phiq + r, ld);
                dyn__add_block(m, ba, ka.J + 1, 2, -n[1], Phiq + r, ld);
                dyn__add_block(m, ba, ka.Jphi, 1, d[0] * On[0] + d[1] * On[1], Phiq + r, ld);
            }
            r++;
        }
        if (dyn__has_mrow(j)) {
            /* joint coordinate = f(t), on the same (KED: undeformed) points */
            double rate, bias, f[3];
            double s = joint_coord_grad(m, j, &ka, &kb, nq, G, &rate, &bias);
            dyn__motion_eval(j, t, f);
            if (Phi) Phi[j->mrow] = s - f[0];
            if (Phit) Phit[j->mrow] = -f[1];
            if (gacc) gacc[j->mrow] = -bias + f[2];
            if (Phiq)
                for (size_t c = 0; c < nq; c++) Phiq[j->mrow + c * ld] = G[c];
        }
    }
    if (m->dim == 3) {
        /* (p'p - 1) / 2 = 0 per body, after the joints and the motions */
        size_t r = nc - (m->nbodies - 1);
        for (size_t bi = 1; bi < m->nbodies; bi++, r++) {
            const size_t o = m->bodies[bi].off + 3;
            const double *p = q + o, *pd = v ? v + o : NULL;
            if (Phi) Phi[r] = 0.5 * (p[0] * p[0] + p[1] * p[1] + p[2] * p[2] + p[3] * p[3] - 1);
            if (Phit) Phit[r] = 0.0;
            if (gacc)
                gacc[r] = pd ? -(pd[0] * pd[0] + pd[1] * pd[1] + pd[2] * pd[2] + pd[3] * pd[3])
                             : 0.0;
            if (Phiq)
                for (int i = 0; i < 4; i++) Phiq[r + (o + (size_t)i) * ld] = p[i];
        }
    }
}

/* Spatial rigid body, coordinates R, p (Euler parameters), body angular
 * velocity w = 2 L p', first moment s and inertia Jo about the frame origin
 * (body axes).  Virtual work of the inertia forces, with
 * dw/dt = 2 L p'' (L' p' = 0), gives
 *   M_RR = m I, M_Rp = -2 A s~ L, M_pp = 4 L' Jo L,
 *   Q_R = m g - A (w x (w x s)),  Q_p = 2 L' (s x A'g - w x Jo w);
 * M_pp is singular along p, which the normalisation row takes up. */
static void rigid3(const dyn__body *b, const double *q, const double *v, const double *g,
                   double *Mb, size_t ld, double *Qb)
{
    double A[9], L[12], w[3] = {0, 0, 0};
    dyn__ep_rot(q + 3, A);
    dyn__ep_L(q + 3, L);
    for (int i = 0; i < 3; i++)
        for (int c = 0; c < 4; c++) w[i] += 2 * L[i + 3 * c] * v[3 + c];
    if (Mb) {
#define MB(i, j) Mb[(i) + ld * (j)]
        for (int i = 0; i < 3; i++) MB(i, i) = b->m;
        double JL[12];
        for (int c = 0; c < 4; c++) {
            const double *l = L + 3 * c;
            double sl[3], Asl[3];
            dyn__cross(b->s, l, sl);
            dyn__mat3v(A, sl, Asl);
            for (int i = 0; i < 3; i++) MB(i, 3 + c) = MB(3 + c, i) = -2 * Asl[i];
            dyn__mat3v(b->Jo, l, JL + 3 * c);
        }
        for (int c = 0; c < 4; c++)
            for (int r = 0; r < 4; r++) MB(3 + r, 3 + c) = 4 * dyn__dot3(L + 3 * r, JL + 3 * c);
#undef MB
    }
    double ws[3], wws[3], Aw[3], Jw[3], wJw[3], Atg[3], sg[3], mom[3];
    dyn__cross(w, b->s, ws);
    dyn__cross(w, ws, wws);
    dyn__mat3v(A, wws, Aw);
    dyn__mat3v(b->Jo, w, Jw);
    dyn__cross(w, Jw, wJw);
    dyn__mat3tv(A, g, Atg);
    dyn__cross(b->s, Atg, sg);
    for (int i = 0; i < 3; i++) {
        Qb[i] = b->m * g[i] - Aw[i];
        mom[i] = sg[i] - wJw[i];
    }
    for (int c = 0; c < 4; c++) Qb[3 + c] = 2 * dyn__dot3(L + 3 * c, mom);
}

void dyn__assemble(const dyn_model *m, size_t nq, const double *q, const double *v,
                   double t, double *M, size_t ld, double *Q, double *Kt, double *Ct,
                   double *ws)
{
    if (M)
        for (size_t c = 0; c < nq; c++) memset(M + c * ld, 0, nq * sizeof *M);
    memset(Q, 0, nq * sizeof *Q);
    if (Kt)
        for (size_t c = 0; c < nq * nq; c++) Kt[c] = Ct[c] = 0.0;
    const double *g = m->gravity;
    for (size_t bi = 1; bi < m->nbodies; bi++) {
        const dyn__body *b = &m->bodies[bi];
        if (m->dim == 3 && b->kind == DYN__FLEX) {
            const size_t o = b->off;
            dyn__flex3_eq(b, q + o, v + o, g, M ? M + o + ld * o : NULL, ld, Q + o,
                          Kt ? Kt + o + nq * o : NULL, Kt ? Ct + o + nq * o : NULL, nq, ws);
            continue;
        }
        if (m->dim == 3) {
            rigid3(b, q + b->off, v + b->off, g, M ? M + b->off + ld * b->off : NULL, ld,
                   Q + b->off);
            continue;
        }
        const size_t o = b->off, nf = b->nf;
        const double *qf = q + o + 3, *vf = v + o + 3;
        const double th = q[o + 2], td = v[o + 2];
        double A[4];
        rot(th, A);
        /* c = s + C q_f, Cv = C q_f', y = g + Ss q_f, Jt, h */
        double c[2] = {b->s[0], b->s[1]}, Cv[2] = {0, 0};
        double Jt = b->J0, ydot = 0.0;
        double *y = ws;   /* nf */
        for (size_t j = 0; j < nf; j++) {
            c[0] += b->C[2 * j] * qf[j];
            c[1] += b->C[2 * j + 1] * qf[j];
            Cv[0] += b->C[2 * j] * vf[j];
            Cv[1] += b->C[2 * j + 1] * vf[j];
            double yj = b->g[j];
            for (size_t i = 0; i < nf; i++) yj += b->Ss[j + nf * i] * qf[i];
            y[j] = yj;
            Jt += (b->g[j] + yj) * qf[j];   /* J0 + 2 g'q + q'Ss q */
            ydot += yj * vf[j];
        }
        const double Ac[2] = {A[0] * c[0] + A[2] * c[1], A[1] * c[0] + A[3] * c[1]};
        const double AOc[2] = {-Ac[1], Ac[0]};
        const double ACv[2] = {A[0] * Cv[0] + A[2] * Cv[1], A[1] * Cv[0] + A[3] * Cv[1]};
        if (M) {
            double *Mb = M + o + ld * o;
#define MB(i, j) Mb[(i) + ld * (j)]
            MB(0, 0) = MB(1, 1) = b->m;
            MB(0, 2) = MB(2, 0) = AOc[0];
            MB(1, 2) = MB(2, 1) = AOc[1];
            MB(2, 2) = Jt;
            for (size_t j = 0; j < nf; j++) {
                double a0 = A[0] * b->C[2 * j] + A[2] * b->C[2 * j + 1];
                double a1 = A[1] * b->C[2 * j] + A[3] * b->C[2 * j + 1];
                MB(0, 3 + j) = MB(3 + j, 0) = a0;
                MB(1, 3 + j) = MB(3 + j, 1) = a1;
                double h = b->crz[j];
                for (size_t i = 0; i < nf; i++) h += qf[i] * b->Gt[i + nf * j];
                MB(2, 3 + j) = MB(3 + j, 2) = h;
                for (size_t i = 0; i < nf; i++) MB(3 + i, 3 + j) = b->Mf[i + nf * j];
            }
#undef MB
        }
        double *Qb = Q + o;
        /* -qv + gravity */
        Qb[0] = td * td * Ac[0] + 2 * td * ACv[1] + b->m * g[0];
        Qb[1] = td * td * Ac[1] - 2 * td * ACv[0] + b->m * g[1];
        Qb[2] = -2 * td * ydot + g[0] * AOc[0] + g[1] * AOc[1];
        const double Atg[2] = {A[0] * g[0] + A[1] * g[1], A[2] * g[0] + A[3] * g[1]};
        for (size_t j = 0; j < nf; j++) {
            double gv = 0.0, kq = 0.0, dv = 0.0;
            for (size_t i = 0; i < nf; i++) {
                gv += b->Gt[j + nf * i] * vf[i];
                kq += b->Kf[j + nf * i] * qf[i];
                dv += b->Df[j + nf * i] * vf[i];
            }
            Qb[3 + j] = td * td * y[j] + 2 * td * gv + b->C[2 * j] * Atg[0] +
                        b->C[2 * j + 1] * Atg[1] - kq - dv;
        }
        if (Kt)
            for (size_t j = 0; j < nf; j++)
                for (size_t i = 0; i < nf; i++) {
                    const size_t at = (o + 3 + i) + nq * (o + 3 + j);
                    Kt[at] = b->Kf[i + nf * j] - td * td * b->Ss[i + nf * j];
                    Ct[at] = b->Df[i + nf * j] - 2 * td * b->Gt[i + nf * j];
                }
    }

    /* Joint drivers: Q += tau G, tangent from the symbolic derivatives. */
    dyn__pk ka, kb;
    pk_init(m, ws, &ka, &kb);
    double *G = ws + PK_WS(m);
    for (size_t ji = 0; ji < m->njoints; ji++) {
        const dyn__joint *j = &m->joints[ji];
        if (!j->force && !j->flex) continue;
        dyn__point_kin(m, j->pa, q, v, 0, &ka);
        dyn__point_kin(m, j->pb, q, v, 0, &kb);
        double rate, tq, tv;
        double s = joint_coord_grad(m, j, &ka, &kb, nq, G, &rate, NULL);
        const double tau = dyn__joint_drive(j, t, s, rate, &tq, &tv);
        for (size_t i = 0; i < nq; i++) Q[i] += tau * G[i];
        if (Kt) {
            for (size_t c2 = 0; c2 < nq; c2++)
                for (size_t r = 0; r < nq; r++) {
                    Kt[r + nq * c2] -= tq * G[r] * G[c2];
                    Ct[r + nq * c2] -= tv * G[r] * G[c2];
                }
        }
    }
    /* Joint couplings: V = k e^2 / 2, e = r q_a - q_b, Q = -k e grad e. */
    double *G2 = G + nq;
    for (size_t ci = 0; ci < m->ncouplings; ci++) {
        const dyn__coupling *cp = &m->couplings[ci];
        double ra, rb;
        const dyn__joint *ja = &m->joints[cp->ja], *jb = &m->joints[cp->jb];
        dyn__point_kin(m, ja->pa, q, v, 0, &ka);
        dyn__point_kin(m, ja->pb, q, v, 0, &kb);
        const double sa = joint_coord_grad(m, ja, &ka, &kb, nq, G2, &ra, NULL);
        dyn__point_kin(m, jb->pa, q, v, 0, &ka);
        dyn__point_kin(m, jb->pb, q, v, 0, &kb);
        const double sb = joint_coord_grad(m, jb, &ka, &kb, nq, G, &rb, NULL);
        for (size_t i = 0; i < nq; i++) G[i] = cp->ratio * G2[i] - G[i];   /* grad e */
        const double f = cp->k * (cp->ratio * sa - sb) + cp->c * (cp->ratio * ra - rb);
        for (size_t i = 0; i < nq; i++) Q[i] -= f * G[i];
        if (Kt)
            for (size_t c2 = 0; c2 < nq; c2++)
                for (size_t r = 0; r < nq; r++) {
                    Kt[r + nq * c2] += cp->k * G[r] * G[c2];
                    Ct[r + nq * c2] += cp->c * G[r] * G[c2];
                }
    }
    /* Point forces: Q += J' F. */
    for (size_t fi = 0; fi < m->npforces; fi++) {
        const dyn__pforce *f = &m->pforces[fi];
        const size_t body = m->points[f->point].body;
        if (m->bodies[body].kind == DYN__GROUND) continue;
        dyn__point_kin(m, f->point, q, v, 0, &ka);
        const double F[2] = {dyn__expr_eval(f->fx.f, t, 0, 0), dyn__expr_eval(f->fy.f, t, 0, 0)};
        dyn__add_block(m, body, ka.J, (size_t)m->dim, F[0], Q, 1);
        dyn__add_block(m, body, ka.J + 1, (size_t)m->dim, F[1], Q, 1);
        if (f->fz.f)
            dyn__add_block(m, body, ka.J + 2, 3, dyn__expr_eval(f->fz.f, t, 0, 0), Q, 1);
    }
    /* Springs and dampers: tension f = k (L - L0) + c L'. */
    for (size_t si = 0; si < m->nsprings; si++) {
        const dyn__spring *sp = &m->springs[si];
        const size_t ba = m->points[sp->pa].body, bb = m->points[sp->pb].body;
        dyn__point_kin(m, sp->pa, q, v, 0, &ka);
        dyn__point_kin(m, sp->pb, q, v, 0, &kb);
        const size_t dim = (size_t)m->dim;
        double d[3] = {0, 0, 0}, L = 0.0, Ld = 0.0;
        for (size_t a = 0; a < dim; a++) {
            d[a] = kb.r[a] - ka.r[a];
            L += d[a] * d[a];
        }
        L = sqrt(L);
        if (!(L > 0)) continue;
        for (size_t a = 0; a < dim; a++) Ld += d[a] / L * (kb.rd[a] - ka.rd[a]);
        const double f = sp->k * (L - sp->L0) + sp->c * Ld;
        memset(G, 0, nq * sizeof *G);
        for (size_t a = 0; a < dim; a++) {
            dyn__add_block(m, bb, kb.J + a, dim, d[a] / L, G, 1);
            dyn__add_block(m, ba, ka.J + a, dim, -d[a] / L, G, 1);
        }
        for (size_t i = 0; i < nq; i++) Q[i] -= f * G[i];
        if (Kt)
            for (size_t c2 = 0; c2 < nq; c2++)
                for (size_t r = 0; r < nq; r++) {
                    Kt[r + nq * c2] += sp->k * G[r] * G[c2];
                    Ct[r + nq * c2] += sp->c * G[r] * G[c2];
                }
    }
}

void dyn__describe_row(const dyn_model *m, size_t row, char *buf, size_t size)
{
    const size_t nc = dyn__nc(m), nb = m->nbodies - 1;
    if (m->dim == 3 && row >= nc - nb && row < nc) {
        snprintf(buf, size, "the Euler-parameter normalisation of body '%s'",
                 m->bodies[row - (nc - nb) + 1].name);
        return;
    }
    for (size_t ji = 0; ji < m->njoints; ji++) {
        const dyn__joint *j = &m->joints[ji];
        if (row >= j->row && row < j->row + j->nrow) {
            snprintf(buf, size, "joint '%s' (constraint %zu of %zu)", j->name,
                     row - j->row + 1, j->nrow);
            return;
        }
        if (dyn__has_mrow(j) && row == j->mrow) {
            snprintf(buf, size, "the prescribed motion of joint '%s'", j->name);
            return;
        }
    }
    snprintf(buf, size, "constraint row %zu", row);
}

void dyn__describe_coord(const dyn_model *m, size_t i, char *buf, size_t size)
{
    static const char *frame2[3] = {"x", "y", "angle"};
    static const char *frame3[7] = {"x", "y", "z", "e0", "e1", "e2", "e3"};
    const size_t nfr = dyn__nframe(m);
    for (size_t bi = 1; bi < m->nbodies; bi++) {
        const dyn__body *b = &m->bodies[bi];
        if (i >= b->off && i < b->off + nfr + b->nf) {
            size_t k = i - b->off;
            if (k < nfr)
                snprintf(buf, size, "body '%s' (frame %s)", b->name,
                         m->dim == 3 ? frame3[k] : frame2[k]);
            else
                snprintf(buf, size, "body '%s' (elastic coordinate %zu)", b->name,
                         k - nfr + 1);
            return;
        }
    }
    snprintf(buf, size, "coordinate %zu", i);
}
