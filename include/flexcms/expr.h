/* Expressions of named variables with their symbolic derivatives, over
 * libmatheval, plus the piecewise functions a driver needs:
 *
 *   if(A < B, X, Y)   (also <=, >, >=)   X where the comparison holds, else Y
 *   min(X, Y), max(X, Y), step(X) (1 for X >= 0, else 0), abs(X)
 *
 * A piecewise expression is a decision tree whose leaves are ordinary
 * (smooth) expressions: evaluation picks the leaf the conditions select and
 * evaluates it, and a derivative is the derivative of that leaf.  So a ramp
 * then hold has a one-sided velocity at the corner, never the NaN or Inf a
 * derivative through a Dirac delta gives at the switching instant. */
#ifndef FLEXCMS_EXPR_H
#define FLEXCMS_EXPR_H

#include <stddef.h>

#include "flexcms/base.h"

typedef struct fx_expr fx_expr;

/* Compiles text over the variables vars[0..nvar) with the derivatives
 * ders[0..nder), each a space-separated list of variables to differentiate
 * by in turn ("t", "t t", "qd").  A variable outside vars, a malformed
 * call or an expression libmatheval cannot parse is FX_EPARSE naming the
 * part; `where` starts the message ("joint 'A' torque"). */
FX_NODISCARD fx_code fx_expr_create(fx_expr **out, const char *text, size_t nvar,
                                    const char *const *vars, size_t nder,
                                    const char *const *ders, const char *where,
                                    fx_ctx *ctx);
/* The value (which = 0) or derivative which - 1 at vals[0..nvar). */
double fx_expr_eval(const fx_expr *e, size_t which, const double *vals);
/* The number of smooth pieces (1 for an expression without switches). */
size_t fx_expr_npieces(const fx_expr *e);
void fx_expr_destroy(fx_expr **e);

#endif
