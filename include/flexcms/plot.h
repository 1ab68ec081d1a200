/* Line plots as SVG files, and the escaping every text output shares.
 * One plotter for simulate, compare and the run report: every text it
 * draws (title, axis labels, legend) comes from the user's files and is
 * escaped, and the canvas is sized so that no text leaves it whatever the
 * viewer's font (see fx_plot_text_width). */
#ifndef FLEXCMS_PLOT_H
#define FLEXCMS_PLOT_H

#include <stdio.h>

#include "flexcms/base.h"

typedef struct fx_plot_series {
    const char *label;           /* legend text                             */
    const double *y;             /* n values, `stride` apart                 */
} fx_plot_series;

typedef struct fx_plot {
    const char *title, *xlabel, *ylabel;   /* NULL or "": not drawn          */
    const double *x;             /* n values, `stride` apart, shared         */
    size_t n;
    size_t stride;               /* between samples of x and y; 0 means 1    */
    const fx_plot_series *series;
    size_t nseries;
    int logy;                    /* log10 y axis (values <= 0 left out)      */
    int xzero, yzero;            /* the axis reaches 0 (no exaggerated change) */
    int xint;                    /* x ticks at integers only (mode numbers)  */
} fx_plot;

/* Writes the plot to path (temporary name, then renamed).  Each series has
 * its own colour, dash pattern and marker shape (the legend shows them), so
 * that curves that coincide stay distinguishable.  Non-finite samples are
 * left out; with nothing finite to draw no file is written and
 * *written (if not NULL) is 0. */
FX_NODISCARD fx_code fx_plot_svg(const char *path, const fx_plot *p, int *written,
                                 fx_ctx *ctx);

/* An SVG document's start: w x h px, sans-serif at font_size px, on white
 * (every picture flexcms draws; the caller ends it with </svg>). */
void fx_svg_begin(FILE *fp, double w, double h, int font_size);

/* An upper bound of the width in px of s drawn at font size px in any
 * common sans-serif face. */
double fx_plot_text_width(const char *s, double px);

/* Writes s as XML/HTML character data or attribute value: < > & " ' as
 * entities, control characters XML does not allow as U+FFFD. */
void fx_xml_puts(FILE *fp, const char *s);

#endif
