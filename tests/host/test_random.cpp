// The deterministic generator against the published splitmix64 output (reference
// implementation, seed 0), and the range of uniform().
#include "random.hpp"
#include "rcal_test.h"  // last: see its comment

namespace {

void test_random_splitmix_matches_reference_vector(void**)
{
    rcal::SplitMix64 rng(0);
    assert_true(rng.next() == 0xe220a8397b1dcdafULL);
    assert_true(rng.next() == 0x6e789e6aa1b965f4ULL);
    assert_true(rng.next() == 0x06c45d188009454fULL);
}

void test_random_uniform_in_unit_interval(void**)
{
    rcal::SplitMix64 rng(12345);
    double lo = 1.0;
    double hi = 0.0;
    for (int k = 0; k < 10000; ++k) {
        const double u = rng.uniform();
        assert_true(u >= 0.0 && u < 1.0);
        lo = u < lo ? u : lo;
        hi = u > hi ? u : hi;
    }
    assert_true(lo < 0.001 && hi > 0.999);
}

}  // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_random_splitmix_matches_reference_vector),
        cmocka_unit_test(test_random_uniform_in_unit_interval),
    };
    return cmocka_run_group_tests_name("random", tests, nullptr, nullptr);
}
