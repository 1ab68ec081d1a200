/* flexcms run: a pipeline from geometry to reduced bodies to mechanism
 * results (docs/run.md).  The stages of every case come from the stage
 * table (run_stage.c) and go to a Ninja build file in the results folder
 * (run_ninja.c; a Snakefile with --emit snakemake, run_snake.c); Ninja
 * decides what runs, how many at a time, and carries on past a failed
 * case.  Each stage is `flexcms run --stage NAME`: around a sub-command
 * or gmsh it keeps the --json output and the log, and records a failure
 * with its error for the report; the study substitution, the stress
 * recovery and the reports run in it.  Here: the options, the cases
 * (run_case.c) made, written and run, and where the report is. */
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"
#include "cli_model.h"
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
    "(SVG), ParaView files and report.md.  The stages of every case go to\n"
    "build.ninja in the results folder and ninja runs them: a stage whose\n"
    "inputs and command have not changed since the last run is skipped; a\n"
    "stage that fails stops what depends on it, with its error, and nothing\n"
    "else.  With a 'sweep' in the file, each value of the parameter is a case in\n"
    "its own sub-folder.  Stage lines go to stderr; stdout has where the report\n"
    "is (with --json, one JSON object).\n"
    "\n"
    "Options:\n"
    "  -o, --output DIR   results folder (default: ./NAME.out in the current\n"
    "                     folder, NAME the pipeline file's name without .yaml)\n"
    "  -j, --jobs N       stages run at the same time (ninja -j; default 1)\n"
    "      --set NAME=VALUE  override a parameter of the pipeline (repeatable); setting\n"
    "                     the swept parameter runs that one case\n"
    "      --force        run every stage, even if up to date\n"
    "      --emit ENGINE  only write the build file: ninja (build.ninja, run it\n"
    "                     with ninja -C DIR) or snakemake (Snakefile and\n"
    "                     config.yaml, run with snakemake -s DIR/Snakefile)\n"
    "      --gmsh PROG    the gmsh program (default: gmsh on PATH)\n"
    "      --package NAME=DIR  a URDF's package://NAME/ paths are in DIR: given to\n"
    "                     the link and simulate stages (repeatable)\n"
    "      --stage NAME   (in a build file) run one stage in the current folder:\n"
    "                     NAME -- COMMAND..., or NAME PIPELINE.yaml for study,\n"
    "                     stress, report and sweep-report\n" CLI_COMMON_HELP;

int cmd_run(int argc, char **argv)
{
    static const struct option opts[] = {{"output", required_argument, NULL, 'o'},
                                         {"jobs", required_argument, NULL, 'j'},
                                         {"force", no_argument, NULL, 'F'},
                                         {"gmsh", required_argument, NULL, 'G'},
                                         {"set", required_argument, NULL, 'S'},
                                         {"emit", required_argument, NULL, 'E'},
                                         {"stage", required_argument, NULL, 'T'},
                                         CLI_OPT_PACKAGE, CLI_COMMON_OPTIONS,
                                         {NULL, 0, NULL, 0}};
    cli_common co = {0};
    int help_shown = 0, c, force = 0;
    long jobs = 1;
    const char *outdir = NULL, *gmsh = "gmsh", *emit = NULL, *stage = NULL, **pkg = NULL;
    size_t npkg = 0;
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
        case 'E':
            if (strcmp(optarg, "ninja") && strcmp(optarg, "snakemake")) {
                cli_usage_error("run", "--emit: expected ninja or snakemake, got '%s'", optarg);
                goto usage;
            }
            emit = optarg;
            break;
        case 'T': stage = optarg; break;
        case CLI_O_PACKAGE:
            if (!cli_package("run", optarg, &pkg, &npkg)) goto usage;
            break;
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
        free(pkg);
        return CLI_OK;
    }
    const int wrap = stage && optind > 1 && !strcmp(argv[optind - 1], "--");
    if (wrap ? argc == optind : argc - optind != 1) {
        if (wrap) cli_usage_error("run", "--stage %s --: expected a command", stage);
        else cli_usage_error("run", "expected one PIPELINE.yaml, got %d arguments", argc - optind);
        goto usage;
    }
    /* a reader that goes away (| head) ends nothing: the cases carry on */
    signal(SIGPIPE, SIG_IGN);
    /* the stages are this very executable */
    char self[PATH_MAX];
    ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
    if (n <= 0) {
        fprintf(stderr, "flexcms run: cannot find its own executable\n");
        free(set);
        free(pkg);
        return CLI_FAILED;
    }
    self[n] = 0;
    if (stage) {
        const int st = run_stage_main(stage, wrap ? argv + optind : NULL, argv[optind], set, nset,
                                  self, gmsh, &co);
        free(set);
        free(pkg);
        return st;
    }
    const char *path = argv[optind];
    char *defdir = NULL;
    if (!outdir) {
        const char *base = strrchr(path, '/');
        base = base ? base + 1 : path;
        size_t len = strlen(base);
        if (len > 5 && !strcmp(base + len - 5, ".yaml")) len -= 5;
        if (!(defdir = fx_aprintf(NULL, "%.*s.out", (int)len, base))) {
            free(set);
            free(pkg);
            return CLI_FAILED;
        }
        outdir = defdir;
    }
    fx_ctx *ctx = fx_ctx_create();
    if (!ctx) {
        free(set);
        free(pkg);
        free(defdir);
        return CLI_FAILED;
    }
    cli_common_apply(&co, ctx);
    int status = CLI_FAILED;
    run_cases r;
    if (run_cases_make(&r, path, outdir, set, nset, self, gmsh, pkg, npkg, co.quiet, ctx) ||
        run_cases_write(&r, emit && !strcmp(emit, "snakemake"), ctx))
        goto done;
    if (!emit && run_cases_run(&r, jobs, force, co.quiet, outdir, ctx)) goto done;
    status = CLI_OK;
    if (co.json) {
        cli_json j;
        cli_json_begin(&j, stdout);
        cli_json_str(&j, "pipeline", path);
        cli_json_str(&j, "results", r.dir);
        if (emit) {
            cli_json_str(&j, "engine", emit);
        } else {
            char *rep = fx_aprintf(ctx, "%s/report.md", r.dir);
            cli_json_str(&j, "report", rep ? rep : "");
            free(rep);
        }
        cli_json_end(&j);
    } else if (emit) {                  /* the build file is the result: said even with -q */
        printf("%s: %s/%s\n", emit, outdir, strcmp(emit, "ninja") ? "Snakefile" : "build.ninja");
    } else if (!emit && !co.quiet) {
        printf("report: %s/report.md\n", outdir);
    }
done:
    if (status != CLI_OK && fx_ctx_code(ctx)) status = cli_fail("run", ctx);
    run_cases_free(&r);
    free(defdir);
    free(set);
    free(pkg);
    fx_ctx_destroy(&ctx);
    return status;
usage:
    free(set);
    free(pkg);
    return CLI_USAGE;
}
