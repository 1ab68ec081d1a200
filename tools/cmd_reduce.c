/* flexcms reduce: Craig-Bampton reduction of a link to a reduced-body file. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "commands.h"
#include "flexcms/io.h"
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
    "MODEL is a mesh or deck (.inp, .msh, .unv) or a folder with K.mtx, M.mtx\n"
    "and dofs.txt (Matrix Market K and M; one 'node component' line per equation).\n"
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
    "      --joint NAME=RING[:rbe2|rbe3]\n"
    "                         add a joint centre node at the centre of node set\n"
    "                         RING, tied to it by an RBE2 (default) or RBE3, as\n"
    "                         node set NAME (repeatable; meshes only)\n"
    "      --geometry MESH    node coordinates for a folder of matrices\n" CLI_SECTION_HELP
    "      --units TEXT       unit system to record, e.g. \"m kg s N\"\n"
    "      --certify          prove by a Sturm count (an LDL' factorization of\n"
    "                         K_ii - s M_ii) that no fixed-interface mode below\n"
    "                         the highest kept was missed (default: only when\n"
    "                         that factorization is cheap, up to about 100k\n"
    "                         DOFs; at 1M DOFs it costs half the reduction)\n"
    "      --no-certify       never count\n" CLI_COMMON_HELP;

enum { O_CERT = 1000, O_NOCERT };

enum { MAXSPEC = 64, MAXGAUGE = 1024 };

/* "ELEM[:XI1,XI2,XI3]" */
static int parse_gauge(const char *arg, long *elem, double xi[3])
{
    char buf[256];
    snprintf(buf, sizeof buf, "%s", arg);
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

int cmd_reduce(int argc, char **argv)
{
    static const struct option opts[] = {
        {"interface", required_argument, NULL, 'i'}, {"modes", required_argument, NULL, 'n'},
        {"fmax", required_argument, NULL, 'f'},      {"output", required_argument, NULL, 'o'},
        {"recover", required_argument, NULL, 'r'},   {"joint", required_argument, NULL, 'j'},
        {"gauge", required_argument, NULL, 'G'},
        RED_CLI_READ_OPTIONS,
        {"geometry", required_argument, NULL, 'g'},  {"units", required_argument, NULL, 'u'},
        {"certify", no_argument, NULL, O_CERT},      {"no-certify", no_argument, NULL, O_NOCERT},
        CLI_COMMON_OPTIONS,                          {NULL, 0, NULL, 0}};
    cli_common co = {0};
    red_cli_read rd = {0};
    int help_shown = 0, c;
    const char *spec[MAXSPEC], *joints[MAXSPEC], *out = NULL, *recover = NULL;
    static long gelem[MAXGAUGE];
    static double gxi[3 * MAXGAUGE];
    size_t ngauge = 0;
    const char *geometry = NULL, *units = "";
    size_t nspec = 0, njoints = 0;
    long nmodes = -1;
    double fmax_hz = 0;
    int certify = 0;
    optind = 1;
    while ((c = getopt_long(argc, argv, "i:n:o:" CLI_COMMON_SHORT, opts, NULL)) != -1) {
        switch (c) {
        case 'i':
            if (nspec == MAXSPEC) return cli_usage_error("reduce", "too many --interface");
            spec[nspec++] = optarg;
            break;
        case 'n':
            if (!fx_parse_long(optarg, &nmodes) || nmodes < 0)
                return cli_usage_error("reduce", "-n: expected a count >= 0, got '%s'", optarg);
            break;
        case 'f':
            if (cli_parse_real("reduce", "--fmax", optarg, &fmax_hz)) return CLI_USAGE;
            if (!(fmax_hz > 0)) return cli_usage_error("reduce", "--fmax must be positive");
            break;
        case 'o': out = optarg; break;
        case 'r': recover = optarg; break;
        case 'G':
            if (ngauge == MAXGAUGE) return cli_usage_error("reduce", "too many --gauge");
            if (!parse_gauge(optarg, &gelem[ngauge], gxi + 3 * ngauge))
                return cli_usage_error("reduce", "--gauge: expected ELEM or ELEM:XI1,XI2,XI3, "
                                       "got '%s'", optarg);
            ngauge++;
            break;
        case 'j':
            if (njoints == MAXSPEC) return cli_usage_error("reduce", "too many --joint");
            joints[njoints++] = optarg;
            break;
        case 'g': geometry = optarg; break;
        case 'u': units = optarg; break;
        case O_CERT: certify = 1; break;
        case O_NOCERT: certify = -1; break;
        default: {
            int h = red_cli_read_option("reduce", c, optarg, &rd);
            if (h > 1) return CLI_USAGE;
            if (!h && !cli_common_option(c, &co, &help_shown, help))
                return cli_bad_option("reduce");
        }
        }
    }
    if (help_shown) return CLI_OK;
    if (argc - optind != 1)
        return cli_usage_error("reduce", "expected one MODEL, got %d arguments", argc - optind);
    if (!nspec) return cli_usage_error("reduce", "--interface is required");
    if ((nmodes < 0) == (fmax_hz == 0))
        return cli_usage_error("reduce", "give exactly one of -n N and --fmax HZ");
    if (!out) return cli_usage_error("reduce", "-o BODY is required");
    const char *path = argv[optind];

    fx_ctx *ctx = fx_ctx_create();
    if (!ctx) {
        fprintf(stderr, "flexcms reduce: out of memory\n");
        return CLI_FAILED;
    }
    cli_common_apply(&co, ctx);
    int status = CLI_FAILED;
    red_cli_model m = {0};
    fx_idx *beq = NULL, *rec = NULL;
    size_t nb = 0, nrec = 0;
    red_cb *cb = NULL;
    char options[256];
    red_cli_join(argc, argv, options, sizeof options);
    double t0 = fx_wtime();
    if (red_cli_load(path, &rd.ro, geometry, joints, njoints, &m, ctx)) goto done;
    fx_timing_add(ctx, "model", fx_wtime() - t0);
    if (red_select_dofs(m.sys, spec, nspec, "interface", &beq, &nb, ctx)) goto done;
    if (recover && red_select_all_dofs(m.sys, &recover, 1, "--recover", &rec, &nrec, ctx))
        goto done;
    const red_opts ro = {.nmodes = nmodes > 0 ? (size_t)nmodes : 0, .fmax_hz = fmax_hz,
                         .rec = rec, .nrec = nrec, .gauge_elem = gelem, .gauge_xi = gxi,
                         .ngauge = ngauge, .source = path, .options = options,
                         .units = units, .certify = certify};
    if (red_cb_create(&cb, m.sys, beq, nb, &ro, ctx)) goto done;
    const red_body *b = red_cb_body(cb);
    t0 = fx_wtime();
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
        red_cli_print_sturm(b);
        cli_print_timings(stdout, ctx);
        printf("  peak memory %.1f MiB\n", (double)fx_peak_rss() / 1048576.0);
    }
    status = CLI_OK;
done:
    if (status != CLI_OK) status = cli_fail("reduce", ctx);
    red_cb_destroy(&cb, ctx);
    free(beq);
    free(rec);
    red_cli_model_free(&m, ctx);
    fx_ctx_destroy(&ctx);
    return status;
}
