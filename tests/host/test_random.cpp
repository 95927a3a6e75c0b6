// rcal's own generator against the reference outputs of SplitMix64 and xoshiro256**
// (the published test values), and the distributions it derives.
#include <cmath>
#include <cstdint>
#include <vector>

#include "util/random.hpp"
#include "rcal_test.h"  // last: see its comment

namespace {

void test_random_splitmix64_matches_reference_outputs(void**)
{
    // SplitMix64 from state 0 (Vigna's splitmix64.c).
    std::uint64_t s = 0;
    assert_true(rcal::splitmix64(s) == 0xe220a8397b1dcdafULL);
    assert_true(rcal::splitmix64(s) == 0x6e789e6aa1b965f4ULL);
    assert_true(rcal::splitmix64(s) == 0x06c45d188009454fULL);
}

void test_random_xoshiro_matches_reference_outputs(void**)
{
    // xoshiro256** from the state {1, 2, 3, 4}.
    rcal::Rng r = rcal::Rng::from_state(1, 2, 3, 4);
    assert_true(r.next() == 11520ULL);
    assert_true(r.next() == 0ULL);
    assert_true(r.next() == 1509978240ULL);
    assert_true(r.next() == 1215971899390074240ULL);
}

void test_random_same_seed_same_sequence(void**)
{
    rcal::Rng a(42);
    rcal::Rng b(42);
    rcal::Rng c(43);
    bool differs = false;
    for (int i = 0; i < 100; ++i) {
        const std::uint64_t x = a.next();
        assert_true(x == b.next());
        differs = differs || x != c.next();
    }
    assert_true(differs);
}

void test_random_below_and_uniform_stay_in_range_and_are_flat(void**)
{
    rcal::Rng r(7);
    std::vector<int> count(7, 0);
    const int draws = 70000;
    for (int i = 0; i < draws; ++i) {
        const std::uint64_t k = r.below(7);
        assert_true(k < 7);
        ++count[k];
        const double u = r.uniform();
        assert_true(u >= 0.0 && u < 1.0);
    }
    // Each bin expects 10000 with s.dev. ~93: 5 s.dev. is a safe bound.
    for (const int c : count) {
        assert_true(std::abs(c - draws / 7) < 470);
    }
    assert_true(r.below(1) == 0);
}

void test_random_normal_has_unit_variance(void**)
{
    rcal::Rng r(1);
    const int n = 200000;
    double sum = 0.0;
    double sum_sq = 0.0;
    for (int i = 0; i < n; ++i) {
        const double z = r.normal();
        sum += z;
        sum_sq += z * z;
    }
    const double mean = sum / n;
    // The standard errors are 1/sqrt(n) = 0.0022 for the mean, sqrt(2/n) = 0.0032 for the variance.
    RCAL_ASSERT_NEAR(mean, 0.0, 0.011, 0);
    RCAL_ASSERT_NEAR(sum_sq / n - mean * mean, 1.0, 0.016, 0);
}

}  // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_random_splitmix64_matches_reference_outputs),
        cmocka_unit_test(test_random_xoshiro_matches_reference_outputs),
        cmocka_unit_test(test_random_same_seed_same_sequence),
        cmocka_unit_test(test_random_below_and_uniform_stay_in_range_and_are_flat),
        cmocka_unit_test(test_random_normal_has_unit_variance),
    };
    return cmocka_run_group_tests_name("random", tests, nullptr, nullptr);
}
