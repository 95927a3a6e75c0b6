/* What every rcal test needs: cmocka in the include order 1.1.5 requires, near-asserts
 * for doubles that report the caller's line and treat NaN as failure, and tolerances
 * that follow the build's real type.
 * C++ tests include this header last: cmocka's fail() macro clashes with
 * std::basic_ios::fail in any standard header included after it. */
#ifndef RCAL_TEST_H
#define RCAL_TEST_H

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

/* cmocka 1.1.5's header has no extern "C" of its own. */
#ifdef __cplusplus
extern "C" {
#endif
#include <cmocka.h>
#ifdef __cplusplus
}
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* Fails the running test unless |a - b| <= abs_tol + rel_tol * max(|a|, |b|).
 * NaN on either side fails. */
void rcal_assert_near(double a, double b, double abs_tol, double rel_tol, const char* a_text,
                      const char* b_text, const char* file, int line);

/* The same, element by element over n entries. */
void rcal_assert_vec_near(const double* a, const double* b, size_t n, double abs_tol, double rel_tol,
                          const char* a_text, const char* b_text, const char* file, int line);

#ifdef __cplusplus
}
#endif

#ifdef __cplusplus
#define RCAL_TEST_DOUBLE(x) static_cast<double>(x)
#else
#define RCAL_TEST_DOUBLE(x) ((double)(x))
#endif

#define RCAL_ASSERT_NEAR(a, b, abs_tol, rel_tol) \
    rcal_assert_near(RCAL_TEST_DOUBLE(a), RCAL_TEST_DOUBLE(b), (abs_tol), (rel_tol), #a, #b, __FILE__, __LINE__)

#define RCAL_ASSERT_VEC_NEAR(a, b, n, abs_tol, rel_tol) \
    rcal_assert_vec_near((a), (b), (n), (abs_tol), (rel_tol), #a, #b, __FILE__, __LINE__)

/* A tolerance chosen by the firmware build's real type. */
#if defined(RCAL_SINGLE_PRECISION) && RCAL_SINGLE_PRECISION
#define RCAL_TOL(for_double, for_float) (for_float)
#else
#define RCAL_TOL(for_double, for_float) (for_double)
#endif

/* Guard words written just past output arrays and checked after each call. */
#define RCAL_GUARD_WORD 0xDEADBEEFu

#endif /* RCAL_TEST_H */
