/* flexcms reduce: Craig-Bampton reduction of a link to a reduced-body file. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "commands.h"
#include "flexcms/io.h"
#include "cli_engine.h"
#include "cli_model.h"
#include "red_cli.h"

static const char help[] =
    "Usage: flexcms reduce [OPTIONS] MODEL --interface SPEC (-n N | --fmax HZ) -o BODY.h5\n"
    "\n"
    "Craig-Bampton reduction: constraint modes of the interface DOFs and\n"
    "fixed-interface normal modes, K_cb and M_cb, the inertia data the dynamics\n"
    "needs, and the checks (rigid-body residual, mass, centre of mass and\n"
    "inertia against the full model, mode orthogonality), written to one HDF5\n"
    "file (docs/body-file.md).\n"
    "\n"
    CLI_MODEL_HELP
    "\n"
    "SPEC is a comma-separated list of node sets and node ids, each optionally\n"
    "with components: JOINT_A (every active DOF of its nodes), JOINT_A:1,2,6 or\n"
    "JOINT_A:UX,UY,RZ, 17:126.  After ':' the following single digits 1..6 and\n"
    "names are components, so write node ids 1..6 before any ':' item or in\n"
    "another --interface.  The interface must restrain all rigid-body motion\n"
    "of the body; an interface that does not is refused with the node and\n"
    "component where the interior is free.\n"
    "\n"
    "Options:\n"
    "  -i, --interface SPEC   interface DOFs (repeatable)\n"
    "  -n, --modes N          fixed-interface modes; 0: Guyan (static) reduction\n"
    "      --fmax HZ          or every fixed-interface mode below HZ\n"
    "                         (commonly 1.5-2x the highest frequency of interest)\n"
    "  -o, --output BODY      the reduced-body file to write\n"
    "      --recover all|SET  store the rows of T at every DOF, or at the nodes\n"
    "                         of SET (same syntax as SPEC), for recovery\n"
    "      --gauge ELEM[:XI1,XI2,XI3]\n"
    "                         store strain and stress rows at a point of an\n"
    "                         element (natural coordinates, default 0,0,0;\n"
    "                         beams: XI1 along, XI2 XI3 the fibre offsets y z;\n"
    "                         shells: XI3 = +-1 the surfaces) (repeatable)\n"
    "      --gauge-at X,Y,Z[:XI1,XI2,XI3]  the same at the element whose centroid\n"
    "                         is nearest the point (meshes; repeatable)\n"
    "      --joint NAME=RING[:rbe2|rbe3]\n"
    "                         add a joint centre node at the centre of node set\n"
    "                         RING, tied to it by an RBE2 (default) or RBE3, as\n"
    "                         node set NAME (repeatable; meshes only)\n"
    "      --geometry MESH    node coordinates and sets for a set of matrices (a\n"
    "                         mesh or deck, read in the matrices' dimension)\n"
    CLI_SECTION_HELP
    "      --units TEXT       unit system to record, e.g. \"m kg s N\"\n"
    "      --certify          prove by a Sturm count (an LDL' factorization of\n"
    "                         K_ii - s M_ii) that no fixed-interface mode below\n"
    "                         the highest kept was missed.  Default: count only\n"
    "                         while the Cholesky factor of K_ii costs at most\n"
    "                         3e9 flops (a tet10 link of 31.5k DOFs costs\n"
    "                         3.5e9, of 66k 1.6e10); above, the output says the\n"
    "                         factor's flops and what --certify would cost\n"
    "                         (with MUMPS 1.6-2.4x the factorization's time)\n"
    "      --no-certify       never count\n" CLI_ENGINE_HELP CLI_COMMON_HELP;

enum { O_CERT = 1000, O_NOCERT, O_ENGINE };

static int parse_one(char *buf, long *elem, double xi[3])
{
    char *colon = strchr(buf, ':');
    xi[0] = xi[1] = xi[2] = 0;
    if (colon) {
        *colon = '\0';
        char *save = NULL;
        int k = 0;
        for (char *t = strtok_r(colon + 1, ",", &save); t; t = strtok_r(NULL, ",", &save)) {
            if (k == 3 || !fx_parse_double(t, &xi[k])) return 0;
            k++;
        }
        if (k != 3) return 0;
    }
    return fx_parse_long(buf, elem) && *elem > 0;
}

/* "X,Y,Z[:XI1,XI2,XI3]" into at[3] and xi[3] (NAN: the element's centre). */
static int parse_at(char *buf, double at[3], double xi[3])
{
    char *colon = strchr(buf, ':');
    xi[0] = xi[1] = xi[2] = NAN;
    if (colon) *colon = '\0';
    char *save = NULL;
    for (int part = 0; part < 1 + (colon != NULL); part++) {
        double *v = part ? xi : at;
        int k = 0;
        for (char *t = strtok_r(part ? colon + 1 : buf, ",", &save); t;
             t = strtok_r(NULL, ",", &save)) {
            if (k == 3 || !fx_parse_double(t, &v[k])) return 0;
            k++;
        }
        if (k != 3) return 0;
    }
    return 1;
}

/* "ELEM[:XI1,XI2,XI3]" (at: 0) or "X,Y,Z[:XI1,XI2,XI3]" (at: 1, the
 * element found once the model is read) into gauge *n of the arrays,
 * grown by one. */
static int parse_gauge(const char *arg, int at, long **gelem, double **gxi, double **gat,
                       size_t *n)
{
    long *ge = realloc(*gelem, (*n + 1) * sizeof *ge);
    if (ge) *gelem = ge;
    double *gx = realloc(*gxi, 3 * (*n + 1) * sizeof *gx);
    if (gx) *gxi = gx;
    double *ga = realloc(*gat, 3 * (*n + 1) * sizeof *ga);
    if (ga) *gat = ga;
    char *buf = malloc(strlen(arg) + 1);
    int ok = ge && gx && ga && buf;
    if (ok && at) {
        ge[*n] = 0;
        ok = parse_at(strcpy(buf, arg), ga + 3 * *n, gx + 3 * *n);
    } else if (ok) {
        ga[3 * *n] = NAN;
        ok = parse_one(strcpy(buf, arg), ge + *n, gx + 3 * *n);
    }
    free(buf);
    *n += ok;
    return ok;
}

/* The elements of the --gauge-at gauges: the nearest centroid's. */
static fx_code gauges_at(const fe_model *m, long *gelem, double *gxi, const double *gat,
                         size_t n, fx_ctx *ctx)
{
    for (size_t g = 0; g < n; g++) {
        if (isnan(gat[3 * g])) continue;
        if (!m)
            return FX_FAIL(ctx, FX_EINVAL, "--gauge-at: needs a mesh or deck, not matrices");
        double centre[3], xi[3];
        if (!(gelem[g] = fe_model_element_nearest(m, gat + 3 * g, centre, xi)))
            return FX_FAIL(ctx, FX_EINVAL, "--gauge-at: the model has no elements");
        if (isnan(gxi[3 * g])) memcpy(gxi + 3 * g, xi, sizeof xi);
    }
    return FX_OK;
}

int cmd_reduce(int argc, char **argv)
{
    static const struct option opts[] = {
        CLI_OPT_INTERFACE, CLI_OPT_COUNT("modes"), CLI_OPT_JOINT, CLI_OPT_READ,
        {"output", required_argument, NULL, 'o'},  {"recover", required_argument, NULL, 'r'},
        {"gauge", required_argument, NULL, 'G'},   {"gauge-at", required_argument, NULL, 'A'},
        {"units", required_argument, NULL, 'u'},
        {"certify", no_argument, NULL, O_CERT},    {"no-certify", no_argument, NULL, O_NOCERT},
        {"engine", required_argument, NULL, O_ENGINE},
        CLI_COMMON_OPTIONS,                        {NULL, 0, NULL, 0}};
    cli_common co = {0};
    cli_model mo;
    cli_model_init(&mo);
    int help_shown = 0, c, h, usage = CLI_OK;
    const char *out = NULL, *recover = NULL;
    long *gelem = NULL;
    double *gxi = NULL, *gat = NULL;
    size_t ngauge = 0;
    const char *units = "", *engine = NULL;
    const eig_engine *eng = NULL;
    int certify = 0;
    optind = 1;
    while (!usage && (c = getopt_long(argc, argv, "i:n:o:" CLI_COMMON_SHORT, opts, NULL)) != -1) {
        if ((h = cli_model_option("reduce", c, optarg, &mo))) {
            if (h < 0) usage = CLI_USAGE;
            continue;
        }
        switch (c) {
        case 'o': out = optarg; break;
        case 'r': recover = optarg; break;
        case 'G':
            if (!parse_gauge(optarg, 0, &gelem, &gxi, &gat, &ngauge))
                usage = cli_usage_error("reduce", "--gauge: expected ELEM or ELEM:XI1,XI2,XI3, "
                                        "got '%s'", optarg);
            break;
        case 'A':
            if (!parse_gauge(optarg, 1, &gelem, &gxi, &gat, &ngauge))
                usage = cli_usage_error("reduce", "--gauge-at: expected X,Y,Z or "
                                        "X,Y,Z:XI1,XI2,XI3, got '%s'", optarg);
            break;
        case 'u': units = optarg; break;
        case O_CERT: certify = 1; break;
        case O_NOCERT: certify = -1; break;
        case O_ENGINE: engine = optarg; break;
        default:
            if (!cli_common_option(c, &co, &help_shown, help)) usage = cli_bad_option("reduce");
        }
    }
    if (!usage && !help_shown && !(usage = cli_model_arg("reduce", &mo, argc, argv))) {
        if ((usage = cli_model_mesh_only("reduce", &mo, mo.path, 0,
                                         "--joint, --section, --dim, --step and --strict"))) {
        } else if (!mo.niface) usage = cli_usage_error("reduce", "--interface is required");
        else if (!(usage = cli_model_need_count("reduce", &mo)) && !out)
            usage = cli_usage_error("reduce", "-o BODY is required");
        if (!usage) usage = cli_engine_resolve("reduce", engine, &eng);
    }
    if (usage || help_shown) {
        free(gelem);
        free(gxi);
        free(gat);
        cli_model_free(&mo);
        return usage;
    }
    const char *path = mo.path;

    fx_ctx *ctx = fx_ctx_create();
    if (!ctx) {
        fprintf(stderr, "flexcms reduce: out of memory\n");
        free(gelem);
        free(gxi);
        free(gat);
        cli_model_free(&mo);
        return CLI_FAILED;
    }
    cli_common_apply(&co, ctx);
    int status = CLI_FAILED;
    fe_model *model = NULL;
    fe_system *sys = NULL;
    fx_idx *beq = NULL, *rec = NULL;
    size_t nb = 0, nrec = 0;
    red_cb *cb = NULL;
    char *options = red_cli_join(argc, argv, ctx);
    /* an output that cannot be written fails now, not after the reduction */
    if (!options || fx_check_writable(out, ctx) ||
        cli_model_load(&mo, path, NULL, NULL, NULL, 1, &model, &sys, ctx) ||
        gauges_at(model, gelem, gxi, gat, ngauge, ctx))
        goto done;
    if (red_select_dofs(sys, mo.iface, mo.niface, "interface", &beq, &nb, ctx)) goto done;
    if (recover && red_select_all_dofs(sys, &recover, 1, "--recover", &rec, &nrec, ctx))
        goto done;
    const red_opts ro = {.nmodes = mo.nmodes > 0 ? (size_t)mo.nmodes : 0, .fmax_hz = mo.fmax_hz,
                         .rec = rec, .nrec = nrec, .gauge_elem = gelem, .gauge_xi = gxi,
                         .ngauge = ngauge, .source = path, .options = options,
                         .units = units, .certify = certify, .engine = eng};
    if (red_cb_create(&cb, sys, beq, nb, &ro, ctx)) goto done;
    const red_body *b = red_cb_body(cb);
    const double t0 = fx_wtime();
    if (red_body_write(b, out, ctx)) goto done;
    fx_timing_add(ctx, "write", fx_wtime() - t0);
    const double worst = fmax(fmax(b->check_rigid_residual, b->check_mass_rel),
                              fmax(b->check_inertia_rel, b->check_ortho));
    if (worst > 1e-8)
        fx_warn(ctx, "a reduction check is above 1e-8 (%.2g): see 'flexcms info %s'", worst,
                out);
    if (b->check_sturm_missed != 0 && !isnan(b->check_sturm_missed))
        fx_warn(ctx, "the Sturm count finds %+.0f fixed-interface modes below the highest "
                "kept beyond those found: the reduced body is not the one asked for",
                b->check_sturm_missed);
    if (co.json) {
        cli_json j;
        cli_json_begin(&j, stdout);
        cli_json_str(&j, "model", path);
        cli_json_str(&j, "body", out);
        cli_json_int(&j, "ndof_full", (long long)b->ndof_full);
        cli_json_int(&j, "nb", (long long)b->nb);
        cli_json_int(&j, "ninterface_nodes", (long long)b->ninode);
        cli_json_int(&j, "nm", (long long)b->nm);
        cli_json_nums(&j, "freq_hz", b->freq_hz, b->nm);
        cli_json_num(&j, "mass", b->mass);
        cli_json_int(&j, "recovery_rows", (long long)b->nrec);
        cli_json_int(&j, "gauges", (long long)b->ngauge);
        red_cli_json_checks(&j, b);
        cli_json_num(&j, "factor_flops", red_cb_factor_flops(cb));
        cli_json_timings(&j, ctx);
        cli_json_int(&j, "peak_rss_bytes", (long long)fx_peak_rss());
        cli_json_end(&j);
    } else if (!co.quiet) {
        printf("%s: %zu DOFs reduced to %zu (%zu interface DOFs on %zu nodes, %zu modes) -> %s\n",
               path, b->ndof_full, b->n, b->nb, b->ninode, b->nm, out);
        if (b->nm)
            printf("  fixed-interface modes %.6g .. %.6g Hz\n", b->freq_hz[0],
                   b->freq_hz[b->nm - 1]);
        printf("  checks: rigid-body %.2g, mass %.2g, centre %.2g, inertia %.2g, "
               "orthogonality %.2g\n", b->check_rigid_residual, b->check_mass_rel,
               b->check_com_rel, b->check_inertia_rel, b->check_ortho);
        red_cli_print_sturm(b, cb, certify, cli_timing(ctx, "factorization"));
        cli_print_timings(&co, ctx);
    }
    status = CLI_OK;
done:
    if (status != CLI_OK) status = cli_fail("reduce", ctx);
    free(gelem);
    free(gxi);
    free(gat);
    red_cb_destroy(&cb, ctx);
    free(options);
    free(beq);
    free(rec);
    fe_system_destroy(&sys, ctx);
    fe_model_destroy(&model);
    fx_ctx_destroy(&ctx);
    cli_model_free(&mo);
    return status;
}
