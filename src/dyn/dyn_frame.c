/* Frame kinematics, the leaf of src/dyn: Euler parameters, the frame
 * coordinates of a pose, the sizes of the coordinate blocks and the scatter
 * of a body block into a global row.  Uses no other file of src/dyn.
 *
 * Euler parameters p = (e0, e1, e2, e3), |p| = 1 (docs/dyn-spatial.md):
 * with G, L (3 x 4) the rotation is A = G L', the global angular velocity
 * w = 2 G p' and the body one 2 L p'. */
#include <math.h>
#include <string.h>

#include "dyn_impl.h"
#include "flexcms/dense.h"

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

void dyn__ep_mul(const double a[4], const double b[4], double c[4])
{
    const double r[4] = {
        a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
        a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
        a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
        a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]};
    memcpy(c, r, sizeof r);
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

void dyn__frame_mass3(double mass, const double c[3], const double J[9], const double A[9],
                      const double L[12], double *Mb, size_t ld)
{
#define MB(i, j) Mb[(i) + ld * (j)]
    for (int i = 0; i < 3; i++) MB(i, i) = mass;
    double JL[12];
    for (int k = 0; k < 4; k++) {
        const double *l = L + 3 * k;
        double cl[3], Acl[3];
        dyn__cross(c, l, cl);
        dyn__mat3v(A, cl, Acl);
        for (int i = 0; i < 3; i++) MB(i, 3 + k) = MB(3 + k, i) = -2 * Acl[i];
        dyn__mat3v(J, l, JL + 3 * k);
    }
    for (int k = 0; k < 4; k++)
        for (int r = 0; r < 4; r++) MB(3 + r, 3 + k) = 4 * dyn__dot3(L + 3 * r, JL + 3 * k);
#undef MB
}

void dyn__pose_coords(const dyn__body *b, double q[7])
{
    const double *e = b->pose0.quat;
    const double n = sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2] + e[3] * e[3]);
    for (int i = 0; i < 3; i++) q[i] = b->pose0.pos[i];
    for (int i = 0; i < 4; i++) q[3 + i] = n > 0 ? e[i] / n : (i == 0);
}

size_t dyn__nq(const dyn_model *m)
{
    size_t n = 0;
    for (size_t i = 1; i < m->nbodies; i++) n += dyn__nframe(m) + m->bodies[i].nf;
    return n;
}

size_t dyn__nfmax(const dyn_model *m)
{
    size_t n = 0;
    for (size_t i = 0; i < m->nbodies; i++)
        if (m->bodies[i].nf > n) n = m->bodies[i].nf;
    return n;
}

size_t dyn__pk_ws(const dyn_model *m)
{
    /* spatial flexible bodies use 21 nf of it in dyn__assemble */
    return 12 * (dyn__nframe(m) + dyn__nfmax(m)) + (m->dim == 3 ? 9 * dyn__nfmax(m) : 0);
}

void dyn__pk_init(const dyn_model *m, double *ws, dyn__pk *ka, dyn__pk *kb)
{
    const size_t nb = dyn__nframe(m) + dyn__nfmax(m);
    ka->J = ws;
    kb->J = ws + 3 * nb;
    ka->Jphi = ws + 6 * nb;
    kb->Jphi = ws + 9 * nb;
}

void dyn__add_block(const dyn_model *m, size_t body, const double *blk, size_t stride,
                    double s, double *row, size_t rstride)
{
    const dyn__body *b = &m->bodies[body];
    if (b->kind == DYN__GROUND) return;
    for (size_t j = 0; j < dyn__nframe(m) + b->nf; j++)
        row[(b->off + j) * rstride] += s * blk[j * stride];
}

void dyn__congruence(size_t n, size_t nf, const double *A, const double *B, double *tmp,
                     double *out)
{
    fx_dense_gemm(0, 0, n, nf, n, 1.0, A, n, B, n, 0.0, tmp, n);
    fx_dense_gemm(1, 0, nf, nf, n, 1.0, B, n, tmp, n, 0.0, out, nf);
}
