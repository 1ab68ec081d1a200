/* Assembly benchmark: K and M (consistent) of the seed 002 box arm
 * (600 x 100 x 140 mm outside, walls 5 mm, modelled on the mid-line
 * 95 x 135 mm, aluminium) meshed with S4 or S8 shells of size h, assembled
 * RUNS times.  Prints one line of key=value figures: sizes, the median and
 * minimum wall time, the time per million element-matrix entries
 * (sum over elements of nd^2, the element-DOF contributions), the phase
 * split, and the peak resident memory above the model against the bytes of
 * the final K and M.
 *
 * Usage: bench_assembly S4|S8 H_MM RUNS */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "fe_test_mesh.h"
#include "flexcms/fe.h"

static double rss_now(void)
{
    FILE *f = fopen("/proc/self/statm", "r");
    long pages = 0, res = 0;
    if (f) {
        if (fscanf(f, "%ld %ld", &pages, &res) != 2) res = 0;
        fclose(f);
    }
    return (double)res * (double)sysconf(_SC_PAGESIZE);
}

static int cmp(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double matrix_bytes(const cholmod_sparse *A)
{
    const fx_idx *Ap = A->p;
    return (double)Ap[A->ncol] * (sizeof(double) + sizeof(fx_idx)) +
           (double)(A->ncol + 1) * sizeof(fx_idx);
}

int main(int argc, char **argv)
{
    if (argc != 4 || (strcmp(argv[1], "S4") && strcmp(argv[1], "S8"))) {
        fprintf(stderr, "usage: bench_assembly S4|S8 H_MM RUNS\n");
        return 2;
    }
    const int quad = !strcmp(argv[1], "S8");
    const double h = atof(argv[2]) * 1e-3;
    const int runs = atoi(argv[3]);
    const double L = 0.6, by = 0.095, bz = 0.135, t = 0.005;
    const int nx = (int)(L / h + 0.5), ny = (int)(by / h + 0.5), nz = (int)(bz / h + 0.5);
    const fe_material alu = {"alu", 7e10, 0.33, 2700};
    fx_ctx *ctx = fx_ctx_create();
    fx_ctx_set_quiet(ctx, 1);
    fe_model *m = fet_box_model(L, by, bz, t, nx, ny > 0 ? ny : 1, nz > 0 ? nz : 1, quad,
                                &alu, ctx);
    if (!m) {
        char buf[1200];
        fprintf(stderr, "%s\n", fx_status_format(fx_ctx_status(ctx), buf, sizeof buf));
        return 1;
    }
    const double base = rss_now();
    double *times = malloc((size_t)runs * sizeof *times);
    fe_system *s = NULL;
    for (int r = 0; r < runs; r++) {
        fe_system_destroy(&s, ctx);
        const double t0 = fx_wtime();
        if (fe_assemble(m, NULL, &s, ctx)) {
            char buf[1200];
            fprintf(stderr, "%s\n", fx_status_format(fx_ctx_status(ctx), buf, sizeof buf));
            return 1;
        }
        times[r] = fx_wtime() - t0;
    }
    qsort(times, (size_t)runs, sizeof *times, cmp);
    const double med = times[runs / 2];
    const double nde = quad ? 48 : 24;
    const double contrib = (double)fe_model_nelements(m) * nde * nde;
    const double mat = matrix_bytes(fe_system_K(s)) + matrix_bytes(fe_system_M(s));
    const double peak = (double)fx_peak_rss();
    printf("type=%s h_mm=%g elements=%zu ndof=%zu nnzK=%lld median_s=%.3f min_s=%.3f "
           "ns_per_contrib=%.2f s_per_Mcontrib=%.4f",
           argv[1], h * 1e3, fe_model_nelements(m), fe_system_ndof(s),
           (long long)((const fx_idx *)fe_system_K(s)->p)[fe_system_ndof(s)], med, times[0],
           1e9 * med / contrib, 1e6 * med / contrib);
    for (size_t k = 0; k < fx_timing_count(ctx); k++)
        printf(" %s=%.3f", fx_timing_name(ctx, k), fx_timing_seconds(ctx, k) / runs);
    printf(" model_MB=%.1f matrices_MB=%.1f peak_above_model_MB=%.1f peak_over_matrices=%.2f\n",
           base / 1e6, mat / 1e6, (peak - base) / 1e6, (peak - base) / mat);
    free(times);
    fe_system_destroy(&s, ctx);
    fe_model_destroy(&m);
    fx_ctx_destroy(&ctx);
    return 0;
}
