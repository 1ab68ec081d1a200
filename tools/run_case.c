/* flexcms run: the cases of a run (docs/run.md).  The results folder and
 * each case's folder made ready, each case's plan and stages (in a sweep
 * a case whose stages cannot be made fails alone), the build file over
 * them, ninja run on it, and what the cases did read back from their
 * folders. */
#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "flexcms/io.h"
#include "run.h"

/* ---- folders ----------------------------------------------------------- */
/* Creates the folder path and its parents (the user's -o: links followed). */
static fx_code mkdirs(const char *path, fx_ctx *ctx)
{
    char *tmp = strdup(path);
    if (!tmp) return FX_FAIL(ctx, FX_ENOMEM, "%s", path);
    fx_code rc = FX_OK;
    for (char *s = tmp + 1; !rc; s++) {
        if (*s == '/' || !*s) {
            const char c = *s;
            *s = 0;
            if (mkdir(tmp, 0777) && errno != EEXIST)
                rc = FX_FAIL_IN(ctx, FX_EIO, tmp, 0, "cannot create the folder: %s",
                                strerror(errno));
            *s = c;
            if (!c) break;
        }
    }
    free(tmp);
    return rc;
}

/* Every folder between dir and the output path is a real folder. */
static fx_code check_output(const char *path, const char *dir, fx_ctx *ctx)
{
    char *t = strdup(path);
    if (!t) return FX_FAIL(ctx, FX_ENOMEM, "%s", path);
    fx_code rc = FX_OK;
    struct stat sb;
    for (char *s = t + strlen(dir) + 1; *s && !rc; s++) {
        if (*s != '/') continue;
        *s = 0;
        if (!lstat(t, &sb) && !S_ISDIR(sb.st_mode))
            rc = FX_FAIL_IN(ctx, FX_EIO, t, 0, "is not a folder (a symbolic link?): flexcms "
                            "run writes only into folders it made");
        *s = '/';
    }
    free(t);
    return rc;
}

/* Removes dir/name (best effort). */
static void remove_in(const char *dir, const char *name, fx_ctx *ctx)
{
    char *path = fx_aprintf(ctx, "%s/%s", dir, name);
    if (path) unlink(path);
    free(path);
}

/* The case folder made ready: .run and logs made (real folders), stale
 * temporaries gone, the old report and errors removed (the report is of
 * one run: no old report beside new results). */
static fx_code prepare(const char *dir, fx_ctx *ctx)
{
    static const char *const sub[] = {"logs", ".run", "matrices", "simulate", "simulate-qs"};
    char *path = NULL;
    fx_code rc = FX_OK;
    for (size_t i = 0; i < sizeof sub / sizeof sub[0] && !rc; i++) {
        if (!(path = fx_aprintf(ctx, "%s/%s", dir, sub[i]))) return fx_ctx_code(ctx);
        if (i < 2) rc = run_mkdir_inside(path, ctx);
        if (!rc) fx_remove_stale_tmp(path);
        free(path);
    }
    fx_remove_stale_tmp(dir);
    static const char *const rep[] = {"report.md", "report.html", "results.json", "stages.csv",
                                      ".run/error.txt"};
    for (size_t i = 0; i < sizeof rep / sizeof rep[0] + run_stage_kinds() && !rc; i++) {
        const size_t k = i - sizeof rep / sizeof rep[0];
        path = i < sizeof rep / sizeof rep[0] ? fx_aprintf(ctx, "%s/%s", dir, rep[i])
                                              : fx_aprintf(ctx, "%s/.run/%s.error", dir,
                                                           run_stage_kind_name(k));
        if (!path) return fx_ctx_code(ctx);
        unlink(path);
        free(path);
    }
    return rc;
}

/* ---- the cases and their stages ---------------------------------------- */
/* The stages of case c (its folder made ready); a failure is the case's. */
static fx_code case_stages(run_case *c, run_one *o, int quiet, fx_ctx *ctx)
{
    fx_code rc = prepare(c->dir, ctx);
    if (rc) return rc;
    const char *why[3];
    const size_t nnot = run_checks_not_run(c->p, why);
    for (size_t k = 0; k < nnot && !quiet; k++)
        fprintf(stderr, "%sflexcms run: warning: %s\n", c->label, why[k]);
    if (!(o->st = calloc(run_stage_kinds(), sizeof *o->st)))
        return FX_FAIL(ctx, FX_ENOMEM, "stages");
    for (size_t k = 0; k < run_stage_kinds() && !rc; k++) {
        run_stage_def *d = &o->st[o->nst];
        if ((rc = run_stage_build(c, k, d, ctx)) || !d->name) continue;
        o->nst++;
        for (size_t i = 0; i < d->out.n && !rc; i++) rc = check_output(d->out.v[i], c->dir, ctx);
    }
    return rc;
}

/* Case i of r: its folder and the overrides it is read with (the sweep's
 * value last).  A failure here is the run's. */
static fx_code case_folder(run_cases *r, size_t i, const char *path, const run_var *set,
                           size_t nset, fx_ctx *ctx)
{
    run_one *o = &r->one[i];
    const run_plan *p = &r->p;
    if (!(o->set = calloc(nset + 1, sizeof *o->set))) return FX_FAIL(ctx, FX_ENOMEM, "cases");
    memcpy(o->set, set, nset * sizeof *set);
    if (r->sweep) {
        char *f = run_case_folder(p->sweep_name, p->sweep_values.v[i]);
        o->dir = f ? fx_aprintf(ctx, "%s/%s", r->dir, f) : NULL;
        o->label = f ? fx_aprintf(ctx, "[%s] ", f) : NULL;
        free(f);
        o->set[nset] = (run_var){p->sweep_name, p->sweep_values.v[i]};
    } else {
        o->dir = strdup(r->dir);
        o->label = strdup("");
    }
    if (!o->dir || !o->label) return FX_FAIL(ctx, FX_ENOMEM, "sweep folders");
    for (size_t k = 0; k < i; k++)
        if (!strcmp(r->one[k].dir, o->dir))
            return FX_FAIL_IN(ctx, FX_EINVAL, path, 0, "sweep: the value '%s' is given twice",
                              p->sweep_values.v[i]);
    if (r->sweep && (!run_path_inside(o->dir, r->dir) || run_mkdir_inside(o->dir, ctx))) {
        if (!fx_ctx_code(ctx)) FX_FAIL_IN(ctx, FX_EINVAL, o->dir, 0, "outside the results folder");
        return fx_ctx_code(ctx);
    }
    return FX_OK;
}

char *run_case_model(const run_plan *p, const char *dir, fx_ctx *ctx)
{
    if (p->geometry[0]) return fx_aprintf(ctx, "%s/mesh.msh", dir);
    if (p->link_urdf[0]) return fx_aprintf(ctx, "%s/link.inp", dir);
    return fx_aprintf(ctx, "%s", p->mesh);
}

/* Case i of r: its plan and its stages.  A failure is the case's. */
static fx_code case_plan(run_cases *r, size_t i, const char *path, size_t nset,
                         const char *self, const char *gmsh, int quiet, fx_ctx *ctx)
{
    run_one *o = &r->one[i];
    run_case *cc = &r->cs[i];
    *cc = (run_case){.p = &o->p, .pipeline = r->pipeline, .set = o->set,
                     .nset = nset + (size_t)r->sweep, .dir = o->dir, .self = self, .gmsh = gmsh,
                     .pkg = r->pkg, .npkg = r->npkg, .label = o->label};
    fx_code rc = run_plan_read(path, cc->set, cc->nset, &o->p, ctx);
    o->have_plan = !rc;
    if (!rc && (o->p.geometry[0] || o->p.link_urdf[0]) &&
        !(o->mesh = run_case_model(&o->p, o->dir, ctx)))
        rc = fx_ctx_code(ctx);
    cc->model = o->mesh ? o->mesh : o->have_plan ? o->p.mesh : "";
    return rc ? rc : case_stages(cc, o, quiet, ctx);
}

/* A sweep's case whose stages cannot be made fails alone: its error in
 * its .run/error.txt and on stderr, its stages dropped, ctx cleared. */
static void case_failed(run_one *o, fx_ctx *ctx)
{
    char *msg = fx_status_text(fx_ctx_status(ctx));
    char *err = fx_aprintf(NULL, "%s/.run/error.txt", o->dir);
    fprintf(stderr, "%sflexcms run: %s\n", o->label, msg ? msg : "out of memory");
    if (err && msg) run_record_failure(err, fx_ctx_code(ctx), "", msg);
    free(err);
    free(msg);
    for (size_t k = 0; k < o->nst; k++) run_stage_def_free(&o->st[k]);
    o->nst = 0;
    fx_ctx_clear(ctx);
}

fx_code run_cases_make(run_cases *r, const char *path, const char *outdir, const run_var *set,
                       size_t nset, const char *self, const char *gmsh,
                       const char *const *pkg, size_t npkg, int quiet, fx_ctx *ctx)
{
    memset(r, 0, sizeof *r);
    r->pkg = pkg;
    r->npkg = npkg;
    run_plan *p = &r->p;
    fx_code rc = run_plan_read(path, set, nset, p, ctx);
    if (rc) return rc;
    r->have_plan = 1;
    if ((rc = mkdirs(outdir, ctx))) return rc;
    for (size_t i = 0; i < nset; i++)
        if (!strcmp(set[i].name, p->sweep_name)) {            /* one case */
            for (size_t k = 0; k < p->sweep_values.n; k++) free(p->sweep_values.v[k]);
            p->sweep_values.n = 0;
        }
    if (!(r->dir = realpath(outdir, NULL)) || !(r->pipeline = realpath(path, NULL)))
        return FX_FAIL_IN(ctx, FX_EIO, r->dir ? path : outdir, 0, "cannot resolve: %s",
                          strerror(errno));
    if (!quiet) fprintf(stderr, "results: %s\n", r->dir);
    fx_remove_stale_tmp(r->dir);
    r->sweep = p->sweep_values.n > 0;
    r->ncase = r->sweep ? p->sweep_values.n : 1;
    r->one = calloc(r->ncase, sizeof *r->one);
    r->cs = calloc(r->ncase + 1, sizeof *r->cs);
    if (!r->one || !r->cs) return FX_FAIL(ctx, FX_ENOMEM, "cases");
    r->cs[r->ncase] = (run_case){.p = p, .pipeline = r->pipeline, .set = set, .nset = nset,
                                 .dir = r->dir, .self = self, .gmsh = gmsh, .label = ""};
    for (size_t i = 0; i < r->ncase; i++) {
        if ((rc = case_folder(r, i, path, set, nset, ctx))) return rc;
        if (!(rc = case_plan(r, i, path, nset, self, gmsh, quiet, ctx))) continue;
        if (!r->sweep) return rc;
        case_failed(&r->one[i], ctx);
    }
    if (!r->sweep) return FX_OK;
    /* the sweep report after every case that has stages */
    run_case *ok = calloc(r->ncase, sizeof *ok);
    size_t nok = 0;
    for (size_t i = 0; ok && i < r->ncase; i++)
        if (r->one[i].nst) ok[nok++] = r->cs[i];
    rc = ok ? run_stage_sweep(&r->cs[r->ncase], ok, nok, &r->sweep_def, ctx)
            : FX_FAIL(ctx, FX_ENOMEM, "sweep");
    free(ok);
    if (rc) return rc;
    remove_in(r->dir, "report.md", ctx);
    remove_in(r->dir, "sweep.csv", ctx);
    return FX_OK;
}

fx_code run_cases_write(const run_cases *r, int snakemake, fx_ctx *ctx)
{
    run_stage_def **st = calloc(r->ncase, sizeof *st);
    size_t *nst = calloc(r->ncase, sizeof *nst);
    fx_code rc = st && nst ? FX_OK : FX_FAIL(ctx, FX_ENOMEM, "build file");
    for (size_t i = 0; !rc && i < r->ncase; i++) {
        st[i] = r->one[i].st;
        nst[i] = r->one[i].nst;
    }
    const run_build b = {.root = r->dir, .cases = r->cs, .st = st, .nst = nst,
                         .ncase = r->ncase, .top = &r->cs[r->ncase],
                         .sweep = r->sweep ? &r->sweep_def : NULL};
    if (!rc) rc = run_ninja_write(&b, ctx);
    if (!rc && snakemake) rc = run_snake_write(&b, ctx);
    free(st);
    free(nst);
    return rc;
}

/* ---- the run and its results ------------------------------------------- */
static int exists(const char *path)
{
    struct stat sb;
    return stat(path, &sb) == 0;
}

/* The stages of case i that did not run in this run, as run's stage
 * lines. */
static void print_skipped(const run_cases *r, size_t i)
{
    const run_one *o = &r->one[i];
    for (size_t k = 0; k + 1 < o->nst; k++)
        if (!run_stage_ran(r->cs[i].dir, o->st[k].name))
            fprintf(stderr, "%s%-9s up to date (skipped)\n", r->cs[i].label, o->st[k].name);
}

/* The one case's result: its report, or its error printed (ctx then
 * cleared: the error is printed once). */
static fx_code one_result(const run_cases *r, fx_ctx *ctx)
{
    run_case_result res = {.dir = r->dir};
    char *rep = fx_aprintf(ctx, "%s/report.md", r->dir);
    if (!rep) return fx_ctx_code(ctx);
    res.ok = exists(rep);
    free(rep);
    if (res.ok) return FX_OK;
    const fx_code code = run_case_error(&res, r->dir);
    FX_FAIL(ctx, code, "%s", res.error ? res.error : "");
    fprintf(stderr, "flexcms run: %s\n", res.error ? res.error : "failed");
    free(res.error);
    free(res.log);
    fx_ctx_clear(ctx);
    return code ? code : FX_EEXTERN;
}

/* The sweep's results: its report written when ninja stopped before it
 * (a failed case), and the first failure. */
static fx_code sweep_results(const run_cases *r, int ninja_status, const char *outdir,
                             fx_ctx *ctx)
{
    const size_t nc = r->ncase;
    run_case_result *res = calloc(nc, sizeof *res);
    size_t nfail = 0, first = 0;
    fx_code code = FX_OK;
    fx_code rc = res ? run_sweep_results(&r->p, r->dir, res, &nfail, &first, &code, ctx)
                     : FX_FAIL(ctx, FX_ENOMEM, "sweep");
    /* with a failed case ninja does not write the sweep's report */
    if (!rc && ninja_status) rc = run_sweep_report(&r->p, r->dir, res, nc, ctx);
    if (!rc && nfail) {
        FX_FAIL(ctx, code, "%zu of %zu sweep cases failed; the first, %s: %s (report: %s/"
                "report.md)", nfail, nc, run_rel(res[first].dir, r->dir),
                res[first].error ? res[first].error : "", outdir);
        rc = code ? code : FX_EEXTERN;
    }
    for (size_t i = 0; res && i < nc; i++) {
        free(res[i].dir);
        free(res[i].error);
        free(res[i].log);
    }
    free(res);
    return rc;
}

fx_code run_cases_run(const run_cases *r, long jobs, int force, int quiet, const char *outdir,
                      fx_ctx *ctx)
{
    /* without its log ninja takes every output as out of date */
    if (force) remove_in(r->dir, ".ninja_log", ctx);
    for (size_t i = 0; i < r->ncase; i++) {
        char *sp = fx_aprintf(ctx, "%s/.run/started", r->one[i].dir);
        const fx_code rc = sp ? run_write_text(sp, "", ctx) : fx_ctx_code(ctx);
        free(sp);
        if (rc) return rc;
    }
    const int ns = run_ninja_exec(r->dir, jobs, quiet);
    if (ns < 0 || ns >= 126)
        return FX_FAIL(ctx, FX_EEXTERN, "ninja %s (exit status %d)",
                       ns < 0 ? "could not run" : "did not finish", ns);
    for (size_t i = 0; i < r->ncase && !quiet; i++) print_skipped(r, i);
    return r->sweep ? sweep_results(r, ns, outdir, ctx) : one_result(r, ctx);
}

void run_cases_free(run_cases *r)
{
    if (r->have_plan) run_plan_free(&r->p);
    for (size_t i = 0; r->one && i < r->ncase; i++) {
        run_one *o = &r->one[i];
        for (size_t k = 0; k < o->nst; k++) run_stage_def_free(&o->st[k]);
        free(o->st);
        if (o->have_plan) run_plan_free(&o->p);
        free(o->set);
        free(o->dir);
        free(o->label);
        free(o->mesh);
    }
    run_stage_def_free(&r->sweep_def);
    for (size_t i = 0; r->cs && i <= r->ncase; i++) run_case_free(&r->cs[i]);
    free(r->one);
    free(r->cs);
    free(r->dir);
    free(r->pipeline);
    memset(r, 0, sizeof *r);
}
