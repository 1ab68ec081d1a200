/* Matrix Market K, M and DOF map: export, import, and bad files. */
#include <stdlib.h>
#include <string.h>

#include "flexcms/fe.h"
#include "flexcms/io.h"
#include "fx_test.h"

static char dir[256];

static void put(const char *name, const char *text)
{
    char path[400];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *fp = fopen(path, "wb");
    fputs(text, fp);
    fclose(fp);
}

static const char *at(const char *name)
{
    static char path[4][400];
    static int k;
    k = (k + 1) % 4;
    snprintf(path[k], sizeof path[k], "%s/%s", dir, name);
    return path[k];
}

static cholmod_sparse *tridiag(int n, double d, double off, fx_ctx *ctx)
{
    fx_coo *t = NULL;
    cholmod_sparse *A = NULL;
    if (fx_coo_create(&t, n, n, 1, 0, ctx)) return NULL;
    for (int j = 0; j < n; j++) {
        if (fx_coo_add(t, j, j, d * (1 + j / 3.0), ctx)) break;
        if (j && fx_coo_add(t, j - 1, j, off / (j + 7.0), ctx)) break;
    }
    if (fx_coo_to_sparse(t, &A, ctx)) A = NULL;
    fx_coo_destroy(&t);
    return A;
}

static void test_roundtrip(fx_ctx *ctx)
{
    const long node[5] = {10, 10, 11, 11, 12};
    const int comp[5] = {1, 6, 2, 6, 1};
    cholmod_sparse *K = tridiag(5, 3.0, -1.0, ctx), *M = tridiag(5, 1.0 / 3, 0.1, ctx);
    fe_system *s = NULL, *r = NULL;
    EXPECT_OK(ctx, fe_system_from_matrices(K, M, node, comp, NULL, &s, ctx));
    char out[400];
    snprintf(out, sizeof out, "%s/export", dir);
    EXPECT_OK(ctx, fe_system_write_mtx(s, out, "round trip", ctx));
    EXPECT_OK(ctx, fe_system_read_matrices(at("export/K.mtx"), at("export/M.mtx"),
                                           at("export/dofs.txt"), NULL, &r, ctx));
    if (s && r) {
        EXPECT_EQ_INT(fe_system_ndof(r), 5);
        for (size_t k = 0; k < 5; k++) {
            EXPECT_EQ_INT(fe_system_dof_node(r, k), node[k]);
            EXPECT_EQ_INT(fe_system_dof_comp(r, k), comp[k]);
        }
        for (int i = 0; i < 5; i++)
            for (int j = 0; j < 5; j++) {   /* %.17g: exact */
                EXPECT(fx_sparse_get(fe_system_K(s), i, j) == fx_sparse_get(fe_system_K(r), i, j));
                EXPECT(fx_sparse_get(fe_system_M(s), i, j) == fx_sparse_get(fe_system_M(r), i, j));
            }
        EXPECT(fe_system_find_dof(r, 11, FE_RZ) == 3);
    }
    fe_system_destroy(&s, ctx);
    fe_system_destroy(&r, ctx);
}

/* A 'general' file holding a symmetric matrix, names for components. */
static void test_general(fx_ctx *ctx)
{
    put("Kg.mtx", "%%MatrixMarket matrix coordinate real general\n2 2 4\n"
                  "1 1 4\n1 2 -1\n2 1 -1\n2 2 5\n");
    put("Mg.mtx", "%%MatrixMarket matrix coordinate real symmetric\n2 2 2\n1 1 2\n2 2 2\n");
    put("dg.txt", "# map\n7 UX\n\n% other comment\n7 rz\n");
    fe_system *s = NULL;
    EXPECT_OK(ctx, fe_system_read_matrices(at("Kg.mtx"), at("Mg.mtx"), at("dg.txt"), NULL,
                                           &s, ctx));
    if (s) {
        EXPECT(fe_system_K(s)->stype > 0);
        EXPECT(fx_sparse_get(fe_system_K(s), 0, 1) == -1 &&
               fx_sparse_get(fe_system_K(s), 1, 1) == 5);
        EXPECT(fe_system_dof_comp(s, 1) == FE_RZ && fe_system_dof_node(s, 1) == 7);
    }
    fe_system_destroy(&s, ctx);
}

/* CalculiX *MATRIX STORAGE files and Abaqus coordinate text, by hand. */
static void test_ccx_abaqus(fx_ctx *ctx)
{
    put("job.dof", "3.1\n3.2\n4.1\n");
    /* CalculiX writes both on one structure, zeros included. */
    put("job.sti", "1 1  2.0000000000000e+00\n1 2 -1.0000000000000e+00\n"
                   "2 2  3.0000000000000e+00\n1 3 0\n3 3  4.0000000000000e+00\n");
    put("job.mas", "1 1 1.0\n1 2 0\n2 2 1.0\n3 3 0.5\n1 3 0.25\n");
    fe_system *s = NULL;
    EXPECT_OK(ctx, fe_system_read_matrices(at("job.sti"), NULL, NULL, NULL, &s, ctx));
    if (s) {
        EXPECT_EQ_INT(fe_system_ndof(s), 3);
        EXPECT(fe_system_dof_node(s, 1) == 3 && fe_system_dof_comp(s, 1) == 2);
        EXPECT(fe_system_dof_node(s, 2) == 4 && fe_system_dof_comp(s, 2) == 1);
        EXPECT(fx_sparse_get(fe_system_K(s), 1, 0) == -1 && fx_sparse_get(fe_system_K(s), 1, 1) == 3);
        EXPECT(fx_sparse_get(fe_system_M(s), 2, 0) == 0.25 && fe_system_M(s)->stype > 0);
    }
    fe_system_destroy(&s, ctx);

    /* Lower triangle (K) and both triangles (M); DOFs sorted by node, dof. */
    put("k_STIF1.mtx", "** Abaqus matrix output\n20,1,20,1, 4.0\n10,2,10,2, 2.0\n"
                       "20,1,10,2, -1.5\n10,1,10,1, 1.0\n");
    put("k_MASS1.mtx", "10,1,10,1, 0.5\n10,2,10,2, 0.5\n20,1,20,1, 0.5\n"
                       "10,2,20,1, 0.125\n20,1,10,2, 0.125\n");
    EXPECT_OK(ctx, fe_system_read_matrices(at("k_STIF1.mtx"), at("k_MASS1.mtx"), NULL, NULL,
                                           &s, ctx));
    if (s) {
        EXPECT_EQ_INT(fe_system_ndof(s), 3);
        EXPECT(fe_system_dof_node(s, 0) == 10 && fe_system_dof_comp(s, 0) == 1);
        EXPECT(fe_system_dof_node(s, 1) == 10 && fe_system_dof_comp(s, 1) == 2);
        EXPECT(fe_system_dof_node(s, 2) == 20 && fe_system_dof_comp(s, 2) == 1);
        EXPECT(fx_sparse_get(fe_system_K(s), 1, 2) == -1.5 && fx_sparse_get(fe_system_K(s), 2, 2) == 4);
        EXPECT(fx_sparse_get(fe_system_M(s), 1, 2) == 0.125);
        EXPECT(fe_system_K(s)->stype > 0);
    }
    fe_system_destroy(&s, ctx);
}

#ifdef FX_HAVE_RBIO
#include <RBio.h>

/* Rutherford-Boeing files written by SuiteSparse's RBwrite, read back. */
static void test_rb(fx_ctx *ctx)
{
    const long node[4] = {1, 1, 2, 2};
    const int comp[4] = {1, 2, 1, 2};
    cholmod_sparse *K = tridiag(4, 5.0, -2.0, ctx), *M = tridiag(4, 0.25, 0.05, ctx);
    cholmod_common *cc = fx_cholmod(ctx);
    const char *names[2] = {"K.rsa", "M.rsa"};
    cholmod_sparse *S[2] = {K, M};
    for (int w = 0; w < 2; w++) {
        cholmod_sparse *F = cholmod_l_copy(S[w], 0, 1, cc);   /* both triangles */
        char mtype[4], path[400], title[] = "flexcms test", key[] = "fxtest";
        snprintf(path, sizeof path, "%s", at(names[w]));
        EXPECT(F && RBwrite(path, title, key, (SuiteSparse_long)F->nrow,
                            (SuiteSparse_long)F->ncol, F->p, F->i, F->x, NULL, NULL, NULL, 0,
                            mtype) == RBIO_OK);
        EXPECT(!strcmp(mtype, "rsa"));
        fx_sparse_free(&F, ctx);
    }
    put("rb_dofs.txt", "1 1\n1 2\n2 1\n2 2\n");
    fe_system *s = NULL;
    EXPECT_OK(ctx, fe_system_read_matrices(at("K.rsa"), at("M.rsa"), at("rb_dofs.txt"), NULL,
                                           &s, ctx));
    if (s)
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 4; j++) {
                /* RBwrite keeps 17 digits: values round-trip exactly. */
                EXPECT(fx_sparse_get(fe_system_K(s), i, j) == fx_sparse_get(K, i, j));
                EXPECT(fx_sparse_get(fe_system_M(s), i, j) == fx_sparse_get(M, i, j));
            }
    if (s) EXPECT(fe_system_dof_node(s, 3) == node[3] && fe_system_dof_comp(s, 3) == comp[3]);
    fe_system_destroy(&s, ctx);
    fx_sparse_free(&K, ctx);
    fx_sparse_free(&M, ctx);

    /* A header that promises more than the file holds; a complex type. */
    put("huge.rsa", "title                                                                   key\n"
                    "             3             1             1             1\n"
                    "rsa                   4             4    9999999999             0\n"
                    "(16I5)          (16I5)          (3E26.18)\n1\n");
    put("cplx.rsa", "title                                                                   key\n"
                    "             3             1             1             1\n"
                    "csa                   4             4             4             0\n"
                    "(16I5)          (16I5)          (3E26.18)\n1\n");
    put("short.rsa", "title\n");
    const struct { const char *f; fx_code code; long line; const char *msg; } t[] = {
        {"huge.rsa", FX_EPARSE, 3, "more than the"},
        {"cplx.rsa", FX_EUNSUP, 3, "matrix type 'csa'"},
        {"short.rsa", FX_EPARSE, 1, "truncated Rutherford-Boeing header"},
    };
    for (size_t k = 0; k < sizeof t / sizeof t[0]; k++) {
        fx_code rc = fe_system_read_matrices(at(t[k].f), at("M.rsa"), at("rb_dofs.txt"), NULL,
                                             &s, ctx);
        const fx_status *st = fx_ctx_status(ctx);
        EXPECT(rc == t[k].code && st->input_line == t[k].line && s == NULL);
        EXPECT_STR_CONTAINS(st->msg, t[k].msg);
        fx_ctx_clear(ctx);
    }
}
#endif

static void test_bad(fx_ctx *ctx)
{
    put("K2.mtx", "%%MatrixMarket matrix coordinate real symmetric\n2 2 2\n1 1 1\n2 2 1\n");
    put("K3.mtx", "%%MatrixMarket matrix coordinate real symmetric\n3 3 1\n1 1 1\n");
    put("Kns.mtx", "%%MatrixMarket matrix coordinate real general\n2 2 2\n1 2 1\n2 1 2\n");
    put("d_short.txt", "1 1\n");
    put("d_long.txt", "1 1\n1 2\n1 3\n");
    put("d_dup.txt", "1 1\n# c\n1 UX\n");
    put("d_comp.txt", "1 1\n1 7\n");
    put("d_word.txt", "1 1\nfoo 2\n");
    put("garbage.bin", "\x01\x02\x03 not a matrix");
    put("c.dof", "1.1\n1.2\n");
    put("c_dot.dof", "1.1\n12\n");
    put("c_comp.dof", "1.1\n1.7\n");
    put("c_dup.dof", "1.1\n1.1\n");
    put("c_out.sti", "1 1 1\n3 3 1\n");
    put("c_rep.sti", "1 1 1\n2 2 1\n1 1 2\n");
    put("c_bad.sti", "1 1 1\n2 x 1\n");
    put("c_nan.sti", "1 1 nan\n");
    put("c_ok.sti", "1 1 1\n2 2 1\n");
    put("c_asym.sti", "1 1 1\n1 2 1\n2 1 3\n2 2 1\n");
    /* A line lost from one file, and both cut short (the files carry no
     * count: only their structure tells). */
    put("c_full.sti", "1 1 2\n1 2 -1\n2 2 2\n");
    put("c_full.mas", "1 1 1\n1 2 0\n2 2 1\n");
    put("c_lost.mas", "1 1 1\n2 2 1\n");
    put("c_cut.sti", "1 1 2\n1 2 -1\n");
    put("c_cut.mas", "1 1 1\n1 2 0\n");
    put("a_ok.mtx", "1,1,1,1, 1.0\n");
    put("a_fields.mtx", "1,1,1,1, 1.0\n1,1,1, 2.0, 7\n2,1,1,1\n");
    put("a_dof.mtx", "1,1,1,1, 1.0\n1,7,1,7, 1.0\n");
    put("a_rep.mtx", "1,1,1,1, 1.0\n1,1,1,1, 2.0\n");
    const struct {
        const char *K, *M, *d;
        fx_code code;
        long line;
        const char *msg;
    } t[] = {
        {"K2.mtx", "K2.mtx", "d_short.txt", FX_EPARSE, 1, "1 entries, but the matrices have 2"},
        {"K2.mtx", "K2.mtx", "d_long.txt", FX_EPARSE, 3, "more entries than the 2 rows"},
        {"K2.mtx", "K2.mtx", "d_dup.txt", FX_EPARSE, 3, "node 1 UX is listed twice"},
        {"K2.mtx", "K2.mtx", "d_comp.txt", FX_EPARSE, 2, "expected 'node component'"},
        {"K2.mtx", "K2.mtx", "d_word.txt", FX_EPARSE, 2, "expected 'node component'"},
        {"K2.mtx", "K3.mtx", "d_short.txt", FX_EPARSE, 0, "M is 3 x 3 but K"},
        {"Kns.mtx", "K2.mtx", "d_long.txt", FX_EPARSE, 0, "not symmetric"},
        {"garbage.bin", "K2.mtx", "d_long.txt", FX_EUNSUP, 1, "unknown matrix format"},
        {"K2.mtx", "missing.mtx", "d_long.txt", FX_EIO, 0, "cannot open"},
        {"c_ok.sti", "c_ok.sti", "c_dot.dof", FX_EPARSE, 2, "expected 'node.component'"},
        {"c_ok.sti", "c_ok.sti", "c_comp.dof", FX_EPARSE, 2, "a component 1..6"},
        {"c_ok.sti", "c_ok.sti", "c_dup.dof", FX_EPARSE, 2, "node 1 UX is listed twice"},
        {"c_out.sti", "c_ok.sti", "c.dof", FX_EPARSE, 2, "entry (3, 3) outside the 2"},
        {"c_rep.sti", "c_ok.sti", "c.dof", FX_EPARSE, 0, "1 entries repeat a row and column"},
        {"c_bad.sti", "c_ok.sti", "c.dof", FX_EPARSE, 2, "expected 'row column value'"},
        {"c_nan.sti", "c_ok.sti", "c.dof", FX_EPARSE, 1, "expected 'row column value'"},
        {"c_asym.sti", "c_asym.sti", "c.dof", FX_EPARSE, 0, "both triangles are given and differ"},
        {"c_full.sti", "c_lost.mas", "c.dof", FX_EPARSE, 0, "no entry (1, 2) (node 1 UX, node 1 "
         "UY), which"},
        {"c_cut.sti", "c_cut.mas", "c.dof", FX_EPARSE, 0, "equation 2 (node 1 UY) of the .dof "
         "file has no diagonal entry"},
        {"a_fields.mtx", "a_ok.mtx", NULL, FX_EPARSE, 2, "expected 'node, dof, node, dof, value'"},
        {"a_dof.mtx", "a_ok.mtx", NULL, FX_EPARSE, 2, "dofs 1..6"},
        {"a_rep.mtx", "a_ok.mtx", NULL, FX_EPARSE, 0, "1 entries repeat a (node, dof) pair"},
        {"a_ok.mtx", "a_ok.mtx", "c.dof", FX_EINVAL, 0, "no DOF map file is read"},
    };
    for (size_t k = 0; k < sizeof t / sizeof t[0]; k++) {
        fe_system *s = NULL;
        fx_code rc = fe_system_read_matrices(at(t[k].K), at(t[k].M), t[k].d ? at(t[k].d) : NULL,
                                             NULL, &s, ctx);
        const fx_status *st = fx_ctx_status(ctx);
        if (rc != t[k].code || st->input_line != t[k].line || !strstr(st->msg, t[k].msg) || s) {
            char buf[1200];
            fprintf(stderr, "case %zu: %s\n  want code %d line %ld \"%s\"\n", k,
                    fx_status_format(st, buf, sizeof buf), t[k].code, t[k].line, t[k].msg);
            fx_test_fails++;
        }
        fx_test_checks++;
        fe_system_destroy(&s, ctx);
        fx_ctx_clear(ctx);
    }
}

int main(void)
{
    fx_ctx *ctx = fx_ctx_create();
    if (!fx_test_mkdtemp(dir, sizeof dir, "fx_mtx")) return 1;
    test_roundtrip(ctx);
    test_general(ctx);
    test_ccx_abaqus(ctx);
#ifdef FX_HAVE_RBIO
    test_rb(ctx);
#endif
    test_bad(ctx);
    fx_ctx_destroy(&ctx);
    if (!fx_test_rmtree(dir)) return 1;
    return fx_test_done("formats_mtx");
}
