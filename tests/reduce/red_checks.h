/* Checks of a reduced body's field-mass data against its own mass and
 * first moment: rigid translations t_c of the interface give
 * t_c' S_ab t_d = m delta_ac delta_bd and sx_ab . t_c = s_a delta_bc, for
 * a, b, c, d < na (2 planar, 3 spatial), to 1e-10 relative: the interface
 * rigid vectors reproduce rigid motion only to check_rigid_repro (1e-11 for
 * a shell strip). */
#ifndef RED_CHECKS_H
#define RED_CHECKS_H

#include <stdlib.h>

#include "flexcms/reduce.h"
#include "fx_test.h"

static inline void check_field_rigid(const red_body *b, int na)
{
    const size_t n = b->n, nb = b->nb;
    double *tb = calloc(3 * n, sizeof *tb);
    for (size_t k = 0; k < nb; k++)
        if (b->bcomp[k] <= 3) tb[(size_t)(b->bcomp[k] - 1) * n + k] = 1;
    EXPECT_EQ_INT(b->have_field_mass, 1);
    for (int a = 0; a < na; a++)
        for (int bb = 0; bb < na; bb++) {
            const double *Sab = b->S + (size_t)(a + 3 * bb) * n * n;
            const double *sxab = b->sx + (size_t)(a + 3 * bb) * n;
            for (int c = 0; c < na; c++) {
                const double *tc = tb + (size_t)c * n;
                double sxt = 0;
                for (size_t i = 0; i < n; i++) sxt += sxab[i] * tc[i];
                EXPECT_NEAR(sxt, bb == c ? b->first_moment[a] : 0, 0,
                            1e-10 * (fabs(b->first_moment[0]) + b->mass));
                for (int d = 0; d < na; d++) {
                    const double *td = tb + (size_t)d * n;
                    double q = 0;
                    for (size_t j = 0; j < n; j++)
                        for (size_t i = 0; i < n; i++) q += tc[i] * Sab[i + j * n] * td[j];
                    EXPECT_NEAR(q, a == c && bb == d ? b->mass : 0, 0, 1e-10 * b->mass);
                }
            }
        }
    free(tb);
}

/* The mass, centre and inertia about the corner of b against those of
 * the uniform box [0,L0] x [0,L1] x [0,L2] of mass m: J_xx = m (L1^2 +
 * L2^2) / 3 (and cyclic), J_xy = -m L0 L1 / 4 (and the other products). */
static inline void check_box_inertia(const red_body *b, double mass, const double L[3])
{
    EXPECT_NEAR(b->mass, mass, 1e-12, 0);
    for (int d = 0; d < 3; d++) EXPECT_NEAR(b->first_moment[d] / mass, L[d] / 2, 1e-12, 0);
    for (int p = 0; p < 3; p++)
        for (int q = 0; q < 3; q++) {
            const double want = p == q ? mass * (L[(p + 1) % 3] * L[(p + 1) % 3] +
                                                 L[(p + 2) % 3] * L[(p + 2) % 3]) / 3
                                       : -mass * L[p] * L[q] / 4;
            EXPECT_NEAR(b->inertia[p + 3 * q], want, 1e-11, 0);
        }
}

/* The mass, centre and inertia about the corner of b against those of
 * the plate [0,L] x [0,W] at z = 0 of mass m and thickness t: J_xx = m
 * (W^2/3 + t^2/12), J_yy = m (L^2/3 + t^2/12) (the t^2 terms the shell's
 * rotary inertia), J_zz = m (L^2 + W^2) / 3 + m t^2 / 12 (the drilling
 * rotation gets the same), J_xy = -m L W / 4. */
static inline void check_plate_inertia(const red_body *b, double mass, double L, double W,
                                       double t)
{
    EXPECT_NEAR(b->mass, mass, 1e-12, 0);
    EXPECT_NEAR(b->first_moment[0] / mass, L / 2, 1e-12, 0);
    EXPECT_NEAR(b->first_moment[1] / mass, W / 2, 1e-12, 0);
    EXPECT_NEAR(b->first_moment[2], 0, 0, 1e-15);
    EXPECT_NEAR(b->inertia[0], mass * (W * W / 3 + t * t / 12), 1e-11, 0);
    EXPECT_NEAR(b->inertia[4], mass * (L * L / 3 + t * t / 12), 1e-11, 0);
    EXPECT_NEAR(b->inertia[8], mass * (L * L + W * W) / 3 + mass * t * t / 12, 1e-11, 0);
    EXPECT_NEAR(b->inertia[3], -mass * L * W / 4, 1e-11, 0);
}

#endif
