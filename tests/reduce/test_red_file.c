/* The reduced-body file: a written body reads back bit for bit, and wrong,
 * old, newer, damaged or incomplete files are refused with a message that
 * names the file and what is wrong. */
#include <hdf5.h>
#include <stdlib.h>
#include <unistd.h>

#include "flexcms/reduce.h"
#include "red_models.h"

static const beam_props steel = {2.1e11, 1e-4, 1e-8, 7850};

static int same(const double *a, const double *b, size_t n)
{
    for (size_t k = 0; k < n; k++)
        if (!(a[k] == b[k] || (isnan(a[k]) && isnan(b[k])))) return 0;
    return 1;
}

static void check_equal(const red_body *a, const red_body *b)
{
    EXPECT_EQ_INT(b->dim, a->dim);
    EXPECT_EQ_INT(b->n, a->n);
    EXPECT_EQ_INT(b->nb, a->nb);
    EXPECT_EQ_INT(b->nm, a->nm);
    EXPECT_EQ_INT(b->ninode, a->ninode);
    EXPECT_EQ_INT(b->nrec, a->nrec);
    EXPECT_EQ_INT(b->ndof_full, a->ndof_full);
    if (b->n != a->n || b->nb != a->nb || b->nrec != a->nrec || b->ninode != a->ninode) return;
    const size_t n = a->n;
    EXPECT(same(a->K, b->K, n * n));
    EXPECT(same(a->M, b->M, n * n));
    EXPECT(!memcmp(a->bnode, b->bnode, a->nb * sizeof *a->bnode));
    EXPECT(!memcmp(a->bcomp, b->bcomp, a->nb * sizeof *a->bcomp));
    EXPECT(!memcmp(a->inode, b->inode, a->ninode * sizeof *a->inode));
    EXPECT(same(a->ixyz, b->ixyz, 3 * a->ninode));
    EXPECT(same(a->freq_hz, b->freq_hz, a->nm));
    EXPECT(a->mass == b->mass);
    EXPECT(same(a->first_moment, b->first_moment, 3));
    EXPECT(same(a->inertia, b->inertia, 9));
    EXPECT(same(a->Ct, b->Ct, 3 * n));
    EXPECT(same(a->Cr, b->Cr, 3 * n));
    EXPECT(same(a->S, b->S, 9 * n * n));
    EXPECT(same(a->sx, b->sx, 9 * n));
    EXPECT(same(a->Trec, b->Trec, a->nrec * n));
    EXPECT(!memcmp(a->rnode, b->rnode, a->nrec * sizeof *a->rnode));
    EXPECT(!memcmp(a->rcomp, b->rcomp, a->nrec * sizeof *a->rcomp));
    EXPECT(same(&a->check_rigid_residual, &b->check_rigid_residual, 1));
    EXPECT(same(&a->check_mass_rel, &b->check_mass_rel, 1));
    EXPECT(same(&a->check_com_rel, &b->check_com_rel, 1));
    EXPECT(same(&a->check_inertia_rel, &b->check_inertia_rel, 1));
    EXPECT(same(&a->check_ortho, &b->check_ortho, 1));
    EXPECT(same(&a->check_rigid_repro, &b->check_rigid_repro, 1));
    EXPECT_EQ_INT(b->have_field_mass, a->have_field_mass);
    EXPECT((a->Kw == NULL) == (b->Kw == NULL));
    if (a->Kw && b->Kw) EXPECT(same(a->Kw, b->Kw, 6 * n * n));
    EXPECT((a->Kb == NULL) == (b->Kb == NULL));
    if (a->Kb && b->Kb) EXPECT(same(a->Kb, b->Kb, a->nb * n * n));
    EXPECT(!strcmp(a->source, b->source));
    EXPECT(!strcmp(a->options, b->options));
    EXPECT(!strcmp(a->units, b->units));
}

static void expect_refused(const char *path, fx_code code, const char *text, fx_ctx *ctx)
{
    red_body *b = NULL;
    EXPECT(red_body_read(path, &b, ctx) == code);
    EXPECT(b == NULL);
    EXPECT_STR_CONTAINS(fx_ctx_status(ctx)->input, path);
    EXPECT_STR_CONTAINS(fx_ctx_status(ctx)->msg, text);
    fx_ctx_clear(ctx);
}

/* Rewrites an integer attribute of the root group. */
static void set_attr(const char *path, const char *name, long long v)
{
    hid_t f = H5Fopen(path, H5F_ACC_RDWR, H5P_DEFAULT);
    hid_t a = H5Aopen(f, name, H5P_DEFAULT);
    H5Awrite(a, H5T_NATIVE_LLONG, &v);
    H5Aclose(a);
    H5Fclose(f);
}

/* Sets entry k (row-major, as HDF5 stores it) of dataset name to v. */
static void poke(const char *path, const char *name, size_t k, double v, int is_int)
{
    hid_t f = H5Fopen(path, H5F_ACC_RDWR, H5P_DEFAULT);
    hid_t d = H5Dopen2(f, name, H5P_DEFAULT), s = H5Dget_space(d);
    const size_t n = (size_t)H5Sget_simple_extent_npoints(s);
    double *x = calloc(n, sizeof *x);
    const hid_t t = is_int ? H5T_NATIVE_INT : H5T_NATIVE_DOUBLE;
    H5Dread(d, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, x);
    if (is_int) ((int *)x)[k] = (int)v;
    else x[k] = v;
    H5Dwrite(d, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, x);
    free(x);
    H5Sclose(s);
    H5Dclose(d);
    H5Fclose(f);
}

/* Every dataset is validated on read (and before writing): non-finite
 * values, asymmetry, an indefinite M, components and sizes out of range,
 * and sizes that the file cannot hold were all accepted before. */
static void test_validated(const red_body *a, const char *path, const char *bad, fx_ctx *ctx)
{
    char cmd[600];
    snprintf(cmd, sizeof cmd, "cp %s %s", path, bad);
    const size_t n = a->n;
    EXPECT(system(cmd) == 0);
    poke(bad, "K", 0, NAN, 0);
    expect_refused(bad, FX_EPARSE, "body: K(1, 1) = nan is not finite", ctx);
    EXPECT(system(cmd) == 0);
    poke(bad, "recovery/T", 5, INFINITY, 0);
    expect_refused(bad, FX_EPARSE, "recovery/T(", ctx);
    EXPECT(system(cmd) == 0);     /* NaN coordinates mean unknown; Inf is wrong */
    poke(bad, "interface/xyz", 0, INFINITY, 0);
    expect_refused(bad, FX_EPARSE, "body: interface/xyz(1, 1) = inf is not finite", ctx);
    EXPECT(system(cmd) == 0);
    poke(bad, "K", 1, 1.0, 0);                       /* K(1, 2) only */
    expect_refused(bad, FX_EPARSE, "body: K is not symmetric: (1, 2) = 1 but (2, 1)", ctx);
    EXPECT(system(cmd) == 0);
    poke(bad, "M", 0, -1.0, 0);
    expect_refused(bad, FX_EPARSE, "the mass matrix M is not positive definite", ctx);
    EXPECT(system(cmd) == 0);
    poke(bad, "inertia/mass", 0, -1.57, 0);
    expect_refused(bad, FX_EPARSE, "body: mass -1.57, expected > 0", ctx);
    EXPECT(system(cmd) == 0);
    poke(bad, "interface/dof_comp", 1, 9, 1);
    expect_refused(bad, FX_EPARSE, "has component 9, expected", ctx);
    EXPECT(system(cmd) == 0);
    poke(bad, "interface/dof_comp", 0, 0, 1);
    expect_refused(bad, FX_EPARSE, "has component 0, expected", ctx);
    EXPECT(system(cmd) == 0);
    set_attr(bad, "ndof_full", -1);
    expect_refused(bad, FX_EPARSE, "ndof_full = -1", ctx);
    /* Sizes the file cannot hold (a 49 KB file of compressed zeros declaring
     * n = 6000 took 43 s and 5.5 GB): refused before reading. */
    EXPECT(system(cmd) == 0);
    set_attr(bad, "n", 6000);
    set_attr(bad, "ndof_full", 100000);
    set_attr(bad, "nm", 6000 - (long long)a->nb);
    expect_refused(bad, FX_EPARSE, "n = 6000 declares more data than the file holds", ctx);
    /* A body with a NaN is not written either. */
    red_body *c = NULL;
    EXPECT_OK(ctx, red_body_read(path, &c, ctx));
    if (!c) return;
    c->M[1 + 2 * n] = NAN;
    EXPECT(red_body_write(c, bad, ctx) == FX_EPARSE);
    EXPECT_STR_CONTAINS(fx_ctx_status(ctx)->msg, "body: M(2, 3) = nan is not finite");
    fx_ctx_clear(ctx);
    red_body_destroy(&c);
}

/* A body written by flexcms before format 2 (tests/reduce/data/beam_v1.h5:
 * `flexcms reduce beam_free.inp -i CLAMP -n 3` at commit 28d7470) still
 * reads, without the geometric stiffness. */
static void test_version1(fx_ctx *ctx)
{
    red_body *b = NULL;
    EXPECT_OK(ctx, red_body_read(FX_TEST_DATA "/beam_v1.h5", &b, ctx));
    if (!b) return;
    EXPECT_EQ_INT(b->dim, 2);
    EXPECT_EQ_INT(b->nb, 3);
    EXPECT_EQ_INT(b->nm, 3);
    EXPECT(b->Kw == NULL);
    EXPECT(b->have_field_mass == 1);
    /* 20 steel B21, 20 x 10 mm, 1 m: the mass and the first clamped mode
     * (beta L = 1.8751, Euler-Bernoulli) */
    EXPECT_NEAR(b->mass, 7850 * 0.02 * 0.01, 1e-10, 0);
    const double EI = 2.1e11 * 0.02 * 1e-6 / 12, rA = 7850 * 0.02 * 0.01;
    EXPECT_NEAR(b->freq_hz[0], 1.8751 * 1.8751 / (2 * M_PI) * sqrt(EI / rA), 1e-4, 0);
    red_body_destroy(&b);
}

int main(void)
{
    fx_ctx *ctx = fx_ctx_create();
    fx_ctx_set_verbosity(ctx, FX_LOG_ERROR);
    char dir[64], path[256], bad[256], cmd[600];
    EXPECT(fx_test_mkdtemp(dir, sizeof dir, "red_file"));
    snprintf(path, sizeof path, "%s/beam.h5", dir);
    snprintf(bad, sizeof bad, "%s/bad.h5", dir);

    fe_model *geo = NULL;
    const double x0[2] = {0.1, 0.2};
    fe_system *sys = beam_system(&geo, 6, 1.5, x0, 0.6, 0.8, &steel, ctx);
    const char *spec[] = {"ENDS"}, *all[] = {"all"};
    fx_idx *beq = NULL, *rec = NULL;
    size_t nb = 0, nrec = 0;
    EXPECT_OK(ctx, red_select_dofs(sys, spec, 1, "interface", &beq, &nb, ctx));
    EXPECT_OK(ctx, red_select_all_dofs(sys, all, 1, "recovery", &rec, &nrec, ctx));
    red_opts o = {.rec = rec, .nrec = nrec, .source = "beam.inp", .options = "-n 0",
                  .units = "m kg s N"};
    red_cb *cb = NULL;
    EXPECT_OK(ctx, red_cb_create(&cb, sys, beq, nb, &o, ctx));
    if (!cb) return fx_test_done("red_file");
    red_body *a = red_cb_take_body(cb);
    /* Field data a later fe provides; any values must round-trip. */
    for (size_t k = 0; k < 9 * a->n * a->n; k++) a->S[k] = (double)k / 7;
    for (size_t k = 0; k < 9 * a->n; k++) a->sx[k] = -(double)k / 3;
    /* ... and six + nb symmetric geometric stiffness blocks */
    EXPECT(!a->Kw);
    EXPECT_OK(ctx, red_body_alloc_geometric(a, ctx));
    for (size_t p = 0; p < 6 + a->nb; p++) {
        double *blk = p < 6 ? a->Kw + p * a->n * a->n : a->Kb + (p - 6) * a->n * a->n;
        for (size_t j = 0; j < a->n; j++)
            for (size_t i = 0; i < a->n; i++) blk[i + j * a->n] = (double)(p + 1) / (1 + i + j);
    }
    EXPECT_OK(ctx, red_body_write(a, path, ctx));
    red_body *b = NULL;
    EXPECT_OK(ctx, red_body_read(path, &b, ctx));
    if (b) check_equal(a, b);
    red_body_destroy(&b);

    /* Output into a folder that does not exist: an error, nothing left. */
    char nowhere[300];
    snprintf(nowhere, sizeof nowhere, "%s/no/such/dir/x.h5", dir);
    EXPECT(red_body_write(a, nowhere, ctx) == FX_EIO);
    fx_ctx_clear(ctx);

    /* Not HDF5; missing; truncated; another format; other versions. */
    FILE *fp = fopen(bad, "w");
    fputs("%%MatrixMarket matrix coordinate real general\n", fp);
    fclose(fp);
    expect_refused(bad, FX_EPARSE, "not an HDF5 file", ctx);
    snprintf(cmd, sizeof cmd, "%s/missing.h5", dir);
    expect_refused(cmd, FX_EIO, "cannot read", ctx);
    snprintf(cmd, sizeof cmd, "head -c 3000 %s > %s", path, bad);
    EXPECT(system(cmd) == 0);
    {
        red_body *t = NULL;
        EXPECT(red_body_read(bad, &t, ctx) != FX_OK);
        EXPECT_STR_CONTAINS(fx_ctx_status(ctx)->input, bad);
        fx_ctx_clear(ctx);
    }
    hid_t f = H5Fcreate(bad, H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    H5Fclose(f);
    expect_refused(bad, FX_EPARSE, "attribute 'format' is missing", ctx);
    snprintf(cmd, sizeof cmd, "cp %s %s", path, bad);
    EXPECT(system(cmd) == 0);
    set_attr(bad, "format_version", 4);
    expect_refused(bad, FX_EUNSUP, "written by a newer flexcms", ctx);
    set_attr(bad, "format_version", 0);
    expect_refused(bad, FX_EUNSUP, "an older file", ctx);
    /* a Kw entry off its symmetry is named */
    set_attr(bad, "format_version", 2);
    poke(bad, "geometric/Kw", (2 * a->n + 0) * a->n + 1, 1e3, 0);   /* block 2, (0, 1) */
    expect_refused(bad, FX_EPARSE, "geometric/Kw[2] is not symmetric", ctx);
    /* format 2 reads Kw without Kb; a Kb entry off its symmetry is named */
    EXPECT(system(cmd) == 0);
    set_attr(bad, "format_version", 2);
    {
        red_body *t = NULL;
        EXPECT_OK(ctx, red_body_read(bad, &t, ctx));
        EXPECT(t && t->Kw && !t->Kb);
        red_body_destroy(&t);
    }
    poke(bad, "geometric/Kb", (1 * a->n + 2) * a->n + 0, 1e3, 0);   /* block 1, (2, 0) */
    set_attr(bad, "format_version", 3);
    expect_refused(bad, FX_EPARSE, "geometric/Kb[1] is not symmetric", ctx);
    EXPECT(system(cmd) == 0);
    set_attr(bad, "nm", 3);
    expect_refused(bad, FX_EPARSE, "inconsistent", ctx);
    EXPECT(system(cmd) == 0);
    set_attr(bad, "n", 7);
    set_attr(bad, "nm", 1);
    expect_refused(bad, FX_EPARSE, "dataset 'K' has shape 6 x 6, expected 7 x 7", ctx);
    EXPECT(system(cmd) == 0);
    f = H5Fopen(bad, H5F_ACC_RDWR, H5P_DEFAULT);
    H5Ldelete(f, "inertia/Ct", H5P_DEFAULT);
    H5Fclose(f);
    expect_refused(bad, FX_EPARSE, "dataset 'inertia/Ct' is missing", ctx);
    test_validated(a, path, bad, ctx);
    test_version1(ctx);

    red_body_destroy(&a);
    free(beq);
    free(rec);
    red_cb_destroy(&cb, ctx);
    fe_system_destroy(&sys, ctx);
    fe_model_destroy(&geo);
    EXPECT(fx_test_rmtree(dir));
    fx_ctx_destroy(&ctx);
    return fx_test_done("red_file");
}
