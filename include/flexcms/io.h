/* File helpers: atomic output, a line reader for text parsers, and Matrix
 * Market read/write. */
#ifndef FLEXCMS_IO_H
#define FLEXCMS_IO_H

#include <stdint.h>
#include <stdio.h>

#include "flexcms/sparse.h"

/* ---- atomic output ---------------------------------------------------
 * The file is written to a temporary name in the target's folder and
 * renamed over the target by fx_ofile_commit, so a failure never leaves a
 * half-written result.  fx_ofile_abort (or destroy without commit) removes
 * the temporary. */
typedef struct fx_ofile fx_ofile;

FX_NODISCARD fx_code fx_ofile_open(fx_ofile **out, const char *path, fx_ctx *ctx);
FILE *fx_ofile_stream(fx_ofile *f);
const char *fx_ofile_tmpname(const fx_ofile *f);  /* for libraries that open by name */
FX_NODISCARD fx_code fx_ofile_commit(fx_ofile **f, fx_ctx *ctx);
void fx_ofile_abort(fx_ofile **f);

/* Temporary names are PATH.tmp.PID.XXXXXX (PID the writer's). */
/* A temporary path next to `path` for writers that must open the file
 * themselves (HDF5); fx_rename_into_place then moves it over `path`. */
FX_NODISCARD fx_code fx_tmpname_for(const char *path, char *buf, size_t size,
                                    fx_ctx *ctx);
/* Fails (naming path) unless a temporary next to path can be created: a
 * command checks its outputs before a long computation. */
FX_NODISCARD fx_code fx_check_writable(const char *path, fx_ctx *ctx);
FX_NODISCARD fx_code fx_rename_into_place(const char *tmp, const char *path,
                                          fx_ctx *ctx);
/* Removes the temporaries (NAME.tmp.PID.XXXXXX) in folder whose writer is
 * gone: what a killed flexcms left; a running writer's are kept. */
void fx_remove_stale_tmp(const char *folder);

/* ---- CSV fields (RFC 4180) ----------------------------------------------
 * fx_csv_field writes a comma first when sep, then text followed by suffix
 * as one field: quoted, its quotes doubled, when it holds a comma, a quote
 * or a line break (a study's channel or gauge name may).  fx_csv_next
 * reads the field at *s in place (unquoted), moves *s past its comma (NULL
 * after the last field) and returns it; NULL when *s is NULL. */
void fx_csv_field(FILE *fp, int sep, const char *text, const char *suffix);
char *fx_csv_next(char **s);

/* ---- hashes and manifests -----------------------------------------------
 * FNV-1a 64-bit (Fowler, Noll, Vo) over bytes, chained through h.  A set of
 * files written one by one (each atomically) is one set when DIR/manifest.txt,
 * written last, holds each file's hash: fx_manifest_check refuses a folder
 * whose files do not match it (a folder without one passes). */
#define FX_FNV_INIT 0xcbf29ce484222325ULL
uint64_t fx_fnv(uint64_t h, const void *data, size_t n);
FX_NODISCARD fx_code fx_manifest_write(const char *dir, const char *const *names, size_t n,
                                       fx_ctx *ctx);
FX_NODISCARD fx_code fx_manifest_check(const char *dir, fx_ctx *ctx);

/* ---- line reader -------------------------------------------------------
 * Reads text lines of any length, counts them (1-based), strips the line
 * end (LF or CRLF).  Embedded NUL bytes are reported as an error. */
typedef struct fx_reader fx_reader;

FX_NODISCARD fx_code fx_reader_open(fx_reader **out, const char *path, fx_ctx *ctx);
/* Returns 1 with *line set, 0 at end of file, < 0 (an fx_code) on error. */
int fx_reader_next(fx_reader *r, char **line, fx_ctx *ctx);
long fx_reader_lineno(const fx_reader *r);
const char *fx_reader_path(const fx_reader *r);
void fx_reader_close(fx_reader **r);

/* Strict number parsing: the whole token must be a finite number. */
int fx_parse_double(const char *s, double *out);
int fx_parse_long(const char *s, long *out);

/* ---- Matrix Market ----------------------------------------------------- */
typedef enum { FX_MM_REAL, FX_MM_INTEGER, FX_MM_PATTERN } fx_mm_field;
typedef enum { FX_MM_GENERAL, FX_MM_SYMMETRIC } fx_mm_symmetry;

typedef struct fx_mm_info {
    int is_array;               /* 'array' (dense) instead of 'coordinate' */
    fx_mm_field field;
    fx_mm_symmetry symmetry;
    long long nrow, ncol, nnz;  /* nnz: entries in the file */
} fx_mm_info;

/* Reads a coordinate or array file into a compressed-column matrix.  A
 * symmetric file gives an upper-stored symmetric matrix (stype 1), a
 * general one an unsymmetric matrix; pattern entries read as 1.  info may
 * be NULL.  Errors name the file and line. */
FX_NODISCARD fx_code fx_mm_read_sparse(const char *path, cholmod_sparse **out,
                                       fx_mm_info *info, fx_ctx *ctx);
/* Reads a dense 'array' (or coordinate) file into column-major storage. */
FX_NODISCARD fx_code fx_mm_read_dense(const char *path, double **out, size_t *nrow,
                                      size_t *ncol, fx_ctx *ctx);

/* Writes A as coordinate real; a symmetric A (stype != 0) as 'symmetric'
 * with its lower triangle, per the format.  Values use %.17g, so doubles
 * round-trip exactly.  `comment` (may be NULL) goes into % lines. */
FX_NODISCARD fx_code fx_mm_write_sparse(const char *path, const cholmod_sparse *A,
                                        const char *comment, fx_ctx *ctx);
/* Writes a column-major nrow x ncol block as 'array real general'. */
FX_NODISCARD fx_code fx_mm_write_dense(const char *path, const double *X, size_t nrow,
                                       size_t ncol, size_t ld, const char *comment,
                                       fx_ctx *ctx);

#endif
