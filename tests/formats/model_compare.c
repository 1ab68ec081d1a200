/* Reads two files of one mesh (an .inp and a .msh written by gmsh) and
 * checks that they give the same model: node ids and coordinates, element
 * ids, types and connectivity in flexcms (Abaqus) order - mid-side nodes at
 * the middle of their edge - and, when the element types can be assembled,
 * the same K and M, entry by entry through the DOF maps.
 * Coordinates must agree to XTOL (relative), K and M to KTOL (relative to
 * their largest entry).
 * Usage: model_compare A ELSET_A B ELSET_B solid|truss XTOL KTOL */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "flexcms/fe.h"

static int fails;
#define CHECK(c, ...) do { if (!(c)) { fprintf(stderr, __VA_ARGS__); fputc('\n', stderr); \
                                       if (++fails > 20) goto done; } } while (0)

/* Abaqus edges of the mid-side nodes. */
static const int tet10_edges[6][2] = {{0, 1}, {1, 2}, {2, 0}, {0, 3}, {1, 3}, {2, 3}};
static const int hex20_edges[12][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6},
                                       {6, 7}, {7, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};

static fe_model *read(const char *path, const char *elset, int truss, fx_ctx *ctx)
{
    fe_group_assign a = {.elset = elset,
                         .material = {"STEEL", 2.1e11, 0.3, 7850},
                         .section = {.kind = truss ? FE_SEC_TRUSS : FE_SEC_SOLID, .area = 1e-4}};
    fe_read_opts o = {.dim = 3, .assign = &a, .nassign = 1};
    fe_model *m = NULL;
    if (fe_model_read(path, &o, &m, ctx)) {
        char buf[1200];
        fprintf(stderr, "%s\n", fx_status_format(fx_ctx_status(ctx), buf, sizeof buf));
        return NULL;
    }
    return m;
}

int main(int argc, char **argv)
{
    if (argc != 8) return 2;
    const int truss = !strcmp(argv[5], "truss");
    const double xtol = atof(argv[6]), ktol = atof(argv[7]);
    fx_ctx *ctx = fx_ctx_create();
    fe_model *a = read(argv[1], argv[2], truss, ctx), *b = read(argv[3], argv[4], truss, ctx);
    fe_system *sa = NULL, *sb = NULL;
    if (!a || !b) {
        fails++;
        goto done;
    }
    CHECK(fe_model_nnodes(a) == fe_model_nnodes(b), "nodes %zu vs %zu", fe_model_nnodes(a),
          fe_model_nnodes(b));
    CHECK(fe_model_nelements(a) == fe_model_nelements(b), "elements %zu vs %zu",
          fe_model_nelements(a), fe_model_nelements(b));
    for (size_t i = 0; i < fe_model_nnodes(a); i++) {
        const long id = fe_model_node_id(a, i), j = fe_model_node_index(b, id);
        CHECK(j >= 0, "node %ld missing from %s", id, argv[3]);
        const double *x = fe_model_node_xyz(a, i), *y = fe_model_node_xyz(b, (size_t)j);
        for (int c = 0; c < 3; c++)
            CHECK(fabs(x[c] - y[c]) <= xtol * (1 + fabs(x[c])), "node %ld coordinate %d: "
                  "%.17g vs %.17g", id, c, x[c], y[c]);
    }
    for (size_t e = 0; e < fe_model_nelements(a); e++) {
        fe_element_view u, v;
        fe_model_element(a, e, &u);
        const long k = fe_model_element_index(b, u.id);
        CHECK(k >= 0, "element %ld missing from %s", u.id, argv[3]);
        fe_model_element(b, (size_t)k, &v);
        CHECK(u.type == v.type, "element %ld: type %s vs %s", u.id, fe_elem_type_name(u.type),
              fe_elem_type_name(v.type));
        for (int n = 0; n < u.nnodes; n++)
            CHECK(u.nodes[n] == v.nodes[n], "element %ld node %d: %ld vs %ld", u.id, n,
                  u.nodes[n], v.nodes[n]);
        const int (*edges)[2] = u.type == FE_TET10 ? tet10_edges
                              : u.type == FE_HEX20 ? hex20_edges : NULL;
        const int first = u.type == FE_TET10 ? 4 : 8, ne = u.type == FE_TET10 ? 6 : 12;
        for (int k2 = 0; edges && k2 < ne; k2++) {
            const double *p = fe_model_node_xyz(b, (size_t)fe_model_node_index(b, v.nodes[first + k2]));
            const double *p0 = fe_model_node_xyz(b, (size_t)fe_model_node_index(b, v.nodes[edges[k2][0]]));
            const double *p1 = fe_model_node_xyz(b, (size_t)fe_model_node_index(b, v.nodes[edges[k2][1]]));
            for (int c = 0; c < 3; c++)
                CHECK(fabs(p[c] - 0.5 * (p0[c] + p1[c])) < 1e-12, "element %ld: node %d is "
                      "not the middle of edge %d-%d", u.id, first + k2, edges[k2][0],
                      edges[k2][1]);
        }
    }
    /* Same K and M, when the element library has these types. */
    fe_assemble_opts ao = {.mass = FE_MASS_CONSISTENT};
    if (fe_assemble(a, &ao, &sa, ctx)) {
        char buf[1200];
        fx_status_format(fx_ctx_status(ctx), buf, sizeof buf);
        if (strstr(buf, "not available")) {
            printf("K/M comparison skipped: %s\n", buf);
            goto done;
        }
        CHECK(0, "%s", buf);
    }
    if (fe_assemble(b, &ao, &sb, ctx)) {
        char buf[1200];
        CHECK(0, "%s", fx_status_format(fx_ctx_status(ctx), buf, sizeof buf));
    }
    const size_t n = fe_system_ndof(sa);
    CHECK(n == fe_system_ndof(sb), "DOFs %zu vs %zu", n, fe_system_ndof(sb));
    double errk = 0, errm = 0;
    const double nk = fx_sparse_maxabs(fe_system_K(sa)), nm = fx_sparse_maxabs(fe_system_M(sa));
    fx_idx *map = malloc(n * sizeof *map);
    for (size_t i = 0; i < n; i++) {
        map[i] = fe_system_find_dof(sb, fe_system_dof_node(sa, i), fe_system_dof_comp(sa, i));
        CHECK(map[i] >= 0, "DOF %zu missing", i);
    }
    for (int w = 0; w < 2; w++) {
        const cholmod_sparse *A = w ? fe_system_M(sa) : fe_system_K(sa);
        const cholmod_sparse *B = w ? fe_system_M(sb) : fe_system_K(sb);
        const fx_idx *Ap = A->p, *Ai = A->i;
        const double *Ax = A->x;
        double *err = w ? &errm : &errk;
        for (size_t j = 0; j < n; j++)
            for (fx_idx p = Ap[j]; p < Ap[j + 1]; p++)
                *err = fmax(*err, fabs(Ax[p] - fx_sparse_get(B, map[Ai[p]], map[j])));
        /* The same number of stored entries: no entry of B is missed. */
        CHECK(((const fx_idx *)A->p)[n] == ((const fx_idx *)B->p)[n], "stored entries differ");
    }
    free(map);
    printf("%zu DOFs: max |K_a - K_b| / max |K| = %.2e, M: %.2e\n", n, errk / nk, errm / nm);
    CHECK(errk <= ktol * nk && errm <= ktol * nm, "K or M differ");
done:
    fe_system_destroy(&sa, ctx);
    fe_system_destroy(&sb, ctx);
    fe_model_destroy(&a);
    fe_model_destroy(&b);
    fx_ctx_destroy(&ctx);
    printf("model_compare %s %s: %s\n", argv[1], argv[3], fails ? "FAIL" : "ok");
    return fails != 0;
}
