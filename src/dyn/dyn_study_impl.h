/* src/dyn internals: the study (file contents, output channels). */
#ifndef DYN_STUDY_IMPL_H
#define DYN_STUDY_IMPL_H

#include "flexcms/dyn.h"
#include "flexcms/fe.h"

typedef enum {
    DYN__CH_ANGLE, DYN__CH_RATE, DYN__CH_REACTION, DYN__CH_POSITION, DYN__CH_MODAL,
    DYN__CH_STRAIN, DYN__CH_STRESS, DYN__CH_ENERGY
} dyn__chan_kind;

typedef struct dyn__chan {
    dyn__chan_kind kind;
    size_t idx;              /* joint, point, body or gauge                   */
    int comp;                /* component (reaction, position, modal, energy) */
    char name[96], unit[16];
    int plot;
} dyn__chan;

/* A flexible body's mesh for the animation: the fe model it was reduced
 * from and, per mesh node, its recovered displacement rows (2 x nf; zero
 * when the node has no recovery rows). */
typedef struct dyn__mesh {
    size_t body;
    fe_model *fm;
    double *W;               /* 2 nf per node, node index order               */
} dyn__mesh;

struct dyn_study {
    char path[1024], title[256];
    dyn_model *m;
    dyn_opts opts;
    double t_end;
    dyn__chan *ch;
    size_t nch, capch;
    size_t every, anim_every;
    double win0, win1;
    dyn_summary *sum;        /* nch, after a run                              */
    dyn__mesh *mesh;
    size_t nmesh;
};

#endif
