/* Matrix Market, atomic output and the status type. */
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include "flexcms/io.h"
#include "fx_test.h"

static char dir[256];

static void write_text(const char *path, const char *text)
{
    FILE *fp = fopen(path, "wb");
    fputs(text, fp);
    fclose(fp);
}

static int exists(const char *path)
{
    struct stat sb;
    return stat(path, &sb) == 0;
}

/* Doubles that printf with fewer digits would change. */
static const double awkward[] = {1.0 / 3.0, -2.0 / 7.0, 1e-300, 6.02214076e23,
                                 4.9406564584124654e-324, 0.1, -1.7976931348623157e308};

static void test_roundtrip(fx_ctx *ctx)
{
    const int n = 7;
    fx_coo *t = NULL;
    EXPECT_OK(ctx, fx_coo_create(&t, n, n, 1, 0, ctx));
    for (int j = 0; j < n; j++) {
        EXPECT_OK(ctx, fx_coo_add(t, j, j, awkward[j], ctx));
        if (j) EXPECT_OK(ctx, fx_coo_add(t, j - 1, j, awkward[n - j], ctx));
    }
    cholmod_sparse *A = NULL, *B = NULL;
    EXPECT_OK(ctx, fx_coo_to_sparse(t, &A, ctx));
    char path[300];
    snprintf(path, sizeof path, "%s/sym.mtx", dir);
    EXPECT_OK(ctx, fx_mm_write_sparse(path, A, "test matrix\nsecond line", ctx));
    fx_mm_info info;
    EXPECT_OK(ctx, fx_mm_read_sparse(path, &B, &info, ctx));
    EXPECT(info.symmetry == FX_MM_SYMMETRIC);
    EXPECT_EQ_INT(info.nnz, 2 * n - 1);
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++)
            EXPECT(fx_sparse_get(A, i, j) == fx_sparse_get(B, i, j));   /* exact */

    /* General rectangular, and dense array files. */
    cholmod_sparse *R = NULL, *R2 = NULL;
    const fx_idx rows[3] = {0, 2, 4}, cols[2] = {1, 3};
    EXPECT_OK(ctx, fx_sparse_submatrix(A, rows, 3, cols, 2, &R, ctx));
    snprintf(path, sizeof path, "%s/gen.mtx", dir);
    EXPECT_OK(ctx, fx_mm_write_sparse(path, R, NULL, ctx));
    EXPECT_OK(ctx, fx_mm_read_sparse(path, &R2, &info, ctx));
    EXPECT(info.symmetry == FX_MM_GENERAL && R2->nrow == 3 && R2->ncol == 2);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 2; j++)
            EXPECT(fx_sparse_get(R, i, j) == fx_sparse_get(R2, i, j));
    double X[6] = {awkward[0], awkward[1], awkward[2], awkward[3], awkward[4], 0};
    snprintf(path, sizeof path, "%s/dense.mtx", dir);
    EXPECT_OK(ctx, fx_mm_write_dense(path, X, 3, 2, 3, NULL, ctx));
    double *Y = NULL;
    size_t m = 0, k = 0;
    EXPECT_OK(ctx, fx_mm_read_dense(path, &Y, &m, &k, ctx));
    EXPECT(m == 3 && k == 2);
    for (int i = 0; Y && i < 6; i++) EXPECT(X[i] == Y[i]);
    free(Y);

    /* Integer, pattern and symmetric array files as other tools write them. */
    snprintf(path, sizeof path, "%s/int.mtx", dir);
    write_text(path, "%%MatrixMarket matrix coordinate integer general\n"
                     "% comment\n\n2 3 2\n1 3 -4\n2 1 7\n");
    cholmod_sparse *I = NULL;
    EXPECT_OK(ctx, fx_mm_read_sparse(path, &I, &info, ctx));
    EXPECT(I && fx_sparse_get(I, 0, 2) == -4 && fx_sparse_get(I, 1, 0) == 7);
    snprintf(path, sizeof path, "%s/pat.mtx", dir);
    write_text(path, "%%MatrixMarket matrix coordinate pattern symmetric\n2 2 2\n1 1\n2 1\n");
    cholmod_sparse *P = NULL;
    EXPECT_OK(ctx, fx_mm_read_sparse(path, &P, &info, ctx));
    EXPECT(P && fx_sparse_get(P, 0, 1) == 1 && fx_sparse_get(P, 1, 1) == 0);
    snprintf(path, sizeof path, "%s/symarr.mtx", dir);
    write_text(path, "%%MatrixMarket matrix array real symmetric\r\n2 2\r\n1\r\n2\r\n3\r\n");
    double *S = NULL;
    EXPECT_OK(ctx, fx_mm_read_dense(path, &S, &m, &k, ctx));
    EXPECT(S && S[0] == 1 && S[1] == 2 && S[2] == 2 && S[3] == 3);
    free(S);

    fx_sparse_free(&A, ctx);
    fx_sparse_free(&B, ctx);
    fx_sparse_free(&R, ctx);
    fx_sparse_free(&R2, ctx);
    fx_sparse_free(&I, ctx);
    fx_sparse_free(&P, ctx);
    fx_coo_destroy(&t);
}

/* Each bad file gives FX_EPARSE (or EUNSUP) naming the file and the line. */
static void test_bad_files(fx_ctx *ctx)
{
#define LIT(s) s, sizeof(s) - 1  /* explicit length: one case has a NUL */
    static const struct { const char *text; size_t len; long line; const char *says; } bad[] = {
        {LIT(""), 1, "empty file"},
        {LIT("%%MatrixMarket matrix coordinate real general\n"), 2, "size line"},
        {LIT("%%MatrixMarket matrix coordinate complex general\n1 1 1\n1 1 1 0\n"), 1, "complex"},
        {LIT("%%MatrixMarket tensor coordinate real general\n"), 1, "banner"},
        {LIT("%%MatrixMarket matrix coordinate real general\n2 2\n"), 2, "rows cols entries"},
        {LIT("%%MatrixMarket matrix coordinate real general\n-2 2 1\n"), 2, "non-negative"},
        {LIT("%%MatrixMarket matrix coordinate real general\n2 2 9\n"), 2, "at most 4"},
        {LIT("%%MatrixMarket matrix coordinate real general\n2 2 2\n1 1 1.0\n"), 3, "fewer found"},
        {LIT("%%MatrixMarket matrix coordinate real general\n2 2 1\n1 1 1.0\n2 2 1\n"), 4, "more entries"},
        {LIT("%%MatrixMarket matrix coordinate real general\n2 2 1\n3 1 1.0\n"), 3, "outside"},
        {LIT("%%MatrixMarket matrix coordinate real general\n2 2 1\n1 1 nan\n"), 3, "finite"},
        {LIT("%%MatrixMarket matrix coordinate real general\n2 2 1\n1 1 1e999\n"), 3, "finite"},
        {LIT("%%MatrixMarket matrix coordinate real general\n2 2 1\n1 1 1x\n"), 3, "finite"},
        {LIT("%%MatrixMarket matrix coordinate real symmetric\n2 2 1\n1 2 1\n"), 3, "above the diagonal"},
        {LIT("%%MatrixMarket matrix coordinate real symmetric\n2 3 1\n"), 2, "square"},
        {LIT("%%MatrixMarket matrix array real general\n2 2\n1\n2\n3\n"), 5, "fewer found"},
        {LIT("%%MatrixMarket matrix coordinate real general\n"
             "99999999999999 99999999999999 1\n"), 2, "sane size"},
        {LIT("%%MatrixMarket matrix coordinate real general\n2 2 1\n1\0 1 1\n"), 3, "NUL"},
    };
    char path[300];
    snprintf(path, sizeof path, "%s/bad.mtx", dir);
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        FILE *fp = fopen(path, "wb");
        fwrite(bad[k].text, 1, bad[k].len, fp);
        fclose(fp);
        cholmod_sparse *A = NULL;
        fx_code rc = fx_mm_read_sparse(path, &A, NULL, ctx);
        const fx_status *st = fx_ctx_status(ctx);
        EXPECT(rc == FX_EPARSE || rc == FX_EUNSUP);
        EXPECT(A == NULL);
        EXPECT_EQ_INT(st->input_line, bad[k].line);
        EXPECT_STR_CONTAINS(st->input, "bad.mtx");
        EXPECT_STR_CONTAINS(st->msg, bad[k].says);
        fx_ctx_clear(ctx);
    }
}

/* The header's dimension is a claim: memory follows the entries held.
 * Before, a 77-byte file declaring 200000000 x 200000000 took 4.9 GB and
 * was read; one declaring 2e9 ended in an out-of-memory naming no file. */
static void test_claimed_size(fx_ctx *ctx)
{
    static const char *const huge[] = {
        "%%MatrixMarket matrix coordinate real symmetric\n200000000 200000000 1\n1 1 1.0\n",
        "%%MatrixMarket matrix coordinate real general\n2000000000 2000000000 1\n5 7 1.0\n",
        "%%MatrixMarket matrix coordinate real general\n3 2000000000 1\n1 1 1.0\n",
    };
    char path[300];
    snprintf(path, sizeof path, "%s/claim.mtx", dir);
    for (size_t k = 0; k < sizeof huge / sizeof huge[0]; k++) {
        write_text(path, huge[k]);
        cholmod_sparse *A = NULL;
        EXPECT_EQ_INT(fx_mm_read_sparse(path, &A, NULL, ctx), FX_EPARSE);
        EXPECT(A == NULL);
        EXPECT_STR_CONTAINS(fx_ctx_status(ctx)->input, "claim.mtx");
        EXPECT_STR_CONTAINS(fx_ctx_status(ctx)->msg, "but the file holds 1 nonzero entries");
        fx_ctx_clear(ctx);
        double *X = NULL;
        size_t m, n;
        EXPECT_EQ_INT(fx_mm_read_dense(path, &X, &m, &n, ctx), FX_EUNSUP);
        fx_ctx_clear(ctx);
    }
    /* A dense array that its file cannot hold is refused before allocating. */
    write_text(path, "%%MatrixMarket matrix array real general\n40000 40000\n1\n2\n");
    double *X = NULL;
    size_t m, n;
    EXPECT_EQ_INT(fx_mm_read_dense(path, &X, &m, &n, ctx), FX_EPARSE);
    EXPECT_STR_CONTAINS(fx_ctx_status(ctx)->msg, "more than the file's");
    fx_ctx_clear(ctx);
    /* Empty rows and columns within the slack are still a matrix: 1000 x 1000
     * with 3 entries: 1000 <= 1024 + 4 x 3. */
    write_text(path, "%%MatrixMarket matrix coordinate real general\n1000 1000 3\n"
                     "1 1 1.0\n500 2 -2.5\n1000 1000 3.0\n");
    cholmod_sparse *A = NULL;
    EXPECT_OK(ctx, fx_mm_read_sparse(path, &A, NULL, ctx));
    if (A) {
        EXPECT(A->nrow == 1000 && A->ncol == 1000);
        EXPECT(fx_sparse_get(A, 499, 1) == -2.5 && fx_sparse_get(A, 999, 999) == 3.0);
        fx_sparse_free(&A, ctx);
    }
}

static void test_atomic(fx_ctx *ctx)
{
    char path[300];
    snprintf(path, sizeof path, "%s/out.txt", dir);
    fx_ofile *f = NULL;
    EXPECT_OK(ctx, fx_ofile_open(&f, path, ctx));
    fprintf(fx_ofile_stream(f), "partial");
    EXPECT(!exists(path));                  /* nothing visible before commit */
    char tmp[300];
    snprintf(tmp, sizeof tmp, "%s", fx_ofile_tmpname(f));
    EXPECT(exists(tmp));
    fx_ofile_abort(&f);
    EXPECT(!exists(path) && !exists(tmp) && f == NULL);
    EXPECT_OK(ctx, fx_ofile_open(&f, path, ctx));
    fprintf(fx_ofile_stream(f), "whole");
    EXPECT_OK(ctx, fx_ofile_commit(&f, ctx));
    EXPECT(exists(path) && f == NULL);
    struct stat sb;
    EXPECT(stat(path, &sb) == 0 && (sb.st_mode & 0044) == 0044);  /* not 0600 */

    /* A folder that does not exist: an error naming the path. */
    char nodir[320];
    snprintf(nodir, sizeof nodir, "%s/missing/out.txt", dir);
    EXPECT(fx_ofile_open(&f, nodir, ctx) == FX_EIO);
    EXPECT_STR_CONTAINS(fx_ctx_status(ctx)->input, "missing/out.txt");
    fx_ctx_clear(ctx);
}

/* CSV fields (RFC 4180): a name with a comma or a quote is one quoted
 * field, read back whole; plain names stay as they are. */
static void test_csv(void)
{
    FILE *fp = tmpfile();
    fputs("t (s)", fp);
    fx_csv_field(fp, 1, "A,1", ".angle (rad)");
    fx_csv_field(fp, 1, "say \"hi\"", "");
    fx_csv_field(fp, 1, "plain", " (m)");
    rewind(fp);
    char line[256];
    EXPECT(fgets(line, sizeof line, fp) != NULL);
    fclose(fp);
    EXPECT(!strcmp(line, "t (s),\"A,1.angle (rad)\",\"say \"\"hi\"\"\",plain (m)"));
    const char *want[] = {"t (s)", "A,1.angle (rad)", "say \"hi\"", "plain (m)"};
    char *rest = line, *f;
    int k = 0;
    while ((f = fx_csv_next(&rest)) != NULL && k < 4) EXPECT_STR_CONTAINS(f, want[k++]);
    EXPECT(k == 4 && f == NULL);
}

static void test_status(fx_ctx *ctx)
{
    FX_FAIL_IN(ctx, FX_EPARSE, "data/link1.inp", 42, "element: expected %d integers", 3);
    FX_FAIL(ctx, FX_ENOMEM, "second failure must not overwrite the first");
    char buf[512];
    fx_status_format(fx_ctx_status(ctx), buf, sizeof buf);
    EXPECT(strcmp(buf, "data/link1.inp:42: malformed input: element: expected 3 integers") == 0);
    fx_ctx_clear(ctx);
    FX_FAIL_AT_OFFSET(ctx, FX_EPARSE, "mesh.msh", 1234, "bad element block");
    fx_status_format(fx_ctx_status(ctx), buf, sizeof buf);
    EXPECT(strcmp(buf, "mesh.msh: byte 1234: malformed input: bad element block") == 0);
    fx_ctx_clear(ctx);
    EXPECT(fx_ctx_code(ctx) == FX_OK);
    /* Context added to a failure keeps it: prefixed, recoded, relocated. */
    FX_FAIL(ctx, FX_ENOTSPD, "K: not positive definite at column %d", 7);
    EXPECT(FX_PREFIX_IN(ctx, FX_EPARSE, "study.yaml", 12, "column %d", 5) == FX_EPARSE);
    fx_status_format(fx_ctx_status(ctx), buf, sizeof buf);
    EXPECT(strcmp(buf, "study.yaml:12: malformed input: column 5: K: not positive definite "
                  "at column 7") == 0);
    EXPECT(FX_PREFIX(ctx, FX_ESINGULAR, "%s", "") == FX_ESINGULAR);
    EXPECT_STR_CONTAINS(fx_ctx_status(ctx)->msg, "column 5: K: not");
    EXPECT_STR_CONTAINS(fx_ctx_status(ctx)->input, "study.yaml");
    fx_ctx_clear(ctx);
    FX_PREFIX(ctx, FX_EINVAL, "nothing before");      /* records a failure of its own */
    EXPECT(fx_ctx_code(ctx) == FX_EINVAL && !strcmp(fx_ctx_status(ctx)->msg, "nothing before"));
    /* a path, a message and a context of any length come whole (they were
     * cut at 255 and 767 bytes) */
    fx_ctx_clear(ctx);
    enum { LONG = 5000 };
    char *path = malloc(LONG + 1), *name = malloc(LONG + 1);
    memset(path, 'p', LONG);
    memset(name, 'n', LONG);
    path[LONG] = name[LONG] = 0;
    path[LONG - 1] = name[LONG - 1] = 'Z';
    FX_FAIL_IN(ctx, FX_EPARSE, path, 9, "no body '%s'", name);
    EXPECT_EQ_INT(strlen(fx_ctx_status(ctx)->input), LONG);
    EXPECT_EQ_INT(strlen(fx_ctx_status(ctx)->msg), LONG + 10);
    FX_PREFIX(ctx, FX_EINVAL, "%s", name);
    EXPECT_EQ_INT(strlen(fx_ctx_status(ctx)->msg), 2 * LONG + 12);
    EXPECT(!strncmp(fx_ctx_status(ctx)->msg, name, LONG) &&
           !strncmp(fx_ctx_status(ctx)->msg + LONG, ": no body 'n", 12) &&
           !strcmp(fx_ctx_status(ctx)->msg + 2 * LONG + 10, "Z'"));
    FILE *fp = tmpfile();
    fx_status_print(fp, fx_ctx_status(ctx));
    EXPECT_EQ_INT(ftell(fp), LONG + 4 + (long)strlen("invalid argument") + 2 + 2 * LONG + 12);
    fclose(fp);
    fx_ctx_clear(ctx);
    EXPECT(fx_ctx_status(ctx)->msg[0] == 0 && fx_ctx_status(ctx)->input[0] == 0);
    free(path);
    free(name);
    /* Timings accumulate per phase. */
    fx_timing_add(ctx, "a", 1.0);
    fx_timing_add(ctx, "b", 2.0);
    fx_timing_add(ctx, "a", 0.5);
    EXPECT_EQ_INT(fx_timing_count(ctx), 2);
    EXPECT_NEAR(fx_timing_seconds(ctx, 0), 1.5, 0, 0);
    /* Number parsing is strict. */
    double d;
    long l;
    EXPECT(fx_parse_double("1.5e3", &d) && d == 1500);
    EXPECT(!fx_parse_double("1.5e3x", &d) && !fx_parse_double("inf", &d));
    EXPECT(!fx_parse_double("", &d) && !fx_parse_long("12.5", &l));
    EXPECT(fx_parse_long(" -12 ", &l) && l == -12);
}

int main(void)
{
    if (!fx_test_mkdtemp(dir, sizeof dir, "fx_test_io")) return 1;
    test_csv();
    fx_ctx *ctx = fx_ctx_create();
    test_roundtrip(ctx);
    test_bad_files(ctx);
    test_claimed_size(ctx);
    test_atomic(ctx);
    test_status(ctx);
    fx_ctx_destroy(&ctx);
    if (!fx_test_rmtree(dir)) fprintf(stderr, "could not remove %s\n", dir);
    return fx_test_done("test_base_io");
}
