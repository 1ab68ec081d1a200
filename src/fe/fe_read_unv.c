/* I-DEAS universal files (.unv): datasets 2411 (nodes, double precision),
 * 2412 (elements) and 2467 / 2477 (groups).  Other datasets are skipped and
 * listed in one warning.
 *
 * As for gmsh meshes, the structural elements are those of the highest
 * dimension; groups become node sets (their nodes and the nodes of their
 * elements) and element sets (their elements of the highest dimension).
 * Quadratic elements are reordered from the I-DEAS order (corner and
 * mid-side nodes alternating around the element) to flexcms's. */
#include <ctype.h>
#include <stdlib.h>
#include <string.h>

#include "fe_read_impl.h"
#include "flexcms/io.h"

enum { UNV_MAXNN = 20 };

/* flexcms node k = I-DEAS node perm[k]. */
static const int perm_tri6[6] = {0, 2, 4, 1, 3, 5};
static const int perm_quad8[8] = {0, 2, 4, 6, 1, 3, 5, 7};
static const int perm_tet10[10] = {0, 2, 4, 9, 1, 3, 5, 6, 7, 8};
static const int perm_hex20[20] = {0, 2, 4, 6, 12, 14, 16, 18, 1, 3,
                                   5, 7, 13, 15, 17, 19, 8, 9, 10, 11};

typedef struct unv_shape {
    int nn, dim;
    const int *perm;
    int t2, t3;         /* flexcms type in a 2D / 3D model, -1: not there */
    const char *name;
} unv_shape;

/* FE descriptor id -> shape; families 4x..9x share the shape by last digit. */
static int shape_of(long d, unv_shape *s)
{
    static const unv_shape line = {2, 1, NULL, FE_BEAM2, FE_BEAM2, "linear beam"},
        tri3 = {3, 2, NULL, FE_T3, FE_S3, "linear triangle"},
        tri6 = {6, 2, perm_tri6, FE_T6, -1, "parabolic triangle"},
        quad4 = {4, 2, NULL, FE_Q4, FE_S4, "linear quadrilateral"},
        quad8 = {8, 2, perm_quad8, FE_Q8, FE_S8, "parabolic quadrilateral"},
        tet4 = {4, 3, NULL, -1, FE_TET4, "linear tetrahedron"},
        tet10 = {10, 3, perm_tet10, -1, FE_TET10, "parabolic tetrahedron"},
        hex8 = {8, 3, NULL, -1, FE_HEX8I, "linear brick"},
        hex20 = {20, 3, perm_hex20, -1, FE_HEX20, "parabolic brick"};
    if (d == 11 || d == 21 || d == 22) *s = line;
    else if (d >= 41 && d <= 95 && d % 10 == 1) *s = tri3;
    else if (d >= 41 && d <= 95 && d % 10 == 2) *s = tri6;
    else if (d >= 41 && d <= 95 && d % 10 == 4) *s = quad4;
    else if (d >= 41 && d <= 95 && d % 10 == 5) *s = quad8;
    else if (d == 111) *s = tet4;
    else if (d == 118) *s = tet10;
    else if (d == 115) *s = hex8;
    else if (d == 116) *s = hex20;
    else return 0;
    return 1;
}

typedef struct unv_elem {
    long id, desc;
    size_t conn;
    long line;
} unv_elem;

typedef struct unv_group {
    char name[80];
    size_t first, n;           /* members in the pool: type, id pairs */
    long line;
} unv_group;

typedef struct unv {
    const char *path;
    fx_ctx *ctx;
    fx_reader *r;
    char *line;
    long lineno;
    int pending;
    fe_model *m;
    unv_elem *el;
    size_t nel, capel;
    long *conn;
    size_t nconn, capconn;
    unv_group *grp;
    size_t ngrp, capgrp;
    long *mem;                 /* group members: (entity type, id) pairs */
    size_t nmem, capmem;
    fx_idmap *emap;            /* element id -> index in el */
    fe__ignored ignored;
} unv;

#define GROW(u, arr, cap, need) \
    fx_grow((void **)&(arr), &(cap), (need), sizeof *(arr), (u)->ctx)
#define FAIL(u, code, ...) FX_FAIL_IN((u)->ctx, (code), (u)->path, (u)->lineno, __VA_ARGS__)

/* Next line; 1, 0 at the end of the file. */
static int next(unv *u)
{
    if (u->pending) {
        u->pending = 0;
        return 1;
    }
    int got = fx_reader_next(u->r, &u->line, u->ctx);
    if (got == 1) u->lineno = fx_reader_lineno(u->r);
    return got;
}

static int is_delim(char *s)
{
    s = fe__trim(s);
    return !strcmp(s, "-1");
}

/* Up to max integers of the current line into v; returns the count or -1
 * when a field is not an integer. */
static int ints(unv *u, long *v, int max)
{
    int n = 0;
    char *s = u->line;
    while (n < max) {
        while (*s == ' ' || *s == '\t') s++;
        if (!*s) break;
        char *end;
        long x = strtol(s, &end, 10);
        if (end == s || (*end && *end != ' ' && *end != '\t')) return -1;
        v[n++] = x;
        s = end;
    }
    while (*s == ' ' || *s == '\t') s++;
    return *s ? -1 : n;
}

/* A data line of the dataset; an early "-1" or end of file is an error. */
static fx_code data(unv *u, const char *what)
{
    int got = next(u);
    if (got < 0) return (fx_code)got;
    if (got == 0 || is_delim(u->line))
        return FAIL(u, FX_EPARSE, "dataset ends early: expected %s", what);
    return FX_OK;
}

static fx_code read_nodes(unv *u)
{
    for (;;) {
        int got = next(u);
        if (got < 0) return (fx_code)got;
        if (got == 0) return FAIL(u, FX_EPARSE, "dataset 2411 has no closing -1");
        if (is_delim(u->line)) return FX_OK;
        long rec[4];
        if (ints(u, rec, 4) != 4)
            return FAIL(u, FX_EPARSE, "2411: expected 'node, export system, displacement "
                        "system, color' (4 integers)");
        const long id = rec[0];
        if (id <= 0) return FAIL(u, FX_EPARSE, "2411: node label %ld is not positive", id);
        if (fe_model_node_index(u->m, id) >= 0)
            return FAIL(u, FX_EPARSE, "2411: node %ld is defined twice", id);
        fx_code rc = data(u, "the coordinates of a node");
        if (rc) return rc;
        double x[3];
        char *s = u->line;
        for (int c = 0; c < 3; c++) {
            while (*s == ' ') s++;
            char tok[64];
            size_t n = 0;
            /* Fortran writes D exponents. */
            while (*s && *s != ' ' && n < sizeof tok - 1) {
                tok[n++] = (*s == 'D' || *s == 'd') ? 'E' : *s;
                s++;
            }
            tok[n] = '\0';
            if (!fx_parse_double(tok, &x[c]))
                return FAIL(u, FX_EPARSE, "2411: node %ld coordinate %d: expected a finite "
                            "number, got '%.40s'", id, c + 1, tok);
        }
        if (*fe__trim(s)) return FAIL(u, FX_EPARSE, "2411: node %ld: expected 3 coordinates",
                                      id);
        if (fe_model_add_node(u->m, id, x[0], x[1], x[2], u->ctx)) return fx_ctx_code(u->ctx);
    }
}

static fx_code read_elements(unv *u)
{
    for (;;) {
        int got = next(u);
        if (got < 0) return (fx_code)got;
        if (got == 0) return FAIL(u, FX_EPARSE, "dataset 2412 has no closing -1");
        if (is_delim(u->line)) return FX_OK;
        const long line = u->lineno;
        long rec[6];
        if (ints(u, rec, 6) != 6)
            return FAIL(u, FX_EPARSE, "2412: expected 'element, descriptor, physical, "
                        "material, color, nodes' (6 integers)");
        const long id = rec[0], desc = rec[1], nn = rec[5];
        unv_shape sh;
        fx_code rc;
        if (id <= 0) return FAIL(u, FX_EPARSE, "2412: element label %ld is not positive", id);
        if (!shape_of(desc, &sh))
            return FAIL(u, FX_EUNSUP, "2412: element %ld: FE descriptor %ld is not supported "
                        "(rods and beams 11 21 22, triangles and quadrilaterals 41..95, "
                        "tetrahedra 111 118, bricks 115 116)", id, desc);
        if (nn != sh.nn)
            return FAIL(u, FX_EPARSE, "2412: element %ld: a %s (descriptor %ld) has %d "
                        "nodes, the record says %ld", id, sh.name, desc, sh.nn, nn);
        /* Rods and beams carry an orientation record first. */
        if (sh.dim == 1 && (rc = data(u, "the beam orientation record"))) return rc;
        long nodes[UNV_MAXNN];
        int have = 0;
        while (have < sh.nn) {
            if ((rc = data(u, "element node labels"))) return rc;
            int n = ints(u, nodes + have, sh.nn - have);
            if (n <= 0)
                return FAIL(u, FX_EPARSE, "2412: element %ld: expected node labels (at most "
                            "8 per line, %d in all)", id, sh.nn);
            have += n;
        }
        for (int a = 0; a < sh.nn; a++)
            if (nodes[a] <= 0)
                return FAIL(u, FX_EPARSE, "2412: element %ld: node label %ld is not "
                            "positive", id, nodes[a]);
        rc = fx_idmap_put(u->emap, id, (long)u->nel, u->ctx);
        if (rc == FX_EINVAL) return FAIL(u, FX_EPARSE, "2412: element %ld is defined twice", id);
        if (rc || GROW(u, u->el, u->capel, u->nel + 1) ||
            GROW(u, u->conn, u->capconn, u->nconn + (size_t)sh.nn))
            return fx_ctx_code(u->ctx);
        u->el[u->nel++] = (unv_elem){id, desc, u->nconn, line};
        memcpy(u->conn + u->nconn, nodes, (size_t)sh.nn * sizeof *nodes);
        u->nconn += (size_t)sh.nn;
    }
}

static fx_code read_groups(unv *u, long dataset)
{
    for (;;) {
        int got = next(u);
        if (got < 0) return (fx_code)got;
        if (got == 0) return FAIL(u, FX_EPARSE, "dataset %ld has no closing -1", dataset);
        if (is_delim(u->line)) return FX_OK;
        long rec[8];
        if (ints(u, rec, 8) != 8)
            return FAIL(u, FX_EPARSE, "%ld: expected the group record (8 integers, the last "
                        "the number of entities)", dataset);
        const long n = rec[7], line = u->lineno;
        fx_code rc = data(u, "the group name");
        if (rc) return rc;
        char *name = fe__trim(u->line);
        if (!*name || strlen(name) >= sizeof u->grp->name)
            return FAIL(u, FX_EPARSE, "%ld: expected a group name of 1..79 characters",
                        dataset);
        /* Two entities per line of 4 integers each. */
        if (n < 0 || n > 100000000L)
            return FAIL(u, FX_EPARSE, "%ld: group '%s' declares %ld entities", dataset, name,
                        n);
        if (GROW(u, u->grp, u->capgrp, u->ngrp + 1)) return fx_ctx_code(u->ctx);
        unv_group *g = &u->grp[u->ngrp++];
        snprintf(g->name, sizeof g->name, "%s", name);
        g->first = u->nmem / 2;
        g->n = 0;
        g->line = line;
        while (g->n < (size_t)n) {
            if ((rc = data(u, "group entities"))) return rc;
            long v[8];
            int k = ints(u, v, 8);
            if (k != 4 && k != 8)
                return FAIL(u, FX_EPARSE, "%ld: group '%s': expected 'type, tag, 0, 0' once "
                            "or twice per line", dataset, g->name);
            for (int j = 0; j < k && g->n < (size_t)n; j += 4) {
                if (GROW(u, u->mem, u->capmem, u->nmem + 2)) return fx_ctx_code(u->ctx);
                u->mem[u->nmem++] = v[j];
                u->mem[u->nmem++] = v[j + 1];
                g->n++;
            }
        }
    }
}

static fx_code skip_dataset(unv *u, long dataset)
{
    char what[32];
    snprintf(what, sizeof what, "dataset %ld", dataset);
    fx_code rc = fe__ignored_add(&u->ignored, what, 0, u->lineno, u->ctx);
    if (rc) return rc;
    for (;;) {
        int got = next(u);
        if (got < 0) return (fx_code)got;
        if (got == 0) return FAIL(u, FX_EPARSE, "dataset %ld has no closing -1", dataset);
        if (is_delim(u->line)) return FX_OK;
    }
}

static fx_code build(unv *u, const fe_read_opts *opts)
{
    fe_model *m = u->m;
    int top = 0;
    unv_shape sh;
    for (size_t i = 0; i < u->nel; i++)
        if (shape_of(u->el[i].desc, &sh) && sh.dim > top) top = sh.dim;
    if (!top) return FX_FAIL_IN(u->ctx, FX_EPARSE, u->path, 0, "no elements (dataset 2412)");
    int dim = opts && opts->dim ? opts->dim : top == 3 ? 3 : 0;
    if (!dim)
        return FX_FAIL_IN(u->ctx, FX_EINVAL, u->path, 0, "a %s mesh: give the model "
                          "dimension (2: plane elements / planar frame, 3: shells / 3D "
                          "frame)", top == 2 ? "surface" : "line");
    if (dim == 2 && top == 3)
        return FX_FAIL_IN(u->ctx, FX_EINVAL, u->path, 0, "a volume mesh cannot be planar");
    /* Line elements of groups given a truss section become trusses. */
    unsigned char *truss = fx_calloc(u->ctx, u->nel + 1, 1);
    if (!truss) return fx_ctx_code(u->ctx);
    for (size_t g = 0; g < u->ngrp && opts; g++)
        for (size_t a = 0; a < opts->nassign; a++)
            if (!strcmp(opts->assign[a].elset, u->grp[g].name) &&
                opts->assign[a].section.kind == FE_SEC_TRUSS)
                for (size_t k = 0; k < u->grp[g].n; k++) {
                    const long *mem = u->mem + 2 * (u->grp[g].first + k);
                    long i = mem[0] == 8 ? fx_idmap_get(u->emap, mem[1]) : -1;
                    if (i >= 0) truss[i] = 1;
                }
    long nodes[UNV_MAXNN];
    fx_code rc = FX_OK;
    for (size_t i = 0; i < u->nel && !rc; i++) {
        const unv_elem *e = &u->el[i];
        shape_of(e->desc, &sh);
        const long *cn = u->conn + e->conn;
        for (int a = 0; a < sh.nn && !rc; a++)
            if (fe_model_node_index(m, cn[a]) < 0)
                rc = FX_FAIL_IN(u->ctx, FX_EPARSE, u->path, e->line, "2412: element %ld: "
                                "node %ld is not defined (dataset 2411)", e->id, cn[a]);
        if (rc || sh.dim != top) continue;
        int t = dim == 2 ? sh.t2 : sh.t3;
        if (t == FE_BEAM2 && truss[i]) t = FE_TRUSS2;
        if (t < 0)
            rc = FX_FAIL_IN(u->ctx, FX_EUNSUP, u->path, e->line, "2412: element %ld: a %s "
                            "is not supported in a %dD model", e->id, sh.name, dim);
        for (int a = 0; a < sh.nn && !rc; a++) nodes[a] = cn[sh.perm ? sh.perm[a] : a];
        if (!rc && fe_model_add_element(m, e->id, (fe_elem_type)t, nodes, -1, u->ctx))
            rc = fx_ctx_code(u->ctx);
    }
    free(truss);
    if (rc) return rc;
    for (size_t g = 0; g < u->ngrp; g++) {
        const unv_group *gr = &u->grp[g];
        for (size_t k = 0; k < gr->n; k++) {
            const long type = u->mem[2 * (gr->first + k)], id = u->mem[2 * (gr->first + k) + 1];
            if (type == 7) {
                if (fe_model_node_index(m, id) < 0)
                    return FX_FAIL_IN(u->ctx, FX_EPARSE, u->path, gr->line, "group '%s': "
                                      "node %ld is not defined", gr->name, id);
                rc = fe_model_add_nset(m, gr->name, &id, 1, u->ctx);
            } else if (type == 8) {
                long k2 = fx_idmap_get(u->emap, id);
                if (k2 < 0)
                    return FX_FAIL_IN(u->ctx, FX_EPARSE, u->path, gr->line, "group '%s': "
                                      "element %ld is not defined", gr->name, id);
                shape_of(u->el[k2].desc, &sh);
                rc = fe_model_add_nset(m, gr->name, u->conn + u->el[k2].conn, (size_t)sh.nn,
                                       u->ctx);
                if (!rc && sh.dim == top) rc = fe_model_add_elset(m, gr->name, &id, 1, u->ctx);
            } else {
                char what[64];
                snprintf(what, sizeof what, "group entities of type %ld", type);
                rc = fe__ignored_add(&u->ignored, what, 0, gr->line, u->ctx);
            }
            if (rc) return rc;
        }
    }
    fe__model_unique_nsets(m);
    return dim == 2 ? fe__model_set_planar(m, u->ctx) : FX_OK;
}

fx_code fe_model_read_unv(const char *path, const fe_read_opts *opts, fe_model **out,
                          fx_ctx *ctx)
{
    unv u = {.path = path, .ctx = ctx};
    fx_code rc;
    if ((rc = fe__check_regular(path, ctx)) || (rc = fx_reader_open(&u.r, path, ctx)) ||
        (rc = fe_model_create(&u.m, 3, ctx)) ||
        (rc = fx_idmap_create(&u.emap, 1024, ctx)))
        goto done;
    fe_model_set_source(u.m, path);
    int got, have_nodes = 0, have_elements = 0, ndatasets = 0;
    while ((got = next(&u)) == 1) {
        if (!*fe__trim(u.line)) continue;
        if (!is_delim(u.line)) {
            rc = FAIL(&u, FX_EPARSE, "expected '-1' opening a dataset, got \"%.40s\"", u.line);
            goto done;
        }
        if ((got = next(&u)) != 1) {
            if (got < 0) rc = (fx_code)got;
            else rc = FAIL(&u, FX_EPARSE, "a '-1' without a dataset number");
            goto done;
        }
        long ds[2];
        int n = ints(&u, ds, 2);
        if (n < 1 || ds[0] <= 0) {
            rc = FAIL(&u, FX_EPARSE, "expected a dataset number, got \"%.40s\"", u.line);
            goto done;
        }
        ndatasets++;
        switch (ds[0]) {
        case 2411: have_nodes = 1; rc = read_nodes(&u); break;
        case 2412: have_elements = 1; rc = read_elements(&u); break;
        case 2467: case 2477: rc = read_groups(&u, ds[0]); break;
        case 781: case 15:
            rc = FAIL(&u, FX_EUNSUP, "dataset %ld (single-precision nodes) is not supported: "
                      "export nodes as dataset 2411", ds[0]);
            break;
        default: rc = skip_dataset(&u, ds[0]);
        }
        if (rc) goto done;
    }
    if (got < 0) {
        rc = (fx_code)got;
        goto done;
    }
    if (!ndatasets || !have_nodes || !have_elements) {
        rc = FX_FAIL_IN(ctx, FX_EPARSE, path, u.lineno + 1, "%s: expected datasets 2411 "
                        "(nodes) and 2412 (elements)", ndatasets ? "missing datasets"
                                                                 : "empty file");
        goto done;
    }
    if ((rc = build(&u, opts))) goto done;
    const char *files[1] = {path};
    fe__ignored_warn(&u.ignored, files, ctx);
    if ((rc = fe__read_finish(u.m, opts, NULL, NULL, ctx))) goto done;
    *out = u.m;
    u.m = NULL;
done:
    fx_reader_close(&u.r);
    fe_model_destroy(&u.m);
    free(u.el);
    free(u.conn);
    free(u.grp);
    free(u.mem);
    fx_idmap_destroy(&u.emap);
    fe__ignored_free(&u.ignored);
    return rc;
}
