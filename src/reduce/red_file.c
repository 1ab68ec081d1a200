/* The reduced-body file: HDF5, schema in docs/body-file.md.
 *
 * Matrices are stored with their natural shape as HDF5 (row-major) sees
 * it, so h5py's f["K"][i, j] is K(i, j); our column-major arrays are
 * transposed on the way in and out. */
#include <hdf5.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "flexcms/dense.h"
#include "flexcms/io.h"
#include "flexcms/reduce.h"
#include "fx_config.h"

#define RED_FORMAT "flexcms reduced body"
/* Version 2 added geometric/Kw, version 3 geometric/Kb; older files
 * still read (without them). */
enum { RED_FORMAT_VERSION = 3, RED_FORMAT_OLDEST = 1 };

/* ---- validation -------------------------------------------------------- */
/* The first entry of A (rows x cols, column-major) that is not finite, or -1. */
/* The first entry that is Inf, or NaN unless nan_ok (NaN marks what a
 * body without geometry cannot know: coordinates, moments, rotations). */
static long long first_nonfinite(const double *A, size_t count, int nan_ok)
{
    for (size_t k = 0; k < count; k++)
        if (nan_ok ? isinf(A[k]) : !isfinite(A[k])) return (long long)k;
    return -1;
}

/* A (N x N) symmetric to round-off of its largest entry; name and block
 * (1.., 0: none) for the message. */
static fx_code sym_check(const double *A, size_t N, const char *name, size_t blk,
                         const char *path, fx_ctx *ctx)
{
    double big = 0;
    for (size_t k = 0; k < N * N; k++) big = fmax(big, fabs(A[k]));
    for (size_t j = 0; j < N; j++)
        for (size_t i = 0; i < j; i++)
            if (fabs(A[i + j * N] - A[j + i * N]) > 1e-10 * big) {
                char at[32] = "";
                if (blk) snprintf(at, sizeof at, "[%zu]", blk - 1);
                return FX_FAIL_IN(ctx, FX_EPARSE, path, 0, "body: %s%s is not symmetric: "
                                  "(%zu, %zu) = %.17g but (%zu, %zu) = %.17g", name, at, i + 1,
                                  j + 1, A[i + j * N], j + 1, i + 1, A[j + i * N]);
            }
    return FX_OK;
}

/* What a body must be to be read or written (reduce.h, red_body_read). */
static fx_code body_check(const red_body *b, const char *path, fx_ctx *ctx)
{
    const size_t N = b->n;
    if (b->dim != 2 && b->dim != 3)
        return FX_FAIL_IN(ctx, FX_EPARSE, path, 0, "body: dim = %d, expected 2 or 3", b->dim);
    if (b->ndof_full < N)
        return FX_FAIL_IN(ctx, FX_EPARSE, path, 0, "body: ndof_full = %zu is below the %zu "
                          "reduced coordinates", b->ndof_full, N);
    for (size_t k = 0; k < b->nb; k++) {
        const int c = b->bcomp[k];
        if (c < 1 || c > 6 || (b->dim == 2 && c != 1 && c != 2 && c != 6))
            return FX_FAIL_IN(ctx, FX_EPARSE, path, 0, "body: interface DOF %zu (node %ld) "
                              "has component %d, expected %s", k + 1, b->bnode[k], c,
                              b->dim == 2 ? "1, 2 or 6 (planar)" : "1..6");
    }
    for (size_t k = 0; k < b->nrec; k++)
        if (b->rcomp[k] < 1 || b->rcomp[k] > 6)
            return FX_FAIL_IN(ctx, FX_EPARSE, path, 0, "body: recovery row %zu (node %ld) "
                              "has component %d, expected 1..6", k + 1, b->rnode[k],
                              b->rcomp[k]);
    const struct { const char *name; const double *x; size_t rows, cols; int nan_ok; } ds[] = {
        {"K", b->K, N, N, 0}, {"M", b->M, N, N, 0},
        {"interface/xyz", b->ixyz, 3, b->ninode, 1},
        {"modes/freq_hz", b->freq_hz, b->nm, 1, 0}, {"inertia/mass", &b->mass, 1, 1, 0},
        {"inertia/first_moment", b->first_moment, 3, 1, 1},
        {"inertia/J", b->inertia, 3, 3, 1},
        {"inertia/Ct", b->Ct, 3, N, 0}, {"inertia/Cr", b->Cr, 3, N, 1},
        {"inertia/S", b->S, 9 * N, N, 0}, {"inertia/sx", b->sx, 9, N, 0},
        {"recovery/T", b->Trec, b->nrec, N, 0}, {"recovery/xyz", b->rxyz, 3, b->nrec, 1},
        {"recovery/gauge_xi", b->gxi, 3, b->ngauge, 0},
        {"recovery/strain", b->Erec, 6 * b->ngauge, N, 0},
        {"recovery/stress", b->Srec, 6 * b->ngauge, N, 0},
        {"geometric/Kw", b->Kw, b->Kw ? 6 * N : 0, N, 0},
        {"geometric/Kb", b->Kb, b->Kb ? b->nb * N : 0, N, 0},
    };
    for (size_t d = 0; d < sizeof ds / sizeof ds[0]; d++) {
        const size_t count = ds[d].rows * ds[d].cols;
        const long long k = count ? first_nonfinite(ds[d].x, count, ds[d].nan_ok) : -1;
        if (k >= 0)
            return FX_FAIL_IN(ctx, FX_EPARSE, path, 0, "body: %s(%lld, %lld) = %g is not "
                              "finite", ds[d].name, k % (long long)ds[d].rows + 1,
                              k / (long long)ds[d].rows + 1, ds[d].x[k]);
    }
    if (!(b->mass > 0))
        return FX_FAIL_IN(ctx, FX_EPARSE, path, 0, "body: mass %g, expected > 0", b->mass);
    for (size_t k = 0; k < b->nm; k++)
        if (b->freq_hz[k] < 0)
            return FX_FAIL_IN(ctx, FX_EPARSE, path, 0, "body: mode %zu has frequency %g Hz, "
                              "expected >= 0", k + 1, b->freq_hz[k]);
    /* Symmetric to round-off of their largest entry. */
    if (sym_check(b->K, N, "K", 0, path, ctx) || sym_check(b->M, N, "M", 0, path, ctx))
        return fx_ctx_code(ctx);
    for (size_t p = 0; b->Kw && p < 6; p++)
        if (sym_check(b->Kw + p * N * N, N, "geometric/Kw", p + 1, path, ctx))
            return fx_ctx_code(ctx);
    for (size_t p = 0; b->Kb && p < b->nb; p++)
        if (sym_check(b->Kb + p * N * N, N, "geometric/Kb", p + 1, path, ctx))
            return fx_ctx_code(ctx);
    /* M positive definite: its Cholesky factor exists. */
    double *L = fx_malloc(ctx, N * N + N, sizeof *L);
    if (!L) return fx_ctx_code(ctx);
    memcpy(L, b->M, N * N * sizeof *L);
    memset(L + N * N, 0, N * sizeof *L);
    fx_code rc = fx_dense_posv(N, 1, L, N, L + N * N, N, ctx);
    free(L);
    if (rc == FX_ENOTSPD)
        return FX_PREFIX_IN(ctx, FX_EPARSE, path, 0, "body: the mass matrix M is not positive "
                            "definite");
    return rc;
}

/* ---- writing ---------------------------------------------------------- */
typedef struct wr {
    hid_t f;
    fx_ctx *ctx;
    const char *path;
    int failed;
} wr;

static void wfail(wr *w, const char *what)
{
    if (!w->failed)
        FX_FAIL_IN(w->ctx, FX_EIO, w->path, 0, "HDF5 could not write %s", what);
    w->failed = 1;
}

static void w_attr_str(wr *w, hid_t loc, const char *name, const char *v)
{
    if (w->failed) return;
    hid_t t = H5Tcopy(H5T_C_S1);
    H5Tset_size(t, strlen(v) + 1);
    H5Tset_strpad(t, H5T_STR_NULLTERM);
    hid_t s = H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate2(loc, name, t, s, H5P_DEFAULT, H5P_DEFAULT);
    if (a < 0 || H5Awrite(a, t, v) < 0) wfail(w, name);
    if (a >= 0) H5Aclose(a);
    H5Sclose(s);
    H5Tclose(t);
}

static void w_attr_long(wr *w, hid_t loc, const char *name, long long v)
{
    if (w->failed) return;
    hid_t s = H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate2(loc, name, H5T_STD_I64LE, s, H5P_DEFAULT, H5P_DEFAULT);
    if (a < 0 || H5Awrite(a, H5T_NATIVE_LLONG, &v) < 0) wfail(w, name);
    if (a >= 0) H5Aclose(a);
    H5Sclose(s);
}

/* A dataset of rank 0..4 (rank 0: scalar). */
static void w_ds(wr *w, const char *name, int rank, const hsize_t *dims, hid_t ftype,
                 hid_t mtype, const void *data)
{
    if (w->failed) return;
    hid_t s = rank ? H5Screate_simple(rank, dims, NULL) : H5Screate(H5S_SCALAR);
    hid_t lcpl = H5Pcreate(H5P_LINK_CREATE), dcpl = H5Pcreate(H5P_DATASET_CREATE);
    H5Pset_create_intermediate_group(lcpl, 1);
    H5Pset_obj_track_times(dcpl, 0);   /* no clock in the file: same body, same bytes */
    hid_t d = H5Dcreate2(w->f, name, ftype, s, lcpl, dcpl, H5P_DEFAULT);
    hsize_t count = 1;
    for (int k = 0; k < rank; k++) count *= dims[k];
    if (d < 0 || (count && H5Dwrite(d, mtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0))
        wfail(w, name);
    if (d >= 0) H5Dclose(d);
    H5Pclose(dcpl);
    H5Pclose(lcpl);
    H5Sclose(s);
}

static void w_scalar(wr *w, const char *name, double v)
{
    w_ds(w, name, 0, NULL, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &v);
}

static void w_vec(wr *w, const char *name, size_t n, const double *v)
{
    const hsize_t d[1] = {n};
    w_ds(w, name, 1, d, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, v);
}

static void w_longs(wr *w, const char *name, size_t n, const long *v)
{
    const hsize_t d[1] = {n};
    w_ds(w, name, 1, d, H5T_STD_I64LE, H5T_NATIVE_LONG, v);
}

static void w_ints(wr *w, const char *name, size_t n, const int *v)
{
    const hsize_t d[1] = {n};
    w_ds(w, name, 1, d, H5T_STD_I32LE, H5T_NATIVE_INT, v);
}

/* A column-major r x c matrix, stored with shape (r, c). */
static void w_mat(wr *w, const char *name, size_t r, size_t c, const double *A)
{
    if (w->failed) return;
    double *t = fx_malloc(w->ctx, (r && c) ? r * c : 1, sizeof *t);
    if (!t) {
        w->failed = 1;
        return;
    }
    for (size_t j = 0; j < c; j++)
        for (size_t i = 0; i < r; i++) t[i * c + j] = A[i + j * r];
    const hsize_t d[2] = {r, c};
    w_ds(w, name, 2, d, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, t);
    free(t);
}

/* S (9 blocks n x n) as (3, 3, n, n) and sx (9 rows of n) as (3, 3, n). */
static void w_field(wr *w, const red_body *b)
{
    const size_t n = b->n;
    double *t = fx_malloc(w->ctx, n ? 9 * n * n : 1, sizeof *t);
    if (!t) {
        w->failed = 1;
        return;
    }
    for (size_t a = 0; a < 3; a++)
        for (size_t c = 0; c < 3; c++)
            for (size_t i = 0; i < n; i++)
                for (size_t j = 0; j < n; j++)
                    t[((a * 3 + c) * n + i) * n + j] = b->S[(a + 3 * c) * n * n + i + j * n];
    const hsize_t ds[4] = {3, 3, n, n};
    w_ds(w, "inertia/S", 4, ds, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, t);
    for (size_t a = 0; a < 3; a++)
        for (size_t c = 0; c < 3; c++)
            for (size_t j = 0; j < n; j++)
                t[(a * 3 + c) * n + j] = b->sx[(a + 3 * c) * n + j];
    const hsize_t dx[3] = {3, 3, n};
    w_ds(w, "inertia/sx", 3, dx, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, t);
    free(t);
}

/* nblk column-major n x n blocks as (nblk, n, n). */
static void w_blocks(wr *w, const char *name, size_t nblk, size_t n, const double *A)
{
    double *t = fx_malloc(w->ctx, n ? nblk * n * n : 1, sizeof *t);
    if (!t) {
        w->failed = 1;
        return;
    }
    for (size_t p = 0; p < nblk; p++)
        for (size_t i = 0; i < n; i++)
            for (size_t j = 0; j < n; j++) t[(p * n + i) * n + j] = A[p * n * n + i + j * n];
    const hsize_t d[3] = {nblk, n, n};
    w_ds(w, name, 3, d, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, t);
    free(t);
}

fx_code red_body_write(const red_body *b, const char *path, fx_ctx *ctx)
{
    char tmp[4096];
    /* A body that could not be read back is never written. */
    fx_code rc = body_check(b, path, ctx);
    if (rc) return rc;
    rc = fx_tmpname_for(path, tmp, sizeof tmp, ctx);
    if (rc) return rc;
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    wr w = {.ctx = ctx, .path = path};
    w.f = H5Fcreate(tmp, H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    if (w.f < 0) {
        unlink(tmp);
        return FX_FAIL_IN(ctx, FX_EIO, path, 0, "HDF5 cannot create the file");
    }
    const size_t n = b->n;
    w_attr_str(&w, w.f, "format", RED_FORMAT);
    w_attr_long(&w, w.f, "format_version", RED_FORMAT_VERSION);
    w_attr_str(&w, w.f, "flexcms_version", FX_VERSION);
    w_attr_str(&w, w.f, "source", b->source);
    w_attr_str(&w, w.f, "options", b->options);
    w_attr_str(&w, w.f, "units", b->units);
    w_attr_long(&w, w.f, "dim", b->dim);
    w_attr_long(&w, w.f, "n", (long long)n);
    w_attr_long(&w, w.f, "nb", (long long)b->nb);
    w_attr_long(&w, w.f, "nm", (long long)b->nm);
    w_attr_long(&w, w.f, "ninode", (long long)b->ninode);
    w_attr_long(&w, w.f, "nrec", (long long)b->nrec);
    w_attr_long(&w, w.f, "ndof_full", (long long)b->ndof_full);
    w_attr_long(&w, w.f, "ngauge", (long long)b->ngauge);
    w_mat(&w, "K", n, n, b->K);
    w_mat(&w, "M", n, n, b->M);
    w_longs(&w, "interface/dof_node", b->nb, b->bnode);
    w_ints(&w, "interface/dof_comp", b->nb, b->bcomp);
    w_longs(&w, "interface/node", b->ninode, b->inode);
    /* ixyz is 3 per node, already row-major (ninode, 3). */
    const hsize_t dxyz[2] = {b->ninode, 3};
    w_ds(&w, "interface/xyz", 2, dxyz, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, b->ixyz);
    w_vec(&w, "modes/freq_hz", b->nm, b->freq_hz);
    w_scalar(&w, "inertia/mass", b->mass);
    w_vec(&w, "inertia/first_moment", 3, b->first_moment);
    w_mat(&w, "inertia/J", 3, 3, b->inertia);
    w_mat(&w, "inertia/Ct", 3, n, b->Ct);
    w_mat(&w, "inertia/Cr", 3, n, b->Cr);
    w_field(&w, b);
    if (!w.failed) {
        hid_t g = H5Gopen2(w.f, "inertia", H5P_DEFAULT);
        w_attr_long(&w, g, "have_field_mass", b->have_field_mass);
        H5Gclose(g);
    }
    w_scalar(&w, "checks/rigid_residual", b->check_rigid_residual);
    w_scalar(&w, "checks/rigid_repro", b->check_rigid_repro);
    w_scalar(&w, "checks/mass_rel", b->check_mass_rel);
    w_scalar(&w, "checks/com_rel", b->check_com_rel);
    w_scalar(&w, "checks/inertia_rel", b->check_inertia_rel);
    w_scalar(&w, "checks/ortho", b->check_ortho);
    w_scalar(&w, "checks/sturm_missed", b->check_sturm_missed);
    if (b->Kw) w_blocks(&w, "geometric/Kw", 6, n, b->Kw);
    if (b->Kb) w_blocks(&w, "geometric/Kb", b->nb, n, b->Kb);
    if (b->nrec) {
        w_longs(&w, "recovery/node", b->nrec, b->rnode);
        w_ints(&w, "recovery/comp", b->nrec, b->rcomp);
        w_mat(&w, "recovery/T", b->nrec, n, b->Trec);
        const hsize_t drx[2] = {b->nrec, 3};     /* rxyz: row-major (nrec, 3) */
        w_ds(&w, "recovery/xyz", 2, drx, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, b->rxyz);
    }
    if (b->ngauge) {
        w_longs(&w, "recovery/gauge_elem", b->ngauge, b->gelem);
        const hsize_t dg[2] = {b->ngauge, 3};
        w_ds(&w, "recovery/gauge_xi", 2, dg, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, b->gxi);
        w_mat(&w, "recovery/strain", 6 * b->ngauge, n, b->Erec);
        w_mat(&w, "recovery/stress", 6 * b->ngauge, n, b->Srec);
    }
    if (H5Fclose(w.f) < 0) wfail(&w, "the file (closing)");
    if (w.failed) {
        unlink(tmp);
        return fx_ctx_code(ctx);
    }
    return fx_rename_into_place(tmp, path, ctx);
}

/* ---- reading ---------------------------------------------------------- */
typedef struct rd {
    hid_t f;
    fx_ctx *ctx;
    const char *path;
    int failed;
} rd;

static void rfail(rd *r, const char *fmt, const char *a, const char *b)
{
    if (!r->failed) {
        char msg[512];
        snprintf(msg, sizeof msg, fmt, a, b);
        FX_FAIL_IN(r->ctx, FX_EPARSE, r->path, 0, "not a valid reduced-body file: %s", msg);
    }
    r->failed = 1;
}

static long long r_attr_long(rd *r, const char *name)
{
    long long v = 0;
    if (r->failed) return 0;
    hid_t a = H5Aexists(r->f, name) > 0 ? H5Aopen(r->f, name, H5P_DEFAULT) : -1;
    if (a < 0 || H5Aread(a, H5T_NATIVE_LLONG, &v) < 0)
        rfail(r, "attribute '%s' is missing or not an integer%s", name, "");
    if (a >= 0) H5Aclose(a);
    return v;
}

/* A string attribute of any length up to 1 MiB (malloc'ed), or NULL. */
static char *r_attr_str(rd *r, hid_t loc, const char *name)
{
    if (r->failed) return NULL;
    char *tmp = NULL;
    hid_t a = H5Aexists(loc, name) > 0 ? H5Aopen(loc, name, H5P_DEFAULT) : -1;
    hid_t t = a >= 0 ? H5Aget_type(a) : -1;
    if (t < 0 || H5Tget_class(t) != H5T_STRING || H5Tis_variable_str(t) > 0) {
        rfail(r, "attribute '%s' is missing or not a fixed-length string%s", name, "");
    } else if (H5Tget_size(t) > (1 << 20)) {
        rfail(r, "attribute '%s' is longer than 1 MiB%s", name, "");
    } else {
        tmp = calloc(H5Tget_size(t) + 1, 1);
        hid_t mt = H5Tcopy(t);
        if (!tmp || H5Aread(a, mt, tmp) < 0) {
            rfail(r, "attribute '%s' cannot be read%s", name, "");
            free(tmp);
            tmp = NULL;
        }
        H5Tclose(mt);
    }
    if (t >= 0) H5Tclose(t);
    if (a >= 0) H5Aclose(a);
    return tmp;
}

/* Does every link of the path "a/b/c" exist? */
static int path_exists(hid_t f, const char *name)
{
    char buf[256];
    snprintf(buf, sizeof buf, "%s", name);
    for (char *p = buf;; p++) {
        if (*p != '/' && *p != '\0') continue;
        const char c = *p;
        *p = '\0';
        if (H5Lexists(f, buf, H5P_DEFAULT) <= 0) return 0;
        if (!c) return 1;
        *p = c;
    }
}

/* Reads dataset `name`, which must have exactly the given shape. */
static void r_ds(rd *r, const char *name, int rank, const hsize_t *dims, hid_t mtype,
                 void *buf)
{
    if (r->failed) return;
    if (!path_exists(r->f, name)) {
        rfail(r, "dataset '%s' is missing%s", name, "");
        return;
    }
    hid_t d = H5Dopen2(r->f, name, H5P_DEFAULT);
    hid_t s = d >= 0 ? H5Dget_space(d) : -1;
    if (s < 0) {
        rfail(r, "dataset '%s' cannot be opened%s", name, "");
        if (d >= 0) H5Dclose(d);
        return;
    }
    hsize_t got[8] = {0};
    int grank = H5Sget_simple_extent_ndims(s);
    if (grank >= 0 && grank <= 8) H5Sget_simple_extent_dims(s, got, NULL);
    int ok = grank == rank;
    for (int k = 0; ok && k < rank; k++) ok = got[k] == dims[k];
    if (!ok) {
        char want[96] = "", have[96] = "";
        for (int k = 0; k < rank; k++)
            snprintf(want + strlen(want), sizeof want - strlen(want), "%s%llu", k ? " x " : "",
                     (unsigned long long)dims[k]);
        for (int k = 0; k < grank && k < 8; k++)
            snprintf(have + strlen(have), sizeof have - strlen(have), "%s%llu", k ? " x " : "",
                     (unsigned long long)got[k]);
        char both[200];
        snprintf(both, sizeof both, "%s, expected %s", grank ? have : "scalar",
                 rank ? want : "scalar");
        rfail(r, "dataset '%s' has shape %s", name, both);
    } else {
        hsize_t count = 1;
        for (int k = 0; k < rank; k++) count *= dims[k];
        if (count && H5Dread(d, mtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) < 0)
            rfail(r, "dataset '%s' cannot be read (damaged file?)%s", name, "");
    }
    H5Sclose(s);
    H5Dclose(d);
}

static double r_scalar(rd *r, const char *name)
{
    double v = NAN;
    r_ds(r, name, 0, NULL, H5T_NATIVE_DOUBLE, &v);
    return v;
}

/* nblk blocks n x n (stored (nblk, n, n)) into A, block p at A + p n n. */
static void r_blocks(rd *r, const char *name, size_t nblk, size_t n, double *A)
{
    if (r->failed) return;
    double *t = fx_malloc(r->ctx, nblk * n * n + 1, sizeof *t);
    if (!t) {
        r->failed = 1;
        return;
    }
    const hsize_t d[3] = {nblk, n, n};
    r_ds(r, name, 3, d, H5T_NATIVE_DOUBLE, t);
    for (size_t p = 0; !r->failed && p < nblk; p++)
        for (size_t i = 0; i < n; i++)
            for (size_t j = 0; j < n; j++) A[p * n * n + i + j * n] = t[(p * n + i) * n + j];
    free(t);
}

static void r_mat(rd *r, const char *name, size_t rows, size_t cols, double *A)
{
    if (r->failed) return;
    double *t = fx_malloc(r->ctx, (rows && cols) ? rows * cols : 1, sizeof *t);
    if (!t) {
        r->failed = 1;
        return;
    }
    const hsize_t d[2] = {rows, cols};
    r_ds(r, name, 2, d, H5T_NATIVE_DOUBLE, t);
    for (size_t j = 0; j < cols; j++)
        for (size_t i = 0; i < rows; i++) A[i + j * rows] = t[i * cols + j];
    free(t);
}

fx_code red_body_read(const char *path, red_body **out, fx_ctx *ctx)
{
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    if (access(path, R_OK) != 0)
        return FX_FAIL_IN(ctx, FX_EIO, path, 0, "cannot read the file");
    if (H5Fis_hdf5(path) <= 0)
        return FX_FAIL_IN(ctx, FX_EPARSE, path, 0, "not a reduced-body file: not an HDF5 "
                          "file (or its header is damaged)");
    rd r = {.ctx = ctx, .path = path};
    r.f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    if (r.f < 0)
        return FX_FAIL_IN(ctx, FX_EPARSE, path, 0, "HDF5 cannot open the file (damaged or "
                          "truncated?)");
    red_body *b = NULL;
    char *fmt = r_attr_str(&r, r.f, "format");
    if (!r.failed && strcmp(fmt, RED_FORMAT)) rfail(&r, "format is \"%s\", expected \"%s\"", fmt, RED_FORMAT);
    free(fmt);
    const long long ver = r_attr_long(&r, "format_version");
    if (!r.failed && (ver < RED_FORMAT_OLDEST || ver > RED_FORMAT_VERSION)) {
        FX_FAIL_IN(ctx, FX_EUNSUP, path, 0, "reduced-body format version %lld; this flexcms "
                   "(%s) reads versions %d to %d: %s", ver, FX_VERSION, RED_FORMAT_OLDEST,
                   RED_FORMAT_VERSION,
                   ver > RED_FORMAT_VERSION ? "written by a newer flexcms" :
                                              "an older file, reduce the model again");
        r.failed = 1;
    }
    const long long dim = r_attr_long(&r, "dim"), n = r_attr_long(&r, "n");
    const long long nb = r_attr_long(&r, "nb"), nm = r_attr_long(&r, "nm");
    const long long ninode = r_attr_long(&r, "ninode"), nrec = r_attr_long(&r, "nrec");
    const long long nfull = r_attr_long(&r, "ndof_full");
    if (!r.failed && nfull < n) {
        char sf[32], sn[32];
        snprintf(sf, sizeof sf, "%lld", nfull);
        snprintf(sn, sizeof sn, "%lld", n);
        rfail(&r, "ndof_full = %s is below the n = %s reduced coordinates", sf, sn);
    }
    if (!r.failed && (nb < 1 || nm < 0 || n != nb + nm || ninode < 1 || ninode > nb ||
                      nrec < 0 || n > 1000000 || nrec > 1000000000LL))
        rfail(&r, "sizes n, nb, nm, ninode, nrec are inconsistent%s%s", "", "");
    /* Datasets are written contiguous and uncompressed: sizes that the file
     * cannot hold (compressed zeros, a truncated file) are refused before
     * anything is allocated (n = 6000 in 49 KB took 43 s and 5.5 GB). */
    struct stat sb;
    const double need = 8.0 * ((double)n * (double)n * 11 + (double)nrec * (double)n);
    if (!r.failed && stat(path, &sb) == 0 && need > (double)sb.st_size) {
        char sn[32], sz[64];
        snprintf(sn, sizeof sn, "%lld", n);
        snprintf(sz, sizeof sz, "%.3g bytes for %lld", need, (long long)sb.st_size);
        rfail(&r, "n = %s declares more data than the file holds (%s); flexcms writes its "
              "datasets uncompressed", sn, sz);
    }
    if (!r.failed &&
        red_body_alloc(&b, (int)dim, (size_t)nb, (size_t)nm, (size_t)ninode, (size_t)nrec, ctx))
        r.failed = 1;
    if (!r.failed) {
        const size_t N = (size_t)n;
        b->ndof_full = (size_t)nfull;
        char *src = r_attr_str(&r, r.f, "source"), *opt = r_attr_str(&r, r.f, "options");
        char *units = r_attr_str(&r, r.f, "units");
        if (!r.failed && red_body_set_provenance(b, src, opt, units, ctx)) r.failed = 1;
        free(src);
        free(opt);
        free(units);
        r_mat(&r, "K", N, N, b->K);
        r_mat(&r, "M", N, N, b->M);
        hsize_t d1[1] = {(hsize_t)nb};
        r_ds(&r, "interface/dof_node", 1, d1, H5T_NATIVE_LONG, b->bnode);
        r_ds(&r, "interface/dof_comp", 1, d1, H5T_NATIVE_INT, b->bcomp);
        d1[0] = (hsize_t)ninode;
        r_ds(&r, "interface/node", 1, d1, H5T_NATIVE_LONG, b->inode);
        const hsize_t dxyz[2] = {(hsize_t)ninode, 3};
        r_ds(&r, "interface/xyz", 2, dxyz, H5T_NATIVE_DOUBLE, b->ixyz);
        d1[0] = (hsize_t)nm;
        r_ds(&r, "modes/freq_hz", 1, d1, H5T_NATIVE_DOUBLE, b->freq_hz);
        b->mass = r_scalar(&r, "inertia/mass");
        d1[0] = 3;
        r_ds(&r, "inertia/first_moment", 1, d1, H5T_NATIVE_DOUBLE, b->first_moment);
        r_mat(&r, "inertia/J", 3, 3, b->inertia);
        r_mat(&r, "inertia/Ct", 3, N, b->Ct);
        r_mat(&r, "inertia/Cr", 3, N, b->Cr);
        double *t = r.failed ? NULL : fx_malloc(ctx, 9 * N * N, sizeof *t);
        if (!r.failed && !t) r.failed = 1;
        const hsize_t ds[4] = {3, 3, N, N}, dx[3] = {3, 3, N};
        r_ds(&r, "inertia/S", 4, ds, H5T_NATIVE_DOUBLE, t);
        for (size_t a = 0; !r.failed && a < 3; a++)
            for (size_t c = 0; c < 3; c++)
                for (size_t i = 0; i < N; i++)
                    for (size_t j = 0; j < N; j++)
                        b->S[(a + 3 * c) * N * N + i + j * N] = t[((a * 3 + c) * N + i) * N + j];
        r_ds(&r, "inertia/sx", 3, dx, H5T_NATIVE_DOUBLE, t);
        for (size_t a = 0; !r.failed && a < 3; a++)
            for (size_t c = 0; c < 3; c++)
                for (size_t j = 0; j < N; j++)
                    b->sx[(a + 3 * c) * N + j] = t[(a * 3 + c) * N + j];
        free(t);
        if (!r.failed) {
            hid_t g = H5Gopen2(r.f, "inertia", H5P_DEFAULT);
            long long v = 0;
            hid_t a = g >= 0 && H5Aexists(g, "have_field_mass") > 0
                          ? H5Aopen(g, "have_field_mass", H5P_DEFAULT) : -1;
            if (a < 0 || H5Aread(a, H5T_NATIVE_LLONG, &v) < 0)
                rfail(&r, "attribute 'inertia/have_field_mass' is missing%s%s", "", "");
            b->have_field_mass = (int)v;
            if (a >= 0) H5Aclose(a);
            if (g >= 0) H5Gclose(g);
        }
        b->check_rigid_residual = r_scalar(&r, "checks/rigid_residual");
        b->check_rigid_repro = r_scalar(&r, "checks/rigid_repro");
        b->check_mass_rel = r_scalar(&r, "checks/mass_rel");
        b->check_com_rel = r_scalar(&r, "checks/com_rel");
        b->check_inertia_rel = r_scalar(&r, "checks/inertia_rel");
        b->check_ortho = r_scalar(&r, "checks/ortho");
        /* The Sturm check came later in format 1: absent means not counted. */
        b->check_sturm_missed = path_exists(r.f, "checks/sturm_missed")
                                    ? r_scalar(&r, "checks/sturm_missed") : NAN;
        /* Gauges came later in format 1: a file without them has none. */
        long long ngauge = 0;
        if (!r.failed && H5Aexists(r.f, "ngauge") > 0) ngauge = r_attr_long(&r, "ngauge");
        if (!r.failed && (ngauge < 0 || ngauge > 10000000))
            rfail(&r, "attribute 'ngauge' is out of range%s%s", "", "");
        if (!r.failed && ngauge && red_body_alloc_gauges(b, (size_t)ngauge, ctx)) r.failed = 1;
        if (!r.failed && ngauge) {
            d1[0] = (hsize_t)ngauge;
            r_ds(&r, "recovery/gauge_elem", 1, d1, H5T_NATIVE_LONG, b->gelem);
            const hsize_t dg[2] = {(hsize_t)ngauge, 3};
            r_ds(&r, "recovery/gauge_xi", 2, dg, H5T_NATIVE_DOUBLE, b->gxi);
            r_mat(&r, "recovery/strain", 6 * (size_t)ngauge, N, b->Erec);
            r_mat(&r, "recovery/stress", 6 * (size_t)ngauge, N, b->Srec);
        }
        if (!r.failed && ver >= 2 && path_exists(r.f, "geometric/Kw")) {
            if (red_body_alloc_geometric(b, ctx)) r.failed = 1;
            r_blocks(&r, "geometric/Kw", 6, N, b->Kw);
            /* format 2: Kw alone */
            if (ver >= 3) r_blocks(&r, "geometric/Kb", b->nb, N, b->Kb);
            else if (!r.failed) {
                free(b->Kb);
                b->Kb = NULL;
            }
        }
        if (nrec) {
            d1[0] = (hsize_t)nrec;
            r_ds(&r, "recovery/node", 1, d1, H5T_NATIVE_LONG, b->rnode);
            r_ds(&r, "recovery/comp", 1, d1, H5T_NATIVE_INT, b->rcomp);
            r_mat(&r, "recovery/T", (size_t)nrec, N, b->Trec);
            const hsize_t drx[2] = {(hsize_t)nrec, 3};
            if (path_exists(r.f, "recovery/xyz"))  /* older files: NaN */
                r_ds(&r, "recovery/xyz", 2, drx, H5T_NATIVE_DOUBLE, b->rxyz);
        }
    }
    H5Fclose(r.f);
    if (!r.failed && body_check(b, path, ctx)) r.failed = 1;
    if (r.failed) {
        red_body_destroy(&b);
        return fx_ctx_code(ctx) ? fx_ctx_code(ctx) : FX_EPARSE;
    }
    *out = b;
    return FX_OK;
}
