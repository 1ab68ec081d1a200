/* Matrix Market read and write (coordinate and array; real, integer,
 * pattern; general and symmetric). */
#include "fx_impl.h"

#include <ctype.h>
#include <inttypes.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

#include "flexcms/io.h"

/* Files declare their sizes; no allocation is made from a count larger
 * than this without the data to back it (checked against entries read). */
#define MM_MAX_DIM (1LL << 40)

static int next_token(char **s, char **tok)
{
    char *p = *s;
    while (*p == ' ' || *p == '\t') p++;
    if (!*p) return 0;
    *tok = p;
    while (*p && *p != ' ' && *p != '\t') p++;
    if (*p) *p++ = '\0';
    *s = p;
    return 1;
}

static int is_blank(const char *s)
{
    while (*s == ' ' || *s == '\t') s++;
    return *s == '\0';
}

static fx_code parse_banner(fx_reader *r, const char *line, fx_mm_info *info, fx_ctx *ctx)
{
    char buf[256];
    snprintf(buf, sizeof buf, "%s", line);
    char *s = buf, *tok[5];
    int n = 0;
    while (n < 5 && next_token(&s, &tok[n])) n++;
    const char *path = fx_reader_path(r);
    if (n != 5 || strcasecmp(tok[0], "%%MatrixMarket") != 0 ||
        strcasecmp(tok[1], "matrix") != 0)
        return FX_FAIL_IN(ctx, FX_EPARSE, path, 1, "expected the banner "
                          "'%%%%MatrixMarket matrix FORMAT FIELD SYMMETRY', got \"%.60s\"",
                          line);
    if (!strcasecmp(tok[2], "coordinate")) info->is_array = 0;
    else if (!strcasecmp(tok[2], "array")) info->is_array = 1;
    else
        return FX_FAIL_IN(ctx, FX_EPARSE, path, 1, "format '%s': expected "
                          "'coordinate' or 'array'", tok[2]);
    if (!strcasecmp(tok[3], "real") || !strcasecmp(tok[3], "double"))
        info->field = FX_MM_REAL;
    else if (!strcasecmp(tok[3], "integer")) info->field = FX_MM_INTEGER;
    else if (!strcasecmp(tok[3], "pattern")) info->field = FX_MM_PATTERN;
    else
        return FX_FAIL_IN(ctx, FX_EUNSUP, path, 1, "field '%s': expected real, "
                          "integer or pattern (complex is not supported)", tok[3]);
    if (!strcasecmp(tok[4], "general")) info->symmetry = FX_MM_GENERAL;
    else if (!strcasecmp(tok[4], "symmetric")) info->symmetry = FX_MM_SYMMETRIC;
    else
        return FX_FAIL_IN(ctx, FX_EUNSUP, path, 1, "symmetry '%s': expected "
                          "general or symmetric", tok[4]);
    if (info->is_array && info->field == FX_MM_PATTERN)
        return FX_FAIL_IN(ctx, FX_EPARSE, path, 1, "an 'array' file cannot be "
                          "'pattern'");
    return FX_OK;
}

static fx_code parse_count(const char *path, long ln, const char *tok,
                           long long *out, const char *what, fx_ctx *ctx)
{
    long v;
    if (!fx_parse_long(tok, &v) || v < 0 || v > MM_MAX_DIM)
        return FX_FAIL_IN(ctx, FX_EPARSE, path, ln, "size line: %s '%s' is not "
                          "a non-negative integer of sane size", what, tok);
    *out = v;
    return FX_OK;
}

/* Reads the banner, comments and size line. */
static fx_code read_header(fx_reader *r, fx_mm_info *info, fx_ctx *ctx)
{
    char *line;
    const char *path = fx_reader_path(r);
    int got = fx_reader_next(r, &line, ctx);
    if (got < 0) return (fx_code)got;
    if (got == 0)
        return FX_FAIL_IN(ctx, FX_EPARSE, path, 1, "empty file: expected the "
                          "'%%%%MatrixMarket' banner");
    fx_code rc = parse_banner(r, line, info, ctx);
    if (rc) return rc;
    while ((got = fx_reader_next(r, &line, ctx)) == 1)
        if (line[0] != '%' && !is_blank(line)) break;
    if (got < 0) return (fx_code)got;
    const long ln = fx_reader_lineno(r);
    if (got == 0)
        return FX_FAIL_IN(ctx, FX_EPARSE, path, ln + 1, "unexpected end of file: "
                          "expected the size line");
    char *s = line, *t[4];
    int n = 0;
    while (n < 4 && next_token(&s, &t[n])) n++;
    const int want = info->is_array ? 2 : 3;
    if (n != want)
        return FX_FAIL_IN(ctx, FX_EPARSE, path, ln, "size line: expected %s, got "
                          "%d numbers", info->is_array ? "'rows cols'" :
                          "'rows cols entries'", n);
    if ((rc = parse_count(path, ln, t[0], &info->nrow, "rows", ctx)) ||
        (rc = parse_count(path, ln, t[1], &info->ncol, "columns", ctx)))
        return rc;
    if (info->symmetry == FX_MM_SYMMETRIC && info->nrow != info->ncol)
        return FX_FAIL_IN(ctx, FX_EPARSE, path, ln, "a symmetric matrix must be "
                          "square, got %lld x %lld", info->nrow, info->ncol);
    if (info->is_array) {
        info->nnz = info->symmetry == FX_MM_SYMMETRIC
                        ? info->nrow * (info->nrow + 1) / 2 : info->nrow * info->ncol;
    } else {
        if ((rc = parse_count(path, ln, t[2], &info->nnz, "entries", ctx))) return rc;
        long long cap = info->symmetry == FX_MM_SYMMETRIC
                            ? info->nrow * (info->nrow + 1) / 2
                            : info->nrow * info->ncol;
        if (info->nrow && info->ncol && info->nnz > cap)
            return FX_FAIL_IN(ctx, FX_EPARSE, path, ln, "%lld entries declared "
                              "but a %lld x %lld matrix holds at most %lld",
                              info->nnz, info->nrow, info->ncol, cap);
    }
    return FX_OK;
}

/* Reads one value line: "i j [v]" (coordinate) or "v" (array). */
static fx_code read_entry(fx_reader *r, const fx_mm_info *info, long long *i,
                          long long *j, double *v, fx_ctx *ctx)
{
    char *line;
    const char *path = fx_reader_path(r);
    int got;
    while ((got = fx_reader_next(r, &line, ctx)) == 1)
        if (line[0] != '%' && !is_blank(line)) break;
    if (got < 0) return (fx_code)got;
    const long ln = fx_reader_lineno(r);
    if (got == 0)
        return FX_FAIL_IN(ctx, FX_EPARSE, path, ln, "unexpected end of file: "
                          "%lld entries declared, fewer found", info->nnz);
    char *s = line, *t[4];
    int n = 0;
    while (n < 4 && next_token(&s, &t[n])) n++;
    const int want = info->is_array ? 1 : (info->field == FX_MM_PATTERN ? 2 : 3);
    if (n != want)
        return FX_FAIL_IN(ctx, FX_EPARSE, path, ln, "expected %d fields (%s), "
                          "got %d", want, info->is_array ? "value" :
                          want == 2 ? "row col" : "row col value", n);
    *v = 1.0;
    if (!info->is_array) {
        long a, b;
        if (!fx_parse_long(t[0], &a) || !fx_parse_long(t[1], &b) || a < 1 ||
            b < 1 || a > info->nrow || b > info->ncol)
            return FX_FAIL_IN(ctx, FX_EPARSE, path, ln, "index (%s, %s) outside "
                              "1..%lld x 1..%lld", t[0], t[1], info->nrow, info->ncol);
        *i = a - 1;
        *j = b - 1;
    }
    const char *vt = info->is_array ? t[0] : (want == 3 ? t[2] : NULL);
    if (vt) {
        if (info->field == FX_MM_INTEGER) {
            long iv;
            if (!fx_parse_long(vt, &iv))
                return FX_FAIL_IN(ctx, FX_EPARSE, path, ln, "value '%s' is not "
                                  "an integer", vt);
            *v = (double)iv;
        } else if (!fx_parse_double(vt, v)) {
            return FX_FAIL_IN(ctx, FX_EPARSE, path, ln, "value '%s' is not a "
                              "finite number", vt);
        }
    }
    return FX_OK;
}

/* Rows or columns a coordinate file may leave empty beyond 4 per entry:
 * the reader's memory then follows what the file holds, not its header. */
#define MM_EMPTY_SLACK 1024

/* A dense matrix from a file that cannot hold it is refused before it is
 * allocated: an array file takes at least 2 bytes a value, and a
 * coordinate file gets at most 16 values a byte (plus 1M). */
static fx_code check_held(const char *path, const fx_mm_info *info, fx_ctx *ctx)
{
    struct stat sb;
    if (stat(path, &sb) != 0) return FX_OK;   /* the reader reports what fails */
    const long long bytes = (long long)sb.st_size;
    const long long values = info->nrow * info->ncol;
    if (info->is_array ? 2 * info->nnz > bytes : values > (1LL << 20) + 16 * bytes)
        return FX_FAIL_IN(ctx, FX_EPARSE, path, 0, "the header declares a %lld x %lld "
                          "matrix, more than the file's %lld bytes can hold",
                          info->nrow, info->ncol, bytes);
    return FX_OK;
}

/* Confirms nothing but comments and blanks follow the declared entries. */
static fx_code read_trailer(fx_reader *r, const fx_mm_info *info, fx_ctx *ctx)
{
    char *line;
    int got;
    while ((got = fx_reader_next(r, &line, ctx)) == 1)
        if (line[0] != '%' && !is_blank(line))
            return FX_FAIL_IN(ctx, FX_EPARSE, fx_reader_path(r), fx_reader_lineno(r),
                              "more entries than the %lld declared", info->nnz);
    return got < 0 ? (fx_code)got : FX_OK;
}

fx_code fx_mm_read_sparse(const char *path, cholmod_sparse **out,
                          fx_mm_info *pinfo, fx_ctx *ctx)
{
    fx_reader *r = NULL;
    fx_coo *t = NULL;
    fx_mm_info info = {0};
    fx_code rc = fx_reader_open(&r, path, ctx);
    if (rc) return rc;
    if ((rc = read_header(r, &info, ctx))) goto done;
    const int sym = info.symmetry == FX_MM_SYMMETRIC;
    /* Grow as entries arrive instead of trusting the declared count: a
     * first guess of at most what the file's bytes can hold ("1 1 1\n"),
     * or a 77-byte file claiming 1e9 entries would get 24 MB at once. */
    struct stat sb;
    const long long fits = stat(path, &sb) == 0 ? (long long)sb.st_size / 6 + 1 : 1 << 20;
    long long guess = info.nnz < fits ? info.nnz : fits;
    size_t hint = guess < 1 << 20 ? (size_t)guess : 1 << 20;
    if ((rc = fx_coo_create(&t, info.nrow, info.ncol, sym, hint, ctx))) goto done;
    long long row = 0, col = 0;
    for (long long k = 0; k < info.nnz; k++) {
        long long i, j;
        double v;
        if ((rc = read_entry(r, &info, &i, &j, &v, ctx))) goto done;
        if (info.is_array) {         /* column-major; symmetric: lower part */
            i = row;
            j = col;
            if (++row == info.nrow) {
                col++;
                row = sym ? col : 0;
            }
        } else if (sym && i < j) {
            rc = FX_FAIL_IN(ctx, FX_EPARSE, path, fx_reader_lineno(r),
                            "entry (%lld, %lld) above the diagonal of a "
                            "symmetric file (only the lower triangle may be given)",
                            i + 1, j + 1);
            goto done;
        }
        if (info.is_array && v == 0.0) continue;
        if ((rc = fx_coo_add(t, (fx_idx)i, (fx_idx)j, v, ctx))) goto done;
    }
    if ((rc = read_trailer(r, &info, ctx))) goto done;
    /* Compressed columns take memory by the dimension: trust the header's
     * dimension only as far as the entries the file holds support it. */
    const long long held = (long long)fx_coo_nnz(t);
    const long long dim = info.nrow > info.ncol ? info.nrow : info.ncol;
    if (dim > MM_EMPTY_SLACK + 4 * held) {
        rc = FX_FAIL_IN(ctx, FX_EPARSE, path, 0, "the header declares %lld x %lld but the "
                        "file holds %lld nonzero entries (at most 4 rows or columns per "
                        "entry beyond the first %d may be empty)", info.nrow, info.ncol, held,
                        MM_EMPTY_SLACK);
        goto done;
    }
    if ((rc = fx_coo_to_sparse(t, out, ctx))) {
        if (rc == FX_ENOMEM) {   /* name the file the memory was for */
            fx_ctx_clear(ctx);
            rc = FX_FAIL_IN(ctx, FX_ENOMEM, path, 0, "out of memory for its %lld x %lld "
                            "matrix of %lld entries", info.nrow, info.ncol, held);
        }
        goto done;
    }
    if (pinfo) *pinfo = info;
done:
    fx_coo_destroy(&t);
    fx_reader_close(&r);
    return rc;
}

fx_code fx_mm_read_dense(const char *path, double **out, size_t *pnrow,
                         size_t *pncol, fx_ctx *ctx)
{
    fx_reader *r = NULL;
    fx_mm_info info = {0};
    double *X = NULL;
    fx_code rc = fx_reader_open(&r, path, ctx);
    if (rc) return rc;
    if ((rc = read_header(r, &info, ctx))) goto done;
    if (info.nrow * info.ncol > (1LL << 31)) {
        rc = FX_FAIL_IN(ctx, FX_EUNSUP, path, 2, "a dense %lld x %lld matrix is "
                        "too large to read as dense", info.nrow, info.ncol);
        goto done;
    }
    const size_t m = (size_t)info.nrow;
    const int sym = info.symmetry == FX_MM_SYMMETRIC;
    /* Coordinate entries are few: check the file holds them before the
     * dense matrix is allocated (an array file holds every value, so
     * its size bounds the header's claim). */
    if ((rc = check_held(path, &info, ctx))) goto done;
    X = fx_calloc(ctx, m * (size_t)info.ncol, sizeof *X);
    if (!X) {
        fx_ctx_clear(ctx);
        rc = FX_FAIL_IN(ctx, FX_ENOMEM, path, 0, "out of memory for its dense %lld x %lld "
                        "matrix", info.nrow, info.ncol);
        goto done;
    }
    long long row = 0, col = 0;
    for (long long k = 0; k < info.nnz; k++) {
        long long i, j;
        double v;
        if ((rc = read_entry(r, &info, &i, &j, &v, ctx))) goto done;
        if (info.is_array) {
            i = row;
            j = col;
            if (++row == info.nrow) {
                col++;
                row = sym ? col : 0;
            }
        }
        X[(size_t)i + (size_t)j * m] += v;
        if (sym && i != j) X[(size_t)j + (size_t)i * m] += v;
    }
    if ((rc = read_trailer(r, &info, ctx))) goto done;
    *out = X;
    X = NULL;
    *pnrow = m;
    *pncol = (size_t)info.ncol;
done:
    free(X);
    fx_reader_close(&r);
    return rc;
}

static void write_comment(FILE *fp, const char *comment)
{
    if (!comment) return;
    const char *s = comment;
    while (*s) {
        const char *e = strchr(s, '\n');
        size_t len = e ? (size_t)(e - s) : strlen(s);
        fprintf(fp, "%% %.*s\n", (int)len, s);
        s += len + (e != NULL);
    }
}

fx_code fx_mm_write_sparse(const char *path, const cholmod_sparse *A,
                           const char *comment, fx_ctx *ctx)
{
    fx_ofile *of = NULL;
    fx_code rc = fx_ofile_open(&of, path, ctx);
    if (rc) return rc;
    FILE *fp = fx_ofile_stream(of);
    const fx_idx *Ap = A->p, *Ai = A->i;
    const double *Ax = A->x;
    const fx_idx *Anz = A->packed ? NULL : A->nz;
    /* Count what is written: for symmetric storage, one triangle. */
    long long nnz = 0;
    for (size_t j = 0; j < A->ncol; j++) {
        fx_idx end = Anz ? Ap[j] + Anz[j] : Ap[j + 1];
        for (fx_idx p = Ap[j]; p < end; p++)
            if (!A->stype || (A->stype > 0 ? Ai[p] <= (fx_idx)j : Ai[p] >= (fx_idx)j))
                nnz++;
    }
    fprintf(fp, "%%%%MatrixMarket matrix coordinate real %s\n",
            A->stype ? "symmetric" : "general");
    write_comment(fp, comment);
    fprintf(fp, "%zu %zu %lld\n", A->nrow, A->ncol, nnz);
    for (size_t j = 0; j < A->ncol; j++) {
        fx_idx end = Anz ? Ap[j] + Anz[j] : Ap[j + 1];
        for (fx_idx p = Ap[j]; p < end; p++) {
            fx_idx i = Ai[p];
            if (A->stype > 0 && i > (fx_idx)j) continue;
            if (A->stype < 0 && i < (fx_idx)j) continue;
            /* The file holds the lower triangle: write (j, i) for upper. */
            if (A->stype > 0)
                fprintf(fp, "%zu %lld %.17g\n", j + 1, (long long)i + 1, Ax[p]);
            else
                fprintf(fp, "%lld %zu %.17g\n", (long long)i + 1, j + 1, Ax[p]);
        }
    }
    return fx_ofile_commit(&of, ctx);
}

fx_code fx_mm_write_dense(const char *path, const double *X, size_t nrow,
                          size_t ncol, size_t ld, const char *comment, fx_ctx *ctx)
{
    fx_ofile *of = NULL;
    fx_code rc = fx_ofile_open(&of, path, ctx);
    if (rc) return rc;
    FILE *fp = fx_ofile_stream(of);
    fprintf(fp, "%%%%MatrixMarket matrix array real general\n");
    write_comment(fp, comment);
    fprintf(fp, "%zu %zu\n", nrow, ncol);
    for (size_t j = 0; j < ncol; j++)
        for (size_t i = 0; i < nrow; i++) fprintf(fp, "%.17g\n", X[i + j * ld]);
    return fx_ofile_commit(&of, ctx);
}
