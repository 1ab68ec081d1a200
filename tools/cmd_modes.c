/* flexcms modes: natural frequencies and mode shapes of a model, certified
 * by a Sturm count. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "cli.h"
#include "commands.h"
#include "flexcms/eig.h"
#include "flexcms/io.h"

static const char help[] =
    "Usage: flexcms modes [OPTIONS] MODEL\n"
    "       flexcms modes [OPTIONS] --K K.mtx --M M.mtx\n"
    "\n"
    "Solves K x = lambda M x for the lowest modes of a model: shift-invert\n"
    "block Lanczos over one sparse Cholesky factorization (dense LAPACK for\n"
    "small models), mass-normalized modes, rigid-body modes of a free model\n"
    "marked as such, the residual ||K x - lambda M x|| / ||K x|| of each mode,\n"
    "and a Sturm count (inertia of K - s M just above the highest mode)\n"
    "proving that no mode below it was missed.\n"
    "\n"
    "MODEL is a matrix set: a folder holding K.mtx and M.mtx, or a prefix P\n"
    "with files P_K.mtx and P_M.mtx (Matrix Market, symmetric).\n"
    "\n"
    "Options:\n"
    "  -n, --nev N        the lowest N modes (default 10)\n"
    "      --fmax HZ      every mode below HZ instead\n"
    "      --K FILE       stiffness matrix (with --M, instead of MODEL)\n"
    "      --M FILE       mass matrix\n"
    "      --shift S      shift sigma in rad^2/s^2 (default: automatic, slightly\n"
    "                     negative so free-free models work)\n"
    "      --block B      Lanczos block size (default 8)\n"
    "      --tol T        residual target (default 1e-10)\n"
    "      --certify      always run the Sturm count (default: when affordable)\n"
    "      --no-certify   skip it\n"
    "      --dense-below N  dense LAPACK below N DOFs (default 300)\n"
    "      --csv FILE     write mode, frequency, eigenvalue, residual, rigid\n"
    "      --modes-out FILE  write the mode shapes (n x N Matrix Market array)\n" CLI_COMMON_HELP
    "\n"
    "A failed Sturm check is reported on stderr and as \"certified\": false,\n"
    "with the count; the modes found are still printed.\n";

static int exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

static int is_dir(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 && S_ISDIR(st.st_mode);
}

static double freq_hz(double lambda)
{
    return copysign(sqrt(fabs(lambda)), lambda) / (2 * M_PI);
}

static int is_rigid(const eig_result *r, size_t k)
{
    return k < r->nrigid;    /* ascending: the rigid ones come first */
}

static fx_code write_csv(const char *path, const eig_result *r, fx_ctx *ctx)
{
    fx_ofile *f = NULL;
    fx_code rc = fx_ofile_open(&f, path, ctx);
    if (rc) return rc;
    FILE *fp = fx_ofile_stream(f);
    fprintf(fp, "mode,frequency_hz,eigenvalue,residual,rigid\n");
    for (size_t k = 0; k < r->nev; k++)
        fprintf(fp, "%zu,%.12g,%.17g,%.3e,%d\n", k + 1, freq_hz(r->lambda[k]),
                r->lambda[k], r->residual[k], is_rigid(r, k));
    return fx_ofile_commit(&f, ctx);
}

int cmd_modes(int argc, char **argv)
{
    enum { O_FMAX = 256, O_K, O_M, O_SHIFT, O_BLOCK, O_TOL, O_CERT, O_NOCERT,
           O_DENSE, O_CSV, O_MODES_OUT };
    static const struct option opts[] = {
        {"nev", required_argument, NULL, 'n'},
        {"fmax", required_argument, NULL, O_FMAX},
        {"K", required_argument, NULL, O_K},
        {"M", required_argument, NULL, O_M},
        {"shift", required_argument, NULL, O_SHIFT},
        {"block", required_argument, NULL, O_BLOCK},
        {"tol", required_argument, NULL, O_TOL},
        {"certify", no_argument, NULL, O_CERT},
        {"no-certify", no_argument, NULL, O_NOCERT},
        {"dense-below", required_argument, NULL, O_DENSE},
        {"csv", required_argument, NULL, O_CSV},
        {"modes-out", required_argument, NULL, O_MODES_OUT},
        CLI_COMMON_OPTIONS,
        {NULL, 0, NULL, 0}};
    cli_common co = {0};
    eig_opts eo;
    eig_opts_default(&eo);
    const char *kpath = NULL, *mpath = NULL, *csv = NULL, *modes_out = NULL;
    long nev = 0, lv = 0;
    double fmax = 0, v = 0;
    int help_shown = 0, c, rc;
    optind = 1;
    while ((c = getopt_long(argc, argv, "n:" CLI_COMMON_SHORT, opts, NULL)) != -1) {
        switch (c) {
        case 'n':
            if ((rc = cli_parse_count("modes", "--nev", optarg, &nev))) return rc;
            break;
        case O_FMAX:
            if ((rc = cli_parse_real("modes", "--fmax", optarg, &fmax))) return rc;
            if (fmax == 0) return cli_usage_error("modes", "--fmax: must be positive");
            break;
        case O_K: kpath = optarg; break;
        case O_M: mpath = optarg; break;
        case O_SHIFT:
            if (!fx_parse_double(optarg, &v))
                return cli_usage_error("modes", "--shift: expected a number, got '%s'",
                                       optarg);
            eo.sigma = v;
            break;
        case O_BLOCK:
            if ((rc = cli_parse_count("modes", "--block", optarg, &lv))) return rc;
            eo.block = (size_t)lv;
            break;
        case O_TOL:
            if ((rc = cli_parse_real("modes", "--tol", optarg, &v))) return rc;
            if (v == 0 || v >= 1) return cli_usage_error("modes", "--tol: expected 0 < T < 1");
            eo.tol = v;
            break;
        case O_CERT: eo.certify = 1; break;
        case O_NOCERT: eo.certify = 0; break;
        case O_DENSE:
            if ((rc = cli_parse_count("modes", "--dense-below", optarg, &lv))) return rc;
            eo.dense_below = (size_t)lv;
            break;
        case O_CSV: csv = optarg; break;
        case O_MODES_OUT: modes_out = optarg; break;
        default:
            if (!cli_common_option(c, &co, &help_shown, help)) return cli_bad_option("modes");
        }
    }
    if (help_shown) return CLI_OK;
    if (nev && fmax > 0)
        return cli_usage_error("modes", "give either -n or --fmax, not both");
    if (!nev && !(fmax > 0)) nev = 10;
    eo.nev = (size_t)nev;
    eo.fmax_hz = fmax;
    char kbuf[4096], mbuf[4096];
    const int nargs = argc - optind;
    if (kpath || mpath) {
        if (!kpath || !mpath)
            return cli_usage_error("modes", "--K and --M go together");
        if (nargs)
            return cli_usage_error("modes", "give MODEL or --K/--M, not both");
    } else {
        if (nargs != 1)
            return cli_usage_error("modes", "expected one MODEL, got %d arguments", nargs);
        const char *model = argv[optind];
        const char *fmt = is_dir(model) ? "%s/%s.mtx" : "%s_%s.mtx";
        snprintf(kbuf, sizeof kbuf, fmt, model, "K");
        snprintf(mbuf, sizeof mbuf, fmt, model, "M");
        if (!exists(kbuf) || !exists(mbuf)) {
            fprintf(stderr, "flexcms modes: %s: no such matrix set (looked for %s and "
                    "%s)\n", model, kbuf, mbuf);
            return CLI_FAILED;
        }
        kpath = kbuf;
        mpath = mbuf;
    }

    fx_ctx *ctx = fx_ctx_create();
    if (!ctx) {
        fprintf(stderr, "flexcms modes: out of memory\n");
        return CLI_FAILED;
    }
    cli_common_apply(&co, ctx);
    int status = CLI_FAILED;
    cholmod_sparse *K = NULL, *M = NULL;
    eig_result *r = NULL;
    double t0 = fx_wtime();
    if (fx_mm_read_sparse(kpath, &K, NULL, ctx) || fx_mm_read_sparse(mpath, &M, NULL, ctx))
        goto done;
    fx_timing_add(ctx, "read", fx_wtime() - t0);
    if (K->stype <= 0 || M->stype <= 0) {
        FX_FAIL_IN(ctx, FX_EINVAL, K->stype <= 0 ? kpath : mpath, 1,
                   "expected a 'symmetric' Matrix Market matrix");
        goto done;
    }
    if (K->nrow != M->nrow || K->ncol != M->ncol) {
        FX_FAIL_IN(ctx, FX_EINVAL, mpath, 0, "M is %zu x %zu but K (%s) is %zu x %zu",
                   M->nrow, M->ncol, kpath, K->nrow, K->ncol);
        goto done;
    }
    fx_idx bad = -1;
    if (eig_solve(K, M, &eo, &r, &bad, ctx)) {
        if (bad >= 0) {  /* bare matrices: no DOF map, name the 1-based row */
            char msg[sizeof fx_ctx_status(ctx)->msg];
            snprintf(msg, sizeof msg, "%s", fx_ctx_status(ctx)->msg);
            fx_ctx_clear(ctx);
            FX_FAIL(ctx, FX_ESINGULAR, "%s (row %lld of %s)", msg, (long long)bad + 1,
                    kpath);
        }
        goto done;
    }
    if (csv && write_csv(csv, r, ctx)) goto done;
    if (modes_out && fx_mm_write_dense(modes_out, r->X, r->n, r->nev, r->n,
                                       "mass-normalized mode shapes, one per column", ctx))
        goto done;
    double *f = malloc((r->nev ? r->nev : 1) * sizeof *f);
    if (!f) {
        FX_FAIL(ctx, FX_ENOMEM, "frequencies");
        goto done;
    }
    for (size_t k = 0; k < r->nev; k++) f[k] = freq_hz(r->lambda[k]);
    if (co.json) {
        cli_json j;
        cli_json_begin(&j, stdout);
        cli_json_str(&j, "stiffness", kpath);
        cli_json_str(&j, "mass", mpath);
        cli_json_int(&j, "dofs", (long long)r->n);
        cli_json_int(&j, "modes", (long long)r->nev);
        cli_json_nums(&j, "frequencies_hz", f, r->nev);
        cli_json_nums(&j, "eigenvalues", r->lambda, r->nev);
        cli_json_nums(&j, "residuals", r->residual, r->nev);
        cli_json_int(&j, "rigid_body_modes", (long long)r->nrigid);
        cli_json_str(&j, "method", r->dense ? "dense LAPACK dsygvd"
                                            : "block shift-invert Lanczos");
        if (!r->dense) {
            cli_json_num(&j, "shift", r->sigma);
            cli_json_int(&j, "block", (long long)r->block);
            cli_json_int(&j, "solves", (long long)r->nsolve);
            cli_json_int(&j, "restarts", (long long)r->nrestart);
            cli_json_num(&j, "factor_nnz", r->factor_nnz);
            cli_json_num(&j, "factor_flops", r->factor_flops);
        }
        cli_json_bool(&j, "certified", r->certified);
        if (r->sturm_count >= 0) {
            cli_json_num(&j, "sturm_shift", r->sturm_shift);
            cli_json_int(&j, "sturm_count", r->sturm_count);
            cli_json_int(&j, "sturm_expected", r->sturm_expected);
        }
        cli_json_num(&j, "peak_rss_bytes", (double)fx_peak_rss());
        cli_json_timings(&j, ctx);
        cli_json_end(&j);
    } else {
        printf("%s, %s: %zu DOFs, %zu modes (%s)\n", kpath, mpath, r->n, r->nev,
               r->dense ? "dense LAPACK" : "block shift-invert Lanczos");
        printf("  mode  frequency [Hz]      residual\n");
        for (size_t k = 0; k < r->nev; k++)
            printf("  %4zu  %14.6f  %12.2e%s\n", k + 1, f[k], r->residual[k],
                   is_rigid(r, k) ? "  rigid-body mode" : "");
        if (r->nrigid)
            printf("%zu rigid-body modes (|lambda| below %g max K_ii/M_ii; their residual "
                   "is ||K x - lambda M x|| / (||K||_1 ||x||))\n", r->nrigid,
                   eo.rigid_tol ? eo.rigid_tol : 1e-10);
        if (r->dense)
            printf("complete spectrum (dense): nothing missed\n");
        else if (r->sturm_count < 0)
            printf("NOT certified: the Sturm count was skipped (use --certify)\n");
        else
            printf("%s: Sturm count at %.6f Hz: %ld eigenvalues below, %ld found\n",
                   r->certified ? "certified" : "NOT CERTIFIED", freq_hz(r->sturm_shift),
                   r->sturm_count, r->sturm_expected);
        if (!r->dense)
            printf("shift %.6g, block %zu, %zu solves, %zu restarts, factor %.3g "
                   "nonzeros, %.3g flops\n", r->sigma, r->block, r->nsolve, r->nrestart,
                   r->factor_nnz, r->factor_flops);
        printf("peak memory %.1f MiB\n", (double)fx_peak_rss() / 1048576.0);
        cli_print_timings(stdout, ctx);
    }
    free(f);
    status = CLI_OK;
done:
    if (status != CLI_OK) status = cli_fail("modes", ctx);
    eig_result_destroy(&r);
    fx_sparse_free(&K, ctx);
    fx_sparse_free(&M, ctx);
    fx_ctx_destroy(&ctx);
    return status;
}
