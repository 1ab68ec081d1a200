/* flexcms compare: eigenfrequencies of the full model and of its
 * Craig-Bampton reduction under the same boundary conditions, with MAC,
 * and the convergence with the number of fixed-interface modes. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "commands.h"
#include "flexcms/dense.h"
#include "flexcms/eig.h"
#include "flexcms/io.h"
#include "cli_model.h"
#include "flexcms/reduce.h"
#include "run.h"

static const char help[] =
    "Usage: flexcms compare [OPTIONS] MODEL --interface SPEC (-n N | --fmax HZ)\n"
    "\n"
    "Reduces MODEL as 'flexcms reduce' does and compares the eigenfrequencies\n"
    "of the full model (sparse eigensolver) with those of the reduced model\n"
    "(dense), under the same boundary conditions: free, or with the DOFs of\n"
    "--fix removed from both (the model file's own constraints apply to both).\n"
    "Each full mode is paired by shape with a reduced mode expanded to the full\n"
    "mesh (u = T q): the pairs of highest MAC first, so that modes of close\n"
    "frequencies that cross, or a reduced mode that is missing, do not compare\n"
    "different shapes (for repeated frequencies, rigid-body modes included,\n"
    "the MAC is taken against the full modes of the group).  Prints mode, full\n"
    "Hz, reduced Hz, relative error, MAC and the reduced mode paired, marked *\n"
    "when its number differs and ! when the MAC is below 0.9.  By Rayleigh-Ritz\n"
    "the k-th reduced frequency is at or above the k-th full one.\n"
    "\n"
    CLI_MODEL_HELP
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
    const red_cb *cb;
    const cholmod_sparse *M;  /* the full model's M (n equations)    */
    size_t n;
    size_t nfull;            /* full modes computed                  */
    const double *lam_full;  /* nfull                                */
    size_t nrigid;
    unsigned char *bfixed;   /* nb: interface DOF fixed              */
    const double *Xf;        /* n x K full modes, zero in fixed rows */
    size_t *group;           /* K: first full mode of k's group of
                                equal frequencies                    */
} cmp_state;

/* Below this MAC a full mode has no counterpart among the reduced ones. */
#define MAC_LOW 0.9
/* Reduced modes searched for each pairing, as a multiple of K: a crossed
 * or missing mode is found among the next ones. */
enum { PAIR_SPAN = 2, UNPAIRED = -1 };

static double hz(double lambda) { return sqrt(fmax(lambda, 0.0)) / (2 * M_PI); }

/* Relative frequency error, NaN for a rigid-body mode. */
static double rel_err(const cmp_state *s, size_t k, double lam_red)
{
    if (k < s->nrigid) return NAN;
    return (hz(lam_red) - hz(s->lam_full[k])) / hz(s->lam_full[k]);
}

/* "reduced_index": the reduced mode (1 = lowest) paired with each full
 * mode, null when there is none. */
static void json_index(cli_json *j, const long *red, size_t K)
{
    cli_json_array(j, "reduced_index");
    for (size_t k = 0; k < K; k++) {
        if (red[k] == UNPAIRED) cli_json_num(j, NULL, NAN);
        else cli_json_int(j, NULL, red[k] + 1);
    }
    cli_json_array_end(j);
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

/* Pairs the K full modes with the nred reduced modes Q ((nu rows, leading
 * dimension nu) by mode shape: the reduced modes are expanded to the full
 * mesh (u = T q) and the score of (full k, reduced j) is the MAC of u_j
 * with k's group of equal frequencies (a repeated frequency's modes are
 * any basis of its space, so only the group's span is comparable).  Pairs
 * are taken greedily, the highest score first, so that crossed modes are
 * matched by shape; within a group the chosen reduced modes keep their
 * order.  red[k] is the reduced mode (UNPAIRED when there are fewer than
 * K) and mac[k] its score. */
static fx_code pair_modes(const cmp_state *s, const double *Q, size_t nu, size_t nred,
                          size_t K, long *red, double *mac, fx_ctx *ctx)
{
    const size_t n = s->n, nall = s->b->n, R = nred < PAIR_SPAN * K ? nred : PAIR_SPAN * K;
    for (size_t k = 0; k < K; k++) {
        red[k] = UNPAIRED;
        mac[k] = NAN;
    }
    if (R == 0) return FX_OK;
    double *q = fx_calloc(ctx, nall * R, sizeof *q), *U = fx_malloc(ctx, n * R, sizeof *U);
    double *MU = fx_malloc(ctx, n * R, sizeof *MU), *P = fx_malloc(ctx, K * R, sizeof *P);
    double *score = fx_malloc(ctx, K * R, sizeof *score);
    unsigned char *taken = fx_calloc(ctx, R, 1);
    fx_code rc = fx_ctx_code(ctx);
    if (rc) goto done;
    for (size_t j = 0; j < R; j++) memcpy(q + j * nall, Q + j * nu, nu * sizeof *q);
    if ((rc = red_cb_expand(s->cb, q, nall, R, U, n, ctx)) ||
        (rc = fx_sparse_mult(s->M, 0, 1.0, U, n, 0.0, MU, n, R, ctx)))
        goto done;
    fx_dense_gemm(1, 0, K, R, n, 1.0, s->Xf, n, MU, n, 0.0, P, K);
    for (size_t j = 0; j < R; j++) {
        double den = 0;
        for (size_t i = 0; i < n; i++) den += U[i + j * n] * MU[i + j * n];
        for (size_t k = 0; k < K; k++) {
            double num = 0;
            for (size_t i = s->group[k]; i < K && s->group[i] == s->group[k]; i++)
                num += P[i + j * K] * P[i + j * K];
            score[k + j * K] = den > 0 ? num / den : 0;
        }
    }
    const size_t npair = R < K ? R : K;
    for (size_t p = 0; p < npair; p++) {
        size_t bk = 0, bj = 0;
        double best = -1;
        for (size_t k = 0; k < K; k++) {
            if (red[k] != UNPAIRED) continue;
            for (size_t j = 0; j < R; j++)
                if (!taken[j] && score[k + j * K] > best) {
                    best = score[k + j * K];
                    bk = k;
                    bj = j;
                }
        }
        red[bk] = (long)bj;
        taken[bj] = 1;
    }
    /* Within a group the pairing is arbitrary: keep the reduced order. */
    for (size_t k = 0; k < K; k++)
        for (size_t i = k + 1; i < K && s->group[i] == s->group[k]; i++)
            if (red[i] != UNPAIRED && (red[k] == UNPAIRED || red[i] < red[k])) {
                const long t = red[k];
                red[k] = red[i];
                red[i] = t;
            }
    for (size_t k = 0; k < K; k++)
        if (red[k] != UNPAIRED) mac[k] = score[k + (size_t)red[k] * K];
done:
    free(q);
    free(U);
    free(MU);
    free(P);
    free(score);
    free(taken);
    return rc;
}

/* The sweep's |relative error| of each elastic mode against the mode count,
 * log scale (a mode without a counterpart at a count has no point there). */
static fx_code sweep_plot(const char *path, const cmp_state *s, const size_t *sweep,
                          size_t nsweep, const double *err, size_t K, fx_ctx *ctx)
{
    const size_t ns = K - s->nrigid;
    double *x = fx_malloc(ctx, nsweep, sizeof *x), *y = fx_malloc(ctx, ns * nsweep, sizeof *y);
    char(*label)[48] = fx_malloc(ctx, ns, sizeof *label);
    run_series *ser = fx_malloc(ctx, ns, sizeof *ser);
    fx_code rc = fx_ctx_code(ctx);
    if (!rc) {
        for (size_t i = 0; i < nsweep; i++) x[i] = (double)sweep[i];
        for (size_t m = 0; m < ns; m++) {
            const size_t k = s->nrigid + m;
            for (size_t i = 0; i < nsweep; i++) y[i + m * nsweep] = fabs(err[k + i * K]);
            snprintf(label[m], sizeof label[m], "mode %zu (%.4g Hz)", k + 1,
                     hz(s->lam_full[k]));
            ser[m] = (run_series){label[m], y + m * nsweep};
        }
        rc = run_svg_plot(path, "frequency error against fixed-interface modes",
                          "fixed-interface modes", "|relative frequency error|", x, nsweep,
                          ser, ns, 1, ctx);
    }
    free(x);
    free(y);
    free(label);
    free(ser);
    return rc;
}

int cmd_compare(int argc, char **argv)
{
    static const struct option opts[] = {
        CLI_OPT_INTERFACE, CLI_OPT_COUNT("modes"), CLI_OPT_JOINT, CLI_OPT_READ,
        {"fix", required_argument, NULL, 'x'},       {"compare", required_argument, NULL, 'k'},
        {"sweep", required_argument, NULL, 's'},     {"plot", required_argument, NULL, 'p'},
        CLI_COMMON_OPTIONS,                          {NULL, 0, NULL, 0}};
    cli_common co = {0};
    cli_model mo;
    cli_model_init(&mo);
    int help_shown = 0, c, h, usage = CLI_OK;
    const char *fix[MAXSPEC], *plot = NULL;
    size_t nfix = 0, sweep[MAXSWEEP], nsweep = 0;
    long kcmp = 0;
    int fix_interface = 0;
    optind = 1;
    while (!usage && (c = getopt_long(argc, argv, "i:n:k:" CLI_COMMON_SHORT, opts, NULL)) != -1) {
        if ((h = cli_model_option("compare", c, optarg, &mo))) {
            if (h < 0) usage = CLI_USAGE;
            continue;
        }
        switch (c) {
        case 'x':
            if (!strcmp(optarg, "interface")) fix_interface = 1;
            else if (nfix == MAXSPEC) usage = cli_usage_error("compare", "too many --fix");
            else fix[nfix++] = optarg;
            break;
        case 'k':
            if (cli_parse_count("compare", "--compare", optarg, &kcmp)) usage = CLI_USAGE;
            break;
        case 's':
            if (!parse_sweep(optarg, sweep, &nsweep))
                usage = cli_usage_error("compare", "--sweep: expected counts N1,N2,... (at "
                                        "most %d), got '%s'", MAXSWEEP, optarg);
            break;
        case 'p': plot = optarg; break;
        default:
            if (!cli_common_option(c, &co, &help_shown, help)) usage = cli_bad_option("compare");
        }
    }
    if (!usage && !help_shown && !(usage = cli_model_arg("compare", &mo, argc, argv))) {
        if ((usage = cli_model_mesh_only("compare", &mo, mo.path, 0,
                                         "--joint, --section, --dim, --step and --strict"))) {
        } else if (!mo.niface) usage = cli_usage_error("compare", "--interface is required");
        else if ((usage = cli_model_need_count("compare", &mo))) {
        } else if (plot && !nsweep) usage = cli_usage_error("compare", "--plot needs --sweep");
        else if (nsweep && mo.fmax_hz > 0)
            usage = cli_usage_error("compare", "--sweep needs -n, not --fmax");
    }
    if (usage || help_shown) {
        cli_model_free(&mo);
        return usage;
    }
    const char *path = mo.path;
    const long nmodes = mo.nmodes;
    const double fmax_hz = mo.fmax_hz;

    fx_ctx *ctx = fx_ctx_create();
    if (!ctx) {
        fprintf(stderr, "flexcms compare: out of memory\n");
        cli_model_free(&mo);
        return CLI_FAILED;
    }
    cli_common_apply(&co, ctx);
    int status = CLI_FAILED;
    fe_model *model = NULL;
    fe_system *sys = NULL;
    fx_idx *beq = NULL, *feq = NULL, *freeq = NULL;
    size_t nb = 0, nf = 0;
    red_cb *cb = NULL;
    cholmod_sparse *Kf = NULL, *Mf = NULL;
    eig_result *full = NULL;
    double *lam_r = NULL, *Q = NULL, *Xf = NULL, *err = NULL, *sweep_hz = NULL, *mac = NULL;
    long *red_idx = NULL;
    cmp_state s = {0};
    if (cli_model_load(&mo, path, NULL, NULL, NULL, 1, &model, &sys, ctx)) goto done;
    if (red_select_dofs(sys, mo.iface, mo.niface, "interface", &beq, &nb, ctx)) goto done;
    size_t nmax = nmodes > 0 ? (size_t)nmodes : 0;
    for (size_t i = 0; i < nsweep; i++) nmax = sweep[i] > nmax ? sweep[i] : nmax;
    const red_opts ro = {.nmodes = nmax, .fmax_hz = fmax_hz, .source = path};
    if (red_cb_create(&cb, sys, beq, nb, &ro, ctx)) goto done;
    const red_body *b = red_cb_body(cb);
    s.b = b;
    const size_t nmain = fmax_hz > 0 ? b->nm : (size_t)nmodes;

    /* The DOFs fixed in both models: interface DOFs only. */
    s.bfixed = fx_calloc(ctx, nb, 1);
    if (!s.bfixed) goto done;
    if (fix_interface) memset(s.bfixed, 1, nb);
    if (nfix) {
        if (red_select_dofs(sys, fix, nfix, "--fix", &feq, &nf, ctx)) goto done;
        for (size_t k = 0; k < nf; k++) {
            size_t p = 0;
            while (p < nb && beq[p] != feq[k]) p++;
            if (p == nb) {
                char dof[96];
                fe_system_describe_dof(sys, (size_t)feq[k], dof, sizeof dof);
                FX_FAIL(ctx, FX_EINVAL, "--fix: %s is not an interface DOF; compare fixes "
                        "the same DOFs in the full and the reduced model, so fixed DOFs "
                        "must be on the interface", dof);
                goto done;
            }
            s.bfixed[p] = 1;
        }
    }
    const size_t n = fe_system_ndof(sys);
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
    const cholmod_sparse *K0 = fe_system_K(sys), *M0 = fe_system_M(sys);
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
            fe_system_describe_dof(sys, (size_t)freeq[bad], dof, sizeof dof);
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

    /* Full modes on the full mesh and their groups of equal frequency (the
     * rigid-body modes are one group). */
    Xf = fx_calloc(ctx, n * K, sizeof *Xf);
    s.group = fx_malloc(ctx, K, sizeof *s.group);
    red_idx = fx_malloc(ctx, K * (nsweep + 1), sizeof *red_idx);
    mac = fx_malloc(ctx, K * (nsweep + 1), sizeof *mac);
    err = fx_malloc(ctx, K * (nsweep ? nsweep : 1), sizeof *err);
    sweep_hz = fx_malloc(ctx, K * (nsweep ? nsweep : 1), sizeof *sweep_hz);
    if (!Xf || !s.group || !red_idx || !mac || !err || !sweep_hz) goto done;
    for (size_t k = 0; k < K; k++)
        for (size_t i = 0; i < nfree; i++) Xf[freeq[i] + k * n] = full->X[i + k * nfree];
    const double lam1 = s.nrigid < s.nfull ? s.lam_full[s.nrigid] : 1.0;
    for (size_t k = 0; k < K; k++) {
        const int same = k > 0 && ((k < s.nrigid) ||
                                   (k > s.nrigid && fabs(s.lam_full[k] - s.lam_full[k - 1]) <=
                                                        1e-6 * fmax(s.lam_full[k], lam1)));
        s.group[k] = same ? s.group[k - 1] : k;
    }
    s.cb = cb;
    s.M = M0;
    s.n = n;
    s.Xf = Xf;
    if (pair_modes(&s, Q, nb + nmain, nred, K, red_idx, mac, ctx)) goto done;

    /* The sweep: the same reduction truncated to N modes (the nested bases
     * of Rayleigh-Ritz), paired by shape in the same way. */
    for (size_t i = 0; i < nsweep; i++) {
        double *lw = NULL, *Qw = NULL;
        size_t nw = 0;
        long *ri = red_idx + (i + 1) * K;
        if (red_body_modes(b, sweep[i], s.bfixed, &nw, &lw, &Qw, ctx) ||
            pair_modes(&s, Qw, nb + sweep[i], nw, K, ri, mac + (i + 1) * K, ctx)) {
            free(lw);
            free(Qw);
            goto done;
        }
        for (size_t k = 0; k < K; k++) {
            const int ok = ri[k] != UNPAIRED;
            sweep_hz[k + i * K] = ok ? hz(lw[ri[k]]) : NAN;
            err[k + i * K] = ok ? rel_err(&s, k, lw[ri[k]]) : NAN;
        }
        free(lw);
        free(Qw);
    }
    if (plot && sweep_plot(plot, &s, sweep, nsweep, err, K, ctx)) goto done;

    /* The main reduction's pairing: the reduced frequency of each full mode. */
    size_t nreord = 0, nlow = 0;
    double *rh = fx_malloc(ctx, K, sizeof *rh), *e0 = fx_malloc(ctx, K, sizeof *e0);
    if (!rh || !e0) {
        free(rh);
        free(e0);
        goto done;
    }
    for (size_t k = 0; k < K; k++) {
        rh[k] = hz(lam_r[red_idx[k]]);
        e0[k] = rel_err(&s, k, lam_r[red_idx[k]]);
        nreord += red_idx[k] != (long)k;
        nlow += !(mac[k] >= MAC_LOW);
    }
    if (co.json) {
        cli_json j;
        cli_json_begin(&j, stdout);
        cli_json_str(&j, "model", path);
        cli_json_int(&j, "ndof_full", (long long)n);
        cli_json_int(&j, "nb", (long long)nb);
        cli_json_int(&j, "fixed", (long long)nfixed);
        cli_json_int(&j, "nm", (long long)nmain);
        double *fh = fx_malloc(ctx, K, sizeof *fh);
        if (!fh) {
            free(rh);
            free(e0);
            goto done;
        }
        for (size_t k = 0; k < K; k++) fh[k] = hz(s.lam_full[k]);
        cli_json_nums(&j, "full_hz", fh, K);
        cli_json_nums(&j, "reduced_hz", rh, K);
        cli_json_nums(&j, "rel_error", e0, K);
        cli_json_nums(&j, "mac", mac, K);
        json_index(&j, red_idx, K);
        cli_json_int(&j, "reordered", (long long)nreord);
        cli_json_num(&j, "mac_low_below", MAC_LOW);
        cli_json_int(&j, "mac_low", (long long)nlow);
        cli_json_int(&j, "rigid_modes", (long long)s.nrigid);
        if (nsweep) {
            cli_json_array(&j, "sweep");
            for (size_t i = 0; i < nsweep; i++) {
                cli_json_object(&j, NULL);
                cli_json_int(&j, "n_modes", (long long)sweep[i]);
                cli_json_nums(&j, "reduced_hz", sweep_hz + i * K, K);
                cli_json_nums(&j, "rel_error", err + i * K, K);
                cli_json_nums(&j, "mac", mac + (i + 1) * K, K);
                json_index(&j, red_idx + (i + 1) * K, K);
                cli_json_object_end(&j);
            }
            cli_json_array_end(&j);
        }
        cli_json_timings(&j, ctx);
        cli_json_end(&j);
        free(fh);
    } else if (!co.quiet) {
        printf("%s: %zu DOFs (%zu fixed), interface %zu DOFs, %zu fixed-interface modes\n",
               path, n, nfixed, nb, nmain);
        printf("  mode        full Hz     reduced Hz   rel. error     MAC  reduced mode\n");
        for (size_t k = 0; k < K; k++) {
            printf("  %4zu  %13.6g  %13.6g  ", k + 1, hz(s.lam_full[k]), rh[k]);
            if (isnan(e0[k])) printf("   (rigid)  ");
            else printf("%11.3e  ", e0[k]);
            printf("%7.5f  %5ld%s%s\n", mac[k], red_idx[k] + 1,
                   red_idx[k] != (long)k ? " *" : "", mac[k] >= MAC_LOW ? "" : " !");
        }
        if (nreord)
            printf("  * paired by mode shape (MAC) with a reduced mode of another number: "
                   "the modes cross, or one is missing\n");
        if (nlow)
            printf("  ! MAC below %g: no reduced mode has this shape (add fixed-interface "
                   "modes or interface DOFs)\n", MAC_LOW);
        if (nsweep) {
            printf("  relative error by fixed-interface modes (! MAC below %g):\n  mode ",
                   MAC_LOW);
            for (size_t i = 0; i < nsweep; i++) printf(" %10zu ", sweep[i]);
            printf("\n");
            for (size_t k = s.nrigid; k < K; k++) {
                printf("  %4zu ", k + 1);
                for (size_t i = 0; i < nsweep; i++)
                    printf(" %10.3e%c", err[k + i * K],
                           mac[k + (i + 1) * K] >= MAC_LOW || isnan(err[k + i * K]) ? ' ' : '!');
                printf("\n");
            }
        }
        if (plot) printf("  plot written to %s\n", plot);
    }
    free(rh);
    free(e0);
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
    free(Xf);
    free(s.group);
    free(red_idx);
    free(err);
    free(sweep_hz);
    free(mac);
    fe_system_destroy(&sys, ctx);
    fe_model_destroy(&model);
    fx_ctx_destroy(&ctx);
    cli_model_free(&mo);
    return status;
}
