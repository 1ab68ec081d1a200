/* Flexible links from a URDF robot's own geometry (docs/urdf.md,
 * "Flexible links"): a tet10 mesh of a link's STL turned into the link
 * frame, the bore around each of its joints found from the URDF joint
 * frame and tied to a joint centre node at the joint origin (RBE2), the
 * density scaled so the FE mass is the URDF mass, written as a deck that
 * flexcms reduce, modes and assemble read as they are. */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dyn_impl.h"
#include "flexcms/io.h"
#include "flexcms/sparse.h"

void dyn_urdf_link_opts_default(dyn_urdf_link_opts *o)
{
    memset(o, 0, sizeof *o);
    o->E = 70e9;             /* cast aluminium */
    o->nu = 0.33;
    o->rho = 2700.0;
    o->window = 0.1;
    o->slack = 0.1;
    o->warn_factor = 0.2;
}

void dyn_urdf_link_fe_free(dyn_urdf_link_fe *f)
{
    if (!f) return;
    free(f->iface);
    free(f->mesh);
    free(f->deck);
    memset(f, 0, sizeof *f);
}

/* The joints of body link `link`: nj moving ones (its parent joint first,
 * then its children's in tree order) and after them *nf fixed ones to its
 * children (the rigid attachments), or an error naming why it cannot be
 * flexible. */
static fx_code link_joints(const dyn_urdf *u, size_t link, size_t *jn, size_t *nj, size_t *nf,
                           fx_ctx *ctx)
{
    const char *path = dyn__urdf_path(u);
    const dyn_urdf_link *l = dyn_urdf_link_at(u, link);
    if (l->body == 0)
        return FX_FAIL_IN(ctx, FX_EINVAL, path, l->line, "<link>: link '%s' is the ground (the "
                          "root, or fixed to it): it has no moving joint to tie a flexible "
                          "body to", l->name);
    if (l->body != link)
        return FX_FAIL_IN(ctx, FX_EINVAL, path, l->line, "<link>: link '%s' is fixed to link "
                          "'%s' (part of its body): make that link flexible", l->name,
                          dyn_urdf_link_at(u, l->body)->name);
    if (!l->has_inertial || !(l->mass > 0.0))
        return FX_FAIL_IN(ctx, FX_EINVAL, path, l->line, "<link>: link '%s' has no mass "
                          "(<inertial>): the density of a flexible link is scaled to it",
                          l->name);
    *nj = *nf = 0;
    jn[(*nj)++] = l->parent_joint;
    for (size_t k = 0; k < dyn_urdf_njoints(u); k++) {
        const dyn_urdf_joint *j = dyn_urdf_joint_at(u, k);
        if (j->parent != link && dyn_urdf_link_at(u, j->parent)->body == link &&
            j->type != DYN_URDF_FIXED)
            return FX_FAIL_IN(ctx, FX_EINVAL, path, j->line, "<joint>: joint '%s' moves link "
                              "'%s' on link '%s', which is fixed to the flexible link '%s': a "
                              "moving joint on a rigid attachment is not supported", j->name,
                              dyn_urdf_link_at(u, j->child)->name,
                              dyn_urdf_link_at(u, j->parent)->name, l->name);
        if (j->parent == link && j->type != DYN_URDF_FIXED) jn[(*nj)++] = k;
    }
    for (size_t k = 0; k < dyn_urdf_njoints(u); k++) {
        const dyn_urdf_joint *j = dyn_urdf_joint_at(u, k);
        if (j->parent == link && j->type == DYN_URDF_FIXED) jn[*nj + (*nf)++] = k;
    }
    return FX_OK;
}

fx_code dyn_urdf_link_check_flexible(const dyn_urdf *u, size_t link, fx_ctx *ctx)
{
    size_t *jn = fx_malloc(ctx, dyn_urdf_njoints(u) + 1, sizeof *jn), nj, nf;
    const fx_code rc = jn ? link_joints(u, link, jn, &nj, &nf, ctx) : fx_ctx_code(ctx);
    free(jn);
    return rc;
}

/* Joint k's origin and axis in link `link`'s frame: the origin of the
 * child's frame for the parent joint, the joint frame for a child joint. */
static void joint_in_link(const dyn_urdf *u, size_t link, size_t k, double o[3], double a[3])
{
    const dyn_urdf_joint *j = dyn_urdf_joint_at(u, k);
    if (j->child == link) {     /* the child frame is the joint frame moved by q */
        for (int c = 0; c < 3; c++) {
            o[c] = 0.0;
            a[c] = j->axis[c];
        }
        return;
    }
    double A[9];
    dyn__ep_rot(j->origin.quat, A);
    dyn__mat3v(A, j->axis, a);
    memcpy(o, j->origin.pos, 3 * sizeof *o);
}

/* Distance of x from the axis (o, a) and its coordinate s along it. */
static void axis_coords(const double x[3], const double o[3], const double a[3], double *r,
                        double *s)
{
    double d[3];
    for (int c = 0; c < 3; c++) d[c] = x[c] - o[c];
    *s = dyn__dot3(d, a);
    double rr = 0.0;
    for (int c = 0; c < 3; c++) {
        const double e = d[c] - *s * a[c];
        rr += e * e;
    }
    *r = sqrt(rr);
}

static double dist3(const double a[3], const double b[3])
{
    return sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                (a[2] - b[2]) * (a[2] - b[2]));
}

/* Mass properties of the mesh with the nominal material from its
 * consistent M and rigid fields (t_x the x translation, f_b = x_b e_x):
 * mass t_x' M t_x, first moments f_b' M t_x, second moments f_a' M f_b
 * (exact for isoparametric elements); c the centre, t the tensor about it
 * (Ixx Iyy Izz Ixy Iyz Izx, tensor entries). */
static fx_code mesh_props(const fe_model *m, double *mass, double c[3], double t[6],
                          fx_ctx *ctx)
{
    fe_system *s = NULL;
    const fe_assemble_opts ao = {.mass = FE_MASS_CONSISTENT};
    if (fe_assemble(m, &ao, &s, ctx)) return fx_ctx_code(ctx);
    const size_t n = fe_system_ndof(s);
    double *f = fx_calloc(ctx, 8 * n, sizeof *f), *Mf = f ? f + 4 * n : NULL;
    fx_code rc = f ? FX_OK : fx_ctx_code(ctx);
    for (size_t i = 0; !rc && i < n; i++)
        if (fe_system_dof_comp(s, i) == FE_UX) {
            const double *x = fe_system_dof_xyz(s, i);
            f[i] = 1.0;
            for (int b = 0; b < 3; b++) f[(size_t)(b + 1) * n + i] = x[b];
        }
    if (!rc) rc = fx_sparse_mult(fe_system_M(s), 0, 1.0, f, n, 0.0, Mf, n, 4, ctx);
    double P[16] = {0};   /* P[a + 4 b] = field a' M field b */
    for (int a = 0; !rc && a < 4; a++)
        for (int b = 0; b < 4; b++)
            for (size_t i = 0; i < n; i++)
                P[a + 4 * b] += f[(size_t)a * n + i] * Mf[(size_t)b * n + i];
    if (!rc) {
        *mass = P[0];
        for (int a = 0; a < 3; a++) c[a] = P[a + 1] / P[0];
        double S[9];     /* second moments about the centre */
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++)
                S[a + 3 * b] = P[(a + 1) + 4 * (b + 1)] - P[0] * c[a] * c[b];
        const double tr = S[0] + S[4] + S[8];
        t[0] = tr - S[0];
        t[1] = tr - S[4];
        t[2] = tr - S[8];
        t[3] = -S[1];
        t[4] = -S[5];
        t[5] = -S[2];
    }
    free(f);
    fe_system_destroy(&s, ctx);
    return rc;
}

/* A tet10 face: its sorted corner ids, and where its 6 nodes are. */
typedef struct face {
    long c[3];
    size_t elem;
    int f;
} face;

static int face_cmp(const void *a, const void *b)
{
    const face *x = a, *y = b;
    for (int k = 0; k < 3; k++)
        if (x->c[k] != y->c[k]) return x->c[k] < y->c[k] ? -1 : 1;
    return 0;
}

/* The nodes on the mesh's surface (faces of one element only): flag[i] 1
 * for a corner node, 2 for a mid-side node (node index order). */
static fx_code surface_nodes(const fe_model *m, unsigned char *flag, fx_ctx *ctx)
{
    /* C3D10 faces: corners and mid-side nodes (Abaqus order) */
    static const int fn[4][6] = {{0, 1, 2, 4, 5, 6}, {0, 1, 3, 4, 8, 7},
                                 {1, 2, 3, 5, 9, 8}, {0, 2, 3, 6, 9, 7}};
    const size_t ne = fe_model_nelements(m);
    face *F = fx_malloc(ctx, 4 * ne, sizeof *F);
    if (!F) return fx_ctx_code(ctx);
    for (size_t e = 0; e < ne; e++) {
        fe_element_view ev;
        fe_model_element(m, e, &ev);
        for (int f = 0; f < 4; f++) {
            face *x = &F[4 * e + (size_t)f];
            for (int k = 0; k < 3; k++) x->c[k] = ev.nodes[fn[f][k]];
            for (int i = 0; i < 2; i++)     /* sort three */
                for (int k = 0; k < 2 - i; k++)
                    if (x->c[k] > x->c[k + 1]) {
                        const long t = x->c[k];
                        x->c[k] = x->c[k + 1];
                        x->c[k + 1] = t;
                    }
            x->elem = e;
            x->f = f;
        }
    }
    qsort(F, 4 * ne, sizeof *F, face_cmp);
    memset(flag, 0, fe_model_nnodes(m));
    for (size_t i = 0; i < 4 * ne;) {
        size_t j = i + 1;
        while (j < 4 * ne && !face_cmp(&F[i], &F[j])) j++;
        if (j == i + 1) {
            fe_element_view ev;
            fe_model_element(m, F[i].elem, &ev);
            for (int k = 0; k < 6; k++) {
                const long idx = fe_model_node_index(m, ev.nodes[fn[F[i].f][k]]);
                if (idx >= 0 && !flag[idx]) flag[idx] = k < 3 ? 1 : 2;
            }
        }
        i = j;
    }
    free(F);
    return FX_OK;
}

/* The bore of joint f->joint: the user's node set or cylinder, else the
 * rule (docs/urdf.md): the surface nodes within window x D of the origin
 * along the axis whose distance from it is within slack of r0, the
 * nearest such surface corner node's distance (the bore's radius). */
static fx_code find_bore(const fe_model *m, const double *x, const unsigned char *surf,
                         double diag, const dyn_urdf_link_opts *o, const char *lname,
                         dyn_urdf_link_iface *f, long *ids, size_t *nids, fx_ctx *ctx)
{
    const size_t nn = fe_model_nnodes(m);
    const dyn_urdf_bore *user = NULL;
    for (size_t b = 0; b < o->nbore; b++)
        if (!strcmp(o->bore[b].joint, f->joint)) user = &o->bore[b];
    *nids = 0;
    if (user && user->nset) {
        size_t n;
        const long *set = fe_model_nset(m, user->nset, &n);
        if (!set || !n)
            return FX_FAIL(ctx, FX_EINVAL, "link '%s', joint '%s': the mesh has no node set "
                           "'%s' (or it is empty)", lname, f->joint, user->nset);
        memcpy(ids, set, n * sizeof *ids);
        *nids = n;
        f->rule = DYN_BORE_SET;
        return FX_OK;
    }
    if (f->fixed && !user) {   /* a pad: the surface nodes near the fixed joint */
        double d0 = INFINITY, d;
        for (size_t i = 0; i < nn; i++)
            if (surf[i] == 1 && (d = dist3(x + 3 * i, f->xyz)) < d0) d0 = d;
        f->rule = DYN_BORE_PAD;
        f->r0 = d0;
        f->radius = d0 + 0.5 * o->window * diag;
        f->half_length = 0.0;
        for (size_t i = 0; i < nn; i++)
            if (surf[i] && dist3(x + 3 * i, f->xyz) <= f->radius)
                ids[(*nids)++] = fe_model_node_id(m, i);
        if (*nids < 3)
            return FX_FAIL(ctx, FX_EINVAL, "link '%s', fixed joint '%s': %zu surface nodes "
                           "within %g of the joint origin: a rigid attachment needs at least "
                           "3 (give --bore %s=NSET)", lname, f->joint, *nids, f->radius,
                           f->joint);
        return FX_OK;
    }
    double half = o->window * diag, rmin = 0.0, rmax;
    if (user) {
        half = user->half_length;
        rmax = user->radius;
        f->rule = DYN_BORE_CYLINDER;
    } else {
        double r0 = INFINITY;
        for (size_t i = 0; i < nn; i++) {
            double r, s;
            axis_coords(x + 3 * i, f->xyz, f->axis, &r, &s);
            if (surf[i] == 1 && fabs(s) <= half && r < r0) r0 = r;
        }
        if (!isfinite(r0))
            return FX_FAIL(ctx, FX_EINVAL, "link '%s', joint '%s': no surface node of the mesh "
                           "is within %g of the joint origin (%g, %g, %g) along its axis: is "
                           "the mesh the link's, in its frame? (give --bore %s=RADIUS:"
                           "HALF_LENGTH)", lname, f->joint, half, f->xyz[0], f->xyz[1],
                           f->xyz[2], f->joint);
        if (r0 < 0.01 * diag)
            return FX_FAIL(ctx, FX_EINVAL, "link '%s', joint '%s': a surface node is %.3g from "
                           "the joint axis (%.2g%% of the link's size): no bore around it; give "
                           "--bore %s=RADIUS:HALF_LENGTH or a node set", lname, f->joint, r0,
                           100 * r0 / diag, f->joint);
        rmin = (1.0 - o->slack) * r0;
        rmax = (1.0 + o->slack) * r0;
        f->rule = DYN_BORE_RULE;
        f->r0 = r0;
    }
    f->radius = rmax;
    f->half_length = half;
    for (size_t i = 0; i < nn; i++) {
        double r, s;
        axis_coords(x + 3 * i, f->xyz, f->axis, &r, &s);
        if ((user || surf[i]) && fabs(s) <= half && r >= rmin && r <= rmax)
            ids[(*nids)++] = fe_model_node_id(m, i);
    }
    if (*nids < 3)
        return FX_FAIL(ctx, FX_EINVAL, "link '%s', joint '%s': %zu node%s within %g of the "
                       "axis and %g of the origin: a bore needs at least 3", lname, f->joint,
                       *nids, *nids == 1 ? "" : "s", rmax, half);
    return FX_OK;
}

/* A node list of an *NSET, ten a line. */
static void nset(FILE *fp, const char *name, size_t k, const long *ids, size_t n)
{
    fprintf(fp, "*NSET, NSET=%s%.0zu\n", name, k);
    for (size_t i = 0; i < n; i++) fprintf(fp, "%ld%s", ids[i], i + 1 == n || i % 10 == 9 ? "\n" : ", ");
}

/* The deck: nodes (link frame), C3D10 elements in ELSET LINK, the bores
 * BOREk and joint nodes JOINTk tied by *RIGID BODY (RBE2) or *DISTRIBUTING
 * COUPLING (RBE3), the set JOINTS of them all; each rigid attachment's node
 * ATTACHk (in set ATTACH) with its *MASS and *ROTARY INERTIA, tied by
 * *RIGID BODY to its pad PADk; the material and the solid section. */
static fx_code write_deck(const char *path, const fe_model *m, const double *x,
                          const dyn_urdf_link_fe *f, long *const *bores, const size_t *nbore,
                          const char *lname, const char *source, dyn_urdf_tie tie,
                          fx_ctx *ctx)
{
    fx_ofile *of = NULL;
    if (fx_ofile_open(&of, path, ctx)) return fx_ctx_code(ctx);
    FILE *fp = fx_ofile_stream(of);
    fprintf(fp, "** link '%s' of %s, in the link frame (flexcms: docs/urdf.md)\n", lname,
            source);
    fprintf(fp, "** density scaled by %.17g to the URDF mass %.17g\n", f->factor, f->urdf_mass);
    for (size_t k = 0; k < f->niface; k++) {
        const dyn_urdf_link_iface *q = &f->iface[k];
        if (q->fixed)
            fprintf(fp, "** ATTACH%zu: link '%s' on fixed joint '%s' at %.17g %.17g %.17g, "
                    "%.17g kg, PAD%zu %zu nodes\n", k + 1, q->child, q->joint, q->xyz[0],
                    q->xyz[1], q->xyz[2], q->mass, k + 1, nbore[k]);
        else
            fprintf(fp, "** JOINT%zu: joint '%s' at %.17g %.17g %.17g, axis %.17g %.17g %.17g, "
                    "BORE%zu %zu nodes\n", k + 1, q->joint, q->xyz[0], q->xyz[1], q->xyz[2],
                    q->axis[0], q->axis[1], q->axis[2], k + 1, nbore[k]);
    }
    fputs("*NODE\n", fp);
    const size_t nn = fe_model_nnodes(m);
    for (size_t i = 0; i < nn; i++)
        fprintf(fp, "%ld, %.17g, %.17g, %.17g\n", fe_model_node_id(m, i), x[3 * i],
                x[3 * i + 1], x[3 * i + 2]);
    for (size_t k = 0; k < f->niface; k++)
        fprintf(fp, "%ld, %.17g, %.17g, %.17g\n", f->iface[k].node, f->iface[k].at[0],
                f->iface[k].at[1], f->iface[k].at[2]);
    fputs("*ELEMENT, TYPE=C3D10, ELSET=LINK\n", fp);
    long eid = 0;
    for (size_t e = 0; e < fe_model_nelements(m); e++) {
        fe_element_view ev;
        fe_model_element(m, e, &ev);
        fprintf(fp, "%ld", ev.id);
        for (int a = 0; a < ev.nnodes; a++) fprintf(fp, ", %ld", ev.nodes[a]);
        fputc('\n', fp);
        if (ev.id > eid) eid = ev.id;
    }
    long *joints = fx_malloc(ctx, f->niface + 1, sizeof *joints);
    size_t nj = 0, na = 0;
    if (!joints) {
        fx_ofile_abort(&of);
        return fx_ctx_code(ctx);
    }
    for (size_t k = 0; k < f->niface; k++) {
        const dyn_urdf_link_iface *q = &f->iface[k];
        if (!q->fixed) {
            joints[nj++] = q->node;
            nset(fp, "BORE", k + 1, bores[k], nbore[k]);
            nset(fp, "JOINT", k + 1, &q->node, 1);
            if (tie == DYN_TIE_RBE3)    /* the bore's nodes weighted alike */
                fprintf(fp, "*DISTRIBUTING COUPLING, REF NODE=%ld\nBORE%zu, 1\n", q->node, k + 1);
            else
                fprintf(fp, "*RIGID BODY, NSET=BORE%zu, REF NODE=%ld\n", k + 1, q->node);
            continue;
        }
        /* the attachment: rigid, its mass at its centre */
        nset(fp, "PAD", k + 1, bores[k], nbore[k]);
        nset(fp, "ATTACH", k + 1, &q->node, 1);
        fprintf(fp, "*RIGID BODY, NSET=PAD%zu, REF NODE=%ld\n", k + 1, q->node);
        if (q->mass > 0.0) {
            const double *t = q->inertia;   /* Ixx Iyy Izz Ixy Iyz Izx -> J11 J22 J33 J12 J13 J23 */
            fprintf(fp, "*ELEMENT, TYPE=MASS, ELSET=AMASS%zu\n%ld, %ld\n*MASS, ELSET=AMASS%zu\n"
                    "%.17g\n*ELEMENT, TYPE=ROTARYI, ELSET=AROT%zu\n%ld, %ld\n*ROTARY INERTIA, "
                    "ELSET=AROT%zu\n%.17g, %.17g, %.17g, %.17g, %.17g, %.17g\n", k + 1, eid + 1,
                    q->node, k + 1, q->mass, k + 1, eid + 2, q->node, k + 1, t[0], t[1], t[2],
                    t[3], t[5], t[4]);
            eid += 2;
        }
    }
    nset(fp, "JOINTS", 0, joints, nj);   /* the interface: every joint node */
    for (size_t k = 0; k < f->niface; k++)
        if (f->iface[k].fixed) joints[na++] = f->iface[k].node;
    if (na) nset(fp, "ATTACH", 0, joints, na);   /* recovery: the attachments */
    free(joints);
    fprintf(fp, "*MATERIAL, NAME=LINK\n*ELASTIC\n%.17g, %.17g\n*DENSITY\n%.17g\n"
            "*SOLID SECTION, ELSET=LINK, MATERIAL=LINK\n", f->E, f->nu, f->rho);
    if (ferror(fp)) {
        fx_ofile_abort(&of);
        return FX_FAIL_IN(ctx, FX_EIO, path, 0, "write failed");
    }
    return fx_ofile_commit(&of, ctx);
}

fx_code dyn_urdf_link_deck(const dyn_urdf *u, size_t link, const char *mesh,
                           const dyn_urdf_link_opts *o, const char *deck,
                           dyn_urdf_link_fe *out, fx_ctx *ctx)
{
    memset(out, 0, sizeof *out);
    const dyn_urdf_link *l = dyn_urdf_link_at(u, link);
    const size_t njall = dyn_urdf_njoints(u);
    size_t *jn = fx_malloc(ctx, njall + 1, sizeof *jn), nj = 0, nfix = 0, nall = 0;
    fe_model *src = NULL, *fm = NULL;
    double *x = NULL;
    unsigned char *surf = NULL;
    long **bores = NULL;
    size_t *nbore = NULL;
    fx_code rc;
    if (!jn) return fx_ctx_code(ctx);
    if ((rc = link_joints(u, link, jn, &nj, &nfix, ctx))) goto done;
    nall = nj + nfix;
    const double *sc = l->mesh_scale;
    if (l->mesh && !(sc[0] == sc[1] && sc[1] == sc[2]))
        rc = FX_FAIL_IN(ctx, FX_EINVAL, dyn__urdf_path(u), l->mesh_line, "<mesh>: link '%s': "
                        "scale %g %g %g: a flexible link's mesh needs one scale for all axes",
                        l->name, sc[0], sc[1], sc[2]);
    const fe_read_opts ro = {.dim = 3, .mesh_only = 1};
    if (rc || (rc = fe_model_read(mesh, &ro, &src, ctx))) goto done;
    /* the mesh in the link frame: x_link = mesh_frame (scale x_mesh) */
    const size_t nn = fe_model_nnodes(src), ne = fe_model_nelements(src);
    const double scale = l->mesh ? sc[0] : 1.0;
    if (!ne) {
        rc = FX_FAIL_IN(ctx, FX_EINVAL, mesh, 0, "the mesh has no elements");
        goto done;
    }
    if (!(x = fx_malloc(ctx, 3 * nn, sizeof *x)) || (rc = fe_model_create(&fm, 3, ctx))) {
        rc = fx_ctx_code(ctx);
        goto done;
    }
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    long maxid = 0;
    for (size_t i = 0; i < nn; i++) {
        const double *p = fe_model_node_xyz(src, i), y[3] = {scale * p[0], scale * p[1],
                                                             scale * p[2]};
        dyn_urdf_frame_point(&l->mesh_frame, y, x + 3 * i);
        for (int c = 0; c < 3; c++) {
            lo[c] = fmin(lo[c], x[3 * i + c]);
            hi[c] = fmax(hi[c], x[3 * i + c]);
        }
        const long id = fe_model_node_id(src, i);
        if (id > maxid) maxid = id;
        if ((rc = fe_model_add_node(fm, id, x[3 * i], x[3 * i + 1], x[3 * i + 2], ctx)))
            goto done;
    }
    const double diag = sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) *
                             (hi[1] - lo[1]) + (hi[2] - lo[2]) * (hi[2] - lo[2]));
    fe_material mat = {.name = "LINK", .E = o->E, .nu = o->nu, .rho = o->rho};
    fe_section sec = {.name = "LINK", .kind = FE_SEC_SOLID};
    if ((rc = fe_model_add_material(fm, &mat, &sec.material, ctx))) goto done;
    int isec;
    if ((rc = fe_model_add_section(fm, &sec, &isec, ctx))) goto done;
    for (size_t e = 0; e < ne; e++) {
        fe_element_view ev;
        fe_model_element(src, e, &ev);
        if (ev.type != FE_TET10) {
            rc = FX_FAIL_IN(ctx, FX_EINVAL, mesh, 0, "element %ld is a %s: a flexible link's "
                            "mesh is quadratic tetrahedra (C3D10; gmsh Mesh.ElementOrder = 2, "
                            "-3)", ev.id, fe_elem_type_name(ev.type));
            goto done;
        }
        if ((rc = fe_model_add_element(fm, ev.id, ev.type, ev.nodes, isec, ctx))) goto done;
    }
    /* the density that makes the FE mass the URDF mass */
    double m0 = 0.0;
    if ((rc = mesh_props(fm, &m0, out->com, out->inertia, ctx))) goto done;
    if (!(m0 > 0.0)) {
        rc = FX_FAIL_IN(ctx, FX_EINVAL, mesh, 0, "the mesh's mass is %g: inside-out elements?",
                        m0);
        goto done;
    }
    out->E = o->E;
    out->nu = o->nu;
    out->rho_nominal = o->rho;
    out->factor = l->mass / m0;
    out->rho = o->rho * out->factor;
    out->volume = m0 / o->rho;
    out->urdf_mass = l->mass;
    out->tie = o->tie;
    out->mass = m0 * out->factor;
    for (int k = 0; k < 6; k++) out->inertia[k] *= out->factor;
    out->nnodes = nn;
    out->nelem = ne;
    if (fabs(out->factor - 1.0) > o->warn_factor)
        fx_warn(ctx, "link '%s': the density is scaled by %.3g (%g -> %.4g) so that the FE "
                "mass is the URDF's %.6g kg: more than %.0f%% off; is the URDF's mass that of "
                "another material, or of a solid where the casting is hollow?", l->name,
                out->factor, o->rho, out->rho, l->mass, 100 * o->warn_factor);
    /* the joints' bores and centre nodes */
    if (!(surf = fx_malloc(ctx, nn, 1)) || (rc = surface_nodes(fm, surf, ctx))) {
        rc = fx_ctx_code(ctx);
        goto done;
    }
    out->niface = nall;
    out->nfixed = nfix;
    if (!(out->iface = fx_calloc(ctx, nall, sizeof *out->iface)) ||
        !(bores = fx_calloc(ctx, nall, sizeof *bores)) ||
        !(nbore = fx_calloc(ctx, nall, sizeof *nbore))) {
        rc = fx_ctx_code(ctx);
        goto done;
    }
    for (size_t k = 0; k < nall; k++) {
        dyn_urdf_link_iface *f = &out->iface[k];
        const dyn_urdf_joint *j = dyn_urdf_joint_at(u, jn[k]);
        f->joint = j->name;
        f->joint_index = jn[k];
        f->node = maxid + 1 + (long)k;
        joint_in_link(u, link, jn[k], f->xyz, f->axis);
        if ((f->fixed = k >= nj)) {   /* a rigid attachment: the child's links */
            dyn_rigid r;
            dyn__urdf_fixed_mass(u, j->child, &r);
            f->child = dyn_urdf_link_at(u, j->child)->name;
            f->mass = r.mass;
            memcpy(f->at, r.mass > 0.0 ? r.com : f->xyz, sizeof f->at);
            memcpy(f->inertia, r.inertia3, sizeof f->inertia);
        } else {
            memcpy(f->at, f->xyz, sizeof f->at);
        }
        if (!(bores[k] = fx_malloc(ctx, nn, sizeof **bores))) {
            rc = fx_ctx_code(ctx);
            goto done;
        }
        if ((rc = find_bore(src, x, surf, diag, o, l->name, f, bores[k], &nbore[k], ctx)))
            goto done;
        f->nnodes = nbore[k];
        for (size_t a = 0; a < k; a++)
            for (size_t i = 0; i < nbore[k]; i++)
                for (size_t b = 0; b < nbore[a]; b++)
                    if (bores[k][i] == bores[a][b]) {
                        rc = FX_FAIL(ctx, FX_EINVAL, "link '%s': node %ld is tied to the "
                                     "nodes of joints '%s' and '%s' (give --bore with a "
                                     "smaller radius or half length)", l->name, bores[k][i],
                                     f->joint, out->iface[a].joint);
                        goto done;
                    }
    }
    rc = write_deck(deck, src, x, out, bores, nbore, l->name, dyn__urdf_path(u), o->tie, ctx);
done:
    for (size_t k = 0; bores && k < nall; k++) free(bores[k]);
    free(bores);
    free(nbore);
    free(jn);
    free(x);
    free(surf);
    fe_model_destroy(&src);
    fe_model_destroy(&fm);
    if (rc) dyn_urdf_link_fe_free(out);
    return rc;
}
