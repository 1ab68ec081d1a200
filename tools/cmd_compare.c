/* flexcms compare: eigenfrequencies of the full model and of its
 * Craig-Bampton reduction under the same boundary conditions, with MAC,
 * and the convergence with the number of fixed-interface modes. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "commands.h"
#include "flexcms/eig.h"
#include "flexcms/io.h"
#include "red_cli.h"

static const char help[] =
    "Usage: flexcms compare [OPTIONS] MODEL --interface SPEC (-n N | --fmax HZ)\n"
    "\n"
    "Reduces MODEL as 'flexcms reduce' does and compares the eigenfrequencies\n"
    "of the full model (sparse eigensolver) with those of the reduced model\n"
    "(dense), under the same boundary conditions: free, or with the DOFs of\n"
    "--fix removed from both (the model file's own constraints apply to both).\n"
    "Prints mode, full Hz, reduced Hz, relative error and the MAC of the full\n"
    "mode with the reduced mode expanded to the full mesh (u = T q; for\n"
    "repeated frequencies, rigid-body modes included, the MAC is taken\n"
    "against the full modes of the group).  By Rayleigh-Ritz every reduced\n"
    "frequency is at or above the full one.\n"
    "\n"
    "Options:\n"
    "  -i, --interface SPEC   interface DOFs (repeatable; see flexcms reduce)\n"
    "  -n, --modes N          fixed-interface modes (0: Guyan)\n"
    "      --fmax HZ          or every fixed-interface mode below HZ\n"
    "      --fix SPEC         DOFs fixed in both models; they must be interface\n"
    "                         DOFs ('interface': all of them) (repeatable)\n"
    "  -k, --compare K        compare the lowest K modes (default: every reduced\n"
    "                         mode, at most 20)\n"
    "      --sweep N1,N2,...  convergence with the number of fixed-interface\n"
    "                         modes (the reduction is done once, with the most)\n"
    "      --plot FILE.svg    with --sweep: relative error against modes, SVG\n"
    "      --joint NAME=RING[:rbe2|rbe3], --geometry MESH   as in flexcms reduce\n"
    CLI_SECTION_HELP
    CLI_COMMON_HELP;

enum { MAXSPEC = 64, MAXSWEEP = 32, KMAX_DEFAULT = 20 };

typedef struct cmp_state {
    const red_body *b;
    size_t nfull;            /* full modes computed                  */
    const double *lam_full;  /* nfull                                */
    size_t nrigid;
    unsigned char *bfixed;   /* nb: interface DOF fixed              */
} cmp_state;

static double hz(double lambda) { return sqrt(fmax(lambda, 0.0)) / (2 * M_PI); }

/* Relative frequency error, NaN for a rigid-body mode. */
static double rel_err(const cmp_state *s, size_t k, double lam_red)
{
    if (k < s->nrigid) return NAN;
    return (hz(lam_red) - hz(s->lam_full[k])) / hz(s->lam_full[k]);
}

/* Parses "N1,N2,..." into counts. */
static int parse_sweep(const char *arg, size_t *v, size_t *n)
{
    char buf[512];
    snprintf(buf, sizeof buf, "%s", arg);
    *n = 0;
    char *save = NULL;
    for (char *t = strtok_r(buf, ",", &save); t; t = strtok_r(NULL, ",", &save)) {
        long x;
        if (!fx_parse_long(t, &x) || x < 0 || *n == MAXSWEEP) return 0;
        v[(*n)++] = (size_t)x;
    }
    return *n > 0;
}

static void svg_plot(const char *path, const cmp_state *s, const size_t *sweep, size_t nsweep,
                     const double *err, size_t K, fx_ctx *ctx, int *failed)
{
    fx_ofile *of = NULL;
    if (fx_ofile_open(&of, path, ctx)) {
        *failed = 1;
        return;
    }
    FILE *fp = fx_ofile_stream(of);
    const double W = 640, H = 420, x0 = 70, y0 = 30, pw = 430, ph = 330;
    double lo = INFINITY, hi = -INFINITY;
    size_t nmin = sweep[0], nmax = sweep[0];
    for (size_t i = 0; i < nsweep; i++) {
        nmin = sweep[i] < nmin ? sweep[i] : nmin;
        nmax = sweep[i] > nmax ? sweep[i] : nmax;
        for (size_t k = s->nrigid; k < K; k++) {
            const double e = fabs(err[k + i * K]);
            if (e > 0 && isfinite(e)) {
                lo = fmin(lo, log10(e));
                hi = fmax(hi, log10(e));
            }
        }
    }
    if (!isfinite(lo)) lo = -16, hi = 0;
    lo = floor(lo);
    hi = ceil(hi);
    if (hi <= lo) hi = lo + 1;
    const double span = nmax > nmin ? (double)(nmax - nmin) : 1;
#define PX(n) (x0 + pw * ((double)(n) - (double)nmin) / span)
#define PY(l) (y0 + ph * (hi - (l)) / (hi - lo))
    fprintf(fp, "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%g\" height=\"%g\" "
            "font-family=\"sans-serif\" font-size=\"12\">\n", W, H);
    fprintf(fp, "<title>flexcms compare: frequency error against fixed-interface modes</title>\n");
    fprintf(fp, "<rect x=\"%g\" y=\"%g\" width=\"%g\" height=\"%g\" fill=\"none\" "
            "stroke=\"black\"/>\n", x0, y0, pw, ph);
    for (double l = lo; l <= hi + 1e-9; l += 1) {
        fprintf(fp, "<line x1=\"%g\" y1=\"%.1f\" x2=\"%g\" y2=\"%.1f\" stroke=\"#ddd\"/>\n", x0,
                PY(l), x0 + pw, PY(l));
        fprintf(fp, "<text x=\"%g\" y=\"%.1f\" text-anchor=\"end\">1e%g</text>\n", x0 - 5,
                PY(l) + 4, l);
    }
    for (size_t i = 0; i < nsweep; i++)
        fprintf(fp, "<text x=\"%.1f\" y=\"%g\" text-anchor=\"middle\">%zu</text>\n",
                PX(sweep[i]), y0 + ph + 16, sweep[i]);
    fprintf(fp, "<text x=\"%g\" y=\"%g\" text-anchor=\"middle\">fixed-interface modes</text>\n",
            x0 + pw / 2, y0 + ph + 34);
    fprintf(fp, "<text transform=\"translate(16 %g) rotate(-90)\" text-anchor=\"middle\">"
            "|relative frequency error|</text>\n", y0 + ph / 2);
    static const char *const colour[8] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728",
                                          "#9467bd", "#8c564b", "#e377c2", "#17becf"};
    for (size_t k = s->nrigid; k < K; k++) {
        const char *c = colour[(k - s->nrigid) % 8];
        fprintf(fp, "<polyline fill=\"none\" stroke=\"%s\" stroke-width=\"1.5\" points=\"", c);
        for (size_t i = 0; i < nsweep; i++) {
            const double e = fabs(err[k + i * K]);
            fprintf(fp, "%.1f,%.1f ", PX(sweep[i]), PY(e > 0 ? fmax(log10(e), lo) : lo));
        }
        fprintf(fp, "\"/>\n");
        const double ly = y0 + 14 * (double)(k - s->nrigid) + 8;
        fprintf(fp, "<line x1=\"%g\" y1=\"%g\" x2=\"%g\" y2=\"%g\" stroke=\"%s\" "
                "stroke-width=\"2\"/>\n", x0 + pw + 15, ly, x0 + pw + 35, ly, c);
        fprintf(fp, "<text x=\"%g\" y=\"%g\">mode %zu (%.4g Hz)</text>\n", x0 + pw + 40,
                ly + 4, k + 1, hz(s->lam_full[k]));
    }
#undef PX
#undef PY
    fprintf(fp, "</svg>\n");
    if (fx_ofile_commit(&of, ctx)) *failed = 1;
}

int cmd_compare(int argc, char **argv)
{
    static const struct option opts[] = {
        {"interface", required_argument, NULL, 'i'}, {"modes", required_argument, NULL, 'n'},
        {"fmax", required_argument, NULL, 'f'},      {"fix", required_argument, NULL, 'x'},
        {"compare", required_argument, NULL, 'k'},   {"sweep", required_argument, NULL, 's'},
        {"plot", required_argument, NULL, 'p'},      {"joint", required_argument, NULL, 'j'},
        RED_CLI_READ_OPTIONS,
        {"geometry", required_argument, NULL, 'g'},  CLI_COMMON_OPTIONS,
        {NULL, 0, NULL, 0}};
    cli_common co = {0};
    red_cli_read rd = {0};
    int help_shown = 0, c;
    const char *spec[MAXSPEC], *fix[MAXSPEC], *joints[MAXSPEC], *plot = NULL, *geometry = NULL;
    size_t nspec = 0, nfix = 0, njoints = 0, sweep[MAXSWEEP], nsweep = 0;
    long nmodes = -1, kcmp = 0;
    double fmax_hz = 0;
    int fix_interface = 0;
    optind = 1;
    while ((c = getopt_long(argc, argv, "i:n:k:" CLI_COMMON_SHORT, opts, NULL)) != -1) {
        switch (c) {
        case 'i':
            if (nspec == MAXSPEC) return cli_usage_error("compare", "too many --interface");
            spec[nspec++] = optarg;
            break;
        case 'n':
            if (!fx_parse_long(optarg, &nmodes) || nmodes < 0)
                return cli_usage_error("compare", "-n: expected a count >= 0, got '%s'", optarg);
            break;
        case 'f':
            if (cli_parse_real("compare", "--fmax", optarg, &fmax_hz)) return CLI_USAGE;
            if (!(fmax_hz > 0)) return cli_usage_error("compare", "--fmax must be positive");
            break;
        case 'x':
            if (!strcmp(optarg, "interface")) fix_interface = 1;
            else if (nfix == MAXSPEC) return cli_usage_error("compare", "too many --fix");
            else fix[nfix++] = optarg;
            break;
        case 'k':
            if (cli_parse_count("compare", "--compare", optarg, &kcmp)) return CLI_USAGE;
            break;
        case 's':
            if (!parse_sweep(optarg, sweep, &nsweep))
                return cli_usage_error("compare", "--sweep: expected counts N1,N2,... (at most "
                                       "%d), got '%s'", MAXSWEEP, optarg);
            break;
        case 'p': plot = optarg; break;
        case 'j':
            if (njoints == MAXSPEC) return cli_usage_error("compare", "too many --joint");
            joints[njoints++] = optarg;
            break;
        case 'g': geometry = optarg; break;
        default: {
            int h = red_cli_read_option("compare", c, optarg, &rd);
            if (h > 1) return CLI_USAGE;
            if (!h && !cli_common_option(c, &co, &help_shown, help))
                return cli_bad_option("compare");
        }
        }
    }
    if (help_shown) return CLI_OK;
    if (argc - optind != 1)
        return cli_usage_error("compare", "expected one MODEL, got %d arguments", argc - optind);
    if (!nspec) return cli_usage_error("compare", "--interface is required");
    if ((nmodes < 0) == (fmax_hz == 0))
        return cli_usage_error("compare", "give exactly one of -n N and --fmax HZ");
    if (plot && !nsweep) return cli_usage_error("compare", "--plot needs --sweep");
    if (nsweep && fmax_hz > 0) return cli_usage_error("compare", "--sweep needs -n, not --fmax");
    const char *path = argv[optind];

    fx_ctx *ctx = fx_ctx_create();
    if (!ctx) {
        fprintf(stderr, "flexcms compare: out of memory\n");
        return CLI_FAILED;
    }
    cli_common_apply(&co, ctx);
    int status = CLI_FAILED, failed = 0;
    red_cli_model m = {0};
    fx_idx *beq = NULL, *feq = NULL, *freeq = NULL;
    size_t nb = 0, nf = 0;
    red_cb *cb = NULL;
    cholmod_sparse *Kf = NULL, *Mf = NULL;
    eig_result *full = NULL;
    double *lam_r = NULL, *Q = NULL, *U = NULL, *MU = NULL, *Xf = NULL, *err = NULL;
    double *sweep_hz = NULL, *mac = NULL;
    cmp_state s = {0};
    if (red_cli_load(path, &rd.ro, geometry, joints, njoints, &m, ctx)) goto done;
    if (red_select_dofs(m.sys, spec, nspec, "interface", &beq, &nb, ctx)) goto done;
    size_t nmax = nmodes > 0 ? (size_t)nmodes : 0;
    for (size_t i = 0; i < nsweep; i++) nmax = sweep[i] > nmax ? sweep[i] : nmax;
    const red_opts ro = {.nmodes = nmax, .fmax_hz = fmax_hz, .source = path};
    if (red_cb_create(&cb, m.sys, beq, nb, &ro, ctx)) goto done;
    const red_body *b = red_cb_body(cb);
    s.b = b;
    const size_t nmain = fmax_hz > 0 ? b->nm : (size_t)nmodes;

    /* The DOFs fixed in both models: interface DOFs only. */
    s.bfixed = fx_calloc(ctx, nb, 1);
    if (!s.bfixed) goto done;
    if (fix_interface) memset(s.bfixed, 1, nb);
    if (nfix) {
        if (red_select_dofs(m.sys, fix, nfix, "--fix", &feq, &nf, ctx)) goto done;
        for (size_t k = 0; k < nf; k++) {
            size_t p = 0;
            while (p < nb && beq[p] != feq[k]) p++;
            if (p == nb) {
                char dof[96];
                fe_system_describe_dof(m.sys, (size_t)feq[k], dof, sizeof dof);
                FX_FAIL(ctx, FX_EINVAL, "--fix: %s is not an interface DOF; compare fixes "
                        "the same DOFs in the full and the reduced model, so fixed DOFs "
                        "must be on the interface", dof);
                goto done;
            }
            s.bfixed[p] = 1;
        }
    }
    const size_t n = fe_system_ndof(m.sys);
    size_t nfixed = 0;
    for (size_t k = 0; k < nb; k++) nfixed += s.bfixed[k];
    freeq = fx_malloc(ctx, n - nfixed, sizeof *freeq);
    if (!freeq) goto done;
    size_t nfree = 0;
    {
        size_t p = 0;
        for (size_t e = 0; e < n; e++) {
            while (p < nb && (size_t)beq[p] < e) p++;
            if (p < nb && (size_t)beq[p] == e && s.bfixed[p]) continue;
            freeq[nfree++] = (fx_idx)e;
        }
    }

    /* Reduced model at the main mode count. */
    size_t nred = 0;
    if (red_body_modes(b, nmain, s.bfixed, &nred, &lam_r, &Q, ctx)) goto done;
    size_t K = kcmp ? (size_t)kcmp : (nred < KMAX_DEFAULT ? nred : KMAX_DEFAULT);
    if (K > nred) {
        FX_FAIL(ctx, FX_EINVAL, "--compare %zu: the reduced model has only %zu free "
                "coordinates", K, nred);
        goto done;
    }

    /* Full model with the same DOFs fixed. */
    const cholmod_sparse *K0 = fe_system_K(m.sys), *M0 = fe_system_M(m.sys);
    if (fx_sparse_submatrix(K0, freeq, (fx_idx)nfree, freeq, (fx_idx)nfree, &Kf, ctx) ||
        fx_sparse_submatrix(M0, freeq, (fx_idx)nfree, freeq, (fx_idx)nfree, &Mf, ctx))
        goto done;
    eig_opts eo;
    eig_opts_default(&eo);
    eo.nev = K;
    double t0 = fx_wtime();
    fx_idx bad = -1;
    if (eig_solve(Kf, Mf, &eo, &full, &bad, ctx)) {
        if (bad >= 0 && (size_t)bad < nfree) {
            char dof[96], msg[900];
            fe_system_describe_dof(m.sys, (size_t)freeq[bad], dof, sizeof dof);
            snprintf(msg, sizeof msg, "%s", fx_ctx_status(ctx)->msg);
            fx_ctx_clear(ctx);
            FX_FAIL(ctx, FX_ESINGULAR, "full model: %s (equation %lld is %s)", msg,
                    (long long)bad, dof);
        }
        goto done;
    }
    fx_timing_add(ctx, "full eigensolve", fx_wtime() - t0);
    if (full->nev < K) K = full->nev;
    s.nfull = full->nev;
    s.lam_full = full->lambda;
    s.nrigid = full->nrigid;

    /* MAC: reduced modes expanded to the full mesh against the full modes,
     * by groups of equal frequency (the rigid-body modes are one group). */
    const size_t nu = nb + nmain, nall = b->n;
    double *q = fx_calloc(ctx, nall * K, sizeof *q);
    U = fx_malloc(ctx, n * K, sizeof *U);
    MU = fx_malloc(ctx, n * K, sizeof *MU);
    Xf = fx_calloc(ctx, n * K, sizeof *Xf);
    mac = fx_malloc(ctx, K, sizeof *mac);
    err = fx_malloc(ctx, K * (nsweep ? nsweep : 1), sizeof *err);
    sweep_hz = fx_malloc(ctx, K * (nsweep ? nsweep : 1), sizeof *sweep_hz);
    if (!q || !U || !MU || !Xf || !mac || !err || !sweep_hz) {
        free(q);
        goto done;
    }
    for (size_t k = 0; k < K; k++)
        for (size_t i = 0; i < nu; i++) q[i + k * nall] = Q[i + k * nu];
    fx_code rc = red_cb_expand(cb, q, nall, K, U, n, ctx);
    free(q);
    if (rc || fx_sparse_mult(M0, 0, 1.0, U, n, 0.0, MU, n, K, ctx)) goto done;
    for (size_t k = 0; k < K; k++)
        for (size_t i = 0; i < nfree; i++) Xf[freeq[i] + k * n] = full->X[i + k * nfree];
    const double lam1 = s.nrigid < s.nfull ? s.lam_full[s.nrigid] : 1.0;
    for (size_t k = 0; k < K; k++) {
        double num = 0, den = 0;
        for (size_t i = 0; i < n; i++) den += U[i + k * n] * MU[i + k * n];
        for (size_t j = 0; j < K; j++) {
            const int same = (k < s.nrigid && j < s.nrigid) ||
                             (k >= s.nrigid && j >= s.nrigid &&
                              fabs(s.lam_full[j] - s.lam_full[k]) <=
                                  1e-6 * fmax(s.lam_full[k], lam1));
            if (!same) continue;
            double p = 0;
            for (size_t i = 0; i < n; i++) p += Xf[i + j * n] * MU[i + k * n];
            num += p * p;
        }
        mac[k] = den > 0 ? num / den : NAN;
    }

    /* The sweep: the same reduction truncated to N modes (the nested bases
     * of Rayleigh-Ritz). */
    for (size_t i = 0; i < nsweep; i++) {
        double *lw = NULL, *Qw = NULL;
        size_t nw = 0;
        if (red_body_modes(b, sweep[i], s.bfixed, &nw, &lw, &Qw, ctx)) goto done;
        for (size_t k = 0; k < K; k++) {
            sweep_hz[k + i * K] = k < nw ? hz(lw[k]) : NAN;
            err[k + i * K] = k < nw ? rel_err(&s, k, lw[k]) : NAN;
        }
        free(lw);
        free(Qw);
    }
    if (plot) {
        svg_plot(plot, &s, sweep, nsweep, err, K, ctx, &failed);
        if (failed) goto done;
    }

    if (co.json) {
        cli_json j;
        cli_json_begin(&j, stdout);
        cli_json_str(&j, "model", path);
        cli_json_int(&j, "ndof_full", (long long)n);
        cli_json_int(&j, "nb", (long long)nb);
        cli_json_int(&j, "fixed", (long long)nfixed);
        cli_json_int(&j, "nm", (long long)nmain);
        double *fh = fx_malloc(ctx, K, sizeof *fh), *rh = fx_malloc(ctx, K, sizeof *rh);
        if (!fh || !rh) {
            free(fh);
            free(rh);
            goto done;
        }
        for (size_t k = 0; k < K; k++) {
            fh[k] = hz(s.lam_full[k]);
            rh[k] = hz(lam_r[k]);
        }
        cli_json_nums(&j, "full_hz", fh, K);
        cli_json_nums(&j, "reduced_hz", rh, K);
        double *e0 = fx_malloc(ctx, K, sizeof *e0);
        if (e0) {
            for (size_t k = 0; k < K; k++) e0[k] = rel_err(&s, k, lam_r[k]);
            cli_json_nums(&j, "rel_error", e0, K);
        }
        free(e0);
        cli_json_nums(&j, "mac", mac, K);
        cli_json_int(&j, "rigid_modes", (long long)s.nrigid);
        if (nsweep) {
            cli_json_array(&j, "sweep");
            for (size_t i = 0; i < nsweep; i++) {
                cli_json_object(&j, NULL);
                cli_json_int(&j, "n_modes", (long long)sweep[i]);
                cli_json_nums(&j, "reduced_hz", sweep_hz + i * K, K);
                cli_json_nums(&j, "rel_error", err + i * K, K);
                cli_json_object_end(&j);
            }
            cli_json_array_end(&j);
        }
        cli_json_timings(&j, ctx);
        cli_json_end(&j);
        free(fh);
        free(rh);
    } else if (!co.quiet) {
        printf("%s: %zu DOFs (%zu fixed), interface %zu DOFs, %zu fixed-interface modes\n",
               path, n, nfixed, nb, nmain);
        printf("  mode        full Hz     reduced Hz   rel. error     MAC\n");
        for (size_t k = 0; k < K; k++) {
            const double e = rel_err(&s, k, lam_r[k]);
            printf("  %4zu  %13.6g  %13.6g  ", k + 1, hz(s.lam_full[k]), hz(lam_r[k]));
            if (isnan(e)) printf("   (rigid)  ");
            else printf("%11.3e  ", e);
            printf("%7.5f\n", mac[k]);
        }
        if (nsweep) {
            printf("  relative error by fixed-interface modes:\n  mode ");
            for (size_t i = 0; i < nsweep; i++) printf(" %10zu", sweep[i]);
            printf("\n");
            for (size_t k = s.nrigid; k < K; k++) {
                printf("  %4zu ", k + 1);
                for (size_t i = 0; i < nsweep; i++) printf(" %10.3e", err[k + i * K]);
                printf("\n");
            }
        }
        if (plot) printf("  plot written to %s\n", plot);
    }
    status = CLI_OK;
done:
    if (status != CLI_OK) status = cli_fail("compare", ctx);
    eig_result_destroy(&full);
    fx_sparse_free(&Kf, ctx);
    fx_sparse_free(&Mf, ctx);
    red_cb_destroy(&cb, ctx);
    free(s.bfixed);
    free(beq);
    free(feq);
    free(freeq);
    free(lam_r);
    free(Q);
    free(U);
    free(MU);
    free(Xf);
    free(err);
    free(sweep_hz);
    free(mac);
    red_cli_model_free(&m, ctx);
    fx_ctx_destroy(&ctx);
    return status;
}
