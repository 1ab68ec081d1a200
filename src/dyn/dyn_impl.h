/* src/dyn internals: the model's storage and the functions the files of
 * src/dyn give each other, in the order they are layered (a file uses only
 * the ones declared above its own section; docs/architecture.md draws it,
 * tests/dyn/dyn_layers.py checks it):
 *
 *   dyn_frame.c dyn_drive.c      frame kinematics (the leaf); expressions,
 *                                motion tables, drivers
 *   dyn_floquet.c                Floquet multipliers (a leaf, public only)
 *   dyn_body2.c dyn_rigid3.c dyn_flex3.c     one file per body kind
 *   dyn_point.c                  point kinematics over the body kinds
 *   dyn_joint2.c dyn_joint3.c    planar and spatial joints
 *   dyn_eq.c                     the equations: dispatcher over the above
 *   dyn_model.c                  building the model (the public dyn_add_*)
 *   dyn_integ.c dyn_urdf.c       the simulation; robots from URDF
 *   dyn_stress.c dyn_linear.c dyn_study.c    gauges' stress, linearisation,
 *                                study files
 *   dyn_ss.c dyn_shoot.c         state-space model; periodic steady state
 *   dyn_urdf_flex.c              flexible links of a URDF robot (a deck)
 *   dyn_urdf_make.c              a URDF link made flexible: meshed, tied, reduced
 *   dyn_run.c dyn_frf.c          running a study and its files; a study's
 *                                frequency response
 *   dyn_history.c                a run read back: history.csv, the gauges'
 *                                stress over the run
 * (docs/architecture.md gives each file's level; the sections below are in
 * this order, dyn_urdf.c's last) */
#ifndef DYN_IMPL_H
#define DYN_IMPL_H

#include "flexcms/dyn.h"
#include "flexcms/expr.h"

typedef enum { DYN__GROUND, DYN__RIGID, DYN__FLEX } dyn__body_kind;

/* A body's inertia data in its frame, over its elastic coordinates q_f
 * (nf of them), all from the reduced body after the reference conditions
 * (planar, dyn_body2.c):
 *   c(q)  = s + C q          first moment,            C  2 x nf
 *   Jt(q) = J0 + 2 g'q + q'Ss q  polar moment about the origin
 *   h(q)  = crz + Gt' q      theta-q_f coupling,      Gt = S_xy - S_yx
 *   Mf, Kf, Df               elastic mass, stiffness, damping (nf x nf) */
typedef struct dyn__body {
    char *name;              /* allocated: any length                           */
    dyn__body_kind kind;
    size_t off, nf;          /* coordinate offset, elastic coordinate count   */
    dyn_pose pose0;
    double m, s[3], J0;
    double Jo[9];            /* spatial rigid: inertia about the frame origin,
                                body axes                                      */
    double *C, *g, *Ss, *Gt, *crz, *Mf, *Kf, *Df;
    /* spatial flexible (dyn_flex3.c), over q_f: C3 (3 x nf) first moment,
     * Cr3 (3 x nf) rotation-elastic coupling, D3 (9 x nf, D_ab at
     * D3 + (a + 3 b) nf: entry j = int x_a phi_j^b dm), S3 (9 blocks
     * nf x nf, S_ab at S3 + (a + 3 b) nf nf: int phi_i^a phi_j^b dm) */
    double *C3, *Cr3, *D3, *S3;
    /* geometric stiffening per unit angular velocity product over q_f
     * (NULL: off): planar, Kw (nf x nf) for w_z^2; spatial, 6 blocks nf x nf
     * in the body file's order (w_x^2, w_y^2, w_z^2, w_x w_y, w_y w_z,
     * w_z w_x).  It enters as the kinetic energy -1/2 w' W(q) w, W_ab =
     * q' Kw_ab q: the foreshortening that the stress stiffens against. */
    double *Kw;
    /* geometric stiffening per unit interface load over q_f (NULL: off or
     * no data): rb->nb blocks nf x nf, block k the stiffness of a unit
     * force on interface DOF k in the body's axes, the body held by its
     * reference conditions (dyn_model.c): the foreshortening H of the
     * interface points (dyn__point), on which joints and forces work. */
    double *Kj;
    double *B;               /* n x nf: [u_b; eta] = B q_f                     */
    double *freq_hz;         /* nf, with rediag                                */
    double *q0;              /* initial elastic coordinates (NULL: zero)      */
    double alpha, beta;      /* applied Rayleigh (NAN for modal damping)       */
    double v0[3], w0[3];     /* initial frame velocity, angular velocity       */
    red_body *rb;
} dyn__body;

typedef struct dyn__point {
    char *name;              /* allocated: any length                           */
    size_t body;
    double x[3];             /* undeformed position in the body frame          */
    double *E;               /* dim x nf: elastic displacement = E q_f         */
    double *e;               /* planar nf: elastic rotation = e' q_f; spatial
                                3 x nf: small elastic rotation vector e q_f   */
    const double *H[3];      /* the foreshortening of an interface node along
                                the body's axes (x, y (, z)): displacement
                                E q_f - q_f' H q_f / 2, H a block of the body's
                                Kj (NULL: linear); docs/theory.md section 5  */
    long node;               /* interface node id (flexible), 0 otherwise      */
    int recovered;           /* at a recovery node: an output, never loaded    */
} dyn__point;

/* An expression (piecewise: include/flexcms/expr.h) and the derivatives
 * the integrator needs: by t once and twice, and for a joint's torque by
 * its coordinate q and rate qd. */
typedef enum { DYN__F, DYN__DT, DYN__DTT, DYN__DQ, DYN__DQD } dyn__which;
typedef struct dyn__expr {
    fx_expr *f;              /* NULL: no expression                          */
    char *text;
} dyn__expr;

/* A table of (t, y) interpolated by a cubic spline (continuous first and
 * second derivatives), extended linearly beyond its ends. */
typedef struct dyn__spline {
    size_t n;
    double *t, *y, *y2;      /* knots, values, second derivatives             */
} dyn__spline;

typedef struct dyn__joint {
    char *name;              /* allocated: any length                           */
    dyn_joint_type type;
    size_t pa, pb;
    double axis[3];          /* prismatic: unit axis in body a's frame          */
    double n1[3], n2[3];     /* spatial: normals completing axis (n1 x n2 =
                                axis) on body a                               */
    /* ub, mb, vb, phi0 are constants of the model: computed as the joint
     * is added from the bodies' reference poses (pose0), which nothing
     * changes after dyn_add_*; a simulation's state never touches them. */
    double ub[3], mb[3];     /* spatial: axis and n1 on body b, as posed       */
    double axis2[3];         /* universal: b's axis in b's frame (0: b's image
                                of n1 as posed)                               */
    double vb[3];            /* universal: b's axis used (b's frame)           */
    double phi0;             /* prismatic/fixed: initial relative angle         */
    double qoff;             /* spatial angle: the coordinate as posed         */
    size_t row, nrow;        /* constraint rows (without the driver), numbered
                                as the model is built                         */
    int motion;              /* prescribed motion: one more row (none with a
                                flexible joint: it is the motor side)         */
    size_t mrow;
    dyn__expr mexpr;
    dyn__spline *table;      /* prescribed motion from a table (else mexpr)    */
    int force;
    dyn__expr fexpr;
    int flex;                /* spring k, damper c between motor and link      */
    double kflex, cflex;
    double q0, qd0;          /* initial values imposed at assembly (NAN free)   */
} dyn__joint;

/* Whether the joint's prescribed motion is a constraint row. */
static inline int dyn__has_mrow(const dyn__joint *j) { return j->motion && !j->flex; }
/* Whether the joint's coordinate is an angle counted over turns (spatial). */
static inline int dyn__has_angle(const dyn__joint *j)
{
    return j->type == DYN_REVOLUTE || j->type == DYN_CYLINDRICAL;
}

typedef struct dyn__pforce {
    size_t point;
    dyn__expr fx, fy, fz;    /* fz: spatial only (f.f NULL: none)            */
} dyn__pforce;

typedef struct dyn__spring {
    char *name;              /* allocated: any length                           */
    size_t pa, pb;
    double k, c, L0;
} dyn__spring;

/* A torsional spring-damper between two joint coordinates through a gear
 * ratio: torque k (r q_a - q_b) + c (r qd_a - qd_b) on joint b, -r times
 * it on joint a. */
typedef struct dyn__coupling {
    char *name;              /* allocated: any length                           */
    size_t ja, jb;
    double ratio, k, c;
} dyn__coupling;

typedef struct dyn__gauge {
    char *name;              /* allocated: any length                           */
    size_t body;
    double *w;               /* nf: strain = w' q_f                             */
    double E;
} dyn__gauge;

struct dyn_model {
    int dim;
    dyn__body *bodies;   size_t nbodies, cap_bodies;
    dyn__point *points;  size_t npoints, cap_points;
    dyn__joint *joints;  size_t njoints, cap_joints;
    dyn__pforce *pforces; size_t npforces, cap_pforces;
    dyn__spring *springs; size_t nsprings, cap_springs;
    dyn__coupling *couplings; size_t ncouplings, cap_couplings;
    dyn__gauge *gauges;  size_t ngauges, cap_gauges;
    double gravity[3];
};

/* What the equations take from a simulation besides (q, v, t): each joint's
 * last accepted coordinate (njoints: spatial angles are counted over whole
 * turns from it) and each spring's free length (nsprings: a negative L0 in
 * the model is the length as assembled).  The model itself is never
 * written by a simulation. */
typedef struct dyn__aux {
    const double *qprev;
    const double *L0;
} dyn__aux;

/* Point kinematics at (q, v): position r, Jacobian columns over the body's
 * block (dim x (nframe + nf), column-major, NULL for ground), acceleration
 * bias zeta = d2r/dt2 - J qdd, velocity.  Orientation: planar, the angle
 * phi and its Jacobian row Jphi (nframe + nf); spatial, the rotation A
 * (column-major), the global angular velocity w and its Jacobian Jphi
 * (3 x (nframe + nf)); for Euler parameters dw/dt = Jphi qdd exactly.
 * `rigid` evaluates the undeformed point (KED joints). */
typedef struct dyn__pk {
    double r[3], rd[3], zeta[3], phi, phid;
    double A[9], w[3];
    double wb[3];            /* spatial: dw/dt - Jphi qdd (0 on rigid bodies;
                                a flexible node's elastic rotation rate
                                turning with the frame)                      */
    double *J, *Jphi;        /* caller's storage, 3 nbmax each                 */
} dyn__pk;

/* Frame coordinates per body: planar x, y, theta; spatial R (3) and the
 * Euler parameters (4). */
static inline size_t dyn__nframe(const dyn_model *m) { return m->dim == 3 ? 7 : 3; }

/* Small 3-vector algebra (A column-major 3 x 3). */
static inline void dyn__cross(const double a[3], const double b[3], double c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}
static inline double dyn__dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
static inline void dyn__mat3v(const double A[9], const double x[3], double y[3])
{
    for (int i = 0; i < 3; i++) y[i] = A[i] * x[0] + A[i + 3] * x[1] + A[i + 6] * x[2];
}
static inline void dyn__mat3tv(const double A[9], const double x[3], double y[3])
{
    for (int i = 0; i < 3; i++)
        y[i] = A[3 * i] * x[0] + A[3 * i + 1] * x[1] + A[3 * i + 2] * x[2];
}
/* ---- frame kinematics (dyn_frame.c) ----------------------------------- */
/* Euler parameters p: rotation A (column-major), and G, L (3 x 4,
 * column-major) with global w = 2 G p', body w = 2 L p', A = G L'. */
void dyn__ep_rot(const double p[4], double A[9]);
/* c = a b, the Euler parameters of the rotation A(a) A(b) (c may be a or b). */
void dyn__ep_mul(const double a[4], const double b[4], double c[4]);
void dyn__ep_G(const double p[4], double G[12]);
void dyn__ep_L(const double p[4], double L[12]);
/* The frame block of a spatial body's mass matrix over (R, p) into Mb
 * (leading ld): m I, -2 A c~ L and its transpose, 4 L' J L, for the first
 * moment c and the inertia J about the frame origin (body axes). */
void dyn__frame_mass3(double mass, const double c[3], const double J[9], const double A[9],
                      const double L[12], double *Mb, size_t ld);
/* Spatial frame coordinates of a body as posed: R, then the normalised
 * Euler parameters (all zero: identity) into q[0..6]. */
void dyn__pose_coords(const dyn__body *b, double q[7]);
/* Coordinates, and the largest elastic coordinate count of a body. */
size_t dyn__nq(const dyn_model *m);
size_t dyn__nfmax(const dyn_model *m);
/* Point-kinematics workspace (two points) in doubles, and its split into
 * the two points' J and Jphi (3 nbmax each). */
size_t dyn__pk_ws(const dyn_model *m);
void dyn__pk_init(const dyn_model *m, double *ws, dyn__pk *ka, dyn__pk *kb);
/* Adds s * (a row over a body's block, stride `stride`) into a global row
 * (stride rstride); nothing for the ground. */
void dyn__add_block(const dyn_model *m, size_t body, const double *blk, size_t stride,
                    double s, double *row, size_t rstride);
/* out (nf x nf) = B' A B for A (n x n); tmp n x nf. */
void dyn__congruence(size_t n, size_t nf, const double *A, const double *B, double *tmp,
                     double *out);

/* ---- planar bodies, rigid and flexible (dyn_body2.c) ------------------ */
/* Inertia invariants C, g, crz, Ss, Gt over q_f (after B, Mf are known). */
FX_NODISCARD fx_code dyn__body2_setup(dyn__body *b, fx_ctx *ctx);
void dyn__body2_point_kin(const dyn__point *p, const dyn__body *b, const double *q,
                          const double *v, int rigid, dyn__pk *k);
/* Mass block (3 + nf square at Mb, leading ld; NULL: not wanted), force
 * vector Qb and the elastic tangents into Kt, Ct (leading ldk, at the
 * body's block; NULL: not wanted) at the body's q, v; ws holds 2 nf. */
void dyn__body2_eq(const dyn__body *b, const double *q, const double *v, const double g[3],
                   double *Mb, size_t ld, double *Qb, double *Kt, double *Ct, size_t ldk,
                   double *ws);
/* Adds the body's kinetic, strain and gravity energy into e. */
void dyn__body2_energy(const dyn__body *b, const double *q, const double *v,
                       const double g[3], dyn_energy *e);
/* Linear momentum (P[2] = 0) and angular momentum about the origin (H[2]
 * only) of the body at (q, v). */
void dyn__body2_momentum(const dyn__body *b, const double *q, const double *v, double P[3],
                         double H[3]);

/* ---- spatial rigid bodies (dyn_rigid3.c) ------------------------------ */
void dyn__rigid3_point_kin(const dyn__point *p, const dyn__body *b, const double *q,
                           const double *v, dyn__pk *k);
/* Mass block (7 square at Mb, leading ld; NULL: not wanted) and forces. */
void dyn__rigid3_eq(const dyn__body *b, const double *q, const double *v, const double g[3],
                    double *Mb, size_t ld, double *Qb);
void dyn__rigid3_energy(const dyn__body *b, const double *q, const double *v,
                        const double g[3], dyn_energy *e);
/* Linear momentum and angular momentum about the global origin. */
void dyn__rigid3_momentum(const dyn__body *b, const double *q, const double *v, double P[3],
                          double H[3]);

/* ---- spatial flexible bodies (dyn_flex3.c, docs/dyn-spatial.md) ------
 * Setup of the inertia data over q_f (after b->B, Mf, Kf are known). */
FX_NODISCARD fx_code dyn__flex3_setup(dyn__body *b, fx_ctx *ctx);
/* Mass block (7 + nf square at Mb, leading ld), the force vector Qb
 * (gravity g, quadratic velocity, elastic and damping forces) and the
 * elastic tangents -dQ_f/dq_f, -dQ_f/dv_f into Kt, Ct (leading ldk, at the
 * body's elastic block; NULL: not wanted); ws holds 18 nf doubles. */
void dyn__flex3_eq(const dyn__body *b, const double *q, const double *v, const double g[3],
                   double *Mb, size_t ld, double *Qb, double *Kt, double *Ct, size_t ldk,
                   double *ws);
/* Kinematics of a point at an interface node (E, e of the point). */
void dyn__flex3_point_kin(const dyn__point *p, const dyn__body *b, const double *q,
                          const double *v, int rigid, dyn__pk *k);
/* Kinetic, strain and gravity potential energy of the body at (q, v); ws
 * holds 12 nf doubles. */
void dyn__flex3_energy(const dyn__body *b, const double *q, const double *v,
                       const double g[3], double *ws, double *kin, double *strain,
                       double *grav);
/* Linear momentum and angular momentum about the global origin; ws as for
 * the energy. */
void dyn__flex3_momentum(const dyn__body *b, const double *q, const double *v, double *ws,
                         double P[3], double H[3]);

/* ---- point kinematics over the body kinds (dyn_point.c) --------------- */
void dyn__point_kin(const dyn_model *m, size_t p, const double *q, const double *v,
                    int rigid, dyn__pk *k);
/* The joint's rows r_a - r_b = 0 (dim of them from j->row) on the point
 * kinematics ka, kb. */
void dyn__point_rows(const dyn_model *m, const dyn__joint *j, const dyn__pk *ka,
                     const dyn__pk *kb, double *Phi, double *Phiq, size_t ld, double *Phit,
                     double *gacc);

/* ---- expressions, motion tables, drivers (dyn_drive.c) ---------------- */
FX_NODISCARD fx_code dyn__expr_parse(dyn__expr *e, const char *text, int of_joint,
                                     const char *joint_name, const char *where,
                                     fx_ctx *ctx);
void dyn__expr_free(dyn__expr *e);
double dyn__expr_eval(const dyn__expr *e, dyn__which which, double t, double q, double qd);
/* The cubic spline through (t, q), n >= 2 rows checked by the caller; v0,
 * v1 the end slopes (NAN: natural). */
FX_NODISCARD fx_code dyn__spline_create(dyn__spline **out, size_t n, const double *t,
                                        const double *q, double v0, double v1, fx_ctx *ctx);
void dyn__spline_free(dyn__spline **sp);
/* The prescribed (motor) coordinate f and its first two derivatives. */
void dyn__motion_eval(const dyn__joint *j, double t, double f[3]);
/* The generalized force the joint's drivers apply on its coordinate at
 * (t, s, rate), with its derivatives over s and rate (NULL: not wanted):
 * the torque driver plus, for a flexible joint, k (f - s) + c (f' - rate). */
double dyn__joint_drive(const dyn__joint *j, double t, double s, double rate, double *ds,
                        double *drate);

/* ---- planar joints (dyn_joint2.c) ------------------------------------- */
/* The joint's rows from j->row (not the motion's). */
void dyn__joint2_rows(const dyn_model *m, const dyn__joint *j, const dyn__pk *ka,
                      const dyn__pk *kb, double *Phi, double *Phiq, size_t ld, double *Phit,
                      double *gacc);
/* The joint coordinate (angle or travel), its gradient over q into G (nq,
 * zeroed; NULL: not wanted), its rate and its acceleration bias. */
double dyn__joint2_coord(const dyn_model *m, const dyn__joint *j, const dyn__pk *ka,
                         const dyn__pk *kb, size_t nq, double *G, double *rate, double *bias);
/* Force on body b (x, y) and moment (z) from the multipliers lam. */
void dyn__joint2_reaction(const dyn_model *m, const dyn__joint *j, const double *q,
                          const double *lam, double f[3]);

/* ---- spatial joints (dyn_joint3.c) ------------------------------------ */
/* Checks the type and axis and fills the joint's frame (axis, n1, n2) and
 * row count; name for the messages. */
FX_NODISCARD fx_code dyn__joint3_init(dyn__joint *j, const char *name, dyn_joint_type type,
                                      const double axis[3], fx_ctx *ctx);
/* b's images of a's vectors as posed (ub, mb, vb), from the bodies' poses:
 * when the joint is added and when its second axis is set. */
void dyn__joint3_pose(const dyn_model *m, dyn__joint *j);
/* The joint's rows from j->row (not the motion's). */
void dyn__joint3_rows(const dyn_model *m, const dyn__joint *j, const dyn__pk *ka,
                      const dyn__pk *kb, double *Phi, double *Phiq, size_t ld, double *Phit,
                      double *gacc);
/* The joint coordinate (angle counted over whole turns from qprev, the
 * last accepted one, or travel), its gradient over q into G (nq, zeroed;
 * NULL: not wanted), its rate and its acceleration bias (the part of its
 * second derivative not in G qdd). */
double dyn__joint3_coord(const dyn_model *m, const dyn__joint *j, double qprev,
                         const dyn__pk *ka, const dyn__pk *kb, size_t nq, double *G,
                         double *rate, double *bias);
/* Force on body b and moment on b about its point, global, from the
 * multipliers lam (all rows). */
void dyn__joint3_reaction(const dyn_model *m, const dyn__joint *j, const double *q,
                          const double *lam, double f[3], double mom[3], double *ws);

/* ---- the equations (dyn_eq.c) ----------------------------------------- */
/* Mass matrix (nq x nq, leading dim ld) and the force vector Q(q, v, t)
 * with its tangents -dQ/dq (Kt) and -dQ/dv (Ct) (NULL: not wanted). */
void dyn__assemble(const dyn_model *m, const dyn__aux *x, size_t nq, const double *q, const double *v,
                   double t, double *M, size_t ld, double *Q, double *Kt, double *Ct,
                   double *ws);
/* Constraints Phi (nc), Jacobian Phiq (nc x nq, ld), Phi_t (nc) and the
 * acceleration right-hand side g = -(bias + Phi_tt) with Phiq qdd = g. */
size_t dyn__nc(const dyn_model *m);
void dyn__constraints(const dyn_model *m, const dyn__aux *x, size_t nq, const double *q, const double *v,
                      double t, int ked, double *Phi, double *Phiq, size_t ld,
                      double *Phit, double *gacc, double *ws);
double dyn__joint_coord(const dyn_model *m, const dyn__aux *x, size_t j, const double *q,
                        const double *v, double *rate, double *ws);
/* The distance between two points at q. */
double dyn__point_distance(const dyn_model *m, size_t pa, size_t pb, const double *q);
/* The energies at (q, v). */
void dyn__energy(const dyn_model *m, const dyn__aux *x, const double *q, const double *v,
                 double *ws, dyn_energy *e);
/* The mechanism's linear momentum and angular momentum about the global
 * origin at (q, v) (planar: P[2] = H[0] = H[1] = 0). */
void dyn__momentum(const dyn_model *m, const double *q, const double *v, double *ws,
                   double P[3], double H[3]);
/* The workspace (doubles) the functions of this section take. */
size_t dyn__eq_ws(const dyn_model *m);
/* Which joint or body a constraint row / coordinate belongs to, for
 * messages: allocated text (free it; NULL out of memory). */
char *dyn__describe_row(const dyn_model *m, size_t row);
char *dyn__describe_coord(const dyn_model *m, size_t i);

/* ---- the model (dyn_model.c) ------------------------------------------ */
/* Recovery row of (node, comp) over the body's elastic coordinates (nf),
 * Trec row times B; 0 when the body has no such row. */
int dyn__recovery_row(const dyn__body *b, long node, int comp, double *row);
/* The value of the body file's recovery row r (an index into rnode,
 * rcomp) at the elastic coordinates qf: that row times qf. */
double dyn__recovered(const dyn__body *b, size_t r, const double *qf);

/* ---- the simulation (dyn_integ.c) ------------------------------------- */
/* The model a simulation integrates and what its equations take from the
 * simulation (for dyn_linear.c). */
const dyn_model *dyn__sim_model(const dyn_sim *s);
const dyn__aux *dyn__sim_aux(const dyn_sim *s);

/* ---- robots from URDF (dyn_urdf.c) ------------------------------------ */
/* A link or joint by name: 1 and its index, 0 when there is none. */
int dyn__urdf_link_find(const dyn_urdf *u, const char *name, size_t *link);
int dyn__urdf_joint_find(const dyn_urdf *u, const char *name, size_t *joint);
/* The URDF file's path, for messages. */
const char *dyn__urdf_path(const dyn_urdf *u);
/* The mass of link top and the links fixed below it (part of its body),
 * in its body's frame. */
void dyn__urdf_fixed_mass(const dyn_urdf *u, size_t top, dyn_rigid *r);
/* The global frame of a link at the joint coordinates q (njoints; NULL:
 * zero), the rigid robot's forward kinematics (deviation channels). */
void dyn__urdf_link_frame(const dyn_urdf *u, const double *q, size_t link, dyn_urdf_frame *f);

#endif
