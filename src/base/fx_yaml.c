/* YAML input files through libfyaml, with file:line:column errors. */
#include <libfyaml.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "flexcms/yaml.h"

/* Input files are small; this bounds libfyaml's work on a hostile one. */
#define YAML_MAX_BYTES (4L << 20)
/* libfyaml 0.7 scans the blanks after a flow collection's end once per
 * blank (quadratic: 50k blanks took 4 s), rescans the line breaks between
 * a flow mapping's ':' and its value once per break (20k empty lines, 40
 * KB, took 21 s), and loops forever on some bytes that are not UTF-8 ("%"
 * then 0xFD): all are refused before it runs. */
#define YAML_MAX_BLANKS 256
#define YAML_MAX_EMPTY_LINES 256

/* Length of the UTF-8 sequence at s (n bytes left), 0 if it is not one. */
static int utf8_len(const unsigned char *s, size_t n)
{
    int len = s[0] < 0x80 ? 1 : s[0] < 0xC2 ? 0 : s[0] < 0xE0 ? 2 : s[0] < 0xF0 ? 3
            : s[0] < 0xF5 ? 4 : 0;
    if (!len || (size_t)len > n) return 0;
    for (int k = 1; k < len; k++)
        if ((s[k] & 0xC0) != 0x80) return 0;
    if (len == 3 && ((s[0] == 0xE0 && s[1] < 0xA0) || (s[0] == 0xED && s[1] >= 0xA0))) return 0;
    if (len == 4 && ((s[0] == 0xF0 && s[1] < 0x90) || (s[0] == 0xF4 && s[1] >= 0x90))) return 0;
    return len;
}

/* Refuses what YAML does not allow (bytes that are not UTF-8, control
 * characters) and long runs of blanks, naming the line and column. */
static fx_code check_text(const char *path, const char *what, const unsigned char *s,
                          size_t n, fx_ctx *ctx)
{
    long line = 1, col = 1, blanks = 0, empty = 0;
    int comment = 0;        /* after a '#' that starts a comment, to the line end */
    int text = 0;           /* the line holds more than spaces */
    for (size_t i = 0; i < n;) {
        const int len = utf8_len(s + i, n - i);
        if (!len)
            return FX_FAIL_IN(ctx, FX_EPARSE, path, line, "column %ld: the %s is not UTF-8 "
                              "text (byte 0x%02X)", col, what, s[i]);
        if (len == 1 && s[i] < 0x20 && s[i] != '\t' && s[i] != '\n' && s[i] != '\r')
            return FX_FAIL_IN(ctx, FX_EPARSE, path, line, "column %ld: control character "
                              "0x%02X in the %s", col, s[i], what);
        /* libfyaml 0.7.12 dereferences NULL on a tab before a block
         * indicator in some places ("? a: \t>", "? a:\t- x"): tabs are
         * taken in comments only, which is where a study needs them. */
        if (s[i] == '#' && (col == 1 || blanks)) comment = 1;
        if (s[i] == '\t' && !comment)
            return FX_FAIL_IN(ctx, FX_EPARSE, path, line, "column %ld: a tab in the %s: "
                              "indent and separate with spaces (in a double-quoted "
                              "string, write \\t)", col, what);
        blanks = s[i] == ' ' || s[i] == '\t' ? blanks + 1 : 0;
        if (blanks > YAML_MAX_BLANKS)
            return FX_FAIL_IN(ctx, FX_EPARSE, path, line, "column %ld: more than %d blanks "
                              "in a row in the %s", col, YAML_MAX_BLANKS, what);
        /* a lone '\r' breaks a line for libfyaml as '\n' and "\r\n" do */
        const int brk = s[i] == '\n' || (s[i] == '\r' && (i + 1 == n || s[i + 1] != '\n'));
        if (s[i] != ' ' && s[i] != '\r' && s[i] != '\n') text = 1, empty = 0;
        if (brk && !text && ++empty > YAML_MAX_EMPTY_LINES)
            return FX_FAIL_IN(ctx, FX_EPARSE, path, line, "more than %d empty lines in a "
                              "row in the %s", YAML_MAX_EMPTY_LINES, what);
        if (brk) text = 0;
        if (s[i] == '\n') line++, col = 1, comment = 0;
        else col++;
        i += (size_t)len;
    }
    return FX_OK;
}

/* Reads the whole file (at most YAML_MAX_BYTES) into a malloc'ed buffer. */
static fx_code slurp(const char *path, const char *what, char **out, size_t *len, fx_ctx *ctx)
{
    /* libfyaml would print a bare "cannot open" of its own: check first. */
    FILE *fp = fopen(path, "rb");
    if (!fp) return FX_FAIL_IN(ctx, FX_EIO, path, 0, "cannot open the %s", what);
    size_t cap = 4096, n = 0;
    char *buf = malloc(cap);
    fx_code rc = buf ? FX_OK : FX_FAIL(ctx, FX_ENOMEM, "reading the %s", what);
    while (!rc) {
        if (n == cap) {
            char *nb = cap > (size_t)YAML_MAX_BYTES ? NULL : realloc(buf, 2 * cap);
            if (!nb) {
                rc = cap > (size_t)YAML_MAX_BYTES
                         ? FX_FAIL_IN(ctx, FX_EPARSE, path, 0, "the %s is larger than %ld "
                                      "bytes", what, YAML_MAX_BYTES)
                         : FX_FAIL(ctx, FX_ENOMEM, "reading the %s", what);
                break;
            }
            buf = nb;
            cap *= 2;
        }
        const size_t got = fread(buf + n, 1, cap - n, fp);
        n += got;
        if (got == 0) {
            if (ferror(fp)) rc = FX_FAIL_IN(ctx, FX_EIO, path, 0, "cannot read the %s", what);
            break;
        }
    }
    fclose(fp);
    if (!rc && n > (size_t)YAML_MAX_BYTES)
        rc = FX_FAIL_IN(ctx, FX_EPARSE, path, 0, "the %s is larger than %ld bytes", what,
                        YAML_MAX_BYTES);
    if (rc) {
        free(buf);
        return rc;
    }
    *out = buf;
    *len = n;
    return FX_OK;
}

fx_code fx_yaml_load(const char *path, const char *what, struct fy_document **out,
                     fx_ctx *ctx)
{
    char *text = NULL;
    size_t len = 0;
    fx_code rc = slurp(path, what, &text, &len, ctx);
    if (!rc) rc = check_text(path, what, (const unsigned char *)text, len, ctx);
    if (rc) {
        free(text);
        return rc;
    }
    struct fy_diag_cfg dcfg;
    fy_diag_cfg_default(&dcfg);
    dcfg.fp = NULL;
    dcfg.colorize = false;
    struct fy_diag *diag = fy_diag_create(&dcfg);
    if (!diag) {
        free(text);
        return FX_FAIL(ctx, FX_ENOMEM, "libfyaml diagnostics");
    }
    fy_diag_set_collect_errors(diag, true);
    struct fy_parse_cfg cfg = {0};
    cfg.flags = FYPCF_QUIET | FYPCF_COLLECT_DIAG;
    cfg.diag = diag;
    /* The document owns text from here on, also when it is not built. */
    struct fy_document *doc = fy_document_build_from_malloc_string(&cfg, text, len);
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

void fx_yaml_mark(struct fy_node *n, int *line, int *col)
{
    *line = *col = 0;
    for (int depth = 0; n && depth < 16; depth++) {
        if (fy_node_get_type(n) == FYNT_SCALAR) {
            struct fy_token *t = fy_node_get_scalar_token(n);
            const struct fy_mark *mk = t ? fy_token_start_mark(t) : NULL;
            if (mk) {
                *line = mk->line + 1;
                *col = mk->column + 1;
            }
            return;
        }
        if (fy_node_get_type(n) == FYNT_MAPPING) {
            struct fy_node_pair *p = fy_node_mapping_get_by_index(n, 0);
            n = p ? fy_node_pair_key(p) : NULL;
        } else {
            n = fy_node_sequence_get_by_index(n, 0);
        }
    }
}

fx_code fx_yaml_vfail(fx_ctx *ctx, const char *path, struct fy_node *n, const char *fmt,
                      va_list ap)
{
    if (fx_ctx_code(ctx)) return fx_ctx_code(ctx);   /* the first failure wins */
    char *msg = fx_vaprintf(ctx, fmt, ap);
    if (!msg) return fx_ctx_code(ctx);
    int line, col;
    fx_yaml_mark(n, &line, &col);
    const fx_code rc = col > 0 ? FX_FAIL_IN(ctx, FX_EPARSE, path, line, "column %d: %s", col, msg)
                               : FX_FAIL_IN(ctx, FX_EPARSE, path, line, "%s", msg);
    free(msg);
    return rc;
}

fx_code fx_yaml_fail(fx_ctx *ctx, const char *path, struct fy_node *n, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    const fx_code rc = fx_yaml_vfail(ctx, path, n, fmt, ap);
    va_end(ap);
    return rc;
}

struct fy_node *fx_yaml_get(struct fy_node *map, const char *key)
{
    if (!map || fy_node_get_type(map) != FYNT_MAPPING) return NULL;
    return fy_node_mapping_lookup_by_string(map, key, FY_NT);
}

const char *fx_yaml_scalar(struct fy_node *n)
{
    return n && fy_node_get_type(n) == FYNT_SCALAR ? fy_node_get_scalar0(n) : NULL;
}

fx_code fx_yaml_check_keys(fx_ctx *ctx, const char *path, struct fy_node *map,
                           const char *what, const char *const *keys)
{
    if (!map || fy_node_get_type(map) != FYNT_MAPPING)
        return fx_yaml_fail(ctx, path, map, "%s: expected a mapping (key: value)", what);
    void *it = NULL;
    struct fy_node_pair *p;
    while ((p = fy_node_mapping_iterate(map, &it))) {
        const char *k = fx_yaml_scalar(fy_node_pair_key(p));
        size_t i = 0, len = 1;
        while (keys[i] && (!k || strcmp(k, keys[i]))) i++;
        if (keys[i]) continue;
        for (i = 0; keys[i]; i++) len += strlen(keys[i]) + 2;
        char *list = fx_malloc(ctx, len, 1);
        if (!list) return fx_ctx_code(ctx);
        list[0] = 0;
        for (i = 0; keys[i]; i++) {
            if (i) strcat(list, ", ");
            strcat(list, keys[i]);
        }
        fx_yaml_fail(ctx, path, fy_node_pair_key(p), "%s: unknown key '%s' (expected one of: %s)",
                     what, k ? k : "?", list);
        free(list);
        return fx_ctx_code(ctx);
    }
    return FX_OK;
}
