/* YAML input files (study and pipeline files) through libfyaml. */
#ifndef FLEXCMS_YAML_H
#define FLEXCMS_YAML_H

#include "flexcms/base.h"

struct fy_document;

/* Parses the YAML file at path into *out (free with fy_document_destroy).
 * A missing file is FX_EIO; a syntax error is FX_EPARSE naming the file,
 * the line and the column.  `what` names the file in messages ("study
 * file"). */
FX_NODISCARD fx_code fx_yaml_load(const char *path, const char *what,
                                  struct fy_document **out, fx_ctx *ctx);

#endif
