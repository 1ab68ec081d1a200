/* flexcms export: every matrix of a reduced body as Matrix Market. */
#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "cli.h"
#include "commands.h"
#include "flexcms/fe.h"
#include "flexcms/io.h"
#include "flexcms/reduce.h"

static const char help[] =
    "Usage: flexcms export [OPTIONS] BODY.h5 --mtx DIR\n"
    "\n"
    "Writes every matrix of a reduced body as a Matrix Market 'array' file\n"
    "in DIR (created if needed): K.mtx, M.mtx (n x n), Ct.mtx, Cr.mtx (3 x n),\n"
    "J.mtx (3 x 3), first_moment.mtx (3 x 1), freq_hz.mtx (nm x 1),\n"
    "interface_xyz.mtx (ninode x 3), and the text maps interface_dofs.txt\n"
    "(one 'node component' line per interface DOF, in reduced order); with\n"
    "recovery data T_recovery.mtx (nrec x n) and recovery_dofs.txt; with\n"
    "gauges strain.mtx, stress.mtx (6 ngauge x n) and gauges.txt; with\n"
    "field mass data S_ab.mtx (n x n, a, b in x y z) and sx.mtx (9 x n, row\n"
    "a + 3 b).  Each file is written atomically.\n"
    "\n"
    "Options:\n"
    "      --mtx DIR    output folder\n" CLI_COMMON_HELP;

/* Where the files go and what their headers say. */
typedef struct export_to {
    const char *dir;
    char *note;                  /* "from reduced body SRC ..."          */
    size_t nfiles;
    fx_ctx *ctx;
} export_to;

/* DIR/name (free it), counted; NULL when out of memory (recorded). */
static char *out_path(export_to *e, const char *name)
{
    char *p = fx_aprintf(e->ctx, "%s/%s", e->dir, name);
    if (p) e->nfiles++;
    return p;
}

static fx_code write_dense(export_to *e, const char *name, const double *a, size_t m,
                           size_t n, size_t ld)
{
    char *p = out_path(e, name);
    fx_code rc = p ? fx_mm_write_dense(p, a, m, n, ld, e->note, e->ctx) : fx_ctx_code(e->ctx);
    free(p);
    return rc;
}

static fx_code write_dofs(export_to *e, const char *name, const long *node, const int *comp,
                          size_t n, const char *what)
{
    fx_ofile *of = NULL;
    char *p = out_path(e, name);
    fx_code rc = p ? fx_ofile_open(&of, p, e->ctx) : fx_ctx_code(e->ctx);
    free(p);
    if (rc) return rc;
    FILE *fp = fx_ofile_stream(of);
    fprintf(fp, "# %s: node component (1..6 = UX UY UZ RX RY RZ), one line per DOF\n", what);
    for (size_t k = 0; k < n; k++) fprintf(fp, "%ld %d\n", node[k], comp[k]);
    return fx_ofile_commit(&of, e->ctx);
}

static fx_code write_gauges(export_to *e, const red_body *b)
{
    fx_ofile *of = NULL;
    char *p = out_path(e, "gauges.txt");
    fx_code rc = p ? fx_ofile_open(&of, p, e->ctx) : fx_ctx_code(e->ctx);
    free(p);
    if (rc) return rc;
    FILE *fp = fx_ofile_stream(of);
    fprintf(fp, "# gauge: element xi1 xi2 xi3; rows 6 g .. 6 g + 5 of strain.mtx and "
            "stress.mtx (xx yy zz xy xz yz)\n");
    for (size_t g = 0; g < b->ngauge; g++)
        fprintf(fp, "%ld %.17g %.17g %.17g\n", b->gelem[g], b->gxi[3 * g], b->gxi[3 * g + 1],
                b->gxi[3 * g + 2]);
    return fx_ofile_commit(&of, e->ctx);
}

static fx_code export_all(const red_body *b, export_to *e)
{
    const size_t n = b->n;
    fx_ctx *ctx = e->ctx;
    fx_code rc;
    if ((rc = write_dense(e, "K.mtx", b->K, n, n, n)) ||
        (rc = write_dense(e, "M.mtx", b->M, n, n, n)) ||
        (rc = write_dense(e, "Ct.mtx", b->Ct, 3, n, 3)) ||
        (rc = write_dense(e, "Cr.mtx", b->Cr, 3, n, 3)) ||
        (rc = write_dense(e, "J.mtx", b->inertia, 3, 3, 3)) ||
        (rc = write_dense(e, "first_moment.mtx", b->first_moment, 3, 1, 3)) ||
        (rc = write_dense(e, "freq_hz.mtx", b->freq_hz, b->nm, 1, b->nm ? b->nm : 1)) ||
        (rc = write_dofs(e, "interface_dofs.txt", b->bnode, b->bcomp, b->nb,
                         "interface DOFs of the reduced coordinates")))
        return rc;
    /* ixyz is 3 per node: column-major 3 x ninode, transposed here. */
    double *xyz = fx_malloc(ctx, 3 * b->ninode, sizeof *xyz);
    if (!xyz) return fx_ctx_code(ctx);
    for (size_t i = 0; i < b->ninode; i++)
        for (int a = 0; a < 3; a++) xyz[i + a * b->ninode] = b->ixyz[3 * i + a];
    rc = write_dense(e, "interface_xyz.mtx", xyz, b->ninode, 3, b->ninode);
    free(xyz);
    if (rc) return rc;
    if (b->nrec &&
        ((rc = write_dense(e, "T_recovery.mtx", b->Trec, b->nrec, n, b->nrec)) ||
         (rc = write_dofs(e, "recovery_dofs.txt", b->rnode, b->rcomp, b->nrec,
                          "rows of T_recovery.mtx"))))
        return rc;
    if (b->ngauge &&
        ((rc = write_dense(e, "strain.mtx", b->Erec, 6 * b->ngauge, n, 6 * b->ngauge)) ||
         (rc = write_dense(e, "stress.mtx", b->Srec, 6 * b->ngauge, n, 6 * b->ngauge)) ||
         (rc = write_gauges(e, b))))
        return rc;
    if (b->have_field_mass) {
        static const char *const ax = "xyz";
        for (int a = 0; a < 3; a++)
            for (int c = 0; c < 3; c++) {
                const char name[] = {'S', '_', ax[a], ax[c], '.', 'm', 't', 'x', '\0'};
                if ((rc = write_dense(e, name, b->S + (size_t)(a + 3 * c) * n * n, n, n, n)))
                    return rc;
            }
        /* sx is 9 rows of n: row a + 3 b at sx + (a + 3 b) n. */
        double *t = fx_malloc(ctx, 9 * n, sizeof *t);
        if (!t) return fx_ctx_code(ctx);
        for (size_t r = 0; r < 9; r++)
            for (size_t j = 0; j < n; j++) t[r + 9 * j] = b->sx[r * n + j];
        rc = write_dense(e, "sx.mtx", t, 9, n, 9);
        free(t);
    }
    return rc;
}

int cmd_export(int argc, char **argv)
{
    static const struct option opts[] = {{"mtx", required_argument, NULL, 'm'},
                                         CLI_COMMON_OPTIONS, {NULL, 0, NULL, 0}};
    cli_common co = {0};
    int help_shown = 0, c;
    const char *dir = NULL;
    optind = 1;
    while ((c = getopt_long(argc, argv, CLI_COMMON_SHORT, opts, NULL)) != -1) {
        if (c == 'm') dir = optarg;
        else if (!cli_common_option(c, &co, &help_shown, help)) return cli_bad_option("export");
    }
    if (help_shown) return CLI_OK;
    if (argc - optind != 1)
        return cli_usage_error("export", "expected one BODY file, got %d arguments",
                               argc - optind);
    if (!dir) return cli_usage_error("export", "--mtx DIR is required");
    const char *path = argv[optind];
    fx_ctx *ctx = fx_ctx_create();
    if (!ctx) {
        fprintf(stderr, "flexcms export: out of memory\n");
        return CLI_FAILED;
    }
    cli_common_apply(&co, ctx);
    red_body *b = NULL;
    export_to e = {.dir = dir, .ctx = ctx};
    int status = CLI_OK;
    if (red_body_read(path, &b, ctx)) {
        status = cli_fail("export", ctx);
    } else if (mkdir(dir, 0777) != 0 && errno != EEXIST) {
        FX_FAIL_IN(ctx, FX_EIO, dir, 0, "cannot create the output folder: %s",
                   strerror(errno));
        status = cli_fail("export", ctx);
    } else if (!(e.note = fx_aprintf(ctx, "from reduced body %s (see docs/body-file.md)",
                                     path)) ||
               export_all(b, &e)) {
        status = cli_fail("export", ctx);
    } else if (co.json) {
        cli_json j;
        cli_json_begin(&j, stdout);
        cli_json_str(&j, "file", path);
        cli_json_str(&j, "dir", dir);
        cli_json_int(&j, "files", (long long)e.nfiles);
        cli_json_end(&j);
    } else if (!co.quiet) {
        printf("%s: %zu files written to %s\n", path, e.nfiles, dir);
    }
    free(e.note);
    red_body_destroy(&b);
    fx_ctx_destroy(&ctx);
    return status;
}
