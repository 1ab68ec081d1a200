/* Element library internals: what every element routine receives and
 * returns.  Never included outside src/fe. */
#ifndef FE_ELEM_IMPL_H
#define FE_ELEM_IMPL_H

#include "flexcms/fe.h"

enum {
    FE__MAXNODE = 20,                    /* hex20                           */
    FE__MAXDOF = 60,                     /* 20 nodes x 3, 8 nodes x 6       */
    FE__WS_DOUBLES = 8 * FE__MAXDOF * FE__MAXDOF  /* element scratch        */
};

/* One element as the element routines see it: geometry and properties
 * resolved, already checked for sign and range by the assembly. */
typedef struct fe__elem {
    long id;
    fe_elem_type type;
    const char *tname;                   /* as the input names it (messages) */
    int dim;                             /* model dimension, 2 or 3         */
    int nn;                              /* nodes                           */
    double x[3 * FE__MAXNODE];           /* node coordinates, node-major    */
    const fe_material *mat;
    const double *C;                     /* anisotropic stiffness, or NULL  */
    const fe_section *sec;
    double t[FE__MAXNODE];               /* thickness at the nodes (shells:
                                            *NODAL THICKNESS or the section's) */
} fe__elem;

/* Scratch memory for one element, allocated once per assembly. */
typedef struct fe__ws {
    double *buf;                         /* FE__WS_DOUBLES                  */
} fe__ws;

/* The components each node of an element of type t activates (a DOF mask)
 * in a model of dimension dim; 0 if the type is not allowed there. */
unsigned fe__elem_dofs(fe_elem_type t, int dim);

/* Number of set bits (components per node). */
int fe__mask_count(unsigned mask);

/* The adjugate B of the 3 x 3 matrix A (column-major); returns det A. */
double fe__adj3(const double A[9], double B[9]);

/* Element stiffness ke and consistent mass me (nd x nd, column-major, both
 * triangles) in global axes, nd = nn * (components in fe__elem_dofs), the
 * DOFs ordered node by node, components ascending.  me may be NULL.
 * Fails (naming the element) on degenerate geometry. */
FX_NODISCARD fx_code fe__elem_matrices(const fe__elem *e, double *ke, double *me,
                                       fe__ws *ws, fx_ctx *ctx);

/* Family routines behind fe__elem_matrices. */
FX_NODISCARD fx_code fe__truss_matrices(const fe__elem *e, double *ke, double *me,
                                        fx_ctx *ctx);
FX_NODISCARD fx_code fe__beam_matrices(const fe__elem *e, double *ke, double *me,
                                       double *work, fx_ctx *ctx);
/* 3-node beams B32, B32R (fe_elem_beam3.c). */
FX_NODISCARD fx_code fe__beam3_matrices(const fe__elem *e, double *ke, double *me,
                                        fx_ctx *ctx);

/* Continuum (plane and solid) elements, fe_elem_iso.c. */
/* xout (may be NULL): the condensation X = Kii^-1 Kic of the incompatible
 * modes (ni x nd), so their amplitudes are -X u. */
FX_NODISCARD fx_code fe__continuum_matrices(const fe__elem *e, double *ke, double *me,
                                            double *xout, double *work, fx_ctx *ctx);
/* Shape functions N and their natural derivatives dN (3 per node) of any
 * element type with an isoparametric interpolation (plane, solid, shell). */
void fe__shape(fe_elem_type t, const double *xi, double *N, double *dN);
/* Gauss-Legendre product rule (n per direction) on [-1,1]^nsd and the
 * conical product rule exact for degree p on the unit simplex. */
int fe__rule_box(int nsd, int n, double (*xi)[3], double *w);
int fe__rule_simplex(int nsd, int p, double (*xi)[3], double *w);
/* The elasticity matrix at the point x (global; read only when it varies:
 * an anisotropic material in cylindrical axes). */
void fe__elasticity(const fe__elem *e, const double *x, double *D);
/* x = sum N_a x_a, the point of shape-function values N. */
void fe__elem_point(const fe__elem *e, const double *N, double *x);
/* The material axes of a section at the point x (columns e1 e2 e3 in
 * global components; x is read for cylindrical axes only). */
void fe__material_axes(const fe_section *sec, const double *x, double A[9]);
/* The 6 x 6 matrix of a packed upper triangle (fe_material.C). */
void fe__unpack_stiffness(const double *C, double *D);

/* Shells S3 S4 S8, fe_elem_shell.c. */
FX_NODISCARD fx_code fe__shell_matrices(const fe__elem *e, double *ke, double *me,
                                        double *xout, double *work, fx_ctx *ctx);

/* Strain recovery: Br (6 x nd, column-major) maps the element DOFs to the
 * strain at natural point xi.  Continuum and shells: global axes, xx yy zz
 * xy xz yz with engineering shear (shells: xi[2] is the thickness
 * coordinate in [-1, 1]); beams and trusses: local axes, x along the
 * element, xi[0] in [-1, 1] along it, xi[1], xi[2] the fibre offsets y, z
 * in the section axes. */
FX_NODISCARD fx_code fe__continuum_strain(const fe__elem *e, const double *xi, double *Br,
                                          double *work, fx_ctx *ctx);
FX_NODISCARD fx_code fe__shell_strain(const fe__elem *e, const double *xi, double *Br,
                                      double *work, fx_ctx *ctx);
FX_NODISCARD fx_code fe__beam_strain(const fe__elem *e, const double *xi, double *Br,
                                     fx_ctx *ctx);
/* The same rows for the 3-node beams (B32, B32R): fibre (xi[1], xi[2]) in
 * the frame of the tangent at xi[0]; 6 x 18. */
FX_NODISCARD fx_code fe__beam3_strain(const fe__elem *e, const double *xi, double *Br,
                                      fx_ctx *ctx);
void fe__truss_strain(const fe__elem *e, double *Br);

/* Translational displacement field of an element at nq quadrature points
 * (the field mass): weight wq[q] (rho dV included) and Phi_q, 3 x nd
 * column-major at Phi + 3 nd q, row a the component a of the displacement
 * of unit DOF j (shells: the mid-surface; beams: the axial and transverse
 * shape functions).  nq <= FE__MAXQ.  Returns nq, or -1 with *rc set. */
enum { FE__MAXQ = 64 };
int fe__elem_field(const fe__elem *e, double *wq, double *Phi, fx_ctx *ctx, fx_code *rc);
int fe__truss_field(const fe__elem *e, double *wq, double *Phi);
int fe__beam_field(const fe__elem *e, double *wq, double *Phi, fx_ctx *ctx, fx_code *rc);
int fe__beam3_field(const fe__elem *e, double *wq, double *Phi, fx_ctx *ctx, fx_code *rc);
int fe__continuum_field(const fe__elem *e, double *wq, double *Phi, fx_ctx *ctx,
                        fx_code *rc);
int fe__shell_field(const fe__elem *e, double *wq, double *Phi, fx_ctx *ctx, fx_code *rc);

/* Geometric (initial-stress) stiffness kg (nd x nd, global axes, the DOF
 * order of fe__elem_matrices) of a truss or beam at the element
 * displacements ue, and its axial force *force = E A (elongation) / L:
 * kg = N int (u'^2 + v'^2 + w'^2) dx of the element's interpolation (the
 * second-order part of the Green-Lagrange axial strain), for beams also the
 * twist term N (Iy + Iz) / (A L) of a doubly symmetric section (fe_geom.c). */
void fe__truss_geometric(const fe__elem *e, const double *ue, double *kg, double *force);
FX_NODISCARD fx_code fe__beam_geometric(const fe__elem *e, const double *ue, double *kg,
                                        double *work, double *force, fx_ctx *ctx);

/* The same for continuum elements (plane and solid) and shells (S3 S4 S8):
 * kg = int G' S G dV with S the stress D strain of ue at the stiffness's
 * integration points (the condensed incompatible modes of Q4, C3D8I and S4
 * in the strain) and G the gradient of the element's displacement
 * interpolation (shells: of the degenerated solid's, mid-surface
 * translations and theta x n through the thickness), the same for each
 * displacement component (fe_elem_iso.c, fe_elem_shell.c). */
FX_NODISCARD fx_code fe__continuum_geometric(const fe__elem *e, const double *ue, double *kg,
                                             double *work, fx_ctx *ctx);
FX_NODISCARD fx_code fe__shell_geometric(const fe__elem *e, const double *ue, double *kg,
                                         double *work, fx_ctx *ctx);

/* Dispatch: kg of any element that has one (*force: a line element's
 * axial force, else 0); FX_EUNSUP naming the element otherwise. */
FX_NODISCARD fx_code fe__elem_geometric(const fe__elem *e, const double *ue, double *kg,
                                        fe__ws *ws, double *force, fx_ctx *ctx);

/* Fills el from element e of the model, its node indices idx resolved. */
struct fe_model;
void fe__elem_load(const struct fe_model *m, size_t e, const long *idx, fe__elem *el);

/* Replaces a consistent element mass me (nd x nd; nn nodes with the
 * components comps[0..nc) each) by its lumped diagonal (row-sum or HRZ). */
/* Solves A X = B in place for a small SPD A (n x n, column-major) and m
 * right-hand sides by Cholesky, without BLAS (element-sized, hot loops);
 * returns 0 if A is not positive definite. */
int fe__small_posv(int n, double *A, int m, double *B);
void fe__lump_mass(fe_mass_kind kind, int nn, int nc, const int *comps, double *me);

/* Local frame of a 2-node line element: e1 along the axis, e2 in the plane
 * of e1 and the orientation vector, e3 = e1 x e2.  Returns the length, or
 * a negative value when orient is (nearly) parallel to the axis. */
double fe__line_frame(const double *x1, const double *x2, const double *orient,
                      double R[9]);

/* ---- multi-point constraints (fe_mpc.c) -------------------------------- */
struct fe_model;

/* Per-node DOF masks and the three numberings: all active DOFs, the
 * intermediate equations (active, not fixed: what elements assemble into)
 * and the independent equations (also not dependent in an RBE). */
typedef struct fe__dofmap {
    size_t nn;
    int dim;
    const unsigned *active, *fixed, *dep;
    const fx_idx *first_all, *first_int, *first_ind;
    size_t nall, nint, n;
} fe__dofmap;

/* Rank of component c among the set bits of mask. */
static inline int fe__rank(unsigned mask, int c)
{
    return fe__mask_count(mask & (FE_DOF_BIT(c) - 1));
}

/* Checks the RBE2/RBE3 couplings, activates the DOFs they need (after the
 * elements have activated theirs) and marks the dependent DOFs in dep. */
FX_NODISCARD fx_code fe__mpc_activate(const struct fe_model *m, unsigned *active,
                                      unsigned *dep, fx_ctx *ctx);

/* After the fixed masks are known: marks the ring translations each RBE3
 * group makes dependent (its reference node's DOFs stay independent). */
FX_NODISCARD fx_code fe__mpc_rbe3_dependent(const struct fe_model *m, const unsigned *fixed,
                                            unsigned *dep, fx_ctx *ctx);

/* The maps u_int = Tint u and u_all = Tall u from the independent DOFs. */
FX_NODISCARD fx_code fe__mpc_transform(const struct fe_model *m, const fe__dofmap *map,
                                       cholmod_sparse **Tint, cholmod_sparse **Tall,
                                       fx_ctx *ctx);

/* C = T' A T for such a T (rows: DOFs of A; columns: independent DOFs),
 * A upper-stored symmetric (C too) or unsymmetric.  col_of_row[r] is the
 * column whose DOF row r is (T has a single 1 there, and these columns
 * increase with r), or -1 for a dependent or fixed row. */
FX_NODISCARD fx_code fe__congruence(const cholmod_sparse *A, const cholmod_sparse *T,
                                    const fx_idx *col_of_row, cholmod_sparse **C,
                                    fx_ctx *ctx);

#endif
