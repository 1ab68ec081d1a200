/* flexcms run: pictures of the mesh for the report, without ParaView: the
 * undeformed and the deformed mesh of the first elastic modes, and the
 * mechanism at a few instants (simulate --snapshots), as SVG.
 *
 * A wireframe of the outer faces in an orthographic projection: planar
 * models seen from +z, spatial ones from an oblique direction (azimuth 35
 * degrees about z, elevation 30).  Solids show the edges of the faces that
 * belong to one element only; shells, plane elements and beams show all
 * their edges.  Edges run straight between corner nodes (a quadratic
 * element's mid-side nodes are not drawn; a 3-node beam is drawn through
 * its middle node).  Hidden edges are not removed. */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "flexcms/fe.h"
#include "flexcms/io.h"
#include "flexcms/plot.h"
#include "run.h"

typedef struct edge { size_t a, b; } edge;
typedef struct face { size_t key[4], v[4]; int n; } face;

/* Corner faces of the solid types (local node numbers, CalculiX / gmsh
 * order), or the corner polygon of a line or surface element (nface 1). */
static int corner_faces(fe_elem_type t, int (*f)[4], int *nv, int *solid)
{
    static const int tet[4][4] = {{0, 1, 2}, {0, 1, 3}, {1, 2, 3}, {0, 2, 3}};
    static const int hex[6][4] = {{0, 1, 2, 3}, {4, 5, 6, 7}, {0, 1, 5, 4},
                                  {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
    static const int wedge[5][4] = {{0, 1, 2}, {3, 4, 5}, {0, 1, 4, 3}, {1, 2, 5, 4},
                                    {2, 0, 3, 5}};
    *solid = 1;
    switch (t) {
    case FE_TET4: case FE_TET10:
        for (int i = 0; i < 4; i++) memcpy(f[i], tet[i], sizeof tet[i]), nv[i] = 3;
        return 4;
    case FE_HEX8: case FE_HEX8I: case FE_HEX20: case FE_HEX20R:
        for (int i = 0; i < 6; i++) memcpy(f[i], hex[i], sizeof hex[i]), nv[i] = 4;
        return 6;
    case FE_WEDGE6: case FE_WEDGE15:
        for (int i = 0; i < 5; i++) memcpy(f[i], wedge[i], sizeof wedge[i]), nv[i] = i < 2 ? 3 : 4;
        return 5;
    default: break;
    }
    *solid = 0;
    if (t == FE_BEAM3 || t == FE_BEAM3R) {   /* end, middle, end: two segments */
        f[0][0] = 0, f[0][1] = 1, f[1][0] = 1, f[1][1] = 2;
        nv[0] = nv[1] = 2;
        return 2;
    }
    const int n = t == FE_T3 || t == FE_T6 || t == FE_S3 ? 3
                : t == FE_Q4 || t == FE_Q8 || t == FE_S4 || t == FE_S8 ? 4 : 2;
    for (int i = 0; i < n; i++) f[0][i] = i;
    nv[0] = n;
    return 1;
}

static int cmp_face(const void *x, const void *y)
{
    const face *a = x, *b = y;
    if (a->n != b->n) return a->n < b->n ? -1 : 1;
    for (int i = 0; i < a->n; i++)
        if (a->key[i] != b->key[i]) return a->key[i] < b->key[i] ? -1 : 1;
    return 0;
}

static int cmp_edge(const void *x, const void *y)
{
    const edge *a = x, *b = y;
    if (a->a != b->a) return a->a < b->a ? -1 : 1;
    return a->b < b->b ? -1 : a->b > b->b;
}

static int cmp_size(const void *x, const void *y)
{
    const size_t a = *(const size_t *)x, b = *(const size_t *)y;
    return a < b ? -1 : a > b;
}

/* The edges to draw (node indices), each once; *ne of them, malloc'ed. */
static edge *mesh_edges(const fe_model *m, size_t *ne, fx_ctx *ctx)
{
    const size_t nel = fe_model_nelements(m);
    face *fc = fx_malloc(ctx, 6 * nel + 1, sizeof *fc);
    edge *ed = NULL;
    size_t nf = 0, n = 0;
    if (!fc) return NULL;
    for (size_t e = 0; e < nel; e++) {
        fe_element_view v;
        fe_model_element(m, e, &v);
        int f[6][4], nv[6], solid;
        const int k = corner_faces(v.type, f, nv, &solid);
        for (int i = 0; i < k; i++) {
            face *F = &fc[nf++];
            F->n = nv[i];
            for (int j = 0; j < nv[i]; j++)
                F->key[j] = F->v[j] = (size_t)fe_model_node_index(m, v.nodes[f[i][j]]);
            qsort(F->key, (size_t)F->n, sizeof F->key[0], cmp_size);
            if (!solid) F->n = -F->n;      /* never paired: always drawn */
        }
    }
    qsort(fc, nf, sizeof *fc, cmp_face);
    if (!(ed = fx_malloc(ctx, 4 * nf + 1, sizeof *ed))) {
        free(fc);
        return NULL;
    }
    for (size_t i = 0; i < nf; i++) {
        const int twin = (i > 0 && fc[i].n > 0 && !cmp_face(&fc[i], &fc[i - 1])) ||
                         (i + 1 < nf && fc[i].n > 0 && !cmp_face(&fc[i], &fc[i + 1]));
        if (twin) continue;                  /* inside the solid */
        const int nv = abs(fc[i].n);
        for (int j = 0; j < (nv == 2 ? 1 : nv); j++) {
            size_t a = fc[i].v[j], b = fc[i].v[(j + 1) % nv];
            ed[n++] = a < b ? (edge){a, b} : (edge){b, a};
        }
    }
    free(fc);
    qsort(ed, n, sizeof *ed, cmp_edge);
    size_t u = 0;
    for (size_t i = 0; i < n; i++)
        if (!u || cmp_edge(&ed[i], &ed[u - 1])) ed[u++] = ed[i];
    *ne = u;
    return ed;
}

/* The DOF map of matrices/dofs.txt: node id and component of each
 * equation (malloc'ed, *n of them), or NULL. */
static long *read_dofs(const char *path, size_t *n, fx_ctx *ctx)
{
    FILE *fp = fopen(path, "r");
    if (!fp) {
        FX_FAIL_IN(ctx, FX_EIO, path, 0, "cannot open: %s", strerror(errno));
        return NULL;
    }
    size_t cap = 1024, k = 0;
    long *d = fx_malloc(ctx, 2 * cap, sizeof *d);
    char line[256];
    while (d && fgets(line, sizeof line, fp)) {
        long node, comp;
        if (line[0] == '#' || sscanf(line, "%ld %ld", &node, &comp) != 2) continue;
        if (k == cap) {
            long *t = fx_realloc(ctx, d, 4 * cap, sizeof *d);
            if (!t) {
                free(d);
                d = NULL;
                break;
            }
            d = t;
            cap *= 2;
        }
        d[2 * k] = node;
        d[2 * k + 1] = comp;
        k++;
    }
    fclose(fp);
    *n = k;
    return d;
}

typedef struct view { int planar; double ca, sa, ce, se; } view;

static void project(const view *w, const double x[3], double *px, double *py)
{
    if (w->planar) {
        *px = x[0];
        *py = x[1];
        return;
    }
    *px = x[0] * w->ca - x[1] * w->sa;
    *py = (x[0] * w->sa + x[1] * w->ca) * w->se + x[2] * w->ce;
}

enum { PIC_W = 640, PIC_H = 420, PIC_MARGIN = 30, PIC_TOP = 56 };

static void path_of(FILE *fp, const edge *ed, size_t ne, const double *p2, double x0, double y1,
                    double s, const char *stroke, double width)
{
    fprintf(fp, "<path fill=\"none\" stroke=\"%s\" stroke-width=\"%.1f\" d=\"", stroke, width);
    for (size_t i = 0; i < ne; i++)
        fprintf(fp, "M%.2f %.2fL%.2f %.2f", PIC_MARGIN + (p2[2 * ed[i].a] - x0) * s,
                PIC_TOP + (y1 - p2[2 * ed[i].a + 1]) * s, PIC_MARGIN + (p2[2 * ed[i].b] - x0) * s,
                PIC_TOP + (y1 - p2[2 * ed[i].b + 1]) * s);
    fputs("\"/>\n", fp);
}

/* One configuration of the mesh: the projected positions of its nn nodes
 * (2 per node), drawn in stroke; a legend entry when label is set. */
typedef struct layer {
    const double *p2;
    const char *stroke, *label;
    double width;
} layer;

/* One picture: the layers on one scale, the title and below it either the
 * caption or the layers' legend (all text escaped). */
static fx_code draw(const char *path, size_t nn, const edge *ed, size_t ne, const layer *ly,
                    size_t nl, const char *title, const char *caption, fx_ctx *ctx)
{
    double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
    for (size_t l = 0; l < nl; l++)
        for (size_t k = 0; k < nn; k++) {
            const double *v = &ly[l].p2[2 * k];
            x0 = fmin(x0, v[0]), x1 = fmax(x1, v[0]), y0 = fmin(y0, v[1]), y1 = fmax(y1, v[1]);
        }
    const double span = fmax(x1 - x0, y1 - y0);
    if (!(span > 0)) x1 = x0 + 1, y1 = y0 + 1;
    const double aw = PIC_W - 2 * PIC_MARGIN, ah = PIC_H - PIC_TOP - 2 * PIC_MARGIN;
    double s = fmin(aw / fmax(x1 - x0, 1e-30 * span), ah / fmax(y1 - y0, 1e-30 * span));
    if (!isfinite(s) || s <= 0) s = 1;
    /* centre the picture */
    x0 -= (aw / s - (x1 - x0)) / 2;
    y1 += (ah / s - (y1 - y0)) / 2;
    fx_ofile *of = NULL;
    if (fx_ofile_open(&of, path, ctx)) return fx_ctx_code(ctx);
    FILE *fp = fx_ofile_stream(of);
    fx_svg_begin(fp, PIC_W, PIC_H, 12);
    fprintf(fp, "<rect x=\"0.5\" y=\"0.5\" width=\"%d\" height=\"%d\" fill=\"none\" "
            "stroke=\"black\"/>\n<text x=\"%d\" y=\"22\" text-anchor=\"middle\" "
            "font-size=\"14\">", PIC_W - 1, PIC_H - 1, PIC_W / 2);
    fx_xml_puts(fp, title);
    fputs("</text>\n", fp);
    if (caption) {
        fprintf(fp, "<text x=\"%d\" y=\"40\" text-anchor=\"middle\">", PIC_W / 2);
        fx_xml_puts(fp, caption);
        fputs("</text>\n", fp);
    }
    double lw = 0;               /* the legend's width: a 20 px swatch, gaps */
    for (size_t l = 0; l < nl; l++)
        if (ly[l].label) lw += 26 + fx_plot_text_width(ly[l].label, 12) + 14;
    double lx = fmax(PIC_MARGIN, (PIC_W - lw) / 2);
    for (size_t l = 0; l < nl; l++) {
        if (!ly[l].label) continue;
        fprintf(fp, "<path stroke=\"%s\" stroke-width=\"2\" d=\"M%.1f 36H%.1f\"/>"
                "<text x=\"%.1f\" y=\"40\" class=\"instant\">", ly[l].stroke, lx, lx + 20,
                lx + 26);
        fx_xml_puts(fp, ly[l].label);
        fputs("</text>\n", fp);
        lx += 26 + fx_plot_text_width(ly[l].label, 12) + 14;
    }
    for (size_t l = 0; l < nl; l++)
        path_of(fp, ed, ne, ly[l].p2, x0, y1, s, ly[l].stroke, ly[l].width);
    fputs("</svg>\n", fp);
    return fx_ofile_commit(&of, ctx);
}

/* The view of a model whose nodes span lo..hi: planar from +z when dim is
 * 2 or the model is flat in z, else oblique. */
static view view_of(long dim, const double lo[3], const double hi[3])
{
    view w = {1, cos(35 * M_PI / 180), sin(35 * M_PI / 180), cos(30 * M_PI / 180),
              sin(30 * M_PI / 180)};
    w.planar = dim == 2 || !(hi[2] > lo[2]);
    return w;
}

static void bounds(const fe_model *m, double lo[3], double hi[3])
{
    for (size_t k = 0; k < fe_model_nnodes(m); k++)
        for (int c = 0; c < 3; c++) {
            lo[c] = fmin(lo[c], fe_model_node_xyz(m, k)[c]);
            hi[c] = fmax(hi[c], fe_model_node_xyz(m, k)[c]);
        }
}

fx_code run_draw_modes(const char *dir, const char *model, long dim, const char *bc,
                       FILE *md, fx_ctx *ctx)
{
    char *path = fx_aprintf(ctx, "%s/.run/modes.json", dir);
    struct fy_document *eg = path ? run_json_load(path) : NULL;
    free(path);
    double f[64], rigid = 0;
    const size_t nfreq = run_json_nums(eg, "/frequencies_hz", f, 64);
    run_json_num(eg, "/rigid_body_modes", &rigid);
    if (eg) fy_document_destroy(eg);
    fe_model *m = NULL;
    fe_read_opts ro = {0};
    ro.dim = (int)dim;
    ro.mesh_only = 1;
    double *S = NULL, *u = NULL;
    long *dof = NULL;
    edge *ed = NULL;
    size_t nrow = 0, ncol = 0, ndof = 0, ne = 0;
    fx_code rc = fe_model_read(model, &ro, &m, ctx);
    if (!rc && (path = fx_aprintf(ctx, "%s/modes_shapes.mtx", dir))) {
        rc = fx_mm_read_dense(path, &S, &nrow, &ncol, ctx);
        free(path);
    }
    if (!rc && (path = fx_aprintf(ctx, "%s/matrices/dofs.txt", dir))) {
        if (!(dof = read_dofs(path, &ndof, ctx))) rc = fx_ctx_code(ctx);
        free(path);
    }
    if (!rc && ndof != nrow)
        rc = FX_FAIL(ctx, FX_EINVAL, "mode pictures: %zu DOFs in the map, %zu in the shapes",
                     ndof, nrow);
    if (!rc && !(ed = mesh_edges(m, &ne, ctx))) rc = fx_ctx_code(ctx);
    const size_t nn = m ? fe_model_nnodes(m) : 0;
    /* u: 3 per node; p2, q2: the projected undeformed and deformed mesh */
    if (!rc && !(u = fx_calloc(ctx, 7 * nn + 1, sizeof *u))) rc = fx_ctx_code(ctx);
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    if (m) bounds(m, lo, hi);
    const view w = view_of(dim, lo, hi);
    double *p2 = u ? u + 3 * nn : NULL, *q2 = u ? p2 + 2 * nn : NULL;
    for (size_t k = 0; p2 && k < nn; k++)
        project(&w, fe_model_node_xyz(m, k), &p2[2 * k], &p2[2 * k + 1]);
    const double size = sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) *
                             (hi[1] - lo[1]) + (hi[2] - lo[2]) * (hi[2] - lo[2]));
    int first = 1;
    for (size_t j = (size_t)rigid; !rc && j < ncol && j < (size_t)rigid + 3; j++) {
        memset(u, 0, 3 * nn * sizeof *u);
        double umax = 0;
        for (size_t i = 0; i < nrow; i++) {
            const long k = fe_model_node_index(m, dof[2 * i]), c = dof[2 * i + 1];
            if (k < 0 || c < FE_UX || c > FE_UZ) continue;
            u[3 * (size_t)k + (size_t)(c - 1)] = S[i + nrow * j];
            umax = fmax(umax, fabs(S[i + nrow * j]));
        }
        if (!(umax > 0)) continue;
        for (size_t k = 0; k < nn; k++) {
            const double *x = fe_model_node_xyz(m, k), a = 0.1 * size / umax;
            const double d[3] = {x[0] + a * u[3 * k], x[1] + a * u[3 * k + 1],
                                 x[2] + a * u[3 * k + 2]};
            project(&w, d, &q2[2 * k], &q2[2 * k + 1]);
        }
        const layer ly[2] = {{p2, "#aaaaaa", NULL, 1.0}, {q2, "#d62728", NULL, 1.4}};
        char *title = fx_aprintf(ctx, "mode %zu: %.5g Hz (%s)", j + 1, j < nfreq ? f[j] : NAN,
                                 bc);
        char *file = fx_aprintf(ctx, "mode_%zu.svg", j + 1);
        char *full = file ? fx_aprintf(ctx, "%s/%s", dir, file) : NULL;
        if (!title || !full) rc = fx_ctx_code(ctx);
        else rc = draw(full, nn, ed, ne, ly, 2, title, w.planar ? "undeformed (grey) and mode "
                       "shape (red, largest displacement 10 % of the model's size), seen from +z"
                       : "undeformed (grey) and mode shape (red, largest displacement 10 % of "
                       "the model's size), oblique view", ctx);
        if (!rc) {
            if (first) fputs("\n### Mode shapes\n\nThe first elastic modes of the full model "
                             "(`modes_shapes.mtx`, `flexcms modes --modes-out`), the mesh's "
                             "outer edges.\n", md);
            first = 0;
            fprintf(md, "\n![mode %zu](%s)\n", j + 1, file);
        }
        free(title);
        free(file);
        free(full);
    }
    free(u);
    free(ed);
    free(dof);
    free(S);
    fe_model_destroy(&m);
    return rc;
}

/* The value of attribute `name` in an XML line (NULL: none), malloc'ed. */
static char *attr(const char *line, const char *name, fx_ctx *ctx)
{
    const size_t n = strlen(name);
    for (const char *p = strstr(line, name); p; p = strstr(p + 1, name)) {
        if ((p > line && p[-1] != ' ') || strncmp(p + n, "=\"", 2)) continue;
        const char *v = p + n + 2, *e = strchr(v, '"');
        return e ? fx_aprintf(ctx, "%.*s", (int)(e - v), v) : NULL;
    }
    return NULL;
}

/* The element type of a VTK cell of simulate's frames (fe_model_write_vtu),
 * -1 for others. */
static int fe_type_of_vtk(long vtk, long nnodes)
{
    static const long map[][3] = {
        {3, 2, FE_TRUSS2}, {4, 3, FE_BEAM3},  {5, 3, FE_T3},     {9, 4, FE_Q4},
        {22, 6, FE_T6},    {23, 8, FE_Q8},    {10, 4, FE_TET4},  {24, 10, FE_TET10},
        {12, 8, FE_HEX8},  {25, 20, FE_HEX20}, {13, 6, FE_WEDGE6}, {26, 15, FE_WEDGE15}};
    for (size_t i = 0; i < sizeof map / sizeof map[0]; i++)
        if (map[i][0] == vtk && map[i][1] == nnodes) return (int)map[i][2];
    return -1;
}

/* A frame of simulate (an ASCII VTU file as fe_model_write_vtu writes it:
 * points, connectivity, offsets, types) as a model. */
static fx_code read_frame(const char *path, fe_model **out, fx_ctx *ctx)
{
    enum { NONE, PTS, CONN, OFF, TYPE, SKIP };
    fx_reader *r = NULL;
    double *xyz = NULL;
    long *conn = NULL, *off = NULL, *type = NULL;
    size_t np = 0, nc = 0, nconn = 0, capconn = 0, n[SKIP + 1] = {0};
    int in = NONE, points = 0;
    char *line;
    fx_code rc = fx_reader_open(&r, path, ctx);
    int got;
    while (!rc && (got = fx_reader_next(r, &line, ctx)) > 0) {
        const long ln = fx_reader_lineno(r);
        if (strstr(line, "<Piece ")) {
            char *a = attr(line, "NumberOfPoints", ctx), *b = attr(line, "NumberOfCells", ctx);
            long lp = -1, lc = -1;
            if (!a || !b || !fx_parse_long(a, &lp) || !fx_parse_long(b, &lc) || lp < 0 || lc < 0 ||
                xyz)
                rc = FX_FAIL_IN(ctx, FX_EPARSE, path, ln, "expected one <Piece> with "
                                "NumberOfPoints and NumberOfCells");
            free(a);
            free(b);
            np = (size_t)lp, nc = (size_t)lc;
            if (!rc && (!(xyz = fx_malloc(ctx, 3 * np + 1, sizeof *xyz)) ||
                        !(off = fx_malloc(ctx, nc + 1, sizeof *off)) ||
                        !(type = fx_malloc(ctx, nc + 1, sizeof *type))))
                rc = fx_ctx_code(ctx);
        } else if (strstr(line, "<Points>")) points = 1;
        else if (!strncmp(line, "<DataArray", 10)) {
            char *name = attr(line, "Name", ctx);
            in = points ? PTS : !name ? SKIP : !strcmp(name, "connectivity") ? CONN
               : !strcmp(name, "offsets") ? OFF : !strcmp(name, "types") ? TYPE : SKIP;
            points = 0;
            free(name);
            if (in != SKIP && (!xyz || !strstr(line, "format=\"ascii\"")))
                rc = FX_FAIL_IN(ctx, FX_EPARSE, path, ln, "expected an ASCII data array "
                                "after <Piece>");
        } else if (!strncmp(line, "</DataArray>", 12)) in = NONE;
        else if (in != NONE && in != SKIP) {
            char *save = NULL;
            for (char *tok = strtok_r(line, " ", &save); tok && !rc;
                 tok = strtok_r(NULL, " ", &save)) {
                double v;
                long iv;
                const size_t cap = in == PTS ? 3 * np : in == CONN ? SIZE_MAX : nc;
                if (n[in] >= cap || (in == PTS ? !fx_parse_double(tok, &v)
                                               : !fx_parse_long(tok, &iv))) {
                    rc = FX_FAIL_IN(ctx, FX_EPARSE, path, ln, "expected %s, got \"%.40s\"",
                                    in == PTS ? "a coordinate" : "an integer", tok);
                    break;
                }
                if (in == PTS) xyz[n[in]++] = v;
                else if (in == OFF) off[n[in]++] = iv;
                else if (in == TYPE) type[n[in]++] = iv;
                else {
                    if (nconn == capconn) {
                        const size_t nc2 = capconn ? 2 * capconn : 256;
                        long *t = fx_realloc(ctx, conn, nc2, sizeof *t);
                        if (!t) {
                            rc = fx_ctx_code(ctx);
                            break;
                        }
                        conn = t, capconn = nc2;
                    }
                    conn[nconn++] = iv;
                    n[in]++;
                }
            }
        }
    }
    if (!rc && got < 0) rc = fx_ctx_code(ctx);
    if (!rc && (!xyz || n[PTS] != 3 * np || n[OFF] != nc || n[TYPE] != nc))
        rc = FX_FAIL_IN(ctx, FX_EPARSE, path, 0, "expected %zu points and %zu cells' offsets "
                        "and types, got %zu coordinates, %zu offsets, %zu types", np, nc,
                        n[PTS], n[OFF], n[TYPE]);
    fe_model *m = NULL;
    if (!rc) rc = fe_model_create(&m, 3, ctx);
    for (size_t k = 0; !rc && k < np; k++)
        rc = fe_model_add_node(m, (long)k + 1, xyz[3 * k], xyz[3 * k + 1], xyz[3 * k + 2], ctx);
    for (size_t e = 0; !rc && e < nc; e++) {
        const long a = e ? off[e - 1] : 0, b = off[e];
        const int t = b > a && b - a <= 32 ? fe_type_of_vtk(type[e], b - a) : -1;
        if (t < 0 || a < 0 || b > (long)nconn) {
            rc = FX_FAIL_IN(ctx, FX_EPARSE, path, 0, "cell %zu: VTK type %ld with %ld nodes "
                            "is not one simulate writes", e, type[e], b - a);
            break;
        }
        long nodes[32];
        for (long i = a; i < b; i++) {
            if (conn[i] < 0 || (size_t)conn[i] >= np) {
                rc = FX_FAIL_IN(ctx, FX_EPARSE, path, 0, "cell %zu: point %ld of %zu", e,
                                conn[i], np);
                break;
            }
            nodes[i - a] = conn[i] + 1;
        }
        if (!rc) rc = fe_model_add_element(m, (long)e + 1, (fe_elem_type)t, nodes, 0, ctx);
    }
    fx_reader_close(&r);
    free(xyz);
    free(conn);
    free(off);
    free(type);
    if (rc) fe_model_destroy(&m);
    *out = m;
    return rc;
}

enum { MAX_SNAP = 16 };

fx_code run_draw_mechanism(const char *dir, FILE *md, fx_ctx *ctx)
{
    static const char *const colour[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728",
                                         "#9467bd", "#8c564b"};
    char *pvd = fx_aprintf(ctx, "%s/simulate/snapshots.pvd", dir), *line;
    fx_reader *r = NULL;
    fe_model *m[MAX_SNAP] = {0};
    double t[MAX_SNAP], *p2 = NULL;
    char *label[MAX_SNAP] = {0};
    size_t nsnap = 0, ne = 0;
    edge *ed = NULL;
    fx_code rc = pvd ? fx_reader_open(&r, pvd, ctx) : fx_ctx_code(ctx);
    int got = 0;
    while (!rc && nsnap < MAX_SNAP && (got = fx_reader_next(r, &line, ctx)) > 0) {
        if (!strstr(line, "<DataSet ")) continue;
        char *ts = attr(line, "timestep", ctx), *file = attr(line, "file", ctx);
        char *full = file ? fx_aprintf(ctx, "%s/simulate/%s", dir, file) : NULL;
        if (!ts || !full || !fx_parse_double(ts, &t[nsnap]) || strstr(file, ".."))
            rc = FX_FAIL_IN(ctx, FX_EPARSE, pvd, fx_reader_lineno(r), "expected a DataSet "
                            "with a timestep and a file in the folder");
        else rc = read_frame(full, &m[nsnap], ctx);
        if (!rc && nsnap && fe_model_nnodes(m[nsnap]) != fe_model_nnodes(m[0]))
            rc = FX_FAIL_IN(ctx, FX_EPARSE, full, 0, "%zu points, the first snapshot %zu",
                            fe_model_nnodes(m[nsnap]), fe_model_nnodes(m[0]));
        if (!rc) nsnap++;
        free(ts);
        free(file);
        free(full);
    }
    if (!rc && got < 0) rc = fx_ctx_code(ctx);
    fx_reader_close(&r);
    const size_t nn = nsnap ? fe_model_nnodes(m[0]) : 0;
    if (!rc && nsnap && !(ed = mesh_edges(m[0], &ne, ctx))) rc = fx_ctx_code(ctx);
    if (!rc && nsnap && !(p2 = fx_malloc(ctx, 2 * nn * nsnap + 1, sizeof *p2)))
        rc = fx_ctx_code(ctx);
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (size_t i = 0; !rc && i < nsnap; i++) bounds(m[i], lo, hi);
    const view w = view_of(0, lo, hi);
    layer ly[MAX_SNAP];
    for (size_t i = 0; !rc && i < nsnap; i++) {
        for (size_t k = 0; k < nn; k++)
            project(&w, fe_model_node_xyz(m[i], k), &p2[2 * (nn * i + k)],
                    &p2[2 * (nn * i + k) + 1]);
        if (!(label[i] = fx_aprintf(ctx, "t = %.4g s", t[i]))) rc = fx_ctx_code(ctx);
        ly[i] = (layer){p2 + 2 * nn * i, colour[i % (sizeof colour / sizeof colour[0])],
                        label[i], 1.4};
    }
    char *svg = rc || !nsnap ? NULL : fx_aprintf(ctx, "%s/mechanism.svg", dir);
    if (svg) {
        char *title = fx_aprintf(ctx, "the mechanism at %zu instants, %s", nsnap,
                                 w.planar ? "seen from +z" : "oblique view");
        rc = title ? draw(svg, nn, ed, ne, ly, nsnap, title, NULL, ctx) : fx_ctx_code(ctx);
        free(title);
        if (!rc)
            fprintf(md, "\n### The mechanism\n\nThe mechanism at %zu instants of the summary "
                    "window (`simulate --snapshots`, `simulate/snapshots.pvd` for ParaView): "
                    "each body's points joined in order, the meshes of flexible bodies by "
                    "their outer edges, true scale (elastic deformation not magnified).\n\n"
                    "![the mechanism](mechanism.svg)\n", nsnap);
    } else if (!rc && nsnap) rc = fx_ctx_code(ctx);
    free(svg);
    for (size_t i = 0; i < nsnap; i++) {
        fe_model_destroy(&m[i]);
        free(label[i]);
    }
    free(p2);
    free(ed);
    free(pvd);
    return rc;
}
