// The calibration / control split: counts and fractions, determinism per seed, the
// set column, and the usage errors.
#include <algorithm>
#include <cstring>
#include <functional>
#include <string>

#include "data/dataset.hpp"
#include "data/split.hpp"
#include "util/errors.hpp"
#include "rcal_test.h"  // last: see its comment

namespace {

rcal::Dataset poses(const size_t k, const bool with_set = false)
{
    rcal::Dataset d;
    d.file = "d.csv";
    d.has_set = with_set;
    d.poses.resize(k);
    for (size_t i = 0; i < k; ++i) {
        d.poses[i].set = with_set ? (i % 3 == 0 ? rcal::PoseSet::Control : rcal::PoseSet::Calibration)
                                  : rcal::PoseSet::Unassigned;
    }
    return d;
}

template <typename E>
void expect_throw(const std::function<void()>& f, const char* what)
{
    try {
        f();
    } catch (const E& e) {
        if (std::strstr(e.what(), what) == nullptr) {
            fail_msg("'%s' lacks '%s'", e.what(), what);
        }
        return;
    }
    fail_msg("no error, expected '%s'", what);
}

void test_split_control_counts_and_fractions(void**)
{
    assert_int_equal(rcal::control_count("0", 81), 0);
    assert_int_equal(rcal::control_count("41", 81), 41);
    assert_int_equal(rcal::control_count("0.5", 81), 41);   // 40.5 rounds up
    assert_int_equal(rcal::control_count("0.25", 81), 20);  // 20.25
    assert_int_equal(rcal::control_count("0.001", 81), 1);  // a fraction asks for at least one
    expect_throw<rcal::UsageError>([] { (void)rcal::control_count("81", 81); }, "leaves no calibration pose");
    expect_throw<rcal::UsageError>([] { (void)rcal::control_count("1.0", 81); }, "a fraction in (0, 1)");
    expect_throw<rcal::UsageError>([] { (void)rcal::control_count("-3", 81); }, "not '-3'");
    expect_throw<rcal::UsageError>([] { (void)rcal::control_count("half", 81); }, "not 'half'");
    expect_throw<rcal::UsageError>([] { (void)rcal::control_count("", 81); }, "--control");
}

void test_split_is_a_deterministic_partition(void**)
{
    const rcal::Dataset d = poses(81);
    const rcal::Split a = rcal::make_split(d, std::string("41"), 7);
    const rcal::Split b = rcal::make_split(d, std::string("41"), 7);
    const rcal::Split c = rcal::make_split(d, std::string("41"), 8);
    assert_int_equal(a.control.size(), 41);
    assert_int_equal(a.calibration.size(), 40);
    assert_true(a.control == b.control && a.calibration == b.calibration);
    assert_false(a.control == c.control);
    assert_true(std::is_sorted(a.control.begin(), a.control.end()));
    assert_true(std::is_sorted(a.calibration.begin(), a.calibration.end()));
    const std::vector<size_t> all = a.complete();
    assert_int_equal(all.size(), 81);
    for (size_t i = 0; i < all.size(); ++i) {
        assert_int_equal(all[i], i);
    }
    // The seed really randomises: not simply the first or last poses.
    assert_true(a.control.front() < 20 && a.control.back() > 60);
    const rcal::Split none = rcal::make_split(d, std::nullopt, 7);
    assert_int_equal(none.calibration.size(), 81);
    assert_true(none.control.empty());
}

void test_split_follows_the_set_column(void**)
{
    const rcal::Dataset d = poses(9, true);
    const rcal::Split s = rcal::make_split(d, std::nullopt, 1);
    assert_true(s.control == std::vector<size_t>({0, 3, 6}));
    assert_true(s.calibration == std::vector<size_t>({1, 2, 4, 5, 7, 8}));
    expect_throw<rcal::UsageError>([&] { (void)rcal::make_split(d, std::string("3"), 1); },
                                   "--control conflicts with the set column of d.csv");
    rcal::Dataset only_ctl = d;
    for (auto& p : only_ctl.poses) {
        p.set = rcal::PoseSet::Control;
    }
    expect_throw<rcal::InputError>([&] { (void)rcal::make_split(only_ctl, std::nullopt, 1); }, "no row 'cal'");
    assert_int_equal(rcal::split_by_set_column(only_ctl).control.size(), 9);
}

}  // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_split_control_counts_and_fractions),
        cmocka_unit_test(test_split_is_a_deterministic_partition),
        cmocka_unit_test(test_split_follows_the_set_column),
    };
    return cmocka_run_group_tests_name("split", tests, nullptr, nullptr);
}
