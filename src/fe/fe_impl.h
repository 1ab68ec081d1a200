/* Internals of src/fe; never included outside it. */
#ifndef FE_IMPL_H
#define FE_IMPL_H

#include "flexcms/fe.h"
#include "flexcms/idmap.h"

typedef struct fe__set {
    char *name;                    /* any length */
    long *ids;
    size_t n, cap;
} fe__set;

/* Drops the repeats among ids[0 .. *n), keeping the first of each where it
 * is; *n becomes the count kept.  A set is a set: a set named in itself,
 * or GENERATE over every id line after line, would otherwise double it or
 * grow it by the whole model each time. */
FX_NODISCARD fx_code fe__drop_repeats(long *ids, size_t *n, fx_ctx *ctx);

typedef struct fe__spc { long node; unsigned mask; } fe__spc;
typedef struct fe__pmass { long node; double mass, inertia[6]; } fe__pmass;
/* c1 = c2 = 0: axial, along the line n1 -> n2 on the translations. */
typedef struct fe__spring { long n1, n2; int c1, c2; double k; } fe__spring;

/* RBE2 and RBE3 share one layout: a single node tied to a list of nodes. */
typedef struct fe__coupling {
    long node;            /* RBE2: independent node; RBE3: reference node */
    unsigned mask;        /* RBE2: coupled components; RBE3: ref components */
    size_t first, n;      /* members in fe_model.cpl_nodes / cpl_weights  */
} fe__coupling;

/* Preload (fe_prestress.c): nodal forces and prescribed displacements by
 * (node, component), body loads on an element set ("" all elements). */
typedef struct fe__pload { long node; int comp; double value; } fe__pload;
typedef struct fe__bload {
    fe_body_load_kind kind;
    char elset[80];
    double value, point[3], dir[3];
} fe__bload;
typedef struct fe__preload {
    fe__pload *force, *disp;
    size_t nforce, capforce, ndisp, capdisp;
    fe__bload *body;
    size_t nbody, capbody;
} fe__preload;

void fe__preload_free(fe__preload *p);

struct fe_model {
    int dim;
    char *source;            /* the file it was read from, NULL: none   */

    size_t nnodes, capnodes;
    long *node_id;
    double *xyz;                   /* 3 per node */
    fx_idmap *node_map;

    size_t nelem, capelem;
    long *elem_id;
    unsigned char *elem_type;
    unsigned short *elem_tname;    /* 1 + index into tname, 0: none         */
    char **tname;                  /* element type names as the input gives
                                      them (fe_model_set_type_name)         */
    size_t ntname, captname;
    unsigned short cur_tname;      /* of the elements added next            */
    int *elem_section;
    size_t *elem_first;            /* into conn */
    size_t nconn, capconn;
    long *conn;                    /* node ids */
    fx_idmap *elem_map;

    fe_material *mat;
    size_t nmat, capmat;
    fe_section *sec;
    size_t nsec, capsec;

    fe__set *nsets, *elsets;
    size_t nnsets, capnsets, nelsets, capelsets;

    fe__spc *spc;
    size_t nspc, capspc;
    fe__pmass *pmass;
    size_t npmass, cappmass;
    fe__spring *spring;
    size_t nspring, capspring;
    fe__coupling *rbe2, *rbe3;
    size_t nrbe2, caprbe2, nrbe3, caprbe3;
    long *cpl_nodes;
    double *cpl_weights;
    size_t ncpl, capcpl, capcplw;
    struct { long node; int comp; double coef; } *eqterm;  /* *EQUATION terms */
    size_t neqterm, capeqterm;
    struct { size_t first, n; } *eq;        /* sum coef u = 0, term 0 dependent */
    size_t neq, capeq;
    struct { int mat; double C[21]; } *aniso;   /* anisotropic materials */
    size_t naniso, capaniso;
    double *node_t;                /* shell thickness by node index (0: the
                                      section's), nnode_t entries          */
    size_t nnode_t;
    fe__preload *pre;              /* NULL: no preload                      */
};

#endif
