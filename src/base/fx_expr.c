/* Piecewise expressions over libmatheval (include/flexcms/expr.h).
 *
 * The text is split at its first switch (if, min, max, step, abs) into the
 * two texts with that call replaced by one branch or the other, and each is
 * split again until no switch is left: a decision tree whose leaves are
 * smooth expressions compiled by libmatheval with their derivatives.  The
 * quantity a switch tests (A - B of a comparison, X - Y of min and max, the
 * argument of step and abs) is a tree of its own, so switches may nest. */
#include <ctype.h>
#include <math.h>
#include <matheval.h>
#include <stdlib.h>
#include <string.h>

#include "flexcms/expr.h"

/* Beyond this many smooth pieces an expression is refused: every
 * independent switch doubles them (and the tested quantities, which are
 * trees too, count towards the second bound). */
enum { EXPR_MAX_PIECES = 1024, EXPR_MAX_LEAVES = 4096 };

typedef enum { TEST_LT, TEST_LE, TEST_GT, TEST_GE } expr_test;

typedef struct expr_node {
    void **ev;                   /* leaf: value and derivatives (NULL: switch)   */
    struct expr_node *quantity;  /* switch: value tree of the tested quantity    */
    expr_test test;              /* the yes branch is taken when quantity test 0 */
    struct expr_node *yes, *no;
} expr_node;

struct fx_expr {
    expr_node *root;
    char **vars;
    size_t nvar, nder, npieces;
};

typedef struct expr_build {
    fx_expr *e;
    const char *const *ders;
    const char *where, *text;    /* for messages: the whole expression */
    size_t nleaves;
    fx_ctx *ctx;
} expr_build;

static void node_free(expr_node *n, size_t nev)
{
    if (!n) return;
    if (n->ev) {
        for (size_t k = 0; k < nev; k++)
            if (n->ev[k]) evaluator_destroy(n->ev[k]);
        free(n->ev);
    }
    node_free(n->quantity, 1);
    node_free(n->yes, nev);
    node_free(n->no, nev);
    free(n);
}

void fx_expr_destroy(fx_expr **pe)
{
    if (!pe || !*pe) return;
    fx_expr *e = *pe;
    node_free(e->root, 1 + e->nder);
    for (size_t k = 0; k < e->nvar; k++) free(e->vars[k]);
    free(e->vars);
    free(e);
    *pe = NULL;
}

size_t fx_expr_npieces(const fx_expr *e) { return e->npieces; }

static double node_eval(const expr_node *n, size_t which, const fx_expr *e, const double *vals)
{
    while (!n->ev) {
        const double q = node_eval(n->quantity, 0, e, vals);
        if (isnan(q)) return NAN;
        const int yes = n->test == TEST_LT ? q < 0 : n->test == TEST_LE ? q <= 0
                      : n->test == TEST_GT ? q > 0 : q >= 0;
        n = yes ? n->yes : n->no;
    }
    return evaluator_evaluate(n->ev[which], (int)e->nvar, e->vars, (double *)vals);
}

double fx_expr_eval(const fx_expr *e, size_t which, const double *vals)
{
    if (which > e->nder) return NAN;
    return node_eval(e->root, which, e, vals);
}

static int is_ident(int c) { return isalnum(c) || c == '_'; }

/* The first switch call in s: its name's start, the '(' and the matching
 * ')'; kind 0 when there is none, -1 when its parentheses do not close. */
static int find_switch(const char *s, size_t *start, size_t *open, size_t *close)
{
    static const char *const names[] = {"if", "min", "max", "step", "abs"};
    for (size_t i = 0; s[i]; i++) {
        if (!(isalpha((unsigned char)s[i]) || s[i] == '_') ||
            (i && (is_ident((unsigned char)s[i - 1]) || s[i - 1] == '.')))
            continue;
        size_t j = i;
        while (is_ident((unsigned char)s[j])) j++;
        int kind = 0;
        for (int k = 0; k < 5 && !kind; k++)
            if (j - i == strlen(names[k]) && !strncmp(s + i, names[k], j - i)) kind = k + 1;
        size_t p = j;
        while (s[p] == ' ' || s[p] == '\t') p++;
        if (!kind || s[p] != '(') {
            i = j - 1;
            continue;
        }
        int depth = 0;
        for (size_t q = p; s[q]; q++) {
            depth += s[q] == '(';
            depth -= s[q] == ')';
            if (depth == 0) {
                *start = i;
                *open = p;
                *close = q;
                return kind;
            }
        }
        return -1;
    }
    return 0;
}

/* Splits the arguments s[open+1 .. close) at depth-0 commas into
 * args[0..*nargs) (pointers into the copy buf, which the caller frees). */
static void split_args(char *buf, char **args, int *nargs, int max)
{
    int depth = 0;
    *nargs = 0;
    args[(*nargs)++] = buf;
    for (char *c = buf; *c; c++) {
        depth += *c == '(';
        depth -= *c == ')';
        if (*c == ',' && depth == 0) {
            *c = '\0';
            if (*nargs == max) {
                (*nargs)++;
                return;
            }
            args[(*nargs)++] = c + 1;
        }
    }
}

static fx_code build(expr_build *b, const char *text, int value_only, expr_node **out);

static fx_code leaf(expr_build *b, const char *text, int value_only, expr_node *n)
{
    fx_ctx *ctx = b->ctx;
    const fx_expr *e = b->e;
    const size_t nev = value_only ? 1 : 1 + e->nder;
    if ((!value_only && ++b->e->npieces > EXPR_MAX_PIECES) || ++b->nleaves > EXPR_MAX_LEAVES)
        return FX_FAIL(ctx, FX_EPARSE, "%s: \"%s\" has more than %d smooth pieces (each "
                       "independent if/min/max/step/abs doubles them)", b->where, b->text,
                       EXPR_MAX_PIECES);
    if (!(n->ev = fx_calloc(ctx, nev, sizeof *n->ev))) return fx_ctx_code(ctx);
    char *copy = strdup(text);
    if (!copy) return FX_FAIL(ctx, FX_ENOMEM, "expression text");
    n->ev[0] = evaluator_create(copy);
    free(copy);
    if (!n->ev[0])
        return FX_FAIL(ctx, FX_EPARSE, "%s: cannot parse expression \"%s\"%s", b->where,
                       b->text, strcmp(text, b->text) ? " (in a piece of it)" : "");
    char **names;
    int count;
    evaluator_get_variables(n->ev[0], &names, &count);
    for (int i = 0; i < count; i++) {
        size_t k = 0;
        while (k < e->nvar && strcmp(names[i], e->vars[k])) k++;
        if (k < e->nvar) continue;
        char *list = NULL;
        for (size_t v = 0; v < e->nvar; v++) {
            char *next = fx_aprintf(ctx, "%s%s%s", list ? list : "", v ? ", " : "",
                                    e->vars[v]);
            free(list);
            if (!(list = next)) return fx_ctx_code(ctx);
        }
        fx_code rc = FX_FAIL(ctx, FX_EPARSE, "%s: unknown variable '%s' in \"%s\" (expected "
                             "%s)", b->where, names[i], b->text, list ? list : "none");
        free(list);
        return rc;
    }
    for (size_t d = 1; d < nev; d++) {
        const char *spec = b->ders[d - 1];
        void *f = n->ev[0];
        int owned = 0;
        for (const char *s = spec; *s;) {
            while (*s == ' ') s++;
            const char *w = s;
            while (*s && *s != ' ') s++;
            if (s == w) break;
            char *var = strndup(w, (size_t)(s - w));
            if (!var) return FX_FAIL(ctx, FX_ENOMEM, "expression derivative");
            void *g = evaluator_derivative(f, var);
            if (owned) evaluator_destroy(f);
            if (!g) {
                fx_code rc = FX_FAIL(ctx, FX_ENOMEM, "%s: cannot differentiate \"%s\" by %s",
                                     b->where, b->text, var);
                free(var);
                return rc;
            }
            free(var);
            f = g;
            owned = 1;
        }
        if (!owned)
            return FX_FAIL(ctx, FX_EINVAL, "fx_expr_create: empty derivative %zu", d);
        n->ev[d] = f;
    }
    return FX_OK;
}

/* The switch found at [start, close] of text: the tested quantity, the
 * test, and the two branch texts. */
static fx_code split_switch(expr_build *b, const char *text, int kind, size_t start,
                            size_t open, size_t close, char **quantity, expr_test *test,
                            char **yes, char **no)
{
    static const char *const names[] = {"", "if", "min", "max", "step", "abs"};
    static const int want[] = {0, 3, 2, 2, 1, 1};
    fx_ctx *ctx = b->ctx;
    char *buf = fx_malloc(ctx, close - open, 1);
    if (!buf) return fx_ctx_code(ctx);
    memcpy(buf, text + open + 1, close - open - 1);
    buf[close - open - 1] = '\0';
    char *args[4];
    int nargs;
    split_args(buf, args, &nargs, 3);
    fx_code rc = FX_OK;
    const char *ybranch = NULL, *nbranch = NULL;
    char *q = NULL;
    if (nargs != want[kind]) {
        rc = FX_FAIL(ctx, FX_EPARSE, "%s: %s() takes %d argument%s%s, not %d, in \"%s\"",
                     b->where, names[kind], want[kind], want[kind] > 1 ? "s" : "",
                     kind == 1 ? " (a comparison, the value where it holds, the value "
                                 "where it does not)" : "",
                     nargs, b->text);
        goto done;
    }
    if (kind == 1) {
        /* The one comparison at depth 0 of the condition. */
        char *cond = args[0], *op = NULL;
        int depth = 0, nops = 0;
        for (char *c = cond; *c; c++) {
            depth += *c == '(';
            depth -= *c == ')';
            if (depth == 0 && (*c == '<' || *c == '>')) {
                nops++;
                op = c;
                if (c[1] == '=') c++;
            }
        }
        if (nops != 1 || strstr(cond, "==")) {
            rc = FX_FAIL(ctx, FX_EPARSE, "%s: the condition \"%s\" of if() in \"%s\" must be "
                         "one comparison with <, <=, > or >=", b->where, cond, b->text);
            goto done;
        }
        const int eq = op[1] == '=';
        *test = op[0] == '<' ? (eq ? TEST_LE : TEST_LT) : (eq ? TEST_GE : TEST_GT);
        op[0] = '\0';
        q = fx_aprintf(ctx, "(%s)-(%s)", cond, op + 1 + eq);
        ybranch = args[1];
        nbranch = args[2];
    } else if (kind == 2 || kind == 3) {
        *test = kind == 2 ? TEST_LE : TEST_GE;
        q = fx_aprintf(ctx, "(%s)-(%s)", args[0], args[1]);
        ybranch = args[0];
        nbranch = args[1];
    } else {
        *test = TEST_GE;
        q = fx_aprintf(ctx, "(%s)", args[0]);
        ybranch = kind == 4 ? "1" : args[0];
        nbranch = kind == 4 ? "0" : NULL;
    }
    if (!q) {
        rc = fx_ctx_code(ctx);
        goto done;
    }
    const int pre = (int)start;
    const char *post = text + close + 1;
    *yes = fx_aprintf(ctx, "%.*s(%s)%s", pre, text, ybranch, post);
    *no = nbranch ? fx_aprintf(ctx, "%.*s(%s)%s", pre, text, nbranch, post)
                  : fx_aprintf(ctx, "%.*s(-(%s))%s", pre, text, args[0], post);
    if (!*yes || !*no) rc = fx_ctx_code(ctx);
    *quantity = q;
    q = NULL;
done:
    free(q);
    free(buf);
    return rc;
}

static fx_code build(expr_build *b, const char *text, int value_only, expr_node **out)
{
    fx_ctx *ctx = b->ctx;
    expr_node *n = fx_calloc(ctx, 1, sizeof *n);
    if (!n) return fx_ctx_code(ctx);
    *out = n;
    size_t start = 0, open = 0, close = 0;
    const int kind = find_switch(text, &start, &open, &close);
    if (kind < 0)
        return FX_FAIL(ctx, FX_EPARSE, "%s: unbalanced parentheses in \"%s\"", b->where,
                       b->text);
    if (kind == 0) return leaf(b, text, value_only, n);
    char *quantity = NULL, *yes = NULL, *no = NULL;
    fx_code rc = split_switch(b, text, kind, start, open, close, &quantity, &n->test, &yes, &no);
    if (!rc) rc = build(b, quantity, 1, &n->quantity);
    if (!rc) rc = build(b, yes, value_only, &n->yes);
    if (!rc) rc = build(b, no, value_only, &n->no);
    free(quantity);
    free(yes);
    free(no);
    return rc;
}

fx_code fx_expr_create(fx_expr **out, const char *text, size_t nvar, const char *const *vars,
                       size_t nder, const char *const *ders, const char *where, fx_ctx *ctx)
{
    *out = NULL;
    fx_expr *e = fx_calloc(ctx, 1, sizeof *e);
    if (!e) return fx_ctx_code(ctx);
    e->nder = nder;
    if (!(e->vars = fx_calloc(ctx, nvar ? nvar : 1, sizeof *e->vars))) {
        free(e);
        return fx_ctx_code(ctx);
    }
    for (; e->nvar < nvar; e->nvar++)
        if (!(e->vars[e->nvar] = strdup(vars[e->nvar]))) {
            fx_expr_destroy(&e);
            return FX_FAIL(ctx, FX_ENOMEM, "expression variables");
        }
    expr_build b = {e, ders, where ? where : "expression", text, 0, ctx};
    fx_code rc = build(&b, text, 0, &e->root);
    if (rc) {
        fx_expr_destroy(&e);
        return rc;
    }
    *out = e;
    return FX_OK;
}
