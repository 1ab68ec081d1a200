/* flexcms run: reading a pipeline file (docs/run.md) with libfyaml, and
 * the ${...} substitution of parameters. */
#include <ctype.h>
#include <libgen.h>
#include <math.h>
#include <matheval.h>
#include <stdlib.h>
#include <string.h>

#include "flexcms/io.h"
#include "flexcms/yaml.h"
#include "run.h"

typedef struct rd {
    const char *path;
    run_plan *p;
    fx_ctx *ctx;
} rd;

/* A message at node n with up to two strings (b NULL: none). */
static fx_code fail(rd *r, struct fy_node *n, const char *fmt, const char *a, const char *b)
{
    return fx_yaml_fail(r->ctx, r->path, n, fmt, a, b ? b : "");
}

static fx_code check_keys(rd *r, struct fy_node *n, const char *what, const char *const *keys)
{
    return fx_yaml_check_keys(r->ctx, r->path, n, what, keys);
}

/* A scalar after substitution (malloc'ed), or NULL on error. */
static char *scalar(rd *r, struct fy_node *n, const char *what)
{
    const char *s = fy_node_is_scalar(n) ? fy_node_get_scalar0(n) : NULL;
    if (!s) {
        fail(r, n, "%s: expected a single value", what, NULL);
        return NULL;
    }
    int line, col;
    fx_yaml_mark(n, &line, &col);
    return run_subst(s, r->p->var, r->p->nvar, r->path, line, r->ctx);
}

static fx_code str(rd *r, struct fy_node *m, const char *key, char *buf, size_t size)
{
    struct fy_node *n = fy_node_mapping_lookup_by_string(m, key, FY_NT);
    if (!n) return FX_OK;
    char *s = scalar(r, n, key);
    if (!s) return fx_ctx_code(r->ctx);
    fx_code rc = FX_OK;
    if (strlen(s) >= size) rc = fail(r, n, "%s: longer than %s characters", key, "the limit");
    else snprintf(buf, size, "%s", s);
    free(s);
    return rc;
}

/* A path relative to the pipeline file's folder. */
static fx_code path_of(rd *r, struct fy_node *m, const char *key, char *buf, size_t size)
{
    char tmp[PATH_MAX] = "";
    fx_code rc = str(r, m, key, tmp, sizeof tmp);
    if (rc || !tmp[0]) return rc;
    if (tmp[0] == '/') snprintf(buf, size, "%s", tmp);
    else if ((size_t)snprintf(buf, size, "%s/%s", r->p->dir, tmp) >= size)
        return FX_FAIL_IN(r->ctx, FX_EINVAL, r->path, 0, "%s: path too long", key);
    return FX_OK;
}

static fx_code num(rd *r, struct fy_node *m, const char *key, double *v)
{
    struct fy_node *n = fy_node_mapping_lookup_by_string(m, key, FY_NT);
    if (!n) return FX_OK;
    char *s = scalar(r, n, key);
    if (!s) return fx_ctx_code(r->ctx);
    fx_code rc = fx_parse_double(s, v) ? FX_OK : fail(r, n, "%s: expected a number, got '%s'",
                                                       key, s);
    free(s);
    return rc;
}

static fx_code count(rd *r, struct fy_node *m, const char *key, long *v)
{
    struct fy_node *n = fy_node_mapping_lookup_by_string(m, key, FY_NT);
    if (!n) return FX_OK;
    char *s = scalar(r, n, key);
    if (!s) return fx_ctx_code(r->ctx);
    fx_code rc = fx_parse_long(s, v) && *v >= 0
                     ? FX_OK
                     : fail(r, n, "%s: expected a count >= 0, got '%s'", key, s);
    free(s);
    return rc;
}

/* A list of strings: a sequence or a single value.  Numbers in a sequence
 * are kept as written ([2, 4, 8]). */
static fx_code list(rd *r, struct fy_node *m, const char *key, run_list *l)
{
    struct fy_node *n = fy_node_mapping_lookup_by_string(m, key, FY_NT);
    if (!n) return FX_OK;
    if (fy_node_is_scalar(n)) {
        if (!(l->v[l->n] = scalar(r, n, key))) return fx_ctx_code(r->ctx);
        l->n++;
        return FX_OK;
    }
    if (!fy_node_is_sequence(n)) return fail(r, n, "%s: expected a list [a, b, ...]", key, NULL);
    void *it = NULL;
    struct fy_node *item;
    while ((item = fy_node_sequence_iterate(n, &it))) {
        if (l->n == RUN_MAXLIST) return fail(r, item, "%s: more than %s items", key, "32");
        if (!(l->v[l->n] = scalar(r, item, key))) return fx_ctx_code(r->ctx);
        l->n++;
    }
    return FX_OK;
}

static fx_code read_parameters(rd *r, struct fy_node *root, const run_var *over, size_t nover)
{
    run_plan *p = r->p;
    struct fy_node *m = fy_node_mapping_lookup_by_string(root, "parameters", FY_NT);
    if (m) {
        if (!fy_node_is_mapping(m))
            return fail(r, m, "parameters: expected a mapping (name: value)", NULL, NULL);
        void *it = NULL;
        struct fy_node_pair *pr;
        while ((pr = fy_node_mapping_iterate(m, &it))) {
            const char *k = fy_node_get_scalar0(fy_node_pair_key(pr));
            const char *v = fy_node_get_scalar0(fy_node_pair_value(pr));
            if (!k || !v)
                return fail(r, fy_node_pair_key(pr), "parameters: expected name: value",
                            NULL, NULL);
            if (p->nvar == RUN_MAXVARS) return fail(r, m, "parameters: more than %s", "16", NULL);
            run_var *x = &p->var[p->nvar++];
            snprintf(x->name, sizeof x->name, "%s", k);
            snprintf(x->value, sizeof x->value, "%s", v);
        }
    }
    for (size_t i = 0; i < nover; i++) {
        size_t k = 0;
        while (k < p->nvar && strcmp(p->var[k].name, over[i].name)) k++;
        if (k == p->nvar) {
            if (p->nvar == RUN_MAXVARS)
                return FX_FAIL_IN(r->ctx, FX_EINVAL, r->path, 0, "too many parameters");
            p->nvar++;
        }
        p->var[k] = over[i];
    }
    return FX_OK;
}

static fx_code read_model(rd *r, struct fy_node *root)
{
    static const char *const keys[] = {"geometry", "gmsh_dim", "set", "mesh", "dim",
                                       "sections", NULL};
    run_plan *p = r->p;
    struct fy_node *m = fy_node_mapping_lookup_by_string(root, "model", FY_NT);
    if (!m) return fail(r, root, "the pipeline has no 'model' (geometry: or mesh:)", NULL, NULL);
    fx_code rc;
    long gd = 3;
    if ((rc = check_keys(r, m, "model", keys)) || (rc = path_of(r, m, "geometry", p->geometry,
                                                                 sizeof p->geometry)) ||
        (rc = path_of(r, m, "mesh", p->mesh, sizeof p->mesh)) ||
        (rc = count(r, m, "gmsh_dim", &gd)) || (rc = count(r, m, "dim", &p->dim)) ||
        (rc = list(r, m, "sections", &p->sections)))
        return rc;
    if (!p->geometry[0] == !p->mesh[0])
        return fail(r, m, "model: give exactly one of 'geometry' (a gmsh .geo) and 'mesh'",
                    NULL, NULL);
    if (gd < 1 || gd > 3) return fail(r, m, "model: gmsh_dim must be 1, 2 or 3", NULL, NULL);
    p->gmsh_dim = (int)gd;
    struct fy_node *set = fy_node_mapping_lookup_by_string(m, "set", FY_NT);
    if (set) {
        if (!fy_node_is_mapping(set))
            return fail(r, set, "model.set: expected a mapping (gmsh constant: value)", NULL,
                        NULL);
        void *it = NULL;
        struct fy_node_pair *pr;
        while ((pr = fy_node_mapping_iterate(set, &it))) {
            const char *k = fy_node_get_scalar0(fy_node_pair_key(pr));
            char *v = scalar(r, fy_node_pair_value(pr), "model.set");
            if (!v) return fx_ctx_code(r->ctx);
            if (p->gmsh_set.n == RUN_MAXLIST) {
                free(v);
                return fail(r, set, "model.set: more than %s constants", "32", NULL);
            }
            size_t len = strlen(k ? k : "") + strlen(v) + 2;
            char *kv = malloc(len);
            if (kv) snprintf(kv, len, "%s=%s", k ? k : "", v);
            free(v);
            if (!kv) return FX_FAIL(r->ctx, FX_ENOMEM, "model.set");
            p->gmsh_set.v[p->gmsh_set.n++] = kv;
        }
    }
    return FX_OK;
}

/* A list of up to max numbers; returns the count or -1 (error set). */
static long nums(rd *r, struct fy_node *n, const char *what, double *v, size_t max)
{
    if (!n || !fy_node_is_sequence(n))
        return fail(r, n, "%s: expected a list of numbers [x, y]", what, NULL), -1;
    void *it = NULL;
    struct fy_node *item;
    size_t k = 0;
    while ((item = fy_node_sequence_iterate(n, &it))) {
        if (k == max) return fail(r, item, "%s: too many numbers", what, NULL), -1;
        char *s = scalar(r, item, what);
        if (!s) return -1;
        int ok = fx_parse_double(s, &v[k]);
        if (!ok) fail(r, item, "%s: expected a number, got '%s'", what, s);
        free(s);
        if (!ok) return -1;
        k++;
    }
    return (long)k;
}

/* reduce.gauges: [{name, at: [x, y(, z)], xi: [..]}] */
static fx_code read_gauges(rd *r, struct fy_node *g)
{
    static const char *const gkeys[] = {"name", "at", "xi", NULL};
    run_plan *p = r->p;
    fx_code rc;
    if (!fy_node_is_sequence(g) || !fy_node_sequence_item_count(g))
        return fail(r, g, "reduce: gauges: expected a list of {name, at: [x, y]}", NULL, NULL);
    void *it = NULL;
    struct fy_node *item;
    while ((item = fy_node_sequence_iterate(g, &it))) {
        if (p->ngauge == RUN_MAXGAUGE) return fail(r, item, "reduce: more than %s gauges", "8",
                                                   NULL);
        size_t k = p->ngauge++;
        p->gauge_at[k][0] = p->gauge_at[k][1] = p->gauge_at[k][2] = 0;
        p->gauge_xi[k][0] = p->gauge_xi[k][1] = p->gauge_xi[k][2] = NAN;
        if ((rc = check_keys(r, item, "gauge", gkeys)) ||
            (rc = str(r, item, "name", p->gauge_name[k], sizeof p->gauge_name[k])))
            return rc;
        if (!p->gauge_name[k][0]) return fail(r, item, "gauge: 'name' is required", NULL, NULL);
        long c = nums(r, fy_node_mapping_lookup_by_string(item, "at", FY_NT), "gauge: at",
                      p->gauge_at[k], 3);
        if (c < 0) return fx_ctx_code(r->ctx);
        if (c < 2) return fail(r, item, "gauge: at: expected [x, y] or [x, y, z]", NULL, NULL);
        struct fy_node *xn = fy_node_mapping_lookup_by_string(item, "xi", FY_NT);
        if (xn && nums(r, xn, "gauge: xi", p->gauge_xi[k], 3) != 3)
            return fx_ctx_code(r->ctx) ? fx_ctx_code(r->ctx)
                                       : fail(r, xn, "gauge: xi: expected 3 numbers", NULL,
                                              NULL);
    }
    return FX_OK;
}

static fx_code read_stages(rd *r, struct fy_node *root)
{
    static const char *const akeys[] = {"args", NULL};
    static const char *const mkeys[] = {"count", "fmax", "args", NULL};
    static const char *const rkeys[] = {"interface", "joints", "modes", "fmax", "recover",
                                        "gauges", "args", NULL};
    static const char *const ckeys[] = {"fix", "sweep", "compare", "args", NULL};
    static const char *const skeys[] = {"study", "args", NULL};
    run_plan *p = r->p;
    fx_code rc = FX_OK;
    struct fy_node *n;
    if ((n = fy_node_mapping_lookup_by_string(root, "assemble", FY_NT))) {
        p->assemble = 1;
        if (!fy_node_is_scalar(n) &&
            ((rc = check_keys(r, n, "assemble", akeys)) ||
             (rc = list(r, n, "args", &p->assemble_args))))
            return rc;
    }
    if ((n = fy_node_mapping_lookup_by_string(root, "modes", FY_NT))) {
        p->assemble = p->eig = 1;           /* the matrices come from assemble */
        p->eig_n = -1;
        if ((rc = check_keys(r, n, "modes", mkeys)) || (rc = count(r, n, "count", &p->eig_n)) ||
            (rc = num(r, n, "fmax", &p->eig_fmax)) || (rc = list(r, n, "args", &p->eig_args)))
            return rc;
        if (p->eig_n == 0 || (p->eig_n > 0 && p->eig_fmax > 0))
            return fail(r, n, "modes: give one of 'count' (>= 1) and 'fmax'", NULL, NULL);
    }
    if ((n = fy_node_mapping_lookup_by_string(root, "reduce", FY_NT))) {
        p->reduce = 1;
        if ((rc = check_keys(r, n, "reduce", rkeys)) ||
            (rc = list(r, n, "interface", &p->interface)) ||
            (rc = list(r, n, "joints", &p->joints)) || (rc = count(r, n, "modes", &p->modes)) ||
            (rc = num(r, n, "fmax", &p->fmax)) ||
            (rc = str(r, n, "recover", p->recover, sizeof p->recover)) ||
            (rc = list(r, n, "args", &p->reduce_args)))
            return rc;
        if (!p->interface.n) return fail(r, n, "reduce: 'interface' is required", NULL, NULL);
        struct fy_node *g = fy_node_mapping_lookup_by_string(n, "gauges", FY_NT);
        if (g && (rc = read_gauges(r, g))) return rc;
        if ((p->modes >= 0) == (p->fmax > 0))
            return fail(r, n, "reduce: give exactly one of 'modes' and 'fmax'", NULL, NULL);
    }
    if ((n = fy_node_mapping_lookup_by_string(root, "compare", FY_NT))) {
        if (!p->reduce) return fail(r, n, "compare needs the 'reduce' stage", NULL, NULL);
        p->compare = 1;
        run_list sw = {0};
        if (!fy_node_is_scalar(n) &&
            ((rc = check_keys(r, n, "compare", ckeys)) || (rc = list(r, n, "fix", &p->fix)) ||
             (rc = list(r, n, "sweep", &sw)) || (rc = count(r, n, "compare", &p->compare_k)) ||
             (rc = list(r, n, "args", &p->compare_args)))) {
            for (size_t i = 0; i < sw.n; i++) free(sw.v[i]);
            return rc;
        }
        for (size_t i = 0; i < sw.n; i++) {
            size_t len = strlen(p->sweep_modes);
            snprintf(p->sweep_modes + len, sizeof p->sweep_modes - len, "%s%s", i ? "," : "",
                     sw.v[i]);
            free(sw.v[i]);
        }
    }
    if ((n = fy_node_mapping_lookup_by_string(root, "simulate", FY_NT))) {
        p->simulate = 1;
        if ((rc = check_keys(r, n, "simulate", skeys)) ||
            (rc = path_of(r, n, "study", p->study, sizeof p->study)) ||
            (rc = list(r, n, "args", &p->simulate_args)))
            return rc;
        if (!p->study[0]) return fail(r, n, "simulate: 'study' (a study file) is required",
                                      NULL, NULL);
    }
    return FX_OK;
}

static fx_code read_stress(rd *r, struct fy_node *root)
{
    static const char *const keys[] = {"body", "against", "quasi_static", NULL};
    run_plan *p = r->p;
    struct fy_node *n = fy_node_mapping_lookup_by_string(root, "stress", FY_NT);
    if (!n) return FX_OK;
    fx_code rc;
    static const char *const qkeys[] = {"parameter", "value", "power", NULL};
    char qs[16] = "false";
    if ((rc = check_keys(r, n, "stress", keys)) ||
        (rc = str(r, n, "body", p->stress_body, sizeof p->stress_body)) ||
        (rc = str(r, n, "against", p->stress_against, sizeof p->stress_against)))
        return rc;
    struct fy_node *qn = fy_node_mapping_lookup_by_string(n, "quasi_static", FY_NT);
    p->qs_power = 2;
    if (qn && fy_node_is_mapping(qn)) {
        /* the same mechanism at a low speed, its stress scaled */
        if ((rc = check_keys(r, qn, "stress.quasi_static", qkeys)) ||
            (rc = str(r, qn, "parameter", p->qs_param, sizeof p->qs_param)) ||
            (rc = str(r, qn, "value", p->qs_value, sizeof p->qs_value)) ||
            (rc = num(r, qn, "power", &p->qs_power)))
            return rc;
        double v;
        size_t k = 0;
        while (k < p->nvar && strcmp(p->var[k].name, p->qs_param)) k++;
        if (!p->qs_param[0] || k == p->nvar)
            return fail(r, qn, "stress.quasi_static: 'parameter' must be one of the pipeline's "
                        "parameters", NULL, NULL);
        if (!fx_parse_double(p->qs_value, &v) || !(v > 0))
            return fail(r, qn, "stress.quasi_static: 'value' must be a number > 0, got '%s'",
                        p->qs_value, NULL);
        snprintf(qs, sizeof qs, "true");
    } else if ((rc = str(r, n, "quasi_static", qs, sizeof qs))) {
        return rc;
    }
    if (!p->reduce || !p->simulate)
        return fail(r, n, "stress needs the 'reduce' and 'simulate' stages", NULL, NULL);
    if (!p->stress_body[0])
        return fail(r, n, "stress: 'body' (the study's body made by this pipeline) is required",
                    NULL, NULL);
    if (!strcmp(qs, "true")) p->quasi_static = 1;
    else if (strcmp(qs, "false"))
        return fail(r, n, "stress: quasi_static: expected true or false, got '%s'", qs, NULL);
    if (!p->ngauge)
        return fail(r, n, "stress needs gauges: reduce: gauges: [{name, at: [x, y]}]", NULL,
                    NULL);
    p->stress = 1;
    return FX_OK;
}

static fx_code read_sweep_checks(rd *r, struct fy_node *root)
{
    static const char *const wkeys[] = {"parameter", "unit", "values", "plot", NULL};
    static const char *const ckeys[] = {"mass", "frequencies", "channels", NULL};
    static const char *const hkeys[] = {"name", "rms", "what", NULL};
    static const char *const mkeys[] = {"value", "rtol", "what", NULL};
    static const char *const fkeys[] = {"mode", "hz", "what", NULL};
    run_plan *p = r->p;
    fx_code rc;
    struct fy_node *n = fy_node_mapping_lookup_by_string(root, "sweep", FY_NT);
    if (n) {
        if ((rc = check_keys(r, n, "sweep", wkeys)) ||
            (rc = str(r, n, "parameter", p->sweep_name, sizeof p->sweep_name)) ||
            (rc = str(r, n, "unit", p->sweep_unit, sizeof p->sweep_unit)) ||
            (rc = list(r, n, "values", &p->sweep_values)) ||
            (rc = list(r, n, "plot", &p->sweep_plot)))
            return rc;
        if (!p->sweep_name[0] || !p->sweep_values.n)
            return fail(r, n, "sweep: needs 'parameter' and 'values'", NULL, NULL);
    }
    if ((rc = read_stress(r, root))) return rc;
    if (!(n = fy_node_mapping_lookup_by_string(root, "checks", FY_NT))) return FX_OK;
    if ((rc = check_keys(r, n, "checks", ckeys))) return rc;
    struct fy_node *m = fy_node_mapping_lookup_by_string(n, "mass", FY_NT);
    p->mass_rtol = 1e-3;
    if (m && ((rc = check_keys(r, m, "checks.mass", mkeys)) || (rc = num(r, m, "value",
                                                                         &p->mass_ref)) ||
              (rc = num(r, m, "rtol", &p->mass_rtol)) ||
              (rc = str(r, m, "what", p->mass_what, sizeof p->mass_what))))
        return rc;
    struct fy_node *hs = fy_node_mapping_lookup_by_string(n, "channels", FY_NT);
    if (hs) {
        if (!fy_node_is_sequence(hs))
            return fail(r, hs, "checks.channels: expected a list of {name, rms, what}", NULL,
                        NULL);
        void *hi = NULL;
        struct fy_node *item;
        while ((item = fy_node_sequence_iterate(hs, &hi))) {
            if (p->ncref == RUN_MAXREF) return fail(r, item, "checks.channels: more than %s",
                                                    "16", NULL);
            size_t k = p->ncref++;
            p->cref[k].rms = NAN;
            if ((rc = check_keys(r, item, "checks.channels", hkeys)) ||
                (rc = str(r, item, "name", p->cref[k].name, sizeof p->cref[k].name)) ||
                (rc = num(r, item, "rms", &p->cref[k].rms)) ||
                (rc = str(r, item, "what", p->cref[k].what, sizeof p->cref[k].what)))
                return rc;
            if (!p->cref[k].name[0] || !isfinite(p->cref[k].rms))
                return fail(r, item, "checks.channels: needs a name and an rms", NULL, NULL);
        }
    }
    struct fy_node *f = fy_node_mapping_lookup_by_string(n, "frequencies", FY_NT);
    if (!f) return FX_OK;
    if (!fy_node_is_sequence(f))
        return fail(r, f, "checks.frequencies: expected a list of {mode, hz, what}", NULL, NULL);
    void *it = NULL;
    struct fy_node *item;
    while ((item = fy_node_sequence_iterate(f, &it))) {
        if (p->nref == RUN_MAXREF) return fail(r, item, "checks.frequencies: more than %s",
                                               "16", NULL);
        run_ref *x = &p->ref[p->nref++];
        if ((rc = check_keys(r, item, "checks.frequencies", fkeys)) ||
            (rc = count(r, item, "mode", &x->mode)) || (rc = num(r, item, "hz", &x->hz)) ||
            (rc = str(r, item, "what", x->what, sizeof x->what)))
            return rc;
        if (x->mode < 1 || !(x->hz > 0))
            return fail(r, item, "checks.frequencies: needs mode >= 1 and hz > 0", NULL, NULL);
    }
    return FX_OK;
}

fx_code run_plan_read(const char *path, const run_var *vars, size_t nvars, run_plan *p,
                      fx_ctx *ctx)
{
    memset(p, 0, sizeof *p);
    p->modes = -1;
    snprintf(p->path, sizeof p->path, "%s", path);
    char tmp[PATH_MAX];
    snprintf(tmp, sizeof tmp, "%s", path);
    snprintf(p->dir, sizeof p->dir, "%s", dirname(tmp));
    rd r = {p->path, p, ctx};
    struct fy_document *doc = NULL;
    fx_code rc = fx_yaml_load(path, "pipeline file", &doc, ctx);
    if (rc) goto done;
    struct fy_node *root = fy_document_root(doc);
    static const char *const keys[] = {"title", "parameters", "model", "assemble", "modes", "reduce",
                                       "compare", "simulate", "stress", "sweep", "checks",
                                       NULL};
    if (!root) {
        rc = FX_FAIL_IN(ctx, FX_EPARSE, path, 1, "the pipeline file is empty");
        goto done;
    }
    if ((rc = check_keys(&r, root, "pipeline", keys)) ||
        (rc = read_parameters(&r, root, vars, nvars)) ||
        (rc = str(&r, root, "title", p->title, sizeof p->title)) ||
        (rc = read_model(&r, root)) || (rc = read_stages(&r, root)) ||
        (rc = read_sweep_checks(&r, root)))
        goto done;
done:
    if (doc) fy_document_destroy(doc);
    if (rc) run_plan_free(p);
    return rc;
}

static void list_free(run_list *l)
{
    for (size_t i = 0; i < l->n; i++) free(l->v[i]);
    l->n = 0;
}

void run_plan_free(run_plan *p)
{
    run_list *ls[] = {&p->gmsh_set, &p->sections, &p->assemble_args, &p->eig_args, &p->interface,
                      &p->joints, &p->reduce_args, &p->fix, &p->compare_args,
                      &p->simulate_args, &p->sweep_values, &p->sweep_plot};
    for (size_t i = 0; i < sizeof ls / sizeof ls[0]; i++) list_free(ls[i]);
}

/* ---- ${...} substitution -------------------------------------------- */
typedef struct sbuf {
    char *s;
    size_t n, cap;
} sbuf;

static int put(sbuf *b, const char *s, size_t n)
{
    if (b->n + n + 1 > b->cap) {
        size_t cap = 2 * (b->n + n + 1) + 64;
        char *t = realloc(b->s, cap);
        if (!t) return 0;
        b->s = t;
        b->cap = cap;
    }
    memcpy(b->s + b->n, s, n);
    b->n += n;
    b->s[b->n] = 0;
    return 1;
}

static fx_code eval(const char *expr, const run_var *var, size_t nvar, const char *where,
                    long line, double *out, fx_ctx *ctx)
{
    char *e = strdup(expr);
    void *ev = e ? evaluator_create(e) : NULL;
    free(e);
    if (!ev) return FX_FAIL_IN(ctx, FX_EPARSE, where, line, "${= %s}: not an expression", expr);
    char **names;
    int nn;
    evaluator_get_variables(ev, &names, &nn);
    char *vn[RUN_MAXVARS];
    double vv[RUN_MAXVARS];
    fx_code rc = FX_OK;
    for (int i = 0; i < nn && !rc; i++) {
        size_t k = 0;
        while (k < nvar && strcmp(var[k].name, names[i])) k++;
        if (k == nvar)
            rc = FX_FAIL_IN(ctx, FX_EPARSE, where, line, "${= %s}: '%s' is not a parameter",
                            expr, names[i]);
        else if (!fx_parse_double(var[k].value, &vv[i]))
            rc = FX_FAIL_IN(ctx, FX_EPARSE, where, line, "${= %s}: parameter %s = '%s' is not "
                            "a number", expr, names[i], var[k].value);
        vn[i] = names[i];
    }
    if (!rc) {
        *out = evaluator_evaluate(ev, nn, vn, vv);
        if (!isfinite(*out))
            rc = FX_FAIL_IN(ctx, FX_EINVAL, where, line, "${= %s} is not finite", expr);
    }
    evaluator_destroy(ev);
    return rc;
}

char *run_subst(const char *text, const run_var *var, size_t nvar, const char *where,
                long line, fx_ctx *ctx)
{
    sbuf b = {0};
    const char *s = text;
    if (!put(&b, "", 0)) goto nomem;
    for (;;) {
        const char *d = strstr(s, "${");
        if (!d) break;
        if (!put(&b, s, (size_t)(d - s))) goto nomem;
        for (const char *q = s; q < d; q++) line += *q == '\n';
        const char *end = strchr(d, '}');
        if (!end) {
            FX_FAIL_IN(ctx, FX_EPARSE, where, line, "'${' without its closing '}'");
            goto fail;
        }
        char name[256];
        size_t len = (size_t)(end - d - 2);
        snprintf(name, sizeof name, "%.*s", (int)(len < 255 ? len : 255), d + 2);
        if (name[0] == '=') {
            double v = 0;
            char out[64];
            if (eval(name + 1, var, nvar, where, line, &v, ctx)) goto fail;
            snprintf(out, sizeof out, "%.15g", v);
            if (!put(&b, out, strlen(out))) goto nomem;
        } else {
            size_t k = 0;
            while (k < nvar && strcmp(var[k].name, name)) k++;
            if (k == nvar) {
                FX_FAIL_IN(ctx, FX_EPARSE, where, line, "${%s}: no such parameter", name);
                goto fail;
            }
            if (!put(&b, var[k].value, strlen(var[k].value))) goto nomem;
        }
        s = end + 1;
    }
    if (!put(&b, s, strlen(s))) goto nomem;
    return b.s;
nomem:
    FX_FAIL(ctx, FX_ENOMEM, "substitution");
fail:
    free(b.s);
    return NULL;
}

/* ---- hashing ----------------------------------------------------------- */
uint64_t run_fnv(uint64_t h, const void *data, size_t n)
{
    const unsigned char *p = data;
    for (size_t i = 0; i < n; i++) {
        h ^= p[i];
        h *= 0x100000001b3ULL;
    }
    return h;
}

int run_fnv_file(uint64_t *h, const char *path)
{
    FILE *fp = fopen(path, "rb");
    if (!fp) return 0;
    unsigned char buf[65536];
    size_t n;
    uint64_t x = *h;
    while ((n = fread(buf, 1, sizeof buf, fp)) > 0) x = run_fnv(x, buf, n);
    int ok = !ferror(fp);
    fclose(fp);
    if (ok) *h = x;
    return ok;
}
