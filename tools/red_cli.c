/* Loading the model for flexcms reduce and flexcms compare. */
#include "red_cli.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

#include "cli.h"
#include "flexcms/io.h"

static fx_code add_joint(fe_model *m, const char *spec, fx_ctx *ctx)
{
    char buf[256];
    snprintf(buf, sizeof buf, "%s", spec);
    char *eq = strchr(buf, '=');
    if (!eq || eq == buf || !eq[1])
        return FX_FAIL(ctx, FX_EINVAL, "--joint '%s': expected NAME=RING_SET[:rbe2|rbe3]",
                       spec);
    *eq = '\0';
    char *ring = eq + 1, *kind = strchr(ring, ':');
    int rbe3 = 0;
    if (kind) {
        *kind++ = '\0';
        if (!strcmp(kind, "rbe3")) rbe3 = 1;
        else if (strcmp(kind, "rbe2"))
            return FX_FAIL(ctx, FX_EINVAL, "--joint '%s': coupling '%s' is not rbe2 or rbe3",
                           spec, kind);
    }
    long id = 0;
    fx_code rc = red_add_joint_node(m, buf, ring, rbe3, &id, ctx);
    if (!rc) fx_info(ctx, "joint %s: node %ld at the centre of ring %s (%s)", buf, id, ring,
                     rbe3 ? "RBE3" : "RBE2");
    return rc;
}

int red_cli_read_option(const char *cmd, int c, const char *arg, red_cli_read *rd)
{
    long dim;
    if (c == 'D') {
        if (!fx_parse_long(arg, &dim) || (dim != 2 && dim != 3)) {
            cli_usage_error(cmd, "--dim: expected 2 or 3, got '%s'", arg);
            return CLI_USAGE + 10;
        }
        rd->ro.dim = (int)dim;
        return 1;
    }
    if (c == 'T') {
        long step;
        if (!fx_parse_long(arg, &step) || step < 1 || step > 1000000) {
            cli_usage_error(cmd, "--step: expected a step number >= 1, got '%s'", arg);
            return CLI_USAGE + 10;
        }
        rd->ro.step = (int)step;
        return 1;
    }
    if (c == 'X') {
        rd->ro.strict = 1;
        return 1;
    }
    if (c != 'S') return 0;
    if (rd->ro.nassign == RED_CLI_MAX_ASSIGN) {
        cli_usage_error(cmd, "more than %d --section options", RED_CLI_MAX_ASSIGN);
        return CLI_USAGE + 10;
    }
    if (cli_parse_section(cmd, arg, &rd->assign[rd->ro.nassign], rd->groups[rd->ro.nassign],
                          sizeof rd->groups[0]))
        return CLI_USAGE + 10;
    rd->ro.nassign++;
    rd->ro.assign = rd->assign;
    return 1;
}

fx_code red_cli_load(const char *path, const fe_read_opts *ro, const char *geometry,
                     const char *const *joints, size_t njoints, red_cli_model *out,
                     fx_ctx *ctx)
{
    struct stat st;
    memset(out, 0, sizeof *out);
    fx_code rc;
    if (stat(path, &st) == 0 && S_ISDIR(st.st_mode)) {
        if (njoints)
            return FX_FAIL_IN(ctx, FX_EINVAL, path, 0, "--joint needs a mesh (couplings are "
                              "assembled with the elements), not a folder of matrices");
        if (geometry) {
            const fe_read_opts ro = {.mesh_only = 1};
            if ((rc = fe_model_read(geometry, &ro, &out->model, ctx))) return rc;
        }
        char k[4096], m[4096], d[4096];
        snprintf(k, sizeof k, "%s/K.mtx", path);
        snprintf(m, sizeof m, "%s/M.mtx", path);
        snprintf(d, sizeof d, "%s/dofs.txt", path);
        rc = fe_system_read_matrices(k, m, d, out->model, &out->sys, ctx);
    } else {
        if (geometry)
            return FX_FAIL_IN(ctx, FX_EINVAL, geometry, 0, "--geometry is for a folder of "
                              "matrices; %s is a model with its own nodes", path);
        if ((rc = fe_model_read(path, ro, &out->model, ctx))) return rc;
        for (size_t j = 0; j < njoints && !rc; j++) rc = add_joint(out->model, joints[j], ctx);
        const fe_assemble_opts ao = {.mass = FE_MASS_CONSISTENT};
        if (!rc) rc = fe_assemble(out->model, &ao, &out->sys, ctx);
    }
    if (rc) red_cli_model_free(out, ctx);
    return rc;
}

void red_cli_model_free(red_cli_model *m, fx_ctx *ctx)
{
    fe_system_destroy(&m->sys, ctx);
    fe_model_destroy(&m->model);
}

void red_cli_join(int argc, char **argv, char *buf, size_t size)
{
    size_t used = 0;
    buf[0] = '\0';
    for (int k = 0; k < argc && used + 1 < size; k++) {
        int w = snprintf(buf + used, size - used, "%s%s", k ? " " : "", argv[k]);
        if (w < 0) break;
        used += (size_t)w;
    }
}

void red_cli_print_sturm(const red_body *b)
{
    const double m = b->check_sturm_missed;
    if (b->nm == 0) return;
    if (isnan(m))
        printf("  fixed-interface modes not certified (no Sturm count; --certify)\n");
    else if (m == 0)
        printf("  fixed-interface modes certified: the Sturm count finds none missed\n");
    else
        printf("  fixed-interface modes NOT certified: the Sturm count finds %+.0f beyond "
               "those found\n", m);
}

void red_cli_json_checks(cli_json *j, const red_body *b)
{
    cli_json_object(j, "checks");
    cli_json_num(j, "rigid_residual", b->check_rigid_residual);
    cli_json_num(j, "rigid_repro", b->check_rigid_repro);
    cli_json_num(j, "mass_rel", b->check_mass_rel);
    cli_json_num(j, "com_rel", b->check_com_rel);
    cli_json_num(j, "inertia_rel", b->check_inertia_rel);
    cli_json_num(j, "ortho", b->check_ortho);
    cli_json_num(j, "sturm_missed", b->check_sturm_missed);
    cli_json_object_end(j);
}
