/* Isoparametric continuum elements: plane stress / plane strain T3 Q4 T6 Q8
 * (UX UY, with thickness) and solids tet4 tet10 hex8 hex8i hex20 hex20r
 * wedge6 wedge15 (UX UY UZ).
 *
 * Shape functions and node order are Abaqus / CalculiX (CPS3 ... C3D20).
 * Quadrature: Gauss-Legendre products on quads and hexes (2x2(x2) for the
 * linear ones and C3D20R, 3x3(x3) for the other quadratic ones); on
 * triangles and tetrahedra Stroud's conical product (collapsed
 * Gauss-Legendre, positive weights), exact for the polynomial degree each
 * matrix needs on straight-sided elements; on wedges CalculiX's rules (the
 * triangle's centroid x 2 Gauss points for C3D6, its 3 mid-side-type points
 * x 3 Gauss points for C3D15).  C3D20R and the wedges integrate the mass
 * with the stiffness's rule, as CalculiX does, so the frequencies are its
 * own.  Q4 and hex8i carry the incompatible modes 1 - xi_k^2 of Wilson
 * with Taylor's correction (derivatives through the centre Jacobian,
 * weighted by det J0 / det J), condensed out statically: they bend without
 * shear locking and pass the patch test for any convex shape. */
#include <math.h>
#include <string.h>

#include "fe_elem_impl.h"

/* Natural coordinates of the Lagrange-family nodes (quads and hexes). */
static const signed char q8_nodes[8][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1},
                                           {0, -1},  {1, 0},  {0, 1}, {-1, 0}};
static const signed char h20_nodes[20][3] = {
    {-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1}, {-1, -1, 1}, {1, -1, 1}, {1, 1, 1},
    {-1, 1, 1},   {0, -1, -1}, {1, 0, -1}, {0, 1, -1},  {-1, 0, -1}, {0, -1, 1}, {1, 0, 1},
    {0, 1, 1},    {-1, 0, 1},  {-1, -1, 0}, {1, -1, 0}, {1, 1, 0},   {-1, 1, 0}};

/* Serendipity shape functions in nsd dimensions from node coordinates a:
 * linear (quadratic = 0) or the 8/20-node quadratic family. */
static void shape_box(int nsd, int nn, const signed char *a, int quadratic, const double *xi,
                      double *N, double *dN)
{
    const double c = nsd == 2 ? 0.25 : 0.125;
    for (int i = 0; i < nn; i++) {
        const signed char *ai = a + i * nsd;
        int zero = -1;
        for (int k = 0; k < nsd; k++)
            if (ai[k] == 0) zero = k;
        double f[3], df[3];
        for (int k = 0; k < nsd; k++) {
            if (k == zero) {
                f[k] = 1 - xi[k] * xi[k];
                df[k] = -2 * xi[k];
            } else {
                f[k] = 1 + ai[k] * xi[k];
                df[k] = ai[k];
            }
        }
        if (!quadratic) {
            N[i] = c;
            for (int k = 0; k < nsd; k++) N[i] *= f[k];
            for (int d = 0; d < nsd; d++) {
                double g = c;
                for (int k = 0; k < nsd; k++) g *= k == d ? df[k] : f[k];
                dN[i * 3 + d] = g;
            }
        } else if (zero < 0) {
            /* corner: c prod(1 + a_k xi_k) (sum a_k xi_k - (nsd - 1)) */
            double s = 1 - nsd, p = c;
            for (int k = 0; k < nsd; k++) {
                s += ai[k] * xi[k];
                p *= f[k];
            }
            N[i] = p * s;
            for (int d = 0; d < nsd; d++) {
                double g = c;
                for (int k = 0; k < nsd; k++)
                    if (k != d) g *= f[k];
                dN[i * 3 + d] = g * ai[d] * (s + f[d]);
            }
        } else {
            const double cm = 2 * c;            /* mid-side: 1/2 (2D), 1/4 (3D) */
            double p = cm;
            for (int k = 0; k < nsd; k++) p *= f[k];
            N[i] = p;
            for (int d = 0; d < nsd; d++) {
                double g = cm;
                for (int k = 0; k < nsd; k++) g *= k == d ? df[k] : f[k];
                dN[i * 3 + d] = g;
            }
        }
    }
}

/* Simplex shape functions (linear or quadratic) from volume coordinates:
 * L0 = 1 - sum xi, L_k = xi_k; quadratic mid-side nodes on edges e. */
static void shape_simplex(int nsd, int quadratic, const double *xi, double *N, double *dN)
{
    static const int edges2[3][2] = {{0, 1}, {1, 2}, {2, 0}};
    static const int edges3[6][2] = {{0, 1}, {1, 2}, {2, 0}, {0, 3}, {1, 3}, {2, 3}};
    double L[4], dL[4][3] = {{0}};
    L[0] = 1;
    for (int k = 0; k < nsd; k++) {
        L[0] -= xi[k];
        L[k + 1] = xi[k];
        dL[0][k] = -1;
        dL[k + 1][k] = 1;
    }
    const int nc = nsd + 1;
    for (int i = 0; i < nc; i++)
        for (int d = 0; d < nsd; d++) {
            N[i] = quadratic ? L[i] * (2 * L[i] - 1) : L[i];
            dN[i * 3 + d] = quadratic ? (4 * L[i] - 1) * dL[i][d] : dL[i][d];
        }
    if (!quadratic) return;
    const int ne = nsd == 2 ? 3 : 6;
    for (int e = 0; e < ne; e++) {
        const int a = nsd == 2 ? edges2[e][0] : edges3[e][0];
        const int b = nsd == 2 ? edges2[e][1] : edges3[e][1];
        N[nc + e] = 4 * L[a] * L[b];
        for (int d = 0; d < nsd; d++)
            dN[(nc + e) * 3 + d] = 4 * (L[a] * dL[b][d] + L[b] * dL[a][d]);
    }
}

/* Wedge (pentahedron) shape functions: triangle coordinates L0 = 1 - xi -
 * eta, L1 = xi, L2 = eta times the linear or quadratic interpolation in
 * zeta in [-1, 1]; nodes 1-3 at zeta = -1, 4-6 above them, then (C3D15) the
 * mid-side nodes of the lower and upper triangles (1-2, 2-3, 3-1) and of
 * the three vertical edges. */
static void shape_wedge(int quadratic, const double *xi, double *N, double *dN)
{
    static const int edge[3][2] = {{0, 1}, {1, 2}, {2, 0}};
    const double L[3] = {1 - xi[0] - xi[1], xi[0], xi[1]}, z = xi[2];
    const double dL[3][2] = {{-1, -1}, {1, 0}, {0, 1}};
    for (int h = 0; h < 2; h++) {
        const double s = h ? 1 : -1, fz = 1 + s * z;   /* 2 x linear in zeta */
        for (int v = 0; v < 3; v++) {
            const int i = 3 * h + v;
            double *d = dN + 3 * i;
            if (!quadratic) {
                N[i] = 0.5 * L[v] * fz;
                d[0] = 0.5 * dL[v][0] * fz;
                d[1] = 0.5 * dL[v][1] * fz;
                d[2] = 0.5 * L[v] * s;
                continue;
            }
            /* corner: L (2L - 1)(1 + s z) / 2 - L (1 - z^2) / 2 */
            const double g = (2 * L[v] - 1) * fz - (1 - z * z);
            N[i] = 0.5 * L[v] * g;
            for (int k = 0; k < 2; k++) d[k] = 0.5 * dL[v][k] * (g + 2 * L[v] * fz);
            d[2] = 0.5 * L[v] * ((2 * L[v] - 1) * s + 2 * z);
            /* mid-side of the triangle: 2 La Lb (1 + s z) */
            const int a = edge[v][0], b = edge[v][1], m = 6 + 3 * h + v;
            N[m] = 2 * L[a] * L[b] * fz;
            for (int k = 0; k < 2; k++)
                dN[3 * m + k] = 2 * (dL[a][k] * L[b] + L[a] * dL[b][k]) * fz;
            dN[3 * m + 2] = 2 * L[a] * L[b] * s;
        }
    }
    if (!quadratic) return;
    for (int v = 0; v < 3; v++) {          /* vertical edges: L (1 - z^2) */
        const int m = 12 + v;
        N[m] = L[v] * (1 - z * z);
        dN[3 * m] = dL[v][0] * (1 - z * z);
        dN[3 * m + 1] = dL[v][1] * (1 - z * z);
        dN[3 * m + 2] = -2 * z * L[v];
    }
}

void fe__shape(fe_elem_type t, const double *xi, double *N, double *dN)
{
    switch (t) {
    case FE_T3: case FE_S3: shape_simplex(2, 0, xi, N, dN); break;
    case FE_T6: shape_simplex(2, 1, xi, N, dN); break;
    case FE_Q4: case FE_S4: shape_box(2, 4, &q8_nodes[0][0], 0, xi, N, dN); break;
    case FE_Q8: case FE_S8: shape_box(2, 8, &q8_nodes[0][0], 1, xi, N, dN); break;
    case FE_TET4: shape_simplex(3, 0, xi, N, dN); break;
    case FE_TET10: shape_simplex(3, 1, xi, N, dN); break;
    case FE_HEX8: case FE_HEX8I: shape_box(3, 8, &h20_nodes[0][0], 0, xi, N, dN); break;
    case FE_HEX20: case FE_HEX20R: shape_box(3, 20, &h20_nodes[0][0], 1, xi, N, dN); break;
    case FE_WEDGE6: shape_wedge(0, xi, N, dN); break;
    case FE_WEDGE15: shape_wedge(1, xi, N, dN); break;
    default: break;
    }
}

/* Gauss-Legendre points and weights on [-1, 1], n = 1..4. */
static void gauss(int n, double *x, double *w)
{
    static const double x2 = 0.57735026918962576, x3 = 0.77459666924148338;
    static const double x4a = 0.33998104358485626, x4b = 0.86113631159405258;
    static const double w4a = 0.65214515486254614, w4b = 0.34785484513745386;
    switch (n) {
    case 1: x[0] = 0; w[0] = 2; break;
    case 2: x[0] = -x2; x[1] = x2; w[0] = w[1] = 1; break;
    case 3: x[0] = -x3; x[1] = 0; x[2] = x3; w[0] = w[2] = 5. / 9; w[1] = 8. / 9; break;
    default:
        x[0] = -x4b; x[1] = -x4a; x[2] = x4a; x[3] = x4b;
        w[0] = w[3] = w4b; w[1] = w[2] = w4a;
        break;
    }
}

int fe__rule_box(int nsd, int n, double (*xi)[3], double *w)
{
    double g[4], gw[4];
    gauss(n, g, gw);
    int q = 0;
    for (int k = 0; k < (nsd == 3 ? n : 1); k++)
        for (int j = 0; j < n; j++)
            for (int i = 0; i < n; i++, q++) {
                xi[q][0] = g[i];
                xi[q][1] = g[j];
                xi[q][2] = nsd == 3 ? g[k] : 0;
                w[q] = gw[i] * gw[j] * (nsd == 3 ? gw[k] : 1);
            }
    return q;
}

/* Conical product rule exact for degree p on the unit triangle / tet. */
int fe__rule_simplex(int nsd, int p, double (*xi)[3], double *w)
{
    const int nu = (p + nsd + 2) / 2, nv = (p + nsd + 1) / 2, nw = (p + 2) / 2;
    double gu[4], wu[4], gv[4], wv[4], gz[4], wz[4];
    gauss(nu, gu, wu);
    gauss(nv, gv, wv);
    gauss(nw, gz, wz);
    int q = 0;
    for (int i = 0; i < nu; i++)
        for (int j = 0; j < nv; j++)
            for (int k = 0; k < (nsd == 3 ? nw : 1); k++, q++) {
                const double u = (1 + gu[i]) / 2, v = (1 + gv[j]) / 2, s = (1 + gz[k]) / 2;
                xi[q][0] = u;
                xi[q][1] = v * (1 - u);
                if (nsd == 3) {
                    xi[q][2] = s * (1 - u) * (1 - v);
                    w[q] = wu[i] * wv[j] * wz[k] / 8 * (1 - u) * (1 - u) * (1 - v);
                } else {
                    xi[q][2] = 0;
                    w[q] = wu[i] * wv[j] / 4 * (1 - u);
                }
            }
    return q;
}

/* CalculiX's wedge rules: the triangle's centroid (C3D6) or its points
 * (1/6, 1/6), (2/3, 1/6), (1/6, 2/3) (C3D15, degree 2) times n Gauss points
 * in zeta. */
static int rule_wedge(int quadratic, double (*xi)[3], double *w)
{
    static const double tri[3][2] = {{1. / 6, 1. / 6}, {2. / 3, 1. / 6}, {1. / 6, 2. / 3}};
    const int nt = quadratic ? 3 : 1, nz = quadratic ? 3 : 2;
    double g[4], gw[4];
    gauss(nz, g, gw);
    int q = 0;
    for (int k = 0; k < nz; k++)
        for (int i = 0; i < nt; i++, q++) {
            xi[q][0] = quadratic ? tri[i][0] : 1. / 3;
            xi[q][1] = quadratic ? tri[i][1] : 1. / 3;
            xi[q][2] = g[k];
            w[q] = gw[k] * 0.5 / nt;
        }
    return q;
}

/* Quadrature for the stiffness (mass = 0) or the mass of a continuum
 * element; returns the number of points. */
static int rule(fe_elem_type t, int mass, double (*xi)[3], double *w)
{
    switch (t) {
    case FE_T3: return fe__rule_simplex(2, mass ? 2 : 0, xi, w);
    case FE_T6: return fe__rule_simplex(2, mass ? 4 : 2, xi, w);
    case FE_TET4: return fe__rule_simplex(3, mass ? 2 : 0, xi, w);
    case FE_TET10: return fe__rule_simplex(3, mass ? 4 : 2, xi, w);
    case FE_Q4: return fe__rule_box(2, 2, xi, w);
    case FE_HEX8: case FE_HEX8I: case FE_HEX20R: return fe__rule_box(3, 2, xi, w);
    case FE_WEDGE6: return rule_wedge(0, xi, w);
    case FE_WEDGE15: return rule_wedge(1, xi, w);
    case FE_Q8: return fe__rule_box(2, 3, xi, w);
    default: return fe__rule_box(3, 3, xi, w);   /* hex20 */
    }
}

static const int voigt_pair[6][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}};

void fe__material_axes(const fe_section *sec, const double *x, double A[9])
{
    double *e1 = A, *e2 = A + 3, *e3 = A + 6;
    memset(A, 0, 9 * sizeof *A);
    if (sec->csys == FE_CSYS_GLOBAL) {
        A[0] = A[4] = A[8] = 1;
        return;
    }
    const double *a = sec->csys_a, *b = sec->csys_b;
    double *u = sec->csys == FE_CSYS_RECT ? e1 : e3;   /* the first axis built */
    double *v = sec->csys == FE_CSYS_RECT ? e2 : e1;   /* made orthogonal to it */
    for (int k = 0; k < 3; k++) {
        u[k] = sec->csys == FE_CSYS_RECT ? a[k] : b[k] - a[k];
        v[k] = sec->csys == FE_CSYS_RECT ? b[k] : x[k] - a[k];
    }
    double n = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]), d = 0;
    for (int k = 0; k < 3; k++) u[k] /= n;
    for (int k = 0; k < 3; k++) d += u[k] * v[k];
    for (int k = 0; k < 3; k++) v[k] -= d * u[k];
    n = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (!(n > 1e-10)) {
        /* a point on the cylinder's axis: any radial direction will do */
        const int k = fabs(u[0]) < 0.6 ? 0 : 1;
        for (int j = 0; j < 3; j++) v[j] = (j == k) - u[k] * u[j];
        n = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    }
    for (int k = 0; k < 3; k++) v[k] /= n;
    /* the third axis completes a right-handed frame */
    double *w = sec->csys == FE_CSYS_RECT ? e3 : e2;
    const double *p = sec->csys == FE_CSYS_RECT ? e1 : e3, *q = sec->csys == FE_CSYS_RECT ? e2 : e1;
    w[0] = p[1] * q[2] - p[2] * q[1];
    w[1] = p[2] * q[0] - p[0] * q[2];
    w[2] = p[0] * q[1] - p[1] * q[0];
}

void fe__unpack_stiffness(const double *C, double *D)
{
    for (int j = 0, k = 0; j < 6; j++)
        for (int i = 0; i <= j; i++, k++) D[i + 6 * j] = D[j + 6 * i] = C[k];
}

/* D = Q' Cl Q: the stiffness Cl in the material axes A (columns e1 e2 e3
 * in global components) in the global axes; Q maps global engineering
 * strains to local ones: eps_L,pq = e_p' eps e_q, with gamma = 2 eps on
 * the shear rows and columns. */
static void rotate_stiffness(const double A[9], const double Cl[36], double D[36])
{
    double Q[36], T[36];
    for (int I = 0; I < 6; I++)
        for (int J = 0; J < 6; J++) {
            const int p = voigt_pair[I][0], q = voigt_pair[I][1];
            const int i = voigt_pair[J][0], j = voigt_pair[J][1];
            double v = A[i + 3 * p] * A[j + 3 * q];
            if (i != j) v = (v + A[j + 3 * p] * A[i + 3 * q]) / 2;   /* eps_ij = gamma / 2 */
            Q[I + 6 * J] = p != q ? 2 * v : v;                       /* gamma_L = 2 eps_L */
        }
    for (int J = 0; J < 6; J++)            /* T = Cl Q */
        for (int I = 0; I < 6; I++) {
            double v = 0;
            for (int K = 0; K < 6; K++) v += Cl[I + 6 * K] * Q[K + 6 * J];
            T[I + 6 * J] = v;
        }
    for (int J = 0; J < 6; J++)
        for (int I = 0; I < 6; I++) {
            double v = 0;
            for (int K = 0; K < 6; K++) v += Q[K + 6 * I] * T[K + 6 * J];
            D[I + 6 * J] = v;
        }
}

/* Elasticity matrix: plane stress / strain (3 x 3: xx yy xy) or 3D (6 x 6:
 * xx yy zz xy xz yz, engineering shear strains); an anisotropic material
 * in its section's material axes at the point x (global coordinates; only
 * read for cylindrical axes). */
void fe__elasticity(const fe__elem *e, const double *x, double *D)
{
    if (e->C) {
        double Cl[36], A[9];
        fe__unpack_stiffness(e->C, Cl);
        fe__material_axes(e->sec, x, A);
        rotate_stiffness(A, Cl, D);
        return;
    }
    const double E = e->mat->E, nu = e->mat->nu;
    if (e->dim == 2) {
        memset(D, 0, 9 * sizeof *D);
        if (e->sec->kind == FE_SEC_PLANE_STRAIN) {
            const double c = E / ((1 + nu) * (1 - 2 * nu));
            D[0] = D[4] = c * (1 - nu);
            D[1] = D[3] = c * nu;
            D[8] = c * (1 - 2 * nu) / 2;
        } else {
            const double c = E / (1 - nu * nu);
            D[0] = D[4] = c;
            D[1] = D[3] = c * nu;
            D[8] = c * (1 - nu) / 2;
        }
        return;
    }
    memset(D, 0, 36 * sizeof *D);
    const double lam = E * nu / ((1 + nu) * (1 - 2 * nu)), mu = E / (2 * (1 + nu));
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++) D[i + 6 * j] = lam;
        D[i + 6 * i] = lam + 2 * mu;
        D[(i + 3) + 6 * (i + 3)] = mu;
    }
}

static int elasticity_varies(const fe__elem *e)
{
    return e->C && e->sec->csys == FE_CSYS_CYL;
}

void fe__elem_point(const fe__elem *e, const double *N, double *x)
{
    x[0] = x[1] = x[2] = 0;
    for (int a = 0; a < e->nn; a++)
        for (int k = 0; k < 3; k++) x[k] += N[a] * e->x[3 * a + k];
}

/* Strain-displacement rows for a displacement gradient dN/dx (node-major,
 * 3 per node): B is nstr x (nsd nn), column-major with leading dim nstr. */
static void strain_rows(int nsd, int nn, const double *dNx, double *B)
{
    const int nstr = nsd == 2 ? 3 : 6, nd = nsd * nn;
    memset(B, 0, sizeof *B * (size_t)(nstr * nd));
    for (int a = 0; a < nn; a++) {
        const double *g = dNx + 3 * a;
        double *c0 = B + nstr * (nsd * a), *c1 = c0 + nstr, *c2 = c1 + nstr;
        if (nsd == 2) {
            c0[0] = g[0], c0[2] = g[1];
            c1[1] = g[1], c1[2] = g[0];
        } else {       /* xx yy zz xy xz yz */
            c0[0] = g[0], c0[3] = g[1], c0[4] = g[2];
            c1[1] = g[1], c1[3] = g[0], c1[5] = g[2];
            c2[2] = g[2], c2[4] = g[0], c2[5] = g[1];
        }
    }
}

/* Jacobian J_ik = dx_i / dxi_k at a point; returns det J, writes J^-1 and
 * dN/dx (3 per node). */
static double jacobian(int nsd, int nn, const double *x, const double *dN, double *Jinv,
                       double *dNx)
{
    double J[9] = {0};
    for (int a = 0; a < nn; a++)
        for (int i = 0; i < nsd; i++)
            for (int k = 0; k < nsd; k++) J[i + 3 * k] += x[3 * a + i] * dN[3 * a + k];
    double det;
    if (nsd == 2) {
        det = J[0] * J[4] - J[3] * J[1];
        memset(Jinv, 0, 9 * sizeof *Jinv);
        Jinv[0] = J[4] / det;
        Jinv[4] = J[0] / det;
        Jinv[3] = -J[3] / det;
        Jinv[1] = -J[1] / det;
    } else {
        det = fe__adj3(J, Jinv);
        for (int k = 0; k < 9; k++) Jinv[k] /= det;
    }
    /* dN/dx_i = sum_k dN/dxi_k (J^-1)_ki */
    for (int a = 0; a < nn; a++)
        for (int i = 0; i < 3; i++) {
            double s = 0;
            for (int k = 0; k < nsd; k++) s += dN[3 * a + k] * Jinv[k + 3 * i];
            dNx[3 * a + i] = i < nsd ? s : 0;
        }
    return det;
}

static fx_code bad_jacobian(const fe__elem *e, int q, double det, fx_ctx *ctx)
{
    return FX_FAIL(ctx, FX_EINVAL, "element %ld (%s): non-positive Jacobian (det J = %g) "
                   "at integration point %d: the element is inverted or degenerate "
                   "(check the node order)", e->id, e->tname, det, q + 1);
}

int fe__small_posv(int n, double *A, int m, double *B)
{
    for (int j = 0; j < n; j++) {
        double d = A[j + n * j];
        for (int k = 0; k < j; k++) d -= A[j + n * k] * A[j + n * k];
        if (!(d > 0)) return 0;
        d = sqrt(d);
        A[j + n * j] = d;
        for (int i = j + 1; i < n; i++) {
            double s = A[i + n * j];
            for (int k = 0; k < j; k++) s -= A[i + n * k] * A[j + n * k];
            A[i + n * j] = s / d;
        }
    }
    for (int c = 0; c < m; c++) {
        double *b = B + n * c;
        for (int i = 0; i < n; i++) {
            for (int k = 0; k < i; k++) b[i] -= A[i + n * k] * b[k];
            b[i] /= A[i + n * i];
        }
        for (int i = n - 1; i >= 0; i--) {
            for (int k = i + 1; k < n; k++) b[i] -= A[k + n * i] * b[k];
            b[i] /= A[i + n * i];
        }
    }
    return 1;
}

static int continuum_nsd(fe_elem_type t)
{
    return t == FE_T3 || t == FE_Q4 || t == FE_T6 || t == FE_Q8 ? 2 : 3;
}

fx_code fe__continuum_matrices(const fe__elem *e, double *ke, double *me, double *xout,
                               double *work, fx_ctx *ctx)
{
    const int nsd = continuum_nsd(e->type), nn = e->nn, nd = nsd * nn;
    const int nstr = nsd == 2 ? 3 : 6;
    const int incomp = e->type == FE_Q4 || e->type == FE_HEX8I;
    const int ni = incomp ? nsd * nsd : 0;
    const double t = nsd == 2 ? e->sec->thickness : 1.0, rho = e->mat->rho;
    double D[36], xi[64][3], w[64], N[FE__MAXNODE], dN[3 * FE__MAXNODE],
        dNx[3 * FE__MAXNODE], Jinv[9];
    /* work: B (6 x 60), DB (6 x 60), Bi and DBi (6 x 9 each), Kci (60 x 9),
     * Kii (9 x 9) */
    double *B = work, *DB = B + 6 * FE__MAXDOF, *Bi = DB + 6 * FE__MAXDOF, *DBi = Bi + 54;
    double *Kci = DBi + 54, *Kii = Kci + FE__MAXDOF * 9;
    const int varies = elasticity_varies(e);
    if (!varies) fe__elasticity(e, NULL, D);
    memset(ke, 0, sizeof *ke * (size_t)(nd * nd));
    if (ni) {
        memset(Kci, 0, sizeof *Kci * (size_t)(nd * ni));
        memset(Kii, 0, sizeof *Kii * (size_t)(ni * ni));
    }
    double J0inv[9], det0 = 0;
    if (incomp) {
        const double c0[3] = {0, 0, 0};
        fe__shape(e->type, c0, N, dN);
        det0 = jacobian(nsd, nn, e->x, dN, J0inv, dNx);
        if (!(det0 > 0)) return bad_jacobian(e, 0, det0, ctx);
    }
    const int nq = rule(e->type, 0, xi, w);
    for (int q = 0; q < nq; q++) {
        fe__shape(e->type, xi[q], N, dN);
        const double det = jacobian(nsd, nn, e->x, dN, Jinv, dNx);
        if (!(det > 0)) return bad_jacobian(e, q, det, ctx);
        if (varies) {
            double xq[3];
            fe__elem_point(e, N, xq);
            fe__elasticity(e, xq, D);
        }
        strain_rows(nsd, nn, dNx, B);
        const double f = w[q] * det * t;
        /* DB = D B; ke += B' DB f */
        for (int c = 0; c < nd; c++)
            for (int r = 0; r < nstr; r++) {
                double s = 0;
                for (int k = 0; k < nstr; k++) s += D[r + nstr * k] * B[k + nstr * c];
                DB[r + nstr * c] = s;
            }
        for (int c = 0; c < nd; c++)
            for (int r = 0; r <= c; r++) {
                double s = 0;
                for (int k = 0; k < nstr; k++) s += B[k + nstr * r] * DB[k + nstr * c];
                ke[r + nd * c] += f * s;
            }
        if (!ni) continue;
        /* incompatible modes: gradient of 1 - xi_k^2 through J0, scaled by
         * det J0 / det J (Taylor), one mode per direction and component */
        double dP[3 * 3];
        for (int k = 0; k < nsd; k++)
            for (int i = 0; i < 3; i++) {
                const double g = i < nsd ? -2 * xi[q][k] * J0inv[k + 3 * i] : 0;
                dP[3 * k + i] = g * det0 / det;
            }
        strain_rows(nsd, nsd, dP, Bi);
        for (int c = 0; c < ni; c++)
            for (int r = 0; r < nstr; r++) {
                double s = 0;
                for (int k = 0; k < nstr; k++) s += D[r + nstr * k] * Bi[k + nstr * c];
                DBi[r + nstr * c] = s;
            }
        for (int c = 0; c < ni; c++) {
            for (int r = 0; r < nd; r++) {
                double s = 0;
                for (int k = 0; k < nstr; k++) s += B[k + nstr * r] * DBi[k + nstr * c];
                Kci[r + nd * c] += f * s;
            }
            for (int r = 0; r < ni; r++) {
                double s = 0;
                for (int k = 0; k < nstr; k++) s += Bi[k + nstr * r] * DBi[k + nstr * c];
                Kii[r + ni * c] += f * s;
            }
        }
    }
    if (ni) {
        /* ke -= Kci Kii^-1 Kic */
        double X[9 * FE__MAXDOF];
        for (int c = 0; c < nd; c++)
            for (int r = 0; r < ni; r++) X[r + ni * c] = Kci[c + nd * r];
        if (!fe__small_posv(ni, Kii, nd, X))
            return FX_FAIL(ctx, FX_EINVAL, "element %ld (%s): the incompatible modes have "
                           "no stiffness (degenerate element)", e->id,
                           e->tname);
        for (int c = 0; c < nd; c++)
            for (int r = 0; r <= c; r++) {
                double s = 0;
                for (int k = 0; k < ni; k++) s += Kci[r + nd * k] * X[k + ni * c];
                ke[r + nd * c] -= s;
            }
        if (xout) memcpy(xout, X, sizeof *X * (size_t)(ni * nd));
    }
    for (int c = 0; c < nd; c++)
        for (int r = 0; r < c; r++) ke[c + nd * r] = ke[r + nd * c];
    if (!me) return FX_OK;
    memset(me, 0, sizeof *me * (size_t)(nd * nd));
    const int nm = rule(e->type, 1, xi, w);
    for (int q = 0; q < nm; q++) {
        fe__shape(e->type, xi[q], N, dN);
        const double det = jacobian(nsd, nn, e->x, dN, Jinv, dNx);
        if (!(det > 0)) return bad_jacobian(e, q, det, ctx);
        const double f = w[q] * det * t * rho;
        for (int b = 0; b < nn; b++)
            for (int a = 0; a < nn; a++) {
                const double v = f * N[a] * N[b];
                for (int k = 0; k < nsd; k++) me[(nsd * a + k) + nd * (nsd * b + k)] += v;
            }
    }
    return FX_OK;
}

int fe__continuum_field(const fe__elem *e, double *wq, double *Phi, fx_ctx *ctx, fx_code *rc)
{
    const int nsd = continuum_nsd(e->type), nn = e->nn, nd = nsd * nn;
    const double t = nsd == 2 ? e->sec->thickness : 1.0;
    double xi[64][3], w[64], N[FE__MAXNODE], dN[3 * FE__MAXNODE], dNx[3 * FE__MAXNODE],
        Jinv[9];
    const int nq = rule(e->type, 1, xi, w);
    for (int q = 0; q < nq; q++) {
        fe__shape(e->type, xi[q], N, dN);
        const double det = jacobian(nsd, nn, e->x, dN, Jinv, dNx);
        if (!(det > 0)) {
            *rc = bad_jacobian(e, q, det, ctx);
            return -1;
        }
        double *P = Phi + (size_t)q * 3 * (size_t)nd;
        memset(P, 0, sizeof *P * 3 * (size_t)nd);
        for (int a = 0; a < nn; a++)
            for (int k = 0; k < nsd; k++) P[k + 3 * (nsd * a + k)] = N[a];
        wq[q] = w[q] * det * t * e->mat->rho;
    }
    *rc = FX_OK;
    return nq;
}

/* Strain rows B (nstr x nd, as the stiffness's) at natural point xi, whose
 * Jacobian gave dNx and det: the nodal part, less the condensed
 * incompatible modes Bi X (X from fe__continuum_matrices, NULL without). */
static void strain_matrix(const fe__elem *e, const double *xi, const double *dNx, double det,
                          const double *X, double *B, double *Bi)
{
    const int nsd = continuum_nsd(e->type), nn = e->nn, nd = nsd * nn;
    const int nstr = nsd == 2 ? 3 : 6;
    strain_rows(nsd, nn, dNx, B);
    if (!X) return;
    const int ni = nsd * nsd;
    const double c0[3] = {0, 0, 0};
    double N[FE__MAXNODE], dN[3 * FE__MAXNODE], dN0x[3 * FE__MAXNODE], J0inv[9], dP[9];
    fe__shape(e->type, c0, N, dN);
    const double det0 = jacobian(nsd, nn, e->x, dN, J0inv, dN0x);
    for (int k = 0; k < nsd; k++)
        for (int i = 0; i < 3; i++)
            dP[3 * k + i] = i < nsd ? -2 * xi[k] * J0inv[k + 3 * i] * det0 / det : 0;
    strain_rows(nsd, nsd, dP, Bi);
    for (int c = 0; c < nd; c++)
        for (int r = 0; r < nstr; r++) {
            double v = 0;
            for (int k = 0; k < ni; k++) v += Bi[r + nstr * k] * X[k + ni * c];
            B[r + nstr * c] -= v;
        }
}

fx_code fe__continuum_strain(const fe__elem *e, const double *xi, double *Br, double *work,
                             fx_ctx *ctx)
{
    const int nsd = continuum_nsd(e->type), nn = e->nn, nd = nsd * nn;
    const int nstr = nsd == 2 ? 3 : 6;
    const int ni = e->type == FE_Q4 || e->type == FE_HEX8I ? nsd * nsd : 0;
    double *ke = work + 4000, *X = ke + FE__MAXDOF * FE__MAXDOF, *B = X + 9 * FE__MAXDOF;
    double *Bi = B + 6 * FE__MAXDOF;
    double N[FE__MAXNODE], dN[3 * FE__MAXNODE], dNx[3 * FE__MAXNODE], Jinv[9];
    fx_code rc;
    /* the condensed incompatible modes follow the nodes: alpha = -X u */
    if (ni && (rc = fe__continuum_matrices(e, ke, NULL, X, work, ctx))) return rc;
    fe__shape(e->type, xi, N, dN);
    const double det = jacobian(nsd, nn, e->x, dN, Jinv, dNx);
    if (!(det > 0)) return bad_jacobian(e, 0, det, ctx);
    strain_matrix(e, xi, dNx, det, ni ? X : NULL, B, Bi);
    const double nu = e->mat->nu;
    const int strain2 = e->sec->kind == FE_SEC_PLANE_STRAIN;
    for (int c = 0; c < nd; c++) {
        double *o = Br + 6 * c;
        const double *b = B + nstr * c;
        if (nsd == 3) {
            memcpy(o, b, 6 * sizeof *o);
        } else {
            o[0] = b[0], o[1] = b[1], o[3] = b[2], o[4] = o[5] = 0;
            o[2] = strain2 ? 0 : -nu / (1 - nu) * (b[0] + b[1]);   /* plane stress */
        }
    }
    return FX_OK;
}

fx_code fe__continuum_geometric(const fe__elem *e, const double *ue, double *kg, double *work,
                                fx_ctx *ctx)
{
    const int nsd = continuum_nsd(e->type), nn = e->nn, nd = nsd * nn;
    const int nstr = nsd == 2 ? 3 : 6;
    const int ni = e->type == FE_Q4 || e->type == FE_HEX8I ? nsd * nsd : 0;
    const double t = nsd == 2 ? e->sec->thickness : 1.0;
    double *ke = work + 4000, *X = ke + FE__MAXDOF * FE__MAXDOF, *B = X + 9 * FE__MAXDOF;
    double *Bi = B + 6 * FE__MAXDOF;
    double xi[64][3], w[64], N[FE__MAXNODE], dN[3 * FE__MAXNODE], dNx[3 * FE__MAXNODE],
        Jinv[9], D[36];
    fx_code rc;
    if (ni && (rc = fe__continuum_matrices(e, ke, NULL, X, work, ctx))) return rc;
    const int varies = elasticity_varies(e);
    if (!varies) fe__elasticity(e, NULL, D);
    memset(kg, 0, sizeof *kg * (size_t)(nd * nd));
    /* the stiffness's rule: the stress where the static solve's strain is */
    const int nq = rule(e->type, 0, xi, w);
    for (int q = 0; q < nq; q++) {
        fe__shape(e->type, xi[q], N, dN);
        const double det = jacobian(nsd, nn, e->x, dN, Jinv, dNx);
        if (!(det > 0)) return bad_jacobian(e, q, det, ctx);
        if (varies) {
            double xq[3];
            fe__elem_point(e, N, xq);
            fe__elasticity(e, xq, D);
        }
        strain_matrix(e, xi[q], dNx, det, ni ? X : NULL, B, Bi);
        double eps[6] = {0}, sig[6];
        for (int c = 0; c < nd; c++)
            for (int r = 0; r < nstr; r++) eps[r] += B[r + nstr * c] * ue[c];
        for (int r = 0; r < nstr; r++) {
            sig[r] = 0;
            for (int k = 0; k < nstr; k++) sig[r] += D[r + nstr * k] * eps[k];
        }
        /* Cauchy stress tensor (Voigt xx yy zz xy xz yz, plane xx yy xy) */
        double S[3][3];
        if (nsd == 3) {
            S[0][0] = sig[0], S[1][1] = sig[1], S[2][2] = sig[2];
            S[0][1] = S[1][0] = sig[3], S[0][2] = S[2][0] = sig[4];
            S[1][2] = S[2][1] = sig[5];
        } else {
            S[0][0] = sig[0], S[1][1] = sig[1], S[0][1] = S[1][0] = sig[2];
        }
        const double f = w[q] * det * t;
        for (int b = 0; b < nn; b++) {
            double Sg[3];
            for (int i = 0; i < nsd; i++) {
                Sg[i] = 0;
                for (int j = 0; j < nsd; j++) Sg[i] += S[i][j] * dNx[3 * b + j];
            }
            for (int a = 0; a < nn; a++) {
                double g = 0;
                for (int i = 0; i < nsd; i++) g += dNx[3 * a + i] * Sg[i];
                for (int k = 0; k < nsd; k++) kg[(nsd * a + k) + nd * (nsd * b + k)] += f * g;
            }
        }
    }
    return FX_OK;
}
