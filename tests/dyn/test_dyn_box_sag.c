/* The seed 002 upper arm (data/studies/irb6-upper-arm/arm.geo: aluminium
 * box of 8-node shells, bearing rings tied by RBE3 to joint nodes A and
 * B) as a spatial flexible body clamped at A in a turned pose under
 * gravity: the static sag at B (the tool side joint) and at a top-wall node
 * at mid-length against the full FE static solution of the same mesh and
 * clamp (K_ii u = (M g)_i over every equation but A's, one Cholesky
 * solve).  Slow (gmsh, a few thousand shell nodes): suite 'dyn'.
 * Arguments: gmsh executable, arm.geo, output directory. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "dyn_test_util.h"
#include "flexcms/dyn.h"
#include "flexcms/fe.h"
#include "flexcms/reduce.h"
#include "flexcms/sparse.h"
#include "fx_test.h"
#include "src/dyn/dyn_impl.h"

static fx_ctx *ctx;

int main(int argc, char **argv)
{
    if (argc != 4) {
        fprintf(stderr, "usage: %s GMSH ARM.GEO OUTDIR\n", argv[0]);
        return 2;
    }
    ctx = fx_ctx_create();
    char msh[1024], cmd[4096];
    mkdir(argv[3], 0777);
    snprintf(msh, sizeof msh, "%s/arm.msh", argv[3]);
    snprintf(cmd, sizeof cmd, "'%s' -2 -setnumber h 0.02 -v 0 -o '%s' '%s'", argv[1], msh,
             argv[2]);
    EXPECT(system(cmd) == 0);
    fe_group_assign ga = {0};
    ga.elset = "ARM";
    ga.material = (fe_material){"al", 70e9, 0.33, 2700};
    ga.section.kind = FE_SEC_SHELL;
    ga.section.name = "wall";
    ga.section.thickness = 0.005;
    fe_read_opts ro = {.dim = 3, .assign = &ga, .nassign = 1};
    fe_model *fm = NULL;
    fe_system *sys = NULL;
    red_cb *cb = NULL;
    fx_idx *beq = NULL, *ridx = NULL;
    size_t nb = 0, nrec = 0;
    long ja = 0, jb = 0, wall = 0;
    double *ufe = NULL;
    dyn_model *m = NULL;
    dyn_sim *s = NULL;
    EXPECT_OK(ctx, fe_model_read(msh, &ro, &fm, ctx));
    if (!fm) goto done;
    EXPECT_OK(ctx, red_add_joint_node(fm, "A", "RING_A", 1, &ja, ctx));
    EXPECT_OK(ctx, red_add_joint_node(fm, "B", "RING_B", 1, &jb, ctx));
    /* the node nearest to the top wall's centre (0.3, 0.0675, 0) */
    double best = INFINITY;
    for (size_t i = 0; i < fe_model_nnodes(fm); i++) {
        const double *x = fe_model_node_xyz(fm, i);
        const double d = hypot(hypot(x[0] - 0.3, x[1] - 0.0675), x[2]);
        if (d < best) {
            best = d;
            wall = fe_model_node_id(fm, i);
        }
    }
    fe_assemble_opts ao = {FE_MASS_CONSISTENT, 0, NULL};
    EXPECT_OK(ctx, fe_assemble(fm, &ao, &sys, ctx));
    if (!sys) goto done;
    const char *iface[1] = {"A,B"};
    char rs[32];
    snprintf(rs, sizeof rs, "%ld:1,2,3", wall);
    const char *recs[1] = {rs};
    EXPECT_OK(ctx, red_select_dofs(sys, iface, 1, "interface", &beq, &nb, ctx));
    EXPECT_OK(ctx, red_select_all_dofs(sys, recs, 1, "recovery", &ridx, &nrec, ctx));
    red_opts rop = {0};
    rop.nmodes = 12;
    rop.rec = ridx;
    rop.nrec = nrec;
    EXPECT_OK(ctx, red_cb_create(&cb, sys, beq, nb, &rop, ctx));
    if (!cb) goto done;

    /* pose and gravity */
    const double quat[4] = {0.9, 0.2, -0.3, 0.25}, g[3] = {0, 0, -9.81};
    double e4[4], A[9], gb[3];
    dyn_test_turned(quat, g, e4, A, gb);

    /* the full FE static solution, body frame */
    const size_t nd = fe_system_ndof(sys);
    ufe = dyn_test_static_sag(sys, ja, gb, ctx);
    double uB[3] = {0, 0, 0}, uW[3] = {0, 0, 0};
    for (size_t e = 0; ufe && e < nd; e++) {
        const long node = fe_system_dof_node(sys, e);
        const int c = fe_system_dof_comp(sys, e);
        if (c > 3) continue;
        if (node == jb) uB[c - 1] = ufe[e];
        if (node == wall) uW[c - 1] = ufe[e];
    }
    const double *xa = NULL;
    for (size_t i = 0; i < fe_model_nnodes(fm); i++)
        if (fe_model_node_id(fm, i) == ja) xa = fe_model_node_xyz(fm, i);

    /* the flexible body clamped at A, critically damped */
    red_body *rb = red_cb_take_body(cb);
    size_t body, pg, pa, pb;
    EXPECT_OK(ctx, dyn_model_create(&m, 3, ctx));
    const dyn_flex_opts fo = dyn_test_clamped_critical(ja);
    dyn_pose pose = {{0.2, 0.1, 0.5}, 0, {e4[0], e4[1], e4[2], e4[3]}};
    double xg[3];
    for (int i = 0; i < 3; i++)
        xg[i] = pose.pos[i] + A[i] * xa[0] + A[i + 3] * xa[1] + A[i + 6] * xa[2];
    EXPECT_OK(ctx, dyn_add_flexible(m, "upper_arm", &rb, &fo, &pose, &body, ctx));
    EXPECT_OK(ctx, dyn_add_point(m, 0, "shoulder", xg, &pg, ctx));
    EXPECT_OK(ctx, dyn_add_node_point(m, body, "a", ja, &pa, ctx));
    EXPECT_OK(ctx, dyn_add_node_point(m, body, "wrist", jb, &pb, ctx));
    EXPECT_OK(ctx, dyn_add_joint(m, DYN_FIXED, "clamp", pg, pa, NULL, NULL, ctx));
    dyn_set_gravity(m, g);
    const double f1 = dyn_body_freq_hz(m, body, 0);
    dyn_opts o;
    dyn_opts_default(&o);
    /* the end state does not depend on h (every mode critically damped);
     * at h = 1 / (40 f1) Newton stalls at round-off in step 5 (elastic
     * coordinates 1e-6 of the frame's, beta' = 1 / (beta h^2) large) */
    o.h = 1.0 / (10 * f1);
    o.newton_tol = 1e-9;
    EXPECT_OK(ctx, dyn_sim_create(&s, m, &o, ctx));
    if (!s) goto done;
    double x0[3], x[3];
    dyn_point_position(s, pb, x0);
    const double t_end = 8.0 / f1;
    dyn_test_advance(s, t_end, ctx);
    dyn_point_position(s, pb, x);
    double eB = 0.0, nB = 0.0, eW = 0.0, nW = 0.0, uw[3] = {0, 0, 0}, sagB[3];
    for (int i = 0; i < 3; i++) sagB[i] = A[i] * uB[0] + A[i + 3] * uB[1] + A[i + 6] * uB[2];
    for (int i = 0; i < 3; i++) {
        eB += (x[i] - x0[i] - sagB[i]) * (x[i] - x0[i] - sagB[i]);
        nB += sagB[i] * sagB[i];
    }
    {
        const dyn__body *bd = &m->bodies[body];
        const double *qf = dyn_sim_q(s) + dyn_body_offset(m, body) + 7;
        double *row = calloc(bd->nf + 1, sizeof *row);
        for (int c = 0; c < 3; c++) {
            EXPECT(dyn__recovery_row(bd, wall, c + 1, row));
            for (size_t j = 0; j < bd->nf; j++) uw[c] += row[j] * qf[j];
            eW += (uw[c] - uW[c]) * (uw[c] - uW[c]);
            nW += uW[c] * uW[c];
        }
        free(row);
    }
    eB = sqrt(eB / nB);
    eW = sqrt(eW / nW);
    EXPECT_NEAR(eB, 0.0, 0.0, 0.01);
    EXPECT_NEAR(eW, 0.0, 0.0, 0.01);
    fprintf(stderr, "seed 002 box (%zu FE equations, RBE3 joints, %zu elastic coordinates, f1 = "
            "%.1f Hz) clamped at A in a turned pose under gravity: sag at B (%.4g %.4g %.4g) um, "
            "full FE (%.4g %.4g %.4g) um, error %.2g; top wall at mid-length node %ld (%.4g %.4g "
            "%.4g) um body frame, full FE (%.4g %.4g %.4g) um, error %.2g\n", nd,
            dyn_body_nelastic(m, body), f1, 1e6 * (x[0] - x0[0]), 1e6 * (x[1] - x0[1]),
            1e6 * (x[2] - x0[2]), 1e6 * sagB[0], 1e6 * sagB[1], 1e6 * sagB[2], eB, wall,
            1e6 * uw[0], 1e6 * uw[1], 1e6 * uw[2], 1e6 * uW[0], 1e6 * uW[1], 1e6 * uW[2], eW);
done:
    dyn_sim_destroy(&s);
    dyn_model_destroy(&m);
    free(ufe);
    free(beq);
    free(ridx);
    red_cb_destroy(&cb, ctx);
    fe_system_destroy(&sys, ctx);
    fe_model_destroy(&fm);
    fx_ctx_destroy(&ctx);
    return fx_test_done("dyn_box_sag");
}
