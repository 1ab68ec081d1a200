/* Line plots as SVG (simulate's time histories, compare's convergence, the
 * run report's frequencies, sweeps and stresses).
 *
 * The viewer's font is unknown, so text is laid out by an upper bound of
 * its width, not an estimate: the canvas grows until the title, the axis
 * labels and every legend entry fit, and legend entries sit in columns as
 * wide as the widest bound, above the frame, never over the curves. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "flexcms/io.h"
#include "flexcms/plot.h"

static void xml_write(FILE *fp, const char *s, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        const unsigned char c = (unsigned char)s[i];
        if (c == '<') fputs("&lt;", fp);
        else if (c == '>') fputs("&gt;", fp);
        else if (c == '&') fputs("&amp;", fp);
        else if (c == '"') fputs("&quot;", fp);
        else if (c == '\'') fputs("&#39;", fp);
        else if ((c < 0x20 && c != '\t' && c != '\n' && c != '\r') || c == 0x7f)
            fputs("\xef\xbf\xbd", fp);      /* not allowed in XML 1.0 */
        else fputc(c, fp);
    }
}

void fx_xml_puts(FILE *fp, const char *s)
{
    if (s) xml_write(fp, s, strlen(s));
}

/* No printable ASCII glyph of DejaVu Sans, Liberation Sans, Arial or
 * Helvetica is wider than 1.02 em (Arial's '@'; DejaVu's widest is 1.0),
 * and no character of k UTF-8 bytes is wider than k em in them. */
double fx_plot_text_width(const char *s, double px)
{
    return s ? 1.05 * px * (double)strlen(s) : 0.0;
}

static double nice_step(double range, int target)
{
    const double raw = range / target, p = pow(10, floor(log10(raw))), f = raw / p;
    return (f < 1.5 ? 1 : f < 3 ? 2 : f < 7 ? 5 : 10) * p;
}

static void text(FILE *fp, double x, double y, const char *anchor, const char *extra,
                 const char *s)
{
    fprintf(fp, "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"%s\"%s>", x, y, anchor, extra);
    fx_xml_puts(fp, s);
    fputs("</text>\n", fp);
}

/* Bytes of s that fit in a line of `width` px at font size px (at least
 * one character), not splitting a UTF-8 sequence. */
static size_t line_bytes(double width, double px)
{
    const double k = floor(width / fx_plot_text_width("x", px));
    return k > 1 ? (size_t)k : 1;
}

static size_t chunk(const char *s, size_t max)
{
    size_t n = strlen(s);
    if (n <= max) return n;
    for (n = max; n > max / 2; n--)               /* after a space, if one is near */
        if (s[n - 1] == ' ') return n;
    n = max;
    while (n > 1 && ((unsigned char)s[n] & 0xc0) == 0x80) n--;   /* continuation byte */
    return n;
}

static size_t nlines(const char *s, size_t max)
{
    size_t n = 0;
    for (; s && *s; s += chunk(s, max)) n++;
    return n ? n : 1;
}

/* Text wrapped into lines of at most max bytes, dy px apart. */
static void text_lines(FILE *fp, double x, double y, const char *anchor, const char *extra,
                       const char *s, size_t max, double dy)
{
    fprintf(fp, "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"%s\"%s>", x, y, anchor, extra);
    for (int first = 1; *s; first = 0) {
        const size_t n = chunk(s, max);
        fprintf(fp, "<tspan x=\"%.1f\" dy=\"%g\">", x, first ? 0.0 : dy);
        xml_write(fp, s, n);
        fputs("</tspan>", fp);
        s += n;
    }
    fputs("</text>\n", fp);
}

static const char *const colour[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd",
                                     "#8c564b"};
/* Series k: colour k % 6, dash pattern and marker shape (k + k / 4) % 4 and
 * k % 4, so that no two of the first 16 series look the same even in grey;
 * earlier series are drawn wider, so that one covered by a later one still
 * shows at its edges. */
static const char *const dashes[] = {"", " stroke-dasharray=\"9,4\"",
                                     " stroke-dasharray=\"2,3\"",
                                     " stroke-dasharray=\"10,3,2,3\""};
enum { NSTYLE = 4, NMARKERS = 10 };

static const char *dash(size_t k) { return dashes[(k + k / NSTYLE) % NSTYLE]; }

static double line_width(size_t k, size_t n)
{
    return fmin(1.5 + 0.8 * (double)(n - 1 - k), 4.0);
}

/* An open marker (white inside): circle, square, triangle, diamond. */
static void marker(FILE *fp, size_t k, double x, double y, const char *c)
{
    const char *style = "fill=\"white\" stroke-width=\"1.3\"";
    switch (k % NSTYLE) {
    case 0:
        fprintf(fp, "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"3.5\" stroke=\"%s\" %s/>\n", x, y,
                c, style);
        break;
    case 1:
        fprintf(fp, "<rect x=\"%.1f\" y=\"%.1f\" width=\"7\" height=\"7\" stroke=\"%s\" %s/>\n",
                x - 3.5, y - 3.5, c, style);
        break;
    case 2:
        fprintf(fp, "<polygon points=\"%.1f,%.1f %.1f,%.1f %.1f,%.1f\" stroke=\"%s\" %s/>\n",
                x, y - 4.5, x + 4, y + 3, x - 4, y + 3, c, style);
        break;
    default:
        fprintf(fp, "<polygon points=\"%.1f,%.1f %.1f,%.1f %.1f,%.1f %.1f,%.1f\" stroke=\"%s\" "
                "%s/>\n", x, y - 4.5, x + 4.5, y, x, y + 4.5, x - 4.5, y, c, style);
    }
}

enum { FONT = 12, TITLE_FONT = 14, LEGEND_ROW = 18, TITLE_ROW = 17, LABEL_ROW = 15,
       MAX_VERTICES = 4000, MAX_WIDTH = 1280 };

typedef struct range { double x0, x1, y0, y1; } range;

static double at(const double *v, size_t i, size_t stride) { return v[i * stride]; }

/* Data range over finite samples (y > 0 on a log axis, as log10); 0 if
 * nothing can be drawn. */
static int data_range(const fx_plot *p, size_t stride, range *r)
{
    r->x0 = r->y0 = INFINITY;
    r->x1 = r->y1 = -INFINITY;
    for (size_t i = 0; i < p->n; i++) {
        const double x = at(p->x, i, stride);
        if (!isfinite(x)) continue;
        for (size_t k = 0; k < p->nseries; k++) {
            double v = at(p->series[k].y, i, stride);
            if (!isfinite(v) || (p->logy && !(v > 0))) continue;
            v = p->logy ? log10(v) : v;
            r->x0 = fmin(r->x0, x);
            r->x1 = fmax(r->x1, x);
            r->y0 = fmin(r->y0, v);
            r->y1 = fmax(r->y1, v);
        }
    }
    if (!(r->x1 >= r->x0) || !(r->y1 >= r->y0)) return 0;
    if (p->xzero) r->x0 = fmin(r->x0, 0.0), r->x1 = fmax(r->x1, 0.0);
    if (p->yzero && !p->logy) r->y0 = fmin(r->y0, 0.0), r->y1 = fmax(r->y1, 0.0);
    if (r->x1 == r->x0) r->x0 -= 0.5, r->x1 += 0.5;
    /* Values a few ulps apart (a static run's constant channel) are one
     * value: a tick step below their ulp never advances. */
    if (r->y1 - r->y0 <= 1e-9 * fmax(fabs(r->y0), fabs(r->y1))) r->y1 = r->y0;
    if (p->logy) {
        r->y0 = floor(r->y0);
        r->y1 = fmax(ceil(r->y1), r->y0 + 1);
    } else {
        const double pad = r->y1 > r->y0 ? 0.05 * (r->y1 - r->y0)
                                         : fmax(fabs(r->y0) * 0.1, 1e-30);
        /* an axis that reaches zero starts there */
        if (!(p->yzero && r->y0 == 0.0)) r->y0 -= pad;
        if (!(p->yzero && r->y1 == 0.0)) r->y1 += pad;
    }
    return 1;
}

/* A tick label of an axis with step d (scaled by 10^-pow10). */
static void tick_label(char *lab, size_t size, double v, double d, int logy, int pow10)
{
    if (logy) snprintf(lab, size, "1e%+.0f", v);
    else snprintf(lab, size, "%g", fabs(v) < 1e-12 * d ? 0.0 : v / pow(10, pow10));
}

static double widest_tick(double lo, double hi, double d, int logy, int pow10)
{
    double w = 0;
    char lab[64];
    for (double v = ceil(lo / d) * d; v <= hi + 1e-9 * d; v += d) {
        tick_label(lab, sizeof lab, v, d, logy, pow10);
        w = fmax(w, fx_plot_text_width(lab, FONT));
    }
    return w;
}

void fx_svg_begin(FILE *fp, double w, double h, int font_size)
{
    fprintf(fp, "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%.0f\" height=\"%.0f\" "
            "font-family=\"sans-serif\" font-size=\"%d\">\n<rect width=\"100%%\" "
            "height=\"100%%\" fill=\"white\"/>\n", w, h, font_size);
}

fx_code fx_plot_svg(const char *path, const fx_plot *p, int *written, fx_ctx *ctx)
{
    if (written) *written = 0;
    const size_t stride = p->stride ? p->stride : 1;
    range r;
    if (!p->n || !p->nseries || !data_range(p, stride, &r)) return FX_OK;
    /* very small or large values: y ticks in units of 10^ypow, said in the label */
    int ypow = 0;
    const double ymag = fmax(fabs(r.y0), fabs(r.y1));
    if (!p->logy && ymag > 0 && (ymag < 1e-2 || ymag >= 1e5)) ypow = (int)floor(log10(ymag));
    double dx = nice_step(r.x1 - r.x0, 6);
    const double dy = p->logy ? 1 : nice_step(r.y1 - r.y0, 6);
    if (p->xint) dx = fmax(1.0, round(dx));
    const char *ylabel = p->ylabel ? p->ylabel : "";
    char *ylab = NULL;
    if (ypow) {
        const size_t n = strlen(ylabel) + 32;
        if (!(ylab = fx_malloc(ctx, n, 1))) return fx_ctx_code(ctx);
        snprintf(ylab, n, "%s%s(x 1e%d)", ylabel, ylabel[0] ? " " : "", ypow);
    }
    const char *ytext = ylab ? ylab : ylabel;

    /* Geometry, left to right: the rotated y label, the y ticks, the frame,
     * half of the last x tick; top to bottom: the title, the legend rows,
     * the frame (289 to 700 px, for the y label), the x ticks and the x label.  The canvas
     * widens up to MAX_WIDTH for long text; longer text is wrapped. */
    const double FH = fmin(fmax(289, fx_plot_text_width(ytext, FONT) + 10), 700);
    const size_t ymax = line_bytes(FH, FONT), ny = ytext[0] ? nlines(ytext, ymax) : 0;
    const double ltick = widest_tick(r.y0, r.y1, dy, p->logy, ypow);
    const double xtick = widest_tick(r.x0, r.x1, dx, 0, 0);
    const double L = fmax(80, (ny ? 24 + LABEL_ROW * (double)(ny - 1) : 4) + ltick + 6);
    const double R = fmax(20, xtick / 2 + 4);
    double wlab = 0;                                /* widest legend label */
    for (size_t k = 0; k < p->nseries; k++)
        wlab = fmax(wlab, fx_plot_text_width(p->series[k].label, FONT));
    double W = 640;
    W = fmax(W, fx_plot_text_width(p->title, TITLE_FONT) + 20);
    W = fmax(W, L + fx_plot_text_width(p->xlabel, FONT) + R);
    /* a legend of many entries: wide enough for at most 6 rows of them */
    const double ncol_want = ceil((double)p->nseries / 6);
    W = fmax(W, L + 4 + (27 + wlab + 16) * ncol_want - 16 + R);
    W = fmin(W, MAX_WIDTH);
    const size_t tmax = line_bytes(W - 20, TITLE_FONT);
    const size_t nt = p->title && p->title[0] ? nlines(p->title, tmax) : 1;
    const size_t xmax = line_bytes(W - L - R, FONT);
    const size_t nx = p->xlabel && p->xlabel[0] ? nlines(p->xlabel, xmax) : 1;
    /* legend: columns as wide as the widest label; a label too long for
     * one line takes several rows of a single column */
    const double avail = W - R - L - 4;
    const int wrap = 27 + wlab > avail;
    const size_t lmax = line_bytes(avail - 27, FONT);
    const double cw = wrap ? avail : 27 + wlab + 16;
    size_t ncol = wrap ? 1 : (size_t)((avail + 16) / cw);
    if (ncol < 1) ncol = 1;
    if (ncol > p->nseries) ncol = p->nseries;
    size_t nrow = 0;
    for (size_t k = 0; k < p->nseries; k += ncol)
        nrow += wrap ? nlines(p->series[k].label, lmax) : 1;
    const double top = TITLE_ROW * (double)(nt - 1);     /* the title's extra lines */
    const double T = 56 + top + LEGEND_ROW * (double)(nrow - 1);
    const double B = 55 + LABEL_ROW * (double)(nx - 1);
    const double H = T + FH + B;
    const double x0 = r.x0, x1 = r.x1, y0 = r.y0, y1 = r.y1;
#define PX(v) (L + ((v) - x0) / (x1 - x0) * (W - L - R))
#define PY(v) (H - B - ((v) - y0) / (y1 - y0) * (H - T - B))

    fx_ofile *of = NULL;
    if (fx_ofile_open(&of, path, ctx)) {
        free(ylab);
        return fx_ctx_code(ctx);
    }
    FILE *fp = fx_ofile_stream(of);
    fx_svg_begin(fp, ceil(W), ceil(H), FONT);
    if (p->title && p->title[0])
        text_lines(fp, W / 2, 22, "middle", " font-size=\"14\"", p->title, tmax, TITLE_ROW);
    if (p->xlabel && p->xlabel[0])
        text_lines(fp, (L + W - R) / 2, H - B + 43, "middle", "", p->xlabel, xmax, LABEL_ROW);
    if (ny) {         /* rotated: its lines run to the right, towards the ticks */
        fprintf(fp, "<g transform=\"translate(16,%.1f) rotate(-90)\">", (T + H - B) / 2);
        text_lines(fp, 0, 0, "middle", "", ytext, ymax, LABEL_ROW);
        fputs("</g>\n", fp);
    }
    char lab[64];
    for (double v = ceil(x0 / dx) * dx; v <= x1 + 1e-9 * dx; v += dx) {
        fprintf(fp, "<line x1=\"%.1f\" x2=\"%.1f\" y1=\"%.1f\" y2=\"%.1f\" stroke=\"#ddd\"/>\n",
                PX(v), PX(v), T, H - B);
        tick_label(lab, sizeof lab, v, dx, 0, 0);
        text(fp, PX(v), H - B + 16, "middle", "", lab);
    }
    for (double v = ceil(y0 / dy) * dy; v <= y1 + 1e-9 * dy; v += dy) {
        fprintf(fp, "<line x1=\"%.1f\" x2=\"%.1f\" y1=\"%.1f\" y2=\"%.1f\" stroke=\"#ddd\"/>\n",
                L, W - R, PY(v), PY(v));
        tick_label(lab, sizeof lab, v, dy, p->logy, ypow);
        text(fp, L - 6, PY(v) + 4, "end", "", lab);
    }
    /* the frame over the grid (a grid line at an axis end hid its edge) */
    fprintf(fp, "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" fill=\"none\" "
            "stroke=\"black\"/>\n", L, T, W - L - R, H - T - B);
    /* long histories: at most about MAX_VERTICES vertices per curve */
    const size_t every = p->n > MAX_VERTICES ? p->n / MAX_VERTICES : 1;
    for (size_t k = 0; k < p->nseries; k++) {
        const double *y = p->series[k].y;
        const char *c = colour[k % 6];
        fprintf(fp, "<polyline fill=\"none\" stroke=\"%s\" stroke-width=\"%.1f\"%s points=\"", c,
                line_width(k, p->nseries), dash(k));
        for (size_t i = 0; i < p->n; i += every) {
            const double xi = at(p->x, i, stride), v = at(y, i, stride);
            if (!isfinite(v) || !isfinite(xi) || (p->logy && !(v > 0))) continue;
            fprintf(fp, "%.2f,%.2f ", PX(xi), PY(p->logy ? log10(v) : v));
        }
        fputs("\"/>\n", fp);
    }
    /* markers over every curve: at each sample of short series, else about
     * NMARKERS per curve, each series' set shifted so that those of curves
     * that coincide do not cover each other */
    for (size_t k = 0; k < p->nseries; k++) {
        const size_t gap = p->n <= 60 ? 1 : p->n / NMARKERS;
        const size_t first = p->n <= 60 ? 0 : gap * k / p->nseries + gap / (2 * p->nseries);
        for (size_t i = first; i < p->n; i += gap) {
            const double xi = at(p->x, i, stride), v = at(p->series[k].y, i, stride);
            if (!isfinite(v) || !isfinite(xi) || (p->logy && !(v > 0))) continue;
            marker(fp, k, PX(xi), PY(p->logy ? log10(v) : v), colour[k % 6]);
        }
    }
    double ly = 46 + top;
    for (size_t k = 0; k < p->nseries; k++) {
        const char *label = p->series[k].label ? p->series[k].label : "";
        const double lx = L + 4 + cw * (double)(k % ncol);
        fprintf(fp, "<line x1=\"%.1f\" x2=\"%.1f\" y1=\"%.1f\" y2=\"%.1f\" stroke=\"%s\" "
                "stroke-width=\"%.1f\"%s/>\n", lx, lx + 22, ly, ly, colour[k % 6],
                line_width(k, p->nseries), dash(k));
        marker(fp, k, lx + 11, ly, colour[k % 6]);
        if (wrap) {
            text_lines(fp, lx + 27, ly + 4, "start", "", label, lmax, LEGEND_ROW);
            ly += LEGEND_ROW * (double)nlines(label, lmax);
        } else {
            text(fp, lx + 27, ly + 4, "start", "", label);
            if (k % ncol == ncol - 1) ly += LEGEND_ROW;
        }
    }
#undef PX
#undef PY
    fputs("</svg>\n", fp);
    free(ylab);
    if (fx_ofile_commit(&of, ctx)) return fx_ctx_code(ctx);
    if (written) *written = 1;
    return FX_OK;
}
