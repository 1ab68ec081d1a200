/* flexcms run: the stage table (docs/run.md, "What happens").  Each stage
 * of a case is one command (a flexcms sub-command or gmsh; the study
 * substitution, the stress recovery and the report are `flexcms run
 * --stage NAME`) with the files it reads and the files it writes declared,
 * so a build file (Ninja, Snakemake) is written from the table and the
 * engine decides what runs.  Every path a stage writes is inside the case
 * folder. */
#include <libgen.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "flexcms/io.h"
#include "fx_config.h"
#include "run.h"

static fx_code nomem(fx_ctx *ctx, const char *what)
{
    return FX_FAIL(ctx, FX_ENOMEM, "stage %s: its command line", what);
}

/* Appends a copy of s to l. */
fx_code run_list_add(run_list *l, const char *s, fx_ctx *ctx)
{
    if (l->n + 2 > l->cap) {
        const size_t cap = l->cap ? 2 * l->cap : 16;
        char **v = realloc(l->v, cap * sizeof *v);
        if (!v) return nomem(ctx, "a list");
        l->v = v;
        l->cap = cap;
    }
    if (!(l->v[l->n] = strdup(s))) return nomem(ctx, "a list");
    l->v[++l->n] = NULL;     /* argv stays NULL-terminated */
    return FX_OK;
}

static fx_code add(run_list *l, const char *s, fx_ctx *ctx) { return run_list_add(l, s, ctx); }

static fx_code add2(run_list *l, const char *a, const char *b, fx_ctx *ctx)
{
    fx_code rc = add(l, a, ctx);
    return rc ? rc : add(l, b, ctx);
}

static fx_code addl(run_list *l, const char *opt, const run_list *v, fx_ctx *ctx)
{
    fx_code rc = FX_OK;
    for (size_t i = 0; i < v->n && !rc; i++) rc = opt ? add2(l, opt, v->v[i], ctx)
                                                      : add(l, v->v[i], ctx);
    return rc;
}

/* A path inside the case folder (malloc'ed), or NULL with the error set. */
static char *in_dir(const run_case *c, const char *rel, fx_ctx *ctx)
{
    return fx_aprintf(ctx, "%s/%s", c->dir, rel);
}

/* Adds dir/rel to l. */
static fx_code add_path(const run_case *c, run_list *l, const char *rel, fx_ctx *ctx)
{
    char *s = in_dir(c, rel, ctx);
    if (!s) return fx_ctx_code(ctx);
    fx_code rc = add(l, s, ctx);
    free(s);
    return rc;
}

static fx_code add_num(run_list *l, const char *opt, const char *fmt, double v, fx_ctx *ctx)
{
    char buf[64];
    snprintf(buf, sizeof buf, fmt, v);
    return add2(l, opt, buf, ctx);
}

/* The flexcms sub-command cmd, model options first when it reads the model. */
static fx_code flexcms(const run_case *c, run_stage_def *s, const char *cmd, int model,
                       fx_ctx *ctx)
{
    fx_code rc;
    if ((rc = add(&s->argv, c->self, ctx)) || (rc = add(&s->argv, cmd, ctx))) return rc;
    if (!model) return FX_OK;
    if ((rc = add(&s->argv, c->model, ctx)) || (rc = add(&s->in, c->model, ctx))) return rc;
    if (c->p->dim && (rc = add_num(&s->argv, "--dim", "%.0f", (double)c->p->dim, ctx)))
        return rc;
    return addl(&s->argv, "--section", &c->p->sections, ctx);
}

static fx_code interface_args(const run_case *c, run_stage_def *s, fx_ctx *ctx)
{
    const run_plan *p = c->p;
    fx_code rc;
    if ((rc = addl(&s->argv, "--interface", &p->interface, ctx)) ||
        (rc = addl(&s->argv, "--joint", &p->joints, ctx)))
        return rc;
    return p->modes >= 0 ? add_num(&s->argv, "-n", "%.0f", (double)p->modes, ctx)
                         : add_num(&s->argv, "--fmax", "%.17g", p->fmax, ctx);
}

/* gmsh keywords that run other programs or read other files (a Merge'd
 * .geo runs its SystemCall: Merge "x.geo" ran one without allow_scripts). */
static const char *geo_script_word(const char *geo, fx_ctx *ctx)
{
    static const char *const words[] = {"SystemCall", "NonBlockingSystemCall", "OnelabRun",
                                        "Include", "Merge", NULL};
    char *text = run_read_file(geo);
    if (!text) {
        FX_FAIL_IN(ctx, FX_EIO, geo, 0, "cannot read the geometry file");
        return "";
    }
    const char *hit = NULL;
    for (size_t i = 0; words[i] && !hit; i++)
        if (strstr(text, words[i])) hit = words[i];
    free(text);
    return hit;
}

static fx_code build_mesh(run_case *c, run_stage_def *s, fx_ctx *ctx)
{
    const run_plan *p = c->p;
    fx_code rc;
    if (!p->allow_scripts) {
        const char *w = geo_script_word(p->geometry, ctx);
        if (w && !w[0]) return fx_ctx_code(ctx);
        if (w)
            return FX_FAIL_IN(ctx, FX_EINVAL, p->geometry, 0, "the geometry uses '%s', with "
                              "which gmsh runs other programs or reads other files; set "
                              "'allow_scripts: true' in the pipeline's model: to allow it", w);
    }
    char dim[8];
    snprintf(dim, sizeof dim, "-%d", p->gmsh_dim);
    /* -nopopup: no dialogs; unless scripts are allowed, no Python
     * interpreter for a script's ONELAB calls */
    if ((rc = add(&s->argv, c->gmsh, ctx)) || (rc = add(&s->argv, "-nopopup", ctx)) ||
        (!p->allow_scripts && (rc = add2(&s->argv, "-pyinterpreter", "/bin/false", ctx))) ||
        (rc = add(&s->argv, dim, ctx)))
        return rc;
    for (size_t i = 0; i < p->gmsh_set.n && !rc; i++) {
        const char *kv = p->gmsh_set.v[i], *eq = strchr(kv, '=');
        char *k = strndup(kv, (size_t)(eq - kv));
        if (!k) return nomem(ctx, "mesh");
        if (!(rc = add(&s->argv, "-setnumber", ctx))) rc = add2(&s->argv, k, eq + 1, ctx);
        free(k);
    }
    /* gmsh writes to a temporary name that run --stage renames (kinds[]
     * below): a failed mesh leaves none */
    if (rc || (rc = add2(&s->argv, "-format", "msh41", ctx)) ||
        (rc = add(&s->argv, p->geometry, ctx)) || (rc = add(&s->in, p->geometry, ctx)) ||
        (rc = add_path(c, &s->out, "mesh.msh", ctx)))
        return rc;
    char *tmp = in_dir(c, "mesh.tmp.msh", ctx);
    rc = tmp ? add2(&s->argv, "-o", tmp, ctx) : fx_ctx_code(ctx);
    free(tmp);
    return rc;
}

/* The model of a URDF robot's link: flexcms link --deck-only writes its
 * mesh and the deck link.inp (joint nodes, bores tied, density scaled to
 * the URDF mass) into the case folder. */
static fx_code build_link(run_case *c, run_stage_def *s, fx_ctx *ctx)
{
    const run_plan *p = c->p;
    fx_code rc = flexcms(c, s, "link", 0, ctx);
    if (!rc) rc = add2(&s->argv, p->link_urdf, p->link_name, ctx);
    if (!rc && strncmp(p->link_urdf, "package://", 10)) rc = add(&s->in, p->link_urdf, ctx);
    /* the stage runs in the case folder */
    if (!rc) rc = add2(&s->argv, "-o", ".", ctx);
    if (!rc) rc = add2(&s->argv, "--name", "link", ctx);
    if (!rc) rc = add(&s->argv, "--deck-only", ctx);
    if (!rc && p->link_size > 0) rc = add_num(&s->argv, "--size", "%.17g", p->link_size, ctx);
    for (size_t i = 0; i < c->npkg && !rc; i++) rc = add2(&s->argv, "--package", c->pkg[i], ctx);
    if (!rc) rc = addl(&s->argv, NULL, &p->link_args, ctx);
    return rc ? rc : add(&s->out, c->model, ctx);
}

static fx_code build_assemble(run_case *c, run_stage_def *s, fx_ctx *ctx)
{
    const run_plan *p = c->p;
    char *vtu = in_dir(c, "mesh.vtu", ctx), *mtx = in_dir(c, "matrices", ctx);
    fx_code rc = vtu && mtx ? flexcms(c, s, "assemble", 1, ctx) : fx_ctx_code(ctx);
    if (!rc) rc = add2(&s->argv, "--vtu", vtu, ctx);
    if (!rc) rc = add(&s->out, vtu, ctx);
    if (!rc && p->eig && !(rc = add2(&s->argv, "--mtx", mtx, ctx)) &&
        !(rc = add_path(c, &s->out, "matrices/K.mtx", ctx)) &&
        !(rc = add_path(c, &s->out, "matrices/M.mtx", ctx)))
        rc = add_path(c, &s->out, "matrices/dofs.txt", ctx);
    if (!rc) rc = addl(&s->argv, NULL, &p->assemble_args, ctx);
    free(vtu);
    free(mtx);
    return rc;
}

static fx_code build_modes(run_case *c, run_stage_def *s, fx_ctx *ctx)
{
    const run_plan *p = c->p;
    char *mtx = in_dir(c, "matrices", ctx), *csv = in_dir(c, "modes.csv", ctx);
    char *shapes = in_dir(c, "modes_shapes.mtx", ctx);
    fx_code rc = mtx && csv && shapes ? flexcms(c, s, "modes", 0, ctx) : fx_ctx_code(ctx);
    if (!rc) rc = add(&s->argv, mtx, ctx);
    if (!rc) rc = p->eig_fmax > 0 ? add_num(&s->argv, "--fmax", "%.17g", p->eig_fmax, ctx)
                                  : add_num(&s->argv, "-n", "%.0f",
                                            (double)(p->eig_n > 0 ? p->eig_n : 10), ctx);
    if (!rc) rc = add2(&s->argv, "--csv", csv, ctx);
    if (!rc) rc = add2(&s->argv, "--modes-out", shapes, ctx);   /* the report's pictures */
    if (!rc) rc = addl(&s->argv, NULL, &p->eig_args, ctx);
    if (!rc) rc = add_path(c, &s->in, "matrices/K.mtx", ctx);
    if (!rc) rc = add_path(c, &s->in, "matrices/M.mtx", ctx);
    if (!rc) rc = add_path(c, &s->in, "matrices/dofs.txt", ctx);
    if (!rc) rc = add(&s->out, csv, ctx);
    if (!rc) rc = add(&s->out, shapes, ctx);
    free(mtx);
    free(csv);
    free(shapes);
    return rc;
}

/* What the in-process stages need from the mesh: the gauges' elements and
 * the largest node id (joint centre nodes follow it); read once. */
fx_code run_case_facts(run_case *c, fx_ctx *ctx)
{
    if (c->have_facts || (!c->p->ngauge && !c->p->joints.n)) return FX_OK;
    const size_t n = c->p->ngauge ? c->p->ngauge : 1;
    if ((!c->gauge_elem && !(c->gauge_elem = fx_malloc(ctx, n, sizeof *c->gauge_elem))) ||
        (!c->gauge_xyz && !(c->gauge_xyz = fx_malloc(ctx, n, sizeof *c->gauge_xyz))) ||
        (!c->gauge_xi && !(c->gauge_xi = fx_malloc(ctx, n, sizeof *c->gauge_xi))))
        return fx_ctx_code(ctx);
    fx_code rc = run_gauge_elements(c->p, c->model, c->gauge_elem, c->gauge_xyz, c->gauge_xi,
                                    &c->max_node, ctx);
    c->have_facts = !rc;
    return rc;
}

void run_case_free(run_case *c)
{
    free(c->gauge_elem);
    free(c->gauge_xyz);
    free(c->gauge_xi);
    c->gauge_elem = NULL;
    c->gauge_xyz = c->gauge_xi = NULL;
    c->have_facts = 0;
}

static fx_code build_reduce(run_case *c, run_stage_def *s, fx_ctx *ctx)
{
    const run_plan *p = c->p;
    fx_code rc;
    if ((rc = flexcms(c, s, "reduce", 1, ctx)) ||
        (rc = interface_args(c, s, ctx)) ||
        (p->recover[0] && (rc = add2(&s->argv, "--recover", p->recover, ctx))))
        return rc;
    /* the element nearest each point is found by reduce in the mesh it
     * reads: the command holds no fact of a mesh not yet made */
    for (size_t g = 0; g < p->ngauge && !rc; g++) {
        const double *at = p->gauge_at[g], *xi = p->gauge_xi[g];
        char gs[200];
        int n = snprintf(gs, sizeof gs, "%.17g,%.17g,%.17g", at[0], at[1], at[2]);
        if (!isnan(xi[0]))
            snprintf(gs + n, sizeof gs - (size_t)n, ":%.17g,%.17g,%.17g", xi[0], xi[1], xi[2]);
        rc = add2(&s->argv, "--gauge-at", gs, ctx);
    }
    char *body = rc ? NULL : in_dir(c, "body.h5", ctx);
    if (!rc && !body) rc = fx_ctx_code(ctx);
    if (!rc) rc = addl(&s->argv, NULL, &p->reduce_args, ctx);
    if (!rc) rc = add2(&s->argv, "-o", body, ctx);
    if (!rc) rc = add(&s->out, body, ctx);
    free(body);
    return rc;
}

static fx_code build_info(run_case *c, run_stage_def *s, fx_ctx *ctx)
{
    char *body = in_dir(c, "body.h5", ctx);
    fx_code rc = body ? flexcms(c, s, "info", 0, ctx) : fx_ctx_code(ctx);
    if (!rc) rc = add(&s->argv, body, ctx);
    if (!rc) rc = add(&s->in, body, ctx);
    free(body);
    return rc;
}

static fx_code build_compare(run_case *c, run_stage_def *s, fx_ctx *ctx)
{
    const run_plan *p = c->p;
    fx_code rc;
    if ((rc = flexcms(c, s, "compare", 1, ctx)) || (rc = interface_args(c, s, ctx)) ||
        (rc = addl(&s->argv, "--fix", &p->fix, ctx)) ||
        (p->compare_k > 0 &&
         (rc = add_num(&s->argv, "--compare", "%.0f", (double)p->compare_k, ctx))))
        return rc;
    if (p->sweep_modes[0]) {
        char *plot = in_dir(c, "convergence.svg", ctx);
        if (!plot) return fx_ctx_code(ctx);
        if (!(rc = add2(&s->argv, "--sweep", p->sweep_modes, ctx)) &&
            !(rc = add2(&s->argv, "--plot", plot, ctx)))
            rc = add(&s->out, plot, ctx);
        free(plot);
        if (rc) return rc;
    }
    return addl(&s->argv, NULL, &p->compare_args, ctx);
}

/* The body's frequency response: the CSV and both Bode plots, for the report. */
static fx_code build_frf(run_case *c, run_stage_def *s, fx_ctx *ctx)
{
    static const char *const outs[][2] = {{"--csv", "frf.csv"}, {"--svg", "frf.svg"},
                                          {"--phase-svg", "frf_phase.svg"}};
    const run_plan *p = c->p;
    char *body = in_dir(c, "body.h5", ctx);
    fx_code rc = body ? flexcms(c, s, "frf", 0, ctx) : fx_ctx_code(ctx);
    if (!rc) rc = add(&s->argv, body, ctx);
    if (!rc) rc = add(&s->in, body, ctx);
    if (!rc) rc = add2(&s->argv, "--input", p->frf_input, ctx);
    if (!rc) rc = addl(&s->argv, "--output", &p->frf_output, ctx);
    if (!rc) rc = add2(&s->argv, "--band", p->frf_band, ctx);
    for (size_t k = 0; k < 3 && !rc; k++) {
        char *f = in_dir(c, outs[k][1], ctx);
        rc = f ? add2(&s->argv, outs[k][0], f, ctx) : fx_ctx_code(ctx);
        if (!rc) rc = add(&s->out, f, ctx);
        free(f);
    }
    if (!rc) rc = addl(&s->argv, NULL, &p->frf_args, ctx);
    free(body);
    return rc;
}

/* 1 when the plan's study has ${...} (the study stage writes it into the
 * case folder), 0 when it is used in place, -1 when it cannot be read. */
static int study_substituted(const run_plan *p)
{
    char *text = run_read_file(p->study);
    const int r = text ? strstr(text, "${") != NULL : -1;
    free(text);
    return r;
}

/* Writes text to path unless the file already holds exactly it. */
static fx_code write_if_changed(const char *path, const char *text, fx_ctx *ctx)
{
    char *old = run_read_file(path);
    const int same = old && !strcmp(old, text);
    free(old);
    if (same) return FX_OK;
    fx_ofile *of = NULL;
    fx_code rc = fx_ofile_open(&of, path, ctx);
    if (rc) return rc;
    fputs(text, fx_ofile_stream(of));
    return fx_ofile_commit(&of, ctx);
}

/* A mechanism study with ${...}: written, substituted, into the case folder
 * as NAME.yaml, with ${body} the reduced body of this pipeline, ${dir} the
 * study's own folder and ${node.NAME} the joint centre nodes; over (may be
 * NULL) overrides one parameter. */
static fx_code study_file(run_case *c, const run_var *over, const char *name, fx_ctx *ctx)
{
    const run_plan *p = c->p;
    char *text = run_read_file(p->study);
    if (!text) return FX_FAIL_IN(ctx, FX_EIO, p->study, 0, "cannot read the study file");
    size_t n = 0;
    fx_code rc = run_case_facts(c, ctx);
    const size_t nj = c->max_node > 0 ? p->joints.n : 0;
    run_var *var = rc ? NULL : calloc(p->nvar + nj + 2, sizeof *var);
    char *names = NULL, *dirpath = NULL, *abs_dir = NULL, *s = NULL;
    size_t nv = 0;
    if (!rc && !var) rc = FX_FAIL(ctx, FX_ENOMEM, "%s", p->study);
    for (size_t i = 0; !rc && i < p->nvar; i++)
        var[nv++] = over && !strcmp(p->var[i].name, over->name) ? *over : p->var[i];
    /* ${node.NAME}: the id of the joint centre node NAME of reduce --joint;
     * names and values live in one block: "node.A\0" "12\0" ... */
    FILE *nm = rc ? NULL : open_memstream(&names, &n);
    size_t *off = nj ? calloc(2 * nj, sizeof *off) : NULL;
    size_t nn = 0;
    for (size_t k = 0; nm && k < nj; k++) {
        const char *eq = strchr(p->joints.v[k], '=');
        if (!eq) continue;
        off[2 * nn] = (size_t)ftell(nm);
        fprintf(nm, "node.%.*s%c", (int)(eq - p->joints.v[k]), p->joints.v[k], 0);
        off[2 * nn + 1] = (size_t)ftell(nm);
        fprintf(nm, "%ld%c", c->max_node + 1 + (long)k, 0);
        nn++;
    }
    if (!rc && (!nm || fclose(nm) || (nj && !off))) rc = FX_FAIL(ctx, FX_ENOMEM, "%s", p->study);
    for (size_t k = 0; !rc && k < nn; k++)
        var[nv++] = (run_var){names + off[2 * k], names + off[2 * k + 1]};
    if (!rc && (!(dirpath = strdup(p->study)) || !(abs_dir = realpath(dirname(dirpath), NULL))))
        abs_dir = strdup(".");
    if (!rc && !abs_dir) rc = FX_FAIL(ctx, FX_ENOMEM, "%s", p->study);
    if (!rc) {
        var[nv++] = (run_var){"dir", abs_dir};
        var[nv++] = (run_var){"body", "body.h5"};
        if (!(s = run_subst(text, var, nv, p->study, 1, ctx))) rc = fx_ctx_code(ctx);
    }
    char *path = NULL;
    if (!rc && !(path = fx_aprintf(ctx, "%s/%s.yaml", c->dir, name))) rc = fx_ctx_code(ctx);
    if (!rc) rc = write_if_changed(path, s, ctx);
    free(path);
    free(s);
    free(text);
    free(var);
    free(names);
    free(off);
    free(dirpath);
    free(abs_dir);
    return rc;
}

static int has_sim_qs(const run_plan *p) { return p->stress && p->qs_param[0]; }

fx_code run_study_write(run_case *c, fx_ctx *ctx)
{
    const run_var over = {c->p->qs_param, c->p->qs_value};
    fx_code rc = study_file(c, NULL, "simulate", ctx);
    return rc || !has_sim_qs(c->p) ? rc : study_file(c, &over, "simulate-qs", ctx);
}

/* An in-process stage: flexcms run --stage NAME [--set N=V ...] PIPELINE,
 * which reads the pipeline file. */
static fx_code inproc(const run_case *c, run_stage_def *s, fx_ctx *ctx)
{
    s->inproc = 1;
    fx_code rc;
    if ((rc = add(&s->argv, c->self, ctx)) || (rc = add(&s->argv, "run", ctx)) ||
        (rc = add2(&s->argv, "--stage", s->name, ctx)))
        return rc;
    for (size_t i = 0; i < c->nset && !rc; i++) {
        char *kv = fx_aprintf(ctx, "%s=%s", c->set[i].name, c->set[i].value);
        rc = kv ? add2(&s->argv, "--set", kv, ctx) : fx_ctx_code(ctx);
        free(kv);
    }
    /* the report shows the mesh stage's command, gmsh as run has it */
    if (!rc && !strcmp(s->name, "report") && c->p->geometry[0])
        rc = add2(&s->argv, "--gmsh", c->gmsh, ctx);
    if (!rc) rc = add(&s->argv, c->pipeline, ctx);
    return rc ? rc : add(&s->in, c->pipeline, ctx);
}

/* The study substitution: its outputs keep their time when their text
 * does not change, so the simulations run again only when it does. */
static fx_code build_study(run_case *c, run_stage_def *s, fx_ctx *ctx)
{
    const run_plan *p = c->p;
    fx_code rc = inproc(c, s, ctx);
    s->restat = 1;
    if (!rc) rc = add(&s->in, p->study, ctx);
    if (!rc && (p->ngauge || p->joints.n)) rc = add(&s->in, c->model, ctx);   /* ${node.X} */
    if (!rc) rc = add_path(c, &s->out, "simulate.yaml", ctx);
    if (!rc && has_sim_qs(p)) rc = add_path(c, &s->out, "simulate-qs.yaml", ctx);
    return rc;
}

/* simulate and simulate-qs: the study (at the slow run's speed for qs)
 * into simulate/ or simulate-qs/. */
static fx_code build_simulate(run_case *c, run_stage_def *s, int qs, fx_ctx *ctx)
{
    const run_plan *p = c->p;
    const char *name = qs ? "simulate-qs" : "simulate";
    const int subst = study_substituted(p);
    if (subst < 0) return FX_FAIL_IN(ctx, FX_EIO, p->study, 0, "cannot read the study file");
    if (qs && !subst)
        return FX_FAIL_IN(ctx, FX_EINVAL, p->study, 0, "stress.quasi_static: the study does "
                          "not use ${%s}", p->qs_param);
    char *study = subst ? fx_aprintf(ctx, "%s/%s.yaml", c->dir, name) : strdup(p->study);
    char *out = in_dir(c, name, ctx);
    char *hist = out ? fx_aprintf(ctx, "%s/history.csv", out) : NULL, *manifest = NULL;
    fx_code rc = study && hist ? flexcms(c, s, "simulate", 0, ctx) : FX_FAIL(ctx, FX_ENOMEM,
                                                                           "%s", p->study);
    if (!rc) rc = add(&s->argv, study, ctx);
    if (!rc) rc = add2(&s->argv, "-o", out, ctx);
    char *gch = p->stress ? fx_aprintf(ctx, "gauges %s", p->stress_body) : NULL;
    if (!rc && p->stress && !gch) rc = fx_ctx_code(ctx);
    if (!rc && gch) rc = add2(&s->argv, "--channel", gch, ctx);   /* the stress stage's columns */
    free(gch);
    if (!rc && !qs) rc = add2(&s->argv, "--snapshots", "4", ctx);   /* the report's picture */
    for (size_t i = 0; i < c->npkg && !rc; i++) rc = add2(&s->argv, "--package", c->pkg[i], ctx);
    if (!rc) rc = addl(&s->argv, NULL, &p->simulate_args, ctx);
    if (!rc) rc = add(&s->in, study, ctx);
    /* the study's body files: the reduced body of this pipeline */
    if (!rc && p->reduce) rc = add_path(c, &s->in, "body.h5", ctx);
    if (!rc) rc = add(&s->out, hist, ctx);
    if (!rc && !(manifest = fx_aprintf(ctx, "%s/manifest.txt", out))) rc = fx_ctx_code(ctx);
    if (!rc) rc = add(&s->out, manifest, ctx);   /* written last: the set is whole */
    free(manifest);
    free(study);
    free(out);
    free(hist);
    return rc;
}

static fx_code build_sim(run_case *c, run_stage_def *s, fx_ctx *ctx)
{
    return build_simulate(c, s, 0, ctx);
}

static fx_code build_sim_qs(run_case *c, run_stage_def *s, fx_ctx *ctx)
{
    return build_simulate(c, s, 1, ctx);
}

/* The stability chart of the simulate stage's study (docs/frf.md): the CSV,
 * the chart and the JSON the report marks the unstable speeds from. */
static fx_code build_stability(run_case *c, run_stage_def *s, fx_ctx *ctx)
{
    static const char *const outs[][2] = {{"--csv", "stability.csv"},
                                          {"--svg", "stability.svg"}};
    const run_plan *p = c->p;
    const int subst = study_substituted(p);
    if (subst < 0) return FX_FAIL_IN(ctx, FX_EIO, p->study, 0, "cannot read the study file");
    char *study = subst ? in_dir(c, "simulate.yaml", ctx) : strdup(p->study);
    fx_code rc = study ? flexcms(c, s, "stability", 0, ctx) : FX_FAIL(ctx, FX_ENOMEM, "%s",
                                                                      p->study);
    if (!rc) rc = add(&s->argv, study, ctx);
    if (!rc) rc = add(&s->in, study, ctx);
    if (!rc && p->reduce) rc = add_path(c, &s->in, "body.h5", ctx);
    if (!rc) rc = add2(&s->argv, "--sweep", p->stab_sweep, ctx);
    for (size_t k = 0; k < 2 && !rc; k++) {
        char *f = in_dir(c, outs[k][1], ctx);
        rc = f ? add2(&s->argv, outs[k][0], f, ctx) : fx_ctx_code(ctx);
        if (!rc) rc = add(&s->out, f, ctx);
        free(f);
    }
    if (!rc) rc = addl(&s->argv, NULL, &p->stab_args, ctx);
    free(study);
    return rc;
}

/* The stress recovery: the files it reads, the mesh for the gauges'
 * elements. */
static fx_code build_stress(run_case *c, run_stage_def *s, fx_ctx *ctx)
{
    static const char *const in[] = {"body.h5", "simulate/history.csv", ".run/simulate.json",
                                     "simulate-qs/history.csv"};
    const size_t nin = has_sim_qs(c->p) ? 4 : 3;
    fx_code rc = inproc(c, s, ctx);
    for (size_t i = 0; i < nin && !rc; i++) rc = add_path(c, &s->in, in[i], ctx);
    if (!rc) rc = add(&s->in, c->model, ctx);
    return rc ? rc : add_path(c, &s->out, "stress.csv", ctx);
}

static fx_code build_report(run_case *c, run_stage_def *s, fx_ctx *ctx);

static int has_mesh(const run_plan *p) { return p->geometry[0] != 0; }
static int has_link(const run_plan *p) { return p->link_urdf[0] != 0; }
static int has_assemble(const run_plan *p) { return p->assemble; }
static int has_modes(const run_plan *p) { return p->eig; }
static int has_reduce(const run_plan *p) { return p->reduce; }
static int has_compare(const run_plan *p) { return p->compare; }
static int has_frf(const run_plan *p) { return p->frf; }
static int has_study(const run_plan *p) { return p->simulate && study_substituted(p); }
static int has_simulate(const run_plan *p) { return p->simulate; }
static int has_stress(const run_plan *p) { return p->stress; }
static int has_stability(const run_plan *p) { return p->stability; }
static int always(const run_plan *p) { return p != NULL; }

/* The stages in the order they run; json: the command's --json output is
 * kept as .run/NAME.json; tmp: the file the command writes, renamed to
 * its output (gmsh writes no temporary of its own). */
static const struct {
    const char *name;
    int (*present)(const run_plan *p);
    fx_code (*build)(run_case *c, run_stage_def *s, fx_ctx *ctx);
    int json;
    const char *tmp, *final;
} kinds[] = {
    {"mesh", has_mesh, build_mesh, 0, "mesh.tmp.msh", "mesh.msh"},
    {"link", has_link, build_link, 1, NULL, NULL},
    {"assemble", has_assemble, build_assemble, 1, NULL, NULL},
    {"modes", has_modes, build_modes, 1, NULL, NULL},
    {"reduce", has_reduce, build_reduce, 1, NULL, NULL},
    {"info", has_reduce, build_info, 1, NULL, NULL},
    {"compare", has_compare, build_compare, 1, NULL, NULL},
    {"frf", has_frf, build_frf, 1, NULL, NULL},
    {"study", has_study, build_study, 0, NULL, NULL},
    {"simulate", has_simulate, build_sim, 1, NULL, NULL},
    {"simulate-qs", has_sim_qs, build_sim_qs, 1, NULL, NULL},
    {"stress", has_stress, build_stress, 1, NULL, NULL},
    {"stability", has_stability, build_stability, 1, NULL, NULL},
    {"report", always, build_report, 0, NULL, NULL},
};

size_t run_stage_kinds(void) { return sizeof kinds / sizeof kinds[0]; }
const char *run_stage_kind_name(size_t k) { return k < run_stage_kinds() ? kinds[k].name : NULL; }

long run_stage_kind(const char *name, int *json, const char **tmp, const char **final)
{
    for (size_t k = 0; k < run_stage_kinds(); k++)
        if (!strcmp(kinds[k].name, name)) {
            *json = kinds[k].json;
            *tmp = kinds[k].tmp;
            *final = kinds[k].final;
            return (long)k;
        }
    return -1;
}

/* The report of the case, from every other stage's outputs. */
static fx_code build_report(run_case *c, run_stage_def *s, fx_ctx *ctx)
{
    static const char *const out[] = {"report.md", "report.html", "results.json", "stages.csv"};
    fx_code rc = inproc(c, s, ctx);
    for (size_t k = 0; k + 1 < run_stage_kinds() && !rc; k++) {
        run_stage_def d;
        if ((rc = run_stage_build(c, k, &d, ctx))) break;
        rc = addl(&s->in, NULL, &d.out, ctx);
        run_stage_def_free(&d);
    }
    for (size_t i = 0; i < sizeof out / sizeof out[0] && !rc; i++)
        rc = add_path(c, &s->out, out[i], ctx);
    return rc;
}

fx_code run_stage_build(run_case *c, size_t k, run_stage_def *s, fx_ctx *ctx)
{
    memset(s, 0, sizeof *s);
    if (k >= run_stage_kinds() || !kinds[k].present(c->p)) return FX_OK;
    s->name = kinds[k].name;
    s->json = kinds[k].json;
    fx_code rc = kinds[k].build(c, s, ctx);
    if (!rc && s->json && !s->inproc) rc = add(&s->argv, "--json", ctx);
    if (!rc && s->json) {
        char *j = fx_aprintf(ctx, ".run/%s.json", s->name);
        rc = j ? add_path(c, &s->out, j, ctx) : fx_ctx_code(ctx);
        free(j);
    }
    /* no -q: a stage's warnings go to its log */
    for (size_t i = 0; !rc && i < s->out.n; i++)
        if (!run_path_inside(s->out.v[i], c->dir))
            rc = FX_FAIL_IN(ctx, FX_EINVAL, c->p->path, 0, "stage %s would write '%s', outside "
                            "the results folder %s", s->name, s->out.v[i], c->dir);
    if (rc) run_stage_def_free(s);
    return rc;
}

fx_code run_stage_sweep(const run_case *c, const run_case *cases, size_t ncase,
                        run_stage_def *s, fx_ctx *ctx)
{
    memset(s, 0, sizeof *s);
    s->name = "sweep-report";
    fx_code rc = inproc(c, s, ctx);
    for (size_t i = 0; i < ncase && !rc; i++) rc = add_path(&cases[i], &s->in, "report.md", ctx);
    if (!rc) rc = add_path(c, &s->out, "report.md", ctx);
    if (!rc) rc = add_path(c, &s->out, "sweep.csv", ctx);
    if (rc) run_stage_def_free(s);
    return rc;
}

static void list_clear(run_list *l)
{
    for (size_t i = 0; i < l->n; i++) free(l->v[i]);
    free(l->v);
    memset(l, 0, sizeof *l);
}

void run_stage_def_free(run_stage_def *s)
{
    list_clear(&s->argv);
    list_clear(&s->in);
    list_clear(&s->out);
    memset(s, 0, sizeof *s);
}

int run_build_made(const run_build *b, const char *path)
{
    for (size_t i = 0; i < b->ncase; i++)
        for (size_t k = 0; k < b->nst[i]; k++)
            for (size_t o = 0; o < b->st[i][k].out.n; o++)
                if (!strcmp(b->st[i][k].out.v[o], path)) return 1;
    return 0;
}

const char *run_rel(const char *path, const char *root)
{
    const size_t n = strlen(root);
    return !strncmp(path, root, n) && path[n] == '/' ? path + n + 1 : path;
}

/* Appends w to the shell command line b, quoted when the shell would read
 * it otherwise; braces doubled for a Snakemake shell: string. */
static void shell_word(FILE *b, const char *w, int braces)
{
    static const char safe[] = "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789"
                               "_-+=.,/:@%";
    const int plain = w[0] && !w[strspn(w, safe)];
    if (!plain) fputc('\'', b);
    for (const char *s = w; *s; s++) {
        if (*s == '\'') fputs("'\\''", b);
        else if (braces && (*s == '{' || *s == '}')) fprintf(b, "%c%c", *s, *s);
        else fputc(*s, b);
    }
    if (!plain) fputc('\'', b);
}

char *run_stage_shell(const run_case *c, const run_stage_def *s, const char *root, int flags,
                      const char *prog)
{
    char *line = NULL;
    size_t n = 0;
    FILE *b = open_memstream(&line, &n);
    if (!b) return NULL;
    const int full = flags & RUN_SHELL_FULL, braces = flags & RUN_SHELL_BRACES;
    if (full && strcmp(c->dir, root)) {
        fputs("cd ", b);
        shell_word(b, run_rel(c->dir, root), braces);
        fputs(" && ", b);
    }
    if (full && !s->inproc) {   /* the stage's bookkeeping around its command */
        if (prog) fputs(prog, b);
        else shell_word(b, c->self, braces);
        fputs(" run --stage ", b);
        shell_word(b, s->name, braces);
        fputs(" -- ", b);
    }
    for (size_t i = 0; i < s->argv.n; i++) {
        const char *w = run_rel(s->argv.v[i], c->dir);
        if (i) fputc(' ', b);
        if (strcmp(w, c->self)) shell_word(b, w, braces);
        else if (!full) fputs("flexcms", b);
        else if (prog) fputs(prog, b);
        else shell_word(b, w, braces);
    }
    if (fclose(b)) {
        free(line);
        return NULL;
    }
    return line;
}

int run_path_inside(const char *path, const char *dir)
{
    const size_t n = strlen(dir);
    if (strncmp(path, dir, n) || path[n] != '/') return 0;
    for (const char *s = path + n; *s; s++)       /* no ".." component */
        if (s[0] == '/' && s[1] == '.' && s[2] == '.' && (s[3] == '/' || !s[3])) return 0;
    return 1;
}
