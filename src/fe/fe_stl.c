/* STL surfaces (binary or ASCII): the closed-surface check a volume mesher
 * needs, and the enclosed solid's volume, centre and inertia by the
 * divergence theorem (signed tetrahedra from the origin), a reference for
 * a mesh's mass properties that does not go through elements. */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <spawn.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "flexcms/fe.h"
#include "flexcms/io.h"

extern char **environ;

typedef struct stl {
    double *v;          /* 9 per triangle                                    */
    size_t n, cap;
} stl;

static fx_code push_tri(stl *s, const double *x, fx_ctx *ctx)
{
    if (s->n == s->cap) {
        const size_t cap = s->cap ? 2 * s->cap : 1024;
        double *v = fx_realloc(ctx, s->v, 9 * cap, sizeof *v);
        if (!v) return fx_ctx_code(ctx);
        s->v = v;
        s->cap = cap;
    }
    memcpy(s->v + 9 * s->n++, x, 9 * sizeof *x);
    return FX_OK;
}

static float le_float(const unsigned char *p)
{
    const uint32_t u = (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 |
                       (uint32_t)p[3] << 24;
    float f;
    memcpy(&f, &u, sizeof f);
    return f;
}

static fx_code read_binary(const char *path, const unsigned char *d, stl *s, fx_ctx *ctx)
{
    const size_t n = (size_t)d[80] | (size_t)d[81] << 8 | (size_t)d[82] << 16 |
                     (size_t)d[83] << 24;
    for (size_t t = 0; t < n; t++) {
        const unsigned char *p = d + 84 + 50 * t + 12;
        double x[9];
        for (int k = 0; k < 9; k++) {
            x[k] = le_float(p + 4 * k);
            if (!isfinite(x[k]))
                return FX_FAIL_AT_OFFSET(ctx, FX_EPARSE, path, p + 4 * k - d, "triangle %zu: "
                                         "a coordinate is not a finite number", t + 1);
        }
        if (push_tri(s, x, ctx)) return fx_ctx_code(ctx);
    }
    return FX_OK;
}

/* ASCII: facet normal ... outer loop, vertex x y z (3), endloop, endfacet. */
static fx_code read_ascii(const char *path, char *text, stl *s, fx_ctx *ctx)
{
    long line = 1;
    int nv = 0;
    double x[9];
    for (char *p = text; *p;) {
        char *eol = strchr(p, '\n');
        if (eol) *eol = 0;
        char *w = p;
        while (*w == ' ' || *w == '\t' || *w == '\r') w++;
        if (!strncmp(w, "vertex", 6) && (w[6] == ' ' || w[6] == '\t')) {
            if (nv == 3)
                return FX_FAIL_IN(ctx, FX_EPARSE, path, line, "a fourth vertex in a facet: "
                                  "expected triangles");
            char *q = w + 6;
            for (int k = 0; k < 3; k++) {
                char *end;
                errno = 0;
                x[3 * nv + k] = strtod(q, &end);
                if (end == q || errno == ERANGE || !isfinite(x[3 * nv + k]))
                    return FX_FAIL_IN(ctx, FX_EPARSE, path, line, "vertex: expected 3 "
                                      "numbers, got '%s'", w + 6);
                q = end;
            }
            nv++;
        } else if (!strncmp(w, "endloop", 7)) {
            if (nv != 3)
                return FX_FAIL_IN(ctx, FX_EPARSE, path, line, "endloop after %d vertices: "
                                  "expected 3", nv);
            if (push_tri(s, x, ctx)) return fx_ctx_code(ctx);
            nv = 0;
        }
        if (!eol) break;
        p = eol + 1;
        line++;
    }
    return FX_OK;
}

/* Vertex welding: the index of each corner in the sorted list of distinct
 * points (exact coordinates; STL writers repeat them bit for bit). */
static const double *sort_base;
static int cmp_vert(const void *a, const void *b)
{
    const double *x = sort_base + 3 * *(const size_t *)a, *y = sort_base + 3 * *(const size_t *)b;
    for (int k = 0; k < 3; k++)
        if (x[k] != y[k]) return x[k] < y[k] ? -1 : 1;
    return 0;
}

typedef struct edge {
    size_t a, b;        /* a < b                                              */
    int dir;            /* +1: a -> b in its triangle, -1: b -> a            */
    size_t tri;
} edge;

static int cmp_edge(const void *pa, const void *pb)
{
    const edge *x = pa, *y = pb;
    if (x->a != y->a) return x->a < y->a ? -1 : 1;
    if (x->b != y->b) return x->b < y->b ? -1 : 1;
    return (x->dir > y->dir) - (x->dir < y->dir);
}

static fx_code check_closed(const char *path, const stl *s, fx_ctx *ctx);

fx_code fe_stl_read(const char *path, double scale, fe_stl_props *out, fx_ctx *ctx)
{
    memset(out, 0, sizeof *out);
    FILE *f = fopen(path, "rb");
    if (!f) return FX_FAIL_IN(ctx, FX_EIO, path, 0, "cannot open: %s", strerror(errno));
    unsigned char *d = NULL;
    size_t len = 0, cap = 0;
    for (;;) {
        if (len + 65536 + 1 > cap) {
            cap = 2 * (len + 65536 + 1);
            unsigned char *t = fx_realloc(ctx, d, cap, 1);
            if (!t) {
                fclose(f);
                free(d);
                return fx_ctx_code(ctx);
            }
            d = t;
        }
        const size_t got = fread(d + len, 1, 65536, f);
        len += got;
        if (got < 65536) break;
    }
    const int err = ferror(f);
    fclose(f);
    if (err) {
        free(d);
        return FX_FAIL_IN(ctx, FX_EIO, path, 0, "read error");
    }
    d[len] = 0;
    stl s = {NULL, 0, 0};
    fx_code rc;
    const size_t nb = len >= 84 ? ((size_t)d[80] | (size_t)d[81] << 8 | (size_t)d[82] << 16 |
                                   (size_t)d[83] << 24) : 0;
    if (len >= 84 && 84 + 50 * nb == len)
        rc = read_binary(path, d, &s, ctx);
    else if (len >= 5 && !strncmp((const char *)d, "solid", 5))
        rc = read_ascii(path, (char *)d, &s, ctx);
    else
        rc = FX_FAIL_IN(ctx, FX_EPARSE, path, 1, "not an STL file: neither binary (84 + 50 n "
                        "bytes for its n triangles) nor ASCII ('solid ...')");
    free(d);
    if (!rc && s.n < 4)
        rc = FX_FAIL_IN(ctx, FX_EPARSE, path, 0, "%zu triangles: a closed surface needs 4 or "
                        "more", s.n);
    for (size_t i = 0; !rc && i < 9 * s.n; i++) s.v[i] *= scale;
    if (!rc) rc = check_closed(path, &s, ctx);
    if (!rc) {
        /* signed tetrahedra (0, a, b, c): V = a.(b x c) / 6, first moments
         * V (a + b + c) / 4, second moments V/20 (sum_k v_k v_k' + S S') */
        double V = 0.0, s1[3] = {0, 0, 0}, s2[9] = {0};
        for (size_t t = 0; t < s.n; t++) {
            const double *a = s.v + 9 * t, *b = a + 3, *c = a + 6;
            const double v = (a[0] * (b[1] * c[2] - b[2] * c[1]) -
                              a[1] * (b[0] * c[2] - b[2] * c[0]) +
                              a[2] * (b[0] * c[1] - b[1] * c[0])) / 6.0;
            double S[3];
            for (int k = 0; k < 3; k++) {
                S[k] = a[k] + b[k] + c[k];
                s1[k] += v * S[k] / 4.0;
            }
            for (int i = 0; i < 3; i++)
                for (int j = 0; j < 3; j++)
                    s2[i + 3 * j] += v / 20.0 * (a[i] * a[j] + b[i] * b[j] + c[i] * c[j] +
                                                 S[i] * S[j]);
            V += v;
        }
        if (!(V > 0.0)) {
            rc = FX_FAIL_IN(ctx, FX_EPARSE, path, 0, "the enclosed volume is %g: the "
                            "triangles face inwards (expected counter-clockwise seen from "
                            "outside)", V);
        } else {
            out->ntri = s.n;
            out->volume = V;
            for (int k = 0; k < 3; k++) out->centre[k] = s1[k] / V;
            /* second moments about the centre, then the tensor (unit density) */
            double c2[9];
            for (int i = 0; i < 3; i++)
                for (int j = 0; j < 3; j++)
                    c2[i + 3 * j] = s2[i + 3 * j] - V * out->centre[i] * out->centre[j];
            const double tr = c2[0] + c2[4] + c2[8];
            out->inertia[0] = tr - c2[0];
            out->inertia[1] = tr - c2[4];
            out->inertia[2] = tr - c2[8];
            out->inertia[3] = -c2[1];
            out->inertia[4] = -c2[5];
            out->inertia[5] = -c2[2];
            for (int k = 0; k < 3; k++) {
                out->lo[k] = INFINITY;
                out->hi[k] = -INFINITY;
            }
            for (size_t i = 0; i < 3 * s.n; i++)
                for (int k = 0; k < 3; k++) {
                    out->lo[k] = fmin(out->lo[k], s.v[3 * i + k]);
                    out->hi[k] = fmax(out->hi[k], s.v[3 * i + k]);
                }
        }
    }
    free(s.v);
    return rc;
}

/* Closed, consistently oriented, manifold: every edge in exactly two
 * triangles, once in each direction. */
static fx_code check_closed(const char *path, const stl *s, fx_ctx *ctx)
{
    const size_t nc = 3 * s->n;
    size_t *ord = fx_malloc(ctx, nc, sizeof *ord), *id = fx_malloc(ctx, nc, sizeof *id);
    edge *e = fx_malloc(ctx, nc, sizeof *e);
    fx_code rc = FX_OK;
    if (!ord || !id || !e) {
        rc = fx_ctx_code(ctx);
        goto done;
    }
    for (size_t i = 0; i < nc; i++) ord[i] = i;
    sort_base = s->v;
    qsort(ord, nc, sizeof *ord, cmp_vert);
    size_t nv = 0;
    for (size_t i = 0; i < nc; i++) {
        if (i && cmp_vert(&ord[i - 1], &ord[i])) nv++;
        id[ord[i]] = nv;
    }
    size_t ne = 0;
    for (size_t t = 0; t < s->n; t++)
        for (int k = 0; k < 3; k++) {
            const size_t p = id[3 * t + k], q = id[3 * t + (k + 1) % 3];
            if (p == q) {
                rc = FX_FAIL_IN(ctx, FX_EPARSE, path, 0, "triangle %zu is degenerate (two "
                                "equal corners at %g %g %g)", t + 1, s->v[9 * t + 3 * k],
                                s->v[9 * t + 3 * k + 1], s->v[9 * t + 3 * k + 2]);
                goto done;
            }
            e[ne++] = (edge){p < q ? p : q, p < q ? q : p, p < q ? 1 : -1, t};
        }
    qsort(e, ne, sizeof *e, cmp_edge);
    size_t open = 0, first = SIZE_MAX;
    for (size_t i = 0; i < ne;) {
        size_t j = i;
        while (j < ne && e[j].a == e[i].a && e[j].b == e[i].b) j++;
        if (!(j - i == 2 && e[i].dir == -1 && e[i + 1].dir == 1)) {
            open++;
            if (first == SIZE_MAX) first = i;
        }
        i = j;
    }
    if (open) {
        const size_t t = e[first].tri;
        rc = FX_FAIL_IN(ctx, FX_EPARSE, path, 0, "not a closed surface: %zu of its edges are "
                        "not shared by exactly two triangles facing the same way (one is an "
                        "edge of triangle %zu, near %g %g %g); a volume mesh needs a "
                        "watertight STL: repair it first (e.g. gmsh's or MeshLab's tools)",
                        open, t + 1, s->v[9 * t], s->v[9 * t + 1], s->v[9 * t + 2]);
    }
done:
    free(ord);
    free(id);
    free(e);
    return rc;
}

fx_code fe_stl_mesh(const char *gmsh, const char *stl, double size, const char *geo,
                    const char *msh, const char *log, fx_ctx *ctx)
{
    if (strpbrk(stl, "\"\\\n"))
        return FX_FAIL_IN(ctx, FX_EINVAL, stl, 0, "a mesh path with a quote, backslash or "
                          "newline cannot go into a gmsh .geo file");
    char *abs = realpath(stl, NULL);
    if (!abs) return FX_FAIL_IN(ctx, FX_EIO, stl, 0, "cannot open: %s", strerror(errno));
    fx_ofile *of = NULL;
    fx_code rc = fx_ofile_open(&of, geo, ctx);
    if (!rc) {
        fprintf(fx_ofile_stream(of), "// flexcms: the STL as the surface of one volume, "
                "tet10\nMerge \"%s\";\nSurface Loop(1) = {1};\nVolume(1) = {1};\n"
                "Physical Volume(\"LINK\") = {1};\nMesh.ElementOrder = 2;\n"
                "Mesh.CharacteristicLengthMax = %.17g;\n", abs, size);
        rc = fx_ofile_commit(&of, ctx);
    }
    free(abs);
    if (rc) return rc;
    char *tmp = fx_aprintf(ctx, "%s.tmp.msh", msh);
    if (!tmp) return fx_ctx_code(ctx);
    /* -pyinterpreter /bin/false: no Python runs */
    char *argv[] = {(char *)gmsh, "-nopopup", "-pyinterpreter", "/bin/false", "-3", "-format",
                    "msh41", (char *)geo, "-o", tmp, NULL};
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, log, O_WRONLY | O_CREAT | O_TRUNC, 0666);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
    pid_t pid;
    const double t0 = fx_wtime();
    int ws = 0, err = posix_spawnp(&pid, gmsh, &fa, NULL, argv, environ);
    posix_spawn_file_actions_destroy(&fa);
    if (err) {
        rc = FX_FAIL(ctx, FX_EEXTERN, "cannot run %s: %s (Debian: gmsh)", gmsh, strerror(err));
    } else {
        while (waitpid(pid, &ws, 0) < 0 && errno == EINTR) {}
        if (!WIFEXITED(ws) || WEXITSTATUS(ws) != 0)
            rc = FX_FAIL(ctx, FX_EEXTERN, "%s failed on %s (its messages: %s)", gmsh, geo, log);
        else if (rename(tmp, msh))
            rc = FX_FAIL_IN(ctx, FX_EIO, msh, 0, "cannot rename: %s", strerror(errno));
    }
    if (rc) unlink(tmp);
    else fx_timing_add(ctx, "gmsh", fx_wtime() - t0);
    free(tmp);
    return rc;
}
