/* Guyan reduction (-n 0) against an independent dense static condensation,
 * the Rayleigh-Ritz bound, closed-form mass properties, recovery rows, the
 * refusal of an interface that leaves the body free, DOF selections, and a
 * body whose every DOF is interface. */
#include <stdlib.h>

#include "flexcms/reduce.h"
#include "red_models.h"

static const beam_props steel = {2.1e11, 1e-4, 1e-8, 7850};

static void test_chain(fx_ctx *ctx)
{
    fe_model *geo = NULL;
    const int nel = 19;
    fe_system *sys = chain_system(&geo, nel, 0.1, 1000, 2, ctx);
    EXPECT(sys != NULL);
    if (!sys) return;
    const size_t n = fe_system_ndof(sys);
    const char *spec[] = {"1,8", "20"};
    fx_idx *beq = NULL;
    size_t nb = 0;
    EXPECT_OK(ctx, red_select_dofs(sys, spec, 2, "interface", &beq, &nb, ctx));
    EXPECT_EQ_INT(nb, 3);
    red_opts o = {0};
    red_cb *cb = NULL;
    EXPECT_OK(ctx, red_cb_create(&cb, sys, beq, nb, &o, ctx));
    if (!cb) return;
    const red_body *b = red_cb_body(cb);
    EXPECT_EQ_INT(b->n, 3);
    EXPECT_EQ_INT(b->nm, 0);
    double *T = malloc(n * nb * sizeof *T), Kr[9], Mr[9];
    dense_guyan(sys, beq, nb, T, Kr, Mr, ctx);
    EXPECT_NEAR(rel_diff(b->K, b->n, Kr, nb, nb), 0, 0, 1e-12);
    EXPECT_NEAR(rel_diff(b->M, b->n, Mr, nb, nb), 0, 0, 1e-12);

    /* Closed forms: total mass and first moment of consistent bars. */
    double m = 0, s = 0;
    for (int e = 0; e < nel; e++) {
        m += 2 * (1 + 0.05 * e);
        s += 2 * (1 + 0.05 * e) * 0.1 * (e + 0.5);
    }
    EXPECT_NEAR(b->mass, m, 1e-13, 0);
    EXPECT_NEAR(b->first_moment[0], s, 1e-13, 0);
    EXPECT(b->check_mass_rel < 1e-12);
    /* No rotation field on a 1-D chain: its centre cannot be checked. */
    EXPECT(isnan(b->check_com_rel));
    EXPECT(b->check_rigid_residual < 1e-12);
    EXPECT(b->check_rigid_repro < 1e-12);

    /* Rayleigh-Ritz: every reduced eigenvalue bounds the full one above. */
    double *wf = malloc(n * sizeof *wf), wr[3];
    double *Kd = NULL, *Md = NULL;
    EXPECT_OK(ctx, fx_sparse_to_dense(fe_system_K(sys), &Kd, ctx));
    EXPECT_OK(ctx, fx_sparse_to_dense(fe_system_M(sys), &Md, ctx));
    dense_eigs(n, Kd, n, Md, n, wf, ctx);
    dense_eigs(nb, b->K, b->n, b->M, b->n, wr, ctx);
    EXPECT_NEAR(wr[0], 0, 0, 1e-9 * wf[1]);     /* the rigid mode survives */
    for (size_t k = 1; k < nb; k++) EXPECT(wr[k] >= wf[k] * (1 - 1e-12));

    /* red_body_modes with interface DOF 0 (node 1) fixed: the pencil with
     * that row and column removed; vectors M_cb-orthonormal, zero there. */
    const unsigned char fixed[3] = {1, 0, 0};
    size_t nfree = 0;
    double *lw = NULL, *Q = NULL, w2[2];
    EXPECT_OK(ctx, red_body_modes(b, 0, fixed, &nfree, &lw, &Q, ctx));
    EXPECT_EQ_INT(nfree, 2);
    const double K2[4] = {b->K[4], b->K[5], b->K[7], b->K[8]};
    const double M2[4] = {b->M[4], b->M[5], b->M[7], b->M[8]};
    dense_eigs(2, K2, 2, M2, 2, w2, ctx);
    if (lw && Q) {
        for (int k = 0; k < 2; k++) {
            EXPECT_NEAR(lw[k], w2[k], 1e-12, 0);
            EXPECT_NEAR(Q[0 + 3 * k], 0, 0, 0);
            double qmq = 0;
            for (int i = 0; i < 3; i++)
                for (int j = 0; j < 3; j++) qmq += Q[i + 3 * k] * b->M[i + 3 * j] * Q[j + 3 * k];
            EXPECT_NEAR(qmq, 1, 1e-12, 0);
        }
    }
    free(lw);
    free(Q);
    EXPECT(red_body_modes(b, 1, NULL, &nfree, &lw, &Q, ctx) == FX_EINVAL);
    fx_ctx_clear(ctx);

    /* Expansion of reduced vectors is T q. */
    const double q[3] = {0.3, -1.2, 0.7};
    double *u = malloc(n * sizeof *u);
    EXPECT_OK(ctx, red_cb_expand(cb, q, 3, 1, u, n, ctx));
    double e = 0;
    for (size_t k = 0; k < n; k++) {
        double r = 0;
        for (size_t j = 0; j < nb; j++) r += T[k + j * n] * q[j];
        e = fmax(e, fabs(u[k] - r));
    }
    EXPECT_NEAR(e, 0, 0, 1e-14);
    free(u);
    free(wf);
    free(Kd);
    free(Md);
    free(T);
    free(beq);
    red_cb_destroy(&cb, ctx);
    fe_system_destroy(&sys, ctx);
    fe_model_destroy(&geo);
}

/* An inclined free-free planar beam reduced on both ends. */
static void test_beam(fx_ctx *ctx)
{
    fe_model *geo = NULL;
    const double L = 2.0, x0[2] = {0.3, -0.2}, th = M_PI / 6;
    const double c = cos(th), s = sin(th);
    fe_system *sys = beam_system(&geo, 8, L, x0, c, s, &steel, ctx);
    EXPECT(sys != NULL);
    if (!sys) return;
    const size_t n = fe_system_ndof(sys);
    const char *spec[] = {"ENDS"};
    fx_idx *beq = NULL;
    size_t nb = 0;
    EXPECT_OK(ctx, red_select_dofs(sys, spec, 1, "interface", &beq, &nb, ctx));
    EXPECT_EQ_INT(nb, 6);
    fx_idx *rec = NULL;
    size_t nrec = 0;
    const char *all[] = {"all"};
    EXPECT_OK(ctx, red_select_all_dofs(sys, all, 1, "recovery", &rec, &nrec, ctx));
    EXPECT_EQ_INT(nrec, n);
    red_opts o = {.rec = rec, .nrec = nrec, .source = "test beam", .units = "m kg s N"};
    red_cb *cb = NULL;
    EXPECT_OK(ctx, red_cb_create(&cb, sys, beq, nb, &o, ctx));
    if (!cb) return;
    const red_body *b = red_cb_body(cb);
    EXPECT_EQ_INT(b->dim, 2);
    EXPECT_EQ_INT(b->ninode, 2);
    EXPECT_EQ_INT(b->inode[1], 9);
    EXPECT_NEAR(b->ixyz[3], x0[0] + L * c, 1e-14, 0);
    EXPECT_NEAR(b->ixyz[4], x0[1] + L * s, 1e-14, 0);
    EXPECT_EQ_INT(b->bcomp[2], FE_RZ);
    EXPECT_EQ_INT(b->have_field_mass, 0);   /* bare matrices: no element fields */

    double *T = malloc(n * nb * sizeof *T), Kr[36], Mr[36];
    dense_guyan(sys, beq, nb, T, Kr, Mr, ctx);
    EXPECT_NEAR(rel_diff(b->K, b->n, Kr, nb, nb), 0, 0, 1e-11);
    EXPECT_NEAR(rel_diff(b->M, b->n, Mr, nb, nb), 0, 0, 1e-12);
    double e = 0;
    for (size_t j = 0; j < nb; j++)
        for (size_t k = 0; k < n; k++) e = fmax(e, fabs(b->Trec[k + j * nrec] - T[k + j * n]));
    EXPECT_NEAR(e, 0, 0, 1e-12);
    EXPECT_EQ_INT(b->rnode[n - 1], 9);
    EXPECT_EQ_INT(b->rcomp[n - 1], FE_RZ);

    /* Closed forms: m = rho A L, centre at the mid-point, J_zz about the
     * origin = rho A (L |x0|^2 + L^2 x0.e + L^3 / 3). */
    const double m = steel.rho * steel.A * L;
    const double xe = x0[0] * c + x0[1] * s, r2 = x0[0] * x0[0] + x0[1] * x0[1];
    const double Jzz = steel.rho * steel.A * (L * r2 + L * L * xe + L * L * L / 3);
    EXPECT_NEAR(b->mass, m, 1e-13, 0);
    EXPECT_NEAR(b->first_moment[0] / m, x0[0] + 0.5 * L * c, 1e-13, 0);
    EXPECT_NEAR(b->first_moment[1] / m, x0[1] + 0.5 * L * s, 1e-13, 0);
    EXPECT_NEAR(b->first_moment[2], 0, 0, 0);
    EXPECT_NEAR(b->inertia[8], Jzz, 1e-12, 0);
    EXPECT(b->check_mass_rel < 1e-12);
    EXPECT(b->check_com_rel < 1e-12);
    EXPECT(b->check_inertia_rel < 1e-12);
    EXPECT(b->check_rigid_residual < 1e-10);

    /* Ct, Cr against the rigid fields of the interface: t_x' M T [t_xb; 0]
     * = m and r_z' M T [r_zb; 0] = J_zz. */
    double ct = 0, cr = 0;
    for (size_t k = 0; k < nb; k++) {
        const double *x = b->ixyz + 3 * (k / 3);
        const int comp = b->bcomp[k];
        ct += b->Ct[0 + 3 * k] * (comp == FE_UX);
        cr += b->Cr[2 + 3 * k] * (comp == FE_UX ? -x[1] : comp == FE_UY ? x[0] : 1.0);
    }
    EXPECT_NEAR(ct, m, 1e-12, 0);
    EXPECT_NEAR(cr, Jzz, 1e-12, 0);
    free(T);
    free(beq);
    free(rec);
    red_cb_destroy(&cb, ctx);

    /* An interface that leaves the body free is refused, naming a DOF. */
    const char *loose[] = {"1:UX"};
    EXPECT_OK(ctx, red_select_dofs(sys, loose, 1, "interface", &beq, &nb, ctx));
    EXPECT(red_cb_create(&cb, sys, beq, nb, &o, ctx) == FX_ENOTSPD);
    EXPECT_STR_CONTAINS(fx_ctx_status(ctx)->msg, "does not restrain all rigid-body motion");
    EXPECT_STR_CONTAINS(fx_ctx_status(ctx)->msg, "at node ");
    EXPECT(cb == NULL);
    fx_ctx_clear(ctx);
    free(beq);
    fe_system_destroy(&sys, ctx);
    fe_model_destroy(&geo);
}

static size_t nsel(const fe_system *sys, const char *spec, fx_ctx *ctx)
{
    fx_idx *e = NULL;
    size_t n = 0;
    if (red_select_dofs(sys, &spec, 1, "interface", &e, &n, ctx)) return 0;
    free(e);
    return n;
}

static void test_select(fx_ctx *ctx)
{
    fe_model *geo = NULL;
    const double x0[2] = {0, 0};
    fe_system *sys = beam_system(&geo, 8, 1.0, x0, 1, 0, &steel, ctx);
    if (!sys) return;
    EXPECT_EQ_INT(nsel(sys, "ENDS", ctx), 6);
    EXPECT_EQ_INT(nsel(sys, "ENDS:1,2", ctx), 4);
    EXPECT_EQ_INT(nsel(sys, "ENDS:12", ctx), 4);
    EXPECT_EQ_INT(nsel(sys, "ENDS:UX,RZ", ctx), 4);
    EXPECT_EQ_INT(nsel(sys, "ENDS:1,2,8", ctx), 7);   /* node 8, all DOFs */
    EXPECT_EQ_INT(nsel(sys, "ENDS:1,2,3", ctx), 0);   /* 3 is UZ, not node 3 */
    EXPECT_STR_CONTAINS(fx_ctx_status(ctx)->msg, "node 1 UZ is not an equation");
    fx_ctx_clear(ctx);
    EXPECT_EQ_INT(nsel(sys, " TIP : 6 , ROOT", ctx), 4);
    EXPECT_EQ_INT(nsel(sys, "ENDS,1:1", ctx), 6);     /* duplicates merge */
    EXPECT_EQ_INT(nsel(sys, "NOPE", ctx), 0);
    EXPECT_STR_CONTAINS(fx_ctx_status(ctx)->msg, "neither a node set");
    EXPECT_STR_CONTAINS(fx_ctx_status(ctx)->msg, "ENDS");
    fx_ctx_clear(ctx);
    EXPECT_EQ_INT(nsel(sys, "2:4", ctx), 0);
    EXPECT_STR_CONTAINS(fx_ctx_status(ctx)->msg, "node 2 RX is not an equation");
    fx_ctx_clear(ctx);
    EXPECT_EQ_INT(nsel(sys, "ENDS:7", ctx), 0);
    EXPECT_STR_CONTAINS(fx_ctx_status(ctx)->msg, "components \"7\"");
    fx_ctx_clear(ctx);
    EXPECT_EQ_INT(nsel(sys, "99", ctx), 0);
    EXPECT_STR_CONTAINS(fx_ctx_status(ctx)->msg, "no node 99");
    fx_ctx_clear(ctx);
    EXPECT_EQ_INT(nsel(sys, "7:", ctx), 0);
    EXPECT_STR_CONTAINS(fx_ctx_status(ctx)->msg, "components \"\"");
    fx_ctx_clear(ctx);

    /* A joint centre node tied to a ring: placed at the ring's centroid. */
    long id = 0;
    EXPECT_OK(ctx, red_add_joint_node(geo, "JA", "ENDS", 0, &id, ctx));
    EXPECT_EQ_INT(id, 10);
    long k = fe_model_node_index(geo, id);
    EXPECT(k >= 0);
    if (k >= 0) EXPECT_NEAR(fe_model_node_xyz(geo, (size_t)k)[0], 0.5, 1e-15, 0);
    size_t nn = 0;
    EXPECT(fe_model_nset(geo, "JA", &nn) && nn == 1);
    EXPECT(red_add_joint_node(geo, "JA", "ENDS", 0, &id, ctx) == FX_EINVAL);
    fx_ctx_clear(ctx);
    EXPECT(red_add_joint_node(geo, "JB", "NORING", 1, &id, ctx) == FX_EINVAL);
    fx_ctx_clear(ctx);
    fe_system_destroy(&sys, ctx);
    fe_model_destroy(&geo);
}

/* One beam element between two joints: the interface takes every DOF, T is
 * the identity and the body is the element itself (Ham's truss links), with
 * the closed-form Euler-Bernoulli entries 12 EI / L^3, 4 EI / L, EA / L. */
static void test_no_interior(fx_ctx *ctx)
{
    fe_model *geo = NULL;
    const double L = 0.7, x0[2] = {0, 0};
    fe_system *sys = beam_system(&geo, 1, L, x0, 1, 0, &steel, ctx);
    EXPECT(sys != NULL);
    if (!sys) return;
    const char *spec[] = {"ENDS"};
    fx_idx *beq = NULL, *rec = NULL;
    size_t nb = 0, nrec = 0;
    EXPECT_OK(ctx, red_select_dofs(sys, spec, 1, "interface", &beq, &nb, ctx));
    EXPECT_EQ_INT(nb, 6);
    EXPECT_OK(ctx, red_select_all_dofs(sys, spec, 1, "recovery", &rec, &nrec, ctx));
    red_opts o = {.nmodes = 2, .rec = rec, .nrec = nrec};
    red_cb *cb = NULL;
    EXPECT_OK(ctx, red_cb_create(&cb, sys, beq, nb, &o, ctx));
    if (cb) {
        const red_body *b = red_cb_body(cb);
        EXPECT_EQ_INT(b->n, 6);
        EXPECT_EQ_INT(b->nm, 0);      /* -n 2 asked: no interior, so none (a warning) */
        const double EI = steel.E * steel.I, EA = steel.E * steel.A;
        EXPECT_NEAR(b->K[0 + 6 * 0], EA / L, 1e-14, 0);
        EXPECT_NEAR(b->K[1 + 6 * 1], 12 * EI / (L * L * L), 1e-14, 0);
        EXPECT_NEAR(b->K[2 + 6 * 2], 4 * EI / L, 1e-14, 0);
        EXPECT_NEAR(b->K[2 + 6 * 5], 2 * EI / L, 1e-14, 0);
        EXPECT_NEAR(b->M[1 + 6 * 1], steel.rho * steel.A * L * 156 / 420, 1e-14, 0);
        double *Kd = NULL, *Md = NULL;
        EXPECT_OK(ctx, fx_sparse_to_dense(fe_system_K(sys), &Kd, ctx));
        EXPECT_OK(ctx, fx_sparse_to_dense(fe_system_M(sys), &Md, ctx));
        if (Kd && Md) {
            EXPECT_NEAR(rel_diff(b->K, 6, Kd, 6, 6), 0, 0, 0);
            EXPECT_NEAR(rel_diff(b->M, 6, Md, 6, 6), 0, 0, 0);
        }
        double e = 0;
        for (size_t j = 0; j < 6; j++)
            for (size_t k = 0; k < nrec; k++)
                e = fmax(e, fabs(b->Trec[k + j * nrec] - (k == j)));
        EXPECT_NEAR(e, 0, 0, 0);
        EXPECT_NEAR(b->mass, steel.rho * steel.A * L, 1e-14, 0);
        EXPECT(b->check_mass_rel < 1e-14);
        EXPECT(b->check_rigid_residual < 1e-12);
        EXPECT_NEAR(b->check_sturm_missed, 0, 0, 0);
        free(Kd);
        free(Md);
    }
    red_cb_destroy(&cb, ctx);
    free(beq);
    free(rec);
    fe_system_destroy(&sys, ctx);
    fe_model_destroy(&geo);
}

int main(void)
{
    fx_ctx *ctx = fx_ctx_create();
    fx_ctx_set_verbosity(ctx, FX_LOG_ERROR);
    test_chain(ctx);
    test_beam(ctx);
    test_select(ctx);
    test_no_interior(ctx);
    fx_ctx_destroy(&ctx);
    return fx_test_done("red_guyan");
}
