/* A flexible link's files from the robot's geometry (docs/urdf.md,
 * "Flexible links"): the link's STL checked closed and meshed by gmsh into
 * tet10 (or a given mesh), the deck in the link frame (dyn_urdf_link_deck),
 * and its Craig-Bampton reduction with the joint nodes as the interface. */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "dyn_impl.h"

/* A folder to write into: created if missing, refused when not a folder. */
static fx_code make_dir(const char *path, fx_ctx *ctx)
{
    struct stat sb;
    if (mkdir(path, 0777) && errno != EEXIST)
        return FX_FAIL_IN(ctx, FX_EIO, path, 0, "cannot create the folder: %s", strerror(errno));
    if (stat(path, &sb) || !S_ISDIR(sb.st_mode))
        return FX_FAIL_IN(ctx, FX_EIO, path, 0, "is not a folder");
    return FX_OK;
}

/* Every --bore names a joint of the robot. */
static fx_code check_bores(const dyn_urdf *u, const dyn_urdf_link_opts *o, fx_ctx *ctx)
{
    for (size_t b = 0; b < o->nbore; b++) {
        size_t k = 0;
        while (k < dyn_urdf_njoints(u) && strcmp(dyn_urdf_joint_at(u, k)->name, o->bore[b].joint))
            k++;
        if (k == dyn_urdf_njoints(u))
            return FX_FAIL(ctx, FX_EINVAL, "bore of joint '%s': %s has no joint '%s'",
                           o->bore[b].joint, dyn__urdf_path(u), o->bore[b].joint);
    }
    return FX_OK;
}

/* gmsh of the link's STL into msh, checked closed first (refused naming an
 * open edge); the element size in the STL's own units. */
static fx_code mesh_link(const dyn_urdf *u, size_t link, const dyn_urdf_link_opts *o,
                         const char *geo, const char *msh, const char *log,
                         dyn_urdf_link_fe *out, fx_ctx *ctx)
{
    const dyn_urdf_link *l = dyn_urdf_link_at(u, link);
    const char *stl;
    fe_stl_props sp;
    if (dyn_urdf_link_mesh(u, link, &stl, ctx) || fe_stl_read(stl, l->mesh_scale[0], &sp, ctx))
        return fx_ctx_code(ctx);
    double size = o->size;
    if (size == 0.0) {
        double d2 = 0.0;
        for (int a = 0; a < 3; a++) d2 += (sp.hi[a] - sp.lo[a]) * (sp.hi[a] - sp.lo[a]);
        size = 0.1 * sqrt(d2);
    }
    out->size = size;
    return fe_stl_mesh(o->gmsh ? o->gmsh : "gmsh", stl, size / l->mesh_scale[0], geo, msh, log,
                       ctx);
}

fx_code dyn_urdf_link_make(const dyn_urdf *u, size_t link, const dyn_urdf_link_opts *o,
                           dyn_urdf_link_fe *out, fx_ctx *ctx)
{
    memset(out, 0, sizeof *out);
    const dyn_urdf_link *l = dyn_urdf_link_at(u, link);
    const char *base = o->base ? o->base : l->name;
    /* the files stay inside dir whatever the link is called */
    if (!base[0] || base[0] == '.' || strchr(base, '/'))
        return FX_FAIL_IN(ctx, FX_EINVAL, dyn__urdf_path(u), l->line, "<link>: '%s' cannot "
                          "name the link's files (empty, a leading dot or a '/'): give another "
                          "name for them", base);
    if (check_bores(u, o, ctx) || dyn_urdf_link_check_flexible(u, link, ctx) ||
        make_dir(o->dir, ctx))
        return fx_ctx_code(ctx);
    char *geo = fx_aprintf(ctx, "%s/%s.geo", o->dir, base);
    char *msh = fx_aprintf(ctx, "%s/%s.msh", o->dir, base);
    char *log = fx_aprintf(ctx, "%s/%s.gmsh.log", o->dir, base);
    char *deck = fx_aprintf(ctx, "%s/%s.inp", o->dir, base);
    char *mesh = o->mesh ? fx_aprintf(ctx, "%s", o->mesh) : msh;
    fx_code rc = geo && msh && log && deck && mesh ? FX_OK : fx_ctx_code(ctx);
    if (!rc && !o->mesh) rc = mesh_link(u, link, o, geo, msh, log, out, ctx);
    const double size = out->size;
    if (!rc) rc = dyn_urdf_link_deck(u, link, mesh, o, deck, out, ctx);
    free(geo);
    free(log);
    if (mesh != msh) free(msh);
    if (rc) {
        free(mesh);
        free(deck);
        return rc;
    }
    out->size = size;
    out->mesh = mesh;
    out->deck = deck;
    return FX_OK;
}

fx_code dyn_urdf_link_reduce(const dyn_urdf_link_fe *f, const red_opts *ro, red_body **out,
                             fx_ctx *ctx)
{
    const fe_read_opts rd = {.dim = 3};
    const fe_load_opts lo = {.read = &rd, .need_dof_map = 1};
    static const char *const iface[] = {"JOINTS"}, *const attach[] = {"ATTACH"};
    fe_model *model = NULL;
    fe_system *sys = NULL;
    fx_idx *beq = NULL, *rec = NULL;
    size_t nb = 0, nrec = 0;
    red_cb *cb = NULL;
    red_opts o = *ro;
    fx_code rc = fe_system_load(f->deck, &lo, &model, &sys, ctx);
    if (!rc) rc = red_select_dofs(sys, iface, 1, "interface", &beq, &nb, ctx);
    /* the rigid attachments' rows: points on them (a tool) are recovered */
    if (!rc && f->nfixed) rc = red_select_all_dofs(sys, attach, 1, "recovery", &rec, &nrec, ctx);
    o.rec = rec;
    o.nrec = nrec;
    if (!rc) rc = red_cb_create(&cb, sys, beq, nb, &o, ctx);
    if (!rc) *out = red_cb_take_body(cb);
    red_cb_destroy(&cb, ctx);
    free(beq);
    free(rec);
    fe_system_destroy(&sys, ctx);
    fe_model_destroy(&model);
    return rc;
}
