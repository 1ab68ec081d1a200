/* The model options of flexcms modes, reduce and compare (cli_model.h). */
#include "cli_model.h"

#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "flexcms/io.h"
#include "flexcms/reduce.h"

void cli_model_init(cli_model *mo)
{
    memset(mo, 0, sizeof *mo);
    mo->nmodes = -1;
}

void cli_model_free(cli_model *mo)
{
    for (size_t k = 0; k < mo->ro.nassign; k++) free(mo->group[k]);
    free(mo->assign);
    free(mo->group);
    free(mo->joint);
    free(mo->iface);
    cli_model_init(mo);
}

int cli_push(const char *cmd, const char ***list, size_t *n, const char *arg)
{
    const char **v = realloc(*list, (*n + 1) * sizeof *v);
    if (!v) {
        cli_usage_error(cmd, "out of memory");
        return 0;
    }
    v[(*n)++] = arg;
    *list = v;
    return 1;
}

int cli_package(const char *cmd, const char *arg, const char ***list, size_t *n)
{
    const char *eq = strchr(arg, '=');
    if (!eq || eq == arg || !eq[1]) {
        cli_usage_error(cmd, "--package: expected NAME=DIR, got '%s'", arg);
        return 0;
    }
    return cli_push(cmd, list, n, arg);
}

int cli_parse_counts(const char *cmd, const char *opt, const char *arg, size_t **v, size_t *n)
{
    size_t cap = 1;
    for (const char *c = arg; *c; c++) cap += *c == ',';
    char *buf = malloc(strlen(arg) + 1);
    *v = malloc(cap * sizeof **v);
    *n = 0;
    int ok = buf && *v;
    if (ok) strcpy(buf, arg);
    char *save = NULL;
    for (char *t = ok ? strtok_r(buf, ",", &save) : NULL; ok && t; t = strtok_r(NULL, ",", &save)) {
        long x;
        if (!(ok = fx_parse_long(t, &x) && x >= 0)) break;
        (*v)[(*n)++] = (size_t)x;
    }
    free(buf);
    if (ok && *n) return 1;
    free(*v);
    *v = NULL;
    *n = 0;
    cli_usage_error(cmd, "%s: expected counts N1,N2,..., got '%s'", opt, arg);
    return 0;
}

fx_ctx *cli_start(const char *cmd, int usage, int help_shown, const cli_common *co,
                  int *status)
{
    *status = usage ? usage : help_shown ? CLI_OK : CLI_FAILED;
    fx_ctx *ctx = usage || help_shown ? NULL : fx_ctx_create();
    if (ctx) cli_common_apply(co, ctx);
    else if (*status == CLI_FAILED) fprintf(stderr, "flexcms %s: out of memory\n", cmd);
    return ctx;
}

int cli_parse_lumped(const char *cmd, const char *arg, fe_mass_kind *mass)
{
    if (!arg || !strcmp(arg, "hrz")) *mass = FE_MASS_HRZ;
    else if (!strcmp(arg, "rowsum")) *mass = FE_MASS_ROWSUM;
    else {
        cli_usage_error(cmd, "--lumped: expected hrz or rowsum, got '%s'", arg);
        return 0;
    }
    return 1;
}

static int add_section(const char *cmd, const char *arg, cli_model *mo)
{
    const size_t k = mo->ro.nassign;
    fe_group_assign *a = realloc(mo->assign, (k + 1) * sizeof *a);
    if (a) mo->assign = a;
    char **g = realloc(mo->group, (k + 1) * sizeof *g);
    if (g) mo->group = g;
    char *name = malloc(strlen(arg) + 1);
    if (!a || !g || !name) {
        free(name);
        cli_usage_error(cmd, "out of memory");
        return -1;
    }
    if (cli_parse_section(cmd, arg, &mo->assign[k], name, strlen(arg) + 1)) {
        free(name);
        return -1;
    }
    mo->group[k] = name;
    mo->ro.nassign = k + 1;
    mo->ro.assign = mo->assign;
    /* the assignments point into mo->group: keep them after a realloc */
    for (size_t i = 0; i <= k; i++) mo->assign[i].elset = mo->group[i];
    return 1;
}

int cli_model_option(const char *cmd, int c, const char *arg, cli_model *mo)
{
    long v;
    switch (c) {
    case CLI_O_INTERFACE: return cli_push(cmd, &mo->iface, &mo->niface, arg) ? 1 : -1;
    case CLI_O_JOINT: return cli_push(cmd, &mo->joint, &mo->njoint, arg) ? 1 : -1;
    case CLI_O_GEOMETRY: mo->geometry = arg; return 1;
    case CLI_O_SECTION: return add_section(cmd, arg, mo);
    case CLI_O_MODES:
        if (!fx_parse_long(arg, &mo->nmodes) || mo->nmodes < 0) {
            cli_usage_error(cmd, "-n: expected a count >= 0, got '%s'", arg);
            return -1;
        }
        return 1;
    case CLI_O_FMAX:
        if (cli_parse_real(cmd, "--fmax", arg, &mo->fmax_hz)) return -1;
        if (!(mo->fmax_hz > 0)) {
            cli_usage_error(cmd, "--fmax must be positive");
            return -1;
        }
        return 1;
    case CLI_O_STEP:
        if (!fx_parse_long(arg, &v) || v < 1 || v > 1000000) {
            cli_usage_error(cmd, "--step: expected a step number >= 1, got '%s'", arg);
            return -1;
        }
        mo->ro.step = (int)v;
        return 1;
    case CLI_O_STRICT: mo->ro.strict = 1; return 1;
    case CLI_O_DIM:
        if (!fx_parse_long(arg, &v) || (v != 2 && v != 3)) {
            cli_usage_error(cmd, "--dim: expected 2 or 3, got '%s'", arg);
            return -1;
        }
        mo->ro.dim = (int)v;
        return 1;
    default: return 0;
    }
}

int cli_model_arg(const char *cmd, cli_model *mo, int argc, char **argv)
{
    if (argc - optind != 1)
        return cli_usage_error(cmd, "expected one MODEL, got %d arguments", argc - optind);
    mo->path = argv[optind];
    return CLI_OK;
}

int cli_model_mesh_only(const char *cmd, const cli_model *mo, const char *path, int other,
                        const char *names)
{
    if ((other || mo->ro.nassign || mo->ro.dim || mo->ro.step || mo->ro.strict || mo->njoint) &&
        fe_path_kind(path) == FE_SOURCE_MATRICES)
        return cli_usage_error(cmd, "%s apply to meshes; %s is a set of matrices", names, path);
    return CLI_OK;
}

int cli_model_need_count(const char *cmd, const cli_model *mo)
{
    if ((mo->nmodes < 0) == (mo->fmax_hz == 0))
        return cli_usage_error(cmd, "give exactly one of -n N and --fmax HZ");
    return CLI_OK;
}

/* --joint NAME=RING[:rbe2|rbe3]: a joint centre node tied to node set RING. */
static fx_code add_joint(fe_model *m, const char *spec, fx_ctx *ctx)
{
    const char *eq = strchr(spec, '=');
    if (!eq || eq == spec || !eq[1])
        return FX_FAIL(ctx, FX_EINVAL, "--joint '%s': expected NAME=RING_SET[:rbe2|rbe3]",
                       spec);
    char *name = fx_malloc(ctx, strlen(spec) + 1, 1);
    if (!name) return fx_ctx_code(ctx);
    strcpy(name, spec);
    char *ring = name + (eq - spec) + 1, *kind = strchr(ring, ':');
    ring[-1] = '\0';
    int rbe3 = 0;
    fx_code rc = FX_OK;
    if (kind) {
        *kind++ = '\0';
        if (!strcmp(kind, "rbe3")) rbe3 = 1;
        else if (strcmp(kind, "rbe2"))
            rc = FX_FAIL(ctx, FX_EINVAL, "--joint '%s': coupling '%s' is not rbe2 or rbe3",
                         spec, kind);
    }
    long id = 0;
    if (!rc && !(rc = red_add_joint_node(m, name, ring, rbe3, &id, ctx)))
        fx_info(ctx, "joint %s: node %ld at the centre of ring %s (%s)", name, id, ring,
                rbe3 ? "RBE3" : "RBE2");
    free(name);
    return rc;
}

static fx_code add_joints(fe_model *m, void *user, fx_ctx *ctx)
{
    const cli_model *mo = user;
    fx_code rc = FX_OK;
    for (size_t j = 0; j < mo->njoint && !rc; j++) rc = add_joint(m, mo->joint[j], ctx);
    return rc;
}

fx_code cli_model_load(const cli_model *mo, const char *path, const fe_assemble_opts *ao,
                       const char *mass, const char *dofs, int need_map, fe_model **model,
                       fe_system **sys, fx_ctx *ctx)
{
    const fe_load_opts lo = {.read = &mo->ro, .assemble = ao, .mass = mass, .dofs = dofs,
                             .geometry = mo->geometry, .need_dof_map = need_map,
                             .prepare = mo->njoint ? add_joints : NULL, .user = (void *)mo,
                             .prepare_what = "joints (--joint)"};
    return fe_system_load(path, &lo, model, sys, ctx);
}
