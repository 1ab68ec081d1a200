/* flexcms run: the pipeline file (docs/run.md), its stages and its report.
 * Internal to tools/ (cmd_run.c, cmd_run_stress.c and the run_*.c files). */
#ifndef FLEXCMS_RUN_H
#define FLEXCMS_RUN_H

#include <libfyaml.h>
#include <limits.h>
#include <stdint.h>
#include <stdio.h>

#include "flexcms/base.h"
#include "flexcms/plot.h"

/* Strings of any length; every char * of the plan below is malloc'ed and
 * never NULL after run_plan_read ("" when the file does not give it). */
typedef struct run_list {
    char **v;
    size_t n, cap;
} run_list;

typedef struct run_var {
    char *name;
    char *value;
} run_var;

typedef struct run_ref {         /* a reference frequency for the report */
    long mode;                   /* 1-based, counting the compare table  */
    double hz;
    char *what;
} run_ref;

typedef struct run_cref {        /* checks.channels: an RMS reference     */
    char *name;
    double rms;
    char *what;
} run_cref;

/* One case of a pipeline: every ${name} already substituted. */
typedef struct run_plan {
    char *path;                  /* the pipeline file                      */
    char *dir;                   /* its folder: relative paths start there */
    char *title;
    run_var *var;                /* parameters (with the sweep's value)    */
    size_t nvar;
    /* model */
    char *geometry;              /* a .geo for gmsh, or ""                 */
    int gmsh_dim;                /* gmsh -2 or -3                          */
    int allow_scripts;           /* allow_scripts: true (a .py geometry)   */
    run_list gmsh_set;           /* "name=value" for gmsh -setnumber       */
    char *mesh;                  /* an existing mesh or deck, or ""        */
    char *link_urdf, *link_name; /* link: a URDF robot's link made by flexcms
                                    link --deck-only (the model), or ""    */
    double link_size;            /* its --size, 0: the default             */
    run_list link_args;          /* more flexcms link options              */
    long dim;                    /* --dim for the flexcms stages, 0: none  */
    run_list sections;           /* --section GROUP:KIND:...               */
    /* stages (present = run) */
    int assemble, eig, reduce, compare, simulate;
    long eig_n;                  /* modes stage: -n N, or                  */
    double eig_fmax;             /* --fmax HZ                              */
    run_list eig_args;
    run_list assemble_args;
    run_list interface, joints, reduce_args;
    long modes;                  /* -n, -1: use fmax                       */
    double fmax;
    char *recover;
    run_list fix, compare_args;
    char *sweep_modes;           /* compare --sweep N1,N2,...              */
    long compare_k;
    int frf;                     /* frf: the body's frequency response     */
    char *frf_input, *frf_band;  /* --input NODE:DOF, --band F1:F2         */
    run_list frf_output, frf_args;
    char *study;                 /* simulate: the mechanism study file     */
    run_list simulate_args;
    int stability;               /* stability: Floquet against crank speed */
    char *stab_sweep;            /* --sweep rpm=A:B:N                      */
    run_list stab_args;
    /* stress: gauges of the reduced body recovered from the simulation */
    int stress;
    char *stress_body;           /* the study's body that is body.h5       */
    char *stress_against;        /* history.csv channel for the x axis     */
    int quasi_static;            /* also the quasi-static response         */
    char *qs_param;              /* by a slow run: this parameter ...      */
    char *qs_value;              /* ... set to this value                  */
    double qs_power;             /* loads scale as (value/slow)^power      */
    size_t ngauge;               /* any number: the arrays have ngauge  */
    char **gauge_name;
    double (*gauge_at)[3];       /* a point of the mesh                    */
    double (*gauge_xi)[3];       /* natural coordinates, or NAN            */
    /* the parameter sweep */
    char *sweep_name;
    char *sweep_unit;            /* its unit, or ""                          */
    run_list sweep_values;
    run_list sweep_plot;         /* channel names to plot against it       */
    /* checks for the report */
    double mass_ref, mass_rtol;
    char *mass_what;
    run_ref *ref;                /* checks.frequencies (nref)              */
    size_t nref;
    run_cref *cref;              /* checks.channels (ncref)                */
    size_t ncref;
} run_plan;

/* Reads a pipeline file.  vars (n of them) override its parameters (the
 * sweep's value).  Errors name the file, line and column. */
FX_NODISCARD fx_code run_plan_read(const char *path, const run_var *vars, size_t nvars,
                                   run_plan *out, fx_ctx *ctx);
void run_plan_free(run_plan *p);

/* Substitutes ${name} (a parameter) and ${= expression} (evaluated by
 * libmatheval over the parameters) in text.  Returns a malloc'ed string,
 * or NULL with the error in ctx (where: the file, line for messages). */
char *run_subst(const char *text, const run_var *var, size_t nvar, const char *where,
                long line, fx_ctx *ctx);

/* The checks: of p that no stage can feed, each as "checks.X: not run:
 * why" in why[] (room for 3); returns their count. */
size_t run_checks_not_run(const run_plan *p, const char **why);

/* The whole of a file as a string (malloc'ed), or NULL if it cannot be
 * read. */
char *run_read_file(const char *path);

/* ---- the stage table (run_stage.c) ---------------------------------- */
/* What the stage builders of one case need: the plan, the pipeline file
 * and the overrides it was read with (the in-process stages re-read it),
 * the case folder (absolute), the programs, the model the flexcms stages
 * read, and facts of the mesh that the in-process stages read once the
 * mesh exists (the gauges' elements, the largest node id). */
typedef struct run_case {
    const run_plan *p;
    const char *pipeline;         /* the pipeline file, absolute          */
    const run_var *set;           /* --set and the sweep's value           */
    size_t nset;
    const char *dir, *self, *gmsh;
    const char *const *pkg;       /* --package NAME=DIR for the link and  */
    size_t npkg;                  /* simulate stages                      */
    const char *label;            /* "[h=0.02] " in a sweep, or ""        */
    const char *model;
    int have_facts;               /* the facts below (run_case_free)      */
    long *gauge_elem;             /* per gauge of the plan                */
    double (*gauge_xyz)[3], (*gauge_xi)[3];
    long max_node;                /* joint centre nodes follow it         */
} run_case;

/* The model file the flexcms stages of a case in folder dir read: the mesh
 * stage's mesh.msh, the link stage's link.inp, or the plan's mesh
 * (malloc'ed; NULL with the error set). */
char *run_case_model(const run_plan *p, const char *dir, fx_ctx *ctx);

/* One stage: a command with its declared inputs and outputs (absolute
 * paths; every output inside the case folder).  An in-process stage's
 * command is `flexcms run --stage NAME [--set ...] PIPELINE`; any other
 * runs as `flexcms run --stage NAME -- COMMAND` (run_stage_main), which
 * keeps its --json output and log. */
typedef struct run_stage_def {
    const char *name;             /* NULL: the plan has no such stage     */
    run_list argv;                /* the command, NULL-terminated          */
    run_list in, out;             /* files it reads, files it writes      */
    int json;                     /* its --json output is .run/NAME.json  */
    int inproc;                   /* study, stress, report: in flexcms run */
    int restat;                   /* may leave its outputs untouched       */
} run_stage_def;

/* The number of stage kinds, in the order they run (the report last). */
size_t run_stage_kinds(void);
const char *run_stage_kind_name(size_t k);
/* The kind named name (its index, or -1): json, its --json output is
 * kept; tmp, final: the file its command writes and the output it is
 * renamed to (NULL: none). */
long run_stage_kind(const char *name, int *json, const char **tmp, const char **final);
/* The sweep report's stage in the folder of c (the sweep's root), after
 * every case's report. */
FX_NODISCARD fx_code run_stage_sweep(const run_case *c, const run_case *cases, size_t ncase,
                                     run_stage_def *s, fx_ctx *ctx);
/* Appends a copy of s to l (kept NULL-terminated). */
FX_NODISCARD fx_code run_list_add(run_list *l, const char *s, fx_ctx *ctx);
/* Builds stage k of case c into *s (s->name NULL if the plan has none). */
FX_NODISCARD fx_code run_stage_build(run_case *c, size_t k, run_stage_def *s, fx_ctx *ctx);
void run_stage_def_free(run_stage_def *s);
/* 1 if path is below dir (both absolute, no ".." component). */
int run_path_inside(const char *path, const char *dir);
/* The stage's command as a POSIX shell line.  full 0: what a person runs
 * in the case folder (paths in it relative, `flexcms` for this program);
 * RUN_SHELL_FULL: what an engine runs in the folder root: `cd CASE && `
 * (when the case is below root), this program as prog (NULL: by its path)
 * and run --stage around a command that is not in-process;
 * RUN_SHELL_BRACES: { and } doubled (a Snakemake shell: string).  NULL
 * when out of memory. */
enum { RUN_SHELL_FULL = 1, RUN_SHELL_BRACES = 2 };
char *run_stage_shell(const run_case *c, const run_stage_def *s, const char *root, int flags,
                      const char *prog);
/* The path relative to root when it is inside it, else as it is. */
const char *run_rel(const char *path, const char *root);

/* The mesh facts of c (once); run_case_free frees them. */
FX_NODISCARD fx_code run_case_facts(run_case *c, fx_ctx *ctx);
void run_case_free(run_case *c);
/* The substituted studies of the study stage, written only when their
 * text changes (an engine then leaves the simulations alone). */
FX_NODISCARD fx_code run_study_write(run_case *c, fx_ctx *ctx);

/* The build files (run_ninja.c, run_snake.c): every stage of every case
 * (cases[i], stages st[i][0..nst[i]-1]) and, with a sweep, the sweep
 * report (sweep: its in-process stage, or NULL), into root. */
typedef struct run_build {
    const char *root;             /* the results folder (absolute)        */
    run_case *cases;
    run_stage_def **st;
    size_t *nst, ncase;
    const run_case *top;          /* the sweep's root, for its report     */
    const run_stage_def *sweep;
} run_build;
/* Whether a stage of b writes path. */
int run_build_made(const run_build *b, const char *path);
FX_NODISCARD fx_code run_ninja_write(const run_build *b, fx_ctx *ctx);
FX_NODISCARD fx_code run_snake_write(const run_build *b, fx_ctx *ctx);

/* Runs ninja on build.ninja in dir (-j jobs), its output on stderr
 * (stdout is the report's), the stage lines as run prints them; it and
 * its stages die with this process.  Returns its exit status, or -1. */
int run_ninja_exec(const char *dir, long jobs, int quiet);

/* ---- the cases of a run (run_case.c) --------------------------------- */
/* One case: its plan, the overrides it was read with (the sweep's value
 * last), its folder (absolute), its stages. */
typedef struct run_one {
    run_plan p;
    int have_plan;
    run_var *set;
    char *dir, *label, *mesh;
    run_stage_def *st;
    size_t nst;
} run_one;

/* A run of a pipeline: one case, or one per value of its sweep. */
typedef struct run_cases {
    run_plan p;                   /* the pipeline as read with --set      */
    int have_plan, sweep;
    char *dir, *pipeline;         /* the results folder, the pipeline file: absolute */
    run_one *one;
    run_case *cs;                 /* ncase + 1: cs[ncase] the sweep's root */
    size_t ncase;
    run_stage_def sweep_def;      /* the sweep report's stage             */
    const char *const *pkg;       /* --package (npkg): every case's       */
    size_t npkg;
} run_cases;

/* Reads the pipeline file path (with the overrides set; one that sets the
 * swept parameter makes one case), makes the results folder outdir and
 * every case's folder ready and builds its stages: in a sweep, a case
 * whose stages cannot be made fails alone (its .run/error.txt).  Free r
 * with run_cases_free, also after a failure. */
FX_NODISCARD fx_code run_cases_make(run_cases *r, const char *path, const char *outdir,
                                    const run_var *set, size_t nset, const char *self,
                                    const char *gmsh, const char *const *pkg, size_t npkg,
                                    int quiet, fx_ctx *ctx);
/* build.ninja (and with snakemake the Snakefile) in the results folder. */
FX_NODISCARD fx_code run_cases_write(const run_cases *r, int snakemake, fx_ctx *ctx);
/* Runs ninja on the build file (force: every stage) and reads back what
 * the cases did: FX_OK when every case has its report.  A failure is in
 * ctx, or, when the one case failed, printed and ctx cleared. */
FX_NODISCARD fx_code run_cases_run(const run_cases *r, long jobs, int force, int quiet,
                                   const char *outdir, fx_ctx *ctx);
void run_cases_free(run_cases *r);

/* ---- one stage, the results (run_exec.c) ----------------------------- */
struct cli_common;
/* flexcms run --stage NAME in the current folder, the case's: cmd (after
 * --) the command of a spawned stage, else the pipeline file (read with
 * set) of an in-process one (study, stress, report, sweep-report).
 * Returns the exit status; a failure is recorded in .run/NAME.error and
 * printed as one line. */
int run_stage_main(const char *name, char **cmd, const char *pipeline, const run_var *set,
                   size_t nset, const char *self, const char *gmsh,
                   const struct cli_common *co);
/* Whether stage name of the case in dir ran in this run: 1 when its
 * .run/NAME.time is no older than the run's .run/started (or there is no
 * start), 0 when older, -1 when it has no time (it never finished). */
int run_stage_ran(const char *dir, const char *name);
/* A folder flexcms run makes inside the results folder: created if
 * missing, refused when it is anything but a folder. */
FX_NODISCARD fx_code run_mkdir_inside(const char *path, fx_ctx *ctx);
/* Writes text to path through a temporary and a rename. */
FX_NODISCARD fx_code run_write_text(const char *path, const char *text, fx_ctx *ctx);
/* A failure for the report: category, stage and one-line error in path
 * (best effort). */
void run_record_failure(const char *path, fx_code code, const char *stage, const char *msg);
/* The folder name of a sweep case: NAME=VALUE percent-encoded. */
char *run_case_folder(const char *name, const char *value);

/* A finished stage, for the report. */
typedef struct run_stage {
    const char *name;            /* the stage table's (static)             */
    int ran;                     /* 1 ran, 0 skipped (up to date)         */
    double wall_s;
    struct fy_document *json;    /* its --json output, or NULL             */
    char *command;               /* for the report (malloc'ed)             */
} run_stage;

/* Writes report.md, results.json and the CSV tables and SVG plots of one
 * case into dir. */
FX_NODISCARD fx_code run_report(const run_plan *p, const char *dir, const run_stage *st,
                                size_t nst, fx_ctx *ctx);
/* A case of a sweep as the sweep report shows it. */
typedef struct run_case_result {
    char *dir;                   /* the case folder (absolute)             */
    int ok;
    char *error;                 /* a failed case's one-line error, or NULL */
    char *log;                   /* its failed stage's log, relative to the
                                    sweep folder, or NULL                  */
} run_case_result;
/* A failed case's category, and its error and log in c (from its
 * .run/error.txt or first .run/NAME.error). */
fx_code run_case_error(run_case_result *c, const char *root);
/* The cases of the sweep p in root: done (ok) when its report is there;
 * the others' errors; nfail of them, the first at index first. */
FX_NODISCARD fx_code run_sweep_results(const run_plan *p, const char *root,
                                       run_case_result *res, size_t *nfail, size_t *first,
                                       fx_code *code, fx_ctx *ctx);
/* The report of a sweep: one row per value of p->sweep_values. */
FX_NODISCARD fx_code run_sweep_report(const run_plan *p, const char *dir,
                                      const run_case_result *cases, size_t ncase,
                                      fx_ctx *ctx);

/* The pictures of the first elastic mode shapes of the case in dir
 * (run_draw.c): the mesh `model` (dim: as for reading it, 0 from the file),
 * the shapes of modes_shapes.mtx over the DOF map matrices/dofs.txt, the
 * frequencies of .run/modes.json; mode_K.svg, and their Markdown lines
 * (bc: the boundary conditions, in the titles). */
FX_NODISCARD fx_code run_draw_modes(const char *dir, const char *model, long dim,
                                    const char *bc, FILE *md, fx_ctx *ctx);
/* The picture of the mechanism at the instants of simulate --snapshots
 * (simulate/snapshots.pvd of the case in dir, at most 16): mechanism.svg and
 * its Markdown lines. */
FX_NODISCARD fx_code run_draw_mechanism(const char *dir, FILE *md, fx_ctx *ctx);

/* The stress post-processing (cmd_run_stress.c).  run_gauge_elements reads
 * the model: for each gauge of p the element whose centroid is nearest its
 * point (elem[g], the centroid in xyz[g], the natural coordinates of the
 * element's centre or the given xi in xi[g]), and the largest node id (the
 * joint centre nodes of reduce --joint are numbered from it + 1). */
FX_NODISCARD fx_code run_gauge_elements(const run_plan *p, const char *model, long *elem,
                                        double (*xyz)[3], double (*xi)[3], long *max_node,
                                        fx_ctx *ctx);
/* From simulate/history.csv of the case in dir (its "gauges BODY"
 * columns: simulate --channel 'gauges BODY'): strain and stress at every
 * gauge over time, dynamic and (with quasi_static) quasi-static, by the
 * simulation's own quasi-static response and, with slow
 * (simulate-qs/history.csv: the study at a low speed), by scaling the slow
 * run's stress; writes stress.csv, stress_G.svg and .run/stress.json (read
 * into *json). */
FX_NODISCARD fx_code run_stress(const run_plan *p, const char *dir, int slow, const long *elem,
                                const double (*xyz)[3], struct fy_document **json,
                                fx_ctx *ctx);

/* JSON / YAML access helpers over libfyaml documents. */
int run_json_num(struct fy_document *d, const char *path, double *v);
/* Numbers of a sequence, up to max; returns the count. */
size_t run_json_nums(struct fy_document *d, const char *path, double *v, size_t max);
/* Parses a JSON file (NULL if missing or not JSON). */
struct fy_document *run_json_load(const char *path);

#endif
