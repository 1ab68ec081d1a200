/* flexcms link: a URDF robot link made flexible from its own geometry
 * (docs/urdf.md, "Flexible links"): parses, calls dyn_urdf_link_make and
 * dyn_urdf_link_reduce, prints. */
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "cli_model.h"
#include "commands.h"
#include "flexcms/dyn.h"
#include "flexcms/io.h"
#include "red_cli.h"

static const char help[] =
    "Usage: flexcms link [OPTIONS] ROBOT.urdf LINK -o DIR (-n N | --fmax HZ | --deck-only)\n"
    "\n"
    "Makes link LINK of a URDF robot flexible from its own geometry (docs/urdf.md):\n"
    "its STL, checked closed, meshed by gmsh into tet10 in the link frame; each\n"
    "moving joint a centre node tied by RBE2 (or RBE3) to its bore, each link\n"
    "fixed to it a rigid attachment (its mass on a node tied to the surface); the\n"
    "density scaled to the URDF mass (a warning beyond 20%); reduced by\n"
    "Craig-Bampton, the joint nodes the interface.  Writes DIR/LINK.geo, .msh,\n"
    "the deck .inp (node set JOINTS: the interface) and the body .h5; prints the\n"
    "FE mass properties (the deck's mass matrix) against the URDF <inertial>.\n"
    "\n"
    "Options:\n"
    "  -o, --output DIR     the folder to write (created)\n"
    "  -n, --modes N        fixed-interface modes kept\n"
    "      --fmax HZ        or every fixed-interface mode below HZ\n"
    "      --size H         gmsh's largest element (default: diagonal / 10)\n"
    "      --mesh FILE      a tet10 mesh of the link (mesh coordinates), not gmsh\n"
    "      --material E=..,nu=..,rho=..\n"
    "                       the material before the density is scaled (default\n"
    "                       cast aluminium: E=70e9,nu=0.33,rho=2700)\n"
    "      --bore JOINT=RADIUS:HALF_LENGTH | JOINT=NSET\n"
    "                       joint JOINT's bore: the nodes within RADIUS of the\n"
    "                       axis and HALF_LENGTH of the origin along it, or a node\n"
    "                       set of --mesh (repeatable)\n"
    "      --tie rbe2|rbe3  how a bore is tied to its joint node: rigidly (rbe2,\n"
    "                       the default) or by its least-squares rigid fit (rbe3)\n"
    "      --name BASE      the files' name (default LINK);  --deck-only: no body\n"
    "      --gmsh PROGRAM   the gmsh to run (default gmsh)\n" CLI_PACKAGE_HELP CLI_COMMON_HELP;

enum { O_SIZE = 1200, O_MESH, O_MATERIAL, O_BORE, O_GMSH, O_TIE, O_NAME, O_DECK };

/* "E=..,nu=..,rho=.." into o. */
static int parse_material(const char *arg, dyn_urdf_link_opts *o)
{
    char *buf = strdup(arg), *save = NULL;
    int ok = buf != NULL;
    for (char *t = ok ? strtok_r(buf, ",", &save) : NULL; t && ok; t = strtok_r(NULL, ",", &save)) {
        char *eq = strchr(t, '=');
        double v;
        ok = eq && fx_parse_double(eq + 1, &v) && v > 0;
        if (!ok) break;
        *eq = '\0';
        if (!strcmp(t, "E")) o->E = v;
        else if (!strcmp(t, "nu") && v < 0.5) o->nu = v;
        else if (!strcmp(t, "rho")) o->rho = v;
        else ok = 0;
    }
    free(buf);
    return ok;
}

/* "JOINT=RADIUS:HALF" or "JOINT=NSET" appended to the bores. */
static int parse_bore(const char *arg, dyn_urdf_bore **bores, size_t *n)
{
    const char *eq = strchr(arg, '='), *colon = eq ? strchr(eq + 1, ':') : NULL;
    if (!eq || eq == arg || !eq[1]) return 0;
    dyn_urdf_bore b = {.nset = colon ? NULL : eq + 1};
    char *rs = colon ? strndup(eq + 1, (size_t)(colon - eq - 1)) : NULL;
    const int ok = !colon || (rs && fx_parse_double(rs, &b.radius) && b.radius > 0 &&
                              fx_parse_double(colon + 1, &b.half_length) && b.half_length > 0);
    free(rs);
    dyn_urdf_bore *v = ok ? realloc(*bores, (*n + 1) * sizeof *v) : NULL;
    if (v) *bores = v;
    if (!v || !(b.joint = strndup(arg, (size_t)(eq - arg)))) return 0;
    v[(*n)++] = b;
    return 1;
}

static void json_props(cli_json *j, const char *key, double m, const double c[3],
                       const double t[6])
{
    cli_json_object(j, key);
    cli_json_num(j, "mass", m);
    cli_json_nums(j, "centre", c, 3);
    cli_json_nums(j, "inertia", t, 6);
    cli_json_object_end(j);
}

static void print_text(const char *urdf, const char *lname, const dyn_urdf_link *l,
                       const dyn_urdf_link_fe *fe, const red_body *b, const char *body)
{
    printf("%s: link '%s': %zu tet10 elements, %zu nodes", urdf, lname, fe->nelem, fe->nnodes);
    if (b) printf(", %zu DOFs reduced to %zu -> %s\n", b->ndof_full, b->n, body);
    else printf(" -> %s\n", fe->deck);
    printf("  density %.6g kg/m^3: %g scaled by %.4g to the URDF mass\n", fe->rho,
           fe->rho_nominal, fe->factor);
    for (size_t k = 0; k < fe->niface; k++) {
        const dyn_urdf_link_iface *f = &fe->iface[k];
        if (f->fixed)
            printf("  fixed joint %s: link %s (%.6g kg) on node %ld at (%.6g, %.6g, %.6g), RBE2 "
                   "to %zu surface nodes within %.4g of the joint origin\n", f->joint, f->child,
                   f->mass, f->node, f->at[0], f->at[1], f->at[2], f->nnodes, f->radius);
        else
            printf("  joint %s: node %ld at (%.6g, %.6g, %.6g), %s to %zu bore nodes within "
                   "%.4g of the axis, %.4g of the origin\n", f->joint, f->node, f->xyz[0],
                   f->xyz[1], f->xyz[2], fe->tie == DYN_TIE_RBE3 ? "RBE3" : "RBE2", f->nnodes,
                   f->radius, f->half_length);
    }
    printf("  %-6s %12s %32s %s\n", "", "mass (kg)", "centre (m)",
           "inertia Ixx Iyy Izz Ixy Iyz Izx (kg m^2)");
    for (int r = 0; r < 2; r++) {
        const double m = r ? l->mass : fe->mass, *c = r ? l->com : fe->com;
        const double *t = r ? l->inertia : fe->inertia;
        printf("  %-6s %12.6g %10.6g %10.6g %10.6g ", r ? "URDF" : "FE", m, c[0], c[1], c[2]);
        for (int k = 0; k < 6; k++) printf(" %.5g", t[k]);
        printf("\n");
    }
    if (b && b->nm)
        printf("  fixed-interface modes %.6g .. %.6g Hz\n", b->freq_hz[0], b->freq_hz[b->nm - 1]);
}

static void print_json(const char *urdf, const char *lname, const dyn_urdf_link *l,
                       const dyn_urdf_link_fe *fe, const red_body *b, const char *body,
                       fx_ctx *ctx)
{
    static const char *const rule[4] = {"rule", "cylinder", "set", "pad"};
    cli_json j;
    cli_json_begin(&j, stdout);
    cli_json_str(&j, "urdf", urdf);
    cli_json_str(&j, "link", lname);
    cli_json_str(&j, "mesh", fe->mesh);
    cli_json_str(&j, "deck", fe->deck);
    if (b) cli_json_str(&j, "body", body);
    if (fe->size > 0) cli_json_num(&j, "size", fe->size);
    cli_json_int(&j, "nodes", (long long)fe->nnodes);
    cli_json_int(&j, "elements", (long long)fe->nelem);
    if (b) cli_json_int(&j, "ndof_full", (long long)b->ndof_full);
    cli_json_num(&j, "volume", fe->volume);
    cli_json_object(&j, "material");
    cli_json_num(&j, "E", fe->E);
    cli_json_num(&j, "nu", fe->nu);
    cli_json_num(&j, "rho_nominal", fe->rho_nominal);
    cli_json_num(&j, "rho", fe->rho);
    cli_json_num(&j, "density_factor", fe->factor);
    cli_json_object_end(&j);
    json_props(&j, "fe", fe->mass, fe->com, fe->inertia);
    json_props(&j, "urdf_inertial", l->mass, l->com, l->inertia);
    cli_json_str(&j, "tie", fe->tie == DYN_TIE_RBE3 ? "rbe3" : "rbe2");
    cli_json_array(&j, "joints");
    for (size_t k = 0; k < fe->niface; k++) {
        const dyn_urdf_link_iface *f = &fe->iface[k];
        cli_json_object(&j, NULL);
        cli_json_str(&j, "joint", f->joint);
        cli_json_int(&j, "node", f->node);
        cli_json_nums(&j, "origin", f->xyz, 3);
        cli_json_nums(&j, "axis", f->axis, 3);
        cli_json_str(&j, "bore", rule[f->rule]);
        cli_json_int(&j, "bore_nodes", (long long)f->nnodes);
        cli_json_num(&j, "radius", f->radius);
        cli_json_num(&j, "half_length", f->half_length);
        if (f->fixed) {   /* a rigid attachment */
            cli_json_str(&j, "link", f->child);
            cli_json_num(&j, "mass", f->mass);
            cli_json_nums(&j, "at", f->at, 3);
        }
        cli_json_object_end(&j);
    }
    cli_json_array_end(&j);
    if (b) {
        cli_json_nums(&j, "freq_hz", b->freq_hz, b->nm);
        red_cli_json_checks(&j, b);
    }
    cli_json_timings(&j, ctx);
    cli_json_end(&j);
}

int cmd_link(int argc, char **argv)
{
    static const struct option opts[] = {
        {"output", required_argument, NULL, 'o'},     CLI_OPT_COUNT("modes"),
        {"size", required_argument, NULL, O_SIZE},    {"mesh", required_argument, NULL, O_MESH},
        {"material", required_argument, NULL, O_MATERIAL},
        {"bore", required_argument, NULL, O_BORE},
        CLI_OPT_PACKAGE,
        {"gmsh", required_argument, NULL, O_GMSH},    {"tie", required_argument, NULL, O_TIE},
        {"name", required_argument, NULL, O_NAME},    {"deck-only", no_argument, NULL, O_DECK},
        CLI_COMMON_OPTIONS,                           {NULL, 0, NULL, 0}};
    cli_common co = {0};
    cli_model mo;
    cli_model_init(&mo);
    dyn_urdf_link_opts lo;
    dyn_urdf_link_opts_default(&lo);
    dyn_urdf_bore *bores = NULL;
    size_t nbore = 0, npkg = 0;
    const char **pkg = NULL;
    int help_shown = 0, c, h, usage = CLI_OK, deck_only = 0;
    optind = 1;
    while (!usage && (c = getopt_long(argc, argv, "o:n:" CLI_COMMON_SHORT, opts, NULL)) != -1) {
        if ((c == CLI_O_MODES || c == CLI_O_FMAX) && (h = cli_model_option("link", c, optarg,
                                                                          &mo))) {
            if (h < 0) usage = CLI_USAGE;
            continue;
        }
        switch (c) {
        case 'o': lo.dir = optarg; break;
        case O_SIZE:
            if (cli_parse_real("link", "--size", optarg, &lo.size)) usage = CLI_USAGE;
            else if (!(lo.size > 0)) usage = cli_usage_error("link", "--size must be positive");
            break;
        case O_MESH: lo.mesh = optarg; break;
        case O_GMSH: lo.gmsh = optarg; break;
        case O_NAME: lo.base = optarg; break;
        case O_DECK: deck_only = 1; break;
        case O_TIE:
            if (!strcmp(optarg, "rbe2") || !strcmp(optarg, "rbe3"))
                lo.tie = optarg[3] == '3' ? DYN_TIE_RBE3 : DYN_TIE_RBE2;
            else usage = cli_usage_error("link", "--tie: expected rbe2 or rbe3, got '%s'", optarg);
            break;
        case O_MATERIAL:
            if (!parse_material(optarg, &lo))
                usage = cli_usage_error("link", "--material: expected E=..,nu=..,rho=.. "
                                        "(positive, nu < 0.5), got '%s'", optarg);
            break;
        case O_BORE:
            if (!parse_bore(optarg, &bores, &nbore))
                usage = cli_usage_error("link", "--bore: expected JOINT=RADIUS:HALF_LENGTH "
                                        "(positive) or JOINT=NSET, got '%s'", optarg);
            break;
        case CLI_O_PACKAGE:
            if (!cli_package("link", optarg, &pkg, &npkg)) usage = CLI_USAGE;
            break;
        default:
            if (!cli_common_option(c, &co, &help_shown, help)) usage = cli_bad_option("link");
        }
    }
    if (!usage && !help_shown) {
        if (argc - optind != 2)
            usage = cli_usage_error("link", "expected ROBOT.urdf LINK, got %d arguments",
                                    argc - optind);
        else if (!lo.dir) usage = cli_usage_error("link", "-o DIR is required");
        else if (deck_only && (mo.nmodes >= 0 || mo.fmax_hz > 0))
            usage = cli_usage_error("link", "--deck-only makes no body: no -n or --fmax");
        else if (!deck_only) usage = cli_model_need_count("link", &mo);
    }
    int status = CLI_FAILED;
    fx_ctx *ctx = cli_start("link", usage, help_shown, &co, &status);
    dyn_urdf *u = NULL;
    dyn_urdf_link_fe fe = {0};
    red_body *b = NULL;
    char *body = NULL, *options = NULL;
    if (!ctx) goto free_args;
    lo.bore = bores;
    lo.nbore = nbore;
    const char *urdf = argv[optind], *lname = argv[optind + 1];
    size_t link = 0;
    if (dyn_urdf_read(urdf, npkg, pkg, &u, ctx)) goto done;
    while (link < dyn_urdf_nlinks(u) && strcmp(dyn_urdf_link_at(u, link)->name, lname)) link++;
    if (link == dyn_urdf_nlinks(u)) {
        FX_FAIL_IN(ctx, FX_EINVAL, urdf, 0, "no link '%s'", lname);
        goto done;
    }
    if (dyn_urdf_link_make(u, link, &lo, &fe, ctx)) goto done;
    if (!deck_only) {
        const size_t dl = strlen(fe.deck);
        if (!(options = red_cli_join(argc, argv, ctx)) ||
            !(body = fx_aprintf(ctx, "%.*s.h5", (int)(dl - 4), fe.deck)))
            goto done;
        const red_opts ro = {.nmodes = mo.nmodes > 0 ? (size_t)mo.nmodes : 0,
                             .fmax_hz = mo.fmax_hz, .source = fe.deck, .options = options,
                             .units = "m kg s N"};
        if (dyn_urdf_link_reduce(&fe, &ro, &b, ctx) || red_body_write(b, body, ctx)) goto done;
    }
    const dyn_urdf_link *l = dyn_urdf_link_at(u, link);
    if (co.json) {
        print_json(urdf, lname, l, &fe, b, body, ctx);
    } else if (!co.quiet) {
        print_text(urdf, lname, l, &fe, b, body);
        cli_print_timings(&co, ctx);
    }
    status = CLI_OK;
done:
    if (status != CLI_OK) status = cli_fail("link", ctx);
    red_body_destroy(&b);
    dyn_urdf_link_fe_free(&fe);
    dyn_urdf_destroy(&u);
    fx_ctx_destroy(&ctx);
free_args:
    free(body);
    free(options);
    for (size_t k = 0; k < nbore; k++) free((char *)bores[k].joint);
    free(bores);
    free(pkg);
    cli_model_free(&mo);
    return status;
}
