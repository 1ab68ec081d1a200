/* The ASEA IRb6 upper arm of seed 002 (section 6.1) as a thin-walled box:
 * 600 mm long, 100 x 140 mm outside, 5 mm aluminium walls (E = 70 GPa,
 * nu = 0.33, rho = 2700 kg/m^3), clamped at one end.  Its lowest
 * frequencies with 8-node shells (S8, on the mid-line box 95 x 135 mm),
 * next to a 3D Timoshenko beam model of the same section (FE_BEAM2_TIM, 40
 * elements, shear areas of the webs) and the Euler-Bernoulli values of the
 * seed (1.875^2 / (2 pi) sqrt(E I / (rho A L^4)) with its I = 3.77e6 and
 * 6.39e6 mm^4, rho A = 6.21 kg/m).  Dense LAPACK below 3000 DOF, the
 * sparse eigensolver (eig_solve, certified by its Sturm count) above.
 *
 * Usage: bench_irb6 NX NY NZ   (elements along, across the 100 and the 140
 * sides; default 12 2 3) */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fe_test_mesh.h"
#include "fe_test_util.h"
#include "flexcms/eig.h"

static const fe_material ALU = {"alu", 7e10, 0.33, 2700};

static double *clamped_freqs(fe_model *m, size_t *n, fx_ctx *ctx)
{
    for (size_t i = 0; i < fe_model_nnodes(m); i++)
        if (fe_model_node_xyz(m, i)[0] == 0 &&
            fe_model_add_spc(m, fe_model_node_id(m, i), FE_DOFS_ALL, ctx))
            return NULL;
    fe_system *s = NULL;
    if (fe_assemble(m, NULL, &s, ctx)) return NULL;
    *n = fe_system_ndof(s);
    double *w = NULL;
    if (*n < 3000) {
        w = fet_eigenvalues(s, ctx);
    } else {
        eig_opts o;
        eig_opts_default(&o);
        o.nev = 6;
        eig_result *r = NULL;
        if (!eig_solve(fe_system_K(s), fe_system_M(s), &o, &r, NULL, ctx) &&
            (w = malloc(r->nev * sizeof *w))) {
            memcpy(w, r->lambda, r->nev * sizeof *w);
            printf("eig_solve: %zu modes, certified %d\n", r->nev, r->certified);
        }
        eig_result_destroy(&r);
    }
    for (size_t k = 0; w && k < 6; k++) w[k] = sqrt(fmax(w[k], 0)) / (2 * M_PI);
    fe_system_destroy(&s, ctx);
    return w;
}

int main(int argc, char **argv)
{
    const int nx = argc > 1 ? atoi(argv[1]) : 12, ny = argc > 2 ? atoi(argv[2]) : 2;
    const int nz = argc > 3 ? atoi(argv[3]) : 3;
    const double L = 0.6, by = 0.095, bz = 0.135, t = 0.005;
    fx_ctx *ctx = fx_ctx_create();
    char buf[1200];
    double t0 = fx_wtime();
    fe_model *shell = fet_box_model(L, by, bz, t, nx, ny, nz, 1, &ALU, ctx);
    size_t ns = 0, nb = 0;
    double *fs = shell ? clamped_freqs(shell, &ns, ctx) : NULL;
    const double ts = fx_wtime() - t0;
    /* Timoshenko beam of the mid-line section */
    fe_model *beam = NULL;
    double *fb = NULL;
    const double A = 2 * (by + bz) * t;
    const double Iz = 2 * (bz * t) * (by / 2) * (by / 2) + 2 * t * by * by * by / 12;
    const double Iy = 2 * (by * t) * (bz / 2) * (bz / 2) + 2 * t * bz * bz * bz / 12;
    const double J = 4 * (by * bz) * (by * bz) * t / (2 * (by + bz));
    if (!fe_model_create(&beam, 3, ctx)) {
        int im, is;
        fe_section sec = {.name = "box", .kind = FE_SEC_BEAM, .area = A, .Iy = Iy, .Iz = Iz,
                          .J = J, .ky = 2 * by * t / A,
                          .kz = 2 * bz * t / A, .orient = {0, 1, 0}};
        int ok = !fe_model_add_material(beam, &ALU, &im, ctx);
        sec.material = im;
        ok = ok && !fe_model_add_section(beam, &sec, &is, ctx);
        for (int k = 0; k <= 40 && ok; k++) ok = !fe_model_add_node(beam, k + 1, L * k / 40, 0, 0, ctx);
        for (int k = 1; k <= 40 && ok; k++)
            ok = !fe_model_add_element(beam, k, FE_BEAM2_TIM, (const long[2]){k, k + 1}, is, ctx);
        if (ok) fb = clamped_freqs(beam, &nb, ctx);
    }
    if (!fs || !fb) {
        fprintf(stderr, "bench_irb6: %s\n", fx_status_format(fx_ctx_status(ctx), buf, sizeof buf));
        return 1;
    }
    const double c = 1.87510407 * 1.87510407 / (2 * M_PI);
    const double eb1 = c * sqrt(7e10 * 3.77e-6 / (6.21 * L * L * L * L));
    const double eb2 = c * sqrt(7e10 * 6.39e-6 / (6.21 * L * L * L * L));
    printf("S8 mesh %d x (%d + %d) x 2: %zu DOF, assembly + eigenvalues %.1f s\n", nx,
           ny, nz, ns, ts);
    printf("%-28s %10s %10s\n", "first bending (Hz)", "weak (y)", "strong (z)");
    printf("%-28s %10.1f %10.1f\n", "seed 002, Euler-Bernoulli", 321.0, 417.0);
    printf("%-28s %10.1f %10.1f\n", "Euler-Bernoulli (formula)", eb1, eb2);
    printf("%-28s %10.1f %10.1f\n", "Timoshenko beam, 40 el.", fb[0], fb[1]);
    printf("%-28s %10.1f %10.1f\n", "S8 shell box", fs[0], fs[1]);
    printf("%-28s %10.1f %10.1f\n", "CalculiX (docs/theory.md 6)", 290.0, 378.0);
    printf("next S8 modes (Hz):");
    for (int k = 2; k < 6; k++) printf(" %.1f", fs[k]);
    printf("\nshell / Euler-Bernoulli: %.3f %.3f; shell / Timoshenko: %.3f %.3f\n",
           fs[0] / eb1, fs[1] / eb2, fs[0] / fb[0], fs[1] / fb[1]);
    free(fs);
    free(fb);
    fe_model_destroy(&shell);
    fe_model_destroy(&beam);
    fx_ctx_destroy(&ctx);
    return 0;
}
