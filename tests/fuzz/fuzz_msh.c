/* libFuzzer target: the .msh reader on arbitrary bytes. */
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_file(0, "input.msh", data, size);
    /* The dimension flag exercises both planar and spatial paths. */
    fe_read_opts o = {.dim = size % 2 ? 2 : 3, .mesh_only = 1};
    fe_model *m = NULL;
    fx_code rc = fe_model_read_msh(path, &o, &m, fuzz_ctx);
    if ((rc == FX_OK) != (m != NULL)) abort();
    fe_model_destroy(&m);
    fuzz_check_status(rc);
    return 0;
}
