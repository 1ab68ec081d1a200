/* flexcms run: strain and stress at gauges of a reduced body, recovered
 * from a simulation's elastic coordinates (docs/run.md, "Stress at
 * gauges"), dynamic and quasi-static: the stress stage of the pipeline.
 *
 * The physics is the library's (dyn_gauges in src/dyn/dyn_stress.c: the
 * body file's gauge rows over the body's elastic coordinates, and the
 * quasi-static response with the body's own Mf, Kf and Df, modal damping
 * included).  Here: the samples BODY.q1 .. BODY.qN of history.csv, their
 * rates and accelerations by central differences of the sampled history
 * (sample every step: outputs every 1), the slow run's scaling, and the
 * files. */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "flexcms/dyn.h"
#include "flexcms/fe.h"
#include "flexcms/io.h"
#include "flexcms/reduce.h"
#include "run.h"

fx_code run_gauge_elements(const run_plan *p, const char *model, long *elem, double (*xyz)[3],
                           double (*xi)[3], long *max_node, fx_ctx *ctx)
{
    fe_read_opts ro = {.dim = (int)p->dim, .mesh_only = 1};
    fe_model *m = NULL;
    fx_log_level lv = fx_ctx_verbosity(ctx);
    fx_ctx_set_verbosity(ctx, FX_LOG_ERROR);   /* the stages report the model's warnings */
    fx_code rc = fe_model_read(model, &ro, &m, ctx);
    fx_ctx_set_verbosity(ctx, lv);
    if (rc) return rc;
    *max_node = 0;
    for (size_t i = 0; i < fe_model_nnodes(m); i++)
        if (fe_model_node_id(m, i) > *max_node) *max_node = fe_model_node_id(m, i);
    for (size_t g = 0; g < p->ngauge; g++) {
        double best = INFINITY;
        elem[g] = 0;
        for (size_t e = 0; e < fe_model_nelements(m); e++) {
            fe_element_view v;
            fe_model_element(m, e, &v);
            double c[3] = {0, 0, 0};
            for (int k = 0; k < v.nnodes; k++) {
                const double *x = fe_model_node_xyz(m, (size_t)fe_model_node_index(m, v.nodes[k]));
                for (int a = 0; a < 3; a++) c[a] += x[a] / v.nnodes;
            }
            double d = hypot(hypot(c[0] - p->gauge_at[g][0], c[1] - p->gauge_at[g][1]),
                             c[2] - p->gauge_at[g][2]);
            if (d < best) {
                best = d;
                elem[g] = v.id;
                memcpy(xyz[g], c, sizeof c);
                /* natural coordinates of the centre (docs: fe_strain_operator) */
                double z = 0;
                if (v.type == FE_T3 || v.type == FE_T6 || v.type == FE_S3) z = 1.0 / 3;
                else if (v.type == FE_TET4 || v.type == FE_TET10) z = 0.25;
                xi[g][0] = xi[g][1] = z;
                xi[g][2] = v.type == FE_TET4 || v.type == FE_TET10 ? z : 0;
            }
        }
        if (!isnan(p->gauge_xi[g][0])) memcpy(xi[g], p->gauge_xi[g], sizeof xi[g]);
        if (!elem[g]) {
            fe_model_destroy(&m);
            return FX_FAIL_IN(ctx, FX_EINVAL, p->path, 0, "stress gauge '%s': the model has "
                              "no elements", p->gauge_name[g]);
        }
    }
    fe_model_destroy(&m);
    return FX_OK;
}

typedef struct summ {
    double peak, rms, mean, min, max;
} summ;

static summ summarize(const double *x, const unsigned char *in, size_t n)
{
    summ s = {0, 0, 0, INFINITY, -INFINITY};
    size_t k = 0;
    for (size_t i = 0; i < n; i++) {
        if (!in[i] || !isfinite(x[i])) continue;
        s.peak = fmax(s.peak, fabs(x[i]));
        s.rms += x[i] * x[i];
        s.mean += x[i];
        s.min = fmin(s.min, x[i]);
        s.max = fmax(s.max, x[i]);
        k++;
    }
    s.rms = k ? sqrt(s.rms / (double)k) : NAN;
    s.mean = k ? s.mean / (double)k : NAN;
    return s;
}

static void json_channel(FILE *js, int *first, const char *gauge, const char *what,
                         const char *unit, summ s)
{
    fprintf(js, "%s{\"name\":\"%s.%s\",\"unit\":\"%s\",\"peak\":%.10g,\"rms\":%.10g,"
            "\"mean\":%.10g,\"min\":%.10g,\"max\":%.10g}", *first ? "" : ",", gauge, what, unit,
            s.peak, s.rms, s.mean, s.min, s.max);
    *first = 0;
}

/* Columns per gauge in a recovered run (nt samples each). */
enum { C_STRAIN, C_SXX, C_VM, C_SYY, C_SXY, C_NI_STRAIN, C_NI_SXX, C_NI_VM, C_QS_STRAIN,
       C_QS_SXX, C_QS_VM, NCOL };

typedef struct recov {
    size_t nt, ng;
    double *t, *x;               /* time, the 'against' channel (raw)      */
    double *v;                   /* NCOL x nt per gauge: v[(NCOL g + c) nt + i] */
} recov;

static void recov_free(recov *rc)
{
    free(rc->t);
    free(rc->x);
    free(rc->v);
    memset(rc, 0, sizeof *rc);
}

/* Strain and stress at the gauges of the body file rb over one simulation
 * (study and its history.csv); with ni, also with the elastic inertia and
 * damping dropped. */
static fx_code recover(const run_plan *p, const red_body *rb, const char *study,
                       const char *hist_path, int ni, recov *out, fx_ctx *ctx)
{
    dyn_study *st = NULL;
    dyn_gauges *gs = NULL;
    run_hist h = {0};
    double *buf = NULL;
    long *qcol = NULL, xcol = -1;
    memset(out, 0, sizeof *out);
    fx_log_level lv = fx_ctx_verbosity(ctx);
    fx_ctx_set_verbosity(ctx, FX_LOG_ERROR);   /* simulate reported the study's warnings */
    fx_code rc = dyn_study_read(study, &st, ctx);
    fx_ctx_set_verbosity(ctx, lv);
    if (rc) return rc;
    if ((rc = run_hist_read(hist_path, &h, ctx))) goto done;
    const dyn_model *m = dyn_study_model(st);
    size_t b;
    if (!dyn_body_find(m, p->stress_body, &b) || !dyn_body_basis(m, b)) {
        rc = FX_FAIL_IN(ctx, FX_EINVAL, study, 0, "stress: the study has no flexible body '%s'",
                        p->stress_body);
        goto done;
    }
    if ((rc = dyn_gauges_create(&gs, m, b, ctx))) goto done;
    const size_t nf = dyn_gauges_nelastic(gs), ng = rb->ngauge, nt = h.nrow;
    if (dyn_gauges_count(gs) != ng) {
        rc = FX_FAIL_IN(ctx, FX_EINVAL, study, 0, "stress: body '%s' of the study has %zu "
                        "gauges, body.h5 %zu", p->stress_body, dyn_gauges_count(gs), ng);
        goto done;
    }
    if (!(qcol = fx_malloc(ctx, nf, sizeof *qcol))) goto fail;
    for (size_t j = 0; j < nf; j++) {
        char nm[128];
        snprintf(nm, sizeof nm, "%s.q%zu", p->stress_body, j + 1);
        if ((qcol[j] = run_hist_col(&h, nm)) < 0) {
            rc = FX_FAIL_IN(ctx, FX_EINVAL, hist_path, 0, "stress: no channel %s: the study "
                            "needs 'modal %s' in outputs.channels", nm, p->stress_body);
            goto done;
        }
    }
    if (p->stress_against[0] && (xcol = run_hist_col(&h, p->stress_against)) < 0) {
        rc = FX_FAIL_IN(ctx, FX_EINVAL, hist_path, 0, "stress: against: no channel '%s'",
                        p->stress_against);
        goto done;
    }
    buf = fx_calloc(ctx, 4 * nf + 12 * ng + 1, sizeof *buf);
    out->t = fx_malloc(ctx, nt + 1, sizeof *out->t);
    out->x = fx_malloc(ctx, nt + 1, sizeof *out->x);
    out->v = fx_malloc(ctx, NCOL * ng * nt + 1, sizeof *out->v);
    if (fx_ctx_code(ctx)) goto fail;
    out->nt = nt;
    out->ng = ng;
    double *q = buf, *qd = q + nf, *qdd = qd + nf, *yq = qdd + nf;
    double *e = yq + nf, *sg = e + 6 * ng;
    const double *hv = h.v;
#define Q(i, j) hv[(i) * h.ncol + (size_t)qcol[j]]
    for (size_t i = 0; i < nt; i++) {
        out->t[i] = hv[i * h.ncol];
        out->x[i] = xcol >= 0 ? hv[i * h.ncol + (size_t)xcol] : out->t[i];
        for (size_t j = 0; j < nf; j++) q[j] = Q(i, j);
        const int inner = ni && i > 0 && i + 1 < nt;
        if (inner) {
            /* central differences on a possibly uneven grid */
            double h0 = hv[i * h.ncol] - hv[(i - 1) * h.ncol];
            double h1 = hv[(i + 1) * h.ncol] - hv[i * h.ncol];
            for (size_t j = 0; j < nf; j++) {
                double d0 = (Q(i, j) - Q(i - 1, j)) / h0, d1 = (Q(i + 1, j) - Q(i, j)) / h1;
                qd[j] = (h0 * d1 + h1 * d0) / (h0 + h1);
                qdd[j] = 2 * (d1 - d0) / (h0 + h1);
            }
            dyn_gauges_quasi_static(gs, q, qd, qdd, yq);
        }
        dyn_gauges_eval(gs, q, e, sg);
        for (size_t g = 0; g < ng; g++) {
            double *o = out->v + NCOL * nt * g;
            const double *s6 = sg + 6 * g;
            o[C_STRAIN * nt + i] = e[6 * g];
            o[C_SXX * nt + i] = s6[0];
            o[C_VM * nt + i] = dyn_von_mises(s6);
            o[C_SYY * nt + i] = s6[1];
            o[C_SXY * nt + i] = s6[3];
            for (int c = C_NI_STRAIN; c < NCOL; c++) o[c * nt + i] = NAN;
        }
        if (inner) {
            dyn_gauges_eval(gs, yq, e, sg);
            for (size_t g = 0; g < ng; g++) {
                double *o = out->v + NCOL * nt * g;
                o[C_NI_STRAIN * nt + i] = e[6 * g];
                o[C_NI_SXX * nt + i] = sg[6 * g];
                o[C_NI_VM * nt + i] = dyn_von_mises(sg + 6 * g);
            }
        }
    }
#undef Q
    goto done;
fail:
    rc = fx_ctx_code(ctx);
done:
    if (rc) recov_free(out);
    free(buf);
    free(qcol);
    dyn_gauges_destroy(&gs);
    run_hist_free(&h);
    dyn_study_destroy(&st);
    return rc;
}

/* Degrees from the revolution the window starts in, for an angle channel
 * (x unchanged otherwise); returns whether x is an angle. */
static int unwrap_angle(const char *channel, double *x, size_t nt, size_t i0)
{
    const char *dot = channel ? strrchr(channel, '.') : NULL;
    if (!dot || strcmp(dot, ".angle") || i0 >= nt) return 0;
    double base = 360 * floor((x[i0] * 180 / M_PI + 1) / 360);   /* 1 degree slack */
    for (size_t i = 0; i < nt; i++) x[i] = x[i] * 180 / M_PI - base;
    return 1;
}

/* The slow run's samples over its window, by the 'against' value x
 * (ascending over the window), as the quasi-static columns of the fast run:
 * linear interpolation in x, times factor. */
static void scale_slow(recov *fast, const unsigned char *in, const recov *slow,
                       const unsigned char *sin_, double factor)
{
    const size_t nt = fast->nt, ns = slow->nt;
    size_t lo = ns, hi = 0;                  /* the slow window, contiguous */
    for (size_t j = 0; j < ns; j++)
        if (sin_[j]) {
            if (j < lo) lo = j;
            hi = j;
        }
    for (size_t g = 0; g < fast->ng; g++) {
        const double *so = slow->v + NCOL * ns * g;
        double *o = fast->v + NCOL * nt * g;
        for (size_t i = 0; i < nt; i++) {
            for (int c = C_QS_STRAIN; c <= C_QS_VM; c++) o[c * nt + i] = NAN;
            const double x = fast->x[i];
            if (!in[i] || lo >= hi || x < slow->x[lo] || x > slow->x[hi]) continue;
            size_t a = lo, b = hi;           /* slow->x[a] <= x <= slow->x[b] */
            while (b - a > 1) {
                size_t mid = a + (b - a) / 2;
                if (slow->x[mid] <= x) a = mid;
                else b = mid;
            }
            const double dx = slow->x[b] - slow->x[a], w = dx > 0 ? (x - slow->x[a]) / dx : 0;
            static const int src[3] = {C_STRAIN, C_SXX, C_VM};
            for (int c = 0; c < 3; c++)
                o[(C_QS_STRAIN + c) * nt + i] =
                    factor * ((1 - w) * so[src[c] * ns + a] + w * so[src[c] * ns + b]);
        }
    }
}

static double window_of(const char *run_json, const recov *r, double win[2])
{
    win[0] = r->t[0];
    win[1] = r->t[r->nt - 1];
    struct fy_document *sj = run_json_load(run_json);
    if (sj) {
        run_json_nums(sj, "/window", win, 2);
        fy_document_destroy(sj);
    }
    return win[1] - win[0];
}

static unsigned char *window_mask(const recov *r, const double win[2], size_t *i0)
{
    unsigned char *in = calloc(r->nt + 1, 1);
    *i0 = r->nt;
    for (size_t i = 0; in && i < r->nt; i++)
        if (r->t[i] >= win[0] - 1e-12 * fabs(win[1]) && r->t[i] <= win[1] + 1e-12 * fabs(win[1])) {
            in[i] = 1;
            if (i < *i0) *i0 = i;
        }
    return in;
}

fx_code run_stress(const run_plan *p, const char *dir, const char *study, const char *qs_study,
                   const long *elem, const double (*xyz)[3], struct fy_document **json,
                   fx_ctx *ctx)
{
    char path[PATH_MAX + 64];
    red_body *rb = NULL;
    recov fast = {0}, slow = {0};
    unsigned char *in = NULL, *sin_ = NULL;
    fx_ofile *of = NULL;
    fx_code rc;
    *json = NULL;
    snprintf(path, sizeof path, "%s/body.h5", dir);
    if ((rc = red_body_read(path, &rb, ctx))) return rc;
    if (rb->ngauge < p->ngauge) {
        rc = FX_FAIL_IN(ctx, FX_EINVAL, path, 0, "stress: body.h5 has %zu gauges, the pipeline "
                        "%zu", rb->ngauge, p->ngauge);
        goto done;
    }
    /* the pipeline's gauges come first (reduce: args may add more) */
    const size_t ng = p->ngauge;
    snprintf(path, sizeof path, "%s/simulate/history.csv", dir);
    if ((rc = recover(p, rb, study, path, p->quasi_static, &fast, ctx))) goto done;
    const size_t nt = fast.nt;
    double win[2], swin[2];
    snprintf(path, sizeof path, "%s/.run/simulate.json", dir);
    window_of(path, &fast, win);
    size_t i0, si0 = 0;
    if (!(in = window_mask(&fast, win, &i0))) {
        rc = FX_FAIL(ctx, FX_ENOMEM, "stress recovery");
        goto done;
    }
    const int is_angle = unwrap_angle(p->stress_against, fast.x, nt, i0);
    double factor = NAN, vfast = NAN, vslow = NAN;
    if (qs_study) {
        snprintf(path, sizeof path, "%s/simulate-qs/history.csv", dir);
        if ((rc = recover(p, rb, qs_study, path, 0, &slow, ctx))) goto done;
        snprintf(path, sizeof path, "%s/.run/simulate-qs.json", dir);
        window_of(path, &slow, swin);
        if (!(sin_ = window_mask(&slow, swin, &si0))) {
            rc = FX_FAIL(ctx, FX_ENOMEM, "stress recovery");
            goto done;
        }
        unwrap_angle(p->stress_against, slow.x, slow.nt, si0);
        for (size_t k = 0; k < p->nvar; k++)
            if (!strcmp(p->var[k].name, p->qs_param)) fx_parse_double(p->var[k].value, &vfast);
        fx_parse_double(p->qs_value, &vslow);
        factor = pow(vfast / vslow, p->qs_power);
        scale_slow(&fast, in, &slow, sin_, factor);
    }
    const char *xlabel = "t (s)";
    char xl[128];
    if (p->stress_against[0]) {
        snprintf(xl, sizeof xl, "%s%s", p->stress_against, is_angle ? " (degrees)" : "");
        xlabel = xl;
    }
    /* stress.csv: every sample */
    static const char *const what[NCOL] = {"strain_xx", "stress_xx", "von_mises", "stress_yy",
                                           "stress_xy", "ni.strain_xx", "ni.stress_xx",
                                           "ni.von_mises", "qs.strain_xx", "qs.stress_xx",
                                           "qs.von_mises"};
    static const char *const unit[NCOL] = {"-", "Pa", "Pa", "Pa", "Pa", "-", "Pa", "Pa", "-",
                                           "Pa", "Pa"};
    const int ncol = qs_study ? NCOL : p->quasi_static ? C_QS_STRAIN : C_NI_STRAIN;
    snprintf(path, sizeof path, "%s/stress.csv", dir);
    if ((rc = fx_ofile_open(&of, path, ctx))) goto done;
    FILE *csv = fx_ofile_stream(of);
    fprintf(csv, "t (s)%s%s", p->stress_against[0] ? "," : "", p->stress_against[0] ? xlabel : "");
    for (size_t g = 0; g < ng; g++)
        for (int c = 0; c < ncol; c++)
            fprintf(csv, ",%s.%s (%s)", p->gauge_name[g], what[c], unit[c]);
    fputs("\n", csv);
    for (size_t i = 0; i < nt; i++) {
        fprintf(csv, "%.9g", fast.t[i]);
        if (p->stress_against[0]) fprintf(csv, ",%.9g", fast.x[i]);
        for (size_t g = 0; g < ng; g++)
            for (int c = 0; c < ncol; c++) fprintf(csv, ",%.9g", fast.v[(NCOL * g + c) * nt + i]);
        fputs("\n", csv);
    }
    if ((rc = fx_ofile_commit(&of, ctx))) goto done;
    /* .run/stress.json: the gauges and the summaries of every column */
    snprintf(path, sizeof path, "%s/.run/stress.json", dir);
    if ((rc = fx_ofile_open(&of, path, ctx))) goto done;
    FILE *js = fx_ofile_stream(of);
    fprintf(js, "{\"body\":\"%s\",\"quasi_static\":\"%s\",\"damping_in_ni\":true,"
            "\"window\":[%.10g,%.10g],\"samples\":%zu", p->stress_body,
            qs_study ? "slow run" : p->quasi_static ? "inertia dropped" : "none", win[0],
            win[1], nt);
    if (qs_study)
        fprintf(js, ",\"slow\":{\"parameter\":\"%s\",\"value\":%.10g,\"case\":%.10g,"
                "\"power\":%.10g,\"factor\":%.10g}", p->qs_param, vslow, vfast, p->qs_power,
                factor);
    fputs(",\"gauges\":[", js);
    for (size_t g = 0; g < ng; g++)
        fprintf(js, "%s{\"name\":\"%s\",\"at\":[%.6g,%.6g,%.6g],\"element\":%ld,"
                "\"centre\":[%.6g,%.6g,%.6g]}", g ? "," : "", p->gauge_name[g],
                p->gauge_at[g][0], p->gauge_at[g][1], p->gauge_at[g][2], elem[g], xyz[g][0],
                xyz[g][1], xyz[g][2]);
    fputs("],\"channels\":[", js);
    int first = 1;
    for (size_t g = 0; g < ng; g++)
        for (int c = 0; c < ncol; c++)
            json_channel(js, &first, p->gauge_name[g], what[c], unit[c],
                         summarize(fast.v + (NCOL * g + c) * nt, in, nt));
    fputs("]}\n", js);
    if ((rc = fx_ofile_commit(&of, ctx))) goto done;
    /* stress_G.svg: sigma_xx over the window */
    size_t i1 = i0;
    for (size_t i = i0; i < nt; i++)
        if (in[i]) i1 = i;
    for (size_t g = 0; g < ng && i0 < nt && !rc; g++) {
        const double *o = fast.v + NCOL * nt * g;
        const size_t cnt = i1 - i0 + 1;
        double *sy = malloc(3 * cnt * sizeof *sy);
        if (!sy) {
            rc = FX_FAIL(ctx, FX_ENOMEM, "stress plot");
            break;
        }
        fx_plot_series s[3];
        size_t ns = 0;
        const int cols[3] = {C_SXX, qs_study ? C_QS_SXX : C_NI_SXX, C_NI_SXX};
        const char *lab[3] = {"vibration analysis",
                              qs_study ? "quasi-static (slow run)" : "quasi-static",
                              "inertia dropped"};
        const int nser = qs_study ? 3 : p->quasi_static ? 2 : 1;
        for (int k = 0; k < nser; k++) {
            for (size_t i = 0; i < cnt; i++) sy[ns * cnt + i] = o[cols[k] * nt + i0 + i] / 1e6;
            s[ns].label = lab[k];
            s[ns].y = sy + ns * cnt;
            ns++;
        }
        char title[160];
        snprintf(title, sizeof title, "stress sigma_xx at gauge %s", p->gauge_name[g]);
        snprintf(path, sizeof path, "%s/stress_%s.svg", dir, p->gauge_name[g]);
        const fx_plot pl = {.title = title, .xlabel = xlabel, .ylabel = "stress (MPa)",
                            .x = fast.x + i0, .n = cnt, .series = s, .nseries = ns};
        rc = fx_plot_svg(path, &pl, NULL, ctx);
        free(sy);
    }
    if (!rc) {
        snprintf(path, sizeof path, "%s/.run/stress.json", dir);
        if (!(*json = run_json_load(path))) rc = FX_FAIL_IN(ctx, FX_EPARSE, path, 0, "not JSON");
    }
done:
    if (of) fx_ofile_abort(&of);
    free(in);
    free(sin_);
    recov_free(&fast);
    recov_free(&slow);
    red_body_destroy(&rb);
    return rc;
}
