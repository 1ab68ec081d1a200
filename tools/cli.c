/* Shared plumbing of the flexcms sub-commands. */
#include "cli.h"
#include "flexcms/dyn.h"

#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "flexcms/io.h"

int cli_common_option(int c, cli_common *co, int *help_shown, const char *help)
{
    switch (c) {
    case 'J': co->json = 1; return 1;
    case 'q': co->quiet = 1; return 1;
    case 'v': co->verbose++; return 1;
    case 'h':
        fputs(help, stdout);
        *help_shown = 1;
        return 1;
    default: return 0;
    }
}

void cli_common_apply(const cli_common *co, fx_ctx *ctx)
{
    fx_ctx_set_quiet(ctx, co->quiet);
    /* --quiet: errors only (no progress, no warnings); -v adds levels back */
    fx_log_level lv = (co->quiet ? FX_LOG_ERROR : FX_LOG_WARN) + co->verbose;
    fx_ctx_set_verbosity(ctx, lv > FX_LOG_DEBUG ? FX_LOG_DEBUG : lv);
}

int cli_usage_error(const char *cmd, const char *fmt, ...)
{
    va_list ap;
    fprintf(stderr, "flexcms %s: ", cmd);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fprintf(stderr, "\nTry 'flexcms %s --help'.\n", cmd);
    return CLI_USAGE;
}

int cli_bad_option(const char *cmd)
{
    fprintf(stderr, "Try 'flexcms %s --help'.\n", cmd);
    return CLI_USAGE;
}

int cli_fail(const char *cmd, const fx_ctx *ctx)
{
    fprintf(stderr, "flexcms %s: ", cmd);
    fx_status_print(stderr, fx_ctx_status(ctx));   /* whole, of any length */
    fputc('\n', stderr);
    return CLI_FAILED;
}

int cli_parse_count(const char *cmd, const char *opt, const char *arg, long *out)
{
    if (!fx_parse_long(arg, out) || *out <= 0)
        return cli_usage_error(cmd, "%s: expected a positive integer, got '%s'",
                               opt, arg);
    return CLI_OK;
}

int cli_parse_real(const char *cmd, const char *opt, const char *arg, double *out)
{
    if (!fx_parse_double(arg, out) || *out < 0)
        return cli_usage_error(cmd, "%s: expected a non-negative number, got '%s'",
                               opt, arg);
    return CLI_OK;
}

int cli_parse_range(const char *arg, double *lo, double *hi)
{
    const char *c = strchr(arg, ':');
    char *a = c ? strndup(arg, (size_t)(c - arg)) : NULL;
    const int ok = a && fx_parse_double(a, lo) && fx_parse_double(c + 1, hi) && *lo >= 0 &&
                   *hi > *lo && isfinite(*hi);
    free(a);
    return ok;
}

/* "GROUP:KIND:E=..,nu=..,..." into a section assignment. */
int cli_parse_section(const char *cmd, const char *arg, fe_group_assign *a, char *group,
                      size_t gsize)
{
    static const struct { const char *name; fe_section_kind kind; } kinds[] = {
        {"solid", FE_SEC_SOLID}, {"shell", FE_SEC_SHELL},
        {"plane-stress", FE_SEC_PLANE_STRESS}, {"plane-strain", FE_SEC_PLANE_STRAIN},
        {"truss", FE_SEC_TRUSS}, {"beam", FE_SEC_BEAM}};
    const char *c1 = strchr(arg, ':'), *c2 = c1 ? strchr(c1 + 1, ':') : NULL;
    if (!c1 || !c2 || c1 == arg || (size_t)(c1 - arg) >= gsize)
        return cli_usage_error(cmd, "--section '%s': expected GROUP:KIND:KEY=VALUE,...",
                               arg);
    memset(a, 0, sizeof *a);
    snprintf(group, gsize, "%.*s", (int)(c1 - arg), arg);
    a->elset = group;
    a->material.name = a->section.name = group;
    size_t k = 0;
    while (k < 6 && (strncmp(kinds[k].name, c1 + 1, (size_t)(c2 - c1 - 1)) ||
                     kinds[k].name[c2 - c1 - 1]))
        k++;
    if (k == 6)
        return cli_usage_error(cmd, "--section '%s': KIND must be solid, shell, "
                               "plane-stress, plane-strain, truss or beam", arg);
    a->section.kind = kinds[k].kind;
    a->section.thickness = 1.0;
    a->section.ky = a->section.kz = 5.0 / 6.0;
    a->section.orient[2] = -1.0;
    char *buf = strdup(c2 + 1);    /* split in place */
    if (!buf) return cli_usage_error(cmd, "out of memory");
    int have_E = 0, have_nu = 0, usage = CLI_OK;
    for (char *save = NULL, *kv = strtok_r(buf, ",", &save); kv && !usage;
         kv = strtok_r(NULL, ",", &save)) {
        char *eq = strchr(kv, '=');
        double v;
        if (!eq || !fx_parse_double(eq + 1, &v)) {
            usage = cli_usage_error(cmd, "--section: '%s' is not KEY=NUMBER", kv);
            break;
        }
        *eq = '\0';
        fe_material *m = &a->material;
        fe_section *s = &a->section;
        double *dst = !strcmp(kv, "E") ? (have_E = 1, &m->E) : !strcmp(kv, "nu") ? (have_nu = 1, &m->nu)
                    : !strcmp(kv, "rho") ? &m->rho : !strcmp(kv, "t") ? &s->thickness
                    : !strcmp(kv, "A") ? &s->area : !strcmp(kv, "Iy") ? &s->Iy
                    : !strcmp(kv, "Iz") ? &s->Iz : !strcmp(kv, "J") ? &s->J
                    : !strcmp(kv, "ky") ? &s->ky : !strcmp(kv, "kz") ? &s->kz
                    : !strcmp(kv, "n1x") ? &s->orient[0] : !strcmp(kv, "n1y") ? &s->orient[1]
                    : !strcmp(kv, "n1z") ? &s->orient[2] : NULL;
        if (!dst) usage = cli_usage_error(cmd, "--section: unknown key '%s'", kv);
        else *dst = v;
    }
    free(buf);
    if (!usage && (!have_E || !have_nu))
        usage = cli_usage_error(cmd, "--section '%s': E= and nu= are required", arg);
    return usage;
}

/* ---- JSON ----------------------------------------------------------- */
static void json_sep(cli_json *j, const char *key)
{
    if (j->need_comma[j->depth]) fputc(',', j->fp);
    j->need_comma[j->depth] = 1;
    if (key) {
        cli_json_string(j->fp, key);
        fputc(':', j->fp);
    }
}

static void json_push(cli_json *j, char open)
{
    fputc(open, j->fp);
    if (j->depth < 31) j->depth++;
    j->need_comma[j->depth] = 0;
}

void cli_json_begin(cli_json *j, FILE *fp)
{
    memset(j, 0, sizeof *j);
    j->fp = fp;
    json_push(j, '{');
}

void cli_json_end(cli_json *j)
{
    while (j->depth > 0) {
        fputc('}', j->fp);
        j->depth--;
    }
    fputc('\n', j->fp);
}

void cli_json_object(cli_json *j, const char *key)
{
    json_sep(j, key);
    json_push(j, '{');
}

void cli_json_object_end(cli_json *j)
{
    fputc('}', j->fp);
    j->depth--;
}

void cli_json_array(cli_json *j, const char *key)
{
    json_sep(j, key);
    json_push(j, '[');
}

void cli_json_array_end(cli_json *j)
{
    fputc(']', j->fp);
    j->depth--;
}

static void json_value(FILE *fp, double v)
{
    if (isfinite(v)) fprintf(fp, "%.17g", v);
    else fputs("null", fp);
}

void cli_json_num(cli_json *j, const char *key, double v)
{
    json_sep(j, key);
    json_value(j->fp, v);
}

void cli_json_int(cli_json *j, const char *key, long long v)
{
    json_sep(j, key);
    fprintf(j->fp, "%lld", v);
}

void cli_json_bool(cli_json *j, const char *key, int v)
{
    json_sep(j, key);
    fputs(v ? "true" : "false", j->fp);
}

void cli_json_string(FILE *fp, const char *s)
{
    fputc('"', fp);
    for (; *s; s++) {
        unsigned char c = (unsigned char)*s;
        if (c == '"' || c == '\\') fprintf(fp, "\\%c", c);
        else if (c == '\n') fputs("\\n", fp);
        else if (c == '\t') fputs("\\t", fp);
        else if (c < 0x20) fprintf(fp, "\\u%04x", c);
        else fputc(c, fp);
    }
    fputc('"', fp);
}

void cli_json_str(cli_json *j, const char *key, const char *s)
{
    json_sep(j, key);
    cli_json_string(j->fp, s);
}

void cli_json_nums(cli_json *j, const char *key, const double *v, size_t n)
{
    cli_json_array(j, key);
    for (size_t k = 0; k < n; k++) {
        if (k) fputc(',', j->fp);
        json_value(j->fp, v[k]);
    }
    cli_json_array_end(j);
}

void cli_json_timings(cli_json *j, const fx_ctx *ctx)
{
    cli_json_object(j, "timings_s");
    for (size_t i = 0; i < fx_timing_count(ctx); i++)
        cli_json_num(j, fx_timing_name(ctx, i), fx_timing_seconds(ctx, i));
    cli_json_object_end(j);
}

double cli_timing(const fx_ctx *ctx, const char *phase)
{
    for (size_t i = 0; i < fx_timing_count(ctx); i++)
        if (!strcmp(fx_timing_name(ctx, i), phase)) return fx_timing_seconds(ctx, i);
    return 0;
}

void cli_print_timings(const cli_common *co, const fx_ctx *ctx)
{
    if (co->verbose < 1) return;
    fprintf(stderr, "time per phase:\n");
    for (size_t i = 0; i < fx_timing_count(ctx); i++)
        fprintf(stderr, "  %-22s %10.3f s\n", fx_timing_name(ctx, i),
                fx_timing_seconds(ctx, i));
    fprintf(stderr, "peak memory %.1f MiB\n", (double)fx_peak_rss() / 1048576.0);
}

void cli_json_summary(cli_json *j, const dyn_summary *s)
{
    cli_json_object(j, NULL);
    cli_json_str(j, "name", s->name);
    cli_json_str(j, "unit", s->unit);
    cli_json_num(j, "peak", s->peak);
    cli_json_num(j, "rms", s->rms);
    cli_json_num(j, "mean", s->mean);
    cli_json_num(j, "min", s->min);
    cli_json_num(j, "max", s->max);
    cli_json_object_end(j);
}
