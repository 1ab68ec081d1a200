/* The I-DEAS universal file reader: a hand-written planar file with a
 * parabolic quadrilateral and triangle in I-DEAS node order (corner and
 * mid-side nodes alternating), a rod, groups and a skipped dataset; and a
 * table of bad files with their lines. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "flexcms/fe.h"
#include "bad_files.h"
#include "fx_test.h"

static char tmpdir[256];
static char warn[2048];

static void sink(fx_log_level level, const char *msg, void *user)
{
    (void)user;
    if (level == FX_LOG_WARN) snprintf(warn, sizeof warn, "%s", msg);
}

/* Node k >= nc of a quadratic face element is the middle of edge
 * (k - nc, k - nc + 1 mod nc), corners first: flexcms's order. */
static int midsides_ok(const fe_model *m, const fe_element_view *v, int nc)
{
    for (int k = nc; k < v->nnodes; k++) {
        const double *p = fe_model_node_xyz(m, (size_t)fe_model_node_index(m, v->nodes[k]));
        const double *a = fe_model_node_xyz(m, (size_t)fe_model_node_index(m, v->nodes[k - nc]));
        const double *b = fe_model_node_xyz(m, (size_t)fe_model_node_index(m, v->nodes[(k - nc + 1) % nc]));
        for (int c = 0; c < 3; c++)
            if (fabs(p[c] - 0.5 * (a[c] + b[c])) > 1e-15) return 0;
    }
    return 1;
}

static void test_plate(fx_ctx *ctx)
{
    fe_read_opts o = {.dim = 2, .mesh_only = 1};
    fe_model *m = NULL;
    warn[0] = '\0';
    EXPECT_OK(ctx, fe_model_read(DATA_DIR "/plate2d.unv", &o, &m, ctx));
    if (!m) return;
    EXPECT_EQ_INT(fe_model_dim(m), 2);
    EXPECT_EQ_INT(fe_model_nnodes(m), 11);
    EXPECT_EQ_INT(fe_model_nelements(m), 2);        /* the rod is of lower dimension */
    fe_element_view v;
    fe_model_element(m, (size_t)fe_model_element_index(m, 21), &v);
    EXPECT(v.type == FE_Q8);
    const long q8[8] = {1, 3, 5, 7, 2, 4, 6, 8};
    EXPECT(!memcmp(v.nodes, q8, sizeof q8));
    EXPECT(midsides_ok(m, &v, 4));
    fe_model_element(m, (size_t)fe_model_element_index(m, 22), &v);
    EXPECT(v.type == FE_T6);
    const long t6[6] = {3, 10, 5, 11, 9, 4};
    EXPECT(!memcmp(v.nodes, t6, sizeof t6));
    EXPECT(midsides_ok(m, &v, 3));
    const double *x = fe_model_node_xyz(m, (size_t)fe_model_node_index(m, 9));
    EXPECT(x[0] == 1.5 && x[1] == 0.5 && x[2] == 0);   /* D exponents */
    size_t n;
    const long *ids = fe_model_elset(m, "plate", &n);
    EXPECT(ids && n == 2 && ids[0] == 21 && ids[1] == 22);
    ids = fe_model_nset(m, "left edge", &n);
    EXPECT(ids && n == 3 && ids[0] == 1 && ids[1] == 7 && ids[2] == 8);
    fe_model_nset(m, "plate", &n);
    EXPECT_EQ_INT(n, 11);
    EXPECT_STR_CONTAINS(warn, "dataset 164 (line 2)");
    fe_model_destroy(&m);
}

static const bad_file bad[] = {
    {"empty", "", FX_EPARSE, 1, "empty file"},
    {"garbage", "hello\n", FX_EPARSE, 1, "expected '-1' opening a dataset"},
    {"no number", "    -1\n", FX_EPARSE, 1, "a '-1' without a dataset number"},
    {"no nodes", "    -1\n   164\n    -1\n", FX_EPARSE, 4, "missing datasets"},
    {"short node", "    -1\n  2411\n         1         1         1        11\n    -1\n",
     FX_EPARSE, 4, "dataset ends early: expected the coordinates"},
    {"inf", "    -1\n  2411\n         1         1         1        11\n"
     "   1.0D+999   0.0D+00   0.0D+00\n    -1\n", FX_EPARSE, 4, "expected a finite number"},
    {"two coords", "    -1\n  2411\n         1         1         1        11\n"
     "   1.0D+00   0.0D+00\n    -1\n", FX_EPARSE, 4, "coordinate 3"},
    {"dup node", "    -1\n  2411\n         1         1         1        11\n 0 0 0\n"
     "         1         1         1        11\n 1 0 0\n    -1\n", FX_EPARSE, 5,
     "node 1 is defined twice"},
    {"unterminated", "    -1\n  2411\n         1         1         1        11\n 0 0 0\n",
     FX_EPARSE, 4, "has no closing -1"},
    {"wedge", "    -1\n  2412\n         1       112         1         1         7         6\n"
     "1 2 3 4 5 6\n    -1\n", FX_EUNSUP, 3, "FE descriptor 112"},
    {"node count", "    -1\n  2412\n         1       111         1         1         7         5\n"
     "1 2 3 4 5\n    -1\n", FX_EPARSE, 3, "has 4 nodes, the record says 5"},
    {"short element", "    -1\n  2412\n         1       111         1         1         7         4\n"
     "    -1\n", FX_EPARSE, 4, "expected element node labels"},
    {"missing node", "    -1\n  2411\n 1 1 1 11\n 0 0 0\n 2 1 1 11\n 1 0 0\n 3 1 1 11\n"
     " 0 1 0\n 4 1 1 11\n 0 0 1\n    -1\n    -1\n  2412\n 5 111 1 1 7 4\n 1 2 3 9\n    -1\n",
     FX_EPARSE, 14, "element 5: node 9 is not defined"},
    {"group element", "    -1\n  2411\n 1 1 1 11\n 0 0 0\n 2 1 1 11\n 1 0 0\n 3 1 1 11\n"
     " 0 1 0\n 4 1 1 11\n 0 0 1\n    -1\n    -1\n  2412\n 5 111 1 1 7 4\n 1 2 3 4\n    -1\n"
     "    -1\n  2477\n 1 0 0 0 0 0 0 1\ng\n 8 77 0 0\n    -1\n", FX_EPARSE, 19,
     "group 'g': element 77 is not defined"},
    {"group count", "    -1\n  2477\n 1 0 0 0 0 0 0 -5\ng\n    -1\n", FX_EPARSE, 4,
     "declares -5 entities"},
    {"single precision", "    -1\n    15\n    -1\n", FX_EUNSUP, 2, "single-precision"},
};

static void test_bad(fx_ctx *ctx)
{
    const fe_read_opts o = {.dim = 3, .mesh_only = 1};
    check_bad_files(bad, sizeof bad / sizeof bad[0], tmpdir, "unv", &o, ctx);
}

int main(void)
{
    fx_ctx *ctx = fx_ctx_create();
    fx_ctx_set_log_sink(ctx, sink, NULL);
    if (!fx_test_mkdtemp(tmpdir, sizeof tmpdir, "fx_unv")) return 1;
    test_plate(ctx);
    test_bad(ctx);
    fx_ctx_destroy(&ctx);
    if (!fx_test_rmtree(tmpdir)) return 1;
    return fx_test_done("formats_unv");
}
