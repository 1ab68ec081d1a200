/* Import of K and M written by other programs, with their DOF maps. */
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "fe_read_impl.h"
#include "flexcms/io.h"

/* Reads a DOF map: "node component" per line, k-th data line = equation k.
 * n is the matrix order the map must match. */
static fx_code read_dof_map(const char *path, size_t n, long **pnode, int **pcomp,
                            fx_ctx *ctx)
{
    fx_reader *r = NULL;
    fx_idmap *seen = NULL;
    long *node = NULL;
    int *comp = NULL;
    size_t cnt = 0, capn = 0, capc = 0;
    fx_code rc = fx_reader_open(&r, path, ctx);
    if (rc) return rc;
    if ((rc = fx_idmap_create(&seen, n < 1u << 20 ? n : 1u << 20, ctx))) goto done;
    char *line;
    int got;
    while ((got = fx_reader_next(r, &line, ctx)) == 1) {
        char *s = fe__trim(line);
        if (!*s || *s == '#' || *s == '%') continue;
        const long ln = fx_reader_lineno(r);
        char *a = strtok(s, " \t,"), *b = strtok(NULL, " \t,"), *c = strtok(NULL, " \t,");
        long id;
        int k;
        if (!a || !b || c || !fx_parse_long(a, &id) || id <= 0 || !(k = fe__parse_comp(b))) {
            rc = FX_FAIL_IN(ctx, FX_EPARSE, path, ln, "DOF map: expected 'node component' "
                            "(a positive node id, then 1..6 or UX UY UZ RX RY RZ)");
            goto done;
        }
        if (cnt == n) {
            rc = FX_FAIL_IN(ctx, FX_EPARSE, path, ln, "DOF map: more entries than the %zu "
                            "rows of the matrices", n);
            goto done;
        }
        if (id > (1L << 58)) {
            rc = FX_FAIL_IN(ctx, FX_EPARSE, path, ln, "DOF map: node id %ld is too large", id);
            goto done;
        }
        rc = fx_idmap_put(seen, id * 8 + k, (long)cnt, ctx);
        if (rc == FX_EINVAL) {
            rc = FX_FAIL_IN(ctx, FX_EPARSE, path, ln, "DOF map: node %ld %s is listed twice "
                            "(equations %ld and %zu)", id, fe_dof_name(k),
                            fx_idmap_get(seen, id * 8 + k) + 1, cnt + 1);
            goto done;
        }
        if (rc || fx_grow((void **)&node, &capn, cnt + 1, sizeof *node, ctx) ||
            fx_grow((void **)&comp, &capc, cnt + 1, sizeof *comp, ctx)) {
            rc = fx_ctx_code(ctx);
            goto done;
        }
        node[cnt] = id;
        comp[cnt++] = k;
    }
    if (got < 0) {
        rc = (fx_code)got;
        goto done;
    }
    if (cnt != n) {
        rc = FX_FAIL_IN(ctx, FX_EPARSE, path, fx_reader_lineno(r), "DOF map: %zu entries, "
                        "but the matrices have %zu rows", cnt, n);
        goto done;
    }
    *pnode = node;
    *pcomp = comp;
    node = NULL;
    comp = NULL;
done:
    free(node);
    free(comp);
    fx_idmap_destroy(&seen);
    fx_reader_close(&r);
    return rc;
}

/* A Matrix Market file as an upper-stored symmetric matrix; a 'general'
 * file must hold a symmetric matrix. */
static fx_code read_symmetric_mm(const char *path, cholmod_sparse **out, fx_ctx *ctx)
{
    cholmod_sparse *A = NULL, *At = NULL, *D = NULL;
    fx_mm_info info;
    fx_code rc = fx_mm_read_sparse(path, &A, &info, ctx);
    if (rc) return rc;
    if (A->nrow != A->ncol) {
        rc = FX_FAIL_IN(ctx, FX_EPARSE, path, 0, "expected a square matrix, got %zu x %zu",
                        A->nrow, A->ncol);
        goto done;
    }
    if (A->stype == 0) {
        cholmod_common *cc = (cholmod_common *)fx_cholmod(ctx);
        At = cholmod_l_transpose(A, 1, cc);
        double one[2] = {1, 0}, mone[2] = {-1, 0};
        if (At) D = cholmod_l_add(A, At, one, mone, 1, 1, cc);
        if (!D) {
            rc = fx_cholmod_fail(ctx, "symmetry check");
            goto done;
        }
        const double asym = fx_sparse_maxabs(D), amax = fx_sparse_maxabs(A);
        if (asym > 1e-12 * amax) {
            rc = FX_FAIL_IN(ctx, FX_EPARSE, path, 0, "a 'general' matrix that is not "
                            "symmetric: max |A - A'| = %g, max |A| = %g", asym, amax);
            goto done;
        }
        cholmod_sparse *U = cholmod_l_copy(A, 1, 1, cc);
        if (!U) {
            rc = fx_cholmod_fail(ctx, "symmetric copy");
            goto done;
        }
        fx_sparse_free(&A, ctx);
        A = U;
    }
    *out = A;
    A = NULL;
done:
    fx_sparse_free(&A, ctx);
    fx_sparse_free(&At, ctx);
    fx_sparse_free(&D, ctx);
    return rc;
}

static int starts_with_banner(const char *path)
{
    FILE *fp = fopen(path, "rb");
    if (!fp) return 0;
    char buf[16] = "";
    size_t n = fread(buf, 1, 14, fp);
    fclose(fp);
    buf[n] = '\0';
    return !strncasecmp(buf, "%%MatrixMarket", 14);
}

static fx_code read_mm_system(const char *Kp, const char *Mp, const char *dofs,
                              const fe_model *geometry, fe_system **out, fx_ctx *ctx)
{
    cholmod_sparse *K = NULL, *M = NULL;
    long *node = NULL;
    int *comp = NULL;
    fx_code rc;
    if (!Mp || !dofs)
        return FX_FAIL_IN(ctx, FX_EINVAL, Kp, 0, "Matrix Market import needs the K file, "
                          "the M file and the DOF map file");
    if ((rc = read_symmetric_mm(Kp, &K, ctx)) || (rc = read_symmetric_mm(Mp, &M, ctx)))
        goto done;
    if (M->nrow != K->nrow) {
        rc = FX_FAIL_IN(ctx, FX_EPARSE, Mp, 0, "M is %zu x %zu but K (%s) is %zu x %zu",
                        M->nrow, M->ncol, Kp, K->nrow, K->ncol);
        goto done;
    }
    if ((rc = read_dof_map(dofs, K->nrow, &node, &comp, ctx))) goto done;
    if ((rc = fe_system_from_matrices(K, M, node, comp, geometry, out, ctx))) goto done;
    K = M = NULL;
done:
    fx_sparse_free(&K, ctx);
    fx_sparse_free(&M, ctx);
    free(node);
    free(comp);
    return rc;
}

fx_code fe_system_read_matrices(const char *K, const char *M, const char *dofs,
                                const fe_model *geometry, fe_system **out, fx_ctx *ctx)
{
    if (starts_with_banner(K)) return read_mm_system(K, M, dofs, geometry, out, ctx);
    FILE *fp = fopen(K, "rb");
    if (!fp) return FX_FAIL_IN(ctx, FX_EIO, K, 0, "cannot open");
    fclose(fp);
    return FX_FAIL_IN(ctx, FX_EUNSUP, K, 1, "unknown matrix format: expected a Matrix "
                      "Market file ('%%%%MatrixMarket' banner)");
}
