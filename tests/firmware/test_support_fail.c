/* Proves the near-asserts can fail: this executable must exit non-zero (the test
 * runner expects that of every test_*_fail). If RCAL_ASSERT_NEAR ever passed on these,
 * every other test's tolerance check would be worthless. */
#include <math.h>

#include "rcal_test.h"

static void test_near_fails_outside_tolerance(void** state)
{
    (void)state;
    RCAL_ASSERT_NEAR(1.0, 1.0 + 1e-6, 1e-9, 1e-9);
}

static void test_near_fails_on_nan(void** state)
{
    (void)state;
    RCAL_ASSERT_NEAR(NAN, NAN, 1.0, 1.0);
}

static void test_vec_near_fails_on_one_bad_element(void** state)
{
    (void)state;
    const double a[3] = {1.0, 2.0, 3.0};
    const double b[3] = {1.0, 2.5, 3.0};
    RCAL_ASSERT_VEC_NEAR(a, b, 3, 1e-3, 0.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_near_fails_outside_tolerance),
        cmocka_unit_test(test_near_fails_on_nan),
        cmocka_unit_test(test_vec_near_fails_on_one_bad_element),
    };
    /* cmocka returns the number of failed tests: 3 here when the asserts work. */
    return cmocka_run_group_tests_name("support_fail", tests, NULL, NULL) == 3 ? 1 : 0;
}
