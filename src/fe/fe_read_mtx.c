/* Import of K and M written by other programs, with their DOF maps. */
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

#include "fe_read_impl.h"
#include "flexcms/io.h"

/* A DOF list, one DOF per line in equation order: "node component" (a DOF
 * map: component 1..6 or UX..RZ, '#'/'%' comments) or CalculiX's
 * "node.component".  n is the matrix order the list must match, or 0 when
 * the list itself sets it (CalculiX writes the .dof first). */
typedef enum { DOF_LIST_MAP, DOF_LIST_CCX } dof_list_style;

static fx_code read_dof_list(const char *path, dof_list_style style, size_t n, long **pnode,
                             int **pcomp, size_t *pcnt, fx_ctx *ctx)
{
    const char *what = style == DOF_LIST_MAP ? "DOF map: " : "";
    fx_reader *r = NULL;
    fx_idmap *seen = NULL;
    long *node = NULL;
    int *comp = NULL;
    size_t cnt = 0, capn = 0, capc = 0;
    fx_code rc = fx_reader_open(&r, path, ctx);
    if (rc) return rc;
    /* Sized by what the file can hold (a DOF line has at least 4 bytes),
     * not by a header's claim: a 1 MiB-entry table zeroed per call made
     * every small file cost 32 MB of page faults. */
    struct stat sb;
    size_t fits = stat(path, &sb) == 0 ? (size_t)sb.st_size / 4 + 1 : 1024;
    if (n && n < fits) fits = n;
    if ((rc = fx_idmap_create(&seen, fits < 1u << 20 ? fits : 1u << 20, ctx))) goto done;
    char *line;
    int got;
    while ((got = fx_reader_next(r, &line, ctx)) == 1) {
        char *s = fe__trim(line);
        if (!*s || (style == DOF_LIST_MAP && (*s == '#' || *s == '%'))) continue;
        const long ln = fx_reader_lineno(r);
        long id;
        int k;
        if (style == DOF_LIST_MAP) {
            char *a = strtok(s, " \t,"), *b = strtok(NULL, " \t,"), *c = strtok(NULL, " \t,");
            if (!a || !b || c || !fx_parse_long(a, &id) || id <= 0 || !(k = fe__parse_comp(b))) {
                rc = FX_FAIL_IN(ctx, FX_EPARSE, path, ln, "DOF map: expected 'node component' "
                                "(a positive node id, then 1..6 or UX UY UZ RX RY RZ)");
                goto done;
            }
        } else {
            char *dot = strchr(s, '.');
            long c;
            if (dot) *dot = '\0';
            if (!dot || !fx_parse_long(s, &id) || !fx_parse_long(dot + 1, &c) || id <= 0 ||
                c < 1 || c > 6) {
                rc = FX_FAIL_IN(ctx, FX_EPARSE, path, ln, "expected 'node.component' (such as "
                                "12.3) with a positive node and a component 1..6");
                goto done;
            }
            k = (int)c;
        }
        if (n && cnt == n) {
            rc = FX_FAIL_IN(ctx, FX_EPARSE, path, ln, "DOF map: more entries than the %zu "
                            "rows of the matrices", n);
            goto done;
        }
        if (id > (1L << 58)) {
            rc = FX_FAIL_IN(ctx, FX_EPARSE, path, ln, "%snode id %ld is too large", what, id);
            goto done;
        }
        rc = fx_idmap_put(seen, id * 8 + k, (long)cnt, ctx);
        if (rc == FX_EINVAL) {
            rc = FX_FAIL_IN(ctx, FX_EPARSE, path, ln, "%snode %ld %s is listed twice "
                            "(equations %ld and %zu)", what, id, fe_dof_name(k),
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
    if (got < 0) rc = (fx_code)got;
    else if (cnt == 0 && !n) rc = FX_FAIL_IN(ctx, FX_EPARSE, path, 1, "empty DOF file");
    else if (n && cnt != n)
        rc = FX_FAIL_IN(ctx, FX_EPARSE, path, fx_reader_lineno(r), "DOF map: %zu entries, "
                        "but the matrices have %zu rows", cnt, n);
    if (rc) goto done;
    *pnode = node;
    *pcomp = comp;
    *pcnt = cnt;
    node = NULL;
    comp = NULL;
done:
    free(node);
    free(comp);
    fx_idmap_destroy(&seen);
    fx_reader_close(&r);
    return rc;
}

/* max |A - A'| of the square A (both triangles stored) into *asym. */
static fx_code asymmetry(cholmod_sparse *A, double *asym, fx_ctx *ctx)
{
    cholmod_common *cc = (cholmod_common *)fx_cholmod(ctx);
    double one[2] = {1, 0}, mone[2] = {-1, 0};
    cholmod_sparse *T = cholmod_l_transpose(A, 1, cc);
    cholmod_sparse *D = T ? cholmod_l_add(A, T, one, mone, 1, 1, cc) : NULL;
    const fx_code rc = D ? FX_OK : fx_cholmod_fail(ctx, "symmetry check");
    if (D) *asym = fx_sparse_maxabs(D);
    fx_sparse_free(&T, ctx);
    fx_sparse_free(&D, ctx);
    return rc;
}

/* A Matrix Market file as an upper-stored symmetric matrix; a 'general'
 * file must hold a symmetric matrix. */
static fx_code read_symmetric_mm(const char *path, cholmod_sparse **out, fx_ctx *ctx)
{
    cholmod_sparse *A = NULL;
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
        double asym = 0;
        if ((rc = asymmetry(A, &asym, ctx))) goto done;
        const double amax = fx_sparse_maxabs(A);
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

/* K and M in two files of one format, and the DOF map. */
typedef fx_code (*matrix_reader)(const char *path, cholmod_sparse **out, fx_ctx *ctx);

static fx_code read_pair_system(const char *format, matrix_reader read, const char *Kp,
                                const char *Mp, const char *dofs, const fe_model *geometry,
                                fe_system **out, fx_ctx *ctx)
{
    cholmod_sparse *K = NULL, *M = NULL;
    long *node = NULL;
    int *comp = NULL;
    size_t cnt = 0;
    fx_code rc;
    if (!Mp)
        return FX_FAIL_IN(ctx, FX_EINVAL, Kp, 0, "%s import needs the K file and the M file",
                          format);
    if ((rc = read(Kp, &K, ctx)) || (rc = read(Mp, &M, ctx))) goto done;
    if (M->nrow != K->nrow) {
        rc = FX_FAIL_IN(ctx, FX_EPARSE, Mp, 0, "M is %zu x %zu but K (%s) is %zu x %zu",
                        M->nrow, M->ncol, Kp, K->nrow, K->ncol);
        goto done;
    }
    if ((dofs && (rc = read_dof_list(dofs, DOF_LIST_MAP, K->nrow, &node, &comp, &cnt, ctx))) ||
        (rc = fe_system_from_matrices(K, M, node, comp, geometry, out, ctx)))
        goto done;
    K = M = NULL;
done:
    fx_sparse_free(&K, ctx);
    fx_sparse_free(&M, ctx);
    free(node);
    free(comp);
    return rc;
}

/* ---- triplet files (CalculiX, Abaqus) ---------------------------------- */

fx_code fe__symmetrize(cholmod_sparse **pA, const char *path, cholmod_sparse **out,
                       fx_ctx *ctx)
{
    cholmod_common *cc = (cholmod_common *)fx_cholmod(ctx);
    cholmod_sparse *A = *pA, *T = NULL, *U = NULL;
    const fx_idx *Ap = A->p, *Ai = A->i;
    size_t nu = 0, nl = 0;
    for (size_t j = 0; j < A->ncol; j++)
        for (fx_idx p = Ap[j]; p < Ap[j + 1]; p++) {
            nu += Ai[p] < (fx_idx)j;
            nl += Ai[p] > (fx_idx)j;
        }
    fx_code rc = FX_OK;
    if (nu && nl) {
        double asym = 0;
        if ((rc = asymmetry(A, &asym, ctx))) goto done;
        const double amax = fx_sparse_maxabs(A);
        if (asym > 1e-12 * amax) {
            rc = FX_FAIL_IN(ctx, FX_EPARSE, path, 0, "both triangles are given and differ: "
                            "max |A - A'| = %g, max |A| = %g", asym, amax);
            goto done;
        }
        U = cholmod_l_copy(A, 1, 1, cc);
    } else if (nl) {                 /* lower triangle: its transpose */
        if ((T = cholmod_l_copy(A, -1, 1, cc))) U = cholmod_l_transpose(T, 1, cc);
    } else {
        U = cholmod_l_copy(A, 1, 1, cc);
    }
    if (!U && !rc) rc = fx_cholmod_fail(ctx, "symmetric storage");
    if (!rc) *out = U;
done:
    fx_sparse_free(pA, ctx);
    fx_sparse_free(&T, ctx);
    return rc;
}

/* A triplet file "i j v" (CalculiX .sti / .mas): 1-based, n x n. */
static fx_code read_ccx_matrix(const char *path, size_t n, cholmod_sparse **out, fx_ctx *ctx)
{
    fx_reader *r = NULL;
    fx_coo *t = NULL;
    cholmod_sparse *A = NULL;
    size_t nread = 0;
    fx_code rc = fx_reader_open(&r, path, ctx);
    if (rc) return rc;
    if ((rc = fx_coo_create(&t, (fx_idx)n, (fx_idx)n, 0, 0, ctx))) goto done;
    char *line;
    int got;
    while ((got = fx_reader_next(r, &line, ctx)) == 1) {
        char *s = fe__trim(line);
        if (!*s) continue;
        const long ln = fx_reader_lineno(r);
        char *a = strtok(s, " \t"), *b = strtok(NULL, " \t"), *c = strtok(NULL, " \t");
        long i, j;
        double v;
        if (!a || !b || !c || strtok(NULL, " \t") || !fx_parse_long(a, &i) ||
            !fx_parse_long(b, &j) || !fx_parse_double(c, &v)) {
            rc = FX_FAIL_IN(ctx, FX_EPARSE, path, ln, "expected 'row column value' (two "
                            "integers and a finite number)");
            goto done;
        }
        if (i < 1 || j < 1 || (size_t)i > n || (size_t)j > n) {
            rc = FX_FAIL_IN(ctx, FX_EPARSE, path, ln, "entry (%ld, %ld) outside the %zu "
                            "equations of the .dof file", i, j, n);
            goto done;
        }
        if ((rc = fx_coo_add(t, (fx_idx)i - 1, (fx_idx)j - 1, v, ctx))) goto done;
        nread++;
    }
    if (got < 0) {
        rc = (fx_code)got;
        goto done;
    }
    if ((rc = fx_coo_to_sparse(t, &A, ctx))) goto done;
    if ((size_t)((const fx_idx *)A->p)[n] != nread) {
        rc = FX_FAIL_IN(ctx, FX_EPARSE, path, 0, "%zu entries repeat a row and column given "
                        "before", nread - (size_t)((const fx_idx *)A->p)[n]);
        goto done;
    }
    *out = A;
    A = NULL;
done:
    fx_sparse_free(&A, ctx);
    fx_coo_destroy(&t);
    fx_reader_close(&r);
    return rc;
}


/* The files carry no count, so a lost line is found by structure: CalculiX
 * writes K and M on one sparsity structure (the same entries, zeros
 * included), and every equation has its diagonal.  A file cut to 114 of
 * its 3921 lines gave rigid-body modes on a clamped model before. */
static fx_code ccx_structure(const cholmod_sparse *K, const char *Kp, const cholmod_sparse *M,
                             const char *Mp, const long *node, const int *comp, fx_ctx *ctx)
{
    const fx_idx *Kc = K->p, *Ki = K->i, *Mc = M->p, *Mi = M->i;
    for (size_t j = 0; j < K->ncol; j++) {
        fx_idx p = Kc[j], q = Mc[j];
        int diag = 0;
        for (; p < Kc[j + 1] && q < Mc[j + 1] && Ki[p] == Mi[q]; p++, q++)
            diag |= Ki[p] == (fx_idx)j;
        if (p < Kc[j + 1] || q < Mc[j + 1]) {
            const int inK = p < Kc[j + 1] && (q == Mc[j + 1] || Ki[p] < Mi[q]);
            const size_t i = (size_t)(inK ? Ki[p] : Mi[q]);
            return FX_FAIL_IN(ctx, FX_EPARSE, inK ? Mp : Kp, 0, "no entry (%zu, %zu) (node %ld "
                              "%s, node %ld %s), which %s has: CalculiX writes the stiffness "
                              "and the mass on one structure, so a line is missing",
                              i + 1, j + 1, node[i], fe_dof_name(comp[i]), node[j],
                              fe_dof_name(comp[j]), inK ? Kp : Mp);
        }
        if (!diag)
            return FX_FAIL_IN(ctx, FX_EPARSE, Kp, 0, "equation %zu (node %ld %s) of the .dof "
                              "file has no diagonal entry in either matrix: the files are "
                              "cut short or lines are missing", j + 1, node[j],
                              fe_dof_name(comp[j]));
    }
    return FX_OK;
}

/* path with its extension replaced by ext (".mas"). */
static fx_code sibling(const char *path, const char *ext, char *buf, size_t size, fx_ctx *ctx)
{
    const char *dot = strrchr(path, '.'), *slash = strrchr(path, '/');
    size_t stem = dot && (!slash || dot > slash) ? (size_t)(dot - path) : strlen(path);
    int n = snprintf(buf, size, "%.*s%s", (int)stem, path, ext);
    if (n < 0 || (size_t)n >= size) return FX_FAIL_IN(ctx, FX_EINVAL, path, 0, "name too long");
    return FX_OK;
}

static fx_code read_ccx_system(const char *Kp, const char *Mp, const char *dofs,
                               const fe_model *geometry, fe_system **out, fx_ctx *ctx)
{
    char mbuf[4096], dbuf[4096];
    cholmod_sparse *K = NULL, *M = NULL;
    long *node = NULL;
    int *comp = NULL;
    size_t n = 0;
    fx_code rc = FX_OK;
    if ((!Mp && (rc = sibling(Kp, ".mas", mbuf, sizeof mbuf, ctx))) ||
        (!dofs && (rc = sibling(Kp, ".dof", dbuf, sizeof dbuf, ctx))))
        return rc;
    if (!Mp) Mp = mbuf;
    if (!dofs) dofs = dbuf;
    cholmod_sparse *Kt = NULL, *Mt = NULL;   /* as written, before symmetric storage */
    if ((rc = read_dof_list(dofs, DOF_LIST_CCX, 0, &node, &comp, &n, ctx)) ||
        (rc = read_ccx_matrix(Kp, n, &Kt, ctx)) || (rc = read_ccx_matrix(Mp, n, &Mt, ctx)) ||
        (rc = ccx_structure(Kt, Kp, Mt, Mp, node, comp, ctx)) ||
        (rc = fe__symmetrize(&Kt, Kp, &K, ctx)) || (rc = fe__symmetrize(&Mt, Mp, &M, ctx))) {
        fx_sparse_free(&Kt, ctx);
        fx_sparse_free(&Mt, ctx);
        goto done;
    }
    if ((rc = fe_system_from_matrices(K, M, node, comp, geometry, out, ctx))) goto done;
    K = M = NULL;
done:
    fx_sparse_free(&K, ctx);
    fx_sparse_free(&M, ctx);
    free(node);
    free(comp);
    return rc;
}

/* Abaqus *MATRIX OUTPUT, FORMAT=COORDINATE: "node, dof, node, dof, value". */
typedef struct abq_entry { long n1, n2; int d1, d2; double v; } abq_entry;

static fx_code read_abaqus_entries(const char *path, abq_entry **pe, size_t *pn, fx_ctx *ctx)
{
    fx_reader *r = NULL;
    abq_entry *e = NULL;
    size_t n = 0, cap = 0;
    fx_code rc = fx_reader_open(&r, path, ctx);
    if (rc) return rc;
    char *line;
    int got;
    while ((got = fx_reader_next(r, &line, ctx)) == 1) {
        char *s = fe__trim(line);
        if (!*s || (s[0] == '*' && s[1] == '*') || s[0] == '#') continue;
        const long ln = fx_reader_lineno(r);
        char *f[6];
        int k = 0;
        for (char *save = NULL, *t = strtok_r(s, ", \t", &save); t && k < 6;
             t = strtok_r(NULL, ", \t", &save))
            f[k++] = t;
        long n1, d1, n2, d2;
        double v;
        if (k != 5 || !fx_parse_long(f[0], &n1) || !fx_parse_long(f[1], &d1) ||
            !fx_parse_long(f[2], &n2) || !fx_parse_long(f[3], &d2) || !fx_parse_double(f[4], &v)) {
            rc = FX_FAIL_IN(ctx, FX_EPARSE, path, ln, "expected 'node, dof, node, dof, value' "
                            "(Abaqus *MATRIX OUTPUT, FORMAT=COORDINATE)");
            goto done;
        }
        if (n1 <= 0 || n2 <= 0 || n1 > (1L << 58) || n2 > (1L << 58) || d1 < 1 || d1 > 6 ||
            d2 < 1 || d2 > 6) {
            rc = FX_FAIL_IN(ctx, FX_EPARSE, path, ln, "node %ld dof %ld, node %ld dof %ld: "
                            "expected positive nodes and dofs 1..6", n1, d1, n2, d2);
            goto done;
        }
        if (fx_grow((void **)&e, &cap, n + 1, sizeof *e, ctx)) {
            rc = fx_ctx_code(ctx);
            goto done;
        }
        e[n++] = (abq_entry){n1, n2, (int)d1, (int)d2, v};
    }
    if (got < 0) rc = (fx_code)got;
    else if (n == 0) rc = FX_FAIL_IN(ctx, FX_EPARSE, path, 1, "no matrix entries");
    if (rc) goto done;
    *pe = e;
    *pn = n;
    e = NULL;
done:
    free(e);
    fx_reader_close(&r);
    return rc;
}

static int cmp_key(const void *a, const void *b)
{
    long x = *(const long *)a, y = *(const long *)b;
    return (x > y) - (x < y);
}

static fx_code read_abaqus_system(const char *Kp, const char *Mp, const fe_model *geometry,
                                  fe_system **out, fx_ctx *ctx)
{
    abq_entry *e[2] = {NULL, NULL};
    size_t ne[2] = {0, 0}, n = 0;
    long *keys = NULL, *node = NULL;
    int *comp = NULL;
    fx_idmap *eq = NULL;
    fx_coo *t = NULL;
    cholmod_sparse *A = NULL, *S[2] = {NULL, NULL};
    const char *paths[2] = {Kp, Mp};
    fx_code rc;
    if (!Mp) return FX_FAIL_IN(ctx, FX_EINVAL, Kp, 0, "Abaqus import needs the mass file too");
    if ((rc = read_abaqus_entries(Kp, &e[0], &ne[0], ctx)) ||
        (rc = read_abaqus_entries(Mp, &e[1], &ne[1], ctx)))
        goto done;
    /* The DOF map: every (node, dof) seen, sorted by node, then dof. */
    if (!(keys = fx_malloc(ctx, 2 * (ne[0] + ne[1]), sizeof *keys))) {
        rc = fx_ctx_code(ctx);
        goto done;
    }
    size_t nk = 0;
    for (int w = 0; w < 2; w++)
        for (size_t k = 0; k < ne[w]; k++) {
            keys[nk++] = e[w][k].n1 * 8 + e[w][k].d1;
            keys[nk++] = e[w][k].n2 * 8 + e[w][k].d2;
        }
    qsort(keys, nk, sizeof *keys, cmp_key);
    for (size_t k = 0; k < nk; k++)
        if (!n || keys[k] != keys[n - 1]) keys[n++] = keys[k];
    if (!(node = fx_malloc(ctx, n, sizeof *node)) || !(comp = fx_malloc(ctx, n, sizeof *comp)) ||
        (rc = fx_idmap_create(&eq, n, ctx))) {
        rc = fx_ctx_code(ctx);
        goto done;
    }
    for (size_t k = 0; k < n; k++) {
        node[k] = keys[k] / 8;
        comp[k] = (int)(keys[k] % 8);
        if ((rc = fx_idmap_put(eq, keys[k], (long)k, ctx))) goto done;
    }
    for (int w = 0; w < 2; w++) {
        if ((rc = fx_coo_create(&t, (fx_idx)n, (fx_idx)n, 0, ne[w], ctx))) goto done;
        for (size_t k = 0; k < ne[w]; k++)
            if ((rc = fx_coo_add(t, fx_idmap_get(eq, e[w][k].n1 * 8 + e[w][k].d1),
                                 fx_idmap_get(eq, e[w][k].n2 * 8 + e[w][k].d2), e[w][k].v, ctx)))
                goto done;
        if ((rc = fx_coo_to_sparse(t, &A, ctx))) goto done;
        fx_coo_destroy(&t);
        if ((size_t)((const fx_idx *)A->p)[n] != ne[w]) {
            rc = FX_FAIL_IN(ctx, FX_EPARSE, paths[w], 0, "%zu entries repeat a (node, dof) "
                            "pair given before", ne[w] - (size_t)((const fx_idx *)A->p)[n]);
            goto done;
        }
        if ((rc = fe__symmetrize(&A, paths[w], &S[w], ctx))) goto done;
    }
    if ((rc = fe_system_from_matrices(S[0], S[1], node, comp, geometry, out, ctx))) goto done;
    S[0] = S[1] = NULL;
done:
    free(e[0]);
    free(e[1]);
    free(keys);
    free(node);
    free(comp);
    fx_idmap_destroy(&eq);
    fx_coo_destroy(&t);
    fx_sparse_free(&A, ctx);
    fx_sparse_free(&S[0], ctx);
    fx_sparse_free(&S[1], ctx);
    return rc;
}

static int has_ext(const char *path, const char *ext)
{
    const char *dot = strrchr(path, '.');
    return dot && !strcasecmp(dot, ext);
}

fx_code fe_system_read_matrices(const char *K, const char *M, const char *dofs,
                                const fe_model *geometry, fe_system **out, fx_ctx *ctx)
{
    if (has_ext(K, ".sti")) return read_ccx_system(K, M, dofs, geometry, out, ctx);
    if (has_ext(K, ".rb") || has_ext(K, ".rsa") || has_ext(K, ".rua") || has_ext(K, ".psa") ||
        has_ext(K, ".hb"))
        return read_pair_system("Rutherford-Boeing", fe__read_rb, K, M, dofs, geometry, out, ctx);
    if (starts_with_banner(K))
        return read_pair_system("Matrix Market", read_symmetric_mm, K, M, dofs, geometry, out,
                                ctx);
    FILE *fp = fopen(K, "rb");
    if (!fp) return FX_FAIL_IN(ctx, FX_EIO, K, 0, "cannot open");
    /* Abaqus coordinate text: the first data line has five fields. */
    char line[512];
    int abq = 0;
    while (fgets(line, sizeof line, fp)) {
        char *s = fe__trim(line);
        if (!*s || (s[0] == '*' && s[1] == '*') || s[0] == '#') continue;
        int commas = 0;
        for (char *q = s; *q; q++) commas += *q == ',';
        abq = commas == 4;
        break;
    }
    fclose(fp);
    if (abq) {
        if (dofs)
            return FX_FAIL_IN(ctx, FX_EINVAL, dofs, 0, "Abaqus matrices carry their DOFs: "
                              "no DOF map file is read with them");
        return read_abaqus_system(K, M, geometry, out, ctx);
    }
    return FX_FAIL_IN(ctx, FX_EUNSUP, K, 1, "unknown matrix format: expected a Matrix "
                      "Market file ('%%%%MatrixMarket' banner), CalculiX .sti or Abaqus "
                      "'node, dof, node, dof, value' lines");
}
