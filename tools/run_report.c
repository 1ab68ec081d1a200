/* flexcms run: the results of a pipeline as report.md, results.json, CSV
 * tables and SVG plots, from the stages' --json outputs. */
#include <ctype.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include <cmark-gfm-core-extensions.h>
#include <cmark-gfm.h>
#include <strings.h>

#include "cli.h"
#include "flexcms/dyn.h"
#include "flexcms/io.h"
#include "flexcms/plot.h"
#include "fx_config.h"
#include "run.h"

/* ---- JSON access ------------------------------------------------------ */
struct fy_document *run_json_load(const char *path)
{
    struct fy_parse_cfg cfg = {0};
    cfg.flags = FYPCF_QUIET | FYPCF_JSON_FORCE;
    FILE *fp = fopen(path, "r");
    if (!fp) return NULL;
    fclose(fp);
    return fy_document_build_from_file(&cfg, path);
}

static struct fy_node *run_json_get(struct fy_document *d, const char *path)
{
    struct fy_node *root = d ? fy_document_root(d) : NULL;
    return root ? fy_node_by_path(root, path, FY_NT, FYNWF_DONT_FOLLOW) : NULL;
}

static int node_num(struct fy_node *n, double *v)
{
    const char *s = n && fy_node_is_scalar(n) ? fy_node_get_scalar0(n) : NULL;
    if (!s || !strcmp(s, "null")) return 0;
    return fx_parse_double(s, v);
}

int run_json_num(struct fy_document *d, const char *path, double *v)
{
    return node_num(run_json_get(d, path), v);
}

static const char *run_json_str(struct fy_document *d, const char *path)
{
    struct fy_node *n = run_json_get(d, path);
    return n && fy_node_is_scalar(n) ? fy_node_get_scalar0(n) : NULL;
}

static size_t node_nums(struct fy_node *n, double *v, size_t max)
{
    if (!n || !fy_node_is_sequence(n)) return 0;
    size_t k = 0;
    void *it = NULL;
    struct fy_node *item;
    while (k < max && (item = fy_node_sequence_iterate(n, &it)))
        if (!node_num(item, &v[k++])) v[k - 1] = NAN;
    return k;
}

size_t run_json_nums(struct fy_document *d, const char *path, double *v, size_t max)
{
    return node_nums(run_json_get(d, path), v, max);
}

/* ---- Markdown: text from the user's files stays text ---------------------
 * Every name, title, value and path a pipeline, study or stage output holds
 * goes through md_text (markup characters backslash-escaped, so it can open
 * no link, emphasis, HTML, entity or table cell), md_code (a code span fenced by
 * more backticks than it holds) or md_url (a link destination). */
/* What can open markup in running text or a table cell (CommonMark and
 * GFM tables; other punctuation only matters at the start of a line, where
 * no user text is written). */
#define MD_SPECIAL "\\`*_[]<>|~&!"

static void md_text_n(FILE *md, const char *s, size_t n)
{
    for (size_t i = 0; s && i < n && s[i]; i++) {
        if (s[i] == '\n' || s[i] == '\r') fputc(' ', md);
        else {
            /* an underscore between letters or digits opens no emphasis */
            const int word = s[i] == '_' && i > 0 && isalnum((unsigned char)s[i - 1]) &&
                             i + 1 < n && isalnum((unsigned char)s[i + 1]);
            if (strchr(MD_SPECIAL, s[i]) && !word) fputc('\\', md);
            fputc(s[i], md);
        }
    }
}

static void md_text(FILE *md, const char *s)
{
    md_text_n(md, s, SIZE_MAX);
}

/* "| a | b |" with each cell as text: n cells from the NULL-free list. */
static void md_cells(FILE *md, size_t n, const char *const *cell)
{
    for (size_t i = 0; i < n; i++) {
        fputs(i ? " | " : "| ", md);
        md_text(md, cell[i]);
    }
    fputs(" |", md);
}

/* A code span; in a table cell (cell != 0) '|' is escaped, which GFM
 * tables require even inside code. */
static void md_code(FILE *md, const char *s, int cell)
{
    size_t run = 0, longest = 0;
    for (const char *c = s; *c; c++) {
        run = *c == '`' ? run + 1 : 0;
        if (run > longest) longest = run;
    }
    const size_t n = strlen(s);
    const int pad = n && (s[0] == '`' || s[n - 1] == '`' || s[0] == ' ');
    for (size_t i = 0; i <= longest; i++) fputc('`', md);
    if (pad) fputc(' ', md);
    for (; *s; s++) {
        if (*s == '\n' || *s == '\r') fputc(' ', md);
        else if (*s == '|' && cell) fputs("\\|", md);
        else fputc(*s, md);
    }
    if (pad) fputc(' ', md);
    for (size_t i = 0; i <= longest; i++) fputc('`', md);
}

/* A link destination in <...> (spaces allowed; < > \ escaped). */
static void md_url(FILE *md, const char *s)
{
    fputc('<', md);
    for (; *s; s++) {
        if (*s == '\n' || *s == '\r') continue;
        if (*s == '<' || *s == '>' || *s == '\\' || *s == '|') fputc('\\', md);
        if (*s == '%') fputs("%25", md);     /* a file name's own '%' (a sweep case's) */
        else fputc(*s, md);
    }
    fputc('>', md);
}

/* ---- report.html: the report's Markdown (GFM) rendered by cmark-gfm ------
 * as one self-contained page: links only to http(s) or relative targets
 * (.md ones become .html), no raw HTML from the Markdown, and the SVG
 * plots it shows copied into the page. */

/* Whether a link target is allowed: http(s), or relative (no scheme). */
static int url_allowed(const char *u)
{
    const size_t n = strcspn(u, ":/?#");
    if (u[n] != ':') return 1;                   /* no scheme: relative */
    return (n == 4 && !strncasecmp(u, "http", 4)) || (n == 5 && !strncasecmp(u, "https", 5));
}

/* A relative path inside the report's folder (no "..", not absolute). */
static int url_inside(const char *u)
{
    if (!url_allowed(u) || strchr(u, ':') || u[0] == '/' || u[0] == '\\') return 0;
    for (const char *c = u; *c; c = *c ? c + 1 : c) {
        const size_t k = strcspn(c, "/\\");
        if (k == 2 && c[0] == '.' && c[1] == '.') return 0;
        c += k;
    }
    return 1;
}

/* The SVG file's <svg ...> element (malloc'ed), or NULL. */
static char *read_svg(const char *dir, const char *rel)
{
    const size_t np = strlen(dir) + strlen(rel) + 2;
    char *path = malloc(np);
    if (!path) return NULL;
    snprintf(path, np, "%s/%s", dir, rel);
    FILE *in = fopen(path, "r");
    free(path);
    if (!in) return NULL;
    char *s = NULL;
    size_t n = 0, cap = 0, got;
    char buf[8192];
    while ((got = fread(buf, 1, sizeof buf, in)) > 0) {
        if (n + got + 1 > cap) {
            cap = 2 * (n + got + 1);
            char *t = realloc(s, cap);
            if (!t) {
                free(s);
                fclose(in);
                return NULL;
            }
            s = t;
        }
        memcpy(s + n, buf, got);
        n += got;
    }
    fclose(in);
    if (!s) return NULL;
    s[n] = 0;
    char *start = strstr(s, "<svg");
    if (!start) {
        free(s);
        return NULL;
    }
    memmove(s, start, strlen(start) + 1);
    return s;
}

/* Replaces node by its children (a link that may not stay a link). */
static void unwrap(cmark_node *node)
{
    cmark_node *c;
    while ((c = cmark_node_first_child(node))) cmark_node_insert_before(node, c);
    cmark_node_free(node);
}

/* Raw HTML of the Markdown becomes text; links and images checked; plots
 * inlined.  Nodes are collected first: the tree changes after the walk. */
static fx_code html_filter(cmark_node *doc, const char *dir, fx_ctx *ctx)
{
    size_t n = 0, cap = 0;
    cmark_node **todo = NULL;
    cmark_iter *it = cmark_iter_new(doc);
    cmark_event_type ev;
    fx_code rc = FX_OK;
    while ((ev = cmark_iter_next(it)) != CMARK_EVENT_DONE) {
        cmark_node *node = cmark_iter_get_node(it);
        const cmark_node_type t = cmark_node_get_type(node);
        if (ev != CMARK_EVENT_ENTER ||
            (t != CMARK_NODE_HTML_BLOCK && t != CMARK_NODE_HTML_INLINE &&
             t != CMARK_NODE_LINK && t != CMARK_NODE_IMAGE))
            continue;
        if (n == cap) {
            cap = cap ? 2 * cap : 64;
            cmark_node **p = realloc(todo, cap * sizeof *p);
            if (!p) {
                rc = FX_FAIL(ctx, FX_ENOMEM, "report.html");
                break;
            }
            todo = p;
        }
        todo[n++] = node;
    }
    cmark_iter_free(it);
    for (size_t i = 0; i < n && !rc; i++) {
        cmark_node *node = todo[i];
        const cmark_node_type t = cmark_node_get_type(node);
        if (t == CMARK_NODE_HTML_BLOCK || t == CMARK_NODE_HTML_INLINE) {
            cmark_node *txt = cmark_node_new(t == CMARK_NODE_HTML_BLOCK ? CMARK_NODE_CODE_BLOCK
                                                                        : CMARK_NODE_TEXT);
            cmark_node_set_literal(txt, cmark_node_get_literal(node));
            cmark_node_replace(node, txt);
            cmark_node_free(node);
            continue;
        }
        const char *url = cmark_node_get_url(node);
        if (!url || !url_allowed(url)) {
            unwrap(node);
            continue;
        }
        const size_t ul = strlen(url);
        if (t == CMARK_NODE_IMAGE && ul > 4 && !strcmp(url + ul - 4, ".svg") &&
            url_inside(url)) {
            char *svg = read_svg(dir, url);
            if (svg) {
                cmark_node *h = cmark_node_new(CMARK_NODE_HTML_INLINE);
                const size_t hl = strlen(svg) + 64;
                char *html = malloc(hl);
                if (html) {
                    snprintf(html, hl, "<span class=\"plot\">%s</span>", svg);
                    cmark_node_set_literal(h, html);
                    cmark_node_replace(node, h);
                    cmark_node_free(node);
                } else {
                    cmark_node_free(h);
                }
                free(html);
                free(svg);
                continue;
            }
        }
        if (t == CMARK_NODE_LINK && ul > 3 && !strcmp(url + ul - 3, ".md") && url_inside(url)) {
            char *h = malloc(ul + 3);
            if (h) {
                snprintf(h, ul + 3, "%.*s.html", (int)(ul - 3), url);
                cmark_node_set_url(node, h);
                free(h);
            }
        }
    }
    free(todo);
    return rc;
}

static fx_code write_html(const char *dir, const char *title, fx_ctx *ctx)
{
    const size_t np = strlen(dir) + 16;
    char *path = fx_malloc(ctx, np, 1);
    if (!path) return fx_ctx_code(ctx);
    snprintf(path, np, "%s/report.md", dir);
    FILE *in = fopen(path, "r");
    if (!in) {
        FX_FAIL_IN(ctx, FX_EIO, path, 0, "cannot read the report");
        free(path);
        return fx_ctx_code(ctx);
    }
    cmark_gfm_core_extensions_ensure_registered();
    cmark_parser *ps = cmark_parser_new(CMARK_OPT_DEFAULT);
    cmark_syntax_extension *table = cmark_find_syntax_extension("table");
    if (!ps || !table || !cmark_parser_attach_syntax_extension(ps, table)) {
        fclose(in);
        if (ps) cmark_parser_free(ps);
        free(path);
        return FX_FAIL(ctx, FX_EEXTERN, "cmark-gfm: no parser with the table extension");
    }
    char buf[8192];
    size_t got;
    while ((got = fread(buf, 1, sizeof buf, in)) > 0) cmark_parser_feed(ps, buf, got);
    fclose(in);
    cmark_node *doc = cmark_parser_finish(ps);
    fx_code rc = doc ? html_filter(doc, dir, ctx) : FX_FAIL(ctx, FX_EEXTERN, "cmark-gfm");
    /* unsafe: the filter left no raw HTML but the plots it inlined */
    char *body = rc ? NULL : cmark_render_html(doc, CMARK_OPT_UNSAFE,
                                               cmark_parser_get_syntax_extensions(ps));
    if (!rc && !body) rc = FX_FAIL(ctx, FX_ENOMEM, "report.html");
    fx_ofile *of = NULL;
    snprintf(path, np, "%s/report.html", dir);
    if (!rc && !(rc = fx_ofile_open(&of, path, ctx))) {
        FILE *fp = fx_ofile_stream(of);
        fputs("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>", fp);
        fx_xml_puts(fp, title);
        fputs("</title>\n<style>\nbody{font-family:sans-serif;max-width:70em;margin:2em auto;"
              "padding:0 1em;line-height:1.45;color:#222}\nh1{font-size:1.5em}h2{border-bottom:"
              "1px solid #ccc;margin-top:2em}\ntable{border-collapse:collapse;margin:1em 0;"
              "font-size:.92em}\nth,td{border:1px solid #ccc;padding:.25em .6em;"
              "vertical-align:top}\nth{background:#f3f3f3}td[align=right]{font-variant-numeric:"
              "tabular-nums}\ntr:nth-child(even) td{background:#fafafa}\ncode{background:"
              "#f3f3f3;padding:0 .2em;font-size:.9em;word-break:break-all}\n.plot{display:block;"
              "margin:1em 0}.plot svg{max-width:100%;height:auto}\n</style></head><body>\n", fp);
        fputs(body, fp);
        fputs("</body></html>\n", fp);
        rc = fx_ofile_commit(&of, ctx);
    }
    free(body);
    if (doc) cmark_node_free(doc);
    cmark_parser_free(ps);
    free(path);
    return rc;
}

/* ---- the report ------------------------------------------------------------ */
static struct fy_document *doc_of(const run_stage *st, size_t nst, const char *name)
{
    for (size_t i = 0; i < nst; i++)
        if (!strcmp(st[i].name, name)) return st[i].json;
    return NULL;
}

static void md_num(FILE *fp, double v)
{
    if (isfinite(v)) fprintf(fp, "%.6g", v);
    else fputs("-", fp);
}

/* The case's unit system: the body file's units string ("m kg s N",
 * reduce --units) split into its length, mass and time words (views into
 * the stage's JSON); unknown: every unit is said as "(model units)". */
typedef struct run_units {
    const char *w[3];
    int n[3];
    int known;
} run_units;

static run_units units_in(struct fy_document *info)
{
    run_units u = {{"", "", ""}, {0, 0, 0}, 0};
    const char *s = run_json_str(info, "/units");
    int k = 0;
    for (; s && *s && k < 3; k++) {
        s += strspn(s, " ");
        u.w[k] = s;
        u.n[k] = (int)strcspn(s, " ");
        s += u.n[k];
    }
    u.known = k == 3 && u.n[2] > 0;
    return u;
}

/* " kg", " m", " kg m^2" (what: 'M', 'L', 'I'), or " (model units)". */
static void md_unit(FILE *md, const run_units *u, char what)
{
    if (!u->known) {
        fputs(" (model units)", md);
        return;
    }
    fputc(' ', md);
    if (what == 'L') md_text_n(md, u->w[0], (size_t)u->n[0]);
    else md_text_n(md, u->w[1], (size_t)u->n[1]);
    if (what == 'I') {
        fputc(' ', md);
        md_text_n(md, u->w[0], (size_t)u->n[0]);
        fputs("^2", md);
    }
}

/* Which boundary conditions the compare stage's frequencies have: the
 * pipeline's compare: fix: interfaces, or free-free. */
static void md_bc(FILE *md, const run_plan *p)
{
    if (!p->fix.n) {
        fputs("free-free", md);
        return;
    }
    fputs(p->fix.n > 1 ? "interfaces " : "interface ", md);
    for (size_t i = 0; i < p->fix.n; i++) {
        fputs(i ? ", " : "", md);
        md_text(md, p->fix.v[i]);
    }
    fputs(" fixed", md);
}

/* An angle that turns (a crank): over the history, more than a full turn
 * between its least and largest value.  Its peak and RMS grow with the
 * run's length and mean nothing; its first revolution's time (|a - a(0)|
 * reaches 2 pi, linearly interpolated; NAN if never) and its mean rate over
 * the window [w0, w1] do. */
typedef struct run_turn {
    double t_rev, rate, turns;
} run_turn;

static int angle_turns(const dyn_history *h, const char *name, double w0, double w1, run_turn *t)
{
    const long c = dyn_history_col(h, name);
    if (c < 0 || strcmp(h->unit[c], "rad")) return 0;
    const size_t nc = h->ncol;
    double lo = INFINITY, hi = -INFINITY, a0 = h->v[(size_t)c];
    t->t_rev = NAN;
    size_t i0 = SIZE_MAX, i1 = 0;
    for (size_t i = 0; i < h->nrow; i++) {
        const double a = h->v[i * nc + (size_t)c], ti = h->v[i * nc];
        lo = fmin(lo, a);
        hi = fmax(hi, a);
        if (i && isnan(t->t_rev) && fabs(a - a0) >= 2 * M_PI) {
            const double ap = h->v[(i - 1) * nc + (size_t)c], tp = h->v[(i - 1) * nc];
            const double d = fabs(a - a0) - fabs(ap - a0);
            t->t_rev = d > 0 ? tp + (2 * M_PI - fabs(ap - a0)) / d * (ti - tp) : ti;
        }
        if (ti >= w0 - 1e-12 && ti <= w1 + 1e-12) {
            if (i0 == SIZE_MAX) i0 = i;
            i1 = i;
        }
    }
    if (!(hi - lo > 2 * M_PI)) return 0;
    t->turns = (hi - lo) / (2 * M_PI);
    t->rate = NAN;
    if (i0 != SIZE_MAX && i1 > i0)
        t->rate = (h->v[i1 * nc + (size_t)c] - h->v[i0 * nc + (size_t)c]) /
                  (h->v[i1 * nc] - h->v[i0 * nc]);
    return 1;
}

/* The history of a case's simulation (0 if it cannot be read). */
static int case_history(const char *dir, dyn_history *h, fx_ctx *ctx)
{
    char *path = fx_aprintf(ctx, "%s/simulate/history.csv", dir);
    const int ok = path && dyn_history_read(path, h, ctx) == FX_OK;
    free(path);
    if (!ok) fx_ctx_clear(ctx);
    return ok;
}

/* Copies a file's text (one JSON value) into fp. */
static void copy_json(FILE *fp, const char *path)
{
    FILE *in = fopen(path, "r");
    if (!in) {
        fputs("null", fp);
        return;
    }
    int c, last = 0, any = 0;
    while ((c = fgetc(in)) != EOF) {
        if (c == '\n') continue;
        fputc(c, fp);
        last = c;
        any = 1;
    }
    fclose(in);
    if (!any) fputs("null", fp);
    (void)last;
}

enum { MAXF = 64 };

static void write_refs(const run_plan *p, const double *full, size_t n, FILE *md)
{
    fputs("\nReference values (independent of the model):\n\n| mode | reference Hz | "
          "flexcms Hz | difference | reference |\n| ---: | ---: | ---: | ---: | --- |\n", md);
    for (size_t k = 0; k < p->nref; k++) {
        size_t i = (size_t)p->ref[k].mode - 1;
        double f = i < n ? full[i] : NAN;
        fprintf(md, "| %ld | %.6g | ", p->ref[k].mode, p->ref[k].hz);
        md_num(md, f);
        fprintf(md, " | %+.3g %% | ", 100 * (f - p->ref[k].hz) / p->ref[k].hz);
        md_text(md, p->ref[k].what);
        fputs(" |\n", md);
    }
}

static fx_code write_frequencies(const run_plan *p, const char *dir, struct fy_document *cmp,
                                 int refs, FILE *md, fx_ctx *ctx)
{
    double full[MAXF], red[MAXF], err[MAXF], mac[MAXF], mode[MAXF];
    size_t n = run_json_nums(cmp, "/full_hz", full, MAXF);
    size_t nr = run_json_nums(cmp, "/reduced_hz", red, MAXF);
    size_t ne = run_json_nums(cmp, "/rel_error", err, MAXF);
    size_t nm = run_json_nums(cmp, "/mac", mac, MAXF);
    if (nr < n) n = nr;
    for (size_t i = ne; i < n; i++) err[i] = NAN;
    for (size_t i = nm; i < n; i++) mac[i] = NAN;
    double fixed = 0, nmodes = 0;
    run_json_num(cmp, "/fixed", &fixed);
    run_json_num(cmp, "/nm", &nmodes);
    fputs("\n## Frequencies: reduced against full\n\nSame boundary conditions in both models "
          "(", md);
    md_bc(md, p);
    fprintf(md, ": %.0f interface DOFs fixed; the reduced "
            "model keeps %.0f fixed-interface modes).  By Rayleigh-Ritz every reduced "
            "frequency is at or above the full one.  Table: `frequencies.csv`.\n\n"
            "| mode | full Hz | reduced Hz | rel. error | MAC |\n| ---: | ---: | ---: | ---: | "
            "---: |\n", fixed, nmodes);
    char path[PATH_MAX + 32];
    snprintf(path, sizeof path, "%s/frequencies.csv", dir);
    fx_ofile *of = NULL;
    fx_code rc = fx_ofile_open(&of, path, ctx);
    if (rc) return rc;
    FILE *csv = fx_ofile_stream(of);
    fprintf(csv, "mode,full_hz,reduced_hz,rel_error,mac\n");
    for (size_t i = 0; i < n; i++) {
        mode[i] = (double)(i + 1);
        fprintf(md, "| %zu | ", i + 1);
        md_num(md, full[i]);
        fputs(" | ", md);
        md_num(md, red[i]);
        fputs(" | ", md);
        if (isfinite(err[i])) fprintf(md, "%.2e", err[i]);
        else fputs("rigid", md);
        fputs(" | ", md);
        md_num(md, mac[i]);
        fputs(" |\n", md);
        fprintf(csv, "%zu,%.10g,%.10g,%.6g,%.6g\n", i + 1, full[i], red[i], err[i], mac[i]);
    }
    if ((rc = fx_ofile_commit(&of, ctx))) return rc;
    if (refs && p->nref) write_refs(p, full, n, md);
    if (n) {
        const fx_plot_series s[2] = {{"full model", full}, {"reduced model", red}};
        const fx_plot pl = {.title = "natural frequencies", .xlabel = "mode",
                            .ylabel = "frequency (Hz)", .x = mode, .n = n, .series = s,
                            .nseries = 2, .xint = 1, .yzero = 1};
        int drawn;
        snprintf(path, sizeof path, "%s/frequencies.svg", dir);
        if ((rc = fx_plot_svg(path, &pl, &drawn, ctx))) return rc;
        if (drawn) fputs("\n![frequencies](frequencies.svg)\n", md);
    }
    /* convergence with the number of fixed-interface modes */
    struct fy_node *sw = run_json_get(cmp, "/sweep");
    if (sw && fy_node_is_sequence(sw) && fy_node_sequence_item_count(sw) > 0) {
        fputs("\n### Convergence with the number of fixed-interface modes\n\n"
              "Relative error of each frequency against the full model "
              "(`convergence.svg`, from `flexcms compare --sweep`).\n\n| modes kept |", md);
        for (size_t i = 0; i < n && i < 8; i++) fprintf(md, " mode %zu |", i + 1);
        fputs("\n| ---: |", md);
        for (size_t i = 0; i < n && i < 8; i++) fputs(" ---: |", md);
        fputs("\n", md);
        void *it = NULL;
        struct fy_node *item;
        while ((item = fy_node_sequence_iterate(sw, &it))) {
            double nmk = NAN, e[MAXF];
            node_num(fy_node_by_path(item, "/n_modes", FY_NT, FYNWF_DONT_FOLLOW), &nmk);
            size_t k = node_nums(fy_node_by_path(item, "/rel_error", FY_NT, FYNWF_DONT_FOLLOW),
                                 e, MAXF);
            fprintf(md, "| %.0f |", nmk);
            for (size_t i = 0; i < n && i < 8; i++) {
                if (i < k && isfinite(e[i])) fprintf(md, " %.2e |", e[i]);
                else fputs(" - |", md);
            }
            fputs("\n", md);
        }
        snprintf(path, sizeof path, "%s/convergence.svg", dir);
        FILE *t = fopen(path, "r");
        if (t) {
            fclose(t);
            fputs("\n![convergence](convergence.svg)\n", md);
        }
    }
    return FX_OK;
}

static fx_code write_modes(const run_plan *p, const char *dir, struct fy_document *md_doc,
                           struct fy_document *as, int refs, FILE *md, fx_ctx *ctx)
{
    double f[MAXF], res[MAXF], mode[MAXF], rigid = 0, cnt = NAN, want = NAN;
    size_t n = run_json_nums(md_doc, "/frequencies_hz", f, MAXF);
    size_t nr = run_json_nums(md_doc, "/residuals", res, MAXF);
    run_json_num(md_doc, "/rigid_body_modes", &rigid);
    run_json_num(md_doc, "/sturm_count", &cnt);
    run_json_num(md_doc, "/sturm_expected", &want);
    const char *method = run_json_str(md_doc, "/method");
    const char *cert = run_json_str(md_doc, "/certified");
    fputs("\n## Natural frequencies of the full model\n\n`flexcms modes` (", md);
    md_text(md, method ? method : "?");
    fprintf(md, ") on the assembled K and M (`matrices/`), %s: "
            "%.0f rigid-body modes.  ", rigid > 0 ? "free-free" : "as the model file constrains "
            "it", rigid);
    const char *how = run_json_str(md_doc, "/certification");
    if (cert && !strcmp(cert, "true") && isnan(cnt)) {
        fputs("Certified: ", md);
        md_text(md, how ? how : "no Sturm count");
        fputs(".", md);
    } else if (cert && !strcmp(cert, "true"))
        fprintf(md, "Certified: the Sturm count (%.0f eigenvalues below the shift) equals the "
                "modes reported.", cnt);
    else if (cert)
        fprintf(md, "**Not certified**: Sturm count %.0f, expected %.0f.", cnt, want);
    fputs("  Table: `modes.csv`.\n\n| mode | Hz | residual | |\n| ---: | ---: | ---: | --- |\n",
          md);
    for (size_t i = 0; i < n; i++) {
        mode[i] = (double)(i + 1);
        fprintf(md, "| %zu | %.6g | %.1e | %s |\n", i + 1, f[i], i < nr ? res[i] : NAN,
                (double)i < rigid ? "rigid" : "");
    }
    if (refs && p->nref) write_refs(p, f, n, md);
    size_t k = (size_t)(rigid > 0 ? rigid : 0);
    if (n > k) {
        const fx_plot_series s[1] = {{"full model", f + k}};
        const fx_plot pl = {.title = "elastic natural frequencies", .xlabel = "mode",
                            .ylabel = "frequency (Hz)", .x = mode + k, .n = n - k, .series = s,
                            .nseries = 1, .xint = 1, .yzero = 1};
        char path[PATH_MAX + 32];
        int drawn;
        snprintf(path, sizeof path, "%s/modes.svg", dir);
        if (fx_plot_svg(path, &pl, &drawn, ctx)) return fx_ctx_code(ctx);
        if (drawn) fputs("\n![modes](modes.svg)\n", md);
    }
    const char *model = run_json_str(as, "/model");
    if (model && n > k && run_draw_modes(dir, model, p->dim, rigid > 0 ? "free-free" :
                                         "as the model file constrains it", md, ctx)) {
        char *why = fx_status_text(fx_ctx_status(ctx));
        fx_ctx_clear(ctx);      /* the pictures are a convenience: the table stands */
        fx_warn(ctx, "report: no mode pictures: %s", why ? why : "out of memory");
        free(why);
    }
    return FX_OK;
}

/* The plot channels of a study file (outputs.plot), all of them, in *want
 * (allocated with room for one more; free it); the document is returned for
 * the strings' lifetime.  Returns their count (0 and *want NULL when out of
 * memory). */
static size_t study_plot(const char *study, const char ***want, struct fy_document **doc)
{
    struct fy_parse_cfg cfg = {0};
    cfg.flags = FYPCF_QUIET;
    size_t nw = 0;
    *doc = study && study[0] ? fy_document_build_from_file(&cfg, study) : NULL;
    struct fy_node *pl = *doc ? run_json_get(*doc, "/outputs/plot") : NULL;
    const int seq = pl && fy_node_is_sequence(pl);
    const size_t cap = seq ? (size_t)fy_node_sequence_item_count(pl) : 1;
    *want = malloc((cap + 1) * sizeof **want);
    if (!*want) return 0;
    void *it = NULL;
    struct fy_node *item;
    if (pl && fy_node_is_scalar(pl)) (*want)[nw++] = fy_node_get_scalar0(pl);
    while (seq && nw < cap && (item = fy_node_sequence_iterate(pl, &it)))
        if (fy_node_is_scalar(item)) (*want)[nw++] = fy_node_get_scalar0(item);
    return nw;
}

/* history.svg: the study's plot channels (outputs.plot, else its first
 * channel) over the whole run, from simulate/history.csv. */
static fx_code history_plot(const char *dir, const char *study, FILE *md, fx_ctx *ctx)
{
    char path[PATH_MAX + 32];
    const char **want = NULL;
    struct fy_document *sd = NULL;
    size_t nw = study_plot(study, &want, &sd);
    dyn_history h;
    snprintf(path, sizeof path, "%s/simulate/history.csv", dir);
    fx_code rc = want ? dyn_history_read(path, &h, ctx) : FX_FAIL(ctx, FX_ENOMEM, "history plot");
    if (rc) {
        free(want);
        if (sd) fy_document_destroy(sd);
        return rc;
    }
    if (!nw && h.ncol > 1) want[nw++] = h.name[1];
    double *y = malloc((nw + 1) * h.nrow * sizeof *y);
    fx_plot_series *s = malloc((nw + 1) * sizeof *s);
    size_t ns = 0;
    const char *unit = "";
    for (size_t k = 0; y && s && k < nw; k++) {
        long c = dyn_history_col(&h, want[k]);
        if (c < 0) continue;
        for (size_t i = 0; i < h.nrow; i++) y[ns * h.nrow + i] = h.v[i * h.ncol + (size_t)c];
        s[ns].label = h.name[c];
        s[ns].y = y + ns * h.nrow;
        if (!ns) unit = h.unit[c];
        ns++;
    }
    double *t = y ? y + nw * h.nrow : NULL;
    for (size_t i = 0; t && i < h.nrow; i++) t[i] = h.v[i * h.ncol];
    if (!y || !s) rc = FX_FAIL(ctx, FX_ENOMEM, "history plot");
    else if (ns) {
        const fx_plot pl = {.title = "time histories", .xlabel = "t (s)",
                            .ylabel = unit[0] && strcmp(unit, "-") ? unit : s[0].label,
                            .x = t, .n = h.nrow, .series = s, .nseries = ns};
        int drawn;
        snprintf(path, sizeof path, "%s/history.svg", dir);
        rc = fx_plot_svg(path, &pl, &drawn, ctx);
        if (!rc && drawn) fputs("\n![time histories](history.svg)\n", md);
    }
    free(y);
    free(s);
    free(want);
    dyn_history_free(&h);
    if (sd) fy_document_destroy(sd);
    return rc;
}

/* The row for a body's elastic coordinates q4 .. qN (name: its first len bytes). */
static void md_more_q(FILE *md, const char *name, size_t len, long last)
{
    fputs("| ", md);
    md_text_n(md, name, len);
    fprintf(md, ".q4 .. q%ld | | (in `channels.csv`) | | |\n", last);
}

static fx_code write_channels(const char *dir, const char *study, struct fy_document *sim,
                              FILE *md, fx_ctx *ctx)
{
    struct fy_node *ch = run_json_get(sim, "/channels");
    double w[2] = {NAN, NAN}, steps = NAN, sps = NAN;
    run_json_nums(sim, "/window", w, 2);
    run_json_num(sim, "/steps", &steps);
    run_json_num(sim, "/steps_per_s", &sps);
    const char *title = run_json_str(sim, "/title");
    fputs("\n## Time histories\n\n", md);
    if (title) {
        md_text(md, title);
        fputs(": ", md);
    }
    fprintf(md, "%.0f time steps (%.0f steps/s).  Peak and RMS over t = %g .. %g s (the "
            "study's summary window); table `channels.csv`, histories "
            "`simulate/history.csv`.\n\n| channel | unit | peak | RMS | mean |\n"
            "| --- | --- | ---: | ---: | ---: |\n", steps, sps, w[0], w[1]);
    char path[PATH_MAX + 32];
    snprintf(path, sizeof path, "%s/channels.csv", dir);
    fx_ofile *of = NULL;
    fx_code rc = fx_ofile_open(&of, path, ctx);
    if (rc) return rc;
    FILE *csv = fx_ofile_stream(of);
    fputs("channel,unit,peak,rms,mean,min,max\n", csv);
    void *it = NULL;
    struct fy_node *item;
    /* the elastic coordinates past q3 of the last body, said in one row */
    const char *qbody = NULL;
    size_t qlen = 0;
    long qlast = 0;
    dyn_history h;
    const int hist = case_history(dir, &h, ctx);
    size_t nturn = 0;
    while (ch && fy_node_is_sequence(ch) && (item = fy_node_sequence_iterate(ch, &it))) {
        const char *name = NULL, *unit = NULL;
        struct fy_node *nn = fy_node_by_path(item, "/name", FY_NT, FYNWF_DONT_FOLLOW);
        struct fy_node *un = fy_node_by_path(item, "/unit", FY_NT, FYNWF_DONT_FOLLOW);
        name = nn ? fy_node_get_scalar0(nn) : "?";
        unit = un ? fy_node_get_scalar0(un) : "";
        double v[5] = {NAN, NAN, NAN, NAN, NAN};
        static const char *const key[] = {"/peak", "/rms", "/mean", "/min", "/max"};
        for (int k = 0; k < 5; k++)
            node_num(fy_node_by_path(item, key[k], FY_NT, FYNWF_DONT_FOLLOW), &v[k]);
        /* elastic coordinates: the first three in the report, all in the CSV */
        const char *dq = strrchr(name, '.');
        long qn = 0;
        if (dq && dq[1] == 'q' && fx_parse_long(dq + 2, &qn) && qn > 3) {
            qbody = name;
            qlen = (size_t)(dq - name);
            qlast = qn;
        } else {
            if (qbody) md_more_q(md, qbody, qlen, qlast);
            qbody = NULL;
            md_cells(md, 2, (const char *const[]){name, unit});
            run_turn tn;
            if (hist && angle_turns(&h, name, w[0], w[1], &tn)) {
                fprintf(md, " turns: see below | - | - |\n");
                nturn++;
            } else
                fprintf(md, " %.5g | %.5g | %.5g |\n", v[0], v[1], v[2]);
        }
        fx_csv_field(csv, 0, name, "");
        fx_csv_field(csv, 1, unit, "");
        fprintf(csv, ",%.10g,%.10g,%.10g,%.10g,%.10g\n", v[0], v[1], v[2], v[3], v[4]);
    }
    if (qbody) md_more_q(md, qbody, qlen, qlast);
    for (size_t c = 1; hist && nturn && c < h.ncol; c++) {
        run_turn tn;
        if (!angle_turns(&h, h.name[c], w[0], w[1], &tn)) continue;
        fputs("\n", md);
        md_text(md, h.name[c]);
        fprintf(md, " turns %.3g times in the run, so its peak and RMS grow with the run's "
                "length and are not shown: ", tn.turns);
        if (isfinite(tn.t_rev)) fprintf(md, "its **first revolution takes %.4g s**, ", tn.t_rev);
        fprintf(md, "mean rate %.5g rad/s over t = %g .. %g s (%.4g s a turn).\n", tn.rate, w[0],
                w[1], 2 * M_PI / fabs(tn.rate));
    }
    if (hist) dyn_history_free(&h);
    if ((rc = fx_ofile_commit(&of, ctx))) return rc;
    if (history_plot(dir, study, md, ctx)) {
        fx_ctx_clear(ctx);      /* the plot is a convenience: the table stands */
        snprintf(path, sizeof path, "%s/simulate/plot.svg", dir);
        FILE *t = fopen(path, "r");
        if (t) {
            fclose(t);
            fputs("\n![time histories](simulate/plot.svg)\n", md);
        }
    }
    const char *anim = run_json_str(sim, "/files/animation");
    if (anim) fputs("\nParaView animation of the mechanism: `simulate/animation.pvd`.\n", md);
    if (run_json_str(sim, "/files/snapshots") && run_draw_mechanism(dir, md, ctx)) {
        char *why = fx_status_text(fx_ctx_status(ctx));   /* file:line: category: what */
        fx_ctx_clear(ctx);      /* a convenience, as the mode pictures */
        fx_warn(ctx, "report: no picture of the mechanism: %s", why ? why : "out of memory");
        free(why);
    }
    return FX_OK;
}

/* A channel's summary value ("/peak", "/rms") from a stage's /channels. */
static double channel_value(struct fy_document *d, const char *name, const char *key)
{
    struct fy_node *ch = run_json_get(d, "/channels");
    void *it = NULL;
    struct fy_node *item;
    double v = NAN;
    while (ch && fy_node_is_sequence(ch) && (item = fy_node_sequence_iterate(ch, &it))) {
        struct fy_node *nn = fy_node_by_path(item, "/name", FY_NT, FYNWF_DONT_FOLLOW);
        const char *nm = nn ? fy_node_get_scalar0(nn) : NULL;
        if (nm && !strcmp(nm, name)) {
            node_num(fy_node_by_path(item, key, FY_NT, FYNWF_DONT_FOLLOW), &v);
            break;
        }
    }
    return v;
}

/* The summary value of channel "GAUGE.WHAT" (any length of name). */
static double gauge_value(struct fy_document *d, const char *gauge, const char *what,
                          const char *key)
{
    const size_t n = strlen(gauge) + strlen(what) + 2;
    char *ch = malloc(n);
    if (!ch) return NAN;
    snprintf(ch, n, "%s.%s", gauge, what);
    const double v = channel_value(d, ch, key);
    free(ch);
    return v;
}

static void write_stress(const run_plan *p, const char *dir, struct fy_document *sd,
                         const run_units *u, FILE *md)
{
    double w[2] = {NAN, NAN}, fac = NAN, slow = NAN, fast = NAN, pw = NAN;
    run_json_nums(sd, "/window", w, 2);
    const char *qs = run_json_str(sd, "/quasi_static");
    const char *dq = run_json_str(sd, "/damping_in_ni");
    const int by_slow = qs && !strcmp(qs, "slow run"), ni = qs && strcmp(qs, "none");
    run_json_num(sd, "/slow/factor", &fac);
    run_json_num(sd, "/slow/value", &slow);
    run_json_num(sd, "/slow/case", &fast);
    run_json_num(sd, "/slow/power", &pw);
    fputs("\n## Stress at the gauges\n\nStrain and stress of the reduced body ", md);
    md_code(md, p->stress_body, 0);
    fprintf(md, " at its gauges (`reduce --gauge`: the element nearest each point, at its "
            "centre), from the simulation's elastic coordinates; sigma_xx along the mesh's x "
            "axis.  Peak (largest magnitude) and RMS over t = %g .. %g s.", w[0], w[1]);
    if (by_slow) {
        fputs("\n\n- *vibration analysis*: the response of this simulation;\n"
              "- *quasi-static*: the same mechanism run at ", md);
        md_text(md, p->qs_param);
        fprintf(md, " = %g (`simulate-qs/`), where "
                "the elastic coordinates' velocity and acceleration are negligible, its "
                "stress scaled by (%g / %g)^%g = %.6g to this speed (the rigid-body loads of a "
                "crank turning at constant speed grow with its square), at the same crank "
                "angle;\n- *inertia dropped*: a second, independent quasi-static solution from "
                "this simulation, K q = Q(t) with the elastic inertia%s left out (q + K^-1 (M "
                "q'' + D q')); it agrees with the first while the rigid-body loads are those "
                "of the slow run.\n\n", slow, fast, slow, pw, fac,
                dq && !strcmp(dq, "true") ? " and damping" : "");
    } else if (ni)
        fprintf(md, "  *Quasi-static*: the same loads with the elastic coordinates' inertia%s "
                "dropped, K q = Q(t); *vibration*: the full response.\n\n",
                dq && !strcmp(dq, "true") ? " and damping" : "");
    else
        fputs("\n\n", md);
    fputs("| gauge | element (centre,", md);
    md_unit(md, u, 'L');
    fputs(") | peak sigma_xx MPa | RMS MPa | peak von Mises MPa | "
          "peak strain_xx | RMS strain_xx |", md);
    if (ni) fputs(" quasi-static peak MPa | vibration / quasi-static, peak | RMS |", md);
    if (by_slow) fputs(" inertia dropped, peak MPa |", md);
    fputs("\n| --- | --- | ---: | ---: | ---: | ---: | ---: |", md);
    if (ni) fputs(" ---: | ---: | ---: |", md);
    if (by_slow) fputs(" ---: |", md);
    fputs("\n", md);
    struct fy_node *gs = run_json_get(sd, "/gauges");
    void *it = NULL;
    struct fy_node *g;
    while (gs && fy_node_is_sequence(gs) && (g = fy_node_sequence_iterate(gs, &it))) {
        struct fy_node *nn = fy_node_by_path(g, "/name", FY_NT, FYNWF_DONT_FOLLOW);
        const char *name = nn ? fy_node_get_scalar0(nn) : "?";
        double el = NAN, c[3] = {NAN, NAN, NAN};
        node_num(fy_node_by_path(g, "/element", FY_NT, FYNWF_DONT_FOLLOW), &el);
        node_nums(fy_node_by_path(g, "/centre", FY_NT, FYNWF_DONT_FOLLOW), c, 3);
#define CV(what, key) gauge_value(sd, name, what, key)
        double pk = CV("stress_xx", "/peak"), rms = CV("stress_xx", "/rms");
        double vm = CV("von_mises", "/peak"), ep = CV("strain_xx", "/peak");
        double er = CV("strain_xx", "/rms");
        md_cells(md, 1, &name);
        fprintf(md, " %.0f (%.4g, %.4g", el, c[0], c[1]);
        if (isfinite(c[2]) && c[2] != 0) fprintf(md, ", %.4g", c[2]);
        fprintf(md, ") | %.4g | %.4g | %.4g | %.4g | %.4g |", pk / 1e6, rms / 1e6, vm / 1e6, ep,
                er);
        const char *q = by_slow ? "qs.stress_xx" : "ni.stress_xx";
        if (ni) {
            double qp = CV(q, "/peak"), qr = CV(q, "/rms");
            fprintf(md, " %.4g | %.4f | %.4f |", qp / 1e6, pk / qp, rms / qr);
        }
        if (by_slow) fprintf(md, " %.4g |", CV("ni.stress_xx", "/peak") / 1e6);
#undef CV
        fputs("\n", md);
    }
    it = NULL;
    while (gs && fy_node_is_sequence(gs) && (g = fy_node_sequence_iterate(gs, &it))) {
        struct fy_node *nn = fy_node_by_path(g, "/name", FY_NT, FYNWF_DONT_FOLLOW);
        const char *name = nn ? fy_node_get_scalar0(nn) : "?";
        const size_t np = strlen(dir) + strlen(name) + 16;
        char *path = malloc(np);
        if (!path) continue;
        snprintf(path, np, "%s/stress_%s.svg", dir, name);
        FILE *t = fopen(path, "r");
        snprintf(path, np, "stress_%s.svg", name);
        if (t) {
            fclose(t);
            fputs("\n![stress at gauge ", md);
            md_text(md, name);
            fputs("](", md);
            md_url(md, path);
            fputs(")\n", md);
        }
        free(path);
    }
}

/* The frf stage (issue 22): what was excited and measured, the peaks, the
 * Bode plots its command drew. */
static void write_frf(const run_plan *p, struct fy_document *fr, FILE *md)
{
    const char *kind = run_json_str(fr, "/kind");
    double nm = NAN, beta = 0, alpha = 0, zeta = 0;
    run_json_num(fr, "/modes", &nm);
    run_json_num(fr, "/damping/alpha", &alpha);
    run_json_num(fr, "/damping/beta", &beta);
    run_json_num(fr, "/damping/zeta", &zeta);
    fprintf(md, "\n## Frequency response\n\nThe %s of the reduced body (`flexcms frf`, table "
            "`frf.csv`) to a unit harmonic force or moment at ", kind ? kind : "response");
    md_code(md, p->frf_input, 0);
    fputs(", band ", md);
    md_code(md, p->frf_band, 0);
    fprintf(md, " Hz: %.0f modes superposed, damping alpha %g, beta %g, zeta %g.\n\n"
            "| output | peaks of the magnitude (Hz) |\n| --- | --- |\n", nm, alpha, beta, zeta);
    for (size_t i = 0; i < p->frf_output.n; i++) {
        char path[64];
        double pk[16];
        snprintf(path, sizeof path, "/outputs/%zu/peaks_hz", i);
        const size_t n = run_json_nums(fr, path, pk, 16);
        md_cells(md, 1, (const char *const[]){p->frf_output.v[i]});
        for (size_t k = 0; k < n; k++) fprintf(md, "%s%.5g", k ? ", " : " ", pk[k]);
        fputs(n ? " |\n" : " none in the band |\n", md);
    }
    fputs("\n![Bode magnitude](frf.svg)\n\n![Bode phase](frf_phase.svg)\n", md);
}

/* The stability stage (issue 22): the chart and the unstable speed ranges,
 * each with its largest multiplier, how it leaves the unit circle (at -1:
 * a response at half a multiple of the drive's frequency; a complex pair:
 * a combination of two modes; at +1) and the body mode its eigenvector is
 * mostly made of. */
static void write_stability(struct fy_document *sd, FILE *md)
{
    const char *joint = run_json_str(sd, "/joint");
    double ns = NAN, v[2];
    char path[96];
    size_t n = 0;
    run_json_num(sd, "/states", &ns);
    for (;; n++) {
        snprintf(path, sizeof path, "/speeds/%zu/rpm", n);
        if (!run_json_num(sd, path, v)) break;
    }
    fputs("\n## Stability\n\nFloquet multipliers of the periodic steady state at constant "
          "speed of joint ", md);
    md_code(md, joint ? joint : "?", 0);
    fprintf(md, " (`flexcms stability`, table `stability.csv`): %zu speeds, %.0f elastic "
            "states; a speed is unstable (parametric resonance) when a multiplier lies "
            "outside the unit circle.\n\n", n, ns);
    size_t nb = 0;
    for (;; nb++) {
        snprintf(path, sizeof path, "/unstable_rpm/%zu", nb);
        if (run_json_nums(sd, path, v, 2) != 2) break;
        if (!nb)
            fputs("| unstable from rpm | to rpm | largest abs multiplier | at rpm | leaves "
                  "the unit circle | in mode |\n| ---: | ---: | ---: | ---: | --- | --- |\n",
                  md);
        double best = 0, at = NAN, re = 0, im = 0, mode = NAN, hz = NAN;
        const char *body = NULL;
        for (size_t k = 0; k < n; k++) {
            double r = NAN, rho;
            snprintf(path, sizeof path, "/speeds/%zu/rpm", k);
            run_json_num(sd, path, &r);
            snprintf(path, sizeof path, "/speeds/%zu/max_abs_multiplier", k);
            if (r < v[0] || r > v[1] || !run_json_num(sd, path, &rho) || !(rho > best)) continue;
            double z[2];
            snprintf(path, sizeof path, "/speeds/%zu/largest_multiplier", k);
            if (run_json_nums(sd, path, z, 2) != 2) continue;
            best = rho;
            at = r;
            re = z[0];
            im = fabs(z[1]);
            snprintf(path, sizeof path, "/speeds/%zu/largest_mode/body", k);
            body = run_json_str(sd, path);
            snprintf(path, sizeof path, "/speeds/%zu/largest_mode/mode", k);
            run_json_num(sd, path, &mode);
            snprintf(path, sizeof path, "/speeds/%zu/largest_mode/hz", k);
            run_json_num(sd, path, &hz);
        }
        const char *how = im > 1e-6 * best ? "complex pair (combination resonance)"
                          : re < 0         ? "at -1 (period doubling: half the drive's "
                                             "frequency)"
                                           : "at +1 (at multiples of the drive's frequency)";
        fprintf(md, "| %.6g | %.6g | %.6g | %.6g | %s | ", v[0], v[1], best, at, how);
        md_text(md, body ? body : "?");
        fprintf(md, " mode %.0f (%.4g Hz unloaded) |\n", mode, hz);
    }
    if (!nb) fputs("Stable at every speed of the sweep.\n", md);
    else fputs("\nA band's edges are known to the sweep's step.\n", md);
    fputs("\n![stability chart](stability.svg)\n", md);
}

/* The link stage (issue 19): the URDF link's FE model, how its bores are
 * tied, and its FE mass properties against the URDF <inertial>. */
static void write_link(const run_plan *p, struct fy_document *ln, FILE *md)
{
    static const char *const key[2] = {"/fe", "/urdf_inertial"};
    double ne = NAN, nn = NAN, h = NAN, fac = NAN, rho = NAN;
    const char *tie = run_json_str(ln, "/tie");
    run_json_num(ln, "/elements", &ne);
    run_json_num(ln, "/nodes", &nn);
    run_json_num(ln, "/size", &h);
    run_json_num(ln, "/material/density_factor", &fac);
    run_json_num(ln, "/material/rho", &rho);
    fputs("\n## Link from the URDF\n\nLink ", md);
    md_code(md, p->link_name, 0);
    fputs(" of ", md);
    md_code(md, p->link_urdf, 0);
    fprintf(md, " (`flexcms link`, `link.inp`): %.0f tet10 elements, %.0f nodes, element size "
            "%g m; density %.6g kg/m^3, the nominal times %.4g so that the FE mass is the "
            "URDF's; bores tied to the joint nodes by %s.\n\n| joint | node | bore nodes |\n"
            "| --- | ---: | ---: |\n", ne, nn, h, rho, fac,
            tie && !strcmp(tie, "rbe3") ? "RBE3" : "RBE2");
    for (int k = 0; k < 64; k++) {
        char path[64];
        double node = NAN, nb = NAN;
        snprintf(path, sizeof path, "/joints/%d/joint", k);
        const char *jn = run_json_str(ln, path);
        if (!jn) break;
        snprintf(path, sizeof path, "/joints/%d/node", k);
        run_json_num(ln, path, &node);
        snprintf(path, sizeof path, "/joints/%d/bore_nodes", k);
        run_json_num(ln, path, &nb);
        md_cells(md, 1, (const char *const[]){jn});
        fprintf(md, " %.0f | %.0f |\n", node, nb);
    }
    fputs("\n| | mass (kg) | centre x, y, z (m) | Ixx, Iyy, Izz, Ixy, Iyz, Izx (kg m^2) |\n"
          "| --- | ---: | --- | --- |\n", md);
    for (int r = 0; r < 2; r++) {
        char path[64];
        double m = NAN, c[3], t[6];
        snprintf(path, sizeof path, "%s/mass", key[r]);
        run_json_num(ln, path, &m);
        snprintf(path, sizeof path, "%s/centre", key[r]);
        const size_t nc = run_json_nums(ln, path, c, 3);
        snprintf(path, sizeof path, "%s/inertia", key[r]);
        const size_t nt = run_json_nums(ln, path, t, 6);
        fprintf(md, "| %s | %.6g |", r ? "URDF `<inertial>`" : "FE (consistent M)", m);
        for (size_t k = 0; k < nc; k++) fprintf(md, "%s%.6g", k ? ", " : " ", c[k]);
        fputs(" |", md);
        for (size_t k = 0; k < nt; k++) fprintf(md, "%s%.5g", k ? ", " : " ", t[k]);
        fputs(" |\n", md);
    }
}

static void write_timings(FILE *md, const run_stage *st, size_t nst)
{
    fputs("\n## Timings\n\n| stage | wall s | phases (s) |\n| --- | ---: | --- |\n", md);
    double total = 0;
    for (size_t i = 0; i < nst; i++) {
        total += st[i].ran ? st[i].wall_s : 0;
        fputs("| ", md);
        md_text(md, st[i].name);
        fprintf(md, "%s | %.3f | ", st[i].ran ? "" : " (skipped)", st[i].wall_s);
        struct fy_node *t = run_json_get(st[i].json, "/timings_s");
        void *it = NULL;
        struct fy_node_pair *pr;
        int first = 1;
        while (t && fy_node_is_mapping(t) && (pr = fy_node_mapping_iterate(t, &it))) {
            double v;
            if (!node_num(fy_node_pair_value(pr), &v)) continue;
            fputs(first ? "" : ", ", md);
            md_text(md, fy_node_get_scalar0(fy_node_pair_key(pr)));
            fprintf(md, " %.3f", v);
            first = 0;
        }
        fputs(" |\n", md);
    }
    fprintf(md, "\nThis run: %.3f s in the stages that ran.  Stage times of skipped stages are "
            "those of their last run.\n", total);
}

/* "At a glance": the headline numbers of every stage, before the details. */
static void write_glance(const run_plan *p, const char *dir, const run_stage *st, size_t nst,
                         const char *study, FILE *md, fx_ctx *ctx)
{
    const run_units u = units_in(doc_of(st, nst, "info"));
    struct fy_document *as = doc_of(st, nst, "assemble"), *re = doc_of(st, nst, "reduce");
    struct fy_document *cm = doc_of(st, nst, "compare"), *sm = doc_of(st, nst, "simulate");
    struct fy_document *sd = doc_of(st, nst, "stress"), *eg = doc_of(st, nst, "modes");
    fputs("\n\n## At a glance\n\n", md);
    double v, dofs = NAN, mass[3] = {NAN, NAN, NAN};
    if (as) {
        run_json_num(as, "/dofs", &dofs);
        run_json_nums(as, "/mass", mass, 3);
        fprintf(md, "- **Model**: %.0f DOFs, mass %.6g", dofs, mass[0]);
        md_unit(md, &u, 'M');
        if (p->mass_ref > 0) {
            fprintf(md, " (%+.1e against ", (mass[0] - p->mass_ref) / p->mass_ref);
            md_text(md, p->mass_what[0] ? p->mass_what : "the reference");
            fputs(")", md);
        }
        fputs(".\n", md);
    }
    if (eg) {
        double f[MAXF], rigid = 0;
        size_t n = run_json_nums(eg, "/frequencies_hz", f, MAXF);
        run_json_num(eg, "/rigid_body_modes", &rigid);
        const char *cert = run_json_str(eg, "/certified");
        const char *how = run_json_str(eg, "/certification");
        if ((size_t)rigid < n) {
            fprintf(md, "- **Full model**, %s: first elastic mode %.5g Hz",
                    rigid > 0 ? "free-free" : "as the model file constrains it", f[(size_t)rigid]);
            if (cert && !strcmp(cert, "true")) {
                fputs(" (certified: ", md);
                md_text(md, how ? how : "Sturm count");
                fputs(")", md);
            }
            fputs(".\n", md);
        }
    }
    if (re) {
        double nb = NAN, nm = NAN;
        run_json_num(re, "/nb", &nb);
        run_json_num(re, "/nm", &nm);
        fprintf(md, "- **Reduced body**: %.0f coordinates (%.0f interface DOFs + %.0f modes)",
                nb + nm, nb, nm);
        if (cm) {
            double e[MAXF], full[MAXF], red[MAXF], rigid = 0, worst = 0;
            size_t n = run_json_nums(cm, "/rel_error", e, MAXF);
            size_t nf = run_json_nums(cm, "/full_hz", full, MAXF);
            size_t nr = run_json_nums(cm, "/reduced_hz", red, MAXF);
            run_json_num(cm, "/rigid_modes", &rigid);
            for (size_t i = (size_t)rigid; i < n; i++)
                if (isfinite(e[i])) worst = fmax(worst, fabs(e[i]));
            size_t k = (size_t)rigid;
            double fixed = 0;
            run_json_num(cm, "/fixed", &fixed);
            if (k < nf && k < nr) {
                fputs("; against the full model, both ", md);
                md_bc(md, p);
                fprintf(md, ": first elastic mode %.5g Hz (full %.5g Hz), largest frequency "
                        "error %.1e over %zu modes", red[k], full[k], worst, n - k);
            }
        }
        fputs(".\n", md);
    }
    if (sm) {
        double steps = NAN, wall = NAN, w[2] = {NAN, NAN};
        run_json_num(sm, "/steps", &steps);
        run_json_num(sm, "/integration_wall_s", &wall);
        run_json_nums(sm, "/window", w, 2);
        fprintf(md, "- **Simulation**: %.0f steps in %.3g s", steps, wall);
        const char **want = NULL;
        struct fy_document *doc = NULL;
        const size_t nw = study_plot(study, &want, &doc);
        int any = 0;
        dyn_history h;
        const int hist = case_history(dir, &h, ctx);
        for (size_t k = 0; k < nw; k++) {
            double pk = channel_value(sm, want[k], "/peak"), rms = channel_value(sm, want[k],
                                                                             "/rms");
            if (isnan(pk)) continue;
            fputs("; ", md);
            md_text(md, want[k]);
            run_turn tn;
            if (hist && angle_turns(&h, want[k], w[0], w[1], &tn)) {
                if (isfinite(tn.t_rev)) fprintf(md, " first revolution %.4g s,", tn.t_rev);
                fprintf(md, " mean rate %.4g rad/s", tn.rate);
            } else
                fprintf(md, " peak %.4g, RMS %.4g", pk, rms);
            any = 1;
        }
        if (hist) dyn_history_free(&h);
        if (any) fprintf(md, " (t = %g .. %g s)", w[0], w[1]);
        free(want);
        if (doc) fy_document_destroy(doc);
        fputs(".\n", md);
    }
    struct fy_node *gs = run_json_get(sd, "/gauges");
    void *it = NULL;
    struct fy_node *g;
    const char *qs = run_json_str(sd, "/quasi_static");
    const char *qn = qs && !strcmp(qs, "slow run") ? "qs.stress_xx" : "ni.stress_xx";
    while (gs && fy_node_is_sequence(gs) && (g = fy_node_sequence_iterate(gs, &it))) {
        struct fy_node *nn = fy_node_by_path(g, "/name", FY_NT, FYNWF_DONT_FOLLOW);
        const char *name = nn ? fy_node_get_scalar0(nn) : "?";
        double pk = gauge_value(sd, name, "stress_xx", "/peak");
        double q = gauge_value(sd, name, qn, "/peak");
        fputs("- **Gauge ", md);
        md_text(md, name);
        fprintf(md, "**: peak sigma_xx %.4g MPa, RMS strain %.4g", pk / 1e6,
                gauge_value(sd, name, "strain_xx", "/rms"));
        if (qs && strcmp(qs, "none"))
            fprintf(md, "; quasi-static peak %.4g MPa, vibration / quasi-static %.3f", q / 1e6,
                    pk / q);
        fputs(".\n", md);
    }
    for (size_t k = 0; k < p->ncref && (sm || sd); k++) {
        v = channel_value(sm, p->cref[k].name, "/rms");
        if (isnan(v)) v = channel_value(sd, p->cref[k].name, "/rms");
        fputs("- **", md);
        md_text(md, p->cref[k].name);
        fprintf(md, " RMS** %.4g against %.4g, ", v, p->cref[k].rms);
        md_text(md, p->cref[k].what);
        fprintf(md, ": %+.1f %%.\n", 100 * (v - p->cref[k].rms) / p->cref[k].rms);
    }
}

/* "# TITLE\n\nPipeline `PATH`" */
static void md_head(FILE *md, const run_plan *p)
{
    fputs("# ", md);
    md_text(md, p->title[0] ? p->title : "flexcms run");
    fputs("\n\nPipeline ", md);
    md_code(md, p->path, 0);
}

fx_code run_report(const run_plan *p, const char *dir, const run_stage *st, size_t nst,
                   fx_ctx *ctx)
{
    char path[PATH_MAX + 32];
    snprintf(path, sizeof path, "%s/report.md", dir);
    fx_ofile *of = NULL;
    fx_code rc = fx_ofile_open(&of, path, ctx);
    if (rc) return rc;
    FILE *md = fx_ofile_stream(of);
    struct fy_document *as = doc_of(st, nst, "assemble"), *re = doc_of(st, nst, "reduce");
    struct fy_document *in = doc_of(st, nst, "info"), *cm = doc_of(st, nst, "compare");
    struct fy_document *sm = doc_of(st, nst, "simulate"), *eg = doc_of(st, nst, "modes");
    md_head(md, p);
    fprintf(md, ", flexcms %s.", FX_VERSION);
    if (p->nvar) {
        fputs("  Parameters:", md);
        for (size_t i = 0; i < p->nvar; i++) {
            fputs(i ? ", " : " ", md);
            md_text(md, p->var[i].name);
            fputs(" = ", md);
            md_text(md, p->var[i].value);
        }
        fputs(".", md);
    }
    char study[PATH_MAX + 32];
    snprintf(study, sizeof study, "%s/simulate.yaml", dir);
    FILE *sf = fopen(study, "r");
    if (sf) fclose(sf);
    else snprintf(study, sizeof study, "%s", p->study);
    write_glance(p, dir, st, nst, study, md, ctx);
    fputs("\n## Stages\n\n| stage | status | command |\n| --- | --- | --- |\n", md);
    for (size_t i = 0; i < nst; i++) {
        md_cells(md, 2, (const char *const[]){st[i].name, st[i].ran ? "ran" : "up to date"});
        fputs(" ", md);
        md_code(md, st[i].command, 1);
        fputs(" |\n", md);
    }
    const run_units un = units_in(doc_of(st, nst, "info"));
    if (as) {
        double v, mass[3] = {NAN, NAN, NAN};
        run_json_nums(as, "/mass", mass, 3);
        fputs("\n## Model\n\n| | |\n| --- | --- |\n", md);
        const char *model = run_json_str(as, "/model");
        fputs("| model | ", md);
        md_code(md, model ? model : "?", 1);
        fputs(" |\n", md);
        if (run_json_num(as, "/nodes", &v)) fprintf(md, "| nodes | %.0f |\n", v);
        struct fy_node *el = run_json_get(as, "/elements");
        if (el && fy_node_is_mapping(el)) {
            fputs("| elements |", md);
            void *it = NULL;
            struct fy_node_pair *pr;
            while ((pr = fy_node_mapping_iterate(el, &it))) {
                fputs(" ", md);
                md_text(md, fy_node_get_scalar0(fy_node_pair_value(pr)));
                fputs(" ", md);
                md_text(md, fy_node_get_scalar0(fy_node_pair_key(pr)));
            }
            fputs(" |\n", md);
        }
        if (run_json_num(as, "/dofs", &v)) fprintf(md, "| DOFs (free) | %.0f |\n", v);
        if (run_json_num(as, "/K_stored", &v)) fprintf(md, "| K stored entries | %.0f |\n", v);
        fprintf(md, "| mass | %.6g", mass[0]);
        md_unit(md, &un, 'M');
        fputs(" |\n\nParaView: `mesh.vtu`.\n", md);
        fputs("\n## Mass properties\n\nUnits:", md);
        md_unit(md, &un, 'M');
        fputs(",", md);
        md_unit(md, &un, 'L');
        fputs(".  The inertia tensor about the body's origin is the body file's (the mesh's "
              "point (0, 0, 0), mesh axes); about the centre of mass by the parallel-axis "
              "theorem.\n\n| quantity | value | reference | rel. difference |\n"
              "| --- | ---: | ---: | ---: |\n", md);
        fprintf(md, "| assembled mass (t' M t) | %.6g | ", mass[0]);
        if (p->mass_ref > 0) {
            fprintf(md, "%.6g (", p->mass_ref);
            md_text(md, p->mass_what);
            fprintf(md, ") | %+.2e |\n", (mass[0] - p->mass_ref) / p->mass_ref);
        }
        else
            fputs("- | - |\n", md);
        double bm = NAN;
        if (run_json_num(in, "/mass", &bm))
            fprintf(md, "| reduced body mass | %.6g | %.6g (assembled) | %+.2e |\n", bm,
                    mass[0], (bm - mass[0]) / mass[0]);
        double c[3], I[9];
        const int hc = run_json_nums(in, "/center_of_mass", c, 3) == 3;
        if (hc) {
            fputs("| reduced body centre of mass,", md);
            md_unit(md, &un, 'L');
            /* round-off of a symmetric mesh shows as 0, not -1e-18 */
            const double sc = 1e-12 * fmax(fabs(c[0]), fmax(fabs(c[1]), fabs(c[2])));
            for (int k = 0; k < 3; k++) c[k] = fabs(c[k]) <= sc ? 0.0 : c[k];
            fprintf(md, " | (%.5g, %.5g, %.5g) | | |\n", c[0], c[1], c[2]);
        }
        double dim = 3;
        run_json_num(in, "/dim", &dim);
        if (run_json_nums(in, "/inertia", I, 9) == 9) {
            /* J_c = J_o - m (|c|^2 1 - c c'); a planar body has Izz only */
            const double c2 = hc ? c[0] * c[0] + c[1] * c[1] + c[2] * c[2] : NAN;
            const double Ic[3] = {I[0] - bm * (c2 - c[0] * c[0]), I[4] - bm * (c2 - c[1] * c[1]),
                                  I[8] - bm * (c2 - c[2] * c[2])};
            for (int about = 0; about < 2; about++) {
                const double *v = about ? Ic : (const double[]){I[0], I[4], I[8]};
                if (about && !(hc && isfinite(bm))) break;
                fprintf(md, "| reduced body inertia %s about the %s,", dim == 2 ? "Izz" :
                        "Ixx Iyy Izz", about ? "centre of mass" : "origin");
                md_unit(md, &un, 'I');
                if (dim == 2) fprintf(md, " | %.5g | | |\n", v[2]);
                else fprintf(md, " | %.5g, %.5g, %.5g | | |\n", v[0], v[1], v[2]);
            }
        }
    }
    struct fy_document *ln = doc_of(st, nst, "link");
    if (ln) write_link(p, ln, md);
    if (eg && (rc = write_modes(p, dir, eg, as, 1, md, ctx))) goto fail;
    if (re) {
        double v[6];
        static const char *const key[] = {"/checks/mass_rel", "/checks/com_rel",
                                          "/checks/inertia_rel", "/checks/rigid_residual",
                                          "/checks/ortho"};
        static const char *const what[] = {"mass of M_cb against the full model",
                                           "centre of mass", "inertia tensor",
                                           "K_cb times interface rigid-body motions",
                                           "orthogonality of the fixed-interface modes"};
        double nf = NAN, nb = NAN, nm = NAN, f[MAXF];
        run_json_num(re, "/ndof_full", &nf);
        run_json_num(re, "/nb", &nb);
        run_json_num(re, "/nm", &nm);
        fprintf(md, "\n## Reduced body\n\n`body.h5` (docs/body-file.md): %.0f DOFs reduced to "
                "%.0f (%.0f interface DOFs + %.0f fixed-interface modes).\n\n| check | "
                "residual |\n| --- | ---: |\n", nf, nb + nm, nb, nm);
        for (int k = 0; k < 5; k++)
            if (run_json_num(re, key[k], &v[k])) fprintf(md, "| %s | %.2e |\n", what[k], v[k]);
        size_t n = run_json_nums(re, "/freq_hz", f, MAXF);
        if (n) {
            fputs("\nFixed-interface frequencies (Hz):", md);
            for (size_t i = 0; i < n; i++) fprintf(md, " %.5g", f[i]);
            fputs("\n", md);
        }
    }
    if (cm && (rc = write_frequencies(p, dir, cm, !eg, md, ctx))) goto fail;
    struct fy_document *fr = doc_of(st, nst, "frf");
    if (fr) write_frf(p, fr, md);
    struct fy_document *sy = doc_of(st, nst, "stability");
    if (sy) write_stability(sy, md);
    if (sm && (rc = write_channels(dir, study, sm, md, ctx))) goto fail;
    struct fy_document *sd = doc_of(st, nst, "stress");
    if (sd) write_stress(p, dir, sd, &un, md);
    if (p->ncref && (sm || sd)) {
        fputs("\n## Against references\n\nRMS over the summary window against the pipeline's "
              "`checks: channels:` (measurements, other codes).\n\n| channel | flexcms RMS | "
              "reference RMS | difference | reference |\n| --- | ---: | ---: | ---: | --- |\n",
              md);
        for (size_t k = 0; k < p->ncref; k++) {
            double v = channel_value(sm, p->cref[k].name, "/rms");
            if (isnan(v)) v = channel_value(sd, p->cref[k].name, "/rms");
            md_cells(md, 1, (const char *const[]){p->cref[k].name});
            fprintf(md, " %.4g | %.4g | %+.1f %% | ", v, p->cref[k].rms,
                    100 * (v - p->cref[k].rms) / p->cref[k].rms);
            md_text(md, p->cref[k].what);
            fputs(" |\n", md);
        }
    }
    const char *why[3];
    const size_t nnot = run_checks_not_run(p, why);
    if (nnot) fputs("\n## Checks not run\n\n", md);
    for (size_t k = 0; k < nnot; k++) fprintf(md, "- %s\n", why[k]);
    write_timings(md, st, nst);
    fprintf(md, "\nFiles: `results.json` (every stage's JSON), `stages.csv`%s%s%s, `logs/` (each "
            "stage's messages).\n", eg ? ", `modes.csv`, `matrices/`" : "",
            cm ? ", `frequencies.csv`" : "", sm ? ", `channels.csv`" : "");
    if (sd) fputs("Stress at the gauges: `stress.csv`.\n", md);
    if ((rc = fx_ofile_commit(&of, ctx)) ||
        (rc = write_html(dir, p->title[0] ? p->title : "flexcms run", ctx)))
        return rc;

    /* results.json: every stage's own JSON, and the stage table */
    snprintf(path, sizeof path, "%s/results.json", dir);
    if ((rc = fx_ofile_open(&of, path, ctx))) return rc;
    FILE *js = fx_ofile_stream(of);
    fputs("{\"pipeline\":", js);
    cli_json_string(js, p->path);
    fprintf(js, ",\"flexcms\":\"%s\",\"parameters\":{", FX_VERSION);
    for (size_t i = 0; i < p->nvar; i++) {
        if (i) fputc(',', js);
        cli_json_string(js, p->var[i].name);
        fputc(':', js);
        cli_json_string(js, p->var[i].value);
    }
    fputs("},\"stages\":{", js);
    for (size_t i = 0; i < nst; i++) {
        if (i) fputc(',', js);
        cli_json_string(js, st[i].name);
        fprintf(js, ":{\"ran\":%s,\"wall_s\":%.6f,\"output\":", st[i].ran ? "true" : "false",
                st[i].wall_s);
        char jp[PATH_MAX + 64];
        snprintf(jp, sizeof jp, "%s/.run/%s.json", dir, st[i].name);
        if (st[i].json) copy_json(js, jp);
        else fputs("null", js);
        fputs("}", js);
    }
    fputs("}}\n", js);
    if ((rc = fx_ofile_commit(&of, ctx))) return rc;
    snprintf(path, sizeof path, "%s/stages.csv", dir);
    if ((rc = fx_ofile_open(&of, path, ctx))) return rc;
    FILE *sc = fx_ofile_stream(of);
    fputs("stage,ran,wall_s\n", sc);
    for (size_t i = 0; i < nst; i++) {
        fx_csv_field(sc, 0, st[i].name, "");
        fprintf(sc, ",%d,%.6f\n", st[i].ran, st[i].wall_s);
    }
    return fx_ofile_commit(&of, ctx);
fail:
    fx_ofile_abort(&of);
    return rc;
}

/* ---- sweeps ------------------------------------------------------------------ */
/* A channel's unit from a stage's /channels (NULL if none). */
static const char *channel_unit(struct fy_document *d, const char *name)
{
    struct fy_node *ch = run_json_get(d, "/channels");
    void *it = NULL;
    struct fy_node *item;
    while (ch && fy_node_is_sequence(ch) && (item = fy_node_sequence_iterate(ch, &it))) {
        struct fy_node *nn = fy_node_by_path(item, "/name", FY_NT, FYNWF_DONT_FOLLOW);
        const char *nm = nn ? fy_node_get_scalar0(nn) : NULL;
        struct fy_node *un = fy_node_by_path(item, "/unit", FY_NT, FYNWF_DONT_FOLLOW);
        if (nm && !strcmp(nm, name)) return un ? fy_node_get_scalar0(un) : NULL;
    }
    return NULL;
}

/* "NAME (UNIT)" (malloc'ed; the unit left out when unknown or "-"). */
static char *with_unit(const char *name, const char *unit, fx_ctx *ctx)
{
    return unit && unit[0] && strcmp(unit, "-") ? fx_aprintf(ctx, "%s (%s)", name, unit)
                                                : fx_aprintf(ctx, "%s", name);
}

fx_code run_sweep_report(const run_plan *p, const char *dir, const run_case_result *cases,
                         size_t nc, fx_ctx *ctx)
{
    char path[PATH_MAX + 32];
    snprintf(path, sizeof path, "%s/report.md", dir);
    fx_ofile *of = NULL, *cf = NULL;
    fx_code rc = fx_ofile_open(&of, path, ctx);
    if (rc) return rc;
    snprintf(path, sizeof path, "%s/sweep.csv", dir);
    if ((rc = fx_ofile_open(&cf, path, ctx))) {
        fx_ofile_abort(&of);
        return rc;
    }
    FILE *md = fx_ofile_stream(of), *csv = fx_ofile_stream(cf);
    const size_t np = p->sweep_plot.n;
    double *x = calloc(nc * (3 + 2 * np) + 1, sizeof *x);
    int *turn = calloc(np + 1, sizeof *turn);
    char **unit = calloc(np + 1, sizeof *unit);
    char *xlab = with_unit(p->sweep_name, p->sweep_unit, ctx);
    if (!x || !turn || !unit || !xlab) {
        free(x);
        free(turn);
        free(unit);
        free(xlab);
        fx_ofile_abort(&of);
        fx_ofile_abort(&cf);
        return FX_FAIL(ctx, FX_ENOMEM, "sweep table");
    }
    double *rms = x + nc, *peak = rms + nc * np, *f1f = peak + nc * np, *f1r = f1f + nc;
    /* first pass: the channels' units, and which are angles that turn (for
     * them the first revolution's time and the mean rate, not peak / RMS) */
    for (size_t i = 0; i < nc; i++) {
        for (size_t k = 0; k < np; k++) rms[k * nc + i] = peak[k * nc + i] = NAN;
        if (!cases[i].ok) continue;
        char jp[PATH_MAX + 64];
        snprintf(jp, sizeof jp, "%s/.run/simulate.json", cases[i].dir);
        struct fy_document *sm = run_json_load(jp);
        snprintf(jp, sizeof jp, "%s/.run/stress.json", cases[i].dir);
        struct fy_document *sd = run_json_load(jp);
        double w[2] = {-INFINITY, INFINITY};
        run_json_nums(sm, "/window", w, 2);
        dyn_history h;
        const int hist = sm && case_history(cases[i].dir, &h, ctx);
        for (size_t k = 0; k < np; k++) {
            const char *nm = p->sweep_plot.v[k];
            const char *u = channel_unit(sm, nm) ? channel_unit(sm, nm) : channel_unit(sd, nm);
            if (!unit[k] && u) unit[k] = strdup(u);
            run_turn tn;
            if (hist && angle_turns(&h, nm, w[0], w[1], &tn)) {
                turn[k] = 1;
                rms[k * nc + i] = tn.t_rev;
                peak[k * nc + i] = tn.rate;
            } else {
                /* a channel of the simulation, or of the stress at the gauges */
                rms[k * nc + i] = channel_value(sm, nm, "/rms");
                peak[k * nc + i] = channel_value(sm, nm, "/peak");
                if (isnan(rms[k * nc + i])) {
                    rms[k * nc + i] = channel_value(sd, nm, "/rms");
                    peak[k * nc + i] = channel_value(sd, nm, "/peak");
                }
            }
        }
        if (hist) dyn_history_free(&h);
        if (sm) fy_document_destroy(sm);
        if (sd) fy_document_destroy(sd);
    }
    fputs("# ", md);
    md_text(md, p->title[0] ? p->title : "flexcms run");
    fputs(": sweep over ", md);
    md_text(md, xlab);
    fputs("\n\nPipeline ", md);
    md_code(md, p->path, 0);
    fprintf(md, ", flexcms %s.  One case per value, each with its own report.  The first "
            "elastic frequency f1 is ", FX_VERSION);
    if (p->compare) {
        md_bc(md, p);
        fputs(" (the `compare` stage's boundary conditions; a case's report also gives the "
              "free-free modes).\n\n", md);
    } else
        fputs("free-free (the `modes` stage).\n\n", md);
    md_cells(md, 1, (const char *const[]){xlab});
    fputs(" status | DOFs | mass", md);
    struct fy_document *info = NULL;
    for (size_t i = 0; i < nc && !info; i++) {
        char jp[PATH_MAX + 64];
        snprintf(jp, sizeof jp, "%s/.run/info.json", cases[i].dir);
        info = cases[i].ok ? run_json_load(jp) : NULL;
    }
    const run_units u0 = units_in(info);
    md_unit(md, &u0, 'M');
    if (info) fy_document_destroy(info);
    fputs(" | f1 full Hz | f1 reduced Hz |", md);
    fx_csv_field(csv, 0, p->sweep_name, "");
    fputs(",ok,dofs,mass,f1_full_hz,f1_reduced_hz", csv);
    for (size_t k = 0; k < np; k++) {
        fputs(" ", md);
        md_text(md, p->sweep_plot.v[k]);
        if (turn[k]) {
            fputs(" first revolution s | ", md);
            md_text(md, p->sweep_plot.v[k]);
            fputs(" mean rate rad/s |", md);
            fx_csv_field(csv, 1, p->sweep_plot.v[k], " first revolution s");
            fx_csv_field(csv, 1, p->sweep_plot.v[k], " mean rate rad/s");
            continue;
        }
        fputs(" RMS", md);
        if (unit[k] && strcmp(unit[k], "-")) {
            fputs(" ", md);
            md_text(md, unit[k]);
        }
        fputs(" | ", md);
        md_text(md, p->sweep_plot.v[k]);
        fputs(" peak", md);
        if (unit[k] && strcmp(unit[k], "-")) {
            fputs(" ", md);
            md_text(md, unit[k]);
        }
        fputs(" |", md);
        fx_csv_field(csv, 1, p->sweep_plot.v[k], " rms");
        fx_csv_field(csv, 1, p->sweep_plot.v[k], " peak");
    }
    fputs("\n| ---: | --- | ---: | ---: | ---: | ---: |", md);
    for (size_t k = 0; k < np; k++) fputs(" ---: | ---: |", md);
    fputs("\n", md);
    fputs("\n", csv);
    double *ratio = p->ngauge ? calloc(3 * nc * p->ngauge, sizeof *ratio) : NULL;
    double *rpeak = ratio ? ratio + nc * p->ngauge : NULL;
    for (size_t i = 0; ratio && i < 3 * nc * p->ngauge; i++) ratio[i] = NAN;
    for (size_t i = 0; i < nc; i++) {
        const char *val = p->sweep_values.v[i];
        x[i] = NAN;
        fx_parse_double(val, &x[i]);
        char jp[PATH_MAX + 64];
        snprintf(jp, sizeof jp, "%s/.run/assemble.json", cases[i].dir);
        struct fy_document *as = cases[i].ok ? run_json_load(jp) : NULL;
        snprintf(jp, sizeof jp, "%s/.run/compare.json", cases[i].dir);
        struct fy_document *cm = cases[i].ok ? run_json_load(jp) : NULL;
        snprintf(jp, sizeof jp, "%s/.run/modes.json", cases[i].dir);
        struct fy_document *eg = cases[i].ok ? run_json_load(jp) : NULL;
        snprintf(jp, sizeof jp, "%s/.run/stress.json", cases[i].dir);
        struct fy_document *sd = cases[i].ok ? run_json_load(jp) : NULL;
        if (sd && ratio) {
            /* vibration against quasi-static: peak sigma_xx per gauge */
            const char *q = run_json_str(sd, "/quasi_static");
            const char *qn = q && !strcmp(q, "slow run") ? "qs.stress_xx" : "ni.stress_xx";
            for (size_t g = 0; g < p->ngauge; g++) {
                const double va = gauge_value(sd, p->gauge_name[g], "stress_xx", "/peak");
                const double vb = gauge_value(sd, p->gauge_name[g], qn, "/peak");
                ratio[g * nc + i] = va / vb;
                rpeak[2 * (g * nc + i)] = va;
                rpeak[2 * (g * nc + i) + 1] = vb;
            }
        }
        double dofs = NAN, mass[3] = {NAN, NAN, NAN}, ff[MAXF], fr[MAXF];
        run_json_num(as, "/dofs", &dofs);
        run_json_nums(as, "/mass", mass, 3);
        size_t nf = run_json_nums(cm, "/full_hz", ff, MAXF);
        size_t nr = run_json_nums(cm, "/reduced_hz", fr, MAXF);
        double rigid = 0;
        run_json_num(cm, "/rigid_modes", &rigid);
        if (!cm && eg) {
            nf = run_json_nums(eg, "/frequencies_hz", ff, MAXF);
            run_json_num(eg, "/rigid_body_modes", &rigid);
        }
        size_t f1 = (size_t)rigid;
        f1f[i] = f1 < nf ? ff[f1] : NAN;
        f1r[i] = f1 < nr ? fr[f1] : NAN;
        /* a link to the case's report only when it has one */
        const char *base = strrchr(cases[i].dir, '/');
        const char *cd = base ? base + 1 : cases[i].dir;
        char *link = malloc(strlen(cd) + 12);
        if (link) snprintf(link, strlen(cd) + 12, "%s/report.md", cd);
        snprintf(jp, sizeof jp, "%s/report.md", cases[i].dir);
        if (cases[i].ok && link && access(jp, R_OK) == 0) {
            fputs("| [", md);
            md_text(md, val);
            fputs("](", md);
            md_url(md, link);
            fputs(")", md);
        } else {
            fputs("| ", md);
            md_text(md, val);
        }
        free(link);
        fprintf(md, " | %s | ", cases[i].ok ? "ok" : "**failed** (below)");
        md_num(md, dofs);
        fputs(" | ", md);
        md_num(md, mass[0]);
        fputs(" | ", md);
        md_num(md, f1f[i]);
        fputs(" | ", md);
        md_num(md, f1r[i]);
        fputs(" |", md);
        fx_csv_field(csv, 0, val, "");
        fprintf(csv, ",%d,%.10g,%.10g,%.10g,%.10g", cases[i].ok, dofs, mass[0], f1f[i], f1r[i]);
        for (size_t k = 0; k < np; k++) {
            fprintf(md, " %.5g | %.5g |", rms[k * nc + i], peak[k * nc + i]);
            fprintf(csv, ",%.10g,%.10g", rms[k * nc + i], peak[k * nc + i]);
        }
        fputs("\n", md);
        fputs("\n", csv);
        if (as) fy_document_destroy(as);
        if (cm) fy_document_destroy(cm);
        if (eg) fy_document_destroy(eg);
        if (sd) fy_document_destroy(sd);
    }
    size_t nfail = 0;
    for (size_t i = 0; i < nc; i++) nfail += !cases[i].ok;
    if (nfail) {
        /* what a failed case said, and where its log is */
        fputs("\n## Failed cases\n\n", md);
        for (size_t i = 0; i < nc; i++) {
            if (cases[i].ok) continue;
            fputs("- ", md);
            md_text(md, p->sweep_name);
            fputs(" = ", md);
            md_text(md, p->sweep_values.v[i]);
            fputs(": ", md);
            md_text(md, cases[i].error ? cases[i].error : "no message");
            if (cases[i].log) {
                fputs(" (log: [", md);
                md_text(md, cases[i].log);
                fputs("](", md);
                md_url(md, cases[i].log);
                fputs("))", md);
            }
            fputs("\n", md);
        }
    }
    if (ratio) {
        size_t have = 0;
        for (size_t i = 0; i < nc * p->ngauge; i++) have += isfinite(ratio[i]);
        if (have) {
            fputs("\n## Vibration against quasi-static stress\n\nPeak sigma_xx at each "
                  "gauge (MPa) over the summary window, vibration analysis / quasi-static "
                  "(each case's report says how its quasi-static stress was found).\n\n", md);
            md_cells(md, 1, (const char *const[]){xlab});
            for (size_t g = 0; g < p->ngauge; g++) {
                fputs(" ", md);
                md_text(md, p->gauge_name[g]);
                fputs(" vibration | quasi-static | ratio |", md);
            }
            fputs("\n| ---: |", md);
            for (size_t g = 0; g < p->ngauge; g++) fputs(" ---: | ---: | ---: |", md);
            fputs("\n", md);
            for (size_t i = 0; i < nc; i++) {
                md_cells(md, 1, (const char *const[]){p->sweep_values.v[i]});
                for (size_t g = 0; g < p->ngauge; g++)
                    fprintf(md, " %.4g | %.4g | %.4f |", rpeak[2 * (g * nc + i)] / 1e6,
                            rpeak[2 * (g * nc + i) + 1] / 1e6, ratio[g * nc + i]);
                fputs("\n", md);
            }
            fx_plot_series *s = fx_malloc(ctx, p->ngauge, sizeof *s);
            for (size_t g = 0; s && g < p->ngauge; g++) {
                s[g].label = p->gauge_name[g];
                s[g].y = ratio + g * nc;
            }
            char *title = s ? fx_aprintf(ctx, "peak stress, vibration / quasi-static, "
                                         "against %s", p->sweep_name) : NULL;
            snprintf(path, sizeof path, "%s/sweep_stress.svg", dir);
            const fx_plot pl = {.title = title, .xlabel = xlab,
                                .ylabel = "vibration / quasi-static", .x = x, .n = nc,
                                .series = s, .nseries = p->ngauge, .yzero = 1};
            int drawn;
            rc = title ? fx_plot_svg(path, &pl, &drawn, ctx) : fx_ctx_code(ctx);
            free(title);
            free(s);
            if (!rc && drawn) fputs("\n![vibration against quasi-static](sweep_stress.svg)\n", md);
        }
    }
    /* f1 against the parameter (a mesh-size sweep: its convergence), the y
     * axis from 0; the title says how large the change is */
    double lo = INFINITY, hi = -INFINITY;
    for (size_t i = 0; i < nc; i++)
        if (isfinite(f1f[i])) lo = fmin(lo, f1f[i]), hi = fmax(hi, f1f[i]);
    if (!rc && hi > 0 && nc > 1) {
        const fx_plot_series s[2] = {{"full model", f1f}, {"reduced model", f1r}};
        char *title = fx_aprintf(ctx, "first elastic frequency against %s (it changes by "
                                 "%.3g %% over the sweep)", p->sweep_name,
                                 100 * (hi - lo) / hi);
        snprintf(path, sizeof path, "%s/sweep_f1.svg", dir);
        const fx_plot pl = {.title = title, .xlabel = xlab, .ylabel = "f1 (Hz)", .x = x,
                            .n = nc, .series = s, .nseries = 2, .yzero = 1};
        int drawn;
        rc = title ? fx_plot_svg(path, &pl, &drawn, ctx) : fx_ctx_code(ctx);
        if (!rc && drawn) {
            fputs("\n![", md);
            md_text(md, title);
            fputs("](sweep_f1.svg)\n", md);
        }
        free(title);
    }
    for (size_t k = 0; k < np && !rc; k++) {
        const fx_plot_series s[1] = {{turn[k] ? "first revolution" : "RMS", rms + k * nc}};
        char *title = fx_aprintf(ctx, turn[k] ? "time of the first revolution of %s against %s"
                                 : "RMS of %s against %s", p->sweep_plot.v[k], p->sweep_name);
        char *ylab = with_unit(p->sweep_plot.v[k], turn[k] ? "s" : unit[k], ctx);
        snprintf(path, sizeof path, "%s/sweep_%zu.svg", dir, k + 1);
        const fx_plot pl = {.title = title, .xlabel = xlab, .ylabel = ylab, .x = x, .n = nc,
                            .series = s, .nseries = 1, .yzero = 1};
        int drawn;
        rc = title && ylab ? fx_plot_svg(path, &pl, &drawn, ctx) : fx_ctx_code(ctx);
        if (!rc && drawn) {
            fputs("\n![", md);
            md_text(md, title);
            fprintf(md, "](sweep_%zu.svg)\n", k + 1);
        }
        free(title);
        free(ylab);
    }
    for (size_t k = 0; k < np; k++) free(unit[k]);
    free(unit);
    free(turn);
    free(x);
    free(xlab);
    free(ratio);
    fputs("\nTable: `sweep.csv`.\n", md);
    if (rc || (rc = fx_ofile_commit(&cf, ctx))) {
        fx_ofile_abort(&of);
        fx_ofile_abort(&cf);
        return rc;
    }
    if ((rc = fx_ofile_commit(&of, ctx))) return rc;
    return write_html(dir, p->title[0] ? p->title : "flexcms run", ctx);
}
