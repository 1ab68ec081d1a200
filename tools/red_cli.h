/* What flexcms reduce and flexcms info share: the reduced body's checks
 * and certification as text and JSON, and the command line for provenance
 * (the model options are cli_model.h). */
#ifndef FLEXCMS_RED_CLI_H
#define FLEXCMS_RED_CLI_H

#include "flexcms/reduce.h"

/* The body's checks as the JSON object "checks" (flexcms reduce and info). */
struct cli_json;
void red_cli_json_checks(struct cli_json *j, const red_body *b);
/* One line on the Sturm certification of the fixed-interface modes; from
 * flexcms reduce (cb not NULL, certify as given: 1 --certify, -1
 * --no-certify, 0 default) why it was not counted and what --certify would
 * cost, with the factorization's seconds factor_s. */
void red_cli_print_sturm(const red_body *b, const red_cb *cb, int certify, double factor_s);

/* The whole command line joined by spaces, for provenance (free it; NULL:
 * out of memory, recorded in ctx). */
FX_NODISCARD char *red_cli_join(int argc, char **argv, fx_ctx *ctx);

#endif
