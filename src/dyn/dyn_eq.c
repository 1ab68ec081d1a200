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

void dyn__point_kin(const dyn_model *m, size_t pi, const double *q, const double *v,
                    int rigid, dyn__pk *k)
{
    const dyn__point *p = &m->points[pi];
    const dyn__body *b = &m->bodies[p->body];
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
    for (size_t i = 0; i < m->njoints; i++) n += m->joints[i].nrow + (m->joints[i].motion != 0);
    return n;
}

/* Scatter helpers: add s * (row over a body block) into a global row. */
static void add_block(const dyn_model *m, size_t body, const double *blk, size_t stride,
                      double s, double *row, size_t rstride)
{
    const dyn__body *b = &m->bodies[body];
    if (b->kind == DYN__GROUND) return;
    for (size_t j = 0; j < 3 + b->nf; j++) row[(b->off + j) * rstride] += s * blk[j * stride];
}

/* The joint coordinate's gradient over q into G (nq, zeroed here) and its
 * value and rate; k1, k2 are the point kinematics. */
static double joint_coord_grad(const dyn_model *m, const dyn__joint *j, const dyn__pk *ka,
                               const dyn__pk *kb, size_t nq, double *G, double *rate,
                               double *bias)
{
    const size_t ba = m->points[j->pa].body, bb = m->points[j->pb].body;
    if (G) memset(G, 0, nq * sizeof *G);
    if (j->type == DYN_REVOLUTE || j->type == DYN_FIXED) {
        if (G) {
            add_block(m, bb, kb->Jphi, 1, 1.0, G, 1);
            add_block(m, ba, ka->Jphi, 1, -1.0, G, 1);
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
        add_block(m, bb, kb->J, 2, u[0], G, 1);
        add_block(m, bb, kb->J + 1, 2, u[1], G, 1);
        add_block(m, ba, ka->J, 2, -u[0], G, 1);
        add_block(m, ba, ka->J + 1, 2, -u[1], G, 1);
        add_block(m, ba, ka->Jphi, 1, dOu, G, 1);
    }
    const double w = ka->phid;
    if (rate) *rate = dd[0] * u[0] + dd[1] * u[1] + w * dOu;
    if (bias)
        *bias = u[0] * (kb->zeta[0] - ka->zeta[0]) + u[1] * (kb->zeta[1] - ka->zeta[1]) +
                2 * w * (dd[0] * Ou[0] + dd[1] * Ou[1]) - w * w * (d[0] * u[0] + d[1] * u[1]);
    return d[0] * u[0] + d[1] * u[1];
}

/* Workspace layout for point kinematics: two J blocks and two Jphi rows. */
static void pk_init(const dyn_model *m, double *ws, dyn__pk *ka, dyn__pk *kb)
{
    const size_t nb = 3 + dyn__nfmax(m);
    ka->J = ws;
    kb->J = ws + 2 * nb;
    ka->Jphi = ws + 4 * nb;
    kb->Jphi = ws + 5 * nb;
}
#define PK_WS(m) (6 * (3 + dyn__nfmax(m)))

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
        if (j->type == DYN_REVOLUTE || j->type == DYN_FIXED) {
            for (int a = 0; a < 2; a++, r++) {
                if (Phi) Phi[r] = ka.r[a] - kb.r[a];
                if (Phit) Phit[r] = 0.0;
                if (gacc) gacc[r] = -(ka.zeta[a] - kb.zeta[a]);
                if (Phiq) {
                    add_block(m, ba, ka.J + a, 2, 1.0, Phiq + r, ld);
                    add_block(m, bb, kb.J + a, 2, -1.0, Phiq + r, ld);
                }
            }
        }
        if (j->type == DYN_FIXED || j->type == DYN_PRISMATIC) {
            /* relative angle */
            if (Phi) Phi[r] = kb.phi - ka.phi - j->phi0;
            if (Phit) Phit[r] = 0.0;
            if (gacc) gacc[r] = 0.0;
            if (Phiq) {
                add_block(m, bb, kb.Jphi, 1, 1.0, Phiq + r, ld);
                add_block(m, ba, ka.Jphi, 1, -1.0, Phiq + r, ld);
            }
            r++;
        }
        if (j->type == DYN_PRISMATIC) {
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
                add_block(m, bb, kb.J, 2, n[0], Phiq + r, ld);
                add_block(m, bb, kb.J + 1, 2, n[1], Phiq + r, ld);
                add_block(m, ba, ka.J, 2, -n[0], Phiq + r, ld);
                add_block(m, ba, ka.J + 1, 2, -n[1], Phiq + r, ld);
                add_block(m, ba, ka.Jphi, 1, d[0] * On[0] + d[1] * On[1], Phiq + r, ld);
            }
            r++;
        }
        if (j->motion) {
            /* joint coordinate = f(t), on the same (KED: undeformed) points */
            double rate, bias;
            double s = joint_coord_grad(m, j, &ka, &kb, nq, G, &rate, &bias);
            const double f = dyn__expr_eval(j->mexpr.f, t, 0, 0);
            const double ft = dyn__expr_eval(j->mexpr.dt, t, 0, 0);
            const double ftt = dyn__expr_eval(j->mexpr.dtt, t, 0, 0);
            if (Phi) Phi[j->mrow] = s - f;
            if (Phit) Phit[j->mrow] = -ft;
            if (gacc) gacc[j->mrow] = -bias + ftt;
            if (Phiq)
                for (size_t c = 0; c < nq; c++) Phiq[j->mrow + c * ld] = G[c];
        }
    }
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
        if (!j->force) continue;
        dyn__point_kin(m, j->pa, q, v, 0, &ka);
        dyn__point_kin(m, j->pb, q, v, 0, &kb);
        double rate;
        double s = joint_coord_grad(m, j, &ka, &kb, nq, G, &rate, NULL);
        const double tau = dyn__expr_eval(j->fexpr.f, t, s, rate);
        for (size_t i = 0; i < nq; i++) Q[i] += tau * G[i];
        if (Kt) {
            const double tq = dyn__expr_eval(j->fexpr.dq, t, s, rate);
            const double tv = dyn__expr_eval(j->fexpr.dqd, t, s, rate);
            for (size_t c2 = 0; c2 < nq; c2++)
                for (size_t r = 0; r < nq; r++) {
                    Kt[r + nq * c2] -= tq * G[r] * G[c2];
                    Ct[r + nq * c2] -= tv * G[r] * G[c2];
                }
        }
    }
    /* Point forces: Q += J' F. */
    for (size_t fi = 0; fi < m->npforces; fi++) {
        const dyn__pforce *f = &m->pforces[fi];
        const size_t body = m->points[f->point].body;
        if (m->bodies[body].kind == DYN__GROUND) continue;
        dyn__point_kin(m, f->point, q, v, 0, &ka);
        const double F[2] = {dyn__expr_eval(f->fx.f, t, 0, 0), dyn__expr_eval(f->fy.f, t, 0, 0)};
        add_block(m, body, ka.J, 2, F[0], Q, 1);
        add_block(m, body, ka.J + 1, 2, F[1], Q, 1);
    }
    /* Springs and dampers: tension f = k (L - L0) + c L'. */
    for (size_t si = 0; si < m->nsprings; si++) {
        const dyn__spring *sp = &m->springs[si];
        const size_t ba = m->points[sp->pa].body, bb = m->points[sp->pb].body;
        dyn__point_kin(m, sp->pa, q, v, 0, &ka);
        dyn__point_kin(m, sp->pb, q, v, 0, &kb);
        const double d[2] = {kb.r[0] - ka.r[0], kb.r[1] - ka.r[1]};
        const double L = hypot(d[0], d[1]);
        if (!(L > 0)) continue;
        const double n[2] = {d[0] / L, d[1] / L};
        const double Ld = n[0] * (kb.rd[0] - ka.rd[0]) + n[1] * (kb.rd[1] - ka.rd[1]);
        const double f = sp->k * (L - sp->L0) + sp->c * Ld;
        memset(G, 0, nq * sizeof *G);
        add_block(m, bb, kb.J, 2, n[0], G, 1);
        add_block(m, bb, kb.J + 1, 2, n[1], G, 1);
        add_block(m, ba, ka.J, 2, -n[0], G, 1);
        add_block(m, ba, ka.J + 1, 2, -n[1], G, 1);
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
    for (size_t ji = 0; ji < m->njoints; ji++) {
        const dyn__joint *j = &m->joints[ji];
        if (row >= j->row && row < j->row + j->nrow) {
            snprintf(buf, size, "joint '%s' (constraint %zu of %zu)", j->name,
                     row - j->row + 1, j->nrow);
            return;
        }
        if (j->motion && row == j->mrow) {
            snprintf(buf, size, "the prescribed motion of joint '%s'", j->name);
            return;
        }
    }
    snprintf(buf, size, "constraint row %zu", row);
}

void dyn__describe_coord(const dyn_model *m, size_t i, char *buf, size_t size)
{
    static const char *frame[3] = {"x", "y", "angle"};
    for (size_t bi = 1; bi < m->nbodies; bi++) {
        const dyn__body *b = &m->bodies[bi];
        if (i >= b->off && i < b->off + 3 + b->nf) {
            size_t k = i - b->off;
            if (k < 3)
                snprintf(buf, size, "body '%s' (frame %s)", b->name, frame[k]);
            else
                snprintf(buf, size, "body '%s' (elastic coordinate %zu)", b->name, k - 2);
            return;
        }
    }
    snprintf(buf, size, "coordinate %zu", i);
}
