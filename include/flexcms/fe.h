/* src/fe: finite-element models of links and the assembly of their mass and
 * stiffness matrices.
 *
 * A model holds nodes, elements, materials, sections, sets, single-point
 * constraints, point masses, springs and couplings (RBE2/RBE3), all by the
 * user's ids.  Assembly turns it into an fe_system: K and M over the
 * independent DOFs, with the DOF map (node id, component) <-> equation.
 *
 * Components are 1..6 = UX UY UZ RX RY RZ in the model's global frame.  A
 * planar model (dim 2) uses UX UY RZ.  Element node order follows Abaqus /
 * CalculiX for every element type (corner nodes first, then mid-side nodes). */
#ifndef FLEXCMS_FE_H
#define FLEXCMS_FE_H

#include <stddef.h>

#include "flexcms/sparse.h"

typedef struct fe_model fe_model;
typedef struct fe_system fe_system;

enum { FE_UX = 1, FE_UY, FE_UZ, FE_RX, FE_RY, FE_RZ };
#define FE_DOF_BIT(c) (1u << ((c) - 1))          /* component c in a DOF mask */
#define FE_DOFS_ALL 0x3Fu
#define FE_DOFS_TRANS 0x07u
const char *fe_dof_name(int comp);                /* "UX" ... "RZ" */

/* Element types.  Plane elements are plane stress or plane strain by their
 * section; trusses and beams in a dim-2 model are planar. */
typedef enum fe_elem_type {
    FE_TRUSS2,       /* 2-node truss, 2D or 3D                                  */
    FE_BEAM2,        /* 2-node Euler-Bernoulli beam (planar frame in dim 2)     */
    FE_BEAM2_TIM,    /* 2-node 3D Timoshenko beam                               */
    FE_T3, FE_Q4, FE_T6, FE_Q8,            /* plane stress / strain           */
    FE_S3, FE_S4, FE_S8,                   /* shells, 6 DOF per node          */
    FE_TET4, FE_TET10, FE_HEX8, FE_HEX20,  /* solids, 3 DOF per node: C3D4
                                              C3D10, C3D8 (trilinear, 2x2x2),
                                              C3D20 (3x3x3)                   */
    FE_HEX8I,        /* C3D8I: trilinear + incompatible modes, condensed        */
    FE_HEX20R,       /* C3D20R: 20-node brick, 2x2x2 integration (K and M)      */
    FE_WEDGE6,       /* C3D6: 6-node wedge (pentahedron)                        */
    FE_WEDGE15,      /* C3D15: 15-node wedge                                    */
    FE_BEAM3,        /* B32: 3-node quadratic 3D Timoshenko beam, 3-point rule  */
    FE_BEAM3R,       /* B32R: the same, stiffness with a 2-point rule           */
    FE_NTYPES
} fe_elem_type;

const char *fe_elem_type_name(fe_elem_type t);   /* "S8", "C3D10" style names */
/* The name in a model of dimension dim (planar trusses and Euler-Bernoulli
 * beams: T2D2, B23). */
const char *fe_elem_type_label(fe_elem_type t, int dim);
int fe_elem_type_nnodes(fe_elem_type t);

typedef enum fe_section_kind {
    FE_SEC_TRUSS, FE_SEC_BEAM, FE_SEC_PLANE_STRESS, FE_SEC_PLANE_STRAIN,
    FE_SEC_SHELL, FE_SEC_SOLID
} fe_section_kind;

typedef struct fe_material {
    const char *name;        /* any length; fe_model_add_material keeps a copy
                                (NULL is "")                                  */
    double E, nu, rho;
} fe_material;

/* Material axes of a section (*ORIENTATION). */
typedef enum fe_csys_kind {
    FE_CSYS_GLOBAL,          /* the global axes                              */
    FE_CSYS_RECT,            /* x along a, y in the plane of a and b          */
    FE_CSYS_CYL              /* a, b two points on the axis: at each point the
                                axes are radial, tangential, axial (a to b)  */
} fe_csys_kind;

typedef struct fe_section {
    const char *name;        /* any length; fe_model_add_section keeps a copy */
    fe_section_kind kind;
    int material;            /* index returned by fe_model_add_material      */
    double area;             /* truss, beam                                   */
    double Iy, Iz, J;        /* beam: second moments about local y, z; torsion */
    double ky, kz;           /* beam: shear correction factors (Timoshenko)   */
    double orient[3];        /* beam: a vector in the local x-y plane (3D)    */
    double thickness;        /* shell, plane                                  */
    int nodal_thickness;     /* shell: the thickness is interpolated from the
                                nodes' (fe_model_set_node_thickness; every
                                node must have one), not `thickness`         */
    fe_csys_kind csys;       /* solid: the material axes of an anisotropic
                                material (CalculiX's *ORIENTATION)           */
    double csys_a[3], csys_b[3];
} fe_section;

/* ---- building a model ----------------------------------------------- */
/* dim is 2 (planar, DOFs UX UY RZ) or 3. */
FX_NODISCARD fx_code fe_model_create(fe_model **out, int dim, fx_ctx *ctx);
void fe_model_destroy(fe_model **m);

int fe_model_dim(const fe_model *m);
/* Where the model came from (a file name), for error messages. */
void fe_model_set_source(fe_model *m, const char *source);

/* Ids are positive; a duplicate id is an error. */
FX_NODISCARD fx_code fe_model_add_node(fe_model *m, long id, double x, double y,
                                       double z, fx_ctx *ctx);
/* Anisotropic elasticity of material `material` (E and nu are then not
 * used): C is the 6 x 6 stiffness in the material axes, Voigt order xx yy
 * zz xy xz yz with engineering shear strains, its upper triangle packed by
 * columns (C11 C12 C22 C13 C23 C33 C14 ... C66: CalculiX's *ELASTIC,
 * TYPE=ANISO order).  Solid elements only. */
FX_NODISCARD fx_code fe_model_set_material_stiffness(fe_model *m, int material,
                                                     const double C[21], fx_ctx *ctx);
/* That stiffness (21 values), or NULL for an isotropic material. */
const double *fe_model_material_stiffness(const fe_model *m, int material);
/* Returns the material / section index in *index (may be NULL).  The model
 * copies the name; the rest of the struct is copied as it is. */
FX_NODISCARD fx_code fe_model_add_material(fe_model *m, const fe_material *mat,
                                           int *index, fx_ctx *ctx);
FX_NODISCARD fx_code fe_model_add_section(fe_model *m, const fe_section *sec,
                                          int *index, fx_ctx *ctx);
/* Nodes are checked to exist at assembly (files may list elements first). */
FX_NODISCARD fx_code fe_model_add_element(fe_model *m, long id, fe_elem_type type,
                                          const long *nodes, int section, fx_ctx *ctx);
/* The elements added from now on carry the type name the input gives them
 * (a deck's TYPE=B21), which messages and summaries show; NULL: none (they
 * are named by fe_elem_type_label). */
FX_NODISCARD fx_code fe_model_set_type_name(fe_model *m, const char *name, fx_ctx *ctx);
/* Sets are created on first use and extended by later calls. */
FX_NODISCARD fx_code fe_model_add_nset(fe_model *m, const char *name, const long *ids,
                                       size_t n, fx_ctx *ctx);
FX_NODISCARD fx_code fe_model_add_elset(fe_model *m, const char *name, const long *ids,
                                        size_t n, fx_ctx *ctx);
/* Fixes the components in dof_mask of a node (value 0). */
FX_NODISCARD fx_code fe_model_add_spc(fe_model *m, long node, unsigned dof_mask,
                                      fx_ctx *ctx);
/* Point mass with rotary inertia about the node (global axes): inertia is
 * the tensor's J11 J22 J33 J12 J13 J23 (Abaqus *ROTARY INERTIA order; the
 * off-diagonal entries are tensor components, -integral(x y dm)); NULL for
 * none.  A point mass activates the node's translations, and a rotation
 * when its inertia about that axis is non-zero. */
FX_NODISCARD fx_code fe_model_add_point_mass(fe_model *m, long node, double mass,
                                             const double inertia[6], fx_ctx *ctx);
/* Shell thickness t > 0 at an existing node (*NODAL THICKNESS), used by the
 * shell elements of sections with nodal_thickness set (the others keep
 * their section's thickness, as in Abaqus and CalculiX 2.20). */
FX_NODISCARD fx_code fe_model_set_node_thickness(fe_model *m, long node, double t,
                                                 fx_ctx *ctx);
/* Spring of stiffness k between component c1 of node n1 and component c2 of
 * node n2; n2 = 0 grounds it.  c1 = c2 = 0: an axial spring (CalculiX's
 * SPRINGA) between two distinct nodes, k along the line from n1 to n2 on
 * their translations (linear: the line of the undeformed model). */
FX_NODISCARD fx_code fe_model_add_spring(fe_model *m, long n1, int c1, long n2, int c2,
                                         double k, fx_ctx *ctx);
/* A linear multi-point constraint sum_k coefs[k] u(nodes[k], comps[k]) = 0
 * (*EQUATION): the first term's DOF becomes dependent, u_0 = -sum_k>0
 * coefs[k] / coefs[0] u_k, eliminated with the couplings; the other terms
 * may not be dependent in another equation or coupling. */
FX_NODISCARD fx_code fe_model_add_equation(fe_model *m, size_t n, const long *nodes,
                                           const int *comps, const double *coefs,
                                           fx_ctx *ctx);
/* RBE2: the dependent nodes follow the independent node rigidly in the
 * components of dof_mask. */
FX_NODISCARD fx_code fe_model_add_rbe2(fe_model *m, long indep, unsigned dof_mask,
                                       const long *dep, size_t n, fx_ctx *ctx);
/* RBE3: the reference node's motion (components ref_mask) is the weighted
 * least-squares average of the translations of the n independent nodes
 * (weights w, NULL for equal). */
FX_NODISCARD fx_code fe_model_add_rbe3(fe_model *m, long ref, unsigned ref_mask,
                                       const long *indep, const double *w, size_t n,
                                       fx_ctx *ctx);

/* ---- preload ------------------------------------------------------------
 * The static state that a model's stiffness is taken about (CalculiX's
 * *STATIC step before a *STEP, PERTURBATION *FREQUENCY): a model with a
 * preload is assembled (fe_assemble) with K + K_sigma(u), u the linear
 * static solution of the preload with the model's boundary conditions
 * (docs/elements.md, "Prestress").  Nodal forces and moments (comp 1..6,
 * global axes), prescribed displacements of fixed DOFs, and body loads on
 * an element set (NULL: every element): FE_BODY_GRAV, acceleration `value`
 * along dir; FE_BODY_CENTRIF, value = omega^2 about the axis through point
 * along dir (the load rho omega^2 r, r the distance from the axis). */
typedef enum fe_body_load_kind { FE_BODY_GRAV, FE_BODY_CENTRIF } fe_body_load_kind;
FX_NODISCARD fx_code fe_model_add_nodal_load(fe_model *m, long node, int comp, double value,
                                             fx_ctx *ctx);
FX_NODISCARD fx_code fe_model_add_prescribed(fe_model *m, long node, int comp, double value,
                                             fx_ctx *ctx);
FX_NODISCARD fx_code fe_model_add_body_load(fe_model *m, fe_body_load_kind kind,
                                            const char *elset, double value,
                                            const double point[3], const double dir[3],
                                            fx_ctx *ctx);
int fe_model_has_preload(const fe_model *m);

/* ---- reading a model -------------------------------------------------- */
size_t fe_model_nnodes(const fe_model *m);
size_t fe_model_nelements(const fe_model *m);
/* Node by index 0..nnodes-1 (insertion order). */
long fe_model_node_id(const fe_model *m, size_t i);
const double *fe_model_node_xyz(const fe_model *m, size_t i);
/* Index of a node id, or -1. */
long fe_model_node_index(const fe_model *m, long id);

typedef struct fe_element_view {
    long id;
    fe_elem_type type;
    const char *type_name;   /* as the input names it ("B21"), else the
                                label of its type (fe_elem_type_label)     */
    int nnodes;
    const long *nodes;       /* node ids */
    int section;
} fe_element_view;
void fe_model_element(const fe_model *m, size_t i, fe_element_view *out);
long fe_model_element_index(const fe_model *m, long id);
/* The element whose centroid (the mean of its nodes) is nearest the point
 * at: its id (0 when the model has none), the centroid in centre and the
 * natural coordinates of the element's centre in xi (as fe_strain_operator
 * takes them: 0 for quadrilaterals and bricks, 1/3 for triangles, 1/4 for
 * tetrahedra). */
long fe_model_element_nearest(const fe_model *m, const double at[3], double centre[3],
                              double xi[3]);

size_t fe_model_nmaterials(const fe_model *m);
const fe_material *fe_model_material(const fe_model *m, int i);
size_t fe_model_nsections(const fe_model *m);
const fe_section *fe_model_section(const fe_model *m, int i);
/* Assigns a section to every element of an element set (gmsh physical
 * groups, study files). */
FX_NODISCARD fx_code fe_model_assign_section(fe_model *m, const char *elset,
                                             int section, fx_ctx *ctx);

/* Set members by name; NULL if there is no such set. */
const long *fe_model_nset(const fe_model *m, const char *name, size_t *n);
const long *fe_model_elset(const fe_model *m, const char *name, size_t *n);
size_t fe_model_nnsets(const fe_model *m);
const char *fe_model_nset_name(const fe_model *m, size_t i);

/* ---- assembly --------------------------------------------------------- */
typedef enum fe_mass_kind {
    FE_MASS_CONSISTENT, FE_MASS_ROWSUM, FE_MASS_HRZ
} fe_mass_kind;

typedef struct fe_assemble_opts {
    fe_mass_kind mass;
    int keep_spc;            /* 1: leave single-point constraints in (for
                                free-free checks), 0: remove them          */
    const char *const *fix_nsets;  /* extra node sets to clamp (NULL-ended) */
} fe_assemble_opts;

/* Checks the model (materials, sections, element geometry, references) and
 * assembles K and M.  Errors name the element and what is wrong. */
FX_NODISCARD fx_code fe_assemble(const fe_model *m, const fe_assemble_opts *opts,
                                 fe_system **out, fx_ctx *ctx);

/* A system straight from matrices (imported from another FE code): K and M
 * upper-stored symmetric n x n, and for each equation its node id and
 * component (node and comp NULL: no DOF map).  Takes ownership of K and M.  geometry (may be NULL) supplies
 * node coordinates and is kept by reference. */
FX_NODISCARD fx_code fe_system_from_matrices(cholmod_sparse *K, cholmod_sparse *M,
                                             const long *node, const int *comp,
                                             const fe_model *geometry,
                                             fe_system **out, fx_ctx *ctx);

size_t fe_system_ndof(const fe_system *s);
const cholmod_sparse *fe_system_K(const fe_system *s);
const cholmod_sparse *fe_system_M(const fe_system *s);
long fe_system_dof_node(const fe_system *s, size_t eq);
int fe_system_dof_comp(const fe_system *s, size_t eq);
/* Equation of (node id, component), or -1 if inactive, fixed or dependent. */
fx_idx fe_system_find_dof(const fe_system *s, long node, int comp);
/* The coupling that made (node id, component) a dependent DOF, for
 * messages: the id of its RBE2 independent node (*kind 2) or RBE3 reference
 * node (*kind 3, the first RBE3 whose ring holds the node); 0 (*kind 0) when
 * the DOF is an equation, inactive, fixed or not coupled. */
long fe_system_dof_coupling(const fe_system *s, long node, int comp, int *kind);
/* "node 12 RZ" for messages. */
const char *fe_system_describe_dof(const fe_system *s, size_t eq, char *buf,
                                   size_t size);
/* The model it was assembled from (NULL for bare matrices without geometry). */
const fe_model *fe_system_model(const fe_system *s);
/* 1 when K and M were assembled from the model's elements; 0 when they were
 * read from files (the model, if any, gives node coordinates and sets only:
 * its elements carry no section, so nothing is integrated over them). */
int fe_system_assembled(const fe_system *s);

/* The pieces of a system that no stiffness joins (connected components of
 * K's nonzero pattern, a node's DOFs counted as one point): count, and the
 * first DOF's node and the DOF count of the first two pieces. */
typedef struct fe_pieces {
    size_t count;
    long node[2];
    size_t ndof[2];
} fe_pieces;
FX_NODISCARD fx_code fe_system_pieces(const fe_system *s, fe_pieces *out, fx_ctx *ctx);
/* Node coordinates of an equation's node, or of a node by id (NULL
 * without geometry or for an unknown node). */
const double *fe_system_dof_xyz(const fe_system *s, size_t eq);
const double *fe_system_node_xyz(const fe_system *s, long node);

/* All active DOFs before constraints (n_all of them) and the sparse map
 * u_all = T u from the independent DOFs: NULL when T is the identity. */
size_t fe_system_nall(const fe_system *s);
long fe_system_all_node(const fe_system *s, size_t k);
int fe_system_all_comp(const fe_system *s, size_t k);
const cholmod_sparse *fe_system_T(const fe_system *s);

/* Field mass matrix G_ab (n x n over the independent DOFs, unsymmetric
 * storage, G_ba = G_ab'): entry (i, j) is the integral of phi_i^a phi_j^b
 * rho dV, phi_i^a the component a (0 = x, 1 = y, 2 = z) of the displacement
 * field of unit DOF i, so u' G_ab v is the mass integral of u^a v^b.  The
 * fields are the elements' own interpolations: beams their axial and
 * transverse shape functions, shells the mid-surface translation; point
 * masses add m at (a-translation, b-translation) of their node (their
 * rotary inertia has no field).  Computed over all DOFs and reduced with T.
 * Sum_a G_aa equals M without rotary inertia.  A planar model's z blocks
 * are zero.  Needs the model (not for fe_system_from_matrices without
 * one). */
FX_NODISCARD fx_code fe_assemble_field_mass(const fe_system *s, int a, int b,
                                            cholmod_sparse **G, fx_ctx *ctx);
/* The same for npair (1..9) pairs ab[2 k], ab[2 k + 1] in one pass over the
 * elements (G[k]), and (xg not NULL) their position moments at xg + 2 n k:
 * xg[0..n) = T' G_all' X0 and xg[n..2n) = T' G_all X0, X0 the position
 * field over all DOFs (x_c in component c, zero rotations) and G_all the
 * field mass matrix before the couplings are eliminated: so X0' G_ab v is
 * the mass integral of x_a v^b for u = T v, also at coupling-dependent
 * nodes, whose position the independent DOFs cannot represent. */
FX_NODISCARD fx_code fe_assemble_field_mass_pairs(const fe_system *s, int npair,
                                                  const int *ab, cholmod_sparse **G,
                                                  double *xg, fx_ctx *ctx);

/* Geometric (initial-stress) stiffness K_sigma (n x n over the independent
 * DOFs, unsymmetric storage of a symmetric matrix) at the stress state of
 * the displacement u (n, e.g. a static solution K u = f): u' K_sigma u is
 * the work of the prestress on the second-order part of the strain.
 * Trusses and beams (Euler-Bernoulli and Timoshenko, planar and spatial):
 * each element's axial force N = E A (elongation) / L, constant along it,
 * times int (u'^2 + v'^2 + w'^2) dx of its interpolation (beams: the
 * transverse shape functions of their stiffness) plus the twist term
 * N (Iy + Iz) / (A L); bending moments and shear forces do not enter (see
 * docs/theory.md).  Continuum elements (plane, solid) and shells: int
 * sum_kl S_kl u,k . u,l dV with S the Cauchy stress D strain(u) at the
 * stiffness's integration points (the condensed incompatible modes of Q4,
 * C3D8I and S4 in the strain; shells: the degenerated solid's field, plane
 * stress in the lamina).  K x = lambda K_sigma x gives the buckling loads
 * lambda f; K + K_sigma is the stiffness about the prestressed state.
 * Other element types (3-node beams) are refused (FX_EUNSUP, naming the
 * element).  *max_force (may be NULL): the largest |N| of the trusses and
 * beams (0 without). */
FX_NODISCARD fx_code fe_assemble_geometric(const fe_system *s, const double *u,
                                           cholmod_sparse **Kg, double *max_force,
                                           fx_ctx *ctx);

/* Strain and stress recovery at a point of element elem_id: strain = E u,
 * stress = S u over the independent DOFs (E, S: 6 x n sparse, either may be
 * NULL), so a gauge can be precomputed once and applied to every
 * displacement (also reduced ones, through T_cb).
 * - solids, plane elements, shells: global axes, components xx yy zz xy
 *   xz yz (engineering shear strains); xi are the element's natural
 *   coordinates (triangles and tetrahedra: area/volume coordinates 0..1);
 *   shells: xi[2] in [-1, 1] through the thickness (+1: the side the
 *   normal n = x,xi x x,eta points to), so +-1 are the surface strains.
 *   Plane stress: zz is the Poisson contraction; plane strain: zz = 0.
 * - beams and trusses: local axes (x along the element, y, z the section
 *   axes): xi[0] in [-1, 1] from node 1 to node 2, xi[1], xi[2] the fibre
 *   offsets y, z; component xx is the axial strain of that fibre (tension,
 *   bending), xy and xz the torsion shear strains of a circular section
 *   (-z, y) theta_x'; the others are zero.  Planar beams: y in the plane.
 * Incompatible modes (Q4, hex8, S4) and MITC shear are recovered as in the
 * stiffness.  Stress = D strain with the 3D isotropic D (continuum and
 * shells; plane stress and shells have zero normal stress zz) or E, G
 * (beams, trusses). */
FX_NODISCARD fx_code fe_strain_operator(const fe_system *s, long elem_id,
                                        const double xi[3], cholmod_sparse **E,
                                        cholmod_sparse **S, fx_ctx *ctx);
/* strain[6], stress[6] (either may be NULL) from u (n independent DOFs). */
FX_NODISCARD fx_code fe_recover_strain(const fe_system *s, const double *u, long elem_id,
                                       const double xi[3], double strain[6],
                                       double stress[6], fx_ctx *ctx);

/* Factors K (sparse Cholesky).  If K is singular, fails with FX_ENOTSPD and
 * a message naming the node and component of a DOF without stiffness (an
 * unconstrained rigid-body motion, a mechanism, a shell's drilling or a
 * truss node's rotation); *bad_eq (may be NULL) receives the equation, -1
 * when K is positive definite. */
FX_NODISCARD fx_code fe_system_check_stiffness(const fe_system *s, fx_idx *bad_eq,
                                               fx_ctx *ctx);

/* For a model with a preload: 1 when K is K + K_sigma, with the largest
 * static displacement component (translations) in *umax (may be NULL). */
int fe_system_prestressed(const fe_system *s, double *umax);

void fe_system_destroy(fe_system **s, fx_ctx *ctx);

/* ---- file formats: import and export ---------------------------------
 * Readers check what they read: every error names the file and the line
 * (or the byte offset in binary files) and what was expected.  See
 * docs/formats.md for the supported subset of each format. */

/* A material and section given to an element set from outside the file
 * (gmsh physical groups, study files, the command line). */
typedef struct fe_group_assign {
    const char *elset;       /* element set name (gmsh: physical name or number) */
    fe_material material;
    fe_section section;      /* section.material is ignored: it gets `material` */
} fe_group_assign;

typedef struct fe_read_opts {
    int dim;                 /* 0: from the file; 2 or 3 for formats that cannot
                                tell (gmsh, unv: planar meshes have z = 0)       */
    const fe_group_assign *assign;   /* applied after reading, in order         */
    size_t nassign;
    int mesh_only;           /* 1: elements without a section are allowed
                                (conversion, viewing); 0: an error           */
    int step;                /* .inp: the step (1-based) whose boundary
                                conditions apply; 0: the first *FREQUENCY step
                                (the first step if none is)                   */
    int strict;              /* .inp: refuse element types read with another
                                formulation than the deck names (0: warn)     */
} fe_read_opts;

/* Reads a model, choosing the reader by extension (.inp, .msh, .unv) or, for
 * other names, by content.  opts may be NULL.  Unsupported keywords and
 * entities are listed in one warning, never silently dropped. */
FX_NODISCARD fx_code fe_model_read(const char *path, const fe_read_opts *opts,
                                   fe_model **out, fx_ctx *ctx);
/* The individual readers (same contract). */
FX_NODISCARD fx_code fe_model_read_inp(const char *path, const fe_read_opts *opts,
                                       fe_model **out, fx_ctx *ctx);
FX_NODISCARD fx_code fe_model_read_msh(const char *path, const fe_read_opts *opts,
                                       fe_model **out, fx_ctx *ctx);
FX_NODISCARD fx_code fe_model_read_unv(const char *path, const fe_read_opts *opts,
                                       fe_model **out, fx_ctx *ctx);

/* Imports K and M written by another program.  The format is chosen by the
 * files:
 *  - Matrix Market (K and M files starting '%%MatrixMarket'): `dofs` is a DOF
 *    map (NULL: none), a text file with one "node component" pair per line,
 *    the k-th pair naming equation k (1-based order); component 1..6 or UX
 *    UY UZ RX RY RZ; lines starting '#' or '%' are comments.
 *  - CalculiX *MATRIX STORAGE (K = jobname.sti, M = jobname.mas, dofs =
 *    jobname.dof; M and dofs may be NULL to derive them from K).
 *  - Abaqus *MATRIX GENERATE text ("node, dof, node, dof, value" lines;
 *    dofs must be NULL: the map is the sorted set of (node, dof) seen).
 *  - Rutherford-Boeing (.rb .rsa .psa; dofs as for Matrix Market).
 * geometry (may be NULL) is kept by reference for coordinates. */
FX_NODISCARD fx_code fe_system_read_matrices(const char *K, const char *M,
                                             const char *dofs,
                                             const fe_model *geometry,
                                             fe_system **out, fx_ctx *ctx);

/* ---- a model from a path -------------------------------------------
 * One rule for what a MODEL argument names (docs/formats.md, "What a MODEL
 * is"), in this order:
 *  - a folder: K.mtx, M.mtx and dofs.txt (optional) in it, as
 *    fe_system_write_mtx (flexcms assemble --mtx) writes them;
 *  - a CalculiX jobname.sti or jobname.mas: the .sti, .mas and .dof beside
 *    each other;
 *  - a .mtx file: K in Matrix Market or Abaqus coordinate text, with the
 *    mass matrix `mass` or its sibling (P_K.mtx -> P_M.mtx and P_dofs.txt,
 *    K.mtx -> M.mtx and dofs.txt, Abaqus NAME_STIF1.mtx -> NAME_MASS1.mtx);
 *  - another existing file: a mesh or deck (fe_model_read), assembled;
 *  - a prefix P of P_K.mtx and P_M.mtx (P_dofs.txt optional).
 * A Matrix Market set without a DOF map gives a system whose equations
 * have no node (fe_system_dof_node 0: messages name the row). */
typedef struct fe_load_opts {
    const fe_read_opts *read;         /* meshes (may be NULL)                  */
    const fe_assemble_opts *assemble; /* meshes (NULL: consistent mass)        */
    const char *mass, *dofs;          /* with a stiffness file: M and the DOF
                                         map (NULL: the siblings)             */
    const char *geometry;             /* matrices: a mesh giving node
                                         coordinates (NULL: none)             */
    int need_dof_map;                 /* refuse Matrix Market without a map   */
    /* Meshes: called after reading, before assembly (joint centre nodes). */
    fx_code (*prepare)(fe_model *m, void *user, fx_ctx *ctx);
    void *user;
    const char *prepare_what;         /* what prepare adds, for the refusal of
                                         matrices ("joints")                 */
} fe_load_opts;

/* Loads the system a path names (opts may be NULL).  *model is the mesh or
 * the geometry (NULL without); the system keeps it by reference, so destroy
 * the system first.  Mesh-only options (sections, dimension, fixed sets,
 * lumped mass, prepare) given with matrices, or matrix options with a mesh,
 * are errors.  Records the "read" and "assembly" timings. */
FX_NODISCARD fx_code fe_system_load(const char *path, const fe_load_opts *opts,
                                    fe_model **model, fe_system **sys, fx_ctx *ctx);
/* What fe_system_load takes a path for, without reading it: a mesh or
 * deck, matrices (a prefix P of P_K.mtx and P_M.mtx included), or nothing
 * loadable. */
typedef enum fe_source_kind { FE_SOURCE_NONE, FE_SOURCE_MESH, FE_SOURCE_MATRICES } fe_source_kind;
fe_source_kind fe_path_kind(const char *path);

/* Writes DIR/K.mtx, DIR/M.mtx (Matrix Market, symmetric) and DIR/dofs.txt
 * (the DOF map above) atomically, creating DIR if needed.  comment (may be
 * NULL) goes into the headers. */
FX_NODISCARD fx_code fe_system_write_mtx(const fe_system *s, const char *dir,
                                         const char *comment, fx_ctx *ctx);

/* Point data for VTK output: ncomp (1 or 3) values per model node, in node
 * index order (fe_model_node_id). */
typedef struct fe_point_field {
    const char *name;
    int ncomp;
    const double *values;
} fe_point_field;

/* The nodal field of a DOF-space vector u (fe_system_ndof entries, through
 * fe_system_T when there is one): out[3 k + c] = component first + c of node
 * index k (first = FE_UX for displacements, FE_RX for rotations); 0 where a
 * node has no such DOF.  out holds 3 fe_model_nnodes values. */
FX_NODISCARD fx_code fe_system_nodal_field(const fe_system *s, const double *u,
                                           int first, double *out, fx_ctx *ctx);
/* Mode shapes X (ndof x nmodes, column-major) on the system's mesh as
 * 3-component point fields mode_1, mode_2, ... for ParaView; refused when
 * the system has no node coordinates. */
FX_NODISCARD fx_code fe_system_write_modes_vtu(const fe_system *s, const double *X,
                                               size_t nmodes, const char *path, fx_ctx *ctx);
/* Names the DOF of equation eq in the failure recorded (FX_PREFIX with
 * code): its node and component in the input file, or the matrix row. */
fx_code fe_system_prefix_dof(const fe_system *s, size_t eq, fx_code code, const char *input,
                             fx_ctx *ctx);

/* VTK XML unstructured grid of the mesh with point data (ParaView, meshio).
 * Cell data "element_id" and "section"; point data "node_id". */
FX_NODISCARD fx_code fe_model_write_vtu(const fe_model *m, const char *path,
                                        const fe_point_field *fields, size_t nfields,
                                        fx_ctx *ctx);
/* The same, binary = 1: raw little-endian arrays in an appended section
 * (VTK file version 1.0, UInt64 headers), several times smaller and faster
 * to write and read for large meshes; binary = 0 is fe_model_write_vtu. */
FX_NODISCARD fx_code fe_model_write_vtu_fmt(const fe_model *m, const char *path,
                                            const fe_point_field *fields, size_t nfields,
                                            int binary, fx_ctx *ctx);
/* A ParaView collection (.pvd) of n datasets (paths as written into the
 * file, usually relative to it) at the given times. */
FX_NODISCARD fx_code fe_write_pvd(const char *path, const char *const *files,
                                  const double *times, size_t n, fx_ctx *ctx);

/* ---- STL surfaces (src/fe/fe_stl.c) ----------------------------------- */
typedef struct fe_stl_props {
    size_t ntri;
    double volume;           /* enclosed, > 0                                  */
    double centre[3];        /* of the enclosed solid                          */
    double inertia[6];       /* about the centre, unit density: Ixx Iyy Izz Ixy
                                Iyz Izx (tensor entries, Ixy = -int x y dV)   */
    double lo[3], hi[3];     /* bounding box                                   */
} fe_stl_props;

/* Reads a binary or ASCII STL, coordinates times scale, and checks it is a
 * closed, consistently oriented surface (every edge in two triangles, once
 * each way, corners welded by exact coordinates; the triangles facing out):
 * otherwise an error says how many edges are open and where one is.  Gives
 * the enclosed solid's volume, centre and inertia by the divergence
 * theorem. */
FX_NODISCARD fx_code fe_stl_read(const char *path, double scale, fe_stl_props *out,
                                 fx_ctx *ctx);
/* Meshes the closed STL into quadratic tetrahedra with the gmsh program:
 * geo (written) merges it as the surface loop of one volume, largest
 * element size `size` in the STL's units; the mesh goes to msh through a
 * temporary renamed at the end, gmsh's messages to log. */
FX_NODISCARD fx_code fe_stl_mesh(const char *gmsh, const char *stl, double size,
                                 const char *geo, const char *msh, const char *log,
                                 fx_ctx *ctx);

#endif
