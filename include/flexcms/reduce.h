/* src/reduce: Craig-Bampton reduction and the reduced flexible body.
 *
 * A reduced body is the data contract between src/reduce (which computes it
 * and writes it to the body file) and src/dyn (which integrates it).  Its
 * reduced coordinates are [u_b; eta]: the nb interface DOFs first, then the
 * nm fixed-interface modal coordinates; u_all = T [u_b; eta].
 *
 * Inertia invariants (docs/theory.md section 5), all in the body's
 * model frame, about its origin.  With t_a the rigid translation fields,
 * r_a the rigid rotation fields (translational entries e_a x x_k, rotational
 * entries e_a), X0 the position field (node coordinates in the translational
 * entries) and G_ab the field mass matrices (fe: entries are the integral
 * of phi_i^a phi_j^b rho dV, so that u' G_ab v is the mass integral of
 * u^a v^b):
 *   mass           m    = t_a' M t_a
 *   first_moment   s_a  = t_a' M X0
 *   inertia        J_ab = r_a' M r_b                        (3 x 3)
 *   Ct             row a = t_a' M T                          (3 x n)
 *   Cr             row a = r_a' M T                          (3 x n)
 *   S              S_ab = T' G_ab T                          (9 blocks n x n)
 *   sx             sx_ab = X0_a' G_ab T  with X0_a the a-component of X0
 *                  in G's translational entries              (9 rows of n)
 * K and M are K_cb = T' K T and M_cb = T' M T.  A planar body (dim 2) uses
 * a, b in {x, y} only; its z rows and blocks are zero. */
#ifndef FLEXCMS_REDUCE_H
#define FLEXCMS_REDUCE_H

#include <stddef.h>

#include "flexcms/base.h"
#include "flexcms/fe.h"

typedef struct red_body {
    int dim;                 /* 2 (planar) or 3                                */
    size_t n, nb, nm;        /* n = nb + nm                                   */
    double *K, *M;           /* n x n, column-major                           */

    long *bnode;             /* nb: node id of each interface DOF             */
    int *bcomp;              /* nb: its component 1..6                        */
    size_t ninode;           /* distinct interface nodes                      */
    long *inode;             /* ninode ids                                    */
    double *ixyz;            /* 3 per interface node                          */
    double *freq_hz;         /* nm fixed-interface natural frequencies        */

    double mass;
    double first_moment[3];
    double inertia[9];       /* J about the origin, column-major 3 x 3        */
    double *Ct, *Cr;         /* 3 x n each, column-major (Ct[a + 3 j])        */
    double *S;               /* 9 blocks n x n: S_ab at S + (a + 3 b) n n     */
    double *sx;              /* 9 x n: sx_ab at sx + (a + 3 b) n              */

    /* Recovery data (optional, nrec = 0 when absent): rows of T. */
    size_t nrec;
    long *rnode;             /* nrec node ids                                 */
    int *rcomp;              /* nrec components                               */
    double *Trec;            /* nrec x n, column-major                        */
    double *rxyz;            /* 3 per row: its node's coordinates (NaN: none) */

    /* Strain recovery (optional, ngauge = 0 when absent): at gauge g
     * (element gelem[g], natural coordinates gxi[3 g..]) strain = rows
     * 6 g..6 g+5 of Erec times q, stress the same of Srec; components and
     * axes as fe_strain_operator defines them. */
    size_t ngauge;
    long *gelem;
    double *gxi;
    double *Erec, *Srec;     /* 6 ngauge x n, column-major                    */

    /* Checks computed at reduction time.  The rigid-body and mass-property
     * checks need node coordinates and a free-free model (K times every
     * rigid-body field ~ 0); otherwise they are NaN (not applicable). */
    double check_rigid_residual;   /* ||K_cb R_b|| / (||K_bb|| ||R_b||), K_bb
                                      the unreduced interface block (K_cb's own
                                      is ~0 for a determinate interface)       */
    double check_mass_rel;         /* |m_cb - m| / m                          */
    double check_com_rel;          /* centre of mass error / body size        */
    double check_inertia_rel;      /* ||J_cb - J|| / ||J||                     */
    double check_ortho;            /* max |Phi' M_ii Phi - I|                  */
    double check_rigid_repro;      /* max ||R_i - Psi R_b|| / ||R_i|| over the
                                      rigid fields: T reproduces rigid motion */
    double check_sturm_missed;     /* eigenvalues of K_ii, M_ii below the highest
                                      kept mode that the eigensolver missed, by
                                      a Sturm count: 0 proves the modes are the
                                      lowest; NaN: not counted                 */
    int have_field_mass;     /* 1: S and sx are filled; 0: the field mass
                                matrices G_ab were not available (zeros)   */
    /* Geometric stiffness per unit centrifugal load (NULL when absent: a
     * model with other elements than trusses and beams, bare matrices, or
     * a file written before it): 6 blocks n x n, block p at Kw + p n n for
     * the products w_x^2, w_y^2, w_z^2, w_x w_y, w_y w_z, w_z w_x of the
     * body's angular velocity w in its frame.  Block p is T' K_sigma(u_p) T
     * (fe_assemble_geometric), u_p the static response K_ii u_i = f_i of
     * the interior, the interface held, to the centrifugal load of that
     * product about the body's origin, f = int rho phi' (|w|^2 x -
     * w (w.x)) dV; so sum_p w_p Kw_p is the stiffening at the angular
     * velocity w (docs/theory.md section 5). */
    double *Kw;
    /* Geometric stiffness per unit interface displacement (with Kw; NULL
     * in files before format 3): nb blocks n x n, block k at Kb + k n n is
     * T' K_sigma(u_k) T, u_k the static field of a unit displacement of
     * interface DOF k with the others held and the interior unloaded (its
     * constraint mode).  The stress of any load on the interface is a
     * combination of these: the dynamics forms the unit interface load
     * cases from them with its reference conditions and assembles them
     * from the joint loads (docs/theory.md section 5). */
    double *Kb;
    size_t ndof_full;        /* equations of the full model                   */

    /* provenance, owned by the body, never NULL ("" when not recorded) */
    char *source;            /* the model file                                 */
    char *options;           /* the reduction's command line                   */
    char *units;             /* e.g. "m kg s N"                                */
} red_body;

/* Allocates every array for the given sizes (zeroed); nrec may be 0. */
FX_NODISCARD fx_code red_body_alloc(red_body **out, int dim, size_t nb, size_t nm,
                                    size_t ninode, size_t nrec, fx_ctx *ctx);
void red_body_destroy(red_body **b);
/* Replaces the body's provenance strings by copies of any length (NULL: ""). */
FX_NODISCARD fx_code red_body_set_provenance(red_body *b, const char *source,
                                             const char *options, const char *units,
                                             fx_ctx *ctx);
/* Allocates b->Kw and b->Kb (zeroed). */
FX_NODISCARD fx_code red_body_alloc_geometric(red_body *b, fx_ctx *ctx);
/* Allocates the strain-recovery arrays of b for ngauge gauges (zeroed). */
FX_NODISCARD fx_code red_body_alloc_gauges(red_body *b, size_t ngauge, fx_ctx *ctx);

/* Eigenpairs of a reduced body using its nb interface coordinates and the
 * first nm_use (<= nm) modal ones, with the interface DOFs k where fixed[k]
 * != 0 removed (fixed may be NULL), by dense LAPACK: *nfree eigenvalues
 * ascending in *lambda and M-orthonormal vectors in *Q ((nb + nm_use) x
 * nfree, zero in fixed rows); both malloc'd. */
FX_NODISCARD fx_code red_body_modes(const red_body *b, size_t nm_use,
                                    const unsigned char *fixed, size_t *nfree,
                                    double **lambda, double **Q, fx_ctx *ctx);

/* ---- the reduced-body file (HDF5; schema in docs/body-file.md) --------
 * Written to a temporary name and renamed into place.  The reader checks
 * the format name, its version and every dataset's shape, and names what is
 * wrong (FX_EPARSE; FX_EUNSUP for another format version). */
FX_NODISCARD fx_code red_body_write(const red_body *b, const char *path, fx_ctx *ctx);
FX_NODISCARD fx_code red_body_read(const char *path, red_body **out, fx_ctx *ctx);
/* red_body_read and red_body_write check a body: dim 2 or 3, ndof_full >=
 * n, components in range, every value finite, mass and frequencies not
 * negative, K and M symmetric, M positive definite; errors name the path
 * and the first failing dataset and entry. */

/* ---- DOF selections ---------------------------------------------------
 * A selection is a comma-separated list of items, each a node set name of
 * the model or a node id, optionally followed by ':' and components: digits
 * 1..6 (":126") or names (":UX"), continued by the following single-digit
 * or named items (so "JOINT_A:1,2,6,JOINT_B" is UX UY RZ of JOINT_A's nodes
 * and every active DOF of JOINT_B's).  Without components an item selects
 * every active DOF of its nodes.  A selected DOF that is not an equation of
 * the system (unused, fixed, or dependent on a coupling) is an error naming
 * the node and component.  The equations of all nspec strings are returned
 * sorted and distinct (*eqs malloc'd; the caller frees).  `what` names the
 * selection in messages ("interface"). */
FX_NODISCARD fx_code red_select_dofs(const fe_system *sys, const char *const *spec,
                                     size_t nspec, const char *what, fx_idx **eqs,
                                     size_t *neq, fx_ctx *ctx);

/* The same over all active DOFs of the system (fe_system_nall numbering,
 * dependent DOFs included), for recovery; "all" selects every one. */
FX_NODISCARD fx_code red_select_all_dofs(const fe_system *sys, const char *const *spec,
                                         size_t nspec, const char *what, fx_idx **idx,
                                         size_t *nidx, fx_ctx *ctx);

/* A joint centre node for a bearing ring: a new node (id one above the
 * largest) at the centroid of node set `ring`, tied to it by an RBE2 (all
 * DOFs of the model's dimension; rbe3 = 0) or an RBE3 (rbe3 = 1), and a
 * node set `name` holding it, so "--interface NAME" selects it. */
FX_NODISCARD fx_code red_add_joint_node(fe_model *m, const char *name, const char *ring,
                                        int rbe3, long *node, fx_ctx *ctx);

/* ---- Craig-Bampton reduction -------------------------------------------- */
typedef struct red_opts {
    size_t nmodes;           /* fixed-interface modes; 0 (and fmax_hz 0): Guyan */
    double fmax_hz;          /* or every fixed-interface mode below this       */
    const fx_idx *rec;       /* recovery rows: all-DOF indices (NULL: none)    */
    size_t nrec;
    const long *gauge_elem;  /* strain gauges: element ids (NULL: none)        */
    const double *gauge_xi;  /* 3 natural coordinates per gauge                */
    size_t ngauge;
    const char *source;      /* provenance copied into the body (may be NULL)  */
    const char *options;
    const char *units;
    int certify;             /* Sturm count of the fixed-interface modes: 0
                                (default) when its factorization is cheap (at
                                most 3e9 flops: it costs about half of a
                                reduction at 1M DOFs), 1 always, -1 never     */
    const struct eig_engine *engine; /* factor K_ii, constraint and
                                fixed-interface modes by it (NULL: CHOLMOD) */
} red_opts;

typedef struct red_cb red_cb;

/* Reduces the system with the interface equations beq (nb of them, sorted,
 * distinct): factors K_ii once, constraint modes by blocked solves with the
 * factor, fixed-interface modes with the same factor, K_cb and M_cb by the
 * block formulas (T is never formed), the checks and inertia invariants.
 * An interface that leaves rigid-body motion of the interior free is refused
 * (FX_ENOTSPD, naming the node and component where K_ii is singular, or
 * FX_ESINGULAR when the constraint modes do not reproduce rigid motion). */
FX_NODISCARD fx_code red_cb_create(red_cb **out, const fe_system *sys, const fx_idx *beq,
                                   size_t nb, const red_opts *opts, fx_ctx *ctx);
/* The reduced body, owned by cb. */
const red_body *red_cb_body(const red_cb *cb);
/* Flops of the Cholesky factorization of K_ii (CHOLMOD's count), which rule
 * the default Sturm count (at most EIG_CERTIFY_AUTO_FLOPS); 0 without an
 * interior. */
double red_cb_factor_flops(const red_cb *cb);
/* Hands the body over to the caller (cb keeps its matrices for expansion). */
red_body *red_cb_take_body(red_cb *cb);
/* Expands ncol reduced vectors q (n = nb + nm rows, leading dimension ldq)
 * to the system's equations: u = T q (ndof rows, leading dimension ldu). */
FX_NODISCARD fx_code red_cb_expand(const red_cb *cb, const double *q, size_t ldq,
                                   size_t ncol, double *u, size_t ldu, fx_ctx *ctx);
void red_cb_destroy(red_cb **cb, fx_ctx *ctx);

/* ---- the full model against its reduction (flexcms compare) ----------
 * The lowest K modes of the full model (sparse eigensolver) and of the
 * reduced one (dense), with the same interface DOFs removed from both,
 * each full mode paired by shape with a reduced mode expanded to the full
 * mesh (u = T q): the pairs of highest MAC first, so that crossed or
 * missing modes do not compare different shapes; for repeated frequencies
 * (rigid-body modes included) the MAC is taken against the full modes of
 * the group.  The comparison is made at the reduction's mode count and at
 * each count of a sweep (the same reduction truncated: the nested bases of
 * Rayleigh-Ritz). */
#define RED_MAC_LOW 0.9          /* below: no reduced mode has this shape   */
enum { RED_UNPAIRED = -1 };
#define RED_ALL_MODES ((size_t)-1)

typedef struct red_compare_opts {
    size_t nmodes;           /* fixed-interface modes compared (<= nm), or
                                RED_ALL_MODES: all the body keeps            */
    size_t ncompare;         /* K: full modes compared (0: every reduced
                                coordinate, at most 20)                      */
    const size_t *sweep;     /* further mode counts (<= nm), nsweep of them */
    size_t nsweep;
    int fix_interface;       /* every interface DOF fixed in both models    */
    const fx_idx *fixeq;     /* and these equations (interface DOFs)        */
    size_t nfix;
} red_compare_opts;

typedef struct red_compare {
    size_t n, nb, nfixed, nm;  /* equations, interface DOFs, fixed, modes  */
    size_t K, nrigid;          /* modes compared, of them rigid-body ones   */
    size_t ncount;             /* 1 + nsweep                                */
    size_t *count;             /* ncount mode counts: nm, then the sweep's  */
    double *full_hz;           /* K                                         */
    /* K x ncount, column c for count[c] (NAN / RED_UNPAIRED where a full
     * mode has no reduced counterpart; rel_error NAN for rigid modes)      */
    double *reduced_hz, *rel_error, *mac;
    long *reduced_index;       /* 0-based reduced mode paired               */
    /* at count[0]: full modes paired with a reduced mode of another number
     * (the modes cross, or one is missing), and with a MAC below
     * RED_MAC_LOW (no reduced mode has the shape)                          */
    size_t nreordered, nmac_low;
} red_compare;

/* Compares the system sys with its reduction cb (interface beq, nb DOFs,
 * as given to red_cb_create). */
FX_NODISCARD fx_code red_compare_run(const red_cb *cb, const fe_system *sys,
                                     const fx_idx *beq, size_t nb,
                                     const red_compare_opts *opts, red_compare **out,
                                     fx_ctx *ctx);
void red_compare_destroy(red_compare **c);
/* With a sweep (ncount > 1): the |relative error| of each elastic mode
 * against the mode count, log scale, as an SVG plot (a mode without a
 * counterpart at a count has no point there). */
FX_NODISCARD fx_code red_compare_plot_svg(const red_compare *c, const char *path, fx_ctx *ctx);
/* The comparison as the table flexcms compare prints (model: its name):
 * mode, full Hz, reduced Hz, relative error, MAC and the reduced mode
 * paired (* another number, ! MAC below RED_MAC_LOW), the sweep's relative
 * errors by fixed-interface modes. */
void red_compare_print(const red_compare *c, const char *model, FILE *fp);

/* ---- frequency response (red_frf.c, docs/frf.md) ----------------------
 * Receptance H(w) = x / f (displacement per force), mobility i w H or
 * accelerance -w^2 H from a unit harmonic force at one DOF to nout output
 * DOFs, at nf frequencies, by modal superposition (a body: all modes of
 * its reduced model; a mesh: its lowest modes) or, for a mesh, by the
 * direct solve (K - w^2 M + i w C) x = f, the reference. */
typedef enum red_frf_kind {
    RED_FRF_RECEPTANCE, RED_FRF_MOBILITY, RED_FRF_ACCELERANCE
} red_frf_kind;
const char *red_frf_kind_name(red_frf_kind k);   /* "receptance", ... */
int red_frf_kind_parse(const char *name, red_frf_kind *k);   /* 0: not a kind's name */
/* nf frequencies from f1 to f2 Hz, evenly spaced or (logspace, f1 > 0)
 * log-spaced (malloc'ed; NULL with FX_ENOMEM). */
FX_NODISCARD double *red_frf_band(double f1, double f2, size_t nf, int logspace, fx_ctx *ctx);

/* A body's leading modes with |lambda| below this times its largest
 * |lambda| are rigid-body modes (a mesh's: as src/eig finds them): lambda
 * taken as 0 and no damping applied to them. */
#define RED_FRF_RIGID_TOL 1e-12

typedef struct red_frf_opts {
    red_frf_kind kind;
    double alpha, beta;      /* Rayleigh damping C = alpha M + beta K          */
    double zeta;             /* modal damping ratio of every elastic mode, added
                                to Rayleigh's (superposition only)            */
    size_t nmodes;           /* modes superposed (0: a body's all; a mesh's
                                below fmax_hz)                                */
    double fmax_hz;          /* mesh: every mode below (0: twice the highest
                                frequency asked for)                          */
    int residual;            /* add the residual flexibility of the modes left
                                out, K^-1 minus their static part (when K is
                                nonsingular; nothing when rigid motion is free) */
} red_frf_opts;

typedef struct red_frf {
    red_frf_kind kind;
    size_t nf, nout;
    double *f_hz;            /* nf                                              */
    double *re, *im;         /* nout x nf: output o at frequency k at [o + nout k] */
    size_t nmodes;           /* modes superposed (0: direct solve)              */
    size_t nmodes_available; /* of the model (DOFs for a mesh, the reduced
                                model's free coordinates for a body)          */
    size_t nrigid;           /* rigid-body modes among them                     */
    double mode_max_hz;      /* the highest mode superposed (NaN: none)         */
    int residual_added;
    double direct_residual;  /* direct solve: largest ||A x - f|| / (||A||_1
                                ||x|| + ||f||) over the frequencies (NaN: modal) */
    double cutoff_hz;        /* a body's highest fixed-interface mode (0: none;
                                NaN: not a body)                              */
    char *input, **output;   /* the names of the input and the nout outputs
                                ("21:UY", "pivot.angle"): set by the calls that
                                select them by name, else NULL              */
} red_frf;
void red_frf_destroy(red_frf **r);

/* The superposition itself: nmode eigenvalues lambda (M-orthonormal modes,
 * the first nrigid of them rigid-body modes), the modes' entries at the
 * input (phi_in, nmode) and at the outputs (phi_out, nout x nmode), an
 * optional static residual per output. */
FX_NODISCARD fx_code red_frf_modal(size_t nmode, size_t nrigid, const double *lambda,
                                   const double *phi_in, const double *phi_out, size_t nout,
                                   const double *resid, const red_frf_opts *o, size_t nf,
                                   const double *f_hz, red_frf **out, fx_ctx *ctx);

/* "12:UY" (or "12:2") into a node id and component; the error quotes spec. */
FX_NODISCARD fx_code red_parse_node_dof(const char *spec, long *node, int *comp, fx_ctx *ctx);
/* The row (n) of T giving DOF (node, comp) of a body from its reduced
 * coordinates: a unit row for an interface DOF, a recovery row otherwise;
 * an error names the node when the body has neither. */
FX_NODISCARD fx_code red_body_dof_row(const red_body *b, long node, int comp, double *row,
                                      fx_ctx *ctx);
/* A body's FRF from the force along row `in` (n) to the rows outs (n x
 * nout), with the interface DOFs k where fixed[k] != 0 clamped (NULL: a
 * free body), over the modes of its reduced model (dense). */
FX_NODISCARD fx_code red_frf_body(const red_body *b, const unsigned char *fixed,
                                  const double *in, const double *outs, size_t nout,
                                  const red_frf_opts *o, size_t nf, const double *f_hz,
                                  red_frf **out, fx_ctx *ctx);
/* A system's FRF from equation in to equations outs, by modal superposition
 * of its lowest modes (src/eig). */
FX_NODISCARD fx_code red_frf_system(const fe_system *sys, fx_idx in, const fx_idx *outs,
                                    size_t nout, const red_frf_opts *o, size_t nf,
                                    const double *f_hz, red_frf **out, fx_ctx *ctx);
/* The same by the direct complex solve at every frequency (UMFPACK; Rayleigh
 * damping only: a modal ratio has no damping matrix and is refused). */
FX_NODISCARD fx_code red_frf_direct(const fe_system *sys, fx_idx in, const fx_idx *outs,
                                    size_t nout, const red_frf_opts *o, size_t nf,
                                    const double *f_hz, red_frf **out, fx_ctx *ctx);
/* Adds a damping spec to o: "rayleigh=ALPHA,BETA" (C = alpha M + beta K),
 * "zeta=Z" (0 <= Z < 10, every elastic mode) or "none"; 0 when spec is
 * none of these (values >= 0, finite). */
int red_frf_parse_damping(const char *spec, red_frf_opts *o);
/* A reduced-body file's FRF (red_frf_at.c) from the DOF input to the DOFs
 * outputs (nout), each "NODE:DOF" of its interface or recovery rows, with
 * the interface DOFs that fix (nfix; "NODE": every one of the node, or
 * "NODE:DOF") names clamped; warns when the band reaches above 1/1.5 of
 * the body's highest fixed-interface mode (cutoff_hz) or the body has
 * none.  Errors name the file and the selection. */
FX_NODISCARD fx_code red_frf_body_at(const char *path, const char *input,
                                     const char *const *outputs, size_t nout,
                                     const char *const *fix, size_t nfix,
                                     const red_frf_opts *o, size_t nf, const double *f_hz,
                                     red_frf **out, fx_ctx *ctx);
/* A system's FRF between DOFs selected as red_select_dofs does (one DOF
 * each: "12:UY", "TIP:UY"), by superposition (red_frf_system; a warning
 * when the band reaches above the highest mode superposed) and, with
 * direct, also by the direct solve into *dout (red_frf_direct).  Timings
 * "superpose" and "direct". */
FX_NODISCARD fx_code red_frf_system_at(const fe_system *sys, const char *input,
                                       const char *const *outputs, size_t nout,
                                       const red_frf_opts *o, int direct, size_t nf,
                                       const double *f_hz, red_frf **out, red_frf **dout,
                                       fx_ctx *ctx);

/* An FRF's tables and plots (red_frf_out.c): r with its names, and d (may
 * be NULL) the direct solve of the same selection.  CSV: frequency, then
 * re, im, magnitude and phase (degrees) per output, then per direct
 * output ("direct NAME ..."), names RFC 4180-quoted. */
FX_NODISCARD fx_code red_frf_write_csv(const red_frf *r, const red_frf *d, const char *path,
                                       fx_ctx *ctx);
/* The Bode magnitude (log scale) or, with phase, phase plot (SVG). */
FX_NODISCARD fx_code red_frf_plot_svg(const red_frf *r, const red_frf *d, int phase,
                                      const char *path, fx_ctx *ctx);
/* The local maxima of |H| of output o over the band, largest first: at
 * most np frequency indices into at; returns their count. */
size_t red_frf_peaks(const red_frf *r, size_t o, size_t *at, size_t np);
/* The largest |H - Hd| / |Hd| over outputs and frequencies. */
double red_frf_max_rel_diff(const red_frf *r, const red_frf *d);
/* Per output "  NAME: peaks of |H| F Hz (|H|), ..." (the RED_FRF_NPEAK
 * largest), and with d the direct solve's residual and largest relative
 * difference. */
enum { RED_FRF_NPEAK = 8 };
void red_frf_print_peaks(const red_frf *r, const red_frf *d, FILE *fp);

/* A state-space model's x' = A x + B u, y = C x + D u (column-major: nx x
 * nx, nx x nu, ny x nx, ny x nu) response from input iu to the outputs iy
 * (nout): H = C (i w I - A)^-1 B + D by a complex LU at each frequency
 * (LAPACK zgesv), times i w (mobility) or -w^2 (accelerance). */
FX_NODISCARD fx_code red_frf_ss(size_t nx, size_t nu, size_t ny, const double *A,
                                const double *B, const double *C, const double *D, size_t iu,
                                const size_t *iy, size_t nout, red_frf_kind kind, size_t nf,
                                const double *f_hz, red_frf **out, fx_ctx *ctx);

#endif
