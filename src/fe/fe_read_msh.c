/* gmsh meshes (.msh), format versions 2.2 and 4.1, ASCII and binary.
 *
 * The structural elements are those of the highest dimension in the file
 * (volumes of a volume mesh, surfaces of a surface mesh, lines of a line
 * mesh); lower-dimensional elements only carry their physical groups' nodes.
 * Every physical group becomes a node set, and for the highest dimension an
 * element set too, named by its physical name (or its number).  Element node
 * order is permuted to flexcms's (Abaqus) order.
 *
 * The whole file is read into memory; every count a header declares is
 * checked against the bytes left before anything is sized by it.  Errors
 * give the line in ASCII files and the byte offset in binary ones. */
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "fe_read_impl.h"
#include "flexcms/io.h"

/* Node count and dimension of the gmsh element types 1..31. */
static const struct { int nn, dim; const char *name; } gtypes[32] = {
    [1] = {2, 1, "2-node line"},        [2] = {3, 2, "3-node triangle"},
    [3] = {4, 2, "4-node quadrangle"},  [4] = {4, 3, "4-node tetrahedron"},
    [5] = {8, 3, "8-node hexahedron"},  [6] = {6, 3, "6-node prism"},
    [7] = {5, 3, "5-node pyramid"},     [8] = {3, 1, "3-node line"},
    [9] = {6, 2, "6-node triangle"},    [10] = {9, 2, "9-node quadrangle"},
    [11] = {10, 3, "10-node tetrahedron"}, [12] = {27, 3, "27-node hexahedron"},
    [13] = {18, 3, "18-node prism"},    [14] = {14, 3, "14-node pyramid"},
    [15] = {1, 0, "point"},             [16] = {8, 2, "8-node quadrangle"},
    [17] = {20, 3, "20-node hexahedron"}, [18] = {15, 3, "15-node prism"},
    [19] = {13, 3, "13-node pyramid"},  [20] = {9, 2, "9-node triangle"},
    [21] = {10, 2, "10-node triangle"}, [22] = {12, 2, "12-node triangle"},
    [23] = {15, 2, "15-node triangle"}, [24] = {15, 2, "15-node triangle"},
    [25] = {21, 2, "21-node triangle"}, [26] = {4, 1, "4-node line"},
    [27] = {5, 1, "5-node line"},       [28] = {6, 1, "6-node line"},
    [29] = {20, 3, "20-node tetrahedron"}, [30] = {35, 3, "35-node tetrahedron"},
    [31] = {56, 3, "56-node tetrahedron"},
};
enum { MSH_MAXNN = 56, MSH_MAXTAGS = 64 };

/* flexcms node k = gmsh node perm[k] (only where the orders differ). */
static const int perm_tet10[10] = {0, 1, 2, 3, 4, 5, 6, 7, 9, 8};
static const int perm_hex20[20] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 11,
                                   13, 9, 16, 18, 19, 17, 10, 12, 14, 15};

typedef struct msh_elem {
    long id;
    int type, entity_dim, entity;
    size_t conn;              /* first node in conn pool */
    size_t phys, nphys;       /* physical tags in the tag pool */
    size_t where;             /* line or byte offset, for messages */
    long same_as;             /* msh 2: index of an identical earlier element */
} msh_elem;

typedef struct msh_phys { int dim, tag; char *name; } msh_phys;   /* name: any length */
typedef struct msh_entity { int dim, tag; size_t phys, nphys; } msh_entity;

typedef struct msh {
    const char *path;
    fx_ctx *ctx;
    char *buf;
    size_t len, pos;
    int binary, v4;
    fe_model *m;
    msh_phys *phys;
    size_t nphys, capphys;
    msh_entity *ent;
    size_t nent, capent;
    int *tags;                 /* pool of physical tags */
    size_t ntags, captags;
    msh_elem *el;
    size_t nel, capel;
    long *conn;
    size_t nconn, capconn;
    fe__ignored ignored;
} msh;

#define GROW(g, arr, cap, need) \
    fx_grow((void **)&(arr), &(cap), (need), sizeof *(arr), (g)->ctx)

/* Line of byte offset pos (ASCII files). */
static long line_of(const msh *g, size_t pos)
{
    long line = 1;
    for (size_t i = 0; i < pos && i < g->len; i++) line += g->buf[i] == '\n';
    return line;
}

static fx_code fail_at(msh *g, size_t pos, fx_code code, const char *fmt, ...)
    FX_PRINTF(4, 5);
static fx_code fail_at(msh *g, size_t pos, fx_code code, const char *fmt, ...)
{
    char msg[600];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    if (g->binary)
        return fx_fail_at(g->ctx, code, __FILE__, __LINE__, g->path, (long)pos, 1, "%s", msg);
    return fx_fail_at(g->ctx, code, __FILE__, __LINE__, g->path, line_of(g, pos), 0, "%s", msg);
}

/* ---- ASCII tokens ----------------------------------------------------- */
static void skip_space(msh *g)
{
    while (g->pos < g->len && (g->buf[g->pos] == ' ' || g->buf[g->pos] == '\t' ||
                               g->buf[g->pos] == '\n' || g->buf[g->pos] == '\r'))
        g->pos++;
}

/* Where the next value starts (blanks are data in binary sections). */
static size_t mark(msh *g)
{
    if (!g->binary) skip_space(g);
    return g->pos;
}

/* Next whitespace-separated token into tok (NUL-terminated); 0 at the end. */
static int token(msh *g, char *tok, size_t size, size_t *start)
{
    skip_space(g);
    *start = g->pos;
    size_t n = 0;
    while (g->pos < g->len && !strchr(" \t\r\n", g->buf[g->pos])) {
        if (n + 1 < size) tok[n++] = g->buf[g->pos];
        g->pos++;
    }
    tok[n] = '\0';
    return g->pos > *start;
}

static fx_code get_long(msh *g, const char *what, long *out)
{
    char tok[64];
    size_t at;
    if (!token(g, tok, sizeof tok, &at))
        return fail_at(g, at, FX_EPARSE, "unexpected end of file: expected %s", what);
    if (!fx_parse_long(tok, out))
        return fail_at(g, at, FX_EPARSE, "expected %s (an integer), got '%.40s'", what, tok);
    return FX_OK;
}

static fx_code get_double(msh *g, const char *what, double *out)
{
    char tok[64];
    size_t at;
    if (!token(g, tok, sizeof tok, &at))
        return fail_at(g, at, FX_EPARSE, "unexpected end of file: expected %s", what);
    if (!fx_parse_double(tok, out))
        return fail_at(g, at, FX_EPARSE, "expected %s (a finite number), got '%.40s'", what,
                       tok);
    return FX_OK;
}

/* A non-negative count that the rest of the file can hold, min_bytes per
 * item at least. */
static fx_code check_count(msh *g, size_t at, long long v, size_t min_bytes, const char *what)
{
    if (v < 0 || (unsigned long long)v > (g->len - g->pos) / min_bytes + 1)
        return fail_at(g, at, FX_EPARSE, "%s %lld: negative, or more than the %zu bytes "
                       "left in the file can hold", what, v, g->len - g->pos);
    return FX_OK;
}

static fx_code get_count(msh *g, const char *what, size_t min_bytes, size_t *out)
{
    skip_space(g);
    size_t at = g->pos;
    long v;
    fx_code rc = get_long(g, what, &v);
    if (rc) return rc;
    if ((rc = check_count(g, at, v, min_bytes, what))) return rc;
    *out = (size_t)v;
    return FX_OK;
}

/* ---- binary values ------------------------------------------------------ */
static fx_code need(msh *g, size_t n, const char *what)
{
    if (g->len - g->pos < n)
        return fail_at(g, g->pos, FX_EPARSE, "truncated: expected %s (%zu bytes), the file "
                       "ends %zu bytes later", what, n, g->len - g->pos);
    return FX_OK;
}

static fx_code bin_int(msh *g, const char *what, int *out)
{
    fx_code rc = need(g, 4, what);
    if (rc) return rc;
    int32_t v;
    memcpy(&v, g->buf + g->pos, 4);
    g->pos += 4;
    *out = v;
    return FX_OK;
}

static fx_code bin_size(msh *g, const char *what, unsigned long long *out)
{
    fx_code rc = need(g, 8, what);
    if (rc) return rc;
    uint64_t v;
    memcpy(&v, g->buf + g->pos, 8);
    g->pos += 8;
    *out = v;
    return FX_OK;
}

static fx_code bin_double(msh *g, const char *what, double *out)
{
    fx_code rc = need(g, 8, what);
    if (rc) return rc;
    memcpy(out, g->buf + g->pos, 8);
    g->pos += 8;
    if (!isfinite(*out))
        return fail_at(g, g->pos - 8, FX_EPARSE, "%s is not a finite number", what);
    return FX_OK;
}

/* A binary count (size_t in 4.1) checked against the bytes left. */
static fx_code bin_count(msh *g, const char *what, size_t min_bytes, size_t *out)
{
    size_t at = g->pos;
    unsigned long long v;
    fx_code rc = bin_size(g, what, &v);
    if (rc) return rc;
    if (v > (g->len - g->pos) / min_bytes + 1)
        return fail_at(g, at, FX_EPARSE, "%s %llu: more than the %zu bytes left in the "
                       "file can hold", what, v, g->len - g->pos);
    *out = (size_t)v;
    return FX_OK;
}

/* Integer read in either encoding: ASCII long, or binary int / size_t. */
static fx_code any_int(msh *g, int wide, const char *what, long *out)
{
    if (!g->binary) return get_long(g, what, out);
    if (wide) {
        unsigned long long v;
        fx_code rc = bin_size(g, what, &v);
        if (rc) return rc;
        if (v > (unsigned long long)LONG_MAX)
            return fail_at(g, g->pos - 8, FX_EPARSE, "%s %llu is too large", what, v);
        *out = (long)v;
        return FX_OK;
    }
    int v = 0;
    fx_code rc = bin_int(g, what, &v);
    *out = v;
    return rc;
}

static fx_code any_double(msh *g, const char *what, double *out)
{
    return g->binary ? bin_double(g, what, out) : get_double(g, what, out);
}

/* ---- sections ------------------------------------------------------------ */
/* Expects "$End<name>" next (after optional whitespace). */
static fx_code end_section(msh *g, const char *name)
{
    char want[64], tok[64];
    size_t at;
    snprintf(want, sizeof want, "$End%s", name);
    if (!token(g, tok, sizeof tok, &at) || strcmp(tok, want))
        return fail_at(g, at, FX_EPARSE, "expected '%s', got '%.40s'", want,
                       at < g->len ? tok : "end of file");
    return FX_OK;
}

static fx_code read_format(msh *g)
{
    char tok[64];
    size_t at;
    if (!token(g, tok, sizeof tok, &at))
        return fail_at(g, at, FX_EPARSE, "truncated $MeshFormat");
    if (!strcmp(tok, "2.2") || !strcmp(tok, "2.1") || !strcmp(tok, "2")) g->v4 = 0;
    else if (!strcmp(tok, "4.1")) g->v4 = 1;
    else
        return fail_at(g, at, FX_EUNSUP, "gmsh format version '%.20s': expected 2.2 or 4.1 "
                       "(gmsh -format msh22 or msh41)", tok);
    long ft, ds;
    fx_code rc;
    if ((rc = get_long(g, "the file type (0 ASCII, 1 binary)", &ft)) ||
        (rc = get_long(g, "the data size", &ds)))
        return rc;
    if ((ft != 0 && ft != 1) || ds != 8)
        return fail_at(g, g->pos, FX_EUNSUP, "file type %ld, data size %ld: expected 0 or 1, "
                       "and 8", ft, ds);
    g->binary = (int)ft;
    if (g->binary) {
        /* One newline, then the int 1 in the writer's byte order. */
        if (g->pos < g->len && g->buf[g->pos] == '\r') g->pos++;
        if (g->pos < g->len && g->buf[g->pos] == '\n') g->pos++;
        int one;
        if ((rc = bin_int(g, "the byte-order mark", &one))) return rc;
        if (one != 1)
            return fail_at(g, g->pos - 4, FX_EUNSUP, "binary file of the other byte order "
                           "(or corrupt header): read %d, expected 1", one);
    }
    return end_section(g, "MeshFormat");
}

static fx_code read_physical_names(msh *g)
{
    size_t n;
    fx_code rc = get_count(g, "the number of physical names", 6, &n);
    if (rc) return rc;
    for (size_t k = 0; k < n; k++) {
        long dim, tag;
        if ((rc = get_long(g, "a physical dimension", &dim)) ||
            (rc = get_long(g, "a physical tag", &tag)))
            return rc;
        skip_space(g);
        size_t at = g->pos;
        if (g->pos >= g->len || g->buf[g->pos] != '"')
            return fail_at(g, at, FX_EPARSE, "expected a quoted physical name");
        const char *s = g->buf + ++g->pos, *e = memchr(s, '"', g->len - g->pos);
        const char *nl = memchr(s, '\n', g->len - g->pos);
        if (!e || (nl && nl < e))
            return fail_at(g, at, FX_EPARSE, "physical name without its closing quote");
        if (dim < 0 || dim > 3 || e == s)
            return fail_at(g, at, FX_EPARSE, "physical name: expected dimension 0..3 and "
                           "a name of one or more characters");
        for (size_t i = 0; i < g->nphys; i++)
            if (g->phys[i].dim == dim && g->phys[i].tag == tag)
                return fail_at(g, at, FX_EPARSE, "physical group %ld of dimension %ld is "
                               "named twice", tag, dim);
        char *name = fx_malloc(g->ctx, (size_t)(e - s) + 1, 1);
        if (!name || GROW(g, g->phys, g->capphys, g->nphys + 1)) {
            free(name);
            return fx_ctx_code(g->ctx);
        }
        memcpy(name, s, (size_t)(e - s));
        name[e - s] = '\0';
        msh_phys *p = &g->phys[g->nphys++];
        p->dim = (int)dim;
        p->tag = (int)tag;
        p->name = name;
        g->pos = (size_t)(e + 1 - g->buf);
    }
    return end_section(g, "PhysicalNames");
}

/* $Entities (4.1): the physical tags of each entity. */
static fx_code read_entities(msh *g)
{
    size_t count[4];
    fx_code rc;
    for (int d = 0; d < 4; d++) {
        if (g->binary) rc = bin_count(g, "an entity count", 8, &count[d]);
        else rc = get_count(g, "an entity count", 2, &count[d]);
        if (rc) return rc;
    }
    for (int d = 0; d < 4; d++)
        for (size_t k = 0; k < count[d]; k++) {
            long tag, v;
            double box;
            size_t np, nb;
            if ((rc = any_int(g, 0, "an entity tag", &tag))) return rc;
            for (int c = 0; c < (d ? 6 : 3); c++)
                if ((rc = any_double(g, "an entity bounding box", &box))) return rc;
            rc = g->binary ? bin_count(g, "physical tags", 4, &np)
                           : get_count(g, "physical tags", 2, &np);
            if (rc) return rc;
            if (np > MSH_MAXTAGS)
                return fail_at(g, g->pos, FX_EPARSE, "entity %ld has %zu physical tags "
                               "(more than %d)", tag, np, MSH_MAXTAGS);
            if (GROW(g, g->ent, g->capent, g->nent + 1) ||
                GROW(g, g->tags, g->captags, g->ntags + np))
                return fx_ctx_code(g->ctx);
            g->ent[g->nent++] = (msh_entity){d, (int)tag, g->ntags, np};
            for (size_t i = 0; i < np; i++) {
                if ((rc = any_int(g, 0, "a physical tag", &v))) return rc;
                g->tags[g->ntags++] = (int)(v < 0 ? -v : v);
            }
            if (d > 0) {
                rc = g->binary ? bin_count(g, "bounding entities", 4, &nb)
                               : get_count(g, "bounding entities", 2, &nb);
                if (rc) return rc;
                for (size_t i = 0; i < nb; i++)
                    if ((rc = any_int(g, 0, "a bounding entity", &v))) return rc;
            }
        }
    return end_section(g, "Entities");
}

static fx_code add_node(msh *g, size_t at, long id, const double x[3])
{
    if (id <= 0) return fail_at(g, at, FX_EPARSE, "node tag %ld is not positive", id);
    if (fe_model_node_index(g->m, id) >= 0)
        return fail_at(g, at, FX_EPARSE, "node %ld is defined twice", id);
    return fe_model_add_node(g->m, id, x[0], x[1], x[2], g->ctx);
}

static fx_code read_nodes(msh *g)
{
    fx_code rc;
    double x[3];
    long id;
    if (!g->v4) {
        size_t n;
        if ((rc = get_count(g, "the number of nodes", g->binary ? 28 : 8, &n))) return rc;
        if (g->binary && g->pos < g->len && g->buf[g->pos] == '\r') g->pos++;
        if (g->binary && g->pos < g->len && g->buf[g->pos] == '\n') g->pos++;
        for (size_t k = 0; k < n; k++) {
            size_t at = mark(g);
            if ((rc = any_int(g, 0, "a node tag", &id))) return rc;
            for (int c = 0; c < 3; c++)
                if ((rc = any_double(g, "a node coordinate", &x[c]))) return rc;
            if ((rc = add_node(g, at, id, x))) return rc;
        }
        return end_section(g, "Nodes");
    }
    size_t nblocks, nnodes, total = 0;
    long minmax;
    if (g->binary) {
        if ((rc = bin_count(g, "node blocks", 16, &nblocks)) ||
            (rc = bin_count(g, "nodes", 32, &nnodes)) ||
            (rc = any_int(g, 1, "the smallest node tag", &minmax)) ||
            (rc = any_int(g, 1, "the largest node tag", &minmax)))
            return rc;
    } else if ((rc = get_count(g, "node blocks", 8, &nblocks)) ||
               (rc = get_count(g, "nodes", 8, &nnodes)) ||
               (rc = get_long(g, "the smallest node tag", &minmax)) ||
               (rc = get_long(g, "the largest node tag", &minmax))) {
        return rc;
    }
    long *ids = NULL;
    size_t capids = 0;
    for (size_t b = 0; b < nblocks; b++) {
        long edim, etag, param;
        size_t n;
        if ((rc = any_int(g, 0, "an entity dimension", &edim)) ||
            (rc = any_int(g, 0, "an entity tag", &etag)) ||
            (rc = any_int(g, 0, "the parametric flag", &param)))
            goto fail;
        rc = g->binary ? bin_count(g, "nodes in a block", 32, &n)
                       : get_count(g, "nodes in a block", 8, &n);
        if (rc) goto fail;
        if (edim < 0 || edim > 3 || (param != 0 && param != 1)) {
            rc = fail_at(g, g->pos, FX_EPARSE, "node block: entity dimension %ld, parametric "
                         "%ld (expected 0..3 and 0 or 1)", edim, param);
            goto fail;
        }
        total += n;
        if (total > nnodes) {
            rc = fail_at(g, g->pos, FX_EPARSE, "more nodes in the blocks than the %zu declared",
                         nnodes);
            goto fail;
        }
        if (GROW(g, ids, capids, n + 1)) {
            rc = fx_ctx_code(g->ctx);
            goto fail;
        }
        size_t at0 = g->pos;
        for (size_t k = 0; k < n; k++)
            if ((rc = any_int(g, 1, "a node tag", &ids[k]))) goto fail;
        const int extra = param ? (int)edim : 0;   /* u v w follow x y z */
        for (size_t k = 0; k < n; k++) {
            for (int c = 0; c < 3; c++)
                if ((rc = any_double(g, "a node coordinate", &x[c]))) goto fail;
            for (int c = 0; c < extra; c++) {
                double u;
                if ((rc = any_double(g, "a parametric coordinate", &u))) goto fail;
            }
            if ((rc = add_node(g, at0, ids[k], x))) goto fail;
        }
    }
    free(ids);
    if (total != nnodes)
        return fail_at(g, g->pos, FX_EPARSE, "%zu nodes in the blocks, %zu declared", total,
                       nnodes);
    return end_section(g, "Nodes");
fail:
    free(ids);
    return rc;
}

static fx_code stage_element(msh *g, size_t at, long id, int type, int edim, int etag,
                             const long *nodes, const int *ptags, size_t nptags)
{
    if (id <= 0) return fail_at(g, at, FX_EPARSE, "element tag %ld is not positive", id);
    const int nn = gtypes[type].nn;
    if (GROW(g, g->el, g->capel, g->nel + 1) || GROW(g, g->conn, g->capconn, g->nconn + nn) ||
        GROW(g, g->tags, g->captags, g->ntags + nptags))
        return fx_ctx_code(g->ctx);
    for (int a = 0; a < nn; a++)
        if (nodes[a] <= 0)
            return fail_at(g, at, FX_EPARSE, "element %ld: node tag %ld is not positive", id,
                           nodes[a]);
    g->el[g->nel++] = (msh_elem){id, type, edim, etag, g->nconn, g->ntags, nptags, at, -1};
    memcpy(g->conn + g->nconn, nodes, (size_t)nn * sizeof *nodes);
    g->nconn += (size_t)nn;
    if (nptags) memcpy(g->tags + g->ntags, ptags, nptags * sizeof *ptags);
    g->ntags += nptags;
    return FX_OK;
}

static fx_code check_type(msh *g, size_t at, long type)
{
    if (type < 1 || type > 31 || !gtypes[type].nn)
        return fail_at(g, at, FX_EUNSUP, "gmsh element type %ld is unknown (types 1..31 "
                       "are read)", type);
    return FX_OK;
}

static fx_code read_elements(msh *g)
{
    fx_code rc;
    long nodes[MSH_MAXNN];
    int ptags[MSH_MAXTAGS];
    if (!g->v4) {
        size_t n;
        if ((rc = get_count(g, "the number of elements", g->binary ? 12 : 8, &n))) return rc;
        if (g->binary && g->pos < g->len && g->buf[g->pos] == '\r') g->pos++;
        if (g->binary && g->pos < g->len && g->buf[g->pos] == '\n') g->pos++;
        size_t done = 0;
        while (done < n) {
            long type, nfollow = 1, ntags;
            size_t at = mark(g);
            if (g->binary) {   /* a block header: type, count, tags per element */
                if ((rc = any_int(g, 0, "an element type", &type)) ||
                    (rc = any_int(g, 0, "an element count", &nfollow)) ||
                    (rc = any_int(g, 0, "a tag count", &ntags)))
                    return rc;
                if (nfollow < 1 || (size_t)nfollow > n - done)
                    return fail_at(g, at, FX_EPARSE, "element block of %ld elements: "
                                   "expected 1..%zu", nfollow, n - done);
            }
            for (long k = 0; k < nfollow; k++) {
                long id, v;
                at = mark(g);
                if ((rc = any_int(g, 0, "an element tag", &id))) return rc;
                if (!g->binary && ((rc = get_long(g, "an element type", &type)) ||
                                   (rc = get_long(g, "a tag count", &ntags))))
                    return rc;
                if ((rc = check_type(g, at, type))) return rc;
                if (ntags < 0 || ntags > MSH_MAXTAGS)
                    return fail_at(g, at, FX_EPARSE, "element %ld: %ld tags (expected "
                                   "0..%d)", id, ntags, MSH_MAXTAGS);
                int phys = 0, geom = 0;
                for (long t = 0; t < ntags; t++) {
                    if ((rc = any_int(g, 0, "an element tag", &v))) return rc;
                    if (t == 0) phys = (int)v;
                    if (t == 1) geom = (int)v;
                }
                for (int a = 0; a < gtypes[type].nn; a++)
                    if ((rc = any_int(g, 0, "an element node", &nodes[a]))) return rc;
                ptags[0] = phys;
                if ((rc = stage_element(g, at, id, (int)type, gtypes[type].dim, geom, nodes,
                                        ptags, phys > 0)))
                    return rc;
            }
            done += (size_t)nfollow;
        }
        return end_section(g, "Elements");
    }
    size_t nblocks, nelem, total = 0;
    long minmax;
    const int w = g->binary;      /* 4.1 binary: tags are size_t */
    if (g->binary) {
        if ((rc = bin_count(g, "element blocks", 16, &nblocks)) ||
            (rc = bin_count(g, "elements", 16, &nelem)) ||
            (rc = any_int(g, 1, "the smallest element tag", &minmax)) ||
            (rc = any_int(g, 1, "the largest element tag", &minmax)))
            return rc;
    } else if ((rc = get_count(g, "element blocks", 8, &nblocks)) ||
               (rc = get_count(g, "elements", 4, &nelem)) ||
               (rc = get_long(g, "the smallest element tag", &minmax)) ||
               (rc = get_long(g, "the largest element tag", &minmax))) {
        return rc;
    }
    for (size_t b = 0; b < nblocks; b++) {
        long edim, etag, type;
        size_t n;
        size_t at = mark(g);
        if ((rc = any_int(g, 0, "an entity dimension", &edim)) ||
            (rc = any_int(g, 0, "an entity tag", &etag)) ||
            (rc = any_int(g, 0, "an element type", &type)))
            return rc;
        rc = g->binary ? bin_count(g, "elements in a block", 16, &n)
                       : get_count(g, "elements in a block", 4, &n);
        if (rc || (rc = check_type(g, at, type))) return rc;
        total += n;
        if (total > nelem)
            return fail_at(g, at, FX_EPARSE, "more elements in the blocks than the %zu "
                           "declared", nelem);
        /* The block's entity gives the physical groups. */
        const msh_entity *ent = NULL;
        for (size_t i = 0; i < g->nent; i++)
            if (g->ent[i].dim == edim && g->ent[i].tag == etag) ent = &g->ent[i];
        size_t np = ent ? ent->nphys : 0;
        if (np) memcpy(ptags, g->tags + ent->phys, np * sizeof *ptags);
        for (size_t k = 0; k < n; k++) {
            long id;
            at = mark(g);
            if ((rc = any_int(g, w, "an element tag", &id))) return rc;
            for (int a = 0; a < gtypes[type].nn; a++)
                if ((rc = any_int(g, w, "an element node", &nodes[a]))) return rc;
            if ((rc = stage_element(g, at, id, (int)type, (int)edim, (int)etag, nodes, ptags,
                                    np)))
                return rc;
        }
    }
    if (total != nelem)
        return fail_at(g, g->pos, FX_EPARSE, "%zu elements in the blocks, %zu declared", total,
                       nelem);
    return end_section(g, "Elements");
}

/* Skips an unknown section up to its $End line. */
static fx_code skip_section(msh *g, const char *name, size_t at)
{
    char end[96];
    snprintf(end, sizeof end, "\n$End%.80s", name);
    const size_t el = strlen(end);
    for (size_t i = g->pos; i + el <= g->len; i++)
        if (!memcmp(g->buf + i, end, el)) {
            g->pos = i + el;
            char what[96];
            snprintf(what, sizeof what, "$%s", name);
            return fe__ignored_add(&g->ignored, what, 0, g->binary ? 0 : line_of(g, at),
                                   g->ctx);
        }
    return fail_at(g, at, FX_EPARSE, "section $%s has no '$End%s'", name, name);
}

/* ---- building the model -------------------------------------------------- */
static const char *group_name(const msh *g, int dim, int tag, char *buf, size_t size)
{
    for (size_t i = 0; i < g->nphys; i++)
        if (g->phys[i].dim == dim && g->phys[i].tag == tag) return g->phys[i].name;
    snprintf(buf, size, "%d", tag);
    return buf;
}

/* flexcms type of a gmsh element of the top dimension. */
static int flex_type(const msh *g, const msh_elem *e, int dim, const fe_read_opts *opts,
                     const int **perm)
{
    *perm = NULL;
    switch (e->type) {
    case 4: return FE_TET4;
    case 11: *perm = perm_tet10; return FE_TET10;
    case 5: return FE_HEX8I;     /* incompatible modes: bends without locking */
    case 17: *perm = perm_hex20; return FE_HEX20;
    case 2: return dim == 2 ? FE_T3 : FE_S3;
    case 3: return dim == 2 ? FE_Q4 : FE_S4;
    case 9: return dim == 2 ? FE_T6 : -1;
    case 16: return dim == 2 ? FE_Q8 : FE_S8;
    case 1: {
        /* Trusses where the group's assigned section is a truss section. */
        char buf[16];
        for (size_t k = 0; k < e->nphys && opts; k++) {
            const char *name = group_name(g, 1, g->tags[e->phys + k], buf, sizeof buf);
            for (size_t a = 0; a < opts->nassign; a++)
                if (!strcmp(opts->assign[a].elset, name))
                    return opts->assign[a].section.kind == FE_SEC_TRUSS ? FE_TRUSS2 : FE_BEAM2;
        }
        return FE_BEAM2;
    }
    default: return -1;
    }
}

/* Orders elements by type, then node list; ties by position. */
static const msh *sort_ctx;
static int cmp_elem(const void *a, const void *b)
{
    const msh_elem *x = &sort_ctx->el[*(const size_t *)a], *y = &sort_ctx->el[*(const size_t *)b];
    if (x->type != y->type) return x->type - y->type;
    const long *p = sort_ctx->conn + x->conn, *q = sort_ctx->conn + y->conn;
    for (int k = 0; k < gtypes[x->type].nn; k++)
        if (p[k] != q[k]) return p[k] < q[k] ? -1 : 1;
    return *(const size_t *)a < *(const size_t *)b ? -1 : 1;
}

/* msh 2 writes an element once per physical group it is in, each time with
 * a new number: the copies become one element in several sets. */
static fx_code merge_copies(msh *g)
{
    size_t *idx = fx_malloc(g->ctx, g->nel + 1, sizeof *idx);
    if (!idx) return fx_ctx_code(g->ctx);
    for (size_t i = 0; i < g->nel; i++) idx[i] = i;
    sort_ctx = g;
    qsort(idx, g->nel, sizeof *idx, cmp_elem);
    for (size_t k = 1; k < g->nel; k++) {
        const msh_elem *a = &g->el[idx[k - 1]];
        msh_elem *b = &g->el[idx[k]];
        if (a->type == b->type && a->entity == b->entity &&
            !memcmp(g->conn + a->conn, g->conn + b->conn,
                    (size_t)gtypes[a->type].nn * sizeof *g->conn))
            b->same_as = a->same_as >= 0 ? a->same_as : (long)idx[k - 1];
    }
    free(idx);
    return FX_OK;
}

static fx_code build(msh *g, const fe_read_opts *opts)
{
    int top = -1;
    for (size_t i = 0; i < g->nel; i++)
        if (g->el[i].type != 15 && gtypes[g->el[i].type].dim > top)
            top = gtypes[g->el[i].type].dim;
    if (top < 0)
        return FX_FAIL_IN(g->ctx, FX_EPARSE, g->path, 0, "the mesh has no elements (only "
                          "points or nothing): expected lines, surfaces or volumes");
    int dim = opts && opts->dim ? opts->dim : 0;
    if (!dim && top == 3) dim = 3;
    if (!dim)
        return FX_FAIL_IN(g->ctx, FX_EINVAL, g->path, 0, "a %s mesh: give the model "
                          "dimension (2: plane elements / planar frame in the x-y plane, "
                          "3: shells / 3D frame)", top == 2 ? "surface" : "line");
    if (dim == 2 && top == 3)
        return FX_FAIL_IN(g->ctx, FX_EINVAL, g->path, 0, "a volume mesh cannot be a planar "
                          "(2D) model");
    long nodes[MSH_MAXNN];
    char buf[16];
    fx_code rc;
    if (!g->v4 && (rc = merge_copies(g))) return rc;
    for (size_t i = 0; i < g->nel; i++) {
        const msh_elem *e = &g->el[i];
        const long *cn = g->conn + e->conn;
        for (int a = 0; a < gtypes[e->type].nn; a++)
            if (fe_model_node_index(g->m, cn[a]) < 0)
                return fail_at(g, e->where, FX_EPARSE, "element %ld: node %ld is not "
                               "defined", e->id, cn[a]);
        /* Every physical group's nodes form a node set. */
        for (size_t k = 0; k < e->nphys; k++) {
            const char *name = group_name(g, gtypes[e->type].dim, g->tags[e->phys + k], buf,
                                          sizeof buf);
            if (fe_model_add_nset(g->m, name, cn, (size_t)gtypes[e->type].nn, g->ctx))
                return fx_ctx_code(g->ctx);
        }
        if (gtypes[e->type].dim != top) continue;
        if (e->same_as >= 0) {
            const long id = g->el[e->same_as].id;
            for (size_t k = 0; k < e->nphys; k++) {
                const char *name = group_name(g, top, g->tags[e->phys + k], buf, sizeof buf);
                if (fe_model_add_elset(g->m, name, &id, 1, g->ctx)) return fx_ctx_code(g->ctx);
            }
            continue;
        }
        const int *perm;
        const int t = flex_type(g, e, dim, opts, &perm);
        if (t < 0)
            return fail_at(g, e->where, FX_EUNSUP, "element %ld: gmsh type %d (%s) is not "
                           "supported%s", e->id, e->type, gtypes[e->type].name,
                           e->type == 9 ? " in 3D (no 6-node shell; use 3- or 8-node "
                                          "elements)" : "");
        const int nn = fe_elem_type_nnodes((fe_elem_type)t);
        for (int a = 0; a < nn; a++) nodes[a] = cn[perm ? perm[a] : a];
        if (fe_model_element_index(g->m, e->id) >= 0)
            return fail_at(g, e->where, FX_EPARSE, "element %ld is defined twice", e->id);
        if (fe_model_add_element(g->m, e->id, (fe_elem_type)t, nodes, -1, g->ctx))
            return fx_ctx_code(g->ctx);
        for (size_t k = 0; k < e->nphys; k++) {
            const char *name = group_name(g, top, g->tags[e->phys + k], buf, sizeof buf);
            if (fe_model_add_elset(g->m, name, &e->id, 1, g->ctx)) return fx_ctx_code(g->ctx);
        }
    }
    fe_model *m = g->m;
    fe__model_unique_nsets(m);
    if (dim == 2) return fe__model_set_planar(m, g->ctx);
    return FX_OK;
}

static fx_code load_file(msh *g)
{
    fx_code rc = fe__check_regular(g->path, g->ctx);
    if (rc) return rc;
    FILE *fp = fopen(g->path, "rb");
    if (!fp) return FX_FAIL_IN(g->ctx, FX_EIO, g->path, 0, "cannot open");
    size_t cap = 0;
    for (;;) {
        if (GROW(g, g->buf, cap, g->len + 65536 + 1)) {
            rc = fx_ctx_code(g->ctx);
            break;
        }
        size_t n = fread(g->buf + g->len, 1, cap - g->len - 1, fp);
        g->len += n;
        if (n == 0) break;
    }
    if (!rc && ferror(fp)) rc = FX_FAIL_IN(g->ctx, FX_EIO, g->path, 0, "read error");
    if (!rc) g->buf[g->len] = '\0';
    fclose(fp);
    return rc;
}

static void describe_element(const void *user, size_t e, char *buf, size_t size)
{
    const fe_model *m = user;
    fe_element_view v;
    fe_model_element(m, e, &v);
    snprintf(buf, size, "(%s; no physical group of it was given a section)",
             v.type_name);
}

fx_code fe_model_read_msh(const char *path, const fe_read_opts *opts, fe_model **out,
                          fx_ctx *ctx)
{
    msh g = {.path = path, .ctx = ctx};
    fx_code rc;
    if ((rc = load_file(&g)) || (rc = fe_model_create(&g.m, 3, ctx))) goto done;
    fe_model_set_source(g.m, path);
    int have_format = 0, have_nodes = 0, have_elements = 0;
    char tok[80];
    size_t at;
    while (token(&g, tok, sizeof tok, &at)) {
        if (tok[0] != '$') {
            rc = fail_at(&g, at, FX_EPARSE, "expected a section header ($MeshFormat, "
                         "$Nodes, ...), got '%.40s'", tok);
            goto done;
        }
        /* Binary data starts right after the header line's newline. */
        if (g.binary && g.pos < g.len && g.buf[g.pos] == '\r') g.pos++;
        if (g.binary && g.pos < g.len && g.buf[g.pos] == '\n') g.pos++;
        if (!have_format && strcmp(tok, "$MeshFormat")) {
            rc = fail_at(&g, at, FX_EPARSE, "expected '$MeshFormat' first, got '%.40s'", tok);
            goto done;
        }
        if (!strcmp(tok, "$MeshFormat")) {
            if (have_format) {
                rc = fail_at(&g, at, FX_EPARSE, "a second $MeshFormat");
                goto done;
            }
            have_format = 1;
            rc = read_format(&g);
        } else if (!strcmp(tok, "$PhysicalNames")) {
            rc = read_physical_names(&g);
        } else if (!strcmp(tok, "$Entities") && g.v4) {
            rc = read_entities(&g);
        } else if (!strcmp(tok, "$Nodes")) {
            if (have_nodes++) rc = fail_at(&g, at, FX_EPARSE, "a second $Nodes section");
            else rc = read_nodes(&g);
        } else if (!strcmp(tok, "$Elements")) {
            if (have_elements++) rc = fail_at(&g, at, FX_EPARSE, "a second $Elements section");
            else if (!have_nodes) rc = fail_at(&g, at, FX_EPARSE, "$Elements before $Nodes");
            else rc = read_elements(&g);
        } else {   /* $Periodic, $NodeData, $PartitionedEntities, ... */
            rc = skip_section(&g, tok + 1, at);
        }
        if (rc) goto done;
    }
    if (!have_format) {
        rc = fail_at(&g, 0, FX_EPARSE, "empty or not a gmsh file: expected '$MeshFormat'");
        goto done;
    }
    if (!have_nodes || !have_elements) {
        rc = fail_at(&g, g.len, FX_EPARSE, "truncated: no $%s section",
                     have_nodes ? "Elements" : "Nodes");
        goto done;
    }
    if ((rc = build(&g, opts))) goto done;
    const char *files[1] = {path};
    fe__ignored_warn(&g.ignored, files, ctx);
    if ((rc = fe__read_finish(g.m, opts, describe_element, g.m, ctx))) goto done;
    *out = g.m;
    g.m = NULL;
done:
    fe_model_destroy(&g.m);
    free(g.buf);
    for (size_t i = 0; i < g.nphys; i++) free(g.phys[i].name);
    free(g.phys);
    free(g.ent);
    free(g.tags);
    free(g.el);
    free(g.conn);
    fe__ignored_free(&g.ignored);
    return rc;
}
