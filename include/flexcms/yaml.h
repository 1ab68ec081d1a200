/* YAML input files (study and pipeline files) through libfyaml. */
#ifndef FLEXCMS_YAML_H
#define FLEXCMS_YAML_H

#include <stdarg.h>

#include "flexcms/base.h"

struct fy_document;
struct fy_node;

/* Parses the YAML file at path into *out (free with fy_document_destroy).
 * A missing file is FX_EIO; a syntax error is FX_EPARSE naming the file,
 * the line and the column.  `what` names the file in messages ("study
 * file"). */
FX_NODISCARD fx_code fx_yaml_load(const char *path, const char *what,
                                  struct fy_document **out, fx_ctx *ctx);

/* The helpers every reader of a YAML file shares (study, pipeline). */

/* The 1-based line and column of node n (its scalar, or its first key or
 * item); 0 and 0 when unknown. */
void fx_yaml_mark(struct fy_node *n, int *line, int *col);

/* Records FX_EPARSE at node n of the file at path: "path:LINE: malformed
 * input: column COL: message".  Returns FX_EPARSE. */
fx_code fx_yaml_fail(fx_ctx *ctx, const char *path, struct fy_node *n, const char *fmt, ...)
    FX_PRINTF(4, 5);
fx_code fx_yaml_vfail(fx_ctx *ctx, const char *path, struct fy_node *n, const char *fmt,
                      va_list ap) FX_PRINTF(4, 0);

/* The value under key in mapping map (NULL: none, or map is no mapping). */
struct fy_node *fx_yaml_get(struct fy_node *map, const char *key);
/* The text of a scalar node, NULL for anything else. */
const char *fx_yaml_scalar(struct fy_node *n);

/* Only the keys listed (NULL-terminated) may appear in the mapping map: a
 * typo is an error naming the key and the keys allowed.  `what` names the
 * mapping in messages ("body 'crank'", "reduce"). */
FX_NODISCARD fx_code fx_yaml_check_keys(fx_ctx *ctx, const char *path, struct fy_node *map,
                                        const char *what, const char *const *keys);

#endif
