/* Spatial joints and drivers against closed forms and independent
 * integrations (docs/dyn-spatial.md):
 * - whole turns: a wheel driven at 5 rad/s for 10 rad, and spun up by a
 *   constant torque (q = T t^2 / 2J) past several turns;
 * - one wheel model in two simulations at once, each counting its turns;
 * - a bead on a prismatic joint along a rod turned at constant omega:
 *   s = s0 cosh(omega t), the Coriolis reaction 2 m omega s' and the
 *   driving torque 2 m omega s s'; the same on a cylindrical joint with a
 *   free spin (constant relative rate);
 * - a rod hanging from a universal joint against its 2-DOF Lagrange
 *   equations by RK4;
 * - a rigid link behind a flexible joint (motor at omega t): the damped
 *   single-DOF oscillator J e'' + c e' + k e = 0 in closed form, and the
 *   spring torque;
 * - a motion table sampled from a cubic with its end slopes: the spline
 *   reproduces the cubic (angle, rate, and the torque J q'' from Phi_tt);
 * - a compound pendulum with a point mass at its tip: the small-amplitude
 *   frequency;
 * - the reaction force and moment of a fixed joint holding a cantilever
 *   under gravity and a tip force. */
#include <math.h>
#include <string.h>

#include "flexcms/dyn.h"
#include "dyn_test_util.h"
#include "fx_test.h"

static fx_ctx *ctx;

static const double Z3[3] = {0, 0, 0}, EX[3] = {1, 0, 0}, EY[3] = {0, 1, 0},
                    EZ[3] = {0, 0, 1};

/* A wheel (inertia J about z) on a revolute joint to the ground. */
static dyn_model *wheel(double J, size_t *jt)
{
    dyn_model *m = NULL;
    if (dyn_model_create(&m, 3, ctx)) return NULL;
    dyn_rigid r = {2.0, {0, 0, 0}, 0.0, {0.7 * J, 0.6 * J, J, 0, 0, 0}};
    dyn_pose pose = {{0, 0, 0}, 0.0, {1, 0, 0, 0}};
    size_t b;
    int ok = dyn_add_rigid(m, "wheel", &r, &pose, &b, ctx) == FX_OK &&
             dyn_test_pin(m, b, DYN_REVOLUTE, "hinge", EZ, jt, ctx);
    if (!ok) dyn_model_destroy(&m);
    return m;
}

/* The wheel prescribed at 5 t (options: h = 1e-2). */
static dyn_model *spun_wheel(size_t *j, dyn_opts *o)
{
    dyn_model *m = wheel(0.3, j);
    EXPECT(m != NULL);
    if (m) EXPECT_OK(ctx, dyn_drive_motion(m, *j, "5*t", "test", ctx));
    dyn_opts_default(o);
    o->h = 1e-2;
    return m;
}

static void test_whole_turns(void)
{
    /* prescribed 5 t over 2 s: 10 rad, past pi three times */
    size_t j;
    dyn_opts o;
    dyn_model *m = spun_wheel(&j, &o);
    if (!m) return;
    dyn_sim *s = NULL;
    EXPECT_OK(ctx, dyn_sim_create(&s, m, &o, ctx));
    double err = 0.0;
    for (int k = 1; s && k <= 20 && dyn_test_advance(s, 0.1 * k, ctx); k++)
        err = fmax(err, fabs(dyn_joint_coord(s, j) - 0.5 * k) +
                            fabs(dyn_joint_rate(s, j) - 5.0) + fabs(dyn_joint_torque(s, j)));
    if (s) fprintf(stderr, "wheel at 5 rad/s to %.3f rad: max |q - 5t| + |qd - 5| + |torque| %.3g\n",
                   dyn_joint_coord(s, j), err);
    EXPECT(err < 1e-9);
    dyn_sim_destroy(&s);
    dyn_model_destroy(&m);

    /* constant torque T on J from rest: q = T t^2 / (2 J), 16 rad at 2 s */
    const double J = 0.25, T = 2.0;
    m = wheel(J, &j);
    EXPECT(m != NULL);
    if (!m) return;
    EXPECT_OK(ctx, dyn_drive_force(m, j, "2", "test", ctx));
    o.h = 1e-3;
    EXPECT_OK(ctx, dyn_sim_create(&s, m, &o, ctx));
    err = 0.0;
    for (int k = 1; s && k <= 20 && dyn_test_advance(s, 0.1 * k, ctx); k++) {
        const double t = 0.1 * k;
        err = fmax(err, fabs(dyn_joint_coord(s, j) - T * t * t / (2 * J)));
        err = fmax(err, fabs(dyn_joint_rate(s, j) - T * t / J));
        err = fmax(err, fabs(dyn_joint_torque(s, j) - T));
    }
    if (s) fprintf(stderr, "wheel under constant torque to %.3f rad, h 1e-3: max error %.3g\n",
                   dyn_joint_coord(s, j), err);
    /* the Euler parameters turn at w/2 with a second-order phase error,
     * about (w h)^2 / 12 relative: 2e-5 of 16 rad at the end */
    EXPECT(err < 2e-5 * 16);
    dyn_sim_destroy(&s);
    dyn_model_destroy(&m);
}

/* A rod turned about z at omega (prescribed) and a bead (mass mb) on it,
 * on a prismatic (cyl = 0) or cylindrical (cyl = 1, spinning about the rod
 * at spin0) joint along the rod's x axis, no gravity.  The bead's
 * transverse inertias are equal and its axial one is Ia, so its spin about
 * the rod is free of torque. */
static void bead_case(int cyl)
{
    const double w = 2.0, mb = 0.4, s0 = 0.3, Ia = 2e-3, It = 5e-3, spin0 = 1.5;
    dyn_model *m = NULL;
    EXPECT_OK(ctx, dyn_model_create(&m, 3, ctx));
    if (!m) return;
    dyn_rigid rod = {1.0, {0.5, 0, 0}, 0.0, {1e-3, 0.09, 0.09, 0, 0, 0}};
    dyn_rigid bead = {mb, {0, 0, 0}, 0.0, {Ia, It, It, 0, 0, 0}};
    dyn_pose p1 = {{0, 0, 0}, 0.0, {1, 0, 0, 0}}, p2 = {{s0, 0, 0}, 0.0, {1, 0, 0, 0}};
    size_t br, bb, o, r0, r1, c, jr, jb;
    EXPECT_OK(ctx, dyn_add_rigid(m, "rod", &rod, &p1, &br, ctx));
    EXPECT_OK(ctx, dyn_add_rigid(m, "bead", &bead, &p2, &bb, ctx));
    EXPECT_OK(ctx, dyn_add_point(m, 0, "O", Z3, &o, ctx));
    EXPECT_OK(ctx, dyn_add_point(m, br, "rod.0", Z3, &r0, ctx));
    EXPECT_OK(ctx, dyn_add_point(m, br, "rod.1", Z3, &r1, ctx));
    EXPECT_OK(ctx, dyn_add_point(m, bb, "bead.c", Z3, &c, ctx));
    EXPECT_OK(ctx, dyn_add_joint(m, DYN_REVOLUTE, "turn", o, r0, EZ, &jr, ctx));
    EXPECT_OK(ctx, dyn_add_joint(m, cyl ? DYN_CYLINDRICAL : DYN_PRISMATIC, "slide", r1, c, EX,
                                 &jb, ctx));
    EXPECT_OK(ctx, dyn_drive_motion(m, jr, "2*t", "test", ctx));
    if (cyl) EXPECT_OK(ctx, dyn_joint_initial(m, jb, NAN, spin0, ctx));
    dyn_sim *s = dyn_test_sim(m, 5e-4, 0.9, ctx);
    double es = 0.0, ef = 0.0, et = 0.0, ea = 0.0, x[3] = {0, 0, 0};
    for (int k = 1; s && k <= 10 && dyn_test_advance(s, 0.1 * k, ctx); k++) {
        const double t = 0.1 * k, sv = s0 * cosh(w * t), sd = s0 * w * sinh(w * t);
        dyn_point_position(s, c, x);
        es = fmax(es, fabs(hypot(x[0], x[1]) - sv) / sv);
        if (!cyl) es = fmax(es, fabs(dyn_joint_coord(s, jb) - sv) / sv);
        /* force on the bead: 2 m w s' along the rod's y, nothing along z */
        double f[3], mo[3];
        dyn_joint_reaction(s, jb, f);
        dyn_joint_moment(s, jb, mo);
        const double th = w * t, Fc = 2 * mb * w * sd;
        ef = fmax(ef, fabs(f[0] + Fc * sin(th)) + fabs(f[1] - Fc * cos(th)) + fabs(f[2]));
        /* the bead's spin about the rod keeps its angular momentum: the
         * joint's moment on it is the gyroscopic one, about the rod's y */
        const double my = cyl ? Ia * spin0 * w : 0.0;
        ef = fmax(ef, fabs(mo[2]) + fabs(mo[0] * cos(th) + mo[1] * sin(th)) +
                          fabs(-mo[0] * sin(th) + mo[1] * cos(th) - my));
        /* driving torque: d/dt ((Jrod + It + m s^2) w) = 2 m s s' w */
        et = fmax(et, fabs(dyn_joint_torque(s, jr) - 2 * mb * sv * sd * w) / (2 * mb * sv * sd * w));
        if (cyl) ea = fmax(ea, fabs(dyn_joint_coord(s, jb) - spin0 * t) + fabs(dyn_joint_rate(s, jb) - spin0));
    }
    fprintf(stderr, "bead on a %s joint along a rod at 2 rad/s, 1 s, h 5e-4 (s to %.3f m): s "
            "rel error %.3g, reaction %.3g N, torque rel %.3g, spin angle error %.3g\n",
            cyl ? "cylindrical" : "prismatic", hypot(x[0], x[1]), es, ef, et, ea);
    EXPECT(es < 1e-5);
    EXPECT(ef < 1e-4);
    EXPECT(et < 1e-4);
    EXPECT(ea < 1e-6);
    dyn_sim_destroy(&s);
    dyn_model_destroy(&m);
}

static void test_bead(void)
{
    bead_case(0);
    bead_case(1);
}

/* Rod hanging along its body -z from a universal joint at the origin: the
 * ground's axis x, the rod's axis y.  R = Rx(t1) Ry(t2), body angular
 * velocity (t1' cos t2, t2', t1' sin t2), so with It, Ia about the pivot
 *   M11 = It cos^2 t2 + Ia sin^2 t2, M22 = It, V = -m g c cos t1 cos t2,
 *   M11 t1'' + dM t1' t2' + m g c sin t1 cos t2 = 0,
 *   It t2'' - dM t1'^2 / 2 + m g c cos t1 sin t2 = 0,
 * dM = dM11/dt2 = 2 (Ia - It) sin t2 cos t2. */
typedef struct ujref {
    double It, Ia, mgc;
} ujref;

static void uj_rhs(const void *p, double t, const double *y, double *dy)
{
    (void)t;
    const ujref *r = p;
    const double s2 = sin(y[1]), c2 = cos(y[1]);
    const double M11 = r->It * c2 * c2 + r->Ia * s2 * s2, dM = 2 * (r->Ia - r->It) * s2 * c2;
    dy[0] = y[2];
    dy[1] = y[3];
    dy[2] = -(dM * y[2] * y[3] + r->mgc * sin(y[0]) * c2) / M11;
    dy[3] = (0.5 * dM * y[2] * y[2] - r->mgc * cos(y[0]) * s2) / r->It;
}

static void test_universal(void)
{
    const double l = 0.8, ms = 1.3, g = 9.81, Iac = 4e-3, t10 = 0.5, t20 = -0.3, w10 = 1.0;
    const double It = ms * l * l / 3, c = l / 2;
    const ujref ref = {It, Iac, ms * g * c};
    dyn_model *m = NULL;
    EXPECT_OK(ctx, dyn_model_create(&m, 3, ctx));
    if (!m) return;
    dyn_rigid r = {ms, {0, 0, -c}, 0.0, {ms * l * l / 12, ms * l * l / 12, Iac, 0, 0, 0}};
    /* pose Rx(t10) Ry(t20) */
    const double qa[4] = {cos(t10 / 2), sin(t10 / 2), 0, 0}, qb[4] = {cos(t20 / 2), 0, sin(t20 / 2), 0};
    dyn_pose pose = {{0, 0, 0}, 0.0,
                     {qa[0] * qb[0], qa[1] * qb[0], qa[0] * qb[2], qa[1] * qb[2]}};
    size_t b, j;
    EXPECT_OK(ctx, dyn_add_rigid(m, "rod", &r, &pose, &b, ctx));
    EXPECT(dyn_test_pin(m, b, DYN_UNIVERSAL, "U", EX, &j, ctx));
    EXPECT_OK(ctx, dyn_joint_axis2(m, j, EY, ctx));
    const double w0[3] = {w10, 0, 0};
    EXPECT_OK(ctx, dyn_body_initial_velocity(m, b, Z3, w0, ctx));
    const double gv[3] = {0, 0, -g};
    dyn_set_gravity(m, gv);
    dyn_sim *s = dyn_test_sim(m, 2e-4, 0.9, ctx);
    double y[4] = {t10, t20, w10, 0}, err = 0.0, t = 0.0;
    for (int k = 1; s && k <= 10 && dyn_test_advance(s, 0.2 * k, ctx); k++) {
        dyn_test_rk4(uj_rhs, &ref, 4, t, y, 0.2 * k - t, 4000);
        t = 0.2 * k;
        /* the rod's axis -z_body = R (0, 0, -1) = -(cos t1 sin t2 ... ) */
        const double *q = dyn_sim_q(s), e0 = q[3], e1 = q[4], e2 = q[5], e3 = q[6];
        const double zb[3] = {2 * (e1 * e3 + e0 * e2), 2 * (e2 * e3 - e0 * e1),
                              e0 * e0 - e1 * e1 - e2 * e2 + e3 * e3};
        const double zr[3] = {sin(y[1]), -sin(y[0]) * cos(y[1]), cos(y[0]) * cos(y[1])};
        for (int i = 0; i < 3; i++) err = fmax(err, fabs(zb[i] - zr[i]));
    }
    fprintf(stderr, "rod on a universal joint, 2 s, h 2e-4, vs Lagrange/RK4: max axis error "
            "%.3g (t1 %.3f, t2 %.3f rad at the end)\n", err, y[0], y[1]);
    EXPECT(err < 1e-6);
    dyn_sim_destroy(&s);
    dyn_model_destroy(&m);
}

/* Flexible joint: motor side at omega t, link inertia J, spring k, damper
 * c: e = q - omega t obeys J e'' + c e' + k e = 0 from e = 0, e' = -omega. */
static void test_flexible_joint(void)
{
    const double J = 0.05, fn = 14.0, zeta = 0.05, w = 3.0;
    const double wn = 2 * M_PI * fn, k = J * wn * wn, c = 2 * zeta * sqrt(k * J);
    const double wd = wn * sqrt(1 - zeta * zeta);
    size_t j;
    dyn_model *m = wheel(J, &j);
    EXPECT(m != NULL);
    if (!m) return;
    EXPECT_OK(ctx, dyn_drive_motion(m, j, "3*t", "test", ctx));
    EXPECT_OK(ctx, dyn_joint_flexibility(m, j, k, c, ctx));
    EXPECT_OK(ctx, dyn_joint_initial(m, j, 0.0, 0.0, ctx));
    dyn_sim *s = dyn_test_sim(m, 1e-4, 0.9, ctx);
    double err = 0.0, terr = 0.0, emax = 0.0;
    for (int i = 1; s && i <= 100 && dyn_test_advance(s, 0.02 * i, ctx); i++) {
        const double t = 0.02 * i, ex = exp(-zeta * wn * t);
        const double e = -w / wd * ex * sin(wd * t);
        const double ed = -w * ex * (cos(wd * t) - zeta * wn / wd * sin(wd * t));
        err = fmax(err, fabs(dyn_joint_coord(s, j) - (w * t + e)));
        emax = fmax(emax, fabs(e));
        terr = fmax(terr, fabs(dyn_joint_torque(s, j) - (-k * e - c * ed)));
        EXPECT_NEAR(dyn_joint_motor(s, j), w * t, 1e-12, 1e-12);
    }
    fprintf(stderr, "flexible joint (J %g, k %.4g, c %.3g: %g Hz, zeta %g) behind a motor at "
            "3 rad/s, 2 s, h 1e-4: max |q - q_exact| %.3g rad (deflection amplitude %.3g), "
            "spring torque error %.3g N m\n", J, k, c, fn, zeta, err, emax, terr);
    /* the phase error of the time discretisation, (wn h)^2 / 12 relative */
    EXPECT(err < 1e-4 * emax);
    EXPECT(terr < 1e-4 * k * emax);
    dyn_sim_destroy(&s);
    dyn_model_destroy(&m);
}

/* A motor rotor (Jm) and a link (JL) on their own revolute joints, coupled
 * by a gearbox of ratio N and stiffness k: e = N qm - qL obeys
 * e'' = -k (N^2 / Jm + 1 / JL) e, and Jm qm + N JL qL is constant. */
static void test_coupling(void)
{
    const double Jm = 0.05, JL = 0.5, N = 10.0, k = 100.0, qL0 = 0.1;
    const double w = sqrt(k * (N * N / Jm + 1 / JL)), P = N * JL * qL0;
    dyn_model *m = NULL;
    EXPECT_OK(ctx, dyn_model_create(&m, 3, ctx));
    if (!m) return;
    dyn_rigid rm = {0.5, {0, 0, 0}, 0.0, {Jm, Jm, Jm, 0, 0, 0}};
    dyn_rigid rl = {3.0, {0, 0, 0}, 0.0, {0.3, 0.4, JL, 0, 0, 0}};
    dyn_pose p1 = {{0, 0, 0}, 0.0, {1, 0, 0, 0}}, p2 = {{1, 0, 0}, 0.0, {1, 0, 0, 0}};
    const double x1[3] = {1, 0, 0};
    size_t bm, bl, g1, g2, c1, c2, jm, jl;
    EXPECT_OK(ctx, dyn_add_rigid(m, "rotor", &rm, &p1, &bm, ctx));
    EXPECT_OK(ctx, dyn_add_rigid(m, "link", &rl, &p2, &bl, ctx));
    EXPECT_OK(ctx, dyn_add_point(m, 0, "g1", Z3, &g1, ctx));
    EXPECT_OK(ctx, dyn_add_point(m, 0, "g2", x1, &g2, ctx));
    EXPECT_OK(ctx, dyn_add_point(m, bm, "rotor.c", Z3, &c1, ctx));
    EXPECT_OK(ctx, dyn_add_point(m, bl, "link.c", Z3, &c2, ctx));
    EXPECT_OK(ctx, dyn_add_joint(m, DYN_REVOLUTE, "motor", g1, c1, EZ, &jm, ctx));
    EXPECT_OK(ctx, dyn_add_joint(m, DYN_REVOLUTE, "axis", g2, c2, EZ, &jl, ctx));
    EXPECT_OK(ctx, dyn_add_joint_coupling(m, "gear", jm, jl, N, k, 0.0, ctx));
    EXPECT(dyn_add_joint_coupling(m, "bad", jm, jm, N, k, 0.0, ctx) != FX_OK);
    fx_ctx_clear(ctx);
    EXPECT_OK(ctx, dyn_joint_initial(m, jm, 0.0, 0.0, ctx));
    EXPECT_OK(ctx, dyn_joint_initial(m, jl, qL0, 0.0, ctx));
    dyn_sim *s = dyn_test_sim(m, 5e-5, 1.0, ctx);
    double err = 0.0, E0 = 0.0, eerr = 0.0;
    dyn_energy e;
    if (s) {
        dyn_sim_energy(s, &e);
        E0 = e.total;
        EXPECT_NEAR(E0, 0.5 * k * qL0 * qL0, 1e-12, 0.0);
    }
    for (int i = 1; s && i <= 10 && dyn_test_advance(s, 0.005 * i, ctx); i++) {
        const double t = 0.005 * i, ee = -qL0 * cos(w * t);
        const double qL = (N * P / Jm - ee) / (1 + N * N * JL / Jm), qm = (P - N * JL * qL) / Jm;
        err = fmax(err, fabs(dyn_joint_coord(s, jl) - qL) + fabs(dyn_joint_coord(s, jm) - qm) / N);
        dyn_sim_energy(s, &e);
        eerr = fmax(eerr, fabs(e.total - E0) / E0);
    }
    fprintf(stderr, "motor rotor and link through a gearbox (N 10, %.1f Hz), 0.05 s, h 5e-5, "
            "rho_inf 1: max angle error %.3g rad (link amplitude %.3g), energy drift %.3g\n",
            w / (2 * M_PI), err, qL0 / (1 + N * N * JL / Jm), eerr);
    /* the trapezoidal rule's phase error, (w h)^2 / 12 per radian: 1e-5 of
     * the 0.1 rad deflection after 22 rad */
    EXPECT(err < 1e-4 * qL0);
    EXPECT(eerr < 1e-6);
    dyn_sim_destroy(&s);
    dyn_model_destroy(&m);
}

/* A table from q = 0.2 + 0.5 t - 0.8 t^2 + 0.9 t^3 at uneven times, with its
 * exact end slopes: the clamped spline is that cubic. */
static void test_table(void)
{
    const double J = 0.4;
    size_t j;
    dyn_model *m = wheel(J, &j);
    EXPECT(m != NULL);
    if (!m) return;
    const double tt[6] = {0.0, 0.3, 0.45, 0.9, 1.4, 2.0};
    double qq[6];
#define CUB(t) (0.2 + 0.5 * (t) - 0.8 * (t) * (t) + 0.9 * (t) * (t) * (t))
#define CUBD(t) (0.5 - 1.6 * (t) + 2.7 * (t) * (t))
#define CUBDD(t) (-1.6 + 5.4 * (t))
    for (int i = 0; i < 6; i++) qq[i] = CUB(tt[i]);
    EXPECT_OK(ctx, dyn_drive_table(m, j, 6, tt, qq, CUBD(0.0), CUBD(2.0), "test", ctx));
    dyn_opts o;
    dyn_opts_default(&o);
    o.h = 5e-3;
    dyn_sim *s = NULL;
    EXPECT_OK(ctx, dyn_sim_create(&s, m, &o, ctx));
    double err = 0.0, terr = 0.0;
    for (int i = 1; s && i <= 25 && dyn_test_advance(s, 0.1 * i, ctx); i++) {
        const double t = 0.1 * i;
        if (t <= 2.0) {
            err = fmax(err, fabs(dyn_joint_coord(s, j) - CUB(t)) +
                                fabs(dyn_joint_rate(s, j) - CUBD(t)));
            terr = fmax(terr, fabs(dyn_joint_torque(s, j) - J * CUBDD(t)));
        } else {

            /* beyond the table: the straight line with the end slope */
            err = fmax(err, fabs(dyn_joint_coord(s, j) - (CUB(2.0) + CUBD(2.0) * (t - 2.0))));
            terr = fmax(terr, fabs(dyn_joint_torque(s, j)));
        }
    }
    fprintf(stderr, "motion table of a cubic (6 uneven rows, clamped ends), 2.5 s: max angle + "
            "rate error %.3g, torque J q'' error %.3g N m\n", err, terr);
    EXPECT(err < 1e-9);
    EXPECT(terr < 1e-9);
    dyn_sim_destroy(&s);
    dyn_model_destroy(&m);
#undef CUB
#undef CUBD
#undef CUBDD
}

/* Compound pendulum: rod (m, l) about z at one end plus a point mass M at
 * the other, gravity -y: w^2 = g (m l / 2 + M l) / (m l^2 / 3 + M l^2). */
static void test_point_mass(void)
{
    const double l = 0.6, ms = 1.0, M = 0.7, g = 9.81, a0 = 1e-3;
    const double w = sqrt(g * (ms * l / 2 + M * l) / (ms * l * l / 3 + M * l * l));
    dyn_model *m = NULL;
    EXPECT_OK(ctx, dyn_model_create(&m, 3, ctx));
    if (!m) return;
    const double Ic = ms * l * l / 12;
    dyn_rigid r = {ms, {l / 2, 0, 0}, 0.0, {1e-4, Ic, Ic, 0, 0, 0}};
    const double an = -M_PI / 2 + a0;
    dyn_pose pose = {{0, 0, 0}, 0.0, {cos(an / 2), 0, 0, sin(an / 2)}};
    size_t b, p0 = 0, tip, j;
    const double e[3] = {l, 0, 0};
    EXPECT_OK(ctx, dyn_add_rigid(m, "rod", &r, &pose, &b, ctx));
    EXPECT(dyn_test_pin(m, b, DYN_REVOLUTE, "R", EZ, &j, ctx));
    EXPECT(dyn_point_find(m, "R.0", &p0));
    EXPECT_OK(ctx, dyn_add_point(m, b, "tip", e, &tip, ctx));
    EXPECT_OK(ctx, dyn_add_point_mass(m, tip, M, ctx));
    EXPECT_OK(ctx, dyn_joint_posed(m, j, a0, ctx));
    const double gv[3] = {0, -g, 0};
    dyn_set_gravity(m, gv);
    dyn_sim *s = dyn_test_sim(m, 1e-3, 1.0, ctx);
    double err = 0.0;
    for (int i = 1; s && i <= 20 && dyn_test_advance(s, 0.1 * i, ctx); i++)
        err = fmax(err, fabs(dyn_joint_coord(s, j) - a0 * cos(w * 0.1 * i)) / a0);
    fprintf(stderr, "compound pendulum with a point mass at the tip, amplitude 1e-3 rad, 2 s: "
            "max relative angle error %.3g (w %.4f rad/s)\n", err, w);
    EXPECT(err < 1e-4);
    EXPECT(dyn_add_point_mass(m, p0, 1.0, ctx) != FX_OK);
    fx_ctx_clear(ctx);
    dyn_sim_destroy(&s);
    dyn_model_destroy(&m);
}

/* A cantilever (com at (L/2, 0, 0)) held by a fixed joint at the origin
 * under gravity -z and a tip force -5 N along z: force (0, 0, m g + 5),
 * moment (0, -m g L / 2 - 5 L, 0). */
static void test_fixed_reaction(void)
{
    const double L = 0.9, ms = 2.5, g = 9.81;
    dyn_model *m = NULL;
    EXPECT_OK(ctx, dyn_model_create(&m, 3, ctx));
    if (!m) return;
    dyn_rigid r = {ms, {L / 2, 0, 0}, 0.0, {1e-3, 0.2, 0.2, 0, 0, 0}};
    dyn_pose pose = {{0, 0, 0}, 0.0, {1, 0, 0, 0}};
    size_t b, j;
    EXPECT_OK(ctx, dyn_add_rigid(m, "arm", &r, &pose, &b, ctx));
    EXPECT(dyn_test_pin(m, b, DYN_FIXED, "F", NULL, &j, ctx));
    const double tipx[3] = {L, 0, 0};
    size_t tip;
    EXPECT_OK(ctx, dyn_add_point(m, b, "tip", tipx, &tip, ctx));
    EXPECT_OK(ctx, dyn_add_point_force3(m, tip, "0", "0", "-5", "test", ctx));
    const double gv[3] = {0, 0, -g};
    dyn_set_gravity(m, gv);
    dyn_opts o;
    dyn_opts_default(&o);
    dyn_sim *s = NULL;
    EXPECT_OK(ctx, dyn_sim_create(&s, m, &o, ctx));
    if (s && dyn_test_advance(s, 0.01, ctx)) {
        double f[3], mo[3];
        dyn_joint_reaction(s, j, f);
        dyn_joint_moment(s, j, mo);
        fprintf(stderr, "fixed joint under a cantilever: force (%.6g %.6g %.6g) N, moment "
                "(%.6g %.6g %.6g) N m\n", f[0], f[1], f[2], mo[0], mo[1], mo[2]);
        EXPECT_NEAR(f[2], ms * g + 5, 1e-9, 0.0);
        EXPECT_NEAR(mo[1], -ms * g * L / 2 - 5 * L, 1e-9, 0.0);
        EXPECT(fabs(f[0]) + fabs(f[1]) + fabs(mo[0]) + fabs(mo[2]) < 1e-9);
    }
    dyn_sim_destroy(&s);
    dyn_model_destroy(&m);
}

/* One model, two simulations at once (the model is const to them): the
 * wheel prescribed at 5 t, the second started when the first is 1 s
 * (5 rad) ahead and both stepped in turn to 2 s and 1 s.  Each counts
 * its own whole turns: q = 5 t exactly for both, the second's never
 * shifted by the first's turns. */
static void test_shared_model(void)
{
    size_t j;
    dyn_opts o;
    dyn_model *m = spun_wheel(&j, &o);
    if (!m) return;
    dyn_sim *a = NULL, *b = NULL;
    EXPECT_OK(ctx, dyn_sim_create(&a, m, &o, ctx));
    EXPECT(a && dyn_test_advance(a, 1.0, ctx));
    EXPECT_OK(ctx, dyn_sim_create(&b, m, &o, ctx));
    double err = 0.0;
    if (b) err = fabs(dyn_joint_coord(b, j));
    for (int k = 1; a && b && k <= 10; k++) {
        if (!dyn_test_advance(a, 1.0 + 0.1 * k, ctx) || !dyn_test_advance(b, 0.1 * k, ctx))
            break;
        err = fmax(err, fabs(dyn_joint_coord(a, j) - 5 * (1.0 + 0.1 * k)));
        err = fmax(err, fabs(dyn_joint_coord(b, j) - 5 * (0.1 * k)));
    }
    fprintf(stderr, "two simulations of one wheel model, 1 s apart: max |q - 5 t| %.3g\n", err);
    EXPECT(a && b && dyn_sim_time(a) > 1.99 && dyn_sim_time(b) > 0.99);
    EXPECT(err < 1e-9);
    dyn_sim_destroy(&a);
    dyn_sim_destroy(&b);
    dyn_model_destroy(&m);
}

int main(void)
{
    ctx = fx_ctx_create();
    test_whole_turns();
    test_shared_model();
    test_bead();
    test_universal();
    test_flexible_joint();
    test_coupling();
    test_table();
    test_point_mass();
    test_fixed_reaction();
    fx_ctx_destroy(&ctx);
    return fx_test_done("dyn_joints3");
}
