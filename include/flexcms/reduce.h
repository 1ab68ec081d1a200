/* src/reduce: Craig-Bampton reduction and the reduced flexible body.
 *
 * A reduced body is the data contract between src/reduce (which computes it
 * and writes it to the body file) and src/dyn (which integrates it).  Its
 * reduced coordinates are [u_b; eta]: the nb interface DOFs first, then the
 * nm fixed-interface modal coordinates; u_all = T [u_b; eta].
 *
 * Inertia invariants (../shared/DESIGN.md section 6), all in the body's
 * model frame, about its origin.  With t_a the rigid translation fields,
 * r_a the rigid rotation fields (translational entries e_a x x_k, rotational
 * entries e_a), X0 the position field (node coordinates in the translational
 * entries) and G_ab the field mass matrices (fe: entries are the integral
 * of phi_i^a phi_j^b rho dV, so that u' G_ab v is the mass integral of
 * u^a v^b):
 *   mass           m    = t_a' M t_a
 *   first_moment   s_a  = t_a' M X0
 *   inertia        J_ab = r_a' M r_b                        (3 x 3)
 *   Ct             row a = t_a' M T                          (3 x n)
 *   Cr             row a = r_a' M T                          (3 x n)
 *   S              S_ab = T' G_ab T                          (9 blocks n x n)
 *   sx             sx_ab = X0_a' G_ab T  with X0_a the a-component of X0
 *                  in G's translational entries              (9 rows of n)
 * K and M are K_cb = T' K T and M_cb = T' M T.  A planar body (dim 2) uses
 * a, b in {x, y} only; its z rows and blocks are zero. */
#ifndef FLEXCMS_REDUCE_H
#define FLEXCMS_REDUCE_H

#include <stddef.h>

#include "flexcms/base.h"

typedef struct red_body {
    int dim;                 /* 2 (planar) or 3                                */
    size_t n, nb, nm;        /* n = nb + nm                                   */
    double *K, *M;           /* n x n, column-major                           */

    long *bnode;             /* nb: node id of each interface DOF             */
    int *bcomp;              /* nb: its component 1..6                        */
    size_t ninode;           /* distinct interface nodes                      */
    long *inode;             /* ninode ids                                    */
    double *ixyz;            /* 3 per interface node                          */
    double *freq_hz;         /* nm fixed-interface natural frequencies        */

    double mass;
    double first_moment[3];
    double inertia[9];       /* J about the origin, column-major 3 x 3        */
    double *Ct, *Cr;         /* 3 x n each, column-major (Ct[a + 3 j])        */
    double *S;               /* 9 blocks n x n: S_ab at S + (a + 3 b) n n     */
    double *sx;              /* 9 x n: sx_ab at sx + (a + 3 b) n              */

    /* Recovery data (optional, nrec = 0 when absent): rows of T. */
    size_t nrec;
    long *rnode;             /* nrec node ids                                 */
    int *rcomp;              /* nrec components                               */
    double *Trec;            /* nrec x n, column-major                        */

    /* Checks computed at reduction time. */
    double check_rigid_residual;   /* ||K_cb R_b|| / (||K_cb|| ||R_b||)        */
    double check_mass_rel;         /* |m_cb - m| / m                          */
    double check_com_rel;          /* centre of mass error / body size        */
    double check_inertia_rel;      /* ||J_cb - J|| / ||J||                     */
    double check_ortho;            /* max |Phi' M_ii Phi - I|                  */

    char source[256];        /* provenance: model file                         */
    char options[256];       /* provenance: reduction options                  */
    char units[64];          /* e.g. "m kg s N"                                */
} red_body;

/* Allocates every array for the given sizes (zeroed); nrec may be 0. */
FX_NODISCARD fx_code red_body_alloc(red_body **out, int dim, size_t nb, size_t nm,
                                    size_t ninode, size_t nrec, fx_ctx *ctx);
void red_body_destroy(red_body **b);

#endif
