// The controller side of the LCM link (rcal-controller), without threads or LCM: the
// pieces its three threads run, each testable on its own.
//
//   Controller      the calibration slot and the firmware's link (rcal_link_receive)
//                   on the receiving side; joint targets (built-in trajectory or the
//                   latest received joint_target_t) and the joint correction on the
//                   loop side.
//   ToolError       the simulated true robot of --truth: how far its tool point is from
//                   where the nominal model promised, for each corrected command.
//   StatusReporter  every tick's record in, a controller_status_t per report interval
//                   and the totals for the shutdown summary out.
//
// Threads: receive_calibration / receive_target from one thread (the link's), step
// from one other thread (the loop's); link_counters from any. ToolError and
// StatusReporter belong to whichever single thread uses them.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "calibration/compensation.hpp"
#include "controller/lock_free.hpp"
#include "controller/timing_stats.hpp"
#include "link/lcm_io.hpp"
#include "model/robot.hpp"
#include "rcal/rcal.h"

namespace rcal {

/// The built-in joint trajectory: every joint a slow sine, joint i at 0.1 + 0.02 i Hz,
/// amplitude 10% of its range (at most 20 deg for revolute joints), about a home
/// configuration chosen as the one farthest from a singularity (the largest smallest
/// singular value of the task Jacobian) among 4000 random ones within 15-85% of every
/// range; the amplitudes are halved until a minute of motion keeps half that margin.
/// So it stays within the limits and a correction converges all along. Deterministic:
/// the same robot always gets the same trajectory. q(0) is the home.
class Trajectory {
public:
    explicit Trajectory(const Robot& robot);
    /// q at t seconds since start [rad revolute, m prismatic], joint_count entries.
    void at(double t_s, double* q) const;
    /// q(0): the centre of every joint's motion, the home position.
    const std::vector<double>& home() const { return middle_; }

private:
    std::vector<double> middle_;
    std::vector<double> amplitude_;
    std::vector<double> omega_;  ///< [rad/s]
};

/// One loop tick, as the loop hands it to the publisher thread (trivially copyable).
struct TickRecord {
    std::uint64_t tick = 0;          ///< 0, 1, ...
    std::int64_t utime = 0;          ///< when the tick started [us since the Unix epoch]
    std::int64_t late_ns = 0;        ///< start - deadline: the jitter
    std::int64_t period_ns = 0;      ///< start - the previous tick's start (0 first)
    std::int64_t correction_ns = 0;  ///< acquire + correction + release
    std::uint64_t missed = 0;        ///< deadlines missed since start
    std::uint64_t sequence = 0;      ///< sequence of the calibration used (0: nominal)
    std::int32_t status = 0;         ///< rcal_correct_joints_tracking's status
    double correction_change = 0.0;  ///< max_i |change of (q_c - q_d)[i] since the last tick| [rad, m]
    bool rate_limited = false;       ///< q_c still lags behind the stateless correction
    bool forced = false;             ///< a joint limit forced a change beyond the rate limit
    std::uint32_t joint_count = 0;
    std::array<double, 8> q_target{};     ///< q_d [rad, m]
    std::array<double, 8> q_corrected{};  ///< q_c [rad, m]
};

/// The link's counters (rcal_link_counters_t) and receive times, as a snapshot.
struct LinkCounters {
    std::uint64_t received = 0;
    std::uint64_t accepted = 0;
    std::array<std::uint64_t, 8> rejected{};  ///< by RCAL_PARAMS_REJECT_* index
    std::uint64_t busy = 0;                   ///< install retries (RCAL_E_BUSY)
    std::int32_t last_error = 0;              ///< rcal_status_t of the last rejection
    std::uint64_t targets = 0;                ///< joint targets taken
    std::uint64_t bad_targets = 0;            ///< joint targets refused
    /// decode + verify + install (rcal_link_receive) per message: the link thread's
    /// CPU time (the cost), and wall time (also what preempted it: the loop, say).
    double receive_cpu_mean_us = 0.0;
    double receive_mean_us = 0.0;
    double receive_max_us = 0.0;
};

/// The names of the rejected[] reasons ("format", "version", "auth", "replay",
/// "robot", "invalid", "reserved", "other").
const std::array<const char*, 8>& reject_reason_names();

class Controller {
public:
    /// The controller of robot (its nominal chain and model hash identify it), taking
    /// calibrations authenticated with key and within limits (rcal_slot_init), with
    /// the firmware's default correction settings in tracking mode at rate_hz (the
    /// correction changes by at most max_correction_rate / rate_hz per tick; a new
    /// calibration blends in), max_correction_rate [rad/s revolute, m/s prismatic]
    /// the firmware's default unless given (correction_config). external_targets: the
    /// loop follows the latest receive_target (the home position until the first)
    /// instead of the built-in trajectory. Throws InputError for an invalid robot,
    /// limits, rate or rate limit.
    Controller(const Robot& robot, const std::vector<std::uint8_t>& key, const rcal_calibration_limits_t& limits,
               bool external_targets, double rate_hz, std::optional<double> max_correction_rate = std::nullopt);
    Controller(const Controller&) = delete;
    Controller& operator=(const Controller&) = delete;
    ~Controller();

    std::uint64_t model_hash() const { return model_hash_; }
    int joint_count() const { return static_cast<int>(robot_.joint_count); }
    const rcal_model_t& nominal() const { return robot_; }
    /// The rate limit per tick, max_correction_rate x period [rad revolute, m prismatic].
    double correction_change_limit() const { return change_limit_; }

    // --- the link's thread ---
    /// One received calibration_t payload through rcal_link_receive; its status.
    rcal_status_t receive_calibration(const std::uint8_t* data, std::size_t size);
    /// One received joint_target_t payload: taken (true) when it decodes, has the
    /// robot's joint count and only finite entries; otherwise counted as bad.
    bool receive_target(const std::uint8_t* data, std::size_t size);

    // --- any thread ---
    LinkCounters link_counters() const;

    // --- the loop's thread ---
    /// The work of one tick at t_s seconds since start: the target q_d, acquire,
    /// rcal_correct_joints_tracking, release. Writes q_target, q_corrected, status,
    /// sequence, correction_change, rate_limited, forced, correction_ns and joint_count
    /// of *record; nothing else. A target the correction refuses (beyond the joint
    /// limits, not finite) keeps the previous command. Wait-free; no allocation.
    void step(double t_s, TickRecord* record);

private:
    struct State;  ///< firmware structs (slot, link, workspace), fixed address
    rcal_model_t robot_{};
    std::uint64_t model_hash_ = 0;
    bool external_targets_ = false;
    double change_limit_ = 0.0;
    Trajectory trajectory_;
    std::unique_ptr<State> state_;
};

/// The simulated true robot of --truth: the tool point error |p_true(q_c) - p_nom(q_d)|
/// of a tick, with the calibrated chain of a calibration file as the true robot.
class ToolError {
public:
    /// nominal: the controller's chain; truth: the true robot's, same joints.
    ToolError(const rcal_model_t& nominal, const rcal_model_t& truth);
    /// The error of one tick [mm]; negative if a joint value is not finite.
    double of(const TickRecord& r);

private:
    rcal_model_t nominal_{};
    rcal_model_t truth_{};
    rcal_data_t data_{};
};

/// The shutdown summary's figures, totals since start.
struct ControllerTotals {
    std::uint64_t ticks = 0;
    std::uint64_t missed = 0;
    TimingStats jitter;      ///< late_ns of every tick
    TimingStats correction;  ///< correction_ns of every tick
    TimingStats period;
    std::uint64_t converged = 0, orientation_limited = 0, clamped = 0, singular = 0, not_converged = 0, invalid = 0;
    std::uint64_t active_sequence = 0;
    std::int64_t active_since_utime = 0;
    std::int64_t first_utime = 0;
    std::int64_t last_utime = 0;
    double correction_change_max = 0.0;  ///< largest per-tick change of q_c - q_d [rad, m]
    std::uint64_t rate_limited = 0;      ///< ticks whose command lagged behind the stateless correction
    std::uint64_t forced = 0;            ///< ticks where a joint limit forced a larger change
    double tool_error_mean_mm = -1.0;  ///< over the last report interval that had one
    double tool_error_max_mm = -1.0;
};

class StatusReporter {
public:
    /// change_limit: the controller's correction_change_limit(), reported with each status.
    StatusReporter(std::uint64_t model_hash, double change_limit);
    /// Takes one tick's record and its simulated tool error (< 0: none).
    void add(const TickRecord& r, double tool_error_mm);
    /// The status for the interval since the previous report, then a new interval
    /// begins. utime: the report's time [us since the Unix epoch].
    ControllerStatus report(std::int64_t utime, const LinkCounters& link);
    const ControllerTotals& totals() const { return totals_; }

private:
    std::uint64_t model_hash_;
    double change_limit_;
    ControllerTotals totals_;
    double interval_change_max_ = 0.0;
    TimingStats interval_jitter_;
    double interval_period_sum_ns_ = 0.0;
    std::uint64_t interval_periods_ = 0;
    double interval_correction_sum_ns_ = 0.0;
    std::uint64_t interval_ticks_ = 0;
    double interval_error_sum_ = 0.0;
    double interval_error_max_ = -1.0;
    std::uint64_t interval_errors_ = 0;
};

/// utime_us [us since the Unix epoch] as UTC, to the millisecond:
/// "2026-12-13T11:57:18.243Z".
std::string utc_text(std::int64_t utime_us);

/// The one-screen shutdown summary.
struct SummaryInfo {
    std::string robot;
    std::uint64_t model_hash = 0;
    double rate_hz = 0.0;
    std::string realtime;      ///< RealtimeSetup::describe()
    std::string command_channel;
    std::uint64_t commands = 0;
    std::uint64_t dropped = 0;  ///< tick records the publisher could not take in time
    bool truth = false;
    double change_limit = 0.0;  ///< the controller's correction_change_limit() [rad, m]
};
std::string format_summary(const SummaryInfo& info, const ControllerTotals& totals, const LinkCounters& link);

}  // namespace rcal
