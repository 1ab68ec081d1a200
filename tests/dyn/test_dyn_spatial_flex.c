/* Spatial flexible bodies (src/dyn/dyn_flex3.c) against independent
 * references:
 * - the mass matrix against the kinetic energy of the full finite-element
 *   mesh (a hex8 solid bar: its consistent mass interpolates the velocity
 *   field exactly, so T = 1/2 V' M V with the nodal velocities
 *   R' + A (w x (X + u) + u') of the expanded reduced body is the exact
 *   kinetic energy), at a random state; the momenta likewise;
 * - the quadratic-velocity vector against the Lagrange equations of that
 *   kinetic energy, d/dt dT/dv - dT/dq by central differences of M(q);
 * - a very stiff flexible body against the rigid body with the same mass,
 *   centre of mass and inertia tensor (a spherical pendulum);
 * - a beam link spinning about a tilted fixed axis at constant speed under
 *   gravity against the planar core with the same link and motion;
 * - a free-floating bar, no gravity, undamped: linear and angular momentum
 *   of the mesh and energy over many elastic periods;
 * - a solid cantilever clamped by an RBE2 joint node, held in a turned pose
 *   under gravity: the tip sag against the full FE static solution
 *   (K u = M g of the whole mesh, one Cholesky solve). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "beam_link.h"
#include "flexcms/dense.h"
#include "flexcms/dyn.h"
#include "flexcms/fe.h"
#include "flexcms/reduce.h"
#include "flexcms/sparse.h"
#include "dyn_test_util.h"
#include "fx_test.h"
#include "src/dyn/dyn_impl.h"

static fx_ctx *ctx;

/* ---- a hex8 solid bar along x: [0, L] x [-b/2, b/2] x [-c/2, c/2] ---- */
typedef struct bar {
    fe_model *fm;
    fe_system *sys;
    red_cb *cb;
    const red_body *rb;      /* owned by cb until handed over                 */
    size_t nd, n;            /* equations of the mesh, reduced coordinates     */
    double *U;               /* nd x n: T                                      */
    double *Md;              /* nd x nd dense mass                             */
    int nx, ny, nz;
} bar;

static long bar_id(const bar *b, int i, int j, int k)
{
    return 1 + i + (b->nx + 1) * (j + (b->ny + 1) * k);
}

/* Builds the mesh; rbe2 = 1 (2) adds a joint node "JA" tied to the x = 0
 * face by an RBE2 (RBE3).  The interface is iface (a selection), nmodes
 * modes. */
static int bar_build_rec(bar *b, double L, double wb, double wc, int nx, int ny, int nz,
                         double E, double rho, int rbe2, const char *iface, size_t nmodes,
                         const char *rec);

static int bar_build(bar *b, double L, double wb, double wc, int nx, int ny, int nz, double E,
                     double rho, int rbe2, const char *iface, size_t nmodes)
{
    return bar_build_rec(b, L, wb, wc, nx, ny, nz, E, rho, rbe2, iface, nmodes, NULL);
}

/* The same with recovery rows of the selection rec (NULL: none). */
static int bar_build_rec(bar *b, double L, double wb, double wc, int nx, int ny, int nz,
                         double E, double rho, int rbe2, const char *iface, size_t nmodes,
                         const char *rec)
{
    memset(b, 0, sizeof *b);
    b->nx = nx;
    b->ny = ny;
    b->nz = nz;
    fx_idx *beq = NULL;
    size_t nb = 0;
    double *I = NULL;
    if (fe_model_create(&b->fm, 3, ctx)) return 0;
    for (int k = 0; k <= nz; k++)
        for (int j = 0; j <= ny; j++)
            for (int i = 0; i <= nx; i++)
                if (fe_model_add_node(b->fm, bar_id(b, i, j, k), L * i / nx,
                                      wb * ((double)j / ny - 0.5), wc * ((double)k / nz - 0.5),
                                      ctx))
                    return 0;
    fe_material mat = {"steel", E, 0.3, rho};
    int im, is;
    if (fe_model_add_material(b->fm, &mat, &im, ctx)) return 0;
    fe_section sec = {0};
    sec.name = "solid";
    sec.kind = FE_SEC_SOLID;
    sec.material = im;
    if (fe_model_add_section(b->fm, &sec, &is, ctx)) return 0;
    long eid = 1;
    for (int k = 0; k < nz; k++)
        for (int j = 0; j < ny; j++)
            for (int i = 0; i < nx; i++) {
                const long nodes[8] = {bar_id(b, i, j, k),         bar_id(b, i + 1, j, k),
                                       bar_id(b, i + 1, j + 1, k), bar_id(b, i, j + 1, k),
                                       bar_id(b, i, j, k + 1),     bar_id(b, i + 1, j, k + 1),
                                       bar_id(b, i + 1, j + 1, k + 1),
                                       bar_id(b, i, j + 1, k + 1)};
                if (fe_model_add_element(b->fm, eid++, FE_HEX8I, nodes, is, ctx)) return 0;
            }
    if (rbe2) {
        long face[64];
        size_t nfc = 0;
        for (int k = 0; k <= nz; k++)
            for (int j = 0; j <= ny; j++) face[nfc++] = bar_id(b, 0, j, k);
        long ja;
        if (fe_model_add_nset(b->fm, "FACE0", face, nfc, ctx) ||
            red_add_joint_node(b->fm, "JA", "FACE0", rbe2 == 2, &ja, ctx))
            return 0;
    }
    fe_assemble_opts ao = {FE_MASS_CONSISTENT, 0, NULL};
    if (fe_assemble(b->fm, &ao, &b->sys, ctx)) return 0;
    const char *specs[1] = {iface};
    if (red_select_dofs(b->sys, specs, 1, "interface", &beq, &nb, ctx)) return 0;
    red_opts ro = {0};
    ro.nmodes = nmodes;
    ro.source = "tests/dyn/test_dyn_spatial_flex.c";
    fx_idx *ridx = NULL;
    size_t nrec = 0;
    if (rec) {
        const char *rs[1] = {rec};
        if (red_select_all_dofs(b->sys, rs, 1, "recovery", &ridx, &nrec, ctx)) {
            free(beq);
            return 0;
        }
        ro.rec = ridx;
        ro.nrec = nrec;
    }
    int ok = red_cb_create(&b->cb, b->sys, beq, nb, &ro, ctx) == FX_OK;
    free(beq);
    free(ridx);
    if (!ok) return 0;
    b->rb = red_cb_body(b->cb);
    b->nd = fe_system_ndof(b->sys);
    b->n = b->rb->n;
    I = calloc(b->n * b->n, sizeof *I);
    b->U = calloc(b->nd * b->n, sizeof *b->U);
    if (!I || !b->U) return 0;
    for (size_t i = 0; i < b->n; i++) I[i + b->n * i] = 1.0;
    ok = red_cb_expand(b->cb, I, b->n, b->n, b->U, b->nd, ctx) == FX_OK &&
         fx_sparse_to_dense(fe_system_M(b->sys), &b->Md, ctx) == FX_OK;
    free(I);
    return ok;
}

static void bar_free(bar *b)
{
    free(b->U);
    free(b->Md);
    red_cb_destroy(&b->cb, ctx);
    fe_system_destroy(&b->sys, ctx);
    fe_model_destroy(&b->fm);
}

/* A copy of the reduced body (the model takes ownership of its bodies). */
static red_body *bar_body(bar *b)
{
    (void)b;
    return red_cb_take_body(b->cb);
}

/* The 0.4 x 0.02 x 0.03 m bar of nx x 2 x 2 elements (density 7850) with
 * the interface A, B (x = 0, x = L on the centre line) and C (a side node
 * at x = 0) and nmodes modes, and a pinned frame on A, B, C in fo; 0 (a
 * failed check, b freed) on failure. */
static int bar_abc(bar *b, int nx, double E, size_t nmodes, dyn_flex_opts *fo)
{
    b->nx = nx;
    b->ny = b->nz = 2;
    const long A = bar_id(b, 0, 1, 1), B = bar_id(b, nx, 1, 1), C = bar_id(b, 0, 2, 1);
    char iface[128];
    snprintf(iface, sizeof iface, "%ld,%ld,%ld", A, B, C);
    if (!bar_build(b, 0.4, 0.02, 0.03, nx, 2, 2, E, 7850, 0, iface, nmodes)) {
        dyn_test_step_failed(ctx);
        bar_free(b);
        return 0;
    }
    memset(fo, 0, sizeof *fo);
    fo->ref = DYN_REF_PINNED;
    fo->node_a = A;
    fo->node_b = B;
    fo->node_c = C;
    return 1;
}

/* Brute force over the mesh at the body state (qb: R, p, q_f; vb): the
 * kinetic energy, linear momentum and angular momentum about the origin.
 * Bf (n x nf) is the body's elastic basis.  Only translational DOFs (a
 * solid mesh without couplings). */
static void mesh_state(const bar *b, const double *Bf, size_t nf, const double *qb,
                       const double *vb, double *T, double P[3], double H[3])
{
    const size_t nd = b->nd, n = b->n;
    double *xr = calloc(2 * n, sizeof *xr), *u = calloc(2 * nd, sizeof *u);
    double *V = calloc(nd, sizeof *V), *r = calloc(nd, sizeof *r), *MV = calloc(nd, sizeof *MV);
    for (size_t j = 0; j < nf; j++)
        for (size_t i = 0; i < n; i++) {
            xr[i] += Bf[i + n * j] * qb[7 + j];
            xr[n + i] += Bf[i + n * j] * vb[7 + j];
        }
    fx_dense_gemm(0, 0, nd, 1, n, 1.0, b->U, nd, xr, n, 0.0, u, nd);
    fx_dense_gemm(0, 0, nd, 1, n, 1.0, b->U, nd, xr + n, n, 0.0, u + nd, nd);
    double A[9], L[12], w[3] = {0, 0, 0};
    dyn__ep_rot(qb + 3, A);
    dyn__ep_L(qb + 3, L);
    for (int i = 0; i < 3; i++)
        for (int k = 0; k < 4; k++) w[i] += 2 * L[i + 3 * k] * vb[3 + k];
    for (size_t e = 0; e < nd; e++) {
        if (fe_system_dof_comp(b->sys, e) != FE_UX) continue;
        const long node = fe_system_dof_node(b->sys, e);
        const double *X = fe_system_dof_xyz(b->sys, e);
        fx_idx eq[3];
        double pos[3], ud[3];
        for (int c = 0; c < 3; c++) {
            eq[c] = fe_system_find_dof(b->sys, node, c + 1);
            pos[c] = X[c] + u[eq[c]];
            ud[c] = u[nd + eq[c]];
        }
        double wp[3] = {w[1] * pos[2] - w[2] * pos[1], w[2] * pos[0] - w[0] * pos[2],
                        w[0] * pos[1] - w[1] * pos[0]};
        for (int c = 0; c < 3; c++) {
            double vg = vb[c], rg = qb[c];
            for (int k = 0; k < 3; k++) {
                vg += A[c + 3 * k] * (wp[k] + ud[k]);
                rg += A[c + 3 * k] * pos[k];
            }
            V[eq[c]] = vg;
            r[eq[c]] = rg;
        }
    }
    fx_dense_gemm(0, 0, nd, 1, nd, 1.0, b->Md, nd, V, nd, 0.0, MV, nd);
    *T = 0.0;
    for (int a = 0; a < 3; a++) P[a] = H[a] = 0.0;
    for (size_t e = 0; e < nd; e++) {
        *T += 0.5 * V[e] * MV[e];
        const int c = fe_system_dof_comp(b->sys, e) - 1;
        P[c] += MV[e];
        /* H_a = (e_a x r)' M V: at a c-DOF, (e_a x r)_c = eps_cak... */
        const long node = fe_system_dof_node(b->sys, e);
        double rn[3];
        for (int k = 0; k < 3; k++) rn[k] = r[fe_system_find_dof(b->sys, node, k + 1)];
        for (int a = 0; a < 3; a++) {
            double ea[3] = {0, 0, 0}, x[3];
            ea[a] = 1.0;
            x[0] = ea[1] * rn[2] - ea[2] * rn[1];
            x[1] = ea[2] * rn[0] - ea[0] * rn[2];
            x[2] = ea[0] * rn[1] - ea[1] * rn[0];
            H[a] += x[c] * MV[e];
        }
    }
    free(xr);
    free(u);
    free(V);
    free(r);
    free(MV);
}

static double urand(unsigned *s)
{
    *s = *s * 1103515245u + 12345u;
    return ((*s >> 8) & 0xffff) / 65535.0 - 0.5;
}

/* A free bar body in a model (pinned frame at A, B, C on the x = 0 / x = L
 * centre line and a side node), with a random state. */
static void test_mass_and_qv(void)
{
    bar b;
    dyn_flex_opts fo;
    if (!bar_abc(&b, 6, 2.1e11, 6, &fo)) return;
    EXPECT(b.rb->have_field_mass);
    dyn_model *m = NULL;
    EXPECT_OK(ctx, dyn_model_create(&m, 3, ctx));
    size_t body;
    red_body *rb = bar_body(&b);
    dyn_pose pose = {{0, 0, 0}, 0, {0}};
    EXPECT_OK(ctx, dyn_add_flexible(m, "bar", &rb, &fo, &pose, &body, ctx));
    const size_t nf = dyn_body_nelastic(m, body), nq = 7 + nf;
    EXPECT_EQ_INT(nf, b.n - 6);
    const double *Bf = dyn_body_basis(m, body);
    unsigned seed = 7;
    double q[64], v[64];
    EXPECT(nq <= 64);
    for (int i = 0; i < 3; i++) {
        q[i] = urand(&seed);
        v[i] = urand(&seed);
    }
    double pn = 0.0;
    for (int i = 3; i < 7; i++) {
        q[i] = urand(&seed);
        pn += q[i] * q[i];
    }
    for (int i = 3; i < 7; i++) q[i] /= sqrt(pn);
    double w0[3] = {3 * urand(&seed), 3 * urand(&seed), 3 * urand(&seed)}, G[12];
    dyn__ep_G(q + 3, G);
    for (int c = 0; c < 4; c++)
        v[3 + c] = 0.5 * (G[3 * c] * w0[0] + G[3 * c + 1] * w0[1] + G[3 * c + 2] * w0[2]);
    /* elastic state: displacements of ~1 mm, rates of ~0.1 m/s */
    for (size_t j = 0; j < nf; j++) {
        q[7 + j] = 2e-3 * urand(&seed);
        v[7 + j] = 0.2 * urand(&seed);
    }
    const double g0[3] = {0, 0, 0};
    dyn_set_gravity(m, g0);
    double *M = calloc(nq * nq, sizeof *M), *Q = calloc(nq, sizeof *Q);
    double *ws = calloc(dyn__eq_ws(m), sizeof *ws);
    const dyn__aux none = {NULL, NULL};   /* a free body: no joints, no springs */
    dyn__assemble(m, &none, nq, q, v, 0.0, M, nq, Q, NULL, NULL, ws);
    double Tm = 0.0;
    for (size_t i = 0; i < nq; i++)
        for (size_t j = 0; j < nq; j++) Tm += 0.5 * v[i] * M[i + nq * j] * v[j];
    double Tb, Pb[3], Hb[3], P[3], H[3];
    mesh_state(&b, Bf, nf, q, v, &Tb, Pb, Hb);
    dyn__flex3_momentum(&m->bodies[body], q, v, ws, P, H);
    EXPECT_NEAR(Tm, Tb, 1e-10, 0.0);
    double dP = 0.0, dH = 0.0, nP = 0.0, nH = 0.0;
    for (int a = 0; a < 3; a++) {
        dP = fmax(dP, fabs(P[a] - Pb[a]));
        dH = fmax(dH, fabs(H[a] - Hb[a]));
        nP = fmax(nP, fabs(Pb[a]));
        nH = fmax(nH, fabs(Hb[a]));
    }
    EXPECT_NEAR(dP / nP, 0.0, 0.0, 1e-10);
    EXPECT_NEAR(dH / nH, 0.0, 0.0, 1e-10);
    fprintf(stderr, "mass matrix: 1/2 v'Mv %.12g vs mesh %.12g (rel %.2g); momenta rel %.2g %.2g\n",
            Tm, Tb, fabs(Tm - Tb) / Tb, dP / nP, dH / nH);
    /* also along unit directions: M_ij from the mesh by polarisation */
    double worst = 0.0, Mmax = 0.0;
    for (size_t i = 0; i < nq; i++)
        for (size_t j = 0; j < nq; j++) Mmax = fmax(Mmax, fabs(M[i + nq * j]));
    for (size_t i = 0; i < nq; i++)
        for (size_t j = i; j < nq; j++) {
            double vv[64] = {0}, Tij, Ti, Tj, Pd[3], Hd[3];
            vv[i] = 1.0;
            vv[j] += 1.0;
            mesh_state(&b, Bf, nf, q, vv, &Tij, Pd, Hd);
            memset(vv, 0, sizeof vv);
            vv[i] = 1.0;
            mesh_state(&b, Bf, nf, q, vv, &Ti, Pd, Hd);
            memset(vv, 0, sizeof vv);
            vv[j] = 1.0;
            mesh_state(&b, Bf, nf, q, vv, &Tj, Pd, Hd);
            const double Mij = i == j ? 2 * Ti : Tij - Ti - Tj;
            worst = fmax(worst, fabs(Mij - M[i + nq * j]));
        }
    EXPECT_NEAR(worst / Mmax, 0.0, 0.0, 1e-10);
    fprintf(stderr, "mass matrix entries vs mesh: max error %.2g of max entry %.3g\n", worst, Mmax);

    /* Quadratic velocity: the Lagrange equations of T(q, v) give
     * Q_v = dT/dq - (dM/dq . v) v; compared in R, f and in the body
     * moments L (Q_p) (the component along p is the normalisation row's). */
    double *Mp = calloc(nq * nq, sizeof *Mp), *Mm = calloc(nq * nq, sizeof *Mm);
    double *Ql = calloc(nq, sizeof *Ql), *Qd = calloc(nq, sizeof *Qd);
    double qp[64], Qdummy[64];
    for (size_t k = 0; k < nq; k++) {
        const double hk = 1e-6 * (k < 7 ? 1.0 : 1e-3);
        memcpy(qp, q, nq * sizeof *q);
        qp[k] = q[k] + hk;
        dyn__assemble(m, &none, nq, qp, v, 0.0, Mp, nq, Qdummy, NULL, NULL, ws);
        qp[k] = q[k] - hk;
        dyn__assemble(m, &none, nq, qp, v, 0.0, Mm, nq, Qdummy, NULL, NULL, ws);
        double dT = 0.0;
        for (size_t i = 0; i < nq; i++) {
            double Mv = 0.0;
            for (size_t j = 0; j < nq; j++) {
                const double dM = (Mp[i + nq * j] - Mm[i + nq * j]) / (2 * hk);
                dT += 0.5 * v[i] * dM * v[j];
                Mv += dM * v[j];
            }
            Ql[i] -= Mv * v[k];   /* (dM/dq_k v_k) v */
        }
        Ql[k] += dT;
    }
    /* dyn's Q without elastic forces: Q(q, v) - Q(q, 0) with v_f ... the
     * elastic and damping forces do not depend on v except D v: none here */
    double v0[64];
    memcpy(v0, v, nq * sizeof *v);
    memset(v0, 0, nq * sizeof *v0);
    dyn__assemble(m, &none, nq, q, v0, 0.0, Mp, nq, Qd, NULL, NULL, ws);
    double Lm[12], diff[64], ref[64];
    dyn__ep_L(q + 3, Lm);
    size_t nr = 0;
    for (size_t i = 0; i < nq; i++) {
        if (i >= 3 && i < 7) continue;
        diff[nr] = (Q[i] - Qd[i]) - Ql[i];
        ref[nr++] = Ql[i];
    }
    for (int a = 0; a < 3; a++) {
        double d = 0.0, r = 0.0;
        for (int c = 0; c < 4; c++) {
            d += Lm[a + 3 * c] * ((Q[3 + c] - Qd[3 + c]) - Ql[3 + c]);
            r += Lm[a + 3 * c] * Ql[3 + c];
        }
        diff[nr] = d;
        ref[nr++] = r;
    }
    double dmax = 0.0, rmax = 0.0;
    for (size_t i = 0; i < nr; i++) {
        dmax = fmax(dmax, fabs(diff[i]));
        rmax = fmax(rmax, fabs(ref[i]));
    }
    EXPECT_NEAR(dmax / rmax, 0.0, 0.0, 1e-7);
    fprintf(stderr, "quadratic velocity vector vs Lagrange (central differences of M): "
            "max error %.2g of %.3g (rel %.2g)\n", dmax, rmax, dmax / rmax);
    /* the elastic tangents -dQ_f/dq_f, -dQ_f/dv_f against central differences */
    {
        double *Kt = calloc(nq * nq, sizeof *Kt), *Ct = calloc(nq * nq, sizeof *Ct);
        double *Qp = calloc(nq, sizeof *Qp), *Qm = calloc(nq, sizeof *Qm), vp[64];
        dyn__assemble(m, &none, nq, q, v, 0.0, Mp, nq, Qd, Kt, Ct, ws);
        double ek = 0.0, ec = 0.0, kmax = 0.0, cmax = 0.0;
        for (size_t k = 7; k < nq; k++) {
            const double hk = 1e-7;
            memcpy(qp, q, nq * sizeof *q);
            qp[k] += hk;
            dyn__assemble(m, &none, nq, qp, v, 0.0, Mp, nq, Qp, NULL, NULL, ws);
            qp[k] -= 2 * hk;
            dyn__assemble(m, &none, nq, qp, v, 0.0, Mp, nq, Qm, NULL, NULL, ws);
            for (size_t i = 7; i < nq; i++) {
                const double fd = -(Qp[i] - Qm[i]) / (2 * hk);
                ek = fmax(ek, fabs(fd - Kt[i + nq * k]));
                kmax = fmax(kmax, fabs(fd));
            }
            memcpy(vp, v, nq * sizeof *v);
            vp[k] += 1e-4;
            dyn__assemble(m, &none, nq, q, vp, 0.0, Mp, nq, Qp, NULL, NULL, ws);
            vp[k] -= 2e-4;
            dyn__assemble(m, &none, nq, q, vp, 0.0, Mp, nq, Qm, NULL, NULL, ws);
            for (size_t i = 7; i < nq; i++) {
                const double fd = -(Qp[i] - Qm[i]) / 2e-4;
                ec = fmax(ec, fabs(fd - Ct[i + nq * k]));
                cmax = fmax(cmax, fabs(fd));
            }
        }
        fprintf(stderr, "elastic tangents vs central differences: K %.2g of %.3g, C %.2g of %.3g\n",
                ek, kmax, ec, cmax);
        EXPECT_NEAR(ek / kmax, 0.0, 0.0, 1e-6);
        EXPECT_NEAR(ec / fmax(cmax, 1e-300), 0.0, 0.0, 1e-6);
        free(Kt);
        free(Ct);
        free(Qp);
        free(Qm);
    }
    free(Mp);
    free(Mm);
    free(Ql);
    free(Qd);
    free(M);
    free(Q);
    free(ws);
    dyn_model_destroy(&m);
    bar_free(&b);
}

/* The rigid body with the invariants of a reduced body. */
static void rigid_of(const red_body *rb, dyn_rigid *r)
{
    memset(r, 0, sizeof *r);
    r->mass = rb->mass;
    double c[3], cc = 0.0;
    for (int i = 0; i < 3; i++) {
        c[i] = rb->first_moment[i] / rb->mass;
        r->com[i] = c[i];
        cc += c[i] * c[i];
    }
    double Ic[9];
    for (int i = 0; i < 3; i++)
        for (int k = 0; k < 3; k++)
            Ic[i + 3 * k] = rb->inertia[i + 3 * k] - rb->mass * ((i == k) * cc - c[i] * c[k]);
    r->inertia3[0] = Ic[0];
    r->inertia3[1] = Ic[4];
    r->inertia3[2] = Ic[8];
    r->inertia3[3] = Ic[1];
    r->inertia3[4] = Ic[5];
    r->inertia3[5] = Ic[2];
}

/* Rigid limit: the bar 100 times stiffer than steel on a spherical joint
 * at A, gravity, spun about the vertical and rolled, against the rigid
 * body with the same mass, centre of mass and inertia tensor. */
static void test_rigid_limit(void)
{
    bar b;
    dyn_flex_opts fo;
    if (!bar_abc(&b, 4, 2.1e13, 4, &fo)) return;
    const long A = fo.node_a, B = fo.node_b;
    double xB[3] = {0.4, 0, 0};
    dyn_rigid rr;
    rigid_of(b.rb, &rr);
    const double g[3] = {0, 0, -9.81}, v0[3] = {0, 0, 0}, w0[3] = {1.0, 0.0, 3.0};
    double tipf[3], tipr[3], dmax = 0.0;
    dyn_model *mf = NULL, *mr = NULL;
    dyn_sim *sf = NULL, *sr = NULL;
    size_t bf, br, p0, p1, q0, q1;
    EXPECT_OK(ctx, dyn_model_create(&mf, 3, ctx));
    EXPECT_OK(ctx, dyn_model_create(&mr, 3, ctx));
    red_body *rb = bar_body(&b);
    dyn_pose pose = {{0, 0, 0}, 0, {0}};
    const double z[3] = {0, 0, 0};
    EXPECT_OK(ctx, dyn_add_flexible(mf, "bar", &rb, &fo, &pose, &bf, ctx));
    EXPECT_OK(ctx, dyn_add_point(mf, 0, "o", z, &p0, ctx));
    EXPECT_OK(ctx, dyn_add_node_point(mf, bf, "a", A, &p1, ctx));
    EXPECT_OK(ctx, dyn_add_node_point(mf, bf, "tip", B, &q1, ctx));
    EXPECT_OK(ctx, dyn_add_joint(mf, DYN_SPHERICAL, "s", p0, p1, NULL, NULL, ctx));
    EXPECT_OK(ctx, dyn_add_rigid(mr, "bar", &rr, &pose, &br, ctx));
    EXPECT_OK(ctx, dyn_add_point(mr, 0, "o", z, &p0, ctx));
    EXPECT_OK(ctx, dyn_add_point(mr, br, "a", z, &p1, ctx));
    EXPECT_OK(ctx, dyn_add_point(mr, br, "tip", xB, &q0, ctx));
    EXPECT_OK(ctx, dyn_add_joint(mr, DYN_SPHERICAL, "s", p0, p1, NULL, NULL, ctx));
    EXPECT_OK(ctx, dyn_body_initial_velocity(mf, bf, v0, w0, ctx));
    EXPECT_OK(ctx, dyn_body_initial_velocity(mr, br, v0, w0, ctx));
    dyn_set_gravity(mf, g);
    dyn_set_gravity(mr, g);
    dyn_opts o;
    dyn_opts_default(&o);
    o.h = 2.5e-4;
    EXPECT_OK(ctx, dyn_sim_create(&sf, mf, &o, ctx));
    EXPECT_OK(ctx, dyn_sim_create(&sr, mr, &o, ctx));
    if (!sf || !sr) goto done;
    double zmin = 0.0;
    for (long k = 0; k < lround(0.6 / o.h); k++) {
        if (dyn_sim_step(sf, 1e9, ctx) || dyn_sim_step(sr, 1e9, ctx)) {
            dyn_test_step_failed(ctx);
            break;
        }
        dyn_point_position(sf, q1, tipf);
        dyn_point_position(sr, q0, tipr);
        for (int i = 0; i < 3; i++) dmax = fmax(dmax, fabs(tipf[i] - tipr[i]));
        zmin = fmin(zmin, tipr[2]);
    }
    EXPECT(zmin < -0.1);   /* it swings down */
    EXPECT_NEAR(dmax / 0.4, 0.0, 0.0, 1e-6);
    fprintf(stderr, "rigid limit (E x 100, h = 2.5e-4, spherical pendulum, 0.6 s, tip falls to z = %.3f m): "
            "max tip difference %.2g m (%.2g of the length)\n", zmin, dmax, dmax / 0.4);
done:
    dyn_sim_destroy(&sf);
    dyn_sim_destroy(&sr);
    dyn_model_destroy(&mf);
    dyn_model_destroy(&mr);
    bar_free(&b);
}

/* Free-floating bar, no gravity, undamped (rho_inf = 1), spun about a
 * non-principal axis with an initial elastic deformation: the linear and
 * angular momentum of the mesh (brute force from the nodal velocities)
 * and the energy over many periods of the first elastic mode. */
static void free_float_run(double h, double t_end, int conserve, double *dPr, double *dHr, double *dEr,
                           double *f1, double *qmax)
{
    bar b;
    dyn_flex_opts fo;
    *dPr = *dHr = *dEr = INFINITY;
    if (!bar_abc(&b, 6, 2.1e9, 6, &fo)) return;
    fo.rediag = 1;
    dyn_model *m = NULL;
    dyn_sim *s = NULL;
    size_t body;
    EXPECT_OK(ctx, dyn_model_create(&m, 3, ctx));
    red_body *rb = bar_body(&b);
    dyn_pose pose = {{0.1, 0.2, 0.3}, 0, {0.9, 0.1, 0.3, -0.2}};
    EXPECT_OK(ctx, dyn_add_flexible(m, "bar", &rb, &fo, &pose, &body, ctx));
    const size_t nf = dyn_body_nelastic(m, body);
    *f1 = dyn_body_freq_hz(m, body, 0);
    double q0[64] = {0};
    q0[0] = 2e-3;   /* first elastic mode (mass-normalised), a few mm at the tip */
    q0[1] = -1e-3;
    EXPECT_OK(ctx, dyn_body_initial_elastic(m, body, q0, ctx));
    const double v0[3] = {0.1, -0.2, 0.05}, w0[3] = {0.5, 4.0, 1.0};
    EXPECT_OK(ctx, dyn_body_initial_velocity(m, body, v0, w0, ctx));
    dyn_opts o;
    dyn_opts_default(&o);
    o.h = h;
    o.rho_inf = 1.0;
    o.conserve = conserve;
    EXPECT_OK(ctx, dyn_sim_create(&s, m, &o, ctx));
    if (!s) goto done;
    const double *Bf = dyn_body_basis(m, body);
    const size_t off = dyn_body_offset(m, body);
    double T0, P0[3], H0[3], T, P[3], H[3];
    dyn_energy e0, e;
    mesh_state(&b, Bf, nf, dyn_sim_q(s) + off, dyn_sim_qd(s) + off, &T0, P0, H0);
    dyn_sim_energy(s, &e0);
    const double nP = sqrt(P0[0] * P0[0] + P0[1] * P0[1] + P0[2] * P0[2]);
    const double nH = sqrt(H0[0] * H0[0] + H0[1] * H0[1] + H0[2] * H0[2]);
    double dP = 0.0, dH = 0.0, dE = 0.0;
    *qmax = 0.0;
    const long nstep = lround(t_end / h);
    for (long k = 0; k < nstep; k++) {
        if (dyn_sim_step(s, 1e9, ctx)) {
            dyn_test_step_failed(ctx);
            break;
        }
        if (k % 50 != 49 && k != nstep - 1) continue;
        mesh_state(&b, Bf, nf, dyn_sim_q(s) + off, dyn_sim_qd(s) + off, &T, P, H);
        dyn_sim_energy(s, &e);
        for (int a = 0; a < 3; a++) {
            dP = fmax(dP, fabs(P[a] - P0[a]) / nP);
            dH = fmax(dH, fabs(H[a] - H0[a]) / nH);
        }
        dE = fmax(dE, fabs(e.total - e0.total) / e0.total);
        EXPECT_NEAR(e.kinetic, T, 1e-12, 0.0);   /* dyn's kinetic energy is the mesh's */
        *qmax = fmax(*qmax, fabs(dyn_sim_q(s)[off + 7]));
    }
    dyn_stats st;
    dyn_sim_stats(s, &st);
    fprintf(stderr, "  %zu steps, %zu Newton iterations, %zu factorizations, nq %zu\n", st.steps,
            st.newton_iters, st.factorizations, dyn_sim_nq(s));
    *dPr = dP;
    *dHr = dH;
    *dEr = dE;
done:
    dyn_sim_destroy(&s);
    dyn_model_destroy(&m);
    bar_free(&b);
}

static void test_free_floating(void)
{
    double dP, dH, dE, f1, qm;
    const double t_end = 1.0, h = 1e-4;
    /* plain generalized-alpha: O(h^2) drift */
    free_float_run(2 * h, 0.2, 0, &dP, &dH, &dE, &f1, &qm);
    fprintf(stderr, "free-floating bar, plain generalized-alpha (f1 = %.1f Hz, 0.2 s, h = %g, "
            "rho_inf = 1): momentum drift %.2g, angular momentum %.2g, energy %.2g\n", f1,
            2 * h, dP, dH, dE);
    EXPECT(dP < 1e-3 && dH < 1e-3 && dE < 1e-3);
    free_float_run(h, 0.2, 0, &dP, &dH, &dE, &f1, &qm);
    fprintf(stderr, "  h = %g: momentum drift %.2g, angular momentum %.2g, energy %.2g\n", h,
            dP, dH, dE);
    /* momentum projection */
    free_float_run(h, t_end, 1, &dP, &dH, &dE, &f1, &qm);
    fprintf(stderr, "free-floating bar, momentum projection (%.0f periods, h = %g): momentum "
            "drift %.2g, angular momentum %.2g, energy %.2g; max |q1| %.3g\n", f1 * t_end, h,
            dP, dH, dE, qm);
    EXPECT_NEAR(dP, 0.0, 0.0, 1e-9);
    EXPECT_NEAR(dH, 0.0, 0.0, 1e-9);
    EXPECT_NEAR(dE, 0.0, 0.0, 1e-5);
    /* momentum and energy projection */
    free_float_run(h, t_end, 2, &dP, &dH, &dE, &f1, &qm);
    fprintf(stderr, "free-floating bar, momentum and energy projection (%.0f periods, h = %g): "
            "momentum drift %.2g, angular momentum %.2g, energy %.2g\n", f1 * t_end, h, dP, dH,
            dE);
    EXPECT_NEAR(dP, 0.0, 0.0, 1e-9);
    EXPECT_NEAR(dH, 0.0, 0.0, 1e-9);
    EXPECT_NEAR(dE, 0.0, 0.0, 1e-6);
}

/* The link of beam_link.h as 3D beams along x (local y = global y): Iz the
 * in-plane I, Iy = 5 I (no degenerate pairs), interface all DOFs of both
 * ends, every fixed-interface mode below fmax_hz. */
static red_body *beam_link3(const link_props *p, double fmax_hz)
{
    fe_model *m = beam_link_mesh(p, 3, ctx);
    red_opts ro = {0};
    ro.fmax_hz = fmax_hz;
    red_body *body = m ? beam_ends_body(m, p->nel + 1, &ro, ctx) : NULL;
    fe_model_destroy(&m);
    return body;
}

/* The planar link lp and its spatial twin with the same in-plane modes;
 * 0 (a failed check) if either fails. */
static int link_pair(const link_props *lp, red_body **rb2, red_body **rb3)
{
    *rb2 = beam_link(lp, ctx);
    *rb3 = *rb2 ? beam_link3(lp, 1.001 * (*rb2)->freq_hz[lp->nmodes - 1]) : NULL;
    if (*rb3) return 1;
    red_body_destroy(rb2);
    dyn_test_step_failed(ctx);
    return 0;
}

/* The tilted plane of motion: body z along n = (1, 2, 2) / 3 (quat turns
 * e_z to n about e_z x n, Ap its rotation), the planar gravity (0, -9.81)
 * in it g3. */
static void tilted_plane(double quat[4], double Ap[9], double g3[3])
{
    const double th = acos(2.0 / 3.0) / 2, nrm = sqrt(8.0), g2[3] = {0, -9.81, 0};
    quat[0] = cos(th);
    quat[1] = sin(th) * -2 / nrm;
    quat[2] = sin(th) * 2 / nrm;
    quat[3] = 0.0;
    dyn_test_rot(quat, Ap);
    for (int i = 0; i < 3; i++) g3[i] = Ap[i] * g2[0] + Ap[i + 3] * g2[1] + Ap[i + 6] * g2[2];
}

/* A link clamped (frame at node 1) to a revolute joint at the ground,
 * turned at constant speed 6 rad/s about a tilted axis through 1 rad, under
 * gravity in the plane of motion, against the planar core with the same
 * link (its in-plane modes are those of the 3D reduction) and motion. */
static double spinning_run(double h)
{
    link_props lp = {0.5, 7.1e10, 40e-6, 9e-11, 2770, 10, 4};
    red_body *rb2, *rb3;
    if (!link_pair(&lp, &rb2, &rb3)) return INFINITY;
    const size_t nm3 = rb3->nm;
    const double Omega = 6.0, t_end = 1.0;
    double quat[4], Ap[9], g3[3];
    tilted_plane(quat, Ap, g3);
    const double g2[3] = {0, -9.81, 0}, axis[3] = {Ap[6], Ap[7], Ap[8]};
    dyn_model *m2 = NULL, *m3 = NULL;
    dyn_sim *s2 = NULL, *s3 = NULL;
    size_t b2, b3, pg, pb, tip2, tip3, j2, j3;
    const double z[3] = {0, 0, 0};
    const long tipn = lp.nel + 1;
    dyn_flex_opts fo = {0};
    fo.ref = DYN_REF_CLAMPED;
    fo.node_a = 1;
    EXPECT_OK(ctx, dyn_model_create(&m2, 2, ctx));
    EXPECT_OK(ctx, dyn_model_create(&m3, 3, ctx));
    dyn_pose p2 = {{0, 0, 0}, 0, {0}}, p3 = {{0, 0, 0}, 0, {quat[0], quat[1], quat[2], quat[3]}};
    EXPECT_OK(ctx, dyn_add_flexible(m2, "link", &rb2, &fo, &p2, &b2, ctx));
    EXPECT_OK(ctx, dyn_add_flexible(m3, "link", &rb3, &fo, &p3, &b3, ctx));
    EXPECT_OK(ctx, dyn_add_point(m2, 0, "o", z, &pg, ctx));
    EXPECT_OK(ctx, dyn_add_node_point(m2, b2, "root", 1, &pb, ctx));
    EXPECT_OK(ctx, dyn_add_node_point(m2, b2, "tip", tipn, &tip2, ctx));
    EXPECT_OK(ctx, dyn_add_joint(m2, DYN_REVOLUTE, "spin", pg, pb, NULL, &j2, ctx));
    EXPECT_OK(ctx, dyn_add_point(m3, 0, "o", z, &pg, ctx));
    EXPECT_OK(ctx, dyn_add_node_point(m3, b3, "root", 1, &pb, ctx));
    EXPECT_OK(ctx, dyn_add_node_point(m3, b3, "tip", tipn, &tip3, ctx));
    EXPECT_OK(ctx, dyn_add_joint(m3, DYN_REVOLUTE, "spin", pg, pb, axis, &j3, ctx));
    EXPECT_OK(ctx, dyn_drive_motion(m2, j2, "6*t", "test", ctx));
    EXPECT_OK(ctx, dyn_drive_motion(m3, j3, "6*t", "test", ctx));
    dyn_set_gravity(m2, g2);
    dyn_set_gravity(m3, g3);
    const size_t nf2 = dyn_body_nelastic(m2, b2), nf3 = dyn_body_nelastic(m3, b3);
    dyn_opts o;
    dyn_opts_default(&o);
    o.h = h;
    EXPECT_OK(ctx, dyn_sim_create(&s2, m2, &o, ctx));
    EXPECT_OK(ctx, dyn_sim_create(&s3, m3, &o, ctx));
    double dmax = 0.0, emax = 0.0, zmax = 0.0, angle = 0.0;
    if (!s2 || !s3) goto done;
    for (long k = 0; k < lround(t_end / h); k++) {
        if (dyn_sim_step(s2, 1e9, ctx) || dyn_sim_step(s3, 1e9, ctx)) {
            dyn_test_step_failed(ctx);
            break;
        }
        const double t = dyn_sim_time(s2);
        double x2[3], x3[3], xl[3];
        dyn_point_position(s2, tip2, x2);
        dyn_point_position(s3, tip3, x3);
        for (int i = 0; i < 3; i++) xl[i] = Ap[3 * i] * x3[0] + Ap[3 * i + 1] * x3[1] + Ap[3 * i + 2] * x3[2];
        const double rig[2] = {lp.L * cos(Omega * t), lp.L * sin(Omega * t)};
        emax = fmax(emax, hypot(x2[0] - rig[0], x2[1] - rig[1]));
        dmax = fmax(dmax, hypot(xl[0] - x2[0], xl[1] - x2[1]));
        zmax = fmax(zmax, fabs(xl[2]));
        angle = dyn_joint_coord(s3, j3);
    }
    EXPECT_NEAR(angle, Omega * t_end, 1e-9, 0.0);
    EXPECT(emax > 1e-3);
    EXPECT_NEAR(zmax, 0.0, 0.0, 1e-12);
    fprintf(stderr, "spinning link (planar %zu elastic coordinates, spatial %zu with %zu modes; "
            "6 rad/s, %.0f rad, h = %g): largest elastic tip deflection %.3g m, spatial - "
            "planar %.2g m (%.2g relative), out of plane %.2g m\n", nf2, nf3, nm3,
            Omega * t_end, h, emax, dmax, dmax / emax, zmax);
done:
    dyn_sim_destroy(&s2);
    dyn_sim_destroy(&s3);
    dyn_model_destroy(&m2);
    dyn_model_destroy(&m3);
    return dmax / emax;
}

/* The difference is the discretisation error of the two coordinate sets
 * (angle against Euler parameters): second order in h, so it vanishes with
 * h; at h = 2.5e-4 it is below 1e-6 of the elastic deflection. */
static void test_spinning_vs_planar(void)
{
    const double d1 = spinning_run(5e-4), d2 = spinning_run(2.5e-4);
    EXPECT_NEAR(d2, 0.0, 0.0, 1e-6);
    EXPECT_NEAR(d1 / d2, 4.0, 0.1, 0.0);
    fprintf(stderr, "  ratio for h halved %.3f (second order)\n", d1 / d2);
}

/* A flexible link on a revolute joint at the ground (frame clamped at
 * node 1) carrying a rigid link welded (fixed joint) to its far node, so
 * the rigid link turns with that node's elastic rotation: swinging down
 * under gravity from horizontal in a tilted plane, against the planar core
 * with the same link and joints.  Returns the largest tip difference over
 * the rigid tip's travel and sets the largest elastic rotation at the
 * weld. */
static double welded_run(double h, double *rot)
{
    link_props lp = {0.5, 7.1e10, 40e-6, 9e-11, 2770, 10, 4};
    red_body *rb2, *rb3;
    if (!link_pair(&lp, &rb2, &rb3)) return INFINITY;
    double quat[4], Ap[9], g3[3];
    tilted_plane(quat, Ap, g3);
    const double g2[3] = {0, -9.81, 0}, axis[3] = {Ap[6], Ap[7], Ap[8]};
    double RB[3];
    for (int i = 0; i < 3; i++) RB[i] = Ap[i] * lp.L;
    const long tipn = lp.nel + 1;
    dyn_model *m2 = NULL, *m3 = NULL;
    dyn_sim *s2 = NULL, *s3 = NULL;
    size_t b2, b3, r2, r3, pg, pa, pb, pc, t2, t3;
    const double z[3] = {0, 0, 0}, tipx[3] = {0.3, 0, 0};
    dyn_flex_opts fo = {0};
    fo.ref = DYN_REF_CLAMPED;
    fo.node_a = 1;
    dyn_rigid rr = {0};
    rr.mass = 0.15;
    rr.com[0] = 0.15;
    rr.inertia = rr.mass * 0.3 * 0.3 / 12;
    rr.inertia3[0] = 1e-5;
    rr.inertia3[1] = rr.inertia3[2] = rr.inertia;
    EXPECT_OK(ctx, dyn_model_create(&m2, 2, ctx));
    EXPECT_OK(ctx, dyn_model_create(&m3, 3, ctx));
    dyn_pose p2 = {{0, 0, 0}, 0, {0}}, p3 = {{0, 0, 0}, 0, {quat[0], quat[1], quat[2], quat[3]}};
    dyn_pose q2 = {{lp.L, 0, 0}, 0, {0}}, q3 = {{RB[0], RB[1], RB[2]}, 0,
                                              {quat[0], quat[1], quat[2], quat[3]}};
    EXPECT_OK(ctx, dyn_add_flexible(m2, "link", &rb2, &fo, &p2, &b2, ctx));
    EXPECT_OK(ctx, dyn_add_flexible(m3, "link", &rb3, &fo, &p3, &b3, ctx));
    EXPECT_OK(ctx, dyn_add_rigid(m2, "arm", &rr, &q2, &r2, ctx));
    EXPECT_OK(ctx, dyn_add_rigid(m3, "arm", &rr, &q3, &r3, ctx));
    EXPECT_OK(ctx, dyn_add_point(m2, 0, "o", z, &pg, ctx));
    EXPECT_OK(ctx, dyn_add_node_point(m2, b2, "a", 1, &pa, ctx));
    EXPECT_OK(ctx, dyn_add_node_point(m2, b2, "b", tipn, &pb, ctx));
    EXPECT_OK(ctx, dyn_add_point(m2, r2, "c", z, &pc, ctx));
    EXPECT_OK(ctx, dyn_add_point(m2, r2, "tip", tipx, &t2, ctx));
    EXPECT_OK(ctx, dyn_add_joint(m2, DYN_REVOLUTE, "hinge", pg, pa, NULL, NULL, ctx));
    EXPECT_OK(ctx, dyn_add_joint(m2, DYN_FIXED, "weld", pb, pc, NULL, NULL, ctx));
    EXPECT_OK(ctx, dyn_add_point(m3, 0, "o", z, &pg, ctx));
    EXPECT_OK(ctx, dyn_add_node_point(m3, b3, "a", 1, &pa, ctx));
    EXPECT_OK(ctx, dyn_add_node_point(m3, b3, "b", tipn, &pb, ctx));
    EXPECT_OK(ctx, dyn_add_point(m3, r3, "c", z, &pc, ctx));
    EXPECT_OK(ctx, dyn_add_point(m3, r3, "tip", tipx, &t3, ctx));
    EXPECT_OK(ctx, dyn_add_joint(m3, DYN_REVOLUTE, "hinge", pg, pa, axis, NULL, ctx));
    EXPECT_OK(ctx, dyn_add_joint(m3, DYN_FIXED, "weld", pb, pc, NULL, NULL, ctx));
    dyn_set_gravity(m2, g2);
    dyn_set_gravity(m3, g3);
    dyn_opts o;
    dyn_opts_default(&o);
    o.h = h;
    EXPECT_OK(ctx, dyn_sim_create(&s2, m2, &o, ctx));
    EXPECT_OK(ctx, dyn_sim_create(&s3, m3, &o, ctx));
    double dmax = 0.0, ymin = 0.0;
    *rot = 0.0;
    if (!s2 || !s3) goto done;
    for (long k = 0; k < lround(0.5 / h); k++) {
        if (dyn_sim_step(s2, 1e9, ctx) || dyn_sim_step(s3, 1e9, ctx)) {
            dyn_test_step_failed(ctx);
            break;
        }
        double x2[3], x3[3], xl[3];
        dyn_point_position(s2, t2, x2);
        dyn_point_position(s3, t3, x3);
        for (int i = 0; i < 3; i++)
            xl[i] = Ap[3 * i] * x3[0] + Ap[3 * i + 1] * x3[1] + Ap[3 * i + 2] * x3[2];
        dmax = fmax(dmax, fmax(hypot(xl[0] - x2[0], xl[1] - x2[1]), fabs(xl[2])));
        ymin = fmin(ymin, x2[1]);
        /* the weld's elastic rotation: the arm's angle less the link's frame */
        const double *q2v = dyn_sim_q(s2);
        *rot = fmax(*rot, fabs(q2v[dyn_body_offset(m2, r2) + 2] - q2v[dyn_body_offset(m2, b2) + 2]));
    }
    EXPECT(ymin < -0.5);
    fprintf(stderr, "welded arm on a flexible link (h = %g, 0.5 s, the tip falls to y = %.3f m; "
            "elastic rotation at the weld up to %.2g rad): spatial - planar %.2g m\n", h, ymin,
            *rot, dmax);
done:
    dyn_sim_destroy(&s2);
    dyn_sim_destroy(&s3);
    dyn_model_destroy(&m2);
    dyn_model_destroy(&m3);
    return dmax;
}

static void test_welded_vs_planar(void)
{
    double rot;
    const double d1 = welded_run(5e-4, &rot), d2 = welded_run(2.5e-4, &rot);
    EXPECT(rot > 1e-3);
    EXPECT_NEAR(d2 / 0.8, 0.0, 0.0, 1e-6);
    /* the discretisation difference of angle and Euler parameters: second
     * order (with the node frame linear in th, A (I + th~), it stopped at
     * a floor near 2.5e-8 m) */
    EXPECT_NEAR(d1 / d2, 4.0, 0.1, 0.0);
    fprintf(stderr, "  %.2g of the arm's reach at h = 2.5e-4; ratio for h halved %.3f\n", d2 / 0.8,
            d1 / d2);
}

/* A solid cantilever (hex8 bar, x = 0 face tied by an RBE2 to joint node
 * JA) clamped to the ground at JA in a turned pose under gravity: the
 * static tip sag of the flexible body (reached through critically damped
 * motion) against the full FE static solution of the same mesh and clamp,
 * K_ii u_i = (M g)_i over every equation but JA's, one Cholesky solve. */
static void test_static_sag(int rbe3)
{
    bar b;
    const int nx = 10, ny = 2, nz = 2;
    b.nx = nx;
    b.ny = ny;
    b.nz = nz;
    const long tip = bar_id(&b, nx, 1, 1), mid = bar_id(&b, nx / 2, 1, 1);
    char iface[64], rec[32];
    snprintf(iface, sizeof iface, "JA,%ld", tip);
    snprintf(rec, sizeof rec, "%ld", mid);
    if (!bar_build_rec(&b, 0.4, 0.02, 0.03, nx, ny, nz, 2.1e11, 7850, rbe3 ? 2 : 1, iface, 8,
                       rec)) {
        dyn_test_step_failed(ctx);
        bar_free(&b);
        return;
    }
    size_t nja = 0;
    const long ja = fe_model_nset(b.fm, "JA", &nja)[0];
    const double quat[4] = {0.8, 0.3, -0.4, 0.33}, g[3] = {0, 0, -9.81};
    double e4[4], A[9], gb[3];
    dyn_test_turned(quat, g, e4, A, gb);
    /* the full FE static solution in the body frame */
    double ufe[3] = {0, 0, 0}, umid[3] = {0, 0, 0};
    double *u = dyn_test_static_sag(b.sys, ja, gb, ctx);
    for (size_t e = 0; u && e < b.nd; e++) {
        const long nd_ = fe_system_dof_node(b.sys, e);
        const int c = fe_system_dof_comp(b.sys, e);
        if (nd_ == tip) ufe[c - 1] = u[e];
        if (nd_ == mid) umid[c - 1] = u[e];
    }
    free(u);
    double sag_fe[3];
    for (int i = 0; i < 3; i++) sag_fe[i] = A[i] * ufe[0] + A[i + 3] * ufe[1] + A[i + 6] * ufe[2];

    /* the flexible body, clamped at JA, critically damped in every mode */
    dyn_model *m = NULL;
    dyn_sim *s = NULL;
    size_t body, pg, pj, pt;
    EXPECT_OK(ctx, dyn_model_create(&m, 3, ctx));
    const dyn_flex_opts fo = dyn_test_clamped_critical(ja);
    red_body *rb = bar_body(&b);
    const double xj[3] = {0, 0, 0};
    dyn_pose pose = {{0, 0, 0}, 0, {e4[0], e4[1], e4[2], e4[3]}};
    EXPECT_OK(ctx, dyn_add_flexible(m, "arm", &rb, &fo, &pose, &body, ctx));
    EXPECT_OK(ctx, dyn_add_point(m, 0, "base", xj, &pg, ctx));
    EXPECT_OK(ctx, dyn_add_node_point(m, body, "ja", ja, &pj, ctx));
    EXPECT_OK(ctx, dyn_add_node_point(m, body, "tool", tip, &pt, ctx));
    EXPECT_OK(ctx, dyn_add_joint(m, DYN_FIXED, "clamp", pg, pj, NULL, NULL, ctx));
    dyn_set_gravity(m, g);
    const double f1 = dyn_body_freq_hz(m, body, 0);
    dyn_opts o;
    dyn_opts_default(&o);
    o.h = 1.0 / (40 * f1);
    o.newton_tol = 1e-9;   /* 1e-10 stalls at 1.3e-10: round-off of a stiff arm at rest */
    EXPECT_OK(ctx, dyn_sim_create(&s, m, &o, ctx));
    double x0[3], x[3];
    if (!s) goto done;
    dyn_point_position(s, pt, x0);
    dyn_test_advance(s, 8.0 / f1, ctx);   /* e^-50 of the first mode's start */
    dyn_point_position(s, pt, x);
    double err = 0.0, nfe = 0.0;
    for (int i = 0; i < 3; i++) {
        err += (x[i] - x0[i] - sag_fe[i]) * (x[i] - x0[i] - sag_fe[i]);
        nfe += sag_fe[i] * sag_fe[i];
    }
    err = sqrt(err / nfe);
    EXPECT_NEAR(err, 0.0, 0.0, 0.01);
    /* mid-span (interior) node through the recovery rows: the modal part */
    double emid = 0.0, nmid = 0.0, um[3] = {0, 0, 0};
    {
        const dyn__body *bd = &m->bodies[body];
        const double *qf = dyn_sim_q(s) + dyn_body_offset(m, body) + 7;
        double row[64];
        for (int c = 0; c < 3; c++) {
            EXPECT(dyn__recovery_row(bd, mid, c + 1, row));
            for (size_t j = 0; j < bd->nf; j++) um[c] += row[j] * qf[j];
        }
        for (int c = 0; c < 3; c++) {
            emid += (um[c] - umid[c]) * (um[c] - umid[c]);
            nmid += umid[c] * umid[c];
        }
        emid = sqrt(emid / nmid);
        /* the same node's global position: R + A (x0 + u) */
        const double xm0[3] = {0.2, 0, 0};
        double xm[3], dg = 0.0, ng = 0.0;
        EXPECT(dyn_recovered_position(s, body, mid, xm0, xm));
        for (int i = 0; i < 3; i++) {
            const double want = A[i] * (xm0[0] + umid[0]) + A[i + 3] * (xm0[1] + umid[1]) +
                                A[i + 6] * (xm0[2] + umid[2]);
            dg += (xm[i] - want) * (xm[i] - want);
            ng += umid[i] * umid[i];
        }
        EXPECT_NEAR(sqrt(dg / ng), 0.0, 0.0, 0.01);
    }
    EXPECT_NEAR(emid, 0.0, 0.0, 0.01);
    fprintf(stderr, "static sag of the %s-clamped solid cantilever in a turned pose (f1 = %.1f Hz, "
            "%zu modes): tip displacement (%.4g %.4g %.4g) um, full FE (%.4g %.4g %.4g) um, "
            "error %.2g relative (a boundary node: static condensation is exact there); "
            "mid-span node (%.4g %.4g %.4g) um body frame, full FE (%.4g %.4g %.4g), error %.2g\n",
            rbe3 ? "RBE3" : "RBE2", f1, dyn_body_nelastic(m, body), 1e6 * (x[0] - x0[0]),
            1e6 * (x[1] - x0[1]),
            1e6 * (x[2] - x0[2]), 1e6 * sag_fe[0], 1e6 * sag_fe[1], 1e6 * sag_fe[2], err,
            1e6 * um[0], 1e6 * um[1], 1e6 * um[2], 1e6 * umid[0], 1e6 * umid[1], 1e6 * umid[2],
            emid);
done:
    dyn_sim_destroy(&s);
    dyn_model_destroy(&m);
    bar_free(&b);
}

int main(void)
{
    ctx = fx_ctx_create();
    test_mass_and_qv();
    test_rigid_limit();
    test_free_floating();
    test_spinning_vs_planar();
    test_welded_vs_planar();
    test_static_sag(0);
    test_static_sag(1);
    fx_ctx_destroy(&ctx);
    return fx_test_done("dyn_spatial_flex");
}
