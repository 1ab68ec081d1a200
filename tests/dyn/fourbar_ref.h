/* An independent rigid four-bar model for the dyn tests: one DOF (crank
 * angle a2), Lagrange's equation
 *   I(a2) a2'' + 1/2 I'(a2) a2'^2 = tau(a2) + Qg(a2)
 * with I(a2) = sum over links of m |dr_cm/da2|^2 + J_cm (da_i/da2)^2 from
 * the closed-form position and velocity analysis, I' by central
 * differences, integrated by classical RK4.  Uniform slender links (m, J_cm
 * = m l^2/12), ground pivots O2 = (0, 0), O4 = (l1, 0), open branch
 * (coupler-rocker joint above the line O2-O4 side chosen by `branch`). */
#ifndef FOURBAR_REF_H
#define FOURBAR_REF_H

#include <math.h>

typedef struct fb_ref {
    double l1, l2, l3, l4;      /* ground, crank, coupler, rocker              */
    double m2, m3, m4;          /* link masses                                 */
    double gy;                  /* gravity along y (negative: down)            */
    double tau0, tau1;          /* crank torque tau0 + tau1 sin(a2)            */
    double branch;              /* +1 or -1                                    */
} fb_ref;

/* Coupler and rocker angles for crank angle a2. */
static inline void fb_pos(const fb_ref *f, double a2, double *a3, double *a4)
{
    const double bx = f->l2 * cos(a2), by = f->l2 * sin(a2);
    const double dx = f->l1 - bx, dy = -by, d = hypot(dx, dy);
    /* C is at distance l3 from B and l4 from O4: circle intersection */
    const double a = (f->l3 * f->l3 - f->l4 * f->l4 + d * d) / (2 * d);
    const double hh = sqrt(f->l3 * f->l3 - a * a);
    const double px = bx + a * dx / d, py = by + a * dy / d;
    const double cx = px - f->branch * hh * dy / d, cy = py + f->branch * hh * dx / d;
    *a3 = atan2(cy - by, cx - bx);
    *a4 = atan2(cy, cx - f->l1);
}

/* Velocity ratios k3 = a3'/a2', k4 = a4'/a2'. */
static inline void fb_ratio(const fb_ref *f, double a2, double a3, double a4, double *k3,
                            double *k4)
{
    /* l2 e'(a2) + l3 k3 e'(a3) = l4 k4 e'(a4), e' = (-sin, cos) */
    const double r0 = -f->l2 * -sin(a2), r1 = -f->l2 * cos(a2);
    const double m00 = f->l3 * -sin(a3), m01 = -f->l4 * -sin(a4);
    const double m10 = f->l3 * cos(a3), m11 = -f->l4 * cos(a4);
    const double det = m00 * m11 - m01 * m10;
    *k3 = (r0 * m11 - m01 * r1) / det;
    *k4 = (m00 * r1 - r0 * m10) / det;
}

/* Generalized inertia I(a2) and gravity force Qg(a2). */
static inline void fb_inertia(const fb_ref *f, double a2, double *I, double *Qg)
{
    double a3, a4, k3, k4;
    fb_pos(f, a2, &a3, &a4);
    fb_ratio(f, a2, a3, a4, &k3, &k4);
    /* crank about O2 */
    double In = f->m2 * f->l2 * f->l2 / 3.0;
    double dy2 = f->l2 / 2 * cos(a2);
    /* coupler: cm = B + l3/2 e(a3) */
    const double vx = f->l2 * -sin(a2) + f->l3 / 2 * -sin(a3) * k3;
    const double vy = f->l2 * cos(a2) + f->l3 / 2 * cos(a3) * k3;
    In += f->m3 * (vx * vx + vy * vy) + f->m3 * f->l3 * f->l3 / 12.0 * k3 * k3;
    /* rocker about O4 */
    In += f->m4 * f->l4 * f->l4 / 3.0 * k4 * k4;
    const double dy4 = f->l4 / 2 * cos(a4) * k4;
    *I = In;
    *Qg = f->gy * (f->m2 * dy2 + f->m3 * vy + f->m4 * dy4);
}

static inline double fb_accel(const fb_ref *f, double a2, double w)
{
    const double e = 1e-5;
    double I, Qg, Ip, Im, d;
    fb_inertia(f, a2, &I, &Qg);
    fb_inertia(f, a2 + e, &Ip, &d);
    fb_inertia(f, a2 - e, &Im, &d);
    const double dI = (Ip - Im) / (2 * e);
    return (f->tau0 + f->tau1 * sin(a2) + Qg - 0.5 * dI * w * w) / I;
}

/* RK4 from (a2, w) over time t with n steps. */
static inline void fb_rk4(const fb_ref *f, double *a2, double *w, double t, long n)
{
    const double h = t / (double)n;
    for (long i = 0; i < n; i++) {
        const double x = *a2, v = *w;
        const double k1x = v, k1v = fb_accel(f, x, v);
        const double k2x = v + 0.5 * h * k1v, k2v = fb_accel(f, x + 0.5 * h * k1x, v + 0.5 * h * k1v);
        const double k3x = v + 0.5 * h * k2v, k3v = fb_accel(f, x + 0.5 * h * k2x, v + 0.5 * h * k2v);
        const double k4x = v + h * k3v, k4v = fb_accel(f, x + h * k3x, v + h * k3v);
        *a2 = x + h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
        *w = v + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    }
}

/* Time for the crank to advance by 2 pi from a0 at rest (RK4 steps of
 * 1e-4 s, interpolated), NAN if not within 10 s. */
static inline double fb_revolution_time(const fb_ref *f, double a0)
{
    double a = a0, w = 0.0, t = 0.0;
    const double h = 1e-4;
    while (t < 10) {
        const double ap = a;
        fb_rk4(f, &a, &w, h, 1);
        t += h;
        if (a >= a0 + 2 * M_PI) return t - h + (a0 + 2 * M_PI - ap) / (a - ap) * h;
    }
    return NAN;
}

#endif
