/* flexcms simulate: run a mechanism study (docs/study-file.md) and write its
 * time histories, summary, plot and animation. */
#include <cblas.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "cli_model.h"
#include "commands.h"
#include "flexcms/dyn.h"

static const char help[] =
    "Usage: flexcms simulate [OPTIONS] STUDY.yaml\n"
    "\n"
    "Integrates the planar or spatial (dim: 3, DH arms) mechanism of a study file\n"
    "(rigid and flexible bodies, joints, drivers, gravity, forces, springs;\n"
    "docs/study-file.md) and writes to\n"
    "the output folder: history.csv (time histories, a header with channel names\n"
    "and units), plot.svg (the study's plot channels) and, if the study asks for\n"
    "it, animation.pvd with frames/*.vtu for ParaView.  Prints the peak and RMS\n"
    "of every channel over the study's summary window.\n"
    "\n"
    "Options:\n"
    "  -o, --output DIR   output folder (default: STUDY without .yaml, + '.out')\n"
    "      --t-end T      override the analysis end time (s)\n"
    "      --step H       override the (initial) time step (s)\n"
    "      --max-steps N  allow t_end / step up to N (default 1e7)\n"
    "      --channel SPEC  one more output channel, as in the study's\n"
    "                     outputs.channels (repeatable), e.g. 'gauges BODY'\n"
    "      --snapshots N  the mechanism at N instants evenly over the summary\n"
    "                     window: snapshots.pvd, snapshots/snap_K.vtu (what\n"
    "                     flexcms run draws in its report)\n"
    CLI_PACKAGE_HELP CLI_COMMON_HELP;

int cmd_simulate(int argc, char **argv)
{
    static const struct option opts[] = {{"output", required_argument, NULL, 'o'},
                                         {"t-end", required_argument, NULL, 'T'},
                                         {"step", required_argument, NULL, 'H'},
                                         {"max-steps", required_argument, NULL, 'S'},
                                         {"channel", required_argument, NULL, 'C'},
                                         {"snapshots", required_argument, NULL, 'N'},
                                         CLI_OPT_PACKAGE, CLI_COMMON_OPTIONS,
                                         {NULL, 0, NULL, 0}};
    cli_common co = {0};
    int help_shown = 0, c;
    const char *outdir = NULL;
    char **chan = calloc((size_t)argc + 1, sizeof *chan);   /* at most one per argument */
    size_t nchan = 0, npkg = 0;
    const char **pkg = NULL;
    double t_end = 0, step = 0, max_steps = 0;
    long nsnap = 0;
    if (!chan) return cli_usage_error("simulate", "out of memory");
    optind = 1;
    int usage = CLI_OK;
    while (!usage && (c = getopt_long(argc, argv, "o:" CLI_COMMON_SHORT, opts, NULL)) != -1) {
        if (c == 'o') outdir = optarg;
        else if (c == 'C') chan[nchan++] = optarg;
        else if (c == CLI_O_PACKAGE)
            usage = cli_package("simulate", optarg, &pkg, &npkg) ? CLI_OK : CLI_USAGE;
        else if (c == 'T') usage = cli_parse_real("simulate", "--t-end", optarg, &t_end);
        else if (c == 'H') usage = cli_parse_real("simulate", "--step", optarg, &step);
        else if (c == 'S') usage = cli_parse_real("simulate", "--max-steps", optarg, &max_steps);
        else if (c == 'N') usage = cli_parse_count("simulate", "--snapshots", optarg, &nsnap);
        else if (!cli_common_option(c, &co, &help_shown, help))
            usage = cli_bad_option("simulate");
    }
    if (!usage && !help_shown && argc - optind != 1)
        usage = cli_usage_error("simulate", "expected one STUDY.yaml, got %d arguments",
                                argc - optind);
    fx_ctx *ctx = usage || help_shown ? NULL : fx_ctx_create();
    if (!ctx) {
        if (!usage && !help_shown) fprintf(stderr, "flexcms simulate: out of memory\n");
        free(chan);
        free(pkg);
        return usage ? usage : help_shown ? CLI_OK : CLI_FAILED;
    }
    const char *path = argv[optind];
    char *defdir = NULL;
    if (!outdir) {   /* STUDY without .yaml, + '.out' */
        size_t len = strlen(path);
        if (len > 5 && !strcmp(path + len - 5, ".yaml")) len -= 5;
        outdir = defdir = fx_aprintf(ctx, "%.*s.out", (int)len, path);
    }
    cli_common_apply(&co, ctx);
    /* The systems are small and dense: OpenBLAS threads only cost (a 47 x 47
     * four-bar ran 10x slower with two threads on a loaded machine).  An
     * explicit OPENBLAS_NUM_THREADS is respected. */
    if (!getenv("OPENBLAS_NUM_THREADS")) openblas_set_num_threads(1);
    int status = CLI_FAILED;
    dyn_study *st = NULL;
    dyn_run_info info;
    double t0 = fx_wtime();
    if (!outdir || dyn_study_read_pkg(path, npkg, pkg, &st, ctx)) goto done;
    for (size_t k = 0; k < nchan; k++)
        if (dyn_study_add_channel(st, chan[k], ctx)) goto done;
    fx_timing_add(ctx, "read", fx_wtime() - t0);
    if (t_end > 0) dyn_study_set_t_end(st, t_end);
    dyn_opts *o = dyn_study_opts(st);
    if (step > 0) o->h = step;
    if (max_steps > 0) dyn_study_set_max_steps(st, max_steps);
    dyn_study_set_snapshots(st, (size_t)nsnap);
    if (dyn_study_run(st, outdir, &info, ctx)) goto done;
    const double sps = info.wall_s > 0 ? (double)info.stats.steps / info.wall_s : 0.0;
    if (co.json) {
        cli_json j;
        cli_json_begin(&j, stdout);
        cli_json_str(&j, "study", path);
        cli_json_str(&j, "title", dyn_study_title(st));
        cli_json_num(&j, "t_end", dyn_study_t_end(st));
        cli_json_int(&j, "steps", (long long)info.stats.steps);
        cli_json_int(&j, "rejected_steps", (long long)info.stats.rejected);
        cli_json_int(&j, "newton_iterations", (long long)info.stats.newton_iters);
        cli_json_int(&j, "factorizations", (long long)info.stats.factorizations);
        cli_json_num(&j, "integration_wall_s", info.wall_s);
        cli_json_num(&j, "steps_per_s", sps);
        const double w[2] = {info.win0, info.win1};
        cli_json_nums(&j, "window", w, 2);
        cli_json_array(&j, "channels");
        for (size_t i = 0; i < info.nchannels; i++) cli_json_summary(&j, &info.ch[i]);
        cli_json_array_end(&j);
        cli_json_object(&j, "files");
        cli_json_str(&j, "history", info.csv);
        cli_json_str(&j, "plot", info.svg);
        if (info.pvd) cli_json_str(&j, "animation", info.pvd);
        if (info.snapshots) cli_json_str(&j, "snapshots", info.snapshots);
        cli_json_object_end(&j);
        cli_json_timings(&j, ctx);
        cli_json_end(&j);
    } else if (!co.quiet) {
        printf("%s: %s\n", path, dyn_study_title(st));
        printf("  %zu steps (%zu rejected), %zu Newton iterations, %.3f s wall "
               "(%.0f steps/s)\n", info.stats.steps, info.stats.rejected,
               info.stats.newton_iters, info.wall_s, sps);
        printf("  summary over t = %g .. %g s:\n", info.win0, info.win1);
        printf("    %-28s %-6s %12s %12s %12s\n", "channel", "unit", "peak", "rms", "mean");
        for (size_t i = 0; i < info.nchannels; i++)
            printf("    %-28s %-6s %12.5g %12.5g %12.5g\n", info.ch[i].name, info.ch[i].unit,
                   info.ch[i].peak, info.ch[i].rms, info.ch[i].mean);
        printf("  wrote %s, %s", info.csv, info.svg);
        if (info.pvd) printf(", %s (%zu frames)", info.pvd, info.nframes);
        if (info.snapshots) printf(", %s (%zu instants)", info.snapshots, info.nsnapshots);
        printf("\n");
        cli_print_timings(&co, ctx);
    }
    status = CLI_OK;
done:
    if (status != CLI_OK) status = cli_fail("simulate", ctx);
    dyn_study_destroy(&st);
    fx_ctx_destroy(&ctx);
    free(defdir);
    free(chan);
    free(pkg);
    return status;
}
