/* One rule for what a MODEL argument names: a mesh or deck (assembled
 * here) or a set of matrices written by flexcms or another FE code
 * (docs/formats.md, "What a MODEL is"). */
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

#include "fe_impl.h"
#include "fe_system_impl.h"
#include "flexcms/io.h"

static int is_file(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 && S_ISREG(st.st_mode);
}

static int is_dir(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 && S_ISDIR(st.st_mode);
}

static int has_ext(const char *path, const char *ext)
{
    const char *dot = strrchr(path, '.'), *slash = strrchr(path, '/');
    return dot && (!slash || dot > slash) && !strcasecmp(dot, ext);
}

/* a b c joined, malloc'ed (NULL with the error in ctx). */
static char *join3(const char *a, const char *b, const char *c, fx_ctx *ctx)
{
    const size_t na = strlen(a), nb = strlen(b), nc = strlen(c);
    char *s = fx_malloc(ctx, na + nb + nc + 1, 1);
    if (!s) return NULL;
    memcpy(s, a, na);
    memcpy(s + na, b, nb);
    memcpy(s + na + nb, c, nc + 1);
    return s;
}

/* path with the last occurrence of `from` in its file name replaced by
 * `to`, when the result names a file; NULL otherwise (or on ENOMEM). */
static char *sibling(const char *path, const char *from, const char *to, fx_ctx *ctx)
{
    const char *slash = strrchr(path, '/'), *base = slash ? slash + 1 : path, *at = NULL;
    const size_t nf = strlen(from);
    for (const char *p = base; (p = strstr(p, from)); p++) at = p;
    if (!at) return NULL;
    char *head = fx_malloc(ctx, (size_t)(at - path) + 1, 1);
    if (!head) return NULL;
    memcpy(head, path, (size_t)(at - path));
    head[at - path] = '\0';
    char *s = join3(head, to, at + nf, ctx);
    free(head);
    if (s && !is_file(s)) {
        free(s);
        s = NULL;
    }
    return s;
}

/* The M file and the DOF map beside a stiffness file K: P_K.mtx and K.mtx
 * pair with P_M.mtx (M.mtx) and P_dofs.txt (dofs.txt), Abaqus
 * NAME_STIF1.mtx with NAME_MASS1.mtx.  CalculiX .sti is left to
 * fe_system_read_matrices, which takes .mas and .dof beside it. */
static fx_code siblings(const char *K, char **M, char **dofs, fx_ctx *ctx)
{
    const char *slash = strrchr(K, '/'), *base = slash ? slash + 1 : K;
    *M = *dofs = NULL;
    if (!strcmp(base, "K.mtx") || (strlen(base) > 6 && !strcmp(base + strlen(base) - 6,
                                                                  "_K.mtx"))) {
        *M = sibling(K, "K.mtx", "M.mtx", ctx);
        *dofs = sibling(K, "K.mtx", "dofs.txt", ctx);
    } else if (strstr(base, "STIF")) {
        *M = sibling(K, "STIF", "MASS", ctx);
    }
    if (fx_ctx_code(ctx)) return fx_ctx_code(ctx);
    if (!*M)
        return FX_FAIL_IN(ctx, FX_EINVAL, K, 0, "no mass matrix beside this stiffness matrix: "
                          "give the M file, or name the pair P_K.mtx and P_M.mtx (K.mtx and "
                          "M.mtx in a folder; Abaqus NAME_STIF1.mtx and NAME_MASS1.mtx)");
    return FX_OK;
}

/* A mass file named as the model, as jobname.mas is: the stiffness file
 * beside M.mtx, P_M.mtx or NAME_MASS1.mtx; NULL for any other name. */
static char *stiffness_beside(const char *path, fx_ctx *ctx)
{
    const char *slash = strrchr(path, '/'), *base = slash ? slash + 1 : path;
    const size_t n = strlen(base);
    if (!strcmp(base, "M.mtx") || (n > 6 && !strcmp(base + n - 6, "_M.mtx")))
        return sibling(path, "M.mtx", "K.mtx", ctx);
    return strstr(base, "MASS") && !strstr(base, "STIF") ? sibling(path, "MASS", "STIF", ctx)
                                                       : NULL;
}

/* The options that only a mesh takes, refused for matrices. */
static fx_code mesh_only(const char *path, const fe_load_opts *o, fx_ctx *ctx)
{
    const char *what = NULL;
    if (o->read && o->read->nassign) what = "sections";
    else if (o->read && o->read->dim) what = "a model dimension";
    else if (o->read && (o->read->step || o->read->strict)) what = "deck reading options";
    else if (o->assemble && o->assemble->fix_nsets && o->assemble->fix_nsets[0])
        what = "fixed node sets";
    else if (o->assemble && o->assemble->mass != FE_MASS_CONSISTENT) what = "lumped mass";
    else if (o->prepare) what = o->prepare_what ? o->prepare_what : "model edits";
    if (!what) return FX_OK;
    return FX_FAIL_IN(ctx, FX_EINVAL, path, 0, "%s apply to a mesh or deck, and this is a set "
                      "of matrices (K, M and a DOF map are taken as they are)", what);
}

static fx_code load_matrices(const char *K, const char *M, const char *dofs,
                             const fe_load_opts *o, fe_model **model, fe_system **sys,
                             fx_ctx *ctx)
{
    fx_code rc = mesh_only(K, o, ctx);
    if (rc) return rc;
    if (o->need_dof_map && !dofs && !has_ext(K, ".sti") && !fx_ctx_code(ctx)) {
        /* Abaqus files carry their DOFs; Matrix Market needs the map */
        FILE *fp = fopen(K, "rb");
        char head[16] = "";
        size_t n = fp ? fread(head, 1, 14, fp) : 0;
        if (fp) fclose(fp);
        head[n] = '\0';
        if (!strncasecmp(head, "%%MatrixMarket", 14))
            return FX_FAIL_IN(ctx, FX_EINVAL, K, 0, "no DOF map (dofs.txt, P_dofs.txt or the "
                              "DOF file given): interface DOFs are chosen by node and "
                              "component");
    }
    const double t0 = fx_wtime();
    if ((rc = fe_system_read_matrices(K, M, dofs, NULL, sys, ctx))) return rc;
    if (o->geometry) {
        /* The DOFs tell the dimension a surface or line mesh cannot:
         * planar when no DOF is UZ, RX or RY. */
        fe_read_opts ro = {.mesh_only = 1, .dim = 2};
        for (size_t k = 0; k < fe_system_ndof(*sys) && ro.dim == 2; k++) {
            const int c = fe_system_dof_comp(*sys, k);
            if (c >= 3 && c <= 5) ro.dim = 3;
        }
        if ((rc = fe_model_read(o->geometry, &ro, model, ctx)) ||
            (rc = fe__system_set_geometry(*sys, *model, ctx))) {
            if (rc != FX_ENOMEM)
                FX_PREFIX_IN(ctx, rc, o->geometry, 0, "geometry for %s matrices", ro.dim == 2
                             ? "planar (UX UY RZ)" : "spatial");
            return rc;
        }
    }
    fx_timing_add(ctx, "read", fx_wtime() - t0);
    return FX_OK;
}

static fx_code load_mesh(const char *path, const fe_load_opts *o, fe_model **model,
                         fe_system **sys, fx_ctx *ctx)
{
    if (o->mass || o->dofs)
        return FX_FAIL_IN(ctx, FX_EINVAL, path, 0, "a mass matrix or DOF map goes with a "
                          "stiffness matrix file, and this is a mesh or deck");
    if (o->geometry)
        return FX_FAIL_IN(ctx, FX_EINVAL, o->geometry, 0, "geometry is for a set of matrices; "
                          "%s is a model with its own nodes", path);
    fx_code rc;
    double t0 = fx_wtime();
    if ((rc = fe_model_read(path, o->read, model, ctx))) return rc;
    if (o->prepare && (rc = o->prepare(*model, o->user, ctx))) return rc;
    fx_timing_add(ctx, "read", fx_wtime() - t0);
    t0 = fx_wtime();
    const fe_assemble_opts ao = {.mass = FE_MASS_CONSISTENT};
    if ((rc = fe_assemble(*model, o->assemble ? o->assemble : &ao, sys, ctx))) return rc;
    fx_timing_add(ctx, "assembly", fx_wtime() - t0);
    return FX_OK;
}

fe_source_kind fe_path_kind(const char *path)
{
    if (is_dir(path)) return FE_SOURCE_MATRICES;
    if (is_file(path))
        return has_ext(path, ".sti") || has_ext(path, ".mas") || has_ext(path, ".mtx")
                   ? FE_SOURCE_MATRICES : FE_SOURCE_MESH;
    const size_t n = strlen(path);
    char *k = malloc(n + 8);
    int prefix = 0;
    if (k) {
        memcpy(k, path, n);
        memcpy(k + n, "_K.mtx", 7);
        prefix = is_file(k);
        k[n + 1] = 'M';
        prefix = prefix && is_file(k);
        free(k);
    }
    return prefix ? FE_SOURCE_MATRICES : FE_SOURCE_NONE;
}

fx_code fe_system_load(const char *path, const fe_load_opts *opts, fe_model **model,
                       fe_system **sys, fx_ctx *ctx)
{
    static const fe_load_opts none = {0};
    const fe_load_opts *o = opts ? opts : &none;
    char *K = NULL, *M = NULL, *dofs = NULL;
    fx_code rc = FX_OK;
    *model = NULL;
    *sys = NULL;
    const fe_source_kind kind = fe_path_kind(path);
    if (kind == FE_SOURCE_MESH) {
        rc = load_mesh(path, o, model, sys, ctx);
    } else if (is_dir(path)) {                         /* assemble --mtx DIR */
        if (o->mass || o->dofs)
            rc = FX_FAIL_IN(ctx, FX_EINVAL, path, 0, "a folder of matrices holds its own "
                            "M.mtx and dofs.txt");
        else if ((K = join3(path, "/", "K.mtx", ctx)) && (M = join3(path, "/", "M.mtx", ctx)) &&
                 (dofs = join3(path, "/", "dofs.txt", ctx))) {
            if (!is_file(K) || !is_file(M))
                rc = FX_FAIL_IN(ctx, FX_EIO, path, 0, "a folder of matrices holds K.mtx and "
                                "M.mtx (and dofs.txt), as flexcms assemble --mtx writes");
            else if (!(rc = fx_manifest_check(path, ctx))) {
                if (!is_file(dofs)) {
                    free(dofs);
                    dofs = NULL;
                }
                rc = load_matrices(K, M, dofs, o, model, sys, ctx);
            }
        }
    } else if (has_ext(path, ".sti") || has_ext(path, ".mas")) {
        /* CalculiX: jobname.sti, .mas and .dof */
        if (has_ext(path, ".mas") && !(K = sibling(path, ".mas", ".sti", ctx)) && !fx_ctx_code(ctx))
            rc = FX_FAIL_IN(ctx, FX_EIO, path, 0, "no CalculiX stiffness file (.sti) beside "
                            "this mass file");
        else if (!rc && !fx_ctx_code(ctx))
            rc = load_matrices(K ? K : path, K ? path : o->mass, o->dofs, o, model, sys, ctx);
    } else if (is_file(path)) {                           /* Matrix Market or Abaqus K */
        if (o->mass) rc = load_matrices(path, o->mass, o->dofs, o, model, sys, ctx);
        else if (!(K = stiffness_beside(path, ctx)) && fx_ctx_code(ctx)) rc = fx_ctx_code(ctx);
        else if (!(rc = siblings(K ? K : path, &M, &dofs, ctx)))
            rc = load_matrices(K ? K : path, M, o->dofs ? o->dofs : dofs, o, model, sys, ctx);
    } else if ((K = join3(path, "_K", ".mtx", ctx)) && (M = join3(path, "_M", ".mtx", ctx)) &&
               (dofs = join3(path, "_dofs", ".txt", ctx))) {      /* prefix P */
        if (!is_file(K) || !is_file(M))
            rc = FX_FAIL_IN(ctx, FX_EIO, path, 0, "no such model: not a mesh or deck, a "
                            "folder of matrices, a matrix file, nor a prefix P of P_K.mtx and "
                            "P_M.mtx");
        else {
            if (o->dofs || !is_file(dofs)) {
                free(dofs);
                dofs = NULL;
            }
            rc = load_matrices(K, M, o->dofs ? o->dofs : dofs, o, model, sys, ctx);
        }
    }
    if (!rc) rc = fx_ctx_code(ctx);
    free(K);
    free(M);
    free(dofs);
    if (rc) {
        fe_system_destroy(sys, ctx);
        fe_model_destroy(model);
    }
    return rc;
}
