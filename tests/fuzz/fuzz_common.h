/* Shared by the libFuzzer targets: the readers take file names, so each
 * input is written to a file in a private folder first. */
#ifndef FUZZ_COMMON_H
#define FUZZ_COMMON_H

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "flexcms/fe.h"

static fx_ctx *fuzz_ctx;
static char fuzz_dir[64];

/* Writes data to fuzz_dir/name and returns the path (static buffer k). */
static const char *fuzz_file(int k, const char *name, const uint8_t *data, size_t size)
{
    static char path[4][128];
    if (!fuzz_ctx) {
        fuzz_ctx = fx_ctx_create();
        fx_ctx_set_verbosity(fuzz_ctx, FX_LOG_ERROR);
        fx_ctx_set_quiet(fuzz_ctx, 1);
        snprintf(fuzz_dir, sizeof fuzz_dir, "/tmp/fx_fuzz_XXXXXX");
        if (!mkdtemp(fuzz_dir)) abort();
        /* Relative *INCLUDEs resolve next to the input. */
        if (chdir(fuzz_dir) != 0) abort();
    }
    snprintf(path[k], sizeof path[k], "%s/%s", fuzz_dir, name);
    FILE *fp = fopen(path[k], "wb");
    if (!fp) abort();
    fwrite(data, 1, size, fp);
    fclose(fp);
    return path[k];
}

/* Every failure must leave a message naming the input. */
static void fuzz_check_status(fx_code rc)
{
    const fx_status *st = fx_ctx_status(fuzz_ctx);
    if (rc != FX_OK && (st->code == FX_OK || !st->msg[0])) abort();
    fx_ctx_clear(fuzz_ctx);
}

#endif
