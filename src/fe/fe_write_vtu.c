/* VTK XML output: the mesh as an unstructured grid with point data, and
 * ParaView collections (.pvd) for time series.  ASCII with %.17g, so what
 * a reader gets back is bit-identical. */
#include <stdlib.h>
#include <string.h>

#include "fe_read_impl.h"
#include "flexcms/io.h"

/* VTK cell types; flexcms's node order (Abaqus) is VTK's for all of them. */
static int vtk_cell_type(fe_elem_type t)
{
    switch (t) {
    case FE_TRUSS2: case FE_BEAM2: case FE_BEAM2_TIM: return 3;   /* VTK_LINE */
    case FE_T3: case FE_S3: return 5;                             /* TRIANGLE */
    case FE_Q4: case FE_S4: return 9;                             /* QUAD */
    case FE_T6: return 22;                                        /* QUADRATIC_TRIANGLE */
    case FE_Q8: case FE_S8: return 23;                            /* QUADRATIC_QUAD */
    case FE_TET4: return 10;
    case FE_TET10: return 24;
    case FE_HEX8: return 12;
    case FE_HEX20: return 25;
    default: return 0;
    }
}

static void xml_text(FILE *fp, const char *s)
{
    for (; *s; s++) {
        switch (*s) {
        case '&': fputs("&amp;", fp); break;
        case '<': fputs("&lt;", fp); break;
        case '>': fputs("&gt;", fp); break;
        case '"': fputs("&quot;", fp); break;
        default: fputc(*s, fp);
        }
    }
}

fx_code fe_system_nodal_field(const fe_system *s, const double *u, int first, double *out,
                              fx_ctx *ctx)
{
    const fe_model *m = fe_system_model(s);
    if (!m) return FX_FAIL(ctx, FX_EINVAL, "nodal field: the system has no geometry");
    if (first != FE_UX && first != FE_RX)
        return FX_FAIL(ctx, FX_EINVAL, "nodal field: first component must be UX or RX");
    const size_t nall = fe_system_nall(s), nn = fe_model_nnodes(m);
    const cholmod_sparse *T = fe_system_T(s);
    double *uall = NULL;
    if (T) {
        if (!(uall = fx_malloc(ctx, nall, sizeof *uall))) return fx_ctx_code(ctx);
        fx_code rc = fx_sparse_mult(T, 0, 1.0, u, fe_system_ndof(s), 0.0, uall, nall, 1, ctx);
        if (rc) {
            free(uall);
            return rc;
        }
    }
    const double *v = T ? uall : u;
    memset(out, 0, 3 * nn * sizeof *out);
    for (size_t k = 0; k < nall; k++) {
        const int c = fe_system_all_comp(s, k) - first;
        if (c < 0 || c > 2) continue;
        const long i = fe_model_node_index(m, fe_system_all_node(s, k));
        if (i >= 0) out[3 * (size_t)i + (size_t)c] = v[k];
    }
    free(uall);
    return FX_OK;
}

fx_code fe_model_write_vtu(const fe_model *m, const char *path, const fe_point_field *fields,
                           size_t nfields, fx_ctx *ctx)
{
    const size_t nn = fe_model_nnodes(m), ne = fe_model_nelements(m);
    for (size_t f = 0; f < nfields; f++)
        if (fields[f].ncomp != 1 && fields[f].ncomp != 3)
            return FX_FAIL(ctx, FX_EINVAL, "VTU field '%s': %d components (want 1 or 3)",
                           fields[f].name, fields[f].ncomp);
    for (size_t e = 0; e < ne; e++) {
        fe_element_view v;
        fe_model_element(m, e, &v);
        for (int a = 0; a < v.nnodes; a++)
            if (fe_model_node_index(m, v.nodes[a]) < 0)
                return FX_FAIL_IN(ctx, FX_EINVAL, path, 0, "element %ld names node %ld, "
                                  "which does not exist", v.id, v.nodes[a]);
    }
    fx_ofile *of = NULL;
    fx_code rc = fx_ofile_open(&of, path, ctx);
    if (rc) return rc;
    FILE *fp = fx_ofile_stream(of);
    fprintf(fp, "<?xml version=\"1.0\"?>\n"
                "<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" "
                "byte_order=\"LittleEndian\">\n<UnstructuredGrid>\n"
                "<Piece NumberOfPoints=\"%zu\" NumberOfCells=\"%zu\">\n", nn, ne);
    fprintf(fp, "<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" "
                "format=\"ascii\">\n");
    for (size_t i = 0; i < nn; i++) {
        const double *x = fe_model_node_xyz(m, i);
        fprintf(fp, "%.17g %.17g %.17g\n", x[0], x[1], x[2]);
    }
    fprintf(fp, "</DataArray>\n</Points>\n<Cells>\n"
                "<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n");
    size_t off = 0;
    for (size_t e = 0; e < ne; e++) {
        fe_element_view v;
        fe_model_element(m, e, &v);
        for (int a = 0; a < v.nnodes; a++)
            fprintf(fp, "%ld%c", fe_model_node_index(m, v.nodes[a]),
                    a + 1 < v.nnodes ? ' ' : '\n');
    }
    fprintf(fp, "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n");
    for (size_t e = 0; e < ne; e++) {
        fe_element_view v;
        fe_model_element(m, e, &v);
        off += (size_t)v.nnodes;
        fprintf(fp, "%zu\n", off);
    }
    fprintf(fp, "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n");
    for (size_t e = 0; e < ne; e++) {
        fe_element_view v;
        fe_model_element(m, e, &v);
        fprintf(fp, "%d\n", vtk_cell_type(v.type));
    }
    fprintf(fp, "</DataArray>\n</Cells>\n<PointData>\n"
                "<DataArray type=\"Int64\" Name=\"node_id\" format=\"ascii\">\n");
    for (size_t i = 0; i < nn; i++) fprintf(fp, "%ld\n", fe_model_node_id(m, i));
    fprintf(fp, "</DataArray>\n");
    for (size_t f = 0; f < nfields; f++) {
        const int nc = fields[f].ncomp;
        fprintf(fp, "<DataArray type=\"Float64\" Name=\"");
        xml_text(fp, fields[f].name);
        fprintf(fp, "\" NumberOfComponents=\"%d\" format=\"ascii\">\n", nc);
        for (size_t i = 0; i < nn; i++)
            for (int c = 0; c < nc; c++)
                fprintf(fp, "%.17g%c", fields[f].values[(size_t)nc * i + (size_t)c],
                        c + 1 < nc ? ' ' : '\n');
        fprintf(fp, "</DataArray>\n");
    }
    fprintf(fp, "</PointData>\n<CellData>\n"
                "<DataArray type=\"Int64\" Name=\"element_id\" format=\"ascii\">\n");
    for (size_t e = 0; e < ne; e++) {
        fe_element_view v;
        fe_model_element(m, e, &v);
        fprintf(fp, "%ld\n", v.id);
    }
    fprintf(fp, "</DataArray>\n<DataArray type=\"Int32\" Name=\"section\" format=\"ascii\">\n");
    for (size_t e = 0; e < ne; e++) {
        fe_element_view v;
        fe_model_element(m, e, &v);
        fprintf(fp, "%d\n", v.section);
    }
    fprintf(fp, "</DataArray>\n</CellData>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n");
    return fx_ofile_commit(&of, ctx);
}

fx_code fe_write_pvd(const char *path, const char *const *files, const double *times,
                     size_t n, fx_ctx *ctx)
{
    fx_ofile *of = NULL;
    fx_code rc = fx_ofile_open(&of, path, ctx);
    if (rc) return rc;
    FILE *fp = fx_ofile_stream(of);
    fprintf(fp, "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" "
                "byte_order=\"LittleEndian\">\n<Collection>\n");
    for (size_t k = 0; k < n; k++) {
        fprintf(fp, "<DataSet timestep=\"%.17g\" group=\"\" part=\"0\" file=\"", times[k]);
        xml_text(fp, files[k]);
        fprintf(fp, "\"/>\n");
    }
    fprintf(fp, "</Collection>\n</VTKFile>\n");
    return fx_ofile_commit(&of, ctx);
}
