/* Atomic output files and the text line reader. */
#include "fx_impl.h"

#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "flexcms/io.h"

/* ---- atomic output -------------------------------------------------- */
struct fx_ofile {
    FILE *fp;
    char *path;
    char *tmp;
};

fx_code fx_tmpname_for(const char *path, char *buf, size_t size, fx_ctx *ctx)
{
    /* Same folder as the target, so rename() never crosses file systems;
     * the writer's pid in the name lets a later run remove the ones a
     * killed writer left. */
    int n = snprintf(buf, size, "%s.tmp.%ld.XXXXXX", path, (long)getpid());
    if (n < 0 || (size_t)n >= size)
        return FX_FAIL_IN(ctx, FX_EINVAL, path, 0, "output path is too long");
    int fd = mkstemp(buf);
    if (fd < 0)
        return FX_FAIL_IN(ctx, FX_EIO, path, 0, "cannot create a file in its "
                          "folder: %s", strerror(errno));
    /* mkstemp makes the file 0600; results should get the usual mode. */
    mode_t mask = umask(0);
    umask(mask);
    fchmod(fd, 0666 & ~mask);
    close(fd);
    return FX_OK;
}

fx_code fx_check_writable(const char *path, fx_ctx *ctx)
{
    const size_t len = strlen(path) + 40;
    char *tmp = malloc(len);
    if (!tmp) return FX_FAIL(ctx, FX_ENOMEM, "output file name");
    fx_code rc = fx_tmpname_for(path, tmp, len, ctx);
    if (!rc) unlink(tmp);
    free(tmp);
    return rc;
}

fx_code fx_rename_into_place(const char *tmp, const char *path, fx_ctx *ctx)
{
    if (rename(tmp, path) != 0) {
        int e = errno;
        unlink(tmp);
        return FX_FAIL_IN(ctx, FX_EIO, path, 0, "cannot rename the finished "
                          "file into place: %s", strerror(e));
    }
    return FX_OK;
}

fx_code fx_ofile_open(fx_ofile **out, const char *path, fx_ctx *ctx)
{
    fx_ofile *f = fx_calloc(ctx, 1, sizeof *f);
    if (!f) return fx_ctx_code(ctx);
    size_t len = strlen(path) + 40;
    f->path = strdup(path);
    f->tmp = malloc(len);
    if (!f->path || !f->tmp) {
        fx_ofile_abort(&f);
        return FX_FAIL(ctx, FX_ENOMEM, "output file name");
    }
    fx_code rc = fx_tmpname_for(path, f->tmp, len, ctx);
    if (rc) {
        free(f->tmp);
        f->tmp = NULL;
        fx_ofile_abort(&f);
        return rc;
    }
    f->fp = fopen(f->tmp, "w");
    if (!f->fp) {
        rc = FX_FAIL_IN(ctx, FX_EIO, path, 0, "cannot open for writing: %s",
                        strerror(errno));
        fx_ofile_abort(&f);
        return rc;
    }
    *out = f;
    return FX_OK;
}

FILE *fx_ofile_stream(fx_ofile *f) { return f->fp; }
const char *fx_ofile_tmpname(const fx_ofile *f) { return f->tmp; }

fx_code fx_ofile_commit(fx_ofile **pf, fx_ctx *ctx)
{
    fx_ofile *f = *pf;
    int bad = ferror(f->fp);
    if (fclose(f->fp) != 0) bad = 1;
    f->fp = NULL;
    fx_code rc = FX_OK;
    if (bad)
        rc = FX_FAIL_IN(ctx, FX_EIO, f->path, 0, "write failed (disk full?)");
    else
        rc = fx_rename_into_place(f->tmp, f->path, ctx);
    if (rc == FX_OK) {
        free(f->tmp);
        f->tmp = NULL;
    }
    fx_ofile_abort(pf);
    return rc;
}

void fx_ofile_abort(fx_ofile **pf)
{
    if (!pf || !*pf) return;
    fx_ofile *f = *pf;
    if (f->fp) fclose(f->fp);
    if (f->tmp) unlink(f->tmp);
    free(f->tmp);
    free(f->path);
    free(f);
    *pf = NULL;
}

/* ---- hashes and manifests -------------------------------------------- */
uint64_t fx_fnv(uint64_t h, const void *data, size_t n)
{
    const unsigned char *p = data;
    for (size_t i = 0; i < n; i++) {
        h ^= p[i];
        h *= 0x100000001b3ULL;
    }
    return h;
}

/* FNV-1a of a file's contents into *h; 0 (h unchanged) if it cannot be read. */
static int fnv_file(uint64_t *h, const char *path)
{
    FILE *fp = fopen(path, "rb");
    if (!fp) return 0;
    unsigned char buf[65536];
    size_t n;
    uint64_t x = *h;
    while ((n = fread(buf, 1, sizeof buf, fp)) > 0) x = fx_fnv(x, buf, n);
    const int ok = !ferror(fp);
    fclose(fp);
    if (ok) *h = x;
    return ok;
}

fx_code fx_manifest_write(const char *dir, const char *const *names, size_t n, fx_ctx *ctx)
{
    char *path = fx_aprintf(ctx, "%s/manifest.txt", dir);
    fx_ofile *of = NULL;
    fx_code rc = path ? fx_ofile_open(&of, path, ctx) : fx_ctx_code(ctx);
    for (size_t i = 0; !rc && i < n; i++) {
        char *f = fx_aprintf(ctx, "%s/%s", dir, names[i]);
        uint64_t h = FX_FNV_INIT;
        if (!f) rc = fx_ctx_code(ctx);
        else if (!fnv_file(&h, f)) rc = FX_FAIL_IN(ctx, FX_EIO, f, 0, "cannot read back");
        else fprintf(fx_ofile_stream(of), "%016llx %s\n", (unsigned long long)h, names[i]);
        free(f);
    }
    if (!rc) rc = fx_ofile_commit(&of, ctx);
    fx_ofile_abort(&of);
    free(path);
    return rc;
}

fx_code fx_manifest_check(const char *dir, fx_ctx *ctx)
{
    char *path = fx_aprintf(ctx, "%s/manifest.txt", dir);
    if (!path) return fx_ctx_code(ctx);
    FILE *fp = fopen(path, "r");
    fx_code rc = FX_OK;
    char line[4200];
    unsigned long long want;
    char name[4096];
    long ln = 0;
    while (fp && !rc && fgets(line, sizeof line, fp)) {
        ln++;
        if (sscanf(line, "%16llx %4095[^\n]", &want, name) != 2) {
            rc = FX_FAIL_IN(ctx, FX_EPARSE, path, ln, "expected 'HASH FILE'");
            break;
        }
        char *f = fx_aprintf(ctx, "%s/%s", dir, name);
        uint64_t h = FX_FNV_INIT;
        if (!f) rc = fx_ctx_code(ctx);
        else if (!fnv_file(&h, f) || h != want)
            rc = FX_FAIL_IN(ctx, FX_EIO, f, 0, "does not match %s: the folder's files are "
                            "not one set (a writer killed part way?); write it again", path);
        free(f);
    }
    if (fp) fclose(fp);
    free(path);
    return rc;
}

/* ---- line reader ---------------------------------------------------- */
struct fx_reader {
    FILE *fp;
    char *path;
    char *buf;
    size_t cap;
    long lineno;
};

fx_code fx_reader_open(fx_reader **out, const char *path, fx_ctx *ctx)
{
    FILE *fp = fopen(path, "rb");
    if (!fp)
        return FX_FAIL_IN(ctx, FX_EIO, path, 0, "cannot open: %s", strerror(errno));
    fx_reader *r = fx_calloc(ctx, 1, sizeof *r);
    if (!r || !(r->path = strdup(path))) {
        fclose(fp);
        free(r);
        return FX_FAIL(ctx, FX_ENOMEM, "reader for %s", path);
    }
    r->fp = fp;
    *out = r;
    return FX_OK;
}

int fx_reader_next(fx_reader *r, char **line, fx_ctx *ctx)
{
    ssize_t n = getline(&r->buf, &r->cap, r->fp);
    if (n < 0) {
        if (ferror(r->fp))
            return FX_FAIL_IN(ctx, FX_EIO, r->path, r->lineno + 1, "read error");
        return 0;
    }
    r->lineno++;
    if ((size_t)n != strlen(r->buf))
        return FX_FAIL_IN(ctx, FX_EPARSE, r->path, r->lineno,
                          "NUL byte in a text file (binary data?)");
    while (n > 0 && (r->buf[n - 1] == '\n' || r->buf[n - 1] == '\r'))
        r->buf[--n] = '\0';
    *line = r->buf;
    return 1;
}

long fx_reader_lineno(const fx_reader *r) { return r->lineno; }
const char *fx_reader_path(const fx_reader *r) { return r->path; }

void fx_reader_close(fx_reader **pr)
{
    if (!pr || !*pr) return;
    fx_reader *r = *pr;
    if (r->fp) fclose(r->fp);
    free(r->buf);
    free(r->path);
    free(r);
    *pr = NULL;
}

int fx_parse_double(const char *s, double *out)
{
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (end == s) return 0;
    while (*end == ' ' || *end == '\t') end++;
    if (*end != '\0' || !isfinite(v)) return 0;
    if (errno == ERANGE && fabs(v) > 1.0) return 0;   /* overflow; underflow is fine */
    *out = v;
    return 1;
}

int fx_parse_long(const char *s, long *out)
{
    char *end;
    errno = 0;
    long v = strtol(s, &end, 10);
    if (end == s || errno == ERANGE) return 0;
    while (*end == ' ' || *end == '\t') end++;
    if (*end != '\0') return 0;
    *out = v;
    return 1;
}

/* ---- CSV fields ------------------------------------------------------------ */
void fx_csv_field(FILE *fp, int sep, const char *text, const char *suffix)
{
    if (sep) fputc(',', fp);
    if (!strpbrk(text, ",\"\r\n") && !strpbrk(suffix, ",\"\r\n")) {
        fputs(text, fp);
        fputs(suffix, fp);
        return;
    }
    fputc('"', fp);
    for (int k = 0; k < 2; k++)
        for (const char *c = k ? suffix : text; *c; c++) {
            if (*c == '"') fputc('"', fp);
            fputc(*c, fp);
        }
    fputc('"', fp);
}

char *fx_csv_next(char **s)
{
    char *f = *s;
    if (!f) return NULL;
    if (*f != '"') {
        char *comma = strchr(f, ',');
        if (comma) *comma = 0;
        *s = comma ? comma + 1 : NULL;
        return f;
    }
    char *out = f, *in = f + 1;   /* unquote in place */
    for (; *in; in++) {
        if (*in == '"' && in[1] == '"') in++;
        else if (*in == '"') break;
        *out++ = *in;
    }
    if (*in == '"') in++;
    char *comma = strchr(in, ',');   /* anything between the quote and the comma is dropped */
    *out = 0;
    *s = comma ? comma + 1 : NULL;
    return f;
}

void fx_remove_stale_tmp(const char *folder)
{
    DIR *d = opendir(folder);
    if (!d) return;
    struct dirent *e;
    while ((e = readdir(d))) {
        const char *t = strstr(e->d_name, ".tmp.");
        char *end;
        if (!t) continue;
        const long pid = strtol(t + 5, &end, 10);
        if (end == t + 5 || *end != '.' || strlen(end + 1) != 6 || pid <= 0) continue;
        if (pid == (long)getpid() || !kill((pid_t)pid, 0) || errno != ESRCH) continue;
        char *path = fx_aprintf(NULL, "%s/%s", folder, e->d_name);
        if (path) unlink(path);
        free(path);
    }
    closedir(d);
}
