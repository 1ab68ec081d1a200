/* Export of an assembled system: K and M as Matrix Market, the DOF map. */
#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "fe_read_impl.h"
#include "flexcms/io.h"

/* The DOF map of s, into path. */
static fx_code write_dofs(const fe_system *s, const char *path, fx_ctx *ctx)
{
    fx_ofile *of = NULL;
    fx_code rc = fx_ofile_open(&of, path, ctx);
    if (rc) return rc;
    FILE *fp = fx_ofile_stream(of);
    fprintf(fp, "# flexcms DOF map: the k-th data line names equation k (1-based) of K "
                "and M\n# node component (1..6 = UX UY UZ RX RY RZ)\n");
    for (size_t k = 0; k < fe_system_ndof(s); k++)
        fprintf(fp, "%ld %d\n", fe_system_dof_node(s, k), fe_system_dof_comp(s, k));
    return fx_ofile_commit(&of, ctx);
}

fx_code fe_system_write_mtx(const fe_system *s, const char *dir, const char *comment,
                            fx_ctx *ctx)
{
    if (mkdir(dir, 0777) != 0 && errno != EEXIST)
        return FX_FAIL_IN(ctx, FX_EIO, dir, 0, "cannot create the folder: %s",
                          strerror(errno));
    fx_remove_stale_tmp(dir);
    const char *names[2] = {"K", "M"};
    const cholmod_sparse *A[2] = {fe_system_K(s), fe_system_M(s)};
    fx_code rc = FX_OK;
    for (int k = 0; k < 2 && !rc; k++) {
        char *path = fx_aprintf(ctx, "%s/%s.mtx", dir, names[k]);
        char *text = fx_aprintf(ctx, "flexcms %s matrix, %zu equations; DOF map in "
                                "dofs.txt%s%s", k ? "mass" : "stiffness", fe_system_ndof(s),
                                comment ? "\n" : "", comment ? comment : "");
        rc = path && text ? fx_mm_write_sparse(path, A[k], text, ctx) : fx_ctx_code(ctx);
        free(path);
        free(text);
    }
    char *path = rc ? NULL : fx_aprintf(ctx, "%s/dofs.txt", dir);
    if (!rc) rc = path ? write_dofs(s, path, ctx) : fx_ctx_code(ctx);
    free(path);
    /* last: the three are one set only when the manifest says so */
    static const char *const set[] = {"K.mtx", "M.mtx", "dofs.txt"};
    return rc ? rc : fx_manifest_write(dir, set, 3, ctx);
}
