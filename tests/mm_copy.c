/* Test helper: reads a Matrix Market file with flexcms and writes it back,
 * so a script can compare what SciPy wrote with what flexcms wrote. */
#include <stdio.h>

#include "flexcms/io.h"
#include "fx_test.h"

int main(int argc, char **argv)
{
    if (argc != 3) {
        fprintf(stderr, "usage: mm_copy IN.mtx OUT.mtx\n");
        return 2;
    }
    fx_ctx *ctx = fx_ctx_create();
    cholmod_sparse *A = NULL;
    int rc = fx_mm_read_sparse(argv[1], &A, NULL, ctx) ||
             fx_mm_write_sparse(argv[2], A, "written by flexcms mm_copy", ctx);
    if (rc) fx_test_report(ctx, "mm_copy");
    fx_sparse_free(&A, ctx);
    fx_ctx_destroy(&ctx);
    return rc;
}
