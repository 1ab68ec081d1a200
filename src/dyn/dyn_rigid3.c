/* Spatial rigid bodies (dim 3): point kinematics, the mass block and force
 * vector over R and the Euler parameters p, the energies.
 *
 * A point at x (body frame) is at r = R + A x, with global angular
 * velocity w = 2 G p' and body angular velocity 2 L p' (dyn_frame.c). */
#include <math.h>
#include <string.h>

#include "dyn_impl.h"

/* Spatial rigid point: r = R + A x, w = 2 G p', J = [I, -2 (A x)~ G],
 * Jphi = [0, 2 G], zeta = w x (w x A x) (G' p' = 0 makes dw/dt = 2 G p''). */
void dyn__rigid3_point_kin(const dyn__point *p, const dyn__body *b, const double *q,
                           const double *v, dyn__pk *k)
{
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

/* Spatial rigid body, coordinates R, p (Euler parameters), body angular
 * velocity w = 2 L p', first moment s and inertia Jo about the frame origin
 * (body axes).  Virtual work of the inertia forces, with
 * dw/dt = 2 L p'' (L' p' = 0), gives
 *   M_RR = m I, M_Rp = -2 A s~ L, M_pp = 4 L' Jo L,
 *   Q_R = m g - A (w x (w x s)),  Q_p = 2 L' (s x A'g - w x Jo w);
 * M_pp is singular along p, which the normalisation row takes up. */
void dyn__rigid3_eq(const dyn__body *b, const double *q, const double *v, const double g[3],
                    double *Mb, size_t ld, double *Qb)
{
    double A[9], L[12], w[3] = {0, 0, 0};
    dyn__ep_rot(q + 3, A);
    dyn__ep_L(q + 3, L);
    for (int i = 0; i < 3; i++)
        for (int c = 0; c < 4; c++) w[i] += 2 * L[i + 3 * c] * v[3 + c];
    if (Mb) dyn__frame_mass3(b->m, b->s, b->Jo, A, L, Mb, ld);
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

/* T = 1/2 (m R'.R' + 2 R'. A (w x s) + w' Jo w), w = 2 L p' */
void dyn__rigid3_energy(const dyn__body *b, const double *q, const double *v,
                        const double g[3], dyn_energy *e)
{
    double A[9], L[12], w[3] = {0, 0, 0}, ws[3], As[3], Jw = 0.0;
    dyn__ep_rot(q + 3, A);
    dyn__ep_L(q + 3, L);
    for (int i = 0; i < 3; i++)
        for (int c = 0; c < 4; c++) w[i] += 2 * L[i + 3 * c] * v[3 + c];
    dyn__cross(w, b->s, ws);
    double T = 0.0;
    for (int i = 0; i < 3; i++) {
        double Aws = 0.0;
        As[i] = 0.0;
        for (int k = 0; k < 3; k++) {
            Aws += A[i + 3 * k] * ws[k];
            As[i] += A[i + 3 * k] * b->s[k];
            Jw += w[i] * b->Jo[i + 3 * k] * w[k];
        }
        T += b->m * v[i] * v[i] + 2 * v[i] * Aws;
        e->gravity -= g[i] * (b->m * q[i] + As[i]);
    }
    e->kinetic += 0.5 * (T + Jw);
}

/* P = m R' + A (w x s), H about the origin = R x P + A s x R' + A Jo w
 * (w in the body frame, Jo about the frame origin). */
void dyn__rigid3_momentum(const dyn__body *b, const double *q, const double *v, double P[3],
                          double H[3])
{
    double A[9], L[12], w[3] = {0, 0, 0}, ws[3], Jw[3], Aws[3], AJw[3], As[3], RP[3], sR[3];
    dyn__ep_rot(q + 3, A);
    dyn__ep_L(q + 3, L);
    for (int i = 0; i < 3; i++)
        for (int c = 0; c < 4; c++) w[i] += 2 * L[i + 3 * c] * v[3 + c];
    dyn__cross(w, b->s, ws);
    dyn__mat3v(b->Jo, w, Jw);
    dyn__mat3v(A, ws, Aws);
    dyn__mat3v(A, Jw, AJw);
    dyn__mat3v(A, b->s, As);
    for (int i = 0; i < 3; i++) P[i] = b->m * v[i] + Aws[i];
    dyn__cross(q, P, RP);
    dyn__cross(As, v, sR);
    for (int i = 0; i < 3; i++) H[i] = RP[i] + sR[i] + AJw[i];
}
