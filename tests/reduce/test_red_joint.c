/* A joint centre node tied to a bearing ring by an RBE2 as the interface:
 * a planar link (two rings of frame elements joined by an arm), joint nodes
 * added by red_add_joint_node, assembled by src/fe (the ring nodes become
 * dependent).  Checks: the mass is the elements' (rho A times the length of
 * every member; the coupling adds none), the rigid-body checks pass, and
 * recovery rows at the dependent ring nodes turn an interface rigid motion
 * into the ring's rigid motion. */
#include <stdlib.h>

#include "flexcms/reduce.h"
#include "fx_test.h"
#include "red_checks.h"

enum { NSEG = 12 };

int main(void)
{
    fx_ctx *ctx = fx_ctx_create();
    fx_ctx_set_verbosity(ctx, FX_LOG_ERROR);
    const double r = 0.05, d = 0.6, rho = 2700, A = 2e-4, I = 1e-9;
    fe_model *m = NULL;
    EXPECT_OK(ctx, fe_model_create(&m, 2, ctx));
    fe_material mat = {.name = "al", .E = 7e10, .nu = 0.33, .rho = rho};
    int imat = -1, isec = -1;
    EXPECT_OK(ctx, fe_model_add_material(m, &mat, &imat, ctx));
    fe_section sec = {.name = "s", .kind = FE_SEC_BEAM, .material = imat, .area = A,
                      .Iy = I, .Iz = I, .J = 2 * I};
    EXPECT_OK(ctx, fe_model_add_section(m, &sec, &isec, ctx));
    /* Ring a: nodes 1..12 around (0, 0); ring b: 101..112 around (d, 0). */
    double len = 0;
    long eid = 1;
    for (int ring = 0; ring < 2; ring++) {
        const long base = ring ? 101 : 1;
        const double cx = ring ? d : 0;
        long ids[NSEG];
        for (int k = 0; k < NSEG; k++) {
            const double t = 2 * M_PI * k / NSEG;
            ids[k] = base + k;
            EXPECT_OK(ctx, fe_model_add_node(m, ids[k], cx + r * cos(t), r * sin(t), 0, ctx));
        }
        for (int k = 0; k < NSEG; k++) {
            const long nodes[2] = {ids[k], ids[(k + 1) % NSEG]};
            EXPECT_OK(ctx, fe_model_add_element(m, eid++, FE_BEAM2, nodes, isec, ctx));
        }
        len += NSEG * 2 * r * sin(M_PI / NSEG);
        EXPECT_OK(ctx, fe_model_add_nset(m, ring ? "RING_B" : "RING_A", ids, NSEG, ctx));
    }
    /* The arm: node 1 (at (r, 0)) to node 107 (at (d - r, 0)) in 8 pieces. */
    long prev = 1;
    for (int k = 1; k <= 8; k++) {
        long id = k < 8 ? 200 + k : 107;
        if (k < 8) EXPECT_OK(ctx, fe_model_add_node(m, id, r + (d - 2 * r) * k / 8, 0, 0, ctx));
        const long nodes[2] = {prev, id};
        EXPECT_OK(ctx, fe_model_add_element(m, eid++, FE_BEAM2, nodes, isec, ctx));
        prev = id;
    }
    len += d - 2 * r;
    long ja = 0, jb = 0;
    EXPECT_OK(ctx, red_add_joint_node(m, "JA", "RING_A", 0, &ja, ctx));
    EXPECT_OK(ctx, red_add_joint_node(m, "JB", "RING_B", 0, &jb, ctx));
    fe_assemble_opts ao = {.mass = FE_MASS_CONSISTENT};
    fe_system *sys = NULL;
    EXPECT_OK(ctx, fe_assemble(m, &ao, &sys, ctx));
    if (!sys) return fx_test_done("red_joint");

    const char *spec[] = {"JA,JB"}, *rec_spec[] = {"RING_B"};
    fx_idx *beq = NULL, *rec = NULL;
    size_t nb = 0, nrec = 0;
    EXPECT_OK(ctx, red_select_dofs(sys, spec, 1, "interface", &beq, &nb, ctx));
    EXPECT_EQ_INT(nb, 6);
    EXPECT_OK(ctx, red_select_all_dofs(sys, rec_spec, 1, "recovery", &rec, &nrec, ctx));
    EXPECT_EQ_INT(nrec, 3 * NSEG);
    /* Ring nodes are dependent: they cannot be interface DOFs themselves. */
    fx_idx *bad = NULL;
    size_t nbad = 0;
    const char *ring_spec[] = {"RING_A"};
    EXPECT(red_select_dofs(sys, ring_spec, 1, "interface", &bad, &nbad, ctx) == FX_EINVAL);
    EXPECT_STR_CONTAINS(fx_ctx_status(ctx)->msg, "dependent on a coupling");
    fx_ctx_clear(ctx);

    red_opts o = {.rec = rec, .nrec = nrec};
    red_cb *cb = NULL;
    EXPECT_OK(ctx, red_cb_create(&cb, sys, beq, nb, &o, ctx));
    if (!cb) return fx_test_done("red_joint");
    const red_body *b = red_cb_body(cb);
    EXPECT_NEAR(b->mass, rho * A * len, 1e-12, 0);
    EXPECT_NEAR(b->ixyz[0], 0, 0, 1e-15);
    EXPECT_NEAR(b->ixyz[3], d, 1e-15, 0);
    EXPECT(b->check_rigid_residual < 1e-10);
    EXPECT(b->check_mass_rel < 1e-12);
    EXPECT(b->check_com_rel < 1e-12);
    EXPECT(b->check_inertia_rel < 1e-12);
    check_field_rigid(b, 2);

    /* A rigid rotation theta about the origin, in interface coordinates:
     * u = (-theta y, theta x), RZ = theta at both joint nodes. */
    const double th = 1e-3;
    double q[6];
    for (size_t k = 0; k < nb; k++) {
        const double *x = b->ixyz + 3 * (k / 3);
        q[k] = b->bcomp[k] == FE_UX ? -th * x[1] : b->bcomp[k] == FE_UY ? th * x[0] : th;
    }
    double err = 0;
    for (size_t i = 0; i < nrec; i++) {
        double u = 0;
        for (size_t k = 0; k < nb; k++) u += b->Trec[i + k * nrec] * q[k];
        const long id = b->rnode[i];
        const double *x = fe_model_node_xyz(m, (size_t)fe_model_node_index(m, id));
        const double want = b->rcomp[i] == FE_UX ? -th * x[1]
                            : b->rcomp[i] == FE_UY ? th * x[0] : th;
        err = fmax(err, fabs(u - want));
    }
    EXPECT_NEAR(err, 0, 0, 1e-12 * th);
    free(beq);
    free(rec);
    red_cb_destroy(&cb, ctx);
    fe_system_destroy(&sys, ctx);
    fe_model_destroy(&m);
    fx_ctx_destroy(&ctx);
    return fx_test_done("red_joint");
}
