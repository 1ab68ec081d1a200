/* The KUKA KR5 sixx R650 of Debian's dart-doc read by dyn_urdf and by
 * MuJoCo 2.2 (mj_loadXML reads URDF; contact and joint limits disabled):
 *   - the second reading: MuJoCo's body frames, joint axes, masses and
 *     inertias (principal values and a rotation) against ours;
 *   - the rigid robot under gravity from a non-trivial pose, no drivers,
 *     0.5 s: joint angles against MuJoCo's RK4 at a converged step;
 *   - inverse dynamics: the torques of a prescribed motion against
 *     mj_inverse at the same positions, rates and accelerations.
 * argv[1]: the URDF; argv[2]: a scratch folder for MuJoCo's copy. */
#include <mujoco/mujoco.h>
#include <sys/stat.h>

#include "dyn_test_util.h"

#define NJ 6

static const double q0[NJ] = {0.4, -0.6, 0.9, 0.7, -0.8, 0.3};

/* MuJoCo's copy of the URDF: the mesh folder as a <compiler meshdir> and
 * the mesh file names reduced to their base names (MuJoCo looks them up
 * in meshdir). */
static int mujoco_copy(const char *urdf, const char *dir, char *out, size_t n)
{
    FILE *f = fopen(urdf, "rb");
    if (!f) return 0;
    fseek(f, 0, SEEK_END);
    const long len = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *s = malloc((size_t)len + 1);
    if (!s || fread(s, 1, (size_t)len, f) != (size_t)len) {
        fclose(f);
        free(s);
        return 0;
    }
    fclose(f);
    s[len] = 0;
    snprintf(out, n, "%s/kr5-mujoco.urdf", dir);
    FILE *o = fopen(out, "w");
    const char *robot = strstr(s, "<robot"), *gt = robot ? strchr(robot, '>') : NULL;
    if (!o || !gt) {
        if (o) fclose(o);
        free(s);
        return 0;
    }
    char meshdir[1100];
    const char *slash = strrchr(urdf, '/');
    snprintf(meshdir, sizeof meshdir, "%.*s/meshes/", slash ? (int)(slash - urdf) : 1,
             slash ? urdf : ".");
    fwrite(s, 1, (size_t)(gt + 1 - s), o);
    fprintf(o, "\n<mujoco><compiler meshdir=\"%s\" discardvisual=\"true\"/></mujoco>", meshdir);
    for (const char *p = gt + 1; *p; p++) {
        if (!strncmp(p, "filename=\"meshes/", 17)) {
            fputs("filename=\"", o);
            p += 16;
            continue;
        }
        fputc(*p, o);
    }
    fclose(o);
    free(s);
    return 1;
}

static mjModel *mujoco_model(const char *path)
{
    char err[1000] = "";
    mjModel *m = mj_loadXML(path, NULL, err, sizeof err);
    if (!m) {
        fprintf(stderr, "mj_loadXML(%s): %s\n", path, err);
        return NULL;
    }
    m->opt.disableflags |= mjDSBL_CONTACT | mjDSBL_LIMIT;
    m->opt.integrator = mjINT_RK4;
    return m;
}

/* MuJoCo's joint index of our joint k (by name). */
static int mj_joint(const mjModel *mm, const char *name)
{
    return mj_name2id(mm, mjOBJ_JOINT, name);
}

static double quat_dist(const double a[4], const double b[4])
{
    double dp = 0.0, dm = 0.0;
    for (int k = 0; k < 4; k++) {
        dp = fmax(dp, fabs(a[k] - b[k]));
        dm = fmax(dm, fabs(a[k] + b[k]));
    }
    return fmin(dp, dm);
}

/* Our reading of every moving body against MuJoCo's model. */
static void second_reading(const dyn_urdf *u, const mjModel *mm)
{
    double dpos = 0, dquat = 0, daxis = 0, dmass = 0, dcom = 0, dtens = 0, dinv = 0;
    int nbody = 0;
    for (size_t k = 0; k < dyn_urdf_njoints(u); k++) {
        const dyn_urdf_joint *j = dyn_urdf_joint_at(u, k);
        if (j->type == DYN_URDF_FIXED) continue;
        const dyn_urdf_link *c = dyn_urdf_link_at(u, j->child),
                            *p = dyn_urdf_link_at(u, j->parent);
        const int b = mj_name2id(mm, mjOBJ_BODY, c->name), jm = mj_joint(mm, j->name);
        EXPECT(b > 0 && jm >= 0);
        if (b <= 0 || jm < 0) continue;
        nbody++;
        /* the child's frame in its parent's body frame */
        dyn_urdf_frame f;
        const dyn_urdf_frame *pb = &p->in_body;
        double x[3];
        dyn_urdf_frame_point(pb, j->origin.pos, x);
        for (int i = 0; i < 3; i++) dpos = fmax(dpos, fabs(x[i] - mm->body_pos[3 * b + i]));
        /* quaternion product pb * origin */
        const double *a = pb->quat, *o = j->origin.quat;
        f.quat[0] = a[0] * o[0] - a[1] * o[1] - a[2] * o[2] - a[3] * o[3];
        f.quat[1] = a[0] * o[1] + a[1] * o[0] + a[2] * o[3] - a[3] * o[2];
        f.quat[2] = a[0] * o[2] - a[1] * o[3] + a[2] * o[0] + a[3] * o[1];
        f.quat[3] = a[0] * o[3] + a[1] * o[2] - a[2] * o[1] + a[3] * o[0];
        dquat = fmax(dquat, quat_dist(f.quat, mm->body_quat + 4 * b));
        for (int i = 0; i < 3; i++)
            daxis = fmax(daxis, fabs(j->axis[i] - mm->jnt_axis[3 * jm + i]));
        dyn_rigid r;
        dyn_urdf_body_mass(u, j->child, &r);
        dmass = fmax(dmass, fabs(r.mass - mm->body_mass[b]) / r.mass);
        for (int i = 0; i < 3; i++) dcom = fmax(dcom, fabs(r.com[i] - mm->body_ipos[3 * b + i]));
        /* MuJoCo's tensor R diag(I) R' (R from body_iquat) */
        double e[4], R[9], T[9], I[9] = {r.inertia3[0], r.inertia3[3], r.inertia3[5],
                                         r.inertia3[3], r.inertia3[1], r.inertia3[4],
                                         r.inertia3[5], r.inertia3[4], r.inertia3[2]};
        for (int i = 0; i < 4; i++) e[i] = mm->body_iquat[4 * b + i];
        mju_quat2Mat(R, e);   /* row-major */
        double tr = 0.0;
        for (int i = 0; i < 3; i++) {
            tr += mm->body_inertia[3 * b + i];
            for (int l = 0; l < 3; l++) {
                double s = 0.0;
                for (int q = 0; q < 3; q++)
                    s += R[3 * i + q] * mm->body_inertia[3 * b + q] * R[3 * l + q];
                T[3 * i + l] = s;
            }
        }
        double dt = 0.0;
        for (int i = 0; i < 9; i++) dt = fmax(dt, fabs(T[i] - I[i]) / tr);
        /* the invariants (trace, sum of principal minors, determinant) do
         * not depend on MuJoCo's rotation */
        const double *dm = mm->body_inertia + 3 * b, *t6 = r.inertia3;
        const double inv_m[3] = {dm[0] + dm[1] + dm[2],
                                 dm[0] * dm[1] + dm[1] * dm[2] + dm[2] * dm[0],
                                 dm[0] * dm[1] * dm[2]};
        const double inv_u[3] = {
            t6[0] + t6[1] + t6[2],
            t6[0] * t6[1] + t6[1] * t6[2] + t6[2] * t6[0] - t6[3] * t6[3] - t6[4] * t6[4] -
                t6[5] * t6[5],
            t6[0] * (t6[1] * t6[2] - t6[4] * t6[4]) - t6[3] * (t6[3] * t6[2] - t6[4] * t6[5]) +
                t6[5] * (t6[3] * t6[4] - t6[1] * t6[5])};
        for (int i = 0; i < 3; i++)
            dinv = fmax(dinv, fabs(inv_m[i] - inv_u[i]) / fabs(inv_u[i]));
        dtens = fmax(dtens, dt);
    }
    EXPECT_EQ_INT(nbody, 6);
    EXPECT_EQ_INT(mm->nbody, 7);
    fprintf(stderr, "second reading: frame positions %.2e m, quaternions %.2e, axes %.2e, "
            "masses %.2e, centres %.2e m, tensors %.2e of the trace, their invariants %.2e\n",
            dpos, dquat, daxis, dmass, dcom, dtens, dinv);
    EXPECT(dpos <= 1e-15);
    EXPECT(dquat <= 1e-15);
    EXPECT(daxis == 0.0);
    EXPECT(dmass <= 1e-15);
    EXPECT(dcom <= 1e-15);
    /* MuJoCo keeps principal values (good to 4e-13 against LAPACK's dsyevd
     * on the bicep) and a rotation: its eigenvectors are good to about the
     * square root of that (4.1e-7 on the bicep) */
    EXPECT(dtens <= 1e-6);
    EXPECT(dinv <= 1e-11);
}

static dyn_model *robot_model(const dyn_urdf *u, fx_ctx *ctx)
{
    dyn_model *m = NULL;
    if (dyn_model_create(&m, 3, ctx)) return NULL;
    const double g[3] = {0, 0, -9.81};
    dyn_set_gravity(m, g);
    dyn_urdf_opts o;
    dyn_urdf_opts_default(&o);
    double qu[NJ + 1] = {0};   /* URDF joint order: the fixed joint first */
    memcpy(qu + 1, q0, sizeof q0);
    o.q0 = qu;
    if (dyn_urdf_add(u, m, &o, NULL, ctx)) {
        fx_test_report(ctx, "dyn_urdf_add");
        fx_test_fails++;
        dyn_model_destroy(&m);
    }
    return m;
}

/* Free fall under gravity: the joint angles at 0.5 s (and every 0.05 s). */
#define NOUT 10
static void ours_fall(const dyn_urdf *u, double h, double q[NOUT][NJ], fx_ctx *ctx)
{
    dyn_model *m = robot_model(u, ctx);
    dyn_sim *s = NULL;
    dyn_opts o;
    dyn_opts_default(&o);
    o.h = h;
    o.rho_inf = 1.0;
    if (!m || dyn_sim_create(&s, m, &o, ctx)) {
        dyn_test_step_failed(ctx);
        dyn_model_destroy(&m);
        return;
    }
    size_t jid[NJ];
    for (int k = 0; k < NJ; k++) dyn_joint_find(m, dyn_urdf_joint_at(u, (size_t)k + 1)->name,
                                                &jid[k]);
    for (int i = 0; i < NOUT; i++) {
        const double t1 = 0.05 * (i + 1);
        while (dyn_sim_time(s) < t1 - 1e-12)
            if (dyn_sim_step(s, t1, ctx)) {
                dyn_test_step_failed(ctx);
                i = NOUT;
                break;
            }
        if (i < NOUT)
            for (int k = 0; k < NJ; k++) q[i][k] = dyn_joint_coord(s, jid[k]);
    }
    dyn_sim_destroy(&s);
    dyn_model_destroy(&m);
}

static void mujoco_fall(const mjModel *mm0, const dyn_urdf *u, double h, double q[NOUT][NJ])
{
    mjModel *mm = mj_copyModel(NULL, mm0);
    mm->opt.timestep = h;
    mjData *d = mj_makeData(mm);
    int adr[NJ];
    for (int k = 0; k < NJ; k++) {
        adr[k] = mm->jnt_qposadr[mj_joint(mm, dyn_urdf_joint_at(u, (size_t)k + 1)->name)];
        d->qpos[adr[k]] = q0[k];
    }
    const long per = lround(0.05 / h);
    for (int i = 0; i < NOUT; i++) {
        for (long n = 0; n < per; n++) mj_step(mm, d);
        for (int k = 0; k < NJ; k++) q[i][k] = d->qpos[adr[k]];
    }
    mj_deleteData(d);
    mj_deleteModel(mm);
}

static double max_diff(const double a[NOUT][NJ], const double b[NOUT][NJ])
{
    double e = 0.0;
    for (int i = 0; i < NOUT; i++)
        for (int k = 0; k < NJ; k++) e = fmax(e, fabs(a[i][k] - b[i][k]));
    return e;
}

static void free_fall(const dyn_urdf *u, const mjModel *mm, fx_ctx *ctx)
{
    static double qm[NOUT][NJ], qm2[NOUT][NJ], qa[NOUT][NJ], qb[NOUT][NJ];
    mujoco_fall(mm, u, 1e-4, qm);
    mujoco_fall(mm, u, 5e-5, qm2);
    const double conv = max_diff(qm, qm2);
    ours_fall(u, 1e-4, qa, ctx);
    ours_fall(u, 5e-5, qb, ctx);
    const double ea = max_diff(qa, qm2), eb = max_diff(qb, qm2);
    /* Richardson: the second-order error removed, what is left is the
     * models' difference (MuJoCo's inertia rotations, below) */
    double er = 0.0, moved = 0.0;
    for (int i = 0; i < NOUT; i++)
        for (int k = 0; k < NJ; k++)
            er = fmax(er, fabs((4.0 * qb[i][k] - qa[i][k]) / 3.0 - qm2[i][k]));
    for (int k = 0; k < NJ; k++) moved = fmax(moved, fabs(qm2[NOUT - 1][k] - q0[k]));
    fprintf(stderr, "fall 0.5 s: joints moved up to %.3f rad; MuJoCo RK4 h = 1e-4 vs 5e-5: "
            "%.2e rad; ours h = 1e-4: %.2e rad, h = 5e-5: %.2e rad (ratio %.2f), "
            "extrapolated %.2e rad\n", moved, conv, ea, eb, ea / eb, er);
    EXPECT(moved > 0.3);
    EXPECT(conv < 1e-9);
    EXPECT(eb < 1e-6);
}

/* Prescribed q_k(t) = q0_k + a_k sin(w_k t): drive torques against
 * mj_inverse at the same q, qd, qdd. */
static void inverse_dynamics(const dyn_urdf *u, const mjModel *mm0, fx_ctx *ctx)
{
    static const double amp[NJ] = {0.8, 0.5, -0.7, 1.0, 0.6, -1.2},
                        w[NJ] = {3.0, 4.0, 5.0, 6.0, 7.0, 8.0};
    dyn_model *m = robot_model(u, ctx);
    if (!m) return;
    size_t jid[NJ];
    for (int k = 0; k < NJ; k++) {
        char ex[128];
        dyn_joint_find(m, dyn_urdf_joint_at(u, (size_t)k + 1)->name, &jid[k]);
        snprintf(ex, sizeof ex, "%.17g + %.17g*sin(%.17g*t)", q0[k], amp[k], w[k]);
        EXPECT_OK(ctx, dyn_drive_motion(m, jid[k], ex, "test", ctx));
    }
    dyn_sim *s = NULL;
    dyn_opts o;
    dyn_opts_default(&o);
    o.h = 1e-3;
    if (dyn_sim_create(&s, m, &o, ctx)) {
        dyn_test_step_failed(ctx);
        dyn_model_destroy(&m);
        return;
    }
    mjModel *mm = mj_copyModel(NULL, mm0);
    mjData *d = mj_makeData(mm);
    double err[NJ] = {0}, peak[NJ] = {0};
    for (int i = 1; i <= 20; i++) {
        const double t1 = 0.025 * i;
        while (dyn_sim_time(s) < t1 - 1e-12)
            if (dyn_sim_step(s, t1, ctx)) {
                dyn_test_step_failed(ctx);
                goto done;
            }
        const double t = dyn_sim_time(s);
        for (int k = 0; k < NJ; k++) {
            const int jm = mj_joint(mm, dyn_urdf_joint_at(u, (size_t)k + 1)->name);
            const int qa = mm->jnt_qposadr[jm], va = mm->jnt_dofadr[jm];
            d->qpos[qa] = q0[k] + amp[k] * sin(w[k] * t);
            d->qvel[va] = amp[k] * w[k] * cos(w[k] * t);
            d->qacc[va] = -amp[k] * w[k] * w[k] * sin(w[k] * t);
        }
        mj_inverse(mm, d);
        for (int k = 0; k < NJ; k++) {
            const int jm = mj_joint(mm, dyn_urdf_joint_at(u, (size_t)k + 1)->name);
            const double ref = d->qfrc_inverse[mm->jnt_dofadr[jm]];
            err[k] = fmax(err[k], fabs(dyn_joint_torque(s, jid[k]) - ref));
            peak[k] = fmax(peak[k], fabs(ref));
        }
    }
    double worst = 0.0;
    for (int k = 0; k < NJ; k++) {
        fprintf(stderr, "inverse dynamics: joint %s peak %.4g N m, error %.2e N m (%.2e)\n",
                dyn_urdf_joint_at(u, (size_t)k + 1)->name, peak[k], err[k], err[k] / peak[k]);
        worst = fmax(worst, err[k] / peak[k]);
    }
    EXPECT(worst < 1e-6);
done:
    mj_deleteData(d);
    mj_deleteModel(mm);
    dyn_sim_destroy(&s);
    dyn_model_destroy(&m);
}

/* The same motion from a study file (robot: {urdf: ...}, pose:, tool:):
 * the tool point (palm frame plus an offset) against MuJoCo's forward
 * kinematics, the drive torques against mj_inverse, and the deviation
 * channel of the rigid robot (zero). */
static void study_file(const char *urdf, const char *dir, const mjModel *mm0, fx_ctx *ctx)
{
    static const double amp[NJ] = {0.8, 0.5, -0.7, 1.0, 0.6, -1.2},
                        w[NJ] = {3.0, 4.0, 5.0, 6.0, 7.0, 8.0}, off[3] = {0.05, 0.01, -0.02};
    static const char *const names[NJ] = {"shoulder_yaw", "shoulder_pitch", "elbow_pitch",
                                          "elbow_roll", "wrist_pitch", "wrist_roll"};
    char path[1200], text[4096];
    snprintf(path, sizeof path, "%s/kr5.yaml", dir);
    int n = snprintf(text, sizeof text, "dim: 3\nrobot:\n  urdf: \"%s\"\n  pose: {", urdf);
    for (int k = 0; k < NJ; k++)
        n += snprintf(text + n, sizeof text - (size_t)n, "%s%s: %.17g", k ? ", " : "", names[k],
                      q0[k]);
    n += snprintf(text + n, sizeof text - (size_t)n, "}\n  tool: {link: palm, offset: [%g, %g, "
                  "%g]}\ngravity: [0, 0, -9.81]\ndrivers:\n", off[0], off[1], off[2]);
    for (int k = 0; k < NJ; k++)
        n += snprintf(text + n, sizeof text - (size_t)n, "  - {joint: %s, motion: \"%.17g + "
                      "%.17g*sin(%.17g*t)\"}\n", names[k], q0[k], amp[k], w[k]);
    snprintf(text + n, sizeof text - (size_t)n, "analysis: {t_end: 0.5, step: 1.0e-3}\n"
             "outputs: {channels: [deviation palm.tool]}\n");
    FILE *f = fopen(path, "w");
    if (f) {
        fputs(text, f);
        fclose(f);
    }
    dyn_study *st = NULL;
    EXPECT_OK(ctx, dyn_study_read(path, &st, ctx));
    if (!st) return;
    dyn_model *m = dyn_study_model(st);
    size_t jid[NJ], tool;
    for (int k = 0; k < NJ; k++) EXPECT(dyn_joint_find(m, names[k], &jid[k]));
    EXPECT(dyn_point_find(m, "palm.tool", &tool));
    dyn_sim *s = NULL;
    EXPECT_OK(ctx, dyn_sim_create(&s, m, dyn_study_opts(st), ctx));
    mjModel *mm = mj_copyModel(NULL, mm0);
    mjData *d = mj_makeData(mm);
    const int palm = mj_name2id(mm, mjOBJ_BODY, "palm");
    double etool = 0.0, etau = 0.0, peak = 0.0;
    for (int i = 0; s && i <= 10; i++) {
        const double t1 = 0.05 * i;
        while (dyn_sim_time(s) < t1 - 1e-12)
            if (dyn_sim_step(s, t1, ctx)) {
                dyn_test_step_failed(ctx);
                i = 11;
                break;
            }
        const double t = dyn_sim_time(s);
        for (int k = 0; k < NJ; k++) {
            const int jm = mj_joint(mm, names[k]);
            d->qpos[mm->jnt_qposadr[jm]] = q0[k] + amp[k] * sin(w[k] * t);
            d->qvel[mm->jnt_dofadr[jm]] = amp[k] * w[k] * cos(w[k] * t);
            d->qacc[mm->jnt_dofadr[jm]] = -amp[k] * w[k] * w[k] * sin(w[k] * t);
        }
        mj_inverse(mm, d);   /* also the forward kinematics: xpos, xmat */
        double x[3], y[3];
        dyn_point_position(s, tool, x);
        for (int a = 0; a < 3; a++) {
            y[a] = d->xpos[3 * palm + a];
            for (int b = 0; b < 3; b++) y[a] += d->xmat[9 * palm + 3 * a + b] * off[b];
            etool = fmax(etool, fabs(x[a] - y[a]));
        }
        for (int k = 0; k < NJ; k++) {
            const double ref = d->qfrc_inverse[mm->jnt_dofadr[mj_joint(mm, names[k])]];
            etau = fmax(etau, fabs(dyn_joint_torque(s, jid[k]) - ref));
            peak = fmax(peak, fabs(ref));
        }
    }
    fprintf(stderr, "study file: tool point against MuJoCo's kinematics %.2e m, torques %.2e "
            "of the peak %.3g N m\n", etool, etau / peak, peak);
    EXPECT(etool < 1e-12);
    EXPECT(etau < 1e-6 * peak);
    mj_deleteData(d);
    mj_deleteModel(mm);
    dyn_sim_destroy(&s);
    /* the rigid robot's tool deviates from itself by round-off only */
    char out[1200];
    snprintf(out, sizeof out, "%s/kr5-out", dir);
    dyn_run_info info;
    EXPECT_OK(ctx, dyn_study_run(st, out, &info, ctx));
    for (size_t c = 0; c < info.nchannels; c++)
        if (strstr(info.ch[c].name, "palm.tool.dev")) {
            fprintf(stderr, "study file: deviation of the rigid robot's tool %.2e m\n",
                    info.ch[c].peak);
            EXPECT(info.ch[c].peak < 1e-12);
        }
    dyn_study_destroy(&st);
}

int main(int argc, char **argv)
{
    if (argc < 3) {
        fprintf(stderr, "usage: %s KR5.urdf SCRATCH_DIR\n", argv[0]);
        return 2;
    }
    fx_ctx *ctx = fx_ctx_create();
    dyn_urdf *u = NULL;
    char copy[1200];
    mkdir(argv[2], 0777);
    EXPECT(mujoco_copy(argv[1], argv[2], copy, sizeof copy));
    mjModel *mm = mujoco_model(copy);
    EXPECT(mm != NULL);
    EXPECT_OK(ctx, dyn_urdf_read(argv[1], 0, NULL, &u, ctx));
    if (u && mm) {
        EXPECT_EQ_INT(dyn_urdf_njoints(u), 7);
        second_reading(u, mm);
        free_fall(u, mm, ctx);
        inverse_dynamics(u, mm, ctx);
        study_file(argv[1], argv[2], mm, ctx);
    }
    if (mm) mj_deleteModel(mm);
    dyn_urdf_destroy(&u);
    fx_ctx_destroy(&ctx);
    return fx_test_done("dyn_urdf_mujoco");
}
