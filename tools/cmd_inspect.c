/* flexcms inspect: what is in a Matrix Market file, and is it usable as a
 * stiffness or mass matrix (symmetric, finite, positive definite)? */
#include <math.h>
#include <stdlib.h>

#include "cli.h"
#include "commands.h"
#include "flexcms/io.h"
#include "flexcms/sparse.h"

static const char help[] =
    "Usage: flexcms inspect [OPTIONS] FILE.mtx\n"
    "\n"
    "Reads a Matrix Market file and reports its size, storage, norms and\n"
    "diagonal; for a square symmetric matrix, tries a sparse Cholesky\n"
    "factorization and reports positive definiteness (and the first failing\n"
    "column if it is not).\n"
    "\n"
    "Options:\n" CLI_COMMON_HELP;

int cmd_inspect(int argc, char **argv)
{
    static const struct option opts[] = {CLI_COMMON_OPTIONS, {NULL, 0, NULL, 0}};
    cli_common co = {0};
    int help_shown = 0, c;
    optind = 1;
    while ((c = getopt_long(argc, argv, CLI_COMMON_SHORT, opts, NULL)) != -1)
        if (!cli_common_option(c, &co, &help_shown, help)) return cli_bad_option("inspect");
    if (help_shown) return CLI_OK;
    if (argc - optind != 1)
        return cli_usage_error("inspect", "expected one FILE.mtx, got %d arguments",
                               argc - optind);
    const char *path = argv[optind];

    fx_ctx *ctx = fx_ctx_create();
    if (!ctx) {
        fprintf(stderr, "flexcms inspect: out of memory\n");
        return CLI_FAILED;
    }
    cli_common_apply(&co, ctx);
    int status = CLI_FAILED;
    cholmod_sparse *A = NULL;
    fx_chol *F = NULL;
    fx_mm_info info;
    double t0 = fx_wtime();
    if (fx_mm_read_sparse(path, &A, &info, ctx)) goto done;
    fx_timing_add(ctx, "read", fx_wtime() - t0);

    const size_t n = A->nrow;
    const fx_idx *Ap = A->p;
    double dmin = INFINITY, dmax = -INFINITY;
    if (A->nrow == A->ncol)
        for (size_t j = 0; j < n; j++) {
            double d = fx_sparse_get(A, (fx_idx)j, (fx_idx)j);
            dmin = fmin(dmin, d);
            dmax = fmax(dmax, d);
        }
    const double norm1 = fx_sparse_norm1(A, ctx);
    const int sym = A->stype != 0;
    int spd = -1;                         /* -1: not tried */
    fx_idx bad_col = -1;
    double lnnz = 0;
    if (sym) {
        if (fx_chol_create(&F, A, path, &bad_col, ctx) == FX_OK) {
            spd = 1;
            lnnz = fx_chol_nnz(F);
        } else if (fx_ctx_code(ctx) == FX_ENOTSPD) {
            spd = 0;
            fx_ctx_clear(ctx);
        } else {
            goto done;
        }
    }
    if (co.json) {
        cli_json j;
        cli_json_begin(&j, stdout);
        cli_json_str(&j, "file", path);
        cli_json_int(&j, "rows", (long long)A->nrow);
        cli_json_int(&j, "cols", (long long)A->ncol);
        cli_json_int(&j, "stored_entries", (long long)Ap[A->ncol]);
        cli_json_str(&j, "storage", sym ? "symmetric" : "general");
        cli_json_num(&j, "norm1", norm1);
        cli_json_num(&j, "diag_min", dmin);
        cli_json_num(&j, "diag_max", dmax);
        if (spd >= 0) cli_json_bool(&j, "positive_definite", spd);
        if (spd == 0) cli_json_int(&j, "failed_column", (long long)bad_col + 1);
        if (spd == 1) cli_json_num(&j, "factor_nnz", lnnz);
        cli_json_timings(&j, ctx);
        cli_json_end(&j);
    } else if (!co.quiet) {
        printf("%s: %zu x %zu, %lld stored entries, %s\n", path, A->nrow, A->ncol,
               (long long)Ap[A->ncol], sym ? "symmetric (one triangle)" : "general");
        printf("  norm1 %.6g, diagonal %.6g .. %.6g\n", norm1, dmin, dmax);
        if (spd == 1)
            printf("  positive definite (Cholesky factor: %.0f nonzeros)\n", lnnz);
        else if (spd == 0)
            printf("  NOT positive definite: the factorization fails at column "
                   "%lld (1-based)\n", (long long)bad_col + 1);
        cli_print_timings(&co, ctx);
    }
    status = CLI_OK;
done:
    if (status != CLI_OK) status = cli_fail("inspect", ctx);
    fx_chol_destroy(&F, ctx);
    fx_sparse_free(&A, ctx);
    fx_ctx_destroy(&ctx);
    return status;
}
