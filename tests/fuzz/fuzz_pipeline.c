/* libFuzzer target: the pipeline reader of `flexcms run` (tools/run_plan.c:
 * YAML, parameters, ${...} substitution, stages, sweeps) on arbitrary
 * bytes. */
#include "fuzz_common.h"
#include "run.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_file(0, "pipeline.yaml", data, size);
    run_plan p;
    memset(&p, 0, sizeof p);
    fx_code rc = run_plan_read(path, NULL, 0, &p, fuzz_ctx);
    if (!rc) run_plan_free(&p);
    fuzz_check_status(rc);
    return 0;
}
