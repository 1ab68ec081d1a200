/* The gmsh reader: small meshes written by gmsh 4.8.4 (data/quad.geo) in
 * the four encodings, physical groups as sets, and bad files: a table of
 * hand-made ASCII errors with their lines, and every truncation and a
 * corruption of every third byte of the binary files (errors with byte
 * offsets, no crash). */
#include <stdlib.h>
#include <string.h>

#include "flexcms/fe.h"
#include "bad_files.h"
#include "fx_test.h"

static char tmpdir[256];
static const char *const files[4] = {"quad_msh22.msh", "quad_msh22_bin.msh", "quad_msh41.msh",
                                     "quad_msh41_bin.msh"};

static char *slurp(const char *path, size_t *len)
{
    FILE *fp = fopen(path, "rb");
    if (!fp) return NULL;
    char *buf = malloc(1 << 16);
    *len = fread(buf, 1, (1 << 16) - 1, fp);
    buf[*len] = '\0';
    fclose(fp);
    return buf;
}

static void spill(const char *path, const char *buf, size_t len)
{
    FILE *fp = fopen(path, "wb");
    fwrite(buf, 1, len, fp);
    fclose(fp);
}

static int has(const long *ids, size_t n, long id)
{
    for (size_t i = 0; i < n; i++)
        if (ids[i] == id) return 1;
    return 0;
}

static void test_quad(fx_ctx *ctx)
{
    fe_model *ref = NULL;
    for (int f = 0; f < 4; f++) {
        char path[400];
        snprintf(path, sizeof path, "%s/%s", DATA_DIR, files[f]);
        fe_read_opts o = {.dim = 2, .mesh_only = 1};
        fe_model *m = NULL;
        EXPECT_OK(ctx, fe_model_read(path, &o, &m, ctx));
        if (!m) continue;
        EXPECT_EQ_INT(fe_model_dim(m), 2);
        EXPECT_EQ_INT(fe_model_nnodes(m), 6);
        /* msh 2 repeats each quad for the second group: still 2 elements. */
        EXPECT_EQ_INT(fe_model_nelements(m), 2);
        const double *x = fe_model_node_xyz(m, (size_t)fe_model_node_index(m, 5));
        EXPECT(x[0] == 0.9999999999973842 && x[1] == 0 && x[2] == 0);
        size_t n, n5, ne, nc;
        const long *plate = fe_model_elset(m, "plate", &n), *g5 = fe_model_elset(m, "5", &n5);
        EXPECT(plate && n == 2 && g5 && n5 == 2);
        if (plate && g5) EXPECT(plate[0] == g5[0] && plate[1] == g5[1]);
        const long *edge = fe_model_nset(m, "clamped edge", &ne);
        EXPECT(edge && ne == 2 && has(edge, ne, 1) && has(edge, ne, 4));
        const long *corner = fe_model_nset(m, "corner", &nc);
        EXPECT(corner && nc == 1 && corner[0] == 3);
        EXPECT(fe_model_elset(m, "clamped edge", NULL) == NULL);  /* lower dimension */
        fe_model_nset(m, "plate", &n);
        EXPECT_EQ_INT(n, 6);
        for (size_t e = 0; e < 2; e++) {
            fe_element_view v;
            fe_model_element(m, e, &v);
            EXPECT(v.type == FE_Q4 && v.section == -1);
            if (ref) {   /* the same connectivity in every encoding */
                fe_element_view r;
                fe_model_element(ref, e, &r);
                EXPECT(!memcmp(r.nodes, v.nodes, 4 * sizeof *v.nodes));
            }
        }
        if (!ref) ref = m;
        else fe_model_destroy(&m);
    }
    fe_model_destroy(&ref);

    /* 3D: the surface mesh becomes shells; sections by physical group. */
    char path[400];
    snprintf(path, sizeof path, "%s/quad_msh41_bin.msh", DATA_DIR);
    fe_group_assign a = {"plate", {"AL", 70e9, 0.33, 2700}, {.kind = FE_SEC_SHELL, .thickness = 0.002}};
    fe_read_opts o = {.dim = 3, .assign = &a, .nassign = 1};
    fe_model *m = NULL;
    EXPECT_OK(ctx, fe_model_read(path, &o, &m, ctx));
    if (m) {
        fe_element_view v;
        fe_model_element(m, 1, &v);
        EXPECT(v.type == FE_S4 && v.section >= 0);
        if (v.section >= 0) {
            const fe_section *s = fe_model_section(m, v.section);
            EXPECT(s->thickness == 0.002 && fe_model_material(m, s->material)->E == 70e9);
        }
    }
    fe_model_destroy(&m);
    /* Without the dimension, or without sections, clear errors. */
    EXPECT(fe_model_read(path, NULL, &m, ctx) == FX_EINVAL);
    EXPECT_STR_CONTAINS(fx_ctx_status(ctx)->msg, "give the model dimension");
    fx_ctx_clear(ctx);
    o.nassign = 0;
    EXPECT(fe_model_read(path, &o, &m, ctx) == FX_EINVAL);
    EXPECT_STR_CONTAINS(fx_ctx_status(ctx)->msg, "has no section");
    fx_ctx_clear(ctx);
    a.elset = "no such group";
    o.nassign = 1;
    EXPECT(fe_model_read(path, &o, &m, ctx) == FX_EINVAL);
    EXPECT_STR_CONTAINS(fx_ctx_status(ctx)->msg, "no element set (physical group) 'no such");
    fx_ctx_clear(ctx);
}

#define HEAD "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n"
#define NODES "$Nodes\n3\n1 0 0 0\n2 1 0 0\n3 0 1 0\n$EndNodes\n"
#define HEAD4 "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n"

static const bad_file bad[] = {
    {"empty", "", FX_EPARSE, 1, "expected '$MeshFormat'"},
    {"not gmsh", "$Nodes\n", FX_EPARSE, 1, "expected '$MeshFormat' first"},
    {"version", "$MeshFormat\n3.0 0 8\n$EndMeshFormat\n", FX_EUNSUP, 2, "version '3.0'"},
    {"data size", "$MeshFormat\n2.2 0 4\n$EndMeshFormat\n", FX_EUNSUP, 2, "data size 4"},
    {"no end", "$MeshFormat\n2.2 0 8\n$Nodes\n", FX_EPARSE, 3, "expected '$EndMeshFormat'"},
    {"short nodes", HEAD "$Nodes\n2\n1 0 0 0\n$EndNodes\n", FX_EPARSE, 7,
     "expected a node tag (an integer), got '$EndNodes'"},
    {"huge count", HEAD "$Nodes\n99999999999\n1 0 0 0\n", FX_EPARSE, 5,
     "more than the"},
    {"negative count", HEAD "$Nodes\n-3\n", FX_EPARSE, 5, "negative"},
    {"nan", HEAD "$Nodes\n1\n1 nan 0 0\n$EndNodes\n", FX_EPARSE, 6, "got 'nan'"},
    {"duplicate node", HEAD "$Nodes\n2\n1 0 0 0\n1 1 0 0\n$EndNodes\n", FX_EPARSE, 7,
     "node 1 is defined twice"},
    {"missing node", HEAD NODES "$Elements\n1\n1 2 2 1 1 1 2 9\n$EndElements\n", FX_EPARSE, 12,
     "element 1: node 9 is not defined"},
    {"unknown type", HEAD NODES "$Elements\n1\n1 99 0 1 2 3\n$EndElements\n", FX_EUNSUP, 12,
     "type 99 is unknown"},
    {"prism", HEAD "$Nodes\n6\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 1\n5 1 0 1\n6 0 1 1\n$EndNodes\n"
     "$Elements\n1\n7 6 0 1 2 3 4 5 6\n$EndElements\n", FX_EUNSUP, 15, "6-node prism"},
    {"duplicate element", HEAD NODES "$Elements\n2\n4 2 0 1 2 3\n4 2 0 2 3 1\n$EndElements\n",
     FX_EPARSE, 13, "element 4 is defined twice"},
    {"tags", HEAD NODES "$Elements\n1\n1 2 1000 1 2 3\n$EndElements\n", FX_EPARSE, 12,
     "1000 tags"},
    {"elements first", HEAD "$Elements\n0\n$EndElements\n", FX_EPARSE, 4,
     "$Elements before $Nodes"},
    {"no elements", HEAD NODES, FX_EPARSE, 10, "no $Elements section"},
    {"points only", HEAD NODES "$Elements\n1\n1 15 0 1\n$EndElements\n", FX_EPARSE, 0,
     "has no elements"},
    {"open name", HEAD "$PhysicalNames\n1\n2 1 \"plate\n$EndPhysicalNames\n", FX_EPARSE, 6,
     "without its closing quote"},
    {"unknown section", HEAD "$Foo\n1 2 3\n", FX_EPARSE, 4, "section $Foo has no '$EndFoo'"},
    {"v4 block count", HEAD4 "$Nodes\n1 2 1 2\n0 1 0 1\n1\n0 0 0\n$EndNodes\n", FX_EPARSE, 8,
     "1 nodes in the blocks, 2 declared"},
    {"v4 block overrun", HEAD4 "$Nodes\n1 1 1 2\n0 1 0 2\n1\n2\n0 0 0\n1 0 0\n$EndNodes\n",
     FX_EPARSE, 6, "more nodes in the blocks than the 1 declared"},
    {"v4 parametric", HEAD4 "$Nodes\n1 1 1 1\n0 1 7 1\n1\n0 0 0\n$EndNodes\n", FX_EPARSE, 6,
     "parametric 7"},
};

static void test_bad_ascii(fx_ctx *ctx)
{
    const fe_read_opts o = {.dim = 3, .mesh_only = 1};
    check_bad_files(bad, sizeof bad / sizeof bad[0], tmpdir, "msh", &o, ctx);
}

/* Every truncation of the binary files fails with a byte offset inside
 * the file; corrupted bytes never crash (ASan, valgrind). */
static void test_bad_binary(fx_ctx *ctx)
{
    for (int f = 1; f < 4; f += 2) {
        char path[400], out[400];
        snprintf(path, sizeof path, "%s/%s", DATA_DIR, files[f]);
        snprintf(out, sizeof out, "%s/cut.msh", tmpdir);
        size_t len;
        char *buf = slurp(path, &len);
        if (!buf) {
            EXPECT(0);
            continue;
        }
        size_t full = len;   /* up to the end of "$EndElements" */
        for (size_t i = 0; i + 12 <= len; i++)
            if (!memcmp(buf + i, "$EndElements", 12)) full = i + 12;
        int offsets = 0;
        for (size_t cut = 0; cut < full; cut++) {
            spill(out, buf, cut);
            fe_read_opts o = {.dim = 2, .mesh_only = 1};
            fe_model *m = NULL;
            fx_code rc = fe_model_read(out, &o, &m, ctx);
            const fx_status *st = fx_ctx_status(ctx);
            if (rc == FX_OK || m) {
                fprintf(stderr, "%s cut at %zu of %zu bytes: read without error\n", files[f],
                        cut, len);
                fx_test_fails++;
            }
            if (st->input_is_offset) {
                offsets++;
                EXPECT(st->input_line >= 0 && (size_t)st->input_line <= cut);
            }
            fe_model_destroy(&m);
            fx_ctx_clear(ctx);
        }
        EXPECT(offsets > (int)full / 2);   /* once past the header: byte offsets */
        /* Corruption: every third byte in turn set to 0xff or 0x7f. */
        unsigned seed = 12345;
        for (size_t k = 0; k < len; k += 3) {
            char save = buf[k];
            buf[k] = (seed = seed * 1103515245u + 12345u) & 0x100 ? (char)0xff : (char)0x7f;
            spill(out, buf, len);
            buf[k] = save;
            fe_read_opts o = {.dim = 2, .mesh_only = 1};
            fe_model *m = NULL;
            if (fe_model_read(out, &o, &m, ctx) == FX_OK) EXPECT(m != NULL);
            fe_model_destroy(&m);
            fx_ctx_clear(ctx);
        }
        free(buf);
    }
}

int main(void)
{
    fx_ctx *ctx = fx_ctx_create();
    fx_ctx_set_verbosity(ctx, FX_LOG_ERROR);
    if (!fx_test_mkdtemp(tmpdir, sizeof tmpdir, "fx_msh")) return 1;
    test_quad(ctx);
    test_bad_ascii(ctx);
    test_bad_binary(ctx);
    fx_ctx_destroy(&ctx);
    if (!fx_test_rmtree(tmpdir)) return 1;
    return fx_test_done("formats_msh");
}
