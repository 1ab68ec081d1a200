/* flexcms run: reading a pipeline file (docs/run.md) with libfyaml, and
 * the ${...} substitution of parameters. */
#include <ctype.h>
#include <libgen.h>
#include <math.h>
#include <matheval.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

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

/* The plan's string *dst (freed first) set to s, taken over. */
static void take(char **dst, char *s)
{
    free(*dst);
    *dst = s;
}

static fx_code str(rd *r, struct fy_node *m, const char *key, char **dst)
{
    struct fy_node *n = fy_node_mapping_lookup_by_string(m, key, FY_NT);
    if (!n) return FX_OK;
    char *s = scalar(r, n, key);
    if (!s) return fx_ctx_code(r->ctx);
    take(dst, s);
    return FX_OK;
}

/* A path relative to the pipeline file's folder. */
static fx_code path_of(rd *r, struct fy_node *m, const char *key, char **dst)
{
    fx_code rc = str(r, m, key, dst);
    if (rc || !(*dst)[0] || (*dst)[0] == '/') return rc;
    char *s = fx_aprintf(r->ctx, "%s/%s", r->p->dir, *dst);
    if (!s) return fx_ctx_code(r->ctx);
    take(dst, s);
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

static void list_free(run_list *l);

/* Appends s (taken over; freed on failure) to l. */
static fx_code push(rd *r, run_list *l, char *s)
{
    if (l->n == l->cap) {
        const size_t cap = l->cap ? 2 * l->cap : 8;
        char **v = realloc(l->v, cap * sizeof *v);
        if (!v) {
            free(s);
            return FX_FAIL(r->ctx, FX_ENOMEM, "%s: a list", r->path);
        }
        l->v = v;
        l->cap = cap;
    }
    l->v[l->n++] = s;
    return FX_OK;
}

/* true or false (absent: *v unchanged). */
static fx_code flag(rd *r, struct fy_node *m, const char *key, int *v)
{
    char *s = NULL;
    fx_code rc = str(r, m, key, &s);
    if (rc || !s) return rc;
    if (!strcmp(s, "true")) *v = 1;
    else if (!strcmp(s, "false")) *v = 0;
    else rc = fail(r, fy_node_mapping_lookup_by_string(m, key, FY_NT),
                   "%s: expected true or false, got '%s'", key, s);
    free(s);
    return rc;
}

/* A list of strings: a sequence or a single value.  Numbers in a sequence
 * are kept as written ([2, 4, 8]). */
static fx_code list(rd *r, struct fy_node *m, const char *key, run_list *l)
{
    struct fy_node *n = fy_node_mapping_lookup_by_string(m, key, FY_NT);
    if (!n) return FX_OK;
    char *s;
    if (fy_node_is_scalar(n))
        return (s = scalar(r, n, key)) ? push(r, l, s) : fx_ctx_code(r->ctx);
    if (!fy_node_is_sequence(n)) return fail(r, n, "%s: expected a list [a, b, ...]", key, NULL);
    void *it = NULL;
    struct fy_node *item;
    fx_code rc;
    while ((item = fy_node_sequence_iterate(n, &it)))
        if (!(s = scalar(r, item, key)) || (rc = push(r, l, s))) return fx_ctx_code(r->ctx);
    return FX_OK;
}

/* Sets parameter name to value (copies), adding it if new. */
static fx_code set_var(rd *r, const char *name, const char *value)
{
    run_plan *p = r->p;
    size_t k = 0;
    while (k < p->nvar && strcmp(p->var[k].name, name)) k++;
    char *v = strdup(value);
    if (!v) return FX_FAIL(r->ctx, FX_ENOMEM, "%s: parameters", r->path);
    if (k < p->nvar) {
        take(&p->var[k].value, v);
        return FX_OK;
    }
    run_var *x = realloc(p->var, (p->nvar + 1) * sizeof *x);
    char *nm = strdup(name);
    if (x) p->var = x;
    if (!x || !nm) {
        free(v);
        free(nm);
        return FX_FAIL(r->ctx, FX_ENOMEM, "%s: parameters", r->path);
    }
    p->var[p->nvar++] = (run_var){nm, v};
    return FX_OK;
}

static fx_code read_parameters(rd *r, struct fy_node *root, const run_var *over, size_t nover)
{
    struct fy_node *m = fy_node_mapping_lookup_by_string(root, "parameters", FY_NT);
    fx_code rc;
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
            if ((rc = set_var(r, k, v))) return rc;
        }
    }
    for (size_t i = 0; i < nover; i++)
        if ((rc = set_var(r, over[i].name, over[i].value))) return rc;
    return FX_OK;
}

/* model: link: {urdf: FILE, link: NAME, size: H, args: [...]}: the link
 * stage makes the model (docs/run.md). */
static fx_code read_link(rd *r, struct fy_node *m)
{
    static const char *const keys[] = {"urdf", "link", "size", "args", NULL};
    run_plan *p = r->p;
    struct fy_node *l = fy_node_mapping_lookup_by_string(m, "link", FY_NT);
    fx_code rc;
    if (!l) return FX_OK;
    if (!fy_node_is_mapping(l))
        return fail(r, l, "model.link: expected a mapping {urdf: FILE, link: NAME, ...}", NULL,
                    NULL);
    if ((rc = check_keys(r, l, "model.link", keys)) || (rc = str(r, l, "urdf", &p->link_urdf)) ||
        (rc = str(r, l, "link", &p->link_name)) || (rc = num(r, l, "size", &p->link_size)) ||
        (rc = list(r, l, "args", &p->link_args)))
        return rc;
    if (!p->link_urdf[0] || !p->link_name[0])
        return fail(r, l, "model.link: needs urdf: (the robot) and link: (its link's name)",
                    NULL, NULL);
    if (strncmp(p->link_urdf, "package://", 10) && (rc = path_of(r, l, "urdf", &p->link_urdf)))
        return rc;   /* a package:// robot is found by the link stage's --package */
    if (p->link_size < 0 || isnan(p->link_size))
        return fail(r, l, "model.link: size must be positive", NULL, NULL);
    return FX_OK;
}

static fx_code read_model(rd *r, struct fy_node *root)
{
    static const char *const keys[] = {"geometry", "gmsh_dim", "set", "mesh", "link", "dim",
                                       "sections", "allow_scripts", NULL};
    run_plan *p = r->p;
    struct fy_node *m = fy_node_mapping_lookup_by_string(root, "model", FY_NT);
    if (!m) return fail(r, root, "the pipeline has no 'model' (geometry:, mesh: or link:)",
                        NULL, NULL);
    fx_code rc;
    long gd = 3;
    if ((rc = check_keys(r, m, "model", keys)) || (rc = path_of(r, m, "geometry", &p->geometry)) ||
        (rc = path_of(r, m, "mesh", &p->mesh)) || (rc = read_link(r, m)) ||
        (rc = count(r, m, "gmsh_dim", &gd)) || (rc = count(r, m, "dim", &p->dim)) ||
        (rc = list(r, m, "sections", &p->sections)))
        return rc;
    if (!!p->geometry[0] + !!p->mesh[0] + !!p->link_urdf[0] != 1)
        return fail(r, m, "model: give exactly one of 'geometry' (a gmsh .geo), 'mesh' and "
                    "'link' (a URDF robot's link)", NULL, NULL);
    if (gd < 1 || gd > 3) return fail(r, m, "model: gmsh_dim must be 1, 2 or 3", NULL, NULL);
    p->gmsh_dim = (int)gd;
    if ((rc = flag(r, m, "allow_scripts", &p->allow_scripts))) return rc;
    const size_t gl = strlen(p->geometry);
    if (gl > 3 && !strcasecmp(p->geometry + gl - 3, ".py") && !p->allow_scripts)
        return fail(r, fy_node_mapping_lookup_by_string(m, "geometry", FY_NT),
                    "model.geometry: '%s' is a Python script, which gmsh would run as a "
                    "program; set 'allow_scripts: true' in model: to allow it", p->geometry,
                    NULL);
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
            size_t kl = k ? strspn(k, "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                          "0123456789_") : 0;
            if (!k || !k[0] || k[kl] || isdigit((unsigned char)k[0])) {
                free(v);
                return fail(r, fy_node_pair_key(pr), "model.set: '%s' is not a gmsh "
                            "constant's name (letters, digits, _)", k ? k : "", NULL);
            }
            char *kv = fx_aprintf(r->ctx, "%s=%s", k, v);
            free(v);
            if (!kv || (rc = push(r, &p->gmsh_set, kv))) return fx_ctx_code(r->ctx);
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

/* One more element of *a (n of size el before), zeroed; NULL when out of
 * memory (recorded). */
static void *grow_one(rd *r, void *a, size_t n, size_t el, const char *what)
{
    char *x = realloc(a, (n + 1) * el);
    if (!x) {
        FX_FAIL(r->ctx, FX_ENOMEM, "%s: %s", r->path, what);
        return NULL;
    }
    memset(x + n * el, 0, el);
    return x;
}

/* A new gauge (name "", at 0, xi NAN) or NULL when out of memory. */
static fx_code add_gauge(rd *r)
{
    run_plan *p = r->p;
    const size_t k = p->ngauge;
    char **nm = grow_one(r, p->gauge_name, k, sizeof *nm, "gauges");
    if (nm) p->gauge_name = nm;
    double(*at)[3] = nm ? grow_one(r, p->gauge_at, k, sizeof *at, "gauges") : NULL;
    if (at) p->gauge_at = at;
    double(*xi)[3] = at ? grow_one(r, p->gauge_xi, k, sizeof *xi, "gauges") : NULL;
    if (xi) p->gauge_xi = xi;
    if (!xi || !(nm[k] = strdup(""))) return FX_FAIL(r->ctx, FX_ENOMEM, "%s: gauges", r->path);
    xi[k][0] = xi[k][1] = xi[k][2] = NAN;
    p->ngauge++;
    return FX_OK;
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
        if ((rc = add_gauge(r))) return rc;
        const size_t k = p->ngauge - 1;
        if ((rc = check_keys(r, item, "gauge", gkeys)) ||
            (rc = str(r, item, "name", &p->gauge_name[k])))
            return rc;
        /* the name is part of file names (stress_NAME.svg) and channel names */
        const char *gn = p->gauge_name[k];
        if (!gn[0] || gn[strspn(gn, "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                    "0123456789_-")])
            return fail(r, item, "gauge: 'name' must be letters, digits, _ and -, got '%s'", gn,
                        NULL);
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
    static const char *const fkeys[] = {"input", "output", "band", "args", NULL};
    static const char *const bkeys[] = {"sweep", "args", NULL};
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
            (rc = str(r, n, "recover", &p->recover)) ||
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
            list_free(&sw);
            return rc;
        }
        for (size_t i = 0; i < sw.n && !rc; i++) {
            char *j = fx_aprintf(r->ctx, "%s%s%s", p->sweep_modes, i ? "," : "", sw.v[i]);
            if (j) take(&p->sweep_modes, j);
            else rc = fx_ctx_code(r->ctx);
        }
        list_free(&sw);
        if (rc) return rc;
    }
    if ((n = fy_node_mapping_lookup_by_string(root, "frf", FY_NT))) {
        if (!p->reduce) return fail(r, n, "frf needs the 'reduce' stage", NULL, NULL);
        p->frf = 1;
        if ((rc = check_keys(r, n, "frf", fkeys)) || (rc = str(r, n, "input", &p->frf_input)) ||
            (rc = list(r, n, "output", &p->frf_output)) ||
            (rc = str(r, n, "band", &p->frf_band)) || (rc = list(r, n, "args", &p->frf_args)))
            return rc;
        if (!p->frf_input[0] || !p->frf_output.n || !p->frf_band[0])
            return fail(r, n, "frf: 'input', 'output' and 'band' are required", NULL, NULL);
    }
    if ((n = fy_node_mapping_lookup_by_string(root, "simulate", FY_NT))) {
        p->simulate = 1;
        if ((rc = check_keys(r, n, "simulate", skeys)) ||
            (rc = path_of(r, n, "study", &p->study)) ||
            (rc = list(r, n, "args", &p->simulate_args)))
            return rc;
        if (!p->study[0]) return fail(r, n, "simulate: 'study' (a study file) is required",
                                      NULL, NULL);
    }
    if ((n = fy_node_mapping_lookup_by_string(root, "stability", FY_NT))) {
        if (!p->simulate) return fail(r, n, "stability needs the 'simulate' stage (its study)",
                                      NULL, NULL);
        p->stability = 1;
        if ((rc = check_keys(r, n, "stability", bkeys)) ||
            (rc = str(r, n, "sweep", &p->stab_sweep)) || (rc = list(r, n, "args", &p->stab_args)))
            return rc;
        if (!p->stab_sweep[0])
            return fail(r, n, "stability: 'sweep' (rpm=A:B:N) is required", NULL, NULL);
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
    if ((rc = check_keys(r, n, "stress", keys)) ||
        (rc = str(r, n, "body", &p->stress_body)) ||
        (rc = str(r, n, "against", &p->stress_against)))
        return rc;
    struct fy_node *qn = fy_node_mapping_lookup_by_string(n, "quasi_static", FY_NT);
    p->qs_power = 2;
    if (qn && fy_node_is_mapping(qn)) {
        /* the same mechanism at a low speed, its stress scaled */
        if ((rc = check_keys(r, qn, "stress.quasi_static", qkeys)) ||
            (rc = str(r, qn, "parameter", &p->qs_param)) ||
            (rc = str(r, qn, "value", &p->qs_value)) ||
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
        p->quasi_static = 1;
    } else if ((rc = flag(r, n, "quasi_static", &p->quasi_static))) {
        return rc;
    }
    if (!p->reduce || !p->simulate)
        return fail(r, n, "stress needs the 'reduce' and 'simulate' stages", NULL, NULL);
    if (!p->stress_body[0])
        return fail(r, n, "stress: 'body' (the study's body made by this pipeline) is required",
                    NULL, NULL);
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
            (rc = str(r, n, "parameter", &p->sweep_name)) ||
            (rc = str(r, n, "unit", &p->sweep_unit)) ||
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
              (rc = str(r, m, "what", &p->mass_what))))
        return rc;
    struct fy_node *hs = fy_node_mapping_lookup_by_string(n, "channels", FY_NT);
    if (hs) {
        if (!fy_node_is_sequence(hs))
            return fail(r, hs, "checks.channels: expected a list of {name, rms, what}", NULL,
                        NULL);
        void *hi = NULL;
        struct fy_node *item;
        while ((item = fy_node_sequence_iterate(hs, &hi))) {
            run_cref *cr = grow_one(r, p->cref, p->ncref, sizeof *cr, "checks.channels");
            if (!cr) return fx_ctx_code(r->ctx);
            p->cref = cr;
            const size_t k = p->ncref++;
            p->cref[k].rms = NAN;
            if (!(p->cref[k].name = strdup("")) || !(p->cref[k].what = strdup("")))
                return FX_FAIL(r->ctx, FX_ENOMEM, "%s: checks.channels", r->path);
            if ((rc = check_keys(r, item, "checks.channels", hkeys)) ||
                (rc = str(r, item, "name", &p->cref[k].name)) ||
                (rc = num(r, item, "rms", &p->cref[k].rms)) ||
                (rc = str(r, item, "what", &p->cref[k].what)))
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
        run_ref *rf = grow_one(r, p->ref, p->nref, sizeof *rf, "checks.frequencies");
        if (!rf) return fx_ctx_code(r->ctx);
        p->ref = rf;
        run_ref *x = &p->ref[p->nref++];
        if (!(x->what = strdup("")))
            return FX_FAIL(r->ctx, FX_ENOMEM, "%s: checks.frequencies", r->path);
        if ((rc = check_keys(r, item, "checks.frequencies", fkeys)) ||
            (rc = count(r, item, "mode", &x->mode)) || (rc = num(r, item, "hz", &x->hz)) ||
            (rc = str(r, item, "what", &x->what)))
            return rc;
        if (x->mode < 1 || !(x->hz > 0))
            return fail(r, item, "checks.frequencies: needs mode >= 1 and hz > 0", NULL, NULL);
    }
    return FX_OK;
}

/* Every string field of the plan, for run_plan_read (all "" first) and
 * run_plan_free; returns their count. */
#define RUN_NSTRINGS 20
static size_t strings(run_plan *p, char ***f)
{
    size_t n = 0;
    char **one[] = {&p->path, &p->dir, &p->title, &p->geometry, &p->mesh, &p->recover,
                    &p->sweep_modes, &p->study, &p->stress_body, &p->stress_against,
                    &p->qs_param, &p->qs_value, &p->sweep_name, &p->sweep_unit, &p->mass_what,
                    &p->frf_input, &p->frf_band, &p->stab_sweep, &p->link_urdf,
                    &p->link_name};
    _Static_assert(sizeof one / sizeof one[0] == RUN_NSTRINGS, "RUN_NSTRINGS");
    for (size_t i = 0; i < sizeof one / sizeof one[0]; i++) f[n++] = one[i];
    return n;
}

static void list_free(run_list *l)
{
    for (size_t i = 0; i < l->n; i++) free(l->v[i]);
    free(l->v);
    memset(l, 0, sizeof *l);
}

fx_code run_plan_read(const char *path, const run_var *vars, size_t nvars, run_plan *p,
                      fx_ctx *ctx)
{
    memset(p, 0, sizeof *p);
    p->modes = -1;
    char **f[RUN_NSTRINGS];
    const size_t nf = strings(p, f);
    for (size_t i = 0; i < nf; i++)
        if (!(*f[i] = strdup(""))) {
            run_plan_free(p);
            return FX_FAIL(ctx, FX_ENOMEM, "%s", path);
        }
    /* the folder absolute: the stages run in the results folder */
    char *tmp = strdup(path);
    char *dir = tmp ? realpath(dirname(tmp), NULL) : NULL;
    if (tmp && !dir) dir = strdup(dirname(strcpy(tmp, path)));
    free(tmp);
    if (!dir || !(tmp = strdup(path))) {
        free(dir);
        run_plan_free(p);
        return FX_FAIL(ctx, FX_ENOMEM, "%s", path);
    }
    take(&p->path, tmp);
    take(&p->dir, dir);
    rd r = {p->path, p, ctx};
    struct fy_document *doc = NULL;
    fx_code rc = fx_yaml_load(path, "pipeline file", &doc, ctx);
    if (rc) goto done;
    struct fy_node *root = fy_document_root(doc);
    static const char *const keys[] = {"title", "parameters", "model", "assemble", "modes", "reduce",
                                       "compare", "frf", "simulate", "stability", "stress",
                                       "sweep", "checks", NULL};
    if (!root) {
        rc = FX_FAIL_IN(ctx, FX_EPARSE, path, 1, "the pipeline file is empty");
        goto done;
    }
    if ((rc = check_keys(&r, root, "pipeline", keys)) ||
        (rc = read_parameters(&r, root, vars, nvars)) ||
        (rc = str(&r, root, "title", &p->title)) ||
        (rc = read_model(&r, root)) || (rc = read_stages(&r, root)) ||
        (rc = read_sweep_checks(&r, root)))
        goto done;
done:
    if (doc) fy_document_destroy(doc);
    if (rc) run_plan_free(p);
    return rc;
}

void run_plan_free(run_plan *p)
{
    run_list *ls[] = {&p->gmsh_set, &p->sections, &p->assemble_args, &p->eig_args, &p->interface,
                      &p->joints, &p->reduce_args, &p->fix, &p->compare_args,
                      &p->simulate_args, &p->sweep_values, &p->sweep_plot, &p->frf_output,
                      &p->frf_args, &p->stab_args, &p->link_args};
    for (size_t i = 0; i < sizeof ls / sizeof ls[0]; i++) list_free(ls[i]);
    char **f[RUN_NSTRINGS];
    const size_t nf = strings(p, f);
    for (size_t i = 0; i < nf; i++) {
        free(*f[i]);
        *f[i] = NULL;
    }
    for (size_t g = 0; g < p->ngauge; g++) free(p->gauge_name[g]);
    free(p->gauge_name);
    free(p->gauge_at);
    free(p->gauge_xi);
    for (size_t k = 0; k < p->nref; k++) free(p->ref[k].what);
    free(p->ref);
    for (size_t k = 0; k < p->ncref; k++) {
        free(p->cref[k].name);
        free(p->cref[k].what);
    }
    free(p->cref);
    p->gauge_name = NULL;
    p->gauge_at = p->gauge_xi = NULL;
    p->ref = NULL;
    p->cref = NULL;
    p->ngauge = p->nref = p->ncref = 0;
    for (size_t i = 0; i < p->nvar; i++) {
        free(p->var[i].name);
        free(p->var[i].value);
    }
    free(p->var);
    p->var = NULL;
    p->nvar = 0;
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
    char **vn = calloc((size_t)nn + 1, sizeof *vn);
    double *vv = calloc((size_t)nn + 1, sizeof *vv);
    fx_code rc = vn && vv ? FX_OK : FX_FAIL(ctx, FX_ENOMEM, "${= %s}", expr);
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
    free(vn);
    free(vv);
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
        char *name = strndup(d + 2, (size_t)(end - d - 2));
        if (!name) goto nomem;
        int ok = 1;
        if (name[0] == '=') {
            double v = 0;
            char out[64];
            ok = !eval(name + 1, var, nvar, where, line, &v, ctx);
            snprintf(out, sizeof out, "%.15g", v);
            if (ok && !put(&b, out, strlen(out))) ok = -1;
        } else {
            size_t k = 0;
            while (k < nvar && strcmp(var[k].name, name)) k++;
            if (k == nvar) {
                FX_FAIL_IN(ctx, FX_EPARSE, where, line, "${%s}: no such parameter", name);
                ok = 0;
            } else if (!put(&b, var[k].value, strlen(var[k].value))) {
                ok = -1;
            }
        }
        free(name);
        if (ok < 0) goto nomem;
        if (!ok) goto fail;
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

/* ---- checks ------------------------------------------------------------- */
size_t run_checks_not_run(const run_plan *p, const char **why)
{
    size_t n = 0;
    if (p->mass_ref > 0 && !p->assemble)
        why[n++] = "checks.mass: not run: the pipeline has no assemble stage (the check is "
                   "of the assembled model's mass)";
    if (p->nref && !p->eig && !p->compare)
        why[n++] = "checks.frequencies: not run: the pipeline has neither a modes nor a "
                   "compare stage";
    if (p->ncref && !p->simulate)
        why[n++] = "checks.channels: not run: the pipeline has no simulate stage";
    return n;
}

/* ---- files -------------------------------------------------------------- */
char *run_read_file(const char *path)
{
    FILE *fp = fopen(path, "rb");
    if (!fp) return NULL;
    char *text = NULL;
    size_t n = 0;
    FILE *mem = open_memstream(&text, &n);
    char buf[8192];
    size_t got;
    while (mem && (got = fread(buf, 1, sizeof buf, fp)) > 0) fwrite(buf, 1, got, mem);
    const int bad = ferror(fp);
    fclose(fp);
    if (!mem || fclose(mem) || bad) {
        free(text);
        return NULL;
    }
    return text;
}
