/* libFuzzer target: the study reader (YAML through fx_yaml_load, then the
 * bodies, joints, drivers and outputs of docs/study-file.md) on arbitrary
 * bytes.  Body files the study names are looked up beside it: none exist,
 * so those paths end in a clean error too. */
#include "flexcms/dyn.h"
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_file(0, "study.yaml", data, size);
    dyn_study *st = NULL;
    fx_code rc = dyn_study_read(path, &st, fuzz_ctx);
    dyn_study_destroy(&st);
    fuzz_check_status(rc);
    return 0;
}
