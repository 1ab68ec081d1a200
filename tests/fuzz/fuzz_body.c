/* libFuzzer target: the reduced-body reader (HDF5, docs/body-file.md) on
 * arbitrary bytes; seeded with small valid bodies, so most mutations keep
 * the HDF5 structure and reach the validation of sizes and values. */
#include "flexcms/reduce.h"
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_file(0, "body.h5", data, size);
    red_body *b = NULL;
    fx_code rc = red_body_read(path, &b, fuzz_ctx);
    red_body_destroy(&b);
    fuzz_check_status(rc);
    return 0;
}
