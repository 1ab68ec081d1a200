/* A test program that runs no check must fail: fx_test_done's exit status
 * without any EXPECT is non-zero (meson runs this with should_fail). */
#include "fx_test.h"

int main(void) { return fx_test_done("fx_test_empty"); }
