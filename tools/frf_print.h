/* What flexcms frf prints: the text summary and the --json document of a
 * frequency response (the CSV and the plots are red_frf_out.c's). */
#ifndef FLEXCMS_FRF_PRINT_H
#define FLEXCMS_FRF_PRINT_H

#include "flexcms/reduce.h"

/* what is "study", "body" or "model": the kind of the input at path; d is
 * the direct solve or NULL.  The JSON document is written whole or, when
 * its work array cannot be had, not at all (the failure is in ctx). */
FX_NODISCARD fx_code frf_print_json(const char *path, const char *what, const red_frf_opts *o,
                                    const red_frf *r, const red_frf *d, fx_ctx *ctx);
void frf_print_text(const char *path, const char *what, const red_frf_opts *o,
                    const red_frf *r, const red_frf *d, double f1, double f2);

#endif
