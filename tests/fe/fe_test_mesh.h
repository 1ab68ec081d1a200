/* Structured test meshes of every continuum element type on a box
 * [0,L0] x [0,L1] (x [0,L2]) with nx x ny (x nz) cells, optionally with
 * the interior corner nodes displaced (straight edges are kept: mid-side
 * nodes sit at the middle of their edge).  Node ids come from a refined
 * (2n+1) grid so mid-side nodes are found by index; unused ids are never
 * created. */
#ifndef FE_TEST_MESH_H
#define FE_TEST_MESH_H

#include <math.h>

#include "flexcms/fe.h"

typedef struct fet_grid {
    int n[3];
    double L[3];
    double perturb;          /* fraction of a cell by which interior nodes move */
} fet_grid;

static inline long fet_gid(const fet_grid *g, int i, int j, int k)
{
    return 1 + i + (2 * g->n[0] + 1) * (j + (2 * g->n[1] + 1) * (long)k);
}

/* Position of refined grid point (i, j, k), all even = corner. */
static inline void fet_corner(const fet_grid *g, int dim, int i, int j, int k, double x[3])
{
    const int c[3] = {i / 2, j / 2, k / 2};
    for (int d = 0; d < 3; d++) {
        const double h = g->n[d] ? g->L[d] / g->n[d] : 0;
        x[d] = d < dim ? c[d] * h : 0;
        int interior = d < dim;
        for (int e = 0; e < dim; e++) interior = interior && c[e] > 0 && c[e] < g->n[e];
        if (interior && g->perturb != 0) {
            /* a fixed irregular pattern */
            const double s = sin(12.9898 * c[0] + 78.233 * c[1] + 37.719 * c[2] + 3.1 * d);
            x[d] += g->perturb * h * s;
        }
    }
}

/* Adds node (refined index p) if absent, at the midpoint of corners a, b
 * (refined indices, a == b for a corner). */
static inline long fet_node(fe_model *m, const fet_grid *g, int dim, const int a[3],
                            const int b[3], fx_ctx *ctx)
{
    const int p[3] = {(a[0] + b[0]) / 2, (a[1] + b[1]) / 2, (a[2] + b[2]) / 2};
    const long id = fet_gid(g, p[0], p[1], p[2]);
    if (fe_model_node_index(m, id) >= 0) return id;
    double xa[3], xb[3];
    fet_corner(g, dim, a[0], a[1], a[2], xa);
    fet_corner(g, dim, b[0], b[1], b[2], xb);
    if (fe_model_add_node(m, id, (xa[0] + xb[0]) / 2, (xa[1] + xb[1]) / 2,
                          (xa[2] + xb[2]) / 2, ctx))
        return -1;
    return id;
}

/* Corner offsets (in cells) of the linear elements. */
static const int fet_q4[4][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
static const int fet_h8[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                                 {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
/* Triangles of a cell (two, along the 0-2 diagonal), tetrahedra (six, Kuhn:
 * all share the 0-6 body diagonal), as corner indices into fet_q4/fet_h8. */
static const int fet_tri[2][3] = {{0, 1, 2}, {0, 2, 3}};
static const int fet_tet[6][4] = {{0, 1, 2, 6}, {0, 2, 3, 6}, {0, 3, 7, 6},
                                  {0, 7, 4, 6}, {0, 4, 5, 6}, {0, 5, 1, 6}};
/* Mid-side nodes: corner pairs of the quadratic elements (Abaqus order). */
static const int fet_q8e[4][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}};
static const int fet_t6e[3][2] = {{0, 1}, {1, 2}, {2, 0}};
static const int fet_t10e[6][2] = {{0, 1}, {1, 2}, {2, 0}, {0, 3}, {1, 3}, {2, 3}};
static const int fet_h20e[12][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6},
                                    {6, 7}, {7, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};

/* Meshes the grid with elements of type t and section sec; returns the
 * number of elements, -1 on failure. */
static inline long fet_mesh(fe_model *m, const fet_grid *g, fe_elem_type t, int sec,
                            fx_ctx *ctx)
{
    const int solid = t == FE_TET4 || t == FE_TET10 || t == FE_HEX8 || t == FE_HEX20;
    const int dim = solid ? 3 : 2;
    const int nz = dim == 3 ? g->n[2] : 1;
    long eid = 0;
    for (int ck = 0; ck < nz; ck++)
        for (int cj = 0; cj < g->n[1]; cj++)
            for (int ci = 0; ci < g->n[0]; ci++) {
                int corner[8][3];
                const int nc = dim == 3 ? 8 : 4;
                for (int v = 0; v < nc; v++) {
                    const int *o = dim == 3 ? fet_h8[v] : fet_q4[v];
                    corner[v][0] = 2 * (ci + o[0]);
                    corner[v][1] = 2 * (cj + o[1]);
                    corner[v][2] = 2 * (ck + o[2]);
                }
                int nsub = 1, ncv = nc;
                const int *sub = NULL;
                if (t == FE_T3 || t == FE_T6) nsub = 2, ncv = 3, sub = &fet_tri[0][0];
                if (t == FE_TET4 || t == FE_TET10) nsub = 6, ncv = 4, sub = &fet_tet[0][0];
                for (int s = 0; s < nsub; s++) {
                    int cv[8];
                    for (int v = 0; v < ncv; v++) cv[v] = sub ? sub[s * ncv + v] : v;
                    long nodes[20];
                    int nn = 0;
                    for (int v = 0; v < ncv; v++) {
                        nodes[nn] = fet_node(m, g, dim, corner[cv[v]], corner[cv[v]], ctx);
                        if (nodes[nn++] < 0) return -1;
                    }
                    const int(*edges)[2] = NULL;
                    int ned = 0;
                    if (t == FE_Q8) edges = fet_q8e, ned = 4;
                    if (t == FE_T6) edges = fet_t6e, ned = 3;
                    if (t == FE_TET10) edges = fet_t10e, ned = 6;
                    if (t == FE_HEX20) edges = fet_h20e, ned = 12;
                    for (int e = 0; e < ned; e++) {
                        nodes[nn] = fet_node(m, g, dim, corner[cv[edges[e][0]]],
                                             corner[cv[edges[e][1]]], ctx);
                        if (nodes[nn++] < 0) return -1;
                    }
                    if (fe_model_add_element(m, ++eid, t, nodes, sec, ctx)) return -1;
                }
            }
    return eid;
}

#endif
