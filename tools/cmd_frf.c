/* flexcms frf: frequency response functions of a reduced body, a mesh or
 * a mechanism study (docs/frf.md): the options here, the responses in
 * src/reduce (red_frf_at.c, red_frf.c: a body or a mesh; red_frf_out.c:
 * tables and plots) and src/dyn (dyn_frf.c: a study). */
#include <cblas.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "cli_model.h"
#include "commands.h"
#include "frf_print.h"
#include "flexcms/dyn.h"
#include "flexcms/io.h"
#include "flexcms/reduce.h"

static const char help[] =
    "Usage: flexcms frf [OPTIONS] --input IN --output OUT --band F1:F2 MODEL|BODY.h5|STUDY.yaml\n"
    "\n"
    "Frequency response from a harmonic unit force (or moment) at one DOF to\n"
    "one or more output DOFs: receptance (displacement per force), mobility\n"
    "(velocity) or accelerance (acceleration), magnitude and phase, as a\n"
    "hammer test measures them.\n"
    "\n"
    "BODY.h5 (a reduced-body file, name ending .h5 or .hdf5): modal\n"
    "superposition of all modes of the reduced model, which is free unless\n"
    "--fix clamps interface nodes; its DOFs are the interface DOFs and the\n"
    "recovery rows (flexcms reduce --recover).  It is accurate well below the\n"
    "reduction's cut-off (the highest fixed-interface mode; a band above 1/1.5\n"
    "of it is warned about).\n"
    "\n"
    "MODEL (a mesh or matrices, as for flexcms modes): modal superposition of\n"
    "its lowest modes (every mode below twice F2, or --modes N) with the\n"
    "residual flexibility of the modes left out when K is nonsingular; with\n"
    "--direct also the direct solve (K - w^2 M + i w C) x = f at every\n"
    "frequency (UMFPACK, complex), the reference.\n"
    "\n"
    "STUDY.yaml (a mechanism study): the mechanism linearised at its assembly\n"
    "as flexcms linearize does (drives locked, its own damping), through its\n"
    "state-space model (linearize --ss): H = C (i w I - A)^-1 B.  --input is a\n"
    "free joint (its torque or force) or BODY.POINT.fx|fy|fz (a point force);\n"
    "--output a joint (its coordinate), BODY.POINT.x|y|z or BODY.GAUGE.strain.\n"
    "\n"
    CLI_MODEL_HELP
    "\n"
    "Options:\n"
    "      --input NODE:DOF   where the force acts (UX UY UZ RX RY RZ or 1..6);\n"
    "                         a mesh also takes a one-node set name: SET:UY\n"
    "      --output NODE:DOF  a response DOF (repeatable)\n"
    "      --band F1:F2       frequency band in Hz (F1 > 0 for a free model)\n"
    "      --points N         frequencies, evenly spaced (default 400)\n"
    "      --log              log-spaced frequencies instead (F1 > 0)\n"
    "      --kind K           receptance (default), mobility or accelerance\n"
    "      --damping D        rayleigh=ALPHA,BETA (C = alpha M + beta K; alpha\n"
    "                         never damps rigid-body modes in the superposition)\n"
    "                         or zeta=Z (every elastic mode; superposition only);\n"
    "                         repeatable, the terms add (default: undamped)\n"
    "      --modes N          modes superposed (a body: the lowest N of its\n"
    "                         reduced model; a mesh: instead of those below 2 F2)\n"
    "      --no-residual      leave out the residual flexibility\n"
    "      --fix NODE         a body: clamp every interface DOF of NODE, or\n"
    "                         NODE:DOF one of them; a mesh: clamp node set NODE\n"
    "                         (repeatable)\n"
    "      --direct           a mesh: the direct solve as well, and the largest\n"
    "                         difference from the superposition\n"
    "      --csv FILE         frequency, then re, im, magnitude, phase (degrees)\n"
    "                         per output (and per direct output)\n"
    "      --svg FILE         Bode magnitude plot (log scale)\n"
    "      --phase-svg FILE   Bode phase plot\n"
    "      --lumped[=hrz|rowsum]  lumped mass (meshes)\n"
    "      --section GROUP:KIND:...  properties for meshes without them\n"
    "      --dim 2|3, --step N, --strict, --geometry MESH  as for flexcms modes\n"
    CLI_COMMON_HELP;

typedef struct frf_args {
    const char *input;
    const char **output;
    size_t nout;
    const char **fix;
    size_t nfix;
    double f1, f2;
    long points;
    int logspace, direct;
    red_frf_opts o;
    const char *csv, *svg, *phase_svg;
} frf_args;

static int is_body_path(const char *p)
{
    const size_t n = strlen(p);
    return (n > 3 && !strcmp(p + n - 3, ".h5")) || (n > 5 && !strcmp(p + n - 5, ".hdf5"));
}

static int is_study_path(const char *p)
{
    const size_t n = strlen(p);
    return (n > 5 && !strcmp(p + n - 5, ".yaml")) || (n > 4 && !strcmp(p + n - 4, ".yml"));
}

int cmd_frf(int argc, char **argv)
{
    enum { O_INPUT = 256, O_OUTPUT, O_BAND, O_POINTS, O_LOG, O_KIND, O_DAMPING, O_NMODES,
           O_NORES, O_FIX, O_DIRECT, O_CSV, O_SVG, O_PSVG, O_LUMPED };
    static const struct option opts[] = {
        {"input", required_argument, NULL, O_INPUT},
        {"output", required_argument, NULL, O_OUTPUT},
        {"band", required_argument, NULL, O_BAND},
        {"points", required_argument, NULL, O_POINTS},
        {"log", no_argument, NULL, O_LOG},
        {"kind", required_argument, NULL, O_KIND},
        {"damping", required_argument, NULL, O_DAMPING},
        {"modes", required_argument, NULL, O_NMODES},
        {"no-residual", no_argument, NULL, O_NORES},
        {"fix", required_argument, NULL, O_FIX},
        {"direct", no_argument, NULL, O_DIRECT},
        {"csv", required_argument, NULL, O_CSV},
        {"svg", required_argument, NULL, O_SVG},
        {"phase-svg", required_argument, NULL, O_PSVG},
        {"lumped", optional_argument, NULL, O_LUMPED},
        CLI_OPT_READ,
        CLI_COMMON_OPTIONS,
        {NULL, 0, NULL, 0}};
    cli_common co = {0};
    cli_model mo;
    cli_model_init(&mo);
    frf_args a = {.points = 400, .o = {.residual = 1}};
    fe_assemble_opts ao = {.mass = FE_MASS_CONSISTENT};
    int help_shown = 0, c, h, usage = CLI_OK, band = 0;
    long lv;
    optind = 1;
    while (!usage && (c = getopt_long(argc, argv, CLI_COMMON_SHORT, opts, NULL)) != -1) {
        if ((h = cli_model_option("frf", c, optarg, &mo))) {
            if (h < 0) usage = CLI_USAGE;
            continue;
        }
        switch (c) {
        case O_INPUT: a.input = optarg; break;
        case O_OUTPUT:
            if (!cli_push("frf", &a.output, &a.nout, optarg)) usage = CLI_USAGE;
            break;
        case O_FIX:
            /* NULL-terminated for fe_assemble_opts */
            if (!cli_push("frf", &a.fix, &a.nfix, optarg) || !cli_push("frf", &a.fix, &a.nfix, NULL))
                usage = CLI_USAGE;
            else a.nfix--;
            break;
        case O_BAND:
            if (!cli_parse_range(optarg, &a.f1, &a.f2))
                usage = cli_usage_error("frf", "--band: expected F1:F2 in Hz with 0 <= F1 < "
                                        "F2, got '%s'", optarg);
            band = 1;
            break;
        case O_POINTS:
            if ((usage = cli_parse_count("frf", "--points", optarg, &a.points))) break;
            if (a.points < 2 || a.points > 1000000)
                usage = cli_usage_error("frf", "--points: expected 2 to 1000000, got '%s'",
                                        optarg);
            break;
        case O_LOG: a.logspace = 1; break;
        case O_KIND:
            if (!red_frf_kind_parse(optarg, &a.o.kind))
                usage = cli_usage_error("frf", "--kind: expected receptance, mobility or "
                                        "accelerance, got '%s'", optarg);
            break;
        case O_DAMPING:
            if (!red_frf_parse_damping(optarg, &a.o))
                usage = cli_usage_error("frf", "--damping: expected rayleigh=ALPHA,BETA or "
                                        "zeta=Z (values >= 0), got '%s'", optarg);
            break;
        case O_NMODES:
            if ((usage = cli_parse_count("frf", "--modes", optarg, &lv))) break;
            a.o.nmodes = (size_t)lv;
            break;
        case O_NORES: a.o.residual = 0; break;
        case O_DIRECT: a.direct = 1; break;
        case O_CSV: a.csv = optarg; break;
        case O_SVG: a.svg = optarg; break;
        case O_PSVG: a.phase_svg = optarg; break;
        case O_LUMPED:
            if (!cli_parse_lumped("frf", optarg, &ao.mass)) usage = CLI_USAGE;
            break;
        default:
            if (!cli_common_option(c, &co, &help_shown, help)) usage = cli_bad_option("frf");
        }
    }
    if (!usage && !help_shown) {
        if ((usage = cli_model_arg("frf", &mo, argc, argv))) {
        } else if (!a.input || !a.nout || !band) {
            usage = cli_usage_error("frf", "--input, --output and --band are required");
        } else if (a.logspace && a.f1 <= 0) {
            usage = cli_usage_error("frf", "--log needs F1 > 0");
        } else if (is_study_path(mo.path) &&
                   (a.direct || a.nfix || a.o.alpha > 0 || a.o.beta > 0 || a.o.zeta > 0 ||
                    a.o.nmodes || !a.o.residual || mo.ro.nassign || mo.ro.dim || mo.geometry ||
                    ao.mass != FE_MASS_CONSISTENT)) {
            usage = cli_usage_error("frf", "%s is a study: its damping and modes are its "
                                    "own (--damping, --modes, --no-residual, --fix, --direct "
                                    "and the mesh options apply to a BODY or MODEL)", mo.path);
        } else if (is_body_path(mo.path) &&
                   (a.direct || mo.ro.nassign || mo.ro.dim || mo.ro.step || mo.ro.strict ||
                    mo.geometry || ao.mass != FE_MASS_CONSISTENT)) {
            usage = cli_usage_error("frf", "--direct and the mesh options apply to a MODEL; "
                                    "%s is a reduced-body file", mo.path);
        } else if (!is_body_path(mo.path) && !is_study_path(mo.path)) {
            usage = cli_model_mesh_only("frf", &mo, mo.path,
                                        a.nfix || ao.mass != FE_MASS_CONSISTENT,
                                        "--fix, --lumped, --section, --dim, --step and "
                                        "--strict");
        }
    }
    double *f = NULL;
    red_frf *r = NULL, *d = NULL;
    fe_model *model = NULL;
    fe_system *sys = NULL;
    int status;
    fx_ctx *ctx = cli_start("frf", usage, help_shown, &co, &status);
    if (!ctx) goto out;
    if (!getenv("OPENBLAS_NUM_THREADS")) openblas_set_num_threads(1);
    const size_t nf = (size_t)a.points;
    if (!(f = red_frf_band(a.f1, a.f2, nf, a.logspace, ctx))) goto done;
    double t0 = fx_wtime();
    const int body = is_body_path(mo.path), study = is_study_path(mo.path);
    if (study) {
        if (dyn_frf_study(mo.path, a.input, a.output, a.nout, a.o.kind, nf, f, &r, ctx))
            goto done;
        fx_timing_add(ctx, "linearize", fx_wtime() - t0);
    } else if (body) {
        if (red_frf_body_at(mo.path, a.input, a.output, a.nout, a.fix, a.nfix, &a.o, nf, f,
                            &r, ctx))
            goto done;
        fx_timing_add(ctx, "superpose", fx_wtime() - t0);
    } else {
        ao.fix_nsets = a.nfix ? a.fix : NULL;
        if (cli_model_load(&mo, mo.path, &ao, NULL, NULL, 1, &model, &sys, ctx)) goto done;
        fx_timing_add(ctx, "load", fx_wtime() - t0);
        if (red_frf_system_at(sys, a.input, a.output, a.nout, &a.o, a.direct, nf, f, &r, &d,
                              ctx))
            goto done;
    }
    if (a.csv && red_frf_write_csv(r, d, a.csv, ctx)) goto done;
    if (a.svg && red_frf_plot_svg(r, d, 0, a.svg, ctx)) goto done;
    if (a.phase_svg && red_frf_plot_svg(r, d, 1, a.phase_svg, ctx)) goto done;
    const char *what = study ? "study" : body ? "body" : "model";
    if (co.json) {
        if (frf_print_json(mo.path, what, &a.o, r, d, ctx)) goto done;
    } else if (!co.quiet) {
        frf_print_text(mo.path, what, &a.o, r, d, a.f1, a.f2);
        cli_print_timings(&co, ctx);
    }
    status = CLI_OK;
done:
    if (status != CLI_OK) status = cli_fail("frf", ctx);
    red_frf_destroy(&r);
    red_frf_destroy(&d);
    fe_system_destroy(&sys, ctx);
    fe_model_destroy(&model);
    fx_ctx_destroy(&ctx);
out:
    free(f);
    free(a.output);
    free(a.fix);
    cli_model_free(&mo);
    return status;
}
