/* Planar bodies, rigid and flexible (a rigid body is one without elastic
 * coordinates): point kinematics, the mass block and force vector of the
 * floating frame, the energies and the inertia invariants over q_f.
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
 * seed 000).  These are the Lagrange equations of T = 1/2 v' M(q) v.
 * Geometric stiffening (b->Kw, the stress of the centrifugal load per unit
 * theta'^2) enters as the foreshortening of the polar moment, Jt - q' Kw q,
 * so that T keeps its form: qv_t gains -2 theta' q' Kw q_f' and qv_f
 * +theta'^2 Kw q_f, the centrifugal stiffness of Kane, Ryan and Banerjee
 * (docs/theory.md section 5). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "dyn_impl.h"
#include "flexcms/dense.h"

static void rot(double th, double A[4])
{
    const double c = cos(th), s = sin(th);
    A[0] = c; A[1] = s; A[2] = -s; A[3] = c;   /* column-major */
}

void dyn__body2_point_kin(const dyn__point *p, const dyn__body *b, const double *q,
                          const double *v, int rigid, dyn__pk *k)
{
    const size_t nf = rigid ? 0 : (p->E ? b->nf : 0), nb = 3 + b->nf;
    const double *qb = q + b->off, *vb = v ? v + b->off : NULL;
    double A[4];
    rot(qb[2], A);
    double pl[2] = {p->x[0], p->x[1]}, el[2] = {0, 0};   /* p and Phi q_f' (local) */
    double phi = qb[2], phid = vb ? vb[2] : 0.0, vhv[2] = {0, 0};
    for (size_t j = 0; j < nf; j++) {
        /* the foreshortening: E - H q in the Jacobian, -q'Hq/2 in p */
        double hq[2] = {0, 0}, hv[2] = {0, 0};
        for (int a = 0; a < 2; a++)
            for (size_t i = 0; p->H[a] && i < nf; i++) {
                hq[a] += p->H[a][j + nf * i] * qb[3 + i];
                if (vb) hv[a] += p->H[a][j + nf * i] * vb[3 + i];
            }
        pl[0] += (p->E[2 * j] - 0.5 * hq[0]) * qb[3 + j];
        pl[1] += (p->E[2 * j + 1] - 0.5 * hq[1]) * qb[3 + j];
        phi += p->e[j] * qb[3 + j];
        if (vb) {
            el[0] += (p->E[2 * j] - hq[0]) * vb[3 + j];
            el[1] += (p->E[2 * j + 1] - hq[1]) * vb[3 + j];
            phid += p->e[j] * vb[3 + j];
            vhv[0] += hv[0] * vb[3 + j];
            vhv[1] += hv[1] * vb[3 + j];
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
        k->zeta[0] = -td * td * Ap[0] - 2 * td * Ae[1] - (A[0] * vhv[0] + A[2] * vhv[1]);
        k->zeta[1] = -td * td * Ap[1] + 2 * td * Ae[0] - (A[1] * vhv[0] + A[3] * vhv[1]);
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
            double ej[2] = {p->E[2 * j], p->E[2 * j + 1]};
            for (int a = 0; a < 2; a++)
                for (size_t i = 0; p->H[a] && i < nf; i++)
                    ej[a] -= p->H[a][j + nf * i] * qb[3 + i];
            k->J[2 * (3 + j)] = A[0] * ej[0] + A[2] * ej[1];
            k->J[2 * (3 + j) + 1] = A[1] * ej[0] + A[3] * ej[1];
        }
    }
    if (k->Jphi) {
        memset(k->Jphi, 0, nb * sizeof *k->Jphi);
        k->Jphi[2] = 1.0;
        for (size_t j = 0; j < nf; j++) k->Jphi[3 + j] = p->e[j];
    }
}

void dyn__body2_eq(const dyn__body *b, const double *q, const double *v, const double g[3],
                   double *Mb, size_t ld, double *Qb, double *Kt, double *Ct, size_t ldk,
                   double *ws)
{
    const size_t nf = b->nf;
    const double *qf = q + 3, *vf = v + 3;
    const double th = q[2], td = v[2];
    double A[4];
    rot(th, A);
    /* c = s + C q_f, Cv = C q_f', y = g + Ss q_f, Jt, h */
    double c[2] = {b->s[0], b->s[1]}, Cv[2] = {0, 0};
    double Jt = b->J0, ydot = 0.0;
    double *y = ws, *kw = ws + nf;   /* nf each: y, Kw q_f */
    if (b->Kw)
        for (size_t j = 0; j < nf; j++) {
            double s = 0.0;
            for (size_t i = 0; i < nf; i++) s += b->Kw[j + nf * i] * qf[i];
            kw[j] = s;
            Jt -= s * qf[j];
            ydot -= s * vf[j];
        }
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
    if (Mb) {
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
        Qb[3 + j] = td * td * (y[j] - (b->Kw ? kw[j] : 0.0)) + 2 * td * gv +
                    b->C[2 * j] * Atg[0] + b->C[2 * j + 1] * Atg[1] - kq - dv;
    }
    if (Kt)
        for (size_t j = 0; j < nf; j++)
            for (size_t i = 0; i < nf; i++) {
                const size_t at = (3 + i) + ldk * (3 + j);
                Kt[at] = b->Kf[i + nf * j] -
                         td * td * (b->Ss[i + nf * j] - (b->Kw ? b->Kw[i + nf * j] : 0.0));
                Ct[at] = b->Df[i + nf * j] - 2 * td * b->Gt[i + nf * j];
            }
}

/* The deformed body's first moment A c (global axes) and its polar moment
 * Jt about the frame origin at q. */
static void deformed_moments(const dyn__body *b, const double *q, double Ac[2], double *Jt)
{
    const size_t nf = b->nf;
    const double c0 = cos(q[2]), s0 = sin(q[2]);
    double c[2] = {b->s[0], b->s[1]};
    *Jt = b->J0;
    for (size_t j = 0; j < nf; j++) {
        c[0] += b->C[2 * j] * q[3 + j];
        c[1] += b->C[2 * j + 1] * q[3 + j];
        double y = b->g[j];
        for (size_t i = 0; i < nf; i++)
            y += (b->Ss[j + nf * i] - (b->Kw ? b->Kw[j + nf * i] : 0.0)) * q[3 + i];
        *Jt += (b->g[j] + y) * q[3 + j];
    }
    Ac[0] = c0 * c[0] - s0 * c[1];
    Ac[1] = s0 * c[0] + c0 * c[1];
}

void dyn__body2_energy(const dyn__body *b, const double *q, const double *v,
                       const double g[3], dyn_energy *e)
{
    const size_t nf = b->nf;
    const double c0 = cos(q[2]), s0 = sin(q[2]);
    double Ac[2], Jt;
    deformed_moments(b, q, Ac, &Jt);
    const double AOc[2] = {-Ac[1], Ac[0]};
    double T = b->m * (v[0] * v[0] + v[1] * v[1]) + Jt * v[2] * v[2] +
               2 * v[2] * (AOc[0] * v[0] + AOc[1] * v[1]);
    for (size_t j = 0; j < nf; j++) {
        double a0 = c0 * b->C[2 * j] - s0 * b->C[2 * j + 1];
        double a1 = s0 * b->C[2 * j] + c0 * b->C[2 * j + 1];
        double h = b->crz[j];
        for (size_t i = 0; i < nf; i++) h += q[3 + i] * b->Gt[i + nf * j];
        T += 2 * v[3 + j] * (a0 * v[0] + a1 * v[1] + h * v[2]);
        double mv = 0.0, kq = 0.0;
        for (size_t i = 0; i < nf; i++) {
            mv += b->Mf[j + nf * i] * v[3 + i];
            kq += b->Kf[j + nf * i] * q[3 + i];
        }
        T += v[3 + j] * mv;
        e->strain += 0.5 * q[3 + j] * kq;
    }
    e->kinetic += 0.5 * T;
    e->gravity -= g[0] * (b->m * q[0] + Ac[0]) + g[1] * (b->m * q[1] + Ac[1]);
}

/* P and H as dT/dv along the translations and the rotation about the
 * origin: with T as in dyn__body2_energy, P = (dT/dv_x, dT/dv_y) and H_z =
 * x P_y - y P_x + dT/dtheta' (R = (x, y) the frame origin). */
void dyn__body2_momentum(const dyn__body *b, const double *q, const double *v, double P[3],
                         double H[3])
{
    const size_t nf = b->nf;
    const double c0 = cos(q[2]), s0 = sin(q[2]);
    double Ac[2], Jt;
    deformed_moments(b, q, Ac, &Jt);
    double px = b->m * v[0] - v[2] * Ac[1], py = b->m * v[1] + v[2] * Ac[0];
    double hz = Jt * v[2] - Ac[1] * v[0] + Ac[0] * v[1];
    for (size_t j = 0; j < nf; j++) {
        double h = b->crz[j];
        for (size_t i = 0; i < nf; i++) h += q[3 + i] * b->Gt[i + nf * j];
        px += v[3 + j] * (c0 * b->C[2 * j] - s0 * b->C[2 * j + 1]);
        py += v[3 + j] * (s0 * b->C[2 * j] + c0 * b->C[2 * j + 1]);
        hz += v[3 + j] * h;
    }
    P[0] = px;
    P[1] = py;
    P[2] = 0.0;
    H[0] = H[1] = 0.0;
    H[2] = q[0] * py - q[1] * px + hz;
}

fx_code dyn__body2_setup(dyn__body *b, fx_ctx *ctx)
{
    const red_body *rb = b->rb;
    const size_t n = rb->n, nf = b->nf;
    double *S1 = NULL, *tmp = NULL;
    b->C = fx_calloc(ctx, 2 * nf + 1, sizeof *b->C);
    b->g = fx_calloc(ctx, nf + 1, sizeof *b->g);
    b->crz = fx_calloc(ctx, nf + 1, sizeof *b->crz);
    b->Ss = fx_calloc(ctx, nf * nf + 1, sizeof *b->Ss);
    b->Gt = fx_calloc(ctx, nf * nf + 1, sizeof *b->Gt);
    if (rb->have_field_mass) {
        S1 = fx_malloc(ctx, n * n, sizeof *S1);
        tmp = fx_malloc(ctx, n * nf + 1, sizeof *tmp);
    }
    if (fx_ctx_code(ctx)) goto done;
    b->m = rb->mass;
    b->s[0] = rb->first_moment[0];
    b->s[1] = rb->first_moment[1];
    b->J0 = rb->inertia[8];
    for (int a = 0; a < 2; a++)
        for (size_t j = 0; j < nf; j++) {
            double sum = 0.0;
            for (size_t i = 0; i < n; i++) sum += rb->Ct[a + 3 * i] * b->B[i + n * j];
            b->C[a + 2 * j] = sum;
        }
    for (size_t j = 0; j < nf && rb->have_field_mass; j++) {
        double sg = 0.0;
        for (size_t i = 0; i < n; i++)
            sg += (rb->sx[(0 + 3 * 0) * n + i] + rb->sx[(1 + 3 * 1) * n + i]) * b->B[i + n * j];
        b->g[j] = sg;
    }
    for (size_t j = 0; j < nf; j++) {
        double sr = 0.0;
        for (size_t i = 0; i < n; i++) sr += rb->Cr[2 + 3 * i] * b->B[i + n * j];
        b->crz[j] = sr;
    }
    if (rb->have_field_mass) {
        const double *Sxx = rb->S, *Syy = rb->S + 4 * n * n;
        const double *Sxy = rb->S + 3 * n * n, *Syx = rb->S + 1 * n * n;
        for (size_t i = 0; i < n * n; i++) S1[i] = Sxx[i] + Syy[i];
        dyn__congruence(n, nf, S1, b->B, tmp, b->Ss);
        for (size_t i = 0; i < n * n; i++) S1[i] = Sxy[i] - Syx[i];
        dyn__congruence(n, nf, S1, b->B, tmp, b->Gt);
    } else {
        /* Without the field mass matrices: Ss = Mf (exact for planar
         * elements whose mass is the translational field mass, as
         * Euler-Bernoulli beams without rotary inertia and plane
         * elements), and the gyroscopic Gt and the centrifugal load g
         * are left out. */
        memcpy(b->Ss, b->Mf, nf * nf * sizeof *b->Ss);
        memset(b->g, 0, nf * sizeof *b->g);
        fx_warn(ctx, "body '%s': the reduced body has no field mass matrices: the "
                "gyroscopic coupling and the centrifugal load on the elastic coordinates "
                "are neglected (the elastic mass stands for q' S q)", b->name);
    }
done:
    free(S1);
    free(tmp);
    return fx_ctx_code(ctx);
}
