/* Internals shared by the file readers and writers of src/fe. */
#ifndef FE_READ_IMPL_H
#define FE_READ_IMPL_H

#include "fe_impl.h"

/* Applies opts->assign (materials and sections by element set) and, unless
 * opts->mesh_only, checks that every element has a section.  describe(e)
 * may add where element index e came from ("line 12", "physical group 3"). */
FX_NODISCARD fx_code fe__read_finish(fe_model *m, const fe_read_opts *opts,
                                     void (*describe)(const void *user, size_t e,
                                                      char *buf, size_t size),
                                     const void *user, fx_ctx *ctx);

/* Sorts every node set and keeps each node once (readers whose format may
 * list a node twice in a group). */
void fe__model_unique_nsets(fe_model *m);

/* Sets the dimension of a model that was built as 3D before the file said
 * it is planar; nodes must have z = 0. */
FX_NODISCARD fx_code fe__model_set_planar(fe_model *m, fx_ctx *ctx);

/* Removes the elements e with drop[e] != 0 (the element sets must not be
 * built yet); the others keep their order. */
FX_NODISCARD fx_code fe__model_drop_elements(fe_model *m, const unsigned char *drop,
                                             fx_ctx *ctx);

/* One cyclic symmetry tie: the sector's dependent nodes, each with the
 * independent node it repeats one sector on (dep[p] == indep[p]: a node on
 * the axis), the axis from a to b, N sectors, nodal diameter nd. */
typedef struct fe__cyclic {
    double a[3], b[3];
    int nsector, nd;
    const long *dep, *indep;
    size_t npair;
} fe__cyclic;
/* Doubles the model (a copy with node ids + the largest id, element ids +
 * the largest id: the imaginary part) and ties both copies by the cyclic
 * conditions of nodal diameter nd (fe_cyclic.c); every frequency then
 * appears twice, as in CalculiX. */
FX_NODISCARD fx_code fe__model_cyclic(fe_model *m, const fe__cyclic *cs, size_t ncs,
                                      fx_ctx *ctx);

/* FX_EINVAL unless path names a regular file: a device or a pipe
 * (/dev/zero) would be read for ever. */
FX_NODISCARD fx_code fe__check_regular(const char *path, fx_ctx *ctx);

/* Removes trailing blanks in place and returns s after leading blanks. */
char *fe__trim(char *s);

/* Component names or numbers: "1".."6", "UX".."RZ"; 0 if neither. */
int fe__parse_comp(const char *s);

/* A growing list of distinct short texts with a count and the first place
 * each was seen: the one warning about what a reader ignored. */
typedef struct fe__ignored {
    struct { char *what; long count; long first_line; int file; } *item;   /* what: any length */
    size_t n, cap;
} fe__ignored;
FX_NODISCARD fx_code fe__ignored_add(fe__ignored *ig, const char *what, int file,
                                     long line, fx_ctx *ctx);
/* "ignored (not supported): *STEP (line 40), *FREQUENCY (line 41, 2x)". */
void fe__ignored_warn(const fe__ignored *ig, const char *const *files, fx_ctx *ctx);
/* The same warning under another label ("label: what (line 4), ..."). */
void fe__ignored_warn_as(const fe__ignored *ig, const char *const *files, const char *label,
                         fx_ctx *ctx);
void fe__ignored_free(fe__ignored *ig);

/* Upper-stored symmetric matrix from *pA (unsymmetric storage, consumed)
 * that holds one triangle, or both agreeing to 1e-12 of its largest entry. */
FX_NODISCARD fx_code fe__symmetrize(cholmod_sparse **pA, const char *path,
                                    cholmod_sparse **out, fx_ctx *ctx);
/* A Rutherford-Boeing file as an upper-stored symmetric matrix. */
FX_NODISCARD fx_code fe__read_rb(const char *path, cholmod_sparse **out, fx_ctx *ctx);

#endif
