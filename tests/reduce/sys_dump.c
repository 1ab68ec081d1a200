/* Assembles a deck and writes its K, M and DOF map to a folder (the
 * matrix-set layout flexcms reduce reads).  Usage: sys_dump DECK DIR */
#include "flexcms/fe.h"
#include "fx_test.h"

int main(int argc, char **argv)
{
    if (argc != 3) return 2;
    fx_ctx *ctx = fx_ctx_create();
    fx_ctx_set_verbosity(ctx, FX_LOG_ERROR);
    fe_model *m = NULL;
    fe_system *s = NULL;
    const fe_assemble_opts ao = {.mass = FE_MASS_CONSISTENT};
    int rc = fe_model_read(argv[1], NULL, &m, ctx) || fe_assemble(m, &ao, &s, ctx) ||
             fe_system_write_mtx(s, argv[2], "sys_dump", ctx);
    if (rc) fx_test_report(ctx, "sys_dump");
    fe_system_destroy(&s, ctx);
    fe_model_destroy(&m);
    fx_ctx_destroy(&ctx);
    return rc;
}
