/* flexcms run: a pipeline from geometry to reduced bodies to mechanism
 * results (docs/run.md).  Every stage runs as the flexcms sub-command (or
 * gmsh) it is, in its own process, with --json captured, so each stays
 * usable alone; a stage whose inputs (file contents and options) did not
 * change since the last run is skipped. */
#include <errno.h>
#include <fcntl.h>
#include <libgen.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "cli.h"
#include "commands.h"
#include "flexcms/io.h"
#include "fx_config.h"
#include "run.h"

static const char help[] =
    "Usage: flexcms run [OPTIONS] PIPELINE.yaml\n"
    "\n"
    "Runs the stages a pipeline file names (docs/run.md): mesh (gmsh from a\n"
    ".geo), assemble, modes, reduce, compare (reduced against full), simulate (a\n"
    "mechanism study), each as the flexcms sub-command it is.  Writes to the\n"
    "results folder the meshes, the reduced body, tables (CSV, JSON), plots\n"
    "(SVG), ParaView files and report.md.  A stage whose inputs (file contents\n"
    "and options) have not changed since the last run is skipped; a stage that\n"
    "fails stops the pipeline with its error, leaving earlier results.  With a\n"
    "'sweep' in the file, each value of the parameter is a case in its own\n"
    "sub-folder, run in parallel processes.\n"
    "\n"
    "Options:\n"
    "  -o, --output DIR   results folder (default: PIPELINE without .yaml + '.out')\n"
    "  -j, --jobs N       sweep cases run at the same time (default 1)\n"
    "      --set NAME=VALUE  override a parameter of the pipeline (repeatable); setting\n"
    "                     the swept parameter runs that one case\n"
    "      --force        run every stage, even if up to date\n"
    "      --gmsh PROG    the gmsh program (default: gmsh on PATH)\n" CLI_COMMON_HELP;

/* A stage's command line of any length: v[0..n-1] (copies), v[n] = NULL;
 * an allocation that fails marks it, and stage() refuses to run it. */
typedef struct argvec {
    char **v;
    size_t n, cap;
    int oom;
} argvec;

typedef struct runner {
    const run_plan *p;
    char dir[PATH_MAX];          /* results folder of this case          */
    char label[256];             /* "[h=0.02] " in a sweep, or ""        */
    const char *self, *gmsh;
    int force, quiet;
    run_stage st[10];            /* at most 8 stages: see run_case       */
    size_t nst;
    argvec arg;                  /* the stage being built               */
    long gauge_elem[RUN_MAXGAUGE];          /* stress gauges: elements     */
    double gauge_xyz[RUN_MAXGAUGE][3], gauge_xi[RUN_MAXGAUGE][3];
    long max_node;                          /* joint nodes follow it       */
    char model[PATH_MAX + 32];   /* the mesh the flexcms stages read     */
    char failed[1400];           /* a stage's own error, printed as is   */
    fx_ctx *ctx;
} runner;

static fx_code mkdirs(const char *path, fx_ctx *ctx)
{
    char tmp[PATH_MAX];
    snprintf(tmp, sizeof tmp, "%s", path);
    for (char *s = tmp + 1;; s++) {
        if (*s == '/' || !*s) {
            char c = *s;
            *s = 0;
            if (mkdir(tmp, 0777) && errno != EEXIST)
                return FX_FAIL_IN(ctx, FX_EIO, tmp, 0, "cannot create the folder: %s",
                                  strerror(errno));
            *s = c;
            if (!c) break;
        }
    }
    return FX_OK;
}

static int exists(const char *path)
{
    struct stat sb;
    return stat(path, &sb) == 0;
}

/* The last non-empty line of a log (a sub-command's one-line error). */
static void last_line(const char *path, char *buf, size_t size)
{
    buf[0] = 0;
    FILE *fp = fopen(path, "r");
    if (!fp) return;
    char line[1024];
    while (fgets(line, sizeof line, fp)) {
        size_t n = strlen(line);
        while (n && (line[n - 1] == '\n' || line[n - 1] == '\r' || line[n - 1] == ' ')) n--;
        line[n] = 0;
        /* gmsh's own errors start "Error   : " */
        if (n && (strncmp(line, "Info", 4) || strstr(line, "rror"))) snprintf(buf, size, "%s", line);
    }
    fclose(fp);
}

/* Runs argv with stdout to out_path and stderr to err_path; returns the
 * exit status (or -1 if it could not run). */
static int spawn(char *const argv[], const char *out_path, const char *err_path)
{
    pid_t pid = fork();
    if (pid < 0) return -1;
    if (pid == 0) {
        int fo = open(out_path, O_WRONLY | O_CREAT | O_TRUNC, 0666);
        int fe = open(err_path, O_WRONLY | O_CREAT | O_TRUNC, 0666);
        if (fo < 0 || fe < 0) _exit(126);
        dup2(fo, 1);
        dup2(fe, 2);
        close(fo);
        close(fe);
        execvp(argv[0], argv);
        fprintf(stderr, "cannot run %s: %s\n", argv[0], strerror(errno));
        _exit(127);
    }
    int ws;
    while (waitpid(pid, &ws, 0) < 0)
        if (errno != EINTR) return -1;
    return WIFEXITED(ws) ? WEXITSTATUS(ws) : 128 + WTERMSIG(ws);
}

static void argv_reset(argvec *a)
{
    for (size_t i = 0; i < a->n; i++) free(a->v[i]);
    a->n = 0;
    a->oom = 0;
    if (a->v) a->v[0] = NULL;
}

static void argv_free(argvec *a)
{
    argv_reset(a);
    free(a->v);
    memset(a, 0, sizeof *a);
}

static void arg(argvec *a, const char *s)
{
    if (a->n + 2 > a->cap) {
        const size_t cap = a->cap ? 2 * a->cap : 32;
        char **v = realloc(a->v, cap * sizeof *v);
        if (!v) {
            a->oom = 1;
            return;
        }
        a->v = v;
        a->cap = cap;
    }
    if (!(a->v[a->n] = strdup(s))) {
        a->oom = 1;
        return;
    }
    a->v[++a->n] = NULL;
}

static void arg2(argvec *a, const char *opt, const char *val)
{
    arg(a, opt);
    arg(a, val);
}

static void args(argvec *a, const char *opt, const run_list *l)
{
    for (size_t i = 0; i < l->n; i++) opt ? arg2(a, opt, l->v[i]) : arg(a, l->v[i]);
}

/* Runs one stage unless its key (argv + input file contents) is the one
 * stored from the last successful run and its outputs exist.  inputs and
 * outputs are NULL-terminated lists of paths. */
static fx_code stage(runner *r, const char *name, argvec *a, const char *const *inputs,
                     const char *const *outputs, int json)
{
    if (a->oom || !a->n) return FX_FAIL(r->ctx, FX_ENOMEM, "stage %s: its command line", name);
    char sdir[PATH_MAX + 8], key_path[PATH_MAX + 64], json_path[PATH_MAX + 64];
    char tmp_path[PATH_MAX + 64], log_path[PATH_MAX + 64], time_path[PATH_MAX + 64];
    snprintf(sdir, sizeof sdir, "%s/.run", r->dir);
    snprintf(key_path, sizeof key_path, "%s/%s.key", sdir, name);
    snprintf(json_path, sizeof json_path, "%s/%s.json", sdir, name);
    snprintf(tmp_path, sizeof tmp_path, "%s/%s.json.tmp", sdir, name);
    snprintf(time_path, sizeof time_path, "%s/%s.time", sdir, name);
    snprintf(log_path, sizeof log_path, "%s/logs/%s.log", r->dir, name);
    if (r->nst == sizeof r->st / sizeof r->st[0])
        return FX_FAIL(r->ctx, FX_EINVAL, "more than %zu stages", r->nst);
    run_stage *s = &r->st[r->nst++];
    memset(s, 0, sizeof *s);
    snprintf(s->name, sizeof s->name, "%s", name);
    /* the report shows paths relative to the results folder */
    const size_t dl = strlen(r->dir);
    size_t clen = 1;
    for (size_t i = 0; i < a->n; i++) clen += strlen(a->v[i]) + 1;
    if (!(s->command = fx_malloc(r->ctx, clen + 8, 1))) return fx_ctx_code(r->ctx);
    s->command[0] = 0;
    for (size_t i = 0; i < a->n; i++) {
        const char *w = a->v[i];
        if (!strncmp(w, r->dir, dl) && w[dl] == '/') w += dl + 1;
        if (i) strcat(s->command, " ");
        strcat(s->command, i == 0 && !strcmp(a->v[0], r->self) ? "flexcms" : w);
    }
    uint64_t h = run_fnv(RUN_FNV_INIT, FX_VERSION, strlen(FX_VERSION));
    for (size_t i = 1; i < a->n; i++) h = run_fnv(h, a->v[i], strlen(a->v[i]) + 1);
    for (size_t i = 0; inputs && inputs[i]; i++) {
        h = run_fnv(h, inputs[i], strlen(inputs[i]) + 1);
        run_fnv_file(&h, inputs[i]);   /* a missing input: the stage will say so */
    }
    char key[32], old[32] = "";
    snprintf(key, sizeof key, "%016llx", (unsigned long long)h);
    FILE *fp = fopen(key_path, "r");
    if (fp) {
        if (!fgets(old, sizeof old, fp)) old[0] = 0;
        fclose(fp);
        old[strcspn(old, "\n")] = 0;
    }
    int uptodate = !r->force && !strcmp(old, key) && (!json || exists(json_path));
    for (size_t i = 0; uptodate && outputs && outputs[i]; i++) uptodate = exists(outputs[i]);
    if (uptodate) {
        if ((fp = fopen(time_path, "r"))) {
            if (fscanf(fp, "%lf", &s->wall_s) != 1) s->wall_s = 0;
            fclose(fp);
        }
        if (!r->quiet) printf("%s%-9s up to date (skipped)\n", r->label, name);
    } else {
        unlink(key_path);
        if (!r->quiet) {
            printf("%s%-9s %s\n", r->label, name, s->command);
            fflush(stdout);
        }
        double t0 = fx_wtime();
        int code = spawn(a->v, json ? tmp_path : "/dev/null", log_path);
        s->wall_s = fx_wtime() - t0;
        if (code != 0) {
            char line[1024];
            last_line(log_path, line, sizeof line);
            unlink(tmp_path);
            if (!line[0]) snprintf(line, sizeof line, "exit status %d (see logs/%s.log)", code, name);
            snprintf(r->failed, sizeof r->failed, "%sstage %s failed: %s", r->label, name, line);
            return FX_FAIL(r->ctx, FX_EEXTERN, "%s", r->failed);
        }
        if (json && rename(tmp_path, json_path))
            return FX_FAIL_IN(r->ctx, FX_EIO, json_path, 0, "cannot rename: %s", strerror(errno));
        s->ran = 1;
        if ((fp = fopen(time_path, "w"))) {
            fprintf(fp, "%.6f\n", s->wall_s);
            fclose(fp);
        }
        if (!(fp = fopen(key_path, "w")))
            return FX_FAIL_IN(r->ctx, FX_EIO, key_path, 0, "cannot write: %s", strerror(errno));
        fprintf(fp, "%s\n", key);
        fclose(fp);
    }
    if (json && !(s->json = run_json_load(json_path)))
        return FX_FAIL_IN(r->ctx, FX_EPARSE, json_path, 0, "stage %s: its --json output is "
                          "not JSON", name);
    return FX_OK;
}

/* Options every model-reading stage gets. */
static void model_args(const runner *r, argvec *a)
{
    arg(a, r->model);
    if (r->p->dim) {
        char d[16];
        snprintf(d, sizeof d, "%ld", r->p->dim);
        arg2(a, "--dim", d);
    }
    args(a, "--section", &r->p->sections);
}

static void interface_args(const runner *r, argvec *a)
{
    const run_plan *p = r->p;
    args(a, "--interface", &p->interface);
    args(a, "--joint", &p->joints);
    char v[64];
    if (p->modes >= 0) {
        snprintf(v, sizeof v, "%ld", p->modes);
        arg2(a, "-n", v);
    } else {
        snprintf(v, sizeof v, "%.17g", p->fmax);
        arg2(a, "--fmax", v);
    }
}

/* A mechanism study with ${...}: written, substituted, into the results
 * folder, with ${body} the reduced body of this pipeline and ${dir} the
 * study's own folder. */
static fx_code study_file(runner *r, const run_var *over, const char *name, char *out,
                          size_t size)
{
    const run_plan *p = r->p;
    FILE *fp = fopen(p->study, "rb");
    if (!fp) return FX_FAIL_IN(r->ctx, FX_EIO, p->study, 0, "cannot open the study file");
    char *text = NULL;
    size_t n = 0, cap = 0, got;
    char buf[8192];
    while ((got = fread(buf, 1, sizeof buf, fp)) > 0) {
        if (n + got + 1 > cap) {
            cap = 2 * (n + got + 1);
            char *t = realloc(text, cap);
            if (!t) break;
            text = t;
        }
        memcpy(text + n, buf, got);
        n += got;
    }
    fclose(fp);
    if (!text) return FX_FAIL(r->ctx, FX_ENOMEM, "reading %s", p->study);
    text[n] = 0;
    if (!strstr(text, "${")) {
        free(text);
        if (over)
            return FX_FAIL_IN(r->ctx, FX_EINVAL, p->study, 0, "stress.quasi_static: the study "
                              "does not use ${%s}", over->name);
        snprintf(out, size, "%s", p->study);
        return FX_OK;
    }
    run_var var[RUN_MAXVARS + 2 + RUN_MAXLIST];
    size_t nv = 0;
    for (size_t i = 0; i < p->nvar; i++)
        var[nv++] = over && !strcmp(p->var[i].name, over->name) ? *over : p->var[i];
    /* ${node.NAME}: the id of the joint centre node NAME of reduce --joint */
    for (size_t k = 0; r->max_node > 0 && k < p->joints.n; k++) {
        const char *eq = strchr(p->joints.v[k], '=');
        if (!eq) continue;
        snprintf(var[nv].name, sizeof var[nv].name, "node.%.*s", (int)(eq - p->joints.v[k]),
                 p->joints.v[k]);
        snprintf(var[nv++].value, sizeof var[0].value, "%ld", r->max_node + 1 + (long)k);
    }
    char tmp[PATH_MAX], abs_dir[PATH_MAX];
    snprintf(tmp, sizeof tmp, "%s", p->study);
    if (!realpath(dirname(tmp), abs_dir)) snprintf(abs_dir, sizeof abs_dir, "%s", ".");
    snprintf(var[nv].name, sizeof var[nv].name, "dir");
    snprintf(var[nv++].value, sizeof var[0].value, "%.127s", abs_dir);
    snprintf(var[nv].name, sizeof var[nv].name, "body");
    snprintf(var[nv++].value, sizeof var[0].value, "body.h5");
    char *s = run_subst(text, var, nv, p->study, 1, r->ctx);
    free(text);
    if (!s) return fx_ctx_code(r->ctx);
    snprintf(out, size, "%s/%s.yaml", r->dir, name);
    fx_ofile *of = NULL;
    fx_code rc = fx_ofile_open(&of, out, r->ctx);
    if (!rc) {
        fputs(s, fx_ofile_stream(of));
        rc = fx_ofile_commit(&of, r->ctx);
    }
    free(s);
    return rc;
}

static fx_code run_case(runner *r)
{
    const run_plan *p = r->p;
    char logs[PATH_MAX + 8], mesh[PATH_MAX + 16], vtu[PATH_MAX + 16], body[PATH_MAX + 16];
    char plot[PATH_MAX + 32], study[PATH_MAX + 32], simdir[PATH_MAX + 16];
    char mtx[PATH_MAX + 16], mtxK[PATH_MAX + 32];
    fx_code rc;
    snprintf(logs, sizeof logs, "%s/logs", r->dir);
    snprintf(mesh, sizeof mesh, "%s/.run", r->dir);
    if ((rc = mkdirs(logs, r->ctx)) || (rc = mkdirs(mesh, r->ctx))) return rc;
    snprintf(mesh, sizeof mesh, "%s/mesh.msh", r->dir);
    snprintf(vtu, sizeof vtu, "%s/mesh.vtu", r->dir);
    snprintf(body, sizeof body, "%s/body.h5", r->dir);
    snprintf(plot, sizeof plot, "%s/convergence.svg", r->dir);
    snprintf(simdir, sizeof simdir, "%s/simulate", r->dir);
    snprintf(mtx, sizeof mtx, "%s/matrices", r->dir);
    snprintf(mtxK, sizeof mtxK, "%s/K.mtx", mtx);
    argvec *a = &r->arg;
    if (p->geometry[0]) {
        /* gmsh writes to a temporary name: a failed mesh leaves nothing */
        char tmp[PATH_MAX + 32], dim[8];
        snprintf(tmp, sizeof tmp, "%s/mesh.tmp.msh", r->dir);
        snprintf(dim, sizeof dim, "-%d", p->gmsh_dim);
        argv_reset(a);
        arg(a, r->gmsh);
        arg(a, dim);
        for (size_t i = 0; i < p->gmsh_set.n; i++) {
            char *eq = strchr(p->gmsh_set.v[i], '=');
            char k[128];
            snprintf(k, sizeof k, "%.*s", (int)(eq - p->gmsh_set.v[i]), p->gmsh_set.v[i]);
            arg(a, "-setnumber");
            arg2(a, k, eq + 1);
        }
        arg2(a, "-format", "msh41");
        arg(a, p->geometry);
        arg2(a, "-o", tmp);
        const char *in[] = {p->geometry, NULL}, *out[] = {mesh, NULL};
        if ((rc = stage(r, "mesh", a, in, out, 0))) return rc;
        if (r->st[r->nst - 1].ran && rename(tmp, mesh))
            return FX_FAIL_IN(r->ctx, FX_EIO, tmp, 0, "gmsh wrote no mesh (see logs/mesh.log)");
        snprintf(r->model, sizeof r->model, "%s", mesh);
    } else {
        snprintf(r->model, sizeof r->model, "%s", p->mesh);
    }
    const char *model_in[] = {r->model, NULL};
    if (p->assemble) {
        argv_reset(a);
        arg(a, r->self);
        arg(a, "assemble");
        model_args(r, a);
        arg2(a, "--vtu", vtu);
        if (p->eig) arg2(a, "--mtx", mtx);
        args(a, NULL, &p->assemble_args);
        arg(a, "--json");   /* no -q: the stage's warnings go to its log */
        const char *out[] = {vtu, p->eig ? mtxK : NULL, NULL};
        if ((rc = stage(r, "assemble", a, model_in, out, 1))) return rc;
    }
    if (p->eig) {
        char v[64], csv[PATH_MAX + 32], mtxM[PATH_MAX + 32], shapes[PATH_MAX + 32];
        snprintf(csv, sizeof csv, "%s/modes.csv", r->dir);
        snprintf(mtxM, sizeof mtxM, "%s/M.mtx", mtx);
        argv_reset(a);
        arg(a, r->self);
        arg(a, "modes");
        arg(a, mtx);
        if (p->eig_fmax > 0) {
            snprintf(v, sizeof v, "%.17g", p->eig_fmax);
            arg2(a, "--fmax", v);
        } else {
            snprintf(v, sizeof v, "%ld", p->eig_n > 0 ? p->eig_n : 10);
            arg2(a, "-n", v);
        }
        arg2(a, "--csv", csv);
        snprintf(shapes, sizeof shapes, "%s/modes_shapes.mtx", r->dir);
        arg2(a, "--modes-out", shapes);    /* the report's pictures */
        args(a, NULL, &p->eig_args);
        arg(a, "--json");   /* no -q: the stage's warnings go to its log */
        const char *in[] = {mtxK, mtxM, NULL}, *out[] = {csv, shapes, NULL};
        if ((rc = stage(r, "modes", a, in, out, 1))) return rc;
    }
    if (p->reduce && (p->ngauge || p->joints.n) &&
        (rc = run_gauge_elements(p, r->model, r->gauge_elem, r->gauge_xyz, r->gauge_xi,
                                 &r->max_node, r->ctx)))
        return rc;
    if (p->reduce) {
        argv_reset(a);
        arg(a, r->self);
        arg(a, "reduce");
        model_args(r, a);
        interface_args(r, a);
        if (p->recover[0]) arg2(a, "--recover", p->recover);
        for (size_t g = 0; g < p->ngauge; g++) {
            char gs[128];
            snprintf(gs, sizeof gs, "%ld:%.10g,%.10g,%.10g", r->gauge_elem[g], r->gauge_xi[g][0],
                     r->gauge_xi[g][1], r->gauge_xi[g][2]);
            arg2(a, "--gauge", gs);
        }
        args(a, NULL, &p->reduce_args);
        arg2(a, "-o", body);
        arg(a, "--json");   /* no -q: the stage's warnings go to its log */
        const char *out[] = {body, NULL};
        if ((rc = stage(r, "reduce", a, model_in, out, 1))) return rc;
        argv_reset(a);
        arg(a, r->self);
        arg(a, "info");
        arg(a, body);
        arg(a, "--json");   /* no -q: the stage's warnings go to its log */
        const char *in[] = {body, NULL};
        if ((rc = stage(r, "info", a, in, NULL, 1))) return rc;
    }
    if (p->compare) {
        argv_reset(a);
        arg(a, r->self);
        arg(a, "compare");
        model_args(r, a);
        interface_args(r, a);
        args(a, "--fix", &p->fix);
        if (p->compare_k > 0) {
            char k[32];
            snprintf(k, sizeof k, "%ld", p->compare_k);
            arg2(a, "--compare", k);
        }
        if (p->sweep_modes[0]) {
            arg2(a, "--sweep", p->sweep_modes);
            arg2(a, "--plot", plot);
        }
        args(a, NULL, &p->compare_args);
        arg(a, "--json");   /* no -q: the stage's warnings go to its log */
        const char *out[] = {p->sweep_modes[0] ? plot : NULL, NULL};
        if ((rc = stage(r, "compare", a, model_in, out, 1))) return rc;
    }
    char gch[128];   /* the channel of the stress at the body's gauges */
    snprintf(gch, sizeof gch, "gauges %s", p->stress_body);
    if (p->simulate) {
        if ((rc = study_file(r, NULL, "simulate", study, sizeof study))) return rc;
        argv_reset(a);
        arg(a, r->self);
        arg(a, "simulate");
        arg(a, study);
        arg2(a, "-o", simdir);
        if (p->stress) arg2(a, "--channel", gch);   /* the stress stage's columns */
        args(a, NULL, &p->simulate_args);
        arg(a, "--json");   /* no -q: the stage's warnings go to its log */
        /* the study's body files: the reduced body of this pipeline */
        const char *in[] = {study, p->reduce ? body : NULL, NULL};
        char hist[PATH_MAX + 32];
        snprintf(hist, sizeof hist, "%s/history.csv", simdir);
        const char *out[] = {hist, NULL};
        if ((rc = stage(r, "simulate", a, in, out, 1))) return rc;
    }
    char qstudy[PATH_MAX + 32] = "", qdir[PATH_MAX + 16] = "";
    if (p->stress && p->qs_param[0]) {
        /* the quasi-static reference: the same study at a low speed */
        run_var over;
        snprintf(over.name, sizeof over.name, "%s", p->qs_param);
        snprintf(over.value, sizeof over.value, "%s", p->qs_value);
        if ((rc = study_file(r, &over, "simulate-qs", qstudy, sizeof qstudy))) return rc;
        snprintf(qdir, sizeof qdir, "%s/simulate-qs", r->dir);
        argv_reset(a);
        arg(a, r->self);
        arg(a, "simulate");
        arg(a, qstudy);
        arg2(a, "-o", qdir);
        arg2(a, "--channel", gch);
        args(a, NULL, &p->simulate_args);
        arg(a, "--json");   /* no -q: the stage's warnings go to its log */
        const char *in[] = {qstudy, body, NULL};
        char hist[PATH_MAX + 32];
        snprintf(hist, sizeof hist, "%s/history.csv", qdir);
        const char *out[] = {hist, NULL};
        if ((rc = stage(r, "simulate-qs", a, in, out, 1))) return rc;
    }
    if (p->stress) {
        /* in this process: cheap, and always redone from the files above */
        if (r->nst == sizeof r->st / sizeof r->st[0])
            return FX_FAIL(r->ctx, FX_EINVAL, "more than %zu stages", r->nst);
        run_stage *s = &r->st[r->nst++];
        memset(s, 0, sizeof *s);
        snprintf(s->name, sizeof s->name, "stress");
        s->command = fx_aprintf(r->ctx, "(flexcms run) gauges of body.h5 from "
                                "simulate/history.csv%s",
                                p->quasi_static ? ", dynamic and quasi-static" : "");
        if (!s->command) return fx_ctx_code(r->ctx);
        /* the key: the gauges and every file the recovery reads */
        char kp[PATH_MAX + 32], jp[PATH_MAX + 32], hist[PATH_MAX + 32], sj[PATH_MAX + 32];
        snprintf(kp, sizeof kp, "%s/.run/stress.key", r->dir);
        snprintf(jp, sizeof jp, "%s/.run/stress.json", r->dir);
        snprintf(sj, sizeof sj, "%s/.run/simulate.json", r->dir);
        snprintf(hist, sizeof hist, "%s/history.csv", simdir);
        uint64_t h = run_fnv(RUN_FNV_INIT, FX_VERSION, strlen(FX_VERSION));
        h = run_fnv(h, p->stress_body, strlen(p->stress_body) + 1);
        h = run_fnv(h, p->stress_against, strlen(p->stress_against) + 1);
        h = run_fnv(h, &p->quasi_static, sizeof p->quasi_static);
        for (size_t g = 0; g < p->ngauge; g++) {
            h = run_fnv(h, p->gauge_name[g], strlen(p->gauge_name[g]) + 1);
            h = run_fnv(h, &r->gauge_elem[g], sizeof r->gauge_elem[g]);
        }
        char qhist[PATH_MAX + 32] = "";
        if (qdir[0]) snprintf(qhist, sizeof qhist, "%s/history.csv", qdir);
        const char *const files[] = {body, hist, study, sj, qhist};
        for (size_t i = 0; i < 5; i++) run_fnv_file(&h, files[i]);
        h = run_fnv(h, p->qs_value, strlen(p->qs_value) + 1);
        h = run_fnv(h, &p->qs_power, sizeof p->qs_power);
        char key[32], old[32] = "";
        snprintf(key, sizeof key, "%016llx", (unsigned long long)h);
        FILE *fp = fopen(kp, "r");
        if (fp) {
            if (!fgets(old, sizeof old, fp)) old[0] = 0;
            fclose(fp);
            old[strcspn(old, "\n")] = 0;
        }
        char csv[PATH_MAX + 32];
        snprintf(csv, sizeof csv, "%s/stress.csv", r->dir);
        char tp[PATH_MAX + 32];
        snprintf(tp, sizeof tp, "%s/.run/stress.time", r->dir);
        if (!r->force && !strcmp(key, old) && exists(csv) && (s->json = run_json_load(jp))) {
            if (!r->quiet) printf("%s%-9s up to date (skipped)\n", r->label, "stress");
            if ((fp = fopen(tp, "r"))) {
                if (fscanf(fp, "%lf", &s->wall_s) != 1) s->wall_s = 0;
                fclose(fp);
            }
        } else {
            if (!r->quiet) {
                printf("%s%-9s %s\n", r->label, "stress", s->command);
                fflush(stdout);
            }
            unlink(kp);
            double t0 = fx_wtime();
            if ((rc = run_stress(p, r->dir, qdir[0] != 0, r->gauge_elem,
                                 (const double(*)[3])r->gauge_xyz, &s->json, r->ctx)))
                return rc;
            s->ran = 1;
            s->wall_s = fx_wtime() - t0;
            if ((fp = fopen(tp, "w"))) {
                fprintf(fp, "%.6f\n", s->wall_s);
                fclose(fp);
            }
            if ((fp = fopen(kp, "w"))) {
                fprintf(fp, "%s\n", key);
                fclose(fp);
            }
        }
    }
    return run_report(p, r->dir, r->st, r->nst, r->ctx);
}

static void runner_free(runner *r)
{
    argv_free(&r->arg);
    for (size_t i = 0; i < r->nst; i++) {
        if (r->st[i].json) fy_document_destroy(r->st[i].json);
        free(r->st[i].command);
    }
    r->nst = 0;
}

/* One case in this process; returns the exit code. */
static int one_case(const char *path, const run_var *over, size_t nover, const char *dir,
                    const char *label, const char *self, const char *gmsh, int force,
                    const cli_common *co)
{
    fx_ctx *ctx = fx_ctx_create();
    if (!ctx) return CLI_FAILED;
    cli_common_apply(co, ctx);
    run_plan p;
    runner r = {.p = &p, .self = self, .gmsh = gmsh, .force = force, .quiet = co->quiet,
                .ctx = ctx};
    int status = CLI_FAILED;
    if (run_plan_read(path, over, nover, &p, ctx)) goto done;
    snprintf(r.dir, sizeof r.dir, "%s", dir);
    snprintf(r.label, sizeof r.label, "%s", label);
    fx_code rc = run_case(&r);
    run_plan_free(&p);
    if (!rc) status = CLI_OK;
done:
    if (status != CLI_OK && r.failed[0]) fprintf(stderr, "flexcms run: %s\n", r.failed);
    else if (status != CLI_OK) cli_fail("run", ctx);
    runner_free(&r);
    fx_ctx_destroy(&ctx);
    return status;
}

int cmd_run(int argc, char **argv)
{
    static const struct option opts[] = {{"output", required_argument, NULL, 'o'},
                                         {"jobs", required_argument, NULL, 'j'},
                                         {"force", no_argument, NULL, 'F'},
                                         {"gmsh", required_argument, NULL, 'G'},
                                         {"set", required_argument, NULL, 'S'},
                                         CLI_COMMON_OPTIONS,
                                         {NULL, 0, NULL, 0}};
    cli_common co = {0};
    int help_shown = 0, c, force = 0;
    long jobs = 1;
    const char *outdir = NULL, *gmsh = "gmsh";
    run_var set[RUN_MAXVARS + 1];
    size_t nset = 0;
    optind = 1;
    while ((c = getopt_long(argc, argv, "o:j:" CLI_COMMON_SHORT, opts, NULL)) != -1) {
        switch (c) {
        case 'o': outdir = optarg; break;
        case 'j':
            if (cli_parse_count("run", "--jobs", optarg, &jobs)) return CLI_USAGE;
            break;
        case 'F': force = 1; break;
        case 'G': gmsh = optarg; break;
        case 'S': {
            const char *eq = strchr(optarg, '=');
            if (!eq || eq == optarg || (size_t)(eq - optarg) >= sizeof set[0].name ||
                strlen(eq + 1) >= sizeof set[0].value)
                return cli_usage_error("run", "--set: expected NAME=VALUE, got '%s'", optarg);
            if (nset == RUN_MAXVARS) return cli_usage_error("run", "too many --set");
            snprintf(set[nset].name, sizeof set[0].name, "%.*s", (int)(eq - optarg), optarg);
            snprintf(set[nset++].value, sizeof set[0].value, "%s", eq + 1);
            break;
        }
        default:
            if (!cli_common_option(c, &co, &help_shown, help)) return cli_bad_option("run");
        }
    }
    if (help_shown) return CLI_OK;
    if (argc - optind != 1)
        return cli_usage_error("run", "expected one PIPELINE.yaml, got %d arguments",
                               argc - optind);
    const char *path = argv[optind];
    char defdir[PATH_MAX], dir[PATH_MAX], self[PATH_MAX];
    if (!outdir) {
        size_t len = strlen(path);
        if (len > 5 && !strcmp(path + len - 5, ".yaml")) len -= 5;
        snprintf(defdir, sizeof defdir, "%.*s.out", (int)len, path);
        outdir = defdir;
    }
    /* the stages are this very executable */
    ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
    if (n <= 0) {
        fprintf(stderr, "flexcms run: cannot find its own executable\n");
        return CLI_FAILED;
    }
    self[n] = 0;

    fx_ctx *ctx = fx_ctx_create();
    if (!ctx) return CLI_FAILED;
    cli_common_apply(&co, ctx);
    run_plan p;
    int status = CLI_FAILED, have_plan = 0;
    if (run_plan_read(path, set, nset, &p, ctx) || mkdirs(outdir, ctx)) goto done;
    for (size_t i = 0; i < nset; i++)
        if (!strcmp(set[i].name, p.sweep_name)) {            /* one case */
            for (size_t k = 0; k < p.sweep_values.n; k++) free(p.sweep_values.v[k]);
            p.sweep_values.n = 0;
        }
    have_plan = 1;
    if (!realpath(outdir, dir)) {
        FX_FAIL_IN(ctx, FX_EIO, outdir, 0, "cannot resolve the folder: %s", strerror(errno));
        goto done;
    }
    fflush(stdout);
    if (!p.sweep_values.n) {
        status = one_case(path, set, nset, dir, "", self, gmsh, force, &co);
    } else {
        const size_t nc = p.sweep_values.n;
        char *cdir[RUN_MAXLIST];
        int ok[RUN_MAXLIST];
        pid_t pid[RUN_MAXLIST];
        size_t next = 0, running = 0, nfail = 0;
        for (size_t i = 0; i < nc; i++) {
            size_t len = strlen(dir) + strlen(p.sweep_name) + strlen(p.sweep_values.v[i]) + 8;
            if (!(cdir[i] = malloc(len))) {
                for (size_t k = 0; k < i; k++) free(cdir[k]);
                FX_FAIL(ctx, FX_ENOMEM, "sweep folders");
                goto done;
            }
            snprintf(cdir[i], len, "%s/%s=%s", dir, p.sweep_name, p.sweep_values.v[i]);
            ok[i] = 0;
            pid[i] = 0;
        }
        while (next < nc || running) {
            if (next < nc && running < (size_t)jobs) {
                run_var *v = &set[nset];
                snprintf(v->name, sizeof v->name, "%s", p.sweep_name);
                snprintf(v->value, sizeof v->value, "%s", p.sweep_values.v[next]);
                char label[256];
                snprintf(label, sizeof label, "[%s=%s] ", v->name, v->value);
                fflush(stdout);
                fflush(stderr);
                pid_t k = fork();
                if (k == 0) {
                    fx_ctx_destroy(&ctx);
                    int code = one_case(path, set, nset + 1, cdir[next], label, self, gmsh,
                                        force, &co);
                    fflush(stdout);      /* _exit does not flush: piped output was lost */
                    fflush(stderr);
                    _exit(code);
                }
                if (k < 0) {
                    fprintf(stderr, "flexcms run: cannot fork: %s\n", strerror(errno));
                    nfail++;
                } else {
                    pid[next] = k;
                    running++;
                }
                next++;
                continue;
            }
            int ws;
            pid_t k = wait(&ws);
            if (k < 0) break;
            running--;
            for (size_t i = 0; i < nc; i++)
                if (pid[i] == k) ok[i] = WIFEXITED(ws) && WEXITSTATUS(ws) == 0;
        }
        for (size_t i = 0; i < nc; i++) nfail += !ok[i];
        fx_code rc = run_sweep_report(&p, dir, cdir, ok, nc, ctx);
        for (size_t i = 0; i < nc; i++) free(cdir[i]);
        if (rc) goto done;
        if (nfail) {
            FX_FAIL(ctx, FX_EEXTERN, "%zu of %zu sweep cases failed (their errors are above)",
                    nfail, nc);
            goto done;
        }
        status = CLI_OK;
    }
    if (status == CLI_OK) {
        if (co.json) {
            cli_json j;
            cli_json_begin(&j, stdout);
            cli_json_str(&j, "pipeline", path);
            cli_json_str(&j, "results", dir);
            char rep[PATH_MAX + 16];
            snprintf(rep, sizeof rep, "%s/report.md", dir);
            cli_json_str(&j, "report", rep);
            cli_json_end(&j);
        } else {
            printf("report: %s/report.md\n", outdir);
        }
    }
done:
    if (status != CLI_OK && fx_ctx_code(ctx)) status = cli_fail("run", ctx);
    if (have_plan) run_plan_free(&p);
    fx_ctx_destroy(&ctx);
    return status;
}
