/* The flexcms test harness: assertions that report and count, so one run
 * shows every failing check.  Each test program returns non-zero if any
 * check failed. */
#ifndef FX_TEST_H
#define FX_TEST_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "flexcms/base.h"

static int fx_test_fails;
static int fx_test_checks;

#define EXPECT(cond) do {                                                     \
    fx_test_checks++;                                                         \
    if (!(cond)) {                                                            \
        fprintf(stderr, "%s:%d: expected %s\n", __FILE__, __LINE__, #cond);   \
        fx_test_fails++; } } while (0)

/* |got - want| <= atol + rtol |want|; NaN fails. */
#define EXPECT_NEAR(got, want, rtol, atol) do {                               \
    double g_ = (got), w_ = (want);                                           \
    fx_test_checks++;                                                         \
    if (!(fabs(g_ - w_) <= (atol) + (rtol) * fabs(w_))) {                     \
        fprintf(stderr, "%s:%d: %s = %.17g, want %.17g (rtol %g, atol %g)\n", \
                __FILE__, __LINE__, #got, g_, w_, (double)(rtol), (double)(atol)); \
        fx_test_fails++; } } while (0)

#define EXPECT_EQ_INT(got, want) do {                                         \
    long long g_ = (long long)(got), w_ = (long long)(want);                  \
    fx_test_checks++;                                                         \
    if (g_ != w_) {                                                           \
        fprintf(stderr, "%s:%d: %s = %lld, want %lld\n", __FILE__, __LINE__,  \
                #got, g_, w_);                                                \
        fx_test_fails++; } } while (0)

/* A call that must succeed; prints the context's message if it does not. */
#define EXPECT_OK(ctx, call) do {                                             \
    fx_test_checks++;                                                         \
    if ((call) != FX_OK) {                                                    \
        char b_[1200];                                                        \
        fprintf(stderr, "%s:%d: %s failed: %s\n", __FILE__, __LINE__, #call,  \
                fx_status_format(fx_ctx_status(ctx), b_, sizeof b_));         \
        fx_test_fails++;                                                      \
        fx_ctx_clear(ctx); } } while (0)

#define EXPECT_STR_CONTAINS(hay, needle) do {                                 \
    fx_test_checks++;                                                         \
    if (!strstr((hay), (needle))) {                                           \
        fprintf(stderr, "%s:%d: \"%s\" does not contain \"%s\"\n", __FILE__,  \
                __LINE__, (hay), (needle));                                   \
        fx_test_fails++; } } while (0)

/* Prints what failed and the context's status (message, input, source). */
static inline void fx_test_report(fx_ctx *ctx, const char *what)
{
    char b[1200];
    fprintf(stderr, "%s: %s\n", what, fx_status_format(fx_ctx_status(ctx), b, sizeof b));
}

/* A new directory /tmp/<prefix>.XXXXXX for a test's files, named in dir
 * (n bytes); 0 if it could not be made. */
static inline int fx_test_mkdtemp(char *dir, size_t n, const char *prefix)
{
    snprintf(dir, n, "/tmp/%s.XXXXXX", prefix);
    return mkdtemp(dir) != NULL;
}

/* Removes the directory dir and what it holds; 0 on failure. */
static inline int fx_test_rmtree(const char *dir)
{
    char cmd[400];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    return system(cmd) == 0;
}

/* The exit status of a test program: non-zero if a check failed or if no
 * check ran at all (a test that checks nothing must not pass). */
static inline int fx_test_done(const char *name)
{
    fprintf(stderr, "%s: %d checks, %d failed%s\n", name, fx_test_checks, fx_test_fails,
            fx_test_checks ? "" : ": no check ran");
    return fx_test_fails != 0 || fx_test_checks == 0;
}

#endif
