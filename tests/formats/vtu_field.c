/* Writes a model's mesh as VTU with point fields that are simple
 * polynomials of the coordinates (exact in binary), and a .pvd collection
 * of two such files (ASCII, then binary), for the meshio read-back test.
 * Usage: vtu_field MODEL OUTDIR */
#include <stdio.h>
#include <stdlib.h>

#include "flexcms/fe.h"
#include "fx_test.h"

int main(int argc, char **argv)
{
    if (argc != 3) return 2;
    fx_ctx *ctx = fx_ctx_create();
    fe_model *m = NULL;
    fe_read_opts o = {.mesh_only = 1};
    int status = 1;
    double *vec = NULL, *sca = NULL;
    if (fe_model_read(argv[1], &o, &m, ctx)) goto done;
    const size_t n = fe_model_nnodes(m);
    vec = malloc(3 * n * sizeof *vec);
    sca = malloc(n * sizeof *sca);
    if (!vec || !sca) goto done;
    char path[2][4096];
    const char *names[2] = {"step0.vtu", "step1.vtu"};
    for (int s = 0; s < 2; s++) {
        for (size_t i = 0; i < n; i++) {
            const double *x = fe_model_node_xyz(m, i);
            vec[3 * i] = x[0] + 2 * x[1] + s;
            vec[3 * i + 1] = x[0] * x[1] - x[2];
            vec[3 * i + 2] = 0.1 * (double)fe_model_node_id(m, i);
            sca[i] = x[0] * x[0] - 0.5 * s;
        }
        const fe_point_field f[2] = {{"displacement", 3, vec}, {"scalar <&>", 1, sca}};
        snprintf(path[s], sizeof path[s], "%s/%s", argv[2], names[s]);
        /* step 0 ASCII, step 1 raw binary (appended): meshio reads both */
        if (fe_model_write_vtu_fmt(m, path[s], f, 2, s == 1, ctx)) goto done;
    }
    const double times[2] = {0.0, 0.125};
    char pvd[4096];
    snprintf(pvd, sizeof pvd, "%s/series.pvd", argv[2]);
    if (fe_write_pvd(pvd, names, times, 2, ctx)) goto done;
    status = 0;
done:
    if (status) fx_test_report(ctx, "vtu_field");
    free(vec);
    free(sca);
    fe_model_destroy(&m);
    fx_ctx_destroy(&ctx);
    return status;
}
