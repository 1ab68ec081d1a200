/* flexcms run: the stress stage of a pipeline (docs/run.md, "Stress at
 * gauges"): strain and stress at the reduced body's gauges, dynamic and
 * quasi-static, over the simulation.
 *
 * The physics is the simulation's: its stages run with the channel
 * "gauges BODY" (dyn_study_add_channel), which records at each sample the
 * gauges' strain and stress from the body file's rows and the quasi-static
 * response q + Kf^-1 (Mf q'' + Df q') on the simulation's own q, q', q''
 * and damping (dyn_gauges, src/dyn/dyn_stress.c).  Here: those columns of
 * history.csv, the slow run's scaling, the summaries and the files. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "flexcms/dyn.h"
#include "flexcms/fe.h"
#include "flexcms/io.h"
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
    for (size_t g = 0; g < p->ngauge && !rc; g++) {
        if (!(elem[g] = fe_model_element_nearest(m, p->gauge_at[g], xyz[g], xi[g])))
            rc = FX_FAIL_IN(ctx, FX_EINVAL, p->path, 0, "stress gauge '%s': the model has no "
                            "elements", p->gauge_name[g]);
        else if (!isnan(p->gauge_xi[g][0]))
            memcpy(xi[g], p->gauge_xi[g], sizeof xi[g]);
    }
    fe_model_destroy(&m);
    return rc;
}

/* Columns per gauge in a recovered run (nt samples each): those of the
 * simulation's "gauges BODY" channel, then the slow run's, scaled. */
enum { C_STRAIN, C_SXX, C_VM, C_SYY, C_SXY, C_NI_STRAIN, C_NI_SXX, C_NI_VM, C_QS_STRAIN,
       C_QS_SXX, C_QS_VM, NCOL };
static const char *const what[NCOL] = {"strain_xx", "stress_xx", "von_mises", "stress_yy",
                                       "stress_xy", "ni.strain_xx", "ni.stress_xx",
                                       "ni.von_mises", "qs.strain_xx", "qs.stress_xx",
                                       "qs.von_mises"};
static const char *const unit[NCOL] = {"-", "Pa", "Pa", "Pa", "Pa", "-", "Pa", "Pa", "-",
                                       "Pa", "Pa"};

typedef struct recov {
    size_t nt, ng, i0, i1;       /* samples; the window's first and last   */
    double win[2];
    double *t, *x;               /* time, the 'against' channel            */
    double *v;                   /* NCOL x nt per gauge: v[(NCOL g + c) nt + i] */
    unsigned char *in;           /* sample i in the window                 */
} recov;

static void recov_free(recov *r)
{
    free(r->t);
    free(r->x);
    free(r->v);
    free(r->in);
    memset(r, 0, sizeof *r);
}

/* Degrees from the revolution the window starts in, for an angle channel
 * (x unchanged otherwise); returns whether x is an angle. */
static int unwrap_angle(const char *channel, recov *r)
{
    const char *dot = strrchr(channel, '.');
    if (!dot || strcmp(dot, ".angle") || r->i0 >= r->nt) return 0;
    double base = 360 * floor((r->x[r->i0] * 180 / M_PI + 1) / 360);   /* 1 degree slack */
    for (size_t i = 0; i < r->nt; i++) r->x[i] = r->x[i] * 180 / M_PI - base;
    return 1;
}

/* The gauges' columns of SIM/history.csv, over the window of .run/SIM.json. */
static fx_code recover(const run_plan *p, const char *dir, const char *sim, recov *out,
                       fx_ctx *ctx)
{
    const size_t ng = p->ngauge;
    run_hist h = {0};
    memset(out, 0, sizeof *out);
    char *hp = fx_aprintf(ctx, "%s/%s/history.csv", dir, sim);
    char *jp = fx_aprintf(ctx, "%s/.run/%s.json", dir, sim);
    fx_code rc = hp && jp ? run_hist_read(hp, &h, ctx) : fx_ctx_code(ctx);
    const size_t nt = h.nrow;
    if (!rc && !nt) rc = FX_FAIL_IN(ctx, FX_EPARSE, hp, 0, "stress: no samples");
    if (!rc) {
        out->t = fx_malloc(ctx, nt, sizeof *out->t);
        out->x = fx_malloc(ctx, nt, sizeof *out->x);
        out->v = fx_malloc(ctx, NCOL * ng * nt + 1, sizeof *out->v);
        out->in = fx_calloc(ctx, nt, 1);
        rc = fx_ctx_code(ctx);
    }
    const long xcol = p->stress_against[0] ? run_hist_col(&h, p->stress_against) : 0;
    if (!rc && xcol < 0)
        rc = FX_FAIL_IN(ctx, FX_EINVAL, hp, 0, "stress: against: no channel '%s'",
                        p->stress_against);
    for (size_t i = 0; !rc && i < nt; i++) {
        out->t[i] = h.v[i * h.ncol];
        out->x[i] = h.v[i * h.ncol + (size_t)xcol];
    }
    for (size_t g = 0; !rc && g < ng; g++)
        for (int c = 0; !rc && c < NCOL; c++) {
            double *o = out->v + (NCOL * g + (size_t)c) * nt;
            if (c >= C_QS_STRAIN) {      /* scale_slow fills them, with a slow run */
                for (size_t i = 0; i < nt; i++) o[i] = NAN;
                continue;
            }
            char *nm = fx_aprintf(ctx, "%s.g%zu.%s", p->stress_body, g + 1, what[c]);
            const long col = nm ? run_hist_col(&h, nm) : -1;
            if (nm && col < 0)
                rc = FX_FAIL_IN(ctx, FX_EINVAL, hp, 0, "stress: no channel %s (simulate "
                                "--channel 'gauges %s' writes it)", nm, p->stress_body);
            for (size_t i = 0; col >= 0 && i < nt; i++) o[i] = h.v[i * h.ncol + (size_t)col];
            free(nm);
            if (!rc) rc = fx_ctx_code(ctx);
        }
    if (!rc) {
        out->nt = nt;
        out->ng = ng;
        out->win[0] = out->t[0];
        out->win[1] = out->t[nt - 1];
        struct fy_document *sj = run_json_load(jp);
        if (sj) {
            run_json_nums(sj, "/window", out->win, 2);
            fy_document_destroy(sj);
        }
        out->i0 = nt;
        for (size_t i = 0; i < nt; i++)
            if ((out->in[i] = dyn_in_window(out->t[i], out->win[0], out->win[1]))) {
                if (out->i0 == nt) out->i0 = i;
                out->i1 = i;
            }
    } else {
        recov_free(out);
    }
    run_hist_free(&h);
    free(hp);
    free(jp);
    return rc;
}

/* The slow run's samples over its window, by the 'against' value x
 * (ascending over the window), as the quasi-static columns of the fast run:
 * linear interpolation in x, times factor. */
static void scale_slow(recov *fast, const recov *slow, double factor)
{
    const size_t nt = fast->nt, ns = slow->nt, lo = slow->i0, hi = slow->i1;
    for (size_t g = 0; g < fast->ng; g++) {
        const double *so = slow->v + NCOL * ns * g;
        double *o = fast->v + NCOL * nt * g;
        for (size_t i = 0; i < nt; i++) {
            const double x = fast->x[i];
            if (!fast->in[i] || lo >= hi || x < slow->x[lo] || x > slow->x[hi]) continue;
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

/* stress.csv: every sample of the first ncol columns of every gauge. */
static fx_code write_csv(const run_plan *p, const char *path, const recov *r, int ncol,
                         const char *xlabel, fx_ctx *ctx)
{
    fx_ofile *of = NULL;
    if (fx_ofile_open(&of, path, ctx)) return fx_ctx_code(ctx);
    FILE *csv = fx_ofile_stream(of);
    const size_t nt = r->nt;
    fputs("t (s)", csv);
    if (p->stress_against[0]) fx_csv_field(csv, 1, xlabel, "");
    for (size_t g = 0; g < r->ng; g++)
        for (int c = 0; c < ncol; c++) {
            char sfx[40];
            snprintf(sfx, sizeof sfx, ".%s (%s)", what[c], unit[c]);
            fx_csv_field(csv, 1, p->gauge_name[g], sfx);
        }
    fputs("\n", csv);
    for (size_t i = 0; i < nt; i++) {
        fprintf(csv, "%.9g", r->t[i]);
        if (p->stress_against[0]) fprintf(csv, ",%.9g", r->x[i]);
        for (size_t g = 0; g < r->ng; g++)
            for (int c = 0; c < ncol; c++) fprintf(csv, ",%.9g", r->v[(NCOL * g + c) * nt + i]);
        fputs("\n", csv);
    }
    return fx_ofile_commit(&of, ctx);
}

/* .run/stress.json: the gauges and the summaries of every column. */
static fx_code write_json(const run_plan *p, const char *path, const recov *r, int ncol,
                          const long *elem, const double (*xyz)[3], int slow, double vslow,
                          double vfast, double factor, fx_ctx *ctx)
{
    fx_ofile *of = NULL;
    if (fx_ofile_open(&of, path, ctx)) return fx_ctx_code(ctx);
    cli_json j;
    cli_json_begin(&j, fx_ofile_stream(of));
    cli_json_str(&j, "body", p->stress_body);
    cli_json_str(&j, "quasi_static", slow ? "slow run" : p->quasi_static ? "inertia dropped"
                                                                      : "none");
    cli_json_bool(&j, "damping_in_ni", 1);
    cli_json_nums(&j, "window", r->win, 2);
    cli_json_int(&j, "samples", (long long)r->nt);
    if (slow) {
        cli_json_object(&j, "slow");
        cli_json_str(&j, "parameter", p->qs_param);
        cli_json_num(&j, "value", vslow);
        cli_json_num(&j, "case", vfast);
        cli_json_num(&j, "power", p->qs_power);
        cli_json_num(&j, "factor", factor);
        cli_json_object_end(&j);
    }
    cli_json_array(&j, "gauges");
    for (size_t g = 0; g < r->ng; g++) {
        cli_json_object(&j, NULL);
        cli_json_str(&j, "name", p->gauge_name[g]);
        cli_json_nums(&j, "at", p->gauge_at[g], 3);
        cli_json_int(&j, "element", elem[g]);
        cli_json_nums(&j, "centre", xyz[g], 3);
        cli_json_object_end(&j);
    }
    cli_json_array_end(&j);
    cli_json_array(&j, "channels");
    for (size_t g = 0; g < r->ng; g++)
        for (int c = 0; c < ncol; c++) {
            dyn_summary s;
            dyn_summarize(r->v + (NCOL * g + c) * r->nt, 1, r->in, r->nt, &s);
            s.unit = unit[c];
            if (!(s.name = fx_aprintf(ctx, "%s.%s", p->gauge_name[g], what[c]))) break;
            cli_json_summary(&j, &s);
            free((char *)s.name);
        }
    cli_json_array_end(&j);
    cli_json_end(&j);
    if (fx_ctx_code(ctx)) {
        fx_ofile_abort(&of);
        return fx_ctx_code(ctx);
    }
    return fx_ofile_commit(&of, ctx);
}

/* stress_G.svg: sigma_xx over the window, in MPa. */
static fx_code plot_gauge(const run_plan *p, const char *dir, const recov *r, size_t g, int slow,
                          const char *xlabel, fx_ctx *ctx)
{
    const size_t nt = r->nt, cnt = r->i1 - r->i0 + 1;
    const double *o = r->v + NCOL * nt * g;
    const int cols[3] = {C_SXX, slow ? C_QS_SXX : C_NI_SXX, C_NI_SXX};
    const char *lab[3] = {"vibration analysis", slow ? "quasi-static (slow run)"
                                                     : "quasi-static", "inertia dropped"};
    const int nser = slow ? 3 : p->quasi_static ? 2 : 1;
    double *sy = fx_malloc(ctx, 3 * cnt, sizeof *sy);
    char *title = fx_aprintf(ctx, "stress sigma_xx at gauge %s", p->gauge_name[g]);
    char *path = fx_aprintf(ctx, "%s/stress_%s.svg", dir, p->gauge_name[g]);
    fx_plot_series s[3];
    fx_code rc = fx_ctx_code(ctx);
    for (int k = 0; !rc && k < nser; k++) {
        for (size_t i = 0; i < cnt; i++) sy[k * cnt + i] = o[cols[k] * nt + r->i0 + i] / 1e6;
        s[k] = (fx_plot_series){lab[k], sy + k * cnt};
    }
    const fx_plot pl = {.title = title, .xlabel = xlabel, .ylabel = "stress (MPa)",
                        .x = r->x + r->i0, .n = cnt, .series = s, .nseries = (size_t)nser};
    if (!rc) rc = fx_plot_svg(path, &pl, NULL, ctx);
    free(sy);
    free(title);
    free(path);
    return rc;
}

fx_code run_stress(const run_plan *p, const char *dir, int slow, const long *elem,
                   const double (*xyz)[3], struct fy_document **json, fx_ctx *ctx)
{
    recov fast = {0}, sl = {0};
    char *path = NULL, *csv = NULL, *xl = NULL;
    double factor = NAN, vfast = NAN, vslow = NAN;
    *json = NULL;
    fx_code rc = recover(p, dir, "simulate", &fast, ctx);
    const int is_angle = !rc && p->stress_against[0] && unwrap_angle(p->stress_against, &fast);
    if (!rc && slow && !(rc = recover(p, dir, "simulate-qs", &sl, ctx))) {
        if (p->stress_against[0]) unwrap_angle(p->stress_against, &sl);
        for (size_t k = 0; k < p->nvar; k++)
            if (!strcmp(p->var[k].name, p->qs_param)) fx_parse_double(p->var[k].value, &vfast);
        fx_parse_double(p->qs_value, &vslow);
        factor = pow(vfast / vslow, p->qs_power);
        scale_slow(&fast, &sl, factor);
    }
    const int ncol = slow ? NCOL : p->quasi_static ? C_QS_STRAIN : C_NI_STRAIN;
    if (!rc) {
        xl = p->stress_against[0] ? fx_aprintf(ctx, "%s%s", p->stress_against,
                                               is_angle ? " (degrees)" : "")
                                  : fx_aprintf(ctx, "t (s)");
        csv = fx_aprintf(ctx, "%s/stress.csv", dir);
        path = fx_aprintf(ctx, "%s/.run/stress.json", dir);
        rc = fx_ctx_code(ctx);
    }
    if (!rc) rc = write_csv(p, csv, &fast, ncol, xl, ctx);
    if (!rc) rc = write_json(p, path, &fast, ncol, elem, xyz, slow, vslow, vfast, factor, ctx);
    for (size_t g = 0; !rc && fast.i0 < fast.nt && g < fast.ng; g++)
        rc = plot_gauge(p, dir, &fast, g, slow, xl, ctx);
    if (!rc && !(*json = run_json_load(path))) rc = FX_FAIL_IN(ctx, FX_EPARSE, path, 0, "not JSON");
    free(path);
    free(csv);
    free(xl);
    recov_free(&fast);
    recov_free(&sl);
    return rc;
}
