/* Abaqus / CalculiX input decks (.inp): the model-data subset that link
 * models use.  Keywords and names are case-insensitive (names are stored in
 * upper case, as CalculiX does); "**" starts a comment; a keyword line
 * ending in ',' continues on the next line; element records continue over
 * as many lines as their node count needs.
 *
 * The deck is read in one pass into the model; what may legally refer
 * forward (element nodes, section materials) is resolved at the end, with
 * the line of the reference in every error. */
#include <ctype.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

#include "fe_elem_impl.h"
#include "fe_read_impl.h"
#include "flexcms/io.h"

enum { INP_MAXDEPTH = 16, INP_MAXPARAM = 24, INP_NAMELEN = 80, INP_MAXREC = 21 };

/* Element families: what a section must be, and the point elements that
 * *MASS, *ROTARY INERTIA, *SPRING and *DISTRIBUTING COUPLING refer to. */
enum {
    FAM_TRUSS, FAM_BEAM, FAM_PSTRESS, FAM_PSTRAIN, FAM_SHELL, FAM_SOLID,
    FAM_MASS, FAM_ROTI, FAM_SPRING1, FAM_SPRING2, FAM_DCOUP, FAM_SPRINGA, FAM_DASHPOT
};
#define FAM_IS_POINT(f) ((f) >= FAM_MASS)

typedef struct inp_etype {
    const char *name;
    int type;          /* fe_elem_type, or -1 for point elements */
    int fam;
    int nn;
    int planar;        /* 1 planar only, 0 spatial only, -1 either */
    const char *note;  /* set when flexcms's formulation differs */
    const char *expanded;  /* the deck's formulation, but CalculiX expands the
                              element into bricks: warned, not refused */
} inp_etype;

#define B32_EXPANDED " -> 3-node Timoshenko beam; CalculiX expands beams into 20-node " \
    "bricks, one across the section: frequencies differ (bending and axial up to 2% " \
    "lower here, St-Venant torsion of a rectangle 7% lower: the brick cannot warp)"


static const inp_etype etypes[] = {
    {"T2D2", FE_TRUSS2, FAM_TRUSS, 2, 1, NULL, NULL},
    {"T3D2", FE_TRUSS2, FAM_TRUSS, 2, 0, NULL, NULL},
    {"B21", FE_BEAM2, FAM_BEAM, 2, 1, "B21 -> Euler-Bernoulli frame (no shear)", NULL},
    {"B23", FE_BEAM2, FAM_BEAM, 2, 1, NULL, NULL},
    {"B31", FE_BEAM2_TIM, FAM_BEAM, 2, 0, NULL, NULL},
    {"B33", FE_BEAM2, FAM_BEAM, 2, 0, NULL, NULL},
    {"B32", FE_BEAM3, FAM_BEAM, 3, 0, NULL, "B32" B32_EXPANDED},
    {"B32R", FE_BEAM3R, FAM_BEAM, 3, 0, NULL, "B32R" B32_EXPANDED},
    {"CPS3", FE_T3, FAM_PSTRESS, 3, 1, NULL, NULL},
    {"CPS4", FE_Q4, FAM_PSTRESS, 4, 1, "CPS4 -> incompatible-mode Q4", NULL},
    {"CPS4R", FE_Q4, FAM_PSTRESS, 4, 1, "CPS4R -> incompatible-mode Q4", NULL},
    {"CPS4I", FE_Q4, FAM_PSTRESS, 4, 1, NULL, NULL},
    {"CPS6", FE_T6, FAM_PSTRESS, 6, 1, NULL, NULL},
    {"CPS8", FE_Q8, FAM_PSTRESS, 8, 1, NULL, NULL},
    {"CPS8R", FE_Q8, FAM_PSTRESS, 8, 1, "CPS8R -> CPS8 (full integration)", NULL},
    {"CPE3", FE_T3, FAM_PSTRAIN, 3, 1, NULL, NULL},
    {"CPE4", FE_Q4, FAM_PSTRAIN, 4, 1, "CPE4 -> incompatible-mode Q4", NULL},
    {"CPE4R", FE_Q4, FAM_PSTRAIN, 4, 1, "CPE4R -> incompatible-mode Q4", NULL},
    {"CPE4I", FE_Q4, FAM_PSTRAIN, 4, 1, NULL, NULL},
    {"CPE6", FE_T6, FAM_PSTRAIN, 6, 1, NULL, NULL},
    {"CPE8", FE_Q8, FAM_PSTRAIN, 8, 1, NULL, NULL},
    {"CPE8R", FE_Q8, FAM_PSTRAIN, 8, 1, "CPE8R -> CPE8 (full integration)", NULL},
    {"S3", FE_S3, FAM_SHELL, 3, 0, NULL, NULL},
    {"S3R", FE_S3, FAM_SHELL, 3, 0, NULL, NULL},
    {"S4", FE_S4, FAM_SHELL, 4, 0, NULL, NULL},
    {"S4R", FE_S4, FAM_SHELL, 4, 0, "S4R -> S4 (full integration)", NULL},
    {"S8", FE_S8, FAM_SHELL, 8, 0, NULL, NULL},
    {"S8R", FE_S8, FAM_SHELL, 8, 0, "S8R -> S8 (full integration)", NULL},
    {"C3D4", FE_TET4, FAM_SOLID, 4, 0, NULL, NULL},
    {"C3D10", FE_TET10, FAM_SOLID, 10, 0, NULL, NULL},
    {"C3D8", FE_HEX8, FAM_SOLID, 8, 0, NULL, NULL},
    {"C3D8I", FE_HEX8I, FAM_SOLID, 8, 0, "C3D8I -> incompatible modes condensed "
     "statically (massless), with Taylor's det J0/det J weight; CalculiX keeps them as "
     "DOFs with mass and omits the weight: frequencies differ (0.4% on a cantilever's "
     "first bending pair)", NULL},
    {"C3D20", FE_HEX20, FAM_SOLID, 20, 0, NULL, NULL},
    {"C3D20R", FE_HEX20R, FAM_SOLID, 20, 0, NULL, NULL},
    {"C3D6", FE_WEDGE6, FAM_SOLID, 6, 0, NULL, NULL},
    {"C3D15", FE_WEDGE15, FAM_SOLID, 15, 0, NULL, NULL},
    {"MASS", -1, FAM_MASS, 1, -1, NULL, NULL},
    {"ROTARYI", -1, FAM_ROTI, 1, -1, NULL, NULL},
    {"SPRING1", -1, FAM_SPRING1, 1, -1, NULL, NULL},
    {"SPRING2", -1, FAM_SPRING2, 2, -1, NULL, NULL},
    {"DCOUP3D", -1, FAM_DCOUP, 1, 0, NULL, NULL},
    {"SPRINGA", -1, FAM_SPRINGA, 2, -1, NULL, NULL},
    {"DASHPOTA", -1, FAM_DASHPOT, 2, -1, NULL, NULL},
};
#define NETYPES (sizeof etypes / sizeof etypes[0])

/* Types that users will try, with the reason they are refused. */
static const struct { const char *name, *why; } refused[] = {
    {"B22", "planar 3-node beams are not in the element library (use B21 or B23; B32 is "
     "spatial)"},
    {"S6", "6-node shells are not in the element library (use S3, S4 or S8)"},
    {"C3D8R", "one-point integration with hourglass control is not implemented (C3D8 "
     "is the fully integrated brick, C3D8I the incompatible-mode one)"},
};

enum { SEC_SOLID, SEC_SHELL, SEC_BEAM, SEC_BEAMGEN };
enum { SH_RECT, SH_CIRC, SH_PIPE, SH_BOX, SH_GENERAL };

typedef struct inp_sec {
    int kw, shape;
    int nodal_t;               /* *SHELL SECTION, NODAL THICKNESS             */
    char elset[INP_NAMELEN], mat[64], orient[INP_NAMELEN];
    double d[8];
    int nd;
    double n1[3];
    double E, G, rho;          /* *BEAM GENERAL SECTION without a material */
    int has_EG;
    int file;
    long line;
} inp_sec;

typedef struct inp_mat { int has_elastic, has_density, file; long line; } inp_mat;

/* A material option given as a temperature table: nrow sets of values and
 * their temperature, interpolated at the model's temperature at the end. */
enum { MOPT_ISO, MOPT_ORTHO, MOPT_ENG, MOPT_ANISO, MOPT_DENSITY };
typedef struct inp_table {
    int mat, kind, file;
    long line;
    size_t nrow;
    double *rows;                      /* nrow x (values, temperature) */
} inp_table;

/* *ORIENTATION: material axes by name, resolved when the sections are. */
typedef struct inp_orient {
    char name[INP_NAMELEN];
    fe_csys_kind kind;
    double a[3], b[3];
    int file;
    long line;
} inp_orient;

typedef struct inp_elset {
    char name[INP_NAMELEN];
    long *ids;
    size_t n, cap;
} inp_elset;

typedef struct inp_point { long id, n1, n2; int fam; } inp_point;

typedef struct inp_param { char name[40]; char *value; int used; } inp_param;

/* A step: its analysis procedure and what makes it a preload. */
typedef struct inp_step {
    int file, proc_file, load_file;
    long line, proc_line, load_line;  /* the first load that cannot be a preload */
    char proc[64], load[128];          /* (0: none); procedure keyword; its name  */
    int perturbation, nlgeom;
    int change_file;                  /* a model change in the step (refused if */
    long change_line;                 /* the step applies), 0: none             */
    char change[72];
    int cyc_file, temp_file;
    long temp_line;                   /* the first *TEMPERATURE, 0: none       */
    long cyc_line;                    /* *SELECT CYCLIC SYMMETRY MODES, 0: none */
    int cyc_nmin, cyc_nmax;
} inp_step;

/* *SURFACE: a node-based one keeps its nodes; an element-based one only
 * its name (used by contact, which is inactive or refused). */
typedef struct inp_surface {
    char name[INP_NAMELEN];
    long *ids;
    size_t n;
    int node_based;
} inp_surface;

/* *TIE, CYCLIC SYMMETRY: dependent (slave) and independent surfaces. */
typedef struct inp_tie {
    char name[INP_NAMELEN], dep[INP_NAMELEN], indep[INP_NAMELEN];
    double tol;                        /* POSITION TOLERANCE, < 0: not given */
    int file;
    long line;
} inp_tie;

/* *CYCLIC SYMMETRY MODEL: N sectors about the axis a -> b. */
typedef struct inp_cycmodel {
    char tie[INP_NAMELEN];             /* "": the deck's only cyclic tie     */
    int nsector;
    double a[3], b[3];
    int file;
    long line;
} inp_cycmodel;

/* A single-point constraint of the model data (step 0) or of a step;
 * *BOUNDARY, OP=NEW drops every earlier one (reset: the first index kept). */
typedef struct inp_bc {
    long node;
    unsigned mask;
    double value;                      /* prescribed (0: held)               */
    int step, file;
    long line;
} inp_bc;

/* A *CLOAD force on one node (value replaced by a later line for the same
 * node and DOF, as in CalculiX) and a *DLOAD GRAV or CENTRIF on an element
 * set, of a step: the preload of a perturbation step after it. */
typedef struct inp_cload { long node; int comp; double value; int step, file; long line; } inp_cload;
typedef struct inp_dload {
    fe_body_load_kind kind;
    char elset[INP_NAMELEN];
    double value, point[3], dir[3];
    int step, file;
    long line;
} inp_dload;

/* *TRANSFORM: local axes of the *BOUNDARY conditions of a node set (the
 * nodes' last one counts, as in CalculiX). */
typedef struct inp_transform {
    fe_csys_kind kind;
    double a[3], b[3];
    int file;
    long line;
} inp_transform;

/* A node of an *EQUATION term: checked against the transforms at the end. */
typedef struct inp_eqnode { long node; int file; long line; } inp_eqnode;
typedef struct inp_reset { int step; size_t first; } inp_reset;

typedef struct inp {
    fe_model *m;
    fx_ctx *ctx;
    char **files;
    size_t nfiles, capfiles;
    struct { fx_reader *r; int file; } stk[INP_MAXDEPTH];
    int depth;
    char *line;                  /* current line (in the reader's buffer)   */
    int pending;                 /* line read but not consumed (a keyword)   */
    int file;                    /* where the current line is               */
    long lineno;

    char *kwbuf;                 /* keyword line with its continuations      */
    size_t kwcap;
    char kw[64];                 /* keyword name, upper case, no '*'         */
    inp_param par[INP_MAXPARAM];
    int npar;
    int kwfile;
    long kwline;

    char **tok;                  /* fields of the current data line          */
    size_t ntok, captok;
    long *ids;                   /* scratch list of ids                      */
    size_t nids, capids;
    double *wts;
    size_t capwts;

    unsigned char *etab;         /* per model element: index into etypes     */
    int *efile;
    long *eline;
    size_t capel;
    inp_point *pt;               /* point elements                           */
    size_t npt, cappt;
    fx_idmap *ptmap;
    inp_elset *sets;
    size_t nsets, capsets;
    inp_sec *secs;
    size_t nsecs, capsecs;
    inp_orient *orients;
    size_t norients, caporients;
    inp_mat *mats;
    size_t capmats;
    int cur_mat;                 /* material whose options follow, or -1     */
    int planar_file, spatial_file;
    long planar_line, spatial_line;
    const char *planar_type, *spatial_type;
    fe__ignored ignored, notes, nonelastic;
    const fe_read_opts *opts;
    inp_step *steps;
    size_t nsteps, capsteps;
    int in_step;                 /* inside steps[nsteps - 1]                 */
    inp_bc *bcs;
    size_t nbcs, capbcs;
    inp_transform *trs;
    size_t ntrs, captrs;
    int *node_tr;                /* by node index: transform + 1, or 0       */
    size_t nnode_tr, capnode_tr;
    inp_eqnode *eqn;
    size_t neqn, capeqn;
    inp_reset *resets;
    size_t nresets, capresets;
    int contact_file, nodal_t_file;
    long contact_line;           /* the first *CONTACT PAIR (0: none)        */
    inp_cload *cloads;
    size_t ncloads, capcloads;
    fx_idmap *cload_of;          /* node * 8 + dof -> index into cloads       */
    inp_dload *dloads;
    size_t ndloads, capdloads;
    size_t pre_step;             /* the *STATIC step preloading the applied one
                                    (1-based), 0: none                        */
    long nodal_t_line;           /* the first *NODAL THICKNESS (0: none)     */
    inp_surface *surfs;
    size_t nsurfs, capsurfs;
    inp_tie *ties;
    size_t nties, capties;
    inp_cycmodel *cycs;
    size_t ncycs, capcycs;
    size_t applied;              /* the step that applies (1-based), 0: none */
    inp_table *tables;
    size_t ntables, captables;
    unsigned char *t0_node;      /* nodes given an initial temperature        */
    size_t nt0_node, capt0_node;
    double t0;                   /* the first initial temperature, and whether */
    int t0_file, t0_uniform;     /* all are equal                              */
    long t0_line;                /* *INITIAL CONDITIONS, TYPE=TEMPERATURE, 0: none */
} inp;

#define FAIL(p, code, ...) \
    FX_FAIL_IN((p)->ctx, (code), (p)->files[(p)->file], (p)->lineno, __VA_ARGS__)
#define FAIL_AT(p, f, l, code, ...) \
    FX_FAIL_IN((p)->ctx, (code), (p)->files[f], (l), __VA_ARGS__)
#define FAIL_KW(p, code, ...) \
    FX_FAIL_IN((p)->ctx, (code), (p)->files[(p)->kwfile], (p)->kwline, __VA_ARGS__)
#define GROW(p, arr, cap, need) \
    fx_grow((void **)&(arr), &(cap), (need), sizeof *(arr), (p)->ctx)

static void upcase(char *s)
{
    for (; *s; s++) *s = (char)toupper((unsigned char)*s);
}

/* ---- lines -------------------------------------------------------------- */
static fx_code push_file(inp *p, const char *path)
{
    if (p->depth == INP_MAXDEPTH)
        return FAIL(p, FX_EPARSE, "*INCLUDE nested deeper than %d files (does a file "
                    "include itself?)", INP_MAXDEPTH);
    if (GROW(p, p->files, p->capfiles, p->nfiles + 1)) return fx_ctx_code(p->ctx);
    char *copy = strdup(path);
    if (!copy) return FX_FAIL(p->ctx, FX_ENOMEM, "file name");
    p->files[p->nfiles++] = copy;
    fx_reader *r = NULL;
    fx_code rc = p->nfiles == 1 ? fe__check_regular(path, p->ctx) : FX_OK;
    if (rc) return rc;
    struct stat sb;   /* an *INCLUDE of a device (/dev/zero) would never end */
    if (stat(path, &sb) == 0 && !S_ISREG(sb.st_mode))
        return FAIL(p, FX_EINVAL, "*INCLUDE, INPUT=%s: not a regular file", path);
    rc = fx_reader_open(&r, path, p->ctx);
    if (rc) return rc;
    p->stk[p->depth].r = r;
    p->stk[p->depth].file = (int)p->nfiles - 1;
    p->depth++;
    return FX_OK;
}

/* Next line that is not a comment or blank; 1, 0 at the end of the deck. */
static int next_line(inp *p)
{
    if (p->pending) {
        p->pending = 0;
        return 1;
    }
    while (p->depth > 0) {
        fx_reader *r = p->stk[p->depth - 1].r;
        char *line;
        int got = fx_reader_next(r, &line, p->ctx);
        if (got < 0) return got;
        if (got == 0) {
            fx_reader_close(&p->stk[--p->depth].r);
            continue;
        }
        p->file = p->stk[p->depth - 1].file;
        p->lineno = fx_reader_lineno(r);
        char *s = fe__trim(line);
        if (!*s || (s[0] == '*' && s[1] == '*')) continue;
        p->line = s;
        return 1;
    }
    return 0;
}

/* Splits the current data line at commas into p->tok; a trailing comma
 * (continuation mark) adds no field. */
static fx_code split_fields(inp *p)
{
    p->ntok = 0;
    char *s = p->line;
    for (;;) {
        char *c = strchr(s, ',');
        if (c) *c = '\0';
        if (GROW(p, p->tok, p->captok, p->ntok + 1)) return fx_ctx_code(p->ctx);
        p->tok[p->ntok++] = fe__trim(s);
        if (!c) break;
        s = c + 1;
        if (!*fe__trim(s)) break;
    }
    return FX_OK;
}

/* The next data line of the current keyword: 1 with its fields in p->tok,
 * 0 when a keyword line or the end follows. */
static int data_line(inp *p)
{
    int got = next_line(p);
    if (got <= 0) return got;
    if (p->line[0] == '*') {
        p->pending = 1;
        return 0;
    }
    fx_code rc = split_fields(p);
    return rc ? rc : 1;
}

/* ---- keyword lines ------------------------------------------------------ */
static fx_code parse_keyword(inp *p)
{
    p->kwfile = p->file;
    p->kwline = p->lineno;
    size_t len = strlen(p->line);
    if (GROW(p, p->kwbuf, p->kwcap, len + 1)) return fx_ctx_code(p->ctx);
    memcpy(p->kwbuf, p->line, len + 1);
    /* A trailing comma continues the parameters on the next line. */
    while (len > 0 && p->kwbuf[len - 1] == ',') {
        int got = next_line(p);
        if (got < 0) return (fx_code)got;
        if (got == 0 || p->line[0] == '*') {
            if (got) p->pending = 1;
            break;
        }
        size_t add = strlen(p->line);
        if (GROW(p, p->kwbuf, p->kwcap, len + add + 1)) return fx_ctx_code(p->ctx);
        memcpy(p->kwbuf + len, p->line, add + 1);
        len += add;
    }
    char *s = p->kwbuf + 1, *c = strchr(s, ',');
    if (c) *c = '\0';
    /* The name, with runs of blanks made one ("*SOLID  SECTION"). */
    size_t k = 0;
    for (char *q = fe__trim(s); *q && k < sizeof p->kw - 1; q++)
        if (!(*q == ' ' && (k == 0 || p->kw[k - 1] == ' ')))
            p->kw[k++] = (char)toupper((unsigned char)*q);
    p->kw[k] = '\0';
    if (!k) return FAIL_KW(p, FX_EPARSE, "expected a keyword name after '*'");
    p->npar = 0;
    while (c) {
        s = c + 1;
        c = strchr(s, ',');
        if (c) *c = '\0';
        char *name = fe__trim(s);
        if (!*name) continue;
        if (p->npar == INP_MAXPARAM)
            return FAIL_KW(p, FX_EPARSE, "*%s: more than %d parameters", p->kw,
                           INP_MAXPARAM);
        inp_param *pa = &p->par[p->npar++];
        char *eq = strchr(name, '=');
        pa->value = NULL;
        pa->used = 0;
        if (eq) {
            *eq = '\0';
            char *v = fe__trim(eq + 1);
            size_t vl = strlen(v);
            if (vl >= 2 && v[0] == '"' && v[vl - 1] == '"') {
                v[vl - 1] = '\0';
                v++;
            }
            pa->value = v;
            name = fe__trim(name);
        }
        k = 0;   /* without blanks, as CalculiX reads it: REF NODE = REFNODE */
        for (char *q = name; *q && k < sizeof pa->name - 1; q++)
            if (*q != ' ' && *q != '\t') pa->name[k++] = (char)toupper((unsigned char)*q);
        pa->name[k] = '\0';
    }
    return FX_OK;
}

/* Whether a and b are the same name once blanks are dropped ("SOLID
 * SECTION", "SOLIDSECTION"); a and b are upper case. */
static int same_name(const char *a, const char *b)
{
    for (;;) {
        while (*a == ' ') a++;
        while (*b == ' ') b++;
        if (*a != *b) return 0;
        if (!*a) return 1;
        a++;
        b++;
    }
}

static inp_param *find_param(inp *p, const char *name)
{
    for (int i = 0; i < p->npar; i++)
        if (same_name(p->par[i].name, name)) {
            p->par[i].used = 1;
            return &p->par[i];
        }
    return NULL;
}

/* A parameter's value; NULL when absent (an error if required). */
static fx_code get_param(inp *p, const char *name, int required, const char **out)
{
    inp_param *pa = find_param(p, name);
    *out = NULL;
    if (!pa) {
        if (required)
            return FAIL_KW(p, FX_EPARSE, "*%s: expected the parameter %s=", p->kw, name);
        return FX_OK;
    }
    if (!pa->value || !*pa->value)
        return FAIL_KW(p, FX_EPARSE, "*%s: parameter %s needs a value (%s=...)", p->kw,
                       name, name);
    *out = pa->value;
    return FX_OK;
}

/* A name parameter, upper-cased into buf. */
static fx_code get_name(inp *p, const char *param, int required, char *buf, size_t size)
{
    const char *v;
    fx_code rc = get_param(p, param, required, &v);
    buf[0] = '\0';
    if (rc || !v) return rc;
    if (strlen(v) >= size)
        return FAIL_KW(p, FX_EPARSE, "*%s: %s '%.40s...' is longer than %zu characters",
                       p->kw, param, v, size - 1);
    snprintf(buf, size, "%s", v);
    upcase(buf);
    return FX_OK;
}

/* Parameters this reader does not know go into the one warning. */
static fx_code note_unused_params(inp *p)
{
    for (int i = 0; i < p->npar; i++)
        if (!p->par[i].used) {
            char what[96];
            snprintf(what, sizeof what, "parameter %s of *%s", p->par[i].name, p->kw);
            if (fe__ignored_add(&p->ignored, what, p->kwfile, p->kwline, p->ctx))
                return fx_ctx_code(p->ctx);
        }
    return FX_OK;
}

/* ---- fields --------------------------------------------------------------- */
/* A number, also with a Fortran exponent (1.d0, 1D-3) as CalculiX reads it. */
static int parse_real(const char *s, double *out)
{
    if (fx_parse_double(s, out)) return 1;
    const char *d = strpbrk(s, "dD");
    char buf[64];                 /* longer is not a number in any notation */
    if (!d || d == s || strpbrk(d + 1, "dDeE") || strlen(s) >= sizeof buf) return 0;
    memcpy(buf, s, strlen(s) + 1);
    buf[d - s] = 'e';
    return fx_parse_double(buf, out);
}

static int nonempty(const inp *p, size_t k) { return k < p->ntok && p->tok[k][0]; }

static fx_code field_long(inp *p, size_t k, const char *what, long *out)
{
    if (!nonempty(p, k))
        return FAIL(p, FX_EPARSE, "*%s: field %zu (%s) is missing", p->kw, k + 1, what);
    if (!fx_parse_long(p->tok[k], out))
        return FAIL(p, FX_EPARSE, "*%s: field %zu (%s): expected an integer, got '%.40s'",
                    p->kw, k + 1, what, p->tok[k]);
    return FX_OK;
}

static fx_code field_double(inp *p, size_t k, const char *what, double *out)
{
    if (!nonempty(p, k))
        return FAIL(p, FX_EPARSE, "*%s: field %zu (%s) is missing", p->kw, k + 1, what);
    if (!parse_real(p->tok[k], out))
        return FAIL(p, FX_EPARSE, "*%s: field %zu (%s): expected a finite number, got "
                    "'%.40s'", p->kw, k + 1, what, p->tok[k]);
    return FX_OK;
}

/* An optional number with a default for an empty or missing field. */
static fx_code field_double_or(inp *p, size_t k, const char *what, double dflt,
                               double *out)
{
    if (!nonempty(p, k)) {
        *out = dflt;
        return FX_OK;
    }
    return field_double(p, k, what, out);
}

static fx_code no_more_fields(inp *p, size_t n, const char *expected)
{
    for (size_t k = n; k < p->ntok; k++)
        if (p->tok[k][0])
            return FAIL(p, FX_EPARSE, "*%s: expected %s, got %zu fields", p->kw, expected,
                        p->ntok);
    return FX_OK;
}

static fx_code push_id(inp *p, long id)
{
    if (GROW(p, p->ids, p->capids, p->nids + 1)) return fx_ctx_code(p->ctx);
    p->ids[p->nids++] = id;
    return FX_OK;
}

/* ---- sets ------------------------------------------------------------------ */
static inp_elset *find_elset(inp *p, const char *name)
{
    for (size_t i = 0; i < p->nsets; i++)
        if (!strcmp(p->sets[i].name, name)) return &p->sets[i];
    return NULL;
}

static fx_code elset_add(inp *p, const char *name, const long *ids, size_t n)
{
    inp_elset *s = find_elset(p, name);
    if (!s) {
        if (GROW(p, p->sets, p->capsets, p->nsets + 1)) return fx_ctx_code(p->ctx);
        s = &p->sets[p->nsets++];
        memset(s, 0, sizeof *s);
        snprintf(s->name, sizeof s->name, "%s", name);
    }
    if (n == 0) return FX_OK;      /* an empty set (no pointer arithmetic on NULL) */
    /* as fe_model's node sets: repeats dropped before the set grows */
    if (s->n + n > s->cap &&
        (fe__drop_repeats(s->ids, &s->n, p->ctx) || GROW(p, s->ids, s->cap, 2 * (s->n + n))))
        return fx_ctx_code(p->ctx);
    memcpy(s->ids + s->n, ids, n * sizeof *ids);
    s->n += n;
    return FX_OK;
}

static int element_exists(const inp *p, long id)
{
    return fe_model_element_index(p->m, id) >= 0 || fx_idmap_get(p->ptmap, id) >= 0;
}

/* Appends to p->ids the nodes a field names: a node number or a node set. */
static fx_code field_nodes(inp *p, size_t k, const char *what)
{
    const char *t = p->tok[k];
    long id;
    if (fx_parse_long(t, &id)) {
        if (fe_model_node_index(p->m, id) < 0)
            return FAIL(p, FX_EPARSE, "*%s: %s %ld is not defined (nodes must be "
                        "defined before they are referred to)", p->kw, what, id);
        return push_id(p, id);
    }
    char name[INP_NAMELEN];
    if (!*t || strlen(t) >= sizeof name || isdigit((unsigned char)t[0]) || t[0] == '-')
        return FAIL(p, FX_EPARSE, "*%s: field %zu (%s): expected a node number or a "
                    "node set name, got '%.40s'", p->kw, k + 1, what, t);
    snprintf(name, sizeof name, "%s", t);
    upcase(name);
    size_t n;
    const long *ids = fe_model_nset(p->m, name, &n);
    if (!ids)
        return FAIL(p, FX_EPARSE, "*%s: node set '%s' is not defined", p->kw, name);
    for (size_t i = 0; i < n; i++)
        if (push_id(p, ids[i])) return fx_ctx_code(p->ctx);
    return FX_OK;
}

/* The single node of a REF NODE= style parameter value. */
static fx_code ref_node(inp *p, const char *v, const char *param, long *out)
{
    if (fx_parse_long(v, out)) {
        if (fe_model_node_index(p->m, *out) < 0)
            return FAIL_KW(p, FX_EPARSE, "*%s: %s=%ld: node %ld is not defined", p->kw,
                           param, *out, *out);
        return FX_OK;
    }
    char name[INP_NAMELEN];
    snprintf(name, sizeof name, "%s", v);
    upcase(name);
    size_t n;
    const long *ids = fe_model_nset(p->m, name, &n);
    if (!ids || n != 1)
        return FAIL_KW(p, FX_EPARSE, "*%s: %s=%s: expected a node number or a node set "
                       "of one node", p->kw, param, v);
    *out = ids[0];
    return FX_OK;
}

static int cmp_long(const void *x, const void *y)
{
    const long a = *(const long *)x, b = *(const long *)y;
    return (a > b) - (a < b);
}

/* Appends, in increasing order, the defined node (element) ids among
 * first, first + step, ..., last that no earlier line of the keyword gave
 * (seen[k]: defined id k was given; allocated here on first use). */
static fx_code generate_defined(inp *p, int is_elset, long a, long b, long step,
                                unsigned char **seen)
{
    const size_t n0 = p->nids;
    const size_t nn = is_elset ? p->m->nelem : p->m->nnodes;
    const size_t ndef = nn + (is_elset ? p->npt : 0);
    const long *ids = is_elset ? p->m->elem_id : p->m->node_id;
    if (!*seen && !(*seen = fx_calloc(p->ctx, ndef ? ndef : 1, 1))) return fx_ctx_code(p->ctx);
    for (size_t k = 0; k < ndef; k++) {
        const long id = k < nn ? ids[k] : p->pt[k - nn].id;
        if (id < a || id > b || (id - a) % step || (*seen)[k]) continue;
        (*seen)[k] = 1;
        if (push_id(p, id)) return fx_ctx_code(p->ctx);
    }
    if (p->nids > n0) /* p->ids is still NULL when nothing was pushed */
        qsort(p->ids + n0, p->nids - n0, sizeof *p->ids, cmp_long);
    return FX_OK;
}

/* The ids of one set keyword without repeats once they outnumber the ndef
 * ids defined twice over: lines that each name a big set or GENERATE over
 * every id held the whole model once per line (10,000 such lines over
 * 10,000 nodes, 495 KB: 1.6 GB). */
static fx_code bound_ids(inp *p, size_t ndef)
{
    return p->nids > 2 * ndef + 1024 ? fe__drop_repeats(p->ids, &p->nids, p->ctx) : FX_OK;
}

/* One data line of a set keyword: GENERATE "first, last[, step]" (ids
 * that do not exist are skipped, as CalculiX does) or ids and set names. */
static fx_code set_line(inp *p, int is_elset, int generate, size_t ndef, unsigned char **seen)
{
    const char *what = is_elset ? "element" : "node";
    fx_code rc;
    if (generate) {
        long a, b, step = 1;
        if ((rc = field_long(p, 0, "first", &a)) || (rc = field_long(p, 1, "last", &b)))
            return rc;
        if (nonempty(p, 2) && (rc = field_long(p, 2, "increment", &step))) return rc;
        if ((rc = no_more_fields(p, 3, "'first, last[, increment]'"))) return rc;
        if (a <= 0 || b < a || step <= 0)
            return FAIL(p, FX_EPARSE, "*%s, GENERATE: expected 0 < first <= last and "
                        "increment > 0, got %ld, %ld, %ld", p->kw, a, b, step);
        if ((b - a) / step > 100000000L)
            return FAIL(p, FX_EPARSE, "*%s, GENERATE: %ld..%ld spans more than 1e8 "
                        "ids", p->kw, a, b);
        /* The work is bounded by the ids defined, not by the range:
         * 30 lines of 1..99999999 took 31 s when every id was tried. */
        if ((unsigned long)((b - a) / step) >= ndef)
            return generate_defined(p, is_elset, a, b, step, seen);
        for (long id = a; id <= b; id += step) {
            int ok = is_elset ? element_exists(p, id) : fe_model_node_index(p->m, id) >= 0;
            if (ok && push_id(p, id)) return fx_ctx_code(p->ctx);
            if (id > b - step) break;     /* no overflow past LONG_MAX */
        }
        return bound_ids(p, ndef);
    }
    for (size_t k = 0; k < p->ntok; k++) {
        const char *t = p->tok[k];
        if (!*t) continue;
        long id;
        if (fx_parse_long(t, &id)) {
            if (is_elset ? !element_exists(p, id) : fe_model_node_index(p->m, id) < 0)
                return FAIL(p, FX_EPARSE, "*%s: %s %ld is not defined (define %ss "
                            "before the sets that list them)", p->kw, what, id, what);
            if (push_id(p, id)) return fx_ctx_code(p->ctx);
        } else if (!is_elset) {
            if (field_nodes(p, k, "node")) return fx_ctx_code(p->ctx);
        } else {
            char name[INP_NAMELEN];
            snprintf(name, sizeof name, "%s", t);
            upcase(name);
            const inp_elset *s = find_elset(p, name);
            if (!s)
                return FAIL(p, FX_EPARSE, "*ELSET: field %zu: '%.40s' is neither an "
                            "element number nor a defined element set", k + 1, t);
            for (size_t i = 0; i < s->n; i++)
                if (push_id(p, s->ids[i])) return fx_ctx_code(p->ctx);
        }
        if (bound_ids(p, ndef)) return fx_ctx_code(p->ctx);
    }
    return FX_OK;
}

static fx_code set_members(inp *p, int is_elset, int generate)
{
    const size_t ndef = is_elset ? p->m->nelem + p->npt : p->m->nnodes;
    unsigned char *seen = NULL;     /* of generate_defined */
    fx_code rc = FX_OK;
    int got = 0;
    while (!rc && (got = data_line(p)) == 1) rc = set_line(p, is_elset, generate, ndef, &seen);
    free(seen);
    return rc ? rc : got < 0 ? (fx_code)got : FX_OK;
}

/* ---- keyword handlers -------------------------------------------------- */
static fx_code kw_node(inp *p)
{
    char nset[INP_NAMELEN];
    const char *sys;
    fx_code rc;
    if ((rc = get_name(p, "NSET", 0, nset, sizeof nset)) ||
        (rc = get_param(p, "SYSTEM", 0, &sys)))
        return rc;
    if (sys && strcasecmp(sys, "R"))
        return FAIL_KW(p, FX_EUNSUP, "*NODE, SYSTEM=%s: only rectangular coordinates "
                       "(SYSTEM=R) are supported", sys);
    p->nids = 0;
    int got;
    while ((got = data_line(p)) == 1) {
        long id;
        double x[3];
        if ((rc = field_long(p, 0, "node number", &id))) return rc;
        for (int c = 0; c < 3; c++)
            if ((rc = field_double_or(p, (size_t)c + 1, "coordinate", 0.0, &x[c])))
                return rc;
        if (p->ntok > 4 && nonempty(p, 4) &&   /* CalculiX reads 3 coordinates */
            fe__ignored_add(&p->ignored, "fields after z on *NODE lines", p->file, p->lineno,
                            p->ctx))
            return fx_ctx_code(p->ctx);
        if (id <= 0) return FAIL(p, FX_EPARSE, "*NODE: node number %ld is not positive", id);
        if (fe_model_node_index(p->m, id) >= 0)
            return FAIL(p, FX_EPARSE, "*NODE: node %ld is defined twice", id);
        if (fe_model_add_node(p->m, id, x[0], x[1], x[2], p->ctx)) return fx_ctx_code(p->ctx);
        if (*nset && push_id(p, id)) return fx_ctx_code(p->ctx);
    }
    if (got < 0) return (fx_code)got;
    if (*nset && p->nids && fe_model_add_nset(p->m, nset, p->ids, p->nids, p->ctx))
        return fx_ctx_code(p->ctx);
    return FX_OK;
}

static fx_code element_type(inp *p, const char *name, const inp_etype **out)
{
    for (size_t k = 0; k < NETYPES; k++)
        if (!strcasecmp(name, etypes[k].name)) {
            *out = &etypes[k];
            return FX_OK;
        }
    for (size_t k = 0; k < sizeof refused / sizeof refused[0]; k++)
        if (!strcasecmp(name, refused[k].name))
            return FAIL_KW(p, FX_EUNSUP, "*ELEMENT, TYPE=%s: %s", name, refused[k].why);
    return FAIL_KW(p, FX_EUNSUP, "*ELEMENT, TYPE=%s: unknown or unsupported element type "
                   "(supported: T2D2 T3D2 B21 B23 B31 B33 B32(R) CPS3 CPS4(R/I) CPS6 CPS8(R) "
                   "CPE3 CPE4(R/I) CPE6 CPE8(R) S3 S4(R) S8(R) C3D4 C3D10 C3D8 C3D8I "
                   "C3D20(R) C3D6 C3D15 MASS ROTARYI SPRING1 SPRING2 SPRINGA DASHPOTA "
                   "DCOUP3D)", name);
}

static fx_code note_dimension(inp *p, const inp_etype *t)
{
    if (t->planar == 1 && !p->planar_type) {
        p->planar_type = t->name;
        p->planar_file = p->kwfile;
        p->planar_line = p->kwline;
    } else if (t->planar == 0 && !p->spatial_type) {
        p->spatial_type = t->name;
        p->spatial_file = p->kwfile;
        p->spatial_line = p->kwline;
    }
    if (t->note && p->opts && p->opts->strict)
        return FAIL_KW(p, FX_EUNSUP, "*ELEMENT, TYPE=%s: read with another formulation here "
                       "(%s); refused by strict reading", t->name, t->note);
    if (t->note && fe__ignored_add(&p->notes, t->note, p->kwfile, p->kwline, p->ctx))
        return fx_ctx_code(p->ctx);
    if (t->expanded && fe__ignored_add(&p->notes, t->expanded, p->kwfile, p->kwline, p->ctx))
        return fx_ctx_code(p->ctx);
    return FX_OK;
}

static fx_code kw_element(inp *p)
{
    char elset[INP_NAMELEN];
    const char *tname;
    const inp_etype *t = NULL;
    fx_code rc;
    if ((rc = get_param(p, "TYPE", 1, &tname)) || (rc = element_type(p, tname, &t)) ||
        (rc = get_name(p, "ELSET", 0, elset, sizeof elset)) || (rc = note_dimension(p, t)) ||
        (rc = fe_model_set_type_name(p->m, t->name, p->ctx)))   /* messages say B21 */
        return rc;
    if (t->fam == FAM_DASHPOT &&
        fe__ignored_add(&p->ignored, "DASHPOTA elements (dampers: no stiffness or mass, "
                        "so no effect on K, M or the frequencies)", p->kwfile, p->kwline,
                        p->ctx))
        return fx_ctx_code(p->ctx);
    long rec[INP_MAXREC];
    size_t nset = 0;
    p->nids = 0;
    int got;
    while ((got = data_line(p)) == 1) {
        const int file = p->file;
        const long line = p->lineno;
        size_t nv = 0;
        const size_t want = (size_t)t->nn + 1;
        for (;;) {
            for (size_t k = 0; k < p->ntok; k++) {
                if (nv == want) {   /* CalculiX reads the nodes it needs, no more */
                    if (fe__ignored_add(&p->ignored, "node fields after an element's "
                                        "nodes", p->file, p->lineno, p->ctx))
                        return fx_ctx_code(p->ctx);
                    break;
                }
                if ((rc = field_long(p, k, nv ? "node number" : "element number",
                                     &rec[nv])))
                    return rc;
                if (rec[nv] <= 0)
                    return FAIL(p, FX_EPARSE, "*ELEMENT: %s %ld is not positive",
                                nv ? "node number" : "element number", rec[nv]);
                nv++;
            }
            if (nv == want) break;
            if ((got = data_line(p)) != 1) {
                if (got < 0) return (fx_code)got;
                return FAIL_AT(p, file, line, FX_EPARSE, "*ELEMENT, TYPE=%s: element %ld: "
                               "expected %d node numbers, got %zu (record ends here)",
                               t->name, rec[0], t->nn, nv ? nv - 1 : 0);
            }
        }
        const long id = rec[0];
        if (element_exists(p, id))
            return FAIL_AT(p, file, line, FX_EPARSE, "*ELEMENT: element %ld is defined "
                           "twice", id);
        for (int a = 1; a <= t->nn; a++)
            for (int b = a + 1; b <= t->nn; b++)
                if (rec[a] == rec[b] && t->fam != FAM_SPRING2)
                    return FAIL_AT(p, file, line, FX_EPARSE, "*ELEMENT: element %ld "
                                   "lists node %ld twice", id, rec[a]);
        if (t->type >= 0) {
            const size_t e = fe_model_nelements(p->m);
            size_t cap = p->capel;
            if (GROW(p, p->etab, cap, e + 1)) return fx_ctx_code(p->ctx);
            cap = p->capel;
            if (GROW(p, p->efile, cap, e + 1)) return fx_ctx_code(p->ctx);
            cap = p->capel;
            if (GROW(p, p->eline, cap, e + 1)) return fx_ctx_code(p->ctx);
            p->capel = cap;
            if (fe_model_add_element(p->m, id, (fe_elem_type)t->type, rec + 1, -1, p->ctx))
                return fx_ctx_code(p->ctx);
            p->etab[e] = (unsigned char)(t - etypes);
            p->efile[e] = file;
            p->eline[e] = line;
        } else {
            if (GROW(p, p->pt, p->cappt, p->npt + 1) ||
                fx_idmap_put(p->ptmap, id, (long)p->npt, p->ctx))
                return fx_ctx_code(p->ctx);
            for (int a = 1; a <= t->nn; a++)
                if (fe_model_node_index(p->m, rec[a]) < 0)
                    return FAIL_AT(p, file, line, FX_EPARSE, "*ELEMENT, TYPE=%s: element "
                                   "%ld: node %ld is not defined", t->name, id, rec[a]);
            p->pt[p->npt++] = (inp_point){id, rec[1], t->nn > 1 ? rec[2] : 0, t->fam};
        }
        if (*elset) {
            if (push_id(p, id)) return fx_ctx_code(p->ctx);
            nset++;
        }
    }
    if (got < 0) return (fx_code)got;
    if (*elset && elset_add(p, elset, p->ids, nset)) return fx_ctx_code(p->ctx);
    return FX_OK;
}

static fx_code kw_set(inp *p, int is_elset)
{
    char name[INP_NAMELEN], from[INP_NAMELEN] = "";
    fx_code rc = get_name(p, is_elset ? "ELSET" : "NSET", 1, name, sizeof name);
    if (rc) return rc;
    const int generate = find_param(p, "GENERATE") != NULL;
    find_param(p, "UNSORTED");      /* order has no meaning here */
    find_param(p, "INTERNAL");
    if (!is_elset && (rc = get_name(p, "ELSET", 0, from, sizeof from))) return rc;
    p->nids = 0;
    if (*from) {   /* *NSET, NSET=A, ELSET=B: the nodes of B's elements */
        const inp_elset *s = find_elset(p, from);
        if (!s) return FAIL_KW(p, FX_EPARSE, "*NSET: element set '%s' is not defined", from);
        for (size_t i = 0; i < s->n; i++) {
            long e = fe_model_element_index(p->m, s->ids[i]);
            if (e >= 0) {
                fe_element_view v;
                fe_model_element(p->m, (size_t)e, &v);
                for (int a = 0; a < v.nnodes; a++)
                    if (push_id(p, v.nodes[a])) return fx_ctx_code(p->ctx);
            } else {
                const inp_point *pt = &p->pt[fx_idmap_get(p->ptmap, s->ids[i])];
                if (push_id(p, pt->n1) || (pt->n2 && push_id(p, pt->n2)))
                    return fx_ctx_code(p->ctx);
            }
        }
    }
    if ((rc = set_members(p, is_elset, generate)) ||
        (rc = fe__drop_repeats(p->ids, &p->nids, p->ctx)))
        return rc;
    if (is_elset) return elset_add(p, name, p->ids, p->nids);
    /* The model keeps no empty node sets; a later use says it is undefined. */
    return p->nids ? fe_model_add_nset(p->m, name, p->ids, p->nids, p->ctx) : FX_OK;
}

static fx_code kw_material(inp *p)
{
    char name[64];
    fe_material mat = {.name = name};
    fx_code rc = get_name(p, "NAME", 1, name, sizeof name);
    if (rc) return rc;
    for (size_t i = 0; i < fe_model_nmaterials(p->m); i++)
        if (!strcmp(fe_model_material(p->m, (int)i)->name, mat.name))
            return FAIL_KW(p, FX_EPARSE, "*MATERIAL: '%s' is defined twice (first at "
                           "%s:%ld)", mat.name, p->files[p->mats[i].file], p->mats[i].line);
    int idx;
    size_t cap = p->capmats;
    if (fe_model_add_material(p->m, &mat, &idx, p->ctx) ||
        GROW(p, p->mats, cap, (size_t)idx + 1))
        return fx_ctx_code(p->ctx);
    p->capmats = cap;
    p->mats[idx] = (inp_mat){0, 0, p->kwfile, p->kwline};
    p->cur_mat = idx;
    int got = data_line(p);
    if (got == 1) return FAIL(p, FX_EPARSE, "*MATERIAL takes no data lines");
    return got < 0 ? (fx_code)got : FX_OK;
}

/* The sets of n numbers of a material option, each over as many data
 * lines as it needs (CalculiX writes 8 a line; an empty field is 0), then
 * its temperature (default 0).  The first set goes to v; with more than
 * one, *rows holds them all (n values and the temperature each), *nrow. */
static fx_code material_sets(inp *p, const char *what, size_t n, double *v, double **rows,
                             size_t *nrow)
{
    if (p->cur_mat < 0) return FAIL_KW(p, FX_EPARSE, "*%s outside a *MATERIAL", p->kw);
    *rows = NULL;
    *nrow = 0;
    size_t cap = 0, have = 0;
    double *set = fx_calloc(p->ctx, n + 1, sizeof *set);
    if (!set) return fx_ctx_code(p->ctx);
    fx_code rc = FX_OK;
    int got;
    while (!rc && (got = data_line(p)) == 1) {
        size_t nt = p->ntok;
        if (nt && !p->tok[nt - 1][0]) nt--;           /* a trailing comma */
        for (size_t k = 0; k < nt && !rc; k++) {
            if (have == n + 1) {
                rc = FAIL(p, FX_EPARSE, "*%s: expected %zu values (%s) and a temperature, "
                          "got more", p->kw, n, what);
                break;
            }
            rc = field_double_or(p, k, have < n ? "value" : "temperature", 0.0, &set[have]);
            have++;
        }
        if (rc || have < n) continue;                 /* the set goes on */
        if (have == n) set[have++] = 0.0;             /* no temperature */
        if (GROW(p, *rows, cap, (*nrow + 1) * (n + 1))) {
            rc = fx_ctx_code(p->ctx);
            break;
        }
        memcpy(*rows + *nrow * (n + 1), set, (n + 1) * sizeof *set);
        ++*nrow;
        have = 0;
    }
    free(set);
    if (!rc && got < 0) rc = (fx_code)got;
    if (!rc && (have || !*nrow))
        rc = FAIL_KW(p, FX_EPARSE, "*%s: expected %zu values (%s), got %zu", p->kw, n, what,
                     have);
    if (!rc) memcpy(v, *rows, n * sizeof *v);
    if (rc || *nrow == 1) {
        free(*rows);
        *rows = NULL;
    }
    return rc;
}

/* The engineering constants E1 E2 E3 nu12 nu13 nu23 G12 G13 G23 as a
 * packed stiffness: the normal block is the inverse of the compliance. */
static int engineering_stiffness(const double *v, double *C)
{
    const double E1 = v[0], E2 = v[1], E3 = v[2], n12 = v[3], n13 = v[4], n23 = v[5];
    const double S[9] = {1 / E1,    -n12 / E1, -n13 / E1, -n12 / E1, 1 / E2,
                         -n23 / E2, -n13 / E1, -n23 / E2, 1 / E3};
    double A[9];
    const double det = fe__adj3(S, A);
    if (!(E1 > 0 && E2 > 0 && E3 > 0 && v[6] > 0 && v[7] > 0 && v[8] > 0 && det > 0))
        return 0;
    memset(C, 0, 21 * sizeof *C);
    C[0] = A[0] / det, C[1] = A[3] / det, C[2] = A[4] / det;
    C[3] = A[6] / det, C[4] = A[7] / det, C[5] = A[8] / det;
    C[9] = v[6], C[14] = v[7], C[20] = v[8];
    return 1;
}

static const char *const mopt_name[] = {"*ELASTIC", "*ELASTIC, TYPE=ORTHO",
                                        "*ELASTIC, TYPE=ENGINEERING CONSTANTS",
                                        "*ELASTIC, TYPE=ANISO", "*DENSITY"};
static const size_t mopt_n[] = {2, 9, 9, 21, 1};

/* Sets material option kind of material imat from its values v (the
 * deck's, or interpolated in a temperature table); errors at file:line. */
static fx_code set_option(inp *p, int imat, int kind, const double *v, int file, long line)
{
    fe_material *mat = &p->m->mat[imat];
    if (kind == MOPT_DENSITY) {
        if (!(v[0] >= 0)) return FAIL_AT(p, file, line, FX_EPARSE, "*DENSITY: %g is negative",
                                         v[0]);
        mat->rho = v[0];
        p->mats[imat].has_density = 1;
        return FX_OK;
    }
    p->mats[imat].has_elastic = 1;
    if (kind == MOPT_ISO) {
        if (!(v[0] > 0) || !(v[1] > -1.0 && v[1] < 0.5))
            return FAIL_AT(p, file, line, FX_EPARSE, "*ELASTIC: expected E > 0 and -1 < nu < "
                           "0.5, got E = %g, nu = %g", v[0], v[1]);
        mat->E = v[0];
        mat->nu = v[1];
        return FX_OK;
    }
    /* Orthotropic (D1111 D1122 D2222 D1133 D2233 D3333 D1212 D1313 D2323),
     * engineering constants, or the 21 constants of the packed triangle. */
    double C[21] = {0};
    if (kind == MOPT_ANISO) {
        memcpy(C, v, sizeof C);
    } else if (kind == MOPT_ORTHO) {
        static const int slot[9] = {0, 1, 2, 3, 4, 5, 9, 14, 20};
        for (int k = 0; k < 9; k++) C[slot[k]] = v[k];
    } else if (!engineering_stiffness(v, C)) {
        return FAIL_AT(p, file, line, FX_EPARSE, "*ELASTIC, TYPE=ENGINEERING CONSTANTS: "
                       "expected E1, E2, E3, G12, G13, G23 > 0 and Poisson's ratios with a "
                       "positive definite compliance");
    }
    /* Positive semidefinite is accepted, as CalculiX does (acou3 models air
     * with equal normal entries: D1111 = D1122 = ... ), with a warning. */
    double D[36], dmax = 0;
    fe__unpack_stiffness(C, D);
    for (int k = 0; k < 6; k++) dmax = fmax(dmax, D[7 * k]);
    if (!fe__small_posv(6, D, 0, NULL)) {
        fe__unpack_stiffness(C, D);
        for (int k = 0; k < 6; k++) D[7 * k] += 1e-12 * dmax;
        if (!(dmax > 0) || !fe__small_posv(6, D, 0, NULL))
            return FAIL_AT(p, file, line, FX_EPARSE, "%s: the stiffness is not positive "
                           "(semi)definite", mopt_name[kind]);
        fx_warn(p->ctx, "%s:%ld: %s of material '%s': the stiffness is singular (positive "
                "semidefinite): some strains store no energy", p->files[file], line,
                mopt_name[kind], mat->name);
    }
    if (fe_model_set_material_stiffness(p->m, imat, C, p->ctx)) return fx_ctx_code(p->ctx);
    mat->E = mat->nu = 0;
    return FX_OK;
}

/* A material option's data: one set is applied now, a temperature table
 * when the temperature is known (resolve_tables). */
static fx_code material_option(inp *p, int kind, const char *what)
{
    double v[21], *rows;
    size_t nrow;
    fx_code rc = material_sets(p, what, mopt_n[kind], v, &rows, &nrow);
    if (rc) return rc;
    if (!rows) return set_option(p, p->cur_mat, kind, v, p->kwfile, p->kwline);
    if (GROW(p, p->tables, p->captables, p->ntables + 1)) {
        free(rows);
        return fx_ctx_code(p->ctx);
    }
    p->tables[p->ntables++] = (inp_table){p->cur_mat, kind, p->kwfile, p->kwline, nrow, rows};
    if (kind == MOPT_DENSITY) p->mats[p->cur_mat].has_density = 1;
    else p->mats[p->cur_mat].has_elastic = 1;
    return FX_OK;
}

static fx_code kw_elastic(inp *p)
{
    const char *type;
    fx_code rc = get_param(p, "TYPE", 0, &type);
    if (rc) return rc;
    if (p->cur_mat < 0) return FAIL_KW(p, FX_EPARSE, "*ELASTIC outside a *MATERIAL");
    if (!type || !strcasecmp(type, "ISOTROPIC") || !strcasecmp(type, "ISO"))
        return material_option(p, MOPT_ISO, "E, nu");
    if (!strcasecmp(type, "ORTHO") || !strcasecmp(type, "ORTHOTROPIC"))
        return material_option(p, MOPT_ORTHO, "D1111 D1122 D2222 D1133 D2233 D3333 D1212 "
                               "D1313 D2323");
    if (!strcasecmp(type, "ENGINEERING CONSTANTS"))
        return material_option(p, MOPT_ENG, "E1 E2 E3 nu12 nu13 nu23 G12 G13 G23");
    if (!strcasecmp(type, "ANISO") || !strcasecmp(type, "ANISOTROPIC"))
        return material_option(p, MOPT_ANISO, "D1111 ... D2323");
    return FAIL_KW(p, FX_EUNSUP, "*ELASTIC, TYPE=%s: expected ISO, ORTHO, ENGINEERING "
                   "CONSTANTS or ANISO", type);
}

/* *ORIENTATION, NAME=, SYSTEM=RECTANGULAR | CYLINDRICAL: points a and b,
 * then optionally a rotation 'axis, angle' (degrees) about a local axis
 * (rectangular systems). */
/* The data line 'a1, a2, a3, b1, b2, b3' of *ORIENTATION and *TRANSFORM:
 * rectangular, a on the local x axis and b in the local x-y plane;
 * cylindrical, two distinct points a, b on the axis.  The frame must
 * exist: checked here for the line number. */
static fx_code axes_line(inp *p, fe_csys_kind kind, double a[3], double b[3])
{
    int got = data_line(p);
    fx_code rc;
    if (got < 0) return (fx_code)got;
    if (got == 0)
        return FAIL_KW(p, FX_EPARSE, "*%s: expected a data line 'a1, a2, a3, b1, b2, b3'",
                       p->kw);
    double v[6];
    for (size_t k = 0; k < 6; k++)
        if ((rc = field_double(p, k, k < 3 ? "point a" : "point b", &v[k]))) return rc;
    if ((rc = no_more_fields(p, 6, "'a1, a2, a3, b1, b2, b3'"))) return rc;
    memcpy(a, v, 3 * sizeof *a);
    memcpy(b, v + 3, 3 * sizeof *b);
    double d[3], n2 = 0, c2 = 0;
    for (int k = 0; k < 3; k++) d[k] = kind == FE_CSYS_RECT ? a[k] : b[k] - a[k];
    const double cr[3] = {d[1] * b[2] - d[2] * b[1], d[2] * b[0] - d[0] * b[2],
                          d[0] * b[1] - d[1] * b[0]};
    for (int k = 0; k < 3; k++) n2 += d[k] * d[k], c2 += cr[k] * cr[k];
    const double bb = b[0] * b[0] + b[1] * b[1] + b[2] * b[2];
    if (!(n2 > 0) || (kind == FE_CSYS_RECT && !(c2 > 1e-20 * n2 * bb)))
        return FAIL(p, FX_EPARSE, "*%s: %s", p->kw, kind == FE_CSYS_RECT
                    ? "expected a != 0 and b not parallel to a (a gives the local x axis, "
                      "b a point in the local x-y plane)"
                    : "expected two distinct points a and b on the cylinder's axis");
    return FX_OK;
}

static fx_code kw_orientation(inp *p)
{
    inp_orient o = {.kind = FE_CSYS_RECT, .file = p->kwfile, .line = p->kwline};
    const char *sys;
    fx_code rc;
    if ((rc = get_name(p, "NAME", 1, o.name, sizeof o.name)) ||
        (rc = get_param(p, "SYSTEM", 0, &sys)))
        return rc;
    if (sys && (!strcasecmp(sys, "CYLINDRICAL") || !strcasecmp(sys, "C")))
        o.kind = FE_CSYS_CYL;
    else if (sys && strcasecmp(sys, "RECTANGULAR") && strcasecmp(sys, "R"))
        return FAIL_KW(p, FX_EUNSUP, "*ORIENTATION, SYSTEM=%s: expected RECTANGULAR or "
                       "CYLINDRICAL", sys);
    if (find_param(p, "DEFINITION"))
        return FAIL_KW(p, FX_EUNSUP, "*ORIENTATION: only DEFINITION=COORDINATES (points a "
                       "and b on the data line) is supported");
    for (size_t i = 0; i < p->norients; i++)
        if (!strcmp(p->orients[i].name, o.name))
            return FAIL_KW(p, FX_EPARSE, "*ORIENTATION: '%s' is defined twice (first at "
                           "%s:%ld)", o.name, p->files[p->orients[i].file],
                           p->orients[i].line);
    int got;
    if ((rc = axes_line(p, o.kind, o.a, o.b))) return rc;
    fe_section chk = {.csys = o.kind};
    memcpy(chk.csys_a, o.a, sizeof o.a);
    memcpy(chk.csys_b, o.b, sizeof o.b);
    if ((got = data_line(p)) == 1) {
        long axis;
        double ang;
        if ((rc = field_long(p, 0, "local axis", &axis)) ||
            (rc = field_double(p, 1, "angle", &ang)) ||
            (rc = no_more_fields(p, 2, "'axis, angle'")))
            return rc;
        if (axis < 1 || axis > 3)
            return FAIL(p, FX_EPARSE, "*ORIENTATION: the rotation axis %ld is not 1, 2 or 3",
                        axis);
        if (ang != 0.0 && o.kind == FE_CSYS_CYL)
            return FAIL(p, FX_EUNSUP, "*ORIENTATION: an additional rotation of cylindrical "
                        "axes is not supported");
        if (ang != 0.0) {
            /* turn the two other axes about the local axis (right-handed) */
            double A[9];
            fe__material_axes(&chk, NULL, A);
            const int i = (int)axis % 3, j = ((int)axis + 1) % 3;
            const double c = cos(ang * M_PI / 180), sn = sin(ang * M_PI / 180);
            double ei[3], ej[3];
            for (int k = 0; k < 3; k++) {
                ei[k] = c * A[3 * i + k] + sn * A[3 * j + k];
                ej[k] = -sn * A[3 * i + k] + c * A[3 * j + k];
            }
            memcpy(A + 3 * i, ei, sizeof ei);
            memcpy(A + 3 * j, ej, sizeof ej);
            memcpy(o.a, A, sizeof o.a);
            memcpy(o.b, A + 3, sizeof o.b);
        }
        got = data_line(p);
        if (got == 1) return FAIL(p, FX_EPARSE, "*ORIENTATION: at most two data lines");
    }
    if (got < 0) return (fx_code)got;
    if (GROW(p, p->orients, p->caporients, p->norients + 1)) return fx_ctx_code(p->ctx);
    p->orients[p->norients++] = o;
    return FX_OK;
}

/* *TRANSFORM, NSET=, TYPE=R|C: the nodes' boundary conditions act in local
 * axes (rectangular: a on x', b in the x'-y' plane; cylindrical: x'
 * radial, y' tangential, z' along the axis from a to b). */
static fx_code kw_transform(inp *p)
{
    char nset[INP_NAMELEN];
    const char *type;
    fx_code rc;
    if ((rc = get_name(p, "NSET", 1, nset, sizeof nset)) ||
        (rc = get_param(p, "TYPE", 0, &type)))
        return rc;
    inp_transform t = {.kind = FE_CSYS_RECT, .file = p->kwfile, .line = p->kwline};
    if (type && !strcasecmp(type, "C")) t.kind = FE_CSYS_CYL;
    else if (type && strcasecmp(type, "R"))
        return FAIL_KW(p, FX_EUNSUP, "*TRANSFORM, TYPE=%s: not supported (R rectangular and "
                       "C cylindrical are)", type);
    size_t n;
    const long *ids = fe_model_nset(p->m, nset, &n);
    if (!ids) return FAIL_KW(p, FX_EPARSE, "*TRANSFORM: node set '%s' is not defined", nset);
    if ((rc = axes_line(p, t.kind, t.a, t.b))) return rc;
    const int got = data_line(p);
    if (got < 0) return (fx_code)got;
    if (got) return FAIL(p, FX_EPARSE, "*TRANSFORM: expected one data line");
    if (GROW(p, p->trs, p->captrs, p->ntrs + 1)) return fx_ctx_code(p->ctx);
    p->trs[p->ntrs++] = t;
    const size_t nn = p->m->nnodes;
    if (GROW(p, p->node_tr, p->capnode_tr, nn)) return fx_ctx_code(p->ctx);
    for (; p->nnode_tr < nn; p->nnode_tr++) p->node_tr[p->nnode_tr] = 0;
    for (size_t i = 0; i < n; i++) p->node_tr[fe_model_node_index(p->m, ids[i])] = (int)p->ntrs;
    return FX_OK;
}

static fx_code kw_density(inp *p) { return material_option(p, MOPT_DENSITY, "density"); }

/* Reads up to max numbers of the current data line into v. */
static fx_code line_numbers(inp *p, double *v, size_t max, int *n, const char *what)
{
    if (p->ntok > max && nonempty(p, max))
        return FAIL(p, FX_EPARSE, "*%s: expected at most %zu values (%s), got %zu", p->kw,
                    max, what, p->ntok);
    *n = 0;
    for (size_t k = 0; k < p->ntok && k < max; k++) {
        if (!p->tok[k][0]) {
            v[k] = 0.0;
            continue;
        }
        fx_code rc = field_double(p, k, what, &v[k]);
        if (rc) return rc;
        *n = (int)k + 1;
    }
    return FX_OK;
}

/* A box whose closed-cell torsion (Bredt) is below its walls' open-section
 * torsion, sum b t^3 / 3, is an open profile written as a box (a U with a
 * wall of 1e-4): beam theory and CalculiX's expanded bricks, which keep the
 * section closed, then give torsion frequencies two orders apart (the
 * suite's uprofile: 4.3 Hz against 315 Hz), so the deck means two models. */
static fx_code open_box(inp *p, const double *d)
{
    const double t1 = d[2], t2 = d[3], t3 = d[4], t4 = d[5];
    const double wm = d[0] - (t1 + t3) / 2, hm = d[1] - (t2 + t4) / 2;
    if (!(t1 > 0 && t2 > 0 && t3 > 0 && t4 > 0 && t1 + t3 < d[0] && t2 + t4 < d[1]))
        return FX_OK;                     /* beam_props names what is wrong */
    const double bredt = 4 * wm * wm * hm * hm / (hm / t1 + wm / t2 + hm / t3 + wm / t4);
    const double open = (hm * (t1 * t1 * t1 + t3 * t3 * t3) +
                         wm * (t2 * t2 * t2 + t4 * t4 * t4)) / 3;
    if (bredt >= open) return FX_OK;
    return FAIL_KW(p, FX_EUNSUP, "*%s, SECTION=BOX: walls %g, %g, %g, %g make an open "
                   "profile (closed-cell torsion J = %.3g below the walls' open-section "
                   "%.3g): beam theory and CalculiX's expanded bricks disagree on its "
                   "torsion by orders of magnitude; open profiles are not supported", p->kw,
                   t1, t2, t3, t4, bredt, open);
}

static fx_code kw_section(inp *p, int kw)
{
    inp_sec s = {.kw = kw, .file = p->kwfile, .line = p->kwline, .n1 = {0, 0, -1}};
    fx_code rc;
    if ((rc = get_name(p, "ELSET", 1, s.elset, sizeof s.elset)) ||
        (rc = get_name(p, "MATERIAL", kw != SEC_BEAMGEN, s.mat, sizeof s.mat)))
        return rc;
    if ((kw == SEC_SOLID || kw == SEC_SHELL) &&
        (rc = get_name(p, "ORIENTATION", 0, s.orient, sizeof s.orient)))
        return rc;
    const char *v;
    if (kw == SEC_SHELL) {
        if ((rc = get_param(p, "OFFSET", 0, &v))) return rc;
        double off;
        if (v && !(parse_real(v, &off) && off == 0.0))
            return FAIL_KW(p, FX_EUNSUP, "*SHELL SECTION, OFFSET=%s: only mid-surface "
                           "shells (OFFSET=0) are supported", v);
        if (find_param(p, "COMPOSITE"))
            return FAIL_KW(p, FX_EUNSUP, "*SHELL SECTION: composite shells are not "
                           "supported");
        s.nodal_t = find_param(p, "NODAL THICKNESS") != NULL;
    }
    if (kw == SEC_BEAM || kw == SEC_BEAMGEN) {
        static const char *const shapes[] = {"RECT", "CIRC", "PIPE", "BOX", "GENERAL"};
        if ((rc = get_param(p, "SECTION", kw == SEC_BEAM, &v))) return rc;
        s.shape = -1;
        if (!v) s.shape = SH_GENERAL;
        for (int k = 0; v && k < 5; k++)
            if (!strcasecmp(v, shapes[k])) s.shape = k;
        if (s.shape < 0)   /* both keywords take every shape, as CalculiX does */
            return FAIL_KW(p, FX_EUNSUP, "*%s, SECTION=%s: supported shapes are RECT, "
                           "CIRC, PIPE, BOX and GENERAL", p->kw, v);
        for (int k = 1; k <= 2; k++) {
            char name[16];
            snprintf(name, sizeof name, "OFFSET%d", k);
            double off;
            if ((rc = get_param(p, name, 0, &v))) return rc;
            if (v && !(parse_real(v, &off) && off == 0.0))
                return FAIL_KW(p, FX_EUNSUP, "*%s, %s=%s: beam offsets are not supported",
                               p->kw, name, v);
        }
        if ((rc = get_param(p, "DENSITY", 0, &v))) return rc;
        if (v && !(parse_real(v, &s.rho) && s.rho >= 0))
            return FAIL_KW(p, FX_EPARSE, "*%s, DENSITY=%s: expected a non-negative number",
                           p->kw, v);
    }
    /* Data: dimensions / thickness / area; beams: the 1-direction; general
     * beams without a material: E and G. */
    int line = 0, got;
    while ((got = data_line(p)) == 1) {
        int n;
        if (line == 0) {
            if ((rc = line_numbers(p, s.d, 8, &s.nd, "section data"))) return rc;
        } else if (line == 1 && (kw == SEC_BEAM || kw == SEC_BEAMGEN)) {
            if ((rc = line_numbers(p, s.n1, 3, &n, "beam 1-direction"))) return rc;
            if (n == 0) s.n1[2] = -1.0;
        } else if (line == 2 && kw == SEC_BEAMGEN) {
            double eg[2];
            if ((rc = field_double(p, 0, "E", &eg[0])) || (rc = field_double(p, 1, "G", &eg[1])))
                return rc;
            s.E = eg[0];
            s.G = eg[1];
            s.has_EG = 1;
        } else {
            return FAIL(p, FX_EPARSE, "*%s: unexpected data line %d", p->kw, line + 1);
        }
        line++;
    }
    if (got < 0) return (fx_code)got;
    if (kw == SEC_BEAMGEN && !*s.mat && !s.has_EG)
        return FAIL_KW(p, FX_EPARSE, "*BEAM GENERAL SECTION: expected MATERIAL= or a third "
                       "data line 'E, G'");
    if ((kw == SEC_BEAM || kw == SEC_BEAMGEN) && s.shape == SH_BOX && s.nd == 6 &&
        (rc = open_box(p, s.d)))
        return rc;
    /* Walls that differ on opposite sides move the centroid off the node
     * line (the box's centre): bending and axial load would couple there,
     * and beam offsets are not in the element library. */
    if ((kw == SEC_BEAM || kw == SEC_BEAMGEN) && s.shape == SH_BOX && s.nd == 6 &&
        (s.d[2] != s.d[4] || s.d[3] != s.d[5]))
        return FAIL_KW(p, FX_EUNSUP, "*%s, SECTION=BOX: walls t1 = %g, t3 = %g and t2 = %g, "
                       "t4 = %g: opposite walls that differ put the centroid off the node "
                       "line (the box's centre); beam offsets are not supported", p->kw,
                       s.d[2], s.d[4], s.d[3], s.d[5]);
    if (GROW(p, p->secs, p->capsecs, p->nsecs + 1)) return fx_ctx_code(p->ctx);
    p->secs[p->nsecs++] = s;
    return FX_OK;
}

/* Adds one single-point constraint of components first..last to the nodes
 * in p->ids. */
static fx_code kw_boundary(inp *p)
{
    static const struct { const char *name; unsigned mask; } types[] = {
        {"ENCASTRE", 0x3F}, {"PINNED", 0x07}, {"XSYMM", 0x31}, {"YSYMM", 0x2A},
        {"ZSYMM", 0x1C},    {"XASYMM", 0x0E}, {"YASYMM", 0x15}, {"ZASYMM", 0x23},
    };
    const char *v;
    fx_code rc = get_param(p, "OP", 0, &v);
    if (rc) return rc;
    const int step = p->in_step ? (int)p->nsteps : 0;
    if (v && strcasecmp(v, "MOD")) {
        if (strcasecmp(v, "NEW"))
            return FAIL_KW(p, FX_EPARSE, "*BOUNDARY, OP=%s: expected OP=MOD or OP=NEW", v);
        if (GROW(p, p->resets, p->capresets, p->nresets + 1)) return fx_ctx_code(p->ctx);
        p->resets[p->nresets++] = (inp_reset){step, p->nbcs};
    }
    find_param(p, "AMPLITUDE");    /* a fixed DOF has no time history here */
    int got;
    while ((got = data_line(p)) == 1) {
        p->nids = 0;
        if (!nonempty(p, 0))
            return FAIL(p, FX_EPARSE, "*BOUNDARY: expected 'node or set, first dof[, last "
                        "dof[, value]]'");
        if ((rc = field_nodes(p, 0, "node"))) return rc;
        unsigned mask = 0;
        long a, b;
        double val = 0.0;
        if (nonempty(p, 1) && !fx_parse_long(p->tok[1], &a)) {
            for (size_t k = 0; k < sizeof types / sizeof types[0]; k++)
                if (!strcasecmp(p->tok[1], types[k].name)) mask = types[k].mask;
            if (!mask)
                return FAIL(p, FX_EPARSE, "*BOUNDARY: '%.40s' is neither a DOF number nor "
                            "ENCASTRE, PINNED, XSYMM, YSYMM, ZSYMM, XASYMM, YASYMM, ZASYMM",
                            p->tok[1]);
            if ((rc = no_more_fields(p, 2, "'node, TYPE'"))) return rc;
        } else {
            if ((rc = field_long(p, 1, "first dof", &a))) return rc;
            b = a;
            if (nonempty(p, 2) && (rc = field_long(p, 2, "last dof", &b))) return rc;
            if ((rc = field_double_or(p, 3, "value", 0.0, &val))) return rc;
            if ((rc = no_more_fields(p, 4, "'node, first dof, last dof, value'"))) return rc;
            if (a < 1 || b < a || b > 6)
                return FAIL(p, FX_EPARSE, "*BOUNDARY: expected 1 <= first dof <= last dof "
                            "<= 6, got %ld, %ld", a, b);
            /* A prescribed value fixes the DOF: modes do not depend on it;
             * it is a preload for a perturbation step (apply_preload). */
            for (long c = a; c <= b; c++) mask |= FE_DOF_BIT(c);
        }
        if (GROW(p, p->bcs, p->capbcs, p->nbcs + p->nids)) return fx_ctx_code(p->ctx);
        for (size_t i = 0; i < p->nids; i++)
            p->bcs[p->nbcs++] = (inp_bc){p->ids[i], mask, val, step, p->file, p->lineno};
    }
    return got < 0 ? (fx_code)got : FX_OK;
}

/* The point elements of an ELSET= parameter, all of family fam. */
static fx_code point_set(inp *p, int fam, const char *famname, const inp_elset **out)
{
    char name[INP_NAMELEN];
    fx_code rc = get_name(p, "ELSET", 1, name, sizeof name);
    if (rc) return rc;
    const inp_elset *s = find_elset(p, name);
    if (!s) return FAIL_KW(p, FX_EPARSE, "*%s: element set '%s' is not defined", p->kw, name);
    for (size_t i = 0; i < s->n; i++) {
        long k = fx_idmap_get(p->ptmap, s->ids[i]);
        if (k < 0 || p->pt[k].fam != fam)
            return FAIL_KW(p, FX_EPARSE, "*%s: element %ld of set '%s' is not of type %s",
                           p->kw, s->ids[i], name, famname);
    }
    *out = s;
    return FX_OK;
}

static fx_code kw_mass(inp *p, int rotary)
{
    const inp_elset *s;
    fx_code rc = point_set(p, rotary ? FAM_ROTI : FAM_MASS, rotary ? "ROTARYI" : "MASS", &s);
    if (rc) return rc;
    int got = data_line(p), n;
    if (got < 0) return (fx_code)got;
    if (got == 0)
        return FAIL_KW(p, FX_EPARSE, "*%s: expected a data line (%s)", p->kw,
                       rotary ? "I11, I22, I33, I12, I13, I23" : "mass");
    double v[6] = {0};
    if ((rc = line_numbers(p, v, rotary ? 6 : 1, &n, rotary ? "inertia" : "mass"))) return rc;
    if (n == 0) return FAIL(p, FX_EPARSE, "*%s: the data line is empty", p->kw);
    if (!(v[0] >= 0) || (rotary && !(v[1] >= 0 && v[2] >= 0)))
        return FAIL(p, FX_EPARSE, "*%s: negative %s", p->kw, rotary ? "moment of inertia"
                                                                   : "mass");
    for (size_t i = 0; i < s->n; i++) {
        const inp_point *pt = &p->pt[fx_idmap_get(p->ptmap, s->ids[i])];
        if (fe_model_add_point_mass(p->m, pt->n1, rotary ? 0.0 : v[0], rotary ? v : NULL,
                                    p->ctx))
            return fx_ctx_code(p->ctx);
    }
    if ((got = data_line(p)) == 1) return FAIL(p, FX_EPARSE, "*%s: one data line expected",
                                               p->kw);
    return got < 0 ? (fx_code)got : FX_OK;
}

static int blank_fields(const inp *p)
{
    for (size_t k = 0; k < p->ntok; k++)
        if (p->tok[k][0]) return 0;
    return 1;
}

/* *DASHPOT of DASHPOTA elements: the damping constant has no place in K
 * and M (the elements are named in the warning of ignored data). */
static fx_code kw_dashpot(inp *p)
{
    const inp_elset *s;
    fx_code rc = point_set(p, FAM_DASHPOT, "DASHPOTA", &s);
    if (rc) return rc;
    for (int i = 0; i < p->npar; i++) p->par[i].used = 1;
    int got, n = 0;
    while ((got = data_line(p)) == 1) n++;
    if (got < 0) return (fx_code)got;
    if (n == 0) return FAIL_KW(p, FX_EPARSE, "*DASHPOT: expected a data line with the "
                               "damping constant");
    return FX_OK;
}

static fx_code kw_spring(inp *p)
{
    char name[INP_NAMELEN];
    fx_code rc = get_name(p, "ELSET", 1, name, sizeof name);
    if (rc) return rc;
    if (find_param(p, "NONLINEAR") || find_param(p, "ORIENTATION"))
        return FAIL_KW(p, FX_EUNSUP, "*SPRING: NONLINEAR and ORIENTATION are not supported");
    const inp_elset *s = find_elset(p, name);
    if (!s || s->n == 0)
        return FAIL_KW(p, FX_EPARSE, "*SPRING: element set '%s' is not defined", name);
    const long k0 = fx_idmap_get(p->ptmap, s->ids[0]);
    const int fam = k0 >= 0 ? p->pt[k0].fam : -1;
    if (fam != FAM_SPRING1 && fam != FAM_SPRING2 && fam != FAM_SPRINGA)
        return FAIL_KW(p, FX_EPARSE, "*SPRING: element %ld of set '%s' is not of type "
                       "SPRING1, SPRING2 or SPRINGA", s->ids[0], name);
    for (size_t i = 1; i < s->n; i++) {
        long k = fx_idmap_get(p->ptmap, s->ids[i]);
        if (k < 0 || p->pt[k].fam != fam)
            return FAIL_KW(p, FX_EPARSE, "*SPRING: set '%s' mixes element types (element "
                           "%ld)", name, s->ids[i]);
    }
    long c[2] = {0, 0};
    double k = 0;
    int got;
    /* SPRINGA: no DOF line (CalculiX's is blank; a line of empty fields is
     * skipped too), then the stiffness. */
    for (int line = fam == FAM_SPRINGA; line < 2; line++) {
        if ((got = data_line(p)) == 1 && fam == FAM_SPRINGA && blank_fields(p))
            got = data_line(p);
        if (got != 1) {
            if (got < 0) return (fx_code)got;
            if (fam == FAM_SPRINGA)
                return FAIL_KW(p, FX_EPARSE, "*SPRING: expected a data line with the "
                               "stiffness of the SPRINGA elements");
            return FAIL_KW(p, FX_EPARSE, "*SPRING: expected two data lines: the DOF%s, "
                           "then the stiffness", fam == FAM_SPRING2 ? "s" : "");
        }
        if (line == 0) {
            for (int j = 0; j < (fam == FAM_SPRING2 ? 2 : 1); j++) {
                if ((rc = field_long(p, (size_t)j, "dof", &c[j]))) return rc;
                if (c[j] < 1 || c[j] > 6)
                    return FAIL(p, FX_EPARSE, "*SPRING: dof %ld is not 1..6", c[j]);
            }
            if ((rc = no_more_fields(p, fam == FAM_SPRING2 ? 2 : 1, "the DOF number(s)")))
                return rc;
        } else {
            if ((rc = field_double(p, 0, "stiffness", &k))) return rc;
            if ((rc = no_more_fields(p, 1, "one stiffness (linear springs only)"))) return rc;
        }
    }
    for (size_t i = 0; i < s->n; i++) {
        const inp_point *pt = &p->pt[fx_idmap_get(p->ptmap, s->ids[i])];
        if (fe_model_add_spring(p->m, pt->n1, (int)c[0], pt->n2, (int)c[1], k, p->ctx))
            return fx_ctx_code(p->ctx);
    }
    if ((got = data_line(p)) == 1)
        return FAIL(p, FX_EPARSE, "*SPRING: %s data line%s expected", fam == FAM_SPRINGA ?
                    "one" : "two", fam == FAM_SPRINGA ? "" : "s");
    return got < 0 ? (fx_code)got : FX_OK;
}

static fx_code kw_rigid_body(inp *p)
{
    const char *v;
    char nset[INP_NAMELEN], elset[INP_NAMELEN];
    long ref;
    fx_code rc;
    if ((rc = get_param(p, "REF NODE", 1, &v)) || (rc = ref_node(p, v, "REF NODE", &ref)) ||
        (rc = get_name(p, "NSET", 0, nset, sizeof nset)) ||
        (rc = get_name(p, "ELSET", 0, elset, sizeof elset)))
        return rc;
    if (!*nset == !*elset)
        return FAIL_KW(p, FX_EPARSE, "*RIGID BODY: expected one of NSET= or ELSET=");
    p->nids = 0;
    if (*nset) {
        size_t n;
        const long *ids = fe_model_nset(p->m, nset, &n);
        if (!ids) return FAIL_KW(p, FX_EPARSE, "*RIGID BODY: node set '%s' is not defined", nset);
        for (size_t i = 0; i < n; i++)
            if (ids[i] != ref && push_id(p, ids[i])) return fx_ctx_code(p->ctx);
    } else {
        const inp_elset *s = find_elset(p, elset);
        if (!s) return FAIL_KW(p, FX_EPARSE, "*RIGID BODY: element set '%s' is not defined",
                               elset);
        for (size_t i = 0; i < s->n; i++) {
            long e = fe_model_element_index(p->m, s->ids[i]);
            if (e < 0) continue;
            fe_element_view ev;
            fe_model_element(p->m, (size_t)e, &ev);
            for (int a = 0; a < ev.nnodes; a++)
                if (ev.nodes[a] != ref && push_id(p, ev.nodes[a])) return fx_ctx_code(p->ctx);
        }
    }
    if (fe_model_add_rbe2(p->m, ref, FE_DOFS_ALL, p->ids, p->nids, p->ctx))
        return fx_ctx_code(p->ctx);
    int got = data_line(p);
    if (got == 1) return FAIL(p, FX_EPARSE, "*RIGID BODY takes no data lines");
    return got < 0 ? (fx_code)got : FX_OK;
}

static fx_code kw_kinematic(inp *p)
{
    const char *v;
    long ref;
    fx_code rc;
    if ((rc = get_param(p, "REF NODE", 1, &v)) || (rc = ref_node(p, v, "REF NODE", &ref)))
        return rc;
    /* Lines with the same DOF range become one RBE2. */
    unsigned masks[64];
    size_t nmask = 0;
    p->nids = 0;
    int got;
    size_t start = 0;
    while ((got = data_line(p)) == 1) {
        long a, b;
        start = p->nids;
        if ((rc = field_nodes(p, 0, "node")) || (rc = field_long(p, 1, "first dof", &a)))
            return rc;
        b = a;
        if (nonempty(p, 2) && (rc = field_long(p, 2, "last dof", &b))) return rc;
        if ((rc = no_more_fields(p, 3, "'node or set, first dof[, last dof]'"))) return rc;
        if (a < 1 || b < a || b > 6)
            return FAIL(p, FX_EPARSE, "*KINEMATIC COUPLING: expected 1 <= first dof <= "
                        "last dof <= 6, got %ld, %ld", a, b);
        unsigned mask = 0;
        for (long c = a; c <= b; c++) mask |= FE_DOF_BIT(c);
        size_t mi = 0;
        while (mi < nmask && masks[mi] != mask) mi++;
        if (mi == nmask) {
            if (nmask == 64)
                return FAIL(p, FX_EPARSE, "*KINEMATIC COUPLING: too many DOF ranges");
            masks[nmask++] = mask;
        }
        /* p->wts[i] holds the DOF range of collected node i. */
        if (GROW(p, p->wts, p->capwts, p->nids)) return fx_ctx_code(p->ctx);
        for (size_t i = start; i < p->nids; i++) p->wts[i] = (double)mi;
    }
    if (got < 0) return (fx_code)got;
    if (p->nids == 0)
        return FAIL_KW(p, FX_EPARSE, "*KINEMATIC COUPLING: expected data lines 'node or "
                       "set, first dof[, last dof]'");
    /* Group in place: one pass per mask over the collected nodes. */
    long *grp = NULL;
    size_t capgrp = 0;
    for (size_t mi = 0; mi < nmask; mi++) {
        size_t n = 0;
        for (size_t i = 0; i < p->nids; i++)
            if (p->wts[i] == (double)mi && p->ids[i] != ref) {
                if (GROW(p, grp, capgrp, n + 1)) {
                    free(grp);
                    return fx_ctx_code(p->ctx);
                }
                grp[n++] = p->ids[i];
            }
        if (n && fe_model_add_rbe2(p->m, ref, masks[mi], grp, n, p->ctx)) {
            free(grp);
            return fx_ctx_code(p->ctx);
        }
    }
    free(grp);
    return FX_OK;
}

static fx_code kw_distributing(inp *p)
{
    const char *v;
    long ref = 0;
    fx_code rc;
    char elset[INP_NAMELEN];
    if ((rc = get_name(p, "ELSET", 0, elset, sizeof elset)) ||
        (rc = get_param(p, "REF NODE", 0, &v)))
        return rc;
    if (*elset) {   /* CalculiX: the set holds one DCOUP3D element at the reference */
        const inp_elset *s;
        if ((rc = point_set(p, FAM_DCOUP, "DCOUP3D", &s))) return rc;
        if (s->n != 1)
            return FAIL_KW(p, FX_EPARSE, "*DISTRIBUTING COUPLING: set '%s' must hold one "
                           "DCOUP3D element, it holds %zu", elset, s->n);
        ref = p->pt[fx_idmap_get(p->ptmap, s->ids[0])].n1;
    } else if (v) {
        if ((rc = ref_node(p, v, "REF NODE", &ref))) return rc;
    } else {
        return FAIL_KW(p, FX_EPARSE, "*DISTRIBUTING COUPLING: expected ELSET= (a DCOUP3D "
                       "element) or REF NODE=");
    }
    p->nids = 0;
    int got;
    while ((got = data_line(p)) == 1) {
        size_t start = p->nids;
        double w;
        if ((rc = field_nodes(p, 0, "node")) || (rc = field_double_or(p, 1, "weight", 1.0, &w)))
            return rc;
        if ((rc = no_more_fields(p, 2, "'node or set, weight'"))) return rc;
        if (!(w > 0))
            return FAIL(p, FX_EPARSE, "*DISTRIBUTING COUPLING: weight %g is not positive", w);
        if (GROW(p, p->wts, p->capwts, p->nids)) return fx_ctx_code(p->ctx);
        for (size_t i = start; i < p->nids; i++) p->wts[i] = w;
    }
    if (got < 0) return (fx_code)got;
    if (p->nids == 0)
        return FAIL_KW(p, FX_EPARSE, "*DISTRIBUTING COUPLING: expected data lines 'node or "
                       "set, weight'");
    for (size_t i = 0; i < p->nids; i++)
        if (p->ids[i] == ref)
            return FAIL_KW(p, FX_EPARSE, "*DISTRIBUTING COUPLING: the reference node %ld is "
                           "also a coupling node", ref);
    if (fe_model_add_rbe3(p->m, ref, FE_DOFS_ALL, p->ids, p->wts, p->nids, p->ctx))
        return fx_ctx_code(p->ctx);
    return FX_OK;
}

static fx_code kw_include(inp *p)
{
    const char *v;
    fx_code rc = get_param(p, "INPUT", 1, &v);
    if (rc) return rc;
    if (p->pending)
        return FAIL_KW(p, FX_EPARSE, "*INCLUDE: the keyword line ends with ','");
    /* Relative to the including file's folder; the included lines are read
     * next, then the rest of the including file. */
    char path[4096];
    const char *inc = p->files[p->kwfile];
    const char *slash = strrchr(inc, '/');
    int n;
    if (v[0] == '/' || !slash)
        n = snprintf(path, sizeof path, "%s", v);
    else
        n = snprintf(path, sizeof path, "%.*s/%s", (int)(slash - inc), inc, v);
    if (n < 0 || (size_t)n >= sizeof path)
        return FAIL_KW(p, FX_EPARSE, "*INCLUDE: the file name is too long");
    return push_file(p, path);
}

/* *EQUATION: per equation a line with the number of terms N, then N terms
 * 'node, dof, coefficient', up to four a line (CalculiX writes four). */
static fx_code kw_equation(inp *p)
{
    long *nodes = NULL;
    int *comps = NULL;
    double *coefs = NULL;
    size_t cap[3] = {0, 0, 0}, neq = 0;
    fx_code rc = FX_OK;
    int got;
    while (!rc && (got = data_line(p)) == 1) {
        long n;
        if ((rc = field_long(p, 0, "number of terms", &n)) ||
            (rc = no_more_fields(p, 1, "the number of terms")))
            break;
        if (n < 2 || n > 1000000) {
            rc = FAIL(p, FX_EPARSE, "*EQUATION: expected at least 2 terms, got %ld", n);
            break;
        }
        if (GROW(p, nodes, cap[0], (size_t)n) || GROW(p, comps, cap[1], (size_t)n) ||
            GROW(p, coefs, cap[2], (size_t)n)) {
            rc = fx_ctx_code(p->ctx);
            break;
        }
        size_t have = 0;
        while (!rc && have < (size_t)n) {
            if ((got = data_line(p)) != 1) {
                rc = got < 0 ? (fx_code)got
                             : FAIL_KW(p, FX_EPARSE, "*EQUATION: expected %ld terms 'node, "
                                       "dof, coefficient', got %zu", n, have);
                break;
            }
            size_t nt = p->ntok;
            if (nt && !p->tok[nt - 1][0]) nt--;          /* a trailing comma */
            if (nt == 0 || nt % 3 || have + nt / 3 > (size_t)n) {
                rc = FAIL(p, FX_EPARSE, "*EQUATION: expected terms 'node, dof, "
                          "coefficient' (%zu of %ld left), got %zu fields", (size_t)n - have,
                          n, nt);
                break;
            }
            for (size_t k = 0; k < nt && !rc; k += 3, have++) {
                long c;
                p->nids = 0;
                if ((rc = field_nodes(p, k, "node")) || (rc = field_long(p, k + 1, "dof", &c)) ||
                    (rc = field_double(p, k + 2, "coefficient", &coefs[have])))
                    break;
                if (p->nids != 1)
                    rc = FAIL(p, FX_EUNSUP, "*EQUATION: field %zu names %zu nodes; equations "
                              "between node sets are not supported", k + 1, p->nids);
                else if (c < 1 || c > 6)
                    rc = FAIL(p, FX_EPARSE, "*EQUATION: dof %ld: expected 1..6 (UX .. RZ)", c);
                else if (have == 0 && coefs[0] == 0)
                    rc = FAIL(p, FX_EPARSE, "*EQUATION: the first term's coefficient (of "
                              "the dependent DOF) is 0");
                nodes[have] = p->ids[0];
                comps[have] = (int)c;
                if (!rc && GROW(p, p->eqn, p->capeqn, p->neqn + 1)) rc = fx_ctx_code(p->ctx);
                if (!rc) p->eqn[p->neqn++] = (inp_eqnode){p->ids[0], p->file, p->lineno};
            }
        }
        if (!rc && fe_model_add_equation(p->m, (size_t)n, nodes, comps, coefs, p->ctx))
            rc = FX_PREFIX_IN(p->ctx, FX_EPARSE, p->files[p->file], p->lineno, "*EQUATION");
        neq++;
    }
    free(nodes);
    free(comps);
    free(coefs);
    if (rc) return rc;
    if (got < 0) return (fx_code)got;
    if (neq == 0)
        return FAIL_KW(p, FX_EPARSE, "*EQUATION: expected the number of terms, then the "
                       "terms 'node, dof, coefficient'");
    return FX_OK;
}

/* *NODAL THICKNESS: 'node or set, thickness[, second thickness]' (the
 * second is a beam's: not used). */
static fx_code kw_nodal_thickness(inp *p)
{
    int got, n = 0;
    fx_code rc;
    if (!p->nodal_t_line) {
        p->nodal_t_file = p->kwfile;
        p->nodal_t_line = p->kwline;
    }
    while ((got = data_line(p)) == 1) {
        p->nids = 0;
        double t, t2;
        if ((rc = field_nodes(p, 0, "node")) || (rc = field_double(p, 1, "thickness", &t)) ||
            (rc = field_double_or(p, 2, "second thickness", 0.0, &t2)) ||
            (rc = no_more_fields(p, 3, "'node or set, thickness[, thickness 2]'")))
            return rc;
        if (!(t > 0))
            return FAIL(p, FX_EPARSE, "*NODAL THICKNESS: thickness %g is not positive", t);
        for (size_t i = 0; i < p->nids; i++)
            if (fe_model_set_node_thickness(p->m, p->ids[i], t, p->ctx))
                return fx_ctx_code(p->ctx);
        n++;
    }
    if (got < 0) return (fx_code)got;
    if (n == 0)
        return FAIL_KW(p, FX_EPARSE, "*NODAL THICKNESS: expected data lines 'node or set, "
                       "thickness'");
    return FX_OK;
}

static fx_code skip_data(inp *p)
{
    int got;
    while ((got = data_line(p)) == 1) {}
    return got < 0 ? (fx_code)got : FX_OK;
}

/* ---- steps ----------------------------------------------------------------- */
static const char *const procedures[] = {
    "STATIC", "FREQUENCY", "BUCKLE", "DYNAMIC", "MODAL DYNAMIC", "STEADY STATE DYNAMICS",
    "COMPLEX FREQUENCY", "HEAT TRANSFER", "COUPLED TEMPERATURE-DISPLACEMENT",
    "UNCOUPLED TEMPERATURE-DISPLACEMENT", "VISCO", "GREEN", "SENSITIVITY",
    "ELECTROMAGNETICS", "CFD", "SUBSTRUCTURE GENERATE", "NO ANALYSIS",
};

/* Loads: they do not enter K and M, but make a static step a preload. */
static const char *const loads[] = {
    "CLOAD", "DLOAD", "DSLOAD", "TEMPERATURE", "CFLUX", "DFLUX", "FILM", "RADIATE",
};

/* Keywords that would change the model if they were skipped, with why. */
static const struct { const char *name, *why; int step_data; } refused_kw[] = {
    {"TIE", "tied surfaces are not supported (the parts would be read unconnected)", 0},
    {"MPC", "nonlinear multi-point constraints are not supported (use *EQUATION, "
     "*RIGID BODY or couplings)", 0},
    {"COUPLING", "surface-based couplings are not supported (use *KINEMATIC COUPLING, "
     "*DISTRIBUTING COUPLING or *RIGID BODY with node sets)", 0},
    {"GAP", "gap elements are not supported", 0},
    {"USER ELEMENT", "user elements are not supported", 0},
    {"USER MATERIAL", "only linear elastic materials are supported", 0},
    {"HYPERELASTIC", "only linear elastic materials are supported", 0},
    {"HYPERFOAM", "only linear elastic materials are supported", 0},
    {"DEFORMATION PLASTICITY", "only linear elastic materials are supported (*ELASTIC)", 0},
    {"MODEL CHANGE", "removing or adding elements in a step is not supported", 1},
    {"CHANGE MATERIAL", "changing the model in a step is not supported", 1},
    {"CHANGE SOLID SECTION", "changing the model in a step is not supported", 1},
    {"CHANGE PLASTIC", "changing the model in a step is not supported", 1},
    {"PRE-TENSION SECTION", "pre-tension (a preload) is not supported", 0},
    {"SUBMODEL", "submodels are not supported", 0},
    {"NORMAL", "given shell normals are not supported", 0},
    {"FLUID SECTION", "fluid elements are not supported", 0},
};

/* Keywords that cannot change K and M: output requests, amplitudes,
 * damping of the dynamics steps, surfaces (used only by refused or inactive
 * keywords). */
static const char *const harmless[] = {
    "NODE PRINT", "EL PRINT", "NODE FILE", "EL FILE", "CONTACT PRINT", "CONTACT FILE",
    "SECTION PRINT", "ENERGY PRINT", "FACE PRINT", "NODE OUTPUT", "ELEMENT OUTPUT", "OUTPUT",
    "CONTACT OUTPUT", "FILE FORMAT", "AMPLITUDE", "TIME POINTS", "MODAL DAMPING",
    "SURFACE INTERACTION", "SURFACE BEHAVIOR", "FRICTION",
    "DISTRIBUTION", "PHYSICAL CONSTANTS", "VALUES AT INFINITY", "RESTART", "PREPRINT",
    "SOLVER CONTROL", "CONTROLS", "BASE MOTION", "SELECT EIGENMODES", "DESIGN VARIABLES",
    "OBJECTIVE", "CONSTRAINT", "INITIAL CONDITIONS",
};

/* Material data that a linear analysis does not use: one warning. */
static const char *const nonelastic[] = {
    "PLASTIC", "EXPANSION", "CONDUCTIVITY", "SPECIFIC HEAT", "CREEP", "CYCLIC HARDENING",
    "DAMPING", "ELECTRICAL CONDUCTIVITY", "MAGNETIC PERMEABILITY", "FLUID CONSTANTS",
    "DEPVAR",
};

static int kw_in(const char *kw, const char *const *list, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (same_name(kw, list[i])) return 1;
    return 0;
}
#define KW_IN(kw, list) kw_in((kw), (list), sizeof (list) / sizeof (list)[0])

static void mark_all_used(inp *p)
{
    for (int i = 0; i < p->npar; i++) p->par[i].used = 1;
}

static fx_code kw_step(inp *p)
{
    if (p->in_step)
        return FAIL_KW(p, FX_EPARSE, "*STEP: the step of %s:%ld has no *END STEP",
                       p->files[p->steps[p->nsteps - 1].file], p->steps[p->nsteps - 1].line);
    if (GROW(p, p->steps, p->capsteps, p->nsteps + 1)) return fx_ctx_code(p->ctx);
    inp_step *st = &p->steps[p->nsteps++];
    memset(st, 0, sizeof *st);
    st->file = p->kwfile;
    st->line = p->kwline;
    const inp_param *nl = find_param(p, "NLGEOM");
    st->nlgeom = nl && !(nl->value && !strcasecmp(nl->value, "NO"));
    st->perturbation = find_param(p, "PERTURBATION") != NULL;
    mark_all_used(p);   /* INC=, AMPLITUDE=...: increments, not the model */
    p->in_step = 1;
    return skip_data(p);
}

static fx_code kw_end_step(inp *p)
{
    if (!p->in_step) return FAIL_KW(p, FX_EPARSE, "*END STEP without a *STEP");
    p->in_step = 0;
    return skip_data(p);
}

static fx_code kw_procedure(inp *p)
{
    if (!p->in_step) return FAIL_KW(p, FX_EPARSE, "*%s outside a *STEP", p->kw);
    inp_step *st = &p->steps[p->nsteps - 1];
    if (st->proc[0])
        return FAIL_KW(p, FX_EPARSE, "*%s: the step of line %ld already is a *%s", p->kw,
                       st->line, st->proc);
    for (size_t i = 0; i < sizeof procedures / sizeof procedures[0]; i++)
        if (same_name(p->kw, procedures[i])) snprintf(st->proc, sizeof st->proc, "%s",
                                                      procedures[i]);
    st->proc_file = p->kwfile;
    st->proc_line = p->kwline;
    mark_all_used(p);   /* solver and output choices */
    return skip_data(p);
}

/* The first load of the current step that cannot be a preload. */
static void note_load(inp *p, const char *what, int file, long line)
{
    inp_step *st = &p->steps[p->nsteps - 1];
    if (st->load_line) return;
    st->load_file = file;
    st->load_line = line;
    snprintf(st->load, sizeof st->load, "%s", what);
}

/* OP=MOD (default) or OP=NEW of *CLOAD and *DLOAD (*fresh: NEW), and the
 * parameters that make a load something other than its value at the end
 * of a static step (noted as loads that cannot be a preload). */
static fx_code load_params(inp *p, int *fresh)
{
    const char *v;
    fx_code rc = get_param(p, "OP", 0, &v);
    if (rc) return rc;
    if (v && strcasecmp(v, "MOD") && strcasecmp(v, "NEW"))
        return FAIL_KW(p, FX_EPARSE, "*%s, OP=%s: expected OP=MOD or OP=NEW", p->kw, v);
    *fresh = v && !strcasecmp(v, "NEW");
    for (int i = 0; i < p->npar; i++) {
        if (p->par[i].used) continue;
        char what[128];
        snprintf(what, sizeof what, "*%s, %.40s", p->kw, p->par[i].name);
        note_load(p, what, p->kwfile, p->kwline);
        p->par[i].used = 1;
    }
    return FX_OK;
}

/* *CLOAD in a step: 'node or set, dof, value' lines; a later line for the
 * same node and DOF replaces the value (CalculiX's OP=MOD). */
static fx_code kw_cload(inp *p)
{
    int fresh, got;
    fx_code rc = load_params(p, &fresh);
    if (rc) return rc;
    if (fresh) {
        p->ncloads = 0;
        fx_idmap_destroy(&p->cload_of);
    }
    if (!p->cload_of && fx_idmap_create(&p->cload_of, 64, p->ctx)) return fx_ctx_code(p->ctx);
    while ((got = data_line(p)) == 1) {
        p->nids = 0;
        long c;
        double v, im = 0;
        if (!nonempty(p, 0))
            return FAIL(p, FX_EPARSE, "*CLOAD: expected 'node or set, dof, value'");
        if ((rc = field_nodes(p, 0, "node")) || (rc = field_long(p, 1, "dof", &c)) ||
            (rc = field_double(p, 2, "value", &v)) ||
            (rc = field_double_or(p, 3, "imaginary part", 0.0, &im)) ||
            (rc = no_more_fields(p, 4, "'node or set, dof, value[, imaginary part]'")))
            return rc;
        if (im != 0) {        /* a harmonic load's phase: not a static one */
            note_load(p, "*CLOAD with an imaginary part", p->file, p->lineno);
            continue;
        }
        if (c == 0 || c == 11) {       /* temperature, heat flux */
            char what[72];
            snprintf(what, sizeof what, "*CLOAD on DOF %ld", c);
            note_load(p, what, p->file, p->lineno);
            continue;
        }
        if (c < 1 || c > 6)
            return FAIL(p, FX_EPARSE, "*CLOAD: expected a DOF 1..6 (forces 1-3, moments "
                        "4-6), got %ld", c);
        if (GROW(p, p->cloads, p->capcloads, p->ncloads + p->nids)) return fx_ctx_code(p->ctx);
        for (size_t i = 0; i < p->nids; i++) {
            const inp_cload cl = {p->ids[i], (int)c, v, (int)p->nsteps, p->file, p->lineno};
            const long key = p->ids[i] * 8 + c, at = fx_idmap_get(p->cload_of, key);
            if (at >= 0) {
                p->cloads[at] = cl;
                continue;
            }
            if (fx_idmap_put(p->cload_of, key, (long)p->ncloads, p->ctx))
                return fx_ctx_code(p->ctx);
            p->cloads[p->ncloads++] = cl;
        }
    }
    return got < 0 ? (fx_code)got : FX_OK;
}

/* *DLOAD in a step: 'set, GRAV, g, nx, ny, nz' and 'set, CENTRIF, omega^2,
 * point, axis' on element sets; other load types are noted (they cannot be
 * a preload here). */
static fx_code kw_dload(inp *p)
{
    int fresh, got;
    fx_code rc = load_params(p, &fresh);
    if (rc) return rc;
    if (fresh) p->ndloads = 0;
    while ((got = data_line(p)) == 1) {
        if (!nonempty(p, 0) || !nonempty(p, 1))
            return FAIL(p, FX_EPARSE, "*DLOAD: expected 'element set, load type, values'");
        char type[24], what[72];
        snprintf(type, sizeof type, "%s", p->tok[1]);
        upcase(type);
        const int grav = !strcmp(type, "GRAV"), centrif = !strcmp(type, "CENTRIF");
        long id;
        if (!grav && !centrif) {
            snprintf(what, sizeof what, "*DLOAD %.20s", type);
            note_load(p, what, p->file, p->lineno);
            continue;
        }
        if (fx_parse_long(p->tok[0], &id)) {
            snprintf(what, sizeof what, "*DLOAD %s on element %ld (not a set)", type, id);
            note_load(p, what, p->file, p->lineno);
            continue;
        }
        inp_dload d = {.kind = centrif ? FE_BODY_CENTRIF : FE_BODY_GRAV,
                       .step = (int)p->nsteps, .file = p->file, .line = p->lineno};
        if (strlen(p->tok[0]) >= sizeof d.elset)
            return FAIL(p, FX_EPARSE, "*DLOAD: element set name of %zu characters (at most "
                        "%zu)", strlen(p->tok[0]), sizeof d.elset - 1);
        snprintf(d.elset, sizeof d.elset, "%s", p->tok[0]);
        upcase(d.elset);
        const inp_elset *set = find_elset(p, d.elset);
        if (!set) return FAIL(p, FX_EPARSE, "*DLOAD: element set '%s' is not defined", d.elset);
        for (size_t i = 0; i < set->n; i++)
            if (fx_idmap_get(p->ptmap, set->ids[i]) >= 0) {
                snprintf(what, sizeof what, "*DLOAD %s on point element %ld", type,
                         set->ids[i]);
                note_load(p, what, p->file, p->lineno);
                break;
            }
        double *v[7] = {&d.value, d.dir, d.dir + 1, d.dir + 2};
        if (centrif) {
            v[1] = d.point, v[2] = d.point + 1, v[3] = d.point + 2;
            v[4] = d.dir, v[5] = d.dir + 1, v[6] = d.dir + 2;
        }
        const int nv = centrif ? 7 : 4;
        static const char *const gname[4] = {"g", "nx", "ny", "nz"};
        static const char *const cname[7] = {"omega^2", "x", "y", "z", "ax", "ay", "az"};
        for (int k = 0; k < nv; k++)
            if ((rc = field_double(p, 2 + (size_t)k, centrif ? cname[k] : gname[k], v[k])))
                return rc;
        if ((rc = no_more_fields(p, 2 + (size_t)nv, centrif ? "'set, CENTRIF, omega^2, x, "
                                 "y, z, ax, ay, az'" : "'set, GRAV, g, nx, ny, nz'")))
            return rc;
        if (d.dir[0] == 0 && d.dir[1] == 0 && d.dir[2] == 0)
            return FAIL(p, FX_EPARSE, "*DLOAD %s: the %s is the zero vector", type,
                        centrif ? "axis" : "direction");
        size_t k = 0;
        while (k < p->ndloads && !(p->dloads[k].kind == d.kind &&
                                   !strcmp(p->dloads[k].elset, d.elset)))
            k++;
        if (k == p->ndloads && GROW(p, p->dloads, p->capdloads, p->ndloads + 1))
            return fx_ctx_code(p->ctx);
        p->dloads[k] = d;
        if (k == p->ndloads) p->ndloads++;
    }
    return got < 0 ? (fx_code)got : FX_OK;
}

static fx_code kw_load(inp *p)
{
    if (p->in_step && !strcmp(p->kw, "TEMPERATURE") && !p->steps[p->nsteps - 1].temp_line) {
        p->steps[p->nsteps - 1].temp_file = p->kwfile;
        p->steps[p->nsteps - 1].temp_line = p->kwline;
    }
    if (p->in_step && !p->steps[p->nsteps - 1].load_line) {
        inp_step *st = &p->steps[p->nsteps - 1];
        st->load_file = p->kwfile;
        st->load_line = p->kwline;
        snprintf(st->load, sizeof st->load, "*%s", p->kw);
    }
    mark_all_used(p);
    return skip_data(p);
}

/* ---- cyclic symmetry -------------------------------------------------------- */
static const inp_surface *find_surface(const inp *p, const char *name)
{
    for (size_t i = 0; i < p->nsurfs; i++)
        if (!strcmp(p->surfs[i].name, name)) return &p->surfs[i];
    return NULL;
}

/* *SURFACE, NAME=, TYPE=NODE: lines 'node or node set[, weight]'; other
 * types (element faces) are kept by name only: contact uses them, and it is
 * inactive or refused. */
static fx_code kw_surface(inp *p)
{
    inp_surface sf = {.node_based = 0};
    const char *type;
    fx_code rc;
    if ((rc = get_name(p, "NAME", 1, sf.name, sizeof sf.name)) ||
        (rc = get_param(p, "TYPE", 0, &type)))
        return rc;
    if (find_surface(p, sf.name))
        return FAIL_KW(p, FX_EPARSE, "*SURFACE: '%s' is defined twice", sf.name);
    sf.node_based = type && !strcasecmp(type, "NODE");
    if (type && !sf.node_based && strcasecmp(type, "ELEMENT"))
        return FAIL_KW(p, FX_EUNSUP, "*SURFACE, TYPE=%s: expected NODE or ELEMENT", type);
    mark_all_used(p);
    if (!sf.node_based) {
        if (GROW(p, p->surfs, p->capsurfs, p->nsurfs + 1)) return fx_ctx_code(p->ctx);
        p->surfs[p->nsurfs++] = sf;
        return skip_data(p);
    }
    p->nids = 0;
    int got;
    while ((got = data_line(p)) == 1) {
        if (!nonempty(p, 0))
            return FAIL(p, FX_EPARSE, "*SURFACE, TYPE=NODE: expected 'node or node set'");
        if ((rc = field_nodes(p, 0, "node")) ||
            (rc = no_more_fields(p, 2, "'node or node set[, weight]'")))
            return rc;
    }
    if (got < 0) return (fx_code)got;
    if (!p->nids)
        return FAIL_KW(p, FX_EPARSE, "*SURFACE, TYPE=NODE: expected data lines 'node or "
                       "node set'");
    sf.ids = malloc(p->nids * sizeof *sf.ids);
    if (!sf.ids || GROW(p, p->surfs, p->capsurfs, p->nsurfs + 1)) {
        free(sf.ids);
        return sf.ids ? fx_ctx_code(p->ctx) : FX_FAIL(p->ctx, FX_ENOMEM, "surface nodes");
    }
    memcpy(sf.ids, p->ids, p->nids * sizeof *sf.ids);
    sf.n = p->nids;
    p->surfs[p->nsurfs++] = sf;
    return FX_OK;
}

/* *TIE, CYCLIC SYMMETRY, NAME=, POSITION TOLERANCE=: one line 'dependent
 * surface, independent surface'. */
static fx_code kw_tie(inp *p)
{
    inp_tie t = {.tol = -1, .file = p->kwfile, .line = p->kwline};
    const char *v;
    fx_code rc;
    if ((rc = get_name(p, "NAME", 0, t.name, sizeof t.name)) ||
        (rc = get_param(p, "POSITION TOLERANCE", 0, &v)))
        return rc;
    if (v && !(parse_real(v, &t.tol) && t.tol >= 0))
        return FAIL_KW(p, FX_EPARSE, "*TIE: POSITION TOLERANCE=%s: expected a number >= 0",
                       v);
    mark_all_used(p);
    int got = data_line(p);
    if (got < 0) return (fx_code)got;
    if (got == 0 || !nonempty(p, 0) || !nonempty(p, 1))
        return FAIL_KW(p, FX_EPARSE, "*TIE, CYCLIC SYMMETRY: expected a data line "
                       "'dependent surface, independent surface'");
    if ((rc = no_more_fields(p, 2, "'dependent surface, independent surface'"))) return rc;
    for (int k = 0; k < 2; k++) {
        char *dst = k ? t.indep : t.dep;
        if (strlen(p->tok[k]) >= INP_NAMELEN)
            return FAIL(p, FX_EPARSE, "*TIE: surface name '%.40s...' is too long", p->tok[k]);
        snprintf(dst, INP_NAMELEN, "%s", p->tok[k]);
        upcase(dst);
    }
    if ((got = data_line(p)) == 1) return FAIL(p, FX_EPARSE, "*TIE: one data line expected");
    if (got < 0) return (fx_code)got;
    if (GROW(p, p->ties, p->capties, p->nties + 1)) return fx_ctx_code(p->ctx);
    p->ties[p->nties++] = t;
    return FX_OK;
}

/* *CYCLIC SYMMETRY MODEL, N=, TIE=: one line, two points on the axis
 * (NGRAPH, ELSET and CHECK choose CalculiX's output: not used). */
static fx_code kw_cyclic_model(inp *p)
{
    inp_cycmodel c = {.file = p->kwfile, .line = p->kwline};
    const char *v;
    long n;
    fx_code rc;
    if ((rc = get_param(p, "N", 1, &v)) || (rc = get_name(p, "TIE", 0, c.tie, sizeof c.tie)))
        return rc;
    if (!fx_parse_long(v, &n) || n < 2 || n > 100000)
        return FAIL_KW(p, FX_EPARSE, "*CYCLIC SYMMETRY MODEL: N=%s: expected the number of "
                       "sectors in 360 degrees, an integer >= 2", v);
    c.nsector = (int)n;
    mark_all_used(p);
    if ((rc = axes_line(p, FE_CSYS_CYL, c.a, c.b))) return rc;
    int got = data_line(p);
    if (got == 1) return FAIL(p, FX_EPARSE, "*CYCLIC SYMMETRY MODEL: one data line expected");
    if (got < 0) return (fx_code)got;
    if (GROW(p, p->cycs, p->capcycs, p->ncycs + 1)) return fx_ctx_code(p->ctx);
    p->cycs[p->ncycs++] = c;
    return FX_OK;
}

static fx_code kw_select_cyclic(inp *p)
{
    if (!p->in_step)
        return FAIL_KW(p, FX_EPARSE, "*SELECT CYCLIC SYMMETRY MODES outside a *STEP");
    inp_step *st = &p->steps[p->nsteps - 1];
    const char *v;
    long nd[2] = {0, 0};
    static const char *const names[2] = {"NMIN", "NMAX"};
    for (int k = 0; k < 2; k++) {
        fx_code rc = get_param(p, names[k], 0, &v);
        if (rc) return rc;
        if (v && (!fx_parse_long(v, &nd[k]) || nd[k] < 0 || nd[k] > 100000))
            return FAIL_KW(p, FX_EPARSE, "*SELECT CYCLIC SYMMETRY MODES: %s=%s: expected a "
                           "nodal diameter >= 0", names[k], v);
        if (!v && k == 1) nd[1] = nd[0];
    }
    if (nd[1] < nd[0])
        return FAIL_KW(p, FX_EPARSE, "*SELECT CYCLIC SYMMETRY MODES: NMAX=%ld is below "
                       "NMIN=%ld", nd[1], nd[0]);
    st->cyc_file = p->kwfile;
    st->cyc_line = p->kwline;
    st->cyc_nmin = (int)nd[0];
    st->cyc_nmax = (int)nd[1];
    return skip_data(p);
}

/* The nodes of a tie's surface (node-based, as CalculiX needs them for
 * cyclic symmetry). */
static fx_code tie_surface(inp *p, const inp_tie *t, const char *name, const inp_surface **out)
{
    *out = find_surface(p, name);
    if (!*out)
        return FAIL_AT(p, t->file, t->line, FX_EPARSE, "*TIE, CYCLIC SYMMETRY: surface '%s' "
                       "is not defined", name);
    if (!(*out)->node_based)
        return FAIL_AT(p, t->file, t->line, FX_EUNSUP, "*TIE, CYCLIC SYMMETRY: surface '%s' "
                       "is made of element faces: not supported (give the nodes, *SURFACE, "
                       "TYPE=NODE)", name);
    return FX_OK;
}

/* (r, z) of x about the axis a + z n. */
static void axis_rz(const double *a, const double *n, const double *x, double *r, double *z)
{
    double zz = 0, rr = 0;
    for (int k = 0; k < 3; k++) zz += (x[k] - a[k]) * n[k];
    for (int k = 0; k < 3; k++) rr += (x[k] - a[k] - zz * n[k]) * (x[k] - a[k] - zz * n[k]);
    *r = sqrt(rr);
    *z = zz;
}

/* Pairs each dependent node with the independent node nearest in (r, z),
 * as CalculiX does; farther than the position tolerance CalculiX
 * interpolates on a triangulation of the independent side: refused. */
static fx_code cyclic_pairs(inp *p, const inp_cycmodel *c, const inp_tie *t, long **pairs,
                            fe__cyclic *cs)
{
    const fe_model *m = p->m;
    const inp_surface *sd, *si;
    fx_code rc;
    if ((rc = tie_surface(p, t, t->dep, &sd)) || (rc = tie_surface(p, t, t->indep, &si)))
        return rc;
    double n[3], len = 0, ext = 0;
    for (int k = 0; k < 3; k++) n[k] = c->b[k] - c->a[k], len += n[k] * n[k];
    for (int k = 0; k < 3; k++) n[k] /= sqrt(len);
    long *pr = malloc(2 * (sd->n ? sd->n : 1) * sizeof *pr);   /* dependent, independent */
    double *rz = malloc(2 * (si->n ? si->n : 1) * sizeof *rz);
    if (!pr || !rz) {
        free(pr);
        free(rz);
        return FX_FAIL(p->ctx, FX_ENOMEM, "cyclic symmetry pairs");
    }
    for (size_t j = 0; j < si->n; j++) {
        axis_rz(c->a, n, m->xyz + 3 * fe_model_node_index(m, si->ids[j]), &rz[2 * j],
                &rz[2 * j + 1]);
        ext = fmax(ext, fmax(rz[2 * j], fabs(rz[2 * j + 1])));
    }
    const double tol = t->tol >= 0 ? t->tol : 1e-6 * ext, phi = 2 * M_PI / c->nsector;
    size_t np = 0;
    for (size_t q = 0; q < sd->n && !rc; q++) {
        const long d = fe_model_node_index(m, sd->ids[q]);
        const double *xd = m->xyz + 3 * d;
        double r, z, best = INFINITY;
        axis_rz(c->a, n, xd, &r, &z);
        size_t bj = 0;
        for (size_t j = 0; j < si->n; j++) {
            const double dist = hypot(r - rz[2 * j], z - rz[2 * j + 1]);
            if (dist < best) best = dist, bj = j;
        }
        if (!si->n) break;
        const long i = fe_model_node_index(m, si->ids[bj]);
        for (size_t k = 0; k < p->nbcs && i != d && !rc; k++)
            if (p->bcs[k].node == sd->ids[q] && (size_t)p->bcs[k].step <= p->applied)
                rc = FAIL_AT(p, p->bcs[k].file, p->bcs[k].line, FX_EUNSUP, "*BOUNDARY: node "
                             "%ld is a dependent node of the cyclic symmetry tie of line %ld: "
                             "boundary conditions there are not supported (CalculiX drops the "
                             "cyclic conditions of the directions they fix)", sd->ids[q],
                             t->line);
        if (rc) break;
        if (i != d && best > tol) {
            rc = FAIL_AT(p, t->file, t->line, FX_EUNSUP, "*TIE, CYCLIC SYMMETRY: dependent "
                         "node %ld lies %.3g from the nearest independent node %ld in (r, z), "
                         "more than the position tolerance %.3g: CalculiX then interpolates "
                         "on a triangulation of the independent side, which is not supported "
                         "(mesh both sides alike)", sd->ids[q], best, si->ids[bj], tol);
            break;
        }
        if (i != d && r > tol) {   /* one sector apart, either way round */
            const double *xi = m->xyz + 3 * i;
            double u[3], w[3], dot = 0, uz = 0, wz = 0;
            for (int k = 0; k < 3; k++) {
                u[k] = xd[k] - c->a[k], w[k] = xi[k] - c->a[k];
                dot += u[k] * w[k], uz += u[k] * n[k], wz += w[k] * n[k];
            }
            const double cn = n[0] * (w[1] * u[2] - w[2] * u[1]) +
                              n[1] * (w[2] * u[0] - w[0] * u[2]) +
                              n[2] * (w[0] * u[1] - w[1] * u[0]);
            const double ang = fabs(atan2(cn, dot - uz * wz));   /* across the axis */
            if (fabs(ang - phi) > 1e-3 * phi + tol / r) {
                rc = FAIL_AT(p, c->file, c->line, FX_EPARSE, "*CYCLIC SYMMETRY MODEL, N=%d: "
                             "dependent node %ld and independent node %ld are %.6g degrees "
                             "apart about the axis, expected 360/N = %.6g", c->nsector,
                             sd->ids[q], si->ids[bj], ang * 180 / M_PI, phi * 180 / M_PI);
                break;
            }
        }
        pr[np] = sd->ids[q];
        pr[sd->n + np++] = si->ids[bj];
    }
    free(rz);
    if (rc) {
        free(pr);
        return rc;
    }
    *pairs = pr;
    cs->dep = pr;
    cs->indep = pr + sd->n;
    cs->npair = np;
    return FX_OK;
}

/* Cyclic symmetry models and ties, resolved for the step t that applies
 * (1-based): its *SELECT CYCLIC SYMMETRY MODES gives the nodal diameter. */
static fx_code apply_cyclic(inp *p, size_t t)
{
    if (!p->ncycs) {
        if (p->nties)
            return FAIL_AT(p, p->ties[0].file, p->ties[0].line, FX_EPARSE, "*TIE, CYCLIC "
                           "SYMMETRY: no *CYCLIC SYMMETRY MODEL uses it");
        return FX_OK;
    }
    const inp_step *st = t ? &p->steps[t - 1] : NULL;
    if (!st || strcmp(st->proc, "FREQUENCY") || !st->cyc_line)
        return FAIL_AT(p, p->cycs[0].file, p->cycs[0].line, FX_EUNSUP, "*CYCLIC SYMMETRY "
                       "MODEL: only *FREQUENCY steps with *SELECT CYCLIC SYMMETRY MODES (the "
                       "nodal diameter) are supported; the step applied%s%s has none",
                       st ? " is a *" : "", st && st->proc[0] ? st->proc : "");
    if (st->cyc_nmax > st->cyc_nmin)
        fx_warn(p->ctx, "%s:%ld: *SELECT CYCLIC SYMMETRY MODES, NMIN=%d, NMAX=%d: only nodal "
                "diameter %d is computed (one per step)", p->files[st->cyc_file], st->cyc_line,
                st->cyc_nmin, st->cyc_nmax, st->cyc_nmin);
    fe__cyclic *cs = calloc(p->ncycs, sizeof *cs);
    long **pairs = calloc(p->ncycs, sizeof *pairs);
    fx_code rc = cs && pairs ? FX_OK : FX_FAIL(p->ctx, FX_ENOMEM, "cyclic symmetry");
    for (size_t k = 0; k < p->ncycs && !rc; k++) {
        const inp_cycmodel *c = &p->cycs[k];
        const inp_tie *tie = NULL;
        for (size_t j = 0; j < p->nties; j++)
            if (*c->tie ? !strcmp(p->ties[j].name, c->tie) : p->nties == 1) tie = &p->ties[j];
        if (!tie) {
            rc = FAIL_AT(p, c->file, c->line, FX_EPARSE, "*CYCLIC SYMMETRY MODEL: %s%s%s",
                         *c->tie ? "no *TIE, CYCLIC SYMMETRY is named " : "expected TIE= ",
                         c->tie, *c->tie ? "" : "(the deck has more or less than one cyclic "
                         "symmetry tie)");
            break;
        }
        if (2 * st->cyc_nmin > c->nsector) {
            rc = FAIL_AT(p, st->cyc_file, st->cyc_line, FX_EPARSE,
                         "*SELECT CYCLIC SYMMETRY MODES: nodal diameter %d exceeds N/2 = %d "
                         "of the model at line %ld", st->cyc_nmin, c->nsector / 2, c->line);
            break;
        }
        cs[k] = (fe__cyclic){.nsector = c->nsector, .nd = st->cyc_nmin};
        memcpy(cs[k].a, c->a, sizeof c->a);
        memcpy(cs[k].b, c->b, sizeof c->b);
        rc = cyclic_pairs(p, c, tie, &pairs[k], &cs[k]);
    }
    const size_t ne0 = fe_model_nelements(p->m);
    if (!rc && (rc = fe__model_cyclic(p->m, cs, p->ncycs, p->ctx)))
        rc = FX_PREFIX_IN(p->ctx, rc, p->files[p->cycs[0].file], p->cycs[0].line,
                          "*CYCLIC SYMMETRY MODEL");
    /* the copy's elements come from the same deck lines */
    const size_t ne = fe_model_nelements(p->m);
    size_t cap = p->capel;
    if (!rc && (GROW(p, p->etab, cap, ne) || (cap = p->capel, GROW(p, p->efile, cap, ne)) ||
                (cap = p->capel, GROW(p, p->eline, cap, ne))))
        rc = fx_ctx_code(p->ctx);
    if (!rc) p->capel = cap;
    for (size_t e = ne0; e < ne && !rc; e++) {
        p->etab[e] = p->etab[e - ne0];
        p->efile[e] = p->efile[e - ne0];
        p->eline[e] = p->eline[e - ne0];
    }
    if (!rc)
        fx_info(p->ctx, "%s: cyclic symmetry, nodal diameter %d: the sector and its copy "
                "(real and imaginary parts), %zu elements; every frequency appears twice",
                p->files[0], st->cyc_nmin, ne);
    for (size_t k = 0; pairs && k < p->ncycs; k++) free(pairs[k]);
    free(pairs);
    free(cs);
    return rc;
}

/* The step whose boundary conditions apply, refused when its frequencies
 * would be those of a preloaded state; adds its constraints to the model. */
static int node_transform(const inp *p, long node)
{
    const long ni = fe_model_node_index(p->m, node);
    return ni >= 0 && (size_t)ni < p->nnode_tr ? p->node_tr[ni] : 0;
}

/* A *BOUNDARY in the node's *TRANSFORM axes: each fixed local direction e_i
 * is the equation e_i . u = 0; the rows of a partly fixed triplet are
 * reduced to row echelon form (pivot: the largest coefficient), so every
 * equation has its own dependent DOF and only free DOFs beside it. */
static fx_code add_local_bc(inp *p, const inp_bc *bc, const inp_transform *t)
{
    fe_model *m = p->m;
    if (m->dim == 2)
        return FAIL_AT(p, t->file, t->line, FX_EUNSUP, "*TRANSFORM: local nodal axes in a "
                       "planar model are not supported");
    const double *x = m->xyz + 3 * fe_model_node_index(m, bc->node);
    fe_section s = {.csys = t->kind};
    memcpy(s.csys_a, t->a, sizeof s.csys_a);
    memcpy(s.csys_b, t->b, sizeof s.csys_b);
    double A[9];
    fe__material_axes(&s, x, A);
    for (int g = 0; g < 2; g++) {
        const unsigned sub = (bc->mask >> (3 * g)) & 7u;
        if (sub == 7u && fe_model_add_spc(m, bc->node, 7u << (3 * g), p->ctx))
            return fx_ctx_code(p->ctx);
        if (sub == 0 || sub == 7u) continue;
        if (g == 1)
            return FAIL_AT(p, bc->file, bc->line, FX_EUNSUP, "*BOUNDARY: node %ld has local "
                           "axes (*TRANSFORM, line %ld): fixing some of its local rotations "
                           "is not supported (all three or none)", bc->node, t->line);
        if (t->kind == FE_CSYS_CYL) {
            double r[3], d = 0, ax = 0, rr = 0;
            for (int k = 0; k < 3; k++) ax += A[6 + k] * (x[k] - t->a[k]);
            for (int k = 0; k < 3; k++) r[k] = x[k] - t->a[k] - ax * A[6 + k], rr += r[k] * r[k];
            for (int k = 0; k < 3; k++) d += (t->b[k] - t->a[k]) * (t->b[k] - t->a[k]);
            if (!(rr > 1e-20 * d))
                return FAIL_AT(p, bc->file, bc->line, FX_EPARSE, "*BOUNDARY: node %ld lies "
                               "on the axis of its cylindrical *TRANSFORM (line %ld): its "
                               "radial and tangential directions are undefined", bc->node,
                               t->line);
        }
        double R[3][3];
        int nr = 0, piv[3], used[3] = {0, 0, 0};
        for (int i = 0; i < 3; i++)
            if (sub & (1u << i)) memcpy(R[nr++], A + 3 * i, 3 * sizeof(double));
        for (int j = 0; j < nr; j++) {
            int c = -1;
            for (int k = 0; k < 3; k++)
                if (!used[k] && (c < 0 || fabs(R[j][k]) > fabs(R[j][c]))) c = k;
            piv[j] = c;
            used[c] = 1;
            const double f = R[j][c];
            for (int k = 0; k < 3; k++) R[j][k] /= f;
            for (int i = 0; i < nr; i++) {
                if (i == j) continue;
                const double e = R[i][c];
                for (int k = 0; k < 3; k++) R[i][k] -= e * R[j][k];
            }
        }
        for (int j = 0; j < nr; j++) {
            long nodes[3];
            int comps[3], nt = 0;
            double coefs[3];
            for (int k = -1; k < 3; k++) {
                const int c = k < 0 ? piv[j] : k;
                if (k >= 0 && (used[k] || !(fabs(R[j][k]) > 1e-12))) continue;
                nodes[nt] = bc->node;
                comps[nt] = 3 * g + c + 1;
                coefs[nt++] = R[j][c];
            }
            const fx_code rc = nt == 1
                ? fe_model_add_spc(m, bc->node, FE_DOF_BIT(comps[0]), p->ctx)
                : fe_model_add_equation(m, (size_t)nt, nodes, comps, coefs, p->ctx);
            if (rc) return FX_PREFIX_IN(p->ctx, FX_EPARSE, p->files[bc->file], bc->line,
                                        "*BOUNDARY in local axes");
        }
    }
    return FX_OK;
}

/* Whether step j (1-based) loads the structure: a load of any kind, or a
 * prescribed *BOUNDARY value of it or of the model data (for a *STATIC
 * step); a *FREQUENCY step's loads do nothing. */
static int step_loads(const inp *p, size_t j)
{
    const inp_step *st = &p->steps[j - 1];
    if (!strcmp(st->proc, "FREQUENCY")) return 0;
    if (st->load_line) return 1;
    for (size_t i = 0; i < p->ncloads; i++)
        if ((size_t)p->cloads[i].step == j) return 1;
    for (size_t i = 0; i < p->ndloads; i++)
        if ((size_t)p->dloads[i].step == j) return 1;
    for (size_t i = 0; i < p->nbcs; i++)
        if (p->bcs[i].value != 0 && ((size_t)p->bcs[i].step == j ||
                                     (!p->bcs[i].step && !strcmp(st->proc, "STATIC"))))
            return 1;
    return 0;
}

/* The first *BOUNDARY index in force at step t (after OP=NEW). */
static size_t first_bc(const inp *p, size_t t)
{
    size_t first = 0;
    for (size_t r = 0; r < p->nresets; r++)
        if ((size_t)p->resets[r].step <= t) first = p->resets[r].first;
    return first;
}

/* The static solve of the preload uses the applied step t's supports: the
 * steps after the preload's may not add or drop any. */
static fx_code preload_supports(inp *p, size_t t)
{
    const size_t pre = p->pre_step, first = first_bc(p, pre);
    for (size_t r = 0; r < p->nresets; r++)
        if ((size_t)p->resets[r].step > pre && (size_t)p->resets[r].step <= t)
            return FAIL_AT(p, p->steps[p->resets[r].step - 1].file,
                           p->steps[p->resets[r].step - 1].line, FX_EUNSUP, "*BOUNDARY, "
                           "OP=NEW in this step changes the supports of the preload of the "
                           "step of line %ld: not supported", p->steps[pre - 1].line);
    unsigned *held = fx_calloc(p->ctx, p->m->nnodes + 1, sizeof *held);
    if (!held) return fx_ctx_code(p->ctx);
    for (size_t i = first; i < p->nbcs; i++)
        if ((size_t)p->bcs[i].step <= pre)
            held[fe_model_node_index(p->m, p->bcs[i].node)] |= p->bcs[i].mask;
    fx_code rc = FX_OK;
    for (size_t i = first; i < p->nbcs && !rc; i++) {
        const inp_bc *b = &p->bcs[i];
        if ((size_t)b->step > pre && (size_t)b->step <= t &&
            (b->mask & ~held[fe_model_node_index(p->m, b->node)]))
            rc = FAIL_AT(p, b->file, b->line, FX_EUNSUP, "*BOUNDARY: node %ld is held here "
                         "but not in the step of line %ld that preloads this one: the "
                         "preload's supports would differ from the modes' (not supported)",
                         b->node, p->steps[pre - 1].line);
    }
    free(held);
    return rc;
}

/* The preload of the applied step (p->pre_step): the model data's and that
 * step's prescribed *BOUNDARY values, its *CLOAD forces and its *DLOAD
 * body loads, given to the model (after its element sets). */
static fx_code apply_preload(inp *p, const fe_read_opts *opts)
{
    const size_t pre = p->pre_step;
    if (!pre) return FX_OK;
    if (opts && opts->strict)
        return FAIL_AT(p, p->steps[p->applied - 1].file, p->steps[p->applied - 1].line,
                       FX_EUNSUP, "*STEP, PERTURBATION: modes about the preload of the step "
                       "of line %ld are not supported with --strict: flexcms takes K + "
                       "K_sigma about the undeformed geometry, CalculiX also the "
                       "initial-displacement stiffness of the static displacement (the two "
                       "differ by the order of the static strain)", p->steps[pre - 1].line);
    fe_model *m = p->m;
    fx_code rc = FX_OK;
    size_t nd = 0;
    for (size_t i = first_bc(p, pre); i < p->nbcs && !rc; i++) {
        const inp_bc *b = &p->bcs[i];
        if (b->value == 0 || (size_t)b->step > pre) continue;
        if (node_transform(p, b->node))
            return FAIL_AT(p, b->file, b->line, FX_EUNSUP, "*BOUNDARY: a prescribed "
                           "displacement of node %ld in local axes (*TRANSFORM) is not "
                           "supported as a preload", b->node);
        for (int c = 1; c <= 6 && !rc; c++)
            if (b->mask & FE_DOF_BIT(c)) {
                rc = fe_model_add_prescribed(m, b->node, c, b->value, p->ctx);
                nd++;
            }
        if (rc) return FX_PREFIX_IN(p->ctx, rc, p->files[b->file], b->line, "*BOUNDARY");
    }
    size_t nf = 0, nb = 0;
    for (size_t i = 0; i < p->ncloads; i++) {
        const inp_cload *c = &p->cloads[i];
        if ((size_t)c->step != pre) continue;
        if ((rc = fe_model_add_nodal_load(m, c->node, c->comp, c->value, p->ctx)))
            return FX_PREFIX_IN(p->ctx, rc, p->files[c->file], c->line, "*CLOAD");
        nf++;
    }
    for (size_t i = 0; i < p->ndloads; i++) {
        const inp_dload *d = &p->dloads[i];
        if ((size_t)d->step != pre) continue;
        size_t n;
        if (!fe_model_elset(m, d->elset, &n))
            return FAIL_AT(p, d->file, d->line, FX_EUNSUP, "*DLOAD: element set '%s' has "
                           "no structural elements", d->elset);
        if ((rc = fe_model_add_body_load(m, d->kind, d->elset, d->value, d->point, d->dir,
                                         p->ctx)))
            return FX_PREFIX_IN(p->ctx, rc, p->files[d->file], d->line, "*DLOAD");
        nb++;
    }
    const inp_step *st = &p->steps[pre - 1];
    fx_info(p->ctx, "%s:%ld: the preload of step %zu: %zu nodal loads, %zu body loads, "
            "%zu prescribed displacements; modes about it (K + K_sigma)",
            p->files[st->file], st->line, pre, nf, nb, nd);
    return FX_OK;
}

/* The step whose boundary conditions apply (1-based; 0: no step). */
static size_t step_to_apply(const inp *p, const fe_read_opts *opts)
{
    const int want = opts ? opts->step : 0;
    if (want > 0 && (size_t)want <= p->nsteps) return (size_t)want;
    for (size_t k = 0; k < p->nsteps; k++)
        if (!strcmp(p->steps[k].proc, "FREQUENCY")) return k + 1;
    return p->nsteps ? 1 : 0;
}

static fx_code apply_step(inp *p, const fe_read_opts *opts)
{
    const int want = opts ? opts->step : 0;
    size_t t = 0;   /* 1-based; 0: model data only */
    if (want < 0 || (size_t)want > p->nsteps)
        return FX_FAIL_IN(p->ctx, FX_EINVAL, p->files[0], 0, "step %d: the deck has %zu "
                          "step%s", want, p->nsteps, p->nsteps == 1 ? "" : "s");
    t = step_to_apply(p, opts);
    p->applied = t;
    if (t) {
        const inp_step *st = &p->steps[t - 1];
        for (size_t k = 0; k < t; k++)
            if (p->steps[k].change_line)
                return FAIL_AT(p, p->steps[k].change_file, p->steps[k].change_line,
                               FX_EUNSUP, "%s: changing the model in a step is not "
                               "supported (the step of line %ld applies)", p->steps[k].change,
                               st->line);
        for (size_t k = 0; k + 1 < t; k++) {
            const inp_step *pre = &p->steps[k];
            if (pre->nlgeom)
                return FAIL_AT(p, pre->file, pre->line, FX_EUNSUP, "*STEP, NLGEOM: the "
                               "geometrically nonlinear step before the step of line %ld "
                               "preloads it; prestressed modes are not supported", st->line);
            if (!st->perturbation || !step_loads(p, k + 1)) continue;
            if (pre->load_line)
                return FAIL_AT(p, pre->load_file, pre->load_line, FX_EUNSUP, "%s: this load "
                               "of the step of line %ld cannot preload the *STEP, "
                               "PERTURBATION of line %ld (a preload is the *CLOAD, *DLOAD "
                               "GRAV and CENTRIF and *BOUNDARY values of one *STATIC step)",
                               pre->load, pre->line, st->line);
            if (strcmp(pre->proc, "STATIC"))
                return FAIL_AT(p, pre->file, pre->line, FX_EUNSUP, "*STEP: the loads of "
                               "this *%s step cannot preload the *STEP, PERTURBATION of "
                               "line %ld (only a *STATIC step's can)",
                               pre->proc[0] ? pre->proc : "STEP without procedure", st->line);
            if (p->pre_step)
                return FAIL_AT(p, pre->file, pre->line, FX_EUNSUP, "*STEP: a second loaded "
                               "step (the first: line %ld) before the *STEP, PERTURBATION "
                               "of line %ld: a preload from several steps is not supported",
                               p->steps[p->pre_step - 1].line, st->line);
            p->pre_step = k + 1;
        }
        if (p->contact_line) {
            if (strcmp(st->proc, "FREQUENCY") || t > 1)
                return FAIL_AT(p, p->contact_file, p->contact_line, FX_EUNSUP, "*CONTACT "
                               "PAIR: contact is not supported (only in a first *FREQUENCY "
                               "step, where it is inactive)");
            fx_warn(p->ctx, "%s:%ld: *CONTACT PAIR: inactive in a *FREQUENCY step that no "
                    "static step precedes (as in CalculiX): the surfaces are not connected",
                    p->files[p->contact_file], p->contact_line);
        }
        fx_info(p->ctx, "%s: boundary conditions of the model data and step %zu (*%s, "
                "%s:%ld)", p->files[0], t, st->proc[0] ? st->proc : "STEP",
                p->files[st->file], st->line);
    } else if (p->contact_line) {
        return FAIL_AT(p, p->contact_file, p->contact_line, FX_EUNSUP, "*CONTACT PAIR: "
                       "contact is not supported");
    }
    size_t first = 0;
    for (size_t r = 0; r < p->nresets; r++)
        if ((size_t)p->resets[r].step <= t) first = p->resets[r].first;
    fx_code rc = p->pre_step ? preload_supports(p, t) : FX_OK;
    if (rc) return rc;
    for (size_t i = 0; i < p->neqn; i++) {
        const int tr = node_transform(p, p->eqn[i].node);
        if (tr)
            return FAIL_AT(p, p->eqn[i].file, p->eqn[i].line, FX_EUNSUP, "*EQUATION: node "
                           "%ld has local axes (*TRANSFORM, line %ld): equations in local "
                           "axes are not supported", p->eqn[i].node, p->trs[tr - 1].line);
    }
    /* A node in local axes takes the union of its lines' components at its
     * first line: two lines (2-3, then 1-3) would otherwise make one DOF
     * both fixed and dependent. */
    unsigned *local = fx_calloc(p->ctx, p->m->nnodes ? p->m->nnodes : 1, sizeof *local);
    if (!local) return fx_ctx_code(p->ctx);
    for (size_t i = first; i < p->nbcs; i++)
        if ((size_t)p->bcs[i].step <= t && node_transform(p, p->bcs[i].node))
            local[fe_model_node_index(p->m, p->bcs[i].node)] |= p->bcs[i].mask;
    for (size_t i = first; i < p->nbcs && !rc; i++) {
        if ((size_t)p->bcs[i].step > t) continue;
        const int tr = node_transform(p, p->bcs[i].node);
        const long ni = fe_model_node_index(p->m, p->bcs[i].node);
        if (tr && local[ni]) {
            inp_bc bc = p->bcs[i];
            bc.mask = local[ni];
            local[ni] = 0;            /* done */
            rc = add_local_bc(p, &bc, &p->trs[tr - 1]);
        } else if (!tr) {
            rc = fe_model_add_spc(p->m, p->bcs[i].node, p->bcs[i].mask, p->ctx);
        }
    }
    free(local);
    return rc;
}

/* *INITIAL CONDITIONS, TYPE=TEMPERATURE: 'node or set, T' lines.  Only a
 * uniform temperature of every node is used (by temperature tables). */
static fx_code initial_temperature(inp *p)
{
    mark_all_used(p);
    const size_t nn = fe_model_nnodes(p->m);
    if (GROW(p, p->t0_node, p->capt0_node, nn)) return fx_ctx_code(p->ctx);
    for (; p->nt0_node < nn; p->nt0_node++) p->t0_node[p->nt0_node] = 0;
    int first = !p->t0_line;
    if (first) {
        p->t0_file = p->kwfile;
        p->t0_line = p->kwline;
        p->t0_uniform = 1;
    }
    int got;
    while ((got = data_line(p)) == 1) {
        double t;
        fx_code rc;
        p->nids = 0;
        if ((rc = field_nodes(p, 0, "node")) || (rc = field_double(p, 1, "temperature", &t)))
            return rc;
        for (size_t i = 0; i < p->nids; i++) {
            const long ni = fe_model_node_index(p->m, p->ids[i]);
            p->t0_node[ni] = 1;
        }
        if (first) p->t0 = t, first = 0;
        if (t != p->t0) p->t0_uniform = 0;
    }
    return got < 0 ? (fx_code)got : FX_OK;
}

/* Temperature tables, interpolated linearly at the model's uniform initial
 * temperature (constant beyond the table's ends, as CalculiX does). */
static fx_code resolve_tables(inp *p, const fe_read_opts *opts)
{
    if (!p->ntables) return FX_OK;
    const inp_table *t0 = &p->tables[0];
    const size_t ts = step_to_apply(p, opts);
    for (size_t k = 0; k < ts; k++)
        if (p->steps[k].temp_line)
            return FAIL_AT(p, p->steps[k].temp_file, p->steps[k].temp_line, FX_EUNSUP,
                           "*TEMPERATURE: temperatures of a step with the temperature-"
                           "dependent material data of %s:%ld are not supported (only a "
                           "uniform *INITIAL CONDITIONS, TYPE=TEMPERATURE)", p->files[t0->file],
                           t0->line);
    if (!p->t0_line)
        return FAIL_AT(p, t0->file, t0->line, FX_EUNSUP, "%s: temperature-dependent data "
                       "needs the temperature: no *INITIAL CONDITIONS, TYPE=TEMPERATURE "
                       "gives it", mopt_name[t0->kind]);
    long bare = 0;             /* a node of an element without a temperature */
    for (size_t e = 0; e < fe_model_nelements(p->m) && !bare; e++) {
        fe_element_view v;
        fe_model_element(p->m, e, &v);
        for (int a = 0; a < v.nnodes && !bare; a++) {
            const long ni = fe_model_node_index(p->m, v.nodes[a]);
            if (ni >= 0 && ((size_t)ni >= p->nt0_node || !p->t0_node[ni])) bare = v.nodes[a];
        }
    }
    if (!p->t0_uniform || bare)
        return FAIL_AT(p, p->t0_file, p->t0_line, FX_EUNSUP, "*INITIAL CONDITIONS, TYPE="
                       "TEMPERATURE: %s%.0ld%s; temperature-dependent material data (%s:%ld) "
                       "is supported at one uniform temperature only", p->t0_uniform ?
                       "node " : "the temperatures differ", p->t0_uniform ? bare : 0,
                       p->t0_uniform ? " of an element has no initial temperature" : "",
                       p->files[t0->file], t0->line);
    for (size_t i = 0; i < p->ntables; i++) {
        const inp_table *t = &p->tables[i];
        const size_t n = mopt_n[t->kind], w = n + 1;
        for (size_t r = 1; r < t->nrow; r++)
            if (!(t->rows[r * w + n] > t->rows[(r - 1) * w + n]))
                return FAIL_AT(p, t->file, t->line, FX_EPARSE, "%s: the temperatures of the "
                               "table must increase (set %zu: %g after %g)", mopt_name[t->kind],
                               r + 1, t->rows[r * w + n], t->rows[(r - 1) * w + n]);
        size_t r = 0;
        while (r + 1 < t->nrow && t->rows[(r + 1) * w + n] <= p->t0) r++;
        double v[21], f = 0;
        if (r + 1 < t->nrow && p->t0 > t->rows[r * w + n])
            f = (p->t0 - t->rows[r * w + n]) / (t->rows[(r + 1) * w + n] - t->rows[r * w + n]);
        for (size_t k = 0; k < n; k++)
            v[k] = (1 - f) * t->rows[r * w + k] + (f > 0 ? f * t->rows[(r + 1) * w + k] : 0);
        const fx_code rc = set_option(p, t->mat, t->kind, v, t->file, t->line);
        if (rc) return rc;
    }
    fx_info(p->ctx, "%s: %zu temperature table%s interpolated at %g (*INITIAL CONDITIONS, "
            "%s:%ld)", p->files[0], p->ntables, p->ntables == 1 ? "" : "s", p->t0,
            p->files[p->t0_file], p->t0_line);
    return FX_OK;
}

/* Names of more than one word as the dispatch below spells them, whatever
 * blanks the deck put in ("*SOLIDSECTION" as CalculiX reads it). */
static void canonical_keyword(inp *p)
{
    static const char *const names[] = {
        "SOLID SECTION", "SHELL SECTION", "BEAM SECTION", "BEAM GENERAL SECTION",
        "ROTARY INERTIA", "RIGID BODY", "KINEMATIC COUPLING", "DISTRIBUTING COUPLING",
        "END STEP", "CONTACT PAIR", "CYCLIC SYMMETRY MODEL", "SELECT CYCLIC SYMMETRY MODES",
    };
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++)
        if (same_name(p->kw, names[i])) snprintf(p->kw, sizeof p->kw, "%s", names[i]);
}

static fx_code keyword(inp *p)
{
    canonical_keyword(p);
    const char *k = p->kw;
    if (KW_IN(k, nonelastic)) {
        if (p->cur_mat < 0) return FAIL_KW(p, FX_EPARSE, "*%s outside a *MATERIAL", k);
        char what[96];
        snprintf(what, sizeof what, "*%s", k);
        mark_all_used(p);
        if (fe__ignored_add(&p->nonelastic, what, p->kwfile, p->kwline, p->ctx))
            return fx_ctx_code(p->ctx);
        return skip_data(p);
    }
    if (!strcmp(k, "TIE") && find_param(p, "CYCLIC SYMMETRY")) return kw_tie(p);
    if (!strcmp(k, "TIE") && find_param(p, "MULTISTAGE"))
        return FAIL_KW(p, FX_EUNSUP, "*TIE, MULTISTAGE: multistage cyclic symmetry "
                       "(stages of different sector counts) is not supported");
    if (!strcmp(k, "CYCLIC SYMMETRY MODEL")) return kw_cyclic_model(p);
    if (!strcmp(k, "SELECT CYCLIC SYMMETRY MODES")) return kw_select_cyclic(p);
    if (!strcmp(k, "SURFACE")) return kw_surface(p);
    for (size_t i = 0; i < sizeof refused_kw / sizeof refused_kw[0]; i++) {
        if (!same_name(k, refused_kw[i].name)) continue;
        inp_step *st = p->in_step ? &p->steps[p->nsteps - 1] : NULL;
        if (!refused_kw[i].step_data || !st)
            return FAIL_KW(p, FX_EUNSUP, "*%s: %s", k, refused_kw[i].why);
        if (!st->change_line) {   /* refused only if this step applies */
            st->change_file = p->kwfile;
            st->change_line = p->kwline;
            snprintf(st->change, sizeof st->change, "*%s", k);
        }
        mark_all_used(p);
        return skip_data(p);
    }
    if (!strcmp(k, "STEP")) return kw_step(p);
    if (!strcmp(k, "END STEP")) return kw_end_step(p);
    if (KW_IN(k, procedures)) return kw_procedure(p);
    if (p->in_step && !strcmp(k, "CLOAD")) return kw_cload(p);
    if (p->in_step && !strcmp(k, "DLOAD")) return kw_dload(p);
    if (KW_IN(k, loads)) return kw_load(p);
    if (!strcmp(k, "CONTACT PAIR")) {   /* active or refused: apply_step */
        if (!p->contact_line) {
            p->contact_file = p->kwfile;
            p->contact_line = p->kwline;
        }
        mark_all_used(p);
        return skip_data(p);
    }
    if (strcmp(k, "ELASTIC") && strcmp(k, "DENSITY")) p->cur_mat = -1;
    if (!strcmp(k, "NODE")) return kw_node(p);
    if (!strcmp(k, "ELEMENT")) return kw_element(p);
    if (!strcmp(k, "NSET")) return kw_set(p, 0);
    if (!strcmp(k, "ELSET")) return kw_set(p, 1);
    if (!strcmp(k, "MATERIAL")) return kw_material(p);
    if (!strcmp(k, "ELASTIC")) return kw_elastic(p);
    if (!strcmp(k, "DENSITY")) return kw_density(p);
    if (!strcmp(k, "ORIENTATION")) return kw_orientation(p);
    if (!strcmp(k, "TRANSFORM")) return kw_transform(p);
    if (!strcmp(k, "NODAL THICKNESS")) return kw_nodal_thickness(p);
    if (!strcmp(k, "EQUATION")) return kw_equation(p);
    if (!strcmp(k, "SOLID SECTION")) return kw_section(p, SEC_SOLID);
    if (!strcmp(k, "SHELL SECTION")) return kw_section(p, SEC_SHELL);
    if (!strcmp(k, "BEAM SECTION")) return kw_section(p, SEC_BEAM);
    if (!strcmp(k, "BEAM GENERAL SECTION")) return kw_section(p, SEC_BEAMGEN);
    if (!strcmp(k, "BOUNDARY")) return kw_boundary(p);
    if (!strcmp(k, "MASS")) return kw_mass(p, 0);
    if (!strcmp(k, "ROTARY INERTIA")) return kw_mass(p, 1);
    if (!strcmp(k, "SPRING")) return kw_spring(p);
    if (!strcmp(k, "DASHPOT")) return kw_dashpot(p);
    if (!strcmp(k, "RIGID BODY")) return kw_rigid_body(p);
    if (!strcmp(k, "KINEMATIC COUPLING")) return kw_kinematic(p);
    if (!strcmp(k, "DISTRIBUTING COUPLING")) return kw_distributing(p);
    if (!strcmp(k, "INCLUDE")) return kw_include(p);
    if (!strcmp(k, "HEADING")) {
        for (int i = 0; i < p->npar; i++) p->par[i].used = 1;
        return skip_data(p);
    }
    /* What cannot change K and M is listed in the warning, with its data
     * skipped; anything else is refused: skipping it might change the model. */
    if (!KW_IN(k, harmless))
        return FAIL_KW(p, FX_EUNSUP, "*%s: keyword not read by flexcms (refused: skipping "
                       "it might change the model)", k);
    if (!strcmp(k, "INITIAL CONDITIONS")) {
        const char *type;
        fx_code rc = get_param(p, "TYPE", 0, &type);
        if (rc) return rc;
        if (type && !strcasecmp(type, "TEMPERATURE")) return initial_temperature(p);
        if (type && !strcasecmp(type, "STRESS"))
            return FAIL_KW(p, FX_EUNSUP, "*INITIAL CONDITIONS, TYPE=STRESS: initial stress "
                           "(prestress, K + K_sigma) is not supported");
    }
    mark_all_used(p);
    char what[96];
    snprintf(what, sizeof what, "*%s", k);
    if (fe__ignored_add(&p->ignored, what, p->kwfile, p->kwline, p->ctx))
        return fx_ctx_code(p->ctx);
    return skip_data(p);
}

/* ---- resolution at the end of the deck ---------------------------------- */

/* Properties of the beam shapes in the 1-2 axes of the cross-section:
 * out = A, I11, I22, J, k1, k2 (shear factors for shear along 1 and 2).
 * Returns NULL, or what is wrong with the dimensions. */
static const char *beam_props(int shape, const double *d, int nd, double nu, double out[6])
{
    const double pi = 3.14159265358979323846;
    switch (shape) {
    case SH_RECT: {
        if (nd != 2 || !(d[0] > 0 && d[1] > 0)) return "RECT: expected 'a, b' > 0";
        const double a = d[0], b = d[1], w = fmax(a, b), h = fmin(a, b);
        /* Saint-Venant torsion of a rectangle, series form (Timoshenko &
         * Goodier): exact to round-off after these terms. */
        double sum = 0;
        for (int n = 1; n < 200; n += 2)
            sum += tanh(n * pi * w / (2 * h)) / pow(n, 5);
        out[0] = a * b;
        out[1] = a * b * b * b / 12;
        out[2] = b * a * a * a / 12;
        out[3] = w * h * h * h / 3 * (1 - 192 * h / (pow(pi, 5) * w) * sum);
        out[4] = out[5] = 10 * (1 + nu) / (12 + 11 * nu);          /* Cowper */
        return NULL;
    }
    case SH_CIRC: {
        if (nd != 1 || !(d[0] > 0)) return "CIRC: expected the radius r > 0";
        const double r = d[0];
        out[0] = pi * r * r;
        out[1] = out[2] = pi * pow(r, 4) / 4;
        out[3] = pi * pow(r, 4) / 2;
        out[4] = out[5] = 6 * (1 + nu) / (7 + 6 * nu);
        return NULL;
    }
    case SH_PIPE: {
        if (nd != 2 || !(d[0] > 0 && d[1] > 0 && d[1] <= d[0]))
            return "PIPE: expected 'r, t' (outer radius, wall thickness), 0 < t <= r";
        const double r = d[0], ri = d[0] - d[1], m2 = (ri / r) * (ri / r);
        out[0] = pi * (r * r - ri * ri);
        out[1] = out[2] = pi * (pow(r, 4) - pow(ri, 4)) / 4;
        out[3] = 2 * out[1];
        out[4] = out[5] = 6 * (1 + nu) * (1 + m2) * (1 + m2) /
                          ((7 + 6 * nu) * (1 + m2) * (1 + m2) + (20 + 12 * nu) * m2);
        return NULL;
    }
    case SH_BOX: {
        if (nd != 6) return "BOX: expected 'a, b, t1, t2, t3, t4'";
        const double a = d[0], b = d[1], t1 = d[2], t2 = d[3], t3 = d[4], t4 = d[5];
        if (!(a > 0 && b > 0 && t1 > 0 && t2 > 0 && t3 > 0 && t4 > 0 && t1 + t3 < a &&
              t2 + t4 < b))
            return "BOX: expected a, b > 0 and walls t1 + t3 < a, t2 + t4 < b";
        /* Outer rectangle minus the hole; walls t1 at +1, t2 at +2, t3 at -1,
         * t4 at -2 (Abaqus); opposite walls are equal (kw_section), so the
         * centroid is the box's centre. */
        const double ai = a - t1 - t3, bi = b - t2 - t4, A = a * b - ai * bi;
        out[0] = A;
        out[1] = (a * b * b * b - ai * bi * bi * bi) / 12;
        out[2] = (b * a * a * a - bi * ai * ai * ai) / 12;
        /* Bredt: J = 4 Am^2 / (integral of ds / t) along the mid-line. */
        const double wm = a - (t1 + t3) / 2, hm = b - (t2 + t4) / 2;
        out[3] = 4 * wm * wm * hm * hm / (hm / t1 + wm / t2 + hm / t3 + wm / t4);
        out[4] = a * (t2 + t4) / A;      /* walls along 1 carry shear along 1 */
        out[5] = b * (t1 + t3) / A;
        return NULL;
    }
    default: {
        if (nd != 5) return "GENERAL: expected 'A, I11, I12, I22, J'";
        if (d[2] != 0.0) return "GENERAL: I12 must be 0 (give the section in principal axes)";
        if (!(d[0] > 0 && d[1] > 0 && d[3] > 0 && d[4] > 0))
            return "GENERAL: expected A, I11, I22, J > 0";
        out[0] = d[0];
        out[1] = d[1];
        out[2] = d[3];
        out[3] = d[4];
        out[4] = out[5] = 1.0;           /* shear area = A */
        return NULL;
    }
    }
}

static int find_material(const inp *p, const char *name)
{
    for (size_t i = 0; i < fe_model_nmaterials(p->m); i++)
        if (!strcmp(fe_model_material(p->m, (int)i)->name, name)) return (int)i;
    return -1;
}

/* A shell section's thickness: the data line's or, with NODAL THICKNESS,
 * the nodes' (*NODAL THICKNESS at every node of the set, as CalculiX 2.20
 * requires; the data line is then not used). */
static fx_code shell_thickness(inp *p, const inp_sec *s, const inp_elset *set,
                               fe_section *sec)
{
    const fe_model *m = p->m;
    sec->thickness = s->nd >= 1 ? s->d[0] : 0;
    if (!s->nodal_t) {
        if (!(sec->thickness > 0))
            return FAIL_AT(p, s->file, s->line, FX_EPARSE, "*SHELL SECTION: expected the "
                           "thickness > 0 on the data line (or NODAL THICKNESS and a *NODAL "
                           "THICKNESS at every node), got %g", sec->thickness);
        return FX_OK;
    }
    sec->nodal_thickness = 1;
    for (size_t i = 0; i < set->n; i++) {
        fe_element_view v;
        fe_model_element(m, (size_t)fe_model_element_index(m, set->ids[i]), &v);
        for (int a = 0; a < v.nnodes; a++) {
            const long ni = fe_model_node_index(m, v.nodes[a]);
            if (!(ni >= 0 && (size_t)ni < m->nnode_t && m->node_t[ni] > 0))
                return FAIL_AT(p, s->file, s->line, FX_EPARSE, "*SHELL SECTION, NODAL "
                               "THICKNESS: node %ld of element %ld has no *NODAL THICKNESS",
                               v.nodes[a], v.id);
        }
    }
    return FX_OK;
}

static fx_code resolve_section(inp *p, size_t k, int planar)
{
    const inp_sec *s = &p->secs[k];
    static const char *const kwname[] = {"*SOLID SECTION", "*SHELL SECTION", "*BEAM SECTION",
                                         "*BEAM GENERAL SECTION"};
    const char *kw = kwname[s->kw];
    int imat;
    if (*s->mat) {
        if ((imat = find_material(p, s->mat)) < 0)
            return FAIL_AT(p, s->file, s->line, FX_EPARSE, "%s: material '%s' is not "
                           "defined", kw, s->mat);
    } else {   /* *BEAM GENERAL SECTION with E and G on its data lines */
        const double nu = s->E / (2 * s->G) - 1;
        if (!(s->E > 0 && s->G > 0 && nu > -1 && nu < 0.5))
            return FAIL_AT(p, s->file, s->line, FX_EPARSE, "%s: E = %g, G = %g give "
                           "nu = %g, expected E, G > 0 and -1 < nu < 0.5", kw, s->E, s->G, nu);
        char name[INP_NAMELEN + 8];
        snprintf(name, sizeof name, "%s_BEAM", s->elset);
        fe_material mat = {.name = name, .E = s->E, .nu = nu, .rho = s->rho};
        size_t cap = p->capmats;
        if (fe_model_add_material(p->m, &mat, &imat, p->ctx) ||
            GROW(p, p->mats, cap, (size_t)imat + 1))
            return fx_ctx_code(p->ctx);
        p->capmats = cap;
        p->mats[imat] = (inp_mat){1, 1, s->file, s->line};
    }
    const fe_material *mat = fe_model_material(p->m, imat);
    if (!p->mats[imat].has_elastic)
        return FAIL_AT(p, p->mats[imat].file, p->mats[imat].line, FX_EPARSE, "material '%s' "
                       "(used by the %s of %s:%ld) has no *ELASTIC", mat->name, kw,
                       p->files[s->file], s->line);
    const inp_elset *set = find_elset(p, s->elset);
    if (!set)
        return FAIL_AT(p, s->file, s->line, FX_EPARSE, "%s: element set '%s' is not defined",
                       kw, s->elset);
    int fam = -1;
    for (size_t i = 0; i < set->n; i++) {
        long e = fe_model_element_index(p->m, set->ids[i]);
        if (e < 0)
            return FAIL_AT(p, s->file, s->line, FX_EPARSE, "%s: element %ld of set '%s' is "
                           "a point element (MASS, SPRING...), not a structural one", kw,
                           set->ids[i], s->elset);
        const inp_etype *t = &etypes[p->etab[e]];
        if (fam < 0) fam = t->fam;
        if (t->fam != fam)
            return FAIL_AT(p, s->file, s->line, FX_EPARSE, "%s: set '%s' mixes element "
                           "families (element %ld is %s)", kw, s->elset, set->ids[i], t->name);
        const int ok = s->kw == SEC_SOLID ? (fam == FAM_TRUSS || fam == FAM_PSTRESS ||
                                             fam == FAM_PSTRAIN || fam == FAM_SOLID)
                     : s->kw == SEC_SHELL ? fam == FAM_SHELL : fam == FAM_BEAM;
        if (!ok)
            return FAIL_AT(p, s->file, s->line, FX_EPARSE, "%s cannot be given to element "
                           "%ld of type %s (%s)", kw, set->ids[i], t->name,
                           fam == FAM_SHELL ? "shells take *SHELL SECTION"
                           : fam == FAM_BEAM ? "beams take *BEAM SECTION"
                                             : "solids, plane elements and trusses take "
                                               "*SOLID SECTION");
    }
    fe_section sec = {.name = s->elset, .material = imat};
    if (fam == FAM_TRUSS) {
        sec.kind = FE_SEC_TRUSS;
        if (s->nd < 1 || !(s->d[0] > 0))
            return FAIL_AT(p, s->file, s->line, FX_EPARSE, "%s of trusses: expected the "
                           "cross-section area > 0 on the data line", kw);
        sec.area = s->d[0];
    } else if (fam == FAM_PSTRESS || fam == FAM_PSTRAIN) {
        sec.kind = fam == FAM_PSTRESS ? FE_SEC_PLANE_STRESS : FE_SEC_PLANE_STRAIN;
        sec.thickness = s->nd >= 1 && s->d[0] != 0.0 ? s->d[0] : 1.0;
        if (!(sec.thickness > 0))
            return FAIL_AT(p, s->file, s->line, FX_EPARSE, "%s: thickness %g is not "
                           "positive", kw, sec.thickness);
    } else if (fam == FAM_SHELL) {
        sec.kind = FE_SEC_SHELL;
        const fx_code rc = shell_thickness(p, s, set, &sec);
        if (rc) return rc;
    } else if (fam == FAM_BEAM) {
        double pr[6];
        const char *bad = beam_props(s->shape, s->d, s->nd, mat->nu, pr);
        if (bad) return FAIL_AT(p, s->file, s->line, FX_EPARSE, "%s, SECTION=%s", kw, bad);
        sec.kind = FE_SEC_BEAM;
        sec.area = pr[0];
        /* Local y of flexcms is the section's 1-axis (orient = n1).  In a
         * planar model the 1-axis is -z, so in-plane bending uses I11. */
        sec.Iy = planar ? pr[2] : pr[1];
        sec.Iz = planar ? pr[1] : pr[2];
        sec.J = pr[3];
        sec.ky = planar ? pr[5] : pr[4];
        sec.kz = planar ? pr[4] : pr[5];
        const double len = sqrt(s->n1[0] * s->n1[0] + s->n1[1] * s->n1[1] +
                                s->n1[2] * s->n1[2]);
        if (!(len > 0))
            return FAIL_AT(p, s->file, s->line, FX_EPARSE, "%s: the 1-direction (second "
                           "data line) is the zero vector", kw);
        for (int c = 0; c < 3; c++) sec.orient[c] = s->n1[c] / len;
    } else {
        sec.kind = FE_SEC_SOLID;
    }
    if (fe_model_material_stiffness(p->m, imat) && fam != FAM_SOLID)
        return FAIL_AT(p, s->file, s->line, FX_EUNSUP, "%s: material '%s' is anisotropic: "
                       "only solid elements take anisotropic elasticity", kw, mat->name);
    if (*s->orient) {
        const inp_orient *o = NULL;
        for (size_t i = 0; i < p->norients; i++)
            if (!strcmp(p->orients[i].name, s->orient)) o = &p->orients[i];
        if (!o)
            return FAIL_AT(p, s->file, s->line, FX_EPARSE, "%s: orientation '%s' is not "
                           "defined (expected an *ORIENTATION, NAME=%s)", kw, s->orient,
                           s->orient);
        if (fam == FAM_SOLID) {
            sec.csys = o->kind;
            memcpy(sec.csys_a, o->a, sizeof sec.csys_a);
            memcpy(sec.csys_b, o->b, sizeof sec.csys_b);
        } else if (fe__ignored_add(&p->ignored, "ORIENTATION= of sections of isotropic "
                                   "shells, beams, plane elements (no effect)", s->file,
                                   s->line, p->ctx)) {
            /* anisotropic materials are refused above on these elements */
            return fx_ctx_code(p->ctx);
        }
    }
    int isec;
    if (fe_model_add_section(p->m, &sec, &isec, p->ctx)) return fx_ctx_code(p->ctx);
    for (size_t i = 0; i < set->n; i++) {
        long e = fe_model_element_index(p->m, set->ids[i]);
        int old = p->m->elem_section[e];
        if (old >= 0 && old != isec)
            return FAIL_AT(p, s->file, s->line, FX_EPARSE, "element %ld already has the "
                           "section of %s:%ld", set->ids[i], p->files[p->secs[old].file],
                           p->secs[old].line);
        p->m->elem_section[e] = isec;
    }
    return FX_OK;
}

/* Only UX UY RZ exist in a planar model. */
static fx_code restrict_planar(inp *p)
{
    fe_model *m = p->m;
    const unsigned planar = FE_DOF_BIT(FE_UX) | FE_DOF_BIT(FE_UY) | FE_DOF_BIT(FE_RZ);
    size_t n = 0;
    for (size_t i = 0; i < m->nspc; i++)
        if (m->spc[i].mask & planar) {
            m->spc[n] = m->spc[i];
            m->spc[n++].mask &= planar;
        }
    m->nspc = n;
    for (size_t i = 0; i < m->nrbe2 + m->nrbe3; i++) {
        fe__coupling *c = i < m->nrbe2 ? &m->rbe2[i] : &m->rbe3[i - m->nrbe2];
        c->mask &= planar;
        if (!c->mask)
            return FX_FAIL_IN(p->ctx, FX_EPARSE, p->files[0], 0, "planar model: the "
                              "coupling at node %ld ties only out-of-plane components",
                              c->node);
    }
    return FX_OK;
}

/* Planar types beside spatial ones: the boundary faces gmsh writes with a
 * volume (CPS6 with C3D10).  Without a section they are dropped, as the .msh
 * reader drops lower-dimensional elements, and an element set made only of
 * them becomes a node set (gmsh's physical surfaces, the bores); with one
 * the model is refused. */
static fx_code drop_faces(inp *p)
{
    fe_model *m = p->m;
    const size_t ne = fe_model_nelements(m);
    unsigned char *drop = fx_calloc(p->ctx, ne, 1);
    if (!drop) return fx_ctx_code(p->ctx);
    size_t ndrop = 0;
    for (size_t e = 0; e < ne; e++)
        if (etypes[p->etab[e]].planar == 1) drop[e] = 1, ndrop++;
    fx_code rc = FX_OK;
    for (size_t k = 0; k < p->nsecs && !rc; k++) {
        const inp_elset *set = find_elset(p, p->secs[k].elset);
        for (size_t i = 0; set && i < set->n && !rc; i++) {
            const long e = fe_model_element_index(m, set->ids[i]);
            if (e >= 0 && drop[e])
                rc = FAIL_AT(p, p->secs[k].file, p->secs[k].line, FX_EPARSE, "planar "
                             "element type %s (%s:%ld) has a section here, beside spatial "
                             "type %s (%s:%ld): one model is planar or spatial",
                             etypes[p->etab[e]].name, p->files[p->efile[e]], p->eline[e],
                             p->spatial_type, p->files[p->spatial_file], p->spatial_line);
        }
    }
    char names[256] = "";
    size_t len = 0;
    for (size_t i = 0; i < p->nsets && !rc; i++) {
        const inp_elset *s = &p->sets[i];
        size_t j = 0;
        while (j < s->n && fe_model_element_index(m, s->ids[j]) >= 0 &&
               drop[fe_model_element_index(m, s->ids[j])])
            j++;
        if (!s->n || j < s->n || fe_model_nset(m, s->name, NULL)) continue;
        p->nids = 0;
        for (j = 0; j < s->n && !rc; j++) {
            fe_element_view v;
            fe_model_element(m, (size_t)fe_model_element_index(m, s->ids[j]), &v);
            for (int a = 0; a < v.nnodes && !rc; a++) rc = push_id(p, v.nodes[a]);
        }
        if (rc) break;
        qsort(p->ids, p->nids, sizeof *p->ids, cmp_long);
        size_t nu = 0;
        for (j = 0; j < p->nids; j++)
            if (!nu || p->ids[j] != p->ids[nu - 1]) p->ids[nu++] = p->ids[j];
        rc = fe_model_add_nset(m, s->name, p->ids, nu, p->ctx);
        if (len < sizeof names - 70)
            len += (size_t)snprintf(names + len, sizeof names - len, "%s%.60s",
                                    len ? ", " : "", s->name);
    }
    if (!rc) rc = fe__model_drop_elements(m, drop, p->ctx);
    if (!rc) {
        size_t n = 0;
        for (size_t e = 0; e < ne; e++)
            if (!drop[e]) {
                p->etab[n] = p->etab[e];
                p->efile[n] = p->efile[e];
                p->eline[n++] = p->eline[e];
            }
        fx_warn(p->ctx, "%s: %zu lower-dimensional elements without a section ignored "
                "(the first of type %s, %s:%ld; boundary faces of the %s volume)%s%s",
                p->files[0], ndrop, p->planar_type, p->files[p->planar_file],
                p->planar_line, p->spatial_type, len ? "; node sets from their element "
                "sets: " : "", names);
        p->planar_type = NULL;
    }
    free(drop);
    return rc;
}

static fx_code finish(inp *p, const fe_read_opts *opts)
{
    fe_model *m = p->m;
    fx_code rc;
    if (fe_model_nnodes(m) == 0)
        return FX_FAIL_IN(p->ctx, FX_EPARSE, p->files[0], 0, "the deck defines no nodes "
                          "(expected *NODE)");
    for (size_t e = 0; e < fe_model_nelements(m); e++) {
        fe_element_view v;
        fe_model_element(m, e, &v);
        for (int a = 0; a < v.nnodes; a++)
            if (fe_model_node_index(m, v.nodes[a]) < 0)
                return FAIL_AT(p, p->efile[e], p->eline[e], FX_EPARSE, "element %ld: node "
                               "%ld is not defined", v.id, v.nodes[a]);
    }
    if (p->planar_type && p->spatial_type && (rc = drop_faces(p))) return rc;
    int dim = 3;
    if (p->planar_type) dim = 2;
    if (!p->planar_type && !p->spatial_type && opts && opts->dim) dim = opts->dim;
    if (opts && opts->dim && opts->dim != dim)
        return FX_FAIL_IN(p->ctx, FX_EINVAL, p->files[0], 0, "the deck's elements make it "
                          "a %s model, not %dD as requested", dim == 2 ? "planar" : "3D",
                          opts->dim);
    if ((rc = resolve_tables(p, opts))) return rc;
    int nodal_t = 0;
    for (size_t k = 0; k < p->nsecs; k++) {
        if ((rc = resolve_section(p, k, dim == 2))) return rc;
        nodal_t |= p->secs[k].kw == SEC_SHELL && p->secs[k].nodal_t;
    }
    /* Abaqus and CalculiX 2.20 use nodal thicknesses only in sections that
     * ask for them; older CalculiX versions used them in every shell. */
    if (p->nodal_t_line && !nodal_t)
        return FAIL_AT(p, p->nodal_t_file, p->nodal_t_line, FX_EUNSUP, "*NODAL THICKNESS: "
                       "no *SHELL SECTION has the NODAL THICKNESS parameter, so the deck "
                       "means two models (CalculiX 2.20 and Abaqus ignore these "
                       "thicknesses, older CalculiX versions used them): add the "
                       "parameter or remove the keyword");
    if ((rc = apply_step(p, opts))) return rc;
    for (size_t i = 0; i < p->nsets; i++) {   /* structural elements only */
        const inp_elset *s = &p->sets[i];
        size_t n = 0;
        for (size_t j = 0; j < s->n; j++)
            if (fe_model_element_index(m, s->ids[j]) >= 0) s->ids[n++] = s->ids[j];
        if (n && fe_model_add_elset(m, s->name, s->ids, n, p->ctx)) return fx_ctx_code(p->ctx);
    }
    if (dim == 2 && ((rc = fe__model_set_planar(m, p->ctx)) || (rc = restrict_planar(p))))
        return rc;
    if ((rc = apply_preload(p, opts))) return rc;
    if ((rc = apply_cyclic(p, p->applied))) return rc;
    char nodens[512] = "";
    size_t len = 0;
    for (size_t i = 0; i < fe_model_nmaterials(m); i++)
        if (!p->mats[i].has_density && len < sizeof nodens - 80)
            len += (size_t)snprintf(nodens + len, sizeof nodens - len, "%s%s", len ? ", " : "",
                                    fe_model_material(m, (int)i)->name);
    if (len) fx_warn(p->ctx, "%s: materials without *DENSITY (no mass): %s", p->files[0],
                     nodens);
    return FX_OK;
}

static void describe_element(const void *user, size_t e, char *buf, size_t size)
{
    const inp *p = user;
    snprintf(buf, size, "(%s:%ld)", p->files[p->efile[e]], p->eline[e]);
}

fx_code fe_model_read_inp(const char *path, const fe_read_opts *opts, fe_model **out,
                          fx_ctx *ctx)
{
    inp p = {.ctx = ctx, .cur_mat = -1, .opts = opts};
    fx_code rc;
    if ((rc = fe_model_create(&p.m, 3, ctx)) || (rc = fx_idmap_create(&p.ptmap, 64, ctx)) ||
        (rc = push_file(&p, path)))
        goto done;
    fe_model_set_source(p.m, path);
    int got, nkw = 0;
    while ((got = next_line(&p)) == 1) {
        if (p.line[0] != '*' && nkw == 0 && !strchr("0123456789+-.", p.line[0])) {
            /* CalculiX skips text before the first keyword; data there is an error */
            if ((rc = fe__ignored_add(&p.ignored, "text before the first keyword", p.file,
                                      p.lineno, ctx)))
                goto done;
            continue;
        }
        if (p.line[0] != '*') {
            rc = FAIL(&p, FX_EPARSE, "expected a keyword line (starting with '*'), got "
                      "\"%.60s\"", p.line);
            goto done;
        }
        nkw++;
        if ((rc = parse_keyword(&p)) || (rc = keyword(&p)) || (rc = note_unused_params(&p)))
            goto done;
    }
    if (got < 0) {
        rc = (fx_code)got;
        goto done;
    }
    if (nkw == 0) {
        rc = FX_FAIL_IN(ctx, FX_EPARSE, path, 1, "empty deck: expected keyword lines "
                        "(*NODE, *ELEMENT, ...)");
        goto done;
    }
    if ((rc = finish(&p, opts))) goto done;
    fe__ignored_warn(&p.ignored, (const char *const *)p.files, ctx);
    fe__ignored_warn_as(&p.nonelastic, (const char *const *)p.files, "non-elastic material "
                        "data ignored (linear analysis)", ctx);
    if (p.notes.n) {
        /* Formulation differences matter when comparing with another code. */
        fe__ignored tmp = p.notes;
        char buf[2048];
        size_t len = 0;
        for (size_t i = 0; i < tmp.n && len < sizeof buf - 260; i++)
            len += (size_t)snprintf(buf + len, sizeof buf - len, "%s%s", i ? "; " : "",
                                    tmp.item[i].what);
        fx_warn(ctx, "%s: element types read with flexcms's formulation: %s", path, buf);
    }
    if ((rc = fe__read_finish(p.m, opts, describe_element, &p, ctx))) goto done;
    *out = p.m;
    p.m = NULL;
done:
    while (p.depth > 0) fx_reader_close(&p.stk[--p.depth].r);
    fe_model_destroy(&p.m);
    for (size_t i = 0; i < p.nfiles; i++) free(p.files[i]);
    free(p.files);
    free(p.kwbuf);
    free(p.tok);
    free(p.ids);
    free(p.wts);
    free(p.etab);
    free(p.efile);
    free(p.eline);
    free(p.pt);
    fx_idmap_destroy(&p.ptmap);
    for (size_t i = 0; i < p.nsets; i++) free(p.sets[i].ids);
    free(p.sets);
    free(p.secs);
    free(p.orients);
    free(p.mats);
    fe__ignored_free(&p.ignored);
    fe__ignored_free(&p.notes);
    fe__ignored_free(&p.nonelastic);
    free(p.steps);
    free(p.bcs);
    free(p.cloads);
    fx_idmap_destroy(&p.cload_of);
    free(p.dloads);
    free(p.trs);
    free(p.node_tr);
    free(p.eqn);
    free(p.resets);
    for (size_t i = 0; i < p.nsurfs; i++) free(p.surfs[i].ids);
    free(p.surfs);
    free(p.ties);
    free(p.cycs);
    for (size_t i = 0; i < p.ntables; i++) free(p.tables[i].rows);
    free(p.tables);
    free(p.t0_node);
    return rc;
}
