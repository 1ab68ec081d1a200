/* Rutherford-Boeing (Harwell-Boeing successor) matrices through
 * SuiteSparse's RBio.  RBio sizes its arrays from the header, so the header
 * is checked here against the file's size first. */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "fe_read_impl.h"
#include "flexcms/io.h"

#ifdef FX_HAVE_RBIO
#include <RBio.h>

static const char *rbio_error(long status)
{
    switch (status) {
    case RBIO_CP_INVALID: return "column pointers are invalid";
    case RBIO_ROW_INVALID: return "row indices are out of range";
    case RBIO_DUPLICATE: return "an entry is given twice";
    case RBIO_EXTRANEOUS: return "a symmetric matrix has entries above the diagonal";
    case RBIO_TYPE_INVALID: return "the matrix type (RSA, RUA, ...) is invalid";
    case RBIO_DIM_INVALID: return "the dimensions are invalid";
    case RBIO_JUMBLED: return "row indices are not sorted";
    case RBIO_OUT_OF_MEMORY: return "out of memory";
    case RBIO_UNSUPPORTED: return "finite-element (elemental) form is not supported";
    case RBIO_HEADER_IOERROR: return "the header cannot be read";
    case RBIO_CP_IOERROR: return "the column pointers cannot be read";
    case RBIO_ROW_IOERROR: return "the row indices cannot be read";
    case RBIO_VALUE_IOERROR: return "the values cannot be read";
    case RBIO_FILE_IOERROR: return "the file cannot be read";
    default: return "RBio error";
    }
}

/* Header lines 3: "mxtype nrow ncol nnz [neltvl]"; each count must be
 * backed by at least one byte of the file per item. */
static fx_code check_header(const char *path, fx_ctx *ctx)
{
    struct stat sb;
    if (stat(path, &sb) != 0)
        return FX_FAIL_IN(ctx, FX_EIO, path, 0, "cannot open: %s", strerror(errno));
    fx_reader *r = NULL;
    fx_code rc = fx_reader_open(&r, path, ctx);
    if (rc) return rc;
    char *line = NULL;
    int got = 0;
    for (int k = 0; k < 3 && (got = fx_reader_next(r, &line, ctx)) == 1; k++) {}
    if (got != 1) {
        fx_reader_close(&r);
        return got < 0 ? (fx_code)got
                       : FX_FAIL_IN(ctx, FX_EPARSE, path, 1, "truncated Rutherford-Boeing "
                                    "header: expected 4 lines");
    }
    char type[4] = "";
    long long nrow, ncol, nnz;
    int n = sscanf(line, "%3s %lld %lld %lld", type, &nrow, &ncol, &nnz);
    const long long size = (long long)sb.st_size;
    if (n != 4)
        rc = FX_FAIL_IN(ctx, FX_EPARSE, path, 3, "expected 'type nrow ncol nnz' on the "
                        "third header line");
    else if (strlen(type) != 3 || !strchr("rRpP", type[0]) || !strchr("aA", type[2]))
        rc = FX_FAIL_IN(ctx, FX_EUNSUP, path, 3, "matrix type '%s': expected a real or "
                        "pattern assembled matrix (RSA, RUA, PSA, ...)", type);
    else if (nrow < 0 || ncol < 0 || nnz < 0 || nrow > size || ncol > size || nnz > size)
        rc = FX_FAIL_IN(ctx, FX_EPARSE, path, 3, "sizes %lld x %lld with %lld entries: "
                        "negative, or more than the %lld bytes of the file hold", nrow, ncol,
                        nnz, size);
    fx_reader_close(&r);
    return rc;
}

static fx_code read_rb(const char *path, cholmod_sparse **out, fx_ctx *ctx)
{
    fx_code rc = check_header(path, ctx);
    if (rc) return rc;
    char title[73], key[9], mtype[4], name[4096];
    SuiteSparse_long nrow, ncol, mkind, skind, asize, znz;
    SuiteSparse_long *Ap = NULL, *Ai = NULL, *Zp = NULL, *Zi = NULL;
    double *Ax = NULL, *Az = NULL;
    snprintf(name, sizeof name, "%s", path);
    SuiteSparse_long st = RBread(name, 0, 0, title, key, mtype, &nrow, &ncol, &mkind, &skind,
                                 &asize, &znz, &Ap, &Ai, &Ax, &Az, &Zp, &Zi);
    cholmod_common *cc = (cholmod_common *)fx_cholmod(ctx);
    cholmod_sparse *A = NULL;
    if (st < 0) {
        rc = FX_FAIL_IN(ctx, FX_EPARSE, path, 0, "Rutherford-Boeing: %s (RBio %ld)",
                        rbio_error((long)st), (long)st);
    } else if (nrow != ncol || mkind == 2 || (skind != 1 && skind != 0)) {
        rc = FX_FAIL_IN(ctx, FX_EPARSE, path, 3, "expected a square real matrix, symmetric "
                        "or not, got %s %ld x %ld", mtype, (long)nrow, (long)ncol);
    } else {
        const size_t nz = (size_t)Ap[ncol];
        A = cholmod_l_allocate_sparse((size_t)nrow, (size_t)ncol, nz, 1, 1,
                                      skind == 1 ? -1 : 0, CHOLMOD_REAL, cc);
        if (!A) {
            rc = fx_cholmod_fail(ctx, "Rutherford-Boeing matrix");
        } else {
            memcpy(A->p, Ap, ((size_t)ncol + 1) * sizeof *Ap);
            memcpy(A->i, Ai, nz * sizeof *Ai);
            for (size_t k = 0; k < nz; k++)   /* pattern files: ones */
                ((double *)A->x)[k] = Ax ? Ax[k] : 1.0;
            for (size_t k = 0; k < nz && !rc; k++)
                if (!isfinite(((double *)A->x)[k]))
                    rc = FX_FAIL_IN(ctx, FX_EPARSE, path, 0, "value %zu is not finite", k + 1);
        }
    }
    SuiteSparse_free(Ap);
    SuiteSparse_free(Ai);
    SuiteSparse_free(Ax);
    SuiteSparse_free(Az);
    SuiteSparse_free(Zp);
    SuiteSparse_free(Zi);
    if (!rc && A->stype < 0) {   /* lower-stored symmetric: upper by transposing */
        cholmod_sparse *U = cholmod_l_transpose(A, 1, cc);
        fx_sparse_free(&A, ctx);
        if (!U) return fx_cholmod_fail(ctx, "transpose");
        *out = U;
        return FX_OK;
    }
    if (!rc) return fe__symmetrize(&A, path, out, ctx);
    fx_sparse_free(&A, ctx);
    return rc;
}
#endif

fx_code fe__read_rb(const char *path, cholmod_sparse **out, fx_ctx *ctx)
{
#ifdef FX_HAVE_RBIO
    return read_rb(path, out, ctx);
#else
    (void)out;
    return FX_FAIL_IN(ctx, FX_EUNSUP, path, 0, "Rutherford-Boeing files need SuiteSparse's "
                      "RBio, which this build does not have");
#endif
}
