/* YAML input files through libfyaml, with file:line:column errors. */
#include <libfyaml.h>
#include <stdio.h>

#include "flexcms/yaml.h"

fx_code fx_yaml_load(const char *path, const char *what, struct fy_document **out,
                     fx_ctx *ctx)
{
    /* libfyaml would print a bare "cannot open" of its own: check first. */
    FILE *probe = fopen(path, "r");
    if (!probe) return FX_FAIL_IN(ctx, FX_EIO, path, 0, "cannot open the %s", what);
    fclose(probe);
    struct fy_diag_cfg dcfg;
    fy_diag_cfg_default(&dcfg);
    dcfg.fp = NULL;
    dcfg.colorize = false;
    struct fy_diag *diag = fy_diag_create(&dcfg);
    if (!diag) return FX_FAIL(ctx, FX_ENOMEM, "libfyaml diagnostics");
    fy_diag_set_collect_errors(diag, true);
    struct fy_parse_cfg cfg = {0};
    cfg.flags = FYPCF_QUIET | FYPCF_COLLECT_DIAG;
    cfg.diag = diag;
    struct fy_document *doc = fy_document_build_from_file(&cfg, path);
    fx_code rc = FX_OK;
    if (!doc || fy_diag_got_error(diag)) {
        void *it = NULL;
        struct fy_diag_error *e = fy_diag_errors_iterate(diag, &it);
        /* libfyaml's diagnostics count lines and columns from 1 */
        rc = e ? FX_FAIL_IN(ctx, FX_EPARSE, path, e->line, "column %d: YAML: %s", e->column,
                            e->msg)
               : FX_FAIL_IN(ctx, FX_EPARSE, path, 0, "not a YAML document");
        if (doc) fy_document_destroy(doc);
        doc = NULL;
    }
    fy_diag_destroy(diag);   /* reference counted: the document keeps its own */
    if (!rc) *out = doc;
    return rc;
}
