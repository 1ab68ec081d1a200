/* libFuzzer target: the matrix importers on arbitrary bytes - Matrix
 * Market K, M and DOF map, CalculiX .sti/.mas/.dof and Abaqus coordinate
 * text - each fed the same input for every file it reads. */
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *k = fuzz_file(0, "K.mtx", data, size);
    const char *d = fuzz_file(1, "dofs.txt", data, size);
    fe_system *s = NULL;
    fx_code rc = fe_system_read_matrices(k, k, d, NULL, &s, fuzz_ctx);  /* MM or RB-less */
    fe_system_destroy(&s, fuzz_ctx);
    fuzz_check_status(rc);
    rc = fe_system_read_matrices(k, k, NULL, NULL, &s, fuzz_ctx);       /* Abaqus */
    fe_system_destroy(&s, fuzz_ctx);
    fuzz_check_status(rc);
    const char *sti = fuzz_file(2, "job.sti", data, size);
    fuzz_file(3, "job.mas", data, size);
    fuzz_file(1, "job.dof", data, size);
    rc = fe_system_read_matrices(sti, NULL, NULL, NULL, &s, fuzz_ctx);  /* CalculiX */
    fe_system_destroy(&s, fuzz_ctx);
    fuzz_check_status(rc);
    return 0;
}
