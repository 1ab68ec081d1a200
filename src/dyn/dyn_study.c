/* The study file (YAML, docs/study-file.md): a mechanism, its analysis and
 * its outputs, read with libfyaml.  Every error names the file, the line and
 * the column of the offending node and what was expected. */
#include <libfyaml.h>
#include <stdarg.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "dyn_impl.h"
#include "dyn_study_impl.h"
#include "flexcms/io.h"
#include "flexcms/yaml.h"

typedef struct rd {
    const char *path;
    dyn_study *st;
    fx_ctx *ctx;
    char *w, *nm;            /* scratch text of where() and of names (owned)  */
    size_t npkg;             /* the caller's packages NAME=DIR (--package),   */
    const char *const *pkg;  /* before the study's robot: packages:           */
} rd;

/* fmt's text into *slot (its old text freed): names and places of any
 * length.  NULL out of memory (recorded in ctx). */
static const char *scratch(char **slot, fx_ctx *ctx, const char *fmt, ...) FX_PRINTF(3, 4);
static const char *scratch(char **slot, fx_ctx *ctx, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    char *t = fx_vaprintf(ctx, fmt, ap);
    va_end(ap);
    free(*slot);
    *slot = t;
    return t;
}

static fx_code fail_at(rd *r, struct fy_node *n, const char *fmt, ...) FX_PRINTF(3, 4);
static fx_code fail_at(rd *r, struct fy_node *n, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    const fx_code rc = fx_yaml_vfail(r->ctx, r->path, n, fmt, ap);
    va_end(ap);
    return rc;
}

/* Says a library error at a node of the file (its line and column). */
static fx_code relocate(rd *r, struct fy_node *n)
{
    int line, col;
    fx_yaml_mark(n, &line, &col);
    if (col > 0) return FX_PREFIX_IN(r->ctx, FX_EPARSE, r->path, line, "column %d", col);
    return FX_PREFIX_IN(r->ctx, FX_EPARSE, r->path, line, "%s", "");
}

/* "path:line:column" of n, in r's scratch (valid until the next where). */
static const char *where(rd *r, struct fy_node *n)
{
    int line, col;
    fx_yaml_mark(n, &line, &col);
    return scratch(&r->w, r->ctx, "%s:%d:%d", r->path, line, col);
}

/* Short names for the shared YAML helpers, used on every line below. */
static struct fy_node *get(struct fy_node *map, const char *key)
{
    return fx_yaml_get(map, key);
}

static const char *scalar(struct fy_node *n) { return fx_yaml_scalar(n); }

/* Only the listed keys may appear: a typo is an error, not silence. */
static fx_code check_keys(rd *r, struct fy_node *map, const char *what,
                          const char *const *keys)
{
    return fx_yaml_check_keys(r->ctx, r->path, map, what, keys);
}

static fx_code num(rd *r, struct fy_node *n, const char *what, double *out)
{
    const char *s = scalar(n);
    if (!s || !fx_parse_double(s, out))
        return fail_at(r, n, "%s: expected a number, got '%s'", what,
                       s ? s : n ? "a mapping or list" : "nothing");
    return FX_OK;
}

/* Optional number under key: *out unchanged when absent. */
static fx_code opt_num(rd *r, struct fy_node *map, const char *key, const char *what,
                       double *out)
{
    struct fy_node *n = get(map, key);
    if (!n) return FX_OK;
    char *w = fx_aprintf(r->ctx, "%s: '%s'", what, key);
    const fx_code rc = w ? num(r, n, w, out) : fx_ctx_code(r->ctx);
    free(w);
    return rc;
}

static fx_code req_num(rd *r, struct fy_node *map, const char *key, const char *what,
                       double *out)
{
    if (!get(map, key)) return fail_at(r, map, "%s: '%s' is required", what, key);
    return opt_num(r, map, key, what, out);
}

/* A list of nmin..nmax numbers. */
static fx_code vec(rd *r, struct fy_node *n, const char *what, double *v, int nmin, int nmax,
                   int *count)
{
    if (!n || fy_node_get_type(n) != FYNT_SEQUENCE)
        return fail_at(r, n, "%s: expected a list of %d numbers", what, nmin);
    int c = fy_node_sequence_item_count(n);
    if (c < nmin || c > nmax)
        return fail_at(r, n, "%s: expected %d%s numbers, got %d", what, nmin,
                       nmax > nmin ? " or more" : "", c);
    for (int i = 0; i < c; i++)
        if (num(r, fy_node_sequence_get_by_index(n, i), what, &v[i])) return fx_ctx_code(r->ctx);
    if (count) *count = c;
    return FX_OK;
}

static fx_code str(rd *r, struct fy_node *map, const char *key, const char *what,
                   const char **out, int required)
{
    struct fy_node *n = get(map, key);
    if (!n) {
        if (required) return fail_at(r, map, "%s: '%s' is required", what, key);
        return FX_OK;
    }
    const char *s = scalar(n);
    if (!s) return fail_at(r, n, "%s: '%s' must be a text value", what, key);
    *out = s;
    return FX_OK;
}

static fx_code find_point(rd *r, struct fy_node *n, const char *what, size_t *p)
{
    const char *s = scalar(n);
    if (!s) return fail_at(r, n, "%s: expected a point name 'body.point'", what);
    if (!dyn_point_find(r->st->m, s, p))
        return fail_at(r, n, "%s: no point '%s' (points are named 'body.point', e.g. "
                       "'ground.O2')", what, s);
    return FX_OK;
}

static fx_code read_points(rd *r, struct fy_node *pts, size_t body, const char *bname, int flex)
{
    if (!pts) return FX_OK;
    if (fy_node_get_type(pts) != FYNT_MAPPING)
        return fail_at(r, pts, "body '%s': points: expected a mapping name: %s", bname,
                       flex ? "node id" : "[x, y]");
    void *it = NULL;
    struct fy_node_pair *p;
    while ((p = fy_node_mapping_iterate(pts, &it))) {
        const char *k = scalar(fy_node_pair_key(p));
        struct fy_node *v = fy_node_pair_value(p);
        const char *name = scratch(&r->nm, r->ctx, "%s.%s", bname, k ? k : "?");
        if (!name) return fx_ctx_code(r->ctx);
        fx_code rc;
        if (flex) {
            double id;
            if (num(r, v, "point: interface node id", &id)) return fx_ctx_code(r->ctx);
            rc = dyn_add_node_point(r->st->m, body, name, (long)id, NULL, r->ctx);
        } else {
            double x[3] = {0, 0, 0};
            if (vec(r, v, "point: coordinates", x, 2, 3, NULL)) return fx_ctx_code(r->ctx);
            rc = dyn_add_point(r->st->m, body, name, x, NULL, r->ctx);
        }
        if (rc) return relocate(r, v);
    }
    return FX_OK;
}

/* The mesh a flexible body was reduced from, for the animation. */
static fx_code read_mesh(rd *r, struct fy_node *at, const char *path, size_t body)
{
    dyn_study *st = r->st;
    fe_model *fm = NULL;
    fe_read_opts ro = {0};
    const size_t d = st->m->dim == 3 ? 3 : 2;
    ro.dim = (int)d;
    ro.mesh_only = 1;
    if (fe_model_read(path, &ro, &fm, r->ctx)) return fx_ctx_code(r->ctx);
    const dyn__body *b = &st->m->bodies[body];
    const size_t nn = fe_model_nnodes(fm), nf = b->nf;
    double *W = fx_calloc(r->ctx, d * nf * nn + 1, sizeof *W);
    dyn__mesh *ms = fx_realloc(r->ctx, st->mesh, st->nmesh + 1, sizeof *ms);
    if (!W || !ms) {
        free(W);
        fe_model_destroy(&fm);
        return fx_ctx_code(r->ctx);
    }
    st->mesh = ms;
    size_t found = 0;
    for (size_t k = 0; k < nn; k++) {
        const long id = fe_model_node_id(fm, k);
        int all = 1;
        for (size_t c = 0; c < d; c++)
            all &= dyn__recovery_row(b, id, (int)c + 1, W + d * nf * k + c * nf);
        found += (size_t)all;
    }
    if (!found) {
        free(W);
        fe_model_destroy(&fm);
        return fail_at(r, at, "mesh '%s': none of its nodes has recovery rows in the body "
                       "file (reduce with --recover)", path);
    }
    st->mesh[st->nmesh].body = body;
    st->mesh[st->nmesh].fm = fm;
    st->mesh[st->nmesh].W = W;
    st->nmesh++;
    return FX_OK;
}

/* A flexible body's modes: (a count, all or physical; default all, in
 * modal coordinates) and damping: into fo. */
static fx_code read_modes_damping(rd *r, struct fy_node *b, dyn_flex_opts *fo)
{
    fo->rediag = 1;
    struct fy_node *mn = get(b, "modes");
    if (mn) {
        const char *s = scalar(mn);
        double v;
        if (s && !strcmp(s, "physical")) fo->rediag = 0;
        else if (s && !strcmp(s, "all")) fo->nmodes = 0;
        else if (num(r, mn, "modes: a count, 'all' or 'physical'", &v)) return fx_ctx_code(r->ctx);
        else fo->nmodes = (size_t)v;
    }
    struct fy_node *dn = get(b, "damping");
    if (dn) {
        static const char *const dk[] = {"alpha", "beta", "ratios", "at_hz", "modal", NULL};
        if (check_keys(r, dn, "damping", dk)) return fx_ctx_code(r->ctx);
        if (get(dn, "modal")) {
            int c;
            fo->damping = DYN_DAMP_MODAL;
            if (vec(r, get(dn, "modal"), "damping: modal ratios", fo->zeta, 1, 16, &c))
                return fx_ctx_code(r->ctx);
            fo->nzeta = (size_t)c;
            for (int k = 0; k < c; k++)
                if (!(fo->zeta[k] >= 0))
                    return fail_at(r, get(dn, "modal"), "damping: modal ratio %d is %g; "
                                   "damping ratios must be >= 0 (a negative one feeds "
                                   "energy in)", k + 1, fo->zeta[k]);
        } else if (get(dn, "ratios")) {
            fo->damping = DYN_DAMP_TWO_RATIOS;
            if (vec(r, get(dn, "ratios"), "damping: two ratios", fo->zeta, 2, 2, NULL) ||
                vec(r, get(dn, "at_hz"), "damping: at_hz, the two frequencies", fo->freq_hz,
                    2, 2, NULL))
                return fx_ctx_code(r->ctx);
            if (!(fo->zeta[0] >= 0 && fo->zeta[1] >= 0))
                return fail_at(r, get(dn, "ratios"), "damping: ratios %g, %g; damping ratios "
                               "must be >= 0", fo->zeta[0], fo->zeta[1]);
        } else {
            fo->damping = DYN_DAMP_RAYLEIGH;
            if (opt_num(r, dn, "alpha", "damping", &fo->alpha) ||
                opt_num(r, dn, "beta", "damping", &fo->beta))
                return fx_ctx_code(r->ctx);
            if (!(fo->alpha >= 0 && fo->beta >= 0))
                return fail_at(r, dn, "damping: alpha = %g, beta = %g; Rayleigh coefficients "
                               "must be >= 0", fo->alpha, fo->beta);
        }
    }
    return FX_OK;
}

static fx_code read_flex(rd *r, struct fy_node *b, const char *name, const dyn_pose *pose,
                         size_t *id)
{
    static const char *const keys[] = {"name", "type", "file", "reference", "nodes", "modes",
                                       "damping", "position", "angle", "quat", "rotation",
                                       "velocity", "angular_velocity", "points", "gauges",
                                       "mesh", "dh_origin", "stiffening", NULL};
    if (check_keys(r, b, "flexible body", keys)) return fx_ctx_code(r->ctx);
    const char *file = NULL, *ref = "pinned", *stiff = NULL;
    if (str(r, b, "file", "flexible body", &file, 1) ||
        str(r, b, "reference", "flexible body", &ref, 0) ||
        str(r, b, "stiffening", "flexible body", &stiff, 0))
        return fx_ctx_code(r->ctx);
    dyn_flex_opts fo = {0};
    if (stiff && !strcmp(stiff, "on")) fo.stiffening = DYN_STIFF_ON;
    else if (stiff && !strcmp(stiff, "off")) fo.stiffening = DYN_STIFF_OFF;
    else if (stiff) return fail_at(r, get(b, "stiffening"), "stiffening: expected 'on' or "
                                   "'off', got '%s'", stiff);
    if (!strcmp(ref, "pinned")) fo.ref = DYN_REF_PINNED;
    else if (!strcmp(ref, "clamped")) fo.ref = DYN_REF_CLAMPED;
    else return fail_at(r, get(b, "reference"), "reference: expected 'pinned' or 'clamped', "
                        "got '%s'", ref);
    double nodes[3] = {0, 0, 0};
    int nn = 0;
    const int d3 = r->st->m->dim == 3;
    if (vec(r, get(b, "nodes"), d3 ? "nodes: the reference nodes [A, B] or [A, B, C] (clamped: "
            "[A])" : "nodes: the reference nodes [A, B] (clamped: [A])", nodes,
            fo.ref == DYN_REF_PINNED ? 2 : 1, d3 ? 3 : 2, &nn))
        return fx_ctx_code(r->ctx);
    fo.node_a = (long)nodes[0];
    fo.node_b = (long)nodes[1];
    fo.node_c = (long)nodes[2];
    if (read_modes_damping(r, b, &fo)) return fx_ctx_code(r->ctx);
    /* the body file, relative to the study's folder */
    const char *slash = strrchr(r->path, '/');
    const int dirlen = slash ? (int)(slash - r->path) : 0;
    const char *full = file[0] != '/' && slash
                           ? scratch(&r->nm, r->ctx, "%.*s/%s", dirlen, r->path, file)
                           : scratch(&r->nm, r->ctx, "%s", file);
    red_body *rb = NULL;
    if (!full || red_body_read(full, &rb, r->ctx)) return fx_ctx_code(r->ctx);
    if (dyn_add_flexible(r->st->m, name, &rb, &fo, pose, id, r->ctx)) return relocate(r, b);
    const char *mesh = NULL;
    if (str(r, b, "mesh", "flexible body", &mesh, 0)) return fx_ctx_code(r->ctx);
    if (mesh) {
        full = mesh[0] != '/' && slash ? scratch(&r->nm, r->ctx, "%.*s/%s", dirlen, r->path, mesh)
                                       : scratch(&r->nm, r->ctx, "%s", mesh);
        if (!full || read_mesh(r, get(b, "mesh"), full, *id)) return fx_ctx_code(r->ctx);
    }
    return FX_OK;
}

static fx_code read_gauges(rd *r, struct fy_node *gs, size_t body, const char *bname)
{
    if (!gs) return FX_OK;
    if (fy_node_get_type(gs) != FYNT_SEQUENCE)
        return fail_at(r, gs, "gauges: expected a list");
    static const char *const keys[] = {"name", "nodes", "x1", "x2", "xi", "y", "offset", "E",
                                       NULL};
    const int d3 = r->st->m->dim == 3;
    for (int i = 0; i < fy_node_sequence_item_count(gs); i++) {
        struct fy_node *g = fy_node_sequence_get_by_index(gs, i);
        if (check_keys(r, g, "gauge", keys)) return fx_ctx_code(r->ctx);
        const char *gname = NULL;
        double nodes[2], x1[3] = {0}, x2[3] = {0}, xi = 0.5, y = 0.0, E = 0.0, off[3] = {0};
        if (get(g, d3 ? "y" : "offset"))
            return fail_at(r, get(g, d3 ? "y" : "offset"), d3 ? "gauge: a spatial gauge's "
                           "fibre is offset: [x, y, z] (from the beam axis, body coordinates)"
                           : "gauge: a planar gauge's fibre is y, its offset from the axis");
        if (str(r, g, "name", "gauge", &gname, 1) ||
            vec(r, get(g, "nodes"), "gauge: nodes [n1, n2] of a beam element", nodes, 2, 2,
                NULL) ||
            vec(r, get(g, "x1"), "gauge: x1, coordinates of n1 in the body", x1, 2, 3, NULL) ||
            vec(r, get(g, "x2"), "gauge: x2, coordinates of n2 in the body", x2, 2, 3, NULL) ||
            opt_num(r, g, "xi", "gauge", &xi) || opt_num(r, g, "y", "gauge", &y) ||
            (get(g, "offset") && vec(r, get(g, "offset"), "gauge: offset [x, y, z] of the "
                                     "fibre from the beam axis", off, 3, 3, NULL)) ||
            opt_num(r, g, "E", "gauge", &E))
            return fx_ctx_code(r->ctx);
        if (!d3) {             /* y along the element's normal (-sin, cos) */
            const double dx = x2[0] - x1[0], dy = x2[1] - x1[1], L = hypot(dx, dy);
            off[0] = L > 0 ? -y * dy / L : 0.0;
            off[1] = L > 0 ? y * dx / L : 0.0;
        }
        const char *name = scratch(&r->nm, r->ctx, "%s.%s", bname, gname);
        if (!name) return fx_ctx_code(r->ctx);
        if (dyn_add_gauge(r->st->m, body, name, (long)nodes[0], x1, (long)nodes[1], x2, xi, off,
                          E, NULL, r->ctx))
            return relocate(r, g);
    }
    return FX_OK;
}

/* A body's pose: position, and the planar angle or the spatial
 * orientation (quat: Euler parameters, or rotation: {axis, angle}). */
static fx_code read_pose(rd *r, struct fy_node *b, dyn_pose *pose)
{
    const int d3 = r->st->m->dim == 3;
    if (get(b, "position") &&
        vec(r, get(b, "position"), "body: position", pose->pos, d3 ? 3 : 2, 3, NULL))
        return fx_ctx_code(r->ctx);
    if (!d3) {
        if (get(b, "quat") || get(b, "rotation"))
            return fail_at(r, get(b, "quat") ? get(b, "quat") : get(b, "rotation"),
                           "body: quat and rotation are for spatial studies (dim: 3); a "
                           "planar body has angle");
        return opt_num(r, b, "angle", "body", &pose->angle);
    }
    if (get(b, "angle"))
        return fail_at(r, get(b, "angle"), "body: a spatial body's orientation is quat: [e0, "
                       "e1, e2, e3] or rotation: {axis: [x, y, z], angle: A}");
    struct fy_node *qn = get(b, "quat"), *rn = get(b, "rotation");
    if (qn && rn) return fail_at(r, rn, "body: give quat or rotation, not both");
    if (qn) {
        if (vec(r, qn, "body: quat (Euler parameters e0, e1, e2, e3)", pose->quat, 4, 4, NULL))
            return fx_ctx_code(r->ctx);
        const double *e = pose->quat;
        if (!(e[0] * e[0] + e[1] * e[1] + e[2] * e[2] + e[3] * e[3] > 0))
            return fail_at(r, qn, "body: quat must not be zero");
    }
    if (rn) {
        static const char *const keys[] = {"axis", "angle", NULL};
        double ax[3], a = 0.0;
        if (check_keys(r, rn, "rotation", keys) ||
            vec(r, get(rn, "axis"), "rotation: axis", ax, 3, 3, NULL) ||
            req_num(r, rn, "angle", "rotation", &a))
            return fx_ctx_code(r->ctx);
        const double L = sqrt(ax[0] * ax[0] + ax[1] * ax[1] + ax[2] * ax[2]);
        if (!(L > 0)) return fail_at(r, get(rn, "axis"), "rotation: the axis is zero");
        pose->quat[0] = cos(a / 2);
        for (int i = 0; i < 3; i++) pose->quat[1 + i] = sin(a / 2) * ax[i] / L;
    }
    return FX_OK;
}

/* A body's initial velocity: its frame origin's (global) and its angular
 * velocity (planar: a number, about z; spatial: global components). */
static fx_code read_velocity(rd *r, struct fy_node *b, size_t id)
{
    const int d3 = r->st->m->dim == 3;
    struct fy_node *vn = get(b, "velocity"), *wn = get(b, "angular_velocity");
    if (!vn && !wn) return FX_OK;
    double v[3] = {0, 0, 0}, w[3] = {0, 0, 0};
    if (vn && vec(r, vn, d3 ? "body: velocity [vx, vy, vz]" : "body: velocity [vx, vy]", v,
                  d3 ? 3 : 2, d3 ? 3 : 2, NULL))
        return fx_ctx_code(r->ctx);
    if (wn && d3 && vec(r, wn, "body: angular_velocity [wx, wy, wz]", w, 3, 3, NULL))
        return fx_ctx_code(r->ctx);
    if (wn && !d3 && opt_num(r, b, "angular_velocity", "body (planar: rad/s about z)", &w[2]))
        return fx_ctx_code(r->ctx);
    for (int i = 0; i < 3; i++)
        if (!isfinite(v[i]) || !isfinite(w[i]))
            return fail_at(r, isfinite(v[i]) ? wn : vn, "body: the initial velocity must be "
                           "finite");
    if (dyn_body_initial_velocity(r->st->m, id, v, w, r->ctx)) return relocate(r, b);
    return FX_OK;
}

/* One body of the list (or an arm link, pose given, *id out). */
static fx_code read_body(rd *r, struct fy_node *b, const char *name, const char *type,
                         const dyn_pose *pose, size_t *idout)
{
    const int d3 = r->st->m->dim == 3;
    size_t id = 0;
    int flex = 0;
    if (!strcmp(type, "rigid")) {
        static const char *const keys[] = {"name", "type", "mass", "com", "inertia",
                                           "position", "angle", "quat", "rotation", "velocity",
                                           "angular_velocity", "points", "dh_origin", NULL};
        if (check_keys(r, b, "rigid body", keys)) return fx_ctx_code(r->ctx);
        dyn_rigid rg = {0, {0, 0, 0}, 0, {0}};
        int ni = 0;
        if (req_num(r, b, "mass", "rigid body", &rg.mass) ||
            (get(b, "com") && vec(r, get(b, "com"), "body: com", rg.com, 2, 3, NULL)))
            return fx_ctx_code(r->ctx);
        if (!d3 && opt_num(r, b, "inertia", "rigid body", &rg.inertia)) return fx_ctx_code(r->ctx);
        if (d3 && get(b, "inertia")) {
            if (vec(r, get(b, "inertia"), "rigid body: inertia [Ixx, Iyy, Izz] or [Ixx, Iyy, "
                    "Izz, Ixy, Iyz, Izx] about the centre of mass", rg.inertia3, 3, 6, &ni))
                return fx_ctx_code(r->ctx);
            if (ni != 3 && ni != 6)
                return fail_at(r, get(b, "inertia"), "rigid body: inertia: expected 3 or 6 "
                               "numbers, got %d", ni);
        }
        if (dyn_add_rigid(r->st->m, name, &rg, pose, &id, r->ctx)) return relocate(r, b);
    } else if (!strcmp(type, "flexible")) {
        flex = 1;
        if (read_flex(r, b, name, pose, &id)) return fx_ctx_code(r->ctx);
    } else {
        return fail_at(r, get(b, "type"), "body type: expected 'rigid' or 'flexible', got "
                       "'%s'", type);
    }
    if (read_points(r, get(b, "points"), id, name, flex) ||
        (flex && read_gauges(r, get(b, "gauges"), id, name)) || read_velocity(r, b, id))
        return fx_ctx_code(r->ctx);
    if (idout) *idout = id;
    return FX_OK;
}

static fx_code read_bodies(rd *r, struct fy_node *root)
{
    struct fy_node *gr = get(root, "ground");
    if (gr) {
        static const char *const gk[] = {"points", NULL};
        if (check_keys(r, gr, "ground", gk) || read_points(r, get(gr, "points"), 0, "ground", 0))
            return fx_ctx_code(r->ctx);
    }
    struct fy_node *bs = get(root, "bodies");
    if (!bs && (get(root, "arm") || get(root, "robot"))) return FX_OK;
    if (!bs || fy_node_get_type(bs) != FYNT_SEQUENCE)
        return fail_at(r, bs ? bs : root, "bodies: expected a list of bodies");
    for (int i = 0; i < fy_node_sequence_item_count(bs); i++) {
        struct fy_node *b = fy_node_sequence_get_by_index(bs, i);
        const char *name = NULL, *type = "rigid";
        if (str(r, b, "name", "body", &name, 1) || str(r, b, "type", "body", &type, 0))
            return fx_ctx_code(r->ctx);
        dyn_pose pose = {{0, 0, 0}, 0, {0}};
        if (get(b, "dh_origin"))
            return fail_at(r, get(b, "dh_origin"), "body '%s': dh_origin is for arm links", name);
        if (read_pose(r, b, &pose)) return fx_ctx_code(r->ctx);
        if (read_body(r, b, name, type, &pose, NULL)) return fx_ctx_code(r->ctx);
    }
    return FX_OK;
}

/* The homogeneous transform (4 x 4, column-major) of one DH row at angle
 * theta. */
static void dh_transform(const double row[4], double theta, double T[16])
{
    const double a = row[0], al = row[1], d = row[2];
    const double ct = cos(theta), st = sin(theta), ca = cos(al), sa = sin(al);
    /* columns: x_i, y_i, z_i, origin (seed 002, (3-3)) */
    const double t[16] = {ct, st, 0, 0, -st * ca, ct * ca, sa, 0,
                          st * sa, -ct * sa, ca, 0, a * ct, a * st, d, 1};
    memcpy(T, t, sizeof t);
}

static void mat4_mul(const double A[16], const double B[16], double C[16])
{
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            double sum = 0.0;
            for (int k = 0; k < 4; k++) sum += A[i + 4 * k] * B[k + 4 * j];
            C[i + 4 * j] = sum;
        }
}

/* T_0k = A_1 ... A_{k+1} at the angles th. */
static void arm_frame(const dyn__arm *a, size_t k, const double *th, double T[16])
{
    double Ti[16], P[16];
    static const double I4[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    memcpy(T, I4, sizeof I4);
    for (size_t i = 0; i <= k; i++) {
        dh_transform(a->dh[i], th[i], Ti);
        mat4_mul(T, Ti, P);
        memcpy(T, P, sizeof P);
    }
}

void dyn__arm_point(const dyn__arm *a, size_t k, const double *th, const double x[3],
                    double out[3])
{
    double T[16];
    arm_frame(a, k, th, T);
    const double y[3] = {x[0] - a->off[k][0], x[1] - a->off[k][1], x[2] - a->off[k][2]};
    for (int i = 0; i < 3; i++)
        out[i] = T[i] * y[0] + T[i + 4] * y[1] + T[i + 8] * y[2] + T[i + 12];
}

/* Euler parameters of a rotation matrix (column-major 4 x 4's upper 3 x 3),
 * by the largest of the four squares (Shepperd). */
static void rot_quat(const double T[16], double e[4])
{
    const double r00 = T[0], r11 = T[5], r22 = T[10], tr = r00 + r11 + r22;
    const double r10 = T[1], r01 = T[4], r20 = T[2], r02 = T[8], r21 = T[6], r12 = T[9];
    const double c[4] = {1 + tr, 1 + 2 * r00 - tr, 1 + 2 * r11 - tr, 1 + 2 * r22 - tr};
    int k = 0;
    for (int i = 1; i < 4; i++)
        if (c[i] > c[k]) k = i;
    const double s = 0.5 * sqrt(c[k]), f = 0.25 / s;
    if (k == 0) {
        e[0] = s; e[1] = (r21 - r12) * f; e[2] = (r02 - r20) * f; e[3] = (r10 - r01) * f;
    } else if (k == 1) {
        e[1] = s; e[0] = (r21 - r12) * f; e[2] = (r01 + r10) * f; e[3] = (r02 + r20) * f;
    } else if (k == 2) {
        e[2] = s; e[0] = (r02 - r20) * f; e[1] = (r01 + r10) * f; e[3] = (r12 + r21) * f;
    } else {
        e[3] = s; e[0] = (r10 - r01) * f; e[1] = (r02 + r20) * f; e[2] = (r12 + r21) * f;
    }
}

/* arm: {dh: [[a, alpha, d, theta0], ...], links: [body, ...], joints: [names],
 * tool: [x, y, z]}: link i is a body (rigid or flexible, as in bodies:,
 * without a pose) whose frame is DH frame i as posed at theta0; joint i is
 * a revolute joint about z_{i-1} between link i-1 (the ground for i = 1)
 * and link i, at the origin of frame i-1, named joints[i] (default J1..). */
static fx_code read_arm(rd *r, struct fy_node *root)
{
    struct fy_node *an = get(root, "arm");
    if (!an) return FX_OK;
    dyn_model *m = r->st->m;
    if (m->dim != 3) return fail_at(r, an, "arm: a DH arm needs a spatial study (dim: 3)");
    static const char *const keys[] = {"dh", "links", "joints", "tool", NULL};
    if (check_keys(r, an, "arm", keys)) return fx_ctx_code(r->ctx);
    struct fy_node *dh = get(an, "dh"), *ls = get(an, "links"), *js = get(an, "joints");
    if (!dh || fy_node_get_type(dh) != FYNT_SEQUENCE || fy_node_sequence_item_count(dh) < 1 ||
        fy_node_sequence_item_count(dh) > DYN__ARM_MAX)
        return fail_at(r, dh ? dh : an, "arm: dh: expected a list of 1 to %d rows [a, alpha, d, "
                       "theta0]", DYN__ARM_MAX);
    const size_t n = (size_t)fy_node_sequence_item_count(dh);
    if (!ls || fy_node_get_type(ls) != FYNT_SEQUENCE ||
        (size_t)fy_node_sequence_item_count(ls) != n)
        return fail_at(r, ls ? ls : an, "arm: links: expected a list of %zu bodies, one per dh "
                       "row", n);
    if (js && (fy_node_get_type(js) != FYNT_SEQUENCE ||
               (size_t)fy_node_sequence_item_count(js) != n))
        return fail_at(r, js, "arm: joints: expected a list of %zu joint names", n);
    dyn__arm *a = fx_calloc(r->ctx, 1, sizeof *a);
    if (!a) return fx_ctx_code(r->ctx);
    r->st->arm = a;
    a->n = n;
    double th[DYN__ARM_MAX];
    for (size_t i = 0; i < n; i++) {
        if (vec(r, fy_node_sequence_get_by_index(dh, (int)i), "arm: dh row [a, alpha, d, theta0]",
                a->dh[i], 4, 4, NULL))
            return fx_ctx_code(r->ctx);
        th[i] = a->dh[i][3];
    }
    size_t prev_body = 0, prev_pt = 0;
    const char *pn;
    const double z3[3] = {0, 0, 0}, ez[3] = {0, 0, 1};
    if (!dyn_point_find(m, "ground.j1", &prev_pt) &&
        dyn_add_point(m, 0, "ground.j1", z3, &prev_pt, r->ctx))
        return relocate(r, an);
    for (size_t i = 0; i < n; i++) {
        struct fy_node *b = fy_node_sequence_get_by_index(ls, (int)i);
        const char *name = NULL, *type = "rigid";
        if (str(r, b, "name", "arm link", &name, 1) || str(r, b, "type", "arm link", &type, 0))
            return fx_ctx_code(r->ctx);
        if (get(b, "position") || get(b, "quat") || get(b, "rotation") || get(b, "angle"))
            return fail_at(r, b, "arm link '%s': its pose comes from the dh rows", name);
        /* dh_origin: where DH frame i's origin is in the body's coordinates
         * (a flexible link keeps its mesh coordinates) */
        double *off = a->off[i];
        if (get(b, "dh_origin") &&
            vec(r, get(b, "dh_origin"), "arm link: dh_origin [x, y, z]", off, 3, 3, NULL))
            return fx_ctx_code(r->ctx);
        double T[16];
        arm_frame(a, i, th, T);
        dyn_pose pose = {{T[12], T[13], T[14]}, 0.0, {1, 0, 0, 0}};
        for (int k = 0; k < 3; k++)
            pose.pos[k] -= T[k] * off[0] + T[k + 4] * off[1] + T[k + 8] * off[2];
        rot_quat(T, pose.quat);
        size_t id;
        if (read_body(r, b, name, type, &pose, &id)) return fx_ctx_code(r->ctx);
        /* the joint point on link i: the origin of frame i-1 in frame i */
        double o[3] = {0, 0, 0};
        if (i > 0) {
            double Tp[16];
            arm_frame(a, i - 1, th, Tp);
            for (int k = 0; k < 3; k++)
                o[k] = T[4 * k] * (Tp[12] - T[12]) + T[4 * k + 1] * (Tp[13] - T[13]) +
                       T[4 * k + 2] * (Tp[14] - T[14]);
        } else {
            for (int k = 0; k < 3; k++)
                o[k] = -(T[4 * k] * T[12] + T[4 * k + 1] * T[13] + T[4 * k + 2] * T[14]);
        }
        for (int k = 0; k < 3; k++) o[k] += off[k];
        size_t pb, pnext, jid;
        if (!(pn = scratch(&r->nm, r->ctx, "%s.j%zu", name, i + 1))) return fx_ctx_code(r->ctx);
        if (m->bodies[id].kind == DYN__FLEX) {
            if (!dyn_point_find(m, pn, &pb))
                return fail_at(r, b, "arm link '%s' is flexible: give its joint points as "
                               "interface nodes (points: {j%zu: NODE, j%zu: NODE})", name, i + 1,
                               i + 2);
        } else if (dyn_add_point(m, id, pn, o, &pb, r->ctx)) {
            return relocate(r, b);
        }
        const char *jn = NULL;
        char jdef[32];
        snprintf(jdef, sizeof jdef, "J%zu", i + 1);
        jn = jdef;
        if (js && !(jn = scalar(fy_node_sequence_get_by_index(js, (int)i))))
            return fail_at(r, fy_node_sequence_get_by_index(js, (int)i), "arm: joints: expected "
                           "a name");
        /* axis z_{i-1} in link i-1's frame (the ground's for the first) */
        if (dyn_add_joint(m, DYN_REVOLUTE, jn, prev_pt, pb, ez, &jid, r->ctx) ||
            dyn_joint_posed(m, jid, th[i], r->ctx))
            return relocate(r, b);
        a->joint[i] = jid;
        a->body[i] = id;
        /* the next joint's point on this link: its frame origin */
        if (!(pn = scratch(&r->nm, r->ctx, "%s.j%zu", name, i + 2))) return fx_ctx_code(r->ctx);
        if (i + 1 < n) {
            if (m->bodies[id].kind == DYN__FLEX) {
                if (!dyn_point_find(m, pn, &pnext))
                    return fail_at(r, b, "arm link '%s' is flexible: give point j%zu as an "
                                   "interface node", name, i + 2);
            } else if (dyn_add_point(m, id, pn, off, &pnext, r->ctx)) {
                return relocate(r, b);
            }
            prev_pt = pnext;
        }
        prev_body = id;
    }
    struct fy_node *tn = get(an, "tool");
    if (tn) {
        double x[3];
        if (vec(r, tn, "arm: tool [x, y, z] in the last link's frame", x, 3, 3, NULL))
            return fx_ctx_code(r->ctx);
        if (!(pn = scratch(&r->nm, r->ctx, "%s.tool", m->bodies[prev_body].name)))
            return fx_ctx_code(r->ctx);
        for (int k = 0; k < 3; k++) x[k] += a->off[n - 1][k];
        if (dyn_add_point(m, prev_body, pn, x, NULL, r->ctx)) return relocate(r, tn);
    }
    return FX_OK;
}

/* A path of the study file (relative to its folder), allocated. */
static char *study_path(rd *r, const char *file)
{
    const char *slash = strrchr(r->path, '/');
    const int n = file[0] != '/' && slash ? (int)(slash - r->path) + 1 : 0;
    char *p = fx_malloc(r->ctx, (size_t)n + strlen(file) + 1, 1);
    if (p) sprintf(p, "%.*s%s", n, r->path, file);
    return p;
}

/* robot: flexible: {LINK: {file: BODY.h5, modes, damping, stiffening}}: the
 * reduced bodies (flexcms link) of the flexible links, per link. */
static fx_code read_robot_flex(rd *r, struct fy_node *fl, const dyn_urdf *u, const char *file,
                               red_body ***flex, dyn_flex_opts **fopts)
{
    if (fy_node_get_type(fl) != FYNT_MAPPING)
        return fail_at(r, fl, "robot: flexible: expected a mapping LINK: {file: BODY.h5, ...}");
    const size_t nl = dyn_urdf_nlinks(u);
    if (!(*flex = fx_calloc(r->ctx, nl, sizeof **flex)) ||
        !(*fopts = fx_calloc(r->ctx, nl, sizeof **fopts)))
        return fx_ctx_code(r->ctx);
    static const char *const keys[] = {"file", "modes", "damping", "stiffening", NULL};
    void *it = NULL;
    struct fy_node_pair *p;
    while ((p = fy_node_mapping_iterate(fl, &it))) {
        const char *ln = scalar(fy_node_pair_key(p)), *bf = NULL, *stiff = NULL;
        struct fy_node *v = fy_node_pair_value(p);
        size_t l;
        if (!ln || !dyn__urdf_link_find(u, ln, &l))
            return fail_at(r, fy_node_pair_key(p), "robot: flexible: '%s' is not a link of %s",
                           ln ? ln : "?", file);
        if (dyn_urdf_link_at(u, l)->body != l || l == 0 || dyn_urdf_link_at(u, l)->body == 0)
            return fail_at(r, fy_node_pair_key(p), "robot: flexible: link '%s' does not move "
                           "on a joint of its own (the ground, or fixed to another link)", ln);
        if ((*flex)[l])
            return fail_at(r, fy_node_pair_key(p), "robot: flexible: link '%s' twice", ln);
        if (check_keys(r, v, "robot: flexible link", keys) ||
            str(r, v, "file", "robot: flexible link", &bf, 1) ||
            str(r, v, "stiffening", "robot: flexible link", &stiff, 0) ||
            read_modes_damping(r, v, &(*fopts)[l]))
            return fx_ctx_code(r->ctx);
        if (stiff && !strcmp(stiff, "on")) (*fopts)[l].stiffening = DYN_STIFF_ON;
        else if (stiff && !strcmp(stiff, "off")) (*fopts)[l].stiffening = DYN_STIFF_OFF;
        else if (stiff) return fail_at(r, get(v, "stiffening"), "stiffening: expected 'on' or "
                                       "'off', got '%s'", stiff);
        char *full = study_path(r, bf);
        const fx_code rc = full ? red_body_read(full, &(*flex)[l], r->ctx) : fx_ctx_code(r->ctx);
        free(full);
        if (rc) return relocate(r, get(v, "file"));
        if ((*flex)[l]->dim != 3)
            return fail_at(r, get(v, "file"), "robot: flexible: '%s' is a planar body", bf);
    }
    return FX_OK;
}

/* robot: {urdf: FILE, packages: {NAME: DIR}, pose: {JOINT: q}, tool: {link:
 * L, offset: [x, y, z]}}: the URDF robot (docs/urdf.md) posed at the given
 * joint coordinates, its <dynamics> damping on the joints the study does
 * not drive; the point BODY.tool at link L's frame plus the offset. */
static fx_code read_robot(rd *r, struct fy_node *root)
{
    struct fy_node *rn = get(root, "robot");
    if (!rn) return FX_OK;
    dyn_model *m = r->st->m;
    if (m->dim != 3) return fail_at(r, rn, "robot: a URDF robot needs a spatial study (dim: 3)");
    if (get(root, "arm")) return fail_at(r, rn, "robot: give either arm: or robot:, not both");
    static const char *const keys[] = {"urdf", "packages", "pose", "tool", "flexible", NULL};
    const char *file = NULL;
    if (check_keys(r, rn, "robot", keys) || str(r, rn, "urdf", "robot", &file, 1))
        return fx_ctx_code(r->ctx);
    dyn__robot *rb = fx_calloc(r->ctx, 1, sizeof *rb);
    if (!rb) return fx_ctx_code(r->ctx);
    r->st->robot = rb;
    struct fy_node *pk = get(rn, "packages"), *pose = get(rn, "pose"), *ds = get(root, "drivers");
    if (pk && fy_node_get_type(pk) != FYNT_MAPPING)
        return fail_at(r, pk, "robot: packages: expected a mapping NAME: DIR");
    if (pose && fy_node_get_type(pose) != FYNT_MAPPING)
        return fail_at(r, pose, "robot: pose: expected a mapping JOINT: coordinate");
    /* the caller's packages first: they override the study's */
    const size_t npk = r->npkg + (pk ? (size_t)fy_node_mapping_item_count(pk) : 0);
    const size_t nd = ds && fy_node_get_type(ds) == FYNT_SEQUENCE ?
                      (size_t)fy_node_sequence_item_count(ds) : 0;
    char **pkgs = fx_calloc(r->ctx, npk + 1, sizeof *pkgs);
    char *path = strncmp(file, "package://", 10) ? study_path(r, file)
                                                 : fx_aprintf(r->ctx, "%s", file);
    red_body **flex = NULL;
    dyn_flex_opts *fopts = NULL;
    const char **driven = fx_calloc(r->ctx, nd + 1, sizeof *driven);
    fx_code rc = FX_OK;
    if (!pkgs || !path || !driven) goto done;
    void *it = NULL;
    struct fy_node_pair *p;
    for (size_t i = 0; i < r->npkg; i++)
        if (!(pkgs[i] = fx_aprintf(r->ctx, "%s", r->pkg[i]))) goto done;
    for (size_t i = r->npkg; (p = fy_node_mapping_iterate(pk, &it)); i++) {
        const char *nm = scalar(fy_node_pair_key(p)), *dir = scalar(fy_node_pair_value(p));
        if (!nm || !dir) {
            rc = fail_at(r, fy_node_pair_value(p), "robot: packages: expected NAME: DIR");
            goto done;
        }
        char *d = study_path(r, dir);
        if (!d || !(pkgs[i] = fx_malloc(r->ctx, strlen(nm) + strlen(d) + 2, 1))) {
            free(d);
            goto done;
        }
        sprintf(pkgs[i], "%s=%s", nm, d);
        free(d);
    }
    if (dyn_urdf_read(path, npk, (const char *const *)pkgs, &rb->u, r->ctx)) goto done;
    const dyn_urdf *u = rb->u;
    const size_t nl = dyn_urdf_nlinks(u), nj = dyn_urdf_njoints(u);
    rb->joint = fx_malloc(r->ctx, nj ? nj : 1, sizeof *rb->joint);
    rb->body = fx_malloc(r->ctx, nl, sizeof *rb->body);
    rb->q = fx_calloc(r->ctx, nj ? nj : 1, sizeof *rb->q);
    if (!rb->joint || !rb->body || !rb->q) goto done;
    it = NULL;
    while ((p = fy_node_mapping_iterate(pose, &it))) {
        const char *jn = scalar(fy_node_pair_key(p));
        size_t k;
        if (!jn || !dyn__urdf_joint_find(u, jn, &k) ||
            dyn_urdf_joint_at(u, k)->type == DYN_URDF_FIXED) {
            rc = fail_at(r, fy_node_pair_key(p), "robot: pose: '%s' is not a moving joint of "
                         "%s", jn ? jn : "?", file);
            goto done;
        }
        if (num(r, fy_node_pair_value(p), "robot: pose", &rb->q[k])) goto done;
    }
    for (size_t i = 0; i < nd; i++)
        driven[i] = scalar(get(fy_node_sequence_get_by_index(ds, (int)i), "joint"));
    dyn_urdf_opts o;
    dyn_urdf_opts_default(&o);
    o.q0 = rb->q;
    o.driven = driven;
    struct fy_node *fl = get(rn, "flexible");
    if (fl && read_robot_flex(r, fl, u, file, &flex, &fopts)) goto done;
    o.flex = flex;
    o.flex_opts = fopts;
    if (dyn_urdf_add(u, m, &o, rb->body, r->ctx)) {
        rc = relocate(r, fl ? fl : rn);
        goto done;
    }
    for (size_t k = 0; k < nj; k++)
        if (!dyn_joint_find(m, dyn_urdf_joint_at(u, k)->name, &rb->joint[k]))
            rb->joint[k] = SIZE_MAX;
    struct fy_node *tn = get(rn, "tool");
    if (tn) {
        static const char *const tkeys[] = {"link", "offset", NULL};
        const char *ln = NULL;
        double x[3] = {0, 0, 0}, y[3];
        size_t l;
        if (check_keys(r, tn, "robot: tool", tkeys) || str(r, tn, "link", "robot: tool", &ln, 1) ||
            (get(tn, "offset") &&
             vec(r, get(tn, "offset"), "robot: tool: offset [x, y, z]", x, 3, 3, NULL)))
            goto done;
        if (!dyn__urdf_link_find(u, ln, &l) || rb->body[l] == 0) {
            rc = fail_at(r, get(tn, "link"), "robot: tool: '%s' is not a moving link of %s", ln,
                         file);
            goto done;
        }
        dyn_urdf_frame_point(&dyn_urdf_link_at(u, l)->in_body, x, y);
        char *pn = fx_malloc(r->ctx, strlen(dyn_body_name(m, rb->body[l])) + 6, 1);
        if (!pn) goto done;
        sprintf(pn, "%s.tool", dyn_body_name(m, rb->body[l]));
        if (dyn_add_carried_point(m, rb->body[l], pn, y, NULL, r->ctx)) rc = relocate(r, tn);
        free(pn);
    }
done:
    for (size_t i = 0; pkgs && i < npk; i++) free(pkgs[i]);
    for (size_t i = 0; flex && i < dyn_urdf_nlinks(rb->u); i++) red_body_destroy(&flex[i]);
    free(flex);
    free(fopts);
    free(pkgs);
    free(path);
    free(driven);
    return rc ? rc : fx_ctx_code(r->ctx);
}

static fx_code read_joints(rd *r, struct fy_node *root)
{
    struct fy_node *js = get(root, "joints");
    if (!js) return FX_OK;
    if (fy_node_get_type(js) != FYNT_SEQUENCE) return fail_at(r, js, "joints: expected a list");
    static const char *const keys[] = {"name", "type", "points", "axis", "axis2", "posed",
                                       "angle", "rate", NULL};
    for (int i = 0; i < fy_node_sequence_item_count(js); i++) {
        struct fy_node *j = fy_node_sequence_get_by_index(js, i);
        if (check_keys(r, j, "joint", keys)) return fx_ctx_code(r->ctx);
        const char *name = NULL, *type = "revolute";
        if (str(r, j, "name", "joint", &name, 1) || str(r, j, "type", "joint", &type, 0))
            return fx_ctx_code(r->ctx);
        dyn_joint_type t;
        if (!strcmp(type, "revolute")) t = DYN_REVOLUTE;
        else if (!strcmp(type, "prismatic")) t = DYN_PRISMATIC;
        else if (!strcmp(type, "fixed")) t = DYN_FIXED;
        else if (!strcmp(type, "spherical")) t = DYN_SPHERICAL;
        else if (!strcmp(type, "universal")) t = DYN_UNIVERSAL;
        else if (!strcmp(type, "cylindrical")) t = DYN_CYLINDRICAL;
        else return fail_at(r, get(j, "type"), "joint type: expected revolute, prismatic, "
                            "fixed%s, got '%s'", r->st->m->dim == 3 ? ", spherical, universal "
                            "or cylindrical" : " (spatial studies also spherical, universal, "
                            "cylindrical)", type);
        struct fy_node *pn = get(j, "points");
        if (!pn || fy_node_get_type(pn) != FYNT_SEQUENCE || fy_node_sequence_item_count(pn) != 2)
            return fail_at(r, pn ? pn : j, "joint '%s': points: expected [body_a.point, "
                           "body_b.point]", name);
        size_t pa, pb, id;
        double axis[3] = {1, 0, 0}, q0 = NAN, qd0 = NAN;
        if (find_point(r, fy_node_sequence_get_by_index(pn, 0), "joint", &pa) ||
            find_point(r, fy_node_sequence_get_by_index(pn, 1), "joint", &pb) ||
            (get(j, "axis") && vec(r, get(j, "axis"), "joint: axis", axis, 2, 3, NULL)) ||
            opt_num(r, j, "angle", "joint: initial coordinate", &q0) ||
            opt_num(r, j, "rate", "joint: initial rate", &qd0))
            return fx_ctx_code(r->ctx);
        const int d3 = r->st->m->dim == 3;
        if (d3 && get(j, "axis") && vec(r, get(j, "axis"), "joint: axis", axis, 3, 3, NULL))
            return fx_ctx_code(r->ctx);
        if (dyn_add_joint(r->st->m, t, name, pa, pb, get(j, "axis") || !d3 ? axis : NULL, &id,
                          r->ctx) ||
            dyn_joint_initial(r->st->m, id, q0, qd0, r->ctx))
            return relocate(r, j);
        if (get(j, "axis2")) {
            double a2[3];
            if (vec(r, get(j, "axis2"), "joint: axis2 (universal: body B's axis)", a2, 3, 3, NULL))
                return fx_ctx_code(r->ctx);
            if (dyn_joint_axis2(r->st->m, id, a2, r->ctx)) return relocate(r, get(j, "axis2"));
        }
        if (get(j, "posed")) {
            double qp;
            if (opt_num(r, j, "posed", "joint: the angle as posed", &qp)) return fx_ctx_code(r->ctx);
            if (dyn_joint_posed(r->st->m, id, qp, r->ctx)) return relocate(r, get(j, "posed"));
        }
    }
    return FX_OK;
}

/* table: [[t, q], ...] with ends: rest (zero end slopes, default) or
 * natural (zero second derivatives). */
static fx_code read_table(rd *r, struct fy_node *d, size_t j)
{
    struct fy_node *tn = get(d, "table");
    const char *ends = "rest";
    if (str(r, d, "ends", "driver", &ends, 0)) return fx_ctx_code(r->ctx);
    double v = 0.0;
    if (!strcmp(ends, "natural")) v = NAN;
    else if (strcmp(ends, "rest"))
        return fail_at(r, get(d, "ends"), "driver: ends: expected rest or natural, got '%s'",
                       ends);
    if (fy_node_get_type(tn) != FYNT_SEQUENCE || fy_node_sequence_item_count(tn) < 2)
        return fail_at(r, tn, "driver: table: expected a list of at least 2 rows [t, q]");
    const size_t n = (size_t)fy_node_sequence_item_count(tn);
    double *t = fx_malloc(r->ctx, 2 * n, sizeof *t);
    if (!t) return fx_ctx_code(r->ctx);
    fx_code rc = FX_OK;
    for (size_t i = 0; i < n && !rc; i++) {
        double row[2];
        rc = vec(r, fy_node_sequence_get_by_index(tn, (int)i), "driver: table row [t, q]", row,
                 2, 2, NULL);
        t[i] = row[0];
        t[n + i] = row[1];
    }
    const char *w = where(r, tn);
    if (!w) rc = fx_ctx_code(r->ctx);
    if (!rc && dyn_drive_table(r->st->m, j, n, t, t + n, v, v, w, r->ctx)) rc = relocate(r, tn);
    free(t);
    return rc;
}

static fx_code read_drivers(rd *r, struct fy_node *root)
{
    struct fy_node *ds = get(root, "drivers");
    if (!ds) return FX_OK;
    if (fy_node_get_type(ds) != FYNT_SEQUENCE) return fail_at(r, ds, "drivers: expected a list");
    static const char *const keys[] = {"joint", "rpm", "motion", "table", "ends", "torque",
                                       "force", "stiffness", "damping", NULL};
    for (int i = 0; i < fy_node_sequence_item_count(ds); i++) {
        struct fy_node *d = fy_node_sequence_get_by_index(ds, i);
        if (check_keys(r, d, "driver", keys)) return fx_ctx_code(r->ctx);
        const char *jn = NULL, *ex = NULL;
        size_t j;
        if (str(r, d, "joint", "driver", &jn, 1)) return fx_ctx_code(r->ctx);
        if (!dyn_joint_find(r->st->m, jn, &j))
            return fail_at(r, get(d, "joint"), "driver: no joint '%s'", jn);
        const char *w;
        if (get(d, "rpm")) {
            double rpm, a0 = 0.0;
            if (num(r, get(d, "rpm"), "driver: rpm", &rpm)) return fx_ctx_code(r->ctx);
            const dyn__joint *jj = &r->st->m->joints[j];
            if (!isnan(jj->q0)) a0 = jj->q0;
            char e[128];
            snprintf(e, sizeof e, "%.17g + %.17g*t", a0, rpm * 2 * M_PI / 60);
            if (!(w = where(r, get(d, "rpm"))) || dyn_drive_motion(r->st->m, j, e, w, r->ctx)) return fx_ctx_code(r->ctx);
        } else if (get(d, "motion")) {
            if (str(r, d, "motion", "driver", &ex, 1)) return fx_ctx_code(r->ctx);
            if (!(w = where(r, get(d, "motion"))) ||
                dyn_drive_motion(r->st->m, j, ex, w, r->ctx)) return fx_ctx_code(r->ctx);
        } else if (get(d, "table")) {
            if (read_table(r, d, j)) return fx_ctx_code(r->ctx);
        } else if (get(d, "torque") || get(d, "force")) {
            const char *k = get(d, "torque") ? "torque" : "force";
            if (str(r, d, k, "driver", &ex, 1)) return fx_ctx_code(r->ctx);
            if (!(w = where(r, get(d, k))) || dyn_drive_force(r->st->m, j, ex, w, r->ctx)) return fx_ctx_code(r->ctx);
        } else {
            return fail_at(r, d, "driver: give rpm, motion (of t), table, torque or force");
        }
        if (get(d, "stiffness") || get(d, "damping")) {
            double k = 0.0, c = 0.0;
            if (!get(d, "rpm") && !get(d, "motion") && !get(d, "table"))
                return fail_at(r, d, "driver: a flexible joint (stiffness, damping) needs the "
                               "motor's rpm, motion or table");
            if (req_num(r, d, "stiffness", "flexible joint", &k) ||
                opt_num(r, d, "damping", "flexible joint", &c))
                return fx_ctx_code(r->ctx);
            if (dyn_joint_flexibility(r->st->m, j, k, c, r->ctx)) return relocate(r, d);
        }
    }
    return FX_OK;
}

static fx_code read_loads(rd *r, struct fy_node *root)
{
    struct fy_node *g = get(root, "gravity");
    if (g) {
        double gv[3] = {0, 0, 0};
        if (vec(r, g, "gravity", gv, 2, 3, NULL)) return fx_ctx_code(r->ctx);
        dyn_set_gravity(r->st->m, gv);
    }
    struct fy_node *fs = get(root, "forces");
    for (int i = 0; fs && i < fy_node_sequence_item_count(fs); i++) {
        struct fy_node *f = fy_node_sequence_get_by_index(fs, i);
        static const char *const keys[] = {"point", "fx", "fy", "fz", NULL};
        if (check_keys(r, f, "force", keys)) return fx_ctx_code(r->ctx);
        size_t p;
        const char *fx = "0", *fy = "0", *fz = NULL;
        const char *w = where(r, f);
        if (!w || find_point(r, get(f, "point"), "force", &p) || str(r, f, "fx", "force", &fx, 0) ||
            str(r, f, "fy", "force", &fy, 0) || str(r, f, "fz", "force", &fz, 0))
            return fx_ctx_code(r->ctx);
        if (fz && r->st->m->dim != 3) return fail_at(r, get(f, "fz"), "force: fz needs dim: 3");
        if (dyn_add_point_force3(r->st->m, p, fx, fy, fz, w, r->ctx)) return fx_ctx_code(r->ctx);
    }
    struct fy_node *cs = get(root, "couplings");
    if (cs && fy_node_get_type(cs) != FYNT_SEQUENCE)
        return fail_at(r, cs, "couplings: expected a list of {name, joints, ratio, stiffness, "
                       "damping}");
    for (int i = 0; cs && i < fy_node_sequence_item_count(cs); i++) {
        struct fy_node *c = fy_node_sequence_get_by_index(cs, i);
        static const char *const keys[] = {"name", "joints", "ratio", "stiffness", "damping",
                                           NULL};
        const char *name = NULL;
        double ratio = 1.0, k = 0.0, d = 0.0;
        size_t jj[2];
        struct fy_node *jn = get(c, "joints");
        if (check_keys(r, c, "coupling", keys) || str(r, c, "name", "coupling", &name, 1))
            return fx_ctx_code(r->ctx);
        if (!jn || fy_node_get_type(jn) != FYNT_SEQUENCE || fy_node_sequence_item_count(jn) != 2)
            return fail_at(r, jn ? jn : c, "coupling: joints: expected [motor, link]");
        for (int k2 = 0; k2 < 2; k2++) {
            const char *s2 = scalar(fy_node_sequence_get_by_index(jn, k2));
            if (!s2 || !dyn_joint_find(r->st->m, s2, &jj[k2]))
                return fail_at(r, fy_node_sequence_get_by_index(jn, k2), "coupling: no joint "
                               "'%s'", s2 ? s2 : "?");
        }
        if (opt_num(r, c, "ratio", "coupling", &ratio) ||
            req_num(r, c, "stiffness", "coupling", &k) || opt_num(r, c, "damping", "coupling", &d))
            return fx_ctx_code(r->ctx);
        if (dyn_add_joint_coupling(r->st->m, name, jj[0], jj[1], ratio, k, d, r->ctx))
            return relocate(r, c);
    }
    struct fy_node *pl = get(root, "payload");
    for (int i = 0; pl && i < fy_node_sequence_item_count(pl); i++) {
        struct fy_node *p = fy_node_sequence_get_by_index(pl, i);
        static const char *const keys[] = {"point", "mass", NULL};
        size_t pt;
        double mass = 0.0;
        if (check_keys(r, p, "payload", keys) || find_point(r, get(p, "point"), "payload", &pt) ||
            req_num(r, p, "mass", "payload", &mass))
            return fx_ctx_code(r->ctx);
        if (dyn_add_point_mass(r->st->m, pt, mass, r->ctx)) return relocate(r, p);
    }
    if (pl && fy_node_get_type(pl) != FYNT_SEQUENCE)
        return fail_at(r, pl, "payload: expected a list of {point, mass}");
    struct fy_node *ss = get(root, "springs");
    for (int i = 0; ss && i < fy_node_sequence_item_count(ss); i++) {
        struct fy_node *s = fy_node_sequence_get_by_index(ss, i);
        static const char *const keys[] = {"name", "points", "k", "c", "length", NULL};
        if (check_keys(r, s, "spring", keys)) return fx_ctx_code(r->ctx);
        const char *name = NULL;
        double k = 0, c = 0, L0 = -1;
        struct fy_node *pn = get(s, "points");
        size_t pa, pb;
        if (str(r, s, "name", "spring", &name, 1)) return fx_ctx_code(r->ctx);
        if (!pn || fy_node_get_type(pn) != FYNT_SEQUENCE || fy_node_sequence_item_count(pn) != 2)
            return fail_at(r, pn ? pn : s, "spring: points: expected [a, b]");
        if (find_point(r, fy_node_sequence_get_by_index(pn, 0), "spring", &pa) ||
            find_point(r, fy_node_sequence_get_by_index(pn, 1), "spring", &pb) ||
            opt_num(r, s, "k", "spring", &k) || opt_num(r, s, "c", "spring", &c) ||
            opt_num(r, s, "length", "spring", &L0))
            return fx_ctx_code(r->ctx);
        if (dyn_add_spring(r->st->m, name, pa, pb, k, c, L0, r->ctx)) return relocate(r, s);
    }
    return FX_OK;
}

/* initial: [{joint: J, angle: A, rate: R}]: imposed at assembly, for any
 * joint (also an arm's). */
static fx_code read_initial(rd *r, struct fy_node *root)
{
    struct fy_node *in = get(root, "initial");
    if (!in) return FX_OK;
    if (fy_node_get_type(in) != FYNT_SEQUENCE)
        return fail_at(r, in, "initial: expected a list of {joint, angle, rate}");
    static const char *const keys[] = {"joint", "angle", "rate", NULL};
    for (int i = 0; i < fy_node_sequence_item_count(in); i++) {
        struct fy_node *e = fy_node_sequence_get_by_index(in, i);
        const char *jn = NULL;
        size_t j;
        if (check_keys(r, e, "initial", keys) || str(r, e, "joint", "initial", &jn, 1))
            return fx_ctx_code(r->ctx);
        if (!dyn_joint_find(r->st->m, jn, &j))
            return fail_at(r, get(e, "joint"), "initial: no joint '%s'", jn);
        double q0 = r->st->m->joints[j].q0, qd0 = r->st->m->joints[j].qd0;
        if (opt_num(r, e, "angle", "initial", &q0) || opt_num(r, e, "rate", "initial", &qd0))
            return fx_ctx_code(r->ctx);
        if (dyn_joint_initial(r->st->m, j, q0, qd0, r->ctx)) return relocate(r, e);
    }
    return FX_OK;
}

static fx_code read_analysis(rd *r, struct fy_node *root)
{
    struct fy_node *a = get(root, "analysis");
    if (!a) return fail_at(r, root, "analysis: required (type, t_end, step)");
    static const char *const keys[] = {"type", "t_end", "step", "adaptive", "rtol", "atol",
                                       "rho_inf", "max_newton", "projection", "start", NULL};
    if (check_keys(r, a, "analysis", keys)) return fx_ctx_code(r->ctx);
    dyn_opts *o = &r->st->opts;
    dyn_opts_default(o);
    const char *type = "transient", *ad = "false", *pj = "mass";
    double mn = 0;
    if (str(r, a, "type", "analysis", &type, 0) || req_num(r, a, "t_end", "analysis", &r->st->t_end) ||
        req_num(r, a, "step", "analysis", &o->h) || str(r, a, "adaptive", "analysis", &ad, 0) ||
        opt_num(r, a, "rtol", "analysis", &o->rtol) || opt_num(r, a, "atol", "analysis", &o->atol) ||
        opt_num(r, a, "rho_inf", "analysis", &o->rho_inf) ||
        opt_num(r, a, "max_newton", "analysis", &mn) ||
        str(r, a, "projection", "analysis", &pj, 0))
        return fx_ctx_code(r->ctx);
    const char *start = "assembled";
    if (str(r, a, "start", "analysis", &start, 0)) return fx_ctx_code(r->ctx);
    if (!strcmp(start, "static")) r->st->static_start = 1;
    else if (strcmp(start, "assembled"))
        return fail_at(r, get(a, "start"), "analysis: start: expected assembled or static, got "
                       "'%s'", start);
    if (!strcmp(pj, "mass")) o->project = 2;
    else if (!strcmp(pj, "newton")) o->project = 1;
    else if (!strcmp(pj, "none")) o->project = 0;
    else return fail_at(r, get(a, "projection"), "projection: expected mass, newton or none, "
                        "got '%s'", pj);
    o->max_newton = (int)mn;
    if (!strcmp(type, "transient")) o->mode = DYN_COUPLED;
    else if (!strcmp(type, "ked") || !strcmp(type, "kineto-elastodynamic")) o->mode = DYN_KED;
    else return fail_at(r, get(a, "type"), "analysis type: expected 'transient' or 'ked', got "
                        "'%s'", type);
    if (!strcmp(ad, "true")) o->adaptive = 1;
    else if (strcmp(ad, "false"))
        return fail_at(r, get(a, "adaptive"), "adaptive: expected true or false");
    if (!(r->st->t_end > 0) || !(o->h > 0) || !(o->rho_inf >= 0 && o->rho_inf <= 1))
        return fail_at(r, a, "analysis: t_end and step must be > 0 and 0 <= rho_inf <= 1");
    return FX_OK;
}

static fx_code add_channel(rd *r, struct fy_node *at, dyn__chan_kind k, size_t idx, int comp,
                           const char *name, const char *unit)
{
    dyn_study *st = r->st;
    if (!name) return fx_ctx_code(r->ctx);   /* its scratch ran out of memory */
    if (st->nch == st->capch) {
        size_t nc = st->capch ? 2 * st->capch : 16;
        dyn__chan *p = fx_realloc(r->ctx, st->ch, nc, sizeof *p);
        if (!p) return fx_ctx_code(r->ctx);
        st->ch = p;
        st->capch = nc;
    }
    dyn__chan *c = &st->ch[st->nch++];
    memset(c, 0, sizeof *c);
    c->kind = k;
    c->idx = idx;
    c->comp = comp;
    if (!(c->name = fx_aprintf(r->ctx, "%s", name)) ||
        !(c->unit = fx_aprintf(r->ctx, "%s", unit)))
        return fx_ctx_code(r->ctx);
    (void)at;
    return FX_OK;
}

/* "angle A1", "rate A1", "reaction B", "position crank.A", "modal coupler",
 * "strain coupler.mid", "stress coupler.mid", "energy". */
static fx_code channel_of_kind(rd *r, struct fy_node *n, const char *s, const char *kind,
                               const char *arg)
{
    const dyn_model *m = r->st->m;
    size_t i;
    const char *nm;
    const int rot_unit = 1;
    (void)rot_unit;
    if (!strcmp(kind, "energy")) {
        static const char *parts[5] = {"kinetic", "strain", "gravity", "spring", "total"};
        for (int c = 0; c < 5; c++) {
            nm = scratch(&r->nm, r->ctx, "energy.%s", parts[c]);
            if (add_channel(r, n, DYN__CH_ENERGY, 0, c, nm, "J")) return fx_ctx_code(r->ctx);
        }
        return FX_OK;
    }
    if (!strcmp(kind, "momentum")) {
        static const char *parts[6] = {"px", "py", "pz", "hx", "hy", "hz"};
        for (int c = 0; c < 6; c++) {
            if (m->dim == 2 && (c == 2 || c == 3 || c == 4)) continue;
            nm = scratch(&r->nm, r->ctx, "momentum.%s", parts[c]);
            if (add_channel(r, n, DYN__CH_MOMENTUM, 0, c, nm, c < 3 ? "kg m/s" : "kg m^2/s"))
                return fx_ctx_code(r->ctx);
        }
        return FX_OK;
    }
    if (!strcmp(kind, "torque") || !strcmp(kind, "motor")) {
        if (!dyn_joint_find(m, arg, &i)) return fail_at(r, n, "channel: no joint '%s'", arg);
        const int pris = m->joints[i].type == DYN_PRISMATIC, tq = !strcmp(kind, "torque");
        if (!tq && !m->joints[i].motion)
            return fail_at(r, n, "channel: joint '%s' has no prescribed (motor) motion", arg);
        nm = scratch(&r->nm, r->ctx, "%s.%s", arg, tq ? (pris ? "force" : "torque") : "motor");
        return add_channel(r, n, tq ? DYN__CH_TORQUE : DYN__CH_MOTOR, i, 0, nm,
                           tq ? (pris ? "N" : "N m") : (pris ? "m" : "rad"));
    }
    if (!strcmp(kind, "gauge")) {
        /* BODY.K: gauge K (1-based) of the reduced body (reduce --gauge) */
        long kg = 0;
        const char *dot = strrchr(arg, '.');
        char *bn = dot ? fx_aprintf(r->ctx, "%.*s", (int)(dot - arg), arg) : NULL;
        if (dot && !bn) return fx_ctx_code(r->ctx);
        if (dot) kg = strtol(dot + 1, NULL, 10);
        const int found = bn && dyn_body_find(m, bn, &i) && m->bodies[i].kind == DYN__FLEX;
        free(bn);
        if (!found)
            return fail_at(r, n, "channel: gauge needs BODY.K, K a strain gauge of the flexible "
                           "body's reduced-body file, got '%s'", arg);
        const dyn__body *b = &m->bodies[i];
        const red_body *rb = b->rb;
        if (kg < 1 || (size_t)kg > rb->ngauge)
            return fail_at(r, n, "channel: body '%s' has %zu strain gauges (reduce --gauge), "
                           "not %ld", b->name, rb->ngauge, kg);
        static const char *cn[7] = {"exx", "eyy", "ezz", "gxy", "gxz", "gyz", "mises"};
        const size_t nf = b->nf, nr = rb->n, ld = 6 * rb->ngauge, g0 = 6 * (size_t)(kg - 1);
        for (int c = 0; c < 7; c++) {
            nm = scratch(&r->nm, r->ctx, "%s.g%ld.%s", b->name, kg, cn[c]);
            if (add_channel(r, n, DYN__CH_BGAUGE, i, c, nm, c < 6 ? "-" : "Pa"))
                return fx_ctx_code(r->ctx);
            const int nrows = c < 6 ? 1 : 6;
            double *w = fx_calloc(r->ctx, (size_t)nrows * nf + 1, sizeof *w);
            if (!w) return fx_ctx_code(r->ctx);
            r->st->ch[r->st->nch - 1].w = w;
            const double *X = c < 6 ? rb->Erec : rb->Srec;
            for (int k = 0; k < nrows; k++) {
                const size_t row = g0 + (size_t)(c < 6 ? c : k);
                for (size_t j = 0; j < nf; j++) {
                    double sum = 0.0;
                    for (size_t q = 0; q < nr; q++) sum += X[row + ld * q] * b->B[q + nr * j];
                    w[(size_t)k * nf + j] = sum;
                }
            }
        }
        return FX_OK;
    }
    if (!strcmp(kind, "gauges")) {
        /* every gauge of BODY's body file, dynamic and quasi-static */
        if (!dyn_body_find(m, arg, &i) || m->bodies[i].kind != DYN__FLEX ||
            !m->bodies[i].rb->ngauge || !m->bodies[i].nf)
            return fail_at(r, n, "channel: gauges needs a flexible body with elastic "
                           "coordinates whose body file has gauges (reduce --gauge), got '%s'",
                           arg);
        dyn_study *st = r->st;
        size_t k = 0;
        while (k < st->ngbody && st->gbody[k] != i) k++;
        if (k == st->ngbody) {
            size_t *gb = fx_realloc(r->ctx, st->gbody, k + 1, sizeof *gb);
            if (!gb) return fx_ctx_code(r->ctx);
            st->gbody = gb;
            st->gbody[st->ngbody++] = i;
        }
        static const char *const cn[DYN__GS_NCOMP] = {
            "strain_xx", "stress_xx", "stress_yy", "stress_xy", "von_mises", "ni.strain_xx",
            "ni.stress_xx", "ni.von_mises"};
        for (size_t g = 0; g < m->bodies[i].rb->ngauge; g++)
            for (int c = 0; c < DYN__GS_NCOMP; c++) {
                nm = scratch(&r->nm, r->ctx, "%s.g%zu.%s", arg, g + 1, cn[c]);
                if (add_channel(r, n, DYN__CH_GSTRESS, k, (int)g * DYN__GS_NCOMP + c, nm,
                                c == DYN__GS_STRAIN || c == DYN__GS_NI_STRAIN ? "-" : "Pa"))
                    return fx_ctx_code(r->ctx);
            }
        return FX_OK;
    }
    if (!strcmp(kind, "elastic")) {
        if (!dyn_point_find(m, arg, &i) || m->bodies[m->points[i].body].kind != DYN__FLEX)
            return fail_at(r, n, "channel: elastic needs a point of a flexible body, not '%s'",
                           arg);
        static const char *cn[4] = {"ux", "uy", "uz", "u"};
        for (int c = 0; c < (m->dim == 3 ? 4 : 2); c++) {
            nm = scratch(&r->nm, r->ctx, "%s.%s", arg, cn[c]);
            if (add_channel(r, n, DYN__CH_ELASTIC, i, c, nm, "m")) return fx_ctx_code(r->ctx);
        }
        return FX_OK;
    }
    if (!strcmp(kind, "deviation")) {
        const dyn__arm *a = r->st->arm;
        const dyn__robot *rb = r->st->robot;
        if (!dyn_point_find(m, arg, &i)) return fail_at(r, n, "channel: no point '%s'", arg);
        size_t k = 0;
        if (rb) {   /* the point's body link (its frame is the body's) */
            const size_t nl = dyn_urdf_nlinks(rb->u);
            while (k < nl && !(rb->body[k] == m->points[i].body &&
                               dyn_urdf_link_at(rb->u, k)->body == k))
                k++;
            if (k == nl || m->points[i].body == 0)
                return fail_at(r, n, "channel: deviation needs a point on a moving link of the "
                               "robot");
        } else {
            while (a && k < a->n && a->body[k] != m->points[i].body) k++;
            if (!a || k == a->n)
                return fail_at(r, n, "channel: deviation needs a point on a link of the arm");
        }
        static const char *cn[4] = {"dx", "dy", "dz", "dev"};
        for (int c = 0; c < 4; c++) {
            nm = scratch(&r->nm, r->ctx, "%s.%s", arg, cn[c]);
            if (add_channel(r, n, DYN__CH_DEVIATION, i, c, nm, "m")) return fx_ctx_code(r->ctx);
            r->st->ch[r->st->nch - 1].arm = a;
            r->st->ch[r->st->nch - 1].robot = rb;
            r->st->ch[r->st->nch - 1].link = k;
        }
        return FX_OK;
    }
    if (!strcmp(kind, "angle") || !strcmp(kind, "rate") || !strcmp(kind, "reaction")) {
        if (!dyn_joint_find(m, arg, &i)) return fail_at(r, n, "channel: no joint '%s'", arg);
        const int pris = m->joints[i].type == DYN_PRISMATIC;
        if (!strcmp(kind, "reaction") && m->dim == 3) {
            static const char *cn[6] = {"fx", "fy", "fz", "mx", "my", "mz"};
            for (int c = 0; c < 6; c++) {
                nm = scratch(&r->nm, r->ctx, "%s.%s", arg, cn[c]);
                if (add_channel(r, n, c < 3 ? DYN__CH_REACTION : DYN__CH_MOMENT, i, c % 3, nm,
                                c < 3 ? "N" : "N m"))
                    return fx_ctx_code(r->ctx);
            }
            return FX_OK;
        }
        if (!strcmp(kind, "reaction")) {
            static const char *cn[3] = {"fx", "fy", "m"};
            for (int c = 0; c < 3; c++) {
                nm = scratch(&r->nm, r->ctx, "%s.%s", arg, cn[c]);
                if (add_channel(r, n, DYN__CH_REACTION, i, c, nm, c < 2 ? "N" : "N m"))
                    return fx_ctx_code(r->ctx);
            }
            return FX_OK;
        }
        const int rate = !strcmp(kind, "rate");
        nm = scratch(&r->nm, r->ctx, "%s.%s", arg, rate ? "rate" : pris ? "travel" : "angle");
        return add_channel(r, n, rate ? DYN__CH_RATE : DYN__CH_ANGLE, i, 0, nm,
                           pris ? (rate ? "m/s" : "m") : (rate ? "rad/s" : "rad"));
    }
    if (!strcmp(kind, "position")) {
        if (!dyn_point_find(m, arg, &i)) return fail_at(r, n, "channel: no point '%s'", arg);
        for (int c = 0; c < m->dim; c++) {
            nm = scratch(&r->nm, r->ctx, "%s.%c", arg, "xyz"[c]);
            if (add_channel(r, n, DYN__CH_POSITION, i, c, nm, "m")) return fx_ctx_code(r->ctx);
        }
        return FX_OK;
    }
    if (!strcmp(kind, "modal")) {
        if (!dyn_body_find(m, arg, &i) || m->bodies[i].kind != DYN__FLEX)
            return fail_at(r, n, "channel: no flexible body '%s'", arg);
        for (size_t c = 0; c < m->bodies[i].nf; c++) {
            nm = scratch(&r->nm, r->ctx, "%s.q%zu", arg, c + 1);
            if (add_channel(r, n, DYN__CH_MODAL, i, (int)c, nm, "-")) return fx_ctx_code(r->ctx);
        }
        return FX_OK;
    }
    if (!strcmp(kind, "strain") || !strcmp(kind, "stress")) {
        if (!dyn_gauge_find(m, arg, &i)) return fail_at(r, n, "channel: no gauge '%s'", arg);
        const int stress = !strcmp(kind, "stress");
        nm = scratch(&r->nm, r->ctx, "%s.%s", arg, kind);
        return add_channel(r, n, stress ? DYN__CH_STRESS : DYN__CH_STRAIN, i, 0, nm,
                           stress ? "Pa" : "-");
    }
    return fail_at(r, n, "channel '%s': expected angle, rate, reaction, torque, motor JOINT; "
                   "position, deviation, elastic POINT; modal, gauges BODY; gauge BODY.K; "
                   "strain, stress GAUGE; energy or momentum", s);
}

/* "KIND ARG" (s) at node n (NULL: not from the file): its words, of any
 * length. */
static fx_code channel_spec(rd *r, struct fy_node *n, const char *s)
{
    char *words = fx_aprintf(r->ctx, "%s", s);
    if (!words) return fx_ctx_code(r->ctx);
    char *save = NULL, *kind = strtok_r(words, " \t", &save);
    const char *arg = kind ? strtok_r(NULL, " \t", &save) : NULL;
    const fx_code rc = kind ? channel_of_kind(r, n, s, kind, arg ? arg : "")
                            : fail_at(r, n, "channel: empty");
    free(words);
    return rc;
}

static fx_code read_channel(rd *r, struct fy_node *n)
{
    const char *s = scalar(n);
    if (!s) return fail_at(r, n, "channel: expected text such as 'angle A1'");
    return channel_spec(r, n, s);
}

fx_code dyn_study_add_channel(dyn_study *st, const char *spec, fx_ctx *ctx)
{
    rd r = {st->path, st, ctx, NULL, NULL, 0, NULL};
    const fx_code rc = channel_spec(&r, NULL, spec);
    free(r.w);
    free(r.nm);
    return rc ? FX_PREFIX(ctx, FX_EINVAL, "channel '%s'", spec) : FX_OK;
}

static fx_code read_outputs(rd *r, struct fy_node *root)
{
    dyn_study *st = r->st;
    st->every = 1;
    st->win0 = 0.5 * st->t_end;
    st->win1 = st->t_end;
    st->anim_every = 0;
    struct fy_node *o = get(root, "outputs");
    struct fy_node *chs = o ? get(o, "channels") : NULL;
    if (o) {
        static const char *const keys[] = {"every", "channels", "window", "plot", "animation",
                                           NULL};
        double ev = 1, w[2];
        if (check_keys(r, o, "outputs", keys) || opt_num(r, o, "every", "outputs", &ev))
            return fx_ctx_code(r->ctx);
        if (!(ev >= 1)) return fail_at(r, get(o, "every"), "outputs: every must be >= 1");
        st->every = (size_t)ev;
        if (get(o, "window")) {
            if (vec(r, get(o, "window"), "outputs: window [t0, t1]", w, 2, 2, NULL))
                return fx_ctx_code(r->ctx);
            if (!(w[0] >= 0 && w[0] < w[1] && w[1] <= st->t_end))
                return fail_at(r, get(o, "window"), "outputs: window [%g, %g] must satisfy "
                               "0 <= t0 < t1 <= t_end = %g", w[0], w[1], st->t_end);
            st->win0 = w[0];
            st->win1 = w[1];
        }
        struct fy_node *an = get(o, "animation");
        if (an) {
            static const char *const ak[] = {"every", NULL};
            double ae = 0;
            if (check_keys(r, an, "animation", ak) || req_num(r, an, "every", "animation", &ae))
                return fx_ctx_code(r->ctx);
            st->anim_every = (size_t)(ae >= 1 ? ae : 1);
        }
    }
    if (chs) {
        if (fy_node_get_type(chs) != FYNT_SEQUENCE)
            return fail_at(r, chs, "outputs: channels: expected a list");
        for (int i = 0; i < fy_node_sequence_item_count(chs); i++)
            if (read_channel(r, fy_node_sequence_get_by_index(chs, i))) return fx_ctx_code(r->ctx);
    } else {
        /* default: every joint coordinate and rate, every gauge, energy */
        const dyn_model *m = st->m;
        const char *nm;
        for (size_t j = 0; j < m->njoints; j++) {
            const dyn_joint_type jt = m->joints[j].type;
            const int pris = jt == DYN_PRISMATIC;
            if (jt == DYN_SPHERICAL || jt == DYN_UNIVERSAL || (m->dim == 3 && jt == DYN_FIXED))
                continue;   /* no joint coordinate */
            nm = scratch(&r->nm, r->ctx, "%s.%s", m->joints[j].name, pris ? "travel" : "angle");
            if (add_channel(r, NULL, DYN__CH_ANGLE, j, 0, nm, pris ? "m" : "rad"))
                return fx_ctx_code(r->ctx);
            nm = scratch(&r->nm, r->ctx, "%s.rate", m->joints[j].name);
            if (add_channel(r, NULL, DYN__CH_RATE, j, 0, nm, pris ? "m/s" : "rad/s"))
                return fx_ctx_code(r->ctx);
        }
        for (size_t g = 0; g < m->ngauges; g++) {
            nm = scratch(&r->nm, r->ctx, "%s.strain", m->gauges[g].name);
            if (add_channel(r, NULL, DYN__CH_STRAIN, g, 0, nm, "-")) return fx_ctx_code(r->ctx);
        }
        static const char *parts[5] = {"kinetic", "strain", "gravity", "spring", "total"};
        for (int c = 0; c < 5; c++) {
            nm = scratch(&r->nm, r->ctx, "energy.%s", parts[c]);
            if (add_channel(r, NULL, DYN__CH_ENERGY, 0, c, nm, "J")) return fx_ctx_code(r->ctx);
        }
    }
    /* plot: channel names (default: the first channel) */
    struct fy_node *pl = o ? get(o, "plot") : NULL;
    if (pl) {
        if (fy_node_get_type(pl) != FYNT_SEQUENCE)
            return fail_at(r, pl, "outputs: plot: expected a list of channel names");
        for (int i = 0; i < fy_node_sequence_item_count(pl); i++) {
            struct fy_node *pn = fy_node_sequence_get_by_index(pl, i);
            const char *s = scalar(pn);
            size_t c = 0;
            while (s && c < st->nch && strcmp(st->ch[c].name, s)) c++;
            if (!s || c == st->nch)
                return fail_at(r, pn, "plot: '%s' is not an output channel", s ? s : "?");
            st->ch[c].plot = 1;
        }
    } else if (st->nch) {
        st->ch[0].plot = 1;
    }
    return FX_OK;
}

fx_code dyn_study_read(const char *path, dyn_study **out, fx_ctx *ctx)
{
    return dyn_study_read_pkg(path, 0, NULL, out, ctx);
}

fx_code dyn_study_read_pkg(const char *path, size_t npkg, const char *const *pkg,
                           dyn_study **out, fx_ctx *ctx)
{
    dyn_study *st = fx_calloc(ctx, 1, sizeof *st);
    if (!st) return fx_ctx_code(ctx);
    rd r = {NULL, st, ctx, NULL, NULL, npkg, pkg};
    struct fy_document *doc = NULL;
    fx_code rc = (r.path = st->path = fx_aprintf(ctx, "%s", path)) ? FX_OK : fx_ctx_code(ctx);
    if (!rc) rc = fx_yaml_load(path, "study file", &doc, ctx);
    if (rc) goto done;
    struct fy_node *root = fy_document_root(doc);
    static const char *const keys[] = {"title", "dim", "ground", "bodies", "arm", "robot",
                                       "joints",
                                       "drivers", "initial", "gravity", "forces", "payload",
                                       "springs", "couplings", "analysis", "outputs", NULL};
    if (!root) {
        rc = FX_FAIL_IN(ctx, FX_EPARSE, path, 1, "the study file is empty");
        goto done;
    }
    const char *title = NULL;
    double dim = 2;
    if (check_keys(&r, root, "study", keys) || str(&r, root, "title", "study", &title, 0) ||
        opt_num(&r, root, "dim", "study", &dim)) {
        rc = fx_ctx_code(ctx);
        goto done;
    }
    if (dim != 2 && dim != 3) {
        rc = fail_at(&r, get(root, "dim"), "dim: expected 2 (planar) or 3 (spatial)");
        goto done;
    }
    if (dyn_model_create(&st->m, (int)dim, ctx) || read_bodies(&r, root) ||
        read_arm(&r, root) || read_robot(&r, root) || read_joints(&r, root) || read_initial(&r, root) ||
        read_drivers(&r, root) || read_loads(&r, root) || read_analysis(&r, root) ||
        read_outputs(&r, root)) {
        rc = fx_ctx_code(ctx);
        goto done;
    }
    if (!(st->title = fx_aprintf(ctx, "%s", title ? title : ""))) rc = fx_ctx_code(ctx);
done:
    free(r.w);
    free(r.nm);
    if (doc) fy_document_destroy(doc);
    if (rc) {
        dyn_study_destroy(&st);
        return rc;
    }
    *out = st;
    return FX_OK;
}

void dyn_study_destroy(dyn_study **ps)
{
    if (!ps || !*ps) return;
    dyn_study *st = *ps;
    dyn_model_destroy(&st->m);
    for (size_t i = 0; i < st->nmesh; i++) {
        fe_model_destroy(&st->mesh[i].fm);
        free(st->mesh[i].W);
    }
    free(st->mesh);
    free(st->arm);
    if (st->robot) {
        dyn_urdf_destroy(&st->robot->u);
        free(st->robot->joint);
        free(st->robot->body);
        free(st->robot->q);
        free(st->robot);
    }
    free(st->sum);
    for (size_t c = 0; c < st->nch; c++) {
        free(st->ch[c].w);
        free(st->ch[c].name);
        free(st->ch[c].unit);
    }
    free(st->path);
    free(st->title);
    free(st->ch);
    free(st->gbody);
    free(st->csv);
    free(st->svg);
    free(st->pvd);
    free(st->snap_pvd);
    free(st);
    *ps = NULL;
}

dyn_model *dyn_study_model(dyn_study *st) { return st->m; }
dyn_opts *dyn_study_opts(dyn_study *st) { return &st->opts; }
double dyn_study_t_end(const dyn_study *st) { return st->t_end; }
void dyn_study_set_max_steps(dyn_study *st, double max_steps) { st->max_steps = max_steps; }
void dyn_study_set_snapshots(dyn_study *st, size_t n) { st->nsnap = n; }
const char *dyn_study_title(const dyn_study *st) { return st->title; }

void dyn_study_set_t_end(dyn_study *st, double t_end)
{
    const double frac = st->t_end > 0 ? st->win0 / st->t_end : 0.5;
    if (st->win1 >= st->t_end) st->win1 = t_end;
    if (st->win0 >= t_end) st->win0 = frac * t_end;
    st->t_end = t_end;
}
