/* Layout of fe_system, shared by assembly and the matrix importers. */
#ifndef FE_SYSTEM_IMPL_H
#define FE_SYSTEM_IMPL_H

#include "flexcms/fe.h"
#include "flexcms/idmap.h"

struct fe_system {
    size_t n;                    /* independent DOFs (equations)            */
    cholmod_sparse *K, *M;       /* n x n, upper-stored symmetric           */
    long *node;                  /* per equation (0 without a DOF map)      */
    int *comp;
    fx_idmap *eq_of;             /* node * 8 + comp -> equation             */
    size_t nall;                 /* active DOFs before constraints          */
    long *all_node;
    int *all_comp;
    cholmod_sparse *T;           /* nall x n, NULL when the identity        */
    const fe_model *model;       /* geometry, by reference; may be NULL     */
    int assembled;               /* K, M from model's elements (not read)   */
    int no_map;                  /* imported without a DOF map              */
    int prestressed;             /* K is K + K_sigma of the model's preload */
    double umax;                 /* its largest static translation          */
};

/* Allocates the arrays (not K, M, T) for n equations and nall DOFs. */
FX_NODISCARD fx_code fe__system_alloc(fe_system **out, size_t n, size_t nall, fx_ctx *ctx);
/* Builds eq_of from node/comp; a repeated DOF is an error. */
FX_NODISCARD fx_code fe__system_index(fe_system *s, fx_ctx *ctx);
/* Gives a system read from matrices its geometry (node coordinates and
 * sets): every node of the DOF map must be a node of it. */
FX_NODISCARD fx_code fe__system_set_geometry(fe_system *s, const fe_model *geometry,
                                             fx_ctx *ctx);

/* The all-DOF numbering by model node: first[i] the first all-DOF index
 * of node i, active[i] |= its components (nnodes each; active zeroed by
 * the caller); an all-DOF node missing from the model is an error (what
 * names the caller). */
FX_NODISCARD fx_code fe__all_dofs(const fe_system *s, const char *what, fx_idx *first,
                                  unsigned *active, fx_ctx *ctx);
/* Element e of the model loaded into *el (fe_elem_impl.h) and the all-DOF
 * indices g of its DOFs (in fe__elem_matrices' order) from that numbering;
 * returns their count. */
struct fe__elem;
int fe__elem_all_dofs(const fe_model *m, size_t e, const fx_idx *first,
                      const unsigned *active, struct fe__elem *el, fx_idx *g);
/* col[k] (nall): the equation that all-DOF k is, or -1 (dependent or
 * fixed): the col_of_row of fe__congruence. */
void fe__eq_of_all(const fe_system *s, fx_idx *col);

/* K_sigma (as fe_assemble_geometric) at the displacement ua over all
 * DOFs (nall: fixed ones included, so prescribed values count). */
FX_NODISCARD fx_code fe__geometric_all(const fe_system *s, const double *ua,
                                       cholmod_sparse **Kg, double *max_force, fx_ctx *ctx);
/* The preload's static solve and K += K_sigma (fe_prestress.c). */
FX_NODISCARD fx_code fe__prestress(fe_system *s, fx_ctx *ctx);

#endif
