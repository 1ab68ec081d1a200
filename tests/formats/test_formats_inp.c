/* The .inp reader: hand-written decks with counts, coordinates and section
 * properties checked against hand computation, and a table of bad decks
 * each checked for its error code, line and message. */
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "fe_impl.h"
#include "flexcms/fe.h"
#include "bad_files.h"
#include "fx_test.h"

static char tmpdir[256];
static char warnings[8][2048];
static int nwarn;

static void sink(fx_log_level level, const char *msg, void *user)
{
    (void)user;
    if (level == FX_LOG_WARN && nwarn < 8) snprintf(warnings[nwarn++], 2048, "%s", msg);
}

static const fe_section *section_of(const fe_model *m, long id)
{
    fe_element_view v;
    long e = fe_model_element_index(m, id);
    if (e < 0) return NULL;
    fe_model_element(m, (size_t)e, &v);
    return v.section >= 0 ? fe_model_section(m, v.section) : NULL;
}

static int set_is(const long *ids, size_t n, const long *want, size_t nw)
{
    if (!ids || n != nw) return 0;
    for (size_t i = 0; i < n; i++)
        if (ids[i] != want[i]) return 0;
    return 1;
}

/* ids and want hold the same ids, with or without repeats. */
static int members_are(const long *ids, size_t n, const long *want, size_t nw)
{
    if (!ids) return 0;
    for (size_t i = 0; i < n; i++) {
        size_t k = 0;
        while (k < nw && want[k] != ids[i]) k++;
        if (k == nw) return 0;
    }
    for (size_t k = 0; k < nw; k++) {
        size_t i = 0;
        while (i < n && ids[i] != want[k]) i++;
        if (i == n) return 0;
    }
    return 1;
}

static void test_mixed3d(fx_ctx *ctx)
{
    fe_model *m = NULL;
    nwarn = 0;
    EXPECT_OK(ctx, fe_model_read(DATA_DIR "/mixed3d.inp", NULL, &m, ctx));
    if (!m) return;
    EXPECT_EQ_INT(fe_model_dim(m), 3);
    EXPECT_EQ_INT(fe_model_nnodes(m), 30);
    EXPECT_EQ_INT(fe_model_nelements(m), 8);      /* point elements are not elements */
    const double *x = fe_model_node_xyz(m, (size_t)fe_model_node_index(m, 14));
    EXPECT(x[0] == 1.0 && x[1] == 0.5 && x[2] == 1.0);
    x = fe_model_node_xyz(m, (size_t)fe_model_node_index(m, 105));
    EXPECT(x[0] == 4.0 && x[1] == 0.0 && x[2] == 2.0);

    /* The 20-node record continued over two lines, in deck order. */
    fe_element_view v;
    fe_model_element(m, (size_t)fe_model_element_index(m, 1), &v);
    EXPECT(v.type == FE_HEX20R && v.nnodes == 20);    /* C3D20R: 2x2x2 */
    for (int a = 0; a < 20; a++) EXPECT_EQ_INT(v.nodes[a], a + 1);
    fe_model_element(m, (size_t)fe_model_element_index(m, 11), &v);
    EXPECT(v.type == FE_BEAM2_TIM);               /* B31: shear-flexible */
    fe_model_element(m, (size_t)fe_model_element_index(m, 13), &v);
    EXPECT(v.type == FE_BEAM2);                   /* b33, lower case: Euler-Bernoulli */
    fe_model_element(m, (size_t)fe_model_element_index(m, 21), &v);
    EXPECT(v.type == FE_S4);
    fe_model_element(m, (size_t)fe_model_element_index(m, 22), &v);
    EXPECT(v.type == FE_TRUSS2);

    /* Sets: GENERATE, names inside sets, upper-cased names. */
    size_t n;
    const long *ids = fe_model_nset(m, "BOTTOM", &n);
    EXPECT(set_is(ids, n, (const long[]){1, 2, 3, 4}, 4));
    ids = fe_model_nset(m, "CUBE", &n);
    EXPECT_EQ_INT(n, 20);
    ids = fe_model_elset(m, "ODD", &n);
    EXPECT(set_is(ids, n, (const long[]){11, 13, 15}, 3));
    ids = fe_model_elset(m, "BEAMS", &n);
    EXPECT(set_is(ids, n, (const long[]){11, 12, 13, 14, 15}, 5));
    EXPECT(fe_model_elset(m, "B_PIPE", NULL) != NULL);

    /* Materials, including one defined after the section that uses it. */
    const fe_section *s = section_of(m, 22);
    EXPECT(s && s->kind == FE_SEC_TRUSS);
    if (s) {
        EXPECT_NEAR(s->area, 1.5e-4, 0, 0);
        const fe_material *mat = fe_model_material(m, s->material);
        EXPECT(!strcmp(mat->name, "ALU") && mat->E == 70e9 && mat->nu == 0.33 &&
               mat->rho == 2700);
    }
    s = section_of(m, 1);
    EXPECT(s && s->kind == FE_SEC_SOLID);
    if (s) {
        const fe_material *mat = fe_model_material(m, s->material);
        EXPECT(!strcmp(mat->name, "STEEL") && mat->E == 210e9 && mat->nu == 0.3 &&
               mat->rho == 7850);
    }
    s = section_of(m, 21);
    EXPECT(s && s->kind == FE_SEC_SHELL && s->thickness == 0.005);

    /* Beam sections by hand.  3D: flexcms y = section 1-axis (Iy = I11). */
    const double pi = 3.14159265358979323846;
    s = section_of(m, 11);                           /* RECT a = 0.02, b = 0.04 */
    EXPECT(s && s->kind == FE_SEC_BEAM);
    if (s) {
        EXPECT_NEAR(s->area, 0.02 * 0.04, 1e-14, 0);
        EXPECT_NEAR(s->Iy, 0.02 * 0.04 * 0.04 * 0.04 / 12, 1e-14, 0);
        EXPECT_NEAR(s->Iz, 0.04 * 0.02 * 0.02 * 0.02 / 12, 1e-14, 0);
        /* Timoshenko & Goodier's table: J = beta w h^3, beta = 0.2287 at w/h = 2. */
        EXPECT_NEAR(s->J, 0.2287 * 0.04 * 0.02 * 0.02 * 0.02, 5e-4, 0);
        EXPECT(s->orient[0] == 0 && s->orient[1] == 0 && s->orient[2] == -1);
    }
    s = section_of(m, 12);                           /* CIRC r = 0.01 */
    if (s) {
        EXPECT_NEAR(s->area, pi * 1e-4, 1e-14, 0);
        EXPECT_NEAR(s->Iy, pi * 1e-8 / 4, 1e-14, 0);
        EXPECT_NEAR(s->Iz, pi * 1e-8 / 4, 1e-14, 0);
        EXPECT_NEAR(s->J, pi * 1e-8 / 2, 1e-14, 0);
        EXPECT(s->orient[2] == -1);                  /* the default 1-direction */
    }
    s = section_of(m, 13);                           /* PIPE r = 0.05, t = 0.005 */
    if (s) {
        EXPECT_NEAR(s->area, pi * (0.05 * 0.05 - 0.045 * 0.045), 1e-13, 0);
        EXPECT_NEAR(s->Iy, pi / 4 * (6.25e-6 - 4.100625e-6), 1e-12, 0);
        EXPECT_NEAR(s->J, pi / 2 * (6.25e-6 - 4.100625e-6), 1e-12, 0);
        EXPECT(s->orient[1] == 1);
    }
    s = section_of(m, 14);    /* BOX 0.1 x 0.14, walls t1..t4 = 4, 6, 4, 6 mm */
    if (s) {
        /* Four wall rectangles (right, top, left, bottom), by hand (opposite
         * walls differing are refused: the centroid would be off the node
         * line) */
        const double a = 0.1, b = 0.14, t1 = 0.004, t2 = 0.006, t3 = 0.004, t4 = 0.006;
        const double hw = b - t2 - t4;                     /* side wall height */
        const double r[4][4] = {                           /* width, height, c1, c2 */
            {t1, hw, a / 2 - t1 / 2, (t4 - t2) / 2},
            {a, t2, 0, b / 2 - t2 / 2},
            {t3, hw, -a / 2 + t3 / 2, (t4 - t2) / 2},
            {a, t4, 0, -b / 2 + t4 / 2}};
        double A = 0, S1 = 0, S2 = 0;
        for (int k = 0; k < 4; k++) {
            A += r[k][0] * r[k][1];
            S1 += r[k][0] * r[k][1] * r[k][2];
            S2 += r[k][0] * r[k][1] * r[k][3];
        }
        const double c1 = S1 / A, c2 = S2 / A;
        double I11 = 0, I22 = 0;
        for (int k = 0; k < 4; k++) {
            const double ar = r[k][0] * r[k][1];
            I11 += r[k][0] * r[k][1] * r[k][1] * r[k][1] / 12 + ar * (r[k][3] - c2) * (r[k][3] - c2);
            I22 += r[k][1] * r[k][0] * r[k][0] * r[k][0] / 12 + ar * (r[k][2] - c1) * (r[k][2] - c1);
        }
        EXPECT_NEAR(s->area, A, 1e-13, 0);
        EXPECT_NEAR(s->Iy, I11, 1e-12, 0);
        EXPECT_NEAR(s->Iz, I22, 1e-12, 0);
        /* Bredt: 4 Am^2 / sum(l/t) on the mid-line 0.096 x 0.134. */
        const double wm = 0.096, hm = 0.134;
        EXPECT_NEAR(s->J, 4 * wm * wm * hm * hm / (hm / t1 + wm / t2 + hm / t3 + wm / t4),
                    1e-12, 0);
        EXPECT(s->orient[1] == 1);                   /* normalized (0, 2, 0) */
    }
    s = section_of(m, 15);                           /* GENERAL, E and G given */
    if (s) {
        EXPECT(s->area == 1e-3 && s->Iy == 2e-7 && s->Iz == 3e-7 && s->J == 4e-7);
        const fe_material *mat = fe_model_material(m, s->material);
        EXPECT_NEAR(mat->E, 70e9, 0, 0);
        EXPECT_NEAR(mat->nu, 0.3, 1e-12, 0);
        EXPECT(mat->rho == 2700);
    }

    /* Constraints, point masses, springs and couplings (internal layout). */
    EXPECT_EQ_INT(m->nspc, 6);      /* BOTTOM (4), 105, and 104 from the step */
    EXPECT_EQ_INT(m->npmass, 2);
    EXPECT(m->pmass[0].node == 200 && m->pmass[0].mass == 2.5);
    EXPECT(m->pmass[1].inertia[0] == 0.1 && m->pmass[1].inertia[2] == 0.3);
    EXPECT_EQ_INT(m->nspring, 2);
    EXPECT(m->spring[0].n1 == 201 && m->spring[0].c1 == 2 && m->spring[0].n2 == 0 &&
           m->spring[0].k == 1000);
    EXPECT(m->spring[1].n1 == 200 && m->spring[1].n2 == 201 && m->spring[1].k == 500);
    EXPECT_EQ_INT(m->nrbe2, 3);     /* rigid body + kinematic coupling in 2 DOF ranges */
    EXPECT(m->rbe2[0].node == 301 && m->rbe2[0].mask == FE_DOFS_ALL && m->rbe2[0].n == 4);
    EXPECT(m->rbe2[1].node == 302 && m->rbe2[1].mask == 0x07 && m->rbe2[1].n == 2);
    EXPECT(m->rbe2[2].mask == 0x38 && m->rbe2[2].n == 1 &&
           m->cpl_nodes[m->rbe2[2].first] == 11);
    EXPECT_EQ_INT(m->nrbe3, 1);
    EXPECT(m->rbe3[0].node == 300 && m->rbe3[0].n == 4);
    EXPECT(m->cpl_weights[m->rbe3[0].first + 1] == 2.0 &&
           m->cpl_weights[m->rbe3[0].first + 2] == 1.0);

    /* One warning lists what was ignored; one names formulation changes. */
    int ign = 0, form = 0;
    for (int i = 0; i < nwarn; i++) {
        if (strstr(warnings[i], "ignored (not supported)")) {
            ign++;
            EXPECT(!strstr(warnings[i], "*STEP") && !strstr(warnings[i], "*FREQUENCY"));
            EXPECT_STR_CONTAINS(warnings[i], "parameter CONTROLS of *SOLID SECTION");
        }
        if (strstr(warnings[i], "formulation")) {
            form++;
            EXPECT(strstr(warnings[i], "C3D20R") == NULL);   /* read as itself */
            EXPECT_STR_CONTAINS(warnings[i], "S4R -> S4");
        }
    }
    EXPECT_EQ_INT(ign, 1);
    EXPECT_EQ_INT(form, 1);
    fe_model_destroy(&m);
}

static void test_planar(fx_ctx *ctx)
{
    fe_model *m = NULL;
    EXPECT_OK(ctx, fe_model_read_inp(DATA_DIR "/planar.inp", NULL, &m, ctx));
    if (!m) return;
    EXPECT_EQ_INT(fe_model_dim(m), 2);
    EXPECT_EQ_INT(fe_model_nnodes(m), 7);
    EXPECT_EQ_INT(fe_model_nelements(m), 4);
    const fe_section *s = section_of(m, 1);
    EXPECT(s && s->kind == FE_SEC_PLANE_STRESS && s->thickness == 1.0);
    s = section_of(m, 4);
    EXPECT(s && s->kind == FE_SEC_TRUSS && s->area == 2e-4);
    s = section_of(m, 3);        /* in-plane bending of a 0.03 deep section: Iz */
    EXPECT(s && s->kind == FE_SEC_BEAM);
    if (s) {
        EXPECT_NEAR(s->Iz, 0.01 * 0.03 * 0.03 * 0.03 / 12, 1e-14, 0);
        EXPECT_NEAR(s->area, 3e-4, 1e-14, 0);
    }
    /* ENCASTRE keeps only the planar components UX UY RZ. */
    EXPECT_EQ_INT(m->nspc, 2);
    EXPECT_EQ_INT(m->spc[0].mask, 0x23);
    EXPECT_EQ_INT(m->spc[1].mask, 0x03);
    fe_model_destroy(&m);

    /* The dimension requested must match the deck's. */
    fe_read_opts o = {.dim = 3};
    EXPECT(fe_model_read_inp(DATA_DIR "/planar.inp", &o, &m, ctx) == FX_EINVAL);
    EXPECT(m == NULL);
    fx_ctx_clear(ctx);
}

/* ---- deck semantics ------------------------------------------------------
 * Steps scope their boundary conditions (CalculiX: they carry over to later
 * steps until *BOUNDARY, OP=NEW); what CalculiX accepts is read as it reads
 * it; non-elastic material data is named in one warning. */
static const char steps_deck[] =
    "Deck title written before the first keyword\n"          /* 1 */
    "** comment\n"
    "*HEADING\n"
    "title\n"
    "*NODE, NSET=ALL\n"                                        /* 5 */
    "1, 0, 0, 0\n"
    "2, 1.d0, 0, 0,\n"
    "3, 2D0, 0, , 9\n"                                         /* z empty, 9 ignored */
    "4, 3., 0, 0\n"
    "9, 4., 0, 0\n"                                            /* 10 */
    "*ELEMENT, TYPE=T3D2, ELSET=E\n"
    "1, 1, 2\n"
    "2, 2, 3\n"
    "3, 3, 4\n"
    "*MATERIAL, NAME=S\n"                                      /* 15 */
    "*ELASTIC, TYPE=ISO\n"
    "2.1D11, 0.3\n"
    "*PLASTIC\n"
    "200e6, 0\n"
    "*EXPANSION\n"                                             /* 20 */
    "1.2e-5\n"
    "*DENSITY\n"
    "7800\n"
    "*SOLIDSECTION, ELSET=E, MATERIAL=S\n"
    "1e-4\n"                                                   /* 25 */
    "*NSET, NSET=TIP\n"
    "4\n"
    "*RIGID BODY, NSET=TIP, REFNODE=9\n"
    "*BOUNDARY\n"
    "1, 1, 3\n"                                                /* 30 */
    "*STEP\n"
    "*STATIC\n"
    "*BOUNDARY\n"
    "3, 1, 1, 0.01\n"
    "*CLOAD\n"                                                 /* 35 */
    "2, 1, 5.\n"
    "*END STEP\n"
    "*STEP\n"
    "*FREQUENCY\n"
    "4\n"                                                      /* 40 */
    "*BOUNDARY\n"
    "2, 2, 3\n"
    "*END STEP\n"
    "*STEP\n"
    "*STATIC\n"                                                /* 45 */
    "*BOUNDARY, OP=NEW\n"
    "3, 1, 3\n"
    "*END STEP\n";

static unsigned spc_of(const fe_model *m, long node)
{
    unsigned mask = 0;
    for (size_t i = 0; i < m->nspc; i++)
        if (m->spc[i].node == node) mask |= m->spc[i].mask;
    return mask;
}

static void test_steps(fx_ctx *ctx)
{
    char path[400];
    snprintf(path, sizeof path, "%s/steps.inp", tmpdir);
    FILE *fp = fopen(path, "wb");
    EXPECT(fp != NULL);
    if (!fp) return;
    fputs(steps_deck, fp);
    fclose(fp);
    /* step: 0 = the first *FREQUENCY (2); want[] = masks of nodes 1, 2, 3 */
    static const struct { int step; unsigned want[3]; } cases[] = {
        {0, {0x07, 0x06, 0x01}},    /* model data + steps 1 and 2 */
        {1, {0x07, 0x00, 0x01}},    /* model data + step 1 (a prescribed value fixes) */
        {2, {0x07, 0x06, 0x01}},
        {3, {0x00, 0x00, 0x07}},    /* OP=NEW drops every earlier one */
    };
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        const fe_read_opts o = {.step = cases[c].step};
        fe_model *m = NULL;
        nwarn = 0;
        EXPECT_OK(ctx, fe_model_read_inp(path, &o, &m, ctx));
        if (!m) continue;
        for (long n = 1; n <= 3; n++) EXPECT_EQ_INT(spc_of(m, n), cases[c].want[n - 1]);
        if (c == 0) {
            const double *x = fe_model_node_xyz(m, (size_t)fe_model_node_index(m, 3));
            EXPECT(x && x[0] == 2.0 && x[2] == 0.0);
            x = fe_model_node_xyz(m, (size_t)fe_model_node_index(m, 2));
            EXPECT(x && x[0] == 1.0);
            EXPECT(fe_model_material(m, 0)->E == 2.1e11);
            EXPECT(section_of(m, 1) && section_of(m, 1)->area == 1e-4);
            EXPECT(m->nrbe2 == 1 && m->rbe2[0].node == 9);
            int nonel = 0, ign = 0;
            for (int i = 0; i < nwarn; i++) {
                if (strstr(warnings[i], "non-elastic material data ignored")) {
                    nonel++;
                    EXPECT_STR_CONTAINS(warnings[i], "*PLASTIC (line 18)");
                    EXPECT_STR_CONTAINS(warnings[i], "*EXPANSION (line 20)");
                }
                if (strstr(warnings[i], "ignored (not supported)")) {
                    ign++;
                    EXPECT_STR_CONTAINS(warnings[i], "text before the first keyword (line 1)");
                    EXPECT_STR_CONTAINS(warnings[i], "fields after z on *NODE lines (line 8)");
                    EXPECT(!strstr(warnings[i], "CLOAD") && !strstr(warnings[i], "STEP") &&
                           !strstr(warnings[i], "PLASTIC"));
                }
            }
            EXPECT_EQ_INT(nonel, 1);
            EXPECT_EQ_INT(ign, 1);
        }
        fe_model_destroy(&m);
    }
}

/* ---- bad decks ---------------------------------------------------------- */
#define NODES2 "*NODE\n1, 0, 0, 0\n2, 1, 0, 0\n"
#define MAT "*MATERIAL, NAME=S\n*ELASTIC\n2e11, 0.3\n*DENSITY\n7800\n"
#define TRUSS NODES2 "*ELEMENT, TYPE=T3D2, ELSET=E\n1, 1, 2\n"
#define MODEL TRUSS MAT "*SOLID SECTION, ELSET=E, MATERIAL=S\n1e-4\n"   /* 12 lines */

/* A cyclic symmetry tie of node 1 (dependent) to node 2 about the z axis
 * through (0, -5, 0) (lines 13-20), and a step of nodal diameter k. */
#define CYC_SURF "*SURFACE, NAME=A, TYPE=NODE\n1\n*SURFACE, NAME=B, TYPE=NODE\n2\n"
#define CYC_TIE(tol) "*TIE, NAME=T, CYCLIC SYMMETRY, POSITION TOLERANCE=" #tol "\nA, B\n"
#define CYC_MODEL "*CYCLIC SYMMETRY MODEL, N=12, NGRAPH=2\n0, -5, 0, 0, -5, 1\n"
#define CYC_STEP(k) "*STEP\n*FREQUENCY\n*SELECT CYCLIC SYMMETRY MODES, NMIN=" #k "\n" \
    "*END STEP\n"

static const bad_file bad[] = {
    {"empty", "", FX_EPARSE, 1, "empty deck"},
    {"only comments", "** nothing\n\n", FX_EPARSE, 1, "empty deck"},
    {"data first", "1, 2, 3\n", FX_EPARSE, 1, "expected a keyword line"},
    {"star alone", "*\n", FX_EPARSE, 1, "expected a keyword name"},
    {"duplicate node", "*NODE\n1, 0, 0, 0\n** c\n1, 1, 0, 0\n", FX_EPARSE, 4,
     "node 1 is defined twice"},
    {"nan", "*NODE\n1, nan, 0, 0\n", FX_EPARSE, 2, "expected a finite number, got 'nan'"},
    {"inf", "*NODE\n1, 0, 1e999, 0\n", FX_EPARSE, 2, "field 3 (coordinate)"},
    {"node word", "*NODE\n1, 0, zero, 0\n", FX_EPARSE, 2, "got 'zero'"},
    {"node id", "*NODE\n0, 0, 0, 0\n", FX_EPARSE, 2, "is not positive"},
    {"no nodes", "*HEADING\nx\n", FX_EPARSE, 0, "defines no nodes"},
    {"node system", "*NODE, SYSTEM=C\n1, 0, 0, 0\n", FX_EUNSUP, 1, "SYSTEM=C"},
    {"unknown type", NODES2 "*ELEMENT, TYPE=XYZ9\n1, 1, 2\n", FX_EUNSUP, 4,
     "unknown or unsupported element type"},
    {"B22", NODES2 "*ELEMENT, TYPE=B22\n1, 1, 2, 3\n", FX_EUNSUP, 4,
     "planar 3-node beams"},
    {"B32 short", NODES2 "*NODE\n3, 2, 0, 0\n*ELEMENT, TYPE=B32\n1, 1, 2\n", FX_EPARSE, 7,
     "expected 3 node numbers, got 2"},
    {"transform type", NODES2 "*NSET, NSET=A\n1\n*TRANSFORM, NSET=A, TYPE=S\n"
     "1, 0, 0, 0, 1, 0\n", FX_EUNSUP, 6, "TYPE=S: not supported"},
    {"transform set", NODES2 "*TRANSFORM, NSET=NOPE\n1, 0, 0, 0, 1, 0\n", FX_EPARSE, 4,
     "node set 'NOPE' is not defined"},
    {"transform axes", NODES2 "*NSET, NSET=A\n1\n*TRANSFORM, NSET=A\n1, 0, 0, 2, 0, 0\n",
     FX_EPARSE, 7, "b not parallel to a"},
    {"transform lines", NODES2 "*NSET, NSET=A\n1\n*TRANSFORM, NSET=A\n1, 0, 0, 0, 1, 0\n"
     "1, 0, 0, 0, 1, 0\n", FX_EPARSE, 8, "expected one data line"},
    {"transform on axis", MODEL "*NSET, NSET=A\n1\n*TRANSFORM, NSET=A, TYPE=C\n"
     "0, 0, 0, 1, 0, 0\n*BOUNDARY\nA, 1\n", FX_EPARSE, 18, "node 1 lies on the axis"},
    {"transform rotations", MODEL "*NSET, NSET=A\n1\n*TRANSFORM, NSET=A\n"
     "0, 1, 0, 0, 0, 1\n*BOUNDARY\nA, 4\n", FX_EUNSUP, 18, "some of its local rotations"},
    {"transform equation", MODEL "*NSET, NSET=A\n1\n*TRANSFORM, NSET=A\n"
     "0, 1, 0, 0, 0, 1\n*EQUATION\n2\n1, 1, 1., 2, 1, -1.\n", FX_EUNSUP, 19,
     "equations in local axes are not supported"},
    {"open box", NODES2 "*ELEMENT, TYPE=B31, ELSET=E\n1, 1, 2\n" MAT
     "*BEAM GENERAL SECTION, ELSET=E, MATERIAL=S, SECTION=BOX\n25, 50, 1e-4, 3, 3, 3\n",
     FX_EUNSUP, 11, "make an open profile (closed-cell torsion J = 10.4 below"},
    {"box offset", NODES2 "*ELEMENT, TYPE=B31, ELSET=E\n1, 1, 2\n" MAT
     "*BEAM SECTION, ELSET=E, MATERIAL=S, SECTION=BOX\n25, 50, 2, 3, 4, 3\n0, 0, 1\n",
     FX_EUNSUP, 11, "opposite walls that differ put the centroid off the node line"},
    {"shell orientation aniso", NODES2 "*NODE\n3, 0, 1, 0\n*ELEMENT, TYPE=S3, ELSET=E\n"
     "1, 1, 2, 3\n*ORIENTATION, NAME=O\n1, 0, 0, 0, 1, 0\n*MATERIAL, NAME=A\n"
     "*ELASTIC, TYPE=ORTHO\n1,0,1,0,0,1,1,1,\n1\n*SHELL SECTION, ELSET=E, MATERIAL=A, "
     "ORIENTATION=O\n0.01\n", FX_EUNSUP, 14, "only solid elements take anisotropic"},
    {"no type", NODES2 "*ELEMENT, ELSET=E\n1, 1, 2\n", FX_EPARSE, 4,
     "expected the parameter TYPE="},
    {"missing node", NODES2 "*ELEMENT, TYPE=T3D2\n1, 1, 2\n7, 1, 99\n", FX_EPARSE, 6,
     "node 99 is not defined"},
    {"short element", NODES2 "*NODE\n3,0,1,0\n*ELEMENT, TYPE=C3D4\n1, 1, 2, 3\n",
     FX_EPARSE, 7, "expected 4 node numbers, got 3"},
    {"short element before keyword",
     NODES2 "*ELEMENT, TYPE=C3D4\n1, 1, 2\n*NODE\n3, 0, 1, 0\n", FX_EPARSE, 5,
     "expected 4 node numbers, got 2"},
    {"repeated node", NODES2 "*ELEMENT, TYPE=T3D2\n1, 1, 1\n", FX_EPARSE, 5,
     "lists node 1 twice"},
    {"negative element", NODES2 "*ELEMENT, TYPE=T3D2\n-1, 1, 2\n", FX_EPARSE, 5,
     "is not positive"},
    {"duplicate element", TRUSS "2, 1, 2\n1, 2, 1\n", FX_EPARSE, 7,
     "element 1 is defined twice"},
    {"no section", TRUSS MAT, FX_EINVAL, 0, "element 1 (" },
    {"missing material", TRUSS "*SOLID SECTION, ELSET=E, MATERIAL=FOO\n1e-4\n", FX_EPARSE,
     6, "material 'FOO' is not defined"},
    {"missing elset", TRUSS MAT "*SOLID SECTION, ELSET=NOPE, MATERIAL=S\n1e-4\n",
     FX_EPARSE, 11, "element set 'NOPE' is not defined"},
    {"truss no area", TRUSS MAT "*SOLID SECTION, ELSET=E, MATERIAL=S\n", FX_EPARSE, 11,
     "cross-section area"},
    {"no elastic", TRUSS "*MATERIAL, NAME=S\n*DENSITY\n1\n*SOLID SECTION, ELSET=E, "
     "MATERIAL=S\n1e-4\n", FX_EPARSE, 6, "has no *ELASTIC"},
    {"shell on truss", TRUSS MAT "*SHELL SECTION, ELSET=E, MATERIAL=S\n0.01\n", FX_EPARSE,
     11, "trusses take *SOLID SECTION"},
    {"elastic outside", "*ELASTIC\n1, 0.3\n", FX_EPARSE, 1, "outside a *MATERIAL"},
    {"bad nu", "*MATERIAL, NAME=A\n*ELASTIC\n2e11, 0.6\n", FX_EPARSE, 2, "-1 < nu < 0.5"},
    {"temperature table", NODES2 "*MATERIAL, NAME=A\n*ELASTIC\n2e11, 0.3, 20\n"
     "2e11, 0.3, 100\n", FX_EUNSUP, 5, "*ELASTIC: temperature-dependent data needs the "
     "temperature: no *INITIAL CONDITIONS, TYPE=TEMPERATURE gives it"},
    {"table order", NODES2 "*MATERIAL, NAME=A\n*ELASTIC\n2e11, 0.3, 100\n2e11, 0.3, 20\n"
     "*INITIAL CONDITIONS, TYPE=TEMPERATURE\n1, 50\n2, 50\n", FX_EPARSE, 5,
     "the temperatures of the table must increase (set 2: 20 after 100)"},
    {"table temperatures differ", NODES2 "*MATERIAL, NAME=A\n*DENSITY\n1, 20\n2, 100\n"
     "*INITIAL CONDITIONS, TYPE=TEMPERATURE\n1, 50\n2, 60\n", FX_EUNSUP, 8,
     "the temperatures differ; temperature-dependent material data ("},
    {"table some nodes", TRUSS "*MATERIAL, NAME=A\n*DENSITY\n1, 20\n2, 100\n"
     "*INITIAL CONDITIONS, TYPE=TEMPERATURE\n1, 50\n", FX_EUNSUP, 10,
     "node 2 of an element has no initial temperature"},
    {"table step temperature", NODES2 "*MATERIAL, NAME=A\n*DENSITY\n1, 20\n2, 100\n"
     "*INITIAL CONDITIONS, TYPE=TEMPERATURE\n1, 50\n2, 50\n*STEP\n*FREQUENCY\n"
     "*TEMPERATURE\n1, 70\n*END STEP\n", FX_EUNSUP, 13, "*TEMPERATURE: temperatures of a "
     "step with the temperature-dependent material data"},
    {"orthotropic", "*MATERIAL, NAME=A\n*ELASTIC, TYPE=ENGINEERING CONSTANTS\n1\n",
     FX_EPARSE, 2, "expected 9 values (E1 E2 E3 nu12 nu13 nu23 G12 G13 G23), got 1"},
    {"duplicate material", MAT MAT, FX_EPARSE, 6, "'S' is defined twice (first at"},
    {"boundary node", NODES2 "*BOUNDARY\n77, 1, 3\n", FX_EPARSE, 5,
     "node 77 is not defined"},
    {"boundary set", NODES2 "*BOUNDARY\nFIXED, 1, 3\n", FX_EPARSE, 5,
     "node set 'FIXED' is not defined"},
    {"boundary dofs", NODES2 "*BOUNDARY\n1, 3, 7\n", FX_EPARSE, 5, "last dof <= 6"},
    {"boundary op", NODES2 "*BOUNDARY, OP=ADD\n1, 1\n", FX_EPARSE, 4,
     "expected OP=MOD or OP=NEW"},
    {"fortran exponent", "*NODE\n1, 1.d0d, 0, 0\n", FX_EPARSE, 2,
     "expected a finite number, got '1.d0d'"},
    {"step unclosed", NODES2 "*STEP\n*STATIC\n*STEP\n", FX_EPARSE, 6,
     "has no *END STEP"},
    {"end step alone", NODES2 "*END STEP\n", FX_EPARSE, 4, "*END STEP without a *STEP"},
    {"procedure outside", NODES2 "*FREQUENCY\n5\n", FX_EPARSE, 4,
     "*FREQUENCY outside a *STEP"},
    {"two procedures", NODES2 "*STEP\n*STATIC\n*FREQUENCY\n", FX_EPARSE, 6,
     "the step of line 4 already is a *STATIC"},
    {"unknown keyword", NODES2 "*FOO BAR, X=1\n1, 2\n", FX_EUNSUP, 4,
     "*FOO BAR: keyword not read by flexcms (refused: skipping it might change"},
    {"tie", NODES2 "*TIE, NAME=T\nA, B\n", FX_EUNSUP, 4, "*TIE: tied surfaces"},
    {"cyclic tie alone", NODES2 "*TIE, NAME=T, CYCLIC SYMMETRY\nA, B\n", FX_EPARSE, 4,
     "no *CYCLIC SYMMETRY MODEL uses it"},
    {"cyclic tie line", NODES2 "*TIE, NAME=T, CYCLIC SYMMETRY\nA\n", FX_EPARSE, 4,
     "expected a data line 'dependent surface, independent surface'"},
    {"multistage", NODES2 "*TIE, NAME=T, MULTISTAGE\nA, B\n", FX_EUNSUP, 4,
     "*TIE, MULTISTAGE: multistage cyclic symmetry"},
    {"cyclic N", NODES2 "*CYCLIC SYMMETRY MODEL, N=1, TIE=T\n0,0,0,0,0,1\n", FX_EPARSE, 4,
     "N=1: expected the number of sectors"},
    {"cyclic axis", NODES2 "*CYCLIC SYMMETRY MODEL, N=12, TIE=T\n0,0,0,0,0,0\n", FX_EPARSE,
     5, "two distinct points a and b on the cylinder's axis"},
    {"cyclic no select", MODEL CYC_SURF CYC_TIE(1.) CYC_MODEL "*STEP\n*FREQUENCY\n"
     "*END STEP\n", FX_EUNSUP, 19, "only *FREQUENCY steps with *SELECT CYCLIC SYMMETRY "
     "MODES"},
    {"cyclic select range", NODES2 "*STEP\n*FREQUENCY\n*SELECT CYCLIC SYMMETRY MODES, "
     "NMIN=3, NMAX=2\n", FX_EPARSE, 6, "NMAX=2 is below NMIN=3"},
    {"cyclic diameter", MODEL CYC_SURF CYC_TIE(1.) CYC_MODEL CYC_STEP(7), FX_EPARSE, 23,
     "nodal diameter 7 exceeds N/2 = 6"},
    {"cyclic angle", MODEL CYC_SURF CYC_TIE(1.) CYC_MODEL CYC_STEP(1), FX_EPARSE, 19,
     "are 11.3099 degrees apart about the axis, expected 360/N = 30"},
    {"cyclic tolerance", MODEL CYC_SURF CYC_TIE(0.01) CYC_MODEL CYC_STEP(1), FX_EUNSUP, 17,
     "lies 0.099 from the nearest independent node 2 in (r, z), more than the position "
     "tolerance 0.01"},
    {"cyclic faces", MODEL "*SURFACE, NAME=A\nE, S1\n*SURFACE, NAME=B, TYPE=NODE\n2\n"
     CYC_TIE(1.) CYC_MODEL CYC_STEP(1), FX_EUNSUP, 17, "surface 'A' is made of element "
     "faces"},
    {"cyclic surface", MODEL CYC_TIE(1.) CYC_MODEL CYC_STEP(1), FX_EPARSE, 13,
     "surface 'A' is not defined"},
    {"cyclic boundary", MODEL CYC_SURF CYC_TIE(1.) CYC_MODEL "*BOUNDARY\n1, 1\n" CYC_STEP(1),
     FX_EUNSUP, 22, "node 1 is a dependent node of the cyclic symmetry tie of line 17"},
    {"mpc", NODES2 "*MPC\nPLANE, 1, 2\n", FX_EUNSUP, 4, "nonlinear multi-point"},
    {"surface coupling", NODES2 "*COUPLING, REF NODE=1, SURFACE=S, CONSTRAINT NAME=C\n"
     "*KINEMATIC\n1, 3\n", FX_EUNSUP, 4, "surface-based couplings"},
    {"initial stress", NODES2 "*INITIAL CONDITIONS, TYPE=STRESS\n1, 1e6\n", FX_EUNSUP, 4,
     "TYPE=STRESS: initial stress"},
    {"plastic outside", NODES2 "*PLASTIC\n200e6, 0\n", FX_EPARSE, 4,
     "*PLASTIC outside a *MATERIAL"},
    {"hyperelastic", "*MATERIAL, NAME=R\n*HYPERELASTIC, NEO HOOKE\n1, 2\n", FX_EUNSUP, 2,
     "only linear elastic materials"},
    {"model change", MODEL "*STEP\n*FREQUENCY\n*MODEL CHANGE, TYPE=ELEMENT, REMOVE\nE\n"
     "*END STEP\n", FX_EUNSUP, 15, "*MODEL CHANGE: changing the model in a step"},
    {"perturbation pressure", MODEL "*STEP\n*STATIC\n*DLOAD\nE, P1, 10.\n*END STEP\n"
     "*STEP, PERTURBATION\n*FREQUENCY\n5\n*END STEP\n", FX_EUNSUP, 16,
     "*DLOAD P1: this load of the step of line 13 cannot preload the *STEP, PERTURBATION "
     "of line 18"},
    {"perturbation amplitude", MODEL "*STEP\n*STATIC\n*CLOAD, AMPLITUDE=A\n2, 1, 10.\n"
     "*END STEP\n*STEP, PERTURBATION\n*FREQUENCY\n5\n*END STEP\n", FX_EUNSUP, 15,
     "*CLOAD, AMPLITUDE: this load"},
    {"perturbation two steps", MODEL "*STEP\n*STATIC\n*CLOAD\n2, 1, 10.\n*END STEP\n"
     "*STEP\n*STATIC\n*CLOAD\n2, 2, 10.\n*END STEP\n*STEP, PERTURBATION\n*FREQUENCY\n5\n"
     "*END STEP\n", FX_EUNSUP, 18, "a second loaded step (the first: line 13)"},
    {"perturbation supports", MODEL "*STEP\n*STATIC\n*CLOAD\n2, 1, 10.\n*END STEP\n"
     "*STEP, PERTURBATION\n*FREQUENCY\n5\n*BOUNDARY\n2, 2\n*END STEP\n", FX_EUNSUP, 22,
     "node 2 is held here but not in the step of line 13"},
    {"cload dof", MODEL "*STEP\n*STATIC\n*CLOAD\n2, 7, 10.\n*END STEP\n", FX_EPARSE, 16,
     "*CLOAD: expected a DOF 1..6 (forces 1-3, moments 4-6), got 7"},
    {"cload fields", MODEL "*STEP\n*STATIC\n*CLOAD\n2, 1, 10., 0, 5\n*END STEP\n",
     FX_EPARSE, 16, "'node or set, dof, value[, imaginary part]'"},
    {"cload node", MODEL "*STEP\n*STATIC\n*CLOAD\n9, 1, 10.\n*END STEP\n", FX_EPARSE, 16,
     "node 9 is not defined"},
    {"cload value", MODEL "*STEP\n*STATIC\n*CLOAD\n2, 1, ten\n*END STEP\n", FX_EPARSE, 16,
     "value"},
    {"cload op", MODEL "*STEP\n*STATIC\n*CLOAD, OP=ADD\n2, 1, 10.\n*END STEP\n", FX_EPARSE,
     15, "*CLOAD, OP=ADD: expected OP=MOD or OP=NEW"},
    {"dload set", MODEL "*STEP\n*STATIC\n*DLOAD\nX, GRAV, 9.81, 0, 0, -1\n*END STEP\n",
     FX_EPARSE, 16, "*DLOAD: element set 'X' is not defined"},
    {"dload fields", MODEL "*STEP\n*STATIC\n*DLOAD\nE, GRAV, 9.81, 0, 0\n*END STEP\n",
     FX_EPARSE, 16, "nz"},
    {"dload extra", MODEL "*STEP\n*STATIC\n*DLOAD\nE, GRAV, 9.81, 0, 0, -1, 3\n*END STEP\n",
     FX_EPARSE, 16, "'set, GRAV, g, nx, ny, nz'"},
    {"dload axis", MODEL "*STEP\n*STATIC\n*DLOAD\nE, CENTRIF, 1e4, 0, 0, 0, 0, 0, 0\n"
     "*END STEP\n", FX_EPARSE, 16, "*DLOAD CENTRIF: the axis is the zero vector"},
    {"dload short", MODEL "*STEP\n*STATIC\n*DLOAD\nE\n*END STEP\n", FX_EPARSE, 16,
     "*DLOAD: expected 'element set, load type, values'"},
    {"nlgeom preload", MODEL "*STEP, NLGEOM\n*STATIC\n*END STEP\n*STEP\n*FREQUENCY\n"
     "*END STEP\n", FX_EUNSUP, 13, "*STEP, NLGEOM: the geometrically nonlinear step"},
    {"contact after static", MODEL "*CONTACT PAIR, INTERACTION=I\nA, B\n*STEP\n*STATIC\n"
     "*END STEP\n*STEP\n*FREQUENCY\n*END STEP\n", FX_EUNSUP, 13,
     "*CONTACT PAIR: contact is not supported"},
    {"boundary type", NODES2 "*BOUNDARY\n1, CLAMPED\n", FX_EPARSE, 5, "ENCASTRE, PINNED"},
    {"generate huge", NODES2 "*NSET, NSET=A, GENERATE\n1, 1000000000000, 1\n", FX_EPARSE,
     5, "spans more than 1e8"},
    {"generate order", NODES2 "*NSET, NSET=A, GENERATE\n5, 1\n", FX_EPARSE, 5,
     "first <= last"},
    {"nset undefined node", NODES2 "*NSET, NSET=A\n1, 2, 3\n", FX_EPARSE, 5,
     "node 3 is not defined"},
    {"elset name", TRUSS "*ELSET, ELSET=B\nE, F\n", FX_EPARSE, 7,
     "'F' is neither an element number nor a defined element set"},
    {"include missing", "*INCLUDE, INPUT=does_not_exist.inp\n", FX_EIO, 0, "cannot open"},
    {"include device", "*INCLUDE, INPUT=/dev/zero\n", FX_EINVAL, 1, "not a regular file"},
    {"include self", "*INCLUDE, INPUT=include_self.inp\n", FX_EPARSE, 1,
     "nested deeper than 16"},
    {"planar and spatial", NODES2 "*NODE\n3, 0, 1, 0\n4, 0, 0, 1\n"
     "*ELEMENT, TYPE=CPS3, ELSET=P\n1, 1, 2, 3\n*ELEMENT, TYPE=C3D4\n2, 1, 2, 3, 4\n" MAT
     "*SOLID SECTION, ELSET=P, MATERIAL=S\n", FX_EPARSE, 16,
     "has a section here, beside spatial type C3D4"},
    {"planar z", "*NODE\n1, 0, 0, 0\n2, 1, 0, 0.5\n3, 0, 1, 0\n*ELEMENT, TYPE=CPS3, "
     "ELSET=E\n1, 1, 2, 3\n" MAT "*SOLID SECTION, ELSET=E, MATERIAL=S\n", FX_EPARSE, 0,
     "planar model: node 2 has z = 0.5"},
    {"rect dims", NODES2 "*ELEMENT, TYPE=B31, ELSET=E\n1, 1, 2\n" MAT
     "*BEAM SECTION, ELSET=E, MATERIAL=S, SECTION=RECT\n0.01\n", FX_EPARSE, 11,
     "RECT: expected 'a, b' > 0"},
    {"box walls", NODES2 "*ELEMENT, TYPE=B31, ELSET=E\n1, 1, 2\n" MAT
     "*BEAM SECTION, ELSET=E, MATERIAL=S, SECTION=BOX\n0.1, 0.1, 0.06, 0.01, 0.06, 0.01\n",
     FX_EPARSE, 11, "t1 + t3 < a"},
    {"beam shape", NODES2 "*ELEMENT, TYPE=B31, ELSET=E\n1, 1, 2\n" MAT
     "*BEAM SECTION, ELSET=E, MATERIAL=S, SECTION=HEX\n0.1\n", FX_EUNSUP, 11,
     "SECTION=HEX"},
    {"beam zero n1", NODES2 "*ELEMENT, TYPE=B31, ELSET=E\n1, 1, 2\n" MAT
     "*BEAM SECTION, ELSET=E, MATERIAL=S, SECTION=CIRC\n0.1\n0, 0, 0\n", FX_EPARSE, 11,
     "zero vector"},
    {"shell offset", NODES2 "*SHELL SECTION, ELSET=E, MATERIAL=S, OFFSET=0.5\n0.01\n",
     FX_EUNSUP, 4, "OFFSET=0.5"},
    {"mass type", TRUSS "*MASS, ELSET=E\n1.0\n", FX_EPARSE, 6, "is not of type MASS"},
    {"spring lines", NODES2 "*ELEMENT, TYPE=SPRING1, ELSET=K\n5, 1\n*SPRING, ELSET=K\n1\n",
     FX_EPARSE, 6, "expected two data lines"},
    {"binary", "*NODE\n1, 0\0\x7f\xff, 0\n", FX_EPARSE, 2, "NUL byte"},
    {"ref node", NODES2 "*RIGID BODY, REF NODE=9, NSET=X\n", FX_EPARSE, 4,
     "REF NODE=9: node 9 is not defined"},
    {"dcoup weight", NODES2 "*ELEMENT, TYPE=DCOUP3D, ELSET=D\n9, 1\n"
     "*DISTRIBUTING COUPLING, ELSET=D\n2, -1\n", FX_EPARSE, 7, "weight -1 is not positive"},
    {"C3D8R", NODES2 "*ELEMENT, TYPE=C3D8R\n1, 1, 2\n", FX_EUNSUP, 4,
     "hourglass control is not implemented"},
    {"ortho not definite", NODES2 "*MATERIAL, NAME=A\n*ELASTIC, TYPE=ORTHO\n"
     "1, 2, 1, 0, 0, 1, 1, 1, 1\n", FX_EPARSE, 5, "the stiffness is not positive "
     "(semi)definite"},
    {"engineering E1", NODES2 "*MATERIAL, NAME=A\n*ELASTIC, TYPE=ENGINEERING CONSTANTS\n"
     "0, 1, 1, 0.3, 0.3, 0.3, 1,\n1, 1\n", FX_EPARSE, 5, "expected E1, E2, E3, G12"},
    {"aniso short", NODES2 "*MATERIAL, NAME=A\n*ELASTIC, TYPE=ANISO\n1, 2, 3\n",
     FX_EPARSE, 5, "expected 21 values (D1111 ... D2323), got 3"},
    {"ortho table", NODES2 "*MATERIAL, NAME=A\n*ELASTIC, TYPE=ORTHO\n1,0,1,0,0,1,1,1,\n"
     "1, 20\n2,0,2,0,0,2,2,2,\n2, 30\n", FX_EUNSUP, 5, "*ELASTIC, TYPE=ORTHO: "
     "temperature-dependent data needs the temperature"},
    {"ortho set long", NODES2 "*MATERIAL, NAME=A\n*ELASTIC, TYPE=ORTHO\n1,0,1,0,0,1,1,1,\n"
     "1, 20, 5\n", FX_EPARSE, 7, "expected 9 values (D1111"},
    {"elastic type", NODES2 "*MATERIAL, NAME=A\n*ELASTIC, TYPE=CUBIC\n1\n", FX_EUNSUP, 5,
     "expected ISO, ORTHO, ENGINEERING CONSTANTS or ANISO"},
    {"orientation parallel", NODES2 "*ORIENTATION, NAME=O\n1, 0, 0, 2, 0, 0\n", FX_EPARSE,
     5, "b not parallel to a"},
    {"orientation axis", NODES2 "*ORIENTATION, NAME=O, SYSTEM=CYLINDRICAL\n"
     "1, 1, 1, 1, 1, 1\n", FX_EPARSE, 5, "two distinct points a and b"},
    {"orientation rotation", NODES2 "*ORIENTATION, NAME=O\n1, 0, 0, 0, 1, 0\n4, 30\n",
     FX_EPARSE, 6, "the rotation axis 4 is not 1, 2 or 3"},
    {"orientation undefined", TRUSS MAT "*SOLID SECTION, ELSET=E, MATERIAL=S, "
     "ORIENTATION=X\n1e-4\n", FX_EPARSE, 11, "orientation 'X' is not defined"},
    {"nodal thickness", NODES2 "*NODAL THICKNESS\n1, -2\n", FX_EPARSE, 5,
     "thickness -2 is not positive"},
    {"nodal thickness node", NODES2 "*NODAL THICKNESS\n9, 1\n", FX_EPARSE, 5,
     "node 9 is not defined"},
    /* without the parameter, CalculiX 2.20 ignores them and older versions
     * used them: line 11 is the *NODAL THICKNESS */
    {"nodal thickness unused", NODES2 "3, 1, 1, 0\n4, 0, 1, 0\n*ELEMENT, TYPE=S4, ELSET=E\n"
     "1, 1, 2, 3, 4\n" MAT "*SHELL SECTION, ELSET=E, MATERIAL=S\n0.01\n"
     "*NODAL THICKNESS\n1, 0.02\n", FX_EUNSUP, 15, "deck means two models"},
    {"nodal thickness missing", NODES2 "3, 1, 1, 0\n4, 0, 1, 0\n*ELEMENT, TYPE=S4, "
     "ELSET=E\n1, 1, 2, 3, 4\n" MAT "*SHELL SECTION, ELSET=E, MATERIAL=S, NODAL "
     "THICKNESS\n\n*NODAL THICKNESS\n1, 0.02\n2, 0.02\n4, 0.02\n", FX_EPARSE, 13,
     "node 3 of element 1 has no *NODAL THICKNESS"},
    {"equation count", NODES2 "*EQUATION\n1\n1, 1, 1.0\n", FX_EPARSE, 5,
     "expected at least 2 terms, got 1"},
    {"equation short", NODES2 "*EQUATION\n3\n1, 1, 1.0, 2, 1, -1.0\n", FX_EPARSE, 4,
     "expected 3 terms 'node, dof, coefficient', got 2"},
    {"equation fields", NODES2 "*EQUATION\n2\n1, 1, 1.0, 2, 1\n", FX_EPARSE, 6,
     "expected terms 'node, dof, coefficient' (2 of 2 left), got 5 fields"},
    {"equation dof", NODES2 "*EQUATION\n2\n1, 7, 1.0, 2, 1, -1\n", FX_EPARSE, 6,
     "dof 7: expected 1..6"},
    {"equation zero", NODES2 "*EQUATION\n2\n1, 1, 0, 2, 1, -1\n", FX_EPARSE, 6,
     "the first term's coefficient (of the dependent DOF) is 0"},
    {"equation node", NODES2 "*EQUATION\n2\n1, 1, 1, 9, 1, -1\n", FX_EPARSE, 6,
     "node 9 is not defined"},
    {"equation twice", NODES2 "*EQUATION\n2\n1, 1, 1, 1, 1, -1\n", FX_EPARSE, 6,
     "the dependent DOF UX appears twice"},
    {"equation set", NODES2 "*NSET, NSET=B\n1, 2\n*EQUATION\n2\nB, 1, 1, 2, 1, -1\n",
     FX_EUNSUP, 8, "equations between node sets are not supported"},
    {"equation empty", NODES2 "*EQUATION\n*STEP\n", FX_EPARSE, 4,
     "expected the number of terms"},
    {"springa stiffness", NODES2 "*ELEMENT, TYPE=SPRINGA, ELSET=S\n1, 1, 2\n"
     "*SPRING, ELSET=S\n", FX_EPARSE, 6, "the stiffness of the SPRINGA elements"},
    {"dashpot set", NODES2 "*ELEMENT, TYPE=SPRINGA, ELSET=S\n1, 1, 2\n"
     "*DASHPOT, ELSET=S\n\n1e-5\n", FX_EPARSE, 6, "is not of type DASHPOTA"},
};

/* Read options that refuse: a step the deck does not have; strict reading
 * of an element type read with another formulation. */
static void test_bad_opts(fx_ctx *ctx)
{
    static const bad_file step = {"step range", MODEL "*STEP\n*FREQUENCY\n*END STEP\n",
                                  FX_EINVAL, 0, "step 2: the deck has 1 step"};
    static const bad_file strict = {"strict", NODES2 "*NODE\n3,0,1,0\n4,0,0,1\n5,1,1,0\n"
                                    "6,1,0,1\n7,0,1,1\n8,1,1,1\n*ELEMENT, TYPE=C3D8I\n"
                                    "1, 1, 2, 5, 3, 4, 6, 8, 7\n", FX_EUNSUP, 11,
                                    "TYPE=C3D8I: read with another formulation here"};
    static const bad_file strict_pre = {"strict preload", MODEL "*STEP\n*STATIC\n*CLOAD\n"
                                        "2, 1, 10.\n*END STEP\n*STEP, PERTURBATION\n"
                                        "*FREQUENCY\n5\n*END STEP\n", FX_EUNSUP, 18,
                                        "modes about the preload of the step of line 13 "
                                        "are not supported with --strict"};
    char path[400];
    const fe_read_opts o1 = {.step = 2}, o2 = {.strict = 1};
    snprintf(path, sizeof path, "%s/bad_step.inp", tmpdir);
    check_bad_file(&step, path, strlen(step.text), &o1, "deck", ctx);
    snprintf(path, sizeof path, "%s/bad_strict.inp", tmpdir);
    check_bad_file(&strict, path, strlen(strict.text), &o2, "deck", ctx);
    snprintf(path, sizeof path, "%s/bad_strict_pre.inp", tmpdir);
    check_bad_file(&strict_pre, path, strlen(strict_pre.text), &o2, "deck", ctx);
}

/* NSET and ELSET GENERATE over a huge range: the work follows the ids
 * defined (30 lines of 1, 99999999, 1 took 31 s when each id was tried;
 * the alarm in main fails the test if it comes back), ids in order. */
static void test_generate_range(fx_ctx *ctx)
{
    char path[400];
    snprintf(path, sizeof path, "%s/generate.inp", tmpdir);
    FILE *fp = fopen(path, "wb");
    fputs("*NODE\n13, 0, 0\n1, 0, 0\n2, 1, 0\n8, 1, 1\n3, 0, 1\n5, 2, 0\n"
          "99999999, 2, 1\n*ELEMENT, TYPE=T2D2, ELSET=E\n7, 1, 2\n4, 2, 8\n"
          "99999997, 8, 3\n", fp);
    for (int k = 0; k < 60; k++) fputs("*NSET, NSET=ALL, GENERATE\n1, 99999999, 1\n", fp);
    fputs("*NSET, NSET=ODD, GENERATE\n1, 99999999, 2\n"
          "*ELSET, ELSET=EG, GENERATE\n1, 99999999, 3\n"
          "*NSET, NSET=FEW, GENERATE\n2, 6, 3\n", fp);
    fclose(fp);
    const fe_read_opts ro = {.mesh_only = 1};
    fe_model *m = NULL;
    EXPECT_OK(ctx, fe_model_read(path, &ro, &m, ctx));
    if (!m) return;
    size_t n;
    const long *ids = fe_model_nset(m, "ODD", &n);
    static const long odd[] = {1, 3, 5, 13, 99999999};
    EXPECT(set_is(ids, n, odd, 5));
    ids = fe_model_nset(m, "ALL", &n);
    EXPECT(ids && n > 0 && ids[0] == 1 && ids[n - 1] == 99999999);
    ids = fe_model_elset(m, "EG", &n);
    static const long eg[] = {4, 7, 99999997};
    EXPECT(set_is(ids, n, eg, 3));
    ids = fe_model_nset(m, "FEW", &n);   /* a short range: tried id by id */
    static const long few[] = {2, 5};
    EXPECT(set_is(ids, n, few, 2));
    fe_model_destroy(&m);
}

/* A set named in itself doubled it on each keyword (1.3 KB, 40 of them:
 * killed at 30 s and 2 GB), and GENERATE over every id, line after line,
 * held the model's ids once per line (10,000 lines over 10,000 nodes, 495
 * KB: 34 s, 1.6 GB): a set keeps each id once. */
static void test_set_repeats(fx_ctx *ctx)
{
    char path[400];
    snprintf(path, sizeof path, "%s/repeats.inp", tmpdir);
    FILE *fp = fopen(path, "wb");
    enum { NN = 2000 };
    fputs("*NODE\n", fp);
    for (int k = 1; k <= NN; k++) fprintf(fp, "%d, %d, 0\n", k, k);
    fputs("*ELEMENT, TYPE=T2D2, ELSET=E\n1, 1, 2\n2, 2, 3\n3, 3, 4\n"
          "*NSET, NSET=A\n1, 2, 3, 4, 5\n*NSET, NSET=F\n1, 2, 3, 4, 5\n"
          "*ELSET, ELSET=B\n1, 2, 3\n", fp);
    for (int k = 0; k < 16; k++) fputs("*NSET, NSET=A\nA, A\n*ELSET, ELSET=B\nB, B\n", fp);
    fputs("*NSET, NSET=G, GENERATE\n", fp);
    for (int k = 0; k < NN; k++) fputs("1, 99999999, 1\n", fp);
    fputs("*NSET, NSET=H\n", fp);
    for (int k = 0; k < 1000; k++) fputs("F, 7, F\n", fp);
    fclose(fp);
    const fe_read_opts ro = {.mesh_only = 1};
    fe_model *m = NULL;
    EXPECT_OK(ctx, fe_model_read(path, &ro, &m, ctx));
    if (!m) return;
    size_t n = 0;
    static const long a[] = {1, 2, 3, 4, 5}, b[] = {1, 2, 3}, h[] = {1, 2, 3, 4, 5, 7};
    /* a set added to itself may keep repeats until it would grow */
    const long *ids = fe_model_nset(m, "A", &n);
    EXPECT(members_are(ids, n, a, 5));
    EXPECT(n <= 40);                    /* 5 x 2^16 before */
    ids = fe_model_elset(m, "B", &n);
    EXPECT(members_are(ids, n, b, 3));
    EXPECT(n <= 24);
    ids = fe_model_nset(m, "G", &n);    /* NN x NN before */
    EXPECT_EQ_INT(n, NN);
    EXPECT(ids && ids[0] == 1 && ids[n - 1] == NN);
    ids = fe_model_nset(m, "H", &n);    /* one keyword's ids: each once, in order */
    EXPECT(set_is(ids, n, h, 6));
    fe_model_destroy(&m);
}

/* Temperature tables: linear between the sets, constant beyond the ends,
 * at the uniform initial temperature (CalculiX's interpolation). */
static void test_temperature_tables(fx_ctx *ctx)
{
    static const struct { double t, E, nu, rho; } at[] = {
        {50, 1.75e11, 0.225, 7375}, {10, 1e11, 0.3, 7000}, {150, 3e11, 0.1, 8000},
        {20, 1e11, 0.3, 7000}, {100, 3e11, 0.1, 8000},
    };
    for (size_t k = 0; k < sizeof at / sizeof at[0]; k++) {
        char path[400];
        snprintf(path, sizeof path, "%s/table%zu.inp", tmpdir, k);
        FILE *fp = fopen(path, "wb");
        fprintf(fp, "*NODE, NSET=N\n1, 0, 0, 0\n2, 1, 0, 0\n*ELEMENT, TYPE=T3D2, ELSET=E\n"
                "1, 1, 2\n*MATERIAL, NAME=S\n*ELASTIC\n1e11, 0.3, 20\n3e11, 0.1, 100\n"
                "*DENSITY\n7000, 20.\n8000, 100.\n*SOLID SECTION, ELSET=E, MATERIAL=S\n1e-4\n"
                "*INITIAL CONDITIONS, TYPE=TEMPERATURE\nN, %g\n", at[k].t);
        fclose(fp);
        fe_model *m = NULL;
        EXPECT_OK(ctx, fe_model_read(path, NULL, &m, ctx));
        if (!m) continue;
        const fe_material *mat = fe_model_material(m, 0);
        EXPECT_NEAR(mat->E, at[k].E, 1e-15, 0);
        EXPECT_NEAR(mat->nu, at[k].nu, 1e-14, 0);
        EXPECT_NEAR(mat->rho, at[k].rho, 1e-15, 0);
        fe_model_destroy(&m);
    }
}

static void test_bad(fx_ctx *ctx)
{
    char self[400];
    snprintf(self, sizeof self, "%s/include_self.inp", tmpdir);
    FILE *fp = fopen(self, "wb");
    fputs("*INCLUDE, INPUT=include_self.inp\n", fp);
    fclose(fp);
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        char path[400];
        snprintf(path, sizeof path, "%s/bad%02zu.inp", tmpdir, k);
        /* "binary" holds NUL bytes: its full literal length */
        const size_t len = strcmp(bad[k].name, "binary")
                               ? strlen(bad[k].text)
                               : sizeof "*NODE\n1, 0\0\x7f\xff, 0\n" - 1;
        check_bad_file(&bad[k], path, len, NULL, "deck", ctx);
    }
}

int main(void)
{
    alarm(60);   /* a GENERATE that tries every id of its range fails, not hangs */
    fx_ctx *ctx = fx_ctx_create();
    fx_ctx_set_log_sink(ctx, sink, NULL);
    if (!fx_test_mkdtemp(tmpdir, sizeof tmpdir, "fx_inp")) return 1;
    test_mixed3d(ctx);
    test_planar(ctx);
    test_steps(ctx);
    test_generate_range(ctx);
    test_set_repeats(ctx);
    test_temperature_tables(ctx);
    test_bad(ctx);
    test_bad_opts(ctx);
    fx_ctx_destroy(&ctx);
    if (!fx_test_rmtree(tmpdir)) return 1;
    return fx_test_done("formats_inp");
}
