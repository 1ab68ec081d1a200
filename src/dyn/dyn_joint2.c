/* Planar joints (dim 2): revolute, prismatic and fixed, from the point
 * kinematics of dyn_point.c.  Rows, each Phi = 0 with its Jacobian, Phi_t
 * and the acceleration right-hand side g (Phiq qdd = g):
 *
 *   revolute    r_a - r_b (2 rows)                       angle phi_b - phi_a
 *   fixed       r_a - r_b, phi_b - phi_a - phi0 (3 rows)
 *   prismatic   phi_b - phi_a - phi0, d . n (2 rows)      travel d . u
 *
 * with d = r_b - r_a, u = Rot(phi_a) axis, n = Om u, and phi0 the relative
 * angle as posed. */
#include <math.h>
#include <string.h>

#include "dyn_impl.h"

void dyn__joint2_rows(const dyn_model *m, const dyn__joint *j, const dyn__pk *ka,
                      const dyn__pk *kb, double *Phi, double *Phiq, size_t ld, double *Phit,
                      double *gacc)
{
    const size_t ba = m->points[j->pa].body, bb = m->points[j->pb].body;
    size_t r = j->row;
    if (j->type != DYN_PRISMATIC) {
        dyn__point_rows(m, j, ka, kb, Phi, Phiq, ld, Phit, gacc);
        r += 2;
    }
    if (j->type == DYN_FIXED || j->type == DYN_PRISMATIC) {
        /* relative angle */
        if (Phi) Phi[r] = kb->phi - ka->phi - j->phi0;
        if (Phit) Phit[r] = 0.0;
        if (gacc) gacc[r] = 0.0;
        if (Phiq) {
            dyn__add_block(m, bb, kb->Jphi, 1, 1.0, Phiq + r, ld);
            dyn__add_block(m, ba, ka->Jphi, 1, -1.0, Phiq + r, ld);
        }
        r++;
    }
    if (j->type == DYN_PRISMATIC) {
        /* d . n = 0, n = Om u */
        const double c = cos(ka->phi), sn = sin(ka->phi);
        const double u[2] = {c * j->axis[0] - sn * j->axis[1], sn * j->axis[0] + c * j->axis[1]};
        const double n[2] = {-u[1], u[0]}, On[2] = {-n[1], n[0]};
        const double d[2] = {kb->r[0] - ka->r[0], kb->r[1] - ka->r[1]};
        const double dd[2] = {kb->rd[0] - ka->rd[0], kb->rd[1] - ka->rd[1]};
        const double w = ka->phid;
        if (Phi) Phi[r] = d[0] * n[0] + d[1] * n[1];
        if (Phit) Phit[r] = 0.0;
        if (gacc)
            gacc[r] = -(n[0] * (kb->zeta[0] - ka->zeta[0]) + n[1] * (kb->zeta[1] - ka->zeta[1]) +
                        2 * w * (dd[0] * On[0] + dd[1] * On[1]) -
                        w * w * (d[0] * n[0] + d[1] * n[1]));
        if (Phiq) {
            dyn__add_block(m, bb, kb->J, 2, n[0], Phiq + r, ld);
            dyn__add_block(m, bb, kb->J + 1, 2, n[1], Phiq + r, ld);
            dyn__add_block(m, ba, ka->J, 2, -n[0], Phiq + r, ld);
            dyn__add_block(m, ba, ka->J + 1, 2, -n[1], Phiq + r, ld);
            dyn__add_block(m, ba, ka->Jphi, 1, d[0] * On[0] + d[1] * On[1], Phiq + r, ld);
        }
    }
}

double dyn__joint2_coord(const dyn_model *m, const dyn__joint *j, const dyn__pk *ka,
                         const dyn__pk *kb, size_t nq, double *G, double *rate, double *bias)
{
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

void dyn__joint2_reaction(const dyn_model *m, const dyn__joint *j, const double *q,
                          const double *lam, double f[3])
{
    const double *l = lam + j->row;
    f[0] = f[1] = f[2] = 0.0;
    if (j->type == DYN_REVOLUTE || j->type == DYN_FIXED) {
        f[0] = l[0];
        f[1] = l[1];
        if (j->type == DYN_FIXED) f[2] = -l[2];
    } else {
        /* angle row, then d . n: force on b is -lambda n */
        const dyn__body *ba = &m->bodies[m->points[j->pa].body];
        double th = ba->kind == DYN__GROUND ? 0.0 : q[ba->off + 2];
        const double c = cos(th), sn = sin(th);
        const double u[2] = {c * j->axis[0] - sn * j->axis[1], sn * j->axis[0] + c * j->axis[1]};
        f[0] = l[1] * u[1];
        f[1] = -l[1] * u[0];
        f[2] = -l[0];
    }
    if (dyn__has_mrow(j)) {
        /* the driving torque (force) the prescribed motion needs */
        if (j->type == DYN_REVOLUTE) f[2] += -lam[j->mrow];
        else f[2] += 0.0;
    }
}
