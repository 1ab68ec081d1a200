/* STL surfaces (src/fe/fe_stl.c):
 *   - a cube written here (ASCII and binary, scaled): volume, centre and
 *     inertia against the closed forms;
 *   - refusals: a missing triangle (an open surface), a flipped triangle,
 *     the whole cube inside out, a file that is no STL;
 *   - with Debian's dart-doc: the KUKA KR5 link meshes, base_link and
 *     shoulder refused (open), the others closed with volumes 1/1000 of
 *     the URDF masses to the tessellation (the URDF's masses are the CAD
 *     solids' at 1000 kg/m^3);
 *   - with gmsh (argv[1]): the bicep meshed into tet10 (the STL as its
 *     surface), the consistent mass matrix's mass, centre and inertia
 *     (rigid fields through M) against the STL's, computed without
 *     elements. */
#include <stdint.h>
#include <unistd.h>

#include "flexcms/fe.h"
#include "flexcms/sparse.h"
#include "fx_test.h"

static char dir[256];

/* The unit cube's 12 triangles, counter-clockwise seen from outside. */
static const int cube_tri[12][3] = {
    {0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
    {2, 3, 7}, {2, 7, 6}, {1, 2, 6}, {1, 6, 5}, {0, 4, 7}, {0, 7, 3}};
static const double cube_v[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                                    {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};

/* skip: a triangle left out (-1 none); flip: one turned (-1 none, 12 all). */
static void write_cube(const char *path, int binary, double a, int skip, int flip)
{
    FILE *f = fopen(path, "wb");
    if (!f) return;
    int n = 0;
    for (int t = 0; t < 12; t++) n += t != skip;
    if (binary) {
        unsigned char head[84] = "binary cube";
        head[80] = (unsigned char)n;
        fwrite(head, 1, 84, f);
    } else {
        fputs("solid cube\n", f);
    }
    for (int t = 0; t < 12; t++) {
        if (t == skip) continue;
        int c[3] = {cube_tri[t][0], cube_tri[t][1], cube_tri[t][2]};
        if (flip == t || flip == 12) {
            const int s = c[1];
            c[1] = c[2];
            c[2] = s;
        }
        if (binary) {
            float x[12] = {0};
            for (int k = 0; k < 3; k++)
                for (int d = 0; d < 3; d++) x[3 + 3 * k + d] = (float)(a * cube_v[c[k]][d]);
            fwrite(x, sizeof(float), 12, f);   /* little-endian machine */
            fputc(0, f);
            fputc(0, f);
        } else {
            fputs(" facet normal 0 0 0\n  outer loop\n", f);
            for (int k = 0; k < 3; k++)
                fprintf(f, "   vertex %.17g %.17g %.17g\n", a * cube_v[c[k]][0],
                        a * cube_v[c[k]][1], a * cube_v[c[k]][2]);
            fputs("  endloop\n endfacet\n", f);
        }
    }
    if (!binary) fputs("endsolid cube\n", f);
    fclose(f);
}

static void cubes(fx_ctx *ctx)
{
    char path[512];
    fe_stl_props p;
    for (int binary = 0; binary < 2; binary++) {
        const double a = binary ? 2.0 : 1.0, s = binary ? 0.5 : 1.0;   /* scale */
        snprintf(path, sizeof path, "%s/cube%d.stl", dir, binary);
        write_cube(path, binary, a, -1, -1);
        EXPECT_OK(ctx, fe_stl_read(path, s, &p, ctx));
        const double e = a * s;   /* edge */
        EXPECT_EQ_INT(p.ntri, 12);
        EXPECT_NEAR(p.volume, e * e * e, 1e-15, 0);
        for (int k = 0; k < 3; k++) {
            EXPECT_NEAR(p.centre[k], 0.5 * e, 1e-15, 0);
            EXPECT_NEAR(p.inertia[k], e * e * e * (2 * e * e) / 12, 1e-14, 0);
            EXPECT_NEAR(p.inertia[3 + k], 0.0, 0, 1e-15);
            EXPECT_NEAR(p.hi[k] - p.lo[k], e, 1e-15, 0);
        }
    }
    char buf[1400];
    snprintf(path, sizeof path, "%s/open.stl", dir);
    write_cube(path, 0, 1.0, 5, -1);
    EXPECT(fe_stl_read(path, 1.0, &p, ctx) == FX_EPARSE);
    fx_status_format(fx_ctx_status(ctx), buf, sizeof buf);
    EXPECT_STR_CONTAINS(buf, "open.stl");
    EXPECT_STR_CONTAINS(buf, "not a closed surface: 3 of its edges");
    fx_ctx_clear(ctx);
    write_cube(path, 1, 1.0, -1, 7);
    EXPECT(fe_stl_read(path, 1.0, &p, ctx) == FX_EPARSE);
    EXPECT_STR_CONTAINS(fx_status_format(fx_ctx_status(ctx), buf, sizeof buf),
                        "not a closed surface: 3 of its edges");
    fx_ctx_clear(ctx);
    write_cube(path, 0, 1.0, -1, 12);
    EXPECT(fe_stl_read(path, 1.0, &p, ctx) == FX_EPARSE);
    EXPECT_STR_CONTAINS(fx_status_format(fx_ctx_status(ctx), buf, sizeof buf),
                        "face inwards");
    fx_ctx_clear(ctx);
    FILE *f = fopen(path, "w");
    if (f) {
        fputs("not an stl\n", f);
        fclose(f);
    }
    EXPECT(fe_stl_read(path, 1.0, &p, ctx) == FX_EPARSE);
    EXPECT_STR_CONTAINS(fx_status_format(fx_ctx_status(ctx), buf, sizeof buf),
                        "not an STL file");
    fx_ctx_clear(ctx);
}

#define KR5 "/usr/share/doc/dart/data/urdf/KR5/meshes/"

static void kr5(fx_ctx *ctx)
{
    static const struct { const char *name; double urdf_mass; } links[] = {
        {"bicep", 4.64974639735464}, {"elbow", 4.3593398708568},
        {"forearm", 2.06809715541017}, {"wrist", 0.328309098974388},
        {"palm", 0.0789494717998531}};
    char path[512], buf[1400];
    fe_stl_props p;
    const char *open[2] = {"base_link", "shoulder"};
    for (int i = 0; i < 2; i++) {
        snprintf(path, sizeof path, KR5 "%s.STL", open[i]);
        EXPECT(fe_stl_read(path, 1.0, &p, ctx) == FX_EPARSE);
        EXPECT_STR_CONTAINS(fx_status_format(fx_ctx_status(ctx), buf, sizeof buf),
                            "not a closed surface");
        fprintf(stderr, "%s\n", buf);
        fx_ctx_clear(ctx);
    }
    for (size_t i = 0; i < sizeof links / sizeof *links; i++) {
        snprintf(path, sizeof path, KR5 "%s.STL", links[i].name);
        EXPECT_OK(ctx, fe_stl_read(path, 1.0, &p, ctx));
        const double r = 1000.0 * p.volume / links[i].urdf_mass - 1.0;
        fprintf(stderr, "KR5 %s: %zu triangles, 1000 V / URDF mass - 1 = %.2e\n",
                links[i].name, p.ntri, r);
        EXPECT(fabs(r) < 6e-3);
    }
}

/* The bicep in tet10: the mass matrix's rigid-body properties. */
static void bicep_tet10(const char *gmsh, fx_ctx *ctx)
{
    char geo[600], msh[600], cmd[2000];
    snprintf(geo, sizeof geo, "%s/bicep.geo", dir);
    snprintf(msh, sizeof msh, "%s/bicep.msh", dir);
    FILE *f = fopen(geo, "w");
    if (!f) return;
    fprintf(f, "Merge \"" KR5 "bicep.STL\";\nSurface Loop(1) = {1};\nVolume(1) = {1};\n"
            "Physical Volume(\"LINK\") = {1};\nMesh.ElementOrder = 2;\n"
            "Mesh.CharacteristicLengthMax = 0.03;\n");
    fclose(f);
    snprintf(cmd, sizeof cmd, "'%s' -3 -format msh41 '%s' -o '%s' > /dev/null 2>&1", gmsh, geo,
             msh);
    EXPECT(system(cmd) == 0);
    const double rho = 2700.0;
    fe_group_assign as = {.elset = "LINK"};
    as.material = (fe_material){.name = "al", .E = 70e9, .nu = 0.33, .rho = rho};
    as.section = (fe_section){.name = "LINK", .kind = FE_SEC_SOLID};
    fe_read_opts ro = {.dim = 3, .assign = &as, .nassign = 1};
    fe_model *m = NULL;
    fe_system *s = NULL;
    fe_stl_props p;
    EXPECT_OK(ctx, fe_stl_read(KR5 "bicep.STL", 1.0, &p, ctx));
    EXPECT_OK(ctx, fe_model_read(msh, &ro, &m, ctx));
    fe_assemble_opts ao = {.mass = FE_MASS_CONSISTENT};
    if (m) EXPECT_OK(ctx, fe_assemble(m, &ao, &s, ctx));
    if (!s) {
        fe_model_destroy(&m);
        return;
    }
    /* fields: e_c (translation), x_a e_c; u' M v = int rho u.v */
    const size_t n = fe_system_ndof(s);
    double *F = calloc(6 * n, sizeof *F), *MF = calloc(6 * n, sizeof *MF);
    for (size_t i = 0; F && i < n; i++) {
        const int c = fe_system_dof_comp(s, i) - FE_UX;
        const double *x = fe_system_dof_xyz(s, i);
        if (c < 0 || c > 2) continue;
        F[i + n * (size_t)c] = 1.0;              /* columns 0..2: e_c        */
        for (int a = 0; a < 3; a++)              /* 3..5: x_a e_x            */
            F[i + n * (size_t)(3 + a)] = c == 0 ? x[a] : 0.0;
    }
    EXPECT_OK(ctx, fx_sparse_mult(fe_system_M(s), 0, 1.0, F, n, 0.0, MF, n, 6, ctx));
    double mass = 0.0, c1[3] = {0}, c2[9] = {0};
    for (size_t i = 0; i < n; i++) {
        mass += F[i] * MF[i];
        for (int a = 0; a < 3; a++) {
            c1[a] += F[i + n * (size_t)(3 + a)] * MF[i];   /* int rho x_a (e_x . e_x) */
            for (int b = 0; b < 3; b++)
                c2[a + 3 * b] += F[i + n * (size_t)(3 + a)] * MF[i + n * (size_t)(3 + b)];
        }
    }
    double cen[3], err_c = 0.0, err_i = 0.0;
    for (int a = 0; a < 3; a++) {
        cen[a] = c1[a] / mass;
        err_c = fmax(err_c, fabs(cen[a] - p.centre[a]));
    }
    double It[9];
    for (int a = 0; a < 9; a++) It[a] = c2[a] - mass * cen[a % 3] * cen[a / 3];
    const double tr = It[0] + It[4] + It[8];
    const double fe_t[6] = {tr - It[0], tr - It[4], tr - It[8], -It[1], -It[5], -It[2]};
    for (int k = 0; k < 6; k++)
        err_i = fmax(err_i, fabs(fe_t[k] - rho * p.inertia[k]) / (rho * p.inertia[0]));
    fprintf(stderr, "bicep tet10 (%zu DOFs): mass %.10g against rho V %.10g (%.1e), centre "
            "%.1e m, inertia %.1e of Ixx\n", n, mass, rho * p.volume,
            mass / (rho * p.volume) - 1, err_c, err_i);
    EXPECT_NEAR(mass, rho * p.volume, 1e-12, 0);
    EXPECT(err_c < 1e-12);
    EXPECT(err_i < 1e-11);
    free(F);
    free(MF);
    fe_system_destroy(&s, ctx);
    fe_model_destroy(&m);
}

int main(int argc, char **argv)
{
    fx_ctx *ctx = fx_ctx_create();
    if (!fx_test_mkdtemp(dir, sizeof dir, "test_fe_stl")) return 1;
    cubes(ctx);
    if (access(KR5 "bicep.STL", R_OK) == 0) {
        kr5(ctx);
        if (argc > 1) bicep_tet10(argv[1], ctx);
    }
    fx_test_rmtree(dir);
    fx_ctx_destroy(&ctx);
    return fx_test_done("fe_stl");
}
