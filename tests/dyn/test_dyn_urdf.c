/* The URDF reader (src/dyn/dyn_urdf.c) on small robots written here:
 *   - tree order from a file that lists the links child first, rpy frames
 *     against Rz(yaw) Ry(pitch) Rx(roll) multiplied out in the test, an
 *     inertial origin with rpy (tensor turned), a link fixed to its parent
 *     merged (mass, centre and tensor by the parallel-axis theorem, by
 *     hand), package:// and relative mesh paths;
 *   - a slider on a vertical prismatic joint with <dynamics damping> under
 *     gravity against m s'' = -m g - c s' in closed form;
 *   - bad files: each error names the file, the line and the element. */
#include <unistd.h>

#include "dyn_test_util.h"

static char dir[256];

static void write_file(const char *name, const char *text, char *path, size_t n)
{
    snprintf(path, n, "%s/%s", dir, name);
    FILE *f = fopen(path, "w");
    if (f) {
        fputs(text, f);
        fclose(f);
    }
}

static const char robot[] =
    "<?xml version=\"1.0\"?>\n"
    "<robot name=\"two\">\n"                                                   /* 2 */
    "  <material name=\"grey\"><color rgba=\"0.5 0.5 0.5 1\"/></material>\n"
    "  <link name=\"l2\">\n"
    "    <inertial><mass value=\"2\"/><origin xyz=\"0 0 -0.1\"/>\n"
    "      <inertia ixx=\"0.02\" iyy=\"0.02\" izz=\"0.01\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/>"
    "</inertial>\n"
    "    <visual><geometry><mesh filename=\"package://kr/meshes/l2.stl\" scale=\"0.001 "
    "0.001 0.001\"/></geometry></visual>\n"
    "  </link>\n"
    "  <joint name=\"j2\" type=\"prismatic\">\n"
    "    <parent link=\"l1\"/><child link=\"l2\"/>\n"
    "    <origin xyz=\"0.3 0 0\" rpy=\"0 0 0\"/><axis xyz=\"0 0 2\"/>\n"
    "    <limit lower=\"-1\" upper=\"1\" effort=\"100\" velocity=\"2\"/>\n"
    "    <dynamics damping=\"3\" friction=\"0\"/>\n"
    "  </joint>\n"
    "  <link name=\"flange\">\n"
    "    <inertial><origin xyz=\"0.1 0 0\"/><mass value=\"0.5\"/>\n"
    "      <inertia ixx=\"0.001\" iyy=\"0.002\" izz=\"0.003\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/>"
    "</inertial>\n"
    "  </link>\n"
    "  <joint name=\"weld\" type=\"fixed\">\n"
    "    <parent link=\"l1\"/><child link=\"flange\"/><origin xyz=\"0 0.2 0\" "
    "rpy=\"0 0 1.5707963267948966\"/>\n"
    "  </joint>\n"
    "  <link name=\"l1\">\n"
    "    <inertial><origin xyz=\"0.05 0 0\" rpy=\"0.3 -0.2 0.7\"/><mass value=\"1.5\"/>\n"
    "      <inertia ixx=\"0.02\" iyy=\"0.03\" izz=\"0.04\" ixy=\"0.001\" ixz=\"-0.002\" "
    "iyz=\"0.0005\"/></inertial>\n"
    "    <collision><origin xyz=\"0 0 0.01\"/><geometry><mesh filename=\"meshes/l1.stl\"/>"
    "</geometry></collision>\n"
    "  </link>\n"
    "  <link name=\"base\"/>\n"
    "  <joint name=\"j1\" type=\"continuous\">\n"
    "    <parent link=\"base\"/><child link=\"l1\"/>\n"
    "    <origin xyz=\"0 0 0.5\" rpy=\"0.1 0.2 0.3\"/><axis xyz=\"0 0 1\"/>\n"
    "  </joint>\n"
    "  <gazebo reference=\"l1\"/>\n"
    "</robot>\n";

/* Rz(c) Ry(b) Rx(a), column-major. */
static void rpy_matrix(double a, double b, double c, double R[9])
{
    const double Rx[9] = {1, 0, 0, 0, cos(a), sin(a), 0, -sin(a), cos(a)};
    const double Ry[9] = {cos(b), 0, -sin(b), 0, 1, 0, sin(b), 0, cos(b)};
    const double Rz[9] = {cos(c), sin(c), 0, -sin(c), cos(c), 0, 0, 0, 1};
    double T[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            T[i + 3 * j] = 0.0;
            for (int k = 0; k < 3; k++) T[i + 3 * j] += Ry[i + 3 * k] * Rx[k + 3 * j];
        }
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            R[i + 3 * j] = 0.0;
            for (int k = 0; k < 3; k++) R[i + 3 * j] += Rz[i + 3 * k] * T[k + 3 * j];
        }
}

static void quat_matrix(const double e[4], double R[9])
{
    const double w = e[0], x = e[1], y = e[2], z = e[3];
    R[0] = 1 - 2 * (y * y + z * z); R[3] = 2 * (x * y - w * z); R[6] = 2 * (x * z + w * y);
    R[1] = 2 * (x * y + w * z); R[4] = 1 - 2 * (x * x + z * z); R[7] = 2 * (y * z - w * x);
    R[2] = 2 * (x * z - w * y); R[5] = 2 * (y * z + w * x); R[8] = 1 - 2 * (x * x + y * y);
}

static void good_robot(fx_ctx *ctx)
{
    char path[512];
    write_file("two.urdf", robot, path, sizeof path);
    const char *pkg[] = {"kr=/opt/kr5"};
    dyn_urdf *u = NULL;
    EXPECT_OK(ctx, dyn_urdf_read(path, 1, pkg, &u, ctx));
    if (!u) return;
    EXPECT(!strcmp(dyn_urdf_name(u), "two"));
    EXPECT_EQ_INT(dyn_urdf_nlinks(u), 4);
    EXPECT_EQ_INT(dyn_urdf_njoints(u), 3);
    /* tree order: base, l1, then l1's children in file order (l2, flange) */
    static const char *const order[4] = {"base", "l1", "l2", "flange"};
    for (size_t i = 0; i < 4; i++) EXPECT(!strcmp(dyn_urdf_link_at(u, i)->name, order[i]));
    const dyn_urdf_joint *j1 = dyn_urdf_joint_at(u, 0), *j2 = dyn_urdf_joint_at(u, 1);
    EXPECT(!strcmp(j1->name, "j1") && j1->type == DYN_URDF_CONTINUOUS && !j1->has_limit);
    EXPECT(!strcmp(j2->name, "j2") && j2->type == DYN_URDF_PRISMATIC && j2->has_limit);
    EXPECT_NEAR(j2->axis[2], 1.0, 0, 0);
    EXPECT_NEAR(j2->damping, 3.0, 0, 0);
    EXPECT_NEAR(j2->effort, 100.0, 0, 0);
    EXPECT_EQ_INT(j1->line, 28);
    /* rpy against the matrix product */
    double R[9], Q[9];
    rpy_matrix(0.1, 0.2, 0.3, R);
    quat_matrix(j1->origin.quat, Q);
    double d = 0.0;
    for (int i = 0; i < 9; i++) d = fmax(d, fabs(R[i] - Q[i]));
    EXPECT(d < 1e-15);
    /* l1's tensor turned by its inertial rpy: R I R' */
    const dyn_urdf_link *l1 = dyn_urdf_link_at(u, 1);
    rpy_matrix(0.3, -0.2, 0.7, R);
    const double I0[9] = {0.02, 0.001, -0.002, 0.001, 0.03, 0.0005, -0.002, 0.0005, 0.04};
    double RI[9], RIR[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            RI[i + 3 * j] = 0.0;
            for (int k = 0; k < 3; k++) RI[i + 3 * j] += R[i + 3 * k] * I0[k + 3 * j];
        }
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            RIR[i + 3 * j] = 0.0;
            for (int k = 0; k < 3; k++) RIR[i + 3 * j] += RI[i + 3 * k] * R[j + 3 * k];
        }
    const int ix[6][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {1, 2}, {2, 0}};
    for (int k = 0; k < 6; k++)
        EXPECT_NEAR(l1->inertia[k], RIR[ix[k][0] + 3 * ix[k][1]], 0, 1e-17);
    /* mesh paths */
    EXPECT(!strcmp(dyn_urdf_link_at(u, 2)->mesh, "/opt/kr5/meshes/l2.stl"));
    EXPECT_NEAR(dyn_urdf_link_at(u, 2)->mesh_scale[1], 0.001, 0, 0);
    char want[600];
    snprintf(want, sizeof want, "%s/meshes/l1.stl", dir);
    EXPECT(!strcmp(l1->mesh, want));
    EXPECT_NEAR(l1->mesh_frame.pos[2], 0.01, 0, 0);
    EXPECT(dyn_urdf_link_at(u, 0)->mesh == NULL);
    const char *mp = NULL;
    EXPECT_OK(ctx, dyn_urdf_link_mesh(u, 1, &mp, ctx));
    EXPECT(mp == l1->mesh);
    EXPECT(dyn_urdf_link_mesh(u, 0, &mp, ctx) == FX_EINVAL);
    char buf[1400];
    EXPECT_STR_CONTAINS(fx_status_format(fx_ctx_status(ctx), buf, sizeof buf), "two.urdf:27:");
    fx_ctx_clear(ctx);
    dyn_urdf_destroy(&u);
    /* without the package: read, and the mesh refused when it is needed */
    EXPECT_OK(ctx, dyn_urdf_read(path, 0, NULL, &u, ctx));
    if (!u) return;
    EXPECT(dyn_urdf_link_mesh(u, 2, &mp, ctx) == FX_EINVAL);
    fx_status_format(fx_ctx_status(ctx), buf, sizeof buf);
    EXPECT_STR_CONTAINS(buf, "two.urdf:7:");
    EXPECT_STR_CONTAINS(buf, "package 'kr' is not known (give --package kr=DIR)");
    fx_ctx_clear(ctx);
    /* the flange is merged into l1: by hand, the flange's centre in l1 is
     * (0, 0.2, 0) + Rz(pi/2) (0.1, 0, 0) = (0, 0.3, 0), its tensor turned by
     * Rz(pi/2): diag(0.002, 0.001, 0.003) */
    const dyn_urdf_link *fl = dyn_urdf_link_at(u, 3);
    EXPECT_EQ_INT(fl->body, 1);
    EXPECT_EQ_INT(dyn_urdf_link_at(u, 2)->body, 2);
    dyn_rigid r;
    dyn_urdf_body_mass(u, 1, &r);
    EXPECT_NEAR(r.mass, 2.0, 1e-15, 0);
    const double c[3] = {(1.5 * 0.05 + 0.5 * 0.0) / 2, (0.5 * 0.3) / 2, 0.0};
    for (int k = 0; k < 3; k++) EXPECT_NEAR(r.com[k], c[k], 0, 1e-16);
    const double a[3] = {0.05 - c[0], -c[1], 0}, b[3] = {-c[0], 0.3 - c[1], 0};
    const double If[9] = {0.002, 0, 0, 0, 0.001, 0, 0, 0, 0.003};
    for (int k = 0; k < 6; k++) {
        const int p = ix[k][0], q = ix[k][1];
        const double dpq = p == q;
        const double want_t = RIR[p + 3 * q] + If[p + 3 * q] +
                              1.5 * ((a[0] * a[0] + a[1] * a[1]) * dpq - a[p] * a[q]) +
                              0.5 * ((b[0] * b[0] + b[1] * b[1]) * dpq - b[p] * b[q]);
        EXPECT_NEAR(r.inertia3[k], want_t, 0, 1e-16);
    }
    dyn_urdf_destroy(&u);
}

/* The slider: l2 (2 kg, with l1 held by a motion) on j2 along global z,
 * damping 3 N s/m: s(t) = s0 - g t / k + g (1 - exp(-k t)) / k^2, k = c / m. */
static void damped_slider(fx_ctx *ctx)
{
    char path[512];
    write_file("two.urdf", robot, path, sizeof path);
    const char *pkg[] = {"kr=/opt/kr5"};
    dyn_urdf *u = NULL;
    dyn_model *m = NULL;
    dyn_sim *s = NULL;
    EXPECT_OK(ctx, dyn_urdf_read(path, 1, pkg, &u, ctx));
    EXPECT_OK(ctx, dyn_model_create(&m, 3, ctx));
    if (!u || !m) goto done;
    /* j1 tilted by its origin rpy: hold it, and put gravity along the
     * slider's axis (the joint frame's z turned by rpy 0.1 0.2 0.3) */
    double R[9];
    rpy_matrix(0.1, 0.2, 0.3, R);
    const double g = 9.81, gv[3] = {-g * R[6], -g * R[7], -g * R[8]};
    dyn_set_gravity(m, gv);
    dyn_urdf_opts o;
    dyn_urdf_opts_default(&o);
    const double q0[3] = {0.0, 0.25, 0.0};
    o.q0 = q0;
    EXPECT_OK(ctx, dyn_urdf_add(u, m, &o, NULL, ctx));
    size_t jj1, jj2, body;
    EXPECT(dyn_joint_find(m, "j1", &jj1) && dyn_joint_find(m, "j2", &jj2));
    EXPECT(dyn_body_find(m, "l1", &body) && !dyn_body_find(m, "flange", NULL));
    EXPECT_OK(ctx, dyn_drive_motion(m, jj1, "0", "test", ctx));
    dyn_opts so;
    dyn_opts_default(&so);
    so.h = 1e-3;
    EXPECT_OK(ctx, dyn_sim_create(&s, m, &so, ctx));
    if (!s) goto done;
    EXPECT_NEAR(dyn_joint_coord(s, jj2), 0.25, 0, 1e-14);
    const double k = 3.0 / 2.0;
    double err = 0.0;
    while (dyn_sim_time(s) < 1.0 - 1e-12) {
        if (dyn_sim_step(s, 1.0, ctx)) {
            dyn_test_step_failed(ctx);
            break;
        }
        const double t = dyn_sim_time(s);
        const double want = 0.25 - g * t / k + g * (1 - exp(-k * t)) / (k * k);
        err = fmax(err, fabs(dyn_joint_coord(s, jj2) - want));
    }
    fprintf(stderr, "damped slider: 1 s, error %.2e m (travel %.3f m)\n", err,
            dyn_joint_coord(s, jj2) - 0.25);
    EXPECT(err < 2e-6);
done:
    dyn_sim_destroy(&s);
    dyn_model_destroy(&m);
    dyn_urdf_destroy(&u);
}

/* A bad file: the message names the file, the line and the element. */
static void bad(fx_ctx *ctx, const char *text, long line, const char *elem, const char *what)
{
    char path[512], buf[1400];
    write_file("bad.urdf", text, path, sizeof path);
    dyn_urdf *u = NULL;
    const char *pkg[] = {"kr=/opt"};
    fx_code rc = dyn_urdf_read(path, 1, pkg, &u, ctx);
    EXPECT(rc != FX_OK && u == NULL);
    fx_status_format(fx_ctx_status(ctx), buf, sizeof buf);
    char want[600];
    snprintf(want, sizeof want, "bad.urdf:%ld:", line);
    EXPECT_STR_CONTAINS(buf, want);
    EXPECT_STR_CONTAINS(buf, elem);
    EXPECT_STR_CONTAINS(buf, what);
    fx_ctx_clear(ctx);
}

#define HEAD "<robot name=\"r\">\n<link name=\"a\"/>\n"
#define LB "<link name=\"b\"><inertial><mass value=\"1\"/><inertia ixx=\"1\" iyy=\"1\" " \
           "izz=\"1\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>\n"

static void bad_files(fx_ctx *ctx)
{
    bad(ctx, "<robot name=\"r\">\n<link name=\"a\">\n</robot>\n", 4, "", "XML");
    bad(ctx, "<?xml version=\"1.0\"?>\n<model/>\n", 2, "<model>", "<robot>");
    bad(ctx, HEAD "<link name=\"b\">\n<inertial><mass value=\"1\"/></inertial>\n</link>\n"
        "</robot>\n", 4, "<inertial>", "<inertia");
    bad(ctx, HEAD "<link name=\"b\"><inertial>\n<mass value=\"x1\"/>\n<inertia ixx=\"1\" "
        "iyy=\"1\" izz=\"1\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>\n</robot>\n", 4,
        "<mass>", "value: expected 1 number, got 'x1'");
    bad(ctx, HEAD "<link name=\"b\"><inertial><mass value=\"1\"/>\n<inertia ixx=\"1\" "
        "iyy=\"1\" izz=\"3\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>\n</robot>\n", 4,
        "<inertia>", "triangle inequality");
    bad(ctx, HEAD "<link name=\"b\"><inertial><mass value=\"1\"/>\n<inertia ixx=\"1\" "
        "iyy=\"1\" izz=\"1\" ixy=\"1.2\" ixz=\"0\" iyz=\"0\"/></inertial></link>\n</robot>\n",
        4, "<inertia>", "not positive semi-definite");
    bad(ctx, HEAD LB "<joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child "
        "link=\"b\"/>\n<origin xyz=\"0 0\"/><limit effort=\"1\" velocity=\"1\"/></joint>\n"
        "</robot>\n", 5, "<origin>", "xyz: expected 3 numbers, got '0 0'");
    bad(ctx, HEAD LB "<joint name=\"j\" type=\"floating\">\n<parent link=\"a\"/><child "
        "link=\"b\"/></joint>\n</robot>\n", 4, "<joint>", "type 'floating'");
    bad(ctx, HEAD LB "<joint name=\"j\" type=\"fixed\">\n<parent link=\"a\"/>\n<child "
        "link=\"c\"/></joint>\n</robot>\n", 6, "<child>", "link 'c' is not defined");
    bad(ctx, HEAD LB "<joint name=\"j\" type=\"revolute\">\n<parent link=\"a\"/><child "
        "link=\"b\"/></joint>\n</robot>\n", 4, "<joint>", "needs <limit");
    bad(ctx, HEAD LB "<link name=\"c\"/>\n<joint name=\"j\" type=\"fixed\">\n<parent "
        "link=\"a\"/><child link=\"b\"/></joint>\n</robot>\n", 4, "<link>", "both roots");
    bad(ctx, HEAD LB "<joint name=\"j\" type=\"fixed\"><parent link=\"a\"/><child "
        "link=\"b\"/></joint>\n<joint name=\"k\" type=\"fixed\"><parent link=\"b\"/><child "
        "link=\"b\"/></joint>\n</robot>\n", 5, "<joint>", "parent is the child");
    bad(ctx, HEAD LB "<link name=\"b\"/>\n</robot>\n", 4, "<link>", "defined twice");
    bad(ctx, HEAD LB "<joint name=\"j\" type=\"continuous\"><parent link=\"a\"/><child "
        "link=\"b\"/>\n<mimic joint=\"x\"/></joint>\n</robot>\n", 5, "<mimic>", "mimic");
    bad(ctx, HEAD LB "<joint name=\"j\" type=\"continuous\"><parent link=\"a\"/><child "
        "link=\"b\"/>\n<axis xyz=\"0 0 0\"/></joint>\n</robot>\n", 5, "<axis>", "axis is zero");
    bad(ctx, HEAD "<link>\n</link>\n</robot>\n", 3, "<link>", "expected a name attribute");
    /* a missing file */
    dyn_urdf *u = NULL;
    EXPECT(dyn_urdf_read("/nonexistent/x.urdf", 0, NULL, &u, ctx) != FX_OK);
    char buf[1400];
    EXPECT_STR_CONTAINS(fx_status_format(fx_ctx_status(ctx), buf, sizeof buf),
                        "/nonexistent/x.urdf");
    fx_ctx_clear(ctx);
    const char *badpkg[] = {"nodir"};
    EXPECT(dyn_urdf_read("/nonexistent/x.urdf", 1, badpkg, &u, ctx) == FX_EINVAL);
    fx_ctx_clear(ctx);
}

/* Study files with robot: errors name the study (or the URDF) file, the
 * line and what was expected. */
static void bad_study(fx_ctx *ctx, const char *text, const char *file_line, const char *what)
{
    char path[512], buf[1400];
    write_file("study.yaml", text, path, sizeof path);
    dyn_study *st = NULL;
    EXPECT(dyn_study_read(path, &st, ctx) != FX_OK && st == NULL);
    fx_status_format(fx_ctx_status(ctx), buf, sizeof buf);
    EXPECT_STR_CONTAINS(buf, file_line);
    EXPECT_STR_CONTAINS(buf, what);
    fx_ctx_clear(ctx);
    dyn_study_destroy(&st);
}

static void study_files(fx_ctx *ctx)
{
    char path[512];
    write_file("two.urdf", robot, path, sizeof path);
    write_file("bad.urdf", HEAD "<link name=\"b\">\n<inertial/></link>\n</robot>\n", path,
               sizeof path);
    /* a good one: the tool point on l1's body through the merged flange */
    write_file("study.yaml", "dim: 3\nrobot:\n  urdf: two.urdf\n  packages: {kr: kr5}\n"
               "  pose: {j2: 0.1}\n  tool: {link: flange, offset: [0.1, 0, 0]}\n"
               "drivers: [{joint: j2, motion: \"0.1\"}]\n"
               "analysis: {t_end: 0.01, step: 1.0e-3}\n", path, sizeof path);
    dyn_study *st = NULL;
    EXPECT_OK(ctx, dyn_study_read(path, &st, ctx));
    size_t tp;
    if (st) {
        dyn_model *m = dyn_study_model(st);
        EXPECT(dyn_point_find(m, "l1.tool", &tp));
        dyn_sim *s = NULL;
        EXPECT_OK(ctx, dyn_sim_create(&s, m, dyn_study_opts(st), ctx));
        if (s) {
            /* flange frame (0, 0.2, 0) turned pi/2 about z in l1: the offset
             * (0.1, 0, 0) is (0, 0.3, 0) in l1, l1 at (0, 0, 0.5) turned by
             * rpy 0.1 0.2 0.3 */
            double R[9], x[3];
            rpy_matrix(0.1, 0.2, 0.3, R);
            dyn_point_position(s, tp, x);
            for (int k = 0; k < 3; k++)
                EXPECT_NEAR(x[k], (k == 2 ? 0.5 : 0.0) + 0.3 * R[k + 3], 0, 1e-15);
            size_t j2;
            EXPECT(dyn_joint_find(m, "j2", &j2));
            EXPECT_NEAR(dyn_joint_coord(s, j2), 0.1, 0, 1e-15);
        }
        dyn_sim_destroy(&s);
    }
    dyn_study_destroy(&st);
    bad_study(ctx, "robot: {urdf: two.urdf}\nanalysis: {t_end: 1, step: 0.1}\n",
              "study.yaml:1:", "needs a spatial study");
    bad_study(ctx, "dim: 3\nrobot:\n  urdf: two.urdf\n  pose: {weld: 0.1}\n"
              "analysis: {t_end: 1, step: 0.1}\n", "study.yaml:4:",
              "'weld' is not a moving joint");
    bad_study(ctx, "dim: 3\nrobot:\n  urdf: two.urdf\n  tool: {link: base}\n"
              "analysis: {t_end: 1, step: 0.1}\n", "study.yaml:4:",
              "'base' is not a moving link");
    bad_study(ctx, "dim: 3\nrobot:\n  urdf: two.urdf\n  tol: {link: l1}\n"
              "analysis: {t_end: 1, step: 0.1}\n", "study.yaml:4:", "unknown key 'tol'");
    bad_study(ctx, "dim: 3\nrobot: {urdf: bad.urdf}\nanalysis: {t_end: 1, step: 0.1}\n",
              "bad.urdf:4:", "<inertial>");
    bad_study(ctx, "dim: 3\nrobot: {urdf: nosuch.urdf}\nanalysis: {t_end: 1, step: 0.1}\n",
              "nosuch.urdf", "cannot open");
    bad_study(ctx, "dim: 3\nrobot: {urdf: two.urdf}\narm: {dh: [[0, 0, 0, 0]], links: "
              "[{name: a, mass: 1}]}\nanalysis: {t_end: 1, step: 0.1}\n", "study.yaml:2:",
              "either arm: or robot:");
    bad_study(ctx, "dim: 3\nrobot: {urdf: two.urdf}\nanalysis: {t_end: 1, step: 0.1}\n"
              "outputs: {channels: [deviation ground.j1]}\n", "study.yaml:4:",
              "moving link of the robot");
}

int main(void)
{
    fx_ctx *ctx = fx_ctx_create();
    if (!fx_test_mkdtemp(dir, sizeof dir, "test_dyn_urdf")) return 1;
    good_robot(ctx);
    damped_slider(ctx);
    bad_files(ctx);
    study_files(ctx);
    fx_test_rmtree(dir);
    fx_ctx_destroy(&ctx);
    return fx_test_done("dyn_urdf");
}
