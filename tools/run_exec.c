/* flexcms run --stage NAME (docs/run.md, "Ninja"): one stage of a case in
 * the current folder, the line a build file (build.ninja, the Snakefile)
 * holds for it.  Around a sub-command or gmsh it keeps the --json output
 * in .run/NAME.json and the messages in logs/NAME.log (through temporaries,
 * so a failure leaves neither half-written), its time in .run/NAME.time,
 * and a failure with its category and one-line error in .run/NAME.error
 * for the report; the study substitution, the stress recovery and the
 * reports run in it. */
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "cli.h"
#include "flexcms/io.h"
#include "run.h"

/* A folder flexcms run makes inside the results folder: created if
 * missing, and refused when it is anything but a folder (a planted
 * symbolic link would send the outputs elsewhere). */
fx_code run_mkdir_inside(const char *path, fx_ctx *ctx)
{
    struct stat sb;
    if (mkdir(path, 0777) && errno != EEXIST)
        return FX_FAIL_IN(ctx, FX_EIO, path, 0, "cannot create the folder: %s", strerror(errno));
    if (lstat(path, &sb) || !S_ISDIR(sb.st_mode))
        return FX_FAIL_IN(ctx, FX_EIO, path, 0, "is not a folder (a symbolic link?): flexcms "
                          "run writes only into folders it made");
    return FX_OK;
}

/* Writes text to path through a temporary and a rename (a link at path
 * is replaced, never followed). */
fx_code run_write_text(const char *path, const char *text, fx_ctx *ctx)
{
    fx_ofile *of = NULL;
    fx_code rc = fx_ofile_open(&of, path, ctx);
    if (rc) return rc;
    fputs(text, fx_ofile_stream(of));
    return fx_ofile_commit(&of, ctx);
}

/* ---- one stage: flexcms run --stage NAME ------------------------------- */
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

/* A stage's own one-line error, "flexcms CMD: CATEGORY: ...", keeps its
 * category (invalid argument, singular matrix, ...); other programs' are
 * external failures. */
static fx_code category(const char *why)
{
    for (int c = -1; !strncmp(why, "flexcms ", 8) && c >= -16; c--) {
        const char *t = fx_code_str((fx_code)c);
        const char *at = t ? strstr(why, t) : NULL;
        if (at && at - why >= 2 && !strncmp(at - 2, ": ", 2) && at[strlen(t)] == ':')
            return (fx_code)c;
    }
    return FX_EEXTERN;
}

/* A failure for the report: its category, the stage and its one-line
 * error in path (.run/NAME.error, or .run/error.txt for a case whose
 * stages could not be made); best effort: without it the sweep's report
 * says the case gave no message. */
void run_record_failure(const char *path, fx_code code, const char *stage, const char *msg)
{
    char *text = fx_aprintf(NULL, "%d\n%s\n%s\n", (int)code, stage, msg);
    fx_ctx *ctx = fx_ctx_create();
    if (text && ctx && run_write_text(path, text, ctx)) unlink(path);
    fx_ctx_destroy(&ctx);
    free(text);
}

/* Runs the command of stage name in the case folder (the current one): its
 * --json output to .run/NAME.json, its messages to logs/NAME.log, both
 * through temporaries renamed at the end; tmp: the file it writes, renamed
 * to final.  *why: its own error when it fails. */
static fx_code run_command(const char *name, char **argv, int json, const char *tmp,
                           const char *final, char **why, fx_ctx *ctx)
{
    char *json_path = fx_aprintf(ctx, ".run/%s.json", name);
    char *log_path = fx_aprintf(ctx, "logs/%s.log", name);
    char *jt = fx_aprintf(ctx, ".run/%s.json.tmp.%ld.XXXXXX", name, (long)getpid());
    char *lt = fx_aprintf(ctx, "logs/%s.log.tmp.%ld.XXXXXX", name, (long)getpid());
    fx_code rc = FX_OK;
    int fj = -1, fl = -1;
    if (!json_path || !log_path || !jt || !lt) {
        rc = fx_ctx_code(ctx);
        goto done;
    }
    fj = json ? mkstemp(jt) : 0;
    fl = mkstemp(lt);
    if (fj < 0 || fl < 0) {
        rc = FX_FAIL_IN(ctx, FX_EIO, log_path, 0, "cannot create a file: %s", strerror(errno));
        goto done;
    }
    if (json) close(fj);
    close(fl);
    if (tmp) unlink(tmp);
    const int code = spawn(argv, json ? jt : NULL, lt);
    if (rename(lt, log_path)) unlink(lt);
    if (code != 0) {
        char *line = last_line(log_path);
        *why = line ? line : fx_aprintf(NULL, "exit status %d (see logs/%s.log)", code, name);
        rc = FX_FAIL(ctx, *why ? category(*why) : FX_ENOMEM, "stage %s failed", name);
    } else if (json && rename(jt, json_path)) {
        rc = FX_FAIL_IN(ctx, FX_EIO, json_path, 0, "cannot rename: %s", strerror(errno));
    } else if (tmp && rename(tmp, final)) {
        rc = FX_FAIL_IN(ctx, FX_EIO, tmp, 0, "%s wrote no output (see logs/%s.log)", argv[0],
                        name);
    }
done:
    if (json && jt) unlink(jt);
    if (tmp) unlink(tmp);
    free(json_path);
    free(log_path);
    free(jt);
    free(lt);
    return rc;
}

int run_stage_ran(const char *dir, const char *name)
{
    char *sp = fx_aprintf(NULL, "%s/.run/started", dir);
    char *tp = fx_aprintf(NULL, "%s/.run/%s.time", dir, name);
    struct stat s0, sb;
    int r = -1;
    if (sp && tp && !stat(tp, &sb))
        r = stat(sp, &s0) || sb.st_mtim.tv_sec > s0.st_mtim.tv_sec ||
            (sb.st_mtim.tv_sec == s0.st_mtim.tv_sec && sb.st_mtim.tv_nsec >= s0.st_mtim.tv_nsec);
    free(sp);
    free(tp);
    return r;
}

/* The finished stages of the case c for its report: each one's command,
 * its time and JSON output, and whether it ran in this run (its
 * .run/NAME.time is newer than the .run/started of flexcms run). */
static fx_code case_report(run_case *c, fx_ctx *ctx)
{
    const size_t nk = run_stage_kinds() - 1;   /* all but the report */
    run_stage *st = calloc(nk, sizeof *st);
    size_t nst = 0;
    fx_code rc = st ? FX_OK : FX_FAIL(ctx, FX_ENOMEM, "report");
    for (size_t k = 0; k < nk && !rc; k++) {
        run_stage_def d;
        if ((rc = run_stage_build(c, k, &d, ctx)) || !d.name) continue;
        run_stage *s = &st[nst++];
        s->name = d.name;
        char *tp = fx_aprintf(ctx, ".run/%s.time", d.name);
        char *jp = fx_aprintf(ctx, ".run/%s.json", d.name);
        char *t = tp ? run_read_file(tp) : NULL;
        if (!t || sscanf(t, "%lf", &s->wall_s) != 1) s->wall_s = 0;
        s->ran = run_stage_ran(".", d.name) == 1;
        if (!(s->command = run_stage_shell(c, &d, c->dir, 0, NULL)) || !jp)
            rc = FX_FAIL(ctx, FX_ENOMEM, "report");
        else if (d.json && !(s->json = run_json_load(jp)))
            rc = FX_FAIL_IN(ctx, FX_EPARSE, jp, 0, "stage %s: its --json output is not JSON",
                            d.name);
        free(t);
        free(tp);
        free(jp);
        run_stage_def_free(&d);
    }
    if (!rc) rc = run_report(c->p, c->dir, st, nst, ctx);
    for (size_t i = 0; i < nst; i++) {
        if (st[i].json) fy_document_destroy(st[i].json);
        free(st[i].command);
    }
    free(st);
    return rc;
}

/* flexcms run --stage NAME: one stage in the current folder, the case's.
 * cmd (after --): the command of a spawned stage; otherwise the pipeline
 * file (read with set) of an in-process one.  A failure is recorded in
 * .run/NAME.error and printed as one line. */
/* An in-process stage's messages go to its log, as a sub-command's do:
 * ninja would show them on the terminal, -q or not. */
static void log_sink(fx_log_level level, const char *msg, void *user)
{
    static const char *const tag[] = {"error", "warning", "info", "debug"};
    fprintf(user, "flexcms: %s: %s\n", tag[level], msg);
}

int run_stage_main(const char *name, char **cmd, const char *pipeline, const run_var *set,
                      size_t nset, const char *self, const char *gmsh, const cli_common *co)
{
    fx_ctx *ctx = fx_ctx_create();
    if (!ctx) return CLI_FAILED;
    cli_common_apply(co, ctx);
    char *dir = realpath(".", NULL), *why = NULL, *err = fx_aprintf(ctx, ".run/%s.error", name);
    run_plan p;
    int have_plan = 0, json = 0;
    const char *tmp = NULL, *final = NULL;
    fx_code rc = dir && err ? FX_OK : FX_FAIL(ctx, FX_ENOMEM, "stage %s", name);
    if (!rc && !(rc = run_mkdir_inside(".run", ctx))) rc = run_mkdir_inside("logs", ctx);
    if (err) unlink(err);
    fx_ofile *log = NULL;
    if (!rc && !cmd) {
        char *lp = fx_aprintf(ctx, "logs/%s.log", name);
        rc = lp ? fx_ofile_open(&log, lp, ctx) : fx_ctx_code(ctx);
        free(lp);
        if (!rc) fx_ctx_set_log_sink(ctx, log_sink, fx_ofile_stream(log));
    }
    const double t0 = fx_wtime();
    if (!rc && cmd) {
        if (run_stage_kind(name, &json, &tmp, &final) < 0)
            rc = FX_FAIL(ctx, FX_EINVAL, "--stage: no stage '%s'", name);
        else rc = run_command(name, cmd, json, tmp, final, &why, ctx);
    } else if (!rc && !(rc = run_plan_read(pipeline, set, nset, &p, ctx))) {
        have_plan = 1;
        run_case c = {.p = &p, .pipeline = pipeline, .set = set, .nset = nset, .dir = dir,
                      .self = self, .gmsh = gmsh, .label = ""};
        char *mesh = run_case_model(&p, dir, ctx);
        c.model = mesh;
        if (!mesh) rc = fx_ctx_code(ctx);
        else if (!strcmp(name, "study")) rc = run_study_write(&c, ctx);
        else if (!strcmp(name, "stress")) {
            struct fy_document *doc = NULL;
            if (!(rc = run_case_facts(&c, ctx)))
                rc = run_stress(&p, dir, p.stress && p.qs_param[0], c.gauge_elem,
                                (const double(*)[3])c.gauge_xyz, &doc, ctx);
            if (doc) fy_document_destroy(doc);
        } else if (!strcmp(name, "report")) {
            rc = case_report(&c, ctx);
        } else if (!strcmp(name, "sweep-report")) {
            const size_t nc = p.sweep_values.n;
            run_case_result *res = calloc(nc, sizeof *res);
            size_t nfail, first;
            fx_code code;
            rc = res ? run_sweep_results(&p, dir, res, &nfail, &first, &code, ctx)
                     : FX_FAIL(ctx, FX_ENOMEM, "sweep");
            if (!rc) rc = run_sweep_report(&p, dir, res, nc, ctx);
            for (size_t i = 0; res && i < nc; i++) {
                free(res[i].dir);
                free(res[i].error);
                free(res[i].log);
            }
            free(res);
        } else {
            rc = FX_FAIL(ctx, FX_EINVAL, "--stage: '%s' is not an in-process stage (study, "
                         "stress, report, sweep-report); give its command after --", name);
        }
        run_case_free(&c);
        free(mesh);
    }
    int status = CLI_OK;
    if (log) {                          /* the log ends with the error, as a command's */
        char *text = rc ? fx_status_text(fx_ctx_status(ctx)) : NULL;
        if (rc) fprintf(fx_ofile_stream(log), "flexcms run: stage %s failed: %s\n", name,
                        text ? text : "out of memory");
        free(text);
        fx_ctx_set_log_sink(ctx, NULL, NULL);
        const fx_code lc = fx_ofile_commit(&log, ctx);
        if (!rc) rc = lc;
    }
    if (rc) {
        char *text = why ? NULL : fx_status_text(fx_ctx_status(ctx));
        const char *msg = why ? why : text ? text : "out of memory";
        char *line = fx_aprintf(NULL, "stage %s failed: %s", name, msg);
        if (err && line) run_record_failure(err, fx_ctx_code(ctx), name, line);
        fprintf(stderr, "flexcms run: %s\n", line ? line : msg);
        free(line);
        free(text);
        status = CLI_FAILED;
    } else {
        char ts[32], *tp = fx_aprintf(ctx, ".run/%s.time", name);
        snprintf(ts, sizeof ts, "%.6f\n", fx_wtime() - t0);
        if (!tp || run_write_text(tp, ts, ctx)) status = cli_fail("run", ctx);
        free(tp);
    }
    if (have_plan) run_plan_free(&p);
    free(why);
    free(err);
    free(dir);
    fx_ctx_destroy(&ctx);
    return status;
}

/* ---- the run: the build file, ninja, the results ----------------------- */
/* A folder name from a parameter's name and value: NAME=VALUE with every
 * byte but letters, digits and - _ + , . percent-encoded (%2F for '/'),
 * a leading dot too, so a value can name neither a path nor a hidden
 * folder and two values never share a folder; names past 200 bytes end
 * in '~' and a hash of the whole. */
char *run_case_folder(const char *name, const char *value)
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

/* A failed case's category, stage and error: its .run/error.txt (its
 * stages could not be made), else the first failed stage's .run/NAME.error
 * in the order the stages run. */
fx_code run_case_error(run_case_result *c, const char *root)
{
    char *text = NULL;
    for (size_t k = 0; k <= run_stage_kinds() && !text; k++) {
        char *path = k ? fx_aprintf(NULL, "%s/.run/%s.error", c->dir, run_stage_kind_name(k - 1))
                       : fx_aprintf(NULL, "%s/.run/error.txt", c->dir);
        text = path ? run_read_file(path) : NULL;
        free(path);
    }
    int code = FX_EEXTERN;
    char stage[64] = "";
    const char *msg = "the case did not finish (a stage it needs did not run)";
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
    const char *base = run_rel(c->dir, root);
    if (stage[0]) c->log = fx_aprintf(NULL, "%s%slogs/%s.log", base == c->dir ? "" : base,
                                      base == c->dir ? "" : "/", stage);
    free(text);
    return code < 0 ? (fx_code)code : FX_EEXTERN;
}

/* The cases of a sweep in root: a case is done when its report is there
 * (flexcms run removes it first); the others' errors. */
fx_code run_sweep_results(const run_plan *p, const char *root, run_case_result *res,
                             size_t *nfail, size_t *first, fx_code *code, fx_ctx *ctx)
{
    const size_t nc = p->sweep_values.n;
    *nfail = 0;
    *first = nc;
    *code = FX_OK;
    for (size_t i = 0; i < nc; i++) {
        char *f = run_case_folder(p->sweep_name, p->sweep_values.v[i]);
        res[i].dir = f ? fx_aprintf(ctx, "%s/%s", root, f) : NULL;
        free(f);
        char *rep = res[i].dir ? fx_aprintf(ctx, "%s/report.md", res[i].dir) : NULL;
        if (!rep) return FX_FAIL(ctx, FX_ENOMEM, "sweep folders");
        struct stat sb;
        res[i].ok = stat(rep, &sb) == 0;
        free(rep);
        if (res[i].ok) continue;
        const fx_code cc = run_case_error(&res[i], root);
        if (!(*nfail)++) {
            *first = i;
            *code = cc;
        }
    }
    return FX_OK;
}
