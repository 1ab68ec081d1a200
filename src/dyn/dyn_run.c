/* Running a study: integration, channel sampling, the summary over a
 * window, and the output files (CSV history, SVG plot, ParaView animation
 * through fe's VTU and PVD writers). */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "dyn_impl.h"
#include "dyn_study_impl.h"
#include "flexcms/fe.h"
#include "flexcms/io.h"
#include "flexcms/plot.h"

/* The stress at the gauges of the study's "gauges BODY" bodies at the
 * simulation's current state: DYN__GS_NCOMP values per gauge. */
typedef struct gset {
    dyn_gauges *g;
    size_t body, ng, nf;
    double *v, *e, *s, *yq;      /* values; 6 ng strain, stress; nf         */
} gset;

static void gsets_free(gset *gs, size_t n)
{
    for (size_t k = 0; gs && k < n; k++) {
        dyn_gauges_destroy(&gs[k].g);
        free(gs[k].v);
    }
    free(gs);
}

static gset *gsets_create(const dyn_study *st, fx_ctx *ctx)
{
    gset *gs = fx_calloc(ctx, st->ngbody + 1, sizeof *gs);
    for (size_t k = 0; gs && k < st->ngbody; k++) {
        gset *g = &gs[k];
        g->body = st->gbody[k];
        if (dyn_gauges_create(&g->g, st->m, g->body, ctx)) break;
        g->ng = dyn_gauges_count(g->g);
        g->nf = dyn_gauges_nelastic(g->g);
        g->v = fx_malloc(ctx, DYN__GS_NCOMP * g->ng + 12 * g->ng + g->nf, sizeof *g->v);
        if (!g->v) break;
        g->e = g->v + DYN__GS_NCOMP * g->ng;
        g->s = g->e + 6 * g->ng;
        g->yq = g->s + 6 * g->ng;
    }
    if (gs && fx_ctx_code(ctx)) {
        gsets_free(gs, st->ngbody);
        return NULL;
    }
    return gs;
}

/* Strain and stress of the simulation's elastic coordinates, and of the
 * quasi-static response q + Kf^-1 (Mf q'' + Df q') on its own q', q''. */
static void gsets_eval(gset *gs, size_t n, const dyn_sim *s, const dyn_model *m)
{
    for (size_t k = 0; k < n; k++) {
        gset *g = &gs[k];
        const double *q, *qd, *qdd;
        dyn_sim_elastic(s, m, g->body, &q, &qd, &qdd);
        dyn_gauges_eval(g->g, q, g->e, g->s);
        for (size_t j = 0; j < g->ng; j++) {
            double *v = g->v + DYN__GS_NCOMP * j;
            const double *sj = g->s + 6 * j;
            v[DYN__GS_STRAIN] = g->e[6 * j];
            v[DYN__GS_SXX] = sj[0];
            v[DYN__GS_SYY] = sj[1];
            v[DYN__GS_SXY] = sj[3];
            v[DYN__GS_VM] = dyn_von_mises(sj);
        }
        dyn_gauges_quasi_static(g->g, q, qd, qdd, g->yq);
        dyn_gauges_eval(g->g, g->yq, g->e, g->s);
        for (size_t j = 0; j < g->ng; j++) {
            double *v = g->v + DYN__GS_NCOMP * j;
            v[DYN__GS_NI_STRAIN] = g->e[6 * j];
            v[DYN__GS_NI_SXX] = g->s[6 * j];
            v[DYN__GS_NI_VM] = dyn_von_mises(g->s + 6 * j);
        }
    }
}

static double channel_value(const dyn_sim *s, const dyn_model *m, const dyn__chan *c,
                            const gset *gs)
{
    double v[3];
    dyn_energy e;
    switch (c->kind) {
    case DYN__CH_ANGLE: return dyn_joint_coord(s, c->idx);
    case DYN__CH_RATE: return dyn_joint_rate(s, c->idx);
    case DYN__CH_REACTION: dyn_joint_reaction(s, c->idx, v); return v[c->comp];
    case DYN__CH_POSITION: dyn_point_position(s, c->idx, v); return v[c->comp];
    case DYN__CH_MODAL:
        return dyn_sim_q(s)[dyn_body_offset(m, c->idx) + (m->dim == 3 ? 7 : 3) + (size_t)c->comp];
    case DYN__CH_STRAIN: return dyn_gauge_strain(s, c->idx);
    case DYN__CH_STRESS: return dyn_gauge_stress(s, c->idx);
    case DYN__CH_ENERGY:
        dyn_sim_energy(s, &e);
        return c->comp == 0 ? e.kinetic : c->comp == 1 ? e.strain : c->comp == 2 ? e.gravity
               : c->comp == 3 ? e.spring : e.total;
    case DYN__CH_MOMENT: dyn_joint_moment(s, c->idx, v); return v[c->comp];
    case DYN__CH_MOMENTUM: {
        double P[3], H[3];
        dyn_sim_momentum(s, P, H);
        return c->comp < 3 ? P[c->comp] : H[c->comp - 3];
    }
    case DYN__CH_TORQUE: return dyn_joint_torque(s, c->idx);
    case DYN__CH_MOTOR: return dyn_joint_motor(s, c->idx);
    case DYN__CH_GSTRESS: return gs[c->idx].v[c->comp];
    case DYN__CH_BGAUGE: {
        const size_t nf = dyn_body_nelastic(m, c->idx);
        const double *qf = dyn_sim_q(s) + dyn_body_offset(m, c->idx) + (m->dim == 3 ? 7 : 3);
        double sg[6] = {0, 0, 0, 0, 0, 0};
        for (int k = 0; k < (c->comp < 6 ? 1 : 6); k++)
            for (size_t j = 0; j < nf; j++) sg[k] += c->w[k * nf + j] * qf[j];
        return c->comp < 6 ? sg[0] : dyn_von_mises(sg);
    }
    case DYN__CH_ELASTIC: {
        /* E q_f: the point's elastic displacement in its body's moving
         * frame (A' of the global difference, computed directly). */
        const dyn__point *p = &m->points[c->idx];
        const dyn__body *b = &m->bodies[p->body];
        const size_t dim = (size_t)m->dim;
        const double *qf = dyn_sim_q(s) + b->off + dyn__nframe(m);
        double u[3] = {0, 0, 0};
        for (size_t j = 0; p->E && j < b->nf; j++)
            for (size_t a = 0; a < dim; a++) u[a] += p->E[a + dim * j] * qf[j];
        return c->comp < 3 ? u[c->comp] : sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    }
    case DYN__CH_DEVIATION: {
        /* the rigid arm at the commanded (motor) angles, else the actual */
        double r[3];
        if (c->robot) {
            const dyn__robot *rb = c->robot;
            for (size_t i = 0; i < dyn_urdf_njoints(rb->u); i++) {
                const size_t j = rb->joint[i];
                rb->q[i] = j == SIZE_MAX ? 0.0 : dyn_joint_motor(s, j);
                if (isnan(rb->q[i])) rb->q[i] = dyn_joint_coord(s, j);
            }
            dyn_urdf_frame f;
            dyn__urdf_link_frame(rb->u, rb->q, c->link, &f);
            dyn_urdf_frame_point(&f, m->points[c->idx].x, r);
        } else {
            const dyn__arm *a = c->arm;
            double th[DYN__ARM_MAX];
            for (size_t i = 0; i <= c->link; i++) {
                th[i] = dyn_joint_motor(s, a->joint[i]);
                if (isnan(th[i])) th[i] = dyn_joint_coord(s, a->joint[i]);
            }
            dyn__arm_point(a, c->link, th, m->points[c->idx].x, r);
        }
        dyn_point_position(s, c->idx, v);
        for (int i = 0; i < 3; i++) v[i] -= r[i];
        return c->comp < 3 ? v[c->comp] : sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    }
    }
    return NAN;
}

static fx_code make_dir(const char *dir, fx_ctx *ctx)
{
    if (mkdir(dir, 0777) != 0 && errno != EEXIST)
        return FX_FAIL_IN(ctx, FX_EIO, dir, 0, "cannot create the output folder: %s",
                          strerror(errno));
    return FX_OK;
}

/* A frame: flexible bodies with a mesh as their deformed mesh (recovered
 * displacements in the moving frame), the others as the polyline through
 * their points. */
static int has_mesh(const dyn_study *st, size_t body)
{
    for (size_t i = 0; i < st->nmesh; i++)
        if (st->mesh[i].body == body) return 1;
    return 0;
}

/* Node k of a body's mesh where the state q puts it: R + A (x0 + W q_f),
 * A the frame's rotation (planar angle, or spatial Euler parameters). */
static void mesh_node(const dyn_model *m, const dyn__mesh *ms, const double *q, size_t k,
                      double x[3])
{
    const dyn__body *b = &m->bodies[ms->body];
    const size_t nf = b->nf, d = m->dim == 3 ? 3 : 2, nfr = d == 3 ? 7 : 3;
    const double *qb = q + b->off, *x0 = fe_model_node_xyz(ms->fm, k), *w = ms->W + d * nf * k;
    double p[3] = {x0[0], x0[1], d == 3 ? x0[2] : 0.0}, A[9];
    for (size_t c = 0; c < d; c++)
        for (size_t j = 0; j < nf; j++) p[c] += w[c * nf + j] * qb[nfr + j];
    if (d == 3) {
        dyn__ep_rot(qb + 3, A);
        dyn__mat3v(A, p, x);
        for (int r = 0; r < 3; r++) x[r] += qb[r];
    } else {
        const double c = cos(qb[2]), sn = sin(qb[2]);
        x[0] = qb[0] + c * p[0] - sn * p[1];
        x[1] = qb[1] + sn * p[0] + c * p[1];
        x[2] = 0.0;
    }
}

static fx_code write_frame(const dyn_sim *s, const dyn_study *st, const char *path,
                           fx_ctx *ctx)
{
    const dyn_model *m = st->m;
    fe_model *fm = NULL;
    /* the points of each body joined in order (a stick figure), then the
     * meshes of flexible bodies */
    if (fe_model_create(&fm, m->dim == 3 ? 3 : 2, ctx)) return fx_ctx_code(ctx);
    fx_code rc = FX_OK;
    long eid = 1;
    for (size_t p = 0; p < m->npoints && !rc; p++) {
        double x[3];
        dyn_point_position(s, p, x);
        rc = fe_model_add_node(fm, (long)p + 1, x[0], x[1], m->dim == 3 ? x[2] : 0.0, ctx);
    }
    for (size_t b = 0; b < m->nbodies && !rc; b++) {
        if (has_mesh(st, b)) continue;
        long prev = 0;
        for (size_t p = 0; p < m->npoints && !rc; p++) {
            if (m->points[p].body != b) continue;
            if (prev) {
                const long nodes[2] = {prev, (long)p + 1};
                rc = fe_model_add_element(fm, eid++, FE_TRUSS2, nodes, (int)b, ctx);
            }
            prev = (long)p + 1;
        }
    }
    long base = (long)m->npoints;
    const double *q = dyn_sim_q(s);
    for (size_t i = 0; i < st->nmesh && !rc; i++) {
        const dyn__mesh *ms = &st->mesh[i];
        const size_t nn = fe_model_nnodes(ms->fm);
        for (size_t k = 0; k < nn && !rc; k++) {
            double x[3];
            mesh_node(m, ms, q, k, x);
            rc = fe_model_add_node(fm, base + (long)k + 1, x[0], x[1], x[2], ctx);
        }
        for (size_t e = 0; e < fe_model_nelements(ms->fm) && !rc; e++) {
            fe_element_view v;
            fe_model_element(ms->fm, e, &v);
            long nodes[32];
            for (int a = 0; a < v.nnodes && a < 32; a++)
                nodes[a] = base + fe_model_node_index(ms->fm, v.nodes[a]) + 1;
            rc = fe_model_add_element(fm, eid++, v.type, nodes, (int)ms->body, ctx);
        }
        base += (long)nn;
    }
    if (!rc) rc = fe_model_write_vtu(fm, path, NULL, 0, ctx);
    fe_model_destroy(&fm);
    return rc;
}

/* Frames written (paths relative to the output folder) and their times. */
typedef struct frames {
    char **name;
    double *t;
    size_t n, cap;
} frames;

static void frames_free(frames *f)
{
    for (size_t i = 0; i < f->n; i++) free(f->name[i]);
    free(f->name);
    free(f->t);
}

/* Writes the mechanism's frame now as STEM_NNNNN.vtu and records it. */
static fx_code add_frame(frames *f, const char *stem, const dyn_sim *s, const dyn_study *st,
                         const char *outdir, fx_ctx *ctx)
{
    if (f->n == f->cap) {
        const size_t nc = f->cap ? 2 * f->cap : 64;
        char **pn = fx_realloc(ctx, f->name, nc, sizeof *pn);
        if (pn) f->name = pn;
        double *pt = pn ? fx_realloc(ctx, f->t, nc, sizeof *pt) : NULL;
        if (pt) f->t = pt;
        if (!pn || !pt) return fx_ctx_code(ctx);
        f->cap = nc;
    }
    char *rel = fx_aprintf(ctx, "%s_%05zu.vtu", stem, f->n);
    char *path = rel ? fx_aprintf(ctx, "%s/%s", outdir, rel) : NULL;
    fx_code rc = path ? write_frame(s, st, path, ctx) : fx_ctx_code(ctx);
    free(path);
    if (rc) {
        free(rel);
        return rc;
    }
    f->name[f->n] = rel;
    f->t[f->n++] = dyn_sim_time(s);
    return FX_OK;
}

/* Snapshot k of the study's nsnap, evenly over the summary window, both
 * ends included. */
static double snap_time(const dyn_study *st, size_t k)
{
    return st->nsnap < 2 ? st->win0
                         : st->win0 + (st->win1 - st->win0) * (double)k / (double)(st->nsnap - 1);
}

/* The plotted channels against time (outputs.plot); the y axis names the
 * unit when they share one. */
static fx_code write_svg(const dyn_study *st, const double *data, size_t ns, size_t stride,
                         const char *path, fx_ctx *ctx)
{
    fx_plot_series *ser = fx_calloc(ctx, st->nch ? st->nch : 1, sizeof *ser);
    char **label = fx_calloc(ctx, st->nch ? st->nch : 1, sizeof *label);
    fx_code rc = FX_OK;
    if (!ser || !label) goto done;
    size_t np = 0;
    const char *unit = NULL;
    int same = 1;
    for (size_t c = 0; c < st->nch; c++) {
        if (!st->ch[c].plot) continue;
        const size_t n = strlen(st->ch[c].name) + strlen(st->ch[c].unit) + 4;
        if (!(label[np] = fx_malloc(ctx, n, 1))) goto done;
        snprintf(label[np], n, "%s (%s)", st->ch[c].name, st->ch[c].unit);
        ser[np] = (fx_plot_series){label[np], data + 1 + c};
        np++;
        if (unit && strcmp(unit, st->ch[c].unit)) same = 0;
        unit = st->ch[c].unit;
    }
    const fx_plot p = {.xlabel = "t (s)", .ylabel = same ? unit : NULL, .x = data, .n = ns,
                       .stride = stride, .series = ser, .nseries = np};
    rc = fx_plot_svg(path, &p, NULL, ctx);
done:
    if (!rc) rc = fx_ctx_code(ctx);
    for (size_t c = 0; label && c < st->nch; c++) free(label[c]);
    free(label);
    free(ser);
    return rc;
}

int dyn_in_window(double t, double w0, double w1)
{
    return t >= w0 - 1e-12 && t <= w1 + 1e-12;
}

void dyn_summarize(const double *x, size_t stride, const unsigned char *in, size_t n,
                   dyn_summary *out)
{
    double s1 = 0, s2 = 0, mn = INFINITY, mx = -INFINITY;
    size_t cnt = 0;
    for (size_t k = 0; k < n; k++) {
        const double v = x[k * stride];
        if (!in[k] || !isfinite(v)) continue;
        s1 += v;
        s2 += v * v;
        mn = fmin(mn, v);
        mx = fmax(mx, v);
        cnt++;
    }
    memset(out, 0, sizeof *out);
    out->mean = cnt ? s1 / (double)cnt : NAN;
    out->rms = cnt ? sqrt(s2 / (double)cnt) : NAN;
    out->min = cnt ? mn : NAN;
    out->max = cnt ? mx : NAN;
    out->peak = cnt ? fmax(fabs(mn), fabs(mx)) : NAN;
}

fx_code dyn_study_run(dyn_study *st, const char *outdir, dyn_run_info *info, fx_ctx *ctx)
{
    memset(info, 0, sizeof *info);
    dyn_sim *s = NULL;
    double *data = NULL;
    char *path = NULL;
    unsigned char *in = NULL;
    frames an = {0}, sn = {0};
    fx_ofile *csv = NULL;
    fx_code rc = FX_OK;
    const size_t nch = st->nch, stride = nch + 1;
    const double max_steps = st->max_steps > 0 ? st->max_steps : DYN_STUDY_MAX_STEPS;
    if (!(st->t_end / st->opts.h <= max_steps))
        return FX_FAIL_IN(ctx, FX_EINVAL, st->path, 0, "analysis: t_end / step = %.3g / %.3g "
                          "= %.3g steps, more than %.3g (--max-steps N allows more)",
                          st->t_end, st->opts.h, st->t_end / st->opts.h, max_steps);
    if (outdir && make_dir(outdir, ctx)) return fx_ctx_code(ctx);
    if (outdir) {
        /* the old set's manifest goes first: until the new one is written
         * last, the folder is not a set (frames and animation.pvd of two
         * runs would mix after a kill) */
        char *mf = fx_aprintf(ctx, "%s/manifest.txt", outdir);
        if (!mf) return fx_ctx_code(ctx);
        const int bad = unlink(mf) && errno != ENOENT;
        if (bad) FX_FAIL_IN(ctx, FX_EIO, mf, 0, "cannot remove: %s", strerror(errno));
        free(mf);
        if (bad) return fx_ctx_code(ctx);
        fx_remove_stale_tmp(outdir);
    }
    gset *gs = gsets_create(st, ctx);
    if (!gs) return fx_ctx_code(ctx);
    if (dyn_sim_create(&s, st->m, &st->opts, ctx)) {
        gsets_free(gs, st->ngbody);
        return fx_ctx_code(ctx);
    }
    if (st->static_start) {
        /* the static equilibrium at t = 0 near the assembled pose */
        dyn_lin_opts lo;
        dyn_lin_opts_default(&lo);
        lo.equilibrium = 1;
        dyn_linear *l = NULL;
        if (dyn_linearize(s, &lo, &l, ctx) || dyn_sim_restart(s, l->q, ctx)) {
            dyn_linear_destroy(&l);
            dyn_sim_destroy(&s);
            gsets_free(gs, st->ngbody);
            return fx_ctx_code(ctx);
        }
        fx_info(ctx, "static start: equilibrium in %d Newton iterations, residual %.3g",
                l->eq_iters, l->residual);
        dyn_linear_destroy(&l);
    }
    /* samples: the initial state, then every `every` steps */
    size_t cap = 1024, ns = 0;
    data = fx_malloc(ctx, cap * stride, sizeof *data);
    free(st->sum);
    st->sum = fx_calloc(ctx, nch + 1, sizeof *st->sum);
    if (!data || !st->sum) goto fail;
    const int anim = outdir && st->anim_every > 0, snap = outdir && st->nsnap > 0;
    for (int k = 0; k < 2; k++) {
        if (!(k ? snap : anim)) continue;
        if (!(path = fx_aprintf(ctx, "%s/%s", outdir, k ? "snapshots" : "frames")) ||
            make_dir(path, ctx))
            goto fail;
        fx_remove_stale_tmp(path);
        free(path);
        path = NULL;
    }
    double wall = 0.0;
    size_t step = 0;
    for (;;) {
        const int sample = step % st->every == 0;
        if (sample) {
            if (ns == cap) {
                double *p = fx_realloc(ctx, data, 2 * cap * stride, sizeof *data);
                if (!p) goto fail;
                data = p;
                cap *= 2;
            }
            double *row = data + ns * stride;
            row[0] = dyn_sim_time(s);
            gsets_eval(gs, st->ngbody, s, st->m);
            for (size_t c = 0; c < nch; c++)
                row[1 + c] = channel_value(s, st->m, &st->ch[c], gs);
            ns++;
        }
        if (anim && step % st->anim_every == 0 && add_frame(&an, "frames/frame", s, st,
                                                             outdir, ctx))
            goto fail;
        /* each snapshot at the first step at or past its instant */
        while (snap && sn.n < st->nsnap &&
               dyn_sim_time(s) >= snap_time(st, sn.n) - 1e-9 * st->opts.h)
            if (add_frame(&sn, "snapshots/snap", s, st, outdir, ctx)) goto fail;
        if (dyn_sim_time(s) >= st->t_end - 1e-9 * st->opts.h) break;
        const double t0 = fx_wtime();
        if (dyn_sim_step(s, st->t_end, ctx)) goto fail;
        wall += fx_wtime() - t0;
        fx_progress(ctx, "simulate", dyn_sim_time(s), st->t_end);
        step++;
    }
    fx_progress_end(ctx);
    fx_timing_add(ctx, "integrate", wall);
    /* summary over the window */
    if (!(in = fx_malloc(ctx, ns, 1))) goto fail;
    for (size_t k = 0; k < ns; k++) in[k] = (unsigned char)dyn_in_window(data[k * stride],
                                                                       st->win0, st->win1);
    for (size_t c = 0; c < nch; c++) {
        dyn_summarize(data + 1 + c, stride, in, ns, &st->sum[c]);
        st->sum[c].name = st->ch[c].name;
        st->sum[c].unit = st->ch[c].unit;
    }
    info->nchannels = nch;
    info->ch = st->sum;
    info->win0 = st->win0;
    info->win1 = st->win1;
    info->nsamples = ns;
    info->nframes = an.n;
    info->nsnapshots = sn.n;
    info->wall_s = wall;
    dyn_sim_stats(s, &info->stats);
    if (outdir) {
        const double t0 = fx_wtime();
        free(st->csv);
        free(st->svg);
        free(st->pvd);
        free(st->snap_pvd);
        st->pvd = st->snap_pvd = NULL;
        if (!(st->csv = fx_aprintf(ctx, "%s/history.csv", outdir)) ||
            !(st->svg = fx_aprintf(ctx, "%s/plot.svg", outdir)) ||
            (anim && !(st->pvd = fx_aprintf(ctx, "%s/animation.pvd", outdir))) ||
            (snap && !(st->snap_pvd = fx_aprintf(ctx, "%s/snapshots.pvd", outdir))))
            goto fail;
        info->csv = st->csv;
        info->svg = st->svg;
        info->pvd = st->pvd;
        info->snapshots = st->snap_pvd;
        if (fx_ofile_open(&csv, info->csv, ctx)) goto fail;
        FILE *fp = fx_ofile_stream(csv);
        fprintf(fp, "# flexcms simulate: %s\n", st->path);
        fprintf(fp, "t (s)");
        for (size_t c = 0; c < nch; c++) {
            char *sfx = fx_aprintf(ctx, " (%s)", st->ch[c].unit);
            if (!sfx) goto fail;
            fx_csv_field(fp, 1, st->ch[c].name, sfx);   /* a name may hold a comma */
            free(sfx);
        }
        fprintf(fp, "\n");
        for (size_t k = 0; k < ns; k++) {
            fprintf(fp, "%.9g", data[k * stride]);
            for (size_t c = 0; c < nch; c++) fprintf(fp, ",%.9g", data[k * stride + 1 + c]);
            fprintf(fp, "\n");
        }
        if (fx_ofile_commit(&csv, ctx)) goto fail;
        if (ns > 0 && write_svg(st, data, ns, stride, info->svg, ctx)) goto fail;
        if (anim && fe_write_pvd(info->pvd, (const char *const *)an.name, an.t, an.n, ctx))
            goto fail;
        if (snap && fe_write_pvd(info->snapshots, (const char *const *)sn.name, sn.t, sn.n,
                                 ctx))
            goto fail;
        /* last: the files of this run, one set */
        const char **set = fx_malloc(ctx, an.n + sn.n + 4, sizeof *set);
        if (!set) goto fail;
        size_t n = 0;
        set[n++] = "history.csv";
        if (ns > 0) set[n++] = "plot.svg";
        if (anim) set[n++] = "animation.pvd";
        if (snap) set[n++] = "snapshots.pvd";
        for (size_t i = 0; i < an.n; i++) set[n++] = an.name[i];
        for (size_t i = 0; i < sn.n; i++) set[n++] = sn.name[i];
        const fx_code mc = fx_manifest_write(outdir, set, n, ctx);
        free(set);
        if (mc) goto fail;
        fx_timing_add(ctx, "write", fx_wtime() - t0);
    }
    goto done;
fail:
    rc = fx_ctx_code(ctx);
    fx_progress_end(ctx);
done:
    fx_ofile_abort(&csv);
    frames_free(&an);
    frames_free(&sn);
    free(data);
    free(in);
    free(path);
    gsets_free(gs, st->ngbody);
    dyn_sim_destroy(&s);
    return rc;
}
