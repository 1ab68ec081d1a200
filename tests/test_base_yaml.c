/* YAML input files: what libfyaml 0.7 cannot take (bytes that are not
 * UTF-8, which made it loop forever; long runs of blanks, on which it
 * takes quadratic time) is refused with the line and column, fast. */
#include <libfyaml.h>
#include <signal.h>
#include <unistd.h>

#include "flexcms/yaml.h"
#include "fx_test.h"

static char dir[256];

static const char *put(const char *name, const char *data, size_t n)
{
    static char path[320];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *fp = fopen(path, "wb");
    fwrite(data, 1, n, fp);
    fclose(fp);
    return path;
}

/* Loads path: the code, and the message in msg. */
static fx_code load(fx_ctx *ctx, const char *path, struct fy_document **doc, char *msg,
                    size_t n)
{
    *doc = NULL;
    fx_code rc = fx_yaml_load(path, "study file", doc, ctx);
    fx_status_format(fx_ctx_status(ctx), msg, n);
    fx_ctx_clear(ctx);
    return rc;
}

static void test_refused(fx_ctx *ctx)
{
    struct fy_document *doc;
    char msg[1200];
    /* 3 bytes that made libfyaml spin forever. */
    const char *p = put("fd.yaml", "%\xFD\n", 3);
    EXPECT_EQ_INT(load(ctx, p, &doc, msg, sizeof msg), FX_EPARSE);
    EXPECT_STR_CONTAINS(msg, "fd.yaml:1: ");
    EXPECT_STR_CONTAINS(msg, "column 2: the study file is not UTF-8 text (byte 0xFD)");
    EXPECT(doc == NULL);
    /* A truncated sequence and an overlong encoding are not UTF-8 either. */
    p = put("cut.yaml", "a: 1\nb: \xC3", 9);
    EXPECT_EQ_INT(load(ctx, p, &doc, msg, sizeof msg), FX_EPARSE);
    EXPECT_STR_CONTAINS(msg, "cut.yaml:2: malformed input: column 4:");
    p = put("long.yaml", "a: \xC0\xAF\n", 6);
    EXPECT_EQ_INT(load(ctx, p, &doc, msg, sizeof msg), FX_EPARSE);
    p = put("nul.yaml", "a: 1\n\x01", 6);
    EXPECT_EQ_INT(load(ctx, p, &doc, msg, sizeof msg), FX_EPARSE);
    EXPECT_STR_CONTAINS(msg, "control character 0x01");
    /* 13 bytes on which libfyaml 0.7.12 crashed (SIGSEGV in
     * fy_indent_vacuum_internal; found by fuzz_pipeline): a tab before a
     * block indicator.  Tabs are refused outside comments. */
    p = put("tab.yaml", "\n? dm: \t\t>\t\t\t", 13);
    EXPECT_EQ_INT(load(ctx, p, &doc, msg, sizeof msg), FX_EPARSE);
    EXPECT_STR_CONTAINS(msg, "tab.yaml:2: malformed input: column 7: a tab in the study file");
    p = put("tab2.yaml", "a: 1\nb: 'x\ty'\n", 15);
    EXPECT_EQ_INT(load(ctx, p, &doc, msg, sizeof msg), FX_EPARSE);
    EXPECT_STR_CONTAINS(msg, "tab2.yaml:2: malformed input: column 6: a tab");

    /* A flow mapping, 100k blanks and a character: over 10 s before. */
    const size_t nb = 100000;
    char *big = malloc(nb + 16);
    memcpy(big, "{a: 1}", 6);
    memset(big + 6, ' ', nb);
    memcpy(big + 6 + nb, "x\n", 2);
    p = put("flow.yaml", big, nb + 8);
    EXPECT_EQ_INT(load(ctx, p, &doc, msg, sizeof msg), FX_EPARSE);
    EXPECT_STR_CONTAINS(msg, "flow.yaml:1: malformed input: column 263: more than 256 blanks in a row");

    /* Empty lines between a flow mapping's ':' and its value: libfyaml
     * rescans them once per line (20k "\r\n", 40 KB, took 21 s). */
    const size_t ne = 1000;
    char *empty = malloc(2 * ne + 16);
    memcpy(empty, "{a: ", 4);
    for (size_t i = 0; i < ne; i++) memcpy(empty + 4 + 2 * i, "\r\n", 2);
    memcpy(empty + 4 + 2 * ne, "1}\n", 3);
    p = put("empty.yaml", empty, 2 * ne + 7);
    EXPECT_EQ_INT(load(ctx, p, &doc, msg, sizeof msg), FX_EPARSE);
    EXPECT_STR_CONTAINS(msg, "empty.yaml:258: malformed input: more than 256 empty lines in "
                             "a row in the study file");
    memset(empty + 4, '\r', ne);   /* a lone '\r' breaks lines too */
    memcpy(empty + 4 + ne, "1}\n", 3);
    p = put("empty_cr.yaml", empty, ne + 7);
    EXPECT_EQ_INT(load(ctx, p, &doc, msg, sizeof msg), FX_EPARSE);
    EXPECT_STR_CONTAINS(msg, "more than 256 empty lines in a row");
    free(empty);

    /* Larger than 4 MiB. */
    const size_t nl = (4u << 20) + 10;
    char *huge = malloc(nl);
    for (size_t i = 0; i < nl; i++) huge[i] = i % 64 == 63 ? '\n' : '#';
    p = put("huge.yaml", huge, nl);
    EXPECT_EQ_INT(load(ctx, p, &doc, msg, sizeof msg), FX_EPARSE);
    EXPECT_STR_CONTAINS(msg, "larger than 4194304 bytes");
    free(huge);
    free(big);

    char none[320];
    snprintf(none, sizeof none, "%s/missing/none.yaml", dir);
    EXPECT_EQ_INT(load(ctx, none, &doc, msg, sizeof msg), FX_EIO);
}

static void test_accepted(fx_ctx *ctx)
{
    struct fy_document *doc;
    char msg[1200];
    /* 256 blanks after a flow sequence, a tab, and UTF-8 text are YAML. */
    char text[400];
    int n = snprintf(text, sizeof text, "title: \"K\xC3\xA9rper \xE2\x80\x93 \xF0\x9F\x94\xA7\"\n"
                                        "v: [1, 2]%256s\n#\ta comment\r\n", "");
    const char *p = put("ok.yaml", text, (size_t)n);
    EXPECT_EQ_INT(load(ctx, p, &doc, msg, sizeof msg), FX_OK);
    if (doc) {
        struct fy_node *t = fy_node_by_path(fy_document_root(doc), "/title", FY_NT, 0);
        EXPECT(t && !strcmp(fy_node_get_scalar0(t), "K\xC3\xA9rper \xE2\x80\x93 \xF0\x9F\x94\xA7"));
        struct fy_node *v = fy_node_by_path(fy_document_root(doc), "/v", FY_NT, 0);
        EXPECT(v && fy_node_sequence_item_count(v) == 2);
        fy_document_destroy(doc);
    }
    /* 256 empty lines, a comment, 256 more (of spaces) in a flow mapping are YAML. */
    char lines[1200];
    n = snprintf(lines, sizeof lines, "{a: %256s#\n", "");
    for (int i = 0; i < 256; i++) n += snprintf(lines + n, sizeof lines - (size_t)n, " \n");
    memcpy(lines + n, "1}\n", 4);
    n += 3;
    for (int i = 4; i < 4 + 256; i++) lines[i] = '\n';
    p = put("empty_ok.yaml", lines, (size_t)n);
    EXPECT_EQ_INT(load(ctx, p, &doc, msg, sizeof msg), FX_OK);
    if (doc) {
        struct fy_node *a = fy_node_by_path(fy_document_root(doc), "/a", FY_NT, 0);
        EXPECT(a && !strcmp(fy_node_get_scalar0(a), "1"));
        fy_document_destroy(doc);
    }
    /* A syntax error still names line and column (libfyaml's own). */
    p = put("bad.yaml", "a: [1, 2\nb: 3\n", 14);
    EXPECT_EQ_INT(load(ctx, p, &doc, msg, sizeof msg), FX_EPARSE);
    EXPECT_STR_CONTAINS(msg, "bad.yaml:");
    EXPECT_STR_CONTAINS(msg, "YAML:");
}

int main(void)
{
    alarm(60);   /* the loop of libfyaml on 0xFD must fail the test, not hang it */
    fx_ctx *ctx = fx_ctx_create();
    if (!ctx || !fx_test_mkdtemp(dir, sizeof dir, "fx_yaml")) return 1;
    test_refused(ctx);
    test_accepted(ctx);
    fx_test_rmtree(dir);
    fx_ctx_destroy(&ctx);
    return fx_test_done("base_yaml");
}
