/* Linearisation about a configuration (dyn_linearize) against independent
 * closed forms and a full FE model:
 * - pendulums: a point mass sqrt(g/l), a uniform rod sqrt(3g/2l); planar,
 *   spatial on a revolute (Euler-parameter normalisation rows in the null
 *   space) and on a spherical joint (two swings and a free spin);
 *   from a displaced pose with the equilibrium search, and the warning
 *   without it;
 * - a rigid link on a torsion spring-damper: sqrt(k/J), zeta = c/2sqrt(kJ);
 *   with gravity and a preload, the equilibrium k (q - q0) = -m g a cos q
 *   and w^2 = (k - m g a sin q)/J;
 * - a rigid four-bar hanging under gravity: w^2 = -Qg'(a2*) / I(a2*) of the
 *   one-DOF Lagrange model (fourbar_ref.h) at the equilibrium Qg(a2*) = 0;
 *   a locked crank (prescribed constant motion) leaves no freedom;
 * - a flexible cantilever (fe beams reduced by Craig-Bampton, clamped to
 *   ground through a fixed joint): the body's own fixed-interface
 *   eigenvalues, the Euler-Bernoulli ones within the mesh error, and with
 *   Rayleigh damping zeta = alpha/2w + beta w/2;
 * - an L-shaped frame of two such links joined by a locked (fixed) joint at
 *   right angles: the full FE model of the same frame (one beam mesh,
 *   dense eigenproblem), exactly with every fixed-interface mode kept and
 *   within the truncation error with a few;
 * - the same L frame in space with 3D beams (bending in and out of the
 *   plane, torsion), the elbow a fixed joint or a revolute held by a
 *   constant prescribed motion: the full 3D FE model of the frame;
 * - the rigid IRb6-like DH arm on flexible shoulder and elbow joints (motors
 *   locked) under gravity from a study file: its 2-DOF Lagrange model in
 *   joint coordinates derived here (equilibrium, frequencies, damping). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "beam_link.h"
#include "dyn_test_util.h"
#include "flexcms/dense.h"
#include "flexcms/dyn.h"
#include "fx_test.h"
#include <lapacke.h>
#undef I   /* complex.h's, from lapacke.h: I is a variable name here */

static fx_ctx *ctx;
static const double gacc = 9.81;

static void report(void)
{
    fx_test_report(ctx, "  error");
    fx_ctx_clear(ctx);
}

/* Simulation of m (assembled, not stepped) and its linearisation; NULL, a
 * failed check, if m is NULL (not built) or either fails. */
static dyn_linear *linearize(dyn_model *m, int equilibrium, dyn_sim **ps)
{
    if (ps) *ps = NULL;
    EXPECT(m != NULL);
    if (!m) return NULL;
    dyn_opts o;
    dyn_opts_default(&o);
    dyn_sim *s = NULL;
    dyn_linear *l = NULL;
    dyn_lin_opts lo;
    dyn_lin_opts_default(&lo);
    lo.equilibrium = equilibrium;
    if (dyn_sim_create(&s, m, &o, ctx) || dyn_linearize(s, &lo, &l, ctx)) report();
    if (ps) *ps = s;
    else dyn_sim_destroy(&s);
    EXPECT(l != NULL);
    return l;
}

/* The linearisation of m (dropped) if all of its building went ok (ok),
 * else NULL, the status reported. */
static dyn_linear *linearized(dyn_model *m, int ok)
{
    dyn_linear *lin = NULL;
    if (ok) lin = linearize(m, 0, NULL);
    else report();
    dyn_model_destroy(&m);
    return lin;
}

/* m with gravity g if all of its building went ok (ok), else NULL, the
 * status reported. */
static dyn_model *built(dyn_model *m, int ok, const double g[3])
{
    dyn_set_gravity(m, g);
    if (!ok) {
        report();
        dyn_model_destroy(&m);
    }
    return m;
}

/* A planar or spatial pendulum: body frame at the pivot, centre of mass at
 * distance l along the body's -y (hanging), inertia about the centre of
 * mass Jc (rod about a transverse axis, Ja about its own axis), pivot
 * revolute (z) or spherical. */
static dyn_model *pendulum(int dim, double mass, double l, double Jc, double Ja,
                           dyn_joint_type jt, double angle)
{
    dyn_model *m = NULL;
    if (dyn_model_create(&m, dim, ctx)) return NULL;
    dyn_rigid r = {mass, {0, -l, 0}, Jc, {Jc, Ja, Jc, 0, 0, 0}};
    dyn_pose pose = {{0, 0, 0}, angle, {cos(angle / 2), 0, 0, sin(angle / 2)}};
    size_t b;
    const double ax[3] = {0, 0, 1}, g[3] = {0, -gacc, 0};
    int ok = dyn_add_rigid(m, "bob", &r, &pose, &b, ctx) == FX_OK &&
             dyn_test_pin(m, b, jt, "pivot", jt == DYN_REVOLUTE && dim == 3 ? ax : NULL, NULL,
                          ctx);
    return built(m, ok, g);
}

static void test_pendulums(void)
{
    const double l = 0.7, mass = 2.0, f_point = sqrt(gacc / l) / (2 * M_PI);
    const double f_rod = sqrt(3 * gacc / (2 * 2 * l)) / (2 * M_PI);  /* rod of length 2l */
    const double Jrod = mass * (2 * l) * (2 * l) / 12;
    for (int dim = 2; dim <= 3; dim++) {
        dyn_model *m = pendulum(dim, mass, l, 0.0, 0.0, DYN_REVOLUTE, 0.0);
        dyn_linear *lin = linearize(m, 0, NULL);
        if (lin) {
            EXPECT_EQ_INT(lin->nmodes, 1);
            EXPECT_NEAR(lin->freq_hz[0], f_point, 1e-8, 0.0);
            EXPECT_NEAR(lin->residual, 0.0, 0.0, 1e-12);
            EXPECT_EQ_INT(lin->damped, 0);
            EXPECT_NEAR(fabs(lin->joint_shape[0]), 1 / sqrt(mass * l * l), 1e-8, 0.0);
            fprintf(stderr, "point pendulum dim %d: %.10f Hz vs sqrt(g/l)/2pi %.10f Hz "
                    "(%zu coordinates, %zu constraints)\n", dim, lin->freq_hz[0], f_point,
                    lin->nq, lin->nc);
        }
        dyn_linear_destroy(&lin);
        dyn_model_destroy(&m);
        /* compound: uniform rod 2l, centre of mass at l */
        m = pendulum(dim, mass, l, Jrod, 1e-3, DYN_REVOLUTE, 0.0);
        lin = linearize(m, 0, NULL);
        if (lin) EXPECT_NEAR(lin->freq_hz[0], f_rod, 1e-8, 0.0);
        if (lin) fprintf(stderr, "rod pendulum dim %d: %.10f Hz vs sqrt(3g/2L)/2pi %.10f Hz\n",
                         dim, lin->freq_hz[0], f_rod);
        dyn_linear_destroy(&lin);
        dyn_model_destroy(&m);
        /* displaced by 0.4 rad: the equilibrium search brings it back */
        m = pendulum(dim, mass, l, Jrod, 1e-3, DYN_REVOLUTE, 0.4);
        lin = linearize(m, 1, NULL);
        if (lin) {
            EXPECT_NEAR(lin->freq_hz[0], f_rod, 1e-8, 0.0);
            EXPECT(lin->eq_iters >= 2);
            fprintf(stderr, "rod pendulum dim %d from 0.4 rad: equilibrium in %d Newton "
                    "iterations, %.10f Hz\n", dim, lin->eq_iters, lin->freq_hz[0]);
        }
        dyn_linear_destroy(&lin);
        /* without it: the frozen pose, flagged by the residual */
        const size_t nw = fx_ctx_nwarnings(ctx);
        lin = linearize(m, 0, NULL);
        if (lin) {
            EXPECT(lin->residual > 0.1);
            EXPECT(fx_ctx_nwarnings(ctx) == nw + 1);
        }
        dyn_linear_destroy(&lin);
        dyn_model_destroy(&m);
    }
    /* spherical joint: two swings at the compound frequency, a free spin */
    dyn_model *m = pendulum(3, mass, l, Jrod, 1e-3, DYN_SPHERICAL, 0.0);
    dyn_linear *lin = linearize(m, 0, NULL);
    if (lin) {
        EXPECT_EQ_INT(lin->nmodes, 3);
        EXPECT(lin->freq_hz[0] == 0.0 && lin->nfree == 1);   /* the free spin */
        EXPECT_NEAR(lin->freq_hz[1], f_rod, 1e-8, 0.0);
        EXPECT_NEAR(lin->freq_hz[2], f_rod, 1e-8, 0.0);
        fprintf(stderr, "spherical rod pendulum: %.3g, %.10f, %.10f Hz (nq %zu, nc %zu, "
                "rank %zu)\n", lin->freq_hz[0], lin->freq_hz[1], lin->freq_hz[2], lin->nq,
                lin->nc, lin->rank);
    }
    dyn_linear_destroy(&lin);
    dyn_model_destroy(&m);
}

/* Free coordinates: a spatial rotor on a revolute about z with its weight
 * along the axis (centre of mass off the axis) has no stiffness at all:
 * 0 Hz exactly (the differences gave -9.7e-9 Hz), no out-of-balance; a
 * planar rod pendulum frozen horizontal has none either (m g a cos(pi/2)),
 * and its weight accelerates it at m g a / J_O (the distance to the
 * balance was infinite). */
static void test_free_rotor(void)
{
    dyn_model *m = NULL;
    EXPECT_OK(ctx, dyn_model_create(&m, 3, ctx));
    dyn_rigid r = {3.0, {0.1, 0.05, 0.02}, 0.0, {0.02, 0.03, 0.04, 0, 0, 0}};
    dyn_pose pose = {{0, 0, 0}, 0.0, {cos(0.25), 0, 0, sin(0.25)}};
    size_t b;
    const double ax[3] = {0, 0, 1}, gz[3] = {0, 0, -gacc};
    int ok = m && dyn_add_rigid(m, "disc", &r, &pose, &b, ctx) == FX_OK &&
             dyn_test_pin(m, b, DYN_REVOLUTE, "spin", ax, NULL, ctx);
    const size_t nw = fx_ctx_nwarnings(ctx);
    dyn_linear *lin = linearized(built(m, ok, gz), ok);
    if (lin) {
        fprintf(stderr, "free rotor: %zu DOF, %.3g Hz, %zu free, distance %.3g, free "
                "acceleration %.3g\n", lin->nmodes, lin->freq_hz[0], lin->nfree,
                lin->residual, lin->free_accel);
        EXPECT_EQ_INT(lin->nmodes, 1);
        EXPECT_EQ_INT(lin->nfree, 1);
        EXPECT(lin->freq_hz[0] == 0.0);
        EXPECT_NEAR(lin->residual, 0.0, 0.0, 1e-12);
        EXPECT(lin->free_accel == 0.0);
        EXPECT(fx_ctx_nwarnings(ctx) == nw);
    }
    dyn_linear_destroy(&lin);
    const double mass = 2.0, l = 0.7, Jc = 0.05, JO = Jc + mass * l * l;
    m = pendulum(2, mass, l, Jc, 0.0, DYN_REVOLUTE, M_PI / 2);
    lin = linearize(m, 0, NULL);
    if (lin) {
        fprintf(stderr, "rod frozen horizontal: %.3g Hz, %zu free, distance %.3g, free "
                "acceleration %.12g (m g a / J_O %.12g)\n", lin->freq_hz[0], lin->nfree,
                lin->residual, lin->free_accel, mass * gacc * l / JO);
        EXPECT_EQ_INT(lin->nfree, 1);
        EXPECT(lin->freq_hz[0] == 0.0);
        EXPECT(lin->residual < 1e-12);
        EXPECT_NEAR(lin->free_accel, mass * gacc * l / JO, 1e-8, 0);
        EXPECT(fx_ctx_nwarnings(ctx) == nw + 1);
    }
    dyn_linear_destroy(&lin);
    dyn_model_destroy(&m);
}

/* A rigid link (uniform, length a2 = 2a, frame at the pivot, along x) on a
 * torsion spring-damper torque -k (q - q0) - c qd. */
static dyn_model *spring_link(double mass, double len, double k, double c, double q0,
                              double pose, double gy)
{
    dyn_model *m = NULL;
    if (dyn_model_create(&m, 2, ctx)) return NULL;
    dyn_rigid r = {mass, {len / 2, 0, 0}, mass * len * len / 12, {0}};
    dyn_pose p = {{0, 0, 0}, pose, {0}};
    size_t b, j;
    const double g[3] = {0, gy, 0};
    char torque[128];
    snprintf(torque, sizeof torque, "-%.17g*(q - %.17g) - %.17g*qd", k, q0, c);
    int ok = dyn_add_rigid(m, "link", &r, &p, &b, ctx) == FX_OK &&
             dyn_test_pin(m, b, DYN_REVOLUTE, "J", NULL, &j, ctx) &&
             dyn_drive_force(m, j, torque, "test", ctx) == FX_OK;
    return built(m, ok, g);
}

static void test_torsion_spring(void)
{
    const double mass = 1.5, len = 0.8, k = 40.0, c = 0.3, J = mass * len * len / 3;
    dyn_model *m = spring_link(mass, len, k, c, 0.0, 0.0, 0.0);
    dyn_linear *lin = linearize(m, 0, NULL);
    const double w = sqrt(k / J), zeta = c / (2 * sqrt(k * J));
    if (lin) {
        EXPECT_NEAR(lin->freq_hz[0], w / (2 * M_PI), 1e-8, 0.0);
        EXPECT_EQ_INT(lin->damped, 1);
        EXPECT_NEAR(lin->zeta[0], zeta, 1e-8, 0.0);
        EXPECT_NEAR(lin->damped_hz[0], w * sqrt(1 - zeta * zeta) / (2 * M_PI), 1e-8, 0.0);
        fprintf(stderr, "torsion spring: %.10f Hz (sqrt(k/J) %.10f), zeta %.10f (c/2sqrt(kJ) "
                "%.10f)\n", lin->freq_hz[0], w / (2 * M_PI), lin->zeta[0], zeta);
    }
    dyn_linear_destroy(&lin);
    dyn_model_destroy(&m);
    /* with gravity and a preload q0 = 0.5: equilibrium by Newton here */
    const double q0 = 0.5, a = len / 2, mga = mass * gacc * a;
    double qs = q0;
    for (int it = 0; it < 50; it++)
        qs -= (-k * (qs - q0) - mga * cos(qs)) / (-k + mga * sin(qs));
    const double w2 = (k - mga * sin(qs)) / J;
    m = spring_link(mass, len, k, 0.0, q0, 0.1, -gacc);
    dyn_sim *s = NULL;
    lin = linearize(m, 1, &s);
    if (lin) {
        EXPECT_NEAR(lin->q[2], qs, 1e-10, 0.0);
        EXPECT_NEAR(lin->freq_hz[0], sqrt(w2) / (2 * M_PI), 1e-8, 0.0);
        EXPECT_EQ_INT(lin->damped, 0);
        fprintf(stderr, "torsion spring under gravity: equilibrium %.12f rad (closed form "
                "%.12f), %.10f Hz vs %.10f Hz\n", lin->q[2], qs, lin->freq_hz[0],
                sqrt(w2) / (2 * M_PI));
    }
    dyn_linear_destroy(&lin);
    dyn_sim_destroy(&s);
    dyn_model_destroy(&m);
}

/* The rigid four-bar of fb_ref (dyn_test_util.h); the crank joint "A1"
 * optionally locked. */
static dyn_model *fourbar(const fb_ref *f, double a2, int lock)
{
    char expr[64];
    snprintf(expr, sizeof expr, "%.17g", a2);
    dyn_test_fb o = {.motion = lock ? expr : NULL};
    return dyn_test_fourbar(f, a2, &o, NULL, ctx);
}

static void test_fourbar(void)
{
    fb_ref f = {0.3, 0.1, 0.35, 0.25, 0.5, 1.2, 0.9, -gacc, 0.0, 0.0, 1.0};
    /* the stable equilibrium: Qg = -dV/da2 changes sign from + to - */
    double a2s = NAN, prev = 0.0;
    const int nscan = 720;
    for (int i = 0; i <= nscan; i++) {
        const double a = 2 * M_PI * i / nscan;
        double I, Qg;
        fb_inertia(&f, a, &I, &Qg);
        if (i > 0 && prev > 0 && Qg <= 0) {
            double lo = a - 2 * M_PI / nscan, hi = a;
            for (int k = 0; k < 100; k++) {
                const double mid = 0.5 * (lo + hi);
                fb_inertia(&f, mid, &I, &Qg);
                if (Qg > 0) lo = mid;
                else hi = mid;
            }
            a2s = 0.5 * (lo + hi);
            break;
        }
        prev = Qg;
    }
    EXPECT(isfinite(a2s));
    double I, Qg, Qp, Qm;
    const double e = 1e-5;
    fb_inertia(&f, a2s, &I, &Qg);
    fb_inertia(&f, a2s + e, &I, &Qp);
    fb_inertia(&f, a2s - e, &I, &Qm);
    fb_inertia(&f, a2s, &I, &Qg);
    const double w2 = -(Qp - Qm) / (2 * e) / I, fref = sqrt(w2) / (2 * M_PI);
    dyn_model *m = fourbar(&f, a2s + 0.15, 0);
    dyn_sim *s = NULL;
    dyn_linear *lin = linearize(m, 1, &s);
    if (lin) {
        size_t jA;
        EXPECT(dyn_joint_find(m, "A1", &jA));
        EXPECT_EQ_INT(lin->nmodes, 1);
        EXPECT_NEAR(lin->q[2], a2s, 1e-8, 0.0);
        EXPECT_NEAR(lin->freq_hz[0], fref, 1e-6, 0.0);
        /* the crank's share of the mode: unit modal mass I(a2) sA^2 = 1 */
        EXPECT_NEAR(fabs(lin->joint_shape[jA]), 1 / sqrt(I), 1e-6, 0.0);
        fprintf(stderr, "hanging four-bar: equilibrium a2 = %.10f (Lagrange %.10f) in %d "
                "iterations; %.10f Hz vs sqrt(-Qg'/I)/2pi %.10f Hz (rel. %.2g); %zu coordinates, "
                "%zu constraints\n", lin->q[2], a2s, lin->eq_iters, lin->freq_hz[0], fref,
                fabs(lin->freq_hz[0] / fref - 1), lin->nq, lin->nc);
    }
    dyn_linear_destroy(&lin);
    dyn_sim_destroy(&s);
    dyn_model_destroy(&m);
    /* the crank locked: no freedom left */
    m = fourbar(&f, a2s, 1);
    dyn_opts o;
    dyn_opts_default(&o);
    if (m) EXPECT_OK(ctx, dyn_sim_create(&s, m, &o, ctx));
    if (s) {
        EXPECT(dyn_linearize(s, NULL, &lin, ctx) == FX_EINVAL);
        char buf[1200];
        fprintf(stderr, "locked four-bar: %s\n",
                fx_status_format(fx_ctx_status(ctx), buf, sizeof buf));
        EXPECT_STR_CONTAINS(fx_ctx_status(ctx)->msg, "no degree of freedom");
        fx_ctx_clear(ctx);
    }
    dyn_sim_destroy(&s);
    dyn_model_destroy(&m);
}

/* ---- flexible ---------------------------------------------------------- */

/* Adds a beam link clamped at its node 1 (frame there) posed at (x, y,
 * angle); points "NAME.a" (node 1) and "NAME.b" (tip). */
static int add_link(dyn_model *m, const char *name, const link_props *lp, double x, double y,
                    double angle, const dyn_flex_opts *fo, size_t *body, size_t *pa, size_t *pb)
{
    red_body *rb = beam_link(lp, ctx);
    if (!rb) return 0;
    dyn_pose pose = {{x, y, 0}, angle, {0}};
    char na[80], nb[80];
    snprintf(na, sizeof na, "%s.a", name);
    snprintf(nb, sizeof nb, "%s.b", name);
    int ok = dyn_add_flexible(m, name, &rb, fo, &pose, body, ctx) == FX_OK;
    ok = ok && dyn_add_node_point(m, *body, na, 1, pa, ctx) == FX_OK;
    ok = ok && dyn_add_node_point(m, *body, nb, lp->nel + 1, pb, ctx) == FX_OK;
    return ok;
}

static void test_cantilever(void)
{
    link_props lp = {0.5, 7.1e10, 40e-6, 9e-9, 2770, 12, 8};
    /* the body's own clamped frequencies: its CB model with node 1 fixed */
    red_body *rb = beam_link(&lp, ctx);
    EXPECT(rb != NULL);
    if (!rb) {
        report();
        return;
    }
    unsigned char *fixed = calloc(rb->n, 1);
    for (size_t k = 0; k < rb->nb; k++) fixed[k] = rb->bnode[k] == 1;
    size_t nfree = 0;
    double *lam = NULL, *Q = NULL;
    EXPECT_OK(ctx, red_body_modes(rb, rb->nm, fixed, &nfree, &lam, &Q, ctx));
    red_body_destroy(&rb);
    free(fixed);
    free(Q);
    const double EI = lp.E * lp.I, rA = lp.rho * lp.A;
    const double beta[3] = {1.87510406871196, 4.69409113297418, 7.85475743823761};
    dyn_flex_opts fo = {0};
    fo.ref = DYN_REF_CLAMPED;
    fo.node_a = 1;
    for (int damped = 0; damped <= 1; damped++) {
        if (damped) {
            fo.damping = DYN_DAMP_RAYLEIGH;
            fo.alpha = 3.0;
            fo.beta = 2e-5;
        }
        dyn_model *m = NULL;
        EXPECT_OK(ctx, dyn_model_create(&m, 2, ctx));
        size_t b, pa, pb, pg;
        const double z[3] = {0.2, -0.1, 0};
        int ok = add_link(m, "beam", &lp, z[0], z[1], 0.7, &fo, &b, &pa, &pb);
        ok = ok && dyn_add_point(m, 0, "wall", z, &pg, ctx) == FX_OK;
        ok = ok && dyn_add_joint(m, DYN_FIXED, "clamp", pg, pa, NULL, NULL, ctx) == FX_OK;
        EXPECT(ok);
        dyn_linear *lin = ok ? linearize(m, 0, NULL) : NULL;
        EXPECT(lin != NULL);
        if (lin && lam) {
            EXPECT_EQ_INT(lin->nmodes, nfree);
            double worst = 0.0;
            for (size_t k = 0; k < nfree && k < lin->nmodes; k++) {
                const double fr = sqrt(lam[k]) / (2 * M_PI);
                worst = fmax(worst, fabs(lin->freq_hz[k] / fr - 1));
            }
            EXPECT_NEAR(worst, 0.0, 0.0, 1e-9);
            for (int k = 0; k < 3; k++) {
                /* the nearest linearised frequency: axial modes lie between */
                const double feb = beta[k] * beta[k] * sqrt(EI / (rA * pow(lp.L, 4))) / (2 * M_PI);
                size_t near = 0;
                for (size_t i = 1; i < lin->nmodes; i++)
                    if (fabs(lin->freq_hz[i] - feb) < fabs(lin->freq_hz[near] - feb)) near = i;
                EXPECT_NEAR(lin->freq_hz[near], feb, 1e-3, 0.0);
                if (!damped)
                    fprintf(stderr, "cantilever bending mode %d (linearised mode %zu): %.6f Hz, "
                            "reduced body %.6f Hz, Euler-Bernoulli %.6f Hz\n", k + 1, near + 1,
                            lin->freq_hz[near], sqrt(lam[near]) / (2 * M_PI), feb);
            }
            for (size_t k = 0; damped && k < lin->nmodes; k++) {
                const double w = 2 * M_PI * lin->freq_hz[k];
                const double zr = fo.alpha / (2 * w) + fo.beta * w / 2;
                /* overdamped modes (zeta > 1) from their pair of real roots */
                if (zr < 0.3 || zr > 1.05) EXPECT_NEAR(lin->zeta[k], zr, 1e-7, 0.0);
                if (zr > 1.05) EXPECT_NEAR(lin->damped_hz[k], 0.0, 0.0, 0.0);
                if (k < 3 || k == lin->nmodes - 1)
                    fprintf(stderr, "cantilever mode %zu, Rayleigh (%g, %g): zeta %.8f vs "
                            "alpha/2w + beta w/2 %.8f\n", k + 1, fo.alpha, fo.beta,
                            lin->zeta[k], fo.alpha / (2 * w) + fo.beta * w / 2);
            }
            if (!damped)
                fprintf(stderr, "cantilever: %zu modes, largest deviation from the body's own "
                        "clamped frequencies %.2g\n", lin->nmodes, worst);
        }
        dyn_linear_destroy(&lin);
        dyn_model_destroy(&m);
    }
    free(lam);
}

/* Full FE model of the L frame: nel beams along x from (0, 0) to (L1, 0),
 * nel beams along y from there to (L1, L2), clamped at node 1; its lowest
 * frequencies by a dense generalized eigenproblem. */
/* Every natural frequency (Hz) of a full FE model, by a dense LAPACK
 * solve of its K and M; NULL on failure. */
static double *fe_frequencies(const fe_model *m, size_t *nfreq)
{
    fe_system *sys = NULL;
    double *K = NULL, *M = NULL, *w = NULL;
    fe_assemble_opts ao = {FE_MASS_CONSISTENT, 0, NULL};
    if (fe_assemble(m, &ao, &sys, ctx) || fx_sparse_to_dense(fe_system_K(sys), &K, ctx) ||
        fx_sparse_to_dense(fe_system_M(sys), &M, ctx))
        goto done;
    const size_t n = fe_system_ndof(sys);
    w = calloc(n, sizeof *w);
    if (!w || fx_dense_sygv(n, K, n, M, n, w, ctx)) {
        free(w);
        w = NULL;
        goto done;
    }
    for (size_t k = 0; k < n; k++) w[k] = sqrt(w[k]) / (2 * M_PI);
    *nfreq = n;
done:
    free(K);
    free(M);
    fe_system_destroy(&sys, ctx);
    return w;
}

static double *frame_fe(const link_props *a, const link_props *b, size_t *nfreq)
{
    fe_model *m = NULL;
    double *w = NULL;
    if (fe_model_create(&m, 2, ctx)) goto done;
    int ok = 1;
    for (int k = 0; k <= a->nel; k++)
        ok &= fe_model_add_node(m, k + 1, a->L * k / a->nel, 0, 0, ctx) == FX_OK;
    for (int k = 1; k <= b->nel; k++)
        ok &= fe_model_add_node(m, a->nel + 1 + k, a->L, b->L * k / b->nel, 0, ctx) == FX_OK;
    const link_props *lp[2] = {a, b};
    for (int s = 0; s < 2; s++) {
        fe_material mat = {s ? "m1" : "m0", lp[s]->E, 0.3, lp[s]->rho};
        fe_section sec = {.name = s ? "s1" : "s0"};
        int im, is;
        ok &= fe_model_add_material(m, &mat, &im, ctx) == FX_OK;
        sec.kind = FE_SEC_BEAM;
        sec.material = im;
        sec.area = lp[s]->A;
        sec.Iz = sec.Iy = lp[s]->I;
        sec.J = 2 * lp[s]->I;
        ok &= fe_model_add_section(m, &sec, &is, ctx) == FX_OK;
        for (int e = 0; e < lp[s]->nel; e++) {
            const long n0 = s == 0 ? e + 1 : a->nel + 1 + e;
            const long nodes[2] = {n0, n0 + 1};
            ok &= fe_model_add_element(m, 100 * s + e + 1, FE_BEAM2, nodes, is, ctx) == FX_OK;
        }
    }
    ok &= fe_model_add_spc(m, 1, FE_DOFS_ALL, ctx) == FX_OK;
    if (ok) w = fe_frequencies(m, nfreq);
done:
    if (fx_ctx_code(ctx)) report();
    fe_model_destroy(&m);
    return w;
}

/* Two reduced links joined at a locked joint (fixed) at right angles,
 * clamped to ground at the first link's root. */
static dyn_linear *frame_dyn(const link_props *a, const link_props *b)
{
    dyn_model *m = NULL;
    if (dyn_model_create(&m, 2, ctx)) return NULL;
    dyn_flex_opts fo = {0};
    fo.ref = DYN_REF_CLAMPED;
    fo.node_a = 1;
    size_t b1, b2, p1a, p1b, p2a, p2b, pg;
    const double z[3] = {0, 0, 0};
    int ok = add_link(m, "lower", a, 0, 0, 0, &fo, &b1, &p1a, &p1b);
    ok = ok && add_link(m, "upper", b, a->L, 0, M_PI / 2, &fo, &b2, &p2a, &p2b);
    ok = ok && dyn_add_point(m, 0, "base", z, &pg, ctx) == FX_OK;
    ok = ok && dyn_add_joint(m, DYN_FIXED, "shoulder", pg, p1a, NULL, NULL, ctx) == FX_OK;
    ok = ok && dyn_add_joint(m, DYN_FIXED, "elbow", p1b, p2a, NULL, NULL, ctx) == FX_OK;
    return linearized(m, ok);
}

static void test_frame(void)
{
    link_props a = {0.6, 7.0e10, 2.3e-3, 6.39e-6, 2700, 8, 21};
    link_props b = {0.5, 7.0e10, 1.6e-3, 3.0e-6, 2700, 8, 21};
    size_t nfe = 0;
    double *ffe = frame_fe(&a, &b, &nfe);
    EXPECT(ffe != NULL);
    if (!ffe) return;
    /* every fixed-interface mode kept (3 (nel - 1) = 21): exact */
    dyn_linear *lin = frame_dyn(&a, &b);
    EXPECT(lin != NULL);
    if (lin) {
        EXPECT_EQ_INT(lin->nmodes, nfe);
        double worst = 0.0;
        for (size_t k = 0; k < 8 && k < lin->nmodes; k++)
            worst = fmax(worst, fabs(lin->freq_hz[k] / ffe[k] - 1));
        EXPECT_NEAR(worst, 0.0, 0.0, 1e-8);
        fprintf(stderr, "L frame, all fixed-interface modes: %zu DOFs (full FE %zu), lowest "
                "frequencies %.4f %.4f %.4f %.4f Hz, largest deviation from the full FE over 8 "
                "modes %.2g\n", lin->nmodes, nfe, lin->freq_hz[0], lin->freq_hz[1],
                lin->freq_hz[2], lin->freq_hz[3], worst);
    }
    dyn_linear_destroy(&lin);
    /* four fixed-interface modes per link: the truncation error */
    a.nmodes = b.nmodes = 4;
    lin = frame_dyn(&a, &b);
    EXPECT(lin != NULL);
    if (lin) {
        double dev[4];
        for (int k = 0; k < 4; k++) {
            dev[k] = lin->freq_hz[k] / ffe[k] - 1;
            EXPECT(dev[k] > -1e-10);   /* the reduced model is stiffer (Rayleigh-Ritz) */
            EXPECT_NEAR(dev[k], 0.0, 0.0, 1e-3);
        }
        fprintf(stderr, "L frame, 4 modes per link: %zu DOFs; deviations %.2g %.2g %.2g %.2g "
                "(full FE %.4f %.4f %.4f %.4f Hz)\n", lin->nmodes, dev[0], dev[1], dev[2],
                dev[3], ffe[0], ffe[1], ffe[2], ffe[3]);
    }
    dyn_linear_destroy(&lin);
    free(ffe);
}

/* ---- spatial: a 3D beam L frame ------------------------------------------ */
typedef struct beam3 {
    double L, E, rho, A, Iy, Iz, J;
    int nel;
} beam3;

/* Adds beam3 b's nodes (ids from id0, along `dir` from x0) and elements
 * (local y along `yv`) to a 3D model. */
static int beam3_mesh(fe_model *m, const beam3 *b, long id0, const double x0[3],
                      const double dir[3], const double yv[3], int first_node)
{
    int ok = 1;
    for (int k = first_node ? 0 : 1; k <= b->nel; k++) {
        const double s = b->L * k / b->nel;
        ok &= fe_model_add_node(m, id0 + k, x0[0] + s * dir[0], x0[1] + s * dir[1],
                                x0[2] + s * dir[2], ctx) == FX_OK;
    }
    char mname[32], sname[32];
    snprintf(mname, sizeof mname, "m%ld", id0);
    snprintf(sname, sizeof sname, "s%ld", id0);
    fe_material mat = {mname, b->E, 0.3, b->rho};
    fe_section sec = {.name = sname};
    int im, is;
    ok &= fe_model_add_material(m, &mat, &im, ctx) == FX_OK;
    sec.kind = FE_SEC_BEAM;
    sec.material = im;
    sec.area = b->A;
    sec.Iy = b->Iy;
    sec.Iz = b->Iz;
    sec.J = b->J;
    memcpy(sec.orient, yv, sizeof sec.orient);
    ok &= fe_model_add_section(m, &sec, &is, ctx) == FX_OK;
    for (int e = 0; e < b->nel; e++) {
        const long nodes[2] = {id0 + e, id0 + e + 1};
        ok &= fe_model_add_element(m, id0 + e, FE_BEAM2, nodes, is, ctx) == FX_OK;
    }
    return ok;
}

/* A 3D beam link along x, reduced with both end nodes (all six DOFs) as
 * the interface and nmodes fixed-interface modes. */
static red_body *beam3_link(const beam3 *b, size_t nmodes)
{
    fe_model *m = NULL;
    red_body *body = NULL;
    const double o[3] = {0, 0, 0}, ex[3] = {1, 0, 0}, ey[3] = {0, 1, 0};
    red_opts ro = {0};
    ro.nmodes = nmodes;
    if (!fe_model_create(&m, 3, ctx) && beam3_mesh(m, b, 1, o, ex, ey, 1))
        body = beam_ends_body(m, b->nel + 1, &ro, ctx);
    if (fx_ctx_code(ctx)) report();
    fe_model_destroy(&m);
    return body;
}

/* Full FE model of the spatial L frame (a along x from the origin, b along
 * y from its tip, b's local y along -x: a's turned by 90 degrees about z),
 * clamped at node 1: the lowest frequencies (dense). */
static double *frame3_fe(const beam3 *a, const beam3 *b, size_t *nfreq)
{
    fe_model *m = NULL;
    double *w = NULL;
    const double o[3] = {0, 0, 0}, ex[3] = {1, 0, 0}, ey[3] = {0, 1, 0}, mx[3] = {-1, 0, 0};
    const double tip[3] = {a->L, 0, 0};
    if (fe_model_create(&m, 3, ctx)) goto done;
    int ok = beam3_mesh(m, a, 1, o, ex, ey, 1);
    ok = ok && beam3_mesh(m, b, 1 + a->nel, tip, ey, mx, 0);
    ok = ok && fe_model_add_spc(m, 1, FE_DOFS_ALL, ctx) == FX_OK;
    if (ok) w = fe_frequencies(m, nfreq);
done:
    if (fx_ctx_code(ctx)) report();
    fe_model_destroy(&m);
    return w;
}

/* The same frame as two reduced links in space: clamped frames, a fixed
 * joint to ground and a locked elbow (a revolute about z held by a constant
 * prescribed motion, or a fixed joint). */
static dyn_linear *frame3_dyn(const beam3 *a, const beam3 *b, size_t nmodes, int revolute)
{
    dyn_model *m = NULL;
    if (dyn_model_create(&m, 3, ctx)) return NULL;
    dyn_flex_opts fo = {0};
    fo.ref = DYN_REF_CLAMPED;
    fo.node_a = 1;
    red_body *ra = beam3_link(a, nmodes), *rb = beam3_link(b, nmodes);
    size_t b1 = 0, b2 = 0, p1a, p1b, p2a, pg, jel;
    const double z[3] = {0, 0, 0}, ax[3] = {0, 0, 1};
    dyn_pose pa = {{0, 0, 0}, 0, {1, 0, 0, 0}};
    dyn_pose pb = {{a->L, 0, 0}, 0, {cos(M_PI / 4), 0, 0, sin(M_PI / 4)}};
    int ok = ra && rb;
    if (ok) ok = dyn_add_flexible(m, "lower", &ra, &fo, &pa, &b1, ctx) == FX_OK;
    if (ok) ok = dyn_add_flexible(m, "upper", &rb, &fo, &pb, &b2, ctx) == FX_OK;
    red_body_destroy(&ra);
    red_body_destroy(&rb);
    ok = ok && dyn_add_node_point(m, b1, "lower.a", 1, &p1a, ctx) == FX_OK;
    ok = ok && dyn_add_node_point(m, b1, "lower.b", a->nel + 1, &p1b, ctx) == FX_OK;
    ok = ok && dyn_add_node_point(m, b2, "upper.a", 1, &p2a, ctx) == FX_OK;
    ok = ok && dyn_add_point(m, 0, "base", z, &pg, ctx) == FX_OK;
    ok = ok && dyn_add_joint(m, DYN_FIXED, "shoulder", pg, p1a, NULL, NULL, ctx) == FX_OK;
    if (revolute) {
        ok = ok && dyn_add_joint(m, DYN_REVOLUTE, "elbow", p1b, p2a, ax, &jel, ctx) == FX_OK;
        ok = ok && dyn_drive_motion(m, jel, "0", "test", ctx) == FX_OK;
    } else {
        ok = ok && dyn_add_joint(m, DYN_FIXED, "elbow", p1b, p2a, NULL, NULL, ctx) == FX_OK;
    }
    return linearized(m, ok);
}

static void test_frame3(void)
{
    /* seed 002's upper-arm box section (0.1 x 0.14 m, 5 mm wall) and a
     * stockier lower arm */
    const beam3 a = {0.45, 7.0e10, 2700, 2.9e-3, 6.0e-6, 1.05e-5, 1.1e-5, 6};
    const beam3 b = {0.5, 7.0e10, 2700, 2.3e-3, 3.77e-6, 6.39e-6, 7.15e-6, 6};
    size_t nfe = 0;
    double *ffe = frame3_fe(&a, &b, &nfe);
    EXPECT(ffe != NULL);
    if (!ffe) return;
    const size_t all = 6 * (size_t)(a.nel - 1);
    for (int rev = 0; rev <= 1; rev++) {
        dyn_linear *lin = frame3_dyn(&a, &b, all, rev);
        EXPECT(lin != NULL);
        if (lin) {
            EXPECT_EQ_INT(lin->nmodes, nfe);
            double worst = 0.0;
            for (size_t k = 0; k < 10 && k < lin->nmodes; k++)
                worst = fmax(worst, fabs(lin->freq_hz[k] / ffe[k] - 1));
            EXPECT_NEAR(worst, 0.0, 0.0, 1e-8);
            fprintf(stderr, "spatial L frame (elbow %s), all fixed-interface modes: %zu DOFs "
                    "(full FE %zu; %zu coordinates, %zu constraints), %.4f %.4f %.4f %.4f Hz, "
                    "largest deviation over 10 modes %.2g\n",
                    rev ? "a revolute locked by a motion" : "a fixed joint", lin->nmodes, nfe, lin->nq,
                    lin->nc, lin->freq_hz[0], lin->freq_hz[1], lin->freq_hz[2],
                    lin->freq_hz[3], worst);
        }
        dyn_linear_destroy(&lin);
    }
    dyn_linear *lin = frame3_dyn(&a, &b, 4, 0);
    EXPECT(lin != NULL);
    if (lin) {
        double worst = 0.0;
        for (size_t k = 0; k < 6; k++) {
            const double d = lin->freq_hz[k] / ffe[k] - 1;
            EXPECT(d > -1e-10);
            worst = fmax(worst, d);
        }
        EXPECT_NEAR(worst, 0.0, 0.0, 1e-2);
        fprintf(stderr, "spatial L frame, 4 modes per link: %zu DOFs, largest deviation over 6 "
                "modes %.2g\n", lin->nmodes, worst);
    }
    dyn_linear_destroy(&lin);
    free(ffe);
}

/* ---- a rigid DH arm on flexible joints ----------------------------------
 * The IRb6-like arm of tests/dyn/test_dyn_arm.c from a study file: base
 * locked, shoulder and elbow flexible joints (motors locked, springs k and
 * dampers c in series), gravity -z.  Reference, derived here in joint
 * coordinates: DH forward kinematics T_0i(th) (standard DH, 4 x 4 products),
 * M_jk = sum_i m_i dc_i/dth_j . dc_i/dth_k + w_ij' R_0i I_i R_0i' w_ik (w_ij
 * the axis z_(j-1) of joint j for j <= i), V = sum_i m_i g z_ci, the
 * equilibrium k (th_m - th) = dV/dth by Newton, K = diag(k) + Hess V, and the
 * frequencies and damping ratios of the 2-DOF system by LAPACK dgeev on
 * [0 I; -M^-1 K -M^-1 C] (derivatives by central differences). */
static const double arm_dh[3][4] = {{0, M_PI / 2, 0.7, 0.2}, {0.45, 0, 0, 1.2},
                                    {0.6, 0, 0, -1.9}};
static const double arm_m[3] = {20, 7.26, 10.79};
static const double arm_com[3][3] = {{0, -0.2, 0}, {-0.245, 0.01, 0.005}, {-0.312, 0, 0}};
static const double arm_I[3][3] = {{0.5, 0.3, 0.5}, {0.0598, 0.306, 0.306},
                                   {0.0313, 1.12, 1.12}};
static const double arm_k[2] = {5.4e4, 2.8e4}, arm_c[2] = {61, 32};

/* Frames 0..3 of the arm at joint angles th (base, shoulder, elbow). */
static void arm_fk(const double th[3], double T[4][4][4])
{
    memset(T[0], 0, sizeof T[0]);
    for (int i = 0; i < 4; i++) T[0][i][i] = 1.0;
    for (int l = 0; l < 3; l++) {
        const double a = arm_dh[l][0], al = arm_dh[l][1], d = arm_dh[l][2];
        const double ct = cos(th[l]), st = sin(th[l]), ca = cos(al), sa = sin(al);
        const double A[4][4] = {{ct, -st * ca, st * sa, a * ct},
                                {st, ct * ca, -ct * sa, a * st},
                                {0, sa, ca, d},
                                {0, 0, 0, 1}};
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 4; j++) {
                double v = 0.0;
                for (int k = 0; k < 4; k++) v += T[l][i][k] * A[k][j];
                T[l + 1][i][j] = v;
            }
    }
}

static void arm_com_world(const double th[3], int link, double c[3])
{
    double T[4][4][4];
    arm_fk(th, T);
    for (int i = 0; i < 3; i++) {
        c[i] = T[link + 1][i][3];
        for (int j = 0; j < 3; j++) c[i] += T[link + 1][i][j] * arm_com[link][j];
    }
}

static double arm_V(const double th[3])
{
    double V = 0.0, c[3];
    for (int l = 0; l < 3; l++) {
        arm_com_world(th, l, c);
        V += arm_m[l] * gacc * c[2];
    }
    return V;
}

/* M (2 x 2 over shoulder, elbow), dV and Hess V at th. */
static void arm_mats(const double th[3], double M[4], double dV[2], double H[4])
{
    const double e = 1e-6, eh = 1e-4;
    double T[4][4][4];
    arm_fk(th, T);
    memset(M, 0, 4 * sizeof *M);
    for (int l = 1; l < 3; l++) {
        double dc[2][3];
        for (int j = 0; j < 2; j++) {
            double tp[3] = {th[0], th[1], th[2]}, tm[3] = {th[0], th[1], th[2]}, cp[3], cm[3];
            tp[1 + j] += e;
            tm[1 + j] -= e;
            arm_com_world(tp, l, cp);
            arm_com_world(tm, l, cm);
            for (int i = 0; i < 3; i++) dc[j][i] = (cp[i] - cm[i]) / (2 * e);
        }
        /* world inertia R I R' and the joint axes z_(j) of joints 2, 3 */
        double Iw[3][3];
        for (int i = 0; i < 3; i++)
            for (int k = 0; k < 3; k++) {
                Iw[i][k] = 0.0;
                for (int q = 0; q < 3; q++)
                    Iw[i][k] += T[l + 1][i][q] * arm_I[l][q] * T[l + 1][k][q];
            }
        for (int j = 0; j < 2; j++)
            for (int k = 0; k < 2; k++) {
                double v = arm_m[l] * (dc[j][0] * dc[k][0] + dc[j][1] * dc[k][1] +
                                       dc[j][2] * dc[k][2]);
                if (j + 1 <= l && k + 1 <= l) {
                    const double zj[3] = {T[j + 1][0][2], T[j + 1][1][2], T[j + 1][2][2]};
                    const double zk[3] = {T[k + 1][0][2], T[k + 1][1][2], T[k + 1][2][2]};
                    for (int i = 0; i < 3; i++)
                        for (int q = 0; q < 3; q++) v += zj[i] * Iw[i][q] * zk[q];
                }
                M[j + 2 * k] += v;
            }
    }
    for (int j = 0; j < 2; j++) {
        double tp[3] = {th[0], th[1], th[2]}, tm[3] = {th[0], th[1], th[2]};
        tp[1 + j] += e;
        tm[1 + j] -= e;
        dV[j] = (arm_V(tp) - arm_V(tm)) / (2 * e);
    }
    for (int j = 0; j < 2; j++)
        for (int k = 0; k < 2; k++) {
            double t[4][3];
            for (int q = 0; q < 4; q++) {
                t[q][0] = th[0];
                t[q][1] = th[1];
                t[q][2] = th[2];
            }
            t[0][1 + j] += eh; t[0][1 + k] += eh;
            t[1][1 + j] += eh; t[1][1 + k] -= eh;
            t[2][1 + j] -= eh; t[2][1 + k] += eh;
            t[3][1 + j] -= eh; t[3][1 + k] -= eh;
            H[j + 2 * k] = (arm_V(t[0]) - arm_V(t[1]) - arm_V(t[2]) + arm_V(t[3])) /
                           (4 * eh * eh);
        }
}

static void test_dh_arm_flexible_joints(void)
{
    char text[4096];
    snprintf(text, sizeof text,
             "title: IRb6-like arm on flexible joints\n"
             "dim: 3\n"
             "arm:\n"
             "  dh: [[0, 1.5707963267948966, 0.7, 0.2], [0.45, 0, 0, 1.2], [0.6, 0, 0, -1.9]]\n"
             "  joints: [base, shoulder, elbow]\n"
             "  links:\n"
             "    - {name: column, mass: 20, com: [0, -0.2, 0], inertia: [0.5, 0.3, 0.5]}\n"
             "    - {name: lower, mass: 7.26, com: [-0.245, 0.01, 0.005], inertia: [0.0598, "
             "0.306, 0.306]}\n"
             "    - {name: upper, mass: 10.79, com: [-0.312, 0, 0], inertia: [0.0313, 1.12, "
             "1.12]}\n"
             "gravity: [0, 0, -9.81]\n"
             "drivers:\n"
             "  - {joint: base, motion: \"0.2\"}\n"
             "  - {joint: shoulder, motion: \"1.2\", stiffness: %.17g, damping: %.17g}\n"
             "  - {joint: elbow, motion: \"-1.9\", stiffness: %.17g, damping: %.17g}\n"
             "analysis: {t_end: 0.1, step: 0.001}\n",
             arm_k[0], arm_c[0], arm_k[1], arm_c[1]);
    const char *path = "dyn_linear_arm.yaml";
    FILE *f = fopen(path, "w");
    EXPECT(f != NULL);
    if (!f) return;
    fputs(text, f);
    fclose(f);
    dyn_study *st = NULL;
    EXPECT_OK(ctx, dyn_study_read(path, &st, ctx));
    if (!st) return;
    /* reference: equilibrium, M, K, C in (shoulder, elbow) */
    double th[3] = {0.2, 1.2, -1.9}, M[4], dV[2], H[4];
    for (int it = 0; it < 30; it++) {
        arm_mats(th, M, dV, H);
        /* r = k (thm - th) - dV, dr/dth = -(diag k + H) */
        const double r[2] = {arm_k[0] * (1.2 - th[1]) - dV[0], arm_k[1] * (-1.9 - th[2]) - dV[1]};
        const double A[4] = {arm_k[0] + H[0], H[1], H[2], arm_k[1] + H[3]};
        const double det = A[0] * A[3] - A[1] * A[2];
        th[1] += (A[3] * r[0] - A[2] * r[1]) / det;
        th[2] += (-A[1] * r[0] + A[0] * r[1]) / det;
    }
    arm_mats(th, M, dV, H);
    const double K[4] = {arm_k[0] + H[0], H[1], H[2], arm_k[1] + H[3]};
    const double detM = M[0] * M[3] - M[1] * M[2];
    const double Mi[4] = {M[3] / detM, -M[1] / detM, -M[2] / detM, M[0] / detM};
    double S[16] = {0}, wr[4], wi[4];
    S[0 + 4 * 2] = S[1 + 4 * 3] = 1.0;
    for (int i = 0; i < 2; i++)
        for (int j = 0; j < 2; j++) {
            double mk = 0.0, mc = 0.0;
            for (int q = 0; q < 2; q++) {
                mk += Mi[i + 2 * q] * K[q + 2 * j];
                mc += Mi[i + 2 * q] * (q == j ? arm_c[j] : 0.0);
            }
            S[(2 + i) + 4 * j] = -mk;
            S[(2 + i) + 4 * (2 + j)] = -mc;
        }
    EXPECT(LAPACKE_dgeev(LAPACK_COL_MAJOR, 'N', 'N', 4, S, 4, wr, wi, NULL, 1, NULL, 1) == 0);
    double fref[2], zref[2];
    int nr = 0;
    for (int k = 0; k < 4 && nr < 2; k++)
        if (wi[k] > 0) {
            fref[nr] = hypot(wr[k], wi[k]) / (2 * M_PI);
            zref[nr] = -wr[k] / hypot(wr[k], wi[k]);
            nr++;
        }
    EXPECT_EQ_INT(nr, 2);
    if (nr == 2 && fref[0] > fref[1]) {
        double t = fref[0]; fref[0] = fref[1]; fref[1] = t;
        t = zref[0]; zref[0] = zref[1]; zref[1] = t;
    }
    /* undamped reference: det(K - w^2 M) = 0 */
    const double qa = detM, qb = -(K[0] * M[3] + K[3] * M[0] - K[1] * M[2] - K[2] * M[1]);
    const double qc = K[0] * K[3] - K[1] * K[2], disc = sqrt(qb * qb - 4 * qa * qc);
    const double fu[2] = {sqrt((-qb - disc) / (2 * qa)) / (2 * M_PI),
                          sqrt((-qb + disc) / (2 * qa)) / (2 * M_PI)};
    dyn_model *m = dyn_study_model(st);
    dyn_sim *s = NULL;
    dyn_linear *lin = NULL;
    dyn_lin_opts lo;
    dyn_lin_opts_default(&lo);
    lo.equilibrium = 1;
    EXPECT_OK(ctx, dyn_sim_create(&s, m, dyn_study_opts(st), ctx));
    if (s) EXPECT_OK(ctx, dyn_linearize(s, &lo, &lin, ctx));
    if (lin && nr == 2) {
        EXPECT_EQ_INT(lin->nmodes, 2);
        for (int k = 0; k < 2; k++) {
            EXPECT_NEAR(lin->freq_hz[k], fu[k], 1e-6, 0.0);
            EXPECT_NEAR(lin->zeta[k], zref[k], 1e-5, 0.0);
            const double fd = fref[k] * sqrt(1 - zref[k] * zref[k]);
            EXPECT_NEAR(lin->damped_hz[k], fd, 1e-6, 0.0);
        }
        fprintf(stderr, "DH arm on flexible joints (k %.3g, %.3g N m/rad; c %g, %g), gravity: "
                "equilibrium sag %.3g, %.3g rad; %.6f %.6f Hz vs 2-DOF Lagrange %.6f %.6f Hz; "
                "zeta %.6f %.6f vs %.6f %.6f\n", arm_k[0], arm_k[1], arm_c[0], arm_c[1],
                th[1] - 1.2, th[2] + 1.9, lin->freq_hz[0], lin->freq_hz[1], fu[0], fu[1],
                lin->zeta[0], lin->zeta[1], zref[0], zref[1]);
    }
    dyn_linear_destroy(&lin);
    dyn_sim_destroy(&s);
    dyn_study_destroy(&st);
    remove(path);
}

int main(void)
{
    ctx = fx_ctx_create();
    fx_ctx_set_verbosity(ctx, FX_LOG_ERROR);
    test_pendulums();
    test_free_rotor();
    test_torsion_spring();
    test_fourbar();
    test_cantilever();
    test_frame();
    test_frame3();
    test_dh_arm_flexible_joints();
    fx_ctx_destroy(&ctx);
    return fx_test_done("test_dyn_linear");
}
