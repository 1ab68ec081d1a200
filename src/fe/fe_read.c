/* fe_model_read: the reader by file name or content, and what every mesh
 * reader does at the end (section assignments by element set, checks). */
#include <ctype.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

#include "fe_read_impl.h"
#include "flexcms/io.h"

char *fe__trim(char *s)
{
    while (*s == ' ' || *s == '\t') s++;
    size_t n = strlen(s);
    while (n > 0 && (s[n - 1] == ' ' || s[n - 1] == '\t' || s[n - 1] == '\r')) s[--n] = '\0';
    return s;
}

fx_code fe__check_regular(const char *path, fx_ctx *ctx)
{
    struct stat sb;
    if (stat(path, &sb) == 0 && !S_ISREG(sb.st_mode))
        return FX_FAIL_IN(ctx, FX_EINVAL, path, 0, "not a regular file (a device, pipe or "
                          "folder cannot be read as a model)");
    return FX_OK;
}

int fe__parse_comp(const char *s)
{
    static const char *const names[] = {"UX", "UY", "UZ", "RX", "RY", "RZ"};
    long v;
    if (fx_parse_long(s, &v)) return v >= 1 && v <= 6 ? (int)v : 0;
    for (int k = 0; k < 6; k++)
        if (!strcasecmp(s, names[k])) return k + 1;
    return 0;
}

fx_code fe__ignored_add(fe__ignored *ig, const char *what, int file, long line, fx_ctx *ctx)
{
    for (size_t i = 0; i < ig->n; i++)
        if (!strcmp(ig->item[i].what, what)) {
            ig->item[i].count++;
            return FX_OK;
        }
    if (fx_grow((void **)&ig->item, &ig->cap, ig->n + 1, sizeof *ig->item, ctx) ||
        !(ig->item[ig->n].what = fx_aprintf(ctx, "%s", what)))
        return fx_ctx_code(ctx);
    ig->item[ig->n].count = 1;
    ig->item[ig->n].first_line = line;
    ig->item[ig->n].file = file;
    ig->n++;
    return FX_OK;
}

void fe__ignored_warn(const fe__ignored *ig, const char *const *files, fx_ctx *ctx)
{
    fe__ignored_warn_as(ig, files, "ignored (not supported)", ctx);
}

void fe__ignored_warn_as(const fe__ignored *ig, const char *const *files, const char *label,
                         fx_ctx *ctx)
{
    if (ig->n == 0) return;
    /* every item whole, with its file of any length (a fixed buffer cut the
     * list and, past its end, wrote beyond it) */
    char *buf = NULL;
    size_t len = 0;
    FILE *fp = open_memstream(&buf, &len);
    for (size_t i = 0; fp && i < ig->n; i++) {
        const int f = ig->item[i].file;
        if (f > 0)
            fprintf(fp, "%s%s (%s:%ld", i ? ", " : "", ig->item[i].what, files[f],
                    ig->item[i].first_line);
        else
            fprintf(fp, "%s%s (line %ld", i ? ", " : "", ig->item[i].what,
                    ig->item[i].first_line);
        if (ig->item[i].count > 1) fprintf(fp, ", %ldx", ig->item[i].count);
        fputc(')', fp);
    }
    if (fp && !fclose(fp)) fx_warn(ctx, "%s: %s: %s", files[0], label, buf);
    else fx_warn(ctx, "%s: %s: %zu items (out of memory listing them)", files[0], label, ig->n);
    free(buf);
}

void fe__ignored_free(fe__ignored *ig)
{
    for (size_t i = 0; i < ig->n; i++) free(ig->item[i].what);
    free(ig->item);
    memset(ig, 0, sizeof *ig);
}

static int cmp_long(const void *a, const void *b)
{
    long x = *(const long *)a, y = *(const long *)b;
    return (x > y) - (x < y);
}

void fe__model_unique_nsets(fe_model *m)
{
    for (size_t s = 0; s < m->nnsets; s++) {
        fe__set *set = &m->nsets[s];
        if (!set->n) continue;
        qsort(set->ids, set->n, sizeof *set->ids, cmp_long);
        size_t n = 0;
        for (size_t i = 0; i < set->n; i++)
            if (!n || set->ids[i] != set->ids[n - 1]) set->ids[n++] = set->ids[i];
        set->n = n;
    }
}

fx_code fe__model_set_planar(fe_model *m, fx_ctx *ctx)
{
    for (size_t i = 0; i < m->nnodes; i++)
        if (m->xyz[3 * i + 2] != 0.0)
            return FX_FAIL_IN(ctx, FX_EPARSE, m->source, 0, "planar model: node %ld has "
                              "z = %g (a planar model lies in the x-y plane)",
                              m->node_id[i], m->xyz[3 * i + 2]);
    m->dim = 2;
    return FX_OK;
}

fx_code fe__model_drop_elements(fe_model *m, const unsigned char *drop, fx_ctx *ctx)
{
    fx_idmap *map;
    if (fx_idmap_create(&map, m->nelem, ctx)) return fx_ctx_code(ctx);
    size_t n = 0, nconn = 0;
    for (size_t e = 0; e < m->nelem; e++) {
        if (drop[e]) continue;
        const size_t nn = (size_t)fe_elem_type_nnodes((fe_elem_type)m->elem_type[e]);
        memmove(m->conn + nconn, m->conn + m->elem_first[e], nn * sizeof *m->conn);
        m->elem_id[n] = m->elem_id[e];
        m->elem_type[n] = m->elem_type[e];
        m->elem_tname[n] = m->elem_tname[e];
        m->elem_section[n] = m->elem_section[e];
        m->elem_first[n] = nconn;
        if (fx_idmap_put(map, m->elem_id[n], (long)n, ctx)) {
            fx_idmap_destroy(&map);
            return fx_ctx_code(ctx);
        }
        nconn += nn;
        n++;
    }
    fx_idmap_destroy(&m->elem_map);
    m->elem_map = map;
    m->nelem = n;
    m->nconn = nconn;
    return FX_OK;
}

fx_code fe__read_finish(fe_model *m, const fe_read_opts *opts,
                        void (*describe)(const void *user, size_t e, char *buf,
                                         size_t size),
                        const void *user, fx_ctx *ctx)
{
    for (size_t k = 0; opts && k < opts->nassign; k++) {
        const fe_group_assign *a = &opts->assign[k];
        if (!fe_model_elset(m, a->elset, NULL))
            return FX_FAIL_IN(ctx, FX_EINVAL, m->source, 0, "section assignment: the "
                              "model has no element set (physical group) '%s'", a->elset);
        int imat, isec;
        fe_section sec = a->section;
        if (fe_model_add_material(m, &a->material, &imat, ctx)) return fx_ctx_code(ctx);
        sec.material = imat;
        if (fe_model_add_section(m, &sec, &isec, ctx) ||
            fe_model_assign_section(m, a->elset, isec, ctx))
            return fx_ctx_code(ctx);
    }
    if (opts && opts->mesh_only) return FX_OK;
    for (size_t e = 0; e < m->nelem; e++)
        if (m->elem_section[e] < 0) {
            char where[320] = "";
            if (describe) describe(user, e, where, sizeof where);
            return FX_FAIL_IN(ctx, FX_EINVAL, m->source, 0, "element %ld%s%s has no "
                              "section (material and thickness/area); give one in the "
                              "file or assign one to its element set", m->elem_id[e],
                              *where ? " " : "", where);
        }
    return FX_OK;
}

/* Format by content, for names without a known extension. */
static int sniff(const char *path, fx_ctx *ctx)
{
    FILE *fp = fopen(path, "rb");
    if (!fp) return FX_FAIL_IN(ctx, FX_EIO, path, 0, "cannot open");
    char buf[4096];
    size_t n = fread(buf, 1, sizeof buf - 1, fp);
    fclose(fp);
    buf[n] = '\0';
    for (size_t i = 0; i < n; i++)
        if (!buf[i]) buf[i] = ' ';
    const char *s = buf;
    while (isspace((unsigned char)*s)) s++;
    if (!strncmp(s, "$MeshFormat", 11)) return 'm';
    if (!strncmp(s, "-1", 2)) return 'u';
    if (*s == '*') return 'i';
    return FX_FAIL_IN(ctx, FX_EPARSE, path, 1, "unknown model format: expected an "
                      "Abaqus/CalculiX deck (.inp, keyword lines starting '*'), a gmsh "
                      "mesh (.msh, '$MeshFormat') or an I-DEAS universal file (.unv, "
                      "'-1')");
}

fx_code fe_model_read(const char *path, const fe_read_opts *opts, fe_model **out,
                      fx_ctx *ctx)
{
    const char *dot = strrchr(path, '.');
    const char *slash = strrchr(path, '/');
    int kind = 0;
    if (dot && (!slash || dot > slash)) {
        if (!strcasecmp(dot, ".inp")) kind = 'i';
        else if (!strcasecmp(dot, ".msh")) kind = 'm';
        else if (!strcasecmp(dot, ".unv") || !strcasecmp(dot, ".uff")) kind = 'u';
    }
    if (!kind && (kind = sniff(path, ctx)) < 0) return (fx_code)kind;
    switch (kind) {
    case 'i': return fe_model_read_inp(path, opts, out, ctx);
    case 'm': return fe_model_read_msh(path, opts, out, ctx);
    default: return fe_model_read_unv(path, opts, out, ctx);
    }
}
