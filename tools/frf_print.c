/* flexcms frf's summary on stdout: text, or one JSON document. */
#include "frf_print.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"

/* The selection, the damping, the modes, and per output its response (and
 * the direct solve's) and peaks. */
fx_code frf_print_json(const char *path, const char *what, const red_frf_opts *o,
                       const red_frf *r, const red_frf *d, fx_ctx *ctx)
{
    const size_t nf = r->nf;
    size_t at[RED_FRF_NPEAK];
    double *v = fx_malloc(ctx, 2 * nf, sizeof *v);
    if (!v) return fx_ctx_code(ctx);
    cli_json j;
    cli_json_begin(&j, stdout);
    cli_json_str(&j, what, path);
    cli_json_str(&j, "kind", red_frf_kind_name(o->kind));
    cli_json_str(&j, "input", r->input);
    cli_json_object(&j, "damping");
    cli_json_num(&j, "alpha", o->alpha);
    cli_json_num(&j, "beta", o->beta);
    cli_json_num(&j, "zeta", o->zeta);
    cli_json_object_end(&j);
    cli_json_int(&j, "modes", (long long)r->nmodes);
    cli_json_int(&j, "modes_available", (long long)r->nmodes_available);
    cli_json_int(&j, "rigid_body_modes", (long long)r->nrigid);
    cli_json_num(&j, "highest_mode_hz", r->mode_max_hz);
    cli_json_bool(&j, "residual_flexibility", r->residual_added);
    if (!strcmp(what, "body")) cli_json_num(&j, "cutoff_hz", r->cutoff_hz);
    cli_json_nums(&j, "frequencies_hz", r->f_hz, nf);
    cli_json_array(&j, "outputs");
    for (size_t k = 0; k < r->nout; k++) {
        cli_json_object(&j, NULL);
        cli_json_str(&j, "output", r->output[k]);
        for (int m = 0; m < (d ? 2 : 1); m++) {
            const red_frf *x = m ? d : r;
            if (m) cli_json_object(&j, "direct");
            for (size_t i = 0; i < nf; i++) {
                v[i] = x->re[k + r->nout * i];
                v[nf + i] = x->im[k + r->nout * i];
            }
            cli_json_nums(&j, "re", v, nf);
            cli_json_nums(&j, "im", v + nf, nf);
            if (m) cli_json_object_end(&j);
        }
        const size_t np = red_frf_peaks(r, k, at, RED_FRF_NPEAK);
        for (size_t p = 0; p < np; p++) v[p] = r->f_hz[at[p]];
        cli_json_nums(&j, "peaks_hz", v, np);
        cli_json_object_end(&j);
    }
    cli_json_array_end(&j);
    free(v);
    if (d) {
        cli_json_num(&j, "direct_residual", d->direct_residual);
        cli_json_num(&j, "max_rel_difference", red_frf_max_rel_diff(r, d));
    }
    cli_json_timings(&j, ctx);
    cli_json_end(&j);
    return FX_OK;
}

void frf_print_text(const char *path, const char *what, const red_frf_opts *o,
                    const red_frf *r, const red_frf *d, double f1, double f2)
{
    const int study = !strcmp(what, "study"), body = !strcmp(what, "body");
    printf("%s: %s from a unit force at %s, %zu frequencies %g..%g Hz\n", path,
           red_frf_kind_name(o->kind), r->input, r->nf, f1, f2);
    if (study)
        printf("  the mechanism linearised at its assembly: %zu modes, highest %.6g Hz, "
               "its own damping\n", r->nmodes, r->mode_max_hz);
    else
        printf("  %zu modes superposed (%zu rigid-body), highest %.6g Hz, residual "
               "flexibility %s\n", r->nmodes, r->nrigid, r->mode_max_hz,
               r->residual_added ? "added" : "not added");
    if (body) printf("  reduction cut-off (highest fixed-interface mode) %.6g Hz\n", r->cutoff_hz);
    if (!study) printf("  damping: alpha %g, beta %g, zeta %g\n", o->alpha, o->beta, o->zeta);
    red_frf_print_peaks(r, d, stdout);
}
