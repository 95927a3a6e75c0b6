/* White-box tests of the internal math helpers (firmware/src/rcal_internal.h): the
 * real-time sincos against libm, over the joint range and beyond. */
#include <math.h>

#include "rcal_internal.h"
#include "rcal_test.h"
#include "rcal_test_models.h"

static void check_at(const double x, const double tol)
{
    rcal_real_t s;
    rcal_real_t c;
    real_sincos((rcal_real_t)x, &s, &c);
    /* Compare with libm at the argument actually passed (rounded to rcal_real_t). */
    const double xr = (double)(rcal_real_t)x;
    RCAL_ASSERT_NEAR(s, sin(xr), tol, 0.0);
    RCAL_ASSERT_NEAR(c, cos(xr), tol, 0.0);
}

static void test_sincos_matches_libm_over_joint_range(void** state)
{
    (void)state;
    uint64_t rng = 41;
    const double tol = RCAL_TOL(2.3e-16, 1.8e-7);
    for (int k = 0; k < 200000; ++k) {
        check_at(rcal_test_uniform(&rng, -7.0, 7.0), tol);
    }
}

static void test_sincos_matches_libm_at_quadrant_boundaries(void** state)
{
    (void)state;
    const double tol = RCAL_TOL(2.3e-16, 1.8e-7);
    for (int k = -16; k <= 16; ++k) {
        const double b = k * 0.78539816339744830962;
        check_at(b, tol);
        check_at(nextafter(b, 1e9), tol);
        check_at(nextafter(b, -1e9), tol);
    }
    check_at(0.0, 0.0);
    check_at(-0.0, 0.0);
    check_at(1e-300, 0.0);
}

static void test_sincos_large_arguments_stay_accurate(void** state)
{
    (void)state;
    uint64_t rng = 42;
    /* Reduction error grows with k; far beyond any joint range it is still tiny. */
    const double lim = RCAL_TOL(1e5, 4000.0);
    for (int k = 0; k < 20000; ++k) {
        check_at(rcal_test_uniform(&rng, -lim, lim), RCAL_TOL(1e-12, 6e-5));
    }
    /* Past the limit (no joint value; FK refuses it) the result is NaN: no libm. */
    rcal_real_t s;
    rcal_real_t c;
    real_sincos((rcal_real_t)RCAL_TOL(1.0000001e5, 4000.5), &s, &c);
    assert_true(isnan(s) && isnan(c));
    real_sincos((rcal_real_t)INFINITY, &s, &c);
    assert_true(isnan(s) && isnan(c));
    assert_true(real_in_sincos_range((rcal_real_t)RCAL_TOL(1e5, 4000.0)));
    assert_false(real_in_sincos_range((rcal_real_t)RCAL_TOL(1.0000001e5, 4000.5)));
    assert_false(real_in_sincos_range((rcal_real_t)NAN));
}

static void test_sincos_nan_gives_nan(void** state)
{
    (void)state;
    rcal_real_t s;
    rcal_real_t c;
    real_sincos((rcal_real_t)NAN, &s, &c);
    assert_true(isnan(s) && isnan(c));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sincos_matches_libm_over_joint_range),
        cmocka_unit_test(test_sincos_matches_libm_at_quadrant_boundaries),
        cmocka_unit_test(test_sincos_large_arguments_stay_accurate),
        cmocka_unit_test(test_sincos_nan_gives_nan),
    };
    return cmocka_run_group_tests_name("internal_math", tests, NULL, NULL);
}
