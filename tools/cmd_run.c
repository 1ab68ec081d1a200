/* flexcms run: a pipeline from geometry to reduced bodies to mechanism
 * results (docs/run.md).  The stages of a case come from the stage table
 * (run_stage.c); each runs as the flexcms sub-command (or gmsh) it is, in
 * its own process, with --json captured, so each stays usable alone; a
 * stage whose key (its command, the contents of its inputs) is the stored
 * one and whose outputs are those it wrote is skipped. */
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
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
    "sub-folder, run in parallel processes.  Stage lines go to stderr; stdout\n"
    "has where the report is (with --json, one JSON object).\n"
    "\n"
    "Options:\n"
    "  -o, --output DIR   results folder (default: ./NAME.out in the current\n"
    "                     folder, NAME the pipeline file's name without .yaml)\n"
    "  -j, --jobs N       sweep cases run at the same time (default 1)\n"
    "      --set NAME=VALUE  override a parameter of the pipeline (repeatable); setting\n"
    "                     the swept parameter runs that one case\n"
    "      --force        run every stage, even if up to date\n"
    "      --gmsh PROG    the gmsh program (default: gmsh on PATH)\n" CLI_COMMON_HELP;

typedef struct runner {
    run_case c;                  /* what the stage table needs             */
    const char *label;           /* "[h=0.02] " in a sweep, or ""          */
    int force, quiet;
    run_stage *st;               /* the finished stages, for the report   */
    size_t nst;
    char *failed;                /* a stage's own error, printed as is     */
    const char *failed_stage;
    fx_ctx *ctx;
} runner;

/* ---- files ------------------------------------------------------------- */
static int exists(const char *path)
{
    struct stat sb;
    return stat(path, &sb) == 0;
}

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

/* A folder flexcms run makes inside the results folder: created if
 * missing, and refused when it is anything but a folder (a planted
 * symbolic link would send the outputs elsewhere). */
static fx_code mkdir_inside(const char *path, fx_ctx *ctx)
{
    struct stat sb;
    if (mkdir(path, 0777) && errno != EEXIST)
        return FX_FAIL_IN(ctx, FX_EIO, path, 0, "cannot create the folder: %s", strerror(errno));
    if (lstat(path, &sb) || !S_ISDIR(sb.st_mode))
        return FX_FAIL_IN(ctx, FX_EIO, path, 0, "is not a folder (a symbolic link?): flexcms "
                          "run writes only into folders it made");
    return FX_OK;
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

/* Writes text to path through a temporary and a rename (a link at path
 * is replaced, never followed). */
static fx_code write_text(const char *path, const char *text, fx_ctx *ctx)
{
    fx_ofile *of = NULL;
    fx_code rc = fx_ofile_open(&of, path, ctx);
    if (rc) return rc;
    fputs(text, fx_ofile_stream(of));
    return fx_ofile_commit(&of, ctx);
}

/* Removes the temporary files (NAME.tmp.PID.XXXXXX, fx_tmpname_for) that
 * a killed flexcms left in folder: only those whose writer is gone. */
static void remove_stale_tmp(const char *folder)
{
    DIR *d = opendir(folder);
    if (!d) return;
    struct dirent *e;
    while ((e = readdir(d))) {
        const char *t = strstr(e->d_name, ".tmp.");
        char *end;
        if (!t) continue;
        const long pid = strtol(t + 5, &end, 10);
        if (end == t + 5 || *end != '.' || strlen(end + 1) != 6 || pid <= 0) continue;
        if (pid == (long)getpid() || !kill((pid_t)pid, 0) || errno != ESRCH) continue;
        char *path = fx_aprintf(NULL, "%s/%s", folder, e->d_name);
        if (path) unlink(path);
        free(path);
    }
    closedir(d);
}

/* ---- running one stage --------------------------------------------------- */
/* Appends w to the shell command line b, quoted when the shell would read
 * it otherwise. */
static void shell_word(FILE *b, const char *w)
{
    static const char safe[] = "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789"
                               "_-+=.,/:@%";
    if (w[0] && !w[strspn(w, safe)]) {
        fputs(w, b);
        return;
    }
    fputc('\'', b);
    for (const char *s = w; *s; s++)
        if (*s == '\'') fputs("'\\''", b);
        else fputc(*s, b);
    fputc('\'', b);
}

/* The stage's command as a shell line, paths relative to the case folder
 * (where it runs), flexcms for this executable. */
static char *command_line(const runner *r, const run_stage_def *d)
{
    if (d->inproc) return strdup(d->argv.v[0]);
    char *s = NULL;
    size_t n = 0;
    FILE *b = open_memstream(&s, &n);
    if (!b) return NULL;
    const size_t dl = strlen(r->c.dir);
    for (size_t i = 0; i < d->argv.n; i++) {
        const char *w = d->argv.v[i];
        if (!strncmp(w, r->c.dir, dl) && w[dl] == '/') w += dl + 1;
        if (i) fputc(' ', b);
        if (i == 0 && !strcmp(w, r->c.self)) fputs("flexcms", b);
        else shell_word(b, w);
    }
    if (fclose(b)) {
        free(s);
        return NULL;
    }
    return s;
}

/* Runs argv in its own process group, stdout to out_path (NULL: nothing)
 * and stderr to err_path, both files already made; it dies with this
 * process.  Returns the exit status, 128 + signal, or -1. */
static int spawn(char *const argv[], const char *out_path, const char *err_path)
{
    const pid_t parent = getpid();
    pid_t pid = fork();
    if (pid < 0) return -1;
    if (pid == 0) {
        setpgid(0, 0);
        if (prctl(PR_SET_PDEATHSIG, SIGKILL) || getppid() != parent) _exit(126);
        signal(SIGPIPE, SIG_DFL);
        int fo = open(out_path ? out_path : "/dev/null", O_WRONLY | O_NOFOLLOW);
        int fe = open(err_path, O_WRONLY | O_NOFOLLOW);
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

/* The last non-empty line of a log (a sub-command's one-line error). */
static char *last_line(const char *path)
{
    char *text = run_read_file(path), *best = NULL;
    if (!text) return NULL;
    for (char *line = strtok(text, "\n"); line; line = strtok(NULL, "\n")) {
        size_t n = strlen(line);
        while (n && (line[n - 1] == '\r' || line[n - 1] == ' ')) line[--n] = 0;
        /* gmsh's own errors start "Error   : " */
        if (n && (strncmp(line, "Info", 4) || strstr(line, "rror"))) best = line;
    }
    char *s = best ? strdup(best) : NULL;
    free(text);
    return s;
}

/* The stage's key: flexcms's version, its command, its declared inputs
 * (names and contents) and its extra key bytes. */
static uint64_t stage_key(const run_stage_def *d)
{
    uint64_t h = fx_fnv(FX_FNV_INIT, FX_VERSION, strlen(FX_VERSION));
    for (size_t i = 1; i < d->argv.n; i++) h = fx_fnv(h, d->argv.v[i], strlen(d->argv.v[i]) + 1);
    for (size_t i = 0; i < d->in.n; i++) {
        h = fx_fnv(h, d->in.v[i], strlen(d->in.v[i]) + 1);
        fx_fnv_file(&h, d->in.v[i]);   /* a missing input: the stage will say so */
    }
    return d->key ? fx_fnv(h, d->key, d->nkey) : h;
}

/* The key file: the key, then one hash per output, as written after the
 * stage succeeded (a manifest: an output changed or half-replaced since,
 * by a kill or by hand, makes the stage run again). */
static char *key_text(const run_stage_def *d, uint64_t key)
{
    char *s = NULL;
    size_t n = 0;
    FILE *b = open_memstream(&s, &n);
    if (!b) return NULL;
    fprintf(b, "%016llx\n", (unsigned long long)key);
    for (size_t i = 0; i < d->out.n; i++) {
        uint64_t h = FX_FNV_INIT;
        if (!fx_fnv_file(&h, d->out.v[i])) h = 0;
        fprintf(b, "%016llx\n", (unsigned long long)h);
    }
    if (fclose(b)) {
        free(s);
        return NULL;
    }
    return s;
}

/* A stage's own one-line error, "flexcms CMD: CATEGORY: ...", keeps its
 * category (invalid argument, singular matrix, ...); other programs' are
 * external failures. */
static fx_code stage_fail(runner *r, const char *name, const char *why)
{
    fx_code code = FX_EEXTERN;
    for (int c = -1; !strncmp(why, "flexcms ", 8) && c >= -16; c--) {
        const char *t = fx_code_str((fx_code)c);
        const char *at = t ? strstr(why, t) : NULL;
        if (at && at - why >= 2 && !strncmp(at - 2, ": ", 2) && at[strlen(t)] == ':') {
            code = (fx_code)c;
            break;
        }
    }
    free(r->failed);
    r->failed = fx_aprintf(NULL, "%sstage %s failed: %s", r->label, name, why);
    r->failed_stage = name;
    return FX_FAIL(r->ctx, code, "stage %s failed: %s", name, why);
}

/* Runs a spawned stage: its --json to .run/NAME.json, its messages to
 * logs/NAME.log, both through temporaries renamed at the end. */
static fx_code run_command(runner *r, const run_stage_def *d, const char *json_path,
                           const char *log_path)
{
    fx_ctx *ctx = r->ctx;
    char *jt = fx_aprintf(ctx, "%s.tmp.%ld.XXXXXX", json_path, (long)getpid());
    char *lt = fx_aprintf(ctx, "%s.tmp.%ld.XXXXXX", log_path, (long)getpid());
    if (!jt || !lt) {
        free(jt);
        free(lt);
        return fx_ctx_code(ctx);
    }
    int fj = d->json ? mkstemp(jt) : 0, fl = mkstemp(lt);
    fx_code rc = FX_OK;
    if (fj < 0 || fl < 0) {
        rc = FX_FAIL_IN(ctx, FX_EIO, log_path, 0, "cannot create a file: %s", strerror(errno));
    } else {
        if (d->json) close(fj);
        close(fl);
        if (d->tmp_out) unlink(d->tmp_out);
        const int code = spawn(d->argv.v, d->json ? jt : NULL, lt);
        if (rename(lt, log_path)) unlink(lt);
        if (code != 0) {
            char *line = last_line(log_path);
            char *why = line ? line : fx_aprintf(NULL, "exit status %d (see logs/%s.log)", code,
                                                 d->name);
            rc = stage_fail(r, d->name, why ? why : "(out of memory)");
            free(why);
        } else if (d->json && rename(jt, json_path)) {
            rc = FX_FAIL_IN(ctx, FX_EIO, json_path, 0, "cannot rename: %s", strerror(errno));
        } else if (d->tmp_out && rename(d->tmp_out, d->out.v[0])) {
            rc = FX_FAIL_IN(ctx, FX_EIO, d->tmp_out, 0, "%s wrote no output (see logs/%s.log)",
                            d->argv.v[0], d->name);
        }
    }
    if (d->json) unlink(jt);
    if (d->tmp_out) unlink(d->tmp_out);
    free(jt);
    free(lt);
    return rc;
}

/* Runs one stage unless it is up to date; adds it to the finished ones. */
static fx_code stage(runner *r, const run_stage_def *d)
{
    fx_ctx *ctx = r->ctx;
    const char *dir = r->c.dir;
    run_stage *st = realloc(r->st, (r->nst + 1) * sizeof *st);
    if (!st) return FX_FAIL(ctx, FX_ENOMEM, "stage %s", d->name);
    r->st = st;
    run_stage *s = &r->st[r->nst++];
    memset(s, 0, sizeof *s);
    snprintf(s->name, sizeof s->name, "%s", d->name);
    if (!(s->command = command_line(r, d))) return FX_FAIL(ctx, FX_ENOMEM, "stage %s", d->name);
    fx_code rc = FX_OK;
    for (size_t i = 0; i < d->out.n && !rc; i++) rc = check_output(d->out.v[i], dir, ctx);
    char *key_path = fx_aprintf(ctx, "%s/.run/%s.key", dir, d->name);
    char *json_path = fx_aprintf(ctx, "%s/.run/%s.json", dir, d->name);
    char *time_path = fx_aprintf(ctx, "%s/.run/%s.time", dir, d->name);
    char *log_path = fx_aprintf(ctx, "%s/logs/%s.log", dir, d->name);
    char *old = NULL, *now = NULL;
    if (rc || !key_path || !json_path || !time_path || !log_path) {
        rc = rc ? rc : fx_ctx_code(ctx);
        goto done;
    }
    const uint64_t key = stage_key(d);
    old = run_read_file(key_path);
    now = key_text(d, key);
    if (!now) {
        rc = FX_FAIL(ctx, FX_ENOMEM, "stage %s", d->name);
        goto done;
    }
    if (!r->force && old && !strcmp(old, now) && (!d->json || exists(json_path))) {
        char *t = run_read_file(time_path);
        if (!t || sscanf(t, "%lf", &s->wall_s) != 1) s->wall_s = 0;
        free(t);
        if (!r->quiet) fprintf(stderr, "%s%-9s up to date (skipped)\n", r->label, d->name);
    } else {
        unlink(key_path);
        if (!r->quiet) fprintf(stderr, "%s%-9s %s\n", r->label, d->name, s->command);
        const double t0 = fx_wtime();
        if (d->inproc) {
            rc = run_stress(r->c.p, dir, r->c.qs_study != NULL, r->c.gauge_elem,
                            (const double(*)[3])r->c.gauge_xyz, &s->json, ctx);
            if (rc) {
                char buf[1200];
                stage_fail(r, d->name, fx_status_format(fx_ctx_status(ctx), buf, sizeof buf));
            }
        } else {
            rc = run_command(r, d, json_path, log_path);
        }
        if (rc) goto done;
        s->wall_s = fx_wtime() - t0;
        s->ran = 1;
        char ts[32];
        snprintf(ts, sizeof ts, "%.6f\n", s->wall_s);
        free(now);
        if (!(now = key_text(d, key))) {   /* the outputs as written */
            rc = FX_FAIL(ctx, FX_ENOMEM, "stage %s", d->name);
            goto done;
        }
        if ((rc = write_text(time_path, ts, ctx)) || (rc = write_text(key_path, now, ctx)))
            goto done;
    }
    if (d->json && !s->json && !(s->json = run_json_load(json_path)))
        rc = FX_FAIL_IN(ctx, FX_EPARSE, json_path, 0, "stage %s: its --json output is not JSON",
                        d->name);
done:
    free(key_path);
    free(json_path);
    free(time_path);
    free(log_path);
    free(old);
    free(now);
    return rc;
}

static fx_code run_stages(runner *r)
{
    const run_plan *p = r->c.p;
    const char *dir = r->c.dir;
    fx_ctx *ctx = r->ctx;
    static const char *const sub[] = {"logs", ".run", "matrices", "simulate", "simulate-qs"};
    char *path = NULL, *mesh = NULL;
    fx_code rc = FX_OK;
    for (size_t i = 0; i < sizeof sub / sizeof sub[0] && !rc; i++) {
        if (!(path = fx_aprintf(ctx, "%s/%s", dir, sub[i]))) return fx_ctx_code(ctx);
        if (i < 2) rc = mkdir_inside(path, ctx);
        if (!rc) remove_stale_tmp(path);
        free(path);
    }
    remove_stale_tmp(dir);
    /* the report is of one run: no old report beside new results */
    static const char *const rep[] = {"report.md", "report.html", "results.json", "stages.csv",
                                      ".run/error.txt"};
    for (size_t i = 0; i < sizeof rep / sizeof rep[0] && !rc; i++) {
        if (!(path = fx_aprintf(ctx, "%s/%s", dir, rep[i]))) return fx_ctx_code(ctx);
        unlink(path);
        free(path);
    }
    if (rc) return rc;
    const char *why[3];
    const size_t nnot = run_checks_not_run(p, why);
    for (size_t k = 0; k < nnot && !r->quiet; k++)
        fprintf(stderr, "%sflexcms run: warning: %s\n", r->label, why[k]);
    if (p->geometry[0] && !(mesh = fx_aprintf(ctx, "%s/mesh.msh", dir))) return fx_ctx_code(ctx);
    r->c.model = mesh ? mesh : p->mesh;
    for (size_t k = 0; k < run_stage_kinds() && !rc; k++) {
        run_stage_def d;
        if ((rc = run_stage_build(&r->c, k, &d, ctx))) {
            if (!r->failed) {
                char buf[1200];
                free(r->failed);
                r->failed = fx_aprintf(NULL, "%s%s", r->label,
                                       fx_status_format(fx_ctx_status(ctx), buf, sizeof buf));
            }
            break;
        }
        if (d.name) rc = stage(r, &d);
        run_stage_def_free(&d);
    }
    if (!rc) rc = run_report(p, dir, r->st, r->nst, ctx);
    r->c.model = NULL;
    free(mesh);
    return rc;
}

/* ---- one case, a sweep ---------------------------------------------------- */
/* Records a failed case for the sweep's report: its category (the fx_code),
 * the failed stage and its one-line error, in .run/error.txt. */
static void record_failure(const runner *r, fx_code code, const char *msg)
{
    char *rd = fx_aprintf(NULL, "%s/.run", r->c.dir);
    char *path = fx_aprintf(NULL, "%s/.run/error.txt", r->c.dir);
    char *text = fx_aprintf(NULL, "%d\n%s\n%s\n", (int)code,
                            r->failed_stage ? r->failed_stage : "", msg);
    fx_ctx *ctx = fx_ctx_create();
    /* best effort: without it the sweep's report says the case gave no message */
    if (rd && path && text && ctx && !mkdir_inside(rd, ctx) && write_text(path, text, ctx))
        unlink(path);
    fx_ctx_destroy(&ctx);
    free(rd);
    free(path);
    free(text);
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
    runner r = {.c = {.p = &p, .dir = dir, .self = self, .gmsh = gmsh}, .label = label,
                .force = force, .quiet = co->quiet, .ctx = ctx};
    int status = CLI_FAILED;
    fx_code rc = run_plan_read(path, over, nover, &p, ctx);
    if (!rc) {
        rc = run_stages(&r);
        run_plan_free(&p);
    }
    if (!rc) {
        status = CLI_OK;
    } else {
        char buf[1200];
        const char *msg = r.failed ? r.failed + strlen(label)
                                   : fx_status_format(fx_ctx_status(ctx), buf, sizeof buf);
        record_failure(&r, fx_ctx_code(ctx), msg);
        if (r.failed) fprintf(stderr, "flexcms run: %s\n", r.failed);
        else cli_fail("run", ctx);
    }
    for (size_t i = 0; i < r.nst; i++) {
        if (r.st[i].json) fy_document_destroy(r.st[i].json);
        free(r.st[i].command);
    }
    free(r.st);
    free(r.failed);
    free(r.c.study);
    free(r.c.qs_study);
    fx_ctx_destroy(&ctx);
    return status;
}

/* A folder name from a parameter's name and value: NAME=VALUE with every
 * byte but letters, digits and - _ + , . percent-encoded (%2F for '/'),
 * a leading dot too, so a value can name neither a path nor a hidden
 * folder and two values never share a folder; names past 200 bytes end
 * in '~' and a hash of the whole. */
static char *case_folder(const char *name, const char *value)
{
    static const char keep[] = "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789"
                               "-_+,.";
    char *s = NULL;
    size_t n = 0;
    FILE *b = open_memstream(&s, &n);
    if (!b) return NULL;
    const char *part[2] = {name, value};
    for (int k = 0; k < 2; k++) {
        if (k) fputc('=', b);
        for (const unsigned char *c = (const unsigned char *)part[k]; *c; c++) {
            if (strchr(keep, *c) && *c && !(*c == '.' && c == (const unsigned char *)part[k]))
                fputc(*c, b);
            else
                fprintf(b, "%%%02X", *c);
        }
    }
    if (fclose(b)) {
        free(s);
        return NULL;
    }
    if (n > 200) {
        uint64_t h = fx_fnv(FX_FNV_INIT, s, n);
        snprintf(s + 180, n - 180 + 1, "~%016llx", (unsigned long long)h);
    }
    return s;
}

/* The cases of a sweep, jobs at a time; fills res (ok, error, log). */
static fx_code sweep(const run_plan *p, const char *path, run_var *set, size_t nset,
                     const char *self, const char *gmsh, int force, long jobs,
                     const cli_common *co, run_case_result *res, char **label, fx_ctx *ctx)
{
    const size_t nc = p->sweep_values.n;
    pid_t *pid = calloc(nc, sizeof *pid);
    if (!pid) return FX_FAIL(ctx, FX_ENOMEM, "sweep");
    size_t next = 0, running = 0;
    while (next < nc || running) {
        if (next < nc && running < (size_t)jobs) {
            set[nset] = (run_var){p->sweep_name, p->sweep_values.v[next]};
            fflush(stdout);
            fflush(stderr);
            const pid_t parent = getpid();
            pid_t k = fork();
            if (k == 0) {
                /* a case dies with the run, its stages with the case */
                if (prctl(PR_SET_PDEATHSIG, SIGKILL) || getppid() != parent) _exit(CLI_FAILED);
                fx_ctx_destroy(&ctx);
                int code = one_case(path, set, nset + 1, res[next].dir, label[next], self, gmsh,
                                    force, co);
                fflush(stdout);      /* _exit does not flush: piped output was lost */
                fflush(stderr);
                _exit(code);
            }
            if (k < 0) fprintf(stderr, "flexcms run: cannot fork: %s\n", strerror(errno));
            else running++;
            pid[next++] = k;
            continue;
        }
        int ws;
        pid_t k = wait(&ws);
        if (k < 0) break;
        running--;
        for (size_t i = 0; i < nc; i++)
            if (pid[i] == k) res[i].ok = WIFEXITED(ws) && WEXITSTATUS(ws) == 0;
    }
    free(pid);
    return FX_OK;
}

/* A failed case's category, stage and error from its .run/error.txt. */
static fx_code case_error(run_case_result *c, const char *dir, fx_ctx *ctx)
{
    char *path = fx_aprintf(ctx, "%s/.run/error.txt", c->dir);
    char *text = path ? run_read_file(path) : NULL;
    free(path);
    int code = FX_EEXTERN;
    char stage[64] = "";
    const char *msg = "the case's process ended without an error message";
    if (text) {
        char *a = strchr(text, '\n'), *b = a ? strchr(a + 1, '\n') : NULL;
        if (b) {
            *a = *b = 0;
            code = atoi(text);
            snprintf(stage, sizeof stage, "%s", a + 1);
            msg = b + 1;
            b[1 + strcspn(b + 1, "\n")] = 0;
        }
    }
    c->error = strdup(msg);
    const char *base = c->dir + strlen(dir) + 1;
    if (stage[0]) c->log = fx_aprintf(NULL, "%s/logs/%s.log", base, stage);
    free(text);
    return code < 0 ? (fx_code)code : FX_EEXTERN;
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
    /* --set NAME=VALUE: the strings are argv's, split in place */
    run_var *set = calloc((size_t)argc + 2, sizeof *set);
    size_t nset = 0;
    if (!set) return CLI_FAILED;
    optind = 1;
    while ((c = getopt_long(argc, argv, "o:j:" CLI_COMMON_SHORT, opts, NULL)) != -1) {
        switch (c) {
        case 'o': outdir = optarg; break;
        case 'j':
            if (cli_parse_count("run", "--jobs", optarg, &jobs)) goto usage;
            break;
        case 'F': force = 1; break;
        case 'G': gmsh = optarg; break;
        case 'S': {
            char *eq = strchr(optarg, '=');
            if (!eq || eq == optarg) {
                cli_usage_error("run", "--set: expected NAME=VALUE, got '%s'", optarg);
                goto usage;
            }
            *eq = 0;
            set[nset++] = (run_var){optarg, eq + 1};
            break;
        }
        default:
            if (!cli_common_option(c, &co, &help_shown, help)) {
                cli_bad_option("run");
                goto usage;
            }
        }
    }
    if (help_shown) {
        free(set);
        return CLI_OK;
    }
    if (argc - optind != 1) {
        cli_usage_error("run", "expected one PIPELINE.yaml, got %d arguments", argc - optind);
        goto usage;
    }
    /* a reader that goes away (| head) ends nothing: the cases carry on */
    signal(SIGPIPE, SIG_IGN);
    const char *path = argv[optind];
    char *defdir = NULL, *dir = NULL, self[PATH_MAX];
    if (!outdir) {
        const char *base = strrchr(path, '/');
        base = base ? base + 1 : path;
        size_t len = strlen(base);
        if (len > 5 && !strcmp(base + len - 5, ".yaml")) len -= 5;
        if (!(defdir = fx_aprintf(NULL, "%.*s.out", (int)len, base))) {
            free(set);
            return CLI_FAILED;
        }
        outdir = defdir;
    }
    /* the stages are this very executable */
    ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
    if (n <= 0) {
        fprintf(stderr, "flexcms run: cannot find its own executable\n");
        free(set);
        free(defdir);
        return CLI_FAILED;
    }
    self[n] = 0;

    fx_ctx *ctx = fx_ctx_create();
    if (!ctx) {
        free(set);
        free(defdir);
        return CLI_FAILED;
    }
    cli_common_apply(&co, ctx);
    run_plan p;
    int status = CLI_FAILED, have_plan = 0;
    run_case_result *res = NULL;
    char **label = NULL;
    size_t nc = 0;
    if (run_plan_read(path, set, nset, &p, ctx) || mkdirs(outdir, ctx)) goto done;
    have_plan = 1;
    for (size_t i = 0; i < nset; i++)
        if (!strcmp(set[i].name, p.sweep_name)) {            /* one case */
            for (size_t k = 0; k < p.sweep_values.n; k++) free(p.sweep_values.v[k]);
            p.sweep_values.n = 0;
        }
    if (!(dir = realpath(outdir, NULL))) {
        FX_FAIL_IN(ctx, FX_EIO, outdir, 0, "cannot resolve the folder: %s", strerror(errno));
        goto done;
    }
    if (!co.quiet) fprintf(stderr, "results: %s\n", dir);
    remove_stale_tmp(dir);
    if (!p.sweep_values.n) {
        status = one_case(path, set, nset, dir, "", self, gmsh, force, &co);
    } else {
        nc = p.sweep_values.n;
        res = calloc(nc, sizeof *res);
        label = calloc(nc, sizeof *label);
        if (!res || !label) {
            FX_FAIL(ctx, FX_ENOMEM, "sweep folders");
            goto done;
        }
        for (size_t i = 0; i < nc; i++) {
            char *f = case_folder(p.sweep_name, p.sweep_values.v[i]);
            res[i].dir = f ? fx_aprintf(ctx, "%s/%s", dir, f) : NULL;
            label[i] = f ? fx_aprintf(ctx, "[%s] ", f) : NULL;
            free(f);
            if (!res[i].dir || !label[i]) {
                FX_FAIL(ctx, FX_ENOMEM, "sweep folders");
                goto done;
            }
            for (size_t k = 0; k < i; k++)
                if (!strcmp(res[k].dir, res[i].dir)) {
                    FX_FAIL_IN(ctx, FX_EINVAL, path, 0, "sweep: the value '%s' is given twice",
                               p.sweep_values.v[i]);
                    goto done;
                }
            if (!run_path_inside(res[i].dir, dir) || mkdir_inside(res[i].dir, ctx)) {
                if (!fx_ctx_code(ctx))
                    FX_FAIL_IN(ctx, FX_EINVAL, res[i].dir, 0, "outside the results folder");
                goto done;
            }
        }
        fflush(stdout);
        if (sweep(&p, path, set, nset, self, gmsh, force, jobs, &co, res, label, ctx))
            goto done;
        size_t nfail = 0, first = nc;
        fx_code code = FX_OK;
        for (size_t i = 0; i < nc; i++) {
            if (res[i].ok) continue;
            const fx_code cc = case_error(&res[i], dir, ctx);
            if (!nfail++) {
                first = i;
                code = cc;
            }
        }
        if (run_sweep_report(&p, dir, res, nc, ctx)) goto done;
        if (nfail) {
            FX_FAIL(ctx, code, "%zu of %zu sweep cases failed; the first, %s: %s (report: %s/"
                    "report.md)", nfail, nc, res[first].dir + strlen(dir) + 1,
                    res[first].error ? res[first].error : "", outdir);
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
            char *rep = fx_aprintf(ctx, "%s/report.md", dir);
            cli_json_str(&j, "report", rep ? rep : "");
            free(rep);
            cli_json_end(&j);
        } else {
            printf("report: %s/report.md\n", outdir);
        }
    }
done:
    if (status != CLI_OK && fx_ctx_code(ctx)) status = cli_fail("run", ctx);
    if (have_plan) run_plan_free(&p);
    for (size_t i = 0; res && i < nc; i++) {
        free(res[i].dir);
        free(res[i].error);
        free(res[i].log);
        free(label[i]);
    }
    free(res);
    free(label);
    free(dir);
    free(defdir);
    free(set);
    fx_ctx_destroy(&ctx);
    return status;
usage:
    free(set);
    return CLI_USAGE;
}
