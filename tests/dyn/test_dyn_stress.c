/* Stress at a reduced body's gauges on a simulation's own state
 * (dyn_gauges, src/dyn/dyn_stress.c).  A link clamped to ground, released
 * from a static tip deflection, vibrates; at every step:
 * - strain and stress equal the body file's rows times [u_b; eta] = B q_f,
 *   summed by hand as the simulation's own gauge channel does (1e-12);
 * - the quasi-static response, in modal coordinates (rediag: Mf = I, Kf =
 *   diag w^2), is the closed form q_i + (q_i'' + 2 zeta_i w_i q_i') / w_i^2
 *   with the study's modal ratios zeta_i (1e-10 of max |q|; in this free
 *   vibration without loads it is zero up to the integrator's error), and with
 *   Rayleigh damping q_i + (q_i'' + alpha q_i') / w_i^2 + beta q_i'.  The
 *   former tool left modal damping out: its result misses the damping term,
 *   which this motion makes larger than 1e-3 of the response. */
#include <math.h>
#include <stdlib.h>

#include "beam_link.h"
#include "dyn_test_util.h"
#include "flexcms/dense.h"
#include "flexcms/dyn.h"
#include "fx_test.h"

enum { NG = 2 };

/* Two gauges with rows of known numbers over [u_b; eta]. */
static void gauge_rows(red_body *rb, fx_ctx *ctx)
{
    EXPECT_OK(ctx, red_body_alloc_gauges(rb, NG, ctx));
    for (size_t q = 0; q < rb->n; q++)
        for (size_t r = 0; r < 6 * NG; r++) {
            rb->Erec[r + 6 * NG * q] = 1e-3 * sin(1.0 + r + 7.0 * q);
            rb->Srec[r + 6 * NG * q] = 7e7 * cos(2.0 + 3.0 * r + q);
        }
}

static void run(fx_ctx *ctx, dyn_damping_kind kind)
{
    link_props lp = {0.5, 7.1e10, 40e-6, 9e-12 * 1e3, 2770, 10, 6};
    red_body *rb = beam_link(&lp, ctx);
    if (!rb) {
        EXPECT(rb != NULL);
        return;
    }
    const size_t n = rb->n;
    gauge_rows(rb, ctx);
    dyn_model *m = NULL;
    EXPECT_OK(ctx, dyn_model_create(&m, 2, ctx));
    dyn_flex_opts fo = dyn_test_clamped(kind);
    const double zeta[4] = {0.05, 0.02, 0.08, 0.03};
    if (kind == DYN_DAMP_MODAL) {
        for (int k = 0; k < 4; k++) fo.zeta[k] = zeta[k];
        fo.nzeta = 4;
    } else {
        fo.alpha = 3.0;
        fo.beta = 2e-5;
    }
    size_t b;
    dyn_pose pose = {{0, 0, 0}, 0.0, {0}};
    EXPECT_OK(ctx, dyn_add_flexible(m, "link", &rb, &fo, &pose, &b, ctx));
    dyn_test_clamp(m, b, ctx);
    const size_t nf = dyn_body_nelastic(m, b);
    double *q0 = calloc(nf, sizeof *q0);
    for (size_t j = 0; j < nf; j++) q0[j] = 1e-3 / (1.0 + j);   /* several modes at once */
    EXPECT_OK(ctx, dyn_body_initial_elastic(m, b, q0, ctx));
    dyn_gauges *g = NULL;
    EXPECT_OK(ctx, dyn_gauges_create(&g, m, b, ctx));
    const double f1 = dyn_body_freq_hz(m, b, 0);
    dyn_sim *s = dyn_test_sim(m, 1.0 / (f1 * 200), 0.9, ctx);
    if (!s || !g) goto done;
    EXPECT_EQ_INT(dyn_gauges_count(g), NG);
    EXPECT_EQ_INT(dyn_gauges_nelastic(g), nf);
    double alpha, beta;
    dyn_body_rayleigh(m, b, &alpha, &beta);
    const double *B = dyn_body_basis(m, b);
    double eps[6 * NG], sig[6 * NG], qs[64], worst_eval = 0, worst_qs = 0, damp_part = 0;
    for (int step = 0; step < 400; step++) {
        if (step && dyn_sim_step(s, 1e9, ctx)) {
            EXPECT(0);
            break;
        }
        const double *q, *qd, *qdd;
        dyn_sim_elastic(s, m, b, &q, &qd, &qdd);
        dyn_gauges_eval(g, q, eps, sig);
        /* by hand: sum over [u_b; eta] of the row times B q_f */
        double smax = 0, emax = 0, de = 0, ds = 0;
        for (size_t r = 0; r < 6 * NG; r++) {
            double e = 0, sg = 0;
            for (size_t k = 0; k < n; k++) {
                double u = 0;
                for (size_t j = 0; j < nf; j++) u += B[k + n * j] * q[j];
                e += 1e-3 * sin(1.0 + r + 7.0 * k) * u;
                sg += 7e7 * cos(2.0 + 3.0 * r + k) * u;
            }
            de = fmax(de, fabs(eps[r] - e));
            ds = fmax(ds, fabs(sig[r] - sg));
            emax = fmax(emax, fabs(e));
            smax = fmax(smax, fabs(sg));
        }
        worst_eval = fmax(worst_eval, fmax(de / emax, ds / smax));
        dyn_gauges_quasi_static(g, q, qd, qdd, qs);
        double qmax = 0, d = 0, dp = 0;
        for (size_t i = 0; i < nf; i++) {
            const double w = 2 * M_PI * dyn_body_freq_hz(m, b, i), w2 = w * w;
            const double c = kind == DYN_DAMP_MODAL ? 2 * zeta[i < 4 ? i : 3] * w : alpha;
            const double ref = q[i] + (qdd[i] + c * qd[i]) / w2 +
                               (kind == DYN_DAMP_MODAL ? 0 : beta * qd[i]);
            qmax = fmax(qmax, fabs(q[i]));
            d = fmax(d, fabs(qs[i] - ref));
            dp = fmax(dp, fabs(c * qd[i] / w2));
        }
        worst_qs = fmax(worst_qs, d / qmax);
        damp_part = fmax(damp_part, dp / qmax);
    }
    fprintf(stderr, "%s damping: gauge rows %.2g, quasi-static vs closed form %.2g, damping "
            "term up to %.2g of the response\n", kind == DYN_DAMP_MODAL ? "modal" : "Rayleigh",
            worst_eval, worst_qs, damp_part);
    EXPECT(worst_eval < 1e-12);
    EXPECT(worst_qs < 1e-10);
    EXPECT(damp_part > 1e-3);   /* the test sees damping left out */
    /* the von Mises stress of a uniaxial state is its magnitude */
    const double ux[6] = {-3.0, 0, 0, 0, 0, 0}, sh[6] = {0, 0, 0, 2.0, 0, 0};
    EXPECT_NEAR(dyn_von_mises(ux), 3.0, 1e-15, 0);
    EXPECT_NEAR(dyn_von_mises(sh), 2.0 * sqrt(3.0), 1e-15, 0);
done:
    dyn_sim_destroy(&s);
    dyn_gauges_destroy(&g);
    /* a rigid body has no gauges */
    dyn_gauges *none = NULL;
    EXPECT(dyn_gauges_create(&none, m, 0, ctx) == FX_EINVAL && !none);
    fx_ctx_clear(ctx);
    dyn_model_destroy(&m);
    free(q0);
}

/* The columns of history.csv whose header field starts with "NAME (":
 * col[k] for names[k], -1 when absent; the rows in *v (n x *ncol). */
static size_t read_history(const char *path, const char *const *names, int nn, long *col,
                           size_t *ncol, double **v)
{
    FILE *fp = fopen(path, "r");
    size_t n = 0, cap = 0;
    *v = NULL;
    *ncol = 0;
    if (!fp) return 0;
    char *line = NULL;
    size_t lcap = 0;
    int header = 1;
    while (getline(&line, &lcap, fp) > 0) {
        if (line[0] == '#') continue;
        if (header) {
            header = 0;
            for (int k = 0; k < nn; k++) col[k] = -1;
            long c = 0;
            for (char *f = line; f; f = strchr(f, ','), f = f ? f + 1 : NULL, c++)
                for (int k = 0; k < nn; k++) {
                    const size_t l = strlen(names[k]);
                    if (!strncmp(f, names[k], l) && !strncmp(f + l, " (", 2)) col[k] = c;
                }
            *ncol = (size_t)c;
            continue;
        }
        if (n == cap) {
            cap = cap ? 2 * cap : 256;
            *v = realloc(*v, cap * *ncol * sizeof **v);
        }
        char *s = line;
        for (size_t c = 0; c < *ncol; c++) {
            (*v)[n * *ncol + c] = strtod(s, &s);
            if (*s == ',') s++;
        }
        n++;
    }
    free(line);
    fclose(fp);
    return n;
}

/* The study's channel "gauges BODY" (what flexcms run's stress stage reads)
 * with modal damping: a clamped link under gravity switched on at t = 0
 * vibrates about its static sag.  Its quasi-static response (inertia and
 * damping dropped, on the simulation's own q, q', q'') is the static sag at
 * every step: the reference is the same study started from its static
 * equilibrium (start: static, Newton on the static equations), whose gauges
 * stay at the sag (1e-6).  The dynamic strain equals the simulation's gauge
 * channel (gauge BODY.K, rows summed apart in the study reader; 1e-8, the
 * 9 digits of history.csv), and swings by more than half the sag. */
static void study_channel(fx_ctx *ctx)
{
    link_props lp = {0.5, 7.1e10, 40e-6, 9e-12 * 1e3, 2770, 10, 6};
    red_body *rb = beam_link(&lp, ctx);
    char dir[256], body[320], yaml[320], out[320], hist[340];
    if (!rb || !fx_test_mkdtemp(dir, sizeof dir, "fx_dyn_stress")) {
        EXPECT(0);
        red_body_destroy(&rb);
        return;
    }
    gauge_rows(rb, ctx);
    snprintf(body, sizeof body, "%s/body.h5", dir);
    EXPECT_OK(ctx, red_body_write(rb, body, ctx));
    red_body_destroy(&rb);
    static const char *const names[] = {"link.g1.strain_xx", "link.g1.ni.strain_xx",
                                        "link.g2.strain_xx", "link.g2.ni.strain_xx",
                                        "link.g1.exx", "link.g2.exx"};
    size_t nrow[2] = {0, 0}, ncol[2] = {0, 0};
    double *v[2] = {NULL, NULL};
    long col[2][6];
    for (int k = 0; k < 2; k++) {
        snprintf(yaml, sizeof yaml, "%s/%s.yaml", dir, k ? "static" : "released");
        FILE *fp = fopen(yaml, "w");
        fprintf(fp, "title: clamped link under gravity\ngravity: [0, -9.81]\n"
                "ground: {points: {W: [0, 0]}}\n"
                "bodies:\n  - {name: link, type: flexible, file: %s, reference: clamped,\n"
                "     nodes: [1], modes: 6, damping: {modal: [0.05, 0.02, 0.08, 0.03]},\n"
                "     position: [0, 0], angle: 0, points: {root: 1}}\n"
                "joints: [{name: clamp, type: fixed, points: [ground.W, link.root]}]\n"
                "analysis: {type: transient, t_end: 0.1, step: 1.0e-4, rho_inf: 0.9%s}\n"
                "outputs: {every: 1, channels: [gauge link.1, gauge link.2]}\n", body,
                k ? ", start: static" : "");
        fclose(fp);
        dyn_study *st = NULL;
        dyn_run_info info;
        snprintf(out, sizeof out, "%s/%s.out", dir, k ? "static" : "released");
        if (dyn_study_read(yaml, &st, ctx) || dyn_study_add_channel(st, "gauges link", ctx)) {
            fx_test_report(ctx, "study");
            EXPECT(0);
        } else {
            const dyn_model *m = dyn_study_model(st);
            size_t b = 0;
            EXPECT(dyn_body_find(m, "link", &b));
            const double f1 = dyn_body_freq_hz(m, b, 0);
            dyn_study_set_t_end(st, 6 / f1);
            dyn_study_opts(st)->h = 1 / (200 * f1);
            EXPECT_OK(ctx, dyn_study_run(st, out, &info, ctx));
        }
        dyn_study_destroy(&st);
        fx_ctx_clear(ctx);
        snprintf(hist, sizeof hist, "%s/history.csv", out);
        nrow[k] = read_history(hist, names, 6, col[k], &ncol[k], &v[k]);
        for (int c = 0; c < 6; c++) EXPECT(col[k][c] > 0);
    }
    /* an unknown body, and one without gauges, are refused with the spec */
    dyn_study *st = NULL;
    EXPECT_OK(ctx, dyn_study_read(yaml, &st, ctx));
    EXPECT(dyn_study_add_channel(st, "gauges nobody", ctx) == FX_EINVAL);
    EXPECT_STR_CONTAINS(fx_ctx_status(ctx)->msg, "channel 'gauges nobody'");
    fx_ctx_clear(ctx);
    EXPECT(dyn_study_add_channel(st, "gauges ground", ctx) == FX_EINVAL);
    fx_ctx_clear(ctx);
    dyn_study_destroy(&st);
    if (nrow[0] > 100 && nrow[1] > 100 && col[0][0] > 0 && col[1][0] > 0) {
        for (int g = 0; g < NG; g++) {
            const double sag = v[1][col[1][2 * g]];   /* the static start at t = 0 */
            double hold = 0, qs = 0, chan = 0, swing = 0;
            for (size_t i = 0; i < nrow[1]; i++)
                hold = fmax(hold, fabs(v[1][i * ncol[1] + col[1][2 * g]] - sag));
            for (size_t i = 0; i < nrow[0]; i++) {
                const double *row = v[0] + i * ncol[0];
                qs = fmax(qs, fabs(row[col[0][2 * g + 1]] - sag));
                chan = fmax(chan, fabs(row[col[0][2 * g]] - row[col[0][4 + g]]));
                swing = fmax(swing, fabs(row[col[0][2 * g]] - sag));
            }
            fprintf(stderr, "gauge %d: static sag strain %.6g; static start holds it to %.2g, "
                    "quasi-static of the released run %.2g, against the gauge channel %.2g, "
                    "dynamic swing %.3g (relative)\n", g + 1, sag, hold / fabs(sag),
                    qs / fabs(sag), chan / fabs(sag), swing / fabs(sag));
            EXPECT(fabs(sag) > 1e-9);
            EXPECT(hold <= 1e-6 * fabs(sag));
            EXPECT(qs <= 1e-6 * fabs(sag));
            EXPECT(chan <= 1e-8 * fabs(sag));
            EXPECT(swing > 0.5 * fabs(sag));
        }
    } else {
        EXPECT(0);
    }
    free(v[0]);
    free(v[1]);
    fx_test_rmtree(dir);
}

int main(void)
{
    fx_ctx *ctx = fx_ctx_create();
    fx_ctx_set_verbosity(ctx, FX_LOG_ERROR);
    run(ctx, DYN_DAMP_MODAL);
    run(ctx, DYN_DAMP_RAYLEIGH);
    study_channel(ctx);
    fx_ctx_destroy(&ctx);
    return fx_test_done("dyn_stress");
}
