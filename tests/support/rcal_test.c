/* Near-asserts for doubles (cmocka 1.1.5 has only single-precision float compares). */
#include "rcal_test.h"

#include <math.h>
#include <stdio.h>

static int near(const double a, const double b, const double abs_tol, const double rel_tol)
{
    if (isnan(a) || isnan(b)) {
        return 0;
    }
    const double scale = fmax(fabs(a), fabs(b));
    return fabs(a - b) <= abs_tol + rel_tol * scale;
}

void rcal_assert_near(const double a, const double b, const double abs_tol, const double rel_tol,
                      const char* const a_text, const char* const b_text, const char* const file,
                      const int line)
{
    if (!near(a, b, abs_tol, rel_tol)) {
        print_error("%s = %.17g is not near %s = %.17g (diff %.3g, abs_tol %.3g, rel_tol %.3g)\n", a_text, a,
                    b_text, b, a - b, abs_tol, rel_tol);
        _fail(file, line);
    }
}

void rcal_assert_vec_near(const double* const a, const double* const b, const size_t n, const double abs_tol,
                          const double rel_tol, const char* const a_text, const char* const b_text,
                          const char* const file, const int line)
{
    for (size_t i = 0; i < n; ++i) {
        if (!near(a[i], b[i], abs_tol, rel_tol)) {
            print_error("%s[%zu] = %.17g is not near %s[%zu] = %.17g (diff %.3g, abs_tol %.3g, rel_tol %.3g)\n",
                        a_text, i, a[i], b_text, i, b[i], a[i] - b[i], abs_tol, rel_tol);
            _fail(file, line);
        }
    }
}
