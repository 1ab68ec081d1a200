/* Geometric stiffening from interface loads (the body file's geometric/Kb,
 * dyn_model.c; the interface points' foreshortening in dyn_body2.c): an
 * axially loaded pinned link.  A uniform steel
 * beam (L 1 m, 10 x 10 mm: A 1e-4 m^2, I 8.333e-10 m^4; 16 B23) reduced
 * with both end nodes as its interface and 10 fixed-interface modes, in a
 * pinned frame with its lowest 4 modes (bending only), is pinned to the
 * ground at A and at B to a slider on a prismatic joint along the link; a
 * force P on the slider (compression) reaches B through the joint, so the
 * axial load is a joint reaction.  The small oscillations about that
 * state (dyn_linearize) against the closed form of a pinned-pinned Euler
 * column under an axial load, independent of fe and reduce:
 *   f1(P)^2 = f1(0)^2 (1 - P / P_E),   P_E = pi^2 E I / L^2,
 *   f1(0) = (pi / L)^2 sqrt(E I / rho A) / 2 pi
 * (the mode shape sin(pi x / L) is both the vibration and the buckling
 * mode), so the lowest frequency goes to zero as P -> P_E and is unstable
 * beyond; tension raises it.  The reduced model is a Ritz model of 16
 * cubic elements: f1(0) and the load at which f1 = 0 are within 1e-5 of
 * the closed forms (measured 1.0e-6 and 2e-6), f^2 / f0^2 within 1e-5 of
 * 1 - P / P_E (measured 2e-6) from -0.5 to 0.99 P_E, negative at 1.05 P_E.
 * The same load as a point force at B gives the same frequency (the
 * point-force path), `stiffening: off` none of the change, and a
 * simulation at 0.5 P_E (the joint load through the current multipliers)
 * oscillates at the closed form's f1(0) / sqrt 2 within 2e-3 (measured
 * 8e-5) and keeps its energy T + U + P x_slider: the load works on the
 * foreshortening, so the stiffened system is conservative (max |dE| /
 * max T below 1e-7, measured 1.4e-8).  The same link as a spatial body
 * (B31 beams, spherical joints; dyn_flex3.c's foreshortening): f1(0) and
 * f^2 / f0^2 at 0.5 P_E to 1e-5 for the y and z pair, simulated to 2e-3,
 * its energy below 1e-7 (measured 1.4e-8).  Pulled at one end and
 * accelerating on two sliders, the axial force rises along the link;
 * the stiffening takes the mean of the ends' (a pinned frame's two unit
 * load cases), and the frequency is Rayleigh's with the mean force within
 * 2e-3 (measured 9e-5; with the force of the pulled end alone it would be
 * 4 % higher). */
#include "dyn_test_util.h"
#include "flexcms/reduce.h"

static const double LL = 1.0, EE = 2.1e11, AA = 1e-4, II = 1e-8 / 12, RHO = 7850;
enum { NEL = 16 };

static red_body *link_body(int dim, fx_ctx *ctx)
{
    fe_model *m = NULL;
    fe_system *sys = NULL;
    red_cb *cb = NULL;
    red_body *b = NULL;
    fx_idx *beq = NULL;
    size_t nb = 0;
    EXPECT_OK(ctx, fe_model_create(&m, dim, ctx));
    fe_material mat = {"steel", EE, 0.3, RHO};
    int im, is;
    EXPECT_OK(ctx, fe_model_add_material(m, &mat, &im, ctx));
    fe_section sec = {.name = "s", .kind = FE_SEC_BEAM, .material = im, .area = AA, .Iz = II,
                      .Iy = II, .J = 2 * II, .orient = {0, 1, 0}};
    EXPECT_OK(ctx, fe_model_add_section(m, &sec, &is, ctx));
    for (int k = 0; k <= NEL; k++)
        EXPECT_OK(ctx, fe_model_add_node(m, k + 1, LL * k / NEL, 0, 0, ctx));
    for (int e = 0; e < NEL; e++) {
        const long nodes[2] = {e + 1, e + 2};
        EXPECT_OK(ctx, fe_model_add_element(m, e + 1, FE_BEAM2, nodes, is, ctx));
    }
    char tip[32];
    snprintf(tip, sizeof tip, "%d", NEL + 1);
    const char *spec[2] = {"1", tip};
    EXPECT_OK(ctx, fe_assemble(m, NULL, &sys, ctx));
    if (sys) EXPECT_OK(ctx, red_select_dofs(sys, spec, 2, "interface", &beq, &nb, ctx));
    red_opts o = {.nmodes = 10};
    if (beq) EXPECT_OK(ctx, red_cb_create(&cb, sys, beq, nb, &o, ctx));
    if (cb) b = red_cb_take_body(cb);
    red_cb_destroy(&cb, ctx);
    free(beq);
    fe_system_destroy(&sys, ctx);
    fe_model_destroy(&m);
    return b;
}

/* The frequency of elastic coordinate o of m simulated at h = T / 200
 * over 8 periods T, from its zero crossings; with drift, the largest
 * error of the energy T + U + P x (x: coordinate os, the load P's
 * potential) over the largest kinetic energy. */
static double sim_frequency(dyn_model *m, double T, size_t o, double P, size_t os,
                            double *drift, fx_ctx *ctx)
{
    const double h = T / 200;
    dyn_sim *sim = dyn_test_sim(m, h, 1.0, ctx);
    double first = NAN, last = NAN, yp = NAN, tp = 0, E0 = NAN, dE = 0, Tmax = 0;
    int nz = 0;
    while (sim && dyn_sim_time(sim) < 8.2 * T) {
        dyn_energy e;
        dyn_sim_energy(sim, &e);
        const double E = e.total + P * dyn_sim_q(sim)[os];
        if (isnan(E0)) E0 = E;
        dE = fmax(dE, fabs(E - E0));
        Tmax = fmax(Tmax, e.kinetic);
        if (!dyn_test_advance(sim, dyn_sim_time(sim) + h, ctx)) break;
        const double t = dyn_sim_time(sim), y = dyn_sim_q(sim)[o];
        if (isfinite(yp) && (yp < 0) != (y < 0)) {
            const double tc = tp + yp / (yp - y) * (t - tp);
            if (!nz) first = tc;
            last = tc;
            nz++;
        }
        yp = y;
        tp = t;
    }
    dyn_sim_destroy(&sim);
    if (drift) *drift = dE / Tmax;
    return nz > 4 ? (nz - 1) / (2 * (last - first)) : NAN;
}

/* The lowest linearised frequency (Hz, negative: unstable) of the link
 * under the axial compression P, on the slider (at_b 0) or as a point
 * force at B (at_b 1); with sim_hz, also that frequency measured in a
 * simulation from the first mode's zero crossings over 8 periods, started
 * at 1 mm, and in drift its energy error over its largest kinetic energy. */
static double lowest(int dim, double P, int at_b, dyn_stiffening st, double *sim_hz,
                     double *drift, fx_ctx *ctx)
{
    red_body *rb = link_body(dim, ctx);
    if (!rb) return NAN;
    EXPECT(rb->Kb != NULL);
    dyn_model *m = NULL;
    EXPECT_OK(ctx, dyn_model_create(&m, dim, ctx));
    dyn_flex_opts fo = dyn_test_pinned(NEL + 1, 4);
    fo.stiffening = st;
    const dyn_pose pose = {{0, 0, 0}, 0.0, {0}};
    const dyn_pose at = {{LL, 0, 0}, 0.0, {0}};
    const dyn_rigid sl = {0.1, {0, 0, 0}, 1e-6, {1e-6, 1e-6, 1e-6, 0, 0, 0}};
    /* spatial: spherical joints at both ends (the link's spin about its
     * axis is a free coordinate, at 0 Hz), bending in y and z alike */
    const dyn_joint_type pin = dim == 3 ? DYN_SPHERICAL : DYN_REVOLUTE;
    const double z[3] = {0, 0, 0}, xb[3] = {LL, 0, 0}, ex[3] = {1, 0, 0};
    size_t b = 0, s = 0, p0, pa, pb, pg, ps, j;
    char f[64];
    snprintf(f, sizeof f, "%.17g", -P);
    int ok = dyn_add_flexible(m, "link", &rb, &fo, &pose, &b, ctx) == FX_OK &&
             dyn_add_rigid(m, "slider", &sl, &at, &s, ctx) == FX_OK &&
             dyn_add_point(m, 0, "O", z, &p0, ctx) == FX_OK &&
             dyn_add_point(m, 0, "G", xb, &pg, ctx) == FX_OK &&
             dyn_add_node_point(m, b, "A", 1, &pa, ctx) == FX_OK &&
             dyn_add_node_point(m, b, "B", NEL + 1, &pb, ctx) == FX_OK &&
             dyn_add_point(m, s, "S", z, &ps, ctx) == FX_OK &&
             dyn_add_joint(m, pin, "A", p0, pa, NULL, &j, ctx) == FX_OK &&
             dyn_add_joint(m, DYN_PRISMATIC, "slide", pg, ps, ex, &j, ctx) == FX_OK &&
             dyn_add_joint(m, pin, "B", ps, pb, NULL, &j, ctx) == FX_OK &&
             dyn_add_point_force3(m, at_b ? pb : ps, f, "0", NULL, "load", ctx) == FX_OK;
    if (!ok) {
        fx_test_report(ctx, "model");
        fx_ctx_clear(ctx);
        red_body_destroy(&rb);
        dyn_model_destroy(&m);
        return NAN;
    }
    dyn_sim *sim = dyn_test_sim(m, 1e-4, 1.0, ctx);
    dyn_linear *l = NULL;
    double f1 = NAN;
    if (sim) EXPECT_OK(ctx, dyn_linearize(sim, NULL, &l, ctx));
    if (l) {
        EXPECT_EQ_INT(l->nmodes, dim == 3 ? 5 : 4);
        EXPECT_EQ_INT(l->nfree, dim == 3 ? 1 : 0);
        EXPECT(l->residual < 1e-9);
        f1 = l->freq_hz[l->nfree];
        /* spatial: the first bending pair, y and z, at one frequency */
        if (dim == 3) EXPECT_NEAR(l->freq_hz[2], f1, 1e-6, 0);
    }
    dyn_linear_destroy(&l);
    dyn_sim_destroy(&sim);
    if (sim_hz && f1 > 0) {
        /* mode 1 (rediag) at 1 mm: its modal mass is the link's, 0.785 kg */
        double q0[4] = {1e-3 * sqrt(RHO * AA * LL / 2), 0, 0, 0};
        EXPECT_OK(ctx, dyn_body_initial_elastic(m, b, q0, ctx));
        const size_t o = dyn_body_offset(m, b) + (dim == 3 ? 7 : 3), os = dyn_body_offset(m, s);
        *sim_hz = sim_frequency(m, 1 / f1, o, P, os, drift, ctx);
    }
    dyn_model_destroy(&m);
    return f1;
}

/* The link pulled along its axis at B by F, both ends on sliders of
 * mass ms along x (frictionless), so it accelerates at a = F / (m + 2 ms)
 * with the axial force rising from ms a at A to F - ms a at B: the
 * bending frequency measured in the simulation over 8 periods (mode 1 at
 * 1 mm).  Rayleigh with the pinned mode sin(pi x / L), whose weight
 * phi'^2 is symmetric about midspan: f^2 = f0^2 (1 + N_mean / P_E),
 * N_mean = a (ms + m / 2) = F / 2 here (first order in F). */
static double accelerating(double F, double ms, fx_ctx *ctx)
{
    red_body *rb = link_body(2, ctx);
    if (!rb) return NAN;
    dyn_model *m = NULL;
    EXPECT_OK(ctx, dyn_model_create(&m, 2, ctx));
    const dyn_flex_opts fo = dyn_test_pinned(NEL + 1, 4);
    const dyn_pose pose = {{0, 0, 0}, 0.0, {0}}, atb = {{LL, 0, 0}, 0.0, {0}};
    const dyn_rigid sl = {ms, {0, 0, 0}, 1e-8, {0}};
    const double z[3] = {0, 0, 0}, ex[3] = {1, 0, 0};
    size_t b = 0, sa = 0, sb = 0, p0, pa, pb, psa, psb, j;
    char f[64];
    snprintf(f, sizeof f, "%.17g", F);
    int ok = dyn_add_flexible(m, "link", &rb, &fo, &pose, &b, ctx) == FX_OK &&
             dyn_add_rigid(m, "sa", &sl, &pose, &sa, ctx) == FX_OK &&
             dyn_add_rigid(m, "sb", &sl, &atb, &sb, ctx) == FX_OK &&
             dyn_add_point(m, 0, "O", z, &p0, ctx) == FX_OK &&
             dyn_add_node_point(m, b, "A", 1, &pa, ctx) == FX_OK &&
             dyn_add_node_point(m, b, "B", NEL + 1, &pb, ctx) == FX_OK &&
             dyn_add_point(m, sa, "SA", z, &psa, ctx) == FX_OK &&
             dyn_add_point(m, sb, "SB", z, &psb, ctx) == FX_OK &&
             dyn_add_joint(m, DYN_PRISMATIC, "slide A", p0, psa, ex, &j, ctx) == FX_OK &&
             dyn_add_joint(m, DYN_PRISMATIC, "slide B", p0, psb, ex, &j, ctx) == FX_OK &&
             dyn_add_joint(m, DYN_REVOLUTE, "A", psa, pa, NULL, &j, ctx) == FX_OK &&
             dyn_add_joint(m, DYN_REVOLUTE, "B", psb, pb, NULL, &j, ctx) == FX_OK &&
             dyn_add_point_force3(m, psb, f, "0", NULL, "pull", ctx) == FX_OK;
    double q0[4] = {1e-3 * sqrt(RHO * AA * LL / 2), 0, 0, 0};
    ok = ok && dyn_body_initial_elastic(m, b, q0, ctx) == FX_OK;
    if (!ok) {
        fx_test_report(ctx, "model");
        fx_ctx_clear(ctx);
        red_body_destroy(&rb);
        dyn_model_destroy(&m);
        return NAN;
    }
    const double fa = sim_frequency(m, 1 / dyn_body_freq_hz(m, b, 0),
                                    dyn_body_offset(m, b) + 3, 0, 0, NULL, ctx);
    dyn_model_destroy(&m);
    return fa;
}

int main(void)
{
    fx_ctx *ctx = fx_ctx_create();
    fx_ctx_set_verbosity(ctx, FX_LOG_ERROR);
    const double Pe = M_PI * M_PI * EE * II / (LL * LL);
    const double f0ref = M_PI / (LL * LL) * sqrt(EE * II / (RHO * AA)) / 2;
    const double f0 = lowest(2, 0, 0, DYN_STIFF_AUTO, NULL, NULL, ctx);
    printf("pinned link: P_E = %.6g N, f1(0) = %.8g Hz (closed form %.8g Hz, %.1e)\n", Pe, f0,
           f0ref, f0 / f0ref - 1);
    EXPECT_NEAR(f0, f0ref, 1e-5, 0);
    static const double r[] = {-0.5, 0.25, 0.5, 0.75, 0.9, 0.99};
    for (size_t k = 0; k < sizeof r / sizeof r[0]; k++) {
        const double f = lowest(2, r[k] * Pe, 0, DYN_STIFF_AUTO, NULL, NULL, ctx);
        const double ratio = copysign(f * f, f) / (f0 * f0), pcr = r[k] / (1 - ratio);
        printf("  P = %5.2f P_E on the slider: f1 = %.6g Hz, f^2 / f0^2 = %.6f (1 - P / P_E = "
               "%.6f), zero at %.6f P_E\n", r[k], f, ratio, 1 - r[k], pcr);
        EXPECT_NEAR(ratio, 1 - r[k], 0, 1e-5);
        EXPECT_NEAR(pcr, 1, 1e-5, 0);
    }
    /* beyond the Euler load the straight link is unstable */
    const double fb = lowest(2, 1.05 * Pe, 0, DYN_STIFF_AUTO, NULL, NULL, ctx);
    printf("  P = 1.05 P_E: f1 = %.6g Hz (unstable)\n", fb);
    EXPECT(fb < 0);
    /* the load as a point force at B, and without stiffening */
    const double fB = lowest(2, 0.5 * Pe, 1, DYN_STIFF_AUTO, NULL, NULL, ctx);
    const double foff = lowest(2, 0.5 * Pe, 0, DYN_STIFF_OFF, NULL, NULL, ctx);
    printf("  P = 0.5 P_E as a point force at B: f1 = %.8g Hz; stiffening off: %.8g Hz "
           "(f1(0) %.8g Hz)\n", fB, foff, f0);
    EXPECT_NEAR(fB * fB / (f0 * f0), 0.5, 0, 1e-5);
    EXPECT_NEAR(foff, f0, 1e-9, 0);
    /* the simulation: its energy too */
    double fs = NAN, drift = NAN;
    const double fl = lowest(2, 0.5 * Pe, 0, DYN_STIFF_AUTO, &fs, &drift, ctx);
    printf("  P = 0.5 P_E simulated: %.6g Hz from the zero crossings (linearised %.6g Hz, "
           "closed form %.6g Hz); max |dE| / max T = %.2g\n", fs, fl, f0ref * sqrt(0.5), drift);
    EXPECT_NEAR(fs, f0ref * sqrt(0.5), 2e-3, 0);
    EXPECT(drift < 1e-7);
    /* spatial: the same link as a 3D body of B31 beams on spherical joints */
    double fs3 = NAN, drift3 = NAN;
    const double g0 = lowest(3, 0, 0, DYN_STIFF_AUTO, NULL, NULL, ctx);
    const double g1 = lowest(3, 0.5 * Pe, 0, DYN_STIFF_AUTO, &fs3, &drift3, ctx);
    printf("  spatial: f1(0) = %.8g Hz, at 0.5 P_E %.6g Hz (f^2 / f0^2 = %.6f), simulated "
           "%.6g Hz; max |dE| / max T = %.2g\n", g0, g1, g1 * g1 / (g0 * g0), fs3, drift3);
    EXPECT_NEAR(g0, f0ref, 1e-5, 0);
    EXPECT_NEAR(g1 * g1 / (g0 * g0), 0.5, 0, 1e-5);
    EXPECT_NEAR(fs3, f0ref * sqrt(0.5), 2e-3, 0);
    EXPECT(drift3 < 1e-7);
    /* accelerating under a pull: the mean of the two ends' axial forces */
    const double ms = 0.01, F = 0.2 * Pe, mL = RHO * AA * LL;
    const double Nm = F / (mL + 2 * ms) * (ms + mL / 2), fa = accelerating(F, ms, ctx);
    printf("  pulled at B by 0.2 P_E, accelerating: %.6g Hz, Rayleigh with the mean axial "
           "force %.4g N: %.6g Hz (with the force at B alone %.6g Hz)\n", fa, Nm,
           f0 * sqrt(1 + Nm / Pe), f0 * sqrt(1 + (F - ms * F / (mL + 2 * ms)) / Pe));
    EXPECT_NEAR(fa, f0 * sqrt(1 + Nm / Pe), 2e-3, 0);
    fx_ctx_destroy(&ctx);
    return fx_test_done("dyn_buckling");
}
