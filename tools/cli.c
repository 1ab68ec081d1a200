/* Shared plumbing of the flexcms sub-commands. */
#include "cli.h"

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
    fx_log_level lv = FX_LOG_WARN + co->verbose;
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
    char buf[1200];
    fprintf(stderr, "flexcms %s: %s\n", cmd,
            fx_status_format(fx_ctx_status(ctx), buf, sizeof buf));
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

/* ---- JSON ----------------------------------------------------------- */
static void json_sep(cli_json *j, const char *key)
{
    if (j->need_comma[j->depth]) fputc(',', j->fp);
    j->need_comma[j->depth] = 1;
    if (key) {
        fputc('"', j->fp);
        for (const char *s = key; *s; s++) fputc(*s, j->fp);
        fputs("\":", j->fp);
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

void cli_json_str(cli_json *j, const char *key, const char *s)
{
    json_sep(j, key);
    fputc('"', j->fp);
    for (; *s; s++) {
        unsigned char c = (unsigned char)*s;
        if (c == '"' || c == '\\') fprintf(j->fp, "\\%c", c);
        else if (c == '\n') fputs("\\n", j->fp);
        else if (c == '\t') fputs("\\t", j->fp);
        else if (c < 0x20) fprintf(j->fp, "\\u%04x", c);
        else fputc(c, j->fp);
    }
    fputc('"', j->fp);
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

void cli_print_timings(FILE *fp, const fx_ctx *ctx)
{
    if (fx_timing_count(ctx) == 0) return;
    fprintf(fp, "time per phase:\n");
    for (size_t i = 0; i < fx_timing_count(ctx); i++)
        fprintf(fp, "  %-22s %10.3f s\n", fx_timing_name(ctx, i),
                fx_timing_seconds(ctx, i));
}
