/* What the spatial dynamics tests share: a failed step is a failed check
 * (with its message), never silent. */
#ifndef FLEXCMS_DYN_TEST_UTIL_H
#define FLEXCMS_DYN_TEST_UTIL_H

#include <stdio.h>

#include "flexcms/dyn.h"
#include "fx_test.h"

static inline void dyn_test_step_failed(fx_ctx *ctx)
{
    char b[1200];
    fprintf(stderr, "step failed: %s\n", fx_status_format(fx_ctx_status(ctx), b, sizeof b));
    fx_test_fails++;
    fx_ctx_clear(ctx);
}

/* Steps s to time t; 0 (a failed check) if a step fails. */
static inline int dyn_test_advance(dyn_sim *s, double t, fx_ctx *ctx)
{
    while (dyn_sim_time(s) < t - 1e-10)
        if (dyn_sim_step(s, t, ctx)) {
            dyn_test_step_failed(ctx);
            return 0;
        }
    return 1;
}

#endif
