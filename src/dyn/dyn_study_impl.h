/* src/dyn internals: the study (file contents, output channels). */
#ifndef DYN_STUDY_IMPL_H
#define DYN_STUDY_IMPL_H

#include "flexcms/dyn.h"
#include "flexcms/fe.h"

typedef enum {
    DYN__CH_ANGLE, DYN__CH_RATE, DYN__CH_REACTION, DYN__CH_POSITION, DYN__CH_MODAL,
    DYN__CH_STRAIN, DYN__CH_STRESS, DYN__CH_ENERGY,
    DYN__CH_MOMENT,          /* spatial joint moment, comp 0..2               */
    DYN__CH_TORQUE,          /* drive torque (force) of a joint               */
    DYN__CH_MOTOR,           /* prescribed (motor side) joint coordinate      */
    DYN__CH_DEVIATION,       /* point minus its rigid-arm position, comp 0..2,
                                3 the distance                                */
    DYN__CH_ELASTIC,         /* a flexible body's point minus its undeformed
                                position in the moving frame, comp 0..3       */
    DYN__CH_BGAUGE,          /* a reduced body's strain gauge (reduce
                                --gauge): strain comp 0..5 (w: nf), 6 the von
                                Mises stress (w: 6 nf stress rows)            */
    DYN__CH_GSTRESS,         /* "gauges BODY": idx the study's gauge body,
                                comp DYN__GS_NCOMP g + one of dyn__gs_comp    */
    DYN__CH_MOMENTUM         /* comp 0..2 linear, 3..5 angular about the origin */
} dyn__chan_kind;

/* What a "gauges BODY" channel gives at each gauge of the body file: the
 * strain and stress of the simulation's elastic coordinates, and those of
 * the quasi-static response (elastic inertia and damping dropped), both on
 * the simulation's own q, q', q'' (dyn_gauges, dyn_stress.c). */
typedef enum {
    DYN__GS_STRAIN, DYN__GS_SXX, DYN__GS_SYY, DYN__GS_SXY, DYN__GS_VM, DYN__GS_NI_STRAIN,
    DYN__GS_NI_SXX, DYN__GS_NI_VM, DYN__GS_NCOMP
} dyn__gs_comp;

/* A serial arm from Denavit-Hartenberg rows (standard convention, seed 002
 * (3-3)): joint i turns link i about z_{i-1}; frame i of link i is
 * frame i-1 moved by Rot_z(theta_i) Trans_z(d_i) Trans_x(a_i) Rot_x(alpha_i).
 * The base frame 0 is the ground's. */
#define DYN__ARM_MAX 16
typedef struct dyn__arm {
    size_t n;
    double dh[DYN__ARM_MAX][4];   /* a, alpha, d, theta0                     */
    double off[DYN__ARM_MAX][3];  /* DH frame i's origin in link i's body
                                     coordinates (axes parallel)             */
    size_t joint[DYN__ARM_MAX], body[DYN__ARM_MAX];
} dyn__arm;

/* The position of the point x (link k's body coordinates, k 0-based) in the
 * rigid arm at the joint angles th[0..k]. */
void dyn__arm_point(const dyn__arm *a, size_t k, const double *th, const double x[3],
                    double out[3]);

/* A robot from URDF (the study's robot:): its reading, the model joint of
 * each URDF joint (SIZE_MAX: fixed) and each link's body, and room for the
 * URDF joint coordinates of the rigid robot (deviation channels). */
typedef struct dyn__robot {
    dyn_urdf *u;
    size_t *joint, *body;
    double *q;
} dyn__robot;

typedef struct dyn__chan {
    dyn__chan_kind kind;
    size_t idx;              /* joint, point, body or gauge                   */
    int comp;                /* component (reaction, position, modal, energy) */
    const dyn__arm *arm;     /* deviation: the arm and the point's link        */
    const dyn__robot *robot; /* or the robot and the point's URDF body link    */
    size_t link;
    double *w;               /* body gauge: rows over q_f (owned)             */
    char *name, *unit;       /* owned                                         */
    int plot;
} dyn__chan;

/* A flexible body's mesh for the animation: the fe model it was reduced
 * from and, per mesh node, its recovered displacement rows (dim x nf: UX,
 * UY and in space UZ; zero when the node has no recovery rows). */
typedef struct dyn__mesh {
    size_t body;
    fe_model *fm;
    double *W;               /* dim nf per node, node index order             */
} dyn__mesh;

struct dyn_study {
    char *path, *title;      /* owned                                         */
    dyn_model *m;
    dyn_opts opts;
    double t_end;
    dyn__chan *ch;
    size_t nch, capch;
    size_t *gbody;           /* the bodies of "gauges BODY" channels          */
    size_t ngbody;
    char *csv, *svg, *pvd, *snap_pvd;   /* the files of the last run (dyn_run_info) */
    size_t every, anim_every;
    size_t nsnap;            /* snapshots over the summary window (0: none)   */
    double win0, win1;
    dyn_summary *sum;        /* nch, after a run                              */
    dyn__mesh *mesh;
    size_t nmesh;
    dyn__arm *arm;           /* the study's arm (NULL: none)                  */
    dyn__robot *robot;       /* the study's URDF robot (NULL: none)           */
    int static_start;        /* start from the static equilibrium            */
    double max_steps;        /* t_end / step above this is refused            */
};

#endif
