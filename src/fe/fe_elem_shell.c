/* Shells S3, S4, S8: degenerated-solid (Ahmad) shells with 6 DOF per node,
 * the translations of the mid-surface node and its rotation vector theta
 * (global components).
 *
 * Geometry X = sum N_a (x_a + zeta t/2 n_a), n_a the unit normal of the
 * element's own surface at node a; displacement U = sum N_a (u_a + zeta t/2
 * theta_a x n_a).  Covariant strains e_ij = (g_i . U,j + g_j . U,i) / 2 are
 * taken to the lamina frame (e3 normal to the surface at the point), with
 * plane stress through the thickness and shear factor 5/6.  Integration:
 * 2 points through the thickness; in the surface 2 x 2 for S4, 6 points for
 * S3, and for S8 selective integration: 3 x 3 for membrane, bending and
 * drilling, 2 x 2 for the transverse shear (no shear locking, and unlike
 * the uniformly reduced S8R rule no spurious zero-energy modes).
 * Transverse shear of S4 is MITC4 (Dvorkin and Bathe 1984: covariant shear
 * tied at the edge midpoints), of S3 MITC3 (Lee and Bathe 2004), so neither
 * locks in bending.  S4's membrane has Wilson-Taylor incompatible modes
 * (1 - xi^2, 1 - eta^2 in each in-plane direction, condensed), so a web in
 * in-plane bending does not lock either.
 *
 * Drilling: the rotation about the normal has no stiffness of its own; a
 * penalty gamma (theta . e3 - omega)^2, omega = (dU2/dx1 - dU1/dx2) / 2 the
 * in-plane rotation of the material, with gamma = 1e-3 G, gives it a small
 * stiffness that vanishes for rigid motions (Hughes and Brezzi 1989).
 *
 * Mass: rho t N_a N_b on the translations and the rotary inertia
 * rho t^3 / 12 N_a N_b on all three rotations (the drilling rotation takes
 * the same small inertia as the bending rotations, so M is definite). */
#include <math.h>
#include <string.h>

#include "fe_elem_impl.h"

#define DRILL_FACTOR 1e-3

enum { MAXN = 8, MAXD = 6 * MAXN };

typedef struct shell_geo {
    fe_elem_type type;
    int nn, nd;
    const double *x;        /* 3 per node */
    double n[3 * MAXN];     /* nodal normals */
    double h[MAXN];         /* t / 2 at the nodes */
} shell_geo;

/* Covariant strains at a point: rows e11 e22 e12 e13 e23 over the element
 * DOFs (u_a, theta_a per node), the base g_i (g[i] columns) and U,i. */
typedef struct shell_pt {
    double g[3][3];
    double U[3][3 * MAXD];   /* U[i]: 3 x nd, column-major, dU/dxi_i */
    double e[5][MAXD];
    double det;
} shell_pt;

static const double nat_q8[8][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1},
                                    {0, -1},  {1, 0},  {0, 1}, {-1, 0}};
static const double nat_t3[3][2] = {{0, 0}, {1, 0}, {0, 1}};

static void cross(const double *a, const double *b, double *c)
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

static double dot(const double *a, const double *b)
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static double normalize(double *a)
{
    const double r = sqrt(dot(a, a));
    if (r > 0)
        for (int k = 0; k < 3; k++) a[k] /= r;
    return r;
}

/* Tangents x,xi and x,eta of the mid-surface at natural point xi. */
static void tangents(const shell_geo *s, const double *xi, double *t1, double *t2, double *N,
                     double *dN)
{
    const double p[3] = {xi[0], xi[1], 0};
    fe__shape(s->type, p, N, dN);
    for (int k = 0; k < 3; k++) t1[k] = t2[k] = 0;
    for (int a = 0; a < s->nn; a++)
        for (int k = 0; k < 3; k++) {
            t1[k] += dN[3 * a] * s->x[3 * a + k];
            t2[k] += dN[3 * a + 1] * s->x[3 * a + k];
        }
}

static fx_code shell_geometry(const fe__elem *e, shell_geo *s, fx_ctx *ctx)
{
    s->type = e->type;
    s->nn = e->nn;
    s->nd = 6 * e->nn;
    s->x = e->x;
    for (int a = 0; a < e->nn; a++) s->h[a] = e->t[a] / 2;
    double N[MAXN], dN[3 * MAXN], t1[3], t2[3];
    for (int a = 0; a < e->nn; a++) {
        const double *p = e->type == FE_S3 ? nat_t3[a] : nat_q8[a];
        tangents(s, p, t1, t2, N, dN);
        cross(t1, t2, s->n + 3 * a);
        const double len = normalize(s->n + 3 * a);
        if (!(len > 1e-14 * (dot(t1, t1) + dot(t2, t2))))
            return FX_FAIL(ctx, FX_EINVAL, "element %ld (%s): degenerate surface at node "
                           "%d (its edges are parallel or of zero length)", e->id,
                           e->tname, a + 1);
    }
    return FX_OK;
}

/* t / 2 at natural point xi, interpolated from the nodes. */
static double half_thickness(const shell_geo *s, const double *xi)
{
    double N[MAXN], dN[3 * MAXN], h = 0;
    fe__shape(s->type, (const double[3]){xi[0], xi[1], 0}, N, dN);
    for (int a = 0; a < s->nn; a++) h += N[a] * s->h[a];
    return h;
}

/* [n]x as the action theta -> theta x n = -n x theta: column c of the 3x3. */
static void theta_cross_n(const double *n, double M[9])
{
    /* theta x n = [ th1 n2 ... ] : M th with M = -[n]x */
    M[0] = 0, M[1] = -n[2], M[2] = n[1];
    M[3] = n[2], M[4] = 0, M[5] = -n[0];
    M[6] = -n[1], M[7] = n[0], M[8] = 0;
}

static void shell_point(const shell_geo *s, const double *xi, double zeta, shell_pt *p)
{
    const int nn = s->nn, nd = s->nd;
    double N[MAXN], dN[3 * MAXN];
    const double pxi[3] = {xi[0], xi[1], 0};
    fe__shape(s->type, pxi, N, dN);
    memset(p->g, 0, sizeof p->g);
    for (int i = 0; i < 3; i++) memset(p->U[i], 0, sizeof(double) * 3 * (size_t)nd);
    for (int a = 0; a < nn; a++) {
        const double *xa = s->x + 3 * a, *na = s->n + 3 * a;
        double Tn[9];
        theta_cross_n(na, Tn);
        const double h = s->h[a];
        for (int k = 0; k < 3; k++) {
            p->g[0][k] += dN[3 * a] * (xa[k] + zeta * h * na[k]);
            p->g[1][k] += dN[3 * a + 1] * (xa[k] + zeta * h * na[k]);
            p->g[2][k] += N[a] * h * na[k];
        }
        const double f[3] = {dN[3 * a], dN[3 * a + 1], 0};
        const double r[3] = {zeta * h * dN[3 * a], zeta * h * dN[3 * a + 1], h * N[a]};
        for (int i = 0; i < 3; i++) {
            double *U = p->U[i];
            for (int k = 0; k < 3; k++) {
                U[k + 3 * (6 * a + k)] = f[i];
                for (int c = 0; c < 3; c++) U[k + 3 * (6 * a + 3 + c)] = r[i] * Tn[k + 3 * c];
            }
        }
    }
    double c[3];
    cross(p->g[1], p->g[2], c);
    p->det = dot(p->g[0], c);
    static const int ij[5][2] = {{0, 0}, {1, 1}, {0, 1}, {0, 2}, {1, 2}};
    for (int r = 0; r < 5; r++) {
        const int i = ij[r][0], j = ij[r][1];
        for (int q = 0; q < nd; q++)
            p->e[r][q] = 0.5 * (dot(p->g[i], p->U[j] + 3 * q) + dot(p->g[j], p->U[i] + 3 * q));
    }
}

/* Lamina frame and c_ia = g^i . e_a at a point: e3 the normal, e1 the
 * element's reference direction ref (the centre's g1) projected onto the
 * tangent plane, so the in-plane axes do not turn across the element. */
static void lamina(const shell_pt *p, const double *ref, double e[3][3], double C[3][3])
{
    cross(p->g[0], p->g[1], e[2]);
    normalize(e[2]);
    const double d = dot(ref, e[2]);
    for (int k = 0; k < 3; k++) e[0][k] = ref[k] - d * e[2][k];
    normalize(e[0]);
    cross(e[2], e[0], e[1]);
    double gi[3][3];            /* contravariant: g^i = (g_j x g_k) / det */
    cross(p->g[1], p->g[2], gi[0]);
    cross(p->g[2], p->g[0], gi[1]);
    cross(p->g[0], p->g[1], gi[2]);
    for (int i = 0; i < 3; i++)
        for (int a = 0; a < 3; a++) C[i][a] = dot(gi[i], e[a]) / p->det;
}

/* Engineering lamina strains [e11 e22 g12 g13 g23] (rows of B, 5 x nd) from
 * the covariant rows (e13, e23 possibly replaced by tied values):
 * L_ab = sum_ij E_ij C_ia C_jb (e33 unused) is linear in the five covariant
 * components, so its weights are formed once per point, not per DOF. */
static void lamina_strains(const shell_pt *p, double C[3][3], int nd, double *B)
{
    static const int out[5][2] = {{0, 0}, {1, 1}, {0, 1}, {0, 2}, {1, 2}};
    static const int in[5][2] = {{0, 0}, {1, 1}, {0, 1}, {0, 2}, {1, 2}};
    double w[5][5];                     /* w[o][r]: weight of input r in output o */
    for (int o = 0; o < 5; o++) {
        const int a = out[o][0], b = out[o][1];
        const double f = o < 2 ? 1.0 : 2.0;            /* engineering shear */
        for (int r = 0; r < 5; r++) {
            const int i = in[r][0], j = in[r][1];
            const double v = C[i][a] * C[j][b] + (i != j ? C[j][a] * C[i][b] : 0.0);
            w[o][r] = f * v;
        }
    }
    for (int q = 0; q < nd; q++) {
        const double e[5] = {p->e[0][q], p->e[1][q], p->e[2][q], p->e[3][q], p->e[4][q]};
        for (int o = 0; o < 5; o++)
            B[o + 5 * q] = w[o][0] * e[0] + w[o][1] * e[1] + w[o][2] * e[2] +
                           w[o][3] * e[3] + w[o][4] * e[4];
    }
}

/* Replaces the transverse shear rows by the MITC interpolation. */
static void tie_shear(fe_elem_type t, const double *xi, const shell_pt *tp, shell_pt *p,
                      int nd)
{
    const double r = xi[0], s = xi[1];
    for (int q = 0; q < nd; q++) {
        if (t == FE_S4) {
            /* tp: A (0,1), C (0,-1) for e13; D (1,0), B (-1,0) for e23 */
            p->e[3][q] = 0.5 * (1 + s) * tp[0].e[3][q] + 0.5 * (1 - s) * tp[1].e[3][q];
            p->e[4][q] = 0.5 * (1 + r) * tp[2].e[4][q] + 0.5 * (1 - r) * tp[3].e[4][q];
        } else {
            /* tp: (1/2,0) e13, (0,1/2) e23, (1/2,1/2) both */
            const double c = tp[2].e[3][q] - tp[0].e[3][q] - tp[2].e[4][q] + tp[1].e[4][q];
            p->e[3][q] = tp[0].e[3][q] + c * s;
            p->e[4][q] = tp[1].e[4][q] - c * r;
        }
    }
}

/* D B for the lamina strains, with the membrane-bending (mb) and the
 * transverse shear (sh) parts switched on or off. */
static void apply_d(const double *b, double *db, double c, double nu, double ks_g, int mb,
                    int sh)
{
    db[0] = mb ? c * (b[0] + nu * b[1]) : 0;
    db[1] = mb ? c * (nu * b[0] + b[1]) : 0;
    db[2] = mb ? c * (1 - nu) / 2 * b[2] : 0;
    db[3] = sh ? ks_g * b[3] : 0;
    db[4] = sh ? ks_g * b[4] : 0;
}

fx_code fe__shell_matrices(const fe__elem *e, double *ke, double *me, double *xout,
                           double *work, fx_ctx *ctx)
{
    shell_geo s;
    fx_code rc = shell_geometry(e, &s, ctx);
    if (rc) return rc;
    const int nd = s.nd, nn = s.nn;
    const double E = e->mat->E, nu = e->mat->nu, G = E / (2 * (1 + nu));
    const double c = E / (1 - nu * nu), ksg = 5.0 / 6.0 * G;
    /* S4: incompatible in-plane modes (1 - xi^2, 1 - eta^2 along e1, e2),
     * condensed, so the membrane bends in its plane without locking. */
    const int nim = e->type == FE_S4 ? 4 : 0;
    /* work: shell_pt x 5 (the point and up to four tying points), B, DB, the
     * drilling row, the incompatible-mode blocks */
    shell_pt *p = (shell_pt *)work, *tp = p + 1;
    double *B = (double *)(tp + 4), *DB = B + 5 * MAXD, *bd = DB + 5 * MAXD;
    double *Kci = bd + MAXD, *Kii = Kci + 4 * MAXD, *X = Kii + 16;
    double xi[64][3], w[64];
    static const double zg[2] = {-0.57735026918962576, 0.57735026918962576};
    static const double tie4[4][2] = {{0, 1}, {0, -1}, {1, 0}, {-1, 0}};
    static const double tie3[3][2] = {{0.5, 0}, {0, 0.5}, {0.5, 0.5}};
    memset(ke, 0, sizeof *ke * (size_t)(nd * nd));
    if (nim) {
        memset(Kci, 0, sizeof *Kci * (size_t)(4 * nd));
        memset(Kii, 0, 16 * sizeof *Kii);
    }
    /* reference in-plane direction: g1 at the centre */
    const double centre[2] = {e->type == FE_S3 ? 1.0 / 3 : 0, e->type == FE_S3 ? 1.0 / 3 : 0};
    shell_point(&s, centre, 0, p);
    double ref[3];
    memcpy(ref, p->g[0], sizeof ref);
    /* centre Jacobian (surface, lamina axes) for the incompatible modes */
    double J0inv[4] = {0}, det0 = 0;
    if (nim) {
        double ef[3][3], C[3][3];
        lamina(p, ref, ef, C);
        const double J[4] = {dot(ef[0], p->g[0]), dot(ef[1], p->g[0]), dot(ef[0], p->g[1]),
                             dot(ef[1], p->g[1])};          /* J_ak = e_a . g_k */
        det0 = J[0] * J[3] - J[1] * J[2];
        J0inv[0] = J[3] / det0, J0inv[3] = J[0] / det0;
        J0inv[1] = -J[1] / det0, J0inv[2] = -J[2] / det0;  /* (J^-1)_ka at k + 2a */
    }
    /* S8: selective integration, 3 x 3 for membrane, bending and drilling,
     * 2 x 2 for transverse shear (no locking, no spurious modes). */
    const int npass = e->type == FE_S8 ? 2 : 1;
    for (int pass = 0; pass < npass; pass++) {
        int nq;
        if (e->type == FE_S3) nq = fe__rule_simplex(2, 2, xi, w);
        else nq = fe__rule_box(2, e->type == FE_S8 && pass == 0 ? 3 : 2, xi, w);
        const int mb = pass == 0, sh = e->type != FE_S8 || pass == 1;
        for (int z = 0; z < 2; z++) {
            const int ntie = e->type == FE_S4 ? 4 : e->type == FE_S3 ? 3 : 0;
            for (int k = 0; k < ntie; k++)
                shell_point(&s, e->type == FE_S4 ? tie4[k] : tie3[k], zg[z], &tp[k]);
            for (int q = 0; q < nq; q++) {
                shell_point(&s, xi[q], zg[z], p);
                if (!(p->det > 0))
                    return FX_FAIL(ctx, FX_EINVAL, "element %ld (%s): non-positive "
                                   "Jacobian (det J = %g) at integration point %d", e->id,
                                   e->tname, p->det, q + 1);
                double ef[3][3], C[3][3];
                lamina(p, ref, ef, C);
                if (ntie) tie_shear(e->type, xi[q], tp, p, nd);
                lamina_strains(p, C, nd, B);
                const double f = w[q] * p->det;   /* zeta weights are 1 */
                for (int j = 0; j < nd; j++) apply_d(B + 5 * j, DB + 5 * j, c, nu, ksg, mb, sh);
                /* drilling: theta . e3 - (dU2/dx1 - dU1/dx2) / 2 */
                const double gd = mb ? DRILL_FACTOR * G * f : 0;
                if (mb) {
                    double N[MAXN], dN[3 * MAXN];
                    fe__shape(e->type, (const double[3]){xi[q][0], xi[q][1], 0}, N, dN);
                    for (int j = 0; j < nd; j++) {
                        double om = 0;
                        for (int i = 0; i < 2; i++)
                            om += dot(ef[1], p->U[i] + 3 * j) * C[i][0] -
                                  dot(ef[0], p->U[i] + 3 * j) * C[i][1];
                        bd[j] = -0.5 * om;
                    }
                    for (int a = 0; a < nn; a++)
                        for (int k = 0; k < 3; k++) bd[6 * a + 3 + k] += N[a] * ef[2][k];
                }
                for (int j = 0; j < nd; j++)
                    for (int i = 0; i <= j; i++) {
                        double v = 0;
                        for (int r = 0; r < 5; r++) v += B[r + 5 * i] * DB[r + 5 * j];
                        ke[i + nd * j] += f * v + gd * bd[i] * bd[j];
                    }
                if (!nim) continue;
                /* incompatible membrane strains: mode k (1 - xi_k^2) along e_a */
                const double sdet = det0 / (p->det / half_thickness(&s, xi[q]));
                double bi[4][3];
                for (int k = 0; k < 2; k++) {
                    const double dx1 = -2 * xi[q][k] * J0inv[k] * sdet;
                    const double dx2 = -2 * xi[q][k] * J0inv[k + 2] * sdet;
                    bi[2 * k][0] = dx1, bi[2 * k][1] = 0, bi[2 * k][2] = dx2;       /* along e1 */
                    bi[2 * k + 1][0] = 0, bi[2 * k + 1][1] = dx2, bi[2 * k + 1][2] = dx1;
                }
                for (int m = 0; m < 4; m++) {
                    const double b5[5] = {bi[m][0], bi[m][1], bi[m][2], 0, 0};
                    double db5[5];
                    apply_d(b5, db5, c, nu, ksg, 1, 0);
                    for (int j = 0; j < nd; j++) {
                        double v = 0;
                        for (int r = 0; r < 3; r++) v += B[r + 5 * j] * db5[r];
                        Kci[j + nd * m] += f * v;
                    }
                    for (int l = 0; l < 4; l++) {
                        double v = 0;
                        for (int r = 0; r < 3; r++) v += bi[l][r] * db5[r];
                        Kii[l + 4 * m] += f * v;
                    }
                }
            }
        }
    }
    if (nim) {
        for (int j = 0; j < nd; j++)
            for (int m = 0; m < 4; m++) X[m + 4 * j] = Kci[j + nd * m];
        if (!fe__small_posv(4, Kii, nd, X))
            return FX_FAIL(ctx, FX_EINVAL, "element %ld (%s): degenerate membrane", e->id,
                           e->tname);
        for (int j = 0; j < nd; j++)
            for (int i = 0; i <= j; i++) {
                double v = 0;
                for (int m = 0; m < 4; m++) v += Kci[i + nd * m] * X[m + 4 * j];
                ke[i + nd * j] -= v;
            }
        if (xout) memcpy(xout, X, sizeof *X * (size_t)(4 * nd));
    }
    for (int j = 0; j < nd; j++)
        for (int i = 0; i < j; i++) ke[j + nd * i] = ke[i + nd * j];
    if (!me) return FX_OK;
    /* mass: 3 x 3 (S8: Gauss) or degree-2 rule */
    const int nm = e->type == FE_S3 ? fe__rule_simplex(2, 2, xi, w)
                 : fe__rule_box(2, e->type == FE_S8 ? 3 : 2, xi, w);
    const double rho = e->mat->rho;
    memset(me, 0, sizeof *me * (size_t)(nd * nd));
    for (int q = 0; q < nm; q++) {
        double N[MAXN], dN[3 * MAXN], t1[3], t2[3], nrm[3];
        tangents(&s, xi[q], t1, t2, N, dN);
        cross(t1, t2, nrm);
        const double t = 2 * half_thickness(&s, xi[q]), mt = rho * t, mr = rho * t * t * t / 12;
        const double dA = sqrt(dot(nrm, nrm)) * w[q];
        for (int b = 0; b < nn; b++)
            for (int a = 0; a < nn; a++) {
                const double v = N[a] * N[b] * dA;
                for (int k = 0; k < 3; k++) {
                    me[(6 * a + k) + nd * (6 * b + k)] += mt * v;
                    me[(6 * a + 3 + k) + nd * (6 * b + 3 + k)] += mr * v;
                }
            }
    }
    return FX_OK;
}

int fe__shell_field(const fe__elem *e, double *wq, double *Phi, fx_ctx *ctx, fx_code *rc)
{
    shell_geo s;
    if ((*rc = shell_geometry(e, &s, ctx))) return -1;
    const int nd = s.nd, nn = s.nn;
    double xi[64][3], w[64];
    const int nq = e->type == FE_S3 ? fe__rule_simplex(2, 2, xi, w)
                 : fe__rule_box(2, e->type == FE_S8 ? 3 : 2, xi, w);
    for (int q = 0; q < nq; q++) {
        double N[MAXN], dN[3 * MAXN], t1[3], t2[3], nrm[3];
        tangents(&s, xi[q], t1, t2, N, dN);
        cross(t1, t2, nrm);
        double *P = Phi + (size_t)q * 3 * (size_t)nd;
        memset(P, 0, sizeof *P * 3 * (size_t)nd);
        for (int a = 0; a < nn; a++)
            for (int k = 0; k < 3; k++) P[k + 3 * (6 * a + k)] = N[a];
        wq[q] = sqrt(dot(nrm, nrm)) * w[q] * e->mat->rho * 2 * half_thickness(&s, xi[q]);
    }
    return nq;
}

/* Strain rows Br (6 x nd, global axes, engineering shear) at the point
 * (xi[0], xi[1]) and thickness coordinate xi[2]; X: S4's condensed
 * incompatible modes (NULL for the others).  p (and the 4 tying points
 * after it) is scratch and holds the point's base and U,i on return. */
static fx_code shell_strain_at(const fe__elem *e, const shell_geo *s, const double *X,
                               const double *xi, double *Br, shell_pt *p, double *B,
                               fx_ctx *ctx)
{
    const int nd = s->nd, nim = X ? 4 : 0;
    shell_pt *tp = p + 1;
    const double centre[2] = {e->type == FE_S3 ? 1.0 / 3 : 0, e->type == FE_S3 ? 1.0 / 3 : 0};
    shell_point(s, centre, 0, p);
    double ref[3], ef[3][3], C[3][3], J0inv[4] = {0}, det0 = 0;
    memcpy(ref, p->g[0], sizeof ref);
    if (nim) {
        lamina(p, ref, ef, C);
        const double J[4] = {dot(ef[0], p->g[0]), dot(ef[1], p->g[0]), dot(ef[0], p->g[1]),
                             dot(ef[1], p->g[1])};
        det0 = J[0] * J[3] - J[1] * J[2];
        J0inv[0] = J[3] / det0, J0inv[3] = J[0] / det0;
        J0inv[1] = -J[1] / det0, J0inv[2] = -J[2] / det0;
    }
    static const double tie4[4][2] = {{0, 1}, {0, -1}, {1, 0}, {-1, 0}};
    static const double tie3[3][2] = {{0.5, 0}, {0, 0.5}, {0.5, 0.5}};
    const int ntie = e->type == FE_S4 ? 4 : e->type == FE_S3 ? 3 : 0;
    for (int k = 0; k < ntie; k++)
        shell_point(s, e->type == FE_S4 ? tie4[k] : tie3[k], xi[2], &tp[k]);
    shell_point(s, xi, xi[2], p);
    if (!(p->det > 0))
        return FX_FAIL(ctx, FX_EINVAL, "element %ld (%s): non-positive Jacobian at the "
                       "recovery point", e->id, e->tname);
    lamina(p, ref, ef, C);
    if (ntie) tie_shear(e->type, xi, tp, p, nd);
    lamina_strains(p, C, nd, B);
    if (nim) {
        const double sdet = det0 / (p->det / half_thickness(s, xi));
        double bi[4][3];
        for (int k = 0; k < 2; k++) {
            const double dx1 = -2 * xi[k] * J0inv[k] * sdet;
            const double dx2 = -2 * xi[k] * J0inv[k + 2] * sdet;
            bi[2 * k][0] = dx1, bi[2 * k][1] = 0, bi[2 * k][2] = dx2;
            bi[2 * k + 1][0] = 0, bi[2 * k + 1][1] = dx2, bi[2 * k + 1][2] = dx1;
        }
        for (int j = 0; j < nd; j++)
            for (int r = 0; r < 3; r++) {
                double v = 0;
                for (int m = 0; m < 4; m++) v += bi[m][r] * X[m + 4 * j];
                B[r + 5 * j] -= v;
            }
    }
    /* lamina tensor (plane stress e33) to global axes, engineering shear */
    const double nu = e->mat->nu;
    for (int j = 0; j < nd; j++) {
        const double *b = B + 5 * j;
        const double L[3][3] = {{b[0], b[2] / 2, b[3] / 2},
                                {b[2] / 2, b[1], b[4] / 2},
                                {b[3] / 2, b[4] / 2, -nu / (1 - nu) * (b[0] + b[1])}};
        double Gt[3][3];
        for (int i = 0; i < 3; i++)
            for (int k = 0; k < 3; k++) {
                double v = 0;
                for (int a = 0; a < 3; a++)
                    for (int c = 0; c < 3; c++) v += ef[a][i] * L[a][c] * ef[c][k];
                Gt[i][k] = v;
            }
        double *o = Br + 6 * j;
        o[0] = Gt[0][0], o[1] = Gt[1][1], o[2] = Gt[2][2];
        o[3] = 2 * Gt[0][1], o[4] = 2 * Gt[0][2], o[5] = 2 * Gt[1][2];
    }
    return FX_OK;
}

fx_code fe__shell_strain(const fe__elem *e, const double *xi, double *Br, double *work,
                         fx_ctx *ctx)
{
    shell_geo s;
    fx_code rc = shell_geometry(e, &s, ctx);
    if (rc) return rc;
    const int nim = e->type == FE_S4 ? 4 : 0;
    double *ke = work + 8000, *X = ke + MAXD * MAXD;
    if (nim && (rc = fe__shell_matrices(e, ke, NULL, X, work, ctx))) return rc;
    shell_pt *p = (shell_pt *)work;
    return shell_strain_at(e, &s, nim ? X : NULL, xi, Br, p, (double *)(p + 5), ctx);
}

/* The degenerated solid's initial-stress stiffness: int sum_kl S_kl
 * U,k . U,l dV over the shell's volume, U the displacement field of the
 * element (mid-surface translations and theta x n through the thickness),
 * S the stress of the strain at each point (plane stress in the lamina). */
fx_code fe__shell_geometric(const fe__elem *e, const double *ue, double *kg, double *work,
                            fx_ctx *ctx)
{
    shell_geo s;
    fx_code rc = shell_geometry(e, &s, ctx);
    if (rc) return rc;
    const int nd = s.nd, nim = e->type == FE_S4 ? 4 : 0;
    double *ke = work + 8000, *X = ke + MAXD * MAXD, *Br = X + 4 * MAXD;
    double *H = Br + 6 * MAXD, *T = H + 9 * MAXD;
    if (nim && (rc = fe__shell_matrices(e, ke, NULL, X, work, ctx))) return rc;
    shell_pt *p = (shell_pt *)work;
    double *B = (double *)(p + 5);
    const double E = e->mat->E, nu = e->mat->nu;
    const double lam = E * nu / ((1 + nu) * (1 - 2 * nu)), mu = E / (2 * (1 + nu));
    double xi[64][3], w[64];
    static const double zg[2] = {-0.57735026918962576, 0.57735026918962576};
    const int nq = e->type == FE_S3 ? fe__rule_simplex(2, 2, xi, w)
                 : fe__rule_box(2, e->type == FE_S8 ? 3 : 2, xi, w);
    memset(kg, 0, sizeof *kg * (size_t)(nd * nd));
    for (int z = 0; z < 2; z++)
        for (int q = 0; q < nq; q++) {
            const double pt[3] = {xi[q][0], xi[q][1], zg[z]};
            if ((rc = shell_strain_at(e, &s, nim ? X : NULL, pt, Br, p, B, ctx))) return rc;
            double eps[6] = {0};
            for (int j = 0; j < nd; j++)
                for (int r = 0; r < 6; r++) eps[r] += Br[r + 6 * j] * ue[j];
            /* isotropic D: the lamina's plane-stress e33 makes S33 zero */
            const double tr = eps[0] + eps[1] + eps[2];
            double S[3][3];
            for (int i = 0; i < 3; i++) S[i][i] = lam * tr + 2 * mu * eps[i];
            S[0][1] = S[1][0] = mu * eps[3];
            S[0][2] = S[2][0] = mu * eps[4];
            S[1][2] = S[2][1] = mu * eps[5];
            /* H_k = dU/dx_k = sum_i U,i g^i_k (3 x nd each), T_l = sum_k S_kl H_k */
            double gi[3][3];
            cross(p->g[1], p->g[2], gi[0]);
            cross(p->g[2], p->g[0], gi[1]);
            cross(p->g[0], p->g[1], gi[2]);
            for (int k = 0; k < 3; k++)
                for (int j = 0; j < 3 * nd; j++) {
                    double v = 0;
                    for (int i = 0; i < 3; i++) v += p->U[i][j] * gi[i][k] / p->det;
                    H[j + 3 * nd * k] = v;
                }
            for (int l = 0; l < 3; l++)
                for (int j = 0; j < 3 * nd; j++) {
                    double v = 0;
                    for (int k = 0; k < 3; k++) v += S[k][l] * H[j + 3 * nd * k];
                    T[j + 3 * nd * l] = v;
                }
            const double f = w[q] * p->det;   /* zeta weights are 1 */
            for (int j = 0; j < nd; j++)
                for (int i = 0; i <= j; i++) {
                    double v = 0;
                    for (int l = 0; l < 3; l++)
                        for (int c = 0; c < 3; c++)
                            v += H[c + 3 * i + 3 * nd * l] * T[c + 3 * j + 3 * nd * l];
                    kg[i + nd * j] += f * v;
                }
        }
    for (int j = 0; j < nd; j++)
        for (int i = 0; i < j; i++) kg[j + nd * i] = kg[i + nd * j];
    return FX_OK;
}
