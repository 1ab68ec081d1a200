/* Writes the reduced body of a free-free planar beam (both ends as the
 * interface, recovery at the mid node) to BODY and a few of its values, as
 * the C side sees them, to VALUES (one "name index value" per line), for
 * h5_body.py to compare with what h5py reads.  Usage: body_dump BODY VALUES */
#include "flexcms/reduce.h"
#include "fx_test.h"
#include "red_models.h"

int main(int argc, char **argv)
{
    if (argc != 3) return 2;
    fx_ctx *ctx = fx_ctx_create();
    fx_ctx_set_verbosity(ctx, FX_LOG_ERROR);
    const beam_props steel = {2.1e11, 1e-4, 1e-8, 7850};
    const double x0[2] = {0.25, -0.5};
    fe_model *geo = NULL;
    fe_system *sys = beam_system(&geo, 6, 1.2, x0, 0.8, 0.6, &steel, ctx);
    const char *spec[] = {"ENDS"}, *mid[] = {"4"};
    fx_idx *beq = NULL, *rec = NULL;
    size_t nb = 0, nrec = 0;
    red_cb *cb = NULL;
    int rc = 1;
    if (!sys || red_select_dofs(sys, spec, 1, "interface", &beq, &nb, ctx) ||
        red_select_all_dofs(sys, mid, 1, "recovery", &rec, &nrec, ctx))
        goto done;
    red_opts o = {.rec = rec, .nrec = nrec, .source = "body_dump", .units = "m kg s N"};
    if (red_cb_create(&cb, sys, beq, nb, &o, ctx)) goto done;
    const red_body *b = red_cb_body(cb);
    if (red_body_write(b, argv[1], ctx)) goto done;
    FILE *fp = fopen(argv[2], "w");
    if (!fp) goto done;
    fprintf(fp, "n 0 %zu\nnb 0 %zu\nnrec 0 %zu\nmass 0 %.17g\n", b->n, b->nb, b->nrec, b->mass);
    for (size_t k = 0; k < b->n * b->n; k += 5) fprintf(fp, "K %zu %.17g\n", k, b->K[k]);
    for (size_t k = 0; k < b->n * b->n; k += 3) fprintf(fp, "M %zu %.17g\n", k, b->M[k]);
    for (size_t k = 0; k < 3 * b->n; k++) fprintf(fp, "Ct %zu %.17g\n", k, b->Ct[k]);
    for (size_t k = 0; k < b->nrec * b->n; k++) fprintf(fp, "Trec %zu %.17g\n", k, b->Trec[k]);
    for (size_t k = 0; k < b->nb; k++) fprintf(fp, "bcomp %zu %d\n", k, b->bcomp[k]);
    fprintf(fp, "rho_A_L 0 %.17g\n", steel.rho * steel.A * 1.2);
    rc = fclose(fp) != 0;
done:
    if (rc) fx_test_report(ctx, "body_dump");
    free(beq);
    free(rec);
    red_cb_destroy(&cb, ctx);
    fe_system_destroy(&sys, ctx);
    fe_model_destroy(&geo);
    fx_ctx_destroy(&ctx);
    return rc;
}
