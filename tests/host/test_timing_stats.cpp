// Loop timing statistics and the fixed-rate loop: percentiles of known samples, the
// loop's deadline grid and its count of missed deadlines.
#include <time.h>

#include <atomic>
#include <cerrno>
#include <cstdint>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "controller/rt_loop.hpp"
#include "controller/timing_stats.hpp"
#include "util/errors.hpp"
#include "rcal_test.h"  // last: see its comment

namespace {

void test_stats_of_known_samples(void**)
{
    rcal::TimingStats s;
    assert_int_equal(s.count(), 0);
    RCAL_ASSERT_NEAR(s.percentile_us(0.99), 0.0, 0.0, 0.0);
    RCAL_ASSERT_NEAR(s.mean_us(), 0.0, 0.0, 0.0);
    // 1, 2, ..., 100 us
    for (int i = 1; i <= 100; ++i) {
        s.add(1000LL * i);
    }
    assert_int_equal(s.count(), 100);
    RCAL_ASSERT_NEAR(s.mean_us(), 50.5, 1e-12, 0.0);
    RCAL_ASSERT_NEAR(s.max_us(), 100.0, 0.0, 0.0);
    // the p-quantile is within one bin (0.25 us) above the true one, never above the max
    RCAL_ASSERT_NEAR(s.percentile_us(0.5), 50.25, 1e-9, 0.0);
    RCAL_ASSERT_NEAR(s.percentile_us(0.99), 99.25, 1e-9, 0.0);
    RCAL_ASSERT_NEAR(s.percentile_us(1.0), 100.0, 0.0, 0.0);
    RCAL_ASSERT_NEAR(s.percentile_us(0.0), 1.25, 1e-9, 0.0);
    // beyond the histogram: counted in the last bin, the max stays exact
    s.add(50'000'000);
    RCAL_ASSERT_NEAR(s.max_us(), 50000.0, 0.0, 0.0);
    RCAL_ASSERT_NEAR(s.percentile_us(1.0), 50000.0, 0.0, 0.0);
    s.add(-5);  // a negative sample counts as 0
    assert_int_equal(s.count(), 102);
    s.clear();
    assert_int_equal(s.count(), 0);
    RCAL_ASSERT_NEAR(s.max_us(), 0.0, 0.0, 0.0);
}

// Against the sorted samples: the p-quantile is the ceil(p * n)-th smallest sample,
// which the histogram gives to within one bin above, never above the largest sample.
void test_stats_match_sorted_random_samples(void**)
{
    std::mt19937_64 gen(42);
    std::lognormal_distribution<double> lateness(std::log(8000.0), 1.0);  // ~8 us, long tail [ns]
    std::vector<std::int64_t> samples;
    rcal::TimingStats s;
    double sum = 0.0;
    for (int i = 0; i < 20000; ++i) {
        const auto v = static_cast<std::int64_t>(lateness(gen));
        samples.push_back(v);
        s.add(v);
        sum += static_cast<double>(v);
    }
    std::sort(samples.begin(), samples.end());
    RCAL_ASSERT_NEAR(s.mean_us(), sum / 20000.0 * 1e-3, 1e-9, 0.0);
    RCAL_ASSERT_NEAR(s.max_us(), static_cast<double>(samples.back()) * 1e-3, 0.0, 0.0);
    for (const double p : {0.01, 0.5, 0.9, 0.99, 0.999, 1.0}) {
        const auto rank = static_cast<size_t>(std::ceil(p * 20000.0));
        const double truth_us = static_cast<double>(samples[rank - 1]) * 1e-3;
        const double got = s.percentile_us(p);
        if (!(got >= truth_us && got <= truth_us + 0.25 && got <= s.max_us())) {
            fail_msg("p%.3f: histogram %.3f us, sorted samples %.3f us", p, got, truth_us);
        }
    }
}

void test_loop_runs_on_a_fixed_grid(void**)
{
    std::atomic<bool> stop{false};
    std::vector<rcal::TickTiming> ticks;
    ticks.reserve(200);
    const std::int64_t before = rcal::monotonic_ns();
    const std::uint64_t missed =
        rcal::run_fixed_rate(1000.0, stop, 200, [&](const rcal::TickTiming& t) { ticks.push_back(t); });
    assert_int_equal(ticks.size(), 200);
    assert_true(ticks[0].deadline_ns >= before + 1'000'000);
    std::uint64_t grid = 0;
    for (size_t i = 0; i < ticks.size(); ++i) {
        const rcal::TickTiming& t = ticks[i];
        assert_int_equal(t.index, i);
        assert_true(t.late_ns >= 0);
        assert_true(t.wake_ns == t.deadline_ns + t.late_ns);
        if (i > 0) {
            // deadlines stay on the 1 ms grid, whatever the lateness (missed ones skipped)
            const std::int64_t step = t.deadline_ns - ticks[i - 1].deadline_ns;
            assert_int_equal(step % 1'000'000, 0);
            grid += static_cast<std::uint64_t>(step / 1'000'000);
            assert_true(t.period_ns == t.wake_ns - ticks[i - 1].wake_ns);
        }
    }
    // ticks + missed deadlines = grid points passed (the count returned may add misses
    // of the last tick's own work)
    assert_int_equal(ticks[0].missed, 0);
    assert_int_equal(grid, 199 + ticks.back().missed);
    assert_true(missed >= ticks.back().missed);
}

void test_loop_counts_the_deadlines_a_long_tick_misses(void**)
{
    std::atomic<bool> stop{false};
    std::vector<rcal::TickTiming> ticks;
    const std::uint64_t missed = rcal::run_fixed_rate(1000.0, stop, 6, [&](const rcal::TickTiming& t) {
        ticks.push_back(t);
        if (t.index == 2) {
            const timespec long_work{0, 3'500'000};  // 3.5 ms of "work"
            nanosleep(&long_work, nullptr);
        }
    });
    assert_int_equal(ticks.size(), 6);
    // the 3.5 ms tick passed 3 or more grid points; the next tick starts at the next one ahead
    assert_true(ticks[3].missed - ticks[2].missed >= 3);
    assert_true(missed >= ticks[5].missed);
    const std::int64_t step = ticks[3].deadline_ns - ticks[2].deadline_ns;
    assert_int_equal(step, static_cast<std::int64_t>(1'000'000 * (1 + ticks[3].missed - ticks[2].missed)));
    assert_true(ticks[3].wake_ns >= ticks[2].wake_ns + 3'500'000);
}

void test_loop_stops_on_request_and_refuses_bad_rates(void**)
{
    std::atomic<bool> stop{false};
    int n = 0;
    (void)rcal::run_fixed_rate(2000.0, stop, 0, [&](const rcal::TickTiming&) {
        if (++n == 10) {
            stop.store(true);
        }
    });
    assert_int_equal(n, 10);
    for (const double bad : {0.0, -1.0, 0.5, 2e5}) {
        bool threw = false;
        try {
            (void)rcal::run_fixed_rate(bad, stop, 1, [](const rcal::TickTiming&) {});
        } catch (const rcal::UsageError&) {
            threw = true;
        }
        assert_true(threw);
    }
}

void test_realtime_setup_reports_what_it_did(void**)
{
    const rcal::RealtimeSetup none = rcal::make_realtime(0, false);
    assert_false(none.fifo);
    assert_false(none.locked);
    assert_int_equal(none.fifo_errno, 0);
    assert_non_null(std::strstr(none.describe().c_str(), "normal scheduling"));
    rcal::RealtimeSetup refused;
    refused.fifo_errno = EPERM;
    refused.lock_errno = EPERM;
    assert_non_null(std::strstr(refused.describe().c_str(), "SCHED_FIFO refused"));
    assert_non_null(std::strstr(refused.describe().c_str(), "mlockall refused"));
    // a thread of our own, with its small stack, runs and joins
    std::atomic<int> ran{0};
    rcal::Thread t;
    t.start([&] { ran.store(1); }, 64 * 1024);
    assert_true(t.running());
    t.join();
    assert_false(t.running());
    assert_int_equal(ran.load(), 1);
}

}  // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_stats_of_known_samples),
        cmocka_unit_test(test_stats_match_sorted_random_samples),
        cmocka_unit_test(test_loop_runs_on_a_fixed_grid),
        cmocka_unit_test(test_loop_counts_the_deadlines_a_long_tick_misses),
        cmocka_unit_test(test_loop_stops_on_request_and_refuses_bad_rates),
        cmocka_unit_test(test_realtime_setup_reports_what_it_did),
    };
    return cmocka_run_group_tests_name("timing", tests, nullptr, nullptr);
}
