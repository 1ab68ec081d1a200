/* The reduced body's checks for flexcms reduce and info; provenance. */
#include "red_cli.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "flexcms/eig.h"
#include "flexcms/io.h"

char *red_cli_join(int argc, char **argv, fx_ctx *ctx)
{
    size_t len = 1;
    for (int k = 0; k < argc; k++) len += strlen(argv[k]) + 1;
    char *s = fx_malloc(ctx, len, 1);
    if (!s) return NULL;
    s[0] = '\0';
    for (int k = 0; k < argc; k++) {
        if (k) strcat(s, " ");
        strcat(s, argv[k]);
    }
    return s;
}

void red_cli_print_sturm(const red_body *b, const red_cb *cb, int certify, double factor_s)
{
    const double m = b->check_sturm_missed;
    if (b->nm == 0) return;
    if (m == 0) {
        printf("  fixed-interface modes certified: the Sturm count finds none missed\n");
    } else if (!isnan(m)) {
        printf("  fixed-interface modes NOT certified: the Sturm count finds %+.0f beyond "
               "those found\n", m);
    } else if (!cb) {
        printf("  fixed-interface modes not certified (no Sturm count when reduced; "
               "reduce --certify counts)\n");
    } else if (certify < 0) {
        printf("  fixed-interface modes not certified (--no-certify)\n");
    } else {
        /* The default rule (eig certify = -2) and the measured cost ratios of
         * docs/eigensolver.md. */
        const double flops = red_cb_factor_flops(cb);
        printf("  fixed-interface modes not certified: by default the Sturm count runs "
               "only while the factor of K_ii costs at most %.0e flops, and it costs "
               "%.2g;\n  --certify counts them ", EIG_CERTIFY_AUTO_FLOPS, flops);
        if (eig_sturm_have_mumps())
            printf("(a MUMPS LDL' of K_ii - s M_ii: up to about %.0f s, 2.4x the %.1f s "
                   "factorization, the largest ratio measured)\n", 2.4 * factor_s, factor_s);
        else
            printf("(CHOLMOD's simplicial LDL' of K_ii - s M_ii: about %.0f s at 0.3 "
                   "Gflop/s)\n", flops / 0.3e9);
    }
}

void red_cli_json_checks(cli_json *j, const red_body *b)
{
    cli_json_object(j, "checks");
    cli_json_num(j, "rigid_residual", b->check_rigid_residual);
    cli_json_num(j, "rigid_repro", b->check_rigid_repro);
    cli_json_num(j, "mass_rel", b->check_mass_rel);
    cli_json_num(j, "com_rel", b->check_com_rel);
    cli_json_num(j, "inertia_rel", b->check_inertia_rel);
    cli_json_num(j, "ortho", b->check_ortho);
    cli_json_num(j, "sturm_missed", b->check_sturm_missed);
    cli_json_object_end(j);
}
