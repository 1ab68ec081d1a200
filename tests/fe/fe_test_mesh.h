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
/* Wedges of a cell: two, split along the 0-2-6-4 diagonal plane. */
static const int fet_wed[2][6] = {{0, 1, 2, 4, 5, 6}, {0, 2, 3, 4, 6, 7}};
/* Mid-side nodes: corner pairs of the quadratic elements (Abaqus order). */
static const int fet_q8e[4][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}};
static const int fet_t6e[3][2] = {{0, 1}, {1, 2}, {2, 0}};
static const int fet_t10e[6][2] = {{0, 1}, {1, 2}, {2, 0}, {0, 3}, {1, 3}, {2, 3}};
static const int fet_w15e[9][2] = {{0, 1}, {1, 2}, {2, 0}, {3, 4}, {4, 5},
                                   {5, 3}, {0, 3}, {1, 4}, {2, 5}};
static const int fet_h20e[12][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6},
                                    {6, 7}, {7, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};

/* Meshes the grid with elements of type t and section sec; returns the
 * number of elements, -1 on failure.  as: the type the elements get (a
 * shell with the topology of t), or t itself. */
static inline long fet_mesh_as(fe_model *m, const fet_grid *g, fe_elem_type t,
                               fe_elem_type as, int sec, fx_ctx *ctx)
{
    const int solid = t == FE_TET4 || t == FE_TET10 || t == FE_HEX8 || t == FE_HEX20 ||
                      t == FE_WEDGE6 || t == FE_WEDGE15;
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
                if (t == FE_WEDGE6 || t == FE_WEDGE15) nsub = 2, ncv = 6, sub = &fet_wed[0][0];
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
                    if (t == FE_WEDGE15) edges = fet_w15e, ned = 9;
                    for (int e = 0; e < ned; e++) {
                        nodes[nn] = fet_node(m, g, dim, corner[cv[edges[e][0]]],
                                             corner[cv[edges[e][1]]], ctx);
                        if (nodes[nn++] < 0) return -1;
                    }
                    if (fe_model_add_element(m, ++eid, as, nodes, sec, ctx)) return -1;
                }
            }
    return eid;
}

static inline long fet_mesh(fe_model *m, const fet_grid *g, fe_elem_type t, int sec,
                            fx_ctx *ctx)
{
    return fet_mesh_as(m, g, t, t, sec, ctx);
}

/* A shell mesh: the plane topology of t (T3, Q4, Q8) as shell type as, on
 * the grid mapped by map(x_plane) -> x (NULL: the plane z = 0). */
typedef void (*fet_map)(const double *in, double *out);
static inline fe_model *fet_shell_model(const fet_grid *g, fe_elem_type t, fe_elem_type as,
                                        const fe_material *mat, double thickness,
                                        fet_map map, fx_ctx *ctx)
{
    fe_model *flat = NULL, *m = NULL;
    int im, is;
    fe_section sec = {.name = "shell", .kind = FE_SEC_SHELL, .thickness = thickness};
    if (fe_model_create(&flat, 3, ctx) || fe_model_create(&m, 3, ctx) ||
        fe_model_add_material(m, mat, &im, ctx))
        goto fail;
    sec.material = im;
    if (fe_model_add_section(m, &sec, &is, ctx) || fet_mesh_as(flat, g, t, as, is, ctx) < 0)
        goto fail;
    for (size_t i = 0; i < fe_model_nnodes(flat); i++) {
        const double *x = fe_model_node_xyz(flat, i);
        double y[3] = {x[0], x[1], x[2]};
        if (map) map(x, y);
        if (fe_model_add_node(m, fe_model_node_id(flat, i), y[0], y[1], y[2], ctx)) goto fail;
    }
    for (size_t e = 0; e < fe_model_nelements(flat); e++) {
        fe_element_view v;
        fe_model_element(flat, e, &v);
        if (fe_model_add_element(m, v.id, v.type, v.nodes, is, ctx)) goto fail;
    }
    fe_model_destroy(&flat);
    return m;
fail:
    fe_model_destroy(&flat);
    fe_model_destroy(&m);
    return NULL;
}

/* A thin-walled rectangular box tube of shells along x from 0 to L, section
 * by x hz (mid-line), nx elements along and ny, nz across the sides of
 * length by, bz; quadratic = S8, else S4.  Node ids 1 + i + (2nx+1) k, the
 * perimeter index k periodic. */
static inline void fet_box_point(double by, double bz, double s, double *y, double *z)
{
    const double P[4] = {by, bz, by, bz};
    int side = 0;
    while (side < 3 && s > P[side]) s -= P[side++];
    switch (side) {
    case 0: *y = -by / 2 + s; *z = -bz / 2; break;
    case 1: *y = by / 2; *z = -bz / 2 + s; break;
    case 2: *y = by / 2 - s; *z = bz / 2; break;
    default: *y = -by / 2; *z = bz / 2 - s; break;
    }
}

static inline fe_model *fet_box_model(double L, double by, double bz, double t, int nx,
                                      int ny, int nz, int quadratic, const fe_material *mat,
                                      fx_ctx *ctx)
{
    fe_model *m = NULL;
    int im, is;
    fe_section sec = {.name = "wall", .kind = FE_SEC_SHELL, .thickness = t};
    if (fe_model_create(&m, 3, ctx) || fe_model_add_material(m, mat, &im, ctx)) goto fail;
    sec.material = im;
    if (fe_model_add_section(m, &sec, &is, ctx)) goto fail;
    const int np = 2 * (ny + nz), nr = 2 * np, nxr = 2 * nx + 1;
    /* perimeter coordinate of refined index k */
    for (int k = 0; k < nr; k++) {
        const int side = (k / 2) < ny ? 0 : (k / 2) < ny + nz ? 1 : (k / 2) < 2 * ny + nz ? 2 : 3;
        const int before = side == 0 ? 0 : side == 1 ? ny : side == 2 ? ny + nz : 2 * ny + nz;
        const double h = side % 2 == 0 ? by / ny : bz / nz;
        const double start = side == 0 ? 0 : side == 1 ? by : side == 2 ? by + bz : 2 * by + bz;
        const double sk = start + h * (k - 2 * before) / 2.0;
        double y, z;
        fet_box_point(by, bz, sk, &y, &z);
        for (int i = 0; i < nxr; i++) {
            if (!quadratic && (i % 2 || k % 2)) continue;
            if (quadratic && i % 2 && k % 2) continue;
            if (fe_model_add_node(m, 1 + i + (long)nxr * k, L * i / (2.0 * nx), y, z, ctx))
                goto fail;
        }
    }
    long eid = 0;
    for (int c = 0; c < np; c++)
        for (int i = 0; i < nx; i++) {
            const int k0 = 2 * c, k1 = (2 * c + 1) % nr, k2 = (2 * c + 2) % nr;
            const int i0 = 2 * i, i1 = 2 * i + 1, i2 = 2 * i + 2;
#define ID(ii, kk) (1 + (ii) + (long)nxr * (kk))
            const long nodes[8] = {ID(i0, k0), ID(i2, k0), ID(i2, k2), ID(i0, k2),
                                   ID(i1, k0), ID(i2, k1), ID(i1, k2), ID(i0, k1)};
#undef ID
            if (fe_model_add_element(m, ++eid, quadratic ? FE_S8 : FE_S4, nodes, is, ctx))
                goto fail;
        }
    return m;
fail:
    fe_model_destroy(&m);
    return NULL;
}

#endif
