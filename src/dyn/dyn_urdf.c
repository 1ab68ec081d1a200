/* Robots from URDF (docs/urdf.md), read with libxml2: links with their mass
 * properties and meshes, joints (revolute, continuous, prismatic, fixed),
 * fixed joints merged, and the robot added to a spatial dyn_model.  Every
 * error names the file, the line and the element.
 *
 * Frames are a position and Euler parameters: a point x of the child frame
 * is p + A(e) x in the parent frame.  URDF's rpy is the fixed-axis X-Y-Z
 * rotation, A = Rz(yaw) Ry(pitch) Rx(roll). */
#include <libxml/parser.h>
#include <libxml/tree.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dyn_impl.h"

struct dyn_urdf {
    char *path, *dir, *name;
    dyn_urdf_link *links;
    dyn_urdf_joint *joints;
    size_t nlinks, njoints;
};

/* ---- frames ----------------------------------------------------------- */

static void quat_axis_angle(const double axis[3], double angle, double e[4])
{
    const double s = sin(0.5 * angle);
    e[0] = cos(0.5 * angle);
    for (int k = 0; k < 3; k++) e[k + 1] = s * axis[k];
}

static void rpy_quat(const double rpy[3], double e[4])
{
    static const double ex[3] = {1, 0, 0}, ey[3] = {0, 1, 0}, ez[3] = {0, 0, 1};
    double qx[4], qy[4], qz[4];
    quat_axis_angle(ex, rpy[0], qx);
    quat_axis_angle(ey, rpy[1], qy);
    quat_axis_angle(ez, rpy[2], qz);
    dyn__ep_mul(qz, qy, e);
    dyn__ep_mul(e, qx, e);
}

/* c = a b: the frame b (given in a) in a's parent. */
static void frame_mul(const dyn_urdf_frame *a, const dyn_urdf_frame *b, dyn_urdf_frame *c)
{
    double A[9], x[3];
    dyn__ep_rot(a->quat, A);
    dyn__mat3v(A, b->pos, x);
    dyn_urdf_frame r;
    for (int k = 0; k < 3; k++) r.pos[k] = a->pos[k] + x[k];
    dyn__ep_mul(a->quat, b->quat, r.quat);
    *c = r;
}

void dyn_urdf_frame_point(const dyn_urdf_frame *f, const double x[3], double y[3])
{
    double A[9], v[3];
    dyn__ep_rot(f->quat, A);
    dyn__mat3v(A, x, v);
    for (int k = 0; k < 3; k++) y[k] = f->pos[k] + v[k];
}

/* Full 3 x 3 tensor (column-major) from Ixx Iyy Izz Ixy Iyz Izx and back. */
static void tensor_full(const double t[6], double I[9])
{
    I[0] = t[0]; I[4] = t[1]; I[8] = t[2];
    I[1] = I[3] = t[3];
    I[5] = I[7] = t[4];
    I[2] = I[6] = t[5];
}

/* t (about the centre, axes of the frame e) into the parent axes: A I A',
 * the congruence B' I B with B = A' (the rotation of e's conjugate). */
static void tensor_rotate(const double e[4], const double t[6], double out[6])
{
    const double ec[4] = {e[0], -e[1], -e[2], -e[3]};
    double At[9], I[9], tmp[9], R[9];
    dyn__ep_rot(ec, At);
    tensor_full(t, I);
    dyn__congruence(3, 3, I, At, tmp, R);
    out[0] = R[0]; out[1] = R[4]; out[2] = R[8];
    out[3] = 0.5 * (R[3] + R[1]);
    out[4] = 0.5 * (R[7] + R[5]);
    out[5] = 0.5 * (R[2] + R[6]);
}

/* ---- reading ---------------------------------------------------------- */

typedef struct rd {
    const char *path;
    dyn_urdf *u;
    fx_ctx *ctx;
    size_t npkg;
    const char *const *pkg;
} rd;

static fx_code fail_el(rd *r, const xmlNode *n, const char *fmt, ...) FX_PRINTF(3, 4);
static fx_code fail_el(rd *r, const xmlNode *n, const char *fmt, ...)
{
    if (fx_ctx_code(r->ctx)) return fx_ctx_code(r->ctx);   /* the first failure wins */
    va_list ap;
    va_start(ap, fmt);
    char *msg = fx_vaprintf(r->ctx, fmt, ap);   /* whole, of any length */
    va_end(ap);
    if (!msg) return fx_ctx_code(r->ctx);
    FX_FAIL_IN(r->ctx, FX_EPARSE, r->path, n ? xmlGetLineNo(n) : 0, "<%s>: %s",
               n ? (const char *)n->name : "robot", msg);
    free(msg);
    return fx_ctx_code(r->ctx);
}

static int is_el(const xmlNode *n, const char *name)
{
    return n->type == XML_ELEMENT_NODE && !strcmp((const char *)n->name, name);
}

static const xmlNode *child(const xmlNode *n, const char *name)
{
    for (const xmlNode *c = n->children; c; c = c->next)
        if (is_el(c, name)) return c;
    return NULL;
}

/* An attribute's value (owned by the caller, xmlFree), NULL when absent. */
static char *attr(const xmlNode *n, const char *name)
{
    return (char *)xmlGetProp(n, (const xmlChar *)name);
}

static char *dup_str(rd *r, const char *s)
{
    char *d = fx_malloc(r->ctx, strlen(s) + 1, 1);
    if (d) strcpy(d, s);
    return d;
}

/* A required name attribute, copied. */
static fx_code name_attr(rd *r, const xmlNode *n, const char *what, char **out)
{
    char *s = attr(n, "name");
    if (!s || !*s) {
        xmlFree(s);
        return fail_el(r, n, "%s: expected a name attribute", what);
    }
    *out = dup_str(r, s);
    xmlFree(s);
    return *out ? FX_OK : fx_ctx_code(r->ctx);
}

/* Attribute `name` of n as exactly `count` numbers; absent: def (NULL: required). */
static fx_code nums(rd *r, const xmlNode *n, const char *name, double *v, int count,
                    const double *def)
{
    char *s = attr(n, name);
    if (!s) {
        if (def) {
            memcpy(v, def, (size_t)count * sizeof *v);
            return FX_OK;
        }
        return fail_el(r, n, "expected the attribute %s (%d number%s)", name, count,
                       count > 1 ? "s" : "");
    }
    const char *p = s;
    int k = 0;
    for (;;) {
        while (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r') p++;
        if (!*p) break;
        char *end;
        errno = 0;
        const double x = strtod(p, &end);
        if (end == p || errno == ERANGE || !isfinite(x) || k == count) {
            fx_code rc = fail_el(r, n, "%s: expected %d number%s, got '%s'", name, count,
                                 count > 1 ? "s" : "", s);
            xmlFree(s);
            return rc;
        }
        v[k++] = x;
        p = end;
    }
    if (k != count) {
        fx_code rc = fail_el(r, n, "%s: expected %d number%s, got '%s'", name, count,
                             count > 1 ? "s" : "", s);
        xmlFree(s);
        return rc;
    }
    xmlFree(s);
    return FX_OK;
}

/* <origin xyz rpy> (absent: identity). */
static fx_code origin(rd *r, const xmlNode *parent, dyn_urdf_frame *f)
{
    static const double z[3] = {0, 0, 0};
    const xmlNode *o = child(parent, "origin");
    double rpy[3] = {0, 0, 0};
    memset(f, 0, sizeof *f);
    f->quat[0] = 1.0;
    if (!o) return FX_OK;
    if (nums(r, o, "xyz", f->pos, 3, z) || nums(r, o, "rpy", rpy, 3, z))
        return fx_ctx_code(r->ctx);
    rpy_quat(rpy, f->quat);
    return FX_OK;
}

/* The folder of package pk (plen bytes) in the list NAME=DIR (the first
 * of that name), or NULL. */
static const char *package_dir(size_t npkg, const char *const *pkg, const char *pk,
                               size_t plen)
{
    for (size_t i = 0; i < npkg; i++) {
        const char *eq = strchr(pkg[i], '=');
        if (eq && (size_t)(eq - pkg[i]) == plen && !strncmp(pkg[i], pk, plen)) return eq + 1;
    }
    return NULL;
}

/* A mesh file name resolved: package://NAME/REST against --package
 * NAME=DIR, file://PATH as is, a relative path against the URDF's folder. */
static fx_code resolve(rd *r, const char *fn, char **out)
{
    const char *dir = NULL, *rest = fn;
    size_t dlen = 0;
    if (!strncmp(fn, "package://", 10)) {
        const char *pk = fn + 10, *slash = strchr(pk, '/');
        const size_t plen = slash ? (size_t)(slash - pk) : strlen(pk);
        dir = package_dir(r->npkg, r->pkg, pk, plen);
        if (!dir) {   /* kept as written: dyn_urdf_link_mesh says what is missing */
            *out = dup_str(r, fn);
            return *out ? FX_OK : fx_ctx_code(r->ctx);
        }
        dlen = strlen(dir);
        rest = slash ? slash + 1 : "";
    } else if (!strncmp(fn, "file://", 7)) {
        rest = fn + 7;
    } else if (fn[0] != '/') {
        dir = r->u->dir;
        dlen = strlen(dir);
    }
    char *p = fx_malloc(r->ctx, dlen + strlen(rest) + 2, 1);
    if (!p) return fx_ctx_code(r->ctx);
    if (dir && dlen)
        sprintf(p, "%s%s%s", dir, dir[dlen - 1] == '/' ? "" : "/", rest);
    else
        strcpy(p, rest);
    *out = p;
    return FX_OK;
}

/* The first mesh of a <collision> (else a <visual>) element. */
static fx_code read_mesh(rd *r, const xmlNode *ln, dyn_urdf_link *l)
{
    static const double one[3] = {1, 1, 1};
    for (int pass = 0; pass < 2 && !l->mesh; pass++)
        for (const xmlNode *c = ln->children; c; c = c->next) {
            if (!is_el(c, pass ? "visual" : "collision")) continue;
            const xmlNode *g = child(c, "geometry"), *mesh = g ? child(g, "mesh") : NULL;
            if (!mesh) continue;
            char *fn = attr(mesh, "filename");
            if (!fn || !*fn) {
                xmlFree(fn);
                return fail_el(r, mesh, "expected a filename attribute");
            }
            char *res = NULL;
            fx_code rc = resolve(r, fn, &res);
            xmlFree(fn);
            l->mesh = res;
            l->mesh_line = xmlGetLineNo(mesh);
            if (rc || nums(r, mesh, "scale", l->mesh_scale, 3, one) ||
                origin(r, c, &l->mesh_frame))
                return fx_ctx_code(r->ctx);
            break;
        }
    return FX_OK;
}

/* t (Ixx Iyy Izz Ixy Iyz Izx) positive semi-definite, to round-off of its
 * size: the diagonal and the principal minors. */
static int psd3(const double t[6])
{
    const double sc = fabs(t[0]) + fabs(t[1]) + fabs(t[2]), tol = 1e-12 * sc;
    const double m01 = t[0] * t[1] - t[3] * t[3], m12 = t[1] * t[2] - t[4] * t[4],
                 m02 = t[0] * t[2] - t[5] * t[5];
    const double d3 = t[0] * m12 - t[3] * (t[3] * t[2] - t[4] * t[5]) +
                      t[5] * (t[3] * t[4] - t[1] * t[5]);
    return t[0] >= -tol && t[1] >= -tol && t[2] >= -tol && m01 >= -tol * sc &&
           m12 >= -tol * sc && m02 >= -tol * sc && d3 >= -tol * sc * sc;
}

static fx_code read_link(rd *r, const xmlNode *n, dyn_urdf_link *l)
{
    l->line = xmlGetLineNo(n);
    l->parent_joint = SIZE_MAX;
    l->mesh_frame.quat[0] = 1.0;
    l->in_body.quat[0] = 1.0;
    if (name_attr(r, n, "link", (char **)&l->name)) return fx_ctx_code(r->ctx);
    const xmlNode *in = child(n, "inertial");
    if (in) {
        dyn_urdf_frame f;
        const xmlNode *mn = child(in, "mass"), *tn = child(in, "inertia");
        if (!mn) return fail_el(r, in, "link '%s': expected <mass value=...>", l->name);
        if (!tn) return fail_el(r, in, "link '%s': expected <inertia ixx=... izz=...>", l->name);
        double t[6];
        static const char *const comp[6] = {"ixx", "iyy", "izz", "ixy", "iyz", "ixz"};
        if (origin(r, in, &f) || nums(r, mn, "value", &l->mass, 1, NULL))
            return fx_ctx_code(r->ctx);
        for (int k = 0; k < 6; k++)
            if (nums(r, tn, comp[k], &t[k], 1, NULL)) return fx_ctx_code(r->ctx);
        if (!(l->mass >= 0.0)) return fail_el(r, mn, "link '%s': mass %g < 0", l->name, l->mass);
        /* a mass distribution's tensor: positive semi-definite, and its
         * principal moments satisfy A + B >= C (tr(I)/2 - I is the second
         * moment matrix, also positive semi-definite) */
        const double h = 0.5 * (t[0] + t[1] + t[2]);
        const double S[6] = {h - t[0], h - t[1], h - t[2], -t[3], -t[4], -t[5]};
        if (!psd3(t))
            return fail_el(r, tn, "link '%s': the inertia tensor is not positive "
                           "semi-definite", l->name);
        if (!psd3(S))
            return fail_el(r, tn, "link '%s': the inertia tensor's principal moments break "
                           "the triangle inequality (A + B >= C)", l->name);
        l->has_inertial = 1;
        for (int k = 0; k < 3; k++) l->com[k] = f.pos[k];
        tensor_rotate(f.quat, t, l->inertia);
    }
    return read_mesh(r, n, l);
}

static fx_code link_index(rd *r, const xmlNode *n, const char *what, size_t *out)
{
    const xmlNode *c = child(n, what);
    if (!c) return fail_el(r, n, "expected <%s link=...>", what);
    char *s = attr(c, "link");
    if (!s) return fail_el(r, c, "expected a link attribute");
    for (size_t i = 0; i < r->u->nlinks; i++)
        if (!strcmp(r->u->links[i].name, s)) {
            *out = i;
            xmlFree(s);
            return FX_OK;
        }
    fx_code rc = fail_el(r, c, "link '%s' is not defined", s);
    xmlFree(s);
    return rc;
}

static fx_code read_joint(rd *r, const xmlNode *n, dyn_urdf_joint *j)
{
    j->line = xmlGetLineNo(n);
    if (name_attr(r, n, "joint", (char **)&j->name)) return fx_ctx_code(r->ctx);
    char *type = attr(n, "type");
    static const char *const types[4] = {"revolute", "continuous", "prismatic", "fixed"};
    int t = -1;
    for (int k = 0; k < 4 && type; k++)
        if (!strcmp(type, types[k])) t = k;
    if (t < 0) {
        fx_code rc = fail_el(r, n, "joint '%s': type '%s': expected revolute, continuous, "
                             "prismatic or fixed", j->name, type ? type : "");
        xmlFree(type);
        return rc;
    }
    xmlFree(type);
    j->type = (dyn_urdf_jtype)t;
    if (link_index(r, n, "parent", &j->parent) || link_index(r, n, "child", &j->child) ||
        origin(r, n, &j->origin))
        return fx_ctx_code(r->ctx);
    if (j->parent == j->child) return fail_el(r, n, "joint '%s': parent is the child", j->name);
    static const double ex[3] = {1, 0, 0};
    const xmlNode *an = child(n, "axis");
    memcpy(j->axis, ex, sizeof ex);
    if (an && nums(r, an, "xyz", j->axis, 3, ex)) return fx_ctx_code(r->ctx);
    const double len = sqrt(dyn__dot3(j->axis, j->axis));
    if (j->type != DYN_URDF_FIXED && !(len > 0.0))
        return fail_el(r, an, "joint '%s': the axis is zero", j->name);
    if (len > 0.0)
        for (int k = 0; k < 3; k++) j->axis[k] /= len;
    const xmlNode *ln = child(n, "limit");
    if (!ln && (j->type == DYN_URDF_REVOLUTE || j->type == DYN_URDF_PRISMATIC))
        return fail_el(r, n, "joint '%s': a %s joint needs <limit effort=... velocity=...>",
                       j->name, types[t]);
    if (ln) {
        const double z = 0.0;
        if (nums(r, ln, "lower", &j->lower, 1, &z) || nums(r, ln, "upper", &j->upper, 1, &z) ||
            nums(r, ln, "effort", &j->effort, 1, NULL) ||
            nums(r, ln, "velocity", &j->velocity, 1, NULL))
            return fx_ctx_code(r->ctx);
        j->has_limit = j->type != DYN_URDF_CONTINUOUS;
    }
    const xmlNode *dn = child(n, "dynamics");
    if (dn) {
        const double z = 0.0;
        if (nums(r, dn, "damping", &j->damping, 1, &z) ||
            nums(r, dn, "friction", &j->friction, 1, &z))
            return fx_ctx_code(r->ctx);
        if (!(j->damping >= 0.0 && j->friction >= 0.0))
            return fail_el(r, dn, "joint '%s': damping and friction must be >= 0", j->name);
    }
    if (child(n, "mimic"))
        return fail_el(r, child(n, "mimic"), "joint '%s': mimic joints are not supported",
                       j->name);
    return FX_OK;
}

/* Orders the links depth first from the root (parents before children,
 * siblings in file order), each joint after its parent's; merges the
 * links of fixed joints into their parents. */
static fx_code order_tree(rd *r, const xmlNode *root)
{
    dyn_urdf *u = r->u;
    const size_t nl = u->nlinks, nj = u->njoints;
    size_t *pj = fx_malloc(r->ctx, nl ? nl : 1, sizeof *pj);
    size_t *lmap = fx_malloc(r->ctx, nl ? nl : 1, sizeof *lmap);
    size_t *stack = fx_malloc(r->ctx, nl ? nl : 1, sizeof *stack);
    dyn_urdf_link *L = fx_calloc(r->ctx, nl ? nl : 1, sizeof *L);
    dyn_urdf_joint *J = fx_calloc(r->ctx, nj ? nj : 1, sizeof *J);
    fx_code rc = FX_OK;
    if (!pj || !lmap || !stack || !L || !J) {
        rc = fx_ctx_code(r->ctx);
        goto done;
    }
    for (size_t i = 0; i < nl; i++) pj[i] = SIZE_MAX;
    for (size_t k = 0; k < nj; k++) {
        const size_t c = u->joints[k].child;
        if (pj[c] != SIZE_MAX) {
            rc = FX_FAIL_IN(r->ctx, FX_EPARSE, r->path, u->joints[k].line, "<joint>: joint "
                            "'%s': link '%s' is already the child of joint '%s'",
                            u->joints[k].name, u->links[c].name, u->joints[pj[c]].name);
            goto done;
        }
        pj[c] = k;
    }
    size_t rootl = SIZE_MAX;
    for (size_t i = 0; i < nl; i++)
        if (pj[i] == SIZE_MAX) {
            if (rootl != SIZE_MAX) {
                rc = FX_FAIL_IN(r->ctx, FX_EPARSE, r->path, u->links[i].line, "<link>: links "
                                "'%s' and '%s' are both roots (no joint has them as child): "
                                "expected one tree", u->links[rootl].name, u->links[i].name);
                goto done;
            }
            rootl = i;
        }
    if (rootl == SIZE_MAX) {
        rc = fail_el(r, root, "the joints form a loop: expected a tree with one root link");
        goto done;
    }
    /* depth first, children pushed in reverse file order */
    size_t sp = 0, nout = 0;
    stack[sp++] = rootl;
    while (sp) {
        const size_t i = stack[--sp];
        lmap[i] = nout++;
        for (size_t k = nj; k-- > 0;)
            if (u->joints[k].parent == i) stack[sp++] = u->joints[k].child;
    }
    if (nout != nl) {
        for (size_t i = 0; i < nl; i++) lmap[i] = SIZE_MAX;
        sp = 0;
        stack[sp++] = rootl;
        while (sp) {
            const size_t i = stack[--sp];
            lmap[i] = 0;
            for (size_t k = 0; k < nj; k++)
                if (u->joints[k].parent == i) stack[sp++] = u->joints[k].child;
        }
        for (size_t i = 0; i < nl; i++)
            if (lmap[i] == SIZE_MAX) {
                rc = FX_FAIL_IN(r->ctx, FX_EPARSE, r->path, u->links[i].line, "<link>: link "
                                "'%s' is not connected to the root '%s' (its joints form a "
                                "loop)", u->links[i].name, u->links[rootl].name);
                goto done;
            }
    }
    for (size_t i = 0; i < nl; i++) L[lmap[i]] = u->links[i];
    /* joint of link i (i >= 1) in the new order is joint i - 1 */
    for (size_t i = 0; i < nl; i++) {
        if (pj[i] == SIZE_MAX) continue;
        dyn_urdf_joint *j = &J[lmap[i] - 1];
        *j = u->joints[pj[i]];
        j->parent = lmap[j->parent];
        j->child = lmap[j->child];
        L[j->child].parent_joint = lmap[i] - 1;
    }
    free(u->links);
    free(u->joints);
    u->links = L;
    u->joints = J;
    L = NULL;
    J = NULL;
    /* merge: a link fixed to its parent lives in its parent's body */
    for (size_t i = 0; i < nl; i++) {
        dyn_urdf_link *l = &u->links[i];
        l->body = i;
        l->in_body = (dyn_urdf_frame){{0, 0, 0}, {1, 0, 0, 0}};
        if (i == 0) continue;
        const dyn_urdf_joint *j = &u->joints[l->parent_joint];
        if (j->type != DYN_URDF_FIXED) continue;
        const dyn_urdf_link *p = &u->links[j->parent];
        l->body = p->body;
        frame_mul(&p->in_body, &j->origin, &l->in_body);
    }
done:
    free(pj);
    free(lmap);
    free(stack);
    free(L);
    free(J);
    return rc;
}

static void quiet_xml(void *ctx, const char *msg, ...)
{
    (void)ctx;
    (void)msg;
}

fx_code dyn_urdf_read(const char *path, size_t npkg, const char *const *pkg, dyn_urdf **out,
                      fx_ctx *ctx)
{
    for (size_t i = 0; i < npkg; i++)
        if (!strchr(pkg[i], '=') || pkg[i][0] == '=')
            return FX_FAIL(ctx, FX_EINVAL, "--package '%s': expected NAME=DIR", pkg[i]);
    dyn_urdf *u = fx_calloc(ctx, 1, sizeof *u);
    if (!u) return fx_ctx_code(ctx);
    rd r = {path, u, ctx, npkg, pkg};
    xmlDoc *doc = NULL;
    fx_code rc;
    /* the robot itself may be package://NAME/REST, as ROS names it */
    if (!strncmp(path, "package://", 10)) {
        const char *pk = path + 10, *slash = strchr(pk, '/');
        const size_t plen = slash ? (size_t)(slash - pk) : strlen(pk);
        if (!package_dir(npkg, pkg, pk, plen)) {
            FX_FAIL_IN(ctx, FX_EINVAL, path, 0, "package '%.*s' is not known (give --package "
                       "%.*s=DIR)", (int)plen, pk, (int)plen, pk);
            goto fail;
        }
        if (resolve(&r, path, &u->path)) goto fail;
        path = r.path = u->path;
    } else {
        u->path = dup_str(&r, path);
    }
    if (!u->path) goto fail;
    {
        const char *slash = strrchr(path, '/');
        const size_t n = slash ? (size_t)(slash - path) : 1;
        if (!(u->dir = fx_malloc(ctx, n + 1, 1))) goto fail;
        memcpy(u->dir, slash ? path : ".", n);
        u->dir[n] = 0;
    }
    FILE *f = fopen(path, "rb");
    if (!f) {
        FX_FAIL_IN(ctx, FX_EIO, path, 0, "cannot open: %s", strerror(errno));
        goto fail;
    }
    fclose(f);
    xmlSetGenericErrorFunc(NULL, quiet_xml);
    doc = xmlReadFile(path, NULL, XML_PARSE_NONET | XML_PARSE_NOBLANKS);
    if (!doc) {
        const xmlError *e = xmlGetLastError();
        FX_FAIL_IN(ctx, FX_EPARSE, path, e ? e->line : 0, "not well-formed XML: %s",
                   e && e->message ? e->message : "(no message)");
        goto fail;
    }
    const xmlNode *root = xmlDocGetRootElement(doc);
    if (!root || !is_el(root, "robot")) {
        FX_FAIL_IN(ctx, FX_EPARSE, path, root ? xmlGetLineNo(root) : 1, "<%s>: expected "
                   "<robot> as the root element", root ? (const char *)root->name : "");
        goto fail;
    }
    {
        char *nm = attr(root, "name");
        u->name = dup_str(&r, nm ? nm : "");
        xmlFree(nm);
        if (!u->name) goto fail;
    }
    for (const xmlNode *c = root->children; c; c = c->next) {
        if (is_el(c, "link")) u->nlinks++;
        if (is_el(c, "joint")) u->njoints++;
    }
    if (!u->nlinks) {
        fail_el(&r, root, "expected at least one <link>");
        goto fail;
    }
    u->links = fx_calloc(ctx, u->nlinks, sizeof *u->links);
    u->joints = fx_calloc(ctx, u->njoints ? u->njoints : 1, sizeof *u->joints);
    if (!u->links || !u->joints) goto fail;
    size_t il = 0, ij = 0;
    for (const xmlNode *c = root->children; c; c = c->next)
        if (is_el(c, "link")) {
            if (read_link(&r, c, &u->links[il])) goto fail;
            for (size_t k = 0; k < il; k++)
                if (!strcmp(u->links[k].name, u->links[il].name)) {
                    fail_el(&r, c, "link '%s' is defined twice (first on line %ld)",
                            u->links[k].name, u->links[k].line);
                    goto fail;
                }
            il++;
        }
    for (const xmlNode *c = root->children; c; c = c->next)
        if (is_el(c, "joint")) {
            if (read_joint(&r, c, &u->joints[ij])) goto fail;
            for (size_t k = 0; k < ij; k++)
                if (!strcmp(u->joints[k].name, u->joints[ij].name)) {
                    fail_el(&r, c, "joint '%s' is defined twice (first on line %ld)",
                            u->joints[k].name, u->joints[k].line);
                    goto fail;
                }
            ij++;
        }
    if (order_tree(&r, root)) goto fail;
    xmlFreeDoc(doc);
    *out = u;
    return FX_OK;
fail:
    rc = fx_ctx_code(ctx);
    xmlFreeDoc(doc);
    dyn_urdf_destroy(&u);
    return rc;
}

void dyn_urdf_destroy(dyn_urdf **up)
{
    dyn_urdf *u = up ? *up : NULL;
    if (!u) return;
    for (size_t i = 0; u->links && i < u->nlinks; i++) {
        free((char *)u->links[i].name);
        free((char *)u->links[i].mesh);
    }
    for (size_t i = 0; u->joints && i < u->njoints; i++) free((char *)u->joints[i].name);
    free(u->links);
    free(u->joints);
    free(u->path);
    free(u->dir);
    free(u->name);
    free(u);
    *up = NULL;
}

fx_code dyn_urdf_link_mesh(const dyn_urdf *u, size_t link, const char **path, fx_ctx *ctx)
{
    const dyn_urdf_link *l = &u->links[link];
    if (!l->mesh)
        return FX_FAIL_IN(ctx, FX_EINVAL, u->path, l->line, "<link>: link '%s' has no mesh "
                          "(<collision> or <visual> <geometry><mesh filename=...>)", l->name);
    if (!strncmp(l->mesh, "package://", 10)) {
        const char *pk = l->mesh + 10, *slash = strchr(pk, '/');
        const int plen = slash ? (int)(slash - pk) : (int)strlen(pk);
        return FX_FAIL_IN(ctx, FX_EINVAL, u->path, l->mesh_line, "<mesh>: filename '%s': "
                          "package '%.*s' is not known (give --package %.*s=DIR)", l->mesh,
                          plen, pk, plen, pk);
    }
    *path = l->mesh;
    return FX_OK;
}

const char *dyn_urdf_name(const dyn_urdf *u) { return u->name; }
const char *dyn__urdf_path(const dyn_urdf *u) { return u->path; }
size_t dyn_urdf_nlinks(const dyn_urdf *u) { return u->nlinks; }
size_t dyn_urdf_njoints(const dyn_urdf *u) { return u->njoints; }
const dyn_urdf_link *dyn_urdf_link_at(const dyn_urdf *u, size_t i) { return &u->links[i]; }
const dyn_urdf_joint *dyn_urdf_joint_at(const dyn_urdf *u, size_t i) { return &u->joints[i]; }

int dyn__urdf_link_find(const dyn_urdf *u, const char *name, size_t *link)
{
    for (size_t i = 0; i < u->nlinks; i++)
        if (!strcmp(u->links[i].name, name)) {
            if (link) *link = i;
            return 1;
        }
    return 0;
}

int dyn__urdf_joint_find(const dyn_urdf *u, const char *name, size_t *joint)
{
    for (size_t i = 0; i < u->njoints; i++)
        if (!strcmp(u->joints[i].name, name)) {
            if (joint) *joint = i;
            return 1;
        }
    return 0;
}

/* Whether link i is link top or below it in the tree. */
static int below(const dyn_urdf *u, size_t i, size_t top)
{
    while (i != top && i != 0) i = u->joints[u->links[i].parent_joint].parent;
    return i == top;
}

/* The mass of the links of body b that are at or below link top (every one
 * of b's for top = b), in b's frame. */
static void merged_mass(const dyn_urdf *u, size_t b, size_t top, dyn_rigid *r)
{
    memset(r, 0, sizeof *r);
    double s[3] = {0, 0, 0};
    for (size_t i = 0; i < u->nlinks; i++) {
        const dyn_urdf_link *l = &u->links[i];
        if (l->body != b || !l->has_inertial || !below(u, i, top)) continue;
        double c[3];
        dyn_urdf_frame_point(&l->in_body, l->com, c);
        r->mass += l->mass;
        for (int k = 0; k < 3; k++) s[k] += l->mass * c[k];
    }
    if (r->mass > 0.0)
        for (int k = 0; k < 3; k++) r->com[k] = s[k] / r->mass;
    /* each link's tensor turned into the body's axes, moved to the common
     * centre (parallel axes: m (|d|^2 I - d d'), as tensor entries) */
    for (size_t i = 0; i < u->nlinks; i++) {
        const dyn_urdf_link *l = &u->links[i];
        if (l->body != b || !l->has_inertial || !below(u, i, top)) continue;
        double c[3], t[6], d[3];
        dyn_urdf_frame_point(&l->in_body, l->com, c);
        tensor_rotate(l->in_body.quat, l->inertia, t);
        for (int k = 0; k < 3; k++) d[k] = c[k] - r->com[k];
        const double dd = dyn__dot3(d, d);
        for (int k = 0; k < 3; k++) r->inertia3[k] += t[k] + l->mass * (dd - d[k] * d[k]);
        r->inertia3[3] += t[3] - l->mass * d[0] * d[1];
        r->inertia3[4] += t[4] - l->mass * d[1] * d[2];
        r->inertia3[5] += t[5] - l->mass * d[2] * d[0];
    }
}

void dyn_urdf_body_mass(const dyn_urdf *u, size_t b, dyn_rigid *r) { merged_mass(u, b, b, r); }

void dyn__urdf_fixed_mass(const dyn_urdf *u, size_t top, dyn_rigid *r)
{
    merged_mass(u, u->links[top].body, top, r);
}

/* ---- the robot in a model --------------------------------------------- */

void dyn_urdf_opts_default(dyn_urdf_opts *o)
{
    memset(o, 0, sizeof *o);
    o->damping = 1;
}

/* The joint frame moved by the coordinate q, in the parent link's frame:
 * the child link's frame. */
static void joint_moved(const dyn_urdf_joint *j, double q, dyn_urdf_frame *f)
{
    dyn_urdf_frame mv = {{0, 0, 0}, {1, 0, 0, 0}};
    if (j->type == DYN_URDF_REVOLUTE || j->type == DYN_URDF_CONTINUOUS)
        quat_axis_angle(j->axis, q, mv.quat);
    else if (j->type == DYN_URDF_PRISMATIC)
        for (int k = 0; k < 3; k++) mv.pos[k] = q * j->axis[k];
    frame_mul(&j->origin, &mv, f);
}

/* The frame of every link as posed at q0 (global). */
static void posed_frames(const dyn_urdf *u, const double *q0, dyn_urdf_frame *F)
{
    F[0] = (dyn_urdf_frame){{0, 0, 0}, {1, 0, 0, 0}};
    for (size_t i = 1; i < u->nlinks; i++) {
        const size_t k = u->links[i].parent_joint;
        dyn_urdf_frame c;
        joint_moved(&u->joints[k], q0 ? q0[k] : 0.0, &c);
        frame_mul(&F[u->joints[k].parent], &c, &F[i]);
    }
}

void dyn__urdf_link_frame(const dyn_urdf *u, const double *q, size_t link, dyn_urdf_frame *f)
{
    dyn_urdf_frame g = {{0, 0, 0}, {1, 0, 0, 0}};
    for (size_t l = link; l != 0;) {
        const size_t k = u->links[l].parent_joint;
        dyn_urdf_frame c;
        joint_moved(&u->joints[k], q ? q[k] : 0.0, &c);
        frame_mul(&c, &g, &g);
        l = u->joints[k].parent;
    }
    *f = g;
}

/* The interface node of reduced body b at x (its frame), within 1e-9 of
 * the body's size; 0 when there is none. */
static long node_at(const red_body *b, const double x[3])
{
    double size = 0.0, best = INFINITY;
    long id = 0;
    for (size_t k = 0; k < b->ninode; k++)
        for (int c = 0; c < 3; c++) size = fmax(size, fabs(b->ixyz[3 * k + c]));
    for (size_t k = 0; k < b->ninode; k++) {
        double d = 0.0;
        for (int c = 0; c < 3; c++) d = fmax(d, fabs(b->ixyz[3 * k + c] - x[c]));
        if (d < best) {
            best = d;
            id = b->inode[k];
        }
    }
    return best <= 1e-9 * fmax(size, 1e-300) ? id : 0;
}

/* A joint point on a flexible link: its interface node at x (link frame). */
static fx_code flex_point(const dyn_urdf *u, dyn_model *m, size_t body, const char *name,
                          const dyn_urdf_joint *j, const double x[3], size_t *pt, fx_ctx *ctx)
{
    const long node = node_at(m->bodies[body].rb, x);
    if (!node)
        return FX_FAIL_IN(ctx, FX_EINVAL, u->path, j->line, "<joint>: joint '%s': the "
                          "flexible link '%s' has no interface node at the joint origin (%g, "
                          "%g, %g) of its frame (is its body file the link's, from flexcms "
                          "link?)", j->name, m->bodies[body].name, x[0], x[1], x[2]);
    return dyn_add_node_point(m, body, name, node, pt, ctx);
}

/* Link i's reduced body in place of the rigid one: clamped at the
 * interface node at its frame's origin (its parent joint).  The links
 * fixed to it are in the body (flexcms link's rigid attachments). */
static fx_code add_flex_link(const dyn_urdf *u, dyn_model *m, size_t i, red_body **rb,
                             const dyn_flex_opts *fo0, const dyn_pose *pose, size_t *id,
                             fx_ctx *ctx)
{
    const dyn_urdf_link *l = &u->links[i];
    static const double z3[3] = {0, 0, 0};
    dyn_flex_opts fo;
    if (fo0) {
        fo = *fo0;
    } else {
        memset(&fo, 0, sizeof fo);
        fo.rediag = 1;
    }
    fo.ref = DYN_REF_CLAMPED;
    if (!(fo.node_a = node_at(*rb, z3))) {
        red_body_destroy(rb);
        return FX_FAIL_IN(ctx, FX_EINVAL, u->path, u->joints[l->parent_joint].line, "<joint>: "
                          "joint '%s': the flexible link '%s' has no interface node at its "
                          "frame's origin, the joint's (is its body file the link's, from "
                          "flexcms link?)", u->joints[l->parent_joint].name, l->name);
    }
    return dyn_add_flexible(m, l->name, rb, &fo, pose, id, ctx);
}

static int is_driven(const dyn_urdf_opts *o, const char *name)
{
    for (size_t i = 0; o->driven && o->driven[i]; i++)
        if (!strcmp(o->driven[i], name)) return 1;
    return 0;
}

fx_code dyn_urdf_add(const dyn_urdf *u, dyn_model *m, const dyn_urdf_opts *o, size_t *body_of,
                     fx_ctx *ctx)
{
    if (m->dim != 3) return FX_FAIL(ctx, FX_EINVAL, "%s: a URDF robot needs a spatial model",
                                    u->path);
    dyn_urdf_opts def;
    if (!o) {
        dyn_urdf_opts_default(&def);
        o = &def;
    }
    const size_t nl = u->nlinks;
    dyn_urdf_frame *F = fx_malloc(ctx, nl, sizeof *F);
    size_t *bid = fx_malloc(ctx, nl, sizeof *bid);
    char *pn = NULL;
    fx_code rc = FX_OK;
    if (!F || !bid) goto fail;
    posed_frames(u, o->q0, F);
    for (size_t i = 0; i < nl; i++) {
        const dyn_urdf_link *l = &u->links[i];
        if (l->body == 0) {
            bid[i] = 0;
            if (i == 0 && l->has_inertial && l->mass > 0.0)
                fx_info(ctx, "%s: the root link '%s' is the ground (its mass %g is not used)",
                        u->path, l->name, l->mass);
            continue;
        }
        if (l->body != i) {
            bid[i] = bid[l->body];
            continue;
        }
        dyn_pose pose = {{F[i].pos[0], F[i].pos[1], F[i].pos[2]}, 0.0,
                         {F[i].quat[0], F[i].quat[1], F[i].quat[2], F[i].quat[3]}};
        if (o->flex && o->flex[i]) {
            if (add_flex_link(u, m, i, &o->flex[i], o->flex_opts ? &o->flex_opts[i] : NULL,
                              &pose, &bid[i], ctx))
                goto fail;
            continue;
        }
        dyn_rigid r;
        dyn_urdf_body_mass(u, i, &r);
        if (!(r.mass > 0.0)) {
            rc = FX_FAIL_IN(ctx, FX_EINVAL, u->path, l->line, "<link>: link '%s' moves but has "
                            "no mass (with the links fixed to it): give it an <inertial>",
                            l->name);
            goto fail;
        }
        if (dyn_add_rigid(m, l->name, &r, &pose, &bid[i], ctx)) goto fail;
    }
    /* joint points: the joint frame's origin on the parent body (in the
     * body's frame) and on the child (its origin) */
    size_t cap = 0;
    for (size_t k = 0; k < u->njoints; k++) {
        const dyn_urdf_joint *j = &u->joints[k];
        if (j->type == DYN_URDF_FIXED) continue;
        const dyn_urdf_link *pl = &u->links[j->parent], *cl = &u->links[j->child];
        const size_t need = strlen(u->links[pl->body].name) + strlen(cl->name) +
                            strlen(j->name) + 16;
        if (need > cap) {
            char *t = fx_realloc(ctx, pn, need, 1);
            if (!t) goto fail;
            pn = t;
            cap = need;
        }
        dyn_urdf_frame jf;
        frame_mul(&pl->in_body, &j->origin, &jf);
        double axis[3], A[9];
        dyn__ep_rot(jf.quat, A);
        dyn__mat3v(A, j->axis, axis);
        size_t pa, pb, jid;
        snprintf(pn, cap, "%s.%s", pl->body ? u->links[pl->body].name : "ground", j->name);
        static const double z3[3] = {0, 0, 0};
        if (m->bodies[bid[j->parent]].kind == DYN__FLEX
                ? flex_point(u, m, bid[j->parent], pn, j, jf.pos, &pa, ctx)
                : dyn_add_point(m, bid[j->parent], pn, jf.pos, &pa, ctx))
            goto fail;
        snprintf(pn, cap, "%s.%s", cl->name, j->name);
        if (m->bodies[bid[j->child]].kind == DYN__FLEX
                ? flex_point(u, m, bid[j->child], pn, j, z3, &pb, ctx)
                : dyn_add_point(m, bid[j->child], pn, z3, &pb, ctx))
            goto fail;
        const dyn_joint_type t = j->type == DYN_URDF_PRISMATIC ? DYN_PRISMATIC : DYN_REVOLUTE;
        if (dyn_add_joint(m, t, j->name, pa, pb, axis, &jid, ctx)) goto fail;
        if (t == DYN_REVOLUTE && o->q0 && o->q0[k] != 0.0 &&
            dyn_joint_posed(m, jid, o->q0[k], ctx))
            goto fail;
        if (o->damping && j->damping > 0.0) {
            if (is_driven(o, j->name)) {
                fx_warn(ctx, "%s:%ld: joint '%s': its damping %g is not applied: the study "
                        "drives the joint", u->path, j->line, j->name, j->damping);
            } else {
                char ex[64];
                snprintf(ex, sizeof ex, "-%.17g*qd", j->damping);
                char where[32];
                snprintf(where, sizeof where, "line %ld", j->line);
                if (dyn_drive_force(m, jid, ex, where, ctx)) goto fail;
            }
        }
        if (j->friction > 0.0)
            fx_warn(ctx, "%s:%ld: joint '%s': its friction %g is not applied (Coulomb friction "
                    "is not modelled)", u->path, j->line, j->name, j->friction);
    }
    if (body_of) memcpy(body_of, bid, nl * sizeof *bid);
    free(F);
    free(bid);
    free(pn);
    return FX_OK;
fail:
    rc = fx_ctx_code(ctx);
    free(F);
    free(bid);
    free(pn);
    return rc ? rc : FX_ENOMEM;
}
