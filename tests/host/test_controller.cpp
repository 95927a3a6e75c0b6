// The controller side (controller.hpp, controller_runtime.hpp) without a network:
// calibrations as `rcal publish` signs them go through the firmware's link into the
// slot; the loop's step corrects with what is active; a simulated true robot (a known
// perturbation of the nominal one) lands on the nominal target once its own
// calibration is active; the status and the summary count what happened. Then the whole
// runtime, three threads, over LCM's in-process memq:// (no packet anywhere).
#include <time.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <mutex>
#include <string>
#include <vector>

#include "calibration/calibration_file.hpp"
#include "controller/controller.hpp"
#include "controller/controller_runtime.hpp"
#include "link/lcm_io.hpp"
#include "link/publish.hpp"
#include "model/chain.hpp"
#include "model/robot.hpp"
#include "rcal/rcal.h"
#include "rcal_test_truth.hpp"
#include "rcal_test.h"  // last: see its comment

namespace {

const std::vector<uint8_t> kKey = {0x10, 0x21, 0x32, 0x43, 0x54, 0x65, 0x76, 0x87,
                                   0x98, 0xa9, 0xba, 0xcb, 0xdc, 0xed, 0xfe, 0x0f};

const rcal::Robot& puma()
{
    static const rcal::Robot robot = rcal::load_robot("tests/data/robots/puma560.yaml");
    return robot;
}

rcal_calibration_limits_t default_limits()
{
    rcal_calibration_limits_t l;
    rcal_calibration_limits_init(&l);
    return l;
}

std::vector<uint8_t> message(const rcal::Calibration& cal, const int64_t sequence, const std::vector<uint8_t>& key)
{
    return rcal::signed_calibration(rcal::calibration_message(cal, sequence, rcal::CorrectionBounds{}, "cal"), key);
}

void sleep_ms(const long ms)
{
    const timespec ts{ms / 1000, (ms % 1000) * 1'000'000};
    nanosleep(&ts, nullptr);
}

void test_trajectory_stays_within_the_limits(void**)
{
    const rcal::Robot robot = rcal::load_robot("tests/data/robots/scara.yaml");  // R, R, P, R
    const rcal::Trajectory traj(robot);
    double q[8];
    double prev[8];
    traj.at(0.0, prev);
    for (int i = 0; i < robot.joint_count(); ++i) {
        const rcal::JointDesc& j = robot.joints[static_cast<size_t>(i)];
        assert_true(prev[i] >= j.lower + 0.15 * (j.upper - j.lower) && prev[i] <= j.upper - 0.15 * (j.upper - j.lower));
        RCAL_ASSERT_NEAR(traj.home()[static_cast<size_t>(i)], prev[i], 0.0, 0.0);
    }
    for (int k = 1; k <= 60000; ++k) {  // a minute at 1 kHz
        traj.at(k * 1e-3, q);
        for (int i = 0; i < robot.joint_count(); ++i) {
            const rcal::JointDesc& j = robot.joints[static_cast<size_t>(i)];
            // within 5-95% of the range: off the limits
            const double range = j.upper - j.lower;
            assert_true(q[i] >= j.lower + 0.05 * range && q[i] <= j.upper - 0.05 * range);
            assert_true(std::fabs(q[i] - prev[i]) < 2e-3);  // smooth: under 2 rad/s (2 m/s)
            prev[i] = q[i];
        }
    }
}

void test_controller_takes_a_calibration_and_the_true_robot_lands(void**)
{
    const rcal::Robot& robot = puma();
    const rcal::Calibration truth = rcal_test::simulated_truth(robot, 3, 5e-4, 1e-3);
    rcal::Controller ctrl(robot, kKey, default_limits(), false, rcal::kDefaultLoopRateHz);
    rcal::ToolError error(ctrl.nominal(), truth.calibrated);
    assert_true(ctrl.model_hash() == rcal::model_hash(robot));
    assert_int_equal(ctrl.joint_count(), 6);

    rcal::TickRecord r;
    ctrl.step(1.0, &r);
    assert_int_equal(r.sequence, 0);
    assert_int_equal(r.status, RCAL_OK);
    assert_memory_equal(r.q_corrected.data(), r.q_target.data(), 6 * sizeof(double));  // nominal: unchanged
    const double before = error.of(r);
    assert_true(before > 0.3);  // the true robot misses the nominal target by about a millimetre

    const int64_t seq = INT64_C(1797152400000000);  // beyond 2^32, as rcal publish numbers them
    assert_int_equal(ctrl.receive_calibration(message(truth, seq, kKey).data(), RCAL_PARAMS_SIZE), RCAL_OK);
    rcal::LinkCounters c = ctrl.link_counters();
    assert_int_equal(c.received, 1);
    assert_int_equal(c.accepted, 1);
    assert_true(c.receive_mean_us > 0.0 && c.receive_max_us >= c.receive_mean_us);
    // CPU time of the one receive: positive, and (one thread, nothing in between) not
    // above its wall time beyond the clock reads' own cost
    assert_true(c.receive_cpu_mean_us > 0.0 && c.receive_cpu_mean_us <= c.receive_mean_us + 5.0);
    double worst = 0.0;
    int converged = 0;
    // Tracking mode: the new correction blends in at 0.5 rad/s (5e-4 rad per 1 ms tick),
    // measured here from the commands themselves, then the true robot lands.
    const double limit = ctrl.correction_change_limit();
    assert_true(std::fabs(limit - 0.5e-3) < 1e-12);
    std::array<double, 8> previous{};  // the nominal chain's correction: none
    double largest_change = 0.0;
    int blending = 0;
    double first_error = -1.0;
    for (int k = 0; k < 20000; k += 2) {  // 20 s of the trajectory
        ctrl.step(k * 1e-3, &r);
        assert_true(r.sequence == static_cast<uint64_t>(seq));
        double change = 0.0;
        for (size_t i = 0; i < 6; ++i) {
            const double d = r.q_corrected[i] - r.q_target[i];
            change = std::max(change, std::fabs(d - previous[i]));
            previous[i] = d;
        }
        largest_change = std::max(largest_change, change);
        RCAL_ASSERT_NEAR(r.correction_change, change, 1e-12, 0.0);
        assert_false(r.forced);
        first_error = first_error < 0.0 ? error.of(r) : first_error;
        if (r.rate_limited) {
            ++blending;
            continue;
        }
        worst = std::max(worst, error.of(r));
        converged += r.status == RCAL_OK ? 1 : 0;
    }
    print_message("    true robot: %.3f mm off without, %.3f mm at the first tick with its calibration (blending in "
                  "over %d ticks, at most %.3g rad per tick, limit %.3g), %.2e mm after (%d of %d converged)\n",
                  before, first_error, blending, largest_change, limit, worst, converged, 10000 - blending);
    assert_true(blending >= 1 && blending < 20);
    assert_true(first_error > 0.1 * before);  // it did not step
    assert_true(largest_change <= limit + 1e-15);
    assert_true(worst < 1e-6);
    assert_int_equal(converged, 10000 - blending);
    assert_true(r.correction_ns > 0);

    // every bad class counted under its reason, the active calibration kept
    const std::vector<uint8_t> other_key = {0xff, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15};
    std::vector<uint8_t> flipped = message(truth, seq + 5, kKey);
    flipped[900] ^= 4U;
    rcal::Calibration other_robot = truth;
    other_robot.model_hash ^= 1U;
    struct Bad {
        std::vector<uint8_t> bytes;
        uint32_t reason;
    };
    const std::vector<Bad> bad = {
        {message(truth, seq + 1, other_key), RCAL_PARAMS_REJECT_AUTH},
        {std::vector<uint8_t>(flipped.begin(), flipped.end() - 7), RCAL_PARAMS_REJECT_FORMAT},
        {flipped, RCAL_PARAMS_REJECT_AUTH},
        {message(truth, seq, kKey), RCAL_PARAMS_REJECT_REPLAY},
        {message(other_robot, seq + 2, kKey), RCAL_PARAMS_REJECT_ROBOT},
    };
    std::array<uint64_t, 8> want{};
    for (const Bad& b : bad) {
        assert_true(ctrl.receive_calibration(b.bytes.data(), b.bytes.size()) != RCAL_OK);
        ++want[b.reason];
        c = ctrl.link_counters();
        assert_memory_equal(c.rejected.data(), want.data(), sizeof(want));
        ctrl.step(3.0, &r);
        assert_true(r.sequence == static_cast<uint64_t>(seq));
    }
    assert_int_equal(c.accepted, 1);
    assert_int_equal(c.last_error, RCAL_E_MISMATCH);
}

void test_controller_follows_targets_and_refuses_bad_ones(void**)
{
    const rcal::Robot& robot = puma();
    rcal::Controller ctrl(robot, kKey, default_limits(), true, rcal::kDefaultLoopRateHz);
    rcal::TickRecord r;
    ctrl.step(0.0, &r);  // no target yet: the home position
    const rcal::Trajectory traj(robot);
    assert_memory_equal(r.q_target.data(), traj.home().data(), 6 * sizeof(double));
    rcal::JointTarget t;
    t.joint_count = 6;
    t.q_target = {0.1, -0.5, 0.6, 0.2, 0.4, -0.3, 0, 0};
    uint8_t buf[rcal::kJointTargetSize];
    rcal::encode_target(t, buf, sizeof(buf));
    assert_true(ctrl.receive_target(buf, sizeof(buf)));
    ctrl.step(0.001, &r);
    assert_memory_equal(r.q_target.data(), t.q_target.data(), sizeof(t.q_target));
    ctrl.step(0.002, &r);  // the target holds until the next one
    assert_memory_equal(r.q_target.data(), t.q_target.data(), sizeof(t.q_target));
    rcal::JointTarget wrong = t;
    wrong.joint_count = 5;
    rcal::encode_target(wrong, buf, sizeof(buf));
    assert_false(ctrl.receive_target(buf, sizeof(buf)));
    wrong = t;
    wrong.q_target[2] = NAN;
    rcal::encode_target(wrong, buf, sizeof(buf));
    assert_false(ctrl.receive_target(buf, sizeof(buf)));
    assert_false(ctrl.receive_target(buf, 10));
    const rcal::LinkCounters c = ctrl.link_counters();
    assert_int_equal(c.targets, 1);
    assert_int_equal(c.bad_targets, 3);
    ctrl.step(0.003, &r);
    assert_memory_equal(r.q_target.data(), t.q_target.data(), sizeof(t.q_target));
}

void test_status_reporter_intervals_and_totals(void**)
{
    rcal::StatusReporter rep(UINT64_C(0xABCDEF0123456789), 5e-4);
    rcal::LinkCounters link;
    link.accepted = 2;
    link.rejected[2] = 5;
    link.last_error = RCAL_E_MSG_AUTH;
    // 100 ticks: late 1..100 us, period 1 ms, correction 2 us, sequence 7 from tick 50
    for (int k = 0; k < 100; ++k) {
        rcal::TickRecord r;
        r.tick = static_cast<uint64_t>(k);
        r.utime = 1000000 + 1000 * k;
        r.late_ns = 1000 * (k + 1);
        r.period_ns = k == 0 ? 0 : 1'000'000;
        r.correction_ns = 2000;
        r.sequence = k < 50 ? 0 : 7;
        r.status = k == 10 ? RCAL_E_SINGULAR : RCAL_OK;
        r.correction_change = k == 60 ? 4e-4 : 1e-6 * k;
        r.rate_limited = k >= 50 && k < 53;
        rep.add(r, k < 50 ? 2.0 : 0.001 * k);
    }
    rcal::ControllerStatus s = rep.report(2000000, link);
    assert_int_equal(s.ticks, 100);
    assert_int_equal(s.active_sequence, 7);
    assert_int_equal(s.active_since_utime, 1000000 + 1000 * 50);
    assert_true(s.model_hash == UINT64_C(0xABCDEF0123456789));
    assert_int_equal(s.accepted, 2);
    assert_int_equal(s.rejected[2], 5);
    assert_int_equal(s.last_error, RCAL_E_MSG_AUTH);
    RCAL_ASSERT_NEAR(s.period_mean_us, 1000.0, 1e-9, 0.0);
    RCAL_ASSERT_NEAR(s.jitter_p99_us, 99.25, 1e-9, 0.0);
    RCAL_ASSERT_NEAR(s.jitter_max_us, 100.0, 0.0, 0.0);
    RCAL_ASSERT_NEAR(s.correction_mean_us, 2.0, 1e-12, 0.0);
    RCAL_ASSERT_NEAR(s.correction_change_max, 4e-4, 0.0, 0.0);
    RCAL_ASSERT_NEAR(s.correction_change_limit, 5e-4, 0.0, 0.0);
    RCAL_ASSERT_NEAR(s.tool_error_max_mm, 2.0, 0.0, 0.0);
    RCAL_ASSERT_NEAR(s.tool_error_mean_mm, (50 * 2.0 + 0.001 * (50 + 99) * 50 / 2) / 100, 1e-12, 0.0);
    // the next interval starts afresh; totals go on
    rcal::TickRecord r;
    r.utime = 1102000;
    r.late_ns = 5000;
    r.period_ns = 2'000'000;
    r.missed = 1;
    r.sequence = 7;
    rep.add(r, -1.0);
    s = rep.report(2100000, link);
    assert_int_equal(s.ticks, 101);
    assert_int_equal(s.missed_deadlines, 1);
    RCAL_ASSERT_NEAR(s.period_mean_us, 2000.0, 1e-9, 0.0);
    RCAL_ASSERT_NEAR(s.jitter_p99_us, 5.0, 1e-9, 0.0);
    RCAL_ASSERT_NEAR(s.jitter_max_us, 100.0, 0.0, 0.0);  // since start
    RCAL_ASSERT_NEAR(s.tool_error_mean_mm, -1.0, 0.0, 0.0);   // no truth samples this interval
    RCAL_ASSERT_NEAR(s.correction_change_max, 0.0, 0.0, 0.0);  // this interval's own
    assert_int_equal(s.active_since_utime, 1000000 + 1000 * 50);
    const rcal::ControllerTotals& t = rep.totals();
    assert_int_equal(t.ticks, 101);
    assert_int_equal(t.singular, 1);
    assert_int_equal(t.converged, 100);
    RCAL_ASSERT_NEAR(t.correction_change_max, 4e-4, 0.0, 0.0);  // since start
    assert_int_equal(t.rate_limited, 3);
    // the summary says it all on one screen
    rcal::SummaryInfo info;
    info.robot = "puma560";
    info.model_hash = UINT64_C(0xABCDEF0123456789);
    info.rate_hz = 1000;
    info.realtime = "SCHED_FIFO priority 80, memory locked";
    info.command_channel = "RCAL_COMMAND";
    info.commands = 101;
    info.truth = true;
    info.change_limit = 5e-4;
    const std::string text = rcal::format_summary(info, t, link);
    print_message("%s", text.c_str());
    for (const char* want : {"ticks             101, missed deadlines 1", "p99", "accepted 2, rejected 5",
                             "auth 5", "active sequence   7", "tool error", "101 published on RCAL_COMMAND",
                             "0xabcdef0123456789", "correction change largest 0.4 mrad per tick (rate limit 0.5 mrad per tick), "
                             "3 ticks rate limited"}) {
        if (std::strstr(text.c_str(), want) == nullptr) {
            fail_msg("summary lacks '%s'", want);
        }
    }
}

// The whole runtime over memq://: status at 10 Hz, commands every tick, a
// calibration published on the same bus taken into the running loop.
void test_runtime_over_memq(void**)
{
    const rcal::Robot& robot = puma();
    const rcal::Calibration truth = rcal_test::simulated_truth(robot, 5, 5e-4, 1e-3);
    rcal::Controller ctrl(robot, kKey, default_limits(), false, rcal::kDefaultLoopRateHz);
    rcal::LcmBus bus("memq://");
    std::mutex m;
    std::vector<rcal::ControllerStatus> statuses;
    std::vector<rcal::JointCommand> commands;
    int undecodable = 0;
    // Handlers run on the runtime's link thread (it calls handle()): no cmocka asserts
    // there, they would jump across threads.
    bus.subscribe("RCAL_STATUS", [&](const std::string&, const uint8_t* data, size_t size) {
        rcal::ControllerStatus s;
        const bool ok = rcal::decode_status(data, size, &s);
        const std::lock_guard<std::mutex> lock(m);
        undecodable += ok ? 0 : 1;
        statuses.push_back(s);
    });
    bus.subscribe("RCAL_COMMAND", [&](const std::string&, const uint8_t* data, size_t size) {
        rcal::JointCommand c;
        const bool ok = rcal::decode_command(data, size, &c);
        const std::lock_guard<std::mutex> lock(m);
        undecodable += ok ? 0 : 1;
        commands.push_back(c);
    });
    rcal::RuntimeOptions options;
    options.priority = 0;  // unit tests do not need the privileges
    options.lock_memory = false;
    options.verbose = false;
    {
        rcal::ControllerRuntime rt(ctrl, bus, options,
                                   std::make_unique<rcal::ToolError>(ctrl.nominal(), truth.calibrated), nullptr);
        const auto started = std::chrono::steady_clock::now();
        rt.start();
        sleep_ms(350);
        const int64_t seq = rcal::default_sequence();
        bus.publish("RCAL_CALIBRATION", message(truth, seq, kKey));
        sleep_ms(450);
        rt.stop();
        const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count();
        assert_false(rt.failed());
        const rcal::ControllerTotals t = rt.totals();
        print_message("    %llu ticks, %llu missed, %llu commands, %zu statuses in %.0f ms\n",
                      static_cast<unsigned long long>(t.ticks), static_cast<unsigned long long>(t.missed),
                      static_cast<unsigned long long>(rt.commands_published()), statuses.size(), ms);
        // Every 1 ms period of the run is a tick or a missed deadline, however busy the
        // machine (a loaded one misses many: what is checked is the count, not the speed).
        const double periods = static_cast<double>(t.ticks + t.missed);
        assert_true(t.ticks >= 100 && periods >= 0.75 * ms && periods <= ms + 2.0);
        assert_true(t.active_sequence == static_cast<uint64_t>(seq));
        assert_true(rt.commands_published() == t.ticks);
        assert_int_equal(rt.dropped(), 0);
        assert_true(t.tool_error_max_mm >= 0.0 && t.tool_error_max_mm < 1e-6);
    }
    const std::lock_guard<std::mutex> lock(m);
    assert_int_equal(undecodable, 0);
    assert_true(statuses.size() >= 6);  // 10 Hz for 0.8 s, and the last one on stop
    assert_int_equal(statuses.front().active_sequence, 0);
    assert_true(statuses.front().tool_error_mean_mm > 0.3);
    const rcal::ControllerStatus& last = statuses.back();
    assert_int_equal(last.accepted, 1);
    assert_true(last.active_since_utime >= last.active_sequence);
    assert_true(last.active_since_utime - last.active_sequence < 100000);  // within 100 ms of the publish
    assert_true(last.tool_error_max_mm < 1e-6);
    assert_int_equal(last.version, 2);
    for (const rcal::ControllerStatus& s : statuses) {
        assert_true(s.correction_change_max <= s.correction_change_limit + 1e-15);
        assert_true(std::fabs(s.correction_change_limit - 5e-4) < 1e-12);
    }
    assert_true(commands.size() > 600);
    assert_int_equal(commands.front().joint_count, 6);
    assert_int_equal(commands.back().active_sequence, last.active_sequence);
}

}  // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_trajectory_stays_within_the_limits),
        cmocka_unit_test(test_controller_takes_a_calibration_and_the_true_robot_lands),
        cmocka_unit_test(test_controller_follows_targets_and_refuses_bad_ones),
        cmocka_unit_test(test_status_reporter_intervals_and_totals),
        cmocka_unit_test(test_runtime_over_memq),
    };
    return cmocka_run_group_tests_name("controller", tests, nullptr, nullptr);
}
