/* Point kinematics over the body kinds: the ground, planar bodies
 * (dyn_body2.c), spatial rigid (dyn_rigid3.c) and flexible (dyn_flex3.c)
 * bodies.  What joints, forces and outputs see of a body; and the rows
 * that hold a joint's two points together, which most joints share. */
#include <string.h>

#include "dyn_impl.h"

static void ground_kin(const dyn_model *m, const dyn__point *p, dyn__pk *k)
{
    static const double I9[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    if (m->dim == 2) {
        k->r[0] = p->x[0];
        k->r[1] = p->x[1];
        k->rd[0] = k->rd[1] = k->zeta[0] = k->zeta[1] = 0.0;
        k->phi = k->phid = 0.0;
        return;
    }
    memcpy(k->r, p->x, sizeof k->r);
    memcpy(k->A, I9, sizeof k->A);
    memset(k->rd, 0, sizeof k->rd);
    memset(k->zeta, 0, sizeof k->zeta);
    memset(k->w, 0, sizeof k->w);
    memset(k->wb, 0, sizeof k->wb);
    k->phi = k->phid = 0.0;
}

void dyn__point_kin(const dyn_model *m, size_t pi, const double *q, const double *v,
                    int rigid, dyn__pk *k)
{
    const dyn__point *p = &m->points[pi];
    const dyn__body *b = &m->bodies[p->body];
    if (b->kind == DYN__GROUND) ground_kin(m, p, k);
    else if (m->dim == 2) dyn__body2_point_kin(p, b, q, v, rigid, k);
    else if (b->kind == DYN__FLEX) dyn__flex3_point_kin(p, b, q, v, rigid, k);
    else dyn__rigid3_point_kin(p, b, q, v, k);
}

void dyn__point_rows(const dyn_model *m, const dyn__joint *j, const dyn__pk *ka,
                     const dyn__pk *kb, double *Phi, double *Phiq, size_t ld, double *Phit,
                     double *gacc)
{
    const size_t ba = m->points[j->pa].body, bb = m->points[j->pb].body, dim = (size_t)m->dim;
    for (size_t a = 0, r = j->row; a < dim; a++, r++) {
        if (Phi) Phi[r] = ka->r[a] - kb->r[a];
        if (Phit) Phit[r] = 0.0;
        if (gacc) gacc[r] = -(ka->zeta[a] - kb->zeta[a]);
        if (Phiq) {
            dyn__add_block(m, ba, ka->J + a, dim, 1.0, Phiq + r, ld);
            dyn__add_block(m, bb, kb->J + a, dim, -1.0, Phiq + r, ld);
        }
    }
}
