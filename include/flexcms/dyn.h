/* src/dyn: flexible multibody dynamics in the floating frame of reference.
 *
 * A dyn_model holds bodies (ground, rigid, flexible from a red_body),
 * points on them, joints, drivers, gravity, point forces and springs.  A
 * dyn_sim integrates it with index-3 generalized-alpha (Arnold & Bruels
 * 2007) and answers output queries (angles, positions, reactions, strains,
 * energies).
 *
 * Layout shared by the planar and the spatial case: every moving body owns
 * a block of generalized coordinates, its frame coordinates first (planar:
 * x, y, theta) then its elastic coordinates q_f.  Joints and forces act on
 * points, and a point's position, orientation, Jacobian and acceleration
 * bias are the only kinematics they see (src/dyn/dyn_point.c), so a spatial
 * kinematics (frame orientation by Euler parameters) slots in behind the
 * same joints, drivers, integrator and outputs.  dim = 3 takes rigid and
 * flexible bodies (frame orientation by Euler parameters, the elastic
 * coordinates after the 7 frame coordinates, full inertia coupling from
 * the reduced body: docs/dyn-spatial.md) with revolute, prismatic,
 * cylindrical, universal, spherical and fixed joints (also at any
 * interface node of a flexible body), joint torques, prescribed motions
 * (expressions or spline tables) and flexible joints.
 *
 * Units are the user's, consistent (SI recommended).  Angles in radians. */
#ifndef FLEXCMS_DYN_H
#define FLEXCMS_DYN_H

#include <stddef.h>

#include "flexcms/reduce.h"

typedef struct dyn_model dyn_model;
typedef struct dyn_sim dyn_sim;

/* ---- model ------------------------------------------------------------ */
FX_NODISCARD fx_code dyn_model_create(dyn_model **out, int dim, fx_ctx *ctx);
void dyn_model_destroy(dyn_model **m);

/* Body 0 is the ground ("ground"); names are unique among bodies. */
typedef struct dyn_pose {
    double pos[3];           /* frame origin in the global frame               */
    double angle;            /* planar frame rotation about z                  */
    double quat[4];          /* spatial: Euler parameters e0, e1, e2, e3 of the
                                frame (normalised; all zero: identity)        */
} dyn_pose;

typedef struct dyn_rigid {
    double mass;
    double com[3];           /* centre of mass in the body frame               */
    double inertia;          /* planar: about z through the centre of mass     */
    double inertia3[6];      /* spatial: Ixx, Iyy, Izz, Ixy, Iyz, Izx about the
                                centre of mass, body axes (products of inertia
                                as tensor entries, Ixy = -int x y dm)         */
} dyn_rigid;

typedef enum dyn_refcond {
    DYN_REF_PINNED,          /* UX, UY at node A and the displacement at B
                                normal to AB: the frame follows the chord AB.
                                Spatial: UX, UY, UZ at A, the two components
                                at B normal to AB, and the component at C
                                normal to the plane ABC (node_c), or without
                                node_c the rotation of A about AB            */
    DYN_REF_CLAMPED          /* all DOFs of node A (spatial: its 6 DOFs)       */
} dyn_refcond;

typedef enum dyn_damping_kind {
    DYN_DAMP_NONE,
    DYN_DAMP_RAYLEIGH,       /* alpha, beta                                    */
    DYN_DAMP_TWO_RATIOS,     /* zeta[0] at freq_hz[0], zeta[1] at freq_hz[1]   */
    DYN_DAMP_MODAL           /* zeta[i] for elastic mode i (last one repeats)  */
} dyn_damping_kind;

/* Geometric stiffening from the body's angular velocity (the body file's
 * geometric/Kw) and from the loads on its interface nodes, joint reactions
 * and point forces (geometric/Kb, format 3), docs/theory.md section 5. */
typedef enum dyn_stiffening {
    DYN_STIFF_AUTO,          /* on when the body has the data (each part)      */
    DYN_STIFF_ON,            /* on; a body without Kw is an error, without Kb
                                a warning                                      */
    DYN_STIFF_OFF            /* the linear body                                */
} dyn_stiffening;

typedef struct dyn_flex_opts {
    dyn_refcond ref;
    long node_a, node_b;     /* interface node ids (node_b unused if clamped) */
    int rediag;              /* replace q_f by modal coordinates               */
    size_t nmodes;           /* with rediag: keep the lowest nmodes (0: all)   */
    dyn_damping_kind damping;
    double alpha, beta;
    double zeta[16];
    double freq_hz[2];
    size_t nzeta;
    long node_c;             /* spatial pinned frame: third node (0: none)     */
    dyn_stiffening stiffening;
} dyn_flex_opts;

FX_NODISCARD fx_code dyn_add_rigid(dyn_model *m, const char *name, const dyn_rigid *r,
                                   const dyn_pose *pose, size_t *id, fx_ctx *ctx);
/* The model takes ownership of *body (set to NULL), also on failure. */
FX_NODISCARD fx_code dyn_add_flexible(dyn_model *m, const char *name, red_body **body,
                                      const dyn_flex_opts *o, const dyn_pose *pose,
                                      size_t *id, fx_ctx *ctx);
size_t dyn_model_nbodies(const dyn_model *m);
const char *dyn_body_name(const dyn_model *m, size_t body);
int dyn_body_find(const dyn_model *m, const char *name, size_t *body);
/* A flexible body's elastic coordinate count and, with rediag, the
 * frequency of elastic coordinate i in Hz (0 otherwise). */
size_t dyn_body_nelastic(const dyn_model *m, size_t body);
double dyn_body_freq_hz(const dyn_model *m, size_t body, size_t i);
/* Initial elastic coordinates (nf values) of a flexible body. */
FX_NODISCARD fx_code dyn_body_initial_elastic(dyn_model *m, size_t body, const double *q0,
                                              fx_ctx *ctx);
/* A flexible body's elastic stiffness Kf (nf x nf) and the basis B
 * (n x nf, [u_b; eta] = B q_f) of its elastic coordinates. */
const double *dyn_body_elastic_stiffness(const dyn_model *m, size_t body);
const double *dyn_body_basis(const dyn_model *m, size_t body);
/* The damping actually applied (after conversion of ratios). */
void dyn_body_rayleigh(const dyn_model *m, size_t body, double *alpha, double *beta);

/* Points: on a rigid body (or ground) at body-frame coordinates; on a
 * flexible body at an interface node (it moves with the node). */
FX_NODISCARD fx_code dyn_add_point(dyn_model *m, size_t body, const char *name,
                                   const double xyz[3], size_t *id, fx_ctx *ctx);
FX_NODISCARD fx_code dyn_add_node_point(dyn_model *m, size_t body, const char *name,
                                        long node, size_t *id, fx_ctx *ctx);
/* A point at xyz (body frame) of any body: on a flexible one (spatial)
 * carried rigidly by the body's nearest interface or recovery node that has
 * rotations, u = u_n + theta_n x (xyz - x_n) (small rotations; at a
 * recovery node an output only). */
FX_NODISCARD fx_code dyn_add_carried_point(dyn_model *m, size_t body, const char *name,
                                           const double xyz[3], size_t *id, fx_ctx *ctx);
int dyn_point_find(const dyn_model *m, const char *name, size_t *point);

typedef enum dyn_joint_type {
    DYN_REVOLUTE, DYN_PRISMATIC, DYN_FIXED, DYN_SPHERICAL,
    DYN_UNIVERSAL,           /* spatial: a's axis stays normal to b's axis     */
    DYN_CYLINDRICAL          /* spatial: turns about and slides along the axis;
                                its coordinate is the angle                   */
} dyn_joint_type;

/* A joint ties point pa (on body a) to point pb (on body b).  The joint
 * coordinate is the angle of b relative to a (revolute) or the travel of
 * pb from pa along axis (prismatic; axis in body a's frame).  Spatial
 * (docs/dyn-spatial.md): a revolute or cylindrical joint turns about axis
 * (body a's frame, required; its image on b is taken from the initial
 * poses), its angle is zero as posed (see dyn_joint_posed) and counted
 * over whole turns; a prismatic joint slides along axis, keeping the
 * orientation as posed; a spherical joint holds the points together; a
 * universal joint also keeps a's axis normal to b's second axis
 * (dyn_joint_axis2; default: b's image of a direction normal to axis, as
 * posed). */
FX_NODISCARD fx_code dyn_add_joint(dyn_model *m, dyn_joint_type type, const char *name,
                                   size_t pa, size_t pb, const double axis[3],
                                   size_t *id, fx_ctx *ctx);
int dyn_joint_find(const dyn_model *m, const char *name, size_t *joint);
/* Universal joint: b's axis, in body b's frame. */
FX_NODISCARD fx_code dyn_joint_axis2(dyn_model *m, size_t joint, const double axis_b[3],
                                     fx_ctx *ctx);
/* Spatial revolute/cylindrical: the joint angle of the posed configuration
 * (default 0), e.g. a DH theta0. */
FX_NODISCARD fx_code dyn_joint_posed(dyn_model *m, size_t joint, double q_posed,
                                     fx_ctx *ctx);
const char *dyn_joint_name(const dyn_model *m, size_t joint);

/* Drivers.  Expressions are libmatheval syntax.  Prescribed motion is a
 * function of t (its derivatives are taken symbolically).  A torque (or
 * force, prismatic) may use t, q (joint coordinate), qd (its rate) and the
 * joint's own name as q.  `where` names the input (file:line) for errors. */
FX_NODISCARD fx_code dyn_drive_motion(dyn_model *m, size_t joint, const char *expr_t,
                                      const char *where, fx_ctx *ctx);
FX_NODISCARD fx_code dyn_drive_force(dyn_model *m, size_t joint, const char *expr,
                                     const char *where, fx_ctx *ctx);
/* Prescribed motion from a table of n >= 2 times (increasing) and joint
 * coordinates, interpolated by a cubic spline (continuous velocity and
 * acceleration) with end slopes v0, v1 (NAN: natural ends, zero second
 * derivative), extended by straight lines (the end slopes) beyond the
 * table. */
FX_NODISCARD fx_code dyn_drive_table(dyn_model *m, size_t joint, size_t n, const double *t,
                                     const double *q, double v0, double v1, const char *where,
                                     fx_ctx *ctx);
/* Joint flexibility: the joint's prescribed motion (set first) becomes the
 * motor side of a torsional spring k and damper c in series with the
 * joint; the link side is free and feels k (f(t) - q) + c (f'(t) - qd). */
FX_NODISCARD fx_code dyn_joint_flexibility(dyn_model *m, size_t joint, double k, double c,
                                           fx_ctx *ctx);
/* Initial joint coordinate and/or rate imposed when assembling (NAN: free). */
FX_NODISCARD fx_code dyn_joint_initial(dyn_model *m, size_t joint, double q0, double qd0,
                                       fx_ctx *ctx);

/* Initial velocity of a body's frame origin and its angular velocity
 * (global; planar: w[2] only).  Assembly takes the consistent velocity
 * nearest to the given ones (minimum-norm correction). */
FX_NODISCARD fx_code dyn_body_initial_velocity(dyn_model *m, size_t body, const double v[3],
                                               const double w[3], fx_ctx *ctx);

/* A point mass (payload) added to the rigid body of a point, at the point. */
FX_NODISCARD fx_code dyn_add_point_mass(dyn_model *m, size_t point, double mass, fx_ctx *ctx);

void dyn_set_gravity(dyn_model *m, const double g[3]);
/* A force at a point, components in the global frame, expressions of t
 * (fz: spatial only; NULL: none). */
FX_NODISCARD fx_code dyn_add_point_force3(dyn_model *m, size_t point, const char *fx,
                                          const char *fy, const char *fz, const char *where,
                                          fx_ctx *ctx);
/* A spring-damper between two points: f = k (L - L0) + c dL/dt along the
 * line; L0 < 0 takes the assembled initial length. */
FX_NODISCARD fx_code dyn_add_spring(dyn_model *m, const char *name, size_t pa, size_t pb,
                                    double k, double c, double L0, fx_ctx *ctx);

/* A torsional spring-damper between the coordinates of joints ja (the
 * motor side) and jb (the link side) through a gear ratio r: torque
 * k (r q_a - q_b) + c (r qd_a - qd_b) on jb and -r times it on ja (a motor
 * rotor with its own inertia behind a flexible gearbox).  Both joints need
 * a coordinate (revolute, prismatic, cylindrical). */
FX_NODISCARD fx_code dyn_add_joint_coupling(dyn_model *m, const char *name, size_t ja,
                                            size_t jb, double ratio, double k, double c,
                                            fx_ctx *ctx);

/* Strain gauge on a flexible body modelled with beams (planar or
 * spatial): between recovered nodes n1 and n2 (body coordinates x1, x2 of
 * the undeformed element), at xi in [0, 1] from n1, on the fibre at offset
 * `off` from the beam axis (body coordinates; its axial part is ignored;
 * planar: z ignored).  strain = du/ds - y d2v/ds2 (Euler-Bernoulli, Hermite
 * interpolation in the element frame: v the recovered displacement towards
 * the fibre, y = |off|, its slope the rotation about e1 x off).  Needs
 * recovery rows for UX, UY, RZ of both nodes (spatial: all six).  E
 * converts to stress. */
FX_NODISCARD fx_code dyn_add_gauge(dyn_model *m, size_t body, const char *name, long n1,
                                   const double x1[3], long n2, const double x2[3],
                                   double xi, const double off[3], double E, size_t *id,
                                   fx_ctx *ctx);
int dyn_gauge_find(const dyn_model *m, const char *name, size_t *gauge);

/* ---- simulation ------------------------------------------------------- */
typedef enum dyn_mode {
    DYN_COUPLED,             /* full floating-frame dynamics                   */
    DYN_KED                  /* kineto-elastodynamic: joints act on the
                                undeformed points, so a kinematically driven
                                mechanism's frames follow the rigid motion and
                                only the elastic response is computed        */
} dyn_mode;

typedef struct dyn_opts {
    double h;                /* (initial) step                                 */
    int adaptive;            /* error-controlled step                          */
    double rtol, atol;       /* local error tolerances (adaptive)              */
    double hmin, hmax;       /* adaptive step limits (0: h/1e6, 10 h)          */
    double rho_inf;          /* spectral radius at infinity, 0..1              */
    int max_newton;          /* Newton iterations per step (0: 25)             */
    double newton_tol;       /* on the scaled Newton increment (0: 1e-10)      */
    dyn_mode mode;
    int project;             /* project velocities on Phiq v + Phi_t = 0: 0 no,
                                1 in the metric of the Newton matrix (cheap:
                                back-substitutions), 2 in the mass metric
                                (default: one more factorization per step,
                                the smallest change of kinetic energy)      */
    int conserve;            /* free spatial mechanisms (no gravity, ground
                                joints, drivers or point forces): after each
                                step project the velocities, in the mass
                                metric, on the initial linear and angular
                                momentum (1), and scale the part of the
                                velocity M-orthogonal to the momentum
                                directions to the initial energy (2: also
                                needs no damping)                             */
} dyn_opts;

void dyn_opts_default(dyn_opts *o);

/* Assembles the mechanism (consistent initial positions, velocities and
 * accelerations).  The simulation reads the model and never writes it
 * (several may share one); the model must outlive it and not change while
 * it exists. */
FX_NODISCARD fx_code dyn_sim_create(dyn_sim **out, const dyn_model *m, const dyn_opts *o,
                                    fx_ctx *ctx);
void dyn_sim_destroy(dyn_sim **s);

/* Before the first step: assembles again from the positions q (nq), e.g.
 * the static equilibrium of dyn_linearize; velocities and accelerations
 * are recomputed as at creation.  On failure destroy the simulation. */
FX_NODISCARD fx_code dyn_sim_restart(dyn_sim *s, const double *q, fx_ctx *ctx);
/* The same with velocities: the consistent ones nearest to v (nq; NULL:
 * the bodies' initial velocities), e.g. a periodic orbit's elastic rates. */
FX_NODISCARD fx_code dyn_sim_restart_state(dyn_sim *s, const double *q, const double *v,
                                           fx_ctx *ctx);

/* Advances one step (fixed) or one accepted step (adaptive), not past
 * t_stop: a step that would pass it, or end less than 1e-6 of a step
 * short of it, lands on it.  On failure the state is
 * unchanged and the message names the time, the residual and the joint or
 * body that did not converge. */
FX_NODISCARD fx_code dyn_sim_step(dyn_sim *s, double t_stop, fx_ctx *ctx);
double dyn_sim_time(const dyn_sim *s);
size_t dyn_sim_nq(const dyn_sim *s);
const double *dyn_sim_q(const dyn_sim *s);
const double *dyn_sim_qd(const dyn_sim *s);
/* The accelerations of the accepted state, solved from the equations at
 * (q, v, t) (as the outputs' multipliers are; nq values). */
const double *dyn_sim_qdd(const dyn_sim *s);
/* Offset of a body's coordinates in q (frame first, then elastic). */
size_t dyn_body_offset(const dyn_model *m, size_t body);

typedef struct dyn_stats {
    size_t steps, rejected, newton_iters, factorizations;
} dyn_stats;
void dyn_sim_stats(const dyn_sim *s, dyn_stats *st);

/* ---- outputs ---------------------------------------------------------- */
double dyn_joint_coord(const dyn_sim *s, size_t joint);
double dyn_joint_rate(const dyn_sim *s, size_t joint);
/* Force (and planar moment in f[2]) the joint exerts on body b, global;
 * spatial: the force (dyn_joint_moment gives the moment). */
void dyn_joint_reaction(const dyn_sim *s, size_t joint, double f[3]);
/* Spatial: the moment the joint exerts on body b about b's point, global
 * (with a prescribed motion, its driving torque included). */
void dyn_joint_moment(const dyn_sim *s, size_t joint, double mom[3]);
/* The drive torque (force) on the joint coordinate: the torque driver, the
 * spring-damper of a flexible joint, or what a prescribed motion takes. */
double dyn_joint_torque(const dyn_sim *s, size_t joint);
/* The prescribed (motor side) coordinate now; NAN without a motion. */
double dyn_joint_motor(const dyn_sim *s, size_t joint);
void dyn_point_position(const dyn_sim *s, size_t point, double xyz[3]);
double dyn_gauge_strain(const dyn_sim *s, size_t gauge);
double dyn_gauge_stress(const dyn_sim *s, size_t gauge);

/* ---- stress at a reduced body's gauges (dyn_stress.c) -----------------
 * The body file's strain and stress rows at its gauges (reduce --gauge)
 * over a flexible body's elastic coordinates q_f, and the quasi-static
 * response q_qs = q + Kf^-1 (Mf q'' + Df q'), the elastic inertia and
 * damping dropped, with the body's own Mf, Kf and Df (the integrator's:
 * Rayleigh or modal damping as the body was given). */
typedef struct dyn_gauges dyn_gauges;
/* For flexible body `body` of m; the model must outlive it. */
FX_NODISCARD fx_code dyn_gauges_create(dyn_gauges **out, const dyn_model *m, size_t body,
                                       fx_ctx *ctx);
void dyn_gauges_destroy(dyn_gauges **g);
size_t dyn_gauges_count(const dyn_gauges *g);        /* gauges of the body file  */
size_t dyn_gauges_nelastic(const dyn_gauges *g);     /* nf                       */
/* Strain and stress (xx yy zz xy xz yz; engineering shear strains) at
 * every gauge: 6 values per gauge in eps and sig. */
void dyn_gauges_eval(const dyn_gauges *g, const double *qf, double *eps, double *sig);
/* The quasi-static elastic coordinates (nf) from q_f, q_f', q_f''. */
void dyn_gauges_quasi_static(dyn_gauges *g, const double *qf, const double *qfd,
                             const double *qfdd, double *qqs);
/* von Mises stress of xx yy zz xy xz yz. */
double dyn_von_mises(const double s[6]);
/* A flexible body's elastic coordinates, rates and accelerations in the
 * simulation's accepted state (views, nf values each). */
void dyn_sim_elastic(const dyn_sim *s, const dyn_model *m, size_t body, const double **q,
                     const double **qd, const double **qdd);

typedef struct dyn_energy {
    double kinetic, strain, gravity, spring, total;
} dyn_energy;
void dyn_sim_energy(const dyn_sim *s, dyn_energy *e);
/* Linear momentum P and angular momentum H about the global origin of all
 * bodies (planar: P[2] = H[0] = H[1] = 0, H[2] about z). */
void dyn_sim_momentum(const dyn_sim *s, double P[3], double H[3]);

/* Global displacement of a recovered node of a flexible body and its
 * deformed global position (for animation); returns 0 when the node has no
 * recovery rows. */
int dyn_recovered_position(const dyn_sim *s, size_t body, long node, const double x0[3],
                           double xyz[3]);

/* ---- linearisation (src/dyn/dyn_linear.c) ------------------------------
 * Small oscillations about the simulation's current configuration q (at its
 * time t, velocities taken as zero, or with opts->moving its velocities as
 * a steady motion): with the constraint multipliers lambda
 * of the static balance Phiq' lambda = Q,
 *   M dq'' + C dq' + K dq + Phiq' dlambda = 0,   Phiq dq = 0,
 *   K = Kf - d/dq (Q - Phiq' lambda),  C = -dQ/dv,
 * projected on the null space N of Phiq (dense SVD; the Euler-parameter
 * normalisation rows and prescribed motions, i.e. locked joints, are
 * constraints like the others).  Kf (the bodies' elastic stiffness) is
 * exact; the rest of K (gravity, the constraints' curvature times lambda,
 * springs, torque drivers) is a central difference of the force and
 * constraint callbacks, step fd_step times the coordinate's scale (the
 * mechanism's size for translations, 1 for angles and Euler parameters,
 * the size times sqrt(body mass / Mf_jj) for elastic coordinates); C is
 * the exact tangent of the callbacks at v = 0.  Undamped frequencies from
 * N'KN x = w^2 N'MN x (dsygvd); with damping, the state-space pencil
 * (dggev) gives each mode's damping ratio (paired with the undamped mode
 * by the mass-weighted correlation of the shapes). */
typedef struct dyn_lin_opts {
    int equilibrium;         /* first find the static equilibrium near q
                                (Newton on Q - Phiq' lambda = 0, Phi = 0)    */
    int moving;              /* about the simulation's velocities v, a steady
                                motion (a constant spin): Q(q, v, t) in the
                                balance (q'' = 0) and in K, C = -dQ/dv at v
                                (the gyroscopic coupling) by central
                                differences; 0: v taken as zero              */
    double fd_step;          /* relative central-difference step (0: 1e-5)    */
    double rank_tol;         /* Phiq singular values below rank_tol times the
                                largest are dropped (0: 1e-10)               */
} dyn_lin_opts;

typedef struct dyn_linear {
    size_t nq, nc;           /* coordinates, constraint rows                   */
    size_t rank;             /* independent constraints                        */
    size_t nmodes;           /* nq - rank: degrees of freedom                   */
    double t;
    double *q;               /* nq: the configuration (after the equilibrium)  */
    double *lambda;          /* nc: multipliers of the static balance           */
    double residual;         /* distance to the static balance: the largest
                                coordinate of the linear static displacement
                                the out-of-balance force N'(Q - Phiq' lambda)
                                would cause, over its scale (translations over
                                the mechanism's size, angles in rad) along the
                                directions with stiffness; ~0 at an
                                equilibrium                                   */
    size_t nfree;            /* free directions: modes with w^2 = 0 to the
                                differences' error (a rotor no stiffness
                                holds), reported at 0 Hz                       */
    double free_accel;       /* the acceleration x_k x_k' F the out-of-balance
                                force gives the free directions, the largest
                                coordinate over its scale (1/s^2); 0 when it is
                                round-off                                      */
    int eq_iters;            /* Newton iterations of the equilibrium           */
    double asym;             /* |N'KN - (N'KN)'| / |N'KN| before symmetrising  */
    int damped;              /* C != 0 on the null space                        */
    int moving;              /* linearised about the velocities (opts->moving) */
    double *freq_hz;         /* nmodes ascending: sqrt(w^2) / 2 pi, negative
                                (-sqrt(-w^2) / 2 pi) for an unstable direction */
    double *zeta;            /* nmodes damping ratios (0 undamped; > 1 for an
                                overdamped mode, from its two real roots; NaN:
                                no partner root found)                        */
    double *damped_hz;       /* nmodes damped frequencies Im(s) / 2 pi (0:
                                overdamped)                                   */
    double *shape;           /* nq x nmodes: undamped mode shapes in the
                                coordinates, N'MN-orthonormal                  */
    double *joint_shape;     /* njoints x nmodes: the joint coordinates' part  */
    size_t njoints;
} dyn_linear;

void dyn_lin_opts_default(dyn_lin_opts *o);
/* Linearises the simulation's model at its current state (see above). */
FX_NODISCARD fx_code dyn_linearize(const dyn_sim *s, const dyn_lin_opts *o, dyn_linear **out,
                                   fx_ctx *ctx);
void dyn_linear_destroy(dyn_linear **l);
/* A flexible body's elastic coordinates (dyn_body_nelastic of them) in
 * mode k of l (linearised from a simulation of m). */
const double *dyn_linear_elastic(const dyn_linear *l, const dyn_model *m, size_t body,
                                 size_t k);

/* ---- state-space model of a linearisation (src/dyn/dyn_ss.c) ----------
 * x = [eta; eta'] over the linearisation's undamped modes (dq = shape eta):
 *   x' = A x + B u,  y = C x + D u,
 *   A = [0 I; -diag(w^2) -shape' C shape],  B = [0; shape' Bq],
 *   C = [Cq shape 0],  D = 0,
 * its eigenvalues the poles s of the linearisation (w from freq_hz, the
 * damping the linearisation's C at v = 0).  Inputs: the torque (force) of
 * every revolute, cylindrical (prismatic) joint not locked by a prescribed
 * motion, then the global force components at each point of `force`.
 * Outputs: every such joint's coordinate (locked ones too: they read 0),
 * the position components of each point of `point`, every gauge's strain.
 * Names: JOINT.torque, JOINT.force, POINT.fx, JOINT.angle, JOINT.travel,
 * POINT.x, GAUGE.strain. */
typedef struct dyn_ss_opts {
    const char *const *force;    /* points pushed (inputs)                      */
    size_t nforce;
    const char *const *point;    /* points whose position is an output          */
    size_t npoint;
} dyn_ss_opts;

typedef struct dyn_ss {
    size_t nx, nu, ny;
    double t;                    /* of the linearisation                        */
    double *A, *B, *C, *D;       /* column-major: nx x nx, nx x nu, ny x nx, ny x nu */
    char **uname, **yname;       /* nu, ny names                                */
    const char **ukind, **ykind; /* "joint torque", "point position", ...       */
} dyn_ss;

FX_NODISCARD fx_code dyn_linear_ss(const dyn_sim *s, const dyn_linear *l,
                                   const dyn_ss_opts *o, dyn_ss **out, fx_ctx *ctx);
void dyn_ss_destroy(dyn_ss **s);
/* The HDF5 file of docs/frf.md ("State-space models"): datasets A, B, C, D
 * (row-major as h5py and scipy.signal.StateSpace read them), input_names,
 * output_names, input_kinds, output_kinds; written to a temporary name and
 * renamed. */
#define DYN_SS_FORMAT "flexcms state-space model"
FX_NODISCARD fx_code dyn_ss_write(const dyn_ss *s, const char *path, const char *study,
                                  fx_ctx *ctx);

/* The frequency response of the study file path (src/dyn/dyn_frf.c): its
 * mechanism linearised at its assembly as flexcms linearize does (drives
 * locked, its own damping), through its state-space model, from input (a
 * free joint JOINT or JOINT.torque, JOINT.force, or a point force
 * BODY.POINT.fx|fy|fz) to the outputs (nout: a joint, BODY.POINT.x|y|z,
 * GAUGE or GAUGE.strain); the result carries the names and the
 * linearisation's modes. */
FX_NODISCARD fx_code dyn_frf_study(const char *path, const char *input,
                                   const char *const *outputs, size_t nout, red_frf_kind kind,
                                   size_t nf, const double *f_hz, red_frf **out, fx_ctx *ctx);

/* ---- Floquet analysis (src/dyn/dyn_floquet.c, docs/frf.md) -----------
 * x' = A(t) x with A of period T: the monodromy matrix Phi(T) by classical
 * Runge-Kutta (nsteps fixed steps over the period, each column from a unit
 * initial state), its eigenvalues the Floquet multipliers; stable when
 * every |multiplier| <= 1 (rho, the largest, is the verdict). */
typedef void (*dyn_floquet_rhs)(double t, const double *x, double *dxdt, void *user);

typedef struct dyn_floquet {
    size_t n;
    double *Phi;             /* n x n monodromy matrix, column-major           */
    double *mre, *mim;       /* n multipliers                                  */
    double rho;              /* largest |multiplier|                           */
    size_t big;              /* its index                                      */
    double *vbig;            /* n: |components| of its eigenvector, the largest
                                1 (which states go unstable)                  */
} dyn_floquet;

FX_NODISCARD fx_code dyn_floquet_linear(size_t n, dyn_floquet_rhs rhs, void *user,
                                        double period, size_t nsteps, dyn_floquet **out,
                                        fx_ctx *ctx);
/* The multipliers of a monodromy matrix Phi (n x n, column-major, copied)
 * found otherwise, e.g. by dyn_shoot. */
FX_NODISCARD fx_code dyn_floquet_monodromy(size_t n, const double *Phi, dyn_floquet **out,
                                           fx_ctx *ctx);
void dyn_floquet_destroy(dyn_floquet **f);

/* ---- periodic steady state by shooting (src/dyn/dyn_shoot.c) ---------
 * A mechanism driven at constant speed (one prescribed motion f(0) + w t,
 * period T = 2 pi / w for a crank) has a periodic response of its elastic
 * coordinates.  The state x = [q_f; q_f'] of the flexible bodies (body
 * order); a shot assembles the mechanism at t = 0 from x (the consistent
 * state nearest to it) and integrates one period at a fixed step T /
 * steps with the options given (generalized-alpha as dyn_sim; the rigid
 * coordinates start from the model's assembly).  Newton on
 * x(T) - x(0) = 0 with the shot's Jacobian from forward differences (one
 * perturbed shot per state, perturbation fd_step times the orbit's size);
 * the residual is |x(T) - x(0)| / |x(0)| in the inf-norm with rates over
 * w (res[k] after k iterations, logged at info level).  The Jacobian at the
 * converged orbit is the monodromy matrix Phi of the variational
 * equations, and its eigenvalues the Floquet multipliers (stable when
 * floquet->rho <= 1).  Newton's divergence (a residual ten times the last
 * one and above the first), a singular Phi - I or max_iter iterations are
 * errors naming the iteration. */
typedef struct dyn_shoot_opts {
    size_t steps;            /* integrator steps per period (0: T / o->h,
                                rounded up)                                   */
    int max_iter;            /* Newton iterations (0: 12)                     */
    double tol;              /* residual to reach (0: 1e-8)                    */
    double fd_step;          /* relative perturbation (0: 1e-6)                */
    double scale;            /* orbits smaller than this (in the elastic
                                coordinates' units) count as 0 (0: 1e-9)      */
    const double *guess;     /* n initial states (NULL: the model's initial
                                elastic coordinates, at rest)                 */
} dyn_shoot_opts;

typedef struct dyn_shoot {
    size_t n;                /* 2 x the elastic coordinates                    */
    double period;
    size_t steps;
    double *x;               /* n: the periodic state at t = 0                  */
    double *Phi;             /* n x n monodromy matrix at x, column-major      */
    int iters;               /* Newton iterations taken                         */
    double *res;             /* iters + 1 residuals                             */
    dyn_floquet *floquet;    /* the multipliers of Phi                          */
} dyn_shoot;

void dyn_shoot_opts_default(dyn_shoot_opts *o);
FX_NODISCARD fx_code dyn_shoot_periodic(const dyn_model *m, const dyn_opts *o, double period,
                                        const dyn_shoot_opts *so, dyn_shoot **out,
                                        fx_ctx *ctx);
void dyn_shoot_destroy(dyn_shoot **s);
/* The model's one joint driven at constant speed and the speed (rad/s or
 * m/s); an error names a motion that is not one. */
FX_NODISCARD fx_code dyn_shoot_driver(const dyn_model *m, size_t *joint, double *omega,
                                      fx_ctx *ctx);
/* Gives that joint the motion f(0) + omega t. */
FX_NODISCARD fx_code dyn_shoot_set_speed(dyn_model *m, size_t joint, double omega,
                                         fx_ctx *ctx);

/* A stability chart: the periodic steady state and its Floquet multipliers
 * at each of npoints speeds (rad/s) of the model's constant-speed drive
 * (dyn_shoot_driver), each orbit the guess of the next; the model gets
 * its own speed back.  A speed whose largest |multiplier| exceeds
 * 1 + DYN_STABILITY_MARGIN is unstable (parametric resonance); runs of
 * consecutive unstable speeds are the bands.  An error names the speed. */
#define DYN_STABILITY_MARGIN 1e-6
typedef struct dyn_stability {
    size_t joint;            /* the driven joint                               */
    double speed0;           /* the model's own speed, rad/s                   */
    size_t n, npoints;       /* states (multipliers per speed), speeds         */
    double *speed;           /* npoints, rad/s                                 */
    double *rho;             /* npoints largest |multiplier|                    */
    double *residual;        /* npoints final Newton residuals                  */
    int *iters;              /* npoints Newton iterations                       */
    size_t *steps;           /* npoints integrator steps per period             */
    double *mre, *mim;       /* n x npoints multipliers                         */
    size_t *coord;           /* npoints: the elastic coordinate (0 .. n/2 - 1, body
                                order) largest in the largest multiplier's
                                eigenvector                                    */
    size_t nbands;
    size_t *band;            /* 2 x nbands: first and last unstable speed (index) */
} dyn_stability;

FX_NODISCARD fx_code dyn_stability_sweep(dyn_model *m, const dyn_opts *o,
                                         const double *speeds, size_t npoints,
                                         const dyn_shoot_opts *so, dyn_stability **out,
                                         fx_ctx *ctx);
void dyn_stability_destroy(dyn_stability **s);

/* ---- robots from URDF (src/dyn/dyn_urdf.c, docs/urdf.md) -------------
 * A URDF file read with libxml2: links with their <inertial> (mass, centre,
 * full tensor), the first <collision> (else <visual>) mesh, and joints
 * (revolute, continuous, prismatic, fixed) with origin, axis, <limit> and
 * <dynamics>.  Links are in tree order (parents first, link 0 the root);
 * joint k is the parent joint of link k + 1.  A link on a fixed joint is
 * merged into its parent's body (`body`, `in_body`); the root and what is
 * fixed to it is the ground.  Frames: a point x of the frame is
 * pos + A(quat) x in the parent (quat: Euler parameters). */
typedef struct dyn_urdf dyn_urdf;

typedef enum dyn_urdf_jtype {
    DYN_URDF_REVOLUTE, DYN_URDF_CONTINUOUS, DYN_URDF_PRISMATIC, DYN_URDF_FIXED
} dyn_urdf_jtype;

typedef struct dyn_urdf_frame {
    double pos[3], quat[4];
} dyn_urdf_frame;

typedef struct dyn_urdf_link {
    const char *name;
    long line;               /* of its <link> element                          */
    int has_inertial;
    double mass, com[3];     /* centre of mass in the link frame               */
    double inertia[6];       /* about the centre, link axes: Ixx Iyy Izz Ixy Iyz
                                Izx (URDF's tensor entries, dyn_rigid's order) */
    const char *mesh;        /* the mesh path, resolved (package:// of a package
                                not given: as written); NULL: none        */
    long mesh_line;          /* of its <mesh> element                          */
    double mesh_scale[3];
    dyn_urdf_frame mesh_frame;   /* the mesh's coordinates in the link frame  */
    size_t body;             /* the link whose body this link is part of       */
    dyn_urdf_frame in_body;  /* this link's frame in that body link's frame    */
    size_t parent_joint;     /* SIZE_MAX for the root                          */
} dyn_urdf_link;

typedef struct dyn_urdf_joint {
    const char *name;
    long line;
    dyn_urdf_jtype type;
    size_t parent, child;    /* links                                          */
    dyn_urdf_frame origin;   /* joint frame in the parent link's frame; the
                                child's frame is the joint frame moved by q   */
    double axis[3];          /* unit, joint frame                              */
    int has_limit;           /* lower, upper (revolute, prismatic)             */
    double lower, upper, effort, velocity;
    double damping, friction;
} dyn_urdf_joint;

/* pkg: npkg strings NAME=DIR for package://NAME/ mesh paths; relative mesh
 * paths are taken from the URDF's folder. */
FX_NODISCARD fx_code dyn_urdf_read(const char *path, size_t npkg, const char *const *pkg,
                                   dyn_urdf **out, fx_ctx *ctx);
void dyn_urdf_destroy(dyn_urdf **u);
const char *dyn_urdf_name(const dyn_urdf *u);
size_t dyn_urdf_nlinks(const dyn_urdf *u);
size_t dyn_urdf_njoints(const dyn_urdf *u);
const dyn_urdf_link *dyn_urdf_link_at(const dyn_urdf *u, size_t i);
const dyn_urdf_joint *dyn_urdf_joint_at(const dyn_urdf *u, size_t i);
/* A link's resolved mesh path; fails (file, line) when the link has none
 * or its package:// was not given. */
FX_NODISCARD fx_code dyn_urdf_link_mesh(const dyn_urdf *u, size_t link, const char **path,
                                        fx_ctx *ctx);
/* Mass, centre and tensor of body link b with every link merged into it,
 * in b's frame. */
void dyn_urdf_body_mass(const dyn_urdf *u, size_t b, dyn_rigid *r);
/* y = pos + A(quat) x. */
void dyn_urdf_frame_point(const dyn_urdf_frame *f, const double x[3], double y[3]);

typedef struct dyn_urdf_opts {
    const double *q0;        /* njoints posed coordinates (NULL: all zero)      */
    int damping;             /* <dynamics damping> as torques -d qd (default 1) */
    const char *const *driven;   /* NULL-terminated joint names the caller
                                    drives: their damping is left out (warned) */
    red_body **flex;         /* nlinks (NULL: all rigid): a reduced body of the
                                link in its link frame (flexcms link) in place
                                of the rigid link, NULL for a rigid one; the
                                model takes each one (set to NULL)          */
    const dyn_flex_opts *flex_opts;   /* nlinks (NULL: defaults): modes,
                                damping, stiffening of each flexible link; its
                                reference is set here: clamped at the
                                interface node at the parent joint         */
} dyn_urdf_opts;

void dyn_urdf_opts_default(dyn_urdf_opts *o);
/* Adds the robot to the spatial model m: one rigid (or flexible, o->flex)
 * body per moving body link, named after it, posed at q0 with its frame at the link frame; for
 * each moving joint the points BODY.JOINT (the joint frame's origin on the
 * parent's body, "ground" for the root) and CHILD.JOINT (the child's
 * origin) and a revolute (continuous too) or prismatic joint named like
 * the URDF's, its coordinate the URDF joint coordinate.  On a flexible
 * link the joint points are the body's interface nodes at the joint
 * origins (within 1e-9 of the link's size; refused when there is none).
 * body_of (nlinks, may be NULL) receives each link's body. */
FX_NODISCARD fx_code dyn_urdf_add(const dyn_urdf *u, dyn_model *m, const dyn_urdf_opts *o,
                                  size_t *body_of, fx_ctx *ctx);

/* ---- flexible links from the robot's geometry (dyn_urdf_flex.c) -------
 * A tet10 mesh of a link (gmsh of its STL, in the mesh's coordinates) made
 * into a deck in the link frame: each moving joint of the link (its parent
 * joint first, then its children's) gets a joint centre node JOINTk at the
 * joint origin, tied by *RIGID BODY (RBE2) to the nodes of its bore BOREk,
 * and the density is scaled so that the FE mass is the URDF mass.  The
 * bore rule (docs/urdf.md): the nodes within window x D of the joint origin
 * along the joint axis (D the mesh's bounding-box diagonal) whose distance
 * from the axis is at most (1 + slack) r0, r0 the nearest such node's
 * (the bore's radius); refused when r0 < D / 100 (the axis runs through the
 * material).  A bore can be given instead: a cylinder (radius, half
 * length) or a node set of the mesh. */
typedef enum dyn_bore_rule {
    DYN_BORE_RULE, DYN_BORE_CYLINDER, DYN_BORE_SET,
    DYN_BORE_PAD             /* a rigid attachment's: the surface nodes within
                                r0 + window D / 2 of the fixed joint's origin,
                                r0 the nearest one's distance                 */
} dyn_bore_rule;

typedef struct dyn_urdf_bore {
    const char *joint;       /* the URDF joint                                 */
    const char *nset;        /* a node set of the mesh, or NULL:               */
    double radius, half_length;  /* the nodes this near the axis and origin   */
} dyn_urdf_bore;

/* How a bore is tied to its joint node: RBE2 (rigid: the bore moves as a
 * rigid body with the node) or RBE3 (the node follows the bore's
 * least-squares rigid fit; the bore deforms freely). */
typedef enum dyn_urdf_tie { DYN_TIE_RBE2, DYN_TIE_RBE3 } dyn_urdf_tie;

typedef struct dyn_urdf_link_opts {
    double E, nu, rho;       /* the material; rho before scaling (default cast
                                aluminium 70e9, 0.33, 2700)                  */
    double window, slack;    /* the bore rule's (default 0.1, 0.1)             */
    double warn_factor;      /* warn when |factor - 1| exceeds it (0.2)        */
    dyn_urdf_tie tie;        /* default RBE2                                   */
    const dyn_urdf_bore *bore;   /* overrides, nbore of them                   */
    size_t nbore;
    /* dyn_urdf_link_make: the files DIR/BASE.geo, .msh, .gmsh.log, .inp */
    const char *dir;         /* the folder (created when missing)              */
    const char *base;        /* the files' name (NULL: the link's name)        */
    const char *mesh;        /* a tet10 mesh of the link (its mesh coordinates)
                                instead of gmsh of its STL (NULL)              */
    const char *gmsh;        /* the gmsh program (NULL: gmsh on PATH)          */
    double size;             /* gmsh's largest element, m (0: a tenth of the
                                STL's bounding-box diagonal)                  */
} dyn_urdf_link_opts;

/* A joint of the flexible link: a moving one (its centre node JOINTk tied
 * to its bore BOREk, the interface) or a fixed one to a child link, a
 * rigid attachment (its node ATTACHk at the centre of mass of the child
 * and the links fixed below it, their mass and tensor on it, tied by RBE2
 * to the pad PADk; a recovery node). */
typedef struct dyn_urdf_link_iface {
    const char *joint;       /* the URDF joint's name (owned by the dyn_urdf)  */
    size_t joint_index;
    long node;               /* its centre node (node set JOINTk, ATTACHk)     */
    double xyz[3], axis[3];  /* joint origin and axis in the link frame        */
    double at[3];            /* the node's place: xyz, or the attachment's
                                centre of mass                                */
    int fixed;               /* a rigid attachment:                            */
    const char *child;       /*   the child link                               */
    double mass, inertia[6]; /*   its links' mass and tensor about its centre  */
    dyn_bore_rule rule;
    double r0;               /* the rule: the nearest node's distance          */
    double radius, half_length;  /* the bore's cylinder (rule and cylinder)   */
    size_t nnodes;           /* nodes of the bore (BOREk)                      */
} dyn_urdf_link_iface;

typedef struct dyn_urdf_link_fe {
    size_t nnodes, nelem;
    double volume;           /* of the mesh                                    */
    double E, nu, rho_nominal, rho, factor;   /* rho = factor rho_nominal      */
    double urdf_mass;
    double mass, com[3];     /* FE mass properties from the deck's consistent  */
    double inertia[6];       /* M: centre, tensor about it (link frame, Ixx Iyy
                                Izz Ixy Iyz Izx)                              */
    size_t niface;           /* joints: the moving ones, then nfixed rigid     */
    size_t nfixed;           /* attachments                                    */
    dyn_urdf_link_iface *iface;   /* owned                                    */
    char *mesh, *deck;       /* dyn_urdf_link_make: the tet10 mesh and the deck
                                (owned)                                       */
    double size;             /* gmsh's element size used, m (0: a given mesh)  */
    dyn_urdf_tie tie;        /* the bores' ties                                */
} dyn_urdf_link_fe;

void dyn_urdf_link_opts_default(dyn_urdf_link_opts *o);
/* Whether body link `link` can be made flexible (the refusals below that
 * need no mesh). */
FX_NODISCARD fx_code dyn_urdf_link_check_flexible(const dyn_urdf *u, size_t link, fx_ctx *ctx);
/* Writes the deck of body link `link` from the tet10 mesh file `mesh`.
 * Refused: a link of the ground, one fixed to another link, a moving joint
 * on a link fixed to it, one without mass, a mesh of other elements, a
 * bore or pad not found or shared by two joints. */
FX_NODISCARD fx_code dyn_urdf_link_deck(const dyn_urdf *u, size_t link, const char *mesh,
                                        const dyn_urdf_link_opts *o, const char *deck,
                                        dyn_urdf_link_fe *out, fx_ctx *ctx);
/* The link's files in o->dir: its STL (the <collision> mesh, else the
 * <visual>) checked closed and meshed by gmsh into tet10 at o->size (or
 * the mesh o->mesh), and the deck of dyn_urdf_link_deck.  Refused besides:
 * a bore of a joint the robot does not have, a base name that would leave
 * the folder. */
FX_NODISCARD fx_code dyn_urdf_link_make(const dyn_urdf *u, size_t link,
                                        const dyn_urdf_link_opts *o, dyn_urdf_link_fe *out,
                                        fx_ctx *ctx);
/* The deck f->deck reduced by Craig-Bampton, its joint nodes' six DOFs (node
 * set JOINTS) the interface: the body (*out, the caller's), its frame the
 * link frame. */
FX_NODISCARD fx_code dyn_urdf_link_reduce(const dyn_urdf_link_fe *f, const red_opts *ro,
                                          red_body **out, fx_ctx *ctx);
void dyn_urdf_link_fe_free(dyn_urdf_link_fe *f);

/* ---- studies (docs/study-file.md) ------------------------------------- */
typedef struct dyn_study dyn_study;

/* Reads a YAML study: errors name the file, line and column. */
FX_NODISCARD fx_code dyn_study_read(const char *path, dyn_study **out, fx_ctx *ctx);
/* The same with packages NAME=DIR (npkg of them: --package) for a robot's
 * package:// paths, its URDF's too; they come before the study's robot:
 * packages: (the first of a name is taken). */
FX_NODISCARD fx_code dyn_study_read_pkg(const char *path, size_t npkg, const char *const *pkg,
                                        dyn_study **out, fx_ctx *ctx);
void dyn_study_destroy(dyn_study **st);
dyn_model *dyn_study_model(dyn_study *st);
dyn_opts *dyn_study_opts(dyn_study *st);
double dyn_study_t_end(const dyn_study *st);
/* A new end time; the summary window is clipped to it. */
void dyn_study_set_t_end(dyn_study *st, double t_end);
/* A run whose t_end / step exceeds max_steps is refused before it starts
 * (1e7 by default: step 1e-300 or t_end 1e300 ran until killed). */
#define DYN_STUDY_MAX_STEPS 1e7
void dyn_study_set_max_steps(dyn_study *st, double max_steps);
const char *dyn_study_title(const dyn_study *st);
/* The run also writes the mechanism (the frame of the animation) at n
 * instants evenly over the summary window, both ends included, each at the
 * first step at or past it: snapshots.pvd and snapshots/snap_K.vtu. */
void dyn_study_set_snapshots(dyn_study *st, size_t n);
/* Adds an output channel as an entry of the study's outputs.channels does
 * (docs/study-file.md), e.g. "gauges BODY": the strain and stress at every
 * gauge of BODY's body file, dynamic and quasi-static, on the simulation's
 * own state (what the stress stage of flexcms run reads). */
FX_NODISCARD fx_code dyn_study_add_channel(dyn_study *st, const char *spec, fx_ctx *ctx);

/* Peak (largest |x|), RMS, mean, min and max of a channel over the window. */
typedef struct dyn_summary {
    const char *name, *unit;
    double peak, rms, mean, min, max;
} dyn_summary;
/* Whether a sample at time t is in the window [w0, w1] (a round-off of
 * 1e-12 s at either end is in). */
int dyn_in_window(double t, double w0, double w1);
/* The summary of x[0], x[stride], ... x[(n - 1) stride] over the samples i
 * with in[i] set, skipping values that are not finite (NaN when none is
 * left); name and unit are left NULL. */
void dyn_summarize(const double *x, size_t stride, const unsigned char *in, size_t n,
                   dyn_summary *out);

typedef struct dyn_run_info {
    size_t nchannels;
    const dyn_summary *ch;   /* owned by the study                            */
    double win0, win1;       /* the summary window                            */
    size_t nsamples, nframes, nsnapshots;
    dyn_stats stats;
    double wall_s;           /* integration only                              */
    const char *csv, *svg;   /* the files written (owned by the study; NULL   */
    const char *pvd;         /* without an output folder, animation or        */
    const char *snapshots;   /* snapshots)                                    */
} dyn_run_info;

/* Runs the study and writes into outdir (created if needed): history.csv
 * (time and every channel, a header with names and units), plot.svg (the
 * chosen channels) and, when asked, animation.pvd with frames/ *.vtu and
 * snapshots.pvd with snapshots/ *.vtu.
 * Every file is written atomically. */
FX_NODISCARD fx_code dyn_study_run(dyn_study *st, const char *outdir, dyn_run_info *info,
                                   fx_ctx *ctx);

/* ---- a run read back (dyn_history.c) -----------------------------------
 * history.csv as dyn_study_run writes it: '#' comments, a header of
 * "NAME (UNIT)" fields (RFC 4180; names kept without the unit, units in
 * unit[]), rows of numbers; lines of any length. */
typedef struct dyn_history {
    size_t ncol, nrow;
    char **name, **unit;
    double *v;                   /* nrow x ncol, row-major                  */
} dyn_history;
FX_NODISCARD fx_code dyn_history_read(const char *path, dyn_history *h, fx_ctx *ctx);
void dyn_history_free(dyn_history *h);
long dyn_history_col(const dyn_history *h, const char *name);   /* -1: none */

/* Stress at a body's gauges over a run, from the history's "gauges BODY"
 * columns (BODY.gK.strain_xx, ...; dyn_gauges on the simulation's own
 * state): per gauge the columns below, then the quasi-static ones of a
 * slow run (NaN until dyn_gauge_series_scale_slow fills them). */
enum { DYN_GS_STRAIN, DYN_GS_SXX, DYN_GS_VM, DYN_GS_SYY, DYN_GS_SXY, DYN_GS_NI_STRAIN,
       DYN_GS_NI_SXX, DYN_GS_NI_VM, DYN_GS_QS_STRAIN, DYN_GS_QS_SXX, DYN_GS_QS_VM,
       DYN_GS_NCOL };
const char *dyn_gauge_series_name(int c);    /* "strain_xx", "ni.stress_xx", ... */
const char *dyn_gauge_series_unit(int c);    /* "-", "Pa"                         */
typedef struct dyn_gauge_series {
    size_t nt, ng;               /* samples, gauges                         */
    size_t i0, i1;               /* first and last sample in the window (i0 =
                                    nt: none)                               */
    double win[2];               /* the window                              */
    double *t, *x;               /* time; the 'against' channel (time without) */
    int x_degrees;               /* x an angle (NAME.angle): degrees from the
                                    revolution the window starts in         */
    double *v;                   /* v[(DYN_GS_NCOL g + c) nt + i]           */
    unsigned char *in;           /* sample i in the window                  */
} dyn_gauge_series;
/* From history.csv at path: the ngauge gauges of body, against the
 * channel `against` (NULL or "": time), over window (NULL: the whole run). */
FX_NODISCARD fx_code dyn_gauge_series_read(dyn_gauge_series *out, const char *path,
                                           const char *body, size_t ngauge,
                                           const char *against, const double *window,
                                           fx_ctx *ctx);
void dyn_gauge_series_free(dyn_gauge_series *s);
/* The quasi-static columns of fast from a slow run (the same loads at a low
 * speed, where the elastic inertia is negligible): at each of fast's window
 * samples, slow's strain, sigma_xx and von Mises interpolated linearly in x
 * (ascending over slow's window), times factor. */
void dyn_gauge_series_scale_slow(dyn_gauge_series *fast, const dyn_gauge_series *slow,
                                 double factor);
/* Every sample of the first ncol columns of every gauge (named gauge[g]):
 * "t (s)", the x column when xlabel is not NULL, "G.strain_xx (-)", ... */
FX_NODISCARD fx_code dyn_gauge_series_write_csv(const dyn_gauge_series *s, const char *path,
                                                const char *const *gauge, int ncol,
                                                const char *xlabel, fx_ctx *ctx);

#endif
