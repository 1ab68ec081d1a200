/* flexcms stability: Floquet multipliers of a mechanism's periodic steady
 * state against the crank speed (dyn_stability_sweep, docs/frf.md). */
#include <cblas.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "commands.h"
#include "flexcms/dyn.h"
#include "flexcms/io.h"
#include "flexcms/plot.h"

static const char help[] =
    "Usage: flexcms stability [OPTIONS] STUDY.yaml\n"
    "\n"
    "Stability of a mechanism driven at constant speed (one joint with 'rpm: N'\n"
    "or a motion 'A + W*t'; docs/study-file.md): at each speed, the periodic\n"
    "steady state of the elastic coordinates by shooting (Newton on\n"
    "x(T) - x(0) = 0 with the integrator's period map) and the Floquet\n"
    "multipliers of the variational equations about it (the monodromy matrix's\n"
    "eigenvalues).  A speed whose largest |multiplier| exceeds 1 is unstable\n"
    "(parametric resonance); the unstable speed bands are listed, each with the\n"
    "body mode its largest multiplier's eigenvector is mostly made of.  The\n"
    "multipliers are those of the integrator's discrete motion: resolve the\n"
    "modes that matter with 20 steps or more per their period (docs/frf.md).\n"
    "\n"
    "Options:\n"
    "      --sweep rpm=A:B:N  N crank speeds from A to B rpm, evenly spaced, N >= 2\n"
    "                      (default: the study's own speed)\n"
    "      --steps N       integrator steps per period (default: the study's step)\n"
    "      --rho-inf R     generalized-alpha's rho_inf (default: the study's; 1: no\n"
    "                      algorithmic damping of the multipliers)\n"
    "      --tol R         Newton residual |x(T) - x(0)| / |x(0)| (default 1e-8)\n"
    "      --csv FILE      one row per speed: rpm, largest |multiplier|, stable,\n"
    "                      the body and mode of its eigenvector\n"
    "      --svg FILE      the stability chart: largest |multiplier| against rpm\n" CLI_COMMON_HELP;

/* "rpm=A:B:N" with 0 < A < B and 2 <= N <= 100000: 1, else 0. */
static int parse_sweep(const char *arg, double *lo, double *hi, long *n)
{
    const char *c = strrchr(arg, ':');
    if (strncmp(arg, "rpm=", 4) || !c || !fx_parse_long(c + 1, n) || *n < 2 || *n > 100000)
        return 0;
    char *range = strndup(arg + 4, (size_t)(c - arg - 4));
    const int ok = range && cli_parse_range(range, lo, hi) && *lo > 0;
    free(range);
    return ok;
}

/* Elastic coordinate i (body order) as its body and 0-based mode. */
static size_t body_mode(const dyn_model *m, size_t i, size_t *mode)
{
    size_t b = 1;
    while (b + 1 < dyn_model_nbodies(m) && i >= dyn_body_nelastic(m, b))
        i -= dyn_body_nelastic(m, b++);
    *mode = i;
    return b;
}

static fx_code write_csv(const char *path, const dyn_model *m, const dyn_stability *s,
                         const double *rpm, fx_ctx *ctx)
{
    fx_ofile *f = NULL;
    fx_code rc = fx_ofile_open(&f, path, ctx);
    if (rc) return rc;
    FILE *fp = fx_ofile_stream(f);
    fprintf(fp, "rpm,period_s,steps,newton_iterations,residual,max_abs_multiplier,stable,"
            "body,mode\n");
    for (size_t k = 0; k < s->npoints; k++) {
        size_t mode;
        const size_t b = body_mode(m, s->coord[k], &mode);
        fprintf(fp, "%.10g,%.10g,%zu,%d,%.4g,%.12g,%d", rpm[k], 2 * M_PI / fabs(s->speed[k]),
                s->steps[k], s->iters[k], s->residual[k], s->rho[k],
                !(s->rho[k] > 1 + DYN_STABILITY_MARGIN));
        fx_csv_field(fp, 1, dyn_body_name(m, b), "");
        fprintf(fp, ",%zu\n", mode + 1);
    }
    return fx_ofile_commit(&f, ctx);
}

static fx_code write_svg(const char *path, const char *title, const dyn_stability *s,
                         const double *rpm, fx_ctx *ctx)
{
    const size_t n = s->npoints;
    double *one = fx_malloc(ctx, n, sizeof *one);
    if (!one) return fx_ctx_code(ctx);
    for (size_t k = 0; k < n; k++) one[k] = 1.0;
    const fx_plot_series ser[2] = {{"largest |multiplier|", s->rho}, {"stability limit", one}};
    const fx_plot p = {.title = title, .xlabel = "crank speed [rpm]",
                       .ylabel = "largest |Floquet multiplier|", .x = rpm, .n = n,
                       .series = ser, .nseries = 2};
    fx_code rc = fx_plot_svg(path, &p, NULL, ctx);
    free(one);
    return rc;
}

int cmd_stability(int argc, char **argv)
{
    enum { O_SWEEP = 256, O_STEPS, O_RHO, O_TOL, O_CSV, O_SVG };
    static const struct option opts[] = {{"sweep", required_argument, NULL, O_SWEEP},
                                         {"steps", required_argument, NULL, O_STEPS},
                                         {"rho-inf", required_argument, NULL, O_RHO},
                                         {"tol", required_argument, NULL, O_TOL},
                                         {"csv", required_argument, NULL, O_CSV},
                                         {"svg", required_argument, NULL, O_SVG},
                                         CLI_COMMON_OPTIONS,
                                         {NULL, 0, NULL, 0}};
    cli_common co = {0};
    int help_shown = 0, c, ranged = 0;
    double lo = 0, hi = 0, rho_inf = -1, tol = 0;
    long points = 0, steps = 0;
    const char *csv = NULL, *svg = NULL;
    optind = 1;
    while ((c = getopt_long(argc, argv, CLI_COMMON_SHORT, opts, NULL)) != -1) {
        if (c == O_SWEEP) {
            if (!parse_sweep(optarg, &lo, &hi, &points))
                return cli_usage_error("stability", "--sweep: expected rpm=A:B:N (crank speeds "
                                       "0 < A < B in rpm, 2 <= N <= 100000), got '%s'", optarg);
            ranged = 1;
        } else if (c == O_STEPS) {
            if (cli_parse_count("stability", "--steps", optarg, &steps)) return CLI_USAGE;
        } else if (c == O_RHO) {
            if (cli_parse_real("stability", "--rho-inf", optarg, &rho_inf)) return CLI_USAGE;
            if (rho_inf > 1)
                return cli_usage_error("stability", "--rho-inf: expected 0 to 1, got '%s'",
                                       optarg);
        } else if (c == O_TOL) {
            if (cli_parse_real("stability", "--tol", optarg, &tol)) return CLI_USAGE;
            if (!(tol > 0))
                return cli_usage_error("stability", "--tol: expected a number > 0, got '%s'",
                                       optarg);
        } else if (c == O_CSV) {
            csv = optarg;
        } else if (c == O_SVG) {
            svg = optarg;
        } else if (!cli_common_option(c, &co, &help_shown, help)) {
            return cli_bad_option("stability");
        }
    }
    if (help_shown) return CLI_OK;
    if (argc - optind != 1)
        return cli_usage_error("stability", "expected one STUDY.yaml, got %d arguments",
                               argc - optind);
    const char *path = argv[optind];
    fx_ctx *ctx = fx_ctx_create();
    if (!ctx) {
        fprintf(stderr, "flexcms stability: out of memory\n");
        return CLI_FAILED;
    }
    cli_common_apply(&co, ctx);
    if (!getenv("OPENBLAS_NUM_THREADS")) openblas_set_num_threads(1);
    int status = CLI_FAILED;
    dyn_study *st = NULL;
    dyn_stability *sw = NULL;
    double *speeds = NULL, *rpm = NULL;
    char *title = NULL;
    if (dyn_study_read(path, &st, ctx)) goto done;
    dyn_model *m = dyn_study_model(st);
    dyn_opts o = *dyn_study_opts(st);
    if (rho_inf >= 0) o.rho_inf = rho_inf;
    size_t joint;
    double w0;
    if (dyn_shoot_driver(m, &joint, &w0, ctx)) goto done;
    const size_t np = ranged ? (size_t)points : 1;
    speeds = fx_malloc(ctx, np, sizeof *speeds);
    rpm = fx_malloc(ctx, np, sizeof *rpm);
    if (!speeds || !rpm) goto done;
    /* the drive's sense is kept: a negative speed turns the other way */
    for (size_t k = 0; k < np; k++) {
        rpm[k] = ranged ? lo + (hi - lo) * (double)k / (double)(np - 1) : fabs(w0) * 30 / M_PI;
        speeds[k] = copysign(rpm[k] * M_PI / 30, w0);
    }
    dyn_shoot_opts so;
    dyn_shoot_opts_default(&so);
    so.steps = (size_t)steps;
    if (tol > 0) so.tol = tol;
    const double t0 = fx_wtime();
    if (dyn_stability_sweep(m, &o, speeds, np, &so, &sw, ctx)) goto done;
    fx_timing_add(ctx, "stability", fx_wtime() - t0);
    if (!(title = fx_aprintf(ctx, "stability: %s", dyn_study_title(st)))) goto done;
    if (csv && write_csv(csv, m, sw, rpm, ctx)) goto done;
    if (svg && write_svg(svg, title, sw, rpm, ctx)) goto done;
    const char *jname = dyn_joint_name(m, sw->joint);
    if (co.json) {
        cli_json j;
        cli_json_begin(&j, stdout);
        cli_json_str(&j, "study", path);
        cli_json_str(&j, "title", dyn_study_title(st));
        cli_json_str(&j, "joint", jname);
        cli_json_int(&j, "states", (long long)sw->n);
        cli_json_num(&j, "rho_inf", o.rho_inf);
        cli_json_array(&j, "speeds");
        for (size_t k = 0; k < sw->npoints; k++) {
            cli_json_object(&j, NULL);
            cli_json_num(&j, "rpm", rpm[k]);
            cli_json_num(&j, "period_s", 2 * M_PI / fabs(sw->speed[k]));
            cli_json_int(&j, "steps", (long long)sw->steps[k]);
            cli_json_int(&j, "newton_iterations", sw->iters[k]);
            cli_json_num(&j, "residual", sw->residual[k]);
            cli_json_num(&j, "max_abs_multiplier", sw->rho[k]);
            const double *re = sw->mre + sw->n * k, *im = sw->mim + sw->n * k;
            size_t big = 0;
            for (size_t i = 1; i < sw->n; i++)
                if (hypot(re[i], im[i]) > hypot(re[big], im[big])) big = i;
            cli_json_nums(&j, "largest_multiplier", (const double[]){re[big], im[big]}, 2);
            size_t mode;
            const size_t b = body_mode(m, sw->coord[k], &mode);
            cli_json_object(&j, "largest_mode");
            cli_json_str(&j, "body", dyn_body_name(m, b));
            cli_json_int(&j, "mode", (long long)mode + 1);
            cli_json_num(&j, "hz", dyn_body_freq_hz(m, b, mode));
            cli_json_object_end(&j);
            cli_json_bool(&j, "stable", !(sw->rho[k] > 1 + DYN_STABILITY_MARGIN));
            cli_json_nums(&j, "multipliers_re", sw->mre + sw->n * k, sw->n);
            cli_json_nums(&j, "multipliers_im", sw->mim + sw->n * k, sw->n);
            cli_json_object_end(&j);
        }
        cli_json_array_end(&j);
        cli_json_array(&j, "unstable_rpm");
        for (size_t b = 0; b < sw->nbands; b++) {
            const double band[2] = {rpm[sw->band[2 * b]], rpm[sw->band[2 * b + 1]]};
            cli_json_nums(&j, NULL, band, 2);
        }
        cli_json_array_end(&j);
        cli_json_timings(&j, ctx);
        cli_json_end(&j);
    } else if (!co.quiet) {
        printf("%s: %s\n", path, dyn_study_title(st));
        printf("  drive %s, %zu elastic states, rho_inf %g\n", jname, sw->n, o.rho_inf);
        printf("    %12s %10s %7s %6s %10s %14s\n", "rpm", "period s", "steps", "Newton",
               "residual", "max |mu|");
        for (size_t k = 0; k < sw->npoints; k++)
            printf("    %12.6g %10.4g %7zu %6d %10.2e %14.8f%s\n", rpm[k],
                   2 * M_PI / fabs(sw->speed[k]), sw->steps[k], sw->iters[k], sw->residual[k],
                   sw->rho[k], sw->rho[k] > 1 + DYN_STABILITY_MARGIN ? "  unstable" : "");
        if (!sw->nbands) printf("  stable at every speed\n");
        for (size_t b = 0; b < sw->nbands; b++) {
            size_t k = sw->band[2 * b], mode;
            for (size_t i = k; i <= sw->band[2 * b + 1]; i++)
                if (sw->rho[i] > sw->rho[k]) k = i;
            const size_t body = body_mode(m, sw->coord[k], &mode);
            printf("  unstable from %.6g to %.6g rpm: largest |mu| %.6g at %.6g rpm, in %s mode "
                   "%zu (%.6g Hz)\n", rpm[sw->band[2 * b]], rpm[sw->band[2 * b + 1]],
                   sw->rho[k], rpm[k], dyn_body_name(m, body), mode + 1,
                   dyn_body_freq_hz(m, body, mode));
        }
        cli_print_timings(&co, ctx);
    }
    status = CLI_OK;
done:
    if (status != CLI_OK) status = cli_fail("stability", ctx);
    free(title);
    free(speeds);
    free(rpm);
    dyn_stability_destroy(&sw);
    dyn_study_destroy(&st);
    fx_ctx_destroy(&ctx);
    return status;
}
