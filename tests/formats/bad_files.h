/* The readers' tables of malformed files: each is written to a directory,
 * read, and must fail with its code at its line (not a byte offset), a
 * message containing the expected text and naming the file, and no model. */
#ifndef BAD_FILES_H
#define BAD_FILES_H

#include <stdio.h>
#include <string.h>

#include "flexcms/fe.h"
#include "fx_test.h"

typedef struct bad_file {
    const char *name, *text;
    fx_code code;
    long line;             /* -1: do not check */
    const char *msg;
} bad_file;

/* Checks b written to path (its first len bytes) and read with o. */
static inline void check_bad_file(const bad_file *b, const char *path, size_t len,
                                  const fe_read_opts *o, const char *what, fx_ctx *ctx)
{
    FILE *fp = fopen(path, "wb");
    EXPECT(fp != NULL);
    if (!fp) return;
    fwrite(b->text, 1, len, fp);
    fclose(fp);
    fe_model *m = NULL;
    const fx_code rc = fe_model_read(path, o, &m, ctx);
    const fx_status *st = fx_ctx_status(ctx);
    fx_test_checks++;
    if (rc != b->code || (b->line >= 0 && st->input_line != b->line) || st->input_is_offset ||
        !strstr(st->msg, b->msg) || m) {
        char buf[1200];
        fprintf(stderr, "bad %s '%s': %s (code %d)\n  want code %d line %ld \"%s\"\n", what,
                b->name, fx_status_format(st, buf, sizeof buf), rc, b->code, b->line, b->msg);
        fx_test_fails++;
    }
    /* the message names the file the error is in */
    if (b->code != FX_EIO) EXPECT(strstr(st->input, "bad") || strstr(st->input, "self"));
    fe_model_destroy(&m);
    fx_ctx_clear(ctx);
}

/* Checks the n files of bad as dir/bad<k>.<ext> read with o. */
static inline void check_bad_files(const bad_file *bad, size_t n, const char *dir,
                                   const char *ext, const fe_read_opts *o, fx_ctx *ctx)
{
    for (size_t k = 0; k < n; k++) {
        char path[400];
        snprintf(path, sizeof path, "%s/bad%02zu.%s", dir, k, ext);
        check_bad_file(&bad[k], path, strlen(bad[k].text), o, ext, ctx);
    }
}

#endif
